/*
 * writer.c -- picks the output format by the path's extension and checks
 * that slices arrive in order (frame by frame, depth by depth).
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "io/writer.h"
#include "core/files.h"
#include "io/blob.h"
#include "io/manifest.h"
#include "core/base.h"
#include "caustab/io.h"
#include "caustab/unstable.h"

#include <errno.h>
#include <stdlib.h>
#include <pthread.h>
#include <string.h>
#include <strings.h>
#include <math.h>

static const struct ct_format *const formats[] = {
    &ct_format_npy,
    &ct_format_exr,
    &ct_format_df3,
    &ct_format_png,
    &ct_format_vdb,
    &ct_format_stats,
};
#define FORMAT_COUNT (sizeof formats / sizeof formats[0])

struct ct_writer {
    const struct ct_format *format;
    void *state;              /* NULL when resume found everything done */
    ct_fileset files;         /* what the format has written, not yet committed */
    ct_manifest *manifest;    /* animations: PATH.frames */
    int animated;
    size_t next_frame, next_depth, depth_count, frame_count;
    size_t begin, end;        /* the frames this run writes */
};

void ct_slice_luminance(const ct_table_info *info, const void *slice, float *out)
{
    size_t nn = info->out_n * info->out_n, c = ct_info_channels(info);
    if (c == 1) {
        for (size_t i = 0; i < nn; i++) out[i] = (float)ct_slice_value(info, slice, i);
        return;
    }
    double weights[CT_MAX_CHANNELS];
    for (size_t k = 0; k < c; k++) weights[k] = info->channels[k].weight;
    for (size_t i = 0; i < nn; i++) {
        double y = 0;
        for (size_t k = 0; k < c; k++) y += weights[k] * ct_slice_value(info, slice, i * c + k);
        out[i] = (float)y;
    }
}

const struct ct_format *ct_format_for(const char *path)
{
    for (size_t i = 0; i < FORMAT_COUNT; i++)
        if (ct_path_has_extension(path, formats[i]->extension)) return formats[i];
    return NULL;
}

int ct_writer_supports(const char *path) { return ct_format_for(path) != NULL; }

int ct_writer_wants_prepass(const ct_writer *w)
{
    return w->state && w->format->prepasses && w->format->prepasses(w->state);
}

ct_status ct_writer_prepass(ct_writer *w, size_t frame, size_t depth, const void *slice)
{
    return w->format->prepass(w->state, frame, depth, slice);
}

int ct_job_stats_prepass(const ct_job *j)
{
    if (!j->animated || j->frame_count < 2) return 0;
    for (size_t o = 0; o < j->output_count; o++)
        if (ct_format_for(j->outputs[o]) == &ct_format_stats) return 1;
    return 0;
}

ct_status ct_format_check_channels(const char *path, size_t channels)
{
    const struct ct_format *f = ct_format_for(path);
    if (!f || !f->channel_counts || (channels < 32 && (f->channel_counts >> channels & 1u))) return CT_OK;
    CT_FAIL(CT_EINVAL, "%s: a %s file %s; this table has %zu channels: write .npy, .exr or .vdb, or give 1 or 3 "
            "wavelengths", path, f->extension + 1, f->channels_why, channels);
}

ct_status ct_frames_merge(const char *path, const char *job_id, size_t frame_count)
{
    if (!ct_writer_per_frame(path)) CT_FAIL(CT_EINVAL, "%s: not a per-frame output (.vdb, .exr, .png)", path);
    ct_manifest *m;
    CT_TRY(ct_manifest_open(path, job_id, frame_count, 0, 0, CT_RESUME_SIZES, &m));
    ct_status st = CT_OK;
    for (size_t f = 0; f < frame_count && st == CT_OK; f++)
        if (!ct_manifest_complete(m, f))
            st = ct_fail(CT_EINVAL, "%s: frame %zu is not complete (%s)", path, f + 1,
                         ct_manifest_note(m) ? ct_manifest_note(m) : "not listed");
    if (st == CT_OK) st = ct_manifest_finish(m);
    ct_manifest_close(m);
    return st;
}

int ct_format_size(const char *path, const struct ct_size_in *in, struct ct_size_out *out)
{
    const struct ct_format *f = ct_format_for(path);
    memset(out, 0, sizeof *out);
    if (!f) return 0;
    f->size(in, out);
    return 1;
}

int ct_writer_per_frame(const char *path)
{
    const struct ct_format *f = ct_format_for(path);
    return f && f->per_frame;
}

/* Same path without its extension? */
static int same_stem(const char *a, const char *b)
{
    size_t la = strlen(a) - strlen(ct_path_extension(a)), lb = strlen(b) - strlen(ct_path_extension(b));
    return la == lb && strncmp(a, b, la) == 0;
}

