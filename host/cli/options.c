/* options.c — the option parser and the shared steps of the subcommands. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "scene/scene.h"
#include "util/error.h"

void sgrt_cli_error(const char *what)
{
    fprintf(stderr, "sgrt: %s%s%s\n", what ? what : "", what ? ": " : "", sgrt_last_error());
}

static int parse_u32(const char *opt, const char *s, uint32_t lo, uint32_t *out)
{
    char *end = NULL;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    if (!s[0] || *end || errno || v < (long long)lo || v > (long long)UINT32_MAX) {
        fprintf(stderr, "sgrt: %s: '%s' is not an integer >= %u\n", opt, s, lo);
        return 0;
    }
    *out = (uint32_t)v;
    return 1;
}

/** A finite number > 0, or >= 0 when zero_ok. */
static int parse_number(const char *opt, const char *s, int zero_ok, float *out)
{
    char *end = NULL;
    errno = 0;
    float v = strtof(s, &end);
    if (!s[0] || *end || errno || !(zero_ok ? v >= 0.0f : v > 0.0f) || v != v || v > 1e30f) {
        fprintf(stderr, "sgrt: %s: '%s' is not a %s finite number\n", opt, s, zero_ok ? "non-negative" : "positive");
        return 0;
    }
    *out = v;
    return 1;
}

static int parse_float(const char *opt, const char *s, float *out) { return parse_number(opt, s, 0, out); }

/** Three finite numbers separated by commas: "X,Y,Z". */
static int parse_vec3(const char *opt, const char *s, float out[3])
{
    const char *p = s;
    for (int k = 0; k < 3; ++k) {
        char *end = NULL;
        errno = 0;
        float v = strtof(p, &end);
        int sep_ok = k < 2 ? *end == ',' : *end == '\0';
        if (end == p || errno || !sep_ok || v != v || v > 3e38f || v < -3e38f || *p == ' ') {
            fprintf(stderr, "sgrt: %s: '%s' is not X,Y,Z (three finite numbers separated by commas)\n", opt, s);
            return 0;
        }
        out[k] = v;
        p = end + 1;
    }
    return 1;
}

/** One accepted option: name, the group that enables it, and whether it takes a value. */
typedef struct opt_spec {
    const char *name;
    unsigned group;
    int has_value;
} opt_spec;

static const opt_spec specs[] = {
    {"--builtin", SGRT_CLI_SCENE, 1},  {"--subdivide", SGRT_CLI_SCENE, 1}, {"--width", SGRT_CLI_SCENE, 1},
    {"--height", SGRT_CLI_SCENE, 1},   {"--eye", SGRT_CLI_SCENE, 1},       {"--look", SGRT_CLI_SCENE, 1},
    {"--up", SGRT_CLI_SCENE, 1},       {"--fov", SGRT_CLI_SCENE, 1},       {"--accel", SGRT_CLI_ACCEL, 1},     {"--res", SGRT_CLI_ACCEL, 1},
    {"--depth", SGRT_CLI_ACCEL, 1},    {"--leaf", SGRT_CLI_ACCEL, 1},      {"--cost-t", SGRT_CLI_ACCEL, 1},
    {"--cost-i", SGRT_CLI_ACCEL, 1},   {"--big", SGRT_CLI_ACCEL, 1},       {"--threads", SGRT_CLI_ACCEL, 1},
    {"--split", SGRT_CLI_ACCEL, 1},
    {"--device", SGRT_CLI_DEVICE, 1},  {"--no-cache", SGRT_CLI_DEVICE, 0},
    {"--generic", SGRT_CLI_DEVICE, 0}, {"-o", SGRT_CLI_RENDER, 1},
    {"--png", SGRT_CLI_RENDER, 1},     {"--half", SGRT_CLI_RENDER, 0},     {"--mode", SGRT_CLI_RENDER, 1},
    {"--spp", SGRT_CLI_RENDER, 1},     {"--bounces", SGRT_CLI_RENDER, 1},  {"--seed", SGRT_CLI_RENDER, 1},
    {"--reference", SGRT_CLI_RENDER, 1}, {"--error-log", SGRT_CLI_RENDER, 1}, {"--pass-spp", SGRT_CLI_RENDER, 1},
    {"--rays", SGRT_CLI_TRACE, 1},     {"--hits", SGRT_CLI_TRACE, 1},      {"--occluded", SGRT_CLI_TRACE, 0},
    {"--devices", SGRT_CLI_INFO, 0},   {"--accels", SGRT_CLI_INFO, 0},   {"--warmup", SGRT_CLI_BENCH, 1},   {"--runs", SGRT_CLI_BENCH, 1},
    {"--builds", SGRT_CLI_BENCH, 1},   {"--check", SGRT_CLI_BENCH, 1},    {"--json", SGRT_CLI_BENCH, 1},
    {"--stats", SGRT_CLI_BENCH, 0},    {"--kernel", SGRT_CLI_BENCH, 1},
};

