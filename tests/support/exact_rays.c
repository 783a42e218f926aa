/* exact_rays.c — ray classes of the exactness suite and their comparison
 * with the host oracle (exact_rays.h). */
#include "exact_rays.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "reference/oracle.h"
#include "render/rays.h"

static double xr_rand(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1p-53;
}

static void xr_box(const sgrt_scene *s, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; ++k)
        lo[k] = hi[k] = s->num_vertices ? s->vertices[k] : 0.0;
    for (uint32_t i = 0; i < s->num_vertices; ++i)
        for (int k = 0; k < 3; ++k) {
            double v = s->vertices[3 * i + k];
            lo[k] = v < lo[k] ? v : lo[k];
            hi[k] = v > hi[k] ? v : hi[k];
        }
}

static double xr_diameter(const double lo[3], const double hi[3])
{
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k)
        d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    return sqrt(d2);
}

static void xr_sphere_dir(uint64_t *seed, double d[3])
{
    double z = 2.0 * xr_rand(seed) - 1.0, phi = 6.283185307179586 * xr_rand(seed), r = sqrt(fmax(0.0, 1.0 - z * z));
    d[0] = r * cos(phi);
    d[1] = r * sin(phi);
    d[2] = z;
}

static sgrt_ray xr_make(const double o[3], const double d[3])
{
    sgrt_ray r = {(float)o[0], (float)o[1], (float)o[2], 0.0f, (float)d[0], (float)d[1], (float)d[2], INFINITY};
    return r;
}

sgrt_ray *sgrt_xr_telephoto(const sgrt_scene *s, double diameters, double fov_deg, uint32_t w, uint32_t h)
{
    double lo[3], hi[3];
    xr_box(s, lo, hi);
    double diam = xr_diameter(lo, hi), dir[3] = {0.6, 0.3, 0.74}, len = sqrt(0.36 + 0.09 + 0.5476);
    sgrt_scene tmp = *s;
    for (int k = 0; k < 3; ++k) {
        double c = 0.5 * (lo[k] + hi[k]);
        tmp.camera.eye[k] = (float)(c + diameters * diam * dir[k] / len);
        tmp.camera.look_at[k] = (float)c;
        tmp.camera.up[k] = k == 1 ? 1.0f : 0.0f;
    }
    tmp.camera.fov_deg =
        (float)(fov_deg > 0.0 ? fov_deg : 2.0 * atan(0.4 / diameters) * 180.0 / 3.141592653589793);
    sgrt_ray *rays = NULL;
    uint32_t n = 0;
    if (sgrt_rays_primary(&tmp, w, h, &rays, &n) != SGRT_OK)
        return NULL;
    return rays;
}

sgrt_ray *sgrt_xr_far_origins(const sgrt_scene *s, double diameters, uint32_t n, uint64_t seed)
{
    double lo[3], hi[3];
    xr_box(s, lo, hi);
    double diam = xr_diameter(lo, hi);
    sgrt_ray *rays = malloc((n ? n : 1) * sizeof *rays);
    if (!rays)
        return NULL;
    for (uint32_t i = 0; i < n; ++i) {
        double u[3], o[3], p[3], d[3];
        xr_sphere_dir(&seed, u);
        for (int k = 0; k < 3; ++k) {
            double c = 0.5 * (lo[k] + hi[k]);
            o[k] = c + diameters * diam * u[k];
            p[k] = lo[k] + (hi[k] - lo[k]) * xr_rand(&seed);
            d[k] = p[k] - (double)(float)o[k];
        }
        rays[i] = xr_make(o, d);
    }
    return rays;
}

sgrt_ray *sgrt_xr_edge_rays(const sgrt_scene *s, uint32_t first, uint32_t count, double dist, int inside,
                            uint32_t n, uint64_t seed)
{
    double lo[3], hi[3];
    xr_box(s, lo, hi);
    sgrt_ray *rays = malloc((n ? n : 1) * sizeof *rays);
    if (!rays || count == 0) {
        free(rays);
        return NULL;
    }
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t t = first + (uint32_t)(xr_rand(&seed) * count) % count;
        int e = (int)(xr_rand(&seed) * 3.0) % 3;
        const float *a = &s->vertices[3 * s->indices[3 * t + (uint32_t)e]];
        const float *b = &s->vertices[3 * s->indices[3 * t + (uint32_t)(e + 1) % 3]];
        double p[3], u[3], o[3], d[3];
        for (int k = 0; k < 3; ++k)
            p[k] = (i & 1) ? 0.5 * ((double)a[k] + b[k]) : a[k];
        xr_sphere_dir(&seed, u);
        double len = dist;
        if (inside) /* the largest distance along u that stays in the box */
            for (int k = 0; k < 3; ++k) {
                double room = u[k] > 0 ? (hi[k] - p[k]) / u[k] : (u[k] < 0 ? (lo[k] - p[k]) / u[k] : INFINITY);
                len = fmin(len, 0.999 * room);
            }
        for (int k = 0; k < 3; ++k) {
            o[k] = p[k] + len * u[k];
            d[k] = p[k] - (double)(float)o[k];
        }
        rays[i] = xr_make(o, d);
    }
    return rays;
}

