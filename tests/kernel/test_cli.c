/* test_cli.c — the sgrt command end to end: help texts, render writes a
 * valid EXR and PNG, trace agrees with the host oracle through the files of
 * docs/design.md §5, info, and bad input gets a non-zero exit, a message naming
 * the problem, and no output file. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "reference/oracle.h"
#include "scene/scene.h"
#include "support.h"
#include "util/rayfile.h"

static char out[1 << 16];

static int run(const char *args)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "'%s' %s", SGRT_CLI, args);
    return sgrt_test_run(cmd, out, sizeof out);
}

static void expect(const char *args, int status, const char *needle)
{
    int st = run(args);
    if (st != status || (needle && !strstr(out, needle)))
        fail_msg("sgrt %s: exit %d (want %d), output:\n%s\n(want '%s')", args, st, status, out, needle ? needle : "");
}

static void test_help(void **state)
{
    (void)state;
    expect("--help", 0, "render");
    expect("render --help", 0, "--accel");
    expect("trace --help", 0, "SGHITS1");
    expect("info --help", 0, "--devices");
    expect("", 2, "usage");
    expect("frobnicate", 2, "unknown command 'frobnicate'");
    expect("render --frob", 2, "unknown option '--frob'");
    expect("render --builtin cornell --width -5", 2, "--width: '-5'");
    expect("render --builtin cornell --accel nope", 1, "unknown accel 'nope'");
    /* --checkpoint belongs to MPI runs (docs/mpi.md); a plain run refuses it. */
    expect("render --builtin cornell --mode pathtrace --checkpoint 5", 2, "--checkpoint: only under mpirun");
}

static void test_render_writes_images(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    char args[2048], exr[1024], png[1024];
    snprintf(exr, sizeof exr, "%s/c.exr", sgrt_test_tmpdir());
    snprintf(png, sizeof png, "%s/c.png", sgrt_test_tmpdir());
    snprintf(args, sizeof args, "render --builtin cornell --width 64 --height 48 -o '%s'", exr);
    expect(args, 0, "wrote");
    sgrt_image *img = NULL;
    SGRT_ASSERT_OK(sgrt_image_read_exr(exr, &img));
    assert_int_equal(img->width, 64);
    assert_int_equal(img->height, 48);
    /* The centre of the Cornell box is lit and finite. */
    float *c = &img->rgba[4 * (24 * 64 + 32)];
    assert_true(c[0] > 0.01f && isfinite(c[0]) && c[3] == 1.0f);
    sgrt_image_destroy(img);
    assert_int_equal(access(png, R_OK), 0);
}

