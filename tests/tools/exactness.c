/* exactness.c — mismatches of every structure and of Embree against the
 * double-precision host oracle on the ray classes of the exactness suite
 * (tests/support/exact_rays.h; scripts/bench-exactness.sh runs it and
 * docs/exactness.md has the figures).
 *
 *   sgrt_exactness SCENE CLASS [--rays N] [--sample K] [--scale X] [--oracle FILE] [--accel LIST]
 *
 * SCENE: a scene file or builtin:NAME; --scale X multiplies its vertices
 * and camera by X.
 * CLASS: telephoto:UNITS:FOV (the scene camera's direction, UNITS from the
 * box centre, FOV degrees, N = W x H at 4:3), far:UNITS (N rays from origins
 * UNITS from the box centre aimed into the box), edges:DIST:FIRST (N rays
 * aimed at vertices and edge midpoints of triangles FIRST.. from DIST away,
 * inside the box), bounce (one diffuse bounce from each hit of the scene
 * camera's primary rays at 1024 x 768, traced with the BVH). --sample K
 * keeps every K-th ray (the oracle is a brute force); --oracle FILE keeps
 * the oracle's hits of the rays in FILE for the next run. One markdown row per
 * structure and kernel: rays, differ (hit/miss or t beyond the oracle's
 * tolerance), interior hits lost (oracle barycentrics all >= 1e-3, missed
 * or reported farther), t beyond 1e-5 relative (|cos| >= 1e-3, same
 * triangle), worst relative t error. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "accel/accel.h"
#include "reference/embree.h"
#include "cl/context.h"
#include "cl/trace_internal.h"
#include "exact_rays.h"
#include "render/rays.h"
#include "scene/scene.h"

static int die(const char *what)
{
    fprintf(stderr, "sgrt_exactness: %s: %s\n", what, sgrt_last_error());
    return 1;
}

static void row(const char *cls, const char *accel, const char *kernel, const sgrt_scene *s, const sgrt_ray *rays,
                const sgrt_hit *ref, const sgrt_hit *got, uint32_t n)
{
    sgrt_xr_tally t;
    sgrt_xr_compare(s, rays, ref, got, n, &t);
    printf("| %s | %s | %s | %u | %u | %u / %u | %u / %u | %.3g |\n", cls, accel, kernel, t.rays, t.differ,
           t.interior_lost, t.interior, t.t_bad, t.t_checked, t.t_worst);
    if (getenv("SGRT_EXACTNESS_VERBOSE") && t.first_bad < n) {
        const sgrt_ray *r = &rays[t.first_bad];
        const sgrt_hit *a = &got[t.first_bad], *b = &ref[t.first_bad];
        double mb = 0.0, cs = 0.0;
        if (b->prim != SGRT_NO_HIT)
            sgrt_xr_hit_shape(s, r, b, &mb, &cs);
        fprintf(stderr, "  first: ray %u o %.9g %.9g %.9g d %.9g %.9g %.9g: got prim %u t %.9g, oracle prim %u t %.9g "
                        "(u %.3g v %.3g min bary %.3g cos %.3g)\n",
                t.first_bad, (double)r->ox, (double)r->oy, (double)r->oz, (double)r->dx, (double)r->dy,
                (double)r->dz, a->prim, (double)a->t, b->prim, (double)b->t, (double)b->u, (double)b->v, mb, cs);
        fprintf(stderr, "  ray %a %a %a %a %a %a\n", (double)r->ox, (double)r->oy, (double)r->oz, (double)r->dx,
                (double)r->dy, (double)r->dz);
        uint32_t pr[2] = {a->prim, b->prim};
        for (int q = 0; q < 2; ++q)
            if (pr[q] < s->num_triangles)
                for (int k = 0; k < 3; ++k) {
                    const float *v = &s->vertices[3 * s->indices[3 * pr[q] + (uint32_t)k]];
                    fprintf(stderr, "  tri %u v%d %a %a %a\n", pr[q], k, (double)v[0], (double)v[1], (double)v[2]);
                }
    }
    fflush(stdout);
}

/** The command line: SCENE CLASS and the options. */
typedef struct options {
    const char *scene, *cls, *oracle_file, *accels;
    uint32_t nrays, sample;
    double scale;
} options;

