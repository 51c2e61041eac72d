/*
 * cli_ranks.c -- the one-process run: rank 0 of 1, nothing to agree on.
 * build/caustab-mpi links src/cli/mpi/ranks.c instead.
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <stdlib.h>
#include <unistd.h>

/* glibc's malloc on transparent huge pages for the commands that build: on
 * this project's machines (VMs) the first touch of a 4 KiB page costs ~9 us
 * and of a 2 MiB page ~0.1 ms, and a build touches hundreds of MiB it
 * mallocs (OpenVDB's leaves, the encoders' buffers, FFTW's): measured, a
 * 64-depth 512^2 build 7.5% faster with .npy, 13.5% with all five formats,
 * 15% with .vdb (whole processes, A/B pairs). glibc reads its tunables
 * only when a program starts, so the process starts itself once more with
 * GLIBC_TUNABLES=glibc.malloc.hugetlb=1 -- unless GLIBC_TUNABLES is set
 * (the user's choice, and what stops a second exec) or valgrind runs the
 * process (/proc/self/exe would be valgrind's). If the exec fails, the
 * run goes on as it is. */
static void start_on_huge_pages(int argc, char **argv)
{
    if (argc < 2 || (strcmp(argv[1], "build") != 0 && strcmp(argv[1], "slice") != 0)) return;
    const char *preload = getenv("LD_PRELOAD");
    if (getenv("GLIBC_TUNABLES") || (preload && strstr(preload, "vgpreload"))) return;
    if (setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) != 0) return;
    execv("/proc/self/exe", argv);
    unsetenv("GLIBC_TUNABLES");
}

int cli_ranks_init(int *argc, char ***argv)
{
    start_on_huge_pages(*argc, *argv);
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

/* One process: the shared file is an ordinary one. */
struct cli_shared_file { int fd; };

const char *cli_shared_error(void) { return strerror(errno); }

int cli_shared_open(const char *path, cli_shared_file **out)
{
    *out = malloc(sizeof **out);
    if (!*out) return -1;
    if (((*out)->fd = open(path, O_WRONLY)) >= 0) return 0;
    free(*out);
    *out = NULL;
    return -1;
}

int cli_shared_write_at(cli_shared_file *f, uint64_t offset, const void *data, size_t bytes)
{
    for (const char *p = data; bytes;) {
        ssize_t n = pwrite(f->fd, p, bytes, (off_t)offset);
        if (n <= 0) return -1;
        p += n, bytes -= (size_t)n, offset += (uint64_t)n;
    }
    return 0;
}

int cli_shared_close(cli_shared_file *f)
{
    int rc = close(f->fd);
    free(f);
    return rc;
}

/* One process has no other rank to send to or receive from. */
int cli_ranks_send_slice(int to, const void *data, size_t bytes) { (void)to, (void)data, (void)bytes; return -1; }
void cli_ranks_send_filler(int to, size_t bytes, size_t count) { (void)to, (void)bytes, (void)count; }
int cli_ranks_recv_slice(int from, void *data, size_t bytes) { (void)from, (void)data, (void)bytes; return -1; }
void cli_ranks_wait_sends(void) {}
void cli_ranks_max(double *v) { (void)v; }
