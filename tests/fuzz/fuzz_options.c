/*
 * fuzz_options.c -- fuzz target for the option parser of every caustab
 * command (src/cli/cli_options.c). The input is a command line, one
 * argument per line (or NUL-separated); the first line picks the command.
 * The parser must answer 0 or 2, never crash, and free what it made; when
 * it accepts, the job it made must be one the library can take: at least
 * one depth, all finite and >= 0, finite times, N in range, an output
 * unless planning, and a memory estimate that does not overflow.
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MAX_ARGS 128

static void check_job(const struct cli *c)
{
    const ct_job *j = &c->job;
    if (j->depth_count < 1 || !j->depths || j->frame_count < 1 || !j->times) abort();
    if (j->surface.n < 4 || j->surface.n > 65536) abort();
    for (size_t d = 0; d < j->depth_count; d++)
        if (!(j->depths[d] >= 0) || !isfinite(j->depths[d])) abort();
    for (size_t f = 0; f < j->frame_count; f++)
        if (!isfinite(j->times[f])) abort();
    if (c->mode != CLI_PLAN && j->output_count < 1) abort();
    if (ct_job_memory(j) == 0) abort();  /* saturates, never wraps to 0 */
}

/* What info, focus and tonemap accept: their files, and tonemap one .png. */
static void check_files(const struct cli *c)
{
    if (c->input_count < 1 || (c->mode != CLI_INFO && c->input_count != 1)) abort();
    if (c->mode == CLI_TONEMAP && (c->output_count != 1 || !ct_path_has_extension(c->outputs[0], ".png"))) abort();
    if (c->mode == CLI_TONEMAP && !(c->white > 0)) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int quiet;
    if (!quiet) cli_errors = fopen("/dev/null", "w"), quiet = 1;
    char *text = malloc(size + 1), *argv[MAX_ARGS];
    if (!text) return 0;
    if (size) memcpy(text, data, size);
    text[size] = 0;
    int argc = 0;
    size_t start = 0;
    for (size_t i = 0; i <= size && argc < MAX_ARGS; i++) {
        if (i < size && text[i] != '\n' && text[i] != 0) continue;
        text[i] = 0;  /* text has size + 1 bytes */
        argv[argc++] = text + start;
        start = i + 1;
    }
    static const struct { const char *name; enum cli_mode mode; } commands[] = {
        {"build", CLI_BUILD}, {"slice", CLI_SLICE}, {"plan", CLI_PLAN},
        {"info", CLI_INFO}, {"focus", CLI_FOCUS}, {"tonemap", CLI_TONEMAP},
    };
    enum cli_mode mode = CLI_BUILD;
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (argc > 0 && strcmp(argv[0], commands[i].name) == 0) mode = commands[i].mode;
    struct cli c;
    int rc = cli_parse(&c, mode, argc - 1, argv + 1);
    if (rc != 0 && rc != CLI_EXIT_USAGE) abort();
    if (rc == 0 && mode <= CLI_PLAN) check_job(&c);
    if (rc == 0 && mode > CLI_PLAN) check_files(&c);
    cli_free(&c);
    free(text);
    return 0;
}
