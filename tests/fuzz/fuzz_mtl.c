/* fuzz_mtl.c — the MTL loader (host/scene/obj.c) on arbitrary bytes,
 * appending to a fresh scene's default material. */
#include "fuzz_common.h"
#include "scene/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = sgrt_fuzz_write("in.mtl", data, size);
    sgrt_scene *s = sgrt_scene_alloc(path);
    if (!s)
        return 0;
    (void)sgrt_load_mtl(s, path);
    sgrt_scene_destroy(s);
    sgrt_clear_error();
    return 0;
}
