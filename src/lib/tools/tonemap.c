/*
 * tonemap.c -- ct_tonemap (caustab tonemap): a scene-referred OpenEXR render (linear
 * light, values above 1 kept, as POV-Ray's +FE writes) to an 8-bit sRGB
 * PNG a viewer shows as intended. The scenes light their floors by caustic
 * tables whose lines reach 10 to 30 times the mean; a plain clip turns them
 * into white bands, so the curve compresses highlights instead:
 *   v = rgb * 2^exposure, L = BT.709 luminance of v,
 *   L' = L (1 + L / W^2) / (1 + L)     (Reinhard et al. 2002, eq. 4)
 * which maps 0 -> 0, is ~L for dim light and reaches 1 only at L = W, the
 * white point. The colour keeps its hue: rgb' = v L' / L, and a colour too
 * saturated for the display is moved toward grey at equal luminance rather
 * than clipped per channel. Then the sRGB transfer curve, 8 bits.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/files.h"
#include "io/writer.h"
#include "read/exr.h"
#include "core/base.h"
#include "caustab/io.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct tonemap {
    const char *in, *out;
    double exposure, white;
};

/* One pixel: linear rgb in, display rgb in [0, 1] out. */
static void map_pixel(const struct tonemap *t, const float in[3], double out[3])
{
    double s = exp2(t->exposure), v[3], w2 = t->white * t->white;
    for (int c = 0; c < 3; c++) v[c] = isfinite(in[c]) && in[c] > 0 ? in[c] * s : 0;
    double lum = 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
    if (!(lum > 0)) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    double mapped = fmin(lum * (1 + lum / w2) / (1 + lum), 1), peak = 0;
    for (int c = 0; c < 3; c++) out[c] = v[c] * mapped / lum, peak = fmax(peak, out[c]);
    if (peak > 1) {  /* toward grey at equal luminance until the brightest channel fits */
        double k = (1 - mapped) / (peak - mapped);
        for (int c = 0; c < 3; c++) out[c] = mapped + (out[c] - mapped) * k;
    }
}

/* R, G, B interleaved; an image without R is gray (its Y or only channel). */
static ct_status read_rgb(const char *path, float **rgb, size_t *w, size_t *h)
{
    exr_context_t c;
    CT_TRY(ct_exr_open_read(path, &c));
    float *ch[3] = {NULL, NULL, NULL};
    const char *names[3] = {"R", "G", "B"}, *got;
    size_t cw, chh;
    ct_status st = ct_exr_decode_channel(path, c, 0, "R", &ch[0], w, h, &got);
    int gray = st != CT_OK;
    if (gray) st = ct_exr_decode_part(path, c, 0, &ch[0], w, h, &got);
    for (int k = 1; k < 3 && !gray && st == CT_OK; k++)
        if ((st = ct_exr_decode_channel(path, c, 0, names[k], &ch[k], &cw, &chh, &got)) == CT_OK &&
            (cw != *w || chh != *h))
            st = ct_fail(CT_EFORMAT, "%s: channel %s is %zu x %zu, R is %zu x %zu", path, names[k], cw, chh, *w, *h);
    exr_finish(&c);
    float *out = st == CT_OK ? malloc(3 * *w * *h * sizeof *out) : NULL;
    if (st == CT_OK && !out) st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
    for (size_t i = 0; st == CT_OK && i < *w * *h; i++)
        for (int k = 0; k < 3; k++) out[3 * i + k] = ch[gray ? 0 : k][i];
    for (int k = 0; k < 3; k++) free(ch[k]);
    *rgb = out;
    return st;
}

ct_status ct_tonemap(const char *in, const char *out, double exposure, double white, size_t *w, size_t *h,
                     double *white_share)
{
    if (!isfinite(exposure)) CT_FAIL(CT_EINVAL, "tonemap exposure %g: accepted a finite number of stops", exposure);
    if (!(white > 0) || !isfinite(white)) CT_FAIL(CT_EINVAL, "tonemap white point %g: accepted > 0", white);
    const struct tonemap tm = {.in = in, .out = out, .exposure = exposure, .white = white}, *t = &tm;
    float *rgb = NULL;
    CT_TRY(read_rgb(t->in, &rgb, w, h));
    size_t count = *w * *h, at_white = 0;
    uint8_t *px = malloc(3 * count);
    if (!px) {
        free(rgb);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", t->in);
    }
    for (size_t i = 0; i < count; i++) {
        double d[3];
        map_pixel(t, rgb + 3 * i, d);
        for (int c = 0; c < 3; c++) px[3 * i + c] = (uint8_t)lround(255 * ct_srgb_encode(d[c]));
        at_white += px[3 * i] == 255 && px[3 * i + 1] == 255 && px[3 * i + 2] == 255;
    }
    *white_share = (double)at_white / (double)count;
    free(rgb);
    ct_fileset files = {0};
    char *tmp;
    ct_status st = ct_fileset_add(&files, t->out, &tmp);
    if (st == CT_OK) st = ct_png_write_srgb8(tmp, t->out, px, *w, *h);
    if (st == CT_OK) st = ct_fileset_commit(&files);
    ct_fileset_discard(&files);
    free(px);
    return st;
}

