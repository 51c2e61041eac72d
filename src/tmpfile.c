/*
 * tmpfile.c -- write-then-rename, so that a file at an output path is
 * always complete: data goes to "PATH.tmp.XXXXXX" in the same directory
 * (same file system, so rename is atomic) and is renamed only after every
 * write, the flush and the sync have succeeded.
 */
#define _POSIX_C_SOURCE 200809L
#include "internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static mode_t default_mode(void)
{
    mode_t mask = umask(0);
    umask(mask);
    return 0666 & ~mask;
}

ct_status ct_tmpfile_open(ct_tmpfile *t, const char *path)
{
    memset(t, 0, sizeof *t);
    size_t len = strlen(path);
    t->path = strdup(path);
    t->tmp_path = malloc(len + sizeof ".tmp.XXXXXX");
    if (!t->path || !t->tmp_path) {
        ct_tmpfile_discard(t);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    }
    memcpy(t->tmp_path, path, len);
    memcpy(t->tmp_path + len, ".tmp.XXXXXX", sizeof ".tmp.XXXXXX");
    int fd = mkstemp(t->tmp_path);
    if (fd < 0) {
        int err = errno;
        free(t->tmp_path);
        t->tmp_path = NULL;
        ct_tmpfile_discard(t);
        CT_FAIL(CT_EIO, "%s: cannot create: %s", path, strerror(err));
    }
    fchmod(fd, default_mode());
    t->fp = fdopen(fd, "wb");
    if (!t->fp) {
        int err = errno;
        close(fd);
        ct_tmpfile_discard(t);
        CT_FAIL(CT_EIO, "%s: cannot open: %s", path, strerror(err));
    }
    return CT_OK;
}

ct_status ct_tmpfile_write(ct_tmpfile *t, const void *data, size_t bytes)
{
    if (bytes && fwrite(data, 1, bytes, t->fp) != bytes)
        CT_FAIL(CT_EIO, "%s: write failed: %s", t->path, strerror(errno));
    return CT_OK;
}

ct_status ct_tmpfile_commit(ct_tmpfile *t)
{
    int failed = fflush(t->fp) != 0 || fsync(fileno(t->fp)) != 0;
    int err = errno;
    failed |= fclose(t->fp) != 0;
    if (failed && !err) err = errno;
    t->fp = NULL;
    if (failed) CT_FAIL(CT_EIO, "%s: write failed: %s", t->path, strerror(err));
    if (rename(t->tmp_path, t->path) != 0)
        CT_FAIL(CT_EIO, "%s: cannot rename into place: %s", t->path,
                strerror(errno));
    free(t->tmp_path);
    t->tmp_path = NULL;
    return CT_OK;
}

void ct_tmpfile_discard(ct_tmpfile *t)
{
    if (t->fp) fclose(t->fp);
    if (t->tmp_path) unlink(t->tmp_path);
    free(t->tmp_path);
    free(t->path);
    memset(t, 0, sizeof *t);
}
