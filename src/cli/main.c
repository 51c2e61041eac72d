/*
 * main.c -- the caustab command line. It parses options (cli_options.c),
 * hands a ct_job to the library, prints warnings, notes and progress, and
 * maps ct_status codes to exit codes:
 *   0 success, 1 an I/O or system failure, 2 bad input (flags, values,
 *   input files, warnings under --strict), 130 / 143 interrupted by
 *   SIGINT / SIGTERM (nothing left at the output paths but the complete
 *   frames of an animation, which --resume keeps).
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <errno.h>
#include <signal.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>



/* $CAUSTAB_WISDOM, or ~/.cache/caustab/fftw-wisdom (directories made). */
static const char *wisdom_path(char *buf, size_t size)
{
    const char *env = getenv("CAUSTAB_WISDOM");
    if (env) return env[0] ? env : NULL;
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    char dir[4096];
    if (xdg && xdg[0]) snprintf(dir, sizeof dir, "%s/caustab", xdg);
    else if (home && home[0]) snprintf(dir, sizeof dir, "%s/.cache/caustab", home);
    else return NULL;
    char parent[4096];
    snprintf(parent, sizeof parent, "%.*s", (int)(strrchr(dir, '/') - dir), dir);
    mkdir(parent, 0755);
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) return NULL;
    snprintf(buf, size, "%s/fftw-wisdom", dir);
    return buf;
}

/* ---------------------------------------------------------- reporting */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

struct report {
    double start, last;
    int tty, quiet;
    struct cli_share *share;  /* the ranks' share of the build */
    const ct_job *job;
};

/* The flags that mend each kind of warning, as the library's message says
 * it in the job's terms. */
static const char *const warning_flags[] = {
    [CT_WARN_ALIASING] = "--wavelength auto, or --size", [CT_WARN_EVANESCENT] = "--wavelength",
    [CT_WARN_FRESNEL] = "--propagator asm", [CT_WARN_FROZEN] = "--loop", [CT_WARN_MEMORY] = "--max-memory",
    [CT_WARN_UNRESOLVED] = "--size, or --tile",
};

/* A warning's message and, after it, the flags that mend it. */
static const char *warning_text(ct_warning kind, const char *msg, char *buf, size_t size)
{
    int known = (size_t)kind < sizeof warning_flags / sizeof warning_flags[0] && warning_flags[kind];
    if (!known) return msg;
    snprintf(buf, size, "%s (%s)", msg, warning_flags[kind]);
    return buf;
}

static void on_warning(void *user, ct_warning kind, const char *msg)
{
    (void)user;
    char text[600];
    fprintf(stderr, "caustab: warning: %s\n", warning_text(kind, msg, text, sizeof text));
}

static void on_note(void *user, const char *msg)
{
    const struct report *r = user;
    if (!r->quiet) fprintf(stderr, "caustab: %s\n", msg);
}

static void on_progress(void *user, size_t done, size_t total)
{
    struct report *r = user;
    double t = now();
    if (!r->tty || (done < total && t - r->last < 0.1)) return;
    r->last = t;
    double el = t - r->start, left = done ? el * (double)(total - done) / (double)done : 0;
    fprintf(stderr, "\rcaustab: slice %zu/%zu (%3.0f%%), %.1f s, ~%.1f s left ", done, total,
            100.0 * (double)done / (double)total, el, left);
    if (done == total) fputs("\n", stderr);
}

/* SIGINT / SIGTERM: the job stops after the slice in flight, the writers
 * remove their temporaries, and the exit status is 128 + the signal. */
static volatile sig_atomic_t stop_signal;
static void on_signal(int sig) { stop_signal = sig; }
static int on_cancel(void *user) { (void)user; return stop_signal != 0 || cli_ranks_stopped(); }

static void catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

/* "slice" or "slices" for count (the nouns here take an s). */
static const char *plural(size_t count, const char *noun)
{
    static char buf[4][32];
    static int k;
    char *b = buf[k++ % 4];
    snprintf(b, sizeof buf[0], "%s%s", noun, count == 1 ? "" : "s");
    return b;
}

/* "wavelength 1.2 mm (auto)" for the wave propagators; the geometric
 * ones have none. */
static const char *optics_phrase(const ct_job *j, const ct_job_result *res, char *buf, size_t size)
{
    if (ct_propagator_kind_geometric(j->propagator)) return "geometric optics";
    snprintf(buf, size, "wavelength %.4g mm (%s)", res->wavelength * 1e3, ct_name(CT_NAMES_WAVELENGTH, j->wavelength_rule));
    return buf;
}

