/* fault.c — fault injection (fault.h, docs/faults.md). */
#define _POSIX_C_SOURCE 200809L
#include "util/fault.h"

#include <errno.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int sgrt_fault_active_;

static const char *const kind_names[SGRT_FAULT_KIND_COUNT] = {
#define SGRT_FAULT_NAME_(name, text) text,
    SGRT_FAULT_KINDS(SGRT_FAULT_NAME_)
#undef SGRT_FAULT_NAME_
};

static atomic_ulong counts[SGRT_FAULT_KIND_COUNT];
static int fail_kind = -1;
static unsigned long fail_at;

static void print_counts(void)
{
    char line[512];
    size_t len = (size_t)snprintf(line, sizeof line, "sgrt-fault-count:");
    for (int k = 0; k < SGRT_FAULT_KIND_COUNT && len < sizeof line; ++k)
        len += (size_t)snprintf(line + len, sizeof line - len, " %s=%lu", kind_names[k],
                                (unsigned long)atomic_load(&counts[k]));
    fprintf(stderr, "%s\n", line);
}

__attribute__((constructor)) static void fault_init(void)
{
    const char *spec = getenv("SGRT_FAULT");
    if (!spec || !*spec)
        return;
    if (strcmp(spec, "count") == 0) {
        sgrt_fault_active_ = 1;
        atexit(print_counts);
        return;
    }
    const char *colon = strchr(spec, ':');
    for (int k = 0; colon && k < SGRT_FAULT_KIND_COUNT; ++k)
        if (strlen(kind_names[k]) == (size_t)(colon - spec) && strncmp(spec, kind_names[k], (size_t)(colon - spec)) == 0) {
            char *end = NULL;
            unsigned long n = strtoul(colon + 1, &end, 10);
            if (n > 0 && end && *end == '\0') {
                fail_kind = k;
                fail_at = n;
                sgrt_fault_active_ = 1;
                return;
            }
        }
    fprintf(stderr, "sgrt: ignoring SGRT_FAULT='%s' (expected count or KIND:N, N >= 1)\n", spec);
}

int sgrt_fault_hit_(sgrt_fault_kind kind)
{
    unsigned long n = atomic_fetch_add(&counts[kind], 1) + 1;
    if ((int)kind != fail_kind || n != fail_at)
        return 0;
    fprintf(stderr, "sgrt-fault: injected %s #%lu\n", kind_names[kind], n);
    return 1;
}

FILE *sgrt_fopen(const char *path, const char *mode)
{
    if (sgrt_fault_hit(SGRT_FAULT_OPEN)) {
        errno = EIO;
        return NULL;
    }
    return fopen(path, mode);
}

static _Thread_local int read_failed;

int sgrt_ferror(FILE *f)
{
    int failed = read_failed;
    read_failed = 0;
    return ferror(f) || failed;
}

size_t sgrt_fread(void *ptr, size_t size, size_t count, FILE *f)
{
    if (sgrt_fault_hit(SGRT_FAULT_READ)) {
        errno = EIO;
        read_failed = 1;
        return 0;
    }
    return fread(ptr, size, count, f);
}

size_t sgrt_fwrite(const void *ptr, size_t size, size_t count, FILE *f)
{
    if (sgrt_fault_hit(SGRT_FAULT_WRITE)) {
        errno = EIO;
        return 0;
    }
    return fwrite(ptr, size, count, f);
}

int sgrt_fclose_written(FILE *f)
{
    int ok = fflush(f) == 0;
    if (ok && fsync(fileno(f)) != 0 && errno != EINVAL && errno != EROFS)
        ok = 0; /* EINVAL: a pipe or special file that cannot be synced */
    if (ok && sgrt_fault_hit(SGRT_FAULT_WRITE)) {
        errno = EIO;
        ok = 0;
    }
    int e = errno;
    ok = (fclose(f) == 0) && ok;
    if (!ok && errno == 0)
        errno = e;
    return ok ? 0 : EOF;
}
