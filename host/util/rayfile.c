/* rayfile.c — reading and writing .rays and .hits (docs/design.md §5). The host
 * is little-endian x86/ARM here; records are copied field by field through
 * explicit little-endian decoding so that the format does not depend on it. */
#define _POSIX_C_SOURCE 200809L
#include "util/rayfile.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "util/error.h"
#include "util/fault.h"

#define RAYS_MAGIC "SGRAYS1"
#define HITS_MAGIC "SGHITS1"
#define HEADER_BYTES 16u

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static float lef(const unsigned char *p)
{
    uint32_t u = le32(p);
    float f;
    memcpy(&f, &u, 4);
    return f;
}

static void put32(unsigned char *p, uint32_t u)
{
    p[0] = (unsigned char)u;
    p[1] = (unsigned char)(u >> 8);
    p[2] = (unsigned char)(u >> 16);
    p[3] = (unsigned char)(u >> 24);
}

static sgrt_status read_all(const char *path, unsigned char **data, size_t *bytes)
{
    FILE *f = sgrt_fopen(path, "rb");
    if (!f)
        return sgrt_fail(SGRT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, len = 0;
    unsigned char *buf = sgrt_malloc(cap, path);
    if (!buf) {
        fclose(f);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    for (;;) {
        if (len == cap) {
            unsigned char *nb = sgrt_realloc(buf, cap * 2, path);
            if (!nb) {
                free(buf);
                fclose(f);
                return SGRT_ERR_OUT_OF_MEMORY;
            }
            buf = nb;
            cap *= 2;
        }
        size_t n = sgrt_fread(buf + len, 1, cap - len, f);
        len += n;
        if (n == 0)
            break;
    }
    int bad = sgrt_ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return sgrt_fail(SGRT_ERR_IO, "%s: read error", path);
    }
    *data = buf;
    *bytes = len;
    return SGRT_OK;
}

static sgrt_status check_header(const unsigned char *data, size_t bytes, const char *name, const char *magic,
                                size_t record, uint32_t *count)
{
    if (bytes < HEADER_BYTES)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: byte 0: file of %zu bytes is shorter than the %u-byte header", name,
                         bytes, HEADER_BYTES);
    if (memcmp(data, magic, 8) != 0)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: byte 0: wrong magic (expected \"%s\\0\")", name, magic);
    *count = le32(data + 8);
    uint32_t flags = le32(data + 12);
    if (flags != 0)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: byte 12: flags %u, only 0 is defined", name, flags);
    uint64_t need = HEADER_BYTES + (uint64_t)*count * record;
    if ((uint64_t)bytes < need)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: byte %zu: truncated: header says %u records (%llu bytes), file has %zu",
                         name, bytes, *count, (unsigned long long)need, bytes);
    if ((uint64_t)bytes > need)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: byte %llu: %llu trailing bytes after %u records", name,
                         (unsigned long long)need, (unsigned long long)(bytes - need), *count);
    return SGRT_OK;
}

sgrt_status sgrt_rays_parse(const unsigned char *data, size_t bytes, const char *name, sgrt_ray **rays,
                            uint32_t *count)
{
    uint32_t n = 0;
    sgrt_status st = check_header(data, bytes, name, RAYS_MAGIC, 32, &n);
    if (st != SGRT_OK)
        return st;
    sgrt_ray *r = sgrt_malloc((size_t)n * sizeof *r, "rays");
    if (!r)
        return SGRT_ERR_OUT_OF_MEMORY;
    for (uint32_t i = 0; i < n; ++i) {
        const unsigned char *p = data + HEADER_BYTES + (size_t)i * 32;
        float f[8];
        for (int k = 0; k < 8; ++k) {
            f[k] = lef(p + 4 * k);
            /* tmax may be +inf; everything else must be finite. */
            if (isnan(f[k]) || (isinf(f[k]) && !(k == 7 && f[k] > 0))) {
                free(r);
                return sgrt_fail(SGRT_ERR_PARSE, "%s: byte %zu: ray %u has a non-finite %s", name,
                                 (size_t)(p - data) + 4 * k, i,
                                 (const char *[]){"ox", "oy", "oz", "tmin", "dx", "dy", "dz", "tmax"}[k]);
            }
        }
        r[i] = (sgrt_ray){f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]};
    }
    *rays = r;
    *count = n;
    return SGRT_OK;
}

