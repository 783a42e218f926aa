/* accel_bvh.h — traversal of the binary SAH BVH (layout: sgrt/layout.h,
 * "BVH layout"; builder: host/accel/bvh.c). The contract is that of
 * accel_brute.h: closest and any hit, single ray and 16-ray packet.
 *
 * Single ray: ordered descent in a while-while loop (Aila and Laine,
 * "Understanding the Efficiency of Ray Traversal on GPUs", HPG 2009): the
 * inner loop descends through inner nodes, testing both children of a node
 * (adjacent in memory) and pushing the later one when both are hit; the
 * outer loop intersects a leaf and pops. Closest hit keeps each pushed
 * child's entry distance and drops popped entries beyond the current hit.
 * Order: by the ray's direction along the node's split axis (child 0 holds
 * the lower centroids; as pbrt's BVH does), not by the children's entry
 * distances: a ray whose origin lies in both boxes (every top node for a
 * camera inside a building, every node above a diffuse ray's origin) has
 * equal entry distances there, and the distance order then took child 0
 * whatever the direction. The sign order is also known before the box
 * test ends. Measured in docs/experiments.md ("BVH child order").
 *
 * Slab test: the robust test of box.h (Ize 2013; the reasoning is there).
 * The root is one box (lo at floats 0..2, hi at 4..6); below it siblings
 * are one pair record interleaved by axis (sgrt/layout.h), so the single-
 * ray kernel tests both children with the same arithmetic as box.h on
 * two-lane vectors (sgrt_bvh_pair_test): per axis one load of both near
 * planes and one of both far planes, chosen by the direction's sign, and
 * no shuffle or horizontal operation (a float8 test of the old layout, which
 * needed both, was 38 % slower: docs/experiments.md "Kernel
 * micro-optimisations"). PoCL runs the single-ray kernel as scalar code per
 * work-item, so a two-lane operation does the work of two; the packet
 * kernel tests a child across its 16 lanes instead.
 * The single-ray kernel also asks for the pair records of the children's
 * children as soon as it has read the children's words (SGRT_PREFETCH of
 * features.h, a prefetch instruction on CPUs, nothing on GPUs): the next
 * step's load then overlaps this step's slab test.
 *
 * Stack bound (why SGRT_STACK_SIZE entries never overflow): the traversal
 * only pushes when it descends from an inner node at depth k to one child
 * at depth k + 1, and then pushes that child's sibling, also at depth
 * k + 1. Invariant: the stack holds at most one entry per depth 1..k of the
 * current node, in increasing depth from bottom to top (a pop returns to
 * the deepest pending sibling, and everything below it is shallower). So
 * the stack never holds more entries than the depth of the deepest leaf,
 * which the builder writes as info.stack_size = max(1, max leaf depth)
 * from the tree it built (host/accel/bvh.c); the build caps the depth at
 * params.max_depth <= 64. The packet traversal has its own bound
 * (SGRT_BVH_STACK16, proof below).
 */
#ifndef SGRT_K_ACCEL_BVH_H
#define SGRT_K_ACCEL_BVH_H

#ifndef SGRT_STACK_SIZE
#error "SGRT_STACK_SIZE must be given by the host"
#endif

#include "box.h"

/* With SGRT_FEATURE_TRI_ORDER the triangles are in leaf order and there is
 * no index buffer (host/accel/accel.h; SGRT_LEAF_PRIM in features.h). */
#if SGRT_HAS_TRI_ORDER
#define SGRT_ACCEL_KERNEL_PARAMS , __global const sgrt_bvh_node *bvh_nodes
#define SGRT_ACCEL_KERNEL_ARGS , bvh_nodes
#define SGRT_BVH_INDICES ((__global const uint *)0)
#else
#define SGRT_ACCEL_KERNEL_PARAMS , __global const sgrt_bvh_node *bvh_nodes, __global const uint *bvh_indices
#define SGRT_ACCEL_KERNEL_ARGS , bvh_nodes, bvh_indices
#define SGRT_BVH_INDICES bvh_indices
#endif

