/* accel_sg.h — Splitted Grid traversal (issue 3; seed slides "Traversal
 * algorithm I/II"; DESIGN.md §3, §4). Fulfils the contract of accel_brute.h.
 *
 * Buffers ("SG layout" in sgrt/layout.h): nodes (uint2), primitive indices,
 * planes (root box header, then two floats per inner node).
 *
 * Per ray: a full ray-box test against the root box; below it each inner
 * node's bounding planes clip the interval [tn, tf]; the entry and exit
 * cells follow directly from the coordinates along the node's axis,
 * cell = floor(((o + d t) - p0) / width), clamped, and the cells are visited
 * front to back (the far ones pushed, the nearest descended into); a popped
 * cell whose tn lies beyond the closest hit so far is skipped (early out).
 *
 * Robustness (host/build/sg_internal.h has the builder's half):
 *  - an axis with a zero or -0.0 direction component (1/d = +-inf) is never
 *    multiplied: the ray is parallel to the node's planes, the interval stays
 *    as it is and the cell is that of the origin coordinate (no 0 * inf NaN);
 *  - plane and cell-boundary distances are widened by SGRT_SG_EPS_T relative
 *    (a few ulp: (p - o) * (1/d) has three roundings), and the cell range by
 *    SGRT_SG_EPS_X of the coordinates' magnitude, so rays along split planes
 *    or cell borders visit both neighbours; the builder puts a primitive into
 *    every cell within its own pad, so a hit point is always in a visited cell.
 *
 * Stack bound (why it cannot overflow): an inner node pushes at most r - 1
 * entries (every cell of its range but the one descended into). Entries are
 * popped LIFO, so while a node N is processed the stack holds only unvisited
 * siblings of N and of N's ancestors: at most sum (r_A - 1) over the inner
 * nodes A on N's root path, N included once it pushes. The builder computes
 * the maximum of that sum over all inner nodes of the tree it built
 * (sg.c: stats.max_stack) and passes it as SGRT_STACK_SIZE, so
 * sp <= SGRT_STACK_SIZE always holds. The packet traversal uses one shared
 * stack with the same push rule (union of the lanes' cell ranges, at most
 * r - 1 pushed), so the same bound holds for it. */
#ifndef SGRT_K_ACCEL_SG_H
#define SGRT_K_ACCEL_SG_H

#define SGRT_ACCEL_KERNEL_PARAMS \
    , __global const uint2 *sg_nodes, __global const uint *sg_indices, __global const float *sg_planes
#define SGRT_ACCEL_KERNEL_ARGS , sg_nodes, sg_indices, sg_planes

#ifndef SGRT_STACK_SIZE
#error "SGRT_STACK_SIZE must be given by the host"
#endif

/** Relative widening of plane distances t (8 ulp). */
#define SGRT_SG_EPS_T 1e-6f
/** Widening of the cell range, relative to the coordinates' magnitude. */
#define SGRT_SG_EPS_X 1e-6f
/** Constant widening of the cell range, in cells. */
#define SGRT_SG_EPS_CELL 1e-4f

/** One stack entry: node index and its ray interval. */
typedef struct sgrt_sg_entry {
    uint node;
    float tn, tf;
} sgrt_sg_entry;

inline float sgrt_sg_min(float a, float b) { return a < b ? a : b; }
inline float sgrt_sg_max(float a, float b) { return a > b ? a : b; }
/** t moved a few ulp towards -inf / +inf (infinities stay). */
inline float sgrt_sg_down(float t) { return t * (t > 0.0f ? 1.0f - SGRT_SG_EPS_T : 1.0f + SGRT_SG_EPS_T); }
inline float sgrt_sg_up(float t) { return t * (t > 0.0f ? 1.0f + SGRT_SG_EPS_T : 1.0f - SGRT_SG_EPS_T); }

/** Cell of a coordinate in cell units, clamped to [0, res - 1] (NaN -> 0). */
inline int sgrt_sg_cell(float u, uint res)
{
    float m = (float)(res - 1u);
    u = u > 0.0f ? u : 0.0f;
    u = u < m ? u : m;
    return (int)u;
}

/** Boundary i of the res cells between p0 and p1 (same expression as the
 *  host's sg_boundary). */
