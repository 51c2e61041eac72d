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
 * keeps float results exact to rounding at z = 10^4 L (physics.md s. 3).
 * The object owns its FFTW plans and aligned buffers; plans are made once
 * and executed with the new-array interface from any number of threads.
 */
#define _POSIX_C_SOURCE 200809L
#include "internal.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

struct ct_propagator;
struct ct_workspace;
struct ct_line;

/* The precision-specific part, a table of functions (propagate_kernels.h). */
struct kernels {
    size_t element;  /* sizeof(REAL) */
    void (*intensity)(const struct ct_propagator *, double, struct ct_workspace *, void *);
    void (*field)(const struct ct_propagator *, double, struct ct_workspace *, double *);
    void (*load_heights)(struct ct_propagator *, const double *);
    void (*load_field)(struct ct_propagator *, const double *);
    double (*bin_energy)(const struct ct_propagator *, size_t);
    ct_status (*plan)(struct ct_propagator *);
    void (*unplan)(struct ct_propagator *);
    void (*line_intensity)(const struct ct_propagator *, struct ct_line *, double, void *);
    void (*line_twist)(const struct ct_propagator *, struct ct_line *, double);
    ct_status (*line_plan)(const struct ct_propagator *, struct ct_line *);
    void (*line_unplan)(struct ct_line *);
};

struct ct_propagator {
    ct_optics o;
    const struct kernels *kern;
    size_t n, nq;       /* N, and N/2 + 1 (the quadrant side) */
    double k;           /* wavenumber in water [rad/m] */
    double scale;       /* 1/N^2 */
    double *rate;       /* [l][m] quadrant: phase rate [cycles/m] */
    double *decay;      /* [l][m] quadrant: evanescent decay [1/m] */
    size_t *prop_end;   /* per row l: first evanescent m */
    void *spectrum;     /* FFT(psi0), N*N complex REAL */
    size_t ld;          /* row stride of a workspace: N rounded up to 64 bytes */
    size_t block;       /* columns per strip of the column pass */
    size_t col_ld;      /* complex values between the rows of a transposed strip */
    void *plan_fwd;     /* 2D forward, in place on the spectrum */
    void *plan_row;     /* 1D inverse of one row, in place */
    void *plan_col;     /* block columns of a strip, in place */
    void *plan_col_rest;/* the last, narrower strip (N % block columns) */
    ct_rays *rays;      /* CT_PROP_RAY only */
    int has_screen;
};

struct ct_workspace {
    const struct ct_propagator *owner;
    void *work;         /* N rows of ld complex REAL: psi after the row pass */
    void *block;        /* one strip, N x block complex REAL */
    void *hq, *hfull;   /* one quadrant row and one full row of H */
    ct_sun *sun;        /* the sun-disk filter, when the optics ask for it */
};

struct ct_line {
    const struct ct_propagator *owner;
    int axis;           /* 0: along x at fixed y; 1: along y at fixed x */
    void *twisted;      /* the spectrum times e^{i k position}, folded over
                           the summed axis: (N/2+1) x N or N x (N/2+1) */
    void *hq, *hfull;   /* transfer rows */
    void *g;            /* N complex REAL: the line's spectrum, then psi */
    void *plan;         /* 1D inverse, in place on g */
};

/* Large buffers: 2 MiB aligned and marked for transparent huge pages (the
 * column pass strides through N rows; huge pages spare the TLB). Small
 * ones: 64-byte aligned, which satisfies every FFTW SIMD codelet, so plans
 * made on one buffer run on any other. */
static void *ct_alloc_big(size_t bytes)
{
    size_t align = bytes >= ((size_t)2 << 20) ? ((size_t)2 << 20) : 64;
    void *ptr = NULL;
    if (bytes == 0 || posix_memalign(&ptr, align, bytes) != 0) return NULL;
#ifdef MADV_HUGEPAGE
    if (align > 64) madvise(ptr, bytes, MADV_HUGEPAGE);
#endif
    return ptr;
}

static void ct_free_big(void *ptr) { free(ptr); }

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

