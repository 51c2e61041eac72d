/*
 * sun.c -- the sun's disk. Sunlight is incoherent across the disk, so the
 * intensity at depth z is the average of the plane-wave results over the
 * incidence directions; a small tilt only shifts the pattern by z tan(theta)
 * (paraxial tilt invariance), so the average is the slice convolved with a
 * uniform disk of radius r = z tan(theta_w), theta_w = asin(sin(theta)/n)
 * the disk's angular radius in water (physics.md section 7). On the
 * periodic grid that is a multiplication of the slice's spectrum by the
 * disk's transform 2 J1(q r) / (q r), tabulated per depth on a fine radial
 * grid and interpolated linearly. The mean (q = 0) is kept.
 */
#include "internal.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define RADIAL_STEPS 8  /* table points per wave-number step 2 pi / L */

struct ct_sun {
    size_t n, table_len;
    double dk, tan_w;
    double *real, *table;
    fftw_complex *spec;
    fftw_plan fwd, inv;
};

ct_status ct_sun_create(size_t n, double tile, double ior, double radius_deg, ct_plan_effort effort, ct_sun **out)
{
    static const unsigned efforts[] = {FFTW_ESTIMATE, FFTW_MEASURE, FFTW_PATIENT};
    *out = NULL;
    if (n < 2 || n > CT_MAX_N) CT_FAIL(n > CT_MAX_N ? CT_ELIMIT : CT_EINVAL, "sun: N = %zu: accepted 2 .. %d", n, CT_MAX_N);
    if (!(radius_deg > 0) || !(radius_deg < 45))
        CT_FAIL(CT_EINVAL, "--sun %g degrees: accepted 0 (a point source) to 45", radius_deg);
    ct_sun *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "sun: out of memory");
    s->n = n;
    s->dk = CT_TWO_PI / tile;
    s->tan_w = tan(asin(sin(radius_deg * CT_PI / 180.0) / ior));
    s->table_len = (size_t)(RADIAL_STEPS * (double)n) + 4;  /* q up to sqrt(2) N/2 steps */
    s->real = fftw_alloc_real(n * n);
    s->spec = fftw_alloc_complex(n * (n / 2 + 1));
    s->table = malloc(s->table_len * sizeof *s->table);
    ct_status st = (s->real && s->spec && s->table) ? CT_OK : ct_fail(CT_ENOMEM, "sun: out of memory");
    if (st == CT_OK) {
        s->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, s->real, s->spec, efforts[effort]);
        s->inv = fftw_plan_dft_c2r_2d((int)n, (int)n, s->spec, s->real, efforts[effort]);
        if (!s->fwd || !s->inv) st = ct_fail(CT_EFFTW, "sun: FFTW could not plan %zu x %zu", n, n);
    }
    if (st != CT_OK) {
        ct_sun_destroy(s);
        return st;
    }
    return *out = s, CT_OK;
}

void ct_sun_destroy(ct_sun *s)
{
    if (!s) return;
    if (s->fwd) fftw_destroy_plan(s->fwd);
    if (s->inv) fftw_destroy_plan(s->inv);
    fftw_free(s->real), fftw_free(s->spec);
    free(s->table);
    free(s);
}

/* 2 J1(x) / x, continuous at 0. */
static double airy(double x) { return fabs(x) < 1e-8 ? 1.0 - x * x / 8 : 2.0 * j1(x) / x; }

void ct_sun_apply(ct_sun *s, double z, ct_precision prec, void *slice)
{
    size_t n = s->n, nh = n / 2 + 1, nn = n * n;
    double r = fabs(z) * s->tan_w;
    if (r * s->dk * (double)n < 1e-3) return;  /* far below a pixel: nothing to blur */
    double dq = s->dk / RADIAL_STEPS;
    for (size_t t = 0; t < s->table_len; t++) s->table[t] = airy((double)t * dq * r);
    for (size_t i = 0; i < nn; i++)
        s->real[i] = prec == CT_DOUBLE ? ((double *)slice)[i] : ((float *)slice)[i];
    fftw_execute(s->fwd);
    double scale = 1.0 / (double)nn;
    for (size_t j = 0; j < n; j++) {
        double l = (double)(j <= n / 2 ? j : n - j);
        for (size_t i = 0; i < nh; i++) {
            double u = sqrt((double)i * (double)i + l * l) * RADIAL_STEPS, f = floor(u);
            size_t t = (size_t)f;
            double w = u - f, d = (t + 1 < s->table_len ? s->table[t] * (1 - w) + s->table[t + 1] * w : 0) * scale;
            s->spec[j * nh + i][0] *= d;
            s->spec[j * nh + i][1] *= d;
        }
    }
    fftw_execute(s->inv);
    for (size_t i = 0; i < nn; i++) {
        if (prec == CT_DOUBLE) ((double *)slice)[i] = s->real[i];
        else ((float *)slice)[i] = (float)s->real[i];
    }
}
