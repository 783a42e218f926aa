/* test_public_api.c — the C API behind the Python package (issue 30):
 * scenes from arrays, the mesh copied out, camera overrides, the default
 * structure, devices by index, the tracer (in place and copied arrays,
 * counters, any hit) against sgrt_trace, sgrt_rays_pack, and error rows. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "support.h"

static void test_scene_from_arrays(void **state)
{
    (void)state;
    const float v[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    const uint32_t t[] = {0, 1, 3, 0, 3, 2};
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_create(v, 4, t, 2, &s));
    sgrt_scene_info si;
    sgrt_scene_get_info(s, &si);
    assert_int_equal(si.num_triangles, 2);
    assert_int_equal(si.num_lights, 1); /* framed as a bare mesh */
    float v2[12];
    uint32_t t2[6];
    sgrt_scene_get_mesh(s, v2, t2);
    assert_memory_equal(v, v2, sizeof v);
    assert_memory_equal(t, t2, sizeof t);
    /* camera: one value at a time, refused ones change nothing */
    const float eye[3] = {0.5f, 0.5f, 4.0f}, up_bad[3] = {0, 0, 1};
    SGRT_ASSERT_OK(sgrt_scene_set_camera(s, eye, NULL, NULL, 30.0f));
    sgrt_scene_get_info(s, &si);
    assert_true(si.eye[2] == 4.0f && si.fov_deg == 30.0f && si.up[1] == 1.0f);
    const float look[3] = {0.5f, 0.5f, 0.0f};
    SGRT_ASSERT_OK(sgrt_scene_set_camera(s, NULL, look, NULL, 0.0f));
    assert_int_equal(sgrt_scene_set_camera(s, NULL, NULL, up_bad, 0.0f), SGRT_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(sgrt_last_error(), "parallel"));
    assert_int_equal(sgrt_scene_set_camera(s, NULL, NULL, NULL, 180.0f), SGRT_ERR_INVALID_ARGUMENT);
    sgrt_scene_get_info(s, &si);
    assert_true(si.up[2] == 0.0f && si.fov_deg == 30.0f);
    sgrt_scene_destroy(s);
    /* bad arrays: the message names the triangle */
    const uint32_t bad[] = {0, 1, 9};
    assert_int_equal(sgrt_scene_create(v, 4, bad, 1, &s), SGRT_ERR_PARSE);
    assert_null(s);
    assert_non_null(strstr(sgrt_last_error(), "triangle 0: vertex index 9 out of range"));
    assert_int_equal(sgrt_scene_create(NULL, 4, t, 2, &s), SGRT_ERR_INVALID_ARGUMENT);
    SGRT_ASSERT_OK(sgrt_scene_create(NULL, 0, NULL, 0, &s)); /* empty is legal */
    sgrt_scene_destroy(s);
    assert_int_equal(sgrt_accel_type_default(), SGRT_ACCEL_BVH);
}

static void test_rays_pack(void **state)
{
    (void)state;
    const float o[3] = {1, 2, 3}, d[6] = {0, 0, 1, 0, 1, 0}, tmax[2] = {5, 6};
    sgrt_ray r[2];
    sgrt_rays_pack(2, o, 0, d, 3, NULL, 0, tmax, 1, r);
    assert_true(r[0].ox == 1 && r[1].oz == 3 && r[0].tmin == 0 && r[1].dy == 1 && r[0].tmax == 5 && r[1].tmax == 6);
    sgrt_rays_pack(2, o, 0, d, 3, NULL, 0, NULL, 0, r);
    assert_true(isinf(r[1].tmax));
}

static void test_devices(void **state)
{
    (void)state;
    if (!sgrt_test_context())
        skip();
    uint32_t n = 0;
    SGRT_ASSERT_OK(sgrt_device_count(&n));
    assert_true(n >= 1);
    char line[1024];
    SGRT_ASSERT_OK(sgrt_device_describe(0, line, sizeof line));
    assert_non_null(strstr(line, "compute units"));
    assert_int_equal(sgrt_device_describe(n, line, sizeof line), SGRT_ERR_NO_DEVICE);
    char tiny[8];
    SGRT_ASSERT_OK(sgrt_device_describe(0, tiny, sizeof tiny));
    assert_true(strlen(tiny) == 7);
}

