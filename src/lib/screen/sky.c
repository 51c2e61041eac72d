/*
 * sky.c -- the sky's share of the daylight, above the water and just
 * below it (caustab/optics.h: ct_sky).
 *
 * Above the water: R. E. Bird and C. Riordan, "Simple solar spectral model
 * for direct and diffuse irradiance on horizontal and tilted planes at the
 * Earth's surface for cloudless atmospheres", J. Climate Appl. Meteor. 25,
 * 87 (1986) (SPCTRAL2; the equation numbers below are the report's, SERI
 * TR-215-2436, with the constants of NREL's spectrl2_2.c). Per wavelength,
 * the direct irradiance on the horizontal plane is H0 cos Z Tr Ta Tgas
 * and the diffuse Cs (Ir + Ia + Ig) with
 *   Ir = H0 cos Z Tgas Taa (1 - Tr^0.95) / 2                 (3-5)
 *   Ia = H0 cos Z Tgas Taa Tr^1.5 (1 - Tas) Fs                (3-6)
 *   Ig = (direct + Ir + Ia) rs rg / (1 - rs rg)               (3-7)
 * so the extraterrestrial spectrum H0 and the gases' absorption Tgas
 * (ozone, water vapour, oxygen: they dim both alike) cancel in the share;
 * they are left out, also of the sky's reflectivity rs (3-8), where their
 * visible transmittance is within a few percent of 1. Rayleigh: Tr =
 * exp(-M / (l^4 (115.6406 - 1.3366 / l^2))), l in um (2-4); aerosol: the
 * Angstrom law tau(l) = tau500 (l / 0.5)^-1.14 (2-7), Ta = exp(-tau M),
 * the single-scattering albedo 0.945 exp(-0.095 ln(l / 0.4)^2) (3-16)
 * splitting it into Tas and Taa (3-9, 3-10), the forward share Fs from the
 * asymmetry 0.65 (3-11 .. 3-14) -- the model's rural aerosol; Cs =
 * (l + 0.55)^1.8 below 450 nm (3-17); the air mass of Kasten and Young
 * 1989, M = 1 / (cos Z + 0.50572 (96.07995 - Z)^-1.6364), at sea level;
 * the sea's albedo rg = 0.06 (Payne 1972, a high sun). A clear sky has
 * tau500 = 0.1, a hazy one 0.4.
 *
 * Below a flat surface the sun's light is T(theta) of it (Fresnel) and a
 * uniform sky's Td = int T(t) 2 sin t cos t dt; the refracted sky's mean
 * cosine, mu_d = E_d / E_0 = int T cos t sin t dt / int T cos t sin t /
 * cos t_w dt (the radiance n^2 T L in a solid angle shrunk by n^2 cos t /
 * cos t_w), sets how fast the sky's light fades with depth.
 */
#include "screen/light.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <math.h>

static double radians(double deg) { return deg * (CT_PI / 180.0); }

struct atmosphere {
    double tau500;
};

static const struct atmosphere skies[] = {
    [CT_SKY_CLEAR] = {0.1},
    [CT_SKY_HAZY] = {0.4},
};

#define ANGSTROM_ALPHA 1.14
#define ALBEDO_400 0.945
#define ALBEDO_SLOPE 0.095
#define ASYMMETRY 0.65
#define SEA_ALBEDO 0.06

/* The transmittances of one air mass: Rayleigh, aerosol scattering and
 * aerosol absorption. */
struct transmittance {
    double tr, tas, taa;
};

static struct transmittance through(double mass, double um, double tau500)
{
    double tau = tau500 * pow(um / 0.5, -ANGSTROM_ALPHA);
    double albedo = ALBEDO_400 * exp(-ALBEDO_SLOPE * pow(log(um / 0.4), 2));
    return (struct transmittance){
        .tr = exp(-mass / (pow(um, 4) * (115.6406 - 1.3366 / (um * um)))),
        .tas = exp(-albedo * tau * mass),
        .taa = exp(-(1 - albedo) * tau * mass),
    };
}

/* Fs, the aerosol's forward share at cos Z = mu (3-11 .. 3-14). */
static double forward_share(double mu)
{
    double alg = log(1 - ASYMMETRY);
    double afs = alg * (1.459 + alg * (0.1595 + alg * 0.4129));
    double bfs = alg * (0.0783 + alg * (-0.3824 - alg * 0.5874));
    return 1 - 0.5 * exp((afs + bfs * mu) * mu);
}

double ct_sky_diffuse_share(ct_sky_kind kind, double elevation_deg, double wavelength_nm)
{
    if (kind == CT_SKY_OVERCAST) return 1;
    if (kind != CT_SKY_CLEAR && kind != CT_SKY_HAZY) return 0;
    double zenith = 90 - elevation_deg, mu = cos(radians(zenith)), um = wavelength_nm / 1000;
    double mass = 1 / (mu + 0.50572 * pow(96.07995 - zenith, -1.6364));
    struct transmittance t = through(mass, um, skies[kind].tau500), t18 = through(1.8, um, skies[kind].tau500);
    double ta = t.tas * t.taa;
    double direct = mu * t.tr * ta;
    double ir = mu * t.taa * (1 - pow(t.tr, 0.95)) * 0.5;
    double ia = mu * t.taa * pow(t.tr, 1.5) * (1 - t.tas) * forward_share(mu);
    double rs = t18.taa * (0.5 * (1 - t18.tr) + (1 - forward_share(1 / 1.8)) * t18.tr * (1 - t18.tas));
    double ig = (direct + ir + ia) * rs * SEA_ALBEDO / (1 - rs * SEA_ALBEDO);
    double cs = wavelength_nm <= 450 ? pow(um + 0.55, 1.8) : 1;
    double diffuse = cs * (ir + ia + ig);
    return diffuse / (diffuse + direct);
}

#define QUAD 2000

double ct_sky_transmittance(double ior)
{
    double sum = 0, h = (CT_PI / 2) / QUAD;
    for (int k = 0; k < QUAD; k++) {
        double t = (k + 0.5) * h;
        sum += ct_fresnel_transmittance(cos(t), ior) * 2 * sin(t) * cos(t) * h;
    }
    return sum;
}

double ct_sky_mean_cosine(double ior)
{
    double down = 0, scalar = 0, h = (CT_PI / 2) / QUAD;
    for (int k = 0; k < QUAD; k++) {
        double t = (k + 0.5) * h, s = sin(t) / ior, cos_w = sqrt(1 - s * s);
        double w = ct_fresnel_transmittance(cos(t), ior) * cos(t) * sin(t);
        down += w, scalar += w / cos_w;
    }
    return down / scalar;
}

double ct_sky_share_below(const ct_sky *sky, double elevation_deg, double wavelength_nm, double ior)
{
    if (sky->kind == CT_SKY_FRACTION) return sky->fraction;
    double f = ct_sky_diffuse_share(sky->kind, elevation_deg, wavelength_nm);
    if (f <= 0 || f >= 1) return f;
    double sun = (1 - f) * ct_fresnel_transmittance(sin(radians(elevation_deg)), ior);
    double diffuse = f * ct_sky_transmittance(ior);
    return diffuse / (diffuse + sun);
}

ct_status ct_check_sky(const ct_sky *sky)
{
    if ((unsigned)sky->kind > CT_SKY_FRACTION)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_SKY, "sky %d: accepted none, clear, hazy, overcast or a fraction",
                      (int)sky->kind);
    if (sky->kind == CT_SKY_FRACTION && !(sky->fraction >= 0 && sky->fraction <= 1))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_SKY, "sky fraction %g: accepted 0 .. 1", sky->fraction);
    return CT_OK;
}
