/*
 * fft.c -- FFTW's planner flags and wisdom, for every stage that plans
 * transforms: the wisdom in memory set aside while the set-up plans (so
 * the set-up's transforms round alike in every job of a process), and the
 * wisdom files of --wisdom (float and double beside each other, written
 * then renamed so that concurrent runs never read a half-written one).
 */
#define _POSIX_C_SOURCE 200809L
#include "core/fft.h"
#include "core/base.h"
#include "caustab/optics.h"

#include <fftw3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

unsigned ct_fftw_flags(ct_fft_effort effort)
{
    static const unsigned flags[] = {FFTW_ESTIMATE, FFTW_MEASURE, FFTW_PATIENT};
    return (unsigned)effort < sizeof flags / sizeof flags[0] ? flags[effort] : FFTW_MEASURE;
}

static ct_status wisdom_path(const char *path, const char *suffix, char *buf, size_t size)
{
    if ((size_t)snprintf(buf, size, "%s%s", path, suffix) >= size)
        CT_FAIL(CT_EINVAL, "wisdom path too long: %s", path);
    return CT_OK;
}

char *ct_wisdom_set_aside(void)
{
    char *w = fftw_export_wisdom_to_string();
    fftw_forget_wisdom();
    return w;
}

void ct_wisdom_restore(char *wisdom)
{
    if (!wisdom) return;
    fftw_import_wisdom_from_string(wisdom);
    free(wisdom);
}

char *ct_wisdom_snapshot(void)
{
    char *f = fftwf_export_wisdom_to_string(), *d = fftw_export_wisdom_to_string(), *both = NULL;
    if (f && d && (both = malloc(strlen(f) + strlen(d) + 1))) strcat(strcpy(both, f), d);
    free(f), free(d);
    return both;
}

ct_status ct_wisdom_load(const char *path)
{
    char f[4096], d[4096];
    CT_TRY(wisdom_path(path, ".f", f, sizeof f));
    CT_TRY(wisdom_path(path, ".d", d, sizeof d));
    int ok_f = fftwf_import_wisdom_from_filename(f);
    int ok_d = fftw_import_wisdom_from_filename(d);
    if (!ok_f && !ok_d) CT_FAIL(CT_ENOENT, "%s: no FFTW wisdom there yet", path);
    return CT_OK;
}

ct_status ct_wisdom_save(const char *path)
{
    char f[4096], d[4096], tf[4200], td[4200];
    CT_TRY(wisdom_path(path, ".f", f, sizeof f));
    CT_TRY(wisdom_path(path, ".d", d, sizeof d));
    /* write then rename: concurrent runs never see a half-written file */
    snprintf(tf, sizeof tf, "%s.%ld.tmp", f, (long)getpid());
    snprintf(td, sizeof td, "%s.%ld.tmp", d, (long)getpid());
    int ok = fftwf_export_wisdom_to_filename(tf) && fftw_export_wisdom_to_filename(td);
    ok = ok && rename(tf, f) == 0 && rename(td, d) == 0;
    if (!ok) {
        remove(tf);
        remove(td);
        CT_FAIL(CT_EIO, "%s: cannot save FFTW wisdom", path);
    }
    return CT_OK;
}