/** Bytes of one single-ray stack entry (two node words and the entry
 *  distance), the statistics' stack traffic per push and per pop. */
#define SGRT_BVH_ENTRY_BYTES 12

/** Per-ray constants of the pair test and the child order: bit a of
 *  `back` is set when the ray runs towards lower coordinates along axis a
 *  (its sign bit; -0.0 counts as negative, matching inv = -inf, as in
 *  box.h); from it the float offsets of the near and far planes of child 0
 *  in a pair record (layout.h; child 1 is the next float). */
typedef struct sgrt_bvh_pair_ray {
    uint back;       /**< sign bits of the direction, bit a for axis a */
    uint nx, ny, nz; /**< near planes */
    uint fx, fy, fz; /**< far planes */
} sgrt_bvh_pair_ray;

/** The plane offsets for the direction signs `back` (bit a: axis a runs
 *  towards lower coordinates). */
SGRT_DEVICE void sgrt_bvh_pair_ray_signs(sgrt_bvh_pair_ray *q, uint back)
{
    q->back = back;
    q->nx = (q->back & 1u) ? SGRT_BVH_PAIR_HI(0) : SGRT_BVH_PAIR_LO(0);
    q->ny = (q->back & 2u) ? SGRT_BVH_PAIR_HI(1) : SGRT_BVH_PAIR_LO(1);
    q->nz = (q->back & 4u) ? SGRT_BVH_PAIR_HI(2) : SGRT_BVH_PAIR_LO(2);
    q->fx = q->nx ^ 2u; /* lo <-> hi of the same axis: offsets 4a and 4a + 2 */
    q->fy = q->ny ^ 2u;
    q->fz = q->nz ^ 2u;
}

SGRT_DEVICE void sgrt_bvh_pair_ray_init(sgrt_bvh_pair_ray *q, const sgrt_kray *r)
{
    sgrt_bvh_pair_ray_signs(q, (uint)signbit(r->dir.x) | ((uint)signbit(r->dir.y) << 1) |
                                   ((uint)signbit(r->dir.z) << 2));
}

/** Robust slab test (box.h, lane k = child k) of both children in the pair
 *  record at f against [tmin, tmax]: entry distances in *tn, returns the
 *  lanes (-1) whose clipped interval is not empty. */
SGRT_DEVICE_FORCEINLINE int2 sgrt_bvh_pair_test(const sgrt_box_ray *b, const sgrt_bvh_pair_ray *q,
                                                __global const float *f, float tmin, float tmax, float2 *tn)
{
    float2 n = (float2)tmin, x = (float2)tmax;
    SGRT_SLAB_INTERVAL(float2, n, x, vload2(0, f + q->nx), vload2(0, f + q->ny), vload2(0, f + q->nz),
                       vload2(0, f + q->fx), vload2(0, f + q->fy), vload2(0, f + q->fz), (float2)b->ox, (float2)b->oy,
                       (float2)b->oz, b->ix, b->iy, b->iz, b->px, b->py, b->pz);
    *tn = n;
    return n <= x;
}

/* Pop the next entry that begins within the culling distance tc into
 * (w0, w1), skipping the others; return `found` when the stack runs out.
 * A macro, not a function: it returns from the traversal, and the hot loop
 * keeps its locals in registers. */
#define SGRT_BVH_POP_OR_RETURN(found)                                                                                  \
    do {                                                                                                               \
        for (;;) {                                                                                                     \
            if (sp == 0)                                                                                               \
                return (found);                                                                                        \
            --sp;                                                                                                      \
            SGRT_COUNT(pop, 1);                                                                                        \
            SGRT_COUNT(stack_bytes, SGRT_BVH_ENTRY_BYTES);                                                             \
            if (stack_t[sp] <= tc)                                                                                     \
                break;                                                                                                 \
        }                                                                                                              \
        w0 = stack_w0[sp];                                                                                             \
        w1 = stack_w1[sp];                                                                                             \
    } while (0)

