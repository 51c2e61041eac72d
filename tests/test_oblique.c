/*
 * test_oblique.c -- the sun away from the zenith, against exact statements:
 *   - quantized tilt: where the tilted wave's lateral wave vector kp is a
 *     harmonic of the tile (2 pi m / L), the oblique angular spectrum must
 *     equal plain ASM of the periodic field u0 e^{i kp.x} to rounding, at
 *     any depth (on a surface smooth enough that u0 has no energy in the
 *     m bins the product wraps past Nyquist);
 *   - the pattern moves away from the sun: on a weak grating h = A cos Kx
 *     the first harmonic of the exact wave's intensity has the phase
 *     z (kz(kp + K) - kz(kp - K)) / 2, which is K z tan(theta_t) to first
 *     order in K / k; for rays and beams, to first order in A,
 *     I - 1 = (cot e - tan(theta_t)) A K sin K xi + z M A K^2 cos K xi at
 *     xi = x + z tan(theta_t) (the facets facing the sun catch more light,
 *     and the start of each ray moves with h), M = dt_x / dg_x of Snell's
 *     law at a flat surface (computed here by its own vector formula), so
 *     the phase is K z tan(theta_t) - atan2(cot e - tan(theta_t), z M K);
 *   - mean intensity 1 for every propagator and sun (energy);
 *   - translation: beams over a surface rolled by whole pixels give the
 *     slice rolled by the same, at depths where the light crosses the
 *     tile's seam by a few pixels and by more than a tile (the seam, the
 *     accumulator's margins and the folding past them are where a
 *     rasterizer of a periodic tile can go wrong);
 *   - the screen factor c = cos(theta_t) - cos(theta_i) / n of the
 *     sampling rule is (n - 1) / n overhead.
 */
#include "caustab.h"
#include "check.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static double deg(double rad) { return rad * 180 / PI; }

/* Intensity at depth z as doubles. */
static int intensity(const ct_optics *o, const double *h, const double *field, double z, double *out)
{
    ct_propagator *p;
    ct_workspace *ws;
    MUST(ct_propagator_create(o, &p));
    MUST(ct_workspace_create(p, &ws));
    MUST(field ? ct_propagator_set_field(p, field) : ct_propagator_set_heights(p, h));
    MUST(ct_propagator_intensity(p, z, ws, out));
    ct_workspace_destroy(ws);
    ct_propagator_destroy(p);
    return 0;
}

static int quantized_tilt(void)
{
    size_t n = 128, nn = n * n;
    double lambda = 2.0 / (double)n, ior = 1.333, k = 2 * PI / lambda;
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n, sp.rms_slope = 0.03, sp.cutoff = 0.04, sp.seed = 3;
    ct_surface *s;
    MUST(ct_surface_create(&sp, &s));
    double *h = malloc(nn * sizeof *h), *psi = malloc(2 * nn * sizeof *psi);
    double *a = malloc(nn * sizeof *a), *b = malloc(nn * sizeof *b);
    MUST(ct_surface_heights(s, 0, h));
    for (int m = 12; m <= 24; m += 12) {  /* |kp| = (k / n) sin(theta_i) = 2 pi m / L */
        double sin_i = 2 * PI * m / (k / ior), zenith = deg(asin(sin_i));
        ct_sun sun = {.elevation_deg = 90 - zenith, .azimuth_deg = 0};  /* the light runs toward -x */
        double c = ct_screen_factor(ior, 90 - zenith);
        for (size_t j = 0; j < n; j++)
            for (size_t i = 0; i < n; i++) {
                double phase = k * c * h[j * n + i] - 2 * PI * m * (double)i / (double)n;
                psi[2 * (j * n + i)] = cos(phase), psi[2 * (j * n + i) + 1] = sin(phase);
            }
        ct_optics oblique = {.n = n, .tile = 1, .wavelength = lambda, .ior = ior, .kind = CT_PROP_ASM,
                             .precision = CT_DOUBLE, .effort = CT_FFT_ESTIMATE, .sun = sun};
        ct_optics plain = oblique;
        plain.sun = (ct_sun){0};
        double worst = 0, zs[] = {0.01, 0.3, 2, 40};
        for (size_t d = 0; d < 4; d++) {
            if (intensity(&oblique, h, NULL, zs[d], a) || intensity(&plain, NULL, psi, zs[d], b)) return 1;
            worst = fmax(worst, rel_l2(a, b, nn));
        }
        char name[120];
        snprintf(name, sizeof name, "quantized tilt (m = %d, %.2f deg): oblique ASM equals ASM of u0 e^{i kp x}", m, zenith);
        printf("# %s: worst rel L2 %.3g\n", name, worst);
        CHECK(worst < 1e-11, name, "rel L2 %.3g", worst);
    }
    free(h), free(psi), free(a), free(b);
    ct_surface_destroy(s);
    return 0;
}

