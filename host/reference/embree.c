/* embree.c — Embree 3 comparison (embree.h). Robust scene flag (no false
 * misses at edges, like the kernels' watertight test), default build
 * quality, host tracing over OpenMP threads. */
#define _POSIX_C_SOURCE 200809L
#include "util/clock.h"
#include "reference/embree.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "util/error.h"

#if SGRT_HAVE_EMBREE

#include <embree3/rtcore.h>
#include <omp.h>
#include <stdio.h>

struct sgrt_embree {
    RTCDevice device;
    RTCScene scene;
    uint32_t threads;
    uint32_t num_triangles;
    double build_seconds;
    uint64_t bytes;
    long long allocated; /**< bytes currently allocated by Embree (memory monitor) */
    long long peak;
    char error[256];      /**< last Embree error message */
};

static bool memory_monitor(void *user, ssize_t bytes, bool post)
{
    (void)post;
    sgrt_embree *e = user;
    long long now = __atomic_add_fetch(&e->allocated, (long long)bytes, __ATOMIC_RELAXED);
    long long peak = __atomic_load_n(&e->peak, __ATOMIC_RELAXED);
    while (now > peak && !__atomic_compare_exchange_n(&e->peak, &peak, now, 1, __ATOMIC_RELAXED, __ATOMIC_RELAXED)) {
    }
    return true;
}

static void error_function(void *user, enum RTCError code, const char *str)
{
    sgrt_embree *e = user;
    snprintf(e->error, sizeof e->error, "Embree error %d: %s", (int)code, str ? str : "(no message)");
}

static sgrt_status embree_fail(sgrt_embree *e, const char *what)
{
    enum RTCError code = rtcGetDeviceError(e->device);
    return sgrt_fail(SGRT_ERR_UNSUPPORTED, "embree: %s failed (%s; code %d)", what,
                     e->error[0] ? e->error : "no message", (int)code);
}

