/*
 * test_scattering.c -- the water's scattering filter against what it
 * models, made here independently:
 *   - Fournier-Forand: the library's closed-form share within psi equals
 *     the phase function's own density (Mobley, Sundman and Boss 2002,
 *     eq. 1, typed here) integrated numerically; n 1.10 with slope 3.5835
 *     gives B = 0.0183 and 0.07 / 0.25 / 0.37 / 0.56 / 0.71 / 0.90 of the
 *     scattering within 0.1 / 1 / 2 / 5 / 10 / 30 degrees (the facts of
 *     Petzold's average particle phase function);
 *   - photons: a Monte Carlo simulation in small-angle geometry (Poisson
 *     events at rate b along the refracted path, angles drawn from the
 *     phase function by inverting the numerically integrated density,
 *     back-scattered photons dropped, each deflection carried over the
 *     path still to go and projected on the horizontal plane) gives the
 *     characteristic function of the displacement; the filter applied to
 *     gratings gives the same to 0.01, overhead and oblique, at b z up
 *     to 3; applied to a bump it matches the photons' histogram laid over
 *     the bump;
 *   - what the stage promises: a non-negative slice stays non-negative,
 *     the mean is kept to rounding;
 *   - one product whatever the order: the disk, the water and the sky
 *     added in either order filter a slice alike (1e-12: each gain's
 *     multiplying form); a float stage (the default, its own vectorized
 *     exponential) equals a double one to float's rounding, 2e-6 of the
 *     slice's peak, with turbid water to 10 m (lambda 18 forward events).
 */
#include "filter/filter.h"
#include "screen/light.h"
#include "core/base.h"
#include "caustab.h"
#include "check.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ---------------------------------------- the phase function, typed here */

static double n_rel = 1.10;

/* beta(psi) [1/sr], Fournier-Forand as Mobley, Sundman and Boss 2002 write it. */
static double ff_density(double mu, double psi)
{
    double nu = (3 - mu) / 2, s2 = sin(psi / 2) * sin(psi / 2);
    double d = 4 / (3 * (n_rel - 1) * (n_rel - 1)) * s2, d180 = 4 / (3 * (n_rel - 1) * (n_rel - 1));
    double dn = pow(d, nu), d180n = pow(d180, nu);
    double main = (nu * (1 - d) - (1 - dn) + (d * (1 - dn) - nu * (1 - d)) / s2) / (4 * PI * (1 - d) * (1 - d) * dn);
    return main + (1 - d180n) / (16 * PI * (d180 - 1) * d180n) * (3 * cos(psi) * cos(psi) - 1);
}

/* The share within psi by Simpson's rule in log psi from 1e-9 (below it
 * the share is under 1e-5 for these slopes). table[k] at psi_k. */
#define QUAD 20000
static double quad_psi[QUAD + 1], quad_cdf[QUAD + 1];

static void integrate(double mu)
{
    double lo = log(1e-9), hi = log(PI), h = (hi - lo) / QUAD;
    quad_cdf[0] = 0;
    for (int k = 0; k <= QUAD; k++) quad_psi[k] = exp(lo + k * h);
    for (int k = 0; k < QUAD; k++) {
        double a = lo + k * h, m = a + h / 2, b = a + h;
        double fa = 2 * PI * ff_density(mu, exp(a)) * sin(exp(a)) * exp(a);
        double fm = 2 * PI * ff_density(mu, exp(m)) * sin(exp(m)) * exp(m);
        double fb = 2 * PI * ff_density(mu, exp(b)) * sin(exp(b)) * exp(b);
        quad_cdf[k + 1] = quad_cdf[k] + h / 6 * (fa + 4 * fm + fb);
    }
}

/* y at x of the table (xs rising), linear between its points: the share
 * at an angle (xs = psi) and, inverted, the angle at a share (xs = cdf). */
static double interpolate(const double *xs, const double *ys, double x)
{
    int lo = 0, hi = QUAD;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (xs[mid] <= x) lo = mid;
        else hi = mid;
    }
    double span = xs[hi] - xs[lo], t = span > 0 ? (x - xs[lo]) / span : 0;
    return ys[lo] + t * (ys[hi] - ys[lo]);
}

static double quad_share(double psi) { return interpolate(quad_psi, quad_cdf, psi); }

/* psi with share u (inverting the table). */
static double quad_angle(double u) { return interpolate(quad_cdf, quad_psi, u); }

