/*
 * write_df3.c -- POV-Ray density files. A df3 is three big-endian uint16
 * (nx, ny, nz) and then big-endian 8- or 16-bit voxels, x fastest, then y,
 * then z; POV-Ray maps them to 0..1 over the unit cube. Here x, y are the
 * tile and z is the depth index, so the depths must be uniformly spaced.
 * Voxels are I / max(I) over the whole table (every frame: one scale, so
 * an animation does not flicker; for a colour table I is its luminance, as
 * a df3 holds one value per voxel); as the maximum is known only at the
 * end, slices stream as floats into an unlinked scratch file beside the
 * output and are quantized at finish (memory stays O(N^2)). Files, for -o NAME.df3:
 *   NAME.df3 (still) or NAME.FFFF.df3 (frame FFFF from 1), and NAME.inc,
 * the include (pov_include.c) that declares the scale, dimensions and
 * extent in meters.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/files.h"
#include "io/writer.h"
#include "core/base.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct df3 {
    const ct_table_info *info;
    const char *path;
    int bits;
    FILE *scratch;
    double max;
    float *slice;       /* one slice as float */
    unsigned char *out; /* one slice quantized */
    ct_fileset *files;
};

static FILE *open_scratch(const char *path)
{
    char *name = ct_path_with_suffix(path, ".df3.scratch.XXXXXX");
    if (!name) return NULL;
    int fd = mkstemp(name);
    if (fd >= 0) unlink(name);  /* gone from the directory, whatever happens next */
    free(name);
    return fd >= 0 ? fdopen(fd, "w+b") : NULL;
}

static void df3_destroy(void *state)
{
    struct df3 *s = state;
    if (!s) return;
    if (s->scratch) fclose(s->scratch);
    free(s->slice);
    free(s->out);
    free(s);
}

ct_status ct_df3_check(const char *path, const ct_table_info *info, int *bits)
{
    *bits = info->options.df3_bits ? info->options.df3_bits : 16;
    if (*bits != 8 && *bits != 16) CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_DF3_BITS, "df3_bits %d: accepted 8 or 16", *bits);
    if (info->out_n > 65535 || info->depth_count > 65535)
        CT_FAIL(CT_ELIMIT, "%s: df3 dimensions are 16-bit: N and the depth count must be <= 65535", path);
    double dz;
    return ct_info_uniform_dz(path, "df3", info, &dz);
}

static ct_status df3_open(const char *path, const ct_table_info *info, ct_fileset *files, void **state)
{
    int bits;
    CT_TRY(ct_df3_check(path, info, &bits));
    struct df3 *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    s->info = info;
    s->path = path;
    s->files = files;
    s->bits = bits;
    size_t nn = info->out_n * info->out_n;
    s->slice = malloc(nn * sizeof *s->slice);
    s->out = malloc(nn * 2);
    s->scratch = open_scratch(path);
    if (!s->slice || !s->out || !s->scratch) {
        int err = errno;
        df3_destroy(s);
        CT_FAIL(CT_EIO, "%s: cannot create scratch file: %s", path, strerror(err));
    }
    return *state = s, CT_OK;
}

static ct_status df3_slice(void *state, size_t frame, size_t depth, const void *slice)
{
    (void)frame, (void)depth;
    struct df3 *s = state;
    size_t nn = s->info->out_n * s->info->out_n;
    ct_slice_luminance(s->info, slice, s->slice);
    for (size_t i = 0; i < nn; i++)
        if (s->slice[i] > s->max) s->max = s->slice[i];
    if (fwrite(s->slice, sizeof *s->slice, nn, s->scratch) != nn)
        CT_FAIL(CT_EIO, "%s: scratch write failed: %s", s->path, strerror(errno));
    return CT_OK;
}

static ct_status write_all(FILE *fp, const void *data, size_t bytes, const char *path)
{
    if (fwrite(data, 1, bytes, fp) != bytes) CT_FAIL(CT_EIO, "%s: write failed: %s", path, strerror(errno));
    return CT_OK;
}

void ct_df3_header(const ct_table_info *in, unsigned char head[CT_DF3_HEADER])
{
    uint16_t dims[3] = {(uint16_t)in->out_n, (uint16_t)in->out_n, (uint16_t)in->depth_count};
    for (int i = 0; i < 3; i++) head[2 * i] = (unsigned char)(dims[i] >> 8), head[2 * i + 1] = (unsigned char)dims[i];
}

void ct_df3_quantize(const float *lum, size_t count, double max, int bits, unsigned char *out)
{
    double top = bits == 16 ? 65535.0 : 255.0, scale = max > 0 ? top / max : 0;
    for (size_t i = 0; i < count; i++) {
        double x = lum[i] * scale;  /* clamped as fmin(top, fmax(0, x)), NaN to 0, without two libm calls */
        x = x > 0 ? x : 0;
        unsigned v = (unsigned)ct_round_even(x < top ? x : top);
        if (bits == 16) out[2 * i] = (unsigned char)(v >> 8), out[2 * i + 1] = (unsigned char)v;
        else out[i] = (unsigned char)v;
    }
}

