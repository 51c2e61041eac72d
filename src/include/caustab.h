/*
 * caustab.h -- the public interface of libcaustab, a wave-optics builder of
 * volumetric caustic tables (J. Stam, "Random Caustics", SIGGRAPH 96 sketch).
 *
 * The pipeline, one object per stage:
 *
 *   ct_surface     a tileable height field h(x, y, t) on an L x L tile
 *   ct_screen_*    the phase screen psi0 = exp(i k (n-1)/n h), its sampling check
 *   ct_propagator  FFTW plans + spectrum of psi0; intensity |psi|^2 at depth z
 *   ct_stack_run   all depths of one frame, threaded, delivered in depth order
 *   ct_writer      one output file (.npy, ...) fed slice by slice
 *
 * Conventions (everywhere in this header):
 *   - lengths in meters, times in seconds, angles in degrees where named _deg;
 *   - the tile is periodic with side L = tile, N samples per side, dx = L/N;
 *     sample (i, j) sits at x = i*dx, y = j*dx;
 *   - 2D arrays are [y][x] (x fastest), N*N values; a table is
 *     [depth][y][x], and an animation [frame][depth][y][x];
 *   - z is depth below the mean water level, positive down; the screen is at
 *     z = 0 and light travels down;
 *   - intensity is normalized to the incident irradiance: its mean is 1.
 *
 * Errors: every function that can fail returns a ct_status (CT_OK = 0).
 * ct_status_name() names a code; ct_last_error() returns a one-line
 * description of the most recent failure on the calling thread (which value,
 * what is accepted). The library never prints, exits or aborts.
 *
 * Ownership: objects are created by *_create and released by *_destroy;
 * destroy(NULL) does nothing. Arrays passed in are copied unless a function
 * says otherwise; arrays passed out are owned by the caller.
 *
 * Threads: distinct objects may be used from distinct threads. One object may
 * not be used from two threads at once, except where a function says so.
 * FFTW's planner is not thread-safe, and every call that plans transforms --
 * ct_surface_create (an ocean), ct_max_slope,
 * ct_propagator_create, ct_workspace_create, ct_line_create, ct_job_run,
 * ct_slice_run, ct_job_plan -- must come from one thread at a time (the
 * library's own threads only execute plans, which FFTW allows).
 */
#ifndef CAUSTAB_H
#define CAUSTAB_H

#include <stddef.h>
#include <stdint.h>

/* CT_API marks what the shared library exports: it is built with
 * -fvisibility=hidden and CT_BUILDING_LIBRARY, so everything else, the
 * internal ct_* functions included, stays inside it. */
#if defined(CT_BUILDING_LIBRARY) && defined(__GNUC__)
#define CT_API __attribute__((visibility("default")))
#else
#define CT_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define CT_VERSION "0.1.0"

/* Limits of a job, checked before anything is allocated (CT_ELIMIT names
 * the one exceeded): they keep every size product far from SIZE_MAX. */
#define CT_MAX_N 65536         /* samples per tile side */
#define CT_MAX_DEPTHS 1000000  /* depths of one table */
#define CT_MAX_FRAMES 100000   /* frames of one animation */
#define CT_MAX_RAYS 16         /* rays per pixel side */
#define CT_MAX_THREADS 1024
/* Hex digits of a table's job id (ct_job_result.job_id). */
#define CT_JOB_ID_LEN 16

/* ------------------------------------------------------------------ errors */

typedef enum ct_status {
    CT_OK = 0,
    CT_EINVAL,    /* an argument or parameter is out of range or malformed */
    CT_EFORMAT,   /* an input file is corrupt or of an unsupported kind */
    CT_ENOENT,    /* an input file does not exist or cannot be opened */
    CT_EIO,       /* reading or writing a file failed (disk full, permission) */
    CT_ENOMEM,    /* an allocation failed */
    CT_ELIMIT,    /* a size or count past what this build supports */
    CT_EFFTW,     /* FFTW could not make a plan */
    CT_ETHREAD,   /* a thread could not be started */
    CT_ECANCELED  /* a callback asked to stop */
} ct_status;

/* Short constant name of a code, e.g. "invalid argument". Never NULL. */
CT_API const char *ct_status_name(ct_status status);

/* The last failure on this thread as one line without a newline, e.g.
 * "sine period 0.3 m does not divide the 1 m tile (try 0.25 or 0.333333)".
 * Valid until the next failing call on this thread. "" if none. */
CT_API const char *ct_last_error(void);

/* ---------------------------------------------------------------- surfaces */

