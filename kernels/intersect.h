/* intersect.h — watertight ray-triangle intersection (Woop, Benthin and
 * Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013) whose every
 * decision is the one exact arithmetic makes on the same float ray and
 * float vertices (docs/exactness.md).
 *
 * Per ray: the dominant direction axis kz (kx, ky the others, swapped when
 * d[kz] < 0 to keep the winding) and the shear Sx, Sy, Sz, computed once.
 * Per triangle: vertices relative to the origin, sheared, three 2-D edge
 * functions U, V, W. The ray is inside when all three have the same sign
 * (zero counts as both). Zero and -0.0 direction components never divide:
 * kz is the largest |d| component, and a ray with d = 0 is rejected by
 * sgrt_kray_init.
 *
 * Float evaluation and its error bound. Let u = 2^-24 (unit roundoff).
 * A sheared coordinate x = fl(fl(Q[kx] - O[kx]) - fl(Sx fl(Q[kz] - O[kz])))
 * differs from the exact X = (Q[kx] - O[kx]) - (d[kx]/d[kz]) (Q[kz] - O[kz])
 * by at most 4.001 u Mx, Mx = |fl(Q[kx] - O[kx])| + |fl(Sx fl(Q[kz] -
 * O[kz]))| (two roundings of the subtraction, three of the shear product,
 * one of the difference; Higham, "Accuracy and Stability of Numerical
 * Algorithms", 2nd ed., §3.1, Lemma 3.1). An edge function e = cx by - cy bx
 * then differs from the exact one by at most
 *     6.01 u Eu + 2 (4.001 u M)^2,  Eu = |cx| Mby + |by| Mcx + |cy| Mbx + |bx| Mcy,
 * M the largest Mx or My of the ray over the scene (the four first-order
 * terms, the two product roundings and the subtraction bounded by
 * 2.0002 u of the same products, and the second-order terms). The kernels
 * use 8 u Eu and (1.4375 2^-22 M)^2 = 33.06 u^2 M^2: a sign beyond them is
 * the exact sign with a margin (a third of the bound) far larger than the
 * error of the float-float re-evaluation below, so both agree on it.
 *   - Early out, for every triangle, from the ray's scale alone: with
 *     m = min(-min(e), max(e)) (> 0 when the signs differ), the triangle is
 *     outside when m > 2^-19 M^2 (Eu <= 4 M^2 for every edge: 24.05 u M^2
 *     in all), else when m > 2^-21 M N + (1.4375 2^-22 M)^2 with N the sum
 *     of the six |sheared coordinates| (Eu <= M N). M is computed once per
 *     ray from the scene's box (sgrt_kray_init): every vertex lies in it,
 *     and rounding is monotonic, so |fl(Q[k] - O[k])| is at most the larger
 *     of the rounded distances to the box's two faces and |fl(Sx a)| <= |a|
 *     (|Sx| <= 1).
 *   - A triangle the early out keeps is inside, decided, when all three
 *     have one sign beyond that second bound, 2^-21 M N + (1.4375 2^-22
 *     M)^2 (it bounds every edge's error, as above). Otherwise each edge
 *     gets its own bound from its vertices' Mx, My: all three beyond their
 *     bounds with one sign: inside, decided; one beyond on each side:
 *     outside; else undecided.
 *   - Inside and decided, t = T / det in float is kept when the bounds sum
 *     to less than a quarter of |det| and t's error bound (sgrt_intersect)
 *     is at most 2^-17 of t, else t is recomputed exactly.
 * An undecided triangle (the ray passes within the rounding bound of an edge
 * or vertex, or is edge-on) and an inaccurate t are re-evaluated in
 * float-float arithmetic (sgrt_intersect_exact): relative error of order
 * u^2, on every device (no cl_khr_fp64 needed, the same result everywhere).
 *
 * Watertightness. A shared edge's function in the neighbour is computed
 * from the same two sheared vertices with the products in the opposite
 * order, which negates it exactly in float (FP contraction is off) and in
 * float-float (sgrt_ff_mul is commutative, every operation is symmetric
 * under negation). A sign that the float bounds decide is the exact sign
 * with a margin, and the float-float value then has the same sign; two float-float evaluations of one edge are exact negatives. So
 * both triangles of an edge see one sign for it, and a ray through a
 * closed mesh cannot pass between them.
 *
 * Edge-on rays. A ray whose float-float determinant is within that
 * arithmetic's own error bound (2^-40 of its magnitudes, many orders below
 * the float rounding) lies in the triangle's plane to within u^2 and is a
 * miss, as is a zero-area triangle; no hit is reported at a noisy t. */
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
    float okx, oky, okz; /**< the origin's components kx, ky, kz */
    /** Error scales of the triangle test from the ray's M over the scene's
     *  box (header comment): 2^-19 M^2, 2^-21 M, (1.4375 2^-22 M)^2. */
    float eps_loose, eps_n, eps_0;
} sgrt_kray;

