/*
 * sidecar.c -- the JSON file beside a table that records every parameter
 * needed to rebuild it or to place it in a scene: grid, depths, times,
 * optics, surface and program version.
 */
#define _POSIX_C_SOURCE 200809L
#include "io/sidecar.h"
#include "io/writer.h"
#include "core/base.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

struct out {
    FILE *fp;
    int failed;
};

static void put(struct out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(struct out *o, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (!o->failed && vfprintf(o->fp, fmt, ap) < 0) o->failed = 1;
    va_end(ap);
}

static void put_string(struct out *o, const char *s)
{
    put(o, "\"");
    for (; s && *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') put(o, "\\%c", c);
        else if (c < 0x20) put(o, "\\u%04x", c);
        else put(o, "%c", c);
    }
    put(o, "\"");
}

static void put_array(struct out *o, const double *v, size_t count)
{
    put(o, "[");
    for (size_t i = 0; i < count; i++) put(o, "%s%.17g", i ? ", " : "", v[i]);
    put(o, "]");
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

static void put_surface(struct out *o, const ct_table_info *in)
{
    struct ct_surface_field f[CT_SURFACE_FIELDS];
    size_t count = ct_surface_fields(in, f);
    put(o, "  \"surface\": {");
    for (size_t i = 0; i < count; i++) {
        put(o, "%s\"%s\": ", i ? ", " : "", f[i].name);
        if (f[i].text) put_string(o, f[i].text);
        else if (f[i].integer) put(o, "%llu", f[i].whole);
        else put(o, "%.17g", f[i].number);
    }
    put(o, "},\n");
}

/* Every parameter of the table, as JSON members (no braces). */
static void describe(struct out *o, const ct_table_info *in)
{
    put(o, "  \"program\": \"caustab\", \"version\": \"%s\",\n", CT_VERSION);
    int colour = in->channels && in->channel_count > 1;
    const char *layout = in->section_axis == 'x' ? "[depth][x]" : in->section_axis == 'y' ? "[depth][y]"
                       : in->animated ? (colour ? "[frame][depth][y][x][channel]" : "[frame][depth][y][x]")
                       : colour ? "[depth][y][x][channel]" : "[depth][y][x]";
    put(o, "  \"layout\": \"%s\", \"dtype\": \"%s\",\n", layout, in->precision == CT_DOUBLE ? "<f8" : "<f4");
    if (in->section_axis)
        put(o, "  \"line\": {\"along\": \"%c\", \"%s\": %.17g},\n", in->section_axis,
            in->section_axis == 'x' ? "y" : "x", in->section_position);
    put(o, "  \"n\": %zu, \"simulation_n\": %zu, \"tile\": %.17g, \"dx\": %.17g,\n", in->n,
        in->sim_n ? in->sim_n : in->n, in->tile, in->dx);
    if (in->sim_n > in->n) {
        put(o, "  \"out_filter\": ");
        put_string(o, ct_name(CT_NAMES_OUT_FILTER, in->out_filter));
        put(o, ",\n");
    }
    put(o, "  \"depths\": ");
    put_array(o, in->depths, in->depth_count);
    put(o, ",\n  \"times\": ");
    put_array(o, in->times, in->frame_count);
    put(o, ",\n  \"frames\": %zu, \"wavelength\": %.17g, \"wavelength_rule\": ", in->frame_count, in->wavelength);
    put_string(o, ct_name(CT_NAMES_WAVELENGTH, in->wavelength_rule));
    put(o, ", \"ior\": %.17g,\n  \"propagator\": ", in->ior);
    put_string(o, ct_name(CT_NAMES_PROPAGATOR, in->propagator));
    put(o, ", \"precision\": ");
    put_string(o, ct_name(CT_NAMES_PRECISION, in->precision));
    put(o, ", \"rays\": %zu,\n  \"sun\": {\"elevation_deg\": %.17g, \"azimuth_deg\": %.17g, \"radius_deg\": %.17g},\n",
        in->rays, 90 - in->sun.zenith_deg, in->sun.azimuth_deg, in->sun.radius_deg);
    put(o, "  \"fresnel\": %s, \"irradiance\": %.17g,\n", in->fresnel ? "true" : "false", in->irradiance);
    if (colour) {
        put(o, "  \"channels\": [");
        for (size_t c = 0; c < in->channel_count; c++) {
            put(o, "%s{\"name\": ", c ? ", " : "");
            put_string(o, in->channels[c].name);
            put(o, ", \"wavelength_nm\": %.17g, \"ior\": %.17g}", in->channels[c].wavelength_nm, in->channels[c].ior);
        }
        put(o, "],\n");
    }
    if (in->surface) put_surface(o, in);
}

ct_status ct_sidecar_write(const char *tmp, const char *path, const ct_table_info *in)
{
    struct out o = {.fp = fopen(tmp, "w")};
    if (!o.fp) CT_FAIL(CT_EIO, "%s: cannot open", path);
    put(&o, "{\n");
    describe(&o, in);
    if (in->job_id[0]) put(&o, "  \"job\": \"%s\",\n", in->job_id);
    put(&o, "  \"units\": {\"length\": \"m\", \"time\": \"s\", \"intensity\": \"%s\"}\n}\n",
        in->irradiance > 0 ? "irradiance on the horizontal plane, in the unit of the irradiance given"
                           : "relative to a flat surface under the same sun (mean 1)");
    if (fclose(o.fp) != 0) o.failed = 1;
    if (o.failed) CT_FAIL(CT_EIO, "%s: write failed", path);
    return CT_OK;
}

static uint64_t fnv1a(uint64_t h, const void *data, size_t bytes)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < bytes; i++) h = (h ^ p[i]) * 0x100000001b3ULL;
    return h;
}

void ct_table_id(const ct_table_info *in, char id[CT_JOB_ID_LEN + 1])
{
    char *text = NULL;
    size_t len = 0;
    struct out o = {.fp = open_memstream(&text, &len)};
    uint64_t h = 0xcbf29ce484222325ULL;
    if (o.fp) {
        describe(&o, in);
        const ct_output_options *op = &in->options;
        put(&o, "options %d %d %d %.17g %.17g %d\n", op->exr_half, op->exr_multipart, op->df3_bits, op->png_exposure,
            op->png_percentile, (int)op->exr_compression);
        if (op->vdb_tolerance > 0 || op->vdb_up)  /* only when set: the ids of earlier tables stay */
            put(&o, "vdb %.17g %d\n", op->vdb_tolerance, op->vdb_up);
        if ((op->png_bits && op->png_bits != 16) || op->png_srgb)
            put(&o, "png %d %d\n", op->png_bits, op->png_srgb);
        for (size_t d = 0; op->png_white && d < in->depth_count; d++) put(&o, "png_white %.17g\n", op->png_white[d]);
        fclose(o.fp);
        h = fnv1a(h, text, len);
    }
    free(text);
    const ct_surface_params *s = in->surface;
    if (s && s->kind == CT_SURFACE_HEIGHTMAP && s->heights)  /* its heights too, not only its name */
        h = fnv1a(h, s->heights, s->n * s->n * sizeof *s->heights);
    snprintf(id, CT_JOB_ID_LEN + 1, "%016llx", (unsigned long long)h);
}
