/*
 * cli_share.c -- how the ranks of build/caustab-mpi share one build (in
 * the one-process program everything here passes through).
 *
 *   slices  every output is .npy or .df3: the frames x depths slices dealt out
 *           cyclically (rank r builds slices r, r + R, r + 2R, ...: a beam
 *           slice costs more the deeper it is, so contiguous blocks would
 *           not balance; a still splits its depths), each rank writing its
 *           own into the one file through MPI-IO at their offsets: nothing
 *           is gathered;
 *   frames  an animation with at least R frames (or --resume) whose
 *           outputs are per-frame files (.vdb, .exr, .png), .npy, .df3: R
 *           contiguous blocks of whole frames, each a frame-range run
 *           with its own list, merged by rank 0 at the end; a .npy or
 *           .df3 beside them is written in place as above;
 *   units   the same outputs with fewer frames than ranks (a still, a
 *           short loop): the slices dealt out as for "slices"; frame f is
 *           written by rank f (its owner: one frame each), which receives
 *           the frame's depths from the ranks that build them, in depth
 *           order (each sends a slice as soon as it is built and keeps a
 *           copy until it is received; as the owner takes them in the
 *           order they are built, few wait at a time);
 *   none    a .npy or .df3 with --resume or --frame-range (they hold
 *           every frame): rank 0 builds it alone.
 *
 * Every rank goes through the frames in order and waits only for slices of
 * the frame it owns, which the others build before any later frame's: the
 * rank waiting on the earliest frame always gets what it waits for, so no
 * two ranks wait on each other. A rank that stops early still sends every
 * slice it owes (as filler) and receives every one it is owed, so that
 * the exchange always completes.
 *
 * Rank 0 creates each shared .npy's temporary (header, full size), every
 * rank opens it (collective), and after the ranks agree rank 0 commits it
 * with its sidecar, or removes it. A .df3 has one scale, the largest
 * luminance of the table: each rank keeps its slices in a scratch file
 * beside the output as it builds them, the ranks agree on the largest
 * peak (a reduction), and then each writes its voxels into every frame's
 * file through MPI-IO; rank 0 commits the files with NAME.inc.
 */
#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#define TMP_NAME_MAX 4200

struct shared_npy {
    const char *path;
    char tmp[TMP_NAME_MAX];
    cli_shared_file *file;
};

struct shared_df3 {
    const char *path;
    FILE *scratch;   /* this rank's slices, in the order built (unlinked) */
    double peak;     /* the largest luminance of this rank's slices, then of all */
};

struct cli_share {
    enum cli_share_kind how;
    size_t begin, end;           /* this rank's frames (frames), or its first
                                    slice and the span's end (every R-th) */
    size_t first, last;          /* slices, units: the span the ranks share */
    size_t frame0;               /* units: the span's first frame (rank 0's) */
    size_t depths;               /* per frame */
    size_t sent, received;       /* units: slices sent to owners, received from builders */
    size_t slice_bytes;          /* of one slice of the outputs */
    uint64_t data_at;            /* where a shared .npy's slice 0 starts */
    struct shared_npy npy[CLI_MAX_OUTPUTS];
    size_t npy_count;
    struct shared_df3 df3[CLI_MAX_OUTPUTS];
    size_t df3_count;
    char token[32];              /* names the .df3 temporaries of this run */
    const char *outputs[CLI_MAX_OUTPUTS]; /* the user's, restored at the end */
    size_t output_count, frame_begin, frame_end;
    int failed;                  /* cli_share_slice failed on this rank */
};

static int is_npy(const char *path) { return ct_path_has_extension(path, ".npy"); }
static int is_df3(const char *path) { return ct_path_has_extension(path, ".df3"); }
/* The outputs that hold every frame in one file (or one scale). */
static int is_whole(const char *path) { return is_npy(path) || is_df3(path); }

