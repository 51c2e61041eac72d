/*
 * internal.h -- helpers shared by the library's modules; not installed.
 * Error paths stay one line long: CT_FAIL(code, fmt, ...) records the
 * message for ct_last_error() and returns the code; CT_TRY forwards a code.
 */
#ifndef CT_INTERNAL_H
#define CT_INTERNAL_H

#include "caustab.h"
#include <stdio.h>

#define CT_PI 3.14159265358979323846
#define CT_TWO_PI 6.28318530717958647692

/* Records a printf-style message for ct_last_error(); returns status. */
ct_status ct_fail(ct_status status, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

#define CT_FAIL(status, ...) return ct_fail((status), __VA_ARGS__)
#define CT_TRY(expr)                                                         \
    do {                                                                     \
        ct_status ct_try_status_ = (expr);                                   \
        if (ct_try_status_ != CT_OK) return ct_try_status_;                  \
    } while (0)

/* a*b, or 0 if it would overflow size_t. */
size_t ct_mul_size(size_t a, size_t b);

/* The frames [*begin, *end) of count that a frame range selects (range_end
 * 0: no range, every frame). */
static inline void ct_frame_span(size_t range_begin, size_t range_end, size_t count, size_t *begin, size_t *end)
{
    *begin = range_end ? range_begin : 0;
    *end = range_end ? range_end : count;
}

/* Reduces x (cycles) to [-0.5, 0.5]: the fractional part that sin/cos need. */
static inline double ct_frac_cycles(double x) { return x - __builtin_rint(x); }

/* sin and cos of 2 pi f for f in [-1/2, 1/2] (a phase in cycles, after
 * ct_frac_cycles): the quadrant q = rint(4 f) taken out exactly (f - q/4
 * is exact there), then Taylor polynomials on [-pi/4, pi/4] to t^17 and
 * t^16 (truncation < 1e-18, within 2 ulp of libm's: tests/test_surface.c).
 * Branch-free, so the loops that call it vectorize, and the same on every
 * CPU given the same FMA contraction. */
static inline void ct_sincos_cycles(double f, double *s_out, double *c_out)
{
    double q = __builtin_rint(4.0 * f);
    double t = CT_TWO_PI * (f - 0.25 * q), t2 = t * t;
    double s = t * (1 + t2 * (-1.0 / 6 + t2 * (1.0 / 120 + t2 * (-1.0 / 5040 + t2 * (1.0 / 362880 +
               t2 * (-1.0 / 39916800 + t2 * (1.0 / 6227020800.0 + t2 * (-1.0 / 1307674368000.0 +
               t2 * (1.0 / 355687428096000.0)))))))));
    double c = 1 + t2 * (-0.5 + t2 * (1.0 / 24 + t2 * (-1.0 / 720 + t2 * (1.0 / 40320 +
               t2 * (-1.0 / 3628800 + t2 * (1.0 / 479001600 + t2 * (-1.0 / 87178291200.0 +
               t2 * (1.0 / 20922789888000.0))))))));
    int qi = (int)q & 3;
    double so = (qi & 1) ? c : s, co = (qi & 1) ? s : c;
    *s_out = (qi & 2) ? -so : so;
    *c_out = ((qi + 1) & 2) ? -co : co;
}


/* Several files that appear together: each is written under its temporary
 * name (created empty by ct_fileset_add); commit syncs and renames them
 * all (their final_paths stay readable until discard); discard removes
 * every temporary not committed and empties the set for reuse. */
typedef struct ct_fileset {
    char **final_paths, **tmp_paths;
    size_t count, capacity;
} ct_fileset;

ct_status ct_fileset_add(ct_fileset *s, const char *path, char **tmp_path);
/* A temporary made elsewhere (tmp, complete or to be completed before
 * commit) joins the set as path's. */
ct_status ct_fileset_adopt(ct_fileset *s, const char *path, const char *tmp);
ct_status ct_fileset_commit(ct_fileset *s);
void ct_fileset_discard(ct_fileset *s);
/* The hot loops are built twice on x86-64 -- for the baseline and for
 * x86-64-v3 (AVX2, FMA) -- and the loader picks one by the CPU (GCC's
 * target_clones): a portable build runs at -march=native speed on the
 * machines that have it. CT_HOT marks an entry point; its helpers are
 * CT_INLINE, so they are compiled into each copy. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(CT_NO_CLONES)
#define CT_HOT __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define CT_HOT
#endif
#define CT_INLINE static inline __attribute__((always_inline))

/* The FFTW planner flag of each ct_fft_effort (screen.c; for the
 * propagators, the sun's disk, the cost calibration). */
unsigned ct_fftw_flags(ct_fft_effort effort);

/* Bytes as a size_t, SIZE_MAX for anything larger (no wrap, no UB): the
 * size models (memory.c, plan.c) compute in double. */
static inline size_t ct_saturate_size(double bytes) { return bytes < 0x1p64 - 0x1p12 ? (size_t)bytes : SIZE_MAX; }

/* The mode a new file gets here (0666 less the umask), for temporaries. */
unsigned ct_default_file_mode(void);
/* Starts writing fp's data to the disk without waiting (Linux:
 * sync_file_range; elsewhere nothing), so that the fsync at commit finds
 * little left: a 64 MiB .npy on this machine's disk waited ~40 ms there. */
void ct_start_writeback(FILE *fp);
/* fsync a file written under tmp (path names it in messages). */
ct_status ct_fsync_path(const char *tmp, const char *path);

/* FFTW_ESTIMATE plans use whatever wisdom is in memory, so the set-up's
 * double-precision transforms (the ocean, its slopes) would round
 * differently in the second job of a process, or after a wisdom file was
 * read. The set-up runs between these two: the double wisdom set aside
 * (forgotten) and restored (NULL is fine). */
char *ct_wisdom_set_aside(void);
void ct_wisdom_restore(char *wisdom);
/* Both precisions' wisdom in memory as one string (malloc'd, or NULL). */
char *ct_wisdom_snapshot(void);

/* fn(ctx, begin, end) over [0, count) in at most threads contiguous parts
 * at once, the calling thread taking the first (parallel.c). Each index is
 * computed by the same code whatever the split, and a thread that cannot
 * start has its part run here: no failure, no change of any value. */
typedef void (*ct_range_fn)(void *ctx, size_t begin, size_t end);
void ct_parallel_for(int threads, size_t count, ct_range_fn fn, void *ctx);
/* Seconds on the monotonic clock (parallel.c): the library's timings. */
double ct_wall_seconds(void);

/* Large arrays (buffers.c): 2 MiB aligned on transparent huge pages from
 * 2 MiB up, 64-byte aligned below (any FFTW plan runs on them); NULL for
 * 0 bytes or out of memory. Freed with ct_free_big. */
void *ct_alloc_big(size_t bytes);
void ct_free_big(void *ptr);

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

/* ct_stack_run_channels that also adds to *compute_seconds the time its
 * compute threads spent computing slices (summed over threads). */
ct_status ct_stack_run_timed(const ct_propagator *const *props, size_t channels, const double *z, size_t count,
                             int threads, ct_slice_fn fn, void *user, double *compute_seconds);

/* Whether ct_job_run builds frame 1 once more for the PNG exposure of an
 * animation (build.c; plan.c counts it). */
int ct_job_png_exposure_pass(const ct_job *job);

/* An encoded slice (writer.h: encode, slice_encoded): data holds the bytes
 * of a file, aux what else the format keeps of the slice (a PNG contact
 * sheet's thumbnail), scratch the encoder's working memory. Each buffer
 * grows as needed and is kept for the next slice; free with ct_blob_free. */
typedef struct ct_blob {
    unsigned char *data;
    size_t size, cap;
    void *aux;
    size_t aux_cap;
    void *scratch;
    size_t scratch_cap;
} ct_blob;

/* *buf holds at least bytes (reallocated when *cap is smaller); 0 or -1. */
int ct_blob_reserve(void **buf, size_t *cap, size_t bytes);
/* Appends bytes to blob->data; 0 or -1 when out of memory. */
int ct_blob_append(ct_blob *blob, const void *bytes, size_t count);
void ct_blob_free(ct_blob *blob);
/* blob->data as the file tmp (path names it in messages). */
ct_status ct_blob_write_file(const char *tmp, const char *path, const ct_blob *blob);

/* Writers that encode off the writing thread (writer.c): whether w's
 * format can, encode itself (thread-safe, w is only read), and the ordered
 * write of what encode made; together they equal ct_writer_slice. */
int ct_writer_can_encode(const ct_writer *w);
ct_status ct_writer_encode(const ct_writer *w, size_t frame, size_t depth, const void *slice, ct_blob *blob);
ct_status ct_writer_slice_encoded(ct_writer *w, size_t frame, size_t depth, const ct_blob *blob);
/* ct_writer_finish in two halves (writer.c): what the format kept for the
 * end into its temporaries (writers may run it side by side: it touches
 * only w), then the files renamed into place and recorded. */
ct_status ct_writer_finish_files(ct_writer *w);
ct_status ct_writer_commit(ct_writer *w);

/* The encoder pool (encoder.c): slices copied into a ring of slots, their
 * encodable outputs encoded by threads, written in order by the thread
 * that submits (a slot is reused only after its slice is written, so
 * memory is slots x (slice + its encodings)). Output is bitwise the same
 * for any thread count: encoding is a pure function of the slice. */
typedef struct ct_encoder ct_encoder;
ct_status ct_encoder_create(int threads, size_t slots, size_t slice_bytes, ct_writer *const *writers,
                            size_t writer_count, ct_encoder **out);
/* Queues (frame, depth, slice) for the writers marked in active[] (the
 * array is read now): those that cannot encode are written at once; the
 * others when their encodings are done. Writes whatever is ready, in
 * order, before returning; waits only while every slot is taken.
 * seconds[o] accumulates each writer's time (encoding included). */
ct_status ct_encoder_submit(ct_encoder *e, const unsigned char *active, size_t frame, size_t depth, const void *slice,
                            double *seconds);
/* Waits for every queued slice and writes it. */
ct_status ct_encoder_flush(ct_encoder *e, double *seconds);
/* Waits for the encoding threads and discards what was not written. */
void ct_encoder_destroy(ct_encoder *e);

/* path with its extension replaced: "a/b.exr" + ".d0003.exr" -> "a/b.d0003.exr"
 * (malloc'd; NULL when out of memory). */
char *ct_path_with_suffix(const char *path, const char *suffix);

/* The header of a .npy file (npy.c); ct_npy_read_header leaves fp at the
 * first value. */
#define CT_NPY_MAX_DIMS 5
typedef struct ct_npy_header {
    int width;       /* bytes per value: 4 or 8 (float32 / float64) */
    int big_endian;
    int fortran;     /* column-major data */
    int ndim;
    size_t dims[CT_NPY_MAX_DIMS];
} ct_npy_header;

ct_status ct_npy_read_header(const char *path, FILE *fp, ct_npy_header *h);
int ct_npy_needs_swap(const ct_npy_header *h);
double ct_npy_decode(const unsigned char *p, int width, int swap);
/* A version 1.0 header for little-endian floats of width 4 or 8 bytes and
 * a shape like "(3, 512, 512)" into buf; returns its length (a multiple of
 * 64), or 0 if buf is too small. */
size_t ct_npy_header_bytes(unsigned char *buf, size_t size, int width, const char *shape);

/* Downsampling of N x N slices to M x M, by area or band (resample.c). */
typedef struct ct_resampler ct_resampler;
ct_status ct_resampler_create(size_t n, size_t m, ct_out_filter filter, ct_precision precision, ct_resampler **out);
void ct_resampler_run(ct_resampler *r, const void *slice, void *out);
void ct_resampler_destroy(ct_resampler *r);

/* The sun's light entering the water (sun.c): Snell's law in vector form
 * at each facet, and the power the facet intercepts. */
typedef struct ct_refraction {
    double elevation_deg;
    double d[3];        /* unit direction of travel in air, (x, y, depth) */
    double toward[2];   /* unit horizontal vector toward the sun */
    double eta, ior;    /* 1/n, n */
    double sin_i;       /* sine of the incidence angle (cos of the elevation) */
    double cot_e;
    double flat[2];     /* lateral travel per meter of depth under a flat surface [m/m] */
    int fresnel;        /* weight the power by T(local) / T(flat) */
    double t_flat;      /* Fresnel transmittance of a flat surface */
} ct_refraction;

/* The sun's elevation, azimuth and radius within range (names what is not). */
ct_status ct_check_sun(const ct_sun *sun);
void ct_refraction_init(ct_refraction *r, const ct_sun *sun, double ior, int fresnel);
/* At a facet of slope (gx, gy): lateral travel per meter of depth of the
 * refracted light (tx, ty) [m/m], and the power the facet intercepts per
 * unit horizontal area relative to a flat surface (1 overhead; <= 0 where
 * the facet faces away from the sun), with fresnel also times the facet's
 * transmittance over the flat surface's. */
void ct_refract(const ct_refraction *r, double gx, double gy, double *tx, double *ty, double *power);
/* The slope of a facet toward the sun; the elevation [deg] below which the
 * steepest of count facets faces away. */
double ct_slope_toward(const ct_refraction *r, double gx, double gy);
double ct_shadow_elevation(const ct_refraction *r, const double *gx, const double *gy, size_t count);

/* The sun's disk as a convolution of each slice (sun.c): the disk (plans
 * and tables, made once, shared by every thread) and each thread's
 * scratch buffers. */
typedef struct ct_sun_disk ct_sun_disk;
typedef struct ct_sun_scratch ct_sun_scratch;
ct_status ct_sun_disk_create(size_t n, double tile, const ct_refraction *light, double radius_deg,
                             ct_precision precision, ct_fft_effort effort, ct_sun_disk **out);
void ct_sun_disk_destroy(ct_sun_disk *d);
ct_status ct_sun_scratch_create(const ct_sun_disk *d, ct_sun_scratch **out);
void ct_sun_scratch_destroy(ct_sun_scratch *s);
void ct_sun_disk_apply(const ct_sun_disk *d, ct_sun_scratch *s, double z, ct_precision precision, void *slice);
/* The rows above and below its centre the disk's kernel reaches at depth
 * z (0 where it is the identity, or one row wide); transposed: the
 * columns either side. */
size_t ct_sun_disk_reach(const ct_sun_disk *d, double z, int transposed);
/* Row y of ct_sun_disk_apply's result, summed directly from the slice's
 * rows y - R .. y + R (mod N; R = ct_sun_disk_reach(), no other row is
 * read) into out (N doubles): the same weights, rounded apart. Transposed:
 * slice is the transpose of a slice, and out column y of the result, from
 * its rows y - R .. y + R (the kernel's columns). Returns 0, out untouched,
 * where the disk is the identity (the row is the slice's own). */
int ct_sun_disk_row(const ct_sun_disk *d, ct_sun_scratch *s, double z, const void *slice, size_t y, int transposed,
                    double *out);

/* Geometric optics (rays.c): the sun refracted exactly (Snell) at the
 * surface's trigonometric interpolant, S x S rays per pixel splatted into
 * the grid at each depth. */
typedef struct ct_rays ct_rays;
ct_status ct_rays_create(size_t n, size_t supersample, double tile, ct_rays **out);
ct_status ct_rays_set_heights(ct_rays *r, const double *h, const ct_refraction *light);
void ct_rays_intensity(const ct_rays *r, double z, ct_precision precision, void *out);
void ct_rays_destroy(ct_rays *r);

/* Geometric optics without noise (beams.c): the light of each grid
 * triangle laid on its image by exact area coverage. The scratch holds one
 * slice's accumulation: one per thread. */
typedef struct ct_beams ct_beams;
typedef struct ct_beam_scratch ct_beam_scratch;
ct_status ct_beams_create(size_t n, size_t cells_per_pixel, ct_beams **out);
ct_status ct_beams_set_heights(ct_beams *b, const double *h, double tile, const ct_refraction *light);
ct_status ct_beam_scratch_create(const ct_beams *b, ct_beam_scratch **out);
void ct_beam_scratch_destroy(ct_beam_scratch *s);
/* CT_EINVAL if depth z is too far for the rasterizer's coordinates. */
ct_status ct_beams_check_depth(const ct_beams *b, double z);
/* Columns a beam slice's accumulator draws either side of an N-wide tile
 * (folded onto it once per row): CT_BEAM_MARGIN, or N / 2 for N < 128. Under a
 * pool-like 512^2 surface 1.7% of a slice's row parts cross the seam at
 * 2.5 m, and none by more than 64 columns down to 5 m (counted). */
#define CT_BEAM_MARGIN 64
static inline size_t ct_beam_margin(size_t n) { return n / 2 < CT_BEAM_MARGIN ? n / 2 : CT_BEAM_MARGIN; }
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

/* Heights, dh/dx and dh/dy of the heights' trigonometric interpolant on
 * the grid S times finer (S N x S N, [y][x]; sample (i, j) at (i, j) dx / S)
 * into out[0..2] (screen.c). */
ct_status ct_surface_interpolant(const double *h, size_t n, double tile, size_t s, double *out[3]);
/* The spectral gradient of [y][x] heights into gx, gy (screen.c). */
ct_status ct_gradient(const double *h, size_t n, double tile, double *gx, double *gy);
/* Max and rms |grad h| by spectral differentiation, and (toward not NULL)
 * the largest slope along the unit vector toward (screen.c). */
ct_status ct_slope_stats(const double *h, size_t n, double tile, const double *toward,
                         double *max_slope, double *rms_slope, double *max_toward);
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

/* The same, planned once for many height fields (screen.c): create and
 * destroy on one thread (FFTW's planner); stats from any thread at once,
 * each with its own work of ct_slope_work_bytes(n) from ct_alloc_big. */
typedef struct ct_slope_plan ct_slope_plan;
/* from_heights 0: for ct_slope_plan_stats_spectrum only (no r2c planned:
 * 1.2 ms at 512^2). */
ct_status ct_slope_plan_create(size_t n, double tile, int from_heights, ct_slope_plan **out);
size_t ct_slope_work_bytes(size_t n);
void ct_slope_plan_stats(const ct_slope_plan *sp, const double *h, const double *toward, void *work,
                         double *max_slope, double *rms_slope, double *max_toward);
/* The same from the heights' half spectrum (ct_surface_spectrum_with; left
 * as it is): two transforms instead of three, no heights needed. */
void ct_slope_plan_stats_spectrum(const ct_slope_plan *sp, const void *spectrum, const double *toward, void *work,
                                  double *max_slope, double *rms_slope, double *max_toward);
void ct_slope_plan_destroy(ct_slope_plan *sp);

/* The sampling limit 2 dx c max_slope [m] (screen.c). */
double ct_lambda_min(size_t n, double tile, double screen_factor, double max_slope);

/* One screen sample exp(i 2 pi h c), c = ct_screen_cycles_per_meter:
 * the phase is formed in cycles in double and reduced before sin/cos. */
static inline void ct_screen_sample(double h, double cycles_per_meter,
                                    double *re, double *im)
{
    ct_sincos_cycles(ct_frac_cycles(h * cycles_per_meter), im, re);
}

/* Screen phase per meter of height [cycles/m]: c / lambda (ct_screen_factor). */
static inline double ct_screen_cycles_per_meter(double wavelength, double screen_factor)
{
    return screen_factor / wavelength;
}

/* Everything ct_job_run does before the first slice (surface, wavelength,
 * propagator, warnings), then frees it: for ct_job_plan (build.c). */
ct_status ct_job_prepare_only(const ct_job *job, const ct_job_hooks *hooks, ct_job_result *result);
/* What the writers of a job are told about its table (build.c); result
 * gives the chosen wavelength (job_id is left for ct_table_id). */
ct_table_info ct_job_table_info(const ct_job *job, const ct_job_result *result);

/* JSON sidecar with every parameter of the table (sidecar.c), written to
 * tmp (path names it in messages). */
ct_status ct_sidecar_write(const char *tmp, const char *path, const ct_table_info *info);

/* The job id of a table (sidecar.c): 16 hex digits of a 64-bit FNV-1a hash
 * of everything that decides its values and files -- the sidecar's
 * parameters, the heightmap's heights (not only its name), the format options, the program
 * version -- but not the thread count, so two runs of one job agree. */
void ct_table_id(const ct_table_info *info, char id[CT_JOB_ID_LEN + 1]);

/* The resume manifest NAME.ext.frames of an animated output (manifest.c).
 * Units are frame indices from 0, or CT_UNIT_ALL for a format that writes
 * every frame in one commit. */
#define CT_UNIT_ALL SIZE_MAX
typedef struct ct_manifest ct_manifest;
/* This run writes frames [begin, end) (end 0: all); a range run keeps its
 * own list, NAME.ext.frames.AAAA-BBBB, so ranges run side by side; a whole
 * run's first commit merges and removes them. resume: read every list of
 * the output and keep the units whose files all verify (size and CRC-32)
 * under the same job id (CT_RESUME_SIZES: the size only, the list's CRC
 * taken as it is, for lists just written by the ranks of one run).
 * Nothing is written until the first ct_manifest_record. */
#define CT_RESUME_SIZES 2
ct_status ct_manifest_open(const char *out_path, const char *job_id, size_t units, size_t begin, size_t end,
                           int resume, ct_manifest **out);
int ct_manifest_complete(const ct_manifest *m, size_t unit);
/* Why a resume keeps less than it could (the first reason), or NULL. */
const char *ct_manifest_note(const ct_manifest *m);
/* Records a committed unit: the size and CRC-32 of each file, synced. */
ct_status ct_manifest_record(ct_manifest *m, size_t unit, char *const *paths, size_t count);
/* At the end of a whole run: writes the list if nothing was recorded (a
 * resume that found every frame, perhaps in range lists, writes them into
 * one). */
ct_status ct_manifest_finish(ct_manifest *m);
void ct_manifest_close(ct_manifest *m);

#endif
