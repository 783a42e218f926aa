/* scene_internal.h — helpers shared by the files of host/scene (internal). */
#ifndef SGRT_HOST_SCENE_INTERNAL_H
#define SGRT_HOST_SCENE_INTERNAL_H

#include "scene/scene.h"

/** Load a mesh file into an allocated scene by its extension (.obj,
 *  .obj.gz, .ply, .ply.gz); geometry and materials only. */
sgrt_status sgrt_scene_load_mesh(sgrt_scene *scene, const char *path);

/** Frame the camera on the bounding box; add the default light only when
 *  add_light is non-zero. */
void sgrt_scene_frame_camera_ex(sgrt_scene *scene, int add_light);

/** Append a point light; returns SGRT_ERR_OUT_OF_MEMORY on failure. */
sgrt_status sgrt_scene_add_light(sgrt_scene *scene, const float pos[3], const float intensity[3]);

/** Append a material (name, Kd, Ke, flags); its index in *index. */
sgrt_status sgrt_scene_add_material(sgrt_scene *scene, const char *name, const float kd[3],
                                    const float ke[3], uint32_t flags, uint32_t *index);

/** Default material albedo (material 0). */
#define SGRT_DEFAULT_KD 0.8f

#endif
