/*
 * io/encoder.h -- the encoder pool (encoder.c; not installed): slices
 * copied into a ring of slots, their encodable outputs encoded by threads,
 * written in order by the thread that submits (a slot is reused only after
 * its slice is written, so memory is slots x (slice + its encodings)).
 * Output is bitwise the same for any thread count: encoding is a pure
 * function of the slice.
 */
#ifndef CT_IO_ENCODER_H
#define CT_IO_ENCODER_H

#include "caustab/io.h"

typedef struct ct_encoder ct_encoder;
ct_status ct_encoder_create(int threads, size_t slots, size_t slice_bytes, ct_writer *const *writers,
                            size_t writer_count, ct_encoder **out);
/* Queues (frame, depth, slice) for the writers marked in active[] (the
 * array is read now): those that cannot encode are written at once; the
 * others when their encodings are done. Writes whatever is ready, in
 * order, before returning; waits only while every slot is taken.
 * seconds[o] accumulates each writer's time (encoding included). */
ct_status ct_encoder_submit(ct_encoder *e, const unsigned char *active, size_t frame, size_t depth, const void *slice,
                            double *seconds);
/* Waits for every queued slice and writes it. */
ct_status ct_encoder_flush(ct_encoder *e, double *seconds);
/* Waits for the encoding threads and discards what was not written. */
void ct_encoder_destroy(ct_encoder *e);

#endif
