/* trace.c — sgrt_trace: rays in, hits out, on the device. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "reference/embree.h"
#include "cl/device_scene.h"
#include "cl/trace_internal.h"

#define SGRT_TRACE_LOCAL 64
#define SGRT_PACKET_RAYS 16 /* SGRT_PACKET_SIZE of kernels/packet.h */

/* host_ptr: the ray and hit buffers wrap the caller's arrays
 * (CL_MEM_USE_HOST_PTR) and the hits are mapped back instead of read, so a
 * CPU device such as PoCL may skip both copies (sgrt_tracer_trace); else
 * the rays are copied in and the hits read back. */
static sgrt_status trace_launch(sgrt_device_scene *ds, const sgrt_ray *rays, uint32_t count, int packet,
                                sgrt_hit *hits, sgrt_counters *counters, double *kernel_seconds, int host_ptr)
{
    sgrt_context *ctx = ds->ctx;
    sgrt_status st = SGRT_OK;
    cl_int err = CL_SUCCESS;
    cl_kernel k = NULL;
    cl_mem rmem = NULL, hmem = NULL, cmem = NULL;
    int stats = (ds->features & SGRT_FEATURE_STATS) != 0;
    if (kernel_seconds)
        *kernel_seconds = 0.0;
    if (count == 0)
        return SGRT_OK;
    const char *accel = sgrt_accel_type_name(ds->accel->type);
    uint32_t items = packet ? (count + SGRT_PACKET_RAYS - 1) / SGRT_PACKET_RAYS : count;
    /* Every buffer of the launch is checked before the first is allocated. */
    sgrt_buffer_request req[3] = {{"rays", (uint64_t)count * sizeof(sgrt_ray)},
                                  {"hits", (uint64_t)count * sizeof(sgrt_hit)},
                                  {"counters", (uint64_t)items * sizeof(sgrt_counters)}};
    if ((st = sgrt_check_buffers(ctx, req, stats ? 3u : 2u)) != SGRT_OK) {
        sgrt_error_prefix("tracing %u rays (%s)", count, accel);
        return st;
    }
    const char *name = packet ? "sgrt_trace_packet" : "sgrt_trace";
    k = sgrt_fault_hit(SGRT_FAULT_CL_KERNEL) ? (err = CL_OUT_OF_RESOURCES, NULL) : clCreateKernel(ds->program, name, &err);
    if (err == CL_INVALID_KERNEL_NAME && packet)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel '%s' has no packet kernel", accel);
    SGRT_CL_TRY_ERR(err, name, st, done);
    if ((st = sgrt_create_buffer(ctx, "rays", CL_MEM_READ_ONLY | (host_ptr ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                                 count * sizeof(sgrt_ray), (void *)rays, &rmem)) != SGRT_OK ||
        (st = sgrt_create_buffer(ctx, "hits", CL_MEM_WRITE_ONLY | (host_ptr ? CL_MEM_USE_HOST_PTR : 0),
                                 count * sizeof(sgrt_hit), host_ptr ? (void *)hits : NULL, &hmem)) != SGRT_OK ||
        (stats && (st = sgrt_create_buffer(ctx, "counters", CL_MEM_WRITE_ONLY, items * sizeof(sgrt_counters), NULL,
                                           &cmem)) != SGRT_OK)) {
        sgrt_error_prefix("tracing %u rays (%s)", count, accel);
        goto done;
    }
    cl_uint arg = 0;
    SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof(cl_mem), &rmem), st, done);
    SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof(cl_mem), &hmem), st, done);
    SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof(cl_uint), &count), st, done);
    if ((st = sgrt_device_scene_geometry_args(ds, k, &arg)) != SGRT_OK)
        goto done;
    if (stats)
        SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof(cl_mem), &cmem), st, done);
    size_t global = items, local = SGRT_TRACE_LOCAL;
    if ((st = sgrt_run_kernel(ctx, k, 1, NULL, &global, &local, kernel_seconds)) != SGRT_OK) {
        sgrt_error_prefix("%s kernel launch (%s, %u rays)", packet ? "packet trace" : "trace", accel, count);
        goto done;
    }
    if (host_ptr) {
        void *mapped = clEnqueueMapBuffer(ctx->queue, hmem, CL_TRUE, CL_MAP_READ, 0, count * sizeof(sgrt_hit), 0,
                                          NULL, NULL, &err);
        SGRT_CL_TRY_STEP(err, st, done, "mapping %u hits back (%s)", count, accel);
        if (mapped != (void *)hits) /* the spec says it is the host pointer; copy if a driver differs */
            memcpy(hits, mapped, count * sizeof(sgrt_hit));
        SGRT_CL_TRY_STEP(clEnqueueUnmapMemObject(ctx->queue, hmem, mapped, 0, NULL, NULL), st, done,
                         "unmapping %u hits (%s)", count, accel);
        SGRT_CL_TRY_STEP(clFinish(ctx->queue), st, done, "finishing the trace of %u rays (%s)", count, accel);
    } else {
        SGRT_CL_TRY_STEP(clEnqueueReadBuffer(ctx->queue, hmem, CL_TRUE, 0, count * sizeof(sgrt_hit), hits, 0, NULL,
                                             NULL),
                         st, done, "reading %u hits back (%s)", count, accel);
    }
    sgrt_device_scene_hits_to_scene(ds, hits, count);
    if (stats && counters)
        SGRT_CL_TRY_STEP(clEnqueueReadBuffer(ctx->queue, cmem, CL_TRUE, 0, items * sizeof(sgrt_counters), counters,
                                             0, NULL, NULL),
                         st, done, "reading %u traversal counters back (%s)", items, accel);
