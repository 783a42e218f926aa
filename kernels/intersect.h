/* intersect.h — watertight ray-triangle intersection (Woop, Benthin and
 * Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013).
 *
 * Per ray: the dominant direction axis kz (kx, ky the others, swapped when
 * d[kz] < 0 to keep the winding) and the shear Sx, Sy, Sz, computed once.
 * Per triangle: vertices relative to the origin, sheared, three 2-D edge
 * functions U, V, W. A ray is inside when all three have the same sign (zero
 * counts as both), so a ray through a shared edge or vertex hits at least one
 * of the triangles: the edge function of a shared edge is computed from the
 * same two products in the opposite order, which negates it exactly because
 * FP contraction is off (no fused multiply-add changes one side only). The
 * paper's double-precision fallback for U, V or W exactly 0 is not needed for
 * that reason; it would only refine which triangle wins a tie.
 * Zero and -0.0 direction components never divide: kz is the largest |d|
 * component, and a ray with d = 0 is rejected by the callers' setup.
 *
 * Grazing guard: when the ray is (nearly) edge-on to the triangle, U, V and
 * W are all rounding noise, so the signs may agree by chance and t = T/det
 * is noise over noise: a "hit" at an arbitrary point of the ray, possibly
 * far from the triangle. A sheared coordinate qx = Q[kx] - Sx Q[kz] carries
 * an error of a few eps times Mqx = |Q[kx]| + |Sx Q[kz]|, the magnitudes it
 * is computed from (likewise Mqy), so the edge function cx by - cy bx is
 * uncertain by a few eps (|cx| Mby + |by| Mcx + |cy| Mbx + |bx| Mcy), and
 * det by the sum E of those terms over the three edges. A |det| below
 * 2^-21 E (8 units of rounding) is treated as edge-on, a miss. The bound
 * follows each vertex and axis, not the distance to the origin: an
 * axis-parallel ray has an exact shear, so a needle 2^-20 wide or a tiny
 * triangle far away is still hit; a ray crossing a closed mesh where it
 * grazes one triangle still hits the neighbour it does not graze. */
#ifndef SGRT_K_INTERSECT_H
#define SGRT_K_INTERSECT_H

#pragma OPENCL FP_CONTRACT OFF

/** A ray prepared for intersection and traversal. */
typedef struct sgrt_kray {
    float3 org;  /**< origin */
    float3 dir;  /**< direction (not normalised) */
    float3 inv;  /**< 1 / dir, +-inf for zero components (traversal) */
    float tmin;  /**< start of the interval */
    float tmax;  /**< end of the interval; closest-hit search shrinks it */
    int kx, ky, kz; /**< axis permutation of the watertight test */
    float sx, sy, sz; /**< shear constants */
} sgrt_kray;

extern inline float sgrt_comp(float3 v, int k) { return k == 0 ? v.x : (k == 1 ? v.y : v.z); }

/** Prepare a ray; returns 0 for a ray that can hit nothing (zero or
 *  non-finite direction, NaN interval, tmax <= tmin). */
extern inline int sgrt_kray_init(sgrt_kray *r, float3 o, float tmin, float3 d, float tmax)
{
    r->org = o;
    r->dir = d;
    r->tmin = tmin;
    r->tmax = tmax;
    /* 1/(-0.0) = -inf keeps the slab logic of the traversals correct. */
    r->inv = (float3)(1.0f / d.x, 1.0f / d.y, 1.0f / d.z);
    float ax = fabs(d.x), ay = fabs(d.y), az = fabs(d.z);
    int kz = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
    int kx = kz == 2 ? 0 : kz + 1;
    int ky = kx == 2 ? 0 : kx + 1;
    float dz = sgrt_comp(d, kz);
    if (dz < 0.0f) {
        int tmp = kx;
        kx = ky;
        ky = tmp;
    }
    r->kx = kx;
    r->ky = ky;
    r->kz = kz;
    r->sx = sgrt_comp(d, kx) / dz;
    r->sy = sgrt_comp(d, ky) / dz;
    r->sz = 1.0f / dz;
    int ok = isfinite(o.x) && isfinite(o.y) && isfinite(o.z) && isfinite(d.x) && isfinite(d.y) &&
             isfinite(d.z) && dz != 0.0f && !isnan(tmin) && !isnan(tmax) && tmax > tmin;
    return ok;
}