static void test_tracer(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    uint32_t n = 32 * 24;
    sgrt_ray *rays = sgrt_test_camera_rays(s, 32, 24);
    /* page-aligned copies are wrapped in place, the others copied */
    sgrt_ray *ar = NULL;
    sgrt_hit *ah = NULL;
    assert_int_equal(posix_memalign((void **)&ar, 4096, n * sizeof *ar), 0);
    assert_int_equal(posix_memalign((void **)&ah, 4096, n * sizeof *ah), 0);
    memcpy(ar, rays, n * sizeof *ar);
    sgrt_hit *ref = calloc(n, sizeof *ref), *hits = calloc(n, sizeof *hits);
    sgrt_counters *cnt = calloc(n, sizeof *cnt);
    for (sgrt_accel_type type = 0; type < SGRT_ACCEL_COUNT; ++type) {
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, type, NULL, &a));
        for (int occluded = 0; occluded < 2; ++occluded) {
            SGRT_ASSERT_OK(sgrt_trace(ctx, a, rays, n, occluded, ref));
            sgrt_tracer_options to = {occluded, 0};
            sgrt_tracer *t = NULL;
            SGRT_ASSERT_OK(sgrt_tracer_create(ctx, a, &to, &t));
            double ks = -1.0;
            for (int k = 0; k < 2; ++k) { /* twice: the uploads are reused */
                SGRT_ASSERT_OK(sgrt_tracer_trace(t, ar, n, ah, NULL, &ks));
                assert_memory_equal(ah, ref, n * sizeof *ref);
                SGRT_ASSERT_OK(sgrt_tracer_trace(t, rays, n, hits, NULL, NULL));
                assert_memory_equal(hits, ref, n * sizeof *ref);
            }
            assert_true(ks > 0.0);
            assert_int_equal(sgrt_tracer_trace(t, rays, n, hits, cnt, NULL), SGRT_ERR_INVALID_ARGUMENT);
            SGRT_ASSERT_OK(sgrt_tracer_trace(t, rays, 0, NULL, NULL, NULL));
            sgrt_tracer_destroy(t);
        }
        sgrt_tracer_options to = {0, 1};
        sgrt_tracer *t = NULL;
        SGRT_ASSERT_OK(sgrt_tracer_create(ctx, a, &to, &t));
        memset(cnt, 0, n * sizeof *cnt);
        SGRT_ASSERT_OK(sgrt_tracer_trace(t, ar, n, ah, cnt, NULL));
        SGRT_ASSERT_OK(sgrt_trace(ctx, a, rays, n, 0, ref));
        uint64_t pit = 0;
        for (uint32_t i = 0; i < n; ++i) {
            assert_int_equal(ah[i].prim, ref[i].prim);
            pit += cnt[i].pit;
        }
        assert_true(pit > 0);
        sgrt_tracer_destroy(t);
        sgrt_accel_destroy(a);
    }
    sgrt_tracer_destroy(NULL);
    assert_int_equal(sgrt_tracer_create(ctx, NULL, NULL, &(sgrt_tracer *){NULL}), SGRT_ERR_INVALID_ARGUMENT);
    free(cnt);
    free(hits);
    free(ref);
    free(ah);
    free(ar);
    free(rays);
    sgrt_scene_destroy(s);
}

static void test_error_rows(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    if (!ctx)
        skip();
    sgrt_scene *s = NULL;
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    SGRT_ASSERT_OK(sgrt_scene_set_size(s, 16, 16));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BVH, NULL, &a));
    sgrt_render_options ro = {.mode = SGRT_MODE_PATHTRACE, .spp = 4, .bounces = 2, .seed = 3};
    sgrt_image *ref = NULL, *img = NULL;
    SGRT_ASSERT_OK(sgrt_render(ctx, s, a, &ro, &ref));
    sgrt_error_row rows[3];
    uint32_t done = 99;
    ro.seed = 4;
    ro.reference = ref;
    ro.error_rows = rows;
    ro.error_rows_cap = 3; /* one pass more than there is room for */
    ro.error_rows_done = &done;
    SGRT_ASSERT_OK(sgrt_render(ctx, s, a, &ro, &img));
    assert_int_equal(done, 3);
    for (uint32_t i = 0; i < done; ++i) {
        assert_int_equal(rows[i].pass, i + 1);
        assert_int_equal(rows[i].spp, i + 1);
        assert_true(rows[i].rmse > 0.0 && rows[i].elapsed_s > 0.0 && rows[i].kernel_s > 0.0);
    }
    sgrt_image_destroy(img);
    sgrt_image_destroy(ref);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scene_from_arrays), cmocka_unit_test(test_rays_pack), cmocka_unit_test(test_devices),
        cmocka_unit_test(test_tracer), cmocka_unit_test(test_error_rows),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_context_destroy(sgrt_test_context());
    return rc;
}
