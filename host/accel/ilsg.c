/* ilsg.c — the Implicit Loose Splitted Grid builder (docs/ilsg.md; layout:
 * "ILSG layout" of sgrt/layout.h; traversal: kernels/accel_ilsg.h).
 *
 * The study's future work asks for "an implicit variant based on Loose
 * Splitted Grid, similar to NMH" (Eisemann, Bauszat, Magnor 2011/2012). The
 * LSG stores every primitive once, in the cell of its midpoint; the ILSG
 * keeps that rule and drops every node: the hierarchy is the order of the
 * triangle buffer plus a header of constant size (one 64-byte record per
 * size class, at most SGRT_ILSG_MAX_CLASSES).
 *
 * Construction (a selection sort by midpoint along a fixed subdivision, then
 * a linear pass for the header):
 *  1. Per triangle (parallel): its box (geom_triangle_boxes, which also
 *     validates the scene), its midpoint per axis (sgrt_ilsg_mid of the
 *     vertex coordinates, the floats the traversal recomputes) and its size,
 *     the largest distance of a vertex from its midpoint over the axes.
 *  2. Size classes, instead of the LSG's big-primitive children: s_ref is
 *     the upper end of the power-of-two bin that holds the median size
 *     (a histogram of exponents, one pass); class k = 0 .. C - 2 holds the
 *     triangles with size in (s_ref R^(k-1), s_ref R^k] (class 0: <= s_ref),
 *     the last class everything larger (R = --big, C = --res). A counting
 *     sort lays the classes out largest first (big triangles are tested
 *     first and shrink tmax for the rest). Each class is its own implicit
 *     tree with its own reach, so a few long triangles widen no box of the
 *     many small ones (the LSG's lesson: docs/lsg.md, "Why the seed's LSG
 *     is slow").
 *  3. Per class, the fixed-shape tree of the layout header: a node over
 *     [b, e) with more than `leaf` triangles has its pivot at m = b +
 *     sgrt_ilsg_left(e - b, leaf) and splits along the longest axis a of
 *     its midpoint box; a selection (quickselect, expected linear) puts the
 *     triangle of rank m - b by midpoint along a at m, every one before it
 *     at or below and every one after it at or above; s = the pivot's
 *     midpoint; the children [b, m) and [m + 1, e) get the node's midpoint
 *     box cut at s. The children are ordered within their own ranges, so
 *     the pivot never moves again: the kernel finds s where the selection
 *     left it. (A first version split [b, m) / [m, e) and read s from the
 *     triangle at m: the right child's own selection then moved another
 *     triangle to m, and test_ilsg_build's walk found midpoints outside the
 *     recovered boxes. The pivot is the NMH's plane-defining primitive.)
 *     Subtrees of more than ILSG_TASK_CUTOFF triangles are OpenMP tasks
 *     (each works on its own range, so the order is the same for any
 *     thread count).
 *  4. The class record: midpoint box of the class, reach per axis rounded
 *     up as below, range, depth, leaf size.
 * No tree is stored: the traversal recovers a node's split from its pivot
 * (3 floats of the triangle buffer, as the NMH
 * recovers its planes from the sorted primitives), its range from (b, e,
 * leaf), its axis from its midpoint box (which it carries on its stack).
 *
 * Why no primitive can be missed (the traversal enters a node exactly when
 * the ray, over [tmin, t_closest], meets the node's loose box as computed in
 * float by the kernel; box.h's test has no false misses for a box it is
 * given, so it suffices that the float loose box of every node holds every
 * vertex of every triangle of its range):
 *  (a) Midpoints. For a node N with range [b, e) and midpoint box B (the
 *      floats the kernel carries), every triangle t in [b, e) has its
 *      midpoint c_t (sgrt_ilsg_mid: the same floats on host and device,
 *      since min, max and the two products by 0.5 and one sum are
 *      correctly rounded IEEE operations, and the program fuses nothing,
 *      sgrt/layout.h) in B. Induction: at a root B is the min/max of the
 *      class's c_t. At an inner node, s is c of the pivot at m (the kernel
 *      reads it from the buffer, where the selection left it: later
 *      selections only permute [b, m) and [m + 1, e)), the selection left
 *      every c_t of [b, m) <= s and every c_t of [m + 1, e) >= s along a,
 *      and B with hi[a] = s, resp. lo[a] = s, still holds the other
 *      coordinates (unchanged, by the induction hypothesis). The pivot
 *      itself has c = s along a and lies in B: it lies in the right
 *      child's box, whose entry tests it.
 *      Flush-to-zero devices: c_t may differ by a subnormal there; the
 *      absolute pad of (c) covers that.
 *  (b) Reach. H_k = max over the class's triangles and vertices of |v_k -
 *      c_t,k|, evaluated in double (exact for these differences up to one
 *      rounding of 2^-53 relative).
 *  (c) Rounding. The kernel computes fl(B.lo_k - R_k) and fl(B.hi_k + R_k)
 *      with R_k the stored reach. Round to nearest gives fl(x) <= x +
 *      2^-24 |x|. With M_k = max(|B0.lo_k|, |B0.hi_k|) over the class root
 *      box B0 (every B lies in B0), |B.lo_k - R_k| <= M_k + R_k, so
 *      fl(B.lo_k - R_k) <= B.lo_k - R_k (1 - 2^-24) + 2^-24 M_k. The
 *      builder stores R_k = round_up(H_k (1 + 2^-20) + M_k 2^-20 +
 *      2^-120), so R_k (1 - 2^-24) >= H_k (1 + 2^-24) + 2^-24 M_k +
 *      2^-121 and fl(B.lo_k - R_k) <= B.lo_k - H_k (1 + 2^-24) <= c_t,k -
 *      H_k (1 + 2^-24) <= v_k for every vertex v of every t below N, by
 *      (a) and (b); the upper bound is symmetric. An infinite R_k (an
 *      overflow) gives an infinite bound, which holds everything.
 *  So the float loose box of every node holds every triangle of its range,
 *  and the kernel tests every triangle whose box the ray meets before its
 *  closest hit: it returns the brute force's hit (ties: tests compare t). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/geometry.h"
#include "accel/ilsg_internal.h"
#include "util/error.h"
#include "util/fault.h"

/** Largest --depth bound (a 32-bit triangle count at leaf 1 needs 32). */
#define ILSG_MAX_DEPTH 64u
/** Scenes below this many triangles build on one thread unless told. */
#define ILSG_PARALLEL_MIN 65536u
typedef struct ilsg_data {
    uint32_t *order;                               /**< tri_order: scene id of device triangle i */
    sgrt_uint4 *records;                           /**< ILSG-Q: node records (NULL for the ILSG) */
    sgrt_ilsg_class cls[SGRT_ILSG_MAX_CLASSES];    /**< the header (uploaded: nclasses records) */
    uint32_t nclasses;
    ilsg_stats stats;
} ilsg_data;

