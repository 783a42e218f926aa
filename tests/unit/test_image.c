/* test_image.c — EXR and PNG output, error paths, image error measures, progress line. */
#define _POSIX_C_SOURCE 200809L
#include "support.h"

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "render/image_internal.h"
#include "util/progress.h"

/* ---- helpers -------------------------------------------------------------- */

static sgrt_image *make_image(uint32_t w, uint32_t h)
{
    sgrt_image *img = NULL;
    SGRT_ASSERT_OK(sgrt_image_create(w, h, &img));
    assert_non_null(img);
    return img;
}

/** Random values over many magnitudes and both signs (all half-representable ranges). */
static sgrt_image *random_image(uint32_t w, uint32_t h, uint64_t seed)
{
    sgrt_image *img = make_image(w, h);
    for (size_t i = 0; i < (size_t)w * h * 4; i++) {
        float u = sgrt_test_rand(&seed);
        float mag = powf(10.0f, -3.0f + 7.0f * sgrt_test_rand(&seed)); /* 1e-3 .. 1e4 */
        img->rgba[i] = (u < 0.2f ? -1.0f : 1.0f) * mag;
    }
    return img;
}

static char *path_in_tmp(const char *name)
{
    static char ring[8][512];
    static int next;
    char *p = ring[next++ & 7];
    snprintf(p, 512, "%s/%s", sgrt_test_tmpdir(), name);
    return p;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void temp_path_of(const char *path, char *out, size_t cap)
{
    snprintf(out, cap, "%s.tmp-%ld", path, (long)getpid());
}

static char *read_all(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    buf[n] = '\0';
    fclose(f);
    *size = (size_t)n;
    return buf;
}

/** Reference float -> half -> float with round-to-nearest-even, for normal and
 *  subnormal halves (overflow to Inf). */
static float half_round(float x)
{
    if (!isfinite(x) || x == 0.0f)
        return x;
    float ax = fabsf(x);
    int e;
    frexpf(ax, &e); /* ax = m * 2^e, m in [0.5, 1) */
    int exp = e - 1;
    if (exp < -14)
        exp = -14; /* subnormal spacing 2^-24 */
    float ulp = ldexpf(1.0f, exp - 10);
    float q = nearbyintf(ax / ulp) * ulp; /* default rounding mode: nearest even */
    if (q > 65504.0f)
        q = INFINITY;
    return copysignf(q, x);
}

/** cmocka before 1.2 has no double comparison. */
#define assert_near(a, b, eps) assert_near_((a), (b), (eps), #a, __FILE__, __LINE__)
static void assert_near_(double a, double b, double eps, const char *what, const char *file,
                         int line)
{
    if (!(fabs(a - b) <= eps))
        fail_msg("%s:%d: %s = %.17g, expected %.17g (+- %g)", file, line, what, a, b, eps);
}

/* ---- create ---------------------------------------------------------------- */

static void test_create_destroy(void **state)
{
    (void)state;
    sgrt_image *img = make_image(3, 2);
    assert_int_equal(img->width, 3);
    assert_int_equal(img->height, 2);
    for (int i = 0; i < 3 * 2 * 4; i++)
        assert_true(img->rgba[i] == 0.0f);
    sgrt_image_destroy(img);
    sgrt_image_destroy(NULL);

    sgrt_image *bad = (sgrt_image *)1;
    assert_int_equal(sgrt_image_create(0, 5, &bad), SGRT_ERR_INVALID_ARGUMENT);
    assert_null(bad);
    assert_non_null(strstr(sgrt_last_error(), "0x5"));
    assert_int_equal(sgrt_image_create(5, 5, NULL), SGRT_ERR_INVALID_ARGUMENT);
}

/* ---- EXR --------------------------------------------------------------------- */

static void check_float_roundtrip(sgrt_exr_compression comp, const char *name)
{
    sgrt_image *img = random_image(37, 23, 11); /* 23 rows: not a multiple of 16 or 32 */
    img->rgba[5] = INFINITY;
    img->rgba[6] = -INFINITY;
    img->rgba[7] = 1e-40f; /* a float subnormal */
    const char *path = path_in_tmp(name);
    sgrt_exr_write_options opt = {0, comp, 0};
    SGRT_ASSERT_OK(sgrt_image_write_exr_ex(img, path, &opt));

    sgrt_image *back = NULL;
    SGRT_ASSERT_OK(sgrt_image_read_exr(path, &back));
    assert_int_equal(back->width, 37);
    assert_int_equal(back->height, 23);
    assert_memory_equal(back->rgba, img->rgba, sizeof(float) * 37 * 23 * 4);

    char tmp[700];
    temp_path_of(path, tmp, sizeof tmp);
    assert_false(exists(tmp));
    sgrt_image_destroy(back);
    sgrt_image_destroy(img);
}

static void test_exr_float_roundtrip(void **state)
{
    (void)state;
    check_float_roundtrip(SGRT_EXR_ZIP, "float_zip.exr");
    check_float_roundtrip(SGRT_EXR_PIZ, "float_piz.exr");

    /* the public entry point: float, overwriting an existing file */
    sgrt_image *img = random_image(8, 40, 3);
    const char *path = path_in_tmp("float_public.exr");
    sgrt_test_write_text("float_public.exr", "old contents");
    SGRT_ASSERT_OK(sgrt_image_write_exr(img, path, 0));
    sgrt_image *back = NULL;
    SGRT_ASSERT_OK(sgrt_image_read_exr(path, &back));
    assert_memory_equal(back->rgba, img->rgba, sizeof(float) * 8 * 40 * 4);
    sgrt_image_destroy(back);
    sgrt_image_destroy(img);
}

static void check_half_roundtrip(sgrt_exr_compression comp, const char *name, int public_api)
{
    sgrt_image *img = random_image(19, 35, 7);
    /* ties and edges of the float -> half conversion */
    static const float special[] = {
        1.0f + 0x1p-11f,       /* tie between 1 and 1 + 2^-10: even is 1 */
        1.0f + 3 * 0x1p-11f,   /* tie: even is 1 + 2^-9 */
        2049.0f,               /* tie: 2048 */
        2051.0f,               /* tie: 2052 */
        65504.0f,              /* largest half */
        65519.0f,              /* rounds down to 65504 */
        65520.0f,              /* tie with 65536: overflows to Inf */
        0x1p-24f,              /* smallest subnormal */
        0x1p-25f,              /* tie with 0: 0 */
        3 * 0x1p-25f,          /* tie: 2^-23 */
        -0.0f,
        0.1f,
        -1e9f,                 /* -Inf */
    };
    const size_t nspecial = sizeof special / sizeof special[0];
    for (size_t i = 0; i < nspecial; i++)
        img->rgba[4 * i + 1] = special[i];

    const char *path = path_in_tmp(name);
    if (public_api) {
        SGRT_ASSERT_OK(sgrt_image_write_exr(img, path, 1));
    } else {
        sgrt_exr_write_options opt = {1, comp, 0};
        SGRT_ASSERT_OK(sgrt_image_write_exr_ex(img, path, &opt));
    }
    sgrt_image *back = NULL;
    SGRT_ASSERT_OK(sgrt_image_read_exr(path, &back));
    /* the ties, spelled out (independent of half_round) */
    static const float expect_special[] = {1.0f,     1.0f + 0x1p-9f, 2048.0f, 2052.0f, 65504.0f,
                                           65504.0f, INFINITY,       0x1p-24f, 0.0f,   0x1p-23f};
    for (size_t i = 0; i < sizeof expect_special / sizeof expect_special[0]; i++)
        if (back->rgba[4 * i + 1] != expect_special[i])
            fail_msg("half(%.9g) read back %.9g, expected %.9g", (double)special[i],
                     (double)back->rgba[4 * i + 1], (double)expect_special[i]);
    assert_true(back->rgba[4 * 10 + 1] == 0.0f && signbit(back->rgba[4 * 10 + 1]));
    assert_true(back->rgba[4 * 12 + 1] == -INFINITY);
    assert_int_equal(back->width, 19);
    assert_int_equal(back->height, 35);
    for (size_t i = 0; i < (size_t)19 * 35 * 4; i++) {
        float want = half_round(img->rgba[i]);
        float got = back->rgba[i];
        if (!(got == want && signbit(got) == signbit(want)))
            fail_msg("value %zu: %.9g written as half read back %.9g, expected %.9g", i,
                     (double)img->rgba[i], (double)got, (double)want);
        /* and within half precision of the input */
        if (isfinite(want))
            assert_true(fabsf(got - img->rgba[i]) <= fabsf(img->rgba[i]) * 0x1p-11f + 0x1p-25f);
    }
    sgrt_image_destroy(back);
    sgrt_image_destroy(img);
}

static void test_exr_half_roundtrip(void **state)
{
    (void)state;
    check_half_roundtrip(SGRT_EXR_ZIP, "half_zip.exr", 0);
    check_half_roundtrip(SGRT_EXR_PIZ, "half_piz.exr", 0);
    check_half_roundtrip(SGRT_EXR_ZIP, "half_public.exr", 1);
}

static void test_exr_rgb_only(void **state)
{
    (void)state;
    sgrt_image *img = random_image(4, 3, 5);
    const char *path = path_in_tmp("rgb.exr");
    sgrt_exr_write_options opt = {1, SGRT_EXR_ZIP, 1};
    SGRT_ASSERT_OK(sgrt_image_write_exr_ex(img, path, &opt));
    sgrt_image *back = NULL;
    SGRT_ASSERT_OK(sgrt_image_read_exr(path, &back));
    for (size_t i = 0; i < 4 * 3; i++) {
        for (int c = 0; c < 3; c++)
            assert_true(back->rgba[4 * i + c] == half_round(img->rgba[4 * i + c]));
        assert_true(back->rgba[4 * i + 3] == 1.0f); /* missing alpha reads as 1 */
    }
    sgrt_image_destroy(back);
    sgrt_image_destroy(img);
}

static void expect_read_error(const char *path, const char *what)
{
    sgrt_image *img = (sgrt_image *)1;
    sgrt_clear_error();
    sgrt_status st = sgrt_image_read_exr(path, &img);
    if (st == SGRT_OK)
        fail_msg("reading %s (%s) succeeded", path, what);
    assert_null(img);
    const char *msg = sgrt_last_error();
    print_message("%s: %s: %s\n", what, sgrt_status_name(st), msg);
    assert_non_null(strstr(msg, path));
    assert_non_null(strstr(msg, "EXR_ERR_"));
}

static void test_exr_bad_files(void **state)
{
    (void)state;
    expect_read_error(path_in_tmp("does-not-exist.exr"), "missing file");
    assert_int_equal(sgrt_last_status(), SGRT_ERR_IO);

    const char *garbage = sgrt_test_write_text("garbage.exr", "this is not an OpenEXR file\n");
    expect_read_error(garbage, "garbage");
    assert_int_equal(sgrt_last_status(), SGRT_ERR_PARSE);

    /* a valid file cut at several lengths: header, offset table, pixels */
    sgrt_image *img = random_image(64, 64, 9);
    const char *good = path_in_tmp("whole.exr");
    SGRT_ASSERT_OK(sgrt_image_write_exr(img, good, 0));
    size_t size = 0;
    char *bytes = read_all(good, &size);
    assert_non_null(bytes);
    const size_t cuts[] = {4, 40, 200, size / 2, size - 10};
    for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
        char name[64];
        snprintf(name, sizeof name, "cut%zu.exr", i);
        const char *cut = sgrt_test_write_file(name, bytes, cuts[i]);
        expect_read_error(cut, "truncated");
    }
    free(bytes);
    sgrt_image_destroy(img);

    /* damaged compressed pixel data (a smooth image, so ZIP really compresses
     * it; incompressible chunks are stored raw and damage there is undetectable) */
    img = make_image(64, 64);
    for (size_t i = 0; i < (size_t)64 * 64 * 4; i++)
        img->rgba[i] = (float)(i % 256) / 256.0f;
    SGRT_ASSERT_OK(sgrt_image_write_exr(img, good, 0));
    bytes = read_all(good, &size);
    assert_non_null(bytes);
    memset(bytes + size / 2, 0x5a, 64);
    expect_read_error(sgrt_test_write_file("damaged.exr", bytes, size), "damaged");
    free(bytes);
    sgrt_image_destroy(img);
}

