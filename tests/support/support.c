/* support.c — helpers shared by the cmocka tests. */
#define _POSIX_C_SOURCE 200809L
#include "support.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

/* SGRT_TEST_FILTER=PATTERN runs only the cases whose name matches (cmocka's
 * '*' and '?' wildcards), in every test executable: long runs such as
 * scripts/valgrind.sh can be split case by case. SGRT_TEST_SKIP=PATTERN
 * leaves the matching cases out (CMakeLists.txt splits test_conformance
 * into two CTest tests with the pair). */
__attribute__((constructor)) static void sgrt_test_filter_from_env(void)
{
    const char *f = getenv("SGRT_TEST_FILTER");
    if (f && *f)
        cmocka_set_test_filter(f);
    const char *k = getenv("SGRT_TEST_SKIP");
    if (k && *k)
        cmocka_set_skip_filter(k);
}

static char tmpdir[256];

static void remove_tmpdir(void)
{
    char cmd[300];
    if (tmpdir[0] && !getenv("SGRT_TEST_KEEP")) {
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
        if (system(cmd) != 0)
            fprintf(stderr, "warning: could not remove %s\n", tmpdir);
    }
}

const char *sgrt_test_tmpdir(void)
{
    if (!tmpdir[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(tmpdir, sizeof tmpdir, "%s/sgrt-test-XXXXXX", base ? base : "/tmp");
        if (!mkdtemp(tmpdir)) {
            perror("mkdtemp");
            tmpdir[0] = '\0';
            return "/tmp";
        }
        atexit(remove_tmpdir);
    }
    return tmpdir;
}

const char *sgrt_test_write_file(const char *name, const void *data, size_t bytes)
{
    static char ring[8][512];
    static int next;
    char *path = ring[next++ & 7];
    snprintf(path, 512, "%s/%s", sgrt_test_tmpdir(), name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, bytes, f) != bytes)
        fail_msg("cannot write %s", path);
    fclose(f);
    return path;
}

const char *sgrt_test_write_text(const char *name, const char *text)
{
    return sgrt_test_write_file(name, text, strlen(text));
}

void sgrt_test_file_holds(const char *path, const sgrt_ray *rays, const sgrt_hit *hits, uint32_t n)
{
    sgrt_ray *rays_back = NULL;
    sgrt_hit *hits_back = NULL;
    uint32_t count = 0;
    SGRT_ASSERT_OK(rays ? sgrt_rays_read(path, &rays_back, &count) : sgrt_hits_read(path, &hits_back, &count));
    assert_int_equal(count, n);
    if (rays)
        assert_memory_equal(rays_back, rays, (size_t)n * sizeof *rays);
    else
        assert_memory_equal(hits_back, hits, (size_t)n * sizeof *hits);
    free(rays_back);
    free(hits_back);
}

