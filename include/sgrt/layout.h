/*
 * sgrt/layout.h — every buffer layout shared by host C11 and OpenCL C.
 *
 * This is the only place these structs are declared. The host includes it as
 * plain C (static assertions in host/util/layout_check.c); kernels include it
 * through the runtime's include resolver, and tests/kernel/test_layout.c asks
 * the device for its view of every size and offset.
 *
 * Rules (docs/design.md §4, docs/style.md): only 4-byte scalars and 16-byte vectors,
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
/* No multiply-add is fused anywhere in a program: this header comes first
 * in the one translation unit (kernels/features.h includes it), so the
 * pragma covers every kernel file, the formulas below that the host
 * computes too, and the watertight test (kernels/intersect.h repeats it
 * where its error analysis needs it; docs/exactness.md). The host is C11
 * in ISO mode, built with -ffp-contract=off (CMakeLists.txt). */
#pragma OPENCL FP_CONTRACT OFF
#else
#include <math.h>
#include <stdint.h>
typedef uint32_t sgrt_u32;
typedef int32_t sgrt_i32;
typedef float sgrt_f32;
/** Host mirror of OpenCL float4: 16 bytes, 16-byte aligned. */
typedef struct sgrt_float4 { _Alignas(16) float x; float y, z, w; } sgrt_float4;
/** Host mirror of OpenCL uint4. */
typedef struct sgrt_uint4 { _Alignas(16) uint32_t x; uint32_t y, z, w; } sgrt_uint4;
#endif

/* ---- the device layer: one qualifier family ----------------------------
 * Every function of the kernels and every helper of this header is defined
 * with one of these (as Cycles defines ccl_device and its variants once per
 * backend); nothing else in kernels/ or here writes `inline`.
 *
 *   SGRT_DEVICE              a helper; the compiler decides on inlining
 *   SGRT_DEVICE_FORCEINLINE  a helper the compiler must inline where it can
 *                            (clang's always_inline): hot helpers that PoCL
 *                            otherwise keeps as calls with their outputs
 *                            passed through memory (kernels/accel_sg.h;
 *                            docs/experiments.md "SG-SAH against the BVH"
 *                            has the measurement and why it is not used
 *                            everywhere)
 *   SGRT_DEVICE_NOINLINE     a helper kept out of line where the compiler can
 *                            be told (clang's noinline): rare, large paths
 *                            called from hot loops (the exact re-evaluation of
 *                            kernels/intersect.h), so that their code and the
 *                            memory they need for lane-indexed accesses stay
 *                            out of the loop
 *   SGRT_DEVICE_CPU_NOINLINE SGRT_DEVICE_NOINLINE on CPU targets, forced
 *                            inline on GPU targets (below)
 *
 * OpenCL C: `extern inline`, never plain `inline`. OpenCL C takes C99's
 * inline rules, under which a plain inline function is only an inline
 * definition, so wherever the compiler keeps a call (clang for nvptx64 and
 * amdgcn did for the traversals, the cosine sampling and the brute-force
 * packet loops) the program refers to a function that nothing defines and
 * cannot link on a GPU; PoCL on the CPU happened to accept it. `extern
 * inline` is C99's external definition, one per program (a program is one
 * translation unit: kernels/sgrt.cl includes every header once). Not
 * `static inline`: a static function called once gets the inliner's
 * last-call bonus, which on PoCL put the traversals into the kernels (the
 * deepest SG tree's packet kernel, 1,178 stack entries in
 * tests/kernel/test_sg.c, then ended the process without a message) and,
 * with the traversals kept apart, the triangle test and ray set-up (single
 * rays up to 15.7 % slower); an externally visible function gets no such
 * bonus, so PoCL's inliner makes the choices it made for the plain-inline
 * helpers (same times). `extern` and `static` need OpenCL C 1.2 (the
 * runtime builds with -cl-std=CL1.2). tests/kernel/gpu-compile.sh checks
 * that no program declares an undefined sgrt_ function (docs/experiments.md
 * "Kernels for GPU targets"; docs/decisions.md "Kernel sources and caches").
 *
 * Host C: `static inline` (one copy per translation unit that uses it, no
 * warning where it does not). The attributes are checked with
 * __has_attribute on both sides and dropped where it is missing. */
#if defined(__has_attribute)
#if __has_attribute(always_inline)
#define SGRT_ATTR_ALWAYS_INLINE_ __attribute__((always_inline))
#endif
#if __has_attribute(noinline)
#define SGRT_ATTR_NOINLINE_ __attribute__((noinline))
#endif
#endif
#ifndef SGRT_ATTR_ALWAYS_INLINE_
#define SGRT_ATTR_ALWAYS_INLINE_
#endif
#ifndef SGRT_ATTR_NOINLINE_
#define SGRT_ATTR_NOINLINE_
#endif
#ifdef __OPENCL_C_VERSION__
#define SGRT_DEVICE extern inline
#else
#define SGRT_DEVICE static inline
#endif
#define SGRT_DEVICE_FORCEINLINE SGRT_DEVICE SGRT_ATTR_ALWAYS_INLINE_
#define SGRT_DEVICE_NOINLINE SGRT_DEVICE SGRT_ATTR_NOINLINE_
/* SGRT_DEVICE_CPU_NOINLINE: out of line on the CPU targets (clang for
 * x86-64 or AArch64, PoCL's), where a call is cheap and keeps the caller's
 * vectors in registers; forced inline elsewhere: on GPU targets a call
 * with 16-lane vector arguments costs registers, and AMD GCN's back end
 * (gfx900) fails to allocate them for the packet test's candidate part
 * (docs/experiments.md "Exact triangle test: where the single-ray cost
 * went"). */
#if defined(__OPENCL_C_VERSION__) && (defined(__x86_64__) || defined(__aarch64__))
#define SGRT_DEVICE_CPU_NOINLINE SGRT_DEVICE_NOINLINE
#else
#define SGRT_DEVICE_CPU_NOINLINE SGRT_DEVICE_FORCEINLINE
#endif