sgrt_status sgrt_embree_create(const sgrt_scene *scene, uint32_t threads, sgrt_embree **out)
{
    if (!scene || !out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_embree_create: NULL scene or out");
    *out = NULL;
    sgrt_embree *e = sgrt_calloc(1, sizeof *e, "embree handle");
    if (!e)
        return SGRT_ERR_OUT_OF_MEMORY;
    e->threads = threads ? threads : (uint32_t)omp_get_num_procs();
    e->num_triangles = scene->num_triangles;
    char config[64];
    snprintf(config, sizeof config, "threads=%u", e->threads);
    e->device = rtcNewDevice(config);
    if (!e->device) {
        enum RTCError code = rtcGetDeviceError(NULL);
        free(e);
        return sgrt_fail(SGRT_ERR_UNSUPPORTED, "embree: rtcNewDevice(\"%s\") failed (code %d)", config, (int)code);
    }
    rtcSetDeviceErrorFunction(e->device, error_function, e);
    rtcSetDeviceMemoryMonitorFunction(e->device, memory_monitor, e);
    sgrt_status st = SGRT_OK;
    double t0 = sgrt_clock_seconds();
    e->scene = rtcNewScene(e->device);
    if (!e->scene) {
        st = embree_fail(e, "rtcNewScene");
        goto fail;
    }
    rtcSetSceneFlags(e->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(e->scene, RTC_BUILD_QUALITY_MEDIUM);
    long long geometry_bytes = 0;
    if (scene->num_triangles > 0) {
        RTCGeometry g = rtcNewGeometry(e->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (!g) {
            st = embree_fail(e, "rtcNewGeometry");
            goto fail;
        }
        /* Embree-owned buffers: Embree pads them for its 16-byte vertex
         * loads (the scene's packed 12-byte array is not padded). */
        float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                           scene->num_vertices ? scene->num_vertices : 1);
        uint32_t *ix = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                                               scene->num_triangles);
        if (!v || !ix) {
            rtcReleaseGeometry(g);
            st = embree_fail(e, "rtcSetNewGeometryBuffer");
            goto fail;
        }
        memcpy(v, scene->vertices, (size_t)scene->num_vertices * 3 * sizeof(float));
        memcpy(ix, scene->indices, (size_t)scene->num_triangles * 3 * sizeof(uint32_t));
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(e->scene, g, 0);
        rtcReleaseGeometry(g);
        geometry_bytes = __atomic_load_n(&e->allocated, __ATOMIC_RELAXED);
    }
    rtcCommitScene(e->scene);
    if (rtcGetDeviceError(e->device) != RTC_ERROR_NONE || e->error[0]) {
        st = embree_fail(e, "rtcCommitScene");
        goto fail;
    }
    e->build_seconds = sgrt_clock_seconds() - t0;
    long long total = __atomic_load_n(&e->allocated, __ATOMIC_RELAXED) - geometry_bytes;
    e->bytes = total > 0 ? (uint64_t)total : 0u;
    *out = e;
    return SGRT_OK;
fail:
    sgrt_embree_destroy(e);
    return st;
}

/** The kernels' ray rules (sgrt_kray_init): rays that can hit nothing. */
static int ray_valid(const sgrt_ray *r)
{
    return isfinite(r->ox) && isfinite(r->oy) && isfinite(r->oz) && isfinite(r->dx) && isfinite(r->dy) &&
           isfinite(r->dz) && (r->dx != 0.0f || r->dy != 0.0f || r->dz != 0.0f) && !isnan(r->tmin) &&
           !isnan(r->tmax) && r->tmax > r->tmin;
}

static void trace_single(sgrt_embree *e, const sgrt_ray *r, int occluded, sgrt_hit *h)
{
    sgrt_hit_miss(h);
    if (!ray_valid(r))
        return;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    rh.ray.org_x = r->ox;
    rh.ray.org_y = r->oy;
    rh.ray.org_z = r->oz;
    rh.ray.tnear = r->tmin;
    rh.ray.dir_x = r->dx;
    rh.ray.dir_y = r->dy;
    rh.ray.dir_z = r->dz;
    rh.ray.time = 0.0f;
    rh.ray.tfar = r->tmax;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    if (occluded) {
        rtcOccluded1(e->scene, &ctx, &rh.ray);
        if (rh.ray.tfar == -INFINITY)
            *h = (sgrt_hit){r->tmin, 0u, 0.0f, 0.0f};
        return;
    }
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(e->scene, &ctx, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
        *h = (sgrt_hit){rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v};
}

static void trace_packet(sgrt_embree *e, const sgrt_ray *r, uint32_t n, int occluded, sgrt_hit *h)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    /* rtcIntersect16 reads the packet and the valid mask with 64-byte
     * aligned vector loads. */
    _Alignas(64) struct RTCRayHit16 rh;
    _Alignas(64) int valid[16];
    /* Lanes off the mask (past n, or rays that can hit nothing) carry a copy
     * of the first valid ray: no NaN, zero direction or empty interval ever
     * reaches Embree's vector code, masked or not. */
    const sgrt_ray *fill = NULL;
    for (uint32_t l = 0; l < 16; ++l) {
        valid[l] = l < n && ray_valid(&r[l]) ? -1 : 0;
        if (valid[l] && !fill)
            fill = &r[l];
    }
    for (uint32_t l = 0; l < n; ++l)
        sgrt_hit_miss(&h[l]);
    if (!fill)
        return;
    for (uint32_t l = 0; l < 16; ++l) {
        const sgrt_ray *x = valid[l] ? &r[l] : fill;
        rh.ray.org_x[l] = x->ox;
        rh.ray.org_y[l] = x->oy;
        rh.ray.org_z[l] = x->oz;
        rh.ray.tnear[l] = x->tmin;
        rh.ray.dir_x[l] = x->dx;
        rh.ray.dir_y[l] = x->dy;
        rh.ray.dir_z[l] = x->dz;
        rh.ray.time[l] = 0.0f;
        rh.ray.tfar[l] = x->tmax;
        rh.ray.mask[l] = 0xFFFFFFFFu;
        rh.ray.id[l] = l;
        rh.ray.flags[l] = 0;
        rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][l] = RTC_INVALID_GEOMETRY_ID;
    }
    if (occluded) {
        rtcOccluded16(valid, e->scene, &ctx, &rh.ray);
        for (uint32_t l = 0; l < n; ++l)
            if (valid[l] && rh.ray.tfar[l] == -INFINITY)
                h[l] = (sgrt_hit){r[l].tmin, 0u, 0.0f, 0.0f};
        return;
    }
    rtcIntersect16(valid, e->scene, &ctx, &rh);
    for (uint32_t l = 0; l < n; ++l)
        if (valid[l] && rh.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID)
            h[l] = (sgrt_hit){rh.ray.tfar[l], rh.hit.primID[l], rh.hit.u[l], rh.hit.v[l]};
}