inline float sgrt_sg_boundary(float p0, float p1, float w, int i, uint res)
{
    return i == 0 ? p0 : ((uint)i >= res ? p1 : p0 + (float)i * w);
}

/** Full ray-box test against the root box (planes header). */
inline int sgrt_sg_root(const sgrt_kray *r, __global const float *planes, float *tn, float *tf)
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
            a = sgrt_sg_max(a, sgrt_sg_down(sgrt_sg_min(t0, t1)));
            b = sgrt_sg_min(b, sgrt_sg_up(sgrt_sg_max(t0, t1)));
        }
    }
    *tn = a;
    *tf = b;
    return a <= b;
}

/** Cell range of an inner node for one ray: clips [*tn, *tf] by the planes
 *  and returns 0 when the ray misses them; else *first (entry cell), *last
 *  (exit cell) and *step (+1 or -1, front to back). Shared with the loose
 *  variant, which passes planes widened by its loose planes. */
inline int sgrt_sg_cells(float o, float d, float iv, float p0, float p1, uint res, float *tn, float *tf,
                         int *first, int *last, int *step)
{
    float inv_w = (float)res / (p1 - p0);
    if (isinf(iv)) {
        /* parallel to the planes: the interval is unchanged */
        if (o < p0 || o > p1)
            return 0;
        float u = (o - p0) * inv_w;
        float du = (fabs(o) + fabs(p0)) * SGRT_SG_EPS_X * inv_w + SGRT_SG_EPS_CELL;
        *first = sgrt_sg_cell(u - du, res);
        *last = sgrt_sg_cell(u + du, res);
        *step = 1;
        return 1;
    }
    float t0 = (p0 - o) * iv, t1 = (p1 - o) * iv;
    float a = sgrt_sg_max(*tn, sgrt_sg_down(sgrt_sg_min(t0, t1)));
    float b = sgrt_sg_min(*tf, sgrt_sg_up(sgrt_sg_max(t0, t1)));
    if (!(a <= b))
        return 0;
    *tn = a;
    *tf = b;
    float xa = o + d * a, xb = o + d * b;
    float du = (fabs(o) + fabs(d) * sgrt_sg_max(fabs(a), fabs(b)) + fabs(p0)) * SGRT_SG_EPS_X * inv_w +
               SGRT_SG_EPS_CELL;
    float ua = (xa - p0) * inv_w, ub = (xb - p0) * inv_w;
    if (d > 0.0f) {
        *first = sgrt_sg_cell(ua - du, res);
        *last = sgrt_sg_cell(ub + du, res);
        *step = 1;
    } else {
        *first = sgrt_sg_cell(ua + du, res);
        *last = sgrt_sg_cell(ub - du, res);
        *step = -1;
    }
    return 1;
}

/** Interval of cell c of a node whose clipped interval is [tn, tf]. */
inline int sgrt_sg_cell_interval(float o, float iv, float p0, float p1, float w, uint res, int c, float tn,
                                 float tf, float *cn, float *cf)
{
    if (isinf(iv)) {
        *cn = tn;
        *cf = tf;
        return 1;
    }
    float ta = (sgrt_sg_boundary(p0, p1, w, c, res) - o) * iv;
    float tb = (sgrt_sg_boundary(p0, p1, w, c + 1, res) - o) * iv;
    *cn = sgrt_sg_max(tn, sgrt_sg_down(sgrt_sg_min(ta, tb)));
    *cf = sgrt_sg_min(tf, sgrt_sg_up(sgrt_sg_max(ta, tb)));
    return *cn <= *cf;
}

