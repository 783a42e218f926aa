/* context.c — platform and device choice, context and queue.
 * --device takes an index into the list of `sgrt info --devices` or a
 * case-insensitive substring of "platform / device"; the default is the
 * first GPU, else the first CPU, else the first device. */
#define _POSIX_C_SOURCE 200809L
#include "cl/context.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define SGRT_MAX_PLATFORMS 16
#define SGRT_MAX_DEVICES 64

typedef struct device_entry {
    cl_platform_id platform;
    cl_device_id device;
    cl_device_type type;
    char label[600]; /**< "platform / device" */
} device_entry;

static sgrt_status list_devices(device_entry *out, unsigned *count)
{
    cl_platform_id platforms[SGRT_MAX_PLATFORMS];
    cl_uint np = 0;
    cl_int rc = clGetPlatformIDs(SGRT_MAX_PLATFORMS, platforms, &np);
    *count = 0;
    if (rc == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */ || (rc == CL_SUCCESS && np == 0))
        return sgrt_fail(SGRT_ERR_NO_DEVICE,
                         "no OpenCL platform found (is an ICD such as pocl-opencl-icd installed? "
                         "/etc/OpenCL/vendors lists them)");
    if (rc != CL_SUCCESS)
        return sgrt_cl_fail(rc, "clGetPlatformIDs", __FILE__, __LINE__);
    if (np > SGRT_MAX_PLATFORMS)
        np = SGRT_MAX_PLATFORMS;
    for (cl_uint p = 0; p < np; ++p) {
        cl_device_id devs[SGRT_MAX_DEVICES];
        cl_uint nd = 0;
        if (clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, SGRT_MAX_DEVICES, devs, &nd) != CL_SUCCESS)
            continue;
        char pname[256] = "";
        clGetPlatformInfo(platforms[p], CL_PLATFORM_NAME, sizeof pname, pname, NULL);
        for (cl_uint d = 0; d < nd && d < SGRT_MAX_DEVICES && *count < SGRT_MAX_DEVICES; ++d) {
            device_entry *e = &out[(*count)++];
            char dname[256] = "";
            e->platform = platforms[p];
            e->device = devs[d];
            clGetDeviceInfo(devs[d], CL_DEVICE_NAME, sizeof dname, dname, NULL);
            clGetDeviceInfo(devs[d], CL_DEVICE_TYPE, sizeof e->type, &e->type, NULL);
            snprintf(e->label, sizeof e->label, "%s / %s", pname, dname);
        }
    }
    if (*count == 0)
        return sgrt_fail(SGRT_ERR_NO_DEVICE, "no OpenCL device found on %u platform(s)", (unsigned)np);
    return SGRT_OK;
}

static int contains_icase(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    for (; *hay; ++hay) {
        size_t i = 0;
        while (i < n && hay[i] && tolower((unsigned char)hay[i]) == tolower((unsigned char)needle[i]))
            ++i;
        if (i == n)
            return 1;
    }
    return n == 0;
}

static const char *type_name(cl_device_type t)
{
    if (t & CL_DEVICE_TYPE_GPU)
        return "GPU";
    if (t & CL_DEVICE_TYPE_CPU)
        return "CPU";
    if (t & CL_DEVICE_TYPE_ACCELERATOR)
        return "accelerator";
    return "other";
}

static void describe(const device_entry *e, char *out, size_t cap)
{
    char version[128] = "", driver[128] = "";
    cl_uint units = 0;
    cl_ulong mem = 0;
    clGetDeviceInfo(e->device, CL_DEVICE_VERSION, sizeof version, version, NULL);
    clGetDeviceInfo(e->device, CL_DRIVER_VERSION, sizeof driver, driver, NULL);
    clGetDeviceInfo(e->device, CL_DEVICE_MAX_COMPUTE_UNITS, sizeof units, &units, NULL);
    clGetDeviceInfo(e->device, CL_DEVICE_GLOBAL_MEM_SIZE, sizeof mem, &mem, NULL);
    snprintf(out, cap, "%s [%s] %s, driver %s, %u compute units, %.1f GiB", e->label, type_name(e->type), version,
             driver, units, (double)mem / (1024.0 * 1024.0 * 1024.0));
}

