/* programs.c — the kernel programs the default tier's kernel tests share,
 * built once before them (CTest fixture kernel_programs, CMakeLists.txt):
 * every row of the conformance table over the built-in scenes of its
 * cases and the grid of primitives on cell borders, closest and any hit,
 * and closest hit with the traversal counters (test_counters), with the
 * options sgrt_test_device_scene gives them (tests/support: the stack
 * rounded up to a power of two, at least SGRT_TEST_SHARED_STACK). The
 * binaries land in the kernel caches (SGRT_CACHE_DIR, and PoCL's), where
 * test_conformance, test_exact, test_counters and the structures' own tests
 * find them instead of each compiling the same programs, two at a time
 * under `ctest -j 2`.
 *
 *   sgrt_test_programs K N   builds the programs i with i % N == K of the
 *                            sorted distinct list (N processes share it)
 *
 * Full tier (SGRT_TEST_TIER=full): every test builds the stack its trees
 * need, so there is nothing to share: it says so and passes. No device:
 * skipped, or failed under SGRT_REQUIRE_DEVICE=1, as every kernel test. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/clock.h"
#include "accel/accel.h"
#include "cl/context.h"
#include "cl/device_scene.h"
#include "support.h"

static unsigned part, parts = 1;

#define MAX_PROGRAMS 256

typedef struct list {
    char *opt[MAX_PROGRAMS];
    unsigned n;
} list;

static void add(list *l, const char *opt)
{
    for (unsigned i = 0; i < l->n; ++i)
        if (strcmp(l->opt[i], opt) == 0)
            return;
    assert_true(l->n < MAX_PROGRAMS);
    l->opt[l->n] = strdup(opt);
    assert_non_null(l->opt[l->n]);
    l->n++;
}

static int cmp(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The options of every structure's programs over one scene. */
static void add_scene(const sgrt_context *ctx, list *l, const sgrt_scene *s)
{
    for (sgrt_accel_type type = 0; type < SGRT_ACCEL_COUNT; ++type) {
        if (!sgrt_accel_type_available(type))
            continue;
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, type, NULL, &a));
        const uint32_t features[3] = {0u, SGRT_FEATURE_ANY_HIT, SGRT_FEATURE_STATS};
        for (int f = 0; f < 3; ++f) {
            if (features[f] == SGRT_FEATURE_STATS && type == SGRT_ACCEL_BRUTE)
                continue; /* test_counters: the tree structures */
            char opt[512];
            SGRT_ASSERT_OK(sgrt_test_program_options(ctx, a, features[f], opt, sizeof opt));
            add(l, opt);
        }
        sgrt_accel_destroy(a);
    }
}

static void test_shared_programs_build(void **state)
{
    (void)state;
    if (sgrt_test_full_tier()) {
        print_message("full tier: every kernel test builds the stack its trees need; no shared programs\n");
        return;
    }
    sgrt_context *ctx = sgrt_test_context();
    /* The built-in scenes of test_conformance's cases (its builtin_scenes
     * table, the axis and watertight cases) and test_exact's. */
    const char *names[] = {"cornell", "random:300", "random:2000", "one-triangle", "empty", "plane-grid",
                           "teapot-in-stadium", "sphere:3", "sphere:2", "point", "needles", "huge", "tiny",
                           "cube", "random:1000"};
    list l = {{NULL}, 0};
    double t0 = sgrt_clock_seconds();
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        add_scene(ctx, &l, s);
        sgrt_scene_destroy(s);
    }
    sgrt_scene *grid = sgrt_test_grid_scene(16);
    add_scene(ctx, &l, grid);
    sgrt_scene_destroy(grid);
    qsort(l.opt, l.n, sizeof l.opt[0], cmp);
    double t1 = sgrt_clock_seconds();
    unsigned built = 0, compiled = 0;
    for (unsigned i = part; i < l.n; i += parts) {
        cl_program p = NULL;
        SGRT_ASSERT_OK(sgrt_program_get(ctx, l.opt[i], &p));
        print_message("%-70s %s %.2f s\n", l.opt[i], ctx->last_build_cached ? "cached" : "compiled",
                      ctx->last_build_seconds);
        built++;
        compiled += ctx->last_build_cached == 0;
    }
    print_message("%u of %u shared programs (part %u of %u), %u compiled, in %.1f s (%.1f s building the trees)\n",
                  built, l.n, part + 1, parts, compiled, sgrt_clock_seconds() - t0, t1 - t0);
    for (unsigned i = 0; i < l.n; ++i)
        free(l.opt[i]);
}

int main(int argc, char **argv)
{
    if (argc == 3) {
        part = (unsigned)strtoul(argv[1], NULL, 10);
        parts = (unsigned)strtoul(argv[2], NULL, 10);
    }
    if (parts == 0 || part >= parts) {
        fprintf(stderr, "usage: sgrt_test_programs K N (0 <= K < N)\n");
        return 2;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_programs_build),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