/* ---- accel identifiers (SGRT_ACCEL build option) ----------------------- */
#define SGRT_ACCEL_BRUTE 0u  /**< every ray against every triangle (oracle) */
#define SGRT_ACCEL_SG 1u     /**< Splitted Grid, uniform build */
#define SGRT_ACCEL_SG_SAH 2u /**< Splitted Grid, SAH build */
#define SGRT_ACCEL_LSG 3u    /**< Loose Splitted Grid, uniform build */
#define SGRT_ACCEL_LSG_SAH 4u /**< Loose Splitted Grid, SAH build */
#define SGRT_ACCEL_BVH 5u    /**< binned SAH BVH (baseline) */
#define SGRT_ACCEL_KD 6u     /**< SAH kD-tree (baseline) */
/** SG-SAH with every cell bounded on all three axes: a quantised box per
 *  non-empty child ("SG-B layout" below; docs/design.md §3). Structures
 *  beyond the study's come after the study's structures and the baselines
 *  (7: SG-SAH-B, 8: ILSG, 9: ILSG-Q), and Embree after them, so that every loop over
 *  0 .. SGRT_ACCEL_COUNT - 1 covers them and the ids 0..6 keep their
 *  meaning. */
#define SGRT_ACCEL_SG_SAH_B 7u
#define SGRT_ACCEL_ILSG 8u   /**< Implicit Loose Splitted Grid: no nodes, a constant-size header */
/** The ILSG with one 16-byte record of quantised child boxes per inner node
 *  (the same trees and triangle order; "ILSG-Q" in the ILSG layout below). */
#define SGRT_ACCEL_ILSG_Q 9u
#define SGRT_ACCEL_COUNT 10u  /**< device structures: ids 0 .. SGRT_ACCEL_COUNT - 1 */
/** Embree 3 on the host (optional comparison and oracle, no kernel): traced
 *  by sgrt trace and sgrt bench, never uploaded. Outside SGRT_ACCEL_COUNT,
 *  always the last id (7 before the structures beyond the study's). */
#define SGRT_ACCEL_EMBREE 10u

/* ---- feature bits (SGRT_FEATURES build option) --------------------------
 * The host assembles one mask (host/cl/device_scene.c): the scene's shading
 * bits (sgrt_scene_shading_features), the structure's own bits
 * (accel->features: INNER_PRIMS, TRI_ORDER) and the caller's (ANY_HIT for
 * occlusion, STATS for counters); sgrt_build_options passes it as
 * -DSGRT_FEATURES, and kernels/features.h maps it to guards. Plain integer
 * expressions so that they work in #if on both sides. */
#define SGRT_FEATURE_ANY_HIT (1u << 0)      /**< trace kernel answers occlusion only */
#define SGRT_FEATURE_MATERIALS (1u << 1)    /**< per-triangle material index buffer present */
#define SGRT_FEATURE_POINT_LIGHTS (1u << 2) /**< point light buffer present */
#define SGRT_FEATURE_EMITTERS (1u << 3)     /**< emissive triangles present */
#define SGRT_FEATURE_STATS (1u << 4)        /**< traversal counters compiled in */
#define SGRT_FEATURE_MIRROR (1u << 5)       /**< some material is a mirror (Whitted) */
#define SGRT_FEATURE_INNER_PRIMS (1u << 6)  /**< LSG keeps primitives in inner nodes */
#define SGRT_FEATURE_TRI_ORDER (1u << 7)    /**< triangles uploaded in the structure's leaf
                                                 order: leaves are triangle ranges, no index
                                                 buffer (host/accel/accel.h) */

/* ---- rays and hits: records of the .rays and .hits files (docs/design.md §5) */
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

/** The miss record (.hits files, docs/design.md §5): t = +inf, prim
 *  SGRT_NO_HIT, u = v = 0. Every traversal starts from it and the host's
 *  tracers (oracle, Embree) answer it for a miss. */
SGRT_DEVICE void sgrt_hit_miss(sgrt_hit *h)
{
    h->t = INFINITY;
    h->prim = SGRT_NO_HIT;
    h->u = h->v = 0.0f;
}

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

/** Direction of the primary ray through image position (px, py), in pixels
 *  from the top left corner (a pixel's centre is x + 0.5, y + 0.5), for an
 *  image of cam->size: the formula above, component by component. The
 *  kernels' camera rays (kernels/shading.h) and the host's primary ray set
 *  (host/render/rays.c) both call it, so their rays are the same floats.
 *  Written on the members x, y, z, which a host sgrt_float4 and an OpenCL
 *  float4 both have. */
SGRT_DEVICE void sgrt_camera_ray_dir(const sgrt_camera *cam, float px, float py, float d[3])
{
    float sx = 2.0f * px / (float)cam->size.x - 1.0f;
    float sy = 1.0f - 2.0f * py / (float)cam->size.y;
    d[0] = cam->forward.x + sx * cam->right.x + sy * cam->up.x;
    d[1] = cam->forward.y + sx * cam->right.y + sy * cam->up.y;
    d[2] = cam->forward.z + sx * cam->right.z + sy * cam->up.z;
}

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

/** Traversal counters per ray (docs/design.md §6), kernels with SGRT_FEATURE_STATS. */
typedef struct sgrt_counters {
    sgrt_u32 pit;        /**< primitive intersection tests */
    sgrt_u32 tin;        /**< traversed inner nodes */
    sgrt_u32 tln;        /**< traversed leaf nodes */
    sgrt_u32 push;       /**< stack pushes */
    sgrt_u32 pop;        /**< stack pops */
    sgrt_u32 stack_bytes;/**< bytes moved to and from the stack */
    sgrt_u32 node_bytes; /**< bytes of node data read */
    sgrt_u32 exact;      /**< triangle tests re-evaluated exactly (kernels/intersect.h) */
} sgrt_counters;

