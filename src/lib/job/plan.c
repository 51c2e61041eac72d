/*
 * plan.c -- what a build will cost before it starts: peak memory from the
 * sizes the modules allocate (kept next to them in spirit: each term names
 * its owner), time from one calibration transform on this machine and the
 * per-slice ratios make bench measures, and the bytes each output writes.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/fft.h"
#include "core/parallel.h"
#include "job/prepare.h"
#include "filter/filter.h"
#include "io/writer.h"
#include "core/base.h"
#include "caustab/job.h"

#include <fftw3.h>
#include <math.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

/* Frames this run builds: the --frame-range, or all. */
static size_t frames_built(const ct_job *j)
{
    size_t begin, end;
    ct_frame_span(j->frame_begin, j->frame_end, j->frame_count, &begin, &end);
    return end - begin;
}

/* One 2D single-precision transform of size n as the propagator plans it
 * (forward, in place, the job's effort: with wisdom the plan is instant;
 * FFTW_ESTIMATE plans run ~15x slower here, so they would mislead), the
 * best of three. */
static double calibrate_at(size_t n, ct_fft_effort effort)
{
    fftwf_complex *a = fftwf_alloc_complex(n * n);
    if (!a) return 0;
    fftwf_plan p = fftwf_plan_dft_2d((int)n, (int)n, a, a, FFTW_FORWARD, ct_fftw_flags(effort));
    memset(a, 0, n * n * sizeof *a);
    double best = INFINITY;
    for (int i = 0; i < 3 && p; i++) {
        double t0 = ct_wall_seconds();
        fftwf_execute(p);
        best = fmin(best, ct_wall_seconds() - t0);
    }
    if (p) fftwf_destroy_plan(p);
    fftwf_free(a);
    return isfinite(best) ? best : 0;
}

/* The calibration of size n; past CALIBRATE_MAX (a job too large to set
 * up) timed at that size and scaled by N^2 log N. */
#define CALIBRATE_MAX 2048
static double calibrate(size_t n, ct_fft_effort effort, int fits)
{
    if (fits || n <= CALIBRATE_MAX) return calibrate_at(n, effort);
    double m = CALIBRATE_MAX, big = (double)n;
    return calibrate_at(CALIBRATE_MAX, effort) * (big * big * log(big)) / (m * m * log(m));
}

/* The set-up's warnings into the plan. */
static void keep_warning(void *user, ct_warning kind, const char *message)
{
    ct_plan *p = user;
    if (p->warning_count == CT_PLAN_MAX_WARNINGS) return;
    p->warning_kinds[p->warning_count] = kind;
    snprintf(p->warnings[p->warning_count++], sizeof p->warnings[0], "%s", message);
}

/* A build that --max-memory would refuse, or that needs most of the
 * machine's memory, is said before it starts. */
static void memory_warning(const ct_job *j, ct_plan *plan)
{
    double gib = 1024.0 * 1024.0 * 1024.0, need = (double)plan->peak_memory_bytes / gib;
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    double ram = pages > 0 && page > 0 ? (double)pages * (double)page / gib : 0;
    char msg[400] = "";
    if (j->max_memory && plan->peak_memory_bytes > j->max_memory)
        snprintf(msg, sizeof msg, "the build needs %.3g GiB, more than max_memory %.3g GiB: it would be refused; "
                 "lower N, out_size or the depths, or raise max_memory", need, (double)j->max_memory / gib);
    else if (ram > 0 && need > 0.5 * ram)
        snprintf(msg, sizeof msg, "the build needs %.3g GiB, more than half of this machine's %.3g GiB", need, ram);
    if (msg[0]) keep_warning(plan, CT_WARN_MEMORY, msg);
}

