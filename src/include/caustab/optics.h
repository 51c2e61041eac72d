/*
 * caustab/optics.h -- the light: the sun, colour channels, the phase screen, the
 * propagators (waves, rays, beams), vertical sections and the depth stack.
 * Part of caustab.h (include that): its conventions hold here.
 */
#ifndef CAUSTAB_OPTICS_H
#define CAUSTAB_OPTICS_H

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------ phase screen */

typedef enum ct_propagator_kind {
    CT_PROP_ASM = 0,   /* angular spectrum: exact scalar propagation */
    CT_PROP_FRESNEL,   /* paraxial: exp(-i z q^2 / (2k)) */
    CT_PROP_RAY,       /* geometric optics: Snell-exact rays, each binned by
                          its footprint (a tent of half width 1/S pixel) into
                          the pixels (no wavelength: no diffraction); a
                          sample of ray and beam is the mean irradiance over
                          its pixel's square, of the waves |psi|^2 at it */
    CT_PROP_BEAM       /* geometric optics without noise: each grid cell's
                          two triangles of light laid on their images at
                          depth z by exact area coverage (no wavelength) */
} ct_propagator_kind;

/* Whether a kind is geometric optics (ray, beam): it traces heights, has
 * no wavelength and no fields, and takes S x S rays or cells a pixel
 * (ct_optics.supersample); 0 for the wave kinds and for unknown values. */
CT_API int ct_propagator_kind_geometric(ct_propagator_kind kind);

/* The sun. Its light arrives along (-cos e cos a, -cos e sin a, sin e) in
 * (x, y, depth) for elevation e and azimuth a; a zeroed ct_sun is a point
 * sun overhead (Stam's plane wave). Rays and beams refract that
 * direction at every facet, the wave propagators use the tilted plane wave
 * (docs/physics.md). Tables stay in world coordinates: the value at (x, y)
 * and depth z, so an oblique pattern moves away from the sun by
 * z tan(theta_t) with depth. The disk averages every propagator's slice
 * over the sun's directions (a convolution with the disk's image, an
 * ellipse for an oblique sun, by the part of its area in each pixel:
 * non-negative weights, so intensities stay >= 0 and the mean is kept). */
typedef struct ct_sun {
    double elevation_deg;  /* above the horizon, (0, 90]: 90 = overhead, and
                              so is 0 (a zeroed ct_sun), which would be the
                              horizon; the incidence angle on a flat surface
                              is 90 - elevation (as --sun-elevation, and
                              every file, say it) */
    double azimuth_deg;    /* direction toward the sun, from +x toward +y */
    double radius_deg;     /* angular radius of the disk in air, [0, 10]:
                              0 = a point (a plane wave, as in Stam's paper),
                              CT_SUN_RADIUS the real sun; the whole disk must
                              be above the horizon */
} ct_sun;

#define CT_SUN_RADIUS 0.2665     /* the sun's mean angular radius [deg] */

/* The water between the surface and a depth, by its inherent optical
 * properties at 550 nm (a zeroed ct_water: no scattering, today's clear
 * water and bit for bit its tables). Particles scatter mostly forward by
 * small angles; each slice is blurred by the small-angle multiple
 * scattering of the light on its way down (Wells' compound-Poisson law,
 * docs/physics.md "Water"): the slice's spectrum times M(q, z) =
 * exp(lambda (K(q) - 1)), lambda = b (1 - B) z / cos(theta_w) the forward
 * scattering events on the path, K the transform of one event's
 * displacement law on the grid (its pixel-area weights: never below 0, the
 * mean kept exactly). The phase function is Fournier-Forand with the
 * particles' index at 1.10 and the Junge slope that gives B; scattering
 * varies with wavelength as (550 / lambda)^CT_WATER_SCATTERING_SLOPE.
 * Absorption and back-scattering take light out of the beam at rates that
 * do not depend on position: they do not change a table relative to a
 * flat surface (mean 1), only the sky's share of the light (ct_sky) and
 * the level of an absolute table (ct_job.irradiance). */
