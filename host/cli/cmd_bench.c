/* cmd_bench.c — sgrt bench: scene x accels x modes, with construction time
 * (median of several builds), memory, kernel time (median of runs after a
 * warm-up, with min and max), Mrays/s, and optional counters. Before any
 * timing, each structure's hits on a sample of the rays are compared with
 * the double-precision host oracle; a structure that disagrees gets no
 * figure (its row says WRONG and the command exits 3). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "accel/accel.h"
#include "reference/embree.h"
#include "cl/bench.h"
#include "cl/trace_internal.h"
#include "cli/cli.h"
#include "render/rays.h"
#include "util/atomic_file.h"
#include "util/rayfile.h"
#include "util/fault.h"

static const char *usage =
    "usage: sgrt bench (SCENE.json | MESH | --builtin NAME) [options]\n"
    "\n"
    "  --accel LIST       comma-separated structures (default bvh if available, else brute);\n"
    "                     embree (when built with Embree 3) traces on the host with the same threads:\n"
    "                     wall time of rtcIntersect1/rtcOccluded1, packet16 = rtcIntersect16/rtcOccluded16\n"
    "  --mode LIST        comma-separated: primary, shadow, diffuse, raycast, pathtrace (default primary);\n"
    "                     raycast and pathtrace time the whole render kernel (pathtrace: --spp, --bounces,\n"
    "                     default 4 and 4, seed 1; its 'rays' column counts camera samples)\n"
    "  --rays FILE        time this .rays file instead of generated rays (mode 'file')\n"
    "  --occluded         with --rays: any-hit\n"
    "  --kernel K         single, packet or both (default both where a packet kernel exists)\n"
    "  --warmup N         untimed runs before timing (default 1)\n"
    "  --runs N           timed runs; the median is reported with min and max (default 5)\n"
    "  --builds N         construction time = median of N builds (default 3)\n"
    "  --check N          rays compared with the host oracle before timing (default 256; 0: off)\n"
    "  --stats            also count pit, tin, tln, push, pop, stack and node bytes (untimed build)\n"
    "  --json OUT.json    write one record per scene, accel, mode and kernel\n"
    "  --width N --height N   ray set resolution (default: the scene's)\n"
    "  --eye X,Y,Z --look X,Y,Z --up X,Y,Z --fov DEG   override the scene's camera\n"
    "  --res N --depth N --leaf N --cost-t X --cost-i X --big X --split X --threads N\n"
    "                   structure parameters (--split: BVH spatial split budget, 0 = off)\n"
    "  --subdivide N      split every triangle into N*N at load time\n"
    "  --device D         OpenCL device index or name substring\n"
    "  --generic          no specialisation: every shading feature and buffer (baseline)\n"
    "  --no-cache         do not use the kernel binary cache\n";

/** One ray set of the benchmark. */
typedef struct ray_set {
    const char *mode;
    sgrt_ray *rays;
    uint32_t count;
    int occluded;
    sgrt_bench_reference oracle; /**< the oracle on --check rays, made at the first check */
    int have_oracle;
} ray_set;

static uint64_t scene_checksum(const sgrt_scene *s)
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

static void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; ++s) {
        if (*s == '"' || *s == '\\')
            fprintf(f, "\\%c", *s);
        else if ((unsigned char)*s < 0x20)
            fprintf(f, "\\u%04x", (unsigned char)*s);
        else
            fputc(*s, f);
    }
    fputc('"', f);
}

/* Build rays for the non-primary modes from the primary hits of the
 * reference structure, so that every accel traces the same rays. */
