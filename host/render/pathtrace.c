/* pathtrace.c — path tracing mode (kernels/pathtrace.h; docs/pathtrace.md).
 *
 * Progressive: passes of opt->pass_spp samples per pixel (the last one may
 * be shorter) add into a float accumulation buffer on the device; the image
 * is the buffer divided by the samples done. Between passes: the progress
 * line, the cancel flag (Ctrl-C keeps what has accumulated), and with a
 * reference image one error row (RMSE, relative MSE). The error row's
 * elapsed time is the wall time of the passes alone: the read-back and the
 * error computation are timed apart and left out, so the curve shows what a
 * render without a reference would take to reach that error; an empty
 * launch before the first pass keeps the first launch's one-off work-group
 * compile out too (the kernel's program build is before the clock starts).
 *
 * Emitters (only with SGRT_FEATURE_EMITTERS): the triangles with a positive
 * area * luminance(Ke), with the normalised cumulative distribution of that
 * product (double on the host, stored as float, last entry exactly 1). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/clock.h"
#include "cl/device_scene.h"
#include "render/image_internal.h"
#include "render/render_internal.h"
#include "scene/scene.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"

#define SGRT_PT_LOCAL_X 8
#define SGRT_PT_LOCAL_Y 8

/** The emitter list of kernels/pathtrace.h. */
typedef struct pt_emitters {
    uint32_t count;
    uint32_t *ids; /**< triangle ids */
    float *cdf;    /**< cumulative area * luminance, normalised */
    double power;  /**< sum of area * luminance(Ke) */
} pt_emitters;

static double luminance(const sgrt_float4 *c)
{
    double r = c->x > 0.0f ? c->x : 0.0, g = c->y > 0.0f ? c->y : 0.0, b = c->z > 0.0f ? c->z : 0.0;
    return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

static double triangle_area(const sgrt_scene *s, uint32_t t)
{
    const float *p[3];
    for (int k = 0; k < 3; ++k)
        p[k] = &s->vertices[3 * (size_t)s->indices[3 * (size_t)t + k]];
    double e1[3], e2[3];
    for (int a = 0; a < 3; ++a) {
        e1[a] = (double)p[1][a] - p[0][a];
        e2[a] = (double)p[2][a] - p[0][a];
    }
    double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    return 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
}

static sgrt_status build_emitters(const sgrt_scene *s, pt_emitters *em)
{
    memset(em, 0, sizeof *em);
    uint32_t n = 0;
    for (uint32_t t = 0; t < s->num_triangles; ++t)
        if (luminance(&s->materials[s->tri_material[t]].ke) > 0.0 && triangle_area(s, t) > 0.0)
            ++n;
    if (n == 0)
        return SGRT_OK;
    double *w = sgrt_malloc((size_t)n * sizeof *w, "emitter weights");
    em->ids = sgrt_malloc((size_t)n * sizeof *em->ids, "emitter ids");
    em->cdf = sgrt_malloc((size_t)n * sizeof *em->cdf, "emitter distribution");
    if (!w || !em->ids || !em->cdf) {
        free(w);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    for (uint32_t t = 0; t < s->num_triangles; ++t) {
        double l = luminance(&s->materials[s->tri_material[t]].ke), a = triangle_area(s, t);
        if (l > 0.0 && a > 0.0) {
            em->ids[em->count] = t;
            w[em->count++] = l * a;
        }
    }
    double acc = 0.0;
    for (uint32_t i = 0; i < n; ++i)
        acc += w[i];
    em->power = acc;
    double run = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        run += w[i];
        em->cdf[i] = (float)(run / acc);
    }
    em->cdf[n - 1] = 1.0f;
    free(w);
    if (!(acc > 0.0) || !isfinite(acc))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "emitter power %g is not a positive finite number", acc);
    return SGRT_OK;
}

/** Accumulated sums to an image: rgb / samples, alpha 1. */
static void resolve(const float *acc, uint32_t samples, sgrt_image *image, uint64_t *dropped)
{
    size_t pixels = (size_t)image->width * image->height;
    float inv = samples ? 1.0f / (float)samples : 0.0f;
    uint64_t bad = 0;
    for (size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 3; ++c)
            image->rgba[4 * i + c] = acc[4 * i + c] * inv;
        image->rgba[4 * i + 3] = 1.0f;
        bad += (uint64_t)acc[4 * i + 3];
    }
    if (dropped)
        *dropped = bad;
}

