/*
 * vdb_shim.h -- the C face of the one C++ translation unit (vdb_shim.cc)
 * that talks to OpenVDB. The C++ is a shared module, libcaustab-vdb.so,
 * loaded by vdb_module.c the first time one of these functions is called
 * (so a run without .vdb files loads no OpenVDB, TBB or C++ runtime); if
 * it cannot be loaded every function fails with a message that says where
 * it was looked for. Every function catches every exception and returns
 * 0 on success or -1 with a message in err (at most errlen bytes).
 * A ct_vdb is one FloatGrid "density" (fog volume, background 0) being
 * filled slice by slice: index (i, j, k) = (x, y, depth index); for a
 * colour table also a Vec3SGrid "Cd" (Houdini's name for colour; Blender
 * reads any grid by name through an Attribute node) of the same layout,
 * and for a table of wavelengths one FloatGrid a channel, named by it.
 */
#ifndef CT_VDB_SHIM_H
#define CT_VDB_SHIM_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ct_vdb ct_vdb;

/* A grid of nx x ny x nz voxels of size (dx, dx, dz) [m], world origin at
 * (0, 0, z0): world (x, y, z) = (i dx, j dx, z0 + k dz), +z down; z_up:
 * (i dx, j dx, -(z0 + k dz)), a z-up world. Voxels within tolerance of 0
 * stay inactive (background 0). OpenVDB's parallel work for this grid
 * (copying slices in, compressing leaves) runs on at most threads threads
 * (a TBB arena; 0: as many as TBB likes). */
int ct_vdb_create(ct_vdb **out, size_t nx, size_t ny, size_t nz, double dx, double dz, double z0, int color,
                  double tolerance, int z_up, int threads,
                  char *err, size_t errlen);
/* Adds a FloatGrid of that name (unique, not "density" or "Cd") beside
 * the density, before the first slice: the grids added are the bands that
 * ct_vdb_add_slice fills, in the order added. */
int ct_vdb_add_band(ct_vdb *v, const char *name, char *err, size_t errlen);
/* Copies slice k (nx*ny floats, [y][x]) into the density tree, (with
 * color) rgb (nx*ny*3 floats, [y][x][channel]) into the colour tree, and
 * (with bands) bands (nx*ny*B floats, [y][x][band]) into the bands'. */
int ct_vdb_add_slice(ct_vdb *v, size_t k, const float *slice, const float *rgb, const float *bands, char *err,
                     size_t errlen);
int ct_vdb_meta_double(ct_vdb *v, const char *name, double value, char *err, size_t errlen);
int ct_vdb_meta_int(ct_vdb *v, const char *name, long value, char *err, size_t errlen);
int ct_vdb_meta_string(ct_vdb *v, const char *name, const char *value, char *err, size_t errlen);
/* Writes the grid (Blosc compressed) to path. */
int ct_vdb_write(ct_vdb *v, const char *path, char *err, size_t errlen);
/* Reads the first float grid of path: active bounding box dims, voxel size,
 * min/max/mean of the active values, and its metadata as "key: value"
 * lines (malloc'd, for free()). */
int ct_vdb_read_info(const char *path, size_t dims[3], double voxel[3], double stats[3], char **meta,
                     char *err, size_t errlen);
void ct_vdb_destroy(ct_vdb *v);
/* 0 if the module is (or can now be) loaded, else -1 and the reason in err.
 * Thread-safe; the module is loaded at most once and never unloaded. */
int ct_vdb_available(char *err, size_t errlen);
/* Starts loading the module on a thread of its own (once; if no thread can
 * be made, it loads on first use): a job that will write a .vdb calls it
 * before its single-threaded set-up, so the ~40 ms of dynamic loading run
 * on the other core. ct_vdb_available() then waits for it. */
void ct_vdb_preload(void);

/* The module's one exported symbol, "ct_vdb_module_v1": the functions above
 * (but ct_vdb_available) in this order. abi must equal CT_VDB_MODULE_ABI. */
#define CT_VDB_MODULE_ABI 5
struct ct_vdb_module {
    int abi;
    int (*create)(ct_vdb **, size_t, size_t, size_t, double, double, double, int, double, int, int, char *, size_t);
    int (*add_band)(ct_vdb *, const char *, char *, size_t);
    int (*add_slice)(ct_vdb *, size_t, const float *, const float *, const float *, char *, size_t);
    int (*meta_double)(ct_vdb *, const char *, double, char *, size_t);
    int (*meta_int)(ct_vdb *, const char *, long, char *, size_t);
    int (*meta_string)(ct_vdb *, const char *, const char *, char *, size_t);
    int (*write)(ct_vdb *, const char *, char *, size_t);
    int (*read_info)(const char *, size_t[3], double[3], double[3], char **, char *, size_t);
    void (*destroy)(ct_vdb *);
};

#ifdef __cplusplus
}
#endif
#endif
