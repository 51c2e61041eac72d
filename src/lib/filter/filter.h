/*
 * filter/filter.h -- the per-depth filters of a slice, after propagation
 * (not installed).
 *
 * What blurs or dims a slice as a linear, shift-invariant function of depth
 * alone is a filter: the sun's disk (sun_disk.c), the water's scattering
 * (water.c) and the sky's light (sky.c). Each is one file defining a const
 * struct ct_filter and an adder, ct_filters_add_NAME(); the stage
 * (stage.c) owns the one real transform pair every filter shares and, per
 * slice, multiplies the slice's spectrum once by the product of the gains
 * of the filters that are not the identity at its depth (each gain made
 * into the one buffer: the first writes it, the others multiply); a
 * filter that is a constant (the sky's 1 - f) only scales, and where no
 * kernel acts the slice is scaled and offset without a transform. A filter whose
 * kernel is compact (a few rows) also gives any single row of its result
 * directly in real space, so a section need not make the whole slice.
 *
 * Every filter's kernel is non-negative and its offset too, so a
 * non-negative slice stays non-negative: what the transforms' rounding
 * leaves below 0 is set to 0.
 *
 * Threads: the stage and its filters are read only once made (any number
 * of threads at once); each thread has its own scratch.
 */
#ifndef CT_FILTER_FILTER_H
#define CT_FILTER_FILTER_H

#include "core/base.h"
#include "screen/light.h"     /* ct_refraction */
#include "caustab/optics.h"  /* ct_precision, ct_fft_effort */

/* What a filter may use to make its gain: the stage's forward r2c in the
 * slices' precision (an fftw(f)_plan, executed with the new-array call on
 * these buffers: N x N real, N x (N/2+1) complex), one thread's. */
struct ct_filter_transform {
    const void *fwd;
    void *real, *spec;
};

/* The table each filter implements; self is the filter's own state
 * (made by its adder, destroyed with the stage), scratch one thread's. */
struct ct_filter {
    const char *name;
    ct_status (*scratch_create)(const void *self, void **scratch);
    void (*scratch_destroy)(void *scratch);
    /* Whether the filter leaves a slice at depth z [m] as it is. */
    int (*identity)(const void *self, double z);
    /* Its gain at depth z (not the identity there), in the slices'
     * precision, into gain: the transfer function on the r2c half spectrum
     * ([l][m], N x (N/2+1) real: every kernel here is centrally
     * symmetric), times the 1/N^2 of the transform pair; with multiply,
     * gain holds another filter's already (its 1/N^2 too) and is
     * multiplied by this one's transfer function (without a second 1/N^2).
     * The stage passes the transform's buffers free to use. NULL for a
     * filter with a scale. */
    void (*gain)(const void *self, void *scratch, const struct ct_filter_transform *t, double z, int multiply,
                 void *gain);
    /* Or a constant gain at depth z: the slice times it (the sky's 1 - f),
     * applied without a transform where no gain filter acts. */
    double (*scale)(const void *self, double z);
    /* Rows above and below a row of its result that the row reads at
     * depth z (transposed: columns either side); NULL for a kernel that is
     * not compact. */
    size_t (*reach)(const void *self, double z, int transposed);
    /* Row y of its result at depth z (not the identity there) from the
     * slice's rows y - R .. y + R (R = reach(); no other row is read), into
     * out (N doubles); transposed: slice is a slice's transpose and out its
     * column y. */
    void (*row)(const void *self, void *scratch, double z, const void *slice, size_t y, int transposed, double *out);
    /* A constant it adds after its gain at depth z (the sky's uniform
     * light), or NULL for none. The kernels of the others keep a constant
     * as it is, so where it is added among them does not matter. */
    double (*offset)(const void *self, double z);
    void (*destroy)(void *self);
};

/* The stage of N x N slices in one precision. Create and destroy on one
 * thread (FFTW's planner). */
typedef struct ct_filters ct_filters;
typedef struct ct_filters_scratch ct_filters_scratch;
ct_status ct_filters_create(size_t n, ct_precision precision, ct_fft_effort effort, ct_filters **out);
/* Adds a filter; the stage owns self from now on (destroyed at once if
 * adding fails). */
ct_status ct_filters_add(ct_filters *st, const struct ct_filter *filter, void *self);
/* The slices' side N and precision. */
size_t ct_filters_size(const ct_filters *st);
ct_precision ct_filters_precision(const ct_filters *st);
void ct_filters_destroy(ct_filters *st);
/* One thread's buffers: three N^2 arrays in the slices' precision, a
 * fourth once two filters are held, and each filter's own. */