/* ---- BVH layout -------------------------------------------------------- *
 * Binary SAH BVH (host/accel/bvh*.c, kernels/accel_bvh.h). Buffer: nodes,
 * an array of 32-byte slots. No index buffer and no planes: the triangles
 * are uploaded in leaf order (accel->tri_order, SGRT_FEATURE_TRI_ORDER) and
 * a leaf is a range of them; a triangle that spatial splits cut into several
 * references is uploaded once per reference (host/accel/bvh_internal.h), so
 * every reference is still one entry of the triangle buffer.
 *
 * Slot 0 is the root, one box (sgrt_bvh_node):
 *   bytes  0..15: lo_x, lo_y, lo_z (box minimum), word0
 *   bytes 16..31: hi_x, hi_y, hi_z (box maximum), word1
 * When the root is inner, slot 1 is a pad (zeros, never read;
 * SGRT_BVH_PAD_SLOT), so that every pair record starts at a multiple of 64
 * bytes of the buffer: one cache line on CPUs (OpenCL aligns a buffer to
 * CL_DEVICE_MEM_BASE_ADDR_ALIGN, at least 128 bytes on a full-profile
 * device). Every other node is one of two siblings; siblings are slots c
 * and c + 1 (c even, from SGRT_BVH_FIRST_PAIR; the kernels follow word0
 * and would read any c), stored together as one 64-byte pair record
 * (sgrt_bvh_pair), the two boxes interleaved by axis so that one two-lane
 * vector operation tests both (kernels/accel_bvh.h):
 *   floats 0..11: lo_x[2], hi_x[2], lo_y[2], hi_y[2], lo_z[2], hi_z[2]
 *   words 12..15: word0[2], word1[2]
 * (index [k]: child k, slot c + k). Lo of axis a of child k is float
 * 4a + k of the record (SGRT_BVH_PAIR_LO), hi is float 4a + 2 + k
 * (SGRT_BVH_PAIR_HI), word0 float 12 + k, word1 float 14 + k.
 * word0: inner: slot c of the first child (its pair record starts at byte
 *        32 c); leaf: offset of its first triangle in the (leaf-ordered)
 *        triangle buffer.
 * word1: bit  31    SGRT_BVH_LEAF_FLAG, set for a leaf
 *        leaf:  bits 0..30  primitive count (SGRT_BVH_COUNT_MASK)
 *        inner: bits 0..1   split axis (0 x, 1 y, 2 z; SGRT_BVH_AXIS_MASK),
 *               bits 2..30  zero
 * The root's near plane of axis a is float a (lo) or a + 4 (hi).
 * Order of the records (host/accel/bvh.c): an inner node's children's
 * pair is followed by the pairs of its inner children's children, the
 * records one two-level packet step reads (kernels/accel_bvh.h); the
 * grandchildren repeat this depth first. */

/** One BVH node: a box and two words (see above). 32 bytes. */
typedef struct sgrt_bvh_node {
    sgrt_f32 lo_x, lo_y, lo_z; /**< box minimum */
    sgrt_u32 word0;            /**< first child (inner) or first index (leaf) */
    sgrt_f32 hi_x, hi_y, hi_z; /**< box maximum */
    sgrt_u32 word1;            /**< leaf flag, count (leaf) or split axis (inner) */
} sgrt_bvh_node;

#define SGRT_BVH_LEAF_SHIFT 31u                          /**< word1 bit of the leaf flag */
#define SGRT_BVH_LEAF_FLAG (1u << SGRT_BVH_LEAF_SHIFT)   /**< word1: node is a leaf */
#define SGRT_BVH_COUNT_SHIFT 0u                          /**< word1: leaf primitive count, lowest bit */
#define SGRT_BVH_COUNT_MASK 0x7FFFFFFFu                  /**< word1: leaf primitive count (31 bits) */
#define SGRT_BVH_AXIS_SHIFT 0u                           /**< word1: inner split axis, lowest bit */
#define SGRT_BVH_AXIS_MASK 3u                            /**< word1: inner split axis (2 bits) */
#define SGRT_BVH_NODE_BYTES 32u                          /**< sizeof(sgrt_bvh_node) on both sides */
#define SGRT_BVH_SLOT_FLOATS 8u  /**< 4-byte words per slot: slot c starts at float 8 c of the buffer */
#define SGRT_BVH_ROOT_HI 4u      /**< float offset of hi_x after lo_x in a node (the root's box) */
#define SGRT_BVH_ROOT_WORD0 3u   /**< word offset of word0 in a node (the root's) */
#define SGRT_BVH_ROOT_WORD1 7u   /**< word offset of word1 in a node (the root's) */

/** Two sibling nodes, slots c and c + 1 (see above). 64 bytes. */
typedef struct sgrt_bvh_pair {
    sgrt_f32 lo_x[2], hi_x[2]; /**< box minimum and maximum along x, per child */
    sgrt_f32 lo_y[2], hi_y[2]; /**< along y */
    sgrt_f32 lo_z[2], hi_z[2]; /**< along z */
    sgrt_u32 word0[2];         /**< per child: first child slot (inner) or first triangle (leaf) */
    sgrt_u32 word1[2];         /**< per child: leaf flag, count (leaf) or split axis (inner) */
} sgrt_bvh_pair;

#define SGRT_BVH_PAIR_BYTES 64u  /**< sizeof(sgrt_bvh_pair): two slots */
#define SGRT_BVH_PAD_SLOT 1u     /**< the pad after an inner root */
#define SGRT_BVH_FIRST_PAIR 2u   /**< slot of the root's children (the first pair record) */
#define SGRT_BVH_PAIR_LO(a) (4u * (a))      /**< float offset of lo of axis a, child 0, in a pair */
#define SGRT_BVH_PAIR_HI(a) (4u * (a) + 2u) /**< float offset of hi of axis a, child 0 */
#define SGRT_BVH_PAIR_WORD0 12u             /**< float offset of word0 of child 0 */
#define SGRT_BVH_PAIR_WORD1 14u             /**< float offset of word1 of child 0 */

