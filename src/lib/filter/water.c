/*
 * water.c -- the water's small-angle scattering, a per-depth filter
 * (filter.h), and the named waters.
 *
 * Light going down scatters at a Poisson rate b_f = b (1 - B) per meter of
 * path (the forward part: back-scattered light leaves the downward beam),
 * each event turning it by a small angle theta drawn from the phase
 * function's forward lobe; an event at depth s moves where the light
 * crosses depth z by (z - s) theta, whatever its position, so the slice
 * with scattering is the slice without it convolved with the law of the
 * summed displacements (Wells 1973; Mobley 1994, "Light and Water",
 * s. 5.x). That law is compound Poisson: lambda = b_f z / cos(theta_w)
 * events on the path, each displacing by u theta, u uniform on the path
 * still to go. Its transform is M = exp(lambda (K - 1)) with K the
 * transform of one event's displacement law; taking K as that law's
 * pixel-area weights on the periodic grid (>= 0, sum 1) makes M's kernel
 * e^-lambda sum lambda^k K^(*k) / k! >= 0 with the mean exactly kept,
 * where sampling the continuous M at the DFT bins would ring below 0 (the
 * law's forward peak is singular).
 *
 * One event's law: with F(psi) the share of forward scattering within
 * psi of the beam, the displacement's size over the path length to go,
 * rho = |D| / (path), has the distribution G(rho) = int_0^1 F(rho / t) dt
 * = rho (I(rho) + 2 / pi), I(rho) = int_rho^(pi/2) F(psi) / psi^2 dpsi, on
 * rho <= pi / 2 (the forward hemisphere; small-angle geometry). An
 * oblique beam (refracted angle theta_w) goes z / cos(theta_w) to depth z,
 * and a displacement across it reaches the horizontal plane stretched by
 * 1 / cos(theta_w) along the sun's azimuth: the law is an ellipse, z /
 * cos^2 along and z / cos across per unit rho.
 *
 * On the grid: the kernel's mass within NEAR_PIXELS of its centre is laid
 * by rings of rho (RING_STEP pixels wide, points RING_STEP apart along
 * them, each ring's exact mass G(outer) - G(inner) shared among them);
 * beyond, each pixel gets the density at its centre (the law is smooth
 * there), a wide kernel's far part on a grid COARSE times coarser spread
 * back by linear interpolation. Pixels wrap around the periodic tile; the
 * mass beyond a tile's width from the centre (deep under a small tile) is
 * laid uniformly, which is what the wrapped ring of a radius larger than
 * the tile nearly is.
 *
 * Phase function: Fournier and Forand 1994 (SPIE 2258, 194), in the form
 * and with the backscatter fraction of Mobley, Sundman and Boss 2002
 * (Appl. Opt. 41, 1035): for particles of relative index n and Junge
 * slope mu, nu = (3 - mu) / 2, delta = 4 sin^2(psi / 2) / (3 (n - 1)^2),
 * the share scattered within psi is
 *   F(psi) = [1 - delta^(nu+1) - (1 - delta^nu) sin^2(psi/2)] / ((1 - delta) delta^nu)
 *          + (1 - d180^nu) / (8 (d180 - 1) d180^nu) cos(psi) sin^2(psi),
 * d180 = delta(180 deg), and B = 1 - F(90 deg). n = 1.10 and mu = 3.5835
 * give B = 0.0183, Petzold's average particle phase function.
 */
#include "filter/filter.h"
#include "screen/light.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TABLE_POINTS 4096   /* of I(rho), log-spaced */
#define RHO_MIN 1e-12       /* below it G is 0 (the table's first point) */
#define NEAR_PIXELS 6.0     /* the ring-laid centre's radius [pixels] */
#define RING_STEP 0.1       /* rings' widest [pixels] */
#define RING_GROWTH 0.03    /* a ring's width over its radius, below that:
                               the law is steepest at the centre */
#define HANDOVER 3.0        /* [pixels] inside NEAR_PIXELS over which the
                               rings hand the law over to the density */
#define FAR_STEP 0.25       /* the far density's table step [pixels] */
#define HALF_PI (CT_PI / 2)

/* ---------------------------------------------------- Fournier-Forand */

struct ff {
    double nu, scale;  /* nu, 4 / (3 (n - 1)^2) */
    double tail;       /* (1 - d180^nu) / (8 (d180 - 1) d180^nu) */
};

static struct ff ff_make(double n, double mu)
{
    struct ff f = {.nu = (3 - mu) / 2, .scale = 4 / (3 * (n - 1) * (n - 1))};
    double d180 = f.scale;
    f.tail = (1 - pow(d180, f.nu)) / (8 * (d180 - 1) * pow(d180, f.nu));
    return f;
}

/* F(psi), written so that it stays accurate as psi -> 0 (delta^-nu -> 0). */
static double ff_share(const struct ff *f, double psi)
{
    double s2 = sin(psi / 2) * sin(psi / 2), delta = f->scale * s2;
    double main = (pow(delta, -f->nu) * (1 - s2) - delta + s2) / (1 - delta);
    return main + f->tail * cos(psi) * sin(psi) * sin(psi);
}

