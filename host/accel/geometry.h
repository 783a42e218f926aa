/* geometry.h — the host geometry every builder shares (host/accel/):
 * one box type and its surface area, float bounds rounded outward from
 * double, one validated pass from the scene's triangles to their boxes,
 * one clipper of a triangle to a box, and the SAH cost of a two-way split.
 *
 * Precision is part of each tree: a builder's SAH decisions depend on the
 * exact arithmetic of its areas and costs, so where two builders evaluate
 * the same formula in different precisions (the BVH's binned SAH in float,
 * everything else in double) the helper comes in both, each keeping the
 * evaluation order its callers had, and a builder's trees stay bit for bit
 * what they were.
 *
 * Outward rounding: a box computed in double and stored in float is
 * rounded outward (geom_round_down / geom_round_up), so it still holds
 * every point it must and no ray misses it (kd perfect splits, the SG's
 * clipped references, the LSG's loose bounds, the BVH's spatial splits). */
#ifndef SGRT_HOST_GEOMETRY_H
#define SGRT_HOST_GEOMETRY_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "accel/accel.h"

/** Axis-aligned box in float, like the kernels' boxes. Empty: lo = +inf,
 *  hi = -inf (geom_box_empty); a box of one point has lo == hi. */
typedef struct geom_box {
    float lo[3], hi[3];
} geom_box;

/** The largest float at or below x. */
static inline float geom_round_down(double x)
{
    float f = (float)x;
    return (double)f > x ? nextafterf(f, -INFINITY) : f;
}

/** The smallest float at or above x. */
static inline float geom_round_up(double x)
{
    float f = (float)x;
    return (double)f < x ? nextafterf(f, INFINITY) : f;
}

/** Make b empty, the start of a union (geom_box_grow). */
static inline void geom_box_empty(geom_box *b)
{
    for (int k = 0; k < 3; ++k) {
        b->lo[k] = INFINITY;
        b->hi[k] = -INFINITY;
    }
}

/** Grow b by x (b = the union; an empty x leaves b as it is). Among equal
 *  bounds (0 and -0) b keeps the one it had. */
static inline void geom_box_grow(geom_box *b, const geom_box *x)
{
    for (int k = 0; k < 3; ++k) {
        b->lo[k] = x->lo[k] < b->lo[k] ? x->lo[k] : b->lo[k];
        b->hi[k] = x->hi[k] > b->hi[k] ? x->hi[k] : b->hi[k];
    }
}

/** 1 when b holds no point (lo > hi on some axis). */
static inline int geom_box_is_empty(const geom_box *b)
{
    return !(b->lo[0] <= b->hi[0] && b->lo[1] <= b->hi[1] && b->lo[2] <= b->hi[2]);
}

/** Surface area in double, the extent of an axis taken as 0 where it is
 *  not positive (an empty box has area 0, one empty on a single axis the
 *  area of the flat box it would be). The figures of every structure and
 *  the SAH of the SG, LSG and kD-tree. */
static inline double geom_box_area(const geom_box *b)
{
    double d[3];
    for (int k = 0; k < 3; ++k) {
        d[k] = (double)b->hi[k] - (double)b->lo[k];
        if (!(d[k] > 0.0))
            d[k] = 0.0;
    }
    return 2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
}

/** geom_box_area in float arithmetic: the BVH's binned SAH and spatial
 *  splits decide in float (bvh_sah.c), in this evaluation order. */
static inline float geom_box_area_f(const geom_box *b)
{
    float d[3];
    for (int k = 0; k < 3; ++k) {
        d[k] = b->hi[k] - b->lo[k];
        if (!(d[k] > 0.0f))
            d[k] = 0.0f;
    }
    return 2.0f * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
}

/** Clamp b into `to` axis by axis (to non-empty): a side outside `to`
 *  lands on the nearest face, so a box outside on an axis becomes flat on
 *  that face. */
void geom_box_clamp(geom_box *b, const geom_box *to);

/** SAH cost of splitting a node in two (MacDonald and Booth 1990),
 *  T + (I / A) (A_lo n_lo + A_hi n_hi), in double: `i_per_area` is I over
 *  the node's area, times whatever constant factor the caller leaves out
 *  of a_lo and a_hi (the kD-tree passes half areas and 2 I / A). */
static inline double geom_sah_cost(double t, double i_per_area, double a_lo, double n_lo, double a_hi,
                                   double n_hi)
{
    return t + i_per_area * (a_lo * n_lo + a_hi * n_hi);
}

/** The same cost in float, T + I (A_lo n_lo + A_hi n_hi) / A, divided last:
 *  the BVH's order (bvh_sah.c). */
static inline float geom_sah_cost_f(float t, float i, float a_lo, float n_lo, float a_hi, float n_hi, float area)
{
    return t + i * (a_lo * n_lo + a_hi * n_hi) / area;
}

/** Box of triangle i of the scene, its vertex indices and coordinates
 *  checked: an index out of range or a non-finite coordinate is refused
 *  with SGRT_ERR_INVALID_ARGUMENT, the message naming `name` (the
 *  structure), the triangle, the vertex and the value. */
sgrt_status geom_triangle_box(const sgrt_scene *scene, uint32_t i, const char *name, geom_box *out);

/** geom_triangle_box for every triangle, in parallel over `threads`
 *  OpenMP threads: the box of triangle i goes to the geom_box at
 *  (char *)first + i * stride (an array of boxes, or the box member of an
 *  array of references). With `bounds` (may be NULL) also their union,
 *  grown in triangle order (empty for no triangles). The refusal names the
 *  first bad triangle in triangle order, whatever the thread count. */
sgrt_status geom_triangle_boxes(const sgrt_scene *scene, const char *name, int threads, geom_box *first,
                                size_t stride, geom_box *bounds);

/** Which planes geom_clip_triangle clips by. */
typedef enum geom_clip_planes {
    GEOM_CLIP_CROSSED = 0, /**< only the planes the triangle's own bounds cross (the SG) */
    GEOM_CLIP_ALL = 1      /**< all six, whether crossed or not (the kD-tree) */
} geom_clip_planes;

/** The bounds of triangle `prim` clipped to the box between the planes
 *  x_k = plo[k] and x_k = phi[k] (Sutherland and Hodgman 1974, one plane
 *  at a time in the order x lo, x hi, y lo, ..., in double, every new
 *  vertex exactly on its plane), rounded outward to float and clamped into
 *  `clamp` (geom_box_clamp) into *out. Returns 1, or 0 when nothing of the
 *  triangle is left (it only touches the box within rounding); *out then
 *  holds the triangle's own bounds clamped into `clamp`, for a caller that
 *  keeps the triangle anyway. The vertex indices must be valid. */
int geom_clip_triangle(const sgrt_scene *scene, uint32_t prim, const double plo[3], const double phi[3],
                       geom_clip_planes which, const geom_box *clamp, geom_box *out);

#endif
