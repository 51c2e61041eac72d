/*
 * params.c -- the one table of a table's recorded parameters (params.h),
 * and its writers: the sidecar's JSON members, line by line as the table
 * groups them (the text is what the table id hashes, so a line's layout is
 * part of the table), and each parameter a .vdb or an EXR records, by the
 * name it has there. A parameter the table does not list is recorded
 * nowhere: adding one is its field and its line.
 */
#define _POSIX_C_SOURCE 200809L
#include "io/params.h"
#include "io/writer.h"  /* struct ct_surface_field */
#include "screen/light.h"  /* ct_sun_elevation_deg */
#include "core/base.h"

#include <stdarg.h>
#include <stddef.h>
#include <string.h>

void ct_text_put(struct ct_text *o, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (!o->failed && vfprintf(o->fp, fmt, ap) < 0) o->failed = 1;
    va_end(ap);
}

static void put_string(struct ct_text *o, const char *s)
{
    ct_text_put(o, "\"");
    for (; s && *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') ct_text_put(o, "\\%c", c);
        else if (c < 0x20) ct_text_put(o, "\\u%04x", c);
        else ct_text_put(o, "%c", c);
    }
    ct_text_put(o, "\"");
}

static void put_array(struct ct_text *o, const double *v, size_t count)
{
    ct_text_put(o, "[");
    for (size_t i = 0; i < count; i++) ct_text_put(o, "%s%.17g", i ? ", " : "", v[i]);
    ct_text_put(o, "]");
}

/* Which groups of parameters decide each kind of surface. */
enum { AMPLITUDE = 1, SINE = 2, RADIUS = 4, OCEAN = 8, HEIGHTMAP = 16 };
static const unsigned surface_groups[] = {
    [CT_SURFACE_OCEAN] = OCEAN, [CT_SURFACE_SINE] = AMPLITUDE | SINE, [CT_SURFACE_BUMP] = AMPLITUDE | RADIUS,
    [CT_SURFACE_STEP] = AMPLITUDE, [CT_SURFACE_HEIGHTMAP] = HEIGHTMAP,
};

size_t ct_surface_fields(const ct_table_info *in, struct ct_surface_field out[CT_SURFACE_FIELDS])
{
    const ct_surface_params *s = in->surface;
    size_t k = 0;
    if (!s) return 0;
    unsigned g = (size_t)s->kind < sizeof surface_groups / sizeof *surface_groups ? surface_groups[s->kind] : 0;
#define TEXT(N, V) out[k++] = (struct ct_surface_field){.name = N, .text = V}
#define NUMBER(N, V) out[k++] = (struct ct_surface_field){.name = N, .number = V}
#define INTEGER(N, V) out[k++] = (struct ct_surface_field){.name = N, .whole = (unsigned long long)(V), .integer = 1}
    TEXT("kind", ct_name(CT_NAMES_SURFACE, s->kind));
    if (g & AMPLITUDE) NUMBER("amplitude", s->amplitude);
    if (g & SINE) NUMBER("sine_period", s->sine_period), INTEGER("sine_dims", s->sine_dims);
    if (g & RADIUS) NUMBER("radius", s->radius);
    if (g & OCEAN) {
        TEXT("spectrum", ct_name(CT_NAMES_SPECTRUM, s->spectrum));
        NUMBER("wind", s->wind), NUMBER("direction_deg", s->direction_deg);
        NUMBER("rms_height", s->rms_height), NUMBER("rms_slope", s->rms_slope);
        NUMBER("cutoff", s->cutoff), NUMBER("water_depth", s->water_depth);
        INTEGER("seed", s->seed), NUMBER("loop", s->loop), NUMBER("speed", s->speed);
        if (s->spectrum == CT_SPECTRUM_ELFOUHAILY)  /* only for it: the ids of the others stay */
            NUMBER("inverse_wave_age", ct_surface_inverse_wave_age(s)),
            NUMBER("fetch", s->fetch);
    }
    if (g & HEIGHTMAP) {
        TEXT("heightmap", in->heightmap ? in->heightmap : "");
        if (s->height_scale > 0) NUMBER("height_scale", s->height_scale);
    }
#undef TEXT
#undef NUMBER
#undef INTEGER
    return k;
}