/** Non-zero when word1 marks a leaf. */
SGRT_DEVICE sgrt_u32 sgrt_bvh_is_leaf(sgrt_u32 word1) { return (word1 & SGRT_BVH_LEAF_FLAG) != 0u; }
/** Primitive count of a leaf's word1. */
SGRT_DEVICE sgrt_u32 sgrt_bvh_leaf_count(sgrt_u32 word1)
{
    return (word1 >> SGRT_BVH_COUNT_SHIFT) & SGRT_BVH_COUNT_MASK;
}
/** Split axis of an inner node's word1. */
SGRT_DEVICE sgrt_u32 sgrt_bvh_inner_axis(sgrt_u32 word1)
{
    return (word1 >> SGRT_BVH_AXIS_SHIFT) & SGRT_BVH_AXIS_MASK;
}
/** word1 of a leaf with `count` primitives (count <= SGRT_BVH_COUNT_MASK). */
SGRT_DEVICE sgrt_u32 sgrt_bvh_leaf_word(sgrt_u32 count)
{
    return SGRT_BVH_LEAF_FLAG | ((count & SGRT_BVH_COUNT_MASK) << SGRT_BVH_COUNT_SHIFT);
}
/** word1 of an inner node split along `axis`. */
SGRT_DEVICE sgrt_u32 sgrt_bvh_inner_word(sgrt_u32 axis)
{
    return (axis & SGRT_BVH_AXIS_MASK) << SGRT_BVH_AXIS_SHIFT;
}
#ifndef __OPENCL_C_VERSION__
/** Host: the node of child k (0 or 1) of the pair record p. */
SGRT_DEVICE sgrt_bvh_node sgrt_bvh_pair_child(const sgrt_bvh_pair *p, unsigned k)
{
    sgrt_bvh_node n = {p->lo_x[k], p->lo_y[k], p->lo_z[k], p->word0[k],
                       p->hi_x[k], p->hi_y[k], p->hi_z[k], p->word1[k]};
    return n;
}
/** Host: the pair record of the sibling nodes a (child 0) and b (child 1). */
SGRT_DEVICE sgrt_bvh_pair sgrt_bvh_make_pair(const sgrt_bvh_node *a, const sgrt_bvh_node *b)
{
    sgrt_bvh_pair p = {{a->lo_x, b->lo_x}, {a->hi_x, b->hi_x}, {a->lo_y, b->lo_y}, {a->hi_y, b->hi_y},
                       {a->lo_z, b->lo_z}, {a->hi_z, b->hi_z}, {a->word0, b->word0}, {a->word1, b->word1}};
    return p;
}
#endif
/* ---- end of BVH layout ---- */

/* ---- kD layout --------------------------------------------------------- *
 * SAH kD-tree (host/accel/kd.c, kernels/accel_kd.h). Buffers, in kernel
 * parameter order: nodes (sgrt_kd_node[]), indices (uint triangle ids of
 * the leaves with two or more primitives), box (8 floats: root box lo_x,
 * lo_y, lo_z, 0, hi_x, hi_y, hi_z, 0; reported as the structure's planes).
 * Node 0 is the root; the two children of an inner node are adjacent
 * (left = first, right = first + 1; left holds coordinates <= split).
 * One node is two 32-bit words, 8 bytes (the seed's claim):
 *   word0: inner: split position, the bits of a float (as_float / memcpy)
 *          leaf, count == 1: the triangle id itself (no index entry)
 *          leaf, count >= 2: offset of the first of `count` ids in indices
 *          leaf, count == 0: 0 (empty leaf)
 *   word1: bits 0..1  SGRT_KD_AXIS_MASK: split axis (0 x, 1 y, 2 z), or
 *                     SGRT_KD_LEAF (3) for a leaf
 *          bits 2..31 (SGRT_KD_PAYLOAD_SHIFT, SGRT_KD_PAYLOAD_MASK):
 *                     inner: index of the left child; leaf: primitive count */

/** One kD-tree node: two words (see above). 8 bytes. */
typedef struct sgrt_kd_node {
    sgrt_u32 word0; /**< split (float bits), triangle id or index offset */
    sgrt_u32 word1; /**< axis or leaf tag (bits 0..1), child index or count (bits 2..31) */
} sgrt_kd_node;

#define SGRT_KD_AXIS_MASK 3u          /**< word1 bits 0..1: split axis or SGRT_KD_LEAF */
#define SGRT_KD_LEAF 3u               /**< word1 & SGRT_KD_AXIS_MASK of a leaf */
#define SGRT_KD_PAYLOAD_SHIFT 2u      /**< word1: lowest bit of child index / count */
#define SGRT_KD_PAYLOAD_MASK 0x3FFFFFFFu /**< word1 >> shift: 30 bits of child index / count */
#define SGRT_KD_NODE_BYTES 8u         /**< sizeof(sgrt_kd_node) on both sides */
#define SGRT_KD_BOX_FLOATS 8u         /**< floats in the box buffer */
#define SGRT_KD_BOX_HI 4u             /**< float offset of hi_x after lo_x in the box buffer */

/** Non-zero when word1 marks a leaf. */
SGRT_DEVICE sgrt_u32 sgrt_kd_is_leaf(sgrt_u32 word1) { return (word1 & SGRT_KD_AXIS_MASK) == SGRT_KD_LEAF; }
/** Split axis of an inner node's word1 (0, 1, 2). */
SGRT_DEVICE sgrt_u32 sgrt_kd_axis(sgrt_u32 word1) { return word1 & SGRT_KD_AXIS_MASK; }
/** Left child index (inner) or primitive count (leaf) of word1. */
SGRT_DEVICE sgrt_u32 sgrt_kd_payload(sgrt_u32 word1)
{
    return (word1 >> SGRT_KD_PAYLOAD_SHIFT) & SGRT_KD_PAYLOAD_MASK;
}
/** word1 of an inner node split along `axis` with children first, first + 1. */
SGRT_DEVICE sgrt_u32 sgrt_kd_inner_word(sgrt_u32 axis, sgrt_u32 first)
{
    return ((first & SGRT_KD_PAYLOAD_MASK) << SGRT_KD_PAYLOAD_SHIFT) | (axis & SGRT_KD_AXIS_MASK);
}
/** word1 of a leaf with `count` primitives (count <= SGRT_KD_PAYLOAD_MASK). */
SGRT_DEVICE sgrt_u32 sgrt_kd_leaf_word(sgrt_u32 count)
{
    return ((count & SGRT_KD_PAYLOAD_MASK) << SGRT_KD_PAYLOAD_SHIFT) | SGRT_KD_LEAF;
}
/* ---- end of kD layout ---- */

