/*
 * write_png.c -- 16-bit grayscale (colour tables: RGB) PNG previews with
 * gAMA 1.0 (linear, so POV-Ray and viewers do not apply an sRGB curve).
 * A slice is tone mapped as I * 2^exposure / white, clipped to 1, where
 * white is the P-th percentile of its values (every channel) or, given
 * (png_white: an animation's, from frame 1), its depth's.
 * For -o NAME.png of one depth: the texture itself, NAME.png (a still) or
 * NAME.FFFF.png (frame FFFF from 1: the sequence a compositor loads as
 * NAME.####.png). Of several depths: one image per depth, NAME.dDDDD.png
 * (NAME.FFFF.dDDDD.png), and for a still a contact sheet of the depth
 * stack, NAME.sheet.png (an animation's, NAME.sheet.FFFF.png, when asked:
 * png_sheet; no pattern of the slices picks them up), like Figure 1 of Stam's paper: thumbnails (box-filtered to <= 256
 * px) left to right, top to bottom, each labelled with its depth in
 * meters. --png-bits 8 and --png-encoding srgb change the slices' samples
 * (the sheet stays 16-bit linear). A still's images appear together at the
 * end, an animation's frame by frame.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/files.h"
#include "io/blob.h"
#include "io/writer.h"
#include "core/text.h"
#include "core/base.h"

#include <errno.h>
#include <math.h>
#include <zlib.h>
#include <stdlib.h>
#include <string.h>

#define THUMB_MAX 256
#define GAP 6
#define LABEL 14
#define GLYPH_W 5
#define GLYPH_H 7

/* 5x7 glyphs, one row per byte, bit 4 = leftmost column. */
static const struct { char c; unsigned char rows[GLYPH_H]; } glyphs[] = {
    {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},
    {'2', {14, 17, 1, 2, 4, 8, 31}},     {'3', {30, 1, 1, 14, 1, 1, 30}},
    {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
    {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},
    {'8', {14, 17, 17, 14, 17, 17, 14}}, {'9', {14, 17, 17, 15, 1, 2, 12}},
    {'.', {0, 0, 0, 0, 0, 12, 12}},      {'m', {0, 0, 26, 21, 21, 21, 21}},
    {'-', {0, 0, 0, 31, 0, 0, 0}},       {'e', {0, 0, 14, 17, 31, 16, 14}},
    {'+', {0, 4, 4, 31, 4, 4, 0}},
};

struct sheet {
    size_t thumb, factor, cols, rows, width, height, channels;
    uint16_t *pixels;  /* width x height x channels */
};

struct pngw {
    const ct_table_info *info;
    const char *path;
    ct_fileset *files;
    ct_blob own;        /* a slice encoded here (png_slice), then the sheet */
    struct sheet sheet;
};

/* ------------------------------------------------------------ encoding */

/* PNG is written here, not by libpng (which reads the height maps): one
 * fixed filter, Paeth, instead of libpng's five-filter search, and for the
 * slices deflate blocks of Huffman-coded literals (deflate.c) instead of
 * zlib's string matching. The bits of a caustic image are mostly noise to
 * deflate: zlib's run-length strategy at level 1 was already 2-3x faster
 * than libpng's defaults with files 1-2% smaller, its Huffman-only
 * strategy gives the same sizes as run lengths on the slices, and the
 * literal coder halves the PNG writer's thread time again (pixels
 * identical, files within 0.3%). */
#define BLOCK_BYTES 32768  /* rows of filtered bytes per deflate block, at most */

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16), p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* The chunk that starts at `at` in blob (its length and type, then its
 * data, up to the blob's end): its length written in, its CRC-32 of type
 * and data appended. */
static int close_chunk(ct_blob *blob, size_t at)
{
    size_t len = blob->size - at - 8;
    if (len > 0x7fffffff) return -1;  /* PNG's limit for a chunk */
    put32(blob->data + at, (uint32_t)len);
    unsigned char crc[4];
    put32(crc, (uint32_t)crc32_z(0L, blob->data + at + 4, len + 4));
    return ct_blob_append(blob, crc, 4);
}

/* Appends the head of a chunk of the type (its length written when it is
 * closed). */
static int open_chunk(ct_blob *blob, const char type[4])
{
    unsigned char head[8] = {0};
    memcpy(head + 4, type, 4);
    return ct_blob_append(blob, head, 8);
}

/* Appends a chunk: length, type, data, CRC-32 of type and data. */
static int put_chunk(ct_blob *blob, const char type[4], const unsigned char *data, size_t len)
{
    size_t at = blob->size;
    return open_chunk(blob, type) || (len && ct_blob_append(blob, data, len)) || close_chunk(blob, at);
}

/* PNG's Paeth predictor with p = a + b - c, as selects (the loop below
 * vectorizes: no byte waits on a filtered one). */
static inline int paeth(int a, int b, int c)
{
    int pa = abs(b - c), pb = abs(a - c), pc = abs(a + b - 2 * c);  /* |p - a|, |p - b|, |p - c| */
    int bc = pb <= pc ? b : c;
    return pa <= pb && pa <= pc ? a : bc;
}

/* out[0] = 4 (Paeth), out[1..len] the filtered bytes of cur; prev is the
 * row above (zeros for the first), bpp the bytes per pixel. */
CT_HOT static void filter_paeth(const unsigned char *restrict cur, const unsigned char *restrict prev, size_t len, size_t bpp,
                         unsigned char *restrict out)
{
    out[0] = 4;
    for (size_t i = 0; i < bpp && i < len; i++) out[1 + i] = (unsigned char)(cur[i] - prev[i]);  /* a = c = 0 */
    for (size_t i = bpp; i < len; i++)
        out[1 + i] = (unsigned char)(cur[i] - paeth(cur[i - bpp], prev[i], prev[i - bpp]));
}

/* Row j of the image as PNG bytes (16-bit samples big-endian). */
static void raw_row(const uint16_t *px16, const uint8_t *px8, size_t j, size_t samples, unsigned char *row)
{
    if (px8) {
        memcpy(row, px8 + j * samples, samples);
        return;
    }
    const uint16_t *p = px16 + j * samples;
    for (size_t i = 0; i < samples; i++) row[2 * i] = (unsigned char)(p[i] >> 8), row[2 * i + 1] = (unsigned char)p[i];
}

/* Row j of a w x h image of c channels, filtered into out (1 + its
 * bytes); rows[0] holds row j - 1's raw bytes (zeros are taken for j = 0),
 * rows[1] is room for row j's, and the two are swapped for the next row. */
static void filter_row(const uint16_t *px16, const uint8_t *px8, size_t w, size_t c, size_t j, unsigned char *rows[2],
                       unsigned char *out)
{
    size_t samples = w * c, len = px16 ? 2 * samples : samples;
    if (j == 0) memset(rows[0], 0, len);
    raw_row(px16, px8, j, samples, rows[1]);
    filter_paeth(rows[1], rows[0], len, px16 ? 2 * c : c, out);
    unsigned char *t = rows[0];
    rows[0] = rows[1], rows[1] = t;
}

/* Deflates the filtered rows onto the end of blob->data with zlib's
 * run-length matching at level 1, row by row (scratch: three rows). */
static int deflate_runs(ct_blob *blob, const uint16_t *px16, const uint8_t *px8, size_t w, size_t h, size_t c,
                        unsigned char *scratch)
{
    size_t len = (px16 ? 2 : 1) * w * c;
    unsigned char *rows[2] = {scratch, scratch + len}, *out = scratch + 2 * len;
    z_stream z;
    memset(&z, 0, sizeof z);
    if (deflateInit2(&z, 1, Z_DEFLATED, 15, 8, Z_RLE) != Z_OK) return -1;
    int rc = Z_OK;
    for (size_t j = 0; j <= h && (rc == Z_OK || rc == Z_BUF_ERROR); j++) {
        int flush = j == h ? Z_FINISH : Z_NO_FLUSH;
        if (j < h) filter_row(px16, px8, w, c, j, rows, out);
        z.next_in = out, z.avail_in = j < h ? (uInt)(len + 1) : 0;
        do {
            if (ct_blob_reserve((void **)&blob->data, &blob->cap, blob->size + len + 64) != 0) {
                deflateEnd(&z);
                return -1;
            }
            z.next_out = blob->data + blob->size, z.avail_out = (uInt)(blob->cap - blob->size);
            rc = deflate(&z, flush);
            blob->size = blob->cap - z.avail_out;
        } while (z.avail_out == 0 || (flush == Z_FINISH && rc == Z_OK));
    }
    deflateEnd(&z);
    return rc == Z_STREAM_END ? 0 : -1;
}

/* Deflates the filtered rows onto the end of blob->data as Huffman-coded
 * literals (deflate.c), in blocks of whole rows: every row filtered into
 * scratch first (two raw rows, then h rows of 1 + the row's bytes). */
static int deflate_literals(ct_blob *blob, const uint16_t *px16, const uint8_t *px8, size_t w, size_t h, size_t c,
                            unsigned char *scratch)
{
    size_t len = (px16 ? 2 : 1) * w * c;
    unsigned char *rows[2] = {scratch, scratch + len}, *filtered = scratch + 2 * len;
    for (size_t j = 0; j < h; j++) filter_row(px16, px8, w, c, j, rows, filtered + j * (len + 1));
    size_t block_rows = BLOCK_BYTES / (len + 1) ? BLOCK_BYTES / (len + 1) : 1;
    return ct_deflate_literals(blob, filtered, h * (len + 1), block_rows * (len + 1));
}

/* A tEXt chunk per key and value of text (key, value, key, value, ...,
 * NULL; Latin-1, keys of 1 to 79 characters). */
static int put_text(ct_blob *blob, const char *const *text)
{
    for (size_t i = 0; text && text[i] && text[i + 1]; i += 2) {
        size_t k = strlen(text[i]), v = strlen(text[i + 1]);
        unsigned char buf[512];
        if (k == 0 || k > 79 || k + 1 + v > sizeof buf) continue;
        memcpy(buf, text[i], k + 1);
        memcpy(buf + k + 1, text[i + 1], v);
        if (put_chunk(blob, "tEXt", buf, k + 1 + v)) return -1;
    }
    return 0;
}

/* The encoder's scratch for a w x h image of c channels (16-bit at most):
 * two raw rows and every filtered row (literals) or one (run lengths). */
static size_t png_scratch_bytes(size_t w, size_t h, size_t c, int literal)
{
    return 2 * (2 * w * c) + (literal ? h : 1) * (2 * w * c + 1);
}

/* Encodes a gray (channels 1) or RGB (3) image, interleaved, into
 * blob->data (what names it in messages): 16-bit (px16) or 8-bit (px8)
 * samples, linear (gAMA 1.0) or sRGB-encoded (the sRGB, gAMA and cHRM
 * chunks libpng writes for sRGB), with text chunks (put_text; NULL: none),
 * its rows deflated as literals (a slice) or with zlib's run lengths (the
 * contact sheet and the other whole images, whose flat margins and labels
 * repeat: 6% smaller so, and streamed row by row). scratch is
 * png_scratch_bytes(w, h, c, literal) bytes. */
static ct_status png_encode_as(ct_blob *blob, const char *what, const uint16_t *px16, const uint8_t *px8, size_t w,
                               size_t h, size_t c, int srgb, const char *const *text, int literal,
                               unsigned char *scratch)
{
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    static const uint32_t srgb_chrm[8] = {31270, 32900, 64000, 33000, 30000, 60000, 15000, 6000};
    unsigned char ihdr[13], gama[4], chrm[32], intent = 0;
    put32(ihdr, (uint32_t)w), put32(ihdr + 4, (uint32_t)h);
    ihdr[8] = px16 ? 16 : 8, ihdr[9] = c == 3 ? 2 : 0, ihdr[10] = ihdr[11] = ihdr[12] = 0;
    put32(gama, srgb ? 45455 : 100000);
    for (int i = 0; i < 8; i++) put32(chrm + 4 * i, srgb_chrm[i]);
    blob->size = 0;
    int bad = ct_blob_append(blob, signature, 8) || put_chunk(blob, "IHDR", ihdr, 13) ||
              (srgb && put_chunk(blob, "sRGB", &intent, 1)) || put_chunk(blob, "gAMA", gama, 4) ||
              (srgb && put_chunk(blob, "cHRM", chrm, 32)) || put_text(blob, text);
    size_t at = blob->size;  /* the rows deflated straight into the IDAT chunk, behind its head */
    bad = bad || open_chunk(blob, "IDAT") ||
          (literal ? deflate_literals : deflate_runs)(blob, px16, px8, w, h, c, scratch) || close_chunk(blob, at) ||
          put_chunk(blob, "IEND", NULL, 0);
    if (bad) CT_FAIL(CT_ENOMEM, "%s: PNG encoding: out of memory", what);
    return CT_OK;
}

/* 16-bit linear or 8-bit sRGB, the two kinds the other writers make. */
static ct_status png_encode(ct_blob *blob, const char *what, const uint16_t *px16, const uint8_t *px8, size_t w,
                            size_t h, size_t c, unsigned char *scratch)
{
    return png_encode_as(blob, what, px16, px8, w, h, c, px16 == NULL, NULL, 0, scratch);
}

/* A whole image encoded and written to tmp. */
static ct_status png_write(const char *tmp, const char *path, const uint16_t *px16, const uint8_t *px8, size_t w,
                           size_t h, size_t c)
{
    ct_blob blob = {0};
    unsigned char *row = malloc(png_scratch_bytes(w, h, c, 0));
    ct_status st = row ? png_encode(&blob, path, px16, px8, w, h, c, row) : ct_fail(CT_ENOMEM, "%s: out of memory", path);
    if (st == CT_OK) st = ct_blob_write_file(tmp, path, &blob);
    free(row);
    ct_blob_free(&blob);
    return st;
}

ct_status ct_png_write_gray16(const char *tmp, const char *path, const uint16_t *px, size_t w, size_t h)
{
    return png_write(tmp, path, px, NULL, w, h, 1);
}

ct_status ct_png_write_srgb8(const char *tmp, const char *path, const uint8_t *px, size_t w, size_t h)
{
    return png_write(tmp, path, NULL, px, w, h, 3);
}

/* --------------------------------------------------------- tone mapping */


/* A float's bits as an unsigned integer in the floats' order (negative
 * numbers reversed below the positive ones; -0 just below +0). */
static inline uint32_t ordered_bits(float x)
{
    uint32_t b;
    memcpy(&b, &x, sizeof b);
    return b & 0x80000000u ? ~b : b | 0x80000000u;
}

/* The k-th smallest of v[0..n-1] (v is reordered), by its bits' digits
 * from the top: count one digit of every candidate, keep the candidates
 * of the digit holding rank k (moved to the front), repeat. Three passes
 * of 11, 11 and 10 bits, each over fewer values: linear, and the counts
 * stay in L1 (Hoare's selection took 0.6 ms of a 512^2 slice's PNG). */
static float select_kth(float *v, size_t n, size_t k)
{
    static const unsigned shift[3] = {21, 10, 0}, width[3] = {11, 11, 10};
    uint32_t prefix = 0;  /* the digits chosen so far, in place */
    for (int pass = 0; pass < 3; pass++) {
        uint32_t count[2048] = {0}, mask = (1u << width[pass]) - 1, high = pass ? ~0u << shift[pass - 1] : 0;
        size_t kept = 0;
        for (size_t i = 0; i < n; i++) {  /* the candidates: the digits above this one equal prefix's */
            uint32_t b = ordered_bits(v[i]);
            if ((b & high) != prefix) continue;
            v[kept++] = v[i];
            count[(b >> shift[pass]) & mask]++;
        }
        n = kept;
        uint32_t digit = 0;
        while (k >= count[digit]) k -= count[digit++];
        prefix |= digit << shift[pass];
    }
    for (size_t i = 0; i < n; i++)
        if (ordered_bits(v[i]) == prefix) return v[i];
    return v[0];  /* not reached: rank k is among the candidates */
}

float ct_percentile(float *v, size_t n, double pct)
{
    size_t k = (size_t)fmin((double)(n - 1), floor(pct / 100.0 * (double)(n - 1) + 0.5));
    return select_kth(v, n, k);
}

double ct_png_white(const ct_table_info *info, const void *slice, float *sorted)
{
    size_t count = info->out_n * info->out_n * ct_info_channels(info);
    for (size_t i = 0; i < count; i++) sorted[i] = (float)ct_slice_value(info, slice, i);
    double q = ct_percentile(sorted, count, ct_png_percentile(&info->options));
    return q > 0 ? q : 1.0;
}

/* The slice of depth d as 16-bit pixels: I * 2^exposure / white, clipped
 * to [0, 1]; returns white. sorted is count floats of scratch. */
static double tone_map(const ct_table_info *info, size_t depth, const void *slice, float *sorted, uint16_t *image)
{
    size_t count = info->out_n * info->out_n * ct_info_channels(info);
    const double *given = info->options.png_white;
    double white = given ? given[depth] : ct_png_white(info, slice, sorted);
    double gain = exp2(info->options.png_exposure) / white * 65535.0;
    for (size_t i = 0; i < count; i++) {
        double v = ct_slice_value(info, slice, i) * gain;
        v = v > 65535.0 ? 65535.0 : v > 0 ? v : 0.0;  /* NaN -> 0 */
        image[i] = (uint16_t)ct_round_even(v);
    }
    return white;
}

double ct_srgb_encode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055; }