int ct_writer_conflict(const char *a, const char *b)
{
    const struct ct_format *fa = ct_format_for(a), *fb = ct_format_for(b);
    if (!fa || !fb) return 0;
    if (strcmp(a, b) == 0) return 1;
    /* NAME.inc of two formats; a .npy's NAME.json sidecar and a statistics NAME.json */
    return same_stem(a, b) && ((fa->writes_include && fb->writes_include) || (fa->writes_sidecar && fb == &ct_format_stats) ||
                               (fb->writes_sidecar && fa == &ct_format_stats));
}

void ct_writer_files(const char *path, int animated, size_t depth_count, int exr_multipart, char *buf, size_t size)
{
    const struct ct_format *f = ct_format_for(path);
    const char *pattern = !f ? "?" : animated ? f->files_animated : f->files_still;
    const char *one = !f ? NULL : animated ? f->files_animated_one : f->files_still_one;
    if (depth_count == 1 && one) pattern = one;
    if (f == &ct_format_exr && exr_multipart) pattern = animated ? "NAME.FFFF.exr (one part per depth)" : "NAME.exr (one part per depth)";
    size_t stem = strlen(path) - strlen(ct_path_extension(path)), o = 0;
    for (const char *p = pattern; *p && o + 1 < size; p++) {
        if (strncmp(p, "NAME", 4) == 0) {
            for (size_t i = 0; i < stem && o + 1 < size; i++) buf[o++] = path[i];
            p += 3;
        } else {
            buf[o++] = *p;
        }
    }
    if (size) buf[o] = 0;
}

static char format_list[128];
static pthread_once_t format_list_once = PTHREAD_ONCE_INIT;

static void fill_format_list(void)
{
    for (size_t i = 0; i < FORMAT_COUNT; i++) {
        if (i) strcat(format_list, ", ");
        strcat(format_list, formats[i]->extension);
    }
}

const char *ct_writer_formats(void)
{
    pthread_once(&format_list_once, fill_format_list);  /* two first callers must not fill it together */
    return format_list;
}

/* An option that takes one of a few values, and those values. */
struct choice {
    const char *field;
    int value;
    int accepted[4];  /* -2 ends a shorter list */
    const char *names; /* the accepted values by name, for an enum */
};

ct_status ct_check_output_options(const ct_output_options *op)
{
    const struct choice choices[] = {
        {"exr_half", op->exr_half, {0, 1, -2}, NULL},     {"exr_multipart", op->exr_multipart, {0, 1, -2}, NULL},
        {"df3_bits", op->df3_bits, {0, 8, 16, -2}, NULL}, {"png_bits", op->png_bits, {0, 8, 16, -2}, NULL},
        {"png_srgb", op->png_srgb, {0, 1, -2}, NULL},     {"png_sheet", op->png_sheet, {0, 1, -1, -2}, NULL},
        {"vdb_up", (int)op->vdb_up, {CT_VDB_DOWN, CT_VDB_Z_UP, -2}, "CT_VDB_DOWN (0) or CT_VDB_Z_UP ('z')"},
        {"exr_compression", (int)op->exr_compression, {CT_EXR_AUTO, CT_EXR_NONE, CT_EXR_ZIP, CT_EXR_PIZ},
         "CT_EXR_AUTO (0), CT_EXR_NONE, CT_EXR_ZIP or CT_EXR_PIZ"},
    };
    for (size_t c = 0; c < sizeof choices / sizeof choices[0]; c++) {
        const struct choice *ch = &choices[c];
        int ok = 0;
        for (size_t a = 0; a < 4 && ch->accepted[a] != -2; a++) ok |= ch->value == ch->accepted[a];
        if (ok) continue;
        char list[64] = "";
        for (size_t a = 0, len = 0; a < 4 && ch->accepted[a] != -2 && len < sizeof list; a++)
            len += (size_t)snprintf(list + len, sizeof list - len, "%s%d", a ? ", " : "", ch->accepted[a]);
        CT_FAIL(CT_EINVAL, "output option %s = %d: accepted %s (ct_output_options in caustab/io.h)", ch->field,
                ch->value, ch->names ? ch->names : list);
    }
    return CT_OK;
}

