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

sgrt_status sgrt_check_buffers(const sgrt_context *ctx, const sgrt_buffer_request *req, unsigned count)
{
    char msg[1024];
    size_t len = 0;
    for (unsigned i = 0; i < count; ++i) {
        if (req[i].bytes <= ctx->max_alloc)
            continue;
        unsigned long long need = (unsigned long long)req[i].bytes;
        unsigned long long over = (unsigned long long)(req[i].bytes - ctx->max_alloc);
        int n = len == 0 ? snprintf(msg, sizeof msg,
                                    "buffer '%s' needs %llu bytes, over the device's maximum allocation of %llu "
                                    "bytes (by %llu bytes) on %s",
                                    req[i].name, need, (unsigned long long)ctx->max_alloc, over, ctx->device_name)
                         : snprintf(msg + len, sizeof msg - len, "; buffer '%s' needs %llu bytes (by %llu bytes)",
                                    req[i].name, need, over);
        if (n < 0 || (size_t)n >= sizeof msg - len)
            break; /* cut: the head names the first buffer */
        len += (size_t)n;
    }
    return len ? sgrt_fail(SGRT_ERR_LIMIT, "%s", msg) : SGRT_OK;
}

sgrt_status sgrt_create_buffer(sgrt_context *ctx, const char *name, cl_mem_flags flags, size_t bytes, void *host,
                               cl_mem *out)
{
    sgrt_buffer_request req = {name, bytes};
    sgrt_status st = sgrt_check_buffers(ctx, &req, 1);
    if (st != SGRT_OK)
        return st;
    cl_int err = CL_SUCCESS;
    *out = sgrt_fault_hit(SGRT_FAULT_CL_BUFFER) ? (err = CL_MEM_OBJECT_ALLOCATION_FAILURE, NULL)
                                                : clCreateBuffer(ctx->context, flags, bytes, host, &err);
    if (err != CL_SUCCESS) {
        *out = NULL;
        st = sgrt_cl_fail(err, "clCreateBuffer", __FILE__, __LINE__);
        sgrt_error_prefix("allocating buffer '%s' (%zu bytes) on %s", name, bytes, ctx->device_name);
    }
    return st;
}

static sgrt_status upload(sgrt_device_scene *ds, const char *name, const void *data, size_t bytes, cl_mem *out)
{
    sgrt_context *ctx = ds->ctx;
    static const unsigned char dummy[64];
    sgrt_buffer_request req = {name, bytes};
    sgrt_status st = sgrt_check_buffers(ctx, &req, 1);
    if (st != SGRT_OK)
        return st;
    /* OpenCL forbids empty buffers: an empty scene gets a small dummy. */
    if (bytes == 0 || !data) {
        data = dummy;
        bytes = sizeof dummy;
    }
    if ((st = sgrt_create_buffer(ctx, name, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes, (void *)data, out)) !=
        SGRT_OK) {
        sgrt_error_prefix("uploading the scene");
        return st;
    }
    if (ds->num_buffers < SGRT_DEVICE_MAX_BUFFERS)
        ds->buffers[ds->num_buffers++] = (sgrt_device_buffer){name, *out, bytes};
    ds->bytes_uploaded += bytes;
    if (ctx->verbose)
        fprintf(stderr, "sgrt: buffer %-12s %12zu bytes\n", name, bytes);
    return SGRT_OK;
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
        uint32_t nt = sgrt_device_scene_triangles(ds);
        sgrt_triangle *tris = sgrt_scene_gather_triangles(scene, accel->tri_order, accel->tri_count);
        if (!tris && nt) {
            st = SGRT_ERR_OUT_OF_MEMORY;
            goto fail;
        }
        /* The box of the uploaded vertices: the triangle test's error scales
         * (kernels/intersect.h). Empty scenes get a point. */
        cl_float4 lo = {{0.0f, 0.0f, 0.0f, 0.0f}}, hi = lo;
        for (uint32_t i = 0; i < nt; ++i) {
            const sgrt_float4 *v[3] = {&tris[i].v0, &tris[i].v1, &tris[i].v2};
            for (int k = 0; k < 3; ++k) {
                const float c[3] = {v[k]->x, v[k]->y, v[k]->z};
                for (int a = 0; a < 3; ++a) {
                    if ((i == 0 && k == 0) || c[a] < lo.s[a])
                        lo.s[a] = c[a];
                    if ((i == 0 && k == 0) || c[a] > hi.s[a])
                        hi.s[a] = c[a];
                }
            }
        }
        ds->box_lo = lo;
        ds->box_hi = hi;
        st = upload(ds, "triangles", tris, (size_t)nt * sizeof(sgrt_triangle), &ds->tris);
        free(tris);
        if (st != SGRT_OK)
            goto fail;
    }
    for (uint32_t i = 0; i < accel->num_buffers; ++i)
        if ((st = upload(ds, accel->buffers[i].name, accel->buffers[i].data, accel->buffers[i].bytes,
                         &ds->accel_mem[i])) != SGRT_OK)
            goto fail;
    if (ds->features & SGRT_FEATURE_MATERIALS) {
        /* per-triangle data in the device order of the triangles */
        uint32_t *tm = scene->tri_material, *ordered = NULL;
        uint32_t nt = sgrt_device_scene_triangles(ds);
        if (accel->tri_order && nt) {
            ordered = sgrt_malloc((size_t)nt * sizeof *ordered, "triangle materials");
            if (!ordered) {
                st = SGRT_ERR_OUT_OF_MEMORY;
                goto fail;
            }
            for (uint32_t i = 0; i < nt; ++i)
                ordered[i] = scene->tri_material[accel->tri_order[i]];
            tm = ordered;
        }
        if ((st = upload(ds, "materials", scene->materials, scene->num_materials * sizeof(sgrt_material),
                         &ds->materials)) == SGRT_OK)
            st = upload(ds, "tri_material", tm, (size_t)nt * sizeof(uint32_t), &ds->tri_material);
        free(ordered);
        if (st != SGRT_OK)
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

uint32_t sgrt_device_scene_triangles(const sgrt_device_scene *ds)
{
    return ds->accel->tri_order ? ds->accel->tri_count : ds->scene->num_triangles;
}

void sgrt_device_scene_hits_to_scene(const sgrt_device_scene *ds, sgrt_hit *hits, uint32_t count)
{
    const uint32_t *order = ds->accel->tri_order;
    if (!order)
        return;
    uint32_t nt = ds->accel->tri_count;
    for (uint32_t i = 0; i < count; ++i)
        if (hits[i].prim != SGRT_NO_HIT && hits[i].prim < nt)
            hits[i].prim = order[hits[i].prim];
}

sgrt_status sgrt_device_scene_ids_to_device(const sgrt_device_scene *ds, uint32_t *ids, uint32_t count)
{
    const uint32_t *order = ds->accel->tri_order;
    uint32_t nt = ds->scene->num_triangles;
    if (!order || count == 0)
        return SGRT_OK;
    uint32_t *inverse = sgrt_malloc((size_t)nt * sizeof *inverse, "inverse triangle order");
    if (!inverse)
        return SGRT_ERR_OUT_OF_MEMORY;
    /* a triangle with copies (spatial splits) maps to its first copy */
    for (uint32_t i = ds->accel->tri_count; i-- > 0;)
        inverse[order[i]] = i;
    for (uint32_t i = 0; i < count; ++i) {
        if (ids[i] >= nt) {
            free(inverse);
            return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "triangle id %u out of range (%u triangles)", ids[i], nt);
        }
        ids[i] = inverse[ids[i]];
    }
    free(inverse);
    return SGRT_OK;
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
    cl_uint n = sgrt_device_scene_triangles(ds);
    SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_mem), &ds->tris), st, fail);
    SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_uint), &n), st, fail);
    SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_float4), &ds->box_lo), st, fail);
    SGRT_CL_TRY(clSetKernelArg(kernel, (*arg)++, sizeof(cl_float4), &ds->box_hi), st, fail);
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

