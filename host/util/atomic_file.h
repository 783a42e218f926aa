/* atomic_file.h — a text output written to a temporary beside its target
 * and renamed over it only when complete and flushed to disk, so a failed
 * run leaves no file or the previous one intact (error logs, bench JSON). */
#ifndef SGRT_HOST_ATOMIC_FILE_H
#define SGRT_HOST_ATOMIC_FILE_H

#include <stdio.h>

#include "sgrt/sgrt.h"

typedef struct sgrt_atomic_file {
    FILE *f;
    char *path;
    char *tmp;
} sgrt_atomic_file;

/** Create "<path>.tmp-<pid>" for writing; `what` names the output in errors. */
sgrt_status sgrt_atomic_open(sgrt_atomic_file *af, const char *path, const char *what);

/** With keep: check, flush, fsync, rename over the target, sync the
 *  directory (an error names `what` and the step). Without: remove the
 *  temporary. Either way af is closed; a closed af is a no-op. */
sgrt_status sgrt_atomic_close(sgrt_atomic_file *af, int keep, const char *what);

/** fsync of the directory holding path (after a rename into it). */
void sgrt_sync_parent_dir(const char *path);

#endif