int sgrt_test_run(const char *cmd, char *out, size_t cap)
{
    char full[4096];
    snprintf(full, sizeof full, "%s 2>&1", cmd);
    FILE *p = popen(full, "r");
    if (!p)
        return -1;
    size_t n = 0;
    if (out && cap) {
        n = fread(out, 1, cap - 1, p);
        out[n] = '\0';
    }
    char sink[4096];
    while (fread(sink, 1, sizeof sink, p) > 0) {
    }
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

static int env_is(const char *name, const char *value)
{
    const char *e = getenv(name);
    return e && strcmp(e, value) == 0;
}

static sgrt_context *shared_ctx;

sgrt_context *sgrt_test_context(void)
{
    if (!shared_ctx) {
        sgrt_context_options opt = {0};
        opt.device = getenv("SGRT_TEST_DEVICE");
        if (sgrt_context_create(&opt, &shared_ctx) != SGRT_OK) {
            print_message("no OpenCL device: %s\n", sgrt_last_error());
            shared_ctx = NULL;
            sgrt_test_need_device(NULL);
        }
    }
    return shared_ctx;
}

void sgrt_test_need_device(const sgrt_context *ctx)
{
    if (ctx)
        return;
    if (env_is("SGRT_REQUIRE_DEVICE", "1"))
        fail_msg("no OpenCL device, and SGRT_REQUIRE_DEVICE=1 makes that a failure: %s", sgrt_last_error());
    skip();
}

void sgrt_test_context_release(void)
{
    sgrt_context_destroy(shared_ctx);
    shared_ctx = NULL;
}

int sgrt_test_full_tier(void)
{
    return env_is("SGRT_TEST_TIER", "full");
}

void sgrt_test_full_tier_only(void)
{
    if (sgrt_test_full_tier())
        return;
    print_message("full tier only: SGRT_TEST_TIER=full runs this case (.ci/run does)\n");
    skip();
}

float sgrt_test_rand(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (float)(z >> 40) * (1.0f / 16777216.0f);
}

/* ---- structure checks against the host oracle ------------------------- */
#include <math.h>

#include "accel/accel.h"
#include "reference/oracle.h"
#include "cl/device_scene.h"
#include "cl/trace_internal.h"
#include "render/rays.h"
#include "scene/scene.h"

sgrt_ray *sgrt_test_random_rays(const sgrt_scene *scene, uint32_t count, uint64_t seed)
{
    float lo[3], hi[3];
    sgrt_scene_bounds(scene, lo, hi);
    for (int k = 0; k < 3; ++k)
        if (!(lo[k] <= hi[k]))
            lo[k] = -1.0f, hi[k] = 1.0f;
    sgrt_ray *rays = calloc(count ? count : 1, sizeof *rays);
    assert_non_null(rays);
    /* A flat scene gets some thickness, so that origins do not all lie in
     * its plane (rays starting on a surface are a case of their own). */
    float maxext = fmaxf(hi[0] - lo[0], fmaxf(hi[1] - lo[1], hi[2] - lo[2]));
    if (!(maxext > 0.0f))
        maxext = 1.0f;
    for (uint32_t i = 0; i < count; ++i) {
        float o[3], d[3];
        for (int k = 0; k < 3; ++k) {
            float ext = fmaxf(hi[k] - lo[k], 0.25f * maxext);
            o[k] = lo[k] - 0.1f * ext + 1.2f * ext * sgrt_test_rand(&seed);
        }
        float z = 2.0f * sgrt_test_rand(&seed) - 1.0f, phi = 6.2831853f * sgrt_test_rand(&seed);
        float r = sqrtf(fmaxf(0.0f, 1.0f - z * z));
        d[0] = r * cosf(phi);
        d[1] = r * sinf(phi);
        d[2] = z;
        rays[i] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    return rays;
}

sgrt_ray *sgrt_test_camera_rays(const sgrt_scene *scene, uint32_t w, uint32_t h)
{
    sgrt_ray *rays = NULL;
    uint32_t n = 0;
    SGRT_ASSERT_OK(sgrt_rays_primary(scene, w, h, &rays, &n));
    assert_int_equal(n, w * h);
    return rays;
}

/* Where the ray meets triangle i's plane (double precision): *t and the
 * barycentric weights of that point (any sign). 0 when the ray is parallel
 * to the plane, the triangle is degenerate, or the point is outside the
 * ray's [tmin, tmax] (widened by 1e-6 relative). */
static int plane_hit(const sgrt_scene *s, const sgrt_ray *ray, uint32_t i, double *t_out, double bary[3])
{
    const float *a = &s->vertices[3 * s->indices[3 * i]], *b = &s->vertices[3 * s->indices[3 * i + 1]],
                *c = &s->vertices[3 * s->indices[3 * i + 2]];
    double e1[3], e2[3], n[3], o[3] = {ray->ox - a[0], ray->oy - a[1], ray->oz - a[2]};
    double d[3] = {ray->dx, ray->dy, ray->dz};
    for (int k = 0; k < 3; ++k)
        e1[k] = (double)b[k] - a[k], e2[k] = (double)c[k] - a[k];
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
    if (fabs(dn) < 1e-300)
        return 0;
    double t = -(o[0] * n[0] + o[1] * n[1] + o[2] * n[2]) / dn;
    if (t < ray->tmin - 1e-6 * fabs(t) || t > ray->tmax * (1 + 1e-6))
        return 0;
    double p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
    double d00 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2], d01 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
    double d11 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
    double d20 = p[0] * e1[0] + p[1] * e1[1] + p[2] * e1[2], d21 = p[0] * e2[0] + p[1] * e2[1] + p[2] * e2[2];
    double den = d00 * d11 - d01 * d01;
    if (fabs(den) < 1e-300)
        return 0;
    bary[1] = (d11 * d20 - d01 * d21) / den;
    bary[2] = (d00 * d21 - d01 * d20) / den;
    bary[0] = 1.0 - bary[1] - bary[2];
    *t_out = t;
    return 1;
}

/* Smallest barycentric weight of the oracle's hit on triangle prim (how
 * close the ray passes to an edge), or of the nearest miss: a ray whose
 * margin is tiny may legitimately differ between float and double. */
static double edge_margin(const sgrt_scene *s, const sgrt_ray *ray)
{
    double best = INFINITY;
    for (uint32_t i = 0; i < s->num_triangles; ++i) {
        double t, w[3];
        if (!plane_hit(s, ray, i, &t, w))
            continue;
        double m = fabs(w[0]) < fabs(w[1]) ? fabs(w[0]) : fabs(w[1]);
        m = m < fabs(w[2]) ? m : fabs(w[2]);
        if (m < best)
            best = m;
    }
    return best;
}

void sgrt_test_check_accel(sgrt_context *ctx, const sgrt_scene *scene, sgrt_accel_type type,
                           const sgrt_accel_params *params, const sgrt_ray *rays, uint32_t count, int occluded,
                           int packet, uint32_t max_grazing)
{
    sgrt_accel *accel = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(scene, type, params, &accel));
    sgrt_test_check_built(ctx, scene, accel, rays, count, occluded, packet, max_grazing);
    sgrt_accel_destroy(accel);
}

