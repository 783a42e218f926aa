/* cmd_bench.c — sgrt bench: scene x accels x modes, with construction time
 * (median of several builds), memory, kernel time (median of runs after a
 * warm-up, with min and max), Mrays/s, and optional counters. Before any
 * timing, each structure's hits on a sample of the rays are compared with
 * the double-precision host oracle; a structure that disagrees gets no
 * figure (its row says WRONG and the command exits 3). The measurements,
 * the ray sets and the writers of the table and the JSON records are the
 * library's (include/sgrt/bench.h); this file reads the options and runs
 * the configurations in order. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "sgrt/bench.h"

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

/** What the options ask for, with the defaults filled in. */
typedef struct bench_config {
    sgrt_cli_options o;
    uint32_t warmup, runs, builds, check;
    const char *kernel;                     /**< single, packet or both */
    sgrt_accel_type types[SGRT_ACCEL_COUNT]; /**< --accel, in order */
    unsigned ntypes;
    sgrt_render_mode render_modes[2];       /**< whole-render modes of --mode, after the ray sets */
    unsigned nrender;
} bench_config;

/** A run: what it holds and how it stands. */
typedef struct bench_run {
    const bench_config *cfg;
    sgrt_scene *scene;
    sgrt_context *ctx;
    sgrt_accel *accel[SGRT_ACCEL_COUNT];
    double build_s[SGRT_ACCEL_COUNT]; /**< median construction time */
    sgrt_bench_rays *rays;
    sgrt_bench_json *json;             /**< NULL without --json */
    sgrt_bench_record base;            /**< the fields every record shares */
    char date[64];
    char render_options[SGRT_BENCH_OPTIONS_MAX]; /**< build options of the last render program probed */
    int status;                        /**< exit status: 0, 1 (an error) or 3 (a structure disagreed) */
} bench_run;

/** A configuration's outcome: measured (a row), skipped (no packet kernel), or an error that ends the run. */
enum { ROW_DONE, ROW_SKIPPED, ROW_FATAL };

