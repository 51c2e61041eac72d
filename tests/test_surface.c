/*
 * test_surface.c -- the height fields.
 *   - ocean: rms height / slope as requested (slope measured here by our own
 *     FFT derivative), exact loop (bitwise at t = T), same seed same sea,
 *     another seed another sea, the same sea on a finer grid, no seam;
 *   - sine, bump, step: the analytic formulas at sample points;
 *   - heightmap: copied, NaN rejected; bad parameters rejected;
 *   - the set-up's own functions: sin/cos against long double libm, and the
 *     ocean's modes divided by an independent Phillips spectrum are one
 *     Gaussian (skew 0, kurtosis 3, the same variance at low and high k).
 */
#include "caustab.h"
#include "check.h"
#include "core/trig.h"  /* ct_sincos_cycles */

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TWO_PI 6.28318530717958647692

static double rms(const double *h, size_t count)
{
    double m = 0, v = 0;
    for (size_t i = 0; i < count; i++) m += h[i];
    m /= (double)count;
    for (size_t i = 0; i < count; i++) v += (h[i] - m) * (h[i] - m);
    return sqrt(v / (double)count);
}

/* rms |grad h| by a complex FFT derivative (independent of the library). */
static double rms_slope(const double *h, size_t n, double L)
{
    fftw_complex *a = fftw_alloc_complex(n * n);
    fftw_plan f = fftw_plan_dft_2d((int)n, (int)n, a, a, FFTW_FORWARD, FFTW_ESTIMATE);
    for (size_t i = 0; i < n * n; i++) a[i][0] = h[i], a[i][1] = 0;
    fftw_execute(f);
    double sum = 0;  /* Parseval: mean |grad h|^2 = sum |k H|^2 / N^4 */
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double m = i <= n / 2 ? (double)i : (double)i - (double)n;
            double l = j <= n / 2 ? (double)j : (double)j - (double)n;
            double k2 = (TWO_PI / L) * (TWO_PI / L) * (m * m + l * l);
            sum += k2 * (a[j * n + i][0] * a[j * n + i][0] + a[j * n + i][1] * a[j * n + i][1]);
        }
    fftw_destroy_plan(f);
    fftw_free(a);
    return sqrt(sum) / (double)(n * n);
}

/* Share of the spectral energy in the outer band |m| or |l| > 3N/8: a seam
 * (a surface that does not tile) spreads energy there as k^-2. */
static double outer_share(const double *h, size_t n)
{
    fftw_complex *a = fftw_alloc_complex(n * n);
    fftw_plan f = fftw_plan_dft_2d((int)n, (int)n, a, a, FFTW_FORWARD, FFTW_ESTIMATE);
    double mean = 0;
    for (size_t i = 0; i < n * n; i++) mean += h[i] / (double)(n * n);
    for (size_t i = 0; i < n * n; i++) a[i][0] = h[i] - mean, a[i][1] = 0;
    fftw_execute(f);
    double all = 0, outer = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            size_t m = i <= n / 2 ? i : n - i, l = j <= n / 2 ? j : n - j;
            double e = a[j * n + i][0] * a[j * n + i][0] + a[j * n + i][1] * a[j * n + i][1];
            all += e;
            if (8 * m > 3 * n || 8 * l > 3 * n) outer += e;
        }
    fftw_destroy_plan(f);
    fftw_free(a);
    return outer / all;
}

static double curvature_correlation(const double *a, const double *b, size_t n)
{
    double ab = 0, aa = 0, bb = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            size_t e = j * n + (i + 1) % n, w = j * n + (i + n - 1) % n;
            size_t no = ((j + 1) % n) * n + i, so = ((j + n - 1) % n) * n + i, c = j * n + i;
            double la = a[e] + a[w] + a[no] + a[so] - 4 * a[c], lb = b[e] + b[w] + b[no] + b[so] - 4 * b[c];
            ab += la * lb, aa += la * la, bb += lb * lb;
        }
    return ab / sqrt(aa * bb);
}

