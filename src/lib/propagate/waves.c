/*
 * waves.c -- the wave propagators (asm, fresnel): free-space propagation
 * of the screen to any depth.
 *
 * psi(z) = IFFT( FFT(psi0) * H(z) ) on the periodic tile. The tile's
 * periodicity is the physics (a tiled pool), so there is no padding and no
 * band limit: H is exact at every DFT frequency at any depth.
 *   angular spectrum: H = exp(i z (kz - k)), z (kz - k) = -z q^2 / (k + kz),
 *                     evanescent (q > k): H = exp(-z sqrt(q^2 - k^2) - i k z);
 *   Fresnel:          H = exp(-i z q^2 / (2k)).
 * Both are "phase rate x depth": the depth-independent rate (cycles per
 * meter) of each bin is tabulated once in double; per depth the phase
 * z * rate is reduced to [-1/2, 1/2] cycles in double before sin/cos, which
 * keeps float results exact to rounding at z = 10^4 L (docs/physics.md).
 * An oblique sun (docs/physics.md, "Oblique sun"): the field under the
 * surface is u(x) e^{i kp.x}, kp = -(k/n) cos(e) (cos a, sin a) conserved
 * across the interface; the periodic envelope u propagates with
 * H(q) = exp(i z (kz(q + kp) - kz0)), kz0 = k cos(theta_t), formed as
 * -z (|q|^2 + 2 q.kp) / (kz + kz0) (Fresnel: its expansion to second order
 * in q about the tilted carrier), and |u|^2 is the periodic intensity in
 * world coordinates. H then depends on the signs of kx, ky: full tables.
 * The object owns its FFTW plans and aligned buffers; plans are made once
 * and executed with the new-array interface from any number of threads.
 */
#define _POSIX_C_SOURCE 200809L
#include "propagate/method.h"
#include "core/buffers.h"
#include "core/fft.h"
#include "core/trig.h"
#include "screen/light.h"
#include "screen/screen.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct waves waves;
typedef struct waves_scratch waves_scratch;
typedef struct waves_line waves_line;

/* The precision-specific part, a table of functions (waves_kernels.h). */
struct kernels {
    size_t element;  /* sizeof(REAL) */
    void (*intensity)(const waves *, double, waves_scratch *, void *);
    void (*field)(const waves *, double, waves_scratch *, double *);
    void (*load_heights)(waves *, const double *);
    void (*load_field)(waves *, const double *);
    void (*row_energy)(const waves *, size_t, double *);
    ct_status (*plan)(waves *);
    void (*unplan)(waves *);
    void (*line_intensity)(const waves *, waves_line *, double, void *);
    void (*line_twist)(const waves *, waves_line *, double);
    ct_status (*line_plan)(const waves *, waves_line *);
    void (*line_unplan)(waves_line *);
};

struct waves {
    ct_optics o;
    const struct kernels *kern;
    size_t n, nq;       /* N, and N/2 + 1 (the quadrant side) */
    double k;           /* wavenumber in water [rad/m] */
    double scale;       /* 1/N^2 */
    double screen_factor; /* phase per height: k c h (ct_screen_factor) */
    double kp[2];       /* lateral wave vector of the tilted wave [rad/m] */
    double kz0;         /* its vertical wavenumber k cos(theta_t) [rad/m] */
    int oblique;        /* kp != 0: full tables, H row by row */
    double *rate;       /* [l][m] quadrant (oblique: full grid): phase rate [cycles/m] */
    double *decay;      /* the same bins: evanescent decay [1/m], 0 if propagating */
    size_t *prop_end;   /* quadrant, per row l: first evanescent m */
    void *spectrum;     /* FFT(psi0), N*N complex REAL */
    size_t ld;          /* row stride of a scratch: N rounded up to 64 bytes */
    size_t block;       /* columns per strip of the column pass */
    size_t col_ld;      /* complex values between the rows of a transposed strip */
    void *plan_fwd;     /* 2D forward, in place on the spectrum */
    void *plan_row;     /* 1D inverse of one row, in place */
    void *plan_col;     /* block columns of a strip, in place */
    void *plan_col_rest;/* the last, narrower strip (N % block columns) */
};

