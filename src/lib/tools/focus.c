/*
 * focus.c -- `caustab focus`: a table's statistics by depth (and channel),
 * as oceanographers take them: over the samples of each slice, and for an
 * animation over time at each sample (caustab/io.h, ct_focus). The table
 * is read a depth at a time (every frame of it, by seeking), so memory is
 * a few slices whatever the table's size.
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: ct_path_has_extension */
#include "core/files.h"
#include "read/npy.h"
#include "io/stats.h"
#include "core/base.h"
#include "caustab/io.h"
#include "caustab/unstable.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

/* ------------------------------------------------------------ the sidecar */

/* "key": [a, b, ...] from a sidecar, into v[0..count-1]; how many read. */
static size_t sidecar_list(const char *text, const char *key, double *v, size_t count)
{
    const char *p = text ? strstr(text, key) : NULL;
    if (!p || !(p = strchr(p, '['))) return 0;
    size_t got = 0;
    for (p++; got < count;) {
        char *end;
        double x = strtod(p, &end);
        if (end == p) break;
        v[got++] = x;
        p = end;
        while (*p == ' ' || *p == ',') p++;
    }
    return got;
}

/* "key": V from a sidecar; 0 if absent. */
static double sidecar_number(const char *text, const char *key)
{
    const char *p = text ? strstr(text, key) : NULL;
    return p ? strtod(p + strlen(key), NULL) : 0;
}

/* ------------------------------------------------------------ the table */

/* The table as read: its shape, where its values start, and one plane. */
struct table {
    const char *path;
    FILE *fp;
    ct_npy_header h;
    off_t data;                 /* the first value's offset */
    int swap;
    size_t frames, count, channels, per;  /* per: the values of one channel's plane */
    int section;
    unsigned char *raw;         /* one slice, every channel, as stored */
};

/* Which axes the shape has: the sidecar's layout where there is one (an
 * animation's 4 axes and a table of channels' look alike), else the shape. */
static ct_status table_axes(struct table *t, const char *side)
{
    const ct_npy_header *h = &t->h;
    const char *layout = side ? strstr(side, "\"layout\"") : NULL;
    int frames = 0, channels = 0;
    if (layout) {
        char axes[96] = "";
        const char *end = strchr(layout, ',');
        size_t len = end ? (size_t)(end - layout) : strlen(layout);
        memcpy(axes, layout, len < sizeof axes - 1 ? len : sizeof axes - 1);
        frames = strstr(axes, "[frame]") != NULL, channels = strstr(axes, "[channel]") != NULL;
    } else if (h->ndim == 4) {
        channels = h->dims[1] == h->dims[2] && h->dims[3] <= CT_MAX_CHANNELS;
        frames = !channels;
    } else {
        frames = channels = h->ndim == 5;
    }
    int rest = h->ndim - frames - channels;
    int square = rest == 3 && h->dims[frames + 1] == h->dims[frames + 2];
    if (h->fortran || !(rest == 2 || square) || (rest == 2 && (frames || channels)))
        CT_FAIL(CT_EFORMAT, "%s: focusing curves need a C-order table [depth][y][x] (with [frame] before or "
                "[channel] after) or a section [depth][x]", t->path);
    t->frames = frames ? h->dims[0] : 1, t->count = h->dims[frames];
    t->channels = channels ? h->dims[h->ndim - 1] : 1;
    t->per = rest == 3 ? h->dims[frames + 1] * h->dims[frames + 2] : h->dims[frames + 1];
    t->section = rest == 2;
    return CT_OK;
}

/* Channel c of slice (frame, depth), decoded into plane. */
static ct_status read_plane(struct table *t, size_t frame, size_t depth, size_t c, double *plane)
{
    size_t values = t->per * t->channels, w = (size_t)t->h.width;
    if (c == 0) {
        off_t at = t->data + (off_t)((frame * t->count + depth) * values * w);
        if (fseeko(t->fp, at, SEEK_SET) != 0 || fread(t->raw, w, values, t->fp) != values)
            CT_FAIL(CT_EFORMAT, "%s: truncated", t->path);
    }
    for (size_t i = 0; i < t->per; i++) plane[i] = ct_npy_decode(t->raw + (i * t->channels + c) * w, t->h.width, t->swap);
    return CT_OK;
}

/* ------------------------------------------------------------ the statistics */

/* What one depth and channel sums over its frames, and the time series'
 * moments at each sample. */
struct depth_work {
    double *plane, *sum, *sq, *prev, *first;  /* per samples each */
};

static void work_free(struct depth_work *w)
{
    free(w->plane), free(w->sum), free(w->sq), free(w->prev), free(w->first);
    memset(w, 0, sizeof *w);
}

static ct_status work_alloc(struct depth_work *w, size_t per)
{
    double **slots[] = {&w->plane, &w->sum, &w->sq, &w->prev, &w->first};
    for (size_t i = 0; i < sizeof slots / sizeof *slots; i++)
        if (!(*slots[i] = calloc(per ? per : 1, sizeof(double)))) return work_free(w), ct_fail(CT_ENOMEM, "focus: out of memory");
    return CT_OK;
}

/* Depth d, channel c: every frame's plane (collected), the slice
 * statistics pooled over the frames, and for an animation the time
 * series' statistics (two passes over the frames). */
