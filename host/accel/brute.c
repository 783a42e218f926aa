/* brute.c — the brute-force "structure": no buffers, every ray tests every
 * triangle (kernels/accel_brute.h). The first --accel and the oracle. */
#include "accel/accel.h"
#include "util/error.h"

sgrt_status sgrt_build_brute(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    if (!scene || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "brute: NULL scene");
    accel->info.num_leaves = 1;
    accel->info.num_nodes = 1;
    accel->info.num_references = scene->num_triangles;
    accel->info.stack_size = 1;
    return SGRT_OK;
}
