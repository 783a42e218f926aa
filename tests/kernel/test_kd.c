/* test_kd.c — what is particular to the kD-tree kernels (the cases every
 * structure runs are in test_conformance.c): axis-parallel rays lying in
 * the built tree's split planes and along its root box, +0.0 and -0.0
 * direction components; rays starting on surfaces; the deepest tree the
 * builder makes at the default and the hard depth limit (the stack). The
 * comparisons with the brute-force kernel let the oracle settle a
 * disagreement (SGRT_TEST_ORACLE_FALLBACK: the brute-force kernel reports
 * noise-level hits on triangles far below a ray's precision, origins on
 * surfaces, that the tree's clipped cells rightly never test). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "reference/oracle.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"
#include "support.h"

/* Rays along each axis lying exactly in split planes of the built tree
 * (two coordinates on split positions, found by walking the tree), with
 * +0.0 and -0.0 in the other components, in both directions; and rays
 * through the plane perpendicular to it at split coordinates. */
static void axis_rays_through_splits(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_KD, p, &a));
    const sgrt_kd_node *nodes = a->buffers[0].data;
    const float *box = a->buffers[2].data;
    float splits[3][64];
    uint32_t ns[3] = {0, 0, 0};
    for (uint64_t i = 0; i < a->info.num_nodes; ++i) {
        if (sgrt_kd_is_leaf(nodes[i].word1))
            continue;
        uint32_t k = sgrt_kd_axis(nodes[i].word1);
        if (ns[k] < 64)
            memcpy(&splits[k][ns[k]++], &nodes[i].word0, sizeof(float));
    }
    for (int k = 0; k < 3; ++k) /* box faces too: rays along the root box */
        for (int side = 0; side < 2 && ns[k] < 64; ++side)
            splits[k][ns[k]++] = box[4 * side + k];
    uint32_t cap = 12 * 64 * 4 + 16, n = 0;
    sgrt_ray *rays = calloc(cap, sizeof *rays);
    assert_non_null(rays);
    uint64_t rng = 5;
    for (int k = 0; k < 3 && n + 8 <= cap; ++k) {
        int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        for (uint32_t i = 0; i < 64 && n + 8 <= cap; ++i) {
            float c1 = ns[k1] ? splits[k1][i % ns[k1]] : 0.5f * (box[k1] + box[4 + k1]);
            float c2 = ns[k2] ? splits[k2][(i * 7 + 3) % ns[k2]] : 0.5f * (box[k2] + box[4 + k2]);
            if (i & 1) /* some with one coordinate off the planes */
                c2 = box[k2] + (box[4 + k2] - box[k2]) * sgrt_test_rand(&rng);
            for (int dir = 0; dir < 2; ++dir)
                for (int z = 0; z < 2; ++z) {
                    float o[3], d[3];
                    float ext = box[4 + k] - box[k];
                    o[k] = dir ? box[4 + k] + 0.5f * ext + 1.0f : box[k] - 0.5f * ext - 1.0f;
                    o[k1] = c1;
                    o[k2] = c2;
                    d[k] = dir ? -1.0f : 1.0f;
                    d[k1] = z ? -0.0f : 0.0f;
                    d[k2] = z ? 0.0f : -0.0f;
                    rays[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
                }
        }
    }
    sgrt_test_check_modes(ctx, s, a, rays, n, 2);
    free(rays);
    sgrt_accel_destroy(a);
}

static void test_axis_rays_in_split_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    const char *names[] = {"cornell", "cube", "plane-grid", "random:500", "teapot-in-stadium"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        axis_rays_through_splits(ctx, s, NULL);
        sgrt_scene_destroy(s);
    }
}

/* Rays starting on a surface point of the sphere, leaving outwards and
 * inwards, with tmin 0 and tmin 1e-4; against the brute-force kernel, since
 * a self-hit at t ~ 1e-8 is a matter of float against double. */
static void test_rays_from_surfaces(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_builtin("sphere:3");
    uint32_t n = 0, cap = 4 * s->num_triangles;
    sgrt_ray *rays = calloc(cap, sizeof *rays);
    assert_non_null(rays);
    uint64_t rng = 11;
    for (uint32_t i = 0; i < s->num_triangles && n + 4 <= cap; ++i) {
        const float *a = &s->vertices[3 * s->indices[3 * i]], *b = &s->vertices[3 * s->indices[3 * i + 1]],
                    *c = &s->vertices[3 * s->indices[3 * i + 2]];
        float o[3];
        for (int k = 0; k < 3; ++k)
            o[k] = (a[k] + b[k] + c[k]) / 3.0f;
        for (int r = 0; r < 4; ++r) {
            float z = 2.0f * sgrt_test_rand(&rng) - 1.0f, phi = 6.2831853f * sgrt_test_rand(&rng);
            float q = sqrtf(1.0f - z * z);
            rays[n++] = (sgrt_ray){o[0], o[1], o[2], (r & 1) ? 1e-4f : 0.0f, q * cosf(phi), q * sinf(phi), z,
                                   INFINITY};
        }
    }
    sgrt_test_build_vs_brute(ctx, s, SGRT_ACCEL_KD, NULL, rays, n, SGRT_TEST_ORACLE_FALLBACK);
    free(rays);
    sgrt_scene_destroy(s);
}

