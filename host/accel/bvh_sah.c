/* bvh_sah.c — top-down SAH construction of the BVH slot tree (phase 2 of
 * bvh_internal.h).
 *
 * Binned SAH (Wald, "On fast Construction of SAH-based Bounding Volume
 * Hierarchies", RT 2007): centroids binned into K equal bins per axis, the
 * K - 1 bin borders evaluated with Cost = T + I (A_L n_L + A_R n_R) / A, the
 * node partitioned in place at the cheapest border. The full sweep
 * (resolution == SGRT_BVH_SWEEP) sorts the node's primitives by centroid on
 * each axis and evaluates every one of the n - 1 borders (MacDonald and
 * Booth 1990), O(n log n) per node.
 *
 * Spatial splits (Stich et al. 2009; bvh_internal.h): where the best object
 * split's children overlap by more than SGRT_BVH_SPATIAL_ALPHA of the root's
 * area and the node's budget is not spent, the node's box is also cut into
 * SGRT_BVH_SPATIAL_BINS slabs per axis; every reference is clipped into the
 * slabs it spans (split_ref: the triangle cut by each plane, cut to the
 * reference's box, rounded outwards), and each of the K - 1 planes is
 * costed with the same SAH, the counts from the references entering and
 * leaving each slab. The cheaper of the two splits wins; a spatial split
 * cuts every reference crossing its plane in two unless putting it whole
 * on one side is cheaper (reference unsplitting). A triangle's parts are
 * in disjoint subtrees, so no leaf holds a triangle twice.
 *
 * Leaf rule: at or below leaf_size primitives, at max_depth, or when the
 * best split is no cheaper than intersecting all primitives (I n) and the
 * node has at most SGRT_BVH_SAH_LEAF_MAX primitives. A node whose
 * centroids all coincide is split at its object median (any split is as
 * good as another there).
 *
 * Subtrees over more than SGRT_BVH_TASK_CUTOFF primitives are OpenMP tasks;
 * slots and primitive ranges are fixed by the counts alone (see
 * bvh_internal.h), so the result does not depend on the thread count. */
#define _POSIX_C_SOURCE 200809L
#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "accel/bvh_internal.h"
#include "accel/geometry.h"
#include "util/error.h"
#include "util/fault.h"

/* Record running out of memory (any task); the node becomes a leaf, the
 * build fails. */
static void bvh_fail(bvh_build_ctx *ctx)
{
    task_error_set(&ctx->err, SGRT_ERR_OUT_OF_MEMORY, "bvh: out of memory for the SAH sweep over %u primitives",
                   ctx->num_prims);
}

/** Doubled centroid along axis k (lo + hi: no rounding of a halving). */
static float centroid2(const bvh_prim *p, int k) { return p->box.lo[k] + p->box.hi[k]; }

/** A bin of a SAH sweep: the box of what falls in it, and the references
 *  that begin (enter) and end (leave) in it; an object bin's references lie
 *  in it whole, so both counts are the same. */
typedef struct bin {
    geom_box box;
    uint32_t enter, leave;
} bin;

_Static_assert(SGRT_BVH_SPATIAL_BINS <= SGRT_BVH_MAX_BINS, "sweep_bins sizes its arrays by SGRT_BVH_MAX_BINS");

static void bins_clear(bin *bins, uint32_t k)
{
    for (uint32_t b = 0; b < k; ++b) {
        geom_box_empty(&bins[b].box);
        bins[b].enter = bins[b].leave = 0;
    }
}

/** The SAH sweep over k bins: the cheapest border b, whose low side is bins
 *  [0, b) (their enter counts) and high side bins [b, k) (leave counts),
 *  among the borders with references on both sides and at most `budget`
 *  references on both (a spatial split's extra references). Returns its
 *  cost T + I (A_lo n_lo + A_hi n_hi) / area, INFINITY when there is none. */