static void xr_tri(const sgrt_scene *s, uint32_t i, double v[3][3])
{
    for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
            v[j][k] = s->vertices[3 * s->indices[3 * i + (uint32_t)j] + (uint32_t)k];
}

static void xr_normal(double v[3][3], double n[3])
{
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k)
        e1[k] = v[1][k] - v[0][k], e2[k] = v[2][k] - v[0][k];
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

/* A cosine-distributed direction about the unit normal nn. */
static void xr_cosine(uint64_t *seed, const double nn[3], double d[3])
{
    double t1[3], t2[3], a[3] = {fabs(nn[0]) < 0.9 ? 1.0 : 0.0, fabs(nn[0]) < 0.9 ? 0.0 : 1.0, 0.0};
    t1[0] = a[1] * nn[2] - a[2] * nn[1];
    t1[1] = a[2] * nn[0] - a[0] * nn[2];
    t1[2] = a[0] * nn[1] - a[1] * nn[0];
    double l1 = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (int k = 0; k < 3; ++k)
        t1[k] /= l1;
    t2[0] = nn[1] * t1[2] - nn[2] * t1[1];
    t2[1] = nn[2] * t1[0] - nn[0] * t1[2];
    t2[2] = nn[0] * t1[1] - nn[1] * t1[0];
    double r = sqrt(xr_rand(seed)), phi = 6.283185307179586 * xr_rand(seed), z = sqrt(fmax(0.0, 1.0 - r * r));
    for (int k = 0; k < 3; ++k)
        d[k] = r * cos(phi) * t1[k] + r * sin(phi) * t2[k] + z * nn[k];
}

sgrt_ray *sgrt_xr_bounce(const sgrt_scene *s, const sgrt_ray *rays, const sgrt_hit *hits, uint32_t count,
                         uint64_t seed, uint32_t *n_out)
{
    *n_out = 0;
    sgrt_ray *out = malloc((count ? count : 1) * sizeof *out);
    if (!out)
        return NULL;
    for (uint32_t i = 0; i < count; ++i) {
        if (hits[i].prim == SGRT_NO_HIT || hits[i].prim >= s->num_triangles)
            continue;
        double v[3][3], nn[3], p[3], o[3], d[3], in[3] = {rays[i].dx, rays[i].dy, rays[i].dz}, dot = 0.0, mag = 0.0;
        xr_tri(s, hits[i].prim, v);
        xr_normal(v, nn);
        double len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        if (!(len > 0.0))
            continue;
        for (int k = 0; k < 3; ++k) {
            nn[k] /= len;
            p[k] = (double)(float)(v[0][k] + hits[i].u * (v[1][k] - v[0][k]) + hits[i].v * (v[2][k] - v[0][k]));
            dot += nn[k] * in[k];
            mag = fmax(mag, fabs(p[k]));
        }
        if (dot > 0.0)
            for (int k = 0; k < 3; ++k)
                nn[k] = -nn[k];
        xr_cosine(&seed, nn, d);
        for (int k = 0; k < 3; ++k)
            o[k] = p[k] + 0x1p-20 * mag * nn[k];
        out[(*n_out)++] = xr_make(o, d);
    }
    return out;
}

sgrt_ray *sgrt_xr_diffuse(const sgrt_scene *s, double min_area, uint32_t n, uint64_t seed, uint32_t *n_out)
{
    *n_out = 0;
    double lo[3], hi[3];
    xr_box(s, lo, hi);
    uint32_t *big = malloc((s->num_triangles ? s->num_triangles : 1) * sizeof *big), nb = 0;
    sgrt_ray *rays = malloc((n ? n : 1) * sizeof *rays);
    if (!big || !rays) {
        free(big);
        free(rays);
        return NULL;
    }
    for (uint32_t i = 0; i < s->num_triangles; ++i) {
        double v[3][3], nn[3];
        xr_tri(s, i, v);
        xr_normal(v, nn);
        if (0.5 * sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]) >= min_area)
            big[nb++] = i;
    }
    if (nb == 0) {
        free(big);
        return rays;
    }
    for (uint32_t i = 0; i < n; ++i) {
        double v[3][3], nn[3], p[3], c[3], w1 = xr_rand(&seed), w2 = xr_rand(&seed);
        if (w1 + w2 > 1.0)
            w1 = 1.0 - w1, w2 = 1.0 - w2;
        xr_tri(s, big[(uint32_t)(xr_rand(&seed) * nb) % nb], v);
        xr_normal(v, nn);
        double len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]), side = 0.0, mag = 0.0;
        for (int k = 0; k < 3; ++k) {
            nn[k] /= len;
            p[k] = v[0][k] + w1 * (v[1][k] - v[0][k]) + w2 * (v[2][k] - v[0][k]);
            c[k] = 0.5 * (lo[k] + hi[k]);
            side += (c[k] - p[k]) * nn[k];
            mag = fmax(mag, fabs(p[k]));
        }
        if (side < 0.0)
            for (int k = 0; k < 3; ++k)
                nn[k] = -nn[k];
        double o[3], d[3];
        xr_cosine(&seed, nn, d);
        for (int k = 0; k < 3; ++k)
            o[k] = p[k] + 0x1p-20 * mag * nn[k];
        rays[i] = xr_make(o, d);
    }
    free(big);
    *n_out = n;
    return rays;
}

