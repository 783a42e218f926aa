/* accel_ilsg.h — Implicit Loose Splitted Grid traversal (docs/ilsg.md;
 * builder host/accel/ilsg.c; layout "ILSG layout" of sgrt/layout.h).
 * Fulfils the contract of accel_brute.h, single-ray and packet kernels.
 *
 * One buffer: the header, SGRT_ILSG_CLASSES class records (a build
 * option, with the leaf size SGRT_ILSG_LEAF). No nodes: the triangles are
 * uploaded in the builder's order (SGRT_FEATURE_TRI_ORDER) and a node is a
 * range [nb, ne) of them with its midpoint box, which the traversal
 * carries (in registers and on its stack). At an inner node it recovers
 *  - the children's ranges from (nb, ne, leaf) alone (sgrt_ilsg_left),
 *  - the split axis from the midpoint box (sgrt_ilsg_axis, its longest
 *    side),
 *  - the split position s from the node's pivot, the triangle between the
 *    two children's ranges: its midpoint along the axis (sgrt_ilsg_mid of
 *    three floats of the triangle buffer; the builder computed the same
 *    floats); the pivot is tested when the ray enters the right child (it
 *    lies in that child's box),
 *  - the children's loose boxes: the node's midpoint box cut at s (left:
 *    hi = s, right: lo = s), widened by the class's reach.
 * Both loose boxes get the robust slab test of box.h over [tmin, closest
 * hit x SGRT_BOX_CULL]; both entered: the near one (by the direction's sign
 * along the axis; the right child holds the larger midpoints) is descended
 * into, the far one pushed with its entry distance; a popped entry is
 * skipped when it begins beyond the closest hit. Why no triangle is missed:
 * the proof at the top of host/accel/ilsg.c (every triangle lies in the
 * float loose box of every node that holds it).
 *
 * Size classes are traversed one after the other, largest triangles first
 * (their hits shrink tmax for the others), each from a full slab test of
 * its root loose box.
 *
 * Stack bound (why it cannot overflow): an inner node pushes at most one
 * entry, and entries are popped LIFO, so while a node at depth d is
 * processed the stack holds at most one entry per inner level above it:
 * at most the depth of the class's tree, sgrt_ilsg_depth(count, leaf). The
 * builder passes the largest over the classes as SGRT_STACK_SIZE; the
 * stack is empty when a class is done. The packet traversal pushes under
 * the same rule (a child some lane enters, the other one descended into).
 *
 * ILSG-Q (SGRT_ACCEL == SGRT_ACCEL_ILSG_Q, SGRT_ILSG_QBOX = 1; layout
 * "ILSG-Q" of sgrt/layout.h, records: host/accel/ilsg_q.c): the same
 * traversal over the same trees, with a second buffer of one 16-byte
 * record per inner node, found by the node's heap number h (carried with
 * the node; children 2h + 1, 2h + 2). The children's boxes tested are
 * their records' quantised tight boxes, decoded inside the node's own
 * decoded box (sgrt_ilsgq_bounds; a class root's is its loose box), which
 * the node carries as well, instead of their own loose boxes; the split is
 * still recovered from the pivot, since the children's midpoint boxes give
 * the axes of the tree below. Why no triangle is missed: the proof at the
 * top of host/accel/ilsg_q.c (every decoded box holds every vertex below
 * its node).
 *
 * Counters: tin per inner node, tln per leaf, pit per triangle test; node
 * bytes are what is read to recover nodes: 64 per class record and 12 per
 * inner node (the three coordinates of the boundary triangle), ILSG-Q 16
 * more per inner node (its record); stack bytes per push and pop,
 * SGRT_ILSG_ENTRY_BYTES (single) or SGRT_ILSG_ENTRY16_BYTES (packet). */
#ifndef SGRT_K_ACCEL_ILSG_H
#define SGRT_K_ACCEL_ILSG_H

#include "box.h"

