/*
 * src/cli/mpi/ranks.c -- the ranks of build/caustab-mpi (Open MPI): the same
 * command line, each rank building its share of an animation's frames.
 * Only the main thread calls MPI (MPI_THREAD_FUNNELED): the library's
 * threads never do.
 *
 * A rank that fails sends a one-int message (tag STOP) to every other
 * rank; the others see it when they poll between slices and stop as on
 * SIGINT, keeping the frames they completed. At the end all ranks agree
 * on one exit status (MPI_Allreduce of the status of the ranks that
 * failed by themselves), and drain any stop message not yet received.
 * A .npy they share is written through MPI-IO, each rank its slices.
 */
#define _POSIX_C_SOURCE 200809L
#include "../cli.h"

#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { TAG_STOP = 17, TAG_SLICE = 18 };

static int rank, ranks = 1, stopped_seen;

int cli_ranks_init(int *argc, char ***argv)
{
    int provided;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    return ranks;
}

int cli_rank(void) { return rank; }
int cli_rank_count(void) { return ranks; }

void cli_ranks_stop_others(void)
{
    static int one = 1;
    for (int r = 0; r < ranks; r++) {
        if (r == rank) continue;
        MPI_Request req;
        MPI_Isend(&one, 1, MPI_INT, r, TAG_STOP, MPI_COMM_WORLD, &req);
        MPI_Request_free(&req);  /* one int: sent eagerly, nothing to wait for */
    }
}

