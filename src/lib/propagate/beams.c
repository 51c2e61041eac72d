/*
 * beams.c -- geometric optics without noise: every cell of the surface grid
 * is a beam of sunlight whose cross-section is followed to each depth.
 *
 * The ray map X(x0) = x0 + (z + h(x0)) t(x0) (t: the refracted direction's
 * lateral travel per meter of depth, sun.c) is evaluated at the N x N
 * samples (S N x S N with S cells per pixel side) and each grid cell's image at depth z is taken as the
 * quadrilateral of its corners' images. Each cell carries the power its
 * source area intercepts and lays it uniformly over its image: the intensity is the
 * exact area coverage of the pixel grid by those images ("illumination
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
 * each cell the map folds). Edges are cut
 * into pieces at most one pixel long each way (coverage is additive over
 * pieces), and pieces are drawn in batches: first the geometry of every
 * piece of a batch (at most two rows, three cells in each: no branches,
 * so it vectorizes), then the adds. The tile is periodic: rows wrap, and
 * the cells a piece reaches past x = N (or below 0) fold onto the tile
 * with a per-row constant that restores the running sum (add_folded()).
 * Sums are in double; a triangle whose image has collapsed (area below
 * DEGENERATE pixels^2, a fold) deposits its power at its centroid instead,
 * which keeps the densities bounded.
 *
 * With S > 1 each pixel is S x S cells of the surface's trigonometric
 * interpolant (the error of the cells' straight images falls as 1/S^2).
 * Pixel (i, j) is the square of side dx centred on sample (i, j); in the
 * rasterizer's coordinates (pixels, offset by 1/2) it is [i, i+1) x [j, j+1).
 */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* An image below this area [pixels^2] is a fold: its power goes to a point
 * (the densities stay below ~1e9, whose rounding in the sums is ~1e-7). */
#define DEGENERATE 1e-9
#define BATCH 256  /* row parts whose geometry is computed together */
#define STRIDE 8   /* parts apart in the order of adds */


struct ct_beams {
    size_t n, s, m;    /* N pixels, S x S cells per pixel, M = S N vertices per side */
    double reach;      /* the largest lateral travel per meter of depth [pixels / m] */
    double *bx, *by;   /* M x M: vertex (i, j) at depth 0 [pixels, +1/2]: i / S + h t_x / dx */
    double *tx, *ty;   /* lateral travel per meter of depth [pixels / m] */
    double *power;     /* M x (M + 1): power intercepted around each vertex,
                          relative to flat, times its cell's area in pixels
                          (1 / S^2); column M repeats column 0 */
};

/* Row parts of edges, as structure of arrays: the input (the part's x
 * extent, at most two pixels, the coverage it carries, its row on the
 * tile), then its first cell and the four values from there. */
struct batch {
    double lo[BATCH], hi[BATCH], d[BATCH], row[BATCH];
    double k[BATCH], a0[BATCH], a1[BATCH], a2[BATCH], a3[BATCH];
    size_t count;
};

struct ct_beam_scratch {
    size_t n, m;       /* pixels and vertices per side */
    double *acc;       /* N x N: the coverage's derivative along x, per row */
    double *row_base;  /* N: the running sum's start per row (folding) */
    double *vx, *vy;   /* 2 x (M + 1): mapped vertices of two vertex rows */
    double *wa, *wb;   /* M: densities of the lower / upper triangle of a cell row */
    double *wb_prev;   /* M: the upper densities of the cell row above */
    double *area_a, *area_b; /* M: the image areas of a cell row's triangles */
    struct batch *batch;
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
    b->bx = malloc(mm * sizeof *b->bx), b->by = malloc(mm * sizeof *b->by);
    b->tx = malloc(mm * sizeof *b->tx), b->ty = malloc(mm * sizeof *b->ty);
    b->power = malloc(m * (m + 1) * sizeof *b->power);
    if (!b->bx || !b->by || !b->tx || !b->ty || !b->power) {
        ct_beams_destroy(b);
        CT_FAIL(CT_ENOMEM, "beams: out of memory for %zu x %zu beams", m, m);
    }
    return *out = b, CT_OK;
}

void ct_beams_destroy(ct_beams *b)
{
    if (!b) return;
    free(b->bx), free(b->by), free(b->tx), free(b->ty), free(b->power);
    free(b);
}

