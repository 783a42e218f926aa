/* test_ilsg.c — what is particular to the Implicit Loose Splitted Grid
 * traversal kernels, ilsg and ilsg-q (the cases every structure runs,
 * built-in scenes against the oracle and the brute-force kernel, packet
 * equals single and the head among them, are in test_conformance.c): leaf
 * sizes and size classes (one class; many classes of a small ratio); rays
 * along the axes exactly on the recovered split planes and loose box faces
 * (ilsg-q: and on the faces of the decoded boxes) (+0.0 and -0.0
 * components); the deepest class tree (leaf 1, the stack sized from it);
 * far coordinates. Hit for hit against the brute-force kernel (the same
 * float triangle test, single-ray and packet, closest and any hit). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "scene/scene.h"
#include "support.h"

/* Leaf sizes, one class, many classes of a small ratio: random rays
 * against the oracle and the brute-force kernel. */
/** Both structures of the family. */
static const sgrt_accel_type types[2] = {SGRT_ACCEL_ILSG, SGRT_ACCEL_ILSG_Q};

static void test_parameters(void **state)
{
    (void)state;
    sgrt_accel_params ps[4] = {{1, 0, 1, 0, 0, 4.0f, 0, 0}, {8, 0, 2, 0, 0, 1.25f, 0, 0},
                               {4, 0, 64, 0, 0, 2.0f, 0, 0}, {3, 0, 5, 0, 0, 100.0f, 0, 0}};
    for (int ty = 0; ty < 2; ++ty)
        sgrt_test_check_params(types[ty], ps, 4, 1);
}

/* The recovered planes of the implicit tree, in host floats as the kernel
 * recovers them: split positions and loose box faces of every inner node. */
typedef struct planes {
    float coord[96];
    uint32_t axis[96];
    uint32_t n;
    const sgrt_uint4 *rec; /**< ilsg-q: the class's records (NULL: ilsg) */
} planes;

static void collect(planes *pl, const sgrt_scene *s, const uint32_t *order, uint32_t leaf, const float r[3],
                    uint32_t b, uint32_t e, const float lo[3], const float hi[3], uint64_t h, const float flo[3],
                    const float fhi[3])
{
    if (e - b <= leaf || pl->n + 9 > 96)
        return;
    uint32_t m = b + sgrt_ilsg_left(e - b, leaf);
    uint32_t a = sgrt_ilsg_axis(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    const uint32_t *vi = &s->indices[3 * (size_t)order[m]];
    float sp = sgrt_ilsg_mid(s->vertices[3 * (size_t)vi[0] + a], s->vertices[3 * (size_t)vi[1] + a],
                             s->vertices[3 * (size_t)vi[2] + a]);
    pl->axis[pl->n] = a, pl->coord[pl->n++] = sp;
    pl->axis[pl->n] = a, pl->coord[pl->n++] = sp + r[a];
    pl->axis[pl->n] = a, pl->coord[pl->n++] = sp - r[a];
    /* ilsg-q: the children's decoded boxes (frames of their records), the
     * faces of both along the split axis and the next one */
    float dlo[2][3], dhi[2][3];
    for (uint32_t c = 0; c < 2; ++c)
        for (uint32_t k = 0; k < 3; ++k) {
            dlo[c][k] = flo[k], dhi[c][k] = fhi[k];
            if (pl->rec)
                sgrt_ilsgq_bounds(flo[k], fhi[k], pl->rec[h], c, k, &dlo[c][k], &dhi[c][k]);
        }
    for (uint32_t c = 0; pl->rec && c < 2; ++c)
        for (uint32_t k = a; k < a + 2u; k += 1u)
            pl->axis[pl->n] = k % 3u, pl->coord[pl->n++] = c ? dhi[c][k % 3u] : dlo[c][k % 3u];
    float lhi[3] = {hi[0], hi[1], hi[2]}, rlo[3] = {lo[0], lo[1], lo[2]};
    lhi[a] = sp;
    rlo[a] = sp;
    collect(pl, s, order, leaf, r, b, m, lo, lhi, 2u * h + 1u, dlo[0], dhi[0]);
    collect(pl, s, order, leaf, r, m + 1u, e, rlo, hi, 2u * h + 2u, dlo[1], dhi[1]);
}

/* Rays along the axes lying exactly on recovered split planes and loose
 * faces, +0.0 / -0.0 in the other components, from inside and outside. */
static void check_axis_rays(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel_type type,
                            const sgrt_accel_params *p)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, p, &a));
    const sgrt_ilsg_class *cls = a->buffers[0].data;
    planes pl;
    memset(&pl, 0, sizeof pl);
    uint32_t ncls = (uint32_t)(a->buffers[0].bytes / sizeof *cls);
    for (uint32_t k = 0; k < ncls; ++k) {
        float lo[3] = {cls[k].lo.x, cls[k].lo.y, cls[k].lo.z}, hi[3] = {cls[k].hi.x, cls[k].hi.y, cls[k].hi.z};
        float r[3] = {cls[k].reach.x, cls[k].reach.y, cls[k].reach.z};
        uint32_t base;
        memcpy(&base, &cls[k].lo.w, sizeof base);
        pl.rec = type == SGRT_ACCEL_ILSG_Q ? (const sgrt_uint4 *)a->buffers[1].data + base : NULL;
        float flo[3] = {lo[0] - r[0], lo[1] - r[1], lo[2] - r[2]}, fhi[3] = {hi[0] + r[0], hi[1] + r[1], hi[2] + r[2]};
        collect(&pl, s, a->tri_order, cls[k].range.w, r, cls[k].range.x, cls[k].range.x + cls[k].range.y, lo, hi,
                0u, flo, fhi);
    }
    uint32_t n = 0;
    sgrt_ray *rays = sgrt_test_plane_rays(s, pl.coord, pl.axis, pl.n, &n);
    if (n)
        sgrt_test_check_vs_brute(ctx, s, a, rays, n, 0);
    sgrt_accel_destroy(a);
    free(rays);
}

