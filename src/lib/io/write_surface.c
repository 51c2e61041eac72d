/*
 * write_surface.c -- the water that made a table (--surface-out), so a
 * scene renders the very surface whose caustics it shows and --heightmap
 * reads it back. For PATH = NAME.npy or NAME.exr, per frame (a still
 * writes NAME.ext; an animation NAME.FFFF.ext, frame FFFF from 1):
 *   NAME.ext         the heights h(x, y) [m], [y][x] as the table's rows:
 *                    .npy float64 (N, N), exact; .exr one FLOAT channel Y
 *                    (float32 heights), attributes tile, dx [m], time [s]
 *   NAME.normal.exr  the unit normal of the surface, channels R, G, B =
 *                    (n_x, n_y, n_up) = (-h_x, -h_y, 1) / |.| in the
 *                    table's axes (x across, y down the image rows, up out
 *                    of the water), from the spectral gradient; floats
 *   NAME.hf.png      the heights as a 16-bit gray image for POV-Ray's
 *                    height_field: (N + 1)^2 samples, levels over
 *                    [NAME_Base, NAME_Height_Max] (steps of ~1e-5 of the
 *                    surface's range)
 *   NAME.inc         for POV-Ray: NAME_Surface, that height_field placed
 *                    in the world (x, height, y) [m] over one tile;
 *                    NAME_Water(X0, Z0, X1, Z1, Bottom), the tiled solid
 *                    of water under it; NAME_Tile, _N, _Time,
 *                    _Height_Min, _Height_Max, _Base
 * Each frame's files appear together, under temporary names until complete.
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "core/files.h"
#include "io/writer.h"
#include "read/npy.h"
#include "surface/slopes.h"
#include "core/base.h"
#include "caustab/io.h"
#include "caustab/unstable.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

struct surface_out {
    const char *path;    /* the heights' final path, for messages */
    const double *h, *gx, *gy;
    size_t n;
    double tile, time;
};

static ct_status heights_npy(const char *tmp, const struct surface_out *s)
{
    FILE *fp = fopen(tmp, "wb");
    if (!fp) CT_FAIL(CT_EIO, "%s: cannot open: %s", s->path, strerror(errno));
    char shape[64];
    snprintf(shape, sizeof shape, "(%zu, %zu)", s->n, s->n);
    unsigned char head[128];
    size_t len = ct_npy_header_bytes(head, sizeof head, 8, shape), nn = s->n * s->n;
    int ok = fwrite(head, 1, len, fp) == len && fwrite(s->h, sizeof *s->h, nn, fp) == nn;  /* little-endian hosts */
    ok = (fclose(fp) == 0) && ok;
    if (!ok) CT_FAIL(CT_EIO, "%s: write failed", s->path);
    return CT_OK;
}

static ct_status heights_exr(const char *tmp, const struct surface_out *s)
{
    size_t nn = s->n * s->n;
    float *f = malloc(nn * sizeof *f);
    if (!f) CT_FAIL(CT_ENOMEM, "%s: out of memory", s->path);
    for (size_t i = 0; i < nn; i++) f[i] = (float)s->h[i];
    const char *names[] = {"tile", "dx", "time"};
    double values[] = {s->tile, s->tile / (double)s->n, s->time};
    const char *y[] = {"Y"};
    ct_status st = ct_exr_write_channels(tmp, s->path, s->n, s->n, f, y, 1, names, values, 3);
    free(f);
    return st;
}

static const struct {
    const char *ext;
    ct_status (*write)(const char *tmp, const struct surface_out *s);
} formats[] = {{".npy", heights_npy}, {".exr", heights_exr}};

static int format_of(const char *path)
{
    for (size_t i = 0; i < sizeof formats / sizeof formats[0]; i++)
        if (ct_path_has_extension(path, formats[i].ext)) return (int)i;
    return -1;
}

int ct_surface_format_supported(const char *path) { return format_of(path) >= 0; }

