/* test_scene_json.c — .json scene files: fields, defaults, path search,
 * malformed JSON with line:column, missing fields and wrong types. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "support.h"
#include "scene/scene.h"

static const char *tri_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

static void test_full(void **state)
{
    (void)state;
    sgrt_test_write_text("tri.obj", tri_obj);
    const char *p = sgrt_test_write_text(
        "full.json", "{\"mesh\": \"tri.obj\", \"comment\": \"x\", \"_note\": 1,\n"
                     " \"camera\": {\"eye\": [0, 0, 5], \"look_at\": [0, 0, 0], \"up\": [0, 1, 0], \"fov\": 30},\n"
                     " \"lights\": [{\"position\": [1, 2, 3], \"intensity\": [4, 5, 6]},\n"
                     "            {\"position\": [0, 0, 1], \"intensity\": 2}],\n"
                     " \"width\": 640, \"height\": 480}\n");
    sgrt_scene *s = sgrt_test_load(p);
    assert_int_equal(s->num_triangles, 1);
    assert_int_equal(s->width, 640);
    assert_int_equal(s->height, 480);
    assert_true(s->camera.eye[2] == 5.0f && s->camera.fov_deg == 30.0f);
    assert_int_equal(s->num_lights, 2);
    assert_true(s->lights[0].position.y == 2.0f && s->lights[0].intensity.z == 6.0f);
    assert_true(s->lights[1].intensity.x == 2.0f && s->lights[1].intensity.z == 2.0f);
    sgrt_scene_info info;
    sgrt_scene_get_info(s, &info);
    assert_true(info.load_seconds >= 0.0);
    sgrt_scene_destroy(s);
}

static void test_defaults(void **state)
{
    (void)state;
    sgrt_test_write_text("tri.obj", tri_obj);
    sgrt_scene *s = sgrt_test_load(sgrt_test_write_text("min.json", "{\"mesh\": \"tri.obj\"}"));
    assert_int_equal(s->width, SGRT_DEFAULT_WIDTH);
    assert_int_equal(s->height, SGRT_DEFAULT_HEIGHT);
    assert_int_equal(s->num_lights, 1);
    sgrt_scene_destroy(s);
    s = sgrt_test_load(sgrt_test_write_text("nol.json", "{\"mesh\": \"tri.obj\", \"lights\": []}"));
    assert_int_equal(s->num_lights, 0);
    sgrt_scene_destroy(s);
    s = sgrt_test_load(
        sgrt_test_write_text("cam.json", "{\"mesh\": \"tri.obj\", \"camera\": {\"eye\": [0,0,3], \"look_at\": [0,0,0]}}"));
    assert_int_equal(s->num_lights, 1);
    assert_true(s->camera.eye[2] == 3.0f && s->camera.up[1] == 1.0f && s->camera.fov_deg == 45.0f);
    sgrt_scene_destroy(s);
    /* subdivide applies to the JSON mesh too */
    sgrt_load_options opt = {2, 1};
    SGRT_ASSERT_OK(sgrt_scene_load(sgrt_test_write_text("sub.json", "{\"mesh\": \"tri.obj\"}"), &opt, &s));
    assert_int_equal(s->num_triangles, 4);
    sgrt_scene_destroy(s);
}