#ifndef SGRT_STACK_SIZE
#error "SGRT_STACK_SIZE must be given by the host"
#endif
#if !defined(SGRT_ILSG_LEAF) || !defined(SGRT_ILSG_CLASSES)
#error "SGRT_ILSG_LEAF and SGRT_ILSG_CLASSES must be given by the host (accel->defines)"
#endif

#if SGRT_ACCEL == SGRT_ACCEL_ILSG_Q
/** 1: the ILSG-Q's node records (the children's quantised boxes). */
#define SGRT_ILSG_QBOX 1
#define SGRT_ACCEL_KERNEL_PARAMS , __global const sgrt_ilsg_class *ilsg_header, __global const uint4 *ilsgq_records
#define SGRT_ACCEL_KERNEL_ARGS , ilsg_header, ilsgq_records
/** Bytes of one single-ray stack entry: range, pivot, heap number, decoded box, midpoint box, entry t. */
#define SGRT_ILSG_ENTRY_BYTES 68
/** Bytes of one packet stack entry: range, pivot, heap number, decoded box, midpoint box, lane mask, entry t. */
#define SGRT_ILSG_ENTRY16_BYTES 192
/** The records buffer as a kernel parameter of the traversal functions. */
#define SGRT_ILSGQ_PARAM , __global const uint4 *recs
#define SGRT_ILSGQ_ARG , recs
#else
#define SGRT_ILSG_QBOX 0
#define SGRT_ACCEL_KERNEL_PARAMS , __global const sgrt_ilsg_class *ilsg_header
#define SGRT_ACCEL_KERNEL_ARGS , ilsg_header
/** Bytes of one single-ray stack entry: range, pivot, midpoint box, entry t. */
#define SGRT_ILSG_ENTRY_BYTES 40
/** Bytes of one packet stack entry: range, pivot, midpoint box, lane mask, entry t. */
#define SGRT_ILSG_ENTRY16_BYTES 164
#define SGRT_ILSGQ_PARAM
#define SGRT_ILSGQ_ARG
#endif
/** Bytes read to recover one split: three coordinates of the pivot. */
#define SGRT_ILSG_SPLIT_BYTES 12
/** Bytes of a class record. */
#define SGRT_ILSG_CLASS_BYTES 64
/** No pivot to test on entry (a left child, a root). */
#define SGRT_ILSG_NONE 0xFFFFFFFFu

/** A node: its range of the triangle buffer, the pivot its entry tests
 *  (SGRT_ILSG_NONE: none), ILSG-Q its heap number and decoded box (the
 *  frame of its record), and its midpoint box. */
typedef struct sgrt_ilsg_node {
    uint nb, ne, pv;
#if SGRT_ILSG_QBOX
    uint h;
    float dlx, dly, dlz, dhx, dhy, dhz;
#endif
    float lx, ly, lz, hx, hy, hz;
} sgrt_ilsg_node;

/** The root node of class range rg with midpoint box (lo, hi) and reach
 *  rc (ILSG-Q: its decoded box is its loose box). */
#if SGRT_ILSG_QBOX
#define SGRT_ILSG_ROOT(rg, lo, hi, rc)                                                                        \
    {rg.x, rg.x + rg.y, SGRT_ILSG_NONE, 0u, lo.x - rc.x, lo.y - rc.y, lo.z - rc.z, hi.x + rc.x, hi.y + rc.y, \
     hi.z + rc.z, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z}
#else
#define SGRT_ILSG_ROOT(rg, lo, hi, rc) {rg.x, rg.x + rg.y, SGRT_ILSG_NONE, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z}
#endif

/** A box the traversal tests (a loose or a decoded one). */
typedef struct sgrt_ilsg_bbox {
    float lx, ly, lz, hx, hy, hz;
} sgrt_ilsg_bbox;

/** The split of an inner node: its pivot m, the axis, the position s. */
SGRT_DEVICE_FORCEINLINE float sgrt_ilsg_split(__global const sgrt_triangle *tris, const sgrt_ilsg_node *n, uint *m,
                                              uint *axis)
{
    *m = n->nb + sgrt_ilsg_left(n->ne - n->nb, SGRT_ILSG_LEAF);
    *axis = sgrt_ilsg_axis(n->hx - n->lx, n->hy - n->ly, n->hz - n->lz);
    __global const float *f = (__global const float *)(tris + *m);
    return sgrt_ilsg_mid(f[*axis], f[4u + *axis], f[8u + *axis]);
}

