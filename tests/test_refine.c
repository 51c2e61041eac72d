/*
 * test_refine.c -- the beam's finer grid for the sun's disk and the
 * refinement's estimate (issue 30; docs/physics.md, "How faithful"):
 *
 *   - coverage is additive: beams drawn on an F x F finer grid, each
 *     pixel's F x F fine pixels summed, give the slice drawn on the
 *     surface's grid (F = 2, 3; S = 1, 2; overhead and an oblique sun whose
 *     light crosses the seam; past a focus);
 *   - the propagator with the disk's finer grid: a flat surface gives 1
 *     everywhere, the mean is the plain table's (energy), a depth whose
 *     disk lies inside its pixel is the plain table to the bit, and the
 *     table stays >= 0;
 *   - the finer grid resolves what the pixels' means lose: a grating
 *     whose light focuses to lines finer than a pixel, under the disk,
 *     against the same grating traced apart (below) -- the finer grid
 *     nearer than the plain one;
 *   - ct_beam_refinement_error(): at the probes, between them, past the
 *     ends, outside the depths drawn finer.
 */
#include "caustab.h"
#include "propagate/beams.h"
#include "filter/filter.h"
#include "screen/light.h"
#include "check.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double *rough_heights(size_t n, double rms_slope, unsigned seed)
{
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n, sp.rms_slope = rms_slope, sp.seed = seed;
    ct_surface *s = NULL;
    double *h = malloc(n * n * sizeof *h);
    if (ct_surface_create(&sp, &s) != CT_OK || ct_surface_heights(s, 0, h) != CT_OK) {
        printf("FAIL surface: %s\n", ct_last_error());
        free(h), h = NULL;
    }
    ct_surface_destroy(s);
    return h;
}

/* The largest |sum of a pixel's F x F fine values - its coarse value| over
 * the coarse peak. */
static double block_gap(const double *fine, const double *coarse, size_t n, size_t f)
{
    double worst = 0, top = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double sum = 0;
            for (size_t r = 0; r < f; r++)
                for (size_t c = 0; c < f; c++) sum += fine[(f * j + r) * f * n + f * i + c];
            worst = fmax(worst, fabs(sum / (double)(f * f) - coarse[j * n + i]));
            top = fmax(top, coarse[j * n + i]);
        }
    return worst / top;
}

static int additive(void)
{
    size_t n = 64;
    double *h = rough_heights(n, 0.15, 7);
    if (!h) return 1;
    const ct_sun suns[] = {{0, 0, 0}, {40, 30, 0}};
    const double depths[] = {0.05, 0.4, 2.0};  /* the last past a focus: folds */
    double worst = 0;
    double *coarse = malloc(n * n * sizeof *coarse), *fine = malloc(9 * n * n * sizeof *fine);
    for (size_t s = 1; s <= 2; s++)
        for (size_t q = 0; q < 2; q++) {
            ct_refraction light;
            ct_refraction_init(&light, &suns[q], 1.333, 0);
            ct_beams *b = NULL;
            ct_beam_scratch *grid = NULL, *f2 = NULL, *f3 = NULL;
            MUST(ct_beams_create(n, s, &b));
            MUST(ct_beams_set_heights(b, h, 1.0, &light));
            MUST(ct_beam_scratch_create(b, &grid));
            MUST(ct_beam_scratch_create_fine(b, 2, &f2));
            MUST(ct_beam_scratch_create_fine(b, 3, &f3));
            for (size_t d = 0; d < 3; d++) {
                ct_beams_intensity(b, depths[d], grid, CT_DOUBLE, coarse);
                ct_beams_intensity(b, depths[d], f2, CT_DOUBLE, fine);
                worst = fmax(worst, block_gap(fine, coarse, n, 2));
                ct_beams_intensity(b, depths[d], f3, CT_DOUBLE, fine);
                worst = fmax(worst, block_gap(fine, coarse, n, 3));
            }
            ct_beam_scratch_destroy(grid), ct_beam_scratch_destroy(f2), ct_beam_scratch_destroy(f3);
            ct_beams_destroy(b);
        }
    CHECK(worst < 1e-9, "refine: beams on a 2x and 3x finer grid, each pixel's fine pixels summed, give the plain "
          "slice (S 1 and 2, overhead and oblique, past a focus)", "worst %.3g of the peak", worst);
    ct_beam_scratch *bad = NULL;
    ct_beams *b = NULL;
    MUST(ct_beams_create(n, 1, &b));
    CHECK(ct_beam_scratch_create_fine(b, 0, &bad) == CT_EINVAL && ct_beam_scratch_create_fine(b, 6, &bad) == CT_EINVAL,
          "refine: a finer grid of 0 or past CT_MAX_DISK_RESOLVE is refused", "%s", ct_last_error());
    ct_beams_destroy(b);
    free(coarse), free(fine), free(h);
    return 0;
}

