/*
 * surface/slopes.h -- a height field's slopes and trigonometric
 * interpolant, by spectral differentiation (slopes.c; not installed).
 */
#ifndef CT_SURFACE_SLOPES_H
#define CT_SURFACE_SLOPES_H

#include "core/base.h"

/* Heights, dh/dx and dh/dy of the heights' trigonometric interpolant on
 * the grid S times finer (S N x S N, [y][x]; sample (i, j) at (i, j) dx / S)
 * into out[0..2]. */
ct_status ct_surface_interpolant(const double *h, size_t n, double tile, size_t s, double *out[3]);
/* The spectral gradient of [y][x] heights into gx, gy. */
ct_status ct_gradient(const double *h, size_t n, double tile, double *gx, double *gy);
/* Max and rms |grad h| by spectral differentiation, and (toward not NULL)
 * the largest slope along the unit vector toward. */
ct_status ct_slope_stats(const double *h, size_t n, double tile, const double *toward,
                         double *max_slope, double *rms_slope, double *max_toward);

/* The same, planned once for many height fields: create and
 * destroy on one thread (FFTW's planner); stats from any thread at once,
 * each with its own work of ct_slope_work_bytes(n) from ct_alloc_big. */
typedef struct ct_slope_plan ct_slope_plan;
/* from_heights 0: for ct_slope_plan_stats_spectrum only (no r2c planned:
 * 1.2 ms at 512^2). */
ct_status ct_slope_plan_create(size_t n, double tile, int from_heights, ct_slope_plan **out);
size_t ct_slope_work_bytes(size_t n);
void ct_slope_plan_stats(const ct_slope_plan *sp, const double *h, const double *toward, void *work,
                         double *max_slope, double *rms_slope, double *max_toward);
/* The same from the heights' half spectrum (ct_surface_spectrum_with; left
 * as it is): two transforms instead of three, no heights needed. */
void ct_slope_plan_stats_spectrum(const ct_slope_plan *sp, const void *spectrum, const double *toward, void *work,
                                  double *max_slope, double *rms_slope, double *max_toward);
void ct_slope_plan_destroy(ct_slope_plan *sp);

#endif
