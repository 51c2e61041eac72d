/*
 * vdb_module.c -- loads the OpenVDB module (libcaustab-vdb.so, the C++ of
 * vdb_shim.cc) on first use and forwards the ct_vdb_* calls to it. OpenVDB
 * and TBB cost ~35 ms of dynamic loading per process (measured: `caustab
 * --help` took 40-75 ms linked with them, 1-2 ms for a C program with FFTW),
 * so only a run that reads or writes a .vdb pays it.
 *
 * Where the module is looked for, first found wins:
 *   1. $CAUSTAB_VDB_MODULE (a path to the .so);
 *   2. beside the object holding this code (the program, or libcaustab.so):
 *      DIR/libcaustab-vdb.so, DIR/caustab/libcaustab-vdb.so (an installed
 *      libcaustab.so: make install puts the module in LIBDIR/caustab/),
 *      DIR/../libcaustab-vdb.so (test programs one folder down),
 *      DIR/../lib/caustab/libcaustab-vdb.so (an installed bin/ next to lib/);
 *   3. the dynamic loader's own search (LD_LIBRARY_PATH, ld.so.cache).
 */
#define _GNU_SOURCE
#include "vdb_shim.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MODULE_NAME "libcaustab-vdb.so"

static const struct ct_vdb_module *module;
static char load_error[4608];  /* a path of up to 4096 bytes and the reason */
static pthread_once_t load_once = PTHREAD_ONCE_INIT;

/* dlopen()s path and takes its table; 0 on success, else the reason kept. */
static int try_load(const char *path)
{
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        snprintf(load_error, sizeof load_error, "%s", dlerror());
        return -1;
    }
    const struct ct_vdb_module *m = dlsym(h, "ct_vdb_module_v1");
    if (!m || m->abi != CT_VDB_MODULE_ABI) {
        snprintf(load_error, sizeof load_error, "%s: not a caustab OpenVDB module of this version", path);
        dlclose(h);
        return -1;
    }
    module = m;
    return 0;
}

static void load(void)
{
    const char *env = getenv("CAUSTAB_VDB_MODULE");
    if (env && *env) {
        try_load(env);
        return;  /* an explicit choice: no silent fallback to another build */
    }
    Dl_info self;
    if (dladdr((void *)load, &self) && self.dli_fname && strchr(self.dli_fname, '/')) {
        static const char *const beside[] = {"/" MODULE_NAME, "/caustab/" MODULE_NAME, "/../" MODULE_NAME,
                                             "/../lib/caustab/" MODULE_NAME};
        size_t dirlen = (size_t)(strrchr(self.dli_fname, '/') - self.dli_fname);
        for (size_t i = 0; i < sizeof beside / sizeof beside[0]; i++) {
            char path[4096];
            if (snprintf(path, sizeof path, "%.*s%s", (int)dirlen, self.dli_fname, beside[i]) < (int)sizeof path &&
                try_load(path) == 0)
                return;
        }
    }
    if (try_load(MODULE_NAME) != 0)
        snprintf(load_error, sizeof load_error,
                 "the OpenVDB module " MODULE_NAME " was not found beside the program nor on the library path "
                 "(build it with make, or set CAUSTAB_VDB_MODULE to its path)");
}

static void *preload_main(void *unused)
{
    (void)unused;
    pthread_once(&load_once, load);
    return NULL;
}

static void start_preload(void)
{
    pthread_attr_t attr;
    pthread_t thread;
    if (pthread_attr_init(&attr) != 0) return;  /* then it loads on first use */
    pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
    pthread_create(&thread, &attr, preload_main, NULL);
    pthread_attr_destroy(&attr);
}

void ct_vdb_preload(void)
{
    static pthread_once_t started = PTHREAD_ONCE_INIT;
    pthread_once(&started, start_preload);
}

int ct_vdb_available(char *err, size_t errlen)
{
    pthread_once(&load_once, load);
    if (module) return 0;
    if (err && errlen) snprintf(err, errlen, "%s", load_error);
    return -1;
}

#define NEED_MODULE(err, errlen) \
    do {                                           \
        if (ct_vdb_available(err, errlen) != 0) return -1; \
    } while (0)

int ct_vdb_create(ct_vdb **out, size_t nx, size_t ny, size_t nz, double dx, double dz, double z0, int color,
                  double tolerance, int z_up, int threads, char *err, size_t errlen)
{
    *out = NULL;
    NEED_MODULE(err, errlen);
    return module->create(out, nx, ny, nz, dx, dz, z0, color, tolerance, z_up, threads, err, errlen);
}

int ct_vdb_add_band(ct_vdb *v, const char *name, char *err, size_t errlen)
{
    NEED_MODULE(err, errlen);
    return module->add_band(v, name, err, errlen);
}

int ct_vdb_add_slice(ct_vdb *v, size_t k, const float *slice, const float *rgb, const float *bands, char *err,
                     size_t errlen)
{
    NEED_MODULE(err, errlen);
    return module->add_slice(v, k, slice, rgb, bands, err, errlen);
}

int ct_vdb_meta_double(ct_vdb *v, const char *name, double value, char *err, size_t errlen)
{
    NEED_MODULE(err, errlen);
    return module->meta_double(v, name, value, err, errlen);
}

int ct_vdb_meta_int(ct_vdb *v, const char *name, long value, char *err, size_t errlen)
{
    NEED_MODULE(err, errlen);
    return module->meta_int(v, name, value, err, errlen);
}

int ct_vdb_meta_string(ct_vdb *v, const char *name, const char *value, char *err, size_t errlen)
{
    NEED_MODULE(err, errlen);
    return module->meta_string(v, name, value, err, errlen);
}

int ct_vdb_write(ct_vdb *v, const char *path, char *err, size_t errlen)
{
    NEED_MODULE(err, errlen);
    return module->write(v, path, err, errlen);
}

int ct_vdb_read_info(const char *path, size_t dims[3], double voxel[3], double stats[3], char **meta, char *err,
                     size_t errlen)
{
    *meta = NULL;
    NEED_MODULE(err, errlen);
    return module->read_info(path, dims, voxel, stats, meta, err, errlen);
}

/* A grid exists only if the module was loaded, so these need no check. */

void ct_vdb_destroy(ct_vdb *v)
{
    if (v) module->destroy(v);
}
