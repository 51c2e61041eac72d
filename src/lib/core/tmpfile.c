/*
 * tmpfile.c -- write-then-rename, so that a file at an output path is
 * always complete: data goes to "PATH.tmp.XXXXXX" in the same directory
 * (same file system, so rename is atomic) and is renamed only after every
 * write, the flush and the sync have succeeded.
 */
#define _GNU_SOURCE  /* sync_file_range */
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "core/files.h"
#include "core/base.h"
#include "caustab/io.h"
#include "caustab/unstable.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

/* Temporaries are made 0600 by mkstemp; the files they become get what
 * open() would have given them. */
unsigned ct_default_file_mode(void)
{
    mode_t mask = umask(0);
    umask(mask);
    return 0666 & ~(unsigned)mask;
}

/* ------------------------------------------------------------ file sets */

/* Room for one more file. */
static ct_status fileset_grow(ct_fileset *s, const char *path)
{
    if (s->count < s->capacity) return CT_OK;
    size_t cap = s->capacity ? 2 * s->capacity : 8;
    char **f = realloc(s->final_paths, cap * sizeof *f), **t = NULL;
    if (f) s->final_paths = f;
    t = f ? realloc(s->tmp_paths, cap * sizeof *t) : NULL;
    if (!f || !t) CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    s->tmp_paths = t;
    s->capacity = cap;
    return CT_OK;
}

ct_status ct_fileset_adopt(ct_fileset *s, const char *path, const char *tmp)
{
    CT_TRY(fileset_grow(s, path));
    char *fin = strdup(path), *t = strdup(tmp);
    if (!fin || !t) {
        free(fin), free(t);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    }
    s->final_paths[s->count] = fin;
    s->tmp_paths[s->count] = t;
    s->count++;
    return CT_OK;
}

ct_status ct_fileset_add(ct_fileset *s, const char *path, char **tmp_out)
{
    *tmp_out = NULL;
    CT_TRY(fileset_grow(s, path));
    size_t len = strlen(path);
    char *fin = strdup(path), *tmp = malloc(len + sizeof ".tmp.XXXXXX");
    if (!fin || !tmp) {
        free(fin), free(tmp);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", path);
    }
    memcpy(tmp, path, len);
    memcpy(tmp + len, ".tmp.XXXXXX", sizeof ".tmp.XXXXXX");
    int fd = mkstemp(tmp);
    if (fd < 0) {
        int err = errno;
        free(fin), free(tmp);
        CT_FAIL(CT_EIO, "%s: cannot create: %s", path, strerror(err));
    }
    fchmod(fd, (mode_t)ct_default_file_mode());
    close(fd);
    s->final_paths[s->count] = fin;
    s->tmp_paths[s->count] = tmp;
    s->count++;
    *tmp_out = tmp;
    return CT_OK;
}

void ct_start_writeback(FILE *fp)
{
#ifdef SYNC_FILE_RANGE_WRITE
    if (fflush(fp) == 0) sync_file_range(fileno(fp), 0, 0, SYNC_FILE_RANGE_WRITE);  /* advice: errors show at fsync */
#else
    (void)fp;
#endif
}

ct_status ct_fsync_path(const char *tmp, const char *path)
{
    int fd = open(tmp, O_RDONLY);
    if (fd < 0 || fsync(fd) != 0) {
        int err = errno;
        if (fd >= 0) close(fd);
        CT_FAIL(CT_EIO, "%s: write failed: %s", path, strerror(err));
    }
    close(fd);
    return CT_OK;
}

ct_status ct_fileset_commit(ct_fileset *s)
{
    for (size_t i = 0; i < s->count; i++)
        CT_TRY(ct_fsync_path(s->tmp_paths[i], s->final_paths[i]));
    for (size_t i = 0; i < s->count; i++) {
        if (rename(s->tmp_paths[i], s->final_paths[i]) != 0) {
            int err = errno;
            for (size_t k = 0; k < i; k++) unlink(s->final_paths[k]);  /* all or nothing */
            CT_FAIL(CT_EIO, "%s: cannot rename into place: %s", s->final_paths[i], strerror(err));
        }
        free(s->tmp_paths[i]);
        s->tmp_paths[i] = NULL;
    }
    return CT_OK;
}

void ct_fileset_discard(ct_fileset *s)
{
    for (size_t i = 0; i < s->count; i++) {
        if (s->tmp_paths[i]) unlink(s->tmp_paths[i]);
        free(s->tmp_paths[i]);
        free(s->final_paths[i]);
    }
    free(s->tmp_paths);
    free(s->final_paths);
    memset(s, 0, sizeof *s);
}

const char *ct_path_extension(const char *path)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    return dot && (!slash || dot > slash) ? dot : path + strlen(path);
}

int ct_path_has_extension(const char *path, const char *ext) { return strcasecmp(ct_path_extension(path), ext) == 0; }

char *ct_path_with_suffix(const char *path, const char *suffix)
{
    size_t stem = strlen(path) - strlen(ct_path_extension(path));
    char *out = malloc(stem + strlen(suffix) + 1);
    if (!out) return NULL;
    memcpy(out, path, stem);
    strcpy(out + stem, suffix);
    return out;
}

char *ct_file_slurp(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return NULL;
    char *buf = NULL;
    size_t len = 0, cap = 0, got;
    char chunk[4096];
    while ((got = fread(chunk, 1, sizeof chunk, fp)) > 0) {
        if (len + got + 1 > cap) {
            cap = 2 * (len + got + 1);
            char *b = realloc(buf, cap);
            if (!b) {
                free(buf);
                fclose(fp);
                return NULL;
            }
            buf = b;
        }
        memcpy(buf + len, chunk, got);
        len += got;
    }
    fclose(fp);
    if (buf) buf[len] = 0;
    return buf;
}
