/* parse_util.c — whole-file reading (plain or gzip) and number parsing for
 * the scene loaders. Loading speed matters (the 871k-triangle Dragon must
 * load in well under a second): files are read into one buffer in big
 * chunks and numbers are parsed by hand, falling back to strtof only for
 * inputs outside the exact fast path. */
#define _POSIX_C_SOURCE 200809L
#include "util/clock.h"
#include "scene/parse_util.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <zlib.h>

#include "util/error.h"
#include "util/fault.h"

static sgrt_status read_plain(FILE *f, const char *path, size_t size, char **data, size_t *len)
{
    char *buf = sgrt_malloc(size + 1, path);
    if (!buf)
        return SGRT_ERR_OUT_OF_MEMORY;
    size_t got = sgrt_fread(buf, 1, size, f);
    if (got != size && sgrt_ferror(f)) {
        free(buf);
        return sgrt_fail(SGRT_ERR_IO, "%s: read error: %s", path, strerror(errno));
    }
    buf[got] = '\0';
    *data = buf;
    *len = got;
    return SGRT_OK;
}

static sgrt_status read_gzip(const char *path, size_t hint, char **data, size_t *len)
{
    gzFile gz = sgrt_fault_hit(SGRT_FAULT_OPEN) ? (errno = EIO, NULL) : gzopen(path, "rb");
    if (!gz)
        return sgrt_fail(SGRT_ERR_IO, "%s: cannot open: %s", path, errno ? strerror(errno) : "zlib error");
    gzbuffer(gz, 1u << 18);
    size_t cap = hint > 0 ? hint + 1 : (1u << 20);
    size_t n = 0;
    char *buf = sgrt_malloc(cap, path);
    if (!buf) {
        gzclose(gz);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    for (;;) {
        if (cap - n < 2) {
            size_t ncap = cap * 2;
            char *nb = sgrt_realloc(buf, ncap, path);
            if (!nb) {
                free(buf);
                gzclose(gz);
                return SGRT_ERR_OUT_OF_MEMORY;
            }
            buf = nb;
            cap = ncap;
        }
        size_t want = cap - n - 1;
        if (want > (size_t)INT_MAX / 2)
            want = (size_t)INT_MAX / 2;
        int r = sgrt_fault_hit(SGRT_FAULT_READ) ? (errno = EIO, -1) : gzread(gz, buf + n, (unsigned)want);
        if (r < 0) {
            int err = Z_ERRNO;
            const char *msg = errno == EIO ? "" : gzerror(gz, &err);
            sgrt_status st = sgrt_fail(SGRT_ERR_IO, "%s: gzip stream error after %zu decompressed bytes: %s",
                                       path, n, err == Z_ERRNO ? strerror(errno) : msg);
            free(buf);
            gzclose(gz);
            return st;
        }
        if (r == 0)
            break;
        n += (size_t)r;
    }
    int err = Z_OK;
    const char *msg = gzerror(gz, &err);
    if (err != Z_OK && err != Z_STREAM_END) {
        sgrt_status st = sgrt_fail(SGRT_ERR_IO, "%s: gzip stream truncated or corrupt after %zu decompressed bytes: %s",
                                   path, n, msg);
        free(buf);
        gzclose(gz);
        return st;
    }
    int cr = gzclose_r(gz);
    if (cr != Z_OK) {
        free(buf);
        return sgrt_fail(SGRT_ERR_IO, "%s: gzip stream truncated or corrupt (%s)",
                         path, cr == Z_BUF_ERROR ? "unexpected end of file" : "zlib error");
    }
    buf[n] = '\0';
    *data = buf;
    *len = n;
    return SGRT_OK;
}

sgrt_status sgrt_read_file(const char *path, char **data, size_t *len)
{
    *data = NULL;
    *len = 0;
    FILE *f = sgrt_fopen(path, "rb");
    if (!f)
        return sgrt_fail(SGRT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode)) {
        fclose(f);
        return sgrt_fail(SGRT_ERR_IO, "%s: not a regular file", path);
    }
    size_t size = (size_t)sb.st_size;
    unsigned char magic[2] = {0, 0};
    size_t m = fread(magic, 1, 2, f);
    if (m == 2 && magic[0] == 0x1f && magic[1] == 0x8b) {
        /* ISIZE (uncompressed size mod 2^32) in the last 4 bytes: a hint only. */
        size_t hint = 0;
        unsigned char tail[4];
        if (size >= 18 && fseek(f, -4, SEEK_END) == 0 && fread(tail, 1, 4, f) == 4) {
            hint = (size_t)tail[0] | (size_t)tail[1] << 8 | (size_t)tail[2] << 16 | (size_t)tail[3] << 24;
            if (hint < size || hint > size * 64 + (1u << 20))
                hint = 0;
        }
        fclose(f);
        return read_gzip(path, hint, data, len);
    }
    rewind(f);
    sgrt_status st = read_plain(f, path, size, data, len);
    fclose(f);
    return st;
}

sgrt_status sgrt_load_with(sgrt_scene *s, const char *path, sgrt_file_parser parse)
{
    char *buf = NULL;
    size_t len = 0;
    sgrt_status st = sgrt_read_file(path, &buf, &len);
    if (st == SGRT_OK)
        st = parse(s, path, buf, len);
    free(buf);
    return st;
}

