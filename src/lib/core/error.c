/*
 * error.c -- status names and the per-thread last-error message.
 * The library reports, it never prints: callers fetch the message with
 * ct_last_error() after a call returned a nonzero ct_status.
 */
#include "core/base.h"
#include "caustab/core.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdint.h>

static _Thread_local char last_error[512];

static const char *const status_names[] = {
    [CT_OK] = "ok",
    [CT_EINVAL] = "invalid argument",
    [CT_EFORMAT] = "bad file format",
    [CT_ENOENT] = "no such file",
    [CT_EIO] = "input/output error",
    [CT_ENOMEM] = "out of memory",
    [CT_ELIMIT] = "size limit exceeded",
    [CT_EFFTW] = "FFTW planning failed",
    [CT_ETHREAD] = "thread creation failed",
    [CT_ECANCELED] = "canceled",
};

const char *ct_status_name(ct_status status)
{
    size_t count = sizeof status_names / sizeof status_names[0];
    if ((size_t)status >= count || !status_names[status]) return "unknown error";
    return status_names[status];
}

const char *ct_last_error(void) { return last_error; }

ct_status ct_fail(ct_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(last_error, sizeof last_error, fmt, ap);
    va_end(ap);
    return status;
}

size_t ct_mul_size(size_t a, size_t b)
{
    if (a != 0 && b > SIZE_MAX / a) return 0;
    return a * b;
}

int ct_version_number(void) { return CT_VERSION_NUMBER; }
const char *ct_version_string(void) { return CT_VERSION; }
