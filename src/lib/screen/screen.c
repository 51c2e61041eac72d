/*
 * screen.c -- the phase screen and its sampling rule.
 *
 * A column of water of height h delays the wave by (n-1) h of optical path
 * relative to air, so overhead the screen is psi0 = exp(i phi),
 * phi = k (n-1)/n h with k the wavenumber in water (docs/physics.md); for a
 * sun at incidence theta_i the transmitted wave's periodic envelope has
 * phi = k c h, c = cos(theta_t) - cos(theta_i) / n (a plane interface
 * raised by h delays it by exactly that). ct_screen_sample (screen/screen.h)
 * forms it, the propagator stores it. This file holds the rule that decides
 * whether the grid resolves it, and the wavelength choice: the screen is
 * resolved while k c |grad h| < pi/dx, with the slopes of the surface's
 * trigonometric interpolant (surface/slopes.c).
 */
#include "screen/screen.h"
#include "screen/light.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <math.h>

double ct_screen_factor_zenith(double ior, double zenith_deg)
{
    double ti = zenith_deg * (CT_PI / 180.0), sin_t = sin(ti) / ior;
    return sqrt(1 - sin_t * sin_t) - cos(ti) / ior;  /* overhead: 1 - 1/n */
}

double ct_lambda_min(size_t n, double tile, double screen_factor, double max_slope)
{
    return 2.0 * (tile / (double)n) * screen_factor * max_slope;
}

/* The public calls take the elevation, as ct_sun does; inside, the zenith
 * angle (overhead exactly 0). */
static double zenith_of(double elevation_deg) { return ct_sun_zenith_deg(&(ct_sun){.elevation_deg = elevation_deg}); }

double ct_screen_factor(double ior, double elevation_deg) { return ct_screen_factor_zenith(ior, zenith_of(elevation_deg)); }

ct_status ct_choose_wavelength(ct_wavelength_rule rule, double given, double max_slope, size_t n, double tile,
                               double ior, double elevation_deg, double *lambda)
{
    return ct_wavelength_zenith(rule, given, max_slope, n, tile, ior, zenith_of(elevation_deg), lambda);
}

ct_status ct_wavelength_zenith(ct_wavelength_rule rule, double given, double max_slope, size_t n, double tile,
                               double ior, double zenith_deg, double *lambda)
{
    double dx = tile / (double)n;
    double lambda_min = ct_lambda_min(n, tile, ct_screen_factor_zenith(ior, zenith_deg), max_slope);
    switch (rule) {
    case CT_WAVELENGTH_MORAVEC: *lambda = 2.0 * dx; return CT_OK;
    case CT_WAVELENGTH_AUTO:
        *lambda = lambda_min > 0 ? CT_SAMPLING_MARGIN * lambda_min : 2.0 * dx;
        return CT_OK;
    case CT_WAVELENGTH_GIVEN:
        if (!(given > 0) || !isfinite(given))
            CT_FAIL(CT_EINVAL, "wavelength %g m: must be > 0", given);
        *lambda = given;
        return CT_OK;
    }
    CT_FAIL(CT_EINVAL, "unknown wavelength rule %d", (int)rule);
}
