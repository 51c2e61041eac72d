/*
 * surface.c -- tileable height fields h(x, y, t) [m] on an L x L tile.
 *
 * The ocean is spectral synthesis (Tessendorf, "Simulating Ocean Water",
 * SIGGRAPH course notes 2001): h~(k,t) = h0(k) e^{iwt} + conj(h0(-k)) e^{-iwt},
 * Hermitian by construction, so one complex-to-real FFT gives real heights.
 * Each mode's random amplitude is drawn from a hash of (seed, m, l), the
 * mode's integer wave numbers, so a surface keeps its modes when N changes:
 * the same seed on a finer grid is the same sea, better resolved.
 * With a loop T the frequencies are quantized to multiples of 2 pi / T, and
 * phases are computed in cycles of T, so h(T) == h(0) bit for bit.
 * The analytic surfaces (sine, bump, step) and heightmaps are static.
 */
#include "core/trig.h"
#include "core/parallel.h"
#include "core/buffers.h"
#include "surface/slopes.h"
#include "surface/ocean.h"
#include "core/base.h"
#include "caustab/surface.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define GRAVITY 9.81                /* [m/s^2] */
#define SURFACE_TENSION 7.28e-5     /* sigma/rho of water [m^3/s^2] */
#define JONSWAP_GAMMA 3.3

struct ct_surface {
    ct_surface_params p;
    size_t n;
    double *static_h;       /* analytic / heightmap heights, or NULL */
    /* ocean: per half-spectrum bin (N x (N/2+1)): amplitudes and rates */
    unsigned char *block;   /* the ocean's arrays below, each from a 64-byte boundary */
    fftw_complex *h0_pos;   /* h0(k) */
    fftw_complex *h0_neg;   /* conj(h0(-k)) */
    double *rate;           /* w [rad/s], or loop harmonics q (cycles/T) */
    fftw_complex *spec;     /* scratch half spectrum */
    double *out;            /* c2r output */
    fftw_plan plan;
    ct_surface_stats stats;
};

void ct_surface_params_default(ct_surface_params *p)
{
    memset(p, 0, sizeof *p);
    p->kind = CT_SURFACE_OCEAN;
    p->n = 512;
    p->tile = 1.0;
    p->amplitude = 0.002;
    p->sine_period = 0.1;
    p->sine_dims = 1;
    p->radius = 0.05;
    p->spectrum = CT_SPECTRUM_PHILLIPS;
    p->wind = 2.0;
    p->direction_deg = 30.0;
    p->rms_slope = 0.08;
    p->cutoff = 0.004;
    p->seed = 1;
    p->speed = 1.0;
}

/* ------------------------------------------------------------ randomness */

/* The set-up draws two Gaussian pairs and a spectrum value for each of the
 * N^2/2 modes (131k at 512^2); with libm's scalar log, exp, sin and cos
 * that was 25 ms of a 512^2 still. The functions below are branch-free,
 * so the loops over a row of modes vectorize (fill_rows is built per CPU
 * level, CT_HOT), each within a few ulp of libm's. */

CT_INLINE uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

