/*
 * stack/timed.h -- the depth stack that also times its threads (stack.c;
 * not installed), for the job's summary.
 */
#ifndef CT_STACK_TIMED_H
#define CT_STACK_TIMED_H

#include "caustab/optics.h"

/* ct_stack_run_channels that also adds to *compute_seconds the time its
 * compute threads spent computing slices (summed over threads). */
ct_status ct_stack_run_timed(const ct_propagator *const *props, size_t channels, const double *z, size_t count,
                             int threads, ct_slice_fn fn, void *user, double *compute_seconds);

#endif
