/*
 * shared.c -- one table written by several processes at once
 * (build/caustab-mpi). A .npy: the temporary with its header at the
 * table's full size, the offset of every slice, and the commit of table
 * and sidecar together. A .df3: the same per frame file, and the voxels of
 * a slice once the processes have agreed on the one scale. The bytes are
 * those of the formats' writers (write_npy.c, write_df3.c).
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "core/files.h"
#include "job/prepare.h"
#include "io/writer.h"
#include "io/sidecar.h"
#include "io/manifest.h"
#include "core/base.h"
#include "caustab/job.h"
#include "caustab/unstable.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int host_is_little_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 1;
}

/* What the writers would be told about the job's table (the wavelength
 * does not change a header or a slice's size). */
static ct_table_info info_of(const ct_job *job)
{
    ct_job_result none = {0};
    return ct_job_table_info(job, &none);
}

static size_t header_bytes(const ct_job *job, unsigned char *head)
{
    ct_table_info info = info_of(job);
    return ct_npy_table_header(&info, head, CT_NPY_HEADER_MAX);
}

size_t ct_job_slice_bytes(const ct_job *job)
{
    ct_table_info info = info_of(job);
    return ct_info_slice_bytes(&info);
}

uint64_t ct_npy_shared_offset(const ct_job *job, size_t slice)
{
    unsigned char head[CT_NPY_HEADER_MAX];
    return (uint64_t)header_bytes(job, head) + (uint64_t)slice * ct_job_slice_bytes(job);
}

