/*
 * stack.c -- the depth stack: every depth of one screen, delivered in order.
 *
 * Worker threads claim depths in increasing order and compute each slice
 * into a slot of a ring (two slots per worker); depth d may only use slot
 * d mod slots after depth d - slots has been delivered from it, so a fast
 * worker cannot overtake a slow one. The calling thread hands the slots to
 * the callback strictly in depth order and frees them. A slice
 * is computed by the same code whichever thread runs it, so the output is
 * bitwise identical for any thread count. Colour tables have one
 * propagator per channel: each compute thread makes a slice of every
 * channel and interleaves them [y][x][channel]. The calling thread only
 * delivers, so even with one compute thread the writers' I/O overlaps the
 * transforms (at N = 512 writing a slice costs more than computing it on
 * this machine kind). Memory: 2 x threads slices plus one workspace per
 * compute thread; the table itself is never held.
 */
#define _POSIX_C_SOURCE 200809L
#include "core/parallel.h"
#include "stack/timed.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>

enum slot_state { SLOT_FREE, SLOT_BUSY, SLOT_READY };

struct slot {
    void *slice;
    size_t index;   /* depth held when READY */
    size_t expect;  /* depth the slot takes next: claims must not overtake */
    enum slot_state state;
};

struct run {
    const ct_propagator *const *props;
    size_t channels;
    const double *z;
    size_t count, next, nslots;
    struct slot *slots;
    int stop;
    double compute_seconds; /* summed over the compute threads */
    ct_status failed;       /* a slice that could not be computed (first) */
    char message[512];      /* its ct_last_error(), from the worker's thread */
    pthread_mutex_t lock;
    pthread_cond_t ready, freed;
};

/* One compute thread's tools: a workspace per channel and, for colour, one
 * slice per channel before they are interleaved. */
struct worker {
    struct run *run;
    ct_workspace *ws[CT_MAX_CHANNELS];
    void *part[CT_MAX_CHANNELS];
    pthread_t thread;
    int started;
};

static ct_status worker_init(struct worker *w, const ct_propagator *const *props, size_t channels)
{
    for (size_t c = 0; c < channels; c++) {
        CT_TRY(ct_workspace_create(props[c], &w->ws[c]));
        if (channels > 1 && !(w->part[c] = malloc(ct_propagator_slice_bytes(props[c]))))
            CT_FAIL(CT_ENOMEM, "depth stack: out of memory");
    }
    return CT_OK;
}

static void worker_free(struct worker *w)
{
    for (size_t c = 0; c < CT_MAX_CHANNELS; c++) {
        ct_workspace_destroy(w->ws[c]);
        free(w->part[c]);
    }
}

/* Slice at depth z of every channel into out, interleaved. */
static ct_status compute(const ct_propagator *const *props, size_t channels, struct worker *w, double z, void *out)
{
    if (channels == 1) return ct_propagator_intensity(props[0], z, w->ws[0], out);
    for (size_t c = 0; c < channels; c++) CT_TRY(ct_propagator_intensity(props[c], z, w->ws[c], w->part[c]));
    size_t nn = ct_propagator_size(props[0]) * ct_propagator_size(props[0]);
    if (ct_propagator_precision(props[0]) == CT_DOUBLE) {
        double *o = out;
        for (size_t c = 0; c < channels; c++)
            for (size_t i = 0; i < nn; i++) o[i * channels + c] = ((const double *)w->part[c])[i];
    } else {
        float *o = out;
        for (size_t c = 0; c < channels; c++)
            for (size_t i = 0; i < nn; i++) o[i * channels + c] = ((const float *)w->part[c])[i];
    }
    return CT_OK;
}


static void *worker_main(void *arg)
{
    struct worker *w = arg;
    struct run *r = w->run;
    pthread_mutex_lock(&r->lock);
    while (!r->stop && r->next < r->count) {
        size_t idx = r->next++;
        struct slot *s = &r->slots[idx % r->nslots];
        while (!r->stop && !(s->state == SLOT_FREE && s->expect == idx))
            pthread_cond_wait(&r->freed, &r->lock);
        if (r->stop) break;
        s->state = SLOT_BUSY;
        pthread_mutex_unlock(&r->lock);
        double t0 = ct_wall_seconds();
        ct_status st = compute(r->props, r->channels, w, r->z[idx], s->slice);
        double dt = ct_wall_seconds() - t0;
        pthread_mutex_lock(&r->lock);
        r->compute_seconds += dt;
        if (st != CT_OK && r->failed == CT_OK) {
            r->failed = st;
            snprintf(r->message, sizeof r->message, "%s", ct_last_error());
        }
        s->index = idx;
        s->state = SLOT_READY;
        pthread_cond_broadcast(&r->ready);
    }
    pthread_mutex_unlock(&r->lock);
    return NULL;
}

static ct_status deliver(struct run *r, ct_slice_fn fn, void *user)
{
    ct_status st = CT_OK;
    for (size_t d = 0; d < r->count && st == CT_OK; d++) {
        struct slot *s = &r->slots[d % r->nslots];
        pthread_mutex_lock(&r->lock);
        while (!(s->state == SLOT_READY && s->index == d) && !r->failed) pthread_cond_wait(&r->ready, &r->lock);
        ct_status failed = r->failed;
        pthread_mutex_unlock(&r->lock);
        if (failed != CT_OK)
            st = ct_fail(failed, "%s", r->message);  /* r->message is set once, before failed */
        else if (fn(user, d, r->z[d], s->slice) != 0)
            st = ct_fail(CT_ECANCELED, "depth stack stopped by its consumer at depth %zu", d);
        pthread_mutex_lock(&r->lock);
        s->state = SLOT_FREE;
        s->expect = d + r->nslots;
        if (st != CT_OK) r->stop = 1;
        pthread_cond_broadcast(&r->freed);
        pthread_mutex_unlock(&r->lock);
    }
    return st;
}