/* "512 x 64" from up to three sizes. */
static void format_sizes(char *out, size_t cap, cl_uint dims, const size_t *v)
{
    size_t len = 0;
    out[0] = '\0';
    for (cl_uint d = 0; d < dims && len < cap; ++d) {
        int n = snprintf(out + len, cap - len, d ? " x %zu" : "%zu", v[d]);
        if (n < 0)
            break;
        len += (size_t)n;
    }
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
    cl_int rc = SGRT_CL_FAULT(SGRT_FAULT_CL_LAUNCH,
                              clEnqueueNDRangeKernel(ctx->queue, kernel, dims, offset, rounded, local, 0, NULL, &ev));
    if (rc != CL_SUCCESS) {
        st = sgrt_cl_fail(rc, "clEnqueueNDRangeKernel", __FILE__, __LINE__);
        goto fail;
    }
    rc = clWaitForEvents(1, &ev);
    if (rc != CL_SUCCESS) {
        /* The command's own status says why it did not complete
         * (CL_OUT_OF_RESOURCES, ...) where the wait only says that it did not. */
        cl_int exec = CL_SUCCESS;
        if (clGetEventInfo(ev, CL_EVENT_COMMAND_EXECUTION_STATUS, sizeof exec, &exec, NULL) == CL_SUCCESS &&
            exec < 0)
            st = sgrt_cl_fail(exec, "kernel execution (clWaitForEvents)", __FILE__, __LINE__);
        else
            st = sgrt_cl_fail(rc, "clWaitForEvents", __FILE__, __LINE__);
        goto fail;
    }
    if (seconds) {
        cl_ulong t0 = 0, t1 = 0;
        clGetEventProfilingInfo(ev, CL_PROFILING_COMMAND_START, sizeof t0, &t0, NULL);
        clGetEventProfilingInfo(ev, CL_PROFILING_COMMAND_END, sizeof t1, &t1, NULL);
        *seconds = 1e-9 * (double)(t1 - t0);
    }
fail:
    if (st != SGRT_OK) {
        char name[128] = "?", items[96], groups[96] = "chosen by the runtime";
        if (clGetKernelInfo(kernel, CL_KERNEL_FUNCTION_NAME, sizeof name, name, NULL) != CL_SUCCESS)
            snprintf(name, sizeof name, "?");
        format_sizes(items, sizeof items, dims, rounded);
        if (local)
            format_sizes(groups, sizeof groups, dims, local);
        sgrt_error_prefix("kernel %s over %s work-items, work-groups of %s", name, items, groups);
    }
    if (ev)
        clReleaseEvent(ev);
    return st;
}
