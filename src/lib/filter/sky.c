/*
 * sky.c -- the sky's light, a per-depth filter (filter.h).
 *
 * The sky is an extended source: under a wavy surface its light is nearly
 * uniform, so a slice relative to the mean becomes (1 - f) I + f, f the
 * sky's share of the downwelling light at that depth (caustab/optics.h:
 * ct_sky; f0 just below the surface, and the sun's and the sky's own
 * diffuse attenuations). On the spectrum that is the gain 1 - f on every
 * bin but the mean's: a non-negative slice stays non-negative, the mean
 * stays. A row is had directly: (1 - f) times the slice's row, plus f.
 */
#include "filter/filter.h"
#include "screen/light.h"
#include "core/base.h"

#include <math.h>
#include <stdlib.h>

typedef struct sky {
    size_t n, nh;
    ct_precision precision;
    double f0, k_sun, k_sky;  /* [1], [1/m], [1/m] */
} sky;

double ct_sky_share_at(double f0, double k_sun, double k_sky, double z)
{
    if (f0 <= 0 || f0 >= 1) return f0 <= 0 ? 0 : 1;
    double diffuse = f0 * exp(-k_sky * z), sun = (1 - f0) * exp(-k_sun * z);
    return diffuse / (diffuse + sun);
}

struct ct_light_below ct_light_below_of(const ct_optics *o, const ct_refraction *light)
{
    double nm = o->light_nm > 0 ? o->light_nm : 550, ior = o->ior;
    double k = ct_water_absorption_at(&o->water, nm) + ct_water_backscattering_at(&o->water, nm);
    double sin_w = light->sin_i / ior, cos_w = sqrt(1 - sin_w * sin_w);
    return (struct ct_light_below){.f0 = ct_sky_share_below(&o->sky, light->elevation_deg, nm, ior),
                                   .k_sun = k / cos_w, .k_sky = k / ct_sky_mean_cosine(ior)};
}

double ct_light_level(const struct ct_light_below *l, double z)
{
    if (l->f0 >= 1) return exp(-l->k_sky * z);
    return exp(-l->k_sun * z) + l->f0 / (1 - l->f0) * exp(-l->k_sky * z);
}

static double share(const sky *s, double z) { return ct_sky_share_at(s->f0, s->k_sun, s->k_sky, z); }

static int sky_identity(const void *self, double z) { return share(self, z) == 0; }

static double sky_scale(const void *self, double z) { return 1 - share(self, z); }

static double sky_offset(const void *self, double z) { return share(self, z); }

static size_t sky_reach(const void *self, double z, int transposed)
{
    (void)self, (void)z, (void)transposed;
    return 0;
}

static void sky_row(const void *self, void *scratch, double z, const void *slice, size_t y, int transposed,
                    double *out)
{
    (void)scratch, (void)transposed;
    const sky *s = self;
    double f = share(s, z);
    for (size_t x = 0; x < s->n; x++) {
        double v = s->precision == CT_DOUBLE ? ((const double *)slice)[y * s->n + x]
                                              : (double)((const float *)slice)[y * s->n + x];
        out[x] = (1 - f) * v + f;
    }
}

static ct_status sky_scratch_create(const void *self, void **out)
{
    (void)self;
    *out = NULL;
    return CT_OK;
}

static void sky_scratch_destroy(void *scratch) { (void)scratch; }

static void sky_destroy(void *self) { free(self); }

static const struct ct_filter sky_filter = {
    .name = "sky",
    .scratch_create = sky_scratch_create,
    .scratch_destroy = sky_scratch_destroy,
    .identity = sky_identity,
    .scale = sky_scale,
    .reach = sky_reach,
    .row = sky_row,
    .offset = sky_offset,
    .destroy = sky_destroy,
};

ct_status ct_filters_add_sky(ct_filters *st, double f0, double k_sun, double k_sky)
{
    if (!(f0 >= 0 && f0 <= 1) || !(k_sun >= 0) || !(k_sky >= 0))
        CT_FAIL(CT_EINVAL, "sky: share %g, attenuations %g and %g /m: accepted 0 .. 1 and >= 0", f0, k_sun, k_sky);
    sky *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "sky: out of memory");
    s->n = ct_filters_size(st);
    s->nh = s->n / 2 + 1;
    s->precision = ct_filters_precision(st);
    s->f0 = f0, s->k_sun = k_sun, s->k_sky = k_sky;
    return ct_filters_add(st, &sky_filter, s);
}
