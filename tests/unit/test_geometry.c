/* test_geometry.c — the host geometry layer (host/accel/geometry.h) and
 * the first-error record of the builders' tasks (task_error.h): box areas
 * in both precisions, the triangle-box pass (boxes, and the refusal of an
 * out-of-range vertex index or a non-finite coordinate naming structure,
 * triangle, vertex and value, the first bad triangle whatever the thread
 * count), the clipper (no clipped box smaller than the exact clip, computed
 * here in long double; inside, outside and clamped cases), and first-wins
 * error recording from many threads. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/geometry.h"
#include "accel/task_error.h"
#include "scene/scene.h"
#include "support.h"

/** A scene of `nt` triangles over `nv` vertices, with only the fields the
 *  geometry layer reads. */
typedef struct mini_scene {
    sgrt_scene s;
    float v[3 * 64];
    uint32_t idx[3 * 32];
} mini_scene;

static void mini_init(mini_scene *m, uint32_t nv, uint32_t nt)
{
    memset(m, 0, sizeof *m);
    m->s.num_vertices = nv;
    m->s.num_triangles = nt;
    m->s.vertices = m->v;
    m->s.indices = m->idx;
}

static void test_box_area(void **state)
{
    (void)state;
    geom_box b = {{0.0f, 0.0f, 0.0f}, {1.0f, 2.0f, 3.0f}};
    assert_true(geom_box_area(&b) == 22.0);
    assert_true(geom_box_area_f(&b) == 22.0f);
    geom_box e;
    geom_box_empty(&e);
    assert_true(geom_box_is_empty(&e));
    assert_true(geom_box_area(&e) == 0.0);
    assert_true(geom_box_area_f(&e) == 0.0f);
    /* flat on one axis: the area of the flat box */
    geom_box f = {{0.0f, 0.0f, 5.0f}, {1.0f, 2.0f, 4.0f}};
    assert_true(geom_box_area(&f) == 4.0);
    assert_true(geom_box_area_f(&f) == 4.0f);
    geom_box_grow(&e, &b);
    assert_memory_equal(&e, &b, sizeof b);
}

static void test_triangle_boxes(void **state)
{
    (void)state;
    mini_scene m;
    mini_init(&m, 4, 2);
    const float v[12] = {0, 0, 0, 1, -2, 3, -1, 5, 0.5f, 7, 7, 7};
    memcpy(m.v, v, sizeof v);
    const uint32_t idx[6] = {0, 1, 2, 3, 2, 1};
    memcpy(m.idx, idx, sizeof idx);
    geom_box out[2], all;
    assert_int_equal(geom_triangle_boxes(&m.s, "test", 2, out, sizeof out[0], &all), SGRT_OK);
    const geom_box want0 = {{-1, -2, 0}, {1, 5, 3}}, want1 = {{-1, -2, 0.5f}, {7, 7, 7}};
    assert_memory_equal(&out[0], &want0, sizeof want0);
    assert_memory_equal(&out[1], &want1, sizeof want1);
    const geom_box want_all = {{-1, -2, 0}, {7, 7, 7}};
    assert_memory_equal(&all, &want_all, sizeof want_all);
}

/* The refusal names the structure, the first bad triangle, its vertex and
 * the value, for any thread count. */
static void test_triangle_boxes_refused(void **state)
{
    (void)state;
    mini_scene m;
    mini_init(&m, 8, 20);
    for (uint32_t i = 0; i < 3 * 8; ++i)
        m.v[i] = (float)i;
    for (uint32_t i = 0; i < 3 * 20; ++i)
        m.idx[i] = i % 8;
    geom_box out[20];
    for (int threads = 1; threads <= 4; threads *= 2) {
        m.idx[3 * 17 + 1] = 9; /* a later bad one must not win */
        m.idx[3 * 5 + 2] = 8;
        assert_int_equal(geom_triangle_boxes(&m.s, "sg", threads, out, sizeof out[0], NULL), SGRT_ERR_INVALID_ARGUMENT);
        assert_string_equal(sgrt_last_error(), "sg: triangle 5 uses vertex 8 of 8 (out of range)");
        m.idx[3 * 5 + 2] = (3 * 5 + 2) % 8;
        /* vertex 6 is triangle 2's first (and, below, triangle 3's) */
        m.v[3 * 6 + 1] = NAN;
        m.idx[3 * 3 + 0] = 6;
        assert_int_equal(geom_triangle_boxes(&m.s, "kd", threads, out, sizeof out[0], NULL), SGRT_ERR_INVALID_ARGUMENT);
        assert_non_null(strstr(sgrt_last_error(), "kd: triangle 2 has a non-finite coordinate (vertex 6: "));
        m.v[3 * 6 + 1] = INFINITY;
        assert_int_equal(geom_triangle_box(&m.s, 3, "bvh", &out[0]), SGRT_ERR_INVALID_ARGUMENT);
        assert_string_equal(sgrt_last_error(), "bvh: triangle 3 has a non-finite coordinate (vertex 6: inf)");
        m.v[3 * 6 + 1] = 19.0f;
        m.idx[3 * 3 + 0] = (3 * 3 + 0) % 8;
        m.idx[3 * 17 + 1] = (3 * 17 + 1) % 8;
        assert_int_equal(geom_triangle_boxes(&m.s, "kd", threads, out, sizeof out[0], NULL), SGRT_OK);
    }
}