static void test_bad_input_leaves_no_output(void **state)
{
    (void)state;
    char args[2048], exr[1024];
    snprintf(exr, sizeof exr, "%s/bad.exr", sgrt_test_tmpdir());
    const char *bad = sgrt_test_write_text("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
    snprintf(args, sizeof args, "render '%s' -o '%s'", bad, exr);
    expect(args, 1, "bad.obj:4");
    assert_int_not_equal(access(exr, F_OK), 0);
    snprintf(args, sizeof args, "render /nonexistent/scene.obj -o '%s'", exr);
    expect(args, 1, "/nonexistent/scene.obj");
    assert_int_not_equal(access(exr, F_OK), 0);
    snprintf(args, sizeof args, "trace --builtin cornell --rays /nonexistent.rays --hits '%s'", exr);
    expect(args, 1, "/nonexistent.rays");
    expect("trace --builtin cornell", 2, "--rays");
}

static void test_trace_matches_oracle(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    /* Camera rays (they hit) and random rays (mostly misses). */
    uint32_t n = 16 * 12 + 100;
    sgrt_ray *rays = sgrt_test_camera_rays(s, 16, 12);
    sgrt_ray *rnd = sgrt_test_random_rays(s, 100, 5);
    rays = realloc(rays, n * sizeof *rays);
    memcpy(rays + 16 * 12, rnd, 100 * sizeof *rnd);
    free(rnd);
    rays[0].tmax = 0.5f; /* a finite tmax too */
    char rpath[1024], hpath[1024], args[3000];
    snprintf(rpath, sizeof rpath, "%s/t.rays", sgrt_test_tmpdir());
    snprintf(hpath, sizeof hpath, "%s/t.hits", sgrt_test_tmpdir());
    SGRT_ASSERT_OK(sgrt_rays_write(rpath, rays, n));
    for (int occluded = 0; occluded < 2; ++occluded) {
        snprintf(args, sizeof args, "trace --builtin cornell --accel brute --rays '%s' --hits '%s'%s", rpath, hpath,
                 occluded ? " --occluded" : "");
        expect(args, 0, NULL);
        sgrt_hit *hits = NULL;
        uint32_t m = 0;
        SGRT_ASSERT_OK(sgrt_hits_read(hpath, &hits, &m));
        assert_int_equal(m, n);
        uint32_t nhit = 0;
        for (uint32_t i = 0; i < n; ++i) {
            sgrt_hit ref;
            int ref_hit = occluded ? sgrt_oracle_any(s, &rays[i], &ref)
                                   : (sgrt_oracle_closest(s, &rays[i], &ref), ref.prim != SGRT_NO_HIT);
            assert_int_equal(ref_hit, hits[i].prim != SGRT_NO_HIT);
            if (!ref_hit) {
                assert_true(isinf(hits[i].t) && hits[i].t > 0);
                continue;
            }
            ++nhit;
            if (!occluded) {
                assert_int_equal(hits[i].prim, ref.prim);
                assert_true(fabsf(hits[i].t - ref.t) <= 1e-5f * fmaxf(1.0f, ref.t));
                assert_true(fabsf(hits[i].u - ref.u) < 1e-4f && fabsf(hits[i].v - ref.v) < 1e-4f);
            } else {
                assert_true(hits[i].t >= rays[i].tmin && hits[i].t < rays[i].tmax);
            }
        }
        assert_true(nhit > n / 10); /* the test means something */
        free(hits);
    }
    free(rays);
    sgrt_scene_destroy(s);
}

static void test_info(void **state)
{
    (void)state;
    expect("info --builtin cornell", 0, "triangles        32");
    /* --res reaches every builder's own range: 1 is the BVH's full sweep,
     * out of range for the grids (a message naming the value) */
    expect("info --builtin cornell --accel bvh --res 1", 0, "res 1");
    expect("info --builtin cornell --accel sg-sah --res 1", 1, "resolution 1 out of range 2..32");
    expect("info --builtin cornell --accel bvh --res 0", 2, "--res: '0'");
    /* --split: the BVH's spatial split budget, 0 = none, negative refused */
    expect("info --builtin teapot-in-stadium --accel bvh --split 1", 0, "triangle copies");
    expect("info --builtin cornell --accel bvh --split 0", 0, "split 0,");
    expect("info --builtin cornell --accel bvh --split -1", 2, "--split: '-1' is not a non-negative");
    sgrt_test_need_device(sgrt_test_context());
    expect("info --devices", 0, "0: ");
}

/* Issue 30: without --accel, render, trace and bench use the fastest
 * structure (bvh); brute stays available; info --accels marks the default. */
static void test_default_accel(void **state)
{
    (void)state;
    expect("info --accels", 0, "bvh (default)");
    assert_null(strstr(out, "brute (default)"));
    sgrt_test_need_device(sgrt_test_context());
    char args[3000], exr[1024], rpath[1024], hpath[1024];
    snprintf(exr, sizeof exr, "%s/d.exr", sgrt_test_tmpdir());
    snprintf(args, sizeof args, "render --builtin cornell --width 16 --height 12 --verbose -o '%s'", exr);
    expect(args, 0, "accel bvh built");
    snprintf(args, sizeof args, "render --builtin cornell --width 16 --height 12 --verbose --accel brute -o '%s'",
             exr);
    expect(args, 0, "accel brute built");
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &s));
    sgrt_ray *rays = sgrt_test_camera_rays(s, 8, 6);
    snprintf(rpath, sizeof rpath, "%s/d.rays", sgrt_test_tmpdir());
    snprintf(hpath, sizeof hpath, "%s/d.hits", sgrt_test_tmpdir());
    SGRT_ASSERT_OK(sgrt_rays_write(rpath, rays, 48));
    snprintf(args, sizeof args, "trace --builtin cornell --verbose --rays '%s' --hits '%s'", rpath, hpath);
    expect(args, 0, "(accel bvh)");
    expect("bench --builtin cornell --width 16 --height 16 --runs 1 --warmup 0 --builds 1 --kernel single", 0,
           "\nbvh ");
    free(rays);
    sgrt_scene_destroy(s);
}