/* ---- PNG -------------------------------------------------------------------- */

static void test_png_valid(void **state)
{
    (void)state;
    sgrt_image *img = make_image(5, 3);
    const float values[15] = {0.0f, 0.5f, 1.0f, 2.0f, -1.0f, NAN, INFINITY, -INFINITY,
                              0.0031308f, 0.001f, 0.25f, 0.75f, 0.18f, 1e-9f, 0.9999f};
    for (int i = 0; i < 15; i++) {
        img->rgba[4 * i + 0] = values[i];
        img->rgba[4 * i + 1] = 0.5f;
        img->rgba[4 * i + 2] = 1.0f - (float)i / 14.0f;
        img->rgba[4 * i + 3] = 1.0f;
    }
    const char *path = path_in_tmp("preview.png");
    uint64_t nonfinite = 99;
    SGRT_ASSERT_OK(sgrt_image_write_png_ex(img, path, &nonfinite));
    assert_int_equal(nonfinite, 3); /* NaN, +Inf, -Inf */

    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    assert_true(png_image_begin_read_from_file(&pi, path));
    assert_int_equal(pi.width, 5);
    assert_int_equal(pi.height, 3);
    assert_true((pi.format & PNG_FORMAT_FLAG_COLOR) && !(pi.format & PNG_FORMAT_FLAG_ALPHA));
    pi.format = PNG_FORMAT_RGB;
    uint8_t buf[5 * 3 * 3];
    assert_int_equal(PNG_IMAGE_SIZE(pi), sizeof buf);
    assert_true(png_image_finish_read(&pi, NULL, buf, 0, NULL));

    const uint8_t expect_r[15] = {0, 188, 255, 255, 0, 0, 255, 0, 10, 3, 137, 225, 118, 0, 255};
    for (int i = 0; i < 15; i++) {
        if (buf[3 * i] != expect_r[i])
            fail_msg("pixel %d: %g -> %u, expected %u", i, (double)values[i], buf[3 * i],
                     expect_r[i]);
        assert_int_equal(buf[3 * i + 1], 188);
        assert_int_equal(buf[3 * i + 2], sgrt_image_srgb8(1.0f - (float)i / 14.0f));
    }
    assert_int_equal(sgrt_image_srgb8(0.5f), 188);
    assert_int_equal(sgrt_image_srgb8(NAN), 0);
    assert_int_equal(sgrt_image_srgb8(INFINITY), 255);

    SGRT_ASSERT_OK(sgrt_image_write_png(img, path)); /* overwrite */
    char tmp[700];
    temp_path_of(path, tmp, sizeof tmp);
    assert_false(exists(tmp));
    sgrt_image_destroy(img);
}