enum cli_share_kind cli_share_kind(const struct cli *c, int ranks)
{
    if (ranks < 2 || c->mode == CLI_SLICE) return CLI_SHARE_NONE;  /* plan asks as build would */
    size_t npy = 0, per_frame = 0;
    for (size_t o = 0; o < c->output_count; o++) {
        npy += is_whole(c->outputs[o]);
        per_frame += ct_writer_per_frame(c->outputs[o]) != 0;
    }
    const ct_job *j = &c->job;
    int range = j->frame_begin > 0 || j->frame_end != 0;
    size_t frames = (j->frame_end ? j->frame_end : j->frame_count) - j->frame_begin;
    if (npy == c->output_count && !range) return CLI_SHARE_SLICES;
    if (npy + per_frame != c->output_count) return CLI_SHARE_NONE;
    if (npy && (range || j->resume)) return CLI_SHARE_NONE;  /* a .npy, .df3 needs every frame built */
    if (j->animated && (frames >= (size_t)ranks || j->resume)) return CLI_SHARE_FRAMES;
    if (ct_job_slice_bytes(j) > (size_t)1 << 30) return j->animated ? CLI_SHARE_FRAMES : CLI_SHARE_NONE;
    return CLI_SHARE_UNITS;
}

/* Block r of R near-equal blocks of [begin, end) (frames), counted from
 * the end so that rank 0 has one whenever there is anything. */
static void block(size_t begin, size_t end, size_t r, size_t k, size_t *b, size_t *e)
{
    size_t n = end - begin;
    *b = begin + n - n * (k - r) / k, *e = begin + n - n * (k - r - 1) / k;
}

static size_t ranks(void) { return (size_t)cli_rank_count(); }

/* The rank that builds slice s (slices, units). */
static int builder(const struct cli_share *s, size_t slice) { return (int)((slice - s->first) % ranks()); }

/* The rank that writes frame f (units: fewer frames than ranks). */
static int owner(const struct cli_share *s, size_t frame) { return (int)(frame - s->frame0); }
static int owns(const struct cli_share *s, size_t frame) { return owner(s, frame) == cli_rank(); }

/* This rank's slices, in the order it builds them: from own_first up to
 * own_end, every own_step-th (frames: its frames' every slice). */
static size_t own_first(const struct cli_share *s) { return s->how == CLI_SHARE_FRAMES ? s->begin * s->depths : s->begin; }
static size_t own_end(const struct cli_share *s) { return s->how == CLI_SHARE_FRAMES ? s->end * s->depths : s->end; }
static size_t own_step(const struct cli_share *s) { return s->how == CLI_SHARE_FRAMES ? 1 : ranks(); }

struct cli_share *cli_share_create(void) { return calloc(1, sizeof(struct cli_share)); }
void cli_share_destroy(struct cli_share *s) { free(s); }

int cli_share_runs(const struct cli_share *s)
{
    /* (an owner, rank f < F <= F D, always builds slices of its own) */
    return s->how == CLI_SHARE_NONE ? cli_rank() == 0 : s->begin < s->end;
}

int cli_share_writes(const struct cli_share *s)
{
    return s->npy_count > 0 || s->df3_count > 0 || s->how == CLI_SHARE_UNITS;
}
int cli_share_fetches(const struct cli_share *s) { return s->how == CLI_SHARE_UNITS; }

static FILE *scratch_beside(const char *path)
{
    char name[TMP_NAME_MAX];
    snprintf(name, sizeof name, "%s.scratch.XXXXXX", path);
    int fd = mkstemp(name);
    if (fd >= 0) unlink(name);  /* gone from the directory, whatever happens next */
    return fd >= 0 ? fdopen(fd, "w+b") : NULL;
}

/* Rank 0 makes every .df3's frame files (named by a token it chooses);
 * every rank its scratch file. */
static int open_df3(struct cli *c, struct cli_share *s)
{
    int rc = 0;
    memset(s->token, 0, sizeof s->token);
    if (cli_rank() == 0) snprintf(s->token, sizeof s->token, "mpi%ld", (long)getpid());
    cli_ranks_share_text(s->token, sizeof s->token);
    for (size_t k = 0; k < s->df3_count && !rc; k++) {
        if (cli_rank() == 0 && ct_df3_shared_create(&c->job, s->df3[k].path, s->token) != CT_OK) {
            fprintf(stderr, "caustab: %s\n", cli_library_error());
            rc = CLI_EXIT_IO;
        }
        if (!rc && !(s->df3[k].scratch = scratch_beside(s->df3[k].path))) {
            fprintf(stderr, "caustab: rank %d of %d: %s: cannot create a scratch file beside it\n", cli_rank(),
                    cli_rank_count(), s->df3[k].path);
            rc = CLI_EXIT_IO;
        }
    }
    return cli_ranks_agree(rc, 0);
}