double ct_ff_share(double n, double mu, double psi)
{
    struct ff f = ff_make(n, mu);
    return ff_share(&f, psi);
}

double ct_ff_backscatter(double n, double mu) { return 1 - ct_ff_share(n, mu, HALF_PI); }

/* B rises with mu on 3 < mu <= 5 at any n near 1.1. */
#define MU_LOW 3.0001
#define MU_HIGH 5.0

ct_status ct_ff_slope(double n, double backscatter, double *mu)
{
    double lo = MU_LOW, hi = MU_HIGH;
    double b_lo = ct_ff_backscatter(n, lo), b_hi = ct_ff_backscatter(n, hi);
    if (!(backscatter >= b_lo && backscatter <= b_hi))
        CT_FAIL(CT_EINVAL, "backscatter fraction %g: Fournier-Forand with particles of index %g reaches %.4g .. %.4g",
                backscatter, n, b_lo, b_hi);
    for (int k = 0; k < 100; k++) {
        double mid = (lo + hi) / 2;
        if (ct_ff_backscatter(n, mid) < backscatter) lo = mid;
        else hi = mid;
    }
    *mu = (lo + hi) / 2;
    return CT_OK;
}

/* ------------------------------------------------------ one event's law */

/* Shared by every thread: the law G(rho) of one event's displacement over
 * the path to go, tabulated in log rho, and the grid. */
typedef struct water {
    size_t n;
    ct_precision precision;
    double pixel;        /* dx [m] */
    double forward;      /* b_f [1/m] */
    double cos_w;        /* cos(theta_w), the refracted sun's angle from the vertical */
    double toward[2];    /* the azimuth's unit vector */
    struct ff ff;
    double backscatter;
    double log_min, log_step;
    double *g, *dg;      /* G and dG/drho at the table's points */
} water;

/* The forward-normalized share within psi. */
static double forward_share(const water *w, double psi)
{
    return psi >= HALF_PI ? 1 : fmax(0, ff_share(&w->ff, psi)) / (1 - w->backscatter);
}

/* I(rho) by the trapezoid rule in log psi, from pi/2 down: G = rho (I +
 * 2/pi) and G' = I + 2/pi - F(rho) / rho at each point. */
static void tabulate(water *w)
{
    w->log_min = log(RHO_MIN);
    w->log_step = (log(HALF_PI) - w->log_min) / (TABLE_POINTS - 1);
    double integral = 0, before = 0;
    for (long k = TABLE_POINTS - 1; k >= 0; k--) {
        double rho = exp(w->log_min + (double)k * w->log_step), f = forward_share(w, rho);
        double here = f / rho;  /* F / psi^2 times dpsi / dlog psi = psi */
        if (k < TABLE_POINTS - 1) integral += 0.5 * (here + before) * w->log_step;
        before = here;
        w->g[k] = fmin(1, rho * (integral + 2 / CT_PI));
        w->dg[k] = fmax(0, integral + 2 / CT_PI - f / rho);
    }
    w->g[TABLE_POINTS - 1] = 1;
}

/* A table of the law at rho, linear in log rho between its points; below
 * RHO_MIN and past pi / 2 the values it has there (G: 0 and 1; G': its
 * first point and 0). */
static double lookup(const water *w, const double *table, double rho, double below, double past)
{
    if (rho <= RHO_MIN) return below;
    if (rho >= HALF_PI) return past;
    double at = (log(rho) - w->log_min) / w->log_step;
    size_t k = (size_t)at;
    if (k >= TABLE_POINTS - 1) return table[TABLE_POINTS - 1];
    double t = at - (double)k;
    return table[k] + t * (table[k + 1] - table[k]);
}

/* ------------------------------------------------------- the kernel */

/* The law at depth z on the grid: pixels per unit rho along the azimuth
 * and across it, and the quadratic form rho^2 = a x^2 + 2 c x y + e y^2
 * of a pixel offset (x, y). */
typedef struct {
    double along, across;
    double a, c, e;
} ellipse;

static ellipse ellipse_at(const water *w, double z)
{
    double path = z / w->cos_w;
    ellipse l = {.along = path / w->cos_w / w->pixel, .across = path / w->pixel};
    double ux = w->toward[0], uy = w->toward[1], ia = 1 / (l.along * l.along), ic = 1 / (l.across * l.across);
    l.a = ux * ux * ia + uy * uy * ic;
    l.c = ux * uy * (ia - ic);
    l.e = uy * uy * ia + ux * ux * ic;
    return l;
}

static long wrap(long i, long n) { return ((i % n) + n) % n; }

#define ADD_AT(REAL, real, n, x, y, m) ((REAL *)(real))[(size_t)wrap(y, n) * (size_t)(n) + (size_t)wrap(x, n)] += (REAL)(m)

