/*
 * bench.h — public API of libsgrt's benchmark harness (`sgrt bench`,
 * docs/design.md §6): construction time over several builds, the ray sets
 * every structure traces, an oracle check before any timing, kernel time
 * (median of runs after a warm-up, with min and max), counters from a
 * statistics build, the program and upload figures of each configuration,
 * and one record per configuration written as a table row or as JSON.
 * Also the structure figures `sgrt info` prints beyond sgrt_accel_info.
 *
 * Conventions as sgrt.h: opaque handles with create/destroy pairs
 * (destroy(NULL) is a no-op), sgrt_status returns, the message of a failure
 * in sgrt_last_error().
 */
#ifndef SGRT_BENCH_H
#define SGRT_BENCH_H

#include "sgrt/sgrt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- figures ----------------------------------------------------------- */
/** FNV-1a (64 bits) over the scene's vertex coordinates and triangle
 *  indices as stored: the checksum every report names its scene by. */
uint64_t sgrt_bench_scene_checksum(const sgrt_scene *scene);

/** Figures of an LSG or LSG-SAH beyond sgrt_accel_info (docs/lsg.md). */
typedef struct sgrt_lsg_info {
    uint64_t inner_prims;      /**< big primitives kept at inner nodes */
    uint64_t inner_with_prims; /**< inner nodes that keep some */
    uint64_t loose_children;   /**< non-empty children the widening is taken over */
    double loose_mean;         /**< mean loose widening (below + above) / slab width */
    double loose_max;          /**< its maximum */
} sgrt_lsg_info;

/** Fill *info for an LSG or LSG-SAH; SGRT_ERR_UNSUPPORTED for any other
 *  structure (or one built without these figures). */
sgrt_status sgrt_accel_get_lsg_info(const sgrt_accel *accel, sgrt_lsg_info *info);

/** Figures of an ILSG (sgrt info): its size classes, largest first. */
typedef struct sgrt_ilsg_info {
    uint32_t classes;          /**< class records in the header */
    double size_ref;           /**< upper size bound of the smallest class */
    double ratio;              /**< size ratio of consecutive classes (at least --big) */
    uint32_t count[8];         /**< triangles per class, in traversal order */
    uint32_t depth[8];         /**< inner levels of each class tree */
    float reach[8][3];         /**< stored reach per class and axis */
    float extent[8][3];        /**< midpoint box extent per class and axis */
    uint64_t records;          /**< ILSG-Q: node record slots (0 for the ILSG) */
    double area_pure;          /**< ILSG-Q: summed area of the children's ILSG loose boxes / of their tight boxes */
    double area_q8;            /**< ILSG-Q: the same for the stored 8-bit decoded boxes */
    double area_q16;           /**< ILSG-Q: the same for 16-bit codes (computed, not stored) */
} sgrt_ilsg_info;

/** Fill *info for an ILSG or ILSG-Q; SGRT_ERR_UNSUPPORTED for any other structure. */
sgrt_status sgrt_accel_get_ilsg_info(const sgrt_accel *accel, sgrt_ilsg_info *info);

/** Median of n values (sorts them in place); NaN when n is 0. */
double sgrt_bench_median(double *values, uint32_t n);

/* ---- construction ------------------------------------------------------ */
/** Build the structure `builds` times (at most 64; 0 counts as 1) and keep
 *  the last; *median_seconds is the median of their build times. *out is
 *  NULL on failure. */
sgrt_status sgrt_bench_build(const sgrt_scene *scene, sgrt_accel_type type, const sgrt_accel_params *params,
                             uint32_t builds, sgrt_accel **out, double *median_seconds);

/* ---- ray sets ---------------------------------------------------------- */
/** The ray sets of a run, each with the oracle's answers on a sample of it
 *  (made once, at the first check, and compared with every structure). */
typedef struct sgrt_bench_rays sgrt_bench_rays;

/** Options for sgrt_bench_rays_create; NULL means defaults. */
typedef struct sgrt_bench_rays_options {
    const char *modes;     /**< comma-separated list; primary, shadow and diffuse make a set each,
                                in that order (other names are ignored here); NULL: "primary" */
    const char *rays_path; /**< a .rays file: one set, mode "file", instead of the generated ones */
    int occluded;          /**< with rays_path: any hit */
    uint32_t check;        /**< rays of each set compared with the oracle (0: none) */
} sgrt_bench_rays_options;

