/* accel.c — the accel registry: names, defaults, build and destroy. */
#define _POSIX_C_SOURCE 200809L
#include "util/clock.h"
#include "accel/accel.h"

#include <stdlib.h>
#include <string.h>

#include "util/error.h"

/** One row per accel type: name, builder, kernel header, default parameters
 *  (the seed's values: SG r = 8, d = 10; SG-SAH max r = 16, d = 6; LSG r = 4,
 *  d = 25; BVH and kD d = 25). */
typedef struct accel_entry {
    sgrt_accel_type type;
    const char *name;
    sgrt_builder_fn build;
    const char *kernel_header;
    sgrt_accel_params defaults;
} accel_entry;

static const accel_entry accel_table[SGRT_ACCEL_TYPES] = {
    {SGRT_ACCEL_BRUTE, "brute", sgrt_build_brute, "accel_brute.h", {0, 0, 0, 0.0f, 0.0f, 0.0f, 0, 0.0f}},
    {SGRT_ACCEL_SG, "sg", sgrt_build_sg, "accel_sg.h", {8, 10, 4, 1.0f, 1.0f, 0.0f, 0, 0.0f}},
    {SGRT_ACCEL_SG_SAH, "sg-sah", sgrt_build_sg, "accel_sg.h", {16, 6, 4, 1.0f, 1.0f, 0.0f, 0, 0.0f}},
    /* LSG leaf size and big threshold are not the seed's: chosen by the
     * sweep in docs/lsg.md ("Defaults"), the smallest leaf that keeps the
     * memory at or below half of SG-SAH's on every scene of ../shared/scenes. */
    {SGRT_ACCEL_LSG, "lsg", sgrt_build_lsg, "accel_lsg.h", {4, 25, 20, 1.0f, 1.0f, 2.0f, 0, 0.0f}},
    {SGRT_ACCEL_LSG_SAH, "lsg-sah", sgrt_build_lsg, "accel_lsg.h", {4, 25, 16, 1.0f, 1.0f, 2.0f, 0, 0.0f}},
    {SGRT_ACCEL_BVH, "bvh", sgrt_build_bvh, "accel_bvh.h", {0, 25, 5, 1.0f, 1.0f, 0.0f, 0, 0.05f}},
    {SGRT_ACCEL_KD, "kd", sgrt_build_kd, "accel_kd.h", {0, 25, 2, 1.0f, 1.5f, 0.0f, 0, 0.0f}},
    /* SG-B: the SG-SAH with cells bounded on three axes. T = 8: the
     * traversal cost of the bounded SAH at which the memory is at or below
     * 0.6 of the BVH's on three of the five scenes; T = 1, 4 and 16 were no
     * faster within the machine's noise (docs/experiments.md "Bounded cells") */
    {SGRT_ACCEL_SG_SAH_B, "sg-sah-b", sgrt_build_sg, "accel_sgb.h", {16, 12, 4, 8.0f, 1.0f, 0.0f, 0, 0.0f}},
    /* ILSG: resolution = size classes, big_threshold = their least size ratio,
     * leaf_size = the implicit tree's leaf (docs/ilsg.md) */
    {SGRT_ACCEL_ILSG, "ilsg", sgrt_build_ilsg, "accel_ilsg.h", {8, 0, 8, 1.0f, 1.0f, 2.0f, 0, 0.0f}},
    /* ILSG-Q: the ILSG's builder and kernel with a 16-byte record of
     * quantised child boxes per inner node (host/accel/ilsg_q.c). One size
     * class: with tight boxes fewer classes test fewer triangles on every
     * scene (docs/experiments.md "ILSG-Q") */
    {SGRT_ACCEL_ILSG_Q, "ilsg-q", sgrt_build_ilsg, "accel_ilsg.h", {1, 0, 8, 1.0f, 1.0f, 2.0f, 0, 0.0f}},
    {SGRT_ACCEL_EMBREE, "embree", sgrt_build_embree, NULL, {0, 0, 0, 0.0f, 0.0f, 0.0f, 0, 0.0f}},
};

sgrt_status sgrt_accel_type_parse(const char *name, sgrt_accel_type *out)
{
    for (unsigned i = 0; i < SGRT_ACCEL_TYPES; ++i)
        if (name && strcmp(name, accel_table[i].name) == 0) {
            *out = accel_table[i].type;
            return SGRT_OK;
        }
    return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT,
                     "unknown accel '%s' (brute, sg, sg-sah, lsg, lsg-sah, bvh, kd, sg-sah-b, ilsg, ilsg-q, embree)",
                     name ? name : "(null)");
}

