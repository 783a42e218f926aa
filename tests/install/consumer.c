/* consumer.c — a program outside the tree that links an installed libsgrt
 * and includes both installed API headers (sgrt.h, bench.h). */
#include <stdio.h>

#include <sgrt/bench.h>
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
    printf("consumer: %u triangles, checksum %016llx\n", info.num_triangles,
           (unsigned long long)sgrt_bench_scene_checksum(scene));
    sgrt_scene_destroy(scene);
    return info.num_triangles > 0 ? 0 : 1;
}
