/* lsg_internal.h — the Loose Splitted Grid builder (docs/lsg.md; docs/design.md §3;
 * seed slides "Loose Splitted Grid I/II").
 *
 * Phases, in order (one file each):
 *   lsg_split.c  the choice of a split at one node (axis and resolution,
 *                uniform round robin or SAH) over the grid of the node's
 *                primitive midpoints, the big-primitive rule, and the in-place
 *                partition of the node's primitive range: big primitives
 *                first, then the cells in order (every primitive once);
 *   lsg.c        entry point (sgrt_build_lsg for lsg and lsg-sah), the
 *                recursion over subtrees in OpenMP tasks, the flattening into
 *                the arrays of include/sgrt/layout.h ("LSG layout") and the
 *                figures of sgrt_accel_info plus the LSG extras (lsg_stats).
 *
 * Shared with the Splitted Grid (host/accel/sg_internal.h): the node words
 * (SG layout), sg_ctx and its task_error for errors from any task, sg_pad (the
 * outward rounding of every stored plane), SG_MAX_DEPTH
 * and SG_TASK_CUTOFF. Not shared, and why: sg_build_common's recursion
 * allocates exactly r children and two extra plane floats per node, so it
 * can hold neither the big-primitive leaf nor per-child loose boxes;
 * sg_choose_split's SAH counts duplicated references, LSG counts each
 * primitive once in the cell of its midpoint (docs/lsg.md).
 *
 * Loose boxes: a child's box is the 3-D extent of the primitives stored
 * below it, computed from float vertex bounds and widened by sg_pad on
 * every axis, so no primitive sticks out of it by a rounding error. Along
 * the parent's split axis that is the seed's per-child loose interval; the
 * other two axes (16 more bytes per node) let the traversal skip children
 * that the ray passes beside, which 1-D intervals could not (docs/lsg.md,
 * "Per-child loose boxes"). The SAH still prices a child by the node box
 * cut along the axis to the child's interval (cut_area): pricing it by its
 * own box made slower trees (docs/lsg.md). In the seed's per-node mode
 * (LSG_LOOSE_PER_NODE, an experiment selected by the environment variable
 * SGRT_LSG_LOOSE=node) a child's box is the node's box with the split axis
 * cut to its slab widened by the node's two loose planes (the largest reach
 * of any child below and above its slab), as in the seed.
 *
 * Determinism: the tree depends only on the triangles and the parameters;
 * tasks write disjoint ranges of the primitive array and their own subtree
 * nodes; the flattening is sequential. Same output for any thread count.
 */
#ifndef SGRT_HOST_LSG_INTERNAL_H
#define SGRT_HOST_LSG_INTERNAL_H

#include <stdint.h>

#include "accel/accel.h"
#include "accel/sg_internal.h"

/** How children's loose boxes are formed. */
typedef enum lsg_loose_mode {
    LSG_LOOSE_PER_CHILD = 0, /**< each child: the extent of its own primitives (default) */
    LSG_LOOSE_PER_NODE = 1   /**< the seed: slab widened by the node's two loose planes */
} lsg_loose_mode;

/** One node of the temporary tree built by the tasks. */
typedef struct lsg_tnode {
    uint32_t begin;        /**< first entry of its primitives in the id array */
    uint32_t count;        /**< primitives below it (inner: big ones included) */
    uint32_t nbig;         /**< inner: big primitives at [begin, begin + nbig) */
    uint32_t axis, res;    /**< inner: split axis and resolution; res == 0: leaf */
    float reach;           /**< loose widening of the child relative to its slab width */
    geom_box box;            /**< its loose box: what the traversal tests and can reach in it
                                (per child: its primitives' extent; unused when count == 0) */
    struct lsg_tnode *child; /**< inner: res children */
} lsg_tnode;

/** The split chosen at a node. */
typedef struct lsg_split {
    uint32_t axis, res;
    double c0, c1;          /**< midpoint grid along axis: cells of width (c1 - c0) / res */
    double big_extent;      /**< a primitive wider than this along axis stays in the node */
} lsg_split;

/** Build context: the SG context (errors, scene, parameters) and the
 *  primitive data every task reads. */
typedef struct lsg_ctx {
    sg_ctx sg;
    const geom_box *prim_box; /**< bounds of every triangle (float, exact vertex bounds) */
    uint32_t *ids;          /**< triangle ids, partitioned in place */
    lsg_loose_mode mode;
} lsg_ctx;

/** LSG figures beyond sgrt_accel_info (printed by sgrt info; docs/lsg.md
 *  "Figures"). */
typedef struct lsg_stats {
    uint64_t inner_prims;     /**< primitives kept in inner nodes */
    uint64_t inner_with_prims;/**< inner nodes that keep some */
    uint64_t loose_children;  /**< non-empty children the widths are taken over */
    double loose_mean;        /**< mean loose widening (below + above) / slab width */
    double loose_max;         /**< its maximum */
    lsg_loose_mode mode;
} lsg_stats;

/** Choose the split of node `nd` (its range in c->ids) at `depth`, or return
 *  0 for a leaf. Uniform: axis round robin from depth % 3 over axes whose
 *  midpoints differ, resolution params.resolution; SAH: min over axes and r
 *  in 2..params.resolution of r T + I (n_big + sum_i (A_i / A) p_i), 0 when
 *  no split is cheaper than I n. Either way 0 when every primitive is big. */
int lsg_choose_split(lsg_ctx *c, const lsg_tnode *nd, uint32_t depth, lsg_split *out);

/** Partition the node's range by `s` (big first, then cell order, stable)
 *  and fill the res children and the big primitives' child r (begin,
 *  count, loose box, reach) and the node's nbig. Returns 0 on failure (recorded in c). */
int lsg_partition(lsg_ctx *c, lsg_tnode *nd, const lsg_split *s, lsg_tnode *children);

/** The LSG extras of a built lsg / lsg-sah structure; 0 for another type. */
int lsg_get_stats(const struct sgrt_accel *accel, lsg_stats *out);

#endif