/* The 16-bit linear image as the slices' samples: sRGB-encoded and/or 8
 * bits if asked, in place (8-bit samples into the first count bytes). */
static void encode_samples(const ct_output_options *op, uint16_t *image, size_t count)
{
    uint8_t *px8 = (uint8_t *)image;
    for (size_t i = 0; i < count; i++) {
        double v = image[i] / 65535.0;
        if (op->png_srgb) v = ct_srgb_encode(v);
        if (op->png_bits == 8) px8[i] = (uint8_t)ct_round_even(v * 255.0);  /* i bytes behind: never ahead */
        else image[i] = (uint16_t)ct_round_even(v * 65535.0);
    }
}

/* ------------------------------------------------------------ the sheet */

/* Of several depths: a still's sheet by default, an animation's when asked
 * (its frames' sheets would otherwise mix with a texture sequence). */
static int wants_sheet(const ct_table_info *info)
{
    int sheet = info->options.png_sheet;
    return info->depth_count > 1 && (sheet > 0 || (sheet == 0 && !info->animated));
}

static void sheet_layout(struct sheet *sh, size_t n, size_t depths, size_t channels)
{
    sh->channels = channels;
    sh->factor = (n + THUMB_MAX - 1) / THUMB_MAX;
    sh->thumb = (n + sh->factor - 1) / sh->factor;
    sh->cols = (size_t)ceil(sqrt((double)depths));
    sh->rows = (depths + sh->cols - 1) / sh->cols;
    sh->width = sh->cols * (sh->thumb + GAP) + GAP;
    sh->height = sh->rows * (sh->thumb + GAP + LABEL) + GAP;
}

