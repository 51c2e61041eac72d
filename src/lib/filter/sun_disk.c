/*
 * sun_disk.c -- the sun's disk, a per-depth filter (filter.h).
 *
 * Sunlight is incoherent across the disk, so the intensity is the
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
 * default 300^2 table's.) The gain is the kernel's transform, summed row
 * by row for a kernel of up to DIRECT_ROWS rows above its centre, by the
 * stage's r2c for a larger one; an ellipse inside its own pixel is the
 * identity, and the slice is left as it is. A row of the result is also
 * summed directly from the rows the kernel reaches (sections).
 */
#include "filter/filter.h"
#include "screen/light.h"
#include "core/base.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define ROW_SAMPLES 16  /* the ellipse's chords per pixel row */
#define DIRECT_ROWS 32  /* a kernel reaching fewer rows above its centre is transformed by sums, not FFTW */


static double radians(double deg) { return deg * (CT_PI / 180.0); }

/* Shared by every thread (read only once made): the ellipse's semi-axes
 * per meter of depth. */
typedef struct sun_disk {
    size_t n, nh;
    ct_precision precision;  /* of the slices: the transforms match it */
    double pixel;            /* dx [m] */
    double along, across;    /* semi-axes along and across the azimuth, per meter of depth [m/m] */
    double toward[2];        /* the azimuth's unit vector */
    int within_pixel;        /* an image inside its pixel blurs by its moments (else: the identity) */
    double *cosine, *sine;   /* of 2 pi k / N, k < N */
} sun_disk;

/* One thread's buffers besides the stage's. */
typedef struct sun_scratch {
    double *rows;  /* 3 n + 1: a kernel row's end parts, runs and sum */
    double *sums;  /* DIRECT_ROWS x 2 x nh: each row's cosine and sine sums */
} sun_scratch;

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

/* The ellipse at one depth in pixel units: the points p with
 * al x^2 + 2 be x y + ga y^2 <= 1 (al = ux^2/A^2 + uy^2/B^2, be = ux uy
 * (1/A^2 - 1/B^2), ga = uy^2/A^2 + ux^2/B^2, A and B its semi-axes along
 * u and across); the chord at height y is centred on -be y / al with the
 * half-width sqrt(al - y^2 / (A B)^2) / al, and rows reach |y| <= ey. */
typedef struct {
    double al, be, inv_ab2;
    double ex, ey;  /* half extents along x and y [pixels] */
} ellipse;

static ellipse ellipse_at(const sun_disk *d, double z)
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
        REAL *dst = (REAL *)t->real + (size_t)wrap(j, (long)n) * n;                 \
        for (size_t i = 0; i < n; i++) dst[i] += (REAL)out[i];                      \
    } while (0)

/* The kernel, unnormalized, into the transform's real array (zero outside its
 * rows); returns its sum. */
static double fill_kernel(const sun_disk *d, sun_scratch *s, const struct ct_filter_transform *t, const ellipse *e)
{
    size_t n = d->n, bytes = n * n * (d->precision == CT_DOUBLE ? sizeof(double) : sizeof(float));
    double *row = s->rows, *run = row + n, *out = run + n + 1, total = 0;
    memset(t->real, 0, bytes);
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
        FFTW##execute_dft_r2c((void *)t->fwd, t->real, t->spec);                    \
        const REAL *restrict spec = t->spec;                                        \
        REAL *restrict gain = gain_out, g = (REAL)(1.0 / (total * (double)nn));     \
        if (multiply)                                                               \
            for (size_t b = 1; b < n * nh; b++) gain[b] *= spec[2 * b] * g * (REAL)nn; \
        else                                                                        \
            for (size_t b = 0; b < n * nh; b++) gain[b] = spec[2 * b] * g;          \
        gain[0] = (REAL)(1.0 / (double)nn); /* every gain's mean is 1 */            \
    } while (0)

