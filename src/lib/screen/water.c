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
 * Case 1 water's own absorbers, by chlorophyll C [mg/m^3]: the particles'
 * (algae and the detritus that goes with them) a_p = A_p C^E_p, A. Bricaud,
 * A. Morel, M. Babin, K. Allali and H. Claustre, "Variations of light
 * absorption by suspended particles with chlorophyll a concentration in
 * oceanic (case 1) waters", J. Geophys. Res. 103(C13), 31033 (1998), their
 * fit over 0.02 .. 25 mg/m^3 taken every 10 nm (a_p(440) = 0.0520 C^0.635);
 * and the dissolved organic matter that covaries with them, 0.2 a_p(440)
 * exp(-0.014 (lambda - 440)): Morel's (1991) yellow substance at a fifth of
 * the other absorbers at 440 nm with Bricaud, Morel and Prieur's (1981)
 * slope, the fifth taken of the particles alone (pure water's 0.006 /m at
 * 440 nm is not a constituent that covaries).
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

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double ct_water_ior(double wavelength_nm, double temperature_c, double salinity_ppt)
{
    double l = wavelength_nm, t = temperature_c, s = salinity_ppt;
    return 1.31405 + (1.779e-4 - 1.05e-6 * t + 1.6e-8 * t * t) * s - 2.02e-6 * t * t +
           (15.868 + 0.01155 * s - 0.00423 * t) / l - 4382.0 / (l * l) + 1.1455e6 / (l * l * l);
}

static const struct {
    const char *name;
    double nm, weight;
} rgb[] = {{"R", 611.4, CT_LUMINANCE_R}, {"G", 549.1, CT_LUMINANCE_G}, {"B", 464.2, CT_LUMINANCE_B}};

static void set_channel(ct_channel *out, const char *name, double nm, double weight)
{
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "%s", name);
    out->wavelength_nm = nm;
    out->ior = ct_water_ior(nm, 20.0, 0.0);
    out->weight = weight;
}

void ct_channels_rgb(ct_channel out[3])
{
    for (size_t c = 0; c < 3; c++) set_channel(&out[c], rgb[c].name, rgb[c].nm, rgb[c].weight);
}

int ct_channels_are_rgb(const ct_channel *channels, size_t count)
{
    int same = channels && count == 3;
    for (size_t c = 0; same && c < 3; c++)
        same = !strcmp(channels[c].name, rgb[c].name) && channels[c].wavelength_nm == rgb[c].nm;
    return same;
}

static int longer_first(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x < y) - (x > y);
}

ct_status ct_channels_wavelengths(const double *nm, size_t count, ct_channel *out)
{
    if (count < 1 || count > CT_MAX_CHANNELS)
        CT_FAIL(CT_EINVAL, "%zu wavelengths: accepted 1 .. %d", count, CT_MAX_CHANNELS);
    double sorted[CT_MAX_CHANNELS];
    for (size_t c = 0; c < count; c++) {
        if (!(nm[c] >= 400 && nm[c] <= 700) || nm[c] != floor(nm[c]))
            CT_FAIL(CT_EINVAL, "wavelength %g nm: accepted whole nanometres 400 .. 700 (the range of water's "
                    "index and absorption here)", nm[c]);
        sorted[c] = nm[c];
    }
    qsort(sorted, count, sizeof *sorted, longer_first);
    for (size_t c = 1; c < count; c++)
        if (sorted[c] == sorted[c - 1]) CT_FAIL(CT_EINVAL, "wavelength %g nm given twice", sorted[c]);
    for (size_t c = 0; c < count; c++) {
        char name[sizeof out->name];
        snprintf(name, sizeof name, "%.0fnm", sorted[c]);
        set_channel(&out[c], name, sorted[c], 1.0 / (double)count);
    }
    return CT_OK;
}

/* [1/m] at 400, 410, ..., 700 nm. */
static const double pope_fry[] = {
    0.00663, 0.00473, 0.00454, 0.00495, 0.00635, 0.00922, 0.00979, 0.01060, 0.01270, 0.01500, /* 400 .. 490 */
    0.02040, 0.03250, 0.04090, 0.04340, 0.04740, 0.05650, 0.06190, 0.06950, 0.08960, 0.13510, /* 500 .. 590 */
    0.22240, 0.26440, 0.27550, 0.29160, 0.31080, 0.34000, 0.41000, 0.43900, 0.46500, 0.51600, /* 600 .. 690 */
    0.62400,                                                                                   /* 700 */
};

/* Bricaud et al. 1998: A_p [m^2/mg] and E_p at 400, 410, ..., 700 nm. */
static const double particles_a[] = {
    0.043321, 0.046699, 0.049477, 0.051299, 0.052019, 0.047932, 0.044552, 0.041530, 0.037742, 0.034124, /* 400 .. */
    0.028819, 0.023181, 0.018943, 0.015987, 0.013722, 0.011825, 0.010031, 0.009040, 0.008809, 0.008944, /* 500 .. */
    0.008543, 0.008528, 0.008957, 0.009325, 0.009730, 0.010298, 0.013335, 0.019890, 0.018300, 0.008683, /* 600 .. */
    0.003934,
};
static const double particles_e[] = {
    0.7026, 0.6882, 0.6712, 0.6543, 0.6350, 0.6151, 0.6124, 0.6129, 0.6065, 0.6200, /* 400 .. 490 */
    0.6557, 0.7060, 0.7551, 0.7920, 0.8218, 0.8385, 0.8413, 0.8364, 0.8276, 0.8117, /* 500 .. 590 */
    0.8049, 0.8248, 0.8438, 0.8455, 0.8374, 0.8142, 0.8230, 0.8177, 0.8352, 0.9314, /* 600 .. 690 */
    1.0132,
};
#define TABLE_COUNT (sizeof pope_fry / sizeof pope_fry[0])
_Static_assert(sizeof particles_a == sizeof pope_fry && sizeof particles_e == sizeof pope_fry,
               "one wavelength grid for the three tables");

/* Linear in a table at 400, 410, ..., 700 nm, its end values outside. */
static double at_wavelength(const double *table, double wavelength_nm)
{
    double at = (wavelength_nm - 400) / 10;
    if (!(at > 0)) return table[0];
    if (at >= (double)(TABLE_COUNT - 1)) return table[TABLE_COUNT - 1];
    size_t k = (size_t)at;
    double t = at - (double)k;
    return table[k] + t * (table[k + 1] - table[k]);
}

double ct_pure_water_absorption(double wavelength_nm) { return at_wavelength(pope_fry, wavelength_nm); }

#define YELLOW_SHARE 0.2    /* of the particles' absorption at 440 nm */
#define YELLOW_SLOPE 0.014  /* [1/nm] */

double ct_case1_absorption(double chlorophyll, double wavelength_nm)
{
    if (!(chlorophyll > 0)) return 0;
    double particles = at_wavelength(particles_a, wavelength_nm) * pow(chlorophyll, at_wavelength(particles_e, wavelength_nm));
    double at_440 = at_wavelength(particles_a, 440) * pow(chlorophyll, at_wavelength(particles_e, 440));
    return particles + YELLOW_SHARE * at_440 * exp(-YELLOW_SLOPE * (wavelength_nm - 440));
}
