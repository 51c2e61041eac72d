/*
 * resample.c -- band-limited lateral downsampling of intensity slices.
 * |psi|^2 has twice the bandwidth of psi, so decimation would alias; this
 * keeps exactly the Fourier modes an M x M grid can hold (|m|, |l| < M/2,
 * the Nyquist row and column dropped) and evaluates them on that grid: an
 * ideal low-pass followed by exact resampling. The mean (mode 0) is kept,
 * so a downsampled slice still has mean intensity 1.
 */
#include "internal.h"

#include <fftw3.h>
#include <stdlib.h>
#include <string.h>

struct ct_resampler {
    size_t n, m;
    ct_precision precision;
    double *in;            /* N x N real */
    fftw_complex *spec;    /* N x (N/2+1) */
    fftw_complex *small;   /* M x (M/2+1) */
    double *out;           /* M x M real */
    fftw_plan fwd, inv;
};

ct_status ct_resampler_create(size_t n, size_t m, ct_precision precision, ct_resampler **out)
{
    *out = NULL;
    if (n > CT_MAX_N) CT_FAIL(CT_ELIMIT, "resampler: N = %zu: accepted up to %d", n, CT_MAX_N);
    if (m < 2 || m > n) CT_FAIL(CT_EINVAL, "output size %zu: accepted 2 .. N = %zu", m, n);
    ct_resampler *r = calloc(1, sizeof *r);
    if (!r) CT_FAIL(CT_ENOMEM, "resampler: out of memory");
    r->n = n, r->m = m, r->precision = precision;
    r->in = ct_alloc_big(n * n * sizeof *r->in);
    r->spec = ct_alloc_big(n * (n / 2 + 1) * sizeof *r->spec);
    r->small = ct_alloc_big(m * (m / 2 + 1) * sizeof *r->small);
    r->out = ct_alloc_big(m * m * sizeof *r->out);
    ct_status st = (r->in && r->spec && r->small && r->out) ? CT_OK : ct_fail(CT_ENOMEM, "resampler: out of memory");
    if (st == CT_OK) {
        r->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, r->in, r->spec, FFTW_ESTIMATE);
        r->inv = fftw_plan_dft_c2r_2d((int)m, (int)m, r->small, r->out, FFTW_ESTIMATE);
        if (!r->fwd || !r->inv) st = ct_fail(CT_EFFTW, "resampler: FFTW could not plan %zu -> %zu", n, m);
    }
    if (st != CT_OK) {
        ct_resampler_destroy(r);
        return st;
    }
    return *out = r, CT_OK;
}

void ct_resampler_destroy(ct_resampler *r)
{
    if (!r) return;
    if (r->fwd) fftw_destroy_plan(r->fwd);
    if (r->inv) fftw_destroy_plan(r->inv);
    ct_free_big(r->in), ct_free_big(r->spec), ct_free_big(r->small), ct_free_big(r->out);
    free(r);
}

/* Modes kept per axis: |k| < M/2 (for even M the Nyquist mode is dropped:
 * it cannot be represented symmetrically). */
static long keep(size_t m) { return (long)((m - 1) / 2); }

void ct_resampler_run(ct_resampler *r, const void *slice, void *out)
{
    size_t n = r->n, m = r->m, nn = n * n, nh = n / 2 + 1, mh = m / 2 + 1;
    for (size_t i = 0; i < nn; i++)
        r->in[i] = r->precision == CT_DOUBLE ? ((const double *)slice)[i] : ((const float *)slice)[i];
    fftw_execute(r->fwd);
    memset(r->small, 0, m * mh * sizeof *r->small);
    long k = keep(m);
    double scale = 1.0 / ((double)n * (double)n);
    for (long l = -k; l <= k; l++) {
        size_t src = (size_t)(l < 0 ? l + (long)n : l), dst = (size_t)(l < 0 ? l + (long)m : l);
        for (long c = 0; c <= k; c++) {
            r->small[dst * mh + (size_t)c][0] = r->spec[src * nh + (size_t)c][0] * scale;
            r->small[dst * mh + (size_t)c][1] = r->spec[src * nh + (size_t)c][1] * scale;
        }
    }
    fftw_execute(r->inv);
    for (size_t i = 0; i < m * m; i++) {
        if (r->precision == CT_DOUBLE) ((double *)out)[i] = r->out[i];
        else ((float *)out)[i] = (float)r->out[i];
    }
}