sgrt_status sgrt_embree_trace(sgrt_embree *e, const sgrt_ray *rays, uint32_t count, int occluded, int packet16,
                              sgrt_hit *hits, double *seconds)
{
    if (!e || (count && (!rays || !hits)))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_embree_trace: NULL handle, rays or hits");
    double t0 = sgrt_clock_seconds();
    e->error[0] = '\0';
    if (packet16) {
        int64_t groups = ((int64_t)count + 15) / 16;
#pragma omp parallel for num_threads(e->threads) schedule(dynamic, 64)
        for (int64_t g = 0; g < groups; ++g) {
            uint32_t first = (uint32_t)g * 16u;
            uint32_t n = count - first < 16u ? count - first : 16u;
            trace_packet(e, rays + first, n, occluded, hits + first);
        }
    } else {
#pragma omp parallel for num_threads(e->threads) schedule(dynamic, 1024)
        for (int64_t i = 0; i < (int64_t)count; ++i)
            trace_single(e, &rays[i], occluded, &hits[i]);
    }
    if (seconds)
        *seconds = sgrt_clock_seconds() - t0;
    if (e->error[0])
        return embree_fail(e, packet16 ? "rtcIntersect16/rtcOccluded16" : "rtcIntersect1/rtcOccluded1");
    return SGRT_OK;
}

void sgrt_embree_info(const sgrt_embree *e, double *build_seconds, uint64_t *bytes)
{
    if (build_seconds)
        *build_seconds = e ? e->build_seconds : 0.0;
    if (bytes)
        *bytes = e ? e->bytes : 0u;
}

void sgrt_embree_destroy(sgrt_embree *e)
{
    if (!e)
        return;
    if (e->scene)
        rtcReleaseScene(e->scene);
    if (e->device)
        rtcReleaseDevice(e->device);
    free(e);
}

#else /* !SGRT_HAVE_EMBREE */

#define SGRT_NO_EMBREE_MSG "embree: this build of sgrt has no Embree (libembree-dev 3 not found at configure time)"

sgrt_status sgrt_embree_create(const sgrt_scene *scene, uint32_t threads, sgrt_embree **out)
{
    (void)scene;
    (void)threads;
    if (out)
        *out = NULL;
    return sgrt_fail(SGRT_ERR_UNSUPPORTED, SGRT_NO_EMBREE_MSG);
}

sgrt_status sgrt_embree_trace(sgrt_embree *e, const sgrt_ray *rays, uint32_t count, int occluded, int packet16,
                              sgrt_hit *hits, double *seconds)
{
    (void)e;
    (void)rays;
    (void)count;
    (void)occluded;
    (void)packet16;
    (void)hits;
    if (seconds)
        *seconds = 0.0;
    return sgrt_fail(SGRT_ERR_UNSUPPORTED, SGRT_NO_EMBREE_MSG);
}

void sgrt_embree_info(const sgrt_embree *e, double *build_seconds, uint64_t *bytes)
{
    (void)e;
    if (build_seconds)
        *build_seconds = 0.0;
    if (bytes)
        *bytes = 0u;
}

void sgrt_embree_destroy(sgrt_embree *e) { (void)e; }

#endif

/* ---- Embree as an accel (sgrt_accel_build(..., SGRT_ACCEL_EMBREE, ...)) -- */
#include "accel/accel.h"

static void destroy_embree_data(void *data) { sgrt_embree_destroy(data); }

sgrt_status sgrt_build_embree(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    if (!scene || !accel)
        return SGRT_HAVE_EMBREE ? sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "embree: NULL scene")
                                : sgrt_fail(SGRT_ERR_UNSUPPORTED, "embree: this build has no Embree 3");
    sgrt_embree *e = NULL;
    sgrt_status st = sgrt_embree_create(scene, params ? params->threads : 0, &e);
    if (st != SGRT_OK)
        return st;
    double seconds = 0.0;
    uint64_t bytes = 0;
    sgrt_embree_info(e, &seconds, &bytes);
    accel->data = e;
    accel->destroy_data = destroy_embree_data;
    accel->info.bytes_nodes = bytes; /* Embree's structure, geometry buffers excluded */
    accel->info.num_references = scene->num_triangles;
    return SGRT_OK;
}
