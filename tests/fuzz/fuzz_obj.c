/* fuzz_obj.c — the OBJ loader (host/scene/obj.c, through sgrt_read_file:
 * plain or gzip) on arbitrary bytes, then scene validation. mtllib m.mtl
 * resolves to a valid side file. */
#include <stdlib.h>

#include "fuzz_common.h"
#include "scene/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = sgrt_fuzz_write("in.obj", data, size);
    sgrt_scene *s = sgrt_scene_alloc(path);
    if (!s)
        return 0;
    if (sgrt_load_obj(s, path) == SGRT_OK)
        (void)sgrt_scene_validate(s, path);
    sgrt_scene_destroy(s);
    sgrt_clear_error();
    return 0;
}
