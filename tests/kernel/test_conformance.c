/* test_conformance.c — every device structure through the same cases: one
 * row per structure (`rows` below; a new structure is covered by adding its
 * row, and test_every_structure_has_a_row fails until it has one), every
 * case on every row, closest and any hit, single-ray and packet kernel.
 * What is particular to one structure (its builder's parameters, rays
 * along its own split planes, its deepest tree) stays in test_<structure>.c
 * and the builder invariants in tests/unit/test_<structure>_build.c.
 *
 * Cases (docs/design.md §7 for the extreme ones):
 *   builtin_oracle      built-in scenes, camera and random rays, against the
 *                       double-precision oracle (tests/support);
 *   builtin_brute       camera rays (and the stadium's random rays) hit for
 *                       hit against the brute-force kernel;
 *   packet_equals_single  the packet kernel's records equal the single-ray
 *                       kernel's (closest), the same occlusion (any hit);
 *   axis_rays           axis-parallel rays with +0.0 / -0.0 components on
 *                       the flat grid and the cube, rays in their planes and
 *                       starting on their surfaces;
 *   degenerate_rays, watertight_sphere  invalid rays miss; rays through
 *                       the vertices and edges of a closed mesh never escape;
 *   primitives_on_planes  triangles on every cell border of a grid, far rays;
 *   real_scene          the head of ../shared/scenes (skipped without it);
 *   layers ... deepest_tree  the analytic extreme cases below.
 *
 * Each extreme case is a named generated scene plus a ray set with the
 * expected result of every ray.
 *
 * Expectations are analytic unless a case says "oracle". Scene coordinates
 * are exact binary fractions, so that for axis-aligned rays the kernels'
 * t is exact (the watertight test computes t = (det * dz) / det with a
 * uniform dz) and the triangle a point falls in is known. Per ray:
 *   prim      the triangle hit, X_MISS, or X_ANY (the ray passes exactly
 *             through an edge or vertex shared by several triangles: any of
 *             them, as long as the double-precision plane and barycentrics
 *             of the reported triangle agree with the reported hit);
 *   t, tol    the expected distance and its absolute tolerance; 0 means
 *             exact up to the one rounding of the reciprocal of the
 *             determinant the kernels multiply by (4 ulp of t);
 *   exact     1 when the ray's expectation holds only in exact arithmetic
 *             (points 2^-20 beside an edge, t == tmax): the scaled and
 *             offset variants leave such rays out.
 * Any hit: the same occlusion, and the reported triangle really lies on the
 * ray in [tmin, tmax) (double-precision check).
 *
 * The rule the expectations follow is the one of kernels/intersect.h:
 * t in [tmin, tmax), edges and vertices belong to every triangle that shares
 * them (so the outer border of a mesh is inside), a ray in the plane of a
 * triangle (edge-on) and a zero-area triangle are never hit, no backface
 * culling. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/clock.h"
#include "accel/accel.h"
#include "reference/oracle.h"
#include "cl/trace_internal.h"
#include "scene/scene.h"
#include "support.h"

#define X_MISS SGRT_NO_HIT
#define X_ANY 0xFFFFFFFEu

/** One device structure: the rows of the conformance table. */
typedef struct row {
    const char *name;
    sgrt_accel_type type;
    /** Comparisons with the brute-force kernel: a disagreement is settled
     *  by the oracle (sgrt_test_compare_brute). The kD-tree's clipped cells
     *  rightly never test triangles far below a ray's float precision that
     *  the brute-force kernel reports as noise hits. */
    int brute_fallback;
} row;

static const row rows[] = {
    {"brute", SGRT_ACCEL_BRUTE, 0}, {"sg", SGRT_ACCEL_SG, 0},   {"sg-sah", SGRT_ACCEL_SG_SAH, 0},
    {"lsg", SGRT_ACCEL_LSG, 0},     {"lsg-sah", SGRT_ACCEL_LSG_SAH, 0}, {"bvh", SGRT_ACCEL_BVH, 0},
    {"kd", SGRT_ACCEL_KD, 1},       {"sg-sah-b", SGRT_ACCEL_SG_SAH_B, 0}, {"ilsg", SGRT_ACCEL_ILSG, 0},
    {"ilsg-q", SGRT_ACCEL_ILSG_Q, 0},
};
#define NUM_ROWS (sizeof rows / sizeof rows[0])
/* A new device structure gets its row here: the build fails until it has one. */
_Static_assert(NUM_ROWS == SGRT_ACCEL_COUNT, "one conformance row per device structure (layout.h SGRT_ACCEL_COUNT)");

/* SGRT_TEST_STRUCTURES=NAME[,NAME...] runs those rows only (one
 * structure's row while working on it; the brute-force row is still built
 * where it is the reference); unset or empty: every row. A name that is no
 * row fails the test. */
static int row_on(size_t r)
{
    const char *list = getenv("SGRT_TEST_STRUCTURES");
    if (!list || !*list)
        return 1;
    int on = 0;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", list);
    for (char *tok = strtok(buf, ", "); tok; tok = strtok(NULL, ", ")) {
        int known = 0;
        for (size_t k = 0; k < NUM_ROWS; ++k)
            known |= strcmp(rows[k].name, tok) == 0;
        if (!known)
            fail_msg("SGRT_TEST_STRUCTURES: '%s' is not a row of the table", tok);
        on |= strcmp(rows[r].name, tok) == 0;
    }
    return on;
}

/** One ray and what it must give. */
typedef struct xray {
    sgrt_ray r;
    uint32_t prim; /**< expected triangle, X_MISS or X_ANY */
    double t;      /**< expected distance (hits) */
    double tol;    /**< absolute tolerance on t; 0 = exact */
    int exact;     /**< holds only in exact arithmetic: not scaled */
} xray;

/** A case: a scene, rays, where the expectations come from. */
typedef struct xcase {
    char name[96];
    const char *source; /**< "analytic" or "oracle" */
    sgrt_scene *scene;
    xray *rays;
    uint32_t n, cap;
    size_t vcap, tcap;
} xcase;

/* ---- building scenes and rays ------------------------------------------ */

static void xc_init(xcase *c, const char *name, const char *source)
{
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->source = source;
    c->scene = sgrt_scene_alloc(name);
    assert_non_null(c->scene);
}

static void xc_free(xcase *c)
{
    sgrt_scene_destroy(c->scene);
    free(c->rays);
    memset(c, 0, sizeof *c);
}

/* Add a triangle (three own vertices); returns its id. Coordinates are
 * rounded to float here, and expectations are computed from the floats. */
static uint32_t xc_tri(xcase *c, const double a[3], const double b[3], const double d[3])
{
    sgrt_scene *s = c->scene;
    if (s->num_vertices + 3 > c->vcap) {
        c->vcap = c->vcap ? 2 * c->vcap : 256;
        s->vertices = realloc(s->vertices, c->vcap * 3 * sizeof(float));
        assert_non_null(s->vertices);
    }
    if (s->num_triangles + 1 > c->tcap) {
        c->tcap = c->tcap ? 2 * c->tcap : 128;
        s->indices = realloc(s->indices, c->tcap * 3 * sizeof(uint32_t));
        s->tri_material = realloc(s->tri_material, c->tcap * sizeof(uint32_t));
        assert_non_null(s->indices);
        assert_non_null(s->tri_material);
    }
    const double *v[3] = {a, b, d};
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k)
            s->vertices[3 * s->num_vertices + k] = (float)v[i][k];
        s->indices[3 * s->num_triangles + i] = s->num_vertices++;
    }
    s->tri_material[s->num_triangles] = 0;
    return s->num_triangles++;
}

static void xc_ray(xcase *c, const double o[3], const double d[3], double tmin, double tmax, uint32_t prim,
                   double t, double tol, int exact)
{
    if (c->n == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 64;
        c->rays = realloc(c->rays, c->cap * sizeof *c->rays);
        assert_non_null(c->rays);
    }
    xray *x = &c->rays[c->n++];
    x->r = (sgrt_ray){(float)o[0], (float)o[1], (float)o[2], (float)tmin,
                      (float)d[0], (float)d[1], (float)d[2], (float)tmax};
    x->prim = prim;
    x->t = t;
    x->tol = tol;
    x->exact = exact;
}

/* An axis-aligned grid of n x n quads (two triangles each) in the plane
 * coordinate `axis` = w, spanning [lo, hi]^2 on the other two axes (u =
 * axis + 1, v = axis + 2, mod 3). Quad (i, j) is split along its diagonal
 * from (u0, v0) to (u1, v1): triangle 2 (i n + j) below it (u - u0 > v - v0),
 * 2 (i n + j) + 1 above. */
typedef struct xgrid {
    int axis;
    double w, lo, hi;
    int n;
    uint32_t first; /**< id of the first triangle */
} xgrid;

static xgrid xc_grid(xcase *c, int axis, double w, double lo, double hi, int n)
{
    xgrid g = {axis, w, lo, hi, n, c->scene->num_triangles};
    double h = (hi - lo) / n;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            double u0 = lo + i * h, u1 = lo + (i + 1) * h, v0 = lo + j * h, v1 = lo + (j + 1) * h;
            double p00[3], p10[3], p11[3], p01[3];
            int ku = (axis + 1) % 3, kv = (axis + 2) % 3;
            p00[axis] = p10[axis] = p11[axis] = p01[axis] = w;
            p00[ku] = u0, p00[kv] = v0;
            p10[ku] = u1, p10[kv] = v0;
            p11[ku] = u1, p11[kv] = v1;
            p01[ku] = u0, p01[kv] = v1;
            xc_tri(c, p00, p10, p11);
            xc_tri(c, p00, p11, p01);
        }
    return g;
}

