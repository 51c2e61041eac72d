/*
 * cli_options.c -- the option parser of every caustab command (see cli.h).
 * One table, options[], drives parsing, --help and the reference; each
 * entry names the field it sets, the range or names it accepts, and which
 * commands take it.
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

FILE *cli_errors;

int cli_usage_error(const char *fmt, ...)
{
    FILE *fp = cli_errors ? cli_errors : stderr;
    va_list ap;
    va_start(ap, fmt);
    fputs("caustab: ", fp);
    vfprintf(fp, fmt, ap);
    fputs("\n", fp);
    va_end(ap);
    return CLI_EXIT_USAGE;
}

/* ------------------------------------------------------- value parsing */

static int parse_double(const char *flag, const char *arg, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(arg, &end);
    if (end == arg || *end || errno == ERANGE || !isfinite(v))
        return cli_usage_error("%s: '%s' is not a finite number", flag, arg);
    *out = v;
    return 0;
}

static int parse_count(const char *flag, const char *arg, unsigned long long lo,
                       unsigned long long hi, unsigned long long *out)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(arg, &end, 10);
    if (end == arg || *end || errno || arg[0] == '-' || v < lo || v > hi)
        return cli_usage_error("%s: '%s': accepted a whole number %llu .. %llu", flag, arg, lo, hi);
    *out = v;
    return 0;
}

/* ------------------------------------------------------ option handlers */

enum opt_type { OPT_FLAG, OPT_SIZE, OPT_INT, OPT_U64, OPT_REAL, OPT_POSITIVE, OPT_NONNEG,
                OPT_NAME, OPT_CUSTOM };

struct option;
typedef int (*custom_fn)(struct cli *c, const struct option *o, const char *arg);

/* The commands that take an option (0: build, slice and plan, the table
 * commands). */
enum {
    FOR_BUILD = 1 << CLI_BUILD, FOR_SLICE = 1 << CLI_SLICE, FOR_PLAN = 1 << CLI_PLAN,
    FOR_INFO = 1 << CLI_INFO, FOR_FOCUS = 1 << CLI_FOCUS, FOR_TONEMAP = 1 << CLI_TONEMAP,
    FOR_TABLES = FOR_BUILD | FOR_SLICE | FOR_PLAN,
};
static const char *const command_names[CLI_MODE_COUNT] = {
    [CLI_BUILD] = "build", [CLI_SLICE] = "slice", [CLI_PLAN] = "plan",
    [CLI_INFO] = "info", [CLI_FOCUS] = "focus", [CLI_TONEMAP] = "tonemap",
};
static int is_table_command(enum cli_mode mode) { return mode <= CLI_PLAN; }
enum {
    OCEAN = 1 << CT_SURFACE_OCEAN, SINE = 1 << CT_SURFACE_SINE, BUMP = 1 << CT_SURFACE_BUMP,
    STEP = 1 << CT_SURFACE_STEP, HEIGHTMAP = 1 << CT_SURFACE_HEIGHTMAP,
};

struct option {
    const char *name;
    enum opt_type type;
    size_t offset;            /* field in struct cli */
    const char *metavar;
    const char *help;
    unsigned long long lo, hi; /* OPT_SIZE / OPT_INT / OPT_U64 range */
    double min, max;          /* OPT_REAL / OPT_POSITIVE / OPT_NONNEG range (both 0: any finite) */
    ct_name_set names;        /* OPT_NAME */
    custom_fn custom;         /* OPT_CUSTOM */
    unsigned commands;        /* FOR_*: who takes it; 0 = every command */
    unsigned surfaces;        /* the surfaces it shapes (1 << ct_surface_kind); 0 = all */
    const char *refusal;      /* why a command that does not take it refuses it */
    const char *format;       /* the outputs it shapes (".exr"); NULL = all */
    ct_field field;           /* the library's field it sets, which its errors name */
};

static int takes(const struct option *o, enum cli_mode mode)
{
    return o->commands ? (o->commands & (1u << mode)) != 0 : is_table_command(mode);
}

static void *field(struct cli *c, const struct option *o) { return (char *)c + o->offset; }

static int set_number(struct cli *c, const struct option *o, const char *arg)
{
    double v = 0;
    if (parse_double(o->name, arg, &v)) return CLI_EXIT_USAGE;
    if (o->type == OPT_POSITIVE && !(v > 0)) return cli_usage_error("%s: %s: must be > 0", o->name, arg);
    if (o->type == OPT_NONNEG && !(v >= 0)) return cli_usage_error("%s: %s: must be >= 0", o->name, arg);
    if ((o->min != 0 || o->max != 0) && !(v >= o->min && v <= o->max))
        return cli_usage_error("%s: %s: accepted %g .. %g", o->name, arg, o->min, o->max);
    *(double *)field(c, o) = v;
    return 0;
}

static int set_integer(struct cli *c, const struct option *o, const char *arg)
{
    unsigned long long v = 0;
    if (parse_count(o->name, arg, o->lo, o->hi, &v))
        return CLI_EXIT_USAGE;
    if (o->type == OPT_SIZE) *(size_t *)field(c, o) = (size_t)v;
    else if (o->type == OPT_INT) *(int *)field(c, o) = (int)v;
    else *(uint64_t *)field(c, o) = (uint64_t)v;
    return 0;
}

static int set_name(struct cli *c, const struct option *o, const char *arg)
{
    int v = ct_name_lookup(o->names, arg);
    if (v < 0 || (o->names == CT_NAMES_SURFACE && v == CT_SURFACE_HEIGHTMAP) ||
        (o->names == CT_NAMES_WAVELENGTH && v == CT_WAVELENGTH_GIVEN))
        return cli_usage_error("%s: unknown '%s' (accepted: %s)", o->name, arg,
                           o->names == CT_NAMES_SURFACE ? "ocean|sine|bump|step, or --heightmap PATH"
                                                        : ct_name_list(o->names));
    *(int *)field(c, o) = v;
    return 0;
}

static int opt_size(struct cli *c, const struct option *o, const char *arg)
{
    unsigned long long v = 0;
    if (parse_count(o->name, arg, o->lo, o->hi, &v))
        return CLI_EXIT_USAGE;
    c->job.surface.n = (size_t)v;
    c->size_given = 1;
    return 0;
}

static int append_depth(struct cli *c, double z, const char *flag, const char *arg)
{
    if (!(z >= 0)) return cli_usage_error("%s: '%s': depths must be >= 0 (meters below the surface)", flag, arg);
    if (c->depth_count >= CLI_MAX_DEPTHS) return cli_usage_error("%s: more than %d depths", flag, CLI_MAX_DEPTHS);
    if (c->depth_count == c->depth_capacity) {  /* geometric growth: a million depths parse in O(n) */
        size_t cap = c->depth_capacity ? 2 * c->depth_capacity : 64;
        double *d = realloc(c->depths, cap * sizeof *d);
        if (!d) return cli_usage_error("out of memory");
        c->depths = d;
        c->depth_capacity = cap;
    }
    c->depths[c->depth_count++] = z;
    return 0;
}

/* Z0:Z1:COUNT (COUNT depths from Z0 to Z1 inclusive), Z1,Z2,..., or Z. */
static int opt_depths(struct cli *c, const struct option *o, const char *arg)
{
    const char *accepted = "accepted Z0:Z1:COUNT, geom:Z0:Z1:COUNT, Z1,Z2,... or Z (meters)";
    c->depth_count = 0;
    int geometric = strncmp(arg, "geom:", 5) == 0;
    if (geometric) arg += 5;
    char *copy = strdup(arg), *save = NULL;
    if (!copy) return cli_usage_error("out of memory");
    int rc = 0;
    if (geometric && !strchr(copy, ':')) {
        rc = cli_usage_error("%s: geom:%s is malformed (%s)", o->name, arg, accepted);
    } else if (strchr(copy, ':')) {
        char *a = strtok_r(copy, ":", &save), *b = strtok_r(NULL, ":", &save);
        char *n = strtok_r(NULL, ":", &save), *extra = strtok_r(NULL, ":", &save);
        double z0 = 0, z1 = 0;
        unsigned long long count = 0;
        if (!a || !b || !n || extra || strchr(arg, ',')) {
            rc = cli_usage_error("%s: '%s' is malformed (%s)", o->name, arg, accepted);
        } else if (parse_double(o->name, a, &z0) || parse_double(o->name, b, &z1) ||
                   parse_count(o->name, n, 1, CLI_MAX_DEPTHS, &count)) {
            rc = CLI_EXIT_USAGE;
        } else if (!(z0 >= 0) || !(z1 >= 0)) {
            rc = cli_usage_error("%s: '%s': depths must be >= 0 (meters below the surface)", o->name, arg);
        } else if (geometric && !(z0 > 0 && z1 > 0)) {
            rc = cli_usage_error("%s: geom:%s: geometric spacing needs Z0, Z1 > 0", o->name, arg);
        } else if (count > 1 && !(z1 > z0)) {
            rc = cli_usage_error("%s: '%s': Z1 must be deeper than Z0 (depths run from the surface down; "
                                 "a list Z1,Z2,... may take any order)", o->name, arg);
        } else {
            /* uniform, or geometric (dense near the surface, where focusing changes fast) */
            for (size_t i = 0; i < count && !rc; i++) {
                double u = count == 1 ? 0 : (double)i / (double)(count - 1);
                double z = i + 1 == count ? z1 : geometric ? z0 * pow(z1 / z0, u) : z0 + (z1 - z0) * u;
                rc = append_depth(c, z, o->name, arg);
            }
        }
    } else {
        size_t len = strlen(copy);
        if (len == 0 || copy[0] == ',' || copy[len - 1] == ',' || strstr(copy, ",,"))
            rc = cli_usage_error("%s: '%s' is malformed (%s)", o->name, arg, accepted);
        for (char *t = rc ? NULL : strtok_r(copy, ",", &save); t && !rc; t = strtok_r(NULL, ",", &save)) {
            double z = 0;
            rc = parse_double(o->name, t, &z) ? CLI_EXIT_USAGE : append_depth(c, z, o->name, arg);
        }
    }
    free(copy);
    return rc;
}