static void draw_text(struct sheet *sh, size_t x0, size_t y0, const char *text)
{
    for (size_t c = 0; text[c]; c++)
        for (size_t g = 0; g < sizeof glyphs / sizeof glyphs[0]; g++) {
            if (glyphs[g].c != text[c]) continue;
            for (size_t r = 0; r < GLYPH_H; r++)
                for (size_t b = 0; b < GLYPH_W; b++) {
                    size_t x = x0 + c * (GLYPH_W + 1) + b, y = y0 + r;
                    if ((glyphs[g].rows[r] >> (GLYPH_W - 1 - b)) & 1 && x < sh->width && y < sh->height)
                        for (size_t k = 0; k < sh->channels; k++) sh->pixels[(y * sh->width + x) * sh->channels + k] = 65535;
                }
        }
}

/* The tone-mapped slice box-filtered to thumb x thumb (the sheet's cell). */
static void thumbnail(const struct sheet *sh, size_t n, const uint16_t *image, uint16_t *thumb)
{
    size_t f = sh->factor, c = sh->channels;
    for (size_t ty = 0; ty < sh->thumb; ty++)
        for (size_t tx = 0; tx < sh->thumb; tx++)
            for (size_t k = 0; k < c; k++) {
                double sum = 0;
                size_t count = 0;
                for (size_t j = ty * f; j < ty * f + f && j < n; j++)
                    for (size_t i = tx * f; i < tx * f + f && i < n; i++) sum += image[(j * n + i) * c + k], count++;
                thumb[(ty * sh->thumb + tx) * c + k] = (uint16_t)ct_round_even(sum / (double)count);
            }
}

