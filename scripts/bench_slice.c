/*
 * bench_slice.c -- time per depth slice against the floor, one bare
 * single-precision FFTW inverse transform of the same size, both measured
 * in this run (same planning effort, same wisdom, one thread).
 * Prints CSV: n,precision,propagator,fft_ms,slice_ms,ratio (medians).
 * usage: bench_slice [N ...]   (default 256 512 1024)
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

int main(int argc, char **argv)
{
    const char *wisdom = getenv("CAUSTAB_WISDOM");
    if (wisdom && *wisdom) ct_wisdom_load(wisdom);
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
