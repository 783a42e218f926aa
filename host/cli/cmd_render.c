/* cmd_render.c — sgrt render. */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

/* The EXR and the PNG are each written atomically to a staging name beside
 * the target, and both renamed into place only when both are complete (the
 * error log, written by the render to its own staging name, last): a
 * failure leaves none of the new files (and the previous ones as they were). */
int sgrt_cli_write_images(const sgrt_image *image, const char *out, const char *png, int half, const char *log_stage,
                          const char *log)
{
    size_t ne = strlen(out) + 40, np = strlen(png) + 40;
    char *se = malloc(ne), *sp = malloc(np);
    int ok = 0;
    if (!se || !sp) {
        fprintf(stderr, "sgrt: writing the image: out of memory for the file names\n");
        goto done;
    }
    snprintf(se, ne, "%s.stage-%ld", out, (long)getpid());
    snprintf(sp, np, "%s.stage-%ld", png, (long)getpid());
    if (sgrt_image_write_exr(image, se, half) != SGRT_OK) {
        sgrt_cli_error("writing the image");
        goto done;
    }
    if (sgrt_image_write_png(image, sp) != SGRT_OK) {
        sgrt_cli_error("writing the image");
        unlink(se);
        goto done;
    }
    if (rename(se, out) != 0) {
        perror("sgrt: writing the image: renaming the EXR into place");
        unlink(se);
        unlink(sp);
        goto done;
    }
    if (rename(sp, png) != 0) {
        perror("sgrt: writing the image: renaming the PNG into place");
        unlink(sp);
        goto done;
    }
    if (log_stage && rename(log_stage, log) != 0) {
        perror("sgrt: writing the error log: renaming it into place");
        goto done;
    }
    ok = 1;
done:
    free(se);
    free(sp);
    return ok;
}

const char *sgrt_cli_render_usage =
    "usage: sgrt render (SCENE.json | MESH | --builtin NAME) [options]\n"
    "\n"
    "  -o OUT.exr         output image (default out.exr); a PNG preview is written beside it\n"
    "  --png OUT.png      PNG preview path (default: OUT with .png)\n"
    "  --half             write half-float EXR channels (default float)\n"
    "  --accel NAME       bvh (default), brute (the oracle), sg, sg-sah, lsg, lsg-sah, kd, sg-sah-b,\n"
    "                     ilsg, ilsg-q\n"
    "  --res N --depth N --leaf N --cost-t X --cost-i X --big X --split X --threads N\n"
    "                     structure parameters (sgrt info shows the values used)\n"
    "  --mode MODE        raycast (default) or pathtrace\n"
    "  --spp N --bounces N --seed N   path tracing parameters\n"
    "  --pass-spp N       path tracing: samples per pixel per pass (default 1); Ctrl-C stops\n"
    "                     after the current pass and writes what has accumulated\n"
    "  --reference REF.exr  path tracing: RMSE and relative MSE against REF after each pass\n"
    "  --error-log LOG.csv  one row per pass: pass,spp,elapsed_s,kernel_s,rmse,rel_mse\n"
    "                     (under mpirun one row per round, with ranks,wall_s added)\n"
    "  --checkpoint S     under mpirun: write the merged image every S seconds as well\n"
    "  --width N --height N           override the scene's image size\n"
    "  --eye X,Y,Z --look X,Y,Z --up X,Y,Z --fov DEG\n"
    "                     override the camera of the scene file or bare mesh\n"
    "  --subdivide N      split every triangle into N*N at load time\n"
    "  --device D         OpenCL device index or name substring (sgrt info --devices)\n"
    "  --no-cache         do not use the kernel binary cache\n"
    "  --generic         build every shading feature and upload its buffers (no specialisation)\n"
    "  --verbose          print device, build options and buffers\n"
    "\n"
    "Under mpirun or srun (sgrt built with MPI) every rank renders a share: path\n"
    "tracing by passes, raycast by tiles; rank 0 writes the images (README \"MPI\").\n";

void sgrt_cli_png_name(const char *out, const char *png_opt, char *png, size_t cap)
{
    if (png_opt) {
        snprintf(png, cap, "%s", png_opt);
        return;
    }
    snprintf(png, cap, "%s", out);
    char *dot = strrchr(png, '.');
    char *slash = strrchr(png, '/');
    if (dot && (!slash || dot > slash))
        *dot = '\0';
    strncat(png, ".png", cap - strlen(png) - 1);
}

/* Ctrl-C: the path tracer polls this flag between passes (sgrt_render_options.cancel). */
_Static_assert(_Generic((sig_atomic_t)0, int: 1, default: 0), "sig_atomic_t must be int for the cancel flag");
static volatile sig_atomic_t render_interrupted;

