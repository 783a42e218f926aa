/* geometry.c — box areas, the triangle-box pass and the triangle clipper of
 * the host geometry layer (geometry.h). */
#include <math.h>
#include <omp.h>
#include <string.h>

#include "accel/geometry.h"
#include "util/error.h"

void geom_box_clamp(geom_box *b, const geom_box *to)
{
    for (int k = 0; k < 3; ++k) {
        float lo = b->lo[k], hi = b->hi[k];
        lo = lo < to->lo[k] ? to->lo[k] : (lo > to->hi[k] ? to->hi[k] : lo);
        hi = hi > to->hi[k] ? to->hi[k] : (hi < to->lo[k] ? to->lo[k] : hi);
        if (lo > hi) /* b was inverted on this axis: keep it flat */
            lo = hi;
        b->lo[k] = lo;
        b->hi[k] = hi;
    }
}

/** What is wrong with a triangle, for the message. */
typedef struct tri_fault {
    int kind;       /**< 0 none, 1 vertex index out of range, 2 non-finite coordinate */
    uint32_t vertex; /**< the vertex index */
    float value;    /**< kind 2: the coordinate */
} tri_fault;

/* Box of triangle i, or its first fault in vertex then coordinate order
 * (then *out is unspecified). Shared by the checked and the parallel pass
 * so that both see the same first fault. */
static tri_fault box_of(const sgrt_scene *scene, uint32_t i, geom_box *out)
{
    for (int v = 0; v < 3; ++v) {
        uint32_t vi = scene->indices[3 * (size_t)i + (size_t)v];
        if (vi >= scene->num_vertices)
            return (tri_fault){1, vi, 0.0f};
        const float *p = &scene->vertices[3 * (size_t)vi];
        for (int k = 0; k < 3; ++k) {
            if (!isfinite(p[k]))
                return (tri_fault){2, vi, p[k]};
            if (v == 0 || p[k] < out->lo[k])
                out->lo[k] = p[k];
            if (v == 0 || p[k] > out->hi[k])
                out->hi[k] = p[k];
        }
    }
    return (tri_fault){0, 0, 0.0f};
}

sgrt_status geom_triangle_box(const sgrt_scene *scene, uint32_t i, const char *name, geom_box *out)
{
    tri_fault f = box_of(scene, i, out);
    if (f.kind == 1)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: triangle %u uses vertex %u of %u (out of range)", name, i,
                         f.vertex, scene->num_vertices);
    if (f.kind == 2)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: triangle %u has a non-finite coordinate (vertex %u: %g)",
                         name, i, f.vertex, (double)f.value);
    return SGRT_OK;
}

sgrt_status geom_triangle_boxes(const sgrt_scene *scene, const char *name, int threads, geom_box *first,
                                size_t stride, geom_box *bounds)
{
    int64_t n = (int64_t)scene->num_triangles;
    int bad = 0;
    /* The message is thread-local (sgrt_fail): the workers only flag a
     * fault, the calling thread then finds the first and reports it. */
#pragma omp parallel for num_threads(threads > 0 ? threads : 1) schedule(static) reduction(| : bad)
    for (int64_t t = 0; t < n; ++t)
        bad |= box_of(scene, (uint32_t)t, (geom_box *)((char *)first + (size_t)t * stride)).kind != 0;
    for (int64_t t = 0; bad && t < n; ++t) {
        sgrt_status st = geom_triangle_box(scene, (uint32_t)t, name, (geom_box *)((char *)first + (size_t)t * stride));
        if (st != SGRT_OK)
            return st;
    }
    if (bounds) {
        geom_box_empty(bounds);
        for (int64_t t = 0; t < n; ++t)
            geom_box_grow(bounds, (const geom_box *)((const char *)first + (size_t)t * stride));
    }
    return SGRT_OK;
}

/* Sutherland-Hodgman against one plane: clip polygon in[0..n) to
 * x[axis] >= v (side 0) or x[axis] <= v (side 1) into out; returns the new
 * vertex count. A vertex made on the plane gets x[axis] = v exactly. */
static int clip_plane(double (*in)[3], int n, double (*out)[3], int axis, double v, int side)
{
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const double *a = in[i], *b = in[(i + 1) % n];
        double da = side ? v - a[axis] : a[axis] - v, db = side ? v - b[axis] : b[axis] - v;
        if (da >= 0.0) {
            memcpy(out[m], a, sizeof out[m]);
            ++m;
        }
        if ((da >= 0.0) != (db >= 0.0)) {
            double t = da / (da - db); /* da != db here: signs differ */
            for (int k = 0; k < 3; ++k)
                out[m][k] = a[k] + t * (b[k] - a[k]);
            out[m][axis] = v;
            ++m;
        }
    }
    return m;
}

int geom_clip_triangle(const sgrt_scene *scene, uint32_t prim, const double plo[3], const double phi[3],
                       geom_clip_planes which, const geom_box *clamp, geom_box *out)
{
    /* 3 vertices + one per plane: 9; room for 12. */
    double poly[2][12][3];
    int n = 3, cur = 0;
    geom_box tri;
    for (int v = 0; v < 3; ++v) {
        const float *p = &scene->vertices[3 * (size_t)scene->indices[3 * (size_t)prim + (size_t)v]];
        for (int k = 0; k < 3; ++k) {
            poly[0][v][k] = p[k];
            if (v == 0 || p[k] < tri.lo[k])
                tri.lo[k] = p[k];
            if (v == 0 || p[k] > tri.hi[k])
                tri.hi[k] = p[k];
        }
    }
    int inside = 1;
    for (int k = 0; k < 3; ++k)
        if ((double)tri.lo[k] < plo[k] || (double)tri.hi[k] > phi[k])
            inside = 0;
    if (inside) {
        /* The common case at the leaves. No plane cuts the triangle, so
         * clipping by any of them keeps its vertices as they are. */
        *out = tri;
        geom_box_clamp(out, clamp);
        return 1;
    }
    for (int k = 0; k < 3 && n > 0; ++k) {
        if (which == GEOM_CLIP_ALL || (double)tri.lo[k] < plo[k]) {
            n = clip_plane(poly[cur], n, poly[cur ^ 1], k, plo[k], 0);
            cur ^= 1;
        }
        if (n > 0 && (which == GEOM_CLIP_ALL || (double)tri.hi[k] > phi[k])) {
            n = clip_plane(poly[cur], n, poly[cur ^ 1], k, phi[k], 1);
            cur ^= 1;
        }
    }
    if (n == 0) {
        *out = tri;
        geom_box_clamp(out, clamp);
        return 0;
    }
    for (int k = 0; k < 3; ++k) {
        double lo = poly[cur][0][k], hi = lo;
        for (int i = 1; i < n; ++i) {
            lo = poly[cur][i][k] < lo ? poly[cur][i][k] : lo;
            hi = poly[cur][i][k] > hi ? poly[cur][i][k] : hi;
        }
        out->lo[k] = geom_round_down(lo);
        out->hi[k] = geom_round_up(hi);
    }
    geom_box_clamp(out, clamp);
    return 1;
}
