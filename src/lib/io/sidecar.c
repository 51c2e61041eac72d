/*
 * sidecar.c -- the JSON file beside a table that records every parameter
 * needed to rebuild it or to place it in a scene (the parameter table's:
 * params.c), and the table id that --resume compares: a hash of the same
 * text, the format options and a height map's heights.
 */
#define _POSIX_C_SOURCE 200809L
#include "io/sidecar.h"
#include "io/writer.h"
#include "io/params.h"
#include "core/base.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* The ocean as built: its rms height and slope (expected over time), its
 * slope variance on the tile's modes and, for a spectrum of absolute
 * amplitudes, the whole spectrum's to 10^4 rad/m (what the grid misses is
 * the difference). Derived from the parameters: not in the id. */
static void put_built(struct ct_text *o, const ct_table_info *in)
{
    const ct_surface_params *s = in->surface;
    if (!in->built || !s) return;
    ct_text_put(o, "  \"built\": {\"rms_height\": %.17g, \"rms_slope\": %.17g, \"slope_variance\": %.17g",
                in->built->rms_height, in->built->rms_slope, in->built->rms_slope * in->built->rms_slope);
    if (s->spectrum == CT_SPECTRUM_ELFOUHAILY && !(s->rms_height > 0) && !(s->rms_slope > 0)) {
        ct_text_put(o, ", \"slope_variance_total\": %.17g",
                    ct_elfouhaily_slope_variance(s->wind, ct_surface_inverse_wave_age(s), 1e4));
    }
    ct_text_put(o, "},\n");
}

/* Ray and beam: the elevation below which the waves shadow each other and
 * each frame's share of the surface in shadow. Not in the id. */
static void put_shadows(struct ct_text *o, const ct_table_info *in)
{
    if (!in->shadowed) return;
    ct_text_put(o, "  \"shadows\": {\"onset_elevation_deg\": ");
    if (isnan(in->shadow_onset_deg)) ct_text_put(o, "null");
    else ct_text_put(o, "%.6g", in->shadow_onset_deg);
    ct_text_put(o, ", \"share\": [");
    for (size_t f = 0; f < in->frame_count; f++) ct_text_put(o, "%s%.6g", f ? ", " : "", in->shadowed[f]);
    ct_text_put(o, "]},\n");
}

/* The default beam's refinement: the tolerance, the cells and the disk's
 * grid it chose, the depths drawn finer, and the estimated error at each
 * of the table's depths (ct_beam_refinement_error). Not in the id. */
static void put_refinement(struct ct_text *o, const ct_table_info *in)
{
    const ct_beam_refinement *r = in->refinement;
    if (!r) return;
    ct_text_put(o, "  \"refinement\": {\"tolerance\": %.6g, \"rays\": %zu, ", r->tolerance, r->rays);
    if (r->rays > 1) ct_text_put(o, "\"rays_depths\": [%.6g, %.6g], ", r->rays_from, r->rays_to);
    ct_text_put(o, "\"disk_resolve\": %zu, ", r->disk_resolve);
    if (r->disk_resolve > 1) ct_text_put(o, "\"finer_depths\": [%.6g, %.6g], ", r->finer_from, r->finer_to);
    ct_text_put(o, "\"capped\": %s, \"estimated_error\": [", r->capped ? "true" : "false");
    for (size_t d = 0; d < in->depth_count; d++)
        ct_text_put(o, "%s%.3g", d ? ", " : "", ct_beam_refinement_error(r, in->depths[d]));
    ct_text_put(o, "]},\n");
}

