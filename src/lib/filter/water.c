/*
 * water.c -- the water's small-angle scattering, a per-depth filter
 * (filter.h), and the named waters.
 *
 * Light going down scatters at a Poisson rate b_f = b (1 - B) per meter of
 * path (the forward part: back-scattered light leaves the downward beam),
 * each event turning it by a small angle theta drawn from the phase
 * function's forward lobe; an event at depth s moves where the light
 * crosses depth z by (z - s) theta, whatever its position, so the slice
 * with scattering is the slice without it convolved with the law of the
 * summed displacements (Wells 1973; Mobley 1994, "Light and Water",
 * s. 5.x). That law is compound Poisson: lambda = b_f z / cos(theta_w)
 * events on the path, each displacing by u theta, u uniform on the path
 * still to go. Its transform is M = exp(lambda (K - 1)) with K the
 * transform of one event's displacement law; taking K as that law's
 * pixel-area weights on the periodic grid (>= 0, sum 1) makes M's kernel
 * e^-lambda sum lambda^k K^(*k) / k! >= 0 with the mean exactly kept,
 * where sampling the continuous M at the DFT bins would ring below 0 (the
 * law's forward peak is singular).
 *
 * One event's law: with F(psi) the share of forward scattering within
 * psi of the beam, the displacement's size over the path length to go,
 * rho = |D| / (path), has the distribution G(rho) = int_0^1 F(rho / t) dt
 * = rho (I(rho) + 2 / pi), I(rho) = int_rho^(pi/2) F(psi) / psi^2 dpsi, on
 * rho <= pi / 2 (the forward hemisphere; small-angle geometry). An
 * oblique beam (refracted angle theta_w) goes z / cos(theta_w) to depth z,
 * and a displacement across it reaches the horizontal plane stretched by
 * 1 / cos(theta_w) along the sun's azimuth: the law is an ellipse, z /
 * cos^2 along and z / cos across per unit rho.
 *
 * On the grid: the kernel's mass within NEAR_PIXELS of its centre is laid
 * by rings of rho (RING_STEP pixels wide, points RING_STEP apart along
 * them, each ring's exact mass G(outer) - G(inner) shared among them);
 * beyond, each pixel gets the density at its centre (the law is smooth
 * there). Pixels wrap around the periodic tile; the mass beyond a tile's
 * width from the centre (deep under a small tile) is laid uniformly, which
 * is what the wrapped ring of a radius larger than the tile nearly is.
 *
 * Phase function: Fournier and Forand 1994 (SPIE 2258, 194), in the form
 * and with the backscatter fraction of Mobley, Sundman and Boss 2002
 * (Appl. Opt. 41, 1035): for particles of relative index n and Junge
 * slope mu, nu = (3 - mu) / 2, delta = 4 sin^2(psi / 2) / (3 (n - 1)^2),
 * the share scattered within psi is
 *   F(psi) = [1 - delta^(nu+1) - (1 - delta^nu) sin^2(psi/2)] / ((1 - delta) delta^nu)
 *          + (1 - d180^nu) / (8 (d180 - 1) d180^nu) cos(psi) sin^2(psi),
 * d180 = delta(180 deg), and B = 1 - F(90 deg). n = 1.10 and mu = 3.5835
 * give B = 0.0183, Petzold's average particle phase function.
 */
#include "filter/filter.h"
#include "screen/light.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TABLE_POINTS 4096   /* of I(rho), log-spaced */
#define RHO_MIN 1e-12       /* below it G is 0 (the table's first point) */
#define NEAR_PIXELS 6.0     /* the ring-laid centre's radius [pixels] */
#define RING_STEP 0.1       /* rings' width and their points' spacing [pixels] */
#define FAR_STEP 0.25       /* the far density's table step [pixels] */
#define HALF_PI (CT_PI / 2)

/* ---------------------------------------------------- Fournier-Forand */

struct ff {
    double nu, scale;  /* nu, 4 / (3 (n - 1)^2) */
    double tail;       /* (1 - d180^nu) / (8 (d180 - 1) d180^nu) */
};

static struct ff ff_make(double n, double mu)
{
    struct ff f = {.nu = (3 - mu) / 2, .scale = 4 / (3 * (n - 1) * (n - 1))};
    double d180 = f.scale;
    f.tail = (1 - pow(d180, f.nu)) / (8 * (d180 - 1) * pow(d180, f.nu));
    return f;
}

