/* accel_bvh.h — traversal of the binary SAH BVH (layout: sgrt/layout.h,
 * "BVH layout"; builder: host/build/bvh.c). The contract is that of
 * accel_brute.h: closest and any hit, single ray and 16-ray packet.
 *
 * Single ray: ordered near-first descent in a while-while loop (Aila and
 * Laine, "Understanding the Efficiency of Ray Traversal on GPUs", HPG
 * 2009): the inner loop descends through inner nodes, testing both
 * children of a node (adjacent in memory) and pushing the farther hit
 * child; the outer loop intersects a leaf and pops. Closest hit keeps each
 * pushed child's entry distance and drops popped entries beyond the
 * current hit.
 *
 * Slab test: the robust test of box.h (Ize 2013; the reasoning is there),
 * on the node's lo at floats 0..2 and hi at 4..6.
 *
 * Stack bound (why SGRT_STACK_SIZE entries never overflow): the traversal
 * only pushes when it descends from an inner node at depth k to one child
 * at depth k + 1, and then pushes that child's sibling, also at depth
 * k + 1. Invariant: the stack holds at most one entry per depth 1..k of the
 * current node, in increasing depth from bottom to top (a pop returns to
 * the deepest pending sibling, and everything below it is shallower). So
 * the stack never holds more entries than the depth of the deepest leaf,
 * which the builder writes as info.stack_size = max(1, max leaf depth)
 * from the tree it built (host/build/bvh.c); the build caps the depth at
 * params.max_depth <= 64. The packet traversal pushes under the same rule.
 */
#ifndef SGRT_K_ACCEL_BVH_H
#define SGRT_K_ACCEL_BVH_H

#ifndef SGRT_STACK_SIZE
#error "SGRT_STACK_SIZE must be given by the host"
#endif

#include "box.h"

/* With SGRT_FEATURE_TRI_ORDER the triangles are in leaf order and there is
 * no index buffer (host/build/accel.h; SGRT_LEAF_PRIM in features.h). */
#if SGRT_HAS_TRI_ORDER
#define SGRT_ACCEL_KERNEL_PARAMS , __global const sgrt_bvh_node *bvh_nodes
#define SGRT_ACCEL_KERNEL_ARGS , bvh_nodes
#define SGRT_BVH_INDICES ((__global const uint *)0)
#else
#define SGRT_ACCEL_KERNEL_PARAMS , __global const sgrt_bvh_node *bvh_nodes, __global const uint *bvh_indices
#define SGRT_ACCEL_KERNEL_ARGS , bvh_nodes, bvh_indices
#define SGRT_BVH_INDICES bvh_indices
#endif

/** Robust slab test (box.h) of node `i` against [tmin, tmax]; returns the
 *  entry distance in *tn and 1 on a hit. */
inline int sgrt_bvh_box(const sgrt_box_ray *b, __global const float *nodef, uint i, float tmin, float tmax,
                        float *tn)
{
    float tf;
    return sgrt_box_test(b, nodef + 8u * i, tmin, tmax, tn, &tf);
}

