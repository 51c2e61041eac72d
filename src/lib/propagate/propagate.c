/*
 * propagate.c -- free-space propagation of the screen to any depth.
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
 * The geometric propagators (ray, beam) make no wave transforms; every
 * kind hands its slices to the filters (filter/: the sun's disk).
 * The object owns its FFTW plans and aligned buffers; plans are made once
 * and executed with the new-array interface from any number of threads.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/buffers.h"
#include "core/fft.h"
#include "core/trig.h"
#include "propagate/section.h"
#include "screen/light.h"
#include "filter/filter.h"
#include "propagate/rays.h"
#include "propagate/beams.h"
#include "screen/screen.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct ct_propagator;
struct ct_workspace;
struct ct_section;

/* The precision-specific part, a table of functions (propagate_kernels.h). */
struct kernels {
    size_t element;  /* sizeof(REAL) */
    void (*intensity)(const struct ct_propagator *, double, struct ct_workspace *, void *);
    void (*field)(const struct ct_propagator *, double, struct ct_workspace *, double *);
    void (*load_heights)(struct ct_propagator *, const double *);
    void (*load_field)(struct ct_propagator *, const double *);
    void (*row_energy)(const struct ct_propagator *, size_t, double *);
    ct_status (*plan)(struct ct_propagator *);
    void (*unplan)(struct ct_propagator *);
    void (*line_intensity)(const struct ct_propagator *, struct ct_section *, double, void *);
    void (*line_twist)(const struct ct_propagator *, struct ct_section *, double);
    ct_status (*line_plan)(const struct ct_propagator *, struct ct_section *);
    void (*line_unplan)(struct ct_section *);
};

struct ct_propagator {
    ct_optics o;
    const struct kernels *kern;
    size_t n, nq;       /* N, and N/2 + 1 (the quadrant side) */
    double k;           /* wavenumber in water [rad/m] */
    double scale;       /* 1/N^2 */
    ct_refraction light;/* the sun's direction in the water */
    double screen_factor; /* phase per height: k c h (ct_screen_factor) */
    double kp[2];       /* lateral wave vector of the tilted wave [rad/m] */
    double kz0;         /* its vertical wavenumber k cos(theta_t) [rad/m] */
    int oblique;        /* kp != 0: full tables, H row by row */
    int geometric;      /* ray or beam: no wave transforms */
    double *rate;       /* [l][m] quadrant (oblique: full grid): phase rate [cycles/m] */
    double *decay;      /* the same bins: evanescent decay [1/m], 0 if propagating */
    size_t *prop_end;   /* quadrant, per row l: first evanescent m */
    void *spectrum;     /* FFT(psi0), N*N complex REAL */
    size_t ld;          /* row stride of a workspace: N rounded up to 64 bytes */
    size_t block;       /* columns per strip of the column pass */
    size_t col_ld;      /* complex values between the rows of a transposed strip */
    void *plan_fwd;     /* 2D forward, in place on the spectrum */
    void *plan_row;     /* 1D inverse of one row, in place */
    void *plan_col;     /* block columns of a strip, in place */
    void *plan_col_rest;/* the last, narrower strip (N % block columns) */
    ct_rays *rays;      /* CT_PROP_RAY only */
    ct_beams *beams;    /* CT_PROP_BEAM only */
    ct_filters *filters;/* after propagation: the sun's disk, when it has a radius */
    int has_screen;
};

struct ct_workspace {
    const struct ct_propagator *owner;
    void *work;         /* N rows of ld complex REAL: psi after the row pass */
    void *block;        /* one strip, N x block complex REAL */
    void *hq, *hfull;   /* one quadrant row and one full row of H */
    ct_beam_scratch *beam; /* CT_PROP_BEAM: one slice's accumulation */
    ct_filters_scratch *filters; /* the filters' buffers */
};

