/* packet.h — 16 coherent rays per work-item in float16 lanes (docs/design.md §4:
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
    float16 eps_loose, eps_n, eps_0; /**< error scales of the triangle test (intersect.h) */
    /** 1 when every valid lane has the same permutation (ukx, uky, ukz):
     *  the triangle test then permutes each vertex once, as scalars, and
     *  the lanes' origins once per packet (okx, oky, okz); 0 otherwise */
    int kuniform;
    int ukx, uky, ukz;
    float16 okx, oky, okz; /**< origin components kx, ky, kz (kuniform only) */
    /** 1 when no valid lane is parallel to an axis (every valid lane's
     *  reciprocal direction is finite): the grids' steps then skip their
     *  parallel-lane case */
    int crossing;
} sgrt_kpacket;

/** Hits of a packet, structure of arrays. */
typedef struct sgrt_kpacket_hit {
    float16 t, u, v;
    uint16 prim;
} sgrt_kpacket_hit;

/** Every lane a miss (prim SGRT_NO_HIT, t = INFINITY), as sgrt_hit_miss. */
SGRT_DEVICE_FORCEINLINE void sgrt_kpacket_hit_miss(sgrt_kpacket_hit *h)
{
    h->t = (float16)INFINITY;
    h->u = h->v = (float16)0.0f;
    h->prim = (uint16)SGRT_NO_HIT;
}

/** Lane-wise component k of (x, y, z). */
SGRT_DEVICE float16 sgrt_comp16(float16 x, float16 y, float16 z, int16 k)
{
    return select(select(z, y, k == (int16)1), x, k == (int16)0);
}

/** Component `axis` (0, 1, 2, the same for all lanes) of a packet's
 *  structure-of-arrays vectors (x, y, z). */
SGRT_DEVICE float16 sgrt_lanes16(float16 x, float16 y, float16 z, uint axis)
{
    return axis == 0u ? x : (axis == 1u ? y : z);
}

/** Smallest and largest of 16 lanes. */
SGRT_DEVICE_FORCEINLINE int sgrt_hmin16(int16 v)
{
    int8 a = min(v.lo, v.hi);
    int4 b = min(a.lo, a.hi);
    int2 c = min(b.lo, b.hi);
    return min(c.x, c.y);
}
SGRT_DEVICE_FORCEINLINE int sgrt_hmax16(int16 v)
{
    int8 a = max(v.lo, v.hi);
    int4 b = max(a.lo, a.hi);
    int2 c = max(b.lo, b.hi);
    return max(c.x, c.y);
}

/** Sum of 16 lanes. */
SGRT_DEVICE_FORCEINLINE int sgrt_hsum16(int16 v)
{
    int8 a = v.lo + v.hi;
    int4 b = a.lo + a.hi;
    int2 c = b.lo + b.hi;
    return c.x + c.y;
}

/** 1 when some lane of the mask m is set. Every mask of the packet kernels
 *  is a comparison's result or made of them by &, | and ~, so its lanes
 *  are 0 or -1 and this equals OpenCL's any(m) (sign bits). PoCL's any()
 *  on a vector is any(lo) || any(hi): a chain of lane extracts and
 *  conditional jumps. With AVX-512DQ (clang on x86-64, as PoCL compiles
 *  for such a CPU) the lanes' sign bits go into a mask register in one
 *  instruction (vpmovd2m) and are tested there: the compiler cannot know
 *  that a mask loaded from the stack or carried around the loop is 0 or
 *  -1 per lane, and reduces such a mask by a chain of shuffles whenever
 *  the test's result is used in more than one block (docs/experiments.md,
 *  "Packet kernels on AVX-512"). Elsewhere (GPUs, other CPUs) an OR
 *  tree: a few shuffles and one test, which by testing != 0 instead of
 *  the sign lets the compiler test the comparison's bits directly where
 *  it can. */