/* Reference clip in long double (more precise than the clipper's double):
 * the bounds of the triangle cut to the box, 0 when nothing is left. */
static int clip_ref(const float tri[3][3], const geom_box *b, long double lo[3], long double hi[3])
{
    long double poly[2][12][3];
    int n = 3, cur = 0;
    for (int v = 0; v < 3; ++v)
        for (int k = 0; k < 3; ++k)
            poly[0][v][k] = tri[v][k];
    for (int k = 0; k < 3 && n > 0; ++k)
        for (int side = 0; side < 2 && n > 0; ++side) {
            long double pl = side ? b->hi[k] : b->lo[k];
            int m = 0, nx = cur ^ 1;
            for (int i = 0; i < n; ++i) {
                const long double *a = poly[cur][i], *c = poly[cur][(i + 1) % n];
                long double da = side ? pl - a[k] : a[k] - pl, dc = side ? pl - c[k] : c[k] - pl;
                if (da >= 0) {
                    memcpy(poly[nx][m], a, sizeof poly[nx][m]);
                    ++m;
                }
                if ((da >= 0) != (dc >= 0)) {
                    long double t = da / (da - dc);
                    for (int j = 0; j < 3; ++j)
                        poly[nx][m][j] = a[j] + t * (c[j] - a[j]);
                    poly[nx][m][k] = pl;
                    ++m;
                }
            }
            n = m;
            cur = nx;
        }
    if (n == 0)
        return 0;
    for (int k = 0; k < 3; ++k) {
        lo[k] = hi[k] = poly[cur][0][k];
        for (int i = 1; i < n; ++i) {
            lo[k] = poly[cur][i][k] < lo[k] ? poly[cur][i][k] : lo[k];
            hi[k] = poly[cur][i][k] > hi[k] ? poly[cur][i][k] : hi[k];
        }
    }
    return 1;
}

static float urand(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (float)(*s >> 8) / 16777216.0f;
}

/* No clipped box is smaller than the exact clip, none leaves the box, and a
 * clip the reference finds non-empty is found by the clipper too. */
static void test_clip_outward(void **state)
{
    (void)state;
    mini_scene m;
    mini_init(&m, 3, 1);
    m.idx[0] = 0, m.idx[1] = 1, m.idx[2] = 2;
    uint32_t seed = 12345u;
    int clipped = 0, cut = 0;
    for (int it = 0; it < 20000; ++it) {
        float tri[3][3];
        for (int v = 0; v < 3; ++v)
            for (int k = 0; k < 3; ++k)
                m.v[3 * v + k] = tri[v][k] = (urand(&seed) - 0.5f) * 10.0f;
        geom_box b;
        for (int k = 0; k < 3; ++k) {
            float x = (urand(&seed) - 0.5f) * 8.0f, y = (urand(&seed) - 0.5f) * 8.0f;
            b.lo[k] = x < y ? x : y;
            b.hi[k] = x < y ? y : x;
        }
        long double rlo[3], rhi[3];
        int want = clip_ref(tri, &b, rlo, rhi);
        double plo[3] = {b.lo[0], b.lo[1], b.lo[2]}, phi[3] = {b.hi[0], b.hi[1], b.hi[2]};
        for (int mode = 0; mode < 2; ++mode) {
            geom_box out;
            int got = geom_clip_triangle(&m.s, 0, plo, phi, mode ? GEOM_CLIP_ALL : GEOM_CLIP_CROSSED, &b, &out);
            for (int k = 0; k < 3; ++k) {
                assert_true(out.lo[k] >= b.lo[k] && out.hi[k] <= b.hi[k] && out.lo[k] <= out.hi[k]);
            }
            if (!want)
                continue;
            assert_int_equal(got, 1);
            clipped++;
            for (int k = 0; k < 3; ++k) {
                assert_true((long double)out.lo[k] <= rlo[k]);
                assert_true((long double)out.hi[k] >= rhi[k]);
                cut += (long double)out.lo[k] > (long double)b.lo[k] || (long double)out.hi[k] < b.hi[k];
            }
        }
    }
    assert_true(clipped > 1000 && cut > 1000); /* the cases are not all trivial */
}

