/*
 * beams.c -- geometric optics without noise: every cell of the surface grid
 * is a beam of sunlight whose cross-section is followed to each depth.
 *
 * The ray map X(x0) = x0 + (z + h(x0)) t(x0) (t: the refracted direction's
 * lateral travel per meter of depth, screen/light.c) is evaluated at the N x N
 * samples (S N x S N with S cells per pixel side) and each grid cell's
 * image at depth z is taken as the quadrilateral of its corners' images.
 * Each cell carries the power its source area intercepts (the mean of its
 * corners'; under a low sun a corner in shadow, screen/shadow.c, has none,
 * so a cell the shadow's edge crosses carries the share of its lit
 * corners) and lays it uniformly over its image: the intensity is the exact area coverage of the pixel grid by those images ("illumination
 * volumes", Nishita and Nakamae, SIGGRAPH 94), so one sample per pixel is
 * free of the point-splat noise of rays, energy is conserved exactly (the
 * mean is 1 to rounding), a flat surface gives 1 everywhere, and images
 * inverted past a focus count with their true area (a cell that folds
 * inside is laid as its two triangles, each on its own image).
 *
 * Rasterization is by signed area accumulation (as font rasterizers do):
 * each edge adds, row by row, the derivative along x of the coverage it
 * bounds, weighted by its triangle's density; a running sum along each
 * row then gives every pixel's coverage. An edge is shared by two
 * cells traversed in opposite senses, so it is drawn once with the
 * difference of their densities: 2 N^2 edges per slice (and a diagonal in
 * each cell the map folds). Edges are cut row by row into parts
 * (coverage is additive over parts), and parts are drawn in batches:
 * first the geometry of every part (no branches, so it vectorizes), then
 * the adds -- four values and, for a part wider than two cells, a run
 * over the cells it crosses whole. Most edges span one or two
 * rows, so the edges of a block of cells are cut together, with selects
 * instead of branches (split_short()); those stretched past a focus are
 * gathered and cut again with up to five rows (split_long()), and only
 * what is left -- longer still, and the seam -- is cut edge by edge
 * (edge()); a fold's diagonals go with the gathered edges. Each slice is drawn less the light's mean drift
 * in whole pixels (an oblique sun's light lands tiles away at depth) and
 * moved back when the rows are summed. The tile is periodic: rows wrap;
 * along x each row of the accumulator has a margin either side of the
 * tile (ct_beam_margin() columns), so a part that crosses the seam by up
 * to that is drawn as it lies, and the margins are folded onto the tile
 * once, when the rows are summed (sum_rows_*()); only the rare part that
 * reaches further folds onto the tile as it is added, with a per-row
 * constant that restores the running sum (add_folded()).
 * A row's coverage is the running sum of the parts in that row alone, so
 * a section along x, which needs a few rows of each slice, draws only
 * those (ct_beams_intensity_rows()): the cell rows whose vertices cannot
 * reach them (row_reach(): a bound from the largest height and sideways
 * travel) are not mapped, the blocks of cells whose vertices span none of
 * them are not cut, only those rows are summed, and the other rows the
 * drawn cells touched are cleared for the next slice. (Along y no such
 * cut exists: a part left out of a row changes the sum to its right; a
 * section along y draws rows of the transposed beams, ct_beams_transposed().)
 * Sums are in double; a triangle whose image has collapsed (area below
 * DEGENERATE pixels^2, a fold) deposits its power at its centroid instead,
 * which keeps the densities bounded.
 *
 * With S > 1 each pixel is S x S cells of the surface's trigonometric
 * interpolant (the error of the cells' straight images falls as 1/S^2).
 * Pixel (i, j) is the square of side dx centred on sample (i, j); in the
 * rasterizer's coordinates (pixels, offset by 1/2) it is [i, i+1) x [j, j+1).
 */
#include "propagate/beams.h"
#include "propagate/method.h"
#include "core/buffers.h"
#include "screen/light.h"
#include "screen/shadow.h"
#include "surface/slopes.h"
#include "core/base.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* An image below this area [pixels^2] is a fold: its power goes to a point
 * (the densities stay below ~1e9, whose rounding in the sums is ~1e-7). */
#define DEGENERATE 1e-9
#define BATCH 256  /* parts of edges cut one by one whose geometry is computed together */
#define STRIDE 8   /* parts apart in the order of adds */
#define BLOCK 64   /* cells whose edges are cut into parts together (32 and 128 measured alike) */
#define PART_CAP (6 * BLOCK)  /* parts a buffer holds (BATCH, 4 or 6 BLOCK, 5 BLOCK are used) */
/* A cell row whose predecessor gathered more than 1 / DEEP_SHARE of its
 * edges (stretched past a focus) cuts its block's edges into three rows,
 * not two: a third part for every edge then costs less than gathering
 * that many (at 2.5 m under a pool-like surface 14% of the edges span
 * three rows; measured: a slice there 9% faster, at 0.15 m 10% slower). */
#define DEEP_SHARE 16
#define SUM_ROWS 4  /* rows of the accumulator summed side by side (sum_rows_*()) */

struct ct_beams {
    size_t n, s, m;    /* N pixels, S x S cells per pixel, M = S N vertices per side */
    double reach;      /* the largest lateral travel per meter of depth [pixels / m] */
    double drift[2];   /* the mean lateral travel per meter of depth [pixels / m] (x, y) */
    double spread_y;   /* the largest |ty - drift[1]| [pixels / m] */
    double h_max;      /* the largest |h| [m] */
    double shadowed;   /* the share of the vertices in shadow (no power) */
    double *h;         /* M x M: the surface's height at vertex (i, j) [m]; at depth 0 the vertex
                          lies at (i / S + 1/2 + h t_x, j / S + 1/2 + h t_y) [pixels] (map_row()) */
    double *tx, *ty;   /* lateral travel per meter of depth [pixels / m] */
    double *power;     /* M x (M + 1): power intercepted around each vertex,
                          relative to flat, times its cell's area in pixels
                          (1 / S^2); column M repeats column 0 */
};

/* Row parts of edges, as structure of arrays: the input (the part's x
 * extent, the coverage it carries, its row on the tile), then what it adds
 * to the row's derivative (parts_geometry()). The fields lie PART_CAP
 * apart in one block, in the order below, so that the adds reach every
 * field of a part from one address (add_part_values()). */
struct parts {
    double *lo, *hi, *d, *row;
    double *k0, *k1, *a0, *a1, *a2, *a3, *run;
    int64_t *at0, *at1; /* k0, k1 as indices into the accumulator, or at0 = -1: folded */
    uint32_t *live;  /* the parts that carry something */
    size_t count;
};
enum { FIELD_LO, FIELD_HI, FIELD_D, FIELD_ROW, FIELD_K0, FIELD_K1, FIELD_A0, FIELD_A1, FIELD_A2, FIELD_A3, FIELD_RUN,
       FIELD_AT0, FIELD_AT1, FIELDS };
_Static_assert(BATCH <= PART_CAP && 6 * BLOCK <= PART_CAP, "a parts buffer holds every batch");

/* The gathered edges a block left, as split_long() takes them (zero: the densities' other term). */
struct long_edges {
    double x0[BLOCK], y0[BLOCK], x1[BLOCK], y1[BLOCK], w[BLOCK], zero[BLOCK], slow[BLOCK];
    size_t count;
};