/* One slice of the beam propagator into out (double). */
static int slice(const ct_optics *o, const double *h, double z, double *out)
{
    ct_propagator *p = NULL;
    ct_workspace *ws = NULL;
    MUST(ct_propagator_create(o, &p));
    MUST(ct_propagator_set_heights(p, h));
    MUST(ct_workspace_create(p, &ws));
    MUST(ct_propagator_intensity(p, z, ws, out));
    ct_workspace_destroy(ws);
    ct_propagator_destroy(p);
    return 0;
}

static double mean_of(const double *a, size_t count)
{
    double s = 0;
    for (size_t i = 0; i < count; i++) s += a[i];
    return s / (double)count;
}

static int propagator(void)
{
    size_t n = 64, nn = n * n;
    double *h = rough_heights(n, 0.05, 3), *flat = calloc(nn, sizeof *flat);
    double *a = malloc(nn * sizeof *a), *b = malloc(nn * sizeof *b);
    if (!h) return 1;
    ct_optics o = {.n = n, .tile = 0.25, .wavelength = 1e-3, .ior = 1.333, .kind = CT_PROP_BEAM,
                   .precision = CT_DOUBLE, .effort = CT_FFT_ESTIMATE, .sun = {50, 30, CT_SUN_RADIUS}};
    /* dx = 3.9 mm: the disk's image (0.0035 per meter) reaches past its pixel below ~0.6 m */
    double flat_worst = 0, mean_gap = 0, lowest = 0;
    for (size_t f = 2; f <= 3; f++) {
        o.disk_resolve = f;
        if (slice(&o, flat, 1.5, a)) return 1;
        for (size_t i = 0; i < nn; i++) flat_worst = fmax(flat_worst, fabs(a[i] - 1));
        if (slice(&o, h, 1.5, a)) return 1;
        o.disk_resolve = 1;
        if (slice(&o, h, 1.5, b)) return 1;
        mean_gap = fmax(mean_gap, fabs(mean_of(a, nn) - mean_of(b, nn)));
        for (size_t i = 0; i < nn; i++) lowest = fmin(lowest, a[i]);
    }
    CHECK(flat_worst < 1e-12, "refine: a flat surface drawn on the disk's finer grid gives 1 everywhere (F 2, 3)",
          "worst |I - 1| %.3g", flat_worst);
    CHECK(mean_gap < 1e-12 && lowest >= 0, "refine: the finer grid keeps the plain table's mean (energy) and "
          "stays >= 0", "mean gap %.3g, lowest %.3g", mean_gap, lowest);
    o.disk_resolve = 3;
    if (slice(&o, h, 0.1, a)) return 1;
    o.disk_resolve = 1;
    if (slice(&o, h, 0.1, b)) return 1;
    CHECK(memcmp(a, b, nn * sizeof *a) == 0, "refine: at a depth whose disk lies inside its pixel the finer grid "
          "is not used (the plain table to the bit)", "differs");
    o.disk_resolve = 3, o.finer_from = 2, o.finer_to = 3;  /* 1.5 m outside the depths drawn finer */
    if (slice(&o, h, 1.5, a)) return 1;
    o.disk_resolve = 1, o.finer_from = o.finer_to = 0;
    if (slice(&o, h, 1.5, b)) return 1;
    CHECK(memcmp(a, b, nn * sizeof *a) == 0, "refine: a depth outside finer_from .. finer_to is drawn plain",
          "differs");
    o.disk_resolve = 6;
    ct_propagator *p = NULL;
    CHECK(ct_propagator_create(&o, &p) == CT_EINVAL, "refine: disk_resolve past CT_MAX_DISK_RESOLVE is refused",
          "%s", ct_last_error());
    ct_propagator_destroy(p);
    free(h), free(flat), free(a), free(b);
    return 0;
}

