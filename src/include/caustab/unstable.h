/*
 * caustab/unstable.h -- the plumbing of caustab's own programs: how the
 * ranks of build/caustab-mpi share one .npy or .df3, and what the command
 * line asks of paths and formats. Not part of the stable API: these may
 * change in any version, without a change of soname. Not included by
 * caustab.h; a program that uses them defines CT_UNSTABLE_API before
 * including this header (as zstd's ZSTD_STATIC_LINKING_ONLY), so that
 * nobody depends on them by accident. Its conventions are caustab.h's.
 */
#ifndef CAUSTAB_UNSTABLE_H
#define CAUSTAB_UNSTABLE_H

#ifndef CT_UNSTABLE_API
#error "caustab/unstable.h is the unstable plumbing of caustab's programs: define CT_UNSTABLE_API to use it"
#endif

#include "job.h"

#ifdef __cplusplus
extern "C" {
#endif

/* -------------------------------------------------------- shared tables */

/* One .npy written by several processes at once (build/caustab-mpi:
 * every rank builds its own slices, slice_begin .. end, and writes what
 * hooks->slice gives it at its offset, through MPI-IO):
 * ct_npy_shared_create makes the table's temporary beside -o PATH.npy
 * with its header, at the table's full size, and names it in tmp (size
 * bytes: strlen(path) + 12 suffice); slice f * depth_count + d of the
 * job goes at ct_npy_shared_offset(job, f * depth_count + d), as
 * ct_job_slice_bytes(job) bytes in little-endian order; when every slice
 * is there, ct_npy_shared_commit syncs it, writes the sidecar PATH.json as
 * the job's own .npy writer would (result: of ct_job_run, for the chosen
 * wavelength and the slopes) and renames both into place, all or nothing.
 * Whoever fails on the way removes tmp. */
CT_API ct_status ct_npy_shared_create(const ct_job *job, const char *path, char *tmp, size_t size);
CT_API uint64_t ct_npy_shared_offset(const ct_job *job, size_t slice);
CT_API ct_status ct_npy_shared_commit(const ct_job *job, const ct_job_result *result, const char *tmp, const char *path);
/* The same for -o PATH.df3 (POV-Ray density: one 0..1 scale over the whole
 * table, so in two passes). ct_df3_shared_create makes the temporary of
 * every frame's file, header written, at full size, each named by the
 * file, ".tmp." and token (any short word the processes agree on);
 * ct_df3_shared_place names the temporary that holds slice s and the
 * offset of its voxels there. Pass one: ct_df3_peak of every slice (the
 * largest luminance); the processes agree on the largest of all. Pass two:
 * ct_df3_voxels turns each slice into its ct_df3_voxel_bytes(job) bytes,
 * written at its place. ct_df3_shared_commit then writes NAME.inc with
 * that scale and renames every file into place, all or nothing;
 * ct_df3_shared_discard removes the temporaries (after a failure). */
CT_API ct_status ct_df3_shared_create(const ct_job *job, const char *path, const char *token);
CT_API ct_status ct_df3_shared_place(const ct_job *job, const char *path, const char *token, size_t slice, char *tmp,
                              size_t size, uint64_t *offset);
CT_API ct_status ct_df3_peak(const ct_job *job, const void *slice, double *peak);
CT_API size_t ct_df3_voxel_bytes(const ct_job *job);
CT_API ct_status ct_df3_voxels(const ct_job *job, const void *slice, double peak, void *out);
CT_API ct_status ct_df3_shared_commit(const ct_job *job, const ct_job_result *result, const char *path, const char *token,
                               double peak);
CT_API void ct_df3_shared_discard(const ct_job *job, const char *path, const char *token);

/* Bytes of one slice of the job's outputs: out_size (or N) squared, times
 * the channels, times 4 (float) or 8 (double). */
CT_API size_t ct_job_slice_bytes(const ct_job *job);

/* ---------------------------------------------------- paths and formats */

/* A frame range [range_begin, range_end) of count frames (range_end 0: none)
 * is valid for an animation, and, given path, for its format (per-frame
 * formats only): CT_OK, or CT_EINVAL saying why. The one check of ranges:
 * jobs, plans, writers and the program call it. */
CT_API ct_status ct_check_frame_range(const char *path, int animated, size_t range_begin, size_t range_end, size_t count);
/* The extension of path's last component with its dot (".npy"), or "" if
 * it has none: a dot in a directory's name does not count. */
CT_API const char *ct_path_extension(const char *path);
/* Nonzero if path's extension is ext (".npy"), in any case. */
CT_API int ct_path_has_extension(const char *path, const char *ext);
/* Nonzero if path names a format ct_section_run writes (.npy, .exr, .png). */
CT_API int ct_section_format_supported(const char *path);
/* Nonzero if path names a format job->surface_out can write (.npy, .exr). */
CT_API int ct_surface_format_supported(const char *path);

/* Nonzero if path's format writes an animation's frames as separate files
 * (.vdb, .exr, .png: --frame-range and per-frame --resume apply); zero for
 * the formats that hold every frame together (.npy, .df3) or unknown ones. */
CT_API int ct_writer_per_frame(const char *path);
/* Nonzero if outputs a and b would write the same file (the same path, or
 * NAME.exr and NAME.df3, which both write NAME.inc). */
CT_API int ct_writer_conflict(const char *a, const char *b);
/* The files -o path produces for a table of depth_count depths, e.g.
 * "out/t.dDDDD.exr" (D: depth index from 0, F: frame number from 1), into
 * buf. */
CT_API void ct_writer_files(const char *path, int animated, size_t depth_count, int exr_multipart, char *buf,
                            size_t size);

#ifdef __cplusplus
}
#endif
#endif