ct_status ct_filters_scratch_create(const ct_filters *st, ct_filters_scratch **out);
void ct_filters_scratch_destroy(ct_filters_scratch *s);
/* Filters the slice at depth z [m] in place (N x N in the stage's
 * precision; any alignment). */
void ct_filters_apply(const ct_filters *st, ct_filters_scratch *s, double z, void *slice);
/* Whether rows can be had directly (ct_filters_row): at most one filter,
 * its kernel compact. */
int ct_filters_compact(const ct_filters *st);
/* For a compact stage: the rows either side a row of the result reads at
 * depth z (0 where it is the identity), and row y of the result into out
 * (N doubles); returns 0, out untouched, where the stage is the identity
 * at z (the row is the slice's own). */
size_t ct_filters_reach(const ct_filters *st, double z, int transposed);
int ct_filters_row(const ct_filters *st, ct_filters_scratch *s, double z, const void *slice, size_t y, int transposed,
                   double *out);

/* The stage's size and cost model (memory.c, plan.c): for slices of side
 * n [values], with the sun's disk, the water's scattering and the sky's
 * light or not, one thread's
 * scratch [bytes], full-grid transforms a slice, and a slice's time in
 * calibration transforms (make bench: the pair ~1.5). All 0 without a
 * filter. */
struct ct_filters_size {
    double scratch, transforms, slice_cost;
};
struct ct_filters_size ct_filters_model(double n, int sun_disk, int water, int sky);

/* The filters (one file each). The sun's disk of angular radius
 * radius_deg (sun_disk.c): the slice averaged over the disk's directions,
 * a convolution with the disk's image on the plane at depth z, weighted
 * by the image's area in each pixel. tile [m] is the grid's side. */
ct_status ct_filters_add_sun_disk(ct_filters *st, double tile, const ct_refraction *light, double radius_deg);
/* The same; within_pixel: where the disk's image reaches no further than
 * a pixel from its centre, a 3 x 3 kernel of the image's second moments
 * (else: the identity inside its own pixel, the areas' weights beyond). */
ct_status ct_filters_add_sun_disk_within(ct_filters *st, double tile, const ct_refraction *light, double radius_deg,
                                         int within_pixel);
/* Whether the disk's image at depth z [m] lies inside its own pixel of side
 * pixel [m] (the sun disk filter is the identity there). */
int ct_sun_disk_within_pixel(const ct_refraction *light, double radius_deg, double pixel, double z);
/* The water's small-angle scattering (water.c): the slice convolved with
 * the compound-Poisson law of the forward-scattered light's displacement
 * on its way down along the refracted sun's direction; water->scattering
 * as it is at the light's wavelength. */
ct_status ct_filters_add_water(ct_filters *st, double tile, const ct_refraction *light, const ct_water *water);

/* The sky's light (sky.c): a slice becomes (1 - f) I + f, f the sky's
 * share at depth z from f0 just below the surface and the diffuse
 * attenuations of the sun's and the sky's light [1/m]
 * (ct_sky_share_at). */
ct_status ct_filters_add_sky(ct_filters *st, double f0, double k_sun, double k_sky);
double ct_sky_share_at(double f0, double k_sun, double k_sky, double z);

/* The light below the surface for optics o (sky.c): the sky's share f0 just
 * below it, the diffuse attenuations of the sun's light along the refracted
 * direction and of the sky's [1/m], in o's water at o's light_nm (0: 550). */
struct ct_light_below {
    double f0, k_sun, k_sky;
};
struct ct_light_below ct_light_below_of(const ct_optics *o, const ct_refraction *light);
/* The downwelling irradiance at depth z relative to the sun's just below
 * a flat surface: e^(-k_sun z) + f0 / (1 - f0) e^(-k_sky z) (overcast, f0 =
 * 1: e^(-k_sky z), the diffuse light taken as the given one). */
double ct_light_level(const struct ct_light_below *l, double z);

/* Fournier-Forand's phase function (water.c) for particles of relative
 * index n and Junge slope mu: the share of scattering within psi
 * [radians] of the forward direction, the backscatter fraction, and the
 * slope that gives a backscatter fraction (CT_EINVAL past what n reaches). */
double ct_ff_share(double n, double mu, double psi);
double ct_ff_backscatter(double n, double mu);
ct_status ct_ff_slope(double n, double backscatter, double *mu);

#endif
