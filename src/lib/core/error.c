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
static _Thread_local ct_field last_field;

static const char *const field_names[CT_FIELD_COUNT] = {
    [CT_FIELD_NONE] = "", [CT_FIELD_GRID_N] = "surface.n", [CT_FIELD_OUT_SIZE] = "out_size",
    [CT_FIELD_OUT_FILTER] = "out_filter", [CT_FIELD_DEPTHS] = "depths", [CT_FIELD_FRAMES] = "frame_count",
    [CT_FIELD_FRAME_RANGE] = "frame range", [CT_FIELD_RESUME] = "resume", [CT_FIELD_MAX_MEMORY] = "max_memory",
    [CT_FIELD_SUPERSAMPLE] = "supersample", [CT_FIELD_DF3_BITS] = "df3_bits", [CT_FIELD_PNG_BITS] = "png_bits",
    [CT_FIELD_WIND] = "surface.wind", [CT_FIELD_SINE_PERIOD] = "surface.sine_period", [CT_FIELD_STRICT] = "strict",
    [CT_FIELD_WATER] = "water", [CT_FIELD_WATER_SCATTERING] = "water.scattering",
    [CT_FIELD_WATER_ABSORPTION] = "water.absorption", [CT_FIELD_BACKSCATTER] = "water.backscatter",
    [CT_FIELD_CHLOROPHYLL] = "water.chlorophyll",
    [CT_FIELD_SKY] = "sky", [CT_FIELD_WAVE_AGE] = "surface.inverse_wave_age",
};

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

static ct_status record(ct_status status, ct_field field, const char *fmt, va_list ap)
{
    vsnprintf(last_error, sizeof last_error, fmt, ap);
    last_field = field;
    return status;
}

ct_status ct_fail(ct_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    record(status, CT_FIELD_NONE, fmt, ap);
    va_end(ap);
    return status;
}

ct_status ct_fail_field(ct_status status, ct_field field, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    record(status, field, fmt, ap);
    va_end(ap);
    return status;
}

ct_field ct_last_error_field(void) { return last_field; }

const char *ct_field_name(ct_field field)
{
    return (unsigned)field < CT_FIELD_COUNT && field_names[field] ? field_names[field] : "";
}

size_t ct_mul_size(size_t a, size_t b)
{
    if (a != 0 && b > SIZE_MAX / a) return 0;
    return a * b;
}

int ct_version_number(void) { return CT_VERSION_NUMBER; }
const char *ct_version_string(void) { return CT_VERSION; }
