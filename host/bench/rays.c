/* rays.c — the ray sets of a benchmark run: camera, shadow and diffuse
 * rays generated on the host (host/render/rays.c) so that every structure
 * traces the very same rays, or the rays of a .rays file; each set keeps
 * the oracle's answers on its check sample once they are made (target.c). */
#include <stdlib.h>
#include <string.h>

#include "bench/bench_internal.h"
#include "cl/device_scene.h"
#include "cl/trace_internal.h"
#include "render/rays.h"
#include "util/error.h"
#include "util/rayfile.h"

#define SGRT_BENCH_MAX_SETS 4

struct sgrt_bench_rays {
    const sgrt_scene *scene;
    uint32_t check; /**< rays of each set compared with the oracle */
    sgrt_bench_set sets[SGRT_BENCH_MAX_SETS];
    uint32_t nsets;
};

/* Build rays for the non-primary modes from the primary hits of the
 * reference structure, so that every accel traces the same rays. */
static sgrt_status make_sets(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *ref,
                             const sgrt_bench_rays_options *o, sgrt_bench_set *sets, uint32_t *nsets)
{
    sgrt_status st;
    *nsets = 0;
    if (o->rays_path) {
        sets[0].mode = "file";
        sets[0].occluded = o->occluded;
        if ((st = sgrt_rays_read(o->rays_path, &sets[0].rays, &sets[0].count)) != SGRT_OK)
            return st;
        *nsets = 1;
        return SGRT_OK;
    }
    sgrt_ray *primary = NULL;
    uint32_t np = 0;
    if ((st = sgrt_rays_primary(scene, scene->width, scene->height, &primary, &np)) != SGRT_OK)
        return st;
    const char *modes = o->modes ? o->modes : "primary";
    int want_shadow = strstr(modes, "shadow") != NULL, want_diffuse = strstr(modes, "diffuse") != NULL;
    sgrt_hit *hits = NULL;
    if (want_shadow || want_diffuse) {
        sgrt_device_scene *ds = NULL;
        hits = sgrt_malloc((size_t)np * sizeof *hits, "primary hits");
        if (!hits)
            st = SGRT_ERR_OUT_OF_MEMORY;
        if (st == SGRT_OK && (st = sgrt_device_scene_create(ctx, scene, ref, 0, &ds)) == SGRT_OK)
            st = sgrt_trace_device(ds, primary, np, 0, hits, NULL, NULL);
        sgrt_device_scene_destroy(ds);
    }
    if (st == SGRT_OK && strstr(modes, "primary"))
        sets[(*nsets)++] = (sgrt_bench_set){.mode = "primary", .rays = primary, .count = np, .occluded = 0},
        primary = NULL;
    if (st == SGRT_OK && want_shadow) {
        sgrt_bench_set *r = &sets[(*nsets)++];
        *r = (sgrt_bench_set){.mode = "shadow", .occluded = 1};
        st = sgrt_rays_shadow(scene, primary ? primary : sets[0].rays, hits, np, &r->rays, &r->count);
    }
    if (st == SGRT_OK && want_diffuse) {
        sgrt_bench_set *r = &sets[(*nsets)++];
        *r = (sgrt_bench_set){.mode = "diffuse", .occluded = 0};
        st = sgrt_rays_diffuse(scene, primary ? primary : sets[0].rays, hits, np, 1234, &r->rays, &r->count);
    }
    free(primary);
    free(hits);
    return st;
}

sgrt_status sgrt_bench_rays_create(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *reference,
                                   const sgrt_bench_rays_options *options, sgrt_bench_rays **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_bench_rays_create: out is NULL");
    *out = NULL;
    sgrt_bench_rays_options o = {0};
    if (options)
        o = *options;
    if (!scene || (!o.rays_path && !ctx))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_bench_rays_create: NULL scene or context");
    sgrt_bench_rays *r = sgrt_calloc(1, sizeof *r, "ray sets");
    if (!r)
        return SGRT_ERR_OUT_OF_MEMORY;
    r->scene = scene;
    r->check = o.check;
    sgrt_status st = make_sets(ctx, scene, reference, &o, r->sets, &r->nsets);
    if (st != SGRT_OK) {
        sgrt_bench_rays_destroy(r);
        return st;
    }
    *out = r;
    return SGRT_OK;
}

sgrt_bench_set *sgrt_bench_rays_set(sgrt_bench_rays *r, uint32_t set)
{
    return r && set < r->nsets ? &r->sets[set] : NULL;
}

static const sgrt_bench_set *set_of(const sgrt_bench_rays *r, uint32_t set)
{
    return r && set < r->nsets ? &r->sets[set] : NULL;
}

const sgrt_scene *sgrt_bench_rays_scene(const sgrt_bench_rays *r) { return r ? r->scene : NULL; }
uint32_t sgrt_bench_rays_check(const sgrt_bench_rays *r) { return r ? r->check : 0; }
uint32_t sgrt_bench_rays_sets(const sgrt_bench_rays *r) { return r ? r->nsets : 0; }

const char *sgrt_bench_rays_mode(const sgrt_bench_rays *r, uint32_t set)
{
    const sgrt_bench_set *s = set_of(r, set);
    return s ? s->mode : "";
}

uint32_t sgrt_bench_rays_count(const sgrt_bench_rays *r, uint32_t set)
{
    const sgrt_bench_set *s = set_of(r, set);
    return s ? s->count : 0;
}

uint32_t sgrt_bench_rays_checked(const sgrt_bench_rays *r, uint32_t set)
{
    const sgrt_bench_set *s = set_of(r, set);
    return s ? s->oracle.samples : 0;
}

void sgrt_bench_rays_destroy(sgrt_bench_rays *r)
{
    if (!r)
        return;
    /* A failed make_sets may leave a counted set without rays: free(NULL). */
    for (uint32_t i = 0; i < SGRT_BENCH_MAX_SETS; ++i) {
        free(r->sets[i].rays);
        sgrt_bench_reference_free(&r->sets[i].oracle);
    }
    free(r);
}
