/* render_internal.h — the render modes behind sgrt_render (render.c). */
#ifndef SGRT_HOST_RENDER_INTERNAL_H
#define SGRT_HOST_RENDER_INTERNAL_H

#include "sgrt/sgrt.h"

/** Raycast mode (raycast.c). Arguments checked by sgrt_render; opt not NULL. */
sgrt_status sgrt_render_raycast(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                const sgrt_render_options *opt, sgrt_image **out);
/** Path tracing mode (pathtrace.c). Same contract. */
sgrt_status sgrt_render_pathtrace(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                  const sgrt_render_options *opt, sgrt_image **out);

/** Raycast only the tiles (sgrt_render_tiles); same contract. */
sgrt_status sgrt_render_raycast_tiles(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                      const sgrt_render_options *opt, const sgrt_tile *tiles, uint32_t num_tiles,
                                      sgrt_image **out);

#endif
