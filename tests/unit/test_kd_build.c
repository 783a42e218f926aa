/* test_kd_build.c — the SAH kD-tree builder on the host: structure
 * invariants, figures, every triangle reachable at its own centroid,
 * deterministic output for 1 and 2 threads, the depth limit and the stack
 * bound, degenerate and flat inputs, the binned search on ties at its bin
 * borders, and the errors. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "scene/scene.h"
#include "support.h"

static sgrt_accel *build(const sgrt_scene *s, const sgrt_accel_params *p)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_KD, p, &a));
    return a;
}

static const sgrt_kd_node *nodes_of(const sgrt_accel *a) { return a->buffers[0].data; }
static const uint32_t *indices_of(const sgrt_accel *a) { return a->buffers[1].data; }

static float split_of(sgrt_kd_node n)
{
    float f;
    memcpy(&f, &n.word0, sizeof f);
    return f;
}

/* Walk the tree checking ranges; returns the deepest leaf depth. */
static uint32_t walk(const sgrt_accel *a, uint32_t node, uint32_t depth, uint64_t *refs, uint64_t *leaves,
                     const float lo[3], const float hi[3])
{
    const sgrt_kd_node *nodes = nodes_of(a);
    uint64_t num_nodes = a->info.num_nodes;
    assert_true(node < num_nodes);
    sgrt_kd_node n = nodes[node];
    if (sgrt_kd_is_leaf(n.word1)) {
        uint32_t count = sgrt_kd_payload(n.word1);
        ++*leaves;
        *refs += count;
        for (uint32_t i = 0; i < count; ++i) {
            uint32_t prim = count == 1 ? n.word0 : indices_of(a)[n.word0 + i];
            if (count >= 2)
                assert_true(n.word0 + i < a->info.bytes_indices / 4);
            assert_true(prim < a->scene->num_triangles);
        }
        return depth;
    }
    uint32_t axis = sgrt_kd_axis(n.word1), first = sgrt_kd_payload(n.word1);
    float p = split_of(n);
    assert_true(axis < 3);
    assert_true(first + 1 < num_nodes);
    assert_true(first > node);
    assert_true(p > lo[axis] && p < hi[axis]); /* strictly inside: every split makes progress */
    float llo[3], lhi[3], rlo[3], rhi[3];
    memcpy(llo, lo, sizeof llo);
    memcpy(lhi, hi, sizeof lhi);
    memcpy(rlo, lo, sizeof rlo);
    memcpy(rhi, hi, sizeof rhi);
    lhi[axis] = p;
    rlo[axis] = p;
    uint32_t d0 = walk(a, first, depth + 1, refs, leaves, llo, lhi);
    uint32_t d1 = walk(a, first + 1, depth + 1, refs, leaves, rlo, rhi);
    return d0 > d1 ? d0 : d1;
}

/* Does some leaf containing point x reference prim? (both sides on a plane) */
static int point_reaches(const sgrt_accel *a, uint32_t node, const double x[3], uint32_t prim)
{
    sgrt_kd_node n = nodes_of(a)[node];
    if (sgrt_kd_is_leaf(n.word1)) {
        uint32_t count = sgrt_kd_payload(n.word1);
        for (uint32_t i = 0; i < count; ++i)
            if ((count == 1 ? n.word0 : indices_of(a)[n.word0 + i]) == prim)
                return 1;
        return 0;
    }
    uint32_t axis = sgrt_kd_axis(n.word1), first = sgrt_kd_payload(n.word1);
    double p = split_of(n);
    int r = 0;
    if (x[axis] <= p)
        r |= point_reaches(a, first, x, prim);
    if (!r && x[axis] >= p)
        r |= point_reaches(a, first + 1, x, prim);
    return r;
}

