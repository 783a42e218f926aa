/*
 * sgrt/layout.h — every buffer layout shared by host C11 and OpenCL C.
 *
 * This is the only place these structs are declared. The host includes it as
 * plain C (static assertions in host/util/layout_check.c); kernels include it
 * through the runtime's include resolver, and tests/kernel/test_layout.c asks
 * the device for its view of every size and offset.
 *
 * Rules (DESIGN.md §4, STYLE.md): only 4-byte scalars and 16-byte vectors,
 * no float3, bool, size_t, pointers or bit-fields; padding is a named member.
 */
#ifndef SGRT_LAYOUT_H
#define SGRT_LAYOUT_H

/* ---- compat block ------------------------------------------------------ */
#ifdef __OPENCL_C_VERSION__
typedef uint sgrt_u32;
typedef int sgrt_i32;
typedef float sgrt_f32;
typedef float4 sgrt_float4;
typedef uint4 sgrt_uint4;
#define SGRT_ALIGN16
#else
#include <stdint.h>
typedef uint32_t sgrt_u32;
typedef int32_t sgrt_i32;
typedef float sgrt_f32;
/** Host mirror of OpenCL float4: 16 bytes, 16-byte aligned. */
typedef struct sgrt_float4 { _Alignas(16) float x; float y, z, w; } sgrt_float4;
/** Host mirror of OpenCL uint4. */
typedef struct sgrt_uint4 { _Alignas(16) uint32_t x; uint32_t y, z, w; } sgrt_uint4;
#endif

/* ---- accel identifiers (SGRT_ACCEL build option) ----------------------- */
#define SGRT_ACCEL_BRUTE 0u  /**< every ray against every triangle (oracle) */
#define SGRT_ACCEL_SG 1u     /**< Splitted Grid, uniform build */
#define SGRT_ACCEL_SG_SAH 2u /**< Splitted Grid, SAH build */
#define SGRT_ACCEL_LSG 3u    /**< Loose Splitted Grid, uniform build */
#define SGRT_ACCEL_LSG_SAH 4u /**< Loose Splitted Grid, SAH build */
#define SGRT_ACCEL_BVH 5u    /**< binned SAH BVH (baseline) */
#define SGRT_ACCEL_KD 6u     /**< SAH kD-tree (baseline) */
#define SGRT_ACCEL_COUNT 7u

/* ---- feature bits (SGRT_FEATURES build option) --------------------------
 * The host derives one mask from scene, accel and mode (host/cl/features.c);
 * kernels/features.h maps it to guards. Plain integer expressions so that
 * they work in #if on both sides. */
#define SGRT_FEATURE_ANY_HIT (1u << 0)      /**< trace kernel answers occlusion only */
#define SGRT_FEATURE_MATERIALS (1u << 1)    /**< per-triangle material index buffer present */
#define SGRT_FEATURE_POINT_LIGHTS (1u << 2) /**< point light buffer present */
#define SGRT_FEATURE_EMITTERS (1u << 3)     /**< emissive triangles present */
#define SGRT_FEATURE_STATS (1u << 4)        /**< traversal counters compiled in */
#define SGRT_FEATURE_MIRROR (1u << 5)       /**< some material is a mirror (Whitted) */
#define SGRT_FEATURE_INNER_PRIMS (1u << 6)  /**< LSG keeps primitives in inner nodes */

/* ---- rays and hits: records of the .rays and .hits files (DESIGN.md §5) - */
/** One ray: origin, tmin, direction, tmax; 32 bytes, the .rays record. */
typedef struct sgrt_ray {
    sgrt_f32 ox, oy, oz, tmin;
    sgrt_f32 dx, dy, dz, tmax;
} sgrt_ray;

/** Miss marker for sgrt_hit.prim. */
#define SGRT_NO_HIT 0xFFFFFFFFu

/** One hit: distance, triangle id, barycentrics of vertex 1 and 2; 16 bytes. */
typedef struct sgrt_hit {
    sgrt_f32 t;     /**< ray parameter of the hit, +inf for a miss */
    sgrt_u32 prim;  /**< triangle id (fan order of the input), SGRT_NO_HIT on a miss */
    sgrt_f32 u, v;  /**< barycentric weights of vertices 1 and 2 */
} sgrt_hit;

/* ---- scene data --------------------------------------------------------- */
/** One triangle as the kernels read it: three vertices, w unused (0). 48 bytes. */
typedef struct sgrt_triangle {
    sgrt_float4 v0, v1, v2;
} sgrt_triangle;