/* A small kernel's transform by sums, row by row: with w(a, b) its
 * weights and C_b, S_b the cosine and sine sums of row b over a at bin i,
 * the real transform at (i, j) is C_0 + 2 sum_{b >= 1} (C_b cos - S_b sin)
 * (2 pi b j / N), the rows below the centre being those above mirrored
 * (the kernel is centrally symmetric). Returns the kernel's sum. */
static double row_sums(const sun_disk *d, sun_scratch *s, const ellipse *e, long reach)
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
        REAL *gain = gain_out;                                                      \
        double *g = s->rows, scale = 1.0 / (total * (double)nn);                    \
        for (size_t j = 0; j < n; j++) {                                            \
            memcpy(g, s->sums, nh * sizeof *g);                                     \
            for (long b = 1; b <= reach; b++) {                                     \
                size_t k = (size_t)b * j % n;                                       \
                const double *c = s->sums + (size_t)b * 2 * nh, *sn = c + nh;       \
                double cb = 2 * d->cosine[k], sb = 2 * d->sine[k];                  \
                for (size_t i = 0; i < nh; i++) g[i] += c[i] * cb - sn[i] * sb;     \
            }                                                                       \
            if (multiply)                                                           \
                for (size_t i = 0; i < nh; i++) gain[j * nh + i] *= (REAL)(g[i] * scale * (double)nn); \
            else                                                                    \
                for (size_t i = 0; i < nh; i++) gain[j * nh + i] = (REAL)(g[i] * scale); \
        }                                                                           \
        gain[0] = (REAL)(1.0 / (double)nn); /* every gain's mean is 1 */            \
    } while (0)

/* Whether the disk's image at depth z lies inside its own pixel (where
 * the areas' kernel is the identity) -- within_pixel: reaches no further
 * than MOMENTS_REACH pixels, where the moments' kernel serves; *e is the
 * image (z != 0). (ct_sun_disk_within_pixel() asks the first.) */
#define MOMENTS_REACH 1.0
static int inside_pixel(const sun_disk *d, double z, ellipse *e)
{
    if (z == 0) return 1;
    *e = ellipse_at(d, z);
    double reach = d->within_pixel ? MOMENTS_REACH : 0.5;
    return e->ex <= reach && e->ey <= reach;
}

/* At the surface, and (unless within_pixel) while the image lies inside
 * its own pixel, the filter is the identity. */
static int disk_is_identity(const sun_disk *d, double z, ellipse *e)
{
    return z == 0 || (inside_pixel(d, z, e) && !d->within_pixel);
}

/* within_pixel, an image reaching no further than MOMENTS_REACH: a 3 x 3
 * kernel with the image's second moments (a uniform ellipse's covariance
 * is A^2 / 4 along its axis and B^2 / 4 across, in pixels^2): w(+-1, 0) =
 * wx, w(0, +-1) = wy, w(1, 1) = w(-1, -1) = up, w(1, -1) = w(-1, 1) =
 * down, the rest at the centre. Its variance is the disk's, where the
 * areas' kernel gives none inside a pixel and adds a pixel's 1/12 an axis
 * beyond (on a disk of radius 1 pixel, a third more than the disk's 1/4):
 * measured on a rough map's sunlight, the error of a sun disk on the
 * pixels' means at 0.4 m fell from 0.0136 (none) to 0.0038. Non-negative:
 * each weight is at most 1/8, the centre at least 1/2. */
typedef struct {
    double wx, wy, up, down, centre;
} moments;

static moments moments_of(const sun_disk *d, double z)
{
    double a = fabs(z) * d->along / d->pixel, b = fabs(z) * d->across / d->pixel;
    double ux = d->toward[0], uy = d->toward[1];
    double sxx = 0.25 * (a * a * ux * ux + b * b * uy * uy), syy = 0.25 * (a * a * uy * uy + b * b * ux * ux);
    double sxy = 0.25 * (a * a - b * b) * ux * uy;
    moments m = {.up = 0.5 * fmax(sxy, 0), .down = 0.5 * fmax(-sxy, 0)};
    m.wx = fmax(0.5 * sxx - m.up - m.down, 0), m.wy = fmax(0.5 * syy - m.up - m.down, 0);
    m.centre = 1 - 2 * (m.wx + m.wy + m.up + m.down);
    return m;
}

