/*
 * encoder.c -- the writers' encoding on threads of its own.
 *
 * Compressing a slice (PNG's zlib, EXR's) costs more than computing it, and
 * a writer called on the one delivering thread made every run as slow as
 * the sum of its encoders. Here each delivered slice is copied into a slot
 * of a ring; encoding threads take queued slots oldest first and encode
 * every output that can (writer.h: encode), and the submitting thread
 * writes the encoded slots strictly in order (slice_encoded), so each
 * writer still sees its slices in order. Outputs that cannot encode apart
 * (.npy, .df3, .vdb: one file holds many slices) are written at submit
 * time. Slot s is reused only once its slice is written: memory is the
 * ring, slots x (slice + each output's encoding).
 */
#define _POSIX_C_SOURCE 200809L
#include "io/encoder.h"
#include "core/parallel.h"
#include "io/blob.h"
#include "io/writer.h"
#include "core/base.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

enum slot_state { SLOT_FREE, SLOT_QUEUED, SLOT_ENCODING, SLOT_DONE };

struct slot {
    enum slot_state state;
    size_t seq, frame, depth;
    void *slice;
    int *encode;          /* per writer: encode this slot for it */
    ct_blob *blobs;       /* per writer */
    double *seconds;      /* per writer: time spent encoding */
    ct_status status;     /* the first encoding that failed */
    char message[512];
};

struct ct_encoder {
    ct_writer *const *writers;
    size_t writer_count, slot_count, slice_bytes;
    struct slot *slots;
    size_t submitted, written;  /* sequence numbers: slot of seq s is s % slot_count */
    pthread_t *threads;
    int thread_count, started, stop;
    pthread_mutex_t lock;
    pthread_cond_t work, done;
};

/* The queued slot with the lowest sequence number, or NULL. Called locked. */
static struct slot *oldest_queued(ct_encoder *e)
{
    struct slot *best = NULL;
    for (size_t i = 0; i < e->slot_count; i++)
        if (e->slots[i].state == SLOT_QUEUED && (!best || e->slots[i].seq < best->seq)) best = &e->slots[i];
    return best;
}

static void encode_slot(ct_encoder *e, struct slot *s)
{
    for (size_t o = 0; o < e->writer_count; o++) {
        if (!s->encode[o]) continue;
        double t0 = ct_wall_seconds();
        ct_status st = ct_writer_encode(e->writers[o], s->frame, s->depth, s->slice, &s->blobs[o]);
        s->seconds[o] = ct_wall_seconds() - t0;
        if (st != CT_OK && s->status == CT_OK) {
            s->status = st;
            snprintf(s->message, sizeof s->message, "%s", ct_last_error());
        }
    }
}

static void *encoder_main(void *arg)
{
    ct_encoder *e = arg;
    pthread_mutex_lock(&e->lock);
    for (;;) {
        struct slot *s = oldest_queued(e);
        if (!s) {
            if (e->stop) break;
            pthread_cond_wait(&e->work, &e->lock);
            continue;
        }
        s->state = SLOT_ENCODING;
        pthread_mutex_unlock(&e->lock);
        encode_slot(e, s);
        pthread_mutex_lock(&e->lock);
        s->state = SLOT_DONE;
        pthread_cond_broadcast(&e->done);
    }
    pthread_mutex_unlock(&e->lock);
    return NULL;
}

/* Writes the oldest submitted slot, waiting for its encoding if wait. */
static ct_status write_oldest(ct_encoder *e, int wait, int *wrote, double *seconds)
{
    struct slot *s = &e->slots[e->written % e->slot_count];
    *wrote = 0;
    pthread_mutex_lock(&e->lock);
    while (wait && s->state != SLOT_DONE) pthread_cond_wait(&e->done, &e->lock);
    int ready = s->state == SLOT_DONE;
    pthread_mutex_unlock(&e->lock);
    if (!ready) return CT_OK;
    ct_status st = s->status == CT_OK ? CT_OK : ct_fail(s->status, "%s", s->message);
    for (size_t o = 0; o < e->writer_count && st == CT_OK; o++) {
        if (!s->encode[o]) continue;
        double t0 = ct_wall_seconds();
        st = ct_writer_slice_encoded(e->writers[o], s->frame, s->depth, &s->blobs[o]);
        seconds[o] += s->seconds[o] + (ct_wall_seconds() - t0);
    }
    pthread_mutex_lock(&e->lock);
    s->state = SLOT_FREE;
    pthread_mutex_unlock(&e->lock);
    e->written++;
    *wrote = 1;
    return st;
}

