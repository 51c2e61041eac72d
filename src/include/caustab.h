/*
 * caustab.h -- the public interface of libcaustab, a builder of volumetric
 * caustic tables: sunlight under a rippling water surface at a stack of
 * depths, by noise-free geometric optics (beams, the default), rays, or
 * waves as in J. Stam's "Random Caustics" (SIGGRAPH 96 sketch).
 * scripts/example_table.c is a complete program against it.
 *
 * The pipeline, one object per stage:
 *
 *   ct_surface     a tileable height field h(x, y, t) on an L x L tile
 *   ct_screen_*    the phase screen psi0 = exp(i k (n-1)/n h), its sampling check
 *   ct_propagator  FFTW plans + spectrum of psi0; intensity |psi|^2 at depth z
 *   ct_stack_run   all depths of one frame, threaded, delivered in depth order
 *   ct_writer      one output file (.npy, ...) fed slice by slice
 *
 * Conventions (everywhere in this header):
 *   - lengths in meters, times in seconds, angles in degrees where named _deg;
 *   - the tile is periodic with side L = tile, N samples per side, dx = L/N;
 *     sample (i, j) sits at x = i*dx, y = j*dx;
 *   - 2D arrays are [y][x] (x fastest), N*N values; a table is
 *     [depth][y][x], and an animation [frame][depth][y][x];
 *   - z is depth below the mean water level, positive down; the screen is at
 *     z = 0 and light travels down;
 *   - intensity is normalized to the incident irradiance: its mean is 1.
 *
 * Errors: every function that can fail returns a ct_status (CT_OK = 0).
 * ct_status_name() names a code; ct_last_error() returns a one-line
 * description of the most recent failure on the calling thread (which value,
 * what is accepted). The library never prints, exits or aborts.
 *
 * Ownership: objects are created by *_create and released by *_destroy;
 * destroy(NULL) does nothing. Arrays passed in are copied unless a function
 * says otherwise; arrays passed out are owned by the caller.
 *
 * Threads: distinct objects may be used from distinct threads. One object may
 * not be used from two threads at once, except where a function says so.
 * FFTW's planner is not thread-safe, and every call that plans transforms --
 * ct_surface_create (an ocean), ct_max_slope,
 * ct_propagator_create, ct_workspace_create, ct_section_create, ct_job_run,
 * ct_section_run, ct_job_plan -- must come from one thread at a time (the
 * library's own threads only execute plans, which FFTW allows).
 */
#ifndef CAUSTAB_H
#define CAUSTAB_H

/* The parts, in the pipeline's order; each can be read alone. */
#include "caustab/core.h"     /* version, limits, errors, names, CT_API */
#include "caustab/surface.h"  /* height fields */
#include "caustab/optics.h"   /* sun, channels, screen, propagators, depth stack */
#include "caustab/io.h"       /* writers, file info, focus, tonemap, shared tables */
#include "caustab/job.h"      /* jobs, hooks, results, planning */

#endif
