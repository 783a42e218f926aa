/* sg_common.h — the traversal framework that the Splitted Grid
 * (accel_sg.h) and the Loose Splitted Grid (accel_lsg.h) share (the LSG's
 * specification: "one traversal framework, with the loose variant as the
 * difference";
 * seed "Traversal algorithm I/II"; docs/design.md §3, §4).
 *
 * Shared: the kernel buffers (nodes as SG words, decoded by the accessors
 * of sgrt/layout.h; primitive indices; planes with the root box header),
 * the widened slab clip, the root box test, leaf tests, the stack and its
 * early-out pop, and the traversal loop itself, single-ray and packet:
 * root box, descend through inner nodes, test the leaf, pop the next entry
 * whose tn does not lie beyond the closest hit.
 *
 * The difference: what happens at one inner node. Each variant defines the
 * two hooks declared below (sgrt_sg_inner_step, sgrt_sg_inner_step16):
 * clip the node's interval, push the children to visit later far to near,
 * return the nearest one. The SG derives one cell range from its two planes;
 * the LSG slab-tests every child's loose box (and its big-primitive
 * child). Exactly one variant is in a program (sgrt.cl), so the hooks have
 * fixed names. The stack bound each variant's builder passes as
 * SGRT_STACK_SIZE holds as long as a hook pushes at most (children - 1)
 * entries per node; each variant header says why its hook does. */
#ifndef SGRT_K_SG_COMMON_H
#define SGRT_K_SG_COMMON_H

/* With SGRT_FEATURE_TRI_ORDER (the LSG, host/accel/accel.h) the triangles
 * are uploaded in leaf order: a leaf's primitives are the triangles
 * [offset, offset + count), there is no index buffer, and the leaf loops
 * read no index (SGRT_LEAF_PRIM, features.h). */
#if SGRT_HAS_TRI_ORDER
#define SGRT_ACCEL_KERNEL_PARAMS , __global const uint2 *sg_nodes, __global const float *sg_planes
#define SGRT_ACCEL_KERNEL_ARGS , sg_nodes, sg_planes
#define SGRT_SG_TRAVERSE_ARGS , sg_nodes, (__global const uint *)0, sg_planes
#else
#define SGRT_ACCEL_KERNEL_PARAMS \
    , __global const uint2 *sg_nodes, __global const uint *sg_indices, __global const float *sg_planes
#define SGRT_ACCEL_KERNEL_ARGS , sg_nodes, sg_indices, sg_planes
#define SGRT_SG_TRAVERSE_ARGS SGRT_ACCEL_KERNEL_ARGS
#endif

#ifndef SGRT_STACK_SIZE
#error "SGRT_STACK_SIZE must be given by the host"
#endif

/** Relative widening of plane distances t (8 ulp: (p - o) * (1/d) has
 *  three roundings). */
#define SGRT_SG_EPS_T 1e-6f
/** No child (node index returned by an inner step that the ray misses). */
#define SGRT_SG_NONE 0xFFFFFFFFu

/** One stack entry of the single-ray traversal: node index and its ray interval. */
typedef struct sgrt_sg_entry {
    uint node;
    float tn, tf;
} sgrt_sg_entry;
/** Bytes of one single-ray stack entry, the statistics' stack traffic per
 *  push and per pop. */
#define SGRT_SG_ENTRY_BYTES 12

/** The packet traversal's stack: per entry a node and the lanes' intervals
 *  (a lane that does not enter the node has [+inf, -inf]). */
/** Bytes of one packet stack entry (node, then tn and tf of 16 lanes), the
 *  statistics' stack traffic per push and per pop. */
#define SGRT_SG_ENTRY16_BYTES 132
typedef struct sgrt_sg_stack16 {
    uint node[SGRT_STACK_SIZE];
    float16 tn[SGRT_STACK_SIZE], tf[SGRT_STACK_SIZE];
} sgrt_sg_stack16;

SGRT_DEVICE float sgrt_sg_min(float a, float b) { return a < b ? a : b; }
SGRT_DEVICE float sgrt_sg_max(float a, float b) { return a > b ? a : b; }
/** t moved a few ulp towards -inf / +inf (infinities stay). */
SGRT_DEVICE float sgrt_sg_down(float t) { return t * (t > 0.0f ? 1.0f - SGRT_SG_EPS_T : 1.0f + SGRT_SG_EPS_T); }
SGRT_DEVICE float sgrt_sg_up(float t) { return t * (t > 0.0f ? 1.0f + SGRT_SG_EPS_T : 1.0f - SGRT_SG_EPS_T); }

