/* packet.h — 16 coherent rays per work-item in float16 lanes (DESIGN.md §4:
 * PoCL compiles explicit vector types to full-width SIMD, a data-dependent
 * per-ray loop stays scalar). The lane arithmetic is exactly that of
 * intersect.h, lane by lane, so a packet kernel returns bit-identical hits
 * to the single-ray kernel (FP contraction is off in both). */
#ifndef SGRT_K_PACKET_H
#define SGRT_K_PACKET_H

#define SGRT_PACKET_SIZE 16

/** Sixteen prepared rays, structure of arrays. */
typedef struct sgrt_kpacket {
    float16 ox, oy, oz;  /**< origins */
    float16 dx, dy, dz;  /**< directions */
    float16 ix, iy, iz;  /**< reciprocal directions (+-inf for zero components) */
    float16 tmin, tmax;  /**< interval; closest-hit search shrinks tmax */
    int16 kx, ky, kz;    /**< watertight axis permutation per lane */
    float16 sx, sy, sz;  /**< shear per lane */
    int16 active;        /**< -1 for lanes that trace, 0 for padding or invalid rays */
} sgrt_kpacket;

/** Hits of a packet, structure of arrays. */
typedef struct sgrt_kpacket_hit {
    float16 t, u, v;
    uint16 prim;
} sgrt_kpacket_hit;

/** Lane-wise component k of (x, y, z). */
inline float16 sgrt_comp16(float16 x, float16 y, float16 z, int16 k)
{
    return select(select(z, y, k == (int16)1), x, k == (int16)0);
}

/** Front-to-back order of a packet along an axis: 1 (ascending
 *  coordinates) unless more lanes of `back` than of `fwd` run descending
 *  (the SG's cells, the LSG's children, the BVH's children). */
inline int sgrt_ascending16(int16 fwd, int16 back)
{
    int16 cpos = select((int16)0, (int16)1, fwd);
    int16 cneg = select((int16)0, (int16)1, back);
    int8 s8 = cpos.lo + cpos.hi - cneg.lo - cneg.hi;
    int4 s4 = s8.lo + s8.hi;
    int2 s2 = s4.lo + s4.hi;
    return s2.x + s2.y >= 0;
}

/** Prepare lane `l` from a ray record (same rules as sgrt_kray_init). */
inline void sgrt_kpacket_set(sgrt_kpacket *p, int l, sgrt_ray in)
{
    sgrt_kray r;
    int ok = sgrt_kray_init(&r, (float3)(in.ox, in.oy, in.oz), in.tmin, (float3)(in.dx, in.dy, in.dz), in.tmax);
    /* OpenCL C has no dynamic lane index on vectors: go through arrays. */
    ((float *)&p->ox)[l] = r.org.x;
    ((float *)&p->oy)[l] = r.org.y;
    ((float *)&p->oz)[l] = r.org.z;
    ((float *)&p->dx)[l] = r.dir.x;
    ((float *)&p->dy)[l] = r.dir.y;
    ((float *)&p->dz)[l] = r.dir.z;
    ((float *)&p->ix)[l] = r.inv.x;
    ((float *)&p->iy)[l] = r.inv.y;
    ((float *)&p->iz)[l] = r.inv.z;
    ((float *)&p->tmin)[l] = ok ? r.tmin : 0.0f;
    ((float *)&p->tmax)[l] = ok ? r.tmax : 0.0f;
    ((int *)&p->kx)[l] = r.kx;
    ((int *)&p->ky)[l] = r.ky;
    ((int *)&p->kz)[l] = r.kz;
    ((float *)&p->sx)[l] = ok ? r.sx : 0.0f;
    ((float *)&p->sy)[l] = ok ? r.sy : 0.0f;
    ((float *)&p->sz)[l] = ok ? r.sz : 0.0f;
    ((int *)&p->active)[l] = ok ? -1 : 0;
}

