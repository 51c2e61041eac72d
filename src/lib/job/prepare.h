/*
 * job/prepare.h -- what planning and the shared tables take of a job's
 * run (build.c; not installed).
 */
#ifndef CT_JOB_PREPARE_H
#define CT_JOB_PREPARE_H

#include "caustab/job.h"
#include "propagate/method.h"  /* struct ct_method_size_out */

/* Whether ct_job_run builds frame 1 once more for the PNG exposure of an
 * animation (build.c; plan.c counts it). */
int ct_job_png_exposure_pass(const ct_job *job);

/* Everything ct_job_run does before the first slice (surface, wavelength,
 * propagator, warnings), then frees it: for ct_job_plan (build.c). */
ct_status ct_job_prepare_only(const ct_job *job, const ct_job_hooks *hooks, ct_job_result *result);
/* What the writers of a job are told about its table (build.c); result
 * gives the chosen wavelength (job_id is left for ct_table_id). */
ct_table_info ct_job_table_info(const ct_job *job, const ct_job_result *result);

/* Each frame's share of its N x N samples in shadow into share[frame_count],
 * as ct_job_run measured it for result (0 where the sun is above their
 * onset, or for the waves): what a table's sidecar records (build.c). */
ct_status ct_job_frame_shadows(const ct_job *job, const ct_job_result *result, double *share);

/* The checks of ct_job_prepare_only without the set-up (build.c): for a
 * plan of a job too large to set up. */
ct_status ct_job_check_only(const ct_job *job);

/* ct_job_memory of a beam job under the refinement r chose (memory.c): at
 * its finest cells and disk grid at every depth, an upper bound. */
size_t ct_job_memory_refined(const ct_job *job, const ct_beam_refinement *r);

/* The size and cost model of the job's propagator (memory.c): zero for an
 * unknown kind (the job is refused before it matters). */
struct ct_method_size_out ct_job_method_size(const ct_job *job);

#endif