#if defined(__clang__) && defined(__x86_64__) && defined(__AVX512DQ__) && defined(__has_builtin)
#if __has_builtin(__builtin_ia32_cvtd2mask512)
#define SGRT_ANY16_MASKREG 1
#endif
#endif
#ifdef SGRT_ANY16_MASKREG
typedef int sgrt_v16si __attribute__((vector_size(64)));
SGRT_DEVICE_FORCEINLINE int sgrt_any16(int16 m)
{
    return __builtin_ia32_cvtd2mask512((sgrt_v16si)m) != 0;
}
#else
SGRT_DEVICE_FORCEINLINE int sgrt_any16(int16 m)
{
    int8 a = m.lo | m.hi;
    int4 b = a.lo | a.hi;
    int2 c = b.lo | b.hi;
    return (c.x | c.y) != 0;
}
#endif

/** Front-to-back order of a packet along an axis: 1 (ascending
 *  coordinates) unless more lanes of `back` than of `fwd` run descending
 *  (the SG's cells, the LSG's children, the BVH's children). */
SGRT_DEVICE int sgrt_ascending16(int16 fwd, int16 back)
{
    int16 cpos = select((int16)0, (int16)1, fwd);
    int16 cneg = select((int16)0, (int16)1, back);
    int8 s8 = cpos.lo + cpos.hi - cneg.lo - cneg.hi;
    int4 s4 = s8.lo + s8.hi;
    int2 s2 = s4.lo + s4.hi;
    return s2.x + s2.y >= 0;
}

/** Prepare a packet from its rays' components, all 16 lanes at once, by
 *  the rules of sgrt_kray_init (intersect.h) lane by lane: reciprocal
 *  directions, the watertight permutation and shear, and the validity test
 *  (an invalid ray is an inactive lane with an empty interval), and the
 *  error scales of the triangle test from the scene's box [lo, hi]
 *  (sgrt_kray_scales, the same arithmetic lane by lane). */
SGRT_DEVICE_FORCEINLINE void sgrt_kpacket_init(sgrt_kpacket *p, float16 ox, float16 oy, float16 oz, float16 tmin,
                                               float16 dx, float16 dy, float16 dz, float16 tmax, float3 lo, float3 hi)
{
    p->ox = ox;
    p->oy = oy;
    p->oz = oz;
    p->dx = dx;
    p->dy = dy;
    p->dz = dz;
    /* 1/(-0.0) = -inf keeps the slab logic of the traversals correct. */
    p->ix = (float16)1.0f / dx;
    p->iy = (float16)1.0f / dy;
    p->iz = (float16)1.0f / dz;
    float16 ax = fabs(dx), ay = fabs(dy), az = fabs(dz);
    int16 kz = select(select((int16)2, (int16)1, ay >= az), (int16)0, (ax >= ay) & (ax >= az));
    int16 kx = select(kz + (int16)1, (int16)0, kz == (int16)2);
    int16 ky = select(kx + (int16)1, (int16)0, kx == (int16)2);
    float16 d_z = sgrt_comp16(dx, dy, dz, kz);
    int16 flip = d_z < (float16)0.0f; /* swap kx and ky: keeps the winding */
    int16 k_x = select(kx, ky, flip), k_y = select(ky, kx, flip);
    p->kx = k_x;
    p->ky = k_y;
    p->kz = kz;
    int16 ok = isfinite(ox) & isfinite(oy) & isfinite(oz) & isfinite(dx) & isfinite(dy) & isfinite(dz) &
               (d_z != (float16)0.0f) & !isnan(tmin) & !isnan(tmax) & (tmax > tmin);
    float16 zero = (float16)0.0f;
    p->sx = select(zero, sgrt_comp16(dx, dy, dz, k_x) / d_z, ok);
    p->sy = select(zero, sgrt_comp16(dx, dy, dz, k_y) / d_z, ok);
    p->sz = select(zero, (float16)1.0f / d_z, ok);
    p->tmin = select(zero, tmin, ok);
    p->tmax = select(zero, tmax, ok);
    p->active = ok;
    /* One permutation for every valid lane (invalid lanes never test a
     * triangle): the common case of coherent rays. The largest code among
     * the valid lanes (-1: none is valid) is the permutation when every
     * valid lane has it. */
    int16 kcode = (k_x << 4) | (k_y << 2) | kz;
    int kc = sgrt_hmax16(select((int16)-1, kcode, ok));
    p->kuniform = kc >= 0 && !sgrt_any16(ok & (kcode != (int16)kc));
    p->ukx = (kc >> 4) & 3;
    p->uky = (kc >> 2) & 3;
    p->ukz = kc & 3;
    p->okx = sgrt_lanes16(ox, oy, oz, (uint)p->ukx); /* read only when kuniform */
    p->oky = sgrt_lanes16(ox, oy, oz, (uint)p->uky);
    p->okz = sgrt_lanes16(ox, oy, oz, (uint)p->ukz);
    p->crossing = !sgrt_any16(ok & (isinf(p->ix) | isinf(p->iy) | isinf(p->iz)));
    float16 ex = fmax(fabs((float16)lo.x - ox), fabs((float16)hi.x - ox));
    float16 ey = fmax(fabs((float16)lo.y - oy), fabs((float16)hi.y - oy));
    float16 ez = fmax(fabs((float16)lo.z - oz), fabs((float16)hi.z - oz));
    float16 m = fmax(sgrt_comp16(ex, ey, ez, k_x), sgrt_comp16(ex, ey, ez, k_y)) + sgrt_comp16(ex, ey, ez, kz);
    float16 sc = (float16)0x1.7p-22f * m;
    p->eps_loose = (float16)0x1p-19f * m * m;
    p->eps_n = (float16)0x1p-21f * m;
    p->eps_0 = sc * sc;
}

