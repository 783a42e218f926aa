/* bench_internal.h — the parts of the benchmark harness (host/bench/,
 * public API include/sgrt/bench.h) that its files share: the oracle's
 * answers on a sample of a ray set and their comparison with a structure's
 * hits (check.c), and the summary of timed runs (timing.c). */
#ifndef SGRT_HOST_BENCH_INTERNAL_H
#define SGRT_HOST_BENCH_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "scene/scene.h"
#include "sgrt/bench.h"

/** The oracle's answers on a sample of a ray set: computed once per set
 *  (the oracle is brute force in double, the costly part of a check on a
 *  large scene) and compared with every structure's hits. */
typedef struct sgrt_bench_reference {
    uint32_t samples;  /**< rays checked: min(requested, count) */
    uint32_t count;    /**< rays in the set */
    int occluded;      /**< any hit instead of closest hit */
    uint32_t *index;   /**< [samples] ray indices, spread evenly over the set */
    sgrt_hit *hit;     /**< [samples] oracle hit (prim SGRT_NO_HIT: miss) */
} sgrt_bench_reference;

/** Compute the oracle on `samples` rays spread evenly over the set (closest
 *  hit, or any hit when occluded), in parallel over the rays. */
sgrt_status sgrt_bench_reference_make(const sgrt_scene *scene, const sgrt_ray *rays, uint32_t count, int occluded,
                                      uint32_t samples, sgrt_bench_reference *out);
void sgrt_bench_reference_free(sgrt_bench_reference *ref);

/** Compare hits with the oracle's answers of `ref`. Returns the number of
 *  disagreements; the first is described in `first`. */
uint32_t sgrt_bench_check(const sgrt_scene *scene, const sgrt_ray *rays, const sgrt_hit *hits,
                          const sgrt_bench_reference *ref, char *first, size_t cap);

/** Median, min and max of n >= 1 timed runs (sorts t). */
sgrt_bench_timing sgrt_bench_summary(double *t, uint32_t n);

/** Set i of a run's rays (rays.c), for the targets that trace it (target.c). */
typedef struct sgrt_bench_set {
    const char *mode;            /**< "primary", "shadow", "diffuse" or "file" */
    sgrt_ray *rays;
    uint32_t count;
    int occluded;                /**< any hit */
    sgrt_bench_reference oracle; /**< the oracle on the check sample, made at the first check */
    int have_oracle;
} sgrt_bench_set;

/** The scene, the check sample size and set i of rays (NULL when out of range). */
const sgrt_scene *sgrt_bench_rays_scene(const sgrt_bench_rays *rays);
uint32_t sgrt_bench_rays_check(const sgrt_bench_rays *rays);
sgrt_bench_set *sgrt_bench_rays_set(sgrt_bench_rays *rays, uint32_t set);

#endif
