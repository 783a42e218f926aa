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
 * scripts/valgrind.sh can be split case by case. */
__attribute__((constructor)) static void sgrt_test_filter_from_env(void)
{
    const char *f = getenv("SGRT_TEST_FILTER");
    if (f && *f)
        cmocka_set_test_filter(f);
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

sgrt_context *sgrt_test_context(void)
{
    static sgrt_context *ctx;
    if (!ctx) {
        sgrt_context_options opt = {0};
        opt.device = getenv("SGRT_TEST_DEVICE");
        if (sgrt_context_create(&opt, &ctx) != SGRT_OK) {
            print_message("no OpenCL device: %s\n", sgrt_last_error());
            ctx = NULL;
        }
    }
    return ctx;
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

void sgrt_test_check_built(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                           const sgrt_ray *rays, uint32_t count, int occluded, int packet, uint32_t max_grazing)
{
    sgrt_accel_type type = accel->type;
    sgrt_device_scene *ds = NULL;
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, scene, accel, occluded ? SGRT_FEATURE_ANY_HIT : 0u, &ds));
    sgrt_hit *hits = calloc(count ? count : 1, sizeof *hits);
    assert_non_null(hits);
    SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, count, packet, hits, NULL, NULL));
    uint32_t grazing = 0;
    for (uint32_t i = 0; i < count; ++i) {
        sgrt_hit ref;
        int ref_hit = occluded ? sgrt_oracle_any(scene, &rays[i], &ref)
                               : (sgrt_oracle_closest(scene, &rays[i], &ref), ref.prim != SGRT_NO_HIT);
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
            fail_msg("%s%s%s: ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g, [%g, %g]): kernel %s t=%.9g prim %u, "
                     "oracle %s t=%.9g prim %u",
                     sgrt_accel_type_name(type), packet ? " packet" : "", occluded ? " any-hit" : "", i,
                     (double)rays[i].ox, (double)rays[i].oy, (double)rays[i].oz, (double)rays[i].dx,
                     (double)rays[i].dy, (double)rays[i].dz, (double)rays[i].tmin, (double)rays[i].tmax,
                     got_hit ? "hit" : "miss", (double)hits[i].t, hits[i].prim, ref_hit ? "hit" : "miss",
                     (double)ref.t, ref.prim);
    }
    free(hits);
    sgrt_device_scene_destroy(ds);
}

void sgrt_test_packet_equals_single(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                    const sgrt_ray *rays, uint32_t count, int occluded)
{
    sgrt_device_scene *ds = NULL;
    sgrt_hit *h1 = calloc(count ? count : 1, sizeof *h1), *h2 = calloc(count ? count : 1, sizeof *h2);
    assert_true(h1 && h2);
    SGRT_ASSERT_OK(sgrt_device_scene_create(ctx, scene, accel, occluded ? SGRT_FEATURE_ANY_HIT : 0u, &ds));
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
