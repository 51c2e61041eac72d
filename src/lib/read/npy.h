/*
 * read/npy.h -- the header of a .npy file, both ways (npy.c; not
 * installed): read by height maps and caustab info, made by the writers.
 */
#ifndef CT_READ_NPY_H
#define CT_READ_NPY_H

#include "core/base.h"
#include <stdio.h>

#define CT_NPY_MAX_DIMS 5
typedef struct ct_npy_header {
    int width;       /* bytes per value: 4 or 8 (float32 / float64) */
    int big_endian;
    int fortran;     /* column-major data */
    int ndim;
    size_t dims[CT_NPY_MAX_DIMS];
} ct_npy_header;

ct_status ct_npy_read_header(const char *path, FILE *fp, ct_npy_header *h);
int ct_npy_needs_swap(const ct_npy_header *h);
double ct_npy_decode(const unsigned char *p, int width, int swap);
/* A version 1.0 header for little-endian floats of width 4 or 8 bytes and
 * a shape like "(3, 512, 512)" into buf; returns its length (a multiple of
 * 64), or 0 if buf is too small. */
size_t ct_npy_header_bytes(unsigned char *buf, size_t size, int width, const char *shape);

#endif