/* The triangle of grid g that contains (u, v) (coordinates on axis + 1 and
 * axis + 2): its id, X_ANY when the point lies exactly on an edge or vertex
 * (inside or on the border), X_MISS outside. */
static uint32_t grid_locate(const xgrid *g, double u, double v)
{
    double h = (g->hi - g->lo) / g->n;
    if (u < g->lo || u > g->hi || v < g->lo || v > g->hi)
        return X_MISS;
    double fu = (u - g->lo) / h, fv = (v - g->lo) / h;
    int i = (int)floor(fu), j = (int)floor(fv);
    if (fu == floor(fu) || fv == floor(fv))
        return X_ANY;
    double du = fu - i, dv = fv - j;
    if (du == dv)
        return X_ANY;
    return g->first + 2u * (uint32_t)(i * g->n + j) + (du > dv ? 0u : 1u);
}

/* ---- checking ------------------------------------------------------------ */

/* Does the reported hit lie on triangle prim in double precision: the
 * plane's t within tolerance of the reported t, barycentrics >= -1e-5?
 * (A zero-area triangle has no plane and never passes.) */
static int hit_on_triangle(const sgrt_scene *s, const sgrt_ray *r, const sgrt_hit *h, double scale)
{
    if (h->prim >= s->num_triangles)
        return 0;
    const float *a = &s->vertices[3 * s->indices[3 * h->prim]], *b = &s->vertices[3 * s->indices[3 * h->prim + 1]],
                *c = &s->vertices[3 * s->indices[3 * h->prim + 2]];
    double e1[3], e2[3], n[3], d[3] = {r->dx, r->dy, r->dz}, o[3] = {r->ox, r->oy, r->oz};
    for (int k = 0; k < 3; ++k)
        e1[k] = (double)b[k] - a[k], e2[k] = (double)c[k] - a[k];
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(nn > 0.0))
        return 0;
    double dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
    if (dn == 0.0)
        return 0;
    double t = ((a[0] - o[0]) * n[0] + (a[1] - o[1]) * n[1] + (a[2] - o[2]) * n[2]) / dn;
    if (fabs(t - (double)h->t) > 1e-5 * scale)
        return 0;
    double p[3] = {o[0] + h->t * d[0] - a[0], o[1] + h->t * d[1] - a[1], o[2] + h->t * d[2] - a[2]};
    double d00 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2], d01 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
    double d11 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
    double d20 = p[0] * e1[0] + p[1] * e1[1] + p[2] * e1[2], d21 = p[0] * e2[0] + p[1] * e2[1] + p[2] * e2[2];
    double den = d00 * d11 - d01 * d01;
    double bu = (d11 * d20 - d01 * d21) / den, bv = (d00 * d21 - d01 * d20) / den;
    return bu >= -1e-5 && bv >= -1e-5 && bu + bv <= 1.0 + 1e-5;
}

/* The scale float rounding of a hit works at (as in tests/support). */
static double hit_scale(const sgrt_ray *r, double t)
{
    double dl = sqrt((double)r->dx * r->dx + (double)r->dy * r->dy + (double)r->dz * r->dz);
    double om = fmax(fabs(r->ox), fmax(fabs(r->oy), fabs(r->oz)));
    if (!(dl > 0.0) || !isfinite(om) || !isfinite(t))
        return 1.0;
    return fmax(fabs(t), (om + fabs(t) * dl) / dl);
}

/* Check one trace's hits; returns the number of bad rays (printed). */
static uint32_t check_hits(const xcase *c, const char *what, int occluded, const sgrt_hit *hits)
{
    uint32_t bad = 0;
    for (uint32_t i = 0; i < c->n; ++i) {
        const xray *x = &c->rays[i];
        const sgrt_hit *h = &hits[i];
        int want = x->prim != X_MISS, got = h->prim != SGRT_NO_HIT;
        int ok = want == got;
        if (ok && got && !occluded) {
            double tl = x->tol > 0.0 ? x->tol : 4.8e-7 * fabs(x->t);
            ok = fabs((double)h->t - x->t) <= tl;
            if (ok && x->prim != X_ANY)
                ok = h->prim == x->prim;
            if (ok && x->prim == X_ANY)
                ok = hit_on_triangle(c->scene, &x->r, h, hit_scale(&x->r, h->t));
        }
        if (ok && got && occluded)
            ok = h->t >= x->r.tmin && h->t < x->r.tmax && hit_on_triangle(c->scene, &x->r, h, hit_scale(&x->r, h->t));
        if (!got && ok)
            ok = isinf(h->t) && h->t > 0;
        if (!ok && bad++ < 4) {
            char exp[64];
            if (x->prim == X_MISS)
                snprintf(exp, sizeof exp, "miss");
            else if (x->prim == X_ANY)
                snprintf(exp, sizeof exp, "any shared prim, t=%.9g", x->t);
            else
                snprintf(exp, sizeof exp, "prim %u, t=%.9g", x->prim, x->t);
            print_error("%s [%s] %s: ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g, [%.9g, %.9g]): got %s prim %u "
                        "t=%.9g, expected %s\n",
                        c->name, c->source, what, i, (double)x->r.ox, (double)x->r.oy, (double)x->r.oz,
                        (double)x->r.dx, (double)x->r.dy, (double)x->r.dz, (double)x->r.tmin, (double)x->r.tmax,
                        got ? "hit" : "miss", h->prim, (double)h->t, exp);
        }
    }
    return bad;
}

/* Run a case on every row, closest and any hit, single and packet kernel.
 * params: NULL (defaults) or one entry per accel type; prebuilt: NULL or
 * one accel (or NULL) per type, destroyed here, traced with the stack its
 * tree needs (the deepest trees check the stack bound itself); the others
 * go through sgrt_test_device_scene (shared programs in the default tier). */
static void run_case_with(const xcase *c, const sgrt_accel_params *params, sgrt_accel **prebuilt)
{
    sgrt_context *ctx = sgrt_test_context();
    assert_non_null(ctx);
    /* SGRT_TEST_VERBOSE=2: build options, cache use and buffers on stderr */
    ctx->verbose = getenv("SGRT_TEST_VERBOSE") && atoi(getenv("SGRT_TEST_VERBOSE")) > 1;
    assert_int_equal(sgrt_scene_validate(c->scene, c->name), SGRT_OK);
    sgrt_hit *hits = calloc(c->n ? c->n : 1, sizeof *hits);
    sgrt_ray *rays = malloc((c->n ? c->n : 1) * sizeof *rays);
    assert_true(hits && rays);
    for (uint32_t i = 0; i < c->n; ++i)
        rays[i] = c->rays[i].r;
    uint32_t bad = 0;
    double t0 = sgrt_clock_seconds();
    for (size_t r = 0; r < NUM_ROWS; ++r) {
        if (!row_on(r))
            continue;
        sgrt_accel_type type = rows[r].type;
        double ta = sgrt_clock_seconds();
        sgrt_accel *a = prebuilt ? prebuilt[type] : NULL;
        int exact_stack = a != NULL;
        sgrt_status st = SGRT_OK;
        if (!a)
            st = sgrt_accel_build(c->scene, type, params ? &params[type] : NULL, &a);
        if (st != SGRT_OK)
            fail_msg("%s: building %s failed: %s: %s", c->name, rows[r].name, sgrt_status_name(st),
                     sgrt_last_error());
        for (int occluded = 0; occluded < 2; ++occluded) {
            sgrt_device_scene *ds = NULL;
            uint32_t f = occluded ? SGRT_FEATURE_ANY_HIT : 0u;
            SGRT_ASSERT_OK(exact_stack ? sgrt_device_scene_create(ctx, c->scene, a, f, &ds)
                                       : sgrt_test_device_scene(ctx, c->scene, a, f, &ds));
            for (int packet = 0; packet < 2; ++packet) {
                for (uint32_t i = 0; i < c->n; ++i)
                    hits[i] = (sgrt_hit){-1.0f, 12345u, -1.0f, -1.0f};
                SGRT_ASSERT_OK(sgrt_trace_device(ds, rays, c->n, packet, hits, NULL, NULL));
                char what[64];
                snprintf(what, sizeof what, "%s%s%s", rows[r].name, packet ? " packet" : "",
                         occluded ? " any-hit" : "");
                bad += check_hits(c, what, occluded, hits);
            }
            sgrt_device_scene_destroy(ds);
        }
        if (getenv("SGRT_TEST_VERBOSE"))
            print_message("  %s %s: %.2f s (build %.2f s, depth %u, stack %u)\n", c->name, rows[r].name,
                          sgrt_clock_seconds() - ta, a->info.build_seconds, a->info.max_depth, a->info.stack_size);
        sgrt_accel_destroy(a);
    }
    print_message("%s [%s]: %u triangles, %u rays, %.2f s\n", c->name, c->source, c->scene->num_triangles, c->n,
                  sgrt_clock_seconds() - t0);
    free(rays);
    free(hits);
    if (bad)
        fail_msg("%s: %u wrong results (first ones above)", c->name, bad);
}

static void run_case(const xcase *c, const sgrt_accel_params *params) { run_case_with(c, params, NULL); }

/* Apply scale s and offset o to scene and rays: coordinates p -> s p + o,
 * t -> s t, directions unchanged. Rays marked exact are dropped; the other
 * expectations keep their triangle and get t tolerance 1e-5 of the scale
 * float rounding works at. */
