/* accel_lsg.h — Loose Splitted Grid traversal (docs/lsg.md; seed "Loose
 * Splitted Grid I/II", "Traversal algorithm I/II"; docs/design.md §3, §4).
 * Fulfils the contract of accel_brute.h, single-ray and packet kernels.
 *
 * Buffers ("LSG layout" in sgrt/layout.h): nodes (uint2, SG words) and
 * planes (root box header, then per node its loose box: the 3-D extent of
 * the primitives stored below it). No index buffer: every triangle is stored
 * once, so the triangles are uploaded in leaf order (SGRT_FEATURE_TRI_ORDER,
 * sg_common.h) and a leaf is a range of the triangle buffer.
 *
 * Per ray: a full ray-box test against the root box; at an inner node each
 * child's loose box clips the node's [tn, tf] (the robust slab test of
 * box.h per child). The seed bounds a child only along its parent's split
 * axis; bounding it on all three (docs/lsg.md, "Per-child loose boxes")
 * skips the children a ray passes beside. The big primitives of a node
 * (child r, when SGRT_LSG_INNER_FLAG is set and the build has
 * SGRT_FEATURE_INNER_PRIMS) form one more child over their own extent; it
 * comes last in the loop, so it is the one descended into first when the
 * ray enters it: big primitives are tested as soon as the node is visited,
 * which shrinks tmax early, and are skipped when the ray misses their box.
 * Loose cells overlap, so a child is not bounded by its slab: every child
 * whose loose box the ray crosses is visited, front to back in slab order
 * along the split axis (the nearest descended into, the others pushed far
 * to near), and a popped child is skipped only when its entry tn lies
 * beyond the closest hit so far. That early out is exact: every primitive
 * stored below a child lies inside the child's loose box (the builder
 * widens it by sg_pad), so any hit in it has t >= tn.
 *
 * Robustness: box.h (padded reciprocals for the far planes, NaN-safe
 * accumulation for rays with zero or -0.0 direction components lying in a
 * box plane; no false misses). Empty children have +inf in all six bounds,
 * which every ray misses (box.h).
 *
 * Stack bound (why it cannot overflow): an inner node pushes at most
 * r + e - 1 entries, e = 1 with big primitives (every child it enters but the
 * one descended into). Entries are popped LIFO, so
 * while a node N is processed the stack holds only unvisited siblings of N
 * and of N's ancestors: at most sum (r_A + e_A - 1) over the inner nodes A on
 * N's root path, N included once it pushes. The builder computes the maximum of
 * that sum over the tree it built (lsg.c, flatten: max_stack) and passes it
 * as SGRT_STACK_SIZE, so sp <= SGRT_STACK_SIZE always holds. The packet
 * traversal pushes under the same rule (children any lane enters, all but
 * the one descended into), so the same bound holds for it.
 *
 * The traversal loop, root box test, leaf tests and stack are those of the
 * SG (sg_common.h); the loose variant is only its inner step (the two hooks
 * below). */
#ifndef SGRT_K_ACCEL_LSG_H
#define SGRT_K_ACCEL_LSG_H

#include "box.h"
#include "sg_common.h"

/** Children beyond the r cells: 1 when the node keeps big primitives (child
 *  r, a subtree over their extent); compiled out without INNER_PRIMS. */
#if SGRT_HAS_INNER_PRIMS
#define SGRT_LSG_EXTRA(w0) sgrt_lsg_has_inner(w0)
#else
#define SGRT_LSG_EXTRA(w0) 0u
#endif

/** sg_common.h hook: every child of inner node nd whose loose box the ray
 *  crosses within [*tn, *tf], far to near in slab order (the big-primitive
 *  child last); all but the nearest are pushed (at most r + e - 1), the
 *  nearest is returned. */
SGRT_DEVICE uint sgrt_sg_inner_step(const sgrt_kray *ray, __global const uint2 *nodes, __global const float *planes,
                                    uint2 nd, float *tn, float *tf, sgrt_sg_entry *stack, int *sp SGRT_CTR_PARAM)
{
    (void)nodes;
    uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
    uint child0 = nd.y;
    uint nch = res + SGRT_LSG_EXTRA(nd.x);
    int fwd = !signbit(sgrt_comp(ray->dir, (int)axis));
    sgrt_box_ray b;
    sgrt_box_ray_init(&b, ray, SGRT_LSG_BOX_HI);
    uint near_node = SGRT_SG_NONE;
    float near_tn = 0.0f, near_tf = 0.0f;
    /* far to near in slab order: the nearest is descended into */
    for (uint i = 0; i < nch; ++i) {
        uint c = child0 + (i == res ? res : (fwd ? res - 1u - i : i));
        float cn, cf;
        SGRT_COUNT(node_bytes, 4 * SGRT_LSG_NODE_PLANES);
        if (!sgrt_box_test(&b, planes + sgrt_lsg_plane_offset(c), *tn, *tf, &cn, &cf))
            continue;
        if (near_node != SGRT_SG_NONE)
            sgrt_sg_push(stack, sp, near_node, near_tn, near_tf SGRT_CTR_ARG);
        near_node = c;
        near_tn = cn;
        near_tf = cf;
    }
    if (near_node != SGRT_SG_NONE) {
        *tn = near_tn;
        *tf = near_tf;
    }
    return near_node;
}

/** sg_common.h hook, packet: a child is entered when any live lane crosses
 *  its loose box; order by the majority direction of the live lanes along
 *  the split axis; per lane the same test as the single-ray hook. */
SGRT_DEVICE uint sgrt_sg_inner_step16(const sgrt_kpacket *p, __global const uint2 *nodes,
                                      __global const float *planes, uint2 nd, float16 *tn, float16 *tf, int16 *live,
                                      sgrt_sg_stack16 *s, int *sp SGRT_CTR_PARAM)
{
    (void)nodes;
    const float16 inf = (float16)INFINITY, ninf = (float16)(-INFINITY);
    uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
    uint child0 = nd.y;
    uint nch = res + SGRT_LSG_EXTRA(nd.x);
    sgrt_box_packet q;
    sgrt_box_packet_init(&q, p);
    int16 neg = axis == 0u ? q.negx : (axis == 1u ? q.negy : q.negz);
    int fwd = sgrt_ascending16(*live & ~neg, *live & neg);
    uint near_node = SGRT_SG_NONE;
    float16 near_tn = inf, near_tf = ninf;
    for (uint i = 0; i < nch; ++i) {
        uint c = child0 + (i == res ? res : (fwd ? res - 1u - i : i));
        float16 cn, cf;
        SGRT_COUNT(node_bytes, 4 * SGRT_LSG_NODE_PLANES);
        int16 m = sgrt_box_test16(p, &q, planes + sgrt_lsg_plane_offset(c), SGRT_LSG_BOX_HI, *tn, *tf, *live, &cn,
                                  &cf);
        if (!sgrt_any16(m))
            continue;
        if (near_node != SGRT_SG_NONE)
            sgrt_sg_push16(s, sp, near_node, near_tn, near_tf SGRT_CTR_ARG);
        near_node = c;
        near_tn = select(inf, cn, m);
        near_tf = select(ninf, cf, m);
    }
    if (near_node != SGRT_SG_NONE) {
        *live = near_tn <= near_tf;
        *tn = near_tn;
        *tf = near_tf;
    }
    return near_node;
}

#endif
