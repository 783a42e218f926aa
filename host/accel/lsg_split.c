/* lsg_split.c — where a Loose Splitted Grid node splits and how its
 * primitives are distributed (seed "Loose Splitted Grid I/II"): the cells are
 * a 1-D grid over the node's primitive midpoints along one axis; a primitive
 * goes to the one cell holding its midpoint, or stays in the node when its
 * extent along the axis exceeds big_threshold times the cell width. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/lsg_internal.h"
#include "util/error.h"
#include "util/fault.h"

static double mid(const geom_box *b, uint32_t k) { return 0.5 * ((double)b->lo[k] + (double)b->hi[k]); }

/* Cell of midpoint m in the grid [c0, c1] of r cells, clamped. */
static uint32_t mid_cell(double c0, double c1, uint32_t r, double m)
{
    double u = (m - c0) * (double)r / (c1 - c0);
    if (!(u >= 0.0))
        return 0;
    if (u >= (double)(r - 1))
        return r - 1;
    return (uint32_t)u;
}

static int is_big(const lsg_split *s, const geom_box *b)
{
    return (double)b->hi[s->axis] - (double)b->lo[s->axis] > s->big_extent;
}

/* Midpoint range of the node along k. */
static void mid_range(const lsg_ctx *c, const lsg_tnode *nd, uint32_t k, double *c0, double *c1)
{
    double lo = INFINITY, hi = -INFINITY;
    for (uint32_t i = 0; i < nd->count; ++i) {
        double m = mid(&c->prim_box[c->ids[nd->begin + i]], k);
        lo = m < lo ? m : lo;
        hi = m > hi ? m : hi;
    }
    *c0 = lo;
    *c1 = hi;
}

static void make_split(lsg_split *s, uint32_t k, uint32_t r, double c0, double c1, float big)
{
    s->axis = k;
    s->res = r;
    s->c0 = c0;
    s->c1 = c1;
    s->big_extent = (double)big * (c1 - c0) / (double)r;
}

/* Area of box b with axis k cut to [lo, hi] (and to the box). */
static double cut_area(const geom_box *b, uint32_t k, float lo, float hi)
{
    geom_box x = *b;
    x.lo[k] = lo > x.lo[k] ? lo : x.lo[k];
    x.hi[k] = hi < x.hi[k] ? hi : x.hi[k];
    return geom_box_area(&x);
}

int lsg_choose_split(lsg_ctx *c, const lsg_tnode *nd, uint32_t depth, lsg_split *out)
{
    double c0[3], c1[3];
    int ok[3];
    for (uint32_t k = 0; k < 3; ++k) {
        mid_range(c, nd, k, &c0[k], &c1[k]);
        ok[k] = c1[k] > c0[k];
    }
    float big = c->sg.params.big_threshold;
    uint32_t rmax = c->sg.params.resolution;
    if (!c->sg.sah) {
        for (uint32_t j = 0; j < 3; ++j) {
            uint32_t k = (depth + j) % 3;
            if (!ok[k])
                continue;
            make_split(out, k, rmax, c0[k], c1[k], big);
            uint32_t nbig = 0;
            for (uint32_t i = 0; i < nd->count; ++i)
                nbig += (uint32_t)is_big(out, &c->prim_box[c->ids[nd->begin + i]]);
            if (nbig < nd->count)
                return 1;
        }
        return 0;
    }
    /* SAH over the child regions the traversal will really enter: the node
     * box cut along the axis to each child's loose interval. */
    double A = geom_box_area(&nd->box);
    double T = c->sg.params.cost_traversal, I = c->sg.params.cost_intersect;
    double best = I * (double)nd->count;
    int found = 0;
    for (uint32_t k = 0; k < 3; ++k) {
        if (!ok[k])
            continue;
        for (uint32_t r = 2; r <= rmax; ++r) {
            lsg_split s;
            make_split(&s, k, r, c0[k], c1[k], big);
            float lo[SGRT_SG_MAX_RES], hi[SGRT_SG_MAX_RES];
            uint32_t cnt[SGRT_SG_MAX_RES], nbig = 0;
            for (uint32_t i = 0; i < r; ++i)
                lo[i] = INFINITY, hi[i] = -INFINITY, cnt[i] = 0;
            for (uint32_t i = 0; i < nd->count; ++i) {
                const geom_box *b = &c->prim_box[c->ids[nd->begin + i]];
                if (is_big(&s, b)) {
                    ++nbig;
                    continue;
                }
                uint32_t q = mid_cell(s.c0, s.c1, r, mid(b, k));
                cnt[q]++;
                lo[q] = b->lo[k] < lo[q] ? b->lo[k] : lo[q];
                hi[q] = b->hi[k] > hi[q] ? b->hi[k] : hi[q];
            }
            if (nbig == nd->count)
                continue;
            double sum = 0.0;
            for (uint32_t i = 0; i < r; ++i) {
                if (!cnt[i])
                    continue;
                double ratio;
                if (A > 0.0) {
                    ratio = cut_area(&nd->box, k, lo[i], hi[i]) / A;
                } else {
                    double w = (double)nd->box.hi[k] - (double)nd->box.lo[k];
                    ratio = w > 0.0 ? ((double)hi[i] - (double)lo[i]) / w : 1.0;
                }
                sum += ratio * (double)cnt[i];
            }
            if (nbig) {
                /* the big primitives' child: its interval is their extent */
                float bl = INFINITY, bh = -INFINITY;
                for (uint32_t i = 0; i < nd->count; ++i) {
                    const geom_box *b = &c->prim_box[c->ids[nd->begin + i]];
                    if (is_big(&s, b)) {
                        bl = b->lo[k] < bl ? b->lo[k] : bl;
                        bh = b->hi[k] > bh ? b->hi[k] : bh;
                    }
                }
                sum += (A > 0.0 ? cut_area(&nd->box, k, bl, bh) / A : 1.0) * (double)nbig;
            }
            double cost = (double)(r + (nbig ? 1u : 0u)) * T + I * sum;
            if (cost < best) {
                best = cost;
                *out = s;
                found = 1;
            }
        }
    }
    return found;
}