/* Puts depth's thumbnail into its cell and labels it. */
static void sheet_add(struct pngw *s, size_t depth, const uint16_t *thumb)
{
    struct sheet *sh = &s->sheet;
    size_t c = sh->channels, cx = GAP + (depth % sh->cols) * (sh->thumb + GAP);
    size_t cy = GAP + (depth / sh->cols) * (sh->thumb + GAP + LABEL);
    for (size_t ty = 0; ty < sh->thumb; ty++)
        memcpy(sh->pixels + ((cy + ty) * sh->width + cx) * c, thumb + ty * sh->thumb * c, sh->thumb * c * sizeof *thumb);
    char label[32];
    snprintf(label, sizeof label, "%.4g m", s->info->depths[depth]);
    draw_text(sh, cx, cy + sh->thumb + 3, label);
}

/* ------------------------------------------------------------ interface */

static void png_destroy(void *state)
{
    struct pngw *s = state;
    if (!s) return;
    ct_blob_free(&s->own);
    free(s->sheet.pixels);
    free(s);
}

static ct_status png_open(const char *path, const ct_table_info *info, ct_fileset *files, void **state)
{
    if (info->out_n > 0x7fffffff / 2) CT_FAIL(CT_ELIMIT, "%s: N = %zu is too large for PNG", path, info->out_n);
    int bits = info->options.png_bits;
    if (bits && bits != 8 && bits != 16) CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_PNG_BITS, "png_bits %d: accepted 8 or 16", bits);
    struct pngw *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    s->info = info;
    s->path = path;
    s->files = files;
    size_t c = ct_info_channels(info);
    sheet_layout(&s->sheet, info->out_n, info->depth_count, c);
    if (wants_sheet(info)) s->sheet.pixels = calloc(s->sheet.width * s->sheet.height * c, sizeof *s->sheet.pixels);
    if (wants_sheet(info) && !s->sheet.pixels) {
        png_destroy(s);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    }
    return *state = s, CT_OK;
}