/* Parse argv; returns 0, or the exit status (2) after a message. */
static int parse_options(int argc, char **argv, options *o)
{
    if (argc < 3) {
        fprintf(stderr, "usage: sgrt_exactness SCENE CLASS [--rays N] [--sample K] [--scale X] [--oracle FILE] [--accel LIST]\n");
        return 2;
    }
    *o = (options){argv[1], argv[2], NULL, "brute,sg,sg-sah,lsg,lsg-sah,bvh,kd,embree", 100000, 1, 1.0};
    for (int i = 3; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--rays") == 0)
            o->nrays = (uint32_t)strtoul(argv[i + 1], NULL, 10);
        else if (strcmp(argv[i], "--sample") == 0)
            o->sample = (uint32_t)strtoul(argv[i + 1], NULL, 10);
        else if (strcmp(argv[i], "--scale") == 0)
            o->scale = strtod(argv[i + 1], NULL);
        else if (strcmp(argv[i], "--oracle") == 0)
            o->oracle_file = argv[i + 1];
        else if (strcmp(argv[i], "--accel") == 0)
            o->accels = argv[i + 1];
        else {
            fprintf(stderr, "sgrt_exactness: unknown option '%s'\n", argv[i]);
            return 2;
        }
    }
    if (o->sample == 0)
        o->sample = 1;
    return 0;
}

/* The scene file or builtin:NAME, vertices and camera times scale; NULL
 * on an error (sgrt_last_error). */
static sgrt_scene *load_scene(const char *name, double scale)
{
    sgrt_scene *s = NULL;
    if (strncmp(name, "builtin:", 8) == 0 ? sgrt_scene_builtin(name + 8, &s) != SGRT_OK
                                           : sgrt_scene_load(name, NULL, &s) != SGRT_OK)
        return NULL;
    if (scale != 1.0) {
        for (uint32_t i = 0; i < 3 * s->num_vertices; ++i)
            s->vertices[i] = (float)(s->vertices[i] * scale);
        for (int k = 0; k < 3; ++k) {
            s->camera.eye[k] = (float)(s->camera.eye[k] * scale);
            s->camera.look_at[k] = (float)(s->camera.look_at[k] * scale);
        }
    }
    return s;
}

/* The vertices' bounding box and its diagonal. */
static double scene_box(const sgrt_scene *s, double lo[3], double hi[3])
{
    double diam = 0.0;
    for (int k = 0; k < 3; ++k)
        lo[k] = INFINITY, hi[k] = -INFINITY;
    for (uint32_t i = 0; i < s->num_vertices; ++i)
        for (int k = 0; k < 3; ++k) {
            lo[k] = fmin(lo[k], s->vertices[3 * i + k]);
            hi[k] = fmax(hi[k], s->vertices[3 * i + k]);
        }
    for (int k = 0; k < 3; ++k)
        diam += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    return sqrt(diam);
}

/* telephoto:UNITS:FOV: the scene camera's direction (eye - look_at) from
 * UNITS away from the box centre, about nrays primary rays at 4:3. */
static int telephoto_rays(const sgrt_scene *s, double units, double fov, uint32_t nrays, sgrt_ray **rays,
                          uint32_t *n)
{
    double lo[3], hi[3];
    scene_box(s, lo, hi);
    uint32_t w = (uint32_t)sqrt(nrays * 4.0 / 3.0) / 4 * 4, h = w * 3 / 4 / 4 * 4;
    sgrt_scene tmp = *s;
    double dir[3], len = 0.0;
    for (int k = 0; k < 3; ++k) {
        dir[k] = (double)s->camera.eye[k] - s->camera.look_at[k];
        len += dir[k] * dir[k];
    }
    len = sqrt(len);
    for (int k = 0; k < 3; ++k) {
        double c = 0.5 * (lo[k] + hi[k]);
        tmp.camera.eye[k] = (float)(c + units * dir[k] / len);
        tmp.camera.look_at[k] = (float)c;
    }
    tmp.camera.fov_deg = (float)fov;
    if (sgrt_rays_primary(&tmp, w, h, rays, n) != SGRT_OK)
        return die("rays");
    return 0;
}

