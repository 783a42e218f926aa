/* test_bvh_build.c — the BVH builder on the host: structural invariants, the
 * figures of sgrt_accel_info, determinism over thread counts, the sweep
 * build, the depth limit and the stack bound, and argument errors. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "support.h"

#include "accel/accel.h"
#include "accel/bvh_internal.h"
#include "scene/scene.h"

/** n triangles in the planes x = 1.5^k: every level of the SAH peels the
 *  farthest few off, so the tree is a spine deeper than the default limit
 *  (the SAH never builds a pure chain: peeling one primitive off is the
 *  cheapest split only when neighbours differ by a factor of about n, so
 *  the kernel test of the 64-deep stack uses a hand-made tree). */
static sgrt_scene *chain_scene(uint32_t n)
{
    sgrt_scene *s = sgrt_test_soup("test:bvh", n);
    for (uint32_t k = 0; k < n; ++k) {
        float x = powf(1.5f, (float)k);
        float tri[9] = {x, -1.0f, -1.0f, x, 3.0f, -1.0f, x, -1.0f, 3.0f};
        memcpy(s->vertices + 9 * k, tri, sizeof tri);
    }
    return s;
}

typedef struct walk {
    const sgrt_bvh_node *nodes;
    uint64_t num_nodes;
    const uint32_t *indices;
    uint32_t num_indices;
    const sgrt_scene *scene;
    uint32_t *seen;
    float (*ref_box)[6]; /**< per reference (position in indices): its leaf's box */
    uint64_t inner, leaves, refs;
    uint32_t max_depth;
    double area;
} walk;

static int contains(const sgrt_bvh_node *outer, const float lo[3], const float hi[3])
{
    return outer->lo_x <= lo[0] && outer->lo_y <= lo[1] && outer->lo_z <= lo[2] && outer->hi_x >= hi[0] &&
           outer->hi_y >= hi[1] && outer->hi_z >= hi[2];
}

/** Node of slot i: the root, or child i % 2 of the pair record at the
 *  even slot below it (layout.h "BVH layout"; slot 1 is the pad). */
static sgrt_bvh_node node_at(const walk *w, uint32_t i)
{
    if (i == 0)
        return w->nodes[0];
    assert_int_not_equal(i, SGRT_BVH_PAD_SLOT);
    uint32_t k = i & 1u;
    sgrt_bvh_pair p;
    memcpy(&p, &w->nodes[i - k], sizeof p);
    return sgrt_bvh_pair_child(&p, k);
}

static void walk_node(walk *w, uint32_t i, uint32_t depth)
{
    assert_true(i < w->num_nodes);
    const sgrt_bvh_node node = node_at(w, i), *n = &node;
    double dx = (double)n->hi_x - n->lo_x, dy = (double)n->hi_y - n->lo_y, dz = (double)n->hi_z - n->lo_z;
    w->area += 2.0 * (dx * dy + dy * dz + dz * dx);
    if (sgrt_bvh_is_leaf(n->word1)) {
        w->leaves++;
        if (depth > w->max_depth)
            w->max_depth = depth;
        uint32_t cnt = sgrt_bvh_leaf_count(n->word1);
        for (uint32_t k = 0; k < cnt; ++k) {
            assert_true((uint64_t)n->word0 + k < w->num_indices);
            uint32_t id = w->indices[n->word0 + k];
            assert_true(id < w->scene->num_triangles);
            w->seen[id]++;
            w->refs++;
            float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
            for (int c = 0; c < 3; ++c)
                for (int a = 0; a < 3; ++a) {
                    float x = w->scene->vertices[3 * w->scene->indices[3 * id + c] + a];
                    lo[a] = fminf(lo[a], x);
                    hi[a] = fmaxf(hi[a], x);
                }
            float b[6] = {n->lo_x, n->lo_y, n->lo_z, n->hi_x, n->hi_y, n->hi_z};
            memcpy(w->ref_box[n->word0 + k], b, sizeof b);
            /* the whole triangle, or (spatial splits) a part of it */
            for (int a = 0; a < 3; ++a)
                assert_true(b[a] <= b[a + 3] && b[a] <= hi[a] && b[a + 3] >= lo[a]);
        }
        return;
    }
    w->inner++;
    assert_true(sgrt_bvh_inner_axis(n->word1) < 3);
    uint32_t c = n->word0;
    assert_true(c > i && c >= SGRT_BVH_FIRST_PAIR && c + 1 < w->num_nodes);
    assert_int_equal(c % 2, 0); /* siblings are one pair record, on a 64-byte boundary */
    if (depth % 2 == 0) {
        /* the records of a two-level step in one run: the children's
         * pair, then the inner children's children's pairs */
        uint32_t next = c + 2;
        for (uint32_t k = 0; k < 2; ++k) {
            sgrt_bvh_node ch = node_at(w, c + k);
            if (!sgrt_bvh_is_leaf(ch.word1)) {
                assert_int_equal(ch.word0, next);
                next += 2;
            }
        }
    }
    for (uint32_t k = 0; k < 2; ++k) {
        const sgrt_bvh_node chn = node_at(w, c + k), *ch = &chn;
        float lo[3] = {ch->lo_x, ch->lo_y, ch->lo_z}, hi[3] = {ch->hi_x, ch->hi_y, ch->hi_z};
        assert_true(contains(n, lo, hi));
        walk_node(w, c + k, depth + 1);
    }
}