ct_status ct_beams_set_heights(ct_beams *b, const double *h, double tile, const ct_refraction *light)
{
    size_t m = b->m, mm = m * m;
    b->reach = 0;
    double *f[3] = {malloc(mm * sizeof(double)), malloc(mm * sizeof(double)), malloc(mm * sizeof(double))};
    ct_status st = f[0] && f[1] && f[2] ? ct_surface_interpolant(h, b->n, tile, b->s, f)
                                        : ct_fail(CT_ENOMEM, "beams: out of memory");
    double per_meter = (double)b->n / tile, step = 1.0 / (double)b->s, area = step * step;
    for (size_t v = 0; st == CT_OK && v < mm; v++) {
        double tx, ty, power;
        ct_refract(light, f[1][v], f[2][v], &tx, &ty, &power);
        if (!(power > 0)) {
            st = ct_fail(CT_EINVAL, "sun elevation %g degrees: a wave facet faces away from the sun; raise the "
                         "elevation above %.3g degrees", light->elevation_deg, ct_shadow_elevation(light, f[1], f[2], mm));
            break;
        }
        size_t i = v % m, j = v / m;
        b->tx[v] = tx * per_meter;
        b->ty[v] = ty * per_meter;
        b->reach = fmax(b->reach, fmax(fabs(b->tx[v]), fabs(b->ty[v])));
        b->bx[v] = (double)i * step + 0.5 + f[0][v] * b->tx[v];  /* the ray starts on the surface, h above 0 */
        b->by[v] = (double)j * step + 0.5 + f[0][v] * b->ty[v];
        b->power[j * (m + 1) + i] = power * area;
        if (i == 0) b->power[j * (m + 1) + m] = power * area;
    }
    free(f[0]), free(f[1]), free(f[2]);
    return st;
}

ct_status ct_beam_scratch_create(const ct_beams *b, ct_beam_scratch **out)
{
    *out = NULL;
    ct_beam_scratch *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "beams: out of memory");
    size_t n = b->n, m = b->m;
    s->n = n, s->m = m;
    s->acc = malloc(n * n * sizeof *s->acc);
    s->row_base = malloc(n * sizeof *s->row_base);
    s->vx = malloc(2 * (m + 1) * sizeof *s->vx), s->vy = malloc(2 * (m + 1) * sizeof *s->vy);
    s->wa = malloc(m * sizeof *s->wa), s->wb = malloc(m * sizeof *s->wb), s->wb_prev = malloc(m * sizeof *s->wb_prev);
    s->area_a = malloc(m * sizeof *s->area_a), s->area_b = malloc(m * sizeof *s->area_b);
    if (posix_memalign((void **)&s->batch, 64, sizeof *s->batch) != 0) s->batch = NULL;
    if (!s->acc || !s->row_base || !s->vx || !s->vy || !s->wa || !s->wb || !s->wb_prev || !s->area_a ||
        !s->area_b || !s->batch) {
        ct_beam_scratch_destroy(s);
        CT_FAIL(CT_ENOMEM, "beams: out of memory for a %zu x %zu slice", n, n);
    }
    return *out = s, CT_OK;
}

void ct_beam_scratch_destroy(ct_beam_scratch *s)
{
    if (!s) return;
    free(s->acc), free(s->row_base), free(s->vx), free(s->vy), free(s->wa), free(s->wb), free(s->wb_prev);
    free(s->area_a), free(s->area_b), free(s->batch);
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
    return r > x ? r - 1 : r;
}

