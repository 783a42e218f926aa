/* program.c — program source assembly, build, and the kernel binary cache.
 *
 * Source: kernels/sgrt.cl with every #include "name" replaced by the named
 * file from the embedded table (cmake/embed_kernels.cmake), recursively;
 * headers carry include guards, so repeated expansion is harmless. With
 * SGRT_KERNEL_DIR set, files are read from that directory instead (kernel
 * development without rebuilding the library).
 *
 * Caches: (1) in-process, by exact options + source hash; (2) on disk, one
 * file per key in the cache directory (sgrt_context.cache_dir), holding the
 * full key text and the device binary. The key is the source hash (two
 * independent 64-bit FNV-1a), the build options, and the device, platform,
 * platform version and driver strings, so a driver update or rebuild or a
 * kernel change misses. Each entry carries the crc32 of its payload,
 * checked before the binary reaches the driver (a corrupt binary can crash
 * it). Files are written to a
 * temporary name, flushed (fsync), renamed, and the directory synced; a
 * damaged or mismatching entry is removed and rebuilt (said under
 * --verbose). Clear the cache with `rm -rf` of the directory
 * (`sgrt info --devices --verbose` prints it). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

#include "util/clock.h"
#include "cl/context.h"
#include "cl/kernel_sources.h"
#include "util/fault.h"

#define SGRT_INCLUDE_DEPTH_MAX 16
#define SGRT_CACHE_MAGIC "SGRTKB2"

uint64_t sgrt_hash64(const void *data, size_t bytes, uint64_t seed)
{
    const unsigned char *p = data;
    uint64_t h = 1469598103934665603ull ^ seed;
    for (size_t i = 0; i < bytes; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

/* ---- source ------------------------------------------------------------ */
typedef struct strbuf {
    char *data;
    size_t len, cap;
} strbuf;

static int sb_append(strbuf *sb, const char *s, size_t n)
{
    if (sb->len + n + 1 > sb->cap) {
        size_t cap = sb->cap ? sb->cap : 4096;
        while (cap < sb->len + n + 1)
            cap *= 2;
        char *p = sgrt_realloc(sb->data, cap, "kernel source");
        if (!p)
            return 0;
        sb->data = p;
        sb->cap = cap;
    }
    memcpy(sb->data + sb->len, s, n);
    sb->len += n;
    sb->data[sb->len] = '\0';
    return 1;
}

/* Contents of a kernel file, from SGRT_KERNEL_DIR or the embedded table.
 * *owned is set when the caller must free the result. */
static const char *find_file(const char *name, char **owned)
{
    const char *dir = getenv("SGRT_KERNEL_DIR");
    *owned = NULL;
    if (dir && *dir) {
        char path[2048];
        const char *base = strncmp(name, "sgrt/", 5) == 0 ? name + 5 : name;
        if (strncmp(name, "sgrt/", 5) == 0)
            snprintf(path, sizeof path, "%s/../include/sgrt/%s", dir, base);
        else
            snprintf(path, sizeof path, "%s/%s", dir, name);
        FILE *f = fopen(path, "rb");
        if (f) {
            strbuf sb = {0};
            char chunk[8192];
            size_t n;
            while ((n = fread(chunk, 1, sizeof chunk, f)) > 0)
                if (!sb_append(&sb, chunk, n))
                    break;
            fclose(f);
            if (sb.data) {
                *owned = sb.data;
                return sb.data;
            }
        }
    }
    for (const sgrt_kernel_source *k = sgrt_kernel_sources; k->name; ++k)
        if (strcmp(k->name, name) == 0)
            return k->text;
    return NULL;
}

/* An #include of a file that is not in the table stays as written: it may
 * sit in a branch the options disable (a structure not built into this
 * copy); the OpenCL compiler reports it if the branch is live. */
static int find_file_exists(const char *name)
{
    char *owned = NULL;
    const char *text = find_file(name, &owned);
    free(owned);
    return text != NULL;
}