static void print_summary(const struct cli *c, const ct_job_result *res, double seconds)
{
    const ct_job *j = &c->job;
    char optics[64];
    if ((c->mode == CLI_SLICE)) {
        fprintf(stderr, "caustab: slice along %c at %c = %g m, N = %zu, %zu depths, %s, %s %s; "
                "%.3f ms/depth, %.3f s in all\n", c->section_axis, c->section_axis == 'x' ? 'y' : 'x', c->section_position,
                j->surface.n, j->depth_count, optics_phrase(j, res, optics, sizeof optics),
                ct_name(CT_NAMES_PROPAGATOR, j->propagator), ct_name(CT_NAMES_PRECISION, j->precision),
                1e3 * res->compute_seconds / (double)j->depth_count, seconds);
        for (size_t o = 0; o < c->output_count; o++) fprintf(stderr, "caustab: wrote %s\n", c->outputs[o]);
        return;
    }
    size_t slices = res->slices_built;
    char kept[96] = "";
    if (j->frame_end)
        snprintf(kept, sizeof kept, " (frames %zu-%zu%s)", j->frame_begin + 1, j->frame_end,
                 res->frames_kept ? ", some kept" : "");
    else if (res->frames_kept)
        snprintf(kept, sizeof kept, " (%zu kept)", res->frames_kept);
    char writing[640] = "";
    if (c->output_count && res->slowest_output_seconds > 0)
        snprintf(writing, sizeof writing, "; writers %.3f s, slowest %s %.3f s", res->write_seconds,
                 c->outputs[res->slowest_output], res->slowest_output_seconds);
    /* thread times: what computing and what writing cost, apart, even
     * where they overlap in the wall time */
    fprintf(stderr, "caustab: %zu x %zu, %zu %s x %zu %s%s, %s, %s %s, %d %s; "
            "%zu %s in %.3f s (thread time: compute %.3f s = %.3f ms/slice%s), %.3f s in all\n",
            j->surface.n, j->surface.n, j->depth_count, j->depth_count == 1 ? "depth" : "depths", j->frame_count,
            j->frame_count == 1 ? "frame" : "frames", kept, optics_phrase(j, res, optics, sizeof optics),
            ct_name(CT_NAMES_PROPAGATOR, j->propagator),
            ct_name(CT_NAMES_PRECISION, j->precision), j->threads, j->threads == 1 ? "thread" : "threads", slices,
            slices == 1 ? "slice" : "slices", res->compute_seconds, res->slice_seconds, slices ? 1e3 * res->slice_seconds / (double)slices : 0.0,
            writing, seconds);
    for (size_t o = 0; o < c->output_count; o++) {
        char files[600];
        ct_writer_files(c->outputs[o], j->animated, j->depth_count, j->options.exr_multipart, files, sizeof files);
        fprintf(stderr, "caustab: wrote %s\n", files);
    }
}

/* ------------------------------------------------------------ ranks */

static int on_slice(void *user, size_t frame, size_t depth, const void *values)
{
    struct report *r = user;
    return cli_share_slice(r->share, r->job, frame, depth, values);
}

static int on_fetch(void *user, size_t frame, size_t depth, void *values)
{
    struct report *r = user;
    return cli_share_fetch(r->share, r->job, frame, depth, values);
}

static int run_one(struct cli *c, int slice, struct report *rep, ct_job_result *res, int *stopped)
{
    ct_job_hooks hooks = {.warning = on_warning, .progress = on_progress, .cancel = on_cancel, .note = on_note,
                          .slice = cli_share_writes(rep->share) ? on_slice : NULL,
                          .fetch = cli_share_fetches(rep->share) ? on_fetch : NULL, .user = rep};
    ct_status st = slice ? ct_section_run(&c->job, c->section_axis, c->section_position, &hooks, res)
                         : ct_job_run(&c->job, &hooks, res);
    *stopped = 0;
    if (st == CT_OK) return 0;
    if (rep->tty) fputs("\n", stderr);
    if (st == CT_ECANCELED && !stop_signal && cli_ranks_stopped()) return *stopped = 1, CLI_EXIT_IO;
    if (cli_rank_count() > 1) fprintf(stderr, "caustab: rank %d of %d: %s\n", cli_rank(), cli_rank_count(), cli_library_error());
    else fprintf(stderr, "caustab: %s\n", cli_library_error());
    if (st == CT_EIO && c->job.animated)  /* bad input wrote nothing */
        fprintf(stderr, "caustab: the frames completed before the failure are kept (per-frame outputs: .vdb, .exr, "
                        ".png; listed in NAME.ext.frames): mend the cause and add --resume to continue\n");
    else if (st == CT_ECANCELED && c->job.animated)
        fprintf(stderr, "caustab: run the same command with --resume to continue\n");
    cli_ranks_stop_others();
    return st == CT_ECANCELED && stop_signal ? 128 + stop_signal : cli_exit_code(st);
}

