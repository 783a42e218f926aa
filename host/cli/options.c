/* options.c — the option parser and the shared steps of the subcommands. */
#include <errno.h>
#include <limits.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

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

/** How an option's value is read into its field. */
typedef enum opt_kind {
    OPT_FLAG,     /**< no value: the int field becomes 1 */
    OPT_STRING,   /**< const char *: the value as given */
    OPT_U32,      /**< uint32_t >= 1 */
    OPT_U32_ZERO, /**< uint32_t >= 0 */
    OPT_POSITIVE, /**< float > 0, finite */
    OPT_VEC3,     /**< float[3]: X,Y,Z */
    OPT_FOV,      /**< float in (0, 180) */
    OPT_SPLIT     /**< float >= 0; 0 is stored as -1 (the parameter's 0 means the default, --split 0 means none) */
} opt_kind;

/** No "given" flag for the option. */
#define OPT_NO_FLAG ((size_t)-1)

/** One accepted option: its name, the group of subcommands that accept it,
 *  how its value is read, the field of sgrt_cli_options it sets and the
 *  int field that records that it was given (OPT_NO_FLAG: none). */
typedef struct opt_spec {
    const char *name;
    unsigned group;
    opt_kind kind;
    size_t field;
    size_t given;
} opt_spec;

#define OPT(name, group, kind, field) {name, group, kind, offsetof(sgrt_cli_options, field), OPT_NO_FLAG}
#define OPT_GIVEN(name, group, kind, field, given) \
    {name, group, kind, offsetof(sgrt_cli_options, field), offsetof(sgrt_cli_options, given)}

static const opt_spec specs[] = {
    OPT("--builtin", SGRT_CLI_SCENE, OPT_STRING, builtin),
    OPT("--subdivide", SGRT_CLI_SCENE, OPT_U32, subdivide),
    OPT("--width", SGRT_CLI_SCENE, OPT_U32, width),
    OPT("--height", SGRT_CLI_SCENE, OPT_U32, height),
    OPT_GIVEN("--eye", SGRT_CLI_SCENE, OPT_VEC3, eye, eye_set),
    OPT_GIVEN("--look", SGRT_CLI_SCENE, OPT_VEC3, look, look_set),
    OPT_GIVEN("--up", SGRT_CLI_SCENE, OPT_VEC3, up, up_set),
    OPT("--fov", SGRT_CLI_SCENE, OPT_FOV, fov),
    OPT("--accel", SGRT_CLI_ACCEL, OPT_STRING, accel_name),
    OPT("--res", SGRT_CLI_ACCEL, OPT_U32, params.resolution), /* the builder checks its range (bvh: 1 = full sweep) */
    OPT("--depth", SGRT_CLI_ACCEL, OPT_U32, params.max_depth),
    OPT("--leaf", SGRT_CLI_ACCEL, OPT_U32, params.leaf_size),
    OPT("--cost-t", SGRT_CLI_ACCEL, OPT_POSITIVE, params.cost_traversal),
    OPT("--cost-i", SGRT_CLI_ACCEL, OPT_POSITIVE, params.cost_intersect),
    OPT("--big", SGRT_CLI_ACCEL, OPT_POSITIVE, params.big_threshold),
    OPT("--threads", SGRT_CLI_ACCEL, OPT_U32, params.threads),
    OPT("--split", SGRT_CLI_ACCEL, OPT_SPLIT, params.split_budget),
    OPT("--device", SGRT_CLI_DEVICE, OPT_STRING, device),
    OPT("--no-cache", SGRT_CLI_DEVICE, OPT_FLAG, no_cache),
    OPT("--generic", SGRT_CLI_DEVICE, OPT_FLAG, generic),
    OPT("-o", SGRT_CLI_RENDER, OPT_STRING, output),
    OPT("--png", SGRT_CLI_RENDER, OPT_STRING, png),
    OPT("--half", SGRT_CLI_RENDER, OPT_FLAG, half),
    OPT("--mode", SGRT_CLI_RENDER, OPT_STRING, mode),
    OPT("--spp", SGRT_CLI_RENDER, OPT_U32, spp),
    OPT_GIVEN("--bounces", SGRT_CLI_RENDER, OPT_U32_ZERO, bounces, bounces_given),
    OPT("--seed", SGRT_CLI_RENDER, OPT_U32_ZERO, seed),
    OPT("--reference", SGRT_CLI_RENDER, OPT_STRING, reference),
    OPT("--error-log", SGRT_CLI_RENDER, OPT_STRING, error_log),
    OPT("--pass-spp", SGRT_CLI_RENDER, OPT_U32, pass_spp),
    OPT("--checkpoint", SGRT_CLI_RENDER, OPT_POSITIVE, checkpoint),
    OPT("--rays", SGRT_CLI_TRACE, OPT_STRING, rays),
    OPT("--hits", SGRT_CLI_TRACE, OPT_STRING, hits),
    OPT("--occluded", SGRT_CLI_TRACE, OPT_FLAG, occluded),
    OPT("--devices", SGRT_CLI_INFO, OPT_FLAG, devices),
    OPT("--accels", SGRT_CLI_INFO, OPT_FLAG, accels),
    OPT_GIVEN("--warmup", SGRT_CLI_BENCH, OPT_U32_ZERO, warmup, warmup_set),
    OPT_GIVEN("--runs", SGRT_CLI_BENCH, OPT_U32, runs, runs_set),
    OPT_GIVEN("--builds", SGRT_CLI_BENCH, OPT_U32, builds, builds_set),
    OPT_GIVEN("--check", SGRT_CLI_BENCH, OPT_U32_ZERO, check, check_set),
    OPT("--json", SGRT_CLI_BENCH, OPT_STRING, json),
    OPT("--stats", SGRT_CLI_BENCH, OPT_FLAG, stats),
    OPT("--kernel", SGRT_CLI_BENCH, OPT_STRING, kernel),
};