static ct_status normals_exr(const char *tmp, const char *path, const struct surface_out *s)
{
    size_t nn = s->n * s->n;
    float *f = malloc(3 * nn * sizeof *f);
    if (!f) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    for (size_t i = 0; i < nn; i++) {
        double inv = 1 / sqrt(1 + s->gx[i] * s->gx[i] + s->gy[i] * s->gy[i]);
        f[3 * i] = (float)(-s->gx[i] * inv), f[3 * i + 1] = (float)(-s->gy[i] * inv), f[3 * i + 2] = (float)inv;
    }
    const char *rgb[] = {"R", "G", "B"}, *names[] = {"tile", "time"};
    double values[] = {s->tile, s->time};
    ct_status st = ct_exr_write_channels(tmp, path, s->n, s->n, f, rgb, 3, names, values, 2);
    free(f);
    return st;
}

/* The identifier prefix of NAME.inc: NAME's base name, other characters as _. */
static void prefix_of(const char *path, char *buf, size_t size)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    size_t o = 0;
    if ((*base >= '0' && *base <= '9') && o + 2 < size) buf[o++] = 'S', buf[o++] = '_';
    for (; *base && *base != '.' && o + 1 < size; base++)
        buf[o++] = (char)(((*base >= 'a' && *base <= 'z') || (*base >= 'A' && *base <= 'Z') ||
                           (*base >= '0' && *base <= '9')) ? *base : '_');
    buf[o] = 0;
}

/* The heights as 16-bit gray, (N + 1) x (N + 1) samples (the last row and
 * column repeat the first: POV-Ray's height_field spans its image edge to
 * edge, so the tile's N cells take N + 1 samples). POV-Ray puts image row
 * r at z = 1 - r / N, so row r holds table row y = (N - r) mod N: the
 * field lies in world x = table x, z = table y. Levels span [lo, hi]. */
static ct_status heights_png(const char *tmp, const char *path, const struct surface_out *s, double lo, double hi)
{
    size_t n = s->n, side = n + 1;
    uint16_t *px = malloc(side * side * sizeof *px);
    if (!px) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    for (size_t r = 0; r < side; r++)
        for (size_t i = 0; i < side; i++) {
            double v = (s->h[((n - r) % n) * n + i % n] - lo) / (hi - lo) * 65535;
            px[r * side + i] = (uint16_t)lround(v < 0 ? 0 : v > 65535 ? 65535 : v);
        }
    ct_status st = ct_png_write_gray16(tmp, path, px, side, side);
    free(px);
    return st;
}

/* The levels of the height field: [min - margin, max]. The margin puts the
 * field's flat base below the lowest trough, so a box under it overlaps
 * the field's solid without touching the surface (and a flat surface
 * still gets a non-empty range). */
static void level_range(const struct surface_out *s, double *hmin, double *hmax, double *lo)
{
    double a = s->h[0], b = s->h[0];
    for (size_t i = 1; i < s->n * s->n; i++) a = fmin(a, s->h[i]), b = fmax(b, s->h[i]);
    *hmin = a, *hmax = b, *lo = a - fmax(0.1 * (b - a), 1e-4);
}

