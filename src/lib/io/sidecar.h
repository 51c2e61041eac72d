/*
 * io/sidecar.h -- the JSON sidecar and the job id of a table (sidecar.c;
 * not installed).
 */
#ifndef CT_IO_SIDECAR_H
#define CT_IO_SIDECAR_H

#include "caustab/io.h"

/* JSON sidecar with every parameter of the table (sidecar.c), written to
 * tmp (path names it in messages). */
ct_status ct_sidecar_write(const char *tmp, const char *path, const ct_table_info *info);

/* The job id of a table (sidecar.c): 16 hex digits of a 64-bit FNV-1a hash
 * of everything that decides its values and files -- the sidecar's
 * parameters, the heightmap's heights (not only its name), the format options, the program
 * version -- but not the thread count, so two runs of one job agree. */
void ct_table_id(const ct_table_info *info, char id[CT_JOB_ID_LEN + 1]);

#endif