/** Lanes a and b of the eight 16-float loads r0..r7 of 16 ray records (two
 *  records per load): component a of the even records, b of the odd ones. */
#define SGRT_RAY_COMPONENT(a, b)                                                                              \
    (float16)(r0.a, r0.b, r1.a, r1.b, r2.a, r2.b, r3.a, r3.b, r4.a, r4.b, r5.a, r5.b, r6.a, r6.b, r7.a, r7.b)

/** Load the packet of rays first .. first + 15 of count (sgrt_ray records,
 *  8 floats each: ox oy oz tmin dx dy dz tmax); lanes past count are
 *  padding (inactive). A full packet is read as eight 16-float loads. */
SGRT_DEVICE_FORCEINLINE void sgrt_kpacket_load(sgrt_kpacket *p, __global const sgrt_ray *rays, uint first, uint count,
                                               float3 lo, float3 hi)
{
    if (first + 16u <= count) {
        __global const float *f = (__global const float *)(rays + first);
        /* The rays of the packet two work-items on (PoCL runs a work-group's
         * items in order on one core): the eight loads below were the
         * work-group function's hottest instructions, waiting on memory
         * (a frame's rays are 32 bytes each, 25 MB at 1024x768). A
         * prefetch never faults, so past the buffer's end it is only a
         * wasted hint; on GPUs SGRT_PREFETCH is nothing (features.h). */
        for (int l = 0; l < 8; ++l)
            SGRT_PREFETCH(f + 256 + 16 * l);
        float16 r0 = vload16(0, f), r1 = vload16(1, f), r2 = vload16(2, f), r3 = vload16(3, f);
        float16 r4 = vload16(4, f), r5 = vload16(5, f), r6 = vload16(6, f), r7 = vload16(7, f);
        sgrt_kpacket_init(p, SGRT_RAY_COMPONENT(s0, s8), SGRT_RAY_COMPONENT(s1, s9), SGRT_RAY_COMPONENT(s2, sa),
                          SGRT_RAY_COMPONENT(s3, sb), SGRT_RAY_COMPONENT(s4, sc), SGRT_RAY_COMPONENT(s5, sd),
                          SGRT_RAY_COMPONENT(s6, se), SGRT_RAY_COMPONENT(s7, sf), lo, hi);
        return;
    }
    /* The last, partial packet: padding lanes get an empty interval
     * (tmax = 0 is not > tmin = 0), direction +z. */
    float c[8][16];
    for (int l = 0; l < 16; ++l) {
        sgrt_ray in = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f};
        if (first + (uint)l < count)
            in = rays[first + (uint)l];
        c[0][l] = in.ox;
        c[1][l] = in.oy;
        c[2][l] = in.oz;
        c[3][l] = in.tmin;
        c[4][l] = in.dx;
        c[5][l] = in.dy;
        c[6][l] = in.dz;
        c[7][l] = in.tmax;
    }
    sgrt_kpacket_init(p, vload16(0, c[0]), vload16(0, c[1]), vload16(0, c[2]), vload16(0, c[3]), vload16(0, c[4]),
                      vload16(0, c[5]), vload16(0, c[6]), vload16(0, c[7]), lo, hi);
}