/* a mod n in [0, n) for an a usually already there. */
static inline long wrap(long a, long n)
{
    if (a >= 0 && a < n) return a;
    return a - floor_div(a, n) * n;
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

/* a0 .. a3 to cells k .. k + 3 of row r. */
static inline void add_four(ct_beam_scratch *s, long r, long k, double a0, double a1, double a2, double a3)
{
    long n = (long)s->n;
    double *row = s->acc + r * n;
    if ((unsigned long)k < (unsigned long)(n - 3)) {
        row[k] += a0;
        row[k + 1] += a1;
        row[k + 2] += a2;
        row[k + 3] += a3;
        return;
    }
    double v[4] = {a0, a1, a2, a3};
    for (long c = 0; c < 4; c++) add_folded(row, s->row_base + r, n, k + c, v[c]);
}

/* The geometry of every row part in the batch. A part runs from x = lo to
 * hi (at most two cells apart) while its edge descends d in the row
 * (signed, times the density). Within one cell c the coverage to the right
 * of a segment is its d times (c + 1 - its mid x) in cell c and all of it
 * from cell c + 1 on, so the derivative goes to c and c + 1; a part is its
 * pieces in (up to) three cells, each with its share of d. Clamps instead
 * of branches, so the loop vectorizes (whether a part crosses a border is
 * a coin toss no branch predictor wins); the quotients are of differences
 * formed exactly, so a near-vertical part loses no accuracy. */
CT_INLINE void batch_geometry(struct batch *bt)
{
    const double *restrict lo = bt->lo, *restrict hi = bt->hi, *restrict dd = bt->d;
    double *restrict kk = bt->k, *restrict a0 = bt->a0, *restrict a1 = bt->a1, *restrict a2 = bt->a2;
    double *restrict a3 = bt->a3;
    size_t count = bt->count;
    for (size_t e = 0; e < count; e++) {
        double l = lo[e], h = hi[e], d = dd[e], fl = floor_px(l), b1 = fl + 1, b2 = fl + 2, t = h - l;
        double e1 = h < b1 ? h : b1, e2 = h < b2 ? (h > b1 ? h : b1) : b2, e3 = h > b2 ? h : b2;
        double per = d / (t > 0 ? t : 1);
        double p1 = t > 0 ? per * (e1 - l) : d, p2 = per * (e2 - b1), p3 = per * (e3 - b2);
        double c1 = p1 * (b1 - 0.5 * (l + e1)), c2 = p2 * (b2 - 0.5 * (b1 + e2)), c3 = p3 * (b2 + 1 - 0.5 * (b2 + e3));
        kk[e] = fl;
        a0[e] = c1;
        a1[e] = p1 - c1 + c2;
        a2[e] = p2 - c2 + c3;
        a3[e] = p3 - c3;
    }
}

CT_HOT static void flush(ct_beam_scratch *s)
{
    struct batch *bt = s->batch;
    batch_geometry(bt);
    /* parts come in the order of their edges, and neighbours add to the
     * same cells: taken STRIDE apart, successive adds do not wait on each
     * other's stores */
    for (size_t phase = 0; phase < STRIDE; phase++)
        for (size_t e = phase; e < bt->count; e += STRIDE)
            add_four(s, (long)bt->row[e], (long)bt->k[e], bt->a0[e], bt->a1[e], bt->a2[e], bt->a3[e]);
    bt->count = 0;
}

/* A part from x = xa to xb in row r (on the tile) carrying d. */
static inline void add_part(ct_beam_scratch *s, long r, double xa, double xb, double d)
{
    struct batch *bt = s->batch;
    size_t e = bt->count;
    int swap = xa > xb;
    bt->lo[e] = swap ? xb : xa, bt->hi[e] = swap ? xa : xb, bt->d[e] = d, bt->row[e] = (double)r;
    if (++bt->count == BATCH) flush(s);
}

/* A segment of an edge within row r, cut into parts at most two pixels
 * wide (the coverage is additive over parts). */
CT_INLINE void row_segment(ct_beam_scratch *s, long r, double xa, double xb, double d)
{
    double width = fabs(xb - xa);
    if (width <= 2) {
        add_part(s, r, xa, xb, d);
        return;
    }
    size_t parts = (size_t)ceil(width / 2);
    double step = 1.0 / (double)parts, x = xa;
    for (size_t i = 1; i <= parts; i++) {
        double next = i == parts ? xb : xa + (xb - xa) * ((double)i * step);
        add_part(s, r, x, next, d * step);
        x = next;
    }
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
        row_segment(s, r, x0, x1, (y1 - y0) * w);
        return;
    }
    double dxdy = (x1 - x0) / (y1 - y0), x = x0, y = y0;
    for (;;) {
        int last = y1 <= next;
        double xe = last ? x1 : x0 + dxdy * (next - y0), ye = last ? y1 : next;
        row_segment(s, r, x, xe, (ye - y) * w);
        if (last) return;
        x = xe, y = ye, next += 1;
        if (++r == n) r = 0;
    }
}

/* A collapsed image: power p at (x, y), all in the pixel holding it. */
static void point(ct_beam_scratch *s, double x, double y, double p)
{
    long n = (long)s->n;
    add_four(s, wrap((long)floor(y), n), (long)floor(x), p, -p, 0, 0);
}

/* Vertex row j (0 .. M; row M is row 0 one tile, N pixels, down) at depth
 * z into (vx, vy)[0 .. M]; column M is column 0 one tile right. */