/*
 * A grating h = A cos(k . x) under a sun disk, overhead, at its focal
 * depth: its light focuses to lines narrower than a pixel, and the disk
 * widens them to about two. k = 2 pi (2, 1) / L, 27 degrees off the grid,
 * so that the lines cross the pixels at every phase (a line along the grid
 * lies at one phase: there F = 2 puts it on an edge between fine pixels
 * and does worse than F = 1, measured 0.025 against 0.0095, F = 3 0.0011).
 * The truth is traced apart: Snell's law through the exact slope across
 * the lines (the pattern is uniform along them, so only the sun's tilt
 * across them moves the light), the disk as 101 tilts weighted by its
 * chord, each ray's landing binned by the pixel it falls in, 8 x 8 rays
 * a pixel.
 */
static void traced_grating(size_t n, double tile, double amp, int p, int q, double z, double radius_deg, double *out)
{
    const int rays = 8, dirs = 101;
    double dx = tile / (double)n, kx = 2 * M_PI * p / tile, ky = 2 * M_PI * q / tile, k = hypot(kx, ky);
    double ux = kx / k, uy = ky / k, ior = 1.333, rho = radius_deg * M_PI / 180, weights = 0;
    memset(out, 0, n * n * sizeof *out);
    for (int d = 0; d < dirs; d++) {
        double u = -1 + 2 * (d + 0.5) / dirs, w = sqrt(1 - u * u), theta = u * rho;
        weights += w;
        for (size_t j = 0; j < n * (size_t)rays; j++)
            for (size_t i = 0; i < n * (size_t)rays; i++) {
                double x = ((double)i + 0.5) / rays * dx - 0.5 * dx, y = ((double)j + 0.5) / rays * dx - 0.5 * dx;
                double phase = kx * x + ky * y, h = amp * cos(phase), slope = -amp * k * sin(phase);
                /* across the lines, angles from straight down: the normal into the water at atan(slope), the ray
                 * in at theta, out at the refracted angle from that normal */
                double travel = tan(atan(slope) + asin(sin(theta - atan(slope)) / ior));
                double xl = x + (z + h) * travel * ux, yl = y + (z + h) * travel * uy;
                long pi = (long)floor(xl / dx + 0.5), pj = (long)floor(yl / dx + 0.5), nl = (long)n;
                out[(size_t)(((pj % nl) + nl) % nl) * n + (size_t)(((pi % nl) + nl) % nl)] += w;
            }
    }
    for (size_t v = 0; v < n * n; v++) out[v] /= weights * rays * rays;
}

