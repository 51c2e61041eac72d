/*
 * screen/sun.h -- the sun's disk as a convolution of each slice (sun.c;
 * not installed): the disk (plans and tables, made once, shared by every
 * thread) and each thread's scratch buffers.
 */
#ifndef CT_SCREEN_SUN_H
#define CT_SCREEN_SUN_H

#include "screen/light.h"

typedef struct ct_sun_disk ct_sun_disk;
typedef struct ct_sun_scratch ct_sun_scratch;
ct_status ct_sun_disk_create(size_t n, double tile, const ct_refraction *light, double radius_deg,
                             ct_precision precision, ct_fft_effort effort, ct_sun_disk **out);
void ct_sun_disk_destroy(ct_sun_disk *d);
ct_status ct_sun_scratch_create(const ct_sun_disk *d, ct_sun_scratch **out);
void ct_sun_scratch_destroy(ct_sun_scratch *s);
void ct_sun_disk_apply(const ct_sun_disk *d, ct_sun_scratch *s, double z, ct_precision precision, void *slice);
/* The rows above and below its centre the disk's kernel reaches at depth
 * z (0 where it is the identity, or one row wide); transposed: the
 * columns either side. */
size_t ct_sun_disk_reach(const ct_sun_disk *d, double z, int transposed);
/* Row y of ct_sun_disk_apply's result, summed directly from the slice's
 * rows y - R .. y + R (mod N; R = ct_sun_disk_reach(), no other row is
 * read) into out (N doubles): the same weights, rounded apart. Transposed:
 * slice is the transpose of a slice, and out column y of the result, from
 * its rows y - R .. y + R (the kernel's columns). Returns 0, out untouched,
 * where the disk is the identity (the row is the slice's own). */
int ct_sun_disk_row(const ct_sun_disk *d, ct_sun_scratch *s, double z, const void *slice, size_t y, int transposed,
                    double *out);

#endif