CT_HOT static void map_row(const ct_beams *b, size_t j, double z, double *restrict vx, double *restrict vy)
{
    size_t m = b->m, jr = j % m;
    double shift = j == m ? (double)b->n : 0;
    const double *bx = b->bx + jr * m, *by = b->by + jr * m, *tx = b->tx + jr * m, *ty = b->ty + jr * m;
    for (size_t i = 0; i < m; i++) {
        vx[i] = bx[i] + z * tx[i];
        vy[i] = by[i] + z * ty[i] + shift;
    }
    vx[m] = vx[0] + (double)b->n;
    vy[m] = vy[0];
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
 * deposit, its power at its centroid. */
CT_HOT static void row_densities(const ct_beams *b, ct_beam_scratch *s, size_t j, const double *x0, const double *y0,
                          const double *x1, const double *y1, int deposit)
{
    size_t m = b->m;
    const double *p0 = b->power + (j % m) * (m + 1), *p1 = b->power + ((j + 1) % m) * (m + 1);
    double *restrict wa = s->wa, *restrict wb = s->wb, *restrict aa = s->area_a, *restrict ab = s->area_b;
    for (size_t i = 0; i < m; i++) {
        double ux = x0[i + 1] - x0[i], uy = y0[i + 1] - y0[i];   /* v10 - v00 */
        double dx = x1[i + 1] - x0[i], dy = y1[i + 1] - y0[i];   /* v11 - v00 */
        double vx = x1[i] - x0[i], vy = y1[i] - y0[i];           /* v01 - v00 */
        double a = 0.5 * (ux * dy - dx * uy), c = 0.5 * (dx * vy - vx * dy);
        double power = 0.25 * (p0[i] + p0[i + 1] + p1[i] + p1[i + 1]);
        int whole = (a > 0) == (c > 0);
        aa[i] = a, ab[i] = c;
        wa[i] = whole ? -power / (a + c) : -0.5 * power / a;
        wb[i] = whole ? wa[i] : -0.5 * power / c;
    }
    for (size_t i = 0; i < m; i++) {  /* the rare collapsed images */
        int whole = (aa[i] > 0) == (ab[i] > 0);
        if (whole ? fabs(aa[i] + ab[i]) >= DEGENERATE : fabs(aa[i]) >= DEGENERATE && fabs(ab[i]) >= DEGENERATE)
            continue;
        double power = 0.25 * (p0[i] + p0[i + 1] + p1[i] + p1[i + 1]);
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
}

/* The edges that start on vertex row j: along x (between cell row j and
 * the row above), along y (between cells i - 1 and i), and the diagonal
 * inside a cell only where it folds; each once with the difference of the
 * densities on its sides, except at the tile's seam, where cell N - 1's
 * right side (at x ~ N) and cell 0's left side (at x ~ 0) are drawn apart:
 * each outline must close where it lies for the folding in add_folded()
 * to hold. */
CT_HOT static void row_edges(ct_beam_scratch *s, const double *x0, const double *y0, const double *x1, const double *y1)
{
    size_t m = s->m;
    for (size_t i = 0; i < m; i++) {
        edge(s, x0[i], y0[i], x0[i + 1], y0[i + 1], s->wa[i] - s->wb_prev[i]);
        edge(s, x0[i], y0[i], x1[i], y1[i], (i ? s->wa[i - 1] : 0) - s->wb[i]);
        if (s->wb[i] != s->wa[i]) edge(s, x0[i], y0[i], x1[i + 1], y1[i + 1], s->wb[i] - s->wa[i]);
    }
    edge(s, x0[m], y0[m], x1[m], y1[m], s->wa[m - 1]);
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

CT_HOT static void beams_intensity_cloned(const ct_beams *b, double z, ct_beam_scratch *s, ct_precision prec, void *out)
{
    size_t n = b->n, m = b->m;
    memset(s->acc, 0, n * n * sizeof *s->acc);
    memset(s->row_base, 0, n * sizeof *s->row_base);
    s->batch->count = 0;
    double *x0 = s->vx, *y0 = s->vy, *x1 = s->vx + m + 1, *y1 = s->vy + m + 1;
    /* the upper densities of the last cell row border row 0 from above
     * (areas only: its deposits are made when the loop reaches it) */
    map_row(b, m - 1, z, x0, y0);
    map_row(b, m, z, x1, y1);
    row_densities(b, s, m - 1, x0, y0, x1, y1, 0);
    memcpy(s->wb_prev, s->wb, m * sizeof *s->wb);
    map_row(b, 0, z, x0, y0);
    for (size_t j = 0; j < m; j++) {
        map_row(b, j + 1, z, x1, y1);
        row_densities(b, s, j, x0, y0, x1, y1, 1);
        row_edges(s, x0, y0, x1, y1);
        memcpy(s->wb_prev, s->wb, m * sizeof *s->wb);
        double *t = x0; x0 = x1; x1 = t;
        t = y0; y0 = y1; y1 = t;
    }
    flush(s);
    for (size_t r = 0; r < n; r++) {
        const double *a = s->acc + r * n;
        double sum = s->row_base[r];
        if (prec == CT_DOUBLE) {
            double *o = (double *)out + r * n;
            for (size_t i = 0; i < n; i++) o[i] = sum += a[i];
        } else {
            float *o = (float *)out + r * n;
            for (size_t i = 0; i < n; i++) o[i] = (float)(sum += a[i]);
        }
    }
}

/* The clones of a non-static function would be exported whatever the
 * visibility (GCC 12): the entry point is a plain function. */
void ct_beams_intensity(const ct_beams *b, double z, ct_beam_scratch *s, ct_precision prec, void *out)
{
    beams_intensity_cloned(b, z, s, prec, out);
}
