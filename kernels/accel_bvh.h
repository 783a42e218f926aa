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
 * Slab test (robust, Ize, "Robust BVH Ray Traversal", JCGT 2(2), 2013):
 * per axis the near plane is chosen by the sign bit of the direction (lo
 * for +, hi for - including -0.0), t_near = (near - o) * inv and t_far =
 * (far - o) * inv_pad, where inv_pad is 1/d enlarged by 4 ulp
 * (SGRT_BVH_PAD), so rounding can only widen the interval: no false
 * misses. A zero direction component gives inv = +-inf; (plane - o) * inv
 * is then +-inf, or NaN exactly when the origin lies on the plane. The
 * interval is accumulated as `t > acc ? t : acc` (near) and
 * `t < acc ? t : acc` (far) starting from the ray's finite tmin and tmax,
 * so a NaN plane distance compares false and leaves the interval as it was:
 * a ray inside a slab's plane counts as inside (conservative), never as a
 * miss, and NaN never propagates.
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

/** Far-plane reciprocal padding: 1 + 2^-21, four ulp of 1 (Ize 2013 needs
 *  two ulp for a correctly rounded reciprocal; the rest covers a 2.5-ulp
 *  division on OpenCL devices without correctly rounded divide). */
#define SGRT_BVH_PAD 1.000000476837158203125f

/** Per-ray traversal constants. */
typedef struct sgrt_bvh_ray {
    float ox, oy, oz;
    float ix, iy, iz; /**< 1 / d (near planes) */
    float px, py, pz; /**< 1 / d padded (far planes) */
    uint nx, ny, nz;  /**< float index of the near plane in a node: k or k + 4 */
} sgrt_bvh_ray;

inline void sgrt_bvh_ray_init(sgrt_bvh_ray *b, const sgrt_kray *r)
{
    b->ox = r->org.x;
    b->oy = r->org.y;
    b->oz = r->org.z;
    b->ix = r->inv.x;
    b->iy = r->inv.y;
    b->iz = r->inv.z;
    b->px = r->inv.x * SGRT_BVH_PAD;
    b->py = r->inv.y * SGRT_BVH_PAD;
    b->pz = r->inv.z * SGRT_BVH_PAD;
    /* signbit: -0.0 counts as negative, matching inv = -inf. */
    b->nx = signbit(r->dir.x) ? 4u : 0u;
    b->ny = signbit(r->dir.y) ? 5u : 1u;
    b->nz = signbit(r->dir.z) ? 6u : 2u;
}

/** Robust slab test of node `i` against [tmin, tmax]; returns the entry
 *  distance in *tn and 1 on a hit. */
inline int sgrt_bvh_box(const sgrt_bvh_ray *b, __global const float *nodef, uint i, float tmin, float tmax,
                        float *tn)
{
    __global const float *f = nodef + 8u * i;
    float tnx = (f[b->nx] - b->ox) * b->ix;
    float tny = (f[b->ny] - b->oy) * b->iy;
    float tnz = (f[b->nz] - b->oz) * b->iz;
    float tfx = (f[b->nx ^ 4u] - b->ox) * b->px;
    float tfy = (f[b->ny ^ 4u] - b->oy) * b->py;
    float tfz = (f[b->nz ^ 4u] - b->oz) * b->pz;
    float n = tmin, x = tmax;
    n = tnx > n ? tnx : n;
    n = tny > n ? tny : n;
    n = tnz > n ? tnz : n;
    x = tfx < x ? tfx : x;
    x = tfy < x ? tfy : x;
    x = tfz < x ? tfz : x;
    *tn = n;
    return n <= x;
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
    sgrt_bvh_ray b;
    sgrt_bvh_ray_init(&b, ray);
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

typedef struct sgrt_bvh_packet {
    float16 px, py, pz; /**< padded reciprocals (far planes) */
    int16 negx, negy, negz; /**< lanes with a negative (or -0.0) direction component */
} sgrt_bvh_packet;

inline int16 sgrt_bvh_box16(const sgrt_kpacket *p, const sgrt_bvh_packet *q, __global const float *nodef,
                            uint i, int16 mask, float16 *tn)
{
    __global const float *f = nodef + 8u * i;
    float16 lox = (float16)f[0], loy = (float16)f[1], loz = (float16)f[2];
    float16 hix = (float16)f[4], hiy = (float16)f[5], hiz = (float16)f[6];
    float16 tnx = (select(lox, hix, q->negx) - p->ox) * p->ix;
    float16 tny = (select(loy, hiy, q->negy) - p->oy) * p->iy;
    float16 tnz = (select(loz, hiz, q->negz) - p->oz) * p->iz;
    float16 tfx = (select(hix, lox, q->negx) - p->ox) * q->px;
    float16 tfy = (select(hiy, loy, q->negy) - p->oy) * q->py;
    float16 tfz = (select(hiz, loz, q->negz) - p->oz) * q->pz;
    float16 n = p->tmin, x = p->tmax;
    n = select(n, tnx, tnx > n);
    n = select(n, tny, tny > n);
    n = select(n, tnz, tnz > n);
    x = select(x, tfx, tfx < x);
    x = select(x, tfy, tfy < x);
    x = select(x, tfz, tfz < x);
    *tn = n;
    return mask & (n <= x);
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
    sgrt_bvh_packet q;
    q.px = p->ix * SGRT_BVH_PAD;
    q.py = p->iy * SGRT_BVH_PAD;
    q.pz = p->iz * SGRT_BVH_PAD;
    q.negx = signbit(p->dx);
    q.negy = signbit(p->dy);
    q.negz = signbit(p->dz);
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