static void ilsg_data_free(void *p)
{
    ilsg_data *d = p;
    if (!d)
        return;
    free(d->order);
    free(d->records);
    free(d);
}

int ilsg_get_stats(const struct sgrt_accel *accel, ilsg_stats *out)
{
    if (!accel || !out || (accel->type != SGRT_ACCEL_ILSG && accel->type != SGRT_ACCEL_ILSG_Q) || !accel->data)
        return 0;
    *out = ((const ilsg_data *)accel->data)->stats;
    return 1;
}

/* Put the item of rank k (by c[axis]) of a[0 .. n) at a[k], those before at
 * or below, those after at or above (Hoare partition around the median of
 * three, then the side holding k). */
static void ilsg_select(ilsg_item *a, uint32_t n, uint32_t k, uint32_t axis)
{
    uint32_t lo = 0, hi = n - 1u;
    while (hi > lo) {
        uint32_t mid = lo + (hi - lo) / 2u;
        float x = a[lo].c[axis], y = a[mid].c[axis], z = a[hi].c[axis];
        float pivot = x < y ? (y < z ? y : (x < z ? z : x)) : (x < z ? x : (y < z ? z : y));
        uint32_t i = lo, j = hi;
        for (;;) {
            while (a[i].c[axis] < pivot)
                ++i;
            while (a[j].c[axis] > pivot)
                --j;
            if (i >= j)
                break;
            ilsg_item t = a[i];
            a[i] = a[j];
            a[j] = t;
            ++i;
            --j;
        }
        /* [lo, j] <= pivot <= [j + 1, hi] (Hoare); j < hi since pivot is a median of three */
        if (k <= j)
            hi = j;
        else
            lo = j + 1u;
    }
}

