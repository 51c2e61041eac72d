/*
 * bench_error.c -- speed against error (make bench). For a pool-like ocean
 * (2 m tile, rms height 3 mm) and a sine grating, each method at each N,
 * with the sun overhead and at 50 degrees elevation (azimuth 30):
 * seconds per slice (1 and 2 threads; the sun's disk included when the
 * method is run with it) and three errors, each against its own
 * reference, relative L2 = |I - I_ref| / |I_ref| on the method's grid:
 *   a  numerics:       the same method and wavelength in double (for the
 *                      grating: the exact Jacobi-Anger solution is in make
 *                      test; here the double run stands in for it)
 *   b  discretization: the converged solution, ASM in double at N_ref = 2048
 *                      (quick: 512) with its auto wavelength, low-passed to
 *                      N (band-limited)
 *   c  the model:      real sunlight, geometric optics with 8192^2 rays on
 *                      the tile (4 x 4 per pixel at N_ref) averaged over the
 *                      sun's disk (0.2665 deg), low-passed to N; the method
 *                      is run with the same sun disk
 * Prints CSV on stdout: surface,method,n,precision,threads,elevation,depth,
 * seconds_per_slice,err_a,err_b,err_c (fftw_floor rows: the bare transform).
 * usage: bench_error [quick]
 */
#define _POSIX_C_SOURCE 200809L
#include "caustab.h"
#include "stack/resample.h"
#include "check.h"  /* rel_l2 */

#include <fftw3.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define SUN 0.2665
static const double depths[] = {0.15, 0.4, 0.8, 1.5, 2.5};
#define ND 5
static const double elevations[] = {90, 50};
#define TIMING_DEPTHS 24

struct method {
    const char *name;
    ct_propagator_kind kind;
    ct_wavelength_rule rule;
    ct_precision prec;
    size_t rays;
};

static const struct method methods[] = {
    {"asm_moravec", CT_PROP_ASM, CT_WAVELENGTH_MORAVEC, CT_FLOAT, 0},
    {"asm_auto", CT_PROP_ASM, CT_WAVELENGTH_AUTO, CT_FLOAT, 0},
    {"asm_auto_double", CT_PROP_ASM, CT_WAVELENGTH_AUTO, CT_DOUBLE, 0},
    {"fresnel_auto", CT_PROP_FRESNEL, CT_WAVELENGTH_AUTO, CT_FLOAT, 0},
    {"ray_1", CT_PROP_RAY, CT_WAVELENGTH_AUTO, CT_FLOAT, 1},
    {"ray_2", CT_PROP_RAY, CT_WAVELENGTH_AUTO, CT_FLOAT, 2},
    {"ray_4", CT_PROP_RAY, CT_WAVELENGTH_AUTO, CT_FLOAT, 4},
    {"beam_1", CT_PROP_BEAM, CT_WAVELENGTH_AUTO, CT_FLOAT, 1},
    {"beam_2", CT_PROP_BEAM, CT_WAVELENGTH_AUTO, CT_FLOAT, 2},
};

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int surface_heights(const char *kind, size_t n, double *h, double *tile)
{
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n;
    if (!strcmp(kind, "ocean")) {
        sp.tile = 2.0, sp.rms_slope = 0, sp.rms_height = 0.003;
    } else {
        sp.kind = CT_SURFACE_SINE, sp.tile = 1.0, sp.amplitude = 0.004, sp.sine_period = 0.125, sp.sine_dims = 2;
    }
    *tile = sp.tile;
    ct_surface *s;
    if (ct_surface_create(&sp, &s) || ct_surface_heights(s, 0, h)) return -1;
    ct_surface_destroy(s);
    return 0;
}

