/*
 * manifest.c -- what --resume trusts: for -o NAME.ext of an animation, the
 * file NAME.ext.frames lists every unit committed so far (a frame of a
 * per-frame format, or "all" for a table in one file) with the size and
 * CRC-32 of each of its files, under the id of the job that made them:
 *
 *   caustab-frames 1 job 0123456789abcdef
 *   file 1048852 9a3c0f1e sea.0001.vdb
 *   end frame 1
 *
 * A unit is complete only if its "end" line is there and every file still
 * has the recorded size and CRC (checked, not assumed: a truncated,
 * corrupted or replaced file fails). Lines are appended and synced after
 * each unit's files are renamed into place, so a crash leaves at worst an
 * unfinished last unit, which is rebuilt. The file is rewritten (under a
 * temporary name) only at the first commit of a run: with the verified
 * units when resuming, empty otherwise.
 */
#define _POSIX_C_SOURCE 200809L
#include "io/manifest.h"
#include "core/files.h"
#include "core/base.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#define MAGIC "caustab-frames 1 job "

struct ct_manifest {
    char *base;          /* NAME.ext.frames, the list of whole runs */
    char *path;          /* the list this run appends to: base, or for a
                            frame range A..B base.AAAA-BBBB (ranges on other
                            machines must not rewrite each other's lists) */
    int ranged;
    size_t begin, end;   /* the frames this run writes */
    int lists_read;      /* resume: lists found */
    int sizes_only;      /* CT_RESUME_SIZES: the lists' CRC-32s are trusted */
    char *dir;           /* its directory, "" or ending in '/' */
    char job[CT_JOB_ID_LEN + 1];
    size_t units;        /* frames; unit index units = CT_UNIT_ALL */
    unsigned char *kept; /* units + 1 flags: complete and verified */
    char *kept_text;     /* their lines, for the rewrite */
    size_t kept_len;
    FILE *fp;            /* open for appending after the first commit */
    char note[400];      /* why units were not kept, for the caller */
};

static size_t unit_slot(const ct_manifest *m, size_t unit) { return unit == CT_UNIT_ALL ? m->units : unit; }

/* CRC-32 and size of a file; 0 if it cannot be read whole. */
static int file_crc(const char *path, uint32_t *crc, uint64_t *size)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return 0;
    static const size_t chunk = 1 << 20;
    unsigned char *buf = malloc(chunk);
    uLong c = crc32(0L, Z_NULL, 0);
    uint64_t total = 0;
    size_t got;
    while (buf && (got = fread(buf, 1, chunk, fp)) > 0) {
        c = crc32(c, buf, (uInt)got);
        total += got;
    }
    int ok = buf && !ferror(fp);
    free(buf);
    fclose(fp);
    *crc = (uint32_t)c;
    *size = total;
    return ok;
}

static char *join(const char *dir, const char *name)
{
    char *p = malloc(strlen(dir) + strlen(name) + 1);
    if (p) strcpy(p, dir), strcat(p, name);
    return p;
}

static void note(ct_manifest *m, const char *fmt, const char *a, const char *b)
{
    if (!m->note[0]) snprintf(m->note, sizeof m->note, fmt, a, b);
}

/* One "file SIZE CRC NAME" line against the file on disk. */
static int verify_file(ct_manifest *m, const char *line)
{
    unsigned long long size;
    unsigned crc;
    int name_at = 0;
    if (sscanf(line, "file %llu %8x %n", &size, &crc, &name_at) != 2 || !name_at || !line[name_at]) {
        note(m, "frame list: unreadable line '%.60s'%s", line, "");
        return 0;
    }
    char *path = join(m->dir, line + name_at);
    uint32_t have_crc = crc;
    uint64_t have_size;
    struct stat st;
    int ok = path && (m->sizes_only ? stat(path, &st) == 0 : file_crc(path, &have_crc, &have_size));
    if (ok && m->sizes_only) have_size = (uint64_t)st.st_size;
    if (!ok) note(m, "%s is missing or unreadable", path ? path : line + name_at, "");
    else if (have_size != size) note(m, "%s has changed size since it was written (truncated?)", path, "");
    else if (have_crc != crc) note(m, "%s has changed since it was written (CRC-32 differs)", path, "");
    ok = ok && have_size == size && have_crc == crc;
    free(path);
    return ok;
}

static int append_text(ct_manifest *m, const char *text, size_t len)
{
    char *t = realloc(m->kept_text, m->kept_len + len + 1);
    if (!t) return 0;
    memcpy(t + m->kept_len, text, len);
    m->kept_text = t;
    m->kept_len += len;
    t[m->kept_len] = 0;
    return 1;
}

