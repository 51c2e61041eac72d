/*
 * propagate.c -- the propagator: the screen taken to any depth by one of
 * the methods (method.h: waves.c, rays.c, beams.c), each slice then handed
 * to the filters (filter/: the sun's disk) -- or, for the beams with
 * o.disk_resolve = F, drawn on an F times finer grid where the disk
 * reaches past its pixels, the disk applied there, the pixels averaged
 * back and the other filters applied; and vertical sections, each
 * made the cheapest way its method allows: a line summed from the
 * spectrum (waves overhead, a point sun), only the rows the line needs
 * (beams, a compact filter), or else full slices.
 */
#include "propagate/method.h"
#include "propagate/section.h"
#include "filter/filter.h"
#include "core/buffers.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The methods, by kind: adding a propagator is its file and a line here. */
static const struct ct_method *const methods[] = {
    [CT_PROP_ASM] = &ct_method_asm,
    [CT_PROP_FRESNEL] = &ct_method_fresnel,
    [CT_PROP_RAY] = &ct_method_ray,
    [CT_PROP_BEAM] = &ct_method_beam,
};

const struct ct_method *ct_method_of(ct_propagator_kind kind)
{
    return (unsigned)kind < sizeof methods / sizeof methods[0] ? methods[kind] : NULL;
}

int ct_propagator_kind_geometric(ct_propagator_kind kind)
{
    const struct ct_method *m = ct_method_of(kind);
    return m && m->geometric;
}

struct ct_propagator {
    ct_optics o;
    const struct ct_method *m;
    void *state;        /* the method's */
    size_t n, element;  /* N, bytes of a value */
    ct_refraction light;/* the sun's direction in the water */
    ct_filters *filters;/* after propagation: the sun's disk, when it has a radius */
    size_t fine;        /* F of o.disk_resolve where the method draws finer (else 1): */
    ct_filters *fine_disk;  /* the disk on the F N grid */
    ct_filters *after_fine; /* the filters but the disk on the N grid (NULL: none) */
    int has_screen;
};

struct ct_workspace {
    const struct ct_propagator *owner;
    void *scratch;      /* the method's */
    ct_filters_scratch *filters; /* the filters' buffers */
    void *fine_slice;   /* F N x F N, where the method draws finer */
    double *fine_sums;  /* F N: a row of its pixels' means */
    ct_filters_scratch *fine_disk, *after_fine;
};

struct ct_section {
    const struct ct_propagator *owner;
    int axis;           /* 0: along x at fixed y; 1: along y at fixed x */
    double position;    /* [m] */
    void *line;         /* summed from the spectrum (the method's), or: */
    ct_workspace *ws;   /* from the full slice or its rows: */
    void *slice;        /* its workspace and one slice */
    double *rows;       /* rows: the two rows the line lies between, 2 N */
    double *fine_rows;  /* where drawn finer: a fine row filtered and the sums of F of them, 2 F N */
    void *transposed;   /* rows along y: the method transposed (its rows are the slice's columns) */
};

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
    if (!ct_method_of(o->kind))
        CT_FAIL(CT_EINVAL, "unknown propagator %d", (int)o->kind);
    if ((unsigned)o->precision > CT_DOUBLE)
        CT_FAIL(CT_EINVAL, "unknown precision %d", (int)o->precision);
    CT_TRY(ct_check_sun(&o->sun));
    CT_TRY(ct_check_water(&o->water));
    CT_TRY(ct_check_sky(&o->sky));
    int spectral = o->water.scattering > 0 || o->sky.kind != CT_SKY_NONE;  /* the spectra run 400 .. 700 nm */
    if (spectral && o->light_nm != 0 && !(o->light_nm >= 400 && o->light_nm <= 700))
        CT_FAIL(CT_EINVAL, "light's wavelength %g nm: accepted 400 .. 700 (0: 550)", o->light_nm);
    if (o->refined_rays > CT_MAX_RAYS)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_SUPERSAMPLE, "refined rays %zu: accepted 0 .. %d", o->refined_rays, CT_MAX_RAYS);
    if (o->disk_resolve > CT_MAX_DISK_RESOLVE)
        CT_FAIL(CT_EINVAL, "disk resolve %zu: accepted 0 or 1 (off) .. %d", o->disk_resolve,
                CT_MAX_DISK_RESOLVE);
    if (o->disk_resolve > 1 && o->n * o->disk_resolve > CT_MAX_N)
        CT_FAIL(CT_ELIMIT, "disk resolve %zu at N = %zu: the finer grid's %zu pixels a side pass %d", o->disk_resolve,
                o->n, o->n * o->disk_resolve, CT_MAX_N);
    if ((unsigned)o->effort > CT_FFT_PATIENT)
        CT_FAIL(CT_EINVAL, "unknown planning effort %d", (int)o->effort);
    return CT_OK;
}

