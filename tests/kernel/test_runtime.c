/* test_runtime.c — the OpenCL runtime: device choice, build options from
 * scene features, the two program caches, build failures with their log,
 * CL error names, and refusal of buffers over the device's limit. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "accel/accel.h"
#include "cl/device_scene.h"
#include "support.h"

static sgrt_context *open_with_cache(const char *dir)
{
    sgrt_context_options o = {0};
    sgrt_context *ctx = NULL;
    o.device = getenv("SGRT_TEST_DEVICE");
    o.cache_dir = dir;
    if (sgrt_context_create(&o, &ctx) != SGRT_OK)
        return NULL;
    return ctx;
}

static void test_device_choice(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    sgrt_context_options o = {0};
    sgrt_context *ctx = NULL;
    o.device = "0";
    SGRT_ASSERT_OK(sgrt_context_create(&o, &ctx));
    sgrt_context_destroy(ctx);
    o.device = "99";
    assert_int_equal(sgrt_context_create(&o, &ctx), SGRT_ERR_NO_DEVICE);
    assert_null(ctx);
    assert_non_null(strstr(sgrt_last_error(), "--device 99"));
    o.device = "no-such-device-xyz";
    assert_int_equal(sgrt_context_create(&o, &ctx), SGRT_ERR_NO_DEVICE);
    assert_non_null(strstr(sgrt_last_error(), "no-such-device-xyz"));
    /* A case-insensitive substring of the default device's name selects it. */
    const char *name = sgrt_test_context()->device_name;
    char sub[8];
    snprintf(sub, sizeof sub, "%.6s", name);
    for (char *p = sub; *p; ++p)
        *p = (char)(*p >= 'a' && *p <= 'z' ? *p - 32 : (*p >= 'A' && *p <= 'Z' ? *p + 32 : *p));
    o.device = sub;
    SGRT_ASSERT_OK(sgrt_context_create(&o, &ctx));
    sgrt_context_destroy(ctx);
}

static void test_cl_error_names(void **state)
{
    (void)state;
    assert_string_equal(sgrt_cl_error_name(CL_OUT_OF_RESOURCES), "CL_OUT_OF_RESOURCES");
    assert_string_equal(sgrt_cl_error_name(CL_INVALID_KERNEL_ARGS), "CL_INVALID_KERNEL_ARGS");
    assert_string_equal(sgrt_cl_error_name(-12345), "CL_UNKNOWN_ERROR(-12345)");
    assert_int_equal(sgrt_cl_fail(CL_OUT_OF_RESOURCES, "clEnqueueNDRangeKernel", "x.c", 7), SGRT_ERR_OPENCL);
    assert_non_null(strstr(sgrt_last_error(), "clEnqueueNDRangeKernel failed with CL_OUT_OF_RESOURCES (-5) at x.c:7"));
    for (int s = 0; s < SGRT_STATUS_COUNT; ++s)
        assert_true(strncmp(sgrt_status_name((sgrt_status)s), "SGRT_", 5) == 0);
}

/* Features follow the scene: no material buffer for one material, emitters
 * and materials for the Cornell box, lights where there are lights. */
static void test_features_and_buffers(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    struct {
        const char *scene;
        uint32_t features;
        const char *buffers;
    } cases[] = {
        {"one-triangle", SGRT_FEATURE_POINT_LIGHTS, "triangles,lights,"},
        {"cornell", SGRT_FEATURE_POINT_LIGHTS | SGRT_FEATURE_MATERIALS | SGRT_FEATURE_EMITTERS,
         "triangles,materials,tri_material,lights,"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        sgrt_scene *s = NULL;
        sgrt_accel *a = NULL;
        sgrt_device_scene *ds = NULL;
        SGRT_ASSERT_OK(sgrt_scene_builtin(cases[i].scene, &s));
        uint32_t f = sgrt_scene_shading_features(s);
        assert_int_equal(f, cases[i].features);
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
        SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, s, a, f, &ds));
        char names[256] = "";
        for (unsigned b = 0; b < ds->num_buffers; ++b) {
            strncat(names, ds->buffers[b].name, sizeof names - strlen(names) - 2);
            strcat(names, ",");
        }
        assert_string_equal(names, cases[i].buffers);
        char expect[64];
        snprintf(expect, sizeof expect, "-DSGRT_FEATURES=0x%xu", f);
        assert_non_null(strstr(ds->options, expect));
        sgrt_device_scene_destroy(ds);
        sgrt_accel_destroy(a);
        sgrt_scene_destroy(s);
    }
}

