/*
 * io/manifest.h -- the resume manifest NAME.ext.frames of an animated
 * output (manifest.c; not installed). Units are frame indices from 0, or
 * CT_UNIT_ALL for a format that writes every frame in one commit.
 */
#ifndef CT_IO_MANIFEST_H
#define CT_IO_MANIFEST_H

#include "core/base.h"

#define CT_UNIT_ALL SIZE_MAX
typedef struct ct_manifest ct_manifest;
/* This run writes frames [begin, end) (end 0: all); a range run keeps its
 * own list, NAME.ext.frames.AAAA-BBBB, so ranges run side by side; a whole
 * run's first commit merges and removes them. resume: read every list of
 * the output and keep the units whose files all verify (size and CRC-32)
 * under the same job id (CT_RESUME_SIZES: the size only, the list's CRC
 * taken as it is, for lists just written by the ranks of one run).
 * Nothing is written until the first ct_manifest_record. */
#define CT_RESUME_SIZES 2
ct_status ct_manifest_open(const char *out_path, const char *job_id, size_t units, size_t begin, size_t end,
                           int resume, ct_manifest **out);
int ct_manifest_complete(const ct_manifest *m, size_t unit);
/* Why a resume keeps less than it could (the first reason), or NULL. */
const char *ct_manifest_note(const ct_manifest *m);
/* Records a committed unit: the size and CRC-32 of each file, synced. */
ct_status ct_manifest_record(ct_manifest *m, size_t unit, char *const *paths, size_t count);
/* At the end of a whole run: writes the list if nothing was recorded (a
 * resume that found every frame, perhaps in range lists, writes them into
 * one). */
ct_status ct_manifest_finish(ct_manifest *m);
void ct_manifest_close(ct_manifest *m);

#endif
