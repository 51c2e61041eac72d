/*
 * writer.h -- the interface every output format implements (not installed).
 * A format is one file write_<fmt>.c defining a const struct ct_format and
 * one line in the table in writer.c; nothing else changes.
 */
#ifndef CT_WRITER_H
#define CT_WRITER_H

#include "core/files.h"
#include "io/blob.h"
#include "caustab/job.h"  /* ct_table_info, ct_writer, ct_job (size models) */

/* What a format's size model is told (memory.c, plan.c), and what it
 * answers: the bytes its writer holds while writing, the bytes on disk of
 * the whole output, and its thread time per byte written (measured from the
 * summary's writer times, 512^2 x 64 depths, this machine kind), divided
 * among the encoding threads where it encodes slices apart. */
struct ct_size_in {
    double slice;            /* values of one slice of one channel: M x M */
    double value;            /* bytes of a value: 4 (float) or 8 (double) */
    double channels;         /* 1 .. CT_MAX_CHANNELS (interleaved) */
    double depths, frames;   /* the frames written */
    double threads;          /* >= 1 */
    const ct_output_options *options;
};
struct ct_size_out {
    double held, disk, ns_per_byte;
    int parallel;            /* ns_per_byte is spread over the threads */
    int loads_vdb;           /* the OpenVDB module (~33 MiB) is loaded */
    int at_finish;           /* most of its writing comes after the last slice,
                                not beside the compute (a VDB's tree to disk) */
};

struct ct_format {
    const char *extension;   /* ".npy" */
    /* What -o NAME.ext produces, for a still and for an animation, with
     * NAME standing for the path without its extension; of one depth, if
     * that differs. */
    const char *files_still, *files_animated;
    const char *files_still_one, *files_animated_one;
    int writes_include;      /* also writes NAME.inc (POV-Ray) */
    int writes_sidecar;      /* also writes NAME.json (the .npy's sidecar) */
    /* An animation's frames are separate files, each complete once its
     * last depth is written: writer.c commits (and --resume keeps) them
     * frame by frame. Otherwise every frame is committed at finish. */
    int per_frame;
    /* Allocates *state. Every file is created through files (writer.c owns
     * the set: it renames the files into place when their frame or the
     * table is complete, and removes them on failure). */
    ct_status (*open)(const char *path, const ct_table_info *info, ct_fileset *files, void **state);
    ct_status (*slice)(void *state, size_t frame, size_t depth, const void *slice);
    /* Optional, for formats whose slices encode independently (a file per
     * depth): encode turns a slice into bytes without touching state
     * (thread-safe: any thread, several at once, each with its own blob),
     * and slice_encoded then writes them, in order, on the writing thread.
     * slice must equal encode followed by slice_encoded. */
    ct_status (*encode)(const void *state, size_t frame, size_t depth, const void *slice, ct_blob *blob);
    int (*encodes)(const void *state);  /* optional: whether this output can (options may say no) */
    ct_status (*slice_encoded)(void *state, size_t frame, size_t depth, const ct_blob *blob);
    /* Completes the file(s) after the last slice. */
    ct_status (*finish)(void *state);
    void (*destroy)(void *state);
    /* The size model (above). */
    void (*size)(const struct ct_size_in *in, struct ct_size_out *out);
    /* Optional: a format that needs every slice once before the slices
     * proper (the statistics: each sample's time mean before its series)
     * says so (prepasses, after open) and takes them, every frame's in
     * order, through prepass. */
    int (*prepasses)(const void *state);
    ct_status (*prepass)(void *state, size_t frame, size_t depth, const void *slice);
    /* The channel counts it holds, bit c for c channels (0: any), and why
     * not the others (for the refusal). */
    unsigned channel_counts;
    const char *channels_why;
};

/* Whether w's format wants the slices once before (ct_format.prepass),
 * and the slice for it. */
int ct_writer_wants_prepass(const ct_writer *w);
ct_status ct_writer_prepass(ct_writer *w, size_t frame, size_t depth, const void *slice);
/* Whether a job's outputs make it build its frames twice (an animation's
 * statistics: plan counts it). */