/** Shared single-ray traversal; anyhit != 0 stops at the first hit. */
SGRT_DEVICE int sgrt_bvh_trace(sgrt_kray *ray, __global const sgrt_triangle *tris,
                               __global const sgrt_bvh_node *nodes, __global const uint *indices, sgrt_hit *hit,
                               int anyhit SGRT_CTR_PARAM)
{
    sgrt_hit_miss(hit);
    __global const float *nodef = (__global const float *)nodes;
    __global const uint *nodew = (__global const uint *)nodes;
    sgrt_box_ray b;
    sgrt_box_ray_init(&b, ray, SGRT_BVH_ROOT_HI);
    sgrt_bvh_pair_ray q;
    sgrt_bvh_pair_ray_init(&q, ray);
    float tn0, tf0;
    SGRT_COUNT(node_bytes, SGRT_BVH_NODE_BYTES);
    float tc = ray->tmax * SGRT_BOX_CULL; /* culling distance (box.h), updated after each leaf */
    if (!sgrt_box_test(&b, nodef, ray->tmin, tc, &tn0, &tf0))
        return 0;
    uint stack_w0[SGRT_STACK_SIZE], stack_w1[SGRT_STACK_SIZE];
    float stack_t[SGRT_STACK_SIZE];
    int sp = 0;
    uint w0 = nodew[SGRT_BVH_ROOT_WORD0], w1 = nodew[SGRT_BVH_ROOT_WORD1];
    int found = 0;
    for (;;) {
        /* Inner loop: descend until the current node is a leaf. */
        while (!sgrt_bvh_is_leaf(w1)) {
            __global const float *f = nodef + SGRT_BVH_SLOT_FLOATS * w0; /* the children's pair record */
            SGRT_COUNT(tin, 1);
            SGRT_COUNT(node_bytes, SGRT_BVH_PAIR_BYTES);
            float2 tn;
            int2 h = sgrt_bvh_pair_test(&b, &q, f, ray->tmin, tc, &tn);
            uint4 cw = vload4(0, (__global const uint *)f + SGRT_BVH_PAIR_WORD0); /* word0[2], word1[2] */
            /* one level ahead: the pair records of inner children, before
             * the box test decides which one is next (docs/experiments.md,
             * "BVH prefetch one level ahead") */
            if (!sgrt_bvh_is_leaf(cw.z))
                SGRT_PREFETCH(nodef + SGRT_BVH_SLOT_FLOATS * cw.x);
            if (!sgrt_bvh_is_leaf(cw.w))
                SGRT_PREFETCH(nodef + SGRT_BVH_SLOT_FLOATS * cw.y);
            if (h.x & h.y) {
                /* child 1 (the higher centroids, bvh_sah.c) first when
                 * the ray runs down the split axis */
                int near1 = (q.back >> sgrt_bvh_inner_axis(w1)) & 1u;
                stack_w0[sp] = near1 ? cw.x : cw.y;
                stack_w1[sp] = near1 ? cw.z : cw.w;
                stack_t[sp] = near1 ? tn.x : tn.y;
                ++sp;
                SGRT_COUNT(push, 1);
                SGRT_COUNT(stack_bytes, SGRT_BVH_ENTRY_BYTES);
                w0 = near1 ? cw.y : cw.x;
                w1 = near1 ? cw.w : cw.z;
            } else if (h.x | h.y) {
                /* a branch, not a select: the next step's loads start on
                 * the predicted child (features.h) */
                if (h.x) {
                    SGRT_KEEP_BRANCH();
                    w0 = cw.x;
                    w1 = cw.z;
                } else {
                    w0 = cw.y;
                    w1 = cw.w;
                }
            } else {
                /* Pop, skipping entries that begin beyond the closest hit. */
                SGRT_BVH_POP_OR_RETURN(found);
            }
        }
        /* Leaf. */
        SGRT_COUNT(tln, 1);
        uint end = w0 + sgrt_bvh_leaf_count(w1);
        for (uint i = w0; i < end; ++i) {
            SGRT_COUNT(pit, 1);
            if (sgrt_test_prim(ray, tris, SGRT_LEAF_PRIM(indices, i), hit SGRT_CTR_ARG)) {
                found = 1;
                if (anyhit)
                    return 1;
            }
        }
        tc = ray->tmax * SGRT_BOX_CULL;
        SGRT_BVH_POP_OR_RETURN(found);
    }
}