/* F(psi), written so that it stays accurate as psi -> 0 (delta^-nu -> 0). */
static double ff_share(const struct ff *f, double psi)
{
    double s2 = sin(psi / 2) * sin(psi / 2), delta = f->scale * s2;
    double main = (pow(delta, -f->nu) * (1 - s2) - delta + s2) / (1 - delta);
    return main + f->tail * cos(psi) * sin(psi) * sin(psi);
}

double ct_ff_share(double n, double mu, double psi)
{
    struct ff f = ff_make(n, mu);
    return ff_share(&f, psi);
}

double ct_ff_backscatter(double n, double mu) { return 1 - ct_ff_share(n, mu, HALF_PI); }

/* B rises with mu on 3 < mu <= 5 at any n near 1.1. */
#define MU_LOW 3.0001
#define MU_HIGH 5.0

ct_status ct_ff_slope(double n, double backscatter, double *mu)
{
    double lo = MU_LOW, hi = MU_HIGH;
    double b_lo = ct_ff_backscatter(n, lo), b_hi = ct_ff_backscatter(n, hi);
    if (!(backscatter >= b_lo && backscatter <= b_hi))
        CT_FAIL(CT_EINVAL, "backscatter fraction %g: Fournier-Forand with particles of index %g reaches %.4g .. %.4g",
                backscatter, n, b_lo, b_hi);
    for (int k = 0; k < 100; k++) {
        double mid = (lo + hi) / 2;
        if (ct_ff_backscatter(n, mid) < backscatter) lo = mid;
        else hi = mid;
    }
    *mu = (lo + hi) / 2;
    return CT_OK;
}

/* ------------------------------------------------------ one event's law */

/* Shared by every thread: the law G(rho) of one event's displacement over
 * the path to go, tabulated in log rho, and the grid. */
typedef struct water {
    size_t n;
    ct_precision precision;
    double pixel;        /* dx [m] */
    double forward;      /* b_f [1/m] */
    double cos_w;        /* cos(theta_w), the refracted sun's angle from the vertical */
    double toward[2];    /* the azimuth's unit vector */
    struct ff ff;
    double backscatter;
    double log_min, log_step;
    double *g, *dg;      /* G and dG/drho at the table's points */
} water;

/* The forward-normalized share within psi. */
static double forward_share(const water *w, double psi)
{
    return psi >= HALF_PI ? 1 : fmax(0, ff_share(&w->ff, psi)) / (1 - w->backscatter);
}

/* I(rho) by the trapezoid rule in log psi, from pi/2 down: G = rho (I +
 * 2/pi) and G' = I + 2/pi - F(rho) / rho at each point. */
static void tabulate(water *w)
{
    w->log_min = log(RHO_MIN);
    w->log_step = (log(HALF_PI) - w->log_min) / (TABLE_POINTS - 1);
    double integral = 0, before = 0;
    for (long k = TABLE_POINTS - 1; k >= 0; k--) {
        double rho = exp(w->log_min + (double)k * w->log_step), f = forward_share(w, rho);
        double here = f / rho;  /* F / psi^2 times dpsi / dlog psi = psi */
        if (k < TABLE_POINTS - 1) integral += 0.5 * (here + before) * w->log_step;
        before = here;
        w->g[k] = fmin(1, rho * (integral + 2 / CT_PI));
        w->dg[k] = fmax(0, integral + 2 / CT_PI - f / rho);
    }
    w->g[TABLE_POINTS - 1] = 1;
}

static double lookup(const water *w, const double *table, double rho)
{
    if (rho <= RHO_MIN) return table == w->g ? 0 : table[0];
    if (rho >= HALF_PI) return table == w->g ? 1 : 0;
    double at = (log(rho) - w->log_min) / w->log_step;
    size_t k = (size_t)at;
    if (k >= TABLE_POINTS - 1) return table[TABLE_POINTS - 1];
    double t = at - (double)k;
    return table[k] + t * (table[k + 1] - table[k]);
}

/* ------------------------------------------------------- the kernel */

/* The law at depth z on the grid: pixels per unit rho along the azimuth
 * and across it, and the quadratic form rho^2 = a x^2 + 2 c x y + e y^2
 * of a pixel offset (x, y). */
typedef struct {
    double along, across;
    double a, c, e;
} ellipse;

