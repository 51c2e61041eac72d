/*
 * write_npy.c -- NumPy .npy (format version 1.0), streamed slice by slice.
 * Layout: little-endian float32 ('<f4', or '<f8' in double precision),
 * C order, shape (depths, N, N) = [depth][y][x], or (frames, depths, N, N)
 * for an animation. The header is padded so the data starts at a multiple
 * of 64 bytes, as NumPy does. A sidecar PATH-without-.npy + ".json" records
 * every parameter. Both appear only when complete.
 */
#define _POSIX_C_SOURCE 200809L
#include "writer.h"

#include <stdlib.h>
#include <string.h>

struct npy {
    ct_tmpfile file;
    const ct_table_info *info;
    char *sidecar;
    void *swapped;  /* byte-swap buffer on big-endian hosts */
};

static int host_is_little_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

static ct_status write_header(struct npy *s)
{
    const ct_table_info *in = s->info;
    char shape[96];
    if (in->animated)
        snprintf(shape, sizeof shape, "(%zu, %zu, %zu, %zu)", in->frame_count, in->depth_count, in->n, in->n);
    else
        snprintf(shape, sizeof shape, "(%zu, %zu, %zu)", in->depth_count, in->n, in->n);
    unsigned char head[320];
    size_t len = ct_npy_header_bytes(head, sizeof head, in->precision == CT_DOUBLE ? 8 : 4, shape);
    return ct_tmpfile_write(&s->file, head, len);
}

static char *sidecar_path(const char *path)
{
    size_t len = strlen(path);
    char *out = malloc(len + 6);
    if (!out) return NULL;
    memcpy(out, path, len + 1);
    char *dot = strrchr(out, '.');
    strcpy(dot ? dot : out + len, ".json");
    return out;
}

static void npy_destroy(void *state)
{
    struct npy *s = state;
    if (!s) return;
    ct_tmpfile_discard(&s->file);
    free(s->sidecar);
    free(s->swapped);
    free(s);
}

static ct_status npy_open(const char *path, const ct_table_info *info, void **state)
{
    struct npy *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    s->info = info;
    s->sidecar = sidecar_path(path);
    if (!host_is_little_endian()) s->swapped = malloc(ct_info_slice_bytes(info));
    ct_status st = (!s->sidecar || (!host_is_little_endian() && !s->swapped))
                       ? ct_fail(CT_ENOMEM, "%s: out of memory", path)
                       : ct_tmpfile_open(&s->file, path);
    if (st == CT_OK) st = write_header(s);
    if (st != CT_OK) {
        npy_destroy(s);
        return st;
    }
    return *state = s, CT_OK;
}

static const void *little_endian(struct npy *s, const void *slice, size_t bytes)
{
    if (!s->swapped) return slice;
    size_t width = s->info->precision == CT_DOUBLE ? 8 : 4;
    const unsigned char *in = slice;
    unsigned char *out = s->swapped;
    for (size_t i = 0; i < bytes; i += width)
        for (size_t b = 0; b < width; b++) out[i + b] = in[i + width - 1 - b];
    return out;
}

static ct_status npy_slice(void *state, size_t frame, size_t depth, const void *slice)
{
    (void)frame, (void)depth;
    struct npy *s = state;
    size_t bytes = ct_info_slice_bytes(s->info);
    return ct_tmpfile_write(&s->file, little_endian(s, slice, bytes), bytes);
}

static ct_status npy_finish(void *state)
{
    struct npy *s = state;
    CT_TRY(ct_sidecar_write(s->sidecar, s->info));
    ct_status st = ct_tmpfile_commit(&s->file);
    if (st != CT_OK) remove(s->sidecar);  /* no sidecar without its table */
    return st;
}

const struct ct_format ct_format_npy = {
    .extension = ".npy",
    .files_still = "NAME.npy + NAME.json",
    .files_animated = "NAME.npy + NAME.json",
    .open = npy_open,
    .slice = npy_slice,
    .finish = npy_finish,
    .destroy = npy_destroy,
};
