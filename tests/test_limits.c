/*
 * test_limits.c -- sizes and counts near SIZE_MAX at every entry point that
 * takes them: each must refuse with the limit named (CT_ELIMIT or
 * CT_EINVAL), before allocating, and no size product may wrap. Run under
 * make ubsan (with float-cast-overflow) this also proves no conversion of
 * an out-of-range double to size_t happens on the way.
 */
#include "stack/resample.h"
#include "screen/light.h"
#include "filter/filter.h"
#include "propagate/rays.h"
#include "propagate/beams.h"
#include "core/base.h"
#include "core/text.h"
#include "check.h"

#include <stdlib.h>

#include <stdint.h>
#include <string.h>

static const size_t huge[] = {SIZE_MAX, SIZE_MAX - 1, SIZE_MAX / 2 + 1, (size_t)1 << 32, (size_t)CT_MAX_N + 1};
#define HUGE_COUNT (sizeof huge / sizeof huge[0])

static int refused(ct_status st, const char *word)
{
    return (st == CT_ELIMIT || st == CT_EINVAL) && strstr(ct_last_error(), word) != NULL;
}

static void test_mul_size(void)
{
    CHECK(ct_mul_size(SIZE_MAX, 2) == 0 && ct_mul_size((size_t)1 << 32, (size_t)1 << 32) == 0 &&
          ct_mul_size(SIZE_MAX, 1) == SIZE_MAX && ct_mul_size(0, SIZE_MAX) == 0 &&
          ct_mul_size((size_t)1 << 31, (size_t)1 << 32) == (size_t)1 << 63,
          "ct_mul_size: exact below SIZE_MAX, 0 (refusal) on overflow", "wrong product");
}

static void job_at(ct_job *j, double *depth, double *time, const char **out)
{
    ct_job_default(j);
    j->surface.n = 64;
    j->depths = depth, j->depth_count = 1;
    j->times = time, j->frame_count = 1;
    j->outputs = out, j->output_count = 1;
}

static void test_job(void)
{
    double depth = 0.1, time = 0;
    const char *out[] = {"/nonexistent-dir/limits.vdb"};
    int ok_run = 1, ok_plan = 1, ok_mem = 1;
    char detail[300] = "";
    for (size_t i = 0; i < HUGE_COUNT; i++) {
        ct_job j;
        ct_plan p;
        size_t *fields[] = {&j.surface.n, &j.depth_count, &j.frame_count, &j.supersample};
        const char *words[] = {"65536", "1000000", "100000", "16"};
        const size_t limit[] = {CT_MAX_N, CT_MAX_DEPTHS, CT_MAX_FRAMES, CT_MAX_RAYS};
        for (size_t f = 0; f < 4; f++) {
            job_at(&j, &depth, &time, out);
            *fields[f] = i + 1 < HUGE_COUNT ? huge[i] : limit[f] + 1;  /* the last: just over the limit */
            if (!refused(ct_job_run(&j, NULL, NULL), words[f]))
                ok_run = 0, snprintf(detail, sizeof detail, "run field %zu = %zu: %s", f, huge[i], ct_last_error());
            if (!refused(ct_job_plan(&j, &p), words[f]))
                ok_plan = 0, snprintf(detail, sizeof detail, "plan field %zu = %zu: %s", f, huge[i], ct_last_error());
            size_t m = ct_job_memory(&j);
            if (m == 0 || (f == 0 && huge[i] > ((size_t)1 << 32) && m != SIZE_MAX))
                ok_mem = 0, snprintf(detail, sizeof detail, "memory field %zu = %zu: %zu", f, huge[i], m);
        }
    }
    CHECK(ok_run, "ct_job_run: N, depths, frames, rays near SIZE_MAX refused, the limit named", "%s", detail);
    CHECK(ok_plan, "ct_job_plan: the same, before any set-up", "%s", detail);
    CHECK(ok_mem, "ct_job_memory saturates at SIZE_MAX instead of wrapping", "%s", detail);
    ct_job j;
    job_at(&j, &depth, &time, out);
    j.surface.n = CT_MAX_N;
    j.depth_count = 1;
    j.out_size = SIZE_MAX;
    CHECK(refused(ct_job_run(&j, NULL, NULL), "out_size") && ct_last_error_field() == CT_FIELD_OUT_SIZE, "out_size SIZE_MAX refused, the field named", "%s", ct_last_error());
}

