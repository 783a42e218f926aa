/* test_bvh.c — the BVH kernels (single ray and packets, closest and any
 * hit) against the double-precision oracle on built-in scenes and the
 * docs/design.md §7 robustness cases. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "support.h"

#include "accel/accel.h"
#include "accel/bvh_internal.h"
#include "reference/oracle.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"

#define RANDOM_RAYS 1024u

/** Every combination: closest/any x single/packet. */
static void check_all(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *params,
                      const sgrt_ray *rays, uint32_t count, uint32_t max_grazing)
{
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < 2; ++packet)
            sgrt_test_check_accel(ctx, s, SGRT_ACCEL_BVH, params, rays, count, occluded, packet, max_grazing);
}

/** Trace with a structure; caller frees the hits. */
static sgrt_hit *trace_with(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel_type type,
                            const sgrt_accel_params *params, const sgrt_ray *rays, uint32_t count, int occluded,
                            int packet)
{
    sgrt_accel *a = NULL;
    sgrt_device_scene *ds = NULL;
    sgrt_hit *hits = calloc(count ? count : 1, sizeof *hits);
    assert_non_null(hits);
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, params, &a));
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, occluded ? SGRT_FEATURE_ANY_HIT : 0u, &ds));
    SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, count, packet, hits, NULL, NULL));
    sgrt_device_scene_destroy(ds);
    sgrt_accel_destroy(a);
    return hits;
}

/** The BVH's closest hits equal the brute-force kernel's bit for bit (the
 *  same intersection code on the same triangle), ids compared unless two
 *  triangles tie at the same t; any hit: the same occlusion. */
static void check_against_brute(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *params,
                                const sgrt_ray *rays, uint32_t count)
{
    for (int occluded = 0; occluded < 2; ++occluded) {
        sgrt_hit *ref = trace_with(ctx, s, SGRT_ACCEL_BRUTE, NULL, rays, count, occluded, 0);
        for (int packet = 0; packet < 2; ++packet) {
            sgrt_hit *got = trace_with(ctx, s, SGRT_ACCEL_BVH, params, rays, count, occluded, packet);
            for (uint32_t i = 0; i < count; ++i) {
                int ok = (got[i].prim == SGRT_NO_HIT) == (ref[i].prim == SGRT_NO_HIT);
                if (ok && !occluded)
                    ok = got[i].t == ref[i].t;
                if (!ok)
                    fail_msg("bvh%s%s ray %u (o %.9g %.9g %.9g d %.9g %.9g %.9g): bvh prim %u t %.9g, brute prim "
                             "%u t %.9g",
                             packet ? " packet" : "", occluded ? " any-hit" : "", i, (double)rays[i].ox,
                             (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx, (double)rays[i].dy,
                             (double)rays[i].dz, got[i].prim, (double)got[i].t, ref[i].prim, (double)ref[i].t);
            }
            free(got);
        }
        free(ref);
    }
}

static void check_builtin(const char *name, int camera, uint32_t max_grazing)
{
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin(name, &s));
    sgrt_ray *rays = sgrt_test_random_rays(s, RANDOM_RAYS, 1234);
    check_all(ctx, s, NULL, rays, RANDOM_RAYS, max_grazing);
    free(rays);
    if (camera) {
        rays = sgrt_test_camera_rays(s, 64, 48);
        check_against_brute(ctx, s, NULL, rays, 64 * 48);
        free(rays);
    }
    sgrt_scene_destroy(s);
}

static void test_cornell(void **state) { (void)state; check_builtin("cornell", 1, 4); }
static void test_stadium(void **state) { (void)state; check_builtin("teapot-in-stadium", 1, 4); }
static void test_random(void **state) { (void)state; check_builtin("random:2000", 0, 4); }
static void test_sphere(void **state) { (void)state; check_builtin("sphere:3", 0, 4); }
static void test_small(void **state)
{
    (void)state;
    check_builtin("one-triangle", 0, 0);
    check_builtin("empty", 0, 0);
    check_builtin("cube", 0, 4);
    check_builtin("point", 0, 0);
}
static void test_needles(void **state) { (void)state; check_builtin("needles", 0, 4); }
static void test_extents(void **state)
{
    (void)state;
    check_builtin("huge", 0, 4);
    check_builtin("tiny", 0, 4);
}