/** Does some leaf box of a reference to triangle t (refs[0, n)) hold the
 *  point p? Exact for vertices; tol for points computed in double. */
static int covered(const walk *w, const uint32_t *refs, uint32_t n, const double p[3], double tol)
{
    for (uint32_t r = 0; r < n; ++r) {
        const float *b = w->ref_box[refs[r]];
        if (p[0] >= b[0] - tol && p[1] >= b[1] - tol && p[2] >= b[2] - tol && p[0] <= b[3] + tol &&
            p[1] <= b[4] + tol && p[2] <= b[5] + tol)
            return 1;
    }
    return 0;
}

/** Every triangle is covered by the leaves that reference it: its vertices
 *  exactly, and points of a barycentric grid over it (spatial splits give
 *  each part of a triangle its own leaf). */
static void check_coverage(const walk *w)
{
    const sgrt_scene *s = w->scene;
    uint32_t nt = s->num_triangles;
    uint32_t *start = calloc((size_t)nt + 1, sizeof *start), *refs = malloc(((size_t)w->num_indices + 1) * sizeof *refs);
    assert_true(start && refs);
    for (uint32_t i = 0; i < w->num_indices; ++i)
        start[w->indices[i] + 1]++;
    for (uint32_t t = 0; t < nt; ++t)
        start[t + 1] += start[t];
    uint32_t *fill = calloc((size_t)nt + 1, sizeof *fill);
    assert_non_null(fill);
    for (uint32_t i = 0; i < w->num_indices; ++i) {
        uint32_t t = w->indices[i];
        refs[start[t] + fill[t]++] = i;
    }
    enum { G = 6 };
    for (uint32_t t = 0; t < nt; ++t) {
        double v[3][3], ext = 0.0;
        for (int c = 0; c < 3; ++c)
            for (int a = 0; a < 3; ++a) {
                v[c][a] = s->vertices[3 * s->indices[3 * t + c] + a];
                ext = fmax(ext, fabs(v[c][a]));
            }
        for (int i = 0; i <= G; ++i)
            for (int j = 0; i + j <= G; ++j) {
                double u = (double)i / G, q = (double)j / G, p[3];
                for (int a = 0; a < 3; ++a)
                    p[a] = v[0][a] + u * (v[1][a] - v[0][a]) + q * (v[2][a] - v[0][a]);
                int vertex = (i == 0 && j == 0) || i == G || j == G;
                if (vertex) /* exact: the vertex itself */
                    memcpy(p, v[i == G ? 1 : (j == G ? 2 : 0)], sizeof p);
                assert_true(covered(w, refs + start[t], start[t + 1] - start[t], p, vertex ? 0.0 : 1e-12 * ext));
            }
    }
    free(start);
    free(refs);
    free(fill);
}