static void test_phase_function(void)
{
    double mu = 3.5835;
    integrate(mu);
    double worst = 0;
    for (double deg = 0.01; deg <= 180; deg *= 1.3) {
        double psi = deg * PI / 180;
        worst = fmax(worst, fabs(ct_ff_share(n_rel, mu, psi) - quad_share(psi)));
    }
    CHECK(worst < 2e-4 && fabs(quad_cdf[QUAD] - 1) < 2e-4,
          "Fournier-Forand: the closed-form share within psi equals its density integrated (0.01 .. 180 deg)",
          "worst %.3g, total %.6f", worst, quad_cdf[QUAD]);
    double b = ct_ff_backscatter(n_rel, mu);
    CHECK(fabs(b - 0.0183) < 3e-4, "Fournier-Forand n 1.10, slope 3.5835: backscatter fraction 0.0183", "%.5f", b);
    const double deg[] = {0.1, 1, 2, 5, 10, 30}, share[] = {0.07, 0.25, 0.37, 0.56, 0.71, 0.90};
    double off = 0;
    for (int i = 0; i < 6; i++) off = fmax(off, fabs(ct_ff_share(n_rel, mu, deg[i] * PI / 180) - share[i]));
    CHECK(off < 0.015, "Fournier-Forand: 0.07 / 0.25 / 0.37 / 0.56 / 0.71 / 0.90 within 0.1 .. 30 degrees",
          "worst %.3f", off);
    double slope;
    if (ct_ff_slope(n_rel, 0.0183, &slope) != CT_OK) slope = 0;
    CHECK(fabs(slope - 3.5835) < 0.002, "the slope from B = 0.0183 is 3.5835", "%.4f", slope);
    double b1, b2, m1, m2;
    ct_ff_slope(n_rel, 0.004, &m1), ct_ff_slope(n_rel, 0.055, &m2);
    b1 = ct_ff_backscatter(n_rel, m1), b2 = ct_ff_backscatter(n_rel, m2);
    CHECK(fabs(b1 - 0.004) < 1e-6 && fabs(b2 - 0.055) < 1e-6 && m1 < 3.5835 && m2 > 3.5835,
          "B = 0.004 and 0.055 are reached, by a lower and a higher slope", "%.4f %.4f (B %.5f %.5f)", m1, m2, b1, b2);
    CHECK(ct_ff_slope(n_rel, 0.6, &slope) == CT_EINVAL, "a backscatter fraction FF cannot reach is refused",
          "accepted");
}

/* ------------------------------------------------------------ photons */

static uint64_t rng = 0x9e3779b97f4a7c15ULL;
static double uniform(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return ((double)(rng >> 11) + 0.5) / 9007199254740992.0;
}

static int poisson(double mean)
{
    double l = exp(-mean), p = 1;
    int k = 0;
    do {
        k++;
        p *= uniform();
    } while (p > l);
    return k - 1;
}

/* The horizontal displacement of one photon at depth z under water of
 * scattering b (all angles, as the phase function gives them), along a
 * refracted path at theta_w from the vertical toward azimuth (ux, uy);
 * returns 0 if it was scattered backward (it leaves the downward beam). */
static int photon(double b, double z, double cos_w, double ux, double uy, double d[2])
{
    double path = z / cos_w, along = 0, across = 0;
    int events = poisson(b * path);
    for (int e = 0; e < events; e++) {
        double psi = quad_angle(uniform() * quad_cdf[QUAD]);
        if (psi > PI / 2) return 0;
        double to_go = path * uniform(), phi = 2 * PI * uniform();
        /* across the path: in the beam's vertical plane and across it */
        double in_plane = to_go * psi * cos(phi), out = to_go * psi * sin(phi);
        along += in_plane / cos_w;  /* a tilt in the vertical plane meets the level plane stretched */
        across += out;
    }
    d[0] = along * ux - across * uy;
    d[1] = along * uy + across * ux;
    return 1;
}

struct setting {
    const char *name;
    double elevation, azimuth, b, z;
    size_t n;     /* 0: 64 on a 0.5 m tile */
    double tile;
};

/* The filter's stage for one water and sun, on an n^2 grid of side tile. */
static ct_filters *make_stage(size_t n, double tile, const ct_sun *sun, double b, ct_refraction *light)
{
    ct_filters *st = NULL;
    ct_water w = {.scattering = b};
    ct_refraction_init(light, sun, 1.333, 0);
    if (ct_filters_create(n, CT_DOUBLE, CT_FFT_ESTIMATE, &st) != CT_OK) return NULL;
    if (ct_filters_add_water(st, tile, light, &w) != CT_OK) return ct_filters_destroy(st), NULL;
    return st;
}