/** Test one triangle against all active lanes; returns the lanes that hit
 *  in [tmin, tmax) and writes their t, u, v (other lanes untouched). */
inline int16 sgrt_intersect16(const sgrt_kpacket *p, float3 v0, float3 v1, float3 v2, float16 *t, float16 *u,
                              float16 *v)
{
    float16 a_x = (float16)v0.x - p->ox, a_y = (float16)v0.y - p->oy, a_z = (float16)v0.z - p->oz;
    float16 b_x = (float16)v1.x - p->ox, b_y = (float16)v1.y - p->oy, b_z = (float16)v1.z - p->oz;
    float16 c_x = (float16)v2.x - p->ox, c_y = (float16)v2.y - p->oy, c_z = (float16)v2.z - p->oz;
    float16 az = sgrt_comp16(a_x, a_y, a_z, p->kz), bz = sgrt_comp16(b_x, b_y, b_z, p->kz);
    float16 cz = sgrt_comp16(c_x, c_y, c_z, p->kz);
    float16 ax = sgrt_comp16(a_x, a_y, a_z, p->kx) - p->sx * az;
    float16 ay = sgrt_comp16(a_x, a_y, a_z, p->ky) - p->sy * az;
    float16 bx = sgrt_comp16(b_x, b_y, b_z, p->kx) - p->sx * bz;
    float16 by = sgrt_comp16(b_x, b_y, b_z, p->ky) - p->sy * bz;
    float16 cx = sgrt_comp16(c_x, c_y, c_z, p->kx) - p->sx * cz;
    float16 cy = sgrt_comp16(c_x, c_y, c_z, p->ky) - p->sy * cz;
    float16 eu = cx * by - cy * bx;
    float16 ev = ax * cy - ay * cx;
    float16 ew = bx * ay - by * ax;
    float16 zero = (float16)0.0f;
    int16 neg = (eu < zero) | (ev < zero) | (ew < zero);
    int16 pos = (eu > zero) | (ev > zero) | (ew > zero);
    /* Early out: most triangles of a leaf lie outside every lane, and the
     * guard and the division below are the larger half of the work. */
    int16 inside = p->active & ~(neg & pos);
    if (!any(inside))
        return (int16)0;
    float16 det = eu + ev + ew;
    /* The grazing guard of intersect.h, lane by lane. */
    float16 max_ = fabs(sgrt_comp16(a_x, a_y, a_z, p->kx)) + fabs(p->sx * az);
    float16 may = fabs(sgrt_comp16(a_x, a_y, a_z, p->ky)) + fabs(p->sy * az);
    float16 mbx = fabs(sgrt_comp16(b_x, b_y, b_z, p->kx)) + fabs(p->sx * bz);
    float16 mby = fabs(sgrt_comp16(b_x, b_y, b_z, p->ky)) + fabs(p->sy * bz);
    float16 mcx = fabs(sgrt_comp16(c_x, c_y, c_z, p->kx)) + fabs(p->sx * cz);
    float16 mcy = fabs(sgrt_comp16(c_x, c_y, c_z, p->ky)) + fabs(p->sy * cz);
    float16 bound = fabs(cx) * mby + fabs(by) * mcx + fabs(cy) * mbx + fabs(bx) * mcy + fabs(ax) * mcy +
                    fabs(cy) * max_ + fabs(ay) * mcx + fabs(cx) * may + fabs(bx) * may + fabs(ay) * mbx +
                    fabs(by) * max_ + fabs(ax) * mby;
    float16 tt = (eu * az + ev * bz + ew * cz) * p->sz;
    float16 rcp = (float16)1.0f / det;
    float16 th = tt * rcp;
    int16 hit = inside & (fabs(det) > (float16)0x1p-21f * bound) & (th >= p->tmin) &
                (th < p->tmax);
    *t = select(*t, th, hit);
    *u = select(*u, ev * rcp, hit);
    *v = select(*v, ew * rcp, hit);
    return hit;
}

#endif
