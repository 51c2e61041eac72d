/*
 * test_water.c -- water's refractive index and the colour channels:
 *   - the Quan and Fry (1995) fit against measured indices of fresh water
 *     at 20 C (1.3311 at 656.3 nm, 1.3330 at 589.3, 1.3371 at 486.1,
 *     1.3430 at 404.7), within 3e-4;
 *   - salt raises the index (seawater at 35 per mille is about 0.0064
 *     higher at 589 nm);
 *   - R, G, B lie in order of wavelength, each at water's index there, and
 *     the luminance weights sum to 1 (a mean-1 table has mean luminance 1);
 *   - Case 1 water from chlorophyll: Gordon and Morel's b(550) = 0.30
 *     C^0.62 and Morel's B = 0.002 + 0.02 (0.5 - 0.25 log10 C) typed here;
 *     the absorption at 440 nm, 1.2 x Bricaud et al.'s published a_p(440) =
 *     0.0520 C^0.635 (the particles and the dissolved matter at a fifth of
 *     them) within 0.5%; the algae's red band (a peak near 675 nm over
 *     600 nm) and the blue-green window (less at 550 than at 440 or 675);
 *     more chlorophyll, more absorption at every wavelength; the whole
 *     absorption at C = 1, 440 nm, in the 0.05 .. 0.09 /m that Case 1
 *     models give; 0.01 and 30 mg/m^3 refused, the field named.
 */
#include "caustab.h"
#include "check.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void test_case1(void)
{
    const double cs[] = {0.05, 0.3, 1, 3, 20};
    int laws = 1, at440 = 1, bands = 1, rising = 1;
    for (size_t i = 0; i < sizeof cs / sizeof *cs; i++) {
        double c = cs[i];
        ct_water w;
        laws = laws && ct_water_case1(c, &w) == CT_OK && fabs(w.scattering - 0.30 * pow(c, 0.62)) < 1e-12 &&
               fabs(w.backscatter - (0.002 + 0.02 * (0.5 - 0.25 * log10(c)))) < 1e-12 && w.chlorophyll == c &&
               w.absorption == 0 && ct_check_water(&w) == CT_OK;
        at440 = at440 && fabs(ct_case1_absorption(c, 440) / (1.2 * 0.0520 * pow(c, 0.635)) - 1) < 5e-3;
        bands = bands && ct_case1_absorption(c, 675) > ct_case1_absorption(c, 600) &&
                ct_case1_absorption(c, 550) < ct_case1_absorption(c, 440) &&
                ct_case1_absorption(c, 550) < ct_case1_absorption(c, 675);
        for (double nm = 400; nm <= 700 && i > 0; nm += 7)
            rising = rising && ct_case1_absorption(c, nm) > ct_case1_absorption(cs[i - 1], nm);
        double whole = ct_water_absorption_at(&w, 440) - ct_pure_water_absorption(440);
        at440 = at440 && fabs(whole - ct_case1_absorption(c, 440)) < 1e-15;
    }
    CHECK(laws, "Case 1 water: Gordon and Morel's scattering, Morel's backscatter fraction", "%s", "a law differs");
    CHECK(at440, "Case 1 absorption at 440 nm: 1.2 x Bricaud et al.'s 0.0520 C^0.635", "C 1: %.5g",
          ct_case1_absorption(1, 440));
    CHECK(bands, "Case 1 absorption: the red band over 600 nm, the window at 550 nm", "%.4g %.4g %.4g",
          ct_case1_absorption(1, 440), ct_case1_absorption(1, 550), ct_case1_absorption(1, 675));
    CHECK(rising, "more chlorophyll absorbs more at every wavelength", "%s", "not at one");
    ct_water w1;
    ct_water_case1(1, &w1);
    double a = ct_water_absorption_at(&w1, 440);
    CHECK(a > 0.05 && a < 0.09, "C = 1 at 440 nm: the whole absorption within Case 1 models' 0.05 .. 0.09 /m", "%.4g", a);
    printf("# Case 1, C = 1: a(440) %.4f, a(550) %.4f, a(675) %.4f /m; b(550) %.3f, B %.4f\n", a,
           ct_water_absorption_at(&w1, 550), ct_water_absorption_at(&w1, 675), w1.scattering, w1.backscatter);
    ct_water w;
    CHECK(ct_water_case1(0.01, &w) == CT_EINVAL && ct_last_error_field() == CT_FIELD_CHLOROPHYLL &&
              ct_water_case1(30, &w) == CT_EINVAL,
          "chlorophyll outside 0.02 .. 25 mg/m^3 refused, the field named", "%s", ct_last_error());
    w1.chlorophyll = 40;
    CHECK(ct_check_water(&w1) == CT_EINVAL && strstr(ct_last_error(), "chlorophyll"),
          "ct_check_water refuses a chlorophyll past the fit", "%s", ct_last_error());
}


int main(void)
{
    const double measured[][2] = {{656.3, 1.3311}, {589.3, 1.3330}, {486.1, 1.3371}, {404.7, 1.3430}};
    double worst = 0;
    for (size_t i = 0; i < 4; i++) worst = fmax(worst, fabs(ct_water_ior(measured[i][0], 20, 0) - measured[i][1]));
    printf("# Quan-Fry against measured fresh water at 20 C: worst %.2g\n", worst);
    CHECK(worst < 3e-4, "water's index: the fit against measurements", "worst %.3g", worst);
    double salt = ct_water_ior(589.3, 20, 35) - ct_water_ior(589.3, 20, 0);
    CHECK(salt > 0.005 && salt < 0.008, "seawater refracts more", "%.4g", salt);

    ct_channel rgb[3];
    ct_channels_rgb(rgb);
    int ok = !strcmp(rgb[0].name, "R") && !strcmp(rgb[1].name, "G") && !strcmp(rgb[2].name, "B") &&
             rgb[0].wavelength_nm > rgb[1].wavelength_nm && rgb[1].wavelength_nm > rgb[2].wavelength_nm;
    for (size_t c = 0; c < 3; c++) ok = ok && rgb[c].ior == ct_water_ior(rgb[c].wavelength_nm, 20, 0);
    CHECK(ok, "R, G, B in order of wavelength, each at water's index", "%s %g %g", rgb[0].name, rgb[0].wavelength_nm,
          rgb[0].ior);
    CHECK(fabs(CT_LUMINANCE_R + CT_LUMINANCE_G + CT_LUMINANCE_B - 1) < 1e-12, "luminance weights sum to 1", "%g",
          CT_LUMINANCE_R + CT_LUMINANCE_G + CT_LUMINANCE_B);
    test_case1();
    CHECK_DONE();
}
