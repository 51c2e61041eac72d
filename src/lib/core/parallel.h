/*
 * core/parallel.h -- the library's threads and clock (parallel.c; not
 * installed).
 */
#ifndef CT_CORE_PARALLEL_H
#define CT_CORE_PARALLEL_H

#include <stddef.h>

/* fn(ctx, begin, end) over [0, count) in at most threads contiguous parts
 * at once, the calling thread taking the first. Each index is computed by
 * the same code whatever the split, and a thread that cannot start has its
 * part run here: no failure, no change of any value. */
typedef void (*ct_range_fn)(void *ctx, size_t begin, size_t end);
void ct_parallel_for(int threads, size_t count, ct_range_fn fn, void *ctx);
/* Seconds on the monotonic clock: the library's timings. */
double ct_wall_seconds(void);

#endif
