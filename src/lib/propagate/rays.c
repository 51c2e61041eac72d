/*
 * rays.c -- geometric optics: sunlight refracted exactly (Snell in vector
 * form at the true normal, any slope and sun direction: screen/light.c) by the
 * height field, traced in straight lines to each depth and splatted into
 * the periodic grid: X = x0 + (z + h(x0)) t(x0), t the refracted lateral
 * travel per meter of depth. Rays start on an S x S supersampled grid per
 * pixel, on the surface's trigonometric interpolant (the spectrum
 * zero-padded to S N, so heights and slopes between samples are exact for
 * a band-limited surface). Each ray carries 1/S^2 of a pixel's flux times
 * the power its facet intercepts (1 overhead; mean 1 for any sun; none
 * where its start is in shadow, screen/shadow.c), binned by the share of
 * its footprint (a tent of half width 1/S of a pixel) in each pixel, the
 * squares of side dx centred on the samples: a sample is then the mean
 * irradiance over its pixel, as a beam's, as S grows (a bilinear splat of
 * points would make it a tent two pixels wide at any S; binning points to
 * the pixel they land in, or as boxes, the lattice of rays sliding over
 * the pixels would add a count noise of a ray a row): energy is conserved
 * exactly, so the mean
 * intensity is 1 (with shadows, to the shadows' edges placed within a
 * sample). Reflection losses at the surface are not modelled.
 */
#include "propagate/rays.h"
#include "propagate/method.h"
#include "screen/light.h"
#include "screen/shadow.h"
#include "surface/slopes.h"
#include "core/base.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct ct_rays {
    size_t n, s, m;    /* N, supersampling, M = S N rays per side */
    double tile;
    double *x, *y;     /* positions at depth 0 [pixels of the N grid] */
    double *h;         /* heights [m], then the power each ray carries */
    double *sx, *sy;   /* lateral shift per meter of depth [pixels / m] */
    double shadowed;   /* the share of the rays in shadow (no power) */
};

ct_status ct_rays_create(size_t n, size_t s, double tile, ct_rays **out)
{
    *out = NULL;
    if (s < 1 || s > CT_MAX_RAYS) CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_SUPERSAMPLE, "supersample %zu: accepted 1 .. %d rays per pixel side", s, CT_MAX_RAYS);
    if (n < 2 || n > CT_MAX_N) CT_FAIL(n > CT_MAX_N ? CT_ELIMIT : CT_EINVAL, "rays: N = %zu: accepted 2 .. %d", n, CT_MAX_N);
    size_t m = n * s, count = ct_mul_size(m, m);
    if (!count || count > ((size_t)1 << 31)) CT_FAIL(CT_ELIMIT, "rays: %zu x %zu rays is too many", m, m);
    ct_rays *r = calloc(1, sizeof *r);
    if (!r) CT_FAIL(CT_ENOMEM, "rays: out of memory");
    r->n = n, r->s = s, r->m = m, r->tile = tile;
    r->x = malloc(count * sizeof *r->x), r->y = malloc(count * sizeof *r->y), r->h = malloc(count * sizeof *r->h);
    r->sx = malloc(count * sizeof *r->sx), r->sy = malloc(count * sizeof *r->sy);
    if (!r->x || !r->y || !r->h || !r->sx || !r->sy) {
        ct_rays_destroy(r);
        CT_FAIL(CT_ENOMEM, "rays: out of memory for %zu x %zu rays", m, m);
    }
    return *out = r, CT_OK;
}

void ct_rays_destroy(ct_rays *r)
{
    if (!r) return;
    free(r->x), free(r->y), free(r->h), free(r->sx), free(r->sy);
    free(r);
}

ct_status ct_rays_set_heights(ct_rays *r, const double *h, const ct_refraction *light)
{
    double *fields[3] = {r->h, r->sx, r->sy};
    unsigned char *lit = NULL;
    size_t dark = 0;
    CT_TRY(ct_surface_interpolant(h, r->n, r->tile, r->s, fields));
    CT_TRY(ct_shadow_vertices(fields, r->m, r->tile / (double)r->m, light, &lit));
    double per_pixel = (double)r->n / r->tile;  /* pixels per meter */
    for (size_t j = 0; j < r->m; j++)
        for (size_t i = 0; i < r->m; i++) {
            size_t b = j * r->m + i;
            double tx, ty, power;
            ct_refract(light, r->sx[b], r->sy[b], &tx, &ty, &power);
            if ((lit && !lit[b]) || !(power > 0)) power = 0, dark++;  /* in shadow: no light */
            r->sx[b] = tx * per_pixel;
            r->sy[b] = ty * per_pixel;
            r->x[b] = (double)i / (double)r->s + r->h[b] * r->sx[b];
            r->y[b] = (double)j / (double)r->s + r->h[b] * r->sy[b];
            r->h[b] = power;
        }
    free(lit);
    r->shadowed = (double)dark / ((double)r->m * (double)r->m);
    return CT_OK;
}

double ct_rays_shadowed(const ct_rays *r) { return r->shadowed; }

/* The shares of pixel k = floor(lo) and the next in a ray's footprint
 * along one axis, lo its start [pixels, a pixel k being [k, k + 1)]: at
 * S = 1 the box of a pixel's width (the bilinear weights, to the bit: 1 -
 * t and t); past it a tent of half width 1/S about lo + 1/S, which two
 * pixels hold (2/S <= 1): as box-like lattices of rays go, a tent's
 * shares are smooth in the rays' spacing (the box's step each time the
 * lattice slides past a pixel's edge: a count noise of a ray a row). */