static float sweep_bins(const bvh_build_ctx *ctx, const bin *bins, uint32_t k, uint32_t n, uint32_t budget,
                        float area, uint32_t *border)
{
    float rarea[SGRT_BVH_MAX_BINS];
    uint32_t rcount[SGRT_BVH_MAX_BINS];
    geom_box nb;
    geom_box_empty(&nb);
    uint32_t cnt = 0;
    for (uint32_t b = k; b-- > 1;) {
        geom_box_grow(&nb, &bins[b].box);
        cnt += bins[b].leave;
        rarea[b] = geom_box_area_f(&nb);
        rcount[b] = cnt;
    }
    float best = INFINITY;
    *border = 0;
    geom_box_empty(&nb);
    cnt = 0;
    for (uint32_t b = 1; b < k; ++b) {
        geom_box_grow(&nb, &bins[b - 1].box);
        cnt += bins[b - 1].enter;
        if (cnt == 0 || rcount[b] == 0 || cnt + rcount[b] - n > budget)
            continue;
        float cost = geom_sah_cost_f(ctx->cost_t, ctx->cost_i, geom_box_area_f(&nb), (float)cnt, rarea[b],
                                     (float)rcount[b], area);
        if (cost < best) {
            best = cost;
            *border = b;
        }
    }
    return best;
}

/** Bin of a doubled centroid c for an axis with origin c0 and scale. */
static uint32_t bin_of(float c, float c0, double scale, uint32_t k)
{
    double b = ((double)c - (double)c0) * scale;
    if (!(b > 0.0))
        return 0;
    uint32_t i = b >= (double)k ? k - 1 : (uint32_t)b;
    return i;
}

/** A split decision: axis, and either a bin border (binned) or a position. */
typedef struct split {
    int axis;        /**< -1: none found */
    uint32_t border; /**< binned: left = bins [0, border); sweep: left = first `border` in sorted order */
    float cost;
} split;

static split find_binned(const bvh_build_ctx *ctx, const bvh_prim *p, uint32_t n, const float clo[3],
                         const float chi[3], float area, double scale[3])
{
    split best = {-1, 0, INFINITY};
    uint32_t K = ctx->bins;
    bin bins[SGRT_BVH_MAX_BINS];
    for (int a = 0; a < 3; ++a) {
        double ext = (double)chi[a] - (double)clo[a];
        scale[a] = 0.0;
        if (!(ext > 0.0))
            continue;
        scale[a] = (double)K * (1.0 - 1e-9) / ext;
        bins_clear(bins, K);
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t b = bin_of(centroid2(&p[i], a), clo[a], scale[a], K);
            bins[b].enter++;
            bins[b].leave++;
            geom_box_grow(&bins[b].box, &p[i].box);
        }
        uint32_t border;
        float cost = sweep_bins(ctx, bins, K, n, 0, area, &border);
        if (cost < best.cost) {
            best.axis = a;
            best.border = border;
            best.cost = cost;
        }
    }
    return best;
}

/** Sort key of the sweep: doubled centroid, then triangle id (a total order). */
typedef struct sweep_key {
    float c;
    uint32_t id;
    uint32_t pos;
} sweep_key;

static int sweep_cmp(const void *a, const void *b)
{
    const sweep_key *x = a, *y = b;
    if (x->c != y->c)
        return x->c < y->c ? -1 : 1;
    return x->id < y->id ? -1 : (x->id > y->id ? 1 : 0);
}

/** Full sweep: best border over all three sorted orders; reorders p along
 *  the best axis. Returns axis -1 with the failure recorded (bvh_fail) on allocation failure. */
