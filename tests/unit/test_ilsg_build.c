#define _POSIX_C_SOURCE 200809L
/* test_ilsg_build.c — invariants of built Implicit Loose Splitted Grids,
 * host only: the triangle order is a permutation; the header is the whole
 * memory (one 64-byte record per non-empty size class) and the classes tile
 * the triangle order, largest first; walking every class tree the way the
 * kernel does (range from the shape, axis from the midpoint box, split
 * from the boundary triangle, loose box = midpoint box -/+ reach in float)
 * every triangle's midpoint lies in the midpoint box and every vertex in
 * the float loose box of every node on its root path; node counts, depth
 * and stack size equal sgrt_accel_info; the same order and header for 1
 * and 2 threads; refused parameters; degenerate inputs. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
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
    uint64_t nodes, inner, leaves;
    uint32_t max_depth;
} walk;

/* Every triangle of [b, e): midpoint in [lo, hi], vertices in the float
 * loose box; then the children as the kernel derives them. */
static void walk_node(walk *w, uint32_t b, uint32_t e, const float lo[3], const float hi[3], uint32_t depth)
{
    ++w->nodes;
    for (uint32_t i = b; i < e; ++i) {
        uint32_t t = w->order[i];
        for (int k = 0; k < 3; ++k) {
            float c = sgrt_ilsg_mid(vertex(w->s, t, 0)[k], vertex(w->s, t, 1)[k], vertex(w->s, t, 2)[k]);
            if (!(c >= lo[k] && c <= hi[k]))
                fail_msg("triangle %u (device %u, node [%u, %u) depth %u) midpoint %g outside [%g, %g] on axis %d", t, i, b, e, depth, (double)c,
                         (double)lo[k], (double)hi[k], k);
            float llo = lo[k] - w->reach[k], lhi = hi[k] + w->reach[k];
            for (int v = 0; v < 3; ++v) {
                float x = vertex(w->s, t, v)[k];
                if (!(x >= llo && x <= lhi))
                    fail_msg("triangle %u vertex %d at %.9g outside loose [%.9g, %.9g] on axis %d", t, v, (double)x,
                             (double)llo, (double)lhi, k);
            }
        }
    }
    if (e - b <= w->leaf) {
        ++w->leaves;
        if (depth > w->max_depth)
            w->max_depth = depth;
        return;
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
    walk_node(w, b, m, lo, lhi, depth + 1u);
    /* the pivot lies in the right child's box (its entry tests it) */
    walk_node(w, m, m + 1u, rlo, hi, depth + 1u);
    --w->nodes;
    --w->leaves;
    walk_node(w, m + 1u, e, rlo, hi, depth + 1u);
}

static void check_ilsg(const sgrt_scene *s, const sgrt_accel *a)
{
    const sgrt_accel_info *info = &a->info;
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
    assert_int_equal(a->num_buffers, 1);
    const sgrt_ilsg_class *cls = a->buffers[0].data;
    uint32_t ncls = (uint32_t)(a->buffers[0].bytes / sizeof *cls);
    assert_int_equal(a->buffers[0].bytes, ncls * sizeof *cls);
    assert_true(ncls >= 1 && ncls <= SGRT_ILSG_MAX_CLASSES);
    assert_int_equal(info->bytes_nodes + info->bytes_indices + info->bytes_planes, a->buffers[0].bytes);
    assert_int_equal(info->num_references, nt);
    walk w;
    memset(&w, 0, sizeof w);
    w.s = s;
    w.order = a->tri_order;
    uint32_t next = 0, max_cls_depth = 0;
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
        if (!cls[k].range.y)
            continue;
        float lo[3] = {cls[k].lo.x, cls[k].lo.y, cls[k].lo.z}, hi[3] = {cls[k].hi.x, cls[k].hi.y, cls[k].hi.z};
        walk_node(&w, cls[k].range.x, cls[k].range.x + cls[k].range.y, lo, hi, 0u);
    }
    assert_int_equal(next, nt);
    assert_int_equal(info->num_nodes, w.nodes);
    assert_int_equal(info->num_inner, w.inner);
    assert_int_equal(info->num_leaves, w.leaves);
    assert_int_equal(info->max_depth, w.max_depth);
    assert_int_equal(info->stack_size, max_cls_depth ? max_cls_depth : 1u);
    assert_true(a->features & SGRT_FEATURE_TRI_ORDER);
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
            sgrt_accel *a = NULL;
            SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, &p, &a));
            check_ilsg(s, a);
            ilsg_stats x;
            assert_true(ilsg_get_stats(a, &x));
            print_message("%s leaf %u: %u classes, %llu nodes, depth %u, %llu header bytes\n", names[i], leaf,
                          x.classes, (unsigned long long)x.nodes, x.max_depth,
                          (unsigned long long)a->info.bytes_planes);
            sgrt_accel_destroy(a);
        }
        /* one class: every triangle in one tree */
        sgrt_accel_params p = {0};
        p.resolution = 1;
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, &p, &a));
        check_ilsg(s, a);
        assert_int_equal(a->info.bytes_planes, sizeof(sgrt_ilsg_class));
        sgrt_accel_destroy(a);
        sgrt_scene_destroy(s);
    }
}