static void put_surface(struct ct_text *o, const ct_table_info *in)
{
    struct ct_surface_field f[CT_SURFACE_FIELDS];
    size_t count = ct_surface_fields(in, f);
    ct_text_put(o, "{");
    for (size_t i = 0; i < count; i++) {
        ct_text_put(o, "%s\"%s\": ", i ? ", " : "", f[i].name);
        if (f[i].text) put_string(o, f[i].text);
        else if (f[i].integer) ct_text_put(o, "%llu", f[i].whole);
        else ct_text_put(o, "%.17g", f[i].number);
    }
    ct_text_put(o, "}");
}


/* The composites: members that are more than a value. */
static void put_depths(struct ct_text *o, const ct_table_info *in) { put_array(o, in->depths, in->depth_count); }
static void put_times(struct ct_text *o, const ct_table_info *in) { put_array(o, in->times, in->frame_count); }

static void put_line(struct ct_text *o, const ct_table_info *in)
{
    ct_text_put(o, "{\"along\": \"%c\", \"%s\": %.17g}", in->section_axis, in->section_axis == 'x' ? "y" : "x",
        in->section_position);
}

static void put_channels(struct ct_text *o, const ct_table_info *in)
{
    ct_text_put(o, "[");
    for (size_t c = 0; c < in->channel_count; c++) {
        ct_text_put(o, "%s{\"name\": ", c ? ", " : "");
        put_string(o, in->channels[c].name);
        ct_text_put(o, ", \"wavelength_nm\": %.17g, \"ior\": %.17g}", in->channels[c].wavelength_nm, in->channels[c].ior);
    }
    ct_text_put(o, "]");
}

/* Derived values. */
static int colour(const ct_table_info *in) { return in->channels != NULL; }
static const char *layout(const ct_table_info *in)
{
    return in->section_axis == 'x' ? "[depth][x]" : in->section_axis == 'y' ? "[depth][y]"
         : in->animated ? (colour(in) ? "[frame][depth][y][x][channel]" : "[frame][depth][y][x]")
         : colour(in) ? "[depth][y][x][channel]" : "[depth][y][x]";
}
static const char *dtype(const ct_table_info *in) { return in->precision == CT_DOUBLE ? "<f8" : "<f4"; }
static const char *program(const ct_table_info *in) { (void)in; return "caustab"; }
static const char *version(const ct_table_info *in) { (void)in; return CT_VERSION; }
static double simulation_n(const ct_table_info *in) { return (double)(in->grid_n ? in->grid_n : in->out_n); }
static double elevation(const ct_table_info *in) { return ct_sun_elevation_deg(&in->sun); }

/* When a parameter applies. */
static int is_section(const ct_table_info *in) { return in->section_axis != 0; }
static int downsampled(const ct_table_info *in) { return in->grid_n > in->out_n; }
static int has_surface(const ct_table_info *in) { return in->surface != NULL; }
static int has_water(const ct_table_info *in) { return in->water.scattering > 0; }
static int has_chlorophyll(const ct_table_info *in) { return in->water.chlorophyll > 0; }
static int has_sky(const ct_table_info *in) { return in->sky.kind != CT_SKY_NONE; }

static double backscatter(const ct_table_info *in)
{
    return ct_water_backscatter_fraction(&in->water);
}

/* One parameter. Where it lives: a field at offset (get and text NULL),
 * or a value the functions derive. The sidecar writes the members of a
 * line joined by ", ", each line ended by ",\n"; opens puts the member
 * into a nested object of that name, closed after the member that
 * closes it. */