/* ---- SG layout ----------------------------------------------------------
 * Splitted Grid (docs/design.md §3, seed "Memory Layout"). Three flat
 * arrays, the kernel parameters of kernels/accel_sg.h in this order:
 *   nodes    2 x u32 per node (8 bytes), root at index 0; the r children of an
 *            inner node are r consecutive nodes starting at its first child;
 *   indices  u32 triangle ids, each leaf owns a contiguous range;
 *   planes   f32: a 32-byte header (root box: lo.x lo.y lo.z 0 hi.x hi.y hi.z 0)
 *            followed by SGRT_SG_PLANE_STRIDE floats per inner node at
 *            SGRT_SG_PLANE_HEADER + stride * plane index: [0] lower and [1]
 *            upper bounding plane along the node's axis (the extent of the
 *            node's primitives, clipped to the node). The Loose Splitted Grid
 *            shares the node words but not the planes array: it stores a
 *            loose box of 6 floats per node ("LSG layout" below).
 *
 * Word 0 of an inner node (leaf flag clear):
 *   bit  31      SGRT_SG_LEAF_FLAG = 0
 *   bits 0..1    axis (0 = x, 1 = y, 2 = z)            SGRT_SG_AXIS_SHIFT/MASK
 *   bits 2..6    resolution - 1 (r = 1..32)             SGRT_SG_RES_SHIFT/MASK
 *   bits 7..30   plane index (< 2^24 inner nodes)       SGRT_SG_PLANE_SHIFT/MASK
 * Word 1 of an inner node: index of the first child node (32 bits).
 * Word 0 of a leaf (leaf flag set):
 *   bit  31      SGRT_SG_LEAF_FLAG = 1
 *   bits 0..30   primitive count (< 2^31)               SGRT_SG_COUNT_SHIFT/MASK
 * Word 1 of a leaf: offset of its first entry in the index array (32 bits).
 * A leaf with count 0 is an empty cell. A build whose counts would overflow a
 * field is refused (SGRT_ERR_LIMIT naming the field), never wrapped. */
#define SGRT_SG_LEAF_FLAG 0x80000000u   /**< word 0, bit 31: node is a leaf */
#define SGRT_SG_AXIS_SHIFT 0u           /**< inner word 0: split axis */
#define SGRT_SG_AXIS_MASK 0x3u          /**< 2 bits: 0, 1, 2 */
#define SGRT_SG_RES_SHIFT 2u            /**< inner word 0: resolution - 1 */
#define SGRT_SG_RES_MASK 0x1Fu          /**< 5 bits */
#define SGRT_SG_MAX_RES 32u             /**< largest resolution the field holds */
#define SGRT_SG_PLANE_SHIFT 7u          /**< inner word 0: plane index */
#define SGRT_SG_PLANE_MASK 0xFFFFFFu    /**< 24 bits */
#define SGRT_SG_MAX_INNER 0x1000000u    /**< inner nodes the plane index can address (2^24) */
#define SGRT_SG_COUNT_SHIFT 0u          /**< leaf word 0: primitive count */
#define SGRT_SG_COUNT_MASK 0x7FFFFFFFu  /**< 31 bits */
#define SGRT_SG_PLANE_HEADER 8u         /**< floats before the first inner node's planes */
#define SGRT_SG_PLANE_STRIDE 2u         /**< floats per inner node in the SG (LSG: 6 per node) */
#define SGRT_SG_NODE_BYTES 8u           /**< bytes per node */

/** Non-zero when word 0 is a leaf's. */
SGRT_DEVICE sgrt_u32 sgrt_sg_is_leaf(sgrt_u32 w0) { return (w0 & SGRT_SG_LEAF_FLAG) != 0u; }
/** Split axis of an inner node. */
SGRT_DEVICE sgrt_u32 sgrt_sg_axis(sgrt_u32 w0) { return (w0 >> SGRT_SG_AXIS_SHIFT) & SGRT_SG_AXIS_MASK; }
/** Resolution (number of children) of an inner node. */
SGRT_DEVICE sgrt_u32 sgrt_sg_res(sgrt_u32 w0) { return ((w0 >> SGRT_SG_RES_SHIFT) & SGRT_SG_RES_MASK) + 1u; }
/** Plane index of an inner node. */
SGRT_DEVICE sgrt_u32 sgrt_sg_plane(sgrt_u32 w0) { return (w0 >> SGRT_SG_PLANE_SHIFT) & SGRT_SG_PLANE_MASK; }
/** Primitive count of a leaf. */
SGRT_DEVICE sgrt_u32 sgrt_sg_count(sgrt_u32 w0) { return (w0 >> SGRT_SG_COUNT_SHIFT) & SGRT_SG_COUNT_MASK; }
/** Word 0 of an inner node (axis < 3, 1 <= res <= 32, plane < 2^24). */
SGRT_DEVICE sgrt_u32 sgrt_sg_inner_word(sgrt_u32 axis, sgrt_u32 res, sgrt_u32 plane)
{
    return ((axis & SGRT_SG_AXIS_MASK) << SGRT_SG_AXIS_SHIFT) | (((res - 1u) & SGRT_SG_RES_MASK) << SGRT_SG_RES_SHIFT) |
           ((plane & SGRT_SG_PLANE_MASK) << SGRT_SG_PLANE_SHIFT);
}
/** Word 0 of a leaf with `count` primitives (count < 2^31). */
SGRT_DEVICE sgrt_u32 sgrt_sg_leaf_word(sgrt_u32 count)
{
    return SGRT_SG_LEAF_FLAG | ((count & SGRT_SG_COUNT_MASK) << SGRT_SG_COUNT_SHIFT);
}
/** Non-zero when word 0 is an empty leaf's (an empty cell: no primitives). */
SGRT_DEVICE sgrt_u32 sgrt_sg_is_empty(sgrt_u32 w0) { return w0 == sgrt_sg_leaf_word(0u); }
/** Width of one of the res cells between the planes p0 and p1. */
SGRT_DEVICE_FORCEINLINE float sgrt_sg_cell_width(float p0, float p1, sgrt_u32 res) { return (p1 - p0) / (float)res; }
/** Boundary i (0 <= i <= res) of the res cells between the planes p0 and
 *  p1, w = sgrt_sg_cell_width(p0, p1, res) (the kernels compute it once per
 *  node): the builder's cells (host/accel/sg_internal.h, sg_boundary) and
 *  the traversal's (kernels/accel_sg.h) are these floats. */
