/*
 * read/png.h -- the PNG reader (read_png.c), shared by `caustab info` and PNG
 * height maps (not installed).
 */
#ifndef CT_READ_PNG_H
#define CT_READ_PNG_H

#include "core/base.h"
#include <stdint.h>

typedef struct ct_png_image {
    size_t w, h, channels;  /* channels: 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA */
    int bits;               /* as stored: 1, 2, 4, 8 or 16 */
    const char *color;      /* as stored: "gray", "gray + alpha", "RGB", "RGBA", "palette" */
    int srgb;               /* an sRGB chunk */
    double gamma;           /* the gAMA chunk's file gamma (1: linear); 0 if none */
    unsigned max;           /* the largest sample: 255 or 65535 (after expansion) */
    uint16_t *samples;      /* h x w x channels, [y][x][channel], 0 .. max */
    char *text;             /* "key: value" lines of its text chunks, or NULL */
} ct_png_image;

/* Decodes path, refusing images wider or taller than max_side before
 * anything large is allocated. Errors: CT_ENOENT, CT_EFORMAT (messages
 * name path), CT_ENOMEM. Free with ct_png_image_free (also after errors). */
ct_status ct_png_read(const char *path, size_t max_side, ct_png_image *img);
void ct_png_image_free(ct_png_image *img);

#endif
