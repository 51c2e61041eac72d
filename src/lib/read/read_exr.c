/*
 * read_exr.c -- decoding OpenEXR files through the core C API, for
 * caustab info and EXR heightmaps (see read/exr.h). Every header value is
 * checked before it sizes an allocation: these files come from users.
 */
#define _POSIX_C_SOURCE 200809L
#include "read/exr.h"
#include "core/base.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ZIP's best ratio is about 1032:1 and RLE's 64:1; a window needing more
 * than this many decoded bytes per file byte is a corrupt or hostile
 * header, refused before its buffer is allocated. */
#define MAX_EXPANSION 4096.0

void ct_exr_quiet(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt, (void)code, (void)msg;
}

ct_status ct_exr_open_read(const char *path, exr_context_t *ctxt)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = ct_exr_quiet;
    init.max_image_width = init.max_image_height = CT_MAX_N;
    init.max_tile_width = init.max_tile_height = CT_MAX_N;
    exr_result_t rv = exr_start_read(ctxt, path, &init);
    if (rv != EXR_ERR_SUCCESS) {
        *ctxt = NULL;
        CT_FAIL(CT_EFORMAT, "%s: not a readable OpenEXR file: %s", path, exr_get_default_error_message(rv));
    }
    return CT_OK;
}

/* The channel to read: want if given, else "Y", else the only one, else
 * "R"; -1 if none. */
static int pick_channel(const exr_attr_chlist_t *list, const char *want)
{
    if (want) {
        for (int i = 0; i < list->num_channels; i++)
            if (strcmp(list->entries[i].name.str, want) == 0) return i;
        return -1;
    }
    for (int i = 0; i < list->num_channels; i++)
        if (strcmp(list->entries[i].name.str, "Y") == 0) return i;
    if (list->num_channels == 1) return 0;
    for (int i = 0; i < list->num_channels; i++)
        if (strcmp(list->entries[i].name.str, "R") == 0) return i;
    return -1;
}

