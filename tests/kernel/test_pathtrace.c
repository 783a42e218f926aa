/* test_pathtrace.c — the path tracer (kernels/pathtrace.h, host/render/pathtrace.c):
 * the Philox known answers, a white furnace against its analytic radiance,
 * determinism, the same image from every accel, energy and bounces, no NaN
 * or Inf in the image on degenerate scenes, passes, cancel and the error log.
 * Tolerances are stated at each test (docs/pathtrace.md). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "render/image_internal.h"
#include "scene/scene.h"
#include "scene/scene_internal.h"
#include "support.h"

#include "../../kernels/rng.h"

static sgrt_scene *builtin(const char *name, uint32_t w, uint32_t h)
{
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin(name, &s));
    SGRT_ASSERT_OK(sgrt_scene_set_size(s, w, h));
    return s;
}

/** Append a diffuse quad (4 corners, 12 floats) with material 0 to a scene. */
static void add_quad(sgrt_scene *s, const float q[12])
{
    uint32_t v = s->num_vertices, t = s->num_triangles;
    s->vertices = realloc(s->vertices, ((size_t)v + 4) * 3 * sizeof(float));
    s->indices = realloc(s->indices, ((size_t)t + 2) * 3 * sizeof(uint32_t));
    s->tri_material = realloc(s->tri_material, ((size_t)t + 2) * sizeof(uint32_t));
    assert_non_null(s->vertices);
    assert_non_null(s->indices);
    assert_non_null(s->tri_material);
    memcpy(&s->vertices[3 * (size_t)v], q, 12 * sizeof(float));
    const uint32_t ix[6] = {v, v + 1, v + 2, v, v + 2, v + 3};
    memcpy(&s->indices[3 * (size_t)t], ix, sizeof ix);
    s->tri_material[t] = s->tri_material[t + 1] = 0;
    s->num_vertices = v + 4;
    s->num_triangles = t + 2;
}

/** Path trace `s` with accel `type`; *dropped gets the NaN/Inf sample count when not NULL. */
static sgrt_image *render(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel_type type, uint32_t spp,
                          uint32_t bounces, uint32_t seed, uint32_t pass_spp, uint64_t *dropped)
{
    sgrt_accel *a = NULL;
    sgrt_image *img = NULL;
    uint64_t bad = 0;
    uint32_t done = 0;
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, NULL, &a));
    sgrt_render_options ro = {.mode = SGRT_MODE_PATHTRACE, .spp = spp, .bounces = bounces, .seed = seed,
                              .pass_spp = pass_spp, .nonfinite_samples = &bad, .samples_done = &done};
    SGRT_ASSERT_OK(sgrt_render(ctx, s, a, &ro, &img));
    assert_int_equal(done, spp);
    if (dropped)
        *dropped = bad;
    else
        assert_int_equal(bad, 0);
    sgrt_accel_destroy(a);
    return img;
}

static double mean_rgb(const sgrt_image *img)
{
    double sum = 0.0;
    size_t n = (size_t)img->width * img->height;
    for (size_t i = 0; i < n; ++i)
        sum += img->rgba[4 * i] + img->rgba[4 * i + 1] + img->rgba[4 * i + 2];
    return sum / (3.0 * (double)n);
}

/* Philox4x32-10 against the known-answer vectors of Random123 (kat_vectors),
 * on the host through the same header the kernels use. */
static void test_philox_known_answers(void **state)
{
    (void)state;
    static const sgrt_u32 in[3][6] = {
        {0, 0, 0, 0, 0, 0},
        {0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu},
        {0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u, 0xa4093822u, 0x299f31d0u}};
    static const sgrt_u32 want[3][4] = {{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u},
                                        {0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu},
                                        {0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}};
    for (int t = 0; t < 3; ++t) {
        sgrt_u32 c[4] = {in[t][0], in[t][1], in[t][2], in[t][3]};
        sgrt_philox4x32_10(c, in[t][4], in[t][5]);
        for (int i = 0; i < 4; ++i)
            assert_int_equal(c[i], want[t][i]);
    }
    assert_true(sgrt_rng_float(0u) == 0.0f);
    assert_true(sgrt_rng_float(0xffffffffu) < 1.0f);
    /* Mean of many draws of one stream (not a quality test; a sanity check). */
    double sum = 0.0;
    for (uint32_t i = 0; i < 4096; ++i) {
        float u[4];
        sgrt_rng_uniform4(i, 3, 1, 0, 42, u);
        sum += u[0] + u[1] + u[2] + u[3];
    }
    assert_true(fabs(sum / 16384.0 - 0.5) < 0.01);
}

