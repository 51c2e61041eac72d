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

#include <stdlib.h>
#include <string.h>

ct_status ct_sidecar_write(const char *tmp, const char *path, const ct_table_info *in)
{
    struct ct_text o = {.fp = fopen(tmp, "w")};
    if (!o.fp) CT_FAIL(CT_EIO, "%s: cannot open", path);
    ct_text_put(&o, "{\n");
    ct_params_json(&o, in);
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

void ct_table_id(const ct_table_info *in, char id[CT_JOB_ID_LEN + 1])
{
    char *text = NULL;
    size_t len = 0;
    struct ct_text o = {.fp = open_memstream(&text, &len)};
    uint64_t h = 0xcbf29ce484222325ULL;
    if (o.fp) {
        ct_params_json(&o, in);
        const ct_output_options *op = &in->options;
        ct_text_put(&o, "options %d %d %d %.17g %.17g %d\n", op->exr_half, op->exr_multipart, op->df3_bits, op->png_exposure,
            op->png_percentile, (int)op->exr_compression);
        if (op->vdb_tolerance > 0 || op->vdb_up)  /* only when set: the ids of earlier tables stay */
            ct_text_put(&o, "vdb %.17g %d\n", op->vdb_tolerance, op->vdb_up);
        if ((op->png_bits && op->png_bits != 16) || op->png_srgb)
            ct_text_put(&o, "png %d %d\n", op->png_bits, op->png_srgb);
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
