/* ilsg_q.c — ILSG-Q, the Implicit Loose Splitted Grid with a few bytes per
 * node (docs/ilsg.md "ILSG-Q"; layout: "ILSG-Q" in the ILSG layout of
 * sgrt/layout.h; traversal: kernels/accel_ilsg.h with SGRT_ILSG_QBOX).
 *
 * The pure ILSG's boxes are kd cells of midpoints widened by the largest
 * reach of a size class. ILSG-Q keeps its trees, triangle order, pivots and
 * header (sgrt_build_ilsg builds them the same way for both) and adds one
 * 16-byte record per inner node: the two children's tight boxes (the
 * extent of every vertex below the child, the pivot included in the right
 * child, whose entry tests it), quantised with 8 bits per plane inside the
 * node's own decoded box D, the box the kernel tested the node with (a
 * class root's: its loose box, midpoint box -/+ reach, the ILSG's floats;
 * every other node's: decoded from its parent's record). The record of
 * the node with heap number h in its class tree is records[base + h], the
 * class's base in the bits of its record's lo.w. This file fills the
 * records once the order is final, in two walks of every class tree: the
 * first recovers each node's midpoint box as the kernel does and keeps the
 * tight boxes of its children per heap slot, the second encodes from the
 * root down, each node in the frame its parent's record gave it. (A first
 * version framed every node by its loose box L instead, which needs no
 * chain; with one size class L is at least twice the largest reach wide,
 * the floor's on crytek-sponza, and that version tested many more
 * triangles there: docs/experiments.md "ILSG-Q".)
 *
 * Why a decoded box holds every vertex below its child (no triangle is
 * missed: the traversal enters a child exactly when the ray meets its
 * decoded box, box.h's test has no false misses, and the ILSG's argument
 * of host/accel/ilsg.c carries over with the decoded box in place of the
 * loose one). By induction from the root: a class root's D is its loose
 * box L0, which holds every vertex of the class on every device (the
 * ILSG's proof, flush-to-zero devices included). Let a node N's D (as the
 * device computes it) hold every vertex below N; fix an axis k, a child C
 * with tight bounds [b.lo, b.hi] (floats: minimum and maximum vertex
 * coordinates) and the record's scale s = 2^(e - 127) (e in 1 .. 254; or
 * e = 0, s = 0). The kernel evaluates lo(q) = fl(D.lo + fl(q s)) and
 * hi(q) = fl(D.hi + fl(q (-s))) (sgrt_ilsgq_bounds; q s is exact: an
 * integer of 8 bits times a power of two, or an overflow to infinity,
 * which the check below rejects).
 *  (1) q = 0: lo(0) = D.lo and hi(0) = D.hi exactly (0 s = +-0, and x +
 *      +-0 = x for every x, -0 giving +0), which hold every vertex of N,
 *      so of C, by the hypothesis. A code 0 is always correct.
 *  (2) q > 0 is stored only when the host's floats give lo(q) <= b.lo - P
 *      (resp. hi(q) >= b.hi + P), compared in double, with P = 2^-14 M +
 *      2^-114 and M = max(|L0.lo_k|, |L0.hi_k|) over the class root's
 *      loose box (every decoded bound of the class lies in L0: a decoded
 *      bound never leaves its frame, by (1) and monotonicity). The builder
 *      looks for the largest such q: bound(q) is monotone in q (a float
 *      product by a positive factor and a float sum are monotone), so the
 *      search of ilsgq_code ends at it.
 *  (3) Devices with IEEE single precision and no flush-to-zero compute L0
 *      with the host's floats (the ILSG's midpoints and widening are
 *      correctly rounded operations on the same inputs, contraction off on
 *      both sides), hence every D and lo(q), hi(q) down the chain: the
 *      decoded box holds [b.lo, b.hi] since P >= 0.
 *  (4) Flush-to-zero devices: a midpoint there differs from the host's by
 *      less than 2^-124 (three flushed subnormals), and the device's L0'
 *      satisfies |L0' - L0| <= 2^-124 + 2^-23 M + 2^-126 (the device's
 *      rounding or flush, 2^-24 M or 2^-126, and the host's rounding). One
 *      level of decoding adds at most |D' - D| + 2^-24 |D' + q s| + 2^-126
 *      + 2^-24 |D + q s| <= |D' - D| + 2^-23 M (1 + 2^-22) + 2^-126 (both
 *      sums lie in L0 up to a rounding), so at depth d <= 64 (the deepest
 *      tree the builder accepts) |lo'(q) - lo(q)| <= 65 (2^-22 M + 2^-123)
 *      < 2^-15 M + 2^-116 < P; likewise for hi. So lo'(q) < lo(q) + P <=
 *      b.lo, and the induction goes on with the device's D'.
 * tests/unit/test_ilsg_build.c walks every tree in host floats as the
 * kernel does and checks that every vertex lies in the decoded box of
 * every node on its root path; it fails when the codes are rounded inwards
 * by one step. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/geometry.h"
#include "accel/ilsg_internal.h"
#include "util/error.h"
#include "util/fault.h"

uint64_t ilsgq_slots(uint32_t n, uint32_t leaf, uint64_t h)
{
    if (n <= leaf)
        return 0;
    uint32_t left = sgrt_ilsg_left(n, leaf);
    uint64_t l = ilsgq_slots(left, leaf, 2u * h + 1u), r = ilsgq_slots(n - left - 1u, leaf, 2u * h + 2u);
    uint64_t m = h + 1u;
    m = l > m ? l : m;
    return r > m ? r : m;
}

/* The scale exponent for the extent of [llo, lhi] and codes up to qmax:
 * the smallest e with qmax 2^(e - 127) >= the extent, 0 (no scale) for an
 * empty, flat or infinite extent. */
