/* builtin.c — built-in scenes, for demos and for the robustness cases of
 * docs/design.md §7. Every built-in scene is deterministic.
 *
 *   cornell            The Cornell box with the measured dimensions of the
 *                      Cornell data set (0..556 units, open side towards
 *                      the camera at z < 0): red left wall, green right wall,
 *                      white floor, ceiling and back wall, the short and the
 *                      tall block, an emissive ceiling quad (Ke 17 12 4) just
 *                      below the ceiling and one point light just below it
 *                      (raycasting uses point lights only). Camera of the
 *                      data set (fov 39.3), 512x512. 32 triangles.
 *   teapot-in-stadium  A 1000 x 250 x 1000 box room of 12 big triangles with
 *                      a 20,000-triangle torus about 1 unit across in the
 *                      middle; the camera looks at the torus. One light.
 *   random:N           N random triangles in [0,1]^3 (fixed seed): most are
 *                      small (0.002..0.03), 2% large (0.2..0.8). Framing
 *                      camera, one light.
 *   sphere:N           Icosphere of radius 1 at the origin, subdivision
 *                      level N (0..10; 20 * 4^N triangles), shared vertices:
 *                      closed and watertight.
 *   one-triangle       One triangle (0,0,0) (1,0,0) (0,1,0).
 *   empty              No triangles at all (a legal scene).
 *   plane-grid         32 x 32 cells (2048 triangles) in [-1,1]^2 lying
 *                      exactly in the plane z = 0, vertices on multiples of
 *                      1/16 (exact floats): rays along split planes.
 *   cube               The unit cube [0,1]^3, 12 triangles, 8 shared
 *                      vertices (closed).
 *   point              64 triangles whose vertices all are (0.5, 0.5, 0.5):
 *                      zero extent on every axis.
 *   needles            500 needle triangles (length 0.5, width 1e-6).
 *   huge, tiny         random:1000 scaled by 1e7 and by 1e-7. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/clock.h"
#include "scene/parse_util.h"
#include "scene/scene.h"
#include "scene/scene_internal.h"
#include "util/error.h"

#define SGRT_PI 3.14159265358979323846

typedef struct mesh_builder {
    sgrt_scene *s;
    size_t vcap, tcap;
    int failed;
} mesh_builder;

static int mb_reserve(mesh_builder *b, size_t nv, size_t nt)
{
    if (b->failed)
        return 0;
    if ((uint64_t)b->s->num_vertices + nv >= UINT32_MAX || (uint64_t)b->s->num_triangles + nt >= UINT32_MAX) {
        sgrt_fail(SGRT_ERR_LIMIT, "%s: too many triangles", b->s->path);
        b->failed = 1;
        return 0;
    }
    size_t v3 = b->vcap * 3, t3 = b->tcap * 3, t1 = b->tcap;
    if (!sgrt_grow((void **)&b->s->vertices, &v3, ((size_t)b->s->num_vertices + nv) * 3, sizeof(float),
                   "vertices") ||
        !sgrt_grow((void **)&b->s->indices, &t3, ((size_t)b->s->num_triangles + nt) * 3, sizeof(uint32_t),
                   "indices") ||
        !sgrt_grow((void **)&b->s->tri_material, &t1, t3 / 3, sizeof(uint32_t), "materials")) {
        b->failed = 1;
        return 0;
    }
    b->vcap = v3 / 3;
    b->tcap = t3 / 3;
    return 1;
}

static uint32_t mb_vertex(mesh_builder *b, double x, double y, double z)
{
    if (!mb_reserve(b, 1, 0))
        return 0;
    float *v = &b->s->vertices[3 * (size_t)b->s->num_vertices];
    v[0] = (float)x;
    v[1] = (float)y;
    v[2] = (float)z;
    return b->s->num_vertices++;
}

static void mb_tri(mesh_builder *b, uint32_t i0, uint32_t i1, uint32_t i2, uint32_t mat)
{
    if (!mb_reserve(b, 0, 1))
        return;
    uint32_t *ix = &b->s->indices[3 * (size_t)b->s->num_triangles];
    ix[0] = i0;
    ix[1] = i1;
    ix[2] = i2;
    b->s->tri_material[b->s->num_triangles++] = mat;
}

/* Quad p0 p1 p2 p3 (12 numbers) as triangles (0,1,2), (0,2,3). */
static void mb_quad(mesh_builder *b, const double q[12], uint32_t mat)
{
    uint32_t i[4];
    for (int k = 0; k < 4; k++)
        i[k] = mb_vertex(b, q[3 * k], q[3 * k + 1], q[3 * k + 2]);
    mb_tri(b, i[0], i[1], i[2], mat);
    mb_tri(b, i[0], i[2], i[3], mat);
}

