/*
 * job/refine.h -- the default beam's refinement (refine.c; not installed):
 * how finely the beams are cut and drawn at each depth, chosen from an
 * estimate of the error the table would have.
 *
 * The error of a beam table is the fidelity measure of docs/physics.md
 * ("How faithful"): rms(blur(table) - blur(truth)) / std(blur(truth)), blur
 * a Gaussian of sigma one pixel. It has two parts that fall apart: the
 * cells' straight images (falling as 1/S^2 with S x S cells a pixel) and
 * the sun's disk applied to the pixels' means instead of to the light
 * before it is sampled (falling as 1/F^2 with the F x F finer grid of
 * ct_optics.disk_resolve). Each is estimated at up to CT_REFINE_PROBES of
 * the table's depths on its first frame by Richardson's rule, from tables
 * made there: e_cells(1) = 4/3 err(S 1, S 2), e_disk(1) = err(F 1, F 2) /
 * (1 - 2^-p), and e(S, F) = sqrt((e_cells(1) / S^2)^2 + (e_disk(1) /
 * F^p)^2), p = 2 where the disk's image reaches past its pixel, 1 inside.
 */
#ifndef CT_JOB_REFINE_H
#define CT_JOB_REFINE_H

#include "caustab/job.h"

/* Chooses the cells and the disk's grid of each depth of the job's beam
 * table from the heights h of its first frame (N x N [m]) under channel
 * optics o: at each depth the cheapest whose estimate keeps
 * job->beam_tolerance, S' (2 or 3) over the span of the depths that need
 * it, F over the span of those that need a finer grid (ct_beam_refinement);
 * the probes poll hooks->cancel (CT_ECANCELED). */
ct_status ct_refine_choose(const ct_job *job, const ct_optics *o, const double *h, const ct_job_hooks *hooks,
                           ct_beam_refinement *out);

#endif