/** The scene's box, a kernel parameter after num_triangles (set by
 *  sgrt_device_scene_geometry_args): every vertex lies in it. */
#define SGRT_SCENE_BOX_PARAMS , float4 scene_lo, float4 scene_hi
#define SGRT_SCENE_BOX scene_lo.xyz, scene_hi.xyz
#define SGRT_SCENE_BOX_ARGS , scene_lo, scene_hi

SGRT_DEVICE float sgrt_comp(float3 v, int k) { return k == 0 ? v.x : (k == 1 ? v.y : v.z); }

/** The ray's M (header comment): an upper bound of |fl(Q[kx] - O[kx])| +
 *  |fl(Sx fl(Q[kz] - O[kz]))| and its ky twin over every point Q of the box
 *  [lo, hi]. Returns the three error scales. */
SGRT_DEVICE float3 sgrt_kray_scales(float3 o, int kx, int ky, int kz, float3 lo, float3 hi)
{
    float3 e = fmax(fabs(lo - o), fabs(hi - o));
    float m = fmax(sgrt_comp(e, kx), sgrt_comp(e, ky)) + sgrt_comp(e, kz);
    float s = 0x1.7p-22f * m;
    return (float3)(0x1p-19f * m * m, 0x1p-21f * m, s * s);
}

/** Prepare a ray; returns 0 for a ray that can hit nothing (zero or
 *  non-finite direction, NaN interval, tmax <= tmin). lo, hi: a box that
 *  holds every vertex of the scene (the error scales). */
SGRT_DEVICE int sgrt_kray_init(sgrt_kray *r, float3 o, float tmin, float3 d, float tmax, float3 lo, float3 hi)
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
    float4 op = shuffle((float4)(o, 0.0f), (uint4)((uint)kx, (uint)ky, (uint)kz, 3u));
    r->okx = op.x;
    r->oky = op.y;
    r->okz = op.z;
    float3 s = sgrt_kray_scales(o, kx, ky, kz, lo, hi);
    r->eps_loose = s.x;
    r->eps_n = s.y;
    r->eps_0 = s.z;
    int ok = isfinite(o.x) && isfinite(o.y) && isfinite(o.z) && isfinite(d.x) && isfinite(d.y) &&
             isfinite(d.z) && dz != 0.0f && !isnan(tmin) && !isnan(tmax) && tmax > tmin;
    return ok;
}

/* ---- float-float arithmetic -------------------------------------------
 * A value hi + lo with |lo| <= u |hi| (Dekker 1971; the algorithms of
 * Muller et al., "Handbook of Floating-Point Arithmetic", 2nd ed., §4.3
 * and §14). two_sum and two_prod are exact (round to nearest, no overflow;
 * two_prod through a correctly rounded fma, which OpenCL's fma() is). */
typedef struct sgrt_ff {
    float hi, lo;
} sgrt_ff;

SGRT_DEVICE sgrt_ff sgrt_ff_two_sum(float a, float b)
{
    float s = a + b, bb = s - a;
    sgrt_ff r = {s, (a - (s - bb)) + (b - bb)};
    return r;
}

/** hi + lo renormalised; needs |a| >= |b| or a == 0. */
SGRT_DEVICE sgrt_ff sgrt_ff_fast(float a, float b)
{
    float s = a + b;
    sgrt_ff r = {s, b - (s - a)};
    return r;
}

SGRT_DEVICE sgrt_ff sgrt_ff_two_prod(float a, float b)
{
    float p = a * b;
    sgrt_ff r = {p, fma(a, b, -p)};
    return r;
}

SGRT_DEVICE sgrt_ff sgrt_ff_neg(sgrt_ff x)
{
    sgrt_ff r = {-x.hi, -x.lo};
    return r;
}