CT_INLINE double bits_double(uint64_t u)
{
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

CT_INLINE uint64_t double_bits(double d)
{
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return u;
}

/* An integer below 2^52 as a double, exactly, without a 64-bit integer
 * conversion (x86-64 has none in vectors before AVX-512). */
CT_INLINE double small_u64_double(uint64_t x)
{
    return bits_double(0x4330000000000000ull | x) - 4503599627370496.0;  /* 2^52 */
}

/* Uniform in (0, 1], from the 53 high bits: (bits >> 11) + 1 over 2^53. */
CT_INLINE double unit_uniform(uint64_t bits)
{
    uint64_t x = (bits >> 11) + 1;  /* 1 .. 2^53 */
    double v = small_u64_double(x >> 26) * 67108864.0 + small_u64_double(x & 0x3FFFFFFull);  /* exact */
    return v * (1.0 / 9007199254740992.0);
}

#define LN2_HI 6.93147180369123816490e-01  /* ln 2 in two parts (fdlibm's): */
#define LN2_LO 1.90821492927058770002e-10  /* n LN2_HI is exact for |n| < 2^11 */

/* ln u for u in [2^-53, 1]: u = 2^e m, m in [sqrt(1/2), sqrt(2)), ln m =
 * 2 atanh(f), f = (m - 1)/(m + 1), |f| < 0.172, by its series to f^21. */
CT_INLINE double log_unit(double u)
{
    uint64_t bits = double_bits(u), mant = bits & 0x000FFFFFFFFFFFFFull;
    int high = mant > 0x6A09E667F3BCDull;  /* m > sqrt(2): take m/2 */
    double m = bits_double(mant | (high ? 0x3FE0000000000000ull : 0x3FF0000000000000ull));
    double e = small_u64_double(bits >> 52) - (high ? 1022.0 : 1023.0);
    double f = (m - 1) / (m + 1), f2 = f * f;
    double series = 1 + f2 * (1.0 / 3 + f2 * (1.0 / 5 + f2 * (1.0 / 7 + f2 * (1.0 / 9 + f2 * (1.0 / 11 +
                    f2 * (1.0 / 13 + f2 * (1.0 / 15 + f2 * (1.0 / 17 + f2 * (1.0 / 19 + f2 * (1.0 / 21))))))))));
    return e * LN2_HI + (2 * f * series + e * LN2_LO);
}

/* e^x for x <= 0 (0 below -745.2): x = n ln 2 + r, |r| <= ln2/2, e^r by
 * its Taylor series to r^13, times 2^n in two steps (subnormal results). */
CT_INLINE double exp_nonpositive(double x)
{
    double xc = x < -746.0 ? -746.0 : x;
    double n = __builtin_rint(xc * 1.44269504088896340736);
    double r = (xc - n * LN2_HI) - n * LN2_LO;
    double er = 1 + r * (1 + r * (1.0 / 2 + r * (1.0 / 6 + r * (1.0 / 24 + r * (1.0 / 120 + r * (1.0 / 720 +
                r * (1.0 / 5040 + r * (1.0 / 40320 + r * (1.0 / 362880 + r * (1.0 / 3628800 +
                r * (1.0 / 39916800 + r * (1.0 / 479001600 + r * (1.0 / 6227020800.0)))))))))))));
    int64_t ni = (int64_t)(double_bits(n + 6755399441055744.0) - 0x4338000000000000ull);  /* n, exactly */
    int64_t n1 = ni / 2, n2 = ni - n1;                   /* each >= -1023: 2^n1 2^n2 normal */
    double v = er * bits_double((uint64_t)(n1 + 1023) << 52) * bits_double((uint64_t)(n2 + 1023) << 52);
    return x < -746.0 ? 0.0 : v;
}

/* Two independent standard normals for mode (m, l): Box-Muller on a
 * hash of the seed and the mode; key0 = splitmix64(seed). */
CT_INLINE void mode_gaussians(uint64_t key0, int m, int l, double *g1, double *g2)
{
    uint64_t key = splitmix64(key0 ^ (uint64_t)(int64_t)m);
    key = splitmix64(key ^ ((uint64_t)(int64_t)l << 1));
    double u1 = unit_uniform(splitmix64(key ^ 1));
    double u2 = unit_uniform(splitmix64(key ^ 2));
    double r = sqrt(-2.0 * log_unit(u1)), sn, cs;
    ct_sincos_cycles(ct_frac_cycles(u2), &sn, &cs);
    *g1 = r * cs;
    *g2 = r * sn;
}

/* ------------------------------------------------------------- the ocean */

static double omega_of(double k, double depth)
{
    double w2 = GRAVITY * k + SURFACE_TENSION * k * k * k;
    if (depth > 0) w2 *= tanh(k * depth);
    return sqrt(w2);
}

static double domega_dk(double k, double depth)
{
    double w = omega_of(k, depth);
    double a = GRAVITY + 3.0 * SURFACE_TENSION * k * k;
    if (depth <= 0) return a / (2.0 * w);
    double t = tanh(k * depth);
    double b = (GRAVITY * k + SURFACE_TENSION * k * k * k) * depth * (1.0 - t * t);
    return (a * t + b) / (2.0 * w);
}

/* The wind's unit vector, (cos a, sin a). */
struct wind_dir { double c, s; };

static struct wind_dir wind_dir_of(const ct_surface_params *p)
{
    double a = p->direction_deg * (CT_PI / 180.0);
    return (struct wind_dir){cos(a), sin(a)};
}

/* Spectrum values of count wavenumbers k > 0 [rad/m] into out, before
 * normalization (the directional factor and the cutoff come after); a
 * spectrum with its own spreading also gives Delta(k) into spread (the
 * directional factor is then 1 + Delta cos 2 phi, else cos^2 phi). */
typedef void (*spectrum_row_fn)(const double *k, size_t count, const ct_surface_params *p, double *out,
                                double *spread);

CT_INLINE double phillips(double k, double lw)
{
    double kl = k * lw;
    return exp_nonpositive(-1.0 / (kl * kl)) / (k * k * k * k);
}

CT_HOT static void phillips_row(const double *k, size_t count, const ct_surface_params *p, double *out,
                                double *spread)
{
    (void)spread;
    double lw = p->wind * p->wind / GRAVITY;
    for (size_t c = 0; c < count; c++) out[c] = phillips(k[c], lw);
}

static double jonswap(double k, const ct_surface_params *p)
{
    double w = omega_of(k, p->water_depth);
    double wp = 0.855 * GRAVITY / p->wind;   /* Pierson-Moskowitz peak */
    double s = w <= wp ? 0.07 : 0.09;
    double r = exp(-(w - wp) * (w - wp) / (2.0 * s * s * wp * wp));
    double sw = GRAVITY * GRAVITY / pow(w, 5.0) *
                exp(-1.25 * pow(wp / w, 4.0)) * pow(JONSWAP_GAMMA, r);
    return sw * domega_dk(k, p->water_depth) / k;  /* S(w) dw/dk / k */
}

static void jonswap_row(const double *k, size_t count, const ct_surface_params *p, double *out, double *spread)
{
    (void)spread;
    for (size_t c = 0; c < count; c++) out[c] = jonswap(k[c], p);
}

/* Elfouhaily et al. 1997 (surface.h): the long waves' curvature B_l =
 * alpha_p / 2 (c_p / c) F_p (eqs. 32-39: the Pierson-Moskowitz shape
 * L_PM, the JONSWAP overshoot J_p, alpha_p = 0.006 Omega^0.55) and the
 * short waves' B_h = alpha_m / 2 (c_m / c) F_m (eqs. 40-44: alpha_m from
 * u* / c_m, F_m = L_PM J_p exp(-(k / k_m - 1)^2 / 4)), c(k) = sqrt(g / k
 * (1 + (k / k_m)^2)); the spreading Delta(k) = tanh(ln 2 / 4 + 4 (c /
 * c_p)^2.5 + 0.13 u* / c_m (c_m / c)^2.5) (eq. 57). */
#define ELF_KM 370.0      /* [rad/m], the gravity-capillary minimum of the phase speed */
#define ELF_CM 0.23       /* [m/s], c there */
#define KARMAN 0.4

struct elfouhaily {
    double omega, kp, cp, ustar, alpha_p, alpha_m, gamma, sigma, am;
};

static double elf_phase_speed(double k) { return sqrt(GRAVITY / k * (1 + (k / ELF_KM) * (k / ELF_KM))); }

static struct elfouhaily elf_make(double wind, double omega)
{
    struct elfouhaily e = {.omega = omega > 0 ? omega : 0.84};
    e.kp = GRAVITY / (wind * wind) * e.omega * e.omega;
    e.cp = elf_phase_speed(e.kp);
    double z0 = 3.7e-5 * wind * wind / GRAVITY * pow(wind / e.cp, 0.9);
    e.ustar = KARMAN * wind / log(10 / z0);
    e.alpha_p = 0.006 * pow(e.omega, 0.55);
    e.alpha_m = 0.01 * (e.ustar < ELF_CM ? 1 + log(e.ustar / ELF_CM) : 1 + 3 * log(e.ustar / ELF_CM));
    e.alpha_m = fmax(0, e.alpha_m);  /* eq. 44 turns negative below u* = c_m / e (U10 ~2.8 m/s): no short waves */
    e.gamma = e.omega <= 1 ? 1.7 : 1.7 + 6 * log10(e.omega);
    e.sigma = 0.08 * (1 + 4 / (e.omega * e.omega * e.omega));
    e.am = 0.13 * e.ustar / ELF_CM;
    return e;
}

static double elf_curvature(const struct elfouhaily *e, double k)
{
    double c = elf_phase_speed(k), r = sqrt(k / e->kp);
    double lpm = exp(-1.25 * (e->kp / k) * (e->kp / k));
    double jp = pow(e->gamma, exp(-(r - 1) * (r - 1) / (2 * e->sigma * e->sigma)));
    double fp = lpm * jp * exp(-e->omega / sqrt(10.0) * (r - 1));
    double fm = lpm * jp * exp(-0.25 * (k / ELF_KM - 1) * (k / ELF_KM - 1));
    return 0.5 * e->alpha_p * (e->cp / c) * fp + 0.5 * e->alpha_m * (ELF_CM / c) * fm;
}

static double elf_spreading(const struct elfouhaily *e, double k)
{
    double c = elf_phase_speed(k);
    return tanh(log(2.0) / 4 + 4 * pow(c / e->cp, 2.5) + e->am * pow(ELF_CM / c, 2.5));
}

double ct_surface_inverse_wave_age(const ct_surface_params *p)
{
    if (p->fetch > 0) return ct_elfouhaily_inverse_wave_age(p->wind, p->fetch);
    return p->inverse_wave_age > 0 ? p->inverse_wave_age : 0.84;
}

/* Absolute: a mode's power P = F(k) dk^2 / 2 (the field's variance is the
 * sum of 2 P over the modes), F = B(k) / k^4 / (2 pi) before the spread. */
static void elfouhaily_row(const double *k, size_t count, const ct_surface_params *p, double *out, double *spread)
{
    struct elfouhaily e = elf_make(p->wind, ct_surface_inverse_wave_age(p));
    double dk = CT_TWO_PI / p->tile, cell = dk * dk / 2 / CT_TWO_PI;
    for (size_t c = 0; c < count; c++) {
        double k2 = k[c] * k[c];
        out[c] = elf_curvature(&e, k[c]) / (k2 * k2) * cell;
        spread[c] = elf_spreading(&e, k[c]);
    }
}

double ct_elfouhaily_curvature(double wind, double inverse_wave_age, double k)
{
    struct elfouhaily e = elf_make(wind, inverse_wave_age);
    return elf_curvature(&e, k);
}

double ct_elfouhaily_spreading(double wind, double inverse_wave_age, double k)
{
    struct elfouhaily e = elf_make(wind, inverse_wave_age);
    return elf_spreading(&e, k);
}

double ct_elfouhaily_friction_velocity(double wind, double inverse_wave_age)
{
    return elf_make(wind, inverse_wave_age).ustar;
}

double ct_elfouhaily_inverse_wave_age(double wind, double fetch)
{
    double x = GRAVITY * fetch / (wind * wind);
    return 0.84 * pow(tanh(pow(x / 2.2e4, 0.4)), -0.75);
}

double ct_elfouhaily_slope_variance(double wind, double inverse_wave_age, double k_max)
{
    struct elfouhaily e = elf_make(wind, inverse_wave_age);
    double lo = log(e.kp / 100), hi = log(k_max), sum = 0;
    const int steps = 20000;
    double h = (hi - lo) / steps;
    for (int i = 0; i < steps; i++) sum += elf_curvature(&e, exp(lo + (i + 0.5) * h)) * h;  /* B / k dk = B dln k */
    return sum;
}

struct spectrum {
    spectrum_row_fn row;
    int spreads;    /* gives Delta(k): its own spreading */
    int absolute;   /* its amplitudes are physical: normalizing is optional */
};

static const struct spectrum spectra[] = {
    [CT_SPECTRUM_PHILLIPS] = {phillips_row, 0, 0},
    [CT_SPECTRUM_JONSWAP] = {jonswap_row, 0, 0},
    [CT_SPECTRUM_ELFOUHAILY] = {elfouhaily_row, 1, 1},
};

static long signed_index(size_t i, size_t n) { return i <= n / 2 ? (long)i : (long)i - (long)n; }

/* Frequencies of count modes of wavenumbers k: w [rad/s], or for a loop
 * their harmonics q (w' = q 2 pi / T). Deep water has no tanh, and its
 * loop vectorizes. */
CT_INLINE void rates_row(const double *k, size_t count, const ct_surface_params *p, double *out)
{
    if (p->water_depth > 0)
        for (size_t c = 0; c < count; c++) out[c] = p->speed * omega_of(k[c], p->water_depth);
    else
        for (size_t c = 0; c < count; c++) out[c] = p->speed * sqrt(GRAVITY * k[c] + SURFACE_TENSION * k[c] * k[c] * k[c]);
    if (p->loop > 0)
        for (size_t c = 0; c < count; c++) out[c] = floor(out[c] * p->loop / CT_TWO_PI);
}

struct fill { ct_surface *s; struct wind_dir wind; uint64_t key0; };

#define FILL_CHUNK 256  /* modes of a row at once: the row's scratch on the stack */

/* Modes i0 .. i0 + count - 1 of row j (signed l): amplitudes h0(k) and
 * conj(h0(-k)) (amplitude sqrt(P/2) times a seeded normal pair each) and
 * rates. The power is the spectrum times the directional factor
 * |khat . what|^2 (waves along the wind, both ways) times the cutoff's
 * e^{-k^2 c^2}: the same for -k, as every factor is even in k. */
CT_INLINE void fill_modes(const struct fill *f, size_t j, long l, size_t i0, size_t count)
{
    ct_surface *s = f->s;
    const ct_surface_params *p = &s->p;
    size_t b0 = j * (s->n / 2 + 1) + i0;
    double dk = CT_TWO_PI / p->tile, c2 = p->cutoff * p->cutoff, k[FILL_CHUNK], power[FILL_CHUNK], spread[FILL_CHUNK];
    const struct spectrum *sp = &spectra[p->spectrum];
    /* int indices: vectors convert int32 to double, int64 only with AVX-512 */
    int first = (int)i0, last = (int)(i0 + count), li = (int)l;
    double lf = (double)li, wc = f->wind.c, ws = f->wind.s;
    for (int m = first; m < last; m++) {
        double mf = (double)m;
        k[m - first] = dk * sqrt(mf * mf + lf * lf);  /* m^2 + l^2 exact */
    }
    sp->row(k, count, p, power, spread);
    rates_row(k, count, p, s->rate + b0);
    for (int m = first; m < last; m++) {
        size_t c = (size_t)(m - first);
        double dir = (dk * (double)m * wc + dk * lf * ws) / k[c];
        double angular = sp->spreads ? 1 + spread[c] * (2 * dir * dir - 1) : dir * dir;  /* cos 2 phi = 2 cos^2 - 1 */
        double a = sqrt(power[c] * angular * exp_nonpositive(-k[c] * k[c] * c2) / 2.0), g1, g2, g3, g4;
        mode_gaussians(f->key0, m, li, &g1, &g2);
        mode_gaussians(f->key0, -m, -li, &g3, &g4);
        double *pos = s->h0_pos[b0 + c], *neg = s->h0_neg[b0 + c];
        pos[0] = a * g1;
        pos[1] = a * g2;
        neg[0] = a * g3;    /* conj(h0(-k)) */
        neg[1] = -(a * g4);
    }
}

/* The modes that stay zero, so that the field is a real trigonometric
 * polynomial: the mean, and (N even) the Nyquist row and column. */
static void zero_mode(ct_surface *s, size_t b)
{
    s->h0_pos[b][0] = s->h0_pos[b][1] = 0;
    s->h0_neg[b][0] = s->h0_neg[b][1] = 0;
    s->rate[b] = 0;
}

/* Rows [j0, j1) of the half spectrum. */
CT_HOT static void fill_rows(void *ctx, size_t j0, size_t j1)
{
    struct fill *f = ctx;
    ct_surface *s = f->s;
    size_t n = s->n, nh = n / 2 + 1;
    for (size_t j = j0; j < j1; j++) {
        long l = signed_index(j, n);
        for (size_t i0 = 0; i0 < nh; i0 += FILL_CHUNK)
            fill_modes(f, j, l, i0, nh - i0 < FILL_CHUNK ? nh - i0 : FILL_CHUNK);
        if (n % 2 == 0 && (size_t)labs(l) == n / 2)
            for (size_t i = 0; i < nh; i++) zero_mode(s, j * nh + i);
        if (n % 2 == 0) zero_mode(s, j * nh + n / 2);
        if (l == 0) zero_mode(s, j * nh);
    }
}

static void ocean_fill(ct_surface *s)
{
    struct fill f = {s, wind_dir_of(&s->p), splitmix64(s->p.seed)};
    ct_parallel_for(s->p.threads, s->n, fill_rows, &f);
}

/* The rings of the lowest modes, by m^2 + l^2, whose variance is kept for
 * the shortest loop (modes slower than a loop freeze: the lowest first). */
#define LOW_RINGS 8192  /* m^2 + l^2 below: |index| up to 90 */

/* The shortest loop that freezes at most CT_FROZEN_WARN of var_h: every
 * mode of a ring at or past the first ring where the variance of the
 * rings below passes it must turn at least once a loop. */
static double shortest_loop(const ct_surface *s, const double *ring, double var_h)
{
    double below = 0, dk = CT_TWO_PI / s->p.tile, rate[1];
    size_t r = 1;
    for (; r < LOW_RINGS && below + ring[r] <= CT_FROZEN_WARN * var_h; r++) below += ring[r];
    ct_surface_params p = s->p;
    p.loop = 0;  /* the mode's own rate, unquantized */
    double k = dk * sqrt((double)r);
    rates_row(&k, 1, &p, rate);
    return rate[0] > 0 ? CT_TWO_PI / rate[0] : 0;
}

/* Time-averaged variance of heights and slopes (a frozen mode keeps its
 * cross term); scales h0 so the requested rms holds. */
static ct_status ocean_normalize(ct_surface *s)
{
    size_t n = s->n, nh = n / 2 + 1;
    double dk = CT_TWO_PI / s->p.tile;
    double var_h = 0, var_s = 0, frozen = 0, var_tile = 0;
    double *ring = calloc(LOW_RINGS, sizeof *ring);
    if (!ring) CT_FAIL(CT_ENOMEM, "surface: out of memory");
    size_t modes = 0, frozen_modes = 0;
    for (size_t j = 0; j < n; j++) {
        long l = signed_index(j, n);
        for (size_t i = 0; i < nh; i++) {
            size_t b = j * nh + i;
            const double *a = s->h0_pos[b], *c = s->h0_neg[b];
            double e = a[0] * a[0] + a[1] * a[1] + c[0] * c[0] + c[1] * c[1], moving = e;
            if (e == 0) continue;
            int is_frozen = s->rate[b] == 0;
            if (is_frozen) {
                double re = a[0] + c[0], im = a[1] + c[1];
                e = re * re + im * im;
            }
            /* bins with 0 < i < n/2 stand for their mirror image too */
            double weight = (i == 0 || (n % 2 == 0 && i == n / 2)) ? 1.0 : 2.0;
            double k2 = dk * dk * ((double)i * i + (double)l * l);
            var_h += weight * e;
            var_s += weight * e * k2;
            size_t index2 = (size_t)i * i + (size_t)(l * l);
            if (index2 <= 4) var_tile += weight * e * k2 * k2;  /* wavelengths down to L / 2 */
            if (index2 < LOW_RINGS) ring[index2] += weight * moving;  /* as if no loop froze it */
            frozen += is_frozen ? weight * e : 0;
            modes += (size_t)weight;
            frozen_modes += is_frozen ? (size_t)weight : 0;
        }
    }
    if (var_h <= 0) free(ring);
    if (var_h <= 0)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WIND, "ocean spectrum is empty on this tile (wind %g m/s, "
                "cutoff %g m): raise the wind or the tile, or lower the cutoff",
                s->p.wind, s->p.cutoff);
    double scale = s->p.rms_height > 0 ? s->p.rms_height / sqrt(var_h)
                 : s->p.rms_slope > 0 ? s->p.rms_slope / sqrt(var_s) : 1;  /* neither: absolute */
    size_t bins = n * nh;
    for (size_t b = 0; b < bins; b++)
        for (int c = 0; c < 2; c++) {
            s->h0_pos[b][c] *= scale;
            s->h0_neg[b][c] *= scale;
        }
    s->stats.rms_height = sqrt(var_h) * scale;
    s->stats.rms_slope = sqrt(var_s) * scale;
    s->stats.modes = modes;
    s->stats.frozen_modes = frozen_modes;
    s->stats.frozen_share = frozen / var_h;
    s->stats.tile_curvature = sqrt(var_tile) * scale;
    s->stats.shortest_loop = shortest_loop(s, ring, var_h);
    free(ring);
    return CT_OK;
}