/* The light's wavelength for the water's and the sky's spectra. */
static double light_nm(const ct_optics *o) { return o->light_nm > 0 ? o->light_nm : 550; }

/* The sky's share just below the surface and the diffuse attenuations of
 * the sun's and the sky's light in this water at this light's wavelength. */
static ct_status add_sky(const ct_propagator *p, ct_filters *st)
{
    struct ct_light_below l = ct_light_below_of(&p->o, &p->light);
    return ct_filters_add_sky(st, l.f0, l.k_sun, l.k_sky);
}

/* A stage of n x n slices with the filters asked for (*out NULL: none). */
static ct_status stage_of(ct_propagator *p, size_t n, int disk, int water, int sky, ct_filters **out)
{
    *out = NULL;
    if (!disk && !water && !sky) return CT_OK;
    CT_TRY(ct_filters_create(n, p->o.precision, p->o.effort, out));
    if (disk) CT_TRY(ct_filters_add_sun_disk_within(*out, p->o.tile, &p->light, p->o.sun.radius_deg, p->o.disk_resolve >= 1));
    if (water) {
        ct_water here = p->o.water;
        here.scattering = ct_water_scattering_at(&p->o.water, light_nm(&p->o));
        CT_TRY(ct_filters_add_water(*out, p->o.tile, &p->light, &here));
    }
    if (sky) CT_TRY(add_sky(p, *out));
    return CT_OK;
}

/* The filters of each slice after propagation: the sun's disk, the
 * water's scattering at this light's wavelength, the sky's light; none
 * for a point sun in clear water under no sky. Where the method draws
 * finer (o.disk_resolve), also the disk alone on the finer grid and the
 * others on the surface's, for the depths where the disk reaches past a
 * pixel of the finer grid. */
static ct_status create_filters(ct_propagator *p)
{
    int disk = p->o.sun.radius_deg > 0, water = p->o.water.scattering > 0, sky = p->o.sky.kind != CT_SKY_NONE;
    CT_TRY(stage_of(p, p->n, disk, water, sky, &p->filters));
    if (!(disk && p->o.disk_resolve > 1 && p->m->intensity_fine)) return CT_OK;
    p->fine = p->o.disk_resolve;
    CT_TRY(stage_of(p, p->fine * p->n, 1, 0, 0, &p->fine_disk));
    return stage_of(p, p->n, 0, water, sky, &p->after_fine);
}

/* Whether the slice at depth z is drawn on the finer grid: a depth of
 * the optics' range whose disk's image reaches past its pixel. */
static int drawn_finer(const ct_propagator *p, double z)
{
    int all = p->o.finer_from == 0 && p->o.finer_to == 0;
    return p->fine > 1 && (all || (z >= p->o.finer_from && z <= p->o.finer_to)) &&
           !ct_sun_disk_within_pixel(&p->light, p->o.sun.radius_deg, p->o.tile / (double)(p->fine * p->n), z);
}

/* Each pixel (i, j) of out (N x N) the mean of its F x F pixels of the
 * finer slice, rows F j .. F j + F - 1 and columns F i .. F i + F - 1,
 * summed in double: the F rows first, into sums (F N), then each
 * pixel's F columns. */