struct ct_beam_scratch {
    size_t n, m;       /* pixels and vertices per side: n = F N; m that of the beams drawn, the
                          row arrays sized for the finest beams the scratch was made for */
    size_t fine;       /* F: the pixels a surface pixel's side is drawn as (1: the surface's grid) */
    double gain;       /* F^2: a cell's power per fine pixel^2 */
    size_t margin;     /* columns drawn either side of the tile (ct_beam_margin()) */
    size_t width;      /* N + 2 margin: one row of the accumulator */
    double *acc;       /* N x width: the coverage's derivative along x, per row;
                          column margin + c is cell c of the tile; zero
                          between slices (the sums clear what they read) */
    double *left;      /* SUM_ROWS x margin: rows' running sums over their left margins */
    double *head;      /* SUM_ROWS x margin: rows' sums over cells 0 .. margin - 1, before the right margin's */
    double *right;     /* SUM_ROWS x margin: rows' running sums over their right margins */
    double *row_base;  /* N: the running sum's start per row (folding) */
    double *vx, *vy;   /* 2 x (M + 1): mapped vertices of two vertex rows */
    double *wa, *wb;   /* M: densities of the lower / upper triangle of a cell row */
    double *wa_pad;    /* M + 1: 0, then wa */
    double *wb_prev;   /* M: the upper densities of the cell row above */
    double *area_a, *area_b; /* M: the image areas of a cell row's triangles */
    struct parts batch;      /* BATCH parts of the edges drawn one by one */
    struct parts block;      /* 4 or 6 BLOCK parts: two or three for each edge of a block of cells */
    struct parts long_parts; /* 5 BLOCK parts: five for each gathered edge */
    double *slow;            /* 2 BLOCK: 1 where an edge of the block is gathered */
    uint32_t *folded;        /* M: the cells of a row that fold */
    size_t gathered;         /* edges the last cell row gathered (0 at a slice's start) */
    struct long_edges *long_edges;
    size_t band_first;       /* the accumulator rows a slice is drawn for: band_count from band_first on, */
    size_t band_count;       /* wrapping (N: all); a block of cells with no part there is passed over */
};

ct_status ct_beams_create(size_t n, size_t s, ct_beams **out)
{
    *out = NULL;
    if (s < 1 || s > CT_MAX_RAYS) CT_FAIL(CT_EINVAL, "beams: %zu cells per pixel side: accepted 1 .. %d", s, CT_MAX_RAYS);
    if (n < 2 || n > CT_MAX_N) CT_FAIL(n > CT_MAX_N ? CT_ELIMIT : CT_EINVAL, "beams: N = %zu: accepted 2 .. %d", n, CT_MAX_N);
    size_t m = n * s, mm = ct_mul_size(m, m);
    if (!mm || mm > ((size_t)1 << 31)) CT_FAIL(CT_ELIMIT, "beams: %zu x %zu cells is too many", m, m);
    ct_beams *b = calloc(1, sizeof *b);
    if (!b) CT_FAIL(CT_ENOMEM, "beams: out of memory");
    b->n = n, b->s = s, b->m = m;
    b->h = ct_alloc_big(mm * sizeof *b->h);
    b->tx = ct_alloc_big(mm * sizeof *b->tx), b->ty = ct_alloc_big(mm * sizeof *b->ty);
    b->power = ct_alloc_big(m * (m + 1) * sizeof *b->power);
    if (!b->h || !b->tx || !b->ty || !b->power) {
        ct_beams_destroy(b);
        CT_FAIL(CT_ENOMEM, "beams: out of memory for %zu x %zu beams", m, m);
    }
    return *out = b, CT_OK;
}

void ct_beams_destroy(ct_beams *b)
{
    if (!b) return;
    ct_free_big(b->h), ct_free_big(b->tx), ct_free_big(b->ty), ct_free_big(b->power);
    free(b);
}

/* spread_y and h_max from the arrays (the drift already set): row_reach()'s bound. */
static void measure_spread(ct_beams *b)
{
    b->spread_y = b->h_max = 0;
    for (size_t v = 0; v < b->m * b->m; v++) {
        b->spread_y = fmax(b->spread_y, fabs(b->ty[v] - b->drift[1]));
        b->h_max = fmax(b->h_max, fabs(b->h[v]));
    }
}

ct_status ct_beams_set_heights(ct_beams *b, const double *h, double tile, const ct_refraction *light)
{
    size_t m = b->m, mm = m * m, dark = 0;
    b->reach = 0;
    double sum[2] = {0, 0};
    double *f[3] = {ct_alloc_big(mm * sizeof(double)), ct_alloc_big(mm * sizeof(double)), ct_alloc_big(mm * sizeof(double))};
    unsigned char *lit = NULL;
    ct_status st = f[0] && f[1] && f[2] ? ct_surface_interpolant(h, b->n, tile, b->s, f)
                                        : ct_fail(CT_ENOMEM, "beams: out of memory");
    if (st == CT_OK) st = ct_shadow_vertices(f, m, tile / (double)m, light, &lit);
    double per_meter = (double)b->n / tile, step = 1.0 / (double)b->s, area = step * step;
    for (size_t v = 0; st == CT_OK && v < mm; v++) {
        double tx, ty, power;
        ct_refract(light, f[1][v], f[2][v], &tx, &ty, &power);
        if ((lit && !lit[v]) || !(power > 0)) power = 0, dark++;  /* in shadow: no light */
        size_t i = v % m, j = v / m;
        b->tx[v] = tx * per_meter;
        b->ty[v] = ty * per_meter;
        b->reach = fmax(b->reach, fmax(fabs(b->tx[v]), fabs(b->ty[v])));
        sum[0] += b->tx[v], sum[1] += b->ty[v];
        b->h[v] = f[0][v];  /* the ray starts on the surface, h above 0 */
        b->power[j * (m + 1) + i] = power * area;
        if (i == 0) b->power[j * (m + 1) + m] = power * area;
    }
    ct_free_big(f[0]), ct_free_big(f[1]), ct_free_big(f[2]);
    free(lit);
    b->drift[0] = sum[0] / (double)mm, b->drift[1] = sum[1] / (double)mm;
    b->shadowed = (double)dark / (double)mm;
    if (st == CT_OK) measure_spread(b);
    return st;
}

double ct_beams_shadowed(const ct_beams *b) { return b->shadowed; }

ct_status ct_beams_transposed(const ct_beams *b, ct_beams **out)
{
    CT_TRY(ct_beams_create(b->n, b->s, out));
    ct_beams *t = *out;
    size_t m = b->m;
    for (size_t j = 0; j < m; j++)
        for (size_t i = 0; i < m; i++) {
            t->h[i * m + j] = b->h[j * m + i];
            t->tx[i * m + j] = b->ty[j * m + i];
            t->ty[i * m + j] = b->tx[j * m + i];
            t->power[i * (m + 1) + j] = b->power[j * (m + 1) + i];
        }
    for (size_t j = 0; j < m; j++) t->power[j * (m + 1) + m] = t->power[j * (m + 1)];
    t->reach = b->reach, t->shadowed = b->shadowed;
    t->drift[0] = b->drift[1], t->drift[1] = b->drift[0];
    measure_spread(t);
    return CT_OK;
}

/* PART_CAP parts in one aligned block (one array a field, lo first). */
static int parts_init(struct parts *p)
{
    double *all = NULL;
    double **field[] = {&p->lo, &p->hi, &p->d, &p->row, &p->k0, &p->k1, &p->a0, &p->a1, &p->a2, &p->a3, &p->run};
    _Static_assert(sizeof field / sizeof *field == FIELD_AT0, "the doubles, in the order of the FIELD_ names");
    if (posix_memalign((void **)&all, 64, FIELDS * PART_CAP * sizeof *all) != 0) return 0;
    if (!(p->live = malloc(PART_CAP * sizeof *p->live))) return free(all), 0;
    for (size_t f = 0; f < sizeof field / sizeof *field; f++) *field[f] = all + f * PART_CAP;
    p->at0 = (int64_t *)(all + FIELD_AT0 * PART_CAP), p->at1 = (int64_t *)(all + FIELD_AT1 * PART_CAP);
    p->count = 0;
    return 1;
}

