/* kd_sah.c — the recursive node build of the kD-tree (phases 2 to 5 of
 * kd_internal.h): the SAH split search (exact event sweep below KD_BIN_MIN
 * references, min/max binning with a sweep around the best border above),
 * the leaf rule, the classification of the references against the plane
 * with perfect splits, and the OpenMP tasks over subtrees. */
#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "accel/kd_internal.h"
#include "util/fault.h"

#define KD_EMPTY_BONUS 0.8     /* W&H 2006: cost factor of a split with one empty side */
#define KD_CLIP_REL_EPS 1e-6   /* clip box growth, relative to the coordinates */
#define KD_BINS 64u            /* bins per axis of the binned split search */
#define KD_BIN_MIN 1024u       /* references: larger nodes use the binned search */
#define KD_SORT_SMALL 32u      /* events: insertion sort below, radix sort above */
#define KD_SORT_DIGITS 5       /* 8-bit digits of the 34-bit event key */

/** Split event on one axis, packed for sorting: bits 2..33 the position
 *  mapped to an unsigned key of the same order (kd_order_key), bits 0..1 the
 *  kind (end < planar < start at one position). */
typedef uint64_t kd_event;

enum { KD_END = 0, KD_PLANAR = 1, KD_START = 2 };

/* Record running out of memory (any task); the build then unwinds. */
static void kd_fail(kd_ctx *c)
{
    task_error_set(&c->err, SGRT_ERR_OUT_OF_MEMORY, "kd: out of memory while building the tree over %u triangles",
                   c->scene->num_triangles);
}

/* Bounds of the part of reference r's triangle inside `box` (the child box
 * cut to r's box): clipped to the box grown by a relative KD_CLIP_REL_EPS,
 * by all six planes, rounded outward and clamped to `box`. Returns 0 when
 * nothing is left (the reference leaves that child). */
static int clip_ref(const kd_ctx *c, const kd_ref *r, const geom_box *box, geom_box *out)
{
    double plo[3], phi[3];
    for (int k = 0; k < 3; ++k) {
        const float lo = box->lo[k], hi = box->hi[k];
        double eps = KD_CLIP_REL_EPS * (fabs((double)lo) + fabs((double)hi) + ((double)hi - lo)) + 1e-30;
        plo[k] = (double)lo - eps;
        phi[k] = (double)hi + eps;
    }
    return geom_clip_triangle(c->scene, r->prim, plo, phi, GEOM_CLIP_ALL, box, out);
}

/* Unsigned key with the order of the float (finite values; -0 is taken as +0,
 * which compares equal to it). */
