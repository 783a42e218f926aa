/* exact_rays.h — the ray classes on which the triangle test must decide as
 * exact arithmetic does (docs/exactness.md), and the comparison of a
 * trace's hits with the double-precision host oracle. Shared by the test
 * tests/kernel/test_exact.c and the measurement tests/tools/exactness.c;
 * no cmocka here. */
#ifndef SGRT_TEST_EXACT_RAYS_H
#define SGRT_TEST_EXACT_RAYS_H

#include <stdint.h>

#include "scene/scene.h"
#include "sgrt/sgrt.h"

/** Telephoto primary rays: a camera `diameters` scene diameters from the
 *  centre of the scene's box (direction (0.6, 0.3, 0.74) from it, looking
 *  at the centre) whose vertical field of view covers 0.8 of the box's
 *  diameter (fov_deg > 0 overrides it), w x h rays in sgrt_rays_primary's
 *  order. Caller frees. */
sgrt_ray *sgrt_xr_telephoto(const sgrt_scene *s, double diameters, double fov_deg, uint32_t w, uint32_t h);
/** n rays from origins at distance `diameters` scene diameters from the
 *  box's centre in uniformly random directions, each aimed at a uniformly
 *  random point of the box. Caller frees. */
sgrt_ray *sgrt_xr_far_origins(const sgrt_scene *s, double diameters, uint32_t n, uint64_t seed);
/** n rays aimed at vertices and edge midpoints (alternately) of random
 *  triangles among [first, first + count), from origins at distance `dist`
 *  of the aimed point in random directions (inside the scene's box when
 *  inside is set: the distance is then shortened to stay in the box).
 *  Caller frees. */
sgrt_ray *sgrt_xr_edge_rays(const sgrt_scene *s, uint32_t first, uint32_t count, double dist, int inside,
                            uint32_t n, uint64_t seed);
/** n short diffuse rays: origins at random points of the triangles of area
 *  at least min_area (a 2^-20 relative offset along the normal to the side
 *  of the box's centre), cosine-distributed directions about that normal.
 *  Caller frees; *n_out is n, or 0 when no triangle is large enough. */
sgrt_ray *sgrt_xr_diffuse(const sgrt_scene *s, double min_area, uint32_t n, uint64_t seed, uint32_t *n_out);

/** One diffuse bounce per hit: origin at the hit point (from its
 *  barycentrics, in double, rounded to float) offset by 2^-20 of its
 *  largest coordinate along the normal facing the incoming ray, direction
 *  cosine-distributed about that normal. Misses give no ray. Caller frees;
 *  *n_out rays. */
sgrt_ray *sgrt_xr_bounce(const sgrt_scene *s, const sgrt_ray *rays, const sgrt_hit *hits, uint32_t count,
                         uint64_t seed, uint32_t *n_out);
/** Large triangles near other large triangles, away from the origin: a
 *  closed room [500, 1500] x [500, 800] x [500, 1500] with a closed box
 *  [900, 1100] x [500, 600] x [900, 1100] standing on its floor, two
 *  triangles per face. Caller destroys. */
sgrt_scene *sgrt_xr_room_scene(void);

/** The oracle's closest hits of count rays (in parallel). Caller frees. */
sgrt_hit *sgrt_xr_oracle(const sgrt_scene *s, const sgrt_ray *rays, uint32_t count);

/** How a trace's closest hits compare with the oracle's. */
typedef struct sgrt_xr_tally {
    uint32_t rays;
    uint32_t differ;       /**< hit/miss differs, or t beyond sgrt_oracle_t_tolerance */
    uint32_t interior;     /**< oracle hits with every barycentric >= 1e-3 */
    uint32_t interior_lost; /**< ... that the trace misses or reports farther (beyond the tolerance) */
    uint32_t t_checked;    /**< hits of both, |cos| >= 1e-3 to the triangle's normal */
    uint32_t t_bad;        /**< ... with t more than 1e-5 relative from the oracle */
    double t_worst;        /**< the largest relative t error among those checked */
    uint32_t first_bad;    /**< index of the first ray counted in differ, interior_lost or t_bad */
} sgrt_xr_tally;

/** Compare closest hits with the oracle's (ref). */
void sgrt_xr_compare(const sgrt_scene *s, const sgrt_ray *rays, const sgrt_hit *ref, const sgrt_hit *got,
                     uint32_t count, sgrt_xr_tally *out);
/** The smallest barycentric of ray's oracle hit and |cos| of the angle
 *  between the ray and the triangle's normal (double precision). */
void sgrt_xr_hit_shape(const sgrt_scene *s, const sgrt_ray *ray, const sgrt_hit *ref, double *min_bary,
                       double *cosine);

#endif
