/* shading.h — camera rays, surface data and ray offsets shared by the
 * raycast and path-tracing kernels. */
#ifndef SGRT_K_SHADING_H
#define SGRT_K_SHADING_H

#if SGRT_HAS_MATERIALS
#define SGRT_MATERIAL_KERNEL_PARAMS \
    , __global const sgrt_material *materials, __global const uint *tri_material
#define SGRT_MATERIAL_KERNEL_ARGS , materials, tri_material
#else
#define SGRT_MATERIAL_KERNEL_PARAMS
#define SGRT_MATERIAL_KERNEL_ARGS
#endif
#if SGRT_HAS_POINT_LIGHTS
#define SGRT_LIGHT_KERNEL_PARAMS , __global const sgrt_point_light *lights
#else
#define SGRT_LIGHT_KERNEL_PARAMS
#endif

/** Direction of the primary ray through image position (px, py), row 0 on
 *  top: the formula the host's ray sets share (sgrt/layout.h,
 *  sgrt_camera_ray_dir). */
SGRT_DEVICE float3 sgrt_camera_dir(const sgrt_camera *cam, float px, float py)
{
    float d[3];
    sgrt_camera_ray_dir(cam, px, py, d);
    return (float3)(d[0], d[1], d[2]);
}

/** Hit point from the barycentrics: exact on the triangle's plane up to
 *  the rounding of its own coordinates, unlike o + t d, whose error scales
 *  with the ray origin; the ray offset below relies on that. */
SGRT_DEVICE float3 sgrt_hit_point(__global const sgrt_triangle *tris, const sgrt_hit *hit)
{
    sgrt_triangle tri = tris[hit->prim];
    return (1.0f - hit->u - hit->v) * tri.v0.xyz + hit->u * tri.v1.xyz + hit->v * tri.v2.xyz;
}

/** Geometric unit normal of a triangle, facing against the ray direction. */
SGRT_DEVICE float3 sgrt_facing_normal(__global const sgrt_triangle *tris, uint prim, float3 dir)
{
    sgrt_triangle tri = tris[prim];
    float3 n = cross(tri.v1.xyz - tri.v0.xyz, tri.v2.xyz - tri.v0.xyz);
    float len = length(n);
    n = len > 0.0f ? n / len : (float3)(0.0f, 0.0f, 1.0f);
    return dot(n, dir) > 0.0f ? -n : n;
}

/** Offset a surface point along its normal so that a new ray does not hit
 *  the surface it starts on. The watertight test's t carries an absolute
 *  error of a few ulp of the largest coordinate it works with: those of the
 *  origin and of the vertices relative to it. So the offset is 2^-16 (about
 *  128 ulp) of max(|p|, |v_k - p|) in the max-norm, over the hit triangle's
 *  vertices v_k, rather than per component as in Waechter and Binder (Ray
 *  Tracing Gems, 2019, ch. 6): theirs fails for a wall through x = 0 in a
 *  scene whose other coordinates are in the hundreds (the Cornell box) and
 *  for rays leaving a huge floor next to a small object (teapot in a
 *  stadium). Scale-free, so it holds at 1e-7 and 1e7. host/render/rays.c
 *  mirrors it for the benchmark ray sets. */
SGRT_DEVICE float sgrt_maxabs3(float3 v)
{
    float a = fabs(v.x) > fabs(v.y) ? fabs(v.x) : fabs(v.y);
    return a > fabs(v.z) ? a : fabs(v.z);
}

SGRT_DEVICE float3 sgrt_offset_ray(float3 p, float3 n, __global const sgrt_triangle *tris, uint prim)
{
    sgrt_triangle tri = tris[prim];
    float s = sgrt_maxabs3(p);
    float s0 = sgrt_maxabs3(tri.v0.xyz - p), s1 = sgrt_maxabs3(tri.v1.xyz - p), s2 = sgrt_maxabs3(tri.v2.xyz - p);
    s = s > s0 ? s : s0;
    s = s > s1 ? s : s1;
    s = s > s2 ? s : s2;
    return p + n * (s * 0x1p-16f + 0x1p-100f);
}

#endif