/* Phase [rad] of harmonic m along x of an n x n image. */
static double harmonic_phase(const double *v, size_t n, int m)
{
    double complex sum = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) sum += v[j * n + i] * cexp(-2 * PI * I * m * (double)i / (double)n);
    return carg(sum);
}

static double wrapped(double a) { return a - 2 * PI * floor(a / (2 * PI) + 0.5); }

/* Lateral travel per meter of depth, along x, of light from elevation e
 * (azimuth 0) refracted at a facet of slope g along x: Snell in vector form. */
static double travel_x(double e, double ior, double g)
{
    double d[3] = {-cos(e), 0, sin(e)}, norm = sqrt(1 + g * g), nv[3] = {-g / norm, 0, -1 / norm};
    double c1 = -(nv[0] * d[0] + nv[2] * d[2]), eta = 1 / ior, c2 = sqrt(1 - eta * eta * (1 - c1 * c1));
    double f = eta * c1 - c2;
    return (eta * d[0] + f * nv[0]) / (eta * d[2] + f * nv[2]);
}

static int grating_shift(void)
{
    size_t n = 128, nn = n * n;
    int periods = 8;
    double ior = 1.333, elevation = 50, zenith = 90 - elevation, lambda = 0.6 / (double)n, e = elevation * PI / 180;
    double sin_t = sin(zenith * PI / 180) / ior, tan_t = sin_t / sqrt(1 - sin_t * sin_t), K = 2 * PI * periods;
    double M = (travel_x(e, ior, 1e-5) - travel_x(e, ior, -1e-5)) / 2e-5;
    double *h = malloc(nn * sizeof *h), *out = malloc(nn * sizeof *out);
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) h[j * n + i] = 2e-6 * cos(K * (double)i / (double)n);
    double k = 2 * PI / lambda, kp = -(k / ior) * sin(zenith * PI / 180);
    /* tolerances: the wave is exact; a beam's cells err at second order
     * in their size; a bilinear ray splat puts a displaced lattice's
     * density up to half a ray spacing off (K / 2 rad at one ray per
     * pixel), so rays are 8 x 8 here */
    const struct { ct_propagator_kind kind; size_t rays; double tol; const char *name; } kinds[] = {
        {CT_PROP_BEAM, 1, 5e-3, "beam"}, {CT_PROP_RAY, 8, 0.03, "ray (8 x 8)"}, {CT_PROP_ASM, 0, 1e-6, "asm"}};
    double first_order = 0;
    for (size_t q = 0; q < 3; q++) {
        double worst = 0, zs[] = {0.2, 0.6, 1.5};
        for (size_t d = 0; d < 3; d++) {
            ct_optics o = {.n = n, .tile = 1, .wavelength = lambda, .ior = ior, .kind = kinds[q].kind,
                           .precision = CT_DOUBLE, .effort = CT_FFT_ESTIMATE, .supersample = kinds[q].rays,
                           .sun = {.elevation_deg = elevation}};
            if (intensity(&o, h, NULL, zs[d], out)) return 1;
            double z = zs[d], want = K * z * tan_t - atan2(cos(e) / sin(e) - tan_t, z * M * K);
            if (kinds[q].kind == CT_PROP_ASM) {
                want = 0.5 * z * (sqrt(k * k - (kp + K) * (kp + K)) - sqrt(k * k - (kp - K) * (kp - K)));
                first_order = fmax(first_order, fabs(want - K * z * tan_t) / (K * z * tan_t));
            }
            worst = fmax(worst, fabs(wrapped(harmonic_phase(out, n, periods) - want)));
        }
        char name[120];
        snprintf(name, sizeof name, "%s: the pattern moves away from the sun by z tan(theta_t)", kinds[q].name);
        printf("# %s: worst phase error %.3g rad (of %.3g rad at 1.5 m)\n", name, worst, K * 1.5 * tan_t);
        CHECK(worst < kinds[q].tol, name, "phase error %.3g rad", worst);
    }
    printf("# the exact wave's shift is K z tan(theta_t) within %.3g (relative; O(K^2 / k^2))\n", first_order);
    CHECK(first_order < 1e-2, "asm: the exact shift is z tan(theta_t) to first order", "%.3g", first_order);
    free(h), free(out);
    return 0;
}