/** A triangle's vertices relative to the 16 lanes' origins, permuted
 *  (a_x = A[kx] - O[kx], ..., c_z = C[kz] - O[kz]). With one permutation
 *  for the packet (kuniform) the vertices are permuted as scalars, each
 *  component read from the triangle's record at its permuted offset (one
 *  broadcast load; selecting it from the loaded vertex took three masked
 *  moves); otherwise lane by lane. The same values either way. */
typedef struct sgrt_kverts16 {
    float16 a_x, a_y, a_z, b_x, b_y, b_z, c_x, c_y, c_z;
} sgrt_kverts16;

SGRT_DEVICE_FORCEINLINE sgrt_kverts16 sgrt_vertices16(const sgrt_kpacket *p, __global const sgrt_triangle *tri,
                                                       int uniform)
{
    sgrt_kverts16 q;
    if (uniform) {
        __global const float *f = (__global const float *)tri; /* v0 at 0..2, v1 at 4..6, v2 at 8..10 */
        int kx = p->ukx, ky = p->uky, kz = p->ukz;
        q.a_x = (float16)f[kx] - p->okx;
        q.a_y = (float16)f[ky] - p->oky;
        q.a_z = (float16)f[kz] - p->okz;
        q.b_x = (float16)f[4 + kx] - p->okx;
        q.b_y = (float16)f[4 + ky] - p->oky;
        q.b_z = (float16)f[4 + kz] - p->okz;
        q.c_x = (float16)f[8 + kx] - p->okx;
        q.c_y = (float16)f[8 + ky] - p->oky;
        q.c_z = (float16)f[8 + kz] - p->okz;
    } else {
        sgrt_triangle tv = *tri;
        float3 v0 = tv.v0.xyz, v1 = tv.v1.xyz, v2 = tv.v2.xyz;
        float16 a_x = (float16)v0.x - p->ox, a_y = (float16)v0.y - p->oy, a_z = (float16)v0.z - p->oz;
        float16 b_x = (float16)v1.x - p->ox, b_y = (float16)v1.y - p->oy, b_z = (float16)v1.z - p->oz;
        float16 c_x = (float16)v2.x - p->ox, c_y = (float16)v2.y - p->oy, c_z = (float16)v2.z - p->oz;
        q.a_x = sgrt_comp16(a_x, a_y, a_z, p->kx);
        q.a_y = sgrt_comp16(a_x, a_y, a_z, p->ky);
        q.a_z = sgrt_comp16(a_x, a_y, a_z, p->kz);
        q.b_x = sgrt_comp16(b_x, b_y, b_z, p->kx);
        q.b_y = sgrt_comp16(b_x, b_y, b_z, p->ky);
        q.b_z = sgrt_comp16(b_x, b_y, b_z, p->kz);
        q.c_x = sgrt_comp16(c_x, c_y, c_z, p->kx);
        q.c_y = sgrt_comp16(c_x, c_y, c_z, p->ky);
        q.c_z = sgrt_comp16(c_x, c_y, c_z, p->kz);
    }
    return q;
}

