/* kd.c — SAH kD-tree baseline (`--accel kd`; docs/design.md §3).
 *
 * Build phases (one recursive pass, then a flattening pass):
 *  1. References: one (triangle id, clipped box) per triangle; non-finite
 *     vertices are rejected.
 *  2. Split search per node. Cost(split) = T + I * (A_L N_L + A_R N_R) / A,
 *     times 0.8 when one side is empty (empty-space bonus, W&H's lambda);
 *     leaf cost I * N. Planar triangles (box of zero width on the split
 *     axis, lying in the plane) go to the cheaper side. Only planes strictly
 *     inside the node box are candidates, so every split makes progress.
 *     - Nodes of at most KD_BIN_MIN references: exact SAH over all event
 *       positions (Wald and Havran, "On building fast kd-trees for ray
 *       tracing, and on doing that in O(N log^2 N)", 2006, section 4.2):
 *       per axis the start / planar / end events, packed into 34-bit integer
 *       keys, are radix sorted (insertion sort when few) and swept once.
 *     - Larger nodes: min/max binning (Popov et al. 2006, Shevtsov et al.
 *       2007), KD_BINS bins per axis with exact counts at the bin borders,
 *       then the exact sweep over only the events strictly between the two
 *       borders next to each axis's best border.
 *     Per tree level that is O(N) for the binned nodes and O(N) radix passes
 *     (O(n log n) insertion sorts for tiny nodes) below, so about O(N log N)
 *     in all. Against the exact sweep everywhere the SAH cost moved by
 *     -0.03 % (dragon), -0.06 % (Crytek Sponza), 0 % (head); see docs/experiments.md "kD-tree build".
 *  3. Leaf when N <= leaf_size, at the depth limit, or when no split beats
 *     the leaf cost.
 *  4. Perfect splits: a triangle straddling the plane is clipped to each
 *     child box (Sutherland-Hodgman in double against the box grown by a
 *     relative 1e-6, bounds rounded outwards to float and clamped to the
 *     child box); a triangle whose clipped polygon is empty leaves that child.
 *  5. Subtrees above KD_TASK_CUTOFF references are built as OpenMP tasks;
 *     each subtree is built independently from the same input, so the tree is
 *     the same for any thread count. Flattening is sequential, depth first.
 *
 * Where a triangle goes relative to the plane p on axis k (box [lo, hi] of
 * its clipped part): hi <= p and lo < p: left; lo >= p and hi > p: right;
 * lo == hi == p (planar): the side the SAH chose; else both. A triangle only
 * touching the plane from one side is not referenced on the other: a ray
 * meets the plane inside the node at a t that is in both children's closed
 * intervals, and a ray lying in the plane visits both (kernels/accel_kd.h).
 */
#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "accel/bounds.h"
#include "util/error.h"
#include "util/fault.h"

_Static_assert(sizeof(sgrt_kd_node) == SGRT_KD_NODE_BYTES, "kD node is two words");

#define KD_TASK_CUTOFF 4096u   /* references: smaller subtrees stay in the current task */
#define KD_EMPTY_BONUS 0.8     /* W&H 2006: cost factor of a split with one empty side */
#define KD_MAX_DEPTH_LIMIT 64u /* hard limit of params->max_depth (stack entries) */
#define KD_CLIP_REL_EPS 1e-6   /* clip box growth, relative to the coordinates */
#define KD_BINS 64u            /* bins per axis of the binned split search */
#define KD_BIN_MIN 1024u       /* references: larger nodes use the binned search */
#define KD_SORT_SMALL 32u      /* events: insertion sort below, radix sort above */
#define KD_SORT_DIGITS 5       /* 8-bit digits of the 34-bit event key */

/** A triangle reference during the build: id and box of its part in the node. */
typedef struct kd_ref {
    uint32_t prim;
    float lo[3], hi[3];
} kd_ref;

/** A build node (pointer tree, flattened at the end). */
typedef struct kd_bnode {
    struct kd_bnode *child[2];
    uint32_t *prims;  /**< leaf: triangle ids */
    uint32_t count;   /**< leaf: number of ids */
    uint32_t axis;    /**< 0..2 inner, SGRT_KD_LEAF leaf */
    float split;
    float lo[3], hi[3]; /**< node box */
} kd_bnode;

