/*
 * example_table.c -- a caustic table through libcaustab's public API: the
 * light under an ocean tile 1 m across, sampled 64 x 64, at three depths,
 * written as a .npy (with its .json sidecar) to the path given.
 *
 * Build against an installed library:
 *     cc example_table.c $(pkg-config --cflags --libs caustab) -o example_table
 *     ./example_table table.npy
 * It equals `caustab build --size 64 --depths 0.1,0.5,1 -o table.npy`: every
 * other parameter is at the defaults both share (ct_job_default).
 */
#include <caustab.h>
#include <stdio.h>

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s OUT.npy\n", argv[0]);
        return 2;
    }
    double depths[] = {0.1, 0.5, 1.0};  /* [m] below the mean water level */
    double time = 0;                     /* [s]: one frame, a still */
    const char *outputs[] = {argv[1]};

    ct_job job;
    ct_job_default(&job);  /* sunlight: beams, the sun's disk, water's ior */
    job.surface.kind = CT_SURFACE_OCEAN;
    job.surface.n = 64;
    job.surface.tile = 1.0;  /* [m] */
    job.surface.seed = 1;
    job.depths = depths, job.depth_count = 3;
    job.times = &time, job.frame_count = 1;
    job.outputs = outputs, job.output_count = 1;

    ct_job_result result;
    if (ct_job_run(&job, NULL, &result) != CT_OK) {
        fprintf(stderr, "example_table: %s\n", ct_last_error());
        return 1;
    }
    printf("%s: 3 x 64 x 64 float32, wavelength %.4g mm, max slope %.3g\n", argv[1], result.wavelength * 1e3,
           result.max_slope);
    return 0;
}