/* The deepest tree the builder makes: depth at the default limit (25) and
 * at the hard limit (64); the stack is sized from it. */
static sgrt_scene *deep_scene(uint32_t nt)
{
    sgrt_scene *s = sgrt_test_soup("test:deep", nt);
    for (uint32_t i = 0; i < nt; ++i) {
        /* Scales 2^(0.8 (nt/2 - i)): the watertight test's cubic terms stay in float range. */
        float x = exp2f(0.8f * (float)((int)(nt / 2) - (int)i)), w = 0.25f * x;
        float v[9] = {x, 0, 0, x + w, 0, x, x, x, 0.5f * x};
        memcpy(&s->vertices[9 * i], v, sizeof v);
    }
    sgrt_scene_frame_camera(s);
    return s;
}

/* Rays into the deep end of the chain: origins and targets at the scale of
 * the smallest 15 triangles, so that no triangle is far below the rays'
 * float precision (the larger ones are all well resolved). */
static sgrt_ray *deep_rays(uint32_t nt, uint32_t nr)
{
    sgrt_ray *rays = calloc(nr, sizeof *rays);
    assert_non_null(rays);
    uint64_t rng = 3;
    for (uint32_t i = 0; i < nr; ++i) {
        float scale = exp2f(0.8f * (float)((int)(nt / 2) - (int)(nt - 15 + i % 15)));
        float tx = scale * sgrt_test_rand(&rng), ty = scale * sgrt_test_rand(&rng) * 0.6f,
              tz = scale * sgrt_test_rand(&rng) * 0.6f;
        float ox = scale * (4.0f * sgrt_test_rand(&rng) - 1.5f), oy = scale * (4.0f * sgrt_test_rand(&rng) - 1.5f),
              oz = scale * (4.0f * sgrt_test_rand(&rng) - 1.5f);
        rays[i] = (sgrt_ray){ox, oy, oz, 0.0f, tx - ox, ty - oy, tz - oz, INFINITY};
    }
    return rays;
}

/* The deepest tree the builder makes: triangle i is triangle 0 scaled by
 * 2^(0.8 (nt/2 - i)), each cut off on its own: the default limit 25 is
 * reached, and with the hard limit 64 the tree goes past 40. The stack is sized from the built tree. */
static void test_deepest_tree(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    uint32_t nr = 2000;
    sgrt_scene *s = deep_scene(40);
    sgrt_ray *rays = deep_rays(40, nr);
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_KD, NULL, &a));
    assert_int_equal(a->info.max_depth, 25);
    /* Against the brute-force kernel (oracle where they differ): float t of
     * grazing hits on the tiny triangles differs from double by > 1e-5.
     * The stack the tree needs: this is the check of the bound. */
    sgrt_test_check_vs_brute(ctx, s, a, rays, nr, SGRT_TEST_ORACLE_FALLBACK | SGRT_TEST_EXACT_STACK);
    sgrt_accel_destroy(a);
    free(rays);
    sgrt_scene_destroy(s);

    s = deep_scene(90);
    rays = deep_rays(90, nr);
    sgrt_accel_params p = {0};
    p.max_depth = 64;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_KD, &p, &a));
    assert_true(a->info.max_depth > 40 && a->info.max_depth <= 64);
    assert_int_equal(a->info.stack_size, a->info.max_depth);
    print_message("deep tree: depth %u, stack %u entries\n", a->info.max_depth, a->info.stack_size);
    sgrt_test_check_vs_brute(ctx, s, a, rays, nr, SGRT_TEST_ORACLE_FALLBACK | SGRT_TEST_EXACT_STACK);
    sgrt_accel_destroy(a);
    /* No axis_rays_through_splits here: rays at the big end's offsets pass
     * triangles 1e-16 of their offset, where even the double oracle reports
     * noise hits; the other scenes cover axis rays in split planes. */
    free(rays);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_axis_rays_in_split_planes),
        cmocka_unit_test(test_rays_from_surfaces),
        cmocka_unit_test(test_deepest_tree),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