int sgrt_cli_parse(int argc, char **argv, int first, unsigned accepted, const char *usage, sgrt_cli_options *o)
{
    memset(o, 0, sizeof *o);
    for (int i = first; i < argc; ++i) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage, stdout);
            return 1;
        }
        if (!strcmp(a, "--verbose") || !strcmp(a, "-v")) {
            o->verbose = 1;
            continue;
        }
        if (a[0] != '-' || !a[1]) {
            if (!(accepted & SGRT_CLI_SCENE) || o->scene_path) {
                fprintf(stderr, "sgrt: unexpected argument '%s'\n\n%s", a, usage);
                return 2;
            }
            o->scene_path = a;
            continue;
        }
        const opt_spec *s = NULL;
        for (size_t k = 0; k < sizeof specs / sizeof specs[0]; ++k)
            if (!strcmp(a, specs[k].name) && (specs[k].group & accepted))
                s = &specs[k];
        if (!s) {
            fprintf(stderr, "sgrt: unknown option '%s'\n\n%s", a, usage);
            return 2;
        }
        const char *v = NULL;
        if (s->has_value) {
            if (i + 1 >= argc) {
                fprintf(stderr, "sgrt: %s needs a value\n", a);
                return 2;
            }
            v = argv[++i];
        }
        int ok = 1;
        if (!strcmp(a, "--builtin"))
            o->builtin = v;
        else if (!strcmp(a, "--subdivide"))
            ok = parse_u32(a, v, 1, &o->subdivide);
        else if (!strcmp(a, "--width"))
            ok = parse_u32(a, v, 1, &o->width);
        else if (!strcmp(a, "--height"))
            ok = parse_u32(a, v, 1, &o->height);
        else if (!strcmp(a, "--eye"))
            ok = parse_vec3(a, v, o->eye), o->eye_set = 1;
        else if (!strcmp(a, "--look"))
            ok = parse_vec3(a, v, o->look), o->look_set = 1;
        else if (!strcmp(a, "--up"))
            ok = parse_vec3(a, v, o->up), o->up_set = 1;
        else if (!strcmp(a, "--fov")) {
            ok = parse_float(a, v, &o->fov);
            if (ok && !(o->fov < 180.0f)) {
                fprintf(stderr, "sgrt: --fov: '%s' is not a field of view in (0, 180) degrees\n", v);
                ok = 0;
            }
        } else if (!strcmp(a, "--accel"))
            o->accel_name = v;
        else if (!strcmp(a, "--res"))
            ok = parse_u32(a, v, 1, &o->params.resolution); /* the builder checks its range (bvh: 1 = full sweep) */
        else if (!strcmp(a, "--depth"))
            ok = parse_u32(a, v, 1, &o->params.max_depth);
        else if (!strcmp(a, "--leaf"))
            ok = parse_u32(a, v, 1, &o->params.leaf_size);
        else if (!strcmp(a, "--cost-t"))
            ok = parse_float(a, v, &o->params.cost_traversal);
        else if (!strcmp(a, "--cost-i"))
            ok = parse_float(a, v, &o->params.cost_intersect);
        else if (!strcmp(a, "--big"))
            ok = parse_float(a, v, &o->params.big_threshold);
        else if (!strcmp(a, "--split")) {
            /* the parameter's 0 means the default; --split 0 turns spatial splits off */
            ok = parse_number(a, v, 1, &o->params.split_budget);
            if (ok && o->params.split_budget == 0.0f)
                o->params.split_budget = -1.0f;
        } else if (!strcmp(a, "--threads"))
            ok = parse_u32(a, v, 1, &o->params.threads);
        else if (!strcmp(a, "--device"))
            o->device = v;
        else if (!strcmp(a, "--no-cache"))
            o->no_cache = 1;
        else if (!strcmp(a, "--generic"))
            o->generic = 1;
        else if (!strcmp(a, "-o"))
            o->output = v;
        else if (!strcmp(a, "--png"))
            o->png = v;
        else if (!strcmp(a, "--half"))
            o->half = 1;
        else if (!strcmp(a, "--mode"))
            o->mode = v;
        else if (!strcmp(a, "--spp"))
            ok = parse_u32(a, v, 1, &o->spp);
        else if (!strcmp(a, "--bounces"))
            ok = parse_u32(a, v, 0, &o->bounces), o->bounces_given = 1;
        else if (!strcmp(a, "--seed"))
            ok = parse_u32(a, v, 0, &o->seed);
        else if (!strcmp(a, "--reference"))
            o->reference = v;
        else if (!strcmp(a, "--error-log"))
            o->error_log = v;
        else if (!strcmp(a, "--pass-spp"))
            ok = parse_u32(a, v, 1, &o->pass_spp);
        else if (!strcmp(a, "--rays"))
            o->rays = v;
        else if (!strcmp(a, "--hits"))
            o->hits = v;
        else if (!strcmp(a, "--occluded"))
            o->occluded = 1;
        else if (!strcmp(a, "--devices"))
            o->devices = 1;
        else if (!strcmp(a, "--accels"))
            o->accels = 1;
        else if (!strcmp(a, "--warmup"))
            ok = parse_u32(a, v, 0, &o->warmup), o->warmup_set = 1;
        else if (!strcmp(a, "--runs"))
            ok = parse_u32(a, v, 1, &o->runs), o->runs_set = 1;
        else if (!strcmp(a, "--builds"))
            ok = parse_u32(a, v, 1, &o->builds), o->builds_set = 1;
        else if (!strcmp(a, "--check"))
            ok = parse_u32(a, v, 0, &o->check), o->check_set = 1;
        else if (!strcmp(a, "--json"))
            o->json = v;
        else if (!strcmp(a, "--stats"))
            o->stats = 1;
        else if (!strcmp(a, "--kernel"))
            o->kernel = v;
        if (!ok)
            return 2;
    }
    if ((accepted & SGRT_CLI_SCENE) && o->builtin && o->scene_path) {
        fprintf(stderr, "sgrt: give either a scene path or --builtin, not both\n");
        return 2;
    }
    return 0;
}