/* ---- packets: 16 rays per work-item (docs/design.md §4) ----------------- *
 * One shared stack of (node words, lane mask, the lanes' entry distances);
 * a child is entered by the lanes whose slab test hit it, so a lane never
 * tests triangles of a box it misses, and a popped child by those of them
 * whose closest hit so far is not nearer than their entry into it (the
 * single-ray kernel's rule, lane by lane); when lanes hit both children,
 * they are visited in the order of the direction of most active lanes
 * along the split axis. Same slab test as above, lane by lane, with the
 * near plane selected per lane by the direction's sign bit; when all lanes
 * agree on every sign (nearly every packet of primary and shadow rays) the
 * near and far planes are read once as scalars for all lanes instead
 * (docs/experiments.md, "Packet fast paths").
 *
 * Two levels per step (docs/experiments.md, "BVH packets: two levels per
 * step"): at an inner node X the packet tests the boxes of X's leaf
 * children and of its inner children's children (read from those
 * children's pair records, two independent loads) and skips the test of
 * the inner children themselves: a child's box lies inside its parent's,
 * so a lane that hits a grandchild would have hit its parent. That halves
 * the chain of dependent steps (load, slab test, branch) of a descent;
 * the candidates, at most four, are ordered by the direction along X's
 * axis and then along each inner child's axis, the first with lanes is
 * taken and the others with lanes are pushed.
 *
 * Stack bound (why SGRT_BVH_STACK16 entries never overflow): an inner
 * candidate lies two levels below the node X whose step found it, so every
 * step runs at an inner node of even depth (the root's at 0), at most
 * D - 1 for D = SGRT_STACK_SIZE >= the deepest leaf's depth (see above).
 * A step pushes at most three entries, and the stack is last in, first
 * out, so the entries on it were pushed by steps at ancestors of the
 * current node, at most three per ancestor: at most 3 (floor((D - 1) / 2)
 * + 1) = 3 floor((D + 1) / 2) entries. */
#define SGRT_ACCEL_HAS_PACKET 1

/** Bytes of one packet stack entry (two node words, the lane mask, the
 *  lanes' entry distances): the statistics' stack traffic per push and
 *  per pop. */
#define SGRT_BVH_ENTRY16_BYTES 136

/** Entries of the packet stack: at most three per two-level step on the
 *  path to the current node (proof above). */
#define SGRT_BVH_STACK16 (3 * ((SGRT_STACK_SIZE + 1) / 2))

/** Pop the top entry that some lane still needs: a lane of its mask that
 *  is live and whose closest hit so far is not nearer than its entry
 *  distance (entries no lane needs are dropped). Sets the node words and
 *  those lanes; returns 0 when the stack is empty. */
SGRT_DEVICE_FORCEINLINE int sgrt_bvh_pop16(const uint *stack_w0, const uint *stack_w1, const int16 *stack_m,
                                           const float16 *stack_t, int *sp, int16 live, float16 tmax, uint *w0,
                                           uint *w1, int16 *mask SGRT_CTR_PARAM)
{
    for (;;) {
        if (*sp == 0)
            return 0;
        --*sp;
        SGRT_COUNT(pop, 1);
        SGRT_COUNT(stack_bytes, SGRT_BVH_ENTRY16_BYTES);
        *mask = stack_m[*sp] & live & (stack_t[*sp] <= tmax);
        if (sgrt_any16(*mask))
            break;
    }
    *w0 = stack_w0[*sp];
    *w1 = stack_w1[*sp];
    return 1;
}

/** Box k (0 or 1) of the pair record at f for the lanes of mask: the
 *  planes read once for all lanes when uniform, else lane by lane. */