static uint32_t kd_order_key(float f)
{
    uint32_t u;
    if (f == 0.0f)
        f = 0.0f;
    memcpy(&u, &f, sizeof u);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

static float kd_key_pos(uint32_t key)
{
    uint32_t u = (key & 0x80000000u) ? (key & 0x7fffffffu) : ~key;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static kd_event kd_event_make(float pos, uint32_t type) { return ((uint64_t)kd_order_key(pos) << 2) | type; }

/* Sort events ascending: insertion sort below KD_SORT_SMALL, else an LSD
 * radix sort over the 34 key bits in 8-bit digits, skipping digits that all
 * events share (the exponent and top mantissa bits inside a small node).
 * tmp: scratch for m events. */
static void sort_events(kd_event *ev, size_t m, kd_event *tmp)
{
    if (m < KD_SORT_SMALL) {
        for (size_t i = 1; i < m; ++i) {
            kd_event x = ev[i];
            size_t j = i;
            for (; j > 0 && ev[j - 1] > x; --j)
                ev[j] = ev[j - 1];
            ev[j] = x;
        }
        return;
    }
    uint32_t hist[KD_SORT_DIGITS][256];
    memset(hist, 0, sizeof hist);
    for (size_t i = 0; i < m; ++i)
        for (int d = 0; d < KD_SORT_DIGITS; ++d)
            hist[d][(ev[i] >> (8 * d)) & 255u]++;
    kd_event *src = ev, *dst = tmp;
    for (int d = 0; d < KD_SORT_DIGITS; ++d) {
        if (hist[d][(src[0] >> (8 * d)) & 255u] == m)
            continue; /* every event has this digit */
        uint32_t off = 0;
        for (int b = 0; b < 256; ++b) {
            uint32_t h = hist[d][b];
            hist[d][b] = off;
            off += h;
        }
        for (size_t i = 0; i < m; ++i)
            dst[hist[d][(src[i] >> (8 * d)) & 255u]++] = src[i];
        kd_event *t = src;
        src = dst;
        dst = t;
    }
    if (src != ev)
        memcpy(ev, src, m * sizeof *ev);
}

/** Best split of a node: axis, position, planar side; cost. */
typedef struct kd_split {
    int axis;      /* -1: none */
    float pos;
    int planar_left;
    double cost;
} kd_split;

/** SAH constants of one node and axis k: a child of width w along k has
 *  area 2 (cap + ring w), cap and ring from the two other extents. */
typedef struct kd_axis_cost {
    int k;
    float lo, hi;        /**< node extent on k */
    double cap, ring;    /**< u v and u + v (u, v: the other two extents) */
    double cost_t, scale; /**< T, and I * 2 / node area */
} kd_axis_cost;

static kd_axis_cost axis_cost(const kd_ctx *c, const float lo[3], const float hi[3], int k, double inv_area)
{
    double u = (double)hi[(k + 1) % 3] - lo[(k + 1) % 3], v = (double)hi[(k + 2) % 3] - lo[(k + 2) % 3];
    return (kd_axis_cost){k, lo[k], hi[k], u * v, u + v, c->cost_t, c->cost_i * 2.0 * inv_area};
}

/* Cost = T + I * (A_L N_L + A_R N_R) / A, times KD_EMPTY_BONUS with an empty side. */
static double split_cost(const kd_axis_cost *ac, float p, uint32_t nl, uint32_t nr)
{
    double wl = (double)p - ac->lo, wr = (double)ac->hi - p;
    double cost = geom_sah_cost(ac->cost_t, ac->scale, ac->cap + ac->ring * wl, nl, ac->cap + ac->ring * wr, nr);
    if (nl == 0 || nr == 0)
        cost *= KD_EMPTY_BONUS;
    return cost;
}

/* Candidate plane p with nl references left of it, nr right of it and pp
 * planar in it (placed on the cheaper side). Deterministic ties: the lower
 * cost wins, else the candidate evaluated first. */
static void try_split(const kd_axis_cost *ac, float p, uint32_t nl, uint32_t nr, uint32_t pp, kd_split *best)
{
    double cl = split_cost(ac, p, nl + pp, nr);
    double cr = split_cost(ac, p, nl, nr + pp);
    if (cl < best->cost || cr < best->cost) {
        best->axis = ac->k;
        best->pos = p;
        best->planar_left = cl <= cr;
        best->cost = cl <= cr ? cl : cr;
    }
}

/* Sweep sorted events of axis k (W&H 2006, section 4.2). nl: references with
 * lo below the first event position, nr: references with hi at or above it
 * (for the whole node: 0 and n). Only planes strictly inside the box count. */
static void sweep_axis(const kd_axis_cost *ac, const kd_event *ev, size_t m, uint32_t nl, uint32_t nr,
                       kd_split *best)
{
    for (size_t i = 0; i < m;) {
        uint64_t key = ev[i] >> 2;
        uint32_t cnt[3] = {0, 0, 0}; /* by kind at this position */
        for (; i < m && (ev[i] >> 2) == key; ++i)
            cnt[ev[i] & 3u]++;
        float p = kd_key_pos((uint32_t)key);
        nr -= cnt[KD_PLANAR] + cnt[KD_END];
        if (p > ac->lo && p < ac->hi)
            try_split(ac, p, nl, nr, cnt[KD_PLANAR], best);
        nl += cnt[KD_START] + cnt[KD_PLANAR];
    }
}

/* Exact SAH over every event position of every axis. ev, tmp: 2n events each. */
static void find_exact(const kd_ctx *c, const kd_ref *refs, uint32_t n, const float lo[3], const float hi[3],
                       double inv_area, kd_event *ev, kd_event *tmp, kd_split *best)
{
    for (int k = 0; k < 3; ++k) {
        if (!(hi[k] > lo[k]))
            continue;
        size_t m = 0;
        for (uint32_t i = 0; i < n; ++i) {
            if (refs[i].box.lo[k] == refs[i].box.hi[k]) {
                ev[m++] = kd_event_make(refs[i].box.lo[k], KD_PLANAR);
            } else {
                ev[m++] = kd_event_make(refs[i].box.lo[k], KD_START);
                ev[m++] = kd_event_make(refs[i].box.hi[k], KD_END);
            }
        }
        sort_events(ev, m, tmp);
        kd_axis_cost ac = axis_cost(c, lo, hi, k, inv_area);
        sweep_axis(&ac, ev, m, 0, n, best);
    }
}

/** Min/max bins of one axis (Popov et al. 2006, Shevtsov et al. 2007). Border
 *  b (1 <= b < KD_BINS) is the plane between bins b - 1 and b; a value x lies
 *  in bin "number of borders <= x". Counts are exact for the border planes. */
typedef struct kd_bins {
    float border[KD_BINS];    /**< border positions, non-decreasing; [0] unused */
    uint32_t start[KD_BINS];  /**< references whose lo has b borders <= it */
    uint32_t end[KD_BINS];    /**< references whose hi has b borders < it */
    uint32_t planar[KD_BINS]; /**< planar references lying on border b (the last of equal borders) */
} kd_bins;

/* Number of borders <= x; g: the estimate from the uniform spacing. */
static uint32_t bins_le(const kd_bins *bn, float x, double g)
{
    uint32_t b = !(g > 0.0) ? 0u : (g >= (double)(KD_BINS - 1) ? KD_BINS - 1 : (uint32_t)g);
    while (b < KD_BINS - 1 && bn->border[b + 1] <= x)
        ++b;
    while (b > 0 && bn->border[b] > x)
        --b;
    return b;
}

/* Number of borders < x, given le = number of borders <= x. */
static uint32_t bins_lt(const kd_bins *bn, float x, uint32_t le)
{
    while (le > 0 && bn->border[le] >= x)
        --le;
    return le;
}

/* Binned SAH per axis, then the exact sweep over the events strictly between
 * the two borders next to the axis's best border (the exact optimum is almost
 * always there; bins alone would only see KD_BINS - 1 planes). ev, tmp: 2n
 * events each. */
static void find_binned(const kd_ctx *c, const kd_ref *refs, uint32_t n, const float lo[3], const float hi[3],
                        double inv_area, kd_event *ev, kd_event *tmp, kd_split *best)
{
    kd_bins bn;
    for (int k = 0; k < 3; ++k) {
        double ext = (double)hi[k] - (double)lo[k];
        if (!(ext > 0.0))
            continue;
        double scale = (double)KD_BINS / ext;
        bn.border[0] = -INFINITY;
        for (uint32_t b = 1; b < KD_BINS; ++b)
            bn.border[b] = (float)((double)lo[k] + ext * (double)b / (double)KD_BINS);
        memset(bn.start, 0, sizeof bn.start);
        memset(bn.end, 0, sizeof bn.end);
        memset(bn.planar, 0, sizeof bn.planar);
        for (uint32_t i = 0; i < n; ++i) {
            float a = refs[i].box.lo[k], z = refs[i].box.hi[k];
            uint32_t s = bins_le(&bn, a, ((double)a - (double)lo[k]) * scale);
            uint32_t e = a == z ? bins_lt(&bn, z, s) : bins_lt(&bn, z, bins_le(&bn, z, ((double)z - lo[k]) * scale));
            bn.start[s]++;
            bn.end[e]++;
            if (a == z && e < s)
                bn.planar[s]++;
        }
        kd_axis_cost ac = axis_cost(c, lo, hi, k, inv_area);
        kd_split axis_best = {-1, 0.0f, 0, INFINITY};
        uint32_t best_b = 0, nl = bn.start[0], nr = n - bn.end[0];
        for (uint32_t b = 1; b < KD_BINS; ++b) {
            float p = bn.border[b];
            if (p > lo[k] && p < hi[k] && (b == KD_BINS - 1 || bn.border[b + 1] != p)) {
                double before = axis_best.cost;
                try_split(&ac, p, nl, nr, bn.planar[b], &axis_best);
                if (axis_best.cost < before)
                    best_b = b;
            }
            nl += bn.start[b];
            nr -= bn.end[b];
        }
        if (best_b == 0)
            continue;
        /* Exact sweep over (A, B) around the best border. */
        float A = best_b > 1 ? bn.border[best_b - 1] : lo[k], B = best_b < KD_BINS - 1 ? bn.border[best_b + 1] : hi[k];
        A = A > lo[k] ? A : lo[k];
        B = B < hi[k] ? B : hi[k];
        size_t m = 0;
        uint32_t nl0 = 0, nr0 = 0;
        for (uint32_t i = 0; i < n; ++i) {
            float a = refs[i].box.lo[k], z = refs[i].box.hi[k];
            nl0 += a <= A;
            nr0 += z > A;
            if (a == z) {
                if (a > A && a < B)
                    ev[m++] = kd_event_make(a, KD_PLANAR);
                continue;
            }
            if (a > A && a < B)
                ev[m++] = kd_event_make(a, KD_START);
            if (z > A && z < B)
                ev[m++] = kd_event_make(z, KD_END);
        }
        sort_events(ev, m, tmp);
        sweep_axis(&ac, ev, m, nl0, nr0, &axis_best);
        if (axis_best.cost < best->cost)
            *best = axis_best;
    }
}

/* Best split of a node: binned above KD_BIN_MIN references, exact below. */
static kd_split find_split(const kd_ctx *c, const kd_ref *refs, uint32_t n, const geom_box *box, kd_event *ev,
                           kd_event *tmp)
{
    kd_split best = {-1, 0.0f, 0, INFINITY};
    const float *lo = box->lo, *hi = box->hi;
    double area = geom_box_area(box);
    if (!(area > 0.0))
        return best;
    if (n > KD_BIN_MIN)
        find_binned(c, refs, n, lo, hi, 1.0 / area, ev, tmp, &best);
    else
        find_exact(c, refs, n, lo, hi, 1.0 / area, ev, tmp, &best);
    return best;
}

void kd_free_bnode(kd_bnode *b)
{
    if (!b)
        return;
    kd_free_bnode(b->child[0]);
    kd_free_bnode(b->child[1]);
    free(b->prims);
    free(b);
}

kd_bnode *kd_build_node(kd_ctx *c, kd_ref *refs, uint32_t n, const geom_box *box, uint32_t depth)
{
    kd_bnode *b = sgrt_fault_calloc(1, sizeof *b);
    if (!b || task_error_failed(&c->err)) {
        kd_fail(c);
        free(b);
        free(refs);
        return NULL;
    }
    b->box = *box;
    kd_split sp = {-1, 0.0f, 0, INFINITY};
    if (n > c->leaf_size && depth < c->max_depth) {
        kd_event *ev = sgrt_fault_malloc(4 * (size_t)n * sizeof *ev);
        if (!ev) {
            kd_fail(c);
            free(refs);
            free(b);
            return NULL;
        }
        sp = find_split(c, refs, n, box, ev, ev + 2 * (size_t)n);
        free(ev);
    }
    if (sp.axis < 0 || !(sp.cost < c->cost_i * n)) {
        b->axis = SGRT_KD_LEAF;
        b->count = n;
        if (n) {
            b->prims = sgrt_fault_malloc((size_t)n * sizeof *b->prims);
            if (!b->prims) {
                kd_fail(c);
                free(refs);
                free(b);
                return NULL;
            }
            for (uint32_t i = 0; i < n; ++i)
                b->prims[i] = refs[i].prim;
        }
        free(refs);
        return b;
    }
    /* Classify; straddling references are clipped to each child box. */
    int k = sp.axis;
    float p = sp.pos;
    geom_box cbox[2] = {*box, *box};
    cbox[0].hi[k] = p;
    cbox[1].lo[k] = p;
    kd_ref *side[2] = {sgrt_fault_malloc((size_t)n * sizeof(kd_ref)), sgrt_fault_malloc((size_t)n * sizeof(kd_ref))};
    uint32_t cnt[2] = {0, 0};
    if (!side[0] || !side[1]) {
        kd_fail(c);
        free(side[0]);
        free(side[1]);
        free(refs);
        free(b);
        return NULL;
    }
    for (uint32_t i = 0; i < n; ++i) {
        const kd_ref *r = &refs[i];
        if (r->box.lo[k] == p && r->box.hi[k] == p) {
            side[sp.planar_left ? 0 : 1][cnt[sp.planar_left ? 0 : 1]++] = *r;
        } else if (r->box.hi[k] <= p) {
            side[0][cnt[0]++] = *r;
        } else if (r->box.lo[k] >= p) {
            side[1][cnt[1]++] = *r;
        } else {
            for (int s = 0; s < 2; ++s) {
                /* Clip against the child box intersected with the reference's box. */
                geom_box bb;
                for (int j = 0; j < 3; ++j) {
                    bb.lo[j] = r->box.lo[j] > cbox[s].lo[j] ? r->box.lo[j] : cbox[s].lo[j];
                    bb.hi[j] = r->box.hi[j] < cbox[s].hi[j] ? r->box.hi[j] : cbox[s].hi[j];
                }
                kd_ref q = {r->prim, {{0, 0, 0}, {0, 0, 0}}};
                if (clip_ref(c, r, &bb, &q.box))
                    side[s][cnt[s]++] = q;
            }
        }
    }
    free(refs);
    b->axis = (uint32_t)k;
    b->split = p;
#pragma omp task shared(b) if (cnt[0] > KD_TASK_CUTOFF)
    b->child[0] = kd_build_node(c, side[0], cnt[0], &cbox[0], depth + 1);
    b->child[1] = kd_build_node(c, side[1], cnt[1], &cbox[1], depth + 1);
#pragma omp taskwait
    if (!b->child[0] || !b->child[1]) {
        kd_free_bnode(b);
        return NULL;
    }
    return b;
}