const char *sgrt_accel_type_name(sgrt_accel_type type)
{
    return type < SGRT_ACCEL_TYPES ? accel_table[type].name : "?";
}

const char *sgrt_accel_kernel_header(sgrt_accel_type type)
{
    return type < SGRT_ACCEL_TYPES ? accel_table[type].kernel_header : NULL;
}

sgrt_accel_params sgrt_accel_default_params(sgrt_accel_type type)
{
    sgrt_accel_params p = {0};
    if (type < SGRT_ACCEL_TYPES)
        p = accel_table[type].defaults;
    return p;
}

int sgrt_accel_type_available(sgrt_accel_type type)
{
    if (type >= SGRT_ACCEL_TYPES)
        return 0;
    /* A builder that is not implemented in this copy answers UNSUPPORTED
     * for a NULL scene; an implemented one answers INVALID_ARGUMENT. */
    sgrt_status st = accel_table[type].build(NULL, NULL, NULL);
    sgrt_clear_error();
    return st != SGRT_ERR_UNSUPPORTED;
}

sgrt_accel_type sgrt_accel_type_default(void)
{
    return sgrt_accel_type_available(SGRT_ACCEL_BVH) ? SGRT_ACCEL_BVH : SGRT_ACCEL_BRUTE;
}

void sgrt_accel_add_buffer(struct sgrt_accel *accel, const char *name, const void *data, size_t bytes)
{
    if (accel->num_buffers < SGRT_ACCEL_MAX_BUFFERS)
        accel->buffers[accel->num_buffers++] = (sgrt_buffer_desc){name, data, bytes};
}

sgrt_status sgrt_accel_build(const sgrt_scene *scene, sgrt_accel_type type, const sgrt_accel_params *params,
                             sgrt_accel **out)
{
    if (!scene || !out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_accel_build: NULL scene or out");
    *out = NULL;
    if (type >= SGRT_ACCEL_TYPES)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_accel_build: unknown accel type %u", type);
    const accel_entry *e = &accel_table[type];
    /* Zero fields take the structure's defaults. */
    sgrt_accel_params p = e->defaults;
    if (params) {
        if (params->resolution)
            p.resolution = params->resolution;
        if (params->max_depth)
            p.max_depth = params->max_depth;
        if (params->leaf_size)
            p.leaf_size = params->leaf_size;
        if (params->cost_traversal > 0.0f)
            p.cost_traversal = params->cost_traversal;
        if (params->cost_intersect > 0.0f)
            p.cost_intersect = params->cost_intersect;
        if (params->big_threshold > 0.0f)
            p.big_threshold = params->big_threshold;
        p.threads = params->threads;
        if (params->split_budget != 0.0f)
            p.split_budget = params->split_budget < 0.0f ? 0.0f : params->split_budget; /* NaN: the builder says */
    }
    struct sgrt_accel *a = sgrt_calloc(1, sizeof *a, "accel");
    if (!a)
        return SGRT_ERR_OUT_OF_MEMORY;
    a->type = type;
    a->scene = scene;
    a->info.type = type;
    a->info.params = p;
    double t0 = sgrt_clock_seconds();
    sgrt_status st = e->build(scene, &p, a);
    if (st != SGRT_OK) {
        sgrt_accel_destroy(a);
        return st;
    }
    a->info.type = type;
    a->info.params = p;
    a->info.build_seconds = sgrt_clock_seconds() - t0;
    a->info.bytes_triangles = (uint64_t)scene->num_triangles * sizeof(sgrt_triangle);
    /* a triangle order (accel.h): the kernels read leaves as triangle ranges */
    if (a->tri_order) {
        if (!a->tri_count)
            a->tri_count = scene->num_triangles; /* a permutation */
        a->features |= SGRT_FEATURE_TRI_ORDER;
        a->info.bytes_order = (uint64_t)a->tri_count * sizeof(uint32_t);
    }
    *out = a;
    return SGRT_OK;
}

void sgrt_accel_destroy(sgrt_accel *accel)
{
    if (!accel)
        return;
    if (accel->destroy_data)
        accel->destroy_data(accel->data);
    else
        free(accel->data);
    free(accel);
}

void sgrt_accel_get_info(const sgrt_accel *accel, sgrt_accel_info *info)
{
    *info = accel->info;
}