ct_status ct_npy_shared_create(const ct_job *job, const char *path, char *tmp, size_t size)
{
    if (!host_is_little_endian())
        CT_FAIL(CT_EINVAL, "%s: a shared .npy is written as the host's bytes, and this host is big-endian", path);
    if (size < strlen(path) + sizeof ".tmp.XXXXXX") CT_FAIL(CT_EINVAL, "%s: the buffer for its temporary's name is too small", path);
    unsigned char head[CT_NPY_HEADER_MAX];
    size_t len = header_bytes(job, head);
    uint64_t total = ct_npy_shared_offset(job, job->frame_count * job->depth_count);
    snprintf(tmp, size, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(tmp);
    if (fd < 0) CT_FAIL(CT_EIO, "%s: cannot create: %s", path, strerror(errno));
    int ok = len && write(fd, head, len) == (ssize_t)len && ftruncate(fd, (off_t)total) == 0;
    int err = errno;
    fchmod(fd, (mode_t)ct_default_file_mode());
    if (close(fd) != 0 && ok) ok = 0, err = errno;
    if (!ok) {
        unlink(tmp);
        CT_FAIL(CT_EIO, "%s: cannot write: %s", path, strerror(err));
    }
    return CT_OK;
}

/* An animation's list of what is complete, PATH.frames, as the writers
 * keep it (a whole-table format records every frame in one unit). */
static ct_status record(const ct_job *job, const char *path, const char *job_id, ct_fileset *files)
{
    if (!job->animated) return CT_OK;
    ct_manifest *m;
    CT_TRY(ct_manifest_open(path, job_id, job->frame_count, 0, 0, 0, &m));
    ct_status st = ct_manifest_record(m, CT_UNIT_ALL, files->final_paths, files->count);
    if (st == CT_OK) st = ct_manifest_finish(m);
    ct_manifest_close(m);
    return st;
}

ct_status ct_npy_shared_commit(const ct_job *job, const ct_job_result *result, const char *tmp, const char *path)
{
    ct_table_info info = ct_job_table_info(job, result);
    ct_table_id(&info, info.job_id);
    char *side = ct_path_with_suffix(path, ".json"), *side_tmp;
    double *shadowed = calloc(job->frame_count, sizeof *shadowed);  /* the sidecar's, as ct_job_run's */
    if (!side || !shadowed) return free(side), free(shadowed), ct_fail(CT_ENOMEM, "%s: out of memory", path);
    ct_fileset files = {0};
    ct_status st = ct_fileset_adopt(&files, path, tmp);
    if (st == CT_OK) st = ct_job_frame_shadows(job, result, shadowed);
    if (ct_propagator_kind_geometric(job->propagator)) info.shadowed = shadowed;
    if (st == CT_OK) st = ct_fileset_add(&files, side, &side_tmp);
    if (st == CT_OK) st = ct_sidecar_write(side_tmp, side, &info);
    if (st == CT_OK) st = ct_fileset_commit(&files);  /* both or neither */
    if (st == CT_OK) st = record(job, path, info.job_id, &files);
    ct_fileset_discard(&files);
    free(side), free(shadowed);
    return st;
}

/* ------------------------------------------------------------------ df3 */


/* The temporary of frame f's file: the file's name, ".tmp.", the token. */
static char *df3_tmp(const char *path, const ct_table_info *info, size_t frame, const char *token)
{
    char *file = ct_df3_frame_path(path, info, frame);
    size_t len = file ? strlen(file) + strlen(token) + sizeof ".tmp." : 0;
    char *tmp = len ? malloc(len) : NULL;
    if (tmp) snprintf(tmp, len, "%s.tmp.%s", file, token);
    free(file);
    return tmp;
}

static size_t df3_slice_bytes(const ct_table_info *info)
{
    int bits = info->options.df3_bits == 8 ? 8 : 16;
    return info->out_n * info->out_n * (size_t)bits / 8;
}

ct_status ct_df3_shared_create(const ct_job *job, const char *path, const char *token)
{
    ct_table_info info = info_of(job);
    int bits;
    CT_TRY(ct_df3_check(path, &info, &bits));
    unsigned char head[CT_DF3_HEADER];
    ct_df3_header(&info, head);
    off_t size = (off_t)(CT_DF3_HEADER + info.depth_count * df3_slice_bytes(&info));
    for (size_t f = 0; f < info.frame_count; f++) {
        char *tmp = df3_tmp(path, &info, f, token);
        int fd = tmp ? open(tmp, O_WRONLY | O_CREAT | O_EXCL, (mode_t)ct_default_file_mode()) : -1;
        int ok = fd >= 0 && write(fd, head, sizeof head) == (ssize_t)sizeof head && ftruncate(fd, size) == 0;
        int err = errno;
        if (fd >= 0 && close(fd) != 0 && ok) ok = 0, err = errno;
        if (!ok) {
            if (fd >= 0) unlink(tmp);
            free(tmp);
            ct_df3_shared_discard(job, path, token);
            CT_FAIL(CT_EIO, "%s: cannot create frame %zu's file: %s", path, f + 1, strerror(err));
        }
        free(tmp);
    }
    return CT_OK;
}

ct_status ct_df3_shared_place(const ct_job *job, const char *path, const char *token, size_t slice, char *tmp,
                              size_t size, uint64_t *offset)
{
    ct_table_info info = info_of(job);
    size_t frame = slice / info.depth_count, depth = slice % info.depth_count;
    char *name = df3_tmp(path, &info, frame, token);
    if (!name) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    int fits = strlen(name) < size;
    if (fits) snprintf(tmp, size, "%s", name);
    free(name);
    if (!fits) CT_FAIL(CT_EINVAL, "%s: the buffer for its temporary's name is too small", path);
    *offset = CT_DF3_HEADER + (uint64_t)depth * df3_slice_bytes(&info);
    return CT_OK;
}

size_t ct_df3_voxel_bytes(const ct_job *job)
{
    ct_table_info info = info_of(job);
    return df3_slice_bytes(&info);
}

ct_status ct_df3_peak(const ct_job *job, const void *slice, double *peak)
{
    ct_table_info info = info_of(job);
    size_t nn = info.out_n * info.out_n;
    float *lum = malloc(nn * sizeof *lum);
    if (!lum) CT_FAIL(CT_ENOMEM, "df3: out of memory");
    ct_slice_luminance(&info, slice, lum);
    double top = 0;
    for (size_t i = 0; i < nn; i++)
        if (lum[i] > top) top = lum[i];
    free(lum);
    *peak = top;
    return CT_OK;
}

ct_status ct_df3_voxels(const ct_job *job, const void *slice, double peak, void *out)
{
    ct_table_info info = info_of(job);
    size_t nn = info.out_n * info.out_n;
    float *lum = malloc(nn * sizeof *lum);
    if (!lum) CT_FAIL(CT_ENOMEM, "df3: out of memory");
    ct_slice_luminance(&info, slice, lum);
    ct_df3_quantize(lum, nn, peak, info.options.df3_bits == 8 ? 8 : 16, out);
    free(lum);
    return CT_OK;
}

ct_status ct_df3_shared_commit(const ct_job *job, const ct_job_result *result, const char *path, const char *token,
                               double peak)
{
    ct_table_info info = ct_job_table_info(job, result);
    ct_table_id(&info, info.job_id);
    ct_fileset files = {0};
    ct_status st = CT_OK;
    for (size_t f = 0; f < info.frame_count && st == CT_OK; f++) {
        char *file = ct_df3_frame_path(path, &info, f), *tmp = df3_tmp(path, &info, f, token);
        st = file && tmp ? ct_fileset_adopt(&files, file, tmp) : ct_fail(CT_ENOMEM, "%s: out of memory", path);
        free(file), free(tmp);
    }
    if (st == CT_OK) st = ct_df3_include(&files, path, &info, peak, info.options.df3_bits == 8 ? 8 : 16);
    if (st == CT_OK) st = ct_fileset_commit(&files);  /* every file or none */
    if (st == CT_OK) st = record(job, path, info.job_id, &files);
    ct_fileset_discard(&files);
    return st;
}

void ct_df3_shared_discard(const ct_job *job, const char *path, const char *token)
{
    ct_table_info info = info_of(job);
    for (size_t f = 0; f < info.frame_count; f++) {
        char *tmp = df3_tmp(path, &info, f, token);
        if (tmp) unlink(tmp);
        free(tmp);
    }
}