/** Children of n split at pivot m along axis at s: *l = [nb, m) with
 *  hi[axis] = s, *r = [m + 1, ne) with lo[axis] = s, testing m on entry. */
SGRT_DEVICE_FORCEINLINE void sgrt_ilsg_children(const sgrt_ilsg_node *n, uint m, uint axis, float s,
                                                sgrt_ilsg_node *l, sgrt_ilsg_node *r)
{
    *l = *n;
    *r = *n;
    l->ne = m;
    l->pv = SGRT_ILSG_NONE;
    r->nb = m + 1u;
    r->pv = m;
#if SGRT_ILSG_QBOX
    l->h = 2u * n->h + 1u;
    r->h = 2u * n->h + 2u;
#endif
    if (axis == 0u) {
        l->hx = s;
        r->lx = s;
    } else if (axis == 1u) {
        l->hy = s;
        r->ly = s;
    } else {
        l->hz = s;
        r->lz = s;
    }
}

/** Node n's loose box: its midpoint box widened by the class's reach rc. */
SGRT_DEVICE_FORCEINLINE sgrt_ilsg_bbox sgrt_ilsg_loose(const sgrt_ilsg_node *n, float4 rc)
{
    sgrt_ilsg_bbox x = {n->lx - rc.x, n->ly - rc.y, n->lz - rc.z, n->hx + rc.x, n->hy + rc.y, n->hz + rc.z};
    return x;
}

/** The boxes the children l and r of node n are tested with: their loose
 *  boxes (ILSG), or their records' quantised boxes decoded inside n's
 *  decoded box (ILSG-Q: record base + n's heap number; l and r keep them
 *  as their decoded boxes). */
SGRT_DEVICE_FORCEINLINE void sgrt_ilsg_child_boxes(const sgrt_ilsg_node *n, sgrt_ilsg_node *l,
                                                   sgrt_ilsg_node *r, float4 rc, uint base SGRT_ILSGQ_PARAM,
                                                   sgrt_ilsg_bbox *bl, sgrt_ilsg_bbox *br SGRT_CTR_PARAM)
{
#if SGRT_ILSG_QBOX
    (void)rc;
    SGRT_COUNT(node_bytes, SGRT_ILSGQ_RECORD_BYTES);
    uint4 q = recs[base + n->h];
    sgrt_ilsg_bbox x = {n->dlx, n->dly, n->dlz, n->dhx, n->dhy, n->dhz};
    sgrt_ilsgq_bounds(x.lx, x.hx, q, 0u, 0u, &bl->lx, &bl->hx);
    sgrt_ilsgq_bounds(x.ly, x.hy, q, 0u, 1u, &bl->ly, &bl->hy);
    sgrt_ilsgq_bounds(x.lz, x.hz, q, 0u, 2u, &bl->lz, &bl->hz);
    sgrt_ilsgq_bounds(x.lx, x.hx, q, 1u, 0u, &br->lx, &br->hx);
    sgrt_ilsgq_bounds(x.ly, x.hy, q, 1u, 1u, &br->ly, &br->hy);
    sgrt_ilsgq_bounds(x.lz, x.hz, q, 1u, 2u, &br->lz, &br->hz);
    l->dlx = bl->lx, l->dly = bl->ly, l->dlz = bl->lz, l->dhx = bl->hx, l->dhy = bl->hy, l->dhz = bl->hz;
    r->dlx = br->lx, r->dly = br->ly, r->dlz = br->lz, r->dhx = br->hx, r->dhy = br->hy, r->dhz = br->hz;
#else
    (void)n;
    (void)base;
    *bl = sgrt_ilsg_loose(l, rc);
    *br = sgrt_ilsg_loose(r, rc);
#endif
}

/* ---- single ray ---------------------------------------------------------- */

