/* raycast.c — raycast mode (kernels/raycast.h): the image in bands of rows,
 * so that long renders (brute force on a big scene) show progress; or only
 * a list of tiles (sgrt_render_tiles: the tiles one process of several
 * renders), each launched at its offset and read back as a rectangle. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cl/device_scene.h"
#include "render/render_internal.h"
#include "util/progress.h"

#define SGRT_RAYCAST_LOCAL_X 8
#define SGRT_RAYCAST_LOCAL_Y 8
#define SGRT_RAYCAST_BAND_ROWS 64

/** The tiles to render: NULL for the whole image in bands of rows. */
typedef struct rc_tiles {
    const sgrt_tile *tiles;
    uint32_t count;
} rc_tiles;

/** The launches: the whole image in bands of SGRT_RAYCAST_BAND_ROWS rows,
 *  or each tile; *kernel_seconds gets their device time. */
static sgrt_status rc_launch(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel, cl_kernel k,
                             const rc_tiles *tl, int show_progress, double *kernel_seconds)
{
    sgrt_status st = SGRT_OK;
    size_t local[2] = {SGRT_RAYCAST_LOCAL_X, SGRT_RAYCAST_LOCAL_Y};
    uint32_t steps = tl->tiles ? tl->count : (scene->height + SGRT_RAYCAST_BAND_ROWS - 1) / SGRT_RAYCAST_BAND_ROWS;
    sgrt_progress *progress =
        show_progress ? sgrt_progress_start("raycast", tl->tiles ? tl->count : scene->height) : NULL;
    *kernel_seconds = 0.0;
    for (uint32_t i = 0; i < steps; ++i) {
        size_t offset[2], global[2];
        if (tl->tiles) {
            offset[0] = tl->tiles[i].x;
            offset[1] = tl->tiles[i].y;
            global[0] = tl->tiles[i].width;
            global[1] = tl->tiles[i].height;
        } else {
            uint32_t y0 = i * SGRT_RAYCAST_BAND_ROWS;
            offset[0] = 0;
            offset[1] = y0;
            global[0] = scene->width;
            global[1] = scene->height - y0 < SGRT_RAYCAST_BAND_ROWS ? scene->height - y0 : SGRT_RAYCAST_BAND_ROWS;
        }
        double seconds = 0.0;
        if ((st = sgrt_run_kernel(ctx, k, 2, offset, global, local, &seconds)) != SGRT_OK) {
            if (tl->tiles)
                sgrt_error_prefix("raycast kernel launch (%s, tile %u: columns %zu to %zu, rows %zu to %zu of %ux%u)",
                                  sgrt_accel_type_name(accel->type), i, offset[0], offset[0] + global[0] - 1,
                                  offset[1], offset[1] + global[1] - 1, scene->width, scene->height);
            else
                sgrt_error_prefix("raycast kernel launch (%s, rows %zu to %zu of %ux%u)",
                                  sgrt_accel_type_name(accel->type), offset[1], offset[1] + global[1] - 1,
                                  scene->width, scene->height);
            break;
        }
        *kernel_seconds += seconds;
        if (progress)
            sgrt_progress_update(progress, tl->tiles ? i + 1 : (uint32_t)(offset[1] + global[1]));
    }
    if (progress)
        sgrt_progress_finish(progress);
    return st;
}

/** The image back from the device: whole, or each tile's rectangle. */
static sgrt_status rc_read(sgrt_context *ctx, const sgrt_scene *scene, cl_mem img, const rc_tiles *tl,
                           sgrt_image *image)
{
    sgrt_status st = SGRT_OK;
    size_t pixels = (size_t)scene->width * scene->height;
    if (!tl->tiles) {
        SGRT_CL_TRY_STEP(clEnqueueReadBuffer(ctx->queue, img, CL_TRUE, 0, pixels * 4 * sizeof(float), image->rgba,
                                             0, NULL, NULL),
                         st, done, "reading the %ux%u image back", scene->width, scene->height);
        return st;
    }
    size_t row = (size_t)scene->width * 4 * sizeof(float);
    for (uint32_t i = 0; i < tl->count; ++i) {
        const sgrt_tile *t = &tl->tiles[i];
        size_t origin[3] = {(size_t)t->x * 4 * sizeof(float), t->y, 0};
        size_t region[3] = {(size_t)t->width * 4 * sizeof(float), t->height, 1};
        SGRT_CL_TRY_STEP(clEnqueueReadBufferRect(ctx->queue, img, CL_TRUE, origin, origin, region, row, 0, row, 0,
                                                 image->rgba, 0, NULL, NULL),
                         st, done, "reading tile %u (%ux%u at %u,%u) of the %ux%u image back", i, t->width,
                         t->height, t->x, t->y, scene->width, scene->height);
    }
done:
    return st;
}

