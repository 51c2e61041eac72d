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
 * periodic grid the slice's pixels are box averages, so the disk's weight
 * on a neighbour is the part of the ellipse's area inside that pixel
 * (exact across each row, 16 chords down it), normalized to 1: a
 * non-negative kernel, so a non-negative slice stays non-negative. (The
 * ellipse's continuous transform 2 J1(s) / s cut at the grid's Nyquist
 * frequency, used before, rings below 0 beside sharp foci: -0.125 at a
 * default 300^2 table's.) The slice's spectrum is multiplied by the
 * kernel's transform, summed row by row for a kernel of up to DIRECT_ROWS
 * rows above its centre, by FFTW (r2c) for a larger one; an ellipse inside
 * its own pixel is the identity, and the slice is left as it is.
 */
#include "screen/sun.h"
#include "core/fft.h"
#include "core/buffers.h"
#include "screen/light.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define ROW_SAMPLES 16  /* the ellipse's chords per pixel row */
#define DIRECT_ROWS 32  /* a kernel reaching fewer rows above its centre is transformed by sums, not FFTW */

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

/* Shared by every thread (read only once made): the plans and the
 * ellipse's semi-axes per meter of depth. */
struct ct_sun_disk {
    size_t n, nh;
    ct_precision precision;  /* of the slices: the transforms match it */
    double pixel;            /* dx [m] */
    double along, across;    /* semi-axes along and across the azimuth, per meter of depth [m/m] */
    double toward[2];        /* the azimuth's unit vector */
    double *cosine, *sine;   /* of 2 pi k / N, k < N */
    void *fwd, *inv;         /* fftw(f)_plan, executed on each scratch's buffers (new-array) */
};

/* One thread's buffers, in the slices' precision: a real array (the
 * kernel, or an unaligned slice's copy), a half spectrum, and the kernel's
 * transform (real: the kernel is centrally symmetric), divided by N^2. */
struct ct_sun_scratch {
    void *real, *spec, *gain;
    double *rows;  /* 3 n + 1: a kernel row's end parts, runs and sum */
    double *sums;  /* DIRECT_ROWS x 2 x nh: each row's cosine and sine sums */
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
    s->pixel = tile / (double)n;
    disk_axes(light, radius_deg, &s->along, &s->across);
    s->toward[0] = light->toward[0];
    s->toward[1] = light->toward[1];
    s->cosine = malloc(2 * n * sizeof *s->cosine);
    ct_status st = s->cosine ? plan_pair(s, ct_fftw_flags(effort)) : ct_fail(CT_ENOMEM, "sun: out of memory");
    if (st != CT_OK) {
        ct_sun_disk_destroy(s);
        return st;
    }
    s->sine = s->cosine + n;
    for (size_t k = 0; k < n; k++) {
        double t = CT_TWO_PI * (double)k / (double)n;
        s->cosine[k] = cos(t), s->sine[k] = sin(t);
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
    free(s->cosine);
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
    s->gain = ct_alloc_big(d->n * d->nh * e);
    s->rows = malloc((3 * d->n + 1) * sizeof *s->rows);
    s->sums = malloc(DIRECT_ROWS * 2 * d->nh * sizeof *s->sums);
    if (!s->real || !s->spec || !s->gain || !s->rows || !s->sums) {
        ct_sun_scratch_destroy(s);
        CT_FAIL(CT_ENOMEM, "sun: out of memory");
    }
    return *out = s, CT_OK;
}

void ct_sun_scratch_destroy(ct_sun_scratch *s)
{
    if (!s) return;
    ct_free_big(s->real), ct_free_big(s->spec), ct_free_big(s->gain);
    free(s->rows), free(s->sums);
    free(s);
}

/* The ellipse at one depth in pixel units: the points p with
 * al x^2 + 2 be x y + ga y^2 <= 1 (al = ux^2/A^2 + uy^2/B^2, be = ux uy
 * (1/A^2 - 1/B^2), ga = uy^2/A^2 + ux^2/B^2, A and B its semi-axes along
 * u and across); the chord at height y is centred on -be y / al with the
 * half-width sqrt(al - y^2 / (A B)^2) / al, and rows reach |y| <= ey. */
typedef struct {
    double al, be, inv_ab2;
    double ex, ey;  /* half extents along x and y [pixels] */
} ellipse;

static ellipse ellipse_at(const ct_sun_disk *d, double z)
{
    double a = fabs(z) * d->along / d->pixel, b = fabs(z) * d->across / d->pixel;
    double ux = d->toward[0], uy = d->toward[1];
    ellipse e;
    e.al = ux * ux / (a * a) + uy * uy / (b * b);
    e.be = ux * uy * (1 / (a * a) - 1 / (b * b));
    e.inv_ab2 = 1 / (a * a * b * b);
    e.ex = sqrt(a * a * ux * ux + b * b * uy * uy);
    e.ey = sqrt(a * a * uy * uy + b * b * ux * ux);
    return e;
}

static long wrap(long i, long n) { return ((i % n) + n) % n; }

/* Adds the length of [x0, x1] inside each pixel [i - 1/2, i + 1/2] of a
 * periodic row of n, times w: the end pixels' parts into row, the whole
 * pixels between as a +w / -w pair into run (summed afterwards). */
static void add_chord(double x0, double x1, double w, long n, double *row, double *run)
{
    double turns = floor((x1 - x0) / (double)n);  /* whole turns of a chord longer than the tile */
    if (turns > 0) run[0] += turns * w, run[n] -= turns * w, x1 -= turns * (double)n;
    long i0 = (long)floor(x0 + 0.5), i1 = (long)floor(x1 + 0.5);
    if (i0 == i1) {
        row[wrap(i0, n)] += (x1 - x0) * w;
        return;
    }
    row[wrap(i0, n)] += ((double)i0 + 0.5 - x0) * w;
    row[wrap(i1, n)] += (x1 - ((double)i1 - 0.5)) * w;
    if (i1 - i0 < 2) return;
    long a = wrap(i0 + 1, n), b = wrap(i1, n);  /* whole pixels a .. b - 1, wrapping past n */
    run[a] += w, run[b] -= w;
    if (a > b) run[0] += w;
}

/* Pixel row j of the kernel (rows wrap onto j mod n): the ellipse's area
 * inside each pixel, into out (n doubles). Down the row the chords are
 * taken at y = ey sin t, midpoints of ROW_SAMPLES equal steps of t, each
 * weighted by its dy = ey cos t dt: the chord's square-root ends at the
 * ellipse's top and bottom become smooth in t. */
static void kernel_row(const ellipse *e, long j, long n, double *row, double *run, double *out)
{
    memset(row, 0, (size_t)n * sizeof *row);
    memset(run, 0, (size_t)(n + 1) * sizeof *run);
    double y0 = fmax((double)j - 0.5, -e->ey), y1 = fmin((double)j + 0.5, e->ey);
    double t0 = asin(fmax(-1, y0 / e->ey)), t1 = asin(fmin(1, y1 / e->ey)), dt = (t1 - t0) / ROW_SAMPLES;
    for (int k = 0; y0 < y1 && k < ROW_SAMPLES; k++) {
        double t = t0 + (k + 0.5) * dt, y = e->ey * sin(t), disc = e->al - y * y * e->inv_ab2;
        if (disc <= 0) continue;
        double c = -e->be * y / e->al, h = sqrt(disc) / e->al;
        add_chord(c - h, c + h, e->ey * cos(t) * dt, n, row, run);
    }
    double sum = 0;
    for (long i = 0; i < n; i++) sum += run[i], out[i] = row[i] + sum;
}

/* Adds the kernel's pixel row j (wrapped onto row j mod n) into real. */
#define ADD_ROW(REAL)                                                               \
    do {                                                                            \
        REAL *dst = (REAL *)s->real + (size_t)wrap(j, (long)n) * n;                 \
        for (size_t i = 0; i < n; i++) dst[i] += (REAL)out[i];                      \
    } while (0)

/* The kernel, unnormalized, into the scratch's real array (zero outside its
 * rows); returns its sum. */
static double fill_kernel(const ct_sun_disk *d, ct_sun_scratch *s, const ellipse *e)
{
    size_t n = d->n, bytes = n * n * (d->precision == CT_DOUBLE ? sizeof(double) : sizeof(float));
    double *row = s->rows, *run = row + n, *out = run + n + 1, total = 0;
    memset(s->real, 0, bytes);
    long reach = (long)ceil(e->ey - 0.5);
    for (long j = -reach; j <= reach; j++) {
        kernel_row(e, j, (long)n, row, run, out);
        for (size_t i = 0; i < n; i++) total += out[i];
        if (d->precision == CT_DOUBLE) ADD_ROW(double);
        else ADD_ROW(float);
    }
    return total;
}

/* The kernel's transform, its real part divided by its sum and by the N^2
 * of the pair; the mean's gain exactly 1 / N^2. */
#define KERNEL_GAIN(FFTW, REAL)                                                     \
    do {                                                                            \
        FFTW##execute_dft_r2c(d->fwd, s->real, s->spec);                            \
        const REAL *restrict spec = s->spec;                                        \
        REAL *restrict gain = s->gain, g = (REAL)(1.0 / (total * (double)nn));      \
        for (size_t b = 0; b < n * nh; b++) gain[b] = spec[2 * b] * g;              \
        gain[0] = (REAL)(1.0 / (double)nn);                                         \
    } while (0)

/* r2c, multiply by the gain, c2r. A slice aligned as FFTW planned (the
 * library's own buffers are) is transformed where it lies (an out-of-place
 * r2c leaves its input alone); any other goes through the real array.
 * Non-negative weights on a non-negative slice give >= 0 exactly, so what
 * comes back below 0 is the transforms' rounding (~1e-6 in float where
 * rays left a pixel dark): it is set to 0. */
#define SUN_FILTER(FFTW, REAL)                                                      \
    do {                                                                            \
        REAL *in = slice;                                                           \
        int direct = FFTW##alignment_of(in) == FFTW##alignment_of(s->real);         \
        if (!direct) memcpy(s->real, slice, nn * sizeof(REAL)), in = s->real;       \
        FFTW##execute_dft_r2c(d->fwd, in, s->spec);                                 \
        REAL *restrict spec = s->spec;                                              \
        const REAL *restrict gain = s->gain;                                        \
        for (size_t b = 0; b < n * nh; b++) spec[2 * b] *= gain[b], spec[2 * b + 1] *= gain[b]; \
        FFTW##execute_dft_c2r(d->inv, s->spec, in);                                 \
        for (size_t i = 0; i < nn; i++) in[i] = in[i] < 0 ? 0 : in[i];              \
        if (!direct) memcpy(slice, s->real, nn * sizeof(REAL));                     \
    } while (0)

/* A small kernel's transform by sums, row by row: with w(a, b) its
 * weights and C_b, S_b the cosine and sine sums of row b over a at bin i,
 * the real transform at (i, j) is C_0 + 2 sum_{b >= 1} (C_b cos - S_b sin)
 * (2 pi b j / N), the rows below the centre being those above mirrored
 * (the kernel is centrally symmetric). Returns the kernel's sum. */
static double row_sums(const ct_sun_disk *d, ct_sun_scratch *s, const ellipse *e, long reach)
{
    size_t n = d->n, nh = d->nh;
    double *row = s->rows, *run = row + n, *out = run + n + 1;
    memset(s->sums, 0, (size_t)(reach + 1) * 2 * nh * sizeof *s->sums);
    for (long b = 0; b <= reach; b++) {
        kernel_row(e, b, (long)n, row, run, out);
        double *c = s->sums + (size_t)b * 2 * nh, *sn = c + nh;
        for (size_t x = 0; x < n; x++) {
            if (out[x] == 0) continue;
            size_t k = 0;  /* x i mod N */
            for (size_t i = 0; i < nh; i++) {
                c[i] += out[x] * d->cosine[k], sn[i] += out[x] * d->sine[k];
                k += x, k -= k >= n ? n : 0;
            }
        }
    }
    double total = s->sums[0];
    for (long b = 1; b <= reach; b++) total += 2 * s->sums[(size_t)b * 2 * nh];
    return total;
}

#define SUMS_GAIN(REAL)                                                             \
    do {                                                                            \
        REAL *gain = s->gain;                                                       \
        double *g = s->rows, scale = 1.0 / (total * (double)nn);                    \
        for (size_t j = 0; j < n; j++) {                                            \
            memcpy(g, s->sums, nh * sizeof *g);                                     \
            for (long b = 1; b <= reach; b++) {                                     \
                size_t k = (size_t)b * j % n;                                       \
                const double *c = s->sums + (size_t)b * 2 * nh, *sn = c + nh;       \
                double cb = 2 * d->cosine[k], sb = 2 * d->sine[k];                  \
                for (size_t i = 0; i < nh; i++) g[i] += c[i] * cb - sn[i] * sb;     \
            }                                                                       \
            for (size_t i = 0; i < nh; i++) gain[j * nh + i] = (REAL)(g[i] * scale); \
        }                                                                           \
        gain[0] = (REAL)(1.0 / (double)nn);                                         \
    } while (0)

/* At the surface, and while the disk's image lies inside its own pixel,
 * the kernel is the identity; else *e is the image. */
static int disk_is_identity(const ct_sun_disk *d, double z, ellipse *e)
{
    if (z == 0) return 1;
    *e = ellipse_at(d, z);
    return e->ex <= 0.5 && e->ey <= 0.5;
}

CT_HOT static void sun_disk_apply_cloned(const ct_sun_disk *d, ct_sun_scratch *s, double z, void *slice)
{
    size_t n = d->n, nh = d->nh, nn = n * n;
    ellipse e;
    if (disk_is_identity(d, z, &e)) return;
    long reach = (long)ceil(e.ey - 0.5);     /* rows above the centre */
    int sums = reach < DIRECT_ROWS;
    double total = sums ? row_sums(d, s, &e, reach) : fill_kernel(d, s, &e);
    if (d->precision == CT_DOUBLE) {
        if (sums) SUMS_GAIN(double);
        else KERNEL_GAIN(fftw_, double);
        SUN_FILTER(fftw_, double);
    } else {
        if (sums) SUMS_GAIN(float);
        else KERNEL_GAIN(fftwf_, float);
        SUN_FILTER(fftwf_, float);
    }
}

size_t ct_sun_disk_reach(const ct_sun_disk *d, double z, int transposed)
{
    ellipse e;
    return disk_is_identity(d, z, &e) ? 0 : (size_t)ceil((transposed ? e.ex : e.ey) - 0.5);
}

/* out[x] += w src[x - i] around the periodic row: the convolution's term
 * of the kernel's weight w at column offset i (apart arrays: the loops
 * vectorize). */
#define ADD_SHIFTED(NAME, REAL)                                                                      \
    CT_INLINE void NAME(double *restrict out, const REAL *restrict src, size_t n, size_t i, double w) \
    {                                                                                               \
        for (size_t x = 0; x < i; x++) out[x] += w * (double)src[x + n - i];                        \
        for (size_t x = i; x < n; x++) out[x] += w * (double)src[x - i];                            \
    }
ADD_SHIFTED(add_shifted_float, float)
ADD_SHIFTED(add_shifted_double, double)

/* out[x] = sum over the kernel's weights w(j, i) of w(j, i) slice(y - j,
 * x - i) / their sum, the kernel's rows made as the transform's are;
 * transposed, out[x] = the same at (x, y) from the transposed slice:
 * w(j, i) slice'(y - i, x - j). */
CT_HOT static void disk_row_cloned(const ct_sun_disk *d, ct_sun_scratch *s, const ellipse *e, const void *slice,
                                   size_t y, int transposed, double *out)
{
    long n = (long)d->n;
    long reach = (long)ceil(e->ey - 0.5), wide = (long)ceil(e->ex - 0.5);
    double *row = s->rows, *run = row + n, *w = run + n + 1, total = 0;
    memset(out, 0, (size_t)n * sizeof *out);
    /* the columns of the ellipse's box only: past it a row's running sum
     * leaves rounding residue (1e-17), and transposed those columns are
     * rows the beams did not draw */
    long first = 2 * wide + 1 < n ? -wide : 0, last = 2 * wide + 1 < n ? wide : n - 1;
    for (long j = -reach; j <= reach; j++) {
        kernel_row(e, j, n, row, run, w);
        for (long k = first; k <= last; k++) {
            long i = wrap(k, n);
            if (w[i] == 0) continue;
            total += w[i];
            size_t src = (size_t)wrap((long)y - (transposed ? i : j), n) * (size_t)n;
            size_t shift = (size_t)(transposed ? wrap(j, n) : i);
            if (d->precision == CT_DOUBLE) add_shifted_double(out, (const double *)slice + src, (size_t)n, shift, w[i]);
            else add_shifted_float(out, (const float *)slice + src, (size_t)n, shift, w[i]);
        }
    }
    for (long x = 0; x < n; x++) out[x] /= total;
}

int ct_sun_disk_row(const ct_sun_disk *d, ct_sun_scratch *s, double z, const void *slice, size_t y, int transposed,
                    double *out)
{
    ellipse e;
    if (disk_is_identity(d, z, &e)) return 0;
    disk_row_cloned(d, s, &e, slice, y, transposed, out);
    return 1;
}

/* The clones of a non-static function would be exported whatever the
 * visibility (GCC 12): the entry point is a plain function. */
void ct_sun_disk_apply(const ct_sun_disk *d, ct_sun_scratch *s, double z, ct_precision prec, void *slice)
{
    (void)prec;  /* the disk was made for the slices' precision */
    sun_disk_apply_cloned(d, s, z, slice);
}
