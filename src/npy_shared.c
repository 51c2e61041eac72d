/*
 * npy_shared.c -- one .npy written by several processes at once
 * (build/caustab-mpi): the temporary with its header at the table's full
 * size, the offset of every slice, and the commit of table and sidecar
 * together. The bytes are those of the .npy writer (write_npy.c): the
 * same header, the slices in the order of building.
 */
#define _POSIX_C_SOURCE 200809L
#include "writer.h"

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

static size_t header_bytes(const ct_job *job, unsigned char *head)
{
    ct_job_result none = {0};
    ct_table_info info = ct_job_table_info(job, &none);
    return ct_npy_table_header(&info, head, CT_NPY_HEADER_MAX);
}

size_t ct_job_slice_bytes(const ct_job *job)
{
    ct_job_result none = {0};
    ct_table_info info = ct_job_table_info(job, &none);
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
static ct_status record(const ct_job *job, const char *job_id, ct_fileset *files)
{
    if (!job->animated) return CT_OK;
    ct_manifest *m;
    CT_TRY(ct_manifest_open(files->final_paths[0], job_id, job->frame_count, 0, 0, 0, &m));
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
    if (!side) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    ct_fileset files = {0};
    ct_status st = ct_fileset_adopt(&files, path, tmp);
    if (st == CT_OK) st = ct_fileset_add(&files, side, &side_tmp);
    if (st == CT_OK) st = ct_sidecar_write(side_tmp, side, &info);
    if (st == CT_OK) st = ct_fileset_commit(&files);  /* both or neither */
    if (st == CT_OK) st = record(job, info.job_id, &files);
    ct_fileset_discard(&files);
    free(side);
    return st;
}
