/*
 * build.c -- the whole job: surface -> screen -> depth stack -> writers.
 * This is the only module that knows the order of the stages; each stage
 * is its own object (surface.c, screen.c, propagate.c, stack.c, writer.c).
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "core/fft.h"
#include "core/parallel.h"
#include "core/buffers.h"
#include "propagate/section.h"
#include "stack/timed.h"
#include "job/prepare.h"
#include "job/refine.h"
#include "filter/filter.h"  /* the light below the surface */
#include "io/writer.h"
#include "io/encoder.h"
#include "stack/resample.h"
#include "screen/light.h"
#include "screen/shadow.h"
#include "screen/screen.h"  /* ct_wavelength_zenith */
#include "surface/slopes.h"
#include "surface/ocean.h"
#include "io/sidecar.h"
#include "vdb/vdb_shim.h"
#include "core/base.h"
#include "caustab/job.h"
#include "caustab/unstable.h"

#include <fftw3.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

void ct_job_default(ct_job *job)
{
    memset(job, 0, sizeof *job);
    ct_surface_params_default(&job->surface);
    job->wavelength_rule = CT_WAVELENGTH_AUTO;
    job->ior = 1.333;
    job->propagator = CT_PROP_BEAM;
    job->sun.radius_deg = CT_SUN_RADIUS;
    job->precision = CT_FLOAT;
    job->effort = CT_FFT_MEASURE;
    job->threads = 1;
}

void ct_job_preset_stam96(ct_job *job)
{
    job->propagator = CT_PROP_ASM;
    job->wavelength_rule = CT_WAVELENGTH_MORAVEC;
    job->sun = (ct_sun){0};
}

/* An ocean surface for a scene: what the pool and sea presets set. */
struct ocean_scene {
    double tile, wind, rms_slope, cutoff, speed;
    size_t n;
};

static void set_ocean(ct_job *job, const struct ocean_scene *o)
{
    ct_surface_params *s = &job->surface;
    s->kind = CT_SURFACE_OCEAN;
    s->tile = o->tile;
    s->n = o->n;
    s->wind = o->wind;
    s->rms_slope = o->rms_slope;
    s->rms_height = 0;
    s->cutoff = o->cutoff;
    s->speed = o->speed;
}

void ct_job_preset_pool(ct_job *job)
{
    set_ocean(job, &(struct ocean_scene){.tile = 4, .n = 1024, .wind = 1, .rms_slope = 0.06, .cutoff = 0.01,
                                         .speed = 0.3});
}

/* A physical sea: Elfouhaily's spectrum in its own amplitudes (no rms,
 * no cutoff), fully developed under a 3 m/s wind, on an 8 m tile at N =
 * 1024 (7.8 mm: 98% of its slope variance), sea water's index (salinity
 * 35, 20 C, 589.3 nm: Quan and Fry), Petzold's coastal water, a clear sky. */
void ct_job_preset_sea(ct_job *job)
{
    set_ocean(job, &(struct ocean_scene){.tile = 8, .n = 1024, .wind = 3, .rms_slope = 0, .cutoff = 0, .speed = 1});
    job->surface.spectrum = CT_SPECTRUM_ELFOUHAILY;
    job->surface.inverse_wave_age = 0, job->surface.fetch = 0;
    job->ior = ct_water_ior(589.3, 20, 35);
    ct_water_preset("coastal", &job->water);  /* the sea scatters: Petzold's coastal ocean */
    job->sky = (ct_sky){.kind = CT_SKY_CLEAR};
    job->fresnel = 1;  /* a low sun's sun-facing facets take in far more than a flat sea (docs/physics.md) */
}

/* The job's FFTW wisdom: one file pair per grid size (prefix-N.f, .d), so
 * a run parses only the plans of its N (one file of every size ever
 * planned took 4-6 ms to read here), rewritten only when planning added
 * to it. */
struct wisdom_cache {
    char path[4096];
    char *loaded;             /* the wisdom after loading, or NULL: no cache */
};

static void wisdom_open(const ct_job *j, struct wisdom_cache *w)
{
    w->loaded = NULL;
    if (!j->wisdom || (size_t)snprintf(w->path, sizeof w->path, "%s-%zu", j->wisdom, j->surface.n) >= sizeof w->path)
        return;
    ct_wisdom_load(w->path);  /* a missing file is an empty cache */
    w->loaded = ct_wisdom_snapshot();
}

static void wisdom_close(struct wisdom_cache *w)
{
    if (!w->loaded) return;
    char *now = ct_wisdom_snapshot();
    if (!now || strcmp(now, w->loaded) != 0) ct_wisdom_save(w->path);  /* a cache: failure is harmless */
    free(now), free(w->loaded);
    w->loaded = NULL;
}

struct run {
    const ct_job *job;
    const ct_job_hooks *hooks;
    ct_job_result *res;
    ct_surface *surface;
    ct_propagator *props[CT_MAX_CHANNELS];  /* one per colour channel */
    size_t channels;
    ct_writer **writers;
    unsigned char *active;    /* per output: takes the frame being built */
    double *write_seconds;    /* per output: time in its writer (encoding threads' too) */
    ct_encoder *encoder;      /* when an output encodes its slices apart (PNG) */
    ct_resampler *resampler;  /* when out_size < N */
    void *small;              /* the resampled slice */
    void *plane[2];           /* colour + resampling: one channel, before and after */
    double scale[CT_MAX_CHANNELS]; /* --irradiance: absolute units per channel */
    struct ct_light_below below[CT_MAX_CHANNELS]; /* with water or sky: how each
                                  channel's light fades with depth */
    int fades;                /* the absolute level falls with depth (water or sky given) */
    void *scaled;             /* the slice in them */
    double *h;
    size_t frame, done, total;
    size_t first, step;       /* the frame's depths built here: first + k step */
    size_t next_depth;        /* the next depth its writers take */
    int writes;               /* whether any writer takes the frame */
    double *z_here;           /* the depths [m] built here */
    void *fetched;            /* a slice from hooks->fetch */
    struct wisdom_cache wisdom;
    ct_status sink_status;
    char sink_message[512];  /* the writer's error, kept across the stack's */
    int line;                 /* ct_section_run */
    int planning;             /* ct_job_prepare_only: a beam's error estimated even with supersample given */
    double *shadowed;         /* per frame of the table: the share of its N x N samples in shadow */
};

/* Mono jobs have one channel, with the job's ior, at 550 nm. */
static int has_channels(const ct_job *j) { return j->channel_count >= 1 && j->channels[0].name[0]; }
size_t ct_job_channel_count(const ct_job *j) { return has_channels(j) ? j->channel_count : 1; }
static size_t channel_count(const ct_job *j) { return ct_job_channel_count(j); }
static double channel_ior(const ct_job *j, size_t c) { return has_channels(j) ? j->channels[c].ior : j->ior; }

/* The job's fields a table's record and a propagator's optics take as
 * they are, one line each (a group of knobs -- ct_sun, ct_output_options --
 * is one line, copied whole); what is derived is set after the copy. CARRY
 * refuses to compile when the two fields differ in size. */
struct carried {
    size_t to, from, bytes;
};
#define JOB_FIELD(f) (((const ct_job *)0)->f)
#define CARRY_AS(T, to_field, from_field)                                                            \
    {offsetof(T, to_field), offsetof(ct_job, from_field),                                             \
     sizeof(char[sizeof(((T *)0)->to_field) == sizeof JOB_FIELD(from_field) ? 1 : -1]) * 0 +            \
         sizeof JOB_FIELD(from_field)}
#define CARRY(T, field) CARRY_AS(T, field, field)

static const struct carried to_table_info[] = {
    CARRY(ct_table_info, out_filter), CARRY(ct_table_info, depth_count), CARRY(ct_table_info, depths),
    CARRY(ct_table_info, frame_count), CARRY(ct_table_info, animated), CARRY(ct_table_info, times),
    CARRY(ct_table_info, ior), CARRY(ct_table_info, precision), CARRY(ct_table_info, propagator),
    CARRY(ct_table_info, wavelength_rule), CARRY(ct_table_info, options), CARRY(ct_table_info, sun),
    CARRY(ct_table_info, water), CARRY(ct_table_info, sky),
    CARRY(ct_table_info, fresnel), CARRY(ct_table_info, irradiance), CARRY(ct_table_info, frame_begin),
    CARRY(ct_table_info, frame_end), CARRY_AS(ct_table_info, heightmap, heightmap_path),
    CARRY_AS(ct_table_info, tile, surface.tile),
};
static const struct carried to_optics[] = {
    CARRY(ct_optics, ior), CARRY_AS(ct_optics, kind, propagator), CARRY(ct_optics, precision), CARRY(ct_optics, effort),
    CARRY(ct_optics, supersample), CARRY(ct_optics, sun), CARRY(ct_optics, fresnel), CARRY(ct_optics, water),
    CARRY(ct_optics, sky), CARRY(ct_optics, disk_resolve),
    CARRY_AS(ct_optics, tile, surface.tile),
};
#undef CARRY
#undef CARRY_AS
#undef JOB_FIELD

static void carry(void *to, const ct_job *job, const struct carried *rows, size_t count)
{
    for (size_t i = 0; i < count; i++) memcpy((char *)to + rows[i].to, (const char *)job + rows[i].from, rows[i].bytes);
}

