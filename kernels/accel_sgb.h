/* accel_sgb.h — SG-B traversal: the SG-SAH with every cell bounded on all
 * three axes ("SG-B layout" in sgrt/layout.h; docs/design.md §3). Fulfils
 * the contract of accel_brute.h, single-ray and packet kernels.
 *
 * Buffers: the SG's (nodes, indices, planes); the planes array holds one
 * record per inner node: the SG's two planes, a mask of the non-empty
 * children, a quantisation frame and a 6-byte box per non-empty child.
 *
 * Per inner node, as the SG (accel_sg.h): the two planes clip [tn, tf] and
 * the entry and exit cells follow from the study's formula,
 * cell = floor(((o + d t) - p0) / width), clamped and widened; then each
 * cell of that range is visited far to near: an empty one (its mask bit
 * clear) costs nothing, not even its node's load; a non-empty one gets its
 * slab interval and then its decoded box clips it (the SG family's widened
 * slab, sg_common.h; a ray parallel to an axis is tested by its origin).
 * The nearest cell the ray still enters is descended into, the others are
 * pushed, so a popped cell's tn is that of its box, not of its slab, and
 * the early out of the pop skips it sooner.
 *
 * No false cull: the decoded box of a child holds every reference box
 * below it (the outward rounding is proved in host/accel/sg_bounds.c), a
 * reference box holds its triangle's part inside the cell's padded slab
 * (host/accel/sg_internal.h), and the slab test only widens; so a hit
 * point that the SG's traversal reaches in a cell lies in the cell's box
 * and its t in the clipped interval.
 *
 * Stack bound: a node pushes at most (cells in its range) - 1 <= r - 1
 * entries, the SG's rule, so the builder's bound (sg.c, stats.max_stack,
 * passed as SGRT_STACK_SIZE) holds for both kernels. */
#ifndef SGRT_K_ACCEL_SGB_H
#define SGRT_K_ACCEL_SGB_H

#define SGRT_SG_BOUNDED 1
#include "accel_sg.h"

/** Bytes of a record's head and of one box, for the node-byte counter. */
#define SGRT_SGB_HEAD_BYTES 32
#define SGRT_SGB_BOX_BYTES 6

/** The frame of a node's boxes: origin and the three scales, decoded once
 *  per node. */
typedef struct sgrt_sgb_frame {
    float ox, oy, oz, sx, sy, sz;
} sgrt_sgb_frame;

SGRT_DEVICE_FORCEINLINE sgrt_sgb_frame sgrt_sgb_frame_load(float4 fr, uint exps)
{
    sgrt_sgb_frame f = {fr.x, fr.y, fr.z, sgrt_qbox_scale(exps, 0u), sgrt_qbox_scale(exps, 1u),
                        sgrt_qbox_scale(exps, 2u)};
    return f;
}

/** Inner node nd's record head decoded (layout.h sgrt_sgb_head): its two planes, the mask of its
 *  non-empty children, the frame of their boxes, and where the boxes
 *  start. */
typedef struct sgrt_sgb_node {
    float p0, p1;
    uint mask;
    sgrt_sgb_frame frame;
    __global const uchar *boxes;
} sgrt_sgb_node;

SGRT_DEVICE_FORCEINLINE sgrt_sgb_node sgrt_sgb_node_load(__global const float *planes, uint2 nd)
{
    __global const float *rec = planes + sgrt_sgb_record_offset(sgrt_sg_plane(nd.x));
    float4 h0 = vload4(0, rec), fr = vload4(1, rec);
    sgrt_sgb_node h = {h0.x, h0.y, as_uint(h0.z), sgrt_sgb_frame_load(fr, as_uint(h0.w)),
                       (__global const uchar *)(rec + 4 * SGRT_SGB_HEAD_UNITS)};
    return h;
}

/** One axis of a box test: bounds ql, qh in the frame (origin fo, scale
 *  s) clip [*cn, *cf]; a ray parallel to the axis (iv = +-inf) is tested
 *  by its origin. Returns 0 when the ray misses the slab. */
SGRT_DEVICE_FORCEINLINE int sgrt_sgb_axis(float o, float iv, float fo, float s, uint ql, uint qh, float *cn,
                                          float *cf)
{
    float lo = sgrt_qbox_bound(fo, ql, s), hi = sgrt_qbox_bound(fo, qh, s);
    if (isinf(iv))
        return o >= lo && o <= hi;
    return sgrt_sg_slab(o, iv, lo, hi, *cn, *cf, cn, cf);
}