/** sgrt_max2, sgrt_max3 and sgrt_min3 lane by lane (no lane that the
 *  result decides is NaN). */
SGRT_DEVICE float16 sgrt_max2_16(float16 a, float16 b) { return select(b, a, a > b); }
SGRT_DEVICE float16 sgrt_max3_16(float16 a, float16 b, float16 c) { return sgrt_max2_16(sgrt_max2_16(a, b), c); }
SGRT_DEVICE float16 sgrt_min3_16(float16 a, float16 b, float16 c)
{
    float16 m = select(b, a, a < b);
    return select(c, m, m < c);
}

/** The sheared coordinates and edge functions of sgrt_shear, lane by lane. */
typedef struct sgrt_ksheared16 {
    float16 pax, pay, pbx, pby, pcx, pcy; /**< Sx a_z, Sy a_z, ... */
    float16 ax, ay, bx, by, cx, cy;       /**< sheared coordinates */
    float16 eu, ev, ew;                   /**< edge functions */
} sgrt_ksheared16;

SGRT_DEVICE_FORCEINLINE sgrt_ksheared16 sgrt_shear16(const sgrt_kpacket *p, const sgrt_kverts16 *q)
{
    sgrt_ksheared16 s;
    s.pax = p->sx * q->a_z;
    s.pay = p->sy * q->a_z;
    s.pbx = p->sx * q->b_z;
    s.pby = p->sy * q->b_z;
    s.pcx = p->sx * q->c_z;
    s.pcy = p->sy * q->c_z;
    s.ax = q->a_x - s.pax;
    s.ay = q->a_y - s.pay;
    s.bx = q->b_x - s.pbx;
    s.by = q->b_y - s.pby;
    s.cx = q->c_x - s.pcx;
    s.cy = q->c_y - s.pcy;
    s.eu = s.cx * s.by - s.cy * s.bx;
    s.ev = s.ax * s.cy - s.ay * s.cx;
    s.ew = s.bx * s.ay - s.by * s.ax;
    return s;
}

/** The test of sgrt_intersect_candidate for the lanes of `cand` (those the
 *  early out of sgrt_intersect16 keeps), with the same arithmetic lane by
 *  lane; returns the lanes that hit in [tmin, tmax) and their t, u, v in
 *  *t, *u, *v (other lanes undefined). *exact receives the lanes the float
 *  bounds leave undecided or whose t they cannot vouch for: the caller
 *  re-evaluates those with sgrt_intersect_exact. Out of line and from the
 *  vertices again, with outputs of its own, as the single-ray test: the
 *  early out keeps its vectors in registers. */
