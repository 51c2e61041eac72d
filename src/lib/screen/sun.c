/*
 * sun.c -- the sun: its light refracted into the water, and its disk.
 *
 * Direction (docs/physics.md, "Oblique sun"). Elevation e above the
 * horizon, azimuth a toward the sun from +x toward +y; incidence
 * theta_i = 90 - e. The light travels along d = (-cos e cos a, -cos e sin a,
 * sin e) in (x, y, depth). A facet of slope g = grad h has the unit normal
 * (-g_x, -g_y, -1) / |.| toward the air; Snell in vector form gives the
 * refracted direction, followed to the plane at depth z. The facet
 * intercepts sin e - cos e (cos a, sin a) . g of the power per unit
 * horizontal area (sin e for a flat surface): relative to flat that is
 * 1 - cot e (cos a, sin a) . g, exactly 1 overhead, mean 1 on a periodic
 * tile, <= 0 where a facet faces away from the sun (the model then fails:
 * waves shadow each other).
 *
 * Disk. Sunlight is incoherent across the disk, so the intensity is the
 * average of the point-sun results over the disk's directions; a small
 * change of direction only shifts the pattern by z times the change of the
 * refracted lateral travel (tilt invariance), so the average is the slice
 * convolved with the disk's image on the plane at depth z: overhead a
 * circle of radius z tan(asin(sin rho / n)), obliquely an ellipse whose
 * semi-axes are half the exact travel between the disk's opposite edges
 * (along the azimuth) and the travel of its side edges (across). On the
 * periodic grid the convolution is a multiplication of the slice's spectrum
 * by the ellipse's transform 2 J1(s) / s, s = z sqrt((A q.u)^2 + (B q.v)^2),
 * tabulated per depth on a fine grid and interpolated linearly; the mean
 * (q = 0) is kept.
 */
#include "internal.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define RADIAL_STEPS 8  /* table points per wave-number step 2 pi / L */

static double radians(double deg) { return deg * (CT_PI / 180.0); }

ct_status ct_check_sun(const ct_sun *sun)
{
    if (!(sun->zenith_deg >= 0) || !(sun->zenith_deg < 90))
        CT_FAIL(CT_EINVAL, "sun elevation %g degrees: accepted above 0 (the horizon) up to 90 (overhead)",
                90 - sun->zenith_deg);
    if (!isfinite(sun->azimuth_deg)) CT_FAIL(CT_EINVAL, "sun azimuth %g degrees: must be finite", sun->azimuth_deg);
    if (!(sun->radius_deg >= 0) || !(sun->radius_deg <= CT_SUN_MAX_RADIUS))
        CT_FAIL(CT_EINVAL, "sun radius %g degrees: accepted 0 (a point: a plane wave) to %g (the real sun: %g)",
                sun->radius_deg, CT_SUN_MAX_RADIUS, CT_SUN_RADIUS);
    if (!(sun->zenith_deg + sun->radius_deg < 90))
        CT_FAIL(CT_EINVAL, "sun elevation %g degrees with radius %g: part of the disk is below the horizon",
                90 - sun->zenith_deg, sun->radius_deg);
    return CT_OK;
}

double ct_fresnel_transmittance(double cos_i, double ior)
{
    double sin_t = sqrt(fmax(0, 1 - cos_i * cos_i)) / ior, cos_t = sqrt(fmax(0, 1 - sin_t * sin_t));
    double rs = (cos_i - ior * cos_t) / (cos_i + ior * cos_t), rp = (cos_t - ior * cos_i) / (cos_t + ior * cos_i);
    return 1 - 0.5 * (rs * rs + rp * rp);
}