/** Make the ray sets: camera rays at the scene's size (4x4 tiles in Morton
 *  order), shadow rays to every point light and one diffuse bounce from
 *  the primary hits of `reference` (so every structure traces the very
 *  same rays), or the rays of a file. */
sgrt_status sgrt_bench_rays_create(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *reference,
                                   const sgrt_bench_rays_options *options, sgrt_bench_rays **out);
/** Number of sets. */
uint32_t sgrt_bench_rays_sets(const sgrt_bench_rays *rays);
/** Mode name of set i ("primary", "shadow", "diffuse", "file"). */
const char *sgrt_bench_rays_mode(const sgrt_bench_rays *rays, uint32_t set);
/** Rays in set i. */
uint32_t sgrt_bench_rays_count(const sgrt_bench_rays *rays, uint32_t set);
/** Rays of set i the oracle answered (0 until its first check). */
uint32_t sgrt_bench_rays_checked(const sgrt_bench_rays *rays, uint32_t set);
/** Free the sets; NULL is a no-op. */
void sgrt_bench_rays_destroy(sgrt_bench_rays *rays);

/* ---- measurements ------------------------------------------------------ */
/** Timing of one kernel over one ray set (or of one render). */
typedef struct sgrt_bench_timing {
    uint32_t runs;           /**< timed runs */
    double median, min, max; /**< seconds: device time of the kernel (host wall time for Embree) */
} sgrt_bench_timing;

/** Counter totals over a ray set (from a statistics build, never a timed one). */
typedef struct sgrt_bench_counters {
    uint64_t pit;         /**< primitive (triangle) intersection tests */
    uint64_t tin, tln;    /**< inner nodes and leaves traversed */
    uint64_t push, pop;   /**< stack pushes and pops */
    uint64_t stack_bytes; /**< bytes pushed plus bytes popped */
    uint64_t node_bytes;  /**< bytes of node data read */
    uint64_t exact;       /**< triangle tests re-evaluated exactly (kernels/intersect.h) */
} sgrt_bench_counters;

/** Where a configuration's program came from. */
typedef enum sgrt_bench_cache {
    SGRT_BENCH_COMPILED = 0,     /**< built from source */
    SGRT_BENCH_DISK_CACHE = 1,   /**< the binary cache on disk */
    SGRT_BENCH_PROCESS_CACHE = 2 /**< the in-process cache */
} sgrt_bench_cache;

/** Capacity of sgrt_bench_program.options. */
#define SGRT_BENCH_OPTIONS_MAX 1536

/** The program and uploads of one configuration (docs/specialisation.md). */
typedef struct sgrt_bench_program {
    double build_seconds;                 /**< wall time of getting the program (build or cache) */
    sgrt_bench_cache cached;              /**< where it came from */
    uint64_t uploaded_bytes;              /**< bytes of the buffers uploaded */
    char options[SGRT_BENCH_OPTIONS_MAX]; /**< its build options; "" when there is no device program */
} sgrt_bench_program;

/** One structure ready to trace one ray set: its uploads and program for
 *  that set (closest or any hit), or Embree on the host. */
typedef struct sgrt_bench_target sgrt_bench_target;

/** Upload the structure and build its program for set `set` of rays. The
 *  context, accel and rays must outlive the target. */
sgrt_status sgrt_bench_target_create(sgrt_context *ctx, const sgrt_accel *accel, sgrt_bench_rays *rays, uint32_t set,
                                     sgrt_bench_target **out);
/** The target's program figures (zeros and "" for Embree). */
void sgrt_bench_target_program(const sgrt_bench_target *target, sgrt_bench_program *out);
/** One untimed trace of the set (packet: the packet kernel), then its hits
 *  against the oracle's on the sample (the oracle runs at the set's first
 *  check). *bad gets the number of disagreements, the first described in
 *  first (cap bytes). SGRT_ERR_UNSUPPORTED: the structure has no packet
 *  kernel; another error: tracing or the oracle failed (not a disagreement). */
sgrt_status sgrt_bench_target_check(sgrt_bench_target *target, int packet, uint32_t *bad, char *first, size_t cap);
/** Trace the set warmup + runs times (runs 0 counts as 1) and report the
 *  median, min and max of the timed runs. */