typedef struct ct_water {
    double scattering;    /* b, particles' scattering coefficient at 550 nm
                             [1/m], >= 0; 0 = none */
    double absorption;    /* a over pure water's own at 550 nm [1/m], >= 0 */
    double backscatter;   /* B, the share scattered backward, (0, 0.5); 0 =
                             CT_WATER_BACKSCATTER (Petzold's average
                             particle phase function) */
    double chlorophyll;   /* C [mg/m^3] of Case 1 water (ct_water_case1),
                             CT_CHLOROPHYLL_MIN .. MAX; 0 = none. Adds the
                             algae's and their dissolved matter's absorption
                             spectrum (ct_case1_absorption) to the above */
} ct_water;

#define CT_WATER_BACKSCATTER 0.0183      /* FF with n 1.10, Junge slope 3.5835 */
#define CT_WATER_SCATTERING_SLOPE 1.0    /* gamma of b ~ lambda^-gamma */
#define CT_WATER_PARTICLE_INDEX 1.10     /* relative to water, of FF's particles */

/* A named water: "none" (zero), "clear", "coastal", "turbid" (Petzold's
 * clear ocean, coastal ocean and turbid harbour: docs/physics.md gives the
 * values and their source). CT_EINVAL (the names accepted in the message)
 * for any other. */
CT_API ct_status ct_water_preset(const char *name, ct_water *out);
/* The names, space separated ("none clear coastal turbid"). */
CT_API const char *ct_water_names(void);
/* Case 1 water (its optics set by its algae) of chlorophyll C [mg/m^3],
 * CT_CHLOROPHYLL_MIN .. MAX (CT_EINVAL outside): scattering b(550) =
 * 0.30 C^0.62 (Gordon and Morel 1983), backscatter fraction B = 0.002 +
 * 0.02 (0.5 - 0.25 log10 C) (Morel 1988; Fournier-Forand's slope from it
 * as for any B), no excess absorption (the algae's spectrum goes with
 * chlorophyll = C). */
CT_API ct_status ct_water_case1(double chlorophyll, ct_water *out);
#define CT_CHLOROPHYLL_MIN 0.02  /* [mg/m^3]: the range of Bricaud et al.'s */
#define CT_CHLOROPHYLL_MAX 25.0  /* absorption fit */
/* Whether the values are in range (CT_EINVAL naming the one that is not). */
CT_API ct_status ct_check_water(const ct_water *water);
/* B as used: water->backscatter, or CT_WATER_BACKSCATTER where it is 0. */
CT_API double ct_water_backscatter_fraction(const ct_water *water);
/* The particles' scattering at a wavelength in vacuum [nm] (> 0):
 * b (550 / wavelength_nm)^CT_WATER_SCATTERING_SLOPE [1/m]. */
CT_API double ct_water_scattering_at(const ct_water *water, double wavelength_nm);
/* At a wavelength in vacuum [nm], 400 .. 700: pure water's absorption
 * (Pope and Fry 1997, interpolated in their 10 nm table) [1/m]; the water's
 * whole absorption, pure water's plus water->absorption (held the same at
 * every wavelength) plus Case 1's at water->chlorophyll [1/m]; and its
 * backscattering, B times the particles'
 * scattering plus half of pure sea water's own, 0.0019 (550 / nm)^4.32
 * (Morel 1974) [1/m]. */
CT_API double ct_pure_water_absorption(double wavelength_nm);
/* Case 1 water's own absorbers at chlorophyll C [mg/m^3] (0: none) and a
 * wavelength [nm], 400 .. 700 [1/m]: the particles' A_p C^E_p (Bricaud et
 * al. 1998, every 10 nm, linear between) plus the dissolved organic matter
 * that goes with them, 0.2 a_p(440) e^(-0.014 (lambda - 440)) (Morel 1991's
 * share, Bricaud, Morel and Prieur 1981's slope). */
CT_API double ct_case1_absorption(double chlorophyll, double wavelength_nm);
CT_API double ct_water_absorption_at(const ct_water *water, double wavelength_nm);
CT_API double ct_water_backscattering_at(const ct_water *water, double wavelength_nm);