static void test_objects(void)
{
    int ok = 1;
    char detail[300] = "";
    for (size_t i = 0; i < HUGE_COUNT; i++) {
        ct_surface_params sp;
        ct_surface_params_default(&sp);
        sp.n = huge[i];
        ct_surface *s = NULL;
        if (!refused(ct_surface_create(&sp, &s), "65536") || s)
            ok = 0, snprintf(detail, sizeof detail, "surface %zu: %s", huge[i], ct_last_error());
        ct_optics o = {.n = huge[i], .tile = 1, .wavelength = 1e-3, .ior = 1.333};
        ct_propagator *p = NULL;
        if (!refused(ct_propagator_create(&o, &p), "65536") || p)
            ok = 0, snprintf(detail, sizeof detail, "propagator %zu: %s", huge[i], ct_last_error());
        ct_resampler *r = NULL;
        if (ct_resampler_create(huge[i], 4, CT_OUT_AREA, CT_FLOAT, &r) == CT_OK || r)
            ok = 0, snprintf(detail, sizeof detail, "resampler %zu accepted", huge[i]);
        ct_rays *rays = NULL;
        if (ct_rays_create(huge[i], 4, 1, &rays) == CT_OK || ct_rays_create(64, huge[i], 1, &rays) == CT_OK)
            ok = 0, snprintf(detail, sizeof detail, "rays %zu accepted", huge[i]);
        ct_beams *beams = NULL;
        if (ct_beams_create(huge[i], 1, &beams) == CT_OK || ct_beams_create(64, huge[i], &beams) == CT_OK)
            ok = 0, snprintf(detail, sizeof detail, "beams %zu accepted", huge[i]);
        ct_refraction light;
        ct_refraction_init(&light, &(ct_sun){0}, 1.333, 0);
        ct_filters *sun = NULL;
        if (ct_filters_create(huge[i], CT_FLOAT, CT_FFT_ESTIMATE, &sun) == CT_OK || sun)
            ok = 0, snprintf(detail, sizeof detail, "filters %zu accepted", huge[i]);
        double depths[] = {0}, times[] = {0};
        ct_table_info info = {.out_n = huge[i], .depth_count = 1, .depths = depths, .frame_count = 1, .times = times,
                              .tile = 1, .dx = 1.0 / 64};
        const char *paths[] = {"/tmp/caustab-limits.npy", "/tmp/caustab-limits.exr", "/tmp/caustab-limits.vdb",
                               "/tmp/caustab-limits.png", "/tmp/caustab-limits.df3"};
        for (size_t k = 0; k < 5; k++) {
            ct_writer *w = NULL;
            if (ct_writer_open(paths[k], &info, 0, &w) != CT_ELIMIT || w)
                ok = 0, snprintf(detail, sizeof detail, "writer %s n = %zu accepted", paths[k], huge[i]);
            ct_writer_destroy(w);
        }
        info.out_n = 64, info.depth_count = i + 1 < HUGE_COUNT ? huge[i] : (size_t)CT_MAX_DEPTHS + 1;
        ct_writer *w = NULL;
        if (ct_writer_open(paths[0], &info, 0, &w) != CT_ELIMIT || w)
            ok = 0, snprintf(detail, sizeof detail, "writer with %zu depths accepted", huge[i]);
        ct_writer_destroy(w);
    }
    CHECK(ok, "surface, propagator, resampler, rays, sun and every writer refuse sizes near SIZE_MAX", "%s", detail);
}

/* Numbers in text: the fewest digits that read back exactly, whatever the
 * value (a depth of 0.3 m prints 0.3; 1/3 needs 16 digits). */
