/*
 * cli.h -- the caustab command line's option parser (cli_options.c), apart
 * from main.c so that it can be fuzzed and tested without running jobs.
 * One table drives parsing and --help. Errors are one line on stderr
 * naming the flag, the value and what is accepted.
 */
#ifndef CT_CLI_H
#define CT_CLI_H

#define CT_UNSTABLE_API  /* the program uses caustab/unstable.h: its own plumbing */
#include "caustab.h"
#include "caustab/unstable.h"
#include <stdint.h>
#include <stdio.h>

#define CLI_EXIT_USAGE 2
#define CLI_EXIT_IO 1
#define CLI_MAX_OUTPUTS 16
#define CLI_MAX_DEPTHS CT_MAX_DEPTHS
#define CLI_MAX_FRAMES CT_MAX_FRAMES

/* The commands; the first three make or plan tables (the job's options). */
enum cli_mode { CLI_BUILD, CLI_SLICE, CLI_PLAN, CLI_INFO, CLI_FOCUS, CLI_TONEMAP };
#define CLI_MODE_COUNT 6
#define CLI_MAX_INPUTS 256

struct cli {
    enum cli_mode mode;
    ct_job job;
    double *depths;
    size_t depth_count, depth_capacity;
    double *times;
    size_t frames;
    double time0;
    const char *outputs[CLI_MAX_OUTPUTS];
    size_t output_count;
    const char *heightmap;
    double height_scale;
    int size_given, quiet;
    int wavelength_given; /* --wavelength: only the wave propagators have one */
    int ior_given;        /* --ior: mono only (colour channels have their own) */
    int no_fresnel;       /* --no-fresnel: a preset's Fresnel weights off */
    double salinity;      /* --salinity, or the preset's (sea: 35) [per mille] */
    int salinity_given;
    const char *rms_given;/* --rms-height or --rms-slope, whichever was given: not both */
    int sky_given;        /* --sky: else the sky follows the water (clear with it) */
    double *heights;
    int json;             /* caustab plan --json */
    int ranks;            /* caustab plan --ranks R: the run of build/caustab-mpi on R ranks */
    int section_axis;        /* caustab slice: 'x' (--y Y) or 'y' (--x X) */
    double section_position;
    double png_white;        /* --png-white V: every PNG slice's white (0: not given) */
    double *png_whites;      /* V for each depth: job.options.png_white */
    const char *inputs[CLI_MAX_INPUTS]; /* info, focus, tonemap: the files named */
    size_t input_count;
    double exposure, white;  /* tonemap --exposure STOPS, --white W */
    double aperture;         /* focus --aperture D [m]: 0, none */
};

/* Parses the options of a command (argv without the command) into c, from
 * the one option table: for build, slice and plan the job's defaults, then
 * every option, then the checks between them (a --heightmap loaded); for
 * info, focus and tonemap their files and options. Returns 0, or
 * CLI_EXIT_USAGE after printing the error. c's arrays are freed by
 * cli_free, whatever the result. */
int cli_parse(struct cli *c, enum cli_mode mode, int argc, char **argv);
void cli_free(struct cli *c);

/* Whether --help or -h is among a command's arguments. */
int cli_wants_help(int argc, char **argv);

/* The --help text of a command: its usage, then the options it takes. */
void cli_print_help(FILE *fp, enum cli_mode mode);

/* Every option of every command, from the option table, as a Markdown
 * reference (docs/OPTIONS.md) or as the options of the man page (roff:
 * docs/caustab.1). scripts/docs.sh writes both; caustab
 * --options-reference md|man prints them. */
void cli_print_reference(FILE *fp, int roff);

/* The flag that sets a library field (the option table's), or NULL. */
const char *cli_flag_of(ct_field field);
/* The library's last error as the program says it: its flag first when it
 * is about one ("--out-size: out_size 3: accepted 4 .. N = 512"). */
const char *cli_library_error(void);

/* The exit status of a library status: 0 ok, 1 I/O or system, 2 bad input. */
int cli_exit_code(ct_status st);

/* caustab tonemap (cli_tonemap.c): argv without the command; an exit status. */
int cli_tonemap(int argc, char **argv);

