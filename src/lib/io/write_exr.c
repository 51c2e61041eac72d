/*
 * write_exr.c -- OpenEXR slices through the OpenEXR core C API.
 * Each depth slice is a single-channel "Y" scanline image (a colour table's:
 * channels R, G, B, as named by its channels), compressed as
 * options.exr_compression says (by default none for FLOAT, ZIP for HALF),
 * FLOAT (or HALF with exr_half), N x N, image row j = table row j (y = j dx,
 * so +y points down the image). Files, for -o NAME.exr:
 *   still:          NAME.dDDDD.exr          DDDD = depth index from 0
 *   animation:      NAME.FFFF.dDDDD.exr     FFFF = frame number from 1
 *   exr_multipart:  NAME.exr / NAME.FFFF.exr, one part "dDDDD" per depth
 * Attributes (doubles): depth [m], tile [m], dx [m], wavelength [m], ior,
 * time [s]; plus the part index and program version. NAME.inc declares
 * what a POV-Ray scene needs (pov_include.c). A still's files appear
 * together when the table is complete, an animation's frame by frame.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/files.h"
#include "io/blob.h"
#include "io/writer.h"
#include "io/params.h"
#include "read/exr.h"
#include "core/base.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

struct exr {
    const ct_table_info *info;
    const char *path;
    ct_fileset *files;
    exr_context_t ctxt;  /* the open file, or NULL */
    const char *cur;     /* its final path, for messages */
    float *buf;          /* a slice as float (double tables convert) */
};

/* The library's message, and the system's reason when a system call
 * failed under it ("Error writing to stream" says nothing of a full disk).
 * The writer clears errno before each slice so the reason is current. */
static const char *reason(exr_result_t rv)
{
    static _Thread_local char text[160];
    int err = errno;
    if (err) snprintf(text, sizeof text, "%s (%s)", exr_get_default_error_message(rv), strerror(err));
    else snprintf(text, sizeof text, "%s", exr_get_default_error_message(rv));
    return text;
}

static ct_status exr_fail(struct exr *s, exr_result_t rv, const char *what)
{
    CT_FAIL(CT_EIO, "%s: OpenEXR %s failed: %s", s->cur ? s->cur : s->path, what,
            reason(rv));
}

#define EXR_TRY(s, call, what)                                               \
    do {                                                                     \
        exr_result_t exr_rv_ = (call);                                       \
        if (exr_rv_ != EXR_ERR_SUCCESS) return exr_fail((s), exr_rv_, (what)); \
    } while (0)

/* What --exr-compression asks for in OpenEXR's terms (auto: see caustab.h). */
static exr_compression_t compression_of(const ct_output_options *op)
{
    static const exr_compression_t chosen[] = {
        [CT_EXR_NONE] = EXR_COMPRESSION_NONE, [CT_EXR_ZIP] = EXR_COMPRESSION_ZIP, [CT_EXR_PIZ] = EXR_COMPRESSION_PIZ};
    if (op->exr_compression == CT_EXR_AUTO) return op->exr_half ? EXR_COMPRESSION_ZIP : EXR_COMPRESSION_NONE;
    return chosen[op->exr_compression];
}

/* One of the table's parameters as an attribute of a part (ct_params_each:
 * the doubles EXR records). */
struct exr_part {
    exr_context_t ctxt;
    int idx;
    exr_result_t rv;
};

static int add_attribute(void *user, const char *name, const struct ct_param_value *v)
{
    struct exr_part *p = user;
    if (v->kind == CT_PARAM_REAL) p->rv = exr_attr_set_double(p->ctxt, p->idx, name, v->real);
    return p->rv != EXR_ERR_SUCCESS;
}

