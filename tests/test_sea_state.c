/*
 * test_sea_state.c -- the Elfouhaily sea state (--spectrum elfouhaily):
 *   - its mean square slope to 10^4 rad/m against Cox and Munk's
 *     clean-surface fit, mss = 0.003 + 5.12e-3 U (U at 12.5 m, from U10 by
 *     the log profile of the spectrum's own u*), within 20% for 5 .. 15
 *     m/s; at 3 m/s the paper runs high (printed), its long waves alone
 *     ~0.02 (k < 100 rad/m);
 *   - a synthesized surface's slope and height variance (the mean over
 *     128 seeds) equal the spectrum summed here over the tile's modes,
 *     F(k) (1 + Delta cos 2 phi) dk^2 with F = B / k^4 / (2 pi): the
 *     absolute amplitudes, the spreading and the band;
 *   - the wind sets the sea: a stronger wind, a steeper sea;
 *   - the fetch law: Omega = 0.84 tanh((X / 2.2e4)^0.4)^-0.75, 0.84 for an
 *     endless fetch; the refusals (wave age out of 0.84 .. 5, both rms);
 *   - the tile's own waves: the stats' rms curvature of the wavelengths L
 *     .. L/2 equals the one taken here from the heights themselves (their
 *     twelve lowest modes by a DFT typed here, averaged over 64 times of a
 *     loop, where the cross terms of each mode cancel), within 1e-6; the
 *     shortest loop that freezes nothing is the period of the tile's
 *     lowest wave, 2 pi / sqrt(g K + sigma K^3), K = 2 pi / L: a loop 1%
 *     shorter freezes it, that loop freezes nothing.
 */
#include "caustab.h"
#include "check.h"

#include <math.h>
#include <stdlib.h>

#define PI 3.14159265358979323846

static void test_cox_munk(void)
{
    int ok = 1;
    double worst = 0;
    for (double u = 5; u <= 15; u += 1) {
        double mss = ct_elfouhaily_slope_variance(u, 0.84, 1e4), us = ct_elfouhaily_friction_velocity(u, 0.84);
        double u125 = u + us / 0.4 * log(12.5 / 10), cm = 0.003 + 5.12e-3 * u125;
        worst = fmax(worst, fabs(mss / cm - 1));
        ok &= fabs(mss / cm - 1) <= 0.2;
    }
    double mss3 = ct_elfouhaily_slope_variance(3, 0.84, 1e4), cm3 = 0.003 + 5.12e-3 * (3 + ct_elfouhaily_friction_velocity(3, 0.84) / 0.4 * log(1.25));
    double long3 = ct_elfouhaily_slope_variance(3, 0.84, 100);
    printf("# mss against Cox and Munk, 5 .. 15 m/s: worst %.1f%%; 3 m/s: %.4f against %.4f (%+.0f%%), k < 100: %.4f\n",
           100 * worst, mss3, cm3, 100 * (mss3 / cm3 - 1), long3);
    CHECK(ok, "Elfouhaily's mean square slope to 10^4 rad/m within 20% of Cox and Munk's, 5 .. 15 m/s",
          "worst %.3f", worst);
    CHECK(fabs(long3 - 0.02) < 0.005, "at 3 m/s its long waves alone (k < 100 rad/m) hold ~0.02", "%.4f", long3);
}