/* The processes of one run (cli_ranks.c: one process; src/cli/mpi/ranks.c in
 * build/caustab-mpi: the ranks of MPI_COMM_WORLD). The program splits an
 * animation's frames over them; these are the few collective steps. */
/* Before anything else; the rank count (1 without MPI). */
int cli_ranks_init(int *argc, char ***argv);
int cli_rank(void);
int cli_rank_count(void);
/* This rank failed: the others are told to stop (they poll cli_ranks_stopped). */
void cli_ranks_stop_others(void);
/* Whether another rank has failed (cheap: polled after every slice). */
int cli_ranks_stopped(void);
/* Every rank's exit status in, the run's out (the first failure's: the
 * largest status of those that failed by themselves, not when stopped). */
int cli_ranks_agree(int status, int stopped);
/* buf (size bytes) made the same on every rank: each rank's is either
 * empty (zeros) or the one text, which every rank then holds. */
void cli_ranks_share_text(char *buf, size_t size);
/* At the end of main. */
void cli_ranks_finish(void);

/* A file every rank writes parts of at once (src/cli/mpi/ranks.c: MPI-IO on
 * MPI_COMM_WORLD; cli_ranks.c: POSIX). Open and close are collective;
 * each returns 0 or -1. Writes are independent, from the main thread. */
typedef struct cli_shared_file cli_shared_file;
int cli_shared_open(const char *path, cli_shared_file **out);
int cli_shared_write_at(cli_shared_file *f, uint64_t offset, const void *data, size_t bytes);
int cli_shared_close(cli_shared_file *f);
/* Why the last of them failed. */
const char *cli_shared_error(void);

/* How the ranks share a build (cli_share.c): which frames or slices this
 * rank builds, and the .npy outputs they write together. begin narrows
 * c's job to this rank's share (collective); runs says whether this rank
 * builds anything; slice and fetch are the job's hooks->slice while
 * writes and hooks->fetch while fetches; end
 * (collective, after the job, with its exit status) restores c's job,
 * commits or removes what the ranks wrote together and merges the frame
 * lists, and renumbers res's slowest output among c's; it returns the
 * run's exit status. */
struct cli_share;
/* slices: every output .npy, the frames x depths slices in blocks;
 * frames: an animation of per-frame outputs (and .npy), frames in blocks;
 * units: the same with fewer frames than ranks, slices in blocks, each
 * frame written by the rank that builds its first depth;
 * none: rank 0 builds alone. */
enum cli_share_kind { CLI_SHARE_NONE, CLI_SHARE_FRAMES, CLI_SHARE_SLICES, CLI_SHARE_UNITS };
enum cli_share_kind cli_share_kind(const struct cli *c, int ranks);
struct cli_share *cli_share_create(void);
void cli_share_destroy(struct cli_share *s);
int cli_share_begin(struct cli *c, struct cli_share *s);
int cli_share_runs(const struct cli_share *s);
int cli_share_writes(const struct cli_share *s);
int cli_share_slice(struct cli_share *s, const ct_job *job, size_t frame, size_t depth, const void *values);
int cli_share_fetches(const struct cli_share *s);
int cli_share_fetch(struct cli_share *s, const ct_job *job, size_t frame, size_t depth, void *values);
int cli_share_end(struct cli *c, struct cli_share *s, int rc, int stopped, ct_job_result *res);
/* One line after the summary: what the ranks built together. */
void cli_share_describe(const struct cli *c, const struct cli_share *s, FILE *fp);

/* Slices between ranks (units): a copy of data sent to rank `to` (kept
 * until received; 0 or -1 out of memory); count slices of zeros; a slice
 * received from rank `from` (0 or -1), in the order they were sent; and,
 * at the end, waiting until every send was received. */
int cli_ranks_send_slice(int to, const void *data, size_t bytes);
/* The largest *v of every rank, into *v (collective). */
void cli_ranks_max(double *v);
void cli_ranks_send_filler(int to, size_t bytes, size_t count);
int cli_ranks_recv_slice(int from, void *data, size_t bytes);
void cli_ranks_wait_sends(void);

/* Where usage errors go: stderr when NULL (the fuzz target silences them). */
extern FILE *cli_errors;

/* "caustab: " + the message on cli_errors; returns CLI_EXIT_USAGE. */
int cli_usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

#endif