SGRT_DEVICE_FORCEINLINE float sgrt_sg_boundary(float p0, float p1, float w, sgrt_i32 i, sgrt_u32 res)
{
    return i == 0 ? p0 : ((sgrt_u32)i >= res ? p1 : p0 + (float)i * w);
}
/* ---- end of SG layout ---- */

/* ---- SG-B layout: SG-SAH with quantised cell boxes ---------------------
 * (host/accel/sg.c, sg_bounds.c; kernels/accel_sgb.h; docs/design.md §3.)
 * Nodes and indices are the SG's (two words per node, "SG layout" above);
 * the inner word's plane field (bits 7..30) is the record index: the
 * node's record starts at float SGRT_SG_PLANE_HEADER + SGRT_SGB_UNIT_FLOATS
 * * plane of the planes array (16-byte units, so 2^24 units = 256 MiB of
 * records). After the SG's 32-byte root header, one record per inner node:
 *   sgrt_sgb_head (32 bytes): p0, p1 (the SG's two planes along the axis),
 *       mask (bit c set: child c is not an empty leaf), exps (the frame's
 *       scale exponents), ox, oy, oz (the frame's origin), pad (0);
 *   then one quantised box per non-empty child, in child order, 6 bytes:
 *       q[0..2] = lo.x lo.y lo.z, q[3..5] = hi.x hi.y hi.z (uint8), child
 *       c's box at byte 6 * popcount(mask & ((1 << c) - 1)) after the head;
 *   then zero bytes up to a multiple of 16.
 * Empty children have no box and no mask bit (the traversal neither tests
 * nor loads them). Bound k of a box is sgrt_qbox_bound(o_k, q, s_k) =
 * o_k + (float)q * s_k with s_k = 2^(e_k - 127), e_k = byte k of exps
 * (1..254, a normal float; the product is exact, the sum one rounding).
 * Ylitie, Karras and Laine (2017) quantise child boxes this way.
 * The builder rounds every bound outward on these very floats
 * (sg_bounds.c, sgb_qbox_encode, which proves it): a child's decoded box
 * holds every reference box below it. */
#define SGRT_SGB_UNIT_FLOATS 4u    /**< floats per unit of the record index (16 bytes) */
#define SGRT_SGB_HEAD_UNITS 2u     /**< units of sgrt_sgb_head */
#define SGRT_QBOX_BYTES 6u         /**< bytes of one quantised box */
#define SGRT_QBOX_MAX 255u         /**< largest quantised coordinate */

/** Head of an SG-B inner node's record (see above). 32 bytes. */
typedef struct sgrt_sgb_head {
    sgrt_f32 p0, p1;   /**< bounding planes along the split axis (the SG's) */
    sgrt_u32 mask;     /**< bit c: child c is not empty (has a box) */
    sgrt_u32 exps;     /**< bits 8k..8k+7: biased exponent of the frame's scale along axis k */
    sgrt_f32 ox, oy, oz; /**< the frame's origin */
    sgrt_u32 pad;      /**< 0 */
} sgrt_sgb_head;

/** Scale 2^(e - 127) of biased exponent e (1..254). */
SGRT_DEVICE_FORCEINLINE float sgrt_qbox_scale(sgrt_u32 exps, sgrt_u32 axis)
{
    sgrt_u32 e = (exps >> (8u * axis)) & 0xFFu;
#ifdef __OPENCL_C_VERSION__
    return as_float(e << 23);
#else
    union { uint32_t u; float f; } x;
    x.u = e << 23;
    return x.f;
#endif
}
/** Bound of quantised coordinate q (0..255) in a frame with origin o and
 *  scale s: o + q s, multiplied then added (contraction is off on both
 *  sides), so host and kernels get the same float. */
SGRT_DEVICE_FORCEINLINE float sgrt_qbox_bound(float o, sgrt_u32 q, float s) { return o + (float)q * s; }
/** Offset, in floats, of record `plane` in the planes array. */
SGRT_DEVICE sgrt_u32 sgrt_sgb_record_offset(sgrt_u32 plane)
{
    return SGRT_SG_PLANE_HEADER + SGRT_SGB_UNIT_FLOATS * plane;
}
/** Units of a record with k boxes. */
SGRT_DEVICE sgrt_u32 sgrt_sgb_record_units(sgrt_u32 k)
{
    return SGRT_SGB_HEAD_UNITS + (SGRT_QBOX_BYTES * k + 15u) / 16u;
}
/* ---- end of SG-B layout ---- */

/* ---- LSG layout ---------------------------------------------------------
 * Loose Splitted Grid (docs/lsg.md; seed "Loose Splitted Grid
 * I/II"; host/accel/lsg*.c, kernels/accel_lsg.h). Node words are those of
 * the SG layout above (sgrt_sg_is_leaf, sgrt_sg_axis, sgrt_sg_res,
 * sgrt_sg_count, sgrt_sg_leaf_word) with two differences: the plane field
 * of an inner node is not used (the loose boxes are indexed by node, see
 * below) and bit 7 marks an inner node that keeps big primitives. Buffers,
 * the kernel parameters of kernels/accel_lsg.h in this order:
 *   nodes    2 x u32 per node (8 bytes), root at index 0; the r children of an
 *            inner node are r consecutive nodes starting at its first child,
 *            followed by one more child (index r of the group: a leaf or a
 *            subtree) holding the node's big primitives when
 *            SGRT_LSG_INNER_FLAG is set;
 *   (no index buffer: every triangle is stored exactly once, so the
 *            builder lays the triangles out in leaf order, accel->tri_order,
 *            SGRT_FEATURE_TRI_ORDER, and a leaf's word 1 is the offset of
 *            its first triangle in the uploaded triangle buffer; leaves and
 *            big-primitive leaves own contiguous ranges of it)
 *   planes   f32: a 32-byte header (root box: lo.x lo.y lo.z 0 hi.x hi.y hi.z 0)
 *            followed by SGRT_LSG_NODE_PLANES (6) floats per node at
 *            SGRT_SG_PLANE_HEADER + 6 * node: the node's loose box
 *            lo.x lo.y lo.z hi.x hi.y hi.z (hi at + SGRT_LSG_BOX_HI), the
 *            extent of the primitives stored below it, each bound rounded
 *            outward (per-child loose boxes: along its parent's split axis
 *            this is the seed's loose interval; along the other two axes it
 *            bounds the child as tightly, which the seed's two planes per
 *            node could not). An empty leaf has +inf in all six (no ray can
 *            enter it); the root's box repeats the header's.
 *
 * Word 0 of an inner node (leaf flag clear):
 *   bit  31      SGRT_SG_LEAF_FLAG = 0
 *   bits 0..1    axis (0 = x, 1 = y, 2 = z)            SGRT_SG_AXIS_SHIFT/MASK
 *   bits 2..6    resolution - 1 (r = 1..32)             SGRT_SG_RES_SHIFT/MASK
 *   bit  7       SGRT_LSG_INNER_FLAG: child r holds the big primitives, its
 *                box their extent; visited first when the ray enters
 *                it (kernels read it only with SGRT_FEATURE_INNER_PRIMS)
 *   bits 8..30   zero
 * Word 1 of an inner node: index of the first child node (32 bits).
 * A leaf is an SG leaf: bit 31 set, bits 0..30 count, word 1 the offset of
 * its first triangle (in the structure's triangle order). */
