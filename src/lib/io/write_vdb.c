/*
 * write_vdb.c -- OpenVDB volumes through the C shim (vdb_shim.h).
 * One FloatGrid "density" (for a colour table its BT.709 luminance, with
 * the colour itself in a Vec3SGrid "Cd"; for a table of wavelengths their
 * mean, with one FloatGrid a channel named by it, "532nm"), grid class
 * fog volume, background 0, Blosc;
 * index (i, j, k) = (x, y, depth index), voxel size (dx, dx, dz), world
 * (x, y, z) = (i dx, j dx, depth): world +z points down from the water
 * surface (rotate by 180 degrees about x for a z-up scene). Slices go into
 * the tree as they arrive; a still's tree goes to its file at the finish,
 * an animation's at each frame's last depth. Files, for -o NAME.vdb:
 * NAME.vdb, or one per frame NAME.FFFF.vdb (FFFF from 0001), as Houdini
 * and Blender expect for sequences. Metadata: tile, dx, dz, depths,
 * wavelength, ior, surface and its parameters, seed, time, loop, program
 * version.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/files.h"
#include "io/writer.h"
#include "io/params.h"
#include "vdb/vdb_shim.h"
#include "core/base.h"

#include <stdlib.h>
#include <string.h>

struct vdb {
    const ct_table_info *info;
    const char *path;
    double dz;
    ct_vdb *grid;
    float *buf;         /* the density (luminance) of a slice */
    float *rgb;         /* tables of channels: the slice's channels as floats */
    int bands;          /* a grid a channel (wavelengths), not "Cd" (R, G, B) */
    ct_fileset *files;
    char err[256];
};

#define VDB_TRY(s, call)                                                     \
    do {                                                                     \
        if ((call) != 0) CT_FAIL(CT_EIO, "%s: OpenVDB: %s", (s)->path, (s)->err); \
    } while (0)

/* One of the table's parameters as grid metadata (ct_params_each): 0, or
 * 1 with the error in s->err. */
static int add_param(void *user, const char *name, const struct ct_param_value *v)
{
    struct vdb *s = user;
    if (v->kind == CT_PARAM_REAL) return ct_vdb_meta_double(s->grid, name, v->real, s->err, sizeof s->err) != 0;
    if (v->kind == CT_PARAM_COUNT) return ct_vdb_meta_int(s->grid, name, (long)v->count, s->err, sizeof s->err) != 0;
    return ct_vdb_meta_string(s->grid, name, v->text, s->err, sizeof s->err) != 0;
}

static ct_status add_metadata(struct vdb *s, size_t frame)
{
    const ct_table_info *in = s->info;
    /* the table's parameters (params.c), then what this file adds: its
     * depth axis, this frame, the writer's options */
    VDB_TRY(s, ct_params_each(in, CT_PARAM_VDB, add_param, s));
    const struct { const char *name; double value; } reals[] = {
        {"dz", s->dz}, {"depth_first", in->depths[0]}, {"depth_last", in->depths[in->depth_count - 1]},
        {"time", in->times[frame]}, {"tolerance", in->options.vdb_tolerance},
    };
    for (size_t i = 0; i < sizeof reals / sizeof reals[0]; i++)
        VDB_TRY(s, ct_vdb_meta_double(s->grid, reals[i].name, reals[i].value, s->err, sizeof s->err));
    VDB_TRY(s, ct_vdb_meta_int(s->grid, "depth_count", (long)in->depth_count, s->err, sizeof s->err));
    VDB_TRY(s, ct_vdb_meta_int(s->grid, "frame", (long)frame + 1, s->err, sizeof s->err));
    struct ct_surface_field f[CT_SURFACE_FIELDS];
    size_t fields = ct_surface_fields(in, f);
    for (size_t i = 0; i < fields; i++) {  /* what decided the surface (its kind as "surface") */
        const char *name = strcmp(f[i].name, "kind") == 0 ? "surface" : f[i].name;
        if (f[i].text) VDB_TRY(s, ct_vdb_meta_string(s->grid, name, f[i].text, s->err, sizeof s->err));
        else if (f[i].integer) VDB_TRY(s, ct_vdb_meta_int(s->grid, name, (long)f[i].whole, s->err, sizeof s->err));
        else VDB_TRY(s, ct_vdb_meta_double(s->grid, name, f[i].number, s->err, sizeof s->err));
    }
    int ringing = in->grid_n > in->out_n && in->out_filter == CT_OUT_BAND;  /* the only way a table dips below 0 */
    const struct { const char *name, *value; } strings[] = {
        {"depth_axis", in->options.vdb_up == CT_VDB_Z_UP ? "+z up: world z = -depth below the mean water level [m] (z-up worlds); "
                                                   "index k is the (K-1-k)-th depth, the deepest first"
                                                  : "+z down: world z = depth below the mean water level [m]"},
        {"values", ringing ? "density: the intensity, not a 0..1 fog density: mean 1 over a flat surface's slice, tens "
                             "at a focus, and below 0 in places (--out-filter band rings beside foci)"
                           : "density: the intensity, not a 0..1 fog density: >= 0, mean 1 over a flat surface's slice, "
                             "tens at a focus (scale the renderer's density to taste)"},
        {"units", in->irradiance > 0 ? "meters; irradiance on the horizontal plane, in the unit of the irradiance given"
                                     : "meters; intensity relative to a flat surface under the same sun (mean 1)"},
        {"program", "caustab " CT_VERSION},
        {"job", in->job_id},
    };
    for (size_t i = 0; i < sizeof strings / sizeof strings[0]; i++)
        VDB_TRY(s, ct_vdb_meta_string(s->grid, strings[i].name, strings[i].value, s->err, sizeof s->err));
    return CT_OK;
}

