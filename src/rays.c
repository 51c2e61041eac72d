/*
 * rays.c -- geometric optics: a vertical beam refracted exactly (Snell, any
 * slope) by the height field, traced in straight lines to each depth and
 * splatted into the periodic grid (physics.md section 5):
 *   alpha = atan|grad h|, delta = alpha - asin(sin(alpha) / n),
 *   X = x0 + (z + h(x0)) tan(delta) grad h / |grad h|.
 * Rays start on an S x S supersampled grid per pixel, on the surface's
 * trigonometric interpolant (the spectrum zero-padded to S N, so heights and
 * slopes between samples are exact for a band-limited surface). Each ray
 * carries 1/S^2 of a pixel's flux, split bilinearly over the four nearest
 * samples: energy is conserved exactly, so the mean intensity is 1.
 * Reflection losses at the surface are not modelled.
 */
#include "internal.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct ct_rays {
    size_t n, s, m;    /* N, supersampling, M = S N rays per side */
    double tile, ior;
    double *x, *y;     /* origins [pixels of the N grid] */
    double *h;         /* heights [m] */
    double *sx, *sy;   /* lateral shift per meter travelled [pixels / m] */
};

ct_status ct_rays_create(size_t n, size_t s, double tile, double ior, ct_rays **out)
{
    *out = NULL;
    if (s < 1 || s > CT_MAX_RAYS) CT_FAIL(CT_EINVAL, "--rays %zu: accepted 1 .. %d rays per pixel side", s, CT_MAX_RAYS);
    if (n < 2 || n > CT_MAX_N) CT_FAIL(n > CT_MAX_N ? CT_ELIMIT : CT_EINVAL, "rays: N = %zu: accepted 2 .. %d", n, CT_MAX_N);
    size_t m = n * s, count = ct_mul_size(m, m);
    if (!count || count > ((size_t)1 << 31)) CT_FAIL(CT_ELIMIT, "rays: %zu x %zu rays is too many", m, m);
    ct_rays *r = calloc(1, sizeof *r);
    if (!r) CT_FAIL(CT_ENOMEM, "rays: out of memory");
    r->n = n, r->s = s, r->m = m, r->tile = tile, r->ior = ior;
    r->x = malloc(count * sizeof *r->x), r->y = malloc(count * sizeof *r->y), r->h = malloc(count * sizeof *r->h);
    r->sx = malloc(count * sizeof *r->sx), r->sy = malloc(count * sizeof *r->sy);
    if (!r->x || !r->y || !r->h || !r->sx || !r->sy) {
        ct_rays_destroy(r);
        CT_FAIL(CT_ENOMEM, "rays: out of memory for %zu x %zu rays", m, m);
    }
    return *out = r, CT_OK;
}

void ct_rays_destroy(ct_rays *r)
{
    if (!r) return;
    free(r->x), free(r->y), free(r->h), free(r->sx), free(r->sy);
    free(r);
}

/* h, dh/dx, dh/dy on the M x M grid from the N x N samples: the spectrum
 * zero-padded (the Nyquist modes of an even N dropped), times i k for the
 * derivatives. */
