/*
 * sgrt.h — public API of libsgrt: Splitted Grid ray tracing over OpenCL.
 *
 * Conventions (docs/style.md): opaque handles, sgrt_<object>_<verb> names,
 * create/destroy pairs where destroy(NULL) is a no-op, option structs where
 * NULL means defaults. No call exits or aborts: every fallible call returns
 * an sgrt_status, and sgrt_last_error() gives the message of the last failure
 * on the calling thread (file, line or value and the problem).
 */
#ifndef SGRT_SGRT_H
#define SGRT_SGRT_H

#include <stddef.h>
#include <stdint.h>

#include "sgrt/layout.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SGRT_VERSION_MAJOR 0
#define SGRT_VERSION_MINOR 1
#define SGRT_VERSION_PATCH 0

/* ---- status ------------------------------------------------------------ */
/** X-macro table of every status: name, text. One table, one string function. */
#define SGRT_STATUS_LIST(X)                                        \
    X(SGRT_OK, "success")                                          \
    X(SGRT_ERR_INVALID_ARGUMENT, "invalid argument")               \
    X(SGRT_ERR_OUT_OF_MEMORY, "out of host memory")                \
    X(SGRT_ERR_IO, "input/output error")                           \
    X(SGRT_ERR_PARSE, "malformed input")                           \
    X(SGRT_ERR_UNSUPPORTED, "unsupported")                         \
    X(SGRT_ERR_LIMIT, "a structure or size limit would be exceeded") \
    X(SGRT_ERR_OPENCL, "OpenCL error")                             \
    X(SGRT_ERR_KERNEL_BUILD, "kernel build failed")                \
    X(SGRT_ERR_NO_DEVICE, "no matching OpenCL device")             \
    X(SGRT_ERR_INTERRUPTED, "interrupted")                         \
    X(SGRT_ERR_MISMATCH, "result differs from the oracle")

/** Result of every fallible call. */
typedef enum sgrt_status {
#define SGRT_STATUS_ENUM_(name, text) name,
    SGRT_STATUS_LIST(SGRT_STATUS_ENUM_)
#undef SGRT_STATUS_ENUM_
    SGRT_STATUS_COUNT
} sgrt_status;

/** Short text for a status code ("malformed input"); never NULL. */
const char *sgrt_status_string(sgrt_status status);
/** Identifier of a status code ("SGRT_ERR_PARSE"); never NULL. */
const char *sgrt_status_name(sgrt_status status);
/** Message of the last failure on this thread, "" if none. */
const char *sgrt_last_error(void);
/** Status of the last failure on this thread, SGRT_OK if none. */
sgrt_status sgrt_last_status(void);
/** Forget the last failure on this thread. */
void sgrt_clear_error(void);

/* ---- scenes ------------------------------------------------------------ */
/** A loaded scene: triangles, materials, camera, lights, image size. */
typedef struct sgrt_scene sgrt_scene;

/** Options for loading; NULL means defaults. */
typedef struct sgrt_load_options {
    uint32_t subdivide; /**< split each triangle into subdivide^2 (0 or 1: off) */
    int quiet;          /**< non-zero: no warnings on stderr */
} sgrt_load_options;

/** Load a scene file (.json) or a bare mesh (.obj, .obj.gz, .ply). A bare
 *  mesh gets a framing camera, a default light and the default image size.
 *  A relative mesh path in a scene file is searched next to the scene file,
 *  then in each directory of $SGRT_SCENE_PATH, then in the project's scenes/
 *  and ../shared/scenes (and scenes-extra) relative to the source tree. */
sgrt_status sgrt_scene_load(const char *path, const sgrt_load_options *options,
                            sgrt_scene **out);
/** Create a built-in scene by name: "cornell", "teapot-in-stadium",
 *  "random:N" and the others listed by sgrt_scene_builtin_names(). */
sgrt_status sgrt_scene_builtin(const char *name, sgrt_scene **out);
/** Comma-separated names of the built-in scenes, for help texts. */
const char *sgrt_scene_builtin_names(void);
/** Free a scene; NULL is a no-op. */
void sgrt_scene_destroy(sgrt_scene *scene);