ct_status ct_job_plan(const ct_job *j, ct_plan *plan)
{
    memset(plan, 0, sizeof *plan);
    if (j->output_count > CT_PLAN_MAX_OUTPUTS) CT_FAIL(CT_ELIMIT, "at most %d outputs", CT_PLAN_MAX_OUTPUTS);
    ct_job_result res;
    ct_job relaxed = *j;
    relaxed.strict = 0;      /* every warning said, none refused: the caller decides */
    relaxed.max_memory = 0;  /* a build over the limit is planned, and the plan says it would be refused */
    ct_job_hooks hooks = {.warning = keep_warning, .user = plan};
    CT_TRY(ct_job_check_only(&relaxed));  /* the limits first: the products below cannot wrap */
    size_t n = j->surface.n;
    plan->slices = j->depth_count * frames_built(j);
    plan->peak_memory_bytes = ct_job_memory(j);
    /* a job the build would refuse for its memory is not set up here
     * either (its surface alone may not fit): its screen is not known */
    int fits = !j->max_memory || plan->peak_memory_bytes <= j->max_memory;
    if (fits) {
        CT_TRY(ct_job_prepare_only(&relaxed, &hooks, &res));
    } else {
        memset(&res, 0, sizeof res);
        res.wavelength = res.max_slope = res.shadow_onset_deg = NAN;
        res.report.lambda_min = res.report.margin = res.report.evanescent_share = res.report.fresnel_error = NAN;
    }
    plan->wavelength = res.wavelength;
    plan->max_slope = res.max_slope;
    plan->lambda_min = res.report.lambda_min;
    plan->margin = res.report.margin;
    plan->evanescent_share = res.report.evanescent_share;
    plan->fresnel_error = res.report.fresnel_error;
    plan->shadow_onset_deg = res.shadow_onset_deg;
    plan->shadowed_share = res.shadowed_share, plan->shadowed_mean = res.shadowed_mean;
    plan->shadowed_frame = res.shadowed_frame;
    plan->refinement = res.refinement;
    ct_job chosen = *j;  /* the plan's sizes and costs at the refinement the build would choose */
    if (res.refinement.rays && !res.refinement.given)
        chosen.supersample = res.refinement.rays, chosen.disk_resolve = res.refinement.disk_resolve;
    plan->peak_memory_bytes = ct_job_memory_refined(j, &res.refinement);
    j = &chosen;
    struct ct_method_size_out method = ct_job_method_size(j);
    struct ct_filters_size filters = ct_filters_model((double)j->surface.n, j->sun.radius_deg > 0,
                                                      j->water.scattering > 0, j->sky.kind != CT_SKY_NONE);
    size_t per_slice = (size_t)(method.transforms + filters.transforms);  /* the method's, + the filters' pair */
    plan->transforms = frames_built(j) + plan->slices * per_slice;
    plan->calibration_seconds = calibrate(n, j->effort, fits);
    /* per-slice cost in calibration transforms: the method's and the
     * filters' (make bench) */
    double factor = method.slice_cost + filters.slice_cost;
    if (j->disk_resolve > 1 && j->sun.radius_deg > 0 && j->propagator == CT_PROP_BEAM) {
        /* the disk's finer grid, as if at every depth (an upper bound): S^2 + 0.9 F^2 against S^2 + 0.9
         * (job/refine.c) */
        double s2 = j->supersample ? (double)(j->supersample * j->supersample) : 1, f = (double)j->disk_resolve;
        factor *= (s2 + 0.9 * f * f) / (s2 + 0.9);
    }
    factor *= (double)ct_job_channel_count(j);
    size_t threads = (size_t)(j->threads > 0 ? j->threads : 1);
    double compute = (double)plan->slices * factor * plan->calibration_seconds / (0.85 * (double)(threads > 1 ? threads : 1) + (threads > 1 ? 0 : 0.15));
    double write = 0, after = 0;  /* beside the compute; after it */
    int vdb = 0;
    struct ct_size_in size = ct_job_size_in(j);
    for (size_t o = 0; o < j->output_count; o++) {
        struct ct_size_out out;
        ct_format_size(j->outputs[o], &size, &out);
        plan->output_bytes[o] = ct_saturate_size(out.disk);
        plan->output_bytes_total += plan->output_bytes[o];
        double t = out.disk * out.ns_per_byte * 1e-9 / (out.parallel ? size.threads : 1.0);
        *(out.at_finish ? &after : &write) += t;
        vdb |= out.loads_vdb;
    }
    if (vdb) after += 0.05;  /* the OpenVDB module, loaded once: dlopen, openvdb::initialize (~50 ms) */
    double setup = 0.15 + (double)(j->surface.loop > 0 ? 16 : j->frame_count) * 4 * plan->calibration_seconds;
    if (res.shadowed_share > 0)  /* each frame's heights and horizon for the shares (~5 transforms, measured) */
        setup += (double)j->frame_count * 5 * plan->calibration_seconds / (double)threads;
    if (ct_job_png_exposure_pass(j)) compute *= 1 + 1.0 / (double)frames_built(j);  /* frame 1 once more (build.c) */
    if (ct_job_stats_prepass(j)) compute *= 2;  /* every frame twice: the statistics' first pass */
    plan->predicted_seconds = setup + fmax(compute, write) + 0.2 * fmin(compute, write) + after;
    memory_warning(j, plan);
    return CT_OK;
}