static int opt_output(struct cli *c, const struct option *o, const char *arg)
{
    if (c->mode == CLI_TONEMAP) {
        if (c->output_count) return cli_usage_error("tonemap %s %s: one output only", o->name, arg);
        if (!ct_path_has_extension(arg, ".png")) return cli_usage_error("tonemap %s %s: accepted: a .png path", o->name, arg);
        c->outputs[c->output_count++] = arg;
        return 0;
    }
    if (c->output_count >= CLI_MAX_OUTPUTS) return cli_usage_error("%s: at most %d outputs", o->name, CLI_MAX_OUTPUTS);
    if (c->mode == CLI_SLICE && !ct_section_format_supported(arg))
        return cli_usage_error("%s %s: unknown slice format (accepted: .npy, .exr, .png)", o->name, arg);
    if (!(c->mode == CLI_SLICE) && !ct_writer_supports(arg))
        return cli_usage_error("%s %s: unknown output format (accepted: %s)", o->name, arg, ct_writer_formats());
    for (size_t i = 0; i < c->output_count; i++) {
        if (strcmp(c->outputs[i], arg) == 0) return cli_usage_error("%s %s: given twice", o->name, arg);
        if (ct_writer_conflict(c->outputs[i], arg))
            return cli_usage_error("-o %s and -o %s would both write %s: give them different names", c->outputs[i],
                                   arg, ct_path_has_extension(arg, ".json") || ct_path_has_extension(c->outputs[i], ".json")
                                            ? "NAME.json (the .npy's sidecar, the statistics)"
                                            : "the POV-Ray include (NAME.inc)");
    }
    c->outputs[c->output_count++] = arg;
    return 0;
}

/* --stats FILE.json: the statistics output (-o FILE.json is the same). */
static int opt_stats(struct cli *c, const struct option *o, const char *arg)
{
    if (!ct_path_has_extension(arg, ".json"))
        return cli_usage_error("%s %s: accepted a .json path (the statistics caustab focus gives as JSON)", o->name, arg);
    return opt_output(c, o, arg);
}

static int opt_surface_out(struct cli *c, const struct option *o, const char *arg)
{
    if (!ct_surface_format_supported(arg))
        return cli_usage_error("%s %s: unknown surface format (accepted: .npy, .exr)", o->name, arg);
    c->job.surface_out = arg;
    return 0;
}

static int opt_heightmap(struct cli *c, const struct option *o, const char *arg)
{
    (void)o;
    c->heightmap = arg;
    c->job.surface.kind = CT_SURFACE_HEIGHTMAP;
    return 0;
}

static int opt_rms(struct cli *c, const struct option *o, const char *arg)
{
    int height = strcmp(o->name, "--rms-height") == 0;
    double v = 0;
    if (parse_double(o->name, arg, &v)) return CLI_EXIT_USAGE;
    if (!(v > 0)) return cli_usage_error("%s: %s: must be > 0", o->name, arg);
    if (c->rms_given && strcmp(c->rms_given, o->name))
        return cli_usage_error("%s and %s both normalize the ocean: give one of them",
                               c->rms_given, o->name);
    c->rms_given = o->name;
    c->job.surface.rms_height = height ? v : 0;
    c->job.surface.rms_slope = height ? 0 : v;
    return 0;
}

static int opt_ior(struct cli *c, const struct option *o, const char *arg)
{
    double v = 0;
    if (parse_double(o->name, arg, &v)) return CLI_EXIT_USAGE;
    if (!(v > 1)) return cli_usage_error("%s: %s: must be > 1 (water: 1.333)", o->name, arg);
    c->job.ior = v;
    c->ior_given = 1;
    return 0;
}

static int opt_wavelength(struct cli *c, const struct option *o, const char *arg)
{
    c->wavelength_given = 1;
    int rule = ct_name_lookup(CT_NAMES_WAVELENGTH, arg);
    if (rule == CT_WAVELENGTH_MORAVEC || rule == CT_WAVELENGTH_AUTO) {
        c->job.wavelength_rule = (ct_wavelength_rule)rule;
        return 0;
    }
    char *end;
    double v = strtod(arg, &end);
    if (end == arg || *end || !isfinite(v) || !(v > 0))
        return cli_usage_error("%s: '%s' (accepted: moravec, auto, or a length in meters > 0)", o->name, arg);
    c->job.wavelength_rule = CT_WAVELENGTH_GIVEN;
    c->job.wavelength = v;
    return 0;
}

/* --y Y: the slice runs along x at y = Y; --x X: along y at x = X. */
static int opt_line(struct cli *c, const struct option *o, const char *arg)
{
    double v = 0;
    if (parse_double(o->name, arg, &v)) return CLI_EXIT_USAGE;
    if (c->section_axis) return cli_usage_error("%s: give one of --x and --y", o->name);
    c->section_axis = strcmp(o->name, "--y") == 0 ? 'x' : 'y';
    c->section_position = v;
    return 0;
}

static int opt_png_encoding(struct cli *c, const struct option *o, const char *arg)
{
    if (!strcmp(arg, "srgb")) c->job.options.png_srgb = 1;
    else if (!strcmp(arg, "linear")) c->job.options.png_srgb = 0;
    else return cli_usage_error("%s %s: accepted linear (gAMA 1.0) or srgb (the sRGB curve)", o->name, arg);
    return 0;
}

static int opt_png_sheet(struct cli *c, const struct option *o, const char *arg)
{
    static const struct { const char *name; int value; } choices[] = {{"auto", 0}, {"yes", 1}, {"no", -1}};
    for (size_t i = 0; i < sizeof choices / sizeof choices[0]; i++)
        if (!strcmp(arg, choices[i].name)) return c->job.options.png_sheet = choices[i].value, 0;
    return cli_usage_error("%s %s: accepted auto (a still's), yes (every frame's too) or no", o->name, arg);
}

static int opt_vdb_up(struct cli *c, const struct option *o, const char *arg)
{
    if (!strcmp(arg, "z")) c->job.options.vdb_up = CT_VDB_Z_UP;
    else if (!strcmp(arg, "down")) c->job.options.vdb_up = CT_VDB_DOWN;
    else return cli_usage_error("%s %s: accepted down (+z is depth) or z (a z-up world)", o->name, arg);
    return 0;
}

static int opt_sun_elevation(struct cli *c, const struct option *o, const char *arg)
{
    double v = 0;
    if (parse_double(o->name, arg, &v)) return CLI_EXIT_USAGE;
    if (!(v > 0 && v <= 90))
        return cli_usage_error("%s: %s: accepted above 0 (the horizon) up to 90 (overhead) degrees", o->name, arg);
    c->job.sun.elevation_deg = v;
    return 0;
}

static int opt_sun_radius(struct cli *c, const struct option *o, const char *arg)
{
    double v = 0;
    if (parse_double(o->name, arg, &v)) return CLI_EXIT_USAGE;
    if (!(v >= 0 && v <= CT_SUN_MAX_RADIUS))
        return cli_usage_error("%s: %s: accepted 0 (a point: a plane wave) to %g degrees (the sun: %g)", o->name, arg,
                               CT_SUN_MAX_RADIUS, CT_SUN_RADIUS);
    c->job.sun.radius_deg = v;
    return 0;
}

