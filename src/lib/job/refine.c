/*
 * refine.c -- the default beam's refinement (refine.h): the error of a
 * beam table estimated at a few of its depths from tables made there, and
 * the cheapest cells and disk grid that keep it within the tolerance.
 *
 * Both parts of the error converge as a power of their step (the cells'
 * straight images as 1 / S^2: the sag of an edge is (L^2 / 8) X''; the
 * disk's sampling as 1 / F^2 where its image reaches past its pixel --
 * measured on rough maps, 0.033, 0.0085, 0.005 at F = 1, 2, 3 -- and as
 * 1 / F inside it: disk_order()), so the difference of two tables a step
 * apart is 1 - 2^-p of the coarser one's error (Richardson). On a rough map
 * 4/3 err(S 1, S 2) came within 10% of the error against the independent
 * truth at every depth (docs/physics.md, "How faithful").
 *
 * The probes run on the calling thread in double precision, their
 * transforms planned FFTW_ESTIMATE with the double wisdom set aside, so
 * the choice is the same in every run, for any thread count and rank.
 */
#include "job/refine.h"
#include "core/buffers.h"
#include "core/fft.h"
#include "core/base.h"
#include "filter/filter.h"
#include "screen/light.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_RAYS 3    /* S tried: 1 .. 3 */
#define MAX_FINER 3   /* F tried: 1 .. 3 */

/* The relative cost of a slice with S x S cells on the disk's F x F grid,
 * against S = F = 1 (whole runs at N = 512, one thread, per added slice:
 * 2.5x at S = 2, 1.9x at F = 2, 4.7x at both; S^2 + 0.9 F^2 over 1.9 fits
 * them to 25%), only to order the choices. */
static double slice_cost(size_t s, size_t f) { return ((double)(s * s) + 0.9 * (double)(f * f)) / 1.9; }

/* The fidelity measure: a Gaussian blur of sigma one pixel by one r2c /
 * c2r pair, then rms(blur(a) - blur(b)) / std(blur(b)). */
typedef struct measure {
    size_t n, nh;
    double *real, *gain;
    fftw_complex *spec;
    fftw_plan fwd, inv;
} measure;

static void measure_destroy(measure *m)
{
    if (m->fwd) fftw_destroy_plan(m->fwd);
    if (m->inv) fftw_destroy_plan(m->inv);
    fftw_free(m->real), fftw_free(m->spec), free(m->gain);
}

static ct_status measure_create(size_t n, measure *m)
{
    memset(m, 0, sizeof *m);
    m->n = n, m->nh = n / 2 + 1;
    m->real = fftw_malloc(n * n * sizeof *m->real);
    m->spec = fftw_malloc(n * m->nh * sizeof *m->spec);
    m->gain = malloc(n * m->nh * sizeof *m->gain);
    if (m->real && m->spec && m->gain) {
        m->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, m->real, m->spec, FFTW_ESTIMATE);
        m->inv = fftw_plan_dft_c2r_2d((int)n, (int)n, m->spec, m->real, FFTW_ESTIMATE);
    }
    if (!m->fwd || !m->inv) {
        measure_destroy(m);
        CT_FAIL(CT_ENOMEM, "refinement: out of memory for the error's transforms");
    }
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < m->nh; i++) {
            double fy = (double)(j <= n / 2 ? j : n - j) / (double)n, fx = (double)i / (double)n;
            m->gain[j * m->nh + i] = exp(-2 * CT_PI * CT_PI * (fx * fx + fy * fy)) / (double)(n * n);
        }
    return CT_OK;
}

/* blur(src) into m->real; returns its mean. */
static double blurred(measure *m, const double *src)
{
    size_t nn = m->n * m->n;
    memcpy(m->real, src, nn * sizeof *src);
    fftw_execute(m->fwd);
    for (size_t b = 0; b < m->n * m->nh; b++) m->spec[b][0] *= m->gain[b], m->spec[b][1] *= m->gain[b];
    fftw_execute(m->inv);
    double sum = 0;
    for (size_t v = 0; v < nn; v++) sum += m->real[v];
    return sum / (double)nn;
}

/* rms(blur(a) - blur(b)) / std(blur(b)), the std taken as at least
 * CONTRAST_FLOOR: near the surface a table is flat to a fraction of a
 * percent and its errors, however large against that, are below what
 * any look at it sees; diff is N x N scratch. */