/** x + y, relative error at most 3 u^2 (the accurate sum, Handbook §14.2). */
SGRT_DEVICE sgrt_ff sgrt_ff_add(sgrt_ff x, sgrt_ff y)
{
    sgrt_ff s = sgrt_ff_two_sum(x.hi, y.hi), t = sgrt_ff_two_sum(x.lo, y.lo);
    s = sgrt_ff_fast(s.hi, s.lo + t.hi);
    return sgrt_ff_fast(s.hi, s.lo + t.lo);
}

SGRT_DEVICE sgrt_ff sgrt_ff_sub(sgrt_ff x, sgrt_ff y) { return sgrt_ff_add(x, sgrt_ff_neg(y)); }

/** x y, relative error at most 7 u^2; commutative bit for bit (the two
 *  cross products are added in an order that does not depend on which
 *  factor comes first). */
SGRT_DEVICE sgrt_ff sgrt_ff_mul(sgrt_ff x, sgrt_ff y)
{
    sgrt_ff p = sgrt_ff_two_prod(x.hi, y.hi);
    float c = x.hi * y.lo + x.lo * y.hi;
    return sgrt_ff_fast(p.hi, p.lo + c);
}

/** x f for a float f. */
SGRT_DEVICE sgrt_ff sgrt_ff_mul_f(sgrt_ff x, float f)
{
    sgrt_ff p = sgrt_ff_two_prod(x.hi, f);
    return sgrt_ff_fast(p.hi, p.lo + x.lo * f);
}

/** x / y to about u^2 (one correction step); y.hi != 0. */
SGRT_DEVICE sgrt_ff sgrt_ff_div(sgrt_ff x, sgrt_ff y)
{
    float q1 = x.hi / y.hi;
    sgrt_ff r = sgrt_ff_sub(x, sgrt_ff_mul_f(y, q1));
    return sgrt_ff_fast(q1, r.hi / y.hi);
}

/** The 2-D cross product p.x q.y - p.y q.x of two sheared vertices. */
SGRT_DEVICE sgrt_ff sgrt_ff_edge(sgrt_ff px, sgrt_ff py, sgrt_ff qx, sgrt_ff qy)
{
    return sgrt_ff_sub(sgrt_ff_mul(px, qy), sgrt_ff_mul(py, qx));
}

/** The watertight test re-evaluated in float-float: vertices relative to
 *  the origin exactly (two_sum), the shear without rounding it (coordinates
 *  scaled by d[kz]: X' = Q[kx] d[kz] - d[kx] Q[kz], with d scaled by a power
 *  of two so that |d[kz]| is in [1, 2)), edge functions and determinant to
 *  about u^2 of their magnitudes; t = (sum e_i Q_i[kz] / det) / d[kz] and
 *  the barycentrics rounded to float once. A determinant within 2^-40 of
 *  its magnitudes is edge-on: a miss. Returns 1 for a hit in [tmin, tmax). */
SGRT_DEVICE_NOINLINE int sgrt_intersect_exact(float3 o, float3 d, int kx, int ky, int kz, float tmin, float tmax,
                                              float3 v0, float3 v1, float3 v2, float *t, float *u, float *v)
{
    float dzr = sgrt_comp(d, kz);
    float scale = ldexp(1.0f, -ilogb(dzr));
    float dz = dzr * scale, dx = sgrt_comp(d, kx) * scale, dy = sgrt_comp(d, ky) * scale;
    float ox = sgrt_comp(o, kx), oy = sgrt_comp(o, ky), oz = sgrt_comp(o, kz);
    float3 vv[3] = {v0, v1, v2};
    sgrt_ff X[3], Y[3], Z[3];
    float mag = 0.0f, n2 = 0.0f;
    for (int i = 0; i < 3; ++i) {
        sgrt_ff qx = sgrt_ff_two_sum(sgrt_comp(vv[i], kx), -ox);
        sgrt_ff qy = sgrt_ff_two_sum(sgrt_comp(vv[i], ky), -oy);
        Z[i] = sgrt_ff_two_sum(sgrt_comp(vv[i], kz), -oz);
        X[i] = sgrt_ff_sub(sgrt_ff_mul_f(qx, dz), sgrt_ff_mul_f(Z[i], dx));
        Y[i] = sgrt_ff_sub(sgrt_ff_mul_f(qy, dz), sgrt_ff_mul_f(Z[i], dy));
        float zm = fabs(Z[i].hi * dx) + fabs(Z[i].hi * dy);
        mag = fmax(mag, fabs(qx.hi * dz) + fabs(qy.hi * dz) + zm);
        n2 += fabs(X[i].hi) + fabs(Y[i].hi);
    }
    sgrt_ff eu = sgrt_ff_edge(X[2], Y[2], X[1], Y[1]);
    sgrt_ff ev = sgrt_ff_edge(X[0], Y[0], X[2], Y[2]);
    sgrt_ff ew = sgrt_ff_edge(X[1], Y[1], X[0], Y[0]);
    if ((eu.hi < 0.0f || ev.hi < 0.0f || ew.hi < 0.0f) && (eu.hi > 0.0f || ev.hi > 0.0f || ew.hi > 0.0f))
        return 0;
    sgrt_ff det = sgrt_ff_add(sgrt_ff_add(eu, ev), ew);
    if (!(fabs(det.hi) > 0x1p-40f * mag * n2))
        return 0;
    sgrt_ff tn = sgrt_ff_add(sgrt_ff_add(sgrt_ff_mul(eu, Z[0]), sgrt_ff_mul(ev, Z[1])), sgrt_ff_mul(ew, Z[2]));
    sgrt_ff q = sgrt_ff_div(tn, det);
    float th = (q.hi + q.lo) / dzr;
    if (!(th >= tmin && th < tmax))
        return 0;
    *t = th;
    *u = ev.hi / det.hi;
    *v = ew.hi / det.hi;
    return 1;
}

