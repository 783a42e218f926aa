/* lsg.c — Loose Splitted Grid (issue 4): not implemented yet in this copy. */
#include "build/accel.h"
#include "util/error.h"

sgrt_status sgrt_build_lsg(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel 'lsg' (Loose Splitted Grid (issue 4)) is not implemented in this build");
}