/** Slab test of box x (near planes by the direction signs sx, sy, sz). */
SGRT_DEVICE_FORCEINLINE int sgrt_ilsg_box(const sgrt_box_ray *b, int sx, int sy, int sz, const sgrt_ilsg_bbox *x,
                                          float tmin, float tmax, float *tn)
{
    float tf;
    return sgrt_box_slabs(b, sx ? x->hx : x->lx, sy ? x->hy : x->ly, sz ? x->hz : x->lz, sx ? x->lx : x->hx,
                          sy ? x->ly : x->hy, sz ? x->lz : x->hz, tmin, tmax, tn, &tf);
}

/** The single-ray traversal; anyhit != 0 stops at the first hit. Returns 1 on a hit. */
SGRT_DEVICE int sgrt_ilsg_trace(sgrt_kray *ray, __global const sgrt_triangle *tris,
                                __global const sgrt_ilsg_class *hdr SGRT_ILSGQ_PARAM, sgrt_hit *hit,
                                int anyhit SGRT_CTR_PARAM)
{
    sgrt_hit_miss(hit);
    sgrt_box_ray b;
    sgrt_box_ray_init(&b, ray, 3u); /* only its origin and reciprocals are used */
    int sx = signbit(ray->dir.x), sy = signbit(ray->dir.y), sz = signbit(ray->dir.z);
    sgrt_ilsg_node stack[SGRT_STACK_SIZE];
    float stack_t[SGRT_STACK_SIZE];
    int found = 0;
    for (uint k = 0; k < SGRT_ILSG_CLASSES; ++k) {
        SGRT_COUNT(node_bytes, SGRT_ILSG_CLASS_BYTES);
        uint4 rg = hdr[k].range;
        if (rg.y == 0u)
            continue;
        float4 lo = hdr[k].lo, hi = hdr[k].hi, rc = hdr[k].reach;
        uint base = as_uint(lo.w); /* ILSG-Q: the class's first record */
        sgrt_ilsg_node n = SGRT_ILSG_ROOT(rg, lo, hi, rc);
        float tc = ray->tmax * SGRT_BOX_CULL;
        float t;
        sgrt_ilsg_bbox x = sgrt_ilsg_loose(&n, rc);
        if (!sgrt_ilsg_box(&b, sx, sy, sz, &x, ray->tmin, tc, &t))
            continue;
        int sp = 0;
        for (;;) {
            /* entered node n: its pivot first (a right child) */
            if (n.pv != SGRT_ILSG_NONE) {
                SGRT_COUNT(pit, 1);
                if (sgrt_test_prim(ray, tris, n.pv, hit SGRT_CTR_ARG)) {
                    found = 1;
                    if (anyhit)
                        return 1;
                    tc = ray->tmax * SGRT_BOX_CULL;
                }
            }
            if (n.ne - n.nb > SGRT_ILSG_LEAF) {
                SGRT_COUNT(tin, 1);
                SGRT_COUNT(node_bytes, SGRT_ILSG_SPLIT_BYTES);
                uint m, axis;
                float s = sgrt_ilsg_split(tris, &n, &m, &axis);
                sgrt_ilsg_node l, r;
                sgrt_ilsg_children(&n, m, axis, s, &l, &r);
                sgrt_ilsg_bbox bl, br;
                sgrt_ilsg_child_boxes(&n, &l, &r, rc, base SGRT_ILSGQ_ARG, &bl, &br SGRT_CTR_ARG);
                float tl, tr;
                int hl = sgrt_ilsg_box(&b, sx, sy, sz, &bl, ray->tmin, tc, &tl);
                int hr = sgrt_ilsg_box(&b, sx, sy, sz, &br, ray->tmin, tc, &tr);
                if (hl && hr) {
                    /* the right child (larger midpoints) first when the
                     * ray runs down the axis */
                    int back = axis == 0u ? sx : (axis == 1u ? sy : sz);
                    /* branches, not selects of whole nodes (amdgcn's
                     * register allocator gave up on those) */
                    if (back) {
                        stack[sp] = l;
                        stack_t[sp] = tl;
                        n = r;
                    } else {
                        stack[sp] = r;
                        stack_t[sp] = tr;
                        n = l;
                    }
                    ++sp;
                    SGRT_COUNT(push, 1);
                    SGRT_COUNT(stack_bytes, SGRT_ILSG_ENTRY_BYTES);
                    continue;
                }
                if (hl) {
                    n = l;
                    continue;
                }
                if (hr) {
                    n = r;
                    continue;
                }
            } else {
                SGRT_COUNT(tln, 1);
                for (uint i = n.nb; i < n.ne; ++i) {
                    SGRT_COUNT(pit, 1);
                    if (sgrt_test_prim(ray, tris, i, hit SGRT_CTR_ARG)) {
                        found = 1;
                        if (anyhit)
                            return 1;
                    }
                }
                tc = ray->tmax * SGRT_BOX_CULL;
            }
            /* pop, skipping entries that begin beyond the closest hit */
            int more = 0;
            while (sp > 0) {
                --sp;
                SGRT_COUNT(pop, 1);
                SGRT_COUNT(stack_bytes, SGRT_ILSG_ENTRY_BYTES);
                if (stack_t[sp] <= tc) {
                    more = 1;
                    break;
                }
            }
            if (!more)
                break;
            n = stack[sp];
        }
    }
    return found;
}