/* One thread's buffers. */
struct waves_scratch {
    void *work;         /* N rows of ld complex REAL: psi after the row pass */
    void *block;        /* one strip, N x block complex REAL */
    void *hq, *hfull;   /* one quadrant row and one full row of H */
};

/* A line summed from the twisted spectrum. */
struct waves_line {
    int axis;           /* 0: along x at fixed y; 1: along y at fixed x */
    void *twisted;      /* the spectrum times e^{i k position}, folded over
                           the summed axis: (N/2+1) x N or N x (N/2+1) */
    void *hq;           /* a transfer row */
    void *g;            /* N complex REAL: the line's spectrum, then psi */
    double *factors;    /* cos, then sin, of k 2 pi position / L for the N wave numbers */
    void *plan;         /* 1D inverse, in place on g */
};

#define KSUFFIX f
#define KFLOAT 1
#define REAL float
#define FFTW(x) fftwf_##x
#include "waves_kernels.h"
#undef KSUFFIX
#undef KFLOAT
#undef REAL
#undef FFTW

#define KSUFFIX d
#define KFLOAT 0
#define REAL double
#define FFTW(x) fftw_##x
#include "waves_kernels.h"
#undef KSUFFIX
#undef KFLOAT
#undef REAL
#undef FFTW

static const struct kernels *const kernel_tables[] = {
    [CT_FLOAT] = &kernels_f,
    [CT_DOUBLE] = &kernels_d,
};

/* |q|^2, q.kp and |q + kp|^2 of bin (m, l). */
static double bin_big2(const waves *p, double m, double l, double *q2, double *qk)
{
    double dk = CT_TWO_PI / p->o.tile;
    *q2 = dk * dk * (m * m + l * l);
    *qk = dk * (m * p->kp[0] + l * p->kp[1]);
    return p->oblique ? *q2 + 2 * *qk + p->kp[0] * p->kp[0] + p->kp[1] * p->kp[1] : *q2;
}

/* Phase rate [cycles/m] and evanescent decay [1/m] of the envelope's bin
 * (m, l) (wave numbers in steps of 2 pi / L, signed) for a propagator
 * kind: H = exp(i z (kz(q + kp) - kz0)) in its stable form. Overhead
 * (kp = 0, kz0 = k) these are -q^2 / (k + kz) and -q^2 / (2k). */
static void bin_rate(const waves *p, ct_propagator_kind kind, double m, double l, double *rate,
                     double *decay)
{
    double k2 = p->k * p->k, q2, qk, big2 = bin_big2(p, m, l, &q2, &qk);
    *rate = *decay = 0;
    if (kind == CT_PROP_FRESNEL) {
        double c = p->kz0;
        *rate = (p->oblique ? -qk / c - q2 / (2 * c) - qk * qk / (2 * c * c * c) : -q2 / (2.0 * p->k)) / CT_TWO_PI;
    } else if (big2 >= k2) {
        *decay = sqrt(big2 - k2);
    } else {
        *rate = -(q2 + 2 * qk) / (sqrt(k2 - big2) + p->kz0) / CT_TWO_PI;
    }
}

/* Whether bin (m, l) is evanescent (bin_rate's decay > 0), without the root. */
static int bin_evanescent(const waves *p, double m, double l)
{
    double q2, qk;
    return bin_big2(p, m, l, &q2, &qk) > p->k * p->k;
}

/* Overhead: the quadrant m, l = 0 .. N/2 (H is even in both); obliquely
 * every bin of the grid, [l][m] in FFT order. */
static void fill_tables(waves *p)
{
    size_t n = p->n, side = p->oblique ? n : p->nq;
    for (size_t l = 0; l < side; l++) {
        double lf = p->oblique && l > n / 2 ? (double)l - (double)n : (double)l;
        if (!p->oblique) p->prop_end[l] = p->nq;
        for (size_t m = 0; m < side; m++) {
            double mf = p->oblique && m > n / 2 ? (double)m - (double)n : (double)m;
            size_t b = l * side + m;
            bin_rate(p, p->o.kind, mf, lf, &p->rate[b], &p->decay[b]);
            if (!p->oblique && p->decay[b] > 0 && p->prop_end[l] == p->nq) p->prop_end[l] = m;
        }
    }
}