static int run_job(struct cli *c, int slice)
{
    char buf[4200];
    c->job.wisdom = wisdom_path(buf, sizeof buf);
    if (cli_rank() > 0) c->quiet = 1;  /* rank 0 reports; the others only their failures */
    struct cli_share *share = cli_share_create();
    if (!share) return fprintf(stderr, "caustab: out of memory\n"), CLI_EXIT_IO;
    struct report rep = {.start = now(), .tty = !c->quiet && isatty(2), .quiet = c->quiet, .share = share,
                         .job = &c->job};
    ct_job_result res;
    memset(&res, 0, sizeof res);
    catch_signals();
    int stopped = 0, rc = cli_share_begin(c, share);
    if (!rc && cli_share_runs(share)) rc = run_one(c, slice, &rep, &res, &stopped);
    rc = cli_share_end(c, share, rc, stopped, &res);
    if (!rc && !c->quiet) {
        print_summary(c, &res, now() - rep.start);
        cli_share_describe(c, share, stderr);
    }
    cli_share_destroy(share);
    return rc;
}

/* plan --ranks R (plan_ranks below). */
struct ranks_plan {
    int ranks;
    enum cli_share_kind kind;
    size_t units_per_rank;  /* frames (frames) or slices (slices, units), or the frames rank 0 builds alone */
    size_t peak;
    double seconds, merge_seconds;
};

static const char *const share_names[] = {
    [CLI_SHARE_NONE] = "none", [CLI_SHARE_FRAMES] = "frames", [CLI_SHARE_SLICES] = "slices", [CLI_SHARE_UNITS] = "units",
};

/* A number, or null where the quantity does not apply. */
static void json_number(const char *key, double v, int applies)
{
    if (applies && isfinite(v)) printf(", \"%s\": %.9g", key, v);
    else printf(", \"%s\": null", key);
}

static int is_wave(const ct_job *j) { return !ct_propagator_kind_geometric(j->propagator); }

/* [from, to], or null (every depth, or none: rays and disk_resolve say which). */
static void json_range(int applies, double from, double to)
{
    if (applies) printf("[%.6g, %.6g]", from, to);
    else printf("null");
}

/* A beam's refinement and estimated error per depth (null: not a beam). */
static void refinement_json(const ct_job *j, const ct_beam_refinement *r)
{
    if (!r->probes) {
        printf(", \"refinement\": null");
        return;
    }
    printf(", \"refinement\": {\"tolerance\": %.6g, \"rays\": %zu, \"rays_depths\": ", r->tolerance, r->rays);
    json_range(r->rays > 1 && !r->given, r->rays_from, r->rays_to);
    printf(", \"disk_resolve\": %zu, \"finer_depths\": ", r->disk_resolve);
    json_range(r->disk_resolve > 1 && !r->given, r->finer_from, r->finer_to);
    printf(", \"given\": %s, \"capped\": %s, \"probes\": [", r->given ? "true" : "false", r->capped ? "true" : "false");
    for (size_t k = 0; k < r->probes; k++)
        printf("%s{\"depth\": %.6g, \"cells\": %.6g, \"disk\": %.6g}", k ? ", " : "", r->depth[k], r->cells[k], r->disk[k]);
    printf("], \"estimated_error\": [");
    for (size_t d = 0; d < j->depth_count; d++)
        printf("%s%.6g", d ? ", " : "", ct_beam_refinement_error(r, j->depths[d]));
    printf("]}");
}

