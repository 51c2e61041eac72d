/*
 * propagate/beams.h -- geometric optics without noise (beams.c; not
 * installed): the light of each grid triangle laid on its image by exact
 * area coverage. The scratch holds one slice's accumulation: one per
 * thread.
 */
#ifndef CT_PROPAGATE_BEAMS_H
#define CT_PROPAGATE_BEAMS_H

#include "screen/light.h"

typedef struct ct_beams ct_beams;
typedef struct ct_beam_scratch ct_beam_scratch;
ct_status ct_beams_create(size_t n, size_t cells_per_pixel, ct_beams **out);
/* Traces heights h [N x N, m]: the vertices in shadow (screen/shadow.c)
 * and those whose facet faces away from the sun carry no power. */
ct_status ct_beams_set_heights(ct_beams *b, const double *h, double tile, const ct_refraction *light);
/* The share of the vertices in shadow. */
double ct_beams_shadowed(const ct_beams *b);
ct_status ct_beam_scratch_create(const ct_beams *b, ct_beam_scratch **out);
/* A scratch whose slices are drawn on a grid F times finer (F N x F N,
 * the surface pixel (i, j) the fine pixels F i .. F i + F - 1 each way):
 * ct_beams_intensity() into F N x F N, and its rows (of the F N).
 * F = 1 is ct_beam_scratch_create(). */
ct_status ct_beam_scratch_create_fine(const ct_beams *b, size_t fine, ct_beam_scratch **out);
void ct_beam_scratch_destroy(ct_beam_scratch *s);
/* CT_EINVAL if depth z is too far for the rasterizer's coordinates. */
ct_status ct_beams_check_depth(const ct_beams *b, double z);
/* Columns a beam slice's accumulator draws either side of an N-wide tile
 * (folded onto it once per row): CT_BEAM_MARGIN, or N / 2 for N < 128. Under a
 * pool-like 512^2 surface 1.7% of a slice's row parts cross the seam at
 * 2.5 m, and none by more than 64 columns down to 5 m (counted). */
#define CT_BEAM_MARGIN 64
static inline size_t ct_beam_margin(size_t n) { return n / 2 < CT_BEAM_MARGIN ? n / 2 : CT_BEAM_MARGIN; }
/* The slice at depth z into out: the scratch's grid (N x N, or F N x F N). */
void ct_beams_intensity(const ct_beams *b, double z, ct_beam_scratch *s, ct_precision precision, void *out);
/* Only rows first .. first + count - 1 of the slice (mod N; the rest of
 * out is left as it was), at a cost that falls with the rows the light
 * reaching them comes from: what a section needs. */
void ct_beams_intensity_rows(const ct_beams *b, double z, ct_beam_scratch *s, ct_precision precision, size_t first,
                             size_t count, void *out);
/* The same beams with x and y swapped (heights, travels, powers
 * transposed): its slices are the transposes of b's, so a section along y
 * draws rows of it. A copy of b's arrays; its own scratch fits b's too. */
ct_status ct_beams_transposed(const ct_beams *b, ct_beams **out);
void ct_beams_destroy(ct_beams *b);

#endif
