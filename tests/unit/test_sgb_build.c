/* test_sgb_build.c — SG-B (sg-sah-b) on the host: the quantised boxes
 * round outward and are the tightest the 8 bits allow (random boxes at
 * every scale, flat boxes, boxes on the frame's faces); built trees: every
 * node reached once, records packed one after another and covering the
 * planes buffer, a mask bit exactly for each non-empty child, the figures
 * of sgrt_accel_info, the stack bound, and every point of every triangle
 * inside the decoded box of every cell on its way down (so no cell that
 * holds a primitive is culled); the same arrays for 1 and 2 threads. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "accel/sg_internal.h"
#include "scene/scene.h"
#include "support.h"

static float boundary(float p0, float p1, uint32_t r, uint32_t i)
{
    return sgrt_sg_boundary(p0, p1, sgrt_sg_cell_width(p0, p1, r), (int32_t)i, r);
}

static void check_encode(const geom_box *frame, const geom_box *b)
{
    float o[3];
    uint32_t exps;
    uint8_t q[SGRT_QBOX_BYTES];
    sgb_qframe(frame, o, &exps);
    sgb_qbox_encode(o, exps, b, q);
    geom_box d;
    sgb_qbox_decode(o, exps, q, &d);
    for (uint32_t k = 0; k < 3; ++k) {
        float s = sgrt_qbox_scale(exps, k);
        uint32_t e = (exps >> (8 * k)) & 0xFFu;
        assert_true(e >= 1 && e <= 254);
        /* the frame reaches its box's top: every box inside it can be encoded */
        assert_true(sgrt_qbox_bound(o[k], SGRT_QBOX_MAX, s) >= frame->hi[k]);
        if (!(d.lo[k] <= b->lo[k] && d.hi[k] >= b->hi[k]))
            fail_msg("axis %u: box [%.9g, %.9g] decoded as [%.9g, %.9g] (q %u %u)", k, (double)b->lo[k],
                     (double)b->hi[k], (double)d.lo[k], (double)d.hi[k], q[k], q[3 + k]);
        /* tight: one step in would cut the box */
        if (q[k] < SGRT_QBOX_MAX)
            assert_true(sgrt_qbox_bound(o[k], q[k] + 1u, s) > b->lo[k]);
        if (q[3 + k] > 0)
            assert_true(sgrt_qbox_bound(o[k], q[3 + k] - 1u, s) < b->hi[k]);
    }
}

static void test_quantisation_rounds_outward(void **state)
{
    (void)state;
    uint64_t seed = 7;
    for (int i = 0; i < 200000; ++i) {
        geom_box f, b;
        float scale = ldexpf(1.0f, (int)(sgrt_test_rand(&seed) * 60.0f) - 30);
        float centre = (2.0f * sgrt_test_rand(&seed) - 1.0f) * scale * (i % 3 ? 1.0f : 1e4f);
        for (int k = 0; k < 3; ++k) {
            float a = centre + (2.0f * sgrt_test_rand(&seed) - 1.0f) * scale;
            float c = centre + (2.0f * sgrt_test_rand(&seed) - 1.0f) * scale;
            if (i % 7 == 0)
                c = a; /* a flat frame */
            f.lo[k] = fminf(a, c), f.hi[k] = fmaxf(a, c);
            float u = sgrt_test_rand(&seed), v = sgrt_test_rand(&seed);
            float x = f.lo[k] + (f.hi[k] - f.lo[k]) * fminf(u, v), y = f.lo[k] + (f.hi[k] - f.lo[k]) * fmaxf(u, v);
            x = fminf(fmaxf(x, f.lo[k]), f.hi[k]), y = fminf(fmaxf(y, f.lo[k]), f.hi[k]);
            if (i % 5 == 0)
                x = f.lo[k]; /* on the frame's faces */
            if (i % 5 == 1)
                y = f.hi[k];
            if (i % 11 == 0)
                y = x; /* a flat box */
            b.lo[k] = x, b.hi[k] = y;
        }
        check_encode(&f, &b);
    }
    /* extremes: the largest floats, a frame across zero, subnormal extents */
    geom_box f = {{-3e38f, -1.0f, 1e-40f}, {3e38f, 1.0f, 3e-40f}};
    geom_box b = {{-1e38f, -0.0f, 1e-40f}, {3e38f, 0.0f, 2e-40f}};
    check_encode(&f, &b);
    check_encode(&f, &f);
}