SGRT_DEVICE_FORCEINLINE int16 sgrt_bvh_box16(const sgrt_kpacket *p, const sgrt_box_packet *q,
                                             const sgrt_bvh_pair_ray *pr, __global const float *f, uint k, int uniform,
                                             float16 tc, int16 mask, float16 *tn)
{
    float16 tf;
    if (uniform)
        return sgrt_box_slabs16(p, q, (float16)f[pr->nx + k], (float16)f[pr->ny + k], (float16)f[pr->nz + k],
                                (float16)f[pr->fx + k], (float16)f[pr->fy + k], (float16)f[pr->fz + k], p->tmin,
                                tc, mask, tn, &tf);
    return sgrt_box_planes16(p, q, f[SGRT_BVH_PAIR_LO(0) + k], f[SGRT_BVH_PAIR_LO(1) + k], f[SGRT_BVH_PAIR_LO(2) + k],
                             f[SGRT_BVH_PAIR_HI(0) + k], f[SGRT_BVH_PAIR_HI(1) + k], f[SGRT_BVH_PAIR_HI(2) + k],
                             p->tmin, tc, mask, tn, &tf);
}

/** One candidate of a two-level step: node words, lanes, entry distances. */
typedef struct sgrt_bvh_cand16 {
    uint w0, w1;
    int16 m;
    float16 t;
} sgrt_bvh_cand16;

/** The candidates of the child with words (cw0, cw1), box k of the pair
 *  record at f: a leaf child is one candidate (*a; *b has no lanes), its
 *  box tested; an inner child gives its own two children, in the order of
 *  the direction along its split axis, tested from its pair record (a
 *  child's box lies inside its parent's, so the parent's test is not
 *  needed for them). */
SGRT_DEVICE_FORCEINLINE void sgrt_bvh_expand16(const sgrt_kpacket *p, const sgrt_box_packet *q,
                                               const sgrt_bvh_pair_ray *pr, __global const float *nodef,
                                               __global const float *f, uint k, uint cw0, uint cw1, uint back,
                                               int uniform, float16 tc, int16 mask, sgrt_bvh_cand16 *a,
                                               sgrt_bvh_cand16 *b SGRT_CTR_PARAM)
{
    if (sgrt_bvh_is_leaf(cw1)) {
        a->m = sgrt_bvh_box16(p, q, pr, f, k, uniform, tc, mask, &a->t);
        a->w0 = cw0;
        a->w1 = cw1;
        b->m = (int16)0;
        b->t = (float16)0.0f;
        b->w0 = b->w1 = 0u;
        return;
    }
    __global const float *g = nodef + SGRT_BVH_SLOT_FLOATS * cw0;
    SGRT_COUNT(tin, 1);
    SGRT_COUNT(node_bytes, SGRT_BVH_PAIR_BYTES);
    uint4 gw = vload4(0, (__global const uint *)g + SGRT_BVH_PAIR_WORD0);
    float16 t0, t1;
    int16 m0 = sgrt_bvh_box16(p, q, pr, g, 0u, uniform, tc, mask, &t0);
    int16 m1 = sgrt_bvh_box16(p, q, pr, g, 1u, uniform, tc, mask, &t1);
    int first1 = (back >> sgrt_bvh_inner_axis(cw1)) & 1u;
    a->w0 = first1 ? gw.y : gw.x;
    a->w1 = first1 ? gw.w : gw.z;
    a->m = first1 ? m1 : m0;
    a->t = first1 ? t1 : t0;
    b->w0 = first1 ? gw.x : gw.y;
    b->w1 = first1 ? gw.z : gw.w;
    b->m = first1 ? m0 : m1;
    b->t = first1 ? t0 : t1;
}

/** Shared packet traversal; anyhit != 0: a lane stops at its first hit.
 *  uniform != 0 (a constant at each call): every active lane has the
 *  direction signs `back`, and the near and far planes are read once for
 *  all lanes (sgrt_box_slabs16) instead of chosen lane by lane; the same
 *  planes, so the same hits. */
