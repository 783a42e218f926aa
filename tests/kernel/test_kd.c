/* test_kd.c — the kD-tree kernels against the double-precision host oracle:
 * built-in scenes with camera and random rays, closest and any hit,
 * single-ray and packet kernels, and the docs/design.md §7 cases: axis-parallel
 * rays lying in split planes and in the plane of planar triangles, +0.0 and
 * -0.0 direction components, rays starting on surfaces, the deepest tree
 * the builder makes, huge and tiny extents, one-triangle and empty scenes. */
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

static void check_all_modes(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p,
                            const sgrt_ray *rays, uint32_t n)
{
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < 2; ++packet)
            sgrt_test_check_accel(ctx, s, SGRT_ACCEL_KD, p, rays, n, occluded, packet, 2);
}

/* The kD kernels against the brute-force kernel (the same float
 * intersection): hit / miss and closest t identical, occlusion identical;
 * where they differ, the kD result must match the double oracle instead.
 * For rays where float and double legitimately differ (origins on
 * surfaces, huge triangles, triangles far below the rays' precision, where
 * the float test can report hits the tree rightly never tests). */
static void check_vs_brute(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p, const sgrt_ray *rays,
                           uint32_t n)
{
    sgrt_accel *kd = NULL, *bf = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_KD, p, &kd));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &bf));
    sgrt_hit *hk = calloc(n, sizeof *hk), *hb = calloc(n, sizeof *hb);
    assert_non_null(hk);
    assert_non_null(hb);
    for (int occluded = 0; occluded < 2; ++occluded) {
        sgrt_device_scene *dk = NULL, *db = NULL;
        uint32_t f = occluded ? SGRT_FEATURE_ANY_HIT : 0u;
        SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, kd, f, &dk));
        SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, bf, f, &db));
        SGRT_ASSERT_OK(sgrt_trace_device(db, rays, n, 0, hb, NULL, NULL));
        for (int packet = 0; packet < 2; ++packet) {
            SGRT_ASSERT_OK(sgrt_trace_device(dk, rays, n, packet, hk, NULL, NULL));
            for (uint32_t i = 0; i < n; ++i) {
                int ok = (hk[i].prim == SGRT_NO_HIT) == (hb[i].prim == SGRT_NO_HIT);
                if (ok && !occluded)
                    ok = hk[i].t == hb[i].t;
                if (!ok) { /* the brute-force kernel can be wrong on noise-level triangles: ask the oracle */
                    sgrt_hit ref;
                    int ref_hit = occluded ? sgrt_oracle_any(s, &rays[i], &ref)
                                           : (sgrt_oracle_closest(s, &rays[i], &ref), ref.prim != SGRT_NO_HIT);
                    ok = ref_hit == (hk[i].prim != SGRT_NO_HIT);
                    if (ok && ref_hit && !occluded)
                        ok = fabsf(hk[i].t - ref.t) <= 1e-5f * fmaxf(1.0f, fabsf(ref.t));
                }
                if (!ok)
                    fail_msg("kd%s%s vs brute: ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g, tmin %g): kd t=%.9g prim %u, "
                             "brute t=%.9g prim %u",
                             packet ? " packet" : "", occluded ? " any-hit" : "", i, (double)rays[i].ox,
                             (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx, (double)rays[i].dy,
                             (double)rays[i].dz, (double)rays[i].tmin, (double)hk[i].t, hk[i].prim, (double)hb[i].t,
                             hb[i].prim);
            }
        }
        sgrt_device_scene_destroy(dk);
        sgrt_device_scene_destroy(db);
    }
    free(hk);
    free(hb);
    sgrt_accel_destroy(kd);
    sgrt_accel_destroy(bf);
}

static void check_scene(sgrt_context *ctx, const char *name, uint32_t nrand)
{
    sgrt_scene *s = builtin(name);
    sgrt_ray *cam = sgrt_test_camera_rays(s, 64, 48);
    sgrt_ray *rnd = sgrt_test_random_rays(s, nrand, 17);
    check_all_modes(ctx, s, NULL, cam, 64 * 48);
    check_all_modes(ctx, s, NULL, rnd, nrand);
    free(cam);
    free(rnd);
    sgrt_scene_destroy(s);
}