ct_status ct_encoder_submit(ct_encoder *e, const unsigned char *active, size_t frame, size_t depth, const void *slice,
                            double *seconds)
{
    int any = 0;
    for (size_t o = 0; o < e->writer_count; o++) {
        if (!active[o]) continue;
        if (ct_writer_can_encode(e->writers[o])) {
            any = 1;
            continue;
        }
        double t0 = ct_wall_seconds();
        CT_TRY(ct_writer_slice(e->writers[o], frame, depth, slice));
        seconds[o] += ct_wall_seconds() - t0;
    }
    int wrote = 1;
    while (any && e->submitted - e->written >= e->slot_count) CT_TRY(write_oldest(e, 1, &wrote, seconds));
    if (any) {
        struct slot *s = &e->slots[e->submitted % e->slot_count];
        memcpy(s->slice, slice, e->slice_bytes);
        for (size_t o = 0; o < e->writer_count; o++) s->encode[o] = active[o] && ct_writer_can_encode(e->writers[o]);
        s->seq = e->submitted++, s->frame = frame, s->depth = depth, s->status = CT_OK;
        pthread_mutex_lock(&e->lock);
        s->state = SLOT_QUEUED;
        pthread_cond_signal(&e->work);
        pthread_mutex_unlock(&e->lock);
    }
    for (wrote = 1; wrote && e->written < e->submitted;) CT_TRY(write_oldest(e, 0, &wrote, seconds));
    return CT_OK;
}

ct_status ct_encoder_flush(ct_encoder *e, double *seconds)
{
    int wrote;
    while (e->written < e->submitted) CT_TRY(write_oldest(e, 1, &wrote, seconds));
    return CT_OK;
}

static void stop_threads(ct_encoder *e)
{
    pthread_mutex_lock(&e->lock);
    e->stop = 1;
    pthread_cond_broadcast(&e->work);
    pthread_mutex_unlock(&e->lock);
    for (int t = 0; t < e->started; t++) pthread_join(e->threads[t], NULL);
    e->started = 0;
}

void ct_encoder_destroy(ct_encoder *e)
{
    if (!e) return;
    stop_threads(e);
    for (size_t i = 0; e->slots && i < e->slot_count; i++) {
        struct slot *s = &e->slots[i];
        for (size_t o = 0; s->blobs && o < e->writer_count; o++) ct_blob_free(&s->blobs[o]);
        free(s->slice);
        free(s->encode);
        free(s->blobs);
        free(s->seconds);
    }
    pthread_mutex_destroy(&e->lock);
    pthread_cond_destroy(&e->work);
    pthread_cond_destroy(&e->done);
    free(e->slots);
    free(e->threads);
    free(e);
}

ct_status ct_encoder_create(int threads, size_t slots, size_t slice_bytes, ct_writer *const *writers,
                            size_t writer_count, ct_encoder **out)
{
    *out = NULL;
    if (threads < 1 || slots < 1) CT_FAIL(CT_EINVAL, "encoder: %d threads, %zu slots: both must be >= 1", threads, slots);
    ct_encoder *e = calloc(1, sizeof *e);
    if (!e) CT_FAIL(CT_ENOMEM, "encoder: out of memory");
    e->writers = writers, e->writer_count = writer_count, e->slot_count = slots, e->slice_bytes = slice_bytes;
    pthread_mutex_init(&e->lock, NULL);
    pthread_cond_init(&e->work, NULL);
    pthread_cond_init(&e->done, NULL);
    e->slots = calloc(slots, sizeof *e->slots);
    e->threads = calloc((size_t)threads, sizeof *e->threads);
    ct_status st = e->slots && e->threads ? CT_OK : ct_fail(CT_ENOMEM, "encoder: out of memory");
    for (size_t i = 0; st == CT_OK && i < slots; i++) {
        struct slot *s = &e->slots[i];
        s->slice = malloc(slice_bytes);
        s->encode = calloc(writer_count, sizeof *s->encode);
        s->blobs = calloc(writer_count, sizeof *s->blobs);
        s->seconds = calloc(writer_count, sizeof *s->seconds);
        if (!s->slice || !s->encode || !s->blobs || !s->seconds) st = ct_fail(CT_ENOMEM, "encoder: out of memory");
    }
    for (int t = 0; st == CT_OK && t < threads; t++) {
        if (pthread_create(&e->threads[t], NULL, encoder_main, e) != 0)
            st = ct_fail(CT_ETHREAD, "could not start encoding thread %d of %d", t + 1, threads);
        else
            e->started++;
    }
    if (st != CT_OK) {
        ct_encoder_destroy(e);
        return st;
    }
    return *out = e, CT_OK;
}
