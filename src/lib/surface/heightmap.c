/*
 * heightmap.c -- height fields from files: NumPy .npy (2D, square,
 * float32/float64 of either byte order, C or Fortran order), OpenEXR
 * (scanline, the channel Y, the only channel or R; HALF, FLOAT or UINT; in
 * meters, like .npy) and PNG (1 to 16 bits; value / max * scale meters;
 * RGB as the luminance of its samples, alpha ignored). Row j is y = j*dx, x fastest, the same layout as the tables
 * (an EXR's top row is row 0). Every rejection names the file and the reason.
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "core/buffers.h"
#include "read/npy.h"
#include "read/exr.h"
#include "read/png.h"
#include "core/base.h"
#include "caustab/io.h"  /* ct_path_has_extension */
#include "caustab/surface.h"
#include "caustab/unstable.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

/* ------------------------------------------------------------------ npy */

static ct_status read_npy_data(const char *path, FILE *fp, const ct_npy_header *h, double *out)
{
    int swap = ct_npy_needs_swap(h);
    size_t rows = h->dims[0], cols = h->dims[1];
    size_t count = rows * cols, width = (size_t)h->width;
    unsigned char *raw = ct_alloc_big(count * width);
    if (!raw) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    size_t got = fread(raw, width, count, fp);
    if (got != count) {
        ct_free_big(raw);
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
    ct_free_big(raw);
    if (st == CT_OK && fgetc(fp) != EOF) st = ct_fail(CT_EFORMAT, "%s: trailing bytes after the array", path);
    return st;
}

/* Every format's grid: square, 4 .. CT_MAX_N a side. */
static ct_status check_grid(const char *path, size_t rows, size_t cols)
{
    if (rows != cols)
        CT_FAIL(CT_EFORMAT, "%s: heightmap must be square, this one is %zu x %zu (rows x columns)", path, rows, cols);
    if (rows < 4 || rows > CT_MAX_N)
        CT_FAIL(rows > CT_MAX_N ? CT_ELIMIT : CT_EFORMAT, "%s: heightmap side %zu: accepted 4 .. %d", path, rows,
                CT_MAX_N);
    return CT_OK;
}

static ct_status load_npy(const char *path, FILE *fp, double **heights, size_t *n)
{
    ct_npy_header h;
    CT_TRY(ct_npy_read_header(path, fp, &h));
    if (h.ndim != 2)
        CT_FAIL(CT_EFORMAT, "%s: heightmap must be a 2D array, this one has %d dimensions", path, h.ndim);
    CT_TRY(check_grid(path, h.dims[0], h.dims[1]));
    double *out = ct_alloc_big(h.dims[0] * h.dims[1] * sizeof *out);  /* free() frees it */
    if (!out) CT_FAIL(CT_ENOMEM, "%s: out of memory for %zu x %zu heights", path, h.dims[0], h.dims[1]);
    ct_status st = read_npy_data(path, fp, &h, out);
    if (st != CT_OK) {
        ct_free_big(out);
        return st;
    }
    *heights = out;
    *n = h.dims[0];
    return CT_OK;
}

/* ------------------------------------------------------------------ png */

/* Rec. 709 luma weights: an RGB height map is read as the luminance of its
 * stored samples (a gray one saved as RGB, whose three samples are equal,
 * as that gray exactly). */
static const double luma[3] = {0.2126, 0.7152, 0.0722};

/* Gray (1 or 2 channels: alpha ignored) or RGB(A) as luminance, 0..1. */
static double png_height(const ct_png_image *img, size_t pixel)
{
    const uint16_t *p = img->samples + pixel * img->channels;
    if (img->channels < 3 || (p[0] == p[1] && p[1] == p[2])) return p[0] / (double)img->max;
    return (luma[0] * p[0] + luma[1] * p[1] + luma[2] * p[2]) / (double)img->max;
}

static ct_status load_png(const char *path, double scale, double **heights, size_t *n)
{
    ct_png_image img;
    ct_status st = ct_png_read(path, CT_MAX_N, &img);
    if (st == CT_OK) st = check_grid(path, img.h, img.w);
    double *out = st == CT_OK ? ct_alloc_big(img.w * img.h * sizeof *out) : NULL;
    if (st == CT_OK && !out) st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
    for (size_t i = 0; st == CT_OK && i < img.w * img.h; i++) out[i] = png_height(&img, i) * scale;
    if (st == CT_OK) *heights = out, *n = img.w;
    else ct_free_big(out);
    ct_png_image_free(&img);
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
    if (st == CT_OK) st = check_grid(path, h, w);
    double *out = st == CT_OK ? ct_alloc_big(w * h * sizeof *out) : NULL;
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
        ct_free_big(out);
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
    struct stat sb;
    if (fstat(fileno(fp), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        fclose(fp);
        CT_FAIL(CT_EINVAL, "%s: a directory, not a heightmap file (accepted: .npy, .exr or .png files)", path);
    }
    ct_status st = is_png ? load_png(path, height_scale, heights, n)  /* libpng reads it by name */
                 : is_exr ? load_exr(path, heights, n)  /* OpenEXR opens it by name */
                          : load_npy(path, fp, heights, n);
    fclose(fp);
    return st;
}
