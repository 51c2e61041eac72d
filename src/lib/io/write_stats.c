/*
 * write_stats.c -- the table's statistics instead of the table (a build's
 * --stats FILE.json, or -o FILE.json): what caustab focus --json gives of
 * the table (ct_focus_write_json), made from the slices as they come, so
 * that a table too large to keep (4096^2 runs to gigabytes) is measured
 * all the same. Per depth and channel the slice statistics, an
 * animation's frames pooled; for an animation also the statistics over
 * time at each sample: the shares above each sample's own time mean and
 * the flashes need that mean before the series, so the build takes every
 * frame's slices once first (prepass: the means), then counts against
 * them (a sum, a sum of squares, the first and the last plane a sample,
 * depth and channel, 32 bytes, held to the end). Through a disk collector
 * first with options.stats_aperture.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/files.h"
#include "io/writer.h"
#include "io/stats.h"
#include "core/base.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct stats {
    const ct_table_info *info;
    const char *path;
    ct_fileset *files;
    size_t per, channels, frames_seen;
    struct ct_collector collector;
    struct ct_spatial *spatial;  /* [depth][channel] */
    double *sum, *sq;            /* [depth][channel][sample]: animations; sum
                                    from the first pass */
    double *first, *prev;        /* the first and the latest plane of each */
    struct ct_temporal *in_time; /* [depth][channel]: against the time mean */
    size_t frames;               /* of the first pass */
    int cyclic;                  /* the frames span the loop */
    double *plane;
};

static void stats_destroy(void *state)
{
    struct stats *s = state;
    if (!s) return;
    ct_collector_free(&s->collector);
    free(s->spatial), free(s->sum), free(s->sq), free(s->plane);
    free(s->first), free(s->prev), free(s->in_time);
    free(s);
}

static int timed(const ct_table_info *in) { return in->animated && in->frame_count > 1; }

static ct_status stats_open(const char *path, const ct_table_info *info, ct_fileset *files, void **state)
{
    if (info->section_axis) CT_FAIL(CT_EINVAL, "%s: statistics are of tables (caustab focus reads a slice's)", path);
    struct stats *s = calloc(1, sizeof *s);
    if (!s) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    s->info = info, s->path = path, s->files = files;
    s->per = info->out_n * info->out_n, s->channels = ct_info_channels(info);
    size_t cells = info->depth_count * s->channels;
    ct_status st = CT_OK;
    double aperture = info->options.stats_aperture;
    if (aperture > 0 && aperture < info->dx)
        st = ct_fail(CT_EINVAL, "%s: aperture %g m is smaller than a pixel (dx %g m): accepted >= dx", path, aperture,
                     info->dx);
    if (st == CT_OK && aperture > 0) st = ct_collector_make(&s->collector, info->out_n, aperture / 2 / info->dx);
    if (st == CT_OK && (!(s->spatial = malloc(cells * sizeof *s->spatial)) || !(s->plane = malloc(s->per * sizeof *s->plane))))
        st = ct_fail(CT_ENOMEM, "%s: out of memory", path);
    size_t many = cells * s->per;
    if (st == CT_OK && timed(info) &&
        (!(s->sum = calloc(many, sizeof *s->sum)) || !(s->sq = calloc(many, sizeof *s->sq)) ||
         !(s->first = calloc(many, sizeof *s->first)) || !(s->prev = calloc(many, sizeof *s->prev)) ||
         !(s->in_time = calloc(cells, sizeof *s->in_time))))
        st = ct_fail(CT_ENOMEM, "%s: out of memory for the time statistics (%zu depths x %zu channels x %zu^2 samples, "
                     "32 bytes each)", path, info->depth_count, s->channels, info->out_n);
    if (st == CT_OK && timed(info)) {
        double loop = info->surface ? info->surface->loop : 0, interval = info->times[1] - info->times[0];
        s->cyclic = ct_frames_span_loop(loop, interval, info->frame_count);
    }
    for (size_t k = 0; st == CT_OK && k < cells; k++) ct_spatial_init(&s->spatial[k]);
    if (st != CT_OK) {
        stats_destroy(s);
        return st;
    }
    return *state = s, CT_OK;
}

static int stats_prepasses(const void *state) { return ((const struct stats *)state)->sum != NULL; }