/** Figures of a scene (sgrt info). */
typedef struct sgrt_scene_info {
    uint32_t num_triangles;    /**< triangles after fan triangulation */
    uint32_t num_vertices;     /**< vertex positions */
    uint32_t num_materials;    /**< materials (at least 1: the default) */
    uint32_t num_lights;       /**< point lights */
    uint32_t num_emissive;     /**< triangles with non-zero Ke */
    uint32_t num_degenerate;   /**< zero-area triangles (legal, counted) */
    uint32_t width, height;    /**< image size */
    float bounds_min[3];       /**< bounding box of all vertices used */
    float bounds_max[3];
    double load_seconds;       /**< wall time of parsing and validation */
    float eye[3], look_at[3], up[3]; /**< camera (scene file, framing camera or override) */
    float fov_deg;             /**< vertical field of view in degrees */
} sgrt_scene_info;

/** Fill *info for a scene. */
void sgrt_scene_get_info(const sgrt_scene *scene, sgrt_scene_info *info);
/** Copy the mesh out: num_vertices x 3 floats into vertices and
 *  num_triangles x 3 vertex indices into triangles (sgrt_scene_info's
 *  counts; either pointer may be NULL). Triangle i is the id hits report. */
void sgrt_scene_get_mesh(const sgrt_scene *scene, float *vertices, uint32_t *triangles);
/** Subdivide every triangle into n*n (midpoint-style regular split; the
 *  --subdivide of the command line, sgrt_load_options.subdivide of a load). */
sgrt_status sgrt_scene_subdivide(sgrt_scene *scene, uint32_t n);
/** Override the image size (0 keeps the scene's value). */
sgrt_status sgrt_scene_set_size(sgrt_scene *scene, uint32_t width, uint32_t height);
/** Override the camera: eye, look_at and up (NULL keeps the scene's value)
 *  and the vertical field of view in degrees (0 keeps it). The result gets
 *  the checks of a scene file's camera (finite, eye != look_at, up not
 *  parallel to the view direction, 0 < fov < 180); a refused camera leaves
 *  the scene unchanged. */
sgrt_status sgrt_scene_set_camera(sgrt_scene *scene, const float eye[3], const float look_at[3],
                                  const float up[3], float fov_deg);
/** Make a scene from arrays: num_vertices x 3 floats and num_triangles x 3
 *  vertex indices (copied). It gets the default material, a camera that
 *  frames it, one point light near the eye and the default image size, as a
 *  bare mesh does; indices out of range or non-finite coordinates are
 *  refused with a message naming the triangle or vertex. */
sgrt_status sgrt_scene_create(const float *vertices, uint32_t num_vertices, const uint32_t *triangles,
                              uint32_t num_triangles, sgrt_scene **out);

/* ---- OpenCL context ---------------------------------------------------- */
/** An OpenCL platform, device, context and queue, and the kernel cache. */
typedef struct sgrt_context sgrt_context;

/** Options for sgrt_context_create; NULL means defaults. */
typedef struct sgrt_context_options {
    const char *device;   /**< index ("1") or name substring; NULL: first GPU, else first CPU */
    const char *cache_dir; /**< kernel binary cache; NULL: $SGRT_CACHE_DIR, else
                                $XDG_CACHE_HOME/sgrt/kernels, else ~/.cache/sgrt/kernels */
    int no_cache;          /**< non-zero: never read or write the binary cache */
    int verbose;           /**< non-zero: print build options and buffers on stderr */
    int generic;           /**< non-zero: no specialisation: every shading feature and its
                                buffers, whatever the scene needs (the baseline of scripts/bench-specialise.sh) */
} sgrt_context_options;

/** Open a device. */
sgrt_status sgrt_context_create(const sgrt_context_options *options, sgrt_context **out);
/** Close a device; NULL is a no-op. */
void sgrt_context_destroy(sgrt_context *ctx);
/** Human-readable "device name (platform, driver version)". */
const char *sgrt_context_device_description(const sgrt_context *ctx);
/** Print every platform and device with its index to the given FILE*. */
sgrt_status sgrt_devices_print(void *file);
/** Number of OpenCL devices over all platforms (the indices of --device). */
sgrt_status sgrt_device_count(uint32_t *count);
/** The line sgrt_devices_print prints for device `index`, without the index
 *  and newline, into out (cap bytes, truncated, always terminated). */
sgrt_status sgrt_device_describe(uint32_t index, char *out, size_t cap);

/* ---- acceleration structures ------------------------------------------ */
/** Which structure: SGRT_ACCEL_* of layout.h. */
typedef uint32_t sgrt_accel_type;