/* ---- failed writes ----------------------------------------------------------- */

typedef sgrt_status (*writer_fn)(const sgrt_image *, const char *);

static sgrt_status write_exr_float(const sgrt_image *img, const char *path)
{
    return sgrt_image_write_exr(img, path, 0);
}

static sgrt_status write_exr_half(const sgrt_image *img, const char *path)
{
    return sgrt_image_write_exr(img, path, 1);
}

static const struct {
    writer_fn fn;
    const char *ext;
} writers[] = {{write_exr_float, "exr"}, {write_exr_half, "exr"}, {sgrt_image_write_png, "png"}};

static void test_write_unwritable(void **state)
{
    (void)state;
    sgrt_image *img = random_image(6, 6, 1);
    for (size_t i = 0; i < sizeof writers / sizeof writers[0]; i++) {
        char path[600], tmp[700];
        snprintf(path, sizeof path, "%s/no-such-dir/out.%s", sgrt_test_tmpdir(), writers[i].ext);
        temp_path_of(path, tmp, sizeof tmp);
        sgrt_clear_error();
        sgrt_status st = writers[i].fn(img, path);
        assert_int_equal(st, SGRT_ERR_IO);
        print_message("%s\n", sgrt_last_error());
        assert_non_null(strstr(sgrt_last_error(), path));
        assert_non_null(strstr(sgrt_last_error(), "No such file or directory"));
        assert_false(exists(path));
        assert_false(exists(tmp));
    }
    /* invalid arguments */
    assert_int_equal(sgrt_image_write_exr(NULL, path_in_tmp("x.exr"), 0),
                     SGRT_ERR_INVALID_ARGUMENT);
    assert_int_equal(sgrt_image_write_png(img, NULL), SGRT_ERR_INVALID_ARGUMENT);
    assert_int_equal(sgrt_image_write_png(img, ""), SGRT_ERR_INVALID_ARGUMENT);
    assert_false(exists(path_in_tmp("x.exr")));
    sgrt_image_destroy(img);
}