typedef enum ct_surface_kind {
    CT_SURFACE_OCEAN = 0,  /* spectral synthesis, animated, loops exactly */
    CT_SURFACE_SINE,       /* A cos(Kx) or A (cos Kx + cos Ky) */
    CT_SURFACE_BUMP,       /* Gaussian A exp(-r^2 / (2 R^2)), tile centre */
    CT_SURFACE_STEP,       /* +A/2 for L/4 <= x < 3L/4, -A/2 elsewhere */
    CT_SURFACE_HEIGHTMAP   /* heights given by the caller (see below) */
} ct_surface_kind;

typedef enum ct_spectrum {
    CT_SPECTRUM_PHILLIPS = 0, /* Tessendorf's Phillips spectrum */
    CT_SPECTRUM_JONSWAP       /* JONSWAP (gamma 3.3), Pierson-Moskowitz peak */
} ct_spectrum;

typedef struct ct_surface_params {
    ct_surface_kind kind;
    size_t n;              /* samples per side, >= 4 (set from the heightmap) */
    double tile;           /* L [m], > 0 */

    /* sine, bump, step */
    double amplitude;      /* A [m] */
    double sine_period;    /* [m]; must divide L (the tile stays periodic) */
    int sine_dims;         /* 1: cos Kx; 2: cos Kx + cos Ky */
    double radius;         /* bump R [m] */

    /* ocean */
    ct_spectrum spectrum;
    double wind;           /* wind speed [m/s], > 0 */
    double direction_deg;  /* wind direction, degrees from +x towards +y */
    double rms_height;     /* normalize to this rms height [m]; or 0 and */
    double rms_slope;      /* normalize to this rms slope [1]; one of the two */
    double cutoff;         /* small-wave damping length l [m] (exp(-k^2 l^2)) */
    double water_depth;    /* for the dispersion tanh(k d) [m]; 0 = deep */
    uint64_t seed;         /* same seed, same surface */
    double loop;           /* period T [s] of an exact loop; 0 = no loop */
    double speed;          /* time scale > 0: the waves move as at speed x real
                              time (every frequency x speed; 1 = real water,
                              0.5 = half as fast); the loop T is in scene time */

    /* heightmap: n*n heights [m], [y][x]; copied by ct_surface_create */
    const double *heights;

    /* how, not what: threads that synthesize the ocean's modes and frames
     * (0 or 1: the calling thread only); no value depends on it */
    int threads;
} ct_surface_params;

/* Defaults: the pool-like ripple surface on a 1 m tile, N = 512. */
CT_API void ct_surface_params_default(ct_surface_params *params);

typedef struct ct_surface ct_surface;

/* Plans and synthesizes; the surface keeps a copy of what it needs. */
CT_API ct_status ct_surface_create(const ct_surface_params *params, ct_surface **out);
CT_API void ct_surface_destroy(ct_surface *surface);

CT_API size_t ct_surface_size(const ct_surface *surface);   /* N */
CT_API double ct_surface_tile(const ct_surface *surface);   /* L [m] */

/* Heights at time t [s] into h[N*N], [y][x], meters. Only the ocean moves;
 * with a loop T, h(t + T) == h(t) bit for bit. */
CT_API ct_status ct_surface_heights(ct_surface *surface, double t, double *h);

typedef struct ct_surface_stats {
    double rms_height;         /* [m] expected over time (ocean) or exact */
    double rms_slope;          /* [1] */
    double max_slope;          /* [1] max |grad h|; static surfaces only, else 0 */
    size_t modes;              /* nonzero spectral modes (ocean) */
    size_t frozen_modes;       /* modes quantized to zero frequency by the loop */
    double frozen_share;       /* share of height variance in frozen modes */
} ct_surface_stats;

CT_API void ct_surface_get_stats(const ct_surface *surface, ct_surface_stats *stats);

/* Heightmap files. The array is [y][x], N*N doubles, malloc'd for the caller
 * (free()). .npy: 2D square float32/float64, either byte order, C or Fortran
 * order; heights in meters.
 * .exr: a scanline image, channel Y, else the only channel, else R (HALF,
 * FLOAT or UINT); heights in meters; the top row is row 0 (y = 0).
 * PNG: 8- or 16-bit grayscale; height = value / max * height_scale [m].
 * Errors: CT_ENOENT (cannot open), CT_EFORMAT (corrupt, not square, NaN/Inf,
 * unsupported type), CT_ENOMEM. */
CT_API ct_status ct_heightmap_load(const char *path, double height_scale,
                            double **heights, size_t *n);

/* ------------------------------------------------------------ phase screen */

typedef enum ct_propagator_kind {
    CT_PROP_ASM = 0,   /* angular spectrum: exact scalar propagation */
    CT_PROP_FRESNEL,   /* paraxial: exp(-i z q^2 / (2k)) */
    CT_PROP_RAY,       /* geometric optics: Snell-exact rays splatted into the
                          grid (no wavelength: no diffraction) */
    CT_PROP_BEAM       /* geometric optics without noise: each grid cell's
                          two triangles of light laid on their images at
                          depth z by exact area coverage (no wavelength) */
} ct_propagator_kind;

