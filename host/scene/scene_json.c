/* scene_json.c — .json scene files.
 *
 * Format (one JSON object; keys are case-sensitive; an unknown key is an
 * error, except "comment" and keys starting with "_", which are ignored):
 *
 *   {
 *     "mesh": "stanford-dragon/dragon.obj.gz",
 *     "camera": {
 *       "eye": [x, y, z],
 *       "look_at": [x, y, z],
 *       "up": [0, 1, 0],
 *       "fov": 40
 *     },
 *     "lights": [
 *       {"position": [x, y, z], "intensity": [r, g, b]}
 *     ],
 *     "width": 1024,
 *     "height": 768
 *   }
 *
 *   mesh     required string: .obj, .obj.gz, .ply or .ply.gz. A relative path
 *            is looked up relative to the scene file's directory, then in
 *            each directory of $SGRT_SCENE_PATH (colon-separated), then in
 *            the project's scenes/, the shared benchmark scenes
 *            (../shared/scenes of the source tree) and ../shared/scenes-extra.
 *   camera   optional object; absent: a camera that frames the mesh's
 *            bounding box (as for a bare mesh). eye and look_at required,
 *            up defaults to [0, 1, 0] (must not be parallel to the view
 *            direction), fov is the vertical field of view in degrees,
 *            0 < fov < 180, default 45.
 *   lights   optional array of point lights; absent: one default light near
 *            the camera with irradiance about 1 at the scene centre; [] means
 *            no point lights. position required; intensity (W/sr) is an array
 *            [r, g, b] or one number for grey, finite and >= 0.
 *   width, height  optional integers 1..16384, default 1024 x 768.
 *
 * Emission comes from the mesh's MTL (Ke). sgrt_load_options.subdivide
 * applies to the mesh after loading. Syntax errors give file:line:column. */
#define _POSIX_C_SOURCE 200809L
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/parse_util.h"
#include "scene/scene.h"
#include "scene/scene_internal.h"
#include "util/error.h"

static int ignored_key(const char *k) { return k[0] == '_' || strcmp(k, "comment") == 0; }

static sgrt_status check_keys(const char *path, const char *where, const cJSON *obj, const char *const *allowed)
{
    for (const cJSON *it = obj->child; it; it = it->next) {
        if (!it->string || ignored_key(it->string))
            continue;
        int ok = 0;
        for (const char *const *a = allowed; *a; a++)
            if (strcmp(*a, it->string) == 0)
                ok = 1;
        if (!ok)
            return sgrt_fail(SGRT_ERR_PARSE, "%s: %s: unknown key \"%s\"", path, where, it->string);
    }
    return SGRT_OK;
}

static const char *json_type_name(const cJSON *v)
{
    if (cJSON_IsNumber(v))
        return "a number";
    if (cJSON_IsString(v))
        return "a string";
    if (cJSON_IsArray(v))
        return "an array";
    if (cJSON_IsObject(v))
        return "an object";
    if (cJSON_IsBool(v))
        return "a boolean";
    if (cJSON_IsNull(v))
        return "null";
    return "invalid";
}

static sgrt_status get_vec3(const char *path, const char *where, const cJSON *v, float out[3])
{
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 3)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: %s: expected an array of 3 numbers, got %s", path, where,
                         cJSON_IsArray(v) ? "an array of another length" : json_type_name(v));
    int i = 0;
    for (const cJSON *e = v->child; e; e = e->next, i++) {
        if (!cJSON_IsNumber(e))
            return sgrt_fail(SGRT_ERR_PARSE, "%s: %s[%d]: expected a number, got %s", path, where, i,
                             json_type_name(e));
        float f = (float)e->valuedouble;
        if (!isfinite(e->valuedouble) || !isfinite(f))
            return sgrt_fail(SGRT_ERR_PARSE, "%s: %s[%d]: not a finite float (%g)", path, where, i, e->valuedouble);
        out[i] = f;
    }
    return SGRT_OK;
}

static sgrt_status get_size(const char *path, const char *key, const cJSON *v, uint32_t *out)
{
    if (!cJSON_IsNumber(v))
        return sgrt_fail(SGRT_ERR_PARSE, "%s: %s: expected an integer, got %s", path, key, json_type_name(v));
    double d = v->valuedouble;
    if (!(d == floor(d)) || d < 1 || d > SGRT_MAX_IMAGE_SIDE)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: %s: %g is not an integer in 1..%u", path, key, d,
                         SGRT_MAX_IMAGE_SIDE);
    *out = (uint32_t)d;
    return SGRT_OK;
}

