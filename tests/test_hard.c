/*
 * test_hard.c -- hard cases and the non-wave optics.
 *   - z = 10^4 L: float within 1e-4 of double (phases reduced in double);
 *   - prime N = 257 and tiny N = 8: exact gratings / mean intensity 1;
 *   - lambda > 2 dx: the energy lost equals the evanescent share reported;
 *   - a long stack: the 1000th slice is the first one, bit for bit;
 *   - the sun's disk: the response to one bright pixel equals the disk's
 *     image traced here (10^6 directions on the disk refracted by a flat
 *     surface, each counted in its pixel), overhead and oblique; never
 *     below 0, the mean kept, a disk inside its pixel changes nothing;
 *     a grating's harmonics scaled by the disk's transform 2 J1(q r)/(q r),
 *     r = z tan(asin(sin(rho)/n)) (J1 by its power series), within the
 *     pixel's own width; a beam's foci under a steep ocean stay >= 0;
 *   - rays: a flat surface gives I = 1; energy is conserved; a grating before
 *     its focus matches the Snell-exact ray map I = 1 / |dX/dx0| (Newton).
 */
#include "caustab.h"
#include "check.h"
#include "stack/resample.h"  /* ct_resampler: the band-limited low-pass */
#include "filter/filter.h"    /* the sun's disk (a filter) and the light it refracts */

#include <complex.h>
#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TWO_PI 6.28318530717958647692

static ct_propagator *make(size_t n, double lambda, ct_propagator_kind kind, ct_precision prec, const double *h,
                           double sun, size_t rays, ct_workspace **ws)
{
    ct_optics o = {.n = n, .tile = 1, .wavelength = lambda, .ior = 1.333, .kind = kind, .precision = prec,
                   .effort = CT_FFT_ESTIMATE, .sun = {.radius_deg = sun}, .supersample = rays};
    ct_propagator *p = NULL;
    if (ct_propagator_create(&o, &p) || ct_workspace_create(p, ws) || ct_propagator_set_heights(p, h)) {
        printf("# make: %s\n", ct_last_error());
        exit(1);
    }
    return p;
}

static void sine(size_t n, double amp, long periods, int dims, double *h)
{
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double cx = cos(TWO_PI * (double)((periods * (long)i) % (long)n) / (double)n);
            double cy = cos(TWO_PI * (double)((periods * (long)j) % (long)n) / (double)n);
            h[j * n + i] = amp * (dims == 2 ? cx + cy : cx);
        }
}

static void ocean(size_t n, double *h)
{
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n;
    sp.rms_slope = 0.15;
    ct_surface *s;
    if (ct_surface_create(&sp, &s) || ct_surface_heights(s, 0.1, h)) exit(1);
    ct_surface_destroy(s);
}

static double j1_series(double x)
{
    double sum = 0, term = x / 2;  /* k = 0 */
    for (int k = 0; k < 60; k++) {
        sum += term;
        term *= -(x / 2) * (x / 2) / ((double)(k + 1) * (double)(k + 2));
    }
    return sum;
}

static void to_double(const void *src, ct_precision prec, double *dst, size_t count)
{
    for (size_t i = 0; i < count; i++) dst[i] = prec == CT_FLOAT ? ((const float *)src)[i] : ((const double *)src)[i];
}

static void test_deep_float(void)
{
    size_t n = 128, nn = n * n;
    double *h = malloc(nn * sizeof *h), *a = malloc(nn * sizeof *a), *b = malloc(nn * sizeof *b);
    float *f = malloc(nn * sizeof *f);
    ocean(n, h);
    ct_workspace *wf, *wd;
    ct_propagator *pf = make(n, 1.0 / n, CT_PROP_ASM, CT_FLOAT, h, 0, 0, &wf);
    ct_propagator *pd = make(n, 1.0 / n, CT_PROP_ASM, CT_DOUBLE, h, 0, 0, &wd);
    ct_propagator_intensity(pf, 1e4, wf, f);
    ct_propagator_intensity(pd, 1e4, wd, a);
    to_double(f, CT_FLOAT, b, nn);
    double e = rel_l2(b, a, nn);
    printf("# z = 10^4 L: float vs double rel L2 %.3g\n", e);
    CHECK(e < 1e-4, "z = 10^4 L in float stays within 1e-4 of double", "rel L2 %.3g", e);
    ct_workspace_destroy(wf), ct_workspace_destroy(wd), ct_propagator_destroy(pf), ct_propagator_destroy(pd);
    free(h), free(a), free(b), free(f);
}