/** Build state shared by the tasks. */
typedef struct ilsg_ctx {
    ilsg_item *items;
    uint32_t leaf;
} ilsg_ctx;

/* Order the range [b, b + n) with midpoint box (lo, hi) as the fixed-shape
 * tree of the layout header needs. */
static void ilsg_build_node(const ilsg_ctx *c, uint32_t b, uint32_t n, float lo[3], float hi[3])
{
    while (n > c->leaf) {
        uint32_t left = sgrt_ilsg_left(n, c->leaf);
        uint32_t axis = sgrt_ilsg_axis(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
        ilsg_select(c->items + b, n, left, axis); /* the pivot at b + left */
        float s = c->items[b + left].c[axis];
        float llo[3] = {lo[0], lo[1], lo[2]}, lhi[3] = {hi[0], hi[1], hi[2]};
        lhi[axis] = s;
        if (n > ILSG_TASK_CUTOFF) {
#pragma omp task firstprivate(b, left, llo, lhi)
            ilsg_build_node(c, b, left, llo, lhi);
        } else {
            ilsg_build_node(c, b, left, llo, lhi);
        }
        /* the right child continues in this loop; the pivot stays put */
        b += left + 1u;
        n -= left + 1u;
        lo[axis] = s;
    }
}

/* Statistics of the implicit tree of n triangles (the shape alone). */
static void ilsg_shape(uint32_t n, uint32_t leaf, uint32_t depth, ilsg_stats *st)
{
    ++st->nodes;
    if (n <= leaf) {
        ++st->leaves;
        st->leaf_depth_sum += depth;
        if (depth > st->max_depth)
            st->max_depth = depth;
        return;
    }
    ++st->inner;
    uint32_t left = sgrt_ilsg_left(n, leaf);
    ilsg_shape(left, leaf, depth + 1u, st);
    ilsg_shape(n - left - 1u, leaf, depth + 1u, st);
}

/** Class of a triangle of size s: 0 .. classes - 1, small to large. */
static uint32_t ilsg_class_of(double s, double s_ref, double ratio, uint32_t classes)
{
    uint32_t k = 0;
    double t = s_ref;
    while (k + 1u < classes && s > t) {
        t *= ratio;
        ++k;
    }
    return k;
}

/* The parameters' checks for nt triangles (messages name the option). */
static sgrt_status ilsg_check_params(const sgrt_accel_params *params, uint32_t nt)
{
    const uint32_t leaf = params->leaf_size, classes = params->resolution;
    const double ratio = params->big_threshold;
    if (leaf < 1u || leaf > SGRT_ILSG_MAX_LEAF)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "ilsg: leaf size must be 1 .. %u (--leaf %u)", SGRT_ILSG_MAX_LEAF,
                         leaf);
    if (classes < 1u || classes > SGRT_ILSG_MAX_CLASSES)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "ilsg: size classes must be 1 .. %u (--res %u)",
                         SGRT_ILSG_MAX_CLASSES, classes);
    if (!(ratio > 1.0) || !isfinite(ratio))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "ilsg: size class ratio must be finite and above 1 (--big %g)",
                         ratio);
    /* The depth of an implicit tree follows from its triangle count and the
     * leaf size; --depth only bounds it (0: no bound). */
    if (params->max_depth > ILSG_MAX_DEPTH)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT,
                         "ilsg: --depth %u above %u (the tree depth follows from the triangle count and --leaf; "
                         "--depth only bounds it)",
                         params->max_depth, ILSG_MAX_DEPTH);
    if (params->max_depth && sgrt_ilsg_depth(nt, leaf) > params->max_depth)
        return sgrt_fail(SGRT_ERR_LIMIT, "ilsg: %u triangles at --leaf %u need depth %u, above --depth %u", nt, leaf,
                         sgrt_ilsg_depth(nt, leaf), params->max_depth);
    return SGRT_OK;
}

/* 1. Each triangle's midpoint (items) and size (its largest reach from
 * the midpoint, rounded up). */