/* The sun. Its light arrives along (-cos e cos a, -cos e sin a, sin e) in
 * (x, y, depth) for elevation e = 90 - zenith_deg and azimuth a; a zeroed
 * ct_sun is a point sun overhead (Stam's plane wave). Rays and beams refract that
 * direction at every facet, the wave propagators use the tilted plane wave
 * (docs/physics.md). Tables stay in world coordinates: the value at (x, y)
 * and depth z, so an oblique pattern moves away from the sun by
 * z tan(theta_t) with depth. The disk averages every propagator's slice
 * over the sun's directions (a convolution with the disk's image, an
 * ellipse for an oblique sun). */
typedef struct ct_sun {
    double zenith_deg;     /* angle from the zenith (the incidence angle on a
                              flat surface), [0, 90): 0 = overhead; the CLI's
                              --sun-elevation E is 90 - E */
    double azimuth_deg;    /* direction toward the sun, from +x toward +y */
    double radius_deg;     /* angular radius of the disk in air, [0, 10]:
                              0 = a point (a plane wave, as in Stam's paper),
                              CT_SUN_RADIUS the real sun; the whole disk must
                              be above the horizon */
} ct_sun;

#define CT_SUN_RADIUS 0.2665     /* the sun's mean angular radius [deg] */

/* Colour. A channel is monochromatic light of one wavelength, refracted by
 * water's index there; a table in colour holds one intensity per channel
 * (each equal to a mono table built with that channel's ior), interleaved
 * [y][x][channel]. For the wave propagators every channel uses the same
 * (artificial) wavelength, chosen for the most refracting channel: the
 * channels differ by refraction, as real colours do, not by diffraction. */
#define CT_MAX_CHANNELS 3
typedef struct ct_channel {
    char name[4];           /* "R", "G", "B": the EXR channel names too */
    double wavelength_nm;   /* in vacuum [nm] */
    double ior;             /* water's refractive index at that wavelength */
} ct_channel;

/* Water's refractive index at a vacuum wavelength [nm] (400 .. 700), a
 * temperature [C] (0 .. 30) and a salinity [per mille] (0 .. 35): Quan
 * and Fry, Appl. Opt. 34, 3477 (1995). */
CT_API double ct_water_ior(double wavelength_nm, double temperature_c, double salinity_ppt);
/* R, G, B: the dominant wavelengths of the BT.709 / sRGB primaries (611.4,
 * 549.1, 464.2 nm), fresh water at 20 C. Their luminance is
 * CT_LUMINANCE_R R + CT_LUMINANCE_G G + CT_LUMINANCE_B B (BT.709). */
CT_API void ct_channels_rgb(ct_channel out[3]);

/* Fresnel transmittance of unpolarized light from air into water of index
 * ior at incidence cos_incidence (1 - the mean of the s and p
 * reflectances): 0.9796 at normal incidence for 1.333. */
CT_API double ct_fresnel_transmittance(double cos_incidence, double ior);
#define CT_LUMINANCE_R 0.2126
#define CT_LUMINANCE_G 0.7152
#define CT_LUMINANCE_B 0.0722
#define CT_SUN_MAX_RADIUS 10.0   /* past this a disk is not a sun */

typedef enum ct_precision { CT_FLOAT = 0, CT_DOUBLE } ct_precision;

/* How the wavelength in water is chosen. */
typedef enum ct_wavelength_rule {
    CT_WAVELENGTH_MORAVEC = 0, /* lambda = 2 dx (Moravec 81, Stam 96) */
    CT_WAVELENGTH_AUTO,        /* smallest lambda the sampling rule allows */
    CT_WAVELENGTH_GIVEN        /* a value in meters */
} ct_wavelength_rule;

/* The sampling rule: the screen exp(i phi), phi = k c h, is resolved while
 * its local frequency |grad phi| = k c |grad h| stays below Nyquist pi/dx:
 *     lambda >= lambda_min = 2 dx c max|grad h|,
 * with the screen factor c = cos(theta_t) - cos(theta_i) / n of the sun's
 * incidence theta_i and refraction theta_t ((n-1)/n overhead; it grows as
 * the sun sinks). AUTO takes lambda = CT_SAMPLING_MARGIN * lambda_min
 * (2 dx if h is flat). */
#define CT_SAMPLING_MARGIN 2.0

/* The screen factor c above for refractive index ior and the sun's
 * zenith angle [deg] (0 overhead). */
CT_API double ct_screen_factor(double ior, double zenith_deg);

