#define _POSIX_C_SOURCE 200809L
/* test_lsg_build.c — invariants of built Loose Splitted Grids (lsg and
 * lsg-sah), host only: every node reached once; every primitive stored
 * exactly once (the index array is a permutation, each id in one reachable
 * leaf or big-primitive leaf); every primitive inside the loose box of
 * every node on its root path; empty cells closed (+inf in all six bounds); counts,
 * bytes, depth and stack bound equal to sgrt_accel_info; the INNER_PRIMS
 * feature exactly when inner nodes keep primitives; deterministic output for
 * 1 and 2 threads; refused parameters; the seed's per-node loose mode; the
 * deepest tree the builder makes; degenerate inputs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "accel/lsg_internal.h"
#include "scene/scene.h"
#include "support.h"

typedef struct walk {
    const sgrt_scene *s;
    const uint32_t *nodes, *indices;
    const float *planes;
    uint64_t num_nodes, num_prims;
    uint8_t *seen, *prim_seen;
    uint64_t inner, leaves, depth_sum, inner_prims, prims_stored;
    uint32_t max_depth, max_stack;
    /* loose boxes on the current root path */
    const float *path_box[SG_MAX_DEPTH + 2];
    uint32_t path_len;
} walk;

static void prim_bounds(const sgrt_scene *s, uint32_t prim, float lo[3], float hi[3])
{
    for (int k = 0; k < 3; ++k)
        lo[k] = INFINITY, hi[k] = -INFINITY;
    for (int v = 0; v < 3; ++v) {
        const float *p = &s->vertices[3 * (size_t)s->indices[3 * (size_t)prim + v]];
        for (int k = 0; k < 3; ++k) {
            lo[k] = p[k] < lo[k] ? p[k] : lo[k];
            hi[k] = p[k] > hi[k] ? p[k] : hi[k];
        }
    }
}

/* The primitives of a leaf: each seen once, each inside every loose box
 * on the path and inside the root box. */
static void check_leaf_prims(walk *w, uint32_t count, uint32_t off)
{
    assert_true((uint64_t)off + count <= w->num_prims);
    for (uint32_t j = 0; j < count; ++j) {
        uint32_t prim = w->indices[off + j];
        assert_true(prim < w->num_prims);
        if (w->prim_seen[prim])
            fail_msg("primitive %u stored twice", prim);
        w->prim_seen[prim] = 1;
        w->prims_stored++;
        float lo[3], hi[3];
        prim_bounds(w->s, prim, lo, hi);
        for (int k = 0; k < 3; ++k)
            assert_true(lo[k] >= w->planes[k] && hi[k] <= w->planes[4 + k]);
        for (uint32_t q = 0; q < w->path_len; ++q) {
            const float *b = w->path_box[q];
            for (uint32_t a = 0; a < 3; ++a)
                if (!(lo[a] >= b[a] && hi[a] <= b[SGRT_LSG_BOX_HI + a]))
                    fail_msg("primitive %u [%.9g, %.9g] (axis %u) outside loose box [%.9g, %.9g] at level %u", prim,
                             (double)lo[a], (double)hi[a], a, (double)b[a], (double)b[SGRT_LSG_BOX_HI + a], q);
        }
    }
}

