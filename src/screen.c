/*
 * screen.c -- the phase screen and its sampling rule.
 *
 * A column of water of height h delays the wave by (n-1) h of optical path
 * relative to air, so the screen is psi0 = exp(i phi), phi = k (n-1)/n h with
 * k the wavenumber in water (physics.md section 1); ct_screen_sample in
 * internal.h forms it, the propagator stores it. This file holds the rule
 * that decides whether the grid resolves it, and the wavelength choice.
 * The screen is resolved while k (n-1)/n |grad h| < pi/dx; slopes come from
 * the spectral derivative, which is the slope of the trigonometric
 * interpolant the grid represents.
 */
#include "internal.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>

/* i k_axis * H for one axis of the half spectrum (Nyquist bin zeroed: its
 * derivative is not real). */
static void derivative(const fftw_complex *hs, fftw_complex *ds, size_t n,
                       double tile, int axis)
{
    size_t nh = n / 2 + 1;
    double dk = CT_TWO_PI / tile;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < nh; i++) {
            size_t idx = axis == 0 ? i : j;
            long m = idx <= n / 2 ? (long)idx : (long)idx - (long)n;
            if (n % 2 == 0 && idx == n / 2) m = 0;
            double k = m * dk / (double)(n * n);  /* with the 1/N^2 of c2r */
            size_t b = j * nh + i;
            ds[b][0] = -k * hs[b][1];
            ds[b][1] = k * hs[b][0];
        }
}

ct_status ct_slope_stats(const double *h, size_t n, double tile,
                         double *max_slope, double *rms_slope)
{
    size_t nh = n / 2 + 1, nn = n * n;
    double *real = fftw_alloc_real(nn), *gx = fftw_alloc_real(nn);
    fftw_complex *hs = fftw_alloc_complex(n * nh), *ds = fftw_alloc_complex(n * nh);
    ct_status st = CT_OK;
    if (!real || !gx || !hs || !ds) {
        st = ct_fail(CT_ENOMEM, "slope of %zu x %zu heights: out of memory", n, n);
        goto done;
    }
    fftw_plan fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, real, hs, FFTW_ESTIMATE);
    fftw_plan inv = fftw_plan_dft_c2r_2d((int)n, (int)n, ds, real, FFTW_ESTIMATE);
    if (!fwd || !inv) {
        st = ct_fail(CT_EFFTW, "slope: FFTW plan %zu x %zu failed", n, n);
    } else {
        for (size_t i = 0; i < nn; i++) real[i] = h[i];
        fftw_execute(fwd);
        derivative(hs, ds, n, tile, 0);
        fftw_execute(inv);
        for (size_t i = 0; i < nn; i++) gx[i] = real[i];
        derivative(hs, ds, n, tile, 1);
        fftw_execute(inv);
        double max2 = 0, sum2 = 0;
        for (size_t i = 0; i < nn; i++) {
            double g2 = gx[i] * gx[i] + real[i] * real[i];
            sum2 += g2;
            if (g2 > max2) max2 = g2;
        }
        *max_slope = sqrt(max2);
        *rms_slope = sqrt(sum2 / (double)nn);
    }
    if (fwd) fftw_destroy_plan(fwd);
    if (inv) fftw_destroy_plan(inv);
done:
    fftw_free(real);
    fftw_free(gx);
    fftw_free(hs);
    fftw_free(ds);
    return st;
}

ct_status ct_max_slope(const double *h, size_t n, double tile, double *slope)
{
    double rms;
    return ct_slope_stats(h, n, tile, slope, &rms);
}

ct_status ct_choose_wavelength(ct_wavelength_rule rule, double given,
                               double max_slope, size_t n, double tile,
                               double ior, double *lambda)
{
    double dx = tile / (double)n;
    double lambda_min = 2.0 * dx * (ior - 1.0) / ior * max_slope;
    switch (rule) {
    case CT_WAVELENGTH_MORAVEC: *lambda = 2.0 * dx; return CT_OK;
    case CT_WAVELENGTH_AUTO:
        *lambda = lambda_min > 0 ? CT_SAMPLING_MARGIN * lambda_min : 2.0 * dx;
        return CT_OK;
    case CT_WAVELENGTH_GIVEN:
        if (!(given > 0) || !isfinite(given))
            CT_FAIL(CT_EINVAL, "wavelength %g m: must be > 0", given);
        *lambda = given;
        return CT_OK;
    }
    CT_FAIL(CT_EINVAL, "unknown wavelength rule %d", (int)rule);
}
