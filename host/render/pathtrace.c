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

/** A path tracing session (the public sgrt_pathtracer): the scene on the
 *  device, the kernel with every argument but the frame, and the device
 *  accumulation buffer. sgrt_pathtracer_destroy frees what it holds. */
struct sgrt_pathtracer {
    sgrt_context *ctx;
    const sgrt_scene *scene;
    const sgrt_accel *accel;
    uint32_t seed, bounces;
    sgrt_device_scene *ds;
    cl_kernel kernel;
    cl_mem acc_mem, em_ids, em_cdf;
    pt_emitters em;
    sgrt_frame frame;
    cl_uint frame_arg; /**< the frame's kernel argument index (set per launch) */
    size_t acc_bytes;
};

/** One path-traced render in progress (sgrt_render): its session, the host
 *  copy of the sums and the running totals of the pass loop. pt_release
 *  frees what it holds. */
typedef struct pt_render {
    sgrt_pathtracer *pt;
    const sgrt_scene *scene;
    const sgrt_render_options *opt;
    float *host_acc;
    sgrt_image *image;
    sgrt_atomic_file logf;
    FILE *log;          /**< logf.f when an error log is written, else NULL */
    uint32_t done_spp, pass;
    double wall, kernel_total;
    int have_acc; /**< host_acc holds the current device sums */
} pt_render;

/** The options' own consistency, before anything is allocated. */
static sgrt_status pt_check_options(const sgrt_scene *scene, const sgrt_render_options *opt)
{
    if (opt->spp == 0)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "path tracing needs at least 1 sample per pixel");
    if (opt->error_log && !opt->reference)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "an error log needs a reference image");
    if (opt->reference && (opt->reference->width != scene->width || opt->reference->height != scene->height))
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "reference image is %ux%u, the render is %ux%u",
                         opt->reference->width, opt->reference->height, scene->width, scene->height);
    return SGRT_OK;
}

/** The emitter list (SGRT_FEATURE_EMITTERS): built, uploaded, and set as the
 *  four kernel arguments from *arg on. */
static sgrt_status pt_emitter_args(sgrt_pathtracer *r, cl_uint *arg)
{
    sgrt_status st;
    const sgrt_scene *scene = r->scene;
    pt_emitters *em = &r->em;
    if ((st = build_emitters(scene, em)) != SGRT_OK ||
        (st = sgrt_device_scene_ids_to_device(r->ds, em->ids, em->count)) != SGRT_OK)
        return st;
    /* OpenCL has no empty buffers: a list without entries gets one dummy. */
    static const uint32_t dummy_id = 0;
    static const float dummy_cdf = 1.0f;
    if ((st = sgrt_create_buffer(r->ctx, "emitters", CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                 (em->count ? em->count : 1) * sizeof(uint32_t),
                                 em->count ? (void *)em->ids : (void *)&dummy_id, &r->em_ids)) != SGRT_OK ||
        (st = sgrt_create_buffer(r->ctx, "emitter_cdf", CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                 (em->count ? em->count : 1) * sizeof(float),
                                 em->count ? (void *)em->cdf : (void *)&dummy_cdf, &r->em_cdf)) != SGRT_OK) {
        sgrt_error_prefix("path tracing render (%ux%u)", scene->width, scene->height);
        return st;
    }
    if (r->ctx->verbose)
        fprintf(stderr, "sgrt: %u emitters, power %g (area * luminance)\n", em->count, em->power);
    cl_uint count = em->count;
    cl_float inv_power = em->count ? (cl_float)(1.0 / em->power) : 0.0f;
    SGRT_CL_TRY(clSetKernelArg(r->kernel, (*arg)++, sizeof(cl_mem), &r->em_ids), st, done);
    SGRT_CL_TRY(clSetKernelArg(r->kernel, (*arg)++, sizeof(cl_mem), &r->em_cdf), st, done);
    SGRT_CL_TRY(clSetKernelArg(r->kernel, (*arg)++, sizeof count, &count), st, done);
    SGRT_CL_TRY(clSetKernelArg(r->kernel, (*arg)++, sizeof inv_power, &inv_power), st, done);
done:
    return st;
}

/** Device scene, accumulation buffer, kernel and every argument but the
 *  frame (set per pass at r->frame_arg). */