/* The reported primitive is a scene triangle that the ray meets at the
 * reported t (within the oracle's tolerance), inside the triangle up to
 * 1e-6 in barycentric weight (a float hit on a shared edge may take either
 * side): catches a hit whose id is wrong, e.g. one left in a structure's
 * own triangle order (accel.h). */
static int hit_is_on_prim(const sgrt_scene *scene, const sgrt_ray *ray, const sgrt_hit *h)
{
    if (h->prim >= scene->num_triangles)
        return 0;
    double t, w[3];
    if (!plane_hit(scene, ray, h->prim, &t, w))
        return 0;
    if (w[0] < -1e-6 || w[1] < -1e-6 || w[2] < -1e-6)
        return 0;
    return fabs((double)h->t - t) <= sgrt_oracle_t_tolerance(scene, ray, h);
}

uint32_t sgrt_test_shared_stack(const sgrt_accel *accel)
{
    uint32_t need = accel->info.stack_size;
    if (sgrt_test_full_tier() || need == 0)
        return need;
    uint32_t shared = SGRT_TEST_SHARED_STACK;
    while (shared < need)
        shared *= 2;
    return shared;
}

sgrt_status sgrt_test_device_scene(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                   uint32_t features, sgrt_device_scene **out)
{
    uint32_t need = accel->info.stack_size;
    /* The option string is made from info.stack_size when the program is
     * looked up; nothing after that reads it. The accel was allocated
     * writable (sgrt_accel_build). */
    struct sgrt_accel *a = (struct sgrt_accel *)accel;
    a->info.stack_size = sgrt_test_shared_stack(accel);
    sgrt_status st = sgrt_device_scene_create(ctx, scene, accel, features, out);
    a->info.stack_size = need;
    return st;
}

sgrt_status sgrt_test_program_options(const sgrt_context *ctx, const sgrt_accel *accel, uint32_t features,
                                      char *out, size_t cap)
{
    uint32_t need = accel->info.stack_size;
    struct sgrt_accel *a = (struct sgrt_accel *)accel;
    a->info.stack_size = sgrt_test_shared_stack(accel);
    sgrt_status st = sgrt_build_options(accel, features | (ctx->generic ? SGRT_FEATURE_GENERIC_SET : 0u),
                                        ctx->generic, out, cap);
    a->info.stack_size = need;
    return st;
}

static sgrt_hit *trace_rays(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                            const sgrt_ray *rays, uint32_t count, int occluded, int packet, int exact_stack)
{
    sgrt_device_scene *ds = NULL;
    sgrt_hit *hits = calloc(count ? count : 1, sizeof *hits);
    assert_non_null(hits);
    uint32_t f = occluded ? SGRT_FEATURE_ANY_HIT : 0u;
    SGRT_ASSERT_OK(exact_stack ? sgrt_device_scene_create(ctx, scene, accel, f, &ds)
                               : sgrt_test_device_scene(ctx, scene, accel, f, &ds));
    SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, count, packet, hits, NULL, NULL));
    sgrt_device_scene_destroy(ds);
    return hits;
}

sgrt_hit *sgrt_test_trace(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                          const sgrt_ray *rays, uint32_t count, int occluded, int packet)
{
    return trace_rays(ctx, scene, accel, rays, count, occluded, packet, 0);
}

sgrt_hit *sgrt_test_oracle_hits(const sgrt_scene *scene, const sgrt_ray *rays, uint32_t count, int occluded)
{
    sgrt_hit *ref = calloc(count ? count : 1, sizeof *ref);
    assert_non_null(ref);
    for (uint32_t i = 0; i < count; ++i) {
        if (!occluded)
            sgrt_oracle_closest(scene, &rays[i], &ref[i]);
        else if (!sgrt_oracle_any(scene, &rays[i], &ref[i]))
            ref[i] = (sgrt_hit){INFINITY, SGRT_NO_HIT, 0.0f, 0.0f};
    }
    return ref;
}

/* The kernel a failure message is about: "sg-sah packet any-hit". */
static void kernel_name(char *what, size_t cap, const sgrt_accel *accel, int occluded, int packet)
{
    snprintf(what, cap, "%s%s%s", sgrt_accel_type_name(accel->type), packet ? " packet" : "",
             occluded ? " any-hit" : "");
}

void sgrt_test_check_built(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                           const sgrt_ray *rays, uint32_t count, int occluded, int packet, uint32_t max_grazing)
{
    sgrt_hit *hits = sgrt_test_trace(ctx, scene, accel, rays, count, occluded, packet);
    sgrt_hit *ref = sgrt_test_oracle_hits(scene, rays, count, occluded);
    char what[64];
    kernel_name(what, sizeof what, accel, occluded, packet);
    sgrt_test_check_hits(scene, rays, count, occluded, hits, ref, max_grazing, what);
    free(ref);
    free(hits);
}

