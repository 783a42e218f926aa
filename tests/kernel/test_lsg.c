/* test_lsg.c — Loose Splitted Grid traversal kernels (lsg and lsg-sah)
 * against the double-precision oracle and the brute-force kernel: built-in
 * and random scenes, camera and random rays, closest and any hit, single-ray
 * and packet kernels, with and without primitives in inner nodes (big
 * threshold); rays exactly along the loose planes and on primitive borders
 * (axis-parallel, +0.0 and -0.0 components), primitives on cell borders, a
 * zero-width axis, teapot in a stadium, one triangle, an empty scene, the
 * seed's per-node loose mode, the deepest tree the builder makes, and an
 * optional smoke test on a real scene. */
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

static sgrt_scene *builtin(const char *name)
{
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin(name, &s));
    return s;
}

static void check_all(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p, const sgrt_ray *rays,
                      uint32_t n)
{
    for (int sah = 0; sah < 2; ++sah)
        for (int occluded = 0; occluded < 2; ++occluded)
            for (int packet = 0; packet < 2; ++packet)
                sgrt_test_check_accel(ctx, s, sah ? SGRT_ACCEL_LSG_SAH : SGRT_ACCEL_LSG, p, rays, n, occluded,
                                      packet, 4);
}

/* Same rays through the brute-force kernel and through `type`: the same
 * float intersection test, so hit/miss and t must agree exactly (closest)
 * or occlusion must agree (any hit). Isolates the traversal from grazing. */
static void check_vs_brute(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel_type type,
                           const sgrt_accel_params *p, const sgrt_ray *rays, uint32_t n)
{
    sgrt_accel *a = NULL, *b = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, p, &a));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &b));
    sgrt_hit *ha = calloc(n, sizeof *ha), *hb = calloc(n, sizeof *hb);
    for (int occluded = 0; occluded < 2; ++occluded) {
        sgrt_device_scene *da = NULL, *db = NULL;
        uint32_t f = occluded ? SGRT_FEATURE_ANY_HIT : 0u;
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
                    fail_msg("%s%s%s ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g): t=%.9g prim %u, brute t=%.9g "
                             "prim %u",
                             sgrt_accel_type_name(type), packet ? " packet" : "", occluded ? " any" : "", i,
                             (double)rays[i].ox, (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx,
                             (double)rays[i].dy, (double)rays[i].dz, (double)ha[i].t, ha[i].prim, (double)hb[i].t,
                             hb[i].prim);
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
        uint32_t w = big ? 16 : 32, h = big ? 12 : 24, nr = big ? 128 : 512;
        sgrt_ray *cam = sgrt_test_camera_rays(s, w, h);
        sgrt_ray *rnd = sgrt_test_random_rays(s, nr, 21 + i);
        check_all(ctx, s, NULL, cam, w * h);
        check_all(ctx, s, NULL, rnd, nr);
        free(cam);
        free(rnd);
        sgrt_scene_destroy(s);
    }
}

/* Big thresholds (many inner-node primitives / none), resolutions, SAH costs. */
static void test_parameters(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("random:2000");
    sgrt_ray *rnd = sgrt_test_random_rays(s, 512, 5);
    sgrt_accel_params ps[4] = {{2, 40, 1, 0, 0, 0.05f, 0, 0}, {32, 4, 2, 0, 0, 1e6f, 0, 0},
                               {5, 12, 3, 0.25f, 2.0f, 2.0f, 0, 0}, {4, 25, 4, 0, 0, 0.01f, 0, 0}};
    for (int i = 0; i < 4; ++i)
        check_all(ctx, s, &ps[i], rnd, 512);
    free(rnd);
    sgrt_scene_destroy(s);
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
    sgrt_accel_destroy(a);
    float lo[3], hi[3];
    sgrt_scene_bounds(s, lo, hi);
    uint64_t seed = 77;
    uint32_t cap = nc * 12 + 16, n = 0;
    sgrt_ray *rays = calloc(cap, sizeof *rays);
    for (uint32_t i = 0; i < nc; ++i)
        for (int q = 0; q < 12; ++q) {
            float o[3], d[3] = {0.0f, 0.0f, 0.0f};
            for (int k = 0; k < 3; ++k) {
                const float *v = &s->vertices[3 * (size_t)s->indices[3 * (size_t)((q * 7 + i) % s->num_triangles)]];
                o[k] = (q & 1) ? v[k] : lo[k] + (hi[k] - lo[k]) * sgrt_test_rand(&seed);
            }
            o[axes[i]] = coords[i];
            int dir_axis = (int)((axes[i] + 1 + (q / 2) % 2) % 3);
            float sign = (q / 4) % 2 ? -1.0f : 1.0f;
            d[dir_axis] = sign;
            for (int k = 0; k < 3; ++k)
                if (k != dir_axis && (q / 8) % 2)
                    d[k] = -0.0f;
            float ext = hi[dir_axis] - lo[dir_axis];
            if (q % 3 == 0)
                o[dir_axis] = sign > 0 ? lo[dir_axis] - 0.5f * ext - 1.0f : hi[dir_axis] + 0.5f * ext + 1.0f;
            rays[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
        }
    for (uint32_t i = 0; i < nc && n < cap; ++i) {
        float o[3] = {0.5f * (lo[0] + hi[0]), 0.5f * (lo[1] + hi[1]), 0.5f * (lo[2] + hi[2])};
        float d[3] = {-0.0f, 0.0f, -0.0f};
        o[axes[i]] = coords[i];
        d[axes[i]] = i % 2 ? 1.0f : -1.0f;
        rays[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    check_vs_brute(ctx, s, type, p, rays, n);
    free(rays);
}

static void test_axis_parallel_on_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"cornell", "plane-grid", "cube", "random:1000", "teapot-in-stadium"};
    sgrt_accel_params many_big = {0};
    many_big.big_threshold = 0.05f;
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = builtin(names[i]);
        check_axis_rays(ctx, s, SGRT_ACCEL_LSG, NULL);
        check_axis_rays(ctx, s, SGRT_ACCEL_LSG_SAH, NULL);
        check_axis_rays(ctx, s, SGRT_ACCEL_LSG, &many_big);
        sgrt_scene_destroy(s);
    }
}