/** Parse "brute", "sg", "sg-sah", ... into an accel type. */
sgrt_status sgrt_accel_type_parse(const char *name, sgrt_accel_type *out);
/** Name of an accel type ("sg-sah"); "?" if unknown. */
const char *sgrt_accel_type_name(sgrt_accel_type type);
/** Non-zero when this build of the library implements the accel. */
int sgrt_accel_type_available(sgrt_accel_type type);
/** The structure used when none is named (sgrt render, trace, bench): the
 *  fastest one, SGRT_ACCEL_BVH. SGRT_ACCEL_BRUTE stays the oracle. */
sgrt_accel_type sgrt_accel_type_default(void);

/** Build parameters; 0 fields take the structure's defaults (seed values). */
typedef struct sgrt_accel_params {
    uint32_t resolution;  /**< grid resolution (uniform) or maximum (SAH) */
    uint32_t max_depth;   /**< depth limit */
    uint32_t leaf_size;   /**< make a leaf at or below this many primitives */
    float cost_traversal; /**< T of the SAH */
    float cost_intersect; /**< I of the SAH */
    float big_threshold;  /**< LSG: relative extent above which a primitive stays inner */
    uint32_t threads;     /**< builder threads; 0: all cores */
    float split_budget;   /**< BVH: extra references spatial splits may create, as a
                               fraction of the triangles (0: default; < 0: none) */
} sgrt_accel_params;

/** A built structure over one scene. */
typedef struct sgrt_accel sgrt_accel;

/** Build a structure over the scene's triangles on the host. The scene must
 *  outlive the accel. */
sgrt_status sgrt_accel_build(const sgrt_scene *scene, sgrt_accel_type type,
                             const sgrt_accel_params *params, sgrt_accel **out);
/** Free a structure; NULL is a no-op. */
void sgrt_accel_destroy(sgrt_accel *accel);

/** Figures of a built structure (sgrt info, docs/design.md §6). */
typedef struct sgrt_accel_info {
    sgrt_accel_type type;
    sgrt_accel_params params;   /**< parameters actually used */
    uint64_t num_nodes, num_inner, num_leaves;
    uint32_t max_depth;         /**< deepest leaf */
    double mean_leaf_depth;
    uint64_t num_references;    /**< primitive references in leaves (and inner nodes) */
    uint64_t bytes_nodes, bytes_indices, bytes_planes; /**< traversal buffers */
    uint64_t bytes_triangles;   /**< triangle buffer, reported separately */
    uint64_t bytes_order;       /**< host-only map from the structure's triangle
                                     order to the scene's (0: scene order; never
                                     uploaded, not part of the memory figure) */
    double surface_area;        /**< sum of node box areas (seed appendix VI) */
    double sah_cost;            /**< SAH cost normalised by the root area */
    uint32_t stack_size;        /**< stack entries the traversal needs */
    double build_seconds;       /**< host build wall time */
} sgrt_accel_info;

/** Fill *info for a built structure. */
void sgrt_accel_get_info(const sgrt_accel *accel, sgrt_accel_info *info);

/* ---- tracing ----------------------------------------------------------- */
/** Trace rays on the device: closest hit, or any hit when occluded != 0
 *  (then a hit record holds some hit before tmax, a miss record otherwise). */
sgrt_status sgrt_trace(sgrt_context *ctx, const sgrt_accel *accel, const sgrt_ray *rays,
                       uint32_t count, int occluded, sgrt_hit *hits);

/** A structure uploaded to a device with its kernel built, for repeated
 *  tracing without uploading or building again (sgrt_trace does both on
 *  every call). The context and the accel must outlive it. */
typedef struct sgrt_tracer sgrt_tracer;

/** Options for sgrt_tracer_create; NULL means defaults (closest hit). */
typedef struct sgrt_tracer_options {
    int occluded; /**< non-zero: any hit (as sgrt_trace's occluded) */
    int counters; /**< non-zero: the statistics build (SGRT_FEATURE_STATS), which
                       fills sgrt_counters per ray; slower, for figures only */
} sgrt_tracer_options;

/** Upload the accel and its scene's triangles and build the kernel. Each
 *  sgrt_tracer_trace then wraps the caller's ray and hit arrays as device
 *  buffers (CL_MEM_USE_HOST_PTR, so that a CPU device need not copy them)
 *  when both are aligned to the device's CL_DEVICE_MEM_BASE_ADDR_ALIGN
 *  (4096 bytes always is), else copies them. */
sgrt_status sgrt_tracer_create(sgrt_context *ctx, const sgrt_accel *accel, const sgrt_tracer_options *options,
                               sgrt_tracer **out);