static void xc_transform(const xcase *src, xcase *dst, double s, const double o[3], const char *name)
{
    xc_init(dst, name, src->source);
    const sgrt_scene *a = src->scene;
    for (uint32_t i = 0; i < a->num_triangles; ++i) {
        double p[3][3];
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k)
                p[j][k] = s * a->vertices[3 * a->indices[3 * i + j] + k] + o[k];
        xc_tri(dst, p[0], p[1], p[2]);
    }
    for (uint32_t i = 0; i < src->n; ++i) {
        const xray *x = &src->rays[i];
        if (x->exact)
            continue;
        double org[3] = {s * x->r.ox + o[0], s * x->r.oy + o[1], s * x->r.oz + o[2]};
        double d[3] = {x->r.dx, x->r.dy, x->r.dz};
        double tmax = isinf(x->r.tmax) ? INFINITY : s * x->r.tmax;
        xc_ray(dst, org, d, s * x->r.tmin, tmax, x->prim, s * x->t, 0.0, 0);
        xray *y = &dst->rays[dst->n - 1];
        y->tol = 1e-5 * hit_scale(&y->r, y->t);
    }
}

/* ---- case: layers ---------------------------------------------------------
 * Five 8 x 8 grids at z = -2 .. 2 over [-1, 1]^2, a wall at y = 2 and one at
 * x = 2 (z in [-2.5, 2.5]), two tiny markers that make the bounding box
 * exactly [-4, 4]^3. Uniform grids split that box at integers and binary
 * fractions: the layers lie exactly in split planes, the grid lines on cell
 * and node borders. Rays: +-0 direction components in every sign
 * combination, rays exactly along split planes and cell borders, rays in a
 * layer's plane (edge-on), oblique rays with binary slopes, rays starting
 * on a surface, the [tmin, tmax) interval ends. All analytic. */
static xgrid layer[5], wall_y, wall_x;

static void make_layers(xcase *c)
{
    xc_init(c, "layers", "analytic");
    for (int k = 0; k < 5; ++k)
        layer[k] = xc_grid(c, 2, k - 2.0, -1.0, 1.0, 8);
    /* wall_y: plane y = 2, coordinates (z, x); wall_x: x = 2, (y, z). The
     * grids are square, so both span [-2.5, 2.5]^2 (beyond the layers). */
    wall_y = xc_grid(c, 1, 2.0, -2.5, 2.5, 8);
    wall_x = xc_grid(c, 0, 2.0, -2.5, 2.5, 8);
    const double m0[3] = {-4, -4, -4}, m1[3] = {-3.875, -4, -4}, m2[3] = {-4, -3.875, -4};
    const double n0[3] = {4, 4, 4}, n1[3] = {3.875, 4, 4}, n2[3] = {4, 3.875, 4};
    xc_tri(c, m0, m1, m2);
    xc_tri(c, n0, n1, n2);

    /* Interior points (binary fractions, off every edge and diagonal) and
     * points on grid lines, vertices and the outer border. */
    const double in[][2] = {{0.1875, 0.0625}, {-0.8125, 0.6875}, {0.5625, -0.9375}, {-0.3125, -0.4375}};
    const double on[][2] = {{0.25, 0.0625}, {0.0625, -0.5}, {0.0, 0.0}, {-1.0, 0.3125}, {1.0, 1.0}, {0.5, 0.5}};
    const double zs[4][3] = {{0.0, 0.0, -1.0}, {-0.0, 0.0, -1.0}, {0.0, -0.0, -1.0}, {-0.0, -0.0, -1.0}};
    for (size_t p = 0; p < sizeof in / sizeof in[0]; ++p) {
        double x = in[p][0], y = in[p][1];
        uint32_t top = grid_locate(&layer[4], x, y), bottom = grid_locate(&layer[0], x, y);
        uint32_t l1 = grid_locate(&layer[3], x, y);
        for (int z = 0; z < 4; ++z) {
            double o[3] = {x, y, 3.0}, d[3] = {zs[z][0], zs[z][1], zs[z][2]}, u[3] = {zs[z][0], zs[z][1], 1.0};
            double ob[3] = {x, y, -3.0};
            xc_ray(c, o, d, 0.0, INFINITY, top, 1.0, 0.0, 0);      /* down onto z = 2 */
            xc_ray(c, ob, u, 0.0, INFINITY, bottom, 1.0, 0.0, 0);  /* up onto z = -2 */
        }
        double o[3] = {x, y, 3.0}, d[3] = {0, 0, -1}, half[3] = {-0.0, 0.0, -0.5};
        xc_ray(c, o, d, 1.5, INFINITY, l1, 2.0, 0.0, 0);        /* tmin skips z = 2 */
        xc_ray(c, o, d, 1.0, INFINITY, top, 1.0, 0.0, 1);       /* tmin == t: inclusive */
        xc_ray(c, o, d, 0.0, 1.0, X_MISS, 0.0, 0.0, 1);          /* tmax == t: exclusive */
        xc_ray(c, o, d, 0.0, 1.0000001, top, 1.0, 0.0, 1);       /* just beyond */
        xc_ray(c, o, half, 0.0, INFINITY, top, 2.0, 0.0, 0);     /* |d| = 1/2: t = 2 */
        /* Starting on the surface of z = 1, tmin = 0: the surface itself at
         * t = 0; with tmin = 2^-10 the next layer up or down at t = 1. */
        double s1[3] = {x, y, 1.0}, up[3] = {0, 0, 1};
        xc_ray(c, s1, up, 0.0, INFINITY, l1, 0.0, 0.0, 1);
        xc_ray(c, s1, up, 1.0 / 1024, INFINITY, top, 1.0, 0.0, 0);
        xc_ray(c, s1, d, 1.0 / 1024, INFINITY, grid_locate(&layer[2], x, y), 1.0, 0.0, 0);
        /* Oblique, binary slopes: z = 2 is reached at t = 1 exactly. */
        const double sl[][3] = {{0.25, 0.125, -1.0}, {-0.0, -0.375, -1.0}, {-0.0625, 0.0, -1.0}};
        for (size_t q = 0; q < 3; ++q) {
            double px = x + sl[q][0], py = y + sl[q][1];
            uint32_t id = grid_locate(&layer[4], px, py);
            /* Beyond the layers: the ray goes on to the next layers or misses. */
            if (id == X_MISS)
                continue;
            double od[3] = {sl[q][0], sl[q][1], sl[q][2]};
            xc_ray(c, o, od, 0.0, INFINITY, id, 1.0, 0.0, 0);
        }
        /* In the plane of a layer (edge-on): through all layers' grid cells
         * in that plane, onto the walls at t = 5. */
        for (int k = 0; k < 5; ++k) {
            double oy[3] = {x, -3.0, k - 2.0}, dy[3] = {-0.0, 1.0, 0.0};
            double ox[3] = {-3.0, y, k - 2.0}, dx[3] = {1.0, 0.0, -0.0};
            xc_ray(c, oy, dy, 0.0, INFINITY, grid_locate(&wall_y, k - 2.0, x), 5.0, 0.0, 0);
            xc_ray(c, ox, dx, 0.0, INFINITY, grid_locate(&wall_x, y, k - 2.0), 5.0, 0.0, 0);
        }
    }
    /* Exactly on grid lines, vertices and the outer border (node and cell
     * borders of the uniform grids): any triangle sharing the point. */
    for (size_t p = 0; p < sizeof on / sizeof on[0]; ++p) {
        double x = on[p][0], y = on[p][1];
        for (int z = 0; z < 4; ++z) {
            double o[3] = {x, y, 3.0}, d[3] = {zs[z][0], zs[z][1], zs[z][2]};
            xc_ray(c, o, d, 0.0, INFINITY, X_ANY, 1.0, 0.0, 0);
        }
        /* Along a split plane between layers (z = 0.5, x on a border), onto the wall. */
        double o2[3] = {x, -3.0, 0.5}, d2[3] = {0.0, 1.0, 0.0};
        xc_ray(c, o2, d2, 0.0, INFINITY, grid_locate(&wall_y, 0.5, x), 5.0, 0.0, 0);
    }
    /* Just outside the border by 2^-20: through every layer, nothing. */
    double eps = 1.0 / 1048576.0;
    const double out[][2] = {{-1.0 - eps, 0.25}, {0.3125, 1.0 + eps}, {1.0 + eps, -1.0 - eps}};
    for (size_t p = 0; p < 3; ++p) {
        double o[3] = {out[p][0], out[p][1], 3.0}, d[3] = {0.0, -0.0, -1.0};
        xc_ray(c, o, d, 0.0, INFINITY, X_MISS, 0.0, 0.0, 1);
    }
    /* Between the layers along the axes, in no plane of anything: misses. */
    double o3[3] = {-3.0, 0.1875, 0.5}, d3[3] = {1.0, -0.0, 0.0};
    double o4[3] = {0.1875, 0.0625, 0.5}, d4[3] = {-0.0, 0.0, 0.0};
    xc_ray(c, o3, d3, 0.0, 4.5, X_MISS, 0.0, 0.0, 0);
    xc_ray(c, o4, d4, 0.0, INFINITY, X_MISS, 0.0, 0.0, 0); /* zero direction: never hits */
}

static void test_layers(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    xcase c;
    make_layers(&c);
    run_case(&c, NULL);
    xc_free(&c);
}

