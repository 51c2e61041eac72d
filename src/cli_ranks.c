/*
 * cli_ranks.c -- the one-process run: rank 0 of 1, nothing to agree on.
 * build/caustab-mpi links src/mpi/ranks.c instead.
 */
#include "cli.h"

int cli_ranks_init(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    return 1;
}

int cli_rank(void) { return 0; }
int cli_rank_count(void) { return 1; }
void cli_ranks_stop_others(void) {}
int cli_ranks_stopped(void) { return 0; }

int cli_ranks_agree(int status, int stopped)
{
    (void)stopped;
    return status;
}

void cli_ranks_share_text(char *buf, size_t size) { (void)buf, (void)size; }

void cli_ranks_finish(void) {}