/* White furnace: the closed unit cube seen from its centre, every face
 * emitting Le = 1 with albedo a. Radiance reflected at a vertex is a times
 * the (uniform) incident radiance, so with bounces B (vertices x1 .. xB+1,
 * next-event estimation at each) the exact pixel value is
 * Le * (1 + a + ... + a^(B+1)) = (1 - a^(B+2)) / (1 - a), at every pixel.
 * Tolerance at 128 spp, 32x32: image mean within 0.5 %, every pixel within
 * 10 % (measured here: means within 0.01 %, worst pixels 3.0 to 4.0 %,
 * in the corners, where next-event estimation to the adjacent faces is
 * noisiest). */
static void test_white_furnace(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    const float albedo[2] = {0.5f, 0.8f};
    const uint32_t bounce_counts[2] = {0, 4};
    for (int ai = 0; ai < 2; ++ai)
        for (int bi = 0; bi < 2; ++bi) {
            sgrt_scene *s = builtin("cube", 32, 32);
            s->num_lights = 0; /* emission only */
            /* Emission is one-sided (front = counter-clockwise): turn the
             * cube's outward faces inward. */
            for (uint32_t t = 0; t < s->num_triangles; ++t) {
                uint32_t tmp = s->indices[3 * t + 1];
                s->indices[3 * t + 1] = s->indices[3 * t + 2];
                s->indices[3 * t + 2] = tmp;
            }
            for (uint32_t m = 0; m < s->num_materials; ++m) {
                s->materials[m].kd = (sgrt_float4){albedo[ai], albedo[ai], albedo[ai], 0.0f};
                s->materials[m].ke = (sgrt_float4){1.0f, 1.0f, 1.0f, 0.0f};
            }
            const float eye[3] = {0.5f, 0.5f, 0.5f}, at[3] = {0.3f, 0.6f, 1.0f};
            memcpy(s->camera.eye, eye, sizeof eye);
            memcpy(s->camera.look_at, at, sizeof at);
            s->camera.fov_deg = 100.0f;
            uint32_t b = bounce_counts[bi];
            sgrt_image *img = render(ctx, s, SGRT_ACCEL_BRUTE, 128, b, 7, 32, NULL);
            double a = albedo[ai], want = (1.0 - pow(a, (double)b + 2.0)) / (1.0 - a);
            double mean = mean_rgb(img), worst = 0.0;
            for (size_t i = 0; i < 32 * 32 * 4; ++i)
                if (i % 4 != 3)
                    worst = fmax(worst, fabs(img->rgba[i] - want) / want);
            print_message("furnace a=%.1f B=%u: mean %.5f, want %.5f (%+.3f %%), worst pixel %.3f %%\n", a, b, mean,
                          want, 100.0 * (mean - want) / want, 100.0 * worst);
            assert_true(fabs(mean - want) <= 0.005 * want);
            assert_true(worst <= 0.10);
            assert_int_equal(sgrt_image_count_nonfinite(img), 0);
            sgrt_image_destroy(img);
            sgrt_scene_destroy(s);
        }
}

/* Same seed, same image (bit for bit), also split into other passes of the
 * same size; another seed gives another image. */
static void test_determinism(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = builtin("cornell", 32, 32);
    sgrt_image *a = render(ctx, s, SGRT_ACCEL_BRUTE, 4, 4, 1234, 2, NULL);
    sgrt_image *b = render(ctx, s, SGRT_ACCEL_BRUTE, 4, 4, 1234, 2, NULL);
    sgrt_image *c = render(ctx, s, SGRT_ACCEL_BRUTE, 4, 4, 1235, 2, NULL);
    assert_memory_equal(a->rgba, b->rgba, 32 * 32 * 4 * sizeof(float));
    assert_true(sgrt_image_max_abs_diff(a, c) > 0.0f);
    assert_true(mean_rgb(a) > 0.0);
    sgrt_image_destroy(a);
    sgrt_image_destroy(b);
    sgrt_image_destroy(c);
    sgrt_scene_destroy(s);
}

/* Every available accel gives brute force's image. Random numbers are keyed
 * by (pixel, sample, vertex), so paths are the same as long as the hits are;
 * hits agree up to float ties (a ray through a shared edge may take either
 * triangle), after which that one path differs. Tolerance: at most 1 % of the
 * pixels differ by more than 1e-4 relative, and the mean absolute difference
 * is below 0.5 % of the image mean. On the Cornell box, and in the full tier
 * on random:300 too. */
