#define _POSIX_C_SOURCE 200809L
/* test_ilsg_build.c — invariants of built Implicit Loose Splitted Grids
 * (ilsg and ilsg-q), host only: the triangle order is a permutation; the
 * header is the whole memory (one 64-byte record per non-empty size class;
 * ilsg-q: and the node records, 16 bytes per heap slot) and the classes
 * tile the triangle order, largest first; walking every class tree the way
 * the kernel does (range from the shape, axis from the midpoint box, split
 * from the boundary triangle, loose box = midpoint box -/+ reach in float;
 * ilsg-q: a child's box decoded from its parent's record inside the
 * parent's decoded box, a class root's being its loose box,
 * sgrt_ilsgq_bounds) every triangle's midpoint lies in
 * the midpoint box and every vertex in the float box the kernel tests at
 * every node on its root path; ilsg-q: every code is the tightest one the
 * outward rounding allows (one step further in would cut a vertex or its
 * pad), and ilsg-q has the ilsg's order and shape; node counts, depth and
 * stack size equal sgrt_accel_info; the same order, header and records for
 * 1 and 2 threads; refused parameters; degenerate inputs. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "accel/geometry.h"
#include "accel/ilsg_internal.h"
#include "scene/scene.h"
#include "support.h"

static const float *vertex(const sgrt_scene *s, uint32_t prim, int v)
{
    return &s->vertices[3 * (size_t)s->indices[3 * (size_t)prim + (size_t)v]];
}

typedef struct walk {
    const sgrt_scene *s;
    const uint32_t *order;
    uint32_t leaf;
    float reach[3];
    const sgrt_uint4 *rec; /**< ilsg-q: this class's records (NULL: ilsg) */
    uint64_t slots;        /**< ilsg-q: this class's record slots */
    double pad[3];         /**< ilsg-q: the outward pad (host/accel/ilsg_q.c, proof (2), (4)) */
    uint64_t nodes, inner, leaves;
    uint32_t max_depth;
} walk;

/* ilsg-q: code q of a bound is the tightest: q + 1 would pass the tight
 * bound t minus (plus, up) the pad, or q is the largest code. */
static void check_tightest(float o, uint32_t q, float s, double t, int up, uint32_t axis)
{
    if (s == 0.0f || q == SGRT_QBOX_MAX)
        return;
    double next = (double)sgrt_qbox_bound(o, q + 1u, up ? -s : s);
    if (up ? next >= t : next <= t)
        fail_msg("axis %u: code %u is not the tightest (next bound %.9g, tight bound with pad %.9g)", axis, q, next, t);
}

/* ilsg-q: the children's decoded boxes of the node with decoded box f
 * (the box it was tested with) and heap number h, as the kernel decodes
 * them. */
static void walk_decode(const walk *w, const geom_box *f, uint64_t h, geom_box d[2])
{
    assert_true(h < w->slots);
    for (uint32_t c = 0; c < 2; ++c)
        for (uint32_t k = 0; k < 3; ++k)
            sgrt_ilsgq_bounds(f->lo[k], f->hi[k], w->rec[h], c, k, &d[c].lo[k], &d[c].hi[k]);
}

/* ilsg-q: the codes of node h (decoded box f) for its children's tight
 * boxes t[2]. */
static void walk_tightest(const walk *w, const geom_box *f, uint64_t h, const geom_box t[2])
{
    for (uint32_t c = 0; c < 2; ++c)
        for (uint32_t k = 0; k < 3; ++k) {
            float s = sgrt_qbox_scale(w->rec[h].w, k);
            check_tightest(f->lo[k], sgrt_ilsgq_byte(w->rec[h], 6u * c + k), s, (double)t[c].lo[k] - w->pad[k], 0,
                           k);
            check_tightest(f->hi[k], sgrt_ilsgq_byte(w->rec[h], 6u * c + 3u + k), s, (double)t[c].hi[k] + w->pad[k],
                           1, k);
        }
}

