/* test_counters.c — the traversal statistics of `--stats` (docs/design.md
 * §6) are complete in every kernel: for every device structure,
 * single-ray and packet, on random and camera rays, every counter that the
 * structure has is non-zero and the stack traffic is exactly one entry per
 * push and one per pop, with the entry size of that kernel (single: node +
 * tn + tf = 12 bytes; packet: node + 16 tn + 16 tf = 132 bytes, BVH packet:
 * two node words + lane mask + 16 tn = 136 bytes; ILSG 40 and 164 bytes,
 * ILSG-Q 68 and 192, kernels/accel_ilsg.h). The hits of a statistics build equal those of a
 * timed build. Closest hit in every tier; the any-hit kernels' statistics
 * in the full tier (SGRT_TEST_TIER=full). */
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "sgrt/bench.h"
#include "cl/device_scene.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"
#include "support.h"

/** Stack entry bytes per push and per pop of each kernel kind. */
static uint64_t entry_bytes(sgrt_accel_type type, int packet)
{
    if (type == SGRT_ACCEL_BVH)
        return packet ? 136u : 12u;
    if (type == SGRT_ACCEL_ILSG) /* range, pivot, midpoint box (+ mask, 16 t): kernels/accel_ilsg.h */
        return packet ? 164u : 40u;
    if (type == SGRT_ACCEL_ILSG_Q) /* the ILSG's entry, the heap number and the decoded box */
        return packet ? 192u : 68u;
    return packet ? 132u : 12u; /* sg, sg-sah, lsg, lsg-sah, kd */
}

static void check_set(sgrt_context *ctx, const sgrt_scene *s, const sgrt_accel *accel, const sgrt_ray *rays,
                      uint32_t n, int occluded)
{
    uint32_t feat = occluded ? SGRT_FEATURE_ANY_HIT : 0u;
    sgrt_device_scene *plain = NULL, *stats = NULL;
    SGRT_ASSERT_OK(sgrt_test_device_scene(ctx, s, accel, feat, &plain));
    SGRT_ASSERT_OK(sgrt_test_device_scene(ctx, s, accel, feat | SGRT_FEATURE_STATS, &stats));
    for (int packet = 0; packet < 2; ++packet) {
        sgrt_hit *h0 = calloc(n, sizeof *h0), *h1 = calloc(n, sizeof *h1);
        uint32_t items = packet ? (n + 15) / 16 : n;
        sgrt_counters *c = calloc(items, sizeof *c);
        assert_true(h0 && h1 && c);
        sgrt_status st = sgrt_trace_device(plain, rays, n, packet, h0, NULL, NULL);
        if (st == SGRT_ERR_UNSUPPORTED) {
            free(h0), free(h1), free(c);
            continue;
        }
        SGRT_ASSERT_OK(st);
        SGRT_ASSERT_OK(sgrt_trace_device(stats, rays, n, packet, h1, c, NULL));
        for (uint32_t i = 0; i < n; ++i)
            if (h0[i].prim != h1[i].prim || (h0[i].prim != SGRT_NO_HIT && h0[i].t != h1[i].t))
                fail_msg("%s %s%s: ray %u: statistics build hit %u t=%g, timed build %u t=%g",
                         sgrt_accel_type_name(accel->type), occluded ? "any" : "closest", packet ? " packet" : "", i,
                         h1[i].prim, (double)h1[i].t, h0[i].prim, (double)h0[i].t);
        sgrt_bench_counters t = {0, 0, 0, 0, 0, 0, 0, 0};
        for (uint32_t i = 0; i < items; ++i) {
            t.pit += c[i].pit, t.tin += c[i].tin, t.tln += c[i].tln, t.push += c[i].push, t.pop += c[i].pop;
            t.stack_bytes += c[i].stack_bytes, t.node_bytes += c[i].node_bytes;
        }
        const char *name = sgrt_accel_type_name(accel->type);
        print_message("%-8s %-7s %-6s pit %llu tin %llu tln %llu push %llu pop %llu stack %llu B node %llu B\n", name,
                      occluded ? "any" : "closest", packet ? "packet" : "single", (unsigned long long)t.pit,
                      (unsigned long long)t.tin, (unsigned long long)t.tln, (unsigned long long)t.push,
                      (unsigned long long)t.pop, (unsigned long long)t.stack_bytes, (unsigned long long)t.node_bytes);
        if (!(t.pit > 0 && t.tin > 0 && t.tln > 0 && t.push > 0 && t.pop > 0 && t.node_bytes > 0))
            fail_msg("%s %s: a counter stayed 0", name, packet ? "packet" : "single");
        if (t.stack_bytes != entry_bytes(accel->type, packet) * (t.push + t.pop))
            fail_msg("%s %s: stack bytes %llu, expected %llu x (push %llu + pop %llu)", name,
                     packet ? "packet" : "single", (unsigned long long)t.stack_bytes,
                     (unsigned long long)entry_bytes(accel->type, packet), (unsigned long long)t.push,
                     (unsigned long long)t.pop);
        /* Every inner node and leaf visited reads at least its node words
         * (the ILSG has none: an inner node reads its pivot's three
         * coordinates, a leaf nothing but its triangles; the ILSG-Q also
         * its 16-byte record). */
        if (accel->type == SGRT_ACCEL_ILSG || accel->type == SGRT_ACCEL_ILSG_Q) {
            uint64_t per = accel->type == SGRT_ACCEL_ILSG ? 12u : 12u + SGRT_ILSGQ_RECORD_BYTES;
            if (t.node_bytes < per * t.tin)
                fail_msg("%s %s: node bytes %llu below %llu x tin = %llu", name, packet ? "packet" : "single",
                         (unsigned long long)t.node_bytes, (unsigned long long)per,
                         (unsigned long long)(per * t.tin));
        } else if (t.node_bytes < 8u * (t.tin + t.tln))
            fail_msg("%s %s: node bytes %llu below 8 x (tin + tln) = %llu", name, packet ? "packet" : "single",
                     (unsigned long long)t.node_bytes, (unsigned long long)(8u * (t.tin + t.tln)));
        free(h0), free(h1), free(c);
    }
    sgrt_device_scene_destroy(plain);
    sgrt_device_scene_destroy(stats);
}

static void test_counters_complete(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("random:2000", &s));
    const uint32_t w = 32, h = 32;
    sgrt_ray *cam = sgrt_test_camera_rays(s, w, h);
    sgrt_ray *rnd = sgrt_test_random_rays(s, 1024, 5);
    int tested = 0;
    for (sgrt_accel_type type = 1; type < SGRT_ACCEL_COUNT; ++type) {
        if (!sgrt_accel_type_available(type))
            continue;
        sgrt_accel_params p = sgrt_accel_default_params(type);
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, type, &p, &a));
        check_set(ctx, s, a, cam, w * h, 0);
        check_set(ctx, s, a, rnd, 1024, 0);
        if (sgrt_test_full_tier()) /* the any-hit statistics programs: one more per structure */
            check_set(ctx, s, a, rnd, 1024, 1);
        sgrt_accel_destroy(a);
        ++tested;
    }
    assert_true(tested >= 6);
    free(cam);
    free(rnd);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counters_complete),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
