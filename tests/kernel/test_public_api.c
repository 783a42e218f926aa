/* test_public_api.c — the C API behind the Python package (python/, docs/python.md):
 * scenes from arrays, the mesh copied out, camera overrides, the default
 * structure, devices by index, the tracer (in place and copied arrays,
 * counters, any hit) against sgrt_trace, sgrt_rays_pack, and error rows;
 * the pieces a driver splits a render into (sgrt_pathtracer_* passes merged
 * in pass order and sgrt_render_tiles, each against sgrt_render's image);
 * and the benchmark harness of include/sgrt/bench.h that `sgrt bench` and
 * `sgrt info` use (ray sets, targets, records, ray files, LSG figures). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sgrt/bench.h"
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
    sgrt_test_need_device(sgrt_test_context());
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
    /* The tracer is the same for every structure (host/cl/trace.c): the
     * default tier runs it with the brute force and the default structure
     * (whose kernels every other structure's tests share), the full tier
     * with every structure (SGRT_TEST_TIER=full). */
    int full = sgrt_test_full_tier();
    for (sgrt_accel_type type = 0; type < SGRT_ACCEL_COUNT; ++type) {
        if (!full && type != SGRT_ACCEL_BRUTE && type != sgrt_accel_type_default())
            continue;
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

/* The path tracing session: passes run separately (cleared between, as the
 * ranks of `sgrt render` under mpirun run them) and added on the host in
 * pass order give sgrt_render's image bit for bit; one launch of every
 * sample, or the passes added in another order, differ from it only in the
 * float rounding of the sums. */
static void test_pathtracer_passes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = NULL;
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    SGRT_ASSERT_OK(sgrt_scene_set_size(s, 24, 16));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BVH, NULL, &a));
    sgrt_render_options ro = {.mode = SGRT_MODE_PATHTRACE, .spp = 7, .pass_spp = 2, .bounces = 3, .seed = 11};
    sgrt_image *want = NULL, *got = NULL, *reversed = NULL;
    SGRT_ASSERT_OK(sgrt_render(ctx, s, a, &ro, &want));
    size_t floats = 24u * 16u * 4u;
    float *acc = calloc(floats, sizeof *acc), *rev = calloc(floats, sizeof *rev);
    float *pass[4];
    sgrt_pathtracer *pt = NULL;
    SGRT_ASSERT_OK(sgrt_pathtracer_create(ctx, s, a, &ro, &pt));
    for (uint32_t k = 0; k < 4; ++k) {
        uint32_t first = 2 * k, count = k < 3 ? 2 : 1;
        pass[k] = malloc(floats * sizeof(float));
        double seconds = -1.0;
        SGRT_ASSERT_OK(sgrt_pathtracer_clear(pt));
        SGRT_ASSERT_OK(sgrt_pathtracer_add(pt, first, count, &seconds));
        assert_true(seconds >= 0.0);
        SGRT_ASSERT_OK(sgrt_pathtracer_read(pt, pass[k]));
        for (size_t i = 0; i < floats; ++i)
            acc[i] += pass[k][i];
    }
    for (int k = 3; k >= 0; --k)
        for (size_t i = 0; i < floats; ++i)
            rev[i] += pass[k][i];
    SGRT_ASSERT_OK(sgrt_image_create(24, 16, &got));
    SGRT_ASSERT_OK(sgrt_image_create(24, 16, &reversed));
    uint64_t dropped = 99;
    sgrt_accumulation_resolve(acc, 7, got, &dropped);
    assert_int_equal(dropped, 0);
    sgrt_accumulation_resolve(rev, 7, reversed, NULL);
    assert_memory_equal(got->rgba, want->rgba, floats * sizeof(float));
    /* Another order: equal within the bound of docs/mpi.md (all terms are
     * non-negative: |difference| <= 2 (K - 1) 2^-24 of the pixel, K = 4). */
    for (size_t i = 0; i < floats; ++i)
        assert_true(fabsf(reversed->rgba[i] - want->rgba[i]) <= 6.0f * 0x1p-24f * want->rgba[i] + 1e-30f);
    /* The session's buffer accumulates without a clear: all 7 samples in one
     * launch are the same samples, summed in one run per work-item. */
    SGRT_ASSERT_OK(sgrt_pathtracer_clear(pt));
    SGRT_ASSERT_OK(sgrt_pathtracer_add(pt, 0, 0, NULL));
    SGRT_ASSERT_OK(sgrt_pathtracer_add(pt, 0, 7, NULL));
    SGRT_ASSERT_OK(sgrt_pathtracer_read(pt, acc));
    sgrt_accumulation_resolve(acc, 7, got, NULL);
    double mean = 0.0;
    for (size_t i = 0; i < floats; ++i) {
        assert_true(fabsf(got->rgba[i] - want->rgba[i]) <= 1e-5f * (want->rgba[i] + 1.0f));
        mean += want->rgba[i];
    }
    assert_true(mean > 0.0);
    /* The 32-bit sample index is refused past its end; NULLs are refused. */
    assert_int_equal(sgrt_pathtracer_add(pt, UINT32_MAX, 2, NULL), SGRT_ERR_INVALID_ARGUMENT);
    assert_int_equal(sgrt_pathtracer_read(pt, NULL), SGRT_ERR_INVALID_ARGUMENT);
    assert_int_equal(sgrt_pathtracer_create(ctx, s, a, &ro, NULL), SGRT_ERR_INVALID_ARGUMENT);
    sgrt_pathtracer_destroy(pt);
    sgrt_pathtracer_destroy(NULL);
    for (int k = 0; k < 4; ++k)
        free(pass[k]);
    free(acc);
    free(rev);
    sgrt_image_destroy(got);
    sgrt_image_destroy(reversed);
    sgrt_image_destroy(want);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* Raycast tiles: two calls whose tiles cover the image (not multiples of
 * the 8x8 work-group, some at the image edge) make sgrt_render's image;
 * pixels outside a call's tiles are 0; tiles outside the image and path
 * tracing are refused. */
