/*
 * test_gratings.c -- the propagator against exact solutions.
 *
 * A phase grating h = A cos(Kx) with M whole periods on the tile has the
 * exact diffracted field (Jacobi-Anger)
 *     psi(x, z) = sum_m i^m J_m(a) e^{i m K x} e^{i z (kz_m - k)},
 *     a = k (n-1)/n A,  kz_m = sqrt(k^2 - m^2 K^2),
 * and each order m sits on DFT bin m*M, so the discrete angular spectrum
 * must agree with the sum to rounding at any depth (docs/physics.md, "Stam's wave model").
 * The 2D grating A (cos Kx + cos Ky) is the double sum with
 * kz = sqrt(k^2 - (m^2 + l^2) K^2); Fresnel has its own paraxial sum with
 * z (kz - k) replaced by -z q^2 / (2k). The reference below is written from
 * those formulas alone, with J_m from the C library (jn).
 */
#include "caustab.h"
#include "check.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TWO_PI 6.28318530717958647692

struct grating {
    size_t n;
    double tile, amplitude, wavelength, ior;
    long periods;
    int dims;
    ct_propagator_kind kind;
};

/* exp(i z (kz - k)) for transverse q^2, exact or paraxial. */
static double complex order_phase(const struct grating *g, double q2, double z)
{
    double k = TWO_PI / g->wavelength;
    if (g->kind == CT_PROP_FRESNEL) {
        double cyc = -z * q2 / (2 * k) / TWO_PI;
        cyc -= rint(cyc);
        return cexp(I * TWO_PI * cyc);
    }
    if (q2 >= k * k) return exp(-z * sqrt(q2 - k * k)) * cexp(-I * fmod(k * z, TWO_PI));
    double cyc = -z * q2 / (k + sqrt(k * k - q2)) / TWO_PI;
    cyc -= rint(cyc);
    return cexp(I * TWO_PI * cyc);
}

static double bessel(int m, double a) { return m >= 0 ? jn(m, a) : ((m & 1) ? -jn(-m, a) : jn(-m, a)); }

static double complex ipow(int m)
{
    static const double complex p[4] = {1, I, -1, -I};
    return p[((m % 4) + 4) % 4];
}

/* Exact intensity on the grid at depth z into out[n*n]. */
static void reference(const struct grating *g, double z, double *out)
{
    size_t n = g->n;
    double k = TWO_PI / g->wavelength, a = k * (g->ior - 1) / g->ior * g->amplitude;
    double K = TWO_PI * (double)g->periods / g->tile;
    int mmax = (int)(a + 12 * cbrt(a) + 10);
    int lmax = g->dims == 2 ? mmax : 0;
    double complex *row = calloc(n, sizeof *row), *field = calloc(n * n, sizeof *field);
    for (int l = -lmax; l <= lmax; l++) {
        double complex cl = g->dims == 2 ? ipow(l) * bessel(l, a) : 1;
        if (cabs(cl) < 1e-18) continue;
        for (size_t i = 0; i < n; i++) row[i] = 0;
        for (int m = -mmax; m <= mmax; m++) {
            double complex c = ipow(m) * bessel(m, a) * order_phase(g, K * K * ((double)m * m + (double)l * l), z);
            for (size_t i = 0; i < n; i++) {
                long ph = ((long)m * g->periods * (long)i) % (long)n;
                row[i] += c * cexp(I * TWO_PI * (double)ph / (double)n);
            }
        }
        for (size_t j = 0; j < n; j++) {
            long ph = ((long)l * g->periods * (long)j) % (long)n;
            double complex ey = cl * cexp(I * TWO_PI * (double)ph / (double)n);
            for (size_t i = 0; i < n; i++) field[j * n + i] += ey * row[i];
        }
    }
    for (size_t i = 0; i < n * n; i++) out[i] = creal(field[i] * conj(field[i]));
    free(row);
    free(field);
}