ct_status ct_beam_scratch_create(const ct_beams *b, ct_beam_scratch **out)
{
    return ct_beam_scratch_create_fine(b, 1, out);
}

ct_status ct_beam_scratch_create_fine(const ct_beams *b, size_t fine, ct_beam_scratch **out)
{
    *out = NULL;
    if (fine < 1 || fine > CT_MAX_DISK_RESOLVE || b->n * fine > CT_MAX_N)
        CT_FAIL(CT_EINVAL, "beams: a %zu x finer grid: accepted 1 .. %d up to %d pixels a side", fine,
                CT_MAX_DISK_RESOLVE, CT_MAX_N);
    ct_beam_scratch *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "beams: out of memory");
    size_t n = b->n * fine, m = b->m;
    s->n = n, s->m = m;
    s->fine = fine, s->gain = (double)(fine * fine);
    s->margin = ct_beam_margin(n), s->width = n + 2 * s->margin;
    s->acc = ct_alloc_big(n * s->width * sizeof *s->acc);
    size_t sums = SUM_ROWS * s->margin;
    s->left = malloc(sums * sizeof *s->left), s->head = malloc(sums * sizeof *s->head);
    s->right = malloc(sums * sizeof *s->right);
    s->row_base = malloc(n * sizeof *s->row_base);
    s->vx = malloc(2 * (m + 1) * sizeof *s->vx), s->vy = malloc(2 * (m + 1) * sizeof *s->vy);
    /* wa has a 0 before it: the density left of cell 0 (drawn apart, at the seam) */
    s->wa_pad = calloc(m + 1, sizeof *s->wa_pad), s->wa = s->wa_pad ? s->wa_pad + 1 : NULL;
    s->wb = malloc(m * sizeof *s->wb), s->wb_prev = malloc(m * sizeof *s->wb_prev);
    s->area_a = malloc(m * sizeof *s->area_a), s->area_b = malloc(m * sizeof *s->area_b);
    s->slow = malloc(2 * BLOCK * sizeof *s->slow);
    s->folded = malloc(m * sizeof *s->folded);
    s->long_edges = calloc(1, sizeof *s->long_edges);
    int parts = parts_init(&s->batch) && parts_init(&s->block) && parts_init(&s->long_parts);
    if (s->acc) memset(s->acc, 0, n * s->width * sizeof *s->acc);
    if (!s->acc || !s->left || !s->head || !s->right || !s->row_base || !s->vx || !s->vy || !s->wa || !s->wb ||
        !s->wb_prev || !s->area_a || !s->area_b || !s->slow || !s->folded || !s->long_edges || !parts) {
        ct_beam_scratch_destroy(s);
        CT_FAIL(CT_ENOMEM, "beams: out of memory for a %zu x %zu slice", n, n);
    }
    return *out = s, CT_OK;
}

void ct_beam_scratch_destroy(ct_beam_scratch *s)
{
    if (!s) return;
    ct_free_big(s->acc), free(s->left), free(s->head), free(s->right), free(s->row_base), free(s->vx), free(s->vy);
    free(s->wa_pad), free(s->wb), free(s->wb_prev), free(s->area_a), free(s->area_b), free(s->slow), free(s->folded);
    free(s->long_edges), free(s->batch.lo), free(s->block.lo);
    free(s->long_parts.lo), free(s->batch.live), free(s->block.live), free(s->long_parts.live);
    free(s);
}

/* --------------------------------------------------------- rasterizing */

/* floor(a / n) for any a, n > 0. */
static inline long floor_div(long a, long n) { return a >= 0 ? a / n : -((-a - 1) / n) - 1; }

/* floor(x) for |x| < 2^51 (pixel coordinates), in arithmetic that
 * vectorizes: adding and removing 1.5 * 2^52 rounds to an integer. */
static inline double floor_px(double x)
{
    double r = (x + 0x1.8p52) - 0x1.8p52;
    return r - (r > x ? 1.0 : 0.0);  /* a select of constants: if-converted under -ftrapping-math */
}

/* a mod n in [0, n) for an a usually already there. */
static inline long wrap(long a, long n)
{
    if (a >= 0 && a < n) return a;
    return a - floor_div(a, n) * n;
}

/* x != 0 for a number (not NaN), as integer arithmetic: a compare of
 * doubles also tests for NaN, which costs two more instructions in the
 * loops that gather parts by it. */
static inline int nonzero(double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    return (bits << 1) != 0;  /* +0 and -0 */
}

/* Adds v to the derivative at unwrapped cell k of a row (the row already
 * on the tile; base is its start). Folding k onto the tile (k = q N + c)
 * keeps the running sum right if the row starts at -sum(v q): a closed
 * outline's v sum to 0 in every row, so the sum over all cells is
 * unchanged, and the cells the fold moved left past the start are
 * accounted for once. */
static void add_folded(double *row, double *base, long n, long k, double v)
{
    long q = floor_div(k, n);
    row[k - q * n] += v;
    *base -= v * (double)q;
}

/* A part's adds to row r, folded onto the tile: a0, a1 to cells k0,
 * k0 + 1, a2, a3 to cells k1, k1 + 1 and run to each cell from k0 + 2 to
 * k1 - 1 (the cells it crosses whole, none unless it is wide). */
static void add_values_folded(ct_beam_scratch *s, long r, long k0, long k1, double a0, double a1, double a2,
                              double a3, double run)
{
    long n = (long)s->n;
    double *row = s->acc + (size_t)r * s->width + s->margin, *base = s->row_base + r;
    add_folded(row, base, n, k0, a0);
    add_folded(row, base, n, k0 + 1, a1);
    add_folded(row, base, n, k1, a2);
    add_folded(row, base, n, k1 + 1, a3);
    for (long c = k0 + 2; c < k1; c++) add_folded(row, base, n, c, run);
}

/* The geometry of every part. A part runs from x = lo to hi while its
 * edge descends d in the row (signed, times the density). Within one cell
 * c the coverage to the right of a piece of it is the piece's share of d
 * times (c + 1 - its mid x) in cell c and all of it from cell c + 1 on, so
 * the derivative goes to c and c + 1. A part is its head, the piece in its
 * first cell k0, its tail, the piece in its last cell k1, and the cells it
 * crosses whole in between, each of which gives half its share to itself
 * and half to the next: a run of whole shares from k0 + 2 to k1 - 1, with
 * the halves at the ends joining the head's second value and the tail's
 * first. Selects instead of branches, so the loop vectorizes (whether a
 * part crosses a border is a coin toss no branch predictor wins); the
 * quotients are of differences formed exactly, so a near-vertical part
 * loses no accuracy. */
CT_INLINE void parts_geometry(struct parts *p, double n, double margin)
{
    double width = n + 2 * margin;
    int64_t *restrict at0 = p->at0, *restrict at1 = p->at1;
    const double *restrict lo = p->lo, *restrict hi = p->hi, *restrict dd = p->d, *restrict row = p->row;
    double *restrict k0 = p->k0, *restrict k1 = p->k1, *restrict a0 = p->a0, *restrict a1 = p->a1;
    double *restrict a2 = p->a2, *restrict a3 = p->a3, *restrict run = p->run;
    size_t count = p->count;
#pragma GCC ivdep  /* the arrays are apart */
    for (size_t e = 0; e < count; e++) {
        double l = lo[e], h = hi[e], d = dd[e], fl = floor_px(l), fh = floor_px(h), t = h - l;
        int one = fh == fl;  /* in one cell (t = 0 too) */
        double per = d / (t > 0 ? t : 1), head_end = one ? h : fl + 1;
        double p1 = one ? d : per * (head_end - l), c1 = p1 * (fl + 1 - 0.5 * (l + head_end));
        double p3 = one ? 0 : per * (h - fh), c3 = p3 * (fh + 1 - 0.5 * (fh + h));
        double whole = fh - fl - 1, half = whole > 0 ? 0.5 * per : 0;
        k0[e] = fl, k1[e] = fh;
        int inside = (fl >= -margin) & (fh < n + margin - 1);  /* all four adds within the row's margins */
        at0[e] = inside ? (int64_t)(row[e] * width + (margin + fl)) : -1;
        at1[e] = inside ? (int64_t)(row[e] * width + (margin + fh)) : -1;
        a0[e] = c1;
        a1[e] = p1 - c1 + half;
        a2[e] = half + c3;
        a3[e] = p3 - c3;
        run[e] = per;
    }
}

