/*
 * parallel.c -- a parallel for over an index range, for the set-up loops
 * (synthesizing the ocean's modes and its frames) that ran on one thread
 * while the depth stack's threads waited for them; and the one clock the
 * library's timings read.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/parallel.h"
#include "caustab/core.h"  /* CT_MAX_THREADS */

#include <pthread.h>
#include <time.h>

struct part {
    ct_range_fn fn;
    void *ctx;
    size_t begin, end;
    pthread_t thread;
};

static void *part_main(void *arg)
{
    struct part *p = arg;
    p->fn(p->ctx, p->begin, p->end);
    return NULL;
}

void ct_parallel_for(int threads, size_t count, ct_range_fn fn, void *ctx)
{
    if (threads > CT_MAX_THREADS) threads = CT_MAX_THREADS;
    if (threads <= 1 || count < 2) {
        fn(ctx, 0, count);
        return;
    }
    if ((size_t)threads > count) threads = (int)count;
    struct part parts[CT_MAX_THREADS];
    int started[CT_MAX_THREADS] = {0};
    for (int t = 0; t < threads; t++)
        parts[t] = (struct part){fn, ctx, count * (size_t)t / (size_t)threads, count * (size_t)(t + 1) / (size_t)threads, 0};
    for (int t = 1; t < threads; t++) started[t] = pthread_create(&parts[t].thread, NULL, part_main, &parts[t]) == 0;
    fn(ctx, parts[0].begin, parts[0].end);
    for (int t = 1; t < threads; t++) {
        if (started[t]) pthread_join(parts[t].thread, NULL);
        else fn(ctx, parts[t].begin, parts[t].end);  /* no thread: the same work here */
    }
}

double ct_wall_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
