/* cmd_info.c — sgrt info: scene figures, structure figures, devices. */
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"
#include "sgrt/bench.h"

static const char *usage =
    "usage: sgrt info (SCENE.json | MESH | --builtin NAME) [--accel NAME [parameters]]\n"
    "       sgrt info --devices\n"
    "       sgrt info --accels\n"
    "\n"
    "  --accel NAME     also build the structure and print its figures (docs/design.md §6)\n"
    "  --res N --depth N --leaf N --cost-t X --cost-i X --big X --split X --threads N\n"
    "                   structure parameters (--split: BVH spatial split budget, 0 = off)\n"
    "  --subdivide N    split every triangle into N*N at load time\n"
    "  --eye X,Y,Z --look X,Y,Z --up X,Y,Z --fov DEG   override the scene's camera\n"
    "  --devices        list OpenCL platforms and devices with their indices for --device\n"
    "  --accels         list the structures this build implements, one per line;\n"
    "                   the default of render, trace and bench is marked (default)\n"
    "  --device D       with --devices --verbose: also open D and print the kernel cache location\n";

static void print_accel(const sgrt_accel_info *a)
{
    const sgrt_accel_params *p = &a->params;
    printf("accel            %s\n", sgrt_accel_type_name(a->type));
    printf("parameters       res %u, depth %u, leaf %u, cost-t %g, cost-i %g, big %g, split %g, threads %u\n",
           p->resolution, p->max_depth, p->leaf_size, (double)p->cost_traversal, (double)p->cost_intersect,
           (double)p->big_threshold, (double)p->split_budget, p->threads);
    printf("build time       %.3f s\n", a->build_seconds);
    printf("nodes            %llu (%llu inner, %llu leaves)\n", (unsigned long long)a->num_nodes,
           (unsigned long long)a->num_inner, (unsigned long long)a->num_leaves);
    printf("leaf depth       max %u, mean %.2f\n", a->max_depth, a->mean_leaf_depth);
    printf("references       %llu\n", (unsigned long long)a->num_references);
    unsigned long long mem = a->bytes_nodes + a->bytes_indices + a->bytes_planes;
    printf("memory           %llu bytes (nodes %llu, indices %llu, planes %llu); triangles %llu bytes\n", mem,
           (unsigned long long)a->bytes_nodes, (unsigned long long)a->bytes_indices,
           (unsigned long long)a->bytes_planes, (unsigned long long)a->bytes_triangles);
    if (a->bytes_order) {
        printf("triangle order   leaves address triangles in leaf order (no index buffer); the %llu-byte map\n"
               "                 to scene ids stays on the host\n",
               (unsigned long long)a->bytes_order);
        if (a->bytes_indices) /* bvh.c: copies of the triangles spatial splits cut */
            printf("triangle copies  %llu (spatial splits; their %llu bytes are the memory's indices)\n",
                   (unsigned long long)(a->bytes_indices / sizeof(sgrt_triangle)),
                   (unsigned long long)a->bytes_indices);
    }
    printf("surface area     %.6g (SAH cost %.6g)\n", a->surface_area, a->sah_cost);
    printf("stack entries    %u\n", a->stack_size);
}