/* The moments' kernel's gain: its transfer function centre + 2 wx cos kx
 * + 2 wy cos ky + 2 up cos(kx + ky) + 2 down cos(kx - ky), over N^2 unless
 * multiplying. */
#define MOMENTS_GAIN(REAL)                                                                   \
    do {                                                                                     \
        REAL *gain = gain_out;                                                               \
        for (size_t j = 0; j < n; j++)                                                       \
            for (size_t i = 0; i < nh; i++) {                                                \
                double cx = d->cosine[i], sx = d->sine[i], cy = d->cosine[j], sy = d->sine[j]; \
                double g = m.centre + 2 * (m.wx * cx + m.wy * cy + m.up * (cx * cy - sx * sy) +  \
                                           m.down * (cx * cy + sx * sy));                    \
                if (multiply) gain[j * nh + i] *= (REAL)g;                                   \
                else gain[j * nh + i] = (REAL)(g / (double)nn);                              \
            }                                                                                \
    } while (0)

/* The gain at a depth where the disk is not the identity. */
CT_HOT static void disk_gain_cloned(const sun_disk *d, sun_scratch *s, const struct ct_filter_transform *t, double z,
                                    int multiply, void *gain_out)
{
    size_t n = d->n, nh = d->nh, nn = n * n;
    ellipse e;
    if (inside_pixel(d, z, &e)) {
        moments m = moments_of(d, z);
        if (d->precision == CT_DOUBLE) MOMENTS_GAIN(double);
        else MOMENTS_GAIN(float);
        return;
    }
    long reach = (long)ceil(e.ey - 0.5);     /* rows above the centre */
    int sums = reach < DIRECT_ROWS;
    double total = sums ? row_sums(d, s, &e, reach) : fill_kernel(d, s, t, &e);
    if (d->precision == CT_DOUBLE) {
        if (sums) SUMS_GAIN(double);
        else KERNEL_GAIN(fftw_, double);
    } else {
        if (sums) SUMS_GAIN(float);
        else KERNEL_GAIN(fftwf_, float);
    }
}

