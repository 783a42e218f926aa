/* lsg.c — the Loose Splitted Grid builders, `lsg` (uniform) and `lsg-sah`
 * (docs/lsg.md; docs/design.md §3; seed "Loose Splitted Grid I/II"). Phase order and
 * what is shared with the Splitted Grid: host/accel/lsg_internal.h.
 *
 * The recursion builds a temporary tree; subtrees with more than
 * SG_TASK_CUTOFF primitives run as OpenMP tasks (the cut-off depends on the
 * tree only). Every primitive is stored once, so a node owns a contiguous
 * range of one id array, partitioned in place: the final index array is that
 * array, leaves and big-primitive leaves point into it. The flattening into
 * the LSG layout is sequential and depth first, so the arrays are the same
 * for any number of threads. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "accel/lsg_internal.h"
#include "util/error.h"
#include "util/fault.h"

/* ---- recursion --------------------------------------------------------- */
static void build_node(lsg_ctx *c, lsg_tnode *nd, uint32_t depth)
{
    nd->res = 0;
    nd->child = NULL;
    lsg_split s;
    if (task_error_failed(&c->sg.err) || nd->count <= c->sg.params.leaf_size || depth >= c->sg.params.max_depth ||
        !lsg_choose_split(c, nd, depth, &s))
        return;
    lsg_tnode *ch = sgrt_fault_calloc(s.res + 1u, sizeof *ch); /* + the big primitives' child */
    if (!ch) {
        task_error_set(&c->sg.err, SGRT_ERR_OUT_OF_MEMORY, "lsg: out of memory for %u nodes", s.res);
        return;
    }
    if (!lsg_partition(c, nd, &s, ch)) {
        free(ch);
        nd->res = 0;
        return;
    }
    nd->child = ch;
    for (uint32_t i = 0; i < s.res + (nd->nbig ? 1u : 0u); ++i) {
        lsg_tnode *x = &ch[i];
        uint32_t d = depth + 1;
        if (x->count > SG_TASK_CUTOFF) {
#pragma omp task firstprivate(c, x, d)
            build_node(c, x, d);
        } else {
            build_node(c, x, d);
        }
    }
    /* the tasks finish at the barrier that ends the parallel region */
}

static void tree_free(lsg_tnode *nd)
{
    if (!nd || !nd->child)
        return;
    for (uint32_t i = 0; i < nd->res + (nd->nbig ? 1u : 0u); ++i)
        tree_free(&nd->child[i]);
    free(nd->child);
    nd->child = NULL;
}

/* ---- flattening -------------------------------------------------------- */
typedef struct lsg_flat {
    uint32_t *nodes;
    float *planes;
    uint64_t next;           /* next free node slot */
    double T, I;
    /* figures */
    uint64_t inner, leaves, leaf_depth_sum;
    uint32_t max_depth, max_stack;
    double area, sah;
    lsg_stats x;
    double reach_sum;
} lsg_flat;

/* Nodes of the subtree below nd (nd itself not counted). */
static uint64_t count_below(const lsg_tnode *nd)
{
    if (!nd->res)
        return 0;
    uint64_t n = nd->res + (nd->nbig ? 1u : 0u);
    for (uint32_t i = 0; i < nd->res + (nd->nbig ? 1u : 0u); ++i)
        n += count_below(&nd->child[i]);
    return n;
}

static void put_box(lsg_flat *f, uint64_t slot, const lsg_tnode *nd)
{
    float *p = &f->planes[sgrt_lsg_plane_offset((sgrt_u32)slot)];
    for (int j = 0; j < 3; ++j) {
        p[j] = nd->count ? nd->box.lo[j] : INFINITY;
        p[3 + j] = nd->count ? nd->box.hi[j] : INFINITY;
    }
}

static void put_leaf(lsg_flat *f, uint64_t slot, const lsg_tnode *nd)
{
    f->nodes[2 * slot] = sgrt_sg_leaf_word(nd->count);
    f->nodes[2 * slot + 1] = nd->count ? nd->begin : 0u;
    put_box(f, slot, nd);
}