/* Issue 30: --eye --look --up --fov override the camera of a built-in scene,
 * a scene file or a bare mesh; a malformed value names the option and value. */
static void test_camera_options(void **state)
{
    (void)state;
    expect("info --builtin cornell --eye 1,2,3 --look 0,1.5,-2 --up 0,0,1 --fov 30", 0,
           "camera           eye (1, 2, 3), look (0, 1.5, -2), up (0, 0, 1), fov 30");
    /* one flag keeps the rest of the scene's camera */
    expect("info --builtin cornell", 0, "camera           eye (");
    char keep[256];
    const char *line = strstr(out, "camera ");
    snprintf(keep, sizeof keep, "%.*s", (int)strcspn(line, "\n"), line);
    char *fov = strstr(keep, ", fov ");
    assert_non_null(fov);
    strcpy(fov, ", fov 20");
    expect("info --builtin cornell --fov 20", 0, keep);
    /* a bare mesh gets its framing camera overridden too */
    const char *mesh = sgrt_test_write_text("cam.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    char args[2048];
    snprintf(args, sizeof args, "info '%s' --eye 0.25,0.25,5 --look 0.25,0.25,0", mesh);
    expect(args, 0, "eye (0.25, 0.25, 5), look (0.25, 0.25, 0), up (0, 1, 0), fov 45");
    expect("render --builtin cornell --eye 1,2", 2, "--eye: '1,2' is not X,Y,Z");
    expect("render --builtin cornell --look 1,2,3,4", 2, "--look: '1,2,3,4' is not X,Y,Z");
    expect("render --builtin cornell --up a,b,c", 2, "--up: 'a,b,c' is not X,Y,Z");
    expect("render --builtin cornell --eye 1,nan,3", 2, "--eye: '1,nan,3'");
    expect("render --builtin cornell --fov 180", 2, "--fov: '180'");
    expect("render --builtin cornell --fov -3", 2, "--fov: '-3'");
    expect("render --builtin cornell --eye", 2, "--eye needs a value");
    expect("info --builtin cornell --eye 1,1,1 --look 1,1,1", 1, "eye equals look_at");
    expect("info --builtin cornell --eye 0,0,0 --look 0,1,0", 1, "up vector is zero or parallel");
    sgrt_test_need_device(sgrt_test_context());
    /* the view changes the image: looking away from the box sees only the back of its walls */
    char exr[1024];
    snprintf(exr, sizeof exr, "%s/cam.exr", sgrt_test_tmpdir());
    sgrt_image *a = NULL, *b = NULL;
    snprintf(args, sizeof args, "render --builtin cornell --width 32 --height 24 -o '%s'", exr);
    expect(args, 0, "wrote");
    SGRT_ASSERT_OK(sgrt_image_read_exr(exr, &a));
    snprintf(args, sizeof args, "render --builtin cornell --width 32 --height 24 --fov 10 -o '%s'", exr);
    expect(args, 0, "wrote");
    SGRT_ASSERT_OK(sgrt_image_read_exr(exr, &b));
    double diff = 0.0;
    for (size_t i = 0; i < (size_t)32 * 24 * 4; ++i)
        diff += fabs((double)a->rgba[i] - b->rgba[i]);
    assert_true(diff > 1.0);
    sgrt_image_destroy(a);
    sgrt_image_destroy(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help),
        cmocka_unit_test(test_render_writes_images),
        cmocka_unit_test(test_bad_input_leaves_no_output),
        cmocka_unit_test(test_trace_matches_oracle),
        cmocka_unit_test(test_info),
        cmocka_unit_test(test_default_accel),
        cmocka_unit_test(test_camera_options),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
