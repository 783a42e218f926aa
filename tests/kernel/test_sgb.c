/* test_sgb.c — SG-B (sg-sah-b: the SG-SAH with quantised cell boxes)
 * traversal kernels: against the double-precision oracle on built-in and
 * random scenes (closest and any hit, single-ray and packet kernels), hit
 * for hit against the brute-force kernel (the same float triangle test, so
 * a cell culled by a box that a primitive sticks out of would show as a
 * miss or a farther t), rays along cell borders and box faces, far rays,
 * other parameters, the deepest tree, and packet == single. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"
#include "support.h"

static sgrt_scene *builtin(const char *name)
{
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin(name, &s));
    return s;
}

/* Every mode against the oracle on one build. */
static void check_oracle(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p, const sgrt_ray *rays,
                         uint32_t n)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, p, &a));
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < 2; ++packet)
            sgrt_test_check_built(ctx, s, a, rays, n, occluded, packet, 4);
    sgrt_accel_destroy(a);
}

/* Hit for hit against the brute-force kernel: same hit or miss and the
 * same t (closest), the same occlusion (any hit), both kernels. */
static void check_vs_brute(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p, const sgrt_ray *rays,
                           uint32_t n)
{
    sgrt_accel *a = NULL, *b = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, p, &a));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &b));
    sgrt_hit *ha = calloc(n, sizeof *ha), *hb = calloc(n, sizeof *hb);
    for (int occluded = 0; occluded < 2; ++occluded) {
        uint32_t f = occluded ? SGRT_FEATURE_ANY_HIT : 0u;
        sgrt_device_scene *da = NULL, *db = NULL;
        SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, f, &da));
        SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, b, f, &db));
        SGRT_ASSERT_OK(sgrt_trace_device(db, rays, n, 0, hb, NULL, NULL));
        for (int packet = 0; packet < 2; ++packet) {
            SGRT_ASSERT_OK(sgrt_trace_device(da, rays, n, packet, ha, NULL, NULL));
            for (uint32_t i = 0; i < n; ++i) {
                int ok = (ha[i].prim == SGRT_NO_HIT) == (hb[i].prim == SGRT_NO_HIT);
                if (ok && !occluded)
                    ok = ha[i].t == hb[i].t;
                if (!ok)
                    fail_msg("sg-sah-b%s%s ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g): t=%.9g prim %u, "
                             "brute t=%.9g prim %u",
                             packet ? " packet" : "", occluded ? " any" : "", i, (double)rays[i].ox,
                             (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx, (double)rays[i].dy,
                             (double)rays[i].dz, (double)ha[i].t, ha[i].prim, (double)hb[i].t, hb[i].prim);
            }
        }
        sgrt_device_scene_destroy(da);
        sgrt_device_scene_destroy(db);
    }
    free(ha);
    free(hb);
    sgrt_accel_destroy(a);
    sgrt_accel_destroy(b);
}

/* Camera rays, random rays and axis-parallel rays (+0.0 and -0.0
 * components) through triangle vertices and edge midpoints: rays that
 * run in the faces of cell boxes, whose bounds are the vertices'
 * coordinates rounded outward. */
static sgrt_ray *mixed_rays(const sgrt_scene *s, uint32_t w, uint32_t h, uint32_t nr, uint32_t naxis, uint64_t seed,
                            uint32_t *count)
{
    /* the axis-parallel rays come last: they all pass through edges, which
     * the oracle comparison counts as grazing, so check_oracle gets only
     * the first w * h + nr */
    sgrt_ray *cam = sgrt_test_camera_rays(s, w, h);
    sgrt_ray *rnd = sgrt_test_random_rays(s, nr, seed);
    sgrt_ray *all = calloc(w * h + nr + naxis, sizeof *all);
    memcpy(all, cam, w * h * sizeof *all);
    memcpy(all + w * h, rnd, nr * sizeof *all);
    uint32_t n = w * h + nr;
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
        all[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    free(cam);
    free(rnd);
    *count = n;
    return all;
}

static void test_builtin_scenes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"cornell", "random:2000", "one-triangle", "empty",  "plane-grid", "teapot-in-stadium",
                           "sphere:3", "point",      "needles",      "huge",   "tiny",       "cube"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = builtin(names[i]);
        int big = s->num_triangles > 5000;
        uint32_t n;
        sgrt_ray *rays = mixed_rays(s, big ? 16 : 32, big ? 12 : 24, big ? 128 : 512, big ? 72 : 144, 11 + i, &n);
        check_oracle(ctx, s, NULL, rays, big ? 16 * 12 + 128 : 32 * 24 + 512);
        check_vs_brute(ctx, s, NULL, rays, n);
        free(rays);
        sgrt_scene_destroy(s);
    }
}