static void walk_node(walk *w, uint32_t node, uint32_t depth, uint32_t path)
{
    sgrt_test_visit(w->seen, w->num_nodes, node);
    uint32_t w0 = w->nodes[2 * node], w1 = w->nodes[2 * node + 1];
    if (sgrt_sg_is_leaf(w0)) {
        uint32_t n = sgrt_sg_count(w0);
        if (n == 0 && node != 0) {
            /* empty cells are closed to every ray: +inf in all six bounds */
            for (uint32_t j = 0; j < SGRT_LSG_NODE_PLANES; ++j)
                assert_true(isinf(w->planes[sgrt_lsg_plane_offset(node) + j]) &&
                            w->planes[sgrt_lsg_plane_offset(node) + j] > 0.0f);
        }
        check_leaf_prims(w, n, w1);
        w->leaves++;
        w->depth_sum += depth;
        w->max_depth = depth > w->max_depth ? depth : w->max_depth;
        return;
    }
    uint32_t a = sgrt_sg_axis(w0), r = sgrt_sg_res(w0), extra = sgrt_lsg_has_inner(w0);
    assert_true(a < 3);
    assert_true(r >= 2 && r <= SGRT_SG_MAX_RES);
    assert_int_equal(w0 & ~(SGRT_SG_AXIS_MASK | (SGRT_SG_RES_MASK << SGRT_SG_RES_SHIFT) | SGRT_LSG_INNER_FLAG), 0);
    assert_true(w1 > node);
    assert_true((uint64_t)w1 + r + extra <= w->num_nodes);
    w->inner++;
    path += r + extra - 1;
    w->max_stack = path > w->max_stack ? path : w->max_stack;
    assert_true(w->path_len < SG_MAX_DEPTH + 2);
    if (extra) {
        /* child r: the big primitives (a leaf or a subtree) */
        uint32_t b = w1 + r, bw0 = w->nodes[2 * b];
        uint64_t before = w->prims_stored;
        w->path_box[w->path_len++] = &w->planes[sgrt_lsg_plane_offset(b)];
        walk_node(w, b, depth + 1, path);
        w->path_len--;
        assert_true(sgrt_sg_is_leaf(bw0) ? sgrt_sg_count(bw0) > 0 : 1);
        assert_true(w->prims_stored > before);
        w->inner_prims += w->prims_stored - before;
    }
    for (uint32_t i = 0; i < r; ++i) {
        w->path_box[w->path_len++] = &w->planes[sgrt_lsg_plane_offset(w1 + i)];
        walk_node(w, w1 + i, depth + 1, path);
        w->path_len--;
    }
}

static void check_tree(const sgrt_scene *s, const sgrt_accel *acc)
{
    const sgrt_accel_info *info = &acc->info;
    /* nodes and planes; the triangles are in leaf order (tri_order), so
     * there is no index buffer and leaf ranges index tri_order */
    assert_int_equal(acc->num_buffers, 2);
    assert_non_null(acc->tri_order);
    assert_true(acc->features & SGRT_FEATURE_TRI_ORDER);
    walk w;
    memset(&w, 0, sizeof w);
    w.s = s;
    w.nodes = acc->buffers[0].data;
    w.indices = acc->tri_order;
    w.planes = acc->buffers[1].data;
    w.num_nodes = info->num_nodes;
    w.num_prims = s->num_triangles;
    assert_int_equal(acc->buffers[0].bytes, info->num_nodes * 8);
    assert_int_equal(info->bytes_nodes, info->num_nodes * 8);
    assert_int_equal(info->bytes_indices, 0);
    assert_int_equal(info->bytes_order, (uint64_t)s->num_triangles * 4);
    assert_int_equal(info->bytes_planes, (8 + 6 * info->num_nodes) * 4); /* header, then a 6-float box per node */
    assert_int_equal(acc->buffers[1].bytes, info->bytes_planes);
    assert_int_equal(info->num_references, s->num_triangles);
    w.seen = calloc(w.num_nodes, 1);
    w.prim_seen = calloc(w.num_prims ? w.num_prims : 1, 1);
    walk_node(&w, 0, 0, 0);
    for (uint64_t i = 0; i < w.num_nodes; ++i)
        if (!w.seen[i])
            fail_msg("node %llu unreachable", (unsigned long long)i);
    for (uint64_t i = 0; i < w.num_prims; ++i)
        if (!w.prim_seen[i])
            fail_msg("primitive %llu not stored", (unsigned long long)i);
    assert_int_equal(w.inner, info->num_inner);
    assert_int_equal(w.leaves, info->num_leaves);
    assert_int_equal(w.inner + w.leaves, info->num_nodes);
    assert_int_equal(w.max_depth, info->max_depth);
    assert_int_equal(info->stack_size, w.max_stack ? w.max_stack : 1u);
    assert_true(info->max_depth <= info->params.max_depth + 1);
    assert_int_equal((acc->features & SGRT_FEATURE_INNER_PRIMS) != 0, w.inner_prims > 0);
    lsg_stats x;
    assert_true(lsg_get_stats(acc, &x));
    assert_int_equal(x.inner_prims, w.inner_prims);
    assert_true(x.loose_mean >= 0.0 && x.loose_mean <= x.loose_max + 1e-12);
    free(w.seen);
    free(w.prim_seen);
}

