/*
 * light.c -- the sun: its light refracted into the water.
 *
 * Direction (docs/physics.md, "Oblique sun"). Elevation e above the
 * horizon, azimuth a toward the sun from +x toward +y; incidence
 * theta_i = 90 - e. The light travels along d = (-cos e cos a, -cos e sin a,
 * sin e) in (x, y, depth). A facet of slope g = grad h has the unit normal
 * (-g_x, -g_y, -1) / |.| toward the air; Snell in vector form gives the
 * refracted direction, followed to the plane at depth z. The facet
 * intercepts sin e - cos e (cos a, sin a) . g of the power per unit
 * horizontal area (sin e for a flat surface): relative to flat that is
 * 1 - cot e (cos a, sin a) . g, exactly 1 overhead, mean 1 on a periodic
 * tile, <= 0 where a facet faces away from the sun: that facet is in
 * shadow (screen/shadow.c finds the rest of the shadows), and its
 * direction is taken at grazing incidence, the limit from the lit side, so
 * that a cell the shadow's edge crosses keeps a continuous image.
 *
 * Its disk is a filter of each slice: filter/sun_disk.c.
 */
#include "screen/light.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <math.h>

static double radians(double deg) { return deg * (CT_PI / 180.0); }

ct_status ct_check_sun(const ct_sun *sun)
{
    double zenith = ct_sun_zenith_deg(sun);
    if (!(sun->elevation_deg >= 0) || !(sun->elevation_deg <= 90) || !(zenith < 90))
        CT_FAIL(CT_EINVAL, "sun elevation %g degrees: accepted above 0 (the horizon) up to 90 (overhead; 0 in a "
                "zeroed ct_sun is overhead too)", sun->elevation_deg);
    if (!isfinite(sun->azimuth_deg)) CT_FAIL(CT_EINVAL, "sun azimuth %g degrees: must be finite", sun->azimuth_deg);
    if (!(sun->radius_deg >= 0) || !(sun->radius_deg <= CT_SUN_MAX_RADIUS))
        CT_FAIL(CT_EINVAL, "sun radius %g degrees: accepted 0 (a point: a plane wave) to %g (the real sun: %g)",
                sun->radius_deg, CT_SUN_MAX_RADIUS, CT_SUN_RADIUS);
    if (!(zenith + sun->radius_deg < 90))
        CT_FAIL(CT_EINVAL, "sun elevation %g degrees with radius %g: part of the disk is below the horizon",
                ct_sun_elevation_deg(sun), sun->radius_deg);
    return CT_OK;
}

double ct_fresnel_transmittance(double cos_i, double ior)
{
    double sin_t = sqrt(fmax(0, 1 - cos_i * cos_i)) / ior, cos_t = sqrt(fmax(0, 1 - sin_t * sin_t));
    double rs = (cos_i - ior * cos_t) / (cos_i + ior * cos_t), rp = (cos_t - ior * cos_i) / (cos_t + ior * cos_i);
    return 1 - 0.5 * (rs * rs + rp * rp);
}

void ct_refraction_init(ct_refraction *r, const ct_sun *sun, double ior, int fresnel)
{
    /* from the zenith angle, so that overhead is exact: cos e = sin 0 = 0 */
    double ti = radians(ct_sun_zenith_deg(sun)), a = radians(sun->azimuth_deg);
    double sin_e = cos(ti), cos_e = sin(ti);
    r->elevation_deg = ct_sun_elevation_deg(sun);
    r->toward[0] = sun->azimuth_deg == 0 ? 1 : cos(a);
    r->toward[1] = sun->azimuth_deg == 0 ? 0 : sin(a);
    r->d[0] = -cos_e * r->toward[0];
    r->d[1] = -cos_e * r->toward[1];
    r->d[2] = sin_e;
    r->eta = 1.0 / ior;
    r->ior = ior;
    r->sin_i = cos_e;
    r->cot_e = cos_e / sin_e;
    double sin_t = cos_e / ior, tan_t = sin_t / sqrt(1 - sin_t * sin_t);
    r->flat[0] = -tan_t * r->toward[0];
    r->flat[1] = -tan_t * r->toward[1];
    r->fresnel = fresnel;
    r->t_flat = ct_fresnel_transmittance(sin_e, ior);
}

void ct_refract(const ct_refraction *r, double gx, double gy, double *tx, double *ty, double *power)
{
    double norm = sqrt(1 + gx * gx + gy * gy), inv = 1.0 / norm;
    double nx = -gx * inv, ny = -gy * inv, nz = -inv;                      /* toward the air */
    double c1 = fmax(0, -(nx * r->d[0] + ny * r->d[1] + nz * r->d[2]));    /* cos of incidence (0: from behind) */
    double c2 = sqrt(fmax(0, 1 - r->eta * r->eta * (1 - c1 * c1)));        /* cos of refraction */
    double f = r->eta * c1 - c2;
    double t0 = r->eta * r->d[0] + f * nx, t1 = r->eta * r->d[1] + f * ny, t2 = r->eta * r->d[2] + f * nz;
    *tx = t0 / t2;
    *ty = t1 / t2;
    *power = 1 - r->cot_e * (r->toward[0] * gx + r->toward[1] * gy);
    if (r->fresnel) *power *= ct_fresnel_transmittance(c1, r->ior) / r->t_flat;
}

double ct_slope_toward(const ct_refraction *r, double gx, double gy)
{
    return r->toward[0] * gx + r->toward[1] * gy;
}

