/* bvh_build.c — top-down SAH construction of the BVH slot tree (phase 2 of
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

#include "build/bvh_internal.h"
#include "util/error.h"

static float box_area(const float lo[3], const float hi[3])
{
    float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    if (!(dx >= 0.0f && dy >= 0.0f && dz >= 0.0f))
        return 0.0f;
    return 2.0f * (dx * dy + dy * dz + dz * dx);
}

static void box_empty(float lo[3], float hi[3])
{
    for (int k = 0; k < 3; ++k) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
}

static void box_grow(float lo[3], float hi[3], const float plo[3], const float phi[3])
{
    for (int k = 0; k < 3; ++k) {
        lo[k] = plo[k] < lo[k] ? plo[k] : lo[k];
        hi[k] = phi[k] > hi[k] ? phi[k] : hi[k];
    }
}

/** Doubled centroid along axis k (lo + hi: no rounding of a halving). */
static float centroid2(const bvh_prim *p, int k) { return p->lo[k] + p->hi[k]; }

typedef struct bin {
    float lo[3], hi[3];
    uint32_t count;
} bin;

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
    float rarea[SGRT_BVH_MAX_BINS];
    uint32_t rcount[SGRT_BVH_MAX_BINS];
    for (int a = 0; a < 3; ++a) {
        double ext = (double)chi[a] - (double)clo[a];
        scale[a] = 0.0;
        if (!(ext > 0.0))
            continue;
        scale[a] = (double)K * (1.0 - 1e-9) / ext;
        for (uint32_t b = 0; b < K; ++b) {
            box_empty(bins[b].lo, bins[b].hi);
            bins[b].count = 0;
        }
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t b = bin_of(centroid2(&p[i], a), clo[a], scale[a], K);
            bins[b].count++;
            box_grow(bins[b].lo, bins[b].hi, p[i].lo, p[i].hi);
        }
        /* Right sweep: rarea[b] = area of bins b..K-1, rcount likewise. */
        float lo[3], hi[3];
        box_empty(lo, hi);
        uint32_t cnt = 0;
        for (uint32_t b = K; b-- > 1;) {
            box_grow(lo, hi, bins[b].lo, bins[b].hi);
            cnt += bins[b].count;
            rarea[b] = box_area(lo, hi);
            rcount[b] = cnt;
        }
        box_empty(lo, hi);
        cnt = 0;
        for (uint32_t b = 1; b < K; ++b) {
            box_grow(lo, hi, bins[b - 1].lo, bins[b - 1].hi);
            cnt += bins[b - 1].count;
            if (cnt == 0 || rcount[b] == 0)
                continue;
            float cost = ctx->cost_t +
                         ctx->cost_i * (box_area(lo, hi) * (float)cnt + rarea[b] * (float)rcount[b]) / area;
            if (cost < best.cost) {
                best.axis = a;
                best.border = b;
                best.cost = cost;
            }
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
 *  the best axis. Returns axis -1 with ctx->failed set on allocation failure. */
static split find_sweep(bvh_build_ctx *ctx, bvh_prim *p, uint32_t n, float area)
{
    split best = {-1, 0, INFINITY};
    sweep_key *keys = malloc((size_t)n * sizeof *keys);
    float *rarea = malloc((size_t)n * sizeof *rarea);
    bvh_prim *tmp = malloc((size_t)n * sizeof *tmp);
    if (!keys || !rarea || !tmp) {
#pragma omp atomic write
        ctx->failed = 1;
        free(keys);
        free(rarea);
        free(tmp);
        return best;
    }
    for (int a = 0; a < 3; ++a) {
        for (uint32_t i = 0; i < n; ++i)
            keys[i] = (sweep_key){centroid2(&p[i], a), p[i].id, i};
        qsort(keys, n, sizeof *keys, sweep_cmp);
        float lo[3], hi[3];
        box_empty(lo, hi);
        for (uint32_t i = n; i-- > 1;) {
            box_grow(lo, hi, p[keys[i].pos].lo, p[keys[i].pos].hi);
            rarea[i] = box_area(lo, hi);
        }
        box_empty(lo, hi);
        int improved = 0;
        for (uint32_t i = 1; i < n; ++i) {
            box_grow(lo, hi, p[keys[i - 1].pos].lo, p[keys[i - 1].pos].hi);
            float cost = ctx->cost_t +
                         ctx->cost_i * (box_area(lo, hi) * (float)i + rarea[i] * (float)(n - i)) / area;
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
    float llo[3], lhi[3], rlo[3], rhi[3];
    box_empty(llo, lhi);
    box_empty(rlo, rhi);
    for (uint32_t i = 0; i < m; ++i)
        box_grow(llo, lhi, p[i].lo, p[i].hi);
    for (uint32_t i = m; i < n; ++i)
        box_grow(rlo, rhi, p[i].lo, p[i].hi);
    if (!(area > 0.0f))
        return ctx->cost_t + ctx->cost_i * (float)n;
    return ctx->cost_t + ctx->cost_i * (box_area(llo, lhi) * (float)m + box_area(rlo, rhi) * (float)(n - m)) / area;
}

static void make_leaf(bvh_slot *s, uint32_t begin, uint32_t n)
{
    s->leaf = 1;
    s->first = begin;
    s->count = n;
}

/** Build the subtree over prims [begin, begin + n) into slot `slot`, its
 *  descendants into the 2n - 2 slots from `base`. */
static void build_node(bvh_build_ctx *ctx, uint32_t slot, uint32_t base, uint32_t begin, uint32_t n,
                       uint32_t depth)
{
    bvh_prim *p = ctx->prims + begin;
    bvh_slot *s = &ctx->slots[slot];
    float lo[3], hi[3], clo[3], chi[3];
    box_empty(lo, hi);
    box_empty(clo, chi);
    for (uint32_t i = 0; i < n; ++i) {
        box_grow(lo, hi, p[i].lo, p[i].hi);
        float c[3] = {centroid2(&p[i], 0), centroid2(&p[i], 1), centroid2(&p[i], 2)};
        box_grow(clo, chi, c, c);
    }
    memcpy(s->lo, lo, sizeof lo);
    memcpy(s->hi, hi, sizeof hi);
    s->pad = 0;
    if (n <= ctx->leaf_size || n < 2 || depth >= ctx->max_depth) {
        make_leaf(s, begin, n);
        return;
    }
    float area = box_area(lo, hi);
    split sp = {-1, 0, INFINITY};
    uint32_t m = 0;
    if (area > 0.0f) {
        if (ctx->bins == SGRT_BVH_SWEEP) {
            sp = find_sweep(ctx, p, n, area);
            m = sp.border;
        } else {
            double scale[3];
            sp = find_binned(ctx, p, n, clo, chi, area, scale);
            if (sp.axis >= 0) { /* partition in place: left = bins below the border */
                uint32_t i = 0, j = n;
                int a = sp.axis;
                while (i < j) {
                    if (bin_of(centroid2(&p[i], a), clo[a], scale[a], ctx->bins) < sp.border) {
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
        if (ctx->failed) {
            make_leaf(s, begin, n);
            return;
        }
        int a = 0;
        for (int k = 1; k < 3; ++k)
            if (hi[k] - lo[k] > hi[a] - lo[a])
                a = k;
        m = n / 2;
        sp.axis = a;
        sp.cost = cost_at(ctx, p, n, m, area);
    }
    if (sp.cost >= ctx->cost_i * (float)n && n <= SGRT_BVH_SAH_LEAF_MAX) {
        make_leaf(s, begin, n);
        return;
    }
    s->leaf = 0;
    s->first = base;
    s->count = (uint32_t)sp.axis;
    uint32_t nl = m, nr = n - m;
    uint32_t lbase = base + 2, rbase = base + 2 * nl; /* base + 2 + (2 nl - 2) */
    if (n > SGRT_BVH_TASK_CUTOFF) {
#pragma omp task default(none) firstprivate(ctx, base, lbase, begin, nl, depth)
        build_node(ctx, base, lbase, begin, nl, depth + 1);
        build_node(ctx, base + 1, rbase, begin + nl, nr, depth + 1);
    } else {
        build_node(ctx, base, lbase, begin, nl, depth + 1);
        build_node(ctx, base + 1, rbase, begin + nl, nr, depth + 1);
    }
}

sgrt_status sgrt_bvh_build_slots(bvh_build_ctx *ctx)
{
    ctx->failed = 0;
    if (ctx->num_prims <= SGRT_BVH_TASK_CUTOFF || ctx->threads <= 1) {
        build_node(ctx, 0, 1, 0, ctx->num_prims, 0);
    } else {
#pragma omp parallel num_threads(ctx->threads) default(none) shared(ctx)
#pragma omp single
        build_node(ctx, 0, 1, 0, ctx->num_prims, 0);
    }
    if (ctx->failed)
        return sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "bvh: out of memory for the SAH sweep over %u primitives",
                         ctx->num_prims);
    return SGRT_OK;
}