/* --water NAME was applied before the other options (apply_water): here
 * it is only checked. */
static int opt_water(struct cli *c, const struct option *o, const char *arg)
{
    (void)c;
    ct_water w;
    if (ct_water_preset(arg, &w) != CT_OK)
        return cli_usage_error("%s: unknown '%s' (accepted: %s)", o->name, arg, ct_water_names());
    return 0;
}

/* Read before the other options (apply_water). */
static int opt_checked_elsewhere(struct cli *c, const struct option *o, const char *arg)
{
    (void)c, (void)o, (void)arg;
    return 0;
}

static int opt_sky(struct cli *c, const struct option *o, const char *arg)
{
    int kind = ct_name_lookup(CT_NAMES_SKY, arg);
    char *end = NULL;
    double v = kind < 0 ? strtod(arg, &end) : 0;
    if (kind == CT_SKY_FRACTION || (kind < 0 && (end == arg || *end || !(v >= 0 && v <= 1))))
        return cli_usage_error("%s: %s: accepted none, clear, hazy, overcast or a fraction 0 .. 1 of the light "
                               "just below the surface", o->name, arg);
    c->job.sky = kind < 0 ? (ct_sky){.kind = CT_SKY_FRACTION, .fraction = v} : (ct_sky){.kind = (ct_sky_kind)kind};
    c->sky_given = 1;
    return 0;
}

static int opt_salinity(struct cli *c, const struct option *o, const char *arg)
{
    double v = 0;
    if (parse_double(o->name, arg, &v)) return CLI_EXIT_USAGE;
    if (!(v >= 0 && v <= 35))
        return cli_usage_error("%s: %s: accepted 0 (fresh) .. 35 per mille (sea water; the range of Quan and Fry's "
                               "fit)", o->name, arg);
    c->salinity = v, c->salinity_given = 1;
    return 0;
}

static int opt_backscatter(struct cli *c, const struct option *o, const char *arg)
{
    double v = 0;
    if (parse_double(o->name, arg, &v)) return CLI_EXIT_USAGE;
    if (!(v > 0 && v < 0.5))
        return cli_usage_error("%s: %s: accepted (0, 0.5), the share of scattering that goes backward (Petzold's "
                               "average particle: %g)", o->name, arg, CT_WATER_BACKSCATTER);
    c->job.water.backscatter = v;
    return 0;
}

/* mono, rgb, or a list of wavelengths in nm: "443,532,670". */
static int opt_wavelength_list(struct cli *c, const struct option *o, const char *arg)
{
    double nm[CT_MAX_CHANNELS + 1];
    size_t count = 0;
    for (const char *p = arg; *p && count <= CT_MAX_CHANNELS; count++) {
        char *end = NULL;
        nm[count] = strtod(p, &end);
        if (end == p || (*end && *end != ',') || (*end == ',' && !end[1]))
            return cli_usage_error("%s: %s: accepted mono, rgb, or 1 to %d wavelengths in nm, 400 .. 700, comma "
                                   "separated (443,532,670)", o->name, arg, CT_MAX_CHANNELS);
        p = *end ? end + 1 : end;
    }
    if (count > CT_MAX_CHANNELS)
        return cli_usage_error("%s: %s: more than %d wavelengths", o->name, arg, CT_MAX_CHANNELS);
    if (ct_channels_wavelengths(nm, count, c->job.channels) != CT_OK)
        return cli_usage_error("%s: %s", o->name, ct_last_error());
    c->job.channel_count = count;
    return 0;
}

static int opt_channels(struct cli *c, const struct option *o, const char *arg)
{
    if (!strcmp(arg, "mono")) {
        c->job.channel_count = 0;
        memset(c->job.channels, 0, sizeof c->job.channels);
        return 0;
    }
    if (strcmp(arg, "rgb") != 0) return opt_wavelength_list(c, o, arg);
    c->job.channel_count = 3;
    ct_channels_rgb(c->job.channels);
    return 0;
}

/* Listed in the table for --help; apply_presets() applies it first. */
static int opt_preset(struct cli *c, const struct option *o, const char *arg)
{
    (void)c, (void)o, (void)arg;
    return 0;
}

/* BYTES with an optional K, M, G or T suffix (powers of 1024). */
static int opt_memory(struct cli *c, const struct option *o, const char *arg)
{
    char *end;
    errno = 0;
    double v = strtod(arg, &end);
    static const char suffixes[] = "KMGT";
    const char *s = *end ? strchr(suffixes, *end) : NULL;
    if (s) v *= pow(1024.0, (double)(s - suffixes + 1)), end++;
    if (end == arg || *end || errno || !(v >= 0) || v > 1.8e19)
        return cli_usage_error("%s: '%s' (accepted: bytes, optionally with K, M, G or T; 0 = no limit)", o->name, arg);
    c->job.max_memory = (size_t)v;
    return 0;
}

/* A:B, frames from 1 as the files number them; the library checks the
 * range against --frames and the outputs (ct_check_frame_range). */
static int opt_frame_range(struct cli *c, const struct option *o, const char *arg)
{
    unsigned long long a = 0, b = 0;
    const char *colon = strchr(arg, ':');
    char first[32];
    if (!colon || (size_t)(colon - arg) >= sizeof first)
        return cli_usage_error("%s '%s': accepted FIRST:LAST, frames from 1 (e.g. 1:60)", o->name, arg);
    memcpy(first, arg, (size_t)(colon - arg));
    first[colon - arg] = 0;
    if (parse_count(o->name, first, 1, CLI_MAX_FRAMES, &a) || parse_count(o->name, colon + 1, 1, CLI_MAX_FRAMES, &b))
        return CLI_EXIT_USAGE;
    c->job.frame_begin = (size_t)a - 1;
    c->job.frame_end = (size_t)b;
    return 0;
}

#define AT(f) offsetof(struct cli, f)
#define OPT(n, t, off, meta, text, ...) \
    {.name = n, .type = t, .offset = off, .metavar = meta, .help = text, __VA_ARGS__}