/* The half spectrum in doubles, rounded to 64 bytes: the stride of the
 * ocean's block and of a caller's work (the half spectrum, then the c2r
 * output, each from a 64-byte boundary: the alignment of the plan's own
 * arrays, from ct_alloc_big). */
static size_t work_half_doubles(const ct_surface *s) { return (2 * s->n * (s->n / 2 + 1) + 7) / 8 * 8; }

static ct_status ocean_create(ct_surface *s)
{
    const ct_surface_params *p = &s->p;
    if (!(p->wind > 0) || !isfinite(p->wind))
        CT_FAIL(CT_EINVAL, "wind speed %g m/s: must be > 0", p->wind);
    if ((unsigned)p->spectrum >= sizeof spectra / sizeof spectra[0])
        CT_FAIL(CT_EINVAL, "unknown spectrum %d", (int)p->spectrum);
    int absolute = spectra[p->spectrum].absolute;
    if (p->rms_height > 0 && p->rms_slope > 0)
        CT_FAIL(CT_EINVAL, "ocean: give one of rms height and rms slope, not both");
    if (!absolute && !(p->rms_height > 0) && !(p->rms_slope > 0))
        CT_FAIL(CT_EINVAL, "ocean: give one of rms height and rms slope (> 0): the %s spectrum has no amplitude of "
                "its own", ct_name(CT_NAMES_SPECTRUM, p->spectrum));
    if (absolute && !(p->inverse_wave_age == 0 || (p->inverse_wave_age >= 0.84 && p->inverse_wave_age <= 5)))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WAVE_AGE, "inverse wave age %g: accepted 0.84 (fully developed) .. 5",
                      p->inverse_wave_age);
    if (absolute && (!(p->fetch >= 0) || !isfinite(p->fetch)))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WAVE_AGE, "fetch %g m: accepted > 0 (0: none)", p->fetch);
    if (absolute && p->fetch > 0 && p->inverse_wave_age > 0)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WAVE_AGE, "give the inverse wave age or the fetch, not both");
    if (absolute && p->fetch > 0 && p->wind > 0 && ct_elfouhaily_inverse_wave_age(p->wind, p->fetch) > 5)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_WAVE_AGE, "fetch %g m under a %g m/s wind is a sea younger than the "
                      "spectrum holds (inverse wave age %.3g): accepted fetches give 0.84 .. 5", p->fetch, p->wind,
                      ct_elfouhaily_inverse_wave_age(p->wind, p->fetch));
    if (!(p->cutoff >= 0) || !isfinite(p->cutoff))
        CT_FAIL(CT_EINVAL, "cutoff %g m: must be >= 0", p->cutoff);
    if (!(p->water_depth >= 0))
        CT_FAIL(CT_EINVAL, "water depth %g m: must be >= 0 (0 = deep)", p->water_depth);
    if (!(p->loop >= 0) || !isfinite(p->loop))
        CT_FAIL(CT_EINVAL, "loop period %g s: must be >= 0 (0 = no loop)", p->loop);
    if (!(p->speed > 0) || !isfinite(p->speed))
        CT_FAIL(CT_EINVAL, "speed %g: must be > 0 (1 = real time)", p->speed);
    size_t n = s->n, bins = n * (n / 2 + 1);
    /* one block: its arrays' tails share huge pages (buffers.c: small
     * pages are dear here; the 1 MiB of rates alone were 256 faults) */
    size_t half = work_half_doubles(s) * sizeof(double), rates = (bins + 7) / 8 * 8 * sizeof(double);
    if (!(s->block = ct_alloc_big(3 * half + rates + n * n * sizeof *s->out)))
        CT_FAIL(CT_ENOMEM, "ocean surface %zu x %zu: out of memory", n, n);
    s->h0_pos = (fftw_complex *)s->block;
    s->h0_neg = (fftw_complex *)(s->block + half);
    s->spec = (fftw_complex *)(s->block + 2 * half);
    s->rate = (double *)(s->block + 3 * half);
    s->out = (double *)(s->block + 3 * half + rates);
    s->plan = fftw_plan_dft_c2r_2d((int)n, (int)n, s->spec, s->out, FFTW_ESTIMATE);
    if (!s->plan) CT_FAIL(CT_EFFTW, "ocean surface: FFTW c2r plan %zu x %zu failed", n, n);
    ocean_fill(s);
    return ocean_normalize(s);
}

