/* device_scene.h — a scene and its structure uploaded to one device, with
 * the program built for exactly the features the configuration needs.
 *
 * Kernel parameter order (kernels/trace.h, kernels/raycast.h): the kernel's
 * own leading parameters, then the geometry block (triangles, triangle
 * count, the accel's buffers in accel->buffers order), then for shading
 * kernels the material block (only with SGRT_FEATURE_MATERIALS) and the
 * light block (only with SGRT_FEATURE_POINT_LIGHTS). */
#ifndef SGRT_HOST_DEVICE_SCENE_H
#define SGRT_HOST_DEVICE_SCENE_H

#include "accel/accel.h"
#include "cl/context.h"

#define SGRT_OPTIONS_MAX 1536

/** One uploaded buffer, for --verbose and the upload figures. */
typedef struct sgrt_device_buffer {
    const char *name;
    cl_mem mem;
    size_t bytes;
} sgrt_device_buffer;

#define SGRT_DEVICE_MAX_BUFFERS (SGRT_ACCEL_MAX_BUFFERS + 4)

typedef struct sgrt_device_scene {
    sgrt_context *ctx;
    const sgrt_scene *scene;
    const sgrt_accel *accel;
    uint32_t features;             /**< SGRT_FEATURE_* of this configuration */
    char options[SGRT_OPTIONS_MAX]; /**< the -D options the program was built with */
    cl_program program;            /**< owned by ctx's program cache */
    cl_mem tris;                   /**< sgrt_triangle per triangle */
    cl_float4 box_lo, box_hi;      /**< box of the uploaded vertices (kernel argument) */
    cl_mem accel_mem[SGRT_ACCEL_MAX_BUFFERS];
    cl_mem materials, tri_material, lights; /**< NULL when the features leave them out */
    sgrt_device_buffer buffers[SGRT_DEVICE_MAX_BUFFERS];
    unsigned num_buffers;
    uint64_t bytes_uploaded;
} sgrt_device_scene;

/** The shading features a generic (unspecialised) build always has. */
#define SGRT_FEATURE_GENERIC_SET \
    (SGRT_FEATURE_MATERIALS | SGRT_FEATURE_POINT_LIGHTS | SGRT_FEATURE_EMITTERS | SGRT_FEATURE_MIRROR)

/** Features the scene's shading needs in raycast mode: materials (more than
 *  one distinct material), point lights, emitters, mirrors. */
uint32_t sgrt_scene_shading_features(const sgrt_scene *scene);

/** Stack entries of a generic build: the deepest tree any builder accepts. */
#define SGRT_GENERIC_STACK_SIZE 64u

/** Build the option string for a configuration: -DSGRT_FEATURES, -DSGRT_ACCEL,
 *  -DSGRT_STACK_SIZE, the accel's own defines, -cl-std=CL1.2. generic: the
 *  stack is sized for the deepest tree any builder accepts instead of the
 *  built one (the unspecialised baseline). */
sgrt_status sgrt_build_options(const sgrt_accel *accel, uint32_t features, int generic, char *out, size_t cap);

/** One buffer a step is about to allocate on the device. */
typedef struct sgrt_buffer_request {
    const char *name; /**< "hits", "image", ... as the message shows it */
    uint64_t bytes;
} sgrt_buffer_request;

/** Refuse, before anything is allocated, the buffers of a step that exceed
 *  the device's maximum allocation (CL_DEVICE_MAX_MEM_ALLOC_SIZE):
 *  SGRT_ERR_LIMIT with a message naming each buffer over the limit, its
 *  bytes and by how much, the limit and the device. Every clCreateBuffer of
 *  the host goes through this check (sgrt_create_buffer). */
sgrt_status sgrt_check_buffers(const sgrt_context *ctx, const sgrt_buffer_request *req, unsigned count);

/** sgrt_check_buffers for one buffer, then clCreateBuffer(flags, bytes, host);
 *  a CL failure is prefixed with the buffer's name and bytes. */
sgrt_status sgrt_create_buffer(sgrt_context *ctx, const char *name, cl_mem_flags flags, size_t bytes, void *host,
                               cl_mem *out);

/** Upload what `features` needs and build the program. */
sgrt_status sgrt_device_scene_create(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                     uint32_t features, sgrt_device_scene **out);
/** Release buffers; NULL is a no-op. */
void sgrt_device_scene_destroy(sgrt_device_scene *ds);

/** Triangles in the device's triangle buffer: the scene's, or the entries
 *  of the structure's triangle order (accel.h), copies included. */
uint32_t sgrt_device_scene_triangles(const sgrt_device_scene *ds);

/** Hits read back from a kernel carry device triangle ids; map them to
 *  scene ids (a no-op unless the structure has a triangle order, accel.h). */
void sgrt_device_scene_hits_to_scene(const sgrt_device_scene *ds, sgrt_hit *hits, uint32_t count);

/** Map scene triangle ids (emitter lists) to the device's triangle order in
 *  place; an id out of range is an error naming it. */
sgrt_status sgrt_device_scene_ids_to_device(const sgrt_device_scene *ds, uint32_t *ids, uint32_t count);

/** Set the geometry block of kernel arguments from index *arg on (triangles,
 *  their count, the box of their vertices, the accel buffers); advances *arg. */
sgrt_status sgrt_device_scene_geometry_args(const sgrt_device_scene *ds, cl_kernel kernel, cl_uint *arg);
/** Set the material and light blocks (those the features include). */
sgrt_status sgrt_device_scene_shading_args(const sgrt_device_scene *ds, cl_kernel kernel, cl_uint *arg);

/** Enqueue a kernel over `dims` dimensions (offset may be NULL; global is
 *  rounded up to a multiple of local, kernels guard their bounds), wait, and
 *  return its device time in seconds (profiling events) in *seconds when not NULL.
 *  A failure (enqueue, or the command's execution status) is prefixed with
 *  the kernel's name and the work-items and groups; callers add the step
 *  in user terms with sgrt_error_prefix. */
sgrt_status sgrt_run_kernel(sgrt_context *ctx, cl_kernel kernel, cl_uint dims, const size_t *offset,
                            const size_t *global, const size_t *local, double *seconds);

#endif
