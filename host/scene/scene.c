/* scene.c — the scene object: allocation, loading by file type, validation,
 * framing camera, kernel camera, triangle gathering, subdivision, figures. */
#define _POSIX_C_SOURCE 200809L
#include "util/clock.h"
#include "scene/scene.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/parse_util.h"
#include "scene/scene_internal.h"
#include "util/error.h"

#define SGRT_PI 3.14159265358979323846

sgrt_scene *sgrt_scene_alloc(const char *path)
{
    sgrt_scene *s = sgrt_calloc(1, sizeof *s, "scene");
    if (!s)
        return NULL;
    const char *p = path ? path : "(scene)";
    s->path = sgrt_malloc(strlen(p) + 1, "scene path");
    s->materials = sgrt_calloc(1, sizeof *s->materials, "materials");
    s->material_names = sgrt_calloc(1, sizeof *s->material_names, "material names");
    if (!s->path || !s->materials || !s->material_names) {
        sgrt_scene_destroy(s);
        return NULL;
    }
    memcpy(s->path, p, strlen(p) + 1);
    s->num_materials = 1;
    s->materials[0].kd.x = s->materials[0].kd.y = s->materials[0].kd.z = SGRT_DEFAULT_KD;
    snprintf(s->material_names[0], SGRT_MATERIAL_NAME_MAX, "(default)");
    s->width = SGRT_DEFAULT_WIDTH;
    s->height = SGRT_DEFAULT_HEIGHT;
    s->camera.up[1] = 1.0f;
    s->camera.look_at[2] = -1.0f;
    s->camera.fov_deg = 45.0f;
    return s;
}

void sgrt_scene_destroy(sgrt_scene *scene)
{
    if (!scene)
        return;
    free(scene->path);
    free(scene->vertices);
    free(scene->indices);
    free(scene->tri_material);
    free(scene->materials);
    free(scene->material_names);
    free(scene->lights);
    free(scene);
}

sgrt_status sgrt_scene_add_light(sgrt_scene *scene, const float pos[3], const float intensity[3])
{
    sgrt_point_light *nl = sgrt_realloc(scene->lights, (scene->num_lights + 1) * sizeof *nl, "lights");
    if (!nl)
        return SGRT_ERR_OUT_OF_MEMORY;
    scene->lights = nl;
    sgrt_point_light *l = &nl[scene->num_lights++];
    memset(l, 0, sizeof *l);
    l->position.x = pos[0];
    l->position.y = pos[1];
    l->position.z = pos[2];
    l->intensity.x = intensity[0];
    l->intensity.y = intensity[1];
    l->intensity.z = intensity[2];
    return SGRT_OK;
}

sgrt_status sgrt_scene_add_material(sgrt_scene *scene, const char *name, const float kd[3],
                                    const float ke[3], uint32_t flags, uint32_t *index)
{
    uint32_t n = scene->num_materials;
    sgrt_material *nm = sgrt_realloc(scene->materials, (n + 1) * sizeof *nm, "materials");
    if (!nm)
        return SGRT_ERR_OUT_OF_MEMORY;
    scene->materials = nm;
    char(*nn)[SGRT_MATERIAL_NAME_MAX] =
        sgrt_realloc(scene->material_names, (n + 1) * sizeof *nn, "material names");
    if (!nn)
        return SGRT_ERR_OUT_OF_MEMORY;
    scene->material_names = nn;
    memset(&nm[n], 0, sizeof nm[n]);
    nm[n].kd.x = kd[0];
    nm[n].kd.y = kd[1];
    nm[n].kd.z = kd[2];
    nm[n].ke.x = ke[0];
    nm[n].ke.y = ke[1];
    nm[n].ke.z = ke[2];
    nm[n].flags.x = flags;
    snprintf(nn[n], SGRT_MATERIAL_NAME_MAX, "%s", name);
    scene->num_materials = n + 1;
    if (index)
        *index = n;
    return SGRT_OK;
}

sgrt_status sgrt_scene_finish_load(sgrt_scene *s, sgrt_status st, const char *what, double t0, sgrt_scene **out)
{
    if (st == SGRT_OK)
        st = sgrt_scene_validate(s, what);
    if (st != SGRT_OK) {
        sgrt_scene_destroy(s);
        return st;
    }
    s->load_seconds = sgrt_clock_seconds() - t0;
    *out = s;
    return SGRT_OK;
}