SGRT_DEVICE_FORCEINLINE void sgrt_bvh_trace16_signs(sgrt_kpacket *p, const sgrt_box_packet *qp,
                                                    __global const sgrt_triangle *tris,
                                                    __global const sgrt_bvh_node *nodes, __global const uint *indices,
                                                    sgrt_kpacket_hit *h, int anyhit, uint back,
                                                    int uniform SGRT_CTR_PARAM)
{
    sgrt_kpacket_hit_miss(h);
    __global const float *nodef = (__global const float *)nodes;
    __global const uint *nodew = (__global const uint *)nodes;
    sgrt_box_packet q = *qp;
    sgrt_bvh_pair_ray pr;
    sgrt_bvh_pair_ray_signs(&pr, back);
    int16 live = p->active;
    float16 tn0, tf0;
    SGRT_COUNT(node_bytes, SGRT_BVH_NODE_BYTES);
    float16 tc = p->tmax * SGRT_BOX_CULL; /* culling distance (box.h), updated after each leaf */
    int16 mask = sgrt_box_test16(p, &q, nodef, SGRT_BVH_ROOT_HI, p->tmin, tc, live, &tn0, &tf0); /* root: one box */
    if (!sgrt_any16(mask))
        return;
    uint stack_w0[SGRT_BVH_STACK16], stack_w1[SGRT_BVH_STACK16];
    int16 stack_m[SGRT_BVH_STACK16];
    float16 stack_t[SGRT_BVH_STACK16]; /* the lanes' entry distances */
    int sp = 0;
    uint w0 = nodew[SGRT_BVH_ROOT_WORD0], w1 = nodew[SGRT_BVH_ROOT_WORD1];
    for (;;) {
        while (!sgrt_bvh_is_leaf(w1)) {
            /* the children's pair record; tin counts the inner nodes whose
             * pair records a step reads (the node's, its inner children's) */
            __global const float *f = nodef + SGRT_BVH_SLOT_FLOATS * w0;
            uint4 fw = vload4(0, (__global const uint *)f + SGRT_BVH_PAIR_WORD0);
            SGRT_COUNT(tin, 1);
            SGRT_COUNT(node_bytes, SGRT_BVH_PAIR_BYTES);
            int first1 = (back >> sgrt_bvh_inner_axis(w1)) & 1u;
            sgrt_bvh_cand16 A, B, C, D;
            sgrt_bvh_expand16(p, &q, &pr, nodef, f, first1 ? 1u : 0u, first1 ? fw.y : fw.x, first1 ? fw.w : fw.z,
                              back, uniform, tc, mask, &A, &B SGRT_CTR_ARG);
            sgrt_bvh_expand16(p, &q, &pr, nodef, f, first1 ? 0u : 1u, first1 ? fw.x : fw.y, first1 ? fw.z : fw.w,
                              back, uniform, tc, mask, &C, &D SGRT_CTR_ARG);
            int aA = sgrt_any16(A.m), aB = sgrt_any16(B.m), aC = sgrt_any16(C.m), aD = sgrt_any16(D.m);
#define SGRT_BVH_PUSH16(X)                                                                                    \
    do {                                                                                                      \
        stack_w0[sp] = X.w0;                                                                                  \
        stack_w1[sp] = X.w1;                                                                                  \
        stack_m[sp] = X.m;                                                                                    \
        stack_t[sp] = X.t;                                                                                    \
        ++sp;                                                                                                 \
        SGRT_COUNT(push, 1);                                                                                  \
        SGRT_COUNT(stack_bytes, SGRT_BVH_ENTRY16_BYTES);                                                      \
    } while (0)
            if (aD && (aA | aB | aC))
                SGRT_BVH_PUSH16(D);
            if (aC && (aA | aB))
                SGRT_BVH_PUSH16(C);
            if (aB && aA)
                SGRT_BVH_PUSH16(B);
#undef SGRT_BVH_PUSH16
            if (aA) {
                SGRT_KEEP_BRANCH();
                mask = A.m;
                w0 = A.w0;
                w1 = A.w1;
            } else if (aB) {
                SGRT_KEEP_BRANCH();
                mask = B.m;
                w0 = B.w0;
                w1 = B.w1;
            } else if (aC) {
                SGRT_KEEP_BRANCH();
                mask = C.m;
                w0 = C.w0;
                w1 = C.w1;
            } else if (aD) {
                mask = D.m;
                w0 = D.w0;
                w1 = D.w1;
            } else {
                if (!sgrt_bvh_pop16(stack_w0, stack_w1, stack_m, stack_t, &sp, live, tc, &w0, &w1, &mask SGRT_CTR_ARG))
                    return;
            }
#if SGRT_HAS_TRI_ORDER
            /* the first triangle of the leaf to be entered (a leaf is a
             * triangle range here; through an index buffer the address
             * would need a load of its own) */
            if (sgrt_bvh_is_leaf(w1))
                SGRT_PREFETCH((__global const float *)(tris + w0));
#endif
        }
        SGRT_COUNT(tln, 1);
#if SGRT_HAS_TRI_ORDER
        /* When the top of the stack is a leaf, the pop after this leaf
         * most likely returns it: its first triangle is asked for now, so
         * that the load overlaps this leaf's tests (the prefetch above
         * comes only a few instructions before its triangle is read;
         * docs/experiments.md, "BVH packets: the next leaf asked for early"). */
        if (sp > 0 && sgrt_bvh_is_leaf(stack_w1[sp - 1]))
            SGRT_PREFETCH((__global const float *)(tris + stack_w0[sp - 1]));
#endif
        uint end = w0 + sgrt_bvh_leaf_count(w1);
        int16 saved = p->active;
        p->active = mask;
        for (uint i = w0; i < end; ++i) {
            uint id = SGRT_LEAF_PRIM(indices, i);
            SGRT_COUNT(pit, 1);
            int16 hit = sgrt_intersect16(p, tris + id, &h->t, &h->u, &h->v SGRT_CTR_ARG);
            h->prim = select(h->prim, (uint16)id, as_uint16(hit));
            if (anyhit) {
                live &= ~hit;
                p->active &= ~hit;
                if (!sgrt_any16(p->active))
                    break;
            } else {
                p->tmax = select(p->tmax, h->t, hit);
            }
        }
        p->active = saved;
        if (anyhit && !sgrt_any16(live))
            return;
        tc = p->tmax * SGRT_BOX_CULL;
        if (!sgrt_bvh_pop16(stack_w0, stack_w1, stack_m, stack_t, &sp, live, tc, &w0, &w1, &mask SGRT_CTR_ARG))
            return;
    }
}