static void test_accels_agree(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    /* random:300 (a point light, no emitters: other programs for every
     * structure) is of the full tier (SGRT_TEST_TIER=full). */
    const char *scenes[] = {"cornell", "random:300"};
    size_t num_scenes = sgrt_test_full_tier() ? 2 : 1;
    for (size_t si = 0; si < num_scenes; ++si) {
        sgrt_scene *s = builtin(scenes[si], 48, 48);
        sgrt_image *ref = render(ctx, s, SGRT_ACCEL_BRUTE, 4, 4, 99, 4, NULL);
        double ref_mean = mean_rgb(ref);
        for (sgrt_accel_type t = 1; t < SGRT_ACCEL_COUNT; ++t) {
            if (!sgrt_accel_type_available(t)) {
                print_message("accel %s not available: not compared\n", sgrt_accel_type_name(t));
                continue;
            }
            sgrt_image *img = render(ctx, s, t, 4, 4, 99, 4, NULL);
            size_t n = 48 * 48, differ = 0;
            double abs_sum = 0.0;
            for (size_t i = 0; i < n; ++i) {
                int d = 0;
                for (int c = 0; c < 3; ++c) {
                    double x = img->rgba[4 * i + c], r = ref->rgba[4 * i + c];
                    abs_sum += fabs(x - r);
                    if (fabs(x - r) > 1e-4 * fmax(fabs(r), 1e-3))
                        d = 1;
                }
                differ += (size_t)d;
            }
            double mean_abs = abs_sum / (3.0 * (double)n);
            print_message("%s on %s: %zu of %zu pixels differ, max diff %g, mean abs diff %g (image mean %g)\n",
                          sgrt_accel_type_name(t), scenes[si], differ, n, (double)sgrt_image_max_abs_diff(img, ref),
                          mean_abs, ref_mean);
            assert_true(differ * 100 <= n);
            assert_true(mean_abs <= 0.005 * ref_mean);
            sgrt_image_destroy(img);
        }
        sgrt_image_destroy(ref);
        sgrt_scene_destroy(s);
    }
}

/* Energy and bounces, in a scene without emission along the path: a closed
 * icosphere (albedo a = 0.5) lit only by a point light at its centre, seen
 * from the centre. Two properties:
 *  1. Pixel by pixel, img(B + 1) >= img(B) exactly: with the same seed a
 *     path with one more bounce repeats the shorter one and adds one more
 *     non-negative next-event term (no emitters, so no MIS weight changes;
 *     float addition is monotone).
 *  2. The energy a further bounce adds never increases: dE(B) = mean img(B)
 *     - mean img(B - 1) satisfies dE(B + 1) <= dE(B); in a sphere every
 *     patch sees every other with the same form factor, so after the first
 *     bounce the reflected radiance is uniform and dE(B + 1) / dE(B) = a,
 *     checked within 5 % (tessellation and noise) for B >= 1. */
static void test_energy_and_bounces(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = builtin("sphere:2", 24, 24);
    const float a = 0.5f;
    for (uint32_t m = 0; m < s->num_materials; ++m) {
        s->materials[m].kd = (sgrt_float4){a, a, a, 0.0f};
        s->materials[m].ke = (sgrt_float4){0.0f, 0.0f, 0.0f, 0.0f};
    }
    s->num_lights = 0;
    const float origin[3] = {0.0f, 0.0f, 0.0f}, power[3] = {10.0f, 10.0f, 10.0f}, at[3] = {0.2f, 0.1f, 1.0f};
    SGRT_ASSERT_OK(sgrt_scene_add_light(s, origin, power));
    memcpy(s->camera.eye, origin, sizeof origin);
    memcpy(s->camera.look_at, at, sizeof at);
    s->camera.fov_deg = 90.0f;
    sgrt_accel_type type = sgrt_accel_type_available(SGRT_ACCEL_BVH) ? SGRT_ACCEL_BVH : SGRT_ACCEL_BRUTE;
    sgrt_image *prev = NULL;
    double prev_mean = 0.0, prev_delta = 0.0;
    for (uint32_t b = 0; b <= 4; ++b) {
        sgrt_image *img = render(ctx, s, type, 32, b, 5, 32, NULL);
        double mean = mean_rgb(img);
        if (prev) {
            size_t below = 0;
            for (size_t i = 0; i < 24 * 24 * 4; ++i)
                below += img->rgba[i] < prev->rgba[i];
            assert_int_equal(below, 0);
            double delta = mean - prev_mean;
            print_message("bounces %u: mean %.6f, added %.6f", b, mean, delta);
            if (b >= 2) {
                print_message(" (ratio %.4f, albedo %.2f)", delta / prev_delta, (double)a);
                assert_true(delta <= prev_delta);
                assert_true(fabs(delta / prev_delta - a) <= 0.05 * a);
            }
            print_message("\n");
            prev_delta = delta;
            sgrt_image_destroy(prev);
        } else {
            print_message("bounces 0: mean %.6f\n", mean);
        }
        prev = img;
        prev_mean = mean;
    }
    sgrt_image_destroy(prev);
    sgrt_scene_destroy(s);
}