typedef struct ct_screen_report {
    double max_slope;       /* max |grad h| (spectral derivative) [1] */
    double lambda_min;      /* sampling limit [m] */
    double margin;          /* lambda / lambda_min (inf if flat) */
    int aliased;            /* lambda < lambda_min: the screen aliases */
    size_t n_needed;        /* smallest N that resolves the screen at this
                               lambda (with the margin); 0 if none needed */
    double evanescent_share;/* share of |psi0|^2 in evanescent bins (ASM) */
    double fresnel_error;   /* max phase error [rad] of Fresnel vs exact over
                               the spectrum's 1e-6 energy support, deepest z */
} ct_screen_report;

/* Maximum |grad h| over [y][x] heights on an N x N tile of side L. */
CT_API ct_status ct_max_slope(const double *h, size_t n, double tile, double *slope);

/* Wavelength in water [m] for a rule; given is used by CT_WAVELENGTH_GIVEN;
 * zenith_deg is the sun's angle from the zenith (0 overhead). */
CT_API ct_status ct_choose_wavelength(ct_wavelength_rule rule, double given,
                               double max_slope, size_t n, double tile,
                               double ior, double zenith_deg, double *lambda);

/* -------------------------------------------------------------- propagator */

typedef enum ct_plan_effort {
    CT_PLAN_ESTIMATE = 0, /* no measuring: instant, slower transforms */
    CT_PLAN_MEASURE,      /* FFTW_MEASURE (default; fast with wisdom) */
    CT_PLAN_PATIENT
} ct_plan_effort;

typedef struct ct_optics {
    size_t n;                 /* samples per side */
    double tile;              /* L [m] */
    double wavelength;        /* in water [m], > 0 */
    double ior;               /* refractive index of water, > 1 */
    ct_propagator_kind kind;
    ct_precision precision;
    ct_plan_effort effort;
    size_t rays;              /* CT_PROP_RAY: rays per pixel side (0 = 1) */
    ct_sun sun;               /* direction and disk (zero: a point overhead) */
    int fresnel;              /* rays, beams: weight each by its facet's Fresnel
                                 transmittance over a flat surface's */
} ct_optics;

typedef struct ct_propagator ct_propagator;

/* Plans the transforms (FFTW; wisdom loaded with ct_wisdom_load is used) and
 * allocates the aligned spectrum and the per-depth tables. */
CT_API ct_status ct_propagator_create(const ct_optics *optics, ct_propagator **out);
CT_API void ct_propagator_destroy(ct_propagator *prop);

CT_API size_t ct_propagator_size(const ct_propagator *prop);            /* N */
CT_API ct_precision ct_propagator_precision(const ct_propagator *prop);
/* Bytes of one intensity slice: N*N floats or doubles. */
CT_API size_t ct_propagator_slice_bytes(const ct_propagator *prop);

/* Sets psi0 = exp(i k (n-1)/n h) from heights h[N*N] [m] (phase formed in
 * double and reduced mod 2 pi) and transforms it once. */
CT_API ct_status ct_propagator_set_heights(ct_propagator *prop, const double *h);

/* Sets an arbitrary field psi0[N*N] (interleaved re, im; doubles). */
CT_API ct_status ct_propagator_set_field(ct_propagator *prop, const double *psi0);

/* Screen diagnostics for the current screen, whose heights have the given
 * max slope (ct_max_slope): sampling, evanescent energy, Fresnel validity
 * up to depth z_max. */
CT_API ct_status ct_propagator_report(const ct_propagator *prop, double max_slope,
                               double z_max, ct_screen_report *report);

/* Per-thread scratch for the calls below (one complex N x N buffer). */
typedef struct ct_workspace ct_workspace;
CT_API ct_status ct_workspace_create(const ct_propagator *prop, ct_workspace **out);
CT_API void ct_workspace_destroy(ct_workspace *ws);

/* Intensity |psi(z)|^2 into out[N*N], [y][x]: float* for CT_FLOAT, double*
 * for CT_DOUBLE. Safe to call from several threads at once on the same
 * propagator, each with its own workspace. z may be negative. */
CT_API ct_status ct_propagator_intensity(const ct_propagator *prop, double z,
                                  ct_workspace *ws, void *out);

/* Field psi(z) into out[2*N*N] (interleaved re, im; doubles). */
CT_API ct_status ct_propagator_field(const ct_propagator *prop, double z,
                              ct_workspace *ws, double *out);

/* One line of the intensity at any depth, without the 2D transform: along
 * x at y = position (axis 0) or along y at x = position (axis 1), position
 * in meters (any value: the tile is periodic; off-grid positions are exact
 * too, as the field is band-limited). Made from the propagator's current
 * screen (recreate it after a new one); the propagator must outlive it. */
typedef struct ct_line ct_line;
CT_API ct_status ct_line_create(const ct_propagator *prop, int axis, double position, ct_line **out);
/* N values (float or double, as the propagator) into out. */
CT_API ct_status ct_line_intensity(ct_line *line, double z, void *out);
CT_API void ct_line_destroy(ct_line *line);