/* Part e's adds (see add_values_folded()): where they all fall within
 * the row's margins, at the accumulator indices parts_geometry() formed. */
CT_INLINE void add_part_values(ct_beam_scratch *s, const struct parts *p, size_t e)
{
    const double *f = p->lo + e;  /* field k of part e is f[k PART_CAP] */
    int64_t at0 = ((const int64_t *)f)[FIELD_AT0 * PART_CAP], at1 = ((const int64_t *)f)[FIELD_AT1 * PART_CAP];
    if (at0 < 0) {
        add_values_folded(s, (long)p->row[e], (long)p->k0[e], (long)p->k1[e], p->a0[e], p->a1[e], p->a2[e], p->a3[e],
                   p->run[e]);
        return;
    }
    double *acc = s->acc;
    acc[at0] += f[FIELD_A0 * PART_CAP];
    acc[at0 + 1] += f[FIELD_A1 * PART_CAP];
    acc[at1] += f[FIELD_A2 * PART_CAP];
    acc[at1 + 1] += f[FIELD_A3 * PART_CAP];
    double run = f[FIELD_RUN * PART_CAP];
    for (int64_t c = at0 + 2; c < at1; c++) acc[c] += run;
}

/* The geometry of the parts, then their adds. Parts come in the order of
 * their edges, and neighbours add to the same cells: taken STRIDE apart,
 * successive adds do not wait on each other's stores. The first `full`
 * parts nearly all carry something (an edge's part in its first row);
 * of the rest, those that carry nothing (an edge ended in an earlier row)
 * are passed over. */
CT_INLINE void draw_parts(ct_beam_scratch *s, struct parts *p, size_t full)
{
    parts_geometry(p, (double)s->n, (double)s->margin);
    size_t live = 0;
    for (size_t e = full; e < p->count; e++) {  /* no branch: whether a part is empty is a coin toss */
        p->live[live] = (uint32_t)e;
        live += nonzero(p->d[e]);
    }
    for (size_t phase = 0; phase < STRIDE; phase++)
        for (size_t e = phase; e < full; e += STRIDE) add_part_values(s, p, e);
    for (size_t phase = 0; phase < STRIDE; phase++)
        for (size_t i = phase; i < live; i += STRIDE) add_part_values(s, p, p->live[i]);
    p->count = 0;
}

CT_HOT static void flush(ct_beam_scratch *s) { draw_parts(s, &s->batch, s->batch.count); }

/* A part from x = xa to xb in row r (on the tile) carrying d. */
static inline void add_part(ct_beam_scratch *s, long r, double xa, double xb, double d)
{
    struct parts *bt = &s->batch;
    size_t e = bt->count;
    int swap = xa > xb;
    bt->lo[e] = swap ? xb : xa, bt->hi[e] = swap ? xa : xb, bt->d[e] = d, bt->row[e] = (double)r;
    if (++bt->count == BATCH) flush(s);
}

/* Edge from (x0, y0) to (x1, y1) [raster coordinates] with density w on
 * the side the rasterizer counts positive (w changes sign with the
 * direction of travel), row by row. */
CT_INLINE void edge(ct_beam_scratch *s, double x0, double y0, double x1, double y1, double w)
{
    if (w == 0 || y0 == y1) return;
    if (y0 > y1) {
        double t = x0; x0 = x1; x1 = t;
        t = y0; y0 = y1; y1 = t;
        w = -w;
    }
    long n = (long)s->n;
    double fy = floor_px(y0), next = fy + 1;
    long r = wrap((long)fy, n);
    if (y1 <= next) {
        add_part(s, r, x0, x1, (y1 - y0) * w);
        return;
    }
    double dxdy = (x1 - x0) / (y1 - y0), x = x0, y = y0;
    for (;;) {
        int last = y1 <= next;
        double xe = last ? x1 : x0 + dxdy * (next - y0), ye = last ? y1 : next;
        add_part(s, r, x, xe, (ye - y) * w);
        if (last) return;
        x = xe, y = ye, next += 1;
        if (++r == n) r = 0;
    }
}

/* A collapsed image: power p at (x, y), all in the pixel holding it. */
static void point(ct_beam_scratch *s, double x, double y, double p)
{
    long n = (long)s->n;
    long k = (long)floor(x);
    add_values_folded(s, wrap((long)floor(y), n), k, k, p, -p, 0, 0, 0);
}

/* Vertex row j (0 .. M; row M is row 0 one tile, N pixels, down) at depth
 * z into (vx, vy)[0 .. M], less the whole pixels (sx, sy) the light has
 * drifted on average; column M is column 0 one tile right. The start on
 * the surface is formed here from h, not stored: three arrays streamed
 * per slice instead of four. */
CT_HOT static void map_row(const ct_beams *b, size_t j, double z, double sx, double sy, double *restrict vx,
                           double *restrict vy)
{
    size_t m = b->m, jr = j % m;
    double shift = (j == m ? (double)b->n : 0) - sy, step = 1.0 / (double)b->s, y0 = (double)jr * step + 0.5;
    const double *h = b->h + jr * m, *tx = b->tx + jr * m, *ty = b->ty + jr * m;
    for (int i = 0; i < (int)m; i++) {  /* int: converts to double in vectors */
        vx[i] = ((double)i * step + 0.5 + h[i] * tx[i]) + z * tx[i] - sx;
        vy[i] = (y0 + h[i] * ty[i]) + z * ty[i] + shift;
    }
    vx[m] = vx[0] + (double)b->n;
    vy[m] = vy[0];
}

/* map_row() on a scratch's grid: F times finer, a surface pixel's square
 * [i, i + 1) is the fine pixels' [F i, F i + F), so a coordinate u
 * becomes F u (the fine samples sit off the surface's by (F - 1) / 2 fine
 * pixels: what is made there is only filtered and summed in blocks). */
static void place_row(const ct_beams *b, const ct_beam_scratch *s, size_t j, double z, double sx, double sy,
                      double *restrict vx, double *restrict vy)
{
    map_row(b, j, z, sx, sy, vx, vy);
    if (s->fine == 1) return;
    double f = (double)s->fine;
    for (size_t i = 0; i <= b->m; i++) vx[i] *= f, vy[i] *= f;
}

/* Bits of a double, to OR flags across a loop: GCC 12 vectorizes an
 * integer OR over 64-bit lanes beside double arithmetic, not an int's. */
static inline uint64_t bits_of(double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    return bits;
}

/* The image areas and densities of cells 0 .. m - 1 (see row_densities()):
 * plain arrays, so that the loop vectorizes (inside row_densities() GCC 12
 * did not). */
