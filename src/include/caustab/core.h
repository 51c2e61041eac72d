/*
 * caustab/core.h -- version, limits, errors, the names of enums, CT_API.
 * Part of caustab.h (include that): its conventions hold here.
 */
#ifndef CAUSTAB_CORE_H
#define CAUSTAB_CORE_H

#include <stddef.h>
#include <stdint.h>

/* CT_API marks what the shared library exports: it is built with
 * -fvisibility=hidden and CT_BUILDING_LIBRARY, so everything else, the
 * internal ct_* functions included, stays inside it. */
#if defined(CT_BUILDING_LIBRARY) && defined(__GNUC__)
#define CT_API __attribute__((visibility("default")))
#else
#define CT_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* The version this header describes (CHANGELOG.md says what each
 * changed; a 0.x library: the soname stays libcaustab.so.0), as text and
 * as numbers for #if; ct_version_number() is the library's at run time:
 * a program can compare the two. */
#define CT_VERSION "0.3.0"
#define CT_VERSION_MAJOR 0
#define CT_VERSION_MINOR 3
#define CT_VERSION_PATCH 0
#define CT_VERSION_NUMBER (CT_VERSION_MAJOR * 10000 + CT_VERSION_MINOR * 100 + CT_VERSION_PATCH)

/* Limits of a job, checked before anything is allocated (CT_ELIMIT names
 * the one exceeded): they keep every size product far from SIZE_MAX. */
#define CT_MAX_N 65536         /* samples per tile side */
#define CT_MAX_DEPTHS 1000000  /* depths of one table */
#define CT_MAX_FRAMES 100000   /* frames of one animation */
#define CT_MAX_RAYS 16         /* rays per pixel side */
#define CT_MAX_DISK_RESOLVE 5  /* beam: the finer grid of the sun's disk, per pixel side */
#define CT_MAX_THREADS 1024
/* Hex digits of a table's job id (ct_job_result.job_id). */
#define CT_JOB_ID_LEN 16

/* ------------------------------------------------------------------ errors */

typedef enum ct_status {
    CT_OK = 0,
    CT_EINVAL,    /* an argument or parameter is out of range or malformed */
    CT_EFORMAT,   /* an input file is corrupt or of an unsupported kind */
    CT_ENOENT,    /* an input file does not exist or cannot be opened */
    CT_EIO,       /* reading or writing a file failed (disk full, permission) */
    CT_ENOMEM,    /* an allocation failed */
    CT_ELIMIT,    /* a size or count past what this build supports */
    CT_EFFTW,     /* FFTW could not make a plan */
    CT_ETHREAD,   /* a thread could not be started */
    CT_ECANCELED  /* a callback asked to stop */
} ct_status;

/* Short constant name of a code, e.g. "invalid argument". Never NULL. */
CT_API const char *ct_status_name(ct_status status);

/* The last failure on this thread as one line without a newline, e.g.
 * "sine period 0.3 m does not divide the 1 m tile (try 0.25 or 0.333333)".
 * Valid until the next failing call on this thread. "" if none. */
CT_API const char *ct_last_error(void);

/* What the last failure on this thread is about, when it is one field of
 * the job: so that a program can name it as its users know it (caustab
 * names its flag: "--out-size: ..."). The message names the field as
 * ct_field_name() spells it. CT_FIELD_NONE when it is no one field. */
typedef enum ct_field {
    CT_FIELD_NONE = 0,
    CT_FIELD_GRID_N,       /* surface.n: the simulation's N */
    CT_FIELD_OUT_SIZE,     /* out_size */
    CT_FIELD_OUT_FILTER,   /* out_filter */
    CT_FIELD_DEPTHS,       /* depths, depth_count */
    CT_FIELD_FRAMES,       /* frame_count, times */
    CT_FIELD_FRAME_RANGE,  /* frame_begin, frame_end */
    CT_FIELD_RESUME,       /* resume */
    CT_FIELD_MAX_MEMORY,   /* max_memory */
    CT_FIELD_SUPERSAMPLE,  /* supersample */
    CT_FIELD_DF3_BITS,     /* options.df3_bits */
    CT_FIELD_PNG_BITS,     /* options.png_bits */
    CT_FIELD_WIND,         /* surface.wind (with surface.cutoff, tile) */
    CT_FIELD_SINE_PERIOD,  /* surface.sine_period */
    CT_FIELD_STRICT,       /* strict: a warning refused */
    CT_FIELD_WATER,        /* water (a named water) */
    CT_FIELD_WATER_SCATTERING, /* water.scattering */
    CT_FIELD_WATER_ABSORPTION, /* water.absorption */
    CT_FIELD_BACKSCATTER,  /* water.backscatter */
    CT_FIELD_SKY,          /* sky */
    CT_FIELD_WAVE_AGE,     /* surface.inverse_wave_age, surface.fetch */
    CT_FIELD_CHLOROPHYLL,  /* water.chlorophyll */
    CT_FIELD_COUNT
} ct_field;
CT_API ct_field ct_last_error_field(void);
/* "out_size", "surface.n", ...; "" for CT_FIELD_NONE or an unknown one. */
CT_API const char *ct_field_name(ct_field field);

/* The library's version at run time: CT_VERSION_NUMBER and CT_VERSION of
 * the libcaustab that is loaded (which may be newer than the header a
 * program was built with). */
CT_API int ct_version_number(void);
CT_API const char *ct_version_string(void);

/* ------------------------------------------------------------------- names */

/* The names the CLI accepts and the files record, one set per enum. */
typedef enum ct_name_set {
    CT_NAMES_SURFACE = 0,  /* ct_surface_kind: ocean sine bump step heightmap */
    CT_NAMES_SPECTRUM,     /* ct_spectrum: phillips jonswap elfouhaily */
    CT_NAMES_PROPAGATOR,   /* ct_propagator_kind: asm fresnel ray beam */
    CT_NAMES_PRECISION,    /* ct_precision: float double */
    CT_NAMES_WAVELENGTH,   /* ct_wavelength_rule: moravec auto given */
    CT_NAMES_FFT_EFFORT,         /* ct_fft_effort: estimate measure patient */
    CT_NAMES_EXR_COMPRESSION, /* ct_exr_compression: auto none zip piz */
    CT_NAMES_WARNING,      /* ct_warning: aliasing evanescent fresnel frozen memory unresolved */
    CT_NAMES_OUT_FILTER,   /* ct_out_filter: area band */
    CT_NAMES_SKY           /* ct_sky_kind: none clear hazy overcast fraction */
} ct_name_set;

/* Name of an enum value, or "?" if out of range. */
CT_API const char *ct_name(ct_name_set set, int value);
/* Enum value of a name (exact, lower case), or -1. */
CT_API int ct_name_lookup(ct_name_set set, const char *name);
/* The accepted names joined by '|', e.g. "asm|fresnel". */
CT_API const char *ct_name_list(ct_name_set set);

#ifdef __cplusplus
}
#endif
#endif
