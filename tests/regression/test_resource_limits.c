/* test_resource_limits.c — resource limits (docs/design.md §7), for
 * what the runtime has:
 *   - a structure buffer (nodes, indices, planes) over the device's maximum
 *     allocation is refused before any allocation, naming the buffer, the
 *     limit and by how much (a faked small CL_DEVICE_MAX_MEM_ALLOC_SIZE, as
 *     tests/kernel/test_runtime.c does for the triangles);
 *   - a ray batch over the limit is refused the same way, and so are the
 *     per-launch output buffers (hits, counters, the raycast image, the
 *     path tracing accumulation buffer);
 *   - an OpenCL error from a launch or a read names the step;
 *   - build parameters beyond what the node fields or the stack can hold
 *     are refused before the build, naming the parameter;
 *   - a failed write (file size limit hit midway) leaves neither a
 *     truncated file nor a temporary one, and keeps the old file
 *     (.rays, .hits and EXR). */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include "accel/accel.h"
#include "cl/device_scene.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"
#include "support.h"
#include "util/rayfile.h"

/** The one-triangle scene, brute force, uploaded with `features`, and
 *  100 random rays (seed) with room for their hits. */
typedef struct fixture {
    sgrt_scene *s;
    sgrt_accel *a;
    sgrt_device_scene *ds;
    sgrt_ray *rays;
    sgrt_hit *hits;
} fixture;

static fixture one_triangle_brute(sgrt_context *ctx, uint32_t features, uint64_t seed)
{
    fixture f = {0};
    SGRT_ASSERT_OK(sgrt_scene_builtin("one-triangle", &f.s));
    SGRT_ASSERT_OK(sgrt_accel_build(f.s, SGRT_ACCEL_BRUTE, NULL, &f.a));
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, f.s, f.a, features, &f.ds));
    f.rays = sgrt_test_random_rays(f.s, 100, seed);
    f.hits = calloc(100, sizeof *f.hits);
    assert_non_null(f.hits);
    return f;
}

static void fixture_free(fixture *f)
{
    free(f->rays);
    free(f->hits);
    sgrt_device_scene_destroy(f->ds);
    sgrt_accel_destroy(f->a);
    sgrt_scene_destroy(f->s);
}

static void test_structure_buffer_over_limit(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:500", &s));
    size_t tri_bytes = (size_t)s->num_triangles * sizeof(sgrt_triangle);
    int tested = 0;
    for (sgrt_accel_type type = 1; type < SGRT_ACCEL_COUNT; ++type) {
        if (!sgrt_accel_type_available(type))
            continue;
        sgrt_accel *a = NULL;
        /* Leaves of one primitive (SG: 16 slabs, 4 levels) make the
         * structure bigger than the triangles. */
        sgrt_accel_params p = {0};
        p.leaf_size = 1;
        if (type == SGRT_ACCEL_SG || type == SGRT_ACCEL_SG_SAH)
            p.resolution = 16, p.max_depth = 4;
        SGRT_ASSERT_OK(sgrt_accel_build(s, type, &p, &a));
        for (uint32_t b = 0; b < a->num_buffers; ++b) {
            size_t need = a->buffers[b].bytes;
            /* Only a buffer larger than every one uploaded before it can be
             * the first to fail under a limit of need - 1. */
            int first = need > tri_bytes;
            for (uint32_t k = 0; k < b; ++k)
                first = first && need > a->buffers[k].bytes;
            if (!first)
                continue;
            sgrt_device_scene *ds = NULL;
            cl_ulong saved = ctx->max_alloc;
            ctx->max_alloc = need - 1;
            sgrt_status st = sgrt_device_scene_create(ctx, s, a, 0, &ds);
            ctx->max_alloc = saved;
            assert_int_equal(st, SGRT_ERR_LIMIT);
            assert_null(ds);
            char expect[160];
            snprintf(expect, sizeof expect, "buffer '%s' needs %zu bytes", a->buffers[b].name, need);
            assert_non_null(strstr(sgrt_last_error(), expect));
            assert_non_null(strstr(sgrt_last_error(), "(by 1 bytes)"));
            print_message("%s: %s\n", sgrt_accel_type_name(type), sgrt_last_error());
            tested++;
        }
        sgrt_accel_destroy(a);
    }
    sgrt_scene_destroy(s);
    if (!tested)
        print_message("no structure buffer larger than the triangles here: nothing to refuse\n");
}

