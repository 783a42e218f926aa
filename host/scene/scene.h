/* scene.h — the scene as the library holds it (internal; tests include it). */
#ifndef SGRT_HOST_SCENE_H
#define SGRT_HOST_SCENE_H

#include <stdint.h>

#include "sgrt/sgrt.h"

#define SGRT_DEFAULT_WIDTH 1024u
#define SGRT_DEFAULT_HEIGHT 768u
#define SGRT_MAX_IMAGE_SIDE 16384u
#define SGRT_MATERIAL_NAME_MAX 64

/** Camera as a scene file states it (converted to sgrt_camera for kernels). */
typedef struct sgrt_camera_desc {
    float eye[3];
    float look_at[3];
    float up[3];
    float fov_deg; /**< vertical field of view in degrees, (0, 180) */
} sgrt_camera_desc;

struct sgrt_scene {
    char *path;                  /**< file it came from, or "builtin:NAME" */
    uint32_t num_vertices;
    float *vertices;             /**< 3 floats per vertex */
    uint32_t num_triangles;
    uint32_t *indices;           /**< 3 vertex indices per triangle, fan order of the file */
    uint32_t *tri_material;      /**< material index per triangle */
    uint32_t num_materials;      /**< >= 1; material 0 is the default white diffuse */
    sgrt_material *materials;
    char (*material_names)[SGRT_MATERIAL_NAME_MAX];
    sgrt_camera_desc camera;
    uint32_t num_lights;
    sgrt_point_light *lights;
    uint32_t width, height;
    double load_seconds;
};

/** Allocate an empty scene with the default material, size and no geometry. */
sgrt_scene *sgrt_scene_alloc(const char *path);

/** Validate a fully loaded scene (indices in range, finite coordinates,
 *  positive image size, finite camera); the message names `what`. */
sgrt_status sgrt_scene_validate(const sgrt_scene *scene, const char *what);

/** Give a scene without a camera or lights a camera that frames its
 *  bounding box and one point light above-behind the eye. */
void sgrt_scene_frame_camera(sgrt_scene *scene);

/** Bounding box of the used vertices (min = +inf, max = -inf for none). */
void sgrt_scene_bounds(const sgrt_scene *scene, float lo[3], float hi[3]);

/** Kernel camera for the scene's camera and image size. */
sgrt_camera sgrt_scene_kernel_camera(const sgrt_scene *scene);

/** Triangles gathered for upload (48 bytes each); caller frees. order:
 *  NULL for the scene's order (count ignored), else count scene triangle ids
 *  (triangle i of the result is scene triangle order[i]; a structure's device
 *  order, accel.h, which may list a triangle more than once). */
sgrt_triangle *sgrt_scene_gather_triangles(const sgrt_scene *scene, const uint32_t *order, uint32_t count);

/** Mesh loaders fill vertices, indices, tri_material and materials of an
 *  allocated scene; each failure names the file and line or byte offset. */
sgrt_status sgrt_load_obj(sgrt_scene *scene, const char *path);
sgrt_status sgrt_load_ply(sgrt_scene *scene, const char *path);
/** Load MTL materials into the scene (appending); names the file and line. */
sgrt_status sgrt_load_mtl(sgrt_scene *scene, const char *path);
/** Load a .json scene file: mesh, camera, lights, size. */
sgrt_status sgrt_load_scene_json(sgrt_scene *scene, const char *path, const sgrt_load_options *options);

/** Resolve a mesh path: absolute, relative to base_dir, or through
 *  SGRT_SCENE_PATH (colon-separated) and the compiled-in shared scene dir.
 *  Writes the found path into out (size cap); returns SGRT_ERR_IO naming
 *  every place tried when not found. */
sgrt_status sgrt_scene_resolve_path(const char *name, const char *base_dir, char *out, size_t cap);

/* sgrt_scene_subdivide is public (include/sgrt/sgrt.h). */

#endif