static sgrt_status expand(strbuf *sb, const char *name, int depth)
{
    char *owned = NULL;
    const char *text = find_file(name, &owned);
    if (!text)
        return sgrt_fail(SGRT_ERR_IO, "kernel source '%s' not found (embedded table%s)", name,
                         getenv("SGRT_KERNEL_DIR") ? " and $SGRT_KERNEL_DIR" : "");
    if (depth > SGRT_INCLUDE_DEPTH_MAX) {
        free(owned);
        return sgrt_fail(SGRT_ERR_PARSE, "kernel include depth over %d at '%s' (include cycle?)",
                         SGRT_INCLUDE_DEPTH_MAX, name);
    }
    sgrt_status st = SGRT_OK;
    const char *line = text;
    unsigned lineno = 1;
    char marker[600];
    snprintf(marker, sizeof marker, "#line 1 \"%s\"\n", name);
    /* #line with a file name string is accepted by OpenCL C compilers. */
    if (!sb_append(sb, marker, strlen(marker)))
        st = SGRT_ERR_OUT_OF_MEMORY;
    while (st == SGRT_OK && *line) {
        const char *end = strchr(line, '\n');
        size_t n = end ? (size_t)(end - line) + 1 : strlen(line);
        const char *p = line;
        while (*p == ' ' || *p == '\t')
            ++p;
        char inc[256];
        if (strncmp(p, "#include \"", 10) == 0 && sscanf(p + 10, "%255[^\"]", inc) == 1 &&
            find_file_exists(inc)) {
            st = expand(sb, inc, depth + 1);
            snprintf(marker, sizeof marker, "#line %u \"%s\"\n", lineno + 1, name);
            if (st == SGRT_OK && !sb_append(sb, marker, strlen(marker)))
                st = SGRT_ERR_OUT_OF_MEMORY;
        } else if (!sb_append(sb, line, n)) {
            st = SGRT_ERR_OUT_OF_MEMORY;
        }
        line += n;
        ++lineno;
    }
    free(owned);
    return st;
}

sgrt_status sgrt_program_source(const char *entry, char **out)
{
    strbuf sb = {0};
    sgrt_status st = expand(&sb, entry, 0);
    if (st != SGRT_OK) {
        free(sb.data);
        return st;
    }
    *out = sb.data;
    return SGRT_OK;
}

/* ---- disk cache -------------------------------------------------------- */
/* Entry format (version 2): magic "SGRTKB2\0", uint32 key length (with the
 * NUL), the key, uint64 payload length, uint32 crc32 of the payload, the
 * payload; nothing after it. Version 1 entries (no checksum) fail the magic
 * and are rebuilt. */
static void make_dirs(const char *path)
{
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s", path);
    for (char *p = tmp + 1; *p; ++p)
        if (*p == '/') {
            *p = '\0';
            mkdir(tmp, 0755);
            *p = '/';
        }
    mkdir(tmp, 0755);
}

typedef enum cache_result { CACHE_MISS, CACHE_HIT, CACHE_BAD } cache_result;

/* On CACHE_BAD, *why says what was wrong (the entry is then removed). */
static cache_result cache_read(const char *path, const char *key, unsigned char **out, size_t *bytes,
                               const char **why)
{
    *out = NULL;
    if (sgrt_fault_hit(SGRT_FAULT_CACHE))
        return CACHE_MISS; /* as an unreadable entry */
    FILE *f = fopen(path, "rb");
    if (!f)
        return CACHE_MISS;
    char magic[8];
    uint32_t klen = 0, crc = 0;
    uint64_t blen = 0;
    unsigned char *bin = NULL;
    char *k = NULL;
    cache_result r = CACHE_BAD;
    *why = "not a version 2 entry";
    if (fread(magic, 1, 8, f) != 8 || memcmp(magic, SGRT_CACHE_MAGIC, 8) != 0)
        goto done;
    *why = "key differs (another program, device or driver)";
    if (fread(&klen, 4, 1, f) != 1 || klen != strlen(key) + 1)
        goto done;
    k = malloc(klen);
    if (!k) {
        r = CACHE_MISS;
        goto done;
    }
    if (fread(k, 1, klen, f) != klen || memcmp(k, key, klen) != 0)
        goto done;
    *why = "truncated";
    if (fread(&blen, 8, 1, f) != 1 || fread(&crc, 4, 1, f) != 1)
        goto done;
    *why = "bad payload length";
    if (blen == 0 || blen > (1u << 30))
        goto done;
    bin = malloc((size_t)blen);
    if (!bin) {
        r = CACHE_MISS;
        goto done;
    }
    *why = "truncated";
    if (fread(bin, 1, (size_t)blen, f) != (size_t)blen)
        goto done;
    *why = "data after the payload";
    if (fgetc(f) != EOF)
        goto done;
    *why = "payload checksum mismatch";
    if ((uint32_t)crc32(crc32(0L, Z_NULL, 0), bin, (uInt)blen) != crc)
        goto done;
    *bytes = (size_t)blen;
    *out = bin;
    bin = NULL;
    r = CACHE_HIT;
done:
    free(bin);
    free(k);
    fclose(f);
    return r;
}

