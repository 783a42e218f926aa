/* pathtrace.c — path tracing mode: not implemented in this copy yet (issue 6). */
#include "render/render_internal.h"
#include "util/error.h"

sgrt_status sgrt_render_pathtrace(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                  const sgrt_render_options *opt, sgrt_image **out)
{
    return sgrt_fail(SGRT_ERR_UNSUPPORTED, "path tracing is not implemented in this build (use --mode raycast)");
}
