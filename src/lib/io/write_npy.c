/*
 * write_npy.c -- NumPy .npy (format version 1.0), streamed slice by slice.
 * Layout: little-endian float32 ('<f4', or '<f8' in double precision),
 * C order, shape (depths, N, N) = [depth][y][x], or (frames, depths, N, N)
 * for an animation. The header is padded so the data starts at a multiple
 * of 64 bytes, as NumPy does. A sidecar PATH-without-.npy + ".json" records
 * every parameter. Both appear together, when complete.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/files.h"
#include "io/writer.h"
#include "read/npy.h"
#include "io/sidecar.h"
#include "core/base.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

struct npy {
    const ct_table_info *info;
    const char *path;
    ct_fileset *files;
    FILE *fp;       /* the table's temporary */
    void *swapped;  /* byte-swap buffer on big-endian hosts */
};

static int host_is_little_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

static ct_status put(struct npy *s, const void *data, size_t bytes)
{
    if (bytes && fwrite(data, 1, bytes, s->fp) != bytes)
        CT_FAIL(CT_EIO, "%s: write failed: %s", s->path, strerror(errno));
    return CT_OK;
}

size_t ct_npy_table_header(const ct_table_info *in, unsigned char *buf, size_t size)
{
    char shape[128], channels[32] = "";
    if (in->channels) snprintf(channels, sizeof channels, ", %zu", ct_info_channels(in));
    if (in->animated)
        snprintf(shape, sizeof shape, "(%zu, %zu, %zu, %zu%s)", in->frame_count, in->depth_count, in->out_n, in->out_n, channels);
    else
        snprintf(shape, sizeof shape, "(%zu, %zu, %zu%s)", in->depth_count, in->out_n, in->out_n, channels);
    return ct_npy_header_bytes(buf, size, in->precision == CT_DOUBLE ? 8 : 4, shape);
}

static ct_status write_header(struct npy *s)
{
    unsigned char head[CT_NPY_HEADER_MAX];
    return put(s, head, ct_npy_table_header(s->info, head, sizeof head));
}

static void npy_destroy(void *state)
{
    struct npy *s = state;
    if (!s) return;
    if (s->fp) fclose(s->fp);
    free(s->swapped);
    free(s);
}

static ct_status npy_open(const char *path, const ct_table_info *info, ct_fileset *files, void **state)
{
    struct npy *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    s->info = info;
    s->path = path;
    s->files = files;
    char *tmp;
    ct_status st = CT_OK;
    if (!host_is_little_endian() && !(s->swapped = malloc(ct_info_slice_bytes(info))))
        st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
    if (st == CT_OK) st = ct_fileset_add(files, path, &tmp);
    if (st == CT_OK && !(s->fp = fopen(tmp, "wb"))) st = ct_fail(CT_EIO, "%s: cannot open: %s", path, strerror(errno));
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
    CT_TRY(put(s, little_endian(s, slice, bytes), bytes));
    ct_start_writeback(s->fp);
    return CT_OK;
}

/* Closes the table and writes the sidecar beside it (committed together). */
static ct_status npy_finish(void *state)
{
    struct npy *s = state;
    int failed = fclose(s->fp) != 0;
    s->fp = NULL;
    if (failed) CT_FAIL(CT_EIO, "%s: write failed: %s", s->path, strerror(errno));
    char *side = ct_path_with_suffix(s->path, ".json"), *tmp;
    if (!side) CT_FAIL(CT_ENOMEM, "%s: out of memory", s->path);
    ct_status st = ct_fileset_add(s->files, side, &tmp);
    if (st == CT_OK) st = ct_sidecar_write(tmp, side, s->info);
    free(side);
    return st;
}

/* The header and the sidecar; the slices stream through stdio. */
static void npy_size(const struct ct_size_in *z, struct ct_size_out *o)
{
    o->disk = z->slice * z->depths * z->frames * z->value * z->channels + 128 + 2048;
    o->ns_per_byte = 1.0;
}

const struct ct_format ct_format_npy = {
    .writes_sidecar = 1,
    .extension = ".npy",
    .files_still = "NAME.npy + NAME.json",
    .files_animated = "NAME.npy + NAME.json",
    .open = npy_open,
    .slice = npy_slice,
    .finish = npy_finish,
    .destroy = npy_destroy,
    .size = npy_size,
};
