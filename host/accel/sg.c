/* sg.c — the Splitted Grid builders, `sg` (uniform) and `sg-sah`
 * (docs/design.md §3; seed slides "The Splitted Grid" to "Memory Layout").
 *
 * The recursion over nodes runs in OpenMP tasks: a subtree with more than
 * SG_TASK_CUTOFF references becomes a chunk of its own (nodes, indices and
 * planes with local offsets) built by one task; the merge lays the chunks
 * out in depth-first chunk order and rebases their offsets. Chunk boundaries
 * depend only on the tree, so the arrays and the figures (summed per chunk,
 * then in chunk order) are the same for any number of threads. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "accel/sg_internal.h"
#include "util/error.h"
#include "util/fault.h"

#define SG_ROOT_SLOT UINT64_MAX

static uint64_t sg_inner_limit = SGRT_SG_MAX_INNER;

void sg_set_inner_limit_for_tests(uint64_t limit)
{
    sg_inner_limit = limit ? limit : SGRT_SG_MAX_INNER;
}

/* ---- chunk arrays ------------------------------------------------------ */
static int grow(void **p, uint64_t *cap, uint64_t need, size_t elem)
{
    if (need <= *cap)
        return 1;
    uint64_t nc = *cap ? *cap : 64;
    while (nc < need)
        nc *= 2;
    void *q = sgrt_fault_realloc(*p, (size_t)nc * elem);
    if (!q)
        return 0;
    *p = q;
    *cap = nc;
    return 1;
}

static void chunk_free(sg_chunk *ch)
{
    if (!ch)
        return;
    for (uint32_t i = 0; i < ch->num_ext; ++i)
        chunk_free(ch->ext[i].child);
    free(ch->ext);
    free(ch->nodes);
    free(ch->indices);
    free(ch->planes);
    free(ch);
}

static void set_node(sg_chunk *ch, uint64_t slot, uint32_t w0, uint32_t w1)
{
    uint32_t *w = slot == SG_ROOT_SLOT ? ch->root_w : &ch->nodes[2 * slot];
    w[0] = w0;
    w[1] = w1;
}

/* ---- recursion --------------------------------------------------------- */
static void build_node(sg_ctx *c, sg_chunk *ch, sg_ref *refs, uint32_t n, const geom_box *box, uint32_t depth,
                       uint32_t path, uint64_t slot);

static void build_chunk(sg_ctx *c, sg_chunk *ch, sg_ref *refs, uint32_t n, geom_box box, uint32_t depth,
                        uint32_t path)
{
    build_node(c, ch, refs, n, &box, depth, path, SG_ROOT_SLOT);
}

static void make_leaf(sg_ctx *c, sg_chunk *ch, sg_ref *refs, uint32_t n, const geom_box *box, uint32_t depth,
                      uint64_t slot)
{
    uint64_t total;
#pragma omp atomic capture
    total = c->ref_total += n;
    if (n > SGRT_SG_COUNT_MASK || total > UINT32_MAX) {
        task_error_set(&c->err, SGRT_ERR_LIMIT,
                    "sg: more than %u primitive references (the 32-bit index offset of a leaf, "
                    "SG layout word 1); lower --depth or raise --leaf",
                    UINT32_MAX);
        free(refs);
        set_node(ch, slot, sgrt_sg_leaf_word(0), 0);
        return;
    }
    if (!grow((void **)&ch->indices, &ch->cap_indices, ch->num_indices + n, sizeof(uint32_t))) {
        task_error_set(&c->err, SGRT_ERR_OUT_OF_MEMORY, "sg: out of memory for %llu primitive indices",
                    (unsigned long long)(ch->num_indices + n));
        free(refs);
        set_node(ch, slot, sgrt_sg_leaf_word(0), 0);
        return;
    }
    uint32_t off = (uint32_t)ch->num_indices;
    for (uint32_t i = 0; i < n; ++i)
        ch->indices[ch->num_indices++] = refs[i].prim;
    free(refs);
    set_node(ch, slot, sgrt_sg_leaf_word(n), n ? off : 0);
    double a = geom_box_area(box);
    ch->stats.leaves++;
    ch->stats.refs += n;
    ch->stats.leaf_depth_sum += depth;
    ch->stats.max_depth = depth > ch->stats.max_depth ? depth : ch->stats.max_depth;
    ch->stats.area += a;
    ch->stats.sah += a * (double)c->params.cost_intersect * (double)n;
}