static ct_status pov_inc(const char *tmp, const char *path, const char *heights, const char *png,
                         const struct surface_out *s, double hmin, double hmax, double lo)
{
    FILE *fp = fopen(tmp, "w");
    if (!fp) CT_FAIL(CT_EIO, "%s: cannot open: %s", path, strerror(errno));
    char p[128];
    prefix_of(heights, p, sizeof p);
    const char *base = strrchr(png, '/');
    base = base ? base + 1 : png;
    fprintf(fp, "// caustab %s: the water surface that made the table, for POV-Ray. World (x, height, y)\n"
                "// [m]: x = table x, z = table y, y = h(x, y) up from the mean level (the table's depth 0).\n",
            CT_VERSION);
    fprintf(fp, "#declare %s_Tile = %.9g;\n#declare %s_N = %zu;\n#declare %s_Time = %.9g;\n", p, s->tile, p, s->n,
            p, s->time);
    fprintf(fp, "#declare %s_Height_Min = %.9g;\n#declare %s_Height_Max = %.9g;\n#declare %s_Base = %.9g;\n", p,
            hmin, p, hmax, p, lo);
    fprintf(fp, "// one tile: x, z in [0, %s_Tile]; solid below the surface down to %s_Base\n"
                "#declare %s_Surface = height_field { png \"%s\" smooth\n"
                "  scale <%s_Tile, %.9g, %s_Tile> translate <0, %s_Base, 0> }\n",
            p, p, p, base, p, (hmax - lo) * (65536.0 / 65535), p, p);  /* POV-Ray reads level v as v / 65536 */
    fprintf(fp, "// the water over x in [X0, X1], z in [Z0, Z1], down to y = Bottom: a solid whose top is\n"
                "// the surface, tiled; give it an interior (ior, fade) to refract and absorb\n"
                "#macro %s_Water(X0, Z0, X1, Z1, Bottom)\n"
                "  intersection {\n    merge {\n"
                "      #for (I, floor(X0 / %s_Tile), ceil(X1 / %s_Tile) - 1)\n"
                "        #for (J, floor(Z0 / %s_Tile), ceil(Z1 / %s_Tile) - 1)\n"
                "          object { %s_Surface translate <I * %s_Tile, 0, J * %s_Tile> }\n"
                "        #end\n      #end\n"
                "      box { <X0 - 1, Bottom - 1, Z0 - 1>, <X1 + 1, (%s_Base + %s_Height_Min) / 2, Z1 + 1> }\n"
                "    }\n    box { <X0, Bottom, Z0>, <X1, %s_Height_Max + 1, Z1> }\n  }\n#end\n",
            p, p, p, p, p, p, p, p, p, p, p);
    if (ferror(fp) | (fclose(fp) != 0)) CT_FAIL(CT_EIO, "%s: write failed: %s", path, strerror(errno));
    return CT_OK;
}

/* NAME.ext for a still (frame 0), NAME.FFFF.ext for frame FFFF. */
static char *frame_path(const char *path, size_t frame, const char *ext)
{
    char suffix[48];
    if (frame) snprintf(suffix, sizeof suffix, ".%04zu%s", frame, ext);
    else snprintf(suffix, sizeof suffix, "%s", ext);
    return ct_path_with_suffix(path, suffix);
}

ct_status ct_surface_write(const char *path, const double *h, size_t n, double tile, double time, size_t frame)
{
    int f = format_of(path);
    if (f < 0) CT_FAIL(CT_EINVAL, "%s: unknown surface format (accepted: .npy, .exr)", path);
    char *heights = frame_path(path, frame, formats[f].ext), *normals = frame_path(path, frame, ".normal.exr");
    char *inc = frame_path(path, frame, ".inc"), *png = frame_path(path, frame, ".hf.png");
    double *gx = malloc(n * n * sizeof *gx), *gy = malloc(n * n * sizeof *gy);
    ct_status st = heights && normals && inc && png && gx && gy ? ct_gradient(h, n, tile, gx, gy)
                                                         : ct_fail(CT_ENOMEM, "%s: out of memory", path);
    struct surface_out s = {.path = heights, .h = h, .gx = gx, .gy = gy, .n = n, .tile = tile, .time = time};
    ct_fileset files = {0};
    char *tmp;
    if (st == CT_OK && (st = ct_fileset_add(&files, heights, &tmp)) == CT_OK) st = formats[f].write(tmp, &s);
    if (st == CT_OK && (st = ct_fileset_add(&files, normals, &tmp)) == CT_OK) st = normals_exr(tmp, normals, &s);
    double hmin, hmax, lo;
    level_range(&s, &hmin, &hmax, &lo);
    if (st == CT_OK && (st = ct_fileset_add(&files, png, &tmp)) == CT_OK) st = heights_png(tmp, png, &s, lo, hmax);
    if (st == CT_OK && (st = ct_fileset_add(&files, inc, &tmp)) == CT_OK)
        st = pov_inc(tmp, inc, heights, png, &s, hmin, hmax, lo);
    if (st == CT_OK) st = ct_fileset_commit(&files);
    ct_fileset_discard(&files);
    free(heights), free(normals), free(inc), free(png), free(gx), free(gy);
    return st;
}