/* One frame: header, then every depth quantized from the scratch file. */
static ct_status write_frame(struct df3 *s, FILE *fp, const char *path)
{
    const ct_table_info *in = s->info;
    size_t nn = in->out_n * in->out_n, width = (size_t)s->bits / 8;
    unsigned char head[CT_DF3_HEADER];
    ct_df3_header(in, head);
    CT_TRY(write_all(fp, head, sizeof head, path));
    for (size_t d = 0; d < in->depth_count; d++) {
        if (fread(s->slice, sizeof *s->slice, nn, s->scratch) != nn)
            CT_FAIL(CT_EIO, "%s: scratch read failed", path);
        ct_df3_quantize(s->slice, nn, s->max, s->bits, s->out);
        CT_TRY(write_all(fp, s->out, nn * width, path));
    }
    return CT_OK;
}

char *ct_df3_frame_path(const char *path, const ct_table_info *info, size_t frame)
{
    char suffix[32];
    if (info->animated) snprintf(suffix, sizeof suffix, ".%04zu.df3", frame + 1);
    else snprintf(suffix, sizeof suffix, ".df3");
    return ct_path_with_suffix(path, suffix);
}

static ct_status write_frame_file(struct df3 *s, size_t frame)
{
    char *path = ct_df3_frame_path(s->path, s->info, frame), *tmp;
    if (!path) CT_FAIL(CT_ENOMEM, "%s: out of memory", s->path);
    ct_status st = ct_fileset_add(s->files, path, &tmp);
    FILE *fp = st == CT_OK ? fopen(tmp, "wb") : NULL;
    if (st == CT_OK && !fp) st = ct_fail(CT_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (st == CT_OK) st = write_frame(s, fp, path);
    if (fp && fclose(fp) != 0 && st == CT_OK) st = ct_fail(CT_EIO, "%s: write failed: %s", path, strerror(errno));
    free(path);
    return st;
}

/* The df3 part of NAME.inc: the scale and the box that puts each voxel
 * centre on its sample (voxel (i, j, k) is x = i dx, y = j dx, depth
 * z0 + k dz, and POV-Ray puts voxel i at the centre of cell i of the unit
 * cube). */
struct scale { const ct_table_info *info; const char *path; double max; int bits; };

static void df3_extra(FILE *fp, const char *p, const char *stem, void *user)
{
    const struct scale *s = user;
    const ct_table_info *in = s->info;
    double dz, z0 = in->depths[0], z1 = in->depths[in->depth_count - 1];
    ct_info_uniform_dz(s->path, "df3", in, &dz);
    fprintf(fp, "// df3 voxel value v in 0..1 is intensity v * %s_Scale; df3 x, y = tile x, y; df3 z = depth (down)\n"
                "#declare %s_Scale = %.9g;\n#declare %s_Dims = <%zu, %zu, %zu>;\n#declare %s_Dz = %.9g;\n"
                "#declare %s_Min = <%.9g, %.9g, %.9g>;\n#declare %s_Max = <%.9g, %.9g, %.9g>;\n#declare %s_Bits = %d;\n",
            p, p, s->max, p, in->out_n, in->out_n, in->depth_count, p, dz, p, -in->dx / 2, -in->dx / 2, z0 - dz / 2,
            p, in->tile - in->dx / 2, in->tile - in->dx / 2, z1 + dz / 2, p, s->bits);
    if (in->animated)
        fprintf(fp, "#macro %s_File(Frame) concat(%s_Stem, \".\", str(Frame + 1, -4, 0), \".df3\") #end\n", p, p);
    else
        fprintf(fp, "#macro %s_File(Frame) \"%s.df3\" #end\n", p, stem);
}

static ct_status df3_finish(void *state)
{
    struct df3 *s = state;
    if (fflush(s->scratch) != 0 || fseek(s->scratch, 0, SEEK_SET) != 0)
        CT_FAIL(CT_EIO, "%s: scratch file failed: %s", s->path, strerror(errno));
    for (size_t f = 0; f < s->info->frame_count; f++) CT_TRY(write_frame_file(s, f));
    return ct_df3_include(s->files, s->path, s->info, s->max, s->bits);
}

ct_status ct_df3_include(ct_fileset *files, const char *path, const ct_table_info *info, double max, int bits)
{
    struct scale sc = {info, path, max, bits};
    return ct_pov_include(files, path, info, "caustic table, POV-Ray density file", df3_extra, &sc);
}

/* One value a voxel (the luminance of colour), a float slice and its
 * voxels in memory; the slices wait in a scratch file. */
static void df3_size(const struct ct_size_in *z, struct ct_size_out *o)
{
    o->held = 6 * z->slice;
    o->disk = z->slice * z->depths * z->frames * (z->options->df3_bits == 8 ? 1 : 2) + 6 * z->frames + 1024;
    o->ns_per_byte = 3.5;  /* measured: make bench, plan.csv */
}

const struct ct_format ct_format_df3 = {
    .extension = ".df3",
    .writes_include = 1,
    .files_still = "NAME.df3 + NAME.inc",
    .files_animated = "NAME.FFFF.df3 + NAME.inc",
    .open = df3_open,
    .slice = df3_slice,
    .finish = df3_finish,
    .destroy = df3_destroy,
    .size = df3_size,
    .channel_counts = 1u << 1 | 1u << 3,
    .channels_why = "holds one value a voxel, for the scenes' gray or RGB colour maps (1 or 3 channels)",
};
