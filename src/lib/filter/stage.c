/*
 * stage.c -- the per-depth filters' stage: one r2c / c2r pair per slice,
 * the slice's spectrum multiplied by the product of the gains of the
 * filters that act at its depth (filter.h). A slice aligned as FFTW
 * planned (the library's own buffers are) is transformed where it lies
 * (an out-of-place r2c leaves its input alone); any other goes through the
 * scratch's real array. Non-negative kernels on a non-negative slice give
 * >= 0 exactly, so what comes back below 0 is the transforms' rounding
 * (~1e-6 in float where rays left a pixel dark): it is set to 0.
 */
#include "filter/filter.h"
#include "core/buffers.h"
#include "core/fft.h"
#include "core/base.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* As many filters as the physics has: the disk, the water, the sky. */
#define MAX_FILTERS 4

struct ct_filters {
    size_t n, nh;
    ct_precision precision;
    void *fwd, *inv;   /* fftw(f)_plan, executed on each scratch's buffers (new-array) */
    size_t count;
    const struct ct_filter *filter[MAX_FILTERS];
    void *self[MAX_FILTERS];
};

/* One thread's buffers, in the slices' precision: a real array (a
 * kernel, or an unaligned slice's copy), a half spectrum, the product of
 * the gains, one filter's gain while the product is formed. */
struct ct_filters_scratch {
    const ct_filters *owner;
    void *real, *spec, *gain;
    void *own[MAX_FILTERS];
};

static size_t value_bytes(ct_precision p) { return p == CT_DOUBLE ? sizeof(double) : sizeof(float); }

/* Plans the r2c / c2r pair in the slices' precision on scratch arrays. */
static ct_status plan_pair(ct_filters *st, unsigned flags)
{
    size_t n = st->n, e = value_bytes(st->precision);
    void *real = fftw_malloc(n * n * e), *spec = fftw_malloc(2 * n * st->nh * e);  /* MEASURE overwrites them */
    if (!real || !spec) {
        fftw_free(real), fftw_free(spec);
        CT_FAIL(CT_ENOMEM, "filters: out of memory");
    }
    if (st->precision == CT_DOUBLE) {
        st->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, real, spec, flags);
        st->inv = fftw_plan_dft_c2r_2d((int)n, (int)n, spec, real, flags);
    } else {
        st->fwd = fftwf_plan_dft_r2c_2d((int)n, (int)n, real, spec, flags);
        st->inv = fftwf_plan_dft_c2r_2d((int)n, (int)n, spec, real, flags);
    }
    fftw_free(real), fftw_free(spec);
    if (!st->fwd || !st->inv) CT_FAIL(CT_EFFTW, "filters: FFTW could not plan %zu x %zu", n, n);
    return CT_OK;
}

ct_status ct_filters_create(size_t n, ct_precision precision, ct_fft_effort effort, ct_filters **out)
{
    *out = NULL;
    if (n < 2 || n > CT_MAX_N)
        CT_FAIL(n > CT_MAX_N ? CT_ELIMIT : CT_EINVAL, "filters: N = %zu: accepted 2 .. %d", n, CT_MAX_N);
    if ((unsigned)precision > CT_DOUBLE) CT_FAIL(CT_EINVAL, "filters: unknown precision %d", (int)precision);
    ct_filters *st = calloc(1, sizeof *st);
    if (!st) CT_FAIL(CT_ENOMEM, "filters: out of memory");
    st->n = n;
    st->nh = n / 2 + 1;
    st->precision = precision;
    ct_status s = plan_pair(st, ct_fftw_flags(effort));
    if (s != CT_OK) {
        ct_filters_destroy(st);
        return s;
    }
    return *out = st, CT_OK;
}

ct_status ct_filters_add(ct_filters *st, const struct ct_filter *filter, void *self)
{
    if (st->count == MAX_FILTERS) {
        filter->destroy(self);
        CT_FAIL(CT_ELIMIT, "filters: at most %d per slice", MAX_FILTERS);
    }
    st->filter[st->count] = filter;
    st->self[st->count++] = self;
    return CT_OK;
}

size_t ct_filters_size(const ct_filters *st) { return st->n; }
ct_precision ct_filters_precision(const ct_filters *st) { return st->precision; }

void ct_filters_destroy(ct_filters *st)
{
    if (!st) return;
    for (size_t f = 0; f < st->count; f++) st->filter[f]->destroy(st->self[f]);
    void *plans[] = {st->fwd, st->inv};
    for (size_t i = 0; i < 2; i++) {
        if (!plans[i]) continue;
        if (st->precision == CT_DOUBLE) fftw_destroy_plan(plans[i]);
        else fftwf_destroy_plan(plans[i]);
    }
    free(st);
}

ct_status ct_filters_scratch_create(const ct_filters *st, ct_filters_scratch **out)
{
    *out = NULL;
    ct_filters_scratch *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "filters: out of memory");
    size_t e = value_bytes(st->precision), half = st->n * st->nh * e;
    s->owner = st;
    s->real = ct_alloc_big(st->n * st->n * e);
    s->spec = ct_alloc_big(2 * half);
    s->gain = ct_alloc_big(half);
    ct_status status = s->real && s->spec && s->gain ? CT_OK : ct_fail(CT_ENOMEM, "filters: out of memory");
    for (size_t f = 0; status == CT_OK && f < st->count; f++)
        status = st->filter[f]->scratch_create(st->self[f], &s->own[f]);
    if (status != CT_OK) {
        ct_filters_scratch_destroy(s);
        return status;
    }
    return *out = s, CT_OK;
}