sgrt_status sgrt_devices_print(void *file)
{
    FILE *f = file ? (FILE *)file : stdout;
    device_entry devs[SGRT_MAX_DEVICES];
    unsigned n = 0;
    sgrt_status st = list_devices(devs, &n);
    if (st != SGRT_OK)
        return st;
    for (unsigned i = 0; i < n; ++i) {
        char line[1024];
        describe(&devs[i], line, sizeof line);
        fprintf(f, "%u: %s\n", i, line);
    }
    return SGRT_OK;
}

sgrt_status sgrt_device_count(uint32_t *count)
{
    if (!count)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_device_count: count is NULL");
    device_entry devs[SGRT_MAX_DEVICES];
    unsigned n = 0;
    sgrt_status st = list_devices(devs, &n);
    *count = st == SGRT_OK ? n : 0;
    return st;
}

sgrt_status sgrt_device_describe(uint32_t index, char *out, size_t cap)
{
    if (!out || !cap)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_device_describe: no output buffer");
    out[0] = '\0';
    device_entry devs[SGRT_MAX_DEVICES];
    unsigned n = 0;
    sgrt_status st = list_devices(devs, &n);
    if (st != SGRT_OK)
        return st;
    if (index >= n)
        return sgrt_fail(SGRT_ERR_NO_DEVICE, "device %u: only %u device(s), indices 0..%u", index, n, n - 1);
    describe(&devs[index], out, cap);
    return SGRT_OK;
}

static sgrt_status choose(const char *want, const device_entry *devs, unsigned n, unsigned *pick)
{
    if (want && *want) {
        char *end = NULL;
        unsigned long idx = strtoul(want, &end, 10);
        if (end && *end == '\0' && end != want) {
            if (idx >= n)
                return sgrt_fail(SGRT_ERR_NO_DEVICE, "--device %s: only %u device(s), indices 0..%u", want,
                                 n, n - 1);
            *pick = (unsigned)idx;
            return SGRT_OK;
        }
        for (unsigned i = 0; i < n; ++i)
            if (contains_icase(devs[i].label, want)) {
                *pick = i;
                return SGRT_OK;
            }
        return sgrt_fail(SGRT_ERR_NO_DEVICE, "--device '%s' matches none of the %u device(s) (sgrt info --devices)",
                         want, n);
    }
    for (unsigned i = 0; i < n; ++i)
        if (devs[i].type & CL_DEVICE_TYPE_GPU) {
            *pick = i;
            return SGRT_OK;
        }
    for (unsigned i = 0; i < n; ++i)
        if (devs[i].type & CL_DEVICE_TYPE_CPU) {
            *pick = i;
            return SGRT_OK;
        }
    *pick = 0;
    return SGRT_OK;
}

static void default_cache_dir(const sgrt_context_options *opt, char *out, size_t cap)
{
    const char *env = getenv("SGRT_CACHE_DIR");
    const char *xdg = getenv("XDG_CACHE_HOME");
    const char *home = getenv("HOME");
    out[0] = '\0';
    if (opt->no_cache || getenv("SGRT_NO_CACHE"))
        return;
    if (opt->cache_dir)
        snprintf(out, cap, "%s", opt->cache_dir);
    else if (env && *env)
        snprintf(out, cap, "%s", env);
    else if (xdg && *xdg)
        snprintf(out, cap, "%s/sgrt/kernels", xdg);
    else if (home && *home)
        snprintf(out, cap, "%s/.cache/sgrt/kernels", home);
}