sgrt_status sgrt_rays_read(const char *path, sgrt_ray **rays, uint32_t *count)
{
    unsigned char *data = NULL;
    size_t bytes = 0;
    sgrt_status st = read_all(path, &data, &bytes);
    if (st == SGRT_OK)
        st = sgrt_rays_parse(data, bytes, path, rays, count);
    free(data);
    return st;
}

sgrt_status sgrt_hits_read(const char *path, sgrt_hit **hits, uint32_t *count)
{
    unsigned char *data = NULL;
    size_t bytes = 0;
    uint32_t n = 0;
    sgrt_status st = read_all(path, &data, &bytes);
    if (st == SGRT_OK)
        st = check_header(data, bytes, path, HITS_MAGIC, 16, &n);
    if (st == SGRT_OK) {
        sgrt_hit *h = sgrt_malloc((size_t)n * sizeof *h, "hits");
        if (!h) {
            st = SGRT_ERR_OUT_OF_MEMORY;
        } else {
            for (uint32_t i = 0; i < n; ++i) {
                const unsigned char *p = data + HEADER_BYTES + (size_t)i * 16;
                h[i] = (sgrt_hit){lef(p), le32(p + 4), lef(p + 8), lef(p + 12)};
            }
            *hits = h;
            *count = n;
        }
    }
    free(data);
    return st;
}

static sgrt_status write_atomic(const char *path, const unsigned char *data, size_t bytes)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp-%ld", path, (long)getpid());
    FILE *f = sgrt_fopen(tmp, "wb");
    if (!f)
        return sgrt_fail(SGRT_ERR_IO, "%s: cannot create: %s", tmp, strerror(errno));
    int ok = sgrt_fwrite(data, 1, bytes, f) == bytes;
    if (!ok) {
        int e = errno;
        fclose(f);
        errno = e;
    } else {
        ok = sgrt_fclose_written(f) == 0;
    }
    if (!ok) {
        remove(tmp);
        return sgrt_fail(SGRT_ERR_IO, "%s: write failed: %s", path, strerror(errno));
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        return sgrt_fail(SGRT_ERR_IO, "%s: cannot rename into place: %s", path, strerror(e));
    }
    return SGRT_OK;
}

static sgrt_status write_records(const char *path, const char *magic, const void *records, uint32_t count,
                                 size_t record)
{
    size_t bytes = HEADER_BYTES + (size_t)count * record;
    unsigned char *buf = sgrt_malloc(bytes, path);
    if (!buf)
        return SGRT_ERR_OUT_OF_MEMORY;
    memcpy(buf, magic, 8);
    put32(buf + 8, count);
    put32(buf + 12, 0);
    /* Both record kinds are arrays of 4-byte words. */
    const uint32_t *w = records;
    for (size_t i = 0; i < (size_t)count * record / 4; ++i)
        put32(buf + HEADER_BYTES + 4 * i, w[i]);
    sgrt_status st = write_atomic(path, buf, bytes);
    free(buf);
    return st;
}

sgrt_status sgrt_rays_write(const char *path, const sgrt_ray *rays, uint32_t count)
{
    return write_records(path, RAYS_MAGIC, rays, count, sizeof(sgrt_ray));
}

sgrt_status sgrt_hits_write(const char *path, const sgrt_hit *hits, uint32_t count)
{
    return write_records(path, HITS_MAGIC, hits, count, sizeof(sgrt_hit));
}