static ct_status add_part(struct exr *s, size_t depth, double time)
{
    const ct_table_info *in = s->info;
    char name[32];
    snprintf(name, sizeof name, "d%04zu", depth);
    int idx;
    EXR_TRY(s, exr_add_part(s->ctxt, name, EXR_STORAGE_SCANLINE, &idx), "add_part");
    exr_compression_t compression = compression_of(&in->options);
    EXR_TRY(s, exr_initialize_required_attr_simple(s->ctxt, idx, (int32_t)in->out_n, (int32_t)in->out_n, compression),
            "header");
    exr_pixel_type_t type = in->options.exr_half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
    for (size_t c = 0; c < ct_info_channels(in); c++)
        EXR_TRY(s, exr_add_channel(s->ctxt, idx, in->channels ? in->channels[c].name : "Y", type,
                                   EXR_PERCEPTUALLY_LINEAR, 1, 1), "add_channel");
    /* zlib level 1: the size of the default level at a fraction of its time */
    if (compression == EXR_COMPRESSION_ZIP) EXR_TRY(s, exr_set_zip_compression_level(s->ctxt, idx, 1), "zip level");
    /* the slice's depth, the table's parameters (params.c), the frame's time */
    EXR_TRY(s, exr_attr_set_double(s->ctxt, idx, "depth", in->depths[depth]), "attribute");
    struct exr_part part = {s->ctxt, idx, EXR_ERR_SUCCESS};
    ct_params_each(in, CT_PARAM_EXR, add_attribute, &part);
    EXR_TRY(s, part.rv, "attribute");
    EXR_TRY(s, exr_attr_set_double(s->ctxt, idx, "time", time), "attribute");
    EXR_TRY(s, exr_attr_set_int(s->ctxt, idx, "depthIndex", (int32_t)depth), "attribute");
    EXR_TRY(s, exr_attr_set_string(s->ctxt, idx, "software", "caustab " CT_VERSION), "attribute");
    EXR_TRY(s, exr_attr_set_string(s->ctxt, idx, "caustabJob", in->job_id), "attribute");
    return CT_OK;
}

static char *file_name(const struct exr *s, size_t frame, size_t depth)
{
    char suffix[64];
    int multi = s->info->options.exr_multipart;
    if (multi && !s->info->animated) snprintf(suffix, sizeof suffix, ".exr");
    else if (multi) snprintf(suffix, sizeof suffix, ".%04zu.exr", frame + 1);
    else if (!s->info->animated) snprintf(suffix, sizeof suffix, ".d%04zu.exr", depth);
    else snprintf(suffix, sizeof suffix, ".%04zu.d%04zu.exr", frame + 1, depth);
    return ct_path_with_suffix(s->path, suffix);
}

static ct_status close_file(struct exr *s)
{
    if (!s->ctxt) return CT_OK;
    exr_result_t rv = exr_finish(&s->ctxt);
    s->ctxt = NULL;
    if (rv != EXR_ERR_SUCCESS) return exr_fail(s, rv, "finish");
    return CT_OK;
}

/* Defines the parts of the file that slice (frame, depth) starts and
 * writes its header; init says where the bytes go. */
static ct_status start_file(struct exr *s, const char *target, exr_context_initializer_t *init, size_t frame,
                            size_t depth)
{
    init->error_handler_fn = ct_exr_quiet;
    EXR_TRY(s, exr_start_write(&s->ctxt, target, EXR_WRITE_FILE_DIRECTLY, init), "open");
    size_t parts = s->info->options.exr_multipart ? s->info->depth_count : 1;
    for (size_t p = 0; p < parts; p++)
        CT_TRY(add_part(s, parts > 1 ? p : depth, s->info->times[frame]));
    EXR_TRY(s, exr_write_header(s->ctxt), "write header");
    return CT_OK;
}

/* Opens the file that slice (frame, depth) starts, under the file set. */
static ct_status open_file(struct exr *s, size_t frame, size_t depth)
{
    free((void *)s->cur);
    s->cur = file_name(s, frame, depth);
    char *tmp;
    if (!s->cur) CT_FAIL(CT_ENOMEM, "%s: out of memory", s->path);
    CT_TRY(ct_fileset_add(s->files, s->cur, &tmp));
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    return start_file(s, tmp, &init, frame, depth);
}

/* OpenEXR 3.1 (Debian 12) stores a ZIP chunk whose zlib stream is exactly
 * as long as the raw data as if compressed, and every reader then takes it
 * for raw data: garbage in about one 16-line chunk in twelve of float
 * intensities (upstream issue #2306, fixed in 3.4). The format wants data
 * that does not shrink stored raw, so such a chunk is stored raw here. */