#define MEAN_OF_FINE(REAL)                                                                     \
    do {                                                                                       \
        const REAL *src = fine;                                                                \
        REAL *dst = out;                                                                       \
        for (size_t j = 0; j < n; j++) {                                                       \
            memset(sums, 0, wide * sizeof *sums);                                              \
            for (size_t r = 0; r < f; r++) {                                                   \
                const REAL *row = src + (f * j + r) * wide;                                    \
                for (size_t k = 0; k < wide; k++) sums[k] += (double)row[k];                   \
            }                                                                                  \
            for (size_t i = 0; i < n; i++) {                                                   \
                double sum = 0;                                                                \
                for (size_t c = f * i; c < f * i + f; c++) sum += sums[c];                     \
                dst[j * n + i] = (REAL)(sum * scale);                                          \
            }                                                                                  \
        }                                                                                      \
    } while (0)

static void mean_of_fine(const ct_propagator *p, const void *fine, double *sums, void *out)
{
    size_t n = p->n, f = p->fine, wide = f * n;
    double scale = 1.0 / (double)(f * f);
    if (p->o.precision == CT_DOUBLE) MEAN_OF_FINE(double);
    else MEAN_OF_FINE(float);
}

ct_status ct_propagator_create(const ct_optics *optics, ct_propagator **out)
{
    *out = NULL;
    CT_TRY(check_optics(optics));
    ct_propagator *p = calloc(1, sizeof *p);
    if (!p) CT_FAIL(CT_ENOMEM, "propagator: out of memory");
    p->o = *optics;
    p->m = ct_method_of(optics->kind);
    p->n = optics->n;
    p->element = optics->precision == CT_DOUBLE ? sizeof(double) : sizeof(float);
    ct_refraction_init(&p->light, &optics->sun, optics->ior, optics->fresnel);
    ct_status st = p->m->create(optics, &p->light, &p->state);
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
    if (p->state) p->m->destroy(p->state);
    ct_filters_destroy(p->filters);
    ct_filters_destroy(p->fine_disk);
    ct_filters_destroy(p->after_fine);
    free(p);
}

size_t ct_propagator_size(const ct_propagator *p) { return p->n; }
ct_precision ct_propagator_precision(const ct_propagator *p) { return p->o.precision; }
size_t ct_propagator_slice_bytes(const ct_propagator *p)
{
    return p->n * p->n * p->element;
}

ct_status ct_propagator_set_heights(ct_propagator *p, const double *h)
{
    p->has_screen = 0;
    CT_TRY(p->m->set_heights(p->state, h));
    p->has_screen = 1;
    return CT_OK;
}

double ct_propagator_shadowed_share(const ct_propagator *p)
{
    return p->m->shadowed && p->has_screen ? p->m->shadowed(p->state) : -1;
}

ct_status ct_propagator_set_field(ct_propagator *p, const double *psi0)
{
    if (!p->m->set_field)
        CT_FAIL(CT_EINVAL, "the %s propagator traces heights, not fields", ct_name(CT_NAMES_PROPAGATOR, p->o.kind));
    CT_TRY(p->m->set_field(p->state, psi0));
    p->has_screen = 1;
    return CT_OK;
}