sgrt_status sgrt_scene_load_mesh(sgrt_scene *scene, const char *path)
{
    if (sgrt_path_has_suffix(path, ".obj") || sgrt_path_has_suffix(path, ".obj.gz"))
        return sgrt_load_obj(scene, path);
    if (sgrt_path_has_suffix(path, ".ply") || sgrt_path_has_suffix(path, ".ply.gz"))
        return sgrt_load_ply(scene, path);
    return sgrt_fail(SGRT_ERR_UNSUPPORTED, "%s: unknown mesh format (expected .obj, .obj.gz, .ply or .ply.gz)",
                     path);
}

sgrt_status sgrt_scene_load(const char *path, const sgrt_load_options *options, sgrt_scene **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_scene_load: out is NULL");
    *out = NULL;
    if (!path || !path[0])
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_scene_load: no path given");
    double t0 = sgrt_clock_seconds();
    sgrt_scene *s = sgrt_scene_alloc(path);
    if (!s)
        return SGRT_ERR_OUT_OF_MEMORY;
    sgrt_status st;
    if (sgrt_path_has_suffix(path, ".json")) {
        st = sgrt_load_scene_json(s, path, options);
    } else if (sgrt_path_has_suffix(path, ".obj") || sgrt_path_has_suffix(path, ".obj.gz") ||
               sgrt_path_has_suffix(path, ".ply") || sgrt_path_has_suffix(path, ".ply.gz")) {
        st = sgrt_scene_load_mesh(s, path);
        if (st == SGRT_OK && options && options->subdivide > 1)
            st = sgrt_scene_subdivide(s, options->subdivide);
        if (st == SGRT_OK)
            sgrt_scene_frame_camera(s);
    } else {
        st = sgrt_fail(SGRT_ERR_UNSUPPORTED,
                       "%s: unknown scene format (expected .json, .obj, .obj.gz, .ply or .ply.gz)", path);
    }
    return sgrt_scene_finish_load(s, st, path, t0, out);
}

static int finite3(const float v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

sgrt_status sgrt_scene_validate(const sgrt_scene *s, const char *what)
{
    if (!what)
        what = s->path;
    if (s->num_materials < 1 || !s->materials)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: scene has no default material", what);
    for (uint32_t i = 0; i < s->num_vertices; i++) {
        const float *v = &s->vertices[3 * (size_t)i];
        if (!finite3(v))
            return sgrt_fail(SGRT_ERR_PARSE, "%s: vertex %u has a non-finite coordinate (%g %g %g)", what, i,
                             (double)v[0], (double)v[1], (double)v[2]);
    }
    for (uint32_t t = 0; t < s->num_triangles; t++) {
        for (int k = 0; k < 3; k++) {
            uint32_t i = s->indices[3 * (size_t)t + (size_t)k];
            if (i >= s->num_vertices)
                return sgrt_fail(SGRT_ERR_PARSE, "%s: triangle %u: vertex index %u out of range (%u vertices)",
                                 what, t, i, s->num_vertices);
        }
        if (s->tri_material && s->tri_material[t] >= s->num_materials)
            return sgrt_fail(SGRT_ERR_PARSE, "%s: triangle %u: material %u out of range (%u materials)", what,
                             t, s->tri_material[t], s->num_materials);
    }
    for (uint32_t m = 0; m < s->num_materials; m++) {
        const sgrt_material *mt = &s->materials[m];
        float v[9] = {mt->kd.x, mt->kd.y, mt->kd.z, mt->ke.x, mt->ke.y, mt->ke.z, mt->ks.x, mt->ks.y, mt->ks.z};
        for (int k = 0; k < 9; k++)
            if (!isfinite(v[k]))
                return sgrt_fail(SGRT_ERR_PARSE, "%s: material '%s' has a non-finite value", what,
                                 s->material_names ? s->material_names[m] : "?");
    }
    if (s->width == 0 || s->height == 0 || s->width > SGRT_MAX_IMAGE_SIDE || s->height > SGRT_MAX_IMAGE_SIDE)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: image size %ux%u out of range (1..%u per side)", what,
                         s->width, s->height, SGRT_MAX_IMAGE_SIDE);
    const sgrt_camera_desc *c = &s->camera;
    if (!finite3(c->eye) || !finite3(c->look_at) || !finite3(c->up) || !isfinite(c->fov_deg))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: camera has a non-finite value", what);
    if (!(c->fov_deg > 0.0f && c->fov_deg < 180.0f))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: camera fov %g out of range (0, 180) degrees", what,
                         (double)c->fov_deg);
    double f[3] = {(double)c->look_at[0] - c->eye[0], (double)c->look_at[1] - c->eye[1],
                   (double)c->look_at[2] - c->eye[2]};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (!(fl > 0.0))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: camera eye equals look_at", what);
    double u[3] = {c->up[0], c->up[1], c->up[2]};
    double ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    double cx = f[1] * u[2] - f[2] * u[1], cy = f[2] * u[0] - f[0] * u[2], cz = f[0] * u[1] - f[1] * u[0];
    if (!(ul > 0.0) || !(sqrt(cx * cx + cy * cy + cz * cz) > 1e-6 * fl * ul))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: camera up vector is zero or parallel to the view direction",
                         what);
    for (uint32_t i = 0; i < s->num_lights; i++) {
        const sgrt_point_light *l = &s->lights[i];
        float p[3] = {l->position.x, l->position.y, l->position.z};
        float in[3] = {l->intensity.x, l->intensity.y, l->intensity.z};
        if (!finite3(p) || !finite3(in))
            return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: light %u has a non-finite value", what, i);
        if (in[0] < 0.0f || in[1] < 0.0f || in[2] < 0.0f)
            return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: light %u has a negative intensity", what, i);
    }
    return SGRT_OK;
}