/** The single-ray traversal; any != 0: stop at the first hit. Returns 1 on a hit. */
inline int sgrt_sg_traverse(sgrt_kray *ray, __global const sgrt_triangle *tris, __global const uint2 *nodes,
                            __global const uint *indices, __global const float *planes, sgrt_hit *hit,
                            int anyhit SGRT_CTR_PARAM)
{
    hit->t = INFINITY;
    hit->prim = SGRT_NO_HIT;
    hit->u = hit->v = 0.0f;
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
        SGRT_COUNT(node_bytes, 8);
        while (alive && (nd.x & SGRT_SG_LEAF_FLAG) == 0u) {
            SGRT_COUNT(tin, 1);
            uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
            float2 pl = vload2(0, planes + SGRT_SG_PLANE_HEADER + SGRT_SG_PLANE_STRIDE * sgrt_sg_plane(nd.x));
            SGRT_COUNT(node_bytes, 8);
            float o = sgrt_comp(ray->org, (int)axis), d = sgrt_comp(ray->dir, (int)axis);
            float iv = sgrt_comp(ray->inv, (int)axis);
            int first, last, step;
            if (!sgrt_sg_cells(o, d, iv, pl.x, pl.y, res, &tn, &tf, &first, &last, &step)) {
                alive = 0;
                break;
            }
            float w = (pl.y - pl.x) / (float)res;
            uint child0 = nd.y;
            for (int c = last; c != first; c -= step) {
                float cn, cf;
                if (!sgrt_sg_cell_interval(o, iv, pl.x, pl.y, w, res, c, tn, tf, &cn, &cf))
                    continue;
                uint2 cnd = nodes[child0 + (uint)c];
                SGRT_COUNT(node_bytes, 8);
                if (cnd.x == SGRT_SG_LEAF_FLAG) /* empty cell */
                    continue;
                stack[sp].node = child0 + (uint)c;
                stack[sp].tn = cn;
                stack[sp].tf = cf;
                ++sp;
                SGRT_COUNT(push, 1);
                SGRT_COUNT(stack_bytes, 12);
            }
            float cn, cf;
            if (!sgrt_sg_cell_interval(o, iv, pl.x, pl.y, w, res, first, tn, tf, &cn, &cf)) {
                alive = 0;
                break;
            }
            tn = cn;
            tf = cf;
            node = child0 + (uint)first;
            nd = nodes[node];
            SGRT_COUNT(node_bytes, 8);
        }
        if (alive) {
            uint cnt = sgrt_sg_count(nd.x), off = nd.y;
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
                    found = 1;
                    if (anyhit)
                        return 1;
                    ray->tmax = t;
                }
            }
        }
        /* pop the next cell that can still hold a nearer hit */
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
        tf = sgrt_sg_min(stack[sp].tf, ray->tmax);
    }
}

inline void sgrt_accel_closest(sgrt_kray *ray, __global const sgrt_triangle *tris,
                               uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit SGRT_CTR_PARAM)
{
    sgrt_sg_traverse(ray, tris, sg_nodes, sg_indices, sg_planes, hit, 0 SGRT_CTR_ARG);
}

inline int sgrt_accel_any(sgrt_kray *ray, __global const sgrt_triangle *tris,
                          uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit SGRT_CTR_PARAM)
{
    return sgrt_sg_traverse(ray, tris, sg_nodes, sg_indices, sg_planes, hit, 1 SGRT_CTR_ARG);
}

/* ---- packet traversal (DESIGN.md §4): 16 coherent rays in float16 lanes,
 * one shared stack, the union of the lanes' cell ranges; per lane the same
 * arithmetic as the single-ray functions above, so the hits are the same. */
#define SGRT_ACCEL_HAS_PACKET 1

inline int sgrt_sg_hmin16(int16 v)
{
    int8 a = min(v.lo, v.hi);
    int4 b = min(a.lo, a.hi);
    int2 c = min(b.lo, b.hi);
    return min(c.x, c.y);
}
inline int sgrt_sg_hmax16(int16 v)
{
    int8 a = max(v.lo, v.hi);
    int4 b = max(a.lo, a.hi);
    int2 c = max(b.lo, b.hi);
    return max(c.x, c.y);
}
inline float16 sgrt_sg_min16(float16 a, float16 b) { return select(b, a, a < b); }
inline float16 sgrt_sg_max16(float16 a, float16 b) { return select(b, a, a > b); }
inline float16 sgrt_sg_down16(float16 t)
{
    return t * select((float16)(1.0f + SGRT_SG_EPS_T), (float16)(1.0f - SGRT_SG_EPS_T), t > (float16)0.0f);
}
inline float16 sgrt_sg_up16(float16 t)
{
    return t * select((float16)(1.0f - SGRT_SG_EPS_T), (float16)(1.0f + SGRT_SG_EPS_T), t > (float16)0.0f);
}
inline int16 sgrt_sg_cell16(float16 u, uint res)
{
    float16 m = (float16)(float)(res - 1u);
    u = select((float16)0.0f, u, u > (float16)0.0f);
    u = select(m, u, u < m);
    return convert_int16_rtz(u);
}