#define CONTRAST_FLOOR 0.01
static double fidelity_error(measure *m, const double *a, const double *b, double *diff)
{
    size_t nn = m->n * m->n;
    double mean = blurred(m, b), var = 0, rms = 0;
    for (size_t v = 0; v < nn; v++) var += (m->real[v] - mean) * (m->real[v] - mean);
    for (size_t v = 0; v < nn; v++) diff[v] = a[v] - b[v];
    blurred(m, diff);
    for (size_t v = 0; v < nn; v++) rms += m->real[v] * m->real[v];
    return sqrt(rms / fmax(var, CONTRAST_FLOOR * CONTRAST_FLOOR * (double)nn));
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Up to CT_REFINE_PROBES depths spread over the table's (sorted, each
 * once): all of them if there are so few, else the first, the last and
 * three between, evenly by index. */
static ct_status probe_depths(const ct_job *job, ct_beam_refinement *r)
{
    double *z = malloc(job->depth_count * sizeof *z);
    if (!z) CT_FAIL(CT_ENOMEM, "refinement: out of memory");
    memcpy(z, job->depths, job->depth_count * sizeof *z);
    qsort(z, job->depth_count, sizeof *z, by_value);
    size_t count = 0;
    for (size_t d = 0; d < job->depth_count; d++)
        if (count == 0 || z[d] != z[count - 1]) z[count++] = z[d];
    r->probes = count < CT_REFINE_PROBES ? count : CT_REFINE_PROBES;
    for (size_t k = 0; k < r->probes; k++)
        r->depth[k] = z[r->probes == count ? k : (k * (count - 1) + (r->probes - 1) / 2) / (r->probes - 1)];
    free(z);
    return CT_OK;
}

/* One probe's propagator and workspace: the channel's optics with S, F. */
typedef struct probe {
    ct_propagator *p;
    ct_workspace *ws;
    double *slice;
} probe;

static void probe_destroy(probe *q)
{
    if (!q) return;
    ct_workspace_destroy(q->ws);
    ct_propagator_destroy(q->p);
    ct_free_big(q->slice);
}

static ct_status probe_create(const ct_optics *base, size_t s, size_t f, const double *h, probe *q)
{
    memset(q, 0, sizeof *q);
    ct_optics o = *base;
    o.precision = CT_DOUBLE, o.effort = CT_FFT_ESTIMATE;
    o.supersample = s, o.disk_resolve = f, o.finer_from = o.finer_to = 0;
    ct_status st = ct_propagator_create(&o, &q->p);
    if (st == CT_OK) st = ct_propagator_set_heights(q->p, h);
    if (st == CT_OK) st = ct_workspace_create(q->p, &q->ws);
    if (st == CT_OK && !(q->slice = ct_alloc_big(ct_propagator_slice_bytes(q->p))))
        st = ct_fail(CT_ENOMEM, "refinement: out of memory");
    if (st != CT_OK) probe_destroy(q);
    return st;
}

/* Whether the sun's disk at depth z under o lies inside a pixel of the
 * grid f times finer than o's. */
static int disk_inside(const ct_optics *o, double z, size_t f)
{
    ct_refraction light;
    ct_refraction_init(&light, &o->sun, o->ior, o->fresnel);
    return ct_sun_disk_within_pixel(&light, o->sun.radius_deg, o->tile / (double)(f * o->n), z);
}

/* Inside a pixel of the F = 2 grid the F = 2 probe draws nothing finer:
 * no disk part there. */
static int disk_inside_pixel(const ct_optics *o, double z) { return disk_inside(o, z, 2); }

/* The disk part's order at depth z: 1 where the disk's image lies inside
 * its pixel (there the light's detail finer than the image converges
 * slowly: 0.027, 0.018, 0.011, 0.006 at F = 1 .. 4 on a steep map at 0.4
 * m), 2 past it (0.033, 0.0085, 0.005 at F = 1 .. 3 on a rough map at
 * 0.8 m). */
static int disk_order(const ct_optics *o, double z) { return disk_inside(o, z, 1) ? 1 : 2; }

/* The probes' estimates at each depth from three tables: S = 1, S = 2
 * and, where the disk reaches past a pixel of the finer grid, F = 2; one
 * propagator at a time (the plain tables kept, one a probed depth), so
 * the set-up holds no more than the finest of them. */
