/* fuzz_json.c — the whole scene-file path (sgrt_scene_load on a .json:
 * cJSON, keys, camera, lights, size, mesh resolution and loading, default
 * camera and light, validation). "mesh" may name m.obj or m.ply, valid
 * side files next to the input. */
#include "fuzz_common.h"
#include "scene/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = sgrt_fuzz_write("in.json", data, size);
    sgrt_scene *s = NULL;
    sgrt_load_options opt = {0, 1};
    if (sgrt_scene_load(path, &opt, &s) == SGRT_OK) {
        sgrt_scene_info info;
        sgrt_scene_get_info(s, &info);
        (void)sgrt_scene_kernel_camera(s);
    }
    sgrt_scene_destroy(s);
    sgrt_clear_error();
    return 0;
}
