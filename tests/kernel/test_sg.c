/* test_sg.c — what is particular to the Splitted Grid traversal kernels
 * (sg and sg-sah; the cases every structure runs are in
 * test_conformance.c): other resolutions, depths and SAH costs, rays
 * exactly along the built tree's split planes and cell borders
 * (axis-parallel, +0.0 and -0.0 components), primitives on the cell
 * borders of a uniform grid at one primitive per leaf, and the deepest
 * tree the builder makes (the full stack). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/clock.h"
#include "accel/accel.h"
#include "reference/oracle.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"
#include "support.h"

/* Other parameters: small and large resolutions, deep trees, SAH costs. */
static void test_parameters(void **state)
{
    (void)state;
    sgrt_accel_params ps[3] = {{2, 24, 1, 0, 0, 0, 0, 0}, {32, 4, 2, 0, 0, 0, 0, 0}, {5, 12, 3, 0.25f, 2.0f, 0, 0, 0}};
    sgrt_test_check_params(SGRT_ACCEL_SG, ps, 3, 0);
    sgrt_test_check_params(SGRT_ACCEL_SG_SAH, ps, 3, 0);
}

/* The planes and cell boundaries of the built tree, as coordinates. */
static uint32_t collect_planes(const sgrt_accel *acc, float *out, uint32_t cap, uint32_t axis_out[])
{
    const struct sgrt_accel *a = acc;
    const uint32_t *nodes = a->buffers[0].data;
    const float *planes = a->buffers[2].data;
    uint32_t n = 0;
    for (uint64_t i = 0; i < a->info.num_nodes && n + 4 <= cap; ++i) {
        uint32_t w0 = nodes[2 * i];
        if (sgrt_sg_is_leaf(w0))
            continue;
        uint32_t pl = sgrt_sg_plane(w0), r = sgrt_sg_res(w0), ax = sgrt_sg_axis(w0);
        float p0 = planes[SGRT_SG_PLANE_HEADER + 2 * pl], p1 = planes[SGRT_SG_PLANE_HEADER + 2 * pl + 1];
        float w = (p1 - p0) / (float)r;
        float b[3] = {p0, p1, p0 + (float)(r / 2) * w};
        for (int k = 0; k < 3 && n < cap; ++k) {
            axis_out[n] = ax;
            out[n++] = b[k];
        }
    }
    return n;
}

/* Rays along the axes lying exactly in split planes and on cell borders,
 * with +0.0 and -0.0 in the other components, from inside and outside. */
static void check_axis_rays(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel_type type)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, NULL, &a));
    enum { CAP = 48 };
    float coords[CAP];
    uint32_t axes[CAP];
    uint32_t nc = collect_planes(a, coords, CAP, axes);
    uint32_t n = 0;
    sgrt_ray *rays = sgrt_test_plane_rays(s, coords, axes, nc, &n);
    sgrt_test_check_modes(ctx, s, a, rays, n, 8);
    sgrt_accel_destroy(a);
    free(rays);
}

static void check_both(sgrt_context *ctx, const sgrt_scene *s)
{
    check_axis_rays(ctx, s, SGRT_ACCEL_SG);
    check_axis_rays(ctx, s, SGRT_ACCEL_SG_SAH);
}

static void test_axis_parallel_on_planes(void **state)
{
    (void)state;
    sgrt_test_each_plane_scene(check_both);
}

/* Primitives on every cell border of a uniform r = 8 grid
 * (sgrt_test_grid_scene), at one primitive per leaf: the cells on a shared
 * edge or vertex cannot separate its triangles and split down to the depth
 * limit (7 levels: 1.5 million nodes for these 1024 triangles; 10 levels
 * made 55 million, 6.5 s per build, many minutes under the sanitizers).
 * Against the oracle, and with the far rays hit for hit against the
 * brute-force kernel (test_conformance runs the default parameters). */
static void test_primitives_on_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_grid_scene(16);
    uint32_t n_near = 0, n = 0;
    sgrt_ray *rays = sgrt_test_grid_rays(s, &n_near, &n);
    sgrt_accel_params p = {8, 7, 1, 0, 0, 0, 0, 0};
    /* One build of each variant for both checks (a build of these 1.5
     * million nodes costs more than its traces). */
    for (int sah = 0; sah < 2; ++sah) {
        sgrt_accel *a = NULL;
        double t0 = sgrt_clock_seconds();
        SGRT_ASSERT_OK(sgrt_accel_build(s, sah ? SGRT_ACCEL_SG_SAH : SGRT_ACCEL_SG, &p, &a));
        double t1 = sgrt_clock_seconds();
        sgrt_test_check_modes(ctx, s, a, rays, n_near, 4);
        double t2 = sgrt_clock_seconds();
        sgrt_test_check_vs_brute(ctx, s, a, rays, n, 0);
        print_message("%s: %llu nodes, build %.2f s, oracle checks %.2f s, brute-force checks %.2f s\n",
                      sgrt_accel_type_name(a->type), (unsigned long long)a->info.num_nodes, t1 - t0, t2 - t1,
                      sgrt_clock_seconds() - t2);
        sgrt_accel_destroy(a);
    }
    free(rays);
    sgrt_scene_destroy(s);
}

/* The deepest tree (depth 64, r = 32, stack 64 * 31 entries): rays at the
 * shared vertex from all sides exercise the full stack. */
static void test_deepest_tree(void **state)
{
    (void)state;
    const char *only = getenv("SGRT_TEST_SG_DEEP_RES");
    for (int pass = 0; pass < 2; ++pass) {
        sgrt_accel_params p = {only ? (uint32_t)atoi(only) : (pass ? 32u : 2u), 64, 1, 0, 0, 0, 0, 0};
        sgrt_test_sg_deepest(SGRT_ACCEL_SG, &p, 1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_deepest_tree),
        cmocka_unit_test(test_parameters),
        cmocka_unit_test(test_axis_parallel_on_planes),
        cmocka_unit_test(test_primitives_on_planes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