void sgrt_scene_bounds(const sgrt_scene *s, float lo[3], float hi[3])
{
    float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
    size_t n = 3 * (size_t)s->num_triangles;
    for (size_t k = 0; k < n; k++) {
        uint32_t i = s->indices[k];
        if (i >= s->num_vertices)
            continue;
        const float *v = &s->vertices[3 * (size_t)i];
        for (int a = 0; a < 3; a++) {
            mn[a] = v[a] < mn[a] ? v[a] : mn[a];
            mx[a] = v[a] > mx[a] ? v[a] : mx[a];
        }
    }
    for (int a = 0; a < 3; a++) {
        lo[a] = mn[a];
        hi[a] = mx[a];
    }
}

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0.0) {
        v[0] /= l;
        v[1] /= l;
        v[2] /= l;
    }
}

static void cross3(const double a[3], const double b[3], double r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

void sgrt_scene_frame_camera_ex(sgrt_scene *s, int add_light)
{
    float lo[3], hi[3];
    sgrt_scene_bounds(s, lo, hi);
    double c[3] = {0, 0, 0}, r = 1.0;
    if (lo[0] <= hi[0]) {
        double d2 = 0.0, mag = 0.0;
        for (int a = 0; a < 3; a++) {
            c[a] = 0.5 * ((double)lo[a] + hi[a]);
            d2 += ((double)hi[a] - lo[a]) * ((double)hi[a] - lo[a]);
            mag = fmax(mag, fabs(c[a]));
        }
        r = 0.5 * sqrt(d2);
        /* A point-like scene: still a valid camera a little away from it. */
        if (!(r > 1e-6 * mag) || r == 0.0)
            r = mag > 0.0 ? 1e-3 * mag : 1.0;
    }
    const double fov = 45.0;
    double dir[3] = {0.3, 0.35, 1.0};
    normalize3(dir);
    /* Bounding sphere inside the vertical fov (the horizontal one is wider). */
    double dist = r / sin(0.5 * fov * SGRT_PI / 180.0) * 1.05;
    sgrt_camera_desc *cam = &s->camera;
    for (int a = 0; a < 3; a++) {
        /* Keep the camera finite for extents near FLT_MAX (it then frames less). */
        cam->eye[a] = (float)fmax(-FLT_MAX, fmin(FLT_MAX, c[a] + dir[a] * dist));
        cam->look_at[a] = (float)c[a];
        cam->up[a] = a == 1 ? 1.0f : 0.0f;
    }
    cam->fov_deg = (float)fov;
    if (add_light && s->num_lights == 0) {
        double fwd[3] = {-dir[0], -dir[1], -dir[2]}, up[3] = {0, 1, 0}, right[3], up2[3];
        cross3(fwd, up, right);
        normalize3(right);
        cross3(right, fwd, up2);
        float pos[3];
        double l2 = 0.0;
        for (int a = 0; a < 3; a++) {
            double p = c[a] + dir[a] * dist + (0.35 * right[a] + 0.5 * up2[a]) * dist;
            pos[a] = (float)fmax(-FLT_MAX, fmin(FLT_MAX, p));
            l2 += (p - c[a]) * (p - c[a]);
        }
        /* Irradiance I / d^2 = 1 at the centre of the box. */
        float li = (float)fmin(l2, FLT_MAX);
        float in[3] = {li, li, li};
        sgrt_scene_add_light(s, pos, in);
    }
}

void sgrt_scene_frame_camera(sgrt_scene *scene) { sgrt_scene_frame_camera_ex(scene, 1); }

sgrt_camera sgrt_scene_kernel_camera(const sgrt_scene *s)
{
    sgrt_camera k;
    memset(&k, 0, sizeof k);
    const sgrt_camera_desc *c = &s->camera;
    double f[3] = {(double)c->look_at[0] - c->eye[0], (double)c->look_at[1] - c->eye[1],
                   (double)c->look_at[2] - c->eye[2]};
    double up[3] = {c->up[0], c->up[1], c->up[2]}, right[3], u2[3];
    normalize3(f);
    cross3(f, up, right);
    normalize3(right);
    cross3(right, f, u2);
    normalize3(u2);
    double t = tan(0.5 * (double)c->fov_deg * SGRT_PI / 180.0);
    double aspect = s->height ? (double)s->width / (double)s->height : 1.0;
    k.eye.x = c->eye[0];
    k.eye.y = c->eye[1];
    k.eye.z = c->eye[2];
    k.forward.x = (float)f[0];
    k.forward.y = (float)f[1];
    k.forward.z = (float)f[2];
    k.right.x = (float)(right[0] * t * aspect);
    k.right.y = (float)(right[1] * t * aspect);
    k.right.z = (float)(right[2] * t * aspect);
    k.up.x = (float)(u2[0] * t);
    k.up.y = (float)(u2[1] * t);
    k.up.z = (float)(u2[2] * t);
    k.size.x = s->width;
    k.size.y = s->height;
    return k;
}

sgrt_triangle *sgrt_scene_gather_triangles(const sgrt_scene *s, const uint32_t *order, uint32_t count)
{
    uint32_t n = order ? count : s->num_triangles;
    sgrt_triangle *t = sgrt_calloc(n ? n : 1, sizeof *t, "triangle buffer");
    if (!t)
        return NULL;
    for (uint32_t i = 0; i < n; i++) {
        sgrt_float4 *dst[3] = {&t[i].v0, &t[i].v1, &t[i].v2};
        size_t src = order ? order[i] : i;
        for (int k = 0; k < 3; k++) {
            const float *v = &s->vertices[3 * (size_t)s->indices[3 * src + (size_t)k]];
            dst[k]->x = v[0];
            dst[k]->y = v[1];
            dst[k]->z = v[2];
            dst[k]->w = 0.0f;
        }
    }
    return t;
}

void sgrt_scene_get_info(const sgrt_scene *s, sgrt_scene_info *info)
{
    memset(info, 0, sizeof *info);
    if (!s)
        return;
    info->num_triangles = s->num_triangles;
    info->num_vertices = s->num_vertices;
    info->num_materials = s->num_materials;
    info->num_lights = s->num_lights;
    info->width = s->width;
    info->height = s->height;
    info->load_seconds = s->load_seconds;
    memcpy(info->eye, s->camera.eye, sizeof info->eye);
    memcpy(info->look_at, s->camera.look_at, sizeof info->look_at);
    memcpy(info->up, s->camera.up, sizeof info->up);
    info->fov_deg = s->camera.fov_deg;
    sgrt_scene_bounds(s, info->bounds_min, info->bounds_max);
    for (uint32_t t = 0; t < s->num_triangles; t++) {
        const uint32_t *ix = &s->indices[3 * (size_t)t];
        const float *a = &s->vertices[3 * (size_t)ix[0]];
        const float *b = &s->vertices[3 * (size_t)ix[1]];
        const float *c = &s->vertices[3 * (size_t)ix[2]];
        double e1[3] = {(double)b[0] - a[0], (double)b[1] - a[1], (double)b[2] - a[2]};
        double e2[3] = {(double)c[0] - a[0], (double)c[1] - a[1], (double)c[2] - a[2]};
        double n[3];
        cross3(e1, e2, n);
        if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0)
            info->num_degenerate++;
        if (s->tri_material) {
            const sgrt_material *m = &s->materials[s->tri_material[t]];
            if (m->ke.x != 0.0f || m->ke.y != 0.0f || m->ke.z != 0.0f)
                info->num_emissive++;
        }
    }
}