static void test_write_keeps_target(void **state)
{
    (void)state;
    sgrt_image *img = random_image(6, 6, 2);
    for (size_t i = 0; i < sizeof writers / sizeof writers[0]; i++) {
        /* 1. the temporary cannot be created (a directory is in its way):
         *    an existing target keeps its contents */
        char name[64];
        snprintf(name, sizeof name, "keep%zu.%s", i, writers[i].ext);
        const char *path = sgrt_test_write_text(name, "original contents");
        char tmp[700];
        temp_path_of(path, tmp, sizeof tmp);
        assert_int_equal(mkdir(tmp, 0700), 0);
        sgrt_clear_error();
        assert_int_equal(writers[i].fn(img, path), SGRT_ERR_IO);
        print_message("%s\n", sgrt_last_error());
        assert_non_null(strstr(sgrt_last_error(), path));
        size_t size = 0;
        char *text = read_all(path, &size);
        assert_non_null(text);
        assert_string_equal(text, "original contents");
        free(text);
        assert_int_equal(rmdir(tmp), 0);

        /* 2. the target is a directory: the temporary is written, the rename
         *    fails, the temporary is removed and the directory is untouched */
        char dir[600];
        snprintf(dir, sizeof dir, "%s/dir%zu.%s", sgrt_test_tmpdir(), i, writers[i].ext);
        assert_int_equal(mkdir(dir, 0700), 0);
        temp_path_of(dir, tmp, sizeof tmp);
        sgrt_clear_error();
        assert_int_equal(writers[i].fn(img, dir), SGRT_ERR_IO);
        print_message("%s\n", sgrt_last_error());
        assert_non_null(strstr(sgrt_last_error(), dir));
        assert_non_null(strstr(sgrt_last_error(), "directory"));
        assert_false(exists(tmp));
        struct stat st;
        assert_int_equal(stat(dir, &st), 0);
        assert_true(S_ISDIR(st.st_mode));
        assert_int_equal(rmdir(dir), 0);
    }
    sgrt_image_destroy(img);
}