/* The same layers at scales 1e7 and 1e-7 and offset far from the origin:
 * the same triangles, t scaled (relative 1e-5 of the coordinate scale).
 * The one 1e11 from the origin is of the full tier: the SG's trace of its
 * 131 rays takes two minutes (a default build of 10 levels, 70 stack
 * entries; every other row a fraction of a second). */
static void test_layers_scaled(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    xcase base;
    make_layers(&base);
    const struct {
        double s, o[3];
        const char *name;
        int full_tier;
    } v[] = {
        {1e7, {0, 0, 0}, "layers x 1e7", 0},
        {1e-7, {0, 0, 0}, "layers x 1e-7", 0},
        {1.0, {1e4, -2e4, 3e4}, "layers + (1e4, -2e4, 3e4)", 0},
        {1e7, {1e11, 0, -1e11}, "layers x 1e7 + (1e11, 0, -1e11)", 1},
        {1e-7, {-1e-3, 1e-3, 2e-3}, "layers x 1e-7 + (-1e-3, 1e-3, 2e-3)", 0},
    };
    for (size_t i = 0; i < sizeof v / sizeof v[0]; ++i) {
        if (v[i].full_tier && !sgrt_test_full_tier()) {
            print_message("%s: full tier only (SGRT_TEST_TIER=full)\n", v[i].name);
            continue;
        }
        xcase c;
        xc_transform(&base, &c, v[i].s, v[i].o, v[i].name);
        run_case(&c, NULL);
        xc_free(&c);
    }
    xc_free(&base);
}

/* ---- case: degenerate ------------------------------------------------------
 * Zero-area triangles (collinear, a repeated vertex, all three equal), a
 * needle 2^-20 wide, a sliver 1e-5 wide along a diagonal, an edge-on
 * triangle, over an 8 x 8 background grid at z = 0. A zero-area triangle is
 * never hit; the needle and sliver are hit inside and missed beside; a ray
 * in the plane of the edge-on triangle passes it. Analytic. */
static void test_degenerate(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    xcase c;
    xc_init(&c, "degenerate", "analytic");
    xgrid g = xc_grid(&c, 2, 0.0, -1.0, 1.0, 8);
    const double a0[3] = {-0.5, -0.5, 1}, a1[3] = {0, 0, 1}, a2[3] = {0.5, 0.5, 1};
    const double b0[3] = {0.3125, -0.625, 1}, b2[3] = {0.625, -0.3125, 1};
    const double p0[3] = {-0.625, 0.625, 1};
    xc_tri(&c, a0, a1, a2);         /* collinear */
    xc_tri(&c, b0, b0, b2);         /* repeated vertex */
    xc_tri(&c, p0, p0, p0);         /* a point */
    double w = 1.0 / 1048576.0;     /* needle: long in x, 2^-20 wide in y */
    const double n0[3] = {-0.875, 0.375, 1}, n1[3] = {0.875, 0.375, 1}, n2[3] = {0.875, 0.375 + w, 1};
    uint32_t needle = xc_tri(&c, n0, n1, n2);
    /* sliver: along y = x + 1/16 (off the collinear triangle's line), 1e-5 wide */
    const double s0[3] = {-0.875, -0.8125, 1.5}, s1[3] = {0.875, 0.9375, 1.5}, s2[3] = {0.875, 0.9375 + 1e-5, 1.5};
    uint32_t sliver = xc_tri(&c, s0, s1, s2);
    const double e0[3] = {0.5, -0.1875, 0.25}, e1[3] = {0.5, 0.1875, 0.25}, e2[3] = {0.5, 0.0, 0.75};
    xc_tri(&c, e0, e1, e2);         /* edge-on to rays in x = 0.5 */
    const double dn[3] = {0.0, -0.0, -1.0};
    /* On the zero-area triangles: through them onto the grid at t = 2. */
    const double pts[][2] = {{-0.25, -0.25}, {0.0, 0.0}, {0.3125, -0.625}, {0.46875, -0.46875}, {-0.625, 0.625}};
    for (size_t i = 0; i < 5; ++i) {
        double o[3] = {pts[i][0], pts[i][1], 2.0};
        xc_ray(&c, o, dn, 0.0, INFINITY, grid_locate(&g, pts[i][0], pts[i][1]), 2.0, 0.0, 0);
    }
    /* Inside the needle near its wide end, and 2^-23 beside it. */
    double yin = (double)(float)(0.375 + w / 8), yout = (double)(float)(0.375 - w / 8);
    double oin[3] = {0.8125, yin, 2.0}, oout[3] = {0.8125, yout, 2.0};
    xc_ray(&c, oin, dn, 0.0, INFINITY, needle, 1.0, 0.0, 1);
    xc_ray(&c, oout, dn, 0.0, INFINITY, grid_locate(&g, 0.8125, yout), 2.0, 0.0, 1);
    /* Along the needle's long axis in its plane: edge-on, onto nothing. */
    double oax[3] = {-2.0, yin, 1.0}, dax[3] = {1.0, 0.0, 0.0};
    xc_ray(&c, oax, dax, 0.0, INFINITY, X_MISS, 0.0, 0.0, 1);
    /* Inside the sliver (width there ~9.4e-6, 4e-6 in) and beside it. */
    double ys = (double)(float)(0.875 + 4e-6), ysout = (double)(float)(0.875 - 4e-6);
    double osl[3] = {0.8125, ys, 2.0}, oslo[3] = {0.8125, ysout, 2.0};
    xc_ray(&c, osl, dn, 0.0, INFINITY, sliver, 0.5, 0.0, 1);
    xc_ray(&c, oslo, dn, 0.0, INFINITY, grid_locate(&g, 0.8125, ysout), 2.0, 0.0, 1);
    /* In the plane x = 0.5 of the edge-on triangle: passes it, onto the
     * grid line x = 0.5 (shared edge) at t = 2. */
    double oe[3] = {0.5, 0.0625, 2.0};
    xc_ray(&c, oe, dn, 0.0, INFINITY, X_ANY, 2.0, 0.0, 0);
    /* Across it horizontally (not in its plane): hits it at x = 0.5. */
    double oh[3] = {-1.5, 0.0625, 0.375}, dh[3] = {1.0, -0.0, 0.0};
    xc_ray(&c, oh, dh, 0.0, INFINITY, c.scene->num_triangles - 1, 2.0, 0.0, 0);
    run_case(&c, NULL);
    xc_free(&c);
}

/* ---- case: one point -------------------------------------------------------
 * All primitives at one point (zero extent on every axis: no division by
 * zero in any builder): every ray misses, also those through the point.
 * Then the same 64 point triangles with one real triangle below them. */
static void test_one_point(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    for (int with_floor = 0; with_floor < 2; ++with_floor) {
        xcase c;
        xc_init(&c, with_floor ? "point + floor" : "point", "analytic");
        const double p[3] = {0.5, 0.5, 0.5};
        for (int i = 0; i < 64; ++i)
            xc_tri(&c, p, p, p);
        uint32_t fl = 0;
        if (with_floor) {
            const double f0[3] = {-4, -4, -0.5}, f1[3] = {8, -4, -0.5}, f2[3] = {-4, 8, -0.5};
            fl = xc_tri(&c, f0, f1, f2);
        }
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    if (!dx && !dy && !dz)
                        continue;
                    /* From p - 2 d through the point. */
                    double d[3] = {dx ? dx : 0.0, dy ? dy : -0.0, dz ? dz : 0.0};
                    double o[3] = {0.5 - 2 * d[0], 0.5 - 2 * d[1], 0.5 - 2 * d[2]};
                    uint32_t prim = X_MISS;
                    double t = 0.0;
                    if (with_floor && dz != 0) {
                        /* floor plane z = -0.5, from above (o.z = 2.5) or
                         * below (o.z = -1.5): t = |o.z + 0.5| (the dominant
                         * axis may be x or y: a general shear) */
                        t = fabs(o[2] + 0.5);
                        prim = fl;
                    }
                    xc_ray(&c, o, d, 0.0, INFINITY, prim, t, 1e-6 * t, 0);
                }
        run_case(&c, NULL);
        xc_free(&c);
    }
}

/* ---- case: one triangle, empty, invalid rays ------------------------------
 * (0,0,0) (1,0,0) (0,1,0): inside, on its vertices and edges (hits), 2^-20
 * outside (misses), in its plane (edge-on: misses), from both sides. Rays
 * that can hit nothing: NaN or infinite components, zero direction,
 * tmax <= tmin, NaN interval. The empty scene: everything misses. */