int sgrt_cmd_info(int argc, char **argv)
{
    sgrt_cli_options o;
    int rc = sgrt_cli_parse(argc, argv, 2, SGRT_CLI_SCENE | SGRT_CLI_ACCEL | SGRT_CLI_DEVICE | SGRT_CLI_INFO,
                            usage, &o);
    if (rc)
        return rc == 1 ? 0 : 2;
    if (o.accels) {
        for (sgrt_accel_type t = 0; t <= SGRT_ACCEL_EMBREE; ++t)
            if (sgrt_accel_type_available(t))
                printf("%s%s\n", sgrt_accel_type_name(t), t == sgrt_accel_type_default() ? " (default)" : "");
        if (!o.devices && !o.scene_path && !o.builtin)
            return 0;
    }
    if (o.devices) {
        if (sgrt_devices_print(stdout) != SGRT_OK) {
            sgrt_cli_error(NULL);
            return 1;
        }
        if (o.verbose) {
            sgrt_context *ctx = sgrt_cli_context(&o);
            if (!ctx)
                return 1;
            printf("default device: %s\n", sgrt_context_device_description(ctx));
            sgrt_context_destroy(ctx);
        }
        if (!o.scene_path && !o.builtin)
            return 0;
    }
    sgrt_scene *scene = sgrt_cli_load_scene(&o);
    if (!scene)
        return 1;
    sgrt_scene_info si;
    sgrt_scene_get_info(scene, &si);
    printf("scene            %s\n", o.builtin ? o.builtin : o.scene_path);
    printf("triangles        %u (%u degenerate, %u emissive)\n", si.num_triangles, si.num_degenerate,
           si.num_emissive);
    printf("vertices         %u\n", si.num_vertices);
    printf("materials        %u\n", si.num_materials);
    printf("point lights     %u\n", si.num_lights);
    printf("bounding box     (%g, %g, %g) - (%g, %g, %g)\n", (double)si.bounds_min[0], (double)si.bounds_min[1],
           (double)si.bounds_min[2], (double)si.bounds_max[0], (double)si.bounds_max[1], (double)si.bounds_max[2]);
    printf("camera           eye (%g, %g, %g), look (%g, %g, %g), up (%g, %g, %g), fov %g\n", (double)si.eye[0],
           (double)si.eye[1], (double)si.eye[2], (double)si.look_at[0], (double)si.look_at[1],
           (double)si.look_at[2], (double)si.up[0], (double)si.up[1], (double)si.up[2], (double)si.fov_deg);
    printf("image            %ux%u\n", si.width, si.height);
    printf("load time        %.3f s\n", si.load_seconds);
    int status = 0;
    if (o.accel_name) {
        sgrt_accel *accel = sgrt_cli_build_accel(&o, scene);
        if (accel) {
            sgrt_accel_info ai;
            sgrt_accel_get_info(accel, &ai);
            print_accel(&ai);
            if (ai.num_references && si.num_triangles)
                printf("duplication      %.3f references per triangle\n",
                       (double)ai.num_references / si.num_triangles);
            sgrt_lsg_info ls;
            if ((ai.type == SGRT_ACCEL_LSG || ai.type == SGRT_ACCEL_LSG_SAH) &&
                sgrt_accel_get_lsg_info(accel, &ls) == SGRT_OK) {
                printf("inner primitives %llu in %llu inner nodes\n", (unsigned long long)ls.inner_prims,
                       (unsigned long long)ls.inner_with_prims);
                printf("loose widening   mean %.4f, max %.4f of the slab width (%llu children)\n", ls.loose_mean,
                       ls.loose_max, (unsigned long long)ls.loose_children);
            }
            sgrt_ilsg_info il;
            if ((ai.type == SGRT_ACCEL_ILSG || ai.type == SGRT_ACCEL_ILSG_Q) &&
                sgrt_accel_get_ilsg_info(accel, &il) == SGRT_OK) {
                printf("size classes     %u (smallest: size <= %g, ratio %g), in traversal order:\n", il.classes,
                       il.size_ref, il.ratio);
                for (uint32_t k = 0; k < il.classes && k < 8u; ++k)
                    printf("  class %u        %u triangles, depth %u, reach %g %g %g, midpoint box %g %g %g\n", k,
                           il.count[k], il.depth[k], (double)il.reach[k][0], (double)il.reach[k][1],
                           (double)il.reach[k][2], (double)il.extent[k][0], (double)il.extent[k][1],
                           (double)il.extent[k][2]);
                if (ai.type == SGRT_ACCEL_ILSG_Q)
                    printf("node records     %llu of 16 bytes; children's box area over tight: ILSG loose %.3f, "
                           "8-bit %.3f (stored), 16-bit %.3f\n",
                           (unsigned long long)il.records, il.area_pure, il.area_q8, il.area_q16);
            }
            sgrt_accel_destroy(accel);
        } else {
            status = 1;
        }
    }
    sgrt_scene_destroy(scene);
    return status;
}
