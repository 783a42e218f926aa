/* fuzz_ply.c — the PLY loader (host/scene/ply.c: ascii and binary little
 * endian, plain or gzip) on arbitrary bytes, then scene validation. */
#include "fuzz_common.h"
#include "scene/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = sgrt_fuzz_write("in.ply", data, size);
    sgrt_scene *s = sgrt_scene_alloc(path);
    if (!s)
        return 0;
    if (sgrt_load_ply(s, path) == SGRT_OK)
        (void)sgrt_scene_validate(s, path);
    sgrt_scene_destroy(s);
    sgrt_clear_error();
    return 0;
}