static void ilsg_items(const geom_box *box, uint32_t nt, ilsg_item *items, float *size)
{
    /* midpoints and sizes, from the boxes (a box's lo and hi are the
     * minimum and maximum of the vertex coordinates, so sgrt_ilsg_mid of
     * (lo, hi, hi) is the midpoint the kernel computes from the vertices) */
    for (uint32_t i = 0; i < nt; ++i) {
        double s = 0.0;
        for (int k = 0; k < 3; ++k) {
            float c = sgrt_ilsg_mid(box[i].lo[k], box[i].hi[k], box[i].hi[k]);
            items[i].c[k] = c;
            double r = fmax((double)c - (double)box[i].lo[k], (double)box[i].hi[k] - (double)c);
            s = r > s ? r : s;
        }
        items[i].id = i;
        size[i] = geom_round_up(s);
    }
}

/* The size classes of a build: the reference size and ratio, each class's
 * triangle count, its first triangle in the tree order, and the order in
 * which the classes are laid out and traversed. */
typedef struct ilsg_classes {
    double s_ref, ratio;
    uint32_t count[SGRT_ILSG_MAX_CLASSES], start[SGRT_ILSG_MAX_CLASSES], seq[SGRT_ILSG_MAX_CLASSES];
} ilsg_classes;

/* 2. Classes from the sizes, and the items sorted into them (sorted). */
static void ilsg_sort_classes(const ilsg_item *items, const float *size, uint32_t nt, uint32_t classes, double ratio,
                              ilsg_classes *cl, ilsg_item *sorted)
{
    uint32_t *count = cl->count, *start = cl->start, *seq = cl->seq;
    memset(cl, 0, sizeof *cl);
    /* 2. size classes: s_ref from the exponent histogram's median bin */
    /* (over the triangles of positive size: degenerate ones are class 0) */
    uint32_t hist[300] = {0}, positive = 0;
    for (uint32_t i = 0; i < nt; ++i)
        if (size[i] > 0.0f) {
            ++hist[ilogbf(size[i]) + 150];
            ++positive;
        }
    double s_ref = 0.0;
    for (uint32_t b = 0, acc = 0; b < 300u && positive; ++b) {
        acc += hist[b];
        if (2u * (uint64_t)acc >= positive) {
            s_ref = ldexp(1.0, (int)b - 150 + 1); /* the bin's upper end */
            break;
        }
    }
    /* The ratio: at least --big, and large enough that the last class's
     * bound s_ref R^(C-1) reaches the largest size, so that no class is
     * open-ended (an open last class took the reach of the largest triangle,
     * as wide as the scene on crytek-sponza: every ray tested the whole
     * class; docs/experiments.md). */
    double s_max = 0.0, R = ratio;
    for (uint32_t i = 0; i < nt; ++i)
        s_max = size[i] > s_max ? size[i] : s_max;
    if (classes > 1u && s_ref > 0.0 && s_max > s_ref) {
        double need = pow(s_max / s_ref, 1.0 / (double)(classes - 1u)) * (1.0 + 1e-9);
        R = need > R ? need : R;
    }
    for (uint32_t i = 0; i < nt; ++i)
        ++count[ilsg_class_of(size[i], s_ref, R, classes)];
    /* traversal order of the classes: the most triangles first (their hits
     * cull the rest; head: 12 % fewer triangle tests than largest
     * triangles first, which SGRT_ILSG_ORDER=size restores for comparison,
     * docs/experiments.md) */
    for (uint32_t k = 0; k < classes; ++k)
        seq[k] = classes - 1u - k;
    const char *order_env = getenv("SGRT_ILSG_ORDER");
    if (!(order_env && strcmp(order_env, "size") == 0))
        for (uint32_t i = 1; i < classes; ++i) /* insertion sort, stable */
            for (uint32_t j = i; j > 0 && count[seq[j]] > count[seq[j - 1]]; --j) {
                uint32_t t = seq[j];
                seq[j] = seq[j - 1];
                seq[j - 1] = t;
            }
    for (uint32_t q = 0, acc = 0; q < classes; ++q) {
        start[seq[q]] = acc;
        acc += count[seq[q]];
    }
    {
        uint32_t pos[SGRT_ILSG_MAX_CLASSES];
        memcpy(pos, start, sizeof pos);
        for (uint32_t i = 0; i < nt; ++i)
            sorted[pos[ilsg_class_of(size[i], s_ref, R, classes)]++] = items[i];
    }
    cl->s_ref = s_ref;
    cl->ratio = R;
}

