/* test_embree.c — Embree 3 as a second oracle: Embree against the
 * double-precision oracle on built-in scenes (single rays and 16-ray
 * packets, closest and any hit), and the BVH kernels against Embree on a
 * real scene (head). Skips when the library has no Embree, when no OpenCL
 * device is there (BVH part) or when the real scene is not found. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "support.h"

#include "accel/accel.h"
#include "reference/embree.h"
#include "reference/oracle.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"

/** Same answer: occlusion, or hit/miss and t within 1e-5 relative. */
static int agree(const sgrt_hit *a, const sgrt_hit *b, int occluded)
{
    int ha = a->prim != SGRT_NO_HIT, hb = b->prim != SGRT_NO_HIT;
    if (ha != hb)
        return 0;
    if (!ha || occluded)
        return 1;
    return fabsf(a->t - b->t) <= 1e-5f * fmaxf(1.0f, fabsf(b->t));
}

/** Embree against the oracle; at most max_bad disagreements (rays that
 *  graze an edge, where float and double may differ). */
static void check_embree_oracle(sgrt_embree *e, const sgrt_scene *s, const sgrt_ray *rays, uint32_t n,
                                uint32_t max_bad)
{
    sgrt_hit *hits = calloc(n ? n : 1, sizeof *hits);
    assert_non_null(hits);
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < 2; ++packet) {
            double sec = -1.0;
            SGRT_ASSERT_OK(sgrt_embree_trace(e, rays, n, occluded, packet, hits, &sec));
            assert_true(sec >= 0.0);
            uint32_t bad = 0;
            for (uint32_t i = 0; i < n; ++i) {
                sgrt_hit ref;
                if (occluded)
                    sgrt_oracle_any(s, &rays[i], &ref);
                else
                    sgrt_oracle_closest(s, &rays[i], &ref);
                if (occluded && hits[i].prim != SGRT_NO_HIT)
                    assert_true(hits[i].t >= rays[i].tmin && hits[i].t < rays[i].tmax);
                if (!occluded && hits[i].prim == SGRT_NO_HIT)
                    assert_true(isinf(hits[i].t));
                if (!agree(&hits[i], &ref, occluded) && ++bad > max_bad)
                    fail_msg("%s embree%s%s: ray %u (o %.9g %.9g %.9g d %.9g %.9g %.9g): embree prim %u t %.9g, "
                             "oracle prim %u t %.9g",
                             s->path, packet ? " packet16" : "", occluded ? " occluded" : "", i, (double)rays[i].ox,
                             (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx, (double)rays[i].dy,
                             (double)rays[i].dz, hits[i].prim, (double)hits[i].t, ref.prim, (double)ref.t);
                /* Closest hits with the same t: u, v describe the same point. */
                if (!occluded && ref.prim != SGRT_NO_HIT && hits[i].prim == ref.prim)
                    assert_true(fabsf(hits[i].u - ref.u) < 1e-3f && fabsf(hits[i].v - ref.v) < 1e-3f);
            }
        }
    free(hits);
}

static sgrt_embree *create_or_skip(const sgrt_scene *s)
{
    sgrt_embree *e = NULL;
    sgrt_status st = sgrt_embree_create(s, 2, &e);
    if (st == SGRT_ERR_UNSUPPORTED) {
        print_message("skipped: %s\n", sgrt_last_error());
        return NULL;
    }
    SGRT_ASSERT_OK(st);
    return e;
}

static void test_embree_builtin(void **state)
{
    (void)state;
    const char *names[] = {"cornell", "teapot-in-stadium", "random:2000", "sphere:3", "cube",
                           "plane-grid", "needles", "one-triangle", "empty"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; ++k) {
        sgrt_scene *s = NULL;
        SGRT_ASSERT_OK(sgrt_scene_builtin(names[k], &s));
        sgrt_embree *e = create_or_skip(s);
        if (!e) {
            sgrt_scene_destroy(s);
            skip();
        }
        double build = -1.0;
        uint64_t bytes = 0;
        sgrt_embree_info(e, &build, &bytes);
        assert_true(build >= 0.0);
        if (s->num_triangles > 100)
            assert_true(bytes > 0);
        uint32_t n = 1000 + 5; /* not a multiple of 16 */
        sgrt_ray *rays = sgrt_test_random_rays(s, n, 77 + k);
        check_embree_oracle(e, s, rays, n, 2);
        free(rays);
        rays = sgrt_test_camera_rays(s, 32, 24);
        check_embree_oracle(e, s, rays, 32 * 24, 2);
        free(rays);
        sgrt_embree_destroy(e);
        sgrt_scene_destroy(s);
    }
}