struct advance { const ct_surface *s; double u; fftw_complex *spec; };

/* Cycles per unit rate at t: t/T for loop harmonics, t/(2 pi) for w [rad/s]. */
static double cycles_per_rate(const ct_surface *s, double t)
{
    return s->p.loop > 0 ? t / s->p.loop : t / CT_TWO_PI;
}

/* Bins [b0, b1) of the spectrum at time u (cycles per unit rate). */
static void advance_bins(void *ctx, size_t b0, size_t b1)
{
    const struct advance *a = ctx;
    const ct_surface *s = a->s;
    fftw_complex *spec = a->spec;
    if (a->u == 0) {  /* e^{i 0} = 1: a still's heights, without 2 N^2/2 sin and cos */
        for (size_t b = b0; b < b1; b++) {
            spec[b][0] = s->h0_pos[b][0] + s->h0_neg[b][0];
            spec[b][1] = s->h0_pos[b][1] + s->h0_neg[b][1];
        }
        return;
    }
    for (size_t b = b0; b < b1; b++) {
        double cyc = ct_frac_cycles(s->rate[b] * a->u);
        double c = cos(CT_TWO_PI * cyc), sn = sin(CT_TWO_PI * cyc);
        const double *p = s->h0_pos[b], *m = s->h0_neg[b];
        /* p e^{i theta} + m e^{-i theta} */
        spec[b][0] = (p[0] + m[0]) * c - (p[1] - m[1]) * sn;
        spec[b][1] = (p[1] + m[1]) * c + (p[0] - m[0]) * sn;
    }
}