enum { PLAIN, CELLS, FINER, PROBE_KINDS };

static int cancelled(const ct_job_hooks *h) { return h && h->cancel && h->cancel(h->user); }

/* The tables of kind k at every probed depth: PLAIN's into plain[], the
 * others' errors against them into out[] (4/3 of the measure). */
static ct_status probe_kind(const ct_optics *o, const double *h, size_t rays, size_t finer, int kind,
                            const ct_job_hooks *hooks, measure *m, double *diff, double **plain,
                            const ct_beam_refinement *r, double *out)
{
    probe q;
    CT_TRY(probe_create(o, rays, finer, h, &q));
    ct_status st = CT_OK;
    for (size_t k = 0; st == CT_OK && k < r->probes; k++) {
        double z = r->depth[k];
        if (kind == FINER && disk_inside_pixel(o, z)) continue;  /* no disk part there */
        if (cancelled(hooks)) st = ct_fail(CT_ECANCELED, "interrupted while the refinement was chosen; nothing written");
        if (st == CT_OK) st = ct_propagator_intensity(q.p, z, q.ws, kind == PLAIN ? plain[k] : q.slice);
        /* Richardson for order p: e(1) = err(1, 2) / (1 - 2^-p) */
        double rule = kind == FINER && r->disk_order[k] == 1 ? 2.0 : 4.0 / 3.0;
        if (st == CT_OK && kind != PLAIN) out[k] = rule * fidelity_error(m, plain[k], q.slice, diff);
    }
    probe_destroy(&q);
    return st;
}

static ct_status estimate(const ct_optics *o, const double *h, size_t plain_disk, const ct_job_hooks *hooks,
                          ct_beam_refinement *r)
{
    static const size_t rays[PROBE_KINDS] = {1, 2, 1};
    const size_t finer[PROBE_KINDS] = {plain_disk, plain_disk, 2};
    size_t kinds = o->sun.radius_deg > 0 ? PROBE_KINDS : FINER, nn = o->n * o->n;  /* a point sun: no disk */
    double *plain[CT_REFINE_PROBES] = {0}, *out[PROBE_KINDS] = {NULL, r->cells, r->disk};
    measure m = {0};
    double *diff = ct_alloc_big(nn * sizeof *diff);
    ct_status st = diff ? CT_OK : ct_fail(CT_ENOMEM, "refinement: out of memory");
    for (size_t k = 0; st == CT_OK && k < r->probes; k++)
        if (!(plain[k] = ct_alloc_big(nn * sizeof *plain[k]))) st = ct_fail(CT_ENOMEM, "refinement: out of memory");
    if (st == CT_OK) st = measure_create(o->n, &m);
    for (size_t k = 0; k < r->probes; k++) r->disk[k] = 0, r->disk_order[k] = disk_order(o, r->depth[k]);
    for (int kind = PLAIN; st == CT_OK && kind < (int)kinds; kind++)
        st = probe_kind(o, h, rays[kind], finer[kind], kind, hooks, &m, diff, plain, r, out[kind]);
    measure_destroy(&m);
    for (size_t k = 0; k < r->probes; k++) ct_free_big(plain[k]);
    ct_free_big(diff);
    return st;
}

/* Probe k's two parts at S, F: the cells' and the disk's. */
static double cells_at(const ct_beam_refinement *r, size_t k, size_t s) { return r->cells[k] / (double)(s * s); }
static double disk_at(const ct_beam_refinement *r, size_t k, size_t f)
{
    return r->disk[k] / (r->disk_order[k] == 1 ? (double)f : (double)(f * f));
}

/* The estimate at z: each part linear between the probes either side
 * (held past the ends), their squares added. */
static double estimate_at(const ct_beam_refinement *r, double z, size_t s, size_t f)
{
    size_t k = 1;
    while (k < r->probes && z > r->depth[k]) k++;
    double a, b;
    if (r->probes == 1 || z <= r->depth[0]) a = cells_at(r, 0, s), b = disk_at(r, 0, f);
    else if (k == r->probes) a = cells_at(r, k - 1, s), b = disk_at(r, k - 1, f);
    else {
        double w = (z - r->depth[k - 1]) / (r->depth[k] - r->depth[k - 1]);
        a = cells_at(r, k - 1, s) + w * (cells_at(r, k, s) - cells_at(r, k - 1, s));
        b = disk_at(r, k - 1, f) + w * (disk_at(r, k, f) - disk_at(r, k - 1, f));
    }
    return sqrt(a * a + b * b);
}