int cli_ranks_stopped(void)
{
    if (stopped_seen) return 1;
    int flag = 0;
    MPI_Iprobe(MPI_ANY_SOURCE, TAG_STOP, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
    return stopped_seen = flag;
}

int cli_ranks_agree(int status, int stopped)
{
    int mine = stopped ? 0 : status, worst = 0, any = status != 0;
    MPI_Allreduce(&mine, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Barrier(MPI_COMM_WORLD);
    for (int flag = 1; flag;) {  /* stop messages not yet received */
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_STOP, MPI_COMM_WORLD, &flag, &st);
        int v;
        if (flag) MPI_Recv(&v, 1, MPI_INT, st.MPI_SOURCE, TAG_STOP, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
    return worst ? worst : any ? CLI_EXIT_IO : 0;
}

void cli_ranks_share_text(char *buf, size_t size)
{
    /* bytewise maximum: the text wins over the zeros of ranks without it */
    MPI_Allreduce(MPI_IN_PLACE, buf, (int)size, MPI_UNSIGNED_CHAR, MPI_MAX, MPI_COMM_WORLD);
}

void cli_ranks_max(double *v) { MPI_Allreduce(MPI_IN_PLACE, v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD); }

void cli_ranks_finish(void) { MPI_Finalize(); }

/* ---------------------------------------------------------- MPI-IO */

struct cli_shared_file { MPI_File fh; };

static char shared_error[MPI_MAX_ERROR_STRING];

/* MPI's words for what went wrong, kept for cli_shared_error(). */
static int failed(int code)
{
    int len = 0;
    if (MPI_Error_string(code, shared_error, &len) != MPI_SUCCESS) snprintf(shared_error, sizeof shared_error, "MPI error %d", code);
    return -1;
}

const char *cli_shared_error(void) { return shared_error; }

int cli_shared_open(const char *path, cli_shared_file **out)
{
    cli_shared_file *f = malloc(sizeof *f);
    MPI_File fh;
    int code = MPI_File_open(MPI_COMM_WORLD, path, MPI_MODE_WRONLY, MPI_INFO_NULL, &fh), opened = code == MPI_SUCCESS;
    if (!opened) failed(code);
    int ok = opened && f, all;
    /* the open is collective but may fail on some ranks only; a handle
     * opened where another rank failed is left open (the run ends with an
     * error): closing it is collective too and would wait for that rank */
    MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    *out = NULL;
    if (all) return f->fh = fh, *out = f, 0;
    (void)opened;
    free(f);
    return -1;
}

int cli_shared_write_at(cli_shared_file *f, uint64_t offset, const void *data, size_t bytes)
{
    enum { CHUNK = 1 << 30 };  /* MPI counts are ints */
    for (const char *p = data; bytes;) {
        int n = bytes > CHUNK ? CHUNK : (int)bytes;
        MPI_Status st;
        int code = MPI_File_write_at(f->fh, (MPI_Offset)offset, p, n, MPI_BYTE, &st), done = 0;
        if (code != MPI_SUCCESS) return failed(code);
        /* Open MPI's ompio reports a failed pwrite (a full disk) as a short
         * count, not as an error */
        if (MPI_Get_count(&st, MPI_BYTE, &done) != MPI_SUCCESS || done != n) {
            snprintf(shared_error, sizeof shared_error, "%d of %d bytes written (is the disk full?)", done, n);
            return -1;
        }
        p += n, bytes -= (size_t)n, offset += (uint64_t)n;
    }
    return 0;
}

int cli_shared_close(cli_shared_file *f)
{
    int code = MPI_File_close(&f->fh), rc = code == MPI_SUCCESS ? 0 : failed(code);
    free(f);
    return rc;
}

/* ---------------------------------------------------- slices between ranks */

struct pending { MPI_Request req; void *copy; };
static struct pending *pending;
static size_t pending_count, pending_capacity;
static void *filler;  /* zeros, the one buffer of every filler send */

/* Frees the copies of the sends already received. */
static void reap(void)
{
    size_t kept = 0;
    for (size_t i = 0; i < pending_count; i++) {
        int done = 0;
        MPI_Test(&pending[i].req, &done, MPI_STATUS_IGNORE);
        if (done) free(pending[i].copy);
        else pending[kept++] = pending[i];
    }
    pending_count = kept;
}

static int post(int to, void *buf, void *copy, size_t bytes)
{
    reap();
    if (pending_count == pending_capacity) {
        size_t cap = pending_capacity ? 2 * pending_capacity : 64;
        struct pending *p = realloc(pending, cap * sizeof *p);
        if (!p) return -1;
        pending = p, pending_capacity = cap;
    }
    struct pending *p = &pending[pending_count++];
    p->copy = copy;
    MPI_Isend(buf, (int)bytes, MPI_BYTE, to, TAG_SLICE, MPI_COMM_WORLD, &p->req);
    return 0;
}

int cli_ranks_send_slice(int to, const void *data, size_t bytes)
{
    void *copy = malloc(bytes);
    if (!copy) return -1;
    memcpy(copy, data, bytes);
    if (post(to, copy, copy, bytes) == 0) return 0;
    free(copy);
    return -1;
}

void cli_ranks_send_filler(int to, size_t bytes, size_t count)
{
    if (!filler && !(filler = calloc(1, bytes))) return;  /* the run fails anyway; nothing better to do */
    for (size_t i = 0; i < count; i++) post(to, filler, NULL, bytes);
}

/* Waits for req without spinning: Open MPI's blocking calls poll at full
 * speed, which on a node with as many ranks as cores takes the core of
 * the very rank that is building the slice waited for. */
static int wait_gently(MPI_Request *req)
{
    for (int done = 0;;) {
        if (MPI_Test(req, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) return -1;
        if (done) return 0;
        nanosleep(&(struct timespec){.tv_nsec = 200000}, NULL);
    }
}

int cli_ranks_recv_slice(int from, void *data, size_t bytes)
{
    MPI_Request req;
    if (MPI_Irecv(data, (int)bytes, MPI_BYTE, from, TAG_SLICE, MPI_COMM_WORLD, &req) != MPI_SUCCESS) return -1;
    return wait_gently(&req);
}

void cli_ranks_wait_sends(void)
{
    for (size_t i = 0; i < pending_count; i++) {
        wait_gently(&pending[i].req);
        free(pending[i].copy);
    }
    free(pending), free(filler);
    pending = NULL, filler = NULL;
    pending_count = pending_capacity = 0;
}
