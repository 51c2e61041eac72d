/*
 * check.h -- the tiny harness of the C tests. Each CHECK prints one line,
 * "PASS name" or "FAIL name: detail", which tests/run.sh counts; main
 * returns nonzero if any failed.
 */
#ifndef CT_CHECK_H
#define CT_CHECK_H

#include <math.h>
#include <stddef.h>
#include <stdio.h>

static int check_failed __attribute__((unused)), check_passed __attribute__((unused));

#define CHECK(cond, name, ...)                                               \
    do {                                                                     \
        if (cond) {                                                          \
            check_passed++;                                                  \
            printf("PASS %s\n", name);                                       \
        } else {                                                             \
            check_failed++;                                                  \
            printf("FAIL %s: ", name);                                       \
            printf(__VA_ARGS__);                                             \
            printf("\n");                                                    \
        }                                                                    \
        fflush(stdout);                                                      \
    } while (0)

/* Aborts the test program when a library call fails: nothing after it can
 * be trusted. */
#define MUST(expr)                                                           \
    do {                                                                     \
        ct_status must_st_ = (expr);                                         \
        if (must_st_ != CT_OK) {                                             \
            printf("FAIL %s:%d %s: %s\n", __FILE__, __LINE__, #expr,         \
                   ct_last_error());                                         \
            return 1;                                                        \
        }                                                                    \
    } while (0)

/* Relative L2 distance |a - b| / |b|. */
static double rel_l2(const double *a, const double *b, size_t count)
{
    double num = 0, den = 0;
    for (size_t i = 0; i < count; i++) {
        num += (a[i] - b[i]) * (a[i] - b[i]);
        den += b[i] * b[i];
    }
    return sqrt(num / den);
}

#define CHECK_DONE() return check_failed ? 1 : 0

#endif