/* The rings' share of the law at r = rho x along [pixels]: 1 to
 * NEAR_PIXELS - HANDOVER, then a smooth step down to 0 at NEAR_PIXELS,
 * where the density (far_run) takes the rest: no edge between the two that
 * a pixel straddles (a hard edge at 6 pixels left K 1e-3 off at the
 * Nyquist against the law's own pixel masses). all: the whole law is
 * within the rings (no density part). */
CT_INLINE double ring_share(double r, int all)
{
    double u = fmin(1, fmax(0, (r - (NEAR_PIXELS - HANDOVER)) / HANDOVER));
    return all ? 1 : 1 - u * u * (3 - 2 * u);
}

/* A ring's ellipse (its points mid x (along cos phi, across sin phi),
 * turned to the sun's azimuth u, phi uniform: the displacement's direction
 * in the path's frame) cut where it crosses the pixels' edges: the arcs
 * between the crossings, each lying in one pixel, as that pixel's share
 * of the ring's mass, dphi / 2 pi -- exact, where points along the ring
 * gave each pixel a whole number of them (1e-3 of the mean off at a
 * caustic's peaks). x(phi) = A cos phi + B sin phi crosses x = k + 1/2 at
 * phi = atan2(B, A) +- acos((k + 1/2) / hypot(A, B)). Returns the arcs
 * (at most RING_ARCS), their pixels and shares. */
#define RING_ARCS (8 * ((long)NEAR_PIXELS + 2) + 8)

