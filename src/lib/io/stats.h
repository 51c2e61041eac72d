/*
 * io/stats.h -- a table's statistics as oceanographers take them, by depth
 * and channel (ct_focus, caustab/io.h): the pieces that caustab focus
 * (tools/focus.c, from a table on disk) and a build's --stats (the
 * write_stats.c output, from the slices as they are made) share (stats.c;
 * not installed).
 */
#ifndef CT_IO_STATS_H
#define CT_IO_STATS_H

#include "core/base.h"
#include "caustab/io.h"

#include <fftw3.h>

/* A disk collector on an n x n periodic grid: its kernel's transform, and
 * the buffers one plane is collected in. n 0: none. */
struct ct_collector {
    size_t n, nh;
    double *real, *gain;
    fftw_complex *spec;
    fftw_plan fwd, inv;
};
/* Of radius [pixels]: each pixel weighs by the part of it inside the disk
 * (8 x 8 points a pixel). Planned with FFTW_ESTIMATE (not thread-safe:
 * one thread makes and frees collectors). */
ct_status ct_collector_make(struct ct_collector *c, size_t n, double radius);
/* plane (n x n) averaged over the collector, in place. */
void ct_collector_apply(struct ct_collector *c, double *plane);
void ct_collector_free(struct ct_collector *c);

/* One (depth, channel)'s sums over its planes: the slice statistics
 * pooled over frames. */
struct ct_spatial {
    double s1, sq, over15, over2, max;
    double values;
};
void ct_spatial_init(struct ct_spatial *s);
/* One plane of per values. */
void ct_spatial_add(struct ct_spatial *s, const double *v, size_t per);
/* Its mean, max, S^2, CV and shares into f's arrays at index at. */
void ct_spatial_store(const struct ct_spatial *s, ct_focus *f, size_t at);


/* Over time at each sample, against each sample's time mean (its sum
 * over the frames known first): the shares of (frame, sample) values
 * above 1.5 and 2 m and the upward crossings of 1.5 m. ct_time_add takes
 * frame f's plane v; prev and first (per values each) are the sample's
 * latest and first planes, kept by it; the crossing from the last frame
 * to the first counts when cyclic (the frames span the loop). */
struct ct_temporal {
    double over15, over2, ups;
};
void ct_time_add(struct ct_temporal *t, const double *sum, const double *v, double *prev, double *first, size_t per,
                 size_t f, size_t frames, int cyclic);
/* The time statistics of one (depth, channel) into f's arrays at index
 * at: its shares, its flashes a second (frames frame_interval apart) and
 * the scintillation from the sums and sums of squares. */
void ct_time_store(const struct ct_temporal *t, const double *sum, const double *sq, size_t per, ct_focus *f,
                   size_t at);
/* Whether frames frame_interval apart span a loop of that period. */
int ct_frames_span_loop(double loop, double frame_interval, size_t frames);

/* f's arrays for count x channels (the time ones too where timed). */
ct_status ct_focus_alloc(ct_focus *f, int timed);
/* The first maximum of S^2 (channel 0) and the brightest depth. */
void ct_focus_find(ct_focus *f);

#endif
