/*
 * read/exr.h -- what the OpenEXR readers and the writer share (not
 * installed): the silent error handler and the decoder of one channel of a
 * scanline part (read_exr.c), used by caustab info and EXR heightmaps.
 */
#ifndef CT_READ_EXR_H
#define CT_READ_EXR_H

#include "core/base.h"
#include <openexr.h>

/* OpenEXR's error handler prints to stderr; the library never prints, so
 * errors travel as result codes only. */
void ct_exr_quiet(exr_const_context_t ctxt, exr_result_t code, const char *msg);

/* Opens path for reading with ct_exr_quiet (messages name path). */
ct_status ct_exr_open_read(const char *path, exr_context_t *ctxt);

/* Decodes one channel of scanline part `part` as floats, w x h, row 0 at
 * the top of the data window: the channel "Y", else the only channel,
 * else "R" (*channel names it). Tiled, deep and subsampled parts and data
 * windows of more than CT_MAX_N samples per side are refused, as are
 * windows far larger than the file could hold, before anything large is
 * allocated. *data is malloc'd. */
ct_status ct_exr_decode_part(const char *path, exr_context_t ctxt, int part, float **data, size_t *w, size_t *h,
                             const char **channel);

/* The same for the channel named want (NULL: the choice above). */
ct_status ct_exr_decode_channel(const char *path, exr_context_t ctxt, int part, const char *want, float **data,
                                size_t *w, size_t *h, const char **channel);

#endif
