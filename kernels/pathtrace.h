/* pathtrace.h — kernel sgrt_pathtrace: unidirectional path tracing with
 * next-event estimation (docs/pathtrace.md; docs/design.md §6 and §8).
 *
 * One work-item per pixel runs frame.spp samples (samples
 * frame.sample_offset .. + spp - 1) and adds their sum to the float
 * accumulation buffer: accum[pixel].xyz += sum of sample radiances,
 * accum[pixel].w += samples dropped because they were NaN or Inf.
 *
 * Materials are Lambertian from Kd, clamped to [0, SGRT_PT_MAX_ALBEDO],
 * and two-sided. Emission Ke is one-sided: a triangle emits from its front,
 * the side of cross(v1 - v0, v2 - v0) (counter-clockwise winding, as OBJ
 * has it), like the area lights of pbrt and Mitsuba; the Cornell box's light
 * then does not flood the slit between itself and the ceiling. (raycast.h
 * adds Ke seen from either side.) Bounces: a sample's path is
 * the camera ray's hit x1 and up to B = frame.max_bounces further vertices
 * x2 .. x(B+1), each reached by a cosine-weighted direction from the one
 * before (B extension rays). Every vertex x1 .. x(B+1) gets next-event
 * estimation: one shadow ray to each point light, and one to a point on an
 * emissive triangle chosen in proportion to area * luminance(Ke). Emission
 * found by a cosine-sampled ray and by next-event estimation are combined
 * with the power heuristic (Veach 1997) at every vertex; so that x(B+1) has
 * both strategies too, a scene with emitters traces one more cosine ray from
 * x(B+1) that only collects the emission it hits (the "tail" ray; without
 * it, next-event estimation alone at x(B+1) has a heavy tail in corners).
 * Emission seen by the camera ray counts in full. So B = 0 is direct
 * lighting, and light reflected at up to B + 1 surfaces reaches the camera.
 * Rays per sample: 1 camera, B extension, 1 tail (emitters only), and
 * (B + 1) x (point lights + 1 if emitters) shadow rays. No Russian
 * roulette: every path runs to x(B+1) unless it leaves the scene.
 *
 * The random numbers of a vertex are fixed by (pixel, sample, vertex) and
 * the seed (rng.h), so every accel gives the same image up to float ties. */
#ifndef SGRT_K_PATHTRACE_H
#define SGRT_K_PATHTRACE_H

#include "rng.h"
#include "shading.h"

#ifndef SGRT_PT_MAX_ALBEDO
#define SGRT_PT_MAX_ALBEDO 0.99f /**< Kd is clamped below 1: an enclosure never gains energy */
#endif

#if SGRT_HAS_EMITTERS && !SGRT_HAS_MATERIALS
#error "SGRT_FEATURE_EMITTERS needs SGRT_FEATURE_MATERIALS (Ke is read from the material buffer)"
#endif

/* Emitter block (host/render/pathtrace.c): the emissive triangle ids, the
 * normalised cumulative distribution of area * luminance(Ke) over them
 * (last entry 1), their count, and 1 / sum(area * luminance(Ke)). */
#if SGRT_HAS_EMITTERS
#define SGRT_EMITTER_KERNEL_PARAMS                                                                             \
    , __global const uint *emitters, __global const float *emitter_cdf, const uint num_emitters,              \
        const float emitter_inv_power
#else
#define SGRT_EMITTER_KERNEL_PARAMS
#endif

