/*
 * stack/resample.h -- downsampling of N x N slices to M x M, by area or
 * band (resample.c; not installed).
 */
#ifndef CT_STACK_RESAMPLE_H
#define CT_STACK_RESAMPLE_H

#include "caustab/job.h"  /* ct_out_filter */

typedef struct ct_resampler ct_resampler;
ct_status ct_resampler_create(size_t n, size_t m, ct_out_filter filter, ct_precision precision, ct_resampler **out);
void ct_resampler_run(ct_resampler *r, const void *slice, void *out);
void ct_resampler_destroy(ct_resampler *r);

#endif