void ct_refraction_init(ct_refraction *r, const ct_sun *sun, double ior, int fresnel)
{
    /* from the zenith angle, so that overhead is exact: cos e = sin 0 = 0 */
    double ti = radians(sun->zenith_deg), a = radians(sun->azimuth_deg);
    double sin_e = cos(ti), cos_e = sin(ti);
    r->elevation_deg = 90 - sun->zenith_deg;
    r->toward[0] = sun->azimuth_deg == 0 ? 1 : cos(a);
    r->toward[1] = sun->azimuth_deg == 0 ? 0 : sin(a);
    r->d[0] = -cos_e * r->toward[0];
    r->d[1] = -cos_e * r->toward[1];
    r->d[2] = sin_e;
    r->eta = 1.0 / ior;
    r->ior = ior;
    r->sin_i = cos_e;
    r->cot_e = cos_e / sin_e;
    double sin_t = cos_e / ior, tan_t = sin_t / sqrt(1 - sin_t * sin_t);
    r->flat[0] = -tan_t * r->toward[0];
    r->flat[1] = -tan_t * r->toward[1];
    r->fresnel = fresnel;
    r->t_flat = ct_fresnel_transmittance(sin_e, ior);
}

void ct_refract(const ct_refraction *r, double gx, double gy, double *tx, double *ty, double *power)
{
    double norm = sqrt(1 + gx * gx + gy * gy), inv = 1.0 / norm;
    double nx = -gx * inv, ny = -gy * inv, nz = -inv;                      /* toward the air */
    double c1 = -(nx * r->d[0] + ny * r->d[1] + nz * r->d[2]);             /* cos of incidence */
    double c2 = sqrt(fmax(0, 1 - r->eta * r->eta * (1 - c1 * c1)));        /* cos of refraction */
    double f = r->eta * c1 - c2;
    double t0 = r->eta * r->d[0] + f * nx, t1 = r->eta * r->d[1] + f * ny, t2 = r->eta * r->d[2] + f * nz;
    *tx = t0 / t2;
    *ty = t1 / t2;
    *power = 1 - r->cot_e * (r->toward[0] * gx + r->toward[1] * gy);
    if (r->fresnel) *power *= ct_fresnel_transmittance(c1, r->ior) / r->t_flat;
}

double ct_slope_toward(const ct_refraction *r, double gx, double gy)
{
    return r->toward[0] * gx + r->toward[1] * gy;
}

double ct_shadow_elevation(const ct_refraction *r, const double *gx, const double *gy, size_t count)
{
    double steepest = 0;
    for (size_t i = 0; i < count; i++) steepest = fmax(steepest, ct_slope_toward(r, gx[i], gy[i]));
    return atan(steepest) * (180.0 / CT_PI);
}

/* --------------------------------------------------------------- disk */

/* Shared by every thread (read only once made): the plans and, per bin of
 * the half spectrum, the ellipse's s / (z dk axis) in table steps. */
struct ct_sun_disk {
    size_t n, nh, table_len;
    ct_precision precision;  /* of the slices: the transforms match it */
    double dk;
    double axis;        /* the larger semi-axis per meter of depth [m/m] */
    double *radius;
    void *fwd, *inv;    /* fftw(f)_plan, executed on each scratch's buffers (new-array) */
};

/* One thread's buffers: the slice and its half spectrum, in the slices'
 * precision. */
struct ct_sun_scratch {
    void *real, *spec;
    double *table;
};

/* Lateral travel per meter of depth under a flat surface at incidence ti
 * (radians, signed: negative tilts toward the other side). */
static double flat_travel(double ti, double ior)
{
    double s = sin(ti) / ior;
    return s / sqrt(1 - s * s);
}

/* The disk's image per meter of depth: semi-axes along the azimuth (a) and
 * across it (b), exact at the disk's four extreme directions. */
static void disk_axes(const ct_refraction *r, double radius_deg, double *a, double *b)
{
    double rho = radians(radius_deg), ti = asin(fmin(1, r->sin_i));
    *a = 0.5 * (flat_travel(ti + rho, r->ior) - flat_travel(ti - rho, r->ior));
    double s2 = r->sin_i * r->sin_i * cos(rho) * cos(rho) + sin(rho) * sin(rho);
    *b = sin(rho) / sqrt(r->ior * r->ior - s2);
}

