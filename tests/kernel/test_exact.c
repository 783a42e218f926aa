/* test_exact.c — the triangle test decides as exact arithmetic does on the
 * same float rays and vertices (kernels/intersect.h, docs/exactness.md):
 * far telephoto cameras, far origins, rays aimed at edges and vertices,
 * short diffuse rays between large triangles away from the origin. Every
 * structure, single-ray and packet kernel, closest and any hit, against
 * the double-precision host oracle:
 *   - closest hit: hit or miss as the oracle; t within the oracle's
 *     tolerance (sgrt_oracle_t_tolerance); no oracle hit with every
 *     barycentric >= 1e-3 missed or reported farther; t within 1e-5
 *     relative wherever the oracle's triangle is hit at |cos| >= 1e-3;
 *     the packet kernel's hits equal the single-ray kernel's;
 *   - any hit: occluded with tmax just beyond the oracle's t, not occluded
 *     with tmax just before it (nothing lies nearer), at |cos| >= 1e-3.
 * The programs are built generic (stack for the deepest tree) in the full
 * tier, so that the three scenes share one program per structure and mode;
 * in the default tier they are the programs every kernel test shares
 * (sgrt_test_device_scene, tests/support). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "cl/trace_internal.h"
#include "exact_rays.h"
#include "scene/scene.h"
#include "support.h"

/** Rays of one scene with their names (for the messages). */
typedef struct xset {
    sgrt_ray *rays;
    uint32_t n, cap;
    struct {
        const char *name;
        uint32_t first, count;
    } part[8];
    int parts;
} xset;

static void xs_add(xset *x, const char *name, sgrt_ray *rays, uint32_t n)
{
    assert_non_null(rays);
    assert_true(x->parts < 8);
    if (x->n + n > x->cap) {
        x->cap = 2 * (x->n + n);
        x->rays = realloc(x->rays, x->cap * sizeof *x->rays);
        assert_non_null(x->rays);
    }
    memcpy(x->rays + x->n, rays, n * sizeof *rays);
    x->part[x->parts].name = name;
    x->part[x->parts].first = x->n;
    x->part[x->parts].count = n;
    x->parts++;
    x->n += n;
    free(rays);
}

static const char *xs_part(const xset *x, uint32_t i)
{
    for (int p = 0; p < x->parts; ++p)
        if (i >= x->part[p].first && i < x->part[p].first + x->part[p].count)
            return x->part[p].name;
    return "?";
}

static void report_ray(const char *what, const xset *x, uint32_t i, const sgrt_hit *ref, const sgrt_hit *got)
{
    const sgrt_ray *r = &x->rays[i];
    print_error("%s, %s ray %u (o %.9g %.9g %.9g d %.9g %.9g %.9g): got prim %u t=%.9g, oracle prim %u t=%.9g\n",
                what, xs_part(x, i), i, (double)r->ox, (double)r->oy, (double)r->oz, (double)r->dx, (double)r->dy,
                (double)r->dz, got[i].prim, (double)got[i].t, ref[i].prim, (double)ref[i].t);
}

/* Any hit: for every oracle hit at |cos| >= 1e-3, a ray ending just beyond
 * the hit (must be occluded) and one ending just before it (must not). */
static uint32_t any_hit_rays(const sgrt_scene *s, const xset *x, const sgrt_hit *ref, sgrt_ray *out, uint8_t *want)
{
    uint32_t n = 0;
    for (uint32_t i = 0; i < x->n; ++i) {
        if (ref[i].prim == SGRT_NO_HIT)
            continue;
        double mb, cs;
        sgrt_xr_hit_shape(s, &x->rays[i], &ref[i], &mb, &cs);
        if (cs < 1e-3)
            continue;
        out[n] = x->rays[i];
        out[n].tmax = (float)((double)ref[i].t * (1.0 + 0x1p-12));
        want[n++] = 1;
        out[n] = x->rays[i];
        out[n].tmax = (float)((double)ref[i].t * (1.0 - 0x1p-12));
        want[n++] = 0;
    }
    return n;
}