static ellipse ellipse_at(const water *w, double z)
{
    double path = z / w->cos_w;
    ellipse l = {.along = path / w->cos_w / w->pixel, .across = path / w->pixel};
    double ux = w->toward[0], uy = w->toward[1], ia = 1 / (l.along * l.along), ic = 1 / (l.across * l.across);
    l.a = ux * ux * ia + uy * uy * ic;
    l.c = ux * uy * (ia - ic);
    l.e = uy * uy * ia + ux * ux * ic;
    return l;
}

static long wrap(long i, long n) { return ((i % n) + n) % n; }

#define ADD_AT(REAL, real, n, x, y, m) ((REAL *)(real))[(size_t)wrap(y, n) * (size_t)(n) + (size_t)wrap(x, n)] += (REAL)(m)

/* The centre, by rings of rho out to rho0; returns the mass laid. */
#define LAY_RINGS(REAL)                                                                              \
    do {                                                                                             \
        double step = RING_STEP / l->along; /* rho a ring, along the longer axis */                \
        long rings = (long)ceil(rho0 / step);                                                        \
        double inner = 0, g_in = 0;                                                                  \
        for (long k = 0; k < rings; k++) {                                                          \
            double outer = fmin(rho0, (double)(k + 1) * step), g_out = lookup(w, w->g, outer);      \
            double m = g_out - g_in;                                                                 \
            laid += m;                                                                               \
            if (k == 0) {                                                                            \
                ADD_AT(REAL, real, n, 0, 0, m);                                                      \
            } else {                                                                                 \
                double mid = 0.5 * (inner + outer);                                                  \
                long points = 2 * (long)ceil(CT_PI * mid * l->along / RING_STEP);                   \
                double each = m / (double)points;                                                    \
                for (long j = 0; j < points; j++) {                                                  \
                    double phi = CT_TWO_PI * ((double)j + 0.5) / (double)points;                    \
                    double pa = mid * l->along * cos(phi), pc = mid * l->across * sin(phi);         \
                    double x = pa * ux - pc * uy, y = pa * uy + pc * ux;                             \
                    ADD_AT(REAL, real, n, (long)floor(x + 0.5), (long)floor(y + 0.5), each);         \
                }                                                                                    \
            }                                                                                        \
            inner = outer, g_in = g_out;                                                             \
        }                                                                                            \
    } while (0)

/* Beyond rho0: each pixel the density at its centre (per pixel: the law's
 * density in rho over the ellipse's area along x across), out to the box
 * of half-width reach, only the x of each row that the ellipse reaches;
 * the centre's mirror gets the same (the law is centrally symmetric). The
 * wrapped columns are counted along, not divided for. */
#define LAY_FAR(REAL)                                                                                \
    do {                                                                                             \
        double jac = 1 / (2 * CT_PI * l->along * l->across), edge = HALF_PI * HALF_PI;               \
        REAL *k_ = real;                                                                             \
        for (long y = 0; y <= reach; y++) {                                                          \
            double fy = (double)y, disc = l->c * l->c * fy * fy - l->a * (l->e * fy * fy - edge);    \
            if (disc <= 0) continue;                                                                 \
            double mid = -l->c * fy / l->a, half = sqrt(disc) / l->a;                                \
            long x0 = (long)fmax((double)-reach, ceil(mid - half)), x1 = (long)fmin((double)reach, floor(mid + half)); \
            if (y == 0) x0 = x0 < 1 ? 1 : x0;                                                        \
            REAL *row = k_ + (size_t)wrap(y, n) * (size_t)n, *mirror = k_ + (size_t)wrap(-y, n) * (size_t)n; \
            long wx = wrap(x0, n), mx = wrap(-x0, n);                                                \
            double ey2 = l->e * fy * fy, cy2 = 2 * l->c * fy;                                        \
            for (long x = x0; x <= x1; x++) {                                                        \
                double fx = (double)x, r2 = l->a * fx * fx + cy2 * fx + ey2;                         \
                if (r2 > rho0 * rho0 && r2 < edge) {                                                 \
                    double rho = sqrt(r2), at = rho * scale;                                         \
                    size_t k = (size_t)at;                                                           \
                    double t = at - (double)k, m = (far[k] + t * (far[k + 1] - far[k])) * jac / rho; \
                    laid += 2 * m;                                                                   \
                    row[wx] += (REAL)m, mirror[mx] += (REAL)m;                                       \
                }                                                                                    \
                if (++wx == n) wx = 0;                                                               \
                if (--mx < 0) mx = n - 1;                                                            \
            }                                                                                        \
        }                                                                                            \
    } while (0)