/* Invalid rays miss (the kernels' rules), and destroy(NULL) is a no-op. */
static void test_embree_invalid_rays(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cube", &s));
    sgrt_embree *e = create_or_skip(s);
    if (!e) {
        sgrt_scene_destroy(s);
        skip();
    }
    sgrt_ray rays[4] = {{0.5f, 0.5f, -1.0f, 0.0f, 0.0f, 0.0f, 0.0f, INFINITY},
                        {0.5f, 0.5f, -1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f},
                        {0.5f, 0.5f, -1.0f, 0.0f, NAN, 0.0f, 1.0f, INFINITY},
                        {0.5f, 0.5f, -1.0f, 0.0f, 0.0f, 0.0f, 1.0f, INFINITY}};
    sgrt_hit hits[4];
    for (int packet = 0; packet < 2; ++packet) {
        SGRT_ASSERT_OK(sgrt_embree_trace(e, rays, 4, 0, packet, hits, NULL));
        for (int i = 0; i < 3; ++i)
            assert_int_equal(hits[i].prim, SGRT_NO_HIT);
        assert_true(hits[3].prim != SGRT_NO_HIT && fabsf(hits[3].t - 1.0f) < 1e-6f);
    }
    sgrt_embree_destroy(e);
    sgrt_embree_destroy(NULL);
    sgrt_scene_destroy(s);
}

/* The BVH kernels agree with Embree on a real scene, camera and random rays. */
static void test_bvh_against_embree_real(void **state)
{
    (void)state;
    const char *path = SGRT_SOURCE_DIR "/scenes/head.json";
    if (access(path, R_OK) != 0) {
        print_message("skipped: %s not found\n", path);
        skip();
    }
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = NULL;
    sgrt_load_options lo = {0, 1};
    if (sgrt_scene_load(path, &lo, &s) != SGRT_OK) {
        print_message("skipped: %s\n", sgrt_last_error());
        skip();
    }
    sgrt_embree *e = create_or_skip(s);
    if (!e) {
        sgrt_scene_destroy(s);
        skip();
    }
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BVH, NULL, &a));
    uint32_t nc = 128 * 96, nr = 4000;
    sgrt_ray *sets[2] = {sgrt_test_camera_rays(s, 128, 96), sgrt_test_random_rays(s, nr, 5)};
    uint32_t counts[2] = {nc, nr};
    for (int occluded = 0; occluded < 2; ++occluded) {
        sgrt_device_scene *ds = NULL;
        SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, occluded ? SGRT_FEATURE_ANY_HIT : 0u, &ds));
        for (int k = 0; k < 2; ++k) {
            uint32_t n = counts[k];
            sgrt_hit *hb = calloc(n, sizeof *hb), *he = calloc(n, sizeof *he);
            assert_true(hb && he);
            SGRT_ASSERT_OK(sgrt_embree_trace(e, sets[k], n, occluded, 0, he, NULL));
            for (int packet = 0; packet < 2; ++packet) {
                SGRT_ASSERT_OK(sgrt_trace_device(ds, sets[k], n, packet, hb, NULL, NULL));
                uint32_t bad = 0, hitsn = 0;
                for (uint32_t i = 0; i < n; ++i) {
                    hitsn += hb[i].prim != SGRT_NO_HIT;
                    bad += !agree(&hb[i], &he[i], occluded);
                }
                print_message("head %s%s%s: %u of %u rays differ from Embree (%u hits)\n",
                              k ? "random" : "camera", packet ? " packet" : "", occluded ? " any-hit" : "", bad, n,
                              hitsn);
                assert_true(hitsn > 0);
                assert_true(bad <= n / 2000 + 1); /* edge grazers only: <= 0.05 % */
            }
            free(hb);
            free(he);
        }
        sgrt_device_scene_destroy(ds);
    }
    free(sets[0]);
    free(sets[1]);
    sgrt_accel_destroy(a);
    sgrt_embree_destroy(e);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_embree_builtin),
        cmocka_unit_test(test_embree_invalid_rays),
        cmocka_unit_test(test_bvh_against_embree_real),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