static void test_sizes(void)
{
    size_t sizes[] = {257, 300, 8};
    for (int s = 0; s < 3; s++) {
        size_t n = sizes[s], nn = n * n;
        double *h = malloc(nn * sizeof *h), *out = malloc(nn * sizeof *out), sum = 0;
        ocean(n, h);
        ct_workspace *ws;
        ct_propagator *p = make(n, 0.9 / (double)n, CT_PROP_ASM, CT_DOUBLE, h, 0, 0, &ws);
        ct_propagator_intensity(p, 0.7, ws, out);
        for (size_t i = 0; i < nn; i++) sum += out[i];
        char name[64];
        snprintf(name, sizeof name, "N = %zu: finite, mean intensity 1", n);
        CHECK(fabs(sum / (double)nn - 1) < 1e-12 && isfinite(sum), name, "mean %.17g", sum / (double)nn);
        ct_workspace_destroy(ws), ct_propagator_destroy(p);
        free(h), free(out);
    }
}

static void test_evanescent(void)
{
    size_t n = 128, nn = n * n;
    double *h = malloc(nn * sizeof *h), *out = malloc(nn * sizeof *out);
    for (size_t i = 0; i < nn; i++) h[i] = ((i % n) * 4 >= n && (i % n) * 4 < 3 * n) ? 0.02 : 0;  /* a step */
    ct_workspace *ws;
    ct_propagator *p = make(n, 4.0 / (double)n, CT_PROP_ASM, CT_DOUBLE, h, 0, 0, &ws);  /* lambda = 4 dx */
    ct_screen_report rep;
    double slope;
    ct_max_slope(h, n, 1, &slope);
    ct_propagator_report(p, slope, 1, &rep);
    ct_propagator_intensity(p, 50.0, ws, out);  /* evanescent bins have died */
    double mean = 0;
    for (size_t i = 0; i < nn; i++) mean += out[i] / (double)nn;
    printf("# evanescent share %.4g, energy lost %.4g\n", rep.evanescent_share, 1 - mean);
    CHECK(rep.evanescent_share > 1e-3 && fabs((1 - mean) - rep.evanescent_share) < 1e-9,
          "energy lost with depth equals the evanescent share", "share %.6g lost %.6g", rep.evanescent_share, 1 - mean);
    ct_workspace_destroy(ws), ct_propagator_destroy(p);
    free(h), free(out);
}

struct first_last { size_t n; float *first; int same; };
static int keep(void *user, size_t index, double z, const void *slice)
{
    (void)z;
    struct first_last *fl = user;
    if (index == 0) memcpy(fl->first, slice, fl->n * fl->n * sizeof(float));
    if (index == 999) fl->same = memcmp(fl->first, slice, fl->n * fl->n * sizeof(float)) == 0;
    return 0;
}

static void test_long_stack(void)
{
    size_t n = 64;
    double *h = malloc(n * n * sizeof *h), z[1000];
    ocean(n, h);
    for (int i = 0; i < 1000; i++) z[i] = 0.8;
    ct_workspace *ws;
    ct_propagator *p = make(n, 1.0 / (double)n, CT_PROP_ASM, CT_FLOAT, h, 0, 0, &ws);
    struct first_last fl = {n, malloc(n * n * sizeof(float)), 0};
    ct_stack_run(p, z, 1000, 2, keep, &fl);
    CHECK(fl.same, "a 1000-slice stack does not drift: slice 1000 == slice 1", "differs");
    ct_workspace_destroy(ws), ct_propagator_destroy(p);
    free(h), free(fl.first);
}