static void test_render_tiles(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = NULL;
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    SGRT_ASSERT_OK(sgrt_scene_set_size(s, 37, 21));
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BVH, NULL, &a));
    sgrt_render_options ro = {.mode = SGRT_MODE_RAYCAST};
    sgrt_image *want = NULL, *part[2] = {NULL, NULL};
    SGRT_ASSERT_OK(sgrt_render(ctx, s, a, &ro, &want));
    const sgrt_tile t0[] = {{0, 0, 20, 10}, {20, 10, 17, 11}};
    const sgrt_tile t1[] = {{20, 0, 17, 10}, {0, 10, 20, 11}};
    SGRT_ASSERT_OK(sgrt_render_tiles(ctx, s, a, &ro, t0, 2, &part[0]));
    SGRT_ASSERT_OK(sgrt_render_tiles(ctx, s, a, &ro, t1, 2, &part[1]));
    size_t nonzero = 0;
    for (uint32_t y = 0; y < 21; ++y)
        for (uint32_t x = 0; x < 37; ++x) {
            int first = (x < 20) == (y < 10);
            size_t i = ((size_t)y * 37 + x) * 4;
            for (int c = 0; c < 4; ++c) {
                assert_true(part[first ? 0 : 1]->rgba[i + c] == want->rgba[i + c]);
                assert_true(part[first ? 1 : 0]->rgba[i + c] == 0.0f);
                nonzero += want->rgba[i + c] != 0.0f;
            }
        }
    assert_true(nonzero > 37 * 21);
    sgrt_image *img = NULL;
    const sgrt_tile outside = {30, 0, 8, 8};
    assert_int_equal(sgrt_render_tiles(ctx, s, a, &ro, &outside, 1, &img), SGRT_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(sgrt_last_error(), "tile 0 (8x8 at 30,0) is outside the 37x21 image"));
    assert_null(img);
    ro.mode = SGRT_MODE_PATHTRACE;
    assert_int_equal(sgrt_render_tiles(ctx, s, a, &ro, t0, 2, &img), SGRT_ERR_UNSUPPORTED);
    ro.mode = SGRT_MODE_RAYCAST;
    SGRT_ASSERT_OK(sgrt_render_tiles(ctx, s, a, &ro, NULL, 0, &img));
    for (size_t i = 0; i < 37u * 21u * 4u; ++i)
        assert_true(img->rgba[i] == 0.0f);
    sgrt_image_destroy(img);
    sgrt_image_destroy(part[0]);
    sgrt_image_destroy(part[1]);
    sgrt_image_destroy(want);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* The harness of `sgrt bench` through its public API, in three parts:
 * builds, ray sets, a target's check, timing and counters and the render
 * program (test_bench_api); a record as a table row and as JSON
 * (test_bench_record); ray and hit files, the file mode and subdivision
 * (test_bench_files). */