static void on_sigint(int sig)
{
    (void)sig;
    render_interrupted = 1;
}

int sgrt_cmd_render(int argc, char **argv)
{
    sgrt_cli_options o;
    int rc = sgrt_cli_parse(argc, argv, 2, SGRT_CLI_SCENE | SGRT_CLI_ACCEL | SGRT_CLI_DEVICE | SGRT_CLI_RENDER,
                            sgrt_cli_render_usage, &o);
    if (rc)
        return rc == 1 ? 0 : 2;
    sgrt_render_options ro = {.mode = SGRT_MODE_RAYCAST, .spp = o.spp ? o.spp : 4, .bounces = o.bounces_given ? o.bounces : 4, .seed = o.seed, .progress = 1};
    if (o.mode && !strcmp(o.mode, "pathtrace"))
        ro.mode = SGRT_MODE_PATHTRACE;
    else if (o.mode && strcmp(o.mode, "raycast")) {
        fprintf(stderr, "sgrt: --mode '%s': expected raycast or pathtrace\n", o.mode);
        return 2;
    }
    ro.pass_spp = o.pass_spp;
    char log_stage[4200] = "";
    if (o.error_log) {
        snprintf(log_stage, sizeof log_stage, "%s.stage-%ld", o.error_log, (long)getpid());
        ro.error_log = log_stage;
    }
    ro.cancel = &render_interrupted;
    uint32_t samples_done = 0;
    ro.samples_done = &samples_done;
    if ((o.reference || o.error_log) && ro.mode != SGRT_MODE_PATHTRACE) {
        fprintf(stderr, "sgrt: --reference and --error-log need --mode pathtrace\n");
        return 2;
    }
    if (o.error_log && !o.reference) {
        fprintf(stderr, "sgrt: --error-log needs --reference REF.exr\n");
        return 2;
    }
    if (o.checkpoint > 0.0f) {
        fprintf(stderr, "sgrt: --checkpoint: only under mpirun or srun (sgrt built with MPI); a plain run writes "
                        "at the end, and what has accumulated on Ctrl-C\n");
        return 2;
    }
    const char *out = o.output ? o.output : "out.exr";
    char png[4096];
    sgrt_cli_png_name(out, o.png, png, sizeof png);
    sgrt_scene *scene = sgrt_cli_load_scene(&o);
    sgrt_context *ctx = NULL;
    sgrt_accel *accel = NULL;
    sgrt_image *image = NULL;
    sgrt_image *reference = NULL;
    int status = 1;
    /* The first Ctrl-C stops after the current pass; the handler resets, so a second one kills. */
    struct sigaction sa, old_sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    int handler_set = ro.mode == SGRT_MODE_PATHTRACE && sigaction(SIGINT, &sa, &old_sa) == 0;
    if (!scene)
        goto done;
    if (o.reference) {
        if (sgrt_image_read_exr(o.reference, &reference) != SGRT_OK) {
            sgrt_cli_error("reading the reference image");
            goto done;
        }
        ro.reference = reference;
    }
    if (!(accel = sgrt_cli_build_accel(&o, scene)) || !(ctx = sgrt_cli_context(&o)))
        goto done;
    if (o.verbose) {
        sgrt_accel_info ai;
        sgrt_accel_get_info(accel, &ai);
        fprintf(stderr, "sgrt: accel %s built in %.3f s\n", sgrt_accel_type_name(ai.type), ai.build_seconds);
    }
    if (sgrt_render(ctx, scene, accel, &ro, &image) != SGRT_OK) {
        sgrt_cli_error("render");
        goto done;
    }
    if (render_interrupted)
        fprintf(stderr, "sgrt: interrupted: writing the %u of %u samples per pixel accumulated so far\n",
                samples_done, ro.spp);
    if (!sgrt_cli_write_images(image, out, png, o.half, log_stage[0] ? log_stage : NULL, o.error_log))
        goto done;
    fprintf(stderr, "sgrt: wrote %s and %s (%ux%u)\n", out, png, image->width, image->height);
    /* An interrupted render wrote a valid image of what accumulated, but it
     * is not the render that was asked for: exit 130 as a shell would. */
    status = render_interrupted ? 130 : 0;
done:
    if (status != 0 && status != 130 && log_stage[0])
        unlink(log_stage);
    if (handler_set)
        sigaction(SIGINT, &old_sa, NULL);
    sgrt_image_destroy(reference);
    sgrt_image_destroy(image);
    sgrt_accel_destroy(accel);
    sgrt_context_destroy(ctx);
    sgrt_scene_destroy(scene);
    return status;
}