static void test_ray_batch_over_limit(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    fixture f = one_triangle_brute(ctx, 0, 1);
    cl_ulong saved = ctx->max_alloc;
    ctx->max_alloc = 1000;
    sgrt_status st = sgrt_trace_device(f.ds, f.rays, 100, 0, f.hits, NULL, NULL);
    ctx->max_alloc = saved;
    assert_int_equal(st, SGRT_ERR_LIMIT);
    assert_non_null(strstr(sgrt_last_error(), "tracing 100 rays"));
    assert_non_null(strstr(sgrt_last_error(), "buffer 'rays' needs 3200 bytes"));
    assert_non_null(strstr(sgrt_last_error(), "maximum allocation of 1000 bytes"));
    /* And the same batch goes through with the real limit. */
    SGRT_ASSERT_OK(sgrt_trace_device(f.ds, f.rays, 100, 0, f.hits, NULL, NULL));
    fixture_free(&f);
}

/* The per-launch output buffers: hits and traversal counters are checked
 * with the rays, before the first of them is allocated; the message names
 * every buffer over the limit with its bytes and by how much. */
static void test_hits_and_counters_over_limit(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    fixture f = one_triangle_brute(ctx, SGRT_FEATURE_STATS, 2);
    sgrt_counters *counters = calloc(100, sizeof *counters);
    cl_ulong saved = ctx->max_alloc;
    /* 100 rays: rays 3200 bytes, hits 1600, counters 3200. */
    ctx->max_alloc = 1000;
    sgrt_status st = sgrt_trace_device(f.ds, f.rays, 100, 0, f.hits, counters, NULL);
    assert_int_equal(st, SGRT_ERR_LIMIT);
    print_message("%s\n", sgrt_last_error());
    assert_non_null(strstr(sgrt_last_error(), "buffer 'hits' needs 1600 bytes (by 600 bytes)"));
    assert_non_null(strstr(sgrt_last_error(), "buffer 'counters' needs 3200 bytes (by 2200 bytes)"));
    /* Under a limit of 2000 the hits fit: only rays and counters are named. */
    ctx->max_alloc = 2000;
    st = sgrt_trace_device(f.ds, f.rays, 100, 0, f.hits, counters, NULL);
    assert_int_equal(st, SGRT_ERR_LIMIT);
    assert_null(strstr(sgrt_last_error(), "'hits'"));
    assert_non_null(strstr(sgrt_last_error(), "buffer 'rays' needs 3200 bytes"));
    assert_non_null(strstr(sgrt_last_error(), "buffer 'counters' needs 3200 bytes (by 1200 bytes)"));
    ctx->max_alloc = saved;
    SGRT_ASSERT_OK(sgrt_trace_device(f.ds, f.rays, 100, 0, f.hits, counters, NULL));
    free(counters);
    fixture_free(&f);
}

/* The image of raycast mode and the accumulation buffer of path tracing:
 * refused before the scene is uploaded, naming the buffer and by how much. */
static void test_image_buffers_over_limit(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = NULL;
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("one-triangle", &s));
    s->width = 64;
    s->height = 32;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
    const size_t need = 64u * 32u * 4u * sizeof(float);
    static const struct {
        sgrt_render_mode mode;
        const char *buffer;
    } cases[] = {{SGRT_MODE_RAYCAST, "image"}, {SGRT_MODE_PATHTRACE, "accumulation"}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        sgrt_render_options opt = {0};
        opt.mode = cases[c].mode;
        opt.spp = 1;
        opt.bounces = 1;
        sgrt_image *img = NULL;
        cl_ulong saved = ctx->max_alloc;
        ctx->max_alloc = need - 10;
        sgrt_status st = sgrt_render(ctx, s, a, &opt, &img);
        ctx->max_alloc = saved;
        assert_int_equal(st, SGRT_ERR_LIMIT);
        assert_null(img);
        print_message("%s\n", sgrt_last_error());
        char expect[160];
        snprintf(expect, sizeof expect, "buffer '%s' needs %zu bytes", cases[c].buffer, need);
        assert_non_null(strstr(sgrt_last_error(), expect));
        assert_non_null(strstr(sgrt_last_error(), "(by 10 bytes)"));
        assert_non_null(strstr(sgrt_last_error(), ctx->device_name));
        /* and the same render goes through under the real limit */
        SGRT_ASSERT_OK(sgrt_render(ctx, s, a, &opt, &img));
        assert_non_null(img);
        sgrt_image_destroy(img);
    }
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* An OpenCL error from a launch or a read names the step in user terms.
 * Without a mock of the OpenCL API the runtime cannot be made to fail a
 * read or run out of resources on demand; what PoCL does refuse for real
 * is a work-group larger than CL_DEVICE_MAX_WORK_GROUP_SIZE (launch), and
 * a read past the end of a buffer (the SGRT_CL_TRY_STEP path every read
 * of the host goes through). */