/* |FFT| of row 0 at harmonic k (the 1D grating varies along x only). */
static double complex harmonic(const double *row, size_t n, long k)
{
    double complex s = 0;
    for (size_t i = 0; i < n; i++) s += row[i] * cexp(-I * TWO_PI * (double)(k * (long)i % (long)n) / (double)n);
    return s / (double)n;
}

/* The disk's image on the plane at depth z, traced: directions spread
 * evenly over the disk (a sunflower spiral), refracted by a flat surface
 * (the horizontal part of a unit direction shrinks by 1/ior), followed to
 * depth z and counted in the pixel they reach, relative to the centre's. */
static void traced_disk(double elevation, double azimuth, double radius_deg, double z, double dx, size_t n,
                        long count, double *out)
{
    double e = elevation * M_PI / 180, a = azimuth * M_PI / 180, rho = radius_deg * M_PI / 180, ior = 1.333;
    double d0[3] = {-cos(e) * cos(a), -cos(e) * sin(a), sin(e)};
    double up[3] = {-sin(e) * cos(a), -sin(e) * sin(a), -cos(e)};  /* unit, normal to d0 */
    double side[3] = {d0[1] * up[2] - d0[2] * up[1], d0[2] * up[0] - d0[0] * up[2], d0[0] * up[1] - d0[1] * up[0]};
    double h0x = d0[0] / ior, h0y = d0[1] / ior, v0 = sqrt(1 - h0x * h0x - h0y * h0y);
    long sn = (long)n;
    memset(out, 0, n * n * sizeof *out);
    for (long k = 0; k < count; k++) {
        double r = rho * sqrt(((double)k + 0.5) / (double)count), th = M_PI * (3 - sqrt(5.0)) * ((double)k + 0.5), d[3];
        for (int c = 0; c < 3; c++) d[c] = cos(r) * d0[c] + sin(r) * (cos(th) * up[c] + sin(th) * side[c]);
        double hx = d[0] / ior, hy = d[1] / ior, v = sqrt(1 - hx * hx - hy * hy);
        long i = lround(z * (hx / v - h0x / v0) / dx), j = lround(z * (hy / v - h0y / v0) / dx);
        out[(size_t)((j % sn + sn) % sn) * n + (size_t)((i % sn + sn) % sn)] += 1.0 / (double)count;
    }
}

/* The real sun's disk on an n x n grid of pixel dx, with one scratch. */
static void make_disk(size_t n, double dx, const ct_refraction *light, ct_precision prec, ct_filters **disk,
                      ct_filters_scratch **scratch)
{
    if (ct_filters_create(n, prec, CT_FFT_ESTIMATE, disk) ||
        ct_filters_add_sun_disk(*disk, (double)n * dx, light, CT_SUN_RADIUS) ||
        ct_filters_scratch_create(*disk, scratch)) {
        printf("FAIL sun disk: %s\n", ct_last_error());
        exit(1);
    }
}

/* One bright pixel through the library's disk, against the traced image
 * (about 1000 directions a pixel of the disk, 10^6 at least), within tol
 * of the kernel's peak: 1% where the directions are dense, 5% on a disk of
 * thousands of pixels (the count's own noise is ~3%). */