/* The sky's light. Part of the daylight comes from the sky, not the sun;
 * under a wavy surface it is nearly uniform, so a table with the sky is
 * I = (1 - f) I_sun + f, f(z) the sky's share of the downwelling light at
 * depth z: just below the surface
 *   f0 = Td E_sky / (Td E_sky + T(theta) E_sun),
 * E_sky and E_sun the diffuse and direct irradiance on the horizontal
 * plane above the water (Bird and Riordan 1986's clear-sky model), T the
 * flat surface's Fresnel transmittance for the sun and Td for a uniform
 * sky; deeper, each attenuates with its own diffuse attenuation,
 * (a + bb) / cos(theta_w) for the sun's light and (a + bb) / mu_d for the
 * sky's (mu_d the mean cosine of the refracted uniform sky):
 *   f(z) = f0 e^(-K_sky z) / (f0 e^(-K_sky z) + (1 - f0) e^(-K_sun z)).
 * The mean stays 1. docs/physics.md, "The sky", has the model's constants. */
typedef enum ct_sky_kind {
    CT_SKY_NONE = 0,   /* the sun alone (a zeroed ct_sky: tables as without) */
    CT_SKY_CLEAR,      /* a clear sky: aerosol optical thickness 0.1 at 500 nm */
    CT_SKY_HAZY,       /* a hazy one: 0.4 */
    CT_SKY_OVERCAST,   /* all the light diffuse: f = 1, the table uniform */
    CT_SKY_FRACTION    /* f0 = fraction, the same at every wavelength */
} ct_sky_kind;

typedef struct ct_sky {
    ct_sky_kind kind;
    double fraction;   /* CT_SKY_FRACTION: f0, [0, 1] */
} ct_sky;

/* Whether the sky is one of the kinds and its fraction in range (CT_EINVAL
 * naming what is not). */
CT_API ct_status ct_check_sky(const ct_sky *sky);
/* Bird and Riordan's share of the diffuse light in the irradiance on the
 * horizontal plane above the water, for a clear or hazy sky, the sun at
 * elevation_deg (0, 90], at wavelength_nm (300 .. 4000); 0 for none, 1
 * for overcast. */
CT_API double ct_sky_diffuse_share(ct_sky_kind kind, double elevation_deg, double wavelength_nm);
/* f0, the sky's share just below a flat surface of index ior (a
 * fraction: as given). */
CT_API double ct_sky_share_below(const ct_sky *sky, double elevation_deg, double wavelength_nm, double ior);

/* Colour. A channel is monochromatic light of one wavelength, refracted by
 * water's index there and scattered, absorbed and lit by the sky as water
 * is at that wavelength; a table of channels holds one intensity per
 * channel (each equal to a mono table built with that channel's ior and
 * wavelength), interleaved [y][x][channel]. For the wave propagators
 * every channel uses the same (artificial) wavelength, chosen for the most
 * refracting channel: the channels differ by refraction, as real colours
 * do, not by diffraction. */
#define CT_MAX_CHANNELS 8
typedef struct ct_channel {
    char name[12];          /* "R", "G", "B" or "532nm": the EXR channel and
                               VDB grid names too */
    double wavelength_nm;   /* in vacuum [nm], 400 .. 700 */
    double ior;             /* water's refractive index at that wavelength */
    double weight;          /* its share of the table's one-value form (a
                               .vdb's density, a .df3, the exposure): BT.709
                               luminance for R, G, B; 1 / count for a list
                               of wavelengths (their mean) */
} ct_channel;

/* Water's refractive index at a vacuum wavelength [nm] (400 .. 700), a
 * temperature [C] (0 .. 30) and a salinity [per mille] (0 .. 35): Quan
 * and Fry, Appl. Opt. 34, 3477 (1995). */
CT_API double ct_water_ior(double wavelength_nm, double temperature_c, double salinity_ppt);
/* R, G, B: the dominant wavelengths of the BT.709 / sRGB primaries (611.4,
 * 549.1, 464.2 nm), fresh water at 20 C. Their luminance is
 * CT_LUMINANCE_R R + CT_LUMINANCE_G G + CT_LUMINANCE_B B (BT.709). */