static const struct option options[] = {
    OPT("-o", OPT_CUSTOM, 0, "PATH", "output file, repeatable; the extension picks the format (tonemap: one .png)", .custom = opt_output, .commands = FOR_TABLES | FOR_TONEMAP),
    OPT("--size", OPT_CUSTOM, AT(job.surface.n), "N", "samples per tile side (default 512)", .lo = 4, .hi = CT_MAX_N, .custom = opt_size, .field = CT_FIELD_GRID_N),
    OPT("--out-size", OPT_SIZE, AT(job.out_size), "M", "outputs M x M: each slice downsampled (see --out-filter)", .lo = 4, .hi = CT_MAX_N, .commands = FOR_BUILD | FOR_PLAN, .refusal = "a slice keeps the simulation's N samples", .field = CT_FIELD_OUT_SIZE),
    OPT("--out-filter", OPT_NAME, AT(job.out_filter), "NAME", "--out-size by area (default: each pixel the mean over its square, never below 0) | band (the modes the M grid holds: rings below 0 beside foci)", .names = CT_NAMES_OUT_FILTER, .commands = FOR_BUILD | FOR_PLAN, .field = CT_FIELD_OUT_FILTER),
    OPT("--tile", OPT_POSITIVE, AT(job.surface.tile), "L", "tile side in meters (default 1)", .max = 1e5),
    OPT("--depths", OPT_CUSTOM, 0, "SPEC", "Z0:Z1:COUNT, geom:Z0:Z1:COUNT or Z1,Z2,... [m] (default 0:2:41)", .custom = opt_depths, .field = CT_FIELD_DEPTHS),
    OPT("--depth", OPT_CUSTOM, 0, "Z", "a single depth in meters", .custom = opt_depths),
    OPT("--surface", OPT_NAME, AT(job.surface.kind), "KIND", "ocean|sine|bump|step (default ocean)", .names = CT_NAMES_SURFACE),
    OPT("--heightmap", OPT_CUSTOM, 0, "PATH", "heights from .npy or .exr (meters) or gray PNG; sets N", .custom = opt_heightmap),
    OPT("--height-scale", OPT_POSITIVE, AT(height_scale), "M", "meters at full PNG white (PNG heightmaps)", .surfaces = HEIGHTMAP),
    OPT("--amplitude", OPT_REAL, AT(job.surface.amplitude), "A", "sine/bump/step amplitude in meters (default 0.002)", .min = -1, .max = 1, .surfaces = SINE | BUMP | STEP),
    OPT("--sine-period", OPT_POSITIVE, AT(job.surface.sine_period), "P", "sine period in meters, dividing the tile (default 0.1)", .surfaces = SINE, .field = CT_FIELD_SINE_PERIOD),
    OPT("--sine-dims", OPT_INT, AT(job.surface.sine_dims), "1|2", "sine along x (1) or x and y (2)", .lo = 1, .hi = 2, .surfaces = SINE),
    OPT("--radius", OPT_POSITIVE, AT(job.surface.radius), "R", "bump radius in meters (default 0.05)", .surfaces = BUMP),
    OPT("--wind", OPT_POSITIVE, AT(job.surface.wind), "V", "ocean wind speed in m/s (default 2)", .max = 100, .surfaces = OCEAN, .field = CT_FIELD_WIND),
    OPT("--direction", OPT_REAL, AT(job.surface.direction_deg), "DEG", "wind direction from +x (default 30)", .min = -360, .max = 360, .surfaces = OCEAN),
    OPT("--rms-height", OPT_CUSTOM, 0, "H", "normalize the ocean to this rms height in meters", .custom = opt_rms, .surfaces = OCEAN),
    OPT("--rms-slope", OPT_CUSTOM, 0, "S", "normalize the ocean to this rms slope (default 0.08)", .custom = opt_rms, .surfaces = OCEAN),
    OPT("--cutoff", OPT_NONNEG, AT(job.surface.cutoff), "L", "ocean small-wave damping length in meters (default 0.004)", .max = 1, .surfaces = OCEAN),
    OPT("--seabed-depth", OPT_NONNEG, AT(job.surface.water_depth), "D", "the sea bed's depth in meters, for the waves' dispersion; 0 = deep (default)", .max = 1e4, .surfaces = OCEAN),
    OPT("--water-depth", OPT_NONNEG, AT(job.surface.water_depth), "D", "alias of --seabed-depth", .max = 1e4, .surfaces = OCEAN),
    OPT("--spectrum", OPT_NAME, AT(job.surface.spectrum), "NAME", "phillips | jonswap | elfouhaily (a sea state from the wind: absolute amplitudes, no cutoff and no normalization unless given) (default phillips)", .names = CT_NAMES_SPECTRUM, .surfaces = OCEAN),
    OPT("--inverse-wave-age", OPT_REAL, AT(job.surface.inverse_wave_age), "W", "elfouhaily: U10 / c_p, 0.84 (a fully developed sea, the default) .. 5 (a young one)", .min = 0.84, .max = 5, .surfaces = OCEAN, .field = CT_FIELD_WAVE_AGE),
    OPT("--fetch", OPT_POSITIVE, AT(job.surface.fetch), "X", "elfouhaily: the fetch in meters, the wave age from the paper's fetch law (instead of --inverse-wave-age)", .max = 1e8, .surfaces = OCEAN, .field = CT_FIELD_WAVE_AGE),
    OPT("--seed", OPT_U64, AT(job.surface.seed), "S", "ocean random seed (default 1)", .lo = 0, .hi = UINT64_MAX, .surfaces = OCEAN),
    OPT("--time", OPT_REAL, AT(time0), "T", "time of the (first) frame in seconds (default 0)", .min = -1e9, .max = 1e9),
    OPT("--speed", OPT_POSITIVE, AT(job.surface.speed), "S", "ocean time scale: waves move at S x real speed (default 1)", .max = 1e3, .surfaces = OCEAN),
    OPT("--loop", OPT_POSITIVE, AT(job.surface.loop), "T", "loop period in seconds: h(t + T) = h(t)", .max = 1e6, .surfaces = OCEAN, .commands = FOR_BUILD | FOR_PLAN, .refusal = "a slice is one frame (use --time T)"),
    OPT("--frames", OPT_SIZE, AT(frames), "F", "F frames over one loop (needs --loop)", .lo = 1, .hi = CLI_MAX_FRAMES, .commands = FOR_BUILD | FOR_PLAN, .refusal = "a slice is one frame (use --time T)", .field = CT_FIELD_FRAMES),
    OPT("--resume", OPT_FLAG, AT(job.resume), NULL, "animations: keep the frames already complete (checked), build the rest", .commands = FOR_BUILD | FOR_PLAN, .refusal = "a slice is one frame (use --time T)", .field = CT_FIELD_RESUME),
    OPT("--frame-range", OPT_CUSTOM, 0, "A:B", "animations: build only frames A..B (from 1) of --frames; per-frame formats", .custom = opt_frame_range, .commands = FOR_BUILD | FOR_PLAN, .refusal = "a slice is one frame (use --time T)", .field = CT_FIELD_FRAME_RANGE),
    OPT("--ior", OPT_CUSTOM, 0, "n", "refractive index of water (default 1.333)", .custom = opt_ior),
    OPT("--salinity", OPT_CUSTOM, 0, "S", "the water's salinity, 0 .. 35 per mille: its index (Quan and Fry, 20 C) for every channel and, without --ior, the mono table's at 589.3 nm (default 0, fresh; --preset sea 35)", .custom = opt_salinity),
    OPT("--fresnel", OPT_FLAG, AT(job.fresnel), NULL, "ray, beam: weight each by its facet's Fresnel transmittance (--preset sea: on)"),
    OPT("--no-fresnel", OPT_FLAG, AT(no_fresnel), NULL, "ray, beam: no Fresnel weights (the default but for --preset sea)"),
    OPT("--water", OPT_CUSTOM, 0, "NAME", "the water's scattering: none (default: clear water, no blur) | clear | coastal | turbid (Petzold's clear ocean, coastal ocean, turbid harbour)", .custom = opt_water, .field = CT_FIELD_WATER),
    OPT("--chlorophyll", OPT_CUSTOM, 0, "C", "Case 1 water of chlorophyll C mg/m^3, 0.02 .. 25 (Gordon and Morel's scattering, Bricaud et al.'s absorption): the oceanographer's alternative to --water", .custom = opt_checked_elsewhere, .field = CT_FIELD_CHLOROPHYLL),
    OPT("--water-scattering", OPT_NONNEG, AT(job.water.scattering), "B", "particles' scattering at 550 nm in 1/m, ~ (550 / lambda)^1 (without --water: starting from coastal, b 0.219)", .max = 100, .field = CT_FIELD_WATER_SCATTERING),
    OPT("--water-absorption", OPT_NONNEG, AT(job.water.absorption), "A", "absorption at 550 nm in 1/m over pure water's (without --water: starting from coastal)", .max = 100, .field = CT_FIELD_WATER_ABSORPTION),
    OPT("--sky", OPT_CUSTOM, 0, "NAME|F", "the sky's share of the light: none | clear | hazy (Bird and Riordan's clear-sky model, aerosol 0.1 / 0.4 at 500 nm) | overcast (all diffuse: a uniform table) | a fraction F of the light just below the surface, every channel alike (default: clear with --water, none without)", .custom = opt_sky, .field = CT_FIELD_SKY),
    OPT("--backscatter-fraction", OPT_CUSTOM, 0, "F", "share scattered backward, (0, 0.5) (default 0.0183: Fournier-Forand, particles' index 1.10, Junge slope from F)", .custom = opt_backscatter, .field = CT_FIELD_BACKSCATTER),
    OPT("--irradiance", OPT_POSITIVE, AT(job.irradiance), "E", "absolute units: E (the sun's, facing it) x sin(elevation) x T(flat), with water or a sky x the light's fall with depth", .max = 1e9, .commands = FOR_BUILD | FOR_PLAN, .refusal = "a vertical slice is written relative to a flat surface (mean 1): build a table for absolute units"),
    OPT("--channels", OPT_CUSTOM, 0, "mono|rgb|NM,...", "rgb: R, G, B at 611.4, 549.1, 464.2 nm; or 1 to 8 wavelengths in nm, 400 .. 700 (443,532,670: channels 670nm, 532nm, 443nm, longest first); each with water's index, scattering, absorption and sky there (default mono: 550 nm)", .custom = opt_channels, .commands = FOR_BUILD | FOR_PLAN, .refusal = "a slice is mono: colour channels are for tables"),
    OPT("--wavelength", OPT_CUSTOM, 0, "W", "moravec (2 dx), auto (default) or meters", .custom = opt_wavelength),
    OPT("--preset", OPT_CUSTOM, 0, "NAME", "stam96: asm, wavelength 2 dx, a point sun overhead; pool: 4 m tile, N 1024, 1 m/s breeze, speed 0.3; sea: Elfouhaily's sea under a 3 m/s wind, 8 m tile, N 1024, sea water (n 1.339), coastal water, a clear sky, Fresnel transmittance (ray, beam)", .custom = opt_preset),
    OPT("--propagator", OPT_NAME, AT(job.propagator), "NAME", "beam (default: noise-free rays) | ray | asm (exact waves) | fresnel", .names = CT_NAMES_PROPAGATOR),
    OPT("--rays", OPT_SIZE, AT(job.supersample), "S", "ray: S x S rays per pixel (default 1); beam: S x S cells per pixel, uniform (default: refined to --beam-tolerance)", .lo = 1, .hi = CT_MAX_RAYS, .field = CT_FIELD_SUPERSAMPLE),
    OPT("--beam-tolerance", OPT_POSITIVE, AT(job.beam_tolerance), "E", "beam without --rays: refine until the estimated error is within E (default 0.03; docs/physics.md, \"How faithful\")", .max = 1),
    OPT("--disk-resolve", OPT_SIZE, AT(job.disk_resolve), "F", "beam with --rays: draw on an F x F finer grid where the sun's disk reaches past a pixel, and blur by the disk's moments inside one (default 0: neither)", .lo = 1, .hi = CT_MAX_DISK_RESOLVE),
    OPT("--sun-elevation", OPT_CUSTOM, 0, "DEG", "sun above the horizon, (0, 90] (default 90: overhead)", .custom = opt_sun_elevation),
    OPT("--sun-azimuth", OPT_REAL, AT(job.sun.azimuth_deg), "DEG", "direction toward the sun, from +x toward +y (default 0)", .min = -360, .max = 360),
    OPT("--sun-radius", OPT_CUSTOM, 0, "DEG", "sun's angular radius in air (default 0.2665: the sun; 0 = a point, a plane wave)", .custom = opt_sun_radius),
    OPT("--sun", OPT_CUSTOM, 0, "DEG", "alias of --sun-radius", .custom = opt_sun_radius),
    OPT("--precision", OPT_NAME, AT(job.precision), "NAME", "float (default) | double", .names = CT_NAMES_PRECISION),
    OPT("--fft-effort", OPT_NAME, AT(job.effort), "NAME", "FFTW planning effort: estimate|measure (default)|patient", .names = CT_NAMES_FFT_EFFORT),
    OPT("--plan", OPT_NAME, AT(job.effort), "NAME", "alias of --fft-effort (kept for old scripts)", .names = CT_NAMES_FFT_EFFORT),
    OPT("--threads", OPT_INT, AT(job.threads), "K", "threads splitting the depths (default: all cores)", .lo = 1, .hi = CT_MAX_THREADS),
    OPT("--surface-out", OPT_CUSTOM, 0, "PATH", "also write the heights h(x, y) in meters: .npy or .exr (NAME.FFFF.ext per frame)", .custom = opt_surface_out),
    OPT("--exr-half", OPT_FLAG, AT(job.options.exr_half), NULL, "EXR slices in HALF instead of FLOAT", .format = ".exr"),
    OPT("--exr-compression", OPT_NAME, AT(job.options.exr_compression), "NAME", "EXR: auto (default: none for FLOAT, which zlib shrinks by ~2%; zip for HALF) | none | zip | piz", .names = CT_NAMES_EXR_COMPRESSION, .format = ".exr"),
    OPT("--exr-multipart", OPT_FLAG, AT(job.options.exr_multipart), NULL, "one EXR per frame, one part per depth", .format = ".exr"),
    OPT("--df3-bits", OPT_INT, AT(job.options.df3_bits), "8|16", "POV-Ray df3 voxel width (default 16)", .lo = 8, .hi = 16, .format = ".df3", .field = CT_FIELD_DF3_BITS),
    OPT("--vdb-tolerance", OPT_NONNEG, AT(job.options.vdb_tolerance), "T", "VDB: voxels below T stay inactive, read as 0 (default 0: every lit voxel)", .max = 1e3, .format = ".vdb"),
    OPT("--vdb-up", OPT_CUSTOM, 0, "down|z", "VDB: down (default: +z is depth) or z (a z-up world: z = -depth, as Blender and Houdini)", .custom = opt_vdb_up, .format = ".vdb"),
    OPT("--png-bits", OPT_INT, AT(job.options.png_bits), "8|16", "PNG slices: bits a sample (default 16)", .lo = 8, .hi = 16, .format = ".png", .field = CT_FIELD_PNG_BITS),
    OPT("--png-encoding", OPT_CUSTOM, 0, "linear|srgb", "PNG slices: linear samples, gAMA 1.0 (default: data for POV-Ray, compositors) or the sRGB curve (for viewers)", .custom = opt_png_encoding, .format = ".png"),
    OPT("--png-sheet", OPT_CUSTOM, 0, "auto|yes|no", "PNG of several depths: the contact sheet NAME.sheet.png of a still (auto), of every frame too (yes), or none", .custom = opt_png_sheet, .commands = FOR_BUILD | FOR_PLAN, .refusal = "a slice's PNG is one image", .format = ".png"),
    OPT("--png-exposure", OPT_REAL, AT(job.options.png_exposure), "STOPS", "PNG: brighten by 2^STOPS (default 0)", .min = -30, .max = 30, .format = ".png"),
    OPT("--png-percentile", OPT_POSITIVE, AT(job.options.png_percentile), "P", "PNG: this percentile maps to white (default 99.5: of each slice of a still; of frame 1 at each depth for every frame of an animation)", .min = 1e-9, .max = 100, .format = ".png"),
    OPT("--png-white", OPT_POSITIVE, AT(png_white), "V", "PNG: intensity V maps to white in every slice and frame (default: --png-percentile)", .max = 1e12, .commands = FOR_BUILD | FOR_PLAN, .refusal = "a slice's PNG is one image, scaled by --png-percentile", .format = ".png"),
    OPT("--y", OPT_CUSTOM, 0, "Y", "the line along x at y = Y meters (wraps with the tile)", .custom = opt_line, .commands = FOR_SLICE, .refusal = "it is for caustab slice: build makes whole tables"),
    OPT("--x", OPT_CUSTOM, 0, "X", "the line along y at x = X meters (wraps with the tile)", .custom = opt_line, .commands = FOR_SLICE, .refusal = "it is for caustab slice: build makes whole tables"),
    OPT("--max-memory", OPT_CUSTOM, 0, "BYTES", "refuse builds predicted above this (K/M/G/T; default 80% of RAM)", .custom = opt_memory, .field = CT_FIELD_MAX_MEMORY),
    OPT("--aperture", OPT_POSITIVE, AT(aperture), "D", "focus, --stats: average over a disk collector of diameter D meters first (a radiometer's; at least a pixel; tables, not slices)", .max = 1e4, .commands = FOR_FOCUS | FOR_BUILD | FOR_PLAN, .format = ".json", .refusal = "it is for caustab focus and build --stats"),
    OPT("--stats", OPT_CUSTOM, 0, "FILE.json", "the table's statistics by depth (what caustab focus gives as JSON: CV, S^2, shares above 1.5 and 2 x the mean; an animation's time statistics and flashes, its frames built twice) computed as the slices are made, without keeping the table (-o FILE.json is the same)", .custom = opt_stats, .commands = FOR_BUILD | FOR_PLAN, .refusal = "caustab focus reads a slice's statistics"),
    OPT("--json", OPT_FLAG, AT(json), NULL, "print one JSON object (focus: first_focus_m, brightest_m and the rows)", .commands = FOR_PLAN | FOR_FOCUS, .refusal = "it is for caustab plan and focus"),
    OPT("--ranks", OPT_INT, AT(ranks), "R", "the run of build/caustab-mpi on R ranks (per-rank memory, time)", .lo = 1, .hi = 1 << 20, .commands = FOR_PLAN, .refusal = "it is for caustab plan (build/caustab-mpi takes its ranks from mpirun -n)"),
    OPT("--quiet", OPT_FLAG, AT(quiet), NULL, "no progress line or summary", .commands = FOR_TABLES | FOR_TONEMAP),
    OPT("--exposure", OPT_REAL, AT(exposure), "STOPS", "tonemap: scale the render by 2^STOPS first (default 0)", .min = -60, .max = 60, .commands = FOR_TONEMAP, .refusal = "it is for caustab tonemap (a PNG output's is --png-exposure)"),
    OPT("--white", OPT_POSITIVE, AT(white), "W", "tonemap: the luminance that maps to white, > 0 (default 8)", .max = 1e12, .commands = FOR_TONEMAP, .refusal = "it is for caustab tonemap (a PNG output's is --png-white)"),
    OPT("--strict", OPT_FLAG, AT(job.strict), NULL, "warnings become errors (exit 2)", .field = CT_FIELD_STRICT),
};
#define OPTION_COUNT (sizeof options / sizeof options[0])
_Static_assert(OPTION_COUNT <= 128, "given[] holds one flag per option");