static void test_one_triangle_and_empty(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    xcase c;
    xc_init(&c, "one-triangle", "analytic");
    const double v0[3] = {0, 0, 0}, v1[3] = {1, 0, 0}, v2[3] = {0, 1, 0};
    xc_tri(&c, v0, v1, v2);
    double e = 1.0 / 1048576.0;
    const double hitp[][2] = {{0.25, 0.25}, {0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0, 0.5}, {0.5, 0.5}, {0.125, 0.75}};
    const double missp[][2] = {{0.5 + e, 0.5}, {-e, 0.5}, {0.5, -e}, {1 + e, 0}, {-e, -e}, {2, 2}};
    for (int side = 0; side < 2; ++side) {
        double oz = side ? -1.0 : 1.0, d[3] = {side ? -0.0 : 0.0, 0.0, side ? 1.0 : -1.0};
        for (size_t i = 0; i < sizeof hitp / sizeof hitp[0]; ++i) {
            double o[3] = {hitp[i][0], hitp[i][1], oz};
            xc_ray(&c, o, d, 0.0, INFINITY, 0, 1.0, 0.0, 0);
        }
        for (size_t i = 0; i < sizeof missp / sizeof missp[0]; ++i) {
            double o[3] = {missp[i][0], missp[i][1], oz};
            xc_ray(&c, o, d, 0.0, INFINITY, X_MISS, 0.0, 0.0, 1);
        }
    }
    /* In the plane z = 0, across the triangle: edge-on. */
    double op[3] = {-1, 0.25, 0}, dp[3] = {1, 0, 0}, dq[3] = {1, 0.25, 0};
    xc_ray(&c, op, dp, 0.0, INFINITY, X_MISS, 0.0, 0.0, 0);
    xc_ray(&c, op, dq, 0.0, INFINITY, X_MISS, 0.0, 0.0, 0);
    /* Oblique hit, t exact: from (0.25, 0.25, 1) + (0.25, 0.125, -1) t. */
    double oo[3] = {0.125, 0.25, 1}, dd[3] = {0.25, 0.125, -1};
    xc_ray(&c, oo, dd, 0.0, INFINITY, 0, 1.0, 0.0, 0);
    /* Rays that can hit nothing, all aimed through (0.25, 0.25). */
    double nan = NAN, inf = INFINITY;
    const double bad[][8] = {
        {nan, 0.25, 1, 0, 0, 0, -1, inf}, {0.25, 0.25, 1, 0, nan, 0, -1, inf}, {0.25, 0.25, 1, 0, 0, 0, -inf, inf},
        {inf, 0.25, 1, 0, 0, 0, -1, inf}, {0.25, 0.25, 1, 0, 0, 0, 0, inf},   {0.25, 0.25, 1, 0, -0.0, -0.0, -0.0, inf},
        {0.25, 0.25, 1, 0.5, 0, 0, -1, 0.5}, {0.25, 0.25, 1, 2, 0, 0, -1, 0.5}, {0.25, 0.25, 1, nan, 0, 0, -1, inf},
        {0.25, 0.25, 1, 0, 0, 0, -1, nan}, {0.25, 0.25, 1, 0, 0, 0, -1, -inf}, {0.25, 0.25, 1, inf, 0, 0, -1, inf},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        double o[3] = {bad[i][0], bad[i][1], bad[i][2]}, d[3] = {bad[i][4], bad[i][5], bad[i][6]};
        xc_ray(&c, o, d, bad[i][3], bad[i][7], X_MISS, 0.0, 0.0, 1);
    }
    /* tmin = -inf is a valid interval: the hit at t = 1. */
    double o1[3] = {0.25, 0.25, 1}, d1[3] = {0, 0, -1};
    xc_ray(&c, o1, d1, -INFINITY, INFINITY, 0, 1.0, 0.0, 1);
    run_case(&c, NULL);

    /* The empty scene: the same rays, all misses. */
    xcase em;
    xc_init(&em, "empty", "analytic");
    for (uint32_t i = 0; i < c.n; ++i) {
        double o[3] = {c.rays[i].r.ox, c.rays[i].r.oy, c.rays[i].r.oz};
        double d[3] = {c.rays[i].r.dx, c.rays[i].r.dy, c.rays[i].r.dz};
        xc_ray(&em, o, d, c.rays[i].r.tmin, c.rays[i].r.tmax, X_MISS, 0.0, 0.0, 1);
    }
    run_case(&em, NULL);
    xc_free(&em);
    xc_free(&c);
}

/* ---- case: teapot in a stadium -------------------------------------------
 * Analytic: a 1000-unit room (12 axis-aligned triangles, faces at +-500)
 * around a 16 x 16 grid 1 unit across at the centre (z = 0). Rays down onto
 * the grid and beside it onto the floor at t = 510, and from the centre to
 * the walls. (The built-in "teapot-in-stadium", a 20,000-triangle torus in
 * a 1000 x 250 x 1000 room, is a scene of builtin_oracle and builtin_brute.) */
static void test_teapot_in_stadium(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    xcase c;
    xc_init(&c, "teapot-in-stadium (analytic)", "analytic");
    xgrid g = xc_grid(&c, 2, 0.0, -0.5, 0.5, 16);
    xgrid room[6];
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side)
            room[2 * axis + side] = xc_grid(&c, axis, side ? 500.0 : -500.0, -500.0, 500.0, 1);
    const double d[3] = {0.0, -0.0, -1.0};
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j) {
            double x = -0.59375 + i * 0.109375 + 0.0078125 * (j & 1), y = -0.578125 + j * 0.1015625;
            double o[3] = {x, y, 10.0};
            uint32_t id = grid_locate(&g, x, y);
            if (id == X_MISS)
                xc_ray(&c, o, d, 0.0, INFINITY, grid_locate(&room[4], x, y), 510.0, 0.0, 0);
            else
                xc_ray(&c, o, d, 0.0, INFINITY, id, 10.0, 0.0, 0);
        }
    /* From near the centre to each wall, axis-aligned: t = 500 - o. */
    const double o0[3] = {0.125, 0.25, 0.375};
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            double dir[3] = {0.0, -0.0, 0.0};
            dir[axis] = side ? 1.0 : -1.0;
            const xgrid *w = &room[2 * axis + side];
            double u = o0[(axis + 1) % 3], v = o0[(axis + 2) % 3];
            double t = side ? 500.0 - o0[axis] : 500.0 + o0[axis];
            /* The z- ray from above the grid hits the grid first. */
            if (axis == 2 && !side)
                xc_ray(&c, o0, dir, 0.0, INFINITY, grid_locate(&g, o0[0], o0[1]), o0[2], 0.0, 0);
            else
                xc_ray(&c, o0, dir, 0.0, INFINITY, grid_locate(w, u, v), t, 0.0, 0);
        }
    run_case(&c, NULL);
    xc_free(&c);
}

/* ---- case: watertight ------------------------------------------------------
 * A closed mesh with shared vertices (built-in sphere:3, 1280 triangles;
 * and the unit cube) hit through its shared edges and vertices: rays from
 * the centre through every vertex and every edge midpoint, 1024 random
 * directions from the centre, and rays from outside aimed at every vertex.
 * Every one must hit (zero misses). t from the double oracle (relative
 * 1e-5); the triangle: any whose plane and barycentrics agree. */
static void add_oracle_ray(xcase *c, const double o[3], const double d[3])
{
    sgrt_ray r = {(float)o[0], (float)o[1], (float)o[2], 0.0f, (float)d[0], (float)d[1], (float)d[2], INFINITY};
    sgrt_hit h;
    sgrt_oracle_closest(c->scene, &r, &h);
    /* A closed mesh around the origin: the oracle itself must hit. */
    assert_int_not_equal(h.prim, SGRT_NO_HIT);
    xc_ray(c, o, d, 0.0, INFINITY, X_ANY, h.t, 1e-5 * hit_scale(&r, h.t), 0);
}

static void watertight_mesh(const char *builtin, const double ctr[3])
{
    sgrt_scene *m = NULL;
    SGRT_ASSERT_OK(sgrt_scene_builtin(builtin, &m));
    xcase c;
    char name[64];
    snprintf(name, sizeof name, "watertight %s", builtin);
    xc_init(&c, name, "oracle");
    /* Keep the built-in mesh with its shared vertices. */
    sgrt_scene_destroy(c.scene);
    c.scene = m;
    for (uint32_t i = 0; i < m->num_vertices; ++i) {
        const float *v = &m->vertices[3 * i];
        double d[3] = {v[0] - ctr[0], v[1] - ctr[1], v[2] - ctr[2]};
        add_oracle_ray(&c, ctr, d);
        double o[3] = {ctr[0] + 3 * d[0], ctr[1] + 3 * d[1], ctr[2] + 3 * d[2]}, back[3] = {-d[0], -d[1], -d[2]};
        add_oracle_ray(&c, o, back);
    }
    for (uint32_t i = 0; i < m->num_triangles; ++i)
        for (int e = 0; e < 3; ++e) {
            const float *a = &m->vertices[3 * m->indices[3 * i + e]];
            const float *b = &m->vertices[3 * m->indices[3 * i + (e + 1) % 3]];
            if (m->indices[3 * i + e] > m->indices[3 * i + (e + 1) % 3])
                continue; /* each shared edge once */
            double d[3] = {0.5 * (a[0] + b[0]) - ctr[0], 0.5 * (a[1] + b[1]) - ctr[1], 0.5 * (a[2] + b[2]) - ctr[2]};
            add_oracle_ray(&c, ctr, d);
        }
    uint64_t seed = 1234;
    for (int i = 0; i < 1024; ++i) {
        float z = 2.0f * sgrt_test_rand(&seed) - 1.0f, phi = 6.2831853f * sgrt_test_rand(&seed);
        float r = sqrtf(fmaxf(0.0f, 1.0f - z * z));
        double d[3] = {r * cosf(phi), r * sinf(phi), z};
        add_oracle_ray(&c, ctr, d);
    }
    run_case(&c, NULL);
    xc_free(&c);
}

static void test_watertight(void **state)
{
    (void)state;
    sgrt_test_need_device(sgrt_test_context());
    const double origin[3] = {0, 0, 0}, half[3] = {0.5, 0.5, 0.5};
    watertight_mesh("sphere:3", origin);
    watertight_mesh("cube", half);
}