sgrt_scene *sgrt_cli_load_scene(const sgrt_cli_options *o)
{
    sgrt_scene *scene = NULL;
    sgrt_status st;
    if (o->builtin) {
        st = sgrt_scene_builtin(o->builtin, &scene);
        if (st == SGRT_OK && o->subdivide > 1)
            st = sgrt_scene_subdivide(scene, o->subdivide);
    } else if (o->scene_path) {
        sgrt_load_options lo = {o->subdivide, 0};
        st = sgrt_scene_load(o->scene_path, &lo, &scene);
    } else {
        fprintf(stderr, "sgrt: no scene: give SCENE.json, a mesh (.obj, .obj.gz, .ply) or --builtin NAME (%s)\n",
                sgrt_scene_builtin_names());
        return NULL;
    }
    if (st == SGRT_OK && (o->width || o->height))
        st = sgrt_scene_set_size(scene, o->width, o->height);
    if (st == SGRT_OK && (o->eye_set || o->look_set || o->up_set || o->fov > 0.0f)) {
        st = sgrt_scene_set_camera(scene, o->eye_set ? o->eye : NULL, o->look_set ? o->look : NULL,
                                   o->up_set ? o->up : NULL, o->fov);
        if (st != SGRT_OK)
            sgrt_error_prefix("--eye/--look/--up/--fov");
    }
    if (st != SGRT_OK) {
        sgrt_cli_error(NULL);
        sgrt_scene_destroy(scene);
        return NULL;
    }
    return scene;
}

sgrt_context *sgrt_cli_context(const sgrt_cli_options *o)
{
    sgrt_context_options co = {0};
    sgrt_context *ctx = NULL;
    co.device = o->device;
    co.no_cache = o->no_cache;
    co.generic = o->generic;
    co.verbose = o->verbose;
    if (sgrt_context_create(&co, &ctx) != SGRT_OK) {
        sgrt_cli_error("opening the OpenCL device");
        return NULL;
    }
    return ctx;
}

sgrt_accel *sgrt_cli_build_accel(const sgrt_cli_options *o, const sgrt_scene *scene)
{
    sgrt_accel_type type = sgrt_accel_type_default();
    sgrt_accel *accel = NULL;
    if (o->accel_name && sgrt_accel_type_parse(o->accel_name, &type) != SGRT_OK) {
        sgrt_cli_error(NULL);
        return NULL;
    }
    if (sgrt_accel_build(scene, type, &o->params, &accel) != SGRT_OK) {
        sgrt_cli_error("building the structure");
        return NULL;
    }
    return accel;
}