static int apply(struct cli *c, const struct option *o, const char *arg)
{
    switch (o->type) {
    case OPT_FLAG: *(int *)field(c, o) = 1; return 0;
    case OPT_SIZE: case OPT_INT: case OPT_U64: return set_integer(c, o, arg);
    case OPT_REAL: case OPT_POSITIVE: case OPT_NONNEG: return set_number(c, o, arg);
    case OPT_NAME: return set_name(c, o, arg);
    case OPT_CUSTOM: return o->custom(c, o, arg);
    }
    return CLI_EXIT_USAGE;
}

int cli_wants_help(int argc, char **argv)
{
    for (int i = 0; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return 1;
    return 0;
}

/* What each command does, above its options in --help. */
static const char *const command_usage[CLI_MODE_COUNT] = {
    [CLI_BUILD] = "usage: caustab build [options] -o OUT.npy [-o ...]\n\n"
                  "Builds a caustic table I[depth][y][x] (mean 1: relative to a flat surface) under a water\n"
                  "surface: sunlight by noise-free geometric optics (beam) by default; waves with\n"
                  "--propagator asm|fresnel; Stam's setting of the paper with --preset stam96.\n\n",
    [CLI_SLICE] = "usage: caustab slice [options] --y Y | --x X -o OUT.npy|.exr|.png [-o ...]\n\n"
                  "A vertical slice I[depth][x] at y = Y (or I[depth][y] at x = X) without the table: for\n"
                  "the default beams, of each depth only the rows (columns) the line and the sun's disk\n"
                  "need; for waves under a point sun overhead, per depth N^2 multiply-adds and one 1D FFT\n"
                  "instead of a 2D FFT; otherwise each depth's full slice, as a build makes it, and its line.\n"
                  "Beams and full slices on --threads threads. One frame, mono.\n\n",
    [CLI_PLAN] = "usage: caustab plan [build options] [-o OUT ...] [--json]\n\n"
                 "What the build would choose and cost, without building: wavelength and sampling margin,\n"
                 "evanescent share, Fresnel validity, transforms, peak memory, time, output sizes.\n\n",
    [CLI_INFO] = "usage: caustab info FILE...\n\n"
                 "What a .npy, .vdb, .exr, .df3 or .png file holds: shape, spacing, value range, metadata.\n",
    [CLI_FOCUS] = "usage: caustab focus TABLE.npy|SLICE.npy [--json]\n\n"
                  "Focusing curves: per depth (and channel) the mean, the maximum, the scintillation index\n"
                  "S^2 = <I^2>/<I>^2 - 1, CV = sqrt(S^2) and the shares above 1.5 and 2 x the mean (an\n"
                  "animation's frames pooled per depth); for an animation also over time at each sample\n"
                  "(time_scintillation, time_cv, time_above_1_5, time_above_2 against the sample's own time\n"
                  "mean) and flashes_per_s, upward crossings of 1.5 x it a second of scene time. CSV on\n"
                  "stdout; then the first focus (the first maximum of S^2, interpolated) and the brightest\n"
                  "depth on stderr. Depths in meters come from the table's .json sidecar; without one,\n"
                  "the index.\n\n",
    [CLI_TONEMAP] = "usage: caustab tonemap IN.exr -o OUT.png [--exposure STOPS] [--white W]\n\n"
                    "A linear HDR render (OpenEXR R, G, B or one gray channel) to an 8-bit sRGB PNG:\n"
                    "luminance L = 2^STOPS x the render's is mapped by L (1 + L/W^2) / (1 + L), which is\n"
                    "~L in the shadows and reaches white only at L = W; hues are kept.\n\n",
};

void cli_print_help(FILE *fp, enum cli_mode mode)
{
    fputs(command_usage[mode], fp);
    for (size_t i = 0; i < OPTION_COUNT; i++) {
        if (!takes(&options[i], mode)) continue;
        char left[40];
        snprintf(left, sizeof left, "%s%s%s", options[i].name, options[i].metavar ? " " : "",
                 options[i].metavar ? options[i].metavar : "");
        fprintf(fp, "  %-22s %s\n", left, options[i].help);
    }
    if (!is_table_command(mode)) return;
    fprintf(fp, "\nOutput formats: %s. A .npy gets a .json sidecar with every parameter.\n"
                "Exit status: 0 ok, 1 I/O failure, 2 bad input, 130/143 interrupted (nothing written).\n"
                "FFTW wisdom is cached in $CAUSTAB_WISDOM-N.f/.d per grid size N (default prefix\n"
                "~/.cache/caustab/fftw-wisdom; set it empty to disable).\n", ct_writer_formats());
}

/* ------------------------------------------------------------ reference */

/* Who takes an option, in words: "build, slice, plan", "tonemap". */
static void commands_text(const struct option *o, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = 0;
    for (int m = 0; m < CLI_MODE_COUNT; m++)
        if (takes(o, (enum cli_mode)m) && len < size)
            len += (size_t)snprintf(buf + len, size - len, "%s%s", len ? ", " : "", command_names[m]);
}

/* What else limits it: the surfaces it shapes, the format of its outputs. */
static void scope_text(const struct option *o, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = 0;
    for (int k = 0; k <= CT_SURFACE_HEIGHTMAP && o->surfaces; k++)
        if ((o->surfaces & (1u << k)) && len < size)
            len += (size_t)snprintf(buf + len, size - len, "%s%s", len ? ", " : "", ct_name(CT_NAMES_SURFACE, k));
    if (o->format && len < size) snprintf(buf + len, size - len, "%s%s outputs", len ? "; " : "", o->format);
}

/* Text for roff: a backslash doubled, a minus escaped, a leading dot or
 * quote kept from being read as a request. */
static void put_roff(FILE *fp, const char *s)
{
    if (*s == '.' || *s == '\'') fputs("\\&", fp);
    for (; *s; s++) {
        if (*s == '\\') fputs("\\e", fp);
        else if (*s == '-') fputs("\\-", fp);
        else fputc(*s, fp);
    }
}

/* One option: "-o PATH" and its help, with who takes it and where it applies. */
static void reference_row(FILE *fp, int roff, const struct option *o)
{
    char who[96], scope[96];
    commands_text(o, who, sizeof who);
    scope_text(o, scope, sizeof scope);
    if (roff) {
        fputs(".TP\n.B ", fp);
        put_roff(fp, o->name);
        if (o->metavar) fputs(" \\fI", fp), put_roff(fp, o->metavar), fputs("\\fR", fp);
        fputs("\n", fp);
        put_roff(fp, o->help);
        fputs(" [", fp);
        put_roff(fp, who);
        if (*scope) fputs("; ", fp), put_roff(fp, scope);
        fputs("]\n", fp);
        return;
    }
    fprintf(fp, "| `%s%s%s` | %s | %s | ", o->name, o->metavar ? " " : "", o->metavar ? o->metavar : "", who, scope);
    for (const char *c = o->help; *c; c++) fputs(*c == '|' ? "\\|" : (char[2]){*c, 0}, fp);
    fputs(" |\n", fp);
}

void cli_print_reference(FILE *fp, int roff)
{
    if (!roff)
        fprintf(fp, "# caustab options\n\nEvery option of every command, generated from the option table "
                    "(src/cli/cli_options.c) by `bash scripts/docs.sh`, which writes the man page's OPTIONS too; "
                    "`caustab COMMAND --help` prints the same for one command. An option is refused, with the "
                    "reason, by a command or for a surface or output it does not shape.\n\n"
                    "| option | commands | applies to | meaning |\n|---|---|---|---|\n");
    for (size_t i = 0; i < OPTION_COUNT; i++) reference_row(fp, roff, &options[i]);
}

const char *cli_flag_of(ct_field field)
{
    for (size_t i = 0; field != CT_FIELD_NONE && i < OPTION_COUNT; i++)
        if (options[i].field == field) return options[i].name;
    return NULL;
}

static const struct option *find_option(const char *name)
{
    for (size_t i = 0; i < OPTION_COUNT; i++)
        if (strcmp(options[i].name, name) == 0) return &options[i];
    if (strcmp(name, "--output") == 0) return &options[0];
    return NULL;
}

#define SEA_SALINITY 35.0  /* per mille: ct_job_preset_sea's water (its ior 1.3394) */

static const struct {
    const char *name, *what;
    void (*apply)(ct_job *job);
    double salinity;  /* the channels' water [per mille] (the mono ior is the preset's) */
} presets[] = {
    {"stam96", "Stam's 1996 setting", ct_job_preset_stam96, 0},
    {"pool", "a sunny pool: 4 m tile, N 1024, a 1 m/s breeze, 0.3 x real speed", ct_job_preset_pool, 0},
    {"sea", "a physical sea: Elfouhaily's under a 3 m/s wind, 8 m tile, N 1024, sea water, coastal water, a clear sky, Fresnel's transmittance", ct_job_preset_sea, SEA_SALINITY},
};

/* A preset sets defaults, so it is applied before every other option,
 * wherever it stands: the flags given with it override it. */
static int apply_presets(struct cli *c, int argc, char **argv)
{
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--preset") != 0) continue;
        if (i + 1 >= argc) return cli_usage_error("--preset needs a value: stam96, pool or sea");
        size_t k = 0, count = sizeof presets / sizeof presets[0];
        while (k < count && strcmp(argv[i + 1], presets[k].name) != 0) k++;
        if (k == count)
            return cli_usage_error("--preset: unknown '%s' (accepted: stam96, Stam's 1996 setting; pool, a sunny pool; "
                                   "sea, open water)", argv[i + 1]);
        presets[k].apply(&c->job);
        c->salinity = presets[k].salinity;
    }
    return 0;
}