CT_API void ct_channels_rgb(ct_channel out[3]);
/* Channels at count (1 .. CT_MAX_CHANNELS) wavelengths [nm], each a whole
 * number 400 .. 700, none twice: out in order of decreasing wavelength
 * (as R, G, B are), named "532nm", fresh water's index at 20 C, weight
 * 1 / count. CT_EINVAL (what is accepted) otherwise; out untouched. */
CT_API ct_status ct_channels_wavelengths(const double *wavelengths_nm, size_t count, ct_channel *out);
/* Whether channels are ct_channels_rgb's (R, G, B: a renderer's colour). */
CT_API int ct_channels_are_rgb(const ct_channel *channels, size_t count);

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
 * elevation [deg] (90 overhead; 0 too, as in ct_sun). */
CT_API double ct_screen_factor(double ior, double elevation_deg);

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
 * elevation_deg is the sun's (90 overhead; 0 too, as in ct_sun). */
CT_API ct_status ct_choose_wavelength(ct_wavelength_rule rule, double given,
                               double max_slope, size_t n, double tile,
                               double ior, double elevation_deg, double *lambda);

/* -------------------------------------------------------------- propagator */

typedef enum ct_fft_effort {
    CT_FFT_ESTIMATE = 0, /* no measuring: instant, slower transforms */
    CT_FFT_MEASURE,      /* FFTW_MEASURE (default; fast with wisdom) */
    CT_FFT_PATIENT
} ct_fft_effort;

typedef struct ct_optics {
    size_t n;                 /* samples per side */
    double tile;              /* L [m] */
    double wavelength;        /* in water [m], > 0 */
    double ior;               /* refractive index of water, > 1 */
    ct_propagator_kind kind;
    ct_precision precision;
    ct_fft_effort effort;
    size_t supersample;       /* ray, beam: S x S rays (ray) or cells (beam) a
                                 pixel (0 = 1) */
    ct_sun sun;               /* direction and disk (zero: a point overhead) */
    size_t disk_resolve;      /* beam, under a sun with a disk: 0, the disk's
                                 pixel-area weights on the pixels' means (the
                                 identity while its image lies inside a pixel);
                                 1, the same but a 3 x 3 kernel of the image's
                                 second moments while it reaches no further
                                 than a pixel; F = 2 .. CT_MAX_DISK_RESOLVE, as 1,
                                 and at each depth where the image reaches past
                                 a pixel of an F x F finer grid the beams are
                                 drawn on that grid, the disk applied there and
                                 each pixel the mean of its F x F (the disk then
                                 blurs the light before it is sampled, as
                                 sunlight does) */
    double finer_from, finer_to; /* with disk_resolve > 1: only depths z in
                                 [finer_from, finer_to] [m] are drawn finer
                                 (both 0: every depth) */
    size_t refined_rays;      /* beam: S' x S' cells a pixel at the depths z in
                                 [refined_from, refined_to] [m], supersample's
                                 elsewhere (0: supersample's at every depth) */
    double refined_from, refined_to;
    int fresnel;              /* rays, beams: weight each by its facet's Fresnel
                                 transmittance over a flat surface's */
    ct_water water;           /* at 550 nm: its scattering blurs every slice
                                 (zero: none), taken at light_nm */
    ct_sky sky;               /* the sky's share of the light (zero: none) */
    double light_nm;          /* the light's wavelength in vacuum for the
                                 water's and the sky's spectra [nm], 400 ..
                                 700; 0 = 550 */
} ct_optics;

/* The default beam's refinement (docs/physics.md, "How faithful"): with
 * no supersample given, a beam table's error is estimated before it is
 * built, at up to CT_REFINE_PROBES of its depths on the first frame, and
 * each depth gets the cheapest cells (S x S a pixel) and disk grid (F x F,
 * ct_optics.disk_resolve) whose estimate keeps the tolerance. The error is
 * rms(blur(table) - blur(truth)) / std(blur(truth)) (blur a Gaussian of
 * sigma one pixel; the std taken as at least 0.01), in two parts: the
 * cells' straight images (e_cells, falling as 1 / S^2) and the disk applied
 * to pixel means (e_disk, as 1 / F^p, p = 2 or 1), each by Richardson's rule from
 * tables made at the probes with S = 1, 2 and F = 1, 2; the estimate is
 * sqrt(e_cells^2 / S^4 + (e_disk / F^p)^2), each part linear in depth
 * between probes, p the disk part's order (2; 1 where the disk's image
 * lies inside its pixel). */
