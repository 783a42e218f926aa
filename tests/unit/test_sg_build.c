/* test_sg_build.c — invariants of built Splitted Grids (sg and sg-sah), on
 * the host only: every node reached once, offsets and counts consistent with
 * sgrt_accel_info, planes containing the primitives they bound, every
 * primitive reachable from every cell it overlaps (points sampled on each
 * triangle, every cell containing the point must reference it), the stack
 * bound, deterministic output for 1 and 2 threads, refused parameters, the
 * deepest tree the builder makes, degenerate inputs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "accel/sg_internal.h"
#include "scene/scene.h"
#include "support.h"

typedef struct walk {
    const uint32_t *nodes;
    const uint32_t *indices;
    const float *planes;
    uint64_t num_nodes, num_indices, num_inner;
    uint8_t *seen;      /* per node */
    uint8_t *plane_seen;
    uint64_t inner, leaves, refs, depth_sum;
    uint32_t max_depth, max_stack;
    double area;
} walk;

static double box_area(const float lo[3], const float hi[3])
{
    double d[3];
    for (int k = 0; k < 3; ++k)
        d[k] = hi[k] > lo[k] ? (double)hi[k] - lo[k] : 0.0;
    return 2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
}

static float boundary(float p0, float p1, uint32_t r, uint32_t i)
{
    if (i == 0)
        return p0;
    if (i >= r)
        return p1;
    float w = (p1 - p0) / (float)r;
    return p0 + (float)i * w;
}

static void walk_node(walk *w, uint32_t node, uint32_t depth, uint32_t path, float lo[3], float hi[3])
{
    sgrt_test_visit(w->seen, w->num_nodes, node);
    w->area += box_area(lo, hi);
    uint32_t w0 = w->nodes[2 * node], w1 = w->nodes[2 * node + 1];
    if (sgrt_sg_is_leaf(w0)) {
        uint32_t n = sgrt_sg_count(w0);
        assert_true((uint64_t)w1 + n <= w->num_indices);
        w->leaves++;
        w->refs += n;
        w->depth_sum += depth;
        if (depth > w->max_depth)
            w->max_depth = depth;
        return;
    }
    uint32_t a = sgrt_sg_axis(w0), r = sgrt_sg_res(w0), pl = sgrt_sg_plane(w0);
    assert_true(a < 3);
    assert_true(r >= 2 && r <= SGRT_SG_MAX_RES);
    sgrt_test_visit(w->plane_seen, w->num_inner, pl);
    assert_true((uint64_t)w1 + r <= w->num_nodes);
    assert_true(w1 > node);
    w->inner++;
    path += r - 1;
    if (path > w->max_stack)
        w->max_stack = path;
    float p0 = w->planes[SGRT_SG_PLANE_HEADER + 2 * pl], p1 = w->planes[SGRT_SG_PLANE_HEADER + 2 * pl + 1];
    assert_true(p0 < p1);
    for (uint32_t i = 0; i < r; ++i) {
        float clo[3], chi[3];
        memcpy(clo, lo, sizeof clo);
        memcpy(chi, hi, sizeof chi);
        clo[a] = boundary(p0, p1, r, i);
        chi[a] = boundary(p0, p1, r, i + 1);
        walk_node(w, w1 + i, depth + 1, path, clo, chi);
    }
}

static int leaf_has(const walk *w, uint32_t node, uint32_t prim)
{
    uint32_t w0 = w->nodes[2 * node], w1 = w->nodes[2 * node + 1];
    for (uint32_t j = 0; j < sgrt_sg_count(w0); ++j)
        if (w->indices[w1 + j] == prim)
            return 1;
    return 0;
}

/* Point p on triangle prim: every cell containing p references prim, and
 * every plane pair on the way contains p. Returns the leaves found. */
