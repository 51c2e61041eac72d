/*
 * caustab/io.h -- the files: writers (one per format), paths, what a table file
 * holds (info, focusing curves), tone mapping, tables written by several
 * processes.
 * Part of caustab.h (include that): its conventions hold here.
 */
#ifndef CAUSTAB_IO_H
#define CAUSTAB_IO_H

#include <stdio.h>

#include "optics.h"
#include "surface.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ----------------------------------------------------------------- writers */

/* EXR compression. auto: none for FLOAT, zip for HALF. Measured on this
 * program's tables (512^2, 16 depths 0.05..2.5 m): zlib shrinks FLOAT
 * intensities by 1.9% (ZIP) and PIZ by 1.1%, at 1.8x and 3.1x the time of
 * an uncompressed build; HALF compresses by 27% with ZIP for 1.1x the
 * time. */
typedef enum ct_exr_compression {
    CT_EXR_AUTO = 0,
    CT_EXR_NONE,
    CT_EXR_ZIP,
    CT_EXR_PIZ
} ct_exr_compression;

/* Which way a .vdb's +z points. The zero value is the default. */
typedef enum ct_vdb_axis {
    CT_VDB_DOWN = 0,    /* index z is depth (+z down, world z = depth) */
    CT_VDB_Z_UP = 'z'   /* a z-up world (Blender, Houdini): world z = -depth,
                           the surface at z = 0, index k the (K-1-k)-th
                           depth (deepest first), so the transform has no
                           reflection */
} ct_vdb_axis;

/* Format options; zero is the default for each. */
typedef struct ct_output_options {
    int exr_half;          /* EXR: HALF channel instead of FLOAT */
    ct_exr_compression exr_compression;
    int exr_multipart;     /* EXR: one file per frame, one part per depth */
    int df3_bits;          /* df3: 16 (0 = default) or 8 */
    double png_exposure;   /* PNG: stops applied before normalization */
    double png_percentile; /* PNG: percentile of a slice mapped to white
                              (0 = default 99.5; 100 = the maximum) */
    int png_sheet;         /* PNG of several depths: the contact sheet of the
                              depth stack for a still (0, the default), for
                              every frame of an animation too (1), or never
                              (-1) */
    const double *png_white; /* PNG: per depth (depth_count values, > 0), the
                              intensity mapped to white (before the
                              exposure) in every frame; NULL: a still's
                              slices each by its own percentile, and an
                              animation's by that of frame 1 at their depth
                              (ct_job_run fills it in: one exposure for the
                              whole sequence, however its frames are split
                              over runs). Borrowed. */
    int png_bits;          /* PNG: 16 (0 = default) or 8 bits a sample */
    int png_srgb;          /* PNG: 0 = linear samples (gAMA 1.0: what POV-Ray
                              and compositors take as data); 1 = the sRGB
                              transfer curve (sRGB chunk: what viewers show) */
    double vdb_tolerance;  /* VDB: voxels within this of 0 stay inactive
                              (read as 0: the error is at most this);
                              0 = every nonzero voxel active */
    ct_vdb_axis vdb_up;    /* VDB: which way +z points (below) */
    double stats_aperture; /* statistics (.json): the disk collector's
                              diameter [m] the slices are averaged over
                              first (ct_focus_read_aperture); 0 = none, else
                              at least the output's dx */
} ct_output_options;

/* Checks the values of options that take one of a few: the booleans 0 or
 * 1, df3_bits and png_bits 0, 8 or 16, png_sheet -1, 0 or 1, vdb_up a
 * ct_vdb_axis, exr_compression a ct_exr_compression (ct_writer_open and
 * ct_job_run refuse the rest with CT_EINVAL, the field named). */
CT_API ct_status ct_check_output_options(const ct_output_options *options);

/* How a job's out_size takes a slice onto the coarser M x M grid (sample I at
 * I dx', dx' = tile / M). Both keep the mean. */
typedef enum ct_out_filter {
    CT_OUT_AREA = 0,  /* each output pixel the mean over its square of the
                         input's pixels (weighted by overlap): never below 0,
                         and for the box-averaged pixels of the geometric
                         propagators the mean irradiance over the larger
                         pixel */
    CT_OUT_BAND       /* the Fourier modes the M grid holds (|k| < M/2),
                         evaluated there: exact for a band-limited slice,
                         but it rings below 0 beside sharp foci */
} ct_out_filter;