static void plan_json(const struct cli *c, const ct_plan *p, const struct ranks_plan *rp)
{
    const ct_job *j = &c->job;
    int wave = is_wave(j);
    printf("{\"n\": %zu, \"out_size\": %zu, \"depths\": %zu, \"frames\": %zu, \"slices\": %zu, "
           "\"propagator\": \"%s\", \"precision\": \"%s\"", j->surface.n, j->out_size ? j->out_size : j->surface.n,
           j->depth_count, j->frame_count, p->slices, ct_name(CT_NAMES_PROPAGATOR, j->propagator),
           ct_name(CT_NAMES_PRECISION, j->precision));
    /* a wavelength, its sampling and the Fresnel error exist for the wave propagators only */
    if (wave) printf(", \"wavelength_rule\": \"%s\"", ct_name(CT_NAMES_WAVELENGTH, j->wavelength_rule));
    else printf(", \"wavelength_rule\": null");
    json_number("wavelength", p->wavelength, wave);
    json_number("max_slope", p->max_slope, 1);
    json_number("lambda_min", p->lambda_min, wave);
    json_number("sampling_margin", p->margin, wave);
    json_number("evanescent_share", p->evanescent_share, wave);
    json_number("fresnel_error_rad", p->fresnel_error, j->propagator == CT_PROP_FRESNEL);
    json_number("shadow_onset_deg", p->shadow_onset_deg, !wave);
    json_number("shadowed_share", p->shadowed_share, !wave);
    json_number("shadowed_mean", p->shadowed_mean, !wave);
    refinement_json(j, &p->refinement);
    printf(", \"transforms\": %zu, \"peak_memory_bytes\": %zu, \"max_memory_bytes\": %zu, "
           "\"calibration_seconds\": %.6g, \"predicted_seconds\": %.6g, \"output_bytes\": %zu, \"warnings\": [",
           p->transforms, p->peak_memory_bytes, j->max_memory, p->calibration_seconds, p->predicted_seconds,
           p->output_bytes_total);
    for (size_t w = 0; w < p->warning_count; w++) {
        printf("%s{\"kind\": \"%s\", \"message\": \"", w ? ", " : "", ct_name(CT_NAMES_WARNING, p->warning_kinds[w]));
        for (const char *m = p->warnings[w]; *m; m++) printf(*m == '"' || *m == '\\' ? "\\%c" : "%c", *m);
        printf("\"}");
    }
    printf("], \"outputs\": [");
    for (size_t o = 0; o < c->output_count; o++)
        printf("%s{\"path\": \"%s\", \"bytes\": %zu}", o ? ", " : "", c->outputs[o], p->output_bytes[o]);
    printf("]");
    if (rp)
    {
        int frames = rp->kind == CLI_SHARE_FRAMES || rp->kind == CLI_SHARE_NONE;
        printf(", \"ranks\": %d, \"ranks_split\": \"%s\", \"ranks_split_frames\": %s, \"frames_per_rank\": %zu, "
               "\"slices_per_rank\": %zu, \"per_rank_peak_memory_bytes\": %zu, \"ranks_predicted_seconds\": %.6g, "
               "\"merge_seconds\": %.6g", rp->ranks, share_names[rp->kind], rp->kind == CLI_SHARE_FRAMES ? "true" : "false",
               frames ? rp->units_per_rank : 0, frames ? rp->units_per_rank * c->job.depth_count : rp->units_per_rank,
               rp->peak, rp->seconds, rp->merge_seconds);
    }
    printf("}\n");
}

/* plan --ranks R: the largest rank's block of frames or slices (or, for
 * what the ranks cannot share, the whole job on rank 0), plus MPI's
 * start-up and rank 0's merge of the frame lists (a stat() per file). */

#define MPI_START_SECONDS 0.3   /* mpirun -n 2 of an empty program here: 0.17-0.37 s */
#define MERGE_SECONDS_PER_FILE 2e-5  /* rank 0's stat() of each file and its list line, on a local disk */
#define MPI_BASE_BYTES ((size_t)8 << 20)  /* Open MPI's libraries and components in each rank (measured: 7.7 -> 16 MB) */

/* A rank's largest share as a job to plan: its block of whole frames, or
 * its every R-th slice (for fewer slices than a frame has, that many
 * depths of one frame, every R-th, into depths[]: a beam costs more deep). */
static ct_job rank_job(const struct cli *c, enum cli_share_kind kind, size_t *units, const char **outs, double *depths)
{
    ct_job j = c->job;
    size_t r = (size_t)c->ranks, begin = j.frame_begin, end = j.frame_end ? j.frame_end : j.frame_count;
    if (kind == CLI_SHARE_FRAMES) {
        *units = (end - begin + r - 1) / r;
        j.frame_begin = begin, j.frame_end = begin + *units;
        /* the per-frame outputs; a .npy beside them costs its bytes only */
        j.output_count = 0;
        for (size_t o = 0; o < c->output_count; o++)
            if (ct_writer_per_frame(c->outputs[o])) outs[j.output_count++] = c->outputs[o];
        j.outputs = outs;
        return j;
    }
    size_t slices = j.frame_count * j.depth_count;
    *units = (slices + r - 1) / r;
    if (*units >= j.depth_count) {
        j.frame_count = (*units + j.depth_count - 1) / j.depth_count;
        return j;
    }
    for (size_t k = 0; k < *units; k++) depths[k] = c->job.depths[k * r < j.depth_count ? k * r : j.depth_count - 1];
    j.depths = depths, j.depth_count = *units, j.frame_count = 1, j.animated = 0;
    return j;
}