static void test_synthesis(void)
{
    const size_t n = 128;
    const double tile = 2, wind = 5, dir = 30;
    /* the spectrum over the tile's modes, here: both halves of the plane,
     * the mean, the Nyquist row and column left out (as the surface does) */
    double dk = 2 * PI / tile, want_h = 0, want_s = 0;
    for (long l = -(long)n / 2 + 1; l < (long)n / 2; l++)
        for (long m = -(long)n / 2 + 1; m < (long)n / 2; m++) {
            if (!l && !m) continue;
            double kx = dk * (double)m, ky = dk * (double)l, k = hypot(kx, ky);
            double phi = atan2(ky, kx) - dir * PI / 180;
            double f = ct_elfouhaily_curvature(wind, 0.84, k) / pow(k, 4) / (2 * PI) *
                       (1 + ct_elfouhaily_spreading(wind, 0.84, k) * cos(2 * phi)) * dk * dk;
            want_h += f, want_s += f * k * k;
        }
    double got_h = 0, got_s = 0;
    const int seeds = 128;
    for (int seed = 1; seed <= seeds; seed++) {
        ct_surface_params p;
        ct_surface_params_default(&p);
        p.n = n, p.tile = tile, p.spectrum = CT_SPECTRUM_ELFOUHAILY, p.wind = wind, p.direction_deg = dir;
        p.rms_slope = 0, p.rms_height = 0, p.cutoff = 0, p.seed = (uint64_t)seed;
        ct_surface *s;
        if (ct_surface_create(&p, &s) != CT_OK) {
            CHECK(0, "elfouhaily surface", "%s", ct_last_error());
            return;
        }
        ct_surface_stats st;
        ct_surface_get_stats(s, &st);
        got_h += st.rms_height * st.rms_height / seeds, got_s += st.rms_slope * st.rms_slope / seeds;
        ct_surface_destroy(s);
    }
    printf("# 2 m tile, N 128, 5 m/s, 128 seeds: slope variance %.5f (spectrum %.5f), height variance %.3g m^2 (%.3g)\n",
           got_s, want_s, got_h, want_h);
    CHECK(fabs(got_s / want_s - 1) < 0.05,
          "a synthesized sea's slope variance = the spectrum over the tile's modes (5%, 128 seeds: the low modes carry much)",
          "%.5f vs %.5f", got_s, want_s);
    CHECK(fabs(got_h / want_h - 1) < 0.25,
          "a synthesized sea's height variance = the spectrum over the tile's modes (25%: a few long modes carry it)",
          "%.4g vs %.4g", got_h, want_h);
}

static double built_slope(double wind)
{
    ct_surface_params p;
    ct_surface_params_default(&p);
    p.n = 128, p.tile = 2, p.spectrum = CT_SPECTRUM_ELFOUHAILY, p.wind = wind;
    p.rms_slope = 0, p.rms_height = 0, p.cutoff = 0;
    ct_surface *s;
    if (ct_surface_create(&p, &s) != CT_OK) return -1;
    ct_surface_stats st;
    ct_surface_get_stats(s, &st);
    ct_surface_destroy(s);
    return st.rms_slope;
}

static void test_wind_and_fetch(void)
{
    double s2 = built_slope(2), s5 = built_slope(5), s10 = built_slope(10);
    CHECK(s2 > 0 && s2 < s5 && s5 < s10, "the wind sets the sea: rms slope rises with the wind (2, 5, 10 m/s)",
          "%.4f %.4f %.4f", s2, s5, s10);
    CHECK(ct_elfouhaily_curvature(2, 0.84, 300) >= 0 && ct_elfouhaily_curvature(1, 0.84, 1000) >= 0,
          "under a light air (1, 2 m/s) the curvature stays >= 0 (the paper's alpha_m clamped at 0)", "negative");
    double x0 = 2.2e4 * 100 / 9.81;  /* the fetch at which X / 2.2e4 = 1 under 10 m/s */
    double at = ct_elfouhaily_inverse_wave_age(10, x0), expect = 0.84 * pow(tanh(1.0), -0.75);
    CHECK(fabs(at - expect) < 1e-12 && fabs(ct_elfouhaily_inverse_wave_age(10, 1e9) - 0.84) < 1e-6 &&
              ct_elfouhaily_inverse_wave_age(10, 1e4) > ct_elfouhaily_inverse_wave_age(10, 1e5),
          "the fetch law: 0.84 tanh(1)^-0.75 at X = 2.2e4, 0.84 endless, younger when shorter", "%.6f vs %.6f", at,
          expect);
    ct_surface_params p;
    ct_surface_params_default(&p);
    p.n = 64, p.spectrum = CT_SPECTRUM_ELFOUHAILY, p.rms_slope = 0, p.inverse_wave_age = 6;
    ct_surface *s = NULL;
    CHECK(ct_surface_create(&p, &s) == CT_EINVAL && ct_last_error_field() == CT_FIELD_WAVE_AGE,
          "an inverse wave age of 6 is refused, the field named", "%s", ct_last_error());
    p.inverse_wave_age = 0, p.rms_slope = 0.1, p.rms_height = 0.01;
    CHECK(ct_surface_create(&p, &s) == CT_EINVAL, "rms slope and rms height together are refused", "accepted");
}

