/*
 * test_focus.c -- the sign convention and the focal depth.
 *
 * Crests of h = A cos(Kx) are converging lenses (light travels down, the
 * screen phase is +k (n-1)/n h): geometric optics puts the first focus, a
 * cusp, under the crests at z_f = n / ((n-1) A K^2) (docs/physics.md, "Geometric optics"). The
 * wave maximum sits a little beyond z_f (diffraction), so the test asks for
 * the first maximum of I(crest, z) in a band [z_f, 1.3 z_f] and for light
 * gathered under crests and taken from troughs before the focus. A flipped
 * sign would move everything by half a period.
 */
#include "caustab.h"
#include "check.h"

#include <math.h>
#include <stdlib.h>

int main(void)
{
    size_t n = 512;
    double L = 1, A = 0.025, ior = 1.333, a = 30;
    long periods = 2;
    double K = 6.28318530717958647692 * (double)periods / L;
    double zf = ior / ((ior - 1) * A * K * K);
    double k = a / ((ior - 1) / ior * A), lambda = 6.28318530717958647692 / k;
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.kind = CT_SURFACE_SINE;
    sp.n = n;
    sp.tile = L;
    sp.amplitude = A;
    sp.sine_period = L / (double)periods;
    ct_surface *s;
    MUST(ct_surface_create(&sp, &s));
    double *h = malloc(n * n * sizeof *h), *I = malloc(n * n * sizeof *I);
    MUST(ct_surface_heights(s, 0, h));
    ct_optics o = {.n = n, .tile = L, .wavelength = lambda, .ior = ior, .kind = CT_PROP_ASM,
                   .precision = CT_DOUBLE, .effort = CT_FFT_ESTIMATE};
    ct_propagator *p;
    ct_workspace *ws;
    MUST(ct_propagator_create(&o, &p));
    MUST(ct_workspace_create(p, &ws));
    MUST(ct_propagator_set_heights(p, h));

    size_t crest = 0, trough = n / (2 * (size_t)periods);  /* x = 0 and x = L/4 */
    MUST(ct_propagator_intensity(p, 0.5 * zf, ws, I));
    CHECK(I[crest] > 1.2 && I[trough] < 0.8, "light gathers under crests before the focus",
          "I(crest) = %.3g, I(trough) = %.3g at z = z_f/2", I[crest], I[trough]);

    size_t steps = 400;
    double zmax = -1, prev = -1, prev2 = -1;
    for (size_t i = 0; i <= steps && zmax < 0; i++) {
        double z = zf * (0.5 + 1.5 * (double)i / (double)steps);
        MUST(ct_propagator_intensity(p, z, ws, I));
        if (prev2 >= 0 && prev > prev2 && prev >= I[crest]) zmax = zf * (0.5 + 1.5 * (double)(i - 1) / (double)steps);
        prev2 = prev;
        prev = I[crest];
    }
    printf("# geometric focus z_f = %.4g m; first wave maximum under the crest at %.4g m (%.3f z_f)\n",
           zf, zmax, zmax / zf);
    CHECK(zmax >= zf && zmax <= 1.3 * zf, "first maximum just beyond z_f = n/((n-1) A K^2)",
          "first maximum at %.4g z_f", zmax / zf);
    ct_workspace_destroy(ws);
    ct_propagator_destroy(p);
    ct_surface_destroy(s);
    free(h), free(I);
    CHECK_DONE();
}
