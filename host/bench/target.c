/* target.c — one structure ready to trace one ray set of `sgrt bench`:
 * its uploads and program (or Embree on the host), the oracle check before
 * any timing, kernel timing (median of runs after a warm-up), counter
 * totals from a separate statistics build, and the figures of the program
 * a configuration uses (docs/specialisation.md). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/bench_internal.h"
#include "cl/device_scene.h"
#include "cl/trace_internal.h"
#include "reference/embree.h"
#include "util/error.h"

struct sgrt_bench_target {
    sgrt_context *ctx;
    const sgrt_accel *accel;
    const sgrt_scene *scene;
    sgrt_bench_set *set;
    uint32_t check;        /**< rays of the set the oracle answers */
    sgrt_device_scene *ds; /**< NULL for Embree, which traces on the host */
    sgrt_embree *embree;   /**< Embree's scene (accel->data), else NULL */
    sgrt_hit *hits;        /**< [set->count] of the last trace */
};

_Static_assert(SGRT_BENCH_OPTIONS_MAX == SGRT_OPTIONS_MAX, "sgrt_bench_program.options holds a device scene's options");

/* The figures of the program just fetched for ds: ctx->last_build_* are
 * those of the last sgrt_program_get, which sgrt_device_scene_create ran. */
static void program_of(const sgrt_device_scene *ds, sgrt_bench_program *out)
{
    out->build_seconds = ds->ctx->last_build_seconds;
    out->cached = (sgrt_bench_cache)ds->ctx->last_build_cached;
    out->uploaded_bytes = ds->bytes_uploaded;
    snprintf(out->options, sizeof out->options, "%s", ds->options);
}

sgrt_status sgrt_bench_target_create(sgrt_context *ctx, const sgrt_accel *accel, sgrt_bench_rays *rays, uint32_t set,
                                     sgrt_bench_target **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_bench_target_create: out is NULL");
    *out = NULL;
    sgrt_bench_set *s = sgrt_bench_rays_set(rays, set);
    if (!ctx || !accel || !s)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_bench_target_create: NULL context, accel or ray set %u", set);
    sgrt_bench_target *t = sgrt_calloc(1, sizeof *t, "benchmark target");
    if (!t)
        return SGRT_ERR_OUT_OF_MEMORY;
    *t = (sgrt_bench_target){ctx, accel, sgrt_bench_rays_scene(rays), s, sgrt_bench_rays_check(rays), NULL, NULL, NULL};
    sgrt_status st = SGRT_OK;
    t->hits = sgrt_malloc((size_t)(s->count ? s->count : 1) * sizeof *t->hits, "hits");
    if (!t->hits)
        st = SGRT_ERR_OUT_OF_MEMORY;
    else if (accel->type == SGRT_ACCEL_EMBREE)
        t->embree = accel->data;
    else
        st = sgrt_device_scene_create(ctx, t->scene, accel, s->occluded ? SGRT_FEATURE_ANY_HIT : 0u, &t->ds);
    if (st != SGRT_OK) {
        sgrt_bench_target_destroy(t);
        return st;
    }
    *out = t;
    return SGRT_OK;
}

void sgrt_bench_target_program(const sgrt_bench_target *t, sgrt_bench_program *out)
{
    *out = (sgrt_bench_program){0.0, SGRT_BENCH_COMPILED, 0, ""};
    if (t && t->ds)
        program_of(t->ds, out);
}

/* One trace of the set: the device kernel, or Embree on the host. */
static sgrt_status trace_once(sgrt_bench_target *t, int packet, double *seconds)
{
    const sgrt_bench_set *s = t->set;
    if (t->embree)
        return sgrt_embree_trace(t->embree, s->rays, s->count, s->occluded, packet, t->hits, seconds);
    return sgrt_trace_device(t->ds, s->rays, s->count, packet, t->hits, NULL, seconds);
}