sgrt_status sgrt_bench_target_time(sgrt_bench_target *target, int packet, uint32_t warmup, uint32_t runs,
                                   sgrt_bench_timing *out);
/** Counter totals of the set from a statistics build (uploaded and built
 *  for this call); SGRT_ERR_UNSUPPORTED for Embree. */
sgrt_status sgrt_bench_target_count(sgrt_bench_target *target, int packet, sgrt_bench_counters *out);
/** Free a target; NULL is a no-op. */
void sgrt_bench_target_destroy(sgrt_bench_target *target);

/** The program and uploads a render of the scene with the accel uses (the
 *  scene's shading features): uploads them and builds (or fetches) the
 *  program, then releases them. */
sgrt_status sgrt_bench_render_program(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                      sgrt_bench_program *out);
/** Render warmup + runs times (runs 0 counts as 1, at most 64 timed) and
 *  report the median, min and max device time of the render's kernels
 *  (sgrt_render_options.kernel_seconds); a failed render's status is returned. */
sgrt_status sgrt_bench_render_time(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                   const sgrt_render_options *options, uint32_t warmup, uint32_t runs,
                                   sgrt_bench_timing *out);

/* ---- records ----------------------------------------------------------- */
/** One configuration's figures: a row of the table and a JSON record (the
 *  keys of docs/design.md §6). Strings are borrowed. */
typedef struct sgrt_bench_record {
    const char *scene;           /**< the scene as named on the command line */
    uint64_t scene_checksum;     /**< sgrt_bench_scene_checksum */
    uint32_t triangles, width, height; /**< the scene's triangles and image size (the ray sets' size) */
    const char *device;          /**< sgrt_context_device_description */
    const char *date;            /**< UTC, ISO 8601 */
    int generic;                 /**< unspecialised kernels and uploads */
    sgrt_accel_info accel;       /**< the structure: type, parameters, memory, nodes, SAH */
    double build_s_median;       /**< median construction time */
    uint32_t builds;             /**< builds it is the median of */
    const char *mode;            /**< ray set or render mode */
    const char *kernel;          /**< "single", "packet", "packet16" (Embree) or "render" */
    uint32_t rays;               /**< rays traced (render: camera samples) */
    const char *verdict;         /**< "ok" or "WRONG" (the oracle disagreed: no figure) */
    uint32_t checked_rays;       /**< rays compared with the oracle */
    int have_timing;             /**< the timing figures exist (verdict ok, timed) */
    sgrt_bench_timing timing;    /**< kernel seconds */
    uint32_t warmup;             /**< untimed runs before timing */
    double mrays_per_s;          /**< rays / median, in millions per second */
    int have_counters;           /**< the counters exist (--stats, and the timing figures exist) */
    sgrt_bench_counters counters; /**< totals of the statistics build */
    double kernel_build_s;       /**< sgrt_bench_program.build_seconds */
    sgrt_bench_cache kernel_from_cache; /**< sgrt_bench_program.cached */
    uint64_t uploaded_bytes;     /**< sgrt_bench_program.uploaded_bytes */
    const char *build_options;   /**< "" when there is no device program */
} sgrt_bench_record;

/** Print the table's head for the scene and device of `r` (FILE *file):
 *  two comment lines and the column names. */
void sgrt_bench_table_head(void *file, const sgrt_bench_record *r);
/** Print r as a table row (and its counters line when it has counters). */
void sgrt_bench_table_row(void *file, const sgrt_bench_record *r);

/** A JSON file of records: an array, one record per line, written to a
 *  temporary beside the target and renamed over it only when kept. */
typedef struct sgrt_bench_json sgrt_bench_json;

/** Start the JSON records at path. */
sgrt_status sgrt_bench_json_open(const char *path, sgrt_bench_json **out);
/** Append one record. */
sgrt_status sgrt_bench_json_write(sgrt_bench_json *json, const sgrt_bench_record *r);
/** Finish and free: with keep, the array is completed, flushed and renamed
 *  over the target (an error, or an earlier failed write, keeps the old
 *  file); without, the temporary is removed. NULL is a no-op. */
sgrt_status sgrt_bench_json_close(sgrt_bench_json *json, int keep);

#ifdef __cplusplus
}
#endif
#endif /* SGRT_BENCH_H */