typedef struct walk {
    const uint32_t *nodes, *indices;
    const float *planes;
    uint64_t num_nodes, num_units;
    uint8_t *seen, *unit_seen;
    uint64_t inner, leaves, refs, boxes;
    uint32_t max_depth, max_stack;
} walk;

static const sgrt_sgb_head *head_of(const walk *w, uint32_t plane)
{
    return (const sgrt_sgb_head *)(const void *)(w->planes + sgrt_sgb_record_offset(plane));
}

static void child_box(const walk *w, uint32_t plane, uint32_t c, geom_box *out)
{
    const sgrt_sgb_head *h = head_of(w, plane);
    uint32_t b = (uint32_t)__builtin_popcount(h->mask & ((1u << c) - 1u));
    const uint8_t *q = (const uint8_t *)(h + 1) + SGRT_QBOX_BYTES * b;
    float o[3] = {h->ox, h->oy, h->oz};
    sgb_qbox_decode(o, h->exps, q, out);
}

static void walk_node(walk *w, uint32_t node, uint32_t depth, uint32_t path)
{
    sgrt_test_visit(w->seen, w->num_nodes, node);
    uint32_t w0 = w->nodes[2 * node], w1 = w->nodes[2 * node + 1];
    if (sgrt_sg_is_leaf(w0)) {
        w->leaves++;
        w->refs += sgrt_sg_count(w0);
        w->max_depth = depth > w->max_depth ? depth : w->max_depth;
        return;
    }
    uint32_t r = sgrt_sg_res(w0), pl = sgrt_sg_plane(w0);
    assert_true(r >= 2 && r <= SGRT_SG_MAX_RES && sgrt_sg_axis(w0) < 3);
    const sgrt_sgb_head *h = head_of(w, pl);
    uint32_t k = (uint32_t)__builtin_popcount(h->mask), units = sgrt_sgb_record_units(k);
    assert_true(pl + units <= w->num_units);
    for (uint32_t u = pl; u < pl + units; ++u)
        sgrt_test_visit(w->unit_seen, w->num_units, u); /* records do not overlap */
    assert_true(h->p0 < h->p1);
    assert_int_equal(h->pad, 0);
    assert_true(r == 32 || (h->mask >> r) == 0);
    w->inner++;
    w->boxes += k;
    path += r - 1;
    w->max_stack = path > w->max_stack ? path : w->max_stack;
    for (uint32_t i = 0; i < r; ++i) {
        int empty = sgrt_sg_is_empty(w->nodes[2 * (w1 + i)]);
        assert_int_equal(!empty, (h->mask >> i) & 1u);
        walk_node(w, w1 + i, depth + 1, path);
    }
}

/* Point p of triangle prim: inside the planes of every node on its way and
 * inside the decoded box of every cell that contains it; every such leaf
 * references prim. */
static int find_point(const walk *w, uint32_t node, const double p[3], uint32_t prim)
{
    uint32_t w0 = w->nodes[2 * node], w1 = w->nodes[2 * node + 1];
    if (sgrt_sg_is_leaf(w0)) {
        for (uint32_t j = 0; j < sgrt_sg_count(w0); ++j)
            if (w->indices[w1 + j] == prim)
                return 1;
        fail_msg("leaf %u misses primitive %u at (%.9g %.9g %.9g)", node, prim, p[0], p[1], p[2]);
    }
    uint32_t a = sgrt_sg_axis(w0), r = sgrt_sg_res(w0), pl = sgrt_sg_plane(w0);
    const sgrt_sgb_head *h = head_of(w, pl);
    if (!(p[a] >= h->p0 && p[a] <= h->p1))
        fail_msg("node %u planes exclude primitive %u", node, prim);
    int found = 0;
    for (uint32_t i = 0; i < r; ++i) {
        if (!(p[a] >= boundary(h->p0, h->p1, r, i) && p[a] <= boundary(h->p0, h->p1, r, i + 1)))
            continue;
        if (!((h->mask >> i) & 1u))
            fail_msg("node %u: cell %u holds primitive %u but is empty", node, i, prim);
        geom_box b;
        child_box(w, pl, i, &b);
        for (int k = 0; k < 3; ++k)
            if (!(p[k] >= b.lo[k] && p[k] <= b.hi[k]))
                fail_msg("node %u cell %u: box [%.9g, %.9g] (axis %d) excludes primitive %u at %.9g", node, i,
                         (double)b.lo[k], (double)b.hi[k], k, prim, p[k]);
        found += find_point(w, w1 + i, p, prim);
    }
    assert_true(found > 0);
    return found;
}

