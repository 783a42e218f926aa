/* test_scene_obj.c — OBJ and MTL loading: good files, every bad-input class. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support.h"
#include "scene/scene.h"

static void assert_tri(const sgrt_scene *s, uint32_t t, uint32_t a, uint32_t b, uint32_t c)
{
    assert_int_equal(s->indices[3 * t], a);
    assert_int_equal(s->indices[3 * t + 1], b);
    assert_int_equal(s->indices[3 * t + 2], c);
}

static void test_index_forms(void **state)
{
    (void)state;
    const char *p = sgrt_test_write_text("forms.obj",
                                         "# all index forms\n"
                                         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1.0 1.0\n"
                                         "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
                                         "o thing\ng group\ns off\n"
                                         "f 1 2 3\n"
                                         "f 1/1 2/2 3/3\n"
                                         "f 1//1 2//1 3//1\n"
                                         "f 1/1/1 2/2/1 3/3/1\n"
                                         "f -5 -4 -3\n"
                                         "f -5/-3/-1 -4/-2/-1 -1/-1/-1\r\n"
                                         "f\t1 2 3 # trailing comment\n"
                                         "l 1 2\np 1\n");
    sgrt_scene *s = sgrt_test_load(p);
    assert_int_equal(s->num_vertices, 5);
    assert_int_equal(s->num_triangles, 7);
    for (uint32_t t = 0; t < 5; t++)
        assert_tri(s, t, 0, 1, 2);
    assert_tri(s, 5, 0, 1, 4);
    assert_tri(s, 6, 0, 1, 2);
    assert_true(s->vertices[3 * 4 + 2] == 1.0f);
    assert_true(s->vertices[3 * 4 + 0] == 0.5f);
    sgrt_scene_destroy(s);
}

static void test_fan_order(void **state)
{
    (void)state;
    const char *p = sgrt_test_write_text("fan.obj", "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nv 5 5 5\n"
                                                    "f 1 2 3 4 5\nf 6 1 2\nf 2 3 4 5\n");
    sgrt_scene *s = sgrt_test_load(p);
    assert_int_equal(s->num_triangles, 3 + 1 + 2);
    assert_tri(s, 0, 0, 1, 2);
    assert_tri(s, 1, 0, 2, 3);
    assert_tri(s, 2, 0, 3, 4);
    assert_tri(s, 3, 5, 0, 1);
    assert_tri(s, 4, 1, 2, 3);
    assert_tri(s, 5, 1, 3, 4);
    sgrt_scene_info info;
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_triangles, 6);
    assert_int_equal(info.num_lights, 1);
    assert_true(info.bounds_max[0] == 5.0f && info.bounds_min[0] == 0.0f);
    sgrt_scene_destroy(s);
}

static void test_numbers(void **state)
{
    (void)state;
    const char *p = sgrt_test_write_text("num.obj", "v 0.1 -2.5e3 +3E-2\nv 1e-45 123456789 0.30000001192092896\n"
                                                    "v 3.4028234e38 -0 .5\nf 1 2 3\n");
    sgrt_scene *s = sgrt_test_load(p);
    assert_true(s->vertices[0] == 0.1f);
    assert_true(s->vertices[1] == -2500.0f);
    assert_true(s->vertices[2] == 0.03f);
    assert_true(s->vertices[3] == strtof("1e-45", NULL));
    assert_true(s->vertices[4] == 123456789.0f);
    assert_true(s->vertices[5] == 0.3f);
    assert_true(s->vertices[6] == strtof("3.4028234e38", NULL));
    assert_true(s->vertices[8] == 0.5f);
    /* The fast parser against strtof on many random decimal strings. */
    uint64_t rng = 42;
    char line[64];
    for (int i = 0; i < 4000; i++) {
        double mant = sgrt_test_rand(&rng);
        int e = (int)(sgrt_test_rand(&rng) * 20) - 10;
        snprintf(line, sizeof line, "v %.*fe%d 0 0\nf 1 1 1\n", 1 + i % 9, mant, e);
        const char *q = sgrt_test_write_text("numr.obj", line);
        sgrt_scene *r = sgrt_test_load(q);
        float want = strtof(line + 2, NULL);
        if (r->vertices[0] != want)
            fail_msg("parse of '%.30s': got %.9g want %.9g", line + 2, (double)r->vertices[0], (double)want);
        sgrt_scene_destroy(r);
    }
    sgrt_scene_destroy(s);
}