static int starts_with(const char *s, const char *prefix) { return strncmp(s, prefix, strlen(prefix)) == 0; }

static sgrt_status read_past_end(sgrt_context *ctx, cl_mem mem, void *dst)
{
    sgrt_status st = SGRT_OK;
    SGRT_CL_TRY_STEP(clEnqueueReadBuffer(ctx->queue, mem, CL_TRUE, 16, 4096, dst, 0, NULL, NULL), st, done,
                     "reading %d hits back", 256);
done:
    return st;
}

static void test_cl_errors_name_the_step(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    fixture f = one_triangle_brute(ctx, 0, 3);
    cl_int err = CL_SUCCESS;
    cl_kernel k = clCreateKernel(f.ds->program, "sgrt_trace", &err);
    assert_int_equal(err, CL_SUCCESS);
    cl_mem mem = clCreateBuffer(ctx->context, CL_MEM_READ_WRITE, 4096, NULL, &err);
    assert_int_equal(err, CL_SUCCESS);
    /* A launch over a work-group twice the device's maximum. */
    size_t local = 2 * ctx->max_work_group, global = 2 * local;
    sgrt_status st = sgrt_run_kernel(ctx, k, 1, NULL, &global, &local, NULL);
    assert_int_equal(st, SGRT_ERR_OPENCL);
    print_message("%s\n", sgrt_last_error());
    char expect[160];
    snprintf(expect, sizeof expect, "kernel sgrt_trace over %zu work-items, work-groups of %zu: ", global, local);
    assert_non_null(strstr(sgrt_last_error(), expect));
    assert_non_null(strstr(sgrt_last_error(), "clEnqueueNDRangeKernel"));
    assert_non_null(strstr(sgrt_last_error(), "CL_INVALID_WORK_GROUP_SIZE"));
    /* The launches of tracing and of the renders, on a queue of another
     * context (CL_INVALID_CONTEXT): the message starts with the step. */
    cl_context other = clCreateContext(NULL, 1, &ctx->device, NULL, NULL, &err);
    assert_int_equal(err, CL_SUCCESS);
    cl_command_queue foreign = clCreateCommandQueue(other, ctx->device, CL_QUEUE_PROFILING_ENABLE, &err);
    assert_int_equal(err, CL_SUCCESS);
    cl_command_queue own = ctx->queue;
    ctx->queue = foreign;
    st = sgrt_trace_device(f.ds, f.rays, 100, 0, f.hits, NULL, NULL);
    ctx->queue = own;
    assert_int_equal(st, SGRT_ERR_OPENCL);
    print_message("%s\n", sgrt_last_error());
    assert_true(starts_with(sgrt_last_error(), "trace kernel launch (brute, 100 rays): kernel sgrt_trace over 128 "
                                               "work-items, work-groups of 64: clEnqueueNDRangeKernel"));
    f.s->width = 16;
    f.s->height = 8;
    sgrt_render_options opt = {0};
    sgrt_image *img = NULL;
    ctx->queue = foreign;
    st = sgrt_render(ctx, f.s, f.a, &opt, &img);
    ctx->queue = own;
    assert_int_equal(st, SGRT_ERR_OPENCL);
    assert_null(img);
    print_message("%s\n", sgrt_last_error());
    assert_true(starts_with(sgrt_last_error(), "raycast kernel launch (brute, rows 0 to 7 of 16x8): kernel sgrt_raycast "
                                               "over 16 x 8 work-items, work-groups of 8 x 8: "));
    clReleaseCommandQueue(foreign);
    clReleaseContext(other);
    /* A read the runtime refuses. */
    static unsigned char dst[4096];
    st = read_past_end(ctx, mem, dst);
    assert_int_equal(st, SGRT_ERR_OPENCL);
    print_message("%s\n", sgrt_last_error());
    assert_true(starts_with(sgrt_last_error(), "reading 256 hits back: clEnqueueReadBuffer"));
    assert_non_null(strstr(sgrt_last_error(), "CL_INVALID_VALUE"));
    clReleaseMemObject(mem);
    clReleaseKernel(k);
    fixture_free(&f);
}

/* Parameters no node field or stack could hold: refused with the name of
 * the parameter, before anything is built. */