void sgrt_test_check_modes(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                           const sgrt_ray *rays, uint32_t count, uint32_t max_grazing)
{
    for (int occluded = 0; occluded < 2; ++occluded)
        for (int packet = 0; packet < 2; ++packet)
            sgrt_test_check_built(ctx, scene, accel, rays, count, occluded, packet, max_grazing);
}

void sgrt_test_check_hits(const sgrt_scene *scene, const sgrt_ray *rays, uint32_t count, int occluded,
                          const sgrt_hit *hits, const sgrt_hit *refs, uint32_t max_grazing, const char *what)
{
    uint32_t grazing = 0;
    for (uint32_t i = 0; i < count; ++i) {
        sgrt_hit ref = refs[i];
        int ref_hit = ref.prim != SGRT_NO_HIT;
        int got_hit = hits[i].prim != SGRT_NO_HIT;
        int ok = ref_hit == got_hit;
        if (ok && got_hit && !occluded)
            ok = fabs((double)hits[i].t - ref.t) <= sgrt_oracle_t_tolerance(scene, &rays[i], &ref);
        if (ok && got_hit && occluded)
            ok = hits[i].t >= rays[i].tmin && hits[i].t < rays[i].tmax && hits[i].prim < scene->num_triangles;
        if (ok && got_hit)
            ok = hit_is_on_prim(scene, &rays[i], &hits[i]);
        if (!ok && edge_margin(scene, &rays[i]) < 1e-6 && ++grazing <= max_grazing)
            continue;
        if (!ok)
            fail_msg("%s: ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g, [%g, %g]): kernel %s t=%.9g prim %u, "
                     "oracle %s t=%.9g prim %u",
                     what, i, (double)rays[i].ox, (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx,
                     (double)rays[i].dy, (double)rays[i].dz, (double)rays[i].tmin, (double)rays[i].tmax,
                     got_hit ? "hit" : "miss", (double)hits[i].t, hits[i].prim, ref_hit ? "hit" : "miss",
                     (double)ref.t, ref.prim);
    }
}

void sgrt_test_compare_brute(const sgrt_scene *scene, const sgrt_ray *rays, uint32_t count, int occluded,
                             const sgrt_hit *hits, const sgrt_hit *brute, int oracle_fallback, const char *what)
{
    for (uint32_t i = 0; i < count; ++i) {
        int ok = (hits[i].prim == SGRT_NO_HIT) == (brute[i].prim == SGRT_NO_HIT);
        if (ok && !occluded)
            ok = hits[i].t == brute[i].t;
        if (!ok && oracle_fallback) {
            sgrt_hit ref;
            int ref_hit = occluded ? sgrt_oracle_any(scene, &rays[i], &ref)
                                   : (sgrt_oracle_closest(scene, &rays[i], &ref), ref.prim != SGRT_NO_HIT);
            ok = ref_hit == (hits[i].prim != SGRT_NO_HIT);
            if (ok && ref_hit && !occluded)
                ok = fabsf(hits[i].t - ref.t) <= 1e-5f * fmaxf(1.0f, fabsf(ref.t));
        }
        if (!ok)
            fail_msg("%s vs brute: ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g, [%g, %g]): t=%.9g prim %u, brute "
                     "t=%.9g prim %u",
                     what, i, (double)rays[i].ox, (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx,
                     (double)rays[i].dy, (double)rays[i].dz, (double)rays[i].tmin, (double)rays[i].tmax,
                     (double)hits[i].t, hits[i].prim, (double)brute[i].t, brute[i].prim);
    }
}

void sgrt_test_check_vs_brute(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                              const sgrt_ray *rays, uint32_t count, unsigned flags)
{
    sgrt_accel *b = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(scene, SGRT_ACCEL_BRUTE, NULL, &b));
    int oracle_fallback = (flags & SGRT_TEST_ORACLE_FALLBACK) != 0, exact = (flags & SGRT_TEST_EXACT_STACK) != 0;
    for (int occluded = 0; occluded < 2; ++occluded) {
        sgrt_hit *ref = sgrt_test_trace(ctx, scene, b, rays, count, occluded, 0);
        for (int packet = 0; packet < 2; ++packet) {
            sgrt_hit *got = trace_rays(ctx, scene, accel, rays, count, occluded, packet, exact);
            char what[64];
            kernel_name(what, sizeof what, accel, occluded, packet);
            sgrt_test_compare_brute(scene, rays, count, occluded, got, ref, oracle_fallback, what);
            free(got);
        }
        free(ref);
    }
    sgrt_accel_destroy(b);
}

void sgrt_test_check_params(sgrt_accel_type type, const sgrt_accel_params *ps, uint32_t np, int vs_brute)
{
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *scene = sgrt_test_builtin("random:2000");
    const uint32_t count = 512;
    sgrt_ray *rays = sgrt_test_random_rays(scene, count, 5);
    for (uint32_t i = 0; i < np; ++i) {
        sgrt_accel *a = NULL;
        SGRT_ASSERT_OK(sgrt_accel_build(scene, type, &ps[i], &a));
        sgrt_test_check_modes(ctx, scene, a, rays, count, 4);
        if (vs_brute)
            sgrt_test_check_vs_brute(ctx, scene, a, rays, count, 0);
        sgrt_accel_destroy(a);
    }
    free(rays);
    sgrt_scene_destroy(scene);
}

void sgrt_test_build_vs_brute(sgrt_context *ctx, const sgrt_scene *scene, sgrt_accel_type type,
                              const sgrt_accel_params *params, const sgrt_ray *rays, uint32_t count,
                              unsigned flags)
{
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(scene, type, params, &a));
    sgrt_test_check_vs_brute(ctx, scene, a, rays, count, flags);
    sgrt_accel_destroy(a);
}