sgrt_hit *sgrt_xr_oracle(const sgrt_scene *s, const sgrt_ray *rays, uint32_t count)
{
    sgrt_hit *h = malloc((count ? count : 1) * sizeof *h);
    if (!h)
        return NULL;
#pragma omp parallel for schedule(dynamic, 16)
    for (int64_t i = 0; i < (int64_t)count; ++i)
        sgrt_oracle_closest(s, &rays[i], &h[i]);
    return h;
}

void sgrt_xr_hit_shape(const sgrt_scene *s, const sgrt_ray *ray, const sgrt_hit *ref, double *min_bary,
                       double *cosine)
{
    double v[3][3], n[3], d[3] = {ray->dx, ray->dy, ray->dz};
    xr_tri(s, ref->prim, v);
    xr_normal(v, n);
    double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), dl = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    *cosine = nl > 0.0 && dl > 0.0 ? fabs(n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / (nl * dl) : 0.0;
    double u = ref->u, w = ref->v;
    *min_bary = fmin(fmin(u, w), 1.0 - u - w);
}

void sgrt_xr_compare(const sgrt_scene *s, const sgrt_ray *rays, const sgrt_hit *ref, const sgrt_hit *got,
                     uint32_t count, sgrt_xr_tally *out)
{
    memset(out, 0, sizeof *out);
    out->rays = count;
    out->first_bad = UINT32_MAX;
    for (uint32_t i = 0; i < count; ++i) {
        int rh = ref[i].prim != SGRT_NO_HIT, gh = got[i].prim != SGRT_NO_HIT, bad = 0;
        double tol = rh ? sgrt_oracle_t_tolerance(s, &rays[i], &ref[i]) : 0.0;
        if (rh != gh || (rh && fabs((double)got[i].t - ref[i].t) > tol)) {
            out->differ++;
            bad = 1;
        }
        if (rh) {
            double mb, cs;
            sgrt_xr_hit_shape(s, &rays[i], &ref[i], &mb, &cs);
            if (mb >= 1e-3) {
                out->interior++;
                if (!gh || (double)got[i].t > ref[i].t + tol) {
                    out->interior_lost++;
                    bad = 1;
                }
            }
            if (gh && cs >= 1e-3 && got[i].prim == ref[i].prim) {
                double rel = fabs((double)got[i].t - ref[i].t) / fabs((double)ref[i].t);
                out->t_checked++;
                out->t_worst = rel > out->t_worst ? rel : out->t_worst;
                if (rel > 1e-5) {
                    out->t_bad++;
                    bad = 1;
                }
            }
        }
        if (bad && out->first_bad == UINT32_MAX)
            out->first_bad = i;
    }
}

sgrt_scene *sgrt_xr_room_scene(void)
{
    sgrt_scene *s = sgrt_scene_alloc("test:room");
    if (!s)
        return NULL;
    static const double box[2][2][3] = {{{500, 500, 500}, {1500, 800, 1500}}, {{900, 500, 900}, {1100, 600, 1100}}};
    static const int faces[6][4] = {{0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    s->num_vertices = 16;
    s->num_triangles = 24;
    s->vertices = malloc(16 * 3 * sizeof(float));
    s->indices = malloc(24 * 3 * sizeof(uint32_t));
    s->tri_material = calloc(24, sizeof(uint32_t));
    if (!s->vertices || !s->indices || !s->tri_material) {
        sgrt_scene_destroy(s);
        return NULL;
    }
    for (int b = 0; b < 2; ++b) {
        for (int i = 0; i < 8; ++i)
            for (int k = 0; k < 3; ++k)
                s->vertices[3 * (8 * b + i) + k] = (float)box[b][(i >> k) & 1][k];
        for (int f = 0; f < 6; ++f) {
            uint32_t *t = &s->indices[3 * (12 * b + 2 * f)], o = 8u * (uint32_t)b;
            const int *q = faces[f];
            t[0] = o + (uint32_t)q[0], t[1] = o + (uint32_t)q[1], t[2] = o + (uint32_t)q[2];
            t[3] = o + (uint32_t)q[0], t[4] = o + (uint32_t)q[2], t[5] = o + (uint32_t)q[3];
        }
    }
    sgrt_scene_frame_camera(s);
    return s;
}