ct_table_info ct_job_table_info(const ct_job *job, const ct_job_result *res)
{
    size_t n = job->out_size ? job->out_size : job->surface.n;
    ct_table_info info = {0};
    carry(&info, job, to_table_info, sizeof to_table_info / sizeof *to_table_info);
    info.out_n = n, info.grid_n = job->surface.n, info.dx = job->surface.tile / (double)n;
    info.wavelength = res->wavelength, info.surface = &job->surface;
    info.built = job->surface.kind == CT_SURFACE_OCEAN && res->stats.modes ? &res->stats : NULL;
    info.supersample = ct_propagator_kind_geometric(job->propagator) ? (job->supersample ? job->supersample : 1) : 0;
    if (res->refinement.rays) info.supersample = res->refinement.rays;
    info.refinement = res->refinement.rays ? &res->refinement : NULL;
    info.channel_count = channel_count(job), info.channels = has_channels(job) ? job->channels : NULL;
    info.threads = job->threads > 0 ? (size_t)job->threads : 0;
    info.shadow_onset_deg = res->shadow_onset_deg;
    return info;
}

/* Channel c's optics: the job's, at the resolved wavelength, c's index
 * and c's wavelength for the water and the sky (a mono table's: 550 nm). */
static ct_optics channel_optics(const ct_job *job, size_t c, double wavelength)
{
    ct_optics o = {0};
    carry(&o, job, to_optics, sizeof to_optics / sizeof *to_optics);
    o.n = job->surface.n, o.wavelength = wavelength, o.ior = channel_ior(job, c);
    o.light_nm = has_channels(job) ? job->channels[c].wavelength_nm : 550;
    return o;
}


/* What prepare() made: the wisdom saved if a failed set-up left it open,
 * the heights, the propagators, the surface. */
static void end_setup(struct run *r)
{
    wisdom_close(&r->wisdom);
    ct_free_big(r->h);
    free(r->shadowed);
    for (size_t c = 0; c < CT_MAX_CHANNELS; c++) ct_propagator_destroy(r->props[c]);
    ct_surface_destroy(r->surface);
}

static ct_status check_channels(const ct_job *j)
{
    if (j->channel_count > CT_MAX_CHANNELS)
        CT_FAIL(CT_EINVAL, "%zu channels: accepted 1 .. %d", j->channel_count, CT_MAX_CHANNELS);
    if (j->channel_count > 1 && !has_channels(j))
        CT_FAIL(CT_EINVAL, "%zu channels without names: ct_channels_rgb or ct_channels_wavelengths fill them",
                j->channel_count);
    for (size_t c = 0; has_channels(j) && c < j->channel_count; c++) {
        const ct_channel *ch = &j->channels[c];
        if (!(ch->ior > 1) || !isfinite(ch->ior) || !ch->name[0] || !memchr(ch->name, 0, sizeof ch->name) ||
            !(ch->wavelength_nm >= 400 && ch->wavelength_nm <= 700) || !(ch->weight >= 0 && ch->weight <= 1))
            CT_FAIL(CT_EINVAL, "channel %zu: a name, an ior > 1, a wavelength 400 .. 700 nm and a weight 0 .. 1 are "
                    "needed (ct_channels_rgb, ct_channels_wavelengths)", c);
        for (size_t d = 0; d < c; d++)
            if (!strcmp(ch->name, j->channels[d].name))
                CT_FAIL(CT_EINVAL, "channel %zu: the name '%s' twice (the EXR channels and VDB grids take them)", c,
                        ch->name);
    }
    return CT_OK;
}

/* The depths, times and sizes of a job (outputs are checked by the caller:
 * tables, slices and plans accept different ones). */
static ct_status check_limits(const ct_job *j)
{
    const struct { const char *what; size_t value, lo, hi; } limits[] = {
        {"N (samples per side)", j->surface.n, 4, CT_MAX_N},
        {"the depth count", j->depth_count, 1, CT_MAX_DEPTHS},
        {"the frame count", j->frame_count, 1, CT_MAX_FRAMES},
        {"rays per pixel side", j->supersample, 0, CT_MAX_RAYS},
        {"the disk's finer grid (--disk-resolve)", j->disk_resolve, 0, CT_MAX_DISK_RESOLVE},
        {"the thread count", (size_t)(j->threads > 0 ? j->threads : 0), 1, CT_MAX_THREADS},
    };
    for (size_t i = 0; i < sizeof limits / sizeof limits[0]; i++)
        if (limits[i].value < limits[i].lo || limits[i].value > limits[i].hi)
            CT_FAIL(limits[i].value > limits[i].hi ? CT_ELIMIT : CT_EINVAL, "%s is %zu: accepted %zu .. %zu",
                    limits[i].what, limits[i].value, limits[i].lo, limits[i].hi);
    return CT_OK;
}

static ct_status check_inputs(const ct_job *j)
{
    if (j->depth_count < 1 || !j->depths) CT_FAIL(CT_EINVAL, "no depths to build");
    if (j->frame_count < 1 || !j->times) CT_FAIL(CT_EINVAL, "no frames to build");
    CT_TRY(check_limits(j));
    CT_TRY(ct_check_sun(&j->sun));
    CT_TRY(check_channels(j));
    if (!(j->irradiance >= 0) || !isfinite(j->irradiance))
        CT_FAIL(CT_EINVAL, "irradiance %g: accepted > 0 (the sun's, on a plane facing it), or 0 for relative tables",
                j->irradiance);
    if (j->fresnel && !ct_propagator_kind_geometric(j->propagator))
        CT_FAIL(CT_EINVAL, "Fresnel weighting is for the ray and beam propagators (a wave's screen is pure phase)");
    CT_TRY(ct_check_frame_range(NULL, j->animated, j->frame_begin, j->frame_end, j->frame_count));
    size_t slices = j->frame_count * j->depth_count;
    if (j->slice_end ? j->slice_begin >= j->slice_end || j->slice_end > slices : j->slice_begin != 0)
        CT_FAIL(CT_EINVAL, "slice range %zu .. %zu: accepted begin < end <= frames x depths = %zu (end 0: all)",
                j->slice_begin, j->slice_end, slices);
    if (j->out_size && (j->out_size < 4 || j->out_size > j->surface.n))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_OUT_SIZE, "out_size %zu: accepted 4 .. N = %zu (the simulation grid)", j->out_size,
                      j->surface.n);
    if ((unsigned)j->out_filter > CT_OUT_BAND)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_OUT_FILTER, "out_filter %d: accepted %s", (int)j->out_filter,
                      ct_name_list(CT_NAMES_OUT_FILTER));
    for (size_t d = 0; d < j->depth_count; d++)
        if (!(j->depths[d] >= 0) || !isfinite(j->depths[d]))
            CT_FAIL(CT_EINVAL, "depth %g m: depths must be finite and >= 0", j->depths[d]);
    for (size_t f = 0; f < j->frame_count; f++)
        if (!isfinite(j->times[f])) CT_FAIL(CT_EINVAL, "time %g s: must be finite", j->times[f]);
    return CT_OK;
}

/* The table outputs: known formats, no two writing the same file. */
static ct_status check_outputs(const ct_job *j)
{
    CT_TRY(ct_check_output_options(&j->options));
    for (size_t o = 0; o < j->output_count; o++) {
        if (!ct_writer_supports(j->outputs[o]))
            CT_FAIL(CT_EINVAL, "%s: unknown output format (accepted: %s)", j->outputs[o], ct_writer_formats());
        CT_TRY(ct_check_frame_range(j->outputs[o], j->animated, j->frame_begin, j->frame_end, j->frame_count));
        CT_TRY(ct_format_check_channels(j->outputs[o], channel_count(j)));
        for (size_t p = 0; p < o; p++)
            if (ct_writer_conflict(j->outputs[p], j->outputs[o]))
                CT_FAIL(CT_EINVAL, "-o %s and -o %s would write the same file (NAME.inc, or NAME.json: a .npy's sidecar "
                        "and statistics): give them different names",
                        j->outputs[p], j->outputs[o]);
    }
    return CT_OK;
}

static ct_status check_job(const ct_job *j, const ct_job_hooks *hooks)
{
    CT_TRY(check_inputs(j));
    if (j->surface_out && !ct_surface_format_supported(j->surface_out))
        CT_FAIL(CT_EINVAL, "%s: unknown surface format (accepted: .npy, .exr)", j->surface_out);
    if (j->output_count < 1 && !(hooks && hooks->slice)) CT_FAIL(CT_EINVAL, "no output files given");
    if (j->slice_end && j->output_count && !(hooks && hooks->fetch))
        CT_FAIL(CT_EINVAL, "a job with a slice range and outputs needs hooks->fetch for the slices it does not build");
    if (j->resume && !j->animated)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_RESUME, "resume continues an animation (frame_count > 1); a still is built whole");
    return check_outputs(j);
}

