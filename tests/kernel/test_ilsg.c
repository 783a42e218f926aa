/* test_ilsg.c — Implicit Loose Splitted Grid traversal kernels against the
 * double-precision oracle and the brute-force kernel: built-in and random
 * scenes, camera and random rays, closest and any hit, single-ray and packet
 * kernels, leaf sizes, size classes (one class; many classes of a small
 * ratio); rays along the axes exactly on the recovered split planes, on
 * loose box faces and vertex coordinates (+0.0 and -0.0 components); far
 * coordinates; the deepest class tree (leaf 1, the stack sized from it);
 * packet equals single; an optional smoke test on a real scene. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "cl/trace_internal.h"
#include "reference/oracle.h"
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
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < 2; ++packet)
            sgrt_test_check_accel(ctx, s, SGRT_ACCEL_ILSG, p, rays, n, occluded, packet, 4);
}

/* Same rays through the brute-force kernel and the ILSG: the same float
 * triangle test, so hit/miss and t must agree exactly (closest) or
 * occlusion must agree (any hit), single-ray and packet. */
static void check_vs_brute(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p, const sgrt_ray *rays,
                           uint32_t n)
{
    sgrt_accel *a = NULL, *b = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, p, &a));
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
                    fail_msg("ilsg%s%s ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g): t=%.9g prim %u, brute t=%.9g "
                             "prim %u",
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

/* Leaf sizes, one class, many classes of a small ratio. */
static void test_parameters(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("random:2000");
    sgrt_ray *rnd = sgrt_test_random_rays(s, 512, 5);
    sgrt_accel_params ps[4] = {{1, 0, 1, 0, 0, 4.0f, 0, 0}, {8, 0, 2, 0, 0, 1.25f, 0, 0},
                               {4, 0, 64, 0, 0, 2.0f, 0, 0}, {3, 0, 5, 0, 0, 100.0f, 0, 0}};
    for (int i = 0; i < 4; ++i) {
        check_all(ctx, s, &ps[i], rnd, 512);
        check_vs_brute(ctx, s, &ps[i], rnd, 512);
    }
    free(rnd);
    sgrt_scene_destroy(s);
}

/* The recovered planes of the implicit tree, in host floats as the kernel
 * recovers them: split positions and loose box faces of every inner node. */
typedef struct planes {
    float coord[64];
    uint32_t axis[64];
    uint32_t n;
} planes;

static void collect(planes *pl, const sgrt_scene *s, const uint32_t *order, uint32_t leaf, const float r[3],
                    uint32_t b, uint32_t e, const float lo[3], const float hi[3])
{
    if (e - b <= leaf || pl->n + 3 > 64)
        return;
    uint32_t m = b + sgrt_ilsg_left(e - b, leaf);
    uint32_t a = sgrt_ilsg_axis(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    const uint32_t *vi = &s->indices[3 * (size_t)order[m]];
    float sp = sgrt_ilsg_mid(s->vertices[3 * (size_t)vi[0] + a], s->vertices[3 * (size_t)vi[1] + a],
                             s->vertices[3 * (size_t)vi[2] + a]);
    pl->axis[pl->n] = a, pl->coord[pl->n++] = sp;
    pl->axis[pl->n] = a, pl->coord[pl->n++] = sp + r[a];
    pl->axis[pl->n] = a, pl->coord[pl->n++] = sp - r[a];
    float lhi[3] = {hi[0], hi[1], hi[2]}, rlo[3] = {lo[0], lo[1], lo[2]};
    lhi[a] = sp;
    rlo[a] = sp;
    collect(pl, s, order, leaf, r, b, m, lo, lhi);
    collect(pl, s, order, leaf, r, m + 1u, e, rlo, hi);
}

/* Rays along the axes lying exactly on recovered split planes and loose
 * faces, +0.0 / -0.0 in the other components, from inside and outside. */
static void check_axis_rays(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, p, &a));
    const sgrt_ilsg_class *cls = a->buffers[0].data;
    planes pl;
    memset(&pl, 0, sizeof pl);
    uint32_t ncls = (uint32_t)(a->buffers[0].bytes / sizeof *cls);
    for (uint32_t k = 0; k < ncls; ++k) {
        float lo[3] = {cls[k].lo.x, cls[k].lo.y, cls[k].lo.z}, hi[3] = {cls[k].hi.x, cls[k].hi.y, cls[k].hi.z};
        float r[3] = {cls[k].reach.x, cls[k].reach.y, cls[k].reach.z};
        collect(&pl, s, a->tri_order, cls[k].range.w, r, cls[k].range.x, cls[k].range.x + cls[k].range.y, lo, hi);
    }
    sgrt_accel_destroy(a);
    float lo[3], hi[3];
    sgrt_scene_bounds(s, lo, hi);
    uint64_t seed = 77;
    uint32_t cap = pl.n * 13 + 16, n = 0;
    sgrt_ray *rays = calloc(cap, sizeof *rays);
    for (uint32_t i = 0; i < pl.n; ++i) {
        for (int q = 0; q < 12; ++q) {
            float o[3], d[3] = {0.0f, 0.0f, 0.0f};
            for (int k = 0; k < 3; ++k) {
                const float *v = &s->vertices[3 * (size_t)s->indices[3 * (size_t)((q * 7 + i) % s->num_triangles)]];
                o[k] = (q & 1) ? v[k] : lo[k] + (hi[k] - lo[k]) * sgrt_test_rand(&seed);
            }
            o[pl.axis[i]] = pl.coord[i];
            int dir_axis = (int)((pl.axis[i] + 1 + (q / 2) % 2) % 3);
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
        float o[3] = {0.5f * (lo[0] + hi[0]), 0.5f * (lo[1] + hi[1]), 0.5f * (lo[2] + hi[2])};
        float d[3] = {-0.0f, 0.0f, -0.0f};
        o[pl.axis[i]] = pl.coord[i];
        d[pl.axis[i]] = i % 2 ? 1.0f : -1.0f;
        rays[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    if (n)
        check_vs_brute(ctx, s, p, rays, n);
    free(rays);
}

static void test_axis_parallel_on_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"cornell", "plane-grid", "cube", "random:1000", "teapot-in-stadium"};
    sgrt_accel_params leaf1 = {0};
    leaf1.leaf_size = 1;
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = builtin(names[i]);
        check_axis_rays(ctx, s, NULL);
        check_axis_rays(ctx, s, &leaf1);
        sgrt_scene_destroy(s);
    }
}