/* ---- case: deepest tree ---------------------------------------------------
 * 48 triangles shrinking by halves towards the origin (triangle i spans
 * [2^-i, 2^-i+1] in x): every split separates one triangle from the rest,
 * so each builder goes as deep as its depth limit lets it. First a depth
 * the builders must refuse (1000: a clear message, before any launch),
 * then (full tier) the deepest each accepts (tried 64, 48, 32, 25) with
 * leaf size 1, traced with the stack that tree needs: every triangle hit
 * from above at t = 1 (analytic), no stack overflow; then the default
 * parameters' trees. */
static void test_deepest_tree(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    xcase c;
    xc_init(&c, "deepest tree", "analytic");
    for (int i = 0; i < 48; ++i) {
        double a = ldexp(1.0, -i);
        const double p0[3] = {a, 0, 0}, p1[3] = {2 * a, 0, 0}, p2[3] = {a, a, 0};
        uint32_t id = xc_tri(&c, p0, p1, p2);
        /* From a height of a (so that the triangle is not below the
         * intersector's grazing threshold, 2^-21 of its distance), t = a. */
        double o[3] = {1.25 * a, 0.25 * a, a}, d[3] = {0.0, -0.0, -1.0};
        xc_ray(&c, o, d, 0.0, INFINITY, id, a, 0.0, 0);
        double ob[3] = {2.5 * a, 0.25 * a, a}; /* right of it: the previous (larger) one, or nothing */
        xc_ray(&c, ob, d, 0.0, INFINITY, i == 0 ? X_MISS : id - 1, a, 0.0, 0);
    }
    assert_int_equal(sgrt_scene_validate(c.scene, c.name), SGRT_OK);
    sgrt_accel *deepest[SGRT_ACCEL_COUNT] = {NULL};
    /* The deepest builds (the SG's takes seconds) and their programs, one
     * per tree and mode with the stack it needs, are of the full tier. */
    int full = sgrt_test_full_tier();
    for (size_t r = 0; r < NUM_ROWS; ++r) {
        if (!row_on(r))
            continue;
        sgrt_accel_type type = rows[r].type;
        if (type == SGRT_ACCEL_BRUTE)
            continue;
        sgrt_accel_params p = {0};
        sgrt_accel *a = NULL;
        p.max_depth = 1000;
        p.leaf_size = 1;
        sgrt_status st = sgrt_accel_build(c.scene, type, &p, &a);
        if (st == SGRT_OK) {
            sgrt_accel_info info;
            sgrt_accel_get_info(a, &info);
            print_message("%s accepts max depth 1000 (built depth %u, stack %u)\n", sgrt_accel_type_name(type),
                          info.max_depth, info.stack_size);
            sgrt_accel_destroy(a);
        } else {
            assert_true(st == SGRT_ERR_INVALID_ARGUMENT || st == SGRT_ERR_LIMIT);
            assert_non_null(strstr(sgrt_last_error(), "depth"));
            assert_non_null(strstr(sgrt_last_error(), "1000"));
        }
        if (!full)
            continue;
        const uint32_t tries[] = {64, 48, 32, 25};
        for (size_t k = 0; k < sizeof tries / sizeof tries[0]; ++k) {
            p.max_depth = tries[k];
            st = sgrt_accel_build(c.scene, type, &p, &a);
            if (st != SGRT_OK) {
                sgrt_clear_error();
                continue;
            }
            sgrt_accel_info info;
            sgrt_accel_get_info(a, &info);
            print_message("%s: max depth %u: built depth %u, stack %u entries, %.2f s\n", sgrt_accel_type_name(type),
                          tries[k], info.max_depth, info.stack_size, info.build_seconds);
            deepest[type] = a;
            break;
        }
        assert_int_equal(st, SGRT_OK);
    }
    (void)ctx;
    if (full)
        run_case_with(&c, NULL, deepest);
    else
        print_message("deepest trees with the stack each needs: full tier only (SGRT_TEST_TIER=full; "
                      "test_sg, test_lsg, test_bvh and test_kd check their deepest trees' stacks)\n");
    run_case(&c, NULL);
    xc_free(&c);
}

/* ---- cases on built-in scenes and ray sets ------------------------------
 * Each ray set is traced by every row; the oracle's answers and the
 * brute-force kernel's hits are computed once per set. */

/** Build every row over the scene (params NULL: defaults); a row left out
 *  by SGRT_TEST_STRUCTURES stays NULL, except the brute force (row 0, the
 *  reference of brute_all_rows). */
static void build_rows(const sgrt_scene *s, sgrt_accel *out[NUM_ROWS])
{
    for (size_t r = 0; r < NUM_ROWS; ++r) {
        out[r] = NULL;
        if (r == 0 || row_on(r))
            SGRT_ASSERT_OK(sgrt_accel_build(s, rows[r].type, NULL, &out[r]));
    }
}

static void destroy_rows(sgrt_accel *a[NUM_ROWS])
{
    for (size_t r = 0; r < NUM_ROWS; ++r)
        sgrt_accel_destroy(a[r]);
}

static void what_name(char *out, size_t cap, const char *set, size_t r, int occluded, int packet)
{
    snprintf(out, cap, "%s: %s%s%s", set, rows[r].name, packet ? " packet" : "", occluded ? " any-hit" : "");
}

/* Every row, closest and any hit, single-ray and packet kernel, against
 * the oracle (at most max_grazing rays grazing an edge may differ). */
static void oracle_all_rows(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel *a[NUM_ROWS], const char *set,
                            const sgrt_ray *rays, uint32_t n, uint32_t max_grazing)
{
    for (int occluded = 0; occluded < 2; ++occluded) {
        sgrt_hit *ref = sgrt_test_oracle_hits(s, rays, n, occluded);
        for (size_t r = 0; r < NUM_ROWS; ++r) {
            if (!row_on(r))
                continue;
            for (int packet = 0; packet < 2; ++packet) {
                sgrt_hit *got = sgrt_test_trace(ctx, s, a[r], rays, n, occluded, packet);
                char what[128];
                what_name(what, sizeof what, set, r, occluded, packet);
                sgrt_test_check_hits(s, rays, n, occluded, got, ref, max_grazing, what);
                free(got);
            }
        }
        free(ref);
    }
}

/* Every row hit for hit against the brute-force kernel (row 0). */
static void brute_all_rows(sgrt_context *ctx, const sgrt_scene *s, sgrt_accel *a[NUM_ROWS], const char *set,
                           const sgrt_ray *rays, uint32_t n)
{
    for (int occluded = 0; occluded < 2; ++occluded) {
        sgrt_hit *ref = sgrt_test_trace(ctx, s, a[0], rays, n, occluded, 0);
        for (size_t r = 1; r < NUM_ROWS; ++r) {
            if (!row_on(r))
                continue;
            for (int packet = 0; packet < 2; ++packet) {
                sgrt_hit *got = sgrt_test_trace(ctx, s, a[r], rays, n, occluded, packet);
                char what[128];
                what_name(what, sizeof what, set, r, occluded, packet);
                sgrt_test_compare_brute(s, rays, n, occluded, got, ref, rows[r].brute_fallback, what);
                free(got);
            }
        }
        free(ref);
    }
}

/* Built-in scenes: camera rays (4x4 tiles) and random rays. The oracle is
 * O(triangles) per ray: the stadium gets a small camera set here and its
 * large sets against the brute-force kernel (builtin_brute), where hits on
 * the huge floor at a shallow angle may differ from double precision by
 * more than the oracle's tolerance. At most `grazing` rays of a set may
 * graze an edge (0: none). */
static const struct {
    const char *name;
    uint32_t w, h, random, grazing;
} builtin_scenes[] = {
    {"cornell", 64, 48, 1024, 2},    {"random:300", 64, 48, 1024, 2}, {"random:2000", 64, 48, 2000, 2},
    {"one-triangle", 64, 48, 1024, 0}, {"empty", 64, 48, 1024, 0},    {"plane-grid", 64, 48, 1024, 2},
    {"teapot-in-stadium", 16, 12, 1024, 2}, {"sphere:3", 64, 48, 1024, 2}, {"point", 64, 48, 1024, 0},
    {"needles", 64, 48, 1024, 2},    {"huge", 64, 48, 1024, 2},       {"tiny", 64, 48, 1024, 2},
    {"cube", 64, 48, 1024, 2},
};
#define NUM_BUILTIN (sizeof builtin_scenes / sizeof builtin_scenes[0])

static void test_builtin_oracle(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    for (size_t i = 0; i < NUM_BUILTIN; ++i) {
        sgrt_scene *s = sgrt_test_builtin(builtin_scenes[i].name);
        uint32_t w = builtin_scenes[i].w, h = builtin_scenes[i].h, nr = builtin_scenes[i].random;
        sgrt_ray *cam = sgrt_test_camera_rays(s, w, h), *rnd = sgrt_test_random_rays(s, nr, 1234 + i);
        sgrt_accel *a[NUM_ROWS];
        build_rows(s, a);
        char set[96];
        snprintf(set, sizeof set, "%s camera %ux%u", builtin_scenes[i].name, w, h);
        oracle_all_rows(ctx, s, a, set, cam, w * h, builtin_scenes[i].grazing);
        snprintf(set, sizeof set, "%s random %u", builtin_scenes[i].name, nr);
        oracle_all_rows(ctx, s, a, set, rnd, nr, builtin_scenes[i].grazing);
        destroy_rows(a);
        free(cam);
        free(rnd);
        sgrt_scene_destroy(s);
    }
}

/* Every built-in scene's 64x48 camera rays, and 3000 random rays in the
 * stadium, hit for hit against the brute-force kernel. */