/* 3. Each non-empty class's record (midpoint box, reach, range) in
 * traversal order, its midpoint box also in rlo/rhi for the tree builds;
 * returns the number of records (at least one) and the deepest tree. */
static uint32_t ilsg_records(const ilsg_classes *cl, uint32_t classes, const ilsg_item *sorted, const geom_box *box,
                             uint32_t leaf, ilsg_data *d, float rlo[][3], float rhi[][3], uint32_t *max_depth)
{
    uint32_t ncls = 0;
    for (uint32_t q = 0; q < classes; ++q) {
        uint32_t k = cl->seq[q];
        if (!cl->count[k] && !(ncls == 0u && q + 1u == classes))
            continue; /* empty classes take no record (but the header keeps at least one) */
        sgrt_ilsg_class *rec = &d->cls[ncls];
        memset(rec, 0, sizeof *rec);
        float *lo = rlo[ncls], *hi = rhi[ncls];
        ++ncls;
        double reach[3] = {0.0, 0.0, 0.0};
        for (int a = 0; a < 3; ++a)
            lo[a] = hi[a] = 0.0f;
        for (uint32_t i = cl->start[k]; i < cl->start[k] + cl->count[k]; ++i) {
            const ilsg_item *it = &sorted[i];
            const geom_box *bx = &box[it->id];
            for (int a = 0; a < 3; ++a) {
                if (i == cl->start[k] || it->c[a] < lo[a])
                    lo[a] = it->c[a];
                if (i == cl->start[k] || it->c[a] > hi[a])
                    hi[a] = it->c[a];
                double r = fmax((double)it->c[a] - (double)bx->lo[a], (double)bx->hi[a] - (double)it->c[a]);
                reach[a] = r > reach[a] ? r : reach[a];
            }
        }
        float rr[3];
        for (int a = 0; a < 3; ++a) {
            double m = fmax(fabs((double)lo[a]), fabs((double)hi[a]));
            rr[a] = geom_round_up(reach[a] * (1.0 + ldexp(1.0, -20)) + m * ldexp(1.0, -20) + ldexp(1.0, -120));
        }
        rec->lo = (sgrt_float4){lo[0], lo[1], lo[2], 0.0f};
        rec->hi = (sgrt_float4){hi[0], hi[1], hi[2], 0.0f};
        rec->reach = (sgrt_float4){rr[0], rr[1], rr[2], 0.0f};
        uint32_t depth = sgrt_ilsg_depth(cl->count[k], leaf);
        rec->range = (sgrt_uint4){cl->start[k], cl->count[k], depth, leaf};
        *max_depth = depth > *max_depth ? depth : *max_depth;
        d->stats.reach_sum += rr[0] + rr[1] + rr[2];
        ilsg_shape(cl->count[k], leaf, 0u, &d->stats);
    }
    return ncls;
}

/* The figures of sgrt info: the shape of the class trees, the header as
 * the whole memory, the stack bound. */
static void ilsg_info(sgrt_accel_info *info, const ilsg_data *d, uint32_t nt, uint32_t ncls, uint32_t max_depth)
{
    info->num_nodes = d->stats.nodes;
    info->num_inner = d->stats.inner;
    info->num_leaves = d->stats.leaves;
    info->max_depth = d->stats.max_depth;
    info->mean_leaf_depth = d->stats.leaves ? (double)d->stats.leaf_depth_sum / (double)d->stats.leaves : 0.0;
    info->num_references = nt; /* every triangle once */
    /* No nodes, no indices: the header is the whole memory figure (ILSG-Q:
     * and its node records). */
    info->bytes_nodes = d->stats.records * SGRT_ILSGQ_RECORD_BYTES;
    info->bytes_indices = 0;
    info->bytes_planes = (uint64_t)ncls * sizeof(sgrt_ilsg_class);
    info->surface_area = 0.0; /* no stored boxes */
    info->sah_cost = 0.0;
    /* Stack bound (kernels/accel_ilsg.h): one push per inner level of the
     * deepest class tree; classes are traversed one after the other. */
    info->stack_size = max_depth ? max_depth : 1u;
}