struct ct_section {
    const struct ct_propagator *owner;
    int axis;           /* 0: along x at fixed y; 1: along y at fixed x */
    double position;    /* [m] */
    ct_workspace *ws;   /* from the full slice (geometric, oblique, sun disk): */
    void *slice;        /* its workspace and one slice */
    void *twisted;      /* the spectrum times e^{i k position}, folded over
                           the summed axis: (N/2+1) x N or N x (N/2+1) */
    void *hq;           /* a transfer row */
    void *g;            /* N complex REAL: the line's spectrum, then psi */
    double *rows;       /* beams: the two rows the line lies between, 2 N */
    ct_beams *transposed; /* beams along y: the owner's, transposed (its rows are the slice's columns) */
    double *factors;    /* cos, then sin, of k 2 pi position / L for the N wave numbers */
    void *plan;         /* 1D inverse, in place on g */
};

#define KSUFFIX f
#define KFLOAT 1
#define REAL float
#define FFTW(x) fftwf_##x
#include "propagate_kernels.h"
#undef KSUFFIX
#undef KFLOAT
#undef REAL
#undef FFTW

#define KSUFFIX d
#define KFLOAT 0
#define REAL double
#define FFTW(x) fftw_##x
#include "propagate_kernels.h"
#undef KSUFFIX
#undef KFLOAT
#undef REAL
#undef FFTW

static const struct kernels *const kernel_tables[] = {
    [CT_FLOAT] = &kernels_f,
    [CT_DOUBLE] = &kernels_d,
};