struct ct_param {
    const char *key;                  /* the sidecar's name */
    const char *unit;                 /* "m", "deg", "nm", "" */
    enum ct_param_kind kind;
    size_t offset;                    /* in ct_table_info */
    double (*get)(const ct_table_info *);       /* a derived REAL or COUNT */
    const char *(*text)(const ct_table_info *); /* a derived TEXT */
    ct_name_set names;                /* NAME */
    void (*members)(struct ct_text *o, const ct_table_info *in); /* MEMBERS */
    int (*applies)(const ct_table_info *in);   /* NULL: every table */
    const char *opens;                /* a nested object begins with it */
    int closes;                       /* ... and ends after it */
    int ends_line;                    /* the sidecar's line ends after it */
    const char *vdb, *exr;            /* its name there; NULL: not recorded there */
};

#define AT(field) .offset = offsetof(ct_table_info, field)
static const struct ct_param params[] = {
    {"program", "", CT_PARAM_TEXT, .text = program},
    {"version", "", CT_PARAM_TEXT, .text = version, .ends_line = 1},
    {"layout", "", CT_PARAM_TEXT, .text = layout},
    {"dtype", "", CT_PARAM_TEXT, .text = dtype, .ends_line = 1},
    {"line", "m", CT_PARAM_MEMBERS, .members = put_line, .applies = is_section, .ends_line = 1},
    {"n", "", CT_PARAM_COUNT, AT(out_n)},
    {"simulation_n", "", CT_PARAM_COUNT, .get = simulation_n},
    {"tile", "m", CT_PARAM_REAL, AT(tile), .vdb = "tile", .exr = "tile"},
    {"dx", "m", CT_PARAM_REAL, AT(dx), .ends_line = 1, .vdb = "dx", .exr = "dx"},
    {"out_filter", "", CT_PARAM_NAME, AT(out_filter), .names = CT_NAMES_OUT_FILTER, .applies = downsampled, .ends_line = 1},
    {"depths", "m", CT_PARAM_MEMBERS, .members = put_depths, .ends_line = 1},
    {"times", "s", CT_PARAM_MEMBERS, .members = put_times, .ends_line = 1},
    {"frames", "", CT_PARAM_COUNT, AT(frame_count)},
    {"wavelength", "m", CT_PARAM_REAL, AT(wavelength), .vdb = "wavelength", .exr = "wavelength"},
    {"wavelength_rule", "", CT_PARAM_NAME, AT(wavelength_rule), .names = CT_NAMES_WAVELENGTH, .vdb = "wavelength_rule"},
    {"ior", "", CT_PARAM_REAL, AT(ior), .ends_line = 1, .vdb = "ior", .exr = "ior"},
    {"propagator", "", CT_PARAM_NAME, AT(propagator), .names = CT_NAMES_PROPAGATOR, .vdb = "propagator"},
    {"precision", "", CT_PARAM_NAME, AT(precision), .names = CT_NAMES_PRECISION},
    {"rays", "", CT_PARAM_COUNT, AT(supersample), .ends_line = 1},
    {"elevation_deg", "deg", CT_PARAM_REAL, .get = elevation, .opens = "sun", .vdb = "sun_elevation_deg"},
    {"azimuth_deg", "deg", CT_PARAM_REAL, AT(sun.azimuth_deg), .vdb = "sun_azimuth_deg"},
    {"radius_deg", "deg", CT_PARAM_REAL, AT(sun.radius_deg), .closes = 1, .ends_line = 1, .vdb = "sun_radius_deg"},
    {"fresnel", "", CT_PARAM_BOOL, AT(fresnel), .vdb = "fresnel"},
    {"irradiance", "", CT_PARAM_REAL, AT(irradiance), .ends_line = 1, .vdb = "irradiance"},
    {"channels", "nm", CT_PARAM_MEMBERS, .members = put_channels, .applies = colour, .ends_line = 1},
    {"surface", "m", CT_PARAM_MEMBERS, .members = put_surface, .applies = has_surface, .ends_line = 1},
    /* later lines: only where they apply, so earlier tables keep their ids */
    {"scattering", "1/m", CT_PARAM_REAL, AT(water.scattering), .opens = "water", .applies = has_water,
     .vdb = "water_scattering", .exr = "water_scattering"},
    {"absorption", "1/m", CT_PARAM_REAL, AT(water.absorption), .applies = has_water, .vdb = "water_absorption"},
    {"chlorophyll", "mg/m^3", CT_PARAM_REAL, AT(water.chlorophyll), .applies = has_chlorophyll,
     .vdb = "water_chlorophyll", .exr = "water_chlorophyll"},
    {"backscatter", "", CT_PARAM_REAL, .get = backscatter, .applies = has_water, .closes = 1, .ends_line = 1,
     .vdb = "water_backscatter"},
    {"sky", "", CT_PARAM_NAME, AT(sky.kind), .names = CT_NAMES_SKY, .applies = has_sky, .vdb = "sky", .exr = "sky"},
    {"sky_fraction", "", CT_PARAM_REAL, AT(sky.fraction), .applies = has_sky, .ends_line = 1, .vdb = "sky_fraction"},
};
#undef AT
#define PARAM_COUNT (sizeof params / sizeof params[0])