/* The unit an "end" line closes, or SIZE_MAX - 1 if none of ours. */
static size_t end_unit(const ct_manifest *m, const char *line)
{
    unsigned long long frame;
    char tail;
    if (strcmp(line, "end all") == 0) return CT_UNIT_ALL;
    if (sscanf(line, "end frame %llu%c", &frame, &tail) == 1 && frame >= 1 && frame <= m->units)
        return (size_t)frame - 1;
    return SIZE_MAX - 1;
}

/* The first line: ours, and made by this job? */
static int header_ok(ct_manifest *m, const char *path, const char *line)
{
    if (strncmp(line, MAGIC, strlen(MAGIC)) != 0) {
        note(m, "%s: not a caustab frame list", path, "");
        return 0;
    }
    if (strcmp(line + strlen(MAGIC), m->job) != 0) {
        note(m, "%s was made by another job (some parameter differs): its frames are rebuilt", path, "");
        return 0;
    }
    return 1;
}

/* The lines of the unit being read, up to its end line. */
struct unit {
    char *text;
    size_t len, cap;
};

static int unit_add(struct unit *u, const char *line, size_t len)
{
    if (u->len + len + 2 > u->cap) {
        size_t cap = 2 * (u->len + len + 2);
        char *t = realloc(u->text, cap);
        if (!t) return 0;
        u->text = t, u->cap = cap;
    }
    memcpy(u->text + u->len, line, len);
    u->len += len;
    u->text[u->len++] = '\n';
    return 1;
}

/* A unit counts only with files, every one still as listed. */
static int unit_intact(ct_manifest *m, const struct unit *u)
{
    int files = 0;
    for (const char *p = u->text, *end = u->text + u->len; p < end;) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        size_t len = nl ? (size_t)(nl - p) : (size_t)(end - p);
        if (len > 5 && strncmp(p, "file ", 5) == 0) {
            char *line = strndup(p, len);
            int ok = line && verify_file(m, line);
            free(line);
            if (!ok) return 0;
            files++;
        }
        p += len + 1;
    }
    return files > 0;
}

/* One line after the header: at the end of a unit this run wants (its
 * frame range; the whole table for one-file formats) and does not have
 * yet, its files are checked -- only then, so no file is read twice or
 * for nothing. */
static void read_line(ct_manifest *m, struct unit *u, const char *line)
{
    if (strncmp(line, "file ", 5) == 0) return;
    size_t unit = end_unit(m, line);
    int wanted = unit == CT_UNIT_ALL || (unit >= m->begin && unit < m->end);
    if (unit != SIZE_MAX - 1 && wanted && !m->kept[unit_slot(m, unit)] && unit_intact(m, u) &&
        append_text(m, u->text, u->len))
        m->kept[unit_slot(m, unit)] = 1;
    u->len = 0;
}

/* Reads one list: keeps the units whose files all verify. */
static void load_file(ct_manifest *m, const char *path)
{
    FILE *fp = fopen(path, "r");
    if (!fp) {
        if (errno != ENOENT) note(m, "%s: cannot read: %s", path, strerror(errno));
        return;
    }
    m->lists_read++;
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    struct unit u = {0};
    for (int first = 1; (len = getline(&line, &cap, fp)) > 0; first = 0) {
        if (line[len - 1] != '\n') break;  /* an unfinished last line */
        line[--len] = 0;
        if (first ? !header_ok(m, path, line) : !unit_add(&u, line, (size_t)len)) break;
        if (!first) read_line(m, &u, line);
    }
    free(line);
    free(u.text);
    fclose(fp);
}

/* Calls fn for every range list beside base (base.AAAA-BBBB). */
static void each_range_list(const ct_manifest *m, void (*fn)(ct_manifest *m, const char *path), ct_manifest *arg)
{
    const char *slash = strrchr(m->base, '/'), *name = slash ? slash + 1 : m->base;
    size_t name_len = strlen(name);
    DIR *dir = opendir(m->dir[0] ? m->dir : ".");
    for (struct dirent *e; dir && (e = readdir(dir));) {
        unsigned a, b;
        char tail;
        if (strncmp(e->d_name, name, name_len) != 0 || e->d_name[name_len] != '.' ||
            sscanf(e->d_name + name_len + 1, "%u-%u%c", &a, &b, &tail) != 2)
            continue;
        char *path = join(m->dir, e->d_name);
        if (path) fn(arg, path);
        free(path);
    }
    if (dir) closedir(dir);
}

static void unlink_list(ct_manifest *m, const char *path) { (void)m, unlink(path); }

/* Resuming: every list of this output, the whole runs' and the ranges'. */
static void load(ct_manifest *m)
{
    load_file(m, m->base);
    each_range_list(m, load_file, m);
    if (!m->lists_read) note(m, "%s not found: nothing to resume from", m->base, "");
}