/* Water's index from its salinity (Quan and Fry, 20 C): each channel's at
 * its wavelength, and, given --salinity without --ior, the mono table's at
 * 589.3 nm (the sodium line, where fresh water's is the default 1.333). */
static void apply_salinity(struct cli *c)
{
    for (size_t k = 0; c->job.channels[0].name[0] && k < c->job.channel_count; k++)
        c->job.channels[k].ior = ct_water_ior(c->job.channels[k].wavelength_nm, 20, c->salinity);
    if (c->salinity_given && !c->ior_given) c->job.ior = ct_water_ior(589.3, 20, c->salinity);
}

/* The water the overrides start from: --water NAME or --chlorophyll C
 * wherever it stands, else coastal when an override is given (the flags
 * after a preset). */
static int apply_water(struct cli *c, int argc, char **argv)
{
    const char *name = NULL, *chlorophyll = NULL;
    int overrides = 0;
    for (int i = 0; i + 1 < argc; i++) {
        if (!strcmp(argv[i], "--water")) name = argv[i + 1];
        if (!strcmp(argv[i], "--chlorophyll")) chlorophyll = argv[i + 1];
        overrides |= !strcmp(argv[i], "--water-scattering") || !strcmp(argv[i], "--water-absorption") ||
                     !strcmp(argv[i], "--backscatter-fraction");
    }
    if (name && chlorophyll)
        return cli_usage_error("--water and --chlorophyll: give one (a named water, or Case 1 water of chlorophyll C)");
    if (chlorophyll) {
        double v = 0;
        if (parse_double("--chlorophyll", chlorophyll, &v)) return CLI_EXIT_USAGE;
        if (ct_water_case1(v, &c->job.water) != CT_OK)
            return cli_usage_error("--chlorophyll: %s: accepted %g .. %g mg/m^3 (Case 1 water; the range of its "
                                   "absorption fit)", chlorophyll, CT_CHLOROPHYLL_MIN, CT_CHLOROPHYLL_MAX);
        return 0;
    }
    if (!name && !overrides) return 0;
    if (ct_water_preset(name ? name : "coastal", &c->job.water) != CT_OK)
        return cli_usage_error("--water: unknown '%s' (accepted: %s)", name, ct_water_names());
    return 0;
}