static const void *at(const ct_table_info *in, const struct ct_param *p) { return (const char *)in + p->offset; }

/* Its value, names and flags resolved (MEMBERS: none). */
static struct ct_param_value value_of(const ct_table_info *in, const struct ct_param *p)
{
    struct ct_param_value v = {.kind = p->kind};
    switch (p->kind) {
    case CT_PARAM_REAL: v.real = p->get ? p->get(in) : *(const double *)at(in, p); break;
    case CT_PARAM_COUNT: v.count = p->get ? (size_t)p->get(in) : *(const size_t *)at(in, p); break;
    case CT_PARAM_NAME: v.kind = CT_PARAM_TEXT, v.text = ct_name(p->names, *(const int *)at(in, p)); break;
    case CT_PARAM_BOOL: v.count = *(const int *)at(in, p) != 0; break;
    case CT_PARAM_TEXT: v.text = p->text(in); break;
    case CT_PARAM_MEMBERS: break;
    }
    return v;
}

static void put_value(struct ct_text *o, const ct_table_info *in, const struct ct_param *p)
{
    struct ct_param_value v = value_of(in, p);
    if (p->kind == CT_PARAM_MEMBERS) p->members(o, in);
    else if (p->kind == CT_PARAM_BOOL) ct_text_put(o, "%s", v.count ? "true" : "false");
    else if (v.kind == CT_PARAM_REAL) ct_text_put(o, "%.17g", v.real);
    else if (v.kind == CT_PARAM_COUNT) ct_text_put(o, "%zu", v.count);
    else put_string(o, v.text);
}

void ct_params_json(struct ct_text *o, const ct_table_info *in)
{
    int line_start = 1;
    for (size_t i = 0; i < PARAM_COUNT; i++) {
        const struct ct_param *p = &params[i];
        if (p->applies && !p->applies(in)) continue;
        ct_text_put(o, line_start ? "  " : ", ");
        if (p->opens) ct_text_put(o, "\"%s\": {", p->opens);
        ct_text_put(o, "\"%s\": ", p->key);
        put_value(o, in, p);
        if (p->closes) ct_text_put(o, "}");
        if (p->ends_line) ct_text_put(o, ",\n");
        line_start = p->ends_line;
    }
}

int ct_params_each(const ct_table_info *in, enum ct_param_target target, ct_param_fn fn, void *user)
{
    for (size_t i = 0; i < PARAM_COUNT; i++) {
        const struct ct_param *p = &params[i];
        const char *name = target == CT_PARAM_VDB ? p->vdb : p->exr;
        if (!name || (p->applies && !p->applies(in))) continue;
        struct ct_param_value v = value_of(in, p);
        /* a flag is a number in files without booleans (0 or 1) */
        if (p->kind == CT_PARAM_BOOL) v = (struct ct_param_value){.kind = CT_PARAM_REAL, .real = (double)v.count};
        int rc = fn(user, name, &v);
        if (rc) return rc;
    }
    return 0;
}