static void check_tree(const sgrt_scene *s, const sgrt_accel *a)
{
    const sgrt_accel_info *info = &a->info;
    float lo[3], hi[3];
    const float *box = a->buffers[2].data;
    for (int k = 0; k < 3; ++k)
        lo[k] = box[k], hi[k] = box[4 + k];
    assert_int_equal(a->num_buffers, 3);
    assert_int_equal(a->buffers[0].bytes, info->num_nodes * sizeof(sgrt_kd_node));
    assert_int_equal(info->bytes_nodes, info->num_nodes * 8);
    assert_int_equal(info->bytes_planes, 32);
    assert_int_equal(info->num_nodes, info->num_inner + info->num_leaves);
    assert_int_equal(info->num_leaves, info->num_inner + 1);
    uint64_t refs = 0, leaves = 0;
    uint32_t depth = 0;
    if (s->num_triangles) {
        depth = walk(a, 0, 0, &refs, &leaves, lo, hi);
        assert_int_equal(leaves, info->num_leaves);
        assert_int_equal(refs, info->num_references);
    }
    assert_int_equal(depth, info->max_depth);
    assert_true(info->max_depth <= info->params.max_depth);
    assert_true(info->stack_size >= info->max_depth && info->stack_size >= 1);
    assert_true(info->surface_area >= 0.0 && isfinite(info->sah_cost));
    /* Each triangle is found at its centroid (perfect splits drop nothing needed). */
    for (uint32_t i = 0; i < s->num_triangles; ++i) {
        double c[3] = {0, 0, 0};
        for (int v = 0; v < 3; ++v)
            for (int k = 0; k < 3; ++k)
                c[k] += s->vertices[3 * s->indices[3 * i + v] + k] / 3.0;
        if (!point_reaches(a, 0, c, i))
            fail_msg("triangle %u is not referenced in a leaf containing its centroid", i);
    }
}

static void test_available(void **state)
{
    (void)state;
    assert_true(sgrt_accel_type_available(SGRT_ACCEL_KD));
    sgrt_accel_type t;
    SGRT_ASSERT_OK(sgrt_accel_type_parse("kd", &t));
    assert_int_equal(t, SGRT_ACCEL_KD);
    assert_int_equal(sgrt_build_kd(NULL, NULL, NULL), SGRT_ERR_INVALID_ARGUMENT);
    sgrt_accel_params p = sgrt_accel_default_params(SGRT_ACCEL_KD);
    assert_int_equal(p.max_depth, 25);
}

static void test_invariants_builtin(void **state)
{
    (void)state;
    const char *names[] = {"cornell", "random:2000", "teapot-in-stadium", "sphere:3", "one-triangle", "empty",
                           "plane-grid", "cube", "point", "needles", "huge", "tiny"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        sgrt_accel *a = build(s, NULL);
        check_tree(s, a);
        if (s->num_triangles > 100)
            assert_true(a->info.num_inner > 0);
        sgrt_accel_destroy(a);
        sgrt_scene_destroy(s);
    }
}

