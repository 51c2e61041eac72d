/*
 * write_stats.c -- the table's statistics instead of the table (a build's
 * --stats FILE.json, or -o FILE.json): what caustab focus --json gives of
 * the table (ct_focus_write_json), made from the slices as they come, so
 * that a table too large to keep (4096^2 runs to gigabytes) is measured
 * all the same. Per depth and channel the slice statistics, an
 * animation's frames pooled; for an animation also each sample's time
 * moments (time_scintillation, time_cv: a sum and a sum of squares a
 * sample, depth and channel, held until the last frame). The shares above
 * each sample's own time mean and the flashes need that mean before the
 * series: they are null here (caustab focus on a written table gives
 * them). Through a disk collector first with options.stats_aperture.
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
    double *sum, *sq;            /* [depth][channel][sample]: animations */
    double *plane;
};

static void stats_destroy(void *state)
{
    struct stats *s = state;
    if (!s) return;
    ct_collector_free(&s->collector);
    free(s->spatial), free(s->sum), free(s->sq), free(s->plane);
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
    if (st == CT_OK && timed(info) &&
        (!(s->sum = calloc(cells * s->per, sizeof *s->sum)) || !(s->sq = calloc(cells * s->per, sizeof *s->sq))))
        st = ct_fail(CT_ENOMEM, "%s: out of memory for the time moments (%zu depths x %zu channels x %zu^2 samples, "
                     "16 bytes each)", path, info->depth_count, s->channels, info->out_n);
    for (size_t k = 0; st == CT_OK && k < cells; k++) ct_spatial_init(&s->spatial[k]);
    if (st != CT_OK) {
        stats_destroy(s);
        return st;
    }
    return *state = s, CT_OK;
}

static ct_status stats_slice(void *state, size_t frame, size_t depth, const void *slice)
{
    (void)frame;
    struct stats *s = state;
    size_t ch = s->channels;
    for (size_t c = 0; c < ch; c++) {
        for (size_t i = 0; i < s->per; i++) s->plane[i] = ct_slice_value(s->info, slice, i * ch + c);
        ct_collector_apply(&s->collector, s->plane);
        ct_spatial_add(&s->spatial[depth * ch + c], s->plane, s->per);
        if (!s->sum) continue;
        double *sum = s->sum + (depth * ch + c) * s->per, *sq = s->sq + (depth * ch + c) * s->per;
        for (size_t i = 0; i < s->per; i++) sum[i] += s->plane[i], sq[i] += s->plane[i] * s->plane[i];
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
    for (size_t d = 0; d < f->count; d++) f->depth[d] = in->depths[d];
    for (size_t k = 0; k < f->count * f->channels; k++) {
        ct_spatial_store(&s->spatial[k], f, k);
        if (f->frames < 2) continue;
        f->time_scintillation[k] = ct_time_scintillation(s->sum + k * s->per, s->sq + k * s->per, s->per, f->frames);
        f->time_cv[k] = sqrt(f->time_scintillation[k]);
        f->time_above_1_5[k] = f->time_above_2[k] = f->flashes[k] = NAN;  /* need each sample's time mean first */
    }
    if (f->frames > 1) {
        f->frame_interval = in->times[1] - in->times[0];
        double loop = in->surface ? in->surface->loop : 0;
        f->cyclic = f->frames == in->frame_count && loop > 0 &&
                    fabs(loop - f->frame_interval * (double)f->frames) <= 1e-9 * loop;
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

/* The sums a sample of an animation's time moments, the collector's
 * buffers and a plane; a few kilobytes on disk. */
static void stats_size(const struct ct_size_in *z, struct ct_size_out *o)
{
    double moments = z->frames > 1 ? 16 * z->slice * z->channels * z->depths : 0;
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
};