/* Teapot in a stadium (docs/design.md §7): camera and random rays, both
 * variants, both loose modes, and rays from inside the teapot's region. */
static void test_teapot_in_stadium(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("teapot-in-stadium");
    sgrt_ray *cam = sgrt_test_camera_rays(s, 64, 48);
    sgrt_ray *rnd = sgrt_test_random_rays(s, 1024, 4);
    for (int mode = 0; mode < 2; ++mode) {
        if (mode)
            setenv("SGRT_LSG_LOOSE", "node", 1);
        check_vs_brute(ctx, s, SGRT_ACCEL_LSG, NULL, cam, 64 * 48);
        check_vs_brute(ctx, s, SGRT_ACCEL_LSG_SAH, NULL, cam, 64 * 48);
        check_vs_brute(ctx, s, SGRT_ACCEL_LSG, NULL, rnd, 1024);
        check_vs_brute(ctx, s, SGRT_ACCEL_LSG_SAH, NULL, rnd, 1024);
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
    if (!ctx)
        skip();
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
        check_vs_brute(ctx, s, SGRT_ACCEL_LSG, &p, rays, n);
    }
    free(rays);
    sgrt_scene_destroy(s);
}

/* Packet and single-ray kernels give the same hits. */
static void test_packet_equals_single(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("teapot-in-stadium");
    uint32_t n = 64 * 48;
    sgrt_ray *cam = sgrt_test_camera_rays(s, 64, 48);
    sgrt_ray *rnd = sgrt_test_random_rays(s, n - 5, 99);
    for (int sah = 0; sah < 2; ++sah)
        for (int occluded = 0; occluded < 2; ++occluded)
            for (int set = 0; set < 2; ++set) {
                sgrt_accel *a = NULL;
                uint32_t m = set ? n - 5 : n;
                const sgrt_ray *rays = set ? rnd : cam;
                SGRT_ASSERT_OK(sgrt_accel_build(s, sah ? SGRT_ACCEL_LSG_SAH : SGRT_ACCEL_LSG, NULL, &a));
                sgrt_test_packet_equals_single(ctx, s, a, rays, m, occluded);
                sgrt_accel_destroy(a);
            }
    free(cam);
    free(rnd);
    sgrt_scene_destroy(s);
}

/* Optional: the Head scene from ../shared/scenes, camera rays, if present. */
static void test_real_scene_smoke(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    const char *path = SGRT_SOURCE_DIR "/../shared/scenes/head/head.obj.gz";
    FILE *f = fopen(path, "rb");
    if (!ctx || !f) {
        if (f)
            fclose(f);
        print_message("skipping: no device or no %s\n", path);
        skip();
    }
    fclose(f);
    sgrt_scene *s = NULL;
    sgrt_load_options lo = {0, 1};
    SGRT_ASSERT_OK(sgrt_scene_load(path, &lo, &s));
    sgrt_ray *cam = sgrt_test_camera_rays(s, 32, 24);
    for (int sah = 0; sah < 2; ++sah)
        sgrt_test_check_accel(ctx, s, sah ? SGRT_ACCEL_LSG_SAH : SGRT_ACCEL_LSG, NULL, cam, 32 * 24, 0, 1, 4);
    free(cam);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_deepest_tree),         cmocka_unit_test(test_builtin_scenes),
        cmocka_unit_test(test_parameters),           cmocka_unit_test(test_axis_parallel_on_planes),
        cmocka_unit_test(test_teapot_in_stadium),    cmocka_unit_test(test_packet_equals_single),
        cmocka_unit_test(test_real_scene_smoke),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