static void test_clip_cases(void **state)
{
    (void)state;
    mini_scene m;
    mini_init(&m, 3, 1);
    const float v[9] = {0.25f, 0.25f, 0.5f, 0.75f, 0.25f, 0.5f, 0.25f, 0.75f, 0.5f};
    memcpy(m.v, v, sizeof v);
    m.idx[0] = 0, m.idx[1] = 1, m.idx[2] = 2;
    geom_box unit = {{0, 0, 0}, {1, 1, 1}}, out;
    double plo[3] = {0, 0, 0}, phi[3] = {1, 1, 1};
    /* inside: the triangle's own bounds */
    assert_int_equal(geom_clip_triangle(&m.s, 0, plo, phi, GEOM_CLIP_ALL, &unit, &out), 1);
    const geom_box tb = {{0.25f, 0.25f, 0.5f}, {0.75f, 0.75f, 0.5f}};
    assert_memory_equal(&out, &tb, sizeof tb);
    /* cut by x <= 0.5 (a plane through it): the part left of the plane,
     * exactly, since every coordinate here is a float */
    geom_box half = {{0, 0, 0}, {0.5f, 1, 1}};
    double hhi[3] = {0.5, 1, 1};
    assert_int_equal(geom_clip_triangle(&m.s, 0, plo, hhi, GEOM_CLIP_CROSSED, &half, &out), 1);
    const geom_box hb = {{0.25f, 0.25f, 0.5f}, {0.5f, 0.75f, 0.5f}};
    assert_memory_equal(&out, &hb, sizeof hb);
    /* outside: nothing left, the triangle's bounds clamped onto the box */
    geom_box far = {{2, 2, 2}, {3, 3, 3}};
    double flo[3] = {2, 2, 2}, fhi[3] = {3, 3, 3};
    assert_int_equal(geom_clip_triangle(&m.s, 0, flo, fhi, GEOM_CLIP_CROSSED, &far, &out), 0);
    const geom_box fb = {{2, 2, 2}, {2, 2, 2}};
    assert_memory_equal(&out, &fb, sizeof fb);
}

static void test_clamp(void **state)
{
    (void)state;
    geom_box to = {{0, 0, 0}, {1, 1, 1}};
    geom_box b = {{-1, 0.5f, 2}, {0.5f, 3, 4}};
    geom_box_clamp(&b, &to);
    const geom_box want = {{0, 0.5f, 1}, {0.5f, 1, 1}};
    assert_memory_equal(&b, &want, sizeof want);
}

static void test_task_error_first_wins(void **state)
{
    (void)state;
    task_error e = {0};
    assert_false(task_error_failed(&e));
    task_error_set(&e, SGRT_ERR_LIMIT, "first %d", 1);
    task_error_set(&e, SGRT_ERR_OUT_OF_MEMORY, "second %d", 2);
    assert_true(task_error_failed(&e));
    assert_int_equal(task_error_raise(&e), SGRT_ERR_LIMIT);
    assert_string_equal(sgrt_last_error(), "first 1");
    /* from many threads: exactly one whole message is kept */
    task_error p = {0};
#pragma omp parallel for num_threads(4)
    for (int i = 0; i < 64; ++i)
        task_error_set(&p, SGRT_ERR_OUT_OF_MEMORY, "task %02d failed", i);
    assert_int_equal(task_error_raise(&p), SGRT_ERR_OUT_OF_MEMORY);
    int id = -1;
    assert_int_equal(sscanf(sgrt_last_error(), "task %d failed", &id), 1);
    assert_true(id >= 0 && id < 64);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_area),
        cmocka_unit_test(test_triangle_boxes),
        cmocka_unit_test(test_triangle_boxes_refused),
        cmocka_unit_test(test_clip_outward),
        cmocka_unit_test(test_clip_cases),
        cmocka_unit_test(test_clamp),
        cmocka_unit_test(test_task_error_first_wins),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