static void flatten(lsg_flat *f, const lsg_tnode *nd, uint64_t slot, uint32_t depth, uint32_t path)
{
    double a = geom_box_area(&nd->box);
    if (!nd->res) {
        put_leaf(f, slot, nd);
        f->leaves++;
        f->leaf_depth_sum += depth;
        f->max_depth = depth > f->max_depth ? depth : f->max_depth;
        f->area += a;
        f->sah += a * f->I * (double)nd->count;
        return;
    }
    uint32_t extra = nd->nbig ? 1u : 0u;
    uint64_t first = f->next;
    f->next += nd->res + extra;
    f->nodes[2 * slot] = sgrt_lsg_inner_word(nd->axis, nd->res, extra);
    f->nodes[2 * slot + 1] = (uint32_t)first;
    put_box(f, slot, nd);
    f->inner++;
    f->area += a;
    f->sah += a * f->T * (double)(nd->res + extra);
    /* stack bound (kernels/accel_lsg.h): at most res + extra - 1 pushes per
     * inner node (every child it enters but one) */
    path += nd->res + extra - 1;
    f->max_stack = path > f->max_stack ? path : f->max_stack;
    if (extra) {
        f->x.inner_prims += nd->nbig;
        f->x.inner_with_prims++;
    }
    for (uint32_t i = 0; i < nd->res + extra; ++i) {
        const lsg_tnode *ch = &nd->child[i];
        if (i < nd->res && ch->count) {
            f->x.loose_children++;
            f->reach_sum += ch->reach;
            f->x.loose_max = ch->reach > f->x.loose_max ? ch->reach : f->x.loose_max;
        }
        flatten(f, ch, first + i, depth + 1, path);
    }
}

/* ---- driver ------------------------------------------------------------ */
typedef struct lsg_data {
    sg_arrays a; /**< nodes, indices, planes (LSG layout) */
    lsg_stats stats;
} lsg_data;

static void lsg_data_free(void *p)
{
    lsg_data *d = p;
    if (!d)
        return;
    sg_arrays_release(&d->a);
    free(d);
}

int lsg_get_stats(const struct sgrt_accel *accel, lsg_stats *out)
{
    if (!accel || !out || (accel->type != SGRT_ACCEL_LSG && accel->type != SGRT_ACCEL_LSG_SAH) || !accel->data)
        return 0;
    *out = ((const lsg_data *)accel->data)->stats;
    return 1;
}

static lsg_loose_mode loose_mode_from_env(void)
{
    const char *e = getenv("SGRT_LSG_LOOSE");
    return e && strcmp(e, "node") == 0 ? LSG_LOOSE_PER_NODE : LSG_LOOSE_PER_CHILD;
}

sgrt_status sgrt_build_lsg(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    if (!scene || !params || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "lsg: NULL scene, parameters or accel");
    int sah = accel->type == SGRT_ACCEL_LSG_SAH;
    const char *name = sah ? "lsg-sah" : "lsg";
    sgrt_status pst = sg_check_params(params, sah, name);
    if (pst != SGRT_OK)
        return pst;
    if (!(params->big_threshold > 0.0f) || !isfinite(params->big_threshold))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: big-primitive threshold must be positive and finite (--big %g)",
                         name, (double)params->big_threshold);
    uint32_t nt = scene->num_triangles;
    lsg_ctx c;
    memset(&c, 0, sizeof c);
    c.sg.scene = scene;
    c.sg.params = *params;
    c.sg.sah = sah;
    c.mode = loose_mode_from_env();
    geom_box *pb = sgrt_fault_malloc((size_t)(nt ? nt : 1) * sizeof *pb);
    lsg_data *d = sgrt_fault_calloc(1, sizeof *d);
    if (d)
        d->a.indices = sgrt_fault_malloc((size_t)(nt ? nt : 1) * sizeof(uint32_t));
    if (!pb || !d || !d->a.indices) {
        free(pb);
        lsg_data_free(d);
        return sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "%s: out of memory for %u triangles", name, nt);
    }
    sgrt_status st = SGRT_OK;
    lsg_tnode top;
    memset(&top, 0, sizeof top);
    int threads = params->threads ? (int)params->threads : omp_get_num_procs();
    geom_box root;
    if ((st = geom_triangle_boxes(scene, name, threads, pb, sizeof *pb, &root)) != SGRT_OK)
        goto fail;
    for (uint32_t i = 0; i < nt; ++i)
        d->a.indices[i] = i;
    sg_root_finish(&root, nt);
    c.prim_box = pb;
    c.ids = d->a.indices;

    top.begin = 0;
    top.count = nt;
    top.box = root;