/* The wave part: tables, plans, the spectrum. */
static ct_status create_wave(waves *p)
{
    size_t side = p->oblique ? p->n : p->nq;
    p->rate = ct_alloc_big(side * side * sizeof *p->rate);
    p->decay = ct_alloc_big(side * side * sizeof *p->decay);
    p->prop_end = malloc(p->nq * sizeof *p->prop_end);
    if (!p->rate || !p->decay || !p->prop_end)
        CT_FAIL(CT_ENOMEM, "propagator %zu x %zu: out of memory", p->n, p->n);
    CT_TRY(p->kern->plan(p));
    fill_tables(p);
    return CT_OK;
}

/* Radius q_s [rad/m] outside which the spectrum holds < 1e-6 of its
 * energy, from its energy per shell of radius s steps 2 pi / L. */
static double support_radius(const double *shell, size_t shells, double total, double dk)
{
    double outside = 0;
    for (size_t s = shells; s-- > 0;) {
        outside += shell[s];
        if (outside > 1e-6 * total) return (double)(s + 1) * dk;
    }
    return 0;
}

/* |Fresnel - exact| phase rate [cycles/m] of bin (m, l); infinite if it is
 * evanescent. */
static double fresnel_rate_error(const waves *p, double m, double l)
{
    double ra, da, rf, df;
    bin_rate(p, CT_PROP_ASM, m, l, &ra, &da);
    if (da > 0) return INFINITY;
    bin_rate(p, CT_PROP_FRESNEL, m, l, &rf, &df);
    return fabs(rf - ra);
}

/* The largest of it over the bins within r steps of the origin: the disk
 * only. Overhead both rates depend on |q|^2 alone and their difference
 * q^2 (1/(k + kz) - 1/(2k)) grows with it (and evanescence comes past
 * k), so each row's outermost bin is the one that counts. */
static double worst_fresnel_rate(const waves *p, double r)
{
    long n = (long)p->n, lo = -(n - n / 2 - 1), hi = n / 2, reach = r < (double)n ? (long)floor(r) : n;
    long first = lo > -reach ? lo : -reach, last = hi < reach ? hi : reach;
    double worst = 0;
    for (long l = first; l <= last; l++) {
        if (!p->oblique) {  /* |m| up to hi, either sign (lo >= -hi) */
            long m = last;
            while (m > 0 && (double)(m * m + l * l) > r * r) m--;
            if ((double)(m * m + l * l) <= r * r) worst = fmax(worst, fresnel_rate_error(p, (double)m, (double)l));
            continue;
        }
        for (long m = first; m <= last; m++)
            if ((double)(m * m + l * l) <= r * r) worst = fmax(worst, fresnel_rate_error(p, (double)m, (double)l));
    }
    return worst;
}

/* Evanescent share of the screen's energy, and the largest phase error
 * [rad] of Fresnel against the exact filter at depth z over the bins
 * inside the spectrum's support (infinite if one of them is evanescent).
 * One pass over the grid, then the support's disk. */
static ct_status wave_report(const waves *p, double z_max, ct_screen_report *r)
{
    size_t n = p->n, shells = p->nq * 2;
    double *shell = calloc(shells, sizeof *shell), *e = malloc(n * sizeof *e);
    double total = 0, ev = 0, dk = CT_TWO_PI / p->o.tile;
    if (!shell || !e) {
        free(shell), free(e);
        CT_FAIL(CT_ENOMEM, "screen report: out of memory");
    }
    int asm_kind = p->o.kind == CT_PROP_ASM;
    for (size_t j = 0; j < n; j++) {
        p->kern->row_energy(p, j, e);
        double l = j <= n / 2 ? (double)j : (double)j - (double)n;
        for (size_t i = 0; i < n; i++) {
            double m = i <= n / 2 ? (double)i : (double)i - (double)n;
            size_t s = (size_t)sqrt(m * m + l * l);
            total += e[i];
            shell[s < shells ? s : shells - 1] += e[i];
            if (asm_kind && bin_evanescent(p, m, l)) ev += e[i];
        }
    }
    double qs = support_radius(shell, shells, total, dk);
    free(shell), free(e);
    r->evanescent_share = total > 0 ? ev / total : 0;
    r->fresnel_error = fabs(z_max) * CT_TWO_PI * worst_fresnel_rate(p, qs / dk);
    return CT_OK;
}