sgrt_status sgrt_context_create(const sgrt_context_options *options, sgrt_context **out)
{
    sgrt_context_options defaults = {0};
    const sgrt_context_options *opt = options ? options : &defaults;
    device_entry devs[SGRT_MAX_DEVICES];
    unsigned n = 0, pick = 0;
    sgrt_status st;
    cl_int err = CL_SUCCESS;
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_context_create: out is NULL");
    *out = NULL;
    if ((st = list_devices(devs, &n)) != SGRT_OK || (st = choose(opt->device, devs, n, &pick)) != SGRT_OK)
        return st;
    sgrt_context *ctx = sgrt_calloc(1, sizeof *ctx, "OpenCL context");
    if (!ctx)
        return SGRT_ERR_OUT_OF_MEMORY;
    ctx->platform = devs[pick].platform;
    ctx->device = devs[pick].device;
    ctx->type = devs[pick].type;
    ctx->verbose = opt->verbose;
    ctx->generic = opt->generic;
    clGetDeviceInfo(ctx->device, CL_DEVICE_NAME, sizeof ctx->device_name, ctx->device_name, NULL);
    clGetPlatformInfo(ctx->platform, CL_PLATFORM_NAME, sizeof ctx->platform_name, ctx->platform_name, NULL);
    clGetDeviceInfo(ctx->device, CL_DRIVER_VERSION, sizeof ctx->driver_version, ctx->driver_version, NULL);
    clGetDeviceInfo(ctx->device, CL_DEVICE_VERSION, sizeof ctx->device_version, ctx->device_version, NULL);
    clGetDeviceInfo(ctx->device, CL_DEVICE_MAX_MEM_ALLOC_SIZE, sizeof ctx->max_alloc, &ctx->max_alloc, NULL);
    clGetDeviceInfo(ctx->device, CL_DEVICE_GLOBAL_MEM_SIZE, sizeof ctx->global_mem, &ctx->global_mem, NULL);
    clGetDeviceInfo(ctx->device, CL_DEVICE_MAX_WORK_GROUP_SIZE, sizeof ctx->max_work_group,
                    &ctx->max_work_group, NULL);
    snprintf(ctx->description, sizeof ctx->description, "%s (%s, %s, driver %s)", ctx->device_name,
             ctx->platform_name, ctx->device_version, ctx->driver_version);
    cl_context_properties props[] = {CL_CONTEXT_PLATFORM, (cl_context_properties)ctx->platform, 0};
    ctx->context = clCreateContext(props, 1, &ctx->device, NULL, NULL, &err);
    SGRT_CL_TRY_ERR(err, "clCreateContext", st, fail);
    ctx->queue = clCreateCommandQueue(ctx->context, ctx->device, CL_QUEUE_PROFILING_ENABLE, &err);
    SGRT_CL_TRY_ERR(err, "clCreateCommandQueue", st, fail);
    default_cache_dir(opt, ctx->cache_dir, sizeof ctx->cache_dir);
    if (ctx->verbose)
        fprintf(stderr, "sgrt: device %u: %s\nsgrt: kernel cache %s\n", pick, ctx->description,
                ctx->cache_dir[0] ? ctx->cache_dir : "(off)");
    *out = ctx;
    return SGRT_OK;
fail:
    sgrt_context_destroy(ctx);
    return st;
}

void sgrt_context_destroy(sgrt_context *ctx)
{
    if (!ctx)
        return;
    for (unsigned i = 0; i < SGRT_PROGRAM_CACHE_SLOTS; ++i) {
        if (ctx->programs[i].program)
            clReleaseProgram(ctx->programs[i].program);
        free(ctx->programs[i].key);
    }
    if (ctx->queue)
        clReleaseCommandQueue(ctx->queue);
    if (ctx->context)
        clReleaseContext(ctx->context);
    free(ctx);
}

const char *sgrt_context_device_description(const sgrt_context *ctx)
{
    return ctx ? ctx->description : "";
}
