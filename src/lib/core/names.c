/*
 * names.c -- one table of names per enum, shared by the CLI (parsing, help)
 * and the writers (metadata), so a name is spelled in exactly one place.
 */
#include "core/base.h"
#include "caustab/core.h"

#include <pthread.h>
#include <string.h>

#define MAX_NAMES 8

static const char *const names[][MAX_NAMES] = {
    [CT_NAMES_SURFACE] = {"ocean", "sine", "bump", "step", "heightmap"},
    [CT_NAMES_SPECTRUM] = {"phillips", "jonswap", "elfouhaily"},
    [CT_NAMES_PROPAGATOR] = {"asm", "fresnel", "ray", "beam"},
    [CT_NAMES_PRECISION] = {"float", "double"},
    [CT_NAMES_WAVELENGTH] = {"moravec", "auto", "given"},
    [CT_NAMES_FFT_EFFORT] = {"estimate", "measure", "patient"},
    [CT_NAMES_EXR_COMPRESSION] = {"auto", "none", "zip", "piz"},
    [CT_NAMES_WARNING] = {"aliasing", "evanescent", "fresnel", "frozen", "memory", "unresolved", "tile", "accuracy"},
    [CT_NAMES_OUT_FILTER] = {"area", "band"},
    [CT_NAMES_SKY] = {"none", "clear", "hazy", "overcast", "fraction"},
};
#define SET_COUNT (sizeof names / sizeof names[0])

const char *ct_name(ct_name_set set, int value)
{
    if ((unsigned)set >= SET_COUNT || value < 0 || value >= MAX_NAMES || !names[set][value])
        return "?";
    return names[set][value];
}

int ct_name_lookup(ct_name_set set, const char *name)
{
    if ((unsigned)set >= SET_COUNT || !name) return -1;
    for (int i = 0; i < MAX_NAMES && names[set][i]; i++)
        if (strcmp(names[set][i], name) == 0) return i;
    return -1;
}

/* Every list once, before the first is read: two threads asking at once
 * must not fill the same buffer. */
static char lists[SET_COUNT][80];
static pthread_once_t lists_once = PTHREAD_ONCE_INIT;

static void fill_lists(void)
{
    for (size_t set = 0; set < SET_COUNT; set++)
        for (int i = 0; i < MAX_NAMES && names[set][i]; i++) {
            if (i) strcat(lists[set], "|");
            strcat(lists[set], names[set][i]);
        }
}

const char *ct_name_list(ct_name_set set)
{
    if ((unsigned)set >= SET_COUNT) return "";
    pthread_once(&lists_once, fill_lists);
    return lists[set];
}