/** Build and check every invariant; returns the accel (caller destroys). */
static sgrt_accel *build_checked(const sgrt_scene *s, const sgrt_accel_params *params)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BVH, params, &a));
    sgrt_accel_info info;
    sgrt_accel_get_info(a, &info);
    /* nodes only: the triangles are in leaf order (tri_order), leaves
     * index tri_order, there is no index buffer */
    assert_int_equal(a->num_buffers, 1);
    assert_non_null(a->tri_order);
    assert_true(a->features & SGRT_FEATURE_TRI_ORDER);
    assert_int_equal(a->buffers[0].bytes % sizeof(sgrt_bvh_node), 0);
    walk w = {0};
    w.nodes = a->buffers[0].data;
    w.num_nodes = a->buffers[0].bytes / sizeof(sgrt_bvh_node);
    w.indices = a->tri_order;
    w.num_indices = a->tri_count;
    w.scene = s;
    w.seen = calloc(s->num_triangles ? s->num_triangles : 1, sizeof *w.seen);
    w.ref_box = malloc(((size_t)a->tri_count + 1) * sizeof *w.ref_box);
    assert_true(w.seen && w.ref_box);
    if (w.num_nodes > 1) {
        /* an inner root: the pad after it is zeros */
        static const sgrt_bvh_node zero;
        assert_memory_equal(&w.nodes[SGRT_BVH_PAD_SLOT], &zero, sizeof zero);
    }
    walk_node(&w, 0, 0);
    /* every triangle at least once; exactly once without spatial splits */
    uint32_t nt = s->num_triangles;
    uint64_t budget = (uint64_t)floor((double)info.params.split_budget * (double)nt);
    for (uint32_t t = 0; t < nt; ++t) {
        assert_true(w.seen[t] >= 1);
        if (budget == 0)
            assert_int_equal(w.seen[t], 1);
    }
    assert_int_equal(w.refs, a->tri_count);
    assert_true(w.refs <= nt + budget);
    check_coverage(&w);
    free(w.seen);
    free(w.ref_box);
    assert_int_equal(info.num_nodes, w.num_nodes > 1 ? w.num_nodes - 1 : 1); /* slots but the pad */
    assert_int_equal(info.num_nodes, w.inner + w.leaves);
    assert_int_equal(info.num_inner, w.inner);
    assert_int_equal(info.num_leaves, w.leaves);
    assert_int_equal(info.num_references, w.refs);
    assert_int_equal(info.max_depth, w.max_depth);
    assert_true(info.max_depth <= info.params.max_depth);
    assert_int_equal(info.stack_size, w.max_depth ? w.max_depth : 1);
    assert_int_equal(info.bytes_nodes, w.num_nodes * sizeof(sgrt_bvh_node));
    /* no index buffer; the copies of split triangles count as indices */
    assert_int_equal(info.bytes_indices, (w.refs - nt) * sizeof(sgrt_triangle));
    assert_int_equal(info.bytes_order, w.refs * 4u);
    assert_int_equal(info.bytes_planes, 0);
    if (s->num_triangles) {
        assert_true(fabs(info.surface_area - w.area) <= 1e-9 * fabs(w.area) + 1e-30);
        assert_true(info.sah_cost > 0.0);
        assert_true(info.mean_leaf_depth <= info.max_depth);
    }
    return a;
}

/** n long thin triangles through the axis x = y = 5, each at its own angle
 *  and height: every box spans most of the scene, the case spatial splits
 *  are for. */
static sgrt_scene *spokes_scene(uint32_t n)
{
    sgrt_scene *s = sgrt_test_soup("test:bvh", n);
    for (uint32_t k = 0; k < n; ++k) {
        float th = 3.14159265f * (float)k / (float)n, c = 5.0f * cosf(th), sn = 5.0f * sinf(th);
        float z = 10.0f * (float)k / (float)n;
        float tri[9] = {5.0f + c, 5.0f + sn, z, 5.0f - c, 5.0f - sn, z, 5.0f - c, 5.0f - sn, z + 0.5f};
        memcpy(s->vertices + 9 * k, tri, sizeof tri);
    }
    return s;
}

/** A floor of two triangles under n small ones on a regular lattice above
 *  it: the floor's boxes overlap every object split, and a spatial split
 *  needs to cut only the floor. */
