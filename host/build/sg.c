/* sg.c — Splitted Grid (issue 3): not implemented yet in this copy. */
#include "build/accel.h"
#include "util/error.h"

sgrt_status sgrt_build_sg(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel 'sg' (Splitted Grid (issue 3)) is not implemented in this build");
}