SGRT_DEVICE float16 sgrt_sg_min16(float16 a, float16 b) { return select(b, a, a < b); }
SGRT_DEVICE float16 sgrt_sg_max16(float16 a, float16 b) { return select(b, a, a > b); }
SGRT_DEVICE float16 sgrt_sg_down16(float16 t)
{
    return t * select((float16)(1.0f + SGRT_SG_EPS_T), (float16)(1.0f - SGRT_SG_EPS_T), t > (float16)0.0f);
}
SGRT_DEVICE float16 sgrt_sg_up16(float16 t)
{
    return t * select((float16)(1.0f - SGRT_SG_EPS_T), (float16)(1.0f + SGRT_SG_EPS_T), t > (float16)0.0f);
}

/** Slab clip of a crossing ray (iv finite): [*cn, *cf] = [tn, tf] clipped by
 *  the planes lo and hi along one axis, widened by SGRT_SG_EPS_T. Returns
 *  *cn <= *cf. A parallel ray (iv = +-inf) must be handled by the caller.
 *  Why the SG family's slab rule is not box.h's: box.h, "The three slab
 *  tests and why". */
SGRT_DEVICE int sgrt_sg_slab(float o, float iv, float lo, float hi, float tn, float tf, float *cn, float *cf)
{
    float t0 = (lo - o) * iv, t1 = (hi - o) * iv;
    *cn = sgrt_sg_max(tn, sgrt_sg_down(sgrt_sg_min(t0, t1)));
    *cf = sgrt_sg_min(tf, sgrt_sg_up(sgrt_sg_max(t0, t1)));
    return *cn <= *cf;
}

/** sgrt_sg_slab for 16 lanes (planes common to all); returns the lanes with *cn <= *cf. */
SGRT_DEVICE int16 sgrt_sg_slab16(float16 o, float16 iv, float lo, float hi, float16 tn, float16 tf, float16 *cn,
                                 float16 *cf)
{
    float16 t0 = ((float16)lo - o) * iv, t1 = ((float16)hi - o) * iv;
    *cn = sgrt_sg_max16(tn, sgrt_sg_down16(sgrt_sg_min16(t0, t1)));
    *cf = sgrt_sg_min16(tf, sgrt_sg_up16(sgrt_sg_max16(t0, t1)));
    return *cn <= *cf;
}

/** Full ray-box test against the root box (planes header). */
SGRT_DEVICE int sgrt_sg_root(const sgrt_kray *r, __global const float *planes, float *tn, float *tf)
{
    float4 lo = vload4(0, planes), hi = vload4(1, planes);
    float a = r->tmin, b = r->tmax;
    float o[3] = {r->org.x, r->org.y, r->org.z};
    float iv[3] = {r->inv.x, r->inv.y, r->inv.z};
    float l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
    for (int k = 0; k < 3; ++k) {
        if (isinf(iv[k])) {
            if (o[k] < l[k] || o[k] > h[k])
                return 0;
        } else {
            sgrt_sg_slab(o[k], iv[k], l[k], h[k], a, b, &a, &b);
        }
    }
    *tn = a;
    *tf = b;
    return a <= b;
}

/** The root box test lane by lane as sgrt_sg_root; returns the lanes that
 *  enter it, the others get [+inf, -inf]. */
SGRT_DEVICE int16 sgrt_sg_root16(const sgrt_kpacket *p, __global const float *planes, float16 *tn, float16 *tf)
{
    float4 lo = vload4(0, planes), hi = vload4(1, planes);
    float16 a = p->tmin, b = p->tmax;
    int16 live = p->active;
    for (uint k = 0; k < 3u; ++k) {
        float16 o = sgrt_lanes16(p->ox, p->oy, p->oz, k);
        float16 iv = sgrt_lanes16(p->ix, p->iy, p->iz, k);
        float l = k == 0u ? lo.x : (k == 1u ? lo.y : lo.z), u = k == 0u ? hi.x : (k == 1u ? hi.y : hi.z);
        int16 par = isinf(iv);
        float16 ca, cb;
        sgrt_sg_slab16(o, iv, l, u, a, b, &ca, &cb);
        live &= ~par | ((o >= (float16)l) & (o <= (float16)u));
        a = select(ca, a, par);
        b = select(cb, b, par);
    }
    live &= a <= b;
    *tn = select((float16)INFINITY, a, live);
    *tf = select((float16)(-INFINITY), b, live);
    return live;
}

