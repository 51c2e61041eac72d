/*
 * core/text.h -- numbers as people read them (text.c; not installed).
 */
#ifndef CT_CORE_TEXT_H
#define CT_CORE_TEXT_H

#include <stddef.h>

/* v in the fewest significant digits that read back as v exactly (0.3, not
 * 0.29999999999999999), into buf; returns buf. 32 bytes always suffice. */
const char *ct_shortest(char *buf, size_t size, double v);

#endif
