/* sg_internal.h — the Splitted Grid builder and what the Loose Splitted
 * Grid shares with it.
 *
 * Phases, in order (one file each):
 *   sg.c        entry points (sgrt_build_sg), parameter checks, the
 *               recursive build over subtrees (OpenMP tasks), the merge of
 *               the per-task chunks into the three flat arrays of
 *               include/sgrt/layout.h ("SG layout"), and the figures of
 *               sgrt_accel_info;
 *   sg_split.c  the choice of a split at one node: the bounding planes (the
 *               extent of the node's primitives along an axis) and the
 *               resolution and axis, uniform (round robin, fixed r) or SAH
 *               (seed slide "SAH construction algorithm"), and the
 *               distribution of the references to the cells, a reference
 *               spanning several cells clipped exactly to each
 *               (geom_clip_triangle, host/accel/geometry.h), so that it is
 *               duplicated only into the cells the triangle really meets.
 * Boxes, triangle bounds, the clipper and outward rounding are the host
 * geometry layer's (geometry.h); errors from the tasks go through
 * task_error.h.
 *
 * Robustness contract between builder and kernel (kernels/accel_sg.h):
 *  - a node's box is the region the traversal can reach in it: the root box,
 *    cut by every ancestor's planes and cell slab along that ancestor's axis;
 *  - every reference carries the bounding box of its triangle clipped to the
 *    node's box grown by sg_pad() (a few ulp of the coordinates' magnitude);
 *  - the planes of an inner node enclose all of its references' boxes along
 *    the axis, grown by sg_pad(); the cell boundaries are
 *    sg_boundary(p0, p1, r, i) in float, the same expression as the kernel;
 *  - a reference goes to every cell its box meets when grown by sg_pad();
 *  - an axis is split only when a cell is at least SG_MIN_CELL_PADS pads wide,
 *    so a zero-width axis (all primitives in a plane or a point) is never
 *    split and no width is ever divided by zero.
 * The kernel pads its ray intervals by a few ulp of t; together these keep
 * every hit point inside some visited cell that references its triangle.
 *
 * The Loose Splitted Grid shares the node words of the SG layout,
 * sg_pad, the parameter checks and the root box (sg_check_params,
 * sg_root_finish), but has its own build
 * driver: it needs r + 1 children (the big primitives' child) and a loose
 * box per child, which sg_build_common does not allow. See
 * host/accel/lsg_internal.h for what is shared and what differs.
 */
#ifndef SGRT_HOST_SG_INTERNAL_H
#define SGRT_HOST_SG_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "accel/accel.h"
#include "accel/geometry.h"
#include "accel/task_error.h"

/** Deepest tree the builder makes (the depth parameter is refused above). */
#define SG_MAX_DEPTH 64u
/** Subtrees with more references than this are built as OpenMP tasks. The
 *  cut-off depends on the tree only, never on the thread count, so the output
 *  is the same for any number of threads. */
#define SG_TASK_CUTOFF 2048u
/** A cell must be at least this many pads wide for its axis to be split. */
#define SG_MIN_CELL_PADS 64.0f

/** One primitive reference at a node: triangle id and the bounds of the
 *  triangle clipped to the node's (padded) box. 28 bytes. */
typedef struct sg_ref {
    uint32_t prim;
    geom_box box;
} sg_ref;

/** The split chosen at one inner node. */
typedef struct sg_split {
    uint32_t axis;  /**< 0, 1, 2 */
    uint32_t res;   /**< number of cells, 2 .. SGRT_SG_MAX_RES */
    float p0, p1;   /**< bounding planes along axis (padded) */
    float pad;      /**< sg_pad of the axis */
} sg_split;

/** Figures accumulated per chunk and summed in chunk order (deterministic). */
typedef struct sg_stats {
    uint64_t inner, leaves, refs;
    uint64_t leaf_depth_sum;
    uint32_t max_depth;
    uint32_t max_stack;   /**< max over inner nodes of the sum of (r - 1) on its root path, itself included */
    double area;          /**< sum of node box areas */
    double sah;           /**< sum of area * cost (not yet normalised) */
} sg_stats;

struct sg_chunk;

/** A sub-chunk hanging at a slot of its parent chunk's node array. */
typedef struct sg_ext {
    uint32_t slot;
    struct sg_chunk *child;
} sg_ext;

/** The nodes, indices and planes of one subtree, built by one task with
 *  chunk-local offsets; the merge rebases them. The subtree's root is kept
 *  apart (root_w) because it lands in its parent's children group. */
typedef struct sg_chunk {
    uint32_t *nodes;       /**< 2 words per node */
    uint64_t num_nodes, cap_nodes;
    uint32_t *indices;
    uint64_t num_indices, cap_indices;
    float *planes;         /**< stride floats per inner node */
    uint64_t num_inner, cap_inner;
    sg_ext *ext;
    uint64_t num_ext, cap_ext;
    uint32_t root_w[2];
    sg_stats stats;
    /* merge: global bases */
    uint64_t node_base, index_base, plane_base;
} sg_chunk;

