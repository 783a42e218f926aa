/* test_sg.c — Splitted Grid traversal kernels (sg and sg-sah) against the
 * double-precision oracle: built-in and random scenes, camera and random
 * rays, closest and any hit, single-ray and packet kernels; rays exactly
 * along split planes and cell borders (axis-parallel, +0.0 and -0.0
 * components), primitives on split planes, a zero-width axis, teapot in a
 * stadium, one triangle, an empty scene, the deepest tree the builder makes,
 * and an optional smoke test on a real scene. */
#include <math.h>
#include <stdio.h>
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

static int packet_modes(void)
{
    const char *e = getenv("SGRT_TEST_SG_NO_PACKET");
    return e && *e ? 1 : 2;
}

static void check_all(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel_params *p, const sgrt_ray *rays,
                      uint32_t n)
{
    for (int sah = 0; sah < 2; ++sah) {
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, sah ? SGRT_ACCEL_SG_SAH : SGRT_ACCEL_SG, p, &a));
        for (int occluded = 0; occluded < 2; ++occluded)
            for (int packet = 0; packet < packet_modes(); ++packet)
                sgrt_test_check_built(ctx, s, a, rays, n, occluded, packet, 4);
        sgrt_accel_destroy(a);
    }
}

/* Same rays through the brute-force kernel and through `type`: the same
 * float intersection test, so hit/miss and t must agree exactly (closest)
 * or occlusion must agree (any hit). Isolates the traversal from grazing. */
static void check_vs_brute(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel_type type,
                           const sgrt_accel_params *p, const sgrt_ray *rays, uint32_t n, int occluded, int packet)
{
    sgrt_accel *a = NULL, *b = NULL;
    sgrt_device_scene *da = NULL, *db = NULL;
    sgrt_hit *ha = calloc(n, sizeof *ha), *hb = calloc(n, sizeof *hb);
    uint32_t f = occluded ? SGRT_FEATURE_ANY_HIT : 0u;
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, p, &a));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &b));
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, f, &da));
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, b, f, &db));
    SGRT_ASSERT_OK(sgrt_trace_device(da, rays, n, packet, ha, NULL, NULL));
    SGRT_ASSERT_OK(sgrt_trace_device(db, rays, n, 0, hb, NULL, NULL));
    for (uint32_t i = 0; i < n; ++i) {
        int ok = (ha[i].prim == SGRT_NO_HIT) == (hb[i].prim == SGRT_NO_HIT);
        if (ok && !occluded)
            ok = ha[i].t == hb[i].t;
        if (!ok)
            fail_msg("%s%s%s ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g): t=%.9g prim %u, brute t=%.9g prim %u",
                     sgrt_accel_type_name(type), packet ? " packet" : "", occluded ? " any" : "", i,
                     (double)rays[i].ox, (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx,
                     (double)rays[i].dy, (double)rays[i].dz, (double)ha[i].t, ha[i].prim, (double)hb[i].t,
                     hb[i].prim);
    }
    free(ha);
    free(hb);
    sgrt_device_scene_destroy(da);
    sgrt_device_scene_destroy(db);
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
        /* the oracle is O(triangles) per ray: fewer rays on the big scenes */
        int big = s->num_triangles > 5000;
        uint32_t w = big ? 16 : 32, h = big ? 12 : 24, nr = big ? 128 : 512;
        /* Camera and random rays in one set: one build per structure. */
        sgrt_ray *cam = sgrt_test_camera_rays(s, w, h);
        sgrt_ray *rnd = sgrt_test_random_rays(s, nr, 11 + i);
        sgrt_ray *all = malloc((w * h + nr) * sizeof *all);
        memcpy(all, cam, w * h * sizeof *all);
        memcpy(all + w * h, rnd, nr * sizeof *all);
        check_all(ctx, s, NULL, all, w * h + nr);
        free(all);
        free(cam);
        free(rnd);
        sgrt_scene_destroy(s);
    }
}