/* The filter's M at bin (m1, m2): a grating 1 + 0.5 cos(q x) filtered,
 * its cosine part read back. */
static double filter_m(ct_filters *st, ct_filters_scratch *s, size_t n, int m1, int m2, double z, double *lowest)
{
    double *slice = malloc(n * n * sizeof *slice), sum = 0, dot = 0;
    for (size_t y = 0; y < n; y++)
        for (size_t x = 0; x < n; x++)
            slice[y * n + x] = 1 + 0.5 * cos(2 * PI * (double)(m1 * (long)x + m2 * (long)y) / (double)n);
    ct_filters_apply(st, s, z, slice);
    *lowest = 1e300;
    for (size_t y = 0; y < n; y++)
        for (size_t x = 0; x < n; x++) {
            double v = slice[y * n + x];
            *lowest = fmin(*lowest, v);
            sum += v, dot += v * cos(2 * PI * (double)(m1 * (long)x + m2 * (long)y) / (double)n);
        }
    free(slice);
    (void)sum;
    return dot / (double)(n * n) / 0.25;
}

static void test_photons(void)
{
    integrate(3.5835);
    /* N 256 and up lays a wide kernel's far part on a coarser grid */
    const struct setting set[] = {
        {"overhead, b z 0.3", 90, 0, 1.0, 0.3, 0, 0},
        {"overhead, b z 1", 90, 0, 1.0, 1.0, 0, 0},
        {"overhead, b z 3", 90, 0, 1.0, 3.0, 0, 0},
        {"elevation 35 azimuth 30, b z 1", 35, 30, 1.0, 1.0, 0, 0},
        {"elevation 35 azimuth 30, b z 3", 35, 30, 1.5, 2.0, 0, 0},
        {"N 256 on 2 m, overhead, b z 1", 90, 0, 0.5, 2.0, 256, 2.0},
        {"N 256 on 2 m, elevation 40 azimuth -60, b z 2.4", 40, -60, 0.8, 3.0, 256, 2.0},
    };
    const int bins[][2] = {{1, 0}, {2, 0}, {0, 3}, {4, 4}, {8, 0}, {3, -5}, {16, 0}};
    const size_t photons = 400000;
    for (size_t k = 0; k < sizeof set / sizeof *set; k++) {
        size_t n = set[k].n ? set[k].n : 64;
        double tile = set[k].n ? set[k].tile : 0.5;
        ct_sun sun = {.elevation_deg = set[k].elevation, .azimuth_deg = set[k].azimuth};
        ct_refraction light;
        ct_filters *st = make_stage(n, tile, &sun, set[k].b, &light);
        ct_filters_scratch *s = NULL;
        if (!st || ct_filters_scratch_create(st, &s) != CT_OK) {
            CHECK(0, "water stage", "%s", ct_last_error());
            return;
        }
        double sin_w = light.sin_i / light.ior, cos_w = sqrt(1 - sin_w * sin_w);
        double ux = light.toward[0], uy = light.toward[1];
        if (ux == 0 && uy == 0) ux = 1;
        /* the photons' characteristic function at every bin at once */
        size_t nb = sizeof bins / sizeof *bins, kept = 0;
        double re[sizeof bins / sizeof *bins] = {0};
        for (size_t p = 0; p < photons; p++) {
            double d[2];
            if (!photon(set[k].b, set[k].z, cos_w, ux, uy, d)) continue;
            kept++;
            for (size_t i = 0; i < nb; i++)
                re[i] += cos(2 * PI / tile * (bins[i][0] * d[0] + bins[i][1] * d[1]));
        }
        double worst = 0, low = 1e300, at_worst[2] = {0, 0};
        for (size_t i = 0; i < nb; i++) {
            double lowest, m = filter_m(st, s, n, bins[i][0], bins[i][1], set[k].z, &lowest);
            double mp = re[i] / (double)kept;
            low = fmin(low, lowest);
            if (fabs(m - mp) > worst) worst = fabs(m - mp), at_worst[0] = m, at_worst[1] = mp;
        }
        printf("# %s: worst |M - M_photons| %.4f over 7 bins (%zu photons kept)\n", set[k].name, worst, kept);
        char name[160];
        snprintf(name, sizeof name, "water filter = photons' characteristic function within 0.01 (%s; 7 bins)",
                 set[k].name);
        CHECK(worst <= 0.01, name, "worst |M - M_photons| %.4f (filter %.4f, photons %.4f)", worst, at_worst[0],
              at_worst[1]);
        snprintf(name, sizeof name, "a grating 1 +- 0.5 stays non-negative under the water filter (%s)", set[k].name);
        CHECK(low >= 0, name, "lowest %.3g", low);
        ct_filters_scratch_destroy(s);
        ct_filters_destroy(st);
    }
}