static void test_materials(void **state)
{
    (void)state;
    sgrt_test_write_text("m.mtl", "# materials\nnewmtl red\nKd 0.8 0.1 0.1\nKs 0 0 0\nillum 2\n"
                                  "newmtl lamp\nKd 0.5\nKe 10 9 8\nmap_Kd some/texture.png\n"
                                  "newmtl mirror\nKd 0 0 0\nKs 1 1 1\nillum 3\n");
    const char *p = sgrt_test_write_text("mat.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                                    "f 1 2 3\nusemtl red\nf 1 2 3\nusemtl lamp\nf 1 2 3 \n"
                                                    "usemtl mirror\nf 1 2 3\n");
    sgrt_scene *s = sgrt_test_load(p);
    assert_int_equal(s->num_materials, 4);
    assert_int_equal(s->tri_material[0], 0);
    assert_int_equal(s->tri_material[1], 1);
    assert_int_equal(s->tri_material[2], 2);
    assert_int_equal(s->tri_material[3], 3);
    assert_true(s->materials[0].kd.x == 0.8f && s->materials[0].ke.x == 0.0f);
    assert_true(s->materials[1].kd.x == 0.8f && s->materials[1].kd.y == 0.1f);
    assert_true(s->materials[2].kd.z == 0.5f && s->materials[2].ke.x == 10.0f && s->materials[2].ke.z == 8.0f);
    assert_int_equal(s->materials[3].flags.x, SGRT_MATERIAL_MIRROR);
    assert_int_equal(s->materials[1].flags.x, 0);
    assert_string_equal(s->material_names[1], "red");
    sgrt_scene_info info;
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_emissive, 1);
    sgrt_scene_destroy(s);
}

