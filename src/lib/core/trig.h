/*
 * core/trig.h -- sin and cos of a phase given in cycles (not installed):
 * the ocean's modes (surface.c) and the screen's samples and propagators'
 * transfer functions (waves_kernels.h) form phases in cycles in double
 * and reduce them before the polynomial, which keeps float tables exact to
 * rounding at any depth.
 */
#ifndef CT_CORE_TRIG_H
#define CT_CORE_TRIG_H

#include "core/base.h"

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

#endif
