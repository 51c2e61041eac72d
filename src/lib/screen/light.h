/*
 * screen/light.h -- the sun's light entering the water (light.c; not
 * installed): Snell's law in vector form at each facet, and the power the
 * facet intercepts.
 */
#ifndef CT_SCREEN_LIGHT_H
#define CT_SCREEN_LIGHT_H

#include "core/base.h"
#include "caustab/optics.h"

/* The sun's angle from the zenith [deg] (the incidence angle on a flat
 * surface), which the optics compute with: 90 - elevation, and 0 for the
 * elevation 0 of a zeroed ct_sun (overhead, exactly). */
static inline double ct_sun_zenith_deg(const ct_sun *sun)
{
    return sun->elevation_deg > 0 ? 90 - sun->elevation_deg : 0;
}
/* Its elevation as the files record it: 90 - the zenith angle (so that an
 * overhead sun reads 90, whichever way it was given). */
static inline double ct_sun_elevation_deg(const ct_sun *sun) { return 90 - ct_sun_zenith_deg(sun); }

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
 * the facet faces away from the sun, whose direction is then grazing
 * incidence's), with fresnel also times the facet's transmittance over the
 * flat surface's. */
void ct_refract(const ct_refraction *r, double gx, double gy, double *tx, double *ty, double *power);
/* The slope of a facet toward the sun. */
double ct_slope_toward(const ct_refraction *r, double gx, double gy);

/* The sky below a flat surface of index ior (sky.c): a uniform sky's
 * Fresnel transmittance Td, and the mean cosine mu_d of its refracted
 * light. */
double ct_sky_transmittance(double ior);
double ct_sky_mean_cosine(double ior);

#endif