static void test_builtin_brute(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    for (size_t i = 0; i < NUM_BUILTIN; ++i) {
        const char *name = builtin_scenes[i].name;
        sgrt_scene *s = sgrt_test_builtin(name);
        sgrt_ray *cam = sgrt_test_camera_rays(s, 64, 48);
        sgrt_accel *a[NUM_ROWS];
        build_rows(s, a);
        char set[96];
        snprintf(set, sizeof set, "%s camera 64x48", name);
        brute_all_rows(ctx, s, a, set, cam, 64 * 48);
        if (strcmp(name, "teapot-in-stadium") == 0) {
            sgrt_ray *rnd = sgrt_test_random_rays(s, 3000, 23);
            brute_all_rows(ctx, s, a, "teapot-in-stadium random 3000", rnd, 3000);
            free(rnd);
        }
        destroy_rows(a);
        free(cam);
        sgrt_scene_destroy(s);
    }
}

/* The packet kernel gives the single-ray kernel's records bit for bit
 * (t, triangle, barycentrics) for closest hits and the same occlusion for
 * any hit: camera rays and a random set that is not a multiple of 16
 * (padding lanes). */
static void test_packet_equals_single(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    const char *names[] = {"cornell", "teapot-in-stadium"};
    for (size_t k = 0; k < 2; ++k) {
        sgrt_scene *s = sgrt_test_builtin(names[k]);
        sgrt_ray *sets[2] = {sgrt_test_camera_rays(s, 64, 48), sgrt_test_random_rays(s, 64 * 48 - 5, 99)};
        const uint32_t counts[2] = {64 * 48, 64 * 48 - 5};
        sgrt_accel *a[NUM_ROWS];
        build_rows(s, a);
        for (size_t r = 0; r < NUM_ROWS; ++r) {
            if (!row_on(r))
                continue;
            for (int occluded = 0; occluded < 2; ++occluded)
                for (int set = 0; set < 2; ++set) {
                    uint32_t n = counts[set];
                    sgrt_hit *h1 = sgrt_test_trace(ctx, s, a[r], sets[set], n, occluded, 0);
                    sgrt_hit *h2 = sgrt_test_trace(ctx, s, a[r], sets[set], n, occluded, 1);
                    for (uint32_t i = 0; i < n; ++i) {
                        int same = occluded ? (h1[i].prim == SGRT_NO_HIT) == (h2[i].prim == SGRT_NO_HIT)
                                            : memcmp(&h1[i], &h2[i], sizeof h1[i]) == 0;
                        if (!same)
                            fail_msg("%s %s%s set %d ray %u: single t=%.9g prim %u u=%.9g v=%.9g, packet t=%.9g "
                                     "prim %u u=%.9g v=%.9g",
                                     names[k], rows[r].name, occluded ? " any-hit" : "", set, i, (double)h1[i].t,
                                     h1[i].prim, (double)h1[i].u, (double)h1[i].v, (double)h2[i].t, h2[i].prim,
                                     (double)h2[i].u, (double)h2[i].v);
                    }
                    free(h1);
                    free(h2);
                }
        }
        destroy_rows(a);
        free(sets[0]);
        free(sets[1]);
        sgrt_scene_destroy(s);
    }
}

/* Every row against the oracle on one ray set of a built-in scene. */
static void oracle_set(sgrt_context *ctx, const char *scene, const char *set, const sgrt_ray *rays, uint32_t n,
                       uint32_t max_grazing)
{
    sgrt_scene *s = sgrt_test_builtin(scene);
    sgrt_accel *a[NUM_ROWS];
    build_rows(s, a);
    oracle_all_rows(ctx, s, a, set, rays, n, max_grazing);
    destroy_rows(a);
    sgrt_scene_destroy(s);
}

/* plane-grid (triangles in z = 0, shared edges on x and y lines): vertical
 * rays with +0.0 and -0.0 components through grid lines and cell interiors,
 * and rays lying in the grid's plane (edge-on: never hit). */
static void plane_grid_signed_zero(sgrt_context *ctx)
{
    const float zeros[2] = {0.0f, -0.0f};
    sgrt_ray rays[2 * 2 * 2 * 64 + 4];
    uint32_t n = 0;
    for (int zx = 0; zx < 2; ++zx)
        for (int zy = 0; zy < 2; ++zy)
            for (int side = 0; side < 2; ++side)
                for (int j = 0; j < 64; ++j) {
                    /* Points on grid lines (j even) and cell interiors (j odd). */
                    float x = -1.0f + (float)j / 32.0f, y = 1.0f - (float)j / 40.0f;
                    float dz = side ? -1.0f : 1.0f;
                    rays[n++] = (sgrt_ray){x, y, side ? 2.0f : -2.0f, 0.0f, zeros[zx], zeros[zy], dz, INFINITY};
                }
    oracle_set(ctx, "plane-grid", "plane-grid signed zeros", rays, n, 2);
    const sgrt_ray inplane[4] = {{-2.0f, 0.1f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, INFINITY},
                                 {-2.0f, 0.1f, -0.0f, 0.0f, 1.0f, -0.0f, 0.0f, INFINITY},
                                 {0.1f, -2.0f, 0.0f, 0.0f, 0.0f, 1.0f, -0.0f, INFINITY},
                                 {0.1f, 2.0f, 0.0f, 0.0f, -0.0f, -1.0f, 0.0f, INFINITY}};
    oracle_set(ctx, "plane-grid", "plane-grid in its plane", inplane, 4, 2);
}

/* plane-grid, whose box has zero height (every slab test there meets
 * (plane - o) * inf with plane == o): axis-parallel rays with +0.0 and
 * -0.0 components through grid vertices, edges and cells, rays starting on
 * the surface, rays in the plane z = 0 along x and y. */
static void plane_grid_axis_rays(sgrt_context *ctx)
{
    enum { G = 34 };
    sgrt_ray *rays = calloc(8 * G * G + 64, sizeof *rays);
    assert_non_null(rays);
    uint32_t n = 0;
    const float zeros[2] = {0.0f, -0.0f};
    for (int j = 0; j < G; ++j)
        for (int i = 0; i < G; ++i) {
            /* i/16 - 1 hits vertices and edges exactly; odd steps of 1/32 hit cell centres. */
            float x = -1.0625f + (float)i / 16.0f, y = -1.0625f + (float)j / 16.0f;
            float xc = x + 1.0f / 32.0f;
            for (int z = 0; z < 2; ++z) {
                rays[n++] = (sgrt_ray){x, y, 1.0f, 0.0f, zeros[z], zeros[1 - z], -1.0f, INFINITY};
                rays[n++] = (sgrt_ray){x, y, -1.0f, 0.0f, zeros[z], zeros[z], 1.0f, INFINITY};
                rays[n++] = (sgrt_ray){xc, y, 2.0f, 0.0f, zeros[z], zeros[1 - z], -0.5f, INFINITY};
                rays[n++] = (sgrt_ray){x, xc, 0.0f, 0.0f, zeros[z], zeros[z], 1.0f, INFINITY}; /* starts on the surface */
            }
        }
    for (int j = 0; j < 32; ++j) { /* in the plane z = 0, along x and y */
        float y = -1.0f + (float)j / 16.0f;
        rays[n++] = (sgrt_ray){-2.0f, y, 0.0f, 0.0f, 1.0f, 0.0f, -0.0f, INFINITY};
        rays[n++] = (sgrt_ray){y, 2.0f, -0.0f, 0.0f, -0.0f, -1.0f, 0.0f, INFINITY};
    }
    oracle_set(ctx, "plane-grid", "plane-grid axis rays", rays, n, 8);
    free(rays);
}

/* plane-grid: perpendicular rays through every grid vertex and edge
 * midpoint of a 64 x 64 lattice (watertight across leaves), rays starting
 * on the plane (tmin = 0 hits at t = 0, the oracle's rule), rays in it. */
static void plane_grid_lattice(sgrt_context *ctx)
{
    uint32_t cap = 4 * 65 * 65 + 64, n = 0;
    sgrt_ray *rays = calloc(cap, sizeof *rays);
    assert_non_null(rays);
    for (int j = 0; j <= 64; ++j)
        for (int i = 0; i <= 64; ++i) {
            float x = -1.0f + 2.0f * (float)i / 64.0f, y = -1.0f + 2.0f * (float)j / 64.0f;
            rays[n++] = (sgrt_ray){x, y, 1.0f, 0.0f, 0.0f, 0.0f, -1.0f, INFINITY};
            rays[n++] = (sgrt_ray){x, y, -2.0f, 0.0f, -0.0f, 0.0f, 1.0f, INFINITY};
            rays[n++] = (sgrt_ray){x * 0.99f, y * 0.99f, 0.0f, 0.0f, 0.0f, -0.0f, 1.0f, INFINITY};
            if (n + 1 < cap && (i & 7) == 0)
                rays[n++] = (sgrt_ray){x, y, 0.0f, 0.0f, 1.0f, (j & 1) ? 0.0f : 0.5f, 0.0f, INFINITY};
        }
    oracle_set(ctx, "plane-grid", "plane-grid lattice", rays, n, 2);
    free(rays);
}

/* The unit cube: rays in the planes of its faces (zero direction component
 * inside a slab's boundary plane), along its edges, and from surface points
 * inwards and outwards. */