static void check_disk_response(double elevation, double azimuth, double z, size_t n, double tol)
{
    size_t nn = n * n;
    double dx = 1.0 / 256, r_px = z * tan(asin(sin(CT_SUN_RADIUS * M_PI / 180) / 1.333)) / dx;
    ct_sun sun = {.elevation_deg = elevation, .azimuth_deg = azimuth, .radius_deg = CT_SUN_RADIUS};
    ct_refraction light;
    ct_refraction_init(&light, &sun, 1.333, 0);
    ct_filters *disk;
    ct_filters_scratch *scratch;
    make_disk(n, dx, &light, CT_DOUBLE, &disk, &scratch);
    double *slice = fftw_malloc(nn * sizeof *slice), *ref = malloc(nn * sizeof *ref);
    memset(slice, 0, nn * sizeof *slice);
    slice[0] = 1;
    ct_filters_apply(disk, scratch, z, slice);
    traced_disk(elevation, azimuth, CT_SUN_RADIUS, z, dx, n, (long)fmax(1e6, 1000 * M_PI * r_px * r_px), ref);
    double lowest = 0, sum = 0, worst = 0, peak = 0;
    for (size_t i = 0; i < nn; i++) {
        lowest = fmin(lowest, slice[i]), sum += slice[i], peak = fmax(peak, ref[i]);
        worst = fmax(worst, fabs(slice[i] - ref[i]));
    }
    char name[160];
    printf("# sun disk, elevation %g azimuth %g, z %g m (radius %.2f px): centre %.4f (traced %.4f), worst %.3g\n",
           elevation, azimuth, z, r_px, slice[0], ref[0], worst);
    snprintf(name, sizeof name, "sun disk (elevation %g, %g m, N %zu): one pixel spreads as the traced disk", elevation, z, n);
    CHECK(worst < tol * peak, name, "worst %.3g of a peak %.3g", worst, peak);
    snprintf(name, sizeof name, "sun disk (elevation %g, %g m, N %zu): never below 0, total 1", elevation, z, n);
    CHECK(lowest >= 0 && fabs(sum - 1) < 1e-12, name, "lowest %.3g, total %.17g", lowest, sum);
    fftw_free(slice), free(ref);
    ct_filters_scratch_destroy(scratch), ct_filters_destroy(disk);

    /* in float the transforms' rounding (~1e-7) must not leave the dark
     * pixels around the disk below 0 */
    float *f = fftwf_malloc(nn * sizeof *f);
    make_disk(n, dx, &light, CT_FLOAT, &disk, &scratch);
    memset(f, 0, nn * sizeof *f);
    f[0] = 1;
    ct_filters_apply(disk, scratch, z, f);
    float low = 0;
    double fsum = 0;
    for (size_t i = 0; i < nn; i++) low = fminf(low, f[i]), fsum += f[i];
    snprintf(name, sizeof name, "sun disk in float (elevation %g, %g m, N %zu): never below 0, total 1", elevation, z, n);
    CHECK(low >= 0 && fabs(fsum - 1) < 1e-5, name, "lowest %.3g, total %.9g", (double)low, fsum);
    fftwf_free(f);
    ct_filters_scratch_destroy(scratch), ct_filters_destroy(disk);
}

/* Two filters in one stage multiply their gains: the slice filtered by a
 * stage of two disks (one of them large enough for the r2c path) equals it
 * filtered by each disk's own stage in turn, in double to rounding; and a
 * stage of two is not compact (no rows of it directly). */
static void check_two_filters(void)
{
    size_t n = 96, nn = n * n;
    ct_sun sa = {.elevation_deg = 60, .azimuth_deg = 40, .radius_deg = CT_SUN_RADIUS}, sb = {.radius_deg = 9};
    ct_refraction la, lb;
    ct_refraction_init(&la, &sa, 1.333, 0), ct_refraction_init(&lb, &sb, 1.333, 0);
    ct_filters *both = NULL, *one = NULL, *other = NULL;
    ct_filters_scratch *s2 = NULL, *sa1 = NULL, *sb1 = NULL;
    int made = !ct_filters_create(n, CT_DOUBLE, CT_FFT_ESTIMATE, &both) && !ct_filters_add_sun_disk(both, 1, &la, sa.radius_deg) &&
               !ct_filters_add_sun_disk(both, 1, &lb, sb.radius_deg) && !ct_filters_scratch_create(both, &s2) &&
               !ct_filters_create(n, CT_DOUBLE, CT_FFT_ESTIMATE, &one) && !ct_filters_add_sun_disk(one, 1, &la, sa.radius_deg) &&
               !ct_filters_scratch_create(one, &sa1) && !ct_filters_create(n, CT_DOUBLE, CT_FFT_ESTIMATE, &other) &&
               !ct_filters_add_sun_disk(other, 1, &lb, sb.radius_deg) && !ct_filters_scratch_create(other, &sb1);
    double *x = fftw_malloc(nn * sizeof *x), *y = fftw_malloc(nn * sizeof *y), worst = 0, peak = 0, z = 3;
    for (size_t i = 0; i < nn; i++) x[i] = y[i] = pow(sin(0.37 * (double)i) * cos(0.011 * (double)(i * i % 977)), 8);
    if (made) {
        ct_filters_apply(both, s2, z, x);
        ct_filters_apply(one, sa1, z, y);
        ct_filters_apply(other, sb1, z, y);
        for (size_t i = 0; i < nn; i++) worst = fmax(worst, fabs(x[i] - y[i])), peak = fmax(peak, y[i]);
    }
    printf("# two disks in one stage (%zu and %zu rows above the centre at %g m) vs one after the other: worst %.3g of %.3g\n",
           made ? ct_filters_reach(one, z, 0) : 0, made ? ct_filters_reach(other, z, 0) : 0, z, worst, peak);
    CHECK(made && worst < 1e-12 * peak, "filters: a stage of two disks equals the two applied in turn", "%s worst %.3g",
          made ? "" : ct_last_error(), worst);
    CHECK(made && !ct_filters_compact(both) && ct_filters_compact(one), "filters: a stage of two is not compact, of one disk it is", "%s", "");
    fftw_free(x), fftw_free(y);
    ct_filters_scratch_destroy(s2), ct_filters_scratch_destroy(sa1), ct_filters_scratch_destroy(sb1);
    ct_filters_destroy(both), ct_filters_destroy(one), ct_filters_destroy(other);
}

