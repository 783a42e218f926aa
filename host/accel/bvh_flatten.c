/* bvh_flatten.c — phase 3 of the BVH build (bvh_internal.h): the slot
 * tree becomes the device layout (layout.h "BVH layout": the root node, the
 * pad, then 64-byte pair records in the grouped depth-first order of
 * place_group), the leaves' references become the triangle order
 * (accel->tri_order), and the figures of sgrt_accel_info are gathered on
 * the way (depth, areas, SAH cost, stack size). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "accel/bvh_internal.h"
#include "util/error.h"

_Static_assert(sizeof(sgrt_bvh_node) == SGRT_BVH_NODE_BYTES, "sgrt_bvh_node must be 32 bytes");
_Static_assert(offsetof(sgrt_bvh_node, word0) == 12, "word0 at byte 12");
_Static_assert(offsetof(sgrt_bvh_node, hi_x) == 16, "hi_x at byte 16");
_Static_assert(offsetof(sgrt_bvh_node, word1) == 28, "word1 at byte 28");
_Static_assert(sizeof(sgrt_bvh_pair) == SGRT_BVH_PAIR_BYTES && SGRT_BVH_PAIR_BYTES == 2 * SGRT_BVH_NODE_BYTES,
               "sgrt_bvh_pair must be two slots");
_Static_assert(offsetof(sgrt_bvh_pair, hi_x) == 4 * SGRT_BVH_PAIR_HI(0), "hi_x at float SGRT_BVH_PAIR_HI(0)");
_Static_assert(offsetof(sgrt_bvh_pair, lo_z) == 4 * SGRT_BVH_PAIR_LO(2), "lo_z at float SGRT_BVH_PAIR_LO(2)");
_Static_assert(offsetof(sgrt_bvh_pair, hi_z) == 4 * SGRT_BVH_PAIR_HI(2), "hi_z at float SGRT_BVH_PAIR_HI(2)");
_Static_assert(offsetof(sgrt_bvh_pair, word0) == 4 * SGRT_BVH_PAIR_WORD0, "word0 at float 12");
_Static_assert(offsetof(sgrt_bvh_pair, word1) == 4 * SGRT_BVH_PAIR_WORD1, "word1 at float 14");

/** Figures gathered while flattening. */
typedef struct flat_stats {
    uint64_t inner, leaves, depth_sum;
    uint32_t max_depth;
    double area_sum, sah_sum; /* sah_sum: sum of T A (inner) + I n A (leaf) */
} flat_stats;

typedef struct flattener {
    const bvh_slot *slots;
    const bvh_prim *prims;
    sgrt_bvh_node *out;
    uint32_t *order; /**< the leaves' triangle ids, in leaf order */
    uint32_t next;
    uint32_t next_ref;
    float cost_t, cost_i;
    flat_stats st;
} flattener;

/** Count the nodes and leaf references reachable from a slot (host
 *  recursion, depth <= 64). */
static uint64_t count_nodes(const bvh_slot *slots, uint32_t s, uint64_t *refs)
{
    if (slots[s].leaf) {
        *refs += slots[s].count;
        return 1;
    }
    return 1 + count_nodes(slots, slots[s].first, refs) + count_nodes(slots, slots[s].first + 1, refs);
}

/** Copy slot s's box to node i (at `depth`) and count it; an inner node
 *  gets its inner word here and its children's slot index later
 *  (place_group), a leaf its triangle range later (place_leaf). */
static void place_node(flattener *f, uint32_t s, uint32_t i, uint32_t depth)
{
    const bvh_slot *sl = &f->slots[s];
    sgrt_bvh_node *n = &f->out[i];
    n->lo_x = sl->box.lo[0];
    n->lo_y = sl->box.lo[1];
    n->lo_z = sl->box.lo[2];
    n->hi_x = sl->box.hi[0];
    n->hi_y = sl->box.hi[1];
    n->hi_z = sl->box.hi[2];
    n->word0 = 0u; /* set by place_group or place_leaf */
    double a = geom_box_area(&sl->box);
    f->st.area_sum += a;
    if (sl->leaf) {
        n->word1 = sgrt_bvh_leaf_word(sl->count);
        f->st.leaves++;
        f->st.depth_sum += depth;
        if (depth > f->st.max_depth)
            f->st.max_depth = depth;
        f->st.sah_sum += (double)f->cost_i * (double)sl->count * a;
        return;
    }
    n->word1 = sgrt_bvh_inner_word(sl->count);
    f->st.inner++;
    f->st.sah_sum += (double)f->cost_t * a;
}

/** Leaf slot s at node i: its references, packed (build ranges have
 *  gaps), as the next range of the leaf order. */
static void place_leaf(flattener *f, uint32_t s, uint32_t i)
{
    const bvh_slot *sl = &f->slots[s];
    f->out[i].word0 = f->next_ref;
    for (uint32_t k = 0; k < sl->count; ++k)
        f->order[f->next_ref++] = f->prims[sl->first + k].id;
}

/** Give inner slot s at node i (already placed, at `depth`) its children
 *  and, for inner children, their children, in one run of slots: the
 *  children's pair, then the pairs of child 0's and child 1's children.
 *  Those are the three records a packet's two-level step reads at this
 *  node (kernels/accel_bvh.h), so they lie within 192 bytes instead of
 *  the third one past child 0's whole subtree; the single-ray kernel
 *  reads the first and one of the others, asking for both. Below, the
 *  grandchildren repeat this in depth-first order, which is also the
 *  leaves' order (as a plain depth-first layout has it). */