/** Tiles inside the image, none empty. */
static sgrt_status rc_check_tiles(const sgrt_scene *scene, const rc_tiles *tl)
{
    if (tl->tiles == NULL && tl->count)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_render_tiles: %u tiles but no tile array", tl->count);
    for (uint32_t i = 0; tl->tiles && i < tl->count; ++i) {
        const sgrt_tile *t = &tl->tiles[i];
        if (!t->width || !t->height || t->x >= scene->width || t->y >= scene->height ||
            t->width > scene->width - t->x || t->height > scene->height - t->y)
            return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT,
                             "sgrt_render_tiles: tile %u (%ux%u at %u,%u) is %s the %ux%u image", i, t->width,
                             t->height, t->x, t->y, !t->width || !t->height ? "empty in" : "outside", scene->width,
                             scene->height);
    }
    return SGRT_OK;
}

static sgrt_status rc_render(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                             const sgrt_render_options *opt, const rc_tiles *tl, sgrt_image **out)
{
    sgrt_status st;
    cl_int err = CL_SUCCESS;
    cl_kernel k = NULL;
    cl_mem img = NULL;
    sgrt_device_scene *ds = NULL;
    sgrt_image *image = NULL;
    *out = NULL;
    if ((st = rc_check_tiles(scene, tl)) != SGRT_OK)
        return st;
    size_t pixels = (size_t)scene->width * scene->height;
    /* The image buffer is refused before the scene is uploaded. */
    sgrt_buffer_request req = {"image", (uint64_t)pixels * 4 * sizeof(float)};
    if ((st = sgrt_check_buffers(ctx, &req, 1)) != SGRT_OK) {
        sgrt_error_prefix("raycast render (%ux%u)", scene->width, scene->height);
        return st;
    }
    if ((st = sgrt_image_create(scene->width, scene->height, &image)) != SGRT_OK)
        return st;
    if ((st = sgrt_device_scene_create(ctx, scene, accel, sgrt_scene_shading_features(scene), &ds)) != SGRT_OK)
        goto done;
    if ((st = sgrt_create_buffer(ctx, "image", CL_MEM_WRITE_ONLY, pixels * 4 * sizeof(float), NULL, &img)) !=
        SGRT_OK) {
        sgrt_error_prefix("raycast render (%ux%u)", scene->width, scene->height);
        goto done;
    }
    k = sgrt_fault_hit(SGRT_FAULT_CL_KERNEL) ? (err = CL_OUT_OF_RESOURCES, NULL) : clCreateKernel(ds->program, "sgrt_raycast", &err);
    SGRT_CL_TRY_ERR(err, "clCreateKernel(sgrt_raycast)", st, done);
    sgrt_camera cam = sgrt_scene_kernel_camera(scene);
    sgrt_frame frame;
    memset(&frame, 0, sizeof frame);
    frame.width = scene->width;
    frame.height = scene->height;
    frame.num_lights = scene->num_lights;
    frame.num_triangles = scene->num_triangles;
    frame.seed = opt->seed;
    frame.ambient = (sgrt_float4){0.05f, 0.05f, 0.05f, 0.0f};
    if (scene->num_triangles)
        frame.kd0 = scene->materials[scene->tri_material[0]].kd;
    cl_uint arg = 0;
    SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof(cl_mem), &img), st, done);
    SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof cam, &cam), st, done);
    SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof frame, &frame), st, done);
    if ((st = sgrt_device_scene_geometry_args(ds, k, &arg)) != SGRT_OK ||
        (st = sgrt_device_scene_shading_args(ds, k, &arg)) != SGRT_OK)
        goto done;
    double kernel_seconds = 0.0;
    if ((st = rc_launch(ctx, scene, accel, k, tl, opt->progress, &kernel_seconds)) != SGRT_OK ||
        (st = rc_read(ctx, scene, img, tl, image)) != SGRT_OK)
        goto done;
    if (opt->kernel_seconds)
        *opt->kernel_seconds = kernel_seconds;
    *out = image;
    image = NULL;
done:
    if (k)
        clReleaseKernel(k);
    if (img)
        clReleaseMemObject(img);
    sgrt_device_scene_destroy(ds);
    sgrt_image_destroy(image);
    return st;
}

sgrt_status sgrt_render_raycast(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                const sgrt_render_options *opt, sgrt_image **out)
{
    rc_tiles whole = {NULL, 0};
    return rc_render(ctx, scene, accel, opt, &whole, out);
}

sgrt_status sgrt_render_raycast_tiles(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                      const sgrt_render_options *opt, const sgrt_tile *tiles, uint32_t num_tiles,
                                      sgrt_image **out)
{
    rc_tiles list = {tiles, num_tiles};
    if (!tiles && !num_tiles) {
        /* No tiles: a black image, nothing on the device. */
        *out = NULL;
        return sgrt_image_create(scene->width, scene->height, out);
    }
    return rc_render(ctx, scene, accel, opt, &list, out);
}