/** Split event on one axis, packed for sorting: bits 2..33 the position
 *  mapped to an unsigned key of the same order (kd_order_key), bits 0..1 the
 *  kind (end < planar < start at one position). */
typedef uint64_t kd_event;

enum { KD_END = 0, KD_PLANAR = 1, KD_START = 2 };

typedef struct kd_ctx {
    const sgrt_scene *scene;
    uint32_t max_depth, leaf_size;
    double cost_t, cost_i;
    int failed; /* out of memory somewhere (tasks) */
} kd_ctx;

static void kd_fail(kd_ctx *c)
{
#pragma omp atomic write
    c->failed = 1;
}

static int kd_failed(kd_ctx *c)
{
    int f;
#pragma omp atomic read
    f = c->failed;
    return f;
}

static double box_area(const float lo[3], const float hi[3])
{
    double a = (double)hi[0] - lo[0], b = (double)hi[1] - lo[1], cc = (double)hi[2] - lo[2];
    return 2.0 * (a * b + b * cc + cc * a);
}

static const float *tri_vertex(const sgrt_scene *s, uint32_t prim, int k)
{
    return &s->vertices[3 * (size_t)s->indices[3 * (size_t)prim + (size_t)k]];
}

/* Clip triangle `prim` to the box [lo, hi] (grown by a relative epsilon);
 * returns 0 when nothing is left, else 1 and the clipped bounds in out_lo,
 * out_hi, clamped to the box. */
