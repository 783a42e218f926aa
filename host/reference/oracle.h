/* oracle.h — host brute-force closest and any hit in double precision.
 *
 * The tests' oracle for every kernel. Watertight in the sense of Woop,
 * Benthin and Wald 2013 (the same shear and edge functions as the kernels,
 * evaluated in double), tmin <= t < tmax, no backface culling. */
#ifndef SGRT_HOST_ORACLE_H
#define SGRT_HOST_ORACLE_H

#include "scene/scene.h"
#include "sgrt/sgrt.h"

/** Intersect one triangle (double precision). Returns 1 and fills t, u, v on a hit in [tmin, tmax). */
int sgrt_oracle_triangle(const sgrt_ray *ray, const float v0[3], const float v1[3], const float v2[3],
                         double *t, double *u, double *v);
/** Absolute tolerance for a float kernel's t against the oracle's t of a
 *  hit on triangle ref->prim: 1e-5 of the magnitude the float computation
 *  works at, max(t, (|o| + t |d| + max_k |v_k - o|) / |d|) with max-norm
 *  magnitudes over the triangle's vertices v_k. A huge triangle (a stadium
 *  floor) makes t coarser than the ray alone would. */
double sgrt_oracle_t_tolerance(const sgrt_scene *scene, const sgrt_ray *ray, const sgrt_hit *ref);
/** Closest hit over all triangles of the scene; hit->prim = SGRT_NO_HIT, t = +inf on a miss. */
void sgrt_oracle_closest(const sgrt_scene *scene, const sgrt_ray *ray, sgrt_hit *hit);
/** 1 when some triangle is hit in [tmin, tmax); *hit gets the first found (lowest id). */
int sgrt_oracle_any(const sgrt_scene *scene, const sgrt_ray *ray, sgrt_hit *hit);

#endif