static void vdb_destroy(void *state)
{
    struct vdb *s = state;
    if (!s) return;
    ct_vdb_destroy(s->grid);
    free(s->buf);
    free(s->rgb);
    free(s);
}

static ct_status vdb_open(const char *path, const ct_table_info *info, ct_fileset *files, void **state)
{
    if (info->out_n > 0x7fffffff || info->depth_count > 0x7fffffff)
        CT_FAIL(CT_ELIMIT, "%s: too large for OpenVDB coordinates", path);
    char why[4608];
    if (ct_vdb_available(why, sizeof why) != 0) CT_FAIL(CT_ELIMIT, "%s: cannot write .vdb: %s", path, why);
    struct vdb *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    s->info = info;
    s->path = path;
    s->files = files;
    ct_status st = ct_info_uniform_dz(path, "vdb", info, &s->dz);
    size_t nn = info->out_n * info->out_n, c = ct_info_channels(info);
    if (st == CT_OK && !(s->buf = malloc(nn * sizeof *s->buf))) st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
    if (st == CT_OK && info->channels && !(s->rgb = malloc(nn * c * sizeof *s->rgb)))
        st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
    s->bands = info->channels && !ct_channels_are_rgb(info->channels, c);
    if (st != CT_OK) {
        vdb_destroy(s);
        return st;
    }
    return *state = s, CT_OK;
}

static ct_status finish_frame(struct vdb *s, size_t frame)
{
    char suffix[32], *tmp;
    if (s->info->animated) snprintf(suffix, sizeof suffix, ".%04zu.vdb", frame + 1);
    else snprintf(suffix, sizeof suffix, ".vdb");
    char *path = ct_path_with_suffix(s->path, suffix);
    if (!path) CT_FAIL(CT_ENOMEM, "%s: out of memory", s->path);
    ct_status st = ct_fileset_add(s->files, path, &tmp);
    if (st == CT_OK) st = add_metadata(s, frame);
    if (st == CT_OK && ct_vdb_write(s->grid, tmp, s->err, sizeof s->err) != 0)
        st = ct_fail(CT_EIO, "%s: OpenVDB: %s", path, s->err);
    free(path);
    ct_vdb_destroy(s->grid);
    s->grid = NULL;
    return st;
}

static ct_status vdb_slice(void *state, size_t frame, size_t depth, const void *slice)
{
    struct vdb *s = state;
    const ct_table_info *in = s->info;
    if (depth == 0) {
        VDB_TRY(s, ct_vdb_create(&s->grid, in->out_n, in->out_n, in->depth_count, in->dx, s->dz, in->depths[0],
                                 s->rgb && !s->bands, in->options.vdb_tolerance, in->options.vdb_up == CT_VDB_Z_UP,
                                 (int)in->threads, s->err, sizeof s->err));
        for (size_t c = 0; s->bands && c < in->channel_count; c++)
            VDB_TRY(s, ct_vdb_add_band(s->grid, in->channels[c].name, s->err, sizeof s->err));
    }
    ct_slice_luminance(in, slice, s->buf);
    for (size_t i = 0; s->rgb && i < in->out_n * in->out_n * ct_info_channels(in); i++)
        s->rgb[i] = (float)ct_slice_value(in, slice, i);
    VDB_TRY(s, ct_vdb_add_slice(s->grid, depth, s->buf, s->bands ? NULL : s->rgb, s->bands ? s->rgb : NULL, s->err,
                                sizeof s->err));
    /* an animation's frame is written (and committed) whole; a still's at
     * the finish, beside the other outputs' finishes (build.c) */
    return depth + 1 == in->depth_count && in->animated ? finish_frame(s, frame) : CT_OK;
}

static ct_status vdb_finish(void *state)
{
    struct vdb *s = state;
    return s->grid ? finish_frame(s, 0) : CT_OK;
}

/* The whole volume, as float (x1.08 for the tree), a colour table's vec3
 * grid beside it, and two slice buffers; Blosc barely compresses. */
static void vdb_size(const struct ct_size_in *z, struct ct_size_out *o)
{
    double grids = z->channels > 1 ? 1 + z->channels : 1;
    o->held = 1.08 * 4.0 * z->slice * z->depths * grids + 4 * z->slice * (1 + z->channels);
    o->disk = z->slice * z->depths * z->frames * 4.0 * 0.9 * (z->channels > 1 ? 1 + z->channels : 1.0);
    /* the planes into the tree beside the compute, then the tree through
     * Blosc to disk at the end: measured 11 ns a byte of the file (make
     * bench, plan.csv: 384^2 x 48 depths, every propagator) */
    o->ns_per_byte = 11.0;
    o->loads_vdb = 1;
    o->at_finish = 1;
}

const struct ct_format ct_format_vdb = {
    .extension = ".vdb",
    .files_still = "NAME.vdb",
    .files_animated = "NAME.FFFF.vdb",
    .per_frame = 1,
    .open = vdb_open,
    .slice = vdb_slice,
    .finish = vdb_finish,
    .destroy = vdb_destroy,
    .size = vdb_size,
};