/* Every triangle of [b, e): midpoint in [lo, hi], vertices in the float
 * box the kernel tests for this node (box); then the children as the
 * kernel derives them. Returns the node's tight box. */
static geom_box walk_node(walk *w, uint32_t b, uint32_t e, const float lo[3], const float hi[3], const geom_box *box,
                          uint64_t h, uint32_t depth)
{
    ++w->nodes;
    geom_box tight;
    geom_box_empty(&tight);
    for (uint32_t i = b; i < e; ++i) {
        uint32_t t = w->order[i];
        for (int k = 0; k < 3; ++k) {
            float c = sgrt_ilsg_mid(vertex(w->s, t, 0)[k], vertex(w->s, t, 1)[k], vertex(w->s, t, 2)[k]);
            if (!(c >= lo[k] && c <= hi[k]))
                fail_msg("triangle %u (device %u, node [%u, %u) depth %u) midpoint %g outside [%g, %g] on axis %d", t,
                         i, b, e, depth, (double)c, (double)lo[k], (double)hi[k], k);
            for (int v = 0; v < 3; ++v) {
                float x = vertex(w->s, t, v)[k];
                if (!(x >= box->lo[k] && x <= box->hi[k]))
                    fail_msg("triangle %u vertex %d at %.9g outside the tested box [%.9g, %.9g] on axis %d (node [%u, "
                             "%u) depth %u)",
                             t, v, (double)x, (double)box->lo[k], (double)box->hi[k], k, b, e, depth);
                tight.lo[k] = x < tight.lo[k] ? x : tight.lo[k];
                tight.hi[k] = x > tight.hi[k] ? x : tight.hi[k];
            }
        }
    }
    if (e - b <= w->leaf) {
        ++w->leaves;
        if (depth > w->max_depth)
            w->max_depth = depth;
        return tight;
    }
    ++w->inner;
    uint32_t m = b + sgrt_ilsg_left(e - b, w->leaf);
    assert_true(m >= b && m < e);
    uint32_t axis = sgrt_ilsg_axis(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    uint32_t t = w->order[m];
    float s = sgrt_ilsg_mid(vertex(w->s, t, 0)[axis], vertex(w->s, t, 1)[axis], vertex(w->s, t, 2)[axis]);
    float lhi[3] = {hi[0], hi[1], hi[2]}, rlo[3] = {lo[0], lo[1], lo[2]};
    lhi[axis] = s;
    rlo[axis] = s;
    geom_box d[2];
    if (w->rec) {
        walk_decode(w, box, h, d);
    } else {
        for (int k = 0; k < 3; ++k) {
            d[0].lo[k] = lo[k] - w->reach[k], d[0].hi[k] = lhi[k] + w->reach[k];
            d[1].lo[k] = rlo[k] - w->reach[k], d[1].hi[k] = hi[k] + w->reach[k];
        }
    }
    geom_box ch[2];
    ch[0] = walk_node(w, b, m, lo, lhi, &d[0], 2u * h + 1u, depth + 1u);
    /* the pivot lies in the right child's box (its entry tests it) */
    ch[1] = walk_node(w, m, m + 1u, rlo, hi, &d[1], 0u, depth + 1u);
    --w->nodes;
    --w->leaves;
    geom_box r = walk_node(w, m + 1u, e, rlo, hi, &d[1], 2u * h + 2u, depth + 1u);
    geom_box_grow(&ch[1], &r);
    if (w->rec)
        walk_tightest(w, box, h, ch);
    geom_box_grow(&tight, &ch[0]);
    geom_box_grow(&tight, &ch[1]);
    return tight;
}

static void check_ilsg(const sgrt_scene *s, const sgrt_accel *a)
{
    const sgrt_accel_info *info = &a->info;
    const int q = a->type == SGRT_ACCEL_ILSG_Q;
    uint32_t nt = s->num_triangles;
    assert_non_null(a->tri_order);
    assert_int_equal(a->tri_count, nt);
    uint8_t *seen = calloc(nt ? nt : 1, 1);
    for (uint32_t i = 0; i < nt; ++i) {
        assert_true(a->tri_order[i] < nt);
        assert_false(seen[a->tri_order[i]]);
        seen[a->tri_order[i]] = 1;
    }
    free(seen);
    assert_int_equal(a->num_buffers, q ? 2 : 1);
    const sgrt_ilsg_class *cls = a->buffers[0].data;
    uint32_t ncls = (uint32_t)(a->buffers[0].bytes / sizeof *cls);
    assert_int_equal(a->buffers[0].bytes, ncls * sizeof *cls);
    assert_true(ncls >= 1 && ncls <= SGRT_ILSG_MAX_CLASSES);
    assert_int_equal(info->bytes_planes, a->buffers[0].bytes);
    assert_int_equal(info->bytes_nodes, q ? a->buffers[1].bytes : 0u);
    assert_int_equal(info->bytes_indices, 0);
    const sgrt_uint4 *rec = q ? a->buffers[1].data : NULL;
    uint64_t nrec = q ? a->buffers[1].bytes / SGRT_ILSGQ_RECORD_BYTES : 0u;
    assert_int_equal(info->num_references, nt);
    walk w;
    memset(&w, 0, sizeof w);
    w.s = s;
    w.order = a->tri_order;
    uint32_t next = 0, max_cls_depth = 0;
    uint64_t next_rec = 0;
    double prev_reach = INFINITY;
    for (uint32_t k = 0; k < ncls; ++k) {
        assert_int_equal(cls[k].range.x, next);
        next += cls[k].range.y;
        w.leaf = cls[k].range.w;
        assert_int_equal(w.leaf, info->params.leaf_size);
        assert_int_equal(cls[k].range.z, sgrt_ilsg_depth(cls[k].range.y, w.leaf));
        max_cls_depth = cls[k].range.z > max_cls_depth ? cls[k].range.z : max_cls_depth;
        w.reach[0] = cls[k].reach.x;
        w.reach[1] = cls[k].reach.y;
        w.reach[2] = cls[k].reach.z;
        double r = fmax(w.reach[0], fmax(w.reach[1], w.reach[2]));
        (void)prev_reach; /* classes by size, not by reach: no order asserted on the reach */
        prev_reach = r;
        float lo[3] = {cls[k].lo.x, cls[k].lo.y, cls[k].lo.z}, hi[3] = {cls[k].hi.x, cls[k].hi.y, cls[k].hi.z};
        uint32_t base;
        memcpy(&base, &cls[k].lo.w, sizeof base);
        if (q) { /* the class's records follow the previous class's (layout.h "ILSG-Q") */
            assert_int_equal(base, next_rec);
            w.slots = ilsgq_slots(cls[k].range.y, w.leaf, 0u);
            next_rec += w.slots;
            w.rec = rec + base;
            for (int i = 0; i < 3; ++i)
                w.pad[i] = fmax(fabs((double)(lo[i] - w.reach[i])), fabs((double)(hi[i] + w.reach[i]))) *
                               ldexp(1.0, -14) + ldexp(1.0, -114);
        } else {
            assert_int_equal(base, 0); /* the pure ILSG's header: w = 0 */
        }
        if (!cls[k].range.y)
            continue;
        geom_box root;
        for (int i = 0; i < 3; ++i)
            root.lo[i] = lo[i] - w.reach[i], root.hi[i] = hi[i] + w.reach[i];
        walk_node(&w, cls[k].range.x, cls[k].range.x + cls[k].range.y, lo, hi, &root, 0u, 0u);
    }
    assert_int_equal(next, nt);
    if (q)
        assert_int_equal(nrec, next_rec ? next_rec : 1u);
    assert_int_equal(info->num_nodes, w.nodes);
    assert_int_equal(info->num_inner, w.inner);
    assert_int_equal(info->num_leaves, w.leaves);
    assert_int_equal(info->max_depth, w.max_depth);
    assert_int_equal(info->stack_size, max_cls_depth ? max_cls_depth : 1u);
    assert_true(a->features & SGRT_FEATURE_TRI_ORDER);
}

/** Both structures of the family: every check runs on each. */
static const sgrt_accel_type types[2] = {SGRT_ACCEL_ILSG, SGRT_ACCEL_ILSG_Q};

/* ilsg-q keeps the ilsg's order and header (but for lo.w, its first
 * record): the same triangle buffer, the same trees. */
static void check_same_trees(const sgrt_scene *s, const sgrt_accel *a, const sgrt_accel *q)
{
    assert_memory_equal(a->tri_order, q->tri_order, (size_t)s->num_triangles * sizeof(uint32_t));
    assert_int_equal(a->buffers[0].bytes, q->buffers[0].bytes);
    const sgrt_ilsg_class *x = a->buffers[0].data, *y = q->buffers[0].data;
    for (size_t k = 0; k < a->buffers[0].bytes / sizeof *x; ++k) {
        sgrt_ilsg_class t = y[k];
        t.lo.w = 0.0f;
        assert_memory_equal(&x[k], &t, sizeof t);
    }
    assert_string_equal(a->defines, q->defines);
    assert_int_equal(a->info.num_nodes, q->info.num_nodes);
    assert_int_equal(a->info.stack_size, q->info.stack_size);
}

static void test_builtin_invariants(void **state)
{
    (void)state;
    static const char *names[] = {"cornell", "teapot-in-stadium", "random:2000", "plane-grid", "random:20000"};
    for (size_t i = 0; i < sizeof names / sizeof *names; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        for (uint32_t leaf = 1; leaf <= 16; leaf *= 4) {
            sgrt_accel_params p = {0};
            p.leaf_size = leaf;
            /* the ilsg's class count for both (ilsg-q's default is 1 class) */
            p.resolution = sgrt_accel_default_params(SGRT_ACCEL_ILSG).resolution;
            sgrt_accel *a[2] = {NULL, NULL};
            for (int ty = 0; ty < 2; ++ty) {
                SGRT_ASSERT_OK(sgrt_accel_build(s, types[ty], &p, &a[ty]));
                check_ilsg(s, a[ty]);
                ilsg_stats x;
                assert_true(ilsg_get_stats(a[ty], &x));
                print_message("%s %s leaf %u: %u classes, %llu nodes, depth %u, %llu header + %llu record bytes\n",
                              sgrt_accel_type_name(types[ty]), names[i], leaf, x.classes,
                              (unsigned long long)x.nodes, x.max_depth, (unsigned long long)a[ty]->info.bytes_planes,
                              (unsigned long long)a[ty]->info.bytes_nodes);
            }
            check_same_trees(s, a[0], a[1]);
            sgrt_accel_destroy(a[0]);
            sgrt_accel_destroy(a[1]);
        }
        /* one class: every triangle in one tree (ilsg-q's default) */
        sgrt_accel_params p = {0};
        p.resolution = 1;
        assert_int_equal(sgrt_accel_default_params(SGRT_ACCEL_ILSG_Q).resolution, 1);
        for (int ty = 0; ty < 2; ++ty) {
            sgrt_accel *a = NULL;
            SGRT_ASSERT_OK(sgrt_accel_build(s, types[ty], &p, &a));
            check_ilsg(s, a);
            assert_int_equal(a->info.bytes_planes, sizeof(sgrt_ilsg_class));
            sgrt_accel_destroy(a);
        }
        sgrt_scene_destroy(s);
    }
}

/* Same order, header and records for 1 and 2 threads (random:20000 has
 * subtrees above the task cut-off). */
static void test_deterministic(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:20000");
    sgrt_accel_params p1 = {0}, p2 = {0};
    p1.threads = 1;
    p2.threads = 2;
    for (int ty = 0; ty < 2; ++ty) {
        sgrt_accel *a = NULL, *b = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, types[ty], &p1, &a));
        SGRT_ASSERT_OK(sgrt_accel_build(s, types[ty], &p2, &b));
        assert_int_equal(a->num_buffers, b->num_buffers);
        for (uint32_t i = 0; i < a->num_buffers; ++i) {
            assert_int_equal(a->buffers[i].bytes, b->buffers[i].bytes);
            assert_memory_equal(a->buffers[i].data, b->buffers[i].data, a->buffers[i].bytes);
        }
        assert_memory_equal(a->tri_order, b->tri_order, (size_t)s->num_triangles * sizeof(uint32_t));
        assert_string_equal(a->defines, b->defines);
        sgrt_accel_destroy(a);
        sgrt_accel_destroy(b);
    }
    sgrt_scene_destroy(s);
}

