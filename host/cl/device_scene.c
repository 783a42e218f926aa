/* device_scene.c — uploads, build options, kernel arguments and launches. */
#define _POSIX_C_SOURCE 200809L
#include "cl/device_scene.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int material_equal(const sgrt_material *a, const sgrt_material *b)
{
    return memcmp(a, b, sizeof *a) == 0;
}

uint32_t sgrt_scene_shading_features(const sgrt_scene *scene)
{
    uint32_t f = 0;
    if (scene->num_lights > 0)
        f |= SGRT_FEATURE_POINT_LIGHTS;
    /* Materials are needed only when triangles do not all share one. */
    int distinct = 0;
    for (uint32_t i = 1; i < scene->num_triangles && !distinct; ++i)
        if (scene->tri_material[i] != scene->tri_material[0] &&
            !material_equal(&scene->materials[scene->tri_material[i]],
                            &scene->materials[scene->tri_material[0]]))
            distinct = 1;
    for (uint32_t i = 0; i < scene->num_triangles; ++i) {
        const sgrt_material *m = &scene->materials[scene->tri_material[i]];
        if (m->ke.x > 0.0f || m->ke.y > 0.0f || m->ke.z > 0.0f)
            f |= SGRT_FEATURE_EMITTERS;
        if (m->flags.x & SGRT_MATERIAL_MIRROR)
            f |= SGRT_FEATURE_MIRROR;
    }
    /* Emission and mirrors are read from the material buffer. */
    if (distinct || (f & (SGRT_FEATURE_EMITTERS | SGRT_FEATURE_MIRROR)))
        f |= SGRT_FEATURE_MATERIALS;
    return f;
}

sgrt_status sgrt_build_options(const sgrt_accel *accel, uint32_t features, int generic, char *out, size_t cap)
{
    uint32_t stack = accel->info.stack_size ? accel->info.stack_size : 1u;
    if (generic && stack < SGRT_GENERIC_STACK_SIZE)
        stack = SGRT_GENERIC_STACK_SIZE;
    int n = snprintf(out, cap, "-cl-std=CL1.2 -DSGRT_FEATURES=0x%xu -DSGRT_ACCEL=%uu -DSGRT_STACK_SIZE=%u%s%s",
                     features | accel->features, accel->type, stack, accel->defines[0] ? " " : "", accel->defines);
    if (n < 0 || (size_t)n >= cap)
        return sgrt_fail(SGRT_ERR_LIMIT, "kernel build options longer than %zu bytes", cap);
    return SGRT_OK;
}

static sgrt_status upload(sgrt_device_scene *ds, const char *name, const void *data, size_t bytes, cl_mem *out)
{
    sgrt_context *ctx = ds->ctx;
    static const unsigned char dummy[64];
    if (bytes > ctx->max_alloc)
        return sgrt_fail(SGRT_ERR_LIMIT,
                         "buffer '%s' needs %zu bytes, over the device's maximum allocation of %llu bytes "
                         "(by %llu bytes) on %s",
                         name, bytes, (unsigned long long)ctx->max_alloc,
                         (unsigned long long)(bytes - ctx->max_alloc), ctx->device_name);
    /* OpenCL forbids empty buffers: an empty scene gets a small dummy. */
    if (bytes == 0 || !data) {
        data = dummy;
        bytes = sizeof dummy;
    }
    cl_int err = CL_SUCCESS;
    sgrt_status st = SGRT_OK;
    *out = clCreateBuffer(ctx->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes, (void *)data, &err);
    SGRT_CL_TRY_ERR(err, "clCreateBuffer", st, fail);
    if (ds->num_buffers < SGRT_DEVICE_MAX_BUFFERS)
        ds->buffers[ds->num_buffers++] = (sgrt_device_buffer){name, *out, bytes};
    ds->bytes_uploaded += bytes;
    if (ctx->verbose)
        fprintf(stderr, "sgrt: buffer %-12s %12zu bytes\n", name, bytes);
    return SGRT_OK;
fail:
    sgrt_error_prefix("uploading '%s' (%zu bytes)", name, bytes);
    return st;
}

