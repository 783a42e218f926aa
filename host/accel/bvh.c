/* bvh.c — the SAH BVH baseline (docs/design.md §3), `--accel bvh`.
 *
 * Parameters (sgrt_accel_params; defaults in accel.c: d = 25, leaf 5,
 * T = 1, I = 1):
 *   resolution  SAH bins: 0 = SGRT_BVH_DEFAULT_BINS (32), 2..256 bins, or
 *               SGRT_BVH_SWEEP (1) for the full-sweep SAH (higher quality)
 *   max_depth   leaf at this depth (root = depth 0), at most 64
 *   leaf_size   leaf at or below this many primitives
 *   cost_traversal, cost_intersect   T and I of the SAH
 *   threads     OpenMP threads, 0 = all cores (same tree for any count)
 *   split_budget  spatial splits (SBVH): at most this fraction of the
 *               triangles in extra references (0 after normalisation: none)
 * Buffers: nodes (sgrt_bvh_node, layout.h "BVH layout"); the leaf order of
 * the references is accel->tri_order (no index buffer; a triangle that
 * spatial splits cut is listed, and uploaded, once per reference). Phases:
 * bvh_internal.h. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "accel/bvh_internal.h"
#include "util/error.h"

/** The parameter checks, each refusal naming the value and the range;
 *  *out_bins gets the SAH bin count (or SGRT_BVH_SWEEP). */
static sgrt_status check_params(const sgrt_accel_params *params, uint32_t *out_bins)
{
    uint32_t bins = params->resolution ? params->resolution : SGRT_BVH_DEFAULT_BINS;
    *out_bins = bins;
    if (bins > SGRT_BVH_MAX_BINS)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT,
                         "bvh: resolution (SAH bins) %u out of range: 0 (default %u), 1 (full sweep) or 2..%u",
                         bins, SGRT_BVH_DEFAULT_BINS, SGRT_BVH_MAX_BINS);
    if (params->max_depth < 1 || params->max_depth > SGRT_BVH_DEPTH_LIMIT)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "bvh: max depth %u out of range 1..%u", params->max_depth,
                         SGRT_BVH_DEPTH_LIMIT);
    if (!(params->cost_traversal >= 0.0f) || !(params->cost_intersect > 0.0f) ||
        !isfinite(params->cost_traversal) || !isfinite(params->cost_intersect))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "bvh: SAH costs T = %g, I = %g must be finite, T >= 0, I > 0",
                         (double)params->cost_traversal, (double)params->cost_intersect);
    if (!(params->split_budget >= 0.0f) || !isfinite(params->split_budget))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "bvh: spatial split budget %g must be finite and >= 0",
                         (double)params->split_budget);
    return SGRT_OK;
}

sgrt_status sgrt_build_bvh(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    if (!scene || !params || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "bvh: NULL scene, parameters or accel");
    uint32_t n = scene->num_triangles;
    uint32_t bins = 0;
    sgrt_status st = check_params(params, &bins);
    if (st != SGRT_OK)
        return st;
    /* 2n - 1 slots and node indices must fit the 32-bit words. */
    if (n > SGRT_BVH_COUNT_MASK)
        return sgrt_fail(SGRT_ERR_LIMIT, "bvh: %u triangles exceed the 32-bit node indices (at most %u)", n,
                         SGRT_BVH_COUNT_MASK);
    /* Extra references of spatial splits, within the same limit. */
    double want = floor((double)params->split_budget * (double)n);
    uint32_t budget = want < (double)(SGRT_BVH_COUNT_MASK - n) ? (uint32_t)want : SGRT_BVH_COUNT_MASK - n;
    int threads = params->threads ? (int)params->threads : omp_get_num_procs();
    if (threads < 1)
        threads = 1;

    bvh_prim *prims = NULL;
    bvh_slot *slots = NULL;
    uint64_t nslots = n ? 2 * ((uint64_t)n + budget) - 1 : 1;
    if (n) {
        prims = sgrt_malloc(((size_t)n + budget) * sizeof *prims, "bvh primitives");
        slots = sgrt_malloc((size_t)nslots * sizeof *slots, "bvh build nodes");
        if (!prims || !slots) {
            st = SGRT_ERR_OUT_OF_MEMORY;
            goto done;
        }
        /* Phase 1: triangle boxes (invalid triangles are refused). */
        if ((st = geom_triangle_boxes(scene, "bvh", threads, &prims[0].box, sizeof *prims, NULL)) != SGRT_OK)
            goto done;
        for (uint32_t t = 0; t < n; ++t)
            prims[t].id = t;
        /* Phase 2: the SAH build. */
        bvh_build_ctx ctx = {0};
        ctx.prims = prims;
        ctx.num_prims = n;
        ctx.budget = budget;
        ctx.slots = slots;
        ctx.vertices = scene->vertices;
        ctx.indices = scene->indices;
        ctx.bins = bins;
        ctx.max_depth = params->max_depth;
        ctx.leaf_size = params->leaf_size ? params->leaf_size : 1;
        ctx.cost_t = params->cost_traversal;
        ctx.cost_i = params->cost_intersect;
        ctx.threads = (uint32_t)threads;
        if ((st = sgrt_bvh_build_slots(&ctx)) != SGRT_OK)
            goto done;
    }

    /* Phase 3: flatten into the device layout and the triangle order. */
    st = sgrt_bvh_flatten(slots, prims, n, params, accel);
done:
    free(slots);
    free(prims);
    return st;
}
