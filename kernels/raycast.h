/* raycast.h — kernel sgrt_raycast: Whitted-style raycasting (docs/design.md §6).
 * One primary ray per pixel (closest hit), one any-hit shadow ray per point
 * light, Lambert shading from Kd, emission Ke, an ambient term, and mirror
 * reflection (MTL illum 3) to SGRT_MIRROR_DEPTH bounces when the scene has a
 * mirror material. */
#ifndef SGRT_K_RAYCAST_H
#define SGRT_K_RAYCAST_H

#include "shading.h"

#ifndef SGRT_MIRROR_DEPTH
#define SGRT_MIRROR_DEPTH 4
#endif

__kernel void sgrt_raycast(__global float4 *image, const sgrt_camera cam, const sgrt_frame frame,
                           __global const sgrt_triangle *tris,
                           uint num_triangles SGRT_SCENE_BOX_PARAMS SGRT_ACCEL_KERNEL_PARAMS SGRT_MATERIAL_KERNEL_PARAMS
                               SGRT_LIGHT_KERNEL_PARAMS)
{
    uint x = get_global_id(0), y = get_global_id(1);
    if (x >= frame.width || y >= frame.height)
        return;
    SGRT_KERNEL_COUNTERS;
    float3 org = cam.eye.xyz;
    float3 dir = sgrt_camera_dir(&cam, (float)x + 0.5f, (float)y + 0.5f);
    float3 color = (float3)(0.0f);
    float3 weight = (float3)(1.0f);
    for (int depth = 0; depth <= SGRT_MIRROR_DEPTH; ++depth) {
        sgrt_hit hit;
        if (!sgrt_closest_hit(org, dir, tris, num_triangles SGRT_SCENE_BOX_ARGS SGRT_ACCEL_KERNEL_ARGS,
                              &hit SGRT_CTR_ARG))
            break;
#if SGRT_HAS_MATERIALS
        sgrt_material m = materials[tri_material[hit.prim]];
        float3 kd = clamp(m.kd.xyz, 0.0f, 1.0f);
        color += weight * m.ke.xyz;
#else
        float3 kd = clamp(frame.kd0.xyz, 0.0f, 1.0f);
#endif
        float3 p = sgrt_hit_point(tris, &hit);
        float3 n = sgrt_facing_normal(tris, hit.prim, dir);
        float3 p_off = sgrt_offset_ray(p, n, tris, hit.prim);
        float3 direct = frame.ambient.xyz;
#if SGRT_HAS_POINT_LIGHTS
        for (uint l = 0; l < frame.num_lights; ++l) {
            float3 to_light = lights[l].position.xyz - p_off;
            float dist2 = dot(to_light, to_light);
            float cosine = dot(n, to_light);
            if (cosine <= 0.0f || dist2 <= 0.0f)
                continue;
            sgrt_kray shadow;
            sgrt_hit blocker;
            /* t in units of to_light: the light sits at t = 1. */
            if (sgrt_kray_init(&shadow, p_off, 0.0f, to_light, 1.0f, SGRT_SCENE_BOX) &&
                sgrt_accel_any(&shadow, tris, num_triangles SGRT_ACCEL_KERNEL_ARGS,
                               &blocker SGRT_CTR_ARG))
                continue;
            direct += lights[l].intensity.xyz * (cosine * rsqrt(dist2) / dist2);
        }
#endif
        color += weight * kd * direct * M_1_PI_F;
#if SGRT_HAS_MIRROR
        if ((m.flags.x & SGRT_MATERIAL_MIRROR) != 0u) {
            weight *= clamp(m.ks.xyz, 0.0f, 1.0f);
            dir = dir - 2.0f * dot(dir, n) * n;
            org = p_off;
            continue;
        }
#endif
        break;
    }
    image[y * frame.width + x] = (float4)(color, 1.0f);
}

#endif