static void test_write_disk_full(void **state)
{
    (void)state;
    /* The temporary name is a link to /dev/full: creating it works, every
     * write fails with ENOSPC, in the middle of the file (big image) or only
     * at the final flush (tiny PNG). The target keeps its contents and the
     * link is removed. */
    if (access("/dev/full", W_OK) != 0)
        skip();
    sgrt_image *big = random_image(256, 256, 4), *tiny = random_image(2, 2, 4);
    sgrt_image *images[2] = {big, tiny};
    for (size_t i = 0; i < sizeof writers / sizeof writers[0]; i++)
        for (int k = 0; k < 2; k++) {
            char name[64];
            snprintf(name, sizeof name, "full%zu%d.%s", i, k, writers[i].ext);
            const char *path = sgrt_test_write_text(name, "original contents");
            char tmp[700];
            temp_path_of(path, tmp, sizeof tmp);
            assert_int_equal(symlink("/dev/full", tmp), 0);
            sgrt_clear_error();
            assert_int_equal(writers[i].fn(images[k], path), SGRT_ERR_IO);
            print_message("%s\n", sgrt_last_error());
            assert_non_null(strstr(sgrt_last_error(), path));
            assert_non_null(strstr(sgrt_last_error(), "No space left on device"));
            struct stat st;
            assert_int_equal(lstat(tmp, &st), -1);
            size_t size = 0;
            char *text = read_all(path, &size);
            assert_non_null(text);
            assert_string_equal(text, "original contents");
            free(text);
        }
    sgrt_image_destroy(big);
    sgrt_image_destroy(tiny);
}

/* ---- comparison ----------------------------------------------------------------- */

