/*
 * fuzz_heightmap.c -- fuzz target for the heightmap readers (.npy and PNG,
 * chosen by FUZZ_EXT at compile time). libFuzzer calls
 * LLVMFuzzerTestOneInput (make fuzz, clang); replay.c calls it for every
 * corpus file in make test. The reader gets the bytes as a file, as users
 * give it one; it must return a status, never crash, and free what it made.
 */
#define _POSIX_C_SOURCE 200809L
#include "caustab.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#ifndef FUZZ_EXT
#define FUZZ_EXT ".npy"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[] = "/tmp/caustab-fuzz-XXXXXX" FUZZ_EXT;
    int fd = mkstemps(path, (int)sizeof FUZZ_EXT - 1);
    if (fd < 0) return 0;
    FILE *fp = fdopen(fd, "wb");
    if (fp) {
        if (size) fwrite(data, 1, size, fp);  /* data may be NULL when size is 0 */
        fclose(fp);
        double *h = NULL;
        size_t n = 0;
        if (ct_heightmap_load(path, 0.01, &h, &n) == CT_OK && (n < 4 || !h)) abort();  /* success must be real */
        free(h);
    }
    unlink(path);
    return 0;
}
