/*
 * test_shadow.c -- a low sun's shadows against closed forms:
 *   - a sine h = A sin(psi), psi = K . x (a plane wave on the tile, any
 *     direction), under a sun at elevation e and azimuth s: along the sun's
 *     azimuth it is a 1D sine of wavenumber k_s = K . s, and its lit part is
 *     analytic -- the light that grazes a crest at the tangent point
 *     psi_t (A k_s cos psi_t = tan e, on the crest's far side) meets the
 *     surface again at psi_s, the root of sin psi_s - r psi_s =
 *     sin psi_t - r psi_t (r = tan e / (A k_s)) in the trough before; psi
 *     in [psi_s, psi_t) is in shadow. Every vertex further than one
 *     spacing from those two edges is lit or not as that says, and the
 *     shadowed share is (psi_t - psi_s) / 2 pi within half a percent, at
 *     elevations 10, 20, 30 degrees, azimuths on and between the grid's
 *     axes (the lines then run between grid points) and slopes toward the
 *     sun 1.3, 2 and 4 times tan e;
 *   - nothing is in shadow where the steepest slope toward the sun is
 *     below tan e (a sine just shallower), nor overhead;
 *   - the beam and the ray propagators carry no light from the shadowed
 *     part: their shadowed share is the mask's on their vertices, and
 *     without Fresnel the mean intensity stays 1 (a crest intercepts the
 *     light its shadow lacks) to the shadows' edges placed within a cell:
 *     1e-3 on this sine; with --fresnel the mean is the lit vertices' mean
 *     of power times transmittance over the flat surface's (computed here
 *     from Snell and Fresnel's equations typed in this file).
 */
#include "caustab.h"
#include "screen/shadow.h"
#include "check.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* The shadow's edges [psi_s, psi_t) of A sin psi along the sun, r = tan e / (A k_s) < 1. */
static void sine_shadow(double r, double *psi_s, double *psi_t)
{
    *psi_t = acos(r);  /* u = sin psi - r psi peaks here */
    double target = sin(*psi_t) - r * *psi_t, lo = *psi_t - 2 * PI, hi = -*psi_t;  /* u falls on (lo, hi) */
    for (int i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (sin(mid) - r * mid > target) lo = mid;
        else hi = mid;
    }
    *psi_s = 0.5 * (lo + hi);
}

struct sine {
    size_t n;
    double tile, a;
    int mx, my;      /* K = 2 pi (mx, my) / tile */
    double elevation, azimuth;
};

static double sine_phase(const struct sine *s, size_t i, size_t j)
{
    double dx = s->tile / (double)s->n;
    return 2 * PI / s->tile * (s->mx * (double)i * dx + s->my * (double)j * dx);
}

static void sine_heights(const struct sine *s, double *h)
{
    for (size_t j = 0; j < s->n; j++)
        for (size_t i = 0; i < s->n; i++) h[j * s->n + i] = s->a * sin(sine_phase(s, i, j));
}

/* k_s = K . s [rad/m] and the amplitude for which the steepest slope toward the sun is steep times tan e. */
static double sine_ks(const struct sine *s)
{
    double a = s->azimuth * PI / 180;
    return 2 * PI / s->tile * (s->mx * cos(a) + s->my * sin(a));
}