static void build_node(sg_ctx *c, sg_chunk *ch, sg_ref *refs, uint32_t n, const geom_box *box, uint32_t depth,
                       uint32_t path, uint64_t slot)
{
    sg_split s;
    if (task_error_failed(&c->err) || n <= c->params.leaf_size || depth >= c->params.max_depth ||
        !sg_choose_split(c, refs, n, box, depth, &s)) {
        make_leaf(c, ch, refs, n, box, depth, slot);
        return;
    }
    uint32_t r = s.res, stride = c->variant->plane_stride;
    uint64_t inner;
#pragma omp atomic capture
    inner = ++c->inner_total;
    uint64_t nodes;
#pragma omp atomic capture
    nodes = c->node_total += r;
    if (inner > sg_inner_limit || nodes >= UINT32_MAX) {
        task_error_set(&c->err, SGRT_ERR_LIMIT,
                    inner > sg_inner_limit
                        ? "sg: more than %u inner nodes (the 24-bit plane index of SG layout word 0); "
                          "lower --depth or --res, or raise --leaf"
                        : "sg: more than %u nodes (the 32-bit first-child offset of SG layout word 1); "
                          "lower --depth or --res, or raise --leaf",
                    inner > sg_inner_limit ? SGRT_SG_MAX_INNER : UINT32_MAX);
        make_leaf(c, ch, refs, 0, box, depth, slot);
        return;
    }
    if (!grow((void **)&ch->planes, &ch->cap_inner, ch->num_inner + 1, stride * sizeof(float)) ||
        !grow((void **)&ch->nodes, &ch->cap_nodes, ch->num_nodes + r, 2 * sizeof(uint32_t))) {
        task_error_set(&c->err, SGRT_ERR_OUT_OF_MEMORY, "sg: out of memory for %llu nodes",
                    (unsigned long long)(ch->num_nodes + r));
        make_leaf(c, ch, refs, 0, box, depth, slot);
        return;
    }
    uint64_t plane = ch->num_inner++;
    float *pl = &ch->planes[plane * stride];
    pl[0] = s.p0;
    pl[1] = s.p1;
    for (uint32_t i = 2; i < stride; ++i)
        pl[i] = 0.0f;
    uint64_t first = ch->num_nodes;
    ch->num_nodes += r;
    for (uint64_t i = first; i < first + r; ++i)
        set_node(ch, i, sgrt_sg_leaf_word(0), 0);
    set_node(ch, slot, sgrt_sg_inner_word(s.axis, r, (uint32_t)plane), (uint32_t)first);
    double a = geom_box_area(box);
    ch->stats.inner++;
    ch->stats.area += a;
    ch->stats.sah += a * (double)c->params.cost_traversal * (double)r;
    path += r - 1;
    ch->stats.max_stack = path > ch->stats.max_stack ? path : ch->stats.max_stack;

    sg_ref *child[SGRT_SG_MAX_RES];
    uint32_t count[SGRT_SG_MAX_RES];
    float extra[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    int ok = c->variant->distribute(c, refs, n, box, &s, child, count, extra);
    free(refs);
    if (!ok)
        return;
    for (uint32_t i = 2; i < stride && i < 4; ++i)
        ch->planes[plane * stride + i] = extra[i];
    for (uint32_t i = 0; i < r; ++i) {
        geom_box cb = *box;
        cb.lo[s.axis] = sg_boundary(s.p0, s.p1, r, i) - s.pad;
        cb.hi[s.axis] = sg_boundary(s.p0, s.p1, r, i + 1) + s.pad;
        if (count[i] > SG_TASK_CUTOFF) {
            sg_chunk *sub = sgrt_fault_calloc(1, sizeof *sub);
            if (!sub || !grow((void **)&ch->ext, &ch->cap_ext, ch->num_ext + 1, sizeof(sg_ext))) {
                free(sub);
                task_error_set(&c->err, SGRT_ERR_OUT_OF_MEMORY, "sg: out of memory for a subtree");
                for (uint32_t j = i; j < r; ++j)
                    free(child[j]);
                return;
            }
            ch->ext[ch->num_ext++] = (sg_ext){(uint32_t)(first + i), sub};
            sg_ref *cr = child[i];
            uint32_t cn = count[i];
            uint32_t cd = depth + 1, cpath = path;
#pragma omp task firstprivate(c, sub, cr, cn, cb, cd, cpath)
            build_chunk(c, sub, cr, cn, cb, cd, cpath);
        } else {
            build_node(c, ch, child[i], count[i], &cb, depth + 1, path, first + i);
        }
    }
}

/* ---- merge ------------------------------------------------------------- */
typedef struct sg_totals {
    uint64_t nodes, indices, inner;
    sg_stats stats;
} sg_totals;

static void assign_bases(sg_chunk *ch, sg_totals *t)
{
    ch->node_base = t->nodes;
    ch->index_base = t->indices;
    ch->plane_base = t->inner;
    t->nodes += ch->num_nodes;
    t->indices += ch->num_indices;
    t->inner += ch->num_inner;
    sg_stats *s = &t->stats, *q = &ch->stats;
    s->inner += q->inner;
    s->leaves += q->leaves;
    s->refs += q->refs;
    s->leaf_depth_sum += q->leaf_depth_sum;
    s->max_depth = q->max_depth > s->max_depth ? q->max_depth : s->max_depth;
    s->max_stack = q->max_stack > s->max_stack ? q->max_stack : s->max_stack;
    s->area += q->area;
    s->sah += q->sah;
    for (uint32_t i = 0; i < ch->num_ext; ++i)
        assign_bases(ch->ext[i].child, t);
}

static void rebase(const sg_chunk *ch, const uint32_t *w, uint32_t *out)
{
    if (sgrt_sg_is_leaf(w[0])) {
        out[0] = w[0];
        out[1] = sgrt_sg_count(w[0]) ? w[1] + (uint32_t)ch->index_base : 0u;
    } else {
        out[0] = sgrt_sg_inner_word(sgrt_sg_axis(w[0]), sgrt_sg_res(w[0]),
                                    sgrt_sg_plane(w[0]) + (uint32_t)ch->plane_base);
        out[1] = w[1] + (uint32_t)ch->node_base;
    }
}

static void copy_chunk(const sg_chunk *ch, uint32_t *nodes, uint32_t *indices, float *planes, uint32_t stride)
{
    for (uint64_t i = 0; i < ch->num_nodes; ++i)
        rebase(ch, &ch->nodes[2 * i], &nodes[2 * (ch->node_base + i)]);
    if (ch->num_indices)
        memcpy(&indices[ch->index_base], ch->indices, ch->num_indices * sizeof(uint32_t));
    if (ch->num_inner)
        memcpy(&planes[SGRT_SG_PLANE_HEADER + ch->plane_base * stride], ch->planes,
               ch->num_inner * stride * sizeof(float));
    for (uint32_t i = 0; i < ch->num_ext; ++i) {
        const sg_chunk *sub = ch->ext[i].child;
        rebase(sub, sub->root_w, &nodes[2 * (ch->node_base + ch->ext[i].slot)]);
        copy_chunk(sub, nodes, indices, planes, stride);
    }
}

/* ---- driver ------------------------------------------------------------ */
void sg_arrays_release(sg_arrays *a)
{
    free(a->nodes);
    free(a->indices);
    free(a->planes);
    a->nodes = a->indices = NULL;
    a->planes = NULL;
}

void sg_write_root_header(float *planes, const geom_box *root)
{
    for (int k = 0; k < 3; ++k) {
        planes[k] = root->lo[k];
        planes[4 + k] = root->hi[k];
    }
    planes[3] = planes[7] = 0.0f;
}

static void sg_data_free(void *p)
{
    if (!p)
        return;
    sg_arrays_release(p);
    free(p);
}

sgrt_status sg_check_params(const sgrt_accel_params *params, int sah, const char *name)
{
    if (params->resolution < 2 || params->resolution > SGRT_SG_MAX_RES)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: resolution %u out of range 2..%u (--res)", name,
                         params->resolution, SGRT_SG_MAX_RES);
    if (params->max_depth > SG_MAX_DEPTH)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: depth %u above the limit %u (--depth)", name,
                         params->max_depth, SG_MAX_DEPTH);
    if (sah && !(params->cost_traversal > 0.0f && params->cost_intersect > 0.0f &&
                 isfinite(params->cost_traversal) && isfinite(params->cost_intersect)))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: SAH costs must be positive and finite (--cost-t %g, --cost-i %g)",
                         name, (double)params->cost_traversal, (double)params->cost_intersect);
    return SGRT_OK;
}

