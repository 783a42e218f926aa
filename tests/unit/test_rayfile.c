/* test_rayfile.c — the .rays and .hits formats of docs/design.md §5, byte for
 * byte, and every malformed-file class with its message; the order of the
 * generated camera rays (render/rays.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/rays.h"
#include "scene/scene.h"
#include "support.h"
#include "util/rayfile.h"

static void put32(unsigned char *p, uint32_t u)
{
    for (int i = 0; i < 4; ++i)
        p[i] = (unsigned char)(u >> (8 * i));
}

static void putf(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    put32(p, u);
}

/* The 16-byte header: the 8-byte magic with its NUL, the count, flags 0. */
static void put_header(unsigned char *p, const char magic[8], uint32_t count)
{
    memcpy(p, magic, 8);
    put32(p + 8, count);
    put32(p + 12, 0);
}

/* The file at path holds exactly the n bytes of expect. */
static void expect_bytes(const char *path, const unsigned char *expect, size_t n)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    unsigned char got[256];
    assert_true(n < sizeof got);
    size_t got_n = fread(got, 1, sizeof got, fp);
    fclose(fp);
    assert_int_equal(got_n, n);
    assert_memory_equal(got, expect, n);
}

static void test_rays_exact_bytes(void **state)
{
    (void)state;
    sgrt_ray rays[2] = {{1, 2, 3, 0.5f, -0.0f, 0.0f, 1.0f, INFINITY}, {-1e7f, 1e-7f, 0, 0, 1, 1, 1, 10}};
    const char *path = sgrt_test_write_text("a.rays", "");
    SGRT_ASSERT_OK(sgrt_rays_write(path, rays, 2));
    unsigned char expect[16 + 64];
    put_header(expect, "SGRAYS1", 2);
    const float *f = (const float *)rays;
    for (int i = 0; i < 16; ++i)
        putf(expect + 16 + 4 * i, f[i]);
    expect_bytes(path, expect, sizeof expect);
    assert_true(signbit(rays[0].dx));
    sgrt_test_file_holds(path, rays, NULL, 2); /* bit for bit: -0.0 survives */
}

static void test_hits_exact_bytes(void **state)
{
    (void)state;
    sgrt_hit hits[2] = {{2.5f, 7, 0.25f, 0.5f}, {INFINITY, SGRT_NO_HIT, 0, 0}};
    const char *path = sgrt_test_write_text("a.hits", "");
    SGRT_ASSERT_OK(sgrt_hits_write(path, hits, 2));
    unsigned char expect[16 + 32];
    put_header(expect, "SGHITS1", 2);
    putf(expect + 16, 2.5f);
    put32(expect + 20, 7);
    putf(expect + 24, 0.25f);
    putf(expect + 28, 0.5f);
    putf(expect + 32, INFINITY);
    put32(expect + 36, 0xFFFFFFFFu);
    putf(expect + 40, 0.0f);
    putf(expect + 44, 0.0f);
    expect_bytes(path, expect, sizeof expect);
    sgrt_test_file_holds(path, NULL, hits, 2);
}

static void expect_parse_error(const unsigned char *data, size_t bytes, const char *needle)
{
    sgrt_ray *rays = NULL;
    uint32_t count = 0;
    sgrt_status st = sgrt_rays_parse(data, bytes, "bad.rays", &rays, &count);
    assert_int_equal(st, SGRT_ERR_PARSE);
    assert_null(rays);
    const char *msg = sgrt_last_error();
    if (!strstr(msg, "bad.rays") || !strstr(msg, needle))
        fail_msg("message '%s' lacks 'bad.rays' or '%s'", msg, needle);
}

static void test_rays_bad_input(void **state)
{
    (void)state;
    unsigned char buf[16 + 64];
    put_header(buf, "SGRAYS1", 2);
    for (int i = 0; i < 16; ++i)
        putf(buf + 16 + 4 * i, 1.0f);
    expect_parse_error(buf, 10, "shorter than the 16-byte header");
    expect_parse_error(buf, sizeof buf - 1, "truncated");
    unsigned char big[sizeof buf + 4];
    memcpy(big, buf, sizeof buf);
    expect_parse_error(big, sizeof big, "trailing bytes");
    unsigned char magic[sizeof buf];
    memcpy(magic, buf, sizeof buf);
    magic[0] = 'X';
    expect_parse_error(magic, sizeof magic, "wrong magic");
    unsigned char flags[sizeof buf];
    memcpy(flags, buf, sizeof buf);
    put32(flags + 12, 3);
    expect_parse_error(flags, sizeof flags, "flags");
    unsigned char nan[sizeof buf];
    memcpy(nan, buf, sizeof buf);
    putf(nan + 16 + 32 + 4, NAN); /* ray 1, oy */
    expect_parse_error(nan, sizeof nan, "byte 52: ray 1 has a non-finite oy");
    unsigned char inf[sizeof buf];
    memcpy(inf, buf, sizeof buf);
    putf(inf + 16 + 16, INFINITY); /* ray 0, dx */
    expect_parse_error(inf, sizeof inf, "non-finite dx");
    /* A count that would overflow 32-bit sizes is just "truncated". */
    unsigned char huge[16];
    memcpy(huge, buf, 16);
    put32(huge + 8, 0xFFFFFFFFu);
    expect_parse_error(huge, sizeof huge, "truncated");
}