static ct_status plan_ranks(struct cli *c, const ct_plan *whole, struct ranks_plan *rp)
{
    memset(rp, 0, sizeof *rp);
    rp->ranks = c->ranks;
    rp->kind = cli_share_kind(c, c->ranks);
    size_t begin = c->job.frame_begin, end = c->job.frame_end ? c->job.frame_end : c->job.frame_count;
    rp->units_per_rank = end - begin;
    ct_plan block = *whole;
    if (rp->kind != CLI_SHARE_NONE) {
        const char *outs[CLI_MAX_OUTPUTS];
        static double depths[CT_MAX_DEPTHS];  /* every R-th of the job's */
        ct_job j = rank_job(c, rp->kind, &rp->units_per_rank, outs, depths);
        ct_status st = ct_job_plan(&j, &block);
        if (st != CT_OK) return st;
        if (c->job.animated && rp->kind != CLI_SHARE_SLICES)  /* rank 0 checks each file's size to merge the lists */
            rp->merge_seconds = MERGE_SECONDS_PER_FILE * (double)(c->job.frame_count * c->job.depth_count * c->output_count);
    }
    if (rp->kind == CLI_SHARE_UNITS) {
        /* a frame's owner holds what its writers hold for the whole frame
         * (a .vdb: the volume), a builder the copies of the slices it sends */
        ct_job one = c->job;
        one.frame_begin = 0, one.frame_end = 0, one.frame_count = 1, one.animated = 0;
        size_t owner = ct_job_memory(&one), sender = block.peak_memory_bytes + rp->units_per_rank * ct_job_slice_bytes(&one);
        block.peak_memory_bytes = owner > sender ? owner : sender;
    }
    rp->peak = block.peak_memory_bytes + MPI_BASE_BYTES;
    rp->seconds = MPI_START_SECONDS + block.predicted_seconds + rp->merge_seconds;
    return CT_OK;
}

/* A beam: the refinement and the estimated error at each depth (the
 * first and last 6 of a longer list). */
static void plan_accuracy(const ct_job *j, const ct_plan *p)
{
    const ct_beam_refinement *r = &p->refinement;
    if (!r->probes) return;
    printf("accuracy    beam %zu x %zu cells a pixel", r->rays, r->rays);
    if (r->rays > 1 && !r->given) printf(" at %.3g .. %.3g m (1 x 1 elsewhere)", r->rays_from, r->rays_to);
    if (r->disk_resolve > 1 && r->given) printf(", the disk on a %zu x %zu finer grid", r->disk_resolve, r->disk_resolve);
    else if (r->disk_resolve > 1)
        printf(", the disk on a %zu x %zu finer grid at %.3g .. %.3g m", r->disk_resolve, r->disk_resolve, r->finer_from,
               r->finer_to);
    printf(r->given ? " (given): estimated error" : " (chosen for --beam-tolerance %g): estimated error", r->tolerance);
    for (size_t d = 0; d < j->depth_count; d++) {
        if (j->depth_count > 12 && d == 6) printf(" ..."), d = j->depth_count - 6;
        printf("%s %.2g at %.3g m", d ? "," : "", ct_beam_refinement_error(r, j->depths[d]), j->depths[d]);
    }
    printf("\n");
}

/* Ray and beam under a low sun: how much of the surface is in shadow. */
static void plan_shadows(const ct_job *j, const ct_plan *p)
{
    double e = j->sun.elevation_deg > 0 ? j->sun.elevation_deg : 90;
    if (isnan(p->shadow_onset_deg) || !(e < p->shadow_onset_deg)) {
        printf("shadows     none: the sun at %g degrees is above ", e);
        if (isnan(p->shadow_onset_deg)) printf("the steepest slope's %.3g degrees\n", atan(p->max_slope) * 180 / M_PI);
        else printf("%.3g degrees, where these waves begin to shadow each other\n", p->shadow_onset_deg);
        return;
    }
    printf("shadows     %.3g%% of the surface in shadow", 100 * p->shadowed_share);
    if (j->frame_count > 1)
        printf(" at most (frame %zu, from 1; mean %.3g%% over %zu frames)", p->shadowed_frame + 1,
               100 * p->shadowed_mean, j->frame_count);
    printf(": the sun at %g degrees is below %.3g degrees, where these waves begin to shadow each other\n", e,
           p->shadow_onset_deg);
}