/* Plans the r2c / c2r pair in the slices' precision on scratch arrays. */
static ct_status plan_pair(ct_sun_disk *s, unsigned flags)
{
    size_t n = s->n, e = s->precision == CT_DOUBLE ? sizeof(double) : sizeof(float);
    void *real = fftw_malloc(n * n * e), *spec = fftw_malloc(2 * n * s->nh * e);  /* MEASURE overwrites them */
    if (!real || !spec) {
        fftw_free(real), fftw_free(spec);
        CT_FAIL(CT_ENOMEM, "sun: out of memory");
    }
    if (s->precision == CT_DOUBLE) {
        s->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, real, spec, flags);
        s->inv = fftw_plan_dft_c2r_2d((int)n, (int)n, spec, real, flags);
    } else {
        s->fwd = fftwf_plan_dft_r2c_2d((int)n, (int)n, real, spec, flags);
        s->inv = fftwf_plan_dft_c2r_2d((int)n, (int)n, spec, real, flags);
    }
    fftw_free(real), fftw_free(spec);
    if (!s->fwd || !s->inv) CT_FAIL(CT_EFFTW, "sun: FFTW could not plan %zu x %zu", n, n);
    return CT_OK;
}

ct_status ct_sun_disk_create(size_t n, double tile, const ct_refraction *light, double radius_deg,
                             ct_precision precision, ct_fft_effort effort, ct_sun_disk **out)
{
    *out = NULL;
    if (n < 2 || n > CT_MAX_N) CT_FAIL(n > CT_MAX_N ? CT_ELIMIT : CT_EINVAL, "sun: N = %zu: accepted 2 .. %d", n, CT_MAX_N);
    if (!(radius_deg > 0) || !(radius_deg <= CT_SUN_MAX_RADIUS))
        CT_FAIL(CT_EINVAL, "sun radius %g degrees: accepted 0 (a point source) to %g", radius_deg, CT_SUN_MAX_RADIUS);
    ct_sun_disk *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "sun: out of memory");
    s->n = n;
    s->nh = n / 2 + 1;
    s->precision = precision;
    s->dk = CT_TWO_PI / tile;
    double a, b;
    disk_axes(light, radius_deg, &a, &b);
    s->axis = fmax(a, b);
    /* a bin's radius is at most |(l, m)| <= sqrt(2) N / 2 steps (the axes
     * are scaled by at most 1): the table ends past it */
    s->table_len = (size_t)(RADIAL_STEPS * 0.7072 * (double)n) + 4;
    s->radius = malloc(n * s->nh * sizeof *s->radius);
    ct_status st = s->radius ? plan_pair(s, ct_fftw_flags(effort)) : ct_fail(CT_ENOMEM, "sun: out of memory");
    if (st != CT_OK) {
        ct_sun_disk_destroy(s);
        return st;
    }
    /* bin (l, m) in grid steps, signed l: s / (z dk axis) = |(a/axis q.u, b/axis q.v)| */
    double ua = light->toward[0], ub = light->toward[1], fa = a / s->axis, fb = b / s->axis;
    for (size_t j = 0; j < n; j++) {
        double l = j <= n / 2 ? (double)j : (double)j - (double)n;
        for (size_t i = 0; i < s->nh; i++) {
            double m = (double)i, along = fa * (m * ua + l * ub), across = fb * (-m * ub + l * ua);
            s->radius[j * s->nh + i] = sqrt(along * along + across * across) * RADIAL_STEPS;
        }
    }
    return *out = s, CT_OK;
}

void ct_sun_disk_destroy(ct_sun_disk *s)
{
    if (!s) return;
    void *plans[] = {s->fwd, s->inv};
    for (size_t i = 0; i < 2; i++) {
        if (!plans[i]) continue;
        if (s->precision == CT_DOUBLE) fftw_destroy_plan(plans[i]);
        else fftwf_destroy_plan(plans[i]);
    }
    free(s->radius);
    free(s);
}

