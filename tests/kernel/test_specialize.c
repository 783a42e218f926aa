/* test_specialize.c — "leave out what the scene does not need"
 * (docs/design.md §4):
 * for scene and mode combinations the build options and the uploaded
 * buffers are exactly the expected ones, and a specialised build gives the
 * same result as a generic one (every shading feature compiled in). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "cl/device_scene.h"
#include "cl/trace_internal.h"
#include "support.h"

static sgrt_context *open_ctx(int generic)
{
    sgrt_context_options o = {0};
    sgrt_context *ctx = NULL;
    o.device = getenv("SGRT_TEST_DEVICE");
    o.generic = generic;
    return sgrt_context_create(&o, &ctx) == SGRT_OK ? ctx : NULL;
}

static void buffer_names(const sgrt_device_scene *ds, char *out, size_t cap)
{
    out[0] = '\0';
    for (unsigned b = 0; b < ds->num_buffers; ++b) {
        strncat(out, ds->buffers[b].name, cap - strlen(out) - 2);
        strcat(out, ",");
    }
}

/* Expected option masks and buffers, specialised and generic. */
static void test_options_and_buffers(void **state)
{
    (void)state;
    sgrt_context *spec = open_ctx(0), *gen = open_ctx(1);
    sgrt_test_need_device(spec);
    sgrt_test_need_device(gen);
    struct {
        const char *scene;
        int any_hit;
        uint32_t features;
        const char *buffers;
    } cases[] = {
        /* one material, one light: no material buffer */
        {"one-triangle", 0, SGRT_FEATURE_POINT_LIGHTS, "triangles,lights,"},
        {"one-triangle", 1, SGRT_FEATURE_POINT_LIGHTS | SGRT_FEATURE_ANY_HIT, "triangles,lights,"},
        /* several materials and an emitter */
        {"cornell", 0, SGRT_FEATURE_POINT_LIGHTS | SGRT_FEATURE_MATERIALS | SGRT_FEATURE_EMITTERS,
         "triangles,materials,tri_material,lights,"},
        /* an empty scene still has a (dummy) triangle buffer */
        {"empty", 0, SGRT_FEATURE_POINT_LIGHTS, "triangles,lights,"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        sgrt_scene *s = NULL;
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_scene_builtin(cases[i].scene, &s));
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
        uint32_t f = sgrt_scene_shading_features(s) | (cases[i].any_hit ? SGRT_FEATURE_ANY_HIT : 0u);
        for (int g = 0; g < 2; ++g) {
            sgrt_device_scene *ds = NULL;
            SGRT_ASSERT_OK(sgrt_device_scene_create(g ? gen : spec, s, a, f, &ds));
            uint32_t want = g ? (cases[i].features | SGRT_FEATURE_GENERIC_SET) : cases[i].features;
            char expect[64], names[256];
            snprintf(expect, sizeof expect, "-DSGRT_FEATURES=0x%xu ", want);
            if (!strstr(ds->options, expect))
                fail_msg("%s%s: options '%s' lack '%s'", cases[i].scene, g ? " generic" : "", ds->options, expect);
            assert_int_equal(ds->features, want);
            /* The generic stack is sized for the deepest tree any builder accepts. */
            if (g)
                assert_non_null(strstr(ds->options, "-DSGRT_STACK_SIZE=64"));
            else
                assert_non_null(strstr(ds->options, "-DSGRT_STACK_SIZE=1"));
            buffer_names(ds, names, sizeof names);
            const char *want_buffers = g ? "triangles,materials,tri_material,lights," : cases[i].buffers;
            if (strcmp(names, want_buffers))
                fail_msg("%s%s: buffers %s, expected %s", cases[i].scene, g ? " generic" : "", names, want_buffers);
            sgrt_device_scene_destroy(ds);
        }
        sgrt_accel_destroy(a);
        sgrt_scene_destroy(s);
    }
    sgrt_context_destroy(spec);
    sgrt_context_destroy(gen);
}

/* Specialised and generic builds give bit-identical images and hits. */
static void test_same_results(void **state)
{
    (void)state;
    sgrt_context *spec = open_ctx(0), *gen = open_ctx(1);
    sgrt_test_need_device(spec);
    sgrt_test_need_device(gen);
    const char *scenes[] = {"cornell", "one-triangle", "random:200"};
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; ++i) {
        sgrt_scene *s = NULL;
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_scene_builtin(scenes[i], &s));
        SGRT_ASSERT_OK(sgrt_scene_set_size(s, 48, 32));
        SGRT_ASSERT_OK(sgrt_accel_build(s, SGRT_ACCEL_BRUTE, NULL, &a));
        sgrt_image *i1 = NULL, *i2 = NULL;
        sgrt_render_options ro = {.mode = SGRT_MODE_RAYCAST};
        SGRT_ASSERT_OK(sgrt_render(spec, s, a, &ro, &i1));
        SGRT_ASSERT_OK(sgrt_render(gen, s, a, &ro, &i2));
        assert_memory_equal(i1->rgba, i2->rgba, 48 * 32 * 4 * sizeof(float));
        sgrt_image_destroy(i1);
        sgrt_image_destroy(i2);
        uint32_t n = 256;
        sgrt_ray *rays = sgrt_test_random_rays(s, n, 3);
        sgrt_hit *h1 = calloc(n, sizeof *h1), *h2 = calloc(n, sizeof *h2);
        for (int occluded = 0; occluded < 2; ++occluded) {
            sgrt_device_scene *d1 = NULL, *d2 = NULL;
            uint32_t f = occluded ? SGRT_FEATURE_ANY_HIT : 0u;
            SGRT_ASSERT_OK(sgrt_device_scene_create(spec, s, a, f, &d1));
            SGRT_ASSERT_OK(sgrt_device_scene_create(gen, s, a, f, &d2));
            SGRT_ASSERT_OK(sgrt_trace_device(d1, rays, n, 0, h1, NULL, NULL));
            SGRT_ASSERT_OK(sgrt_trace_device(d2, rays, n, 0, h2, NULL, NULL));
            assert_memory_equal(h1, h2, n * sizeof *h1);
            sgrt_device_scene_destroy(d1);
            sgrt_device_scene_destroy(d2);
        }
        free(h1);
        free(h2);
        free(rays);
        sgrt_accel_destroy(a);
        sgrt_scene_destroy(s);
    }
    sgrt_context_destroy(spec);
    sgrt_context_destroy(gen);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_options_and_buffers),
        cmocka_unit_test(test_same_results),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