/* Rank 0 makes the temporaries; every rank opens them. */
static int open_shared(struct cli *c, struct cli_share *s)
{
    int rc = 0;
    for (size_t k = 0; k < s->npy_count; k++) {
        struct shared_npy *n = &s->npy[k];
        memset(n->tmp, 0, sizeof n->tmp);
        if (cli_rank() == 0 && !rc && ct_npy_shared_create(&c->job, n->path, n->tmp, sizeof n->tmp) != CT_OK) {
            fprintf(stderr, "caustab: %s\n", cli_library_error());
            memset(n->tmp, 0, sizeof n->tmp);
            rc = CLI_EXIT_IO;
        }
        cli_ranks_share_text(n->tmp, sizeof n->tmp);
        if (!n->tmp[0]) return CLI_EXIT_IO;  /* rank 0 said why; every rank sees the empty name */
        if (cli_shared_open(n->tmp, &n->file) != 0) {
            fprintf(stderr, "caustab: rank %d of %d: %s: cannot open the shared temporary of %s: %s\n", cli_rank(),
                    cli_rank_count(), n->tmp, n->path, cli_shared_error());
            rc = CLI_EXIT_IO;
        }
    }
    return rc ? cli_ranks_agree(rc, 0) : open_df3(c, s);
}

/* units: this rank's job writes the frame it owns, if any (a still's: rank 0). */
static void narrow_to_owned(struct cli *c, const struct cli_share *s)
{
    size_t f = s->frame0 + (size_t)cli_rank();
    if (f * s->depths >= s->last) c->output_count = c->job.output_count = 0;
    else if (c->job.animated) c->job.frame_begin = f, c->job.frame_end = f + 1;
}

int cli_share_begin(struct cli *c, struct cli_share *s)
{
    memset(s, 0, sizeof *s);
    s->how = cli_share_kind(c, cli_rank_count());
    s->output_count = c->output_count;
    memcpy(s->outputs, c->outputs, sizeof s->outputs);
    s->frame_begin = c->job.frame_begin, s->frame_end = c->job.frame_end;
    s->depths = c->job.depth_count;
    s->slice_bytes = ct_job_slice_bytes(&c->job);  /* once: the hooks below run for every slice */
    s->data_at = ct_npy_shared_offset(&c->job, 0);
    if (s->how == CLI_SHARE_NONE) {
        if (cli_rank_count() > 1 && cli_rank() == 0 && !c->quiet)
            fprintf(stderr, "caustab: rank 0 builds this alone (a .npy or .df3 with --resume or --frame-range); "
                    "%d ranks wait\n", cli_rank_count() - 1);
        return 0;
    }
    /* the .npy outputs leave the job: the ranks write them themselves */
    c->output_count = 0;
    for (size_t o = 0; o < s->output_count; o++) {
        if (is_npy(s->outputs[o])) s->npy[s->npy_count++].path = s->outputs[o];
        else if (is_df3(s->outputs[o])) s->df3[s->df3_count++].path = s->outputs[o];
        else c->outputs[c->output_count++] = s->outputs[o];
    }
    c->job.output_count = c->output_count;
    size_t fb = c->job.frame_begin, fe = c->job.frame_end ? c->job.frame_end : c->job.frame_count;
    size_t r = (size_t)cli_rank(), k = ranks();
    if (s->how == CLI_SHARE_FRAMES) {
        block(fb, fe, r, k, &s->begin, &s->end);
        c->job.frame_begin = s->begin, c->job.frame_end = s->end;
    } else {
        s->first = fb * s->depths, s->last = fe * s->depths, s->frame0 = fb;
        s->begin = s->first + r < s->last ? s->first + r : s->last, s->end = s->last;
        c->job.slice_begin = s->begin, c->job.slice_end = s->end, c->job.slice_step = k;
        if (s->how == CLI_SHARE_UNITS) narrow_to_owned(c, s);
    }
    return open_shared(c, s);
}

/* hooks->slice: the slice to its place in every shared .npy and, if
 * another rank writes its frame, to that rank. */
