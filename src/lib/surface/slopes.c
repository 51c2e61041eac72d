/*
 * slopes.c -- the slopes of a height field, and its trigonometric
 * interpolant on a finer grid: what the grid's N x N samples represent
 * (the band-limited periodic surface through them), by spectral
 * differentiation and zero padding. The sampling rule of the screen
 * (screen.c), the ocean's rms-slope normalization (surface.c), the rays'
 * and refined beams' facets and the exported normals all read the surface
 * through these.
 */
#include "surface/slopes.h"
#include "core/buffers.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* i k_axis * H / div for one axis of the half spectrum (Nyquist bin
 * zeroed: its derivative is not real); div N^2 for a spectrum from r2c. */
static void derivative(const fftw_complex *hs, fftw_complex *ds, size_t n,
                       double tile, int axis, double div)
{
    size_t nh = n / 2 + 1;
    double dk = CT_TWO_PI / tile;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < nh; i++) {
            size_t idx = axis == 0 ? i : j;
            long m = idx <= n / 2 ? (long)idx : (long)idx - (long)n;
            if (n % 2 == 0 && idx == n / 2) m = 0;
            double k = m * dk / div;
            size_t b = j * nh + i;
            ds[b][0] = -k * hs[b][1];
            ds[b][1] = k * hs[b][0];
        }
}

/* The gradient's transforms, planned once (FFTW_ESTIMATE) and executed
 * on each caller's own arrays (FFTW's new-array execute: thread-safe, the
 * same arithmetic as the planned arrays, given the same alignment). */
struct ct_slope_plan {
    size_t n;
    double tile;
    fftw_plan fwd, inv;
};

/* The caller's scratch: real N^2, two half spectra, gx N^2; offsets in
 * doubles, each a multiple of 8 (64 bytes) from a ct_alloc_big base. */
static size_t round8(size_t v) { return (v + 7) / 8 * 8; }
static size_t half_doubles(size_t n) { return round8(2 * n * (n / 2 + 1)); }

size_t ct_slope_work_bytes(size_t n)
{
    return (2 * round8(n * n) + 2 * half_doubles(n)) * sizeof(double);
}

void ct_slope_plan_destroy(ct_slope_plan *sp)
{
    if (!sp) return;
    if (sp->fwd) fftw_destroy_plan(sp->fwd);
    if (sp->inv) fftw_destroy_plan(sp->inv);
    free(sp);
}

ct_status ct_slope_plan_create(size_t n, double tile, int from_heights, ct_slope_plan **out)
{
    *out = NULL;
    ct_slope_plan *sp = calloc(1, sizeof *sp);
    double *work = ct_alloc_big(ct_slope_work_bytes(n));
    if (!sp || !work) {
        free(sp), ct_free_big(work);
        CT_FAIL(CT_ENOMEM, "slope of %zu x %zu heights: out of memory", n, n);
    }
    sp->n = n, sp->tile = tile;
    double *real = work;
    fftw_complex *hs = (fftw_complex *)(work + round8(n * n)), *ds = (fftw_complex *)(work + round8(n * n) + half_doubles(n));
    if (from_heights) sp->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, real, hs, FFTW_ESTIMATE);
    sp->inv = fftw_plan_dft_c2r_2d((int)n, (int)n, ds, real, FFTW_ESTIMATE);
    ct_free_big(work);
    if ((from_heights && !sp->fwd) || !sp->inv) {
        ct_slope_plan_destroy(sp);
        CT_FAIL(CT_EFFTW, "slope: FFTW plan %zu x %zu failed", n, n);
    }
    return *out = sp, CT_OK;
}

/* gx into gx, gy into the scratch's real array (returned), from the half
 * spectrum hs of the heights times div. */
static const double *gradient_of_spectrum(const ct_slope_plan *sp, const fftw_complex *hs, double div, double *work,
                                          double *gx)
{
    size_t n = sp->n, nn = n * n;
    double *real = work;
    fftw_complex *ds = (fftw_complex *)(work + round8(nn) + half_doubles(n));
    for (int axis = 0; axis < 2; axis++) {
        derivative(hs, ds, n, sp->tile, axis, div);
        fftw_execute_dft_c2r(sp->inv, ds, axis == 0 ? gx : real);
    }
    return real;
}

/* The same from the heights (their r2c: N^2 times the spectrum). */
static const double *gradient_into(const ct_slope_plan *sp, const double *h, double *work, double *gx)
{
    size_t n = sp->n, nn = n * n;
    double *real = work;
    fftw_complex *hs = (fftw_complex *)(work + round8(nn));
    for (size_t i = 0; i < nn; i++) real[i] = h[i];
    fftw_execute_dft_r2c(sp->fwd, real, hs);
    return gradient_of_spectrum(sp, hs, (double)(n * n), work, gx);
}

/* Max and rms |(gx, gy)|, and the largest slope along toward (or none). */
static void slope_stats_of(const ct_slope_plan *sp, const double *gx, const double *gy, const double *toward,
                           double *max_slope, double *rms_slope, double *max_toward)
{
    size_t nn = sp->n * sp->n;
    double max2 = 0, sum2 = 0, up = 0;
    for (size_t i = 0; i < nn; i++) {
        double g2 = gx[i] * gx[i] + gy[i] * gy[i];
        sum2 += g2;
        if (g2 > max2) max2 = g2;
        if (toward) up = fmax(up, toward[0] * gx[i] + toward[1] * gy[i]);
    }
    *max_slope = sqrt(max2);
    *rms_slope = sqrt(sum2 / (double)nn);
    if (max_toward) *max_toward = up;
}