static int grating(void)
{
    size_t n = 64, nn = n * n;
    /* focal depth 1 / ((1 - 1/n) A k^2) = 0.2 m; there the disk's image, 0.7 mm, is 0.9 of a pixel */
    double tile = 0.05, z = 0.2, radius = CT_SUN_RADIUS, k = 2 * M_PI * hypot(2, 1) / tile;
    double amp = 1 / ((1 - 1 / 1.333) * k * k * z);
    double *h = malloc(nn * sizeof *h), *a = malloc(nn * sizeof *a), *truth = malloc(nn * sizeof *truth);
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) h[j * n + i] = amp * cos(2 * M_PI * (2.0 * (double)i + (double)j) / (double)n);
    traced_grating(n, tile, amp, 2, 1, z, radius, truth);
    ct_optics o = {.n = n, .tile = tile, .wavelength = 1e-4, .ior = 1.333, .kind = CT_PROP_BEAM, .supersample = 4,
                   .precision = CT_DOUBLE, .effort = CT_FFT_ESTIMATE, .sun = {0, 0, radius}};
    double err[4] = {0};
    for (size_t f = 1; f <= 3; f++) {
        o.disk_resolve = f;
        if (slice(&o, h, z, a)) return 1;
        err[f] = rel_l2(a, truth, nn);
    }
    CHECK(err[2] < 0.5 * err[1] && err[3] < 0.5 * err[1],
          "refine: a grating focused to lines finer than a pixel under the disk: the finer grid nearer the "
          "traced truth than the disk on the pixels' means (F 2 and 3 within half F 1's error)",
          "relative L2 errors F 1 / 2 / 3: %.4f / %.4f / %.4f", err[1], err[2], err[3]);
    printf("# grating 27 degrees off the grid under the disk at its focus, %g m: relative L2 error F = 1 / 2 / 3: "
           "%.4f / %.4f / %.4f\n", z, err[1], err[2], err[3]);
    free(h), free(a), free(truth);
    return 0;
}

static int estimate(void)
{
    ct_beam_refinement r = {.tolerance = 0.03, .rays = 2, .rays_from = 0.5, .rays_to = 1.2, .disk_resolve = 2,
                            .finer_from = 0.5, .finer_to = 2, .probes = 3, .depth = {0, 1, 2},
                            .cells = {0.04, 0.08, 0.02}, .disk = {0, 0.1, 0.2}};
    /* at a probe, S 2 F 2; between, S 1 F 2; past the last, S 1 F 1; before the ranges, S 1 F 1 */
    double at_probe = ct_beam_refinement_error(&r, 1), between = ct_beam_refinement_error(&r, 1.5);
    double past = ct_beam_refinement_error(&r, 3), before = ct_beam_refinement_error(&r, 0.25);
    double want_probe = sqrt(0.02 * 0.02 + 0.025 * 0.025), want_between = sqrt(0.05 * 0.05 + 0.0375 * 0.0375);
    double want_past = sqrt(0.02 * 0.02 + 0.2 * 0.2), want_before = sqrt(0.05 * 0.05 + 0.025 * 0.025);
    CHECK(fabs(at_probe - want_probe) < 1e-15 && fabs(between - want_between) < 1e-15 &&
              fabs(past - want_past) < 1e-15 && fabs(before - want_before) < 1e-15,
          "refine: the estimate is sqrt(e_cells^2 / S^4 + e_disk^2 / F^4), interpolated between probes, held past "
          "them, S and F 1 outside their depths", "%.6g %.6g %.6g %.6g", at_probe, between, past, before);
    CHECK(ct_beam_refinement_rays(&r, 0.49) == 1 && ct_beam_refinement_rays(&r, 0.5) == 2 &&
              ct_beam_refinement_rays(&r, 1.21) == 1 && ct_beam_refinement_disk(&r, 2) == 2 &&
              ct_beam_refinement_disk(&r, 2.01) == 1,
          "refine: the cells and the disk's grid of a depth follow their ranges", "wrong");
    ct_beam_refinement none = {0};
    CHECK(isnan(ct_beam_refinement_error(&none, 1)), "refine: no probes, no estimate (NaN)", "not NaN");
    return 0;
}

/* The propagator with S' x S' cells over a range of depths: those depths
 * are the S' table's, the others the plain one's, to the bit. */
