/*
 * info.c -- `caustab info`: what a table file holds, read back from the file
 * itself (and its sidecar: .json beside a .npy, .inc beside a .df3), one
 * reader per format in a table, like the writers.
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "core/files.h"
#include "core/text.h"
#include "io/writer.h"
#include "read/npy.h"
#include "read/exr.h"
#include "read/png.h"
#include "vdb/vdb_shim.h"
#include "core/base.h"
#include "caustab/io.h"
#include "caustab/unstable.h"

#include <errno.h>
#include <stdarg.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

struct stats { double min, max, sum; size_t count; };

static void stats_add(struct stats *s, double v)
{
    if (s->count == 0 || v < s->min) s->min = v;
    if (s->count == 0 || v > s->max) s->max = v;
    s->sum += v;
    s->count++;
}

static void stats_store(const struct stats *s, ct_file_info *in)
{
    in->min = s->min, in->max = s->max, in->mean = s->count ? s->sum / (double)s->count : 0;
}

/* The whole text file at path, or NULL. */

/* ------------------------------------------------------------------ npy */

/* The axes as the sidecar names them ("layout": "..."), which the shape
 * alone cannot tell apart (an animation's 4 axes and a colour table's). */
static void sidecar_layout(ct_file_info *in)
{
    const char *key = in->metadata ? strstr(in->metadata, "\"layout\": \"") : NULL;
    if (!key) return;
    key += strlen("\"layout\": \"");
    const char *end = strchr(key, '"');
    if (end && (size_t)(end - key) < sizeof in->layout) snprintf(in->layout, sizeof in->layout, "%.*s", (int)(end - key), key);
}

static ct_status info_npy(const char *path, FILE *fp, ct_file_info *in)
{
    ct_npy_header h;
    CT_TRY(ct_npy_read_header(path, fp, &h));
    in->ndim = h.ndim;
    size_t count = 1;
    for (int i = 0; i < h.ndim; i++) in->dims[i] = h.dims[i], count *= h.dims[i];
    static const char *const layouts[] = {"", "[x]", "[y][x]", "[depth][y][x]", "[frame][depth][y][x]",
                                          "[frame][depth][y][x][channel]"};
    snprintf(in->layout, sizeof in->layout, "%s", layouts[h.ndim]);
    unsigned char buf[8];
    struct stats s = {0};
    int swap = ct_npy_needs_swap(&h);
    for (size_t i = 0; i < count; i++) {
        if (fread(buf, 1, (size_t)h.width, fp) != (size_t)h.width)
            CT_FAIL(CT_EFORMAT, "%s: truncated: %zu of %zu values present", path, i, count);
        stats_add(&s, ct_npy_decode(buf, h.width, swap));
    }
    stats_store(&s, in);
    char *side = ct_path_with_suffix(path, ".json");
    in->metadata = side ? ct_file_slurp(side) : NULL;
    free(side);
    sidecar_layout(in);
    return CT_OK;
}

/* ------------------------------------------------------------------ df3 */

static ct_status info_df3(const char *path, FILE *fp, ct_file_info *in)
{
    unsigned char head[6];
    if (fread(head, 1, 6, fp) != 6) CT_FAIL(CT_EFORMAT, "%s: truncated df3 header", path);
    size_t nx = (size_t)head[0] << 8 | head[1], ny = (size_t)head[2] << 8 | head[3], nz = (size_t)head[4] << 8 | head[5];
    fseek(fp, 0, SEEK_END);
    long size = ftell(fp);
    fseek(fp, 6, SEEK_SET);
    size_t voxels = nx * ny * nz, bytes = size > 6 ? (size_t)size - 6 : 0;
    size_t width = voxels ? bytes / voxels : 0;
    if (!voxels || (width != 1 && width != 2 && width != 4) || width * voxels != bytes)
        CT_FAIL(CT_EFORMAT, "%s: df3 of %zu x %zu x %zu voxels cannot hold %zu bytes", path, nx, ny, nz, bytes);
    in->ndim = 3;
    in->dims[0] = nz, in->dims[1] = ny, in->dims[2] = nx;
    snprintf(in->layout, sizeof in->layout, "[depth][y][x], %zu-bit", 8 * width);
    double top = width == 1 ? 255.0 : width == 2 ? 65535.0 : 4294967295.0;
    struct stats s = {0};
    unsigned char b[4];
    for (size_t i = 0; i < voxels; i++) {
        if (fread(b, 1, width, fp) != width) CT_FAIL(CT_EFORMAT, "%s: truncated", path);
        unsigned long v = 0;
        for (size_t k = 0; k < width; k++) v = v << 8 | b[k];
        stats_add(&s, (double)v / top);
    }
    stats_store(&s, in);
    /* NAME.inc beside NAME.df3, or beside NAME.FFFF.df3 */
    char *stem = ct_path_with_suffix(path, ""), *inc = stem ? ct_path_with_suffix(path, ".inc") : NULL;
    in->metadata = inc ? ct_file_slurp(inc) : NULL;
    if (!in->metadata && stem) {
        free(inc);
        inc = ct_path_with_suffix(stem, ".inc");
        in->metadata = inc ? ct_file_slurp(inc) : NULL;
    }
    free(stem), free(inc);
    return CT_OK;
}