/* ---- packets: 16 rays per work-item -------------------------------------- *
 * One shared stack of (node, lane mask, the lanes' entry distances); a child
 * is entered by the lanes whose slab test hit it, both in the order of the
 * direction of most of those lanes along the split axis; a popped child by
 * the lanes of its mask whose closest hit is not nearer than their entry.
 * A leaf tests its triangles against every active lane (as the other
 * structures' packet leaves: a lane outside the node's box finds no hit
 * there that is nearer than its own closest hit would be anyway). */
#define SGRT_ACCEL_HAS_PACKET 1

/** Slab test of box x for the lanes of mask. */
SGRT_DEVICE_FORCEINLINE int16 sgrt_ilsg_box16(const sgrt_kpacket *p, const sgrt_box_packet *q,
                                              const sgrt_ilsg_bbox *x, float16 tc, int16 mask, float16 *tn)
{
    float16 tf;
    return sgrt_box_planes16(p, q, x->lx, x->ly, x->lz, x->hx, x->hy, x->hz, p->tmin, tc, mask, tn, &tf);
}

/** Test triangle i against the active lanes and record the hits. */
SGRT_DEVICE_FORCEINLINE void sgrt_ilsg_test16(sgrt_kpacket *p, __global const sgrt_triangle *tris, uint i,
                                              sgrt_kpacket_hit *h, int anyhit SGRT_CTR_PARAM)
{
    int16 hit = sgrt_intersect16(p, tris + i, &h->t, &h->u, &h->v SGRT_CTR_ARG);
    h->prim = select(h->prim, (uint16)i, as_uint16(hit));
    if (anyhit)
        p->active &= ~hit;
    else
        p->tmax = select(p->tmax, h->t, hit);
}

