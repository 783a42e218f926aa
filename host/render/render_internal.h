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

#endif