/** Maximum and minimum by comparison, for operands that cannot be NaN
 *  (one instruction each on the CPU, where fmax and fmin pay for their NaN
 *  rule). In sgrt_intersect_candidate's decided branch no operand is NaN:
 *  a NaN coordinate makes an edge function NaN, which no bound decides. */
SGRT_DEVICE float sgrt_max2(float a, float b) { return a > b ? a : b; }
SGRT_DEVICE float sgrt_max3(float a, float b, float c) { return sgrt_max2(sgrt_max2(a, b), c); }
SGRT_DEVICE float sgrt_min3(float a, float b, float c)
{
    float m = a < b ? a : b;
    return m < c ? m : c;
}

/** A triangle's vertices relative to the ray's origin and sheared
 *  (header comment): a* = A - O in the permuted axes, the shear products
 *  p*, and the sheared 2-D coordinates *x, *y. */
typedef struct sgrt_ksheared {
    float ax0, ay0, bx0, by0, cx0, cy0; /**< A[kx] - O[kx], A[ky] - O[ky], ... (before the shear) */
    float az, bz, cz;                   /**< A[kz] - O[kz], ... */
    float pax, pay, pbx, pby, pcx, pcy; /**< Sx az, Sy az, ... */
    float ax, ay, bx, by, cx, cy;       /**< sheared coordinates */
    float eu, ev, ew;                   /**< edge functions */
} sgrt_ksheared;

SGRT_DEVICE_FORCEINLINE sgrt_ksheared sgrt_shear(const sgrt_kray *r, __global const float *q)
{
    sgrt_ksheared s;
    /* The permutation folded into the loads: component k of vertex i is
     * q[4 i + k] (sgrt_triangle), and the origin is permuted once per ray
     * (sgrt_kray_init): no vertex is permuted in registers, the same
     * differences as (V - O)[k] (docs/exactness.md "Cost"). */
    int kx = r->kx, ky = r->ky, kz = r->kz;
    s.az = q[kz] - r->okz;
    s.bz = q[4 + kz] - r->okz;
    s.cz = q[8 + kz] - r->okz;
    s.ax0 = q[kx] - r->okx;
    s.ay0 = q[ky] - r->oky;
    s.bx0 = q[4 + kx] - r->okx;
    s.by0 = q[4 + ky] - r->oky;
    s.cx0 = q[8 + kx] - r->okx;
    s.cy0 = q[8 + ky] - r->oky;
    s.pax = r->sx * s.az;
    s.pay = r->sy * s.az;
    s.pbx = r->sx * s.bz;
    s.pby = r->sy * s.bz;
    s.pcx = r->sx * s.cz;
    s.pcy = r->sy * s.cz;
    s.ax = s.ax0 - s.pax;
    s.ay = s.ay0 - s.pay;
    s.bx = s.bx0 - s.pbx;
    s.by = s.by0 - s.pby;
    s.cx = s.cx0 - s.pcx;
    s.cy = s.cy0 - s.pcy;
    s.eu = s.cx * s.by - s.cy * s.bx;
    s.ev = s.ax * s.cy - s.ay * s.cx;
    s.ew = s.bx * s.ay - s.by * s.ax;
    return s;
}