CT_INLINE void cell_densities(size_t m, const double *restrict x0, const double *restrict y0,
                              const double *restrict x1, const double *restrict y1, const double *restrict p0,
                              const double *restrict p1, double gain, double *restrict wa, double *restrict wb,
                              double *restrict aa, double *restrict ab)
{
    for (size_t i = 0; i < m; i++) {
        double ux = x0[i + 1] - x0[i], uy = y0[i + 1] - y0[i];   /* v10 - v00 */
        double dx = x1[i + 1] - x0[i], dy = y1[i + 1] - y0[i];   /* v11 - v00 */
        double vx = x1[i] - x0[i], vy = y1[i] - y0[i];           /* v01 - v00 */
        double a = 0.5 * (ux * dy - dx * uy), c = 0.5 * (dx * vy - vx * dy);
        double power = 0.25 * (p0[i] + p0[i + 1] + p1[i] + p1[i + 1]) * gain;  /* gain 1: the same bits */
        int whole = (a > 0) == (c > 0);
        aa[i] = a, ab[i] = c;
        /* two divisions, not three; -power / (2 a) is -0.5 power / a to the bit */
        wa[i] = -power / (whole ? a + c : 2 * a);
        wb[i] = -power / (whole ? a + c : 2 * c);
    }
}

/* Whether any cell of a row folds (FOLDS: its triangles' areas aa, ab
 * have opposite signs) and whether any image has collapsed (COLLAPSED: see
 * row_densities()), so that the scans for them are made only where they
 * find something. A loop of its own: it vectorizes. */
enum { FOLDS = 1, COLLAPSED = 2 };
CT_INLINE int cell_flags(size_t m, const double *restrict aa, const double *restrict ab)
{
    uint64_t folds = 0, collapsed = 0;  /* one OR a loop: GCC 12 vectorizes one, not two */
    for (size_t i = 0; i < m; i++) folds |= bits_of((aa[i] > 0) == (ab[i] > 0) ? 0.0 : 1.0);
    for (size_t i = 0; i < m; i++) {
        double a = aa[i], c = ab[i], fa = fabs(a), fc = fabs(c);
        double small = (a > 0) == (c > 0) ? fabs(a + c) : fa < fc ? fa : fc;
        collapsed |= bits_of(small >= DEGENERATE ? 0.0 : 1.0);  /* NaN too */
    }
    return (folds ? FOLDS : 0) | (collapsed ? COLLAPSED : 0);
}

/* Densities of cell row j from its vertex rows (x0, y0) and (x1, y1). A
 * cell's image is a quadrilateral; its power (the mean of its corners'
 * shares) spread over the image's area, with the sign that makes the
 * accumulated coverage positive (the rasterizer counts an outline running
 * down its left side as +1). Where the map folds inside the cell (its
 * triangles (v00, v10, v11) and (v00, v11, v01) have images of opposite
 * orientation) the quadrilateral is not simple, and each triangle is laid
 * on its own image with half the cell's power. wa, wb are the densities of
 * the two triangles (equal when the cell is whole, so the diagonal
 * between them draws nothing). A collapsed image gets density 0 and, if
 * deposit, its power at its centroid. Returns the row's cell_flags(). */
CT_HOT static int row_densities(const ct_beams *b, ct_beam_scratch *s, size_t j, const double *x0, const double *y0,
                          const double *x1, const double *y1, int deposit)
{
    size_t m = b->m;
    const double *p0 = b->power + (j % m) * (m + 1), *p1 = b->power + ((j + 1) % m) * (m + 1);
    double *wa = s->wa, *wb = s->wb, *aa = s->area_a, *ab = s->area_b;
    cell_densities(m, x0, y0, x1, y1, p0, p1, s->gain, wa, wb, aa, ab);
    int flags = cell_flags(m, aa, ab);
    for (size_t i = 0; flags & COLLAPSED && i < m; i++) {  /* the rare collapsed images */
        int whole = (aa[i] > 0) == (ab[i] > 0);
        if (whole ? fabs(aa[i] + ab[i]) >= DEGENERATE : fabs(aa[i]) >= DEGENERATE && fabs(ab[i]) >= DEGENERATE)
            continue;
        double power = 0.25 * (p0[i] + p0[i + 1] + p1[i] + p1[i + 1]) * s->gain;
        if (whole) {
            wa[i] = wb[i] = 0;
            if (deposit) point(s, 0.25 * (x0[i] + x0[i + 1] + x1[i] + x1[i + 1]),
                               0.25 * (y0[i] + y0[i + 1] + y1[i] + y1[i + 1]), power);
            continue;
        }
        if (fabs(aa[i]) < DEGENERATE) {
            wa[i] = 0;
            if (deposit) point(s, (x0[i] + x0[i + 1] + x1[i + 1]) / 3, (y0[i] + y0[i + 1] + y1[i + 1]) / 3, 0.5 * power);
        }
        if (fabs(ab[i]) < DEGENERATE) {
            wb[i] = 0;
            if (deposit) point(s, (x0[i] + x1[i + 1] + x1[i]) / 3, (y0[i] + y1[i + 1] + y1[i]) / 3, 0.5 * power);
        }
    }
    return flags;
}

/* r mod n for an integer r (as a double, |r| < 2^51): the rounded
 * quotient's floor can be one off, which the two selects mend. */
CT_INLINE double row_on_tile(double r, double n)
{
    double t = r - floor_px(r / n) * n;
    t += t < 0 ? n : 0.0;
    return t - (t >= n ? n : 0.0);
}

/* Whether the rows lo .. hi (unwrapped, integers) meet the band of rows
 * being drawn: lo's row counted from the band's first, on the tile, is
 * inside it, or the rows run on past the tile's end into its start. */
static int rows_meet_band(const ct_beam_scratch *s, double lo, double hi)
{
    double n = (double)s->n;
    if (s->band_count >= s->n || hi - lo + 1 >= n) return 1;
    double off = row_on_tile(lo - (double)s->band_first, n);
    return off < (double)s->band_count || off + (hi - lo) >= n;
}

/* Whether the edges of the block of cells whose vertices are y0[0 ..
 * cells] (its top) and y1[0 .. cells - 1] (its bottom) have a part in the
 * band: each part lies in a row between the lowest and the highest. */
static int block_meets_band(const ct_beam_scratch *s, const double *y0, const double *y1, size_t cells)
{
    double lo = y0[cells], hi = y0[cells];
    for (size_t c = 0; c < cells; c++) {
        double a = y0[c] < y1[c] ? y0[c] : y1[c], b = y0[c] < y1[c] ? y1[c] : y0[c];
        lo = a < lo ? a : lo;
        hi = b > hi ? b : hi;
    }
    return rows_meet_band(s, floor_px(lo), floor_px(hi));
}

/* The edges c = 0 .. count - 1 from (xa, ya)[c] to (xb, yb)[c] with
 * densities wl[c] - wr[c], cut into the parts edge() would cut them into
 * when an edge spans at most ROWS rows: the part of its q-th row at first + c + q stride
 * (carrying nothing past the edge's end). Any other edge carries nothing
 * here and slow[first + c] marks it. The boundaries' x are formed as
 * edge() forms them, so the parts are the same to the bit. Selects, no
 * branches: the loop vectorizes. */