static sgrt_status pt_setup(sgrt_pathtracer *r)
{
    sgrt_status st = SGRT_OK;
    cl_int err = CL_SUCCESS;
    const sgrt_scene *scene = r->scene;
    uint32_t features = sgrt_scene_shading_features(scene);
    if ((st = sgrt_device_scene_create(r->ctx, scene, r->accel, features, &r->ds)) != SGRT_OK)
        return st;
    if ((st = sgrt_create_buffer(r->ctx, "accumulation", CL_MEM_READ_WRITE, r->acc_bytes, NULL,
                                 &r->acc_mem)) != SGRT_OK) {
        sgrt_error_prefix("path tracing render (%ux%u)", scene->width, scene->height);
        return st;
    }
    r->kernel = sgrt_fault_hit(SGRT_FAULT_CL_KERNEL) ? (err = CL_OUT_OF_RESOURCES, NULL)
                                                     : clCreateKernel(r->ds->program, "sgrt_pathtrace", &err);
    SGRT_CL_TRY_ERR(err, "clCreateKernel(sgrt_pathtrace)", st, done);
    sgrt_camera cam = sgrt_scene_kernel_camera(scene);
    sgrt_frame *frame = &r->frame;
    memset(frame, 0, sizeof *frame);
    frame->width = scene->width;
    frame->height = scene->height;
    frame->num_lights = scene->num_lights;
    frame->num_triangles = scene->num_triangles;
    frame->seed = r->seed;
    frame->max_bounces = r->bounces;
    if (scene->num_triangles)
        frame->kd0 = scene->materials[scene->tri_material[0]].kd;
    cl_uint arg = 0;
    SGRT_CL_TRY(clSetKernelArg(r->kernel, arg++, sizeof cam, &cam), st, done);
    r->frame_arg = arg++;
    if ((st = sgrt_device_scene_geometry_args(r->ds, r->kernel, &arg)) != SGRT_OK ||
        (st = sgrt_device_scene_shading_args(r->ds, r->kernel, &arg)) != SGRT_OK)
        return st;
    if ((r->ds->features & SGRT_FEATURE_EMITTERS) && (st = pt_emitter_args(r, &arg)) != SGRT_OK)
        return st;
    SGRT_CL_TRY(clSetKernelArg(r->kernel, arg++, sizeof(cl_mem), &r->acc_mem), st, done);
    st = sgrt_pathtracer_clear(r);
done:
    return st;
}

/** One launch of frame->spp samples from frame->sample_offset; *seconds
 *  (may be NULL) gets the kernel's time. */
static sgrt_status pt_launch(sgrt_pathtracer *r, double *seconds)
{
    sgrt_status st = SGRT_OK;
    size_t global[2] = {r->scene->width, r->scene->height}, local[2] = {SGRT_PT_LOCAL_X, SGRT_PT_LOCAL_Y};
    SGRT_CL_TRY(clSetKernelArg(r->kernel, r->frame_arg, sizeof r->frame, &r->frame), st, done);
    st = sgrt_run_kernel(r->ctx, r->kernel, 2, NULL, global, local, seconds);
done:
    return st;
}

void sgrt_pathtracer_destroy(sgrt_pathtracer *r)
{
    if (!r)
        return;
    if (r->kernel)
        clReleaseKernel(r->kernel);
    if (r->acc_mem)
        clReleaseMemObject(r->acc_mem);
    if (r->em_ids)
        clReleaseMemObject(r->em_ids);
    if (r->em_cdf)
        clReleaseMemObject(r->em_cdf);
    free(r->em.ids);
    free(r->em.cdf);
    sgrt_device_scene_destroy(r->ds);
    free(r);
}

sgrt_status sgrt_pathtracer_create(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                   const sgrt_render_options *options, sgrt_pathtracer **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_pathtracer_create: NULL out");
    *out = NULL;
    if (!ctx || !scene || !accel)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_pathtracer_create: NULL context, scene or accel");
    if (accel->type >= SGRT_ACCEL_COUNT)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED,
                         "accel '%s' traces rays on the host only: use it with sgrt trace or sgrt bench",
                         sgrt_accel_type_name(accel->type));
    size_t pixels = (size_t)scene->width * scene->height;
    /* The accumulation buffer is refused before anything is allocated. */
    sgrt_buffer_request req = {"accumulation", (uint64_t)pixels * 4 * sizeof(float)};
    sgrt_status st = sgrt_check_buffers(ctx, &req, 1);
    if (st != SGRT_OK) {
        sgrt_error_prefix("path tracing render (%ux%u)", scene->width, scene->height);
        return st;
    }
    sgrt_pathtracer *r = sgrt_calloc(1, sizeof *r, "path tracing session");
    if (!r)
        return SGRT_ERR_OUT_OF_MEMORY;
    r->ctx = ctx;
    r->scene = scene;
    r->accel = accel;
    r->seed = options ? options->seed : 0;
    r->bounces = options ? options->bounces : 4;
    r->acc_bytes = pixels * 4 * sizeof(float);
    if ((st = pt_setup(r)) != SGRT_OK) {
        sgrt_pathtracer_destroy(r);
        return st;
    }
    *out = r;
    return SGRT_OK;
}