/* Channel c of a slice, collected, into s->plane. */
static void plane_of(struct stats *s, const void *slice, size_t c)
{
    for (size_t i = 0; i < s->per; i++) s->plane[i] = ct_slice_value(s->info, slice, i * s->channels + c);
    ct_collector_apply(&s->collector, s->plane);
}

/* The first pass: each sample's sum over the frames. */
static ct_status stats_prepass(void *state, size_t frame, size_t depth, const void *slice)
{
    struct stats *s = state;
    for (size_t c = 0; c < s->channels; c++) {
        plane_of(s, slice, c);
        double *sum = s->sum + (depth * s->channels + c) * s->per;
        for (size_t i = 0; i < s->per; i++) sum[i] += s->plane[i];
    }
    if (depth == 0 && frame + 1 > s->frames) s->frames = frame + 1;
    return CT_OK;
}

static ct_status stats_slice(void *state, size_t frame, size_t depth, const void *slice)
{
    struct stats *s = state;
    for (size_t c = 0; c < s->channels; c++) {
        size_t k = depth * s->channels + c;
        plane_of(s, slice, c);
        ct_spatial_add(&s->spatial[k], s->plane, s->per);
        if (!s->sum) continue;
        size_t at = k * s->per;
        double *sq = s->sq + at;
        for (size_t i = 0; i < s->per; i++) sq[i] += s->plane[i] * s->plane[i];
        ct_time_add(&s->in_time[k], s->sum + at, s->plane, s->prev + at, s->first + at, s->per, frame, s->frames,
                    s->cyclic);
    }
    if (depth == 0) s->frames_seen++;
    return CT_OK;
}

/* The statistics into f (its arrays malloc'd). */
static ct_status gather(const struct stats *s, ct_focus *f)
{
    const ct_table_info *in = s->info;
    *f = (ct_focus){.count = in->depth_count, .channels = s->channels, .frames = s->frames_seen,
                    .aperture = in->options.stats_aperture, .depths_known = 1};
    CT_TRY(ct_focus_alloc(f, f->frames > 1));
    if (f->frames > 1) f->frame_interval = in->times[1] - in->times[0], f->cyclic = s->cyclic;
    for (size_t d = 0; d < f->count; d++) f->depth[d] = in->depths[d];
    for (size_t k = 0; k < f->count * f->channels; k++) {
        ct_spatial_store(&s->spatial[k], f, k);
        if (f->frames < 2) continue;
        ct_time_store(&s->in_time[k], s->sum + k * s->per, s->sq + k * s->per, s->per, f, k);
    }
    ct_focus_find(f);
    return CT_OK;
}

static ct_status stats_finish(void *state)
{
    struct stats *s = state;
    ct_focus f;
    CT_TRY(gather(s, &f));
    char *tmp;
    FILE *fp = NULL;
    ct_status st = ct_fileset_add(s->files, s->path, &tmp);
    if (st == CT_OK && !(fp = fopen(tmp, "w"))) st = ct_fail(CT_EIO, "%s: cannot open: %s", s->path, strerror(errno));
    if (st == CT_OK) st = ct_focus_write_json(&f, s->path, fp);
    if (fp && fclose(fp) != 0 && st == CT_OK) st = ct_fail(CT_EIO, "%s: write failed: %s", s->path, strerror(errno));
    ct_focus_free(&f);
    return st;
}

/* The sums a sample of an animation's time statistics, the collector's
 * buffers and a plane; a few kilobytes on disk. */
static void stats_size(const struct ct_size_in *z, struct ct_size_out *o)
{
    double moments = z->frames > 1 ? 32 * z->slice * z->channels * z->depths : 0;
    o->held = moments + 8 * z->slice * (z->options && z->options->stats_aperture > 0 ? 4 : 1);
    o->disk = 400 * z->depths * z->channels + 512;
    o->ns_per_byte = 1.0;
}

const struct ct_format ct_format_stats = {
    .extension = ".json",
    .files_still = "NAME.json (statistics)",
    .files_animated = "NAME.json (statistics)",
    .open = stats_open,
    .slice = stats_slice,
    .finish = stats_finish,
    .destroy = stats_destroy,
    .size = stats_size,
    .prepasses = stats_prepasses,
    .prepass = stats_prepass,
};