/* ---------------------------------------------------------------- method */

static ct_status waves_report(const void *state, double max_slope, double z_max, ct_screen_report *r)
{
    const waves *p = state;
    r->lambda_min = ct_lambda_min(p->n, p->o.tile, p->screen_factor, max_slope);
    r->margin = r->lambda_min > 0 ? p->o.wavelength / r->lambda_min : INFINITY;
    r->aliased = r->margin < 1.0;
    r->n_needed = (size_t)ceil(CT_SAMPLING_MARGIN * r->lambda_min * (double)p->n / p->o.wavelength);
    return wave_report(p, z_max, r);
}

static void waves_destroy(void *state)
{
    waves *p = state;
    if (!p) return;
    p->kern->unplan(p);
    ct_free_big(p->rate);
    ct_free_big(p->decay);
    free(p->prop_end);
    free(p);
}

static ct_status waves_create(const ct_optics *optics, const ct_refraction *light, void **out)
{
    *out = NULL;
    waves *p = calloc(1, sizeof *p);
    if (!p) CT_FAIL(CT_ENOMEM, "propagator: out of memory");
    p->o = *optics;
    p->kern = kernel_tables[optics->precision];
    p->n = optics->n;
    p->nq = optics->n / 2 + 1;
    p->k = CT_TWO_PI / optics->wavelength;
    p->scale = 1.0 / ((double)p->n * (double)p->n);
    p->screen_factor = ct_screen_factor_zenith(optics->ior, ct_sun_zenith_deg(&optics->sun));
    p->oblique = light->sin_i != 0;
    double sin_t = light->sin_i / optics->ior;
    p->kp[0] = -p->k * sin_t * light->toward[0];  /* (k/n) sin(theta_i) away from the sun */
    p->kp[1] = -p->k * sin_t * light->toward[1];
    p->kz0 = p->oblique ? p->k * sqrt(1 - sin_t * sin_t) : p->k;
    size_t per_line = 64 / (2 * p->kern->element);
    p->ld = (p->n + per_line - 1) / per_line * per_line;
    /* column strips of 4 cache lines of columns, gathered transposed
     * (measured best at N = 256 .. 1024 by scripts/bench_slice on this
     * machine kind; the strip buffer stays in L2) */
    size_t lines = 4;
    p->block = p->n < lines * per_line ? p->n : lines * per_line;
    p->col_ld = p->n + per_line;
    ct_status st = create_wave(p);
    if (st != CT_OK) {
        waves_destroy(p);
        return st;
    }
    return *out = p, CT_OK;
}

static ct_status waves_set_heights(void *state, const double *h)
{
    waves *p = state;
    p->kern->load_heights(p, h);
    return CT_OK;
}

static ct_status waves_set_field(void *state, const double *psi0)
{
    waves *p = state;
    p->kern->load_field(p, psi0);
    return CT_OK;
}

static void waves_scratch_destroy(void *scratch)
{
    waves_scratch *ws = scratch;
    if (!ws) return;
    ct_free_big(ws->work);
    ct_free_big(ws->block);
    ct_free_big(ws->hq);
    ct_free_big(ws->hfull);
    free(ws);
}

static ct_status waves_scratch_create(const void *state, void **out)
{
    const waves *p = state;
    size_t e = p->kern->element;
    *out = NULL;
    waves_scratch *ws = calloc(1, sizeof *ws);
    if (!ws) CT_FAIL(CT_ENOMEM, "workspace: out of memory");
    ws->work = ct_alloc_big(2 * e * p->n * p->ld);
    ws->block = ct_alloc_big(2 * e * p->col_ld * p->block);
    ws->hq = ct_alloc_big(2 * e * p->nq);
    ws->hfull = ct_alloc_big(2 * e * p->n);
    if (!ws->work || !ws->block || !ws->hq || !ws->hfull) {
        waves_scratch_destroy(ws);
        CT_FAIL(CT_ENOMEM, "workspace %zu x %zu: out of memory", p->n, p->n);
    }
    return *out = ws, CT_OK;
}