sgrt_scene *sgrt_test_builtin(const char *name)
{
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin(name, &s));
    return s;
}

sgrt_ray *sgrt_test_join_rays(const sgrt_ray *a, uint32_t na, const sgrt_ray *b, uint32_t nb)
{
    sgrt_ray *r = malloc(((size_t)na + nb + 1) * sizeof *r);
    assert_non_null(r);
    if (na)
        memcpy(r, a, na * sizeof *r);
    if (nb)
        memcpy(r + na, b, nb * sizeof *r);
    return r;
}

void sgrt_test_packet_equals_single(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                    const sgrt_ray *rays, uint32_t count, int occluded)
{
    sgrt_device_scene *ds = NULL;
    sgrt_hit *h1 = calloc(count ? count : 1, sizeof *h1), *h2 = calloc(count ? count : 1, sizeof *h2);
    assert_true(h1 && h2);
    SGRT_ASSERT_OK(sgrt_test_device_scene(ctx, scene, accel, occluded ? SGRT_FEATURE_ANY_HIT : 0u, &ds));
    SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, count, 0, h1, NULL, NULL));
    SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, count, 1, h2, NULL, NULL));
    for (uint32_t i = 0; i < count; ++i) {
        if (occluded)
            assert_int_equal(h1[i].prim == SGRT_NO_HIT, h2[i].prim == SGRT_NO_HIT);
        else if (h1[i].t != h2[i].t)
            fail_msg("%s ray %u: single t=%.9g prim %u, packet t=%.9g prim %u", sgrt_accel_type_name(accel->type), i,
                     (double)h1[i].t, h1[i].prim, (double)h2[i].t, h2[i].prim);
    }
    free(h1);
    free(h2);
    sgrt_device_scene_destroy(ds);
}

sgrt_scene *sgrt_test_load(const char *path)
{
    sgrt_scene *s = NULL;
    SGRT_ASSERT_OK(sgrt_scene_load(path, NULL, &s));
    assert_non_null(s);
    return s;
}

void sgrt_test_load_fails(const char *path, sgrt_status want, const char *a, const char *b)
{
    sgrt_scene *s = (sgrt_scene *)1;
    sgrt_status st = sgrt_scene_load(path, NULL, &s);
    const char *msg = sgrt_last_error();
    if (st != want)
        fail_msg("%s: expected %s, got %s: %s", path, sgrt_status_name(want), sgrt_status_name(st), msg);
    assert_null(s);
    if (a && !strstr(msg, a))
        fail_msg("message '%s' lacks '%s'", msg, a);
    if (b && !strstr(msg, b))
        fail_msg("message '%s' lacks '%s'", msg, b);
}

sgrt_scene *sgrt_test_soup(const char *name, uint32_t nt)
{
    sgrt_scene *s = sgrt_scene_alloc(name);
    assert_non_null(s);
    s->num_vertices = 3 * nt;
    s->num_triangles = nt;
    s->vertices = calloc(9 * (size_t)nt + 1, sizeof(float));
    s->indices = calloc(3 * (size_t)nt + 1, sizeof(uint32_t));
    s->tri_material = calloc((size_t)nt + 1, sizeof(uint32_t));
    assert_true(s->vertices && s->indices && s->tri_material);
    for (uint32_t i = 0; i < 3 * nt; ++i)
        s->indices[i] = i;
    return s;
}

sgrt_scene *sgrt_test_point_scene(uint32_t nt)
{
    sgrt_scene *s = sgrt_scene_alloc("test:point");
    assert_non_null(s);
    s->num_vertices = 1;
    s->vertices = calloc(3, sizeof(float));
    s->num_triangles = nt;
    s->indices = calloc((size_t)3 * nt + 1, sizeof(uint32_t));
    s->tri_material = calloc((size_t)nt + 1, sizeof(uint32_t));
    assert_true(s->vertices && s->indices && s->tri_material);
    s->vertices[0] = 1e7f;
    return s;
}