static sgrt_scene *floor_scene(uint32_t n)
{
    sgrt_scene *s = sgrt_test_soup("test:bvh", n + 2);
    float *v = s->vertices;
    float fl[18] = {0, 0, 0, 10, 0, 0, 10, 10, 0, 0, 0, 0, 10, 10, 0, 0, 10, 0};
    memcpy(v, fl, sizeof fl);
    for (uint32_t k = 0; k < n; ++k) {
        float x = 0.5f + (float)(k % 16) * 0.6f, y = 0.5f + (float)((k / 16) % 16) * 0.6f;
        float z = 1.0f + (float)(k / 256) * 0.6f;
        float tri[9] = {x, y, z, x + 0.2f, y, z, x, y + 0.2f, z + 0.1f};
        memcpy(v + 9 * (k + 2), tri, sizeof tri);
    }
    return s;
}

/* Spatial splits: they happen where boxes overlap, stay within the budget,
 * lower the SAH cost, cover every cut triangle (build_checked), and are
 * off with a negative budget; a non-finite budget is refused. */
static void test_spatial_splits(void **state)
{
    (void)state;
    /* spokes: every triangle crosses the middle, so a cut there needs one
     * extra reference per triangle (a budget that halves with the counts
     * never allows it deeper down) */
    sgrt_scene *s = spokes_scene(400);
    sgrt_accel_params off = {0}, big = {0};
    off.split_budget = -1.0f;
    big.split_budget = 2.0f;
    sgrt_accel *a = build_checked(s, &off), *b = build_checked(s, &big);
    sgrt_accel_info ia, ib;
    sgrt_accel_get_info(a, &ia);
    sgrt_accel_get_info(b, &ib);
    print_message("spokes (400 triangles): references %llu / %llu, SAH cost %.4f / %.4f (budget off / 2)\n",
                  (unsigned long long)ia.num_references, (unsigned long long)ib.num_references, ia.sah_cost,
                  ib.sah_cost);
    assert_true(ia.params.split_budget == 0.0f);
    assert_int_equal(ia.num_references, 400);
    assert_true(ib.num_references > 400 && ib.num_references <= 1200);
    assert_true(ib.sah_cost < ia.sah_cost);
    sgrt_accel_destroy(a);
    sgrt_accel_destroy(b);
    sgrt_test_refused(s, SGRT_ACCEL_BVH, &(sgrt_accel_params){.split_budget = NAN}, "spatial split budget");
    sgrt_test_refused(s, SGRT_ACCEL_BVH, &(sgrt_accel_params){.split_budget = INFINITY}, "");
    sgrt_scene_destroy(s);
    /* the floor: the default budget cuts it */
    s = floor_scene(1024);
    sgrt_accel_params def = {0};
    a = build_checked(s, &off);
    b = build_checked(s, &def);
    sgrt_accel_get_info(a, &ia);
    sgrt_accel_get_info(b, &ib);
    print_message("floor (1026 triangles): references %llu / %llu, SAH cost %.4f / %.4f (budget off / default %g)\n",
                  (unsigned long long)ia.num_references, (unsigned long long)ib.num_references, ia.sah_cost,
                  ib.sah_cost, (double)ib.params.split_budget);
    assert_true(ib.num_references > 1026 && ib.num_references <= 1026 + (uint64_t)(1026 * ib.params.split_budget));
    /* (not necessarily cheaper: the greedy top-down choice cuts the floor
     * at the root, 0.4 % dearer overall than splitting it off whole) */
    sgrt_accel_destroy(a);
    sgrt_accel_destroy(b);
    sgrt_scene_destroy(s);
}

static void test_available(void **state)
{
    (void)state;
    assert_true(sgrt_accel_type_available(SGRT_ACCEL_BVH));
    assert_int_equal(sgrt_build_bvh(NULL, NULL, NULL), SGRT_ERR_INVALID_ARGUMENT);
}

static void test_builtin_invariants(void **state)
{
    (void)state;
    const char *names[] = {"cornell", "teapot-in-stadium", "random:3000", "sphere:3", "plane-grid", "point",
                           "needles", "huge", "tiny", "cube", "one-triangle", "empty"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = NULL;
        SGRT_ASSERT_OK(sgrt_scene_builtin(names[i], &s));
        sgrt_accel_destroy(build_checked(s, NULL));
        sgrt_accel_params sweep = {0};
        sweep.resolution = SGRT_BVH_SWEEP;
        sgrt_accel_destroy(build_checked(s, &sweep));
        sgrt_accel_params leaf1 = {0};
        leaf1.leaf_size = 1;
        leaf1.resolution = 8;
        sgrt_accel_destroy(build_checked(s, &leaf1));
        sgrt_accel_params split = {0}; /* many spatial splits, every part covered */
        split.split_budget = 1.0f;
        sgrt_accel_destroy(build_checked(s, &split));
        split.split_budget = -1.0f; /* none */
        sgrt_accel_destroy(build_checked(s, &split));
        sgrt_scene_destroy(s);
    }
}