int ct_job_stats_prepass(const ct_job *job);

/* CT_EINVAL naming the format and why, if path's format does not hold
 * channels channels; CT_OK otherwise (and for an unknown format). */
ct_status ct_format_check_channels(const char *path, size_t channels);

/* Writers that encode off the writing thread (writer.c): whether w's
 * format can, encode itself (thread-safe, w is only read), and the ordered
 * write of what encode made; together they equal ct_writer_slice. */
int ct_writer_can_encode(const ct_writer *w);
ct_status ct_writer_encode(const ct_writer *w, size_t frame, size_t depth, const void *slice, ct_blob *blob);
ct_status ct_writer_slice_encoded(ct_writer *w, size_t frame, size_t depth, const ct_blob *blob);
/* ct_writer_finish in two halves (writer.c): what the format kept for the
 * end into its temporaries (writers may run it side by side: it touches
 * only w), then the files renamed into place and recorded. */
ct_status ct_writer_finish_files(ct_writer *w);
ct_status ct_writer_commit(ct_writer *w);

/* What the size models are told about a job (memory.c). */
struct ct_size_in ct_job_size_in(const ct_job *job);
/* The format of path by its extension (any case), or NULL: the one place
 * that maps extensions to formats (writers, readers, size models). */
const struct ct_format *ct_format_for(const char *path);

/* What decided a surface's heights, for the metadata of every format: the
 * parameters of its kind only (an ocean's wind and seed, a sine's period,
 * a heightmap's file and PNG height scale), each a number or a text
 * (params.c). Returns how many (at most CT_SURFACE_FIELDS). */
#define CT_SURFACE_FIELDS 16
struct ct_surface_field {
    const char *name;
    const char *text;        /* or NULL: */
    double number;           /* unless integer: */
    int integer;
    unsigned long long whole;
};
size_t ct_surface_fields(const ct_table_info *info, struct ct_surface_field out[CT_SURFACE_FIELDS]);
/* The size model of path's format; 0 if no format has its extension. */
int ct_format_size(const char *path, const struct ct_size_in *in, struct ct_size_out *out);

extern const struct ct_format ct_format_npy;
extern const struct ct_format ct_format_exr;
extern const struct ct_format ct_format_df3;
extern const struct ct_format ct_format_png;
extern const struct ct_format ct_format_vdb;
extern const struct ct_format ct_format_stats;

/* Channels of a slice: 1 (mono) or the channels', interleaved
 * [y][x][channel]. */
static inline size_t ct_info_channels(const ct_table_info *info)
{
    return info->channels ? info->channel_count : 1;
}

/* Bytes of one slice of the table's precision, every channel. */
static inline size_t ct_info_slice_bytes(const ct_table_info *info)
{
    return ct_info_channels(info) * info->out_n * info->out_n * (info->precision == CT_DOUBLE ? sizeof(double) : sizeof(float));
}

/* v rounded to the nearest integer, ties to even, for 0 <= v < 2^51:
 * what rint() and lrint() give in the default rounding mode, without the
 * call, so that a quantizing loop vectorizes (adding and removing 1.5 x
 * 2^52 leaves the integer; -std=c11 keeps GCC from folding it away). */
static inline double ct_round_even(double v) { return (v + 0x1.8p52) - 0x1.8p52; }

/* Value k of a slice (any precision) as a double. */
static inline double ct_slice_value(const ct_table_info *info, const void *slice, size_t k)
{
    return info->precision == CT_DOUBLE ? ((const double *)slice)[k] : ((const float *)slice)[k];
}

/* The slice as N*N floats: the intensity, or for channels their weighted
 * sum (ct_channel.weight: BT.709 luminance for R, G, B, the mean of a
 * list of wavelengths), the scalar that volume formats hold. */
void ct_slice_luminance(const ct_table_info *info, const void *slice, float *out);


/* Depth spacing of a volume format (df3, vdb): the depths must increase
 * uniformly; a single depth gets dz = dx. fmt names the format in errors. */
