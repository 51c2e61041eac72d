/*
 * shadow.c -- the horizon of each point of the surface along the sun's
 * azimuth (docs/physics.md, "Low sun: waves that shadow each other").
 *
 * Sunlight at elevation e falls tan e per meter it travels away from the
 * sun, so a point p is lit when no point q toward the sun rises above the
 * ray through p: h(q) - h(p) <= tan e |q - p| for every q = p + d s (s the
 * horizontal unit vector toward the sun, d > 0). With u(q) = h(q) -
 * tan e (q . s), p is lit when u(p) >= max u over the half line beyond it:
 * a running maximum along each line of the sun's azimuth, O(1) a sample.
 *
 * The lines. March along the grid axis nearer the sun's azimuth (a, the
 * other b); a line crosses column a at b = b0 + q a, q = s_b / s_a
 * (|q| <= 1), one line for each whole b0, the height there linear between
 * the column's two vertices. Every line of the tile is marched from K
 * columns beyond the tile toward the sun (the periodic field wraps), K =
 * (max h - min h) / fall, fall = tan e dx / |s_a| the rays' fall per
 * column: no crest further than that can reach above anything on the tile
 * (capped at MAX_TILES tiles, reached only where tan e < (max h - min h) /
 * (MAX_TILES L): below 0.1 degrees for heights 10 cm apart on a 1 m
 * tile). The gap G = u - max u(beyond) > 0 on the lit part of a line (the
 * light clears the surface ahead by G there), < 0 in shadow; a maximum of
 * u along a line (where a ray grazes a crest) counts at the top of the
 * parabola through it and its two neighbours, else the samples would cut
 * every shadow short by up to a quarter column (the mean of a steep sea's
 * table under a 5-degree sun was 1.0053 with the samples, 1.0028 so). G is
 * continuous across lines, so each vertex takes it linear between the two
 * lines either side of it in its column, and is lit where that is > 0 and
 * its own facet faces the sun (its slope toward the sun, by central
 * differences, below tan e: the gap alone, a secant a column long, misses
 * the shadow within a column of the tangent point on the crest's far
 * side, where the facets face away). The shadow's edges are so placed to
 * a fraction of a vertex spacing; the heights between vertices are linear
 * (a facet is the triangle pair of a cell).
 * Cost (M + K) M samples, done column by column (the running maxima of the
 * M lines, their last two samples and one column of gaps: four rows of
 * scratch).
 */
#include "screen/shadow.h"
#include "core/base.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_TILES 64  /* columns marched beyond the tile: at most this many tiles */

double ct_shadow_onset_deg(double toward_sun)
{
    return toward_sun > 0 ? atan(toward_sun) * (180.0 / CT_PI) : 0;
}

/* The marching geometry of a sun: strides of the axes a (along the sun's
 * azimuth, nearer) and b, the step of a toward the sun, b's advance per
 * column, and the rays' fall per column [m]. */
struct march {
    size_t along, across;
    long toward;
    double q, fall;
    double sa, sb, steep;  /* s along a and b; 2 spacing tan e: a central difference of that is tan e */
};

static struct march march_of(size_t m, double spacing, const ct_refraction *light)
{
    double sx = light->toward[0], sy = light->toward[1];
    int major_x = fabs(sx) >= fabs(sy);
    double sa = major_x ? sx : sy, sb = major_x ? sy : sx;
    return (struct march){
        .along = major_x ? 1 : m,
        .across = major_x ? m : 1,
        .toward = sa > 0 ? 1 : -1,
        .q = sb / sa,
        .fall = spacing / (fabs(sa) * light->cot_e),
        .sa = sa, .sb = sb,
        .steep = 2 * spacing / light->cot_e,
    };
}

static size_t wrap(long i, size_t m)
{
    long r = i % (long)m;
    return (size_t)(r < 0 ? r + (long)m : r);
}