static ct_surface *ocean(size_t n, uint64_t seed, double loop, double rms_h, double rms_s, double cutoff)
{
    ct_surface_params p;
    ct_surface_params_default(&p);
    p.n = n;
    p.seed = seed;
    p.loop = loop;
    p.rms_height = rms_h;
    p.rms_slope = rms_s;
    p.cutoff = cutoff;
    ct_surface *s = NULL;
    if (ct_surface_create(&p, &s) != CT_OK) printf("# ocean: %s\n", ct_last_error());
    return s;
}

static void test_ocean(void)
{
    size_t n = 256, nn = n * n;
    double *h = malloc(nn * sizeof *h), *g = malloc(nn * sizeof *g);
    double T = 2.0;
    size_t frames = 64;

    /* rms height: exact for the average over a loop (a single frame is
     * dominated by the few longest modes on the tile and varies widely) */
    ct_surface *s = ocean(n, 3, T, 0.003, 0, 0.004);
    double var = 0;
    for (size_t f = 0; f < frames; f++) {
        ct_surface_heights(s, T * (double)f / (double)frames, h);
        double r = rms(h, nn);
        var += r * r / (double)frames;
    }
    CHECK(fabs(sqrt(var) / 0.003 - 1) < 0.02, "ocean rms height over a loop", "rms %.5g vs 0.003", sqrt(var));

    /* loop: h(T) == h(0) bit for bit; h(t + T) == h(t) to rounding */
    ct_surface_heights(s, 0, h);
    ct_surface_heights(s, T, g);
    CHECK(memcmp(h, g, nn * sizeof *h) == 0, "ocean loop exact: h(T) == h(0) bitwise", "differs");
    ct_surface_heights(s, 0.7, h);
    ct_surface_heights(s, 0.7 + 3 * T, g);
    double d = 0;
    for (size_t i = 0; i < nn; i++) d = fmax(d, fabs(h[i] - g[i]));
    CHECK(d < 1e-12 * 0.003 * 100, "ocean loop: h(t + 3T) == h(t)", "max diff %.3g m", d);
    ct_surface_heights(s, 0.3, g);
    d = 0;
    for (size_t i = 0; i < nn; i++) d = fmax(d, fabs(h[i] - g[i]));
    CHECK(d > 1e-4, "ocean moves: h(0.7) != h(0.3)", "max diff only %.3g m", d);
    ct_surface_destroy(s);

    /* rms slope request, measured by our own derivative */
    s = ocean(n, 5, 0, 0, 0.12, 0.004);
    var = 0;
    for (size_t f = 0; f < frames; f++) {
        ct_surface_heights(s, 0.05 * (double)f, h);
        double r = rms_slope(h, n, 1.0);
        var += r * r / (double)frames;
    }
    CHECK(fabs(sqrt(var) / 0.12 - 1) < 0.03, "ocean rms slope", "rms slope %.4g vs 0.12", sqrt(var));
    ct_surface_destroy(s);

    /* seeds */
    ct_surface *a = ocean(n, 11, 0, 0.002, 0, 0.004), *b = ocean(n, 11, 0, 0.002, 0, 0.004);
    ct_surface *c = ocean(n, 12, 0, 0.002, 0, 0.004);
    ct_surface_heights(a, 1.5, h);
    ct_surface_heights(b, 1.5, g);
    CHECK(memcmp(h, g, nn * sizeof *h) == 0, "same seed, same surface", "differs");
    ct_surface_heights(c, 1.5, g);
    /* heights are dominated by a few long modes, so compare curvatures
     * (the Laplacian), which draw on thousands of modes */
    double corr = curvature_correlation(h, g, n);
    CHECK(fabs(corr) < 0.1, "another seed, another surface", "curvature correlation %.3g", corr);
    ct_surface_destroy(a), ct_surface_destroy(b), ct_surface_destroy(c);
    s = ocean(n, 11, 0, 0.002, 0, 0.03);
    ct_surface_heights(s, 0, h);
    CHECK(outer_share(h, n) < 1e-12, "ocean tiles without a seam", "outer spectral share %.3g", outer_share(h, n));
    ct_surface_destroy(s);

    /* same sea on a finer grid: modes are keyed by wave number; with the
     * cutoff damping everything past the coarse Nyquist, every second
     * sample of the fine grid is the coarse grid */
    size_t m = 128;
    ct_surface *coarse = ocean(m, 21, 0, 0.002, 0, 0.03), *fine = ocean(2 * m, 21, 0, 0.002, 0, 0.03);
    double *hc = malloc(m * m * sizeof *hc), *hf = malloc(4 * m * m * sizeof *hf);
    ct_surface_heights(coarse, 0.4, hc);
    ct_surface_heights(fine, 0.4, hf);
    d = 0;
    for (size_t j = 0; j < m; j++)
        for (size_t i = 0; i < m; i++) d = fmax(d, fabs(hc[j * m + i] - hf[2 * j * 2 * m + 2 * i]));
    CHECK(d < 1e-9 * 0.002, "same seed on a finer grid is the same sea", "max diff %.3g m", d);
    ct_surface_destroy(coarse), ct_surface_destroy(fine);
    free(hc), free(hf), free(h), free(g);
}

