/* bench.h — measurement primitives behind `sgrt bench` (docs/design.md §6):
 * kernel timing (median of runs after warm-up), oracle checks on a sample
 * of the rays, and counter totals. */
#ifndef SGRT_HOST_BENCH_H
#define SGRT_HOST_BENCH_H

#include "cl/device_scene.h"

/** Timing of one kernel over one ray set. */
typedef struct sgrt_bench_timing {
    uint32_t runs;
    double median, min, max; /**< device seconds of the traversal kernel */
} sgrt_bench_timing;

/** Counter totals over a ray set (from a statistics build). */
typedef struct sgrt_bench_counters {
    uint64_t pit, tin, tln, push, pop, stack_bytes, node_bytes;
    uint64_t exact; /**< triangle tests re-evaluated exactly (kernels/intersect.h) */
} sgrt_bench_counters;

/** Trace the rays `warmup` + `runs` times and report the median, min and
 *  max device time of the runs; *hits gets the result of the last run. */
sgrt_status sgrt_bench_time(sgrt_device_scene *ds, const sgrt_ray *rays, uint32_t count, int packet, uint32_t warmup,
                            uint32_t runs, sgrt_hit *hits, sgrt_bench_timing *out);

/** The same for Embree on the host (wall time of the tracing loop). */
sgrt_status sgrt_bench_time_embree(void *embree, const sgrt_ray *rays, uint32_t count, int occluded, int packet16,
                                   uint32_t warmup, uint32_t runs, sgrt_hit *hits, sgrt_bench_timing *out);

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

/** Sum the per-ray counters of a statistics build over the ray set. */
sgrt_status sgrt_bench_count(sgrt_device_scene *stats_ds, const sgrt_ray *rays, uint32_t count, int packet,
                             sgrt_bench_counters *out);

/** Median of n values (sorts them). */
double sgrt_median(double *values, uint32_t n);

#endif