static void waves_intensity(const void *state, double z, void *scratch, void *out)
{
    const waves *p = state;
    p->kern->intensity(p, z, scratch, out);
}

static void waves_field(const void *state, double z, void *scratch, double *out)
{
    const waves *p = state;
    p->kern->field(p, z, scratch, out);
}

/* A line is summed from the twisted spectrum (waves_kernels.h) when H is
 * even in kx and ky and nothing mixes lines: the sun overhead (the
 * caller also asks for a point: the disk mixes them). */
static int waves_line_summable(const void *state) { return !((const waves *)state)->oblique; }

static void waves_line_destroy(const void *state, void *line)
{
    waves_line *ln = line;
    if (!ln) return;
    ((const waves *)state)->kern->line_unplan(ln);
    ct_free_big(ln->twisted);
    ct_free_big(ln->factors);
    ct_free_big(ln->hq);
    ct_free_big(ln->g);
    free(ln);
}

static ct_status waves_line_create(const void *state, int axis, double position, void **out)
{
    const waves *p = state;
    size_t e = p->kern->element;
    *out = NULL;
    waves_line *ln = calloc(1, sizeof *ln);
    if (!ln) CT_FAIL(CT_ENOMEM, "section: out of memory");
    ln->axis = axis == 'x' ? 0 : 1;
    ln->twisted = ct_alloc_big(2 * e * p->n * p->nq);
    ln->hq = ct_alloc_big(2 * e * p->nq);
    ln->g = ct_alloc_big(2 * e * p->n);
    ln->factors = ct_alloc_big(2 * p->n * sizeof *ln->factors);
    ct_status st = (ln->twisted && ln->hq && ln->g && ln->factors) ? p->kern->line_plan(p, ln)
                                                                 : ct_fail(CT_ENOMEM, "line: out of memory");
    if (st != CT_OK) {
        waves_line_destroy(p, ln);
        return st;
    }
    p->kern->line_twist(p, ln, position);
    return *out = ln, CT_OK;
}

static void waves_line_intensity(const void *state, void *line, double z, void *out)
{
    const waves *p = state;
    p->kern->line_intensity(p, line, z, out);
}

/* The spectrum (2 e N^2) and the transfer tables (rate, decay: 16 bytes a
 * bin of the quadrant, obliquely of the grid); a scratch of N rows of ld
 * complex values and one strip; one inverse transform a slice, ~1.3
 * calibration transforms in float, ~2.3 in double, x1.3 obliquely (make
 * bench). */
static void waves_size(const struct ct_method_size_in *in, struct ct_method_size_out *out)
{
    double n = in->n, e = in->value, nq = floor(n / 2) + 1, per_line = 64 / (2 * e);
    double ld = ceil(n / per_line) * per_line, block = fmin(n, 4 * per_line), col_ld = n + per_line;
    double tables = 16.0 * (in->oblique ? n * n : nq * nq);
    *out = (struct ct_method_size_out){
        .state = 2.0 * e * (n * n) + tables,
        .scratch = 2.0 * e * n * ld + 2.0 * e * col_ld * block,
        .transforms = 1,
        .slice_cost = (e == 8 ? 2.3 : 1.3) * (in->oblique ? 1.3 : 1.0),
    };
}

#define WAVE_METHOD                                                             \
    {                                                                            \
        .create = waves_create, .destroy = waves_destroy,                        \
        .set_heights = waves_set_heights, .set_field = waves_set_field,          \
        .scratch_create = waves_scratch_create, .scratch_destroy = waves_scratch_destroy, \
        .intensity = waves_intensity, .field = waves_field,                      \
        .line_summable = waves_line_summable, .line_create = waves_line_create,  \
        .line_intensity = waves_line_intensity, .line_destroy = waves_line_destroy, \
        .report = waves_report, .size = waves_size,                              \
    }
const struct ct_method ct_method_asm = WAVE_METHOD;
const struct ct_method ct_method_fresnel = WAVE_METHOD;