static ct_surface *analytic(ct_surface_kind kind, size_t n, double amp)
{
    ct_surface_params p;
    ct_surface_params_default(&p);
    p.kind = kind;
    p.n = n;
    p.amplitude = amp;
    p.sine_period = 0.25;
    p.radius = 0.04;
    ct_surface *s = NULL;
    ct_surface_create(&p, &s);
    return s;
}

static void test_analytic(void)
{
    size_t n = 64, nn = n * n;
    double *h = malloc(nn * sizeof *h), dx = 1.0 / (double)n, worst = 0;
    ct_surface *s = analytic(CT_SURFACE_SINE, n, 0.01);
    ct_surface_heights(s, 0, h);
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++)
            worst = fmax(worst, fabs(h[j * n + i] - 0.01 * cos(TWO_PI * 4 * (double)i * dx)));
    CHECK(worst < 1e-15, "sine surface is A cos(Kx)", "max error %.3g", worst);
    ct_surface_destroy(s);

    s = analytic(CT_SURFACE_BUMP, n, 0.01);
    ct_surface_heights(s, 0, h);
    worst = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double x = (double)i * dx - 0.5, y = (double)j * dx - 0.5;
            worst = fmax(worst, fabs(h[j * n + i] - 0.01 * exp(-(x * x + y * y) / (2 * 0.04 * 0.04))));
        }
    CHECK(worst < 1e-15, "bump surface is A exp(-r^2 / 2R^2) at the centre", "max error %.3g", worst);
    CHECK(outer_share(h, n) < 1e-12, "bump tiles without a seam", "outer share %.3g", outer_share(h, n));
    ct_surface_destroy(s);

    s = analytic(CT_SURFACE_STEP, n, 0.01);
    ct_surface_heights(s, 0, h);
    CHECK(h[0] == -0.005 && h[n / 4] == 0.005 && h[3 * n / 4 - 1] == 0.005 && h[3 * n / 4] == -0.005,
          "step surface jumps at L/4 and 3L/4", "h = %g %g %g %g", h[0], h[n / 4], h[3 * n / 4 - 1], h[3 * n / 4]);
    ct_surface_destroy(s);
    free(h);
}

static void test_rejects(void)
{
    ct_surface_params p;
    ct_surface *s;
    ct_surface_params_default(&p);
    p.kind = CT_SURFACE_SINE;
    p.sine_period = 0.3;
    CHECK(ct_surface_create(&p, &s) == CT_EINVAL && strstr(ct_last_error(), "divide"),
          "sine period must divide the tile", "got: %s", ct_last_error());
    ct_surface_params_default(&p);
    p.n = 2;
    CHECK(ct_surface_create(&p, &s) == CT_EINVAL, "N = 2 rejected", "accepted");
    ct_surface_params_default(&p);
    p.rms_height = 0.01;  /* and rms_slope from the defaults: two normalizations */
    CHECK(ct_surface_create(&p, &s) == CT_EINVAL, "rms height and slope both set rejected", "accepted");
    ct_surface_params_default(&p);
    double heights[16] = {0};
    heights[5] = NAN;
    p.kind = CT_SURFACE_HEIGHTMAP;
    p.n = 4;
    p.heights = heights;
    CHECK(ct_surface_create(&p, &s) == CT_EFORMAT, "NaN height rejected", "accepted");
}