/* Other parameters: small and large resolutions, deep trees, SAH costs. */
static void test_parameters(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = builtin("random:2000");
    sgrt_ray *rnd = sgrt_test_random_rays(s, 512, 5);
    sgrt_accel_params ps[3] = {{2, 24, 1, 0, 0, 0, 0, 0}, {32, 4, 2, 0, 0, 0, 0, 0}, {5, 12, 3, 0.25f, 2.0f, 0, 0, 0}};
    for (int i = 0; i < 3; ++i)
        check_all(ctx, s, &ps[i], rnd, 512);
    free(rnd);
    sgrt_scene_destroy(s);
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
    float lo[3], hi[3];
    sgrt_scene_bounds(s, lo, hi);
    uint64_t seed = 77;
    uint32_t cap = nc * 12 + 16, n = 0;
    sgrt_ray *rays = calloc(cap, sizeof *rays);
    for (uint32_t i = 0; i < nc; ++i) {
        for (int q = 0; q < 12; ++q) {
            /* origin: on the plane along axes[i], elsewhere inside the scene box
             * or on a vertex coordinate */
            float o[3], d[3] = {0.0f, 0.0f, 0.0f};
            for (int k = 0; k < 3; ++k) {
                const float *v = &s->vertices[3 * (size_t)s->indices[3 * (size_t)((q * 7 + i) % s->num_triangles)]];
                o[k] = (q & 1) ? v[k] : lo[k] + (hi[k] - lo[k]) * sgrt_test_rand(&seed);
            }
            o[axes[i]] = coords[i];
            int dir_axis = (int)((axes[i] + 1 + (q / 2) % 2) % 3);
            float sign = (q / 4) % 2 ? -1.0f : 1.0f;
            d[dir_axis] = sign;
            /* -0.0 in the other components for half of them */
            for (int k = 0; k < 3; ++k)
                if (k != dir_axis && (q / 8) % 2)
                    d[k] = -0.0f;
            /* start outside the box along the direction */
            float ext = hi[dir_axis] - lo[dir_axis];
            if (q % 3 == 0)
                o[dir_axis] = sign > 0 ? lo[dir_axis] - 0.5f * ext - 1.0f : hi[dir_axis] + 0.5f * ext + 1.0f;
            rays[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
        }
    }
    /* rays along the split plane's own axis too (perpendicular to planes) */
    for (uint32_t i = 0; i < nc && n < cap; ++i) {
        float o[3] = {0.5f * (lo[0] + hi[0]), 0.5f * (lo[1] + hi[1]), 0.5f * (lo[2] + hi[2])};
        float d[3] = {-0.0f, 0.0f, -0.0f};
        o[axes[i]] = coords[i];
        d[axes[i]] = i % 2 ? 1.0f : -1.0f;
        rays[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    sgrt_accel_destroy(a);
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < packet_modes(); ++packet)
            sgrt_test_check_accel(ctx, s, type, NULL, rays, n, occluded, packet, 8);
    free(rays);
}

static void test_axis_parallel_on_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    const char *names[] = {"cornell", "plane-grid", "cube", "random:1000", "teapot-in-stadium"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = builtin(names[i]);
        check_axis_rays(ctx, s, SGRT_ACCEL_SG);
        check_axis_rays(ctx, s, SGRT_ACCEL_SG_SAH);
        sgrt_scene_destroy(s);
    }
}

/* An axis-aligned grid of unit squares: every triangle edge lies on a cell
 * border of a uniform r = 8 grid, and rays run along the borders. */
static sgrt_scene *grid_scene(int g)
{
    sgrt_scene *s = sgrt_scene_alloc("test:grid");
    assert_non_null(s);
    s->num_vertices = (uint32_t)((g + 1) * (g + 1) * 2);
    s->vertices = malloc(3 * sizeof(float) * s->num_vertices);
    s->num_triangles = (uint32_t)(g * g * 4);
    s->indices = malloc(3 * sizeof(uint32_t) * s->num_triangles);
    s->tri_material = calloc(s->num_triangles, sizeof(uint32_t));
    uint32_t nv = 0, nt = 0;
    for (int layer = 0; layer < 2; ++layer)
        for (int j = 0; j <= g; ++j)
            for (int i = 0; i <= g; ++i) {
                s->vertices[3 * nv] = (float)i;
                s->vertices[3 * nv + 1] = layer ? (float)j : 0.0f;
                s->vertices[3 * nv + 2] = layer ? (float)g : (float)j;
                ++nv;
            }
    for (int layer = 0; layer < 2; ++layer)
        for (int j = 0; j < g; ++j)
            for (int i = 0; i < g; ++i) {
                uint32_t b = (uint32_t)(layer * (g + 1) * (g + 1)), a = b + (uint32_t)(j * (g + 1) + i);
                uint32_t q[4] = {a, a + 1, a + (uint32_t)g + 2, a + (uint32_t)g + 1};
                uint32_t t[6] = {q[0], q[1], q[2], q[0], q[2], q[3]};
                memcpy(&s->indices[3 * nt], t, sizeof t);
                nt += 2;
            }
    return s;
}

static void test_primitives_on_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = grid_scene(16);
    /* rays along grid lines (cell borders of the uniform grid), axis-parallel */
    enum { FAR_RAYS = 512 };
    uint32_t n = 0, cap = 4096;
    sgrt_ray *rays = calloc(cap + 256 + FAR_RAYS, sizeof *rays);
    for (int i = 0; i <= 16 && n + 8 <= cap; ++i)
        for (int j = 0; j <= 16 && n + 8 <= cap; j += 2) {
            float x = (float)i, z = (float)j;
            rays[n++] = (sgrt_ray){x, 5.0f, z, 0.0f, 0.0f, -1.0f, -0.0f, INFINITY};  /* down onto the floor */
            rays[n++] = (sgrt_ray){x, 0.0f, -3.0f, 0.0f, -0.0f, 0.0f, 1.0f, INFINITY}; /* in the floor plane */
            rays[n++] = (sgrt_ray){x, z, 40.0f, 0.0f, 0.0f, -0.0f, -1.0f, INFINITY};  /* onto the wall */
            rays[n++] = (sgrt_ray){x, -1.0f, z, 0.0f, 0.0f, 1.0f, 0.0f, INFINITY};    /* up through a vertex */
            rays[n++] = (sgrt_ray){-2.0f, z, 16.0f, 0.0f, 1.0f, 0.0f, -0.0f, INFINITY}; /* in the wall plane */
            rays[n++] = (sgrt_ray){x + 0.5f, 3.0f, z, 0.0f, 0.0f, -1.0f, 0.0f, INFINITY};
            rays[n++] = (sgrt_ray){x, 3.0f, z + 0.5f, 0.0f, -0.0f, -1.0f, -0.0f, INFINITY};
            rays[n++] = (sgrt_ray){x, z, 8.0f, 0.0f, 0.0f, 0.0f, 1.0f, INFINITY}; /* from inside to the wall */
        }
    sgrt_ray *rnd = sgrt_test_random_rays(s, 256, 3);
    memcpy(rays + n, rnd, 256 * sizeof *rays);
    n += 256;
    free(rnd);
    /* Leaves of one primitive: the cells on a shared edge or vertex cannot
     * separate its triangles and split down to the depth limit (7 levels:
     * 1.5 million nodes for these 1024 triangles; 10 levels made 55 million,
     * 6.5 s per build, many minutes under the sanitizers). */
    sgrt_accel_params p = {8, 7, 1, 0, 0, 0, 0, 0};
    check_all(ctx, s, &p, rays, n);
    check_all(ctx, s, NULL, rays, n);
    /* Rays from 1e5 away at the inner grid vertices: at t = 1e5 a few ulp
     * of t exceed the builder's pad, so only the kernel's interval widening
     * (SGRT_SG_EPS_T) keeps the hit's cell visited; without it some of
     * these miss. The oracle's tolerance is not made for such rays, so
     * they go to the comparison with the brute-force kernel only. */
    uint64_t seed = 11;
    for (int i = 0; i < FAR_RAYS; ++i) {
        float tx = (float)(1 + i % 15), tz = (float)(1 + (i / 15) % 15), d[3];
        for (int k = 0; k < 3; ++k)
            d[k] = 2.0f * sgrt_test_rand(&seed) - 1.0f;
        d[1] = -0.2f - fabsf(d[1]); /* downwards, onto the floor */
        rays[n++] = (sgrt_ray){tx - 1e5f * d[0], -1e5f * d[1], tz - 1e5f * d[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    /* and hit for hit against the brute-force kernel, which uses the same
     * float triangle test: no allowance for rays grazing an edge. The
     * other structures take the same rays (not only the SG's concern: the
     * far rays found the BVH and the LSG culling boxes against an unwidened
     * tmax, box.h SGRT_BOX_CULL). */
    const sgrt_accel_type others[] = {SGRT_ACCEL_LSG, SGRT_ACCEL_LSG_SAH, SGRT_ACCEL_BVH, SGRT_ACCEL_KD};
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < packet_modes(); ++packet) {
            check_vs_brute(ctx, s, SGRT_ACCEL_SG, &p, rays, n, occluded, packet);
            check_vs_brute(ctx, s, SGRT_ACCEL_SG_SAH, NULL, rays, n, occluded, packet);
            for (size_t k = 0; k < sizeof others / sizeof others[0]; ++k)
                check_vs_brute(ctx, s, others[k], NULL, rays, n, occluded, packet);
        }
    free(rays);
    sgrt_scene_destroy(s);
}

/* The deepest tree (depth 64, r = 32, stack 64 * 31 entries): rays at the
 * shared vertex from all sides exercise the full stack. */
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
        /* aim at a point of one of the triangles at distance 2^-(i % 60)
         * from the shared vertex (every level of the tree), or at the vertex */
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
    for (int pass = 0; pass < 2; ++pass) {
        const char *only = getenv("SGRT_TEST_SG_DEEP_RES");
        uint32_t res = only ? (uint32_t)atoi(only) : (pass ? 32u : 2u);
        sgrt_accel_params p = {res, 64, 1, 0, 0, 0, 0, 0};
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_SG, &p, &a));
        print_message("deep tree r = %u: depth %u, stack %u entries\n", res, a->info.max_depth, a->info.stack_size);
        assert_true(a->info.max_depth >= 32);
        assert_int_equal(a->info.stack_size, a->info.max_depth * (res - 1));
        sgrt_accel_destroy(a);
        for (int occluded = 0; occluded < 2; ++occluded)
            for (int packet = 0; packet < packet_modes(); ++packet)
                check_vs_brute(ctx, s, SGRT_ACCEL_SG, &p, rays, n, occluded, packet);
    }
    free(rays);
    sgrt_scene_destroy(s);
}