sgrt_status sgrt_build_ilsg(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    if (!scene || !params || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "ilsg: NULL scene, parameters or accel");
    const uint32_t leaf = params->leaf_size, classes = params->resolution;
    const uint32_t nt = scene->num_triangles;
    sgrt_status st = ilsg_check_params(params, nt);
    if (st != SGRT_OK)
        return st;
    /* Unless told (--threads), small scenes build on one thread: on a
     * loaded machine the start of a parallel region alone cost more than the
     * whole build (head, 17,684 triangles: 30 ms with two threads,
     * docs/experiments.md). */
    const int threads = params->threads ? (int)params->threads : (nt < ILSG_PARALLEL_MIN ? 1 : omp_get_num_procs());
    geom_box *box = sgrt_fault_malloc((size_t)(nt ? nt : 1) * sizeof *box);
    ilsg_item *items = sgrt_fault_malloc((size_t)(nt ? nt : 1) * sizeof *items);
    ilsg_item *sorted = sgrt_fault_malloc((size_t)(nt ? nt : 1) * sizeof *sorted);
    float *size = sgrt_fault_malloc((size_t)(nt ? nt : 1) * sizeof *size);
    ilsg_data *d = sgrt_fault_calloc(1, sizeof *d);
    if (d)
        d->order = sgrt_fault_malloc((size_t)(nt ? nt : 1) * sizeof(uint32_t));
    if (!box || !items || !sorted || !size || !d || !d->order) {
        st = sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "ilsg: out of memory for %u triangles", nt);
        goto done;
    }
    geom_box root;
    if ((st = geom_triangle_boxes(scene, "ilsg", threads, box, sizeof *box, &root)) != SGRT_OK)
        goto done;

    ilsg_items(box, nt, items, size);
    ilsg_classes cl;
    ilsg_sort_classes(items, size, nt, classes, params->big_threshold, &cl, sorted);
    /* 3. per class: midpoint box and reach, then the trees (one parallel
     * region for all of them: on a loaded machine every region start costs
     * milliseconds) */
    ilsg_ctx c = {sorted, leaf};
    uint32_t max_depth = 0;
    float rlo[SGRT_ILSG_MAX_CLASSES][3], rhi[SGRT_ILSG_MAX_CLASSES][3];
    uint32_t ncls = ilsg_records(&cl, classes, sorted, box, leaf, d, rlo, rhi, &max_depth);
#pragma omp parallel num_threads(threads)
#pragma omp single
    for (uint32_t k = 0; k < ncls; ++k) {
        uint32_t first = d->cls[k].range.x, n = d->cls[k].range.y;
        float *lo = rlo[k], *hi = rhi[k];
#pragma omp task firstprivate(first, n, lo, hi)
        ilsg_build_node(&c, first, n, lo, hi);
    }
    /* ILSG-Q: the same trees, then their node records (ilsg_q.c) */
    if (accel->type == SGRT_ACCEL_ILSG_Q &&
        (st = ilsgq_build(sorted, box, leaf, d->cls, ncls, threads, &d->records, &d->stats.records, &d->stats.q)) !=
            SGRT_OK)
        goto done;
    for (uint32_t i = 0; i < nt; ++i)
        d->order[i] = sorted[i].id;
    d->nclasses = ncls;
    d->stats.classes = ncls;
    d->stats.size_ref = cl.s_ref;
    d->stats.ratio = cl.ratio;

    sgrt_accel_info *info = &accel->info;
    ilsg_info(info, d, nt, ncls, max_depth);
    snprintf(accel->defines, sizeof accel->defines, "-DSGRT_ILSG_LEAF=%uu -DSGRT_ILSG_CLASSES=%uu", leaf, ncls);
    accel->tri_order = d->order;
    accel->data = d;
    accel->destroy_data = ilsg_data_free;
    sgrt_accel_add_buffer(accel, "header", d->cls, (size_t)info->bytes_planes);
    if (d->records)
        sgrt_accel_add_buffer(accel, "records", d->records, (size_t)info->bytes_nodes);
    d = NULL;
done:
    free(box);
    free(items);
    free(sorted);
    free(size);
    ilsg_data_free(d);
    return st;
}
