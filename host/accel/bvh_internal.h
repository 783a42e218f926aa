/* bvh_internal.h — the BVH builder's phases (host/accel/bvh*.c).
 *
 * Phase order (sgrt_build_bvh in bvh.c):
 *   1. bvh.c          check the parameters, validate the scene, one bvh_prim
 *                     (box + id) per triangle
 *   2. bvh_sah.c      top-down SAH build into a slot array (binned, Wald
 *                     2007, or full sweep), OpenMP tasks over subtrees
 *   3. bvh_flatten.c  flatten: grouped depth first into pair records,
 *                     holes removed, the triangle order; figures (depth,
 *                     areas, SAH cost, stack size)
 *
 * Spatial splits (SBVH, Stich, Friedrich and Dietrich, "Spatial Splits in
 * Bounding Volume Hierarchies", HPG 2009): a node may also be split by a
 * plane that cuts the triangles crossing it, each cut triangle becoming two
 * references with clipped boxes. A node over n references is given a budget
 * b of extra references its subtree may create (the root's is
 * params->split_budget x the triangles); a split uses some of it and hands
 * the rest to the children in proportion to their counts.
 *
 * Determinism: every node of the slot tree owns a fixed range of slots and
 * of references derived from its reference count n and budget b alone (a
 * subtree over n references with budget b has at most n + b leaf
 * references, so at most 2 (n + b) - 1 nodes), and every partition stays
 * inside the node's own reference range, so the tree is the same for any
 * number of threads. */
#ifndef SGRT_HOST_BVH_INTERNAL_H
#define SGRT_HOST_BVH_INTERNAL_H

#include <stdint.h>

#include "accel/accel.h"
#include "accel/geometry.h"
#include "accel/task_error.h"

/** Default number of SAH bins (params->resolution == 0). */
#define SGRT_BVH_DEFAULT_BINS 32u
/** params->resolution value that selects the full-sweep SAH build. */
#define SGRT_BVH_SWEEP 1u
/** Largest bin count accepted. */
#define SGRT_BVH_MAX_BINS 256u
/** The SAH may stop splitting (leaf cost <= split cost) only up to this
 *  many primitives; larger nodes are split even when the SAH sees no gain
 *  (e.g. many triangles with one centroid), until the depth limit. */
#define SGRT_BVH_SAH_LEAF_MAX 16u
/** Subtrees over more primitives than this become OpenMP tasks. */
#define SGRT_BVH_TASK_CUTOFF 4096u
/** Hard depth limit of the layout (the traversal stack is sized from the
 *  built depth, this only bounds the parameter). */
#define SGRT_BVH_DEPTH_LIMIT 64u

/** Bins of the spatial split search along one axis. */
#define SGRT_BVH_SPATIAL_BINS 32u
/** Spatial splits are searched only where the best object split's children
 *  overlap by more than this fraction of the root's surface area (Stich et
 *  al.'s alpha). */
#define SGRT_BVH_SPATIAL_ALPHA 1e-3

/** A primitive reference during the build: its box (the triangle's, or the
 *  part of it a spatial split kept) and triangle id. 28 bytes. */
typedef struct bvh_prim {
    geom_box box;
    uint32_t id;
} bvh_prim;

/** A node of the slot tree (before flattening). */
typedef struct bvh_slot {
    geom_box box;
    uint32_t leaf;   /**< 1 leaf, 0 inner */
    uint32_t first;  /**< inner: slot of the first child (second = first + 1); leaf: first reference */
    uint32_t count;  /**< leaf: primitives; inner: split axis */
    uint32_t pad;
} bvh_slot;

/** Build settings and shared state of one build. */
typedef struct bvh_build_ctx {
    bvh_prim *prims;      /**< num_prims references, then room for budget more */
    uint32_t num_prims;
    uint32_t budget;      /**< extra references spatial splits may create (0: none) */
    bvh_slot *slots;      /**< 2 * (num_prims + budget) - 1 slots */
    const float *vertices;   /**< the scene's vertices (xyz), for clipping */
    const uint32_t *indices; /**< the scene's triangles (3 vertex ids each) */
    double spatial_area;  /**< SGRT_BVH_SPATIAL_ALPHA x the root's area (set by the build) */
    uint32_t bins;        /**< SAH bins, or SGRT_BVH_SWEEP */
    uint32_t max_depth;   /**< leaf at this depth (root = 0) */
    uint32_t leaf_size;   /**< leaf at or below this many primitives */
    float cost_t, cost_i; /**< SAH traversal and intersection cost */
    uint32_t threads;     /**< OpenMP threads (>= 1) */
    task_error err;       /**< set when a task ran out of memory */
} bvh_build_ctx;

/** Build the slot tree over ctx->prims (ctx->num_prims >= 1); slot 0 is
 *  the root. A leaf's references are prims[first, first + count); ranges of
 *  different leaves are disjoint, with unused entries between them. Returns SGRT_ERR_OUT_OF_MEMORY (message set) when scratch
 *  memory of the sweep build could not be allocated. */
sgrt_status sgrt_bvh_build_slots(bvh_build_ctx *ctx);

/** Flatten the slot tree (slot 0 the root; nothing when n == 0, an empty
 *  leaf then) over `prims` into one block owned by accel: the nodes
 *  (accel's one buffer) and the leaf order (accel->tri_order), and fill
 *  accel->info; params gives the SAH costs of the figures. Returns
 *  SGRT_ERR_OUT_OF_MEMORY (message set) when the block could not be
 *  allocated, accel untouched. */
sgrt_status sgrt_bvh_flatten(const bvh_slot *slots, const bvh_prim *prims, uint32_t n,
                             const sgrt_accel_params *params, struct sgrt_accel *accel);

#endif
