/* test_scene_ply.c — PLY loading: ascii, binary little endian, skipped
 * properties and elements, and the bad-input classes with line or offset. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support.h"
#include "scene/scene.h"

static void test_ascii(void **state)
{
    (void)state;
    const char *p = sgrt_test_write_text("a.ply", "ply\nformat ascii 1.0\ncomment hello\n"
                                                  "element vertex 5\nproperty float x\nproperty float y\n"
                                                  "property float z\nproperty uchar red\n"
                                                  "element face 2\nproperty list uchar int vertex_indices\n"
                                                  "property int flags\n"
                                                  "element edge 1\nproperty int v1\nproperty int v2\n"
                                                  "end_header\n"
                                                  "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 0\n0.5 0.5 1.5 7\n"
                                                  "4 0 1 2 3 9\n3 4 0 1 0\n0 1\n");
    sgrt_scene *s = sgrt_test_load(p);
    assert_int_equal(s->num_vertices, 5);
    assert_int_equal(s->num_triangles, 3);
    uint32_t want[9] = {0, 1, 2, 0, 2, 3, 4, 0, 1};
    for (int i = 0; i < 9; i++)
        assert_int_equal(s->indices[i], want[i]);
    assert_true(s->vertices[14] == 1.5f);
    sgrt_scene_destroy(s);
}

typedef struct bytes {
    unsigned char d[4096];
    size_t n;
} bytes;

static void put(bytes *b, const void *p, size_t n)
{
    memcpy(b->d + b->n, p, n);
    b->n += n;
}

static void put_f(bytes *b, float f) { put(b, &f, 4); }
static void put_d(bytes *b, double f) { put(b, &f, 8); }
static void put_u8(bytes *b, unsigned v)
{
    unsigned char c = (unsigned char)v;
    put(b, &c, 1);
}
static void put_i32(bytes *b, int32_t v) { put(b, &v, 4); }
static void put_u16(bytes *b, uint16_t v) { put(b, &v, 2); }

static size_t binary_ply(bytes *b, int bad_index)
{
    const char *h = "ply\nformat binary_little_endian 1.0\n"
                    "element vertex 4\nproperty double x\nproperty float nx\nproperty double y\n"
                    "property list uchar float junk\nproperty double z\n"
                    "element material 1\nproperty list ushort uchar name\n"
                    "element face 2\nproperty uchar tag\nproperty list uchar uint vertex_index\nend_header\n";
    b->n = 0;
    put(b, h, strlen(h));
    size_t header = b->n;
    double v[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.25}};
    for (int i = 0; i < 4; i++) {
        put_d(b, v[i][0]);
        put_f(b, 9.0f);
        put_d(b, v[i][1]);
        put_u8(b, 2);
        put_f(b, 1.0f);
        put_f(b, 2.0f);
        put_d(b, v[i][2]);
    }
    put_u16(b, 3);
    put(b, "abc", 3);
    put_u8(b, 1);
    put_u8(b, 3);
    put_i32(b, 0);
    put_i32(b, 1);
    put_i32(b, 2);
    put_u8(b, 1);
    put_u8(b, 3);
    put_i32(b, 0);
    put_i32(b, 2);
    put_i32(b, bad_index ? 4 : 3);
    return header;
}

static void test_binary(void **state)
{
    (void)state;
    bytes b;
    binary_ply(&b, 0);
    const char *p = sgrt_test_write_file("b.ply", b.d, b.n);
    sgrt_scene *s = sgrt_test_load(p);
    assert_int_equal(s->num_vertices, 4);
    assert_int_equal(s->num_triangles, 2);
    assert_int_equal(s->indices[5], 3);
    assert_true(s->vertices[11] == 0.25f);
    assert_true(s->vertices[3] == 1.0f);
    sgrt_scene_destroy(s);

    /* gzip-compressed binary PLY. */
    char cmd[1200], out[256];
    snprintf(cmd, sizeof cmd, "gzip -c '%s' > '%s.gz'", p, p);
    assert_int_equal(sgrt_test_run(cmd, out, sizeof out), 0);
    char gz[600];
    snprintf(gz, sizeof gz, "%s.gz", p);
    s = sgrt_test_load(gz);
    assert_int_equal(s->num_triangles, 2);
    sgrt_scene_destroy(s);
}