/* Spatial splits (bvh_internal.h): the leaves that hold the clipped parts
 * of a cut triangle must together cover it, or a ray through a part would
 * miss. With a budget of one extra reference per triangle nearly every
 * overlapping node of these scenes is cut; the hits equal the brute-force
 * kernel's bit for bit and the oracle's, and equally with splits off. */
static void test_spatial_splits(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"random:2000", "teapot-in-stadium", "huge", "sphere:3"};
    const float budgets[] = {1.0f, -1.0f};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = NULL;
        SGRT_ASSERT_OK(sgrt_scene_builtin(names[i], &s));
        sgrt_ray *rays = sgrt_test_random_rays(s, RANDOM_RAYS, 99);
        for (size_t b = 0; b < 2; ++b) {
            sgrt_accel_params p = {0};
            p.split_budget = budgets[b];
            sgrt_accel *a = NULL;
            SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BVH, &p, &a));
            sgrt_accel_info info;
            sgrt_accel_get_info(a, &info);
            print_message("%s, split budget %g: %llu references for %u triangles\n", names[i],
                          (double)info.params.split_budget, (unsigned long long)info.num_references,
                          s->num_triangles);
            if (b == 0 && strcmp(names[i], "sphere:3") != 0)
                assert_true(info.num_references > s->num_triangles); /* splits did happen */
            else if (b == 1)
                assert_int_equal(info.num_references, s->num_triangles);
            sgrt_accel_destroy(a);
            check_all(ctx, s, &p, rays, RANDOM_RAYS, 4);
            check_against_brute(ctx, s, &p, rays, RANDOM_RAYS);
        }
        free(rays);
        sgrt_scene_destroy(s);
    }
}

/* docs/design.md §7: axis-parallel rays with +0.0 and -0.0 components through
 * grid vertices, edges and cells of a flat grid whose box has zero height
 * (every slab test there meets (plane - o) * inf with plane == o), and
 * rays lying in the grid's plane. */
static void test_axis_rays_plane(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("plane-grid", &s));
    enum { G = 34 };
    sgrt_ray *rays = calloc(8 * G * G + 64, sizeof *rays);
    assert_non_null(rays);
    uint32_t n = 0;
    const float zeros[2] = {0.0f, -0.0f};
    for (int j = 0; j < G; ++j)
        for (int i = 0; i < G; ++i) {
            /* i/16 - 1 hits vertices and edges exactly; odd steps of 1/32 hit cell centres. */
            float x = -1.0625f + (float)i / 16.0f, y = -1.0625f + (float)j / 16.0f;
            float xc = x + 1.0f / 32.0f;
            for (int z = 0; z < 2; ++z) {
                rays[n++] = (sgrt_ray){x, y, 1.0f, 0.0f, zeros[z], zeros[1 - z], -1.0f, INFINITY};
                rays[n++] = (sgrt_ray){x, y, -1.0f, 0.0f, zeros[z], zeros[z], 1.0f, INFINITY};
                rays[n++] = (sgrt_ray){xc, y, 2.0f, 0.0f, zeros[z], zeros[1 - z], -0.5f, INFINITY};
                rays[n++] = (sgrt_ray){x, xc, 0.0f, 0.0f, zeros[z], zeros[z], 1.0f, INFINITY}; /* starts on the surface */
            }
        }
    for (int j = 0; j < 32; ++j) { /* in the plane z = 0, along x and y */
        float y = -1.0f + (float)j / 16.0f;
        rays[n++] = (sgrt_ray){-2.0f, y, 0.0f, 0.0f, 1.0f, 0.0f, -0.0f, INFINITY};
        rays[n++] = (sgrt_ray){y, 2.0f, -0.0f, 0.0f, -0.0f, -1.0f, 0.0f, INFINITY};
    }
    check_all(ctx, s, NULL, rays, n, 8);
    free(rays);
    sgrt_scene_destroy(s);
}