static void test_gzip(void **state)
{
    (void)state;
    const char *p = sgrt_test_write_text("gz.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
    char cmd[1200], out[512];
    snprintf(cmd, sizeof cmd, "gzip -c '%s' > '%s.gz'", p, p);
    assert_int_equal(sgrt_test_run(cmd, out, sizeof out), 0);
    char gz[600];
    snprintf(gz, sizeof gz, "%s.gz", p);
    sgrt_scene *s = sgrt_test_load(gz);
    assert_int_equal(s->num_triangles, 2);
    assert_tri(s, 1, 1, 3, 2);
    sgrt_scene_destroy(s);

    /* A truncated gzip stream (a big file cut in the middle). */
    size_t cap = 400000;
    char *big = malloc(cap);
    size_t n = 0;
    for (int i = 0; n + 64 < cap; i++)
        n += (size_t)snprintf(big + n, cap - n, "v %d.%d 0.%d 1\n", i, i * 7 % 1000, i * 13 % 997);
    const char *bp = sgrt_test_write_text("big.obj", big);
    free(big);
    snprintf(cmd, sizeof cmd, "gzip -c '%s' | head -c 20000 > '%s.cut.obj.gz'", bp, bp);
    assert_int_equal(sgrt_test_run(cmd, out, sizeof out), 0);
    snprintf(gz, sizeof gz, "%s.cut.obj.gz", bp);
    sgrt_test_load_fails(gz, SGRT_ERR_IO, "big.obj.cut.obj.gz", "truncated");
}

static void test_degenerate_legal(void **state)
{
    (void)state;
    const char *p = sgrt_test_write_text("deg.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 1\nf 1 2 4\n");
    sgrt_scene *s = sgrt_test_load(p);
    sgrt_scene_info info;
    sgrt_scene_get_info(s, &info);
    assert_int_equal(info.num_triangles, 3);
    assert_int_equal(info.num_degenerate, 2);
    sgrt_scene_destroy(s);
}

static void test_bad_coordinates(void **state)
{
    (void)state;
    sgrt_test_load_fails(sgrt_test_write_text("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), SGRT_ERR_PARSE,
                "nan.obj:2", "not finite");
    sgrt_test_load_fails(sgrt_test_write_text("inf.obj", "v 0 0 0\nv 0 0 0\nv 0 0 0\nv 1e39 0 0\nf 1 2 3\n"),
                SGRT_ERR_PARSE, "inf.obj:4", "not finite");
    sgrt_test_load_fails(sgrt_test_write_text("inf2.obj", "v 0 -inf 0\n"), SGRT_ERR_PARSE, "inf2.obj:1", "not finite");
    sgrt_test_load_fails(sgrt_test_write_text("few.obj", "\n\nv 0 0\n"), SGRT_ERR_PARSE, "few.obj:3", "3 coordinates");
    sgrt_test_load_fails(sgrt_test_write_text("badnum.obj", "v 0 0 0\nv 1.0.0 0 0\n"), SGRT_ERR_PARSE, "badnum.obj:2",
                "bad number");
}

static void test_bad_indices(void **state)
{
    (void)state;
    const char *v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    char buf[256];
    snprintf(buf, sizeof buf, "%sf 1 0 2\n", v3);
    sgrt_test_load_fails(sgrt_test_write_text("zero.obj", buf), SGRT_ERR_PARSE, "zero.obj:4", "index 0");
    snprintf(buf, sizeof buf, "%s# c\nf 1 2 9\n", v3);
    sgrt_test_load_fails(sgrt_test_write_text("pos.obj", buf), SGRT_ERR_PARSE, "pos.obj:5", "out of range");
    snprintf(buf, sizeof buf, "%sf -1 -2 -4\n", v3);
    sgrt_test_load_fails(sgrt_test_write_text("neg.obj", buf), SGRT_ERR_PARSE, "neg.obj:4", "-4 out of range");
    snprintf(buf, sizeof buf, "%sf 1 2\n", v3);
    sgrt_test_load_fails(sgrt_test_write_text("two.obj", buf), SGRT_ERR_PARSE, "two.obj:4", "at least 3");
    snprintf(buf, sizeof buf, "%sf 1/1 2/1 3/1\n", v3);
    sgrt_test_load_fails(sgrt_test_write_text("vt.obj", buf), SGRT_ERR_PARSE, "vt.obj:4", "texture coordinate");
    snprintf(buf, sizeof buf, "%sf 1 2 3x\n", v3);
    sgrt_test_load_fails(sgrt_test_write_text("junk.obj", buf), SGRT_ERR_PARSE, "junk.obj:4", "malformed");
    snprintf(buf, sizeof buf, "%sf 1 2 99999999999999999999999\n", v3);
    sgrt_test_load_fails(sgrt_test_write_text("huge.obj", buf), SGRT_ERR_PARSE, "huge.obj:4", NULL);
}

static void test_garbage(void **state)
{
    (void)state;
    static const char bytes[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\n\x01\x02\xff\xfe garbage\nf 1 2 3\n";
    sgrt_test_load_fails(sgrt_test_write_file("garb.obj", bytes, sizeof bytes - 1), SGRT_ERR_PARSE, "garb.obj:4", "byte");
    static const char bytes2[] = "v 0 0 0\nv 1 0\x00 0\n";
    sgrt_test_load_fails(sgrt_test_write_file("garb2.obj", bytes2, sizeof bytes2 - 1), SGRT_ERR_PARSE, "garb2.obj:2", NULL);
    static const char bytes3[] = "v 0 0 0\n\x89PNG\r\n";
    sgrt_test_load_fails(sgrt_test_write_file("garb3.obj", bytes3, sizeof bytes3 - 1), SGRT_ERR_PARSE, "garb3.obj:2", NULL);
    sgrt_test_load_fails(sgrt_test_write_text("unk.obj", "v 0 0 0\nfoo 1 2\n"), SGRT_ERR_PARSE, "unk.obj:2", "unknown statement");
}

static void test_bad_materials(void **state)
{
    (void)state;
    sgrt_test_load_fails(sgrt_test_write_text("nomtl.obj", "# x\nmtllib missing.mtl\nv 0 0 0\n"), SGRT_ERR_IO,
                "nomtl.obj:2", "missing.mtl");
    sgrt_test_write_text("ok.mtl", "newmtl a\nKd 1 1 1\n");
    sgrt_test_load_fails(sgrt_test_write_text("unkm.obj", "mtllib ok.mtl\nv 0 0 0\nusemtl b\n"), SGRT_ERR_PARSE,
                "unkm.obj:3", "unknown material 'b'");
    sgrt_test_load_fails(sgrt_test_write_text("nolib.obj", "usemtl b\n"), SGRT_ERR_PARSE, "nolib.obj:1", "unknown material");
    sgrt_test_write_text("nan.mtl", "newmtl a\n\nKd nan 1 1\n");
    sgrt_test_load_fails(sgrt_test_write_text("nanm.obj", "mtllib nan.mtl\n"), SGRT_ERR_PARSE, "nan.mtl:3", "non-finite");
    sgrt_test_write_text("early.mtl", "Kd 1 1 1\n");
    sgrt_test_load_fails(sgrt_test_write_text("early.obj", "mtllib early.mtl\n"), SGRT_ERR_PARSE, "early.mtl:1", "newmtl");
    sgrt_test_write_text("two.mtl", "newmtl a\nKe 1 1\n");
    sgrt_test_load_fails(sgrt_test_write_text("twom.obj", "mtllib two.mtl\n"), SGRT_ERR_PARSE, "two.mtl:2", "Ke");
}

static void test_unreadable(void **state)
{
    (void)state;
    sgrt_test_load_fails("/nonexistent/dir/x.obj", SGRT_ERR_IO, "/nonexistent/dir/x.obj", "No such file");
    sgrt_test_load_fails(sgrt_test_tmpdir(), SGRT_ERR_UNSUPPORTED, NULL, "unknown scene format");
    char dir[600];
    snprintf(dir, sizeof dir, "%s/adir.obj", sgrt_test_tmpdir());
    char cmd[700], out[64];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    assert_int_equal(sgrt_test_run(cmd, out, sizeof out), 0);
    sgrt_test_load_fails(dir, SGRT_ERR_IO, "adir.obj", "not a regular file");
    sgrt_scene *s = (sgrt_scene *)1;
    assert_int_equal(sgrt_scene_load(NULL, NULL, &s), SGRT_ERR_INVALID_ARGUMENT);
    assert_null(s);
}

static void test_empty_obj(void **state)
{
    (void)state;
    sgrt_scene *s = sgrt_test_load(sgrt_test_write_text("empty.obj", ""));
    assert_int_equal(s->num_triangles, 0);
    sgrt_scene_destroy(s);
    s = sgrt_test_load(sgrt_test_write_text("vonly.obj", "v 1 2 3\n"));
    assert_int_equal(s->num_vertices, 1);
    sgrt_scene_destroy(s);
}

static void test_subdivide_option(void **state)
{
    (void)state;
    const char *p = sgrt_test_write_text("sub.obj", "v 0 0 0\nv 2 0 0\nv 0 2 0\nv 2 2 0\nf 1 2 3\nf 2 4 3\n");
    sgrt_load_options opt = {3, 1};
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_load(p, &opt, &s));
    assert_int_equal(s->num_triangles, 18);
    sgrt_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_index_forms),     cmocka_unit_test(test_fan_order),
        cmocka_unit_test(test_numbers),         cmocka_unit_test(test_materials),
        cmocka_unit_test(test_gzip),            cmocka_unit_test(test_degenerate_legal),
        cmocka_unit_test(test_bad_coordinates), cmocka_unit_test(test_bad_indices),
        cmocka_unit_test(test_garbage),         cmocka_unit_test(test_bad_materials),
        cmocka_unit_test(test_unreadable),      cmocka_unit_test(test_empty_obj),
        cmocka_unit_test(test_subdivide_option),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