static sgrt_status parse_camera(const char *path, const cJSON *cam, sgrt_camera_desc *c)
{
    static const char *const keys[] = {"eye", "look_at", "up", "fov", NULL};
    if (!cJSON_IsObject(cam))
        return sgrt_fail(SGRT_ERR_PARSE, "%s: camera: expected an object, got %s", path, json_type_name(cam));
    sgrt_status st = check_keys(path, "camera", cam, keys);
    if (st != SGRT_OK)
        return st;
    const cJSON *eye = cJSON_GetObjectItemCaseSensitive(cam, "eye");
    const cJSON *at = cJSON_GetObjectItemCaseSensitive(cam, "look_at");
    const cJSON *up = cJSON_GetObjectItemCaseSensitive(cam, "up");
    const cJSON *fov = cJSON_GetObjectItemCaseSensitive(cam, "fov");
    if (!eye)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: camera: missing required field \"eye\"", path);
    if (!at)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: camera: missing required field \"look_at\"", path);
    if ((st = get_vec3(path, "camera.eye", eye, c->eye)) != SGRT_OK ||
        (st = get_vec3(path, "camera.look_at", at, c->look_at)) != SGRT_OK)
        return st;
    c->up[0] = 0.0f;
    c->up[1] = 1.0f;
    c->up[2] = 0.0f;
    if (up && (st = get_vec3(path, "camera.up", up, c->up)) != SGRT_OK)
        return st;
    c->fov_deg = 45.0f;
    if (fov) {
        if (!cJSON_IsNumber(fov))
            return sgrt_fail(SGRT_ERR_PARSE, "%s: camera.fov: expected a number, got %s", path,
                             json_type_name(fov));
        if (!(fov->valuedouble > 0.0 && fov->valuedouble < 180.0))
            return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: camera.fov: %g out of range (0, 180) degrees", path,
                             fov->valuedouble);
        c->fov_deg = (float)fov->valuedouble;
    }
    return SGRT_OK;
}

static sgrt_status parse_lights(const char *path, const cJSON *lights, sgrt_scene *s)
{
    static const char *const keys[] = {"position", "intensity", NULL};
    if (!cJSON_IsArray(lights))
        return sgrt_fail(SGRT_ERR_PARSE, "%s: lights: expected an array, got %s", path, json_type_name(lights));
    int i = 0;
    for (const cJSON *l = lights->child; l; l = l->next, i++) {
        char where[64];
        snprintf(where, sizeof where, "lights[%d]", i);
        if (!cJSON_IsObject(l))
            return sgrt_fail(SGRT_ERR_PARSE, "%s: %s: expected an object, got %s", path, where, json_type_name(l));
        sgrt_status st = check_keys(path, where, l, keys);
        if (st != SGRT_OK)
            return st;
        const cJSON *pos = cJSON_GetObjectItemCaseSensitive(l, "position");
        const cJSON *in = cJSON_GetObjectItemCaseSensitive(l, "intensity");
        if (!pos)
            return sgrt_fail(SGRT_ERR_PARSE, "%s: %s: missing required field \"position\"", path, where);
        if (!in)
            return sgrt_fail(SGRT_ERR_PARSE, "%s: %s: missing required field \"intensity\"", path, where);
        float p[3], rgb[3];
        char w2[96];
        snprintf(w2, sizeof w2, "%s.position", where);
        if ((st = get_vec3(path, w2, pos, p)) != SGRT_OK)
            return st;
        snprintf(w2, sizeof w2, "%s.intensity", where);
        if (cJSON_IsNumber(in)) {
            if (!isfinite(in->valuedouble) || !isfinite((float)in->valuedouble))
                return sgrt_fail(SGRT_ERR_PARSE, "%s: %s: not a finite float", path, w2);
            rgb[0] = rgb[1] = rgb[2] = (float)in->valuedouble;
        } else if ((st = get_vec3(path, w2, in, rgb)) != SGRT_OK) {
            return st;
        }
        if (rgb[0] < 0 || rgb[1] < 0 || rgb[2] < 0)
            return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: %s: negative intensity", path, w2);
        if ((st = sgrt_scene_add_light(s, p, rgb)) != SGRT_OK)
            return st;
    }
    return SGRT_OK;
}

