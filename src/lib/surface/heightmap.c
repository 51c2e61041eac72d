/*
 * heightmap.c -- height fields from files: NumPy .npy (2D, square,
 * float32/float64 of either byte order, C or Fortran order), OpenEXR
 * (scanline, the channel Y, the only channel or R; HALF, FLOAT or UINT; in
 * meters, like .npy) and grayscale PNG (8 or 16 bit; value / max * scale
 * meters). Row j is y = j*dx, x fastest, the same layout as the tables
 * (an EXR's top row is row 0). Every rejection names the file and the reason.
 */
#define _POSIX_C_SOURCE 200809L
#include "io/exr_io.h"

#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ------------------------------------------------------------------ npy */

static ct_status read_npy_data(const char *path, FILE *fp, const ct_npy_header *h, double *out)
{
    int swap = ct_npy_needs_swap(h);
    size_t rows = h->dims[0], cols = h->dims[1];
    size_t count = rows * cols, width = (size_t)h->width;
    unsigned char *raw = malloc(count * width);
    if (!raw) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    size_t got = fread(raw, width, count, fp);
    if (got != count) {
        free(raw);
        CT_FAIL(CT_EFORMAT, "%s: truncated: %zu of %zu values present", path, got, count);
    }
    ct_status st = CT_OK;
    for (size_t i = 0; i < count && st == CT_OK; i++) {
        const unsigned char *buf = raw + i * width;
        /* file order i -> [row][col]: C order as is, Fortran order transposed */
        size_t row = h->fortran ? i % rows : i / cols, col = h->fortran ? i / rows : i % cols;
        double v = ct_npy_decode(buf, h->width, swap);
        if (!isfinite(v))
            st = ct_fail(CT_EFORMAT, "%s: value at row %zu, column %zu is %g (must be finite)", path, row, col, v);
        out[row * cols + col] = v;
    }
    free(raw);
    if (st == CT_OK && fgetc(fp) != EOF) st = ct_fail(CT_EFORMAT, "%s: trailing bytes after the array", path);
    return st;
}

static ct_status load_npy(const char *path, FILE *fp, double **heights, size_t *n)
{
    ct_npy_header h;
    CT_TRY(ct_npy_read_header(path, fp, &h));
    if (h.ndim != 2)
        CT_FAIL(CT_EFORMAT, "%s: heightmap must be a 2D array, this one has %d dimensions", path, h.ndim);
    if (h.dims[0] != h.dims[1])
        CT_FAIL(CT_EFORMAT, "%s: heightmap must be square, this one is %zu x %zu (rows x columns)",
                path, h.dims[0], h.dims[1]);
    if (h.dims[0] < 4 || h.dims[0] > CT_MAX_N)
        CT_FAIL(h.dims[0] > CT_MAX_N ? CT_ELIMIT : CT_EFORMAT,
                "%s: heightmap side %zu: accepted 4 .. %d", path, h.dims[0], CT_MAX_N);
    double *out = malloc(h.dims[0] * h.dims[1] * sizeof *out);
    if (!out) CT_FAIL(CT_ENOMEM, "%s: out of memory for %zu x %zu heights", path, h.dims[0], h.dims[1]);
    ct_status st = read_npy_data(path, fp, &h, out);
    if (st != CT_OK) {
        free(out);
        return st;
    }
    *heights = out;
    *n = h.dims[0];
    return CT_OK;
}

/* ------------------------------------------------------------------ png */

/* Lives on the heap: after a longjmp out of libpng, only memory reached
 * through an unmodified pointer is reliable. */
struct png_ctx {
    char message[200];
    unsigned char *row;
    double *out;
};

static void png_error_fn(png_structp png, png_const_charp msg)
{
    struct png_ctx *c = png_get_error_ptr(png);
    snprintf(c->message, sizeof c->message, "%s", msg);
    png_longjmp(png, 1);
}

static void png_warning_fn(png_structp png, png_const_charp msg) { (void)png, (void)msg; }

static ct_status png_check(const char *path, png_structp png, png_infop info)
{
    png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    int depth = png_get_bit_depth(png, info), type = png_get_color_type(png, info);
    if (type != PNG_COLOR_TYPE_GRAY)
        CT_FAIL(CT_EFORMAT, "%s: heightmap PNG must be grayscale without alpha (8 or 16 bit)", path);
    if (depth != 8 && depth != 16)
        CT_FAIL(CT_EFORMAT, "%s: heightmap PNG bit depth %d: accepted 8 or 16", path, depth);
    if (w != h) CT_FAIL(CT_EFORMAT, "%s: heightmap must be square, this one is %u x %u", path, w, h);
    if (w < 4 || w > CT_MAX_N)
        CT_FAIL(CT_EFORMAT, "%s: heightmap side %u: accepted 4 .. %d", path, w, CT_MAX_N);
    if (png_get_interlace_type(png, info) != PNG_INTERLACE_NONE)
        CT_FAIL(CT_EFORMAT, "%s: interlaced PNG heightmaps are not supported", path);
    return CT_OK;
}