/** Trace count rays into hits (scene triangle ids, as sgrt_trace). counters:
 *  count records when the tracer was created with counters, else must be
 *  NULL. kernel_seconds (may be NULL): device time of the traversal kernel
 *  from profiling events (0 for the host-side Embree accel). */
sgrt_status sgrt_tracer_trace(sgrt_tracer *tracer, const sgrt_ray *rays, uint32_t count, sgrt_hit *hits,
                              sgrt_counters *counters, double *kernel_seconds);
/** Fill count ray records from separate arrays (numpy callers): origins and
 *  directions with a stride in floats from one ray to the next (3 for
 *  packed x, y, z; 0: the same for every ray), tmin and tmax likewise
 *  (1 or 0; NULL: 0 and +inf). */
void sgrt_rays_pack(uint32_t count, const float *origins, size_t origin_stride, const float *directions,
                    size_t direction_stride, const float *tmin, size_t tmin_stride, const float *tmax,
                    size_t tmax_stride, sgrt_ray *out);
/** Free a tracer and its device buffers; NULL is a no-op. */
void sgrt_tracer_destroy(sgrt_tracer *tracer);

/* ---- ray and hit files (docs/design.md §5) ----------------------------- */
/* .rays: "SGRAYS1\0", uint32 count, uint32 flags (0), count x 8 float32
 * (ox, oy, oz, tmin, dx, dy, dz, tmax); .hits: "SGHITS1\0", uint32 count,
 * uint32 flags (0), count x (float32 t, uint32 prim, float32 u, float32 v),
 * a miss being prim 0xFFFFFFFF with t = +inf; little-endian. Errors name
 * the file and the byte offset. */
/** Read a .rays file. Caller frees *rays. */
sgrt_status sgrt_rays_read(const char *path, sgrt_ray **rays, uint32_t *count);
/** Write a .rays file (temporary name, then rename). */
sgrt_status sgrt_rays_write(const char *path, const sgrt_ray *rays, uint32_t count);
/** Read a .hits file. Caller frees *hits. */
sgrt_status sgrt_hits_read(const char *path, sgrt_hit **hits, uint32_t *count);
/** Write a .hits file (temporary name, then rename). */
sgrt_status sgrt_hits_write(const char *path, const sgrt_hit *hits, uint32_t count);

/* ---- rendering --------------------------------------------------------- */
/** Render modes. */
typedef enum sgrt_render_mode {
    SGRT_MODE_RAYCAST = 0, /**< primary rays, shadow rays, Lambert (Whitted) */
    SGRT_MODE_PATHTRACE = 1 /**< path tracing with next-event estimation and MIS (docs/pathtrace.md) */
} sgrt_render_mode;

/** One row of the error against time of a path traced render with a
 *  reference (the columns of the CSV error log). */
typedef struct sgrt_error_row {
    uint32_t pass;    /**< passes done (1, 2, ...) */
    uint32_t spp;     /**< samples per pixel accumulated */
    double elapsed_s; /**< wall time of the passes so far */
    double kernel_s;  /**< device time of the passes so far */
    double rmse;      /**< RMSE against the reference */
    double rel_mse;   /**< relative MSE against the reference */
} sgrt_error_row;

/** Options for sgrt_render; NULL means defaults. */
typedef struct sgrt_render_options {
    sgrt_render_mode mode;
    uint32_t spp;       /**< samples per pixel (path tracing) */
    uint32_t bounces;   /**< path depth (path tracing) */
    uint32_t seed;      /**< random seed */
    int progress;       /**< non-zero: progress line on stderr for long work */
    double *kernel_seconds; /**< out, when not NULL: device time of the render's kernels */
    /* Path tracing (docs/pathtrace.md); zero / NULL fields keep the defaults. */
    volatile int *cancel;         /**< polled between passes: non-zero stops and returns what has accumulated */
    const struct sgrt_image *reference; /**< when not NULL: RMSE and relative MSE against it after each pass */
    const char *error_log;        /**< CSV path, one row per pass (needs reference); NULL: none */
    uint32_t pass_spp;            /**< samples per pixel per kernel launch (0: 1) */
    uint32_t *samples_done;       /**< out, when not NULL: samples per pixel accumulated (< spp after cancel) */
    uint64_t *nonfinite_samples;  /**< out, when not NULL: samples dropped for NaN or Inf (0 expected) */
    sgrt_error_row *error_rows;   /**< when not NULL (needs reference): one row per pass, at most error_rows_cap */
    uint32_t error_rows_cap;      /**< rows error_rows has room for (a pass beyond it gets no row) */
    uint32_t *error_rows_done;    /**< out (with error_rows): rows written */
} sgrt_render_options;

