/* test_lsg.c — what is particular to the Loose Splitted Grid traversal
 * kernels (lsg and lsg-sah; the cases every structure runs are in
 * test_conformance.c): big thresholds (many or no primitives in inner
 * nodes), resolutions and SAH costs; rays exactly along the loose boxes'
 * faces (axis-parallel, +0.0 and -0.0 components); teapot in a stadium in
 * both loose modes (the seed's per-node mode too); the deepest tree the
 * builder makes (the full stack). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "accel/lsg_internal.h"
#include "reference/oracle.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"
#include "support.h"

/* Big thresholds (many inner-node primitives / none), resolutions, SAH costs. */
static void test_parameters(void **state)
{
    (void)state;
    sgrt_accel_params ps[4] = {{2, 40, 1, 0, 0, 0.05f, 0, 0}, {32, 4, 2, 0, 0, 1e6f, 0, 0},
                               {5, 12, 3, 0.25f, 2.0f, 2.0f, 0, 0}, {4, 25, 4, 0, 0, 0.01f, 0, 0}};
    sgrt_test_check_params(SGRT_ACCEL_LSG, ps, 4, 0);
    sgrt_test_check_params(SGRT_ACCEL_LSG_SAH, ps, 4, 0);
}

/* Rays along the axes lying exactly on loose box faces and on vertex
 * coordinates, +0.0 / -0.0 in the other components, from inside and outside. */
static void check_axis_rays(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel_type type,
                            const sgrt_accel_params *p)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, p, &a));
    const uint32_t *nodes = a->buffers[0].data;
    const float *planes = a->buffers[1].data; /* nodes, planes (no index buffer: tri_order) */
    enum { CAP = 64 };
    float coords[CAP];
    uint32_t axes[CAP], nc = 0;
    for (uint64_t i = 0; i < a->info.num_nodes && nc + 2 <= CAP; ++i) {
        uint32_t w0 = nodes[2 * i];
        if (sgrt_sg_is_leaf(w0))
            continue;
        /* the first child's loose box: its faces along the split axis and,
         * at every other inner node, along one of the other two axes */
        uint32_t c = nodes[2 * i + 1], k = (sgrt_sg_axis(w0) + (i % 2 ? 0u : 1u + (uint32_t)(i / 2) % 2)) % 3;
        const float *box = &planes[sgrt_lsg_plane_offset(c)];
        if (isinf(box[k]))
            continue;
        axes[nc] = k, coords[nc++] = box[k];
        axes[nc] = k, coords[nc++] = box[SGRT_LSG_BOX_HI + k];
    }
    uint32_t n = 0;
    sgrt_ray *rays = sgrt_test_plane_rays(s, coords, axes, nc, &n);
    sgrt_test_check_vs_brute(ctx, s, a, rays, n, 0);
    sgrt_accel_destroy(a);
    free(rays);
}

static void check_variants(sgrt_context *ctx, const sgrt_scene *s)
{
    sgrt_accel_params many_big = {0};
    many_big.big_threshold = 0.05f;
    check_axis_rays(ctx, s, SGRT_ACCEL_LSG, NULL);
    check_axis_rays(ctx, s, SGRT_ACCEL_LSG_SAH, NULL);
    check_axis_rays(ctx, s, SGRT_ACCEL_LSG, &many_big);
}

static void test_axis_parallel_on_planes(void **state)
{
    (void)state;
    sgrt_test_each_plane_scene(check_variants);
}

/* Teapot in a stadium (docs/design.md §7): camera and random rays, both
 * variants, both loose modes, and rays from inside the teapot's region. */
static void test_teapot_in_stadium(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_builtin("teapot-in-stadium");
    sgrt_ray *cam = sgrt_test_camera_rays(s, 64, 48);
    sgrt_ray *rnd = sgrt_test_random_rays(s, 1024, 4);
    for (int mode = 0; mode < 2; ++mode) {
        if (mode)
            setenv("SGRT_LSG_LOOSE", "node", 1);
        for (int sah = 0; sah < 2; ++sah) {
            sgrt_accel *a = NULL;
            SGRT_ASSERT_OK(sgrt_accel_build(s, sah ? SGRT_ACCEL_LSG_SAH : SGRT_ACCEL_LSG, NULL, &a));
            sgrt_test_check_vs_brute(ctx, s, a, cam, 64 * 48, 0);
            sgrt_test_check_vs_brute(ctx, s, a, rnd, 1024, 0);
            sgrt_accel_destroy(a);
        }
    }
    unsetenv("SGRT_LSG_LOOSE");
    free(cam);
    free(rnd);
    sgrt_scene_destroy(s);
}

/* The deepest tree (depth 64 with r = 2; stack 15 * 31 with r = 32): rays
 * through every level's triangle from all sides use the full stack. */
static void test_deepest_tree(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    uint32_t nt = 80;
    sgrt_scene *s = sgrt_test_lsg_deep_scene(nt);
    uint32_t n = 512;
    sgrt_ray *rays = calloc(n, sizeof *rays);
    uint64_t seed = 9;
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t t = i % nt;
        const float *v = &s->vertices[9 * t];
        float b1 = 0.05f + 0.4f * sgrt_test_rand(&seed), b2 = 0.05f + 0.4f * sgrt_test_rand(&seed);
        float target[3], d[3], o[3];
        for (int k = 0; k < 3; ++k)
            target[k] = (1.0f - b1 - b2) * v[k] + b1 * v[3 + k] + b2 * v[6 + k];
        for (int k = 0; k < 3; ++k)
            d[k] = 2.0f * sgrt_test_rand(&seed) - 1.0f;
        for (int k = 0; k < 3; ++k)
            o[k] = target[k] - 2.0f * d[k];
        rays[i] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    for (int pass = 0; pass < 2; ++pass) {
        sgrt_accel_params p = {pass ? 32u : 2u, SG_MAX_DEPTH, 1, 0, 0, 1e30f, 0, 0};
        /* the stack the tree needs: this is the check of the bound */
        sgrt_test_build_vs_brute(ctx, s, SGRT_ACCEL_LSG, &p, rays, n, SGRT_TEST_EXACT_STACK);
    }
    free(rays);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_deepest_tree),
        cmocka_unit_test(test_parameters),
        cmocka_unit_test(test_axis_parallel_on_planes),
        cmocka_unit_test(test_teapot_in_stadium),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