static split find_sweep(bvh_build_ctx *ctx, bvh_prim *p, uint32_t n, float area)
{
    split best = {-1, 0, INFINITY};
    sweep_key *keys = sgrt_fault_malloc((size_t)n * sizeof *keys);
    float *rarea = sgrt_fault_malloc((size_t)n * sizeof *rarea);
    bvh_prim *tmp = sgrt_fault_malloc((size_t)n * sizeof *tmp);
    if (!keys || !rarea || !tmp) {
        bvh_fail(ctx);
        free(keys);
        free(rarea);
        free(tmp);
        return best;
    }
    for (int a = 0; a < 3; ++a) {
        for (uint32_t i = 0; i < n; ++i)
            keys[i] = (sweep_key){centroid2(&p[i], a), p[i].id, i};
        qsort(keys, n, sizeof *keys, sweep_cmp);
        geom_box nb;
        geom_box_empty(&nb);
        for (uint32_t i = n; i-- > 1;) {
            geom_box_grow(&nb, &p[keys[i].pos].box);
            rarea[i] = geom_box_area_f(&nb);
        }
        geom_box_empty(&nb);
        int improved = 0;
        for (uint32_t i = 1; i < n; ++i) {
            geom_box_grow(&nb, &p[keys[i - 1].pos].box);
            float cost = geom_sah_cost_f(ctx->cost_t, ctx->cost_i, geom_box_area_f(&nb), (float)i, rarea[i],
                                         (float)(n - i), area);
            if (cost < best.cost) {
                best.axis = a;
                best.border = i;
                best.cost = cost;
                improved = 1;
            }
        }
        if (improved) { /* remember this axis's order */
            for (uint32_t i = 0; i < n; ++i)
                tmp[i] = p[keys[i].pos];
        }
    }
    if (best.axis >= 0)
        memcpy(p, tmp, (size_t)n * sizeof *p);
    free(keys);
    free(rarea);
    free(tmp);
    return best;
}

/** SAH cost of splitting p at position m in its current order. */
static float cost_at(const bvh_build_ctx *ctx, const bvh_prim *p, uint32_t n, uint32_t m, float area)
{
    geom_box lb, rb;
    geom_box_empty(&lb);
    geom_box_empty(&rb);
    for (uint32_t i = 0; i < m; ++i)
        geom_box_grow(&lb, &p[i].box);
    for (uint32_t i = m; i < n; ++i)
        geom_box_grow(&rb, &p[i].box);
    if (!(area > 0.0f))
        return ctx->cost_t + ctx->cost_i * (float)n;
    return geom_sah_cost_f(ctx->cost_t, ctx->cost_i, geom_box_area_f(&lb), (float)m, geom_box_area_f(&rb),
                           (float)(n - m), area);
}

static void make_leaf(bvh_slot *s, uint32_t begin, uint32_t n)
{
    s->leaf = 1;
    s->first = begin;
    s->count = n;
}

/* ---- spatial splits ------------------------------------------------------ */

/* min and max without libm's NaN handling (no NaN reaches the build) */
static inline double dmin(double a, double b) { return a < b ? a : b; }
static inline double dmax(double a, double b) { return a > b ? a : b; }
static inline float fmin2(float a, float b) { return a < b ? a : b; }
static inline float fmax2(float a, float b) { return a > b ? a : b; }

/** Cut reference r by the plane x_a = pos: *l gets the box of the part of
 *  its triangle at or below the plane, *h the part at or above, each cut to
 *  r's box (an empty box, lo > hi, when nothing of it is on that side).
 *  Vertices are exact; an edge crossing the plane adds its intersection
 *  point, computed in double and rounded outwards, with coordinate a set to
 *  pos exactly, so both boxes contain every point of the triangle inside r
 *  on their side.
 *  Not geom_clip_triangle: this cuts the whole triangle by one plane into
 *  both sides in one pass and bounds the parts by r's box afterwards (the
 *  clipper clips to a box first), with its own edge parameter; its rounding
 *  is part of every SBVH tree, so it stays as it was. */
