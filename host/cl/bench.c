/* bench.c — kernel timing, oracle checks and counter totals for benchmarks. */
#include "cl/bench.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "reference/embree.h"
#include "reference/oracle.h"
#include "cl/trace_internal.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double sgrt_median(double *v, uint32_t n)
{
    if (n == 0)
        return NAN;
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* One timed trace: the device kernel, or Embree on the host. */
typedef struct bench_target {
    sgrt_device_scene *ds;
    sgrt_embree *embree;
    int occluded;
} bench_target;

static sgrt_status trace_once(const bench_target *t, const sgrt_ray *rays, uint32_t count, int packet, sgrt_hit *hits,
                              double *seconds)
{
    if (t->embree)
        return sgrt_embree_trace(t->embree, rays, count, t->occluded, packet, hits, seconds);
    return sgrt_trace_device(t->ds, rays, count, packet, hits, NULL, seconds);
}

static sgrt_status time_runs(const bench_target *target, const sgrt_ray *rays, uint32_t count, int packet,
                             uint32_t warmup, uint32_t runs, sgrt_hit *hits, sgrt_bench_timing *out)
{
    if (runs == 0)
        runs = 1;
    double *t = sgrt_malloc(runs * sizeof *t, "timings");
    if (!t)
        return SGRT_ERR_OUT_OF_MEMORY;
    sgrt_status st = SGRT_OK;
    for (uint32_t i = 0; i < warmup + runs && st == SGRT_OK; ++i) {
        double s = 0.0;
        st = trace_once(target, rays, count, packet, hits, &s);
        if (i >= warmup)
            t[i - warmup] = s;
    }
    if (st == SGRT_OK) {
        out->runs = runs;
        out->min = out->max = t[0];
        for (uint32_t i = 1; i < runs; ++i) {
            out->min = t[i] < out->min ? t[i] : out->min;
            out->max = t[i] > out->max ? t[i] : out->max;
        }
        out->median = sgrt_median(t, runs);
    }
    free(t);
    return st;
}

sgrt_status sgrt_bench_time(sgrt_device_scene *ds, const sgrt_ray *rays, uint32_t count, int packet, uint32_t warmup,
                            uint32_t runs, sgrt_hit *hits, sgrt_bench_timing *out)
{
    bench_target t = {ds, NULL, 0};
    return time_runs(&t, rays, count, packet, warmup, runs, hits, out);
}

sgrt_status sgrt_bench_time_embree(void *embree, const sgrt_ray *rays, uint32_t count, int occluded, int packet16,
                                   uint32_t warmup, uint32_t runs, sgrt_hit *hits, sgrt_bench_timing *out)
{
    bench_target t = {NULL, embree, occluded};
    return time_runs(&t, rays, count, packet16, warmup, runs, hits, out);
}

sgrt_status sgrt_bench_reference_make(const sgrt_scene *scene, const sgrt_ray *rays, uint32_t count, int occluded,
                                      uint32_t samples, sgrt_bench_reference *out)
{
    *out = (sgrt_bench_reference){0, count, occluded, NULL, NULL};
    if (samples > count)
        samples = count;
    if (samples == 0)
        return SGRT_OK;
    out->index = sgrt_malloc((size_t)samples * sizeof *out->index, "oracle sample indices");
    out->hit = sgrt_malloc((size_t)samples * sizeof *out->hit, "oracle hits");
    if (!out->index || !out->hit) {
        sgrt_bench_reference_free(out);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    out->samples = samples;
    for (uint32_t s = 0; s < samples; ++s)
        out->index[s] = (uint32_t)(((uint64_t)s * count) / samples);
    /* Each sample is independent: one oracle scan per ray, in parallel. */
#pragma omp parallel for schedule(dynamic, 1)
    for (int64_t s = 0; s < (int64_t)samples; ++s) {
        const sgrt_ray *ray = &rays[out->index[s]];
        sgrt_hit *h = &out->hit[s];
        if (occluded) {
            if (!sgrt_oracle_any(scene, ray, h))
                h->prim = SGRT_NO_HIT;
        } else {
            sgrt_oracle_closest(scene, ray, h);
        }
    }
    return SGRT_OK;
}

void sgrt_bench_reference_free(sgrt_bench_reference *ref)
{
    free(ref->index);
    free(ref->hit);
    ref->index = NULL;
    ref->hit = NULL;
    ref->samples = 0;
}

uint32_t sgrt_bench_check(const sgrt_scene *scene, const sgrt_ray *rays, const sgrt_hit *hits,
                          const sgrt_bench_reference *ref, char *first, size_t cap)
{
    uint32_t bad = 0;
    if (first && cap)
        first[0] = '\0';
    for (uint32_t s = 0; s < ref->samples; ++s) {
        uint32_t i = ref->index[s];
        const sgrt_hit *r = &ref->hit[s];
        int ref_hit = r->prim != SGRT_NO_HIT;
        int got = hits[i].prim != SGRT_NO_HIT;
        int ok = ref_hit == got;
        if (ok && got && !ref->occluded)
            ok = fabs((double)hits[i].t - r->t) <= sgrt_oracle_t_tolerance(scene, &rays[i], r);
        if (!ok && bad++ == 0 && first)
            snprintf(first, cap, "ray %u: got %s t=%.9g prim %u, oracle %s t=%.9g prim %u", i, got ? "hit" : "miss",
                     (double)hits[i].t, hits[i].prim, ref_hit ? "hit" : "miss", (double)r->t, r->prim);
    }
    return bad;
}

sgrt_status sgrt_bench_count(sgrt_device_scene *ds, const sgrt_ray *rays, uint32_t count, int packet,
                             sgrt_bench_counters *out)
{
    uint32_t items = packet ? (count + 15) / 16 : count;
    sgrt_hit *hits = sgrt_malloc((size_t)(count ? count : 1) * sizeof *hits, "hits");
    sgrt_counters *c = sgrt_calloc(items ? items : 1, sizeof *c, "counters");
    sgrt_status st = (hits && c) ? SGRT_OK : SGRT_ERR_OUT_OF_MEMORY;
    if (st == SGRT_OK)
        st = sgrt_trace_device(ds, rays, count, packet, hits, c, NULL);
    *out = (sgrt_bench_counters){0, 0, 0, 0, 0, 0, 0, 0};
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
    return st;
}