static int by_angle(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static size_t ring_arcs(double mid, const ellipse *l, double ux, double uy, long *px, long *py, double *share)
{
    double ax = mid * l->along * ux, bx = -mid * l->across * uy, ay = mid * l->along * uy, by = mid * l->across * ux;
    double cuts[RING_ARCS + 1];
    size_t count = 0;
    const double axis[2][2] = {{ax, bx}, {ay, by}};
    for (int d = 0; d < 2; d++) {
        double r = hypot(axis[d][0], axis[d][1]), alpha = atan2(axis[d][1], axis[d][0]);
        for (long k = (long)floor(-r - 0.5); k <= (long)ceil(r - 0.5) && count + 2 <= RING_ARCS; k++) {
            double c = ((double)k + 0.5) / r;
            if (!(c > -1 && c < 1)) continue;
            double w = acos(c);
            cuts[count++] = fmod(alpha + w + 2 * CT_TWO_PI, CT_TWO_PI);
            cuts[count++] = fmod(alpha - w + 2 * CT_TWO_PI, CT_TWO_PI);
        }
    }
    if (count == 0) cuts[count++] = 0;
    qsort(cuts, count, sizeof *cuts, by_angle);
    cuts[count] = cuts[0] + CT_TWO_PI;
    for (size_t i = 0; i < count; i++) {
        double phi = 0.5 * (cuts[i] + cuts[i + 1]), c = cos(phi), s = sin(phi);
        px[i] = (long)floor(ax * c + bx * s + 0.5), py[i] = (long)floor(ay * c + by * s + 0.5);
        share[i] = (cuts[i + 1] - cuts[i]) / CT_TWO_PI;
    }
    return count;
}

/* The centre, by rings of rho out to rho0, each its share of the law. */
#define LAY_RINGS(REAL)                                                                              \
    do {                                                                                             \
        int all = rho0 >= HALF_PI;                                                                   \
        double inner = fmin(rho0, 0.5 / l->along), g_in = lookup(w, w->g, inner, 0, 1);            \
        ADD_AT(REAL, real, n, 0, 0, g_in); /* within half a pixel: the centre's */                 \
        while (inner < rho0) {                                                                       \
            double px_in = inner * l->along, width = fmin(RING_STEP, RING_GROWTH * px_in) / l->along;   \
            double outer = fmin(rho0, inner + width), g_out = lookup(w, w->g, outer, 0, 1);          \
            double m = (g_out - g_in) * ring_share(0.5 * (inner + outer) * l->along, all);          \
            long px[RING_ARCS], py[RING_ARCS];                                                       \
            double share[RING_ARCS];                                                                 \
            size_t arcs = ring_arcs(0.5 * (inner + outer), l, ux, uy, px, py, share);                \
            for (size_t j = 0; j < arcs; j++) ADD_AT(REAL, real, n, px[j], py[j], m * share[j]);     \
            inner = outer, g_in = g_out;                                                             \
        }                                                                                            \
    } while (0)

/* Beyond rho0 each pixel gets the density at its centre: per pixel, the
 * law's density in rho, G'(rho) / (2 pi rho), over the ellipse's area
 * along x across. far[] is G' at steps of FAR_STEP / along in rho.
 *
 * A wide kernel's far part is smooth, so it is laid on a grid COARSE times
 * coarser and interpolated back: the density is split by a smooth step in
 * r = rho x along (pixels) into a part near the centre, laid on the
 * pixels (below TAPER_END), and the rest, laid on the coarse grid and
 * spread by linear interpolation, which keeps its sum and its sign. */
#define COARSE 4
#define TAPER_START 8.0   /* [pixels along the azimuth] */
#define TAPER_END 32.0

enum far_part { FAR_ALL, FAR_NEAR, FAR_REST };

struct far_law {
    const double *far;
    const double *p0, *p1, *p2; /* the part's density and its first and second
                              derivatives in rho, at far's steps (part_tables) */
    double scale;          /* table steps per unit rho */
    double along;          /* pixels per unit rho along the azimuth (the taper's unit) */
    double inner2, edge2;  /* where the rings begin to hand over, and (pi/2),
                              squared: the far part lies between */
    double jac;            /* a cell's mass per unit density in rho: 1 / (2 pi along across), x COARSE^2 */
    enum far_part part;
};

/* The part's density at rho, in cells: the law's G' / rho (jac to a
 * cell's mass) times the part's share of it there (the smooth step). */
CT_INLINE double part_density(const struct far_law *f, double rho, double t0, double width)
{
    double at = rho * f->scale;
    int k = (int)at;
    double t = at - (double)k, d = (f->far[k] + t * (f->far[k + 1] - f->far[k])) * f->jac / rho;
    d *= 1 - ring_share(rho * f->along, 0);  /* what the rings leave */
    double u = fmin(1, fmax(0, (rho - t0) / width)), step = u * u * (3 - 2 * u);  /* 0 near, 1 past */
    double near = f->part == FAR_NEAR, rest = f->part == FAR_REST, all = f->part == FAR_ALL;
    return d * (all + near * (1 - step) + rest * step);
}

/* The masses of cells x0 .. x0 + count - 1 of row fy into out, from the
 * ellipse's quadratic form r2 = a x^2 + 2 c x y + e y^2: each the
 * density's mean over its cell to second order, P + (P_xx + P_yy) / 24
 * (the midpoint alone is 2e-3 off a cell's mass at 6 pixels from the
 * centre, where the density falls as rho^-1.6), the Laplacian from P's
 * first and second derivatives in rho (tabulated by part_tables: differences over one step)
 * and rho's own: |grad rho|^2 P'' + (a + e - |grad rho|^2) / rho P'. A
 * loop without branches, reductions or stores but to out (the kernel's
 * sum is its transform's first bin). */
CT_HOT static void far_run(const struct far_law *f, const ellipse *l, double fy, long x0, size_t count,
                           double *restrict out)
{
    const double *restrict p0 = f->p0, *restrict p1 = f->p1, *restrict p2 = f->p2;
    const double inner2 = f->inner2, edge2 = f->edge2, first = (double)x0, scale = f->scale;
    const double low = inner2 > 0 ? inner2 : edge2 * 1e-30, high = edge2 * (1 - 1e-12);
    const double a = l->a, c = l->c, e = l->e, cy = 2 * c * fy, ey = e * fy * fy;
    for (size_t i = 0; i < count; i++) {
        double fx = first + (double)i, r2 = (a * fx + cy) * fx + ey;
        double keep = (double)((r2 > inner2) & (r2 < edge2));
        double rho = sqrt(fmin(fmax(r2, low), high)), at = rho * scale;
        int k = (int)at;
        double t = at - (double)k;
        double d0 = p0[k] + t * (p0[k + 1] - p0[k]), d1 = p1[k] + t * (p1[k + 1] - p1[k]),
               d2 = p2[k] + t * (p2[k + 1] - p2[k]);
        double gx = (a * fx + c * fy) / rho, gy = (c * fx + e * fy) / rho, g2 = gx * gx + gy * gy;
        out[i] = keep * fmax(0, d0 + (d2 * g2 + d1 * (a + e - g2) / rho) / 24);
    }
}

/* The part's density and its derivatives at the table's steps, for
 * far_run (differences over one step; the first and last steps one-sided
 * from their neighbours'). */
static void part_tables(struct far_law *f, double *p0, double *p1, double *p2, size_t count)
{
    const double h = 1 / f->scale, t0 = TAPER_START / f->along, width = (TAPER_END - TAPER_START) / f->along;
    for (size_t k = 0; k < count; k++)  /* the table's last step is 0 (the law's end), as far[]'s */
        p0[k] = k && k + 1 < count ? part_density(f, (double)k * h, t0, width) : 0;
    for (size_t k = 1; k + 1 < count; k++) {
        p1[k] = (p0[k + 1] - p0[k - 1]) / (2 * h);
        p2[k] = (p0[k + 1] - 2 * p0[k] + p0[k - 1]) / (h * h);
    }
    p1[0] = p1[1], p2[0] = p2[1], p1[count - 1] = p1[count - 2], p2[count - 1] = p2[count - 2];
    f->p0 = p0, f->p1 = p1, f->p2 = p2;
}

/* Adds a run of masses to a row from column c on (no wrap within the
 * run), and to its mirror row from column mc down. */
#define ADD_RUN(REAL)                                                                                \
    do {                                                                                             \
        REAL *restrict dst = (REAL *)real + row_at + (size_t)c, *restrict mir = (REAL *)real + mirror_at; \
        for (size_t i = 0; i < run; i++) dst[i] += (REAL)vals[i];                                     \
        for (size_t i = 0; i < run; i++) mir[(size_t)mc - i] += (REAL)vals[i];                        \
    } while (0)

/* The far part on a periodic grid of n x n cells (the pixels, or the
 * coarse grid), rows 0 .. reach (the centre's mirror gets the same: the
 * law is centrally symmetric), only the x of each row that the ellipse l
 * (in the grid's cells) reaches, in runs that wrap neither in the row nor
 * in its mirror. */
static void lay_far(long n, ct_precision precision, const ellipse *l, const struct far_law *f, long reach,
                    double *vals, void *real)
{
    for (long y = 0; y <= reach; y++) {
        double fy = (double)y, disc = l->c * l->c * fy * fy - l->a * (l->e * fy * fy - f->edge2);
        if (disc <= 0) continue;
        double mid = -l->c * fy / l->a, half = sqrt(disc) / l->a;
        long x0 = (long)fmax((double)-reach, ceil(mid - half)), x1 = (long)fmin((double)reach, floor(mid + half));
        if (y == 0 && x0 < 1) x0 = 1;
        size_t row_at = (size_t)wrap(y, n) * (size_t)n, mirror_at = (size_t)wrap(-y, n) * (size_t)n;
        for (long x = x0; x <= x1;) {
            long c = wrap(x, n), mc = wrap(-x, n);
            /* to the row's end, and to the mirror's start */
            size_t run = (size_t)(x1 - x + 1);
            if ((size_t)(n - c) < run) run = (size_t)(n - c);
            if ((size_t)mc + 1 < run) run = (size_t)mc + 1;
            far_run(f, l, fy, x, run, vals);
            if (precision == CT_DOUBLE) ADD_RUN(double);
            else ADD_RUN(float);
            x += (long)run;
        }
    }
}

/* One thread's buffers: the far density's table at FAR_STEP pixels, a
 * run of a row's masses, and the coarse grid with its rows spread along
 * x ((N / COARSE)^2 and N / COARSE x N; NULL where N is not a multiple of
 * COARSE or small: every pixel is then laid). */
typedef struct water_scratch {
    double *far;
    size_t far_count;
    double *tables;  /* the part's density and derivatives: 3 x far_count */
    double *vals;
    double *coarse, *spread;
} water_scratch;

/* Adds the coarse grid (cells at every COARSE-th pixel, holding masses of
 * COARSE^2 pixels) to the kernel by linear interpolation, x then y: pixel
 * C i + j takes (1 - j/C) of cell i and j/C of cell i + 1. */
#define SPREAD_ROWS(REAL)                                                                             \
    do {                                                                                              \
        REAL *k_ = real;                                                                              \
        for (size_t i = 0; i < m; i++) {                                                              \
            const double *lo = s->spread + i * n, *hi = s->spread + ((i + 1) % m) * n;                \
            for (size_t j = 0; j < COARSE; j++) {                                                     \
                double u = (double)j / COARSE, v = 1 - u;                                             \
                REAL *dst = k_ + (i * COARSE + j) * n;                                                \
                for (size_t x = 0; x < n; x++) dst[x] += (REAL)((v * lo[x] + u * hi[x]) * area);       \
            }                                                                                         \
        }                                                                                             \
    } while (0)

CT_HOT static void spread_coarse(const water *w, water_scratch *s, void *real)
{
    size_t n = w->n, m = n / COARSE;
    const double area = 1.0 / (COARSE * COARSE);
    for (size_t i = 0; i < m; i++) {
        const double *row = s->coarse + i * m;
        double *out = s->spread + i * n;
        for (size_t c = 0; c < m; c++)
            for (size_t j = 0; j < COARSE; j++) {
                double u = (double)j / COARSE;
                out[c * COARSE + j] = (1 - u) * row[c] + u * row[(c + 1) % m];
            }
    }
    if (w->precision == CT_DOUBLE) SPREAD_ROWS(double);
    else SPREAD_ROWS(float);
}

/* The kernel at depth z into the transform's real array (what lies
 * beyond the box is left out: its share is laid uniformly by the gain). */
static void fill_kernel(const water *w, water_scratch *s, const struct ct_filter_transform *t, double z)
{
    long n = (long)w->n;
    size_t bytes = w->n * w->n * (w->precision == CT_DOUBLE ? sizeof(double) : sizeof(float));
    void *real = t->real;
    memset(real, 0, bytes);
    ellipse el = ellipse_at(w, z);
    const ellipse *l = &el;
    double ux = w->toward[0], uy = w->toward[1];
    double rho0 = fmin(HALF_PI, NEAR_PIXELS / l->along);
    if (w->precision == CT_DOUBLE) LAY_RINGS(double);
    else LAY_RINGS(float);
    if (rho0 >= HALF_PI) return;
    long reach = (long)fmin((double)n, ceil(HALF_PI * l->along));
    size_t count = (size_t)(HALF_PI * l->along / FAR_STEP) + 2;
    if (count > s->far_count) count = s->far_count;  /* rho beyond the table's end is outside the box */
    for (size_t k = 0; k < count; k++) s->far[k] = lookup(w, w->dg, (double)k * FAR_STEP / l->along, w->dg[0], 0);
    s->far[count - 1] = 0;
    double handover = (NEAR_PIXELS - HANDOVER) / l->along;
    struct far_law f = {.far = s->far, .scale = l->along / FAR_STEP, .along = l->along, .inner2 = handover * handover,
                        .edge2 = HALF_PI * HALF_PI, .jac = 1 / (2 * CT_PI * l->along * l->across), .part = FAR_ALL};
    double *p0 = s->tables, *p1 = p0 + count, *p2 = p1 + count;
    if (!s->coarse || reach <= 2 * (long)TAPER_END) {
        part_tables(&f, p0, p1, p2, count);
        lay_far(n, w->precision, l, &f, reach, s->vals, real);
        return;
    }
    f.part = FAR_NEAR;  /* the near part reaches TAPER_END along; across is shorter */
    part_tables(&f, p0, p1, p2, count);
    lay_far(n, w->precision, l, &f, (long)TAPER_END + 1, s->vals, real);
    /* the rest on the coarse grid: the same law in cells of COARSE pixels */
    long m = n / COARSE;
    ellipse coarse = *l;
    coarse.a *= COARSE * COARSE, coarse.c *= COARSE * COARSE, coarse.e *= COARSE * COARSE;
    f.part = FAR_REST, f.jac *= COARSE * COARSE;
    part_tables(&f, p0, p1, p2, count);
    memset(s->coarse, 0, (size_t)(m * m) * sizeof *s->coarse);
    lay_far(m, CT_DOUBLE, &coarse, &f, (reach + COARSE - 1) / COARSE, s->vals, s->coarse);
    spread_coarse(w, s, real);
}

/* M = exp(lambda (K - 1)) over the r2c half spectrum, times 1 / N^2 (or,
 * multiplying, into another gain). K's first bin is the mass laid: the
 * rest of 1, beyond the box, is uniform (it adds to the mean only), and
 * should the far part's midpoint sums exceed 1 the kernel is scaled to 1. */
static void double_gain(const double *restrict in, size_t nn, size_t nb, double lambda, int multiply,
                        double *restrict out)
{
    double laid = in[0], norm = laid > 1 ? 1 / laid : 1, inv = 1.0 / (double)nn;
    if (multiply)
        for (size_t b = 1; b < nb; b++) out[b] *= exp(lambda * (in[2 * b] * norm - 1));
    else
        for (size_t b = 1; b < nb; b++) out[b] = exp(lambda * (in[2 * b] * norm - 1)) * inv;
    out[0] = inv;
}

/* e^x for x <= 0, eight floats at a time (GCC's vector extensions: the
 * loop over bins is SIMD whatever the compiler's vectorizer makes of a
 * call): x = n ln 2 + r with n the nearest integer to x / ln 2 (by the
 * 1.5 x 2^23 rounding trick) and |r| <= ln 2 / 2 (ln 2 in two parts, Cody
 * and Waite), e^r by its Taylor polynomial to r^7 (the first term left
 * out, r^8 / 8!, is below 5e-9 of it), times 2^n built in the exponent's
 * bits. x is clamped to -87 (e^-87 = 1.6e-38, float's smallest normal
 * magnitude is 1.2e-38): M there is 0 to float's precision anyway.
 * Within 2 ulp of expf (tests/test_scattering.c). */
typedef float v8f __attribute__((vector_size(32)));
typedef int32_t v8i __attribute__((vector_size(32)));

CT_INLINE void exp_nonpositive8(v8f *arg)
{
    const v8f lowest = {-87, -87, -87, -87, -87, -87, -87, -87};
    v8i low = *arg < lowest;  /* all ones where below */
    v8f x = (v8f)(((v8i)lowest & low) | ((v8i)*arg & ~low));
    v8f round = x * 1.44269504088896341f + 12582912.0f;
    v8f n = round - 12582912.0f;
    v8f r = (x - n * 0.693145751953125f) - n * 1.42860682030941723e-6f;
    v8f p = 1.0f / 5040 + r * (1.0f / 40320);
    p = 1.0f / 720 + r * p;
    p = 1.0f / 120 + r * p;
    p = 1.0f / 24 + r * p;
    p = 1.0f / 6 + r * p;
    p = 0.5f + r * p;
    p = 1.0f + r * p;
    p = 1.0f + r * p;
    v8i bits = (__builtin_convertvector(n, v8i) + 127) << 23;
    *arg = p * (v8f)bits;
}

/* The float gain: K's real parts gathered eight at a time, M = e^(lambda
 * (K - 1)) by exp_nonpositive8, the tail of fewer than eight by expf. */
CT_HOT static void float_gain(const float *restrict in, size_t nn, size_t nb, double lambda, int multiply,
                              float *restrict out)
{
    double laid = (double)in[0], norm = laid > 1 ? 1 / laid : 1;
    float l = (float)lambda, k_scale = (float)norm, inv = (float)(1.0 / (double)nn);
    size_t b = 1;
    for (; b + 8 <= nb; b += 8) {
        v8f k, m, prior;
        for (int i = 0; i < 8; i++) k[i] = in[2 * (b + (size_t)i)];
        m = l * (k * k_scale - 1.0f);
        exp_nonpositive8(&m);
        if (multiply) memcpy(&prior, out + b, sizeof prior), m *= prior;
        else m *= inv;
        memcpy(out + b, &m, sizeof m);
    }
    for (; b < nb; b++) {
        float m = expf(l * (in[2 * b] * k_scale - 1.0f));
        out[b] = multiply ? out[b] * m : m * inv;
    }
    out[0] = inv;
}

/* Double slices take libm's exp a bin. */
static void gain_of_kernel(const void *spec, ct_precision precision, size_t nn, size_t nb, double lambda, int multiply,
                           void *gain)
{
    if (precision == CT_DOUBLE) double_gain(spec, nn, nb, lambda, multiply, gain);
    else float_gain(spec, nn, nb, lambda, multiply, gain);
}

static void water_gain(const void *self, void *scratch, const struct ct_filter_transform *t, double z, int multiply,
                       void *gain_out)
{
    const water *w = self;
    size_t nn = w->n * w->n, nb = w->n * (w->n / 2 + 1);
    fill_kernel(w, scratch, t, z);
    if (w->precision == CT_DOUBLE) fftw_execute_dft_r2c((void *)t->fwd, t->real, t->spec);
    else fftwf_execute_dft_r2c((void *)t->fwd, t->real, t->spec);
    gain_of_kernel(t->spec, w->precision, nn, nb, w->forward * z / w->cos_w, multiply, gain_out);
}

static int water_identity(const void *self, double z)
{
    const water *w = self;
    return !(z > 0) || !(w->forward > 0);
}

static void water_scratch_destroy(void *scratch)
{
    water_scratch *s = scratch;
    if (s) free(s->far), free(s->tables), free(s->vals), free(s->coarse), free(s->spread);
    free(s);
}

static ct_status water_scratch_create(const void *self, void **out)
{
    const water *w = self;
    *out = NULL;
    water_scratch *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "water: out of memory");
    /* the far table reaches the box's corner, sqrt(2) (N + COARSE) pixels, stretched
     * by up to 1 / cos(theta_w) across */
    s->far_count = (size_t)(M_SQRT2 * (double)(w->n + COARSE) / (w->cos_w * FAR_STEP)) + 3;
    s->far = malloc(s->far_count * sizeof *s->far);
    s->tables = malloc(3 * s->far_count * sizeof *s->tables);
    s->vals = malloc(w->n * sizeof *s->vals);
    int coarse = w->n % COARSE == 0 && w->n >= 8 * (size_t)TAPER_END;
    if (coarse) {
        size_t m = w->n / COARSE;
        s->coarse = malloc(m * m * sizeof *s->coarse);
        s->spread = malloc(m * w->n * sizeof *s->spread);
    }
    if (!s->far || !s->tables || !s->vals || (coarse && (!s->coarse || !s->spread))) {
        water_scratch_destroy(s);
        CT_FAIL(CT_ENOMEM, "water: out of memory");
    }
    return *out = s, CT_OK;
}