/** The test of a triangle that the early out keeps (sgrt_intersect): the
 *  per-edge bounds, t and its error bound, the exact re-evaluation where
 *  they leave it undecided. Out of line and from the vertices again (the
 *  same operations, so the same values): the early out, which rejects
 *  nearly every triangle a traversal tests, then keeps its few values in
 *  registers instead of spilling those this part needs (docs/exactness.md
 *  "Cost"). */
SGRT_DEVICE_NOINLINE int sgrt_intersect_candidate(const sgrt_kray *r, __global const float *q, float *t, float *u,
                                                  float *v SGRT_CTR_PARAM)
{
    sgrt_ksheared s = sgrt_shear(r, q);
    float3 v0 = vload3(0, q), v1 = vload3(0, q + 4), v2 = vload3(0, q + 8);
    float ax = s.ax, ay = s.ay, bx = s.bx, by = s.by, cx = s.cx, cy = s.cy, az = s.az, bz = s.bz, cz = s.cz;
    float eu = s.eu, ev = s.ev, ew = s.ew;
    /* Per-edge bounds from each vertex's magnitudes. */
    float max_ = fabs(s.ax0) + fabs(s.pax), may = fabs(s.ay0) + fabs(s.pay);
    float mbx = fabs(s.bx0) + fabs(s.pbx), mby = fabs(s.by0) + fabs(s.pby);
    float mcx = fabs(s.cx0) + fabs(s.pcx), mcy = fabs(s.cy0) + fabs(s.pcy);
    float mm = sgrt_max3(sgrt_max2(max_, may), sgrt_max2(mbx, mby), sgrt_max2(mcx, mcy));
    float nn = ((fabs(ax) + fabs(ay)) + (fabs(bx) + fabs(by))) + (fabs(cx) + fabs(cy));
    float bn = r->eps_n * nn + r->eps_0;
    float se; /* an upper bound of the three edges' bounds' sum */
    if ((eu > bn && ev > bn && ew > bn) || (eu < -bn && ev < -bn && ew < -bn)) {
        /* Inside, decided by the early out's bound of this triangle, which
         * bounds every edge (header comment): no per-edge bound needed. */
        se = 3.0f * bn;
    } else {
        float tu = 0x1p-21f * (((fabs(cx) * mby + fabs(by) * mcx) + fabs(cy) * mbx) + fabs(bx) * mcy) + r->eps_0;
        float tv = 0x1p-21f * (((fabs(ax) * mcy + fabs(cy) * max_) + fabs(ay) * mcx) + fabs(cx) * may) + r->eps_0;
        float tw = 0x1p-21f * (((fabs(bx) * may + fabs(ay) * mbx) + fabs(by) * max_) + fabs(ax) * mby) + r->eps_0;
        int pos = eu > tu && ev > tv && ew > tw, neg = eu < -tu && ev < -tv && ew < -tw;
        if (!pos && !neg) {
            int out = (eu < -tu || ev < -tv || ew < -tw) && (eu > tu || ev > tv || ew > tw);
            if (out)
                return 0;
            SGRT_COUNT(exact, 1);
            return sgrt_intersect_exact(r->org, r->dir, r->kx, r->ky, r->kz, r->tmin, r->tmax, v0, v1, v2, t, u, v);
        }
        se = (tu + tv) + tw;
    }
    float det = eu + ev + ew;
    float tt = (eu * az + ev * bz + ew * cz) * r->sz;
    float rcp = 1.0f / det;
    float th = tt * rcp;
    /* Error bound of th (docs/exactness.md). th d[kz] is the depth, at the
     * ray, of the plane through the float vertices (x, y, z) with the
     * edge functions' product roundings (rho, at most 2.0002 u of the
     * products) on top. Moving the vertices by at most Delta = 4.001 u of
     * the largest magnitude moves that depth by at most the plane's slope
     * (|gx| + |gy|) / |det| times Delta (first order; doubled, as the
     * bounds are below a quarter of |det|); the product roundings move the
     * barycentrics, which sum to 1, by at most rho / |det| each, times the
     * depth spread zs; the depths' and the sum's roundings add 16 u of the
     * largest |depth|; th's own rounding 4 u of it. A hit outside
     * [tmin, tmax) by more than that is a miss. Otherwise th is kept when
     * the bound is at most 2^-17 |th| and th is beyond tmin by more than
     * it, else re-evaluated. tmax is compared with th as it is: during a
     * closest-hit search it is the t of the best hit so far, both are
     * within 2^-17 of their exact values, and a structure that tests a
     * triangle again (the SG's references in several cells) finds the same
     * th, which must not count as nearer. */
    float gx = (az * (by - cy) + bz * (cy - ay)) + cz * (ay - by);
    float gy = (az * (cx - bx) + bz * (ax - cx)) + cz * (bx - ax);
    float rho = 0x1.1p-23f * (((fabs(cx * by) + fabs(cy * bx)) + (fabs(ax * cy) + fabs(ay * cx))) +
                              (fabs(bx * ay) + fabs(by * ax)));
    float zs = sgrt_max3(az, bz, cz) - sgrt_min3(az, bz, cz);
    float zm = sgrt_max3(fabs(az), fabs(bz), fabs(cz));
    float adet = fabs(det);
    float err = (2.0f * (fabs(gx) + fabs(gy)) * (0x1.1p-22f * mm) + 2.5f * rho * zs) / adet + 0x1p-20f * zm;
    float terr = err * fabs(r->sz) + 0x1p-22f * fabs(th), lo = th - terr, hi = th + terr;
    if (se < 0.25f * adet && (hi < r->tmin || lo >= r->tmax))
        return 0; /* outside the interval whatever the rounding */
    if (!(se < 0.25f * adet && terr <= 0x1p-17f * fabs(th) && lo >= r->tmin)) {
        SGRT_COUNT(exact, 1);
        return sgrt_intersect_exact(r->org, r->dir, r->kx, r->ky, r->kz, r->tmin, r->tmax, v0, v1, v2, t, u, v);
    }
    if (!(th < r->tmax))
        return 0;
    *t = th;
    *u = ev * rcp;
    *v = ew * rcp;
    return 1;
}

