/* sg_bounds.c — SG-B, the Splitted Grid with every cell bounded on all
 * three axes (sgrt/layout.h "SG-B layout", kernels/accel_sgb.h): the
 * quantisation of the cell boxes and the bounded SAH. The recursion, the
 * distribution of the references and the merge are the SG's (sg.c,
 * sg_split.c). */
#include <math.h>
#include <string.h>

#include "accel/sg_internal.h"

/* ---- quantised boxes ----------------------------------------------------
 * Why a decoded box holds the box it was made from (outward rounding).
 * Let bound(q) = sgrt_qbox_bound(o, q, s) = o + (float)q * s in float with
 * s = 2^(e - 127) > 0, the function the kernels evaluate on the same
 * inputs (sgrt/layout.h; contraction off on both sides, so the same two
 * roundings and the same float).
 *  (1) bound is non-decreasing in q: (float)q is exact for q <= 255, a
 *      float product with a positive factor and a float sum are monotone
 *      in each operand (round to nearest is monotone).
 *  (2) bound(0) = o + 0 = o = f.lo[k] <= b.lo[k], since the box b lies in
 *      the frame's box f (sgb_qframe's origin is f.lo).
 *  (3) bound(255) >= f.hi[k] >= b.hi[k]: sgb_qframe raises e until it
 *      holds; it ends at e = 254 at the latest, where 255 * 2^127
 *      overflows to +inf and bound(255) = +inf.
 * sgb_qbox_encode takes qlo = the largest q with bound(q) <= b.lo[k] and
 * qhi = the smallest q with bound(q) >= b.hi[k]; by (1) to (3) both exist
 * in 0..255 (q = 0 and q = 255 qualify), and it checks the inequality on
 * the final floats before it returns, so the decoded interval
 * [bound(qlo), bound(qhi)] contains [b.lo[k], b.hi[k]] on every axis. The
 * kernels test the decoded box with the SG family's widened slab test
 * (kernels/sg_common.h), which only grows the interval further, so a ray
 * that meets a reference's box inside a cell is never culled by the
 * cell's box. tests/unit/test_sgb_build.c checks both the inequality and
 * the tightness (the next step in would cut the box) on random boxes and
 * on every box of built trees. */

void sgb_qframe(const geom_box *f, float origin[3], uint32_t *exps)
{
    *exps = 0;
    for (int k = 0; k < 3; ++k) {
        origin[k] = f->lo[k];
        double ext = (double)f->hi[k] - (double)f->lo[k];
        int e = 1;
        if (ext > 0.0) {
            e = ilogb(ext / (double)SGRT_QBOX_MAX) + 127;
            e = e < 1 ? 1 : (e > 254 ? 254 : e);
        }
        while (e > 1 && sgrt_qbox_bound(origin[k], SGRT_QBOX_MAX, sgrt_qbox_scale((uint32_t)(e - 1), 0)) >= f->hi[k])
            --e;
        while (e < 254 && sgrt_qbox_bound(origin[k], SGRT_QBOX_MAX, sgrt_qbox_scale((uint32_t)e, 0)) < f->hi[k])
            ++e;
        *exps |= (uint32_t)e << (8 * k);
    }
}

void sgb_qbox_encode(const float origin[3], uint32_t exps, const geom_box *b, uint8_t q[SGRT_QBOX_BYTES])
{
    for (uint32_t k = 0; k < 3; ++k) {
        float o = origin[k], s = sgrt_qbox_scale(exps, k);
        double ul = floor(((double)b->lo[k] - (double)o) / (double)s);
        double uh = ceil(((double)b->hi[k] - (double)o) / (double)s);
        uint32_t lo = ul <= 0.0 ? 0u : (ul >= SGRT_QBOX_MAX ? SGRT_QBOX_MAX : (uint32_t)ul);
        uint32_t hi = uh <= 0.0 ? 0u : (uh >= SGRT_QBOX_MAX ? SGRT_QBOX_MAX : (uint32_t)uh);
        /* the estimates in double, then the float bounds decide */
        while (lo > 0 && sgrt_qbox_bound(o, lo, s) > b->lo[k])
            --lo;
        while (lo < SGRT_QBOX_MAX && sgrt_qbox_bound(o, lo + 1, s) <= b->lo[k])
            ++lo;
        while (hi < SGRT_QBOX_MAX && sgrt_qbox_bound(o, hi, s) < b->hi[k])
            ++hi;
        while (hi > 0 && sgrt_qbox_bound(o, hi - 1, s) >= b->hi[k])
            --hi;
        q[k] = (uint8_t)lo;
        q[3 + k] = (uint8_t)hi;
    }
}