static ct_status check_part(const char *path, exr_context_t c, int part, const char *want, exr_attr_box2i_t *dw,
                            const exr_attr_chlist_t **list, int *chosen)
{
    exr_storage_t storage;
    if (exr_get_storage(c, part, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE)
        CT_FAIL(CT_EFORMAT, "%s: part %d is tiled or deep; accepted: scanline images (e.g. oiiotool IN --scanline "
                "-o OUT.exr)", path, part);
    if (exr_get_data_window(c, part, dw) != EXR_ERR_SUCCESS || exr_get_channels(c, part, list) != EXR_ERR_SUCCESS ||
        !*list)
        CT_FAIL(CT_EFORMAT, "%s: part %d has no data window or channels", path, part);
    int64_t w = (int64_t)dw->max.x - dw->min.x + 1, h = (int64_t)dw->max.y - dw->min.y + 1;
    if (w < 1 || h < 1 || w > CT_MAX_N || h > CT_MAX_N)
        CT_FAIL(CT_EFORMAT, "%s: data window %lld x %lld: accepted 1 .. %d per side", path, (long long)w,
                (long long)h, CT_MAX_N);
    if ((*chosen = pick_channel(*list, want)) < 0 && want)
        CT_FAIL(CT_EFORMAT, "%s: no channel %s (it has %d)", path, want, (*list)->num_channels);
    if (*chosen < 0)
        CT_FAIL(CT_EFORMAT, "%s: %d channels and none is Y or R; accepted: a channel Y, R or a single channel", path,
                (*list)->num_channels);
    const exr_attr_chlist_entry_t *e = &(*list)->entries[*chosen];
    if (e->x_sampling != 1 || e->y_sampling != 1)
        CT_FAIL(CT_EFORMAT, "%s: channel %s is subsampled; accepted: full resolution", path, e->name.str);
    struct stat sb;
    double bytes = (double)w * (double)h * sizeof(float);
    if (stat(path, &sb) != 0 || bytes > MAX_EXPANSION * (double)sb.st_size + 65536.0)
        CT_FAIL(CT_EFORMAT, "%s: a %lld x %lld window cannot be held in %lld bytes: corrupt header", path,
                (long long)w, (long long)h, (long long)sb.st_size);
    return CT_OK;
}

/* Points the chosen channel at its rows of out and the others at one
 * scratch row, rewritten by every line (OpenEXR 3.1's unpackers crash on
 * HALF images with skipped (NULL) channels, so none is skipped). */
static void aim(exr_decode_pipeline_t *dec, const char *name, float *out, float *scratch, size_t w)
{
    for (int16_t k = 0; k < dec->channel_count; k++) {
        exr_coding_channel_info_t *ch = &dec->channels[k];
        int mine = strcmp(ch->channel_name, name) == 0;
        ch->decode_to_ptr = (uint8_t *)(mine ? out : scratch);
        ch->user_pixel_stride = sizeof(float);
        ch->user_line_stride = mine ? (int32_t)(sizeof(float) * w) : 0;
        ch->user_bytes_per_element = sizeof(float);
        ch->user_data_type = EXR_PIXEL_FLOAT;
    }
}

static ct_status decode_rows(const char *path, exr_context_t c, int part, const exr_attr_box2i_t *dw,
                             const char *name, float *out, size_t w)
{
    int32_t per = 0;
    if (exr_get_scanlines_per_chunk(c, part, &per) != EXR_ERR_SUCCESS || per < 1)
        CT_FAIL(CT_EFORMAT, "%s: part %d: no scanlines per chunk", path, part);
    float *scratch = malloc(w * sizeof *scratch);
    if (!scratch) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    exr_result_t rv = EXR_ERR_SUCCESS;
    int started = 0;
    for (int64_t y = dw->min.y; y <= dw->max.y && rv == EXR_ERR_SUCCESS; y += per) {
        exr_chunk_info_t ci;
        rv = exr_read_scanline_chunk_info(c, part, (int)y, &ci);
        /* the chunk must hold row y and lie in the window: no loop, no overrun */
        if (rv == EXR_ERR_SUCCESS && (ci.height < 1 || ci.start_y > y || (int64_t)ci.start_y + ci.height <= y ||
                                      ci.start_y < dw->min.y || (int64_t)ci.start_y + ci.height - 1 > dw->max.y))
            rv = EXR_ERR_BAD_CHUNK_LEADER;
        if (rv == EXR_ERR_SUCCESS)
            rv = started ? exr_decoding_update(c, part, &ci, &dec) : exr_decoding_initialize(c, part, &ci, &dec);
        if (rv == EXR_ERR_SUCCESS) {
            aim(&dec, name, out + (size_t)(ci.start_y - dw->min.y) * w, scratch, w);
            if (!started) rv = exr_decoding_choose_default_routines(c, part, &dec);
            started = 1;
        }
        if (rv == EXR_ERR_SUCCESS) rv = exr_decoding_run(c, part, &dec);
        if (rv == EXR_ERR_SUCCESS) y = (int64_t)ci.start_y + ci.height - per;  /* the next chunk */
    }
    if (started) exr_decoding_destroy(c, &dec);
    free(scratch);
    if (rv != EXR_ERR_SUCCESS)
        CT_FAIL(CT_EFORMAT, "%s: OpenEXR decoding failed: %s", path, exr_get_default_error_message(rv));
    return CT_OK;
}

ct_status ct_exr_decode_part(const char *path, exr_context_t c, int part, float **data, size_t *w, size_t *h,
                             const char **channel)
{
    return ct_exr_decode_channel(path, c, part, NULL, data, w, h, channel);
}

ct_status ct_exr_decode_channel(const char *path, exr_context_t c, int part, const char *want, float **data,
                                size_t *w, size_t *h, const char **channel)
{
    *data = NULL;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *list = NULL;
    int chosen = 0;
    CT_TRY(check_part(path, c, part, want, &dw, &list, &chosen));
    *w = (size_t)((int64_t)dw.max.x - dw.min.x + 1);
    *h = (size_t)((int64_t)dw.max.y - dw.min.y + 1);
    *channel = list->entries[chosen].name.str;
    float *out = calloc(*w * *h, sizeof *out);  /* rows a corrupt file skips stay 0 */
    if (!out) CT_FAIL(CT_ENOMEM, "%s: out of memory for %zu x %zu values", path, *w, *h);
    ct_status st = decode_rows(path, c, part, &dw, *channel, out, *w);
    if (st != CT_OK) {
        free(out);
        return st;
    }
    *data = out;
    return CT_OK;
}