/** The accepted option named a, or NULL. */
static const opt_spec *find_option(const char *a, unsigned accepted)
{
    for (size_t k = 0; k < sizeof specs / sizeof specs[0]; ++k)
        if (!strcmp(a, specs[k].name) && (specs[k].group & accepted))
            return &specs[k];
    return NULL;
}

/** Store value v of option s (as typed: a) in *o; prints the problem and returns 0 when v is not valid. */
static int set_option(const opt_spec *s, const char *a, const char *v, sgrt_cli_options *o)
{
    char *field = (char *)o + s->field;
    if (s->given != OPT_NO_FLAG)
        *(int *)((char *)o + s->given) = 1;
    switch (s->kind) {
    case OPT_FLAG:
        *(int *)field = 1;
        return 1;
    case OPT_STRING:
        *(const char **)field = v;
        return 1;
    case OPT_U32:
        return parse_u32(a, v, 1, (uint32_t *)field);
    case OPT_U32_ZERO:
        return parse_u32(a, v, 0, (uint32_t *)field);
    case OPT_POSITIVE:
        return parse_float(a, v, (float *)field);
    case OPT_VEC3:
        return parse_vec3(a, v, (float *)field);
    case OPT_FOV:
        if (!parse_float(a, v, (float *)field))
            return 0;
        if (!(*(float *)field < 180.0f)) {
            fprintf(stderr, "sgrt: --fov: '%s' is not a field of view in (0, 180) degrees\n", v);
            return 0;
        }
        return 1;
    case OPT_SPLIT:
        if (!parse_number(a, v, 1, (float *)field))
            return 0;
        if (*(float *)field == 0.0f)
            *(float *)field = -1.0f;
        return 1;
    }
    return 0;
}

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
        const opt_spec *s = find_option(a, accepted);
        if (!s) {
            fprintf(stderr, "sgrt: unknown option '%s'\n\n%s", a, usage);
            return 2;
        }
        const char *v = NULL;
        if (s->kind != OPT_FLAG) {
            if (i + 1 >= argc) {
                fprintf(stderr, "sgrt: %s needs a value\n", a);
                return 2;
            }
            v = argv[++i];
        }
        if (!set_option(s, a, v, o))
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
    const char *step = NULL; /* what failed, when it was not the loading */
    if (st == SGRT_OK && (o->eye_set || o->look_set || o->up_set || o->fov > 0.0f)) {
        st = sgrt_scene_set_camera(scene, o->eye_set ? o->eye : NULL, o->look_set ? o->look : NULL,
                                   o->up_set ? o->up : NULL, o->fov);
        step = "--eye/--look/--up/--fov";
    }
    if (st != SGRT_OK) {
        sgrt_cli_error(step);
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
