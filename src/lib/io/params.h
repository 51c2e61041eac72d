/*
 * io/params.h -- the one description of a table's parameters (params.c;
 * not installed): each recorded parameter is one line of a table -- its
 * key, unit, kind, where it lives in ct_table_info, when it applies, and
 * its names in a .vdb's metadata and an EXR's attributes. The JSON sidecar
 * and the table id that --resume compares (sidecar.c), the .vdb's metadata
 * and the EXR attributes are all written from it, so a new parameter is a
 * field and a line here, recorded everywhere at once.
 */
#ifndef CT_IO_PARAMS_H
#define CT_IO_PARAMS_H

#include "core/base.h"
#include "caustab/job.h"  /* ct_table_info */
#include <stdio.h>

/* How a parameter is held and written. */
enum ct_param_kind {
    CT_PARAM_REAL,   /* a double: JSON %.17g, VDB double, EXR double */
    CT_PARAM_COUNT,  /* a size_t: JSON integer */
    CT_PARAM_NAME,   /* an enum spelled by names.c: JSON string, VDB string */
    CT_PARAM_BOOL,   /* an int flag: JSON true/false, VDB double 1 or 0 */
    CT_PARAM_TEXT,   /* a string: JSON string, VDB string */
    CT_PARAM_MEMBERS /* a composite the sidecar writes by a function of its own */
};

/* A parameter's value, as a file takes it. */
struct ct_param_value {
    enum ct_param_kind kind; /* REAL, COUNT, BOOL (0 or 1 in count) or TEXT
                                (a name resolved to its text) */
    double real;
    size_t count;
    const char *text;
};

/* The files that record parameters besides the sidecar. */
enum ct_param_target { CT_PARAM_VDB, CT_PARAM_EXR };

/* Text to a stream that remembers a failed write (once one failed, no
 * more is written): the sidecar, the table id. */
struct ct_text {
    FILE *fp;
    int failed;
};
void ct_text_put(struct ct_text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The sidecar's members of every parameter of the table (the JSON body,
 * without braces), as the table says them. */
void ct_params_json(struct ct_text *t, const ct_table_info *in);

/* fn(user, name, value) for each parameter that the target records, in
 * the table's order; stops at the first nonzero return, which it returns. */
typedef int (*ct_param_fn)(void *user, const char *name, const struct ct_param_value *value);
int ct_params_each(const ct_table_info *in, enum ct_param_target target, ct_param_fn fn, void *user);

#endif