static void test_sine(double elevation, double azimuth, int mx, int my, double steep)
{
    struct sine s = {.n = 256, .tile = 1, .mx = mx, .my = my, .elevation = elevation, .azimuth = azimuth};
    double ks = sine_ks(&s), tan_e = tan(elevation * PI / 180);
    s.a = steep * tan_e / fabs(ks);  /* the steepest slope toward the sun steep times tan e */
    double *h = malloc(s.n * s.n * sizeof *h);
    unsigned char *lit = malloc(s.n * s.n);
    sine_heights(&s, h);
    ct_sun sun = {.elevation_deg = elevation, .azimuth_deg = azimuth};
    ct_refraction light;
    ct_refraction_init(&light, &sun, 1.333, 0);
    size_t dark = 0;
    ct_status st = ct_shadow_mask(h, s.n, s.tile / (double)s.n, &light, lit, &dark);
    double psi_s, psi_t, r = tan_e / (s.a * fabs(ks));
    sine_shadow(r, &psi_s, &psi_t);
    /* along the sun, psi advances by k_s a meter: with k_s < 0, A sin psi = A sin(pi - psi) of a phase that advances */
    double kmag = 2 * PI / s.tile * hypot(mx, my), dx = s.tile / (double)s.n;
    size_t wrong = 0, near = 0;
    for (size_t j = 0; j < s.n; j++)
        for (size_t i = 0; i < s.n; i++) {
            double psi = ks > 0 ? sine_phase(&s, i, j) : PI - sine_phase(&s, i, j), p = psi - 2 * PI * floor((psi - psi_s) / (2 * PI));
            int shadow = p < psi_t;  /* p in [psi_s, psi_s + 2 pi) */
            double edge = fmin(fabs(p - psi_s), fmin(fabs(p - psi_t), fabs(p - psi_s - 2 * PI))) / kmag;
            if (edge < dx) near++;
            else wrong += shadow == lit[j * s.n + i];
        }
    double share = (double)dark / (double)(s.n * s.n), want = (psi_t - psi_s) / (2 * PI);
    printf("# sine (%d, %d), slope toward the sun %g tan e, sun %g degrees, azimuth %g: shadowed %.5f, analytic %.5f; "
           "%zu of %zu vertices within a spacing of an edge\n", mx, my, steep, elevation, azimuth, share, want, near,
           s.n * s.n);
    char name[160];
    snprintf(name, sizeof name, "shadow: sine (%d, %d), slope %g tan e, under the sun at %g degrees, azimuth %g: "
             "analytic lit intervals", mx, my, steep, elevation, azimuth);
    CHECK(st == CT_OK && wrong == 0 && fabs(share - want) < 5e-3, name,
          "%zu vertices wrong of %zu off the edges (%zu within a spacing of one); shadowed share %.5f, analytic %.5f",
          wrong, s.n * s.n - near, near, share, want);
    /* just shallower than the rays: no shadow */
    for (size_t v = 0; v < s.n * s.n; v++) h[v] *= 0.98 / steep;
    st = ct_shadow_mask(h, s.n, s.tile / (double)s.n, &light, lit, &dark);
    snprintf(name, sizeof name, "shadow: a sine whose slope toward the sun stays below tan e (%g degrees) has none",
             elevation);
    CHECK(st == CT_OK && dark == 0, name, "%zu vertices in shadow", dark);
    free(h), free(lit);
}

/* Power times (with fresnel) transmittance over flat, as the propagators
 * should weigh a lit facet of slope g: Snell and Fresnel typed here. */
static double facet_power(double gx, double gy, double elevation, double azimuth, double n, int fresnel)
{
    double e = elevation * PI / 180, a = azimuth * PI / 180;
    double d[3] = {-cos(e) * cos(a), -cos(e) * sin(a), -sin(e)};  /* down is -z here */
    double norm = sqrt(1 + gx * gx + gy * gy), nrm[3] = {-gx / norm, -gy / norm, 1 / norm};
    double cos_i = -(d[0] * nrm[0] + d[1] * nrm[1] + d[2] * nrm[2]);
    double p = 1 - (cos(e) / sin(e)) * (cos(a) * gx + sin(a) * gy);
    if (!fresnel) return p;
    double t_of[2], c[2] = {cos_i, sin(e)};
    for (int k = 0; k < 2; k++) {
        double ci = c[k], st = sqrt(1 - ci * ci) / n, ct = sqrt(1 - st * st);
        double rs = (ci - n * ct) / (ci + n * ct), rp = (ct - n * ci) / (ct + n * ci);
        t_of[k] = 1 - 0.5 * (rs * rs + rp * rp);
    }
    return p * t_of[0] / t_of[1];
}

