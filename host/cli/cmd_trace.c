/* cmd_trace.c — sgrt trace: a .rays file in, a .hits file out. */
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"

static const char *usage =
    "usage: sgrt trace (SCENE.json | MESH | --builtin NAME) --rays IN.rays --hits OUT.hits [options]\n"
    "\n"
    "  --accel NAME     bvh (default), brute (the oracle), sg, sg-sah, lsg, lsg-sah, kd, sg-sah-b,\n"
    "                   ilsg, ilsg-q\n"
    "  --occluded       any hit: a record holds some hit before tmax, or a miss\n"
    "  --res N --depth N --leaf N --cost-t X --cost-i X --big X --split X --threads N\n"
    "                   structure parameters (--split: BVH spatial split budget, 0 = off)\n"
    "  --subdivide N    split every triangle into N*N at load time\n"
    "  --eye X,Y,Z --look X,Y,Z --up X,Y,Z --fov DEG   override the scene's camera\n"
    "  --device D       OpenCL device index or name substring\n"
    "  --no-cache       do not use the kernel binary cache\n"
    "  --generic       build every shading feature and upload its buffers (no specialisation)\n"
    "  --verbose        print device, build options and buffers\n"
    "\n"
    "Triangle ids follow the fan triangulation of the input in file order.\n"
    ".rays: \"SGRAYS1\\0\", uint32 count, uint32 flags 0, count x (ox oy oz tmin dx dy dz tmax) float32\n"
    ".hits: \"SGHITS1\\0\", uint32 count, uint32 flags 0, count x (float32 t, uint32 prim, float32 u, v);\n"
    "       a miss is prim 0xFFFFFFFF, t = +inf; u, v are the barycentrics of vertices 1 and 2.\n";

int sgrt_cmd_trace(int argc, char **argv)
{
    sgrt_cli_options o;
    int rc = sgrt_cli_parse(argc, argv, 2, SGRT_CLI_SCENE | SGRT_CLI_ACCEL | SGRT_CLI_DEVICE | SGRT_CLI_TRACE,
                            usage, &o);
    if (rc)
        return rc == 1 ? 0 : 2;
    if (!o.rays || !o.hits) {
        fprintf(stderr, "sgrt: trace needs --rays IN.rays and --hits OUT.hits\n\n%s", usage);
        return 2;
    }
    sgrt_ray *rays = NULL;
    sgrt_hit *hits = NULL;
    uint32_t count = 0;
    sgrt_scene *scene = NULL;
    sgrt_accel *accel = NULL;
    sgrt_context *ctx = NULL;
    int status = 1;
    if (sgrt_rays_read(o.rays, &rays, &count) != SGRT_OK) {
        sgrt_cli_error(NULL);
        goto done;
    }
    if (!(scene = sgrt_cli_load_scene(&o)) || !(accel = sgrt_cli_build_accel(&o, scene)) ||
        !(ctx = sgrt_cli_context(&o)))
        goto done;
    hits = calloc(count ? count : 1, sizeof *hits);
    if (!hits) {
        fprintf(stderr, "sgrt: out of memory for %u hits\n", count);
        goto done;
    }
    if (sgrt_trace(ctx, accel, rays, count, o.occluded, hits) != SGRT_OK) {
        sgrt_cli_error("trace");
        goto done;
    }
    if (sgrt_hits_write(o.hits, hits, count) != SGRT_OK) {
        sgrt_cli_error(NULL);
        goto done;
    }
    if (o.verbose) {
        uint32_t nhit = 0;
        sgrt_accel_info ai;
        sgrt_accel_get_info(accel, &ai);
        for (uint32_t i = 0; i < count; ++i)
            nhit += hits[i].prim != SGRT_NO_HIT;
        fprintf(stderr, "sgrt: %u rays, %u hits (accel %s), written to %s\n", count, nhit,
                sgrt_accel_type_name(ai.type), o.hits);
    }
    status = 0;
done:
    free(hits);
    free(rays);
    sgrt_context_destroy(ctx);
    sgrt_accel_destroy(accel);
    sgrt_scene_destroy(scene);
    return status;
}