ct_status ct_workspace_create(const ct_propagator *p, ct_workspace **out)
{
    *out = NULL;
    ct_workspace *ws = calloc(1, sizeof *ws);
    if (!ws) CT_FAIL(CT_ENOMEM, "workspace: out of memory");
    ws->owner = p;
    ct_status st = p->m->scratch_create ? p->m->scratch_create(p->state, &ws->scratch) : CT_OK;
    if (st == CT_OK && p->filters) st = ct_filters_scratch_create(p->filters, &ws->filters);
    if (st == CT_OK && p->fine > 1) {
        ws->fine_sums = malloc(p->fine * p->n * sizeof *ws->fine_sums);
        if (!(ws->fine_slice = ct_alloc_big(p->fine * p->fine * ct_propagator_slice_bytes(p))) || !ws->fine_sums)
            st = ct_fail(CT_ENOMEM, "workspace: out of memory for the finer grid's slice");
        if (st == CT_OK) st = ct_filters_scratch_create(p->fine_disk, &ws->fine_disk);
        if (st == CT_OK && p->after_fine) st = ct_filters_scratch_create(p->after_fine, &ws->after_fine);
    }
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
    ct_filters_scratch_destroy(ws->fine_disk);
    ct_filters_scratch_destroy(ws->after_fine);
    ct_free_big(ws->fine_slice);
    free(ws->fine_sums);
    if (ws->scratch) ws->owner->m->scratch_destroy(ws->scratch);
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
    if (p->m->check_depth) CT_TRY(p->m->check_depth(p->state, z));
    if (drawn_finer(p, z)) {
        p->m->intensity_fine(p->state, z, ws->scratch, ws->fine_slice);
        ct_filters_apply(p->fine_disk, ws->fine_disk, z, ws->fine_slice);
        mean_of_fine(p, ws->fine_slice, ws->fine_sums, out);
        if (p->after_fine) ct_filters_apply(p->after_fine, ws->after_fine, z, out);
        return CT_OK;
    }
    p->m->intensity(p->state, z, ws->scratch, out);
    if (p->filters) ct_filters_apply(p->filters, ws->filters, z, out);
    return CT_OK;
}

ct_status ct_propagator_field(const ct_propagator *p, double z, ct_workspace *ws, double *out)
{
    CT_TRY(check_call(p, z, ws));
    if (!p->m->field)
        CT_FAIL(CT_EINVAL, "the %s propagator has intensities, not fields", ct_name(CT_NAMES_PROPAGATOR, p->o.kind));
    p->m->field(p->state, z, ws->scratch, out);
    return CT_OK;
}

ct_status ct_propagator_report(const ct_propagator *p, double max_slope,
                               double z_max, ct_screen_report *r)
{
    memset(r, 0, sizeof *r);
    if (!p->has_screen) CT_FAIL(CT_EINVAL, "propagator has no screen to report on");
    if (p->m->check_depth) CT_TRY(p->m->check_depth(p->state, z_max));  /* refused before any warning */
    r->max_slope = max_slope;
    r->margin = INFINITY;
    if (!p->m->report) return CT_OK;  /* no wavelength: nothing to alias, no evanescence */
    return p->m->report(p->state, max_slope, z_max, r);
}

/* ----------------------------------------------------------------- lines */

/* A line is summed from the spectrum when its method can (waves: H even
 * in kx and ky, the sun overhead) and nothing mixes lines (no filter: the
 * sun a point). Beams draw only the rows the line needs
 * (line_from_rows()). Otherwise each depth's full slice is made and the
 * line read from it. */
int ct_section_summed(const ct_propagator *p)
{
    return p->m->line_summable && p->m->line_summable(p->state) && !p->filters;
}

/* Where slices are drawn finer, the finer grid's rows too: its disk
 * compact and nothing after it. */