#define SPLIT_EDGES(NAME, ROWS)                                                                              \
    CT_HOT static void NAME(struct parts *p, double *slow_out, size_t first, size_t count, size_t stride,    \
                            double n, const double *restrict xa, const double *restrict ya,                  \
                            const double *restrict xb, const double *restrict yb, const double *restrict wl, \
                            const double *restrict wr)                                                       \
    {                                                                                                        \
        double *restrict lo = p->lo + first, *restrict hi = p->hi + first, *restrict dd = p->d + first;     \
        double *restrict row = p->row + first, *restrict slow = slow_out + first;                           \
        _Pragma("GCC ivdep") /* the arrays are apart: no run-time alias checks needed */                     \
        for (size_t c = 0; c < count; c++) {                                                                 \
            int down = ya[c] <= yb[c];                                                                       \
            double x0 = down ? xa[c] : xb[c], y0 = down ? ya[c] : yb[c], x1 = down ? xb[c] : xa[c];          \
            double y1 = down ? yb[c] : ya[c], w = (wl[c] - wr[c]) * (down ? 1.0 : -1.0);                    \
            double fy = floor_px(y0), dxdy = (x1 - x0) / (y1 > y0 ? y1 - y0 : 1); /* never 0 / 0 */          \
            double r = row_on_tile(fy, n), xs = x0, ys = y0;                                                 \
            int one_by_one = y1 > fy + ROWS;                                                                 \
            for (int q = 0; q < ROWS; q++) {                                                                 \
                double next = fy + (q + 1);                                                                  \
                int last = y1 <= next;                                                                       \
                double xe = last ? x1 : x0 + dxdy * (next - y0), ye = last ? y1 : next;                      \
                size_t e = c + (size_t)q * stride;                                                           \
                lo[e] = xs < xe ? xs : xe, hi[e] = xs < xe ? xe : xs;                                        \
                dd[e] = (ye - ys) * w, row[e] = r;                                                           \
                xs = xe, ys = ye;                                                                            \
                r += r + 1 < n ? 1.0 : 1.0 - n;                                                              \
            }                                                                                                \
            slow[c] = one_by_one;                                                                            \
            for (int q = 0; q < ROWS; q++) dd[c + (size_t)q * stride] *= one_by_one ? 0.0 : 1.0;             \
        }                                                                                                    \
    }
SPLIT_EDGES(split_short, 2)  /* the edges of a block: most span one or two rows */
SPLIT_EDGES(split_deep, 3)   /* the same past a focus (DEEP_SHARE) */
SPLIT_EDGES(split_long, 5)   /* the rest, gathered: stretched past a focus */

/* Draws the gathered edges: those split_long() cuts in parts, the rest one by one. */
CT_HOT static void draw_long(ct_beam_scratch *s)
{
    struct long_edges *l = s->long_edges;
    struct parts *p = &s->long_parts;
    split_long(p, l->slow, 0, l->count, l->count, (double)s->n, l->x0, l->y0, l->x1, l->y1, l->w, l->zero);
    p->count = 5 * l->count;
    draw_parts(s, p, l->count);
    for (size_t c = 0; c < l->count; c++)
        if (l->slow[c]) edge(s, l->x0[c], l->y0[c], l->x1[c], l->y1[c], l->w[c]);
    l->count = 0;
}

static void gather_long(ct_beam_scratch *s, double x0, double y0, double x1, double y1, double w)
{
    struct long_edges *l = s->long_edges;
    size_t c = l->count;
    l->x0[c] = x0, l->y0[c] = y0, l->x1[c] = x1, l->y1[c] = y1, l->w[c] = w;
    if (++l->count == BLOCK) draw_long(s);
}

/* The edges that start on vertex row j: along x (between cell row j and
 * the row above), along y (between cells i - 1 and i), and the diagonal
 * inside a cell only where it folds; each once with the difference of the
 * densities on its sides, except at the tile's seam, where cell N - 1's
 * right side (at x ~ N) and cell 0's left side (at x ~ 0) are drawn apart:
 * each outline must close where it lies for the folding in add_folded()
 * to hold. The edges along x and y go in blocks of BLOCK cells, split
 * into parts together; those that reach further and the diagonals are
 * gathered and split again with more rows; what is left and the seam are
 * drawn one by one (edge()). flags: the cell row's cell_flags() (no fold,
 * no diagonal to look for). */
CT_HOT static void row_edges(ct_beam_scratch *s, const double *x0, const double *y0, const double *x1, const double *y1,
                             int flags)
{
    size_t m = s->m;
    double n = (double)s->n;
    const double *wa = s->wa, *wb = s->wb, *wp = s->wb_prev;
    struct parts *p = &s->block;
    int deep = s->gathered * DEEP_SHARE > 2 * m;
    size_t rows = deep ? 3 : 2, gathered_row = 0;
    for (size_t i0 = 0; i0 < m; i0 += BLOCK) {
        size_t cells = m - i0 < BLOCK ? m - i0 : BLOCK, half = 2 * cells;
        const double *bx0 = x0 + i0, *by0 = y0 + i0, *bx1 = x1 + i0, *by1 = y1 + i0;
        if (s->band_count < s->n && !block_meets_band(s, by0, by1, cells)) continue;
        if (deep) {  /* the x edges, then the y edges */
            split_deep(p, s->slow, 0, cells, half, n, bx0, by0, bx0 + 1, by0 + 1, wa + i0, wp + i0);
            split_deep(p, s->slow, cells, cells, half, n, bx0, by0, bx1, by1, wa + i0 - 1, wb + i0);
        } else {
            split_short(p, s->slow, 0, cells, half, n, bx0, by0, bx0 + 1, by0 + 1, wa + i0, wp + i0);
            split_short(p, s->slow, cells, cells, half, n, bx0, by0, bx1, by1, wa + i0 - 1, wb + i0);
        }
        p->count = rows * half;
        draw_parts(s, p, half);
        size_t gathered = 0;
        for (size_t c = 0; c < half; c++) {  /* no branch, as in draw_parts() */
            p->live[gathered] = (uint32_t)c;
            gathered += nonzero(s->slow[c]);
        }
        for (size_t g = 0; g < gathered; g++) {
            size_t c = p->live[g], i = i0 + c % cells;
            if (c < cells) gather_long(s, x0[i], y0[i], x0[i + 1], y0[i + 1], wa[i] - wp[i]);
            else gather_long(s, x0[i], y0[i], x1[i], y1[i], wa[i - 1] - wb[i]);
        }
        gathered_row += gathered;
    }
    s->gathered = gathered_row;
    size_t folds = 0;
    for (size_t i = 0; flags & FOLDS && i < m; i++) {  /* the cells that fold, without a branch (a coin toss) */
        s->folded[folds] = (uint32_t)i;
        folds += nonzero(wb[i] - wa[i]);
    }
    for (size_t f = 0; f < folds; f++) {  /* their diagonals */
        size_t i = s->folded[f];
        gather_long(s, x0[i], y0[i], x1[i + 1], y1[i + 1], wb[i] - wa[i]);
    }
    if (s->long_edges->count) draw_long(s);
    edge(s, x0[m], y0[m], x1[m], y1[m], wa[m - 1]);
}

ct_status ct_beams_check_depth(const ct_beams *b, double z)
{
    /* the rasterizer's coordinates stay exact integers + fractions below
     * 2^51 (floor_px); far past any depth a pool or sea has */
    if (!(fabs(z) * b->reach + 2.0 * (double)b->n < 0x1p40))
        CT_FAIL(CT_EINVAL, "depth %g m: the light travels %.3g tiles sideways there; beams follow it up to 2^40 "
                "pixels", z, fabs(z) * b->reach / (double)b->n);
    return CT_OK;
}

/* Rows r .. r + R - 1 of the accumulator, drawn less (sx, sy), summed
 * into the coverage's rows (r + sy) mod N, ... from column sx mod N on:
 * out[N][N], [y][x]. With S(w) a row's running sum from the left margin's
 * first column (w = -G) to column w and T its total, tile cell c holds
 * what lies at c and at c -+ N: S(c), plus S(c - N) - S(-G - 1) where
 * c - N is in the left margin, plus S(c + N) - T where c + N is in the
 * right one (the derivative's values at c + N count for c, not for every
 * cell after it). G <= N / 2, so no cell has both. A running sum waits on
 * each add, so SUM_ROWS rows are summed side by side (each in its own
 * order: the same bits as one at a time). The rows are cleared for the
 * next slice while they are in cache (a pass over memory less). */