static void test_propagators(ct_propagator_kind kind, int fresnel)
{
    struct sine s = {.n = 256, .tile = 1, .mx = 3, .my = 1, .elevation = 15, .azimuth = 20};
    double ks = sine_ks(&s), tan_e = tan(s.elevation * PI / 180);
    s.a = 2 * tan_e / fabs(ks);
    size_t nn = s.n * s.n;
    double *h = malloc(nn * sizeof *h), *out = malloc(nn * sizeof *out);
    unsigned char *lit = malloc(nn);
    sine_heights(&s, h);
    ct_optics o = {.n = s.n, .tile = s.tile, .wavelength = 1e-3, .ior = 1.333, .kind = kind, .precision = CT_DOUBLE,
                   .sun = {.elevation_deg = s.elevation, .azimuth_deg = s.azimuth}, .fresnel = fresnel};
    ct_propagator *p = NULL;
    ct_workspace *ws = NULL;
    ct_status st = ct_propagator_create(&o, &p);
    if (st == CT_OK) st = ct_propagator_set_heights(p, h);
    if (st == CT_OK) st = ct_workspace_create(p, &ws);
    if (st == CT_OK) st = ct_propagator_intensity(p, 0.3, ws, out);
    /* the mask and the expected mean on the same vertices (S = 1: the samples) */
    ct_refraction light;
    ct_refraction_init(&light, &o.sun, o.ior, 0);
    size_t dark = 0;
    if (st == CT_OK) st = ct_shadow_mask(h, s.n, s.tile / (double)s.n, &light, lit, &dark);
    double mean = 0, want = 0, k = 2 * PI / s.tile;
    for (size_t v = 0; v < nn; v++) {
        mean += out[v] / (double)nn;
        double c = s.a * cos(sine_phase(&s, v % s.n, v / s.n)), pw;
        pw = facet_power(c * k * s.mx, c * k * s.my, s.elevation, s.azimuth, o.ior, fresnel);
        want += lit[v] && pw > 0 ? pw / (double)nn : 0;
    }
    double share = p ? ct_propagator_shadowed_share(p) : -1;
    char name[160];
    snprintf(name, sizeof name, "shadow: %s%s under the sun at 15 degrees: no light from the shadowed %.1f%%, "
             "mean %s", ct_name(CT_NAMES_PROPAGATOR, kind), fresnel ? " --fresnel" : "", 100 * share,
             fresnel ? "the lit facets' transmitted power" : "1");
    double tol = fresnel ? 1e-4 : 1e-3;  /* Fresnel: the same vertices' sum, but for one whose interpolant rounds across an edge */
    CHECK(st == CT_OK && share > 0.1 && fabs(share - (double)dark / (double)nn) < 0.5 / (double)s.n &&
          fabs(mean - (fresnel ? want : 1)) < tol, name, "%s; shadowed %.5f (mask %.5f), mean %.6f (want %.6f)",
          st == CT_OK ? "ok" : ct_last_error(), share, (double)dark / (double)nn, mean, fresnel ? want : 1.0);
    if (!fresnel) {
        snprintf(name, sizeof name, "shadow: %s: the mean over the lit vertices' powers is 1 to the edges (%.2g)",
                 ct_name(CT_NAMES_PROPAGATOR, kind), 1e-3);
        CHECK(fabs(want - 1) < 1e-3, name, "lit vertices' mean power %.6f", want);
    }
    ct_workspace_destroy(ws);
    ct_propagator_destroy(p);
    free(h), free(out), free(lit);
}

int main(void)
{
    const double elevations[] = {10, 20, 30};
    const double steeps[] = {1.3, 2, 4};  /* the slope toward the sun over tan e: little to much shadow */
    for (size_t e = 0; e < 3; e++) {
        test_sine(elevations[e], 0, 3, 0, steeps[e]);
        test_sine(elevations[e], 25, 3, 1, steeps[(e + 1) % 3]);
        test_sine(elevations[e], 200, 2, 3, steeps[(e + 2) % 3]);
        test_sine(elevations[e], 290, -1, -4, steeps[e]);
    }
    double h[16] = {0};
    unsigned char lit[16];
    size_t dark = 1;
    ct_sun overhead = {0};
    ct_refraction light;
    ct_refraction_init(&light, &overhead, 1.333, 0);
    for (int v = 0; v < 16; v++) h[v] = 0.3 * ((v * 7) % 5);
    CHECK(ct_shadow_mask(h, 4, 0.01, &light, lit, &dark) == CT_OK && dark == 0,
          "shadow: overhead, nothing is in shadow on any surface", "%zu in shadow", dark);
    test_propagators(CT_PROP_BEAM, 0);
    test_propagators(CT_PROP_RAY, 0);
    test_propagators(CT_PROP_BEAM, 1);
    test_propagators(CT_PROP_RAY, 1);
    CHECK_DONE();
}