static uint32_t ilsgq_exponent(float llo, float lhi, uint32_t qmax)
{
    double ext = (double)lhi - (double)llo;
    if (!(ext > 0.0) || !isfinite(ext))
        return 0u;
    int e = ilogb(ext / (double)qmax) + 127;
    if (ldexp((double)qmax, e - 127) < ext)
        ++e;
    return (uint32_t)(e < 1 ? 1 : (e > 254 ? 254 : e));
}

/* The largest code q <= qmax whose bound sgrt_qbox_bound(o, q, s) lies at
 * or below target (at or above it when `up`), or 0 (proof (1), (2) above). */
static uint32_t ilsgq_code(float o, float s, double target, int up, uint32_t qmax)
{
    if (s == 0.0f)
        return 0u;
    double est = up ? ((double)o - target) / (double)s : (target - (double)o) / (double)s;
    uint32_t q = !(est > 0.0) ? 0u : (est >= (double)qmax ? qmax : (uint32_t)est);
    float step = up ? -s : s;
#define ILSGQ_OK(q) ((q) == 0u || (up ? (double)sgrt_qbox_bound(o, (q), step) >= target \
                                      : (double)sgrt_qbox_bound(o, (q), step) <= target))
    while (q > 0u && !ILSGQ_OK(q))
        --q;
    while (q < qmax && ILSGQ_OK(q + 1u))
        ++q;
#undef ILSGQ_OK
    return q;
}

/** The walk's shared state (one class at a time). */
typedef struct ilsgq_ctx {
    const ilsg_item *items;
    const geom_box *box; /**< by scene id */
    uint32_t leaf;
    float reach[3];
    double pad[3];       /**< P per axis (proof (2)) */
    sgrt_uint4 *rec;     /**< this class's records (base applied) */
    geom_box *tight;     /**< per slot h: the tight boxes of its children at 2h, 2h + 1 */
} ilsgq_ctx;

/* The 16-bit decoded box of tight box t in frame d (the figure of sgrt
 * info only: what 16-bit codes would give; not stored). */
static geom_box ilsgq_q16(const ilsgq_ctx *c, const geom_box *d, const geom_box *t)
{
    geom_box q;
    for (int k = 0; k < 3; ++k) {
        float s = sgrt_qbox_scale(ilsgq_exponent(d->lo[k], d->hi[k], 65535u), 0u);
        q.lo[k] = sgrt_qbox_bound(d->lo[k], ilsgq_code(d->lo[k], s, (double)t->lo[k] - c->pad[k], 0, 65535u), s);
        q.hi[k] = sgrt_qbox_bound(d->hi[k], ilsgq_code(d->hi[k], s, (double)t->hi[k] + c->pad[k], 1, 65535u), -s);
    }
    return q;
}

/* Encode the record of a node with frame [flo, fhi] (its decoded box) for
 * its children's tight boxes t[0] (left), t[1] (right); their decoded
 * boxes in dc. */