/* Everything a file records about the table. Pointers are borrowed. */
typedef struct ct_table_info {
    size_t out_n;              /* samples per side of the slices written */
    size_t grid_n;             /* N, the simulation's grid (> out_n when
                                  downsampled; 0: out_n) */
    ct_out_filter out_filter;  /* how, when downsampled */
    size_t depth_count;
    const double *depths;      /* [m], depth_count values */
    size_t frame_count;        /* frames (1 for a still) */
    int animated;              /* nonzero: files get a frame axis / number */
    const double *times;       /* [s], frame_count values */
    double tile, dx;           /* [m] */
    double wavelength, ior;    /* [m] in water, [1] */
    ct_precision precision;
    ct_propagator_kind propagator;
    ct_wavelength_rule wavelength_rule;
    const ct_surface_params *surface;
    const char *heightmap;     /* path of a heightmap file, or NULL */
    ct_output_options options;
    int section_axis;             /* a slice (caustab slice): 'x' or 'y' is the
                                  axis the line runs along; 0 for tables */
    double section_position;      /* [m] the other coordinate of the line */
    size_t supersample;        /* ray, beam: S, the S x S rays (ray) or cells
                                  (beam) of a pixel; 0 for the waves */
    ct_sun sun;
    const ct_surface_stats *built; /* the ocean as built (its rms height and
                                  slope), or NULL: recorded in the sidecar,
                                  not part of the table id */
    ct_water water;            /* the job's, at 550 nm */
    ct_sky sky;                /* the job's */
    int fresnel;               /* the job's fresnel and irradiance */
    double irradiance;
    size_t channel_count;      /* 1 for mono (no channel axis), or the
                                  channels' count (1 .. CT_MAX_CHANNELS) */
    const ct_channel *channels;/* channel_count of them, or NULL for mono */
    size_t frame_begin, frame_end; /* the frames written, [begin, end) of
                                  frame_count; end 0 = all (animations of
                                  per-frame formats only) */
    size_t threads;            /* at most this many threads for a writer's own
                                  parallel work (the .vdb's copy and leaf
                                  compression: the job's threads); 0 = no limit */
    const double *shadowed;    /* frame_count shares of each frame's N x N
                                  samples in a low sun's shadow, or NULL
                                  (none can be: the sun above their onset,
                                  or waves): recorded in the sidecar, not
                                  part of the table id */
    double shadow_onset_deg;   /* the elevation [deg] below which the
                                  waves shadow each other; NaN: not
                                  measured (nothing is in shadow) */
    const ct_beam_refinement *refinement; /* the default beam's, or NULL
                                  (none made): recorded in the sidecar, not
                                  part of the table id */
    char job_id[17];           /* 16 hex digits naming the job's parameters
                                  (recorded in the files; --resume compares
                                  it); "" until the job sets it */
} ct_table_info;

typedef struct ct_writer ct_writer;

/* info and everything it points to must stay valid until the writer is
 * destroyed. */

/* Opens a writer for path, chosen by the extension. Files are written under
 * temporary names in the same directory and renamed into place when
 * complete: a still's files when ct_writer_finish succeeds; an animation's
 * files frame by frame for the per-frame formats (.vdb, .exr, .png), each
 * frame as soon as its last depth is written, and at finish for the
 * formats that hold every frame (.npy, .df3). An animation also keeps
 * PATH.frames, the list of what is complete (files, sizes, CRC-32s, job id).
 * resume (animations only): read PATH.frames first; the frames whose files
 * still match it under the same info->job_id count as done
 * (ct_writer_has_frame) and are skipped instead of written. */
CT_API ct_status ct_writer_open(const char *path, const ct_table_info *info, int resume,
                         ct_writer **out);
/* Nonzero if frame needs no writing: complete already (resume) or outside
 * info->frame_begin .. frame_end. */
CT_API int ct_writer_has_frame(const ct_writer *w, size_t frame);
/* Why a resume keeps fewer frames than it might (first reason), or NULL. */
CT_API const char *ct_writer_resume_note(const ct_writer *w);
/* Slices in order: frame by frame, depth by depth; a frame the writer has
 * is passed over with ct_writer_skip_frame instead. */
CT_API ct_status ct_writer_slice(ct_writer *w, size_t frame, size_t depth,
                          const void *slice);
CT_API ct_status ct_writer_skip_frame(ct_writer *w, size_t frame);
CT_API ct_status ct_writer_finish(ct_writer *w);
CT_API void ct_writer_destroy(ct_writer *w);  /* removes unfinished files */

/* Nonzero if the extension of path names a supported output format. */
CT_API int ct_writer_supports(const char *path);
/* After separate runs over frame ranges of one animation (a farm's jobs,
 * or the ranks of caustab-mpi): checks that every frame's files of output
 * path are there with the sizes the ranges' lists give (their CRC-32s,
 * taken as each file was written, are kept as they are: --resume checks
 * them) and merges the lists into the one PATH.frames a whole run writes. job_id: the result's job_id of
 * any of the runs. CT_EINVAL naming the first frame that is not complete
 * (the lists are then left as they are). */
CT_API ct_status ct_frames_merge(const char *path, const char *job_id, size_t frame_count);

/* Comma-separated supported extensions, e.g. ".npy". */
CT_API const char *ct_writer_formats(void);

/* -------------------------------------------------------------------- info */