#define CT_REFINE_PROBES 5
#define CT_BEAM_TOLERANCE 0.03  /* the default tolerance: the estimate came out at or above the measured error */
typedef struct ct_beam_refinement {
    double tolerance;          /* the bound the choice keeps */
    size_t rays;               /* S' (1: none); 0: no refinement was made */
    double rays_from, rays_to; /* the depths with S' x S' cells, 1 x 1 elsewhere [m] */
    size_t disk_resolve;       /* F (1: none) */
    double finer_from, finer_to; /* the depths drawn on the F x F grid [m] */
    int capped;                /* some depth keeps the tolerance with nothing
                                  tried (S <= 3, F <= 3): the finest was taken */
    int given;                 /* S and F are the job's own at every depth (a
                                  plan's estimate of a build with supersample given) */
    size_t probes;             /* depths probed, and at each: */
    double depth[CT_REFINE_PROBES];  /* [m] */
    double cells[CT_REFINE_PROBES];  /* e_cells at S = 1 */
    double disk[CT_REFINE_PROBES];   /* e_disk at F = 1 (0 where the disk lies inside a fine pixel) */
    int disk_order[CT_REFINE_PROBES];/* how e_disk falls with F: as 1 / F^order (1 where the disk's
                                        image lies inside its pixel, 2 past it) */
} ct_beam_refinement;

/* The cells (S) and the disk's grid (F) of depth z [m] under r, and the
 * estimated error there (NaN without probes). */
CT_API size_t ct_beam_refinement_rays(const ct_beam_refinement *r, double z);
CT_API size_t ct_beam_refinement_disk(const ct_beam_refinement *r, double z);
CT_API double ct_beam_refinement_error(const ct_beam_refinement *r, double z);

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

/* The share of the surface the current screen leaves in shadow: ray and
 * beam, of their S N x S N traced points (rays' starts, cells' corners),
 * those where a low sun's light meets a crest first or the facet faces
 * away from it; they carry no light (docs/physics.md, "Low sun"). -1 for
 * the wave propagators, which do not model shadows (ct_job_run refuses
 * them under a sun low enough for any), and before a screen is set. */
CT_API double ct_propagator_shadowed_share(const ct_propagator *prop);

/* Sets an arbitrary field psi0[N*N] (interleaved re, im; doubles). */
CT_API ct_status ct_propagator_set_field(ct_propagator *prop, const double *psi0);

/* Screen diagnostics for the current screen, whose heights have the given
 * max slope (ct_max_slope): sampling, evanescent energy, Fresnel validity
 * up to depth z_max. CT_EINVAL if the propagator cannot reach z_max at
 * all (beams: light that travels past 2^40 pixels sideways). */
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

/* A vertical section: the intensity on one line of the tile at any depth
 * -- along x at y = position (axis 'x') or along y at x = position (axis
 * 'y'), position in meters (any value: the tile is periodic). (A "slice"
 * is a whole depth, N x N; a section is one line of it.) How it is made:
 * waves under a point sun overhead, summed from the spectrum without the
 * 2D transform (off-grid positions exact too: the field is band-limited);
 * beams, only the rows (columns: rows of the beams transposed) of each
 * depth the line and the sun's disk need (equal to the slice's line to
 * float rounding; a copy of the beams' arrays along y); otherwise the full
 * slice, its row (column), linear between the two nearest off the grid.
 * Made from the propagator's current screen (recreate it after a new
 * one); the propagator must outlive it. One section is used by one thread
 * at a time; several sections of one propagator may run at once. */
typedef struct ct_section ct_section;
CT_API ct_status ct_section_create(const ct_propagator *prop, int axis, double position, ct_section **out);
/* N values (float or double, as the propagator) into out. */
CT_API ct_status ct_section_intensity(ct_section *section, double z, void *out);
CT_API void ct_section_destroy(ct_section *section);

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

#ifdef __cplusplus
}
#endif
#endif