sgrt_status sgrt_render_pathtrace(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                  const sgrt_render_options *opt, sgrt_image **out)
{
    sgrt_status st = SGRT_OK;
    cl_int err = CL_SUCCESS;
    cl_kernel k = NULL;
    cl_mem acc_mem = NULL, em_ids = NULL, em_cdf = NULL;
    sgrt_device_scene *ds = NULL;
    sgrt_image *image = NULL;
    sgrt_progress *progress = NULL;
    float *host_acc = NULL;
    sgrt_atomic_file logf = {0};
    FILE *log = NULL;
    pt_emitters em = {0};
    *out = NULL;
    if (opt->error_rows_done)
        *opt->error_rows_done = 0;
    if (opt->spp == 0)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "path tracing needs at least 1 sample per pixel");
    if (opt->error_log && !opt->reference)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "an error log needs a reference image");
    if (opt->reference && (opt->reference->width != scene->width || opt->reference->height != scene->height))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "reference image is %ux%u, the render is %ux%u",
                         opt->reference->width, opt->reference->height, scene->width, scene->height);
    size_t pixels = (size_t)scene->width * scene->height;
    size_t acc_bytes = pixels * 4 * sizeof(float);
    /* The accumulation buffer is refused before anything is allocated. */
    sgrt_buffer_request req = {"accumulation", (uint64_t)acc_bytes};
    if ((st = sgrt_check_buffers(ctx, &req, 1)) != SGRT_OK) {
        sgrt_error_prefix("path tracing render (%ux%u)", scene->width, scene->height);
        return st;
    }
    if ((st = sgrt_image_create(scene->width, scene->height, &image)) != SGRT_OK)
        return st;
    if (!(host_acc = sgrt_calloc(pixels * 4, sizeof(float), "accumulation buffer"))) {
        st = SGRT_ERR_OUT_OF_MEMORY;
        goto done;
    }
    if (opt->error_log) {
        if ((st = sgrt_atomic_open(&logf, opt->error_log, "the error log")) != SGRT_OK)
            goto done;
        log = logf.f;
        fprintf(log, "pass,spp,elapsed_s,kernel_s,rmse,rel_mse\n");
    }
    uint32_t features = sgrt_scene_shading_features(scene);
    if ((st = sgrt_device_scene_create(ctx, scene, accel, features, &ds)) != SGRT_OK)
        goto done;
    if ((st = sgrt_create_buffer(ctx, "accumulation", CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, acc_bytes, host_acc,
                                 &acc_mem)) != SGRT_OK) {
        sgrt_error_prefix("path tracing render (%ux%u)", scene->width, scene->height);
        goto done;
    }
    k = sgrt_fault_hit(SGRT_FAULT_CL_KERNEL) ? (err = CL_OUT_OF_RESOURCES, NULL) : clCreateKernel(ds->program, "sgrt_pathtrace", &err);
    SGRT_CL_TRY_ERR(err, "clCreateKernel(sgrt_pathtrace)", st, done);
    sgrt_camera cam = sgrt_scene_kernel_camera(scene);
    sgrt_frame frame;
    memset(&frame, 0, sizeof frame);
    frame.width = scene->width;
    frame.height = scene->height;
    frame.num_lights = scene->num_lights;
    frame.num_triangles = scene->num_triangles;
    frame.seed = opt->seed;
    frame.max_bounces = opt->bounces;
    if (scene->num_triangles)
        frame.kd0 = scene->materials[scene->tri_material[0]].kd;
    cl_uint arg = 0;
    SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof cam, &cam), st, done);
    cl_uint frame_arg = arg++;
    if ((st = sgrt_device_scene_geometry_args(ds, k, &arg)) != SGRT_OK ||
        (st = sgrt_device_scene_shading_args(ds, k, &arg)) != SGRT_OK)
        goto done;
    if (ds->features & SGRT_FEATURE_EMITTERS) {
        if ((st = build_emitters(scene, &em)) != SGRT_OK ||
            (st = sgrt_device_scene_ids_to_device(ds, em.ids, em.count)) != SGRT_OK)
            goto done;
        /* OpenCL has no empty buffers: a list without entries gets one dummy. */
        static const uint32_t dummy_id = 0;
        static const float dummy_cdf = 1.0f;
        if ((st = sgrt_create_buffer(ctx, "emitters", CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                     (em.count ? em.count : 1) * sizeof(uint32_t),
                                     em.count ? (void *)em.ids : (void *)&dummy_id, &em_ids)) != SGRT_OK ||
            (st = sgrt_create_buffer(ctx, "emitter_cdf", CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                     (em.count ? em.count : 1) * sizeof(float),
                                     em.count ? (void *)em.cdf : (void *)&dummy_cdf, &em_cdf)) != SGRT_OK) {
            sgrt_error_prefix("path tracing render (%ux%u)", scene->width, scene->height);
            goto done;
        }
        if (ctx->verbose)
            fprintf(stderr, "sgrt: %u emitters, power %g (area * luminance)\n", em.count, em.power);
        cl_uint count = em.count;
        cl_float inv_power = em.count ? (cl_float)(1.0 / em.power) : 0.0f;
        SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof(cl_mem), &em_ids), st, done);
        SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof(cl_mem), &em_cdf), st, done);
        SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof count, &count), st, done);
        SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof inv_power, &inv_power), st, done);
    }
    SGRT_CL_TRY(clSetKernelArg(k, arg++, sizeof(cl_mem), &acc_mem), st, done);

    uint32_t pass_spp = opt->pass_spp ? opt->pass_spp : 1;
    uint32_t done_spp = 0, pass = 0;
    double wall = 0.0, kernel_total = 0.0;
    int have_acc = 0; /* host_acc holds the current device sums */
    /* An empty launch first (0 samples: every work-item adds 0): PoCL
     * compiles the work-group function at the first launch of a local size
     * (0.1 to 0.3 s, docs/design.md §4), which would otherwise land in the first
     * pass's time and bend the error curve's start. */
    if (!(opt->cancel && *opt->cancel)) {
        size_t global[2] = {scene->width, scene->height}, local[2] = {SGRT_PT_LOCAL_X, SGRT_PT_LOCAL_Y};
        frame.spp = 0;
        SGRT_CL_TRY(clSetKernelArg(k, frame_arg, sizeof frame, &frame), st, done);
        if ((st = sgrt_run_kernel(ctx, k, 2, NULL, global, local, NULL)) != SGRT_OK) {
            sgrt_error_prefix("path tracing warm-up launch (%s, %ux%u)", sgrt_accel_type_name(accel->type),
                              scene->width, scene->height);
            goto done;
        }
    }
    if (opt->progress)
        progress = sgrt_progress_start("pathtrace", opt->spp);
    while (done_spp < opt->spp) {
        if (opt->cancel && *opt->cancel)
            break;
        frame.sample_offset = done_spp;
        frame.spp = opt->spp - done_spp < pass_spp ? opt->spp - done_spp : pass_spp;
        SGRT_CL_TRY(clSetKernelArg(k, frame_arg, sizeof frame, &frame), st, done);
        size_t global[2] = {scene->width, scene->height}, local[2] = {SGRT_PT_LOCAL_X, SGRT_PT_LOCAL_Y};
        double seconds = 0.0, t0 = sgrt_clock_seconds();
        if ((st = sgrt_run_kernel(ctx, k, 2, NULL, global, local, &seconds)) != SGRT_OK) {
            sgrt_error_prefix("path tracing kernel launch, pass %u (%s, %ux%u, samples %u to %u)", pass + 1,
                              sgrt_accel_type_name(accel->type), scene->width, scene->height, done_spp,
                              done_spp + frame.spp - 1);
            goto done;
        }
        wall += sgrt_clock_seconds() - t0;
        kernel_total += seconds;
        done_spp += frame.spp;
        ++pass;
        have_acc = 0;
        if (opt->reference) {
            SGRT_CL_TRY_STEP(clEnqueueReadBuffer(ctx->queue, acc_mem, CL_TRUE, 0, acc_bytes, host_acc, 0, NULL, NULL),
                             st, done, "reading the accumulation buffer back after pass %u", pass);
            have_acc = 1;
            resolve(host_acc, done_spp, image, NULL);
            double rmse = sgrt_image_rmse(image, opt->reference);
            double rel = sgrt_image_rel_mse(image, opt->reference);
            if (opt->error_rows && opt->error_rows_done && *opt->error_rows_done < opt->error_rows_cap)
                opt->error_rows[(*opt->error_rows_done)++] =
                    (sgrt_error_row){pass, done_spp, wall, kernel_total, rmse, rel};
            if (log) {
                fprintf(log, "%u,%u,%.6f,%.6f,%.9g,%.9g\n", pass, done_spp, wall, kernel_total, rmse, rel);
                fflush(log);
            } else if (done_spp >= opt->spp && opt->progress) {
                fprintf(stderr, "sgrt: %u spp: RMSE %.6g, relative MSE %.6g against the reference\n", done_spp,
                        rmse, rel);
            }
        }
        if (progress)
            sgrt_progress_update(progress, done_spp);
    }
    if (!have_acc)
        SGRT_CL_TRY_STEP(clEnqueueReadBuffer(ctx->queue, acc_mem, CL_TRUE, 0, acc_bytes, host_acc, 0, NULL, NULL), st,
                         done, "reading the accumulation buffer back (%u spp)", done_spp);
    uint64_t dropped = 0;
    resolve(host_acc, done_spp, image, &dropped);
    if (dropped)
        fprintf(stderr, "sgrt: warning: %llu path samples were NaN or Inf and were dropped\n",
                (unsigned long long)dropped);
    if (opt->kernel_seconds)
        *opt->kernel_seconds = kernel_total;
    if (opt->samples_done)
        *opt->samples_done = done_spp;
    if (opt->nonfinite_samples)
        *opt->nonfinite_samples = dropped;
    /* The log takes its name only when the render succeeded. */
    if ((st = sgrt_atomic_close(&logf, 1, "the error log")) != SGRT_OK)
        goto done;
    *out = image;
    image = NULL;
done:
    if (progress)
        sgrt_progress_finish(progress);
    sgrt_atomic_close(&logf, 0, "the error log");
    if (k)
        clReleaseKernel(k);
    if (acc_mem)
        clReleaseMemObject(acc_mem);
    if (em_ids)
        clReleaseMemObject(em_ids);
    if (em_cdf)
        clReleaseMemObject(em_cdf);
    free(em.ids);
    free(em.cdf);
    free(host_acc);
    sgrt_device_scene_destroy(ds);
    sgrt_image_destroy(image);
    if (st != SGRT_OK && *out) {
        sgrt_image_destroy(*out);
        *out = NULL;
    }
    return st;
}
