/* accel_lsg.h — Loose Splitted Grid traversal (issue 4; seed "Loose
 * Splitted Grid I/II", "Traversal algorithm I/II"; DESIGN.md §3, §4).
 * Fulfils the contract of accel_brute.h, single-ray and packet kernels.
 *
 * Buffers ("LSG layout" in sgrt/layout.h): nodes (uint2, SG words), primitive
 * indices (every triangle once), planes (root box header, then per node its
 * loose interval [lo, hi] along its parent's axis).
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
 * SGRT_LSG_EPS_T relative (a few ulp: (p - o) * (1/d) has three roundings).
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
 * the one descended into), so the same bound holds for it. */
#ifndef SGRT_K_ACCEL_LSG_H
#define SGRT_K_ACCEL_LSG_H

#define SGRT_ACCEL_KERNEL_PARAMS \
    , __global const uint2 *lsg_nodes, __global const uint *lsg_indices, __global const float *lsg_planes
#define SGRT_ACCEL_KERNEL_ARGS , lsg_nodes, lsg_indices, lsg_planes

#ifndef SGRT_STACK_SIZE
#error "SGRT_STACK_SIZE must be given by the host"
#endif

/** Relative widening of plane distances t (8 ulp), as SGRT_SG_EPS_T. */
#define SGRT_LSG_EPS_T 1e-6f
/** Children beyond the r cells: 1 when the node keeps big primitives (child
 *  r, a subtree over their extent); compiled out without INNER_PRIMS. */
#if SGRT_HAS_INNER_PRIMS
#define SGRT_LSG_EXTRA(w0) sgrt_lsg_has_inner(w0)
#else
#define SGRT_LSG_EXTRA(w0) 0u
#endif
/** No child found (node index). */
#define SGRT_LSG_NONE 0xFFFFFFFFu

/** One stack entry: node index and its ray interval. */
typedef struct sgrt_lsg_entry {
    uint node;
    float tn, tf;
} sgrt_lsg_entry;

inline float sgrt_lsg_min(float a, float b) { return a < b ? a : b; }
inline float sgrt_lsg_max(float a, float b) { return a > b ? a : b; }
/** t moved a few ulp towards -inf / +inf (infinities stay). */
inline float sgrt_lsg_down(float t) { return t * (t > 0.0f ? 1.0f - SGRT_LSG_EPS_T : 1.0f + SGRT_LSG_EPS_T); }
inline float sgrt_lsg_up(float t) { return t * (t > 0.0f ? 1.0f + SGRT_LSG_EPS_T : 1.0f - SGRT_LSG_EPS_T); }

/** Full ray-box test against the root box (planes header). */
inline int sgrt_lsg_root(const sgrt_kray *r, __global const float *planes, float *tn, float *tf)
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
            float t0 = (l[k] - o[k]) * iv[k], t1 = (h[k] - o[k]) * iv[k];
            a = sgrt_lsg_max(a, sgrt_lsg_down(sgrt_lsg_min(t0, t1)));
            b = sgrt_lsg_min(b, sgrt_lsg_up(sgrt_lsg_max(t0, t1)));
        }
    }
    *tn = a;
    *tf = b;
    return a <= b;
}

