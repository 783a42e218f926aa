/* check.c — the oracle check `sgrt bench` runs before it times a
 * structure: the double-precision oracle on a sample of a ray set, made
 * once per set, and its comparison with a structure's hits. */
#include "bench/bench_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "reference/oracle.h"
#include "util/error.h"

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
