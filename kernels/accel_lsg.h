/* accel_lsg.h — Loose Splitted Grid traversal (issue 4; seed "Loose
 * Splitted Grid I/II", "Traversal algorithm I/II"; DESIGN.md §3, §4).
 * Fulfils the contract of accel_brute.h, single-ray and packet kernels.
 *
 * Buffers ("LSG layout" in sgrt/layout.h): nodes (uint2, SG words) and
 * planes (root box header, then per node its loose interval [lo, hi] along
 * its parent's axis). No index buffer: every triangle is stored once, so the
 * triangles are uploaded in leaf order (SGRT_FEATURE_TRI_ORDER, sg_common.h)
 * and a leaf is a range of the triangle buffer.
 *
 * Per ray: a full ray-box test against the root box; at an inner node each
 * child's loose interval clips the node's [tn, tf] (a 1-D slab test per
 * child). The big primitives of a node (child r, when SGRT_LSG_INNER_FLAG is
 * set and the build has SGRT_FEATURE_INNER_PRIMS) form one more child over
 * their own extent; it comes last in the loop, so it is the one descended
 * into first when the ray enters it: big primitives are tested as soon as the
 * node is visited, which shrinks tmax early, and are skipped when the ray
 * misses their interval. Loose cells overlap, so a child is not bounded by its slab: every
 * child whose loose interval the ray crosses is visited, front to back in
 * slab order (the nearest descended into, the others pushed far to near),
 * and a popped child is skipped only when its entry tn lies beyond the
 * closest hit so far. That early out is exact: every primitive stored below
 * a child lies inside the child's loose interval (the builder widens it by
 * sg_pad), so any hit in it has t >= tn.
 *
 * Robustness: an axis with a zero or -0.0 direction component (1/d = +-inf)
 * is never multiplied: the ray is parallel to the child's planes and enters
 * the child iff its origin coordinate lies in [lo, hi] (no 0 * inf NaN).
 * Empty children have [+inf, +inf]: a parallel ray fails the inside test, a
 * crossing one gets tn = +inf (d > 0) or tf = -inf (d < 0), both beyond the
 * finite interval the root box gives. Plane distances are widened by
 * SGRT_SG_EPS_T relative (a few ulp: (p - o) * (1/d) has three roundings).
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

#include "sg_common.h"

/** Children beyond the r cells: 1 when the node keeps big primitives (child
 *  r, a subtree over their extent); compiled out without INNER_PRIMS. */
#if SGRT_HAS_INNER_PRIMS
#define SGRT_LSG_EXTRA(w0) sgrt_lsg_has_inner(w0)
#else
#define SGRT_LSG_EXTRA(w0) 0u
#endif

/** sg_common.h hook: every child of inner node nd whose loose interval the
 *  ray crosses, far to near in slab order (the big-primitive child last);
 *  all but the nearest are pushed (at most r + e - 1), the nearest is
 *  returned. */
inline uint sgrt_sg_inner_step(const sgrt_kray *ray, __global const uint2 *nodes, __global const float *planes,
                               uint2 nd, float *tn, float *tf, sgrt_sg_entry *stack, int *sp SGRT_CTR_PARAM)
{
    (void)nodes;
    uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
    uint child0 = nd.y;
    uint nch = res + SGRT_LSG_EXTRA(nd.x);
    float o = sgrt_comp(ray->org, (int)axis), iv = sgrt_comp(ray->inv, (int)axis);
    int par = isinf(iv);
    int fwd = !(iv < 0.0f);
    uint near_node = SGRT_SG_NONE;
    float near_tn = 0.0f, near_tf = 0.0f;
    /* far to near in slab order: the nearest is descended into */
    for (uint i = 0; i < nch; ++i) {
        uint c = child0 + (i == res ? res : (fwd ? res - 1u - i : i));
        float2 b = vload2(0, planes + sgrt_lsg_plane_offset(c));
        SGRT_COUNT(node_bytes, 8);
        float cn, cf;
        if (par) {
            if (!(o >= b.x && o <= b.y))
                continue;
            cn = *tn;
            cf = *tf;
        } else if (!sgrt_sg_slab(o, iv, b.x, b.y, *tn, *tf, &cn, &cf)) {
            continue;
        }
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
 *  its loose interval; order by the majority direction of the live crossing
 *  lanes; per lane the same arithmetic as the single-ray hook. */
inline uint sgrt_sg_inner_step16(const sgrt_kpacket *p, __global const uint2 *nodes, __global const float *planes,
                                 uint2 nd, float16 *tn, float16 *tf, int16 *live, sgrt_sg_stack16 *s,
                                 int *sp SGRT_CTR_PARAM)
{
    (void)nodes;
    const float16 inf = (float16)INFINITY, ninf = (float16)(-INFINITY);
    uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
    uint child0 = nd.y;
    uint nch = res + SGRT_LSG_EXTRA(nd.x);
    float16 o = sgrt_sg_lanes(p->ox, p->oy, p->oz, axis);
    float16 iv = sgrt_sg_lanes(p->ix, p->iy, p->iz, axis);
    int16 par = isinf(iv);
    int fwd = sgrt_sg_ascending16(*live & (iv > (float16)0.0f) & ~par, *live & (iv < (float16)0.0f) & ~par);
    uint near_node = SGRT_SG_NONE;
    float16 near_tn = inf, near_tf = ninf;
    for (uint i = 0; i < nch; ++i) {
        uint c = child0 + (i == res ? res : (fwd ? res - 1u - i : i));
        float2 b = vload2(0, planes + sgrt_lsg_plane_offset(c));
        SGRT_COUNT(node_bytes, 8);
        float16 cn, cf;
        sgrt_sg_slab16(o, iv, b.x, b.y, *tn, *tf, &cn, &cf);
        int16 inside = (o >= (float16)b.x) & (o <= (float16)b.y);
        cn = select(cn, *tn, par);
        cf = select(cf, *tf, par);
        int16 m = *live & select(cn <= cf, inside, par);
        if (!any(m))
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
