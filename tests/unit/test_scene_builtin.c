/* test_scene_builtin.c — built-in scenes, camera conversion, framing,
 * subdivision, triangle gathering, and the real Dragon. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "support.h"
#include "scene/scene.h"

static sgrt_scene *builtin(const char *name)
{
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin(name, &s));
    assert_non_null(s);
    SGRT_ASSERT_OK(sgrt_scene_validate(s, name));
    return s;
}

static void test_all_names(void **state)
{
    (void)state;
    char names[512];
    snprintf(names, sizeof names, "%s", sgrt_scene_builtin_names());
    for (char *tok = strtok(names, ","); tok; tok = strtok(NULL, ",")) {
        char name[64];
        snprintf(name, sizeof name, "%s", tok);
        char *n = strstr(name, ":N");
        if (n)
            snprintf(n, 8, ":%d", 2);
        sgrt_scene *s = builtin(name);
        sgrt_scene_info info;
        sgrt_scene_get_info(s, &info);
        assert_true(info.num_materials >= 1);
        assert_true(info.width > 0 && info.height > 0);
        sgrt_scene_destroy(s);
    }
    sgrt_scene *s = (sgrt_scene *)1;
    assert_int_equal(sgrt_scene_builtin("no-such-scene", &s), SGRT_ERR_INVALID_ARGUMENT);
    assert_null(s);
    assert_int_equal(sgrt_scene_builtin("random:x", &s), SGRT_ERR_INVALID_ARGUMENT);
    assert_int_equal(sgrt_scene_builtin("random:", &s), SGRT_ERR_INVALID_ARGUMENT);
    assert_int_equal(sgrt_scene_builtin("sphere:99", &s), SGRT_ERR_INVALID_ARGUMENT);
    sgrt_scene_destroy(NULL);
}

static void test_counts(void **state)
{
    (void)state;
    sgrt_scene_info info;
    sgrt_scene *s = builtin("cornell");
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_triangles, 32);
    assert_int_equal(info.num_emissive, 2);
    assert_int_equal(info.num_lights, 1);
    assert_int_equal(info.width, 512);
    assert_true(info.bounds_min[1] == 0.0f && info.bounds_max[1] == 548.8f);
    /* the point light is inside the box, below the emitter */
    assert_true(s->lights[0].position.y < 548.3f && s->lights[0].position.y > 500.0f);
    sgrt_scene_destroy(s);

    s = builtin("teapot-in-stadium");
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_triangles, 12 + 20000);
    assert_true(info.bounds_max[0] == 500.0f);
    sgrt_scene_destroy(s);

    s = builtin("random:1000");
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_triangles, 1000);
    assert_true(info.bounds_min[0] > -1.0f && info.bounds_max[0] < 2.0f);
    sgrt_scene *s2 = builtin("random:1000");
    assert_memory_equal(s->vertices, s2->vertices, 9000 * sizeof(float));
    sgrt_scene_destroy(s2);
    sgrt_scene_destroy(s);

    for (uint32_t lv = 0; lv <= 4; lv++) {
        char name[32];
        snprintf(name, sizeof name, "sphere:%u", lv);
        s = builtin(name);
        assert_int_equal(s->num_triangles, 20u << (2 * lv));
        assert_int_equal(s->num_vertices, 10u * (1u << (2 * lv)) + 2);
        for (uint32_t v = 0; v < s->num_vertices; v++) {
            const float *p = &s->vertices[3 * v];
            assert_true(fabs(sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 1.0) < 1e-6);
        }
        /* closed: every edge used exactly twice, in opposite directions */
        uint32_t n = s->num_triangles * 3, dup = 0;
        uint64_t *e = malloc(n * sizeof *e);
        for (uint32_t t = 0; t < s->num_triangles; t++)
            for (int k = 0; k < 3; k++)
                e[3 * t + (uint32_t)k] = (uint64_t)s->indices[3 * t + (uint32_t)k] << 32 | s->indices[3 * t + (uint32_t)(k + 1) % 3];
        for (uint32_t i = 0; i < n && lv <= 2; i++)
            for (uint32_t j = 0; j < n; j++)
                if (e[j] == ((e[i] & 0xffffffffu) << 32 | e[i] >> 32))
                    dup++;
        if (lv <= 2)
            assert_int_equal(dup, n);
        free(e);
        sgrt_scene_destroy(s);
    }

    s = builtin("empty");
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_triangles, 0);
    assert_true(info.bounds_min[0] > info.bounds_max[0]);
    sgrt_triangle *tris = sgrt_scene_gather_triangles(s, NULL, 0);
    assert_non_null(tris);
    free(tris);
    sgrt_scene_destroy(s);

    s = builtin("plane-grid");
    for (uint32_t v = 0; v < s->num_vertices; v++)
        assert_true(s->vertices[3 * v + 2] == 0.0f);
    assert_int_equal(s->num_triangles, 2048);
    sgrt_scene_destroy(s);

    s = builtin("point");
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_degenerate, 64);
    sgrt_scene_destroy(s);

    s = builtin("huge");
    sgrt_scene_get_info(s, &info);
    assert_true(info.bounds_max[0] > 1e6f);
    sgrt_scene_destroy(s);
    s = builtin("tiny");
    sgrt_scene_get_info(s, &info);
    assert_true(info.bounds_max[0] < 1e-6f && info.bounds_max[0] > 0.0f);
    sgrt_scene_destroy(s);
}

