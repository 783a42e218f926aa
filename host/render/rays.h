/* rays.h — the benchmark ray sets (docs/design.md §6): primary, shadow and
 * diffuse rays generated on the host so that every structure traces the
 * very same rays. Order matters for packet kernels: primary rays come in
 * 4x4 pixel tiles (one packet each), the tiles in Morton order, and
 * shadow and diffuse rays keep the order of the primary hits they start
 * from (so consecutive rays stay coherent). */
#ifndef SGRT_HOST_RAYS_H
#define SGRT_HOST_RAYS_H

#include <stdint.h>

#include "scene/scene.h"

/** The order of the camera rays: pixel[i] = y w + x of ray i, for all
 *  w h pixels. Pixels come in 4x4 tiles (row by row inside a tile; tiles
 *  at the right and bottom border are cut when w or h is not a multiple
 *  of 4), the tiles in Morton (Z) order over the tile grid, so that every
 *  aligned run of 4^k whole tiles of a power-of-two grid is a square and
 *  consecutive packets and work-groups stay close on screen (docs/experiments.md,
 *  "Primary rays in Morton order"). */
void sgrt_rays_primary_pixels(uint32_t w, uint32_t h, uint32_t *pixel);

/** Camera rays at w x h in the order of sgrt_rays_primary_pixels; caller
 *  frees *rays. */
sgrt_status sgrt_rays_primary(const sgrt_scene *scene, uint32_t w, uint32_t h, sgrt_ray **rays, uint32_t *count);

/** Surface point and facing unit normal of a hit of ray r (barycentric
 *  point, the same offset rule as kernels/shading.h). */
void sgrt_hit_frame(const sgrt_scene *scene, const sgrt_ray *r, const sgrt_hit *h, float p_off[3], float n[3]);

/** One any-hit ray per (hit, point light) from the offset hit point to the
 *  light, t in [0, 1). Misses start none. */
sgrt_status sgrt_rays_shadow(const sgrt_scene *scene, const sgrt_ray *primary, const sgrt_hit *hits, uint32_t n,
                             sgrt_ray **rays, uint32_t *count);

/** One cosine-distributed bounce ray per hit (deterministic in seed). */
sgrt_status sgrt_rays_diffuse(const sgrt_scene *scene, const sgrt_ray *primary, const sgrt_hit *hits, uint32_t n,
                              uint64_t seed, sgrt_ray **rays, uint32_t *count);

#endif
