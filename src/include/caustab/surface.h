/*
 * caustab/surface.h -- the water surface: height fields h(x, y, t) on a periodic tile.
 * Part of caustab.h (include that): its conventions hold here.
 */
#ifndef CAUSTAB_SURFACE_H
#define CAUSTAB_SURFACE_H

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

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
    CT_SPECTRUM_JONSWAP,      /* JONSWAP (gamma 3.3), Pierson-Moskowitz peak */
    CT_SPECTRUM_ELFOUHAILY    /* Elfouhaily et al. 1997, long and short waves
                                 in absolute amplitudes from the wind and the
                                 wave age, its own spreading (below) */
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
    double rms_slope;      /* normalize to this rms slope [1]; one of the two
                              (elfouhaily: or neither, its own amplitudes) */
    double inverse_wave_age; /* elfouhaily: Omega = U10 / c_p, 0.84 (a fully
                              developed sea; 0 = this) .. 5 (a young one) */
    double fetch;          /* elfouhaily: > 0: Omega from the fetch [m] by the
                              paper's law, instead of inverse_wave_age */
    double cutoff;         /* small-wave damping length l [m] (exp(-k^2 l^2)) */
    double water_depth;    /* for the dispersion tanh(k d) [m]; 0 = deep */
    uint64_t seed;         /* same seed, same surface */
    double loop;           /* period T [s] of an exact loop; 0 = no loop */
    double speed;          /* time scale > 0: the waves move as at speed x real
                              time (every frequency x speed; 1 = real water,
                              0.5 = half as fast); the loop T is in scene time */

    /* heightmap: n*n heights [m], [y][x]; copied by ct_surface_create */
    const double *heights;
    double height_scale;   /* heightmap: the meters at full white of the PNG it
                              was read from (recorded in the metadata); 0 for
                              heights given in meters */

    /* how, not what: threads that synthesize the ocean's modes and frames
     * (0 or 1: the calling thread only); no value depends on it */
    int threads;
} ct_surface_params;

/* The wind sea of T. Elfouhaily, B. Chapron, K. Katsaros and D.
 * Vandemark, "A unified directional spectrum for long and short
 * wind-driven waves", J. Geophys. Res. 102 (C7), 15781 (1997), for the
 * wind U10 [m/s] at 10 m and the inverse wave age Omega (0.84 .. 5):
 * the curvature spectrum B(k) = k^3 S(k) (S the omnidirectional elevation
 * spectrum, int S dk the height variance) at wavenumber k [rad/m], its
 * spreading Delta(k) (the directional spectrum is S(k) / k (1 + Delta
 * cos 2 phi) / (2 pi)), the friction velocity u* [m/s] (from the paper's
 * wave-age roughness length, z0 = 3.7e-5 U10^2 / g (U10 / c_p)^0.9,
 * u* = 0.4 U10 / ln(10 / z0)), Omega from a fetch [m] (Omega = 0.84
 * tanh((X / 2.2e4)^0.4)^-0.75, X = g fetch / U10^2), and the mean square
 * slope int B(k) / k dk from the spectral peak's hundredth up to k_max. */
CT_API double ct_elfouhaily_curvature(double wind, double inverse_wave_age, double k);
CT_API double ct_elfouhaily_spreading(double wind, double inverse_wave_age, double k);
CT_API double ct_elfouhaily_friction_velocity(double wind, double inverse_wave_age);
CT_API double ct_elfouhaily_inverse_wave_age(double wind, double fetch);
CT_API double ct_elfouhaily_slope_variance(double wind, double inverse_wave_age, double k_max);
/* The inverse wave age an ocean's parameters give: from its fetch when
 * fetch > 0, else inverse_wave_age, 0.84 where that is 0. */
CT_API double ct_surface_inverse_wave_age(const ct_surface_params *params);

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

#define CT_FROZEN_WARN 1e-6       /* share of height variance a loop may freeze
                                     unwarned (ct_surface_stats, ct_job) */
typedef struct ct_surface_stats {
    double rms_height;         /* [m] expected over time (ocean) or exact */
    double rms_slope;          /* [1] */
    double max_slope;          /* [1] max |grad h|; static surfaces only, else 0 */
    size_t modes;              /* nonzero spectral modes (ocean) */
    size_t frozen_modes;       /* modes quantized to zero frequency by the loop */
    double frozen_share;       /* share of height variance in frozen modes */
    double tile_curvature;     /* [1/m] rms Laplacian of the tile's own waves,
                                  wavelengths L .. L/2 (the modes with
                                  |k| <= 4 pi / L), expected over time (ocean) */
    double shortest_loop;      /* [s] the shortest loop that freezes at most
                                  CT_FROZEN_WARN of the height variance (ocean;
                                  an upper bound past the 90 lowest rings) */
} ct_surface_stats;

CT_API void ct_surface_get_stats(const ct_surface *surface, ct_surface_stats *stats);

/* Heightmap files. The array is [y][x], N*N doubles, allocated for the caller
 * (free()). .npy: 2D square float32/float64, either byte order, C or Fortran
 * order; heights in meters.
 * .exr: a scanline image, channel Y, else the only channel, else R (HALF,
 * FLOAT or UINT); heights in meters; the top row is row 0 (y = 0).
 * PNG: any PNG, 1 to 16 bits; height = value / max * height_scale [m],
 * value the gray sample or, for RGB(A), the luminance 0.2126 R + 0.7152 G +
 * 0.0722 B of the stored samples (alpha ignored).
 * Errors: CT_ENOENT (cannot open), CT_EFORMAT (corrupt, not square, NaN/Inf,
 * unsupported type), CT_ENOMEM. */
CT_API ct_status ct_heightmap_load(const char *path, double height_scale,
                            double **heights, size_t *n);

#ifdef __cplusplus
}
#endif
#endif
