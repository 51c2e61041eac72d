/*
 * write_section.c -- the outputs of `caustab slice`: one vertical slice, a
 * depths x N image, row d = depth index d (shallow on top), column i = the
 * i-th sample along the line. .npy: shape (depths, N) with the .json
 * sidecar; .exr: one FLOAT "Y" image with position, tile, dx and the depth
 * range as attributes; .png: 16-bit gray, gAMA 1.0, tone mapped like the
 * table previews (the percentile over the whole image).
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "core/files.h"
#include "io/writer.h"
#include "read/npy.h"
#include "io/sidecar.h"
#include "core/base.h"
#include "caustab/io.h"
#include "caustab/unstable.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static double value(const ct_table_info *in, const void *data, size_t i)
{
    return in->precision == CT_DOUBLE ? ((const double *)data)[i] : ((const float *)data)[i];
}

static ct_status line_npy(const char *tmp, const char *path, const ct_table_info *in, const void *data)
{
    FILE *fp = fopen(tmp, "wb");
    if (!fp) CT_FAIL(CT_EIO, "%s: cannot open", path);
    char shape[64];
    snprintf(shape, sizeof shape, "(%zu, %zu)", in->depth_count, in->out_n);
    unsigned char head[320];
    size_t len = ct_npy_header_bytes(head, sizeof head, in->precision == CT_DOUBLE ? 8 : 4, shape);
    size_t bytes = in->depth_count * in->out_n * (in->precision == CT_DOUBLE ? 8 : 4);
    int ok = fwrite(head, 1, len, fp) == len && fwrite(data, 1, bytes, fp) == bytes;  /* little-endian hosts */
    ok = (fclose(fp) == 0) && ok;
    if (!ok) CT_FAIL(CT_EIO, "%s: write failed", path);
    return CT_OK;
}

static ct_status line_exr(const char *tmp, const char *path, const ct_table_info *in, const void *data)
{
    size_t count = in->depth_count * in->out_n;
    float *f = malloc(count * sizeof *f);
    if (!f) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    for (size_t i = 0; i < count; i++) f[i] = (float)value(in, data, i);
    const char *names[] = {"position", "tile", "dx", "depth_first", "depth_last", "wavelength", "ior"};
    double values[] = {in->section_position, in->tile, in->dx, in->depths[0], in->depths[in->depth_count - 1],
                       in->wavelength, in->ior};
    const char *y[] = {"Y"};
    ct_status st = ct_exr_write_channels(tmp, path, in->out_n, in->depth_count, f, y, 1, names, values, 7);
    free(f);
    return st;
}


static ct_status line_png(const char *tmp, const char *path, const ct_table_info *in, const void *data)
{
    size_t count = in->depth_count * in->out_n;
    float *sorted = malloc(count * sizeof *sorted);
    uint16_t *px = malloc(count * sizeof *px);
    if (!sorted || !px) {
        free(sorted), free(px);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    }
    for (size_t i = 0; i < count; i++) sorted[i] = (float)value(in, data, i);
    double white = ct_percentile(sorted, count, ct_png_percentile(&in->options));
    double gain = exp2(in->options.png_exposure) / (white > 0 ? white : 1.0) * 65535.0;
    for (size_t i = 0; i < count; i++) px[i] = (uint16_t)ct_round_even(fmin(65535.0, fmax(0.0, value(in, data, i) * gain)));
    ct_status st = ct_png_write_gray16(tmp, path, px, in->out_n, in->depth_count);
    free(sorted), free(px);
    return st;
}

typedef ct_status (*line_fn)(const char *tmp, const char *path, const ct_table_info *in, const void *data);
static const struct { const char *ext; line_fn write; } line_formats[] = {
    {".npy", line_npy}, {".exr", line_exr}, {".png", line_png},
};

int ct_section_format_supported(const char *path)
{
    for (size_t f = 0; f < sizeof line_formats / sizeof line_formats[0]; f++)
        if (ct_path_has_extension(path, line_formats[f].ext)) return 1;
    return 0;
}

ct_status ct_section_write(const char *path, const ct_table_info *in, const void *data)
{
    for (size_t f = 0; f < sizeof line_formats / sizeof line_formats[0]; f++) {
        if (!ct_path_has_extension(path, line_formats[f].ext)) continue;
        ct_fileset files = {0};
        char *tmp;
        ct_status st = ct_fileset_add(&files, path, &tmp);
        if (st == CT_OK) st = line_formats[f].write(tmp, path, in, data);
        char *side = st == CT_OK && f == 0 ? ct_path_with_suffix(path, ".json") : NULL, *side_tmp;
        if (side) st = ct_fileset_add(&files, side, &side_tmp);
        if (side && st == CT_OK) st = ct_sidecar_write(side_tmp, side, in);
        if (st == CT_OK) st = ct_fileset_commit(&files);
        free(side);
        ct_fileset_discard(&files);
        return st;
    }
    CT_FAIL(CT_EINVAL, "%s: unknown slice format (accepted: .npy, .exr, .png)", path);
}
