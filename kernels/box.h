/* box.h — the robust ray-box slab test of the structures that store boxes:
 * the BVH's nodes (accel_bvh.h) and the LSG's per-child loose boxes
 * (accel_lsg.h), and of the ILSG's boxes, which it recovers instead of
 * storing (accel_ilsg.h: sgrt_box_slabs, sgrt_box_planes16). One test, parameterised by where a layout keeps hi.x
 * after lo.x (BVH root: 4, LSG layout: SGRT_LSG_BOX_HI = 3); the packet
 * test also takes the six planes as values (sgrt_box_planes16: the BVH
 * reads a pair record, whose boxes are interleaved by axis, as one vector;
 * accel_bvh.h has the single-ray test of a pair, this arithmetic on two
 * lanes).
 *
 * Robustness (Ize, "Robust BVH Ray Traversal", JCGT 2(2), 2013): per axis
 * the near plane is chosen by the sign bit of the direction (lo for +, hi
 * for - including -0.0), t_near = (near - o) * inv and t_far =
 * (far - o) * inv_pad, where inv_pad is 1/d enlarged by 4 ulp
 * (SGRT_BOX_PAD), so rounding can only widen the interval: no false
 * misses. A zero direction component gives inv = +-inf; (plane - o) * inv
 * is then +-inf, or NaN exactly when the origin lies on the plane. The
 * interval is accumulated as `t > acc ? t : acc` (near) and
 * `t < acc ? t : acc` (far) starting from a finite [tmin, tmax], so a NaN
 * plane distance compares false and leaves the interval as it was: a ray
 * inside a slab's plane counts as inside (conservative), never as a miss,
 * and NaN never propagates. A box with +inf in all six bounds (an empty
 * LSG cell) is missed by every ray: its near distance is +inf or its far
 * distance -inf on an axis the ray crosses, and on an axis it is parallel
 * to, +inf - o is +inf, times +-inf, never NaN.
 *
 * The three slab tests and why (this is the one place that says it). The
 * SG family's and the kD-tree's traversals clip rays with slab rules of
 * their own, not this one, because their intervals do more than cull:
 *  - this file (BVH nodes, LSG and ILSG loose boxes): a box only bounds what lies
 *    below it, so the one requirement is no false miss. Near planes with
 *    1/d, far planes with 1/d padded by SGRT_BOX_PAD (far end widened
 *    only, Ize 2013); NaN (origin in a plane of a parallel slab) compares
 *    false and is skipped; a closest hit culls at tmax widened by
 *    SGRT_BOX_CULL.
 *  - sg_common.h sgrt_sg_slab (the SG's and the LSG's root box, the SG's
 *    node planes and cells): both ends of min(t0, t1), max(t0, t1) moved
 *    outward by SGRT_SG_EPS_T relative; a parallel axis (1/d = +-inf) is
 *    never multiplied but decided by the origin against the planes, by the
 *    caller. The SG turns its intervals into cell indices (o + d t, then
 *    floor) and pushes each cell with its own interval, so the entry end
 *    must be widened too, or a ray along a cell border enters only one of
 *    the two cells; this margin is one of four that back each other up
 *    (with the builder's sg_pad and the cell range's SGRT_SG_EPS_X,
 *    SGRT_SG_EPS_CELL; removed one at a time, two of them fail a test:
 *    docs/decisions.md "Oracle tolerance and box culling"). The LSG's root
 *    shares it because the root test is the framework's, not the variant's.
 *  - accel_kd.h sgrt_kd_slab (the kD root box): entry and exit planes
 *    chosen by the sign of 1/d, a plane distance of exactly 0 gives -inf /
 *    +inf instead of 0 * inf, so no NaN is ever formed (the kD traversal
 *    does not rely on NaN comparisons, which GPU compilers treat
 *    differently), and both ends moved outward by SGRT_KD_SLACK relative:
 *    the same slack by which children's intervals overlap around each
 *    split's t, so that the root's interval and the splits' share one
 *    margin.
 * One rule for all three would move interval ends by a few ulp, and with
 * them which nodes are entered and popped: the counters (tin, tln, push,
 * pop) would change, and each structure's margins would have to be tested
 * again (the SG's are measured only together). So each structure keeps the
 * rule it was measured and tested with (docs/design.md §4, "The device
 * layer"). */
#ifndef SGRT_K_BOX_H
#define SGRT_K_BOX_H

/** Far-plane reciprocal padding: 1 + 2^-21, four ulp of 1 (Ize 2013 needs
 *  two ulp for a correctly rounded reciprocal; the rest covers a 2.5-ulp
 *  division on OpenCL devices without correctly rounded divide). */