static int clip_triangle(const sgrt_scene *s, uint32_t prim, const float lo[3], const float hi[3], float out_lo[3],
                         float out_hi[3])
{
    double poly[2][12][3];
    int n = 3, cur = 0;
    for (int v = 0; v < 3; ++v)
        for (int k = 0; k < 3; ++k)
            poly[0][v][k] = tri_vertex(s, prim, v)[k];
    for (int k = 0; k < 3 && n > 0; ++k) {
        double eps = KD_CLIP_REL_EPS * (fabs((double)lo[k]) + fabs((double)hi[k]) + ((double)hi[k] - lo[k])) + 1e-30;
        for (int side = 0; side < 2 && n > 0; ++side) {
            /* Keep the half-space sign * (x_k - plane) >= 0. */
            double plane = side == 0 ? (double)lo[k] - eps : (double)hi[k] + eps;
            double sign = side == 0 ? 1.0 : -1.0;
            int m = 0, nxt = cur ^ 1;
            for (int i = 0; i < n; ++i) {
                const double *a = poly[cur][i], *b = poly[cur][(i + 1) % n];
                double da = sign * (a[k] - plane), db = sign * (b[k] - plane);
                if (da >= 0.0)
                    memcpy(poly[nxt][m++], a, sizeof poly[nxt][0]);
                if ((da >= 0.0) != (db >= 0.0)) {
                    double t = da / (da - db);
                    for (int j = 0; j < 3; ++j)
                        poly[nxt][m][j] = a[j] + t * (b[j] - a[j]);
                    poly[nxt][m][k] = plane; /* exactly on the plane */
                    ++m;
                }
            }
            n = m;
            cur = nxt;
        }
    }
    if (n == 0)
        return 0;
    for (int k = 0; k < 3; ++k) {
        double mn = INFINITY, mx = -INFINITY;
        for (int i = 0; i < n; ++i) {
            mn = poly[cur][i][k] < mn ? poly[cur][i][k] : mn;
            mx = poly[cur][i][k] > mx ? poly[cur][i][k] : mx;
        }
        float a = sgrt_round_down(mn), b = sgrt_round_up(mx);
        a = a < lo[k] ? lo[k] : (a > hi[k] ? hi[k] : a);
        b = b > hi[k] ? hi[k] : (b < lo[k] ? lo[k] : b);
        if (a > b) /* only within the growth outside: keep it on the nearest face */
            a = b;
        out_lo[k] = a;
        out_hi[k] = b;
    }
    return 1;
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
    double cost = ac->cost_t + ac->scale * ((ac->cap + ac->ring * wl) * nl + (ac->cap + ac->ring * wr) * nr);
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
            if (refs[i].lo[k] == refs[i].hi[k]) {
                ev[m++] = kd_event_make(refs[i].lo[k], KD_PLANAR);
            } else {
                ev[m++] = kd_event_make(refs[i].lo[k], KD_START);
                ev[m++] = kd_event_make(refs[i].hi[k], KD_END);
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
            float a = refs[i].lo[k], z = refs[i].hi[k];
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
            float a = refs[i].lo[k], z = refs[i].hi[k];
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
static kd_split find_split(const kd_ctx *c, const kd_ref *refs, uint32_t n, const float lo[3], const float hi[3],
                           kd_event *ev, kd_event *tmp)
{
    kd_split best = {-1, 0.0f, 0, INFINITY};
    double area = box_area(lo, hi);
    if (!(area > 0.0))
        return best;
    if (n > KD_BIN_MIN)
        find_binned(c, refs, n, lo, hi, 1.0 / area, ev, tmp, &best);
    else
        find_exact(c, refs, n, lo, hi, 1.0 / area, ev, tmp, &best);
    return best;
}

static void free_bnode(kd_bnode *b)
{
    if (!b)
        return;
    free_bnode(b->child[0]);
    free_bnode(b->child[1]);
    free(b->prims);
    free(b);
}

/* Build the subtree over refs (n references, owned: freed here). */
static kd_bnode *build_node(kd_ctx *c, kd_ref *refs, uint32_t n, const float lo[3], const float hi[3],
                            uint32_t depth)
{
    kd_bnode *b = sgrt_fault_calloc(1, sizeof *b);
    if (!b || kd_failed(c)) {
        kd_fail(c);
        free(b);
        free(refs);
        return NULL;
    }
    memcpy(b->lo, lo, sizeof b->lo);
    memcpy(b->hi, hi, sizeof b->hi);
    kd_split sp = {-1, 0.0f, 0, INFINITY};
    if (n > c->leaf_size && depth < c->max_depth) {
        kd_event *ev = sgrt_fault_malloc(4 * (size_t)n * sizeof *ev);
        if (!ev) {
            kd_fail(c);
            free(refs);
            free(b);
            return NULL;
        }
        sp = find_split(c, refs, n, lo, hi, ev, ev + 2 * (size_t)n);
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
    float clo[2][3], chi[2][3];
    memcpy(clo[0], lo, sizeof clo[0]);
    memcpy(chi[0], hi, sizeof chi[0]);
    memcpy(clo[1], lo, sizeof clo[1]);
    memcpy(chi[1], hi, sizeof chi[1]);
    chi[0][k] = p;
    clo[1][k] = p;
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
        if (r->lo[k] == p && r->hi[k] == p) {
            side[sp.planar_left ? 0 : 1][cnt[sp.planar_left ? 0 : 1]++] = *r;
        } else if (r->hi[k] <= p) {
            side[0][cnt[0]++] = *r;
        } else if (r->lo[k] >= p) {
            side[1][cnt[1]++] = *r;
        } else {
            for (int s = 0; s < 2; ++s) {
                /* Clip against the child box intersected with the reference's box. */
                float blo[3], bhi[3];
                for (int j = 0; j < 3; ++j) {
                    blo[j] = r->lo[j] > clo[s][j] ? r->lo[j] : clo[s][j];
                    bhi[j] = r->hi[j] < chi[s][j] ? r->hi[j] : chi[s][j];
                }
                kd_ref q = {r->prim, {0, 0, 0}, {0, 0, 0}};
                if (clip_triangle(c->scene, r->prim, blo, bhi, q.lo, q.hi))
                    side[s][cnt[s]++] = q;
            }
        }
    }
    free(refs);
    b->axis = (uint32_t)k;
    b->split = p;
#pragma omp task shared(b) if (cnt[0] > KD_TASK_CUTOFF)
    b->child[0] = build_node(c, side[0], cnt[0], clo[0], chi[0], depth + 1);
    b->child[1] = build_node(c, side[1], cnt[1], clo[1], chi[1], depth + 1);
#pragma omp taskwait
    if (!b->child[0] || !b->child[1]) {
        free_bnode(b);
        return NULL;
    }
    return b;
}

/* ---- flattening ---------------------------------------------------------- */

typedef struct kd_flat {
    sgrt_kd_node *nodes;
    uint32_t *indices;
    uint64_t num_nodes, num_indices;
    sgrt_accel_info *info;
    double leaf_depth_sum;
    double cost_t, cost_i;
} kd_flat;

static void count_tree(const kd_bnode *b, uint64_t *nodes, uint64_t *indices)
{
    ++*nodes;
    if (b->axis == SGRT_KD_LEAF) {
        if (b->count >= 2)
            *indices += b->count;
        return;
    }
    count_tree(b->child[0], nodes, indices);
    count_tree(b->child[1], nodes, indices);
}

/* Write node b at index `at`; its children go to the next free pair. */
static void flatten(kd_flat *f, const kd_bnode *b, uint32_t at, uint32_t depth)
{
    double area = box_area(b->lo, b->hi);
    f->info->surface_area += area;
    if (b->axis == SGRT_KD_LEAF) {
        f->info->num_leaves++;
        f->info->num_references += b->count;
        f->info->sah_cost += f->cost_i * b->count * area;
        f->leaf_depth_sum += depth;
        if (depth > f->info->max_depth)
            f->info->max_depth = depth;
        uint32_t w0 = 0;
        if (b->count == 1) {
            w0 = b->prims[0];
        } else if (b->count >= 2) {
            w0 = (uint32_t)f->num_indices;
            memcpy(f->indices + f->num_indices, b->prims, b->count * sizeof *b->prims);
            f->num_indices += b->count;
        }
        f->nodes[at] = (sgrt_kd_node){w0, sgrt_kd_leaf_word(b->count)};
        return;
    }
    f->info->num_inner++;
    f->info->sah_cost += f->cost_t * area;
    uint32_t first = (uint32_t)f->num_nodes;
    f->num_nodes += 2;
    uint32_t w0;
    memcpy(&w0, &b->split, sizeof w0);
    f->nodes[at] = (sgrt_kd_node){w0, sgrt_kd_inner_word(b->axis, first)};
    flatten(f, b->child[0], first, depth + 1);
    flatten(f, b->child[1], first + 1, depth + 1);
}

/** Memory behind the buffers. */
typedef struct kd_data {
    sgrt_kd_node *nodes;
    uint32_t *indices;
    float box[SGRT_KD_BOX_FLOATS];
} kd_data;

static void kd_data_destroy(void *p)
{
    kd_data *d = p;
    if (!d)
        return;
    free(d->nodes);
    free(d->indices);
    free(d);
}

sgrt_status sgrt_build_kd(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    if (!scene || !params || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "kd: NULL scene, params or accel");
    if (params->max_depth > KD_MAX_DEPTH_LIMIT)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "kd: max depth %u is over the limit %u", params->max_depth,
                         KD_MAX_DEPTH_LIMIT);
    if (!(params->cost_traversal > 0.0f) || !(params->cost_intersect > 0.0f))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "kd: SAH costs T = %g and I = %g must be positive",
                         (double)params->cost_traversal, (double)params->cost_intersect);
    uint32_t n = scene->num_triangles;
    if (n > SGRT_KD_PAYLOAD_MASK)
        return sgrt_fail(SGRT_ERR_LIMIT, "kd: %u triangles are over the %u a leaf count can hold", n,
                         SGRT_KD_PAYLOAD_MASK);
    kd_ctx c = {scene, params->max_depth, params->leaf_size, params->cost_traversal, params->cost_intersect, 0};
    kd_data *d = sgrt_calloc(1, sizeof *d, "kd: data");
    if (!d)
        return SGRT_ERR_OUT_OF_MEMORY;
    kd_ref *refs = sgrt_malloc((n ? n : 1) * sizeof *refs, "kd: references");
    if (!refs) {
        free(d);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < n; ++i) {
        kd_ref *r = &refs[i];
        r->prim = i;
        for (int k = 0; k < 3; ++k) {
            r->lo[k] = INFINITY;
            r->hi[k] = -INFINITY;
        }
        for (int v = 0; v < 3; ++v) {
            const float *p = tri_vertex(scene, i, v);
            for (int k = 0; k < 3; ++k) {
                if (!isfinite(p[k])) {
                    free(refs);
                    free(d);
                    return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "kd: triangle %u has a non-finite vertex (%g)", i,
                                     (double)p[k]);
                }
                r->lo[k] = p[k] < r->lo[k] ? p[k] : r->lo[k];
                r->hi[k] = p[k] > r->hi[k] ? p[k] : r->hi[k];
            }
        }
        for (int k = 0; k < 3; ++k) {
            lo[k] = r->lo[k] < lo[k] ? r->lo[k] : lo[k];
            hi[k] = r->hi[k] > hi[k] ? r->hi[k] : hi[k];
        }
    }
    if (n == 0)
        for (int k = 0; k < 3; ++k)
            lo[k] = hi[k] = 0.0f; /* an empty leaf; the kernel's box test still misses nothing to miss */
    kd_bnode *root = NULL;
    int threads = params->threads ? (int)params->threads : omp_get_num_procs();
