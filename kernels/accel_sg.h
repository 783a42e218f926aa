/* accel_sg.h — Splitted Grid traversal (seed slides "Traversal
 * algorithm I/II"; docs/design.md §3, §4). Fulfils the contract of accel_brute.h.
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
 * Robustness (host/accel/sg_internal.h has the builder's half):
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
 * r - 1 pushed), so the same bound holds for it.
 *
 * The traversal loop, root box test, leaf tests and stack are those of
 * sg_common.h; this file adds the SG's inner step (its two hooks). Its
 * functions are SGRT_DEVICE_FORCEINLINE (sgrt/layout.h): as calls, PoCL passed
 * their outputs through memory; inlined, single-ray SG-SAH time fell by
 * 9 to 21 % on three scenes (docs/experiments.md, "SG-SAH against the BVH"). */
#ifndef SGRT_K_ACCEL_SG_H
#define SGRT_K_ACCEL_SG_H

#include "sg_common.h"

/** Widening of the cell range, relative to the coordinates' magnitude. */
#define SGRT_SG_EPS_X 1e-6f
/** Constant widening of the cell range, in cells. */
#define SGRT_SG_EPS_CELL 1e-4f

/** Cell of a coordinate in cell units, clamped to [0, res - 1] (NaN -> 0). */
SGRT_DEVICE_FORCEINLINE int sgrt_sg_cell(float u, uint res)
{
    float m = (float)(res - 1u);
    u = u > 0.0f ? u : 0.0f;
    u = u < m ? u : m;
    return (int)u;
}

/** Cell range of an inner node for one ray: clips [*tn, *tf] by the planes
 *  and returns 0 when the ray misses them; else *first (entry cell), *last
 *  (exit cell) and *step (+1 or -1, front to back). */
SGRT_DEVICE_FORCEINLINE int sgrt_sg_cells(float o, float d, float iv, float p0, float p1, uint res, float *tn,
                                          float *tf, int *first, int *last, int *step)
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
    float a, b;
    if (!sgrt_sg_slab(o, iv, p0, p1, *tn, *tf, &a, &b))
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
SGRT_DEVICE_FORCEINLINE int sgrt_sg_cell_interval(float o, float iv, float p0, float p1, float w, uint res, int c,
                                                  float tn, float tf, float *cn, float *cf)
{
    if (isinf(iv)) {
        *cn = tn;
        *cf = tf;
        return 1;
    }
    return sgrt_sg_slab(o, iv, sgrt_sg_boundary(p0, p1, w, c, res), sgrt_sg_boundary(p0, p1, w, c + 1, res), tn,
                        tf, cn, cf);
}

/** c (0 <= c < SGRT_SG_MAX_RES = 32) rebuilt bit by bit through branches:
 *  the value is c, but the next node's address then follows predicted
 *  branches instead of the cell arithmetic, so the CPU can load the next
 *  node before the arithmetic ends (features.h, SGRT_KEEP_BRANCH). */
#if SGRT_SG_MAX_RES > 32
#error "sgrt_sg_by_branches rebuilds five bits: a cell index below 32"
#endif
SGRT_DEVICE_FORCEINLINE uint sgrt_sg_by_branches(uint c)
{
    uint r = 0u;
    /* written out: clang compiled a loop over the bits without the
     * branches (checked in the disassembly) */
#define SGRT_SG_BIT(b)                                                                                             \
    if (c & (b)) {                                                                                                 \
        SGRT_KEEP_BRANCH();                                                                                        \
        r |= (b);                                                                                                  \
    }
    SGRT_SG_BIT(16u)
    SGRT_SG_BIT(8u)
    SGRT_SG_BIT(4u)
    SGRT_SG_BIT(2u)
    SGRT_SG_BIT(1u)
#undef SGRT_SG_BIT
    return r;
}

#ifndef SGRT_SG_BOUNDED /* accel_sgb.h reuses the helpers above with hooks of its own */
/** sg_common.h hook: the cells of inner node nd that the ray crosses, from
 *  its entry cell to its exit cell; the far non-empty ones are pushed (at
 *  most r - 1), the entry cell is returned. */