/* bounce: one diffuse bounce from each hit of the scene camera's primary
 * rays at 1024 x 768, traced with the BVH. */
static int bounce_rays(sgrt_context *ctx, const sgrt_scene *s, sgrt_ray **rays, uint32_t *n)
{
    sgrt_ray *prim = NULL;
    uint32_t np = 0;
    sgrt_accel *bvh = NULL;
    sgrt_device_scene *ds = NULL;
    if (sgrt_rays_primary(s, 1024, 768, &prim, &np) != SGRT_OK || sgrt_accel_build(s, SGRT_ACCEL_BVH, NULL, &bvh) ||
        sgrt_device_scene_create(ctx, s, bvh, 0u, &ds) != SGRT_OK)
        return die("primary rays");
    sgrt_hit *ph = malloc(np * sizeof *ph);
    if (!ph || sgrt_trace_device(ds, prim, np, 0, ph, NULL, NULL) != SGRT_OK)
        return die("primary trace");
    *rays = sgrt_xr_bounce(s, prim, ph, np, 107, n);
    free(ph);
    free(prim);
    sgrt_device_scene_destroy(ds);
    sgrt_accel_destroy(bvh);
    return 0;
}

/* The rays of the class (then every sample-th of them); returns 0, or the
 * exit status after a message. */
static int class_rays(sgrt_context *ctx, const sgrt_scene *s, const options *o, sgrt_ray **rays, uint32_t *n)
{
    double lo[3], hi[3], diam = scene_box(s, lo, hi);
    double a1 = 0.0, a2 = 0.0;
    uint32_t a3 = 0;
    int rc = 0;
    *rays = NULL;
    *n = 0;
    if (sscanf(o->cls, "telephoto:%lf:%lf", &a1, &a2) == 2) {
        rc = telephoto_rays(s, a1, a2, o->nrays, rays, n);
    } else if (sscanf(o->cls, "far:%lf", &a1) == 1) {
        *rays = sgrt_xr_far_origins(s, a1 / diam, o->nrays, 101);
        *n = o->nrays;
    } else if (sscanf(o->cls, "edges:%lf:%u", &a1, &a3) == 2) {
        *rays = sgrt_xr_edge_rays(s, a3, s->num_triangles - a3, a1, 1, o->nrays, 103);
        *n = o->nrays;
    } else if (strcmp(o->cls, "bounce") == 0) {
        rc = bounce_rays(ctx, s, rays, n);
    } else {
        fprintf(stderr, "sgrt_exactness: unknown class '%s'\n", o->cls);
        return 2;
    }
    if (rc)
        return rc;
    if (!*rays)
        return die("rays");
    if (o->sample > 1) {
        uint32_t m = 0;
        for (uint32_t i = 0; i < *n; i += o->sample)
            (*rays)[m++] = (*rays)[i];
        *n = m;
    }
    return 0;
}

/* The oracle's hits of the rays: read from oracle_file when it holds these
 * rays, else computed (and written there when it is named; a before/after
 * comparison traces the same rays). NULL when out of memory. */
static sgrt_hit *oracle_hits(const sgrt_scene *s, const sgrt_ray *rays, uint32_t n, const char *oracle_file)
{
    sgrt_hit *ref = NULL;
    FILE *of = oracle_file ? fopen(oracle_file, "rb") : NULL;
    if (of) {
        ref = malloc((n ? n : 1) * sizeof *ref);
        sgrt_ray *kept = malloc((n ? n : 1) * sizeof *kept);
        uint32_t kn = 0;
        int ok = ref && kept && fread(&kn, sizeof kn, 1, of) == 1 && kn == n && fread(kept, sizeof *kept, n, of) == n &&
                 memcmp(kept, rays, n * sizeof *rays) == 0 && fread(ref, sizeof *ref, n, of) == n;
        fclose(of);
        free(kept);
        if (!ok) {
            free(ref);
            ref = NULL;
        }
    }
    if (!ref) {
        ref = sgrt_xr_oracle(s, rays, n);
        if (ref && oracle_file && (of = fopen(oracle_file, "wb")) != NULL) {
            fwrite(&n, sizeof n, 1, of);
            fwrite(rays, sizeof *rays, n, of);
            fwrite(ref, sizeof *ref, n, of);
            fclose(of);
        }
    }
    return ref;
}

