/*
 * test_invariants.c -- properties any exact propagator has, checked on a
 * random ocean screen (no reference solution needed, as in FFTW's own
 * self-tests):
 *   - Parseval: mean intensity 1 at every depth when no bin is evanescent;
 *   - composition: P(z1) P(z2) = P(z1 + z2);
 *   - reversibility: P(-z) P(z) = identity on propagating spectra;
 *   - z = 0 gives the screen itself, I = 1.
 * The wavelength is below sqrt(2) dx, so no bin is evanescent.
 */
#include "caustab.h"
#include "check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int make(ct_precision prec, ct_propagator_kind kind, const double *h, size_t n,
                double lambda, ct_propagator **p, ct_workspace **ws)
{
    ct_optics o = {.n = n, .tile = 1, .wavelength = lambda, .ior = 1.333, .kind = kind,
                   .precision = prec, .effort = CT_FFT_ESTIMATE};
    MUST(ct_propagator_create(&o, p));
    MUST(ct_workspace_create(*p, ws));
    MUST(ct_propagator_set_heights(*p, h));
    return 0;
}

int main(void)
{
    size_t n = 192, nn = n * n;
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n;
    sp.rms_slope = 0.15;
    sp.seed = 7;
    ct_surface *s;
    MUST(ct_surface_create(&sp, &s));
    double *h = malloc(nn * sizeof *h);
    MUST(ct_surface_heights(s, 0.3, h));
    double lambda = 1.2 / (double)n;  /* < sqrt(2) dx: nothing evanescent */
    const double depths[] = {0, 0.05, 0.4, 1.7, 12, 300};

    /* Parseval, float and double, both propagators */
    for (int prec = CT_FLOAT; prec <= CT_DOUBLE; prec++)
        for (int kind = CT_PROP_ASM; kind <= CT_PROP_FRESNEL; kind++) {
            ct_propagator *p;
            ct_workspace *ws;
            if (make((ct_precision)prec, (ct_propagator_kind)kind, h, n, lambda, &p, &ws)) return 1;
            void *out = malloc(nn * sizeof(double));
            double worst = 0;
            for (size_t d = 0; d < sizeof depths / sizeof depths[0]; d++) {
                MUST(ct_propagator_intensity(p, depths[d], ws, out));
                double sum = 0;
                for (size_t i = 0; i < nn; i++)
                    sum += prec == CT_FLOAT ? ((float *)out)[i] : ((double *)out)[i];
                worst = fmax(worst, fabs(sum / (double)nn - 1));
            }
            double tol = prec == CT_FLOAT ? 1e-6 : 1e-12;
            char name[96];
            snprintf(name, sizeof name, "mean intensity 1 (%s, %s)", ct_name(CT_NAMES_PRECISION, prec),
                     ct_name(CT_NAMES_PROPAGATOR, kind));
            CHECK(worst <= tol, name, "|mean - 1| = %.3g > %.1g", worst, tol);
            free(out);
            ct_workspace_destroy(ws);
            ct_propagator_destroy(p);
        }

    /* composition and reversibility, double */
    ct_propagator *p, *q;
    ct_workspace *wp, *wq;
    if (make(CT_DOUBLE, CT_PROP_ASM, h, n, lambda, &p, &wp)) return 1;
    if (make(CT_DOUBLE, CT_PROP_ASM, h, n, lambda, &q, &wq)) return 1;
    double *a = malloc(2 * nn * sizeof *a), *b = malloc(2 * nn * sizeof *b), *c = malloc(2 * nn * sizeof *c);
    const double pairs[][2] = {{0.3, 0.9}, {2.5, 17.0}, {0.01, 250.0}};
    double worst = 0;
    for (size_t i = 0; i < 3; i++) {
        MUST(ct_propagator_field(p, pairs[i][0], wp, a));
        MUST(ct_propagator_set_field(q, a));
        MUST(ct_propagator_field(q, pairs[i][1], wq, b));
        MUST(ct_propagator_field(p, pairs[i][0] + pairs[i][1], wp, c));
        worst = fmax(worst, rel_l2(b, c, 2 * nn));
    }
    CHECK(worst <= 1e-12, "P(z1) P(z2) = P(z1 + z2)", "rel L2 %.3g", worst);

    worst = 0;
    MUST(ct_propagator_field(p, 0, wp, c)); /* psi0 */
    for (size_t d = 1; d < sizeof depths / sizeof depths[0]; d++) {
        MUST(ct_propagator_field(p, depths[d], wp, a));
        MUST(ct_propagator_set_field(q, a));
        MUST(ct_propagator_field(q, -depths[d], wq, b));
        worst = fmax(worst, rel_l2(b, c, 2 * nn));
    }
    CHECK(worst <= 1e-12, "P(-z) P(z) = identity", "rel L2 %.3g", worst);

    /* z = 0 is the screen: |psi0|^2 = 1 everywhere, and its phase is k (n-1)/n h */
    double phase_err = 0, amp_err = 0, k = 6.28318530717958647692 / lambda;
    for (size_t i = 0; i < nn; i++) {
        double re = c[2 * i], im = c[2 * i + 1];
        amp_err = fmax(amp_err, fabs(re * re + im * im - 1));
        double want = k * 0.333 / 1.333 * h[i], got = atan2(im, re);
        phase_err = fmax(phase_err, fabs(remainder(got - want, 6.28318530717958647692)));
    }
    CHECK(amp_err < 1e-13 && phase_err < 1e-11, "z = 0 is the phase screen exp(i k (n-1)/n h)",
          "amplitude error %.3g, phase error %.3g rad", amp_err, phase_err);

    ct_workspace_destroy(wp);
    ct_workspace_destroy(wq);
    ct_propagator_destroy(p);
    ct_propagator_destroy(q);
    ct_surface_destroy(s);
    free(h), free(a), free(b), free(c);
    CHECK_DONE();
}