/* Intensities at the ND depths into out (double, n*n each). */
static int slices(size_t n, double tile, const double *h, const struct method *m, ct_precision prec, double sun,
                  double elevation, double lambda, double *out, double *lambda_used)
{
    double slope;
    ct_max_slope(h, n, tile, &slope);
    if (lambda <= 0) ct_choose_wavelength(m->rule, 0, slope, n, tile, 1.333, elevation, &lambda);
    *lambda_used = lambda;
    ct_optics o = {.n = n, .tile = tile, .wavelength = lambda, .ior = 1.333, .kind = m->kind, .precision = prec,
                   .effort = CT_FFT_MEASURE, .supersample = m->rays,
                   .sun = {.elevation_deg = elevation, .azimuth_deg = elevation < 90 ? 30 : 0, .radius_deg = sun}};
    ct_propagator *p;
    ct_workspace *ws;
    if (ct_propagator_create(&o, &p) || ct_workspace_create(p, &ws) || ct_propagator_set_heights(p, h)) return -1;
    void *buf = malloc(n * n * sizeof(double));
    for (int d = 0; d < ND; d++) {
        ct_propagator_intensity(p, depths[d], ws, buf);
        for (size_t i = 0; i < n * n; i++)
            out[d * n * n + i] = prec == CT_FLOAT ? ((float *)buf)[i] : ((double *)buf)[i];
    }
    free(buf);
    ct_workspace_destroy(ws);
    ct_propagator_destroy(p);
    return 0;
}

static int count_slice(void *u, size_t i, double z, const void *s) { (void)u, (void)i, (void)z, (void)s; return 0; }

/* Seconds per slice with the sun's disk, over depths 0.1 .. 2.5 m. */
static double seconds_per_slice(size_t n, double tile, const double *h, const struct method *m, int threads,
                                double elevation)
{
    double slope, lambda, z[TIMING_DEPTHS];
    ct_max_slope(h, n, tile, &slope);
    ct_choose_wavelength(m->rule, 0, slope, n, tile, 1.333, elevation, &lambda);
    ct_optics o = {.n = n, .tile = tile, .wavelength = lambda, .ior = 1.333, .kind = m->kind, .precision = m->prec,
                   .effort = CT_FFT_MEASURE, .supersample = m->rays,
                   .sun = {.elevation_deg = elevation, .azimuth_deg = elevation < 90 ? 30 : 0, .radius_deg = SUN}};
    ct_propagator *p;
    if (ct_propagator_create(&o, &p) || ct_propagator_set_heights(p, h)) return -1;
    for (int i = 0; i < TIMING_DEPTHS; i++) z[i] = 0.1 + 0.1 * i;
    double best = 1e30;
    for (int rep = 0; rep < 3; rep++) {
        double t0 = now();
        ct_stack_run(p, z, TIMING_DEPTHS, threads, count_slice, NULL);
        best = fmin(best, (now() - t0) / TIMING_DEPTHS);
    }
    ct_propagator_destroy(p);
    return best;
}

static double fft_floor(size_t n)
{
    fftwf_complex *a = fftwf_alloc_complex(n * n);
    fftwf_plan pl = fftwf_plan_dft_2d((int)n, (int)n, a, a, FFTW_BACKWARD, FFTW_MEASURE);
    memset(a, 0, n * n * sizeof *a);
    double best = 1e30;
    for (int rep = 0; rep < 5; rep++) {
        double t0 = now();
        for (int i = 0; i < 10; i++) fftwf_execute(pl);
        best = fmin(best, (now() - t0) / 10);
    }
    fftwf_destroy_plan(pl);
    fftwf_free(a);
    return best;
}