ct_status ct_info_uniform_dz(const char *path, const char *fmt, const ct_table_info *info, double *dz);

/* Writes NAME.inc for -o NAME.ext into files (pov_include.c): common
 * declarations prefixed by the stem, then extra(fp, prefix, stem, user). */
ct_status ct_pov_include(ct_fileset *files, const char *out_path, const ct_table_info *info, const char *what,
                         void (*extra)(FILE *fp, const char *prefix, const char *stem, void *user), void *user);

/* The .npy header of a table (write_npy.c) into buf: its length, 0 if
 * size is too small (CT_NPY_HEADER_MAX always suffices). */
#define CT_NPY_HEADER_MAX 320
size_t ct_npy_table_header(const ct_table_info *info, unsigned char *buf, size_t size);

/* The pieces of a df3 (write_df3.c), for the one written by several
 * processes (shared.c): the 6-byte header; luminances to 8- or 16-bit
 * big-endian voxels, max mapping to the top value; the file of frame f
 * (malloc'd); NAME.inc with the scale, into files. */
#define CT_DF3_HEADER 6
ct_status ct_df3_check(const char *path, const ct_table_info *info, int *bits);  /* what a df3 can hold; its bits */
void ct_df3_header(const ct_table_info *info, unsigned char head[CT_DF3_HEADER]);
void ct_df3_quantize(const float *lum, size_t count, double max, int bits, unsigned char *out);
char *ct_df3_frame_path(const char *path, const ct_table_info *info, size_t frame);
ct_status ct_df3_include(ct_fileset *files, const char *path, const ct_table_info *info, double max, int bits);

/* Single images for the writers of other shapes (write_section.c,
 * write_surface.c): a FLOAT EXR of channel_count interleaved channels with
 * double attributes, and a 16-bit gray PNG with gAMA 1.0, written to tmp
 * (path names them in messages). */
ct_status ct_exr_write_channels(const char *tmp, const char *path, size_t w, size_t h, const float *data,
                                const char *const *channels, size_t channel_count, const char *const *names,
                                const double *values, size_t count);
ct_status ct_png_write_gray16(const char *tmp, const char *path, const uint16_t *px, size_t w, size_t h);
/* in[0..n-1] as a zlib stream of deflate blocks of at most block bytes
 * (0: the most, 65535) coding literals only, each block with its own
 * Huffman code or stored (deflate.c), appended to out->data (out->size
 * advanced).
 * Returns 0, or -1 out of memory. */
int ct_deflate_literals(ct_blob *out, const unsigned char *in, size_t n, size_t block);
/* An 8-bit RGB PNG tagged sRGB: px already encoded (caustab tonemap). */
ct_status ct_png_write_srgb8(const char *tmp, const char *path, const uint8_t *px, size_t w, size_t h);

/* The sRGB transfer curve (IEC 61966-2-1) of a linear value in [0, 1]
 * (write_png.c: PNG slices, tonemap). */
double ct_srgb_encode(double v);

/* The pct-th percentile of v[0..n-1], nearest rank; v is reordered
 * (write_png.c: the tone mapping of every PNG). */
float ct_percentile(float *v, size_t n, double pct);
/* The percentile a PNG maps to white: --png-percentile, else 99.5. */
static inline double ct_png_percentile(const ct_output_options *op)
{
    return op->png_percentile > 0 ? op->png_percentile : 99.5;
}
/* A PNG slice's white: the P-th percentile of its values (every channel;
 * 1 if that is 0); sorted is n^2 x channels floats of scratch. */
double ct_png_white(const ct_table_info *info, const void *slice, float *sorted);

/* The height field that made a table (write_surface.c), .npy or .exr:
 * PATH for a still (frame 0), PATH with ".FFFF" before the extension for
 * frame FFFF (from 1) of an animation. */
ct_status ct_surface_write(const char *path, const double *h, size_t n, double tile, double time, size_t frame);

/* The outputs of a vertical slice (write_section.c): data is depth_count x n. */
ct_status ct_section_write(const char *path, const ct_table_info *info, const void *data);

#endif