/* |H(m, l)|^2 of heights h (n x n, [y][x]) by a DFT, normalized by n^2. */
static double mode_power(const double *h, size_t n, long m, long l)
{
    double re = 0, im = 0;
    for (size_t y = 0; y < n; y++)
        for (size_t x = 0; x < n; x++) {
            double a = -2 * PI * ((double)m * (double)x + (double)l * (double)y) / (double)n;
            re += h[y * n + x] * cos(a), im += h[y * n + x] * sin(a);
        }
    return (re * re + im * im) / ((double)n * n * (double)n * n);
}

static void test_tile_waves(void)
{
    const size_t n = 64;
    const double tile = 1, loop = 8;
    ct_surface_params p;
    ct_surface_params_default(&p);
    p.n = n, p.tile = tile, p.wind = 5, p.loop = loop;
    ct_surface *s;
    double *h = malloc(n * n * sizeof *h);
    if (!h || ct_surface_create(&p, &s) != CT_OK) {
        CHECK(0, "surface for the tile's waves", "%s", ct_last_error());
        free(h);
        return;
    }
    double dk = 2 * PI / tile, lap2 = 0;
    const int times = 64;
    for (int t = 0; t < times; t++) {
        ct_surface_heights(s, loop * t / times, h);
        for (long l = -2; l <= 2; l++)
            for (long m = -2; m <= 2; m++) {
                long r2 = m * m + l * l;
                if (r2 == 0 || r2 > 4) continue;
                double k2 = dk * dk * (double)r2;
                lap2 += mode_power(h, n, m, l) * k2 * k2 / times;
            }
    }
    ct_surface_stats st;
    ct_surface_get_stats(s, &st);
    ct_surface_destroy(s);
    free(h);
    printf("# 1 m tile, 5 m/s: rms curvature of the waves 1 .. 0.5 m %.6g /m (from the heights %.6g)\n",
           st.tile_curvature, sqrt(lap2));
    CHECK(fabs(st.tile_curvature / sqrt(lap2) - 1) < 1e-6, "the tile's own waves' rms curvature = the heights' own",
          "%.9g vs %.9g", st.tile_curvature, sqrt(lap2));
    double k = dk, period = 2 * PI / sqrt(9.81 * k + 7.28e-5 * k * k * k);
    CHECK(fabs(st.shortest_loop / period - 1) < 1e-12, "the shortest loop is the period of the tile's lowest wave",
          "%.9g vs %.9g s", st.shortest_loop, period);
    double shares[2];
    for (int i = 0; i < 2; i++) {
        p.loop = period * (i ? 1 : 0.99);
        ct_surface_stats q = {0};
        if (ct_surface_create(&p, &s) == CT_OK) ct_surface_get_stats(s, &q), ct_surface_destroy(s);
        shares[i] = q.frozen_share;
    }
    CHECK(shares[0] > CT_FROZEN_WARN && shares[1] <= CT_FROZEN_WARN,
          "a loop 1% shorter freezes the lowest wave; the shortest loop freezes nothing", "%.3g %.3g", shares[0], shares[1]);
}

int main(void)
{
    test_tile_waves();
    test_cox_munk();
    test_synthesis();
    test_wind_and_fetch();
    return check_failed != 0;
}