static void split_ref(const bvh_build_ctx *ctx, const bvh_prim *r, int a, float pos, bvh_prim *l, bvh_prim *h)
{
    double v[3][3];
    for (int c = 0; c < 3; ++c) {
        const float *src = &ctx->vertices[3 * (size_t)ctx->indices[3 * (size_t)r->id + (size_t)c]];
        for (int k = 0; k < 3; ++k)
            v[c][k] = src[k];
    }
    double llo[3], lhi[3], hlo[3], hhi[3];
    for (int k = 0; k < 3; ++k) {
        llo[k] = hlo[k] = INFINITY;
        lhi[k] = hhi[k] = -INFINITY;
    }
    for (int c = 0; c < 3; ++c) {
        const double *p = v[c], *q = v[(c + 1) % 3];
        if (p[a] <= pos)
            for (int k = 0; k < 3; ++k) {
                llo[k] = dmin(llo[k], p[k]);
                lhi[k] = dmax(lhi[k], p[k]);
            }
        if (p[a] >= pos)
            for (int k = 0; k < 3; ++k) {
                hlo[k] = dmin(hlo[k], p[k]);
                hhi[k] = dmax(hhi[k], p[k]);
            }
        if ((p[a] < pos && q[a] > pos) || (p[a] > pos && q[a] < pos)) {
            double t = ((double)pos - p[a]) / (q[a] - p[a]);
            for (int k = 0; k < 3; ++k) {
                double x = k == a ? (double)pos : p[k] + t * (q[k] - p[k]);
                llo[k] = dmin(llo[k], x);
                lhi[k] = dmax(lhi[k], x);
                hlo[k] = dmin(hlo[k], x);
                hhi[k] = dmax(hhi[k], x);
            }
        }
    }
    l->id = h->id = r->id;
    for (int k = 0; k < 3; ++k) {
        l->box.lo[k] = fmax2(r->box.lo[k], geom_round_down(llo[k]));
        l->box.hi[k] = fmin2(r->box.hi[k], geom_round_up(lhi[k]));
        h->box.lo[k] = fmax2(r->box.lo[k], geom_round_down(hlo[k]));
        h->box.hi[k] = fmin2(r->box.hi[k], geom_round_up(hhi[k]));
    }
    l->box.hi[a] = fmin2(l->box.hi[a], pos);
    h->box.lo[a] = fmax2(h->box.lo[a], pos);
}

/** The spatial bins of one axis: K + 1 planes over the node's box. */
typedef struct spatial_axis {
    float pos[SGRT_BVH_SPATIAL_BINS + 1];
    float lo;
    double scale;
} spatial_axis;

static void spatial_axis_init(spatial_axis *ax, float lo, float hi)
{
    const uint32_t K = SGRT_BVH_SPATIAL_BINS;
    ax->lo = lo;
    ax->scale = (double)K / ((double)hi - (double)lo);
    for (uint32_t b = 0; b <= K; ++b)
        ax->pos[b] = (float)((double)lo + ((double)hi - (double)lo) * (double)b / (double)K);
    ax->pos[0] = lo;
    ax->pos[K] = hi;
}

static uint32_t spatial_guess(const spatial_axis *ax, float x)
{
    double b = ((double)x - (double)ax->lo) * ax->scale;
    if (!(b > 0.0))
        return 0;
    return b >= (double)(SGRT_BVH_SPATIAL_BINS - 1) ? SGRT_BVH_SPATIAL_BINS - 1 : (uint32_t)b;
}

/** First bin of a reference starting at x: pos[b] <= x < pos[b + 1]. */
static uint32_t spatial_first(const spatial_axis *ax, float x)
{
    uint32_t b = spatial_guess(ax, x);
    while (b > 0 && x < ax->pos[b])
        --b;
    while (b + 1 < SGRT_BVH_SPATIAL_BINS && x >= ax->pos[b + 1])
        ++b;
    return b;
}

/** Last bin of a reference ending at x: pos[b] < x <= pos[b + 1]. */
static uint32_t spatial_last(const spatial_axis *ax, float x)
{
    uint32_t b = spatial_guess(ax, x);
    while (b > 0 && x <= ax->pos[b])
        --b;
    while (b + 1 < SGRT_BVH_SPATIAL_BINS && x > ax->pos[b + 1])
        ++b;
    return b;
}

/** The bins [first, last] a reference spans along the axis (first <= last). */
static void spatial_span(const spatial_axis *ax, const bvh_prim *r, int a, uint32_t *first, uint32_t *last)
{
    *first = spatial_first(ax, r->box.lo[a]);
    uint32_t l = spatial_last(ax, r->box.hi[a]);
    *last = l > *first ? l : *first;
}