static void cube_axis_rays(sgrt_context *ctx)
{
    sgrt_ray rays[512];
    uint32_t n = 0;
    const float coords[5] = {0.0f, 0.25f, 0.5f, 1.0f, -0.0f};
    for (int a = 0; a < 5; ++a)
        for (int b = 0; b < 5; ++b)
            for (int sgn = 0; sgn < 2; ++sgn) {
                float d = sgn ? -1.0f : 1.0f, z0 = sgn ? -0.0f : 0.0f;
                float start = sgn ? 2.0f : -1.0f;
                rays[n++] = (sgrt_ray){coords[a], coords[b], start, 0.0f, z0, z0, d, INFINITY};
                rays[n++] = (sgrt_ray){coords[a], start, coords[b], 0.0f, z0, d, z0, INFINITY};
                rays[n++] = (sgrt_ray){start, coords[a], coords[b], 0.0f, d, z0, z0, INFINITY};
                rays[n++] = (sgrt_ray){coords[a], coords[b], 0.0f, 0.0f, 0.1f, 0.2f, d, INFINITY};
            }
    assert_true(n <= 512);
    oracle_set(ctx, "cube", "cube axis rays", rays, n, 8);
}

static void test_axis_rays(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    plane_grid_signed_zero(ctx);
    plane_grid_axis_rays(ctx);
    plane_grid_lattice(ctx);
    cube_axis_rays(ctx);
}

/* Degenerate rays (zero direction, tmax <= tmin, NaN tmin) in the Cornell
 * box: misses with t = +inf, every row and kernel. */
static void test_degenerate_rays(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_builtin("cornell");
    const sgrt_ray rays[3] = {{0.5f, 0.5f, 0.5f, 0.0f, 0.0f, 0.0f, 0.0f, INFINITY},
                              {0.5f, 0.5f, 0.5f, 1.0f, 0.0f, 1.0f, 0.0f, 1.0f},
                              {0.5f, 0.5f, 0.5f, NAN, 0.0f, 1.0f, 0.0f, INFINITY}};
    sgrt_accel *a[NUM_ROWS];
    build_rows(s, a);
    for (size_t r = 0; r < NUM_ROWS; ++r) {
        if (!row_on(r))
            continue;
        for (int occluded = 0; occluded < 2; ++occluded)
            for (int packet = 0; packet < 2; ++packet) {
                sgrt_hit *h = sgrt_test_trace(ctx, s, a[r], rays, 3, occluded, packet);
                for (int i = 0; i < 3; ++i)
                    if (h[i].prim != SGRT_NO_HIT || !isinf(h[i].t))
                        fail_msg("%s%s%s: degenerate ray %d: prim %u t=%g", rows[r].name, packet ? " packet" : "",
                                 occluded ? " any-hit" : "", i, h[i].prim, (double)h[i].t);
                free(h);
            }
    }
    destroy_rows(a);
    sgrt_scene_destroy(s);
}

/* sphere:2 (a closed mesh, shared vertices): rays from an off-centre point
 * inside through every vertex and every edge midpoint, and from outside
 * through the same points towards it: none may escape (watertight
 * intersection, Woop et al. 2013). */
static void test_watertight_sphere(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_builtin("sphere:2");
    uint32_t n = s->num_vertices + 3 * s->num_triangles;
    sgrt_ray *rays = calloc(2 * (size_t)n, sizeof *rays);
    assert_non_null(rays);
    uint32_t k = 0;
    const float c[3] = {0.013f, -0.021f, 0.007f}; /* off-centre: no symmetry luck */
    for (uint32_t i = 0; i < s->num_vertices; ++i) {
        const float *p = &s->vertices[3 * i];
        rays[k++] = (sgrt_ray){c[0], c[1], c[2], 0.0f, p[0] - c[0], p[1] - c[1], p[2] - c[2], INFINITY};
    }
    for (uint32_t t = 0; t < s->num_triangles; ++t)
        for (int e = 0; e < 3; ++e) {
            const float *p = &s->vertices[3 * s->indices[3 * t + e]];
            const float *q = &s->vertices[3 * s->indices[3 * t + (e + 1) % 3]];
            float m[3] = {0.5f * (p[0] + q[0]), 0.5f * (p[1] + q[1]), 0.5f * (p[2] + q[2])};
            rays[k++] = (sgrt_ray){c[0], c[1], c[2], 0.0f, m[0] - c[0], m[1] - c[1], m[2] - c[2], INFINITY};
        }
    for (uint32_t i = 0; i < n; ++i) {
        sgrt_ray r = rays[i];
        rays[k++] = (sgrt_ray){c[0] + 3 * r.dx, c[1] + 3 * r.dy, c[2] + 3 * r.dz, 0.0f, -r.dx, -r.dy, -r.dz, INFINITY};
    }
    sgrt_accel *a[NUM_ROWS];
    build_rows(s, a);
    for (size_t r = 0; r < NUM_ROWS; ++r) {
        if (!row_on(r))
            continue;
        for (int packet = 0; packet < 2; ++packet) {
            sgrt_hit *h = sgrt_test_trace(ctx, s, a[r], rays, k, 0, packet);
            uint32_t misses = 0;
            for (uint32_t i = 0; i < k; ++i)
                misses += h[i].prim == SGRT_NO_HIT;
            if (misses)
                fail_msg("watertight sphere:2: %s%s: %u of %u rays escape", rows[r].name, packet ? " packet" : "",
                         misses, k);
            free(h);
        }
    }
    destroy_rows(a);
    free(rays);
    sgrt_scene_destroy(s);
}

/* sgrt_test_grid_scene (every triangle edge on a cell border of a uniform
 * grid), rays along the grid lines and random rays against the oracle,
 * and with far rays (from 1e5 away, where only the kernels' interval
 * widening keeps the hit's cell or box visited) hit for hit against the
 * brute-force kernel. The far rays found the SG, the BVH and the LSG
 * culling against an unwidened tmax (box.h SGRT_BOX_CULL). */
static void test_primitives_on_planes(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    sgrt_scene *s = sgrt_test_grid_scene(16);
    uint32_t n_near = 0, n = 0;
    sgrt_ray *rays = sgrt_test_grid_rays(s, &n_near, &n);
    sgrt_accel *a[NUM_ROWS];
    build_rows(s, a);
    oracle_all_rows(ctx, s, a, "grid lines", rays, n_near, 4);
    brute_all_rows(ctx, s, a, "grid lines and far rays", rays, n);
    destroy_rows(a);
    free(rays);
    sgrt_scene_destroy(s);
}

/* The head of ../shared/scenes, camera rays, closest and any hit (skipped
 * when the scene is not there). */
static void test_real_scene(void **state)
{
    (void)state;
    sgrt_context *ctx = sgrt_test_context();
    const char *path = SGRT_SOURCE_DIR "/../shared/scenes/head/head.obj.gz";
    FILE *f = fopen(path, "rb");
    if (!f) {
        print_message("skipping: no %s\n", path);
        skip();
    }
    fclose(f);
    sgrt_scene *s = NULL;
    sgrt_load_options lo = {0, 1};
    SGRT_ASSERT_OK(sgrt_scene_load(path, &lo, &s));
    sgrt_ray *cam = sgrt_test_camera_rays(s, 32, 24);
    sgrt_accel *a[NUM_ROWS];
    build_rows(s, a);
    oracle_all_rows(ctx, s, a, "head camera 32x24", cam, 32 * 24, 4);
    destroy_rows(a);
    free(cam);
    sgrt_scene_destroy(s);
}

/* Every device structure this build has is a row of the table. */
static void test_every_structure_has_a_row(void **state)
{
    (void)state;
    for (sgrt_accel_type type = 0; type < SGRT_ACCEL_COUNT; ++type) {
        if (!sgrt_accel_type_available(type))
            continue;
        int found = 0;
        for (size_t r = 0; r < NUM_ROWS; ++r)
            found |= rows[r].type == type && strcmp(rows[r].name, sgrt_accel_type_name(type)) == 0;
        if (!found)
            fail_msg("structure %s has no row in test_conformance.c's table", sgrt_accel_type_name(type));
    }
}

/* NaN and Inf in the input are rejected with a clear error (the scene
 * validation every loader runs). */
static void test_non_finite_input(void **state)
{
    (void)state;
    xcase c;
    xc_init(&c, "non-finite", "analytic");
    const double v0[3] = {0, 0, 0}, v1[3] = {1, 0, 0}, v2[3] = {0, 1, 0};
    xc_tri(&c, v0, v1, v2);
    const float bad[] = {NAN, INFINITY, -INFINITY};
    for (int i = 0; i < 3; ++i) {
        c.scene->vertices[4] = bad[i];
        assert_int_equal(sgrt_scene_validate(c.scene, "non-finite"), SGRT_ERR_PARSE);
        assert_non_null(strstr(sgrt_last_error(), "vertex 1 has a non-finite coordinate"));
    }
    xc_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_structure_has_a_row),
        cmocka_unit_test(test_builtin_oracle),
        cmocka_unit_test(test_builtin_brute),
        cmocka_unit_test(test_packet_equals_single),
        cmocka_unit_test(test_axis_rays),
        cmocka_unit_test(test_degenerate_rays),
        cmocka_unit_test(test_watertight_sphere),
        cmocka_unit_test(test_primitives_on_planes),
        cmocka_unit_test(test_real_scene),
        cmocka_unit_test(test_layers),
        cmocka_unit_test(test_layers_scaled),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_one_point),
        cmocka_unit_test(test_one_triangle_and_empty),
        cmocka_unit_test(test_teapot_in_stadium),
        cmocka_unit_test(test_watertight),
        cmocka_unit_test(test_deepest_tree),
        cmocka_unit_test(test_non_finite_input),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    sgrt_test_context_release();
    return rc;
}