/* A slice as the bytes of its PNG (blob->data) and its thumbnail (aux);
 * reads only the table's description, so any thread may run it. */
static ct_status png_encode_slice(const void *state, size_t frame, size_t depth, const void *slice, ct_blob *blob)
{
    const struct pngw *s = state;
    size_t n = s->info->out_n, c = ct_info_channels(s->info), count = n * n * c;
    size_t thumb_bytes = s->sheet.thumb * s->sheet.thumb * c * sizeof(uint16_t);
    /* scratch: the floats to select from, the pixels, the encoder's rows */
    size_t scratch = count * (sizeof(float) + sizeof(uint16_t)) + png_scratch_bytes(n, n, c, 1);
    if (ct_blob_reserve(&blob->scratch, &blob->scratch_cap, scratch) != 0 ||
        ct_blob_reserve(&blob->aux, &blob->aux_cap, thumb_bytes) != 0)
        CT_FAIL(CT_ENOMEM, "%s: out of memory", s->path);
    float *sorted = blob->scratch;
    uint16_t *image = (uint16_t *)(sorted + count), *row = image + count;
    const ct_table_info *in = s->info;
    double white = tone_map(in, depth, slice, sorted, image);
    if (wants_sheet(in)) thumbnail(&s->sheet, n, image, blob->aux);
    const ct_output_options *op = &in->options;
    if (op->png_srgb || op->png_bits == 8) encode_samples(op, image, count);
    /* what a sample means, for caustab info and anyone reading the file */
    char depth_m[32], frame_no[24], time_s[32], full[32];
    ct_shortest(depth_m, sizeof depth_m, in->depths[depth]);
    snprintf(frame_no, sizeof frame_no, "%zu", frame + 1);
    ct_shortest(time_s, sizeof time_s, in->times[frame]);
    snprintf(full, sizeof full, "%.9g", white / exp2(op->png_exposure));
    const char *text[] = {"Software", "caustab " CT_VERSION, "caustab.depth_m", depth_m, "caustab.frame", frame_no,
                          "caustab.time_s", time_s, "caustab.full_scale", full,
                          "caustab.samples", op->png_srgb ? "sRGB-encoded I / full_scale, clipped to 1"
                                                          : "linear: I / full_scale, clipped to 1", NULL};
    int eight = op->png_bits == 8;
    return png_encode_as(blob, s->path, eight ? NULL : image, eight ? (const uint8_t *)image : NULL, n, n, c,
                         op->png_srgb, text, 1, (unsigned char *)row);
}