sgrt_status sgrt_load_scene_json(sgrt_scene *s, const char *path, const sgrt_load_options *options)
{
    static const char *const keys[] = {"mesh", "camera", "lights", "width", "height", NULL};
    char *buf = NULL;
    size_t len = 0;
    sgrt_status st = sgrt_read_file(path, &buf, &len);
    if (st != SGRT_OK)
        return st;
    const char *errp = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(buf, len, &errp, 0);
    if (!root) {
        uint32_t line, col;
        size_t off = errp && errp >= buf && errp <= buf + len ? (size_t)(errp - buf) : 0;
        sgrt_text_position(buf, off, &line, &col);
        st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u:%u: malformed JSON%s", path, line, col,
                       len == 0 ? " (empty file)" : "");
        free(buf);
        return st;
    }
    free(buf);
    const cJSON *mesh = NULL, *cam = NULL, *lights = NULL, *w = NULL, *h = NULL;
    if (!cJSON_IsObject(root)) {
        st = sgrt_fail(SGRT_ERR_PARSE, "%s: expected a JSON object at the top, got %s", path, json_type_name(root));
        goto done;
    }
    if ((st = check_keys(path, "scene", root, keys)) != SGRT_OK)
        goto done;
    mesh = cJSON_GetObjectItemCaseSensitive(root, "mesh");
    cam = cJSON_GetObjectItemCaseSensitive(root, "camera");
    lights = cJSON_GetObjectItemCaseSensitive(root, "lights");
    w = cJSON_GetObjectItemCaseSensitive(root, "width");
    h = cJSON_GetObjectItemCaseSensitive(root, "height");
    if (!mesh) {
        st = sgrt_fail(SGRT_ERR_PARSE, "%s: missing required field \"mesh\"", path);
        goto done;
    }
    if (!cJSON_IsString(mesh) || !mesh->valuestring[0]) {
        st = sgrt_fail(SGRT_ERR_PARSE, "%s: mesh: expected a non-empty string, got %s", path,
                       cJSON_IsString(mesh) ? "\"\"" : json_type_name(mesh));
        goto done;
    }
    if ((w && (st = get_size(path, "width", w, &s->width)) != SGRT_OK) ||
        (h && (st = get_size(path, "height", h, &s->height)) != SGRT_OK))
        goto done;
    if (cam && (st = parse_camera(path, cam, &s->camera)) != SGRT_OK)
        goto done;
    if (lights && (st = parse_lights(path, lights, s)) != SGRT_OK)
        goto done;
    char dir[2048], found[4096];
    sgrt_path_dirname(path, dir, sizeof dir);
    if ((st = sgrt_scene_resolve_path(mesh->valuestring, dir, found, sizeof found)) != SGRT_OK) {
        sgrt_error_prefix("%s", path);
        goto done;
    }
    if ((st = sgrt_scene_load_mesh(s, found)) != SGRT_OK) {
        sgrt_error_prefix("%s: mesh", path);
        goto done;
    }
    if (options && options->subdivide > 1 && (st = sgrt_scene_subdivide(s, options->subdivide)) != SGRT_OK)
        goto done;
    if (!cam) {
        sgrt_scene_frame_camera_ex(s, lights == NULL);
    } else if (!lights) {
        /* A stated camera but no lights: the default light near that eye. */
        sgrt_camera_desc c = s->camera;
        sgrt_scene_frame_camera_ex(s, 1);
        float d2 = 0.0f, pos[3];
        for (int a = 0; a < 3; a++)
            pos[a] = c.eye[a] + 0.1f * (c.eye[a] - c.look_at[a]) + (a == 1 ? 0.05f : 0.0f);
        s->camera = c;
        if (s->num_lights == 1) {
            float lo[3], hi[3], ctr[3];
            sgrt_scene_bounds(s, lo, hi);
            for (int a = 0; a < 3; a++) {
                ctr[a] = lo[a] <= hi[a] ? 0.5f * (lo[a] + hi[a]) : c.look_at[a];
                d2 += (pos[a] - ctr[a]) * (pos[a] - ctr[a]);
            }
            s->lights[0].position.x = pos[0];
            s->lights[0].position.y = pos[1];
            s->lights[0].position.z = pos[2];
            s->lights[0].intensity.x = s->lights[0].intensity.y = s->lights[0].intensity.z =
                d2 > 0.0f ? d2 : 1.0f;
        }
    }
done:
    cJSON_Delete(root);
    return st;
}