struct zip_guard {
    exr_result_t (*compress)(exr_encode_pipeline_t *enc);
};

static exr_result_t compress_guarded(exr_encode_pipeline_t *enc)
{
    const struct zip_guard *g = enc->encoding_user_data;
    exr_result_t rv = g->compress(enc);
    if (rv == EXR_ERR_SUCCESS && enc->compressed_bytes == enc->packed_bytes &&
        enc->compressed_buffer != enc->packed_buffer)
        memcpy(enc->compressed_buffer, enc->packed_buffer, enc->packed_bytes);
    return rv;
}

static void guard_zip(exr_encode_pipeline_t *enc, struct zip_guard *g)
{
    if (!enc->compress_fn || enc->compress_fn == compress_guarded) return;
    g->compress = enc->compress_fn;
    enc->compress_fn = compress_guarded;
    enc->encoding_user_data = g;
}

/* Index of an EXR channel in our interleaved pixels: the file lists its
 * channels sorted by name, we keep the table's order. */
static size_t channel_index(const char *name, const char *const *names, size_t count)
{
    for (size_t c = 0; c < count; c++)
        if (!strcmp(name, names[c])) return c;
    return 0;
}

/* Encodes w x h pixels of count interleaved float channels (rows of w)
 * into part of an open file. */
static ct_status encode_rows(exr_context_t ctxt, int part, int32_t w, int32_t h, const float *data, const char *path,
                             const char *const *names, size_t count)
{
    int32_t per_chunk;
    exr_result_t rv = exr_get_scanlines_per_chunk(ctxt, part, &per_chunk);
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    struct zip_guard guard;
    int started = 0;
    for (int32_t y = 0; y < h && rv == EXR_ERR_SUCCESS; y += per_chunk) {
        exr_chunk_info_t cinfo;
        rv = exr_write_scanline_chunk_info(ctxt, part, y, &cinfo);
        if (rv == EXR_ERR_SUCCESS)
            rv = started ? exr_encoding_update(ctxt, part, &cinfo, &enc) : exr_encoding_initialize(ctxt, part, &cinfo, &enc);
        if (rv == EXR_ERR_SUCCESS) {
            for (int16_t k = 0; k < enc.channel_count; k++) {
                exr_coding_channel_info_t *ch = &enc.channels[k];
                size_t c = channel_index(ch->channel_name, names, count);
                ch->encode_from_ptr = (const uint8_t *)(data + ((size_t)y * (size_t)w) * count + c);
                ch->user_pixel_stride = (int32_t)(sizeof(float) * count);
                ch->user_line_stride = (int32_t)(sizeof(float) * count * (size_t)w);
                ch->user_bytes_per_element = sizeof(float);
                ch->user_data_type = EXR_PIXEL_FLOAT;
            }
            if (!started) rv = exr_encoding_choose_default_routines(ctxt, part, &enc);
            guard_zip(&enc, &guard);
            started = 1;
        }
        if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_run(ctxt, part, &enc);
    }
    if (started) exr_encoding_destroy(ctxt, &enc);
    if (rv != EXR_ERR_SUCCESS)
        CT_FAIL(CT_EIO, "%s: OpenEXR write failed: %s", path, reason(rv));
    return CT_OK;
}

static ct_status write_part(struct exr *s, int part, const float *data)
{
    const ct_table_info *in = s->info;
    const char *names[CT_MAX_CHANNELS] = {"Y"};
    for (size_t c = 0; in->channels && c < ct_info_channels(in); c++) names[c] = in->channels[c].name;
    int32_t n = (int32_t)in->out_n;
    return encode_rows(s->ctxt, part, n, n, data, s->cur, names, ct_info_channels(in));
}

