/* consumer.c — a program outside the tree that links an installed libsgrt. */
#include <stdio.h>

#include <sgrt/sgrt.h>

int main(void)
{
    sgrt_scene *scene = NULL;
    if (sgrt_scene_builtin("cornell", &scene) != SGRT_OK) {
        fprintf(stderr, "consumer: %s\n", sgrt_last_error());
        return 1;
    }
    sgrt_scene_info info;
    sgrt_scene_get_info(scene, &info);
    printf("consumer: %u triangles\n", info.num_triangles);
    sgrt_scene_destroy(scene);
    return info.num_triangles > 0 ? 0 : 1;
}