SGRT_DEVICE_FORCEINLINE int16 sgrt_intersect16_candidate_q(const sgrt_kpacket *p, sgrt_kverts16 q, int16 cand,
                                                            float16 *t, float16 *u, float16 *v, int16 *exact)
{
    sgrt_ksheared16 s = sgrt_shear16(p, &q);
    float16 a_x = q.a_x, a_y = q.a_y, a_z = q.a_z, b_x = q.b_x, b_y = q.b_y, b_z = q.b_z, c_x = q.c_x,
            c_y = q.c_y, c_z = q.c_z;
    float16 pax = s.pax, pay = s.pay, pbx = s.pbx, pby = s.pby, pcx = s.pcx, pcy = s.pcy;
    float16 ax = s.ax, ay = s.ay, bx = s.bx, by = s.by, cx = s.cx, cy = s.cy;
    float16 eu = s.eu, ev = s.ev, ew = s.ew;
    float16 max_ = fabs(a_x) + fabs(pax), may = fabs(a_y) + fabs(pay);
    float16 mbx = fabs(b_x) + fabs(pbx), mby = fabs(b_y) + fabs(pby);
    float16 mcx = fabs(c_x) + fabs(pcx), mcy = fabs(c_y) + fabs(pcy);
    float16 k21 = (float16)0x1p-21f;
    float16 tu = k21 * (((fabs(cx) * mby + fabs(by) * mcx) + fabs(cy) * mbx) + fabs(bx) * mcy) + p->eps_0;
    float16 tv = k21 * (((fabs(ax) * mcy + fabs(cy) * max_) + fabs(ay) * mcx) + fabs(cx) * may) + p->eps_0;
    float16 tw = k21 * (((fabs(bx) * may + fabs(ay) * mbx) + fabs(by) * max_) + fabs(ax) * mby) + p->eps_0;
    float16 nn = ((fabs(ax) + fabs(ay)) + (fabs(bx) + fabs(by))) + (fabs(cx) + fabs(cy));
    float16 bn = p->eps_n * nn + p->eps_0;
    int16 fast = ((eu > bn) & (ev > bn) & (ew > bn)) | ((eu < -bn) & (ev < -bn) & (ew < -bn));
    int16 pos = (eu > tu) & (ev > tv) & (ew > tw), neg = (eu < -tu) & (ev < -tv) & (ew < -tw);
    int16 out = ((eu < -tu) | (ev < -tv) | (ew < -tw)) & ((eu > tu) | (ev > tv) | (ew > tw));
    int16 decided = cand & (fast | pos | neg);
    int16 undecided = cand & ~(fast | pos | neg) & ~out;
    float16 det = eu + ev + ew;
    float16 tt = (eu * a_z + ev * b_z + ew * c_z) * p->sz;
    float16 rcp = (float16)1.0f / det;
    float16 th = tt * rcp;
    /* The error bound of t of sgrt_intersect, lane by lane. */
    float16 gx = (a_z * (by - cy) + b_z * (cy - ay)) + c_z * (ay - by);
    float16 gy = (a_z * (cx - bx) + b_z * (ax - cx)) + c_z * (bx - ax);
    float16 mm = sgrt_max3_16(sgrt_max2_16(max_, may), sgrt_max2_16(mbx, mby), sgrt_max2_16(mcx, mcy));
    float16 rho =
        (float16)0x1.1p-23f *
        (((fabs(cx * by) + fabs(cy * bx)) + (fabs(ax * cy) + fabs(ay * cx))) + (fabs(bx * ay) + fabs(by * ax)));
    float16 zs = sgrt_max3_16(a_z, b_z, c_z) - sgrt_min3_16(a_z, b_z, c_z);
    float16 zm = sgrt_max3_16(fabs(a_z), fabs(b_z), fabs(c_z));
    float16 se = select((tu + tv) + tw, (float16)3.0f * bn, fast), adet = fabs(det);
    float16 err = ((float16)2.0f * (fabs(gx) + fabs(gy)) * ((float16)0x1.1p-22f * mm) + (float16)2.5f * rho * zs) /
                      adet +
                  (float16)0x1p-20f * zm;
    float16 terr = err * fabs(p->sz) + (float16)0x1p-22f * fabs(th), lo = th - terr, hi = th + terr;
    int16 small = se < (float16)0.25f * adet;
    int16 away = small & ((hi < p->tmin) | (lo >= p->tmax));
    int16 tok = small & (terr <= (float16)0x1p-17f * fabs(th)) & (lo >= p->tmin);
    *exact = undecided | (decided & ~tok & ~away);
    *t = th;
    *u = ev * rcp;
    *v = ew * rcp;
    return decided & tok & (th < p->tmax);
}

/* Both permutation paths written out (sgrt_vertices16 with a constant
 * flag), as in sgrt_intersect16: one merged path would keep nine 16-lane
 * vertex vectors live across the test, more than AMD GCN's back end can
 * allocate. */