/* ------------------------------------------------- static height fields */

static ct_status sine_fill(const ct_surface_params *p, size_t n, double *h)
{
    if (!(p->sine_period > 0) || !isfinite(p->sine_period))
        CT_FAIL(CT_EINVAL, "sine period %g m: must be > 0", p->sine_period);
    double periods = p->tile / p->sine_period, m = round(periods);
    if (m < 1 || fabs(periods - m) > 1e-9 * periods)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_SINE_PERIOD, "sine period %g m does not divide the %g m tile: "
                "use tile/M for a whole number M (e.g. %g)", p->sine_period,
                p->tile, p->tile / (m < 1 ? 1 : m));
    if (2 * m >= (double)n)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_SINE_PERIOD, "sine period %g m is below 2 samples at N = %zu: "
                "use a period >= %g m or a larger N", p->sine_period, n,
                2.0 * p->tile / (double)n);
    if (p->sine_dims != 1 && p->sine_dims != 2)
        CT_FAIL(CT_EINVAL, "sine dimensions %d: accepted 1 or 2", p->sine_dims);
    /* phase in whole cycles keeps the tile exactly periodic */
    long mm = (long)m;
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double cx = cos(CT_TWO_PI * (double)((mm * (long)i) % (long)n) / (double)n);
            double cy = cos(CT_TWO_PI * (double)((mm * (long)j) % (long)n) / (double)n);
            h[j * n + i] = p->amplitude * (p->sine_dims == 2 ? cx + cy : cx);
        }
    return CT_OK;
}