static int run_plan(struct cli *c)
{
    char buf[4200];
    c->job.wisdom = wisdom_path(buf, sizeof buf);
    ct_plan p;
    struct ranks_plan rp;
    ct_status st = ct_job_plan(&c->job, &p);
    if (st == CT_OK && c->ranks) st = plan_ranks(c, &p, &rp);
    if (st != CT_OK) return fprintf(stderr, "caustab: %s\n", cli_library_error()), cli_exit_code(st);
    /* under --strict a build would refuse the first warning: so does its plan, after saying it */
    int rc = c->job.strict && p.warning_count ? CLI_EXIT_USAGE : 0;
    if (rc) fprintf(stderr, "caustab: %s (a build refuses it under --strict)\n", p.warnings[0]);
    if (c->json) return plan_json(c, &p, c->ranks ? &rp : NULL), rc;
    const ct_job *j = &c->job;
    printf("grid        %zu x %zu on a %g m tile (dx %.4g mm)%s\n", j->surface.n, j->surface.n, j->surface.tile,
           1e3 * j->surface.tile / (double)j->surface.n, j->out_size ? ", outputs downsampled" : "");
    if (!isfinite(p.max_slope)) {
        printf("screen      not examined: the set-up alone would pass the memory limit\n");
    } else if (is_wave(j)) {
        printf("wavelength  %.4g mm (%s); sampling limit %.4g mm (max slope %.3g), margin %.3g\n", 1e3 * p.wavelength,
               ct_name(CT_NAMES_WAVELENGTH, j->wavelength_rule), 1e3 * p.lambda_min, p.max_slope, p.margin);
        printf("screen      evanescent share %.3g%%", 100 * p.evanescent_share);
        if (j->propagator == CT_PROP_FRESNEL) printf("; Fresnel phase error %.3g rad at the deepest depth", p.fresnel_error);
        printf("\n");
    } else {
        printf("optics      %s: geometric optics, no wavelength (max slope %.3g)\n",
               ct_name(CT_NAMES_PROPAGATOR, j->propagator), p.max_slope);
    }
    if (!is_wave(j) && isfinite(p.max_slope)) plan_shadows(j, &p);
    plan_accuracy(j, &p);
    if (j->water.scattering > 0) {
        double zmax = 0, b = ct_water_backscatter_fraction(&j->water);
        for (size_t d = 0; d < j->depth_count; d++) zmax = fmax(zmax, j->depths[d]);
        if (j->water.chlorophyll > 0) printf("water       Case 1, chlorophyll %.4g mg/m^3\n", j->water.chlorophyll);
        printf("water       scattering %.4g /m (backscatter fraction %.4g), absorption %.4g /m at 550 nm: %.3g forward "
               "events a path at the deepest depth (straight down; more for an oblique sun)\n",
               j->water.scattering, b, ct_water_absorption_at(&j->water, 550), j->water.scattering * (1 - b) * zmax);
    }
    if (j->sky.kind != CT_SKY_NONE) {
        double elevation = j->sun.elevation_deg > 0 ? j->sun.elevation_deg : 90;
        printf("sky         %s: of the light just below the surface", ct_name(CT_NAMES_SKY, j->sky.kind));
        if (!j->channels[0].name[0]) printf(" %.3g at 550 nm", ct_sky_share_below(&j->sky, elevation, 550, j->ior));
        for (size_t c = 0; j->channels[0].name[0] && c < ct_job_channel_count(j); c++)
            printf("%s %.3g (%s)", c ? "," : "", ct_sky_share_below(&j->sky, elevation, j->channels[c].wavelength_nm,
                                                                  j->channels[c].ior), j->channels[c].name);
        printf("\n");
    }
    for (size_t w = 0; w < p.warning_count; w++) {
        char text[600];
        printf("warning     %s: %s\n", ct_name(CT_NAMES_WARNING, p.warning_kinds[w]),
               warning_text(p.warning_kinds[w], p.warnings[w], text, sizeof text));
    }
    size_t frames = p.slices / j->depth_count;
    printf("work        %zu %s (%zu %s x %zu %s), %zu transforms, %s %s, %d %s\n", p.slices, plural(p.slices, "slice"),
           j->depth_count, plural(j->depth_count, "depth"), frames, plural(frames, "frame"), p.transforms,
           ct_name(CT_NAMES_PROPAGATOR, j->propagator), ct_name(CT_NAMES_PRECISION, j->precision), j->threads,
           plural((size_t)j->threads, "thread"));
    printf("memory      %.1f MiB peak (limit %.1f MiB)\n", (double)p.peak_memory_bytes / 1048576.0,
           (double)j->max_memory / 1048576.0);
    printf("time        %.2f s predicted (one %zu^2 transform here: %.3f ms)\n", p.predicted_seconds, j->surface.n,
           1e3 * p.calibration_seconds);
    for (size_t o = 0; o < c->output_count; o++)
        printf("output      %s: %.1f MiB\n", c->outputs[o], (double)p.output_bytes[o] / 1048576.0);
    if (!c->ranks) return rc;
    if (rp.kind == CLI_SHARE_SLICES || rp.kind == CLI_SHARE_UNITS)
        printf("ranks       %d (build/caustab-mpi): %zu %s a rank at most%s, %.1f MiB peak each; %.2f s predicted\n",
               rp.ranks, rp.units_per_rank, rp.units_per_rank == 1 ? "slice" : "slices",
               rp.kind == CLI_SHARE_SLICES ? ", written in place by each" : ", each frame written by its first depth's rank",
               (double)rp.peak / 1048576.0, rp.seconds);
    else if (rp.kind == CLI_SHARE_FRAMES)
        printf("ranks       %d (build/caustab-mpi): %zu %s a rank at most, %.1f MiB peak each; %.2f s predicted "
               "(%.2f s of it rank 0's merge of the frame lists)\n", rp.ranks, rp.units_per_rank,
               rp.units_per_rank == 1 ? "frame" : "frames", (double)rp.peak / 1048576.0, rp.seconds, rp.merge_seconds);
    else if (rp.ranks > 1)
        printf("ranks       %d (build/caustab-mpi): rank 0 builds this alone (a .npy or .df3 with --resume or "
               "--frame-range), %.1f MiB; %.2f s predicted\n", rp.ranks, (double)rp.peak / 1048576.0, rp.seconds);
    else
        printf("ranks       1 (build/caustab-mpi): one process, %.1f MiB; %.2f s predicted with MPI's start-up\n",
               (double)rp.peak / 1048576.0, rp.seconds);
    return rc;
}