#define SGRT_BOX_PAD 1.000000476837158203125f
/** Culling distance of a closest hit, relative: a box or popped entry is
 *  skipped only when it begins beyond tmax x (1 + 2^-20), eight ulp: the
 *  triangle test's t can lie a few ulp below its hit's true distance (rays
 *  from far away; docs/decisions.md "Oracle tolerance"), and a box holding an
 *  even nearer computed hit may begin just beyond it. A hit still needs
 *  t < tmax in the triangle test, so the answer is the brute force's.
 *  (The SG family's pops, the LSG's included, widen tmax by their own
 *  interval margin, sg_common.h SGRT_SG_EPS_T.) */
#define SGRT_BOX_CULL 1.00000095367431640625f

/** Per-ray constants of the slab test. */
typedef struct sgrt_box_ray {
    float ox, oy, oz;
    float ix, iy, iz; /**< 1 / d (near planes) */
    float px, py, pz; /**< 1 / d padded (far planes) */
    uint nx, ny, nz;  /**< float index of the near plane in a box: k or k + hi */
    uint fx, fy, fz;  /**< and of the far plane */
} sgrt_box_ray;

/* Clip the interval [n, x] by three near and three far plane distances,
 * `t > acc ? t : acc` and `t < acc ? t : acc` lane by lane (a NaN plane
 * distance leaves the interval as it was, above); any vector width (the
 * BVH pair test's float2, the packet tests' float16). */
#define SGRT_SLAB_CLIP(n, x, tnx, tny, tnz, tfx, tfy, tfz)                                                             \
    do {                                                                                                               \
        n = select(n, tnx, tnx > n);                                                                                   \
        n = select(n, tny, tny > n);                                                                                   \
        n = select(n, tnz, tnz > n);                                                                                   \
        x = select(x, tfx, tfx < x);                                                                                   \
        x = select(x, tfy, tfy < x);                                                                                   \
        x = select(x, tfz, tfz < x);                                                                                   \
    } while (0)

/* The robust slab test's interval, written once for every width (the
 * single ray's float, the BVH pair test's float2, the packets' float16):
 * distances to the near planes (nx, ny, nz) with the reciprocals (ix, iy,
 * iz) and to the far planes (fx, fy, fz) with the padded ones (px, py, pz),
 * from the origin (ox, oy, oz), clip the interval [n, x] of type T. */
#define SGRT_SLAB_INTERVAL(T, n, x, nx, ny, nz, fx, fy, fz, ox, oy, oz, ix, iy, iz, px, py, pz)                    \
    do {                                                                                                               \
        T tnx_ = ((nx) - (ox)) * (ix), tny_ = ((ny) - (oy)) * (iy), tnz_ = ((nz) - (oz)) * (iz);                       \
        T tfx_ = ((fx) - (ox)) * (px), tfy_ = ((fy) - (oy)) * (py), tfz_ = ((fz) - (oz)) * (pz);                       \
        SGRT_SLAB_CLIP(n, x, tnx_, tny_, tnz_, tfx_, tfy_, tfz_);                                                      \
    } while (0)

/** Constants of ray r for boxes that keep hi.x `hi` floats after lo.x. */
SGRT_DEVICE void sgrt_box_ray_init(sgrt_box_ray *b, const sgrt_kray *r, uint hi)
{
    b->ox = r->org.x;
    b->oy = r->org.y;
    b->oz = r->org.z;
    b->ix = r->inv.x;
    b->iy = r->inv.y;
    b->iz = r->inv.z;
    b->px = r->inv.x * SGRT_BOX_PAD;
    b->py = r->inv.y * SGRT_BOX_PAD;
    b->pz = r->inv.z * SGRT_BOX_PAD;
    /* signbit: -0.0 counts as negative, matching inv = -inf. */
    int sx = signbit(r->dir.x), sy = signbit(r->dir.y), sz = signbit(r->dir.z);
    b->nx = sx ? hi : 0u;
    b->ny = sy ? hi + 1u : 1u;
    b->nz = sz ? hi + 2u : 2u;
    b->fx = sx ? 0u : hi;
    b->fy = sy ? 1u : hi + 1u;
    b->fz = sz ? 2u : hi + 2u;
}

/** Robust slab test of a box given by its near planes (nx, ny, nz) and far
 *  planes (fx, fy, fz), chosen by the direction's sign bits (near = lo for
 *  +, hi for -), against [tmin, tmax]: the clipped interval in [*tn, *tf];
 *  returns 1 when it is not empty. The ILSG computes its boxes instead of
 *  loading them (accel_ilsg.h); sgrt_box_test loads them. */
