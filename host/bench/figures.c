/* figures.c — figures of reports beyond sgrt.h's: the scene checksum every
 * benchmark record names its scene by, and the LSG's and ILSG's own figures
 * (sgrt info). */
#include <string.h>

#include "accel/ilsg_internal.h"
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

sgrt_status sgrt_accel_get_ilsg_info(const sgrt_accel *accel, sgrt_ilsg_info *info)
{
    ilsg_stats st;
    if (!info || !ilsg_get_stats(accel, &st))
        return sgrt_fail(SGRT_ERR_UNSUPPORTED, "accel '%s' is not an ILSG",
                         accel ? sgrt_accel_type_name(accel->type) : "NULL");
    memset(info, 0, sizeof *info);
    info->classes = st.classes;
    info->size_ref = st.size_ref;
    info->ratio = st.ratio;
    info->records = st.records;
    if (st.q.area_tight > 0.0) {
        info->area_pure = st.q.area_pure / st.q.area_tight;
        info->area_q8 = st.q.area_q8 / st.q.area_tight;
        info->area_q16 = st.q.area_q16 / st.q.area_tight;
    }
    const sgrt_ilsg_class *c = accel->buffers[0].data;
    for (uint32_t k = 0; k < st.classes && k < 8u; ++k) {
        info->count[k] = c[k].range.y;
        info->depth[k] = c[k].range.z;
        info->reach[k][0] = c[k].reach.x;
        info->reach[k][1] = c[k].reach.y;
        info->reach[k][2] = c[k].reach.z;
        info->extent[k][0] = c[k].hi.x - c[k].lo.x;
        info->extent[k][1] = c[k].hi.y - c[k].lo.y;
        info->extent[k][2] = c[k].hi.z - c[k].lo.z;
    }
    return SGRT_OK;
}