static ct_status check_info(const ct_table_info *info)
{
    CT_TRY(ct_check_output_options(&info->options));
    if (info->out_n < 1 || info->depth_count < 1 || info->frame_count < 1)
        CT_FAIL(CT_EINVAL, "table %zu x %zu, %zu depths, %zu frames: all must be >= 1",
                info->out_n, info->out_n, info->depth_count, info->frame_count);
    if (info->out_n > CT_MAX_N || info->depth_count > CT_MAX_DEPTHS || info->frame_count > CT_MAX_FRAMES)
        CT_FAIL(CT_ELIMIT, "table %zu x %zu, %zu depths, %zu frames: accepted up to %d x %d, %d depths, %d frames",
                info->out_n, info->out_n, info->depth_count, info->frame_count, CT_MAX_N, CT_MAX_N, CT_MAX_DEPTHS,
                CT_MAX_FRAMES);
    if (!info->depths || !info->times) CT_FAIL(CT_EINVAL, "table info without depths or times");
    return CT_OK;
}

ct_status ct_writer_open(const char *path, const ct_table_info *info, int resume, ct_writer **out)
{
    *out = NULL;
    const struct ct_format *f = ct_format_for(path);
    if (!f) CT_FAIL(CT_EINVAL, "%s: unknown output format (accepted: %s)", path, ct_writer_formats());
    CT_TRY(check_info(info));
    ct_writer *w = calloc(1, sizeof *w);
    if (!w) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    w->format = f;
    w->animated = info->animated;
    w->depth_count = info->depth_count;
    w->frame_count = info->frame_count;
    ct_frame_span(info->frame_begin, info->frame_end, info->frame_count, &w->begin, &w->end);
    ct_status st = ct_check_frame_range(path, info->animated, info->frame_begin, info->frame_end, info->frame_count);
    if (st == CT_OK && info->animated)
        st = ct_manifest_open(path, info->job_id, info->frame_count, w->begin, w->end, resume, &w->manifest);
    if (st == CT_OK && !ct_manifest_complete(w->manifest, CT_UNIT_ALL))
        st = f->open(path, info, &w->files, &w->state);
    if (st != CT_OK) {
        ct_writer_destroy(w);
        return st;
    }
    return *out = w, CT_OK;
}

int ct_writer_has_frame(const ct_writer *w, size_t frame)
{
    return frame < w->begin || frame >= w->end || ct_manifest_complete(w->manifest, CT_UNIT_ALL) ||
           (w->format->per_frame && ct_manifest_complete(w->manifest, frame));
}

const char *ct_writer_resume_note(const ct_writer *w) { return ct_manifest_note(w->manifest); }

/* Renames what the format has written into place; an animation records the
 * unit (a frame, or CT_UNIT_ALL) in its manifest. */
static ct_status commit(ct_writer *w, size_t unit, int record)
{
    ct_status st = ct_fileset_commit(&w->files);
    if (st == CT_OK && record && w->manifest)
        st = ct_manifest_record(w->manifest, unit, w->files.final_paths, w->files.count);
    ct_fileset_discard(&w->files);
    return st;
}

static ct_status expect(const ct_writer *w, size_t frame, size_t depth)
{
    if (frame != w->next_frame || depth != w->next_depth || frame >= w->frame_count)
        CT_FAIL(CT_EINVAL, "writer got slice (frame %zu, depth %zu), expected (%zu, %zu)",
                frame, depth, w->next_frame, w->next_depth);
    return CT_OK;
}

/* After a slice is written: the next one expected; a per-frame animation
 * commits its frame after the last depth. */
static ct_status advance(ct_writer *w, size_t frame)
{
    if (++w->next_depth < w->depth_count) return CT_OK;
    w->next_depth = 0, w->next_frame++;
    return w->format->per_frame && w->animated ? commit(w, frame, 1) : CT_OK;
}

ct_status ct_writer_slice(ct_writer *w, size_t frame, size_t depth, const void *slice)
{
    CT_TRY(expect(w, frame, depth));
    if (!w->state) CT_FAIL(CT_EINVAL, "writer: frame %zu is complete already (skip it)", frame + 1);
    CT_TRY(w->format->slice(w->state, frame, depth, slice));
    return advance(w, frame);
}

ct_status ct_writer_skip_frame(ct_writer *w, size_t frame)
{
    CT_TRY(expect(w, frame, 0));
    if (!ct_writer_has_frame(w, frame))
        CT_FAIL(CT_EINVAL, "writer: frame %zu cannot be skipped: it is not complete", frame + 1);
    w->next_frame++;
    return CT_OK;
}

ct_status ct_writer_finish_files(ct_writer *w)
{
    if (w->next_frame != w->frame_count)
        CT_FAIL(CT_EINVAL, "writer finished after %zu of %zu frames", w->next_frame, w->frame_count);
    return w->state ? w->format->finish(w->state) : CT_OK;  /* no state: kept whole by a resume */
}

ct_status ct_writer_commit(ct_writer *w)
{
    /* per-frame animations: what is left (NAME.inc) belongs to no frame */
    if (w->state) CT_TRY(commit(w, CT_UNIT_ALL, !w->format->per_frame));
    return ct_manifest_finish(w->manifest);
}