static ct_status upsample(const ct_rays *r, const double *h, double *out[3])
{
    size_t n = r->n, m = r->m, nh = n / 2 + 1, mh = m / 2 + 1;
    double *in = fftw_alloc_real(n * n), *res = fftw_alloc_real(m * m);
    fftw_complex *spec = fftw_alloc_complex(n * nh), *big = fftw_alloc_complex(m * mh);
    ct_status st = (in && res && spec && big) ? CT_OK : ct_fail(CT_ENOMEM, "rays: out of memory");
    fftw_plan fwd = st == CT_OK ? fftw_plan_dft_r2c_2d((int)n, (int)n, in, spec, FFTW_ESTIMATE) : NULL;
    fftw_plan inv = st == CT_OK ? fftw_plan_dft_c2r_2d((int)m, (int)m, big, res, FFTW_ESTIMATE) : NULL;
    if (st == CT_OK && (!fwd || !inv)) st = ct_fail(CT_EFFTW, "rays: FFTW could not plan %zu -> %zu", n, m);
    if (st == CT_OK) {
        memcpy(in, h, n * n * sizeof *in);
        fftw_execute(fwd);
        long keep = (long)((n - 1) / 2);
        double dk = CT_TWO_PI / r->tile, scale = 1.0 / ((double)n * (double)n);
        for (int which = 0; which < 3; which++) {
            memset(big, 0, m * mh * sizeof *big);
            for (long l = -keep; l <= keep; l++)
                for (long c = 0; c <= keep; c++) {
                    size_t src = (size_t)(l < 0 ? l + (long)n : l) * nh + (size_t)c;
                    size_t dst = (size_t)(l < 0 ? l + (long)m : l) * mh + (size_t)c;
                    double re = spec[src][0] * scale, im = spec[src][1] * scale;
                    double k = which == 1 ? (double)c * dk : which == 2 ? (double)l * dk : 0;
                    big[dst][0] = which ? -k * im : re;  /* i k H */
                    big[dst][1] = which ? k * re : im;
                }
            fftw_execute(inv);
            memcpy(out[which], res, m * m * sizeof *res);
        }
    }
    if (fwd) fftw_destroy_plan(fwd);
    if (inv) fftw_destroy_plan(inv);
    fftw_free(in), fftw_free(res), fftw_free(spec), fftw_free(big);
    return st;
}

ct_status ct_rays_set_heights(ct_rays *r, const double *h)
{
    double *fields[3] = {r->h, r->sx, r->sy};
    CT_TRY(upsample(r, h, fields));
    double per_pixel = (double)r->n / r->tile;  /* pixels per meter */
    for (size_t j = 0; j < r->m; j++)
        for (size_t i = 0; i < r->m; i++) {
            size_t b = j * r->m + i;
            double gx = r->sx[b], gy = r->sy[b], g = hypot(gx, gy);
            double alpha = atan(g), delta = alpha - asin(sin(alpha) / r->ior);
            double t = g > 0 ? tan(delta) / g * per_pixel : 0;
            r->x[b] = (double)i / (double)r->s;
            r->y[b] = (double)j / (double)r->s;
            r->sx[b] = t * gx;
            r->sy[b] = t * gy;
        }
    return CT_OK;
}

/* Bilinear splat of every ray at depth z into out[N*N] (zeroed here). */
void ct_rays_intensity(const ct_rays *r, double z, ct_precision prec, void *out)
{
    size_t n = r->n, count = r->m * r->m;
    double w0 = 1.0 / ((double)r->s * (double)r->s), wrap = (double)n;
    double *acc = prec == CT_DOUBLE ? (double *)out : NULL;
    float *accf = prec == CT_FLOAT ? (float *)out : NULL;
    memset(out, 0, n * n * (prec == CT_DOUBLE ? sizeof(double) : sizeof(float)));
    for (size_t b = 0; b < count; b++) {
        double d = z + r->h[b];
        double X = r->x[b] + d * r->sx[b], Y = r->y[b] + d * r->sy[b];
        X -= wrap * floor(X / wrap);
        Y -= wrap * floor(Y / wrap);
        double fx = floor(X), fy = floor(Y), ax = X - fx, ay = Y - fy;
        size_t i0 = (size_t)fx % n, j0 = (size_t)fy % n, i1 = (i0 + 1) % n, j1 = (j0 + 1) % n;
        double w00 = w0 * (1 - ax) * (1 - ay), w10 = w0 * ax * (1 - ay), w01 = w0 * (1 - ax) * ay, w11 = w0 * ax * ay;
        if (acc) {
            acc[j0 * n + i0] += w00, acc[j0 * n + i1] += w10, acc[j1 * n + i0] += w01, acc[j1 * n + i1] += w11;
        } else {
            accf[j0 * n + i0] += (float)w00, accf[j0 * n + i1] += (float)w10;
            accf[j1 * n + i0] += (float)w01, accf[j1 * n + i1] += (float)w11;
        }
    }
}