/* One thread's buffers: the far density's table at FAR_STEP pixels. */
typedef struct water_scratch {
    double *far;
    size_t far_count;
} water_scratch;

/* The kernel at depth z into the transform's real array; returns the mass
 * laid (the rest, beyond the box, is uniform). */
static double fill_kernel(const water *w, water_scratch *s, const struct ct_filter_transform *t, double z)
{
    long n = (long)w->n;
    size_t bytes = w->n * w->n * (w->precision == CT_DOUBLE ? sizeof(double) : sizeof(float));
    void *real = t->real;
    memset(real, 0, bytes);
    ellipse el = ellipse_at(w, z);
    const ellipse *l = &el;
    double ux = w->toward[0], uy = w->toward[1], laid = 0;
    double rho0 = fmin(HALF_PI, NEAR_PIXELS / l->along);
    if (w->precision == CT_DOUBLE) LAY_RINGS(double);
    else LAY_RINGS(float);
    if (rho0 >= HALF_PI) return laid;
    long reach = (long)fmin((double)n, ceil(HALF_PI * l->along));
    size_t count = (size_t)(HALF_PI * l->along / FAR_STEP) + 2;
    if (count > s->far_count) count = s->far_count;  /* rho beyond the table's end is outside the box */
    double *far = s->far, scale = l->along / FAR_STEP;
    for (size_t k = 0; k < count; k++) far[k] = lookup(w, w->dg, (double)k * FAR_STEP / l->along);
    far[count - 1] = 0;
    if (w->precision == CT_DOUBLE) LAY_FAR(double);
    else LAY_FAR(float);
    return laid;
}

/* M = exp(lambda (K - 1)) over the r2c half spectrum, times 1 / N^2; K's
 * mean is 1 exactly (what lies beyond the box is uniform: the mean only),
 * or the laid mass scaled to 1 should the far part's midpoint sums exceed
 * it. */
#define WATER_GAIN(FFTW, REAL)                                                                      \
    do {                                                                                            \
        FFTW##execute_dft_r2c((void *)t->fwd, t->real, t->spec);                                    \
        const REAL *restrict spec = t->spec;                                                        \
        REAL *restrict gain = gain_out;                                                             \
        for (size_t b = 1; b < nb; b++)                                                             \
            gain[b] = (REAL)(exp(lambda * ((double)spec[2 * b] * norm - 1)) / (double)nn);          \
        gain[0] = (REAL)(1.0 / (double)nn);                                                         \
    } while (0)

static void water_gain(const void *self, void *scratch, const struct ct_filter_transform *t, double z,
                       void *gain_out)
{
    const water *w = self;
    size_t nn = w->n * w->n, nb = w->n * (w->n / 2 + 1);
    double laid = fill_kernel(w, scratch, t, z), norm = laid > 1 ? 1 / laid : 1;
    double lambda = w->forward * z / w->cos_w;
    if (w->precision == CT_DOUBLE) WATER_GAIN(fftw_, double);
    else WATER_GAIN(fftwf_, float);
}

static int water_identity(const void *self, double z)
{
    const water *w = self;
    return !(z > 0) || !(w->forward > 0);
}

static ct_status water_scratch_create(const void *self, void **out)
{
    const water *w = self;
    *out = NULL;
    water_scratch *s = calloc(1, sizeof *s);
    /* the far table reaches the box's corner, sqrt(2) N pixels, stretched
     * by up to 1 / cos(theta_w) across */
    if (s) s->far_count = (size_t)(M_SQRT2 * (double)w->n / (w->cos_w * FAR_STEP)) + 3;
    if (!s || !(s->far = malloc(s->far_count * sizeof *s->far))) {
        free(s);
        CT_FAIL(CT_ENOMEM, "water: out of memory");
    }
    return *out = s, CT_OK;
}

static void water_scratch_destroy(void *scratch)
{
    water_scratch *s = scratch;
    if (s) free(s->far);
    free(s);
}

static void water_destroy(void *self)
{
    water *w = self;
    if (w) free(w->g);
    free(w);
}

