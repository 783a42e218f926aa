/* embree.h — Embree 3 as an optional comparison and second oracle
 * (docs/design.md §3).
 *
 * Compiled always; when the library was configured without Embree
 * (SGRT_HAVE_EMBREE == 0) every function answers SGRT_ERR_UNSUPPORTED with
 * a message saying so. Embree traces on the host, with the same triangle
 * ids (one triangle geometry over the scene's vertices and indices in
 * order) and the hit format of docs/design.md §5. */
#ifndef SGRT_HOST_EMBREE_H
#define SGRT_HOST_EMBREE_H

#include <stdint.h>

#include "scene/scene.h"
#include "sgrt/sgrt.h"

/** An Embree device and a committed scene (robust mode). */
typedef struct sgrt_embree sgrt_embree;

/** Build an Embree scene over the scene's triangles with `threads` threads
 *  (0: all cores; also the thread count of sgrt_embree_trace). Records the
 *  build time and the bytes Embree allocated for the structure (memory
 *  monitor callback, geometry buffers excluded). */
sgrt_status sgrt_embree_create(const sgrt_scene *scene, uint32_t threads, sgrt_embree **out);

/** Trace rays on the host: closest hit (rtcIntersect1), or any hit when
 *  occluded (rtcOccluded1); with packet16, consecutive groups of 16 rays go
 *  through rtcIntersect16 / rtcOccluded16 as coherent packets. Hits in the
 *  .hits format: prim = triangle id, u, v of vertices 1 and 2; a miss has
 *  prim SGRT_NO_HIT and t = +inf; an occluded ray reports t = its tmin and
 *  prim 0 (Embree does not say which triangle occludes). Rays that
 *  sgrt_kray_init would reject miss. seconds (may be NULL): wall time of
 *  the tracing loop. */
sgrt_status sgrt_embree_trace(sgrt_embree *e, const sgrt_ray *rays, uint32_t count, int occluded, int packet16,
                              sgrt_hit *hits, double *seconds);

/** Build seconds and structure bytes of a created scene (either may be NULL). */
void sgrt_embree_info(const sgrt_embree *e, double *build_seconds, uint64_t *bytes);

/** Release the scene and device; NULL is a no-op. */
void sgrt_embree_destroy(sgrt_embree *e);

#endif