sgrt_status sgrt_bench_target_check(sgrt_bench_target *t, int packet, uint32_t *bad, char *first, size_t cap)
{
    *bad = 0;
    if (first && cap)
        first[0] = '\0';
    sgrt_bench_set *s = t->set;
    sgrt_status st = trace_once(t, packet, NULL);
    if (st == SGRT_OK && !s->have_oracle) {
        st = sgrt_bench_reference_make(t->scene, s->rays, s->count, s->occluded, t->check, &s->oracle);
        s->have_oracle = st == SGRT_OK;
    }
    if (st == SGRT_OK)
        *bad = sgrt_bench_check(t->scene, s->rays, t->hits, &s->oracle, first, cap);
    return st;
}

sgrt_status sgrt_bench_target_time(sgrt_bench_target *t, int packet, uint32_t warmup, uint32_t runs,
                                   sgrt_bench_timing *out)
{
    if (runs == 0)
        runs = 1;
    double *times = sgrt_malloc(runs * sizeof *times, "timings");
    if (!times)
        return SGRT_ERR_OUT_OF_MEMORY;
    sgrt_status st = SGRT_OK;
    for (uint32_t i = 0; i < warmup + runs && st == SGRT_OK; ++i) {
        double s = 0.0;
        st = trace_once(t, packet, &s);
        if (i >= warmup)
            times[i - warmup] = s;
    }
    if (st == SGRT_OK)
        *out = sgrt_bench_summary(times, runs);
    free(times);
    return st;
}

sgrt_status sgrt_bench_target_count(sgrt_bench_target *t, int packet, sgrt_bench_counters *out)
{
    *out = (sgrt_bench_counters){0, 0, 0, 0, 0, 0, 0, 0};
    if (!t->ds)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel 'embree' traces on the host and has no traversal counters");
    const sgrt_bench_set *s = t->set;
    sgrt_device_scene *stats = NULL;
    uint32_t features = (s->occluded ? SGRT_FEATURE_ANY_HIT : 0u) | SGRT_FEATURE_STATS;
    sgrt_status st = sgrt_device_scene_create(t->ctx, t->scene, t->accel, features, &stats);
    if (st != SGRT_OK)
        return st;
    uint32_t items = packet ? (s->count + 15) / 16 : s->count;
    sgrt_hit *hits = sgrt_malloc((size_t)(s->count ? s->count : 1) * sizeof *hits, "hits");
    sgrt_counters *c = sgrt_calloc(items ? items : 1, sizeof *c, "counters");
    st = (hits && c) ? SGRT_OK : SGRT_ERR_OUT_OF_MEMORY;
    if (st == SGRT_OK)
        st = sgrt_trace_device(stats, s->rays, s->count, packet, hits, c, NULL);
    for (uint32_t i = 0; st == SGRT_OK && i < items; ++i) {
        out->pit += c[i].pit;
        out->tin += c[i].tin;
        out->tln += c[i].tln;
        out->push += c[i].push;
        out->pop += c[i].pop;
        out->stack_bytes += c[i].stack_bytes;
        out->node_bytes += c[i].node_bytes;
        out->exact += c[i].exact;
    }
    free(hits);
    free(c);
    sgrt_device_scene_destroy(stats);
    return st;
}

void sgrt_bench_target_destroy(sgrt_bench_target *t)
{
    if (!t)
        return;
    sgrt_device_scene_destroy(t->ds);
    free(t->hits);
    free(t);
}

sgrt_status sgrt_bench_render_program(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                      sgrt_bench_program *out)
{
    *out = (sgrt_bench_program){0.0, SGRT_BENCH_COMPILED, 0, ""};
    sgrt_device_scene *probe = NULL;
    sgrt_status st = sgrt_device_scene_create(ctx, scene, accel, sgrt_scene_shading_features(scene), &probe);
    if (st == SGRT_OK)
        program_of(probe, out);
    sgrt_device_scene_destroy(probe);
    return st;
}
