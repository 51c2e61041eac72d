/*
 * surface/ocean.h -- a surface's heights on the caller's memory, for the
 * job's threads (surface.c; not installed).
 */
#ifndef CT_SURFACE_OCEAN_H
#define CT_SURFACE_OCEAN_H

#include "core/base.h"
#include "caustab/surface.h"

/* ct_surface_heights on the caller's work (ct_surface_work_bytes, from
 * ct_alloc_big), on the calling thread only: several threads may call it
 * at once on one surface, each with its own work and h (surface.c). */
size_t ct_surface_work_bytes(const ct_surface *s);
ct_status ct_surface_heights_with(const ct_surface *s, double t, void *work, double *h);
/* The same in two steps, for an ocean: its half spectrum at t (N x
 * (N/2+1) complex, [l][m]: the c2r input of the heights, without a 1/N^2)
 * into work, returned (NULL for a static surface, or t not finite); then,
 * if the heights are wanted, their transform into h (a ct_alloc_big
 * array), which consumes the spectrum. */
const void *ct_surface_spectrum_with(const ct_surface *s, double t, void *work);
void ct_surface_transform_with(const ct_surface *s, void *work, double *h);

#endif