static size_t disk_reach(const void *self, double z, int transposed)
{
    const sun_disk *d = self;
    ellipse e;
    if (disk_is_identity(d, z, &e)) return 0;
    return inside_pixel(d, z, &e) ? 1 : (size_t)ceil((transposed ? e.ex : e.ey) - 0.5);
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
CT_HOT static void disk_row_cloned(const sun_disk *d, sun_scratch *s, const ellipse *e, const void *slice,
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

static int disk_identity(const void *self, double z)
{
    ellipse e;
    return disk_is_identity(self, z, &e);
}

static void disk_gain(const void *self, void *scratch, const struct ct_filter_transform *t, double z, int multiply,
                      void *gain)
{
    disk_gain_cloned(self, scratch, t, z, multiply, gain);
}

/* Row y of the moments' kernel's result (transposed: of the transposed
 * slice's, the kernel transposed: wx and wy swap, the diagonals keep). */
static void moments_row(const sun_disk *d, double z, const void *slice, size_t y, int transposed, double *out)
{
    moments m = moments_of(d, z);
    double wx = transposed ? m.wy : m.wx, wy = transposed ? m.wx : m.wy;
    const struct { long j, i; double w; } taps[] = {
        {0, 0, m.centre}, {0, 1, wx}, {0, -1, wx}, {1, 0, wy}, {-1, 0, wy},
        {1, 1, m.up}, {-1, -1, m.up}, {1, -1, m.down}, {-1, 1, m.down},
    };
    long n = (long)d->n;
    memset(out, 0, (size_t)n * sizeof *out);
    for (size_t t = 0; t < sizeof taps / sizeof taps[0]; t++) {
        if (taps[t].w == 0) continue;
        size_t src = (size_t)wrap((long)y - taps[t].j, n) * (size_t)n, shift = (size_t)wrap(taps[t].i, n);
        if (d->precision == CT_DOUBLE) add_shifted_double(out, (const double *)slice + src, (size_t)n, shift, taps[t].w);
        else add_shifted_float(out, (const float *)slice + src, (size_t)n, shift, taps[t].w);
    }
}

static void disk_row(const void *self, void *scratch, double z, const void *slice, size_t y, int transposed,
                     double *out)
{
    ellipse e;
    if (inside_pixel(self, z, &e)) {
        moments_row(self, z, slice, y, transposed, out);
        return;
    }
    disk_row_cloned(self, scratch, &e, slice, y, transposed, out);
}

static ct_status disk_scratch_create(const void *self, void **out)
{
    const sun_disk *d = self;
    *out = NULL;
    sun_scratch *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "sun: out of memory");
    s->rows = malloc((3 * d->n + 1) * sizeof *s->rows);
    s->sums = malloc(DIRECT_ROWS * 2 * d->nh * sizeof *s->sums);
    if (!s->rows || !s->sums) {
        free(s->rows), free(s->sums), free(s);
        CT_FAIL(CT_ENOMEM, "sun: out of memory");
    }
    return *out = s, CT_OK;
}

static void disk_scratch_destroy(void *scratch)
{
    sun_scratch *s = scratch;
    if (!s) return;
    free(s->rows), free(s->sums);
    free(s);
}

static void disk_destroy(void *self)
{
    sun_disk *d = self;
    if (!d) return;
    free(d->cosine);
    free(d);
}

int ct_sun_disk_within_pixel(const ct_refraction *light, double radius_deg, double pixel, double z)
{
    sun_disk d = {.pixel = pixel, .toward = {light->toward[0], light->toward[1]}};
    disk_axes(light, radius_deg, &d.along, &d.across);
    ellipse e;
    return disk_is_identity(&d, z, &e);
}

static const struct ct_filter sun_disk_filter = {
    .name = "sun disk",
    .scratch_create = disk_scratch_create,
    .scratch_destroy = disk_scratch_destroy,
    .identity = disk_identity,
    .gain = disk_gain,
    .reach = disk_reach,
    .row = disk_row,
    .destroy = disk_destroy,
};

ct_status ct_filters_add_sun_disk(ct_filters *st, double tile, const ct_refraction *light, double radius_deg)
{
    return ct_filters_add_sun_disk_within(st, tile, light, radius_deg, 0);
}

ct_status ct_filters_add_sun_disk_within(ct_filters *st, double tile, const ct_refraction *light, double radius_deg,
                                         int within_pixel)
{
    size_t n = ct_filters_size(st);
    if (!(radius_deg > 0) || !(radius_deg <= CT_SUN_MAX_RADIUS))
        CT_FAIL(CT_EINVAL, "sun radius %g degrees: accepted 0 (a point source) to %g", radius_deg, CT_SUN_MAX_RADIUS);
    sun_disk *d = calloc(1, sizeof *d);
    if (!d || !(d->cosine = malloc(2 * n * sizeof *d->cosine))) {
        free(d);
        CT_FAIL(CT_ENOMEM, "sun: out of memory");
    }
    d->n = n;
    d->nh = n / 2 + 1;
    d->precision = ct_filters_precision(st);
    d->pixel = tile / (double)n;
    disk_axes(light, radius_deg, &d->along, &d->across);
    d->toward[0] = light->toward[0];
    d->toward[1] = light->toward[1];
    d->within_pixel = within_pixel;
    d->sine = d->cosine + n;
    for (size_t k = 0; k < n; k++) {
        double t = CT_TWO_PI * (double)k / (double)n;
        d->cosine[k] = cos(t), d->sine[k] = sin(t);
    }
    return ct_filters_add(st, &sun_disk_filter, d);
}
