/*
 * read_png.c -- any PNG decoded with libpng, for `caustab info` and PNG
 * height maps: gray, gray + alpha, RGB, RGBA or a palette (expanded to
 * RGB, its transparency to alpha), 1 to 16 bits (as 8 or 16), interlaced
 * or not, with what the file says of its encoding (sRGB, gAMA) and its
 * text chunks.
 */
#include "read/png.h"
#include "core/base.h"

#include <errno.h>
#include <png.h>
#include <stdlib.h>
#include <string.h>

/* Lives on the heap: after a longjmp out of libpng, only memory reached
 * through an unmodified pointer is reliable. */
struct reader {
    char message[200];
    unsigned char *rows;  /* the whole image as libpng delivers it */
    unsigned char **row;
};

static void error_fn(png_structp png, png_const_charp msg)
{
    struct reader *r = png_get_error_ptr(png);
    snprintf(r->message, sizeof r->message, "%s", msg);
    png_longjmp(png, 1);
}

static void warning_fn(png_structp png, png_const_charp msg) { (void)png, (void)msg; }

static const char *color_name(int type)
{
    static const struct { int type; const char *name; } names[] = {
        {PNG_COLOR_TYPE_GRAY, "gray"}, {PNG_COLOR_TYPE_GRAY_ALPHA, "gray + alpha"}, {PNG_COLOR_TYPE_RGB, "RGB"},
        {PNG_COLOR_TYPE_RGB_ALPHA, "RGBA"}, {PNG_COLOR_TYPE_PALETTE, "palette"},
    };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (names[i].type == type) return names[i].name;
    return "?";
}

/* "key: value" lines of the text chunks into img->text. */
static void read_text(png_structp png, png_infop info, ct_png_image *img)
{
    png_textp text = NULL;
    int count = png_get_text(png, info, &text, NULL);
    size_t len = 0;
    for (int i = 0; i < count; i++) len += strlen(text[i].key) + 2 + (text[i].text ? strlen(text[i].text) : 0) + 1;
    if (!count || !(img->text = malloc(len + 1))) return;
    size_t at = 0;
    for (int i = 0; i < count; i++)
        at += (size_t)sprintf(img->text + at, "%s: %s\n", text[i].key, text[i].text ? text[i].text : "");
}

/* The transforms to 8 or 16 bits a sample, palettes to RGB(A). */
static void set_transforms(png_structp png, png_infop info)
{
    int type = png_get_color_type(png, info), bits = png_get_bit_depth(png, info);
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (type == PNG_COLOR_TYPE_GRAY && bits < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
}

static void decode(png_structp png, png_infop info, struct reader *r, ct_png_image *img)
{
    size_t stride = png_get_rowbytes(png, info);
    for (size_t j = 0; j < img->h; j++) r->row[j] = r->rows + j * stride;
    png_read_image(png, r->row);
    png_read_end(png, info);
    int sixteen = png_get_bit_depth(png, info) == 16;
    size_t count = img->w * img->channels;
    img->max = sixteen ? 65535 : 255;
    for (size_t j = 0; j < img->h; j++) {
        const unsigned char *p = r->row[j];
        uint16_t *out = img->samples + j * count;
        for (size_t i = 0; i < count; i++) out[i] = sixteen ? (uint16_t)(p[2 * i] << 8 | p[2 * i + 1]) : p[i];
    }
}

/* Reads the header and checks the size; allocates the buffers. */
static ct_status start(const char *path, png_structp png, png_infop info, size_t max_side, struct reader *r,
                       ct_png_image *img)
{
    png_read_info(png, info);
    img->w = png_get_image_width(png, info), img->h = png_get_image_height(png, info);
    img->bits = png_get_bit_depth(png, info);
    img->color = color_name(png_get_color_type(png, info));
    img->srgb = png_get_valid(png, info, PNG_INFO_sRGB) != 0;
    double gamma = 0;
    if (png_get_gAMA(png, info, &gamma)) img->gamma = gamma;
    if (img->w > max_side || img->h > max_side)
        CT_FAIL(CT_EFORMAT, "%s: %zu x %zu pixels: accepted up to %zu per side", path, img->w, img->h, max_side);
    set_transforms(png, info);
    img->channels = png_get_channels(png, info);
    size_t stride = png_get_rowbytes(png, info);
    r->rows = malloc(stride * img->h);
    r->row = malloc(img->h * sizeof *r->row);
    img->samples = malloc(img->w * img->h * img->channels * sizeof *img->samples);
    if (!r->rows || !r->row || !img->samples) CT_FAIL(CT_ENOMEM, "%s: out of memory for %zu x %zu pixels", path, img->w, img->h);
    return CT_OK;
}

ct_status ct_png_read(const char *path, size_t max_side, ct_png_image *img)
{
    memset(img, 0, sizeof *img);
    FILE *fp = fopen(path, "rb");
    if (!fp) CT_FAIL(CT_ENOENT, "%s: cannot open: %s", path, strerror(errno));
    struct reader *r = calloc(1, sizeof *r);
    png_structp png = r ? png_create_read_struct(PNG_LIBPNG_VER_STRING, r, error_fn, warning_fn) : NULL;
    png_infop info = png ? png_create_info_struct(png) : NULL;
    ct_status st = info ? CT_OK : ct_fail(CT_ENOMEM, "%s: out of memory", path);
    if (st == CT_OK && setjmp(png_jmpbuf(png))) {
        st = ct_fail(CT_EFORMAT, "%s: not a readable PNG: %s", path, r->message);
    } else if (st == CT_OK) {
        png_init_io(png, fp);
        st = start(path, png, info, max_side, r, img);
        if (st == CT_OK) {
            decode(png, info, r, img);
            read_text(png, info, img);
        }
    }
    if (png) png_destroy_read_struct(&png, info ? &info : NULL, NULL);
    if (r) free(r->rows), free(r->row), free(r);
    fclose(fp);
    if (st != CT_OK) ct_png_image_free(img);
    return st;
}

void ct_png_image_free(ct_png_image *img)
{
    free(img->samples), free(img->text);
    img->samples = NULL, img->text = NULL;
}