/** Shared single-ray traversal; anyhit != 0 stops at the first hit. */
inline int sgrt_bvh_trace(sgrt_kray *ray, __global const sgrt_triangle *tris, __global const sgrt_bvh_node *nodes,
                          __global const uint *indices, sgrt_hit *hit, int anyhit SGRT_CTR_PARAM)
{
    hit->t = INFINITY;
    hit->prim = SGRT_NO_HIT;
    hit->u = hit->v = 0.0f;
    __global const float *nodef = (__global const float *)nodes;
    __global const uint *nodew = (__global const uint *)nodes;
    sgrt_box_ray b;
    sgrt_box_ray_init(&b, ray, 4u);
    float tn0, tn1;
    SGRT_COUNT(node_bytes, 32);
    if (!sgrt_bvh_box(&b, nodef, 0u, ray->tmin, ray->tmax, &tn0))
        return 0;
    uint stack_w0[SGRT_STACK_SIZE], stack_w1[SGRT_STACK_SIZE];
    float stack_t[SGRT_STACK_SIZE];
    int sp = 0;
    uint w0 = nodew[3], w1 = nodew[7];
    int found = 0;
    for (;;) {
        /* Inner loop: descend until the current node is a leaf. */
        while (!(w1 & SGRT_BVH_LEAF_FLAG)) {
            uint c = w0;
            SGRT_COUNT(tin, 1);
            SGRT_COUNT(node_bytes, 64);
            int h0 = sgrt_bvh_box(&b, nodef, c, ray->tmin, ray->tmax, &tn0);
            int h1 = sgrt_bvh_box(&b, nodef, c + 1u, ray->tmin, ray->tmax, &tn1);
            if (h0 && h1) {
                uint nc = tn1 < tn0 ? c + 1u : c;
                uint fc = nc == c ? c + 1u : c;
                stack_w0[sp] = nodew[8u * fc + 3u];
                stack_w1[sp] = nodew[8u * fc + 7u];
                stack_t[sp] = tn1 < tn0 ? tn0 : tn1;
                ++sp;
                SGRT_COUNT(push, 1);
                SGRT_COUNT(stack_bytes, 12);
                w0 = nodew[8u * nc + 3u];
                w1 = nodew[8u * nc + 7u];
            } else if (h0 | h1) {
                uint nc = h0 ? c : c + 1u;
                w0 = nodew[8u * nc + 3u];
                w1 = nodew[8u * nc + 7u];
            } else {
                /* Pop, skipping entries that begin beyond the closest hit. */
                for (;;) {
                    if (sp == 0)
                        return found;
                    --sp;
                    SGRT_COUNT(pop, 1);
                    SGRT_COUNT(stack_bytes, 12);
                    if (stack_t[sp] <= ray->tmax)
                        break;
                }
                w0 = stack_w0[sp];
                w1 = stack_w1[sp];
            }
        }
        /* Leaf. */
        SGRT_COUNT(tln, 1);
        uint end = w0 + (w1 & SGRT_BVH_COUNT_MASK);
        for (uint i = w0; i < end; ++i) {
            SGRT_COUNT(pit, 1);
            if (sgrt_test_prim(ray, tris, SGRT_LEAF_PRIM(indices, i), hit)) {
                found = 1;
                if (anyhit)
                    return 1;
            }
        }
        for (;;) {
            if (sp == 0)
                return found;
            --sp;
            SGRT_COUNT(pop, 1);
            SGRT_COUNT(stack_bytes, 12);
            if (stack_t[sp] <= ray->tmax)
                break;
        }
        w0 = stack_w0[sp];
        w1 = stack_w1[sp];
    }
}

inline void sgrt_accel_closest(sgrt_kray *ray, __global const sgrt_triangle *tris,
                               uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit SGRT_CTR_PARAM)
{
    sgrt_bvh_trace(ray, tris, bvh_nodes, SGRT_BVH_INDICES, hit, 0 SGRT_CTR_ARG);
}

inline int sgrt_accel_any(sgrt_kray *ray, __global const sgrt_triangle *tris,
                          uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit SGRT_CTR_PARAM)
{
    return sgrt_bvh_trace(ray, tris, bvh_nodes, SGRT_BVH_INDICES, hit, 1 SGRT_CTR_ARG);
}

/* ---- packets: 16 rays per work-item (DESIGN.md §4) ---------------------- *
 * One shared stack of (node words, lane mask); a child is entered by the
 * lanes whose slab test hit it, so a lane never tests triangles of a box it
 * misses; children are visited in the order of the summed entry distance
 * of the lanes that hit both. Same slab test as above, lane by lane, with
 * the near plane selected per lane by the direction's sign bit. */
#define SGRT_ACCEL_HAS_PACKET 1

/** Robust slab test (box.h) of node `i` for the lanes in mask; entry
 *  distances in *tn, returns the lanes that hit it. */
inline int16 sgrt_bvh_box16(const sgrt_kpacket *p, const sgrt_box_packet *q, __global const float *nodef,
                            uint i, int16 mask, float16 *tn)
{
    float16 tf;
    return sgrt_box_test16(p, q, nodef + 8u * i, 4u, p->tmin, p->tmax, mask, tn, &tf);
}

