/*
 * pov_include.c -- NAME.inc beside a .df3 or .exr output: what a POV-Ray
 * scene needs to place, scale and animate the table, so scenes hard-code
 * nothing the table knows. Every identifier starts with the file's stem
 * ("pool_floor.exr" -> pool_floor_Tile ...), so one scene can include the
 * tables it reads side by side. Lengths in meters, times in seconds.
 */
#define _POSIX_C_SOURCE 200809L
#define CT_UNSTABLE_API  /* caustab/unstable.h: the plumbing it implements or uses */
#include "core/files.h"
#include "io/writer.h"
#include "screen/light.h"  /* the sun's angles */
#include "core/base.h"
#include "caustab/unstable.h"

#include <ctype.h>
#include <math.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

/* The stem of out_path as a POV-Ray identifier prefix. */
static void make_prefix(const char *out_path, char *buf, size_t size)
{
    const char *slash = strrchr(out_path, '/'), *base = slash ? slash + 1 : out_path;
    size_t len = strlen(base) - strlen(ct_path_extension(base)), o = 0;
    if (len && isdigit((unsigned char)base[0]) && o + 2 < size) buf[o++] = 'T', buf[o++] = '_';
    for (size_t i = 0; i < len && o + 1 < size; i++)
        buf[o++] = isalnum((unsigned char)base[i]) ? base[i] : '_';
    buf[o] = 0;
}

static void common(FILE *fp, const char *p, const char *stem, const ct_table_info *in)
{
    fprintf(fp, "#declare %s_Stem = \"%s\"; // file names start with this\n", p, stem);
    fprintf(fp, "#declare %s_N = %zu;\n#declare %s_Tile = %.9g;\n#declare %s_Dx = %.9g;\n", p, in->out_n, p, in->tile,
            p, in->dx);
    fprintf(fp, "#declare %s_Depth_Count = %zu;\n#declare %s_Depths = array[%zu] {", p, in->depth_count, p,
            in->depth_count);
    for (size_t d = 0; d < in->depth_count; d++) fprintf(fp, "%s%.9g", d ? ", " : "", in->depths[d]);
    fprintf(fp, "};\n#declare %s_Z0 = %.9g;\n#declare %s_Z1 = %.9g;\n", p, in->depths[0], p,
            in->depths[in->depth_count - 1]);
    fprintf(fp, "#declare %s_Animated = %d;\n#declare %s_Frames = %zu;\n#declare %s_Loop = %.9g;\n", p,
            in->animated ? 1 : 0, p, in->frame_count, p, in->surface ? in->surface->loop : 0.0);
    fprintf(fp, "#declare %s_Speed = %.9g; // the water's time scale (1 = real time)\n", p,
            in->surface ? in->surface->speed : 1.0);
    fprintf(fp, "#declare %s_Wavelength = %.9g;\n#declare %s_Ior = %.9g;\n", p, in->wavelength, p, in->ior);
    /* the sun the table was lit by, so the scene's light can match it:
     * degrees; _Sun_Dir points toward the sun in POV-Ray's world (x, -depth, y) */
    double e = ct_sun_elevation_deg(&in->sun) * (3.14159265358979323846 / 180), a = in->sun.azimuth_deg * (3.14159265358979323846 / 180);
    fprintf(fp, "#declare %s_Sun_Elevation = %.9g;\n#declare %s_Sun_Azimuth = %.9g;\n#declare %s_Sun_Radius = %.9g;\n",
            p, ct_sun_elevation_deg(&in->sun), p, in->sun.azimuth_deg, p, in->sun.radius_deg);
    fprintf(fp, "#declare %s_Irradiance = %.9g; // 0: relative values (mean 1)\n", p, in->irradiance);
    fprintf(fp, "#declare %s_Sun_Dir = <%.9g, %.9g, %.9g>;\n", p, ct_sun_zenith_deg(&in->sun) == 0 ? 0 : cos(e) * cos(a),
            sin(e), ct_sun_zenith_deg(&in->sun) == 0 ? 0 : cos(e) * sin(a));
    fprintf(fp, "// frame index for clock in [0, 1) over one loop: frames are 0 .. %s_Frames - 1\n"
                "#macro %s_Frame_Of(Clock) mod(floor(Clock * %s_Frames + 0.5), %s_Frames) #end\n", p, p, p, p);
}

ct_status ct_pov_include(ct_fileset *files, const char *out_path, const ct_table_info *in, const char *what,
                         void (*extra)(FILE *fp, const char *prefix, const char *stem, void *user), void *user)
{
    char *path = ct_path_with_suffix(out_path, ".inc"), *tmp;
    if (!path) CT_FAIL(CT_ENOMEM, "%s: out of memory", out_path);
    ct_status st = ct_fileset_add(files, path, &tmp);
    FILE *fp = st == CT_OK ? fopen(tmp, "w") : NULL;
    if (st == CT_OK && !fp) st = ct_fail(CT_EIO, "%s: cannot open: %s", path, strerror(errno));
    if (fp) {
        char prefix[128];
        const char *slash = strrchr(out_path, '/');
        char *stem = ct_path_with_suffix(slash ? slash + 1 : out_path, "");
        make_prefix(out_path, prefix, sizeof prefix);
        fprintf(fp, "// caustab %s: %s. Intensity is relative to the incident irradiance (mean 1).\n",
                CT_VERSION, what);
        common(fp, prefix, stem ? stem : "", in);
        extra(fp, prefix, stem ? stem : "", user);
        free(stem);
        if (ferror(fp) | (fclose(fp) != 0)) st = ct_fail(CT_EIO, "%s: write failed: %s", path, strerror(errno));
    }
    free(path);
    return st;
}
