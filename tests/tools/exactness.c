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

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: sgrt_exactness SCENE CLASS [--rays N] [--sample K] [--scale X] [--oracle FILE] [--accel LIST]\n");
        return 2;
    }
    uint32_t nrays = 100000, sample = 1;
    double scale = 1.0;
    const char *oracle_file = NULL;
    const char *accels = "brute,sg,sg-sah,lsg,lsg-sah,bvh,kd,embree";
    for (int i = 3; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--rays") == 0)
            nrays = (uint32_t)strtoul(argv[i + 1], NULL, 10);
        else if (strcmp(argv[i], "--sample") == 0)
            sample = (uint32_t)strtoul(argv[i + 1], NULL, 10);
        else if (strcmp(argv[i], "--scale") == 0)
            scale = strtod(argv[i + 1], NULL);
        else if (strcmp(argv[i], "--oracle") == 0)
            oracle_file = argv[i + 1];
        else if (strcmp(argv[i], "--accel") == 0)
            accels = argv[i + 1];
        else {
            fprintf(stderr, "sgrt_exactness: unknown option '%s'\n", argv[i]);
            return 2;
        }
    }
    if (sample == 0)
        sample = 1;
    sgrt_scene *s = NULL;
    if (strncmp(argv[1], "builtin:", 8) == 0 ? sgrt_scene_builtin(argv[1] + 8, &s) != SGRT_OK
                                              : sgrt_scene_load(argv[1], NULL, &s) != SGRT_OK)
        return die(argv[1]);
    if (scale != 1.0) {
        for (uint32_t i = 0; i < 3 * s->num_vertices; ++i)
            s->vertices[i] = (float)(s->vertices[i] * scale);
        for (int k = 0; k < 3; ++k) {
            s->camera.eye[k] = (float)(s->camera.eye[k] * scale);
            s->camera.look_at[k] = (float)(s->camera.look_at[k] * scale);
        }
    }
    sgrt_context *ctx = NULL;
    if (sgrt_context_create(NULL, &ctx) != SGRT_OK)
        return die("OpenCL context");
    const char *cls = argv[2];
    sgrt_ray *rays = NULL;
    uint32_t n = 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, diam = 0.0;
    for (uint32_t i = 0; i < s->num_vertices; ++i)
        for (int k = 0; k < 3; ++k) {
            lo[k] = fmin(lo[k], s->vertices[3 * i + k]);
            hi[k] = fmax(hi[k], s->vertices[3 * i + k]);
        }
    for (int k = 0; k < 3; ++k)
        diam += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    diam = sqrt(diam);
    double a1 = 0.0, a2 = 0.0;
    uint32_t a3 = 0;
    if (sscanf(cls, "telephoto:%lf:%lf", &a1, &a2) == 2) {
        uint32_t w = (uint32_t)sqrt(nrays * 4.0 / 3.0) / 4 * 4, h = w * 3 / 4 / 4 * 4;
        /* Along the scene camera's direction: eye - look_at. */
        sgrt_scene tmp = *s;
        double dir[3], len = 0.0;
        for (int k = 0; k < 3; ++k) {
            dir[k] = (double)s->camera.eye[k] - s->camera.look_at[k];
            len += dir[k] * dir[k];
        }
        len = sqrt(len);
        for (int k = 0; k < 3; ++k) {
            double c = 0.5 * (lo[k] + hi[k]);
            tmp.camera.eye[k] = (float)(c + a1 * dir[k] / len);
            tmp.camera.look_at[k] = (float)c;
        }
        tmp.camera.fov_deg = (float)a2;
        if (sgrt_rays_primary(&tmp, w, h, &rays, &n) != SGRT_OK)
            return die("rays");
    } else if (sscanf(cls, "far:%lf", &a1) == 1) {
        rays = sgrt_xr_far_origins(s, a1 / diam, nrays, 101);
        n = nrays;
    } else if (sscanf(cls, "edges:%lf:%u", &a1, &a3) == 2) {
        rays = sgrt_xr_edge_rays(s, a3, s->num_triangles - a3, a1, 1, nrays, 103);
        n = nrays;
    } else if (strcmp(cls, "bounce") == 0) {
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
        rays = sgrt_xr_bounce(s, prim, ph, np, 107, &n);
        free(ph);
        free(prim);
        sgrt_device_scene_destroy(ds);
        sgrt_accel_destroy(bvh);
    } else {
        fprintf(stderr, "sgrt_exactness: unknown class '%s'\n", cls);
        return 2;
    }
    if (!rays)
        return die("rays");
    if (sample > 1) {
        uint32_t m = 0;
        for (uint32_t i = 0; i < n; i += sample)
            rays[m++] = rays[i];
        n = m;
    }
    /* --oracle FILE: the oracle's hits of these rays, kept between runs (a
     * before/after comparison traces the same rays). */
    sgrt_hit *ref = NULL, *got = malloc((n ? n : 1) * sizeof *got);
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
    if (!ref || !got)
        return die("memory");
    char list[256];
    snprintf(list, sizeof list, "%s", accels);
    for (char *tok = strtok(list, ","); tok; tok = strtok(NULL, ",")) {
        if (strcmp(tok, "embree") == 0) {
            sgrt_embree *e = NULL;
            if (sgrt_embree_create(s, 0, &e) != SGRT_OK) {
                fprintf(stderr, "sgrt_exactness: embree: %s\n", sgrt_last_error());
                sgrt_clear_error();
                continue;
            }
            for (int packet = 0; packet < 2; ++packet) {
                if (sgrt_embree_trace(e, rays, n, 0, packet, got, NULL) != SGRT_OK)
                    return die("embree trace");
                row(cls, "embree", packet ? "packet16" : "single", s, rays, ref, got, n);
            }
            sgrt_embree_destroy(e);
            continue;
        }
        sgrt_accel_type type;
        if (sgrt_accel_type_parse(tok, &type) != SGRT_OK)
            return die(tok);
        sgrt_accel *a = NULL;
        sgrt_device_scene *ds = NULL;
        if (sgrt_accel_build(s, type, NULL, &a) != SGRT_OK || sgrt_device_scene_create(ctx, s, a, 0u, &ds) != SGRT_OK)
            return die(tok);
        for (int packet = 0; packet < 2; ++packet) {
            sgrt_status st = sgrt_trace_device(ds, rays, n, packet, got, NULL, NULL);
            if (st == SGRT_ERR_UNSUPPORTED) {
                sgrt_clear_error();
                continue;
            }
            if (st != SGRT_OK)
                return die("trace");
            row(cls, tok, packet ? "packet" : "single", s, rays, ref, got, n);
        }
        sgrt_device_scene_destroy(ds);
        sgrt_accel_destroy(a);
    }
    free(ref);
    free(got);
    free(rays);
    sgrt_context_destroy(ctx);
    sgrt_scene_destroy(s);
    return 0;
}