static void run_set(const char *scene_name, const sgrt_scene *s, const xset *x)
{
    sgrt_context *ctx = sgrt_test_context();
    assert_non_null(ctx);
    /* Full tier: generic programs (every feature, a stack of at least 64),
     * one per structure and mode for the three scenes; default tier: the
     * programs every kernel test shares (sgrt_test_device_scene). */
    int full = sgrt_test_full_tier(), was_generic = ctx->generic;
    ctx->generic = full;
    assert_int_equal(sgrt_scene_validate(s, scene_name), SGRT_OK);
    sgrt_hit *ref = sgrt_xr_oracle(s, x->rays, x->n);
    sgrt_hit *got[2] = {calloc(x->n, sizeof(sgrt_hit)), calloc(x->n, sizeof(sgrt_hit))};
    sgrt_ray *arays = malloc(2 * x->n * sizeof *arays);
    uint8_t *want = malloc(2 * x->n);
    sgrt_hit *ahits = malloc(2 * x->n * sizeof *ahits);
    assert_true(ref && got[0] && got[1] && arays && want && ahits);
    uint32_t na = any_hit_rays(s, x, ref, arays, want), bad = 0;
    for (sgrt_accel_type type = 0; type < SGRT_ACCEL_COUNT; ++type) {
        if (!sgrt_accel_type_available(type))
            continue;
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, type, NULL, &a));
        const char *an = sgrt_accel_type_name(type);
        sgrt_device_scene *ds = NULL, *dsa = NULL;
        SGRT_ASSERT_OK(full ? sgrt_device_scene_create(ctx, s, a, 0u, &ds) : sgrt_test_device_scene(ctx, s, a, 0u, &ds));
        SGRT_ASSERT_OK(full ? sgrt_device_scene_create(ctx, s, a, SGRT_FEATURE_ANY_HIT, &dsa)
                            : sgrt_test_device_scene(ctx, s, a, SGRT_FEATURE_ANY_HIT, &dsa));
        for (int packet = 0; packet < 2; ++packet) {
            sgrt_status st = sgrt_trace_device(ds, x->rays, x->n, packet, got[packet], NULL, NULL);
            if (st == SGRT_ERR_UNSUPPORTED && packet) {
                sgrt_clear_error();
                memcpy(got[1], got[0], x->n * sizeof(sgrt_hit));
                continue;
            }
            SGRT_ASSERT_OK(st);
            char what[96];
            snprintf(what, sizeof what, "%s: %s%s closest", scene_name, an, packet ? " packet" : "");
            for (int p = 0; p < x->parts; ++p) {
                sgrt_xr_tally tl;
                uint32_t f = x->part[p].first;
                sgrt_xr_compare(s, x->rays + f, ref + f, got[packet] + f, x->part[p].count, &tl);
                if (tl.differ || tl.interior_lost || tl.t_bad) {
                    print_error("%s, %s: %u of %u differ from the oracle, %u of %u interior hits lost, %u of %u t "
                                "beyond 1e-5 (worst %.3g)\n",
                                what, x->part[p].name, tl.differ, tl.rays, tl.interior_lost, tl.interior, tl.t_bad,
                                tl.t_checked, tl.t_worst);
                    report_ray(what, x, f + tl.first_bad, ref, got[packet]);
                    bad++;
                }
            }
            st = sgrt_trace_device(dsa, arays, na, packet, ahits, NULL, NULL);
            SGRT_ASSERT_OK(st);
            uint32_t abad = 0;
            for (uint32_t i = 0; i < na; ++i)
                if ((ahits[i].prim != SGRT_NO_HIT) != want[i] && abad++ == 0)
                    print_error("%s: %s%s any hit: ray (tmax %.9g) %s, expected %s\n", scene_name, an,
                                packet ? " packet" : "", (double)arays[i].tmax,
                                ahits[i].prim != SGRT_NO_HIT ? "occluded" : "not occluded",
                                want[i] ? "occluded" : "not occluded");
            if (abad) {
                print_error("%s: %s%s any hit: %u of %u wrong\n", scene_name, an, packet ? " packet" : "", abad, na);
                bad++;
            }
        }
        /* The same t (at a shared edge either triangle may be reported). */
        for (uint32_t i = 0; i < x->n; ++i)
            if (memcmp(&got[0][i].t, &got[1][i].t, sizeof(float)) != 0) {
                print_error("%s: %s packet differs from single ray at ray %u (%s): prim %u t %.9g, packet prim %u t "
                            "%.9g\n",
                            scene_name, an, i, xs_part(x, i), got[0][i].prim, (double)got[0][i].t, got[1][i].prim,
                            (double)got[1][i].t);
                bad++;
                break;
            }
        sgrt_device_scene_destroy(ds);
        sgrt_device_scene_destroy(dsa);
        sgrt_accel_destroy(a);
    }
    print_message("%s: %u rays, %u any-hit rays\n", scene_name, x->n, na);
    ctx->generic = was_generic;
    free(ref);
    free(got[0]);
    free(got[1]);
    free(arays);
    free(want);
    free(ahits);
    if (bad)
        fail_msg("%s: %u failed checks (first rays above)", scene_name, bad);
}