static ct_status bump_fill(const ct_surface_params *p, size_t n, double *h)
{
    if (!(p->radius > 0) || !isfinite(p->radius))
        CT_FAIL(CT_EINVAL, "bump radius %g m: must be > 0", p->radius);
    double L = p->tile, dx = L / (double)n, c = L / 2;
    int images = (int)ceil(8.0 * p->radius / L);   /* periodic images */
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            double sum = 0;
            for (int b = -images; b <= images; b++)
                for (int a = -images; a <= images; a++) {
                    double x = (double)i * dx - c + a * L, y = (double)j * dx - c + b * L;
                    sum += exp(-(x * x + y * y) / (2 * p->radius * p->radius));
                }
            h[j * n + i] = p->amplitude * sum;
        }
    return CT_OK;
}

static ct_status step_fill(const ct_surface_params *p, size_t n, double *h)
{
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < n; i++) {
            int up = 4 * i >= n && 4 * i < 3 * n;
            h[j * n + i] = (up ? 0.5 : -0.5) * p->amplitude;
        }
    return CT_OK;
}

static ct_status heightmap_fill(const ct_surface_params *p, size_t n, double *h)
{
    if (!p->heights) CT_FAIL(CT_EINVAL, "heightmap surface without heights");
    for (size_t i = 0; i < n * n; i++)
        if (!isfinite(p->heights[i]))
            CT_FAIL(CT_EFORMAT, "heightmap value %zu (x %zu, y %zu) is not finite",
                    i, i % n, i / n);
    memcpy(h, p->heights, n * n * sizeof *h);
    return CT_OK;
}

