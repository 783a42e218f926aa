/* context.h — the OpenCL context behind sgrt_context (internal). */
#ifndef SGRT_HOST_CONTEXT_H
#define SGRT_HOST_CONTEXT_H

#include "cl/cl_error.h"
#include "sgrt/sgrt.h"

#define SGRT_PROGRAM_CACHE_SLOTS 16

/** One built program, remembered by its full key (source hash + options). */
typedef struct sgrt_program_slot {
    char *key;          /**< options + NUL + source hash, exact match */
    cl_program program;
} sgrt_program_slot;

struct sgrt_context {
    cl_platform_id platform;
    cl_device_id device;
    cl_context context;
    cl_command_queue queue;       /**< in-order, profiling enabled */
    char device_name[256];
    char platform_name[256];
    char driver_version[128];
    char device_version[128];
    char description[800];
    cl_ulong max_alloc;           /**< CL_DEVICE_MAX_MEM_ALLOC_SIZE */
    cl_ulong global_mem;          /**< CL_DEVICE_GLOBAL_MEM_SIZE */
    size_t max_work_group;        /**< CL_DEVICE_MAX_WORK_GROUP_SIZE */
    cl_device_type type;
    char cache_dir[1024];         /**< "" when caching is off */
    int verbose;
    int generic;                  /**< build every shading feature (no specialisation) */
    sgrt_program_slot programs[SGRT_PROGRAM_CACHE_SLOTS]; /**< in-process program cache */
    unsigned next_slot;
    double last_build_seconds;    /**< wall time of the last sgrt_program_get */
    int last_build_cached;        /**< 0 compiled, 1 from disk cache, 2 in-process */
};

/** Build (or fetch from the caches) the program of kernels/sgrt.cl with the
 *  given options. The returned program is owned by the context. */
sgrt_status sgrt_program_get(sgrt_context *ctx, const char *options, cl_program *out);

/** Expand the program source of an entry file (#include "..." resolved from
 *  the embedded kernel table, or from $SGRT_KERNEL_DIR when set). Caller frees. */
sgrt_status sgrt_program_source(const char *entry, char **out);

/** 64-bit FNV-1a of bytes, chained with `seed` (cache keys). */
uint64_t sgrt_hash64(const void *data, size_t bytes, uint64_t seed);

#endif