/* No NaN or Inf reaches the image, and none is dropped: zero-area and needle
 * triangles, emissive ones too (an emitter list with needle areas of 1e-7,
 * and one whose triangles all have zero area, so the list is empty), and
 * the extreme scales of docs/design.md §7. */
static void test_no_nonfinite(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    const char *names[] = {"needles", "point", "huge", "tiny", "one-triangle", "empty"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i)
        for (int emissive = 0; emissive < 2; ++emissive) {
            sgrt_scene *s = builtin(names[i], 24, 24);
            if (emissive) {
                /* Every triangle emits (material 1); a non-emissive floor
                 * (material 0) behind them gets next-event rays to them. */
                uint32_t mat = 0;
                const float kd[3] = {0.5f, 0.5f, 0.5f}, ke[3] = {2.0f, 1.0f, 0.5f};
                SGRT_ASSERT_OK(sgrt_scene_add_material(s, "glow", kd, ke, 0, &mat));
                for (uint32_t t = 0; t < s->num_triangles; ++t)
                    s->tri_material[t] = mat;
            }
            if (s->num_triangles) {
                /* A floor quad behind everything, facing the camera. */
                float lo[3], hi[3];
                sgrt_scene_bounds(s, lo, hi);
                float ext = 0.0f, c[3], fw[3], len = 0.0f;
                for (int k = 0; k < 3; ++k) {
                    ext = fmaxf(ext, hi[k] - lo[k]);
                    c[k] = 0.5f * (lo[k] + hi[k]);
                    fw[k] = c[k] - s->camera.eye[k];
                    len += fw[k] * fw[k];
                }
                len = sqrtf(len);
                ext = fmaxf(ext, 0.5f * len); /* a point-like scene too */
                /* Centre behind the scene on the view axis; spanned by two axes orthogonal to it. */
                float p[3], e1[3] = {0, 0, 0}, e2[3];
                int k0 = fabsf(fw[0]) < fabsf(fw[1]) ? (fabsf(fw[0]) < fabsf(fw[2]) ? 0 : 2) : (fabsf(fw[1]) < fabsf(fw[2]) ? 1 : 2);
                e1[k0] = 1.0f;
                for (int k = 0; k < 3; ++k)
                    p[k] = c[k] + fw[k] / len * ext;
                e2[0] = fw[1] * e1[2] - fw[2] * e1[1];
                e2[1] = fw[2] * e1[0] - fw[0] * e1[2];
                e2[2] = fw[0] * e1[1] - fw[1] * e1[0];
                float l2 = sqrtf(e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]);
                float e3[3] = {fw[1] * e2[2] - fw[2] * e2[1], fw[2] * e2[0] - fw[0] * e2[2],
                               fw[0] * e2[1] - fw[1] * e2[0]};
                float l3 = sqrtf(e3[0] * e3[0] + e3[1] * e3[1] + e3[2] * e3[2]);
                float q[12];
                const float sg[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
                for (int v = 0; v < 4; ++v)
                    for (int k = 0; k < 3; ++k)
                        q[3 * v + k] = p[k] + 4.0f * ext * (sg[v][0] * e2[k] / l2 + sg[v][1] * e3[k] / l3);
                add_quad(s, q);
                SGRT_ASSERT_OK(sgrt_scene_validate(s, names[i]));
            }
            uint64_t dropped = 0;
            sgrt_image *img = render(ctx, s, SGRT_ACCEL_BRUTE, 4, 4, 3, 4, &dropped);
            uint64_t nonfinite = sgrt_image_count_nonfinite(img);
            print_message("%s%s: %llu samples dropped, %llu non-finite pixels, mean %g\n", names[i],
                          emissive ? " (emissive)" : "", (unsigned long long)dropped,
                          (unsigned long long)nonfinite, mean_rgb(img));
            assert_int_equal(dropped, 0);
            assert_int_equal(nonfinite, 0);
            sgrt_image_destroy(img);
            sgrt_scene_destroy(s);
        }
}