static void water_destroy(void *self)
{
    water *w = self;
    if (w) free(w->g);
    free(w);
}

static const struct ct_filter water_filter = {
    .name = "water",
    .scratch_create = water_scratch_create,
    .scratch_destroy = water_scratch_destroy,
    .identity = water_identity,
    .gain = water_gain,
    .destroy = water_destroy,
};

ct_status ct_filters_add_water(ct_filters *st, double tile, const ct_refraction *light, const ct_water *wat)
{
    CT_TRY(ct_check_water(wat));
    double backscatter = ct_water_backscatter_fraction(wat), mu;
    CT_TRY(ct_ff_slope(CT_WATER_PARTICLE_INDEX, backscatter, &mu));
    water *w = calloc(1, sizeof *w);
    if (!w || !(w->g = malloc(2 * TABLE_POINTS * sizeof *w->g))) {
        free(w);
        CT_FAIL(CT_ENOMEM, "water: out of memory");
    }
    w->dg = w->g + TABLE_POINTS;
    w->n = ct_filters_size(st);
    w->precision = ct_filters_precision(st);
    w->pixel = tile / (double)w->n;
    w->backscatter = backscatter;
    w->forward = wat->scattering * (1 - backscatter);
    double sin_w = light->sin_i / light->ior;
    w->cos_w = sqrt(1 - sin_w * sin_w);
    w->toward[0] = light->toward[0], w->toward[1] = light->toward[1];
    if (!(w->toward[0] != 0 || w->toward[1] != 0)) w->toward[0] = 1;  /* overhead: any axis */
    w->ff = ff_make(CT_WATER_PARTICLE_INDEX, mu);
    tabulate(w);
    return ct_filters_add(st, &water_filter, w);
}