ct_status ct_manifest_open(const char *out_path, const char *job_id, size_t units, size_t begin, size_t end,
                           int resume, ct_manifest **out)
{
    *out = NULL;
    ct_manifest *m = calloc(1, sizeof *m);
    if (!m) CT_FAIL(CT_ENOMEM, "%s: out of memory", out_path);
    m->units = units;
    ct_frame_span(begin, end, units, &m->begin, &m->end);
    m->ranged = m->begin > 0 || m->end < units;
    snprintf(m->job, sizeof m->job, "%s", job_id);
    m->base = malloc(strlen(out_path) + sizeof ".frames");
    m->path = malloc(strlen(out_path) + sizeof ".frames" + 32);
    const char *slash = strrchr(out_path, '/');
    size_t dir_len = slash ? (size_t)(slash - out_path) + 1 : 0;
    m->dir = malloc(dir_len + 1);
    m->kept = calloc(units + 1, 1);
    if (!m->base || !m->path || !m->dir || !m->kept) {
        ct_manifest_close(m);
        CT_FAIL(CT_ENOMEM, "%s: out of memory", out_path);
    }
    strcpy(m->base, out_path), strcat(m->base, ".frames");
    if (m->ranged) sprintf(m->path, "%s.%04zu-%04zu", m->base, begin + 1, end);
    else strcpy(m->path, m->base);
    memcpy(m->dir, out_path, dir_len), m->dir[dir_len] = 0;
    m->sizes_only = resume == CT_RESUME_SIZES;
    if (resume) load(m);
    return *out = m, CT_OK;
}

int ct_manifest_complete(const ct_manifest *m, size_t unit)
{
    return m && (unit == CT_UNIT_ALL || unit < m->units) && m->kept[unit_slot(m, unit)];
}

const char *ct_manifest_note(const ct_manifest *m) { return m && m->note[0] ? m->note : NULL; }

/* The first commit of a run: the manifest anew (header and kept units),
 * renamed into place, then opened for appending. */
static ct_status start(ct_manifest *m)
{
    ct_fileset files = {0};
    char *tmp;
    ct_status st = ct_fileset_add(&files, m->path, &tmp);
    FILE *fp = st == CT_OK ? fopen(tmp, "wb") : NULL;
    if (st == CT_OK && !fp) st = ct_fail(CT_EIO, "%s: cannot open: %s", m->path, strerror(errno));
    if (st == CT_OK && fprintf(fp, "%s%s\n", MAGIC, m->job) < 0) st = ct_fail(CT_EIO, "%s: write failed", m->path);
    if (st == CT_OK && m->kept_len && fwrite(m->kept_text, 1, m->kept_len, fp) != m->kept_len)
        st = ct_fail(CT_EIO, "%s: write failed: %s", m->path, strerror(errno));
    if (fp && fclose(fp) != 0 && st == CT_OK) st = ct_fail(CT_EIO, "%s: write failed: %s", m->path, strerror(errno));
    if (st == CT_OK) st = ct_fileset_commit(&files);  /* synced, then renamed */
    ct_fileset_discard(&files);
    CT_TRY(st);
    if (!m->ranged) each_range_list(m, unlink_list, m);  /* merged into this one, or obsolete */
    if (!(m->fp = fopen(m->path, "a"))) CT_FAIL(CT_EIO, "%s: cannot open: %s", m->path, strerror(errno));
    return CT_OK;
}

ct_status ct_manifest_record(ct_manifest *m, size_t unit, char *const *paths, size_t count)
{
    if (!m->fp) CT_TRY(start(m));
    for (size_t i = 0; i < count; i++) {
        uint32_t crc;
        uint64_t size;
        if (!file_crc(paths[i], &crc, &size)) CT_FAIL(CT_EIO, "%s: cannot read back: %s", paths[i], strerror(errno));
        const char *slash = strrchr(paths[i], '/');
        fprintf(m->fp, "file %llu %08x %s\n", (unsigned long long)size, (unsigned)crc, slash ? slash + 1 : paths[i]);
    }
    if (unit == CT_UNIT_ALL) fprintf(m->fp, "end all\n");
    else fprintf(m->fp, "end frame %zu\n", unit + 1);
    if (fflush(m->fp) != 0 || fsync(fileno(m->fp)) != 0)
        CT_FAIL(CT_EIO, "%s: write failed: %s", m->path, strerror(errno));
    return CT_OK;
}

ct_status ct_manifest_finish(ct_manifest *m)
{
    return m && !m->ranged && !m->fp ? start(m) : CT_OK;  /* a resume that built nothing still merges */
}

void ct_manifest_close(ct_manifest *m)
{
    if (!m) return;
    if (m->fp) fclose(m->fp);
    free(m->base);
    free(m->path);
    free(m->dir);
    free(m->kept);
    free(m->kept_text);
    free(m);
}