#define SGRT_LSG_INNER_SHIFT 7u                         /**< inner word 0: big-primitive flag bit */
#define SGRT_LSG_INNER_FLAG (1u << SGRT_LSG_INNER_SHIFT) /**< inner word 0: child r holds big primitives */
#define SGRT_LSG_NODE_PLANES 6u                          /**< floats per node in the planes array: its loose box */
#define SGRT_LSG_BOX_HI 3u                               /**< offset of hi.x after lo.x in a node's box */

/** Non-zero when an inner node's word 0 says child r holds big primitives. */
SGRT_DEVICE sgrt_u32 sgrt_lsg_has_inner(sgrt_u32 w0) { return (w0 & SGRT_LSG_INNER_FLAG) != 0u; }
/** Word 0 of an LSG inner node (axis < 3, 1 <= res <= 32, inner: big primitives). */
SGRT_DEVICE sgrt_u32 sgrt_lsg_inner_word(sgrt_u32 axis, sgrt_u32 res, sgrt_u32 inner)
{
    return ((axis & SGRT_SG_AXIS_MASK) << SGRT_SG_AXIS_SHIFT) | (((res - 1u) & SGRT_SG_RES_MASK) << SGRT_SG_RES_SHIFT) |
           (inner ? SGRT_LSG_INNER_FLAG : 0u);
}
/** Offset, in floats, of node `node`'s loose box (lo.x) in the planes array. */
SGRT_DEVICE sgrt_u32 sgrt_lsg_plane_offset(sgrt_u32 node)
{
    return SGRT_SG_PLANE_HEADER + SGRT_LSG_NODE_PLANES * node;
}
/* ---- end of LSG layout ---- */

/* ---- ILSG layout --------------------------------------------------------
 * Implicit Loose Splitted Grid (docs/ilsg.md; host/accel/ilsg.c,
 * kernels/accel_ilsg.h). No node, index or plane buffer: the hierarchy is
 * the order of the triangle buffer (accel->tri_order,
 * SGRT_FEATURE_TRI_ORDER) plus one buffer of constant size, the header: one
 * sgrt_ilsg_class record per size class (at most SGRT_ILSG_MAX_CLASSES).
 *
 * Size classes: a triangle's size is its largest half-extent over the three
 * axes; class k holds the triangles of one size range, largest class first.
 * Each class is one implicit tree over its own contiguous range
 * [first, first + count) of the triangle buffer.
 *
 * The tree of a class is fixed by (count, leaf) alone: a node over the range
 * [b, e) with e - b <= leaf is a leaf; one with more is inner and owns one
 * triangle, its pivot, at m = b + sgrt_ilsg_left(e - b, leaf); its left
 * child is [b, m), its right child [m + 1, e) (a left-balanced tree of
 * blocks of `leaf`; depth sgrt_ilsg_depth). The pivot is tested when the
 * ray enters the right child (it lies in the right child's box).
 *
 * Each node has a midpoint box: the root's is the class record's [lo, hi];
 * an inner node with midpoint box B splits along axis a =
 * sgrt_ilsg_axis(B) (its longest side) at s = the midpoint along a
 * (sgrt_ilsg_mid) of its pivot; the left child's box is B with hi[a] = s,
 * the right child's B with lo[a] = s. The builder orders each node's range
 * so that every triangle of the left child has a midpoint <= s along a and
 * every one of the right child >= s (the pivot is the NMH's "primitive that
 * defines the plane": it stays where it is, so the children's own order
 * cannot move it): every triangle's midpoint lies in the midpoint box of
 * every node that holds it. A node's loose box is its midpoint box widened
 * by the class's reach (per axis, rounded up so that the float subtraction
 * and addition of the traversal still cover every vertex; proof in
 * host/accel/ilsg.c). */
#define SGRT_ILSG_MAX_CLASSES 8u /**< size classes a header can hold */
#define SGRT_ILSG_MAX_LEAF 64u   /**< largest leaf size */

/** One size class: its midpoint box, reach and range. 64 bytes. */
typedef struct sgrt_ilsg_class {
    sgrt_float4 lo;    /**< xyz: lower corner of the midpoint box, w = 0 */
    sgrt_float4 hi;    /**< xyz: upper corner of the midpoint box, w = 0 */
    sgrt_float4 reach; /**< xyz: how far a vertex may lie from its midpoint (rounded up), w = 0 */
    sgrt_uint4 range;  /**< x = first triangle, y = count, z = depth (inner levels), w = leaf size */
} sgrt_ilsg_class;

/** Left child size of an inner node of n > leaf triangles (the pivot is
 *  the next one, the right child the n - left - 1 after it): half of the
 *  ceil((n - 1) / leaf) blocks of `leaf` the children share, rounded up. */
SGRT_DEVICE sgrt_u32 sgrt_ilsg_left(sgrt_u32 n, sgrt_u32 leaf)
{
    sgrt_u32 k = n - 1u;
    sgrt_u32 blocks = k / leaf + (k % leaf != 0u ? 1u : 0u);
    sgrt_u32 left = (blocks / 2u + (blocks & 1u)) * leaf;
    return left < k ? left : k;
}
/** Inner levels of a tree of n triangles (0: the root is a leaf); the left
 *  child is never the smaller one. */