ct_status ct_sun_scratch_create(const ct_sun_disk *d, ct_sun_scratch **out)
{
    *out = NULL;
    ct_sun_scratch *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "sun: out of memory");
    size_t e = d->precision == CT_DOUBLE ? sizeof(double) : sizeof(float);
    s->real = ct_alloc_big(d->n * d->n * e);
    s->spec = ct_alloc_big(2 * d->n * d->nh * e);
    s->table = malloc(d->table_len * sizeof *s->table);
    if (!s->real || !s->spec || !s->table) {
        ct_sun_scratch_destroy(s);
        CT_FAIL(CT_ENOMEM, "sun: out of memory");
    }
    return *out = s, CT_OK;
}

void ct_sun_scratch_destroy(ct_sun_scratch *s)
{
    if (!s) return;
    ct_free_big(s->real), ct_free_big(s->spec);
    free(s->table);
    free(s);
}

/* 2 J1(x) / x, continuous at 0. */
static double airy(double x) { return fabs(x) < 1e-8 ? 1.0 - x * x / 8 : 2.0 * j1(x) / x; }

/* The spectrum times the disk's transform (with the 1/N^2 of the pair).
 * The radii stay inside the table (ct_sun_disk_create), so every lookup
 * is in bounds without a test, and the loop vectorizes (gathers). */
#define SUN_MULTIPLY(REAL)                                                                 \
    do {                                                                                   \
        REAL *restrict spec = s->spec;                                                     \
        const double *restrict radius = d->radius, *restrict table = s->table;            \
        for (size_t b = 0; b < n * nh; b++) {                                              \
            double u = radius[b];                                                          \
            size_t t = (size_t)u;  /* u >= 0: the floor */                                 \
            double w = u - (double)t;                                                      \
            REAL m = (REAL)((table[t] * (1 - w) + table[t + 1] * w) * scale);              \
            spec[2 * b] *= m;                                                              \
            spec[2 * b + 1] *= m;                                                          \
        }                                                                                  \
    } while (0)

/* r2c, multiply, c2r. A slice aligned as FFTW planned (the library's own
 * buffers are) is transformed where it lies (an out-of-place r2c leaves
 * its input alone); any other goes through the scratch copy. */
#define SUN_FILTER(FFTW, REAL)                                                           \
    do {                                                                                 \
        REAL *in = slice;                                                                \
        int direct = FFTW##alignment_of(in) == FFTW##alignment_of(s->real);              \
        if (!direct) memcpy(s->real, slice, nn * sizeof(REAL)), in = s->real;            \
        FFTW##execute_dft_r2c(d->fwd, in, s->spec);                                      \
        SUN_MULTIPLY(REAL);                                                              \
        FFTW##execute_dft_c2r(d->inv, s->spec, in);                                      \
        if (!direct) memcpy(slice, s->real, nn * sizeof(REAL));                          \
    } while (0)

CT_HOT static void sun_disk_apply_cloned(const ct_sun_disk *d, ct_sun_scratch *s, double z, ct_precision prec, void *slice)
{
    size_t n = d->n, nh = d->nh, nn = n * n;
    double r = fabs(z) * d->axis;
    if (r * d->dk * (double)n < 1e-3) return;  /* far below a pixel: nothing to blur */
    double dq = d->dk / RADIAL_STEPS, scale = 1.0 / (double)nn;
    for (size_t t = 0; t < d->table_len; t++) s->table[t] = airy((double)t * dq * r);
    (void)prec;  /* the disk was made for the slices' precision */
    if (d->precision == CT_DOUBLE) SUN_FILTER(fftw_, double);
    else SUN_FILTER(fftwf_, float);
}

/* The clones of a non-static function would be exported whatever the
 * visibility (GCC 12): the entry point is a plain function. */
void ct_sun_disk_apply(const ct_sun_disk *d, ct_sun_scratch *s, double z, ct_precision prec, void *slice)
{
    sun_disk_apply_cloned(d, s, z, prec, slice);
}
