/* test_sgb.c — what is particular to the SG-B traversal kernels (sg-sah-b:
 * the SG-SAH with quantised cell boxes; the cases every structure runs,
 * built-in scenes against the oracle and the brute-force kernel and packet
 * equals single among them, are in test_conformance.c): axis-parallel rays
 * through triangle vertices and edge midpoints, which run in the faces of
 * cell boxes (hit for hit against the brute-force kernel: the same float
 * triangle test, so a cell culled by a box that a primitive sticks out of
 * would show as a miss or a farther t; packet equals single on them), other
 * parameters, far rays onto cell borders and box faces, and the deepest
 * tree (the full stack). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "scene/scene.h"
#include "support.h"

/* Axis-parallel rays (+0.0 and -0.0 components) through triangle vertices
 * and edge midpoints: rays that run in the faces of cell boxes, whose
 * bounds are the vertices' coordinates rounded outward. */
static sgrt_ray *vertex_axis_rays(const sgrt_scene *s, uint32_t naxis, uint64_t seed)
{
    sgrt_ray *all = calloc(naxis ? naxis : 1, sizeof *all);
    assert_non_null(all);
    for (uint32_t i = 0; i < naxis && s->num_triangles; ++i) {
        uint32_t t = (uint32_t)(sgrt_test_rand(&seed) * (float)s->num_triangles) % s->num_triangles;
        const uint32_t *ix = &s->indices[3 * t];
        float p[3];
        for (int k = 0; k < 3; ++k) {
            float a = s->vertices[3 * ix[i % 3] + k], b = s->vertices[3 * ix[(i + 1) % 3] + k];
            p[k] = (i / 3) % 2 ? a : 0.5f * (a + b);
        }
        int axis = (int)((i / 6) % 3);
        float sign = (i / 18) % 2 ? 1.0f : -1.0f, zero = (i / 36) % 2 ? -0.0f : 0.0f;
        float d[3] = {zero, zero, zero}, o[3] = {p[0], p[1], p[2]};
        d[axis] = sign;
        o[axis] = p[axis] - sign * (1.0f + fabsf(p[axis]));
        all[i] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    return all;
}

/* Every built-in scene: the vertex and edge rays against the brute-force
 * kernel, and the packet kernel's records equal the single-ray kernel's. */
static void test_box_faces(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    const char *names[] = {"cornell", "random:2000", "one-triangle", "empty",  "plane-grid", "teapot-in-stadium",
                           "sphere:3", "point",      "needles",      "huge",   "tiny",       "cube"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        uint32_t n = s->num_triangles > 5000 ? 72 : 144;
        sgrt_ray *rays = vertex_axis_rays(s, n, 11 + i);
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, NULL, &a));
        sgrt_test_check_vs_brute(ctx, s, a, rays, n, 0);
        for (int occluded = 0; occluded < 2; ++occluded)
            sgrt_test_packet_equals_single(ctx, s, a, rays, n, occluded);
        sgrt_accel_destroy(a);
        free(rays);
        sgrt_scene_destroy(s);
    }
}

/* Small and large resolutions, deep trees, other SAH costs; leaves of one
 * primitive make many boxes. Camera and random rays against the oracle,
 * with the vertex and edge rays against the brute-force kernel. */
static void test_parameters(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_builtin("random:2000");
    sgrt_ray *cam = sgrt_test_camera_rays(s, 16, 12), *rnd = sgrt_test_random_rays(s, 512, 5);
    sgrt_ray *near = sgrt_test_join_rays(cam, 16 * 12, rnd, 512), *axis = vertex_axis_rays(s, 144, 5);
    sgrt_ray *all = sgrt_test_join_rays(near, 16 * 12 + 512, axis, 144);
    sgrt_accel_params ps[4] = {{2, 24, 1, 0, 0, 0, 0, 0},
                               {32, 4, 2, 0, 0, 0, 0, 0},
                               {5, 12, 3, 0.25f, 2.0f, 0, 0, 0},
                               {16, 25, 1, 0.1f, 1.0f, 0, 0, 0}};
    for (int i = 0; i < 4; ++i) {
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, &ps[i], &a));
        sgrt_test_check_modes(ctx, s, a, near, 16 * 12 + 512, 4);
        sgrt_test_check_vs_brute(ctx, s, a, all, 16 * 12 + 512 + 144, 0);
        sgrt_accel_destroy(a);
    }
    free(cam);
    free(rnd);
    free(near);
    free(axis);
    free(all);
    sgrt_scene_destroy(s);
}

/* Far rays (origins 1e5 away) onto a grid of unit squares whose edges lie
 * on cell borders: the boxes' faces and the slabs meet at the edges. */
static void test_far_rays_on_grid(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_builtin("plane-grid");
    enum { N = 1024 };
    sgrt_ray *rays = calloc(N, sizeof *rays);
    uint64_t seed = 17;
    for (uint32_t i = 0; i < N; ++i) {
        uint32_t v = (uint32_t)(sgrt_test_rand(&seed) * (float)s->num_vertices) % s->num_vertices;
        float d[3];
        for (int k = 0; k < 3; ++k)
            d[k] = 2.0f * sgrt_test_rand(&seed) - 1.0f;
        const float *t = &s->vertices[3 * v];
        rays[i] = (sgrt_ray){t[0] - 1e5f * d[0], t[1] - 1e5f * d[1], t[2] - 1e5f * d[2], 0.0f,
                             d[0],             d[1],             d[2],             INFINITY};
    }
    sgrt_accel_params p = {16, 25, 1, 0, 0, 0, 0, 0};
    sgrt_test_build_vs_brute(ctx, s, SGRT_ACCEL_SG_SAH_B, &p, rays, N, 0);
    sgrt_test_build_vs_brute(ctx, s, SGRT_ACCEL_SG_SAH_B, NULL, rays, N, 0);
    free(rays);
    sgrt_scene_destroy(s);
}

/* The deepest tree the builder makes (depth 64): rays at the shared vertex
 * of the deep scene from all sides; the stack bound is the SG's. */
static void test_deepest_tree(void **state)
{
    (void)state;
    for (uint32_t res = 2; res <= 32; res += 30) {
        /* a traversal cost near zero: the SAH splits wherever it can */
        sgrt_accel_params p = {res, 64, 1, 1e-6f, 1.0f, 0, 0, 0};
        sgrt_test_sg_deepest(SGRT_ACCEL_SG_SAH_B, &p, 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_faces),        cmocka_unit_test(test_parameters),
        cmocka_unit_test(test_far_rays_on_grid), cmocka_unit_test(test_deepest_tree),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