/* Embree's rows (single and packet16); a scene Embree refuses is said and
 * left out. Returns 0 or the exit status. */
static int embree_rows(const char *cls, const sgrt_scene *s, const sgrt_ray *rays, const sgrt_hit *ref,
                       sgrt_hit *got, uint32_t n)
{
    sgrt_embree *e = NULL;
    if (sgrt_embree_create(s, 0, &e) != SGRT_OK) {
        fprintf(stderr, "sgrt_exactness: embree: %s\n", sgrt_last_error());
        sgrt_clear_error();
        return 0;
    }
    for (int packet = 0; packet < 2; ++packet) {
        if (sgrt_embree_trace(e, rays, n, 0, packet, got, NULL) != SGRT_OK)
            return die("embree trace");
        row(cls, "embree", packet ? "packet16" : "single", s, rays, ref, got, n);
    }
    sgrt_embree_destroy(e);
    return 0;
}

/* One structure's rows (single-ray and packet kernel, where it has one). */
static int accel_rows(sgrt_context *ctx, const char *cls, const char *name, const sgrt_scene *s,
                      const sgrt_ray *rays, const sgrt_hit *ref, sgrt_hit *got, uint32_t n)
{
    sgrt_accel_type type;
    if (sgrt_accel_type_parse(name, &type) != SGRT_OK)
        return die(name);
    sgrt_accel *a = NULL;
    sgrt_device_scene *ds = NULL;
    if (sgrt_accel_build(s, type, NULL, &a) != SGRT_OK || sgrt_device_scene_create(ctx, s, a, 0u, &ds) != SGRT_OK)
        return die(name);
    for (int packet = 0; packet < 2; ++packet) {
        sgrt_status st = sgrt_trace_device(ds, rays, n, packet, got, NULL, NULL);
        if (st == SGRT_ERR_UNSUPPORTED) {
            sgrt_clear_error();
            continue;
        }
        if (st != SGRT_OK)
            return die("trace");
        row(cls, name, packet ? "packet" : "single", s, rays, ref, got, n);
    }
    sgrt_device_scene_destroy(ds);
    sgrt_accel_destroy(a);
    return 0;
}

/* The rows of every structure of the comma-separated list, in its order. */
static int all_rows(sgrt_context *ctx, const options *o, const sgrt_scene *s, const sgrt_ray *rays,
                    const sgrt_hit *ref, sgrt_hit *got, uint32_t n)
{
    char list[256];
    snprintf(list, sizeof list, "%s", o->accels);
    for (char *tok = strtok(list, ","); tok; tok = strtok(NULL, ",")) {
        int rc = strcmp(tok, "embree") == 0 ? embree_rows(o->cls, s, rays, ref, got, n)
                                            : accel_rows(ctx, o->cls, tok, s, rays, ref, got, n);
        if (rc)
            return rc;
    }
    return 0;
}

int main(int argc, char **argv)
{
    options o;
    int rc = parse_options(argc, argv, &o);
    if (rc)
        return rc;
    sgrt_scene *s = load_scene(o.scene, o.scale);
    if (!s)
        return die(o.scene);
    sgrt_context *ctx = NULL;
    if (sgrt_context_create(NULL, &ctx) != SGRT_OK)
        return die("OpenCL context");
    sgrt_ray *rays = NULL;
    uint32_t n = 0;
    if ((rc = class_rays(ctx, s, &o, &rays, &n)) != 0)
        return rc;
    sgrt_hit *ref = oracle_hits(s, rays, n, o.oracle_file), *got = malloc((n ? n : 1) * sizeof *got);
    if (!ref || !got)
        return die("memory");
    if ((rc = all_rows(ctx, &o, s, rays, ref, got, n)) != 0)
        return rc;
    free(ref);
    free(got);
    free(rays);
    sgrt_context_destroy(ctx);
    sgrt_scene_destroy(s);
    return 0;
}