void sgb_qbox_decode(const float origin[3], uint32_t exps, const uint8_t q[SGRT_QBOX_BYTES], geom_box *out)
{
    for (uint32_t k = 0; k < 3; ++k) {
        float s = sgrt_qbox_scale(exps, k);
        out->lo[k] = sgrt_qbox_bound(origin[k], q[k], s);
        out->hi[k] = sgrt_qbox_bound(origin[k], q[3 + k], s);
    }
}

/* ---- the bounded SAH ----------------------------------------------------
 * cost(split) = r T + I * sum_i (A(B_i) / A) n_i, with n_i the references
 * of cell i (duplicates included, as the SG's SAH counts them) and B_i the
 * union of their boxes cut to the cell's slab along the split axis: the
 * box the cell will get. A is the area of the node's box, itself bounded
 * (sg.c hands a child the box of its references), so that the recursion's
 * probabilities are those of a ray that passed the parent's box test. A
 * leaf costs I n. The constants: T = --cost-t, I = --cost-i (defaults in
 * host/accel/accel.c; docs/design.md §3). Before the split the references
 * are not yet clipped to the cells, so B_i is the union of their unclipped
 * boxes cut to the slab on one axis: an overestimate for triangles that
 * span several cells. */
int sgb_choose_split(sg_ctx *c, const sg_ref *refs, uint32_t n, const geom_box *box, sg_split *out)
{
    enum { R = SGRT_SG_MAX_RES };
    float p0[3], p1[3], pad[3];
    int ok[3];
    for (int k = 0; k < 3; ++k)
        ok[k] = sg_axis_planes(refs, n, k, &p0[k], &p1[k], &pad[k]);
    uint32_t rmax = c->params.resolution;
    double A = geom_box_area(box);
    double T = c->params.cost_traversal, I = c->params.cost_intersect;
    double best = I * (double)n;
    int found = 0;
    static _Thread_local geom_box cell[R + 1][R];
    static _Thread_local uint32_t cnt[R + 1][R];
    static _Thread_local float bnd[R + 1][R + 1];
    for (int k = 0; k < 3; ++k) {
        if (!ok[k] || !sg_wide_enough(p0[k], p1[k], pad[k], 2))
            continue;
        for (uint32_t r = 2; r <= rmax; ++r)
            for (uint32_t j = 0; j < r; ++j) {
                geom_box_empty(&cell[r][j]);
                cnt[r][j] = 0;
                bnd[r][j] = sg_boundary(p0[k], p1[k], r, j);
                bnd[r][j + 1] = sg_boundary(p0[k], p1[k], r, j + 1);
            }
        double span = (double)p1[k] - (double)p0[k];
        for (uint32_t i = 0; i < n; ++i) {
            const geom_box *rb = &refs[i].box;
            double ulo = ((double)rb->lo[k] - pad[k] - p0[k]) / span;
            double uhi = ((double)rb->hi[k] + pad[k] - p0[k]) / span;
            for (uint32_t r = 2; r <= rmax; ++r) {
                double a = ulo * r, b = uhi * r;
                uint32_t ca = a <= 0.0 ? 0u : (a >= r - 1 ? r - 1 : (uint32_t)a);
                uint32_t cb = b <= 0.0 ? 0u : (b >= r - 1 ? r - 1 : (uint32_t)b);
                for (uint32_t j = ca; j <= cb; ++j) {
                    geom_box x = *rb;
                    x.lo[k] = x.lo[k] > bnd[r][j] ? x.lo[k] : bnd[r][j];
                    x.hi[k] = x.hi[k] < bnd[r][j + 1] ? x.hi[k] : bnd[r][j + 1];
                    if (x.lo[k] > x.hi[k])
                        x.lo[k] = x.hi[k];
                    geom_box_grow(&cell[r][j], &x);
                    cnt[r][j]++;
                }
            }
        }
        for (uint32_t r = 2; r <= rmax; ++r) {
            if (!sg_wide_enough(p0[k], p1[k], pad[k], r))
                break;
            double sum = 0.0;
            for (uint32_t j = 0; j < r; ++j)
                if (cnt[r][j])
                    sum += (A > 0.0 ? geom_box_area(&cell[r][j]) / A : 1.0 / r) * (double)cnt[r][j];
            double cost = (double)r * T + I * sum;
            if (cost < best) {
                best = cost;
                *out = (sg_split){(uint32_t)k, r, p0[k], p1[k], pad[k]};
                found = 1;
            }
        }
    }
    return found;
}