/* A build of type t with p whose tree passes check_tree. */
static sgrt_accel *build_tree(const sgrt_scene *s, sgrt_accel_type t, const sgrt_accel_params *p)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, t, p, &a));
    check_tree(s, a);
    return a;
}

static void build_check(const sgrt_scene *s, sgrt_accel_type t, const sgrt_accel_params *p)
{
    sgrt_accel_destroy(build_tree(s, t, p));
}

static sgrt_accel_type variant(int sah)
{
    return sah ? SGRT_ACCEL_LSG_SAH : SGRT_ACCEL_LSG;
}

static void test_builtin_invariants(void **state)
{
    (void)state;
    static const char *names[] = {"cornell", "teapot-in-stadium", "random:2000", "sphere:3", "plane-grid",
                                  "one-triangle", "empty"};
    static const float bigs[] = {0.0f, 0.05f, 1e6f}; /* default (2), many big, none big */
    for (size_t i = 0; i < sizeof names / sizeof *names; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        for (int sah = 0; sah < 2; ++sah)
            for (size_t b = 0; b < 3; ++b) {
                sgrt_accel_params p = {0};
                p.big_threshold = bigs[b];
                build_check(s, variant(sah), &p);
                p.resolution = 2;
                p.leaf_size = 1;
                build_check(s, variant(sah), &p);
            }
        sgrt_scene_destroy(s);
    }
}

/* Teapot in a stadium: the big stadium triangles stay near the root, the
 * teapot's small ones go deep; the loose widths stay small. */
static void test_teapot_in_stadium(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("teapot-in-stadium");
    for (int sah = 0; sah < 2; ++sah) {
        sgrt_accel *a = build_tree(s, variant(sah), NULL);
        lsg_stats x;
        assert_true(lsg_get_stats(a, &x));
        print_message("%s: %llu inner prims in %llu nodes, loose mean %.3f max %.3f, depth %u, stack %u\n",
                      sah ? "lsg-sah" : "lsg", (unsigned long long)x.inner_prims,
                      (unsigned long long)x.inner_with_prims, x.loose_mean, x.loose_max, a->info.max_depth,
                      a->info.stack_size);
        assert_true(x.inner_prims > 0);
        assert_true(a->features & SGRT_FEATURE_INNER_PRIMS);
        /* a child reaches at most big_threshold slabs beyond each side */
        assert_true(x.loose_max <= 2.0 * (double)a->info.params.big_threshold + 1e-6);
        sgrt_accel_destroy(a);
    }
    sgrt_scene_destroy(s);
}

/* Same arrays and figures for 1 and 2 threads (random:20000 has subtrees
 * above the task cut-off). */
static void test_deterministic(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("random:20000");
    for (int sah = 0; sah < 2; ++sah) {
        sgrt_accel_params p1 = {0}, p2 = {0};
        p1.threads = 1;
        p2.threads = 2;
        sgrt_accel *a = NULL, *b = NULL;
        sgrt_accel_type t = variant(sah);
        SGRT_ASSERT_OK(sgrt_accel_build(s, t, &p1, &a));
        SGRT_ASSERT_OK(sgrt_accel_build(s, t, &p2, &b));
        sgrt_test_same_arrays(a, b);
        assert_int_equal(a->info.stack_size, b->info.stack_size);
        assert_true(a->info.sah_cost == b->info.sah_cost);
        assert_true(a->info.surface_area == b->info.surface_area);
        check_tree(s, a);
        sgrt_accel_destroy(a);
        sgrt_accel_destroy(b);
    }
    sgrt_scene_destroy(s);
}