/* A bump 1 + 4 exp(-r^2 / 2 sigma^2) filtered, against the photons'
 * histogram of displacements (each photon from a pixel's centre, into
 * the pixel it reaches) laid over the bump. */
static void test_bump(void)
{
    const size_t n = 64;
    const double tile = 0.5, z = 1.0, b = 1.5, sigma = 2.5;
    ct_sun sun = {.elevation_deg = 50, .azimuth_deg = -20};
    ct_refraction light;
    ct_filters *st = make_stage(n, tile, &sun, b, &light);
    ct_filters_scratch *s = NULL;
    if (!st || ct_filters_scratch_create(st, &s) != CT_OK) {
        CHECK(0, "water stage", "%s", ct_last_error());
        return;
    }
    double *bump = malloc(n * n * sizeof *bump), *hist = calloc(n * n, sizeof *hist);
    double *ref = calloc(n * n, sizeof *ref);
    for (size_t y = 0; y < n; y++)
        for (size_t x = 0; x < n; x++) {
            double dx = (double)x - 32, dy = (double)y - 32;
            bump[y * n + x] = 1 + 4 * exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
        }
    double sin_w = light.sin_i / light.ior, cos_w = sqrt(1 - sin_w * sin_w), pixel = tile / (double)n;
    size_t kept = 0;
    for (size_t p = 0; p < 2000000; p++) {
        double d[2];
        if (!photon(b, z, cos_w, light.toward[0], light.toward[1], d)) continue;
        kept++;
        long i = (long)floor(d[0] / pixel + 0.5), j = (long)floor(d[1] / pixel + 0.5);
        i = ((i % (long)n) + (long)n) % (long)n, j = ((j % (long)n) + (long)n) % (long)n;
        hist[(size_t)j * n + (size_t)i] += 1;
    }
    for (size_t k = 0; k < n * n; k++) hist[k] /= (double)kept;
    /* ref = bump (x) hist, periodic (direct: 64^4 / the empty bins) */
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double w = hist[j * n + i];
            if (w == 0) continue;
            for (size_t y = 0; y < n; y++)
                for (size_t x = 0; x < n; x++) ref[((y + j) % n) * n + (x + i) % n] += w * bump[y * n + x];
        }
    ct_filters_apply(st, s, z, bump);
    double worst = 0, peak = 0;
    for (size_t k = 0; k < n * n; k++) worst = fmax(worst, fabs(bump[k] - ref[k])), peak = fmax(peak, ref[k]);
    printf("# bump: worst %.4f of the peak %.3f\n", worst, peak);
    CHECK(worst <= 0.01 * peak, "water filter on a bump = the photons' histogram over it, within 1% of the peak "
                                "(elevation 50, b z 1.5)", "worst %.4f of peak %.3f", worst, peak);
    free(bump), free(hist), free(ref);
    ct_filters_scratch_destroy(s);
    ct_filters_destroy(st);
}

/* Deep under a small tile the kernel is wider than the tile. */
static void test_wide(void)
{
    const size_t n = 32;
    const double tile = 0.1;
    ct_sun sun = {.elevation_deg = 90};
    ct_refraction light;
    ct_filters *st = make_stage(n, tile, &sun, 0.2, &light);
    ct_filters_scratch *s = NULL;
    if (!st || ct_filters_scratch_create(st, &s) != CT_OK) {
        CHECK(0, "water stage", "%s", ct_last_error());
        return;
    }
    double *slice = malloc(n * n * sizeof *slice), sum0 = 0, sum = 0, low = 1e300;
    for (size_t k = 0; k < n * n; k++) slice[k] = k % 7 == 0 ? 9 : 0.01, sum0 += slice[k];
    ct_filters_apply(st, s, 10, slice);
    for (size_t k = 0; k < n * n; k++) sum += slice[k], low = fmin(low, slice[k]);
    CHECK(fabs(sum / sum0 - 1) < 1e-12 && low >= 0,
          "a kernel 30 tiles wide: the mean kept (1e-12), nothing below 0", "mean ratio %.3g, lowest %.3g", sum / sum0,
          low);
    free(slice);
    ct_filters_scratch_destroy(s);
    ct_filters_destroy(st);
}