void sgrt_scene_get_mesh(const sgrt_scene *s, float *vertices, uint32_t *triangles)
{
    if (!s)
        return;
    if (vertices && s->num_vertices)
        memcpy(vertices, s->vertices, (size_t)s->num_vertices * 3 * sizeof(float));
    if (triangles && s->num_triangles)
        memcpy(triangles, s->indices, (size_t)s->num_triangles * 3 * sizeof(uint32_t));
}

sgrt_status sgrt_scene_set_size(sgrt_scene *s, uint32_t width, uint32_t height)
{
    if (!s)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_scene_set_size: scene is NULL");
    uint32_t w = width ? width : s->width, h = height ? height : s->height;
    if (w > SGRT_MAX_IMAGE_SIDE || h > SGRT_MAX_IMAGE_SIDE)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "image size %ux%u out of range (1..%u per side)", w, h,
                         SGRT_MAX_IMAGE_SIDE);
    s->width = w;
    s->height = h;
    return SGRT_OK;
}

/* Point of barycentric grid position (i, j) of n on triangle (a, b, c) with
 * vertex ids ia, ib, ic. Points on an edge are computed from the edge's two
 * end points in the order of their vertex ids, so that the two triangles
 * sharing the edge produce bitwise-identical points (no cracks). */
static void subdiv_point(const float *V, const uint32_t id[3], uint32_t i, uint32_t j, uint32_t n, float out[3])
{
    uint32_t w[3] = {n - i - j, i, j}; /* weights of vertices 0, 1, 2 */
    int zero = -1, nz = 0;
    for (int k = 0; k < 3; k++) {
        if (w[k] == 0)
            zero = k;
        else
            nz++;
    }
    if (nz == 1) {
        for (int k = 0; k < 3; k++)
            if (w[k]) {
                memcpy(out, &V[3 * (size_t)id[k]], 3 * sizeof(float));
                return;
            }
    }
    if (nz == 2) {
        int p = (zero + 1) % 3, q = (zero + 2) % 3;
        if (id[q] < id[p] || (id[q] == id[p] && q < p)) {
            int tmp = p;
            p = q;
            q = tmp;
        }
        const float *A = &V[3 * (size_t)id[p]], *B = &V[3 * (size_t)id[q]];
        double t = (double)w[q] / (double)n;
        for (int a = 0; a < 3; a++)
            out[a] = (float)((double)A[a] + ((double)B[a] - (double)A[a]) * t);
        return;
    }
    const float *A = &V[3 * (size_t)id[0]], *B = &V[3 * (size_t)id[1]], *C = &V[3 * (size_t)id[2]];
    for (int a = 0; a < 3; a++)
        out[a] = (float)(((double)A[a] * w[0] + (double)B[a] * w[1] + (double)C[a] * w[2]) / (double)n);
}