void ct_filters_scratch_destroy(ct_filters_scratch *s)
{
    if (!s) return;
    for (size_t f = 0; f < s->owner->count; f++)
        if (s->own[f]) s->owner->filter[f]->scratch_destroy(s->own[f]);
    ct_free_big(s->real), ct_free_big(s->spec), ct_free_big(s->gain);
    free(s);
}

/* Only constants act (the sky): the slice times the scale, plus the
 * offset, in place, without a transform. */
#define SCALE(REAL)                                                                 \
    do {                                                                            \
        REAL *restrict v = slice, a = (REAL)scale, b = (REAL)offset;                \
        for (size_t i = 0; i < nn; i++) v[i] = v[i] * a + b;                        \
    } while (0)

/* r2c, multiply by the gain (and the scale), c2r, clamp at 0 (the file's
 * comment). */
#define FILTER(FFTW, REAL)                                                          \
    do {                                                                            \
        REAL *in = slice;                                                           \
        int direct = FFTW##alignment_of(in) == FFTW##alignment_of(s->real);         \
        if (!direct) memcpy(s->real, slice, nn * sizeof(REAL)), in = s->real;       \
        FFTW##execute_dft_r2c(st->fwd, in, s->spec);                                \
        REAL *restrict spec = s->spec;                                              \
        const REAL *restrict gain = s->gain;                                        \
        if (scale != 1) {                                                           \
            REAL sc = (REAL)scale;                                                  \
            for (size_t b = 0; b < count; b++) spec[2 * b] *= gain[b] * sc, spec[2 * b + 1] *= gain[b] * sc; \
        } else {                                                                    \
            for (size_t b = 0; b < count; b++) spec[2 * b] *= gain[b], spec[2 * b + 1] *= gain[b]; \
        }                                                                           \
        spec[0] += (REAL)offset; /* the mean bin: c2r adds it to every value */     \
        FFTW##execute_dft_c2r(st->inv, s->spec, in);                                \
        for (size_t i = 0; i < nn; i++) in[i] = in[i] < 0 ? 0 : in[i];              \
        if (!direct) memcpy(slice, s->real, nn * sizeof(REAL));                     \
    } while (0)

CT_HOT static void apply_cloned(const ct_filters *st, ct_filters_scratch *s, double z, void *slice)
{
    size_t n = st->n, nn = n * n, count = n * st->nh, gains = 0, constants = 0;
    double offset = 0, scale = 1;
    struct ct_filter_transform t = {st->fwd, s->real, s->spec};
    for (size_t f = 0; f < st->count; f++) {
        const struct ct_filter *fl = st->filter[f];
        if (fl->identity(st->self[f], z)) continue;
        if (fl->offset) offset += fl->offset(st->self[f], z), constants++;
        if (fl->scale) scale *= fl->scale(st->self[f], z), constants++;
        else fl->gain(st->self[f], s->own[f], &t, z, gains++ > 0, s->gain);
    }
    if (!gains && constants && st->precision == CT_DOUBLE) SCALE(double);
    else if (!gains && constants) SCALE(float);
    if (!gains) return;
    if (st->precision == CT_DOUBLE) FILTER(fftw_, double);
    else FILTER(fftwf_, float);
}

/* The clones of a non-static function would be exported whatever the
 * visibility (GCC 12): the entry point is a plain function. */
void ct_filters_apply(const ct_filters *st, ct_filters_scratch *s, double z, void *slice)
{
    apply_cloned(st, s, z, slice);
}

struct ct_filters_size ct_filters_model(double n, int sun_disk, int water, int sky)
{
    /* the estimate holds double precision's buffers, the larger; the sky
     * alone is a pass over the slice (a scale and an offset), with a
     * kernel one more factor in the gain's multiplication */
    double half = n * (floor(n / 2) + 1) * 16;
    if (!sun_disk && !water && !sky) return (struct ct_filters_size){0};
    struct ct_filters_size m = {.scratch = 12 * (n * n) + half, .transforms = 1, .slice_cost = 1.5};
    if (!sun_disk && !water) m.transforms = 0, m.slice_cost = 0.1;
    if (water) {
        /* its kernel (the far part on a grid 4 x coarser), its r2c and an
         * exponential a bin: ~1.2 ms a slice at N = 512 here, two bare
         * transforms (docs/BENCHMARKS.md) */
        m.scratch += 9 * n * 8 + n * 8;     /* the far table, a row's run */
        m.scratch += 2.5 * n * n;           /* the coarse grid and its rows spread: (N/4)^2 + N^2/4 doubles */
        m.transforms += 0.5;
        m.slice_cost += 2.0;
    }
    return m;
}

int ct_filters_compact(const ct_filters *st)
{
    return !st || st->count == 0 || (st->count == 1 && st->filter[0]->reach && st->filter[0]->row);
}

size_t ct_filters_reach(const ct_filters *st, double z, int transposed)
{
    if (!st || st->count == 0 || st->filter[0]->identity(st->self[0], z)) return 0;
    return st->filter[0]->reach(st->self[0], z, transposed);
}

int ct_filters_row(const ct_filters *st, ct_filters_scratch *s, double z, const void *slice, size_t y, int transposed,
                   double *out)
{
    if (!st || st->count == 0 || st->filter[0]->identity(st->self[0], z)) return 0;
    st->filter[0]->row(st->self[0], s->own[0], z, slice, y, transposed, out);
    return 1;
}