static void test_refused_parameters(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("cornell");
    sgrt_test_refused(s, SGRT_ACCEL_LSG, &(sgrt_accel_params){.resolution = 33}, "");
    sgrt_test_refused(s, SGRT_ACCEL_LSG_SAH, &(sgrt_accel_params){.resolution = 1}, "");
    sgrt_test_refused(s, SGRT_ACCEL_LSG, &(sgrt_accel_params){.resolution = 4, .max_depth = SG_MAX_DEPTH + 1}, "");
    sgrt_test_refused(s, SGRT_ACCEL_LSG, &(sgrt_accel_params){.resolution = 4, .big_threshold = INFINITY}, "--big");
    assert_int_equal(sgrt_build_lsg(NULL, NULL, NULL), SGRT_ERR_INVALID_ARGUMENT);
    assert_true(sgrt_accel_type_available(SGRT_ACCEL_LSG));
    assert_true(sgrt_accel_type_available(SGRT_ACCEL_LSG_SAH));
    /* non-finite input is rejected with a clear error */
    s->vertices[0] = NAN;
    sgrt_test_refused(s, SGRT_ACCEL_LSG, NULL, "non-finite");
    sgrt_scene_destroy(s);
}

/* The seed's per-node loose planes (SGRT_LSG_LOOSE=node): same invariants. */
static void test_per_node_mode(void **state)
{
    (void)state;
    setenv("SGRT_LSG_LOOSE", "node", 1);
    static const char *names[] = {"teapot-in-stadium", "random:2000", "plane-grid"};
    for (size_t i = 0; i < 3; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        for (int sah = 0; sah < 2; ++sah) {
            sgrt_accel *a = build_tree(s, variant(sah), NULL);
            lsg_stats x;
            assert_true(lsg_get_stats(a, &x));
            assert_int_equal(x.mode, LSG_LOOSE_PER_NODE);
            sgrt_accel_destroy(a);
        }
        sgrt_scene_destroy(s);
    }
    unsetenv("SGRT_LSG_LOOSE");
}

static void test_deepest_tree(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_lsg_deep_scene(80);
    for (int pass = 0; pass < 2; ++pass) {
        sgrt_accel_params p = {0};
        p.resolution = pass ? 32 : 2;
        p.max_depth = SG_MAX_DEPTH;
        p.leaf_size = 1;
        p.big_threshold = 1e30f;
        sgrt_accel *a = build_tree(s, SGRT_ACCEL_LSG, &p);
        print_message("deep lsg r = %u: depth %u, stack %u\n", p.resolution, a->info.max_depth, a->info.stack_size);
        /* r = 2 peels one triangle per level up to the depth limit; r = 32
         * five per level (cells of 1/32 of the largest); every level on the
         * deepest path pushes r - 1 entries */
        assert_int_equal(a->info.max_depth, pass ? 15u : SG_MAX_DEPTH);
        assert_int_equal(a->info.stack_size, a->info.max_depth * (p.resolution - 1));
        sgrt_accel_destroy(a);
    }
    sgrt_scene_destroy(s);
}

/* All primitives in one point: no axis can be split, one leaf. */
static void test_one_point(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_point_scene(40);
    for (int sah = 0; sah < 2; ++sah) {
        sgrt_accel *a = build_tree(s, variant(sah), NULL);
        assert_int_equal(a->info.num_nodes, 1);
        sgrt_accel_destroy(a);
    }
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_builtin_invariants), cmocka_unit_test(test_teapot_in_stadium),
        cmocka_unit_test(test_deterministic),      cmocka_unit_test(test_refused_parameters),
        cmocka_unit_test(test_per_node_mode),      cmocka_unit_test(test_deepest_tree),
        cmocka_unit_test(test_one_point),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