static void test_compare(void **state)
{
    (void)state;
    sgrt_image *a = make_image(4, 5), *b = make_image(4, 5), *c = make_image(5, 4);
    for (size_t i = 0; i < 4 * 5 * 4; i++)
        a->rgba[i] = b->rgba[i] = 0.5f;
    assert_true(sgrt_image_rmse(a, b) == 0.0);
    assert_true(sgrt_image_rel_mse(a, b) == 0.0);
    assert_true(sgrt_image_max_abs_diff(a, b) == 0.0f);

    /* one channel off by 0.25 (exact in float), alpha differences are ignored */
    b->rgba[4 * 7 + 1] = 0.75f;
    b->rgba[4 * 3 + 3] = 100.0f;
    const double n = 4 * 5 * 3;
    assert_near(sgrt_image_rmse(a, b), sqrt(0.0625 / n), 1e-12);
    assert_near(sgrt_image_rmse(b, a), sqrt(0.0625 / n), 1e-12);
    assert_near(sgrt_image_rel_mse(a, b), 0.0625 / (0.75 * 0.75 + 0.01) / n, 1e-12);
    assert_near(sgrt_image_rel_mse(b, a), 0.0625 / (0.5 * 0.5 + 0.01) / n, 1e-12);
    assert_true(sgrt_image_max_abs_diff(a, b) == 0.25f);

    /* a zero reference pixel: denominator 0.01 */
    a->rgba[0] = 0.0f;
    b->rgba[0] = 0.1f;
    double expect = (0.0625 / (0.5 * 0.5 + 0.01) + 0.01 / 0.01) / n;
    assert_near(sgrt_image_rel_mse(b, a), expect, 1e-9);

    /* size mismatch and NULL: negative, with a message */
    sgrt_clear_error();
    assert_true(sgrt_image_rmse(a, c) < 0.0);
    assert_int_equal(sgrt_last_status(), SGRT_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(sgrt_last_error(), "4x5 and 5x4"));
    assert_true(sgrt_image_rel_mse(a, c) < 0.0);
    assert_true(sgrt_image_max_abs_diff(c, a) < 0.0f);
    assert_true(sgrt_image_rmse(NULL, a) < 0.0);

    /* non-finite values are not hidden */
    assert_int_equal(sgrt_image_count_nonfinite(a), 0);
    b->rgba[4 * 2 + 0] = NAN;
    b->rgba[4 * 9 + 2] = INFINITY;
    b->rgba[4 * 9 + 1] = -INFINITY; /* same pixel: counted once */
    b->rgba[4 * 11 + 3] = NAN;      /* alpha counts too */
    assert_int_equal(sgrt_image_count_nonfinite(b), 3);
    assert_int_equal(sgrt_image_count_nonfinite(NULL), 0);
    assert_true(isnan(sgrt_image_max_abs_diff(a, b)));
    assert_true(isnan(sgrt_image_rmse(a, b)));
    assert_false(isfinite(sgrt_image_rel_mse(b, a)));

    sgrt_image_destroy(a);
    sgrt_image_destroy(b);
    sgrt_image_destroy(c);
}

/* ---- progress ---------------------------------------------------------------------- */

static void test_progress(void **state)
{
    (void)state;
    /* the default: stderr, quiet for the first second, so nothing shows here */
    sgrt_progress *p = sgrt_progress_start("tiny", 3);
    assert_non_null(p);
    for (uint64_t i = 0; i <= 5; i++)
        sgrt_progress_update(p, i); /* beyond total: clamped */
    sgrt_progress_finish(p);
    sgrt_progress_update(NULL, 1);
    sgrt_progress_finish(NULL);
    p = sgrt_progress_start(NULL, 0);
    sgrt_progress_update(p, 0);
    sgrt_progress_finish(p);

    /* a non-terminal stream with no delay: one line now, then rate-limited, then the final line */
    FILE *f = tmpfile();
    assert_non_null(f);
    p = sgrt_progress_start_on(f, "render", 200, 0.0);
    sgrt_progress_update(p, 100);
    sgrt_progress_update(p, 150); /* within 5 s of the last line: not printed */
    sgrt_progress_update(p, 200);
    sgrt_progress_finish(p);
    long n = ftell(f);
    assert_true(n > 0 && n < 1000);
    char text[1000];
    rewind(f);
    size_t got = fread(text, 1, sizeof text - 1, f);
    text[got] = '\0';
    fclose(f);
    print_message("%s", text);
    assert_non_null(strstr(text, "render [##########..........]  50%"));
    assert_non_null(strstr(text, "ETA"));
    assert_null(strstr(text, " 75%"));
    assert_non_null(strstr(text, "render [####################] 100%  done in"));
    assert_null(strchr(text, '\r'));
    assert_true(text[got - 1] == '\n');

    /* still within the quiet time: nothing written, nothing on finish */
    f = tmpfile();
    assert_non_null(f);
    p = sgrt_progress_start_on(f, "quiet", 10, 60.0);
    sgrt_progress_update(p, 5);
    sgrt_progress_finish(p);
    assert_int_equal(ftell(f), 0);
    fclose(f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_create_destroy),
        cmocka_unit_test(test_exr_float_roundtrip),
        cmocka_unit_test(test_exr_half_roundtrip),
        cmocka_unit_test(test_exr_rgb_only),
        cmocka_unit_test(test_exr_bad_files),
        cmocka_unit_test(test_png_valid),
        cmocka_unit_test(test_write_unwritable),
        cmocka_unit_test(test_write_keeps_target),
        cmocka_unit_test(test_write_disk_full),
        cmocka_unit_test(test_compare),
        cmocka_unit_test(test_progress),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