SGRT_DEVICE void sgrt_ilsg_trace16(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                                   __global const sgrt_ilsg_class *hdr SGRT_ILSGQ_PARAM, sgrt_kpacket_hit *h,
                                   int anyhit SGRT_CTR_PARAM)
{
    sgrt_kpacket_hit_miss(h);
    sgrt_box_packet q;
    sgrt_box_packet_init(&q, p);
    sgrt_ilsg_node stack[SGRT_STACK_SIZE];
    int16 stack_m[SGRT_STACK_SIZE];
    float16 stack_t[SGRT_STACK_SIZE];
    for (uint k = 0; k < SGRT_ILSG_CLASSES; ++k) {
        SGRT_COUNT(node_bytes, SGRT_ILSG_CLASS_BYTES);
        uint4 rg = hdr[k].range;
        if (rg.y == 0u)
            continue;
        if (!sgrt_any16(p->active))
            return;
        float4 lo = hdr[k].lo, hi = hdr[k].hi, rc = hdr[k].reach;
        uint base = as_uint(lo.w); /* ILSG-Q: the class's first record */
        sgrt_ilsg_node n = SGRT_ILSG_ROOT(rg, lo, hi, rc);
        float16 tc = p->tmax * SGRT_BOX_CULL;
        float16 t;
        sgrt_ilsg_bbox x = sgrt_ilsg_loose(&n, rc);
        int16 mask = sgrt_ilsg_box16(p, &q, &x, tc, p->active, &t);
        if (!sgrt_any16(mask))
            continue;
        int sp = 0;
        for (;;) {
            /* entered node n: its pivot first (a right child) */
            if (n.pv != SGRT_ILSG_NONE) {
                SGRT_COUNT(pit, 1);
                sgrt_ilsg_test16(p, tris, n.pv, h, anyhit SGRT_CTR_ARG);
                if (anyhit && !sgrt_any16(p->active))
                    return;
                tc = p->tmax * SGRT_BOX_CULL;
            }
            if (n.ne - n.nb > SGRT_ILSG_LEAF) {
                SGRT_COUNT(tin, 1);
                SGRT_COUNT(node_bytes, SGRT_ILSG_SPLIT_BYTES);
                uint m, axis;
                float s = sgrt_ilsg_split(tris, &n, &m, &axis);
                sgrt_ilsg_node l, r;
                sgrt_ilsg_children(&n, m, axis, s, &l, &r);
                sgrt_ilsg_bbox bl, br;
                sgrt_ilsg_child_boxes(&n, &l, &r, rc, base SGRT_ILSGQ_ARG, &bl, &br SGRT_CTR_ARG);
                float16 tl, tr;
                int16 ml = sgrt_ilsg_box16(p, &q, &bl, tc, mask, &tl);
                int16 mr = sgrt_ilsg_box16(p, &q, &br, tc, mask, &tr);
                int al = sgrt_any16(ml), ar = sgrt_any16(mr);
                if (al && ar) {
                    int16 neg = axis == 0u ? q.negx : (axis == 1u ? q.negy : q.negz);
                    int back = !sgrt_ascending16(mask & ~neg, mask & neg);
                    if (back) {
                        stack[sp] = l;
                        stack_m[sp] = ml;
                        stack_t[sp] = tl;
                        n = r;
                        mask = mr;
                    } else {
                        stack[sp] = r;
                        stack_m[sp] = mr;
                        stack_t[sp] = tr;
                        n = l;
                        mask = ml;
                    }
                    ++sp;
                    SGRT_COUNT(push, 1);
                    SGRT_COUNT(stack_bytes, SGRT_ILSG_ENTRY16_BYTES);
                    continue;
                }
                if (al) {
                    n = l;
                    mask = ml;
                    continue;
                }
                if (ar) {
                    n = r;
                    mask = mr;
                    continue;
                }
            } else {
                SGRT_COUNT(tln, 1);
                for (uint i = n.nb; i < n.ne; ++i) {
                    SGRT_COUNT(pit, 1);
                    sgrt_ilsg_test16(p, tris, i, h, anyhit SGRT_CTR_ARG);
                }
                if (anyhit && !sgrt_any16(p->active))
                    return;
                tc = p->tmax * SGRT_BOX_CULL;
            }
            int more = 0;
            while (sp > 0) {
                --sp;
                SGRT_COUNT(pop, 1);
                SGRT_COUNT(stack_bytes, SGRT_ILSG_ENTRY16_BYTES);
                mask = stack_m[sp] & p->active & (stack_t[sp] <= tc);
                if (sgrt_any16(mask)) {
                    more = 1;
                    break;
                }
            }
            if (!more)
                break;
            n = stack[sp];
        }
    }
}

#define SGRT_ILSG_TRACE_ARGS SGRT_ACCEL_KERNEL_ARGS
SGRT_ACCEL_ENTRY_POINTS(sgrt_ilsg_trace, sgrt_ilsg_trace16, SGRT_ILSG_TRACE_ARGS)

#endif