static void test_search_path(void **state)
{
    (void)state;
    char dir[600], cmd[1400], out[64];
    snprintf(dir, sizeof dir, "%s/meshes", sgrt_test_tmpdir());
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/sub' '%s/scenes'", dir, sgrt_test_tmpdir());
    assert_int_equal(sgrt_test_run(cmd, out, sizeof out), 0);
    sgrt_test_write_text("meshes/sub/found.obj", tri_obj);
    const char *p = sgrt_test_write_text("scenes/s.json", "{\"mesh\": \"sub/found.obj\"}");
    /* Not found without the search path: message lists the places tried. */
    unsetenv("SGRT_SCENE_PATH");
    sgrt_test_load_fails(p, SGRT_ERR_IO, "s.json", "sub/found.obj' not found; tried:");
    char env[700];
    snprintf(env, sizeof env, "/nonexistent:%s", dir);
    setenv("SGRT_SCENE_PATH", env, 1);
    sgrt_scene *s = sgrt_test_load(p);
    assert_int_equal(s->num_triangles, 1);
    assert_non_null(strstr(s->path, "s.json"));
    sgrt_scene_destroy(s);
    unsetenv("SGRT_SCENE_PATH");
    /* Relative to the JSON file's own directory. */
    sgrt_test_write_text("scenes/near.obj", tri_obj);
    s = sgrt_test_load(sgrt_test_write_text("scenes/n.json", "{\"mesh\": \"near.obj\"}"));
    sgrt_scene_destroy(s);
    /* Absolute path. */
    char abs_json[1400];
    snprintf(abs_json, sizeof abs_json, "{\"mesh\": \"%s/scenes/near.obj\"}", sgrt_test_tmpdir());
    s = sgrt_test_load(sgrt_test_write_text("abs.json", abs_json));
    sgrt_scene_destroy(s);
    char resolved[1024];
    assert_int_equal(sgrt_scene_resolve_path("/nonexistent/x.obj", ".", resolved, sizeof resolved), SGRT_ERR_IO);
}

static void test_malformed(void **state)
{
    (void)state;
    sgrt_test_load_fails(sgrt_test_write_text("bad1.json", "{\n  \"mesh\": \"tri.obj\",\n  \"width\": 10,,\n}"), SGRT_ERR_PARSE,
                "bad1.json:3:", "malformed JSON");
    sgrt_test_load_fails(sgrt_test_write_text("bad2.json", ""), SGRT_ERR_PARSE, "bad2.json:1:1", NULL);
    sgrt_test_load_fails(sgrt_test_write_text("bad3.json", "{\"mesh\": \"tri.obj\"\n\n  \"x\" }"), SGRT_ERR_PARSE,
                "bad3.json:3:", NULL);
    sgrt_test_load_fails(sgrt_test_write_text("bad4.json", "[1, 2]"), SGRT_ERR_PARSE, "bad4.json", "JSON object");
}