/* Triangle `to` of a subdivision: indices (a, b, c), material m (M may be NULL). */
static void subdiv_emit(uint32_t *I, uint32_t *M, size_t to, uint32_t a, uint32_t b, uint32_t c, uint32_t m)
{
    I[3 * to] = a;
    I[3 * to + 1] = b;
    I[3 * to + 2] = c;
    if (M)
        M[to] = m;
}

sgrt_status sgrt_scene_subdivide(sgrt_scene *s, uint32_t n)
{
    if (n <= 1)
        return SGRT_OK;
    uint64_t per_tri = (uint64_t)n * n;
    uint64_t per_vert = ((uint64_t)n + 1) * ((uint64_t)n + 2) / 2;
    uint64_t nt = (uint64_t)s->num_triangles * per_tri;
    uint64_t nv = (uint64_t)s->num_triangles * per_vert;
    if (n > 65535 || nt > UINT32_MAX || nv > UINT32_MAX)
        return sgrt_fail(SGRT_ERR_LIMIT,
                         "%s: subdividing %u triangles by %u would give %llu triangles and %llu vertices "
                         "(limit %u)",
                         s->path, s->num_triangles, n, (unsigned long long)nt, (unsigned long long)nv, UINT32_MAX);
    if (nt * 20 + nv * 12 > (uint64_t)SIZE_MAX / 2)
        return sgrt_fail(SGRT_ERR_LIMIT, "%s: subdivision by %u needs too much memory", s->path, n);
    float *V = sgrt_malloc((size_t)nv * 3 * sizeof(float), "subdivided vertices");
    uint32_t *I = sgrt_malloc((size_t)nt * 3 * sizeof(uint32_t), "subdivided indices");
    uint32_t *M = s->tri_material ? sgrt_malloc((size_t)nt * sizeof(uint32_t), "subdivided materials") : NULL;
    if (!V || !I || (s->tri_material && !M)) {
        free(V);
        free(I);
        free(M);
        return sgrt_fail(SGRT_ERR_LIMIT, "%s: out of memory subdividing %u triangles into %llu", s->path,
                         s->num_triangles, (unsigned long long)nt);
    }
    size_t vo = 0, to = 0;
    for (uint32_t t = 0; t < s->num_triangles; t++) {
        const uint32_t *id = &s->indices[3 * (size_t)t];
        uint32_t base = (uint32_t)vo;
        /* Row i (0..n) holds n - i + 1 points j = 0..n-i; index of (i, j). */
        for (uint32_t i = 0; i <= n; i++)
            for (uint32_t j = 0; j <= n - i; j++)
                subdiv_point(s->vertices, id, i, j, n, &V[3 * vo++]);
#define SUBDIV_IDX(i, j) (base + (i) * (n + 1) - (i) * ((i) - 1) / 2 + (j))
        for (uint32_t i = 0; i < n; i++) {
            for (uint32_t j = 0; j < n - i; j++) {
                /* Upward triangle keeps the orientation of (v0, v1, v2). */
                uint32_t a = SUBDIV_IDX(i, j), b = SUBDIV_IDX(i + 1, j), c = SUBDIV_IDX(i, j + 1);
                subdiv_emit(I, M, to++, a, b, c, M ? s->tri_material[t] : 0);
                if (j + 1 < n - i)
                    subdiv_emit(I, M, to++, b, SUBDIV_IDX(i + 1, j + 1), c, M ? s->tri_material[t] : 0);
            }
        }
#undef SUBDIV_IDX
    }
    free(s->vertices);
    free(s->indices);
    free(s->tri_material);
    s->vertices = V;
    s->indices = I;
    s->tri_material = M;
    s->num_vertices = (uint32_t)nv;
    s->num_triangles = (uint32_t)nt;
    return SGRT_OK;
}