int ct_section_from_rows(const ct_propagator *p)
{
    int fine = p->fine <= 1 || (p->m->rows_fine && !p->after_fine && ct_filters_compact(p->fine_disk));
    return p->m->rows != NULL && fine && ct_filters_compact(p->filters);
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
    ln->owner = p;
    ln->axis = axis == 'x' ? 0 : 1;
    ln->position = position;
    ct_status st;
    if (ct_section_summed(p)) {
        st = p->m->line_create(p->state, axis, position, &ln->line);
    } else {
        st = ct_workspace_create(p, &ln->ws);
        if (st == CT_OK && !(ln->slice = ct_alloc_big(ct_propagator_slice_bytes(p))))
            st = ct_fail(CT_ENOMEM, "line: out of memory");
        if (st == CT_OK && ct_section_from_rows(p) && !(ln->rows = malloc(2 * p->n * sizeof *ln->rows)))
            st = ct_fail(CT_ENOMEM, "line: out of memory");
        if (st == CT_OK && ln->rows && p->fine > 1 && !(ln->fine_rows = malloc(2 * p->fine * p->n * sizeof *ln->fine_rows)))
            st = ct_fail(CT_ENOMEM, "line: out of memory");
        if (st == CT_OK && ln->rows && axis == 'y') st = p->m->transposed(p->state, &ln->transposed);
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

/* Row y of the depth's slice (of its transpose, along y), the filters
 * applied, from the rows the method drew, rounded as the slice holds it. */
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

/* Row y of a depth drawn finer (its transpose's, along y): the F fine
 * rows F y .. F y + F - 1 through the finer grid's disk, each pixel the
 * mean of its F x F, rounded as the slice holds it. */
static void fine_row_of(const ct_section *ln, double z, size_t y, double *out)
{
    const ct_propagator *p = ln->owner;
    size_t n = p->n, f = p->fine, wide = f * n;
    double *row = ln->fine_rows, *sums = row + wide;
    memset(sums, 0, wide * sizeof *sums);
    for (size_t r = f * y; r < f * y + f; r++) {
        if (!ct_filters_row(p->fine_disk, ln->ws->fine_disk, z, ln->ws->fine_slice, r, ln->transposed != NULL, row))
            for (size_t i = 0; i < wide; i++)
                row[i] = p->o.precision == CT_DOUBLE ? ((const double *)ln->ws->fine_slice)[r * wide + i]
                                                     : ((const float *)ln->ws->fine_slice)[r * wide + i];
        for (size_t i = 0; i < wide; i++) sums[i] += p->o.precision == CT_FLOAT ? (double)(float)row[i] : row[i];
    }
    for (size_t i = 0; i < n; i++) {
        double sum = 0;
        for (size_t c = f * i; c < f * i + f; c++) sum += sums[c];
        out[i] = sum / (double)(f * f);
        if (p->o.precision == CT_FLOAT) out[i] = (float)out[i];
    }
}

/* A line from rows: of each depth only the rows the line lies between
 * and those the filter reaches from them are drawn (along y, rows of the
 * transposed method: the slice's columns); at a depth drawn finer, the
 * finer grid's rows of those two and those its disk reaches. */
static ct_status line_from_rows(ct_section *ln, double z, void *out)
{
    const ct_propagator *p = ln->owner;
    const void *state = ln->transposed ? ln->transposed : p->state;
    if (p->m->check_depth) CT_TRY(p->m->check_depth(state, z));
    size_t n = p->n, a, b;
    double f;
    grid_position(p, ln->position, &a, &b, &f);
    double *ra = ln->rows, *rb = ln->rows + n;
    if (drawn_finer(p, z)) {
        size_t wide = p->fine * n, reach = ct_filters_reach(p->fine_disk, z, ln->transposed != NULL);
        size_t rows = 2 * reach + p->fine * (f == 0 ? 1 : 2);
        p->m->rows_fine(state, z, ln->ws->scratch, (p->fine * a + wide - reach % wide) % wide, rows, ln->ws->fine_slice);
        fine_row_of(ln, z, a, ra);
        if (f != 0) fine_row_of(ln, z, b, rb);
    } else {
        size_t reach = ct_filters_reach(p->filters, z, ln->transposed != NULL);
        size_t rows = 2 * reach + (f == 0 ? 1 : 2);
        p->m->rows(state, z, ln->ws->scratch, (a + n - reach % n) % n, rows, ln->slice);
        row_of(ln, z, a, ra);
        if (f != 0) row_of(ln, z, b, rb);
    }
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
    if (ln->line) {
        ln->owner->m->line_intensity(ln->owner->state, ln->line, z, out);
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
    const ct_propagator *p = ln->owner;
    if (ln->line) p->m->line_destroy(p->state, ln->line);
    ct_workspace_destroy(ln->ws);
    ct_free_big(ln->slice);
    free(ln->rows);
    free(ln->fine_rows);
    if (ln->transposed) p->m->destroy(ln->transposed);
    free(ln);
}