static void test_shortest(void)
{
    char buf[32];
    int ok = !strcmp(ct_shortest(buf, sizeof buf, 0.3), "0.3") && !strcmp(ct_shortest(buf, sizeof buf, 2.5e-9), "2.5e-09") &&
             !strcmp(ct_shortest(buf, sizeof buf, 0), "0") && !strcmp(ct_shortest(buf, sizeof buf, 1.0 / 3), "0.3333333333333333");  /* Python's repr too */
    uint64_t x = 88172645463325252ULL;
    for (int i = 0; ok && i < 100000; i++) {  /* xorshift: doubles of every exponent */
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        double v;
        memcpy(&v, &x, sizeof v);
        if (v != v || v - v != 0) continue;  /* NaN, infinities */
        ok = strtod(ct_shortest(buf, sizeof buf, v), NULL) == v;
        if (!ok) printf("# %a printed %s\n", v, buf);
    }
    CHECK(ok, "numbers in text: the fewest digits that read back exactly (0.3, not 0.29999999999999999)", "%s", buf);
}

/* Options of a few values refuse the rest, naming the field: vdb_up = 1
 * once wrote +z down silently (only 'z' meant up). */
static void test_output_options(void)
{
    ct_output_options op = {0};
    int ok = ct_check_output_options(&op) == CT_OK;
    op.vdb_up = CT_VDB_Z_UP;
    ok = ok && ct_check_output_options(&op) == CT_OK;
    op.vdb_up = (ct_vdb_axis)1;
    ok = ok && ct_check_output_options(&op) == CT_EINVAL && strstr(ct_last_error(), "vdb_up = 1: accepted CT_VDB_DOWN (0) or CT_VDB_Z_UP");
    op = (ct_output_options){.png_sheet = -1, .df3_bits = 8};
    ok = ok && ct_check_output_options(&op) == CT_OK;
    op.png_bits = 12;
    ok = ok && ct_check_output_options(&op) == CT_EINVAL && strstr(ct_last_error(), "png_bits = 12");
    CHECK(ok, "output options of a few values refuse the rest, naming the field (vdb_up = 1, png_bits = 12)", "%s",
          ct_last_error());
}

/* The version's text and numbers say the same (a bump of one alone fails
 * here), and the library loaded is the header's. */
static void test_version(void)
{
    char text[32];
    snprintf(text, sizeof text, "%d.%d.%d", CT_VERSION_MAJOR, CT_VERSION_MINOR, CT_VERSION_PATCH);
    CHECK(!strcmp(text, CT_VERSION) && ct_version_number() == CT_VERSION_NUMBER && !strcmp(ct_version_string(), CT_VERSION),
          "version: CT_VERSION, its numbers and the library's run-time version agree", "%s vs %s, %d vs %d", text,
          CT_VERSION, ct_version_number(), CT_VERSION_NUMBER);
}

/* A failure about one field says which (ct_last_error_field), and its
 * message names it as ct_field_name spells it; another failure after it
 * names none. */
static void test_error_field(void)
{
    ct_job j;
    ct_job_default(&j);
    double depth = 0.5, t = 0;
    const char *out = "/tmp/caustab-limits-field.npy";
    j.surface.n = 32, j.depths = &depth, j.depth_count = 1, j.times = &t, j.frame_count = 1;
    j.outputs = &out, j.output_count = 1, j.out_size = 64;
    ct_status st = ct_job_run(&j, NULL, NULL);
    int ok = st == CT_EINVAL && ct_last_error_field() == CT_FIELD_OUT_SIZE &&
             !strncmp(ct_last_error(), ct_field_name(CT_FIELD_OUT_SIZE), strlen("out_size"));
    ct_fail(CT_EINVAL, "another");
    ok = ok && ct_last_error_field() == CT_FIELD_NONE && !strcmp(ct_field_name(CT_FIELD_NONE), "") &&
         !strcmp(ct_field_name((ct_field)999), "");
    CHECK(ok, "errors name the field they are about (out_size 64 > N = 32: CT_FIELD_OUT_SIZE), others none", "%d %s",
          (int)ct_last_error_field(), ct_last_error());
}

int main(void)
{
    test_version();
    test_error_field();
    test_shortest();
    test_output_options();
    test_mul_size();
    test_job();
    test_objects();
    return check_failed != 0;
}