static ct_status run_serial(const ct_propagator *const *props, size_t channels, const double *z, size_t count,
                            ct_slice_fn fn, void *user, double *compute_seconds)
{
    struct worker w = {0};
    ct_status st = worker_init(&w, props, channels);
    void *slice = st == CT_OK ? malloc(channels * ct_propagator_slice_bytes(props[0])) : NULL;
    if (st == CT_OK && !slice) st = ct_fail(CT_ENOMEM, "depth slice: out of memory");
    for (size_t d = 0; d < count && st == CT_OK; d++) {
        double t0 = ct_wall_seconds();
        st = compute(props, channels, &w, z[d], slice);
        *compute_seconds += ct_wall_seconds() - t0;
        if (st == CT_OK && fn(user, d, z[d], slice) != 0)
            st = ct_fail(CT_ECANCELED, "depth stack stopped by its consumer at depth %zu", d);
    }
    free(slice);
    worker_free(&w);
    return st;
}

static ct_status run_threads(const ct_propagator *const *props, size_t channels, const double *z, size_t count,
                             int threads, ct_slice_fn fn, void *user, double *compute_seconds)
{
    struct run r = {.props = props, .channels = channels, .z = z, .count = count, .nslots = 2 * (size_t)threads};
    struct worker *w = calloc((size_t)threads, sizeof *w);
    r.slots = calloc(r.nslots, sizeof *r.slots);
    ct_status st = (w && r.slots) ? CT_OK : ct_fail(CT_ENOMEM, "depth stack: out of memory");
    for (size_t i = 0; st == CT_OK && i < r.nslots; i++) {
        r.slots[i].expect = i;
        if (!(r.slots[i].slice = malloc(channels * ct_propagator_slice_bytes(props[0]))))
            st = ct_fail(CT_ENOMEM, "depth stack slots: out of memory");
    }
    for (int t = 0; st == CT_OK && t < threads; t++) st = worker_init(&w[t], props, channels);
    pthread_mutex_init(&r.lock, NULL);
    pthread_cond_init(&r.ready, NULL);
    pthread_cond_init(&r.freed, NULL);
    for (int t = 0; st == CT_OK && t < threads; t++) {
        w[t].run = &r;
        if (pthread_create(&w[t].thread, NULL, worker_main, &w[t]) != 0)
            st = ct_fail(CT_ETHREAD, "could not start depth thread %d of %d", t + 1, threads);
        else
            w[t].started = 1;
    }
    if (st == CT_OK) st = deliver(&r, fn, user);
    pthread_mutex_lock(&r.lock);
    r.stop = 1;
    pthread_cond_broadcast(&r.freed);
    pthread_mutex_unlock(&r.lock);
    for (int t = 0; w && t < threads; t++) {
        if (w[t].started) pthread_join(w[t].thread, NULL);
        worker_free(&w[t]);
    }
    *compute_seconds += r.compute_seconds;  /* every thread joined: final */
    for (size_t i = 0; r.slots && i < r.nslots; i++) free(r.slots[i].slice);
    pthread_mutex_destroy(&r.lock);
    pthread_cond_destroy(&r.ready);
    pthread_cond_destroy(&r.freed);
    free(r.slots);
    free(w);
    return st;
}

ct_status ct_stack_run_timed(const ct_propagator *const *props, size_t channels, const double *z, size_t count,
                             int threads, ct_slice_fn fn, void *user, double *compute_seconds)
{
    if (threads < 1 || threads > CT_MAX_THREADS)
        CT_FAIL(CT_EINVAL, "threads %d: accepted 1 .. %d", threads, CT_MAX_THREADS);
    if (channels < 1 || channels > CT_MAX_CHANNELS)
        CT_FAIL(CT_EINVAL, "%zu channels: accepted 1 .. %d", channels, CT_MAX_CHANNELS);
    for (size_t c = 1; c < channels; c++)
        if (ct_propagator_size(props[c]) != ct_propagator_size(props[0]) ||
            ct_propagator_precision(props[c]) != ct_propagator_precision(props[0]))
            CT_FAIL(CT_EINVAL, "channel %zu: its propagator's size or precision differs from channel 0's", c);
    for (size_t d = 0; d < count; d++)
        if (!isfinite(z[d])) CT_FAIL(CT_EINVAL, "depth %zu is not finite", d);
    if ((size_t)threads > count) threads = (int)(count ? count : 1);
    if (count == 1) return run_serial(props, channels, z, count, fn, user, compute_seconds);  /* nothing to overlap */
    return run_threads(props, channels, z, count, threads, fn, user, compute_seconds);
}

ct_status ct_stack_run_channels(const ct_propagator *const *props, size_t channels, const double *z, size_t count,
                                int threads, ct_slice_fn fn, void *user)
{
    double seconds = 0;
    return ct_stack_run_timed(props, channels, z, count, threads, fn, user, &seconds);
}

ct_status ct_stack_run(const ct_propagator *p, const double *z, size_t count, int threads, ct_slice_fn fn, void *user)
{
    return ct_stack_run_channels(&p, 1, z, count, threads, fn, user);
}