/* Which options the command line gave (for the checks between them). */
static unsigned char given[128];

static int parse_args(struct cli *c, int argc, char **argv)
{
    memset(given, 0, sizeof given);
    int rc = is_table_command(c->mode) ? apply_presets(c, argc, argv) : 0;
    if (!rc && is_table_command(c->mode)) rc = apply_water(c, argc, argv);
    if (rc) return rc;
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--preset") == 0 && is_table_command(c->mode)) {  /* applied first */
            i++;
            continue;
        }
        if (!is_table_command(c->mode) && argv[i][0] != '-') {  /* the files info, focus and tonemap read */
            if (c->input_count == CLI_MAX_INPUTS) return cli_usage_error("at most %d files", CLI_MAX_INPUTS);
            c->inputs[c->input_count++] = argv[i];
            continue;
        }
        const struct option *o = find_option(argv[i]);
        if (!o) return cli_usage_error("unknown option '%s' (see caustab %s --help)", argv[i], command_names[c->mode]);
        if (!takes(o, c->mode)) {
            char who[96];
            commands_text(o, who, sizeof who);
            return cli_usage_error("caustab %s does not take %s: %s%s (see caustab %s --help)", command_names[c->mode],
                                   o->name, o->refusal ? o->refusal : "it is for caustab ", o->refusal ? "" : who,
                                   command_names[c->mode]);
        }
        given[o - options] = 1;
        const char *arg = NULL;
        if (o->type != OPT_FLAG) {
            if (i + 1 >= argc) return cli_usage_error("%s needs a value: %s", o->name, o->metavar);
            arg = argv[++i];
        }
        rc = apply(c, o, arg);
        if (rc) return rc;
    }
    return 0;
}

/* --------------------------------------------------------- job set-up */

static int load_heightmap(struct cli *c)
{
    size_t n;
    ct_status st = ct_heightmap_load(c->heightmap, c->height_scale > 0 ? c->height_scale : 1.0,
                                     &c->heights, &n);
    if (st != CT_OK) return cli_usage_error("--heightmap: %s", ct_last_error());
    if (c->size_given && n != c->job.surface.n)
        return cli_usage_error("--size %zu contradicts --heightmap %s, which is %zu x %zu (leave --size out)",
                           c->job.surface.n, c->heightmap, n, n);
    c->job.surface.n = n;
    c->job.surface.heights = c->heights;
    c->job.surface.height_scale = c->height_scale;
    c->job.heightmap_path = c->heightmap;
    ct_file_info in;  /* an RGB height map is read as luminance: say so */
    if (ct_path_has_extension(c->heightmap, ".png") && ct_file_info_read(c->heightmap, &in) == CT_OK) {
        if (in.ndim == 3 && in.dims[2] >= 3 && !c->quiet)
            fprintf(stderr, "caustab: note: %s is %s: its heights are the luminance 0.2126 R + 0.7152 G + 0.0722 B "
                    "of the stored samples%s\n", c->heightmap, in.dims[2] == 4 ? "RGBA" : "RGB",
                    in.dims[2] == 4 ? " (alpha ignored)" : "");
        ct_file_info_free(&in);
    }
    return 0;
}

/* elfouhaily: its own amplitudes and its small waves, unless the line
 * normalizes or damps them; its wave age from one source. */
static int finish_sea_state(struct cli *c)
{
    ct_surface_params *s = &c->job.surface;
    int elf = s->spectrum == CT_SPECTRUM_ELFOUHAILY;
    const char *age = given[find_option("--inverse-wave-age") - options] ? "--inverse-wave-age"
                    : given[find_option("--fetch") - options] ? "--fetch" : NULL;
    if (age && !elf) return cli_usage_error("%s is for --spectrum elfouhaily (the spectrum is %s)", age,
                                            ct_name(CT_NAMES_SPECTRUM, s->spectrum));
    if (given[find_option("--inverse-wave-age") - options] && given[find_option("--fetch") - options])
        return cli_usage_error("--inverse-wave-age and --fetch both set the wave age: give one of them");
    if (!elf) return 0;
    if (!c->rms_given) s->rms_height = s->rms_slope = 0;
    if (!given[find_option("--cutoff") - options]) s->cutoff = 0;
    return 0;
}

static int finish_job(struct cli *c, int slice, int plan)
{
    if (finish_sea_state(c)) return CLI_EXIT_USAGE;
    if (!c->sky_given)  /* the sky follows the water: a clear sky over water that scatters */
        c->job.sky = (ct_sky){.kind = c->job.water.scattering > 0 ? CT_SKY_CLEAR : CT_SKY_NONE};
    if (c->output_count == 0 && !plan)
        return cli_usage_error("no output: give -o OUT.npy (formats: %s)", slice ? ".npy, .exr, .png" : ct_writer_formats());
    if (c->heightmap && ct_path_has_extension(c->heightmap, ".png") && !(c->height_scale > 0))
        return cli_usage_error("--heightmap %s: a PNG heightmap needs --height-scale METERS", c->heightmap);
    if (c->heightmap && load_heightmap(c)) return CLI_EXIT_USAGE;
    if (c->depth_count == 0 && opt_depths(c, find_option("--depths"), "0:2:41")) return CLI_EXIT_USAGE;
    if (c->frames > 0 && !(c->job.surface.loop > 0))
        return cli_usage_error("--frames %zu needs --loop T (the frames span one loop)", c->frames);
    size_t frames = c->frames ? c->frames : 1;
    if (!(c->times = malloc(frames * sizeof *c->times))) return cli_usage_error("out of memory");
    for (size_t f = 0; f < frames; f++)
        c->times[f] = c->time0 + c->job.surface.loop * (double)f / (double)frames;
    c->job.times = c->times;
    c->job.frame_count = frames;
    c->job.animated = c->frames > 0;
    c->job.depths = c->depths;
    c->job.depth_count = c->depth_count;
    if (c->png_white > 0) {
        if (!(c->png_whites = malloc(c->depth_count * sizeof *c->png_whites))) return cli_usage_error("out of memory");
        for (size_t d = 0; d < c->depth_count; d++) c->png_whites[d] = c->png_white;
        c->job.options.png_white = c->png_whites;
    }
    c->job.outputs = c->outputs;
    c->job.output_count = c->output_count;
    c->job.options.stats_aperture = c->aperture;
    apply_salinity(c);
    return 0;
}