typedef ct_status (*fill_fn)(const ct_surface_params *p, size_t n, double *h);
static const fill_fn static_fills[] = {
    [CT_SURFACE_SINE] = sine_fill,
    [CT_SURFACE_BUMP] = bump_fill,
    [CT_SURFACE_STEP] = step_fill,
    [CT_SURFACE_HEIGHTMAP] = heightmap_fill,
};

/* rms height and slope of a static field (slope: spectral derivative). */
static ct_status static_stats(ct_surface *s)
{
    size_t nn = s->n * s->n;
    double mean = 0, var = 0;
    for (size_t i = 0; i < nn; i++) mean += s->static_h[i];
    mean /= (double)nn;
    for (size_t i = 0; i < nn; i++) var += (s->static_h[i] - mean) * (s->static_h[i] - mean);
    s->stats.rms_height = sqrt(var / (double)nn);
    return ct_slope_stats(s->static_h, s->n, s->p.tile, NULL, &s->stats.max_slope, &s->stats.rms_slope, NULL);
}

static ct_status static_create(ct_surface *s)
{
    s->static_h = ct_alloc_big(s->n * s->n * sizeof *s->static_h);
    if (!s->static_h) CT_FAIL(CT_ENOMEM, "surface %zu x %zu: out of memory", s->n, s->n);
    CT_TRY(static_fills[s->p.kind](&s->p, s->n, s->static_h));
    return static_stats(s);
}