/* Worst rel L2 error of the library over depths, for the grating. */
static int run(const struct grating *g, ct_precision prec, const double *depths, size_t nd, double *worst)
{
    size_t n = g->n;
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.kind = CT_SURFACE_SINE;
    sp.n = n;
    sp.tile = g->tile;
    sp.amplitude = g->amplitude;
    sp.sine_period = g->tile / (double)g->periods;
    sp.sine_dims = g->dims;
    ct_surface *s;
    MUST(ct_surface_create(&sp, &s));
    double *h = malloc(n * n * sizeof *h), *ref = malloc(n * n * sizeof *ref), *got = malloc(n * n * sizeof *got);
    float *gotf = malloc(n * n * sizeof *gotf);
    MUST(ct_surface_heights(s, 0, h));
    ct_optics o = {.n = n, .tile = g->tile, .wavelength = g->wavelength, .ior = g->ior,
                   .kind = g->kind, .precision = prec, .effort = CT_FFT_ESTIMATE};
    ct_propagator *p;
    ct_workspace *ws;
    MUST(ct_propagator_create(&o, &p));
    MUST(ct_workspace_create(p, &ws));
    MUST(ct_propagator_set_heights(p, h));
    *worst = 0;
    for (size_t d = 0; d < nd; d++) {
        reference(g, depths[d], ref);
        MUST(ct_propagator_intensity(p, depths[d], ws, prec == CT_FLOAT ? (void *)gotf : (void *)got));
        if (prec == CT_FLOAT)
            for (size_t i = 0; i < n * n; i++) got[i] = gotf[i];
        double e = rel_l2(got, ref, n * n);
        if (!(e <= *worst)) *worst = e;  /* NaN sticks */
    }
    ct_workspace_destroy(ws);
    ct_propagator_destroy(p);
    ct_surface_destroy(s);
    free(h), free(ref), free(got), free(gotf);
    return 0;
}

int main(void)
{
    /* z up to 100 L; a = 2 rad and 4 periods: orders to |m| ~ 17 */
    const double depths[] = {0, 0.013, 0.1, 0.37, 1, 3.3, 10, 41, 100};
    size_t nd = sizeof depths / sizeof depths[0];
    double dx = 1.0 / 256, lambda = 2 * dx, k = TWO_PI / lambda;
    double amp = 2.0 / (k * 0.333 / 1.333);
    struct {
        const char *name;
        struct grating g;
        ct_precision prec;
        double tol;
    } cases[] = {
        {"grating 1D asm double", {256, 1, amp, lambda, 1.333, 4, 1, CT_PROP_ASM}, CT_DOUBLE, 1e-11},
        {"grating 1D asm float", {256, 1, amp, lambda, 1.333, 4, 1, CT_PROP_ASM}, CT_FLOAT, 1e-6},
        {"grating 2D asm double", {128, 1, amp, 2.0 / 128, 1.333, 3, 2, CT_PROP_ASM}, CT_DOUBLE, 1e-11},
        {"grating 2D asm float", {128, 1, amp, 2.0 / 128, 1.333, 3, 2, CT_PROP_ASM}, CT_FLOAT, 1e-6},
        {"grating 1D fresnel double", {256, 1, amp, lambda, 1.333, 4, 1, CT_PROP_FRESNEL}, CT_DOUBLE, 1e-11},
        {"grating 1D fresnel float", {256, 1, amp, lambda, 1.333, 4, 1, CT_PROP_FRESNEL}, CT_FLOAT, 1e-6},
        {"grating 2D fresnel double", {128, 1, amp, 2.0 / 128, 1.333, 3, 2, CT_PROP_FRESNEL}, CT_DOUBLE, 1e-11},
        /* short wavelength: a = 20 rad, strong focusing, odd N; 2 periods keep
         * orders past N/2 below 1e-16 (N/2 > M (a + 12 a^(1/3))) */
        {"grating 1D asm double, a = 20, N = 255", {255, 1, 20.0 / (TWO_PI / 0.002 * 0.333 / 1.333), 0.002, 1.333, 2, 1, CT_PROP_ASM}, CT_DOUBLE, 1e-11},
        {"grating 1D asm float, a = 20, N = 255", {255, 1, 20.0 / (TWO_PI / 0.002 * 0.333 / 1.333), 0.002, 1.333, 2, 1, CT_PROP_ASM}, CT_FLOAT, 1e-6},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double worst;
        if (run(&cases[c].g, cases[c].prec, depths, nd, &worst)) return 1;
        CHECK(worst <= cases[c].tol, cases[c].name, "rel L2 %.3g > %.1g", worst, cases[c].tol);
        printf("# %s: worst rel L2 %.3g over z = 0 .. 100 L\n", cases[c].name, worst);
    }
    CHECK_DONE();
}
