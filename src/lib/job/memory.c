/*
 * memory.c -- the peak resident memory of a job, from the sizes alone
 * (ct_job_memory): what each module allocates, each term named after its
 * owner. build.c refuses a job over --max-memory by it; plan.c reports it.
 */
#include "io/writer.h"
#include "propagate/method.h"
#include "filter/filter.h"
#include "job/prepare.h"
#include "screen/light.h"  /* ct_sun_zenith_deg */
#include "core/base.h"
#include "caustab/job.h"

#include <math.h>
#include <string.h>
#include <strings.h>

/* Process baseline: code, libraries (OpenEXR, FFTW, libpng), FFTW's plan
 * storage; the measured peak RSS of an N = 8 build is ~7.6 MiB. The OpenVDB
 * module (OpenVDB, TBB, the C++ runtime), loaded only for a .vdb, adds
 * ~33 MiB (N = 8 with a .vdb: ~41 MiB). */
#define BASE_BYTES ((size_t)8 << 20)
#define VDB_MODULE_BYTES ((size_t)33 << 20)

/* What the outputs' format table says a job of these sizes costs. */
struct ct_size_in ct_job_size_in(const ct_job *j)
{
    double n = (double)j->surface.n, m = j->out_size ? (double)j->out_size : n;
    size_t begin, end;
    ct_frame_span(j->frame_begin, j->frame_end, j->frame_count, &begin, &end);
    return (struct ct_size_in){
        .slice = m * m, .value = j->precision == CT_DOUBLE ? 8 : 4,
        .channels = (double)ct_job_channel_count(j), .depths = (double)j->depth_count,
        .frames = (double)(end - begin), .threads = j->threads > 1 ? (double)j->threads : 1, .options = &j->options,
    };
}

size_t ct_job_memory_refined(const ct_job *j, const ct_beam_refinement *r)
{
    if (!r->rays || r->given) return ct_job_memory(j);
    ct_job finest = *j;  /* the finer cells' model, and the 1 x 1 cells beside them (57 bytes a cell, beams.c) */
    finest.supersample = r->rays, finest.disk_resolve = r->disk_resolve;
    double n = (double)j->surface.n;
    return ct_saturate_size((double)ct_job_memory(&finest) + (r->rays > 1 ? 57 * n * n : 0));
}

struct ct_method_size_out ct_job_method_size(const ct_job *j)
{
    struct ct_method_size_in in = {
        .n = (double)j->surface.n, .value = j->precision == CT_DOUBLE ? 8 : 4,
        .supersample = j->supersample ? (double)j->supersample : 1, .oblique = ct_sun_zenith_deg(&j->sun) > 0,
        .fine = j->propagator == CT_PROP_BEAM && j->sun.radius_deg > 0 && j->disk_resolve > 1 ? (double)j->disk_resolve : 1,
    };
    struct ct_method_size_out out = {0};
    const struct ct_method *m = ct_method_of(j->propagator);
    if (m) m->size(&in, &out);
    return out;
}

size_t ct_job_memory(const ct_job *j)
{
    /* every size in double: a library caller may pass any size_t */
    double n = (double)j->surface.n, m = j->out_size ? (double)j->out_size : n;
    double e = j->precision == CT_DOUBLE ? 8 : 4, nq = floor(n / 2) + 1;
    double depths = (double)j->depth_count, threads = j->threads > 0 ? j->threads : 1;
    double ch = (double)ct_job_channel_count(j);  /* a propagator per channel */
    if (threads > depths) threads = depths > 0 ? depths : 1;
    double nn = n * n, half = n * nq * 16, half_m = m * (floor(m / 2) + 1) * 16;
    double surface = j->surface.kind == CT_SURFACE_OCEAN ? 3.5 * half + 8 * nn : 16 * nn;
    double heights = 8 * nn;
    /* the slope pass, during set-up: per thread (a loop's or an animation's
     * samples are spread over the job's threads) the heights' spectrum and
     * output, the gradient's real array, two half spectra, gx, and h */
    int sampled = j->surface.kind == CT_SURFACE_OCEAN && (j->surface.loop > 0 || j->frame_count > 1);
    double setup_threads = sampled && j->threads > 1 ? (double)j->threads : 1;
    double slope_scratch = setup_threads * (half + 8 * nn + 16 * nn + 2.0 * half + 8 * nn);
    struct ct_method_size_out method = ct_job_method_size(j);  /* the propagator's own model */
    double propagator = method.state, rays = method.traced;
    double workspace = method.scratch;
    struct ct_filters_size filters = ct_filters_model(n, j->sun.radius_deg > 0, j->water.scattering > 0,
                                                      j->sky.kind != CT_SKY_NONE);
    workspace += filters.scratch;  /* the filters' scratch */
    double fine = j->propagator == CT_PROP_BEAM && j->sun.radius_deg > 0 && j->disk_resolve > 1 ? (double)j->disk_resolve * n : 0;
    if (fine > 0)  /* the finer grid's slice, its disk's stage in the slices' precision (a real array, a half
                    * spectrum, a gain; the disk's rows and sums), a row of sums; its accumulator: the method's */
        workspace += e * fine * fine + e * (fine * fine + 3 * fine * (floor(fine / 2) + 1)) +
                     8 * (3 * fine + 2 * 32 * (floor(fine / 2) + 1)) + 8 * fine;
    if (ch > 1) workspace += e * nn;  /* each channel's slice before interleaving */
    double slots = (depths > 1 ? 2.0 * threads : 1.0) * e * nn * ch;
    double resample = m < n ? 8 * nn + half + half_m + 8.0 * m * m * ch + (ch > 1 ? 16 * nn : 0) : 0;
    double writers = 0, vdb_module = 0;
    struct ct_size_in size = ct_job_size_in(j);
    for (size_t o = 0; o < j->output_count; o++) {
        struct ct_size_out out;
        ct_format_size(j->outputs[o], &size, &out);
        writers += out.held;
        if (out.loads_vdb) vdb_module = (double)VDB_MODULE_BYTES;  /* loaded once */
    }
    writers += vdb_module;
    double run = surface + heights + ch * (propagator + threads * workspace + rays) + slots + resample + writers;
    double setup = surface + heights + slope_scratch + ch * rays;
    return ct_saturate_size((double)BASE_BYTES + fmax(run, setup));
}