static void test_fields(void **state)
{
    (void)state;
    sgrt_test_write_text("tri.obj", tri_obj);
    struct {
        const char *json;
        sgrt_status st;
        const char *msg;
    } cases[] = {
        {"{}", SGRT_ERR_PARSE, "missing required field \"mesh\""},
        {"{\"mesh\": 3}", SGRT_ERR_PARSE, "mesh: expected a non-empty string"},
        {"{\"mesh\": \"tri.obj\", \"widht\": 3}", SGRT_ERR_PARSE, "unknown key \"widht\""},
        {"{\"mesh\": \"tri.obj\", \"width\": 0}", SGRT_ERR_INVALID_ARGUMENT, "width"},
        {"{\"mesh\": \"tri.obj\", \"width\": -5}", SGRT_ERR_INVALID_ARGUMENT, "width"},
        {"{\"mesh\": \"tri.obj\", \"height\": 100000}", SGRT_ERR_INVALID_ARGUMENT, "height"},
        {"{\"mesh\": \"tri.obj\", \"height\": 10.5}", SGRT_ERR_INVALID_ARGUMENT, "height"},
        {"{\"mesh\": \"tri.obj\", \"width\": \"big\"}", SGRT_ERR_PARSE, "width: expected an integer"},
        {"{\"mesh\": \"tri.obj\", \"camera\": []}", SGRT_ERR_PARSE, "camera: expected an object"},
        {"{\"mesh\": \"tri.obj\", \"camera\": {\"look_at\": [0,0,0]}}", SGRT_ERR_PARSE, "\"eye\""},
        {"{\"mesh\": \"tri.obj\", \"camera\": {\"eye\": [0,0,1]}}", SGRT_ERR_PARSE, "\"look_at\""},
        {"{\"mesh\": \"tri.obj\", \"camera\": {\"eye\": [0,0], \"look_at\": [0,0,0]}}", SGRT_ERR_PARSE, "camera.eye"},
        {"{\"mesh\": \"tri.obj\", \"camera\": {\"eye\": [0,\"a\",1], \"look_at\": [0,0,0]}}", SGRT_ERR_PARSE,
         "camera.eye[1]"},
        {"{\"mesh\": \"tri.obj\", \"camera\": {\"eye\": [0,0,1e39], \"look_at\": [0,0,0]}}", SGRT_ERR_PARSE,
         "finite"},
        {"{\"mesh\": \"tri.obj\", \"camera\": {\"eye\": [0,0,1], \"look_at\": [0,0,0], \"fov\": 180}}",
         SGRT_ERR_INVALID_ARGUMENT, "fov"},
        {"{\"mesh\": \"tri.obj\", \"camera\": {\"eye\": [0,0,1], \"look_at\": [0,0,1]}}", SGRT_ERR_INVALID_ARGUMENT,
         "eye equals look_at"},
        {"{\"mesh\": \"tri.obj\", \"camera\": {\"eye\": [0,0,1], \"look_at\": [0,0,0], \"up\": [0,0,2]}}",
         SGRT_ERR_INVALID_ARGUMENT, "parallel"},
        {"{\"mesh\": \"tri.obj\", \"lights\": {}}", SGRT_ERR_PARSE, "lights: expected an array"},
        {"{\"mesh\": \"tri.obj\", \"lights\": [{\"position\": [0,0,0]}]}", SGRT_ERR_PARSE, "lights[0]"},
        {"{\"mesh\": \"tri.obj\", \"lights\": [{\"position\": [0,0,0], \"intensity\": -1}]}",
         SGRT_ERR_INVALID_ARGUMENT, "negative"},
        {"{\"mesh\": \"tri.obj\", \"lights\": [{\"position\": [0,0,0], \"intensity\": [1,1,1], \"x\": 1}]}",
         SGRT_ERR_PARSE, "unknown key \"x\""},
        {"{\"mesh\": \"missing.obj\"}", SGRT_ERR_IO, "not found"},
        {"{\"mesh\": \"tri.txt\"}", SGRT_ERR_IO, "not found"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char name[32];
        snprintf(name, sizeof name, "f%zu.json", i);
        sgrt_test_load_fails(sgrt_test_write_text(name, cases[i].json), cases[i].st, name, cases[i].msg);
    }
    /* A mesh error inside a scene names both files. */
    sgrt_test_write_text("badmesh.obj", "v 0 0 0\nf 1 2 3\n");
    sgrt_test_load_fails(sgrt_test_write_text("bm.json", "{\"mesh\": \"badmesh.obj\"}"), SGRT_ERR_PARSE, "bm.json",
                "badmesh.obj:2");
}

static void test_repo_scene_files(void **state)
{
    (void)state;
    /* Every scenes/NAME.json parses; when the shared scenes are present the
     * small ones load fully. */
    static const char *const files[] = {"head", "crytek-sponza", "dabrovic-sponza", "sibenik", "stanford-dragon",
                                        "conference", "stanford-bunny", "viva-balloon"};
    char path[1024];
    snprintf(path, sizeof path, "%s/../shared/scenes/head/head.obj.gz", SGRT_SOURCE_DIR);
    if (access(path, R_OK) != 0) {
        print_message("shared scenes not found (%s): skipped\n", path);
        skip();
    }
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(path, sizeof path, "%s/scenes/%s.json", SGRT_SOURCE_DIR, files[i]);
        if (strcmp(files[i], "stanford-dragon") == 0)
            continue; /* loaded in test_scene_builtin's dragon test */
        sgrt_scene *s = sgrt_test_load(path);
        assert_true(s->num_triangles > 10000);
        assert_int_equal(s->width, 1024);
        assert_int_equal(s->height, 768);
        assert_true(s->num_lights >= 2);
        sgrt_scene_destroy(s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full),      cmocka_unit_test(test_defaults), cmocka_unit_test(test_search_path),
        cmocka_unit_test(test_malformed), cmocka_unit_test(test_fields),   cmocka_unit_test(test_repo_scene_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