static int cmd_build(int argc, char **argv, enum cli_mode mode)
{
    if (cli_wants_help(argc, argv)) return cli_print_help(stdout, mode), 0;
    struct cli c;
    /* every rank parses the same, so rank 0 says what is wrong; another
     * rank's message is kept and said only if rank 0 had none */
    char *said = NULL;
    size_t said_len = 0;
    FILE *held = cli_rank() > 0 ? open_memstream(&said, &said_len) : NULL;
    if (held) cli_errors = held;
    int rc = cli_parse(&c, mode, argc, argv);
    if (held) cli_errors = NULL, fclose(held);
    if (mode != CLI_PLAN && cli_rank_count() > 1) {
        /* a rank that cannot read an input (another node's file system)
         * must not leave the others waiting in run_job's collectives */
        int all = cli_ranks_agree(rc, 0), first = cli_ranks_agree(cli_rank() == 0 ? rc : 0, 0);
        if (rc && !first && said) fprintf(stderr, "caustab: rank %d of %d: %s", cli_rank(), cli_rank_count(),
                                          strncmp(said, "caustab: ", 9) ? said : said + 9);
        rc = all;
    }
    free(said);
    if (!rc) rc = mode == CLI_PLAN ? run_plan(&c) : run_job(&c, mode == CLI_SLICE);
    cli_free(&c);
    return rc;
}

static int cmd_info(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) return cli_print_help(stdout, CLI_INFO), 0;
    struct cli c;
    if (cli_parse(&c, CLI_INFO, argc, argv)) return cli_free(&c), CLI_EXIT_USAGE;
    argc = (int)c.input_count, argv = (char **)c.inputs;
    int rc = 0;
    for (int i = 0; i < argc; i++) {
        ct_file_info in;
        ct_status st = ct_file_info_read(argv[i], &in);
        if (st != CT_OK) {
            fprintf(stderr, "caustab: %s\n", cli_library_error());
            rc = cli_exit_code(st);
            continue;
        }
        printf("%s: %s", argv[i], in.format);
        for (int d = 0; d < in.ndim; d++) printf("%s%zu", d ? " x " : ", ", in.dims[d]);
        printf(" %s\n", in.layout);
        if (in.dx > 0) printf("  dx %.6g m", in.dx);
        if (in.dz > 0) printf(", dz %.6g m", in.dz);
        printf("%s  values min %.6g, max %.6g, mean %.6g\n", in.dx > 0 ? "\n" : "", in.min, in.max, in.mean);
        if (in.metadata) {
            printf("  metadata:\n");
            for (const char *p = in.metadata; *p;) {
                const char *e = strchr(p, '\n');
                int len = e ? (int)(e - p) : (int)strlen(p);
                printf("    %.*s\n", len, p);
                p += len + (e ? 1 : 0);
            }
        }
        ct_file_info_free(&in);
    }
    cli_free(&c);
    return rc;
}

/* Why S^2 has no interior maximum over the table's depths: it rises to
 * the last, falls from the first (the focus lies above it), or neither. */