/* Load / save FFTW wisdom for both precisions (path + ".f" / ".d").
 * Load of a missing file is CT_ENOENT and harmless. */
CT_API ct_status ct_wisdom_load(const char *path);
CT_API ct_status ct_wisdom_save(const char *path);

/* ------------------------------------------------------------- depth stack */

/* Called once per depth, in depth order, from the thread that called
 * ct_stack_run. slice is N*N float or double (the precision); it is valid
 * only during the call. A nonzero return stops the run (CT_ECANCELED). */
typedef int (*ct_slice_fn)(void *user, size_t index, double z,
                           const void *slice);

/* Intensity at every depth z[0..count-1]. threads >= 1 compute threads
 * split the depths while the calling thread runs fn (so fn's I/O overlaps
 * the transforms); results are bitwise identical for any thread count. */
CT_API ct_status ct_stack_run(const ct_propagator *prop, const double *z,
                       size_t count, int threads, ct_slice_fn fn, void *user);
/* The same for channels propagators of one size and precision (one per
 * colour channel): each slice fn receives is N*N*channels values,
 * interleaved [y][x][channel]. */
CT_API ct_status ct_stack_run_channels(const ct_propagator *const *props, size_t channels, const double *z,
                                size_t count, int threads, ct_slice_fn fn, void *user);

/* ------------------------------------------------------------------- names */

/* The names the CLI accepts and the files record, one set per enum. */
typedef enum ct_name_set {
    CT_NAMES_SURFACE = 0,  /* ct_surface_kind: ocean sine bump step heightmap */
    CT_NAMES_SPECTRUM,     /* ct_spectrum: phillips jonswap */
    CT_NAMES_PROPAGATOR,   /* ct_propagator_kind: asm fresnel ray beam */
    CT_NAMES_PRECISION,    /* ct_precision: float double */
    CT_NAMES_WAVELENGTH,   /* ct_wavelength_rule: moravec auto given */
    CT_NAMES_PLAN,         /* ct_plan_effort: estimate measure patient */
    CT_NAMES_EXR_COMPRESSION /* ct_exr_compression: auto none zip piz */
} ct_name_set;

/* Name of an enum value, or "?" if out of range. */
CT_API const char *ct_name(ct_name_set set, int value);
/* Enum value of a name (exact, lower case), or -1. */
CT_API int ct_name_lookup(ct_name_set set, const char *name);
/* The accepted names joined by '|', e.g. "asm|fresnel". */
CT_API const char *ct_name_list(ct_name_set set);

/* ----------------------------------------------------------------- writers */

/* EXR compression. auto: none for FLOAT, zip for HALF. Measured on this
 * program's tables (512^2, 16 depths 0.05..2.5 m): zlib shrinks FLOAT
 * intensities by 1.9% (ZIP) and PIZ by 1.1%, at 1.8x and 3.1x the time of
 * an uncompressed build; HALF compresses by 27% with ZIP for 1.1x the
 * time. */
typedef enum ct_exr_compression {
    CT_EXR_AUTO = 0,
    CT_EXR_NONE,
    CT_EXR_ZIP,
    CT_EXR_PIZ
} ct_exr_compression;

/* Format options; zero is the default for each. */
typedef struct ct_output_options {
    int exr_half;          /* EXR: HALF channel instead of FLOAT */
    ct_exr_compression exr_compression;
    int exr_multipart;     /* EXR: one file per frame, one part per depth */
    int df3_bits;          /* df3: 16 (0 = default) or 8 */
    double png_exposure;   /* PNG: stops applied before normalization */
    double png_percentile; /* PNG: percentile of a slice mapped to white
                              (0 = default 99.5; 100 = the maximum) */
} ct_output_options;

/* Everything a file records about the table. Pointers are borrowed. */
typedef struct ct_table_info {
    size_t n;                  /* samples per side of the slices written */
    size_t sim_n;              /* N of the simulation (> n when downsampled) */
    size_t depth_count;
    const double *depths;      /* [m], depth_count values */
    size_t frame_count;        /* frames (1 for a still) */
    int animated;              /* nonzero: files get a frame axis / number */
    const double *times;       /* [s], frame_count values */
    double tile, dx;           /* [m] */
    double wavelength, ior;    /* [m] in water, [1] */
    ct_precision precision;
    ct_propagator_kind propagator;
    ct_wavelength_rule wavelength_rule;
    const ct_surface_params *surface;
    const char *heightmap;     /* path of a heightmap file, or NULL */
    ct_output_options options;
    int line_axis;             /* a slice (caustab slice): 'x' or 'y' is the
                                  axis the line runs along; 0 for tables */
    double line_position;      /* [m] the other coordinate of the line */
    size_t rays;               /* CT_PROP_RAY: rays per pixel side */
    ct_sun sun;
    int fresnel;               /* the job's fresnel and irradiance */
    double irradiance;
    size_t channel_count;      /* 1 for mono (no channel axis), or 3 */
    const ct_channel *channels;/* channel_count of them, or NULL for mono */
    size_t frame_begin, frame_end; /* the frames written, [begin, end) of
                                  frame_count; end 0 = all (animations of
                                  per-frame formats only) */
    char job_id[17];           /* 16 hex digits naming the job's parameters
                                  (recorded in the files; --resume compares
                                  it); "" until the job sets it */
} ct_table_info;

