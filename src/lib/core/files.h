/*
 * core/files.h -- files that appear complete or not at all (tmpfile.c; not
 * installed): every output is written under a temporary name in its own
 * directory and renamed into place only after its last write, flush and
 * sync have succeeded.
 */
#ifndef CT_CORE_FILES_H
#define CT_CORE_FILES_H

#include "core/base.h"
#include <stdio.h>

/* Several files that appear together: each is written under its temporary
 * name (created empty by ct_fileset_add); commit syncs and renames them
 * all (their final_paths stay readable until discard); discard removes
 * every temporary not committed and empties the set for reuse. */
typedef struct ct_fileset {
    char **final_paths, **tmp_paths;
    size_t count, capacity;
} ct_fileset;

ct_status ct_fileset_add(ct_fileset *s, const char *path, char **tmp_path);
/* A temporary made elsewhere (tmp, complete or to be completed before
 * commit) joins the set as path's. */
ct_status ct_fileset_adopt(ct_fileset *s, const char *path, const char *tmp);
ct_status ct_fileset_commit(ct_fileset *s);
void ct_fileset_discard(ct_fileset *s);

/* The mode a new file gets here (0666 less the umask), for temporaries. */
unsigned ct_default_file_mode(void);
/* Starts writing fp's data to the disk without waiting (Linux:
 * sync_file_range; elsewhere nothing), so that the fsync at commit finds
 * little left: a 64 MiB .npy on this machine's disk waited ~40 ms there. */
void ct_start_writeback(FILE *fp);
/* fsync a file written under tmp (path names it in messages). */
ct_status ct_fsync_path(const char *tmp, const char *path);

/* path with its extension replaced: "a/b.exr" + ".d0003.exr" -> "a/b.d0003.exr"
 * (malloc'd; NULL when out of memory). */
char *ct_path_with_suffix(const char *path, const char *suffix);

/* The whole of a (small, text) file, NUL-terminated, malloc'd; NULL if it
 * cannot be read or memory runs out. */
char *ct_file_slurp(const char *path);

#endif