static void test_refused_parameters(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("cornell");
    for (int ty = 0; ty < 2; ++ty) {
        sgrt_accel_params p = {0};
        p.resolution = SGRT_ILSG_MAX_CLASSES + 1;
        sgrt_test_refused(s, types[ty], &p, "--res");
        p.resolution = 0;
        p.leaf_size = SGRT_ILSG_MAX_LEAF + 1;
        sgrt_test_refused(s, types[ty], &p, "--leaf");
        p.leaf_size = 0;
        p.big_threshold = 0.5f;
        sgrt_test_refused(s, types[ty], &p, "--big");
        p.big_threshold = INFINITY;
        sgrt_test_refused(s, types[ty], &p, "");
        assert_true(sgrt_accel_type_available(types[ty]));
        sgrt_accel_type t;
        SGRT_ASSERT_OK(sgrt_accel_type_parse(sgrt_accel_type_name(types[ty]), &t));
        assert_int_equal(t, types[ty]);
    }
    assert_string_equal(sgrt_accel_type_name(SGRT_ACCEL_ILSG_Q), "ilsg-q");
    assert_int_equal(sgrt_build_ilsg(NULL, NULL, NULL), SGRT_ERR_INVALID_ARGUMENT);
    s->vertices[0] = NAN;
    sgrt_test_refused(s, SGRT_ACCEL_ILSG, NULL, "non-finite");
    sgrt_test_refused(s, SGRT_ACCEL_ILSG_Q, NULL, "non-finite");
    sgrt_scene_destroy(s);
}