/* Outward rounded interval [lo - pad, hi + pad] of float bounds. */
static void widen(float *lo, float *hi)
{
    float pad = sg_pad(*lo, *hi);
    *lo -= pad;
    *hi += pad;
}

int lsg_partition(lsg_ctx *c, lsg_tnode *nd, const lsg_split *s, lsg_tnode *children)
{
    uint32_t n = nd->count, r = s->res, k = s->axis;
    uint32_t *ids = &c->ids[nd->begin];
    uint32_t *tmp = sgrt_fault_malloc((size_t)(n ? n : 1) * sizeof *tmp);
    uint8_t *cell = sgrt_fault_malloc((size_t)(n ? n : 1));
    if (!tmp || !cell) {
        free(tmp);
        free(cell);
        task_error_set(&c->sg.err, SGRT_ERR_OUT_OF_MEMORY, "lsg: out of memory for %u primitives", n);
        return 0;
    }
    uint32_t cnt[SGRT_SG_MAX_RES + 1] = {0};
    geom_box ext[SGRT_SG_MAX_RES + 1]; /* 3-D extent of each slot's primitives */
    for (uint32_t i = 0; i <= r; ++i)
        for (int j = 0; j < 3; ++j)
            ext[i].lo[j] = INFINITY, ext[i].hi[j] = -INFINITY;
    for (uint32_t i = 0; i < n; ++i) {
        const geom_box *b = &c->prim_box[ids[i]];
        /* slot 0: big primitives; 1 + q: cell q */
        uint32_t q = is_big(s, b) ? 0u : 1u + mid_cell(s->c0, s->c1, r, mid(b, k));
        cell[i] = (uint8_t)q;
        cnt[q]++;
        geom_box_grow(&ext[q], b);
    }
    uint32_t start[SGRT_SG_MAX_RES + 1], pos[SGRT_SG_MAX_RES + 1];
    uint32_t acc = 0;
    for (uint32_t q = 0; q <= r; ++q) {
        start[q] = pos[q] = acc;
        acc += cnt[q];
    }
    for (uint32_t i = 0; i < n; ++i)
        tmp[pos[cell[i]]++] = ids[i];
    memcpy(ids, tmp, (size_t)n * sizeof *ids);
    free(tmp);
    free(cell);

    nd->axis = k;
    nd->res = r;
    nd->nbig = cnt[0];
    for (uint32_t q = 0; q <= r; ++q) {
        /* slot 0: the big primitives' child, index r; slot 1 + q: cell q */
        lsg_tnode *ch = &children[q == 0 ? r : q - 1];
        memset(ch, 0, sizeof *ch);
        ch->begin = nd->begin + start[q];
        ch->count = cnt[q];
        if (!cnt[q])
            continue; /* empty: flatten stores +inf in all six bounds (LSG layout) */
        /* per child: the 3-D extent of its own primitives, rounded outward */
        ch->box = ext[q];
        for (uint32_t j = 0; j < 3; ++j)
            widen(&ch->box.lo[j], &ch->box.hi[j]);
    }
    double w = (s->c1 - s->c0) / (double)r;
    /* each cell's reach beyond its slab along the axis (stats) and the seed's
     * per-node loose planes: the largest reach below / above */
    double reach_lo = 0.0, reach_hi = 0.0;
    for (uint32_t q = 0; q < r; ++q) {
        lsg_tnode *ch = &children[q];
        if (!ch->count)
            continue;
        double slo = s->c0 + (double)q * w, shi = s->c0 + (double)(q + 1) * w;
        double bl = slo - (double)ext[q + 1].lo[k], bh = (double)ext[q + 1].hi[k] - shi;
        ch->reach = (float)(((bl > 0.0 ? bl : 0.0) + (bh > 0.0 ? bh : 0.0)) / w);
        reach_lo = bl > reach_lo ? bl : reach_lo;
        reach_hi = bh > reach_hi ? bh : reach_hi;
    }
    if (c->mode == LSG_LOOSE_PER_NODE) {
        /* the seed: a child is bounded only along the node's axis, by its
         * slab widened by the node's two loose planes (never tighter than
         * its primitives: the slab grid is over midpoints); along the other
         * axes it is the node's box, i.e. what the ancestors' planes clip */
        for (uint32_t q = 0; q <= r; ++q) {
            lsg_tnode *ch = &children[q];
            if (!ch->count)
                continue;
            float l = ch->box.lo[k], h = ch->box.hi[k];
            if (q < r) {
                float sl = geom_round_down(s->c0 + (double)q * w - reach_lo);
                float sh = geom_round_up(s->c0 + (double)(q + 1) * w + reach_hi);
                l = sl < l ? sl : l;
                h = sh > h ? sh : h;
            }
            ch->box = nd->box;
            ch->box.lo[k] = l > nd->box.lo[k] ? l : nd->box.lo[k];
            ch->box.hi[k] = h < nd->box.hi[k] ? h : nd->box.hi[k];
        }
    }
    return 1;
}