static void test_binary_bad(void **state)
{
    (void)state;
    bytes b;
    size_t header = binary_ply(&b, 1);
    /* The bad index is the last 4 bytes. */
    char off[64];
    snprintf(off, sizeof off, "byte offset %zu", b.n - 4);
    sgrt_test_load_fails(sgrt_test_write_file("bi.ply", b.d, b.n), SGRT_ERR_PARSE, off, "out of range");
    binary_ply(&b, 0);
    /* Truncated in the middle of the vertices: vertex record is 37 bytes. */
    size_t cut = header + 37 + 20;
    sgrt_test_load_fails(sgrt_test_write_file("bt.ply", b.d, cut), SGRT_ERR_PARSE, "bt.ply: byte offset", "truncated");
    sgrt_test_load_fails(sgrt_test_write_file("bt2.ply", b.d, b.n - 1), SGRT_ERR_PARSE, "bt2.ply: byte offset", "truncated");
    /* NaN coordinate. */
    binary_ply(&b, 0);
    double nan = strtod("nan", NULL);
    memcpy(b.d + header + 37, &nan, 8);
    snprintf(off, sizeof off, "byte offset %zu", header + 37);
    sgrt_test_load_fails(sgrt_test_write_file("bn.ply", b.d, b.n), SGRT_ERR_PARSE, off, "not finite");
}

static void test_header_errors(void **state)
{
    (void)state;
    sgrt_test_load_fails(sgrt_test_write_text("magic.ply", "plx\nformat ascii 1.0\nend_header\n"), SGRT_ERR_PARSE, "magic.ply",
                "not a PLY file");
    sgrt_test_load_fails(sgrt_test_write_text("be.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 0\nend_header\n"),
                SGRT_ERR_UNSUPPORTED, "be.ply:2", "big_endian");
    sgrt_test_load_fails(sgrt_test_write_text("nh.ply", "ply\nformat ascii 1.0\nelement vertex 0\n"), SGRT_ERR_PARSE,
                "nh.ply", "end_header");
    sgrt_test_load_fails(sgrt_test_write_text("ty.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty flt x\nend_header\n"),
                SGRT_ERR_PARSE, "ty.ply:4", "unknown property type");
    sgrt_test_load_fails(sgrt_test_write_text("nz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                               "property float y\nend_header\n0 0\n"),
                SGRT_ERR_PARSE, "nz.ply:3", "'z'");
}

static void test_ascii_errors(void **state)
{
    (void)state;
    const char *h = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    static const struct {
        const char *body, *name, *where, *msg;
    } cases[] = {
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "ai.ply", "ai.ply:13", "out of range"},
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", "an.ply", "an.ply:13", "out of range"},
        {"0 0 0\n1 0 0\n", "at.ply", "at.ply", "file ends"},
        {"0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "anan.ply", "anan.ply:11", "not finite"},
        {"0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "a2.ply", "a2.ply:13", "at least 3"},
        {"0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", "ax.ply", "ax.ply:11", "bad float"},
    };
    char buf[1024];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        snprintf(buf, sizeof buf, "%s%s", h, cases[i].body);
        sgrt_test_load_fails(sgrt_test_write_text(cases[i].name, buf), SGRT_ERR_PARSE, cases[i].where, cases[i].msg);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ascii),         cmocka_unit_test(test_binary),
        cmocka_unit_test(test_binary_bad),    cmocka_unit_test(test_header_errors),
        cmocka_unit_test(test_ascii_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