static uint64_t rng_next(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double rng_unit(uint64_t *state) { return (double)(rng_next(state) >> 11) * (1.0 / 9007199254740992.0); }

static void set_camera(sgrt_scene *s, double ex, double ey, double ez, double lx, double ly, double lz, double fov)
{
    s->camera.eye[0] = (float)ex;
    s->camera.eye[1] = (float)ey;
    s->camera.eye[2] = (float)ez;
    s->camera.look_at[0] = (float)lx;
    s->camera.look_at[1] = (float)ly;
    s->camera.look_at[2] = (float)lz;
    s->camera.up[0] = 0.0f;
    s->camera.up[1] = 1.0f;
    s->camera.up[2] = 0.0f;
    s->camera.fov_deg = (float)fov;
}

static sgrt_status build_cornell(mesh_builder *b)
{
    sgrt_scene *s = b->s;
    uint32_t white, red, green, light;
    const float kw[3] = {0.73f, 0.73f, 0.73f}, kr[3] = {0.63f, 0.065f, 0.05f}, kg[3] = {0.14f, 0.45f, 0.091f};
    /* The emitter reflects nothing (Kd 0): with the point light 8 units below
     * it, a reflecting quad would be a tiny, very bright secondary source
     * that only random bounces find, and path tracing would converge slowly. */
    const float kl[3] = {0.0f, 0.0f, 0.0f}, zero[3] = {0, 0, 0}, ke[3] = {17.0f, 12.0f, 4.0f};
    sgrt_status st;
    if ((st = sgrt_scene_add_material(s, "white", kw, zero, 0, &white)) != SGRT_OK ||
        (st = sgrt_scene_add_material(s, "red", kr, zero, 0, &red)) != SGRT_OK ||
        (st = sgrt_scene_add_material(s, "green", kg, zero, 0, &green)) != SGRT_OK ||
        (st = sgrt_scene_add_material(s, "light", kl, ke, 0, &light)) != SGRT_OK)
        return st;
    /* Cornell box data (www.graphics.cornell.edu/online/box/data.html). */
    static const double floor_q[12] = {552.8, 0, 0, 0, 0, 0, 0, 0, 559.2, 549.6, 0, 559.2};
    static const double ceil_q[12] = {556, 548.8, 0, 556, 548.8, 559.2, 0, 548.8, 559.2, 0, 548.8, 0};
    static const double back_q[12] = {549.6, 0, 559.2, 0, 0, 559.2, 0, 548.8, 559.2, 556, 548.8, 559.2};
    static const double right_q[12] = {0, 0, 559.2, 0, 0, 0, 0, 548.8, 0, 0, 548.8, 559.2};
    static const double left_q[12] = {552.8, 0, 0, 549.6, 0, 559.2, 556, 548.8, 559.2, 556, 548.8, 0};
    /* The light quad, 0.5 below the ceiling, facing down. */
    static const double light_q[12] = {343, 548.3, 227, 343, 548.3, 332, 213, 548.3, 332, 213, 548.3, 227};
    static const double short_q[5][12] = {
        {130, 165, 65, 82, 165, 225, 240, 165, 272, 290, 165, 114},
        {290, 0, 114, 290, 165, 114, 240, 165, 272, 240, 0, 272},
        {130, 0, 65, 130, 165, 65, 290, 165, 114, 290, 0, 114},
        {82, 0, 225, 82, 165, 225, 130, 165, 65, 130, 0, 65},
        {240, 0, 272, 240, 165, 272, 82, 165, 225, 82, 0, 225}};
    static const double tall_q[5][12] = {
        {423, 330, 247, 265, 330, 296, 314, 330, 456, 472, 330, 406},
        {423, 0, 247, 423, 330, 247, 472, 330, 406, 472, 0, 406},
        {472, 0, 406, 472, 330, 406, 314, 330, 456, 314, 0, 456},
        {314, 0, 456, 314, 330, 456, 265, 330, 296, 265, 0, 296},
        {265, 0, 296, 265, 330, 296, 423, 330, 247, 423, 0, 247}};
    mb_quad(b, floor_q, white);
    mb_quad(b, ceil_q, white);
    mb_quad(b, back_q, white);
    mb_quad(b, right_q, green);
    mb_quad(b, left_q, red);
    mb_quad(b, light_q, light);
    for (int i = 0; i < 5; i++)
        mb_quad(b, short_q[i], white);
    for (int i = 0; i < 5; i++)
        mb_quad(b, tall_q[i], white);
    /* Point light 8 units below the emitter; irradiance ~1 on the floor
     * centre (540 units away), tinted like the emitter but whiter. */
    const float lp[3] = {278.0f, 540.0f, 279.5f};
    const float li[3] = {291600.0f, 247860.0f, 204120.0f};
    if ((st = sgrt_scene_add_light(s, lp, li)) != SGRT_OK)
        return st;
    set_camera(s, 278, 273, -800, 278, 273, -799, 39.3077);
    s->width = s->height = 512;
    return SGRT_OK;
}

static sgrt_status build_stadium(mesh_builder *b)
{
    sgrt_scene *s = b->s;
    uint32_t wall, obj;
    const float kw[3] = {0.6f, 0.6f, 0.6f}, ko[3] = {0.7f, 0.3f, 0.2f}, zero[3] = {0, 0, 0};
    sgrt_status st;
    if ((st = sgrt_scene_add_material(s, "stadium", kw, zero, 0, &wall)) != SGRT_OK ||
        (st = sgrt_scene_add_material(s, "teapot", ko, zero, 0, &obj)) != SGRT_OK)
        return st;
    const double X = 500, Y = 250;
    uint32_t c[8];
    for (int i = 0; i < 8; i++)
        c[i] = mb_vertex(b, (i & 1) ? X : -X, (i & 2) ? Y : 0, (i & 4) ? X : -X);
    static const int faces[6][4] = {{0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (int f = 0; f < 6; f++) {
        mb_tri(b, c[faces[f][0]], c[faces[f][1]], c[faces[f][2]], wall);
        mb_tri(b, c[faces[f][0]], c[faces[f][2]], c[faces[f][3]], wall);
    }
    /* Torus, R 0.4, r 0.12, tilted 60 degrees about x, centred at (0,1,0). */
    const int nu = 200, nv = 50;
    const double R = 0.4, r = 0.12, tilt = 60.0 * SGRT_PI / 180.0;
    uint32_t base = s->num_vertices;
    for (int i = 0; i < nu; i++) {
        double u = 2.0 * SGRT_PI * i / nu;
        for (int j = 0; j < nv; j++) {
            double v = 2.0 * SGRT_PI * j / nv;
            double x = (R + r * cos(v)) * cos(u), y = r * sin(v), z = (R + r * cos(v)) * sin(u);
            double y2 = y * cos(tilt) - z * sin(tilt), z2 = y * sin(tilt) + z * cos(tilt);
            mb_vertex(b, x, 1.0 + y2, z2);
        }
    }
    for (int i = 0; i < nu; i++) {
        for (int j = 0; j < nv; j++) {
            uint32_t a = base + (uint32_t)(i * nv + j), bb = base + (uint32_t)(((i + 1) % nu) * nv + j);
            uint32_t cc = base + (uint32_t)(((i + 1) % nu) * nv + (j + 1) % nv);
            uint32_t d = base + (uint32_t)(i * nv + (j + 1) % nv);
            mb_tri(b, a, bb, cc, obj);
            mb_tri(b, a, cc, d, obj);
        }
    }
    const float lp[3] = {1.5f, 3.0f, 2.5f}, li[3] = {12.5f, 12.5f, 12.5f};
    if ((st = sgrt_scene_add_light(s, lp, li)) != SGRT_OK)
        return st;
    set_camera(s, 0, 1.6, 3.2, 0, 1, 0, 40);
    return SGRT_OK;
}

static void build_random(mesh_builder *b, uint32_t n, double scale)
{
    uint64_t rng = 0x5eed5eedull;
    mb_reserve(b, (size_t)n * 3, n);
    for (uint32_t t = 0; t < n && !b->failed; t++) {
        double c[3] = {rng_unit(&rng), rng_unit(&rng), rng_unit(&rng)};
        double u = rng_unit(&rng);
        double size = rng_unit(&rng) < 0.02 ? 0.2 + 0.6 * u : 0.002 + 0.028 * u * u;
        uint32_t i[3];
        for (int k = 0; k < 3; k++) {
            double p[3];
            for (int a = 0; a < 3; a++)
                p[a] = (c[a] + size * (2.0 * rng_unit(&rng) - 1.0)) * scale;
            i[k] = mb_vertex(b, p[0], p[1], p[2]);
        }
        mb_tri(b, i[0], i[1], i[2], 0);
    }
}

/* Icosphere: midpoints shared through an edge hash table per level. */
static sgrt_status build_sphere(mesh_builder *b, uint32_t level)
{
    sgrt_scene *s = b->s;
    const double t = (1.0 + sqrt(5.0)) / 2.0;
    static const int ico_f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                     {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                     {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                     {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    const double iv[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                              {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    uint64_t final_t = 20ull << (2 * level), final_v = 10ull * (1ull << (2 * level)) + 2;
    if (!mb_reserve(b, (size_t)final_v, (size_t)final_t))
        return sgrt_last_status();
    for (int i = 0; i < 12; i++) {
        double l = sqrt(iv[i][0] * iv[i][0] + iv[i][1] * iv[i][1] + iv[i][2] * iv[i][2]);
        mb_vertex(b, iv[i][0] / l, iv[i][1] / l, iv[i][2] / l);
    }
    for (int f = 0; f < 20; f++)
        mb_tri(b, (uint32_t)ico_f[f][0], (uint32_t)ico_f[f][1], (uint32_t)ico_f[f][2], 0);
    for (uint32_t lv = 0; lv < level; lv++) {
        uint32_t nt = s->num_triangles;
        size_t hcap = 1;
        while (hcap < (size_t)nt * 4)
            hcap <<= 1;
        uint64_t *keys = sgrt_malloc(hcap * sizeof *keys, "sphere edges");
        uint32_t *vals = sgrt_malloc(hcap * sizeof *vals, "sphere edges");
        uint32_t *old = sgrt_malloc((size_t)nt * 3 * sizeof *old, "sphere faces");
        if (!keys || !vals || !old) {
            free(keys);
            free(vals);
            free(old);
            return SGRT_ERR_OUT_OF_MEMORY;
        }
        memset(keys, 0xff, hcap * sizeof *keys);
        memcpy(old, s->indices, (size_t)nt * 3 * sizeof *old);
        s->num_triangles = 0;
        for (uint32_t f = 0; f < nt; f++) {
            uint32_t v[3] = {old[3 * f], old[3 * f + 1], old[3 * f + 2]}, m[3];
            for (int e = 0; e < 3; e++) {
                uint32_t a = v[e], c = v[(e + 1) % 3];
                uint64_t key = a < c ? ((uint64_t)a << 32 | c) : ((uint64_t)c << 32 | a);
                size_t h = (size_t)((key * 0x9E3779B97F4A7C15ull) >> 20) & (hcap - 1);
                while (keys[h] != UINT64_MAX && keys[h] != key)
                    h = (h + 1) & (hcap - 1);
                if (keys[h] == key) {
                    m[e] = vals[h];
                } else {
                    const float *pa = &s->vertices[3 * (size_t)a], *pc = &s->vertices[3 * (size_t)c];
                    double p[3] = {(double)pa[0] + pc[0], (double)pa[1] + pc[1], (double)pa[2] + pc[2]};
                    double l = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
                    m[e] = mb_vertex(b, p[0] / l, p[1] / l, p[2] / l);
                    keys[h] = key;
                    vals[h] = m[e];
                }
            }
            mb_tri(b, v[0], m[0], m[2], 0);
            mb_tri(b, v[1], m[1], m[0], 0);
            mb_tri(b, v[2], m[2], m[1], 0);
            mb_tri(b, m[0], m[1], m[2], 0);
        }
        free(keys);
        free(vals);
        free(old);
    }
    return SGRT_OK;
}

static int parse_count(const char *txt, uint64_t max, uint32_t *out)
{
    if (!*txt)
        return 0;
    uint64_t v = 0;
    for (const char *p = txt; *p; p++) {
        if (*p < '0' || *p > '9')
            return 0;
        v = v * 10 + (uint64_t)(*p - '0');
        if (v > max)
            return 0;
    }
    *out = (uint32_t)v;
    return 1;
}

const char *sgrt_scene_builtin_names(void)
{
    return "cornell,teapot-in-stadium,random:N,sphere:N,one-triangle,empty,plane-grid,cube,point,needles,huge,"
           "tiny";
}

#define SGRT_RANDOM_MAX 50000000u
#define SGRT_SPHERE_MAX_LEVEL 10u

sgrt_status sgrt_scene_builtin(const char *name, sgrt_scene **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_scene_builtin: out is NULL");
    *out = NULL;
    if (!name)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_scene_builtin: name is NULL");
    double t0 = sgrt_clock_seconds();
    char path[256];
    snprintf(path, sizeof path, "builtin:%.200s", name);
    sgrt_scene *s = sgrt_scene_alloc(path);
    if (!s)
        return SGRT_ERR_OUT_OF_MEMORY;
    mesh_builder b = {s, 0, 0, 0};
    sgrt_status st = SGRT_OK;
    int framed = 1; /* the scene sets its own camera */
    uint32_t n = 0;
    if (strcmp(name, "cornell") == 0) {
        st = build_cornell(&b);
    } else if (strcmp(name, "teapot-in-stadium") == 0) {
        st = build_stadium(&b);
    } else if (strncmp(name, "random:", 7) == 0) {
        if (!parse_count(name + 7, SGRT_RANDOM_MAX, &n))
            st = sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "builtin scene '%s': N must be an integer 0..%u", name,
                           SGRT_RANDOM_MAX);
        else
            build_random(&b, n, 1.0);
        framed = 0;
    } else if (strncmp(name, "sphere:", 7) == 0) {
        if (!parse_count(name + 7, SGRT_SPHERE_MAX_LEVEL, &n))
            st = sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "builtin scene '%s': N must be a level 0..%u", name,
                           SGRT_SPHERE_MAX_LEVEL);
        else
            st = build_sphere(&b, n);
        framed = 0;
    } else if (strcmp(name, "one-triangle") == 0) {
        uint32_t a = mb_vertex(&b, 0, 0, 0), c = mb_vertex(&b, 1, 0, 0), d = mb_vertex(&b, 0, 1, 0);
        mb_tri(&b, a, c, d, 0);
        framed = 0;
    } else if (strcmp(name, "empty") == 0) {
        framed = 0;
    } else if (strcmp(name, "plane-grid") == 0) {
        const int g = 32;
        for (int j = 0; j <= g; j++)
            for (int i = 0; i <= g; i++)
                mb_vertex(&b, -1.0 + 2.0 * i / g, -1.0 + 2.0 * j / g, 0.0);
        for (int j = 0; j < g; j++)
            for (int i = 0; i < g; i++) {
                uint32_t a = (uint32_t)(j * (g + 1) + i), c = a + 1, d = a + (uint32_t)g + 2, e = a + (uint32_t)g + 1;
                mb_tri(&b, a, c, d, 0);
                mb_tri(&b, a, d, e, 0);
            }
        framed = 0;
    } else if (strcmp(name, "cube") == 0) {
        for (int i = 0; i < 8; i++)
            mb_vertex(&b, i & 1, (i >> 1) & 1, (i >> 2) & 1);
        static const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
        for (int k = 0; k < 6; k++) {
            mb_tri(&b, (uint32_t)f[k][0], (uint32_t)f[k][1], (uint32_t)f[k][2], 0);
            mb_tri(&b, (uint32_t)f[k][0], (uint32_t)f[k][2], (uint32_t)f[k][3], 0);
        }
        framed = 0;
    } else if (strcmp(name, "point") == 0) {
        for (int k = 0; k < 64; k++) {
            uint32_t a = mb_vertex(&b, 0.5, 0.5, 0.5), c = mb_vertex(&b, 0.5, 0.5, 0.5),
                     d = mb_vertex(&b, 0.5, 0.5, 0.5);
            mb_tri(&b, a, c, d, 0);
        }
        framed = 0;
    } else if (strcmp(name, "needles") == 0) {
        uint64_t rng = 0xfeedull;
        for (int k = 0; k < 500; k++) {
            double p[3] = {rng_unit(&rng), rng_unit(&rng), rng_unit(&rng)}, d[3], l = 0;
            for (int a = 0; a < 3; a++) {
                d[a] = 2.0 * rng_unit(&rng) - 1.0;
                l += d[a] * d[a];
            }
            l = sqrt(l) + 1e-12;
            for (int a = 0; a < 3; a++)
                d[a] = 0.5 * d[a] / l;
            uint32_t i0 = mb_vertex(&b, p[0], p[1], p[2]);
            uint32_t i1 = mb_vertex(&b, p[0] + d[0], p[1] + d[1], p[2] + d[2]);
            uint32_t i2 = mb_vertex(&b, p[0] + 0.5 * d[0] + 1e-6, p[1] + 0.5 * d[1], p[2] + 0.5 * d[2] + 1e-6);
            mb_tri(&b, i0, i1, i2, 0);
        }
        framed = 0;
    } else if (strcmp(name, "huge") == 0) {
        build_random(&b, 1000, 1e7);
        framed = 0;
    } else if (strcmp(name, "tiny") == 0) {
        build_random(&b, 1000, 1e-7);
        framed = 0;
    } else {
        st = sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "unknown built-in scene '%s' (known: %s)", name,
                       sgrt_scene_builtin_names());
    }
    if (st == SGRT_OK && b.failed)
        st = sgrt_last_status() != SGRT_OK ? sgrt_last_status() : SGRT_ERR_OUT_OF_MEMORY;
    if (st == SGRT_OK && !framed)
        sgrt_scene_frame_camera(s);
    return sgrt_scene_finish_load(s, st, path, t0, out);
}