SGRT_DEVICE_FORCEINLINE uint sgrt_sg_inner_step(const sgrt_kray *ray, __global const uint2 *nodes,
                                                __global const float *planes, uint2 nd, float *tn, float *tf,
                                                sgrt_sg_entry *stack, int *sp SGRT_CTR_PARAM)
{
    uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
    float2 pl = vload2(0, planes + SGRT_SG_PLANE_HEADER + SGRT_SG_PLANE_STRIDE * sgrt_sg_plane(nd.x));
    SGRT_COUNT(node_bytes, 4 * SGRT_SG_PLANE_STRIDE); /* the node's two planes */
    float o = sgrt_comp(ray->org, (int)axis), d = sgrt_comp(ray->dir, (int)axis);
    float iv = sgrt_comp(ray->inv, (int)axis);
    int first, last, step;
    if (!sgrt_sg_cells(o, d, iv, pl.x, pl.y, res, tn, tf, &first, &last, &step))
        return SGRT_SG_NONE;
    float w = sgrt_sg_cell_width(pl.x, pl.y, res);
    uint child0 = nd.y;
    for (int c = last; c != first; c -= step) {
        float cn, cf;
        if (!sgrt_sg_cell_interval(o, iv, pl.x, pl.y, w, res, c, *tn, *tf, &cn, &cf))
            continue;
        uint2 cnd = nodes[child0 + (uint)c];
        SGRT_COUNT(node_bytes, SGRT_SG_NODE_BYTES);
        if (sgrt_sg_is_empty(cnd.x))
            continue;
        sgrt_sg_push(stack, sp, child0 + (uint)c, cn, cf SGRT_CTR_ARG);
    }
    float cn, cf;
    if (!sgrt_sg_cell_interval(o, iv, pl.x, pl.y, w, res, first, *tn, *tf, &cn, &cf))
        return SGRT_SG_NONE;
    *tn = cn;
    *tf = cf;
    return child0 + sgrt_sg_by_branches((uint)first);
}
#endif /* SGRT_SG_BOUNDED */

/* ---- packet inner step (docs/design.md §4): the union of the lanes' cell
 * ranges, per lane the same arithmetic as the single-ray functions above,
 * so the hits are the same. */

SGRT_DEVICE_FORCEINLINE int16 sgrt_sg_cell16(float16 u, uint res)
{
    float16 m = (float16)(float)(res - 1u);
    u = select((float16)0.0f, u, u > (float16)0.0f);
    u = select(m, u, u < m);
    return convert_int16_rtz(u);
}

/** The lanes' cell ranges of an inner node (planes p0, p1 along axis, res
 *  cells): per lane sgrt_sg_cells' arithmetic (a parallel lane keeps its
 *  interval and takes the cells around its origin coordinate); clips
 *  [*tn, *tf] of the crossing lanes. Returns 0 when no live lane enters
 *  the planes; else fills r with the lanes' coordinates and ranges, the
 *  valid lanes, and the union of their ranges front to back by the valid
 *  lanes' majority direction (cfirst .. clast by step). crossing as in
 *  sgrt_sg_inner_step16_at. */
typedef struct sgrt_sg_range16 {
    float16 o, iv;     /**< the lanes' origin and 1/d along the axis */
    int16 par, valid;  /**< parallel lanes; live lanes that enter the planes */
    int16 clo, chi;    /**< each lane's cell range */
    int cfirst, clast, step;
} sgrt_sg_range16;

SGRT_DEVICE_FORCEINLINE int sgrt_sg_cells16(const sgrt_kpacket *p, uint axis, uint res, float p0, float p1,
                                            float16 *tn, float16 *tf, int16 live, int crossing, sgrt_sg_range16 *r)
{
    float16 o = sgrt_lanes16(p->ox, p->oy, p->oz, axis);
    float16 d = sgrt_lanes16(p->dx, p->dy, p->dz, axis);
    float16 iv = sgrt_lanes16(p->ix, p->iy, p->iz, axis);
    float inv_w = (float)res / (p1 - p0);
    int16 par = crossing ? (int16)0 : isinf(iv);
    /* parallel lanes */
    int16 inside = (o >= (float16)p0) & (o <= (float16)p1);
    float16 up_ = (o - (float16)p0) * (float16)inv_w;
    float16 dup =
        (fabs(o) + (float16)fabs(p0)) * (float16)SGRT_SG_EPS_X * (float16)inv_w + (float16)SGRT_SG_EPS_CELL;
    /* crossing lanes */
    float16 a, b;
    sgrt_sg_slab16(o, iv, p0, p1, *tn, *tf, &a, &b);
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
    *tn = select(a, *tn, par);
    *tf = select(b, *tf, par);
    int16 clo = select(min(first, last), pfirst, par), chi = select(max(first, last), plast, par);
    if (!sgrt_any16(valid))
        return 0;
    int cmin = sgrt_hmin16(select((int16)1000, clo, valid));
    int cmax = sgrt_hmax16(select((int16)-1, chi, valid));
    /* front to back by the majority direction of the valid lanes */
    int step = sgrt_ascending16(valid & pos & ~par, valid & ~pos & ~par) ? 1 : -1;
    r->o = o;
    r->iv = iv;
    r->par = par;
    r->valid = valid;
    r->clo = clo;
    r->chi = chi;
    r->cfirst = step > 0 ? cmin : cmax;
    r->clast = step > 0 ? cmax : cmin;
    r->step = step;
    return 1;
}