typedef struct ct_writer ct_writer;

/* info and everything it points to must stay valid until the writer is
 * destroyed. */

/* Opens a writer for path, chosen by the extension. Files are written under
 * temporary names in the same directory and renamed into place when
 * complete: a still's files when ct_writer_finish succeeds; an animation's
 * files frame by frame for the per-frame formats (.vdb, .exr, .png), each
 * frame as soon as its last depth is written, and at finish for the
 * formats that hold every frame (.npy, .df3). An animation also keeps
 * PATH.frames, the list of what is complete (files, sizes, CRC-32s, job id).
 * resume (animations only): read PATH.frames first; the frames whose files
 * still match it under the same info->job_id count as done
 * (ct_writer_has_frame) and are skipped instead of written. */
CT_API ct_status ct_writer_open(const char *path, const ct_table_info *info, int resume,
                         ct_writer **out);
/* Nonzero if frame needs no writing: complete already (resume) or outside
 * info->frame_begin .. frame_end. */
CT_API int ct_writer_has_frame(const ct_writer *w, size_t frame);
/* Why a resume keeps fewer frames than it might (first reason), or NULL. */
CT_API const char *ct_writer_resume_note(const ct_writer *w);
/* Slices in order: frame by frame, depth by depth; a frame the writer has
 * is passed over with ct_writer_skip_frame instead. */
CT_API ct_status ct_writer_slice(ct_writer *w, size_t frame, size_t depth,
                          const void *slice);
CT_API ct_status ct_writer_skip_frame(ct_writer *w, size_t frame);
CT_API ct_status ct_writer_finish(ct_writer *w);
CT_API void ct_writer_destroy(ct_writer *w);  /* removes unfinished files */

/* Nonzero if the extension of path names a supported output format. */
CT_API int ct_writer_supports(const char *path);
/* After separate runs over frame ranges of one animation (a farm's jobs,
 * or the ranks of caustab-mpi): checks that every frame's files of output
 * path are there with the sizes the ranges' lists give (their CRC-32s,
 * taken as each file was written, are kept as they are: --resume checks
 * them) and merges the lists into the one PATH.frames a whole run writes. job_id: the result's job_id of
 * any of the runs. CT_EINVAL naming the first frame that is not complete
 * (the lists are then left as they are). */
CT_API ct_status ct_frames_merge(const char *path, const char *job_id, size_t frame_count);

/* A frame range [range_begin, range_end) of count frames (range_end 0: none)
 * is valid for an animation, and, given path, for its format (per-frame
 * formats only): CT_OK, or CT_EINVAL saying why. The one check of ranges:
 * jobs, plans, writers and the program call it. */
CT_API ct_status ct_check_frame_range(const char *path, int animated, size_t range_begin, size_t range_end, size_t count);
/* The extension of path's last component with its dot (".npy"), or "" if
 * it has none: a dot in a directory's name does not count. */
CT_API const char *ct_path_extension(const char *path);
/* Nonzero if path's extension is ext (".npy"), in any case. */
CT_API int ct_path_has_extension(const char *path, const char *ext);
/* Nonzero if path names a format ct_slice_run writes (.npy, .exr, .png). */
CT_API int ct_slice_format_supported(const char *path);
/* Nonzero if path names a format job->surface_out can write (.npy, .exr). */
CT_API int ct_surface_format_supported(const char *path);

/* Nonzero if path's format writes an animation's frames as separate files
 * (.vdb, .exr, .png: --frame-range and per-frame --resume apply); zero for
 * the formats that hold every frame together (.npy, .df3) or unknown ones. */
CT_API int ct_writer_per_frame(const char *path);
/* Nonzero if outputs a and b would write the same file (the same path, or
 * NAME.exr and NAME.df3, which both write NAME.inc). */
CT_API int ct_writer_conflict(const char *a, const char *b);
/* The files -o path produces, e.g. "out/t.dDDDD.exr" (D: depth index from
 * 0, F: frame number from 1), into buf. */
CT_API void ct_writer_files(const char *path, int animated, int exr_multipart, char *buf, size_t size);
/* Comma-separated supported extensions, e.g. ".npy". */
CT_API const char *ct_writer_formats(void);

/* -------------------------------------------------------------------- info */