static sgrt_status make_sets(const sgrt_cli_options *o, const sgrt_scene *scene, sgrt_context *ctx,
                             const sgrt_accel *ref, ray_set *sets, unsigned *nsets)
{
    sgrt_status st;
    *nsets = 0;
    if (o->rays) {
        sets[0].mode = "file";
        sets[0].occluded = o->occluded;
        if ((st = sgrt_rays_read(o->rays, &sets[0].rays, &sets[0].count)) != SGRT_OK)
            return st;
        *nsets = 1;
        return SGRT_OK;
    }
    sgrt_ray *primary = NULL;
    uint32_t np = 0;
    if ((st = sgrt_rays_primary(scene, scene->width, scene->height, &primary, &np)) != SGRT_OK)
        return st;
    const char *modes = o->mode ? o->mode : "primary";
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
        sets[(*nsets)++] = (ray_set){.mode = "primary", .rays = primary, .count = np, .occluded = 0}, primary = NULL;
    if (st == SGRT_OK && want_shadow) {
        ray_set *r = &sets[(*nsets)++];
        *r = (ray_set){.mode = "shadow", .occluded = 1};
        st = sgrt_rays_shadow(scene, primary ? primary : sets[0].rays, hits, np, &r->rays, &r->count);
    }
    if (st == SGRT_OK && want_diffuse) {
        ray_set *r = &sets[(*nsets)++];
        *r = (ray_set){.mode = "diffuse", .occluded = 0};
        st = sgrt_rays_diffuse(scene, primary ? primary : sets[0].rays, hits, np, 1234, &r->rays, &r->count);
    }
    free(primary);
    free(hits);
    return st;
}