struct sg_ctx;

/** The variant hooks of sg_build_common (the SG's split and distribute;
 *  the LSG has its own driver, see above). */
typedef struct sg_variant {
    uint32_t plane_stride; /**< floats per inner node in the planes array */
    /** Split refs[0..n) of a node with box `box` by `split` into res child
     *  arrays (allocated here, owned by the caller afterwards); out_counts[i]
     *  gets the size of child i. Writes the node's plane floats beyond [0]
     *  and [1] to planes_extra (none in the SG, whose stride is 2: the hook
     *  dates from when the LSG used this driver with stride 4). Returns 0 on failure (error recorded in ctx). */
    int (*distribute)(struct sg_ctx *c, const sg_ref *refs, uint32_t n, const geom_box *box,
                      const sg_split *split, sg_ref **out_refs, uint32_t *out_counts, float *planes_extra);
} sg_variant;

/** Build context shared by all tasks. */
typedef struct sg_ctx {
    const sgrt_scene *scene;
    sgrt_accel_params params;
    int sah;                   /**< SAH build (else uniform) */
    const sg_variant *variant;
    task_error err;            /**< the first error of any task */
    uint64_t inner_total;      /**< atomic: inner nodes so far (limit check) */
    uint64_t ref_total;        /**< atomic: leaf references so far */
    uint64_t node_total;       /**< atomic: nodes so far */
} sg_ctx;

/** Padding of an axis with coordinates up to |lo|, |hi|: 2^-21 of the
 *  magnitude (about 8 ulp), never zero. */
static inline float sg_pad(float lo, float hi)
{
    float m = lo < 0.0f ? -lo : lo, h = hi < 0.0f ? -hi : hi;
    m = m > h ? m : h;
    float p = m * 0x1p-21f;
    return p > 0x1p-120f ? p : 0x1p-120f;
}

/** Boundary i (0..r) of the cells between planes p0 and p1: the kernel's
 *  floats (sgrt/layout.h, sgrt_sg_boundary; FP contraction is off in both). */
static inline float sg_boundary(float p0, float p1, uint32_t r, uint32_t i)
{
    return sgrt_sg_boundary(p0, p1, sgrt_sg_cell_width(p0, p1, r), (int32_t)i, r);
}

/** Cell of coordinate x, clamped to [0, r-1]. */
static inline uint32_t sg_cell(float p0, float p1, uint32_t r, double x)
{
    double u = (x - (double)p0) * (double)r / ((double)p1 - (double)p0);
    if (!(u >= 0.0))
        return 0;
    if (u >= (double)(r - 1))
        return r - 1;
    uint32_t c = (uint32_t)u;
    return c;
}

/** The three flat arrays of a built grid (the SG layout, and the LSG's),
 *  handed to the accel as its buffers. */
typedef struct sg_arrays {
    uint32_t *nodes;   /**< 2 words per node */
    uint32_t *indices; /**< primitive references of the leaves (and LSG big children) */
    float *planes;     /**< the root box header, then the per-node plane floats */
} sg_arrays;

/** Free the three arrays (not the struct holding them). */
void sg_arrays_release(sg_arrays *a);

/** Write the planes header: root box lo in [0..2], hi in [4..6], [3] = [7] = 0. */
void sg_write_root_header(float *planes, const geom_box *root);

/** The parameter checks both grid builders share (resolution, depth, SAH
 *  costs when sah), each refusal naming the option; `name` is the
 *  structure's name for the message. */
sgrt_status sg_check_params(const sgrt_accel_params *params, int sah, const char *name);

/** The root box of both grids: the union of the triangles' boxes grown by
 *  sg_pad on every axis; all zero for an empty scene. */
void sg_root_finish(geom_box *root, uint32_t num_triangles);

/** Choose the split of a node with n references, or return 0 for a leaf.
 *  Uniform: axis round robin from depth % 3 (skipping axes too thin to
 *  split), resolution params.resolution. SAH: min over axes and r in
 *  2..params.resolution of r*T + I * sum_i (A_i / A) p_i; 0 when no split is
 *  cheaper than I * n. */
int sg_choose_split(sg_ctx *c, const sg_ref *refs, uint32_t n, const geom_box *box, uint32_t depth,
                    sg_split *out);

/** SG's distribute hook: duplicate each reference into every cell it
 *  overlaps, re-clipping those that span several cells. */
int sg_distribute_split(sg_ctx *c, const sg_ref *refs, uint32_t n, const geom_box *box, const sg_split *split,
                        sg_ref **out_refs, uint32_t *out_counts, float *planes_extra);

/** Lower the inner-node limit (tests only: reaching 2^24 inner nodes takes
 *  gigabytes); 0 restores SGRT_SG_MAX_INNER. The error still names the field. */
void sg_set_inner_limit_for_tests(uint64_t limit);

/** The shared driver: build over the scene with the variant, fill accel. */
sgrt_status sg_build_common(const sgrt_scene *scene, const sgrt_accel_params *params, int sah,
                            const sg_variant *variant, const char *name, struct sgrt_accel *accel);

#endif
