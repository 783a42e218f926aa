/* test_fuzz_ply_face_count.c — regression for the first finding of
 * tests/fuzz/fuzz_ply: a PLY face whose list count is huge
 * (0xFF000000 with a uint count type, or a big number in ASCII) made
 * host/scene/ply.c allocate count x 4 bytes for the polygon (16 GiB: an
 * out-of-memory abort under the fuzzer) before noticing that the file ends.
 * Now a count larger than the bytes left is a truncated file, reported with
 * the element, record and byte offset, before any allocation.
 *
 * Under AddressSanitizer the allocator returns NULL above 1 GiB instead of
 * aborting, so the old behaviour would show up as SGRT_ERR_OUT_OF_MEMORY;
 * without it, the address space is limited to 1 GiB above the current use
 * for the same effect. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "scene/scene.h"
#include "support.h"

#if defined(__SANITIZE_ADDRESS__)
#define SGRT_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SGRT_TEST_ASAN 1
#endif
#endif

#ifdef SGRT_TEST_ASAN
const char *__asan_default_options(void);
const char *__asan_default_options(void) { return "allocator_may_return_null=1:max_allocation_size_mb=1024"; }
#endif

static void limit_memory(void)
{
#ifndef SGRT_TEST_ASAN
    FILE *f = fopen("/proc/self/statm", "r");
    unsigned long pages = 0;
    if (f) {
        if (fscanf(f, "%lu", &pages) != 1)
            pages = 0;
        fclose(f);
    }
    struct rlimit rl;
    rl.rlim_cur = rl.rlim_max = (rlim_t)pages * 4096u + (1ul << 30);
    if (pages)
        setrlimit(RLIMIT_AS, &rl);
#endif
}

static sgrt_status load_ply(const char *name, const void *data, size_t bytes)
{
    const char *path = sgrt_test_write_file(name, data, bytes);
    sgrt_scene *s = sgrt_scene_alloc(path);
    assert_non_null(s);
    sgrt_status st = sgrt_load_ply(s, path);
    sgrt_scene_destroy(s);
    return st;
}

static void test_binary_huge_list_count(void **state)
{
    (void)state;
    static const char header[] = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                                 "property float y\nproperty float z\nelement face 1\n"
                                 "property list uint int vertex_indices\nend_header\n";
    unsigned char buf[256];
    size_t n = strlen(header);
    memcpy(buf, header, n);
    float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    memcpy(buf + n, v, sizeof v);
    n += sizeof v;
    const unsigned char count[4] = {0x00, 0x00, 0x00, 0xff}; /* 0xFF000000 */
    memcpy(buf + n, count, 4);
    n += 4;
    memset(buf + n, 0, 12); /* three indices, then the file ends */
    n += 12;
    sgrt_status st = load_ply("huge-count.ply", buf, n);
    assert_int_equal(st, SGRT_ERR_PARSE);
    assert_non_null(strstr(sgrt_last_error(), "file truncated in element 'face' record 0"));
}

static void test_ascii_huge_list_count(void **state)
{
    (void)state;
    const char *text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1\nproperty list uint uint vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n";
    sgrt_status st = load_ply("huge-count-ascii.ply", text, strlen(text));
    assert_int_equal(st, SGRT_ERR_PARSE);
    assert_non_null(strstr(sgrt_last_error(), "file ends in element 'face' record 0"));
}

/* The fuzzer's own input (committed in the seed corpus). */
static void test_fuzz_artifact(void **state)
{
    (void)state;
    const char *path = SGRT_SOURCE_DIR "/tests/fuzz/corpus/ply/regress-oom-face-count.ply";
    sgrt_scene *s = sgrt_scene_alloc(path);
    assert_non_null(s);
    sgrt_status st = sgrt_load_ply(s, path);
    sgrt_scene_destroy(s);
    assert_int_equal(st, SGRT_ERR_PARSE);
}

/* A valid polygon with a moderate count still loads (the check is exact:
 * a count equal to the bytes left is allowed through to the reader). */
static void test_valid_polygon_still_loads(void **state)
{
    (void)state;
    const char *text = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                       "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
    const char *path = sgrt_test_write_text("quad.ply", text);
    sgrt_scene *s = sgrt_scene_alloc(path);
    SGRT_ASSERT_OK(sgrt_load_ply(s, path));
    assert_int_equal(s->num_triangles, 2);
    sgrt_scene_destroy(s);
}

int main(void)
{
    limit_memory();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_binary_huge_list_count),
        cmocka_unit_test(test_ascii_huge_list_count),
        cmocka_unit_test(test_fuzz_artifact),
        cmocka_unit_test(test_valid_polygon_still_loads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