static void sync_dir(const char *dir)
{
    int fd = open(dir, O_RDONLY | O_DIRECTORY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

/* Written to a temporary name unique to the process and call, flushed to
 * disk, renamed over the entry, and the directory synced: concurrent
 * writers of one entry each rename a complete file, the last one stays. */
static void cache_write(sgrt_context *ctx, const char *path, const char *key, const unsigned char *bin,
                        size_t bytes)
{
    static atomic_uint serial;
    char tmp[1300];
    make_dirs(ctx->cache_dir);
    snprintf(tmp, sizeof tmp, "%s.tmp-%ld-%u", path, (long)getpid(), atomic_fetch_add(&serial, 1));
    if (sgrt_fault_hit(SGRT_FAULT_CACHE)) {
        if (ctx->verbose)
            fprintf(stderr, "sgrt: kernel cache entry %s not written (injected failure)\n", path);
        return;
    }
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        /* the cache is an optimisation: a read-only location just means no caching */
        if (ctx->verbose)
            fprintf(stderr, "sgrt: kernel cache entry %s not written: %s: %s\n", path, tmp, strerror(errno));
        return;
    }
    uint32_t klen = (uint32_t)strlen(key) + 1;
    uint64_t blen = bytes;
    uint32_t crc = (uint32_t)crc32(crc32(0L, Z_NULL, 0), bin, (uInt)bytes);
    int ok = fwrite(SGRT_CACHE_MAGIC, 1, 8, f) == 8 && fwrite(&klen, 4, 1, f) == 1 &&
             fwrite(key, 1, klen, f) == klen && fwrite(&blen, 8, 1, f) == 1 && fwrite(&crc, 4, 1, f) == 1 &&
             fwrite(bin, 1, bytes, f) == bytes;
    ok = ok && fflush(f) == 0 && fsync(fileno(f)) == 0;
    int e = errno;
    ok = (fclose(f) == 0) && ok;
    if (ok && rename(tmp, path) == 0) {
        sync_dir(ctx->cache_dir);
        return;
    }
    e = errno ? errno : e;
    remove(tmp);
    if (ctx->verbose)
        fprintf(stderr, "sgrt: kernel cache entry %s not written: %s\n", path, strerror(e));
}

/* ---- build ------------------------------------------------------------- */
static sgrt_status build_failure(sgrt_context *ctx, cl_program program, cl_int rc, const char *options)
{
    size_t len = 0;
    clGetProgramBuildInfo(program, ctx->device, CL_PROGRAM_BUILD_LOG, 0, NULL, &len);
    char *log = malloc(len + 1);
    if (log) {
        log[0] = '\0';
        clGetProgramBuildInfo(program, ctx->device, CL_PROGRAM_BUILD_LOG, len, log, NULL);
        log[len] = '\0';
    }
    /* The log can be long: print it whole on stderr, keep its head in the message. */
    fprintf(stderr, "sgrt: kernel build failed (%s) with options:\n  %s\nbuild log:\n%s\n",
            sgrt_cl_error_name(rc), options, log ? log : "(unavailable)");
    sgrt_status st = sgrt_fail(SGRT_ERR_KERNEL_BUILD, "clBuildProgram failed with %s; options: %s; log: %.1200s",
                               sgrt_cl_error_name(rc), options, log ? log : "(unavailable)");
    free(log);
    return st;
}

sgrt_status sgrt_program_get(sgrt_context *ctx, const char *options, cl_program *out)
{
    double t0 = sgrt_clock_seconds();
    char *source = NULL, *key = NULL;
    unsigned char *bin = NULL;
    cl_program program = NULL;
    sgrt_status st = sgrt_program_source("sgrt.cl", &source);
    if (st != SGRT_OK)
        return st;
    size_t srclen = strlen(source);
    uint64_t h1 = sgrt_hash64(source, srclen, 0), h2 = sgrt_hash64(source, srclen, 0x5bd1e995u);
    /* The platform version string names the driver's build (PoCL: its
     * version, LLVM version and build flags), which the driver version alone
     * may not: a binary from another build of the driver is another key. */
    char platform_version[512] = "";
    if (clGetPlatformInfo(ctx->platform, CL_PLATFORM_VERSION, sizeof platform_version, platform_version, NULL) !=
        CL_SUCCESS)
        platform_version[0] = '\0';
    platform_version[sizeof platform_version - 1] = '\0';
    size_t klen = strlen(options) + strlen(ctx->description) + strlen(platform_version) + 128;
    key = sgrt_malloc(klen, "kernel cache key");
    if (!key) {
        free(source);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    snprintf(key, klen, "src=%016llx%016llx;dev=%s;plat=%s;opt=%s", (unsigned long long)h1, (unsigned long long)h2,
             ctx->description, platform_version, options);
    for (unsigned i = 0; i < SGRT_PROGRAM_CACHE_SLOTS; ++i)
        if (ctx->programs[i].key && strcmp(ctx->programs[i].key, key) == 0) {
            *out = ctx->programs[i].program;
            ctx->last_build_seconds = sgrt_clock_seconds() - t0;
            ctx->last_build_cached = 2;
            free(source);
            free(key);
            return SGRT_OK;
        }
    if (ctx->verbose)
        fprintf(stderr, "sgrt: kernel build options: %s\n", options);

    cl_int err = CL_SUCCESS, rc;
    char path[1300] = "";
    size_t bytes = 0;
    if (ctx->cache_dir[0]) {
        uint64_t hk = sgrt_hash64(key, strlen(key), 0);
        snprintf(path, sizeof path, "%s/%016llx.bin", ctx->cache_dir, (unsigned long long)hk);
        const char *why = "";
        if (cache_read(path, key, &bin, &bytes, &why) == CACHE_BAD) {
            remove(path);
            if (ctx->verbose)
                fprintf(stderr, "sgrt: kernel cache entry %s rejected (%s): removed, rebuilding from source\n", path,
                        why);
        }
    }
    if (bin) {
        const unsigned char *bins[1] = {bin};
        cl_int bin_status = CL_SUCCESS;
        program = clCreateProgramWithBinary(ctx->context, 1, &ctx->device, &bytes, bins, &bin_status, &err);
        if (err == CL_SUCCESS && bin_status == CL_SUCCESS &&
            SGRT_CL_FAULT(SGRT_FAULT_CL_BUILD, clBuildProgram(program, 1, &ctx->device, options, NULL, NULL)) ==
                CL_SUCCESS) {
            ctx->last_build_cached = 1;
            goto have_program;
        }
        if (program)
            clReleaseProgram(program);
        program = NULL;
        free(bin);
        bin = NULL;
        remove(path);
        if (ctx->verbose)
            fprintf(stderr, "sgrt: kernel cache entry %s refused by the driver: removed, rebuilding from source\n",
                    path);
    }
    {
        const char *srcs[1] = {source};
        program = sgrt_fault_hit(SGRT_FAULT_CL_BUILD)
                      ? (err = CL_OUT_OF_HOST_MEMORY, NULL)
                      : clCreateProgramWithSource(ctx->context, 1, srcs, &srclen, &err);
        SGRT_CL_TRY_ERR(err, "clCreateProgramWithSource", st, fail);
        rc = SGRT_CL_FAULT(SGRT_FAULT_CL_BUILD, clBuildProgram(program, 1, &ctx->device, options, NULL, NULL));
        if (rc != CL_SUCCESS) {
            st = build_failure(ctx, program, rc, options);
            goto fail;
        }
        ctx->last_build_cached = 0;
        if (path[0]) {
            size_t size = 0;
            if (clGetProgramInfo(program, CL_PROGRAM_BINARY_SIZES, sizeof size, &size, NULL) == CL_SUCCESS &&
                size > 0 && (bin = malloc(size)) != NULL) {
                unsigned char *ptrs[1] = {bin};
                if (clGetProgramInfo(program, CL_PROGRAM_BINARIES, sizeof ptrs, ptrs, NULL) == CL_SUCCESS)
                    cache_write(ctx, path, key, bin, size);
            }
        }
    }
have_program : {
    sgrt_program_slot *slot = &ctx->programs[ctx->next_slot++ % SGRT_PROGRAM_CACHE_SLOTS];
    if (slot->program)
        clReleaseProgram(slot->program);
    free(slot->key);
    slot->program = program;
    slot->key = key;
    key = NULL;
    *out = program;
    program = NULL;
    st = SGRT_OK;
}
    ctx->last_build_seconds = sgrt_clock_seconds() - t0;
    if (ctx->verbose)
        fprintf(stderr, "sgrt: kernel program %s in %.3f s\n",
                ctx->last_build_cached ? "loaded from the binary cache" : "compiled", ctx->last_build_seconds);
fail:
    if (program)
        clReleaseProgram(program);
    free(bin);
    free(key);
    free(source);
    return st;
}