static void find_from_root(const void *w, uint32_t t, const double p[3])
{
    find_point(w, 0, p, t);
}

static void check_tree(const sgrt_scene *s, const sgrt_accel *a)
{
    assert_int_equal(a->num_buffers, 3);
    walk w = {0};
    w.nodes = a->buffers[0].data;
    w.indices = a->buffers[1].data;
    w.planes = a->buffers[2].data;
    w.num_nodes = a->buffers[0].bytes / 8;
    w.num_units = (a->buffers[2].bytes / 4 - SGRT_SG_PLANE_HEADER) / SGRT_SGB_UNIT_FLOATS;
    assert_int_equal(a->info.bytes_planes, a->buffers[2].bytes);
    assert_int_equal((a->buffers[2].bytes / 4 - SGRT_SG_PLANE_HEADER) % SGRT_SGB_UNIT_FLOATS, 0);
    assert_int_equal(a->info.bytes_nodes, a->buffers[0].bytes);
    w.seen = calloc(w.num_nodes, 1);
    w.unit_seen = calloc(w.num_units + 1, 1);
    walk_node(&w, 0, 0, 0);
    for (uint64_t i = 0; i < w.num_nodes; ++i)
        assert_true(w.seen[i]);
    for (uint64_t u = 0; u < w.num_units; ++u)
        assert_true(w.unit_seen[u]); /* the records cover the buffer: the memory figure counts only them */
    assert_int_equal(w.inner, a->info.num_inner);
    assert_int_equal(w.leaves, a->info.num_leaves);
    assert_int_equal(w.refs, a->info.num_references);
    assert_int_equal(w.max_depth, a->info.max_depth);
    assert_int_equal(w.max_stack ? w.max_stack : 1, a->info.stack_size);
    if (!sgrt_sg_is_leaf(w.nodes[0]))
        sgrt_test_each_triangle_point(s, 4321, find_from_root, &w);
    free(w.seen);
    free(w.unit_seen);
}

static void test_invariants(void **state)
{
    (void)state;
    const char *names[] = {"cornell", "random:2000", "one-triangle", "empty",  "plane-grid", "teapot-in-stadium",
                           "sphere:3", "point",      "needles",      "huge",   "tiny",       "cube"};
    sgrt_accel_params ps[3] = {{0}, {2, 24, 1, 0.1f, 1.0f, 0, 0, 0}, {32, 6, 2, 0.5f, 1.0f, 0, 0, 0}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = NULL;
        SGRT_ASSERT_OK(sgrt_scene_builtin(names[i], &s));
        for (int j = 0; j < 3; ++j) {
            sgrt_accel *a = NULL;
            SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, &ps[j], &a));
            check_tree(s, a);
            sgrt_accel_destroy(a);
        }
        sgrt_scene_destroy(s);
    }
}

static void test_threads_deterministic(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("teapot-in-stadium", &s));
    sgrt_accel *a[2] = {NULL, NULL};
    for (int t = 0; t < 2; ++t) {
        sgrt_accel_params p = {0};
        p.threads = (uint32_t)(t + 1);
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, &p, &a[t]));
    }
    sgrt_test_same_arrays(a[0], a[1]);
    assert_true(a[0]->info.num_inner > 0);
    sgrt_accel_destroy(a[0]);
    sgrt_accel_destroy(a[1]);
    sgrt_scene_destroy(s);
}

/* The record index is 24 bits: a build beyond it is refused naming the field. */
static void test_record_limit(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:2000", &s));
    sg_set_inner_limit_for_tests(4);
    sgrt_accel *a = NULL;
    sgrt_status st = sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, NULL, &a);
    sg_set_inner_limit_for_tests(0);
    assert_int_equal(st, SGRT_ERR_LIMIT);
    assert_non_null(strstr(sgrt_last_error(), "24-bit"));
    assert_null(a);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quantisation_rounds_outward),
        cmocka_unit_test(test_invariants),
        cmocka_unit_test(test_threads_deterministic),
        cmocka_unit_test(test_record_limit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