static void test_bench_api(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    SGRT_ASSERT_OK(sgrt_scene_set_size(s, 16, 12));
    uint64_t sum = sgrt_bench_scene_checksum(s);
    assert_true(sum == sgrt_bench_scene_checksum(s) && sum != 0);
    double v[4] = {3, 1, 4, 2}, w[3] = {5, 9, 7};
    assert_true(sgrt_bench_median(v, 4) == 2.5 && v[0] == 1 && sgrt_bench_median(w, 3) == 7.0);
    assert_true(isnan(sgrt_bench_median(v, 0)));
    sgrt_accel *bvh = NULL, *lsg = NULL;
    double build_s = -1.0;
    SGRT_ASSERT_OK(sgrt_bench_build(s, SGRT_ACCEL_BVH, NULL, 3, &bvh, &build_s));
    assert_true(bvh && build_s >= 0.0);
    SGRT_ASSERT_OK(sgrt_bench_build(s, SGRT_ACCEL_LSG, NULL, 1, &lsg, &build_s));
    sgrt_lsg_info li;
    SGRT_ASSERT_OK(sgrt_accel_get_lsg_info(lsg, &li));
    assert_true(li.loose_children > 0 && li.loose_max >= li.loose_mean);
    assert_int_equal(sgrt_accel_get_lsg_info(bvh, &li), SGRT_ERR_UNSUPPORTED);
    /* ray sets: primary then diffuse, whatever the order of the list */
    sgrt_bench_rays_options ro = {"diffuse,primary", NULL, 0, 32};
    sgrt_bench_rays *rays = NULL;
    SGRT_ASSERT_OK(sgrt_bench_rays_create(ctx, s, bvh, &ro, &rays));
    assert_int_equal(sgrt_bench_rays_sets(rays), 2);
    assert_string_equal(sgrt_bench_rays_mode(rays, 0), "primary");
    assert_string_equal(sgrt_bench_rays_mode(rays, 1), "diffuse");
    assert_int_equal(sgrt_bench_rays_count(rays, 0), 16 * 12);
    assert_int_equal(sgrt_bench_rays_checked(rays, 0), 0);
    sgrt_bench_target *t = NULL;
    SGRT_ASSERT_OK(sgrt_bench_target_create(ctx, lsg, rays, 0, &t));
    sgrt_bench_program prog;
    sgrt_bench_target_program(t, &prog);
    assert_non_null(strstr(prog.options, "-DSGRT_ACCEL="));
    assert_true(prog.uploaded_bytes > 0 && prog.build_seconds >= 0.0);
    uint32_t bad = 99;
    char why[256];
    for (int packet = 0; packet < 2; ++packet) {
        SGRT_ASSERT_OK(sgrt_bench_target_check(t, packet, &bad, why, sizeof why));
        assert_int_equal(bad, 0);
        assert_int_equal(sgrt_bench_rays_checked(rays, 0), 32);
        sgrt_bench_timing tm = {0, 0, 0, 0};
        SGRT_ASSERT_OK(sgrt_bench_target_time(t, packet, 0, 3, &tm));
        assert_true(tm.runs == 3 && tm.min <= tm.median && tm.median <= tm.max && tm.min > 0.0);
        sgrt_bench_counters c;
        SGRT_ASSERT_OK(sgrt_bench_target_count(t, packet, &c));
        assert_true(c.pit > 0 && c.tin > 0 && c.push == c.pop);
    }
    sgrt_bench_target_destroy(t);
    sgrt_bench_target_destroy(NULL);
    assert_int_equal(sgrt_bench_target_create(ctx, lsg, rays, 2, &t), SGRT_ERR_INVALID_ARGUMENT);
    assert_null(t);
    /* the render program and render timing */
    SGRT_ASSERT_OK(sgrt_bench_render_program(ctx, s, bvh, &prog));
    assert_non_null(strstr(prog.options, "-DSGRT_FEATURES="));
    sgrt_render_options rend = {.mode = SGRT_MODE_RAYCAST, .seed = 1};
    sgrt_bench_timing rt = {0, 0, 0, 0};
    SGRT_ASSERT_OK(sgrt_bench_render_time(ctx, s, bvh, &rend, 0, 2, &rt));
    assert_true(rt.runs == 2 && rt.median > 0.0);
    sgrt_bench_rays_destroy(rays);
    sgrt_bench_rays_destroy(NULL);
    sgrt_accel_destroy(lsg);
    sgrt_accel_destroy(bvh);
    sgrt_scene_destroy(s);
}