/* Teapot in a stadium and the deepest class tree the builder makes (leaf
 * 1, one class: depth log2 n, the stack sized from it), camera and random
 * rays against the brute force. */
static void test_teapot_and_deepest(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("teapot-in-stadium");
    sgrt_ray *cam = sgrt_test_camera_rays(s, 64, 48);
    sgrt_ray *rnd = sgrt_test_random_rays(s, 1024, 4);
    sgrt_accel_params deep = {0};
    deep.leaf_size = 1;
    deep.resolution = 1;
    check_vs_brute(ctx, s, NULL, cam, 64 * 48);
    check_vs_brute(ctx, s, NULL, rnd, 1024);
    check_vs_brute(ctx, s, &deep, cam, 64 * 48);
    check_vs_brute(ctx, s, &deep, rnd, 1024);
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, &deep, &a));
    assert_int_equal(a->info.stack_size, sgrt_ilsg_depth(s->num_triangles, 1));
    print_message("teapot-in-stadium leaf 1: depth %u, stack %u\n", a->info.max_depth, a->info.stack_size);
    sgrt_accel_destroy(a);
    free(cam);
    free(rnd);
    sgrt_scene_destroy(s);
}

/* Coordinates around 3e7 (rounding of the loose bounds, host/accel/ilsg.c). */
static void test_far_coordinates(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("random:2000");
    for (uint32_t i = 0; i < 3 * s->num_vertices; ++i)
        s->vertices[i] = s->vertices[i] * 1e-3f + 3.0e7f;
    sgrt_ray *rnd = sgrt_test_random_rays(s, 512, 8);
    check_vs_brute(ctx, s, NULL, rnd, 512);
    free(rnd);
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
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_ILSG, NULL, &a));
    for (int occluded = 0; occluded < 2; ++occluded) {
        sgrt_test_packet_equals_single(ctx, s, a, cam, n, occluded);
        sgrt_test_packet_equals_single(ctx, s, a, rnd, n - 5, occluded);
    }
    sgrt_accel_destroy(a);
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
    check_all(ctx, s, NULL, cam, 32 * 24);
    free(cam);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_builtin_scenes),      cmocka_unit_test(test_parameters),
        cmocka_unit_test(test_axis_parallel_on_planes), cmocka_unit_test(test_teapot_and_deepest),
        cmocka_unit_test(test_far_coordinates),     cmocka_unit_test(test_packet_equals_single),
        cmocka_unit_test(test_real_scene_smoke),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