/** Rec. 709 luminance, the weight of an emitter's power. */
SGRT_DEVICE float sgrt_luminance(float3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

/** Orthonormal basis t, b around the unit normal n (Duff et al., "Building
 *  an Orthonormal Basis, Revisited", JCGT 6(1), 2017): no branch on a
 *  near-axis normal, no 0/0. */
SGRT_DEVICE void sgrt_onb(float3 n, float3 *t, float3 *b)
{
    float s = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (s + n.z);
    float c = n.x * n.y * a;
    *t = (float3)(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
    *b = (float3)(c, s + n.y * n.y * a, -n.y);
}

/** Cosine-weighted direction about n from u1, u2 in [0, 1); *cosine gets
 *  dot(n, result) > 0 (u1 < 1), the density is cosine / pi. */
SGRT_DEVICE float3 sgrt_sample_cosine(float3 n, float u1, float u2, float *cosine)
{
    float3 t, b;
    sgrt_onb(n, &t, &b);
    float r = sqrt(u1), phi = 2.0f * M_PI_F * u2;
    float z = sqrt(1.0f - u1);
    *cosine = z;
    return normalize(t * (r * cos(phi)) + b * (r * sin(phi)) + n * z);
}

/** 1 when dir arrives at the front of triangle prim (see above). */
SGRT_DEVICE int sgrt_front_facing(__global const sgrt_triangle *tris, uint prim, float3 dir)
{
    sgrt_triangle tri = tris[prim];
    return dot(cross(tri.v1.xyz - tri.v0.xyz, tri.v2.xyz - tri.v0.xyz), dir) < 0.0f;
}

/** Power heuristic weight of a strategy with density a against one with b. */
SGRT_DEVICE float sgrt_power_heuristic(float a, float b)
{
    float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

/** 1 when the segment from p to q (t in [0, 1)) is blocked. */
#define SGRT_PT_OCCLUDED(p, q, result)                                                                          \
    do {                                                                                                       \
        sgrt_kray shadow_;                                                                                     \
        sgrt_hit blocker_;                                                                                     \
        (result) = sgrt_kray_init(&shadow_, (p), 0.0f, (q) - (p), 1.0f, SGRT_SCENE_BOX)                                        \
                       ? sgrt_accel_any(&shadow_, tris, num_triangles SGRT_ACCEL_KERNEL_ARGS,                  \
                                        &blocker_ SGRT_CTR_ARG)                                                \
                       : 1;                                                                                    \
    } while (0)

__kernel void sgrt_pathtrace(const sgrt_camera cam, const sgrt_frame frame, __global const sgrt_triangle *tris,
                             uint num_triangles SGRT_SCENE_BOX_PARAMS SGRT_ACCEL_KERNEL_PARAMS SGRT_MATERIAL_KERNEL_PARAMS
                                 SGRT_LIGHT_KERNEL_PARAMS SGRT_EMITTER_KERNEL_PARAMS,
                             __global float4 *accum)
{
    uint x = get_global_id(0), y = get_global_id(1);
    if (x >= frame.width || y >= frame.height)
        return;
#if SGRT_HAS_STATS
    sgrt_counters c = {0, 0, 0, 0, 0, 0, 0, 0};
    sgrt_counters *ctr = &c;
#endif
    uint pixel = y * frame.width + x;
    float3 sum = (float3)(0.0f);
    float dropped = 0.0f;
    for (uint s = 0; s < frame.spp; ++s) {
        uint sample = frame.sample_offset + s;
        float u[4], v[4];
        sgrt_rng_uniform4(pixel, sample, 0u, 1u, frame.seed, v);
        float3 org = cam.eye.xyz;
        float3 dir = normalize(sgrt_camera_dir(&cam, (float)x + v[2], (float)y + v[3]));
        float3 radiance = (float3)(0.0f);
        float3 beta = (float3)(1.0f);
        float pdf_dir = 0.0f; /* solid-angle density of dir; 0 for the camera ray */
        for (uint depth = 0;; ++depth) {
            /* depth = frame.max_bounces + 1: the tail ray's hit, emission only. */
            int tail = depth > frame.max_bounces;
            sgrt_kray ray;
            sgrt_hit hit;
            if (!sgrt_kray_init(&ray, org, 0.0f, dir, INFINITY, SGRT_SCENE_BOX))
                break;
            sgrt_accel_closest(&ray, tris, num_triangles SGRT_ACCEL_KERNEL_ARGS, &hit SGRT_CTR_ARG);
            if (hit.prim == SGRT_NO_HIT)
                break;
#if SGRT_HAS_MATERIALS
            sgrt_material m = materials[tri_material[hit.prim]];
            float3 kd = clamp(m.kd.xyz, 0.0f, SGRT_PT_MAX_ALBEDO);
#else
            float3 kd = clamp(frame.kd0.xyz, 0.0f, SGRT_PT_MAX_ALBEDO);
#endif
            float3 n = sgrt_facing_normal(tris, hit.prim, dir);
#if SGRT_HAS_EMITTERS
            float3 ke = max(m.ke.xyz, 0.0f);
            if ((ke.x > 0.0f || ke.y > 0.0f || ke.z > 0.0f) && sgrt_front_facing(tris, hit.prim, dir)) {
                float w = 1.0f;
                if (depth > 0 && num_emitters > 0) {
                    /* Density with which next-event estimation from the
                     * previous vertex would have picked this point. dir is
                     * a unit vector, so t is the distance. */
                    float cos_l = -dot(n, dir);
                    float pdf_l = cos_l > 0.0f ? sgrt_luminance(ke) * emitter_inv_power * hit.t * hit.t / cos_l
                                               : 0.0f;
                    w = sgrt_power_heuristic(pdf_dir, pdf_l);
                }
                radiance += beta * ke * w;
            }
#endif
            if (tail)
                break;
            int last = depth >= frame.max_bounces;
            float3 p = sgrt_offset_ray(sgrt_hit_point(tris, &hit), n, tris, hit.prim);
            float3 f = kd * M_1_PI_F; /* Lambert BRDF */
            sgrt_rng_uniform4(pixel, sample, depth, 0u, frame.seed, u);
#if SGRT_HAS_POINT_LIGHTS
            for (uint l = 0; l < frame.num_lights; ++l) {
                float3 lp = lights[l].position.xyz;
                float3 to_light = lp - p;
                float dist2 = dot(to_light, to_light);
                float cosine = dot(n, to_light);
                if (!(cosine > 0.0f && dist2 > 0.0f))
                    continue;
                int blocked;
                SGRT_PT_OCCLUDED(p, lp, blocked);
                if (!blocked)
                    radiance += beta * f * lights[l].intensity.xyz * (cosine * rsqrt(dist2) / dist2);
            }
#endif
#if SGRT_HAS_EMITTERS
            if (num_emitters > 0) {
                /* Emitter i with probability cdf[i] - cdf[i - 1]: the first
                 * entry above u[2] (u[2] < 1 = the last entry). */
                uint lo = 0, hi = num_emitters - 1;
                while (lo < hi) {
                    uint mid = (lo + hi) >> 1;
                    if (u[2] < emitter_cdf[mid])
                        hi = mid;
                    else
                        lo = mid + 1;
                }
                float p_pick = emitter_cdf[lo] - (lo > 0 ? emitter_cdf[lo - 1] : 0.0f);
                uint e = emitters[lo];
                sgrt_triangle tri = tris[e];
                float3 e1 = tri.v1.xyz - tri.v0.xyz, e2 = tri.v2.xyz - tri.v0.xyz;
                float3 cr = cross(e1, e2);
                float len = length(cr); /* twice the area */
                sgrt_material em = materials[tri_material[e]];
                float3 le = max(em.ke.xyz, 0.0f);
                float lv[4];
                sgrt_rng_uniform4(pixel, sample, depth, 1u, frame.seed, lv);
                float su = sqrt(lv[0]);
                float3 q = tri.v0.xyz + (su * (1.0f - lv[1])) * e1 + (su * lv[1]) * e2;
                float3 d = q - p;
                float dist2 = dot(d, d);
                if (len > 0.0f && p_pick > 0.0f && dist2 > 0.0f) {
                    float dist = sqrt(dist2);
                    float3 wi = d / dist;
                    float3 nl = cr / len;
                    float cos_s = dot(n, wi);
                    float cos_l = -dot(nl, wi); /* one-sided: the front faces p */
                    if (cos_s > 0.0f && cos_l > 0.0f) {
                        /* Actual density (pick probability / area, per
                         * solid angle) divides; the MIS weight uses the
                         * same formula as on an emitter hit above. */
                        float pdf_l = p_pick * 2.0f / len * dist2 / cos_l;
                        float pdf_mis = sgrt_luminance(le) * emitter_inv_power * dist2 / cos_l;
                        float w = sgrt_power_heuristic(pdf_mis, cos_s * M_1_PI_F);
                        /* End the shadow ray just off the emitter, on p's side. */
                        float3 q_off = sgrt_offset_ray(q, nl, tris, e);
                        int blocked;
                        SGRT_PT_OCCLUDED(p, q_off, blocked);
                        if (!blocked)
                            radiance += beta * f * le * (cos_s * w / pdf_l);
                    }
                }
            }
#endif
#if SGRT_HAS_EMITTERS
            if (last && num_emitters == 0)
                break;
#else
            if (last)
                break;
#endif
            float cosine;
            dir = sgrt_sample_cosine(n, u[0], u[1], &cosine);
            pdf_dir = cosine * M_1_PI_F;
            beta *= kd; /* f * cos / pdf for the cosine density */
            org = p;
        }
        if (isfinite(radiance.x) && isfinite(radiance.y) && isfinite(radiance.z))
            sum += radiance;
        else
            dropped += 1.0f;
    }
    accum[pixel] += (float4)(sum, dropped);
}

#endif
