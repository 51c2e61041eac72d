/*
 * cli_tonemap.c -- caustab tonemap: the command line of ct_tonemap (an
 * HDR EXR render to an sRGB PNG; the curve is described there). Its
 * options are rows of the option table (cli_options.c).
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <stdio.h>
#include <string.h>

int cli_tonemap(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) return cli_print_help(stdout, CLI_TONEMAP), 0;
    struct cli c;
    int rc = cli_parse(&c, CLI_TONEMAP, argc, argv);
    if (rc) return cli_free(&c), rc;
    size_t w = 0, h = 0;
    double share = 0;
    ct_status st = ct_tonemap(c.inputs[0], c.outputs[0], c.exposure, c.white, &w, &h, &share);
    if (st != CT_OK) rc = (fprintf(stderr, "caustab: %s\n", cli_library_error()), cli_exit_code(st));
    else if (!c.quiet)
        fprintf(stderr, "caustab: tonemap %s: %zu x %zu, exposure %+.2f stops, white %g: %.2f%% of pixels at full white\n",
                c.outputs[0], w, h, c.exposure, c.white, 100 * share);
    cli_free(&c);
    return rc;
}