/* Rays in the planes of a box's faces (ray inside a slab's boundary plane,
 * zero direction component), along edges, and starting on the surface. */
static void test_axis_rays_cube(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cube", &s));
    sgrt_ray rays[512];
    uint32_t n = 0;
    const float coords[5] = {0.0f, 0.25f, 0.5f, 1.0f, -0.0f};
    for (int a = 0; a < 5; ++a)
        for (int b = 0; b < 5; ++b)
            for (int sgn = 0; sgn < 2; ++sgn) {
                float d = sgn ? -1.0f : 1.0f, z0 = sgn ? -0.0f : 0.0f;
                float start = sgn ? 2.0f : -1.0f;
                rays[n++] = (sgrt_ray){coords[a], coords[b], start, 0.0f, z0, z0, d, INFINITY};
                rays[n++] = (sgrt_ray){coords[a], start, coords[b], 0.0f, z0, d, z0, INFINITY};
                rays[n++] = (sgrt_ray){start, coords[a], coords[b], 0.0f, d, z0, z0, INFINITY};
                /* from the surface point (a, b, 0) inwards and outwards */
                rays[n++] = (sgrt_ray){coords[a], coords[b], 0.0f, 0.0f, 0.1f, 0.2f, d, INFINITY};
            }
    assert_true(n <= 512);
    check_all(ctx, s, NULL, rays, n, 8);
    sgrt_scene_destroy(s);
}

/* Packet and single-ray kernels give bit-identical records. */
static void test_packet_equals_single(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    uint32_t n = 40 * 28 + 5; /* not a multiple of 16: padding lanes */
    sgrt_ray *rays = sgrt_test_random_rays(s, n, 99);
    sgrt_hit *h1 = trace_with(ctx, s, SGRT_ACCEL_BVH, NULL, rays, n, 0, 0);
    sgrt_hit *h2 = trace_with(ctx, s, SGRT_ACCEL_BVH, NULL, rays, n, 0, 1);
    assert_memory_equal(h1, h2, n * sizeof *h1);
    free(h1);
    free(h2);
    free(rays);
    sgrt_scene_destroy(s);
}

/** A scene of nt triangles, triangle k in the plane x = k (y, z >= 0,
 *  y + z <= 2), for the hand-made trees below. */
static sgrt_scene *plane_stack_scene(uint32_t nt)
{
    sgrt_scene *s = sgrt_scene_alloc("test:chain");
    assert_non_null(s);
    s->num_vertices = 3 * nt;
    s->num_triangles = nt;
    s->vertices = malloc(sizeof(float) * 9 * nt);
    s->indices = malloc(sizeof(uint32_t) * 3 * nt);
    s->tri_material = calloc(nt, sizeof(uint32_t));
    assert_true(s->vertices && s->indices && s->tri_material);
    for (uint32_t k = 0; k < nt; ++k) {
        float x = (float)k, tri[9] = {x, 0.0f, 0.0f, x, 2.0f, 0.0f, x, 0.0f, 2.0f};
        memcpy(s->vertices + 9 * k, tri, sizeof tri);
        for (uint32_t c = 0; c < 3; ++c)
            s->indices[3 * k + c] = 3 * k + c;
    }
    return s;
}

/** Node `n` a leaf holding triangle k (box: the triangle's). */
static void hand_leaf(sgrt_bvh_node *nodes, uint32_t n, uint32_t k)
{
    nodes[n] = (sgrt_bvh_node){(float)k, 0.0f, 0.0f, k, (float)k, 2.0f, 2.0f, sgrt_bvh_leaf_word(1)};
}