SGRT_DEVICE_CPU_NOINLINE int16 sgrt_intersect16_candidate(const sgrt_kpacket *p, __global const sgrt_triangle *tri,
                                                      int16 cand, float16 *t, float16 *u, float16 *v, int16 *exact)
{
    if (p->kuniform)
        return sgrt_intersect16_candidate_q(p, sgrt_vertices16(p, tri, 1), cand, t, u, v, exact);
    return sgrt_intersect16_candidate_q(p, sgrt_vertices16(p, tri, 0), cand, t, u, v, exact);
}


/** Lane l of a float16 / int16 (private vectors). */
#define SGRT_LANE_F(x, l) (((const float *)&(x))[l])
#define SGRT_LANE_I(x, l) (((const int *)&(x))[l])

/** The exact re-evaluation of intersect.h for the lanes of mask `exact`,
 *  one lane at a time with the single-ray code: the same hits as
 *  sgrt_intersect. Returns the lanes that hit and their t, u, v in *t, *u,
 *  *v (other lanes undefined). Out of line and with outputs of its own, so
 *  that its lane-indexed memory accesses leave the caller's vectors in
 *  registers. */
SGRT_DEVICE_NOINLINE int16 sgrt_intersect16_exact(const sgrt_kpacket *p, __global const sgrt_triangle *tri, int16 exact,
                                                  float16 *t, float16 *u, float16 *v)
{
    sgrt_triangle tv = *tri;
    float ft[SGRT_PACKET_SIZE], fu[SGRT_PACKET_SIZE], fv[SGRT_PACKET_SIZE];
    int fh[SGRT_PACKET_SIZE];
    for (int l = 0; l < SGRT_PACKET_SIZE; ++l) {
        fh[l] = 0;
        ft[l] = fu[l] = fv[l] = 0.0f;
        if (!SGRT_LANE_I(exact, l))
            continue;
        float3 o = (float3)(SGRT_LANE_F(p->ox, l), SGRT_LANE_F(p->oy, l), SGRT_LANE_F(p->oz, l));
        float3 d = (float3)(SGRT_LANE_F(p->dx, l), SGRT_LANE_F(p->dy, l), SGRT_LANE_F(p->dz, l));
        fh[l] = -sgrt_intersect_exact(o, d, SGRT_LANE_I(p->kx, l), SGRT_LANE_I(p->ky, l), SGRT_LANE_I(p->kz, l),
                                      SGRT_LANE_F(p->tmin, l), SGRT_LANE_F(p->tmax, l), tv.v0.xyz, tv.v1.xyz,
                                      tv.v2.xyz, &ft[l], &fu[l], &fv[l]);
    }
    *t = vload16(0, ft);
    *u = vload16(0, fu);
    *v = vload16(0, fv);
    return vload16(0, fh);
}

/** Test triangle `tri` against all active lanes; returns the lanes that
 *  hit in [tmin, tmax) and writes their t, u, v (other lanes untouched).
 *  The early out of sgrt_intersect here, the rest in
 *  sgrt_intersect16_candidate, the exact re-evaluations in
 *  sgrt_intersect16_exact: the same hits as sgrt_intersect lane by lane. */
SGRT_DEVICE_FORCEINLINE int16 sgrt_intersect16_q(const sgrt_kpacket *p, __global const sgrt_triangle *tri,
                                                 sgrt_kverts16 q, float16 *t, float16 *u, float16 *v SGRT_CTR_PARAM)
{
    sgrt_ksheared16 s = sgrt_shear16(p, &q);
    /* Early out: most triangles of a leaf lie outside every lane by far
     * more than the ray's loose bound, and the rest of the test is the
     * larger half of the work. */
    float16 mn = fmin(fmin(s.eu, s.ev), s.ew), mx = fmax(fmax(s.eu, s.ev), s.ew);
    int16 cand = p->active & ~((mn < -p->eps_loose) & (mx > p->eps_loose));
    if (!sgrt_any16(cand))
        return (int16)0;
    float16 n = ((fabs(s.ax) + fabs(s.ay)) + (fabs(s.bx) + fabs(s.by))) + (fabs(s.cx) + fabs(s.cy));
    float16 bound = p->eps_n * n + p->eps_0;
    cand &= ~((mn < -bound) & (mx > bound));
    if (!sgrt_any16(cand))
        return (int16)0;
    float16 tc, uc, vc;
    int16 exact;
    int16 hit = sgrt_intersect16_candidate(p, tri, cand, &tc, &uc, &vc, &exact);
    *t = select(*t, tc, hit);
    *u = select(*u, uc, hit);
    *v = select(*v, vc, hit);
    if (sgrt_any16(exact)) {
        float16 te, ue, ve;
        int16 he = sgrt_intersect16_exact(p, tri, exact, &te, &ue, &ve);
        *t = select(*t, te, he);
        *u = select(*u, ue, he);
        *v = select(*v, ve, he);
        hit |= he;
        SGRT_COUNT(exact, (uint)-sgrt_hsum16(exact));
    }
    return hit;
}

