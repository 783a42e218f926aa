/* accel.h — the builder framework every structure plugs into.
 *
 * A builder turns the scene's triangles into up to SGRT_ACCEL_MAX_BUFFERS
 * flat arrays (docs/design.md §3: nodes, primitive indices, planes). The order of
 * accel->buffers is the order of the structure's kernel parameters
 * (SGRT_ACCEL_KERNEL_PARAMS in kernels/accel_<name>.h); a buffer the
 * configuration does not read is simply not listed, so it is neither created
 * nor uploaded. The runtime uploads the buffers, adds accel->defines and the
 * feature bits to the kernel build options, and sizes the traversal stack
 * from info.stack_size.
 *
 * Triangle order: the LSG and the BVH lay their leaves out as ranges of
 * triangles instead of an index array. Such a builder sets tri_order
 * (device triangle i is scene triangle tri_order[i], tri_count entries;
 * every scene triangle at least once: a permutation, except that the BVH's
 * spatial splits list a triangle once per reference, so the device buffer
 * holds copies of it) and lists no index buffer; sgrt_accel_build adds
 * SGRT_FEATURE_TRI_ORDER and info.bytes_order, and the runtime uploads the
 * triangles and every per-triangle buffer in that order, maps emitter ids
 * into it, and maps the primitive ids of hits it reads back to scene ids, so
 * callers only ever see scene ids. The map stays on the host.
 */
#ifndef SGRT_HOST_ACCEL_H
#define SGRT_HOST_ACCEL_H

#include <stddef.h>
#include <stdint.h>

#include "scene/scene.h"
#include "sgrt/sgrt.h"

#define SGRT_ACCEL_MAX_BUFFERS 6
#define SGRT_ACCEL_DEFINES_MAX 512

/** One array the traversal reads. */
typedef struct sgrt_buffer_desc {
    const char *name;  /**< for --verbose ("nodes", "indices", "planes") */
    const void *data;  /**< host copy, owned by the accel */
    size_t bytes;      /**< size in bytes (> 0) */
} sgrt_buffer_desc;

struct sgrt_accel {
    sgrt_accel_type type;
    const sgrt_scene *scene;
    sgrt_accel_info info;      /**< figures; info.params holds the parameters used */
    uint32_t num_buffers;
    sgrt_buffer_desc buffers[SGRT_ACCEL_MAX_BUFFERS];
    uint32_t features;         /**< SGRT_FEATURE_* bits the structure needs (e.g. INNER_PRIMS) */
    char defines[SGRT_ACCEL_DEFINES_MAX]; /**< extra build options, e.g. "-DSGRT_SG_MAX_RES=16" */
    const uint32_t *tri_order; /**< NULL, or the device order of the triangles
                                    (owned by data; see above) */
    uint32_t tri_count;        /**< entries of tri_order: the device triangles */
    void *data;                /**< builder-owned memory behind the buffers */
    void (*destroy_data)(void *data); /**< frees data; NULL: free() */
};

/** A builder: fill accel (type and scene already set, info zeroed) from the
 *  scene; params have the structure's defaults already filled in. */
typedef sgrt_status (*sgrt_builder_fn)(const sgrt_scene *scene, const sgrt_accel_params *params,
                                       struct sgrt_accel *accel);

/** Builders, one per structure family; each lives in host/accel/<name>.c. */
sgrt_status sgrt_build_brute(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel);
sgrt_status sgrt_build_sg(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel);
sgrt_status sgrt_build_lsg(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel);
sgrt_status sgrt_build_bvh(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel);
sgrt_status sgrt_build_kd(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel);
sgrt_status sgrt_build_ilsg(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel);
/** Embree on the host (host/reference/embree.c): accel->data is the sgrt_embree. */
sgrt_status sgrt_build_embree(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel);

/** Number of rows of the registry: the device structures and Embree. */
#define SGRT_ACCEL_TYPES (SGRT_ACCEL_COUNT + 1u)

/** Default parameters of a structure (the seed's values). */
sgrt_accel_params sgrt_accel_default_params(sgrt_accel_type type);

/** Name of the kernel header for an accel type ("accel_sg.h"). */
const char *sgrt_accel_kernel_header(sgrt_accel_type type);

/** Add a buffer to accel->buffers (in kernel parameter order). */
void sgrt_accel_add_buffer(struct sgrt_accel *accel, const char *name, const void *data, size_t bytes);

#endif