/** Test the primitives of leaf word pair `lf`; returns 1 when any-hit is done. */
inline int sgrt_lsg_leaf(sgrt_kray *ray, __global const sgrt_triangle *tris, __global const uint *indices, uint2 lf,
                         sgrt_hit *hit, int *found, int anyhit SGRT_CTR_PARAM)
{
    uint cnt = sgrt_sg_count(lf.x), off = lf.y;
    SGRT_COUNT(tln, 1);
    for (uint j = 0; j < cnt; ++j) {
        uint id = indices[off + j];
        float t, u, v;
        SGRT_COUNT(pit, 1);
        if (sgrt_intersect_id(ray, tris, id, &t, &u, &v)) {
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

/** The single-ray traversal; any != 0: stop at the first hit. Returns 1 on a hit. */
inline int sgrt_lsg_traverse(sgrt_kray *ray, __global const sgrt_triangle *tris, __global const uint2 *nodes,
                             __global const uint *indices, __global const float *planes, sgrt_hit *hit,
                             int anyhit SGRT_CTR_PARAM)
{
    hit->t = INFINITY;
    hit->prim = SGRT_NO_HIT;
    hit->u = hit->v = 0.0f;
    float tn, tf;
    if (!sgrt_lsg_root(ray, planes, &tn, &tf))
        return 0;
    sgrt_lsg_entry stack[SGRT_STACK_SIZE];
    int sp = 0;
    uint node = 0;
    int found = 0;
    for (;;) {
        uint2 nd = nodes[node];
        int alive = 1;
        SGRT_COUNT(node_bytes, 8);
        while ((nd.x & SGRT_SG_LEAF_FLAG) == 0u) {
            SGRT_COUNT(tin, 1);
            uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
            uint child0 = nd.y;
            uint nch = res + SGRT_LSG_EXTRA(nd.x);
            float o = sgrt_comp(ray->org, (int)axis), iv = sgrt_comp(ray->inv, (int)axis);
            int par = isinf(iv);
            int fwd = !(iv < 0.0f);
            uint near_node = SGRT_LSG_NONE;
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
                    cn = tn;
                    cf = tf;
                } else {
                    float t0 = (b.x - o) * iv, t1 = (b.y - o) * iv;
                    cn = sgrt_lsg_max(tn, sgrt_lsg_down(sgrt_lsg_min(t0, t1)));
                    cf = sgrt_lsg_min(tf, sgrt_lsg_up(sgrt_lsg_max(t0, t1)));
                    if (!(cn <= cf))
                        continue;
                }
                if (near_node != SGRT_LSG_NONE) {
                    stack[sp].node = near_node;
                    stack[sp].tn = near_tn;
                    stack[sp].tf = near_tf;
                    ++sp;
                    SGRT_COUNT(push, 1);
                    SGRT_COUNT(stack_bytes, 12);
                }
                near_node = c;
                near_tn = cn;
                near_tf = cf;
            }
            if (near_node == SGRT_LSG_NONE) {
                alive = 0;
                break;
            }
            node = near_node;
            tn = near_tn;
            tf = near_tf;
            nd = nodes[node];
            SGRT_COUNT(node_bytes, 8);
        }
        if (alive && sgrt_lsg_leaf(ray, tris, indices, nd, hit, &found, anyhit SGRT_CTR_ARG))
            return 1;
        /* pop the next child that can still hold a nearer hit */
        for (;;) {
            if (sp == 0)
                return found;
            --sp;
            SGRT_COUNT(pop, 1);
            SGRT_COUNT(stack_bytes, 12);
            if (stack[sp].tn <= ray->tmax)
                break;
        }
        node = stack[sp].node;
        tn = stack[sp].tn;
        tf = sgrt_lsg_min(stack[sp].tf, ray->tmax);
    }
}

inline void sgrt_accel_closest(sgrt_kray *ray, __global const sgrt_triangle *tris,
                               uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit SGRT_CTR_PARAM)
{
    sgrt_lsg_traverse(ray, tris, lsg_nodes, lsg_indices, lsg_planes, hit, 0 SGRT_CTR_ARG);
}

inline int sgrt_accel_any(sgrt_kray *ray, __global const sgrt_triangle *tris,
                          uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit SGRT_CTR_PARAM)
{
    return sgrt_lsg_traverse(ray, tris, lsg_nodes, lsg_indices, lsg_planes, hit, 1 SGRT_CTR_ARG);
}

/* ---- packet traversal (DESIGN.md §4): 16 coherent rays in float16 lanes,
 * one shared stack; a child is entered when any live lane crosses its loose
 * interval; per lane the same arithmetic as the single-ray functions. */
#define SGRT_ACCEL_HAS_PACKET 1

inline float16 sgrt_lsg_min16(float16 a, float16 b) { return select(b, a, a < b); }
inline float16 sgrt_lsg_max16(float16 a, float16 b) { return select(b, a, a > b); }
inline float16 sgrt_lsg_down16(float16 t)
{
    return t * select((float16)(1.0f + SGRT_LSG_EPS_T), (float16)(1.0f - SGRT_LSG_EPS_T), t > (float16)0.0f);
}
inline float16 sgrt_lsg_up16(float16 t)
{
    return t * select((float16)(1.0f - SGRT_LSG_EPS_T), (float16)(1.0f + SGRT_LSG_EPS_T), t > (float16)0.0f);
}

/** Test a leaf's primitives against all active lanes; returns 1 when an
 *  any-hit packet is done. */
inline int sgrt_lsg_leaf16(sgrt_kpacket *p, __global const sgrt_triangle *tris, __global const uint *indices,
                           uint2 lf, sgrt_kpacket_hit *h, int anyhit SGRT_CTR_PARAM)
{
    uint cnt = sgrt_sg_count(lf.x), off = lf.y;
    SGRT_COUNT(tln, 1);
    for (uint j = 0; j < cnt; ++j) {
        uint id = indices[off + j];
        sgrt_triangle tri = tris[id];
        SGRT_COUNT(pit, 1);
        int16 hit = sgrt_intersect16(p, tri.v0.xyz, tri.v1.xyz, tri.v2.xyz, &h->t, &h->u, &h->v);
        h->prim = select(h->prim, (uint16)id, as_uint16(hit));
        if (anyhit)
            p->active &= ~hit;
        else
            p->tmax = select(p->tmax, h->t, hit);
    }
    return anyhit && !any(p->active);
}

/** Packet traversal; any != 0: lanes stop at their first hit. */
inline void sgrt_lsg_traverse16(sgrt_kpacket *p, __global const sgrt_triangle *tris, __global const uint2 *nodes,
                                __global const uint *indices, __global const float *planes, sgrt_kpacket_hit *h,
                                int anyhit SGRT_CTR_PARAM)
{
    h->t = (float16)INFINITY;
    h->u = h->v = (float16)0.0f;
    h->prim = (uint16)SGRT_NO_HIT;
    const float16 inf = (float16)INFINITY, ninf = (float16)(-INFINITY);
    /* root box, lane by lane as sgrt_lsg_root */
    float4 lo = vload4(0, planes), hi = vload4(1, planes);
    float16 tn = p->tmin, tf = p->tmax;
    int16 live = p->active;
    for (int k = 0; k < 3; ++k) {
        float16 o = k == 0 ? p->ox : (k == 1 ? p->oy : p->oz);
        float16 iv = k == 0 ? p->ix : (k == 1 ? p->iy : p->iz);
        float l = k == 0 ? lo.x : (k == 1 ? lo.y : lo.z), u = k == 0 ? hi.x : (k == 1 ? hi.y : hi.z);
        int16 par = isinf(iv);
        float16 t0 = ((float16)l - o) * iv, t1 = ((float16)u - o) * iv;
        float16 a = sgrt_lsg_max16(tn, sgrt_lsg_down16(sgrt_lsg_min16(t0, t1)));
        float16 b = sgrt_lsg_min16(tf, sgrt_lsg_up16(sgrt_lsg_max16(t0, t1)));
        live &= ~par | ((o >= (float16)l) & (o <= (float16)u));
        tn = select(a, tn, par);
        tf = select(b, tf, par);
    }
    live &= tn <= tf;
    tn = select(inf, tn, live);
    tf = select(ninf, tf, live);
    if (!any(live))
        return;
    uint snode[SGRT_STACK_SIZE];
    float16 stn[SGRT_STACK_SIZE], stf[SGRT_STACK_SIZE];
    int sp = 0;
    uint node = 0;
    for (;;) {
        uint2 nd = nodes[node];
        int alive = 1;
        while ((nd.x & SGRT_SG_LEAF_FLAG) == 0u) {
            SGRT_COUNT(tin, 1);
            uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
            uint child0 = nd.y;
            uint nch = res + SGRT_LSG_EXTRA(nd.x);
            float16 o = axis == 0u ? p->ox : (axis == 1u ? p->oy : p->oz);
            float16 iv = axis == 0u ? p->ix : (axis == 1u ? p->iy : p->iz);
            int16 par = isinf(iv);
            /* front to back by the majority direction of the live crossing lanes */
            int16 cpos = select((int16)0, (int16)1, live & (iv > (float16)0.0f) & ~par);
            int16 cneg = select((int16)0, (int16)1, live & (iv < (float16)0.0f) & ~par);
            int8 s8 = cpos.lo + cpos.hi - cneg.lo - cneg.hi;
            int4 s4 = s8.lo + s8.hi;
            int2 s2 = s4.lo + s4.hi;
            int fwd = s2.x + s2.y >= 0;
            uint near_node = SGRT_LSG_NONE;
            float16 near_tn = inf, near_tf = ninf;
            for (uint i = 0; i < nch; ++i) {
                uint c = child0 + (i == res ? res : (fwd ? res - 1u - i : i));
                float2 b = vload2(0, planes + sgrt_lsg_plane_offset(c));
                float16 t0 = ((float16)b.x - o) * iv, t1 = ((float16)b.y - o) * iv;
                float16 cn = sgrt_lsg_max16(tn, sgrt_lsg_down16(sgrt_lsg_min16(t0, t1)));
                float16 cf = sgrt_lsg_min16(tf, sgrt_lsg_up16(sgrt_lsg_max16(t0, t1)));
                int16 inside = (o >= (float16)b.x) & (o <= (float16)b.y);
                cn = select(cn, tn, par);
                cf = select(cf, tf, par);
                int16 m = live & select(cn <= cf, inside, par);
                if (!any(m))
                    continue;
                if (near_node != SGRT_LSG_NONE) {
                    snode[sp] = near_node;
                    stn[sp] = near_tn;
                    stf[sp] = near_tf;
                    ++sp;
                    SGRT_COUNT(push, 1);
                }
                near_node = c;
                near_tn = select(inf, cn, m);
                near_tf = select(ninf, cf, m);
            }
            if (near_node == SGRT_LSG_NONE) {
                alive = 0;
                break;
            }
            live = near_tn <= near_tf;
            tn = near_tn;
            tf = near_tf;
            node = near_node;
            nd = nodes[node];
        }
        if (alive && sgrt_lsg_leaf16(p, tris, indices, nd, h, anyhit SGRT_CTR_ARG))
            return;
        for (;;) {
            if (sp == 0)
                return;
            --sp;
            SGRT_COUNT(pop, 1);
            float16 cf = sgrt_lsg_min16(stf[sp], p->tmax);
            live = p->active & (stn[sp] <= cf);
            if (any(live)) {
                node = snode[sp];
                tn = select(inf, stn[sp], live);
                tf = select(ninf, cf, live);
                break;
            }
        }
    }
}

inline void sgrt_accel_closest_packet(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                                      uint num_triangles SGRT_ACCEL_KERNEL_PARAMS,
                                      sgrt_kpacket_hit *h SGRT_CTR_PARAM)
{
    sgrt_lsg_traverse16(p, tris, lsg_nodes, lsg_indices, lsg_planes, h, 0 SGRT_CTR_ARG);
}

inline void sgrt_accel_any_packet(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                                  uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_kpacket_hit *h SGRT_CTR_PARAM)
{
    sgrt_lsg_traverse16(p, tris, lsg_nodes, lsg_indices, lsg_planes, h, 1 SGRT_CTR_ARG);
}

#endif