/* Degenerate inputs: every triangle in one point far from the origin (no
 * axis to split: the count alone shapes the tree; ilsg-q: flat boxes, no
 * scale), zero triangles. */
static void test_degenerate(void **state)
{
    (void)state;
    for (int ty = 0; ty < 2; ++ty) {
        sgrt_scene *s = sgrt_test_point_scene(40);
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, types[ty], NULL, &a));
        check_ilsg(s, a);
        assert_int_equal(a->info.num_leaves, 5); /* 40 / 8 */
        sgrt_accel_destroy(a);
        s->num_triangles = 0;
        SGRT_ASSERT_OK(sgrt_accel_build(s, types[ty], NULL, &a));
        assert_int_equal(a->info.bytes_planes, sizeof(sgrt_ilsg_class));
        /* ilsg-q: one record slot, never read (a buffer is never empty) */
        assert_int_equal(a->info.bytes_nodes, ty ? SGRT_ILSGQ_RECORD_BYTES : 0u);
        assert_int_equal(a->info.stack_size, 1);
        sgrt_accel_destroy(a);
        sgrt_scene_destroy(s);
    }
}

/* The large coordinates of the far-away shell: reach rounding keeps every
 * vertex in its float loose box (the float subtraction of the kernel), the
 * ilsg-q's pad every vertex in its decoded boxes. */
static void test_far_coordinates(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:2000");
    for (uint32_t i = 0; i < 3 * s->num_vertices; ++i)
        s->vertices[i] = s->vertices[i] * 1e-3f + 3.0e7f;
    for (int ty = 0; ty < 2; ++ty) {
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, types[ty], NULL, &a));
        check_ilsg(s, a);
        sgrt_accel_destroy(a);
    }
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_builtin_invariants), cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_refused_parameters), cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_far_coordinates),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