static const struct ct_filter water_filter = {
    .name = "water",
    .scratch_create = water_scratch_create,
    .scratch_destroy = water_scratch_destroy,
    .identity = water_identity,
    .gain = water_gain,
    .destroy = water_destroy,
};

ct_status ct_filters_add_water(ct_filters *st, double tile, const ct_refraction *light, const ct_water *wat)
{
    CT_TRY(ct_check_water(wat));
    double backscatter = wat->backscatter > 0 ? wat->backscatter : CT_WATER_BACKSCATTER, mu;
    CT_TRY(ct_ff_slope(CT_WATER_PARTICLE_INDEX, backscatter, &mu));
    water *w = calloc(1, sizeof *w);
    if (!w || !(w->g = malloc(2 * TABLE_POINTS * sizeof *w->g))) {
        free(w);
        CT_FAIL(CT_ENOMEM, "water: out of memory");
    }
    w->dg = w->g + TABLE_POINTS;
    w->n = ct_filters_size(st);
    w->precision = ct_filters_precision(st);
    w->pixel = tile / (double)w->n;
    w->backscatter = backscatter;
    w->forward = wat->scattering * (1 - backscatter);
    double sin_w = light->sin_i / light->ior;
    w->cos_w = sqrt(1 - sin_w * sin_w);
    w->toward[0] = light->toward[0], w->toward[1] = light->toward[1];
    if (!(w->toward[0] != 0 || w->toward[1] != 0)) w->toward[0] = 1;  /* overhead: any axis */
    w->ff = ff_make(CT_WATER_PARTICLE_INDEX, mu);
    tabulate(w);
    return ct_filters_add(st, &water_filter, w);
}

/* ------------------------------------------------------ named waters */

/* Petzold 1972 (SIO Ref. 72-78; tabulated in Mobley 1994, Table 3.10),
 * measured in a broad band near 514 nm: total absorption a and scattering
 * b [1/m]. Here b is taken as the particles' at 550 nm and a less pure
 * water's own (Pope and Fry 1997: 0.0565 /m at 550 nm) as the excess; the
 * phase function is the average particle one (B = 0.0183) for all three. */
#define PURE_WATER_ABSORPTION_550 0.0565
static const struct {
    const char *name;
    double a, b;
} presets[] = {
    {"none", 0, 0},
    {"clear", 0.114, 0.037},    /* clear ocean, Bahamas */
    {"coastal", 0.179, 0.219},  /* coastal ocean */
    {"turbid", 0.366, 1.824},   /* turbid harbour, San Diego */
};
#define PRESET_COUNT (sizeof presets / sizeof *presets)

ct_status ct_water_preset(const char *name, ct_water *out)
{
    for (size_t i = 0; name && i < PRESET_COUNT; i++)
        if (!strcmp(name, presets[i].name)) {
            double excess = presets[i].a - PURE_WATER_ABSORPTION_550;
            *out = (ct_water){.scattering = presets[i].b, .absorption = presets[i].b > 0 ? fmax(0, excess) : 0,
                              .backscatter = presets[i].b > 0 ? CT_WATER_BACKSCATTER : 0};
            return CT_OK;
        }
    CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WATER, "water '%s': accepted %s", name ? name : "", ct_water_names());
}

const char *ct_water_names(void) { return "none clear coastal turbid"; }

ct_status ct_check_water(const ct_water *w)
{
    if (!(w->scattering >= 0) || !isfinite(w->scattering))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WATER_SCATTERING, "water scattering %g /m: accepted >= 0", w->scattering);
    if (!(w->absorption >= 0) || !isfinite(w->absorption))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WATER_ABSORPTION, "water absorption %g /m: accepted >= 0", w->absorption);
    if (!(w->backscatter >= 0 && w->backscatter < 0.5))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_BACKSCATTER, "backscatter fraction %g: accepted (0, 0.5)", w->backscatter);
    if (w->backscatter > 0) {
        double mu;
        if (ct_ff_slope(CT_WATER_PARTICLE_INDEX, w->backscatter, &mu) != CT_OK)
            CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_BACKSCATTER, "%s", ct_last_error());
    }
    return CT_OK;
}

double ct_water_scattering_at(const ct_water *w, double wavelength_nm)
{
    return w->scattering * pow(550.0 / wavelength_nm, CT_WATER_SCATTERING_SLOPE);
}