done:
    if (cmem)
        clReleaseMemObject(cmem);
    if (hmem)
        clReleaseMemObject(hmem);
    if (rmem)
        clReleaseMemObject(rmem);
    if (k)
        clReleaseKernel(k);
    return st;
}

sgrt_status sgrt_trace_device(sgrt_device_scene *ds, const sgrt_ray *rays, uint32_t count, int packet,
                              sgrt_hit *hits, sgrt_counters *counters, double *kernel_seconds)
{
    return trace_launch(ds, rays, count, packet, hits, counters, kernel_seconds, 0);
}

sgrt_status sgrt_trace(sgrt_context *ctx, const sgrt_accel *accel, const sgrt_ray *rays, uint32_t count,
                       int occluded, sgrt_hit *hits)
{
    if (!ctx || !accel || (count && (!rays || !hits)))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_trace: NULL context, accel, rays or hits");
    if (accel->type == SGRT_ACCEL_EMBREE) /* host-side comparison */
        return sgrt_embree_trace(accel->data, rays, count, occluded, 0, hits, NULL);
    sgrt_device_scene *ds = NULL;
    sgrt_status st = sgrt_device_scene_create(ctx, accel->scene, accel, occluded ? SGRT_FEATURE_ANY_HIT : 0u, &ds);
    if (st == SGRT_OK)
        st = sgrt_trace_device(ds, rays, count, 0, hits, NULL, NULL);
    sgrt_device_scene_destroy(ds);
    return st;
}

struct sgrt_tracer {
    const sgrt_accel *accel;
    sgrt_device_scene *ds; /**< NULL for the host-side Embree accel */
    int occluded, counters;
};

sgrt_status sgrt_tracer_create(sgrt_context *ctx, const sgrt_accel *accel, const sgrt_tracer_options *options,
                               sgrt_tracer **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_tracer_create: out is NULL");
    *out = NULL;
    if (!ctx || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_tracer_create: NULL context or accel");
    sgrt_tracer_options opt = {0};
    if (options)
        opt = *options;
    if (accel->type == SGRT_ACCEL_EMBREE && opt.counters)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel 'embree' traces on the host and has no traversal counters");
    sgrt_tracer *t = sgrt_calloc(1, sizeof *t, "tracer");
    if (!t)
        return SGRT_ERR_OUT_OF_MEMORY;
    t->accel = accel;
    t->occluded = opt.occluded != 0;
    t->counters = opt.counters != 0;
    if (accel->type != SGRT_ACCEL_EMBREE) {
        uint32_t features = (t->occluded ? SGRT_FEATURE_ANY_HIT : 0u) | (t->counters ? SGRT_FEATURE_STATS : 0u);
        sgrt_status st = sgrt_device_scene_create(ctx, accel->scene, accel, features, &t->ds);
        if (st != SGRT_OK) {
            free(t);
            return st;
        }
    }
    *out = t;
    return SGRT_OK;
}

sgrt_status sgrt_tracer_trace(sgrt_tracer *t, const sgrt_ray *rays, uint32_t count, sgrt_hit *hits,
                              sgrt_counters *counters, double *kernel_seconds)
{
    if (kernel_seconds)
        *kernel_seconds = 0.0;
    if (!t || (count && (!rays || !hits)))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_tracer_trace: NULL tracer, rays or hits");
    if (counters && !t->counters)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT,
                         "sgrt_tracer_trace: counters asked of a tracer created without them");
    if (!t->ds)
        return sgrt_embree_trace(t->accel->data, rays, count, t->occluded, 0, hits, NULL);
    /* Wrapped only when both arrays have the device's base alignment: PoCL
     * copies a misaligned host pointer inside the kernel command, which
     * would count in the kernel time. */
    cl_uint align_bits = 0;
    clGetDeviceInfo(t->ds->ctx->device, CL_DEVICE_MEM_BASE_ADDR_ALIGN, sizeof align_bits, &align_bits, NULL);
    uintptr_t align = align_bits >= 8 ? align_bits / 8 : 128;
    int host_ptr = ((uintptr_t)rays % align) == 0 && ((uintptr_t)hits % align) == 0;
    return trace_launch(t->ds, rays, count, 0, hits, counters, kernel_seconds, host_ptr);
}

void sgrt_tracer_destroy(sgrt_tracer *t)
{
    if (!t)
        return;
    sgrt_device_scene_destroy(t->ds);
    free(t);
}

void sgrt_rays_pack(uint32_t count, const float *origins, size_t origin_stride, const float *directions,
                    size_t direction_stride, const float *tmin, size_t tmin_stride, const float *tmax,
                    size_t tmax_stride, sgrt_ray *out)
{
    if (!count || !origins || !directions || !out)
        return;
    /* One thread: memory bound; two OpenMP threads were slower on 2 cores
     * (1M rays: median 13 ms against 7 ms, docs/python.md). */
    for (size_t i = 0; i < count; ++i) {
        const float *o = origins + i * origin_stride;
        const float *d = directions + i * direction_stride;
        out[i] = (sgrt_ray){o[0], o[1], o[2], tmin ? tmin[i * tmin_stride] : 0.0f,
                            d[0], d[1], d[2], tmax ? tmax[i * tmax_stride] : INFINITY};
    }
}