/* Same tree for 1 and 2 threads (and for the default, all cores), above
 * the task cut-off so that tasks really run. */
static void test_deterministic(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:20000", &s));
    for (uint32_t mode = 0; mode < 2; ++mode) {
        sgrt_accel *a[3];
        for (uint32_t t = 0; t < 3; ++t) {
            sgrt_accel_params p = {0};
            p.threads = t == 2 ? 0 : t + 1;
            p.resolution = mode ? SGRT_BVH_SWEEP : 0;
            a[t] = build_checked(s, &p);
        }
        for (uint32_t t = 1; t < 3; ++t)
            sgrt_test_same_arrays(a[0], a[t]);
        for (uint32_t t = 0; t < 3; ++t)
            sgrt_accel_destroy(a[t]);
    }
    sgrt_scene_destroy(s);
}

/* The sweep evaluates a superset of the binned borders at every node; its
 * tree is not worse overall on a typical scene (a small margin for the
 * greedy top-down choice). */
static void test_sweep_quality(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:3000", &s));
    sgrt_accel_params sweep = {0};
    sweep.resolution = SGRT_BVH_SWEEP;
    sgrt_accel *a = build_checked(s, NULL), *b = build_checked(s, &sweep);
    sgrt_accel_info ia, ib;
    sgrt_accel_get_info(a, &ia);
    sgrt_accel_get_info(b, &ib);
    print_message("random:3000 (%u triangles) SAH cost: binned %.4f, sweep %.4f\n", s->num_triangles,
                  ia.sah_cost, ib.sah_cost);
    assert_true(ib.sah_cost <= 1.05 * ia.sah_cost);
    sgrt_accel_destroy(a);
    sgrt_accel_destroy(b);
    sgrt_scene_destroy(s);
}

/* The depth limit holds, and the stack size is the depth actually built:
 * the default d = 25, and the largest allowed limit, 64. */
static void test_depth_limit(void **state)
{
    (void)state;
    sgrt_scene *s = chain_scene(200);
    sgrt_accel_params p = {0};
    p.leaf_size = 1;
    sgrt_accel *a = build_checked(s, &p);
    sgrt_accel_info info;
    sgrt_accel_get_info(a, &info);
    print_message("chain of 200: depth %u (limit 25)\n", info.max_depth);
    assert_int_equal(info.max_depth, 25);
    assert_int_equal(info.stack_size, 25);
    sgrt_accel_destroy(a);
    p.max_depth = SGRT_BVH_DEPTH_LIMIT;
    a = build_checked(s, &p);
    sgrt_accel_get_info(a, &info);
    print_message("chain of 200: depth %u (limit %u)\n", info.max_depth, SGRT_BVH_DEPTH_LIMIT);
    assert_true(info.max_depth > 25 && info.max_depth <= SGRT_BVH_DEPTH_LIMIT);
    assert_int_equal(info.stack_size, info.max_depth);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

static void test_errors(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_builtin("cornell");
    sgrt_test_refused(s, SGRT_ACCEL_BVH, &(sgrt_accel_params){.resolution = SGRT_BVH_MAX_BINS + 1}, "bins");
    sgrt_test_refused(s, SGRT_ACCEL_BVH, &(sgrt_accel_params){.max_depth = SGRT_BVH_DEPTH_LIMIT + 1}, "depth");
    /* Non-finite input is rejected with the triangle named. */
    s->vertices[3 * s->indices[3 * 5 + 1] + 2] = NAN;
    sgrt_test_refused(s, SGRT_ACCEL_BVH, NULL, "non-finite");
    s->vertices[3 * s->indices[3 * 5 + 1] + 2] = INFINITY;
    sgrt_test_refused(s, SGRT_ACCEL_BVH, NULL, "");
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_available),   cmocka_unit_test(test_builtin_invariants),
        cmocka_unit_test(test_deterministic), cmocka_unit_test(test_sweep_quality),
        cmocka_unit_test(test_depth_limit), cmocka_unit_test(test_spatial_splits), cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