/* A stage of the disk (0.2665 degrees), the water (b) and a sky (f0 0.2),
 * in that order or the other, in a precision. */
static ct_filters *stage_of(ct_precision precision, int reversed, size_t n, double tile, double b)
{
    ct_filters *st = NULL;
    ct_sun sun = {.elevation_deg = 50, .azimuth_deg = 30, .radius_deg = 0.2665};
    ct_refraction light;
    ct_water w = {.scattering = b};
    ct_refraction_init(&light, &sun, 1.333, 0);
    if (ct_filters_create(n, precision, CT_FFT_ESTIMATE, &st) != CT_OK) return NULL;
    ct_status ok = CT_OK;
    for (int k = 0; k < 3 && ok == CT_OK; k++) {
        int which = reversed ? 2 - k : k;
        ok = which == 0 ? ct_filters_add_sun_disk(st, tile, &light, sun.radius_deg)
           : which == 1 ? ct_filters_add_water(st, tile, &light, &w)
                        : ct_filters_add_sky(st, 0.2, 0.1, 0.12);
    }
    if (ok != CT_OK) ct_filters_destroy(st), st = NULL;
    return st;
}

/* slice (n x n, [y][x] doubles, or floats for float) through st at z. */
static void filter_through(ct_filters *st, ct_precision precision, size_t n, double z, const double *in, double *out)
{
    ct_filters_scratch *s = NULL;
    float *f = malloc(n * n * sizeof *f);
    memcpy(out, in, n * n * sizeof *out);
    if (!f || ct_filters_scratch_create(st, &s) != CT_OK) {
        free(f);
        return;
    }
    if (precision == CT_DOUBLE) {
        ct_filters_apply(st, s, z, out);
    } else {
        for (size_t k = 0; k < n * n; k++) f[k] = (float)in[k];
        ct_filters_apply(st, s, z, f);
        for (size_t k = 0; k < n * n; k++) out[k] = f[k];
    }
    free(f);
    ct_filters_scratch_destroy(s);
}

static void test_orders_and_precisions(void)
{
    const size_t n = 256;
    const double tile = 0.5, b = 1.824, depths[] = {0.5, 3, 10};
    double *in = malloc(n * n * sizeof *in), *a = malloc(n * n * sizeof *a), *c = malloc(n * n * sizeof *c);
    ct_filters *st[3] = {stage_of(CT_DOUBLE, 0, n, tile, b), stage_of(CT_DOUBLE, 1, n, tile, b),
                         stage_of(CT_FLOAT, 0, n, tile, b)};
    if (!in || !a || !c || !st[0] || !st[1] || !st[2]) {
        CHECK(0, "stages of the disk, the water and the sky", "%s", ct_last_error());
        return;
    }
    uint64_t r = 7;
    for (size_t k = 0; k < n * n; k++) {  /* sparse bright spots on a floor: a caustic's texture */
        r = r * 6364136223846793005ull + 1442695040888963407ull;
        in[k] = (r >> 60) == 0 ? 20.0 * (double)(r >> 40 & 0xff) / 255 : 0.2;
    }
    double order = 0, precision = 0;
    for (size_t d = 0; d < sizeof depths / sizeof *depths; d++) {
        double peak = 0;
        filter_through(st[0], CT_DOUBLE, n, depths[d], in, a);
        filter_through(st[1], CT_DOUBLE, n, depths[d], in, c);
        for (size_t k = 0; k < n * n; k++) order = fmax(order, fabs(a[k] - c[k])), peak = fmax(peak, a[k]);
        filter_through(st[2], CT_FLOAT, n, depths[d], in, c);
        double worst = 0;
        for (size_t k = 0; k < n * n; k++) worst = fmax(worst, fabs(a[k] - c[k]));
        precision = fmax(precision, worst / peak);
    }
    printf("# disk, water, sky against sky, water, disk: %.3g; float against double: %.3g of the peak\n", order,
           precision);
    CHECK(order < 1e-12, "the filters in either order filter alike (each gain's multiplying form)", "%.3g", order);
    CHECK(precision < 2e-6, "a float stage equals a double one to float's rounding (turbid water to 10 m)", "%.3g",
          precision);
    for (int k = 0; k < 3; k++) ct_filters_destroy(st[k]);
    free(in), free(a), free(c);
}

int main(void)
{
    test_orders_and_precisions();
    test_phase_function();
    test_photons();
    test_bump();
    test_wide();
    return check_failed != 0;
}