static inline void footprint(double lo, double half, size_t n, size_t *k, double *first, double *second)
{
    double fk = floor(lo), t = lo - fk;
    *k = (size_t)fk % n;  /* lo < n, but for rounding at the top */
    if (half == 1) {  /* S = 1 */
        *first = 1 - t, *second = t;
        return;
    }
    double d = 1 - t - half;  /* from the tent's centre to the pixels' edge */
    double in = d <= -half ? 0 : d <= 0 ? (d + half) * (d + half) / (2 * half * half)
              : d < half ? 1 - (half - d) * (half - d) / (2 * half * half) : 1;
    *first = in, *second = 1 - in;
}

/* Every ray at depth z binned into out[N*N] (zeroed here) by the share of
 * its footprint (its square, 1/S of a pixel a side: at S > 1 a tent of
 * that half width, which makes no count noise as the lattice of rays
 * slides) in each pixel -- the squares of side dx centred on the samples
 * ([i - 1/2, i + 1/2) in sample coordinates) -- so that a sample is the
 * mean irradiance over its pixel, as a beam's is, as S grows (S = 1 is
 * the bilinear splat). */
CT_HOT static void rays_intensity_cloned(const ct_rays *r, double z, ct_precision prec, void *out)
{
    size_t n = r->n, count = r->m * r->m;
    double width = 1.0 / (double)r->s, w0 = width * width, wrap = (double)n;
    double half = r->s == 1 ? 1 : width, start = r->s == 1 ? 0 : 0.5 - width;  /* where a footprint starts */
    double *acc = prec == CT_DOUBLE ? (double *)out : NULL;
    float *accf = prec == CT_FLOAT ? (float *)out : NULL;
    memset(out, 0, n * n * (prec == CT_DOUBLE ? sizeof(double) : sizeof(float)));
    for (size_t b = 0; b < count; b++) {
        double X = r->x[b] + z * r->sx[b] + start, Y = r->y[b] + z * r->sy[b] + start, w = w0 * r->h[b];
        X -= wrap * floor(X / wrap);
        Y -= wrap * floor(Y / wrap);
        size_t i0, j0;
        double ax0, ax1, ay0, ay1;
        footprint(X, half, n, &i0, &ax0, &ax1);
        footprint(Y, half, n, &j0, &ay0, &ay1);
        size_t i1 = (i0 + 1) % n, j1 = (j0 + 1) % n;
        double w00 = w * ax0 * ay0, w10 = w * ax1 * ay0, w01 = w * ax0 * ay1, w11 = w * ax1 * ay1;
        if (acc) {
            acc[j0 * n + i0] += w00, acc[j0 * n + i1] += w10, acc[j1 * n + i0] += w01, acc[j1 * n + i1] += w11;
        } else {
            accf[j0 * n + i0] += (float)w00, accf[j0 * n + i1] += (float)w10;
            accf[j1 * n + i0] += (float)w01, accf[j1 * n + i1] += (float)w11;
        }
    }
}

/* The clones of a non-static function would be exported whatever the
 * visibility (GCC 12): the entry point is a plain function. */
void ct_rays_intensity(const ct_rays *r, double z, ct_precision prec, void *out)
{
    rays_intensity_cloned(r, z, prec, out);
}

/* ---------------------------------------------------------------- method */

typedef struct ray_method {
    ct_rays *rays;
    ct_refraction light;
    ct_precision precision;
} ray_method;

static void rays_method_destroy(void *state)
{
    ray_method *m = state;
    if (!m) return;
    ct_rays_destroy(m->rays);
    free(m);
}

static ct_status rays_method_create(const ct_optics *o, const ct_refraction *light, void **out)
{
    *out = NULL;
    ray_method *m = calloc(1, sizeof *m);
    if (!m) CT_FAIL(CT_ENOMEM, "rays: out of memory");
    m->light = *light;
    m->precision = o->precision;
    ct_status st = ct_rays_create(o->n, o->supersample ? o->supersample : 1, o->tile, &m->rays);
    if (st != CT_OK) {
        rays_method_destroy(m);
        return st;
    }
    return *out = m, CT_OK;
}

static ct_status rays_method_set_heights(void *state, const double *h)
{
    ray_method *m = state;
    return ct_rays_set_heights(m->rays, h, &m->light);
}

static double rays_method_shadowed(const void *state)
{
    return ct_rays_shadowed(((const ray_method *)state)->rays);
}

static void rays_method_intensity(const void *state, double z, void *scratch, void *out)
{
    const ray_method *m = state;
    (void)scratch;
    ct_rays_intensity(m->rays, z, m->precision, out);
}

/* Per ray: positions, heights, shifts (40 bytes) and the interpolant's
 * three S N x S N arrays and the lit mask (a byte) while set; ~3
 * calibration transforms a ray a pixel (make bench). */
static void rays_method_size(const struct ct_method_size_in *in, struct ct_method_size_out *out)
{
    double nn = in->n * in->n, s = in->supersample;
    *out = (struct ct_method_size_out){.traced = 40.0 * nn * s * s + (3 * 8 + 1) * nn * s * s,
                                       .slice_cost = 3.0 * s * s};
}

const struct ct_method ct_method_ray = {
    .geometric = 1,
    .create = rays_method_create,
    .destroy = rays_method_destroy,
    .set_heights = rays_method_set_heights,
    .shadowed = rays_method_shadowed,
    .intensity = rays_method_intensity,
    .size = rays_method_size,
};