/** Packet traversal; any != 0: lanes stop at their first hit. */
inline void sgrt_sg_traverse16(sgrt_kpacket *p, __global const sgrt_triangle *tris, __global const uint2 *nodes,
                               __global const uint *indices, __global const float *planes, sgrt_kpacket_hit *h,
                               int anyhit SGRT_CTR_PARAM)
{
    h->t = (float16)INFINITY;
    h->u = h->v = (float16)0.0f;
    h->prim = (uint16)SGRT_NO_HIT;
    const float16 inf = (float16)INFINITY, ninf = (float16)(-INFINITY);
    /* root box, lane by lane as sgrt_sg_root */
    float4 lo = vload4(0, planes), hi = vload4(1, planes);
    float16 tn = p->tmin, tf = p->tmax;
    int16 live = p->active;
    for (int k = 0; k < 3; ++k) {
        float16 o = k == 0 ? p->ox : (k == 1 ? p->oy : p->oz);
        float16 iv = k == 0 ? p->ix : (k == 1 ? p->iy : p->iz);
        float l = k == 0 ? lo.x : (k == 1 ? lo.y : lo.z), u = k == 0 ? hi.x : (k == 1 ? hi.y : hi.z);
        int16 par = isinf(iv);
        float16 t0 = ((float16)l - o) * iv, t1 = ((float16)u - o) * iv;
        float16 a = sgrt_sg_max16(tn, sgrt_sg_down16(sgrt_sg_min16(t0, t1)));
        float16 b = sgrt_sg_min16(tf, sgrt_sg_up16(sgrt_sg_max16(t0, t1)));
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
        while (alive && (nd.x & SGRT_SG_LEAF_FLAG) == 0u) {
            SGRT_COUNT(tin, 1);
            uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
            float2 pl = vload2(0, planes + SGRT_SG_PLANE_HEADER + SGRT_SG_PLANE_STRIDE * sgrt_sg_plane(nd.x));
            float p0 = pl.x, p1 = pl.y;
            float16 o = axis == 0u ? p->ox : (axis == 1u ? p->oy : p->oz);
            float16 d = axis == 0u ? p->dx : (axis == 1u ? p->dy : p->dz);
            float16 iv = axis == 0u ? p->ix : (axis == 1u ? p->iy : p->iz);
            float inv_w = (float)res / (p1 - p0);
            float w = (p1 - p0) / (float)res;
            int16 par = isinf(iv);
            /* parallel lanes */
            int16 inside = (o >= (float16)p0) & (o <= (float16)p1);
            float16 up_ = (o - (float16)p0) * (float16)inv_w;
            float16 dup = (fabs(o) + (float16)fabs(p0)) * (float16)SGRT_SG_EPS_X * (float16)inv_w +
                          (float16)SGRT_SG_EPS_CELL;
            /* crossing lanes */
            float16 t0 = ((float16)p0 - o) * iv, t1 = ((float16)p1 - o) * iv;
            float16 a = sgrt_sg_max16(tn, sgrt_sg_down16(sgrt_sg_min16(t0, t1)));
            float16 b = sgrt_sg_min16(tf, sgrt_sg_up16(sgrt_sg_max16(t0, t1)));
            float16 xa = o + d * a, xb = o + d * b;
            float16 du = (fabs(o) + fabs(d) * sgrt_sg_max16(fabs(a), fabs(b)) + (float16)fabs(p0)) *
                             (float16)SGRT_SG_EPS_X * (float16)inv_w +
                         (float16)SGRT_SG_EPS_CELL;
            float16 ua = (xa - (float16)p0) * (float16)inv_w, ub = (xb - (float16)p0) * (float16)inv_w;
            int16 pos = d > (float16)0.0f;
            int16 first = select(sgrt_sg_cell16(ua + du, res), sgrt_sg_cell16(ua - du, res), pos);
            int16 last = select(sgrt_sg_cell16(ub - du, res), sgrt_sg_cell16(ub + du, res), pos);
            int16 pfirst = sgrt_sg_cell16(up_ - dup, res), plast = sgrt_sg_cell16(up_ + dup, res);
            int16 valid = live & select(a <= b, inside, par);
            tn = select(a, tn, par);
            tf = select(b, tf, par);
            int16 clo = select(min(first, last), pfirst, par), chi = select(max(first, last), plast, par);
            if (!any(valid)) {
                alive = 0;
                break;
            }
            int cmin = sgrt_sg_hmin16(select((int16)1000, clo, valid));
            int cmax = sgrt_sg_hmax16(select((int16)-1, chi, valid));
            /* front to back by the majority direction of the valid lanes */
            int16 cpos = select((int16)0, (int16)1, valid & pos & ~par);
            int16 cneg = select((int16)0, (int16)1, valid & ~pos & ~par);
            int8 s8 = cpos.lo + cpos.hi - cneg.lo - cneg.hi;
            int4 s4 = s8.lo + s8.hi;
            int2 s2 = s4.lo + s4.hi;
            int step = s2.x + s2.y >= 0 ? 1 : -1;
            int cfirst = step > 0 ? cmin : cmax, clast = step > 0 ? cmax : cmin;
            uint child0 = nd.y;
            float16 ftn = inf, ftf = ninf;
            for (int c = clast;; c -= step) {
                float ba = sgrt_sg_boundary(p0, p1, w, c, res), bb = sgrt_sg_boundary(p0, p1, w, c + 1, res);
                float16 ta = ((float16)ba - o) * iv, tb = ((float16)bb - o) * iv;
                float16 cn = sgrt_sg_max16(tn, sgrt_sg_down16(sgrt_sg_min16(ta, tb)));
                float16 cf = sgrt_sg_min16(tf, sgrt_sg_up16(sgrt_sg_max16(ta, tb)));
                cn = select(cn, tn, par);
                cf = select(cf, tf, par);
                int16 m = valid & ((int16)c >= clo) & ((int16)c <= chi) & (cn <= cf);
                cn = select(inf, cn, m);
                cf = select(ninf, cf, m);
                if (c == cfirst) {
                    ftn = cn;
                    ftf = cf;
                    break;
                }
                if (any(m)) {
                    uint2 cnd = nodes[child0 + (uint)c];
                    if (cnd.x != SGRT_SG_LEAF_FLAG) {
                        snode[sp] = child0 + (uint)c;
                        stn[sp] = cn;
                        stf[sp] = cf;
                        ++sp;
                        SGRT_COUNT(push, 1);
                    }
                }
            }
            live = ftn <= ftf;
            if (!any(live)) {
                alive = 0;
                break;
            }
            tn = ftn;
            tf = ftf;
            node = child0 + (uint)cfirst;
            nd = nodes[node];
        }
        if (alive) {
            uint cnt = sgrt_sg_count(nd.x), off = nd.y;
            SGRT_COUNT(tln, 1);
            for (uint j = 0; j < cnt; ++j) {
                uint id = indices[off + j];
                sgrt_triangle tri = tris[id];
                SGRT_COUNT(pit, 1);
                int16 hit = sgrt_intersect16(p, tri.v0.xyz, tri.v1.xyz, tri.v2.xyz, &h->t, &h->u, &h->v);
                h->prim = select(h->prim, (uint16)id, as_uint16(hit));
                if (anyhit) {
                    p->active &= ~hit;
                } else {
                    p->tmax = select(p->tmax, h->t, hit);
                }
            }
            if (anyhit && !any(p->active))
                return;
        }
        for (;;) {
            if (sp == 0)
                return;
            --sp;
            SGRT_COUNT(pop, 1);
            float16 cf = sgrt_sg_min16(stf[sp], p->tmax);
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
    sgrt_sg_traverse16(p, tris, sg_nodes, sg_indices, sg_planes, h, 0 SGRT_CTR_ARG);
}

inline void sgrt_accel_any_packet(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                                  uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_kpacket_hit *h SGRT_CTR_PARAM)
{
    sgrt_sg_traverse16(p, tris, sg_nodes, sg_indices, sg_planes, h, 1 SGRT_CTR_ARG);
}

#endif