static void png_decode(png_structp png, struct png_ctx *c, size_t side, int depth, double scale)
{
    double max = depth == 16 ? 65535.0 : 255.0;
    for (size_t j = 0; j < side; j++) {
        png_read_row(png, c->row, NULL);
        for (size_t i = 0; i < side; i++) {
            unsigned v = depth == 16 ? (unsigned)c->row[2 * i] << 8 | c->row[2 * i + 1] : c->row[i];
            c->out[j * side + i] = v / max * scale;
        }
    }
    png_read_end(png, NULL);
}

static ct_status load_png(const char *path, FILE *fp, double scale, double **heights, size_t *n)
{
    struct png_ctx *c = calloc(1, sizeof *c);
    png_structp png = c ? png_create_read_struct(PNG_LIBPNG_VER_STRING, c, png_error_fn, png_warning_fn) : NULL;
    png_infop info = png ? png_create_info_struct(png) : NULL;
    ct_status st = info ? CT_OK : ct_fail(CT_ENOMEM, "%s: out of memory", path);
    if (st == CT_OK && setjmp(png_jmpbuf(png))) {
        st = ct_fail(CT_EFORMAT, "%s: corrupt PNG: %s", path, c->message);
    } else if (st == CT_OK) {
        png_init_io(png, fp);
        png_read_info(png, info);
        st = png_check(path, png, info);
        if (st == CT_OK) {
            size_t side = png_get_image_width(png, info);
            int depth = png_get_bit_depth(png, info);
            c->row = malloc(side * (size_t)(depth / 8));
            c->out = malloc(side * side * sizeof *c->out);
            if (!c->row || !c->out) st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
            else png_decode(png, c, side, depth, scale);
            *n = side;
        }
    }
    if (png) png_destroy_read_struct(&png, info ? &info : NULL, NULL);
    if (c) {
        free(c->row);
        if (st == CT_OK) *heights = c->out;
        else free(c->out);
        free(c);
    }
    return st;
}

/* ------------------------------------------------------------------ exr */

static ct_status load_exr(const char *path, double **heights, size_t *n)
{
    exr_context_t c;
    CT_TRY(ct_exr_open_read(path, &c));
    float *v = NULL;
    size_t w = 0, h = 0;
    const char *channel = "";
    ct_status st = ct_exr_decode_part(path, c, 0, &v, &w, &h, &channel);
    if (st == CT_OK && w != h)
        st = ct_fail(CT_EFORMAT, "%s: heightmap must be square, this one is %zu x %zu", path, w, h);
    if (st == CT_OK && w < 4) st = ct_fail(CT_EFORMAT, "%s: heightmap side %zu: accepted 4 .. %d", path, w, CT_MAX_N);
    double *out = st == CT_OK ? malloc(w * h * sizeof *out) : NULL;
    if (st == CT_OK && !out) st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
    for (size_t i = 0; st == CT_OK && i < w * h; i++) {
        if (!isfinite(v[i]))
            st = ct_fail(CT_EFORMAT, "%s: channel %s at row %zu, column %zu is %g (must be finite)", path, channel,
                         i / w, i % w, (double)v[i]);
        out[i] = v[i];
    }
    exr_finish(&c);
    free(v);
    if (st != CT_OK) {
        free(out);
        return st;
    }
    *heights = out;
    *n = w;
    return CT_OK;
}

/* ------------------------------------------------------------ interface */

ct_status ct_heightmap_load(const char *path, double height_scale, double **heights, size_t *n)
{
    *heights = NULL;
    *n = 0;
    int is_png = ct_path_has_extension(path, ".png"), is_npy = ct_path_has_extension(path, ".npy");
    int is_exr = ct_path_has_extension(path, ".exr");
    if (!is_png && !is_npy && !is_exr)
        CT_FAIL(CT_EFORMAT, "%s: heightmap must be .npy, .exr or .png", path);
    if (is_png && (!(height_scale > 0) || !isfinite(height_scale)))
        CT_FAIL(CT_EINVAL, "height scale %g m: must be > 0 for a PNG heightmap", height_scale);
    FILE *fp = fopen(path, "rb");
    if (!fp) CT_FAIL(CT_ENOENT, "%s: cannot open: %s", path, strerror(errno));
    ct_status st = is_png ? load_png(path, fp, height_scale, heights, n)
                 : is_exr ? load_exr(path, heights, n)  /* OpenEXR opens it by name */
                          : load_npy(path, fp, heights, n);
    fclose(fp);
    return st;
}