static void ilsgq_encode(const ilsgq_ctx *c, const float flo[3], const float fhi[3], const geom_box t[2],
                         sgrt_uint4 *out, geom_box dc[2])
{
    uint8_t b[SGRT_ILSGQ_RECORD_BYTES] = {0};
    uint32_t exps = 0;
    for (uint32_t k = 0; k < 3; ++k)
        exps |= ilsgq_exponent(flo[k], fhi[k], SGRT_QBOX_MAX) << (8u * k);
    for (uint32_t ch = 0; ch < 2; ++ch)
        for (uint32_t k = 0; k < 3; ++k) {
            float s = sgrt_qbox_scale(exps, k);
            b[6u * ch + k] = (uint8_t)ilsgq_code(flo[k], s, (double)t[ch].lo[k] - c->pad[k], 0, SGRT_QBOX_MAX);
            b[6u * ch + 3u + k] =
                (uint8_t)ilsgq_code(fhi[k], s, (double)t[ch].hi[k] + c->pad[k], 1, SGRT_QBOX_MAX);
        }
    b[12] = (uint8_t)(exps & 0xFFu);
    b[13] = (uint8_t)((exps >> 8) & 0xFFu);
    b[14] = (uint8_t)((exps >> 16) & 0xFFu);
    uint32_t w[4];
    for (int i = 0; i < 4; ++i)
        w[i] = (uint32_t)b[4 * i] | (uint32_t)b[4 * i + 1] << 8 | (uint32_t)b[4 * i + 2] << 16 |
               (uint32_t)b[4 * i + 3] << 24;
    *out = (sgrt_uint4){w[0], w[1], w[2], w[3]};
    for (uint32_t ch = 0; ch < 2; ++ch)
        for (uint32_t k = 0; k < 3; ++k)
            sgrt_ilsgq_bounds(flo[k], fhi[k], *out, ch, k, &dc[ch].lo[k], &dc[ch].hi[k]);
}

/* Walk 1: the node over [b, e) with midpoint box (lo, hi) and heap number
 * h keeps its children's tight boxes and adds their areas, tight and ILSG
 * loose (midpoint box -/+ reach); returns its tight box. */
