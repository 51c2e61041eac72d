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
#include <fftw3.h>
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
static char *slurp(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return NULL;
    char *buf = NULL;
    size_t len = 0, cap = 0, got;
    char chunk[4096];
    while ((got = fread(chunk, 1, sizeof chunk, fp)) > 0) {
        if (len + got + 1 > cap) {
            cap = 2 * (len + got + 1);
            char *b = realloc(buf, cap);
            if (!b) break;
            buf = b;
        }
        memcpy(buf + len, chunk, got);
        len += got;
    }
    fclose(fp);
    if (buf) buf[len] = 0;
    return buf;
}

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
    in->metadata = side ? slurp(side) : NULL;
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
    in->metadata = inc ? slurp(inc) : NULL;
    if (!in->metadata && stem) {
        free(inc);
        inc = ct_path_with_suffix(stem, ".inc");
        in->metadata = inc ? slurp(inc) : NULL;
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

/* ------------------------------------------------------------ focusing */

/* "depths": [a, b, ...] from a sidecar, into depth[0..count-1]; 0 if absent. */
static size_t sidecar_depths(const char *text, double *depth, size_t count)
{
    const char *p = text ? strstr(text, "\"depths\"") : NULL;
    if (!p || !(p = strchr(p, '['))) return 0;
    size_t got = 0;
    for (p++; got < count;) {
        char *end;
        double v = strtod(p, &end);
        if (end == p) break;
        depth[got++] = v;
        p = end;
        while (*p == ' ' || *p == ',') p++;
    }
    return got;
}

void ct_focus_free(ct_focus *f)
{
    free(f->depth), free(f->mean), free(f->max), free(f->scintillation);
    free(f->cv), free(f->above_1_5), free(f->above_2);
    memset(f, 0, sizeof *f);
}

/* The vertex of the parabola through (x0, y0), (x1, y1), (x2, y2), x0 < x1 < x2;
 * x1 if the three are collinear. */
static double vertex(double x0, double y0, double x1, double y1, double x2, double y2, double *top)
{
    double d0 = (y1 - y0) / (x1 - x0), d1 = (y2 - y1) / (x2 - x1), c = (d1 - d0) / (x2 - x0);
    if (!(c < 0)) return *top = y1, x1;
    double b = d0 - c * (x0 + x1), x = -b / (2 * c);  /* y = c x^2 + b x + a */
    *top = y1 + (x - x1) * (b + c * (x + x1));
    return x;
}

/* The first maximum of S^2 and the brightest depth. */
static void find_focus(ct_focus *f)
{
    f->first_focus = f->first_focus_s2 = NAN;
    size_t bright = 0;
    for (size_t d = 1; d < f->count; d++)
        if (f->max[d] > f->max[bright]) bright = d;
    f->brightest = f->count ? f->depth[bright] : NAN;
    for (size_t d = 1; d + 1 < f->count; d++) {
        const double *z = f->depth, *s = f->scintillation;
        if (!(s[d] > s[d - 1] && s[d] >= s[d + 1])) continue;
        f->first_focus = vertex(z[d - 1], s[d - 1], z[d], s[d], z[d + 1], s[d + 1], &f->first_focus_s2);
        return;
    }
}

/* "dx": V from a sidecar; 0 if absent. */
static double sidecar_dx(const char *text)
{
    const char *p = text ? strstr(text, "\"dx\":") : NULL;
    return p ? strtod(p + 5, NULL) : 0;
}

/* A disk collector on an n x n periodic grid: its kernel's transform, and
 * the buffers one slice is collected in. */
struct collector {
    size_t n, nh;
    double *real, *gain;
    fftw_complex *spec;
    fftw_plan fwd, inv;
};

static void collector_free(struct collector *c)
{
    if (c->fwd) fftw_destroy_plan(c->fwd);
    if (c->inv) fftw_destroy_plan(c->inv);
    fftw_free(c->real), fftw_free(c->spec), free(c->gain);
    memset(c, 0, sizeof *c);
}

/* The part of pixel (i, j) (offset from the centre) inside a disk of
 * radius r [pixels], by 8 x 8 points. */
static double pixel_in_disk(long i, long j, double r)
{
    int inside = 0;
    for (int a = 0; a < 8; a++)
        for (int b = 0; b < 8; b++) {
            double x = (double)i + (a + 0.5) / 8 - 0.5, y = (double)j + (b + 0.5) / 8 - 0.5;
            inside += x * x + y * y <= r * r;
        }
    return inside / 64.0;
}

static ct_status collector_make(struct collector *c, size_t n, double radius)
{
    memset(c, 0, sizeof *c);
    c->n = n, c->nh = n / 2 + 1;
    c->real = fftw_malloc(n * n * sizeof *c->real);
    c->spec = fftw_malloc(n * c->nh * sizeof *c->spec);
    c->gain = malloc(n * c->nh * sizeof *c->gain);
    if (!c->real || !c->spec || !c->gain) return collector_free(c), ct_fail(CT_ENOMEM, "focus: out of memory");
    c->fwd = fftw_plan_dft_r2c_2d((int)n, (int)n, c->real, c->spec, FFTW_ESTIMATE);
    c->inv = fftw_plan_dft_c2r_2d((int)n, (int)n, c->spec, c->real, FFTW_ESTIMATE);
    if (!c->fwd || !c->inv) return collector_free(c), ct_fail(CT_EFFTW, "focus: FFTW could not plan %zu x %zu", n, n);
    memset(c->real, 0, n * n * sizeof *c->real);
    long reach = (long)ceil(radius + 0.5), ln = (long)n;
    double total = 0;
    for (long j = -reach; j <= reach; j++)
        for (long i = -reach; i <= reach; i++) {
            double w = pixel_in_disk(i, j, radius);
            c->real[(size_t)(((j % ln) + ln) % ln) * n + (size_t)(((i % ln) + ln) % ln)] += w;
            total += w;
        }
    fftw_execute(c->fwd);
    for (size_t b = 0; b < n * c->nh; b++) c->gain[b] = c->spec[b][0] / (total * (double)(n * n));
    return CT_OK;
}

/* slice (n x n) averaged over the collector, in place. */
static void collect(struct collector *c, double *slice)
{
    memcpy(c->real, slice, c->n * c->n * sizeof *slice);
    fftw_execute(c->fwd);
    for (size_t b = 0; b < c->n * c->nh; b++) c->spec[b][0] *= c->gain[b], c->spec[b][1] *= c->gain[b];
    fftw_execute(c->inv);
    memcpy(slice, c->real, c->n * c->n * sizeof *slice);
}

/* One slice's sums into depth d's. */
struct sums {
    double *s1, *sq, *over15, *over2;
};

static void add_slice(const double *v, size_t per, size_t d, struct sums *t, ct_focus *f, int first)
{
    double s1 = 0, sq = 0, mx = first ? -INFINITY : f->max[d];
    for (size_t i = 0; i < per; i++) s1 += v[i], sq += v[i] * v[i], mx = v[i] > mx ? v[i] : mx;
    double mean = s1 / (double)per, a = 0, b = 0;
    for (size_t i = 0; i < per; i++) a += v[i] > 1.5 * mean, b += v[i] > 2 * mean;
    t->s1[d] += s1, t->sq[d] += sq, t->over15[d] += a, t->over2[d] += b, f->max[d] = mx;
}

static ct_status focus_alloc(ct_focus *f, size_t count, struct sums *t)
{
    double **arrays[] = {&f->depth, &f->mean, &f->max, &f->scintillation, &f->cv, &f->above_1_5, &f->above_2,
                         &t->s1, &t->sq, &t->over15, &t->over2};
    int ok = 1;
    for (size_t i = 0; i < sizeof arrays / sizeof *arrays; i++) ok &= (*arrays[i] = calloc(count + 1, sizeof(double))) != NULL;
    return ok ? CT_OK : ct_fail(CT_ENOMEM, "focus: out of memory");
}

static void sums_free(struct sums *t) { free(t->s1), free(t->sq), free(t->over15), free(t->over2); }

ct_status ct_focus_read_aperture(const char *path, double aperture, ct_focus *f)
{
    memset(f, 0, sizeof *f);
    if (!ct_path_has_extension(path, ".npy"))
        CT_FAIL(CT_EINVAL, "%s: focusing curves are read from a .npy table or slice (accepted: .npy; a build "
                "writes one beside its other outputs with -o NAME.npy)", path);
    if (!(aperture >= 0) || !isfinite(aperture)) CT_FAIL(CT_EINVAL, "aperture %g m: accepted > 0 (0: none)", aperture);
    char *side = ct_path_with_suffix(path, ".json"), *text = side ? slurp(side) : NULL;
    free(side);
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        free(text);
        CT_FAIL(CT_ENOENT, "%s: cannot open: %s", path, strerror(errno));
    }
    ct_npy_header h;
    struct sums t = {0};
    struct collector col = {0};
    double *slice = NULL;
    ct_status st = ct_npy_read_header(path, fp, &h);
    int animated = st == CT_OK && h.ndim == 4 && h.dims[2] == h.dims[3];  /* [frame][depth][y][x] */
    if (st == CT_OK && (h.ndim < 2 || (h.ndim > 3 && !animated) || h.fortran))
        st = ct_fail(CT_EFORMAT, "%s: focusing curves need a mono C-order table [depth][y][x], animation "
                     "[frame][depth][y][x] or section [depth][x]", path);
    int first = animated ? 1 : 0;  /* the depth axis */
    size_t count = st == CT_OK ? h.dims[first] : 0, per = 1, frames = animated ? h.dims[0] : 1;
    for (int i = first + 1; st == CT_OK && i < h.ndim; i++) per *= h.dims[i];
    if (st == CT_OK && aperture > 0) {
        double dx = sidecar_dx(text);
        if (h.ndim - first != 3)
            st = ct_fail(CT_EINVAL, "%s: an aperture is for tables, not a vertical slice (its lines have no width)", path);
        else if (!(dx > 0))
            st = ct_fail(CT_EINVAL, "%s: an aperture needs the table's sidecar (its dx)", path);
        else if (aperture < dx)
            st = ct_fail(CT_EINVAL, "aperture %g m is smaller than a pixel (dx %g m): accepted >= dx", aperture, dx);
        else
            st = collector_make(&col, h.dims[first + 1], aperture / 2 / dx);
    }
    f->count = count, f->frames = frames, f->aperture = aperture;
    if (st == CT_OK) st = focus_alloc(f, count, &t);
    if (st == CT_OK && !(slice = malloc(per * sizeof *slice))) st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
    int swap = st == CT_OK ? ct_npy_needs_swap(&h) : 0;
    unsigned char b[8];
    for (size_t k = 0; k < frames * count && st == CT_OK; k++) {
        for (size_t i = 0; i < per && st == CT_OK; i++) {
            if (fread(b, 1, (size_t)h.width, fp) != (size_t)h.width) st = ct_fail(CT_EFORMAT, "%s: truncated", path);
            else slice[i] = ct_npy_decode(b, h.width, swap);
        }
        if (st != CT_OK) break;
        if (col.n) collect(&col, slice);
        add_slice(slice, per, k % count, &t, f, k < count);
    }
    for (size_t d = 0; d < count && st == CT_OK; d++) {
        double values = (double)per * (double)frames, mean = t.s1[d] / values;
        f->mean[d] = mean;
        f->scintillation[d] = mean != 0 ? (t.sq[d] / values) / (mean * mean) - 1 : 0;
        f->cv[d] = sqrt(fmax(0, f->scintillation[d]));
        f->above_1_5[d] = t.over15[d] / values, f->above_2[d] = t.over2[d] / values;
        f->depth[d] = (double)d;
    }
    free(slice);
    sums_free(&t);
    collector_free(&col);
    fclose(fp);
    if (st == CT_OK) {
        f->depths_known = count > 0 && sidecar_depths(text, f->depth, count) == count;
        find_focus(f);
    } else {
        ct_focus_free(f);
    }
    free(text);
    return st;
}

ct_status ct_focus_read(const char *path, ct_focus *f) { return ct_focus_read_aperture(path, 0, f); }