/** Options into *c; returns -1 to go on, else the exit status. */
static int configure(int argc, char **argv, bench_config *c)
{
    sgrt_cli_options *o = &c->o;
    int rc = sgrt_cli_parse(argc, argv, 2,
                            SGRT_CLI_SCENE | SGRT_CLI_ACCEL | SGRT_CLI_DEVICE | SGRT_CLI_RENDER | SGRT_CLI_TRACE |
                                SGRT_CLI_BENCH,
                            usage, o);
    if (rc)
        return rc == 1 ? 0 : 2;
    c->warmup = o->warmup_set ? o->warmup : 1, c->runs = o->runs_set ? o->runs : 5;
    c->builds = o->builds_set ? o->builds : 3, c->check = o->check_set ? o->check : 256;
    c->kernel = o->kernel ? o->kernel : "both";
    if (strcmp(c->kernel, "single") && strcmp(c->kernel, "packet") && strcmp(c->kernel, "both")) {
        fprintf(stderr, "sgrt: --kernel '%s': expected single, packet or both\n", c->kernel);
        return 2;
    }
    char accels[512];
    snprintf(accels, sizeof accels, "%s",
             o->accel_name ? o->accel_name : sgrt_accel_type_name(sgrt_accel_type_default()));
    c->ntypes = 0;
    for (char *save = NULL, *t = strtok_r(accels, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        if (c->ntypes == SGRT_ACCEL_COUNT || sgrt_accel_type_parse(t, &c->types[c->ntypes]) != SGRT_OK) {
            sgrt_cli_error(NULL);
            return 2;
        }
        ++c->ntypes;
    }
    if (o->mode) {
        char modes[256];
        snprintf(modes, sizeof modes, "%s", o->mode);
        for (char *save = NULL, *t = strtok_r(modes, ",", &save); t; t = strtok_r(NULL, ",", &save))
            if (strcmp(t, "primary") && strcmp(t, "shadow") && strcmp(t, "diffuse") && strcmp(t, "raycast") &&
                strcmp(t, "pathtrace")) {
                fprintf(stderr, "sgrt: --mode '%s': expected primary, shadow, diffuse, raycast or pathtrace\n", t);
                return 2;
            }
    }
    /* The whole-render modes come after the ray sets: the raycast and path
     * tracing kernels, timed by their device time. */
    c->nrender = 0;
    if (o->mode && strstr(o->mode, "raycast"))
        c->render_modes[c->nrender++] = SGRT_MODE_RAYCAST;
    if (o->mode && strstr(o->mode, "pathtrace"))
        c->render_modes[c->nrender++] = SGRT_MODE_PATHTRACE;
    return -1;
}

/** Scene, device, the JSON file and the table's head; returns 0 when the run cannot start (r->status says why). */
static int start_run(bench_run *r)
{
    const sgrt_cli_options *o = &r->cfg->o;
    r->status = 1;
    r->scene = sgrt_cli_load_scene(o);
    r->ctx = r->scene ? sgrt_cli_context(o) : NULL;
    if (!r->ctx)
        return 0;
    sgrt_scene_info si;
    sgrt_scene_get_info(r->scene, &si);
    time_t now = time(NULL);
    strftime(r->date, sizeof r->date, "%Y-%m-%dT%H:%M:%SZ", gmtime(&now));
    r->base = (sgrt_bench_record){.scene = o->builtin ? o->builtin : o->scene_path,
                                  .scene_checksum = sgrt_bench_scene_checksum(r->scene),
                                  .triangles = si.num_triangles, .width = si.width, .height = si.height,
                                  .device = sgrt_context_device_description(r->ctx), .date = r->date,
                                  .generic = o->generic, .builds = r->cfg->builds, .warmup = r->cfg->warmup};
    if (o->json && sgrt_bench_json_open(o->json, &r->json) != SGRT_OK) {
        fprintf(stderr, "sgrt: %s\n", sgrt_last_error());
        return 0;
    }
    sgrt_bench_table_head(stdout, &r->base);
    r->status = 0;
    return 1;
}

/** Build every structure (median of --builds builds), then the ray sets from the first one's hits. */
static int build_structures(bench_run *r)
{
    const bench_config *c = r->cfg;
    for (unsigned a = 0; a < c->ntypes; ++a)
        if (sgrt_bench_build(r->scene, c->types[a], &c->o.params, c->builds, &r->accel[a], &r->build_s[a]) !=
            SGRT_OK) {
            sgrt_cli_error(sgrt_accel_type_name(c->types[a]));
            return 0;
        }
    sgrt_bench_rays_options ro = {c->o.mode, c->o.rays, c->o.occluded, c->check};
    if (sgrt_bench_rays_create(r->ctx, r->scene, r->accel[0], &ro, &r->rays) != SGRT_OK) {
        sgrt_cli_error("making rays");
        return 0;
    }
    return 1;
}

/** A record of structure a with the run's shared fields. */
static sgrt_bench_record record_of(const bench_run *r, unsigned a, const char *mode, const char *kernel,
                                   uint32_t rays)
{
    sgrt_bench_record rec = r->base;
    sgrt_accel_get_info(r->accel[a], &rec.accel);
    rec.build_s_median = r->build_s[a];
    rec.mode = mode, rec.kernel = kernel, rec.rays = rays;
    rec.verdict = "ok";
    rec.build_options = "";
    return rec;
}

static void set_program(sgrt_bench_record *rec, const sgrt_bench_program *p)
{
    rec->kernel_build_s = p->build_seconds;
    rec->kernel_from_cache = p->cached;
    rec->uploaded_bytes = p->uploaded_bytes;
}

/** The row and the JSON record of one configuration. */
static void report(bench_run *r, sgrt_bench_record *rec)
{
    rec->have_timing = !strcmp(rec->verdict, "ok") && rec->timing.runs > 0;
    rec->mrays_per_s = rec->have_timing && rec->timing.median > 0 ? rec->rays / rec->timing.median * 1e-6 : 0.0;
    rec->have_counters = rec->have_counters && rec->have_timing;
    sgrt_bench_table_row(stdout, rec);
    if (r->json && sgrt_bench_json_write(r->json, rec) != SGRT_OK) {
        sgrt_cli_error(NULL);
        r->status = 1;
    }
}

/** Trace set `set` with structure a (packet: the packet kernel): oracle
 *  check, timing and, with --stats, counters; then report it. */
static int trace_row(bench_run *r, unsigned a, uint32_t set, int packet)
{
    const bench_config *c = r->cfg;
    const char *accel = sgrt_accel_type_name(c->types[a]), *mode = sgrt_bench_rays_mode(r->rays, set);
    int host = c->types[a] == SGRT_ACCEL_EMBREE; /* traced on the host, no kernel */
    sgrt_bench_record rec = record_of(r, a, mode, packet ? (host ? "packet16" : "packet") : "single",
                                      sgrt_bench_rays_count(r->rays, set));
    sgrt_bench_target *t = NULL;
    if (sgrt_bench_target_create(r->ctx, r->accel[a], r->rays, set, &t) != SGRT_OK) {
        sgrt_cli_error(accel);
        return ROW_FATAL;
    }
    /* The program and uploads of this configuration (docs/specialisation.md). */
    sgrt_bench_program program;
    sgrt_bench_target_program(t, &program);
    set_program(&rec, &program);
    rec.build_options = program.options;
    /* Check before timing: one untimed run, the oracle on a sample. */
    uint32_t bad = 0;
    char why[512] = "";
    sgrt_status st = sgrt_bench_target_check(t, packet, &bad, why, sizeof why);
    if (st == SGRT_ERR_UNSUPPORTED) {
        sgrt_bench_target_destroy(t);
        return ROW_SKIPPED; /* no packet kernel for this structure */
    }
    if (st != SGRT_OK) {
        /* A failure to trace or to make the reference is an error, not a disagreement. */
        fprintf(stderr, "sgrt: %s %s%s: checking against the oracle: %s\n", accel, mode, packet ? " packet" : "",
                sgrt_last_error());
        sgrt_bench_target_destroy(t);
        return ROW_FATAL;
    }
    rec.checked_rays = sgrt_bench_rays_checked(r->rays, set);
    if (bad) {
        rec.verdict = "WRONG";
        r->status = 3;
        fprintf(stderr, "sgrt: %s %s%s: %u of %u checked rays differ from the oracle (%s); no figure\n", accel, mode,
                packet ? " packet" : "", bad, rec.checked_rays, why);
    } else if (sgrt_bench_target_time(t, packet, c->warmup, c->runs, &rec.timing) != SGRT_OK) {
        sgrt_cli_error("timing");
        r->status = 1;
    }
    if (!bad && c->o.stats && !host) {
        rec.have_counters = 1;
        if (sgrt_bench_target_count(t, packet, &rec.counters) != SGRT_OK) {
            sgrt_cli_error("counters");
            r->status = 1;
        }
    }
    report(r, &rec);
    sgrt_bench_target_destroy(t);
    return ROW_DONE;
}

/** Time whole renders of structure a in render mode m (device time of the render's kernels); then report it. */
static int render_row(bench_run *r, unsigned a, sgrt_render_mode m)
{
    const bench_config *c = r->cfg;
    int pathtrace = m == SGRT_MODE_PATHTRACE;
    uint32_t spp = c->o.spp ? c->o.spp : 4, bounces = c->o.bounces_given ? c->o.bounces : 4;
    sgrt_bench_record rec = record_of(r, a, pathtrace ? "pathtrace" : "raycast", "render",
                                      r->base.width * r->base.height * (pathtrace ? spp : 1u));
    /* The program and uploads a render uses; when the probe fails, the figures stay 0. */
    sgrt_bench_program program;
    if (sgrt_bench_render_program(r->ctx, r->scene, r->accel[a], &program) == SGRT_OK) {
        set_program(&rec, &program);
        snprintf(r->render_options, sizeof r->render_options, "%s", program.options);
    }
    rec.build_options = r->render_options;
    sgrt_render_options ro = {.mode = m, .spp = spp, .bounces = bounces, .seed = 1};
    if (sgrt_bench_render_time(r->ctx, r->scene, r->accel[a], &ro, c->warmup, c->runs, &rec.timing) != SGRT_OK) {
        sgrt_cli_error(pathtrace ? "pathtrace" : "raycast");
        return ROW_FATAL;
    }
    report(r, &rec);
    return ROW_DONE;
}

/** Every configuration: structure x (ray sets, then render modes) x kernel. */
static void run_all(bench_run *r)
{
    const bench_config *c = r->cfg;
    uint32_t nsets = sgrt_bench_rays_sets(r->rays);
    int single = strcmp(c->kernel, "packet") != 0, packet = strcmp(c->kernel, "single") != 0;
    for (unsigned a = 0; a < c->ntypes; ++a) {
        for (uint32_t s = 0; s < nsets; ++s)
            for (int k = 0; k < 2; ++k)
                if ((k ? packet : single) && trace_row(r, a, s, k) == ROW_FATAL) {
                    r->status = 1;
                    return;
                }
        /* The render kernel is one kernel, timed once (not with --kernel packet); none for Embree. */
        for (unsigned m = 0; m < c->nrender && single && c->types[a] != SGRT_ACCEL_EMBREE; ++m)
            if (render_row(r, a, c->render_modes[m]) == ROW_FATAL) {
                r->status = 1;
                return;
            }
    }
}

/** Keep the JSON file when the run is complete (the old file stays otherwise) and free the run. */
static void finish_run(bench_run *r)
{
    if (r->json && sgrt_bench_json_close(r->json, r->status == 0 || r->status == 3) != SGRT_OK) {
        fprintf(stderr, "sgrt: %s\n", sgrt_last_error());
        r->status = 1;
    }
    sgrt_bench_rays_destroy(r->rays);
    for (unsigned a = 0; a < r->cfg->ntypes; ++a)
        sgrt_accel_destroy(r->accel[a]);
    sgrt_context_destroy(r->ctx);
    sgrt_scene_destroy(r->scene);
}

int sgrt_cmd_bench(int argc, char **argv)
{
    bench_config cfg;
    int rc = configure(argc, argv, &cfg);
    if (rc >= 0)
        return rc;
    bench_run run = {.cfg = &cfg};
    if (start_run(&run)) {
        if (build_structures(&run))
            run_all(&run);
        else
            run.status = 1;
    }
    finish_run(&run);
    return run.status;
}