/* ------------------------------------------------------ named waters */

/* Petzold 1972 (SIO Ref. 72-78; tabulated in Mobley 1994, Table 3.10),
 * measured in a broad band near 514 nm: total absorption a and scattering
 * b [1/m]. Here b is taken as the particles' at 550 nm and a less pure
 * water's own (Pope and Fry 1997: 0.0565 /m at 550 nm) as the excess; the
 * phase function is the average particle one (B = 0.0183) for all three. */
#define PURE_WATER_ABSORPTION_550 0.0565
static const struct {
    const char *name;
    double a, b;
} presets[] = {
    {"none", 0, 0},
    {"clear", 0.114, 0.037},    /* clear ocean, Bahamas */
    {"coastal", 0.179, 0.219},  /* coastal ocean */
    {"turbid", 0.366, 1.824},   /* turbid harbour, San Diego */
};
#define PRESET_COUNT (sizeof presets / sizeof *presets)

ct_status ct_water_preset(const char *name, ct_water *out)
{
    for (size_t i = 0; name && i < PRESET_COUNT; i++)
        if (!strcmp(name, presets[i].name)) {
            double excess = presets[i].a - PURE_WATER_ABSORPTION_550;
            *out = (ct_water){.scattering = presets[i].b, .absorption = presets[i].b > 0 ? fmax(0, excess) : 0,
                              .backscatter = presets[i].b > 0 ? CT_WATER_BACKSCATTER : 0};
            return CT_OK;
        }
    CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WATER, "water '%s': accepted %s", name ? name : "", ct_water_names());
}

