/*
 * io/blob.h -- an encoded slice (writer.c; not installed).
 */
#ifndef CT_IO_BLOB_H
#define CT_IO_BLOB_H

#include "core/base.h"

/* An encoded slice (writer.h: encode, slice_encoded): data holds the bytes
 * of a file, aux what else the format keeps of the slice (a PNG contact
 * sheet's thumbnail), scratch the encoder's working memory. Each buffer
 * grows as needed and is kept for the next slice; free with ct_blob_free. */
typedef struct ct_blob {
    unsigned char *data;
    size_t size, cap;
    void *aux;
    size_t aux_cap;
    void *scratch;
    size_t scratch_cap;
} ct_blob;

/* *buf holds at least bytes (reallocated when *cap is smaller); 0 or -1. */
int ct_blob_reserve(void **buf, size_t *cap, size_t bytes);
/* Appends bytes to blob->data; 0 or -1 when out of memory. */
int ct_blob_append(ct_blob *blob, const void *bytes, size_t count);
void ct_blob_free(ct_blob *blob);
/* blob->data as the file tmp (path names it in messages). */
ct_status ct_blob_write_file(const char *tmp, const char *path, const ct_blob *blob);

#endif