static ct_status add_file(struct pngw *s, const char *suffix, const ct_blob *blob)
{
    char *path = ct_path_with_suffix(s->path, suffix), *tmp;
    if (!path) CT_FAIL(CT_ENOMEM, "%s: out of memory", s->path);
    ct_status st = ct_fileset_add(s->files, path, &tmp);
    if (st == CT_OK) st = ct_blob_write_file(tmp, path, blob);
    free(path);
    return st;
}

/* The contact sheet of a frame's depths, encoded and added to the files;
 * then cleared for the next frame. */
static ct_status write_sheet(struct pngw *s, size_t frame)
{
    char suffix[48];
    if (s->info->animated) snprintf(suffix, sizeof suffix, ".sheet.%04zu.png", frame + 1);
    else snprintf(suffix, sizeof suffix, ".sheet.png");
    struct sheet *sh = &s->sheet;
    size_t c = sh->channels;
    unsigned char *row = malloc(png_scratch_bytes(sh->width, sh->height, c, 0));
    ct_status st = row ? png_encode(&s->own, s->path, sh->pixels, NULL, sh->width, sh->height, c, row)
                       : ct_fail(CT_ENOMEM, "%s: out of memory", s->path);
    free(row);
    if (st == CT_OK) st = add_file(s, suffix, &s->own);
    if (s->info->animated) memset(sh->pixels, 0, sh->width * sh->height * c * sizeof *sh->pixels);
    return st;
}

