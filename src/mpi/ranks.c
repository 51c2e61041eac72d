/*
 * src/mpi/ranks.c -- the ranks of build/caustab-mpi (Open MPI): the same
 * command line, each rank building its share of an animation's frames.
 * Only the main thread calls MPI (MPI_THREAD_FUNNELED): the library's
 * threads never do.
 *
 * A rank that fails sends a one-int message (tag STOP) to every other
 * rank; the others see it when they poll between slices and stop as on
 * SIGINT, keeping the frames they completed. At the end all ranks agree
 * on one exit status (MPI_Allreduce of the status of the ranks that
 * failed by themselves), and drain any stop message not yet received.
 */
#include "../cli.h"

#include <mpi.h>

enum { TAG_STOP = 17 };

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

void cli_ranks_finish(void) { MPI_Finalize(); }