/* The whole of a small text file, NUL-terminated. */
static void read_text(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    size_t n = fread(buf, 1, cap - 1, f);
    buf[n] = '\0';
    fclose(f);
}

/* A record as the table (head, a timed row, a row of counters) and as JSON
 * through cJSON, which keeps the old file until the new one is kept. */
static void test_bench_record(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    uint64_t sum = sgrt_bench_scene_checksum(s);
    sgrt_accel *bvh = NULL;
    double build_s = -1.0;
    SGRT_ASSERT_OK(sgrt_bench_build(s, SGRT_ACCEL_BVH, NULL, 1, &bvh, &build_s));
    sgrt_bench_timing rt = {2, 0.004, 0.003, 0.005};
    sgrt_bench_record rec = {.scene = "cornell", .scene_checksum = sum, .triangles = 32, .width = 16, .height = 12,
                             .device = "dev \"x\"", .date = "2000-01-01T00:00:00Z", .builds = 1, .mode = "primary",
                             .kernel = "single", .rays = 192, .verdict = "ok", .checked_rays = 32, .have_timing = 1,
                             .timing = rt, .mrays_per_s = 1.25, .build_s_median = 0.0000004, .build_options = "-D X"};
    sgrt_accel_get_info(bvh, &rec.accel);
    char dir[] = "/tmp/sgrt-bench-api-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[64], table[64];
    snprintf(path, sizeof path, "%s/b.json", dir);
    snprintf(table, sizeof table, "%s/t.txt", dir);
    FILE *f = fopen(table, "w");
    assert_non_null(f);
    sgrt_bench_table_head(f, &rec);
    sgrt_bench_table_row(f, &rec);
    rec.verdict = "WRONG", rec.have_timing = 0, rec.have_counters = 1, rec.counters.exact = 7;
    sgrt_bench_table_row(f, &rec);
    fclose(f);
    sgrt_bench_json *j = NULL;
    SGRT_ASSERT_OK(sgrt_bench_json_open(path, &j));
    SGRT_ASSERT_OK(sgrt_bench_json_write(j, &rec));
    SGRT_ASSERT_OK(sgrt_bench_json_close(j, 0)); /* not kept: no file */
    assert_null(fopen(path, "r"));
    SGRT_ASSERT_OK(sgrt_bench_json_open(path, &j));
    rec.verdict = "ok", rec.have_timing = 1, rec.have_counters = 0;
    SGRT_ASSERT_OK(sgrt_bench_json_write(j, &rec));
    SGRT_ASSERT_OK(sgrt_bench_json_write(j, &rec));
    SGRT_ASSERT_OK(sgrt_bench_json_close(j, 1));
    SGRT_ASSERT_OK(sgrt_bench_json_close(NULL, 1));
    char text[8192], head[4096];
    read_text(path, text, sizeof text);
    read_text(table, head, sizeof head);
    char want[64];
    snprintf(want, sizeof want, "checksum %016llx", (unsigned long long)sum);
    assert_non_null(strstr(head, want));
    assert_non_null(strstr(head, "median_ms"));
    assert_non_null(strstr(head, "     1.250\n"));
    assert_non_null(strstr(head, "WRONG\n           counters: pit 0"));
    assert_non_null(strstr(head, "exact 7\n"));
    assert_true(text[0] == '[' && text[1] == '\n' && !strcmp(text + strlen(text) - 4, "}\n]\n"));
    assert_non_null(strstr(text, "\"scene_checksum\":\"")); /* a string, as the checksum line */
    assert_non_null(strstr(text, "\"device\":\"dev \\\"x\\\"\"")); /* escaped by cJSON */
    assert_non_null(strstr(text, "\"build_s_median\":0.000000,")); /* to the microsecond */
    assert_non_null(strstr(text, "\"mrays_per_s\":1.250000,"));
    assert_non_null(strstr(text, "\"generic\":false"));
    assert_non_null(strstr(text, "},\n  {")); /* one record per line */
    assert_null(strstr(text, "\"pit\""));
    remove(path);
    remove(table);
    rmdir(dir);
    sgrt_accel_destroy(bvh);
    sgrt_scene_destroy(s);
}

