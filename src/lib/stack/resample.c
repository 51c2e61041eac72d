/*
 * resample.c -- lateral downsampling of intensity slices (--out-size).
 *
 * Area (the default): output pixel I covers [I s - s/2, I s + s/2] in input
 * pixels (s = N / M, the same centres as the samples: sample I sits at
 * I dx'), input pixel i covers [i - 1/2, i + 1/2], and each input pixel
 * weighs by its overlap, divided by s; the tile wraps. The filter is
 * separable, so the rows are filtered, then the columns. Every weight is
 * >= 0 and every input pixel is shared out whole, so the mean is kept and
 * nothing is negative.
 *
 * Band: |psi|^2 has twice the bandwidth of psi, so decimation would alias;
 * this keeps exactly the Fourier modes an M x M grid can hold (|m|, |l| <
 * M/2, the Nyquist row and column dropped) and evaluates them on that grid:
 * an ideal low-pass followed by exact resampling, the mean (mode 0) kept.
 * Its side lobes go below 0 beside sharp foci.
 */
#include "stack/resample.h"
#include "core/buffers.h"
#include "core/base.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct ct_resampler {
    size_t n, m;
    ct_precision precision;
    ct_out_filter filter;
    double *in;            /* N x N real; area: N x M, the rows filtered */
    double *out;           /* M x M real */
    /* band */
    fftw_complex *spec;    /* N x (N/2+1) */
    fftw_complex *small;   /* M x (M/2+1) */
    fftw_plan fwd, inv;
    /* area: output pixel I takes taps input pixels from first[I] (mod N) */
    size_t taps;
    long *first;
    double *weight;        /* M x taps */
    double *row;           /* N: the row being filtered */
};

/* The overlaps of output pixel I's square with the input pixels, per axis. */
static void area_weights(ct_resampler *r)
{
    double s = (double)r->n / (double)r->m;
    for (size_t I = 0; I < r->m; I++) {
        double lo = (double)I * s - s / 2, hi = lo + s;
        long i0 = (long)floor(lo + 0.5);
        r->first[I] = i0;
        for (size_t k = 0; k < r->taps; k++) {
            double a = fmax(lo, (double)(i0 + (long)k) - 0.5), b = fmin(hi, (double)(i0 + (long)k) + 0.5);
            r->weight[I * r->taps + k] = b > a ? (b - a) / s : 0;
        }
    }
}

static ct_status plan_band(ct_resampler *r)
{
    size_t n = r->n, m = r->m;
    r->spec = ct_alloc_big(n * (n / 2 + 1) * sizeof *r->spec);
    r->small = ct_alloc_big(m * (m / 2 + 1) * sizeof *r->small);
    if (!r->spec || !r->small) CT_FAIL(CT_ENOMEM, "resampler: out of memory");
    r->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, r->in, r->spec, FFTW_ESTIMATE);
    r->inv = fftw_plan_dft_c2r_2d((int)m, (int)m, r->small, r->out, FFTW_ESTIMATE);
    if (!r->fwd || !r->inv) CT_FAIL(CT_EFFTW, "resampler: FFTW could not plan %zu -> %zu", n, m);
    return CT_OK;
}

static ct_status plan_area(ct_resampler *r)
{
    r->taps = (size_t)ceil((double)r->n / (double)r->m) + 1;  /* a square of width s meets at most ceil(s) + 1 pixels */
    r->first = malloc(r->m * sizeof *r->first);
    r->weight = malloc(r->m * r->taps * sizeof *r->weight);
    r->row = malloc(r->n * sizeof *r->row);
    if (!r->first || !r->weight || !r->row) CT_FAIL(CT_ENOMEM, "resampler: out of memory");
    area_weights(r);
    return CT_OK;
}

ct_status ct_resampler_create(size_t n, size_t m, ct_out_filter filter, ct_precision precision, ct_resampler **out)
{
    *out = NULL;
    if (n > CT_MAX_N) CT_FAIL(CT_ELIMIT, "resampler: N = %zu: accepted up to %d", n, CT_MAX_N);
    if (m < 2 || m > n) CT_FAIL(CT_EINVAL, "output size %zu: accepted 2 .. N = %zu", m, n);
    if (filter != CT_OUT_AREA && filter != CT_OUT_BAND)
        CT_FAIL(CT_EINVAL, "output filter %d: accepted %s", (int)filter, ct_name_list(CT_NAMES_OUT_FILTER));
    ct_resampler *r = calloc(1, sizeof *r);
    if (!r) CT_FAIL(CT_ENOMEM, "resampler: out of memory");
    r->n = n, r->m = m, r->precision = precision, r->filter = filter;
    r->in = ct_alloc_big(n * n * sizeof *r->in);
    r->out = ct_alloc_big(m * m * sizeof *r->out);
    ct_status st = (r->in && r->out) ? CT_OK : ct_fail(CT_ENOMEM, "resampler: out of memory");
    if (st == CT_OK) st = filter == CT_OUT_BAND ? plan_band(r) : plan_area(r);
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
    free(r->first), free(r->weight), free(r->row);
    free(r);
}

/* Modes kept per axis: |k| < M/2 (for even M the Nyquist mode is dropped:
 * it cannot be represented symmetrically). */
static long keep(size_t m) { return (long)((m - 1) / 2); }

static void run_band(ct_resampler *r)
{
    size_t n = r->n, m = r->m, nh = n / 2 + 1, mh = m / 2 + 1;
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
}

/* Output pixel I of a line of n values at stride: its taps' weighted sum. */
static double area_tap(const ct_resampler *r, size_t I, const double *line, size_t stride)
{
    long n = (long)r->n, i = ((r->first[I] % n) + n) % n;
    const double *w = r->weight + I * r->taps;
    double sum = 0;
    for (size_t k = 0; k < r->taps; k++, i = i + 1 == n ? 0 : i + 1) sum += w[k] * line[(size_t)i * stride];
    return sum;
}

/* The rows into the first N x M of in (in place: each row is copied out
 * whole before its M values land at or before its start), then the
 * columns into out. */
static void run_area(ct_resampler *r)
{
    size_t n = r->n, m = r->m;
    double *row = r->row;
    for (size_t y = 0; y < n; y++) {
        memcpy(row, r->in + y * n, n * sizeof *row);
        for (size_t I = 0; I < m; I++) r->in[y * m + I] = area_tap(r, I, row, 1);
    }
    for (size_t I = 0; I < m; I++)
        for (size_t J = 0; J < m; J++) r->out[J * m + I] = area_tap(r, J, r->in + I, m);
}

void ct_resampler_run(ct_resampler *r, const void *slice, void *out)
{
    size_t nn = r->n * r->n;
    for (size_t i = 0; i < nn; i++)
        r->in[i] = r->precision == CT_DOUBLE ? ((const double *)slice)[i] : ((const float *)slice)[i];
    if (r->filter == CT_OUT_BAND) run_band(r);
    else run_area(r);
    for (size_t i = 0; i < r->m * r->m; i++) {
        if (r->precision == CT_DOUBLE) ((double *)out)[i] = r->out[i];
        else ((float *)out)[i] = (float)r->out[i];
    }
}