static int energy(void)
{
    size_t n = 96, nn = n * n;
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n, sp.seed = 11;
    ct_surface *s;
    MUST(ct_surface_create(&sp, &s));
    double *h = malloc(nn * sizeof *h), *out = malloc(nn * sizeof *out);
    MUST(ct_surface_heights(s, 0, h));
    const ct_sun suns[] = {{0, 0, 0}, {50, 75, 0}, {65, 200, CT_SUN_RADIUS}};  /* elevation, azimuth, radius */
    double worst = 0;
    for (int kind = CT_PROP_ASM; kind <= CT_PROP_BEAM; kind++)
        for (size_t q = 0; q < 3; q++) {
            /* lambda = dx / 2: no bin of the tilted disc is evanescent, so
             * the waves keep every bit of energy too */
            ct_optics o = {.n = n, .tile = 1, .wavelength = 0.5 / (double)n, .ior = 1.333, .kind = (ct_propagator_kind)kind,
                           .precision = CT_DOUBLE, .effort = CT_FFT_ESTIMATE, .sun = suns[q]};
            if (intensity(&o, h, NULL, 0.9, out)) return 1;
            double sum = 0;
            for (size_t i = 0; i < nn; i++) sum += out[i];
            worst = fmax(worst, fabs(sum / (double)nn - 1));
        }
    CHECK(worst < 1e-10, "mean intensity 1 for every propagator and sun", "worst %.3g", worst);
    CHECK(fabs(ct_screen_factor(1.333, 0) - 0.333 / 1.333) < 1e-15 && ct_screen_factor(1.333, 30) > ct_screen_factor(1.333, 90) && ct_screen_factor(1.333, 90) == ct_screen_factor(1.333, 0),
          "screen factor: (n-1)/n overhead (elevation 90, or 0 as in a zeroed ct_sun), larger for a low sun", "%.17g", ct_screen_factor(1.333, 0));
    free(h), free(out);
    ct_surface_destroy(s);
    return 0;
}

/* a rolled by (di, dj) pixels: out[j][i] = a[j - dj][i - di], periodic */
static void roll(const double *a, size_t n, size_t di, size_t dj, double *out)
{
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) out[((j + dj) % n) * n + (i + di) % n] = a[j * n + i];
}

static int translation(void)
{
    size_t n = 64, nn = n * n, di = 23, dj = 41;
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n, sp.rms_slope = 0.15, sp.seed = 5;
    ct_surface *s;
    MUST(ct_surface_create(&sp, &s));
    double *h = malloc(nn * sizeof *h), *hr = malloc(nn * sizeof *hr), *a = malloc(nn * sizeof *a);
    double *ar = malloc(nn * sizeof *ar), *b = malloc(nn * sizeof *b);
    MUST(ct_surface_heights(s, 0, h));
    roll(h, n, di, dj, hr);
    /* rms slope 0.15 spreads the light ~2.4 pixels per meter of depth here:
     * 1.5 m crosses the seam by a few pixels, 60 m by more than two tiles */
    const double depths[] = {0.2, 1.5, 60};
    const ct_sun suns[] = {{0, 0, 0}, {55, 120, CT_SUN_RADIUS}};  /* elevation, azimuth, radius */
    double worst = 0;
    for (int rays = 1; rays <= 2; rays++)
        for (size_t q = 0; q < 2; q++)
            for (size_t d = 0; d < 3; d++) {
                ct_optics o = {.n = n, .tile = 1, .wavelength = 0.5 / (double)n, .ior = 1.333, .kind = CT_PROP_BEAM,
                               .supersample = rays, .precision = CT_DOUBLE, .effort = CT_FFT_ESTIMATE, .sun = suns[q]};
                if (intensity(&o, h, NULL, depths[d], a) || intensity(&o, hr, NULL, depths[d], b)) return 1;
                roll(a, n, di, dj, ar);
                double top = 0, diff = 0;
                for (size_t i = 0; i < nn; i++) top = fmax(top, ar[i]), diff = fmax(diff, fabs(ar[i] - b[i]));
                worst = fmax(worst, diff / top);
            }
    CHECK(worst < 1e-11, "beams over a rolled surface give the rolled slice (seam, margins, folding)",
          "worst difference %.3g of the peak", worst);
    free(h), free(hr), free(a), free(ar), free(b);
    ct_surface_destroy(s);
    return 0;
}

int main(void)
{
    if (quantized_tilt() || grating_shift() || energy() || translation()) return 1;
    CHECK_DONE();
}