/** The box of a child (its 6 bytes at q, in frame f) clips [*cn, *cf];
 *  returns 0 when the ray misses it. Axes x, y, z in turn, each written
 *  out (a loop over the axes kept its operands in stack arrays). */
SGRT_DEVICE_FORCEINLINE int sgrt_sgb_box(const sgrt_kray *ray, __global const uchar *q, const sgrt_sgb_frame *f,
                                         float *cn, float *cf)
{
    return sgrt_sgb_axis(ray->org.x, ray->inv.x, f->ox, f->sx, q[0], q[3], cn, cf) &&
           sgrt_sgb_axis(ray->org.y, ray->inv.y, f->oy, f->sy, q[1], q[4], cn, cf) &&
           sgrt_sgb_axis(ray->org.z, ray->inv.z, f->oz, f->sz, q[2], q[5], cn, cf);
}

/** sg_common.h hook: the cells from the entry to the exit cell, each
 *  non-empty one culled by its box; all survivors but the nearest pushed
 *  (at most r - 1), the nearest returned. */
SGRT_DEVICE_FORCEINLINE uint sgrt_sg_inner_step(const sgrt_kray *ray, __global const uint2 *nodes,
                                                __global const float *planes, uint2 nd, float *tn, float *tf,
                                                sgrt_sg_entry *stack, int *sp SGRT_CTR_PARAM)
{
    (void)nodes;
    uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
    sgrt_sgb_node hd = sgrt_sgb_node_load(planes, nd);
    SGRT_COUNT(node_bytes, SGRT_SGB_HEAD_BYTES);
    float o = sgrt_comp(ray->org, (int)axis), d = sgrt_comp(ray->dir, (int)axis);
    float iv = sgrt_comp(ray->inv, (int)axis);
    int first, last, step;
    if (!sgrt_sg_cells(o, d, iv, hd.p0, hd.p1, res, tn, tf, &first, &last, &step))
        return SGRT_SG_NONE;
    float w = sgrt_sg_cell_width(hd.p0, hd.p1, res);
    uint child0 = nd.y;
    uint near_node = SGRT_SG_NONE;
    float near_tn = 0.0f, near_tf = 0.0f;
    for (int c = last;; c -= step) {
        float cn, cf;
        if (((hd.mask >> (uint)c) & 1u) &&
            sgrt_sg_cell_interval(o, iv, hd.p0, hd.p1, w, res, c, *tn, *tf, &cn, &cf)) {
            uint b = popcount(hd.mask & ((1u << (uint)c) - 1u));
            SGRT_COUNT(node_bytes, SGRT_SGB_BOX_BYTES);
            if (sgrt_sgb_box(ray, hd.boxes + SGRT_QBOX_BYTES * b, &hd.frame, &cn, &cf)) {
                if (near_node != SGRT_SG_NONE)
                    sgrt_sg_push(stack, sp, near_node, near_tn, near_tf SGRT_CTR_ARG);
                near_node = child0 + (uint)c;
                near_tn = cn;
                near_tf = cf;
            }
        }
        if (c == first)
            break;
    }
    if (near_node != SGRT_SG_NONE) {
        *tn = near_tn;
        *tf = near_tf;
    }
    return near_node;
}

/** One axis of sgrt_sgb_box16 (sgrt_sgb_axis lane by lane): returns the
 *  lanes of m that enter the slab. */
SGRT_DEVICE_FORCEINLINE int16 sgrt_sgb_axis16(float16 o, float16 iv, float fo, float s, uint ql, uint qh, int16 m,
                                              float16 *cn, float16 *cf, int crossing)
{
    float lo = sgrt_qbox_bound(fo, ql, s), hi = sgrt_qbox_bound(fo, qh, s);
    float16 a, b;
    int16 in = sgrt_sg_slab16(o, iv, lo, hi, *cn, *cf, &a, &b);
    if (crossing) {
        *cn = a;
        *cf = b;
        return m & in;
    }
    int16 par = isinf(iv);
    *cn = select(a, *cn, par);
    *cf = select(b, *cf, par);
    return m & select(in, (o >= (float16)lo) & (o <= (float16)hi), par);
}