/** Test the primitives of leaf word pair `lf`; returns 1 when any-hit is done. */
SGRT_DEVICE int sgrt_sg_leaf(sgrt_kray *ray, __global const sgrt_triangle *tris, __global const uint *indices,
                             uint2 lf, sgrt_hit *hit, int *found, int anyhit SGRT_CTR_PARAM)
{
    uint cnt = sgrt_sg_count(lf.x), off = lf.y;
    SGRT_COUNT(tln, 1);
    for (uint j = 0; j < cnt; ++j) {
        uint id = SGRT_LEAF_PRIM(indices, off + j);
        float t, u, v;
        SGRT_COUNT(pit, 1);
        if (sgrt_intersect_id(ray, tris, id, &t, &u, &v SGRT_CTR_ARG)) {
            hit->t = t;
            hit->prim = id;
            hit->u = u;
            hit->v = v;
            *found = 1;
            if (anyhit)
                return 1;
            ray->tmax = t;
        }
    }
    return 0;
}

/** Test a leaf's primitives against all active lanes; returns 1 when an
 *  any-hit packet is done. */
SGRT_DEVICE int sgrt_sg_leaf16(sgrt_kpacket *p, __global const sgrt_triangle *tris, __global const uint *indices,
                               uint2 lf, sgrt_kpacket_hit *h, int anyhit SGRT_CTR_PARAM)
{
    uint cnt = sgrt_sg_count(lf.x), off = lf.y;
    SGRT_COUNT(tln, 1);
    for (uint j = 0; j < cnt; ++j) {
        uint id = SGRT_LEAF_PRIM(indices, off + j);
        SGRT_COUNT(pit, 1);
        int16 hit = sgrt_intersect16(p, tris + id, &h->t, &h->u, &h->v SGRT_CTR_ARG);
        h->prim = select(h->prim, (uint16)id, as_uint16(hit));
        if (anyhit)
            p->active &= ~hit;
        else
            p->tmax = select(p->tmax, h->t, hit);
    }
    return anyhit && !sgrt_any16(p->active);
}

/** Push a child to visit later (single ray). */
SGRT_DEVICE void sgrt_sg_push(sgrt_sg_entry *stack, int *sp, uint node, float tn, float tf SGRT_CTR_PARAM)
{
    stack[*sp].node = node;
    stack[*sp].tn = tn;
    stack[*sp].tf = tf;
    ++*sp;
    SGRT_COUNT(push, 1);
    SGRT_COUNT(stack_bytes, SGRT_SG_ENTRY_BYTES);
}

/** Push a child to visit later (packet). */
SGRT_DEVICE void sgrt_sg_push16(sgrt_sg_stack16 *s, int *sp, uint node, float16 tn, float16 tf SGRT_CTR_PARAM)
{
    s->node[*sp] = node;
    s->tn[*sp] = tn;
    s->tf[*sp] = tf;
    ++*sp;
    SGRT_COUNT(push, 1);
    SGRT_COUNT(stack_bytes, SGRT_SG_ENTRY16_BYTES);
}

/** Pop the next entry that can still hold a hit nearer than tmax (the
 *  early out); returns 0 when the stack is empty. */
SGRT_DEVICE int sgrt_sg_pop(const sgrt_sg_entry *stack, int *sp, float tmax, uint *node, float *tn,
                            float *tf SGRT_CTR_PARAM)
{
    /* tmax widened as the intervals are: the triangle test's t can lie a
     * few ulp below its hit's true distance (docs/decisions.md "Oracle
     * tolerance"); a hit still needs t < tmax */
    float tc = sgrt_sg_up(tmax);
    for (;;) {
        if (*sp == 0)
            return 0;
        --*sp;
        SGRT_COUNT(pop, 1);
        SGRT_COUNT(stack_bytes, SGRT_SG_ENTRY_BYTES);
        if (stack[*sp].tn <= tc)
            break;
    }
    *node = stack[*sp].node;
    *tn = stack[*sp].tn;
    *tf = sgrt_sg_min(stack[*sp].tf, tc);
    return 1;
}

/** Pop the next entry that some active lane can still hit before its tmax;
 *  *live gets those lanes. Returns 0 when the stack is empty. */
SGRT_DEVICE int sgrt_sg_pop16(const sgrt_sg_stack16 *s, int *sp, const sgrt_kpacket *p, uint *node, float16 *tn,
                              float16 *tf, int16 *live SGRT_CTR_PARAM)
{
    float16 tc = sgrt_sg_up16(p->tmax); /* as sgrt_sg_pop */
    for (;;) {
        if (*sp == 0)
            return 0;
        --*sp;
        SGRT_COUNT(pop, 1);
        SGRT_COUNT(stack_bytes, SGRT_SG_ENTRY16_BYTES);
        float16 cf = sgrt_sg_min16(s->tf[*sp], tc);
        int16 l = p->active & (s->tn[*sp] <= cf);
        if (sgrt_any16(l)) {
            *node = s->node[*sp];
            *tn = select((float16)INFINITY, s->tn[*sp], l);
            *tf = select((float16)(-INFINITY), cf, l);
            *live = l;
            return 1;
        }
    }
}

