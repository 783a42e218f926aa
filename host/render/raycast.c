/* raycast.c — raycast mode (kernels/raycast.h): the image in bands of rows,
 * so that long renders (brute force on a big scene) show progress. */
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

sgrt_status sgrt_render_raycast(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                const sgrt_render_options *opt, sgrt_image **out)
{
    sgrt_status st;
    cl_int err = CL_SUCCESS;
    cl_kernel k = NULL;
    cl_mem img = NULL;
    sgrt_device_scene *ds = NULL;
    sgrt_image *image = NULL;
    sgrt_progress *progress = NULL;
    *out = NULL;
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
    if (opt->progress)
        progress = sgrt_progress_start("raycast", scene->height);
    for (uint32_t y0 = 0; y0 < scene->height; y0 += SGRT_RAYCAST_BAND_ROWS) {
        size_t rows = scene->height - y0 < SGRT_RAYCAST_BAND_ROWS ? scene->height - y0 : SGRT_RAYCAST_BAND_ROWS;
        size_t offset[2] = {0, y0}, global[2] = {scene->width, rows};
        size_t local[2] = {SGRT_RAYCAST_LOCAL_X, SGRT_RAYCAST_LOCAL_Y};
        double seconds = 0.0;
        if ((st = sgrt_run_kernel(ctx, k, 2, offset, global, local, &seconds)) != SGRT_OK) {
            sgrt_error_prefix("raycast kernel launch (%s, rows %u to %zu of %ux%u)", sgrt_accel_type_name(accel->type),
                              y0, y0 + rows - 1, scene->width, scene->height);
            goto done;
        }
        kernel_seconds += seconds;
        if (progress)
            sgrt_progress_update(progress, y0 + rows);
    }
    SGRT_CL_TRY_STEP(clEnqueueReadBuffer(ctx->queue, img, CL_TRUE, 0, pixels * 4 * sizeof(float), image->rgba, 0,
                                         NULL, NULL),
                     st, done, "reading the %ux%u image back", scene->width, scene->height);
    if (opt->kernel_seconds)
        *opt->kernel_seconds = kernel_seconds;
    *out = image;
    image = NULL;
done:
    if (progress)
        sgrt_progress_finish(progress);
    if (k)
        clReleaseKernel(k);
    if (img)
        clReleaseMemObject(img);
    sgrt_device_scene_destroy(ds);
    sgrt_image_destroy(image);
    return st;
}