/* ------------------------------------------------------------------ exr */

static void append(char **text, size_t *len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void append(char **text, size_t *len, const char *fmt, ...)
{
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    if ((size_t)n >= sizeof line) n = sizeof line - 1;
    char *t = realloc(*text, *len + (size_t)n + 1);
    if (!t) return;
    memcpy(t + *len, line, (size_t)n + 1);
    *text = t;
    *len += (size_t)n;
}


/* OpenEXR's names of its compression codes (as exrheader prints them). */
static const char *exr_compression_name(uint8_t code)
{
    static const char *const names[] = {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"};
    return code < sizeof names / sizeof names[0] ? names[code] : "unknown";
}

static void exr_attributes(exr_context_t c, int part, char **text, size_t *len)
{
    int32_t count = 0;
    exr_get_attribute_count(c, part, &count);
    for (int32_t i = 0; i < count; i++) {
        const exr_attribute_t *a;
        if (exr_get_attribute_by_index(c, part, EXR_ATTR_LIST_FILE_ORDER, i, &a) != EXR_ERR_SUCCESS) continue;
        char num[32];
        if (a->type == EXR_ATTR_DOUBLE) append(text, len, "%s: %s\n", a->name, ct_shortest(num, sizeof num, a->d));
        else if (a->type == EXR_ATTR_FLOAT) append(text, len, "%s: %.9g\n", a->name, (double)a->f);
        else if (a->type == EXR_ATTR_INT) append(text, len, "%s: %d\n", a->name, a->i);
        else if (a->type == EXR_ATTR_STRING) append(text, len, "%s: %s\n", a->name, a->string->str);
        else if (a->type == EXR_ATTR_COMPRESSION) append(text, len, "%s: %s\n", a->name, exr_compression_name(a->uc));
    }
}

static ct_status info_exr(const char *path, FILE *fp, ct_file_info *in)
{
    (void)fp;
    exr_context_t c;
    CT_TRY(ct_exr_open_read(path, &c));
    int parts = 0;
    exr_get_count(c, &parts);
    struct stats s = {0};
    size_t len = 0, w = 0, h = 0;
    ct_status st = CT_OK;
    for (int p = 0; p < parts && st == CT_OK; p++) {
        float *data = NULL;
        const char *channel;
        size_t pw = 0, ph = 0;
        if (parts > 1) append(&in->metadata, &len, "-- part %d\n", p);
        exr_attributes(c, p, &in->metadata, &len);
        st = ct_exr_decode_part(path, c, p, &data, &pw, &ph, &channel);
        if (st == CT_OK && p > 0 && (pw != w || ph != h))
            st = ct_fail(CT_EFORMAT, "%s: part %d is %zu x %zu, part 0 %zu x %zu", path, p, pw, ph, w, h);
        for (size_t i = 0; st == CT_OK && i < pw * ph; i++) stats_add(&s, data[i]);
        if (st == CT_OK) w = pw, h = ph;
        free(data);
    }
    exr_finish(&c);
    in->ndim = 3;
    in->dims[0] = (size_t)parts, in->dims[1] = h, in->dims[2] = w;
    snprintf(in->layout, sizeof in->layout, "[part][y][x]");
    stats_store(&s, in);
    return st;
}

/* ------------------------------------------------------------------ vdb */

static ct_status info_vdb(const char *path, FILE *fp, ct_file_info *in)
{
    (void)fp;
    size_t dims[3];
    double voxel[3], st[3];
    char err[256];
    if (ct_vdb_read_info(path, dims, voxel, st, &in->metadata, err, sizeof err) != 0)
        CT_FAIL(CT_EFORMAT, "%s: not a readable OpenVDB file: %s", path, err);
    in->ndim = 3;
    in->dims[0] = dims[0], in->dims[1] = dims[1], in->dims[2] = dims[2];
    snprintf(in->layout, sizeof in->layout, "(i, j, k) = (x, y, depth)");
    in->dx = voxel[0], in->dz = voxel[2];
    in->min = st[0], in->max = st[1], in->mean = st[2];
    return CT_OK;
}

/* ------------------------------------------------------------------ png */

/* A PNG slice (or any PNG): its samples as stored, 0..1; what the file
 * says they are (caustab's text chunks: depth, frame, the intensity at 1). */
static ct_status info_png(const char *path, FILE *fp, ct_file_info *in)
{
    (void)fp;
    ct_png_image img;
    CT_TRY(ct_png_read(path, (size_t)1 << 16, &img));  /* a contact sheet may be wider than CT_MAX_N */
    struct stats s = {0};
    for (size_t i = 0; i < img.w * img.h * img.channels; i++) stats_add(&s, img.samples[i] / (double)img.max);
    stats_store(&s, in);
    in->ndim = 3;
    in->dims[0] = img.h, in->dims[1] = img.w, in->dims[2] = img.channels;
    snprintf(in->layout, sizeof in->layout, "[y][x][channel] (stored 0..1)");
    size_t len = 0;
    char gamma[48] = "";
    if (img.gamma > 0) snprintf(gamma, sizeof gamma, "gAMA %g%s", img.gamma, img.gamma == 1 ? " (linear)" : "");
    append(&in->metadata, &len, "color: %s\nbits: %d\nencoding: %s\n", img.color, img.bits,
           img.srgb ? "sRGB" : img.gamma > 0 ? gamma : "unstated");
    if (img.text) append(&in->metadata, &len, "%s", img.text);
    ct_png_image_free(&img);
    return CT_OK;
}

/* ------------------------------------------------------------ interface */

/* The reader of each format of the format table (writer.c names them by
 * their extensions). */
typedef ct_status (*info_fn)(const char *path, FILE *fp, ct_file_info *in);
static const struct { const struct ct_format *format; info_fn read; } readers[] = {
    {&ct_format_npy, info_npy}, {&ct_format_df3, info_df3}, {&ct_format_exr, info_exr}, {&ct_format_vdb, info_vdb},
    {&ct_format_png, info_png},
};

/* dx and dz from the sidecar text where the format has no fields of its own. */
static double meta_number(const char *text, const char *key)
{
    const char *p = text ? strstr(text, key) : NULL;
    if (!p) return 0;
    p += strlen(key);
    while (*p == '"' || *p == ':' || *p == ' ' || *p == '=') p++;
    return strtod(p, NULL);
}

ct_status ct_file_info_read(const char *path, ct_file_info *in)
{
    memset(in, 0, sizeof *in);
    const struct ct_format *format = ct_format_for(path);
    for (size_t r = 0; format && r < sizeof readers / sizeof readers[0]; r++) {
        if (readers[r].format != format) continue;
        FILE *fp = fopen(path, "rb");
        if (!fp) CT_FAIL(CT_ENOENT, "%s: cannot open: %s", path, strerror(errno));
        in->format = format->extension + 1;
        ct_status st = readers[r].read(path, fp, in);
        fclose(fp);
        if (st != CT_OK) {
            ct_file_info_free(in);
            return st;
        }
        static const struct { const char *format, *dx, *dz; } keys[] = {
            {"npy", "\"dx\"", NULL}, {"exr", "\ndx:", NULL}, {"df3", "_Dx = ", "_Dz = "},  /* NAME.inc: #declare STEM_Dx = ... */
        };
        for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
            if (strcmp(keys[k].format, in->format) != 0) continue;
            if (in->dx == 0) in->dx = meta_number(in->metadata, keys[k].dx);
            if (in->dz == 0 && keys[k].dz) in->dz = meta_number(in->metadata, keys[k].dz);
        }
        return CT_OK;
    }
    CT_FAIL(CT_EFORMAT, "%s: unknown table format (accepted: .npy, .vdb, .exr, .df3, .png)", path);
}

void ct_file_info_free(ct_file_info *in)
{
    free(in->metadata);
    in->metadata = NULL;
}