/** Packet traversal: the uniform-sign variant when the packet's lanes
 *  agree on every direction sign, else planes lane by lane. */
SGRT_DEVICE void sgrt_bvh_trace16(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                                  __global const sgrt_bvh_node *nodes, __global const uint *indices,
                                  sgrt_kpacket_hit *h, int anyhit SGRT_CTR_PARAM)
{
    sgrt_box_packet q;
    sgrt_box_packet_init(&q, p);
    int16 live = p->active;
    /* Child order as in the single-ray traversal, by the direction of most
     * active lanes along the node's split axis (all of them when uniform). */
    uint back = (uint)!sgrt_ascending16(live & ~q.negx, live & q.negx) |
                ((uint)!sgrt_ascending16(live & ~q.negy, live & q.negy) << 1) |
                ((uint)!sgrt_ascending16(live & ~q.negz, live & q.negz) << 2);
    if (sgrt_box_packet_uniform(&q, live))
        sgrt_bvh_trace16_signs(p, &q, tris, nodes, indices, h, anyhit, back, 1 SGRT_CTR_ARG);
    else
        sgrt_bvh_trace16_signs(p, &q, tris, nodes, indices, h, anyhit, back, 0 SGRT_CTR_ARG);
}

#define SGRT_BVH_TRACE_ARGS , bvh_nodes, SGRT_BVH_INDICES
SGRT_ACCEL_ENTRY_POINTS(sgrt_bvh_trace, sgrt_bvh_trace16, SGRT_BVH_TRACE_ARGS)

#endif
