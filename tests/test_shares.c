/*
 * test_shares.c -- processes sharing one table through the public API,
 * without MPI: a job's slice range and step, hooks->slice and
 * hooks->fetch, and the shared .npy (ct_npy_shared_*).
 *
 * The reference is one job's own .npy of a small animation (2 frames x 5
 * depths). Against it:
 *   - the slices hooks->slice sees are the .npy's data, byte for byte;
 *   - R = 2 and 3 jobs, slice_begin r, step R, build each slice exactly
 *     once, and together every slice, equal to the reference;
 *   - a job that builds every other slice and fetches the rest from the
 *     reference writes a .npy equal to it (its writers get every depth in
 *     order);
 *   - the shared .npy, its slices written at ct_npy_shared_offset in
 *     scrambled order, commits to the same bytes and the same sidecar;
 *   - bad ranges and a range with outputs but no fetch are refused.
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "caustab.h"
#include "check.h"
#include "caustab/unstable.h"

#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define FRAMES 2
#define DEPTHS 5
#define SLICES (FRAMES * DEPTHS)

static double depths[DEPTHS] = {0.1, 0.4, 0.8, 1.5, 2.5}, times[FRAMES] = {0, 0.5};

static void small_job(ct_job *j, const char **out, size_t outs)
{
    ct_job_default(j);
    j->surface.n = 32;
    j->surface.loop = 1;
    j->depths = depths, j->depth_count = DEPTHS;
    j->times = times, j->frame_count = FRAMES, j->animated = 1;
    j->outputs = out, j->output_count = outs;
    j->threads = 2;
}

static unsigned char *read_all(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return NULL;
    fseek(fp, 0, SEEK_END);
    *len = (size_t)ftell(fp);
    rewind(fp);
    unsigned char *b = malloc(*len ? *len : 1);
    if (b && fread(b, 1, *len, fp) != *len) free(b), b = NULL;
    fclose(fp);
    return b;
}

/* What a job's hooks saw: each slice's bytes and how often it came. */
struct seen {
    unsigned char *data;  /* SLICES x bytes */
    size_t bytes;
    int count[SLICES];
    const unsigned char *source;  /* fetch: the reference's slices */
    size_t fetched;
};

static int on_slice(void *user, size_t frame, size_t depth, const void *values)
{
    struct seen *s = user;
    size_t k = frame * DEPTHS + depth;
    memcpy(s->data + k * s->bytes, values, s->bytes);
    s->count[k]++;
    return 0;
}

static int on_fetch(void *user, size_t frame, size_t depth, void *values)
{
    struct seen *s = user;
    memcpy(values, s->source + (frame * DEPTHS + depth) * s->bytes, s->bytes);
    s->fetched++;
    return 0;
}

static int same_files(const char *a, const char *b)
{
    size_t la, lb;
    unsigned char *x = read_all(a, &la), *y = read_all(b, &lb);
    int same = x && y && la == lb && memcmp(x, y, la) == 0;
    free(x), free(y);
    return same;
}

