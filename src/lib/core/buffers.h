/*
 * core/buffers.h -- large arrays (buffers.c; not installed).
 */
#ifndef CT_CORE_BUFFERS_H
#define CT_CORE_BUFFERS_H

#include <stddef.h>

/* 2 MiB aligned on transparent huge pages from 2 MiB up, 64-byte aligned
 * below (any FFTW plan runs on them); NULL for 0 bytes or out of memory.
 * Freed with ct_free_big (NULL is fine). */
void *ct_alloc_big(size_t bytes);
void ct_free_big(void *ptr);

#endif
