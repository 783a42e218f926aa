/* kd_internal.h — the SAH kD-tree builder's phases (host/accel/kd*.c;
 * `--accel kd`, docs/design.md §3).
 *
 * Files, in phase order (sgrt_build_kd in kd.c):
 *   kd.c      parameter checks, the references (phase 1), the build over
 *             OpenMP tasks, the flattening into the layout of
 *             include/sgrt/layout.h ("kD layout") and the figures of
 *             sgrt_accel_info;
 *   kd_sah.c  the recursive node build (phases 2 to 5): the split search
 *             (event sweep and binning), the leaf rule, the classification
 *             and perfect splits of the references, the tasks.
 *
 * Build phases (one recursive pass, then a flattening pass):
 *  1. References: one (triangle id, clipped box) per triangle; non-finite
 *     vertices are rejected.
 *  2. Split search per node. Cost(split) = T + I * (A_L N_L + A_R N_R) / A,
 *     times 0.8 when one side is empty (empty-space bonus, W&H's lambda);
 *     leaf cost I * N. Planar triangles (box of zero width on the split
 *     axis, lying in the plane) go to the cheaper side. Only planes strictly
 *     inside the node box are candidates, so every split makes progress.
 *     - Nodes of at most KD_BIN_MIN references: exact SAH over all event
 *       positions (Wald and Havran, "On building fast kd-trees for ray
 *       tracing, and on doing that in O(N log^2 N)", 2006, section 4.2):
 *       per axis the start / planar / end events, packed into 34-bit integer
 *       keys, are radix sorted (insertion sort when few) and swept once.
 *     - Larger nodes: min/max binning (Popov et al. 2006, Shevtsov et al.
 *       2007), KD_BINS bins per axis with exact counts at the bin borders,
 *       then the exact sweep over only the events strictly between the two
 *       borders next to each axis's best border.
 *     Per tree level that is O(N) for the binned nodes and O(N) radix passes
 *     (O(n log n) insertion sorts for tiny nodes) below, so about O(N log N)
 *     in all. Against the exact sweep everywhere the SAH cost moved by
 *     -0.03 % (dragon), -0.06 % (Crytek Sponza), 0 % (head); see docs/experiments.md "kD-tree build".
 *  3. Leaf when N <= leaf_size, at the depth limit, or when no split beats
 *     the leaf cost.
 *  4. Perfect splits: a triangle straddling the plane is clipped to each
 *     child box (geom_clip_triangle, host/accel/geometry.h: Sutherland-
 *     Hodgman in double by all six planes of the box grown by a relative
 *     1e-6, bounds rounded outwards to float and clamped to the child box);
 *     a triangle whose clipped polygon is empty leaves that child.
 *  5. Subtrees above KD_TASK_CUTOFF references are built as OpenMP tasks;
 *     each subtree is built independently from the same input, so the tree is
 *     the same for any thread count. Flattening is sequential, depth first.
 *
 * Where a triangle goes relative to the plane p on axis k (box [lo, hi] of
 * its clipped part): hi <= p and lo < p: left; lo >= p and hi > p: right;
 * lo == hi == p (planar): the side the SAH chose; else both. A triangle only
 * touching the plane from one side is not referenced on the other: a ray
 * meets the plane inside the node at a t that is in both children's closed
 * intervals, and a ray lying in the plane visits both (kernels/accel_kd.h).
 */
#ifndef SGRT_HOST_KD_INTERNAL_H
#define SGRT_HOST_KD_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "accel/accel.h"
#include "accel/geometry.h"
#include "accel/task_error.h"

#define KD_TASK_CUTOFF 4096u   /* references: smaller subtrees stay in the current task */
#define KD_MAX_DEPTH_LIMIT 64u /* hard limit of params->max_depth (stack entries) */

/** A triangle reference during the build: id and box of its part in the node. */
typedef struct kd_ref {
    uint32_t prim;
    geom_box box;
} kd_ref;

/** A build node (pointer tree, flattened at the end). */
typedef struct kd_bnode {
    struct kd_bnode *child[2];
    uint32_t *prims;  /**< leaf: triangle ids */
    uint32_t count;   /**< leaf: number of ids */
    uint32_t axis;    /**< 0..2 inner, SGRT_KD_LEAF leaf */
    float split;
    geom_box box;     /**< node box */
} kd_bnode;

/** Build settings and shared state of one build (every task reads it). */
typedef struct kd_ctx {
    const sgrt_scene *scene;
    uint32_t max_depth, leaf_size; /**< leaf at this depth / at or below this many references */
    double cost_t, cost_i;         /**< SAH traversal and intersection cost */
    task_error err;                /**< out of memory somewhere (kd_fail in any task) */
} kd_ctx;

/** Build the subtree over refs (n references, owned: freed here) in the
 *  node box `box` at `depth`, in OpenMP tasks above KD_TASK_CUTOFF
 *  references (call from inside a parallel region's single). Returns NULL
 *  with the failure recorded in c->err when memory ran out. */
kd_bnode *kd_build_node(kd_ctx *c, kd_ref *refs, uint32_t n, const geom_box *box, uint32_t depth);

/** Free a build tree (NULL: nothing). */
void kd_free_bnode(kd_bnode *b);

#endif