static void test_sun(void)
{
    check_two_filters();
    check_disk_response(90, 0, 2.5, 64, 0.01);
    check_disk_response(90, 0, 0.3, 64, 0.01);    /* 0.27 px: inside the centre pixel */
    check_disk_response(40, 30, 2.5, 64, 0.01);
    check_disk_response(25, -120, 1.2, 64, 0.01);
    check_disk_response(90, 0, 40, 128, 0.05);    /* 36 px: rasterized and transformed by FFTW */
    check_disk_response(60, 200, 30, 48, 0.05);   /* wider than the tile: wrapped onto itself */

    size_t n = 256, nn = n * n;
    long periods = 4;
    double *h = malloc(nn * sizeof *h), *plain = malloc(nn * sizeof *plain), *sunny = malloc(nn * sizeof *sunny);
    sine(n, 0.003, periods, 1, h);
    ct_workspace *w0, *w1;
    double theta = 0.5, z = 0.6, ior = 1.333, dx = 1.0 / (double)n;
    ct_propagator *p0 = make(n, 1.0 / (double)n, CT_PROP_ASM, CT_DOUBLE, h, 0, 0, &w0);
    ct_propagator *p1 = make(n, 1.0 / (double)n, CT_PROP_ASM, CT_DOUBLE, h, theta, 0, &w1);
    ct_propagator_intensity(p0, z, w0, plain);
    ct_propagator_intensity(p1, z, w1, sunny);
    /* the pixel kernel's transform is the disk's, 1 - (q r)^2 / 8 + ..., up
     * to the pixel's own variance (at most 1/12 dx^2 an axis): within
     * (q dx)^2 / 12 */
    double r = z * tan(asin(sin(theta * M_PI / 180) / ior)), worst = 0;
    for (long m = 1; m <= 10; m++) {
        double q = TWO_PI * (double)(m * periods), x = q * r, want = 2 * j1_series(x) / x;
        double complex a = harmonic(plain, n, m * periods), b = harmonic(sunny, n, m * periods);
        if (cabs(a) > 1e-6) worst = fmax(worst, cabs(b - want * a) / cabs(a) / ((q * dx) * (q * dx) / 12));
    }
    printf("# sun disk r = %.3g mm (%.2f px): harmonics vs 2 J1(qr)/(qr), worst %.3g of (q dx)^2/12\n", r * 1e3,
           r / dx, worst);
    CHECK(worst < 1, "sun disk scales each harmonic by 2 J1(qr)/(qr), within the pixel's width", "worst %.3g", worst);
    double m0 = 0, m1 = 0;
    for (size_t i = 0; i < nn; i++) m0 += plain[i], m1 += sunny[i];
    CHECK(fabs(m1 - m0) / m0 < 1e-12, "sun disk keeps the mean", "%.3g", (m1 - m0) / m0);
    ct_workspace_destroy(w0), ct_workspace_destroy(w1), ct_propagator_destroy(p0), ct_propagator_destroy(p1);

    /* a beam under a steep ocean: sharp foci the disk blurs */
    ocean(n, h);
    p1 = make(n, 1.0 / (double)n, CT_PROP_BEAM, CT_DOUBLE, h, CT_SUN_RADIUS, 0, &w1);
    double lowest = 1, highest = 0;
    for (int d = 1; d <= 8; d++) {
        ct_propagator_intensity(p1, 0.25 * d, w1, sunny);
        for (size_t i = 0; i < nn; i++) lowest = fmin(lowest, sunny[i]), highest = fmax(highest, sunny[i]);
    }
    printf("# beam under the sun's disk, a steep ocean at 0.25 .. 2 m: %.3g .. %.3g\n", lowest, highest);
    CHECK(lowest >= 0, "sun disk on a beam's foci: never below 0", "lowest %.3g (highest %.3g)", lowest, highest);
    ct_workspace_destroy(w1), ct_propagator_destroy(p1);
    free(h), free(plain), free(sunny);
}

