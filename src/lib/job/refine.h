/*
 * job/refine.h -- the default beam's refinement (refine.c; not installed):
 * how finely the beams are cut and drawn, chosen per table from an
 * estimate of the error it would have.
 *
 * The error of a beam table is the fidelity measure of docs/physics.md
 * ("How faithful"): rms(blur(table) - blur(truth)) / std(blur(truth)), blur
 * a Gaussian of sigma one pixel. It has two parts that fall apart: the
 * cells' straight images (falling as 1/S^2 with S x S cells a pixel) and
 * the sun's disk applied to the pixels' means instead of to the light
 * before it is sampled (falling as 1/F^2 with the F x F finer grid of
 * ct_optics.disk_resolve). Each is estimated at up to CT_REFINE_PROBES of
 * the table's depths on its first frame by Richardson's rule, from tables
 * made there: e_cells(1) = 4/3 err(S 1, S 2), e_disk(1) = 4/3 err(F 1,
 * F 2), and e(S, F) = sqrt(e_cells(1)^2 / S^4 + e_disk(1)^2 / F^4).
 */
#ifndef CT_JOB_REFINE_H
#define CT_JOB_REFINE_H

#include "caustab/job.h"

/* Chooses S and F for the job's beam table from the heights h of its
 * first frame (N x N [m]) under channel optics o: the cheapest pair whose
 * estimated error is within job->beam_tolerance at every probed depth. */
ct_status ct_refine_choose(const ct_job *job, const ct_optics *o, const double *h, const ct_job_hooks *hooks,
                           ct_beam_refinement *out);

#endif
