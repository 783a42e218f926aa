/* figures.c — figures of reports beyond sgrt.h's: the scene checksum every
 * benchmark record names its scene by, and the LSG's own figures (sgrt info). */
#include "accel/lsg_internal.h"
#include "bench/bench_internal.h"
#include "util/error.h"

uint64_t sgrt_bench_scene_checksum(const sgrt_scene *s)
{
    uint64_t h = 1469598103934665603ull;
    const unsigned char *p = (const unsigned char *)s->vertices;
    for (size_t i = 0; i < (size_t)s->num_vertices * 3 * sizeof(float); ++i)
        h = (h ^ p[i]) * 1099511628211ull;
    p = (const unsigned char *)s->indices;
    for (size_t i = 0; i < (size_t)s->num_triangles * 3 * sizeof(uint32_t); ++i)
        h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

sgrt_status sgrt_accel_get_lsg_info(const sgrt_accel *accel, sgrt_lsg_info *info)
{
    lsg_stats ls;
    if (!info || !lsg_get_stats(accel, &ls))
        return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel '%s' is not an LSG", accel ? sgrt_accel_type_name(accel->type) : "NULL");
    *info = (sgrt_lsg_info){ls.inner_prims, ls.inner_with_prims, ls.loose_children, ls.loose_mean, ls.loose_max};
    return SGRT_OK;
}
