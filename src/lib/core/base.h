/*
 * core/base.h -- what every module of the library uses (not installed):
 * error paths one line long, sizes that cannot wrap, pi, and the marks of
 * the hot loops. CT_FAIL(code, fmt, ...) records the message for
 * ct_last_error() and returns the code; CT_TRY forwards a code.
 */
#ifndef CT_CORE_BASE_H
#define CT_CORE_BASE_H

#include "caustab/core.h"
#include <stddef.h>
#include <stdint.h>

#define CT_PI 3.14159265358979323846
#define CT_TWO_PI 6.28318530717958647692

/* Records a printf-style message for ct_last_error(); returns status
 * (error.c). */
ct_status ct_fail(ct_status status, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

#define CT_FAIL(status, ...) return ct_fail((status), __VA_ARGS__)

/* ct_fail that also records the field the failure is about
 * (ct_last_error_field); ct_fail records none. */
ct_status ct_fail_field(ct_status status, ct_field field, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
#define CT_FAIL_FIELD(status, field, ...) return ct_fail_field((status), (field), __VA_ARGS__)
#define CT_TRY(expr)                                                         \
    do {                                                                     \
        ct_status ct_try_status_ = (expr);                                   \
        if (ct_try_status_ != CT_OK) return ct_try_status_;                  \
    } while (0)

/* a*b, or 0 if it would overflow size_t (error.c). */
size_t ct_mul_size(size_t a, size_t b);

/* Bytes as a size_t, SIZE_MAX for anything larger (no wrap, no UB): the
 * size models (memory.c, plan.c) compute in double. */
static inline size_t ct_saturate_size(double bytes) { return bytes < 0x1p64 - 0x1p12 ? (size_t)bytes : SIZE_MAX; }

/* The frames [*begin, *end) of count that a frame range selects (range_end
 * 0: no range, every frame). */
static inline void ct_frame_span(size_t range_begin, size_t range_end, size_t count, size_t *begin, size_t *end)
{
    *begin = range_end ? range_begin : 0;
    *end = range_end ? range_end : count;
}

/* The hot loops are built twice on x86-64 -- for the baseline and for
 * x86-64-v3 (AVX2, FMA) -- and the loader picks one by the CPU (GCC's
 * target_clones): a portable build runs at -march=native speed on the
 * machines that have it. CT_HOT marks an entry point; its helpers are
 * CT_INLINE, so they are compiled into each copy. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(CT_NO_CLONES)
#define CT_HOT __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define CT_HOT
#endif
#define CT_INLINE static inline __attribute__((always_inline))

#endif
