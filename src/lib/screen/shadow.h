/*
 * screen/shadow.h -- which points of the surface the sun reaches
 * (shadow.c; not installed): under a low sun a wave's crest hides the
 * water behind it from the sun.
 */
#ifndef CT_SCREEN_SHADOW_H
#define CT_SCREEN_SHADOW_H

#include "core/base.h"
#include "screen/light.h"

/* The elevation [deg] below which a surface whose steepest slope toward
 * the sun is toward_sun has shadows: atan(toward_sun) (a surface shadows
 * itself only where some facet rises toward the sun faster than its rays
 * fall). */
double ct_shadow_onset_deg(double toward_sun);

/* The lit points of a periodic M x M height field h [m] ([y][x], x
 * fastest, vertex spacing [m] on both axes) under the sun of light: lit[v]
 * = 1 where the sunlight reaches vertex v before it meets the surface
 * anywhere toward the sun, else 0. Whether a facet faces the sun is the
 * caller's (ct_refract's power); this is the horizon. *shadowed (may be
 * NULL): how many are 0. Deterministic (one thread; no order dependence).
 * Cost O(M (M + K)) with K = (max h - min h) / (tan(elevation) spacing):
 * four M-value rows of scratch. CT_ENOMEM, or CT_OK. */
ct_status ct_shadow_mask(const double *h, size_t m, double spacing, const ct_refraction *light, unsigned char *lit,
                         size_t *shadowed);

/* The lit vertices of a traced surface: f[0] its M x M heights [m], f[1],
 * f[2] its slopes along x and y. *lit is allocated (free()) by
 * ct_shadow_mask, or NULL where no slope toward the sun reaches tan e
 * (nothing can be shadowed: every vertex lit, nothing computed). */
ct_status ct_shadow_vertices(double *const f[3], size_t m, double spacing, const ct_refraction *light,
                             unsigned char **lit);

#endif
