/*
 * bench_slice.c -- time per depth slice against the floor, one bare
 * single-precision FFTW inverse transform of the same size, both measured
 * in this run (same planning effort, same wisdom, one thread).
 * Prints CSV: n,precision,propagator,fft_ms,slice_ms,ratio (medians).
 * usage: bench_slice [N ...]   (default 256 512 1024)
 *
 * bench_slice --beam [N ...] (default 512): the beam (the default method:
 * one cell per pixel, the real sun's disk overhead) at the depths of the
 * accuracy tables, 0.15 .. 2.5 m, on a pool-like ocean (1 m tile, rms
 * height 2.5 mm), against a wave slice (asm, float) with the disk and
 * without it, timed in alternating batches (and the beam of a point sun,
 * to show what the disk costs). Prints CSV:
 * n,depth_m,beam_ms,beam_point_ms,wave_ms,wave_sun_ms,x_wave,x_wave_sun
 * (medians; x_: the beam's ratios; the last row, depth "all", is the
 * five depths in turn).
 */
#define _POSIX_C_SOURCE 200809L
#include "caustab.h"

#include <fftw3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define BATCHES 9

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int reps_for(size_t n) { return n >= 2048 ? 6 : n >= 1024 ? 20 : n >= 512 ? 60 : 200; }

/* One row of results: the bare transform and the slice are timed in
 * alternating batches, so both see the same machine; the ratio is the
 * median of the per-batch ratios. */
struct result { double fft_ms, slice_ms, ratio; };

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int count)
{
    qsort(v, (size_t)count, sizeof *v, cmp);
    return v[count / 2];
}

static int measure(size_t n, ct_precision prec, ct_propagator_kind kind, struct result *res)
{
    fftwf_complex *a = fftwf_alloc_complex(n * n);
    fftwf_plan bare = fftwf_plan_dft_2d((int)n, (int)n, a, a, FFTW_BACKWARD, FFTW_MEASURE);
    for (size_t i = 0; i < n * n; i++) a[i][0] = (float)(i % 7), a[i][1] = 0;

    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n;
    ct_surface *s;
    double *h = malloc(n * n * sizeof *h);
    if (ct_surface_create(&sp, &s) || ct_surface_heights(s, 0, h)) return -1;
    ct_optics o = {.n = n, .tile = 1, .wavelength = 0.5 / (double)n, .ior = 1.333, .kind = kind,
                   .precision = prec, .effort = CT_FFT_MEASURE};
    ct_propagator *p;
    ct_workspace *ws;
    if (ct_propagator_create(&o, &p) || ct_workspace_create(p, &ws)) return -1;
    ct_propagator_set_heights(p, h);
    void *out = malloc(n * n * sizeof(double));
    int reps = reps_for(n);
    double tf[BATCHES], ts[BATCHES], tr[BATCHES];
    for (int b = 0; b < BATCHES; b++) {
        double t0 = now();
        for (int r = 0; r < reps; r++) fftwf_execute(bare);
        double t1 = now();
        for (int r = 0; r < reps; r++) ct_propagator_intensity(p, 0.01 + 0.03 * r, ws, out);
        double t2 = now();
        tf[b] = (t1 - t0) / reps * 1e3;
        ts[b] = (t2 - t1) / reps * 1e3;
        tr[b] = ts[b] / tf[b];
    }
    res->fft_ms = median(tf, BATCHES);
    res->slice_ms = median(ts, BATCHES);
    res->ratio = median(tr, BATCHES);
    free(out), free(h);
    ct_workspace_destroy(ws);
    ct_propagator_destroy(p);
    ct_surface_destroy(s);
    fftwf_destroy_plan(bare);
    fftwf_free(a);
    return 0;
}

/* A propagator of the given kind and sun over heights h. */
static int propagator_over(size_t n, const double *h, ct_propagator_kind kind, double sun_radius, ct_propagator **p,
                           ct_workspace **ws)
{
    ct_optics o = {.n = n, .tile = 1, .wavelength = 0.5 / (double)n, .ior = 1.333, .kind = kind,
                   .precision = CT_FLOAT, .effort = CT_FFT_MEASURE, .sun = {.radius_deg = sun_radius}};
    if (ct_propagator_create(&o, p) || ct_workspace_create(*p, ws)) return -1;
    return ct_propagator_set_heights(*p, h) ? -1 : 0;
}

static const double beam_depths[] = {0.15, 0.4, 0.8, 1.5, 2.5};
#define BEAM_DEPTHS (sizeof beam_depths / sizeof *beam_depths)

/* ms per slice of each propagator at depth z (z < 0: the five depths in turn). */
static void time_slices(ct_propagator **p, ct_workspace **ws, size_t kinds, double z, int reps, void *out, double *ms)
{
    for (size_t k = 0; k < kinds; k++) {
        double t0 = now();
        for (int r = 0; r < reps; r++)
            ct_propagator_intensity(p[k], z >= 0 ? z : beam_depths[r % BEAM_DEPTHS], ws[k], out);
        ms[k] = (now() - t0) / reps * 1e3;
    }
}