static const double pow10_exact[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                       1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                       1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* The digits of a decimal number read so far: the first 19 significant
 * ones in mant (ndig of them), the power of ten that scales mant, whether
 * any digit was seen, and whether every digit went into mant. */
typedef struct decimal_digits {
    uint64_t mant;
    int ndig, exp10, any, exact;
} decimal_digits;

/* Read a run of digits from p: of the integer part (frac 0: a digit past
 * the 19 kept scales the value by 10) or of the fraction (frac 1: a kept
 * digit scales it by 1/10). Returns the first character after the run. */
static const char *scan_digits(const char *p, const char *end, int frac, decimal_digits *dg)
{
    while (p < end && (unsigned)(*p - '0') < 10u) {
        unsigned d = (unsigned)(*p - '0');
        dg->any = 1;
        if (dg->ndig < 19) {
            dg->mant = dg->mant * 10 + d;
            if (dg->mant)
                dg->ndig++;
            dg->exp10 -= frac;
        } else {
            dg->exp10 += !frac;
            if (d)
                dg->exact = 0;
        }
        p++;
    }
    return p;
}

int sgrt_parse_float(const char **pp, const char *end, float *out)
{
    const char *p = *pp;
    const char *start = p;
    int neg = 0;
    if (p < end && (*p == '-' || *p == '+')) {
        neg = *p == '-';
        p++;
    }
    decimal_digits dg = {0, 0, 0, 0, 1};
    p = scan_digits(p, end, 0, &dg);
    if (p < end && *p == '.')
        p = scan_digits(p + 1, end, 1, &dg);
    uint64_t mant = dg.mant;
    int exp10 = dg.exp10, any = dg.any, exact = dg.exact;
    if (!any) {
        /* nan, inf, infinity: let strtof decide (the caller rejects them). */
        if (p < end && (*p == 'n' || *p == 'N' || *p == 'i' || *p == 'I')) {
            char *e = NULL;
            float v = strtof(start, &e);
            if (e == start || e > end)
                return 0;
            *out = v;
            *pp = e;
            return 1;
        }
        return 0;
    }
    if (p < end && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        int eneg = 0;
        if (q < end && (*q == '-' || *q == '+')) {
            eneg = *q == '-';
            q++;
        }
        if (q < end && (unsigned)(*q - '0') < 10u) {
            int e = 0;
            while (q < end && (unsigned)(*q - '0') < 10u) {
                if (e < 100000)
                    e = e * 10 + (*q - '0');
                q++;
            }
            exp10 += eneg ? -e : e;
            p = q;
        }
    }
    double v;
    if (mant == 0) {
        v = 0.0;
    } else if (exact && mant <= (1ull << 53) && exp10 >= -22 && exp10 <= 22) {
        /* Clinger's fast path: both operands exact, one correctly rounded op. */
        v = (double)mant;
        v = exp10 < 0 ? v / pow10_exact[-exp10] : v * pow10_exact[exp10];
    } else {
        char tmp[128];
        size_t n = (size_t)(p - start);
        if (n < sizeof tmp) {
            memcpy(tmp, start, n);
            tmp[n] = '\0';
            *out = strtof(tmp, NULL);
        } else {
            *out = strtof(start, NULL);
        }
        *pp = p;
        return 1;
    }
    *out = (float)(neg ? -v : v);
    *pp = p;
    return 1;
}

int sgrt_parse_int(const char **pp, const char *end, int64_t *out)
{
    const char *p = *pp;
    int neg = 0;
    if (p < end && (*p == '-' || *p == '+')) {
        neg = *p == '-';
        p++;
    }
    if (p >= end || (unsigned)(*p - '0') >= 10u)
        return 0;
    int64_t v = 0;
    while (p < end && (unsigned)(*p - '0') < 10u) {
        if (v > (INT64_MAX - 9) / 10)
            return 0;
        v = v * 10 + (*p - '0');
        p++;
    }
    *out = neg ? -v : v;
    *pp = p;
    return 1;
}

int sgrt_grow(void **buf, size_t *cap, size_t need, size_t elem, const char *what)
{
    if (need <= *cap)
        return 1;
    size_t ncap = *cap ? *cap : 16;
    while (ncap < need) {
        if (ncap > SIZE_MAX / 2 / elem) {
            sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "cannot grow %s to %zu elements", what, need);
            return 0;
        }
        ncap *= 2;
    }
    void *nb = sgrt_realloc(*buf, ncap * elem, what);
    if (!nb)
        return 0;
    *buf = nb;
    *cap = ncap;
    return 1;
}

void sgrt_path_dirname(const char *path, char *out, size_t cap)
{
    const char *slash = strrchr(path, '/');
    if (!slash) {
        snprintf(out, cap, ".");
    } else if (slash == path) {
        snprintf(out, cap, "/");
    } else {
        size_t n = (size_t)(slash - path);
        if (n >= cap)
            n = cap - 1;
        memcpy(out, path, n);
        out[n] = '\0';
    }
}

int sgrt_path_has_suffix(const char *name, const char *suffix)
{
    size_t n = strlen(name), s = strlen(suffix);
    if (s > n)
        return 0;
    const char *a = name + n - s;
    for (size_t i = 0; i < s; i++) {
        char c = a[i], d = suffix[i];
        if (c >= 'A' && c <= 'Z')
            c = (char)(c - 'A' + 'a');
        if (d >= 'A' && d <= 'Z')
            d = (char)(d - 'A' + 'a');
        if (c != d)
            return 0;
    }
    return 1;
}

void sgrt_text_position(const char *text, size_t off, uint32_t *line, uint32_t *col)
{
    uint32_t l = 1, c = 1;
    for (size_t i = 0; i < off && text[i]; i++) {
        if (text[i] == '\n') {
            l++;
            c = 1;
        } else {
            c++;
        }
    }
    *line = l;
    *col = c;
}