static ct_status focus_depth(struct table *t, struct ct_collector *col, struct depth_work *w, size_t d, size_t c,
                             ct_focus *f)
{
    size_t per = t->per, frames = t->frames, at = d * t->channels + c;
    struct ct_spatial s;
    ct_spatial_init(&s);
    memset(w->sum, 0, per * sizeof *w->sum), memset(w->sq, 0, per * sizeof *w->sq);
    for (size_t k = 0; k < frames; k++) {
        CT_TRY(read_plane(t, k, d, c, w->plane));
        ct_collector_apply(col, w->plane);
        ct_spatial_add(&s, w->plane, per);
        for (size_t i = 0; i < per; i++) w->sum[i] += w->plane[i], w->sq[i] += w->plane[i] * w->plane[i];
    }
    ct_spatial_store(&s, f, at);
    if (frames < 2) return CT_OK;
    struct ct_temporal tt = {0};
    for (size_t k = 0; k < frames; k++) {
        CT_TRY(read_plane(t, k, d, c, w->plane));
        ct_collector_apply(col, w->plane);
        ct_time_add(&tt, w->sum, w->plane, w->prev, w->first, per, k, frames, f->cyclic);
    }
    ct_time_store(&tt, w->sum, w->sq, per, f, at);
    return CT_OK;
}

/* The frames' spacing and whether they span the loop, from the sidecar. */
static void frame_timing(const char *side, size_t frames, ct_focus *f)
{
    double two[2];
    if (frames < 2 || sidecar_list(side, "\"times\"", two, 2) != 2 || !(two[1] > two[0])) return;
    f->frame_interval = two[1] - two[0];
    double loop = sidecar_number(side, "\"loop\": ");
    f->cyclic = ct_frames_span_loop(loop, f->frame_interval, frames);
}

static ct_status table_open(struct table *t, const char *path, const char *side)
{
    memset(t, 0, sizeof *t);
    t->path = path;
    if (!(t->fp = fopen(path, "rb"))) CT_FAIL(CT_ENOENT, "%s: cannot open: %s", path, strerror(errno));
    CT_TRY(ct_npy_read_header(path, t->fp, &t->h));
    t->data = ftello(t->fp);
    t->swap = ct_npy_needs_swap(&t->h);
    CT_TRY(table_axes(t, side));
    if (!(t->raw = malloc(t->per * t->channels * (size_t)t->h.width + 1))) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    return CT_OK;
}

static void table_close(struct table *t)
{
    if (t->fp) fclose(t->fp);
    free(t->raw);
}

static ct_status aperture_collector(const struct table *t, const char *side, double aperture, struct ct_collector *col)
{
    double dx = sidecar_number(side, "\"dx\":");
    if (t->section) CT_FAIL(CT_EINVAL, "%s: an aperture is for tables, not a vertical slice (its lines have no width)", t->path);
    if (!(dx > 0)) CT_FAIL(CT_EINVAL, "%s: an aperture needs the table's sidecar (its dx)", t->path);
    if (aperture < dx) CT_FAIL(CT_EINVAL, "aperture %g m is smaller than a pixel (dx %g m): accepted >= dx", aperture, dx);
    return ct_collector_make(col, t->h.dims[t->frames > 1 ? 2 : 1], aperture / 2 / dx);
}

ct_status ct_focus_read_aperture(const char *path, double aperture, ct_focus *f)
{
    memset(f, 0, sizeof *f);
    if (!ct_path_has_extension(path, ".npy"))
        CT_FAIL(CT_EINVAL, "%s: focusing curves are read from a .npy table or slice (accepted: .npy; a build "
                "writes one beside its other outputs with -o NAME.npy)", path);
    if (!(aperture >= 0) || !isfinite(aperture)) CT_FAIL(CT_EINVAL, "aperture %g m: accepted > 0 (0: none)", aperture);
    char *sidepath = ct_path_with_suffix(path, ".json"), *side = sidepath ? ct_file_slurp(sidepath) : NULL;
    free(sidepath);
    struct table t;
    struct ct_collector col = {0};
    struct depth_work w = {0};
    ct_status st = table_open(&t, path, side);
    if (st == CT_OK && aperture > 0) st = aperture_collector(&t, side, aperture, &col);
    if (st == CT_OK) {
        f->count = t.count, f->channels = t.channels, f->frames = t.frames, f->aperture = aperture;
        frame_timing(side, t.frames, f);
        st = ct_focus_alloc(f, t.frames > 1);
    }
    if (st == CT_OK) st = work_alloc(&w, t.per);
    for (size_t d = 0; st == CT_OK && d < t.count; d++)
        for (size_t c = 0; st == CT_OK && c < t.channels; c++) st = focus_depth(&t, &col, &w, d, c, f);
    work_free(&w);
    ct_collector_free(&col);
    table_close(&t);
    if (st == CT_OK) {
        for (size_t d = 0; d < f->count; d++) f->depth[d] = (double)d;
        f->depths_known = f->count > 0 && sidecar_list(side, "\"depths\"", f->depth, f->count) == f->count;
        ct_focus_find(f);
    } else {
        ct_focus_free(f);
    }
    free(side);
    return st;
}

ct_status ct_focus_read(const char *path, ct_focus *f) { return ct_focus_read_aperture(path, 0, f); }
