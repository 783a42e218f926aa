/* test_brute.c — the brute-force kernels against the double-precision host
 * oracle: built-in scenes, camera and random rays, closest and any hit,
 * single-ray and packet kernels, watertightness through shared edges and
 * vertices, +0.0 / -0.0 and axis-parallel directions. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "reference/oracle.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"
#include "support.h"

static sgrt_scene *builtin(const char *name)
{
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin(name, &s));
    return s;
}

static void check_all_modes(sgrt_context *ctx, const sgrt_scene *s, const sgrt_ray *rays, uint32_t n)
{
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < 2; ++packet)
            sgrt_test_check_accel(ctx, s, SGRT_ACCEL_BRUTE, NULL, rays, n, occluded, packet, 2);
}

static void test_builtin_scenes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"cornell", "random:300", "one-triangle", "empty", "plane-grid"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = builtin(names[i]);
        sgrt_ray *cam = sgrt_test_camera_rays(s, 32, 24);
        sgrt_ray *rnd = sgrt_test_random_rays(s, 512, 7 + i);
        check_all_modes(ctx, s, cam, 32 * 24);
        check_all_modes(ctx, s, rnd, 512);
        free(cam);
        free(rnd);
        sgrt_scene_destroy(s);
    }
}

/* Packet and single-ray kernels give bit-identical records. */
static void test_packet_equals_single(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("cornell");
    sgrt_accel *a = NULL;
    sgrt_device_scene *ds = NULL;
    uint32_t n = 40 * 28 + 5; /* not a multiple of 16: padding lanes */
    sgrt_ray *rays = sgrt_test_random_rays(s, n, 99);
    sgrt_hit *h1 = calloc(n, sizeof *h1), *h2 = calloc(n, sizeof *h2);
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, 0, &ds));
    SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, n, 0, h1, NULL, NULL));
    SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, n, 1, h2, NULL, NULL));
    assert_memory_equal(h1, h2, n * sizeof *h1);
    free(h1);
    free(h2);
    free(rays);
    sgrt_device_scene_destroy(ds);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* Rays from the inside of a closed mesh through every vertex and every edge
 * midpoint, and from outside through the centre past them: none may escape
 * (watertight intersection, Woop et al. 2013). */
static void test_watertight_closed_mesh(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("sphere:2");
    uint32_t n = s->num_vertices + 3 * s->num_triangles;
    sgrt_ray *rays = calloc(2 * (size_t)n, sizeof *rays);
    uint32_t k = 0;
    const float c[3] = {0.013f, -0.021f, 0.007f}; /* off-centre: no symmetry luck */
    for (uint32_t i = 0; i < s->num_vertices; ++i) {
        const float *p = &s->vertices[3 * i];
        rays[k++] = (sgrt_ray){c[0], c[1], c[2], 0.0f, p[0] - c[0], p[1] - c[1], p[2] - c[2], INFINITY};
    }
    for (uint32_t t = 0; t < s->num_triangles; ++t)
        for (int e = 0; e < 3; ++e) {
            const float *p = &s->vertices[3 * s->indices[3 * t + e]];
            const float *q = &s->vertices[3 * s->indices[3 * t + (e + 1) % 3]];
            float m[3] = {0.5f * (p[0] + q[0]), 0.5f * (p[1] + q[1]), 0.5f * (p[2] + q[2])};
            rays[k++] = (sgrt_ray){c[0], c[1], c[2], 0.0f, m[0] - c[0], m[1] - c[1], m[2] - c[2], INFINITY};
        }
    /* From outside, aimed through the same points at the centre. */
    for (uint32_t i = 0; i < n; ++i) {
        sgrt_ray r = rays[i];
        rays[k++] = (sgrt_ray){c[0] + 3 * r.dx, c[1] + 3 * r.dy, c[2] + 3 * r.dz, 0.0f, -r.dx, -r.dy, -r.dz, INFINITY};
    }
    sgrt_accel *a = NULL;
    sgrt_device_scene *ds = NULL;
    sgrt_hit *hits = calloc(k, sizeof *hits);
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, 0, &ds));
    for (int packet = 0; packet < 2; ++packet) {
        SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, k, packet, hits, NULL, NULL));
        uint32_t misses = 0;
        for (uint32_t i = 0; i < k; ++i)
            misses += hits[i].prim == SGRT_NO_HIT;
        print_message("watertight (%s): %u rays, %u misses\n", packet ? "packet" : "single", k, misses);
        assert_int_equal(misses, 0);
    }
    free(hits);
    free(rays);
    sgrt_device_scene_destroy(ds);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* Axis-parallel rays with +0.0 and -0.0 components, through the cells of
 * plane-grid (triangles in z = 0, shared edges on x and y lines). */
static void test_signed_zero_and_axis_parallel(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("plane-grid");
    const float zeros[2] = {0.0f, -0.0f};
    sgrt_ray rays[2 * 2 * 2 * 64];
    uint32_t n = 0;
    for (int zx = 0; zx < 2; ++zx)
        for (int zy = 0; zy < 2; ++zy)
            for (int side = 0; side < 2; ++side)
                for (int j = 0; j < 64; ++j) {
                    /* Points on grid lines (j even) and cell interiors (j odd). */
                    float x = -1.0f + (float)j / 32.0f, y = 1.0f - (float)j / 40.0f;
                    float dz = side ? -1.0f : 1.0f;
                    rays[n++] = (sgrt_ray){x, y, side ? 2.0f : -2.0f, 0.0f, zeros[zx], zeros[zy], dz, INFINITY};
                }
    check_all_modes(ctx, s, rays, n);
    /* Rays lying in the plane of the grid never hit its triangles (edge-on). */
    sgrt_ray inplane[4] = {{-2.0f, 0.1f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, INFINITY},
                           {-2.0f, 0.1f, -0.0f, 0.0f, 1.0f, -0.0f, 0.0f, INFINITY},
                           {0.1f, -2.0f, 0.0f, 0.0f, 0.0f, 1.0f, -0.0f, INFINITY},
                           {0.1f, 2.0f, 0.0f, 0.0f, -0.0f, -1.0f, 0.0f, INFINITY}};
    check_all_modes(ctx, s, inplane, 4);
    sgrt_scene_destroy(s);
}

/* Degenerate rays (zero direction, NaN interval, tmax <= tmin) are misses. */
static void test_degenerate_rays(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("cornell");
    sgrt_accel *a = NULL;
    sgrt_device_scene *ds = NULL;
    sgrt_ray rays[3] = {{0.5f, 0.5f, 0.5f, 0.0f, 0.0f, 0.0f, 0.0f, INFINITY},
                        {0.5f, 0.5f, 0.5f, 1.0f, 0.0f, 1.0f, 0.0f, 1.0f},
                        {0.5f, 0.5f, 0.5f, NAN, 0.0f, 1.0f, 0.0f, INFINITY}};
    sgrt_hit hits[3];
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, 0, &ds));
    SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, 3, 0, hits, NULL, NULL));
    for (int i = 0; i < 3; ++i) {
        assert_int_equal(hits[i].prim, SGRT_NO_HIT);
        assert_true(isinf(hits[i].t));
    }
    sgrt_device_scene_destroy(ds);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_builtin_scenes),
        cmocka_unit_test(test_packet_equals_single),
        cmocka_unit_test(test_watertight_closed_mesh),
        cmocka_unit_test(test_signed_zero_and_axis_parallel),
        cmocka_unit_test(test_degenerate_rays),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_context_destroy(sgrt_test_context());
    return rc;
}