/* The scratch's gx array (ct_slope_work_bytes). */
static double *gx_of(const ct_slope_plan *sp, void *work) { return (double *)work + round8(sp->n * sp->n) + 2 * half_doubles(sp->n); }

void ct_slope_plan_stats(const ct_slope_plan *sp, const double *h, const double *toward, void *work,
                         double *max_slope, double *rms_slope, double *max_toward)
{
    double *gx = gx_of(sp, work);
    const double *gy = gradient_into(sp, h, work, gx);
    slope_stats_of(sp, gx, gy, toward, max_slope, rms_slope, max_toward);
}

void ct_slope_plan_stats_spectrum(const ct_slope_plan *sp, const void *spectrum, const double *toward, void *work,
                                  double *max_slope, double *rms_slope, double *max_toward)
{
    double *gx = gx_of(sp, work);
    const double *gy = gradient_of_spectrum(sp, spectrum, 1.0, work, gx);
    slope_stats_of(sp, gx, gy, toward, max_slope, rms_slope, max_toward);
}

/* One-off uses: a plan and scratch for one call. */
static ct_status with_plan(size_t n, double tile, ct_slope_plan **sp, double **work)
{
    *work = NULL;
    CT_TRY(ct_slope_plan_create(n, tile, 1, sp));
    if (!(*work = ct_alloc_big(ct_slope_work_bytes(n)))) {
        ct_slope_plan_destroy(*sp);
        *sp = NULL;
        CT_FAIL(CT_ENOMEM, "slope of %zu x %zu heights: out of memory", n, n);
    }
    return CT_OK;
}

ct_status ct_gradient(const double *h, size_t n, double tile, double *gx, double *gy)
{
    ct_slope_plan *sp;
    double *work;
    CT_TRY(with_plan(n, tile, &sp, &work));
    const double *g = gradient_into(sp, h, work, gx);
    memcpy(gy, g, n * n * sizeof *gy);
    ct_free_big(work);
    ct_slope_plan_destroy(sp);
    return CT_OK;
}

ct_status ct_slope_stats(const double *h, size_t n, double tile, const double *toward,
                         double *max_slope, double *rms_slope, double *max_toward)
{
    ct_slope_plan *sp;
    double *work;
    CT_TRY(with_plan(n, tile, &sp, &work));
    ct_slope_plan_stats(sp, h, toward, work, max_slope, rms_slope, max_toward);
    ct_free_big(work);
    ct_slope_plan_destroy(sp);
    return CT_OK;
}

ct_status ct_max_slope(const double *h, size_t n, double tile, double *slope)
{
    double rms;
    return ct_slope_stats(h, n, tile, NULL, slope, &rms, NULL);
}

/* h, dh/dx, dh/dy of the trigonometric interpolant on the S N x S N grid
 * from the N x N samples: the spectrum zero-padded (the Nyquist modes of an
 * even N dropped), times i k for the derivatives. */
ct_status ct_surface_interpolant(const double *h, size_t n, double tile, size_t s, double *out[3])
{
    size_t m = n * s, nh = n / 2 + 1, mh = m / 2 + 1;
    double *in = fftw_alloc_real(n * n), *res = fftw_alloc_real(m * m);
    fftw_complex *spec = fftw_alloc_complex(n * nh), *big = fftw_alloc_complex(m * mh);
    ct_status st = (in && res && spec && big) ? CT_OK : ct_fail(CT_ENOMEM, "surface interpolant: out of memory");
    fftw_plan fwd = st == CT_OK ? fftw_plan_dft_r2c_2d((int)n, (int)n, in, spec, FFTW_ESTIMATE) : NULL;
    fftw_plan inv = st == CT_OK ? fftw_plan_dft_c2r_2d((int)m, (int)m, big, res, FFTW_ESTIMATE) : NULL;
    if (st == CT_OK && (!fwd || !inv)) st = ct_fail(CT_EFFTW, "surface interpolant: FFTW could not plan %zu -> %zu", n, m);
    if (st == CT_OK) {
        memcpy(in, h, n * n * sizeof *in);
        fftw_execute(fwd);
        long keep = (long)((n - 1) / 2);
        double dk = CT_TWO_PI / tile, scale = 1.0 / ((double)n * (double)n);
        for (int which = 0; which < 3; which++) {
            memset(big, 0, m * mh * sizeof *big);
            for (long l = -keep; l <= keep; l++)
                for (long c = 0; c <= keep; c++) {
                    size_t src = (size_t)(l < 0 ? l + (long)n : l) * nh + (size_t)c;
                    size_t dst = (size_t)(l < 0 ? l + (long)m : l) * mh + (size_t)c;
                    double re = spec[src][0] * scale, im = spec[src][1] * scale;
                    double k = which == 1 ? (double)c * dk : which == 2 ? (double)l * dk : 0;
                    big[dst][0] = which ? -k * im : re;  /* i k H */
                    big[dst][1] = which ? k * re : im;
                }
            fftw_execute(inv);
            memcpy(out[which], res, m * m * sizeof *res);
        }
    }
    if (fwd) fftw_destroy_plan(fwd);
    if (inv) fftw_destroy_plan(inv);
    fftw_free(in), fftw_free(res), fftw_free(spec), fftw_free(big);
    return st;
}