/* Snell-exact map of a 1D grating h = A cos(K x): X(x0) and dX/dx0. */
static void ray_map(double x0, double z, double A, double K, double n, double *X, double *dX)
{
    double hh = A * cos(K * x0), g = -A * K * sin(K * x0), gg = -A * K * K * cos(K * x0);
    double alpha = atan(fabs(g)), delta = alpha - asin(sin(alpha) / n);
    double s = tan(delta) * (g > 0 ? 1 : g < 0 ? -1 : 0);  /* signed lateral slope */
    *X = x0 + (z + hh) * s;
    /* d/dx0 by a central difference of the exact map (smooth before the focus) */
    double e = 1e-7, Xp, Xm, gp = -A * K * sin(K * (x0 + e)), gm = -A * K * sin(K * (x0 - e));
    double ap = atan(fabs(gp)), am = atan(fabs(gm));
    Xp = x0 + e + (z + A * cos(K * (x0 + e))) * tan(ap - asin(sin(ap) / n)) * (gp > 0 ? 1 : gp < 0 ? -1 : 0);
    Xm = x0 - e + (z + A * cos(K * (x0 - e))) * tan(am - asin(sin(am) / n)) * (gm > 0 ? 1 : gm < 0 ? -1 : 0);
    *dX = (Xp - Xm) / (2 * e);
    (void)gg;
}

static void test_rays(void)
{
    size_t n = 256, nn = n * n;
    double *h = calloc(nn, sizeof *h), *out = malloc(nn * sizeof *out);
    ct_workspace *ws;
    ct_propagator *p = make(n, 1.0 / (double)n, CT_PROP_RAY, CT_DOUBLE, h, 0, 1, &ws);
    ct_propagator_intensity(p, 3.0, ws, out);
    double worst = 0;
    for (size_t i = 0; i < nn; i++) worst = fmax(worst, fabs(out[i] - 1));
    CHECK(worst < 1e-12, "rays: a flat surface gives I = 1", "max |I - 1| = %.3g", worst);
    ct_workspace_destroy(ws), ct_propagator_destroy(p);

    long periods = 2;
    double A = 0.01, K = TWO_PI * (double)periods, ior = 1.333, zf = ior / ((ior - 1) * A * K * K), z = 0.5 * zf;
    sine(n, A, periods, 1, h);
    p = make(n, 1.0 / (double)n, CT_PROP_RAY, CT_DOUBLE, h, 0, 4, &ws);
    ct_propagator_intensity(p, z, ws, out);
    double sum = 0;
    for (size_t i = 0; i < nn; i++) sum += out[i];
    CHECK(fabs(sum / (double)nn - 1) < 1e-12, "rays conserve energy (mean 1)", "mean %.17g", sum / (double)nn);
    /* reference on row 0: invert X(x0) by Newton for each sample X = i dx */
    double *ref = malloc(n * sizeof *ref), dx = 1.0 / (double)n;
    for (size_t i = 0; i < n; i++) {
        double X = (double)i * dx, x0 = X, Xc, d;
        for (int it = 0; it < 50; it++) {
            ray_map(x0, z, A, K, ior, &Xc, &d);
            x0 -= (Xc - X) / d;
        }
        ray_map(x0, z, A, K, ior, &Xc, &d);
        ref[i] = 1 / fabs(d);
    }
    double e = rel_l2(out, ref, n);
    printf("# rays (4 x 4 per pixel) vs the Snell map at z = z_f/2: rel L2 %.3g\n", e);
    CHECK(e < 2e-2, "rays match the Snell-exact map 1/|dX/dx0| before the focus", "rel L2 %.3g", e);
    ct_workspace_destroy(ws), ct_propagator_destroy(p);
    free(h), free(out), free(ref);
}