static void warn(struct run *r, ct_warning kind, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void warn(struct run *r, ct_warning kind, const char *fmt, ...)
{
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (r->job->strict) {  /* the first warning becomes the error */
        if (r->res->warnings++ == 0) ct_fail_field(CT_EINVAL, CT_FIELD_STRICT, "%s (refused: strict)", msg);
        return;
    }
    r->res->warnings++;
    if (r->hooks && r->hooks->warning) r->hooks->warning(r->hooks->user, kind, msg);
}

/* Times at which the sampling rule is checked. A looped ocean is sampled at
 * CT_LOOP_SLOPE_SAMPLES times over its loop whatever frames are asked for,
 * so every frame of an animation, built in one run or one frame per run,
 * gets the same AUTO wavelength; otherwise the frames themselves. */
#define CT_LOOP_SLOPE_SAMPLES 16

static double slope_time(const ct_job *j, size_t i)
{
    if (j->surface.kind == CT_SURFACE_OCEAN && j->surface.loop > 0)
        return j->surface.loop * (double)i / CT_LOOP_SLOPE_SAMPLES;
    return j->times[i];
}

static size_t slope_time_count(const ct_job *j)
{
    return j->surface.loop > 0 ? CT_LOOP_SLOPE_SAMPLES : j->frame_count;
}

/* One set-up thread's share of the slope pass: samples [f0, f1). */
struct slope_pass {
    struct run *r;
    const ct_slope_plan *plan;
    const double *toward;
    double *slope, *up;      /* per sample */
    int failed;              /* a thread's scratch could not be allocated */
};

static void slope_samples(void *ctx, size_t f0, size_t f1)
{
    struct slope_pass *p = ctx;
    const ct_job *j = p->r->job;
    size_t n = j->surface.n;
    void *surf = ct_alloc_big(ct_surface_work_bytes(p->r->surface)), *work = ct_alloc_big(ct_slope_work_bytes(n));
    int ocean = j->surface.kind == CT_SURFACE_OCEAN;
    double *h = ocean ? NULL : ct_alloc_big(n * n * sizeof *h);
    for (size_t f = f0; f < f1 && surf && work && (ocean || h); f++) {
        double rms, t = slope_time(j, f);  /* finite: checked */
        const void *spectrum = ct_surface_spectrum_with(p->r->surface, t, surf);
        if (spectrum) {  /* an ocean: the slopes from its spectrum, the heights only for sample 0 */
            ct_slope_plan_stats_spectrum(p->plan, spectrum, p->toward, work, &p->slope[f], &rms, &p->up[f]);
            if (f == 0) ct_surface_transform_with(p->r->surface, surf, p->r->h);
            continue;
        }
        ct_surface_heights_with(p->r->surface, t, surf, h);
        ct_slope_plan_stats(p->plan, h, p->toward, work, &p->slope[f], &rms, &p->up[f]);
        if (f == 0) memcpy(p->r->h, h, n * n * sizeof *h);
    }
    if (!surf || !work || (!ocean && !h)) p->failed = 1;
    ct_free_big(surf), ct_free_big(work), ct_free_big(h);
}

/* A static surface measured its slopes when it was made: the steepest is
 * the sampling rule's, and it bounds the slope toward the sun, which only
 * a sun that low needs exactly (0: it does). */
static int static_slopes(struct run *r, double *slope, double *toward_sun)
{
    const ct_job *j = r->job;
    ct_surface_stats stats;
    ct_surface_get_stats(r->surface, &stats);
    if (atan(stats.max_slope) * (180.0 / CT_PI) >= ct_sun_elevation_deg(&j->sun) - j->sun.radius_deg - 1e-6) return 0;
    *slope = stats.max_slope;
    *toward_sun = NAN;  /* below the steepest slope, not measured: nothing is in shadow */
    return 1;
}

/* Largest slope the screen will have (the sampling rule must hold for
 * all), and the steepest slope toward the sun (no facet may face away
 * from it). A static surface's heights are those of every frame. The
 * samples are spread over the job's threads (each its own scratch, one
 * plan); the maxima do not depend on the order, so neither on the
 * threads. r->h is left holding slope_time(j, 0). */
static ct_status slopes_over_frames(struct run *r, double *slope, double *toward_sun)
{
    const ct_job *j = r->job;
    if (j->surface.kind != CT_SURFACE_OCEAN && static_slopes(r, slope, toward_sun))
        return ct_surface_heights(r->surface, slope_time(j, 0), r->h);
    size_t n = j->surface.n, count = j->surface.kind == CT_SURFACE_OCEAN ? slope_time_count(j) : 1;
    ct_refraction light;
    ct_refraction_init(&light, &j->sun, j->ior, 0);
    struct slope_pass p = {.r = r, .toward = light.toward};
    p.slope = calloc(count, sizeof *p.slope);
    p.up = calloc(count, sizeof *p.up);
    ct_slope_plan *plan = NULL;
    ct_status st = p.slope && p.up ? ct_slope_plan_create(n, j->surface.tile, j->surface.kind != CT_SURFACE_OCEAN, &plan)
                                   : ct_fail(CT_ENOMEM, "slopes: out of memory");
    p.plan = plan;
    if (st == CT_OK) ct_parallel_for(count > 1 ? j->threads : 1, count, slope_samples, &p);
    if (st == CT_OK && p.failed) st = ct_fail(CT_ENOMEM, "slopes of %zu x %zu heights: out of memory", n, n);
    *slope = *toward_sun = 0;
    for (size_t f = 0; st == CT_OK && f < count; f++) {
        *slope = fmax(*slope, p.slope[f]);
        *toward_sun = fmax(*toward_sun, p.up[f]);
    }
    ct_slope_plan_destroy(plan);
    free(p.slope), free(p.up);
    return st;
}

/* The wave propagators' phase screen is exact while every facet faces the
 * sun; a sun whose disk reaches below the elevation at which the waves
 * begin to shadow each other is refused for them, with what does model
 * it. */
static ct_status check_wave_shadowing(const ct_job *j, double toward_sun)
{
    double onset = ct_shadow_onset_deg(toward_sun);
    if (isnan(toward_sun) || ct_propagator_kind_geometric(j->propagator)) return CT_OK;
    if (ct_sun_elevation_deg(&j->sun) - j->sun.radius_deg <= onset)
        CT_FAIL(CT_EINVAL, "sun elevation %g degrees%s: below %.3g degrees these waves shadow each other (the steepest "
                "slope toward the sun is %.3g), which the %s propagator's phase screen does not model; the beam or "
                "ray propagator models them, or raise the sun above %.3g degrees", ct_sun_elevation_deg(&j->sun),
                j->sun.radius_deg > 0 ? " less its radius" : "", onset, toward_sun,
                ct_name(CT_NAMES_PROPAGATOR, j->propagator), onset + j->sun.radius_deg);
    return CT_OK;
}

/* One set-up thread's share of the shadow pass: frames [f0, f1). */
struct shadow_pass {
    const ct_job *job;
    const ct_surface *surface;
    ct_refraction light;
    double *share;
    int failed;
};

static void shadow_frames(void *ctx, size_t f0, size_t f1)
{
    struct shadow_pass *p = ctx;
    size_t n = p->job->surface.n;
    void *surf = ct_alloc_big(ct_surface_work_bytes(p->surface));
    double *h = ct_alloc_big(n * n * sizeof *h);
    unsigned char *lit = malloc(n * n);
    for (size_t f = f0; f < f1 && surf && h && lit; f++) {
        size_t dark = 0;
        if (ct_surface_heights_with(p->surface, p->job->times[f], surf, h) != CT_OK ||
            ct_shadow_mask(h, n, p->job->surface.tile / (double)n, &p->light, lit, &dark) != CT_OK) {
            p->failed = 1;  /* either fails only for memory */
            break;
        }
        p->share[f] = (double)dark / ((double)n * (double)n);
    }
    if (!surf || !h || !lit) p->failed = 1;
    ct_free_big(surf), ct_free_big(h), free(lit);
}

/* share[f] for every frame of the table: the share of its N x N samples in
 * the sun's shadow (screen/shadow.c), on the job's threads. */
static ct_status frame_shadows(const ct_job *j, const ct_surface *surface, double *share)
{
    struct shadow_pass p = {.job = j, .surface = surface, .share = share};
    ct_refraction_init(&p.light, &j->sun, j->ior, 0);
    ct_parallel_for(j->frame_count > 1 ? j->threads : 1, j->frame_count, shadow_frames, &p);
    if (p.failed) CT_FAIL(CT_ENOMEM, "shadows of %zu x %zu heights: out of memory", j->surface.n, j->surface.n);
    return CT_OK;
}

/* Whether a run of this result has frames in shadow to measure. */
static int shadows_measured(const ct_job *j, const ct_job_result *res)
{
    return ct_propagator_kind_geometric(j->propagator) && ct_sun_elevation_deg(&j->sun) < res->shadow_onset_deg;
}

ct_status ct_job_frame_shadows(const ct_job *j, const ct_job_result *res, double *share)
{
    memset(share, 0, j->frame_count * sizeof *share);
    if (!shadows_measured(j, res)) return CT_OK;
    ct_surface_params sp = j->surface;
    sp.threads = j->threads;
    ct_surface *surface = NULL;
    char *wisdom = ct_wisdom_set_aside();  /* the same heights as the run's */
    ct_status st = ct_surface_create(&sp, &surface);
    if (st == CT_OK) st = frame_shadows(j, surface, share);
    ct_wisdom_restore(wisdom);
    ct_surface_destroy(surface);
    return st;
}

/* The shadowed share of every frame of the table (what the sidecar and the
 * plan report), and the one note that says so; all 0, and nothing
 * computed, under a sun above the onset of shadows. */
static ct_status measure_shadows(struct run *r, double toward_sun)
{
    const ct_job *j = r->job;
    ct_job_result *res = r->res;
    res->shadow_onset_deg = isnan(toward_sun) ? NAN : ct_shadow_onset_deg(toward_sun);
    if (!(r->shadowed = calloc(j->frame_count, sizeof *r->shadowed))) CT_FAIL(CT_ENOMEM, "shadows: out of memory");
    if (!shadows_measured(j, res)) return CT_OK;
    CT_TRY(frame_shadows(j, r->surface, r->shadowed));
    for (size_t f = 0; f < j->frame_count; f++) {
        if (r->shadowed[f] > res->shadowed_share) res->shadowed_share = r->shadowed[f], res->shadowed_frame = f;
        res->shadowed_mean += r->shadowed[f] / (double)j->frame_count;
    }
    if (res->shadowed_share > 0 && r->hooks && r->hooks->note) {
        char msg[400], frame[40] = "";
        if (j->frame_count > 1) snprintf(frame, sizeof frame, " (frame %zu, from 1)", res->shadowed_frame + 1);
        snprintf(msg, sizeof msg, "the sun at %g degrees is below %.3g degrees, where these waves begin to shadow each "
                 "other: up to %.3g%% of the surface is in shadow%s, and carries no light", ct_sun_elevation_deg(&j->sun),
                 res->shadow_onset_deg, 100 * res->shadowed_share, frame);
        r->hooks->note(r->hooks->user, msg);
    }
    return CT_OK;
}

/* The depth below which the tile's own waves focus [m]: a sine of
 * amplitude A and wavenumber K focuses at a path n / ((n - 1) A K^2)
 * (physics.md), A K^2 = sqrt(2) times its rms curvature, reached at depth
 * cos(theta_w) times that under an oblique sun; infinite without such
 * waves. */
static double tile_focal_depth(const ct_job *j, const ct_surface_stats *stats)
{
    if (j->surface.kind != CT_SURFACE_OCEAN || !(stats->tile_curvature > 0)) return INFINITY;
    double st = sin(ct_sun_zenith_deg(&j->sun) * (CT_PI / 180)) / j->ior;
    return sqrt(1 - st * st) * j->ior / ((j->ior - 1) * sqrt(2.0) * stats->tile_curvature);
}

/* x > 0 rounded up to 3 significant digits: a bound, as printed, that
 * still holds. */
static double up_to_3_digits(double x)
{
    if (!(x > 0) || !isfinite(x)) return x;
    double unit = pow(10, floor(log10(x)) - 2);
    return ceil(x / unit * (1 - 1e-12)) * unit;
}

static void check_warnings(struct run *r)
{
    const ct_job *j = r->job;
    const ct_screen_report *rep = &r->res->report;
    double zmax = 0, dx = j->surface.tile / (double)j->surface.n;
    for (size_t d = 0; d < j->depth_count; d++) zmax = fmax(zmax, j->depths[d]);
    double lambda_min = rep->lambda_min;
    int wave = !ct_propagator_kind_geometric(j->propagator);  /* rays and beams have no wavelength */
    if (wave && r->res->wavelength < lambda_min)
        warn(r, CT_WARN_ALIASING, "the screen aliases: max slope %.3g needs a wavelength >= %.4g m "
             "(have %.4g m); use the auto wavelength rule, or N = %zu at this wavelength",
             r->res->max_slope, lambda_min, r->res->wavelength, rep->n_needed);
    if (wave && rep->evanescent_share > CT_EVANESCENT_WARN)
        warn(r, CT_WARN_EVANESCENT, "%.3g%% of the light is in evanescent bins and is lost with depth; "
             "a wavelength below %.4g m (sqrt(2) dx) keeps it", 100 * rep->evanescent_share, sqrt(2.0) * dx);
    if (j->propagator == CT_PROP_FRESNEL && rep->fresnel_error > CT_FRESNEL_WARN)
        warn(r, CT_WARN_FRESNEL, "Fresnel is outside its validity: phase error %.3g rad at %g m "
             "(limit %g); use the asm propagator", rep->fresnel_error, zmax, CT_FRESNEL_WARN);
    const ct_surface_params *s = &j->surface;
    if (s->kind == CT_SURFACE_OCEAN && s->spectrum == CT_SPECTRUM_ELFOUHAILY && !(s->rms_height > 0) &&
        !(s->rms_slope > 0)) {
        double total = ct_elfouhaily_slope_variance(s->wind, ct_surface_inverse_wave_age(s), 1e4);
        double built = r->res->stats.rms_slope;
        if (built * built < total * 2 / 3)
            warn(r, CT_WARN_UNRESOLVED, "the grid holds %.0f%% of the sea's slope variance (%.3g of %.3g): the "
                 "waves shorter than 2 dx = %.3g m are missing from the table; a finer grid holds them",
                 100 * built * built / total, built * built, total, 2 * dx);
    }
    if (r->res->stats.frozen_share > CT_FROZEN_WARN)
        warn(r, CT_WARN_FROZEN, "a loop of %g s freezes %zu modes (%.3g%% of the height variance) "
             "slower than one cycle per loop; a loop of %.3g s or longer freezes nothing visible", j->surface.loop,
             r->res->stats.frozen_modes, 100 * r->res->stats.frozen_share, up_to_3_digits(r->res->stats.shortest_loop));
    double tile_focus = tile_focal_depth(j, &r->res->stats);
    if (zmax > tile_focus)
        warn(r, CT_WARN_TILE, "the tile's own waves (wavelengths %g .. %g m) focus from about %.3g m down (their "
             "rms curvature), above the deepest depth, %g m: there the table shows the tile's period as bands; "
             "a larger tile (--tile, N to keep dx) moves them deeper", j->surface.tile, j->surface.tile / 2,
             tile_focus, zmax);
}

/* Where the estimated error of the beam table passes the tolerance: a
 * refinement past what is tried, or the job's own S, F (a plan). */
static void accuracy_warning(struct run *r)
{
    const ct_job *j = r->job;
    const ct_beam_refinement *e = &r->res->refinement;
    double worst = 0, at = 0;
    for (size_t d = 0; d < j->depth_count; d++) {
        double v = ct_beam_refinement_error(e, j->depths[d]);
        if (v > worst) worst = v, at = j->depths[d];
    }
    if (!(worst > e->tolerance)) return;
    if (e->given)
        warn(r, CT_WARN_ACCURACY, "beam %zu x %zu: the estimated error is %.2g at %.3g m, past %g; leave out --rays "
             "(the default refines until the estimate is within --beam-tolerance)", e->rays, e->rays, worst, at,
             e->tolerance);
    else
        warn(r, CT_WARN_ACCURACY, "the finest refinement tried (%zu x %zu cells a pixel, the disk's %zu x %zu grid) "
             "leaves an estimated error of %.2g at %.3g m, past --beam-tolerance %g: --rays 4 or more cuts the cells "
             "finer (uniformly, up to %d)", e->rays, e->rays, e->disk_resolve, e->disk_resolve, worst, at,
             e->tolerance, CT_MAX_RAYS);
}

/* The default beam's refinement (job/refine.h), from frame 0's heights
 * under the most refracting channel's optics; the job refused if what it
 * chose would pass max_memory. */
static ct_status refine(struct run *r, size_t most)
{
    const ct_job *j = r->job;
    ct_beam_refinement *e = &r->res->refinement;
    if (j->propagator != CT_PROP_BEAM || (j->supersample && !r->planning)) return CT_OK;
    ct_optics o = channel_optics(j, most, r->res->wavelength);
    CT_TRY(ct_refine_choose(j, &o, r->h, r->hooks, e));
    if (j->supersample) {  /* a plan of the job's own S, F, at every depth */
        e->given = 1, e->capped = 0, e->rays = j->supersample, e->disk_resolve = j->disk_resolve ? j->disk_resolve : 1;
        e->rays_from = e->finer_from = -INFINITY, e->rays_to = e->finer_to = INFINITY;
    }
    size_t before = r->res->warnings;
    accuracy_warning(r);
    if (j->strict && r->res->warnings > before) return CT_EINVAL;  /* message set by warn() */
    if (j->supersample) return CT_OK;
    size_t need = ct_job_memory_refined(j, e);
    if (j->max_memory && need > j->max_memory)
        CT_FAIL_FIELD(CT_ELIMIT, CT_FIELD_MAX_MEMORY, "the refinement this surface needs (%zu x %zu cells a pixel, "
                      "the disk's %zu x %zu grid) takes about %.2f GiB, over max_memory %.2f GiB: give --rays 1 (or "
                      "raise --beam-tolerance) to build it unrefined, or raise max_memory",
                      r->res->refinement.rays, r->res->refinement.rays, r->res->refinement.disk_resolve,
                      r->res->refinement.disk_resolve, (double)need / 1073741824.0,
                      (double)j->max_memory / 1073741824.0);
    return CT_OK;
}

/* A channel's optics with the refinement chosen (none made: as they are). */
static void refined(ct_optics *o, const ct_beam_refinement *r)
{
    if (!r->rays || r->given) return;
    o->supersample = 1, o->disk_resolve = r->disk_resolve;
    o->finer_from = r->finer_from, o->finer_to = r->finer_to;
    if (r->rays > 1) o->refined_rays = r->rays, o->refined_from = r->rays_from, o->refined_to = r->rays_to;
}

static ct_status prepare(struct run *r)
{
    const ct_job *j = r->job;
    ct_surface_params sp = j->surface;
    sp.threads = j->threads;  /* the set-up's loops on the stack's threads */
    size_t n = j->surface.n;
    double toward_sun;
    char *wisdom = ct_wisdom_set_aside();  /* the same heights and slopes in every job */
    ct_status st = ct_surface_create(&sp, &r->surface);
    if (st == CT_OK && !(r->h = ct_alloc_big(n * n * sizeof *r->h))) st = ct_fail(CT_ENOMEM, "heights: out of memory");
    if (st == CT_OK) st = slopes_over_frames(r, &r->res->max_slope, &toward_sun);
    ct_wisdom_restore(wisdom);
    CT_TRY(st);
    ct_surface_get_stats(r->surface, &r->res->stats);
    CT_TRY(check_wave_shadowing(j, toward_sun));
    CT_TRY(measure_shadows(r, toward_sun));
    /* one wavelength for every channel, resolved for the most refracting */
    r->channels = channel_count(j);
    size_t most = 0;
    for (size_t c = 0; c < r->channels; c++)
        if (channel_ior(j, c) > channel_ior(j, most)) most = c;
    CT_TRY(ct_wavelength_zenith(j->wavelength_rule, j->wavelength, r->res->max_slope, n, j->surface.tile,
                                channel_ior(j, most), ct_sun_zenith_deg(&j->sun), &r->res->wavelength));
    wisdom_open(j, &r->wisdom);
    if (slope_time(j, 0) != j->times[0])  /* else r->h holds frame 0 already (a still: computed once) */
        CT_TRY(ct_surface_heights(r->surface, j->times[0], r->h));
    CT_TRY(refine(r, most));
    for (size_t c = 0; c < r->channels; c++) {
        ct_optics o = channel_optics(j, c, r->res->wavelength);
        refined(&o, &r->res->refinement);
        CT_TRY(ct_propagator_create(&o, &r->props[c]));
        CT_TRY(ct_propagator_set_heights(r->props[c], r->h));
    }
    if (!r->line) wisdom_close(&r->wisdom);  /* a line's plan is still to come */
    r->res->slice_bytes = r->channels * ct_propagator_slice_bytes(r->props[0]);
    double zmax = 0;
    for (size_t d = 0; d < j->depth_count; d++) zmax = fmax(zmax, j->depths[d]);
    CT_TRY(ct_propagator_report(r->props[most], r->res->max_slope, zmax, &r->res->report));
    size_t before = r->res->warnings;
    check_warnings(r);
    if (j->strict && r->res->warnings > before) return CT_EINVAL;  /* message set by warn() */
    return CT_OK;
}

/* --out-size: each channel of the slice resampled onto the output grid
 * (the resampler takes one plane; colour is interleaved). */
static void resample(struct run *r, const void *slice)
{
    size_t c = r->channels, n = r->job->surface.n, m = r->job->out_size, e = r->job->precision == CT_DOUBLE ? 8 : 4;
    if (c == 1) {
        ct_resampler_run(r->resampler, slice, r->small);
        return;
    }
    const unsigned char *in = slice;
    unsigned char *out = r->small, *a = r->plane[0], *b = r->plane[1];
    for (size_t k = 0; k < c; k++) {
        for (size_t i = 0; i < n * n; i++) memcpy(a + i * e, in + (i * c + k) * e, e);
        ct_resampler_run(r->resampler, a, b);
        for (size_t i = 0; i < m * m; i++) memcpy(out + (i * c + k) * e, b + i * e, e);
    }
}

/* --irradiance: the relative slice times each channel's flat-surface
 * irradiance under water -- at depth z, where water or a sky is given,
 * times the downwelling light's fall with depth (the sun's and the sky's,
 * ct_light_level: the table's mean is then the irradiance a flat surface
 * would let reach z). */
static void to_irradiance(struct run *r, double z, const void *slice, size_t count)
{
    size_t c = r->channels;
    double scale[CT_MAX_CHANNELS];
    for (size_t k = 0; k < c; k++) scale[k] = r->scale[k] * (r->fades ? ct_light_level(&r->below[k], z) : 1);
    if (r->job->precision == CT_DOUBLE)
        for (size_t i = 0; i < count; i++) ((double *)r->scaled)[i] = ((const double *)slice)[i] * scale[i % c];
    else
        for (size_t i = 0; i < count; i++)
            ((float *)r->scaled)[i] = (float)(((const float *)slice)[i] * scale[i % c]);
}

/* A slice of the outputs to every writer that takes its frame and, if it
 * was built here, to hooks->slice; then progress and cancel. 1 stops. */
static int deliver(struct run *r, size_t depth, const void *slice, int built)
{
    if (r->encoder) r->sink_status = ct_encoder_submit(r->encoder, r->active, r->frame, depth, slice, r->write_seconds);
    for (size_t o = 0; !r->encoder && o < r->job->output_count && r->sink_status == CT_OK; o++) {
        if (!r->active[o]) continue;
        double t0 = ct_wall_seconds();
        r->sink_status = ct_writer_slice(r->writers[o], r->frame, depth, slice);
        r->write_seconds[o] += ct_wall_seconds() - t0;
    }
    if (r->sink_status == CT_OK && built && r->hooks && r->hooks->slice &&
        r->hooks->slice(r->hooks->user, r->frame, depth, slice))
        r->sink_status = ct_fail(CT_EIO, "frame %zu, depth %zu: the slice hook failed", r->frame + 1, depth);
    if (r->sink_status != CT_OK) {
        snprintf(r->sink_message, sizeof r->sink_message, "%s", ct_last_error());
        return 1;
    }
    r->done++;
    if (r->hooks && r->hooks->progress) r->hooks->progress(r->hooks->user, r->done, r->total);
    if (r->hooks && r->hooks->cancel && r->hooks->cancel(r->hooks->user)) {
        if (r->job->animated)
            r->sink_status = ct_fail(CT_ECANCELED, "interrupted in frame %zu of %zu; the frames completed before "
                                     "it are kept (.vdb, .exr, .png; a resumed build continues from them)",
                                     r->frame + 1, r->job->frame_count);
        else
            r->sink_status = ct_fail(CT_ECANCELED, "interrupted after %zu of %zu slices; nothing written",
                                     r->done, r->total);
        snprintf(r->sink_message, sizeof r->sink_message, "%s", ct_last_error());
        return 1;
    }
    return 0;
}

/* The frame's depths before `depth` that the writers take but another job
 * builds, from hooks->fetch, so that the writers get every depth in order.
 * 1 stops (sink_status says why). */
static int catch_up(struct run *r, size_t depth)
{
    for (; r->writes && r->next_depth < depth; r->next_depth++) {
        if (r->hooks->fetch(r->hooks->user, r->frame, r->next_depth, r->fetched)) {
            r->sink_status = ct_fail(CT_EIO, "frame %zu, depth %zu: the fetch hook failed", r->frame + 1, r->next_depth);
            snprintf(r->sink_message, sizeof r->sink_message, "%s", ct_last_error());
            return 1;
        }
        if (deliver(r, r->next_depth, r->fetched, 0)) return 1;
    }
    if (r->next_depth == depth) r->next_depth++;  /* the slice built here comes next */
    return 0;
}

/* A slice from the depth stack as the outputs take it (resampled, in
 * absolute units): in the run's buffers, or the slice itself. */
static const void *as_written(struct run *r, double z, const void *slice)
{
    if (r->resampler) {
        resample(r, slice);
        slice = r->small;
    }
    if (r->scaled) {
        size_t m = r->job->out_size ? r->job->out_size : r->job->surface.n;
        to_irradiance(r, z, slice, m * m * r->channels);
        slice = r->scaled;
    }
    return slice;
}

/* The depth stack's callback: the slice as the outputs take it. */
static int sink(void *user, size_t index, double z, const void *slice)
{
    struct run *r = user;
    slice = as_written(r, z, slice);
    size_t depth = r->first + index * r->step;
    return catch_up(r, depth) || deliver(r, depth, slice, 1);
}

/* ------------------------------------------- one exposure for a sequence */

static void note(struct run *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* An animation's PNG textures share one exposure, so that they do not
 * flicker: at each depth the white of frame 1 (its P-th percentile), the
 * same whichever frames a run builds (--frame-range, --resume, ranks), at
 * the price of building frame 1 once more. */
struct exposure {
    struct run *r;
    ct_table_info info;  /* of the slices as written */
    double *white;       /* per depth */
    float *sorted;       /* scratch */
};

static int exposure_sink(void *user, size_t index, double z, const void *slice)
{
    struct exposure *x = user;
    x->white[index] = ct_png_white(&x->info, as_written(x->r, z, slice), x->sorted);
    const ct_job_hooks *h = x->r->hooks;
    return h && h->cancel && h->cancel(h->user);
}

int ct_job_png_exposure_pass(const ct_job *j)
{
    if (!j->animated || j->options.png_white) return 0;
    for (size_t o = 0; o < j->output_count; o++)
        if (ct_path_has_extension(j->outputs[o], ".png")) return 1;
    return 0;
}

/* *white: the depths' whites when the job's PNG outputs need them made
 * here, else NULL (a still, no PNG, or the job's own png_white). */
static ct_status sequence_exposure(struct run *r, const ct_table_info *info, double **white)
{
    const ct_job *j = r->job;
    *white = NULL;
    if (!ct_job_png_exposure_pass(j)) return CT_OK;
    struct exposure x = {.r = r, .info = *info};
    x.white = malloc(j->depth_count * sizeof *x.white);
    x.sorted = malloc(info->out_n * info->out_n * r->channels * sizeof *x.sorted);
    ct_status st = x.white && x.sorted ? CT_OK : ct_fail(CT_ENOMEM, "PNG exposure: out of memory");
    /* the propagators hold frame 1's heights (prepare); its time is not
     * the slices' (the summary's ms/slice counts the slices written) */
    double seconds = 0;
    if (st == CT_OK)
        st = ct_stack_run_timed((const ct_propagator *const *)r->props, r->channels, j->depths, j->depth_count,
                                j->threads, exposure_sink, &x, &seconds);
    if (st == CT_ECANCELED)
        st = ct_fail(CT_ECANCELED, "interrupted while taking the PNG exposure from frame 1; nothing written");
    free(x.sorted);
    if (st != CT_OK) {
        free(x.white);
        return st;
    }
    note(r, "PNG: one exposure for all %zu frames: white at each depth is frame 1's percentile %g there "
         "(options.png_white fixes it)", j->frame_count, ct_png_percentile(&j->options));
    *white = x.white;
    return CT_OK;
}

/* ------------------------------------------- a statistics output's first pass */

/* Every frame's slices once, to the writers that ask for them before the
 * slices proper (an animation's statistics: each sample's time mean
 * before its series), at the price of building the frames twice. */
struct prepass {
    struct run *r;
    size_t frame;
};

static int prepass_sink(void *user, size_t index, double z, const void *slice)
{
    struct prepass *p = user;
    struct run *r = p->r;
    slice = as_written(r, z, slice);
    for (size_t o = 0; o < r->job->output_count && r->sink_status == CT_OK; o++)
        if (ct_writer_wants_prepass(r->writers[o])) r->sink_status = ct_writer_prepass(r->writers[o], p->frame, index, slice);
    if (r->sink_status != CT_OK) {
        snprintf(r->sink_message, sizeof r->sink_message, "%s", ct_last_error());
        return 1;
    }
    const ct_job_hooks *h = r->hooks;
    return h && h->cancel && h->cancel(h->user);
}

static ct_status stats_prepass(struct run *r, size_t *heights_frame)
{
    const ct_job *j = r->job;
    int wanted = 0;
    for (size_t o = 0; o < j->output_count; o++) wanted |= ct_writer_wants_prepass(r->writers[o]);
    if (!wanted) return CT_OK;
    note(r, "statistics: each frame built twice (each sample's time mean first, for the shares above it and the "
         "flashes)");
    struct prepass p = {.r = r};
    for (p.frame = 0; p.frame < j->frame_count; p.frame++) {
        if (*heights_frame != p.frame) {
            CT_TRY(ct_surface_heights(r->surface, j->times[p.frame], r->h));
            for (size_t c = 0; c < r->channels; c++) CT_TRY(ct_propagator_set_heights(r->props[c], r->h));
            *heights_frame = p.frame;
        }
        double seconds = 0;
        ct_status st = ct_stack_run_timed((const ct_propagator *const *)r->props, r->channels, j->depths,
                                          j->depth_count, j->threads, prepass_sink, &p, &seconds);
        if (st != CT_OK && r->sink_status != CT_OK) CT_FAIL(r->sink_status, "%s", r->sink_message);
        if (st == CT_ECANCELED) CT_FAIL(CT_ECANCELED, "interrupted in the statistics' first pass; nothing written");
        CT_TRY(st);
        r->res->compute_seconds += seconds;
    }
    return CT_OK;
}

static void note(struct run *r, const char *fmt, ...)
{
    char msg[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (r->hooks && r->hooks->note) r->hooks->note(r->hooks->user, msg);
}

/* The depths of frame f a job builds: first, first + step, ... (count of
 * them): those of its slice range and step (every depth without one). */
struct depths_here { size_t first, count, step; };

static struct depths_here frame_depths(const ct_job *j, size_t f)
{
    size_t dc = j->depth_count, step = j->slice_step > 1 ? j->slice_step : 1;
    size_t b = j->slice_begin, e = j->slice_end ? j->slice_end : j->frame_count * dc;
    size_t lo = f * dc, hi = lo + dc < e ? lo + dc : e;
    size_t at = lo > b ? b + (lo - b + step - 1) / step * step : b;  /* the first of the range's slices >= lo */
    struct depths_here h = {0, 0, step};
    if (at < hi) h.first = at - lo, h.count = (hi - at + step - 1) / step;
    return h;
}

/* What frame f asks of this job: the outputs that still need it (marked
 * active), the depths it builds here (*here, count 0 if none), and
 * whether there is anything to do. Without a slice range a job builds the
 * frames its outputs need (or, without outputs, those of its frame range);
 * with one, the range's slices, and the writers take the rest of their
 * frames from hooks->fetch. */
static int plan_frame(struct run *r, size_t f, struct depths_here *here)
{
    const ct_job *j = r->job;
    int writes = 0, builds;
    for (size_t o = 0; o < j->output_count; o++) writes |= r->active[o] = !ct_writer_has_frame(r->writers[o], f);
    if (j->slice_end) builds = 1;
    else if (j->output_count) builds = writes;
    else {
        size_t begin, end;
        ct_frame_span(j->frame_begin, j->frame_end, j->frame_count, &begin, &end);
        builds = f >= begin && f < end;
    }
    *here = frame_depths(j, f);
    if (!builds) here->count = 0;
    return writes || here->count > 0;
}

static int writes_frame(const struct run *r)
{
    for (size_t o = 0; o < r->job->output_count; o++)
        if (r->active[o]) return 1;
    return 0;
}

/* Opens the writers (resuming: each reads its PATH.frames) and counts the
 * slices left to build. */
static ct_status open_writers(struct run *r, const ct_table_info *info)
{
    const ct_job *j = r->job;
    for (size_t o = 0; o < j->output_count; o++)
        CT_TRY(ct_writer_open(j->outputs[o], info, j->resume, &r->writers[o]));
    size_t begin, end, written = 0;
    ct_frame_span(j->frame_begin, j->frame_end, j->frame_count, &begin, &end);
    for (size_t f = 0; f < j->frame_count; f++) {
        struct depths_here here;
        if (!plan_frame(r, f, &here)) continue;
        int writes = writes_frame(r);
        r->res->frames_built += here.count > 0 || writes;
        r->res->slices_built += here.count;
        r->total += writes ? j->depth_count : here.count;
        written += writes && f >= begin && f < end;
    }
    r->res->frames_kept = j->output_count ? end - begin - written : 0;
    size_t needed = written;
    if (!j->resume) return CT_OK;
    note(r, "resume: %zu of %zu frames complete at every output (sizes and CRC-32s checked); building %zu",
         r->res->frames_kept, end - begin, needed);
    for (size_t o = 0; o < j->output_count; o++)
        if (ct_writer_resume_note(r->writers[o])) note(r, "resume: %s", ct_writer_resume_note(r->writers[o]));
    return CT_OK;
}

/* Frame r->frame: the depths `here` built here and, if the writers take
 * the frame, the rest fetched, every depth in order. */
static ct_status build_frame(struct run *r, struct depths_here here, size_t *heights_frame)
{
    const ct_job *j = r->job;
    r->writes = writes_frame(r);
    r->first = here.first, r->step = here.step, r->next_depth = 0;
    for (size_t o = 0; o < j->output_count; o++)
        if (!r->active[o]) CT_TRY(ct_writer_skip_frame(r->writers[o], r->frame));
    if (here.count && *heights_frame != r->frame) {
        CT_TRY(ct_surface_heights(r->surface, j->times[r->frame], r->h));
        for (size_t c = 0; c < r->channels; c++) CT_TRY(ct_propagator_set_heights(r->props[c], r->h));
        *heights_frame = r->frame;
    }
    if (j->surface_out && j->animated && here.count && here.first == 0)  /* whoever builds the frame's first depth */
        CT_TRY(ct_surface_write(j->surface_out, r->h, j->surface.n, j->surface.tile, j->times[r->frame], r->frame + 1));
    for (size_t k = 0; k < here.count; k++) r->z_here[k] = j->depths[here.first + k * here.step];
    double t0 = ct_wall_seconds();
    ct_status st = here.count ? ct_stack_run_timed((const ct_propagator *const *)r->props, r->channels, r->z_here,
                                                   here.count, j->threads, sink, r, &r->res->slice_seconds)
                              : CT_OK;
    if (st == CT_OK && catch_up(r, j->depth_count)) st = r->sink_status;
    if (st == CT_OK && r->encoder) st = ct_encoder_flush(r->encoder, r->write_seconds);  /* the frame complete */
    r->res->compute_seconds += ct_wall_seconds() - t0;
    if (st != CT_OK && r->sink_status != CT_OK) CT_FAIL(r->sink_status, "%s", r->sink_message);
    return st;
}

/* Where the writing time went: the total and the slowest output. */
static void report_writing(struct run *r)
{
    for (size_t o = 0; o < r->job->output_count; o++) {
        r->res->write_seconds += r->write_seconds[o];
        if (r->write_seconds[o] > r->res->slowest_output_seconds) {
            r->res->slowest_output = o;
            r->res->slowest_output_seconds = r->write_seconds[o];
        }
    }
}

/* Outputs that encode their slices apart get threads for it: as many as
 * the depth stack's, so --threads K keeps to about K busy cores. */
static ct_status start_encoder(struct run *r, const ct_table_info *info)
{
    int any = 0;
    for (size_t o = 0; o < r->job->output_count; o++) any |= ct_writer_can_encode(r->writers[o]);
    if (!any) return CT_OK;
    int threads = r->job->threads > 0 ? r->job->threads : 1;
    return ct_encoder_create(threads, 2 * (size_t)threads, ct_info_slice_bytes(info), r->writers,
                             r->job->output_count, &r->encoder);
}

/* The buffers between the depth stack and the writers (as_written). */
static ct_status prepare_delivery(struct run *r, const ct_table_info *info)
{
    const ct_job *j = r->job;
    if (info->out_n != j->surface.n) {
        CT_TRY(ct_resampler_create(j->surface.n, info->out_n, j->out_filter, j->precision, &r->resampler));
        size_t nn = j->surface.n * j->surface.n;
        if (!(r->small = malloc(r->channels * info->out_n * info->out_n * sizeof(double)))) CT_FAIL(CT_ENOMEM, "slice: out of memory");
        if (r->channels > 1 && (!(r->plane[0] = malloc(nn * sizeof(double))) || !(r->plane[1] = malloc(nn * sizeof(double)))))
            CT_FAIL(CT_ENOMEM, "slice: out of memory");
    }
    if (j->irradiance > 0) {
        double sin_e = cos(ct_sun_zenith_deg(&j->sun) * (CT_PI / 180.0));
        r->fades = j->water.scattering > 0 || j->water.absorption > 0 || j->sky.kind != CT_SKY_NONE;
        for (size_t c = 0; c < r->channels; c++) {
            r->scale[c] = j->irradiance * sin_e * ct_fresnel_transmittance(sin_e, channel_ior(j, c));
            ct_optics o = channel_optics(j, c, 1);
            ct_refraction light;
            ct_refraction_init(&light, &j->sun, o.ior, 0);
            r->below[c] = ct_light_below_of(&o, &light);
        }
        if (!(r->scaled = malloc(ct_info_slice_bytes(info)))) CT_FAIL(CT_ENOMEM, "slice: out of memory");
    }
    if (j->slice_end && j->output_count && !(r->fetched = malloc(ct_info_slice_bytes(info))))
        CT_FAIL(CT_ENOMEM, "slice: out of memory");
    if (!(r->z_here = malloc(j->depth_count * sizeof *r->z_here))) CT_FAIL(CT_ENOMEM, "slice: out of memory");
    return CT_OK;
}

/* Each output's finish on a thread of its own: what a writer keeps to the
 * end (a .vdb's tree through Blosc, a .df3's quantized volume, a PNG
 * contact sheet) ran one after another on one core while the other
 * waited: ~0.2 s of a 64-depth 512^2 build of all five formats. Only when
 * every output finished are the files renamed into place, so one that
 * fails at the end leaves no other behind; the first failure in output
 * order is the run's. */
struct finishing {
    struct run *run;
    ct_status *status;        /* per output */
    char (*message)[512];     /* per output: the failure's message */
};

static void finish_range(void *ctx, size_t begin, size_t end)
{
    struct finishing *f = ctx;
    for (size_t o = begin; o < end; o++) {
        double t0 = ct_wall_seconds();
        f->status[o] = ct_writer_finish_files(f->run->writers[o]);
        f->run->write_seconds[o] += ct_wall_seconds() - t0;
        if (f->status[o] != CT_OK) snprintf(f->message[o], sizeof f->message[o], "%s", ct_last_error());
    }
}

static ct_status finish_writers(struct run *r)
{
    size_t count = r->job->output_count;
    struct finishing f = {r, calloc(count ? count : 1, sizeof *f.status), calloc(count ? count : 1, sizeof *f.message)};
    ct_status st = f.status && f.message ? CT_OK : ct_fail(CT_ENOMEM, "out of memory");
    /* side by side, on no more threads than the job's (--threads K: about K busy cores) */
    int threads = r->job->threads > 0 ? r->job->threads : 1;
    if (st == CT_OK) ct_parallel_for((size_t)threads < count ? threads : (int)count, count, finish_range, &f);
    for (size_t o = 0; o < count && st == CT_OK; o++)
        if (f.status[o] != CT_OK) st = ct_fail(f.status[o], "%s", f.message[o]);
    free(f.status);
    free(f.message);
    for (size_t o = 0; o < count && st == CT_OK; o++) st = ct_writer_commit(r->writers[o]);
    return st;
}

static ct_status run_frames(struct run *r, const ct_table_info *info)
{
    const ct_job *j = r->job;
    CT_TRY(open_writers(r, info));
    CT_TRY(start_encoder(r, info));
    size_t heights_frame = 0;  /* prepare() set frame 0's heights */
    CT_TRY(stats_prepass(r, &heights_frame));
    for (r->frame = 0; r->frame < j->frame_count; r->frame++) {
        struct depths_here here;
        if (plan_frame(r, r->frame, &here)) {
            CT_TRY(build_frame(r, here, &heights_frame));
            continue;
        }
        for (size_t o = 0; o < j->output_count; o++) CT_TRY(ct_writer_skip_frame(r->writers[o], r->frame));
    }
    CT_TRY(finish_writers(r));
    report_writing(r);
    if (j->surface_out && !j->animated && frame_depths(j, 0).count && frame_depths(j, 0).first == 0)
        /* frame 0's heights, still in r->h, by whoever builds its first depth */
        CT_TRY(ct_surface_write(j->surface_out, r->h, j->surface.n, j->surface.tile, j->times[0], 0));
    return CT_OK;
}

/* Whether an output is a .vdb (it holds the whole volume, and needs the
 * OpenVDB module). */
static int writes_vdb(const ct_job *job)
{
    int vdb = 0;
    struct ct_size_in size = ct_job_size_in(job);
    for (size_t o = 0; o < job->output_count; o++) {
        struct ct_size_out out;
        vdb |= ct_format_size(job->outputs[o], &size, &out) && out.loads_vdb;
    }
    return vdb;
}

static ct_status check_memory(const ct_job *job)
{
    size_t need = ct_job_memory(job);
    int vdb = writes_vdb(job);
    if (job->max_memory && need > job->max_memory)
        CT_FAIL_FIELD(CT_ELIMIT, CT_FIELD_MAX_MEMORY, "this build needs about %.2f GiB (N = %zu, %zu depths, %d threads), "
                      "over max_memory %.2f GiB: lower N, out_size or the threads%s, or raise max_memory",
                (double)need / 1073741824.0, job->surface.n, job->depth_count, job->threads,
                (double)job->max_memory / 1073741824.0,
                vdb ? " or the depth count (a .vdb output holds the whole volume)" : "");
    return CT_OK;
}

/* A section read from full slices: each depth's slice from the depth
 * stack (on the job's threads, the same slices a build makes), its line
 * kept on the calling thread. */
struct line_pick {
    struct run *r;
    int axis;
    double position;
    unsigned char *data;
    size_t line_bytes;
};

static int pick_line(void *user, size_t index, double z, const void *slice)
{
    (void)z;
    struct line_pick *lp = user;
    const ct_job_hooks *h = lp->r->hooks;
    ct_section_line_of_slice(lp->r->props[0], lp->axis, lp->position, slice, lp->data + index * lp->line_bytes);
    lp->r->done = index + 1;
    if (h && h->progress) h->progress(h->user, lp->r->done, lp->r->job->depth_count);
    return h && h->cancel && h->cancel(h->user);
}

static ct_status lines_from_slices(struct run *r, int axis, double position, unsigned char *data, size_t line_bytes)
{
    const ct_job *j = r->job;
    struct line_pick lp = {r, axis, position, data, line_bytes};
    wisdom_close(&r->wisdom);
    double t0 = ct_wall_seconds(), busy = 0;
    ct_status st = ct_stack_run_timed((const ct_propagator *const *)r->props, 1, j->depths, j->depth_count, j->threads,
                                      pick_line, &lp, &busy);
    r->res->compute_seconds = ct_wall_seconds() - t0;
    r->res->slice_seconds = busy;
    return st;
}

/* Sections that make their own lines (summed from the twisted spectrum,
 * or beams from the rows they need): one per worker, each taking
 * every workers-th depth. Worker 0 runs on the calling thread: it reports
 * the progress and polls the cancel hook; a failure stops every worker. */
struct section_pass {
    struct run *r;
    ct_section **sections;
    size_t workers;
    unsigned char *data;
    size_t line_bytes;
    pthread_mutex_t lock;
    size_t done;
    int stop;
    double busy;  /* the workers' time, summed */
    ct_status failed;
    char message[512];
};

/* After a depth of worker w: whether it goes on. */
static int section_step(struct section_pass *sp, size_t w, ct_status st)
{
    const ct_job_hooks *h = sp->r->hooks;
    pthread_mutex_lock(&sp->lock);
    sp->done += st == CT_OK;
    if (st != CT_OK && sp->failed == CT_OK) {
        sp->failed = st;
        snprintf(sp->message, sizeof sp->message, "%s", ct_last_error());
    }
    sp->stop |= st != CT_OK;
    size_t done = sp->done;
    int stop = sp->stop;
    pthread_mutex_unlock(&sp->lock);
    if (w != 0 || stop) return !stop;
    if (h && h->progress) h->progress(h->user, done, sp->r->job->depth_count);
    if (!(h && h->cancel && h->cancel(h->user))) return 1;
    pthread_mutex_lock(&sp->lock);
    sp->stop = 1;
    if (sp->failed == CT_OK) sp->failed = CT_ECANCELED;
    pthread_mutex_unlock(&sp->lock);
    return 0;
}

/* Worker w's depths: w, w + workers, ... */
static void section_depths(struct section_pass *sp, size_t w)
{
    const ct_job *j = sp->r->job;
    for (size_t d = w; d < j->depth_count; d += sp->workers)
        if (!section_step(sp, w, ct_section_intensity(sp->sections[w], j->depths[d], sp->data + d * sp->line_bytes)))
            return;
}

static void section_worker(void *ctx, size_t w0, size_t w1)
{
    struct section_pass *sp = ctx;
    double t0 = ct_wall_seconds();
    for (size_t w = w0; w < w1; w++) section_depths(sp, w);
    pthread_mutex_lock(&sp->lock);
    sp->busy += ct_wall_seconds() - t0;
    pthread_mutex_unlock(&sp->lock);
}

/* A summed line costs a 1D transform a depth: one worker (another would
 * twist the spectrum once more for little); beams, one per thread. */
static ct_status lines_of_sections(struct run *r, int axis, double position, unsigned char *data, size_t line_bytes)
{
    const ct_job *j = r->job;
    size_t threads = j->threads > 1 ? (size_t)j->threads : 1;
    struct section_pass sp = {.r = r, .data = data, .line_bytes = line_bytes};
    sp.workers = ct_section_summed(r->props[0]) ? 1 : threads < j->depth_count ? threads : j->depth_count;
    sp.sections = calloc(sp.workers, sizeof *sp.sections);
    ct_status st = sp.sections ? CT_OK : ct_fail(CT_ENOMEM, "slice: out of memory");
    for (size_t w = 0; w < sp.workers && st == CT_OK; w++)  /* here: a summed section plans its transform */
        st = ct_section_create(r->props[0], axis, position, &sp.sections[w]);
    wisdom_close(&r->wisdom);  /* after the line's plan */
    if (st == CT_OK && pthread_mutex_init(&sp.lock, NULL) != 0) st = ct_fail(CT_ETHREAD, "slice: no mutex");
    if (st == CT_OK) {
        double t0 = ct_wall_seconds();
        ct_parallel_for((int)sp.workers, sp.workers, section_worker, &sp);
        r->res->compute_seconds = ct_wall_seconds() - t0;
        r->res->slice_seconds = sp.busy;
        pthread_mutex_destroy(&sp.lock);
        r->done = sp.done;
        st = sp.failed == CT_OK ? CT_OK : sp.failed == CT_ECANCELED ? CT_ECANCELED : ct_fail(sp.failed, "%s", sp.message);
    }
    for (size_t w = 0; sp.sections && w < sp.workers; w++) ct_section_destroy(sp.sections[w]);
    free(sp.sections);
    return st;
}

/* The slice: every depth of one line into a depths x N array, then the
 * files (small: written whole at the end). */
static ct_status run_line(struct run *r, int axis, double position, ct_table_info *info)
{
    const ct_job *j = r->job;
    size_t n = j->surface.n, line_bytes = n * (j->precision == CT_DOUBLE ? sizeof(double) : sizeof(float));
    unsigned char *data = ct_alloc_big(j->depth_count * line_bytes);
    if (!data) return ct_fail(CT_ENOMEM, "slice: out of memory");
    int own = ct_section_summed(r->props[0]) || ct_section_from_rows(r->props[0]);
    ct_status st = own ? lines_of_sections(r, axis, position, data, line_bytes)
                       : lines_from_slices(r, axis, position, data, line_bytes);
    if (st == CT_ECANCELED)
        st = ct_fail(CT_ECANCELED, "interrupted after %zu of %zu depths; nothing written", r->done, j->depth_count);
    for (size_t o = 0; o < j->output_count && st == CT_OK; o++) st = ct_section_write(j->outputs[o], info, data);
    ct_free_big(data);
    return st;
}

ct_status ct_section_run(const ct_job *job, int axis, double position, const ct_job_hooks *hooks, ct_job_result *result)
{
    ct_job_result local;
    struct run r = {.job = job, .hooks = hooks, .res = result ? result : &local, .line = 1};
    memset(r.res, 0, sizeof *r.res);
    if (axis != 'x' && axis != 'y') CT_FAIL(CT_EINVAL, "section axis '%c': accepted 'x' or 'y'", axis);
    if (!isfinite(position)) CT_FAIL(CT_EINVAL, "section position %g m: must be finite", position);
    if (job->frame_count != 1) CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_FRAMES, "a section is one frame (frame_count 1)");
    if (job->out_size) CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_OUT_SIZE, "out_size is for tables, not sections");
    if (channel_count(job) > 1) CT_FAIL(CT_EINVAL, "a section is mono: colour channels are for tables");
    if (job->irradiance > 0)  /* its lines are written as built, relative to a flat surface */
        CT_FAIL(CT_EINVAL, "irradiance is for tables: a section is relative to a flat surface (mean 1)");
    for (size_t o = 0; o < job->output_count; o++)
        if (!ct_section_format_supported(job->outputs[o]))
            CT_FAIL(CT_EINVAL, "%s: unknown slice format (accepted: .npy, .exr, .png)", job->outputs[o]);
    if (job->output_count < 1) CT_FAIL(CT_EINVAL, "no output files given");
    CT_TRY(check_inputs(job));
    CT_TRY(check_memory(job));
    ct_status st = prepare(&r);
    if (st == CT_OK) {
        ct_table_info info = ct_job_table_info(job, r.res);
        info.section_axis = axis;
        info.section_position = position;
        if (ct_propagator_kind_geometric(job->propagator)) info.shadowed = r.shadowed;
        st = run_line(&r, axis, position, &info);
    }
    end_setup(&r);
    return st;
}

ct_status ct_job_check_only(const ct_job *job)
{
    CT_TRY(check_inputs(job));
    return check_outputs(job);
}

ct_status ct_job_prepare_only(const ct_job *job, const ct_job_hooks *hooks, ct_job_result *result)
{
    struct run r = {.job = job, .hooks = hooks, .res = result, .planning = 1};
    memset(result, 0, sizeof *result);
    CT_TRY(check_inputs(job));
    CT_TRY(check_outputs(job));  /* a plan may have no outputs */
    CT_TRY(check_memory(job));   /* the set-up allocates at full N */
    ct_status st = prepare(&r);
    end_setup(&r);
    return st;
}

ct_status ct_job_run(const ct_job *job, const ct_job_hooks *hooks, ct_job_result *result)
{
    ct_job_result local;
    struct run r = {.job = job, .hooks = hooks, .res = result ? result : &local};
    memset(r.res, 0, sizeof *r.res);
    CT_TRY(check_job(job, hooks));
    CT_TRY(check_memory(job));  /* before any large allocation */
    if (writes_vdb(job)) ct_vdb_preload();  /* on the other core, during the set-up */
    r.writers = calloc(job->output_count, sizeof *r.writers);
    r.active = calloc(job->output_count, 1);
    r.write_seconds = calloc(job->output_count, sizeof *r.write_seconds);
    ct_status st = r.writers && r.active && r.write_seconds ? prepare(&r) : ct_fail(CT_ENOMEM, "writers: out of memory");
    ct_table_info info;  /* outlives the writers, which borrow it */
    double *white = NULL;
    if (st == CT_OK) {
        info = ct_job_table_info(job, r.res);
        if (ct_propagator_kind_geometric(job->propagator)) info.shadowed = r.shadowed;
        st = prepare_delivery(&r, &info);
    }
    if (st == CT_OK) st = sequence_exposure(&r, &info, &white);
    if (st == CT_OK) {
        if (white) info.options.png_white = white;
        ct_table_id(&info, info.job_id);
        snprintf(r.res->job_id, sizeof r.res->job_id, "%s", info.job_id);
        st = run_frames(&r, &info);
    }
    ct_encoder_destroy(r.encoder);  /* first: its threads use the writers */
    for (size_t o = 0; r.writers && o < job->output_count; o++) ct_writer_destroy(r.writers[o]);
    free(r.writers);
    free(r.active);
    free(r.write_seconds);
    ct_resampler_destroy(r.resampler);
    free(r.small);
    free(r.plane[0]), free(r.plane[1]);
    free(r.scaled);
    free(r.fetched);
    free(r.z_here);
    free(white);
    end_setup(&r);
    return st;
}
