/*
 * test_sky.c -- the sky's light:
 *   - below the surface: the uniform sky's Fresnel transmittance Td and the
 *     mean cosine of its refracted light, against the same integrals done
 *     here by Simpson's rule with Fresnel's equations typed here, and
 *     against the published ranges (Td 0.93 .. 0.94, mu_d 0.8 .. 0.9);
 *   - Bird and Riordan's diffuse share: 0 for none, 1 overcast, rising as
 *     the sun sinks and toward the blue, hazy above clear, and with a high
 *     sun in the green within 0.1 .. 0.2 (15-30% broadband in the
 *     literature, more in the blue);
 *   - the filter: a slice becomes (1 - f) I + f exactly (full slices and
 *     rows), the mean kept, f(z) from f0 and the two attenuations.
 */
#include "filter/filter.h"
#include "screen/light.h"
#include "core/base.h"
#include "caustab.h"
#include "check.h"

#include <math.h>
#include <stdlib.h>

#define PI 3.14159265358979323846

/* Unpolarized Fresnel transmittance, air to water, incidence t. */
static double fresnel_t(double t, double n)
{
    double st = sin(t) / n, ct = sqrt(1 - st * st), ci = cos(t);
    double rs = (ci - n * ct) / (ci + n * ct), rp = (n * ci - ct) / (n * ci + ct);
    return 1 - (rs * rs + rp * rp) / 2;
}

static double simpson(double (*f)(double, double), double n, int parts)
{
    double h = (PI / 2) / parts, sum = 0;
    for (int k = 0; k <= parts; k++) sum += (k == 0 || k == parts ? 1 : k % 2 ? 4 : 2) * f(k * h, n);
    return sum * h / 3;
}
static double td_integrand(double t, double n) { return fresnel_t(t, n) * 2 * sin(t) * cos(t); }
static double down_integrand(double t, double n) { return fresnel_t(t, n) * sin(t) * cos(t); }
static double scalar_integrand(double t, double n)
{
    double s = sin(t) / n;
    return fresnel_t(t, n) * sin(t) * cos(t) / sqrt(1 - s * s);
}

static void test_below(void)
{
    double n = 1.34, td = simpson(td_integrand, n, 4000), mu = simpson(down_integrand, n, 4000) /
                                                                  simpson(scalar_integrand, n, 4000);
    double lib_td = ct_sky_transmittance(n), lib_mu = ct_sky_mean_cosine(n);
    CHECK(fabs(lib_td - td) < 1e-5 && td > 0.93 && td < 0.94, "a uniform sky's transmittance Td (n 1.34)",
          "library %.6f, here %.6f", lib_td, td);
    CHECK(fabs(lib_mu - mu) < 1e-5 && mu > 0.8 && mu < 0.9, "the refracted sky's mean cosine mu_d (n 1.34)",
          "library %.6f, here %.6f", lib_mu, mu);
    printf("# Td %.4f, mu_d %.4f\n", td, mu);
}

