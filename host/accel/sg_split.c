/* sg_split.c — where a Splitted Grid node splits (bounding planes, axis and
 * resolution; seed slides "Uniform construction algorithm" and "SAH
 * construction algorithm") and how SG distributes its references. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/sg_internal.h"
#include "util/error.h"
#include "util/fault.h"

/* Planes along axis k: the references' extent grown by the pad. Returns 0
 * when the axis has no extent (all references in one plane). */
static int axis_planes(const sg_ref *refs, uint32_t n, int k, float *p0, float *p1, float *pad)
{
    float lo = INFINITY, hi = -INFINITY;
    for (uint32_t i = 0; i < n; ++i) {
        lo = refs[i].box.lo[k] < lo ? refs[i].box.lo[k] : lo;
        hi = refs[i].box.hi[k] > hi ? refs[i].box.hi[k] : hi;
    }
    if (!(hi > lo))
        return 0;
    *pad = sg_pad(lo, hi);
    *p0 = lo - *pad;
    *p1 = hi + *pad;
    return 1;
}

/* Cells of r along an axis are wide enough to be split into. */
static int wide_enough(float p0, float p1, float pad, uint32_t r)
{
    return (p1 - p0) / (float)r >= SG_MIN_CELL_PADS * pad;
}

int sg_choose_split(sg_ctx *c, const sg_ref *refs, uint32_t n, const geom_box *box, uint32_t depth,
                    sg_split *out)
{
    float p0[3], p1[3], pad[3];
    int ok[3];
    for (int k = 0; k < 3; ++k)
        ok[k] = axis_planes(refs, n, k, &p0[k], &p1[k], &pad[k]);
    uint32_t rmax = c->params.resolution;
    if (!c->sah) {
        for (uint32_t j = 0; j < 3; ++j) {
            uint32_t k = (depth + j) % 3;
            if (ok[k] && wide_enough(p0[k], p1[k], pad[k], rmax)) {
                *out = (sg_split){k, rmax, p0[k], p1[k], pad[k]};
                return 1;
            }
        }
        return 0;
    }
    /* SAH: every cell of a split has the same box (the node box with the
     * axis cut to one slab of the planes), so sum_i A_i p_i = A_cell * the
     * references after the split, duplicates included. */
    double A = geom_box_area(box);
    double T = c->params.cost_traversal, I = c->params.cost_intersect;
    double best = I * (double)n;
    int found = 0;
    uint64_t sum[SGRT_SG_MAX_RES + 1];
    for (int k = 0; k < 3; ++k) {
        if (!ok[k] || !wide_enough(p0[k], p1[k], pad[k], 2))
            continue;
        memset(sum, 0, sizeof sum);
        double span = (double)p1[k] - (double)p0[k];
        for (uint32_t i = 0; i < n; ++i) {
            double ulo = ((double)refs[i].box.lo[k] - pad[k] - p0[k]) / span;
            double uhi = ((double)refs[i].box.hi[k] + pad[k] - p0[k]) / span;
            for (uint32_t r = 2; r <= rmax; ++r) {
                double a = ulo * r, b = uhi * r;
                uint32_t ca = a <= 0.0 ? 0u : (a >= r - 1 ? r - 1 : (uint32_t)a);
                uint32_t cb = b <= 0.0 ? 0u : (b >= r - 1 ? r - 1 : (uint32_t)b);
                sum[r] += cb - ca + 1;
            }
        }
        for (uint32_t r = 2; r <= rmax; ++r) {
            if (!wide_enough(p0[k], p1[k], pad[k], r))
                break;
            geom_box cell = *box;
            cell.lo[k] = p0[k];
            cell.hi[k] = sg_boundary(p0[k], p1[k], r, 1);
            double ratio = A > 0.0 ? geom_box_area(&cell) / A : 1.0 / r;
            double cost = (double)r * T + I * ratio * (double)sum[r];
            if (cost < best) {
                best = cost;
                *out = (sg_split){(uint32_t)k, r, p0[k], p1[k], pad[k]};
                found = 1;
            }
        }
    }
    return found;
}