sgrt_status sgrt_pathtracer_add(sgrt_pathtracer *r, uint32_t first_sample, uint32_t count, double *kernel_seconds)
{
    if (kernel_seconds)
        *kernel_seconds = 0.0;
    if (!r)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_pathtracer_add: NULL session");
    if (count > UINT32_MAX - first_sample)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_pathtracer_add: samples %u + %u pass the 32-bit sample index",
                         first_sample, count);
    r->frame.sample_offset = first_sample;
    r->frame.spp = count;
    sgrt_status st = pt_launch(r, kernel_seconds);
    if (st != SGRT_OK)
        sgrt_error_prefix("path tracing kernel launch (%s, %ux%u, samples %u to %u)",
                          sgrt_accel_type_name(r->accel->type), r->scene->width, r->scene->height, first_sample,
                          first_sample + count - (count > 0));
    return st;
}

sgrt_status sgrt_pathtracer_read(sgrt_pathtracer *r, float *sums)
{
    sgrt_status st = SGRT_OK;
    if (!r || !sums)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_pathtracer_read: NULL session or output");
    SGRT_CL_TRY_STEP(clEnqueueReadBuffer(r->ctx->queue, r->acc_mem, CL_TRUE, 0, r->acc_bytes, sums, 0, NULL, NULL),
                     st, done, "reading the %ux%u accumulation buffer back", r->scene->width, r->scene->height);
done:
    return st;
}

sgrt_status sgrt_pathtracer_clear(sgrt_pathtracer *r)
{
    sgrt_status st = SGRT_OK;
    if (!r)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_pathtracer_clear: NULL session");
    const cl_float zero = 0.0f;
    SGRT_CL_TRY(clEnqueueFillBuffer(r->ctx->queue, r->acc_mem, &zero, sizeof zero, 0, r->acc_bytes, 0, NULL, NULL),
                st, done);
    SGRT_CL_TRY(clFinish(r->ctx->queue), st, done);
done:
    if (st != SGRT_OK)
        sgrt_error_prefix("clearing the %ux%u accumulation buffer", r->scene->width, r->scene->height);
    return st;
}

void sgrt_accumulation_resolve(const float *sums, uint32_t samples, sgrt_image *image, uint64_t *dropped)
{
    resolve(sums, samples, image, dropped);
}

/** After a pass with a reference: the image so far, its error row (kept
 *  and logged), or the final line on stderr. */
static sgrt_status pt_error_row(pt_render *r)
{
    sgrt_status st;
    const sgrt_render_options *opt = r->opt;
    if ((st = sgrt_pathtracer_read(r->pt, r->host_acc)) != SGRT_OK) {
        sgrt_error_prefix("after pass %u", r->pass);
        return st;
    }
    r->have_acc = 1;
    resolve(r->host_acc, r->done_spp, r->image, NULL);
    double rmse = sgrt_image_rmse(r->image, opt->reference);
    double rel = sgrt_image_rel_mse(r->image, opt->reference);
    if (opt->error_rows && opt->error_rows_done && *opt->error_rows_done < opt->error_rows_cap)
        opt->error_rows[(*opt->error_rows_done)++] =
            (sgrt_error_row){r->pass, r->done_spp, r->wall, r->kernel_total, rmse, rel};
    if (r->log) {
        fprintf(r->log, "%u,%u,%.6f,%.6f,%.9g,%.9g\n", r->pass, r->done_spp, r->wall, r->kernel_total, rmse, rel);
        fflush(r->log);
    } else if (r->done_spp >= opt->spp && opt->progress) {
        fprintf(stderr, "sgrt: %u spp: RMSE %.6g, relative MSE %.6g against the reference\n", r->done_spp, rmse,
                rel);
    }
    return SGRT_OK;
}