#pragma omp parallel num_threads(threads)
#pragma omp single
    build_node(&c, &top, 0);

    if (task_error_failed(&c.sg.err)) {
        st = task_error_raise(&c.sg.err);
        goto fail_tree;
    }
    uint64_t total = 1 + count_below(&top);
    if (total > UINT32_MAX) {
        st = sgrt_fail(SGRT_ERR_LIMIT,
                       "%s: more than %u nodes (the 32-bit first-child offset of LSG layout word 1); lower --depth "
                       "or --res, or raise --leaf",
                       name, UINT32_MAX);
        goto fail_tree;
    }
    d->a.nodes = sgrt_fault_malloc((size_t)total * 2 * sizeof(uint32_t));
    d->a.planes = sgrt_fault_malloc(((size_t)SGRT_SG_PLANE_HEADER + (size_t)total * SGRT_LSG_NODE_PLANES) * sizeof(float));
    if (!d->a.nodes || !d->a.planes) {
        st = sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "%s: out of memory for %llu nodes", name, (unsigned long long)total);
        goto fail_tree;
    }
    lsg_flat f;
    memset(&f, 0, sizeof f);
    f.nodes = d->a.nodes;
    f.planes = d->a.planes;
    f.next = 1;
    f.T = params->cost_traversal;
    f.I = params->cost_intersect;
    f.x.mode = c.mode;
    flatten(&f, &top, 0, 0, 0);
    sg_write_root_header(d->a.planes, &root);
    tree_free(&top);
    free(pb);
    pb = NULL;
    f.x.loose_mean = f.x.loose_children ? f.reach_sum / (double)f.x.loose_children : 0.0;
    d->stats = f.x;

    sgrt_accel_info *info = &accel->info;
    info->num_nodes = total;
    info->num_inner = f.inner;
    info->num_leaves = f.leaves;
    info->max_depth = f.max_depth;
    info->mean_leaf_depth = f.leaves ? (double)f.leaf_depth_sum / (double)f.leaves : 0.0;
    info->num_references = nt; /* every primitive once, leaves and inner nodes */
    info->bytes_nodes = total * SGRT_SG_NODE_BYTES;
    /* Every triangle is stored exactly once, so the leaves' ranges are a
     * permutation of the triangles: the triangle order (accel.h), no index
     * buffer. */
    info->bytes_indices = 0;
    info->bytes_planes = (SGRT_SG_PLANE_HEADER + total * SGRT_LSG_NODE_PLANES) * sizeof(float);
    info->surface_area = f.area;
    double ra = geom_box_area(&root);
    info->sah_cost = ra > 0.0 ? f.sah / ra : f.sah;
    /* Stack bound (kernels/accel_lsg.h): at most sum (r - 1) over the inner
     * nodes of one root path; at least 1 so the array is never empty. */
    info->stack_size = f.max_stack ? f.max_stack : 1u;
    accel->features = f.x.inner_prims ? SGRT_FEATURE_INNER_PRIMS : 0u;
    accel->tri_order = d->a.indices;
    accel->data = d;
    accel->destroy_data = lsg_data_free;
    sgrt_accel_add_buffer(accel, "nodes", d->a.nodes, (size_t)info->bytes_nodes);
    sgrt_accel_add_buffer(accel, "planes", d->a.planes, (size_t)info->bytes_planes);
    return SGRT_OK;
fail_tree:
    tree_free(&top);
fail:
    free(pb);
    lsg_data_free(d);
    return st;
}