SGRT_DEVICE sgrt_u32 sgrt_ilsg_depth(sgrt_u32 n, sgrt_u32 leaf)
{
    sgrt_u32 d = 0u;
    while (n > leaf) {
        n = sgrt_ilsg_left(n, leaf);
        ++d;
    }
    return d;
}
/** Split axis of a node with midpoint box extents (ex, ey, ez): the longest,
 *  the lowest axis among equals. */
SGRT_DEVICE sgrt_u32 sgrt_ilsg_axis(float ex, float ey, float ez)
{
    return ex >= ey && ex >= ez ? 0u : (ey >= ez ? 1u : 2u);
}
/** Midpoint of a triangle along one axis from its three vertex
 *  coordinates: half the minimum plus half the maximum (no overflow). The
 *  builder and the traversal compute these same floats. */
SGRT_DEVICE float sgrt_ilsg_mid(float a, float b, float c)
{
    float lo = a < b ? a : b, hi = a < b ? b : a;
    lo = c < lo ? c : lo;
    hi = c > hi ? c : hi;
    return lo * 0.5f + hi * 0.5f;
}

/* ILSG-Q (--accel ilsg-q; docs/ilsg.md "ILSG-Q"): the ILSG's trees, order
 * and header, plus a second buffer, `records`: one 16-byte record per inner
 * node of every class tree, which holds the two children's boxes quantised
 * inside the node's own decoded box D: a class root's is its loose box
 * (midpoint box -/+ reach, the floats of the ILSG traversal), every other
 * node's the box its parent's record decoded for it (the traversal carries
 * it with the node). A node is found by its heap number h within its
 * class tree (root 0, children 2h + 1 and 2h + 2; the traversal carries h):
 * its record is records[base + h], base = the bits of the class record's
 * lo.w (0 in the pure ILSG, whose header is unchanged). Slots of heap
 * numbers that are leaves or absent are zero and never read. Record bytes
 * (word x first, the low byte of a word first; sgrt_ilsgq_byte):
 *   0 .. 5    left child:  lo codes x y z, hi codes x y z
 *   6 .. 11   right child (its entry tests the pivot, so its box holds the
 *             pivot too): lo codes x y z, hi codes x y z
 *   12 .. 14  biased exponents e_x, e_y, e_z of the scales
 *             s_k = sgrt_qbox_scale(w, k) = 2^(e_k - 127) (0: s_k = 0)
 *   15        zero.
 * Child bound on axis k (sgrt_ilsgq_bounds): lo = sgrt_qbox_bound(D.lo_k,
 * qlo, s_k), hi = sgrt_qbox_bound(D.hi_k, qhi, -s_k): code 0 gives D's
 * own bound, larger codes step inwards. The builder rounds outward on these
 * very floats with a pad for flush-to-zero devices (proof in
 * host/accel/ilsg_q.c). */
#define SGRT_ILSGQ_RECORD_BYTES 16u /**< bytes of one ILSG-Q record */

/** Byte j (0 .. 15) of an ILSG-Q record. */
SGRT_DEVICE_FORCEINLINE sgrt_u32 sgrt_ilsgq_byte(sgrt_uint4 r, sgrt_u32 j)
{
    sgrt_u32 w = j < 4u ? r.x : (j < 8u ? r.y : (j < 12u ? r.z : r.w));
    return (w >> (8u * (j & 3u))) & 0xFFu;
}
/** Bounds on axis k of child c (0: left, 1: right) of the node with
 *  decoded bounds [llo, lhi] on that axis and record r. */
SGRT_DEVICE_FORCEINLINE void sgrt_ilsgq_bounds(float llo, float lhi, sgrt_uint4 r, sgrt_u32 c, sgrt_u32 k, float *lo,
                                               float *hi)
{
    float s = sgrt_qbox_scale(r.w, k);
    *lo = sgrt_qbox_bound(llo, sgrt_ilsgq_byte(r, 6u * c + k), s);
    *hi = sgrt_qbox_bound(lhi, sgrt_ilsgq_byte(r, 6u * c + 3u + k), -s);
}
/* ---- end of ILSG layout ---- */

/* ---- the layout probe --------------------------------------------------
 * Sizes and offsets that host and device must agree on, as an X-macro
 * list: S(type) for a size, O(type, member) for an offset. The host checks
 * them statically (host/util/layout_check.c), the device reports them
 * through kernels/layout_probe.h (tests/kernel/test_layout.c). Every
 * struct a kernel reads from a buffer is in it. */
#define SGRT_LAYOUT_PROBE_LIST(S, O)                                                        \
    S(sgrt_float4) S(sgrt_uint4) S(sgrt_ray) S(sgrt_hit) S(sgrt_triangle) S(sgrt_material) \
    S(sgrt_point_light) S(sgrt_camera) S(sgrt_frame) S(sgrt_counters)                      \
    S(sgrt_bvh_node) S(sgrt_bvh_pair) S(sgrt_kd_node) S(sgrt_sgb_head) S(sgrt_ilsg_class)  \
    O(sgrt_ray, dx) O(sgrt_ray, tmax) O(sgrt_hit, prim) O(sgrt_triangle, v2)                \
    O(sgrt_material, flags) O(sgrt_point_light, intensity) O(sgrt_camera, size)            \
    O(sgrt_frame, ambient) O(sgrt_frame, kd0) O(sgrt_counters, node_bytes)                 \
    O(sgrt_bvh_node, word0) O(sgrt_bvh_node, hi_x) O(sgrt_bvh_node, word1)                 \
    O(sgrt_bvh_pair, hi_x) O(sgrt_bvh_pair, lo_y) O(sgrt_bvh_pair, lo_z)                   \
    O(sgrt_bvh_pair, word0) O(sgrt_bvh_pair, word1) O(sgrt_kd_node, word1)                 \
    O(sgrt_sgb_head, mask) O(sgrt_sgb_head, ox) O(sgrt_sgb_head, pad)                      \
    O(sgrt_ilsg_class, hi) O(sgrt_ilsg_class, reach) O(sgrt_ilsg_class, range)
/** Words the probe kernel may write; the last holds the entry count. */
#define SGRT_LAYOUT_PROBE_WORDS 64u

#endif /* SGRT_LAYOUT_H */
