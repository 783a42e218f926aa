/* accel_brute.h — every ray against every triangle: the kernel-side oracle.
 *
 * The contract every kernels/accel_<name>.h fulfils (see also sgrt.cl):
 *   SGRT_ACCEL_KERNEL_PARAMS  leading-comma parameter list of the structure's
 *                             buffers, in the order of accel->buffers on the host
 *   SGRT_ACCEL_KERNEL_ARGS    the same names as arguments
 *   void sgrt_accel_closest(sgrt_kray *ray, __global const sgrt_triangle *tris,
 *                           uint num_triangles SGRT_ACCEL_KERNEL_PARAMS,
 *                           sgrt_hit *hit SGRT_CTR_PARAM)
 *       closest hit in [ray->tmin, ray->tmax); shrinks ray->tmax; on a miss
 *       hit->prim = SGRT_NO_HIT and hit->t = INFINITY.
 *   int sgrt_accel_any(...same...)  1 when something is hit in [tmin, tmax),
 *       *hit then holds that hit; 0 and a miss record otherwise.
 * Optionally (defining SGRT_ACCEL_HAS_PACKET), the packet variants of
 * packet.h, which must return exactly the hits of the single-ray ones:
 *   void sgrt_accel_closest_packet(sgrt_kpacket *p, tris, num_triangles
 *                                  SGRT_ACCEL_KERNEL_PARAMS, sgrt_kpacket_hit *h SGRT_CTR_PARAM)
 *   void sgrt_accel_any_packet(...same...)   (h->prim != SGRT_NO_HIT: occluded)
 * Ties between equal t keep the first found; tests compare t, not ids, there.
 * A structure writes the four through SGRT_ACCEL_ENTRY_POINTS (packet.h)
 * from its two traversals. */
#ifndef SGRT_K_ACCEL_BRUTE_H
#define SGRT_K_ACCEL_BRUTE_H

/* No buffers of its own: the triangle buffer and count are common to all. */
#define SGRT_ACCEL_KERNEL_PARAMS
#define SGRT_ACCEL_KERNEL_ARGS

/* Every triangle in order; anyhit != 0 stops at the first hit. */
SGRT_DEVICE int sgrt_brute_trace(sgrt_kray *ray, __global const sgrt_triangle *tris, uint num_triangles,
                                 sgrt_hit *hit, int anyhit SGRT_CTR_PARAM)
{
    sgrt_hit_miss(hit);
    for (uint i = 0; i < num_triangles; ++i) {
        SGRT_COUNT(pit, 1);
        if (sgrt_test_prim(ray, tris, i, hit SGRT_CTR_ARG) && anyhit)
            return 1;
    }
    return hit->prim != SGRT_NO_HIT;
}

#define SGRT_ACCEL_HAS_PACKET 1

/* Every triangle in order for the 16 lanes; anyhit != 0: a lane is done at
 * its first hit, and the loop ends when every lane is. */
SGRT_DEVICE void sgrt_brute_trace16(sgrt_kpacket *p, __global const sgrt_triangle *tris, uint num_triangles,
                                    sgrt_kpacket_hit *h, int anyhit SGRT_CTR_PARAM)
{
    sgrt_kpacket_hit_miss(h);
    for (uint i = 0; i < num_triangles && (!anyhit || sgrt_any16(p->active)); ++i) {
        SGRT_COUNT(pit, 1);
        int16 hit = sgrt_intersect16(p, tris + i, &h->t, &h->u, &h->v SGRT_CTR_ARG);
        h->prim = select(h->prim, (uint16)i, as_uint16(hit));
        if (anyhit)
            p->active &= ~hit;
        else
            p->tmax = select(p->tmax, h->t, hit);
    }
}

#define SGRT_BRUTE_ARGS , num_triangles
SGRT_ACCEL_ENTRY_POINTS(sgrt_brute_trace, sgrt_brute_trace16, SGRT_BRUTE_ARGS)

#endif