/* Pixel-centre ray of the kernel camera (layout.h formula). */
static void pixel_dir(const sgrt_camera *c, double x, double y, double d[3])
{
    double sx = 2.0 * (x + 0.5) / c->size.x - 1.0, sy = 1.0 - 2.0 * (y + 0.5) / c->size.y;
    d[0] = c->forward.x + sx * c->right.x + sy * c->up.x;
    d[1] = c->forward.y + sx * c->right.y + sy * c->up.y;
    d[2] = c->forward.z + sx * c->right.z + sy * c->up.z;
}

static void test_camera(void **state)
{
    (void)state;
    sgrt_scene *s = builtin("one-triangle");
    s->camera = (sgrt_camera_desc){{0, 0, 10}, {0, 0, 0}, {0, 2, 0}, 90.0f};
    SGRT_ASSERT_OK(sgrt_scene_set_size(s, 200, 100));
    sgrt_camera c = sgrt_scene_kernel_camera(s);
    assert_int_equal(c.size.x, 200);
    assert_int_equal(c.size.y, 100);
    assert_true(fabsf(c.forward.z + 1.0f) < 1e-6f);
    assert_true(fabsf(c.right.x - 2.0f) < 1e-6f); /* tan(45) * aspect 2 */
    assert_true(fabsf(c.up.y - 1.0f) < 1e-6f);
    double d[3];
    /* top-left pixel centre: left and up */
    pixel_dir(&c, 0, 0, d);
    assert_true(d[0] < -1.9 && d[1] > 0.9 && d[2] == -1.0);
    /* between the two centre pixels: straight ahead */
    pixel_dir(&c, 99.5, 49.5, d);
    assert_true(fabs(d[0]) < 1e-6 && fabs(d[1]) < 1e-6);
    /* a ray through a pixel hits where it should: pixel (150, 25) at z = 0 */
    pixel_dir(&c, 150, 25, d);
    double t = 10.0 / -d[2];
    assert_true(fabs(t * d[0] - 10.0 * 2.0 * (2.0 * 150.5 / 200 - 1)) < 1e-4);
    assert_true(fabs(t * d[1] - 10.0 * (1 - 2.0 * 25.5 / 100)) < 1e-4);
    /* non-orthogonal up is orthonormalised */
    s->camera = (sgrt_camera_desc){{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, 60.0f};
    c = sgrt_scene_kernel_camera(s);
    assert_true(fabsf(c.up.x) < 1e-6f && c.up.y > 0.0f);
    assert_true(fabsf(c.right.z - (float)(tan(3.14159265358979323846 / 6) * 2)) < 1e-5f);
    assert_int_equal(sgrt_scene_set_size(s, 0, 16385), SGRT_ERR_INVALID_ARGUMENT);
    SGRT_ASSERT_OK(sgrt_scene_set_size(s, 0, 50));
    assert_int_equal(s->width, 200);
    assert_int_equal(s->height, 50);
    sgrt_scene_destroy(s);
}

static void test_framing(void **state)
{
    (void)state;
    sgrt_scene *s = builtin("random:500");
    sgrt_camera c = sgrt_scene_kernel_camera(s);
    /* every vertex projects inside the image */
    for (uint32_t v = 0; v < s->num_vertices; v++) {
        const float *p = &s->vertices[3 * v];
        double q[3] = {p[0] - c.eye.x, p[1] - c.eye.y, p[2] - c.eye.z};
        double f = q[0] * c.forward.x + q[1] * c.forward.y + q[2] * c.forward.z;
        double r2 = c.right.x * c.right.x + c.right.y * c.right.y + c.right.z * c.right.z;
        double u2 = c.up.x * c.up.x + c.up.y * c.up.y + c.up.z * c.up.z;
        double sx = (q[0] * c.right.x + q[1] * c.right.y + q[2] * c.right.z) / r2 / f;
        double sy = (q[0] * c.up.x + q[1] * c.up.y + q[2] * c.up.z) / u2 / f;
        assert_true(f > 0 && fabs(sx) <= 1.0 && fabs(sy) <= 1.0);
    }
    /* irradiance ~1 at the centre from the default light */
    float lo[3], hi[3];
    sgrt_scene_bounds(s, lo, hi);
    double d2 = 0;
    for (int a = 0; a < 3; a++) {
        double dd = (&s->lights[0].position.x)[a] - 0.5 * (lo[a] + hi[a]);
        d2 += dd * dd;
    }
    assert_true(fabs(s->lights[0].intensity.x / d2 - 1.0) < 1e-3);
    sgrt_scene_destroy(s);
}

static double total_area(const sgrt_scene *s)
{
    double a = 0;
    for (uint32_t t = 0; t < s->num_triangles; t++) {
        const float *p = &s->vertices[3 * s->indices[3 * t]], *q = &s->vertices[3 * s->indices[3 * t + 1]],
                    *r = &s->vertices[3 * s->indices[3 * t + 2]];
        double e1[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, e2[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        a += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return a;
}

static void test_subdivide(void **state)
{
    (void)state;
    sgrt_scene *s = builtin("cornell");
    double a0 = total_area(s);
    uint32_t t0 = s->num_triangles;
    SGRT_ASSERT_OK(sgrt_scene_subdivide(s, 1));
    assert_int_equal(s->num_triangles, t0);
    SGRT_ASSERT_OK(sgrt_scene_subdivide(s, 3));
    assert_int_equal(s->num_triangles, t0 * 9);
    assert_int_equal(s->tri_material[9 * 10], 4); /* light quad = triangles 10, 11 */
    assert_true(fabs(total_area(s) / a0 - 1.0) < 1e-6);
    SGRT_ASSERT_OK(sgrt_scene_validate(s, "subdivided"));
    sgrt_scene_info info;
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_emissive, 18);
    assert_int_equal(sgrt_scene_subdivide(s, 100000), SGRT_ERR_LIMIT);
    assert_int_equal(s->num_triangles, t0 * 9);
    sgrt_scene_destroy(s);

    /* shared edges stay crack-free: edge points of neighbours coincide */
    s = builtin("sphere:1");
    SGRT_ASSERT_OK(sgrt_scene_subdivide(s, 4));
    assert_int_equal(s->num_triangles, 80 * 16);
    uint32_t distinct = 0;
    for (uint32_t v = 0; v < s->num_vertices; v++) {
        int seen = 0;
        for (uint32_t w = 0; w < v && !seen; w++)
            seen = memcmp(&s->vertices[3 * v], &s->vertices[3 * w], 12) == 0;
        distinct += !seen;
    }
    /* a watertight split has V = T/2 + 2 distinct points */
    assert_int_equal(distinct, 80 * 16 / 2 + 2);
    sgrt_scene_destroy(s);
}

static void test_gather(void **state)
{
    (void)state;
    sgrt_scene *s = builtin("cube");
    sgrt_triangle *t = sgrt_scene_gather_triangles(s, NULL, 0);
    assert_non_null(t);
    assert_int_equal(sizeof *t, 48);
    for (uint32_t i = 0; i < s->num_triangles; i++) {
        assert_true(t[i].v1.x == s->vertices[3 * s->indices[3 * i + 1]]);
        assert_true(t[i].v2.z == s->vertices[3 * s->indices[3 * i + 2] + 2]);
        assert_true(t[i].v0.w == 0.0f && t[i].v1.w == 0.0f && t[i].v2.w == 0.0f);
    }
    free(t);
    sgrt_scene_destroy(s);
}

static void test_validate(void **state)
{
    (void)state;
    sgrt_scene *s = builtin("one-triangle");
    s->indices[2] = 3;
    assert_int_equal(sgrt_scene_validate(s, "v"), SGRT_ERR_PARSE);
    s->indices[2] = 2;
    s->vertices[0] = NAN;
    assert_int_equal(sgrt_scene_validate(s, "v"), SGRT_ERR_PARSE);
    s->vertices[0] = 0;
    s->lights[0].intensity.y = -1;
    assert_int_equal(sgrt_scene_validate(s, "v"), SGRT_ERR_INVALID_ARGUMENT);
    s->lights[0].intensity.y = 1;
    s->camera.fov_deg = 0;
    assert_int_equal(sgrt_scene_validate(s, "v"), SGRT_ERR_INVALID_ARGUMENT);
    s->camera.fov_deg = 45;
    s->width = 0;
    assert_int_equal(sgrt_scene_validate(s, "v"), SGRT_ERR_INVALID_ARGUMENT);
    s->width = 10;
    SGRT_ASSERT_OK(sgrt_scene_validate(s, "v"));
    sgrt_scene_destroy(s);
}

static void test_dragon(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s/../shared/scenes/stanford-dragon/dragon.obj.gz", SGRT_SOURCE_DIR);
    if (access(path, R_OK) != 0) {
        print_message("%s not found: dragon test skipped\n", path);
        skip();
    }
    sgrt_scene *s = sgrt_test_load(path);
    sgrt_scene_info info;
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_triangles, 871414);
    assert_int_equal(info.num_vertices, 437645);
    assert_int_equal(info.num_degenerate, 108);
    assert_true(fabsf(info.bounds_min[0] + 0.108324f) < 1e-6f && fabsf(info.bounds_max[1] - 0.197173f) < 1e-6f);
    print_message("dragon: %u triangles loaded in %.3f s\n", info.num_triangles, info.load_seconds);
    sgrt_scene_destroy(s);
    snprintf(path, sizeof path, "%s/scenes/stanford-dragon.json", SGRT_SOURCE_DIR);
    s = sgrt_test_load(path);
    assert_int_equal(s->num_triangles, 871414);
    assert_int_equal(s->num_lights, 3);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_all_names), cmocka_unit_test(test_counts),    cmocka_unit_test(test_camera),
        cmocka_unit_test(test_framing),   cmocka_unit_test(test_subdivide), cmocka_unit_test(test_gather),
        cmocka_unit_test(test_validate),  cmocka_unit_test(test_dragon),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
