/* oracle.c — host brute force in double precision (the tests' oracle).
 * The same watertight algorithm as kernels/intersect.h (Woop, Benthin and
 * Wald 2013) evaluated in double, with the shear multiplied through by
 * d[kz] instead of divided: for a hit well inside a triangle both agree to
 * float rounding; at shared edges both accept ties, so neither misses; a
 * ray exactly through a vertex hits it in both. */
#include "reference/oracle.h"

#include <math.h>

static double comp(const double v[3], int k) { return v[k]; }

int sgrt_oracle_triangle(const sgrt_ray *ray, const float v0[3], const float v1[3], const float v2[3], double *t,
                         double *u, double *v)
{
    double d[3] = {ray->dx, ray->dy, ray->dz}, o[3] = {ray->ox, ray->oy, ray->oz};
    double ad[3] = {fabs(d[0]), fabs(d[1]), fabs(d[2])};
    int kz = (ad[0] >= ad[1] && ad[0] >= ad[2]) ? 0 : (ad[1] >= ad[2] ? 1 : 2);
    int kx = kz == 2 ? 0 : kz + 1, ky = kx == 2 ? 0 : kx + 1;
    if (d[kz] == 0.0)
        return 0;
    if (d[kz] < 0.0) {
        int tmp = kx;
        kx = ky;
        ky = tmp;
    }
    /* The shear without its rounded ratio: coordinates times d[kz]
     * (X = A[kx] d[kz] - d[kx] A[kz]), so that a ray exactly through a
     * vertex or along an edge gives exact zeros (the kernels' exact
     * re-evaluation does the same, kernels/intersect.h); the edge functions
     * are d[kz]^2 times the paper's, the same signs. */
    double a[3], b[3], c[3];
    for (int i = 0; i < 3; ++i) {
        a[i] = (double)v0[i] - o[i];
        b[i] = (double)v1[i] - o[i];
        c[i] = (double)v2[i] - o[i];
    }
    double ax = comp(a, kx) * d[kz] - d[kx] * a[kz], ay = comp(a, ky) * d[kz] - d[ky] * a[kz];
    double bx = comp(b, kx) * d[kz] - d[kx] * b[kz], by = comp(b, ky) * d[kz] - d[ky] * b[kz];
    double cx = comp(c, kx) * d[kz] - d[kx] * c[kz], cy = comp(c, ky) * d[kz] - d[ky] * c[kz];
    double eu = cx * by - cy * bx, ev = ax * cy - ay * cx, ew = bx * ay - by * ax;
    if ((eu < 0.0 || ev < 0.0 || ew < 0.0) && (eu > 0.0 || ev > 0.0 || ew > 0.0))
        return 0;
    double det = eu + ev + ew;
    if (det == 0.0)
        return 0;
    double th = (eu * a[kz] + ev * b[kz] + ew * c[kz]) / det / d[kz];
    if (!(th >= (double)ray->tmin && th < (double)ray->tmax))
        return 0;
    *t = th;
    *u = ev / det;
    *v = ew / det;
    return 1;
}

static void tri(const sgrt_scene *s, uint32_t i, const float **a, const float **b, const float **c)
{
    *a = &s->vertices[3 * s->indices[3 * i + 0]];
    *b = &s->vertices[3 * s->indices[3 * i + 1]];
    *c = &s->vertices[3 * s->indices[3 * i + 2]];
}

static double maxabs3(double x, double y, double z)
{
    return fmax(fabs(x), fmax(fabs(y), fabs(z)));
}

double sgrt_oracle_t_tolerance(const sgrt_scene *scene, const sgrt_ray *ray, const sgrt_hit *ref)
{
    double dl = sqrt((double)ray->dx * ray->dx + (double)ray->dy * ray->dy + (double)ray->dz * ray->dz);
    double om = maxabs3(ray->ox, ray->oy, ray->oz), vm = 0.0;
    if (ref->prim < scene->num_triangles)
        for (int k = 0; k < 3; ++k) {
            const float *v = &scene->vertices[3 * scene->indices[3 * ref->prim + k]];
            vm = fmax(vm, maxabs3((double)v[0] - ray->ox, (double)v[1] - ray->oy, (double)v[2] - ray->oz));
        }
    double t = fabs((double)ref->t);
    return 1e-5 * fmax(t, (om + t * dl + vm) / dl);
}

void sgrt_oracle_closest(const sgrt_scene *scene, const sgrt_ray *ray, sgrt_hit *hit)
{
    double best = INFINITY, bu = 0.0, bv = 0.0;
    uint32_t prim = SGRT_NO_HIT;
    for (uint32_t i = 0; i < scene->num_triangles; ++i) {
        const float *a, *b, *c;
        double t, u, v;
        tri(scene, i, &a, &b, &c);
        if (sgrt_oracle_triangle(ray, a, b, c, &t, &u, &v) && t < best) {
            best = t;
            bu = u;
            bv = v;
            prim = i;
        }
    }
    hit->t = prim == SGRT_NO_HIT ? INFINITY : (float)best;
    hit->prim = prim;
    hit->u = (float)bu;
    hit->v = (float)bv;
}

int sgrt_oracle_any(const sgrt_scene *scene, const sgrt_ray *ray, sgrt_hit *hit)
{
    for (uint32_t i = 0; i < scene->num_triangles; ++i) {
        const float *a, *b, *c;
        double t, u, v;
        tri(scene, i, &a, &b, &c);
        if (sgrt_oracle_triangle(ray, a, b, c, &t, &u, &v)) {
            hit->t = (float)t;
            hit->prim = i;
            hit->u = (float)u;
            hit->v = (float)v;
            return 1;
        }
    }
    sgrt_hit_miss(hit);
    return 0;
}
