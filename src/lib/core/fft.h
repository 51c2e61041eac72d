/*
 * core/fft.h -- what every planner of FFTW transforms shares (fft.c; not
 * installed): the planner flag of each effort, and the wisdom in memory
 * set aside while the set-up plans.
 */
#ifndef CT_CORE_FFT_H
#define CT_CORE_FFT_H

#include "core/base.h"
#include "caustab/optics.h"  /* ct_fft_effort; ct_wisdom_load, ct_wisdom_save */

/* The FFTW planner flag of each ct_fft_effort (for the slopes, the
 * propagators, the sun's disk, the cost calibration). */
unsigned ct_fftw_flags(ct_fft_effort effort);

/* FFTW_ESTIMATE plans use whatever wisdom is in memory, so the set-up's
 * double-precision transforms (the ocean, its slopes) would round
 * differently in the second job of a process, or after a wisdom file was
 * read. The set-up runs between these two: the double wisdom set aside
 * (forgotten) and restored (NULL is fine). */
char *ct_wisdom_set_aside(void);
void ct_wisdom_restore(char *wisdom);
/* Both precisions' wisdom in memory as one string (malloc'd, or NULL). */
char *ct_wisdom_snapshot(void);

#endif