/* ------------------------------------------------------------ interface */

ct_status ct_surface_create(const ct_surface_params *params, ct_surface **out)
{
    *out = NULL;
    if (params->n < 4 || params->n > CT_MAX_N)
        CT_FAIL(params->n > CT_MAX_N ? CT_ELIMIT : CT_EINVAL,
                "grid size %zu: accepted 4 .. %d", params->n, CT_MAX_N);
    if (!(params->tile > 0) || !isfinite(params->tile))
        CT_FAIL(CT_EINVAL, "tile %g m: must be > 0", params->tile);
    if (!isfinite(params->amplitude))
        CT_FAIL(CT_EINVAL, "amplitude %g m: must be finite", params->amplitude);
    if ((unsigned)params->kind > CT_SURFACE_HEIGHTMAP)
        CT_FAIL(CT_EINVAL, "unknown surface kind %d", (int)params->kind);
    ct_surface *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "surface: out of memory");
    s->p = *params;
    s->n = params->n;
    ct_status st = params->kind == CT_SURFACE_OCEAN ? ocean_create(s) : static_create(s);
    s->p.heights = NULL;  /* copied; the caller's array is not kept */
    if (st != CT_OK) {
        ct_surface_destroy(s);
        return st;
    }
    *out = s;
    return CT_OK;
}

void ct_surface_destroy(ct_surface *s)
{
    if (!s) return;
    if (s->plan) fftw_destroy_plan(s->plan);
    ct_free_big(s->block);
    ct_free_big(s->static_h);
    free(s);
}

size_t ct_surface_size(const ct_surface *s) { return s->n; }
double ct_surface_tile(const ct_surface *s) { return s->p.tile; }

/* The heights at t into h: the spectrum advanced into spec (by threads),
 * transformed into out (the plan's arrays or the caller's, aligned alike). */
static ct_status heights_into(const ct_surface *s, double t, fftw_complex *spec, double *out, int threads, double *h)
{
    if (!isfinite(t)) CT_FAIL(CT_EINVAL, "time %g s: must be finite", t);
    if (s->static_h) {
        memcpy(h, s->static_h, s->n * s->n * sizeof *h);
        return CT_OK;
    }
    struct advance a = {s, cycles_per_rate(s, t), spec};
    ct_parallel_for(threads, s->n * (s->n / 2 + 1), advance_bins, &a);
    fftw_execute_dft_c2r(s->plan, spec, out);
    memcpy(h, out, s->n * s->n * sizeof *h);
    return CT_OK;
}

ct_status ct_surface_heights(ct_surface *s, double t, double *h)
{
    return heights_into(s, t, s->spec, s->out, s->p.threads, h);
}

void ct_surface_get_stats(const ct_surface *s, ct_surface_stats *stats) { *stats = s->stats; }


size_t ct_surface_work_bytes(const ct_surface *s) { return (work_half_doubles(s) + s->n * s->n) * sizeof(double); }

ct_status ct_surface_heights_with(const ct_surface *s, double t, void *work, double *h)
{
    /* the caller's thread only: it runs several of these at once */
    return heights_into(s, t, work, (double *)work + work_half_doubles(s), 1, h);
}

const void *ct_surface_spectrum_with(const ct_surface *s, double t, void *work)
{
    if (s->static_h || !isfinite(t)) return NULL;
    struct advance a = {s, cycles_per_rate(s, t), work};
    advance_bins(&a, 0, s->n * (s->n / 2 + 1));
    return work;
}

void ct_surface_transform_with(const ct_surface *s, void *work, double *h)
{
    fftw_execute_dft_c2r(s->plan, work, h);
}