const char *ct_water_names(void) { return "none clear coastal turbid"; }

ct_status ct_water_case1(double chlorophyll, ct_water *out)
{
    if (!(chlorophyll >= CT_CHLOROPHYLL_MIN && chlorophyll <= CT_CHLOROPHYLL_MAX))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_CHLOROPHYLL, "chlorophyll %g mg/m^3: accepted %g .. %g", chlorophyll,
                      CT_CHLOROPHYLL_MIN, CT_CHLOROPHYLL_MAX);
    *out = (ct_water){.scattering = 0.30 * pow(chlorophyll, 0.62),
                      .backscatter = 0.002 + 0.02 * (0.5 - 0.25 * log10(chlorophyll)),
                      .chlorophyll = chlorophyll};
    return CT_OK;
}

ct_status ct_check_water(const ct_water *w)
{
    if (!(w->scattering >= 0) || !isfinite(w->scattering))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WATER_SCATTERING, "water scattering %g /m: accepted >= 0", w->scattering);
    if (!(w->absorption >= 0) || !isfinite(w->absorption))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WATER_ABSORPTION, "water absorption %g /m: accepted >= 0", w->absorption);
    if (!(w->backscatter >= 0 && w->backscatter < 0.5))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_BACKSCATTER, "backscatter fraction %g: accepted (0, 0.5)", w->backscatter);
    if (w->chlorophyll != 0 && !(w->chlorophyll >= CT_CHLOROPHYLL_MIN && w->chlorophyll <= CT_CHLOROPHYLL_MAX))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_CHLOROPHYLL, "chlorophyll %g mg/m^3: accepted 0 (none) or %g .. %g",
                      w->chlorophyll, CT_CHLOROPHYLL_MIN, CT_CHLOROPHYLL_MAX);
    if (w->backscatter > 0) {
        double mu;
        if (ct_ff_slope(CT_WATER_PARTICLE_INDEX, w->backscatter, &mu) != CT_OK)
            CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_BACKSCATTER, "%s", ct_last_error());
    }
    return CT_OK;
}

double ct_water_backscatter_fraction(const ct_water *w)
{
    return w->backscatter > 0 ? w->backscatter : CT_WATER_BACKSCATTER;
}

double ct_water_scattering_at(const ct_water *w, double wavelength_nm)
{
    return w->scattering * pow(550.0 / wavelength_nm, CT_WATER_SCATTERING_SLOPE);
}

/* Pure sea water's own scattering at 550 nm [1/m] and its spectral slope
 * (Morel 1974), half of it backward. */
#define SEA_WATER_SCATTERING_550 0.0019
#define SEA_WATER_SCATTERING_SLOPE 4.32

double ct_water_absorption_at(const ct_water *w, double wavelength_nm)
{
    return ct_pure_water_absorption(wavelength_nm) + w->absorption + ct_case1_absorption(w->chlorophyll, wavelength_nm);
}

double ct_water_backscattering_at(const ct_water *w, double wavelength_nm)
{
    double b = ct_water_backscatter_fraction(w);
    double own = SEA_WATER_SCATTERING_550 * pow(550.0 / wavelength_nm, SEA_WATER_SCATTERING_SLOPE);
    return b * ct_water_scattering_at(w, wavelength_nm) + 0.5 * own;
}