static void test_share(void)
{
    CHECK(ct_sky_diffuse_share(CT_SKY_NONE, 60, 550) == 0 && ct_sky_diffuse_share(CT_SKY_OVERCAST, 60, 550) == 1,
          "the diffuse share: 0 under no sky, 1 overcast", "wrong");
    int sinks = 1, blue = 1, haze = 1;
    for (double e = 90; e > 10; e -= 10)
        for (double nm = 400; nm <= 700; nm += 50) {
            double f = ct_sky_diffuse_share(CT_SKY_CLEAR, e, nm);
            sinks &= ct_sky_diffuse_share(CT_SKY_CLEAR, e - 10, nm) > f;
            if (nm < 700) blue &= ct_sky_diffuse_share(CT_SKY_CLEAR, e, nm + 50) < f;
            haze &= ct_sky_diffuse_share(CT_SKY_HAZY, e, nm) > f;
        }
    CHECK(sinks && blue && haze, "the diffuse share rises as the sun sinks, toward the blue, and with haze",
          "sinks %d blue %d haze %d", sinks, blue, haze);
    double g = ct_sky_diffuse_share(CT_SKY_CLEAR, 90, 550);
    CHECK(g > 0.1 && g < 0.2, "a clear sky, the sun overhead, 550 nm: the sky's share 0.1 .. 0.2", "%.3f", g);
    ct_sky frac = {.kind = CT_SKY_FRACTION, .fraction = 0.3}, clear = {.kind = CT_SKY_CLEAR};
    double below = ct_sky_share_below(&clear, 60, 550, 1.34), above = ct_sky_diffuse_share(CT_SKY_CLEAR, 60, 550);
    double expect = above * 0.93253 / (above * 0.93253 + (1 - above) * fresnel_t(PI / 6, 1.34));
    CHECK(ct_sky_share_below(&frac, 60, 550, 1.34) == 0.3 && fabs(below - expect) < 1e-4,
          "just below: a fraction as given; Bird and Riordan's share through Td and T(30 deg)", "%.5f vs %.5f",
          below, expect);
    printf("# clear sky, 550 nm: above %.3f (sun 60 deg), %.3f (overhead); below %.3f (60)\n", above, g, below);
}

static void test_filter(void)
{
    const size_t n = 48;
    const double f0 = 0.2, k_sun = 0.12, k_sky = 0.15;
    ct_filters *st = NULL;
    ct_filters_scratch *s = NULL;
    if (ct_filters_create(n, CT_DOUBLE, CT_FFT_ESTIMATE, &st) != CT_OK || ct_filters_add_sky(st, f0, k_sun, k_sky) ||
        ct_filters_scratch_create(st, &s) != CT_OK) {
        CHECK(0, "sky stage", "%s", ct_last_error());
        return;
    }
    double *slice = malloc(n * n * sizeof *slice), *orig = malloc(n * n * sizeof *orig), row[48];
    unsigned seed = 7;
    for (size_t k = 0; k < n * n; k++) seed = seed * 1103515245u + 12345u, orig[k] = slice[k] = (seed >> 16) % 1000 / 250.0;
    double z = 3, f = ct_sky_share_at(f0, k_sun, k_sky, z);
    double here = f0 * exp(-k_sky * z) / (f0 * exp(-k_sky * z) + (1 - f0) * exp(-k_sun * z));
    ct_filters_apply(st, s, z, slice);
    double worst = 0, worst_row = 0;
    for (size_t k = 0; k < n * n; k++) worst = fmax(worst, fabs(slice[k] - ((1 - f) * orig[k] + f)));
    /* the sky is compact alone: rows directly */
    int compact = ct_filters_compact(st) && ct_filters_reach(st, z, 0) == 0;
    ct_filters_row(st, s, z, orig, 5, 0, row);
    for (size_t x = 0; x < n; x++) worst_row = fmax(worst_row, fabs(row[x] - ((1 - f) * orig[5 * n + x] + f)));
    CHECK(fabs(f - here) < 1e-15 && worst < 1e-12 && compact && worst_row < 1e-15,
          "the sky's filter: (1 - f) I + f, slices and rows, f(z) from f0 and the attenuations",
          "f %.6f vs %.6f, worst %.3g, row %.3g, compact %d", f, here, worst, worst_row, compact);
    CHECK(ct_sky_share_at(f0, k_sun, k_sky, 0) == f0 && ct_sky_share_at(1, k_sun, k_sky, 5) == 1 &&
          ct_sky_share_at(0, k_sun, k_sky, 5) == 0 && ct_sky_share_at(f0, 0.1, 0.2, 100) < 1e-3,
          "f(0) = f0, overcast stays 1, none 0, a faster-fading sky fades away", "wrong");
    free(slice), free(orig);
    ct_filters_scratch_destroy(s);
    ct_filters_destroy(st);
}

int main(void)
{
    test_below();
    test_share();
    test_filter();
    return check_failed != 0;
}