/** The lanes of range r that enter cell c (of res cells of width w
 *  between the planes p0, p1) within [tn, tf], and their interval in
 *  [*cn, *cf] (a parallel lane keeps [tn, tf]): the per-cell cull of both
 *  packet steps, this one and the bounded grids' (accel_sgb.h). */
SGRT_DEVICE_FORCEINLINE int16 sgrt_sg_cell_lanes16(const sgrt_sg_range16 *r, float p0, float p1, float w, int c,
                                                   uint res, float16 tn, float16 tf, float16 *cn, float16 *cf)
{
    sgrt_sg_slab16(r->o, r->iv, sgrt_sg_boundary(p0, p1, w, c, res), sgrt_sg_boundary(p0, p1, w, c + 1, res), tn, tf,
                   cn, cf);
    *cn = select(*cn, tn, r->par);
    *cf = select(*cf, tf, r->par);
    return r->valid & ((int16)c >= r->clo) & ((int16)c <= r->chi) & (*cn <= *cf);
}

#ifndef SGRT_SG_BOUNDED

/** The packet step below; crossing != 0 (a constant at each call): no
 *  valid lane is parallel to the node's axis (p->crossing), so the
 *  parallel-lane case folds away. The same arithmetic either way. */
SGRT_DEVICE_FORCEINLINE uint sgrt_sg_inner_step16_at(const sgrt_kpacket *p, __global const uint2 *nodes,
                                                     __global const float *planes, uint2 nd, float16 *tn, float16 *tf,
                                                     int16 *live, sgrt_sg_stack16 *s, int *sp,
                                                     int crossing SGRT_CTR_PARAM)
{
    const float16 inf = (float16)INFINITY, ninf = (float16)(-INFINITY);
    uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
    float2 pl = vload2(0, planes + SGRT_SG_PLANE_HEADER + SGRT_SG_PLANE_STRIDE * sgrt_sg_plane(nd.x));
    SGRT_COUNT(node_bytes, 4 * SGRT_SG_PLANE_STRIDE); /* the node's two planes */
    float p0 = pl.x, p1 = pl.y;
    float w = sgrt_sg_cell_width(p0, p1, res);
    sgrt_sg_range16 r;
    if (!sgrt_sg_cells16(p, axis, res, p0, p1, tn, tf, *live, crossing, &r))
        return SGRT_SG_NONE;
    uint child0 = nd.y;
    float16 ftn = inf, ftf = ninf;
    for (int c = r.clast;; c -= r.step) {
        float16 cn, cf;
        int16 m = sgrt_sg_cell_lanes16(&r, p0, p1, w, c, res, *tn, *tf, &cn, &cf);
        cn = select(inf, cn, m);
        cf = select(ninf, cf, m);
        if (c == r.cfirst) {
            ftn = cn;
            ftf = cf;
            break;
        }
        if (sgrt_any16(m)) {
            uint2 cnd = nodes[child0 + (uint)c];
            SGRT_COUNT(node_bytes, SGRT_SG_NODE_BYTES);
            if (!sgrt_sg_is_empty(cnd.x))
                sgrt_sg_push16(s, sp, child0 + (uint)c, cn, cf SGRT_CTR_ARG);
        }
    }
    *live = ftn <= ftf;
    if (!sgrt_any16(*live))
        return SGRT_SG_NONE;
    *tn = ftn;
    *tf = ftf;
    return child0 + (uint)r.cfirst;
}

/** sg_common.h hook, packet: the union of the valid lanes' cell ranges,
 *  front to back by the lanes' majority direction; the far cells that any
 *  lane enters are pushed (at most r - 1), the first one is returned. */
SGRT_DEVICE_FORCEINLINE uint sgrt_sg_inner_step16(const sgrt_kpacket *p, __global const uint2 *nodes,
                                                  __global const float *planes, uint2 nd, float16 *tn, float16 *tf,
                                                  int16 *live, sgrt_sg_stack16 *s, int *sp SGRT_CTR_PARAM)
{
    if (p->crossing)
        return sgrt_sg_inner_step16_at(p, nodes, planes, nd, tn, tf, live, s, sp, 1 SGRT_CTR_ARG);
    return sgrt_sg_inner_step16_at(p, nodes, planes, nd, tn, tf, live, s, sp, 0 SGRT_CTR_ARG);
}
#endif /* SGRT_SG_BOUNDED */

#endif