int main(void)
{
    char dir[] = "/tmp/caustab-shares-XXXXXX";
    if (!mkdtemp(dir)) return printf("FAIL mkdtemp\n"), 1;
    char ref_path[300], ref_json[300], fetch_path[300], shared_path[300], shared_json[300];
    snprintf(ref_path, sizeof ref_path, "%s/ref.npy", dir);
    snprintf(ref_json, sizeof ref_json, "%s/ref.json", dir);
    snprintf(fetch_path, sizeof fetch_path, "%s/fetch.npy", dir);
    snprintf(shared_path, sizeof shared_path, "%s/ref2.npy", dir);
    snprintf(shared_json, sizeof shared_json, "%s/ref2.json", dir);

    /* the reference, and what hooks->slice saw of it */
    ct_job j;
    const char *ref_out[] = {ref_path};
    small_job(&j, ref_out, 1);
    size_t bytes = ct_job_slice_bytes(&j);
    struct seen all = {.data = calloc(SLICES, bytes), .bytes = bytes};
    ct_job_hooks hooks = {.slice = on_slice, .user = &all};
    ct_job_result res;
    MUST(ct_job_run(&j, &hooks, &res));
    size_t len;
    unsigned char *ref = read_all(ref_path, &len);
    uint64_t data_at = ct_npy_shared_offset(&j, 0);
    CHECK(ref && len == data_at + SLICES * bytes && memcmp(ref + data_at, all.data, SLICES * bytes) == 0,
          "hooks->slice sees every slice as the .npy holds it", "len %zu, data at %llu", len,
          (unsigned long long)data_at);
    const unsigned char *ref_data = ref ? ref + data_at : all.data;

    /* R jobs dealt every R-th slice, no outputs: each slice once, all equal */
    for (size_t r_count = 2; r_count <= 3; r_count++) {
        struct seen part = {.data = calloc(SLICES, bytes), .bytes = bytes};
        ct_status st = CT_OK;
        for (size_t r = 0; r < r_count && st == CT_OK; r++) {
            small_job(&j, NULL, 0);
            j.slice_begin = r, j.slice_end = SLICES, j.slice_step = r_count;
            ct_job_hooks h = {.slice = on_slice, .user = &part};
            st = ct_job_run(&j, &h, NULL);
        }
        int once = 1;
        for (size_t k = 0; k < SLICES; k++) once &= part.count[k] == 1;
        char name[120];
        snprintf(name, sizeof name, "R = %zu jobs, job r building slices r, r + R, ...: each once, all equal to one "
                 "job", r_count);
        CHECK(st == CT_OK && once && memcmp(part.data, ref_data, SLICES * bytes) == 0, name, "%s",
              st == CT_OK ? "slices differ or repeat" : ct_last_error());
        free(part.data);
    }

    /* writers fed by the slices built here and those fetched */
    const char *fetch_out[] = {fetch_path};
    small_job(&j, fetch_out, 1);
    j.slice_begin = 1, j.slice_end = SLICES, j.slice_step = 2;
    struct seen got = {.data = calloc(SLICES, bytes), .bytes = bytes, .source = ref_data};
    ct_job_hooks fh = {.slice = on_slice, .fetch = on_fetch, .user = &got};
    ct_status st = ct_job_run(&j, &fh, NULL);
    size_t flen;
    unsigned char *fetched = read_all(fetch_path, &flen);
    CHECK(st == CT_OK && got.fetched == SLICES / 2 && fetched && flen == len &&
          memcmp(fetched + data_at, ref_data, SLICES * bytes) == 0,
          "a job building every other slice, fetching the rest: its .npy equals one job's", "%s, %zu fetched",
          st == CT_OK ? "data differ" : ct_last_error(), got.fetched);
    free(fetched);

    /* the shared .npy: slices written at their offsets in scrambled order */
    small_job(&j, NULL, 0);
    char tmp[400];
    st = ct_npy_shared_create(&j, shared_path, tmp, sizeof tmp);
    int fd = st == CT_OK ? open(tmp, O_WRONLY) : -1, wrote = fd >= 0;
    for (size_t i = 0; wrote && i < SLICES; i++) {
        size_t k = (i * 7 + 3) % SLICES;  /* 7 is prime to 10: every slice once */
        wrote = pwrite(fd, ref_data + k * bytes, bytes, (off_t)ct_npy_shared_offset(&j, k)) == (ssize_t)bytes;
    }
    if (fd >= 0) close(fd);
    if (st == CT_OK && wrote) st = ct_npy_shared_commit(&j, &res, tmp, shared_path);
    CHECK(st == CT_OK && wrote && same_files(shared_path, ref_path) && same_files(shared_json, ref_json) &&
          access(tmp, F_OK) != 0,
          "the shared .npy, slices written out of order at their offsets: table and sidecar equal one job's",
          "%s", st == CT_OK ? "files differ" : ct_last_error());

    /* refusals */
    small_job(&j, NULL, 0);
    j.slice_begin = 4, j.slice_end = SLICES + 1;
    ct_job_hooks only = {.slice = on_slice, .user = &all};
    CHECK(ct_job_run(&j, &only, NULL) == CT_EINVAL && strstr(ct_last_error(), "slice range"),
          "a slice range past frames x depths is refused", "%s", ct_last_error());
    small_job(&j, fetch_out, 1);
    j.slice_begin = 0, j.slice_end = 3;
    CHECK(ct_job_run(&j, &only, NULL) == CT_EINVAL && strstr(ct_last_error(), "fetch"),
          "a slice range with outputs and no fetch hook is refused", "%s", ct_last_error());
    small_job(&j, NULL, 0);
    CHECK(ct_job_run(&j, NULL, NULL) == CT_EINVAL && strstr(ct_last_error(), "no output"),
          "a job with neither outputs nor a slice hook is refused", "%s", ct_last_error());

    free(ref), free(all.data), free(got.data);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd) != 0) printf("# could not remove %s\n", dir);
    return check_failed != 0;
}