/* A surface sampled at N, propagated at a fixed wavelength (a fixed
 * physical problem), at depth z: the table in double. */
static double *table_at(ct_surface_kind kind, size_t n, double lambda, double z)
{
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.kind = kind, sp.n = n, sp.amplitude = 0.002, sp.radius = 0.02;
    ct_surface *s;
    double *h = malloc(n * n * sizeof *h), *out = malloc(n * n * sizeof *out);
    if (ct_surface_create(&sp, &s) || ct_surface_heights(s, 0, h)) exit(1);
    ct_workspace *ws;
    ct_propagator *p = make(n, lambda, CT_PROP_ASM, CT_DOUBLE, h, 0, 0, &ws);
    ct_propagator_intensity(p, z, ws, out);
    ct_workspace_destroy(ws), ct_propagator_destroy(p), ct_surface_destroy(s);
    free(h);
    return out;
}

/* Errors of N = 64, 128, 256 against N = 512, each compared on its own
 * grid after the band-limited low-pass of the fine table: they must fall,
 * and the observed order is printed. */
static void test_convergence(ct_surface_kind kind, const char *name, double min_order)
{
    double lambda = 0.004, z = 0.3;
    size_t ref_n = 512, sizes[] = {64, 128, 256};
    double *ref = table_at(kind, ref_n, lambda, z), err[3];
    int finite = 1;
    for (int s = 0; s < 3; s++) {
        size_t n = sizes[s];
        double *t = table_at(kind, n, lambda, z), *low = malloc(n * n * sizeof *low), mean = 0;
        ct_resampler *r;
        ct_resampler_create(ref_n, n, CT_OUT_BAND, CT_DOUBLE, &r);
        ct_resampler_run(r, ref, low);
        ct_resampler_destroy(r);
        for (size_t i = 0; i < n * n; i++) finite &= isfinite(t[i]), mean += t[i] / (double)(n * n);
        err[s] = rel_l2(t, low, n * n);
        finite &= fabs(mean - 1) < 1e-6 || kind == CT_SURFACE_STEP;  /* the step loses light to evanescence */
        free(t), free(low);
    }
    double order = log2(err[1] / err[2]);
    printf("# %s, lambda 4 mm, z 0.3 m: rel L2 vs N = 512: %.3g (64), %.3g (128), %.3g (256); observed order %.2f\n",
           name, err[0], err[1], err[2], order);
    char label[96];
    snprintf(label, sizeof label, "%s: finite, energy kept, converges as N grows (order >= %.1f)", name, min_order);
    CHECK(finite && err[1] < err[0] && err[2] < err[1] && order >= min_order, label,
          "errors %.3g %.3g %.3g order %.2f", err[0], err[1], err[2], order);
    free(ref);
}

int main(void)
{
    test_deep_float();
    test_convergence(CT_SURFACE_BUMP, "narrow bump (R = 2 cm)", 2.0);
    test_convergence(CT_SURFACE_STEP, "sharp step", 0.3);
    test_sizes();
    test_evanescent();
    test_long_stack();
    test_sun();
    test_rays();
    CHECK_DONE();
}