/** Variant hook (single ray): at inner node `nd` with interval [*tn, *tf],
 *  push the children to visit later far to near and return the nearest one
 *  with its interval in [*tn, *tf]; SGRT_SG_NONE when the ray enters none. */
SGRT_DEVICE uint sgrt_sg_inner_step(const sgrt_kray *ray, __global const uint2 *nodes, __global const float *planes,
                                    uint2 nd, float *tn, float *tf, sgrt_sg_entry *stack, int *sp SGRT_CTR_PARAM);

/** Variant hook (packet): as sgrt_sg_inner_step for the lanes in *live;
 *  *live becomes the lanes that enter the returned child. */
SGRT_DEVICE uint sgrt_sg_inner_step16(const sgrt_kpacket *p, __global const uint2 *nodes,
                                      __global const float *planes, uint2 nd, float16 *tn, float16 *tf, int16 *live,
                                      sgrt_sg_stack16 *s, int *sp SGRT_CTR_PARAM);

/** The single-ray traversal; any != 0: stop at the first hit. Returns 1 on a hit. */
SGRT_DEVICE int sgrt_sg_traverse(sgrt_kray *ray, __global const sgrt_triangle *tris, __global const uint2 *nodes,
                                 __global const uint *indices, __global const float *planes, sgrt_hit *hit,
                                 int anyhit SGRT_CTR_PARAM)
{
    sgrt_hit_miss(hit);
    float tn, tf;
    if (!sgrt_sg_root(ray, planes, &tn, &tf))
        return 0;
    sgrt_sg_entry stack[SGRT_STACK_SIZE];
    int sp = 0;
    uint node = 0;
    int found = 0;
    for (;;) {
        uint2 nd = nodes[node];
        int alive = 1;
        SGRT_COUNT(node_bytes, SGRT_SG_NODE_BYTES);
        while (!sgrt_sg_is_leaf(nd.x)) {
            SGRT_COUNT(tin, 1);
            node = sgrt_sg_inner_step(ray, nodes, planes, nd, &tn, &tf, stack, &sp SGRT_CTR_ARG);
            if (node == SGRT_SG_NONE) {
                alive = 0;
                break;
            }
            nd = nodes[node];
            SGRT_COUNT(node_bytes, SGRT_SG_NODE_BYTES);
        }
        if (alive && sgrt_sg_leaf(ray, tris, indices, nd, hit, &found, anyhit SGRT_CTR_ARG))
            return 1;
        if (!sgrt_sg_pop(stack, &sp, ray->tmax, &node, &tn, &tf SGRT_CTR_ARG))
            return found;
    }
}

/** Packet traversal (16 coherent rays in float16 lanes, one shared stack);
 *  any != 0: lanes stop at their first hit. */
SGRT_DEVICE void sgrt_sg_traverse16(sgrt_kpacket *p, __global const sgrt_triangle *tris, __global const uint2 *nodes,
                                    __global const uint *indices, __global const float *planes, sgrt_kpacket_hit *h,
                                    int anyhit SGRT_CTR_PARAM)
{
    sgrt_kpacket_hit_miss(h);
    float16 tn, tf;
    int16 live = sgrt_sg_root16(p, planes, &tn, &tf);
    if (!sgrt_any16(live))
        return;
    sgrt_sg_stack16 stack;
    int sp = 0;
    uint node = 0;
    for (;;) {
        uint2 nd = nodes[node];
        int alive = 1;
        SGRT_COUNT(node_bytes, SGRT_SG_NODE_BYTES);
        while (!sgrt_sg_is_leaf(nd.x)) {
            SGRT_COUNT(tin, 1);
            node = sgrt_sg_inner_step16(p, nodes, planes, nd, &tn, &tf, &live, &stack, &sp SGRT_CTR_ARG);
            if (node == SGRT_SG_NONE) {
                alive = 0;
                break;
            }
            nd = nodes[node];
            SGRT_COUNT(node_bytes, SGRT_SG_NODE_BYTES);
        }
        if (alive && sgrt_sg_leaf16(p, tris, indices, nd, h, anyhit SGRT_CTR_ARG))
            return;
        if (!sgrt_sg_pop16(&stack, &sp, p, &node, &tn, &tf, &live SGRT_CTR_ARG))
            return;
    }
}

/* ---- the contract of accel_brute.h, single-ray and packet kernels */
#define SGRT_ACCEL_HAS_PACKET 1

SGRT_ACCEL_ENTRY_POINTS(sgrt_sg_traverse, sgrt_sg_traverse16, SGRT_SG_TRAVERSE_ARGS)

#endif