SGRT_DEVICE_FORCEINLINE int sgrt_box_slabs(const sgrt_box_ray *b, float nx, float ny, float nz, float fx, float fy,
                                           float fz, float tmin, float tmax, float *tn, float *tf)
{
    float n = tmin, x = tmax;
    SGRT_SLAB_INTERVAL(float, n, x, nx, ny, nz, fx, fy, fz, b->ox, b->oy, b->oz, b->ix, b->iy, b->iz, b->px, b->py,
                       b->pz);
    *tn = n;
    *tf = x;
    return n <= x;
}

/** Robust slab test of the box at f against [tmin, tmax]: the clipped
 *  interval in [*tn, *tf]; returns 1 when it is not empty. */
SGRT_DEVICE int sgrt_box_test(const sgrt_box_ray *b, __global const float *f, float tmin, float tmax, float *tn,
                              float *tf)
{
    return sgrt_box_slabs(b, f[b->nx], f[b->ny], f[b->nz], f[b->fx], f[b->fy], f[b->fz], tmin, tmax, tn, tf);
}

/** Per-packet constants of the slab test (16 lanes). */
typedef struct sgrt_box_packet {
    float16 px, py, pz;     /**< padded reciprocals (far planes) */
    int16 negx, negy, negz; /**< lanes with a negative (or -0.0) direction component */
} sgrt_box_packet;

SGRT_DEVICE void sgrt_box_packet_init(sgrt_box_packet *q, const sgrt_kpacket *p)
{
    q->px = p->ix * SGRT_BOX_PAD;
    q->py = p->iy * SGRT_BOX_PAD;
    q->pz = p->iz * SGRT_BOX_PAD;
    q->negx = signbit(p->dx);
    q->negy = signbit(p->dy);
    q->negz = signbit(p->dz);
}

/** 1 when the lanes of `live` agree on the direction's sign along every
 *  axis (the common case of a coherent packet): a traversal can then
 *  choose near and far planes once for all lanes (sgrt_box_slabs16). */
SGRT_DEVICE int sgrt_box_packet_uniform(const sgrt_box_packet *q, int16 live)
{
    return !(sgrt_any16(live & q->negx) && sgrt_any16(live & ~q->negx)) &&
           !(sgrt_any16(live & q->negy) && sgrt_any16(live & ~q->negy)) &&
           !(sgrt_any16(live & q->negz) && sgrt_any16(live & ~q->negz));
}

/** sgrt_box_test lane by lane from each lane's near planes (nx, ny, nz)
 *  and far planes (fx, fy, fz) against the lanes' [tmin, tmax]; returns
 *  the lanes of mask with a non-empty interval [*tn, *tf]. */
SGRT_DEVICE_FORCEINLINE int16 sgrt_box_slabs16(const sgrt_kpacket *p, const sgrt_box_packet *q, float16 nx, float16 ny,
                                               float16 nz, float16 fx, float16 fy, float16 fz, float16 tmin,
                                               float16 tmax, int16 mask, float16 *tn, float16 *tf)
{
    float16 n = tmin, x = tmax;
    SGRT_SLAB_INTERVAL(float16, n, x, nx, ny, nz, fx, fy, fz, p->ox, p->oy, p->oz, p->ix, p->iy, p->iz, q->px, q->py,
                       q->pz);
    *tn = n;
    *tf = x;
    return mask & (n <= x);
}

/** sgrt_box_slabs16 for the box [lx, hx] x [ly, hy] x [lz, hz], the near
 *  plane chosen lane by lane by the direction's sign. */
SGRT_DEVICE_FORCEINLINE int16 sgrt_box_planes16(const sgrt_kpacket *p, const sgrt_box_packet *q, float lx, float ly,
                                                float lz, float hx, float hy, float hz, float16 tmin, float16 tmax,
                                                int16 mask, float16 *tn, float16 *tf)
{
    float16 lox = (float16)lx, loy = (float16)ly, loz = (float16)lz;
    float16 hix = (float16)hx, hiy = (float16)hy, hiz = (float16)hz;
    return sgrt_box_slabs16(p, q, select(lox, hix, q->negx), select(loy, hiy, q->negy), select(loz, hiz, q->negz),
                            select(hix, lox, q->negx), select(hiy, loy, q->negy), select(hiz, loz, q->negz), tmin,
                            tmax, mask, tn, tf);
}

/** sgrt_box_planes16 for the box at f that keeps hi.x `hi` floats after
 *  lo.x (lo at f[0..2], hi at f[hi..hi + 2]). */
SGRT_DEVICE int16 sgrt_box_test16(const sgrt_kpacket *p, const sgrt_box_packet *q, __global const float *f, uint hi,
                                  float16 tmin, float16 tmax, int16 mask, float16 *tn, float16 *tf)
{
    return sgrt_box_planes16(p, q, f[0], f[1], f[2], f[hi], f[hi + 1u], f[hi + 2u], tmin, tmax, mask, tn, tf);
}

#endif
