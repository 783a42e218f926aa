/* kd.c — SAH kD-tree baseline (issue 5, `--accel kd`).
 *
 * Build phases (one recursive pass, then a flattening pass):
 *  1. References: one (triangle id, clipped box) per triangle; non-finite
 *     vertices are rejected.
 *  2. Split search per node, exact SAH over all event positions (Wald and
 *     Havran, "On building fast kd-trees for ray tracing, and on doing that
 *     in O(N log^2 N)", 2006): per axis, the node's start / planar / end
 *     events are sorted and swept once. This is the O(N log^2 N) variant of
 *     the paper (events sorted at every node instead of merged from the
 *     parent's sorted lists); simpler, the same trees.
 *     Cost(split) = T + I * (A_L N_L + A_R N_R) / A, times 0.8 when one side
 *     is empty (empty-space bonus, W&H's lambda); leaf cost I * N. Planar
 *     triangles (box of zero width on the split axis, lying in the plane)
 *     go to the cheaper side. Only planes strictly inside the node box are
 *     candidates, so every split makes progress.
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

#include "build/accel.h"
#include "util/error.h"

_Static_assert(sizeof(sgrt_kd_node) == SGRT_KD_NODE_BYTES, "kD node is two words");

#define KD_TASK_CUTOFF 4096u   /* references: smaller subtrees stay in the current task */
#define KD_EMPTY_BONUS 0.8     /* W&H 2006: cost factor of a split with one empty side */
#define KD_MAX_DEPTH_LIMIT 64u /* hard limit of params->max_depth (stack entries) */
#define KD_CLIP_REL_EPS 1e-6   /* clip box growth, relative to the coordinates */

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

/** Split event on one axis: position and kind (end < planar < start). */
typedef struct kd_event {
    float pos;
    uint32_t type;
} kd_event;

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

/* Float bounds that contain the double value: round outwards. */
static float round_down(double x)
{
    float f = (float)x;
    return (double)f > x ? nextafterf(f, -INFINITY) : f;
}

static float round_up(double x)
{
    float f = (float)x;
    return (double)f < x ? nextafterf(f, INFINITY) : f;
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
        float a = round_down(mn), b = round_up(mx);
        a = a < lo[k] ? lo[k] : (a > hi[k] ? hi[k] : a);
        b = b > hi[k] ? hi[k] : (b < lo[k] ? lo[k] : b);
        if (a > b) /* only within the growth outside: keep it on the nearest face */
            a = b;
        out_lo[k] = a;
        out_hi[k] = b;
    }
    return 1;
}

static int event_cmp(const void *pa, const void *pb)
{
    const kd_event *a = pa, *b = pb;
    if (a->pos != b->pos)
        return a->pos < b->pos ? -1 : 1;
    return (int)a->type - (int)b->type;
}

/** Best split of a node: axis, position, planar side; cost. */
typedef struct kd_split {
    int axis;      /* -1: none */
    float pos;
    int planar_left;
    double cost;
} kd_split;

static double split_cost(const kd_ctx *c, const float lo[3], const float hi[3], int k, float p, uint32_t nl,
                         uint32_t nr, double inv_area)
{
    float llo[3], lhi[3], rlo[3], rhi[3];
    memcpy(llo, lo, sizeof llo);
    memcpy(lhi, hi, sizeof lhi);
    memcpy(rlo, lo, sizeof rlo);
    memcpy(rhi, hi, sizeof rhi);
    lhi[k] = p;
    rlo[k] = p;
    double cost = c->cost_t + c->cost_i * (box_area(llo, lhi) * nl + box_area(rlo, rhi) * nr) * inv_area;
    if (nl == 0 || nr == 0)
        cost *= KD_EMPTY_BONUS;
    return cost;
}

/* Exact SAH sweep over every axis (W&H 2006, section 4.2). ev: scratch for 2n events. */
static kd_split find_split(const kd_ctx *c, const kd_ref *refs, uint32_t n, const float lo[3], const float hi[3],
                           kd_event *ev)
{
    kd_split best = {-1, 0.0f, 0, INFINITY};
    double area = box_area(lo, hi);
    if (!(area > 0.0))
        return best;
    double inv_area = 1.0 / area;
    for (int k = 0; k < 3; ++k) {
        if (!(hi[k] > lo[k]))
            continue;
        size_t m = 0;
        for (uint32_t i = 0; i < n; ++i) {
            if (refs[i].lo[k] == refs[i].hi[k]) {
                ev[m++] = (kd_event){refs[i].lo[k], KD_PLANAR};
            } else {
                ev[m++] = (kd_event){refs[i].lo[k], KD_START};
                ev[m++] = (kd_event){refs[i].hi[k], KD_END};
            }
        }
        qsort(ev, m, sizeof *ev, event_cmp);
        uint32_t nl = 0, nr = n;
        for (size_t i = 0; i < m;) {
            float p = ev[i].pos;
            uint32_t pe = 0, pp = 0, ps = 0;
            while (i < m && ev[i].pos == p && ev[i].type == KD_END)
                ++pe, ++i;
            while (i < m && ev[i].pos == p && ev[i].type == KD_PLANAR)
                ++pp, ++i;
            while (i < m && ev[i].pos == p && ev[i].type == KD_START)
                ++ps, ++i;
            nr -= pp + pe;
            if (p > lo[k] && p < hi[k]) {
                double cl = split_cost(c, lo, hi, k, p, nl + pp, nr, inv_area);
                double cr = split_cost(c, lo, hi, k, p, nl, nr + pp, inv_area);
                /* Deterministic ties: lower cost, then first axis / position (sweep order). */
                if (cl < best.cost || cr < best.cost) {
                    best.axis = k;
                    best.pos = p;
                    best.planar_left = cl <= cr;
                    best.cost = cl <= cr ? cl : cr;
                }
            }
            nl += ps + pp;
        }
    }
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
    kd_bnode *b = calloc(1, sizeof *b);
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
        kd_event *ev = malloc(2 * (size_t)n * sizeof *ev);
        if (!ev) {
            kd_fail(c);
            free(refs);
            free(b);
            return NULL;
        }
        sp = find_split(c, refs, n, lo, hi, ev);
        free(ev);
    }
    if (sp.axis < 0 || !(sp.cost < c->cost_i * n)) {
        b->axis = SGRT_KD_LEAF;
        b->count = n;
        if (n) {
            b->prims = malloc((size_t)n * sizeof *b->prims);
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
    kd_ref *side[2] = {malloc((size_t)n * sizeof(kd_ref)), malloc((size_t)n * sizeof(kd_ref))};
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