/* Reference slices low-passed from n_ref to n. */
static void lowpass(const double *ref, size_t n_ref, size_t n, double *out)
{
    ct_resampler *r;
    if (n == n_ref) {
        memcpy(out, ref, ND * n * n * sizeof *out);
        return;
    }
    ct_resampler_create(n_ref, n, CT_OUT_BAND, CT_DOUBLE, &r);
    for (int d = 0; d < ND; d++) ct_resampler_run(r, ref + d * n_ref * n_ref, out + d * n * n);
    ct_resampler_destroy(r);
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "quick");
    const char *wisdom = getenv("CAUSTAB_WISDOM");
    if (wisdom && *wisdom) ct_wisdom_load(wisdom);
    size_t sizes[] = {128, 256, 512, 1024}, nsizes = quick ? 2 : 4, n_ref = quick ? 512 : 2048;
    /* the sunlight reference keeps (8 x 1024)^2 rays on the tile at either N_ref */
    size_t ref_rays = quick ? 8 : 4;
    const char *surfaces[] = {"ocean", "sine"};
    printf("surface,method,n,precision,threads,elevation,depth,seconds_per_slice,err_a,err_b,err_c\n");
    for (size_t si = 0; si < nsizes; si++) printf("-,fftw_floor,%zu,float,1,-,-,%.6g,,,\n", sizes[si], fft_floor(sizes[si]));
    for (int sf = 0; sf < 2; sf++)
        for (size_t ei = 0; ei < sizeof elevations / sizeof elevations[0]; ei++) {
            double tile, lam, el = elevations[ei];
            double *href = malloc(n_ref * n_ref * sizeof *href);
            double *refb = malloc(ND * n_ref * n_ref * sizeof *refb), *refc = malloc(ND * n_ref * n_ref * sizeof *refc);
            surface_heights(surfaces[sf], n_ref, href, &tile);
            static const struct method asm_ref = {"ref", CT_PROP_ASM, CT_WAVELENGTH_AUTO, CT_DOUBLE, 0};
            const struct method ray_ref = {"ref", CT_PROP_RAY, CT_WAVELENGTH_AUTO, CT_DOUBLE, ref_rays};
            slices(n_ref, tile, href, &asm_ref, CT_DOUBLE, 0, el, 0, refb, &lam);
            slices(n_ref, tile, href, &ray_ref, CT_DOUBLE, SUN, el, 0, refc, &lam);
            for (size_t si = 0; si < nsizes; si++) {
                size_t n = sizes[si], nn = n * n;
                double *h = malloc(nn * sizeof *h), *got = malloc(ND * nn * sizeof *got), *dbl = malloc(ND * nn * sizeof *dbl);
                double *b = malloc(ND * nn * sizeof *b), *c = malloc(ND * nn * sizeof *c), *sunny = malloc(ND * nn * sizeof *sunny);
                surface_heights(surfaces[sf], n, h, &tile);
                lowpass(refb, n_ref, n, b);
                lowpass(refc, n_ref, n, c);
                for (size_t mi = 0; mi < sizeof methods / sizeof methods[0]; mi++) {
                    const struct method *m = &methods[mi];
                    double l1, l2;
                    slices(n, tile, h, m, m->prec, 0, el, 0, got, &l1);
                    slices(n, tile, h, m, CT_DOUBLE, 0, el, l1, dbl, &l2);
                    slices(n, tile, h, m, m->prec, SUN, el, l1, sunny, &l2);
                    for (int threads = 1; threads <= 2; threads++) {
                        double sps = seconds_per_slice(n, tile, h, m, threads, el);
                        for (int d = 0; d < ND; d++)
                            printf("%s,%s,%zu,%s,%d,%g,%g,%.6g,%.4g,%.4g,%.4g\n", surfaces[sf], m->name, n,
                                   ct_name(CT_NAMES_PRECISION, m->prec), threads, el, depths[d], sps,
                                   rel_l2(got + d * nn, dbl + d * nn, nn), rel_l2(got + d * nn, b + d * nn, nn),
                                   rel_l2(sunny + d * nn, c + d * nn, nn));
                        fflush(stdout);
                    }
                }
                free(h), free(got), free(dbl), free(b), free(c), free(sunny);
            }
            free(href), free(refb), free(refc);
        }
    if (wisdom && *wisdom) ct_wisdom_save(wisdom);
    return 0;
}