sgrt_status sgrt_scene_set_camera(sgrt_scene *s, const float eye[3], const float look_at[3], const float up[3],
                                  float fov_deg)
{
    if (!s)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_scene_set_camera: scene is NULL");
    sgrt_camera_desc saved = s->camera;
    for (int a = 0; a < 3; a++) {
        if (eye)
            s->camera.eye[a] = eye[a];
        if (look_at)
            s->camera.look_at[a] = look_at[a];
        if (up)
            s->camera.up[a] = up[a];
    }
    if (fov_deg != 0.0f)
        s->camera.fov_deg = fov_deg;
    /* The same checks as a scene file's camera; a refused camera changes nothing. */
    sgrt_status st = sgrt_scene_validate(s, "new camera");
    if (st != SGRT_OK)
        s->camera = saved;
    return st;
}

sgrt_status sgrt_scene_create(const float *vertices, uint32_t num_vertices, const uint32_t *triangles,
                              uint32_t num_triangles, sgrt_scene **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_scene_create: out is NULL");
    *out = NULL;
    if ((num_vertices && !vertices) || (num_triangles && !triangles))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_scene_create: NULL vertices or triangles");
    double t0 = sgrt_clock_seconds();
    sgrt_scene *s = sgrt_scene_alloc("arrays");
    if (!s)
        return SGRT_ERR_OUT_OF_MEMORY;
    s->vertices = sgrt_malloc((size_t)num_vertices * 3 * sizeof(float) + 1, "vertices");
    s->indices = sgrt_malloc((size_t)num_triangles * 3 * sizeof(uint32_t) + 1, "triangles");
    s->tri_material = sgrt_calloc((size_t)num_triangles + 1, sizeof(uint32_t), "triangle materials");
    if (!s->vertices || !s->indices || !s->tri_material) {
        sgrt_scene_destroy(s);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    if (num_vertices)
        memcpy(s->vertices, vertices, (size_t)num_vertices * 3 * sizeof(float));
    if (num_triangles)
        memcpy(s->indices, triangles, (size_t)num_triangles * 3 * sizeof(uint32_t));
    s->num_vertices = num_vertices;
    s->num_triangles = num_triangles;
    sgrt_scene_frame_camera(s);
    sgrt_status st = sgrt_scene_validate(s, "arrays");
    if (st != SGRT_OK) {
        sgrt_scene_destroy(s);
        return st;
    }
    s->load_seconds = sgrt_clock_seconds() - t0;
    *out = s;
    return SGRT_OK;
}