/* What a table file holds, read back by `caustab info`. */
typedef struct ct_file_info {
    const char *format;      /* "npy", "vdb", "exr", "df3" */
    int ndim;
    size_t dims[5];          /* as stored, slowest axis first */
    char layout[48];         /* what the axes are, e.g. "[depth][y][x]" */
    double dx, dz;           /* sample spacing [m], 0 where the file does not say */
    double min, max, mean;   /* over every value (df3: stored 0..1 values) */
    char *metadata;          /* "key: value" lines; free with ct_file_info_free */
} ct_file_info;

/* Reads path (.npy with its .json sidecar, .vdb, .exr, .df3 with its .inc).
 * Errors: CT_ENOENT, CT_EFORMAT, CT_ENOMEM. */
CT_API ct_status ct_file_info_read(const char *path, ct_file_info *info);
CT_API void ct_file_info_free(ct_file_info *info);

/* Focusing curves of a table or slice .npy ([depth][y][x] or [depth][x],
 * depths from its .json sidecar, else the index): per depth the mean,
 * maximum and scintillation index S^2 = <I^2>/<I>^2 - 1 of the intensity.
 * The arrays are malloc'd for the caller (one free() each). */
typedef struct ct_focus {
    size_t count;
    double *depth, *mean, *max, *scintillation;
} ct_focus;
CT_API ct_status ct_focus_read(const char *path, ct_focus *focus);
CT_API void ct_focus_free(ct_focus *focus);

/* ----------------------------------------------------------------- tonemap */

/* A linear HDR render (OpenEXR R, G, B or one gray channel: POV-Ray +FE,
 * Blender) to an 8-bit sRGB PNG at out, written under a temporary name:
 * luminance L = 2^exposure times the render's is mapped to
 * L (1 + L / white^2) / (1 + L) (Reinhard et al. 2002, eq. 4), hue kept.
 * *w, *h: the image's size; *white_share: the share of pixels at full
 * white. Errors: CT_EINVAL (exposure not finite, white not > 0), CT_ENOENT,
 * CT_EFORMAT, CT_EIO, CT_ENOMEM. */
CT_API ct_status ct_tonemap(const char *in, const char *out, double exposure, double white, size_t *w, size_t *h,
                     double *white_share);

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
    ct_plan_effort effort;
    const double *depths;        /* [m] >= 0 */
    size_t depth_count;
    const double *times;         /* [s], one per frame */
    size_t frame_count;
    int animated;                /* outputs get a frame axis */
    int threads;                 /* >= 1 */
    const char *const *outputs;  /* paths; the extension picks the format */
    size_t output_count;
    int strict;                  /* warnings become errors (CT_EINVAL) */
    const char *wisdom;          /* FFTW wisdom file prefix, or NULL */
    ct_output_options options;   /* per-format options of the outputs */
    size_t rays;                 /* CT_PROP_RAY: rays per pixel side (0 = 1) */
    ct_sun sun;                  /* direction and disk */
    int fresnel;                 /* rays, beams: each carries its facet's Fresnel
                                    transmittance, relative to a flat surface's
                                    (the mean is then near 1, not exactly 1) */
    double irradiance;           /* > 0: the table in absolute irradiance on the
                                    horizontal plane, for this irradiance of the
                                    sun on a plane facing it (any unit: W/m^2,
                                    lux), i.e. the relative table times
                                    irradiance * sin(elevation) * T(flat); 0:
                                    relative to a flat surface (mean 1) */
    size_t channel_count;        /* 0 or 1: mono, with ior; 3: the channels
                                    below (ct_channels_rgb), each its own ior */
    ct_channel channels[CT_MAX_CHANNELS];
    size_t max_memory;           /* refuse a build whose predicted peak memory
                                    (ct_job_memory) is larger [bytes]; 0 = none */
    size_t out_size;             /* lateral samples of the outputs, <= N: slices
                                    are low-passed (band-limited, mean kept) and
                                    resampled; 0 = N */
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

/* Defaults, chosen to be what sunlight does: the pool surface, water,
 * beams (noise-free geometric optics) in float, the real sun (radius
 * CT_SUN_RADIUS) overhead; the auto wavelength for a wave propagator;
 * FFTW_MEASURE, one thread; no depths, times or outputs. Stam's setting
 * (a plane wave overhead, lambda = 2 dx, ASM) is ct_job_preset_stam96. */
CT_API void ct_job_default(ct_job *job);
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
/* Open water on top of whatever job holds: an 8 m tile at N = 1024, the
 * waves of a 3 m/s wind (rms slope 0.06, damped below 3 cm), real speed:
 * the light focuses at ~3 m and stays in shafts past 10 m. */
CT_API void ct_job_preset_sea(ct_job *job);

typedef enum ct_warning {
    CT_WARN_ALIASING = 0,  /* slope past the sampling limit */
    CT_WARN_EVANESCENT,    /* energy lost to evanescent bins */
    CT_WARN_FRESNEL,       /* Fresnel phase error too large */
    CT_WARN_FROZEN         /* loop quantization froze modes */
} ct_warning;