/* 80% of physical memory: the default --max-memory. */
static size_t default_max_memory(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    return pages > 0 && size > 0 ? (size_t)((double)pages * (double)size * 0.8) : 0;
}

/* Options that only some commands take, and options that need others. */
/* An option that cannot shape the chosen surface is refused, not ignored. */
static int check_surface_options(const struct cli *c)
{
    ct_surface_kind kind = c->job.surface.kind;
    for (size_t i = 0; i < OPTION_COUNT; i++) {
        if (!given[i] || !options[i].surfaces || (options[i].surfaces & (1u << kind))) continue;
        const char *what = kind == CT_SURFACE_HEIGHTMAP ? "a --heightmap, whose heights are given (one still surface)"
                                                         : ct_name(CT_NAMES_SURFACE, kind);
        return cli_usage_error("%s has no effect on %s%s: leave it out", options[i].name,
                               kind == CT_SURFACE_HEIGHTMAP ? "" : "--surface ", what);
    }
    if (given[find_option("--height-scale") - options] && c->heightmap &&
        !ct_path_has_extension(c->heightmap, ".png"))
        return cli_usage_error("--height-scale is for PNG heightmaps: %s holds heights in meters", c->heightmap);
    return 0;
}

/* An option for one format's outputs with no output of that format (a plan
 * without outputs plans the compute alone: it takes them). */
static int check_format_options(const struct cli *c)
{
    for (size_t i = 0; c->output_count && i < OPTION_COUNT; i++) {
        if (!given[i] || !options[i].format) continue;
        int any = 0;
        for (size_t o = 0; o < c->output_count; o++) any |= ct_path_has_extension(c->outputs[o], options[i].format);
        if (!any)
            return cli_usage_error("%s shapes %s outputs, and there is none: add -o NAME%s or leave it out",
                                   options[i].name, options[i].format, options[i].format);
    }
    return 0;
}

static int check_combinations(const struct cli *c)
{
    if (check_surface_options(c) || check_format_options(c)) return CLI_EXIT_USAGE;
    int slice = c->mode == CLI_SLICE;
    if (slice && !c->section_axis) return cli_usage_error("slice needs --y Y (a line along x) or --x X (along y)");
    if (!slice && c->section_axis) return cli_usage_error("--x and --y are for caustab slice; build makes whole tables");
    if (slice && c->frames) return cli_usage_error("--frames: a slice is one frame (use --time T)");
    if (c->json && c->mode != CLI_PLAN) return cli_usage_error("--json is for caustab plan");
    if (c->ranks && c->mode != CLI_PLAN)
        return cli_usage_error("--ranks is for caustab plan (build/caustab-mpi takes its ranks from mpirun -n)");
    ct_propagator_kind kind = c->job.propagator;
    int geometric = ct_propagator_kind_geometric(kind);
    if (c->wavelength_given && geometric)
        return cli_usage_error("--wavelength is for the wave propagators (--propagator asm or fresnel); %s is "
                               "geometric optics, without a wavelength", ct_name(CT_NAMES_PROPAGATOR, kind));
    if (c->job.fresnel && !geometric)
        return cli_usage_error("--fresnel is for --propagator ray and beam (a wave's screen is pure phase)");
    if (c->ior_given && c->job.channels[0].name[0])
        return cli_usage_error("--ior is for mono tables: --channels gives each channel water's index at its "
                               "wavelength");
    if (c->job.channels[0].name[0] && slice)
        return cli_usage_error("--channels is for tables: a slice is mono");
    if (c->job.supersample && !geometric)
        return cli_usage_error("--rays is for --propagator ray and beam (%s is a wave)", ct_name(CT_NAMES_PROPAGATOR, kind));
    if ((c->job.disk_resolve || c->job.beam_tolerance > 0) && kind != CT_PROP_BEAM)
        return cli_usage_error("--%s is for --propagator beam (%s has no cells)",
                               c->job.disk_resolve ? "disk-resolve" : "beam-tolerance", ct_name(CT_NAMES_PROPAGATOR, kind));
    if (c->job.disk_resolve && !c->job.supersample)
        return cli_usage_error("--disk-resolve is for a uniform beam (--rays S): without --rays the refinement "
                               "chooses the disk's grid itself (--beam-tolerance sets its bound)");
    if (c->job.beam_tolerance > 0 && c->job.supersample)
        return cli_usage_error("--beam-tolerance bounds the default refinement: --rays %zu fixes the cells "
                               "instead (give one or the other)", c->job.supersample);
    if (c->job.resume && !c->frames)  /* slices and plans too, which ct_job_run's check does not see */
        return cli_usage_error("--resume continues an animation (--frames F); a still is built whole");
    return 0;
}

/* What info, focus and tonemap need of their files. */
static int check_files(const struct cli *c)
{
    const char *name = command_names[c->mode];
    if (c->mode == CLI_INFO && c->input_count < 1)
        return cli_usage_error("usage: caustab info FILE... (.npy, .vdb, .exr, .df3, .png)");
    if (c->mode == CLI_FOCUS && c->input_count != 1)
        return cli_usage_error("usage: caustab focus TABLE.npy|SLICE.npy [--json]: one file (see caustab focus --help)");
    if (c->mode == CLI_TONEMAP && (c->input_count != 1 || c->output_count != 1))
        return cli_usage_error("usage: caustab %s IN.exr -o OUT.png [--exposure STOPS] [--white W]: one input, one "
                               "output (see caustab %s --help)", name, name);
    return 0;
}

int cli_parse(struct cli *c, enum cli_mode mode, int argc, char **argv)
{
    memset(c, 0, sizeof *c);
    c->mode = mode;
    c->white = 8;  /* tonemap: the luminance that maps to white */
    if (!is_table_command(mode)) {
        int rc = parse_args(c, argc, argv);
        return rc ? rc : check_files(c);
    }
    ct_job_default(&c->job);
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    c->job.threads = cores > 0 ? (int)(cores < 64 ? cores : 64) : 1;
    c->job.max_memory = default_max_memory();
    int rc = parse_args(c, argc, argv);
    int fresnel_given = given[find_option("--fresnel") - options];
    if (!rc && fresnel_given && c->no_fresnel) rc = cli_usage_error("--fresnel and --no-fresnel: give one");
    if (c->no_fresnel || (!ct_propagator_kind_geometric(c->job.propagator) && !fresnel_given))
        c->job.fresnel = 0;  /* a preset's (sea) is for the rays and beams: a wave's screen has none */
    if (!rc) rc = check_combinations(c);
    if (!rc) rc = finish_job(c, mode == CLI_SLICE, mode == CLI_PLAN);
    return rc;
}

void cli_free(struct cli *c)
{
    free(c->depths);
    free(c->times);
    free(c->heights);
    free(c->png_whites);
    c->depths = c->times = c->heights = c->png_whites = NULL;
}

int cli_exit_code(ct_status st)
{
    static const int codes[] = {
        [CT_OK] = 0, [CT_EINVAL] = CLI_EXIT_USAGE, [CT_EFORMAT] = CLI_EXIT_USAGE, [CT_ENOENT] = CLI_EXIT_USAGE,
        [CT_EIO] = CLI_EXIT_IO, [CT_ENOMEM] = CLI_EXIT_IO, [CT_ELIMIT] = CLI_EXIT_USAGE, [CT_EFFTW] = CLI_EXIT_IO,
        [CT_ETHREAD] = CLI_EXIT_IO, [CT_ECANCELED] = CLI_EXIT_IO,
    };
    return (size_t)st < sizeof codes / sizeof codes[0] ? codes[st] : CLI_EXIT_IO;
}

const char *cli_library_error(void)
{
    static _Thread_local char text[700];
    const char *flag = cli_flag_of(ct_last_error_field());
    if (!flag) return ct_last_error();
    snprintf(text, sizeof text, "%s: %s", flag, ct_last_error());
    return text;
}