#define SUM_ROWS_FN(NAME, REAL)                                                                           \
    static void NAME(ct_beam_scratch *s, size_t r, size_t rows, size_t sx, size_t sy, void *out)        \
    {                                                                                                     \
        size_t n = s->n, g = s->margin;                                                                   \
        const double *m[SUM_ROWS], *a[SUM_ROWS];  /* a row's left margin, its tile */                     \
        double base[SUM_ROWS], sum[SUM_ROWS], *left = s->left, *head = s->head, *right = s->right;       \
        REAL *o[SUM_ROWS];                                                                                \
        for (size_t q = 0; q < SUM_ROWS; q++) {                                                           \
            size_t row = r + (q < rows ? q : 0);  /* past the last row: the first again, not stored */    \
            m[q] = s->acc + row * s->width, a[q] = m[q] + g;                                              \
            sum[q] = base[q] = s->row_base[row];                                                          \
            o[q] = (REAL *)out + ((row + sy) % n) * n;                                                    \
        }                                                                                                 \
        for (size_t w = 0; w < g; w++)                                                                    \
            for (size_t q = 0; q < SUM_ROWS; q++) left[w * SUM_ROWS + q] = sum[q] += m[q][w];             \
        for (size_t c = 0; c < g; c++)                                                                    \
            for (size_t q = 0; q < SUM_ROWS; q++) head[c * SUM_ROWS + q] = sum[q] += a[q][c];             \
        for (size_t c = g, k = (g + sx) % n; c < n - g; c++, k = k + 1 < n ? k + 1 : 0)                   \
            for (size_t q = 0; q < SUM_ROWS; q++) {                                                       \
                sum[q] += a[q][c];                                                                        \
                if (q < rows) o[q][k] = (REAL)sum[q];                                                     \
            }                                                                                             \
        for (size_t c = n - g, k = (n - g + sx) % n; c < n; c++, k = k + 1 < n ? k + 1 : 0)               \
            for (size_t q = 0; q < SUM_ROWS; q++) {                                                       \
                sum[q] += a[q][c];                                                                        \
                if (q < rows) o[q][k] = (REAL)(sum[q] + (left[(c - (n - g)) * SUM_ROWS + q] - base[q]));  \
            }                                                                                             \
        for (size_t w = 0; w < g; w++)  /* S(N + w) */                                                    \
            for (size_t q = 0; q < SUM_ROWS; q++) right[w * SUM_ROWS + q] = sum[q] += a[q][n + w];        \
        for (size_t q = 0; q < rows; q++)                                                                 \
            for (size_t c = 0, k = sx; c < g; c++, k = k + 1 < n ? k + 1 : 0)                             \
                o[q][k] = (REAL)(head[c * SUM_ROWS + q] + (right[c * SUM_ROWS + q] - sum[q]));            \
        memset(s->acc + r * s->width, 0, rows * s->width * sizeof *s->acc);                               \
    }
SUM_ROWS_FN(sum_rows_double, double)
SUM_ROWS_FN(sum_rows_float, float)

/* How far a vertex can lie from its place on the surface grid, across
 * the rows, at depth z once the whole pixels dy = nearbyint(z drift) are
 * taken off: |(z + h) ty - dy| <= |z drift - dy| + |h| |drift| + (|z| +
 * |h|) |ty - drift|, and a pixel more for the rounding [pixels]. */
static double row_reach(const ct_beams *b, double z)
{
    return 1.5 + b->h_max * fabs(b->drift[1]) + (fabs(z) + b->h_max) * b->spread_y;
}

/* Before cell row j when the row above was not drawn (j = 0: at a slice's
 * start): the upper densities of the row above into wb_prev (areas only:
 * its deposits are made where it is drawn; above row 0 is row M - 1, whose
 * lower vertices are row 0's one tile down), then row j's top vertices. */
static void start_row(const ct_beams *b, ct_beam_scratch *s, size_t j, double z, double dx, double dy, double *x0,
                      double *y0, double *x1, double *y1)
{
    size_t m = b->m, above = j == 0 ? m - 1 : j - 1;
    place_row(b, s, above, z, dx, dy, x0, y0);
    place_row(b, s, above + 1, z, dx, dy, x1, y1);
    row_densities(b, s, above, x0, y0, x1, y1, 0);
    memcpy(s->wb_prev, s->wb, m * sizeof *s->wb);
    place_row(b, s, j, z, dx, dy, x0, y0);
    s->gathered = 0;
}

/* Clears the rows a band's cell rows may have drawn beyond the band (the
 * band's own are cleared as they are summed): every part of a cell row
 * that meets the band lies within `reach` rows of it. */
static void clear_beside_band(ct_beam_scratch *s, size_t reach)
{
    size_t n = s->n, width = s->width;
    if (s->band_count + 2 * reach >= n) {
        memset(s->acc, 0, n * width * sizeof *s->acc);
        return;
    }
    for (size_t k = 1; k <= reach; k++) {
        memset(s->acc + (s->band_first + n - k) % n * width, 0, width * sizeof *s->acc);
        memset(s->acc + (s->band_first + s->band_count - 1 + k) % n * width, 0, width * sizeof *s->acc);
    }
}

/* Output rows first .. first + count - 1 (mod N; count >= N: the whole
 * slice) into out; out's other rows are left as they were. The cell rows
 * whose images cannot reach those rows (row_reach()) are not mapped, the
 * blocks of cells with no part there not drawn, and only the rows asked
 * for are summed: what they hold is what the whole slice's rows hold (the
 * same parts, added in the same order but for the blocks passed over). */
CT_HOT static void beams_rows_cloned(const ct_beams *b, double z, ct_beam_scratch *s, ct_precision prec, size_t first,
                                     size_t count, void *out)
{
    size_t n = s->n, m = b->m;  /* n: the scratch's grid, F N */
    s->m = m;                   /* a scratch serves any beams of its N with as many vertices or fewer */
    int all = count >= n;
    memset(s->row_base, 0, n * sizeof *s->row_base);
    s->batch.count = 0, s->gathered = 0;
    /* Drawn where the light lands less its mean drift in whole pixels, so
     * that the parts of an oblique sun's light fall on the tile (folding is
     * slow) and not tiles away; the coverage is periodic, so moving it back
     * is an index shift. */
    double dx = nearbyint(z * b->drift[0]), dy = nearbyint(z * b->drift[1]), nd = (double)n;
    double fx = dx * (double)s->fine, fy = dy * (double)s->fine;  /* on the scratch's grid */
    size_t sx = (size_t)(fx - floor(fx / nd) * nd) % n, sy = (size_t)(fy - floor(fy / nd) * nd) % n;
    s->band_first = all ? 0 : (first + n - sy) % n;
    s->band_count = all ? n : count;
    /* on the scratch's grid: F fine rows a surface row (f * x is x for F = 1) */
    double reach = all ? 0 : row_reach(b, z), step = 1.0 / (double)b->s, f = (double)s->fine;
    double *x0 = s->vx, *y0 = s->vy, *x1 = s->vx + m + 1, *y1 = s->vy + m + 1;
    size_t next = m;  /* the cell row whose top vertices x0, y0 hold (none yet) */
    for (size_t j = 0; j < m; j++) {
        if (!all && !rows_meet_band(s, floor_px(f * ((double)j * step + 0.5 - reach)),
                                    floor_px(f * ((double)(j + 1) * step + 0.5 + reach))))
            continue;
        if (next != j) start_row(b, s, j, z, dx, dy, x0, y0, x1, y1);
        place_row(b, s, j + 1, z, dx, dy, x1, y1);
        int flags = row_densities(b, s, j, x0, y0, x1, y1, 1);
        row_edges(s, x0, y0, x1, y1, flags);
        memcpy(s->wb_prev, s->wb, m * sizeof *s->wb);
        double *t = x0; x0 = x1; x1 = t;
        t = y0; y0 = y1; y1 = t;
        next = j + 1;
    }
    flush(s);
    for (size_t k = 0; k < s->band_count;) {
        size_t r = (s->band_first + k) % n, rows = s->band_count - k;
        rows = rows < SUM_ROWS ? rows : SUM_ROWS;
        rows = rows < n - r ? rows : n - r;
        (prec == CT_DOUBLE ? sum_rows_double : sum_rows_float)(s, r, rows, sx, sy, out);
        k += rows;
    }
    if (!all) clear_beside_band(s, (size_t)ceil(f * (2 * reach + step)) + 2);
}