void sg_root_finish(geom_box *root, uint32_t num_triangles)
{
    for (int k = 0; k < 3; ++k) {
        if (num_triangles == 0) {
            root->lo[k] = root->hi[k] = 0.0f;
            continue;
        }
        float pad = sg_pad(root->lo[k], root->hi[k]);
        root->lo[k] -= pad;
        root->hi[k] += pad;
    }
}

sgrt_status sg_build_common(const sgrt_scene *scene, const sgrt_accel_params *params, int sah,
                            const sg_variant *variant, const char *name, struct sgrt_accel *accel)
{
    if (!scene || !params || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: NULL scene, parameters or accel", name);
    sgrt_status pst = sg_check_params(params, sah, name);
    if (pst != SGRT_OK)
        return pst;
    uint32_t nt = scene->num_triangles;
    sg_ctx c = {0};
    c.scene = scene;
    c.params = *params;
    c.sah = sah;
    c.variant = variant;
    c.node_total = 1;
    sg_ref *refs = sgrt_fault_malloc((size_t)(nt ? nt : 1) * sizeof *refs);
    sg_chunk *top = sgrt_fault_calloc(1, sizeof *top);
    sg_arrays *d = sgrt_fault_calloc(1, sizeof *d);
    if (!refs || !top || !d) {
        free(refs);
        free(top);
        free(d);
        return sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "%s: out of memory for %u references", name, nt);
    }
    int threads = params->threads ? (int)params->threads : omp_get_num_procs();
    geom_box root;
    sgrt_status bst = geom_triangle_boxes(scene, name, threads, &refs[0].box, sizeof *refs, &root);
    if (bst != SGRT_OK) {
        free(refs), free(top), free(d);
        return bst;
    }
    for (uint32_t i = 0; i < nt; ++i)
        refs[i].prim = i;
    sg_root_finish(&root, nt);

#pragma omp parallel num_threads(threads)
#pragma omp single
    build_chunk(&c, top, refs, nt, root, 0, 0);

    sgrt_status st = SGRT_OK;
    if (task_error_failed(&c.err)) {
        st = task_error_raise(&c.err);
        goto fail;
    }
    sg_totals t = {1, 0, 0, {0}};
    assign_bases(top, &t);
    uint32_t stride = variant->plane_stride;
    d->nodes = sgrt_fault_malloc((size_t)t.nodes * 2 * sizeof(uint32_t));
    d->indices = sgrt_fault_malloc((size_t)(t.indices ? t.indices : 1) * sizeof(uint32_t));
    d->planes = sgrt_fault_calloc(SGRT_SG_PLANE_HEADER + (size_t)t.inner * stride, sizeof(float));
    if (!d->nodes || !d->indices || !d->planes) {
        st = sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "%s: out of memory for %llu nodes", name, (unsigned long long)t.nodes);
        goto fail;
    }
    rebase(top, top->root_w, d->nodes);
    copy_chunk(top, d->nodes, d->indices, d->planes, stride);
    sg_write_root_header(d->planes, &root);
    chunk_free(top);
    top = NULL;

    sgrt_accel_info *info = &accel->info;
    info->num_nodes = t.nodes;
    info->num_inner = t.stats.inner;
    info->num_leaves = t.stats.leaves;
    info->max_depth = t.stats.max_depth;
    info->mean_leaf_depth = t.stats.leaves ? (double)t.stats.leaf_depth_sum / (double)t.stats.leaves : 0.0;
    info->num_references = t.stats.refs;
    info->bytes_nodes = t.nodes * SGRT_SG_NODE_BYTES;
    info->bytes_indices = t.indices * sizeof(uint32_t);
    info->bytes_planes = (SGRT_SG_PLANE_HEADER + t.inner * stride) * sizeof(float);
    info->surface_area = t.stats.area;
    double ra = geom_box_area(&root);
    info->sah_cost = ra > 0.0 ? t.stats.sah / ra : t.stats.sah;
    /* Stack bound (kernels/accel_sg.h): at most sum (r - 1) over the inner
     * nodes of one root path; at least 1 so the array is never empty. */
    info->stack_size = t.stats.max_stack ? t.stats.max_stack : 1u;
    accel->data = d;
    accel->destroy_data = sg_data_free;
    sgrt_accel_add_buffer(accel, "nodes", d->nodes, (size_t)info->bytes_nodes);
    sgrt_accel_add_buffer(accel, "indices", d->indices, (size_t)(t.indices ? info->bytes_indices : 4));
    sgrt_accel_add_buffer(accel, "planes", d->planes, (size_t)info->bytes_planes);
    return SGRT_OK;
fail:
    chunk_free(top);
    sg_data_free(d);
    return st;
}

static const sg_variant sg_variant_split = {SGRT_SG_PLANE_STRIDE, sg_distribute_split};

sgrt_status sgrt_build_sg(const sgrt_scene *scene, const sgrt_accel_params *params, struct sgrt_accel *accel)
{
    if (!scene || !params || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sg: NULL scene, parameters or accel");
    int sah = accel->type == SGRT_ACCEL_SG_SAH;
    return sg_build_common(scene, params, sah, &sg_variant_split, sah ? "sg-sah" : "sg", accel);
}