/* Packet and single-ray kernels give bit-identical records. */
static void test_packet_equals_single(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx || packet_modes() < 2)
        skip();
    sgrt_scene *s = builtin("teapot-in-stadium");
    uint32_t n = 32 * 24;
    sgrt_ray *cam = sgrt_test_camera_rays(s, 32, 24);
    sgrt_ray *rnd = sgrt_test_random_rays(s, n - 5, 99);
    for (int sah = 0; sah < 2; ++sah)
        for (int occluded = 0; occluded < 2; ++occluded)
            for (int set = 0; set < 2; ++set) {
                sgrt_accel *a = NULL;
                uint32_t m = set ? n - 5 : n; /* not a multiple of 16: padding lanes */
                const sgrt_ray *rays = set ? rnd : cam;
                SGRT_ASSERT_OK(sgrt_accel_build(s, sah ? SGRT_ACCEL_SG_SAH : SGRT_ACCEL_SG, NULL, &a));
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
        sgrt_test_check_accel(ctx, s, sah ? SGRT_ACCEL_SG_SAH : SGRT_ACCEL_SG, NULL, cam, 32 * 24, 0, 0, 4);
    free(cam);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_deepest_tree),
        cmocka_unit_test(test_builtin_scenes),       cmocka_unit_test(test_parameters),
        cmocka_unit_test(test_axis_parallel_on_planes), cmocka_unit_test(test_primitives_on_planes),
        cmocka_unit_test(test_packet_equals_single),
        cmocka_unit_test(test_real_scene_smoke),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
