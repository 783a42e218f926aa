/* bvh.c — SAH BVH (issue 5): not implemented yet in this copy. */
#include "build/accel.h"
#include "util/error.h"

sgrt_status sgrt_build_bvh(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel 'bvh' (SAH BVH (issue 5)) is not implemented in this build");
}