/** Node `n` an inner node over the whole scene (nt triangles) whose
 *  children are nodes c and c + 1, split along x. */
static void hand_inner(sgrt_bvh_node *nodes, uint32_t n, uint32_t c, uint32_t nt)
{
    nodes[n] = (sgrt_bvh_node){0.0f, 0.0f, 0.0f, c, (float)nt, 2.0f, 2.0f, sgrt_bvh_inner_word(0)};
}

/** Trace rays through every triangle plane of the hand-made tree `nodes`
 *  (num_nodes, deepest leaf at depth d, node 0 the root, siblings at odd
 *  indices, leaf k holding triangle k) with both kernels, closest and any
 *  hit, against the oracle; frees the scene and the tree. */
static void check_hand_tree(sgrt_context *ctx, sgrt_scene *s, sgrt_bvh_node *nodes, uint32_t num_nodes, uint32_t d)
{
    uint32_t nt = s->num_triangles;
    uint32_t *indices = malloc(nt * sizeof *indices);
    assert_non_null(indices);
    for (uint32_t k = 0; k < nt; ++k)
        indices[k] = k;
    /* siblings as pair records, as the builder leaves them */
    for (uint32_t c = 1; c + 1 < num_nodes; c += 2) {
        sgrt_bvh_pair p = sgrt_bvh_make_pair(&nodes[c], &nodes[c + 1]);
        memcpy(&nodes[c], &p, sizeof p);
    }
    struct sgrt_accel *a = calloc(1, sizeof *a);
    assert_non_null(a);
    a->type = SGRT_ACCEL_BVH;
    a->scene = s;
    a->info.type = SGRT_ACCEL_BVH;
    a->info.max_depth = d;
    a->info.stack_size = d; /* the bound of accel_bvh.h: the depth of the deepest leaf */
    a->data = nodes;
    a->features = SGRT_FEATURE_TRI_ORDER; /* as the builder: leaves index the triangle order */
    a->tri_order = indices;
    a->tri_count = nt;
    sgrt_accel_add_buffer(a, "bvh_nodes", nodes, num_nodes * sizeof *nodes);
    sgrt_ray rays[64];
    uint32_t n = 0;
    float far = (float)nt + 36.0f;
    for (uint32_t i = 0; i < 16; ++i) {
        float y = 0.05f + 0.06f * (float)i, z = 0.9f - 0.05f * (float)i;
        rays[n++] = (sgrt_ray){-1.0f, y, z, 0.0f, 1.0f, 0.0f, 0.0f, INFINITY};
        rays[n++] = (sgrt_ray){far, y, z, 0.0f, -1.0f, -0.0f, 0.0f, INFINITY};
        rays[n++] = (sgrt_ray){-1.0f, y, z, 0.0f, 1.0f, 0.001f, -0.001f, INFINITY};
        rays[n++] = (sgrt_ray){far, y, z, 0.0f, -1.0f, 0.0f, 0.0f, far - (float)nt / 2.0f - 0.5f}; /* ends inside */
    }
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < 2; ++packet) {
            sgrt_device_scene *ds = NULL;
            sgrt_hit hits[64];
            SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, occluded ? SGRT_FEATURE_ANY_HIT : 0u, &ds));
            SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, n, packet, hits, NULL, NULL));
            for (uint32_t i = 0; i < n; ++i) {
                sgrt_hit ref;
                if (occluded) {
                    int r = sgrt_oracle_any(s, &rays[i], &ref);
                    assert_int_equal(r, hits[i].prim != SGRT_NO_HIT);
                } else {
                    sgrt_oracle_closest(s, &rays[i], &ref);
                    assert_int_equal(ref.prim, hits[i].prim);
                    assert_true(fabsf(ref.t - hits[i].t) <= 1e-5f * fmaxf(1.0f, ref.t));
                }
            }
            sgrt_device_scene_destroy(ds);
        }
    sgrt_accel_destroy(a); /* frees the tree (a->data), not the order */
    free(indices);
    sgrt_scene_destroy(s);
}

