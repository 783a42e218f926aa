/* kd.c — the SAH kD-tree baseline (`--accel kd`; docs/design.md §3): the
 * entry point, the parameter checks, the references of phase 1, the build
 * in OpenMP tasks (kd_sah.c) and the flattening into the kD layout
 * (include/sgrt/layout.h) with the figures. Phases: kd_internal.h. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "accel/kd_internal.h"
#include "util/error.h"

_Static_assert(sizeof(sgrt_kd_node) == SGRT_KD_NODE_BYTES, "kD node is two words");

/* ---- flattening ---------------------------------------------------------- */

typedef struct kd_flat {
    sgrt_kd_node *nodes;
    uint32_t *indices;
    uint64_t num_nodes, num_indices;
    sgrt_accel_info *info;
    double leaf_depth_sum;
    double cost_t, cost_i;
} kd_flat;

static void count_tree(const kd_bnode *b, uint64_t *nodes, uint64_t *indices)
{
    ++*nodes;
    if (b->axis == SGRT_KD_LEAF) {
        if (b->count >= 2)
            *indices += b->count;
        return;
    }
    count_tree(b->child[0], nodes, indices);
    count_tree(b->child[1], nodes, indices);
}

/* Write node b at index `at`; its children go to the next free pair. */
static void flatten(kd_flat *f, const kd_bnode *b, uint32_t at, uint32_t depth)
{
    double area = geom_box_area(&b->box);
    f->info->surface_area += area;
    if (b->axis == SGRT_KD_LEAF) {
        f->info->num_leaves++;
        f->info->num_references += b->count;
        f->info->sah_cost += f->cost_i * b->count * area;
        f->leaf_depth_sum += depth;
        if (depth > f->info->max_depth)
            f->info->max_depth = depth;
        uint32_t w0 = 0;
        if (b->count == 1) {
            w0 = b->prims[0];
        } else if (b->count >= 2) {
            w0 = (uint32_t)f->num_indices;
            memcpy(f->indices + f->num_indices, b->prims, b->count * sizeof *b->prims);
            f->num_indices += b->count;
        }
        f->nodes[at] = (sgrt_kd_node){w0, sgrt_kd_leaf_word(b->count)};
        return;
    }
    f->info->num_inner++;
    f->info->sah_cost += f->cost_t * area;
    uint32_t first = (uint32_t)f->num_nodes;
    f->num_nodes += 2;
    uint32_t w0;
    memcpy(&w0, &b->split, sizeof w0);
    f->nodes[at] = (sgrt_kd_node){w0, sgrt_kd_inner_word(b->axis, first)};
    flatten(f, b->child[0], first, depth + 1);
    flatten(f, b->child[1], first + 1, depth + 1);
}

/** Memory behind the buffers. */
typedef struct kd_data {
    sgrt_kd_node *nodes;
    uint32_t *indices;
    float box[SGRT_KD_BOX_FLOATS];
} kd_data;

static void kd_data_destroy(void *p)
{
    kd_data *d = p;
    if (!d)
        return;
    free(d->nodes);
    free(d->indices);
    free(d);
}