/* A closed icosphere (1280 triangles, radius 1): telephoto cameras at 1e3,
 * 1e4 and 1e5 scene diameters, random rays from origins 1e4 diameters
 * away, rays aimed at vertices and edge midpoints from 10 and 1e3
 * diameters. */
static void test_far_and_edges_on_a_closed_mesh(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("sphere:3", &s));
    xset x = {0};
    xs_add(&x, "telephoto 1e3", sgrt_xr_telephoto(s, 1e3, 0.0, 32, 24), 32 * 24);
    xs_add(&x, "telephoto 1e4", sgrt_xr_telephoto(s, 1e4, 0.0, 32, 24), 32 * 24);
    xs_add(&x, "telephoto 1e5", sgrt_xr_telephoto(s, 1e5, 0.0, 32, 24), 32 * 24);
    xs_add(&x, "far origins 1e4", sgrt_xr_far_origins(s, 1e4, 1024, 7), 1024);
    xs_add(&x, "edges from 10", sgrt_xr_edge_rays(s, 0, s->num_triangles, 20.0, 0, 1024, 11), 1024);
    xs_add(&x, "edges from 1e3", sgrt_xr_edge_rays(s, 0, s->num_triangles, 2e3, 0, 1024, 13), 1024);
    run_set("sphere:3", s, &x);
    free(x.rays);
    sgrt_scene_destroy(s);
}

/* The torus of teapot-in-stadium (20,000 triangles about 1 unit across in
 * a 1000 x 250 x 1000 closed room): rays aimed at its vertices and edges
 * from up to 300 and from 3 units away inside the room. */
static void test_teapot_in_stadium_edges(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("teapot-in-stadium", &s));
    xset x = {0};
    xs_add(&x, "torus edges from 300", sgrt_xr_edge_rays(s, 12, s->num_triangles - 12, 300.0, 1, 2048, 17), 2048);
    xs_add(&x, "torus edges from 3", sgrt_xr_edge_rays(s, 12, s->num_triangles - 12, 3.0, 1, 1024, 19), 1024);
    run_set("teapot-in-stadium", s, &x);
    free(x.rays);
    sgrt_scene_destroy(s);
}

/* Short diffuse rays from points on large triangles to nearby large
 * triangles, at coordinates of about 1000 (sgrt_xr_room_scene). */
static void test_short_rays_between_large_triangles(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    sgrt_scene *s = sgrt_xr_room_scene();
    assert_non_null(s);
    xset x = {0};
    uint32_t n = 0;
    sgrt_ray *r = sgrt_xr_diffuse(s, 0.0, 4096, 23, &n);
    assert_int_equal(n, 4096);
    xs_add(&x, "diffuse", r, n);
    run_set("room", s, &x);
    free(x.rays);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_far_and_edges_on_a_closed_mesh),
        cmocka_unit_test(test_teapot_in_stadium_edges),
        cmocka_unit_test(test_short_rays_between_large_triangles),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