static void test_builtin_scenes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"cornell", "one-triangle", "empty", "plane-grid", "cube", "point", "sphere:3"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i)
        check_scene(ctx, names[i], 1000);
}

static void test_random_and_stadium(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    check_scene(ctx, "random:2000", 2000);
    /* Stadium: against the brute-force kernel (hits on the huge floor at a
     * shallow angle differ between float and double by more than the
     * oracle's tolerance, for the brute-force kernel as much as for the
     * tree); the oracle still checks the teapot region's rays elsewhere. */
    sgrt_scene *s = builtin("teapot-in-stadium");
    sgrt_ray *cam = sgrt_test_camera_rays(s, 64, 48);
    sgrt_ray *rnd = sgrt_test_random_rays(s, 3000, 23);
    check_vs_brute(ctx, s, NULL, cam, 64 * 48);
    check_vs_brute(ctx, s, NULL, rnd, 3000);
    free(cam);
    free(rnd);
    sgrt_scene_destroy(s);
}

static void test_degenerate_and_extents(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    check_scene(ctx, "needles", 1000);
    check_scene(ctx, "huge", 1000);
    check_scene(ctx, "tiny", 1000);
}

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
    check_all_modes(ctx, s, p, rays, n);
    free(rays);
    sgrt_accel_destroy(a);
}

static void test_axis_rays_in_split_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"cornell", "cube", "plane-grid", "random:500", "teapot-in-stadium"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = builtin(names[i]);
        axis_rays_through_splits(ctx, s, NULL);
        sgrt_scene_destroy(s);
    }
}

/* The flat grid in z = 0: rays in the plane (never hit, no NaN trouble),
 * perpendicular rays through every grid vertex and edge midpoint
 * (watertight across leaves), and rays starting on the plane. */
static void test_plane_grid_cases(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("plane-grid");
    uint32_t cap = 4 * 65 * 65 + 64, n = 0;
    sgrt_ray *rays = calloc(cap, sizeof *rays);
    assert_non_null(rays);
    for (int j = 0; j <= 64; ++j)
        for (int i = 0; i <= 64; ++i) {
            float x = -1.0f + 2.0f * (float)i / 64.0f, y = -1.0f + 2.0f * (float)j / 64.0f;
            rays[n++] = (sgrt_ray){x, y, 1.0f, 0.0f, 0.0f, 0.0f, -1.0f, INFINITY};
            rays[n++] = (sgrt_ray){x, y, -2.0f, 0.0f, -0.0f, 0.0f, 1.0f, INFINITY};
            /* On the surface, leaving it: tmin = 0 hits at t = 0 (oracle rule). */
            rays[n++] = (sgrt_ray){x * 0.99f, y * 0.99f, 0.0f, 0.0f, 0.0f, -0.0f, 1.0f, INFINITY};
            if (n + 1 < cap && (i & 7) == 0)
                rays[n++] = (sgrt_ray){x, y, 0.0f, 0.0f, 1.0f, (j & 1) ? 0.0f : 0.5f, 0.0f, INFINITY};
        }
    check_all_modes(ctx, s, NULL, rays, n);
    free(rays);
    sgrt_scene_destroy(s);
}

/* Rays starting on a surface point of the sphere, leaving outwards and
 * inwards, with tmin 0 and tmin 1e-4; against the brute-force kernel, since
 * a self-hit at t ~ 1e-8 is a matter of float against double. */
static void test_rays_from_surfaces(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("sphere:3");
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
    check_vs_brute(ctx, s, NULL, rays, n);
    free(rays);
    sgrt_scene_destroy(s);
}

/* The deepest tree the builder makes: depth at the default limit (25) and
 * at the hard limit (64); the stack is sized from it. */