/** An RGBA float image, rows top to bottom. */
typedef struct sgrt_image {
    uint32_t width, height;
    float *rgba; /**< width * height * 4 floats */
} sgrt_image;

/** Allocate a zeroed image. */
sgrt_status sgrt_image_create(uint32_t width, uint32_t height, sgrt_image **out);
/** Free an image; NULL is a no-op. */
void sgrt_image_destroy(sgrt_image *image);
/** Write OpenEXR (half when half != 0, else float), to a temporary name then renamed. */
sgrt_status sgrt_image_write_exr(const sgrt_image *image, const char *path, int half);
/** Read an OpenEXR RGBA image (reference images). */
sgrt_status sgrt_image_read_exr(const char *path, sgrt_image **out);
/** Write a tone-mapped (clamp, sRGB) 8-bit PNG, to a temporary name then renamed. */
sgrt_status sgrt_image_write_png(const sgrt_image *image, const char *path);

/** Render the scene with the accel into a new image of the scene's size. */
sgrt_status sgrt_render(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                        const sgrt_render_options *options, sgrt_image **out);

/** Root mean square error over pixels and RGB: sqrt(mean((a - b)^2)); -1 on a size mismatch. */
double sgrt_image_rmse(const sgrt_image *a, const sgrt_image *b);
/** Relative MSE against a reference: mean over pixels and RGB of
 *  (x - r)^2 / (r^2 + 0.01); -1 on a size mismatch. */
double sgrt_image_rel_mse(const sgrt_image *a, const sgrt_image *ref);

/* ---- pieces of a render, for drivers that split one across processes ---- */
/** A rectangle of pixels: columns x .. x + width - 1, rows y .. y + height - 1. */
typedef struct sgrt_tile {
    uint32_t x, y, width, height;
} sgrt_tile;

/** Raycast (options->mode must be SGRT_MODE_RAYCAST) only the given tiles,
 *  each inside the image, into a new image of the scene's size whose other
 *  pixels are 0. A pixel's value does not depend on the tiles: the tiles of
 *  several calls that cover the image make sgrt_render's image. */
sgrt_status sgrt_render_tiles(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                              const sgrt_render_options *options, const sgrt_tile *tiles, uint32_t num_tiles,
                              sgrt_image **out);

/** A path tracing session: the scene on the device, the kernel and a device
 *  accumulation buffer of width x height float4 (xyz: sum of the sample
 *  radiances, w: samples dropped as NaN or Inf), zero at creation. It is
 *  what sgrt_render's path tracing runs on: that render adds passes of
 *  pass_spp samples (samples 0 .. P-1, then P .. 2P-1, ...) to the buffer,
 *  and its image is sgrt_accumulation_resolve of the sums. */
typedef struct sgrt_pathtracer sgrt_pathtracer;
/** Upload the scene and build the kernel; options gives seed and bounces
 *  (NULL: seed 0, 4 bounces; spp and pass_spp are not read). */
sgrt_status sgrt_pathtracer_create(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                   const sgrt_render_options *options, sgrt_pathtracer **out);
/** One launch: add samples first .. first + count - 1 of every pixel to the
 *  buffer (each work-item sums its samples in order, then adds the sum to
 *  its float4). count 0 is an empty launch (PoCL's first-launch work-group
 *  compile). kernel_seconds (may be NULL) gets the device time. */
sgrt_status sgrt_pathtracer_add(sgrt_pathtracer *pt, uint32_t first, uint32_t count, double *kernel_seconds);
/** Copy the buffer to sums (width * height * 4 floats). */
sgrt_status sgrt_pathtracer_read(sgrt_pathtracer *pt, float *sums);
/** Set the buffer to 0. */
sgrt_status sgrt_pathtracer_clear(sgrt_pathtracer *pt);
/** Free the session; NULL is a no-op. */
void sgrt_pathtracer_destroy(sgrt_pathtracer *pt);
/** sums (image->width * image->height * 4 floats, as sgrt_pathtracer_read
 *  gives) to the image: rgb = sum * (1.0f / samples) (0 when samples is 0),
 *  alpha 1; *dropped (may be NULL) gets the sum of the w channels. */
void sgrt_accumulation_resolve(const float *sums, uint32_t samples, sgrt_image *image, uint64_t *dropped);

#ifdef __cplusplus
}
#endif
#endif /* SGRT_SGRT_H */