SGRT_DEVICE_FORCEINLINE int16 sgrt_intersect16(const sgrt_kpacket *p, __global const sgrt_triangle *tri, float16 *t,
                                               float16 *u, float16 *v SGRT_CTR_PARAM)
{
    if (p->kuniform)
        return sgrt_intersect16_q(p, tri, sgrt_vertices16(p, tri, 1), t, u, v SGRT_CTR_ARG);
    return sgrt_intersect16_q(p, tri, sgrt_vertices16(p, tri, 0), t, u, v SGRT_CTR_ARG);
}

/** The four entry points of the contract (accel_brute.h), written once
 *  over a structure's two traversals: trace(ray, tris ARGS, hit, anyhit)
 *  and trace16(p, tris ARGS, h, anyhit), with ARGS the leading-comma list
 *  of what they take from the kernel parameters (num_triangles,
 *  SGRT_ACCEL_KERNEL_PARAMS' names); closest hit is anyhit = 0, any hit
 *  anyhit = 1. A structure with a packet kernel invokes it once, after
 *  defining SGRT_ACCEL_HAS_PACKET. */
#define SGRT_ACCEL_ENTRY_POINTS(trace, trace16, ARGS)                                                          \
    SGRT_DEVICE void sgrt_accel_closest(sgrt_kray *ray, __global const sgrt_triangle *tris,                      \
                                        uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit SGRT_CTR_PARAM) \
    {                                                                                                          \
        (void)num_triangles;                                                                                   \
        trace(ray, tris ARGS, hit, 0 SGRT_CTR_ARG);                                                            \
    }                                                                                                          \
    SGRT_DEVICE int sgrt_accel_any(sgrt_kray *ray, __global const sgrt_triangle *tris,                           \
                                   uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit SGRT_CTR_PARAM)      \
    {                                                                                                          \
        (void)num_triangles;                                                                                   \
        return trace(ray, tris ARGS, hit, 1 SGRT_CTR_ARG);                                                     \
    }                                                                                                          \
    SGRT_DEVICE void sgrt_accel_closest_packet(sgrt_kpacket *p, __global const sgrt_triangle *tris,              \
                                               uint num_triangles SGRT_ACCEL_KERNEL_PARAMS,                      \
                                               sgrt_kpacket_hit *h SGRT_CTR_PARAM)                               \
    {                                                                                                          \
        (void)num_triangles;                                                                                   \
        trace16(p, tris ARGS, h, 0 SGRT_CTR_ARG);                                                              \
    }                                                                                                          \
    SGRT_DEVICE void sgrt_accel_any_packet(sgrt_kpacket *p, __global const sgrt_triangle *tris,                  \
                                           uint num_triangles SGRT_ACCEL_KERNEL_PARAMS,                          \
                                           sgrt_kpacket_hit *h SGRT_CTR_PARAM)                                   \
    {                                                                                                          \
        (void)num_triangles;                                                                                   \
        trace16(p, tris ARGS, h, 1 SGRT_CTR_ARG);                                                              \
    }

#endif