sgrt_status sgrt_build_kd(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    if (!scene || !params || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "kd: NULL scene, params or accel");
    if (params->max_depth > KD_MAX_DEPTH_LIMIT)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "kd: max depth %u is over the limit %u", params->max_depth,
                         KD_MAX_DEPTH_LIMIT);
    if (!(params->cost_traversal > 0.0f) || !(params->cost_intersect > 0.0f))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "kd: SAH costs T = %g and I = %g must be positive",
                         (double)params->cost_traversal, (double)params->cost_intersect);
    uint32_t n = scene->num_triangles;
    if (n > SGRT_KD_PAYLOAD_MASK)
        return sgrt_fail(SGRT_ERR_LIMIT, "kd: %u triangles are over the %u a leaf count can hold", n,
                         SGRT_KD_PAYLOAD_MASK);
    kd_ctx c = {.scene = scene, .max_depth = params->max_depth, .leaf_size = params->leaf_size,
                .cost_t = params->cost_traversal, .cost_i = params->cost_intersect};
    int threads = params->threads ? (int)params->threads : omp_get_num_procs();
    kd_data *d = sgrt_calloc(1, sizeof *d, "kd: data");
    if (!d)
        return SGRT_ERR_OUT_OF_MEMORY;
    kd_ref *refs = sgrt_malloc((n ? n : 1) * sizeof *refs, "kd: references");
    if (!refs) {
        free(d);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    /* Phase 1: one reference per triangle, its box. */
    geom_box root;
    sgrt_status st = geom_triangle_boxes(scene, "kd", threads, &refs[0].box, sizeof *refs, &root);
    if (st != SGRT_OK) {
        free(refs);
        free(d);
        return st;
    }
    for (uint32_t i = 0; i < n; ++i)
        refs[i].prim = i;
    if (n == 0)
        for (int k = 0; k < 3; ++k)
            root.lo[k] = root.hi[k] = 0.0f; /* an empty leaf; the kernel's box test still misses nothing to miss */
    kd_bnode *tree = NULL;
#pragma omp parallel num_threads(threads)
#pragma omp single
    tree = kd_build_node(&c, refs, n, &root, 0);
    if (!tree || task_error_failed(&c.err)) {
        kd_free_bnode(tree);
        free(d);
        return task_error_raise(&c.err);
    }
    uint64_t num_nodes = 0, num_indices = 0;
    count_tree(tree, &num_nodes, &num_indices);
    if (num_nodes > SGRT_KD_PAYLOAD_MASK || num_indices > UINT32_MAX) {
        kd_free_bnode(tree);
        free(d);
        return sgrt_fail(SGRT_ERR_LIMIT, "kd: %llu nodes / %llu indices exceed the 30/32-bit offsets",
                         (unsigned long long)num_nodes, (unsigned long long)num_indices);
    }
    d->nodes = sgrt_malloc(num_nodes * sizeof *d->nodes, "kd: nodes");
    d->indices = sgrt_malloc((num_indices ? num_indices : 1) * sizeof *d->indices, "kd: indices");
    if (!d->nodes || !d->indices) {
        kd_free_bnode(tree);
        kd_data_destroy(d);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    if (!num_indices)
        d->indices[0] = 0;
    sgrt_accel_info *info = &accel->info;
    kd_flat f = {d->nodes, d->indices, 1, 0, info, 0.0, c.cost_t, c.cost_i};
    info->surface_area = 0.0;
    info->sah_cost = 0.0;
    flatten(&f, tree, 0, 0);
    double root_area = geom_box_area(&root);
    info->sah_cost = root_area > 0.0 ? info->sah_cost / root_area : c.cost_i * n;
    info->num_nodes = num_nodes;
    info->mean_leaf_depth = info->num_leaves ? f.leaf_depth_sum / (double)info->num_leaves : 0.0;
    info->bytes_nodes = num_nodes * sizeof(sgrt_kd_node);
    info->bytes_indices = num_indices * sizeof(uint32_t);
    info->bytes_planes = sizeof d->box;
    /* Stack bound: the traversal pushes at most one entry (the far child)
     * per inner node on the path from the root to the current node, and
     * pops it before leaving that node's subtree, so at most max_depth
     * entries are live (kernels/accel_kd.h). */
    info->stack_size = info->max_depth > 0 ? info->max_depth : 1;
    kd_free_bnode(tree);
    for (int k = 0; k < 3; ++k) {
        d->box[k] = root.lo[k];
        d->box[4 + k] = root.hi[k];
    }
    if (n == 0) { /* an inverted box: every ray misses */
        for (int k = 0; k < 3; ++k) {
            d->box[k] = 1.0f;
            d->box[4 + k] = -1.0f;
        }
    }
    accel->data = d;
    accel->destroy_data = kd_data_destroy;
    sgrt_accel_add_buffer(accel, "nodes", d->nodes, info->bytes_nodes);
    sgrt_accel_add_buffer(accel, "indices", d->indices, num_indices ? info->bytes_indices : sizeof(uint32_t));
    sgrt_accel_add_buffer(accel, "box", d->box, sizeof d->box);
    return SGRT_OK;
}