static void test_program_caches(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    char dir[512];
    snprintf(dir, sizeof dir, "%s/cache", sgrt_test_tmpdir());
    const char *opts = "-cl-std=CL1.2 -DSGRT_FEATURES=0x10u -DSGRT_ACCEL=0u -DSGRT_STACK_SIZE=1";
    cl_program p1, p2;
    sgrt_context *a = open_with_cache(dir);
    assert_non_null(a);
    SGRT_ASSERT_OK(sgrt_program_get(a, opts, &p1));
    assert_int_equal(a->last_build_cached, 0); /* compiled */
    SGRT_ASSERT_OK(sgrt_program_get(a, opts, &p2));
    assert_int_equal(a->last_build_cached, 2); /* in-process */
    assert_ptr_equal(p1, p2);
    sgrt_context_destroy(a);
    sgrt_context *b = open_with_cache(dir);
    SGRT_ASSERT_OK(sgrt_program_get(b, opts, &p1));
    assert_int_equal(b->last_build_cached, 1); /* from the disk cache */
    /* Other options are another key. */
    SGRT_ASSERT_OK(sgrt_program_get(b, "-cl-std=CL1.2 -DSGRT_FEATURES=0x11u -DSGRT_ACCEL=0u -DSGRT_STACK_SIZE=1", &p2));
    assert_int_equal(b->last_build_cached, 0);
    sgrt_context_destroy(b);
    /* A damaged cache file is ignored and rebuilt. */
    char cmd[700];
    snprintf(cmd, sizeof cmd, "for f in '%s'/*.bin; do printf garbage > \"$f\"; done", dir);
    assert_int_equal(system(cmd), 0);
    sgrt_context *c = open_with_cache(dir);
    SGRT_ASSERT_OK(sgrt_program_get(c, opts, &p1));
    assert_int_equal(c->last_build_cached, 0);
    sgrt_context_destroy(c);
}

/* Kernel sources compile without a warning (features.h silences the one
 * note of clang on x86-64 without AVX-512 that is not about the source).
 * A define no other build uses makes the device compile the source, not
 * load a binary from its own cache (PoCL keys its cache on the options);
 * the compiler's warnings are in the program's build log. */
static void test_kernel_build_has_no_warnings(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    char dir[512], opts[256];
    snprintf(dir, sizeof dir, "%s/nowarn", sgrt_test_tmpdir());
    snprintf(opts, sizeof opts,
             "-cl-std=CL1.2 -DSGRT_FEATURES=0x10u -DSGRT_ACCEL=0u -DSGRT_STACK_SIZE=1 -DSGRT_TEST_NONCE=%lu",
             (unsigned long)time(NULL) ^ ((unsigned long)getpid() << 20));
    sgrt_context *ctx = open_with_cache(dir);
    assert_non_null(ctx);
    cl_program p = NULL;
    SGRT_ASSERT_OK(sgrt_program_get(ctx, opts, &p));
    assert_int_equal(ctx->last_build_cached, 0);
    size_t len = 0;
    assert_int_equal(clGetProgramBuildInfo(p, ctx->device, CL_PROGRAM_BUILD_LOG, 0, NULL, &len), CL_SUCCESS);
    char *log = calloc(len + 1, 1);
    assert_non_null(log);
    assert_int_equal(clGetProgramBuildInfo(p, ctx->device, CL_PROGRAM_BUILD_LOG, len, log, NULL), CL_SUCCESS);
    const char *w = strstr(log, "warning:");
    if (w)
        fprintf(stderr, "kernel build log (%zu bytes) has warnings, the first:\n%.600s\n", len, w);
    assert_null(w);
    free(log);
    sgrt_context_destroy(ctx);
}

static void test_build_failure_reports_log(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    cl_program p = NULL;
    sgrt_status st = sgrt_program_get(ctx, "-cl-std=CL1.2 -DSGRT_FEATURES=0u -DSGRT_ACCEL=99u", &p);
    assert_int_equal(st, SGRT_ERR_KERNEL_BUILD);
    const char *msg = sgrt_last_error();
    assert_non_null(strstr(msg, "CL_BUILD_PROGRAM_FAILURE"));
    assert_non_null(strstr(msg, "-DSGRT_ACCEL=99u"));
    assert_non_null(strstr(msg, "unknown SGRT_ACCEL"));
}

static void test_buffer_over_device_limit(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = NULL;
    sgrt_accel *a = NULL;
    sgrt_device_scene *ds = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:100", &s));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
    cl_ulong saved = ctx->max_alloc;
    ctx->max_alloc = 1000; /* pretend a tiny device */
    sgrt_status st = sgrt_device_scene_create(ctx, s, a, 0, &ds);
    ctx->max_alloc = saved;
    assert_int_equal(st, SGRT_ERR_LIMIT);
    assert_null(ds);
    assert_non_null(strstr(sgrt_last_error(), "buffer 'triangles' needs 4800 bytes"));
    assert_non_null(strstr(sgrt_last_error(), "by 3800 bytes"));
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

int main(void)
{
    /* PoCL's own cache off for this process: every build here is small,
     * and the nonce builds of test_kernel_build_has_no_warnings are not
     * worth keeping in it */
    setenv("POCL_KERNEL_CACHE", "0", 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_device_choice),        cmocka_unit_test(test_cl_error_names),
        cmocka_unit_test(test_features_and_buffers), cmocka_unit_test(test_program_caches),
        cmocka_unit_test(test_build_failure_reports_log), cmocka_unit_test(test_buffer_over_device_limit),
        cmocka_unit_test(test_kernel_build_has_no_warnings),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
