/*
 * caustab/job.h -- the whole job: surface -> screen -> depth stack -> every output,
 * its hooks and results, and planning (what a build will cost).
 * Part of caustab.h (include that): its conventions hold here.
 */
#ifndef CAUSTAB_JOB_H
#define CAUSTAB_JOB_H

#include "io.h"
#include "optics.h"
#include "surface.h"

#ifdef __cplusplus
extern "C" {
#endif

/* -------------------------------------------------------------------- jobs */

/* A whole build: surface -> screen -> depth stack -> every output file,
 * frame by frame. What ct_job_run does, in order: make the surface; take
 * the heights of every frame to find the largest slope (for the sampling
 * rule and AUTO); choose the wavelength; plan the propagator; report
 * warnings (refusing under strict before any file is opened); then for each
 * frame set the screen and stream its depth slices into every writer. */
typedef struct ct_job {
    ct_surface_params surface;
    const char *heightmap_path;  /* recorded in metadata; NULL if none */
    ct_wavelength_rule wavelength_rule;
    double wavelength;           /* [m], for CT_WAVELENGTH_GIVEN */
    double ior;
    ct_propagator_kind propagator;
    ct_precision precision;
    ct_fft_effort effort;
    const double *depths;        /* [m] >= 0 */
    size_t depth_count;
    const double *times;         /* [s], one per frame */
    size_t frame_count;
    int animated;                /* outputs get a frame axis */
    int threads;                 /* >= 1 */
    const char *const *outputs;  /* paths; the extension picks the format */
    size_t output_count;
    int strict;                  /* warnings become errors (CT_EINVAL) */
    const char *wisdom;          /* FFTW wisdom file prefix, or NULL: the job
                                    loads and saves wisdom + "-N" (ct_wisdom_load),
                                    N the grid size, saving only what is new */
    ct_output_options options;   /* per-format options of the outputs */
    size_t supersample;          /* ray, beam: S x S rays (ray) or cells (beam) a
                                    pixel, at every depth; 0: rays 1, and the
                                    beam refines itself to beam_tolerance
                                    (ct_beam_refinement); the CLI's --rays S */
    size_t disk_resolve;         /* beam with supersample given:
                                    ct_optics.disk_resolve at every depth (0:
                                    none); the CLI's --disk-resolve F */
    double beam_tolerance;       /* beam with supersample 0: the refinement's
                                    bound on the estimated error
                                    (ct_beam_refinement; 0 = CT_BEAM_TOLERANCE);
                                    the CLI's --beam-tolerance E */
    ct_sun sun;                  /* direction and disk */
    ct_water water;              /* the water's scattering at 550 nm (zero:
                                    none); each channel takes it at its own
                                    wavelength, a mono table at 550 nm */
    ct_sky sky;                  /* the sky's share of the light (zero: none),
                                    at each channel's wavelength, a mono
                                    table's at 550 nm */
    int fresnel;                 /* rays, beams: each carries its facet's Fresnel
                                    transmittance, relative to a flat surface's
                                    (the mean is then near 1, not exactly 1) */
    double irradiance;           /* > 0: the table in absolute irradiance on the
                                    horizontal plane, for this irradiance of the
                                    sun on a plane facing it (any unit: W/m^2,
                                    lux), i.e. the relative table times
                                    irradiance * sin(elevation) * T(flat) --
                                    with water or a sky, also times the
                                    light's fall with depth, e^(-K_sun z) +
                                    f0 / (1 - f0) e^(-K_sky z) (ct_sky: the
                                    sun's and the sky's); 0: relative to a
                                    flat surface (mean 1) */
    size_t channel_count;        /* 0, or 1 with channels[0] unnamed: mono,
                                    with ior (water and sky at 550 nm); else
                                    the channels below, 1 .. CT_MAX_CHANNELS
                                    (ct_channels_rgb, ct_channels_wavelengths),
                                    each its own ior and wavelength */
    ct_channel channels[CT_MAX_CHANNELS];
    size_t max_memory;           /* refuse a build whose predicted peak memory
                                    (ct_job_memory) is larger [bytes]; 0 = none */
    size_t out_size;             /* lateral samples of the outputs, <= N: slices
                                    are resampled by out_filter, the mean kept;
                                    0 = N */
    ct_out_filter out_filter;    /* how out_size resamples (CT_OUT_AREA) */
    size_t frame_begin, frame_end; /* animations: build only frames [begin,
                                    end) of the loop (0-based; end 0 = all),
                                    for per-frame outputs (.vdb .exr .png);
                                    ranges may run side by side (each keeps
                                    its own list of frames) */
    const char *surface_out;     /* or NULL: write the heights h(x, y) [m] of
                                    every frame built, .npy (float64) or .exr
                                    (FLOAT Y): PATH for a still, PATH with
                                    ".FFFF" (frame from 1) before the
                                    extension for an animation */
    int resume;                  /* animations: keep the frames every output
                                    already has complete (checked against
                                    PATH.frames: sizes, CRC-32s, job id) and
                                    build only the rest */
    size_t slice_begin, slice_end; /* build only the slices [begin, end) of the
                                    order they are built in (slice f *
                                    depth_count + d is depth d of frame f;
                                    end 0 = all) -- and of those only begin,
                                    begin + step, begin + 2 step, ... with
                                    slice_step > 1: processes sharing one
                                    table (build/caustab-mpi). Each built
                                    slice goes to hooks->slice; the writers
                                    take the frames of the frame range (and
                                    only those), the slices built elsewhere
                                    from hooks->fetch. A frame's
                                    --surface-out heights are written by
                                    the job that builds its first depth. */
    size_t slice_step;           /* 0 or 1: every slice of the range */
} ct_job;

/* Defaults, chosen to be what sunlight does: ct_surface_params_default's
 * ocean (pool-like ripples on a 1 m tile, N = 512; not the 4 m tile of
 * ct_job_preset_pool), water,
 * beams (noise-free geometric optics) in float, the real sun (radius
 * CT_SUN_RADIUS) overhead; the auto wavelength for a wave propagator;
 * FFTW_MEASURE, one thread; no depths, times or outputs. Stam's setting
 * (a plane wave overhead, lambda = 2 dx, ASM) is ct_job_preset_stam96. */
CT_API void ct_job_default(ct_job *job);
/* The channels a table of job holds: channel_count where channels[0] is
 * named (a channel axis, even for one), else 1 (mono: no channel axis). */
CT_API size_t ct_job_channel_count(const ct_job *job);
/* Stam's "Random Caustics" setting on top of whatever job holds: the
 * angular spectrum with lambda = 2 dx (Moravec), a point sun overhead. */
CT_API void ct_job_preset_stam96(ct_job *job);
/* A sunny swimming pool on top of whatever job holds: a 4 m tile at N =
 * 1024 (3.9 mm samples; the scenes' pool repeats at most 3 times), ripples
 * of a 1 m/s breeze (wind 1, rms slope 0.06, damped below 1 cm: the
 * classic bright net with cells of 5 .. 15 cm at 1 .. 2 m), moving at 0.3 x
 * real time so that frames 1/24 s apart correlate ~0.75 at 1.4 m (real
 * speed: ~0.25, a pattern that boils at 24 fps). */
CT_API void ct_job_preset_pool(ct_job *job);
/* Open water on top of whatever job holds: a physical sea -- Elfouhaily's
 * spectrum in its own amplitudes under a 3 m/s wind (fully developed), on
 * an 8 m tile at N = 1024 (7.8 mm, 98% of its slope variance), real
 * speed, sea water's index (1.3394: salinity 35), coastal water
 * (ct_water_preset "coastal") under a clear sky, each facet weighted by its
 * Fresnel transmittance (fresnel = 1: rays and beams; clear it for a wave
 * propagator, whose screen has none). */
CT_API void ct_job_preset_sea(ct_job *job);

typedef enum ct_warning {
    CT_WARN_ALIASING = 0,  /* slope past the sampling limit */
    CT_WARN_EVANESCENT,    /* energy lost to evanescent bins */
    CT_WARN_FRESNEL,       /* Fresnel phase error too large */
    CT_WARN_FROZEN,        /* loop quantization froze modes */
    CT_WARN_MEMORY,        /* plan: the build's peak memory is near or past the limit */
    CT_WARN_UNRESOLVED,    /* the grid misses over a third of the sea's slope variance */
    CT_WARN_TILE,          /* the tile's own waves focus above the deepest depth */
    CT_WARN_ACCURACY       /* beam: the estimated error passes the tolerance */
} ct_warning;

/* Thresholds of the warnings. */
#define CT_EVANESCENT_WARN 1e-3   /* share of energy */
#define CT_FRESNEL_WARN 0.1       /* phase error [rad] at the deepest depth */

typedef struct ct_job_hooks {
    /* Each warning as one line (no newline). May be NULL. */
    void (*warning)(void *user, ct_warning kind, const char *message);
    /* After every slice: done of total slices. May be NULL. */
    void (*progress)(void *user, size_t done, size_t total);
    /* Polled after every slice: nonzero stops the job with CT_ECANCELED
     * (temporaries removed; nothing at the output paths but the frames of
     * an animation already complete). May be NULL. */
    int (*cancel)(void *user);
    /* Information that is neither warning nor error (what a resume keeps
     * and why it keeps no more), one line each. May be NULL. */
    void (*note)(void *user, const char *message);
    /* Every slice built, as the writers get it (out_size^2 values, or N^2,
     * times the channels, [y][x][channel], in the job's precision and the
     * host's byte order; valid during the call only), after they got it,
     * in the order of building, on the thread that called ct_job_run.
     * Nonzero stops the job with CT_EIO (the hook says why to its own
     * user). With it a job may have no outputs. May be NULL. */
    int (*slice)(void *user, size_t frame, size_t depth, const void *values);
    /* With a slice range and outputs: the slices of the frames the writers
     * take that the range leaves out (another process builds them), into
     * values (ct_job_slice_bytes), in the order they are written; nonzero
     * stops the job with CT_EIO. Needed then; else unused. */
    int (*fetch)(void *user, size_t frame, size_t depth, void *values);
    void *user;
} ct_job_hooks;

typedef struct ct_job_result {
    double wavelength;       /* [m], as chosen */
    double max_slope;        /* over all frames */
    ct_screen_report report; /* of frame 0 */
    ct_surface_stats stats;
    size_t warnings;
    size_t slice_bytes;      /* bytes of one slice */
    double compute_seconds;  /* wall time in the depth stacks (slices, and
                                the writers they feed), setup excluded */
    double slice_seconds;    /* thread time computing slices, summed over
                                the compute threads (<= threads x the above) */
    double write_seconds;    /* thread time in the writers, every output,
                                encoding threads included, finish too (it
                                overlaps the compute, so it may exceed
                                compute_seconds) */
    size_t slowest_output;   /* index in job->outputs of the slowest writer */
    double slowest_output_seconds; /* and its time */
    char job_id[CT_JOB_ID_LEN + 1]; /* the table's id (ct_table_id): what the
                                frame lists of its animations record */
    size_t frames_kept;      /* resume: frames found complete, not rebuilt */
    size_t frames_built;     /* frames computed (of the range, if one) */
    size_t slices_built;     /* slices computed (of the ranges, if any) */
    /* A low sun (ray, beam): the elevation [deg] below which the surface's
     * waves shadow each other (atan of the steepest slope toward the sun:
     * 0 for a flat one; NaN: not measured, a static surface's steepest
     * slope faces the sun), and the share of a frame's N x N samples in
     * shadow, the largest (in frame shadowed_frame, from 0) and the mean
     * over the table's frames; 0 under a sun above the onset. */
    double shadow_onset_deg;
    double shadowed_share, shadowed_mean;
    size_t shadowed_frame;
    ct_beam_refinement refinement;  /* the default beam's (rays 0: none made) */
} ct_job_result;

/* One vertical section instead of the table (caustab slice): the line along
 * x at y = position (axis 'x') or along y at x = position (axis 'y'), at
 * every depth, made as ct_section_create makes it: summed from the
 * spectrum on the calling thread (waves under a point sun overhead); beams,
 * of each depth only the rows (columns) the line needs, one section per
 * job->threads thread, each taking every threads-th depth (to float
 * rounding the table's row); otherwise from each depth's full slice, made
 * on job->threads threads as ct_job_run makes it (a line on the grid is
 * the table's bit for bit). Written to job->outputs as a [depth][x] (or
 * [depth][y]) image: .npy (shape (depths, N)), .exr, .png. One frame
 * (job->times[0]). The progress and cancel hooks are called on the calling
 * thread as depths complete. */
CT_API ct_status ct_section_run(const ct_job *job, int axis, double position, const ct_job_hooks *hooks,
                       ct_job_result *result);

/* Runs the job. hooks and result may be NULL. On failure no output file is
 * left at any output path, except the frames of an animation that were
 * complete before it (per-frame formats), which job->resume continues from. */
CT_API ct_status ct_job_run(const ct_job *job, const ct_job_hooks *hooks, ct_job_result *result);

/* ---------------------------------------------------------------- planning */

/* Predicted peak resident memory of ct_job_run [bytes], from the sizes
 * alone (nothing is allocated): surface, propagator, one workspace and two
 * slices per thread, rays, the sun filter, and what each writer holds (only
 * VDB holds the volume). */
CT_API size_t ct_job_memory(const ct_job *job);

#define CT_PLAN_MAX_OUTPUTS 16
#define CT_PLAN_MAX_WARNINGS 8
typedef struct ct_plan {
    double wavelength;            /* [m], as the build would choose it */
    double max_slope, lambda_min; /* the sampling rule */
    double margin;                /* wavelength / lambda_min */
    double evanescent_share;      /* of frame 0's screen */
    double fresnel_error;         /* [rad] at the deepest depth */
    size_t slices;                /* frames x depths */
    size_t transforms;            /* 2D FFT-sized transforms of the build */
    size_t peak_memory_bytes;     /* ct_job_memory */
    double calibration_seconds;   /* one 2D single-precision FFT of size N here */
    double predicted_seconds;     /* the whole build */
    size_t output_bytes[CT_PLAN_MAX_OUTPUTS]; /* per output, all its files */
    size_t output_bytes_total;
    double shadow_onset_deg;      /* ray, beam: the elevation [deg] below which the waves
                                     shadow each other (NaN: not measured, none) */
    double shadowed_share, shadowed_mean; /* the largest and the mean share of a frame's
                                     N x N samples in shadow (ct_job_result's) */
    size_t shadowed_frame;        /* the frame of the largest (from 0) */
    ct_beam_refinement refinement;/* beam: the estimate of the table's error, and the refinement
                                     the build would choose (given: the job's supersample and
                                     disk_resolve); probes 0 for other propagators */
    size_t warning_count;         /* the warnings a build would give, strict or not */
    ct_warning warning_kinds[CT_PLAN_MAX_WARNINGS];
    char warnings[CT_PLAN_MAX_WARNINGS][400]; /* one line each, as a build says them */
} ct_plan;

/* What a build would do and cost, without building: chooses the wavelength
 * and reports on frame 0's screen like ct_job_run, times one transform. A
 * job over its max_memory is not set up (it would be refused): its
 * wavelength and screen fields are NaN, and a warning says so. */
CT_API ct_status ct_job_plan(const ct_job *job, ct_plan *plan);

#ifdef __cplusplus
}
#endif
#endif