static int measure_beam(size_t n)
{
    ct_surface_params sp;
    ct_surface_params_default(&sp);
    sp.n = n, sp.rms_height = 0.0025, sp.rms_slope = 0;
    ct_surface *s;
    double *h = malloc(n * n * sizeof *h);
    void *out = malloc(n * n * sizeof(float));
    if (!h || !out || ct_surface_create(&sp, &s) || ct_surface_heights(s, 0, h)) return -1;
    enum { BEAM, BEAM_POINT, WAVE, WAVE_SUN, KINDS };
    ct_propagator *p[KINDS];
    ct_workspace *ws[KINDS];
    if (propagator_over(n, h, CT_PROP_BEAM, CT_SUN_RADIUS, &p[BEAM], &ws[BEAM]) ||
        propagator_over(n, h, CT_PROP_BEAM, 0, &p[BEAM_POINT], &ws[BEAM_POINT]) ||
        propagator_over(n, h, CT_PROP_ASM, 0, &p[WAVE], &ws[WAVE]) ||
        propagator_over(n, h, CT_PROP_ASM, CT_SUN_RADIUS, &p[WAVE_SUN], &ws[WAVE_SUN]))
        return -1;
    int reps = n >= 1024 ? 5 : n >= 512 ? 15 : 40;
    for (size_t d = 0; d <= BEAM_DEPTHS; d++) {
        double z = d < BEAM_DEPTHS ? beam_depths[d] : -1, ms[BATCHES][KINDS], col[KINDS][BATCHES];
        double x_wave[BATCHES], x_sun[BATCHES];
        for (int b = 0; b < BATCHES; b++) {
            time_slices(p, ws, KINDS, z, reps, out, ms[b]);
            for (int k = 0; k < KINDS; k++) col[k][b] = ms[b][k];
            x_wave[b] = ms[b][BEAM] / ms[b][WAVE], x_sun[b] = ms[b][BEAM] / ms[b][WAVE_SUN];
        }
        char depth[16];
        snprintf(depth, sizeof depth, d < BEAM_DEPTHS ? "%g" : "all", z);
        printf("%zu,%s,%.3f,%.3f,%.3f,%.3f,%.2f,%.2f\n", n, depth, median(col[BEAM], BATCHES),
               median(col[BEAM_POINT], BATCHES), median(col[WAVE], BATCHES), median(col[WAVE_SUN], BATCHES),
               median(x_wave, BATCHES), median(x_sun, BATCHES));
        fflush(stdout);
    }
    for (int k = 0; k < KINDS; k++) ct_workspace_destroy(ws[k]), ct_propagator_destroy(p[k]);
    ct_surface_destroy(s);
    free(h), free(out);
    return 0;
}

static int beam_main(int argc, char **argv)
{
    printf("n,depth_m,beam_ms,beam_point_ms,wave_ms,wave_sun_ms,x_wave,x_wave_sun\n");
    if (argc < 1) return measure_beam(512) ? 1 : 0;
    for (int i = 0; i < argc; i++)
        if (measure_beam((size_t)strtoul(argv[i], NULL, 10))) return 1;
    return 0;
}

int main(int argc, char **argv)
{
    const char *wisdom = getenv("CAUSTAB_WISDOM");
    if (wisdom && *wisdom) ct_wisdom_load(wisdom);
    if (argc > 1 && strcmp(argv[1], "--beam") == 0) {
        int rc = beam_main(argc - 2, argv + 2);
        if (wisdom && *wisdom) ct_wisdom_save(wisdom);
        return rc;
    }
    size_t sizes[16] = {256, 512, 1024};
    int count = 3;
    if (argc > 1) {
        count = 0;
        for (int i = 1; i < argc && count < 16; i++) sizes[count++] = (size_t)strtoul(argv[i], NULL, 10);
    }
    printf("n,precision,propagator,fft_ms,slice_ms,ratio\n");
    for (int i = 0; i < count; i++)
        for (int prec = CT_FLOAT; prec <= CT_DOUBLE; prec++)
            for (int kind = CT_PROP_ASM; kind <= CT_PROP_FRESNEL; kind++) {
                struct result r;
                if (measure(sizes[i], (ct_precision)prec, (ct_propagator_kind)kind, &r)) return 1;
                printf("%zu,%s,%s,%.4f,%.4f,%.3f\n", sizes[i], ct_name(CT_NAMES_PRECISION, prec),
                       ct_name(CT_NAMES_PROPAGATOR, kind), r.fft_ms, r.slice_ms, r.ratio);
                fflush(stdout);
            }
    if (wisdom && *wisdom) ct_wisdom_save(wisdom);
    return 0;
}