static int refined_range(void)
{
    size_t n = 64, nn = n * n;
    double *h = rough_heights(n, 0.05, 3), *a = malloc(nn * sizeof *a), *b = malloc(nn * sizeof *b);
    if (!h) return 1;
    ct_optics o = {.n = n, .tile = 0.25, .wavelength = 1e-3, .ior = 1.333, .kind = CT_PROP_BEAM,
                   .precision = CT_DOUBLE, .effort = CT_FFT_ESTIMATE, .sun = {50, 30, CT_SUN_RADIUS},
                   .refined_rays = 2, .refined_from = 0.3, .refined_to = 0.6};
    ct_optics plain = o, two = o;
    plain.refined_rays = 0, two.refined_rays = 0, two.supersample = 2;
    int same = 1;
    const double depths[] = {0.2, 0.3, 0.45, 0.6, 0.9};
    for (size_t d = 0; d < 5; d++) {
        if (slice(&o, h, depths[d], a)) return 1;
        int inside = depths[d] >= 0.3 && depths[d] <= 0.6;
        if (slice(inside ? &two : &plain, h, depths[d], b)) return 1;
        same &= memcmp(a, b, nn * sizeof *a) == 0;
    }
    CHECK(same, "refine: S' x S' cells over a range of depths: each depth is the table of its own S, to the bit",
          "differs");
    free(h), free(a), free(b);
    return 0;
}

/* The disk's moments' kernel against the disk's own second moments: a
 * point of light at 0.4 m overhead (the image 0.36 of a pixel) spreads
 * to a variance of R^2 / 4 an axis, R = z tan(asin(sin rho / n)) (a
 * uniform disk's), no covariance, its sum kept, nothing below 0. */
static int moments(void)
{
    size_t n = 64, nn = n * n;
    double dx = 1.0 / 256, z = 0.4, ior = 1.333;  /* the rough maps' pixel, 3.9 mm */
    ct_sun sun = {0, 0, CT_SUN_RADIUS};
    ct_refraction light;
    ct_refraction_init(&light, &sun, ior, 0);
    ct_filters *st = NULL;
    ct_filters_scratch *sc = NULL;
    double *a = calloc(nn, sizeof *a);
    MUST(ct_filters_create(n, CT_DOUBLE, CT_FFT_ESTIMATE, &st));
    MUST(ct_filters_add_sun_disk_within(st, n * dx, &light, CT_SUN_RADIUS, 1));
    MUST(ct_filters_scratch_create(st, &sc));
    a[(n / 2) * n + n / 2] = 1;
    ct_filters_apply(st, sc, z, a);
    double sum = 0, sxx = 0, syy = 0, sxy = 0, lowest = 0;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double v = a[j * n + i], x = (double)i - (double)(n / 2), y = (double)j - (double)(n / 2);
            sum += v, sxx += v * x * x, syy += v * y * y, sxy += v * x * y, lowest = fmin(lowest, v);
        }
    double r = z * tan(asin(sin(CT_SUN_RADIUS * M_PI / 180) / ior)) / dx, want = r * r / 4;
    CHECK(r < 0.5 && fabs(sxx - want) < 1e-9 && fabs(syy - want) < 1e-9 && fabs(sxy) < 1e-12 &&
              fabs(sum - 1) < 1e-12 && lowest > -1e-15,
          "refine: the disk's moments' kernel inside a pixel has the disk's variance R^2 / 4 an axis", 
          "R %.3f px, want %.6g, got %.6g %.6g %.3g, sum %.15g, lowest %.3g", r, want, sxx, syy, sxy, sum, lowest);
    ct_filters_scratch_destroy(sc);
    ct_filters_destroy(st);
    free(a);
    return 0;
}

int main(void)
{
    if (additive() || propagator() || grating() || estimate() || refined_range() || moments()) return 1;
    CHECK_DONE();
}
