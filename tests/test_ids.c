/*
 * test_ids.c -- the table id that --resume compares, and the copy of a
 * job into a table's record:
 *   - each format option that changes a file's values changes the id, and
 *     a value that means the default (png_bits 16 = 0) does not;
 *   - each recorded parameter changes the id;
 *   - ct_job_table_info carries the job's values (a job filled with
 *     distinct values arrives whole in the record).
 */
#include "io/sidecar.h"
#include "job/prepare.h"
#include "core/base.h"
#include "caustab.h"
#include "check.h"

#include <string.h>

static const double depths[] = {0.1, 0.5};
static const double times[] = {0};

static ct_table_info base_info(ct_surface_params *sp)
{
    ct_surface_params_default(sp);
    sp->n = 16;
    return (ct_table_info){.out_n = 16, .grid_n = 16, .depth_count = 2, .depths = depths, .frame_count = 1,
                           .times = times, .tile = 1, .dx = 1.0 / 16, .wavelength = 5e-7, .ior = 1.333,
                           .surface = sp, .supersample = 1, .channel_count = 1};
}

static void id_of(const ct_table_info *in, char id[CT_JOB_ID_LEN + 1]) { ct_table_id(in, id); }

struct change {
    const char *name;
    void (*apply)(ct_table_info *);
};

static void exr_half(ct_table_info *i) { i->options.exr_half = 1; }
static void exr_multipart(ct_table_info *i) { i->options.exr_multipart = 1; }
static void exr_compression(ct_table_info *i) { i->options.exr_compression = (ct_exr_compression)1; }
static void df3_bits(ct_table_info *i) { i->options.df3_bits = 8; }
static void png_exposure(ct_table_info *i) { i->options.png_exposure = 1; }
static void png_percentile(ct_table_info *i) { i->options.png_percentile = 90; }
static void png_bits(ct_table_info *i) { i->options.png_bits = 8; }
static void png_srgb(ct_table_info *i) { i->options.png_srgb = 1; }
static void vdb_tolerance(ct_table_info *i) { i->options.vdb_tolerance = 1e-3; }
static void vdb_up(ct_table_info *i) { i->options.vdb_up = CT_VDB_Z_UP; }
static void stats_aperture(ct_table_info *i) { i->options.stats_aperture = 0.01; }
static void sun_elevation(ct_table_info *i) { i->sun.elevation_deg = 60; }
static void sun_azimuth(ct_table_info *i) { i->sun.azimuth_deg = 30; }
static void sun_radius(ct_table_info *i) { i->sun.radius_deg = 0.2665; }
static void ior(ct_table_info *i) { i->ior = 1.339; }
static void fresnel(ct_table_info *i) { i->fresnel = 1; }
static void irradiance(ct_table_info *i) { i->irradiance = 1000; }
static void propagator(ct_table_info *i) { i->propagator = CT_PROP_RAY; }
static void wavelength(ct_table_info *i) { i->wavelength = 6e-7; }
static void water(ct_table_info *i) { i->water.scattering = 0.2; }
static void sky(ct_table_info *i) { i->sky.kind = CT_SKY_CLEAR; }

static const struct change changes[] = {
    {"exr_half", exr_half}, {"exr_multipart", exr_multipart}, {"exr_compression", exr_compression},
    {"df3_bits", df3_bits}, {"png_exposure", png_exposure}, {"png_percentile", png_percentile},
    {"png_bits", png_bits}, {"png_srgb", png_srgb}, {"vdb_tolerance", vdb_tolerance}, {"vdb_up", vdb_up},
    {"stats_aperture", stats_aperture},
    {"sun elevation", sun_elevation}, {"sun azimuth", sun_azimuth}, {"sun radius", sun_radius}, {"ior", ior},
    {"fresnel", fresnel}, {"irradiance", irradiance}, {"propagator", propagator}, {"wavelength", wavelength},
    {"water", water}, {"sky", sky},
};

