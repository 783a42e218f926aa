/* test_layout.c — the device's view of every shared layout equals the host's. */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

#include "accel/accel.h"
#include "cl/device_scene.h"
#include "support.h"

static void test_layout_matches_device(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    /* Host values, in SGRT_LAYOUT_PROBE_LIST order. */
    unsigned host[SGRT_LAYOUT_PROBE_WORDS], n = 0;
    const char *names[SGRT_LAYOUT_PROBE_WORDS];
#define S_(type) names[n] = "sizeof " #type, host[n++] = (unsigned)sizeof(type);
#define O_(type, member) names[n] = "offsetof " #type "." #member, host[n++] = (unsigned)offsetof(type, member);
    SGRT_LAYOUT_PROBE_LIST(S_, O_)
#undef S_
#undef O_
    assert_true(n < SGRT_LAYOUT_PROBE_WORDS);

    sgrt_accel_params params = {0};
    sgrt_scene *scene = NULL;
    sgrt_accel *accel = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin("one-triangle", &scene));
    SGRT_ASSERT_OK(sgrt_accel_build(scene, SGRT_ACCEL_BRUTE, &params, &accel));
    char options[SGRT_OPTIONS_MAX];
    SGRT_ASSERT_OK(sgrt_build_options(accel, 0, 0, options, sizeof options));
    cl_program program;
    SGRT_ASSERT_OK(sgrt_program_get(ctx, options, &program));
    cl_int err;
    cl_kernel k = clCreateKernel(program, "sgrt_layout_probe", &err);
    assert_int_equal(err, CL_SUCCESS);
    cl_mem out = clCreateBuffer(ctx->context, CL_MEM_WRITE_ONLY, SGRT_LAYOUT_PROBE_WORDS * 4, NULL, &err);
    assert_int_equal(err, CL_SUCCESS);
    assert_int_equal(clSetKernelArg(k, 0, sizeof out, &out), CL_SUCCESS);
    size_t global = 1;
    SGRT_ASSERT_OK(sgrt_run_kernel(ctx, k, 1, NULL, &global, NULL, NULL));
    cl_uint dev[SGRT_LAYOUT_PROBE_WORDS];
    assert_int_equal(clEnqueueReadBuffer(ctx->queue, out, CL_TRUE, 0, sizeof dev, dev, 0, NULL, NULL), CL_SUCCESS);
    assert_int_equal(dev[SGRT_LAYOUT_PROBE_WORDS - 1], n);
    for (unsigned i = 0; i < n; ++i) {
        print_message("%-40s host %4u device %4u\n", names[i], host[i], dev[i]);
        assert_int_equal(host[i], dev[i]);
    }
    clReleaseMemObject(out);
    clReleaseKernel(k);
    sgrt_accel_destroy(accel);
    sgrt_scene_destroy(scene);
}

/* The constants kernels index node buffers with agree with the structs
 * (whose host offsets the device's must equal, test above). */
static void test_layout_constants_match_structs(void **state)
{
    (void)state;
    assert_int_equal(sizeof(sgrt_bvh_node), SGRT_BVH_NODE_BYTES);
    assert_int_equal(sizeof(sgrt_bvh_node), 4 * SGRT_BVH_SLOT_FLOATS);
    assert_int_equal(sizeof(sgrt_bvh_pair), SGRT_BVH_PAIR_BYTES);
    assert_int_equal(sizeof(sgrt_bvh_pair), 2 * SGRT_BVH_NODE_BYTES);
    assert_int_equal(offsetof(sgrt_bvh_node, hi_x), 4 * SGRT_BVH_ROOT_HI);
    assert_int_equal(offsetof(sgrt_bvh_node, word0), 4 * SGRT_BVH_ROOT_WORD0);
    assert_int_equal(offsetof(sgrt_bvh_node, word1), 4 * SGRT_BVH_ROOT_WORD1);
    assert_int_equal(offsetof(sgrt_bvh_pair, lo_x), 4 * SGRT_BVH_PAIR_LO(0));
    assert_int_equal(offsetof(sgrt_bvh_pair, hi_x), 4 * SGRT_BVH_PAIR_HI(0));
    assert_int_equal(offsetof(sgrt_bvh_pair, lo_y), 4 * SGRT_BVH_PAIR_LO(1));
    assert_int_equal(offsetof(sgrt_bvh_pair, hi_y), 4 * SGRT_BVH_PAIR_HI(1));
    assert_int_equal(offsetof(sgrt_bvh_pair, lo_z), 4 * SGRT_BVH_PAIR_LO(2));
    assert_int_equal(offsetof(sgrt_bvh_pair, hi_z), 4 * SGRT_BVH_PAIR_HI(2));
    assert_int_equal(offsetof(sgrt_bvh_pair, word0), 4 * SGRT_BVH_PAIR_WORD0);
    assert_int_equal(offsetof(sgrt_bvh_pair, word1), 4 * SGRT_BVH_PAIR_WORD1);
    assert_int_equal(sizeof(sgrt_kd_node), SGRT_KD_NODE_BYTES);
    assert_int_equal(2 * sizeof(sgrt_u32), SGRT_SG_NODE_BYTES);
    assert_true(SGRT_KD_BOX_HI + 3u <= SGRT_KD_BOX_FLOATS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_layout_matches_device),
                                       cmocka_unit_test(test_layout_constants_match_structs)};
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