static void test_axis_parallel_on_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    const char *names[] = {"cornell", "plane-grid", "cube", "random:1000", "teapot-in-stadium"};
    sgrt_accel_params leaf1 = {0};
    leaf1.leaf_size = 1;
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        for (int ty = 0; ty < 2; ++ty) {
            check_axis_rays(ctx, s, types[ty], NULL);
            check_axis_rays(ctx, s, types[ty], &leaf1);
        }
        sgrt_scene_destroy(s);
    }
}

/* The deepest class tree the builder makes (leaf 1, one class: depth
 * log2 n, the stack sized from it) over the teapot in a stadium, camera
 * and random rays against the brute force with exactly that stack. */
static void test_deepest_tree(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_builtin("teapot-in-stadium");
    sgrt_ray *cam = sgrt_test_camera_rays(s, 64, 48);
    sgrt_ray *rnd = sgrt_test_random_rays(s, 1024, 4);
    sgrt_accel_params deep = {0};
    deep.leaf_size = 1;
    deep.resolution = 1;
    for (int ty = 0; ty < 2; ++ty) {
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(s, types[ty], &deep, &a));
        assert_int_equal(a->info.stack_size, sgrt_ilsg_depth(s->num_triangles, 1));
        print_message("%s teapot-in-stadium leaf 1: depth %u, stack %u\n", sgrt_accel_type_name(types[ty]),
                      a->info.max_depth, a->info.stack_size);
        /* the stack the tree needs: this is the check of the bound */
        sgrt_test_check_vs_brute(ctx, s, a, cam, 64 * 48, SGRT_TEST_EXACT_STACK);
        sgrt_test_check_vs_brute(ctx, s, a, rnd, 1024, SGRT_TEST_EXACT_STACK);
        sgrt_accel_destroy(a);
    }
    free(cam);
    free(rnd);
    sgrt_scene_destroy(s);
}

/* Coordinates around 3e7 (rounding of the loose bounds, host/accel/ilsg.c). */
static void test_far_coordinates(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_builtin("random:2000");
    for (uint32_t i = 0; i < 3 * s->num_vertices; ++i)
        s->vertices[i] = s->vertices[i] * 1e-3f + 3.0e7f;
    sgrt_ray *rnd = sgrt_test_random_rays(s, 512, 8);
    for (int ty = 0; ty < 2; ++ty)
        sgrt_test_build_vs_brute(ctx, s, types[ty], NULL, rnd, 512, 0);
    free(rnd);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parameters),   cmocka_unit_test(test_axis_parallel_on_planes),
        cmocka_unit_test(test_deepest_tree), cmocka_unit_test(test_far_coordinates),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