/** The box test of sgrt_sgb_box lane by lane for the lanes in m; returns
 *  the lanes that enter the box. crossing: no valid lane is parallel to an
 *  axis (a constant at each call). */
SGRT_DEVICE_FORCEINLINE int16 sgrt_sgb_box16(const sgrt_kpacket *p, __global const uchar *q, const sgrt_sgb_frame *f,
                                             int16 m, float16 *cn, float16 *cf, int crossing)
{
    m = sgrt_sgb_axis16(p->ox, p->ix, f->ox, f->sx, q[0], q[3], m, cn, cf, crossing);
    m = sgrt_sgb_axis16(p->oy, p->iy, f->oy, f->sy, q[1], q[4], m, cn, cf, crossing);
    return sgrt_sgb_axis16(p->oz, p->iz, f->oz, f->sz, q[2], q[5], m, cn, cf, crossing);
}

/** The packet step below; crossing as in accel_sg.h. */
SGRT_DEVICE_FORCEINLINE uint sgrt_sgb_inner_step16_at(const sgrt_kpacket *p, __global const float *planes, uint2 nd,
                                                      float16 *tn, float16 *tf, int16 *live, sgrt_sg_stack16 *s,
                                                      int *sp, int crossing SGRT_CTR_PARAM)
{
    const float16 inf = (float16)INFINITY, ninf = (float16)(-INFINITY);
    uint axis = sgrt_sg_axis(nd.x), res = sgrt_sg_res(nd.x);
    sgrt_sgb_node hd = sgrt_sgb_node_load(planes, nd);
    SGRT_COUNT(node_bytes, SGRT_SGB_HEAD_BYTES);
    float w = sgrt_sg_cell_width(hd.p0, hd.p1, res);
    /* the cell ranges: accel_sg.h's packet step, lane by lane */
    sgrt_sg_range16 r;
    if (!sgrt_sg_cells16(p, axis, res, hd.p0, hd.p1, tn, tf, *live, crossing, &r))
        return SGRT_SG_NONE;
    uint child0 = nd.y;
    uint near_node = SGRT_SG_NONE;
    float16 near_tn = inf, near_tf = ninf;
    for (int c = r.clast;; c -= r.step) {
        if ((hd.mask >> (uint)c) & 1u) {
            float16 cn, cf;
            int16 m = sgrt_sg_cell_lanes16(&r, hd.p0, hd.p1, w, c, res, *tn, *tf, &cn, &cf);
            if (sgrt_any16(m)) {
                uint bi = popcount(hd.mask & ((1u << (uint)c) - 1u));
                SGRT_COUNT(node_bytes, SGRT_SGB_BOX_BYTES);
                m = sgrt_sgb_box16(p, hd.boxes + SGRT_QBOX_BYTES * bi, &hd.frame, m, &cn, &cf, crossing);
                if (sgrt_any16(m)) {
                    if (near_node != SGRT_SG_NONE)
                        sgrt_sg_push16(s, sp, near_node, near_tn, near_tf SGRT_CTR_ARG);
                    near_node = child0 + (uint)c;
                    near_tn = select(inf, cn, m);
                    near_tf = select(ninf, cf, m);
                }
            }
        }
        if (c == r.cfirst)
            break;
    }
    if (near_node != SGRT_SG_NONE) {
        *live = near_tn <= near_tf;
        *tn = near_tn;
        *tf = near_tf;
    }
    return near_node;
}

/** sg_common.h hook, packet: the union of the valid lanes' cell ranges,
 *  front to back by the lanes' majority direction, each non-empty cell
 *  culled lane by lane by its box; all survivors but the nearest pushed. */
SGRT_DEVICE_FORCEINLINE uint sgrt_sg_inner_step16(const sgrt_kpacket *p, __global const uint2 *nodes,
                                                  __global const float *planes, uint2 nd, float16 *tn, float16 *tf,
                                                  int16 *live, sgrt_sg_stack16 *s, int *sp SGRT_CTR_PARAM)
{
    (void)nodes;
    if (p->crossing)
        return sgrt_sgb_inner_step16_at(p, planes, nd, tn, tf, live, s, sp, 1 SGRT_CTR_ARG);
    return sgrt_sgb_inner_step16_at(p, planes, nd, tn, tf, live, s, sp, 0 SGRT_CTR_ARG);
}

#endif
