/*
 * propagate/section.h -- how a vertical section is made of each kind of
 * propagator (propagate.c; not installed), for ct_section_run (build.c).
 */
#ifndef CT_PROPAGATE_SECTION_H
#define CT_PROPAGATE_SECTION_H

#include "caustab/optics.h"

/* Sections (propagate.c). Whether ct_section_create sums its line from
 * the twisted spectrum (a wave propagator under a point sun overhead);
 * otherwise a section is read from full slices, which ct_section_run
 * then makes on the job's threads through the depth stack. */
int ct_section_summed(const ct_propagator *p);
/* The line along axis ('x' or 'y') at position [m] of a full slice of p
 * (N values in p's precision): the row (column) on the grid, linear
 * between the two nearest off it; the tile wraps. */
void ct_section_line_of_slice(const ct_propagator *p, int axis, double position, const void *slice, void *out);
/* Whether a section of p draws of each depth only the rows it needs
 * (beams: ct_beams_intensity_rows(); along y, of the beams transposed)
 * rather than the full slice. */
int ct_section_from_rows(const ct_propagator *p);

#endif