/* Phase rate [cycles/m] of a bin with q^2 = kx^2 + ky^2 < k^2, per kind. */
static double rate_asm(double q2, double k) { return -q2 / (k + sqrt(k * k - q2)) / CT_TWO_PI; }
static double rate_fresnel(double q2, double k) { return -q2 / (2.0 * k) / CT_TWO_PI; }

typedef double (*rate_fn)(double q2, double k);
static const struct {
    rate_fn rate;
    int evanescent;  /* bins with q > k decay */
} kinds[] = {
    [CT_PROP_ASM] = {rate_asm, 1},
    [CT_PROP_FRESNEL] = {rate_fresnel, 0},
    [CT_PROP_RAY] = {rate_fresnel, 0},  /* the wave tables serve only the screen report */
};

static void fill_tables(ct_propagator *p)
{
    double dk = CT_TWO_PI / p->o.tile, k2 = p->k * p->k;
    rate_fn rate = kinds[p->o.kind].rate;
    for (size_t l = 0; l < p->nq; l++) {
        p->prop_end[l] = p->nq;
        for (size_t m = 0; m < p->nq; m++) {
            double q2 = dk * dk * ((double)m * m + (double)l * l);
            size_t b = l * p->nq + m;
            int ev = kinds[p->o.kind].evanescent && q2 >= k2;
            p->rate[b] = ev ? 0 : rate(q2, p->k);
            p->decay[b] = ev ? sqrt(q2 - k2) : 0;
            if (ev && p->prop_end[l] == p->nq) p->prop_end[l] = m;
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
    if ((unsigned)o->kind > CT_PROP_RAY)
        CT_FAIL(CT_EINVAL, "unknown propagator %d", (int)o->kind);
    if ((unsigned)o->precision > CT_DOUBLE)
        CT_FAIL(CT_EINVAL, "unknown precision %d", (int)o->precision);
    if (!(o->sun_deg >= 0) || !(o->sun_deg < 45))
        CT_FAIL(CT_EINVAL, "sun radius %g degrees: accepted 0 (a point source) to 45", o->sun_deg);
    if ((unsigned)o->effort > CT_PLAN_PATIENT)
        CT_FAIL(CT_EINVAL, "unknown planning effort %d", (int)o->effort);
    return CT_OK;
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
    size_t per_line = 64 / (2 * (optics->precision == CT_DOUBLE ? sizeof(double) : sizeof(float)));
    p->ld = (p->n + per_line - 1) / per_line * per_line;
    /* column strips of 4 cache lines of columns, gathered transposed
     * (measured best at N = 256 .. 1024 by scripts/bench_slice on this
     * machine kind; the strip buffer stays in L2) */
    size_t lines = 4;
    p->block = p->n < lines * per_line ? p->n : lines * per_line;
    p->col_ld = p->n + per_line;
    p->rate = malloc(p->nq * p->nq * sizeof *p->rate);
    p->decay = malloc(p->nq * p->nq * sizeof *p->decay);
    p->prop_end = malloc(p->nq * sizeof *p->prop_end);
    ct_status st = CT_OK;
    if (!p->rate || !p->decay || !p->prop_end)
        st = ct_fail(CT_ENOMEM, "propagator %zu x %zu: out of memory", p->n, p->n);
    if (st == CT_OK) st = p->kern->plan(p);
    if (st == CT_OK && optics->kind == CT_PROP_RAY)
        st = ct_rays_create(p->n, optics->rays ? optics->rays : 1, optics->tile, optics->ior, &p->rays);
    if (st != CT_OK) {
        ct_propagator_destroy(p);
        return st;
    }
    fill_tables(p);
    *out = p;
    return CT_OK;
}

void ct_propagator_destroy(ct_propagator *p)
{
    if (!p) return;
    p->kern->unplan(p);
    ct_rays_destroy(p->rays);
    free(p->rate);
    free(p->decay);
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
    if (p->rays) CT_TRY(ct_rays_set_heights(p->rays, h));
    p->kern->load_heights(p, h);
    p->has_screen = 1;
    return CT_OK;
}

ct_status ct_propagator_set_field(ct_propagator *p, const double *psi0)
{
    if (p->rays) CT_FAIL(CT_EINVAL, "the ray propagator traces heights, not fields");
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
    ws->work = ct_alloc_big(2 * e * p->n * p->ld);
    ws->block = ct_alloc_big(2 * e * p->col_ld * p->block);
    ws->hq = ct_alloc_big(2 * e * p->nq);
    ws->hfull = ct_alloc_big(2 * e * p->n);
    if (!ws->work || !ws->block || !ws->hq || !ws->hfull) {
        ct_workspace_destroy(ws);
        CT_FAIL(CT_ENOMEM, "workspace %zu x %zu: out of memory", p->n, p->n);
    }
    if (p->o.sun_deg > 0) {
        ct_status st = ct_sun_create(p->n, p->o.tile, p->o.ior, p->o.sun_deg, p->o.effort, &ws->sun);
        if (st != CT_OK) {
            ct_workspace_destroy(ws);
            return st;
        }
    }
    return *out = ws, CT_OK;
}

void ct_workspace_destroy(ct_workspace *ws)
{
    if (!ws) return;
    ct_sun_destroy(ws->sun);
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
    if (p->rays) ct_rays_intensity(p->rays, z, p->o.precision, out);
    else p->kern->intensity(p, z, ws, out);
    if (ws->sun) ct_sun_apply(ws->sun, z, p->o.precision, out);
    return CT_OK;
}

ct_status ct_propagator_field(const ct_propagator *p, double z, ct_workspace *ws, double *out)
{
    CT_TRY(check_call(p, z, ws));
    if (p->rays) CT_FAIL(CT_EINVAL, "the ray propagator has intensities, not fields");
    p->kern->field(p, z, ws, out);
    return CT_OK;
}

/* ----------------------------------------------------------------- lines */

ct_status ct_line_create(const ct_propagator *p, int axis, double position, ct_line **out)
{
    *out = NULL;
    if (!p->has_screen) CT_FAIL(CT_EINVAL, "propagator has no screen: set heights or a field first");
    if (p->rays) CT_FAIL(CT_EINVAL, "slices are computed by the wave propagators (asm, fresnel), not ray");
    if (axis != 0 && axis != 1) CT_FAIL(CT_EINVAL, "line axis %d: accepted 0 (along x) or 1 (along y)", axis);
    if (!isfinite(position)) CT_FAIL(CT_EINVAL, "line position %g m: must be finite", position);
    ct_line *ln = calloc(1, sizeof *ln);
    if (!ln) CT_FAIL(CT_ENOMEM, "line: out of memory");
    size_t e = p->kern->element;
    ln->owner = p;
    ln->axis = axis;
    ln->twisted = ct_alloc_big(2 * e * p->n * p->nq);
    ln->hq = ct_alloc_big(2 * e * p->nq);
    ln->hfull = ct_alloc_big(2 * e * p->n);
    ln->g = ct_alloc_big(2 * e * p->n);
    ct_status st = (ln->twisted && ln->hq && ln->hfull && ln->g) ? p->kern->line_plan(p, ln)
                                                                 : ct_fail(CT_ENOMEM, "line: out of memory");
    if (st != CT_OK) {
        ct_line_destroy(ln);
        return st;
    }
    p->kern->line_twist(p, ln, position);
    return *out = ln, CT_OK;
}

ct_status ct_line_intensity(ct_line *ln, double z, void *out)
{
    if (!isfinite(z)) CT_FAIL(CT_EINVAL, "depth %g m: must be finite", z);
    ln->owner->kern->line_intensity(ln->owner, ln, z, out);
    return CT_OK;
}

void ct_line_destroy(ct_line *ln)
{
    if (!ln) return;
    ln->owner->kern->line_unplan(ln);
    ct_free_big(ln->twisted);
    ct_free_big(ln->hq);
    ct_free_big(ln->hfull);
    ct_free_big(ln->g);
    free(ln);
}

/* ------------------------------------------------------------- reporting */

/* q^2 of bin b = j*N + i of the full (unshifted) grid. */
static double bin_q2(const ct_propagator *p, size_t b)
{
    size_t i = b % p->n, j = b / p->n;
    double m = (double)(i <= p->n / 2 ? i : p->n - i), l = (double)(j <= p->n / 2 ? j : p->n - j);
    double dk = CT_TWO_PI / p->o.tile;
    return dk * dk * (m * m + l * l);
}

/* Radius q_s [rad/m] outside which the spectrum holds < 1e-6 of its energy. */
static double support_radius(const ct_propagator *p, double total)
{
    size_t shells = p->nq * 2, nn = p->n * p->n;
    double *e = calloc(shells, sizeof *e), dk = CT_TWO_PI / p->o.tile, q = 0;
    if (!e) return INFINITY;
    for (size_t b = 0; b < nn; b++) {
        size_t s = (size_t)(sqrt(bin_q2(p, b)) / dk);
        e[s < shells ? s : shells - 1] += p->kern->bin_energy(p, b);
    }
    double outside = 0;
    for (size_t s = shells; s-- > 0;) {
        outside += e[s];
        if (outside > 1e-6 * total) {
            q = (double)(s + 1) * dk;
            break;
        }
    }
    free(e);
    return q;
}

ct_status ct_propagator_report(const ct_propagator *p, double max_slope,
                               double z_max, ct_screen_report *r)
{
    memset(r, 0, sizeof *r);
    if (!p->has_screen) CT_FAIL(CT_EINVAL, "propagator has no screen to report on");
    r->max_slope = max_slope;
    double dx = p->o.tile / (double)p->n, ratio = (p->o.ior - 1.0) / p->o.ior;
    r->lambda_min = 2.0 * dx * ratio * r->max_slope;
    r->margin = r->lambda_min > 0 ? p->o.wavelength / r->lambda_min : INFINITY;
    r->aliased = r->margin < 1.0;
    double need = CT_SAMPLING_MARGIN * 2.0 * p->o.tile * ratio * r->max_slope / p->o.wavelength;
    r->n_needed = (size_t)ceil(need);

    size_t nn = p->n * p->n;
    double total = 0, ev = 0, k2 = p->k * p->k;
    for (size_t b = 0; b < nn; b++) {
        double e = p->kern->bin_energy(p, b);
        total += e;
        if (kinds[p->o.kind].evanescent && bin_q2(p, b) >= k2) ev += e;
    }
    r->evanescent_share = total > 0 ? ev / total : 0;
    double qs = support_radius(p, total), q2 = qs * qs;
    r->fresnel_error = q2 >= k2 ? INFINITY
                       : fabs(z_max) * fabs(q2 / (2 * p->k) - q2 / (p->k + sqrt(k2 - q2)));
    return CT_OK;
}

/* ---------------------------------------------------------------- wisdom */

static ct_status wisdom_path(const char *path, const char *suffix, char *buf, size_t size)
{
    if ((size_t)snprintf(buf, size, "%s%s", path, suffix) >= size)
        CT_FAIL(CT_EINVAL, "wisdom path too long: %s", path);
    return CT_OK;
}

ct_status ct_wisdom_load(const char *path)
{
    char f[4096], d[4096];
    CT_TRY(wisdom_path(path, ".f", f, sizeof f));
    CT_TRY(wisdom_path(path, ".d", d, sizeof d));
    int ok_f = fftwf_import_wisdom_from_filename(f);
    int ok_d = fftw_import_wisdom_from_filename(d);
    if (!ok_f && !ok_d) CT_FAIL(CT_ENOENT, "%s: no FFTW wisdom there yet", path);
    return CT_OK;
}

ct_status ct_wisdom_save(const char *path)
{
    char f[4096], d[4096], tf[4200], td[4200];
    CT_TRY(wisdom_path(path, ".f", f, sizeof f));
    CT_TRY(wisdom_path(path, ".d", d, sizeof d));
    /* write then rename: concurrent runs never see a half-written file */
    snprintf(tf, sizeof tf, "%s.%ld.tmp", f, (long)getpid());
    snprintf(td, sizeof td, "%s.%ld.tmp", d, (long)getpid());
    int ok = fftwf_export_wisdom_to_filename(tf) && fftw_export_wisdom_to_filename(td);
    ok = ok && rename(tf, f) == 0 && rename(td, d) == 0;
    if (!ok) {
        remove(tf);
        remove(td);
        CT_FAIL(CT_EIO, "%s: cannot save FFTW wisdom", path);
    }
    return CT_OK;
}