/* The clones of a non-static function would be exported whatever the
 * visibility (GCC 12): the entry point is a plain function. */
void ct_beams_intensity(const ct_beams *b, double z, ct_beam_scratch *s, ct_precision prec, void *out)
{
    beams_rows_cloned(b, z, s, prec, 0, s->n, out);
}

void ct_beams_intensity_rows(const ct_beams *b, double z, ct_beam_scratch *s, ct_precision prec, size_t first,
                             size_t count, void *out)
{
    beams_rows_cloned(b, z, s, prec, first % s->n, count, out);
}

/* ---------------------------------------------------------------- method */

typedef struct beam_method {
    ct_beams *beams;    /* S x S cells a pixel (o->supersample) */
    ct_beams *refined;  /* S' x S' (o->refined_rays) at refined_from .. refined_to [m], or NULL */
    double refined_from, refined_to;
    ct_refraction light;
    double tile;
    ct_precision precision;
    size_t fine;  /* F of the finer grid (1: none) */
} beam_method;

/* A thread's: the surface grid's accumulator, and the finer grid's when F > 1. */
typedef struct beam_scratch {
    ct_beam_scratch *grid, *fine;
} beam_scratch;

static void beams_method_destroy(void *state)
{
    beam_method *m = state;
    if (!m) return;
    ct_beams_destroy(m->beams);
    ct_beams_destroy(m->refined);
    free(m);
}

/* The beams that draw depth z. */
static const ct_beams *beams_at(const beam_method *m, double z)
{
    return m->refined && z >= m->refined_from && z <= m->refined_to ? m->refined : m->beams;
}

/* The finer of the two: its scratch serves both. */
static const ct_beams *finest(const beam_method *m) { return m->refined ? m->refined : m->beams; }

static ct_status beams_method_create(const ct_optics *o, const ct_refraction *light, void **out)
{
    *out = NULL;
    beam_method *m = calloc(1, sizeof *m);
    if (!m) CT_FAIL(CT_ENOMEM, "beams: out of memory");
    m->light = *light;
    m->tile = o->tile;
    m->precision = o->precision;
    m->fine = o->disk_resolve > 1 && o->sun.radius_deg > 0 ? o->disk_resolve : 1;
    size_t s = o->supersample ? o->supersample : 1;
    ct_status st = ct_beams_create(o->n, s, &m->beams);
    if (st == CT_OK && o->refined_rays > s) {
        m->refined_from = o->refined_from, m->refined_to = o->refined_to;
        st = ct_beams_create(o->n, o->refined_rays, &m->refined);
    }
    if (st != CT_OK) {
        beams_method_destroy(m);
        return st;
    }
    return *out = m, CT_OK;
}

static ct_status beams_method_set_heights(void *state, const double *h)
{
    beam_method *m = state;
    CT_TRY(ct_beams_set_heights(m->beams, h, m->tile, &m->light));
    return m->refined ? ct_beams_set_heights(m->refined, h, m->tile, &m->light) : CT_OK;
}

static double beams_method_shadowed(const void *state)
{
    return ct_beams_shadowed(((const beam_method *)state)->beams);
}

static void beams_method_scratch_destroy(void *scratch)
{
    beam_scratch *s = scratch;
    if (!s) return;
    ct_beam_scratch_destroy(s->grid), ct_beam_scratch_destroy(s->fine);
    free(s);
}

static ct_status beams_method_scratch_create(const void *state, void **out)
{
    const beam_method *m = state;
    beam_scratch *s = calloc(1, sizeof *s);
    *out = NULL;
    if (!s) CT_FAIL(CT_ENOMEM, "beams: out of memory");
    ct_status st = ct_beam_scratch_create(finest(m), &s->grid);
    if (st == CT_OK && m->fine > 1) st = ct_beam_scratch_create_fine(finest(m), m->fine, &s->fine);
    if (st != CT_OK) {
        beams_method_scratch_destroy(s);
        return st;
    }
    return *out = s, CT_OK;
}

static ct_status beams_method_check_depth(const void *state, double z)
{
    return ct_beams_check_depth(beams_at(state, z), z);
}

static void beams_method_intensity(const void *state, double z, void *scratch, void *out)
{
    const beam_method *m = state;
    ct_beams_intensity(beams_at(m, z), z, ((beam_scratch *)scratch)->grid, m->precision, out);
}

static void beams_method_intensity_fine(const void *state, double z, void *scratch, void *out)
{
    const beam_method *m = state;
    ct_beams_intensity(beams_at(m, z), z, ((beam_scratch *)scratch)->fine, m->precision, out);
}

static void beams_method_rows(const void *state, double z, void *scratch, size_t first, size_t count, void *out)
{
    const beam_method *m = state;
    ct_beams_intensity_rows(beams_at(m, z), z, ((beam_scratch *)scratch)->grid, m->precision, first, count, out);
}

static void beams_method_rows_fine(const void *state, double z, void *scratch, size_t first, size_t count, void *out)
{
    const beam_method *m = state;
    ct_beams_intensity_rows(beams_at(m, z), z, ((beam_scratch *)scratch)->fine, m->precision, first, count, out);
}

static ct_status beams_method_transposed(const void *state, void **out)
{
    const beam_method *m = state;
    *out = NULL;
    beam_method *t = malloc(sizeof *t);
    if (!t) CT_FAIL(CT_ENOMEM, "beams: out of memory");
    *t = *m;
    t->refined = NULL;
    ct_status st = ct_beams_transposed(m->beams, &t->beams);
    if (st != CT_OK) {
        free(t);
        return st;
    }
    if (m->refined && (st = ct_beams_transposed(m->refined, &t->refined)) != CT_OK) {
        beams_method_destroy(t);
        return st;
    }
    return *out = t, CT_OK;
}

/* Per cell: its corners' images and powers (32 bytes) and the
 * interpolant's three S N x S N arrays and the lit mask (a byte) while
 * set; a thread's accumulator of N rows of N + 2 margins doubles and its
 * row parts; ~12 + 8 S^2 calibration transforms a slice (make bench). */
static void beams_method_size(const struct ct_method_size_in *in, struct ct_method_size_out *out)
{
    double n = in->n, nn = n * n, s = in->supersample, f = in->fine > 1 ? in->fine * n : 0;
    double margin = n <= CT_MAX_N ? (double)ct_beam_margin((size_t)n) : CT_BEAM_MARGIN;
    double fine_margin = f > 0 && f <= CT_MAX_N ? (double)ct_beam_margin((size_t)f) : CT_BEAM_MARGIN;
    *out = (struct ct_method_size_out){
        .scratch = 8 * n * (n + 2.0 * margin) + 76 * n * s + 30000 + (f > 0 ? 8 * f * (f + 2 * fine_margin) : 0),
        .traced = 32.0 * nn * s * s + (3 * 8 + 1) * nn * s * s,
        .slice_cost = 12.0 + 8.0 * s * s,
    };
}

const struct ct_method ct_method_beam = {
    .geometric = 1,
    .create = beams_method_create,
    .destroy = beams_method_destroy,
    .set_heights = beams_method_set_heights,
    .shadowed = beams_method_shadowed,
    .scratch_create = beams_method_scratch_create,
    .scratch_destroy = beams_method_scratch_destroy,
    .check_depth = beams_method_check_depth,
    .intensity = beams_method_intensity,
    .intensity_fine = beams_method_intensity_fine,
    .rows = beams_method_rows,
    .rows_fine = beams_method_rows_fine,
    .transposed = beams_method_transposed,
    .size = beams_method_size,
};