/** Shared packet traversal; anyhit != 0: a lane stops at its first hit. */
inline void sgrt_bvh_trace16(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                             __global const sgrt_bvh_node *nodes, __global const uint *indices,
                             sgrt_kpacket_hit *h, int anyhit SGRT_CTR_PARAM)
{
    h->t = (float16)INFINITY;
    h->u = h->v = (float16)0.0f;
    h->prim = (uint16)SGRT_NO_HIT;
    __global const float *nodef = (__global const float *)nodes;
    __global const uint *nodew = (__global const uint *)nodes;
    sgrt_box_packet q;
    sgrt_box_packet_init(&q, p);
    int16 live = p->active;
    float16 tn0, tn1;
    SGRT_COUNT(node_bytes, 32);
    int16 mask = sgrt_bvh_box16(p, &q, nodef, 0u, live, &tn0);
    if (!any(mask))
        return;
    uint stack_w0[SGRT_STACK_SIZE], stack_w1[SGRT_STACK_SIZE];
    int16 stack_m[SGRT_STACK_SIZE];
    int sp = 0;
    uint w0 = nodew[3], w1 = nodew[7];
    for (;;) {
        while (!(w1 & SGRT_BVH_LEAF_FLAG)) {
            uint c = w0;
            SGRT_COUNT(tin, 1);
            SGRT_COUNT(node_bytes, 64);
            int16 m0 = sgrt_bvh_box16(p, &q, nodef, c, mask, &tn0);
            int16 m1 = sgrt_bvh_box16(p, &q, nodef, c + 1u, mask, &tn1);
            int a0 = any(m0), a1 = any(m1);
            if (a0 && a1) {
                /* Order by the summed entry distances of lanes in both. */
                float16 d = select((float16)0.0f, tn0 - tn1, m0 & m1);
                float8 d8 = d.lo + d.hi;
                float4 d4 = d8.lo + d8.hi;
                float2 d2 = d4.lo + d4.hi;
                int first1 = d2.x + d2.y > 0.0f;
                uint nc = first1 ? c + 1u : c, fc = first1 ? c : c + 1u;
                stack_w0[sp] = nodew[8u * fc + 3u];
                stack_w1[sp] = nodew[8u * fc + 7u];
                stack_m[sp] = first1 ? m0 : m1;
                ++sp;
                SGRT_COUNT(push, 1);
                SGRT_COUNT(stack_bytes, 72);
                mask = first1 ? m1 : m0;
                w0 = nodew[8u * nc + 3u];
                w1 = nodew[8u * nc + 7u];
            } else if (a0 | a1) {
                uint nc = a0 ? c : c + 1u;
                mask = a0 ? m0 : m1;
                w0 = nodew[8u * nc + 3u];
                w1 = nodew[8u * nc + 7u];
            } else {
                for (;;) {
                    if (sp == 0)
                        return;
                    --sp;
                    SGRT_COUNT(pop, 1);
                    SGRT_COUNT(stack_bytes, 72);
                    mask = stack_m[sp] & live;
                    if (any(mask))
                        break;
                }
                w0 = stack_w0[sp];
                w1 = stack_w1[sp];
            }
        }
        SGRT_COUNT(tln, 1);
        uint end = w0 + (w1 & SGRT_BVH_COUNT_MASK);
        int16 saved = p->active;
        p->active = mask;
        for (uint i = w0; i < end; ++i) {
            uint id = SGRT_LEAF_PRIM(indices, i);
            sgrt_triangle tri = tris[id];
            SGRT_COUNT(pit, 1);
            int16 hit = sgrt_intersect16(p, tri.v0.xyz, tri.v1.xyz, tri.v2.xyz, &h->t, &h->u, &h->v);
            h->prim = select(h->prim, (uint16)id, as_uint16(hit));
            if (anyhit) {
                live &= ~hit;
                p->active &= ~hit;
                if (!any(p->active))
                    break;
            } else {
                p->tmax = select(p->tmax, h->t, hit);
            }
        }
        p->active = saved;
        if (anyhit && !any(live))
            return;
        for (;;) {
            if (sp == 0)
                return;
            --sp;
            SGRT_COUNT(pop, 1);
            SGRT_COUNT(stack_bytes, 72);
            mask = stack_m[sp] & live;
            if (any(mask))
                break;
        }
        w0 = stack_w0[sp];
        w1 = stack_w1[sp];
    }
}

inline void sgrt_accel_closest_packet(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                                      uint num_triangles SGRT_ACCEL_KERNEL_PARAMS,
                                      sgrt_kpacket_hit *h SGRT_CTR_PARAM)
{
    sgrt_bvh_trace16(p, tris, bvh_nodes, SGRT_BVH_INDICES, h, 0 SGRT_CTR_ARG);
}

inline void sgrt_accel_any_packet(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                                  uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_kpacket_hit *h SGRT_CTR_PARAM)
{
    sgrt_bvh_trace16(p, tris, bvh_nodes, SGRT_BVH_INDICES, h, 1 SGRT_CTR_ARG);
}

#endif