static sgrt_scene *deep_scene(uint32_t nt)
{
    sgrt_scene *s = sgrt_scene_alloc("test:deep");
    assert_non_null(s);
    s->num_vertices = 3 * nt;
    s->num_triangles = nt;
    s->vertices = calloc(9 * (size_t)nt, sizeof(float));
    s->indices = calloc(3 * (size_t)nt, sizeof(uint32_t));
    s->tri_material = calloc(nt, sizeof(uint32_t));
    assert_non_null(s->vertices);
    for (uint32_t i = 0; i < nt; ++i) {
        /* Scales 2^(0.8 (nt/2 - i)): the watertight test's cubic terms stay in float range. */
        float x = exp2f(0.8f * (float)((int)(nt / 2) - (int)i)), w = 0.25f * x;
        float v[9] = {x, 0, 0, x + w, 0, x, x, x, 0.5f * x};
        memcpy(&s->vertices[9 * i], v, sizeof v);
        for (int k = 0; k < 3; ++k)
            s->indices[3 * i + k] = 3 * i + (uint32_t)k;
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
    if (!ctx)
        skip();
    uint32_t nr = 2000;
    sgrt_scene *s = deep_scene(40);
    sgrt_ray *rays = deep_rays(40, nr);
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_KD, NULL, &a));
    assert_int_equal(a->info.max_depth, 25);
    sgrt_accel_destroy(a);
    /* Against the brute-force kernel (oracle where they differ): float t of
     * grazing hits on the tiny triangles differs from double by > 1e-5. */
    check_vs_brute(ctx, s, NULL, rays, nr);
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
    sgrt_accel_destroy(a);
    check_vs_brute(ctx, s, &p, rays, nr);
    /* No axis_rays_through_splits here: rays at the big end's offsets pass
     * triangles 1e-16 of their offset, where even the double oracle reports
     * noise hits; the other scenes cover axis rays in split planes. */
    free(rays);
    sgrt_scene_destroy(s);
}

/* Packet and single-ray kernels agree on hit / miss and t exactly. */
static void test_packet_equals_single(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("cornell");
    sgrt_accel *a = NULL;
    sgrt_device_scene *ds = NULL;
    uint32_t n = 64 * 48;
    sgrt_ray *rays = sgrt_test_camera_rays(s, 64, 48);
    sgrt_ray *rnd = sgrt_test_random_rays(s, 1000 + 5, 99);
    sgrt_hit *h1 = calloc(n, sizeof *h1), *h2 = calloc(n, sizeof *h2);
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_KD, NULL, &a));
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, 0, &ds));
    for (int set = 0; set < 2; ++set) {
        uint32_t m = set ? 1005 : n;
        const sgrt_ray *r = set ? rnd : rays;
        SGRT_ASSERT_OK(sgrt_trace_device(ds, r, m, 0, h1, NULL, NULL));
        SGRT_ASSERT_OK(sgrt_trace_device(ds, r, m, 1, h2, NULL, NULL));
        for (uint32_t i = 0; i < m; ++i) {
            assert_int_equal(h1[i].prim == SGRT_NO_HIT, h2[i].prim == SGRT_NO_HIT);
            if (h1[i].t != h2[i].t)
                fail_msg("ray %u: single t %.9g, packet t %.9g", i, (double)h1[i].t, (double)h2[i].t);
        }
    }
    free(h1);
    free(h2);
    free(rays);
    free(rnd);
    sgrt_device_scene_destroy(ds);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* Optional smoke test on a real scene (skipped when not present). */
static void test_real_scene_smoke(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = NULL;
    if (sgrt_scene_load(SGRT_SOURCE_DIR "/../shared/scenes/head/head.obj.gz", NULL, &s) != SGRT_OK) {
        print_message("head scene not found: %s\n", sgrt_last_error());
        skip();
    }
    sgrt_ray *rays = sgrt_test_camera_rays(s, 32, 24);
    sgrt_test_check_accel(ctx, s, SGRT_ACCEL_KD, NULL, rays, 32 * 24, 0, 0, 4);
    sgrt_test_check_accel(ctx, s, SGRT_ACCEL_KD, NULL, rays, 32 * 24, 0, 1, 4);
    free(rays);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_builtin_scenes),
        cmocka_unit_test(test_random_and_stadium),
        cmocka_unit_test(test_degenerate_and_extents),
        cmocka_unit_test(test_axis_rays_in_split_planes),
        cmocka_unit_test(test_plane_grid_cases),
        cmocka_unit_test(test_rays_from_surfaces),
        cmocka_unit_test(test_deepest_tree),
        cmocka_unit_test(test_packet_equals_single),
        cmocka_unit_test(test_real_scene_smoke),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
