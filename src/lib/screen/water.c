/*
 * water.c -- water's refractive index by wavelength, and the colour
 * channels a table can be built in.
 *
 * Index: X. Quan and E. S. Fry, "Empirical equation for the index of
 * refraction of seawater", Appl. Opt. 34, 3477 (1995): a fit over
 * 400 .. 700 nm, 0 .. 30 C and salinity 0 .. 35 per mille, within about
 * 1e-4 of the measurements (1.3311 at 656.3 nm, 1.3330 at 589.3 nm,
 * 1.3371 at 486.1 nm, 1.3430 at 404.7 nm for fresh water at 20 C).
 *
 * Absorption of pure water: R. M. Pope and E. S. Fry, "Absorption spectrum
 * (380-700 nm) of pure water. II. Integrating cavity measurements", Appl.
 * Opt. 36, 8710 (1997), every 10 nm from 400 to 700 nm, linear between.
 *
 * RGB: each channel is monochromatic light at the dominant wavelength of
 * an ITU-R BT.709 (sRGB) primary relative to the D65 white, R 611.4 nm,
 * G 549.1 nm, B 464.2 nm (the intersections of the lines from D65 through
 * the primaries' chromaticities (0.64, 0.33), (0.30, 0.60), (0.15, 0.06)
 * with the CIE 1931 2-degree spectral locus, interpolated linearly in its
 * 5 nm table): a renderer working in linear Rec. 709 / sRGB takes the
 * channels as its own, and their luminance is 0.2126 R + 0.7152 G +
 * 0.0722 B (BT.709).
 */
#include "core/base.h"
#include "caustab/optics.h"

#include <string.h>

double ct_water_ior(double wavelength_nm, double temperature_c, double salinity_ppt)
{
    double l = wavelength_nm, t = temperature_c, s = salinity_ppt;
    return 1.31405 + (1.779e-4 - 1.05e-6 * t + 1.6e-8 * t * t) * s - 2.02e-6 * t * t +
           (15.868 + 0.01155 * s - 0.00423 * t) / l - 4382.0 / (l * l) + 1.1455e6 / (l * l * l);
}

void ct_channels_rgb(ct_channel out[3])
{
    static const struct { const char *name; double nm; } rgb[] = {{"R", 611.4}, {"G", 549.1}, {"B", 464.2}};
    for (size_t c = 0; c < 3; c++) {
        memset(&out[c], 0, sizeof out[c]);
        strcpy(out[c].name, rgb[c].name);
        out[c].wavelength_nm = rgb[c].nm;
        out[c].ior = ct_water_ior(rgb[c].nm, 20.0, 0.0);
    }
}

/* [1/m] at 400, 410, ..., 700 nm. */
static const double pope_fry[] = {
    0.00663, 0.00473, 0.00454, 0.00495, 0.00635, 0.00922, 0.00979, 0.01060, 0.01270, 0.01500, /* 400 .. 490 */
    0.02040, 0.03250, 0.04090, 0.04340, 0.04740, 0.05650, 0.06190, 0.06950, 0.08960, 0.13510, /* 500 .. 590 */
    0.22240, 0.26440, 0.27550, 0.29160, 0.31080, 0.34000, 0.41000, 0.43900, 0.46500, 0.51600, /* 600 .. 690 */
    0.62400,                                                                                   /* 700 */
};
#define POPE_FRY_COUNT (sizeof pope_fry / sizeof pope_fry[0])

double ct_pure_water_absorption(double wavelength_nm)
{
    double at = (wavelength_nm - 400) / 10;
    if (!(at > 0)) return pope_fry[0];
    if (at >= (double)(POPE_FRY_COUNT - 1)) return pope_fry[POPE_FRY_COUNT - 1];
    size_t k = (size_t)at;
    double t = at - (double)k;
    return pope_fry[k] + t * (pope_fry[k + 1] - pope_fry[k]);
}