/** The passes until opt->spp samples are done or the cancel flag is set. */
static sgrt_status pt_passes(pt_render *r)
{
    sgrt_status st = SGRT_OK;
    const sgrt_render_options *opt = r->opt;
    /* An empty launch first (0 samples: every work-item adds 0): PoCL
     * compiles the work-group function at the first launch of a local size
     * (0.1 to 0.3 s, docs/design.md §4), which would otherwise land in the first
     * pass's time and bend the error curve's start. */
    if (!(opt->cancel && *opt->cancel)) {
        if ((st = sgrt_pathtracer_add(r->pt, 0, 0, NULL)) != SGRT_OK) {
            sgrt_error_prefix("path tracing warm-up launch");
            return st;
        }
    }
    uint32_t pass_spp = opt->pass_spp ? opt->pass_spp : 1;
    sgrt_progress *progress = opt->progress ? sgrt_progress_start("pathtrace", opt->spp) : NULL;
    while (r->done_spp < opt->spp) {
        if (opt->cancel && *opt->cancel)
            break;
        uint32_t n = opt->spp - r->done_spp < pass_spp ? opt->spp - r->done_spp : pass_spp;
        double seconds = 0.0, t0 = sgrt_clock_seconds();
        if ((st = sgrt_pathtracer_add(r->pt, r->done_spp, n, &seconds)) != SGRT_OK) {
            sgrt_error_prefix("pass %u", r->pass + 1);
            break;
        }
        r->wall += sgrt_clock_seconds() - t0;
        r->kernel_total += seconds;
        r->done_spp += n;
        ++r->pass;
        r->have_acc = 0;
        if (opt->reference && (st = pt_error_row(r)) != SGRT_OK)
            break;
        if (progress)
            sgrt_progress_update(progress, r->done_spp);
    }
    if (progress)
        sgrt_progress_finish(progress);
    return st;
}

/** The final image from the device sums, and the figures of opt. */
static sgrt_status pt_finish(pt_render *r)
{
    sgrt_status st = SGRT_OK;
    const sgrt_render_options *opt = r->opt;
    if (!r->have_acc && (st = sgrt_pathtracer_read(r->pt, r->host_acc)) != SGRT_OK) {
        sgrt_error_prefix("%u spp", r->done_spp);
        return st;
    }
    uint64_t dropped = 0;
    resolve(r->host_acc, r->done_spp, r->image, &dropped);
    if (dropped)
        fprintf(stderr, "sgrt: warning: %llu path samples were NaN or Inf and were dropped\n",
                (unsigned long long)dropped);
    if (opt->kernel_seconds)
        *opt->kernel_seconds = r->kernel_total;
    if (opt->samples_done)
        *opt->samples_done = r->done_spp;
    if (opt->nonfinite_samples)
        *opt->nonfinite_samples = dropped;
    /* The log takes its name only when the render succeeded. */
    return sgrt_atomic_close(&r->logf, 1, "the error log");
}

static void pt_release(pt_render *r)
{
    sgrt_atomic_close(&r->logf, 0, "the error log");
    sgrt_pathtracer_destroy(r->pt);
    free(r->host_acc);
    sgrt_image_destroy(r->image);
}

sgrt_status sgrt_render_pathtrace(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                  const sgrt_render_options *opt, sgrt_image **out)
{
    sgrt_status st = SGRT_OK;
    *out = NULL;
    if (opt->error_rows_done)
        *opt->error_rows_done = 0;
    if ((st = pt_check_options(scene, opt)) != SGRT_OK)
        return st;
    pt_render r = {.scene = scene, .opt = opt};
    size_t pixels = (size_t)scene->width * scene->height;
    /* The accumulation buffer is refused before anything is allocated. */
    sgrt_buffer_request req = {"accumulation", (uint64_t)pixels * 4 * sizeof(float)};
    if ((st = sgrt_check_buffers(ctx, &req, 1)) != SGRT_OK) {
        sgrt_error_prefix("path tracing render (%ux%u)", scene->width, scene->height);
        return st;
    }
    if ((st = sgrt_image_create(scene->width, scene->height, &r.image)) != SGRT_OK)
        return st;
    if (!(r.host_acc = sgrt_calloc(pixels * 4, sizeof(float), "accumulation buffer"))) {
        st = SGRT_ERR_OUT_OF_MEMORY;
    } else if (opt->error_log && (st = sgrt_atomic_open(&r.logf, opt->error_log, "the error log")) != SGRT_OK) {
        /* nothing more to do */
    } else {
        if (opt->error_log) {
            r.log = r.logf.f;
            fprintf(r.log, "pass,spp,elapsed_s,kernel_s,rmse,rel_mse\n");
        }
        if ((st = sgrt_pathtracer_create(ctx, scene, accel, opt, &r.pt)) == SGRT_OK &&
            (st = pt_passes(&r)) == SGRT_OK && (st = pt_finish(&r)) == SGRT_OK) {
            *out = r.image;
            r.image = NULL;
        }
    }
    pt_release(&r);
    return st;
}