/** A spatial split candidate: axis, border k (plane pos[k]) and its sides. */
typedef struct spatial_split {
    int axis; /**< -1: none */
    uint32_t border;
    float cost;
    float plane;
    geom_box lbox, hbox;                  /**< the two sides' boxes */
    uint32_t nl, nh;                      /**< references on each side */
} spatial_split;

/** Best spatial split of references p[0, n) in a node with box [lo, hi],
 *  creating at most `budget` extra references. */
static spatial_split find_spatial(const bvh_build_ctx *ctx, const bvh_prim *p, uint32_t n, const float lo[3],
                                  const float hi[3], float area, uint32_t budget)
{
    const uint32_t K = SGRT_BVH_SPATIAL_BINS;
    spatial_split best = {.axis = -1, .cost = INFINITY};
    for (int a = 0; a < 3; ++a) {
        if (!(hi[a] > lo[a]))
            continue;
        spatial_axis ax;
        spatial_axis_init(&ax, lo[a], hi[a]);
        bin bins[SGRT_BVH_SPATIAL_BINS];
        bins_clear(bins, K);
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t b0, b1;
            spatial_span(&ax, &p[i], a, &b0, &b1);
            bins[b0].enter++;
            bins[b1].leave++;
            bvh_prim rest = p[i];
            for (uint32_t b = b0; b < b1 && !geom_box_is_empty(&rest.box); ++b) {
                bvh_prim l, h;
                split_ref(ctx, &rest, a, ax.pos[b + 1], &l, &h);
                if (!geom_box_is_empty(&l.box))
                    geom_box_grow(&bins[b].box, &l.box);
                rest = h;
            }
            if (!geom_box_is_empty(&rest.box))
                geom_box_grow(&bins[b1].box, &rest.box);
        }
        uint32_t border;
        float cost = sweep_bins(ctx, bins, K, n, budget, area, &border);
        if (!(cost < best.cost))
            continue;
        best.axis = a;
        best.border = border;
        best.cost = cost;
        best.plane = ax.pos[border];
        geom_box_empty(&best.lbox);
        geom_box_empty(&best.hbox);
        best.nl = best.nh = 0;
        for (uint32_t b = 0; b < K; ++b) {
            if (b < border) {
                geom_box_grow(&best.lbox, &bins[b].box);
                best.nl += bins[b].enter;
            } else {
                geom_box_grow(&best.hbox, &bins[b].box);
                best.nh += bins[b].leave;
            }
        }
    }
    return best;
}

/** Partition references p[0, n) by the spatial split sp into lo[] and hi[]
 *  (each with room for n): a reference on one side goes there whole, one
 *  crossing the plane is cut in two unless putting it whole on one side is
 *  cheaper (reference unsplitting, Stich et al. 2009). No reference is lost:
 *  a crossing one whose cut left both sides empty (rounding) goes to lo[]
 *  whole. */
static void partition_spatial(const bvh_build_ctx *ctx, const bvh_prim *p, uint32_t n, const float nlo[3],
                              const float nhi[3], const spatial_split *sp, bvh_prim *lo, uint32_t *nlo_out,
                              bvh_prim *hi, uint32_t *nhi_out)
{
    int a = sp->axis;
    spatial_axis ax;
    spatial_axis_init(&ax, nlo[a], nhi[a]);
    float area_l = geom_box_area_f(&sp->lbox), area_h = geom_box_area_f(&sp->hbox);
    float cl = (float)sp->nl, ch = (float)sp->nh;
    uint32_t nl = 0, nh = 0;
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t b0, b1;
        spatial_span(&ax, &p[i], a, &b0, &b1);
        if (b1 < sp->border) {
            lo[nl++] = p[i];
        } else if (b0 >= sp->border) {
            hi[nh++] = p[i];
        } else {
            bvh_prim l, h;
            split_ref(ctx, &p[i], a, sp->plane, &l, &h);
            int el = geom_box_is_empty(&l.box), eh = geom_box_is_empty(&h.box);
            if (el && eh) {
                lo[nl++] = p[i];
                continue;
            }
            if (eh) {
                lo[nl++] = l;
                continue;
            }
            if (el) {
                hi[nh++] = h;
                continue;
            }
            /* unsplitting: the whole reference on one side, if cheaper */
            geom_box ub = sp->lbox;
            geom_box_grow(&ub, &p[i].box);
            float c_split = area_l * cl + area_h * ch;
            float c_lo = geom_box_area_f(&ub) * cl + area_h * (ch - 1.0f);
            ub = sp->hbox;
            geom_box_grow(&ub, &p[i].box);
            float c_hi = area_l * (cl - 1.0f) + geom_box_area_f(&ub) * ch;
            if (c_lo < c_split && c_lo <= c_hi) {
                lo[nl++] = p[i];
                ch -= 1.0f;
            } else if (c_hi < c_split) {
                hi[nh++] = p[i];
                cl -= 1.0f;
            } else {
                lo[nl++] = l;
                hi[nh++] = h;
            }
        }
    }
    *nlo_out = nl;
    *nhi_out = nh;
}

