/* test_bench_check.c — the oracle check that `sgrt bench` runs before it
 * times a structure (host/bench/check.c): the oracle's answers are computed
 * once per ray set (sgrt_bench_reference_make) and every structure's hits
 * are compared with them (sgrt_bench_check). Host only: the "structure"
 * here is the oracle itself, then deliberately wrong copies of its hits. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "reference/oracle.h"
#include "bench/bench_internal.h"
#include "scene/scene.h"
#include "support.h"

/** Hits of every ray from the oracle itself (a correct structure). */
static sgrt_hit *oracle_hits(const sgrt_scene *s, const sgrt_ray *rays, uint32_t n, int occluded)
{
    sgrt_hit *h = calloc(n, sizeof *h);
    assert_non_null(h);
    for (uint32_t i = 0; i < n; ++i) {
        if (occluded) {
            if (!sgrt_oracle_any(s, &rays[i], &h[i]))
                h[i].prim = SGRT_NO_HIT;
        } else {
            sgrt_oracle_closest(s, &rays[i], &h[i]);
        }
    }
    return h;
}

static void test_reference_samples_spread_and_clamped(void **state)
{
    (void)state;
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:200", &s));
    sgrt_ray *rays = sgrt_test_random_rays(s, 1000, 7);
    sgrt_bench_reference ref;
    SGRT_ASSERT_OK(sgrt_bench_reference_make(s, rays, 1000, 0, 64, &ref));
    assert_int_equal(ref.samples, 64);
    assert_int_equal(ref.index[0], 0);
    for (uint32_t k = 1; k < ref.samples; ++k)
        assert_true(ref.index[k] > ref.index[k - 1] && ref.index[k] < 1000);
    sgrt_bench_reference_free(&ref);
    /* More samples than rays: every ray once. */
    SGRT_ASSERT_OK(sgrt_bench_reference_make(s, rays, 10, 0, 256, &ref));
    assert_int_equal(ref.samples, 10);
    for (uint32_t k = 0; k < 10; ++k)
        assert_int_equal(ref.index[k], k);
    sgrt_bench_reference_free(&ref);
    /* --check 0: nothing checked, nothing allocated. */
    SGRT_ASSERT_OK(sgrt_bench_reference_make(s, rays, 1000, 0, 0, &ref));
    assert_int_equal(ref.samples, 0);
    assert_null(ref.index);
    sgrt_bench_reference_free(&ref);
    free(rays);
    sgrt_scene_destroy(s);
}

/** A correct set passes; each kind of wrong answer on a sampled ray is
 *  counted and described; a wrong answer on an unsampled ray is not seen. */
static void check_mode(int occluded)
{
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:300", &s));
    const uint32_t n = 512, samples = 128;
    sgrt_ray *rays = sgrt_test_random_rays(s, n, 11 + (uint64_t)occluded);
    sgrt_hit *hits = oracle_hits(s, rays, n, occluded);
    sgrt_bench_reference ref;
    SGRT_ASSERT_OK(sgrt_bench_reference_make(s, rays, n, occluded, samples, &ref));
    char why[256];
    assert_int_equal(sgrt_bench_check(s, rays, hits, &ref, why, sizeof why), 0);
    assert_string_equal(why, "");

    /* Find a sampled ray that hits and one that misses. */
    uint32_t hit_i = n, miss_i = n;
    for (uint32_t k = 0; k < ref.samples; ++k) {
        uint32_t i = ref.index[k];
        if (hits[i].prim != SGRT_NO_HIT && hit_i == n)
            hit_i = i;
        if (hits[i].prim == SGRT_NO_HIT && miss_i == n)
            miss_i = i;
    }
    assert_true(hit_i < n && miss_i < n);

    /* A false miss. */
    sgrt_hit keep = hits[hit_i];
    hits[hit_i].prim = SGRT_NO_HIT;
    hits[hit_i].t = INFINITY;
    assert_int_equal(sgrt_bench_check(s, rays, hits, &ref, why, sizeof why), 1);
    assert_non_null(strstr(why, "got miss"));
    hits[hit_i] = keep;
    /* A false hit. */
    sgrt_hit keep_miss = hits[miss_i];
    hits[miss_i].prim = 0;
    hits[miss_i].t = 1.0f;
    assert_int_equal(sgrt_bench_check(s, rays, hits, &ref, why, sizeof why), 1);
    assert_non_null(strstr(why, "oracle miss"));
    hits[miss_i] = keep_miss;
    /* A wrong distance: counts for closest hit only (any hit asks occlusion). */
    hits[hit_i].t = keep.t * 1.5f + 1.0f;
    assert_int_equal(sgrt_bench_check(s, rays, hits, &ref, why, sizeof why), occluded ? 0u : 1u);
    hits[hit_i] = keep;
    assert_int_equal(sgrt_bench_check(s, rays, hits, &ref, why, sizeof why), 0);

    /* A ray between two samples is not checked. */
    uint32_t unsampled = ref.index[1] - 1;
    assert_true(unsampled > ref.index[0]);
    hits[unsampled].prim = hits[unsampled].prim == SGRT_NO_HIT ? 0 : SGRT_NO_HIT;
    assert_int_equal(sgrt_bench_check(s, rays, hits, &ref, why, sizeof why), 0);

    sgrt_bench_reference_free(&ref);
    free(hits);
    free(rays);
    sgrt_scene_destroy(s);
}

static void test_check_closest(void **state)
{
    (void)state;
    check_mode(0);
}

static void test_check_any(void **state)
{
    (void)state;
    check_mode(1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reference_samples_spread_and_clamped),
        cmocka_unit_test(test_check_closest),
        cmocka_unit_test(test_check_any),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