sgrt_status sgrt_device_scene_create(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                     uint32_t features, sgrt_device_scene **out)
{
    sgrt_status st;
    *out = NULL;
    if (accel->type >= SGRT_ACCEL_COUNT)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel '%s' traces on the host and has no device kernel",
                         sgrt_accel_type_name(accel->type));
    sgrt_device_scene *ds = sgrt_calloc(1, sizeof *ds, "device scene");
    if (!ds)
        return SGRT_ERR_OUT_OF_MEMORY;
    ds->ctx = ctx;
    ds->scene = scene;
    ds->accel = accel;
    /* Without specialisation every shading feature is compiled in and its
     * buffers are uploaded, whether the scene needs them or not. */
    if (ctx->generic)
        features |= SGRT_FEATURE_GENERIC_SET;
    ds->features = features | accel->features;
    if ((st = sgrt_build_options(accel, features, ctx->generic, ds->options, sizeof ds->options)) != SGRT_OK)
        goto fail;
    if ((st = sgrt_program_get(ctx, ds->options, &ds->program)) != SGRT_OK)
        goto fail;
    {
        sgrt_triangle *tris = sgrt_scene_gather_triangles(scene);
        if (!tris && scene->num_triangles) {
            st = SGRT_ERR_OUT_OF_MEMORY;
            goto fail;
        }
        st = upload(ds, "triangles", tris, (size_t)scene->num_triangles * sizeof(sgrt_triangle), &ds->tris);
        free(tris);
        if (st != SGRT_OK)
            goto fail;
    }
    for (uint32_t i = 0; i < accel->num_buffers; ++i)
        if ((st = upload(ds, accel->buffers[i].name, accel->buffers[i].data, accel->buffers[i].bytes,
                         &ds->accel_mem[i])) != SGRT_OK)
            goto fail;
    if (ds->features & SGRT_FEATURE_MATERIALS) {
        if ((st = upload(ds, "materials", scene->materials, scene->num_materials * sizeof(sgrt_material),
                         &ds->materials)) != SGRT_OK ||
            (st = upload(ds, "tri_material", scene->tri_material, scene->num_triangles * sizeof(uint32_t),
                         &ds->tri_material)) != SGRT_OK)
            goto fail;
    }
    if ((ds->features & SGRT_FEATURE_POINT_LIGHTS) &&
        (st = upload(ds, "lights", scene->lights, scene->num_lights * sizeof(sgrt_point_light), &ds->lights)) !=
            SGRT_OK)
        goto fail;
    *out = ds;
    return SGRT_OK;
fail:
    sgrt_device_scene_destroy(ds);
    return st;
}

void sgrt_device_scene_destroy(sgrt_device_scene *ds)
{
    if (!ds)
        return;
    for (unsigned i = 0; i < ds->num_buffers; ++i)
        clReleaseMemObject(ds->buffers[i].mem);
    free(ds);
}

sgrt_status sgrt_device_scene_geometry_args(const sgrt_device_scene *ds, cl_kernel kernel, cl_uint *arg)
{
    sgrt_status st = SGRT_OK;
    cl_uint n = ds->scene->num_triangles;
    SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_mem), &ds->tris), st, fail);
    SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_uint), &n), st, fail);
    for (uint32_t i = 0; i < ds->accel->num_buffers; ++i)
        SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_mem), &ds->accel_mem[i]), st, fail);
fail:
    return st;
}

sgrt_status sgrt_device_scene_shading_args(const sgrt_device_scene *ds, cl_kernel kernel, cl_uint *arg)
{
    sgrt_status st = SGRT_OK;
    if (ds->features & SGRT_FEATURE_MATERIALS) {
        SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_mem), &ds->materials), st, fail);
        SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_mem), &ds->tri_material), st, fail);
    }
    if (ds->features & SGRT_FEATURE_POINT_LIGHTS)
        SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_mem), &ds->lights), st, fail);
fail:
    return st;
}

sgrt_status sgrt_run_kernel(sgrt_context *ctx, cl_kernel kernel, cl_uint dims, const size_t *offset,
                            const size_t *global, const size_t *local, double *seconds)
{
    sgrt_status st = SGRT_OK;
    cl_event ev = NULL;
    size_t rounded[3];
    for (cl_uint d = 0; d < dims; ++d)
        rounded[d] = local ? (global[d] + local[d] - 1) / local[d] * local[d] : global[d];
    for (cl_uint d = 0; d < dims; ++d)
        if (rounded[d] == 0)
            return SGRT_OK; /* nothing to do (empty ray set) */
    SGRT_CL_TRY(clEnqueueNDRangeKernel(ctx->queue, kernel, dims, offset, rounded, local, 0, NULL, &ev), st, fail);
    SGRT_CL_TRY(clWaitForEvents(1, &ev), st, fail);
    if (seconds) {
        cl_ulong t0 = 0, t1 = 0;
        clGetEventProfilingInfo(ev, CL_PROFILING_COMMAND_START, sizeof t0, &t0, NULL);
        clGetEventProfilingInfo(ev, CL_PROFILING_COMMAND_END, sizeof t1, &t1, NULL);
        *seconds = 1e-9 * (double)(t1 - t0);
    }
fail:
    if (ev)
        clReleaseEvent(ev);
    return st;
}
