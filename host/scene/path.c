/* path.c — finding mesh files named by scene files.
 *
 * Order: an absolute path as is; relative to the scene file's directory;
 * each entry of $SGRT_SCENE_PATH (colon-separated); the project's scenes/
 * directory; the shared benchmark scenes (SGRT_SHARED_SCENES, compiled in)
 * and their held-out sibling scenes-extra. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "scene/scene.h"
#include "util/error.h"

#ifndef SGRT_SHARED_SCENES
#define SGRT_SHARED_SCENES "../shared/scenes"
#endif

static int is_file(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0 && S_ISREG(sb.st_mode);
}

typedef struct tried {
    char text[1536];
    size_t len;
} tried;

static void note(tried *t, const char *p)
{
    int n = snprintf(t->text + t->len, sizeof t->text - t->len, "%s%s", t->len ? ", " : "", p);
    if (n > 0) {
        t->len += (size_t)n;
        if (t->len >= sizeof t->text)
            t->len = sizeof t->text - 1;
    }
}

/* Try dir/name; returns 1 and fills out when it is a file. */
static int try_dir(const char *dir, const char *name, char *out, size_t cap, tried *t)
{
    char buf[4096];
    int n = snprintf(buf, sizeof buf, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= sizeof buf)
        return 0;
    note(t, buf);
    if (!is_file(buf))
        return 0;
    if ((size_t)n >= cap)
        return 0;
    memcpy(out, buf, (size_t)n + 1);
    return 1;
}

sgrt_status sgrt_scene_resolve_path(const char *name, const char *base_dir, char *out, size_t cap)
{
    if (!name || !name[0])
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "empty mesh path");
    tried t = {{0}, 0};
    if (name[0] == '/') {
        if (is_file(name) && strlen(name) < cap) {
            memcpy(out, name, strlen(name) + 1);
            return SGRT_OK;
        }
        return sgrt_fail(SGRT_ERR_IO, "mesh '%s' not found: %s", name, strerror(errno ? errno : ENOENT));
    }
    if (try_dir(base_dir && base_dir[0] ? base_dir : ".", name, out, cap, &t))
        return SGRT_OK;
    const char *env = getenv("SGRT_SCENE_PATH");
    if (env) {
        const char *p = env;
        while (*p) {
            const char *c = strchr(p, ':');
            size_t n = c ? (size_t)(c - p) : strlen(p);
            if (n > 0 && n < 2048) {
                char dir[2048];
                memcpy(dir, p, n);
                dir[n] = '\0';
                if (try_dir(dir, name, out, cap, &t))
                    return SGRT_OK;
            }
            p += n;
            if (*p == ':')
                p++;
        }
    }
#ifdef SGRT_SOURCE_SCENES
    if (try_dir(SGRT_SOURCE_SCENES, name, out, cap, &t))
        return SGRT_OK;
#endif
    if (try_dir(SGRT_SHARED_SCENES, name, out, cap, &t))
        return SGRT_OK;
    if (try_dir(SGRT_SHARED_SCENES "/../scenes-extra", name, out, cap, &t))
        return SGRT_OK;
    return sgrt_fail(SGRT_ERR_IO, "mesh '%s' not found; tried: %s (set SGRT_SCENE_PATH to add directories)", name,
                     t.text);
}