ct_status ct_shadow_mask(const double *h, size_t m, double spacing, const ct_refraction *light, unsigned char *lit,
                         size_t *shadowed)
{
    size_t mm = m * m, dark = 0;
    if (shadowed) *shadowed = 0;
    memset(lit, 1, mm);
    if (!(light->cot_e > 0)) return CT_OK;  /* overhead: nothing rises above a vertical ray */
    double lo = h[0], hi = h[0];
    for (size_t v = 1; v < mm; v++) lo = fmin(lo, h[v]), hi = fmax(hi, h[v]);
    struct march w = march_of(m, spacing, light);
    double reach = ceil((hi - lo) / w.fall) + 1;
    long beyond = (long)fmin(reach, (double)MAX_TILES * (double)m);
    double *best = malloc(4 * m * sizeof *best), *gap = best + m, *u1 = gap + m, *u2 = u1 + m;
    if (!best) return ct_fail(CT_ENOMEM, "shadows of %zu x %zu heights: out of memory", m, m);
    for (size_t b = 0; b < m; b++) best[b] = -HUGE_VAL;
    long columns = (long)m + beyond;
    for (long k = 0; k < columns; k++) {
        /* from the sun's side: a runs against w.toward */
        long a = w.toward > 0 ? (long)m - 1 + beyond - k : k - beyond;
        int on_tile = a >= 0 && a < (long)m;
        double c = w.q * (double)a, whole = floor(c), f = c - whole, fall = w.fall * (double)(w.toward * a);
        size_t off = wrap((long)whole, m);
        const double *col = h + wrap(a, m) * w.along;
        for (size_t b0 = 0; b0 < m; b0++) {
            size_t b = b0 + off < m ? b0 + off : b0 + off - m, b1 = b + 1 < m ? b + 1 : 0;
            double u = (1 - f) * col[b * w.across] + f * col[b1 * w.across] - fall;
            if (k == 0) u1[b0] = u2[b0] = u;
            /* the sample before, a maximum of u along the line: its parabola's top, within half a column of it */
            double curve = u - 2 * u1[b0] + u2[b0], top = u1[b0];
            if (u1[b0] >= u && u1[b0] >= u2[b0] && curve < 0) top -= (u2[b0] - u) * (u2[b0] - u) / (8 * curve);
            double far = fmax(best[b0], top);
            gap[b0] = u - far;
            best[b0] = fmax(far, u);
            u2[b0] = u1[b0], u1[b0] = u;
        }
        if (!on_tile) continue;
        /* vertex b lies between the lines b - off - 1 (weight f) and b - off */
        unsigned char *out = lit + (size_t)a * w.along;
        const double *ahead = h + wrap(a + 1, m) * w.along, *behind = h + wrap(a - 1, m) * w.along;
        for (size_t b = 0; b < m; b++) {
            size_t l1 = b >= off ? b - off : b + m - off, l0 = l1 ? l1 - 1 : m - 1;
            size_t up = b + 1 < m ? b + 1 : 0, down = b ? b - 1 : m - 1;
            /* the slope toward the sun, central differences: rising as fast as the rays fall, it faces away */
            double rise = w.sa * (ahead[b * w.across] - behind[b * w.across]) +
                          w.sb * (col[up * w.across] - col[down * w.across]);
            int on = f * gap[l0] + (1 - f) * gap[l1] > 0 && rise < w.steep;
            out[b * w.across] = (unsigned char)on;
            dark += !on;
        }
    }
    free(best);
    if (shadowed) *shadowed = dark;
    return CT_OK;
}

ct_status ct_shadow_vertices(double *const f[3], size_t m, double spacing, const ct_refraction *light,
                             unsigned char **lit)
{
    *lit = NULL;
    double steepest = 0, mm = (double)m * (double)m;
    for (size_t v = 0; v < (size_t)mm; v++) steepest = fmax(steepest, ct_slope_toward(light, f[1][v], f[2][v]));
    if (!(steepest * light->cot_e >= 1)) return CT_OK;
    if (!(*lit = malloc((size_t)mm))) return ct_fail(CT_ENOMEM, "shadows of %zu x %zu heights: out of memory", m, m);
    ct_status st = ct_shadow_mask(f[0], m, spacing, light, *lit, NULL);
    if (st != CT_OK) free(*lit), *lit = NULL;
    return st;
}