static void test_changes(void)
{
    ct_surface_params sp;
    ct_table_info in = base_info(&sp);
    char base[CT_JOB_ID_LEN + 1], id[CT_JOB_ID_LEN + 1];
    id_of(&in, base);
    size_t same = 0;
    char names[512] = "";
    for (size_t c = 0; c < sizeof changes / sizeof *changes; c++) {
        ct_table_info t = base_info(&sp);
        changes[c].apply(&t);
        id_of(&t, id);
        if (!strcmp(id, base)) same++, strncat(names, changes[c].name, sizeof names - strlen(names) - 2), strcat(names, " ");
    }
    CHECK(same == 0, "each format option and parameter that changes a table changes its id", "unchanged by: %s", names);
    ct_table_info t = base_info(&sp);
    char plain[CT_JOB_ID_LEN + 1];
    water(&t);
    id_of(&t, plain);
    t.water.chlorophyll = 1;
    id_of(&t, id);
    CHECK(strcmp(id, plain) != 0, "the water's chlorophyll changes the id (its absorption spectrum)", "%s", id);
    t = base_info(&sp);
    t.options.png_bits = 16;
    id_of(&t, id);
    CHECK(!strcmp(id, base), "png_bits 16 (its default spelled out) keeps the id", "%s vs %s", id, base);
    t = base_info(&sp);
    t.options.png_sheet = 1;
    id_of(&t, id);
    CHECK(!strcmp(id, base), "png_sheet (which files, not their values) keeps the id", "%s vs %s", id, base);
}

/* A job whose carried fields all differ from a zeroed job's. */
static void distinct_job(ct_job *j, ct_surface_params *sp)
{
    ct_job_default(j);
    *sp = j->surface;
    j->surface.tile = 2.5;
    j->surface.n = 64;
    j->out_size = 32;
    j->out_filter = CT_OUT_BAND;
    j->depths = depths, j->depth_count = 2, j->times = times, j->frame_count = 1, j->animated = 1;
    j->ior = 1.34, j->precision = CT_DOUBLE, j->propagator = CT_PROP_RAY, j->wavelength_rule = CT_WAVELENGTH_GIVEN;
    j->options.df3_bits = 8, j->options.png_exposure = 0.5;
    j->sun.elevation_deg = 55, j->sun.azimuth_deg = 12, j->sun.radius_deg = 0.3;
    j->fresnel = 1, j->irradiance = 900, j->frame_begin = 1, j->frame_end = 3;
    j->heightmap_path = "h.npy", j->supersample = 3, j->threads = 2;
    j->water = (ct_water){.scattering = 0.3, .absorption = 0.1, .backscatter = 0.02, .chlorophyll = 2};
    j->sky = (ct_sky){.kind = CT_SKY_FRACTION, .fraction = 0.25};
}

static void test_carry(void)
{
    ct_job j;
    ct_surface_params sp;
    distinct_job(&j, &sp);
    ct_job_result res = {.wavelength = 4e-7};
    ct_table_info in = ct_job_table_info(&j, &res);
    int ok = in.out_n == 32 && in.grid_n == 64 && in.out_filter == CT_OUT_BAND && in.depth_count == 2 &&
             in.depths == depths && in.frame_count == 1 && in.animated == 1 && in.times == times && in.tile == 2.5 &&
             in.dx == 2.5 / 32 && in.wavelength == 4e-7 && in.ior == 1.34 && in.precision == CT_DOUBLE &&
             in.propagator == CT_PROP_RAY && in.wavelength_rule == CT_WAVELENGTH_GIVEN && in.surface == &j.surface &&
             !strcmp(in.heightmap, "h.npy") && in.options.df3_bits == 8 && in.options.png_exposure == 0.5 &&
             in.supersample == 3 && in.sun.elevation_deg == 55 && in.sun.azimuth_deg == 12 &&
             in.sun.radius_deg == 0.3 && in.fresnel == 1 && in.irradiance == 900 && in.channel_count == 1 &&
             !in.channels && in.frame_begin == 1 && in.frame_end == 3 && in.threads == 2 && !in.job_id[0] &&
             in.water.scattering == 0.3 && in.water.absorption == 0.1 && in.water.backscatter == 0.02 &&
             in.water.chlorophyll == 2 &&
             in.sky.kind == CT_SKY_FRACTION && in.sky.fraction == 0.25;
    CHECK(ok, "ct_job_table_info carries every recorded field of the job", "a field was not carried");
}

int main(void)
{
    test_changes();
    test_carry();
    return check_failed != 0;
}