/* Writes an encoded slice; after an animation's last depth, its contact
 * sheet (a still's waits for the finish). */
static ct_status png_slice_encoded(void *state, size_t frame, size_t depth, const ct_blob *blob)
{
    struct pngw *s = state;
    char suffix[48];
    if (s->info->depth_count == 1) {  /* a texture: NAME.png, NAME.FFFF.png */
        if (s->info->animated) snprintf(suffix, sizeof suffix, ".%04zu.png", frame + 1);
        else snprintf(suffix, sizeof suffix, ".png");
        return add_file(s, suffix, blob);
    }
    if (s->info->animated) snprintf(suffix, sizeof suffix, ".%04zu.d%04zu.png", frame + 1, depth);
    else snprintf(suffix, sizeof suffix, ".d%04zu.png", depth);
    CT_TRY(add_file(s, suffix, blob));
    if (!wants_sheet(s->info)) return CT_OK;
    sheet_add(s, depth, blob->aux);
    if (depth + 1 < s->info->depth_count) return CT_OK;
    return s->info->animated ? write_sheet(s, frame) : CT_OK;  /* a still's: at the finish */
}

static ct_status png_slice(void *state, size_t frame, size_t depth, const void *slice)
{
    struct pngw *s = state;
    CT_TRY(png_encode_slice(s, frame, depth, slice, &s->own));
    return png_slice_encoded(s, frame, depth, &s->own);
}

/* A still's contact sheet (the slices were written as they came): its
 * 0.1 s of zlib runs beside the other outputs' finishes, not before them. */
static ct_status png_finish(void *state)
{
    struct pngw *s = state;
    return wants_sheet(s->info) && !s->info->animated ? write_sheet(s, 0) : CT_OK;
}

/* ~2.3 bytes a 16-bit pixel; the contact sheet's thumbnails, and the
 * encoder's ring: 2 slots a thread, each the slice, the floats to select
 * the percentile from, the pixels, the filtered rows and the bytes. */
static void png_size(const struct ct_size_in *z, struct ct_size_out *o)
{
    o->held = z->channels * 2 * 300 * 300 * z->depths + 2 * z->threads * z->channels * z->slice * (z->value + 4 + 2 + 2 + 2);
    o->disk = z->slice * z->depths * z->frames * 2.3 * z->channels;
    o->ns_per_byte = 10.0;  /* 22 with zlib; the encoder's thread time halved (2026-12-17) */
    o->parallel = 1;
}

const struct ct_format ct_format_png = {
    .extension = ".png",
    .files_still = "NAME.dDDDD.png + NAME.sheet.png (the contact sheet, unless --png-sheet no)",
    .files_animated = "NAME.FFFF.dDDDD.png (contact sheets NAME.sheet.FFFF.png with --png-sheet yes)",
    .files_still_one = "NAME.png",
    .files_animated_one = "NAME.FFFF.png",
    .per_frame = 1,
    .open = png_open,
    .slice = png_slice,
    .encode = png_encode_slice,
    .slice_encoded = png_slice_encoded,
    .finish = png_finish,
    .destroy = png_destroy,
    .size = png_size,
    .channel_counts = 1u << 1 | 1u << 3,
    .channels_why = "is gray or RGB (1 or 3 channels)",
};
