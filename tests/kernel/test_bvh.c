/* test_bvh.c — what is particular to the BVH kernels (the cases every
 * structure runs are in test_conformance.c): spatial splits (cut
 * triangles' references must cover them) and the deepest single-ray and
 * packet stacks, on hand-made trees. */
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

/* Spatial splits (bvh_internal.h): the leaves that hold the clipped parts
 * of a cut triangle must together cover it, or a ray through a part would
 * miss. With a budget of one extra reference per triangle nearly every
 * overlapping node of these scenes is cut; the hits equal the brute-force
 * kernel's bit for bit and the oracle's, and equally with splits off. */
static void test_spatial_splits(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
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
            sgrt_test_check_modes(ctx, s, a, rays, RANDOM_RAYS, 4);
            sgrt_test_check_vs_brute(ctx, s, a, rays, RANDOM_RAYS, 0);
            sgrt_accel_destroy(a);
        }
        free(rays);
        sgrt_scene_destroy(s);
    }
}

/** A scene of nt triangles, triangle k in the plane x = k (y, z >= 0,
 *  y + z <= 2), for the hand-made trees below. */
static sgrt_scene *plane_stack_scene(uint32_t nt)
{
    sgrt_scene *s = sgrt_test_soup("test:chain", nt);
    for (uint32_t k = 0; k < nt; ++k) {
        float x = (float)k, tri[9] = {x, 0.0f, 0.0f, x, 2.0f, 0.0f, x, 0.0f, 2.0f};
        memcpy(s->vertices + 9 * k, tri, sizeof tri);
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
        cmocka_unit_test(test_spatial_splits),
        cmocka_unit_test(test_deep_stack),
        cmocka_unit_test(test_deep_packet_stack),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