/** Test one triangle against the ray's current interval [tmin, tmax).
 *  Returns 1 and sets *t, *u, *v (barycentrics of v1, v2) on a hit. */
extern inline int sgrt_intersect(const sgrt_kray *r, float3 v0, float3 v1, float3 v2, float *t, float *u,
                                 float *v)
{
    float3 a = v0 - r->org, b = v1 - r->org, c = v2 - r->org;
    float az = sgrt_comp(a, r->kz), bz = sgrt_comp(b, r->kz), cz = sgrt_comp(c, r->kz);
    float ax = sgrt_comp(a, r->kx) - r->sx * az;
    float ay = sgrt_comp(a, r->ky) - r->sy * az;
    float bx = sgrt_comp(b, r->kx) - r->sx * bz;
    float by = sgrt_comp(b, r->ky) - r->sy * bz;
    float cx = sgrt_comp(c, r->kx) - r->sx * cz;
    float cy = sgrt_comp(c, r->ky) - r->sy * cz;
    float eu = cx * by - cy * bx;
    float ev = ax * cy - ay * cx;
    float ew = bx * ay - by * ax;
    /* Outside when the signs differ: the smallest is < 0 and the largest
     * > 0. fmin and fmax skip a NaN as the six comparisons of the paper
     * do, so the test is theirs; two compares instead of up to six
     * data-dependent branches (docs/notes.md, "Kernel micro-optimisations"). */
    if (fmin(fmin(eu, ev), ew) < 0.0f && fmax(fmax(eu, ev), ew) > 0.0f)
        return 0;
    float det = eu + ev + ew;
    float max_ = fabs(sgrt_comp(a, r->kx)) + fabs(r->sx * az), may = fabs(sgrt_comp(a, r->ky)) + fabs(r->sy * az);
    float mbx = fabs(sgrt_comp(b, r->kx)) + fabs(r->sx * bz), mby = fabs(sgrt_comp(b, r->ky)) + fabs(r->sy * bz);
    float mcx = fabs(sgrt_comp(c, r->kx)) + fabs(r->sx * cz), mcy = fabs(sgrt_comp(c, r->ky)) + fabs(r->sy * cz);
    float bound = fabs(cx) * mby + fabs(by) * mcx + fabs(cy) * mbx + fabs(bx) * mcy + fabs(ax) * mcy +
                  fabs(cy) * max_ + fabs(ay) * mcx + fabs(cx) * may + fabs(bx) * may + fabs(ay) * mbx +
                  fabs(by) * max_ + fabs(ax) * mby;
    if (!(fabs(det) > 0x1p-21f * bound))
        return 0;
    float tt = (eu * az + ev * bz + ew * cz) * r->sz;
    float rcp = 1.0f / det;
    float th = tt * rcp;
    if (!(th >= r->tmin && th < r->tmax))
        return 0;
    *t = th;
    *u = ev * rcp;
    *v = ew * rcp;
    return 1;
}

/** Load triangle `id` from the triangle buffer and test it. */
extern inline int sgrt_intersect_id(const sgrt_kray *r, __global const sgrt_triangle *tris, uint id,
                                    float *t, float *u, float *v)
{
    sgrt_triangle tri = tris[id];
    return sgrt_intersect(r, tri.v0.xyz, tri.v1.xyz, tri.v2.xyz, t, u, v);
}

/** Test triangle `id` and, on a hit nearer than the ray's tmax, record it:
 *  shrink tmax and fill *hit. The leaf step every traversal shares. */
extern inline int sgrt_test_prim(sgrt_kray *r, __global const sgrt_triangle *tris, uint id, sgrt_hit *hit)
{
    float t, u, v;
    if (!sgrt_intersect_id(r, tris, id, &t, &u, &v))
        return 0;
    r->tmax = t;
    hit->t = t;
    hit->prim = id;
    hit->u = u;
    hit->v = v;
    return 1;
}

#endif