int cli_share_slice(struct cli_share *s, const ct_job *job, size_t frame, size_t depth, const void *values)
{
    size_t bytes = s->slice_bytes, index = frame * job->depth_count + depth;
    uint64_t at = s->data_at + (uint64_t)index * bytes;
    for (size_t k = 0; k < s->npy_count; k++)
        if (cli_shared_write_at(s->npy[k].file, at, values, bytes) != 0) {
            fprintf(stderr, "caustab: rank %d of %d: %s: write failed (frame %zu, depth %zu): %s\n", cli_rank(),
                    cli_rank_count(), s->npy[k].path, frame + 1, depth, cli_shared_error());
            return s->failed = 1;
        }
    for (size_t k = 0; k < s->df3_count; k++) {
        double peak;
        if (ct_df3_peak(job, values, &peak) != CT_OK || fwrite(values, 1, bytes, s->df3[k].scratch) != bytes) {
            fprintf(stderr, "caustab: rank %d of %d: %s: scratch write failed (frame %zu, depth %zu)\n", cli_rank(),
                    cli_rank_count(), s->df3[k].path, frame + 1, depth);
            return s->failed = 1;
        }
        if (peak > s->df3[k].peak) s->df3[k].peak = peak;
    }
    if (s->how != CLI_SHARE_UNITS || owns(s, frame)) return 0;
    if (cli_ranks_send_slice(owner(s, frame), values, bytes) != 0) {
        fprintf(stderr, "caustab: rank %d of %d: out of memory for a slice to send\n", cli_rank(), cli_rank_count());
        return s->failed = 1;
    }
    s->sent++;
    return 0;
}

/* hooks->fetch: a slice of a frame this rank writes, from its builder. */
int cli_share_fetch(struct cli_share *s, const ct_job *job, size_t frame, size_t depth, void *values)
{
    s->received++;
    return cli_ranks_recv_slice(builder(s, frame * job->depth_count + depth), values, s->slice_bytes);
}

/* units, at the end whatever happened: the slices this rank still owes
 * (filler) and those still owed to it (discarded), so that every send and
 * receive of the plan is matched. */
static void settle_exchange(struct cli_share *s)
{
    if (s->how != CLI_SHARE_UNITS) return;
    size_t bytes = s->slice_bytes, d = s->depths, k = 0;
    for (size_t i = s->begin; i < s->end; i += ranks()) {  /* this rank's slices, in the order built */
        if (owns(s, i / d)) continue;
        if (k++ >= s->sent) cli_ranks_send_filler(owner(s, i / d), bytes, 1);
    }
    size_t f = s->frame0 + (size_t)cli_rank();
    void *scratch = NULL;
    for (size_t i = f * d, n = 0; i < f * d + d && i < s->last; i++) {  /* the owned frame's, in depth order */
        if (builder(s, i) == cli_rank() || n++ < s->received) continue;
        if (!scratch && !(scratch = malloc(bytes))) break;  /* nothing better to do: the run fails anyway */
        cli_ranks_recv_slice(builder(s, i), scratch, bytes);
    }
    free(scratch);
    cli_ranks_wait_sends();
}

/* After the ranks: rank 0 checks every frame (sizes, CRC-32s) and merges
 * the ranks' lists into the one list a single process writes. The job id
 * is the same on every rank that built frames (a rank may have none). */
static int merge_lists(const struct cli *c, const struct cli_share *s, const char *job_id)
{
    char id[CT_JOB_ID_LEN + 1] = {0};
    snprintf(id, sizeof id, "%s", job_id);
    cli_ranks_share_text(id, sizeof id);
    if (cli_rank() != 0 || s->frame_begin > 0 || (s->frame_end && s->frame_end < c->job.frame_count))
        return 0;  /* a --frame-range of a farm stays a range list */
    for (size_t o = 0; o < c->output_count; o++)
        if (!is_whole(c->outputs[o]) && ct_frames_merge(c->outputs[o], id, c->job.frame_count) != CT_OK)
            return fprintf(stderr, "caustab: %s\n", cli_library_error()), CLI_EXIT_IO;
    return 0;
}

/* A .df3's second pass (collective): the agreed peak, then frame by frame
 * (each file opened by every rank) this rank's slices, from its scratch
 * file, as voxels at their places. */