static int find_point(const walk *w, uint32_t node, const double p[3], uint32_t prim)
{
    uint32_t w0 = w->nodes[2 * node], w1 = w->nodes[2 * node + 1];
    if (sgrt_sg_is_leaf(w0)) {
        if (!leaf_has(w, node, prim))
            fail_msg("leaf %u misses primitive %u at (%.9g %.9g %.9g)", node, prim, p[0], p[1], p[2]);
        return 1;
    }
    uint32_t a = sgrt_sg_axis(w0), r = sgrt_sg_res(w0), pl = sgrt_sg_plane(w0);
    float p0 = w->planes[SGRT_SG_PLANE_HEADER + 2 * pl], p1 = w->planes[SGRT_SG_PLANE_HEADER + 2 * pl + 1];
    if (!(p[a] >= p0 && p[a] <= p1))
        fail_msg("node %u planes [%.9g, %.9g] (axis %u) exclude primitive %u at %.9g", node, (double)p0,
                 (double)p1, a, prim, p[a]);
    int found = 0;
    for (uint32_t i = 0; i < r; ++i)
        if (p[a] >= boundary(p0, p1, r, i) && p[a] <= boundary(p0, p1, r, i + 1))
            found += find_point(w, w1 + i, p, prim);
    assert_true(found > 0);
    return found;
}

static void find_from_root(const void *w, uint32_t t, const double p[3])
{
    find_point(w, 0, p, t);
}

static void check_tree(const sgrt_scene *s, const sgrt_accel *acc)
{
    const struct sgrt_accel *a = acc;
    assert_int_equal(a->num_buffers, 3);
    walk w = {0};
    w.nodes = a->buffers[0].data;
    w.indices = a->buffers[1].data;
    w.planes = a->buffers[2].data;
    w.num_nodes = a->buffers[0].bytes / 8;
    w.num_indices = a->info.num_references;
    w.num_inner = (a->buffers[2].bytes / 4 - SGRT_SG_PLANE_HEADER) / 2;
    assert_int_equal(a->info.num_nodes, w.num_nodes);
    assert_int_equal(a->info.bytes_nodes, a->buffers[0].bytes);
    assert_int_equal(a->info.bytes_planes, a->buffers[2].bytes);
    assert_int_equal(a->info.bytes_indices, 4 * a->info.num_references);
    assert_int_equal(a->info.bytes_planes, 4 * (SGRT_SG_PLANE_HEADER + 2 * a->info.num_inner));
    w.seen = calloc(w.num_nodes, 1);
    w.plane_seen = calloc(w.num_inner + 1, 1);
    float lo[3], hi[3];
    for (int k = 0; k < 3; ++k)
        lo[k] = w.planes[k], hi[k] = w.planes[4 + k];
    walk_node(&w, 0, 0, 0, lo, hi);
    for (uint64_t i = 0; i < w.num_nodes; ++i)
        assert_true(w.seen[i]);
    assert_int_equal(w.inner, a->info.num_inner);
    assert_int_equal(w.leaves, a->info.num_leaves);
    assert_int_equal(w.inner + w.leaves, a->info.num_nodes);
    assert_int_equal(w.refs, a->info.num_references);
    assert_int_equal(w.max_depth, a->info.max_depth);
    assert_int_equal(w.max_stack ? w.max_stack : 1, a->info.stack_size);
    assert_true(fabs(a->info.mean_leaf_depth - (double)w.depth_sum / (double)w.leaves) < 1e-9);
    assert_true(a->info.surface_area > 0.0 || s->num_triangles == 0 || a->info.num_nodes == 1 ||
                box_area(lo, hi) == 0.0);
    assert_true(a->info.sah_cost >= 0.0);
    assert_true(a->info.num_references >= s->num_triangles);
    /* every primitive reachable from every cell containing a point of it */
    sgrt_test_each_triangle_point(s, 12345, find_from_root, &w);
    free(w.seen);
    free(w.plane_seen);
}

static void build_check(const sgrt_scene *s, sgrt_accel_type type, const sgrt_accel_params *p)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, p, &a));
    check_tree(s, a);
    sgrt_accel_destroy(a);
}

static void test_invariants_builtin(void **state)
{
    (void)state;
    const char *names[] = {"cornell", "random:2000", "one-triangle", "empty",  "plane-grid", "teapot-in-stadium",
                           "sphere:3", "point",      "needles",      "huge",   "tiny",       "cube"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        build_check(s, SGRT_ACCEL_SG, NULL);
        build_check(s, SGRT_ACCEL_SG_SAH, NULL);
        sgrt_scene_destroy(s);
    }
}