/* What a table file holds, read back by `caustab info`. */
typedef struct ct_file_info {
    const char *format;      /* "npy", "vdb", "exr", "df3", "png" */
    int ndim;
    size_t dims[5];          /* as stored, slowest axis first */
    char layout[48];         /* what the axes are, e.g. "[depth][y][x]" */
    double dx, dz;           /* sample spacing [m], 0 where the file does not say */
    double min, max, mean;   /* over every value (df3, png: stored 0..1 values) */
    char *metadata;          /* "key: value" lines; free with ct_file_info_free */
} ct_file_info;

/* Reads path (.npy with its .json sidecar, .vdb, .exr, .df3 with its .inc,
 * .png: any PNG, its stored samples as 0..1, its text chunks as metadata).
 * Errors: CT_ENOENT, CT_EFORMAT, CT_ENOMEM. */
CT_API ct_status ct_file_info_read(const char *path, ct_file_info *info);
CT_API void ct_file_info_free(ct_file_info *info);

/* Focusing curves of a table or slice .npy ([depth][y][x] or [depth][x],
 * a table of channels [depth][y][x][channel], an animation with [frame]
 * before; depths, times and the loop from its .json sidecar, else the
 * index): per depth and channel the mean, maximum and scintillation index
 * S^2 = <I^2>/<I>^2 - 1 of the intensity, its coefficient of variation
 * CV = std / mean, and the shares of samples above 1.5 and 2 times their
 * slice's mean (an animation's frames pooled per depth) -- with an
 * aperture, of the intensity first averaged over a disk collector of that
 * diameter (what a radiometer of that size reads). For an animation also
 * the same over time at each sample: a sample's time series has its own
 * mean m(x) and variance v(x); time_scintillation is v / m^2 averaged over
 * the samples (m > 0), time_cv its square root, time_above_* the share of
 * (frame, sample) values above 1.5 and 2 m(x), and flashes the upward
 * crossings of 1.5 m(x) a sample makes per second of scene time (cyclic
 * over the loop when the frames span it; the frame rate 1 / frame_interval
 * resolves at most 1 / (2 frame_interval) a second, and a flash shorter
 * than a frame is missed). Every per-depth array holds count x channels
 * values, [depth][channel]; depth[] holds count. The arrays are malloc'd
 * for the caller (ct_focus_free). */
typedef struct ct_focus {
    size_t count;             /* depths */
    size_t channels;          /* 1, or the table's channels */
    double *depth, *mean, *max, *scintillation;
    double *cv, *above_1_5, *above_2;
    double *time_scintillation, *time_cv;      /* animations (frames > 1); */
    double *time_above_1_5, *time_above_2;     /* else NULL */
    double *flashes;          /* [1/s] of scene time; NaN without the times */
    double frame_interval;    /* [s] between frames (the sidecar's times); 0
                                 if unknown */
    int cyclic;               /* the frames span the loop: counted around it */
    double aperture;          /* the collector's diameter [m]; 0: the samples */
    size_t frames;            /* an animation's frames, pooled per depth (what
                                 field data report); 1 for a table or slice */
    int depths_known;         /* depth[] in meters from the sidecar; else the index */
    double first_focus;       /* depth of the first maximum of S^2 (channel 0),
                                 a parabola through it and its neighbours; NaN
                                 if S^2 still rises at the last depth */
    double first_focus_s2;    /* S^2 there */
    double brightest;         /* depth of the largest maximum intensity */
} ct_focus;
CT_API ct_status ct_focus_read(const char *path, ct_focus *focus);
/* The same through a disk collector of diameter aperture [m] (tables and
 * animations, not sections; the sidecar's dx needed; at least a pixel:
 * CT_EINVAL below). Each pixel of the collector weighs by the part of it
 * inside the disk (8 x 8 points a pixel). */
CT_API ct_status ct_focus_read_aperture(const char *path, double aperture, ct_focus *focus);
/* The statistics as JSON (one object; file names the table: what caustab
 * focus --json prints, and a build's --stats file) and as CSV (a header,
 * then a row a depth and channel, the channel's index last where there are
 * several) to out. A statistic not computed is null (JSON) or nan (CSV).
 * CT_EIO if out reports a write error. */
CT_API ct_status ct_focus_write_json(const ct_focus *focus, const char *file, FILE *out);
CT_API ct_status ct_focus_write_csv(const ct_focus *focus, FILE *out);
CT_API void ct_focus_free(ct_focus *focus);

/* ----------------------------------------------------------------- tonemap */

/* A linear HDR render (OpenEXR R, G, B or one gray channel: POV-Ray +FE,
 * Blender) to an 8-bit sRGB PNG at out, written under a temporary name:
 * luminance L = 2^exposure times the render's is mapped to
 * L (1 + L / white^2) / (1 + L) (Reinhard et al. 2002, eq. 4), hue kept.
 * *w, *h: the image's size; *white_share: the share of pixels at full
 * white. Errors: CT_EINVAL (exposure not finite, white not > 0), CT_ENOENT,
 * CT_EFORMAT, CT_EIO, CT_ENOMEM. */
CT_API ct_status ct_tonemap(const char *in, const char *out, double exposure, double white, size_t *w, size_t *h,
                     double *white_share);

#ifdef __cplusplus
}
#endif
#endif
