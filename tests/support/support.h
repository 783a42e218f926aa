/* support.h — small helpers shared by the cmocka tests. */
#ifndef SGRT_TEST_SUPPORT_H
#define SGRT_TEST_SUPPORT_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "sgrt/sgrt.h"

typedef struct sgrt_device_scene sgrt_device_scene;

/** A fresh temporary directory for this test process (created once, mkdtemp). */
const char *sgrt_test_tmpdir(void);
/** Write bytes to tmpdir/name and return the full path (static buffer ring). */
const char *sgrt_test_write_file(const char *name, const void *data, size_t bytes);
/** Same for a NUL-terminated text. */
const char *sgrt_test_write_text(const char *name, const char *text);
/** The file at path reads back as exactly these n rays (a .rays file) or,
 *  with rays NULL, these n hits (a .hits file), bit for bit. */
void sgrt_test_file_holds(const char *path, const sgrt_ray *rays, const sgrt_hit *hits, uint32_t n);
/** Run a shell command, capture stdout+stderr into out (cap bytes); returns exit status. */
int sgrt_test_run(const char *cmd, char *out, size_t cap);
/** Fail the test with sgrt_last_error() when st != SGRT_OK. */
#define SGRT_ASSERT_OK(st)                                                                   \
    do {                                                                                     \
        sgrt_status st_ = (st);                                                              \
        if (st_ != SGRT_OK)                                                                  \
            fail_msg("%s failed: %s: %s", #st, sgrt_status_name(st_), sgrt_last_error());    \
    } while (0)
/** The default OpenCL device for kernel tests (PoCL here, or
 *  SGRT_TEST_DEVICE), opened once per test process and shared by its cases
 *  (and so are the programs it builds). Never NULL inside a test: when there
 *  is no device the calling test is skipped, or fails under
 *  SGRT_REQUIRE_DEVICE=1 (.ci/run: in CI a kernel test must not pass as
 *  skipped), through sgrt_test_need_device. */
sgrt_context *sgrt_test_context(void);
/** The one way a test gives up for lack of a device: returns when ctx is
 *  not NULL; else skips the test, or fails it under SGRT_REQUIRE_DEVICE=1.
 *  For a test that opens its own context, and for cases that need the
 *  device without using the shared context
 *  (sgrt_test_need_device(sgrt_test_context())). */
void sgrt_test_need_device(const sgrt_context *ctx);
/** Destroy the shared context if one was opened (from main, after the
 *  group: it opens nothing, so it neither skips nor fails). */
void sgrt_test_context_release(void);

/* ---- test tiers ---------------------------------------------------------
 * Default tier (scripts/test.sh): kernel builds are shared between cases,
 * scenes, structures and test executables (sgrt_test_device_scene), and the
 * slowest cases wait for the full tier. Full tier (SGRT_TEST_TIER=full,
 * .ci/run): every case, and every program with the stack its tree needs, as
 * the library builds it. */
/** 1 under SGRT_TEST_TIER=full. */
int sgrt_test_full_tier(void);
/** First call of a case of the full tier only: skips it (with a message
 *  naming the variable) in the default tier. */
void sgrt_test_full_tier_only(void);
/** sgrt_device_scene_create for the checks: in the default tier the
 *  program's stack (SGRT_STACK_SIZE) is rounded up to a power of two, at
 *  least SGRT_TEST_SHARED_STACK, so that one program serves every tree of a
 *  structure and mode up to that depth (a larger stack changes no hit): the
 *  trees of every built-in scene at the default parameters fit in 128
 *  entries; in the full tier the stack the tree needs. Checks of the stack
 *  bound itself (the deepest trees) call sgrt_device_scene_create. */
#define SGRT_TEST_SHARED_STACK 128u
sgrt_status sgrt_test_device_scene(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                   uint32_t features, sgrt_device_scene **out);
/** The stack sgrt_test_device_scene builds accel's programs with. */
uint32_t sgrt_test_shared_stack(const sgrt_accel *accel);
/** The build options of the program sgrt_test_device_scene would use
 *  (tests/kernel/programs.c builds them ahead of the kernel tests). */
sgrt_status sgrt_test_program_options(const sgrt_context *ctx, const sgrt_accel *accel, uint32_t features,
                                      char *out, size_t cap);
/** Uniform random float in [0, 1) from a 64-bit state (splitmix64). */
float sgrt_test_rand(uint64_t *state);

/** The scene file at path, loaded with the default options (the test fails
 *  otherwise). Caller destroys. */
sgrt_scene *sgrt_test_load(const char *path);
/** Loading path (default options) fails with status want, leaves no
 *  scene, and the message contains a and b (each may be NULL). */
void sgrt_test_load_fails(const char *path, sgrt_status want, const char *a, const char *b);
/** A triangle soup for builder tests: nt triangles of three own vertices
 *  each (triangle t: vertices 3t .. 3t + 2, all at the origin until the
 *  caller sets s->vertices[9 t ...]), material 0. Caller destroys. */
sgrt_scene *sgrt_test_soup(const char *name, uint32_t nt);
/** nt triangles all in one point (1e7, 0, 0): no axis to split. Caller
 *  destroys. */
sgrt_scene *sgrt_test_point_scene(uint32_t nt);
/** The q-th of 7 test points of triangle t (q 0..2 its vertices, 3 its
 *  centroid, 4..6 uniform inside from *seed), in double precision. */
void sgrt_test_triangle_point(const sgrt_scene *scene, uint32_t t, int q, uint64_t *seed, double p[3]);
/** fn(arg, t, p) for the 7 test points p of every triangle t in turn
 *  (sgrt_test_triangle_point, *seed starting at seed). */
void sgrt_test_each_triangle_point(const sgrt_scene *scene, uint64_t seed,
                                   void (*fn)(const void *arg, uint32_t t, const double p[3]), const void *arg);
/** A tree walk reaches node: one of num nodes, not reached before (seen
 *  marks the nodes reached). */
void sgrt_test_visit(uint8_t *seen, uint64_t num, uint64_t node);
/** Two builds of one scene made the same arrays: every buffer byte for
 *  byte, the device triangle order and the build options. */
void sgrt_test_same_arrays(const sgrt_accel *a, const sgrt_accel *b);
/** The build of `type` with p is refused: SGRT_ERR_INVALID_ARGUMENT, no
 *  accel, and sgrt_last_error() contains `what`. */
void sgrt_test_refused(const sgrt_scene *scene, sgrt_accel_type type, const sgrt_accel_params *p, const char *what);
/** Two triangles sharing a vertex at the origin keep a cell around the
 *  vertex full at every level: the deepest Splitted Grid the builder can
 *  make. Caller destroys. */
sgrt_scene *sgrt_test_sg_deep_scene(void);
/** n rays at sgrt_test_sg_deep_scene's shared vertex from all sides, aimed
 *  at points of its triangles 2^-(i % 61) from it (every level of the
 *  tree) or at the vertex itself (seed 9). Caller frees. */
sgrt_ray *sgrt_test_sg_deep_rays(const sgrt_scene *deep, uint32_t n);
/** The deepest tree of the SG family: `type` built with p over
 *  sgrt_test_sg_deep_scene reaches depth 32 or more, its stack has at most
 *  max_depth * (resolution - 1) entries (exactly that with stack_exact),
 *  and 256 sgrt_test_sg_deep_rays agree hit for hit with the brute-force
 *  kernel on exactly the stack the tree needs (the check of the bound). */
void sgrt_test_sg_deepest(sgrt_accel_type type, const sgrt_accel_params *p, int stack_exact);
/** n triangles at scales 2^-i around the origin: the LSG's midpoint grid
 *  peels one off per level, so the tree reaches the depth limit. */
sgrt_scene *sgrt_test_lsg_deep_scene(uint32_t n);

/** An axis-aligned grid of g x g unit squares on the floor (y = 0) and as
 *  many on a wall (z = g): every triangle edge lies on a cell border of a
 *  uniform grid of r = 8. Caller destroys. */
sgrt_scene *sgrt_test_grid_scene(int g);
/** Rays for sgrt_test_grid_scene(16): axis-parallel rays along the grid
 *  lines (cell borders), through vertices and in the floor's and wall's
 *  planes (the in-plane ones repeated, in the full tier only), and 256
 *  random rays (*n_near of them); then 512 rays from 1e5
 *  away aimed at inner grid vertices (*n in all), where a few ulp of t
 *  exceed a builder's pad and only the kernels' interval widening keeps
 *  the hit's cell visited (for the comparison with the brute-force kernel:
 *  the oracle's tolerance is not made for them). Caller frees. */
sgrt_ray *sgrt_test_grid_rays(const sgrt_scene *grid, uint32_t *n_near, uint32_t *n);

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
/** Every mode of sgrt_test_check_built: closest and any hit, single-ray and
 *  packet kernel. */
void sgrt_test_check_modes(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                           const sgrt_ray *rays, uint32_t count, uint32_t max_grazing);
/** Trace rays with a built structure (closest, or any hit when occluded;
 *  packet kernel when packet) through sgrt_test_device_scene. Caller frees. */
sgrt_hit *sgrt_test_trace(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                          const sgrt_ray *rays, uint32_t count, int occluded, int packet);
/** The oracle's answers (closest hit, or any hit when occluded; a miss as
 *  SGRT_NO_HIT), computed once for every structure and kernel that is
 *  compared with them. Caller frees. */
sgrt_hit *sgrt_test_oracle_hits(const sgrt_scene *scene, const sgrt_ray *rays, uint32_t count, int occluded);
/** The comparison of sgrt_test_check_built on traced hits and the oracle's
 *  answers ref; `what` names the structure and kernel in the message. */
void sgrt_test_check_hits(const sgrt_scene *scene, const sgrt_ray *rays, uint32_t count, int occluded,
                          const sgrt_hit *hits, const sgrt_hit *ref, uint32_t max_grazing, const char *what);
/** Hits against the brute-force kernel's (the same float triangle test, so
 *  no allowance for grazing rays): the same hit or miss, and for closest
 *  hits the same t. With oracle_fallback a disagreement is settled by the
 *  oracle instead (hit or miss as the oracle, t within 1e-5 relative): for
 *  rays where the brute-force kernel reports noise-level hits that a tree
 *  rightly never tests (the kD-tree's clipped cells). */
void sgrt_test_compare_brute(const sgrt_scene *scene, const sgrt_ray *rays, uint32_t count, int occluded,
                             const sgrt_hit *hits, const sgrt_hit *brute, int oracle_fallback, const char *what);
/** Flags of sgrt_test_check_vs_brute: a disagreement is settled by the
 *  oracle (sgrt_test_compare_brute); accel's programs get the stack its
 *  tree needs in every tier (checks of the stack bound). */
#define SGRT_TEST_ORACLE_FALLBACK 1u
#define SGRT_TEST_EXACT_STACK 2u
/** Trace the rays with a built accel (single-ray and packet kernel,
 *  closest and any hit) and with the brute-force kernel, and compare them
 *  (sgrt_test_compare_brute). */
void sgrt_test_check_vs_brute(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                              const sgrt_ray *rays, uint32_t count, unsigned flags);
/** The parameter case of a structure's own test: over random:2000, build
 *  `type` with each of the np parameter sets ps and check 512 random rays
 *  (seed 5) in every mode against the oracle (sgrt_test_check_modes, 4
 *  grazing rays), and with vs_brute against the brute-force kernel
 *  (sgrt_test_check_vs_brute). */
void sgrt_test_check_params(sgrt_accel_type type, const sgrt_accel_params *ps, uint32_t np, int vs_brute);
/** Build `type` with params and run sgrt_test_check_vs_brute. */
void sgrt_test_build_vs_brute(sgrt_context *ctx, const sgrt_scene *scene, sgrt_accel_type type,
                              const sgrt_accel_params *params, const sgrt_ray *rays, uint32_t count,
                              unsigned flags);
/** Axis-parallel rays exactly on planes of a built tree (coordinate
 *  coords[i] along axis axes[i]: split planes, cell borders, box faces):
 *  per plane 12 along the other two axes, both ways, from inside the scene
 *  box, from vertex coordinates and from outside, with +0.0 or -0.0 in the
 *  other components; then one per plane along its own axis from the scene
 *  box's centre (seed 77; *count rays, at most 13 nc). Caller frees. */
sgrt_ray *sgrt_test_plane_rays(const sgrt_scene *scene, const float *coords, const uint32_t *axes, uint32_t nc,
                               uint32_t *count);
/** check(ctx, scene) on each built-in scene of the rays on a tree's planes
 *  (cornell, plane-grid, cube, random:1000, teapot-in-stadium). */
void sgrt_test_each_plane_scene(void (*check)(sgrt_context *ctx, const sgrt_scene *scene));
/** A built-in scene (fails the test when the name is unknown). Caller destroys. */
sgrt_scene *sgrt_test_builtin(const char *name);
/** Concatenate two ray sets (frees neither). Caller frees. */
sgrt_ray *sgrt_test_join_rays(const sgrt_ray *a, uint32_t na, const sgrt_ray *b, uint32_t nb);

#endif