/* The deepest single-ray stack: a hand-made tree of depth
 * SGRT_BVH_DEPTH_LIMIT (64) whose every inner node has an inner child
 * entered first and a leaf child pushed, so a ray through all of it fills
 * all 64 stack entries. */
static void test_deep_stack(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    enum { D = SGRT_BVH_DEPTH_LIMIT, NT = D + 1 };
    sgrt_scene *s = plane_stack_scene(NT);
    /* Nodes: 0 = root I0; I_d (d < D - 1) has children (I_{d+1}, L_d);
     * I_{D-1} has (L_D, L_{D-1}). Leaf L_k holds triangle k. */
    uint32_t num_nodes = 1 + 2 * D;
    sgrt_bvh_node *nodes = calloc(num_nodes, sizeof *nodes);
    assert_non_null(nodes);
    uint32_t inner = 0;
    hand_inner(nodes, 0, 1, NT);
    for (uint32_t d = 0; d < D; ++d) {
        uint32_t c = 1 + 2 * d;
        nodes[inner].word0 = c;
        hand_leaf(nodes, c + 1, d);
        if (d + 1 < D) {
            hand_inner(nodes, c, c + 2, NT);
            inner = c;
        } else {
            hand_leaf(nodes, c, d + 1);
        }
    }
    check_hand_tree(ctx, s, nodes, num_nodes, D);
}

/* The deepest packet stack (accel_bvh.h, SGRT_BVH_STACK16: three entries
 * per two-level step): a hand-made tree of depth 64 in which every node
 * X_j at depth 2j has two inner children, J_j (entered first by rays along
 * +x) with children (X_{j+1}, a leaf) and K_j with two leaves, so each
 * step pushes three leaves and descends to X_{j+1}; X_31's children have
 * two leaves each. A packet through all of it fills all 96 entries. */
static void test_deep_packet_stack(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    enum { D = SGRT_BVH_DEPTH_LIMIT, STEPS = D / 2, NT = 3 * STEPS + 1, PAIRS = 3 * STEPS };
    sgrt_scene *s = plane_stack_scene(NT);
    uint32_t num_nodes = 1 + 2 * PAIRS;
    sgrt_bvh_node *nodes = calloc(num_nodes, sizeof *nodes);
    assert_non_null(nodes);
    uint32_t x = 0, next = 1, k = 0;
    hand_inner(nodes, 0, next, NT);
    for (uint32_t j = 0; j < STEPS; ++j) {
        uint32_t c = next, cj = next + 2, ck = next + 4;
        next += 6;
        nodes[x].word0 = c;
        hand_inner(nodes, c, cj, NT);     /* J_j */
        hand_inner(nodes, c + 1, ck, NT); /* K_j */
        if (j + 1 < STEPS) {
            hand_inner(nodes, cj, next, NT); /* X_{j+1}; its word0 is set by the next step */
            x = cj;
        } else {
            hand_leaf(nodes, cj, k++);
        }
        hand_leaf(nodes, cj + 1, k++);
        hand_leaf(nodes, ck, k++);
        hand_leaf(nodes, ck + 1, k++);
    }
    assert_int_equal(k, NT);
    assert_int_equal(next, num_nodes);
    check_hand_tree(ctx, s, nodes, num_nodes, D);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_small),          cmocka_unit_test(test_cornell),
        cmocka_unit_test(test_stadium),        cmocka_unit_test(test_random),
        cmocka_unit_test(test_sphere),         cmocka_unit_test(test_needles),
        cmocka_unit_test(test_extents),        cmocka_unit_test(test_spatial_splits),
        cmocka_unit_test(test_axis_rays_plane), cmocka_unit_test(test_axis_rays_cube),
        cmocka_unit_test(test_packet_equals_single), cmocka_unit_test(test_deep_stack),
        cmocka_unit_test(test_deep_packet_stack),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