ct_status ct_exr_write_channels(const char *tmp, const char *path, size_t w, size_t h, const float *data,
                                const char *const *channels, size_t channel_count, const char *const *names,
                                const double *values, size_t count)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = ct_exr_quiet;
    exr_context_t ctxt;
    int idx;
    errno = 0;
    exr_result_t rv = exr_start_write(&ctxt, tmp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) CT_FAIL(CT_EIO, "%s: OpenEXR open failed: %s", path, reason(rv));
    rv = exr_add_part(ctxt, "slice", EXR_STORAGE_SCANLINE, &idx);
    if (rv == EXR_ERR_SUCCESS) rv = exr_initialize_required_attr_simple(ctxt, idx, (int32_t)w, (int32_t)h, EXR_COMPRESSION_ZIP);
    for (size_t c = 0; c < channel_count && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(ctxt, idx, channels[c], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    for (size_t a = 0; a < count && rv == EXR_ERR_SUCCESS; a++) rv = exr_attr_set_double(ctxt, idx, names[a], values[a]);
    if (rv == EXR_ERR_SUCCESS) rv = exr_write_header(ctxt);
    ct_status st = rv == EXR_ERR_SUCCESS ? encode_rows(ctxt, idx, (int32_t)w, (int32_t)h, data, path, channels, channel_count)
                                         : ct_fail(CT_EIO, "%s: OpenEXR header failed: %s", path, reason(rv));
    rv = exr_finish(&ctxt);
    if (st == CT_OK && rv != EXR_ERR_SUCCESS)
        st = ct_fail(CT_EIO, "%s: OpenEXR finish failed: %s", path, reason(rv));
    return st;
}

static void exr_destroy(void *state)
{
    struct exr *s = state;
    if (!s) return;
    if (s->ctxt) exr_finish(&s->ctxt);
    free((void *)s->cur);
    free(s->buf);
    free(s);
}

static ct_status exr_open(const char *path, const ct_table_info *info, ct_fileset *files, void **state)
{
    if (info->out_n > 0x7fffffff / 4) CT_FAIL(CT_ELIMIT, "%s: N = %zu is too large for EXR", path, info->out_n);
    struct exr *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    s->info = info;
    s->path = path;
    s->files = files;
    if (info->precision == CT_DOUBLE && !(s->buf = malloc(ct_info_slice_bytes(info) / 2))) {
        exr_destroy(s);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    }
    return *state = s, CT_OK;
}

/* The slice as floats: itself, or converted into buf (double tables). */
static const float *as_floats(const ct_table_info *info, const void *slice, float *buf)
{
    if (info->precision != CT_DOUBLE) return slice;
    const double *d = slice;
    for (size_t i = 0; i < ct_info_slice_bytes(info) / sizeof *d; i++) buf[i] = (float)d[i];
    return buf;
}

static ct_status exr_slice(void *state, size_t frame, size_t depth, const void *slice)
{
    struct exr *s = state;
    errno = 0;
    int multi = s->info->options.exr_multipart;
    if (!multi || depth == 0) CT_TRY(open_file(s, frame, depth));
    CT_TRY(write_part(s, multi ? (int)depth : 0, as_floats(s->info, slice, s->buf)));
    if (!multi || depth + 1 == s->info->depth_count) CT_TRY(close_file(s));
    return CT_OK;
}

/* OpenEXR's writes of a file kept in memory (blob->data, at its offsets). */
static int64_t to_blob(exr_const_context_t ctxt, void *user, const void *buffer, uint64_t size, uint64_t offset,
                       exr_stream_error_func_ptr_t error_cb)
{
    ct_blob *blob = user;
    if (ct_blob_reserve((void **)&blob->data, &blob->cap, (size_t)(offset + size)) != 0) {
        error_cb(ctxt, EXR_ERR_OUT_OF_MEMORY, "out of memory");
        return -1;
    }
    memcpy(blob->data + offset, buffer, size);
    if (offset + size > blob->size) blob->size = (size_t)(offset + size);
    return (int64_t)size;
}

/* A depth's file (one file per depth, not multi-part) as bytes in
 * blob->data. Works on a copy of the state, so any thread may run it. */
static ct_status exr_encode_slice(const void *state, size_t frame, size_t depth, const void *slice, ct_blob *blob)
{
    struct exr local = *(const struct exr *)state;
    local.ctxt = NULL;
    local.cur = file_name(&local, frame, depth);
    if (!local.cur) CT_FAIL(CT_ENOMEM, "%s: out of memory", local.path);
    float *buf = NULL;
    if (local.info->precision == CT_DOUBLE && !(buf = malloc(ct_info_slice_bytes(local.info) / 2))) {
        free((void *)local.cur);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", local.path);
    }
    errno = 0;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.write_fn = to_blob;
    init.user_data = blob;
    ct_status st = start_file(&local, local.cur, &init, frame, depth);
    if (st == CT_OK) st = write_part(&local, 0, as_floats(local.info, slice, buf));
    if (local.ctxt) {
        ct_status closed = close_file(&local);
        if (st == CT_OK) st = closed;
    }
    free(buf);
    free((void *)local.cur);
    return st;
}

/* Writes a depth's encoded file. */
static ct_status exr_slice_encoded(void *state, size_t frame, size_t depth, const ct_blob *blob)
{
    struct exr *s = state;
    char *path = file_name(s, frame, depth), *tmp;
    if (!path) CT_FAIL(CT_ENOMEM, "%s: out of memory", s->path);
    ct_status st = ct_fileset_add(s->files, path, &tmp);
    if (st == CT_OK) st = ct_blob_write_file(tmp, path, blob);
    free(path);
    return st;
}

/* One file per depth encodes apart; a multi-part frame is one file. */
static int exr_encodes(const void *state) { return !((const struct exr *)state)->info->options.exr_multipart; }

/* The EXR part of NAME.inc: a macro naming the slice file of a frame and
 * depth index, for image_map { exr ... }. */
static void exr_extra(FILE *fp, const char *p, const char *stem, void *user)
{
    const struct exr *s = user;
    (void)stem;
    fprintf(fp, "#declare %s_Half = %d;\n", p, s->info->options.exr_half ? 1 : 0);
    if (s->info->options.exr_multipart) {
        fprintf(fp, "// one multi-part file per frame; POV-Ray reads only part 0 of such a file\n");
        return;
    }
    if (s->info->animated)
        fprintf(fp, "#macro %s_Slice(Frame, Depth) concat(%s_Stem, \".\", str(Frame + 1, -4, 0), \".d\", "
                    "str(Depth, -4, 0), \".exr\") #end\n", p, p);
    else
        fprintf(fp, "#macro %s_Slice(Frame, Depth) concat(%s_Stem, \".d\", str(Depth, -4, 0), \".exr\") #end\n",
                p, p);
}

static ct_status exr_complete(void *state)
{
    struct exr *s = state;
    CT_TRY(close_file(s));
    return ct_pov_include(s->files, s->path, s->info, "caustic slices, OpenEXR", exr_extra, s);
}

/* FLOAT barely shrinks (stored as is by default); HALF with ZIP 1.3-1.5
 * bytes a value (1.45). Per-depth files encode on the threads; the
 * multipart file is written by one (and keeps a double table's floats). */
static void exr_size(const struct ct_size_in *z, struct ct_size_out *o)
{
    const ct_output_options *op = z->options;
    double per_value = !op->exr_half ? 4.0 : op->exr_compression == CT_EXR_NONE ? 2.0 : 1.45;
    o->disk = z->slice * z->depths * z->frames * per_value * z->channels;
    o->ns_per_byte = op->exr_half || op->exr_compression > CT_EXR_NONE ? 24.0 : 1.5;  /* zlib or PIZ: 24 */
    o->parallel = !op->exr_multipart;
    o->held = op->exr_multipart ? (z->value == 8 ? 4 * z->slice * z->channels : 0)
                                : 2 * z->threads * z->channels * z->slice * (z->value + 4 + (z->value == 8 ? 4 : 0));
}

const struct ct_format ct_format_exr = {
    .extension = ".exr",
    .writes_include = 1,
    .files_still = "NAME.dDDDD.exr + NAME.inc",
    .files_animated = "NAME.FFFF.dDDDD.exr + NAME.inc",
    .per_frame = 1,
    .open = exr_open,
    .slice = exr_slice,
    .encodes = exr_encodes,
    .encode = exr_encode_slice,
    .slice_encoded = exr_slice_encoded,
    .finish = exr_complete,
    .destroy = exr_destroy,
    .size = exr_size,
};
