/*
 * text.c -- numbers as people read them: what a file's text says of a
 * depth or a time (PNG text chunks, caustab info) is the value given, not
 * its seventeen-digit expansion.
 */
#include "core/text.h"

#include <stdio.h>
#include <stdlib.h>

const char *ct_shortest(char *buf, size_t size, double v)
{
    for (int digits = 1; digits < 17; digits++) {
        snprintf(buf, size, "%.*g", digits, v);
        if (strtod(buf, NULL) == v) return buf;
    }
    snprintf(buf, size, "%.17g", v);
    return buf;
}