static void test_figures(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:2000");
    sgrt_accel *a = build(s, NULL);
    sgrt_accel_info info;
    sgrt_accel_get_info(a, &info);
    assert_true(info.num_references >= s->num_triangles);
    assert_true(info.mean_leaf_depth > 1.0 && info.mean_leaf_depth <= info.max_depth);
    assert_true(info.surface_area > 0.0);
    /* Normalised SAH cost of a useful tree: far below intersecting everything. */
    assert_true(info.sah_cost > 0.0 && info.sah_cost < 0.1 * 1.5 * s->num_triangles);
    assert_int_equal(info.bytes_triangles, 48u * s->num_triangles);
    assert_true(info.build_seconds >= 0.0);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

static void test_deterministic_threads(void **state)
{
    (void)state;
    const char *names[] = {"random:2000", "teapot-in-stadium", "sphere:4"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        sgrt_accel_params p1 = {0}, p2 = {0};
        p1.threads = 1;
        p2.threads = 2;
        sgrt_accel *a = build(s, &p1), *b = build(s, &p2);
        sgrt_test_same_arrays(a, b);
        sgrt_accel_destroy(a);
        sgrt_accel_destroy(b);
        sgrt_scene_destroy(s);
    }
}

/* A scene whose SAH tree wants to be deeper than the limit: triangle i is
 * triangle 0 scaled by 2^-i towards the origin, each cut off on its own. */
static sgrt_scene *kd_deep_scene(uint32_t n)
{
    sgrt_scene *s = sgrt_test_soup("test:deep", n);
    for (uint32_t i = 0; i < n; ++i) {
        float x = ldexpf(1.0f, -(int)i), w = 0.25f * x;
        float v[9] = {x, 0, 0, x + w, 0, x, x, x, 0.5f * x};
        memcpy(&s->vertices[9 * i], v, sizeof v);
    }
    sgrt_scene_frame_camera(s);
    return s;
}

static void test_depth_limit(void **state)
{
    (void)state;
    sgrt_scene *s = kd_deep_scene(60);
    sgrt_accel *a = build(s, NULL);
    check_tree(s, a);
    assert_int_equal(a->info.max_depth, 25); /* the default limit is reached */
    assert_int_equal(a->info.stack_size, 25);
    sgrt_accel_destroy(a);
    sgrt_accel_params p = {0};
    p.max_depth = 64;
    a = build(s, &p);
    check_tree(s, a);
    assert_true(a->info.max_depth > 25 && a->info.max_depth <= 64);
    assert_true(a->info.stack_size >= a->info.max_depth);
    sgrt_accel_destroy(a);
    p.max_depth = 65;
    sgrt_test_refused(s, SGRT_ACCEL_KD, &p, "");
    sgrt_scene_destroy(s);
}

static void test_non_finite_rejected(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("cornell");
    s->vertices[4] = NAN;
    sgrt_test_refused(s, SGRT_ACCEL_KD, NULL, "non-finite");
    s->vertices[4] = INFINITY;
    sgrt_test_refused(s, SGRT_ACCEL_KD, NULL, "");
    sgrt_scene_destroy(s);
}

/* Flat scene: all triangles planar on z; the root box has zero width there. */
static void test_flat_and_point(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("plane-grid");
    sgrt_accel *a = build(s, NULL);
    check_tree(s, a);
    for (uint64_t i = 0; i < a->info.num_nodes; ++i)
        if (!sgrt_kd_is_leaf(nodes_of(a)[i].word1))
            assert_int_not_equal(sgrt_kd_axis(nodes_of(a)[i].word1), 2);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
    s = sgrt_test_builtin("point");
    a = build(s, NULL);
    assert_int_equal(a->info.num_nodes, 1);
    assert_int_equal(a->info.num_references, s->num_triangles);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* A lattice of unit quads in the planes z = 0..64 over [0, 4]^2: 2080
 * triangles, so the top nodes take the binned split search, with planar
 * triangles and triangle edges lying exactly on bin borders (the root box
 * is 4 x 4 x 64 and the borders fall on integers there). */
static sgrt_scene *kd_lattice_scene(void)
{
    const uint32_t layers = 65, side = 4, n = layers * side * side * 2;
    sgrt_scene *s = sgrt_test_soup("test:lattice", n);
    uint32_t t = 0;
    for (uint32_t z = 0; z < layers; ++z)
        for (uint32_t y = 0; y < side; ++y)
            for (uint32_t x = 0; x < side; ++x) {
                float X = (float)x, Y = (float)y, Z = (float)z;
                float q[2][9] = {{X, Y, Z, X + 1, Y, Z, X + 1, Y + 1, Z}, {X, Y, Z, X + 1, Y + 1, Z, X, Y + 1, Z}};
                for (int h = 0; h < 2; ++h, ++t)
                    memcpy(&s->vertices[9 * (size_t)t], q[h], sizeof q[h]);
            }
    sgrt_scene_frame_camera(s);
    return s;
}

/* The binned search (large nodes): invariants, thread-count determinism, and
 * a useful cost on a scene full of ties on the bin borders. */
static void test_binned_lattice(void **state)
{
    (void)state;
    sgrt_scene *s = kd_lattice_scene();
    sgrt_accel_params p1 = {0}, p2 = {0};
    p1.threads = 1;
    p2.threads = 2;
    sgrt_accel *a = build(s, &p1), *b = build(s, &p2);
    check_tree(s, a);
    assert_true(a->info.sah_cost > 0.0 && a->info.sah_cost < 0.1 * 1.5 * s->num_triangles);
    sgrt_test_same_arrays(a, b);
    /* The root splits the 64-unit axis: the other two are only 4 wide. */
    assert_int_equal(sgrt_kd_axis(nodes_of(a)[0].word1), 2);
    sgrt_accel_destroy(a);
    sgrt_accel_destroy(b);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_available),
        cmocka_unit_test(test_invariants_builtin),
        cmocka_unit_test(test_figures),
        cmocka_unit_test(test_deterministic_threads),
        cmocka_unit_test(test_depth_limit),
        cmocka_unit_test(test_non_finite_rejected),
        cmocka_unit_test(test_flat_and_point),
        cmocka_unit_test(test_binned_lattice),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