void sgrt_test_triangle_point(const sgrt_scene *s, uint32_t t, int q, uint64_t *seed, double p[3])
{
    const float *v[3];
    for (int k = 0; k < 3; ++k)
        v[k] = &s->vertices[3 * (size_t)s->indices[3 * (size_t)t + k]];
    double b1, b2;
    if (q < 3) {
        b1 = q == 1, b2 = q == 2; /* the vertices */
    } else if (q == 3) {
        b1 = b2 = 1.0 / 3.0;
    } else {
        b1 = sgrt_test_rand(seed), b2 = sgrt_test_rand(seed);
        if (b1 + b2 > 1.0)
            b1 = 1.0 - b1, b2 = 1.0 - b2;
    }
    for (int k = 0; k < 3; ++k)
        p[k] = (1.0 - b1 - b2) * v[0][k] + b1 * v[1][k] + b2 * v[2][k];
}

void sgrt_test_each_triangle_point(const sgrt_scene *s, uint64_t seed,
                                   void (*fn)(const void *arg, uint32_t t, const double p[3]), const void *arg)
{
    for (uint32_t t = 0; t < s->num_triangles; ++t) {
        for (int q = 0; q < 7; ++q) {
            double p[3];
            sgrt_test_triangle_point(s, t, q, &seed, p);
            fn(arg, t, p);
        }
    }
}

void sgrt_test_visit(uint8_t *seen, uint64_t num, uint64_t node)
{
    assert_true(node < num);
    assert_false(seen[node]);
    seen[node] = 1;
}

void sgrt_test_same_arrays(const sgrt_accel *a, const sgrt_accel *b)
{
    assert_int_equal(a->num_buffers, b->num_buffers);
    for (uint32_t k = 0; k < a->num_buffers; ++k) {
        assert_int_equal(a->buffers[k].bytes, b->buffers[k].bytes);
        assert_memory_equal(a->buffers[k].data, b->buffers[k].data, a->buffers[k].bytes);
    }
    assert_int_equal(a->tri_count, b->tri_count);
    assert_int_equal(a->tri_order == NULL, b->tri_order == NULL);
    if (a->tri_order)
        assert_memory_equal(a->tri_order, b->tri_order, (size_t)a->tri_count * sizeof(uint32_t));
    assert_string_equal(a->defines, b->defines);
}

void sgrt_test_refused(const sgrt_scene *s, sgrt_accel_type type, const sgrt_accel_params *p, const char *what)
{
    sgrt_accel *a = NULL;
    assert_int_equal(sgrt_accel_build(s, type, p, &a), SGRT_ERR_INVALID_ARGUMENT);
    assert_null(a);
    if (!strstr(sgrt_last_error(), what))
        fail_msg("%s refused with '%s', which does not name '%s'", sgrt_accel_type_name(type), sgrt_last_error(),
                 what);
}

sgrt_scene *sgrt_test_sg_deep_scene(void)
{
    sgrt_scene *s = sgrt_scene_alloc("test:deep");
    assert_non_null(s);
    static const float v[] = {0, 0, 0, 1, 0.25f, 0.5f, 0.5f, 1, 0.25f, -0.75f, -1, -0.5f, -1, 0.5f, -1};
    static const uint32_t idx[] = {0, 1, 2, 0, 3, 4};
    s->num_vertices = 5;
    s->vertices = malloc(sizeof v);
    memcpy(s->vertices, v, sizeof v);
    s->num_triangles = 2;
    s->indices = malloc(sizeof idx);
    memcpy(s->indices, idx, sizeof idx);
    s->tri_material = calloc(2, sizeof(uint32_t));
    return s;
}

