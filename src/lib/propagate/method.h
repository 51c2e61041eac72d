/*
 * propagate/method.h -- the interface every propagator implements (not
 * installed). A propagator is one file defining a const struct ct_method
 * (waves.c: asm and fresnel; rays.c: ray; beams.c: beam) and one line in
 * the table in propagate.c, which only dispatches: the ct_propagator of
 * the public API is a method's state with the light, the filters of each
 * slice (filter/) and the checks every kind shares.
 *
 * Threads: a method's state is read only once its screen is set (any
 * number of threads at once, each with its own scratch).
 */
#ifndef CT_PROPAGATE_METHOD_H
#define CT_PROPAGATE_METHOD_H

#include "core/base.h"
#include "screen/light.h"
#include "caustab/optics.h"

/* What a method's size and cost models are told: sizes in double, so that
 * any size_t a library caller passes is safe. */
struct ct_method_size_in {
    double n;            /* N */
    double value;        /* bytes of a value: 4 (float) or 8 (double) */
    double supersample;  /* S: S x S rays or cells a pixel (1 for waves) */
    double fine;         /* F of the disk's finer grid (1: none) */
    int oblique;         /* the sun not overhead */
};
/* ... and what they answer (memory.c, plan.c). */
struct ct_method_size_out {
    double state;        /* bytes its state holds beside what tracing keeps */
    double scratch;      /* bytes of one thread's scratch */
    double traced;       /* bytes a geometric method keeps of the traced surface
                            (held while set and after: counted in the set-up's peak too) */
    double transforms;   /* full-grid FFTW transforms per slice */
    double slice_cost;   /* a slice's time in calibration transforms (make bench) */
};

/* Its name is the kind's in ct_name(CT_NAMES_PROPAGATOR) (names.c). */
struct ct_method {
    /* Traces heights: no wavelength, no fields, S x S rays or cells a
     * pixel (ct_optics.supersample). */
    int geometric;
    /* Its state for these optics (checked by propagate.c: n, tile,
     * wavelength, ior, sun, kind, precision, effort); light is the sun's
     * refraction they give. Plans FFTW transforms: one thread at a time. */
    ct_status (*create)(const ct_optics *o, const ct_refraction *light, void **state);
    void (*destroy)(void *state);
    ct_status (*set_heights)(void *state, const double *h);
    /* The share of the traced points the last heights left in shadow (no
     * light: a low sun's waves hide them); NULL: shadows not modelled (the
     * waves). */
    double (*shadowed)(const void *state);
    /* NULL: heights only (the geometric methods). */
    ct_status (*set_field)(void *state, const double *psi0);
    /* One thread's scratch (NULL: none needed). */
    ct_status (*scratch_create)(const void *state, void **scratch);
    void (*scratch_destroy)(void *scratch);
    /* NULL: every finite depth can be made. */
    ct_status (*check_depth)(const void *state, double z);
    /* The slice at depth z [m] before the filters: N x N in o->precision. */
    void (*intensity)(const void *state, double z, void *scratch, void *out);
    /* The same on the F times finer grid of o->disk_resolve, F N x F N
     * (pixel (i, j)'s square the fine pixels F i .. F i + F - 1 each way);
     * NULL: the method has no finer grid. */
    void (*intensity_fine)(const void *state, double z, void *scratch, void *out);
    /* The complex field (2 N^2 doubles, interleaved); NULL: none. */
    void (*field)(const void *state, double z, void *scratch, double *out);
    /* Sections. rows: only rows first .. first + count - 1 (mod N) of the
     * slice, the rest of out left as it was, at a cost that falls with the
     * rows (NULL: whole slices only); transposed: the same method with x
     * and y swapped, whose slices are the transposes (rows along y). */
    void (*rows)(const void *state, double z, void *scratch, size_t first, size_t count, void *out);
    /* The same on the finer grid (rows of F N; NULL: none). */
    void (*rows_fine)(const void *state, double z, void *scratch, size_t first, size_t count, void *out);
    ct_status (*transposed)(const void *state, void **out);
    /* A line summed directly from the screen's spectrum (NULL: none; or
     * line_summable 0 for this state): made at line_create, each depth by
     * line_intensity (N values), freed by line_destroy. */
    int (*line_summable)(const void *state);
    ct_status (*line_create)(const void *state, int axis, double position, void **line);
    void (*line_intensity)(const void *state, void *line, double z, void *out);
    void (*line_destroy)(const void *state, void *line);
    /* The screen's wave report beside ct_propagator_report's common part
     * (NULL: no wavelength, nothing to alias). */
    ct_status (*report)(const void *state, double max_slope, double z_max, ct_screen_report *r);
    /* Its size and cost model (above). */
    void (*size)(const struct ct_method_size_in *in, struct ct_method_size_out *out);
};

extern const struct ct_method ct_method_asm;
extern const struct ct_method ct_method_fresnel;
extern const struct ct_method ct_method_ray;
extern const struct ct_method ct_method_beam;

/* The method of a kind, or NULL for an unknown one (propagate.c). */
const struct ct_method *ct_method_of(ct_propagator_kind kind);

#endif
