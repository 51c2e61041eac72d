/*
 * replay.c -- the regression driver of a fuzz target without libFuzzer:
 * runs LLVMFuzzerTestOneInput on every file named on the command line and
 * prints one PASS line per file (a crash fails the whole program).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int main(int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        FILE *fp = fopen(argv[i], "rb");
        if (!fp) {
            printf("FAIL replay %s: cannot open\n", argv[i]);
            return 1;
        }
        uint8_t *buf = malloc(1);  /* never NULL, even for an empty file */
        size_t len = 0, cap = 1, got;
        uint8_t chunk[65536];
        while ((got = fread(chunk, 1, sizeof chunk, fp)) > 0) {
            if (len + got > cap) {
                cap = 2 * (len + got);
                uint8_t *b = realloc(buf, cap);
                if (!b) return 1;
                buf = b;
            }
            for (size_t k = 0; k < got; k++) buf[len + k] = chunk[k];
            len += got;
        }
        fclose(fp);
        LLVMFuzzerTestOneInput(buf, len);
        free(buf);
        printf("PASS replay %s\n", argv[i]);
    }
    return 0;
}