static void test_parameters_over_field_limits(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:50", &s));
    for (sgrt_accel_type type = 1; type < SGRT_ACCEL_COUNT; ++type) {
        if (!sgrt_accel_type_available(type))
            continue;
        sgrt_accel_params p = {0};
        sgrt_accel *a = NULL;
        p.max_depth = 100000;
        sgrt_status st = sgrt_accel_build(s, type, &p, &a);
        assert_null(a);
        assert_true(st == SGRT_ERR_INVALID_ARGUMENT || st == SGRT_ERR_LIMIT);
        assert_non_null(strstr(sgrt_last_error(), "depth"));
        if (type == SGRT_ACCEL_SG || type == SGRT_ACCEL_SG_SAH) {
            /* the resolution field has 5 bits: r <= SGRT_SG_MAX_RES */
            sgrt_accel_params q = {0};
            q.resolution = SGRT_SG_MAX_RES + 1;
            st = sgrt_accel_build(s, type, &q, &a);
            assert_null(a);
            assert_true(st == SGRT_ERR_INVALID_ARGUMENT || st == SGRT_ERR_LIMIT);
            assert_non_null(strstr(sgrt_last_error(), "resolution"));
        }
    }
    sgrt_scene_destroy(s);
}

/* ---- atomic writes ------------------------------------------------------- */

static int count_entries(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL)
        if (strncmp(e->d_name, prefix, strlen(prefix)) == 0)
            n++;
    if (d)
        closedir(d);
    return n;
}

static long file_size(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 ? (long)sb.st_size : -1;
}

/* Run write() under a file size limit of `limit` bytes (SIGXFSZ ignored, so
 * the write fails with EFBIG). */
static sgrt_status with_fsize_limit(rlim_t limit, sgrt_status (*write)(const char *), const char *path)
{
    struct rlimit old, rl;
    getrlimit(RLIMIT_FSIZE, &old);
    rl = old;
    rl.rlim_cur = limit;
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &rl), 0);
    sgrt_status st = write(path);
    setrlimit(RLIMIT_FSIZE, &old);
    signal(SIGXFSZ, prev);
    return st;
}

static sgrt_ray big_rays[4096];
static sgrt_status write_rays(const char *path) { return sgrt_rays_write(path, big_rays, 4096); }

static sgrt_image *big_image;
static sgrt_status write_exr(const char *path) { return sgrt_image_write_exr(big_image, path, 0); }

static void test_failed_write_leaves_old_file(void **state)
{
    (void)state;
    char dir[600], rays[700], exr[700];
    snprintf(dir, sizeof dir, "%s/atomic", sgrt_test_tmpdir());
    mkdir(dir, 0700);
    snprintf(rays, sizeof rays, "%s/out.rays", dir);
    snprintf(exr, sizeof exr, "%s/out.exr", dir);
    /* The old files: one ray, a 4 x 4 image. */
    SGRT_ASSERT_OK(sgrt_rays_write(rays, big_rays, 1));
    long old_rays = file_size(rays);
    assert_int_equal(old_rays, 16 + 32);
    sgrt_image *small = NULL;
    SGRT_ASSERT_OK(sgrt_image_create(4, 4, &small));
    SGRT_ASSERT_OK(sgrt_image_write_exr(small, exr, 0));
    long old_exr = file_size(exr);
    assert_true(old_exr > 0);
    /* 4096 rays (131 kB) and a 256 x 256 float image under a 64 kB limit. */
    sgrt_status st = with_fsize_limit(65536, write_rays, rays);
    assert_int_equal(st, SGRT_ERR_IO);
    assert_int_equal(file_size(rays), old_rays);
    SGRT_ASSERT_OK(sgrt_image_create(256, 256, &big_image));
    uint64_t seed = 5;
    for (size_t i = 0; i < 256u * 256u * 4u; ++i)
        big_image->rgba[i] = sgrt_test_rand(&seed); /* incompressible */
    st = with_fsize_limit(65536, write_exr, exr);
    assert_int_not_equal(st, SGRT_OK);
    print_message("EXR over the file size limit: %s\n", sgrt_last_error());
    assert_int_equal(file_size(exr), old_exr);
    /* no temporary left behind */
    assert_int_equal(count_entries(dir, "out.rays."), 0);
    assert_int_equal(count_entries(dir, "out.exr."), 0);
    assert_int_equal(count_entries(dir, "."), 2); /* only . and .. besides the two files */
    sgrt_image *back = NULL;
    SGRT_ASSERT_OK(sgrt_image_read_exr(exr, &back));
    assert_int_equal(back->width, 4);
    sgrt_image_destroy(back);
    sgrt_image_destroy(big_image);
    sgrt_image_destroy(small);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_structure_buffer_over_limit),
        cmocka_unit_test(test_ray_batch_over_limit),
        cmocka_unit_test(test_hits_and_counters_over_limit),
        cmocka_unit_test(test_image_buffers_over_limit),
        cmocka_unit_test(test_cl_errors_name_the_step),
        cmocka_unit_test(test_parameters_over_field_limits),
        cmocka_unit_test(test_failed_write_leaves_old_file),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