/* Small and large resolutions, deep trees, other SAH costs; leaves of one
 * primitive make many boxes. */
static void test_parameters(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("random:2000");
    uint32_t n;
    sgrt_ray *rays = mixed_rays(s, 16, 12, 512, 144, 5, &n);
    sgrt_accel_params ps[4] = {{2, 24, 1, 0, 0, 0, 0, 0},
                               {32, 4, 2, 0, 0, 0, 0, 0},
                               {5, 12, 3, 0.25f, 2.0f, 0, 0, 0},
                               {16, 25, 1, 0.1f, 1.0f, 0, 0, 0}};
    for (int i = 0; i < 4; ++i) {
        check_oracle(ctx, s, &ps[i], rays, 16 * 12 + 512);
        check_vs_brute(ctx, s, &ps[i], rays, n);
    }
    free(rays);
    sgrt_scene_destroy(s);
}

/* Far rays (origins 1e5 away) onto a grid of unit squares whose edges lie
 * on cell borders: the boxes' faces and the slabs meet at the edges. */
static void test_far_rays_on_grid(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("plane-grid");
    enum { N = 1024 };
    sgrt_ray *rays = calloc(N, sizeof *rays);
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < s->num_vertices; ++v)
        for (int k = 0; k < 3; ++k) {
            lo[k] = fminf(lo[k], s->vertices[3 * v + k]);
            hi[k] = fmaxf(hi[k], s->vertices[3 * v + k]);
        }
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
    check_vs_brute(ctx, s, &p, rays, N);
    check_vs_brute(ctx, s, NULL, rays, N);
    free(rays);
    sgrt_scene_destroy(s);
}

/* The deepest tree the builder makes (depth 64): rays at the shared vertex
 * of the deep scene from all sides; the stack bound is the SG's. */
static void test_deepest_tree(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = sgrt_test_sg_deep_scene();
    uint32_t n = 256;
    sgrt_ray *rays = calloc(n, sizeof *rays);
    uint64_t seed = 9;
    for (uint32_t i = 0; i < n; ++i) {
        const float *v = s->vertices;
        int t = (int)(i & 1);
        float b1 = 0.05f + 0.4f * sgrt_test_rand(&seed), b2 = 0.05f + 0.4f * sgrt_test_rand(&seed);
        float scale = i % 61 == 60 ? 0.0f : ldexpf(1.0f, -(int)(i % 61));
        float target[3], d[3], o[3];
        for (int k = 0; k < 3; ++k)
            target[k] = scale * (b1 * v[3 * (1 + 2 * t) + k] + b2 * v[3 * (2 + 2 * t) + k]);
        for (int k = 0; k < 3; ++k)
            d[k] = 2.0f * sgrt_test_rand(&seed) - 1.0f;
        for (int k = 0; k < 3; ++k)
            o[k] = target[k] - 2.0f * d[k];
        rays[i] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    for (uint32_t res = 2; res <= 32; res += 30) {
        /* a traversal cost near zero: the SAH splits wherever it can */
        sgrt_accel_params p = {res, 64, 1, 1e-6f, 1.0f, 0, 0, 0};
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, &p, &a));
        print_message("sg-sah-b deep tree r <= %u: depth %u, stack %u entries\n", res, a->info.max_depth,
                      a->info.stack_size);
        assert_true(a->info.max_depth >= 32);
        assert_true(a->info.stack_size <= a->info.max_depth * (res - 1));
        sgrt_accel_destroy(a);
        check_vs_brute(ctx, s, &p, rays, n);
    }
    free(rays);
    sgrt_scene_destroy(s);
}

/* Packet and single-ray kernels give bit-identical records. */
static void test_packet_equals_single(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"teapot-in-stadium", "cornell", "random:2000"};
    for (size_t i = 0; i < 3; ++i) {
        sgrt_scene *s = builtin(names[i]);
        uint32_t n;
        sgrt_ray *rays = mixed_rays(s, 32, 24, 507, 144, 99 + i, &n);
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG_SAH_B, NULL, &a));
        for (int occluded = 0; occluded < 2; ++occluded)
            sgrt_test_packet_equals_single(ctx, s, a, rays, n, occluded);
        sgrt_accel_destroy(a);
        free(rays);
        sgrt_scene_destroy(s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_builtin_scenes),       cmocka_unit_test(test_parameters),
        cmocka_unit_test(test_far_rays_on_grid),     cmocka_unit_test(test_deepest_tree),
        cmocka_unit_test(test_packet_equals_single),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