static void test_unreadable_paths(void **state)
{
    (void)state;
    sgrt_ray *rays = NULL;
    uint32_t count = 0;
    assert_int_equal(sgrt_rays_read("/nonexistent/dir/x.rays", &rays, &count), SGRT_ERR_IO);
    assert_non_null(strstr(sgrt_last_error(), "/nonexistent/dir/x.rays"));
    sgrt_hit h = {1, 2, 3, 4};
    assert_int_equal(sgrt_hits_write("/nonexistent/dir/x.hits", &h, 1), SGRT_ERR_IO);
    assert_non_null(strstr(sgrt_last_error(), "/nonexistent/dir/x.hits"));
}

/* Every run of 4^k consecutive tiles starting at a multiple of 4^k covers
 * a square of 2^k x 2^k tiles aligned to 2^k (16 rays per whole tile). */
static void expect_tile_squares(const uint32_t *pixel, uint32_t w, uint32_t tiles, uint32_t k)
{
    uint32_t run = 1u << (2 * k), side = 1u << k;
    for (uint32_t first = 0; first + run <= tiles; first += run) {
        uint32_t x0 = UINT32_MAX, y0 = UINT32_MAX, x1 = 0, y1 = 0;
        for (uint32_t t = first; t < first + run; ++t) {
            uint32_t tx = pixel[16 * t] % w / 4, ty = pixel[16 * t] / w / 4;
            x0 = tx < x0 ? tx : x0, y0 = ty < y0 ? ty : y0;
            x1 = tx > x1 ? tx : x1, y1 = ty > y1 ? ty : y1;
        }
        assert_int_equal(x1 - x0 + 1, side);
        assert_int_equal(y1 - y0 + 1, side);
        assert_int_equal(x0 % side, 0);
        assert_int_equal(y0 % side, 0);
    }
}

/* The camera rays' order: every pixel exactly once; where w and h are
 * multiples of 4, 16 consecutive rays from a multiple of 16 are one 4x4
 * tile, row by row; the tiles in Morton order, so that a benchmark's
 * work-group of 64 packets is a square of 8x8 tiles (32x32 pixels). */
static void test_primary_ray_order(void **state)
{
    (void)state;
    static const uint32_t sizes[][2] = {{1024, 768}, {64, 64}, {16, 48}, {13, 7}, {1, 1}, {3, 9}, {4, 20}};
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; ++s) {
        uint32_t w = sizes[s][0], h = sizes[s][1], n = w * h;
        uint32_t *pixel = malloc(n * sizeof *pixel);
        unsigned char *seen = calloc(n, 1);
        assert_non_null(pixel);
        assert_non_null(seen);
        for (uint32_t i = 0; i < n; ++i)
            pixel[i] = UINT32_MAX;
        sgrt_rays_primary_pixels(w, h, pixel);
        for (uint32_t i = 0; i < n; ++i) {
            assert_true(pixel[i] < n);
            assert_int_equal(seen[pixel[i]], 0);
            seen[pixel[i]] = 1;
        }
        if (w % 4 == 0 && h % 4 == 0) {
            for (uint32_t t = 0; t < n / 16; ++t) {
                uint32_t x0 = pixel[16 * t] % w, y0 = pixel[16 * t] / w;
                assert_int_equal(x0 % 4, 0);
                assert_int_equal(y0 % 4, 0);
                for (uint32_t j = 0; j < 16; ++j)
                    assert_int_equal(pixel[16 * t + j], (y0 + j / 4) * w + x0 + j % 4);
            }
            /* squares up to the largest power of two dividing both sides
             * of the tile grid (1024x768: up to 64x64 tiles; a work-group
             * of 64 packets is the 8x8 case) */
            for (uint32_t k = 1; (w / 4) % (1u << k) == 0 && (h / 4) % (1u << k) == 0; ++k)
                expect_tile_squares(pixel, w, n / 16, k);
        }
        free(pixel);
        free(seen);
    }
    /* The rays follow that order: ray i runs through the centre of pixel
     * pixel[i], i.e. its direction is forward + sx right + sy up with the
     * pixel's screen coordinates (sx, sy) (the camera's axes are
     * orthogonal, so sx and sy are recovered by projection). */
    sgrt_scene *scene = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("cornell", &scene));
    uint32_t w = 24, h = 12, pixel[24 * 12];
    sgrt_ray *rays = sgrt_test_camera_rays(scene, w, h);
    sgrt_rays_primary_pixels(w, h, pixel);
    sgrt_camera cam = sgrt_scene_kernel_camera(scene);
    float rr = cam.right.x * cam.right.x + cam.right.y * cam.right.y + cam.right.z * cam.right.z;
    float uu = cam.up.x * cam.up.x + cam.up.y * cam.up.y + cam.up.z * cam.up.z;
    for (uint32_t i = 0; i < w * h; ++i) {
        float sx = 2.0f * ((float)(pixel[i] % w) + 0.5f) / (float)w - 1.0f;
        float sy = 1.0f - 2.0f * ((float)(pixel[i] / w) + 0.5f) / (float)h;
        const sgrt_ray *r = &rays[i];
        float dr = r->dx * cam.right.x + r->dy * cam.right.y + r->dz * cam.right.z;
        float du = r->dx * cam.up.x + r->dy * cam.up.y + r->dz * cam.up.z;
        assert_float_equal(dr / rr, sx, 1e-5);
        assert_float_equal(du / uu, sy, 1e-5);
    }
    free(rays);
    sgrt_scene_destroy(scene);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rays_exact_bytes),
        cmocka_unit_test(test_hits_exact_bytes),
        cmocka_unit_test(test_rays_bad_input),
        cmocka_unit_test(test_unreadable_paths),
        cmocka_unit_test(test_primary_ray_order),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