/* A plan with S' = rays x rays cells where they are needed (1 x 1
 * elsewhere): at each of the table's depths the cheapest S (1 or rays)
 * and F (1 .. MAX_FINER) whose estimate keeps the tolerance (or the
 * finest, and capped); then rays over the span of the depths that need
 * them, F's largest over the span of those that need a finer grid. Each
 * depth gets at least what it needed, and a higher S or F only lowers the
 * estimate. Returns the cost of the table's slices. */
static double plan_for(const ct_job *job, size_t rays, ct_beam_refinement *r)
{
    r->rays = rays, r->disk_resolve = 1, r->capped = 0;
    double s_from = INFINITY, s_to = -INFINITY, f_from = INFINITY, f_to = -INFINITY;
    for (size_t d = 0; d < job->depth_count; d++) {
        double z = job->depths[d], best = INFINITY;
        size_t bs = rays, bf = MAX_FINER;
        for (size_t s = 1; s <= rays; s += rays > 1 ? rays - 1 : 1)
            for (size_t f = 1; f <= MAX_FINER; f++)
                if (estimate_at(r, z, s, f) <= r->tolerance && slice_cost(s, f) < best) best = slice_cost(s, f), bs = s, bf = f;
        if (!(best < INFINITY)) r->capped = 1;
        if (bs > 1) s_from = fmin(s_from, z), s_to = fmax(s_to, z);
        if (bf > 1) f_from = fmin(f_from, z), f_to = fmax(f_to, z), r->disk_resolve = bf > r->disk_resolve ? bf : r->disk_resolve;
    }
    if (!(s_from <= s_to)) r->rays = 1, s_from = s_to = 0;
    if (!(f_from <= f_to)) f_from = f_to = 0;
    r->rays_from = s_from, r->rays_to = s_to, r->finer_from = f_from, r->finer_to = f_to;
    double cost = 0;
    for (size_t d = 0; d < job->depth_count; d++) {
        double z = job->depths[d];
        cost += slice_cost(ct_beam_refinement_rays(r, z), ct_beam_refinement_disk(r, z));
    }
    return cost;
}

ct_status ct_refine_choose(const ct_job *job, const ct_optics *o, const double *h, const ct_job_hooks *hooks,
                           ct_beam_refinement *r)
{
    memset(r, 0, sizeof *r);
    r->tolerance = job->beam_tolerance > 0 ? job->beam_tolerance : CT_BEAM_TOLERANCE;
    CT_TRY(probe_depths(job, r));
    char *wisdom = ct_wisdom_set_aside();
    /* the plain disk the build has: a job's given supersample keeps its
     * disk_resolve (0: the identity inside a pixel), the refinement's has
     * the moments' kernel there */
    size_t plain_disk = job->supersample && !job->disk_resolve ? 0 : 1;
    ct_status st = estimate(o, h, plain_disk, hooks, r);
    ct_wisdom_restore(wisdom);
    CT_TRY(st);
    ct_beam_refinement best = *r, trial = *r;
    double cheapest = INFINITY;
    for (size_t rays = 1; rays <= MAX_RAYS; rays++) {
        double cost = plan_for(job, rays, &trial);
        if (!trial.capped && cost < cheapest) cheapest = cost, best = trial;
    }
    if (cheapest < INFINITY) *r = best;
    else plan_for(job, MAX_RAYS, r);  /* nothing keeps the tolerance everywhere: the finest, capped */
    return CT_OK;
}

size_t ct_beam_refinement_rays(const ct_beam_refinement *r, double z)
{
    return r->rays > 1 && z >= r->rays_from && z <= r->rays_to ? r->rays : 1;
}

size_t ct_beam_refinement_disk(const ct_beam_refinement *r, double z)
{
    return r->disk_resolve > 1 && z >= r->finer_from && z <= r->finer_to ? r->disk_resolve : 1;
}

double ct_beam_refinement_error(const ct_beam_refinement *r, double z)
{
    if (!r || r->probes == 0) return NAN;
    return estimate_at(r, z, ct_beam_refinement_rays(r, z), ct_beam_refinement_disk(r, z));
}
