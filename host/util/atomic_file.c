/* atomic_file.c — see atomic_file.h. */
#define _POSIX_C_SOURCE 200809L
#include "util/atomic_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "util/error.h"
#include "util/fault.h"

sgrt_status sgrt_atomic_open(sgrt_atomic_file *af, const char *path, const char *what)
{
    memset(af, 0, sizeof *af);
    size_t n = strlen(path) + 32;
    af->path = sgrt_malloc(strlen(path) + 1, "output file name");
    af->tmp = af->path ? sgrt_malloc(n, "temporary file name") : NULL;
    if (!af->tmp) {
        free(af->path);
        af->path = NULL;
        sgrt_error_prefix("cannot write %s %s", what, path);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    memcpy(af->path, path, strlen(path) + 1);
    snprintf(af->tmp, n, "%s.tmp-%ld", path, (long)getpid());
    af->f = sgrt_fopen(af->tmp, "w");
    if (!af->f) {
        sgrt_status st = sgrt_fail(SGRT_ERR_IO, "cannot write %s %s: cannot create %s: %s", what, path, af->tmp,
                                   strerror(errno));
        free(af->tmp);
        free(af->path);
        memset(af, 0, sizeof *af);
        return st;
    }
    return SGRT_OK;
}

void sgrt_sync_parent_dir(const char *path)
{
    char dir[4096];
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else
        snprintf(dir, sizeof dir, "%.*s", slash == path ? 1 : (int)(slash - path), path);
    int fd = open(dir, O_RDONLY | O_DIRECTORY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

sgrt_status sgrt_atomic_close(sgrt_atomic_file *af, int keep, const char *what)
{
    if (!af->f)
        return SGRT_OK;
    sgrt_status st = SGRT_OK;
    if (keep) {
        int bad = ferror(af->f);
        errno = 0;
        if (sgrt_fclose_written(af->f) != 0 || bad)
            st = sgrt_fail(SGRT_ERR_IO, "cannot write %s %s: writing %s: %s", what, af->path, af->tmp,
                           errno ? strerror(errno) : "write error");
        else if (rename(af->tmp, af->path) != 0)
            st = sgrt_fail(SGRT_ERR_IO, "cannot write %s %s: renaming %s: %s", what, af->path, af->tmp,
                           strerror(errno));
        else
            sgrt_sync_parent_dir(af->path);
    } else {
        fclose(af->f);
    }
    if (!keep || st != SGRT_OK)
        unlink(af->tmp);
    free(af->tmp);
    free(af->path);
    memset(af, 0, sizeof *af);
    return st;
}