sgrt_ray *sgrt_test_sg_deep_rays(const sgrt_scene *deep, uint32_t n)
{
    sgrt_ray *rays = calloc(n ? n : 1, sizeof *rays);
    assert_non_null(rays);
    uint64_t seed = 9;
    for (uint32_t i = 0; i < n; ++i) {
        /* aim at a point of one of the triangles at distance 2^-(i % 61)
         * from the shared vertex (every level of the tree), or at the vertex */
        const float *v = deep->vertices;
        int t = (int)(i & 1);
        float b1 = 0.05f + 0.4f * sgrt_test_rand(&seed), b2 = 0.05f + 0.4f * sgrt_test_rand(&seed);
        float scale = i % 61 == 60 ? 0.0f : ldexpf(1.0f, -(int)(i % 61));
        float target[3], d[3], o[3];
        for (int k = 0; k < 3; ++k)
            target[k] = scale * (b1 * v[3 * (1 + 2 * t) + k] + b2 * v[3 * (2 + 2 * t) + k]);
        for (int k = 0; k < 3; ++k)
            d[k] = 2.0f * sgrt_test_rand(&seed) - 1.0f;
        for (int k = 0; k < 3; ++k)
            o[k] = target[k] - 2.0f * d[k];
        rays[i] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    return rays;
}

void sgrt_test_sg_deepest(sgrt_accel_type type, const sgrt_accel_params *p, int stack_exact)
{
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_sg_deep_scene();
    const uint32_t n = 256;
    sgrt_ray *rays = sgrt_test_sg_deep_rays(s, n);
    sgrt_accel *a = NULL;
    SGRT_ASSERT_OK(sgrt_accel_build(s, type, p, &a));
    print_message("%s deep tree r = %u: depth %u, stack %u entries\n", sgrt_accel_type_name(type), p->resolution,
                  a->info.max_depth, a->info.stack_size);
    assert_true(a->info.max_depth >= 32);
    uint32_t bound = a->info.max_depth * (p->resolution - 1);
    if (stack_exact)
        assert_int_equal(a->info.stack_size, bound);
    else
        assert_true(a->info.stack_size <= bound);
    sgrt_test_check_vs_brute(ctx, s, a, rays, n, SGRT_TEST_EXACT_STACK);
    sgrt_accel_destroy(a);
    free(rays);
    sgrt_scene_destroy(s);
}

sgrt_ray *sgrt_test_plane_rays(const sgrt_scene *s, const float *coords, const uint32_t *axes, uint32_t nc,
                               uint32_t *count)
{
    float lo[3], hi[3];
    sgrt_scene_bounds(s, lo, hi);
    uint64_t seed = 77;
    uint32_t n = 0;
    sgrt_ray *rays = calloc((size_t)nc * 13 + 1, sizeof *rays);
    assert_non_null(rays);
    for (uint32_t i = 0; i < nc && s->num_triangles; ++i)
        for (int q = 0; q < 12; ++q) {
            /* origin: on the plane along axes[i], elsewhere inside the
             * scene box or on a vertex coordinate */
            float o[3], d[3] = {0.0f, 0.0f, 0.0f};
            for (int k = 0; k < 3; ++k) {
                const float *v = &s->vertices[3 * (size_t)s->indices[3 * (size_t)((q * 7 + i) % s->num_triangles)]];
                o[k] = (q & 1) ? v[k] : lo[k] + (hi[k] - lo[k]) * sgrt_test_rand(&seed);
            }
            o[axes[i]] = coords[i];
            int dir_axis = (int)((axes[i] + 1 + (q / 2) % 2) % 3);
            float sign = (q / 4) % 2 ? -1.0f : 1.0f;
            d[dir_axis] = sign;
            /* -0.0 in the other components for half of them */
            for (int k = 0; k < 3; ++k)
                if (k != dir_axis && (q / 8) % 2)
                    d[k] = -0.0f;
            /* a third start outside the box along the direction */
            float ext = hi[dir_axis] - lo[dir_axis];
            if (q % 3 == 0)
                o[dir_axis] = sign > 0 ? lo[dir_axis] - 0.5f * ext - 1.0f : hi[dir_axis] + 0.5f * ext + 1.0f;
            rays[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
        }
    /* rays along the plane's own axis too (perpendicular to it) */
    for (uint32_t i = 0; i < nc; ++i) {
        float o[3] = {0.5f * (lo[0] + hi[0]), 0.5f * (lo[1] + hi[1]), 0.5f * (lo[2] + hi[2])};
        float d[3] = {-0.0f, 0.0f, -0.0f};
        o[axes[i]] = coords[i];
        d[axes[i]] = i % 2 ? 1.0f : -1.0f;
        rays[n++] = (sgrt_ray){o[0], o[1], o[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    *count = n;
    return rays;
}

void sgrt_test_each_plane_scene(void (*check)(sgrt_context *ctx, const sgrt_scene *scene))
{
    sgrt_context *ctx = sgrt_test_context();
    const char *names[] = {"cornell", "plane-grid", "cube", "random:1000", "teapot-in-stadium"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        sgrt_scene *s = sgrt_test_builtin(names[i]);
        check(ctx, s);
        sgrt_scene_destroy(s);
    }
}

sgrt_scene *sgrt_test_lsg_deep_scene(uint32_t n)
{
    sgrt_scene *s = sgrt_scene_alloc("test:lsg-deep");
    assert_non_null(s);
    static const float v[] = {1, 0.25f, 0.5f, 0.5f, 1, 0.25f, 0.25f, 0.5f, 1};
    s->num_vertices = 3 * n;
    s->vertices = malloc((size_t)9 * n * sizeof(float));
    s->num_triangles = n;
    s->indices = malloc((size_t)3 * n * sizeof(uint32_t));
    s->tri_material = calloc(n, sizeof(uint32_t));
    for (uint32_t i = 0; i < n; ++i) {
        float sc = ldexpf(1.0f, -(int)i);
        for (int j = 0; j < 9; ++j)
            s->vertices[9 * i + j] = sc * v[j];
        for (int j = 0; j < 3; ++j)
            s->indices[3 * i + j] = 3 * i + (uint32_t)j;
    }
    return s;
}

sgrt_scene *sgrt_test_grid_scene(int g)
{
    sgrt_scene *s = sgrt_scene_alloc("test:grid");
    assert_non_null(s);
    s->num_vertices = (uint32_t)((g + 1) * (g + 1) * 2);
    s->vertices = malloc(3 * sizeof(float) * s->num_vertices);
    s->num_triangles = (uint32_t)(g * g * 4);
    s->indices = malloc(3 * sizeof(uint32_t) * s->num_triangles);
    s->tri_material = calloc(s->num_triangles, sizeof(uint32_t));
    assert_true(s->vertices && s->indices && s->tri_material);
    uint32_t nv = 0, nt = 0;
    for (int layer = 0; layer < 2; ++layer)
        for (int j = 0; j <= g; ++j)
            for (int i = 0; i <= g; ++i) {
                s->vertices[3 * nv] = (float)i;
                s->vertices[3 * nv + 1] = layer ? (float)j : 0.0f;
                s->vertices[3 * nv + 2] = layer ? (float)g : (float)j;
                ++nv;
            }
    for (int layer = 0; layer < 2; ++layer)
        for (int j = 0; j < g; ++j)
            for (int i = 0; i < g; ++i) {
                uint32_t b = (uint32_t)(layer * (g + 1) * (g + 1)), a = b + (uint32_t)(j * (g + 1) + i);
                uint32_t q[4] = {a, a + 1, a + (uint32_t)g + 2, a + (uint32_t)g + 1};
                uint32_t t[6] = {q[0], q[1], q[2], q[0], q[2], q[3]};
                memcpy(&s->indices[3 * nt], t, sizeof t);
                nt += 2;
            }
    return s;
}

sgrt_ray *sgrt_test_grid_rays(const sgrt_scene *grid, uint32_t *n_near, uint32_t *n_all)
{
    enum { FAR_RAYS = 512 };
    uint32_t n = 0, cap = 4096;
    sgrt_ray *rays = calloc(cap + 256 + FAR_RAYS, sizeof *rays);
    assert_non_null(rays);
    for (int i = 0; i <= 16 && n + 8 <= cap; ++i)
        for (int j = 0; j <= 16 && n + 8 <= cap; j += 2) {
            float x = (float)i, z = (float)j;
            rays[n++] = (sgrt_ray){x, 5.0f, z, 0.0f, 0.0f, -1.0f, -0.0f, INFINITY};  /* down onto the floor */
            rays[n++] = (sgrt_ray){x, 0.0f, -3.0f, 0.0f, -0.0f, 0.0f, 1.0f, INFINITY}; /* in the floor plane */
            rays[n++] = (sgrt_ray){x, z, 40.0f, 0.0f, 0.0f, -0.0f, -1.0f, INFINITY};  /* onto the wall */
            rays[n++] = (sgrt_ray){x, -1.0f, z, 0.0f, 0.0f, 1.0f, 0.0f, INFINITY};    /* up through a vertex */
            rays[n++] = (sgrt_ray){-2.0f, z, 16.0f, 0.0f, 1.0f, 0.0f, -0.0f, INFINITY}; /* in the wall plane */
            rays[n++] = (sgrt_ray){x + 0.5f, 3.0f, z, 0.0f, 0.0f, -1.0f, 0.0f, INFINITY};
            rays[n++] = (sgrt_ray){x, 3.0f, z + 0.5f, 0.0f, -0.0f, -1.0f, -0.0f, INFINITY};
            rays[n++] = (sgrt_ray){x, z, 8.0f, 0.0f, 0.0f, 0.0f, 1.0f, INFINITY}; /* from inside to the wall */
        }
    /* The rays in the floor's and the wall's planes do not depend on i or
     * on j: each repeats 9 or 17 times. The default tier traces each ray
     * once (edge-on through a plane split to the depth limit, they cost
     * seconds each in a deep SG: the packet kernel's 16 lanes of one such
     * ray took 23 s for 153 of them); the full tier keeps the repeats. */
    if (!sgrt_test_full_tier()) {
        uint32_t kept = 0;
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t k = 0;
            while (k < kept && memcmp(&rays[k], &rays[i], sizeof rays[i]) != 0)
                ++k;
            if (k == kept)
                rays[kept++] = rays[i];
        }
        n = kept;
    }
    sgrt_ray *rnd = sgrt_test_random_rays(grid, 256, 3);
    memcpy(rays + n, rnd, 256 * sizeof *rays);
    n += 256;
    free(rnd);
    *n_near = n;
    uint64_t seed = 11;
    for (int i = 0; i < FAR_RAYS; ++i) {
        float tx = (float)(1 + i % 15), tz = (float)(1 + (i / 15) % 15), d[3];
        for (int k = 0; k < 3; ++k)
            d[k] = 2.0f * sgrt_test_rand(&seed) - 1.0f;
        d[1] = -0.2f - fabsf(d[1]); /* downwards, onto the floor */
        rays[n++] = (sgrt_ray){tx - 1e5f * d[0], -1e5f * d[1], tz - 1e5f * d[2], 0.0f, d[0], d[1], d[2], INFINITY};
    }
    *n_all = n;
    return rays;
}