ct_status ct_writer_finish(ct_writer *w)
{
    CT_TRY(ct_writer_finish_files(w));
    return ct_writer_commit(w);
}

void ct_writer_destroy(ct_writer *w)
{
    if (!w) return;
    if (w->state) w->format->destroy(w->state);
    ct_fileset_discard(&w->files);
    ct_manifest_close(w->manifest);
    free(w);
}

ct_status ct_check_frame_range(const char *path, int animated, size_t range_begin, size_t range_end, size_t count)
{
    if (!range_end) return CT_OK;
    if (!animated) CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_FRAME_RANGE, "a frame range needs an animation (frame_count > 1)");
    if (range_begin >= range_end)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_FRAME_RANGE, "frame range %zu:%zu: FIRST must not exceed LAST", range_begin + 1,
                      range_end);
    if (range_end > count)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_FRAME_RANGE, "frame range %zu:%zu: LAST is past the frame count %zu",
                      range_begin + 1, range_end, count);
    const struct ct_format *f = path ? ct_format_for(path) : NULL;
    if (f && !f->per_frame)
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_FRAME_RANGE, "a frame range: %s holds every frame together (one file or one "
                      "scale); use per-frame outputs (.vdb, .exr, .png)", path);
    return CT_OK;
}

ct_status ct_info_uniform_dz(const char *path, const char *fmt, const ct_table_info *in, double *dz)
{
    *dz = in->dx;
    if (in->depth_count < 2) return CT_OK;
    double z0 = in->depths[0];
    *dz = (in->depths[in->depth_count - 1] - z0) / (double)(in->depth_count - 1);
    if (!(*dz > 0))
        CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_DEPTHS, "%s: %s needs increasing, uniformly spaced depths", path, fmt);
    for (size_t d = 0; d < in->depth_count; d++)
        if (fabs(in->depths[d] - (z0 + *dz * (double)d)) > 1e-9 * fmax(1.0, fabs(z0) + *dz * (double)d))
            CT_FAIL_FIELD(CT_EINVAL, CT_FIELD_DEPTHS, "%s: %s needs uniformly spaced depths", path, fmt);
    return CT_OK;
}

/* --------------------------------------------------- encoding elsewhere */

int ct_blob_reserve(void **buf, size_t *cap, size_t bytes)
{
    if (bytes <= *cap) return 0;
    size_t want = *cap ? *cap : 4096;
    while (want < bytes) want *= 2;
    void *p = realloc(*buf, want);
    if (!p) return -1;
    *buf = p, *cap = want;
    return 0;
}

int ct_blob_append(ct_blob *blob, const void *bytes, size_t count)
{
    if (ct_blob_reserve((void **)&blob->data, &blob->cap, blob->size + count) != 0) return -1;
    memcpy(blob->data + blob->size, bytes, count);
    blob->size += count;
    return 0;
}

void ct_blob_free(ct_blob *blob)
{
    free(blob->data);
    free(blob->aux);
    free(blob->scratch);
    memset(blob, 0, sizeof *blob);
}

int ct_writer_can_encode(const ct_writer *w)
{
    return w->state && w->format->encode && (!w->format->encodes || w->format->encodes(w->state));
}

ct_status ct_blob_write_file(const char *tmp, const char *path, const ct_blob *blob)
{
    FILE *fp = fopen(tmp, "wb");
    if (!fp) CT_FAIL(CT_EIO, "%s: cannot open: %s", path, strerror(errno));
    int ok = fwrite(blob->data, 1, blob->size, fp) == blob->size;
    int err = errno;
    if (fclose(fp) != 0 && ok) ok = 0, err = errno;
    if (!ok) CT_FAIL(CT_EIO, "%s: write failed: %s", path, strerror(err));
    return CT_OK;
}

ct_status ct_writer_encode(const ct_writer *w, size_t frame, size_t depth, const void *slice, ct_blob *blob)
{
    if (!ct_writer_can_encode(w)) CT_FAIL(CT_EINVAL, "writer: this format does not encode slices apart");
    blob->size = 0;
    return w->format->encode(w->state, frame, depth, slice, blob);
}

ct_status ct_writer_slice_encoded(ct_writer *w, size_t frame, size_t depth, const ct_blob *blob)
{
    CT_TRY(expect(w, frame, depth));
    if (!w->state) CT_FAIL(CT_EINVAL, "writer: frame %zu is complete already (skip it)", frame + 1);
    if (!w->format->slice_encoded) CT_FAIL(CT_EINVAL, "writer: this format does not encode slices apart");
    CT_TRY(w->format->slice_encoded(w->state, frame, depth, blob));
    return advance(w, frame);
}