static const char *why_no_focus(const ct_focus *f)
{
    size_t n = f->count, c = f->channels;
    const double *s = f->scintillation;
    if (n >= 2 && s[(n - 1) * c] > s[(n - 2) * c]) return "S^2 still rises at the last";
    if (n >= 2 && s[c] < s[0]) return "S^2 falls from the first: the focus lies above it";
    return "S^2 has no maximum between the first and the last";
}

static int cmd_focus(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) return cli_print_help(stdout, CLI_FOCUS), 0;
    struct cli c;
    int rc = cli_parse(&c, CLI_FOCUS, argc, argv);
    const char *path = c.inputs[0];
    int json = c.json;
    double aperture = c.aperture;
    cli_free(&c);
    if (rc) return rc;
    ct_focus f;
    ct_status st = ct_focus_read_aperture(path, aperture, &f);
    if (st != CT_OK) return fprintf(stderr, "caustab: %s\n", cli_library_error()), cli_exit_code(st);
    if (json) {
        st = ct_focus_write_json(&f, path, stdout);
    } else {
        st = ct_focus_write_csv(&f, stdout);
        const char *unit = f.depths_known ? " m" : " (depth index: no sidecar)";
        if (isfinite(f.first_focus))
            fprintf(stderr, "caustab: first focus at %.4g%s (S^2 %.3g); brightest at %.4g%s", f.first_focus, unit,
                    f.first_focus_s2, f.brightest, unit);
        else
            fprintf(stderr, "caustab: no first focus within these depths (%s); brightest at %.4g%s", why_no_focus(&f),
                    f.brightest, unit);
        fprintf(stderr, f.frames > 1 ? "; %zu frames pooled\n" : "\n", f.frames);
    }
    ct_focus_free(&f);
    if (st != CT_OK) return fprintf(stderr, "caustab: %s\n", cli_library_error()), cli_exit_code(st);
    return 0;
}

static void print_help(FILE *fp)
{
    fprintf(fp, "caustab %s -- volumetric caustic tables: sunlight under a rippling water surface, by noise-free\n"
                "geometric optics (default) or by waves as in Stam's Random Caustics (1996: --preset stam96)\n\n"
                "usage: caustab build [options] -o OUT.npy   build a table (see caustab build --help)\n"
                "       caustab slice [options] --y Y -o OUT.npy   a vertical slice I[depth][x] (see slice --help)\n"
                "       caustab plan [options] [--json]      what a build would choose and cost\n"
                "       caustab info FILE...                 what a .npy/.vdb/.exr/.df3/.png file holds\n"
                "       caustab focus FILE.npy [--json]      focusing curves, first focus, brightest depth\n"
                "       caustab tonemap IN.exr -o OUT.png    an HDR render to an sRGB PNG, highlights compressed\n"
                "       caustab --version | --help\n", CT_VERSION);
}

static int dispatch(int argc, char **argv);

int main(int argc, char **argv)
{
    cli_ranks_init(&argc, &argv);
    int rc = dispatch(argc, argv);
    cli_ranks_finish();
    return rc;
}

static int dispatch(int argc, char **argv)
{
    if (argc < 2) return print_help(stderr), CLI_EXIT_USAGE;
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help"))
        return print_help(stdout), 0;
    if (!strcmp(argv[1], "--version")) return printf("caustab %s\n", CT_VERSION), 0;
    if (!strcmp(argv[1], "--options-reference")) {  /* scripts/docs.sh: docs/OPTIONS.md and the man page */
        int roff = argc > 2 && !strcmp(argv[2], "man");
        if (argc != 3 || (!roff && strcmp(argv[2], "md")))
            return cli_usage_error("--options-reference md|man: the options as Markdown or as roff");
        return cli_print_reference(stdout, roff), 0;
    }
    if (!strcmp(argv[1], "build")) return cmd_build(argc - 2, argv + 2, CLI_BUILD);
    if (!strcmp(argv[1], "slice")) return cmd_build(argc - 2, argv + 2, CLI_SLICE);
    if (!strcmp(argv[1], "plan")) return cmd_build(argc - 2, argv + 2, CLI_PLAN);
    if (!strcmp(argv[1], "info")) return cmd_info(argc - 2, argv + 2);
    if (!strcmp(argv[1], "focus")) return cmd_focus(argc - 2, argv + 2);
    if (!strcmp(argv[1], "tonemap")) return cli_tonemap(argc - 2, argv + 2);
    return cli_usage_error("unknown command '%s' (accepted: build, slice, plan, info, focus, tonemap; see caustab --help)",
                           argv[1]);
}
