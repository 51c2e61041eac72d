/*
 * propagate/rays.h -- geometric optics by rays (rays.c; not installed):
 * the sun refracted exactly (Snell) at the surface's trigonometric
 * interpolant, S x S rays per pixel splatted into the grid at each depth.
 */
#ifndef CT_PROPAGATE_RAYS_H
#define CT_PROPAGATE_RAYS_H

#include "screen/light.h"

typedef struct ct_rays ct_rays;
ct_status ct_rays_create(size_t n, size_t supersample, double tile, ct_rays **out);
/* Traces heights h [N x N, m]: a ray whose start is in shadow
 * (screen/shadow.c) or whose facet faces away from the sun carries no
 * power. */
ct_status ct_rays_set_heights(ct_rays *r, const double *h, const ct_refraction *light);
/* The share of the rays in shadow. */
double ct_rays_shadowed(const ct_rays *r);
void ct_rays_intensity(const ct_rays *r, double z, ct_precision precision, void *out);
void ct_rays_destroy(ct_rays *r);

#endif