static void test_sincos(void)
{
    double worst = 0;
    for (long i = -500000; i <= 500000; i++) {
        double f = (double)i / 1000000.0 * 0.999999, sn, cs;
        ct_sincos_cycles(f, &sn, &cs);
        long double a = 2.0L * 3.14159265358979323846264338327950288L * (long double)f;
        worst = fmax(worst, fmax(fabs((double)((long double)sn - sinl(a))), fabs((double)((long double)cs - cosl(a)))));
    }
    /* 6e-16: valgrind runs long double as double, so the reference itself
     * is then only within an ulp; a wrong term would show 1e-10 or more */
    CHECK(worst < 6e-16, "sin and cos of 2 pi f (the screen, the ocean) within 6e-16 of long double libm",
          "worst %.3g", worst);
}

static double phillips_power(double kx, double ky, double wind, double dir_deg, double cutoff)
{
    double k = sqrt(kx * kx + ky * ky), lw = wind * wind / 9.81, a = dir_deg * TWO_PI / 360;
    double c = (kx * cos(a) + ky * sin(a)) / k;
    return exp(-1 / (k * lw * k * lw)) / (k * k * k * k) * c * c * exp(-k * k * cutoff * cutoff);
}

static void test_modes(void)
{
    size_t n = 256, nh = n / 2 + 1;
    ct_surface *s = ocean(n, 7, 0, 0.002, 0, 0.004);
    double *h = fftw_malloc(n * n * sizeof *h);
    fftw_complex *S = fftw_malloc(n * nh * sizeof *S);
    fftw_plan plan = fftw_plan_dft_r2c_2d((int)n, (int)n, h, S, FFTW_ESTIMATE);
    ct_surface_heights(s, 0, h);
    fftw_execute(plan);
    /* re and im of each mode over sqrt(P): the sum of two seeded normals */
    double m1 = 0, m2 = 0, m3 = 0, m4 = 0, low = 0, high = 0;
    size_t count = 0, nlow = 0, nhigh = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 1; i < n / 2; i++) {
            long l = j <= n / 2 ? (long)j : (long)j - (long)n;
            if ((size_t)labs(l) == n / 2) continue;
            double kx = TWO_PI * (double)i, ky = TWO_PI * (double)l, k = sqrt(kx * kx + ky * ky);
            if (fabs(kx * cos(TWO_PI / 12) + ky * sin(TWO_PI / 12)) < 0.3 * k) continue;  /* across the wind */
            double a = sqrt(phillips_power(kx, ky, 2.0, 30.0, 0.004)) * (double)(n * n);
            for (int c = 0; c < 2; c++) {
                double z = S[j * nh + i][c] / a;
                m1 += z, m2 += z * z, m3 += z * z * z, m4 += z * z * z * z, count++;
                if (k < TWO_PI * 40) low += z * z, nlow++;
                else high += z * z, nhigh++;
            }
        }
    m1 /= (double)count, m2 /= (double)count, m3 /= (double)count, m4 /= (double)count;
    double var = m2 - m1 * m1, skew = m3 / pow(var, 1.5), kurt = m4 / (var * var);
    double ratio = (high / (double)nhigh) / (low / (double)nlow);
    printf("# %zu mode values: skew %.3g, kurtosis %.4g, variance high k / low k %.4g (%zu / %zu)\n", count, skew,
           kurt, ratio, nhigh, nlow);
    CHECK(fabs(skew) < 0.06 && fabs(kurt - 3) < 0.12 && fabs(ratio - 1) < 0.06,
          "ocean modes over an independent Phillips spectrum: one Gaussian at every k",
          "skew %.3g kurtosis %.4g ratio %.4g", skew, kurt, ratio);
    fftw_destroy_plan(plan);
    fftw_free(h), fftw_free(S);
    ct_surface_destroy(s);
}

int main(void)
{
    test_sincos();
    test_modes();
    test_ocean();
    test_analytic();
    test_rejects();
    CHECK_DONE();
}
