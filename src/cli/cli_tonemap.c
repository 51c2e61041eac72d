/*
 * cli_tonemap.c -- caustab tonemap: the command line of ct_tonemap (an
 * HDR EXR render to an sRGB PNG; the curve is described there).
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

struct tonemap {
    const char *in, *out;
    double exposure, white;
};

const struct cli_flag cli_tonemap_flags[] = {
    {"-o", "OUT.png", "the sRGB PNG to write"},
    {"--exposure", "STOPS", "scale the render by 2^STOPS first (default 0)"},
    {"--white", "W", "the luminance that maps to white, > 0 (default 8)"},
    {"--quiet", NULL, "no summary line"},
};
const size_t cli_tonemap_flag_count = sizeof cli_tonemap_flags / sizeof cli_tonemap_flags[0];

static void tonemap_help(FILE *fp)
{
    fprintf(fp, "usage: caustab tonemap IN.exr -o OUT.png [--exposure STOPS] [--white W]\n\n"
                "A linear HDR render (OpenEXR R, G, B or one gray channel) to an 8-bit sRGB PNG:\n"
                "luminance L = 2^STOPS x the render's is mapped by L (1 + L/W^2) / (1 + L), which is\n"
                "~L in the shadows and reaches white only at L = W; hues are kept.\n\n");
    for (size_t i = 0; i < cli_tonemap_flag_count; i++) {
        char left[40];
        const struct cli_flag *f = &cli_tonemap_flags[i];
        snprintf(left, sizeof left, "%s%s%s", f->name, f->metavar ? " " : "", f->metavar ? f->metavar : "");
        fprintf(fp, "  %-18s %s\n", left, f->help);
    }
}

static int parse_real(const char *flag, const char *arg, double *v, int positive)
{
    char *end;
    *v = arg ? strtod(arg, &end) : NAN;
    if (!arg || end == arg || *end || !isfinite(*v) || (positive && !(*v > 0)))
        return cli_usage_error("tonemap %s: '%s': accepted: a %snumber", flag, arg ? arg : "",
                               positive ? "positive " : "");
    return 0;
}

int cli_tonemap(int argc, char **argv)
{
    struct tonemap t = {.exposure = 0, .white = 8};
    int quiet = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i], *next = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) return tonemap_help(stdout), 0;
        if (!strcmp(a, "-o") && next) t.out = argv[++i];
        else if (!strcmp(a, "--exposure")) {
            if (parse_real(a, next, &t.exposure, 0)) return CLI_EXIT_USAGE;
            i++;
        } else if (!strcmp(a, "--white")) {
            if (parse_real(a, next, &t.white, 1)) return CLI_EXIT_USAGE;
            i++;
        } else if (!strcmp(a, "--quiet")) quiet = 1;
        else if (a[0] == '-' || t.in)
            return cli_usage_error("tonemap: unexpected '%s' (see caustab tonemap --help)", a);
        else t.in = a;
    }
    if (!t.in || !t.out) return tonemap_help(stderr), CLI_EXIT_USAGE;
    if (!ct_path_has_extension(t.out, ".png"))
        return cli_usage_error("tonemap -o %s: accepted: a .png path", t.out);
    size_t w = 0, h = 0;
    double share = 0;
    ct_status st = ct_tonemap(t.in, t.out, t.exposure, t.white, &w, &h, &share);
    if (st != CT_OK) return fprintf(stderr, "caustab: %s\n", cli_library_error()), cli_exit_code(st);
    if (!quiet)
        fprintf(stderr, "caustab: tonemap %s: %zu x %zu, exposure %+.2f stops, white %g: %.2f%% of pixels at full white\n",
                t.out, w, h, t.exposure, t.white, 100 * share);
    return 0;
}