static void test_invariants_params(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:2000");
    sgrt_accel_params p = {0};
    p.resolution = 2, p.max_depth = 20, p.leaf_size = 1;
    build_check(s, SGRT_ACCEL_SG, &p);
    p.resolution = 32, p.max_depth = 3;
    build_check(s, SGRT_ACCEL_SG, &p);
    p.resolution = 5, p.max_depth = 8, p.leaf_size = 2;
    build_check(s, SGRT_ACCEL_SG, &p);
    p = (sgrt_accel_params){0};
    p.resolution = 4, p.cost_traversal = 0.3f, p.cost_intersect = 2.0f;
    build_check(s, SGRT_ACCEL_SG_SAH, &p);
    p.resolution = 32, p.max_depth = 10;
    build_check(s, SGRT_ACCEL_SG_SAH, &p);
    sgrt_scene_destroy(s);
}

/* Same arrays and figures for 1 and 2 threads. */
static void test_deterministic(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:20000");
    for (int sah = 0; sah < 2; ++sah) {
        sgrt_accel *a = NULL, *b = NULL;
        sgrt_accel_params p1 = {0}, p2 = {0};
        p1.threads = 1;
        p2.threads = 2;
        sgrt_accel_type type = sah ? SGRT_ACCEL_SG_SAH : SGRT_ACCEL_SG;
        SGRT_ASSERT_OK(sgrt_accel_build(s, type, &p1, &a));
        SGRT_ASSERT_OK(sgrt_accel_build(s, type, &p2, &b));
        assert_true(a->info.num_nodes > 1000); /* big enough to use tasks */
        sgrt_test_same_arrays(a, b);
        assert_true(a->info.surface_area == b->info.surface_area);
        assert_true(a->info.sah_cost == b->info.sah_cost);
        assert_int_equal(a->info.num_references, b->info.num_references);
        assert_int_equal(a->info.stack_size, b->info.stack_size);
        sgrt_accel_destroy(a);
        sgrt_accel_destroy(b);
    }
    sgrt_scene_destroy(s);
}

static void test_refused(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("cornell");
    sgrt_accel *a = NULL;
    sgrt_test_refused(s, SGRT_ACCEL_SG, &(sgrt_accel_params){.resolution = 33}, "resolution");
    sgrt_test_refused(s, SGRT_ACCEL_SG_SAH, &(sgrt_accel_params){.resolution = 1}, "");
    sgrt_test_refused(s, SGRT_ACCEL_SG, &(sgrt_accel_params){.resolution = 8, .max_depth = 65}, "depth");
    assert_null(a);
    assert_int_equal(sgrt_build_sg(NULL, NULL, NULL), SGRT_ERR_INVALID_ARGUMENT);
    assert_true(sgrt_accel_type_available(SGRT_ACCEL_SG));
    assert_true(sgrt_accel_type_available(SGRT_ACCEL_SG_SAH));
    sgrt_scene_destroy(s);
}

/* A scene that exceeds the 24-bit plane index is refused naming the limit.
 * Reaching 2^24 inner nodes takes gigabytes, so the test lowers the limit
 * the builder checks (the message still names the field). */
static void test_limit_refused(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:2000");
    sgrt_accel *a = NULL;
    sg_set_inner_limit_for_tests(100);
    sgrt_status st = sgrt_accel_build(s, SGRT_ACCEL_SG, NULL, &a);
    sg_set_inner_limit_for_tests(0);
    assert_int_equal(st, SGRT_ERR_LIMIT);
    assert_non_null(strstr(sgrt_last_error(), "24-bit plane index"));
    assert_null(a);
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG, NULL, &a));
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

static void test_deepest_tree(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_sg_deep_scene();
    sgrt_accel *a = NULL;
    sgrt_accel_params p = {0};
    p.resolution = 32, p.max_depth = 64, p.leaf_size = 1;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG, &p, &a));
    /* The vertex path is split until the cells reach the float pads (depth
     * 38 here); every level on it pushes r - 1 = 31 entries. */
    assert_true(a->info.max_depth >= 32);
    assert_int_equal(a->info.stack_size, a->info.max_depth * 31);
    check_tree(s, a);
    sgrt_accel_destroy(a);
    p.resolution = 16, p.max_depth = 64, p.cost_traversal = 0.01f;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH, &p, &a));
    check_tree(s, a);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_invariants_builtin), cmocka_unit_test(test_invariants_params),
        cmocka_unit_test(test_deterministic),      cmocka_unit_test(test_refused),
        cmocka_unit_test(test_limit_refused),      cmocka_unit_test(test_deepest_tree),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