static int write_df3(const struct cli *c, struct cli_share *s, struct shared_df3 *d)
{
    const ct_job *j = &c->job;
    cli_ranks_max(&d->peak);
    size_t bytes = ct_job_slice_bytes(j), vbytes = ct_df3_voxel_bytes(j), depths = j->depth_count;
    unsigned char *slice = malloc(bytes), *voxels = malloc(vbytes);
    int rc = slice && voxels && fseek(d->scratch, 0, SEEK_SET) == 0 ? 0 : CLI_EXIT_IO;
    size_t next = own_first(s);  /* this rank's next slice */
    for (size_t f = 0; f < j->frame_count; f++) {
        char tmp[TMP_NAME_MAX];
        uint64_t at;
        cli_shared_file *file = NULL;
        if (ct_df3_shared_place(j, d->path, s->token, f * depths, tmp, sizeof tmp, &at) != CT_OK ||
            cli_shared_open(tmp, &file) != 0) {
            rc = CLI_EXIT_IO;
            break;  /* every rank: the open is agreed */
        }
        for (; !rc && next < own_end(s) && next / depths == f; next += own_step(s)) {
            if (fread(slice, 1, bytes, d->scratch) != bytes || ct_df3_voxels(j, slice, d->peak, voxels) != CT_OK ||
                ct_df3_shared_place(j, d->path, s->token, next, tmp, sizeof tmp, &at) != CT_OK ||
                cli_shared_write_at(file, at, voxels, vbytes) != 0)
                rc = CLI_EXIT_IO;
        }
        if (cli_shared_close(file) != 0) rc = CLI_EXIT_IO;
    }
    if (rc) fprintf(stderr, "caustab: rank %d of %d: %s: write failed: %s\n", cli_rank(), cli_rank_count(), d->path,
                    cli_shared_error());
    free(slice), free(voxels);
    return cli_ranks_agree(rc, 0);
}

/* Every .df3: its voxels, then rank 0 commits the files or removes them. */
static int commit_df3(struct cli *c, struct cli_share *s, int rc, double wavelength, const ct_beam_refinement *refinement)
{
    for (size_t k = 0; k < s->df3_count; k++) {
        struct shared_df3 *d = &s->df3[k];
        if (!rc) rc = write_df3(c, s, d);
        ct_job_result built = {.wavelength = wavelength, .refinement = *refinement};
        if (cli_rank() == 0 && !rc && ct_df3_shared_commit(&c->job, &built, d->path, s->token, d->peak) != CT_OK) {
            fprintf(stderr, "caustab: %s\n", cli_library_error());
            rc = CLI_EXIT_IO;
        }
        rc = cli_ranks_agree(rc, 0);
    }
    for (size_t k = 0; k < s->df3_count; k++) {
        if (s->df3[k].scratch) fclose(s->df3[k].scratch);
        if (cli_rank() == 0 && rc) ct_df3_shared_discard(&c->job, s->df3[k].path, s->token);
    }
    return rc;
}

/* The default beam's refinement as text, for the sidecar of a shared
 * table (every rank that built chose the same): "" for none. */
static void refinement_text(const ct_beam_refinement *r, char *out, size_t size)
{
    out[0] = 0;
    if (!r->rays) return;
    int k = snprintf(out, size, "%a %zu %a %a %zu %a %a %d %zu", r->tolerance, r->rays, r->rays_from, r->rays_to,
                     r->disk_resolve, r->finer_from, r->finer_to, r->capped, r->probes);
    for (size_t p = 0; p < r->probes && k > 0 && (size_t)k < size; p++)
        k += snprintf(out + k, size - (size_t)k, " %a %a %a %d", r->depth[p], r->cells[p], r->disk[p], r->disk_order[p]);
}

static void refinement_of(const char *text, ct_beam_refinement *r)
{
    memset(r, 0, sizeof *r);
    int used = 0;
    if (sscanf(text, "%la %zu %la %la %zu %la %la %d %zu%n", &r->tolerance, &r->rays, &r->rays_from, &r->rays_to,
               &r->disk_resolve, &r->finer_from, &r->finer_to, &r->capped, &r->probes, &used) != 9 ||
        r->probes > CT_REFINE_PROBES) {
        memset(r, 0, sizeof *r);
        return;
    }
    for (size_t p = 0; p < r->probes; p++) {
        int more = 0;
        if (sscanf(text + used, " %la %la %la %d%n", &r->depth[p], &r->cells[p], &r->disk[p], &r->disk_order[p],
                   &more) != 4) {
            memset(r, 0, sizeof *r);
            return;
        }
        used += more;
    }
}

/* Rank 0 commits every shared .npy with its sidecar (the wavelength: of
 * any rank that built, all choose the same), or removes them. */
