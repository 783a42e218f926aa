/* render.c — sgrt_render and sgrt_render_tiles: argument checks and dispatch by mode. */
#include "accel/accel.h"
#include "render/render_internal.h"
#include "util/error.h"

sgrt_status sgrt_render(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                        const sgrt_render_options *options, sgrt_image **out)
{
    sgrt_render_options defaults = {.mode = SGRT_MODE_RAYCAST, .spp = 4, .bounces = 4, .progress = 1};
    const sgrt_render_options *opt = options ? options : &defaults;
    if (!ctx || !scene || !accel || !out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_render: NULL context, scene, accel or out");
    *out = NULL;
    if (accel->type >= SGRT_ACCEL_COUNT)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED,
                         "accel '%s' traces rays on the host only: use it with sgrt trace or sgrt bench",
                         sgrt_accel_type_name(accel->type));
    switch (opt->mode) {
    case SGRT_MODE_RAYCAST:
        return sgrt_render_raycast(ctx, scene, accel, opt, out);
    case SGRT_MODE_PATHTRACE:
        return sgrt_render_pathtrace(ctx, scene, accel, opt, out);
    }
    return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_render: unknown mode %d", (int)opt->mode);
}

sgrt_status sgrt_render_tiles(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                              const sgrt_render_options *options, const sgrt_tile *tiles, uint32_t num_tiles,
                              sgrt_image **out)
{
    if (!ctx || !scene || !accel || !out || !options)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_render_tiles: NULL context, scene, accel, options or out");
    *out = NULL;
    if (options->mode != SGRT_MODE_RAYCAST)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED, "sgrt_render_tiles: raycast mode only (path tracing splits by "
                                               "samples: sgrt_pathtracer_add)");
    if (accel->type >= SGRT_ACCEL_COUNT)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED,
                         "accel '%s' traces rays on the host only: use it with sgrt trace or sgrt bench",
                         sgrt_accel_type_name(accel->type));
    return sgrt_render_raycast_tiles(ctx, scene, accel, options, tiles, num_tiles, out);
}