static void place_group(flattener *f, uint32_t s, uint32_t i, uint32_t depth)
{
    const bvh_slot *sl = &f->slots[s];
    uint32_t c = f->next;
    f->next += 2;
    f->out[i].word0 = c;
    uint32_t gc[2] = {0, 0};
    for (uint32_t k = 0; k < 2; ++k)
        place_node(f, sl->first + k, c + k, depth + 1);
    for (uint32_t k = 0; k < 2; ++k) {
        const bvh_slot *ch = &f->slots[sl->first + k];
        if (ch->leaf)
            continue;
        gc[k] = f->next;
        f->next += 2;
        f->out[c + k].word0 = gc[k];
        for (uint32_t j = 0; j < 2; ++j)
            place_node(f, ch->first + j, gc[k] + j, depth + 2);
    }
    for (uint32_t k = 0; k < 2; ++k) {
        const bvh_slot *ch = &f->slots[sl->first + k];
        if (ch->leaf) {
            place_leaf(f, sl->first + k, c + k);
            continue;
        }
        for (uint32_t j = 0; j < 2; ++j) {
            uint32_t g = ch->first + j;
            if (f->slots[g].leaf)
                place_leaf(f, g, gc[k] + j);
            else
                place_group(f, g, gc[k] + j, depth + 2);
        }
    }
}

/** The whole tree from the root slot (0) at node 0. */
static void place(flattener *f)
{
    place_node(f, 0, 0, 0);
    if (f->slots[0].leaf)
        place_leaf(f, 0, 0);
    else
        place_group(f, 0, 0, 0);
}

/** Replace every sibling pair (slots c and c + 1, c even) of the
 *  flattened tree by its pair record (layout.h "BVH layout"): place()
 *  writes one sgrt_bvh_node per slot, the kernels read siblings
 *  interleaved by axis. The root (slot 0) stays one node, slot 1 is the
 *  pad; 2 + 2 * inner slots, so every slot after the pad is in exactly
 *  one pair. */
static void pack_pairs(sgrt_bvh_node *nodes, uint64_t num_slots)
{
    for (uint64_t c = SGRT_BVH_FIRST_PAIR; c + 1 < num_slots; c += 2) {
        sgrt_bvh_pair p = sgrt_bvh_make_pair(&nodes[c], &nodes[c + 1]);
        memcpy(&nodes[c], &p, sizeof p);
    }
}

sgrt_status sgrt_bvh_flatten(const bvh_slot *slots, const bvh_prim *prims, uint32_t n,
                             const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    uint64_t refs = 0;
    uint64_t num_nodes = n ? count_nodes(slots, 0, &refs) : 1;
    /* the pad slot after an inner root (layout.h): pair records on
     * 64-byte boundaries of the device buffer */
    uint64_t num_slots = num_nodes > 1 ? num_nodes + 1 : num_nodes;
    size_t node_bytes = (size_t)num_slots * sizeof(sgrt_bvh_node);
    size_t index_bytes = (size_t)(refs ? refs : 1) * sizeof(uint32_t);
    void *block = sgrt_malloc(node_bytes + index_bytes, "bvh nodes and indices");
    if (!block)
        return SGRT_ERR_OUT_OF_MEMORY;
    sgrt_bvh_node *nodes = block;
    uint32_t *indices = (uint32_t *)((char *)block + node_bytes);
    flattener f = {.slots = slots, .prims = prims, .out = nodes, .order = indices, .next = SGRT_BVH_FIRST_PAIR,
                   .cost_t = params->cost_traversal, .cost_i = params->cost_intersect};
    double root_area = 0.0;
    if (n) {
        if (num_slots > 1)
            nodes[SGRT_BVH_PAD_SLOT] = (sgrt_bvh_node){0};
        place(&f);
        pack_pairs(nodes, num_slots);
        root_area = geom_box_area(&slots[0].box);
    } else {
        /* Empty scene: one empty leaf whose box no ray enters. */
        nodes[0] = (sgrt_bvh_node){INFINITY, INFINITY, INFINITY, 0u, -INFINITY, -INFINITY, -INFINITY,
                                   sgrt_bvh_leaf_word(0)};
        indices[0] = 0;
        f.st.leaves = 1;
    }
    sgrt_accel_info *info = &accel->info;
    info->num_nodes = num_nodes;
    info->num_inner = f.st.inner;
    info->num_leaves = f.st.leaves;
    info->max_depth = f.st.max_depth;
    info->mean_leaf_depth = f.st.leaves ? (double)f.st.depth_sum / (double)f.st.leaves : 0.0;
    info->num_references = refs;
    info->bytes_nodes = node_bytes;
    /* Leaves are ranges of the triangle order (accel.h), no index
     * buffer; the references beyond one per triangle are copies of
     * triangles in the device's triangle buffer, which the memory
     * figure counts here (the triangles themselves are excluded). */
    info->bytes_indices = (refs > n ? refs - n : 0) * sizeof(sgrt_triangle);
    info->bytes_planes = 0;
    info->surface_area = f.st.area_sum;
    info->sah_cost = root_area > 0.0 ? f.st.sah_sum / root_area : (double)params->cost_intersect * n;
    /* Stack bound (kernels/accel_bvh.h): a near-first descent pushes at
     * most one sibling per level below the root, so the stack never
     * holds more entries than the deepest leaf's depth. */
    info->stack_size = f.st.max_depth > 0 ? f.st.max_depth : 1;
    accel->data = block;
    accel->destroy_data = NULL;
    accel->defines[0] = '\0';
    accel->tri_order = indices;
    accel->tri_count = (uint32_t)refs;
    sgrt_accel_add_buffer(accel, "bvh_nodes", nodes, node_bytes);
    return SGRT_OK;
}