ct_status ct_sidecar_write(const char *tmp, const char *path, const ct_table_info *in)
{
    struct ct_text o = {.fp = fopen(tmp, "w")};
    if (!o.fp) CT_FAIL(CT_EIO, "%s: cannot open", path);
    ct_text_put(&o, "{\n");
    ct_params_json(&o, in);
    put_built(&o, in);
    put_shadows(&o, in);
    put_refinement(&o, in);
    if (in->job_id[0]) ct_text_put(&o, "  \"job\": \"%s\",\n", in->job_id);
    ct_text_put(&o, "  \"units\": {\"length\": \"m\", \"time\": \"s\", \"intensity\": \"%s\"}\n}\n",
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

/* The format options a table id covers, a line of the id's text each
 * group: a group marked always is written whole; the others only when a
 * member is set (not 0 and not its other default), so that adding an
 * option keeps the ids of the tables made before it. Adding a format's
 * option that changes its files' values is its row here. */
struct id_option {
    const char *group;   /* the line it is written on */
    size_t offset;       /* in ct_output_options: an int (or enum), or a double */
    int real;            /* a double */
    int always;          /* its line is written whatever the values */
    int also_default;    /* a second value meaning "unset" (png_bits 16) */
};
#define INT_OPTION(group, field, ...) {group, offsetof(ct_output_options, field), .real = 0, __VA_ARGS__}
#define REAL_OPTION(group, field, ...) {group, offsetof(ct_output_options, field), .real = 1, __VA_ARGS__}
static const struct id_option id_options[] = {
    INT_OPTION("options", exr_half, .always = 1), INT_OPTION("options", exr_multipart, .always = 1),
    INT_OPTION("options", df3_bits, .always = 1), REAL_OPTION("options", png_exposure, .always = 1),
    REAL_OPTION("options", png_percentile, .always = 1), INT_OPTION("options", exr_compression, .always = 1),
    REAL_OPTION("vdb", vdb_tolerance, .always = 0), INT_OPTION("vdb", vdb_up, .always = 0),
    INT_OPTION("png", png_bits, .always = 0, .also_default = 16), INT_OPTION("png", png_srgb, .always = 0),
    REAL_OPTION("stats", stats_aperture, .always = 0),
};
#undef INT_OPTION
#undef REAL_OPTION
#define ID_OPTION_COUNT (sizeof id_options / sizeof *id_options)

static double option_value(const ct_output_options *op, const struct id_option *o)
{
    const char *at = (const char *)op + o->offset;
    return o->real ? *(const double *)at : (double)*(const int *)at;
}

static int option_set(const ct_output_options *op, const struct id_option *o)
{
    double v = option_value(op, o);
    return v != 0 && !(o->also_default && v == o->also_default);
}

/* Each group's line, members in the table's order ("options 0 0 0 0 0 0"). */
static void put_options(struct ct_text *o, const ct_output_options *op)
{
    for (size_t i = 0; i < ID_OPTION_COUNT; i++) {
        const struct id_option *first = &id_options[i];
        size_t end = i;
        int wanted = first->always;
        while (end < ID_OPTION_COUNT && !strcmp(id_options[end].group, first->group))
            wanted |= option_set(op, &id_options[end++]);
        if (wanted) {
            ct_text_put(o, "%s", first->group);
            for (size_t k = i; k < end; k++)
                if (id_options[k].real) ct_text_put(o, " %.17g", option_value(op, &id_options[k]));
                else ct_text_put(o, " %d", (int)option_value(op, &id_options[k]));
            ct_text_put(o, "\n");
        }
        i = end - 1;
    }
}

void ct_table_id(const ct_table_info *in, char id[CT_JOB_ID_LEN + 1])
{
    char *text = NULL;
    size_t len = 0;
    struct ct_text o = {.fp = open_memstream(&text, &len)};
    uint64_t h = 0xcbf29ce484222325ULL;
    if (o.fp) {
        ct_params_json(&o, in);
        const ct_output_options *op = &in->options;
        put_options(&o, op);
        for (size_t d = 0; op->png_white && d < in->depth_count; d++) ct_text_put(&o, "png_white %.17g\n", op->png_white[d]);
        fclose(o.fp);
        h = fnv1a(h, text, len);
    }
    free(text);
    const ct_surface_params *s = in->surface;
    if (s && s->kind == CT_SURFACE_HEIGHTMAP && s->heights)  /* its heights too, not only its name */
        h = fnv1a(h, s->heights, s->n * s->n * sizeof *s->heights);
    snprintf(id, CT_JOB_ID_LEN + 1, "%016llx", (unsigned long long)h);
}