static int commit_shared(struct cli *c, struct cli_share *s, int rc, const ct_job_result *res, int ran)
{
    char wavelength[64] = {0}, stats[160] = {0}, refinement[1024] = {0};
    if (ran && !rc) refinement_text(&res->refinement, refinement, sizeof refinement);
    if (ran && !rc) {
        snprintf(wavelength, sizeof wavelength, "%a", res->wavelength);
        snprintf(stats, sizeof stats, "%a %a %zu %a", res->stats.rms_height, res->stats.rms_slope, res->stats.modes,
                 res->shadow_onset_deg);
    }
    cli_ranks_share_text(wavelength, sizeof wavelength);
    /* the sea as built and where its shadows begin, for the sidecar (every rank builds the same) */
    cli_ranks_share_text(stats, sizeof stats);
    cli_ranks_share_text(refinement, sizeof refinement);
    ct_job_result built = {.wavelength = strtod(wavelength, NULL)};
    refinement_of(refinement, &built.refinement);
    if (sscanf(stats, "%la %la %zu %la", &built.stats.rms_height, &built.stats.rms_slope, &built.stats.modes,
               &built.shadow_onset_deg) != 4)
        memset(&built.stats, 0, sizeof built.stats), built.shadow_onset_deg = NAN;
    rc = commit_df3(c, s, rc, built.wavelength, &built.refinement);
    for (size_t k = 0; k < s->npy_count && cli_rank() == 0; k++) {
        if (!rc && ct_npy_shared_commit(&c->job, &built, s->npy[k].tmp, s->npy[k].path) != CT_OK) {
            fprintf(stderr, "caustab: %s\n", cli_library_error());
            rc = CLI_EXIT_IO;
        }
        if (rc) unlink(s->npy[k].tmp);
    }
    return cli_ranks_agree(rc, 0);
}

/* The slowest writer by its index among the user's outputs. */
static void renumber_outputs(const struct cli *c, const struct cli_share *s, ct_job_result *res)
{
    if (!c->job.output_count) {
        res->slowest_output_seconds = 0;
        return;
    }
    for (size_t o = 0; o < s->output_count; o++)
        if (s->outputs[o] == c->outputs[res->slowest_output]) res->slowest_output = o;
}

int cli_share_end(struct cli *c, struct cli_share *s, int rc, int stopped, ct_job_result *res)
{
    if (s->how != CLI_SHARE_NONE && cli_share_runs(s) && !rc) renumber_outputs(c, s, res);
    if (s->failed) cli_ranks_stop_others();
    settle_exchange(s);
    for (size_t k = 0; k < s->npy_count; k++)
        if (s->npy[k].file && cli_shared_close(s->npy[k].file) != 0 && !rc) {
            fprintf(stderr, "caustab: rank %d of %d: %s: write failed at close: %s\n", cli_rank(), cli_rank_count(),
                    s->npy[k].path, cli_shared_error());
            rc = CLI_EXIT_IO;
        }
    rc = cli_ranks_agree(rc, stopped);
    int ran = cli_share_runs(s);
    /* the user's job again: outputs, frames and no slice range */
    memcpy(c->outputs, s->outputs, sizeof s->outputs);
    c->output_count = c->job.output_count = s->output_count;
    c->job.frame_begin = s->frame_begin, c->job.frame_end = s->frame_end;
    c->job.slice_begin = c->job.slice_end = 0;
    if (s->how == CLI_SHARE_NONE) return rc;
    if (s->npy_count || s->df3_count) rc = commit_shared(c, s, rc, res, ran);
    if (!rc && c->job.animated && s->npy_count + s->df3_count < s->output_count)
        rc = cli_ranks_agree(merge_lists(c, s, ran ? res->job_id : ""), 0);
    return rc;
}

void cli_share_describe(const struct cli *c, const struct cli_share *s, FILE *fp)
{
    if (s->how == CLI_SHARE_NONE) return;
    if (s->how == CLI_SHARE_FRAMES)
        fprintf(fp, "caustab: %d ranks built frames %zu-%zu (the summary above: rank 0's, frames %zu-%zu)\n",
                cli_rank_count(), s->frame_begin + 1, s->frame_end ? s->frame_end : c->job.frame_count, s->begin + 1,
                s->end);
    else
        fprintf(fp, "caustab: %d ranks built slices %zu-%zu, every %d-th each (the summary above: rank 0's, from "
                "slice %zu)%s\n", cli_rank_count(), s->first + 1, s->last, cli_rank_count(), s->begin + 1,
                s->how == CLI_SHARE_UNITS ? "; each frame written by one rank" : "");
}