/** Test one triangle against the ray's current interval [tmin, tmax).
 *  Returns 1 and sets *t, *u, *v (barycentrics of v1, v2) on a hit. The
 *  early out (header comment) here, the rest in sgrt_intersect_candidate. */
SGRT_DEVICE int sgrt_intersect(const sgrt_kray *r, __global const float *q, float *t, float *u,
                               float *v SGRT_CTR_PARAM)
{
    sgrt_ksheared s = sgrt_shear(r, q);
    /* Outside when the smallest edge function is below -bound and the
     * largest above it: first the ray's loose bound, then, for signs that
     * differ (smallest < 0 < largest), the bound from the triangle's own
     * coordinates. fmin and fmax skip a NaN as the comparisons of the
     * paper do. */
    float mn = fmin(fmin(s.eu, s.ev), s.ew), mx = fmax(fmax(s.eu, s.ev), s.ew);
    if (mn < -r->eps_loose && mx > r->eps_loose)
        return 0;
    if (mn < 0.0f && mx > 0.0f) {
        float n = ((fabs(s.ax) + fabs(s.ay)) + (fabs(s.bx) + fabs(s.by))) + (fabs(s.cx) + fabs(s.cy));
        float bound = r->eps_n * n + r->eps_0;
        if (mn < -bound && mx > bound)
            return 0;
    }
    return sgrt_intersect_candidate(r, q, t, u, v SGRT_CTR_ARG);
}

/** Load triangle `id` from the triangle buffer and test it. */
SGRT_DEVICE int sgrt_intersect_id(const sgrt_kray *r, __global const sgrt_triangle *tris, uint id,
                                  float *t, float *u, float *v SGRT_CTR_PARAM)
{
    return sgrt_intersect(r, (__global const float *)(tris + id), t, u, v SGRT_CTR_ARG);
}

/** Test triangle `id` and, on a hit nearer than the ray's tmax, record it:
 *  shrink tmax and fill *hit. The leaf step every traversal shares. */
SGRT_DEVICE int sgrt_test_prim(sgrt_kray *r, __global const sgrt_triangle *tris, uint id,
                               sgrt_hit *hit SGRT_CTR_PARAM)
{
    float t, u, v;
    if (!sgrt_intersect_id(r, tris, id, &t, &u, &v SGRT_CTR_ARG))
        return 0;
    r->tmax = t;
    hit->t = t;
    hit->prim = id;
    hit->u = u;
    hit->v = v;
    return 1;
}

#endif