int sgrt_cmd_bench(int argc, char **argv)
{
    sgrt_cli_options o;
    int rc = sgrt_cli_parse(argc, argv, 2,
                            SGRT_CLI_SCENE | SGRT_CLI_ACCEL | SGRT_CLI_DEVICE | SGRT_CLI_RENDER | SGRT_CLI_TRACE |
                                SGRT_CLI_BENCH,
                            usage, &o);
    if (rc)
        return rc == 1 ? 0 : 2;
    uint32_t warmup = o.warmup_set ? o.warmup : 1, runs = o.runs_set ? o.runs : 5;
    uint32_t builds = o.builds_set ? o.builds : 3, check = o.check_set ? o.check : 256;
    const char *kernel = o.kernel ? o.kernel : "both";
    if (strcmp(kernel, "single") && strcmp(kernel, "packet") && strcmp(kernel, "both")) {
        fprintf(stderr, "sgrt: --kernel '%s': expected single, packet or both\n", kernel);
        return 2;
    }
    char accels[512];
    snprintf(accels, sizeof accels, "%s",
             o.accel_name ? o.accel_name : sgrt_accel_type_name(sgrt_accel_type_default()));
    sgrt_accel_type types[SGRT_ACCEL_COUNT];
    unsigned ntypes = 0;
    for (char *save = NULL, *t = strtok_r(accels, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        if (ntypes == SGRT_ACCEL_COUNT || sgrt_accel_type_parse(t, &types[ntypes]) != SGRT_OK) {
            sgrt_cli_error(NULL);
            return 2;
        }
        ++ntypes;
    }
    if (o.mode) {
        char modes[256];
        snprintf(modes, sizeof modes, "%s", o.mode);
        for (char *save = NULL, *t = strtok_r(modes, ",", &save); t; t = strtok_r(NULL, ",", &save))
            if (strcmp(t, "primary") && strcmp(t, "shadow") && strcmp(t, "diffuse") && strcmp(t, "raycast") &&
                strcmp(t, "pathtrace")) {
                fprintf(stderr, "sgrt: --mode '%s': expected primary, shadow, diffuse, raycast or pathtrace\n", t);
                return 2;
            }
    }

    int status = 0;
    sgrt_scene *scene = sgrt_cli_load_scene(&o);
    sgrt_context *ctx = scene ? sgrt_cli_context(&o) : NULL;
    sgrt_accel *accel[SGRT_ACCEL_COUNT] = {0};
    ray_set sets[4];
    unsigned nsets = 0;
    memset(sets, 0, sizeof sets);
    sgrt_atomic_file jsonf = {0};
    FILE *json = NULL;
    int first_record = 1;
    if (!ctx) {
        sgrt_scene_destroy(scene);
        return 1;
    }
    const char *name = o.builtin ? o.builtin : o.scene_path;
    uint64_t checksum = scene_checksum(scene);
    char date[64];
    time_t now = time(NULL);
    strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", gmtime(&now));
    if (o.json) {
        if (sgrt_atomic_open(&jsonf, o.json, "the JSON records") != SGRT_OK) {
            fprintf(stderr, "sgrt: %s\n", sgrt_last_error());
            status = 1;
            goto done;
        }
        json = jsonf.f;
    }
    if (json)
        fputs("[\n", json);
    printf("# scene %s: %u triangles, %ux%u, checksum %016llx\n# device %s\n", name, scene->num_triangles,
           scene->width, scene->height, (unsigned long long)checksum, sgrt_context_device_description(ctx));
    printf("%-10s %-8s %-7s %9s %10s %11s %9s %10s %10s %10s %9s\n", "accel", "mode", "kernel", "rays", "build_s",
           "mem_bytes", "B/tri", "median_ms", "min_ms", "max_ms", "Mrays/s");

    /* Build every structure (median of `builds` builds) first. */
    double build_s[SGRT_ACCEL_COUNT];
    for (unsigned a = 0; a < ntypes; ++a) {
        double t[64];
        uint32_t nb = builds > 64 ? 64 : builds;
        for (uint32_t b = 0; b < nb; ++b) {
            sgrt_accel_destroy(accel[a]);
            accel[a] = NULL;
            if (sgrt_accel_build(scene, types[a], &o.params, &accel[a]) != SGRT_OK) {
                sgrt_cli_error(sgrt_accel_type_name(types[a]));
                status = 1;
                goto done;
            }
            t[b] = accel[a]->info.build_seconds;
        }
        build_s[a] = sgrt_median(t, nb);
    }
    if (make_sets(&o, scene, ctx, accel[0], sets, &nsets) != SGRT_OK) {
        sgrt_cli_error("making rays");
        status = 1;
        goto done;
    }
    /* Whole-render modes after the ray sets: the raycast and path tracing
     * kernels, timed by their device time (sgrt_render_options.kernel_seconds). */
    sgrt_render_mode render_modes[2];
    unsigned nrender = 0;
    if (o.mode && strstr(o.mode, "raycast"))
        render_modes[nrender++] = SGRT_MODE_RAYCAST;
    if (o.mode && strstr(o.mode, "pathtrace"))
        render_modes[nrender++] = SGRT_MODE_PATHTRACE;
    char raycast_options[SGRT_OPTIONS_MAX] = "";
    for (unsigned a = 0; a < ntypes; ++a) {
        const sgrt_accel_info *ai = &accel[a]->info;
        uint64_t mem = ai->bytes_nodes + ai->bytes_indices + ai->bytes_planes;
        double per_tri = scene->num_triangles ? (double)mem / scene->num_triangles : 0.0;
        for (unsigned r = 0; r < nsets + nrender; ++r) {
            int is_raycast = r >= nsets; /* a whole-render mode */
            sgrt_render_mode rmode = is_raycast ? render_modes[r - nsets] : SGRT_MODE_RAYCAST;
            for (int packet = 0; packet < 2; ++packet) {
                if ((packet && !strcmp(kernel, "single")) || (!packet && !strcmp(kernel, "packet")))
                    continue;
                if (is_raycast && packet)
                    continue; /* the raycast kernel is one kernel: timed once */
                int host = types[a] == SGRT_ACCEL_EMBREE; /* traced on the host, no kernel */
                if (is_raycast && host)
                    continue;
                sgrt_device_scene *ds = NULL;
                sgrt_bench_timing tm = {0, 0, 0, 0};
                sgrt_bench_counters ctr = {0, 0, 0, 0, 0, 0, 0, 0};
                const char *verdict = "ok";
                char why[512] = "";
                uint32_t spp = o.spp ? o.spp : 4, bounces = o.bounces_given ? o.bounces : 4;
                uint32_t count = is_raycast ? scene->width * scene->height * (rmode == SGRT_MODE_PATHTRACE ? spp : 1u)
                                            : sets[r].count;
                /* The program and uploads of this configuration (the specialisation figures, docs/specialisation.md):
                 * kernel build time, whether it came from a cache, bytes uploaded. */
                double kbuild = 0.0;
                int kcached = 0;
                uint64_t uploaded = 0;
                if (is_raycast) {
                    sgrt_device_scene *probe = NULL;
                    if (sgrt_device_scene_create(ctx, scene, accel[a], sgrt_scene_shading_features(scene), &probe) ==
                        SGRT_OK) {
                        kbuild = ctx->last_build_seconds;
                        kcached = ctx->last_build_cached;
                        uploaded = probe->bytes_uploaded;
                        snprintf(raycast_options, sizeof raycast_options, "%s", probe->options);
                    }
                    sgrt_device_scene_destroy(probe);
                    double times[64];
                    uint32_t nr = runs > 64 ? 64 : runs;
                    for (uint32_t i = 0; i < warmup + nr; ++i) {
                        sgrt_image *img = NULL;
                        double ks = 0.0;
                        sgrt_render_options ro = {.mode = rmode, .spp = spp, .bounces = bounces, .seed = 1,
                                                  .kernel_seconds = &ks};
                        if (sgrt_render(ctx, scene, accel[a], &ro, &img) != SGRT_OK) {
                            sgrt_cli_error(rmode == SGRT_MODE_PATHTRACE ? "pathtrace" : "raycast");
                            status = 1;
                            goto done;
                        }
                        sgrt_image_destroy(img);
                        if (i >= warmup)
                            times[i - warmup] = ks;
                    }
                    tm.runs = nr;
                    tm.min = tm.max = times[0];
                    for (uint32_t i = 1; i < nr; ++i) {
                        tm.min = times[i] < tm.min ? times[i] : tm.min;
                        tm.max = times[i] > tm.max ? times[i] : tm.max;
                    }
                    tm.median = sgrt_median(times, nr);
                } else {
                    sgrt_hit *hits = sgrt_fault_malloc((size_t)(count ? count : 1) * sizeof *hits);
                    uint32_t feat = sets[r].occluded ? SGRT_FEATURE_ANY_HIT : 0u;
                    if (!hits || (!host && sgrt_device_scene_create(ctx, scene, accel[a], feat, &ds) != SGRT_OK)) {
                        sgrt_cli_error(sgrt_accel_type_name(types[a]));
                        free(hits);
                        status = 1;
                        goto done;
                    }
                    if (ds) {
                        kbuild = ctx->last_build_seconds;
                        kcached = ctx->last_build_cached;
                        uploaded = ds->bytes_uploaded;
                    }
                    /* Check before timing: one untimed run, the oracle on a sample. */
                    sgrt_status st = host ? sgrt_embree_trace(accel[a]->data, sets[r].rays, count, sets[r].occluded,
                                                              packet, hits, NULL)
                                          : sgrt_trace_device(ds, sets[r].rays, count, packet, hits, NULL, NULL);
                    if (st == SGRT_ERR_UNSUPPORTED) {
                        sgrt_device_scene_destroy(ds);
                        free(hits);
                        continue; /* no packet kernel for this structure */
                    }
                    if (st == SGRT_OK && !sets[r].have_oracle) {
                        st = sgrt_bench_reference_make(scene, sets[r].rays, count, sets[r].occluded, check,
                                                       &sets[r].oracle);
                        sets[r].have_oracle = st == SGRT_OK;
                    }
                    if (st != SGRT_OK) {
                        /* A failure to trace or to make the reference is an error, not a disagreement. */
                        fprintf(stderr, "sgrt: %s %s%s: checking against the oracle: %s\n",
                                sgrt_accel_type_name(types[a]), sets[r].mode, packet ? " packet" : "",
                                sgrt_last_error());
                        sgrt_device_scene_destroy(ds);
                        free(hits);
                        status = 1;
                        goto done;
                    }
                    uint32_t bad = sgrt_bench_check(scene, sets[r].rays, hits, &sets[r].oracle, why, sizeof why);
                    if (bad) {
                        verdict = "WRONG";
                        status = 3;
                        fprintf(stderr, "sgrt: %s %s%s: %u of %u checked rays differ from the oracle (%s); no figure\n",
                                sgrt_accel_type_name(types[a]), sets[r].mode, packet ? " packet" : "", bad,
                                sets[r].oracle.samples, why);
                    } else if ((host ? sgrt_bench_time_embree(accel[a]->data, sets[r].rays, count, sets[r].occluded,
                                                              packet, warmup, runs, hits, &tm)
                                     : sgrt_bench_time(ds, sets[r].rays, count, packet, warmup, runs, hits, &tm)) !=
                               SGRT_OK) {
                        sgrt_cli_error("timing");
                        status = 1;
                    }
                    if (!bad && o.stats && !host) {
                        sgrt_device_scene *sds = NULL;
                        if (sgrt_device_scene_create(ctx, scene, accel[a], feat | SGRT_FEATURE_STATS, &sds) != SGRT_OK ||
                            sgrt_bench_count(sds, sets[r].rays, count, packet, &ctr) != SGRT_OK) {
                            sgrt_cli_error("counters");
                            status = 1;
                        }
                        sgrt_device_scene_destroy(sds);
                    }
                    free(hits);
                }
                const char *mode = is_raycast ? (rmode == SGRT_MODE_PATHTRACE ? "pathtrace" : "raycast") : sets[r].mode;
                const char *kname = is_raycast ? "render" : (packet ? (host ? "packet16" : "packet") : "single");
                int have = !strcmp(verdict, "ok") && tm.runs > 0;
                double mrays = have && tm.median > 0 ? count / tm.median * 1e-6 : 0.0;
                if (have)
                    printf("%-10s %-8s %-7s %9u %10.4f %11llu %9.2f %10.3f %10.3f %10.3f %9.3f\n",
                           sgrt_accel_type_name(types[a]), mode, kname, count, build_s[a], (unsigned long long)mem,
                           per_tri, tm.median * 1e3, tm.min * 1e3, tm.max * 1e3, mrays);
                else
                    printf("%-10s %-8s %-7s %9u %10.4f %11llu %9.2f %10s\n", sgrt_accel_type_name(types[a]), mode,
                           kname, count, build_s[a], (unsigned long long)mem, per_tri, verdict);
                if (o.stats && have && !is_raycast && !host)
                    printf("           counters: pit %llu tin %llu tln %llu push %llu pop %llu stack %llu B node %llu B "
                           "exact %llu\n",
                           (unsigned long long)ctr.pit, (unsigned long long)ctr.tin, (unsigned long long)ctr.tln,
                           (unsigned long long)ctr.push, (unsigned long long)ctr.pop,
                           (unsigned long long)ctr.stack_bytes, (unsigned long long)ctr.node_bytes,
                           (unsigned long long)ctr.exact);
                if (json) {
                    const sgrt_accel_params *p = &ai->params;
                    fprintf(json, "%s  {\"scene\": ", first_record ? "" : ",\n");
                    first_record = 0;
                    json_string(json, name);
                    fprintf(json, ", \"scene_checksum\": \"%016llx\", \"triangles\": %u, \"width\": %u, \"height\": %u,",
                            (unsigned long long)checksum, scene->num_triangles, scene->width, scene->height);
                    fprintf(json, " \"accel\": \"%s\", \"mode\": \"%s\", \"kernel\": \"%s\", \"rays\": %u,",
                            sgrt_accel_type_name(types[a]), mode, kname, count);
                    fprintf(json, " \"verdict\": \"%s\", \"checked_rays\": %u,", verdict, is_raycast ? 0 : sets[r].oracle.samples);
                    fprintf(json, " \"params\": {\"res\": %u, \"depth\": %u, \"leaf\": %u, \"cost_t\": %g, \"cost_i\": %g,"
                                  " \"big\": %g, \"split\": %g, \"threads\": %u},",
                            p->resolution, p->max_depth, p->leaf_size, (double)p->cost_traversal,
                            (double)p->cost_intersect, (double)p->big_threshold, (double)p->split_budget, p->threads);
                    fprintf(json, " \"build_s_median\": %.6f, \"builds\": %u, \"mem_bytes\": %llu, \"bytes_nodes\": %llu,"
                                  " \"bytes_indices\": %llu, \"bytes_planes\": %llu, \"bytes_triangles\": %llu,"
                                  " \"bytes_order_host\": %llu,",
                            build_s[a], builds, (unsigned long long)mem, (unsigned long long)ai->bytes_nodes,
                            (unsigned long long)ai->bytes_indices, (unsigned long long)ai->bytes_planes,
                            (unsigned long long)ai->bytes_triangles, (unsigned long long)ai->bytes_order);
                    fprintf(json, " \"nodes\": %llu, \"inner\": %llu, \"leaves\": %llu, \"max_depth\": %u,"
                                  " \"references\": %llu, \"surface_area\": %.9g, \"sah_cost\": %.9g,",
                            (unsigned long long)ai->num_nodes, (unsigned long long)ai->num_inner,
                            (unsigned long long)ai->num_leaves, ai->max_depth, (unsigned long long)ai->num_references,
                            ai->surface_area, ai->sah_cost);
                    if (have)
                        fprintf(json, " \"runs\": %u, \"warmup\": %u, \"kernel_s_median\": %.9f, \"kernel_s_min\": %.9f,"
                                      " \"kernel_s_max\": %.9f, \"mrays_per_s\": %.6f,",
                                tm.runs, warmup, tm.median, tm.min, tm.max, mrays);
                    if (o.stats && have && !is_raycast && !host)
                        fprintf(json, " \"pit\": %llu, \"tin\": %llu, \"tln\": %llu, \"push\": %llu, \"pop\": %llu,"
                                      " \"stack_bytes\": %llu, \"node_bytes\": %llu, \"exact\": %llu,",
                                (unsigned long long)ctr.pit, (unsigned long long)ctr.tin, (unsigned long long)ctr.tln,
                                (unsigned long long)ctr.push, (unsigned long long)ctr.pop,
                                (unsigned long long)ctr.stack_bytes, (unsigned long long)ctr.node_bytes,
                                (unsigned long long)ctr.exact);
                    fprintf(json, " \"kernel_build_s\": %.6f, \"kernel_from_cache\": \"%s\", \"uploaded_bytes\": %llu,"
                                  " \"generic\": %s,",
                            kbuild, kcached == 2 ? "process" : (kcached == 1 ? "disk" : "none"),
                            (unsigned long long)uploaded, o.generic ? "true" : "false");
                    fprintf(json, " \"build_options\": ");
                    json_string(json, ds ? ds->options : (is_raycast ? raycast_options : ""));
                    fprintf(json, ", \"device\": ");
                    json_string(json, sgrt_context_device_description(ctx));
                    fprintf(json, ", \"date\": \"%s\"}", date);
                }
                sgrt_device_scene_destroy(ds);
            }
        }
    }
done:
    if (json) {
        /* Only a complete run's records take the name (the old file stays otherwise). */
        fputs("\n]\n", json);
        if (sgrt_atomic_close(&jsonf, status == 0 || status == 3, "the JSON records") != SGRT_OK) {
            fprintf(stderr, "sgrt: %s\n", sgrt_last_error());
            status = 1;
        }
    }
    for (unsigned r = 0; r < nsets; ++r) {
        free(sets[r].rays);
        sgrt_bench_reference_free(&sets[r].oracle);
    }
    for (unsigned a = 0; a < ntypes; ++a)
        sgrt_accel_destroy(accel[a]);
    sgrt_context_destroy(ctx);
    sgrt_scene_destroy(scene);
    return status;
}