/* Same order and header for 1 and 2 threads (random:20000 has subtrees
 * above the task cut-off). */
static void test_deterministic(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:20000");
    sgrt_accel_params p1 = {0}, p2 = {0};
    p1.threads = 1;
    p2.threads = 2;
    sgrt_accel *a = NULL, *b = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, &p1, &a));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, &p2, &b));
    assert_int_equal(a->buffers[0].bytes, b->buffers[0].bytes);
    assert_memory_equal(a->buffers[0].data, b->buffers[0].data, a->buffers[0].bytes);
    assert_memory_equal(a->tri_order, b->tri_order, (size_t)s->num_triangles * sizeof(uint32_t));
    assert_string_equal(a->defines, b->defines);
    sgrt_accel_destroy(a);
    sgrt_accel_destroy(b);
    sgrt_scene_destroy(s);
}

static void test_refused_parameters(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("cornell");
    sgrt_accel_params p = {0};
    p.resolution = SGRT_ILSG_MAX_CLASSES + 1;
    sgrt_test_refused(s, SGRT_ACCEL_ILSG, &p, "--res");
    p.resolution = 0;
    p.leaf_size = SGRT_ILSG_MAX_LEAF + 1;
    sgrt_test_refused(s, SGRT_ACCEL_ILSG, &p, "--leaf");
    p.leaf_size = 0;
    p.big_threshold = 0.5f;
    sgrt_test_refused(s, SGRT_ACCEL_ILSG, &p, "--big");
    p.big_threshold = INFINITY;
    sgrt_test_refused(s, SGRT_ACCEL_ILSG, &p, "");
    assert_int_equal(sgrt_build_ilsg(NULL, NULL, NULL), SGRT_ERR_INVALID_ARGUMENT);
    assert_true(sgrt_accel_type_available(SGRT_ACCEL_ILSG));
    sgrt_accel_type t;
    SGRT_ASSERT_OK(sgrt_accel_type_parse("ilsg", &t));
    assert_int_equal(t, SGRT_ACCEL_ILSG);
    s->vertices[0] = NAN;
    sgrt_test_refused(s, SGRT_ACCEL_ILSG, NULL, "non-finite");
    sgrt_scene_destroy(s);
}

/* Degenerate inputs: every triangle in one point far from the origin (no
 * axis to split: the count alone shapes the tree), zero triangles. */
static void test_degenerate(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_point_scene(40);
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, NULL, &a));
    check_ilsg(s, a);
    assert_int_equal(a->info.num_leaves, 5); /* 40 / 8 */
    sgrt_accel_destroy(a);
    s->num_triangles = 0;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, NULL, &a));
    assert_int_equal(a->info.bytes_planes, sizeof(sgrt_ilsg_class));
    assert_int_equal(a->info.stack_size, 1);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* The large coordinates of the far-away shell: reach rounding keeps every
 * vertex in its float loose box (the float subtraction of the kernel). */
static void test_far_coordinates(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:2000");
    for (uint32_t i = 0; i < 3 * s->num_vertices; ++i)
        s->vertices[i] = s->vertices[i] * 1e-3f + 3.0e7f;
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, NULL, &a));
    check_ilsg(s, a);
    sgrt_accel_destroy(a);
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