/** Area of the overlap of two boxes (0 when they are disjoint on any
 *  axis, where geom_box_area_f would see a flat box). */
static float overlap_area(const geom_box *a, const geom_box *b)
{
    geom_box o;
    for (int k = 0; k < 3; ++k) {
        o.lo[k] = fmaxf(a->lo[k], b->lo[k]);
        o.hi[k] = fminf(a->hi[k], b->hi[k]);
    }
    return geom_box_is_empty(&o) ? 0.0f : geom_box_area_f(&o);
}

/** Build the subtree over references prims[begin, begin + n), which may
 *  grow by `budget` references, into slot `slot`; its descendants go to the
 *  2 (n + budget) - 2 slots from `base`. */
static void build_node(bvh_build_ctx *ctx, uint32_t slot, uint32_t base, uint32_t begin, uint32_t n,
                       uint32_t budget, uint32_t depth)
{
    bvh_prim *p = ctx->prims + begin;
    bvh_slot *s = &ctx->slots[slot];
    geom_box nb, cb; /* the node's box and its centroids' */
    geom_box_empty(&nb);
    geom_box_empty(&cb);
    for (uint32_t i = 0; i < n; ++i) {
        geom_box_grow(&nb, &p[i].box);
        float c[3] = {centroid2(&p[i], 0), centroid2(&p[i], 1), centroid2(&p[i], 2)};
        geom_box cp = {{c[0], c[1], c[2]}, {c[0], c[1], c[2]}};
        geom_box_grow(&cb, &cp);
    }
    s->box = nb;
    s->pad = 0;
    if (n <= ctx->leaf_size || n < 2 || depth >= ctx->max_depth) {
        make_leaf(s, begin, n);
        return;
    }
    float area = geom_box_area_f(&nb);
    split sp = {-1, 0, INFINITY};
    uint32_t m = 0;
    if (area > 0.0f) {
        if (ctx->bins == SGRT_BVH_SWEEP) {
            sp = find_sweep(ctx, p, n, area);
            m = sp.border;
        } else {
            double scale[3];
            sp = find_binned(ctx, p, n, cb.lo, cb.hi, area, scale);
            if (sp.axis >= 0) { /* partition in place: left = bins below the border */
                uint32_t i = 0, j = n;
                int a = sp.axis;
                while (i < j) {
                    if (bin_of(centroid2(&p[i], a), cb.lo[a], scale[a], ctx->bins) < sp.border) {
                        ++i;
                    } else {
                        --j;
                        bvh_prim t = p[i];
                        p[i] = p[j];
                        p[j] = t;
                    }
                }
                m = i;
            }
        }
    }
    if (sp.axis < 0) {
        /* Coincident centroids (or a flat, zero-area box, or allocation
         * failure): object median in the current order. */
        if (task_error_failed(&ctx->err)) {
            make_leaf(s, begin, n);
            return;
        }
        int a = 0;
        for (int k = 1; k < 3; ++k)
            if (nb.hi[k] - nb.lo[k] > nb.hi[a] - nb.lo[a])
                a = k;
        m = n / 2;
        sp.axis = a;
        sp.cost = cost_at(ctx, p, n, m, area);
    }
    /* Spatial split, where the object split's children overlap. */
    spatial_split ss = {.axis = -1, .cost = INFINITY};
    if (budget > 0 && area > 0.0f) {
        geom_box lb, hb;
        geom_box_empty(&lb);
        geom_box_empty(&hb);
        for (uint32_t i = 0; i < m; ++i)
            geom_box_grow(&lb, &p[i].box);
        for (uint32_t i = m; i < n; ++i)
            geom_box_grow(&hb, &p[i].box);
        if ((double)overlap_area(&lb, &hb) > ctx->spatial_area)
            ss = find_spatial(ctx, p, n, nb.lo, nb.hi, area, budget);
    }
    float cost = ss.cost < sp.cost ? ss.cost : sp.cost;
    if (cost >= ctx->cost_i * (float)n && n <= SGRT_BVH_SAH_LEAF_MAX) {
        make_leaf(s, begin, n);
        return;
    }
    uint32_t nl = m, nr = n - m;
    if (ss.axis >= 0 && ss.cost < sp.cost) {
        bvh_prim *tmp = sgrt_fault_malloc(2 * (size_t)n * sizeof *tmp);
        if (!tmp) {
            bvh_fail(ctx);
        } else {
            uint32_t a = 0, b = 0;
            partition_spatial(ctx, p, n, nb.lo, nb.hi, &ss, tmp, &a, tmp + n, &b);
            if (a > 0 && b > 0 && a + b <= n + budget) {
                memcpy(p, tmp, (size_t)a * sizeof *p);
                memcpy(p + a, tmp + n, (size_t)b * sizeof *p);
                budget -= a + b - n;
                nl = a;
                nr = b;
                sp.axis = ss.axis;
            }
            free(tmp);
        }
    }
    /* The rest of the budget goes to the children by their counts; the
     * high child's references move up to make room for the low child's. */
    uint32_t bl = (uint32_t)((uint64_t)budget * nl / (nl + nr)), br = budget - bl;
    if (bl > 0)
        memmove(p + nl + bl, p + nl, (size_t)nr * sizeof *p);
    s->leaf = 0;
    s->first = base;
    s->count = (uint32_t)sp.axis;
    uint32_t lbase = base + 2, rbase = base + 2 * (nl + bl); /* base + 2 + (2 (nl + bl) - 2) */
    uint32_t rbegin = begin + nl + bl;
    if (n > SGRT_BVH_TASK_CUTOFF) {
#pragma omp task default(none) firstprivate(ctx, base, lbase, begin, nl, bl, depth)
        build_node(ctx, base, lbase, begin, nl, bl, depth + 1);
        build_node(ctx, base + 1, rbase, rbegin, nr, br, depth + 1);
    } else {
        build_node(ctx, base, lbase, begin, nl, bl, depth + 1);
        build_node(ctx, base + 1, rbase, rbegin, nr, br, depth + 1);
    }
}

sgrt_status sgrt_bvh_build_slots(bvh_build_ctx *ctx)
{
    ctx->err = (task_error){0};
    geom_box nb;
    geom_box_empty(&nb);
    for (uint32_t i = 0; i < ctx->num_prims; ++i)
        geom_box_grow(&nb, &ctx->prims[i].box);
    ctx->spatial_area = SGRT_BVH_SPATIAL_ALPHA * geom_box_area(&nb);
    if (ctx->num_prims <= SGRT_BVH_TASK_CUTOFF || ctx->threads <= 1) {
        build_node(ctx, 0, 1, 0, ctx->num_prims, ctx->budget, 0);
    } else {
#pragma omp parallel num_threads(ctx->threads) default(none) shared(ctx)
#pragma omp single
        build_node(ctx, 0, 1, 0, ctx->num_prims, ctx->budget, 0);
    }
    if (task_error_failed(&ctx->err))
        return task_error_raise(&ctx->err);
    return SGRT_OK;
}
