/* rays.c — primary, shadow and diffuse ray sets for benchmarks and tests. */
#include "render/rays.h"

#include <math.h>
#include <stdlib.h>

#include "util/error.h"

/* Bits 0, 2, 4, ... of a Morton code, packed: one coordinate. */
static uint32_t morton_coord(uint64_t code)
{
    uint64_t c = code & 0x5555555555555555u;
    c = (c | c >> 1) & 0x3333333333333333u;
    c = (c | c >> 2) & 0x0f0f0f0f0f0f0f0fu;
    c = (c | c >> 4) & 0x00ff00ff00ff00ffu;
    c = (c | c >> 8) & 0x0000ffff0000ffffu;
    c = (c | c >> 16) & 0x00000000ffffffffu;
    return (uint32_t)c;
}

void sgrt_rays_primary_pixels(uint32_t w, uint32_t h, uint32_t *pixel)
{
    uint32_t tw = (w + 3u) / 4u, th = (h + 3u) / 4u, side = 1;
    while (side < tw || side < th)
        side *= 2u;
    uint32_t i = 0;
    for (uint64_t code = 0; code < (uint64_t)side * side; ++code) {
        uint32_t tx = 4u * morton_coord(code), ty = 4u * morton_coord(code >> 1);
        if (tx >= w || ty >= h)
            continue; /* a code past the tile grid */
        for (uint32_t y = ty; y < ty + 4 && y < h; ++y)
            for (uint32_t x = tx; x < tx + 4 && x < w; ++x)
                pixel[i++] = y * w + x;
    }
}

sgrt_status sgrt_rays_primary(const sgrt_scene *scene, uint32_t w, uint32_t h, sgrt_ray **rays, uint32_t *count)
{
    sgrt_camera cam = sgrt_scene_kernel_camera(scene);
    cam.size.x = w; /* the ray set's image size */
    cam.size.y = h;
    sgrt_ray *r = sgrt_malloc((size_t)w * h * sizeof *r, "primary rays");
    uint32_t *pixel = sgrt_malloc((size_t)w * h * sizeof *pixel, "primary ray order");
    if (!r || !pixel) {
        free(r);
        free(pixel);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    sgrt_rays_primary_pixels(w, h, pixel);
    for (uint32_t i = 0; i < w * h; ++i) {
        uint32_t x = pixel[i] % w, y = pixel[i] / w;
        float d[3];
        sgrt_camera_ray_dir(&cam, (float)x + 0.5f, (float)y + 0.5f, d); /* the kernels' camera rays */
        r[i] = (sgrt_ray){cam.eye.x, cam.eye.y, cam.eye.z, 0.0f, d[0], d[1], d[2], INFINITY};
    }
    free(pixel);
    *rays = r;
    *count = w * h;
    return SGRT_OK;
}

void sgrt_hit_frame(const sgrt_scene *s, const sgrt_ray *r, const sgrt_hit *h, float p_off[3], float n[3])
{
    const float *a = &s->vertices[3 * s->indices[3 * h->prim]], *b = &s->vertices[3 * s->indices[3 * h->prim + 1]],
                *c = &s->vertices[3 * s->indices[3 * h->prim + 2]];
    float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    float nn[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    float len = sqrtf(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    if (len > 0.0f)
        nn[0] /= len, nn[1] /= len, nn[2] /= len;
    else
        nn[0] = 0.0f, nn[1] = 0.0f, nn[2] = 1.0f;
    if (nn[0] * r->dx + nn[1] * r->dy + nn[2] * r->dz > 0.0f)
        nn[0] = -nn[0], nn[1] = -nn[1], nn[2] = -nn[2];
    float w0 = 1.0f - h->u - h->v, p[3], m = 0.0f;
    for (int k = 0; k < 3; ++k)
        p[k] = w0 * a[k] + h->u * b[k] + h->v * c[k];
    for (int k = 0; k < 3; ++k) {
        m = fabsf(p[k]) > m ? fabsf(p[k]) : m;
        m = fabsf(a[k] - p[k]) > m ? fabsf(a[k] - p[k]) : m;
        m = fabsf(b[k] - p[k]) > m ? fabsf(b[k] - p[k]) : m;
        m = fabsf(c[k] - p[k]) > m ? fabsf(c[k] - p[k]) : m;
    }
    float eps = m * 0x1p-16f + 0x1p-100f; /* kernels/shading.h, sgrt_offset_ray */
    for (int k = 0; k < 3; ++k) {
        p_off[k] = p[k] + nn[k] * eps;
        n[k] = nn[k];
    }
}

sgrt_status sgrt_rays_shadow(const sgrt_scene *s, const sgrt_ray *primary, const sgrt_hit *hits, uint32_t n,
                             sgrt_ray **rays, uint32_t *count)
{
    size_t cap = (size_t)n * (s->num_lights ? s->num_lights : 1);
    sgrt_ray *r = sgrt_malloc(cap * sizeof *r, "shadow rays");
    if (!r)
        return SGRT_ERR_OUT_OF_MEMORY;
    uint32_t k = 0;
    for (uint32_t l = 0; l < s->num_lights; ++l)
        for (uint32_t i = 0; i < n; ++i) {
            if (hits[i].prim == SGRT_NO_HIT)
                continue;
            float p[3], nn[3];
            sgrt_hit_frame(s, &primary[i], &hits[i], p, nn);
            const sgrt_float4 *lp = &s->lights[l].position;
            r[k++] = (sgrt_ray){p[0], p[1], p[2], 0.0f, lp->x - p[0], lp->y - p[1], lp->z - p[2], 1.0f};
        }
    *rays = r;
    *count = k;
    return SGRT_OK;
}

static float rnd(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (float)(z >> 40) * (1.0f / 16777216.0f);
}

sgrt_status sgrt_rays_diffuse(const sgrt_scene *s, const sgrt_ray *primary, const sgrt_hit *hits, uint32_t n,
                              uint64_t seed, sgrt_ray **rays, uint32_t *count)
{
    sgrt_ray *r = sgrt_malloc((size_t)(n ? n : 1) * sizeof *r, "diffuse rays");
    if (!r)
        return SGRT_ERR_OUT_OF_MEMORY;
    uint32_t k = 0;
    for (uint32_t i = 0; i < n; ++i) {
        if (hits[i].prim == SGRT_NO_HIT)
            continue;
        float p[3], nn[3];
        sgrt_hit_frame(s, &primary[i], &hits[i], p, nn);
        /* Orthonormal basis (Duff et al. 2017) and a cosine-weighted direction. */
        float sign = copysignf(1.0f, nn[2]), a = -1.0f / (sign + nn[2]), b = nn[0] * nn[1] * a;
        float t1[3] = {1.0f + sign * nn[0] * nn[0] * a, sign * b, -sign * nn[0]};
        float t2[3] = {b, sign + nn[1] * nn[1] * a, -nn[1]};
        float u1 = rnd(&seed), u2 = rnd(&seed), rr = sqrtf(u1), phi = 6.28318531f * u2;
        float x = rr * cosf(phi), y = rr * sinf(phi), z = sqrtf(fmaxf(0.0f, 1.0f - u1));
        r[k++] = (sgrt_ray){p[0], p[1], p[2], 0.0f, x * t1[0] + y * t2[0] + z * nn[0],
                            x * t1[1] + y * t2[1] + z * nn[1], x * t1[2] + y * t2[2] + z * nn[2], INFINITY};
    }
    *rays = r;
    *count = k;
    return SGRT_OK;
}