/* Passes and cancel: the samples done add up over uneven passes; a cancel
 * flag already set stops before the first pass with a valid black image. */
static void test_passes_and_cancel(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = builtin("cornell", 16, 16);
    sgrt_image *img = render(ctx, s, SGRT_ACCEL_BRUTE, 5, 2, 1, 2, NULL); /* passes of 2, 2, 1 */
    assert_true(mean_rgb(img) > 0.0);
    sgrt_image_destroy(img);

    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
    volatile int cancel = 1;
    uint32_t done = 99;
    sgrt_render_options ro = {.mode = SGRT_MODE_PATHTRACE, .spp = 8, .bounces = 2, .cancel = &cancel,
                              .samples_done = &done};
    img = NULL;
    SGRT_ASSERT_OK(sgrt_render(ctx, s, a, &ro, &img));
    assert_int_equal(done, 0);
    assert_int_equal(img->width, 16);
    assert_int_equal(sgrt_image_count_nonfinite(img), 0);
    assert_true(mean_rgb(img) == 0.0);
    sgrt_image_destroy(img);
    ro.spp = 0;
    ro.cancel = NULL;
    assert_int_equal(sgrt_render(ctx, s, a, &ro, &img), SGRT_ERR_INVALID_ARGUMENT);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

/* The error log: one row per pass with spp, increasing elapsed time, RMSE
 * and relative MSE that agree with image_internal.h's on the final image,
 * and a relative MSE that falls (8 spp against 1 spp: at least 3x lower for
 * an unbiased estimator whose error falls as 1/spp; expected 8x). A
 * reference of another size is refused. */
static void test_error_log(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = builtin("cornell", 24, 24);
    sgrt_image *ref = render(ctx, s, SGRT_ACCEL_BRUTE, 256, 4, 777, 64, NULL);
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
    char log[4096];
    snprintf(log, sizeof log, "%s/error.csv", sgrt_test_tmpdir());
    sgrt_render_options ro = {.mode = SGRT_MODE_PATHTRACE, .spp = 8, .bounces = 4, .seed = 1, .reference = ref,
                              .error_log = log};
    sgrt_image *img = NULL;
    SGRT_ASSERT_OK(sgrt_render(ctx, s, a, &ro, &img));
    FILE *f = fopen(log, "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "pass,spp,elapsed_s,kernel_s,rmse,rel_mse\n");
    unsigned pass, spp, rows = 0;
    double el, ks, rmse, rel, first_rel = 0.0, last_el = 0.0, last_rmse = 0.0, last_rel = 0.0;
    while (fscanf(f, "%u,%u,%lf,%lf,%lf,%lf\n", &pass, &spp, &el, &ks, &rmse, &rel) == 6) {
        ++rows;
        assert_int_equal(pass, rows);
        assert_int_equal(spp, rows);
        assert_true(el >= last_el && ks > 0.0);
        if (rows == 1)
            first_rel = rel;
        last_el = el;
        last_rmse = rmse;
        last_rel = rel;
    }
    fclose(f);
    assert_int_equal(rows, 8);
    print_message("relative MSE: 1 spp %g, 8 spp %g\n", first_rel, last_rel);
    assert_true(last_rel * 3.0 < first_rel);
    assert_true(fabs(last_rmse - sgrt_image_rmse(img, ref)) <= 1e-6 * last_rmse);
    assert_true(fabs(last_rel - sgrt_image_rel_mse(img, ref)) <= 1e-6 * last_rel);
    sgrt_image_destroy(img);

    sgrt_image *small = NULL;
    SGRT_ASSERT_OK(sgrt_image_create(8, 8, &small));
    ro.reference = small;
    img = NULL;
    assert_int_equal(sgrt_render(ctx, s, a, &ro, &img), SGRT_ERR_INVALID_ARGUMENT);
    assert_null(img);
    sgrt_image_destroy(small);
    sgrt_image_destroy(ref);
    sgrt_accel_destroy(a);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_philox_known_answers), cmocka_unit_test(test_white_furnace),
        cmocka_unit_test(test_determinism),          cmocka_unit_test(test_accels_agree),
        cmocka_unit_test(test_energy_and_bounces),   cmocka_unit_test(test_no_nonfinite),
        cmocka_unit_test(test_passes_and_cancel),    cmocka_unit_test(test_error_log),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