int sg_distribute_split(sg_ctx *c, const sg_ref *refs, uint32_t n, const geom_box *box, const sg_split *s,
                        sg_ref **out_refs, uint32_t *out_counts, float *planes_extra)
{
    (void)planes_extra;
    uint32_t r = s->res, k = s->axis;
    uint8_t *cells = sgrt_fault_malloc(2 * (size_t)(n ? n : 1));
    if (!cells) {
        task_error_set(&c->err, SGRT_ERR_OUT_OF_MEMORY, "sg: out of memory for %u cell ranges", n);
        return 0;
    }
    for (uint32_t i = 0; i < r; ++i)
        out_counts[i] = 0;
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t a = sg_cell(s->p0, s->p1, r, (double)refs[i].box.lo[k] - s->pad);
        uint32_t b = sg_cell(s->p0, s->p1, r, (double)refs[i].box.hi[k] + s->pad);
        cells[2 * i] = (uint8_t)a;
        cells[2 * i + 1] = (uint8_t)b;
        for (uint32_t j = a; j <= b; ++j)
            out_counts[j]++;
    }
    geom_box cb[SGRT_SG_MAX_RES];
    for (uint32_t j = 0; j < r; ++j) {
        out_refs[j] = NULL;
        cb[j] = *box;
        cb[j].lo[k] = sg_boundary(s->p0, s->p1, r, j) - s->pad;
        cb[j].hi[k] = sg_boundary(s->p0, s->p1, r, j + 1) + s->pad;
    }
    for (uint32_t j = 0; j < r; ++j)
        if (out_counts[j]) {
            out_refs[j] = sgrt_fault_malloc((size_t)out_counts[j] * sizeof(sg_ref));
            if (!out_refs[j]) {
                for (uint32_t q = 0; q < j; ++q)
                    free(out_refs[q]);
                free(cells);
                task_error_set(&c->err, SGRT_ERR_OUT_OF_MEMORY, "sg: out of memory for %u references", out_counts[j]);
                return 0;
            }
            out_counts[j] = 0;
        }
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t a = cells[2 * i], b = cells[2 * i + 1];
        for (uint32_t j = a; j <= b; ++j) {
            sg_ref *d = &out_refs[j][out_counts[j]++];
            *d = refs[i];
            if (a != b) {
                /* Spans several cells: clip the triangle to the cell. */
                /* Only the planes the triangle crosses; a triangle that
                 * only touches the cell within rounding keeps its own
                 * bounds (clamped), so that no primitive is ever lost. */
                geom_box cl;
                double plo[3], phi[3];
                for (int q = 0; q < 3; ++q)
                    plo[q] = cb[j].lo[q], phi[q] = cb[j].hi[q];
                geom_clip_triangle(c->scene, refs[i].prim, plo, phi, GEOM_CLIP_CROSSED, &cb[j], &cl);
                for (int q = 0; q < 3; ++q) {
                    float l = cl.lo[q] > d->box.lo[q] ? cl.lo[q] : d->box.lo[q];
                    float h = cl.hi[q] < d->box.hi[q] ? cl.hi[q] : d->box.hi[q];
                    if (l <= h)
                        d->box.lo[q] = l, d->box.hi[q] = h;
                }
            }
            if (d->box.lo[k] < cb[j].lo[k])
                d->box.lo[k] = cb[j].lo[k];
            if (d->box.hi[k] > cb[j].hi[k])
                d->box.hi[k] = cb[j].hi[k];
            if (d->box.lo[k] > d->box.hi[k])
                d->box.lo[k] = d->box.hi[k] = d->box.lo[k] > cb[j].hi[k] ? cb[j].hi[k] : cb[j].lo[k];
        }
    }
    free(cells);
    return 1;
}
