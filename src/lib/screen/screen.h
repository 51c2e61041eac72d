/*
 * screen/screen.h -- the phase screen's samples and its sampling limit
 * (screen.c; not installed).
 */
#ifndef CT_SCREEN_SCREEN_H
#define CT_SCREEN_SCREEN_H

#include "core/trig.h"
#include "caustab/optics.h"

/* ct_screen_factor and ct_choose_wavelength of the sun's zenith angle
 * [deg] (ct_sun_zenith_deg), as the optics compute: overhead exactly 0. */
double ct_screen_factor_zenith(double ior, double zenith_deg);
ct_status ct_wavelength_zenith(ct_wavelength_rule rule, double given, double max_slope, size_t n, double tile,
                               double ior, double zenith_deg, double *lambda);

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

#endif