/* Thresholds of the warnings. */
#define CT_EVANESCENT_WARN 1e-3   /* share of energy */
#define CT_FRESNEL_WARN 0.1       /* phase error [rad] at the deepest depth */
#define CT_FROZEN_WARN 1e-6       /* share of height variance */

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
} ct_job_result;

/* One vertical slice instead of the table: the line along x at y = position
 * (axis 'x') or along y at x = position (axis 'y'), at every depth, written
 * to job->outputs as a [depth][x] (or [depth][y]) image: .npy (shape
 * (depths, N)), .exr, .png. One frame (job->times[0]). */
CT_API ct_status ct_slice_run(const ct_job *job, int axis, double position, const ct_job_hooks *hooks,
                       ct_job_result *result);

/* Runs the job. hooks and result may be NULL. On failure no output file is
 * left at any output path, except the frames of an animation that were
 * complete before it (per-frame formats), which job->resume continues from. */
CT_API ct_status ct_job_run(const ct_job *job, const ct_job_hooks *hooks, ct_job_result *result);

/* One .npy written by several processes at once (build/caustab-mpi:
 * every rank builds its own slices, slice_begin .. end, and writes what
 * hooks->slice gives it at its offset, through MPI-IO):
 * ct_npy_shared_create makes the table's temporary beside -o PATH.npy
 * with its header, at the table's full size, and names it in tmp (size
 * bytes: strlen(path) + 12 suffice); slice f * depth_count + d of the
 * job goes at ct_npy_shared_offset(job, f * depth_count + d), as
 * ct_job_slice_bytes(job) bytes in little-endian order; when every slice
 * is there, ct_npy_shared_commit syncs it, writes the sidecar PATH.json as
 * the job's own .npy writer would (result: of ct_job_run, for the chosen
 * wavelength and the slopes) and renames both into place, all or nothing.
 * Whoever fails on the way removes tmp. */
CT_API ct_status ct_npy_shared_create(const ct_job *job, const char *path, char *tmp, size_t size);
CT_API uint64_t ct_npy_shared_offset(const ct_job *job, size_t slice);
CT_API ct_status ct_npy_shared_commit(const ct_job *job, const ct_job_result *result, const char *tmp, const char *path);
/* The same for -o PATH.df3 (POV-Ray density: one 0..1 scale over the whole
 * table, so in two passes). ct_df3_shared_create makes the temporary of
 * every frame's file, header written, at full size, each named by the
 * file, ".tmp." and token (any short word the processes agree on);
 * ct_df3_shared_place names the temporary that holds slice s and the
 * offset of its voxels there. Pass one: ct_df3_peak of every slice (the
 * largest luminance); the processes agree on the largest of all. Pass two:
 * ct_df3_voxels turns each slice into its ct_df3_voxel_bytes(job) bytes,
 * written at its place. ct_df3_shared_commit then writes NAME.inc with
 * that scale and renames every file into place, all or nothing;
 * ct_df3_shared_discard removes the temporaries (after a failure). */
CT_API ct_status ct_df3_shared_create(const ct_job *job, const char *path, const char *token);
CT_API ct_status ct_df3_shared_place(const ct_job *job, const char *path, const char *token, size_t slice, char *tmp,
                              size_t size, uint64_t *offset);
CT_API ct_status ct_df3_peak(const ct_job *job, const void *slice, double *peak);
CT_API size_t ct_df3_voxel_bytes(const ct_job *job);
CT_API ct_status ct_df3_voxels(const ct_job *job, const void *slice, double peak, void *out);
CT_API ct_status ct_df3_shared_commit(const ct_job *job, const ct_job_result *result, const char *path, const char *token,
                               double peak);
CT_API void ct_df3_shared_discard(const ct_job *job, const char *path, const char *token);

/* Bytes of one slice of the job's outputs: out_size (or N) squared, times
 * the channels, times 4 (float) or 8 (double). */
CT_API size_t ct_job_slice_bytes(const ct_job *job);

/* ---------------------------------------------------------------- planning */

/* Predicted peak resident memory of ct_job_run [bytes], from the sizes
 * alone (nothing is allocated): surface, propagator, one workspace and two
 * slices per thread, rays, the sun filter, and what each writer holds (only
 * VDB holds the volume). */
CT_API size_t ct_job_memory(const ct_job *job);

#define CT_PLAN_MAX_OUTPUTS 16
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
} ct_plan;

/* What a build would do and cost, without building: chooses the wavelength
 * and reports on frame 0's screen like ct_job_run, times one transform. */
CT_API ct_status ct_job_plan(const ct_job *job, ct_plan *plan);

#ifdef __cplusplus
}
#endif
#endif