#pragma omp parallel num_threads(threads)
#pragma omp single
    root = build_node(&c, refs, n, lo, hi, 0);
    if (!root || c.failed) {
        free_bnode(root);
        free(d);
        return sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "kd: out of memory while building the tree over %u triangles", n);
    }
    uint64_t num_nodes = 0, num_indices = 0;
    count_tree(root, &num_nodes, &num_indices);
    if (num_nodes > SGRT_KD_PAYLOAD_MASK || num_indices > UINT32_MAX) {
        free_bnode(root);
        free(d);
        return sgrt_fail(SGRT_ERR_LIMIT, "kd: %llu nodes / %llu indices exceed the 30/32-bit offsets",
                         (unsigned long long)num_nodes, (unsigned long long)num_indices);
    }
    d->nodes = sgrt_malloc(num_nodes * sizeof *d->nodes, "kd: nodes");
    d->indices = sgrt_malloc((num_indices ? num_indices : 1) * sizeof *d->indices, "kd: indices");
    if (!d->nodes || !d->indices) {
        free_bnode(root);
        kd_data_destroy(d);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    if (!num_indices)
        d->indices[0] = 0;
    sgrt_accel_info *info = &accel->info;
    kd_flat f = {d->nodes, d->indices, 1, 0, info, 0.0, c.cost_t, c.cost_i};
    info->surface_area = 0.0;
    info->sah_cost = 0.0;
    flatten(&f, root, 0, 0);
    double root_area = box_area(lo, hi);
    info->sah_cost = root_area > 0.0 ? info->sah_cost / root_area : c.cost_i * n;
    info->num_nodes = num_nodes;
    info->mean_leaf_depth = info->num_leaves ? f.leaf_depth_sum / (double)info->num_leaves : 0.0;
    info->bytes_nodes = num_nodes * sizeof(sgrt_kd_node);
    info->bytes_indices = num_indices * sizeof(uint32_t);
    info->bytes_planes = sizeof d->box;
    /* Stack bound: the traversal pushes at most one entry (the far child)
     * per inner node on the path from the root to the current node, and
     * pops it before leaving that node's subtree, so at most max_depth
     * entries are live (kernels/accel_kd.h). */
    info->stack_size = info->max_depth > 0 ? info->max_depth : 1;
    free_bnode(root);
    for (int k = 0; k < 3; ++k) {
        d->box[k] = lo[k];
        d->box[4 + k] = hi[k];
    }
    if (n == 0) { /* an inverted box: every ray misses */
        for (int k = 0; k < 3; ++k) {
            d->box[k] = 1.0f;
            d->box[4 + k] = -1.0f;
        }
    }
    accel->data = d;
    accel->destroy_data = kd_data_destroy;
    sgrt_accel_add_buffer(accel, "nodes", d->nodes, info->bytes_nodes);
    sgrt_accel_add_buffer(accel, "indices", d->indices, num_indices ? info->bytes_indices : sizeof(uint32_t));
    sgrt_accel_add_buffer(accel, "box", d->box, sizeof d->box);
    return SGRT_OK;
}