static geom_box ilsgq_node(const ilsgq_ctx *c, uint32_t b, uint32_t e, const float lo[3], const float hi[3],
                           uint64_t h, ilsgq_figures *f)
{
    geom_box t;
    geom_box_empty(&t);
    if (e - b <= c->leaf) {
        for (uint32_t i = b; i < e; ++i)
            geom_box_grow(&t, &c->box[c->items[i].id]);
        return t;
    }
    uint32_t m = b + sgrt_ilsg_left(e - b, c->leaf);
    uint32_t axis = sgrt_ilsg_axis(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    float s = c->items[m].c[axis];
    float lhi[3] = {hi[0], hi[1], hi[2]}, rlo[3] = {lo[0], lo[1], lo[2]};
    lhi[axis] = s;
    rlo[axis] = s;
    geom_box ch[2];
    ilsgq_figures fl = {0}, fr = {0};
    if (e - b > ILSG_TASK_CUTOFF) {
#pragma omp task shared(ch, fl) firstprivate(b, m, h)
        ch[0] = ilsgq_node(c, b, m, lo, lhi, 2u * h + 1u, &fl);
        ch[1] = ilsgq_node(c, m + 1u, e, rlo, hi, 2u * h + 2u, &fr);
#pragma omp taskwait
    } else {
        ch[0] = ilsgq_node(c, b, m, lo, lhi, 2u * h + 1u, &fl);
        ch[1] = ilsgq_node(c, m + 1u, e, rlo, hi, 2u * h + 2u, &fr);
    }
    geom_box_grow(&ch[1], &c->box[c->items[m].id]); /* the right child's entry tests the pivot */
    c->tight[2u * h] = ch[0];
    c->tight[2u * h + 1u] = ch[1];
    for (int i = 0; i < 2; ++i) {
        geom_box pure;
        for (int k = 0; k < 3; ++k) {
            pure.lo[k] = (i ? rlo[k] : lo[k]) - c->reach[k];
            pure.hi[k] = (i ? hi[k] : lhi[k]) + c->reach[k];
        }
        f->area_tight += geom_box_area(&ch[i]);
        f->area_pure += geom_box_area(&pure);
    }
    f->area_tight += fl.area_tight + fr.area_tight;
    f->area_pure += fl.area_pure + fr.area_pure;
    t = ch[0];
    geom_box_grow(&t, &ch[1]);
    return t;
}

/* Walk 2: the record of the node of n triangles with heap number h and
 * decoded box d (d16: what 16-bit codes would have decoded, for the
 * figures), then its children's, from the root down. */
static void ilsgq_chain(const ilsgq_ctx *c, uint32_t n, uint64_t h, const geom_box *d, const geom_box *d16,
                        ilsgq_figures *f)
{
    if (n <= c->leaf)
        return;
    uint32_t left = sgrt_ilsg_left(n, c->leaf);
    geom_box dc[2], dc16[2];
    ilsgq_encode(c, d->lo, d->hi, &c->tight[2u * h], &c->rec[h], dc);
    for (int i = 0; i < 2; ++i) {
        dc16[i] = ilsgq_q16(c, d16, &c->tight[2u * h + (uint64_t)i]);
        f->area_q8 += geom_box_area(&dc[i]);
        f->area_q16 += geom_box_area(&dc16[i]);
    }
    ilsgq_figures fl = {0}, fr = {0};
    if (n > ILSG_TASK_CUTOFF) {
#pragma omp task shared(dc, dc16, fl) firstprivate(h, left)
        ilsgq_chain(c, left, 2u * h + 1u, &dc[0], &dc16[0], &fl);
        ilsgq_chain(c, n - left - 1u, 2u * h + 2u, &dc[1], &dc16[1], &fr);
#pragma omp taskwait
    } else {
        ilsgq_chain(c, left, 2u * h + 1u, &dc[0], &dc16[0], &fl);
        ilsgq_chain(c, n - left - 1u, 2u * h + 2u, &dc[1], &dc16[1], &fr);
    }
    f->area_q8 += fl.area_q8 + fr.area_q8;
    f->area_q16 += fl.area_q16 + fr.area_q16;
}

sgrt_status ilsgq_build(const ilsg_item *items, const geom_box *box, uint32_t leaf, sgrt_ilsg_class *cls,
                        uint32_t ncls, int threads, sgrt_uint4 **out, uint64_t *count, ilsgq_figures *fig)
{
    uint64_t total = 0, base[SGRT_ILSG_MAX_CLASSES];
    for (uint32_t k = 0; k < ncls; ++k) {
        base[k] = total;
        total += ilsgq_slots(cls[k].range.y, leaf, 0u);
    }
    if (total > UINT32_MAX || total > SIZE_MAX / (2u * sizeof(geom_box)))
        return sgrt_fail(SGRT_ERR_LIMIT, "ilsg-q: %llu node records, above the 32-bit record index",
                         (unsigned long long)total);
    /* at least one slot: a buffer is never empty (every class a leaf) */
    uint64_t slots = total ? total : 1u;
    sgrt_uint4 *rec = sgrt_fault_calloc((size_t)slots, SGRT_ILSGQ_RECORD_BYTES);
    geom_box *tight = sgrt_fault_malloc((size_t)slots * 2u * sizeof *tight);
    if (!rec || !tight) {
        free(rec);
        free(tight);
        return sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "ilsg-q: out of memory for %llu node records",
                         (unsigned long long)total);
    }
    memset(fig, 0, sizeof *fig);
    ilsgq_figures part[SGRT_ILSG_MAX_CLASSES];
    memset(part, 0, sizeof part);
    ilsgq_ctx ctx[SGRT_ILSG_MAX_CLASSES];
    geom_box root[SGRT_ILSG_MAX_CLASSES]; /* the class roots' loose boxes: the first frames */
    for (uint32_t k = 0; k < ncls; ++k) {
        uint32_t b32 = (uint32_t)base[k];
        memcpy(&cls[k].lo.w, &b32, sizeof b32); /* the class's first record (layout.h) */
        const float lo[3] = {cls[k].lo.x, cls[k].lo.y, cls[k].lo.z}, hi[3] = {cls[k].hi.x, cls[k].hi.y, cls[k].hi.z};
        ilsgq_ctx *c = &ctx[k];
        *c = (ilsgq_ctx){items,        box, leaf, {cls[k].reach.x, cls[k].reach.y, cls[k].reach.z}, {0, 0, 0},
                         rec + base[k], tight + 2u * base[k]};
        for (int a = 0; a < 3; ++a) {
            root[k].lo[a] = lo[a] - c->reach[a]; /* the kernel's floats */
            root[k].hi[a] = hi[a] + c->reach[a];
            double m = fmax(fabs((double)root[k].lo[a]), fabs((double)root[k].hi[a]));
            c->pad[a] = m * ldexp(1.0, -14) + ldexp(1.0, -114); /* P of the proof, (2) and (4) */
        }
    }
#pragma omp parallel num_threads(threads)
#pragma omp single
    {
        for (uint32_t k = 0; k < ncls; ++k) {
            if (cls[k].range.y <= leaf)
                continue;
#pragma omp task firstprivate(k)
            {
                const float lo[3] = {cls[k].lo.x, cls[k].lo.y, cls[k].lo.z};
                const float hi[3] = {cls[k].hi.x, cls[k].hi.y, cls[k].hi.z};
                (void)ilsgq_node(&ctx[k], cls[k].range.x, cls[k].range.x + cls[k].range.y, lo, hi, 0u, &part[k]);
            }
        }
#pragma omp taskwait
        for (uint32_t k = 0; k < ncls; ++k) {
            if (cls[k].range.y <= leaf)
                continue;
#pragma omp task firstprivate(k)
            ilsgq_chain(&ctx[k], cls[k].range.y, 0u, &root[k], &root[k], &part[k]);
        }
    }
    free(tight);
    for (uint32_t k = 0; k < ncls; ++k) {
        fig->area_tight += part[k].area_tight;
        fig->area_pure += part[k].area_pure;
        fig->area_q8 += part[k].area_q8;
        fig->area_q16 += part[k].area_q16;
    }
    *out = rec;
    *count = slots;
    return SGRT_OK;
}