/* Ray and hit files through the public readers and writers, the harness's
 * file mode, and subdivision (4 x the triangles). */
static void test_bench_files(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    char dir[] = "/tmp/sgrt-bench-files-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[64];
    snprintf(path, sizeof path, "%s/r.rays", dir);
    sgrt_ray r2[2] = {{0, 0, -1, 0, 0, 0, 1, 10}, {0.2f, 0.2f, -1, 0, 0, 0, 1, 10}};
    SGRT_ASSERT_OK(sgrt_rays_write(path, r2, 2));
    sgrt_bench_rays_options fo = {"primary", path, 1, 8};
    sgrt_bench_rays *frays = NULL;
    SGRT_ASSERT_OK(sgrt_bench_rays_create(NULL, s, NULL, &fo, &frays));
    assert_int_equal(sgrt_bench_rays_sets(frays), 1);
    assert_string_equal(sgrt_bench_rays_mode(frays, 0), "file");
    assert_int_equal(sgrt_bench_rays_count(frays, 0), 2);
    sgrt_bench_rays_destroy(frays);
    sgrt_test_file_holds(path, r2, NULL, 2);
    remove(path);
    sgrt_hit h2[2] = {{1.5f, 3, 0.25f, 0.5f}, {INFINITY, SGRT_NO_HIT, 0, 0}};
    snprintf(path, sizeof path, "%s/h.hits", dir);
    SGRT_ASSERT_OK(sgrt_hits_write(path, h2, 2));
    sgrt_test_file_holds(path, NULL, h2, 2);
    remove(path);
    rmdir(dir);
    sgrt_scene_info si;
    sgrt_scene_get_info(s, &si);
    uint32_t before = si.num_triangles;
    SGRT_ASSERT_OK(sgrt_scene_subdivide(s, 2));
    sgrt_scene_get_info(s, &si);
    assert_int_equal(si.num_triangles, 4 * before);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scene_from_arrays), cmocka_unit_test(test_rays_pack), cmocka_unit_test(test_devices),
        cmocka_unit_test(test_tracer), cmocka_unit_test(test_error_rows), cmocka_unit_test(test_pathtracer_passes),
        cmocka_unit_test(test_render_tiles), cmocka_unit_test(test_bench_api),
        cmocka_unit_test(test_bench_record), cmocka_unit_test(test_bench_files),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
