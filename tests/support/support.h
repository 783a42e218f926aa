/* support.h — small helpers shared by the cmocka tests. */
#ifndef SGRT_TEST_SUPPORT_H
#define SGRT_TEST_SUPPORT_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "sgrt/sgrt.h"

/** A fresh temporary directory for this test process (created once, mkdtemp). */
const char *sgrt_test_tmpdir(void);
/** Write bytes to tmpdir/name and return the full path (static buffer ring). */
const char *sgrt_test_write_file(const char *name, const void *data, size_t bytes);
/** Same for a NUL-terminated text. */
const char *sgrt_test_write_text(const char *name, const char *text);
/** Run a shell command, capture stdout+stderr into out (cap bytes); returns exit status. */
int sgrt_test_run(const char *cmd, char *out, size_t cap);
/** Fail the test with sgrt_last_error() when st != SGRT_OK. */
#define SGRT_ASSERT_OK(st)                                                                   \
    do {                                                                                     \
        sgrt_status st_ = (st);                                                              \
        if (st_ != SGRT_OK)                                                                  \
            fail_msg("%s failed: %s: %s", #st, sgrt_status_name(st_), sgrt_last_error());    \
    } while (0)
/** Open the default OpenCL device for kernel tests (PoCL here); skips the test when none. */
sgrt_context *sgrt_test_context(void);
/** Uniform random float in [0, 1) from a 64-bit state (splitmix64). */
float sgrt_test_rand(uint64_t *state);

/** Two triangles sharing a vertex at the origin keep a cell around the
 *  vertex full at every level: the deepest Splitted Grid the builder can
 *  make. Caller destroys. */
sgrt_scene *sgrt_test_sg_deep_scene(void);
/** n triangles at scales 2^-i around the origin: the LSG's midpoint grid
 *  peels one off per level, so the tree reaches the depth limit. */
sgrt_scene *sgrt_test_lsg_deep_scene(uint32_t n);

/* ---- structure checks against the host oracle ------------------------- */
/** Random rays: origins uniform in the scene's bounding box grown by 10%
 *  (a flat axis gets a quarter of the largest extent),
 *  directions uniform on the sphere, [0, inf). Caller frees. */
sgrt_ray *sgrt_test_random_rays(const sgrt_scene *scene, uint32_t count, uint64_t seed);
/** The scene camera's primary rays at w x h in sgrt_rays_primary's order
 *  (4x4 pixel tiles, one packet each, in Morton order); w and h multiples
 *  of 4. Caller frees. */
sgrt_ray *sgrt_test_camera_rays(const sgrt_scene *scene, uint32_t w, uint32_t h);
/** Build `type` over the scene, trace the rays on the device (closest, or
 *  any hit when occluded; packet kernel when packet), and compare with the
 *  double-precision oracle: hit/miss identical, t within
 *  sgrt_oracle_t_tolerance (1e-5 of the scale float rounding works at; any
 *  hit: occlusion identical and the hit's t in range). A disagreement on a
 *  ray that grazes an edge within 1e-6 of the oracle's barycentric margin
 *  is counted as grazing, not as an error, and at most max_grazing are
 *  allowed. Fails the test with the first bad ray printed. */
void sgrt_test_check_accel(sgrt_context *ctx, const sgrt_scene *scene, sgrt_accel_type type,
                           const sgrt_accel_params *params, const sgrt_ray *rays, uint32_t count, int occluded,
                           int packet, uint32_t max_grazing);
/** Trace the rays with the single-ray and the packet kernel of a built
 *  structure (closest hit, or any hit when occluded) and fail the test on
 *  the first ray where they differ: the same t (closest hit), the same
 *  hit/miss (any hit). */
void sgrt_test_packet_equals_single(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                    const sgrt_ray *rays, uint32_t count, int occluded);
/** The same check on an already built structure (build once, check every
 *  mode: builds dominate the tests' time, under sanitizers above all). */
void sgrt_test_check_built(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                           const sgrt_ray *rays, uint32_t count, int occluded, int packet, uint32_t max_grazing);

#endif