/** Material flags (sgrt_material.flags). */
#define SGRT_MATERIAL_MIRROR 1u /**< illum 3 or a specular Ks: perfect mirror in raycast */

/** A material from MTL: Kd albedo, Ke emission, Ks specular, flags. 64 bytes. */
typedef struct sgrt_material {
    sgrt_float4 kd;  /**< diffuse albedo (rgb), w = 0 */
    sgrt_float4 ke;  /**< emitted radiance (rgb), w = 0 */
    sgrt_float4 ks;  /**< specular reflectance (rgb), w = 0 */
    sgrt_uint4 flags; /**< x = SGRT_MATERIAL_* bits, y..w = 0 (padding) */
} sgrt_material;

/** A point light: position and intensity (rgb, W/sr). 32 bytes. */
typedef struct sgrt_point_light {
    sgrt_float4 position;  /**< xyz, w = 0 */
    sgrt_float4 intensity; /**< rgb, w = 0 */
} sgrt_point_light;

/** Pinhole camera as the kernels read it. The primary ray through pixel
 *  (x, y), y counted from the top row, has direction
 *  forward + sx * right + sy * up with sx = 2 (x + 0.5) / width - 1 and
 *  sy = 1 - 2 (y + 0.5) / height; right and up are pre-scaled by
 *  tan(fov / 2) (and the aspect ratio for right). 80 bytes. */
typedef struct sgrt_camera {
    sgrt_float4 eye;     /**< xyz = position, w = 0 */
    sgrt_float4 forward; /**< unit view direction */
    sgrt_float4 right;   /**< scaled right vector: tan(fov/2) * aspect */
    sgrt_float4 up;      /**< scaled up vector: tan(fov/2) */
    sgrt_uint4 size;     /**< x = width, y = height, z = w = 0 */
} sgrt_camera;

/** Per-launch render parameters shared by raycast and path tracing. 64 bytes. */
typedef struct sgrt_frame {
    sgrt_u32 width, height;  /**< image size in pixels */
    sgrt_u32 num_lights;     /**< point lights in the light buffer */
    sgrt_u32 num_triangles;  /**< triangles in the triangle buffer */
    sgrt_u32 seed;           /**< random seed (path tracing) */
    sgrt_u32 sample_offset;  /**< index of the first sample of this pass */
    sgrt_u32 spp;            /**< samples per pixel in this pass */
    sgrt_u32 max_bounces;    /**< path depth limit */
    sgrt_float4 ambient;     /**< ambient light in raycast mode (rgb), times Kd */
    sgrt_float4 kd0;         /**< Kd of the only material when there is no material buffer */
} sgrt_frame;

/** Traversal counters per ray (DESIGN.md §6), kernels with SGRT_FEATURE_STATS. */
typedef struct sgrt_counters {
    sgrt_u32 pit;        /**< primitive intersection tests */
    sgrt_u32 tin;        /**< traversed inner nodes */
    sgrt_u32 tln;        /**< traversed leaf nodes */
    sgrt_u32 push;       /**< stack pushes */
    sgrt_u32 pop;        /**< stack pops */
    sgrt_u32 stack_bytes;/**< bytes moved to and from the stack */
    sgrt_u32 node_bytes; /**< bytes of node data read */
    sgrt_u32 pad0;       /**< padding to 32 bytes */
} sgrt_counters;

/** Sizes and offsets that host and device must agree on, as an X-macro
 *  list: S(type) for a size, O(type, member) for an offset. The host checks
 *  them statically (host/util/layout_check.c), the device reports them
 *  through kernels/layout_probe.h (tests/kernel/test_layout.c). Structures
 *  added below extend the list. */
#define SGRT_LAYOUT_PROBE_LIST(S, O)                                                        \
    S(sgrt_float4) S(sgrt_uint4) S(sgrt_ray) S(sgrt_hit) S(sgrt_triangle) S(sgrt_material) \
    S(sgrt_point_light) S(sgrt_camera) S(sgrt_frame) S(sgrt_counters)                      \
    O(sgrt_ray, dx) O(sgrt_ray, tmax) O(sgrt_hit, prim) O(sgrt_triangle, v2)                \
    O(sgrt_material, flags) O(sgrt_point_light, intensity) O(sgrt_camera, size)            \
    O(sgrt_frame, ambient) O(sgrt_frame, kd0) O(sgrt_counters, node_bytes)
/** Words the probe kernel may write; the last holds the entry count. */
#define SGRT_LAYOUT_PROBE_WORDS 64u

#endif /* SGRT_LAYOUT_H */