/* |q|^2, q.kp and |q + kp|^2 of bin (m, l). */
static double bin_big2(const ct_propagator *p, double m, double l, double *q2, double *qk)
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
static void bin_rate(const ct_propagator *p, ct_propagator_kind kind, double m, double l, double *rate,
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
static int bin_evanescent(const ct_propagator *p, double m, double l)
{
    double q2, qk;
    return bin_big2(p, m, l, &q2, &qk) > p->k * p->k;
}

/* Overhead: the quadrant m, l = 0 .. N/2 (H is even in both); obliquely
 * every bin of the grid, [l][m] in FFT order. */
static void fill_tables(ct_propagator *p)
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

static ct_status check_optics(const ct_optics *o)
{
    if (o->n < 2 || o->n > CT_MAX_N)
        CT_FAIL(o->n > CT_MAX_N ? CT_ELIMIT : CT_EINVAL,
                "grid size %zu: accepted 2 .. %d", o->n, CT_MAX_N);
    if (!(o->tile > 0) || !isfinite(o->tile))
        CT_FAIL(CT_EINVAL, "tile %g m: must be > 0", o->tile);
    if (!(o->wavelength > 0) || !isfinite(o->wavelength))
        CT_FAIL(CT_EINVAL, "wavelength %g m: must be > 0", o->wavelength);
    if (!(o->ior > 1) || !isfinite(o->ior))
        CT_FAIL(CT_EINVAL, "refractive index %g: must be > 1", o->ior);
    if ((unsigned)o->kind > CT_PROP_BEAM)
        CT_FAIL(CT_EINVAL, "unknown propagator %d", (int)o->kind);
    if ((unsigned)o->precision > CT_DOUBLE)
        CT_FAIL(CT_EINVAL, "unknown precision %d", (int)o->precision);
    CT_TRY(ct_check_sun(&o->sun));
    if ((unsigned)o->effort > CT_FFT_PATIENT)
        CT_FAIL(CT_EINVAL, "unknown planning effort %d", (int)o->effort);
    return CT_OK;
}

/* The wave part: tables, plans, the spectrum. */
static ct_status create_wave(ct_propagator *p)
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

/* The filters of each slice after propagation: none for a point sun. */
static ct_status create_filters(ct_propagator *p)
{
    if (!(p->o.sun.radius_deg > 0)) return CT_OK;
    CT_TRY(ct_filters_create(p->n, p->o.precision, p->o.effort, &p->filters));
    return ct_filters_add_sun_disk(p->filters, p->o.tile, &p->light, p->o.sun.radius_deg);
}

ct_status ct_propagator_create(const ct_optics *optics, ct_propagator **out)
{
    *out = NULL;
    CT_TRY(check_optics(optics));
    ct_propagator *p = calloc(1, sizeof *p);
    if (!p) CT_FAIL(CT_ENOMEM, "propagator: out of memory");
    p->o = *optics;
    p->kern = kernel_tables[optics->precision];
    p->n = optics->n;
    p->nq = optics->n / 2 + 1;
    p->k = CT_TWO_PI / optics->wavelength;
    p->scale = 1.0 / ((double)p->n * (double)p->n);
    ct_refraction_init(&p->light, &optics->sun, optics->ior, optics->fresnel);
    p->screen_factor = ct_screen_factor(optics->ior, optics->sun.zenith_deg);
    p->oblique = p->light.sin_i != 0;
    double sin_t = p->light.sin_i / optics->ior;
    p->kp[0] = -p->k * sin_t * p->light.toward[0];  /* (k/n) sin(theta_i) away from the sun */
    p->kp[1] = -p->k * sin_t * p->light.toward[1];
    p->kz0 = p->oblique ? p->k * sqrt(1 - sin_t * sin_t) : p->k;
    p->geometric = optics->kind == CT_PROP_RAY || optics->kind == CT_PROP_BEAM;
    size_t per_line = 64 / (2 * (optics->precision == CT_DOUBLE ? sizeof(double) : sizeof(float)));
    p->ld = (p->n + per_line - 1) / per_line * per_line;
    /* column strips of 4 cache lines of columns, gathered transposed
     * (measured best at N = 256 .. 1024 by scripts/bench_slice on this
     * machine kind; the strip buffer stays in L2) */
    size_t lines = 4;
    p->block = p->n < lines * per_line ? p->n : lines * per_line;
    p->col_ld = p->n + per_line;
    ct_status st = CT_OK;
    if (optics->kind == CT_PROP_RAY)
        st = ct_rays_create(p->n, optics->rays ? optics->rays : 1, optics->tile, &p->rays);
    else if (optics->kind == CT_PROP_BEAM)
        st = ct_beams_create(p->n, optics->rays ? optics->rays : 1, &p->beams);
    else
        st = create_wave(p);
    if (st == CT_OK) st = create_filters(p);
    if (st != CT_OK) {
        ct_propagator_destroy(p);
        return st;
    }
    *out = p;
    return CT_OK;
}

void ct_propagator_destroy(ct_propagator *p)
{
    if (!p) return;
    p->kern->unplan(p);
    ct_rays_destroy(p->rays);
    ct_beams_destroy(p->beams);
    ct_filters_destroy(p->filters);
    ct_free_big(p->rate);
    ct_free_big(p->decay);
    free(p->prop_end);
    free(p);
}

size_t ct_propagator_size(const ct_propagator *p) { return p->n; }
ct_precision ct_propagator_precision(const ct_propagator *p) { return p->o.precision; }
size_t ct_propagator_slice_bytes(const ct_propagator *p)
{
    return p->n * p->n * p->kern->element;
}

ct_status ct_propagator_set_heights(ct_propagator *p, const double *h)
{
    p->has_screen = 0;
    if (p->rays) CT_TRY(ct_rays_set_heights(p->rays, h, &p->light));
    else if (p->beams) CT_TRY(ct_beams_set_heights(p->beams, h, p->o.tile, &p->light));
    else p->kern->load_heights(p, h);
    p->has_screen = 1;
    return CT_OK;
}

ct_status ct_propagator_set_field(ct_propagator *p, const double *psi0)
{
    if (p->geometric) CT_FAIL(CT_EINVAL, "the %s propagator traces heights, not fields", ct_name(CT_NAMES_PROPAGATOR, p->o.kind));
    p->kern->load_field(p, psi0);
    p->has_screen = 1;
    return CT_OK;
}

ct_status ct_workspace_create(const ct_propagator *p, ct_workspace **out)
{
    *out = NULL;
    ct_workspace *ws = calloc(1, sizeof *ws);
    if (!ws) CT_FAIL(CT_ENOMEM, "workspace: out of memory");
    size_t e = p->kern->element;
    ws->owner = p;
    ct_status st = CT_OK;
    if (!p->geometric) {
        ws->work = ct_alloc_big(2 * e * p->n * p->ld);
        ws->block = ct_alloc_big(2 * e * p->col_ld * p->block);
        ws->hq = ct_alloc_big(2 * e * p->nq);
        ws->hfull = ct_alloc_big(2 * e * p->n);
        if (!ws->work || !ws->block || !ws->hq || !ws->hfull)
            st = ct_fail(CT_ENOMEM, "workspace %zu x %zu: out of memory", p->n, p->n);
    }
    if (st == CT_OK && p->beams) st = ct_beam_scratch_create(p->beams, &ws->beam);
    if (st == CT_OK && p->filters) st = ct_filters_scratch_create(p->filters, &ws->filters);
    if (st != CT_OK) {
        ct_workspace_destroy(ws);
        return st;
    }
    return *out = ws, CT_OK;
}

void ct_workspace_destroy(ct_workspace *ws)
{
    if (!ws) return;
    ct_filters_scratch_destroy(ws->filters);
    ct_beam_scratch_destroy(ws->beam);
    ct_free_big(ws->work);
    ct_free_big(ws->block);
    ct_free_big(ws->hq);
    ct_free_big(ws->hfull);
    free(ws);
}

static ct_status check_call(const ct_propagator *p, double z, const ct_workspace *ws)
{
    if (!p->has_screen) CT_FAIL(CT_EINVAL, "propagator has no screen: set heights or a field first");
    if (!ws || ws->owner != p) CT_FAIL(CT_EINVAL, "workspace belongs to another propagator");
    if (!isfinite(z)) CT_FAIL(CT_EINVAL, "depth %g m: must be finite", z);
    return CT_OK;
}

ct_status ct_propagator_intensity(const ct_propagator *p, double z, ct_workspace *ws, void *out)
{
    CT_TRY(check_call(p, z, ws));
    if (p->beams) CT_TRY(ct_beams_check_depth(p->beams, z));
    if (p->rays) ct_rays_intensity(p->rays, z, p->o.precision, out);
    else if (p->beams) ct_beams_intensity(p->beams, z, ws->beam, p->o.precision, out);
    else p->kern->intensity(p, z, ws, out);
    if (p->filters) ct_filters_apply(p->filters, ws->filters, z, out);
    return CT_OK;
}

ct_status ct_propagator_field(const ct_propagator *p, double z, ct_workspace *ws, double *out)
{
    CT_TRY(check_call(p, z, ws));
    if (p->geometric) CT_FAIL(CT_EINVAL, "the %s propagator has intensities, not fields", ct_name(CT_NAMES_PROPAGATOR, p->o.kind));
    p->kern->field(p, z, ws, out);
    return CT_OK;
}

/* ----------------------------------------------------------------- lines */

/* A line is summed from the twisted spectrum (propagate_kernels.h) when H
 * is even in kx and ky and nothing mixes lines: a wave propagator, the sun
 * overhead and a point. Beams draw only the rows the line needs
 * (line_from_rows()). Otherwise (rays, waves under an oblique sun or with
 * the sun's disk) each depth's full slice is made and the line read from
 * it. */
int ct_section_summed(const ct_propagator *p)
{
    return !p->geometric && !p->oblique && !(p->o.sun.radius_deg > 0);
}

ct_status ct_section_create(const ct_propagator *p, int axis, double position, ct_section **out)
{
    *out = NULL;
    if (!p->has_screen) CT_FAIL(CT_EINVAL, "propagator has no screen: set heights or a field first");
    if (axis != 'x' && axis != 'y')
        CT_FAIL(CT_EINVAL, "section axis %d: accepted 'x' (along x) or 'y' (along y)", axis);
    if (!isfinite(position)) CT_FAIL(CT_EINVAL, "section position %g m: must be finite", position);
    ct_section *ln = calloc(1, sizeof *ln);
    if (!ln) CT_FAIL(CT_ENOMEM, "section: out of memory");
    size_t e = p->kern->element;
    ln->owner = p;
    ln->axis = axis == 'x' ? 0 : 1;
    ln->position = position;
    ct_status st;
    if (ct_section_summed(p)) {
        ln->twisted = ct_alloc_big(2 * e * p->n * p->nq);
        ln->hq = ct_alloc_big(2 * e * p->nq);
        ln->g = ct_alloc_big(2 * e * p->n);
        ln->factors = ct_alloc_big(2 * p->n * sizeof *ln->factors);
        st = (ln->twisted && ln->hq && ln->g && ln->factors) ? p->kern->line_plan(p, ln)
                                                           : ct_fail(CT_ENOMEM, "line: out of memory");
        if (st == CT_OK) p->kern->line_twist(p, ln, position);
    } else {
        st = ct_workspace_create(p, &ln->ws);
        if (st == CT_OK && !(ln->slice = ct_alloc_big(ct_propagator_slice_bytes(p))))
            st = ct_fail(CT_ENOMEM, "line: out of memory");
        if (st == CT_OK && ct_section_from_rows(p) && !(ln->rows = malloc(2 * p->n * sizeof *ln->rows)))
            st = ct_fail(CT_ENOMEM, "line: out of memory");
        if (st == CT_OK && ln->rows && axis == 'y') st = ct_beams_transposed(p->beams, &ln->transposed);
    }
    if (st != CT_OK) {
        ct_section_destroy(ln);
        return st;
    }
    return *out = ln, CT_OK;
}

/* Where a line at position [m] lies: between rows (columns) a and b =
 * a + 1 of the grid, b's weight f (0 on the grid); the tile wraps. */
static void grid_position(const ct_propagator *p, double position, size_t *a, size_t *b, double *f)
{
    size_t n = p->n;
    double u = position / p->o.tile * (double)n;
    u -= (double)n * floor(u / (double)n);
    *a = (size_t)u % n, *b = (*a + 1) % n;
    *f = u - floor(u);
}

/* The line's values from the two rows' (or columns'), as the slice holds
 * them: REAL, mixed in double. */
static double mix(double f, double va, double vb) { return f == 0 ? va : (1 - f) * va + f * vb; }

void ct_section_line_of_slice(const ct_propagator *p, int axis, double position, const void *slice, void *out)
{
    size_t n = p->n, a, b;
    double f;
    grid_position(p, position, &a, &b, &f);
    for (size_t i = 0; i < n; i++) {
        size_t ia = axis == 'x' ? a * n + i : i * n + a, ib = axis == 'x' ? b * n + i : i * n + b;
        if (p->o.precision == CT_DOUBLE) {
            const double *s = slice;
            ((double *)out)[i] = mix(f, s[ia], s[ib]);
        } else {
            const float *s = slice;
            ((float *)out)[i] = (float)mix(f, s[ia], s[ib]);
        }
    }
}

int ct_section_from_rows(const ct_propagator *p) { return p->beams != NULL && ct_filters_compact(p->filters); }

/* Row y of the depth's slice (of its transpose, along y), the sun's disk
 * applied, from the rows the beams drew, rounded as the slice holds it. */
static void row_of(const ct_section *ln, double z, size_t y, double *out)
{
    const ct_propagator *p = ln->owner;
    size_t n = p->n;
    if (!ct_filters_row(p->filters, ln->ws->filters, z, ln->slice, y, ln->transposed != NULL, out))
        for (size_t i = 0; i < n; i++)
            out[i] = p->o.precision == CT_DOUBLE ? ((const double *)ln->slice)[y * n + i] : ((const float *)ln->slice)[y * n + i];
    if (p->o.precision == CT_FLOAT)
        for (size_t i = 0; i < n; i++) out[i] = (float)out[i];
}

/* A line under beams: of each depth only the rows the line lies between
 * and those the sun's disk reaches from them are drawn (along y, rows of
 * the transposed beams: the slice's columns). */
static ct_status line_from_rows(ct_section *ln, double z, void *out)
{
    const ct_propagator *p = ln->owner;
    const ct_beams *beams = ln->transposed ? ln->transposed : p->beams;
    CT_TRY(ct_beams_check_depth(beams, z));
    size_t n = p->n, a, b, reach = ct_filters_reach(p->filters, z, ln->transposed != NULL);
    double f;
    grid_position(p, ln->position, &a, &b, &f);
    size_t rows = 2 * reach + (f == 0 ? 1 : 2);
    ct_beams_intensity_rows(beams, z, ln->ws->beam, p->o.precision, (a + n - reach % n) % n, rows, ln->slice);
    double *ra = ln->rows, *rb = ln->rows + n;
    row_of(ln, z, a, ra);
    if (f != 0) row_of(ln, z, b, rb);
    for (size_t i = 0; i < n; i++) {
        double v = mix(f, ra[i], f != 0 ? rb[i] : 0);
        if (p->o.precision == CT_DOUBLE) ((double *)out)[i] = v;
        else ((float *)out)[i] = (float)v;
    }
    return CT_OK;
}

ct_status ct_section_intensity(ct_section *ln, double z, void *out)
{
    if (!isfinite(z)) CT_FAIL(CT_EINVAL, "depth %g m: must be finite", z);
    if (!ln->ws) {
        ln->owner->kern->line_intensity(ln->owner, ln, z, out);
        return CT_OK;
    }
    if (ln->rows) return line_from_rows(ln, z, out);
    CT_TRY(ct_propagator_intensity(ln->owner, z, ln->ws, ln->slice));
    ct_section_line_of_slice(ln->owner, ln->axis == 0 ? 'x' : 'y', ln->position, ln->slice, out);
    return CT_OK;
}

void ct_section_destroy(ct_section *ln)
{
    if (!ln) return;
    ln->owner->kern->line_unplan(ln);
    ct_free_big(ln->twisted);
    ct_free_big(ln->factors);
    ct_free_big(ln->hq);
    ct_free_big(ln->g);
    ct_workspace_destroy(ln->ws);
    ct_free_big(ln->slice);
    free(ln->rows);
    ct_beams_destroy(ln->transposed);
    free(ln);
}

/* ------------------------------------------------------------- reporting */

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
static double fresnel_rate_error(const ct_propagator *p, double m, double l)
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
static double worst_fresnel_rate(const ct_propagator *p, double r)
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
static ct_status wave_report(const ct_propagator *p, double z_max, ct_screen_report *r)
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

ct_status ct_propagator_report(const ct_propagator *p, double max_slope,
                               double z_max, ct_screen_report *r)
{
    memset(r, 0, sizeof *r);
    if (!p->has_screen) CT_FAIL(CT_EINVAL, "propagator has no screen to report on");
    r->max_slope = max_slope;
    r->margin = INFINITY;
    if (p->geometric) return CT_OK;  /* no wavelength: nothing to alias, no evanescence */
    r->lambda_min = ct_lambda_min(p->n, p->o.tile, p->screen_factor, max_slope);
    r->margin = r->lambda_min > 0 ? p->o.wavelength / r->lambda_min : INFINITY;
    r->aliased = r->margin < 1.0;
    r->n_needed = (size_t)ceil(CT_SAMPLING_MARGIN * r->lambda_min * (double)p->n / p->o.wavelength);
    return wave_report(p, z_max, r);
}
