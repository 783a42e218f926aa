/* mpi_render.c — sgrt render on every rank of MPI_COMM_WORLD (README "MPI",
 * docs/mpi.md). Built only with MPI (CMake SGRT_MPI); a client of the
 * public API like the rest of the command: the library knows nothing of MPI.
 *
 * Every rank parses the same command line, loads the scene, builds the
 * structure and opens its device (--device when given; else, on a node with
 * several GPUs, the GPU of its node-local rank). Then:
 *
 * - Path tracing: the passes of a one-process render (pass k: samples
 *   k * P .. k * P + P - 1, P = --pass-spp) go round-robin to the ranks;
 *   in round j, rank r runs pass j * N + r into a cleared accumulation
 *   buffer and sends its sums to rank 0, which adds the round's passes in
 *   pass order to its own float sums. That is the summation order of one
 *   process (each work-item sums a pass's samples in order and adds the
 *   pass's sum to its float4), so the image is bit-identical to sgrt_render
 *   with the same spp, pass_spp, seed and device.
 * - Raycast: 32x32 tiles in Morton order, tile i to rank i mod N, the
 *   pixels gathered on rank 0.
 *
 * Faults: every step ends in job_agree, an MPI_Allreduce of the lowest
 * failing rank; when one failed, its cause is broadcast, rank 0 prints it,
 * and every rank exits 1 with no output written. A rank that dies is
 * mpirun's to handle: it terminates the job (the others are killed; rank 0
 * has written nothing, and a SIGTERM removes its staging files). */
#define _POSIX_C_SOURCE 200809L
#include <limits.h>
#include <mpi.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../cli/cli.h"

/** Raycast tile edge in pixels (a multiple of the kernel's 8x8 work-group). */
#define JOB_TILE 32
/** The tag of a pass's sums: one message per rank and round, and MPI keeps
 *  the order of messages between two ranks, so one tag serves every round
 *  (a pass index could pass MPI_TAG_UB, which may be as small as 32767). */
#define JOB_TAG_SUMS 1

/** Where this process stands in the job. */
typedef struct mpi_job {
    int rank, size;             /**< in MPI_COMM_WORLD */
    int local_rank, local_size; /**< on this node (MPI_COMM_TYPE_SHARED) */
    char host[MPI_MAX_PROCESSOR_NAME];
    char why[1024]; /**< this rank's failure: step and cause */
} mpi_job;

int sgrt_mpi_launched(void)
{
    static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"};
    for (size_t i = 0; i < sizeof vars / sizeof vars[0]; ++i)
        if (getenv(vars[i]))
            return 1;
    return 0;
}

/* ---- signals: SIGINT and SIGUSR1 stop after the round in flight (every
 * rank agrees in the round's status word); SIGTERM (mpirun's way of ending
 * a job, Ctrl-C on mpirun included) removes rank 0's staging files. */
static volatile sig_atomic_t job_cancel;
static char job_stage[3][4200]; /**< staging files of rank 0 to remove on SIGTERM */

static void on_cancel(int sig)
{
    (void)sig;
    job_cancel = 1;
}

static void on_term(int sig)
{
    for (int i = 0; i < 3; ++i)
        if (job_stage[i][0])
            unlink(job_stage[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

static void job_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sigemptyset(&sa.sa_mask);
    sa.sa_handler = on_cancel;
    sa.sa_flags = SA_RESETHAND; /* a second Ctrl-C kills */
    sigaction(SIGINT, &sa, NULL);
    sa.sa_flags = 0;
    sigaction(SIGUSR1, &sa, NULL);
    sa.sa_handler = on_term;
    sigaction(SIGTERM, &sa, NULL);
}

/** Record this rank's failure: "step: cause". */
static void job_fail(mpi_job *j, const char *step, const char *cause)
{
    snprintf(j->why, sizeof j->why, "%s%s%s", step, cause && cause[0] ? ": " : "", cause ? cause : "");
}

/** Every rank's verdict on a step (a collective: every rank calls it at the
 *  same point). With cancel (not NULL), also whether any rank saw a stop
 *  signal (out: 1 on every rank). Returns 1 when every rank succeeded; else
 *  rank 0 prints the lowest failing rank, its host and its cause. */
static int job_agree(mpi_job *j, int ok, int *cancel)
{
    int w[2] = {ok ? j->size : j->rank, cancel && *cancel ? -1 : 0}, r[2];
    MPI_Allreduce(w, r, 2, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (cancel)
        *cancel = r[1] < 0;
    if (r[0] == j->size)
        return 1;
    int failed = 0, count = 0;
    failed = !ok;
    MPI_Reduce(&failed, &count, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
    char msg[sizeof j->why + sizeof j->host];
    memset(msg, 0, sizeof msg);
    if (j->rank == r[0]) {
        memcpy(msg, j->host, sizeof j->host);
        memcpy(msg + sizeof j->host, j->why, sizeof j->why);
    }
    MPI_Bcast(msg, (int)sizeof msg, MPI_CHAR, r[0], MPI_COMM_WORLD);
    msg[sizeof j->host - 1] = '\0';
    msg[sizeof msg - 1] = '\0';
    if (j->rank == 0) {
        char others[64] = "";
        if (count > 1)
            snprintf(others, sizeof others, " (and %d other rank%s)", count - 1, count > 2 ? "s" : "");
        fprintf(stderr, "sgrt: rank %d of %d (%s) failed%s: %s; every rank stops without writing the image\n",
                r[0], j->size, msg, others, msg + sizeof j->host);
    }
    return 0;
}

/** 64-bit FNV-1a, chained. */
static uint64_t fnv(const void *data, size_t bytes, uint64_t h)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < bytes; ++i)
        h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

static uint64_t fnv_str(const char *s, uint64_t h) { return s ? fnv(s, strlen(s) + 1, h) : fnv("", 1, h ^ 1u); }

/** Everything in the options that changes the image (not the paths, which
 *  may differ between nodes, nor --device). */
static uint64_t options_digest(const sgrt_cli_options *o)
{
    uint64_t h = 14695981039346656037ull;
    uint32_t u[] = {o->spp, o->pass_spp, o->bounces, (uint32_t)o->bounces_given, o->seed, o->width, o->height,
                    o->subdivide, (uint32_t)o->eye_set, (uint32_t)o->look_set, (uint32_t)o->up_set,
                    (uint32_t)o->generic, (uint32_t)o->half};
    h = fnv(u, sizeof u, h);
    float f[] = {o->eye[0], o->eye[1], o->eye[2], o->look[0], o->look[1], o->look[2],
                 o->up[0], o->up[1], o->up[2], o->fov};
    h = fnv(f, sizeof f, h);
    const sgrt_accel_params *p = &o->params;
    uint32_t pu[] = {p->resolution, p->max_depth, p->leaf_size, p->threads};
    float pf[] = {p->cost_traversal, p->cost_intersect, p->big_threshold, p->split_budget};
    h = fnv(pu, sizeof pu, h);
    h = fnv(pf, sizeof pf, h);
    h = fnv_str(o->mode, h);
    h = fnv_str(o->accel_name, h);
    h = fnv_str(o->builtin, h);
    return h;
}

/** The loaded scene: its figures, camera and every vertex and triangle. */
static int scene_digest(const sgrt_scene *s, uint64_t *out)
{
    sgrt_scene_info in;
    sgrt_scene_get_info(s, &in);
    uint32_t u[] = {in.num_triangles, in.num_vertices, in.num_materials, in.num_lights, in.num_emissive,
                    in.width, in.height};
    float f[] = {in.eye[0], in.eye[1], in.eye[2], in.look_at[0], in.look_at[1], in.look_at[2],
                 in.up[0], in.up[1], in.up[2], in.fov_deg};
    uint64_t h = fnv(u, sizeof u, 14695981039346656037ull);
    h = fnv(f, sizeof f, h);
    float *v = malloc(((size_t)in.num_vertices * 3 + 1) * sizeof *v);
    uint32_t *t = malloc(((size_t)in.num_triangles * 3 + 1) * sizeof *t);
    if (!v || !t) {
        free(v);
        free(t);
        return 0;
    }
    sgrt_scene_get_mesh(s, v, t);
    h = fnv(v, (size_t)in.num_vertices * 3 * sizeof *v, h);
    h = fnv(t, (size_t)in.num_triangles * 3 * sizeof *t, h);
    free(v);
    free(t);
    *out = h;
    return 1;
}

/** Is rank 0's digest this rank's too? (collective) */
static int same_as_rank0(uint64_t mine)
{
    uint64_t first = mine;
    MPI_Bcast(&first, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    return first == mine;
}

/** The device option of this rank: --device when given; else the GPU of
 *  the node-local rank when the node has several GPUs; else NULL (the
 *  library's default: the first GPU, else the first CPU). */
static const char *job_device(const mpi_job *j, const char *given, char *buf, size_t cap)
{
    if (given)
        return given;
    uint32_t n = 0, gpus = 0, pick = 0;
    if (sgrt_device_count(&n) != SGRT_OK)
        return NULL;
    for (uint32_t pass = 0; pass < 2; ++pass)
        for (uint32_t i = 0, g = 0; i < n; ++i) {
            char d[512];
            if (sgrt_device_describe(i, d, sizeof d) != SGRT_OK || !strstr(d, "[GPU]"))
                continue;
            if (pass == 0)
                ++gpus;
            else if (g++ == (uint32_t)j->local_rank % gpus)
                pick = i;
        }
    if (gpus < 2)
        return NULL;
    snprintf(buf, cap, "%u", pick);
    return buf;
}

/** What every rank has set up before rendering. */
typedef struct job_render {
    sgrt_cli_options o;
    sgrt_render_options ro;
    sgrt_scene *scene;
    sgrt_accel *accel;
    sgrt_context *ctx;
    sgrt_image *reference; /**< rank 0, --reference */
    const char *out;
    char png[4096];
    FILE *log; /**< rank 0, --error-log: written to job_stage[2] */
} job_render;

/** Rank 0's figures of a path traced render across the ranks. */
typedef struct pt_figures {
    uint32_t passes, rounds, spp;
    double compute_s; /**< rank 0's own passes (clear, launch, read-back) */
    double wait_s;    /**< rank 0: the round's status word (waiting for its slowest rank) */
    double merge_s;   /**< rank 0: after the status word, the receives and adds */
    double add_s;     /**< rank 0: the float additions alone */
    double elapsed_s; /**< rounds, compute and merge (no error rows, no checkpoints) */
    double kernel_s;  /**< device time summed over the ranks */
    double bytes_per_merge; /**< bytes received by rank 0 in a full round */
} pt_figures;

/** Rank 0: the sums to an image, written under the output names (a checkpoint or the end). */
static int write_sums(job_render *jr, const float *acc, uint32_t spp, sgrt_image *image, const char *log_stage)
{
    uint64_t dropped = 0;
    sgrt_accumulation_resolve(acc, spp, image, &dropped);
    if (dropped && log_stage)
        fprintf(stderr, "sgrt: warning: %llu path samples were NaN or Inf and were dropped\n",
                (unsigned long long)dropped);
    if (log_stage && jr->log) {
        fclose(jr->log);
        jr->log = NULL;
    }
    return sgrt_cli_write_images(image, jr->out, jr->png, jr->o.half, log_stage, jr->o.error_log);
}

static void add_sums(float *acc, const float *s, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        acc[i] += s[i];
}

/** A path traced render across the ranks in progress: its buffers (rank 0
 *  alone has acc, recv and image), the running figures and clocks. */
typedef struct pt_job {
    mpi_job *j;
    job_render *jr;
    size_t floats;             /**< width * height * 4 */
    uint32_t pass_spp, passes; /**< passes of the one-process render */
    sgrt_pathtracer *pt;
    float *sums;    /**< this rank's pass */
    float *acc;     /**< rank 0: the merged sums */
    float *recv[2]; /**< rank 0: receive buffers */
    sgrt_image *image;
    pt_figures fig;
    double t_start, last_checkpoint, last_progress;
    int tty, ok, cancel;
} pt_job;

/** Samples in pass k. */
static uint32_t pass_count(const pt_job *p, uint32_t k)
{
    uint32_t first = k * p->pass_spp, spp = p->jr->ro.spp;
    return spp - first < p->pass_spp ? spp - first : p->pass_spp;
}

/** Buffers and the session (with its empty first launch); 0 with the cause in j->why. */
static int pt_setup(pt_job *p)
{
    mpi_job *j = p->j;
    sgrt_scene_info si;
    sgrt_scene_get_info(p->jr->scene, &si);
    p->floats = (size_t)si.width * si.height * 4;
    if (p->floats > (size_t)INT_MAX) {
        snprintf(j->why, sizeof j->why, "the %ux%u image has %zu floats, more than one MPI message holds (%d)",
                 si.width, si.height, p->floats, INT_MAX);
        return 0;
    }
    size_t bytes = p->floats * sizeof(float);
    if (!(p->sums = malloc(bytes)) ||
        (j->rank == 0 && (!(p->acc = calloc(p->floats, sizeof(float))) || !(p->recv[0] = malloc(bytes)) ||
                          !(p->recv[1] = malloc(bytes)) ||
                          sgrt_image_create(si.width, si.height, &p->image) != SGRT_OK))) {
        snprintf(j->why, sizeof j->why, "out of memory for the %ux%u accumulation buffers (%zu bytes each)",
                 si.width, si.height, bytes);
        return 0;
    }
    if (sgrt_pathtracer_create(p->jr->ctx, p->jr->scene, p->jr->accel, &p->jr->ro, &p->pt) != SGRT_OK ||
        sgrt_pathtracer_add(p->pt, 0, 0, NULL) != SGRT_OK) {
        job_fail(j, "setting up path tracing", sgrt_last_error());
        return 0;
    }
    return 1;
}

/** This rank's pass k into p->sums (a cleared buffer); *kernel its device time. */
static void pt_pass(pt_job *p, uint32_t k, double *kernel)
{
    uint32_t first = k * p->pass_spp, count = pass_count(p, k);
    if (sgrt_pathtracer_clear(p->pt) != SGRT_OK || sgrt_pathtracer_add(p->pt, first, count, kernel) != SGRT_OK ||
        sgrt_pathtracer_read(p->pt, p->sums) != SGRT_OK) {
        char step[96];
        snprintf(step, sizeof step, "pass %u (samples %u to %u)", k + 1, first, first + count - 1);
        job_fail(p->j, step, sgrt_last_error());
        p->ok = 0;
    }
}

/** The merge of a round of in_round passes: rank 0 adds them in pass
 *  order, its own first, the next rank's sums arriving while it adds. */
static void pt_merge(pt_job *p, uint32_t in_round)
{
    mpi_job *j = p->j;
    if (j->rank != 0) {
        if ((uint32_t)j->rank < in_round)
            MPI_Send(p->sums, (int)p->floats, MPI_FLOAT, 0, JOB_TAG_SUMS, MPI_COMM_WORLD);
        return;
    }
    MPI_Request req = MPI_REQUEST_NULL;
    if (in_round > 1)
        MPI_Irecv(p->recv[0], (int)p->floats, MPI_FLOAT, 1, JOB_TAG_SUMS, MPI_COMM_WORLD, &req);
    double ta = MPI_Wtime();
    add_sums(p->acc, p->sums, p->floats);
    p->fig.add_s += MPI_Wtime() - ta;
    for (uint32_t r = 1; r < in_round; ++r) {
        MPI_Wait(&req, MPI_STATUS_IGNORE);
        if (r + 1 < in_round)
            MPI_Irecv(p->recv[r & 1], (int)p->floats, MPI_FLOAT, (int)r + 1, JOB_TAG_SUMS, MPI_COMM_WORLD, &req);
        ta = MPI_Wtime();
        add_sums(p->acc, p->recv[(r - 1) & 1], p->floats);
        p->fig.add_s += MPI_Wtime() - ta;
    }
    if (in_round == (uint32_t)j->size)
        p->fig.bytes_per_merge = (double)(in_round - 1) * (double)p->floats * sizeof(float);
}

/** Rank 0 after a round: the error row, a checkpoint when due, the progress line. */
static void pt_after_round(pt_job *p)
{
    job_render *jr = p->jr;
    pt_figures *fig = &p->fig;
    uint32_t spp = jr->ro.spp;
    if (jr->reference) {
        sgrt_accumulation_resolve(p->acc, fig->spp, p->image, NULL);
        double rmse = sgrt_image_rmse(p->image, jr->reference), rel = sgrt_image_rel_mse(p->image, jr->reference);
        if (jr->log) {
            fprintf(jr->log, "%u,%u,%.6f,%.6f,%.9g,%.9g,%d,%.6f\n", fig->passes, fig->spp, fig->elapsed_s,
                    fig->kernel_s, rmse, rel, p->j->size, MPI_Wtime() - p->t_start);
            fflush(jr->log);
        } else if (fig->passes == p->passes || p->cancel) {
            fprintf(stderr, "sgrt: %u spp: RMSE %.6g, relative MSE %.6g against the reference\n", fig->spp, rmse,
                    rel);
        }
    }
    double now = MPI_Wtime();
    if (jr->o.checkpoint > 0.0f && now - p->last_checkpoint >= jr->o.checkpoint && fig->passes < p->passes &&
        !p->cancel) {
        if (!write_sums(jr, p->acc, fig->spp, p->image, NULL))
            p->ok = 0, job_fail(p->j, "writing a checkpoint", "(the message above)");
        else
            fprintf(stderr, "sgrt: checkpoint: %u of %u spp in %s\n", fig->spp, spp, jr->out);
        p->last_checkpoint = MPI_Wtime();
    }
    if (now - p->last_progress >= (p->tty ? 1.0 : 10.0) && fig->passes < p->passes) {
        double eta = (now - p->t_start) * (double)(spp - fig->spp) / (double)fig->spp;
        fprintf(stderr, "%ssgrt: pathtrace on %d ranks: %u/%u spp, %.1f s, ETA %.1f s%s", p->tty ? "\r" : "",
                p->j->size, fig->spp, spp, now - p->t_start, eta, p->tty ? "   " : "\n");
        p->last_progress = now;
    }
}

/** The rounds until every pass is merged, a rank fails or a stop signal;
 *  returns 0 when a rank failed (every rank knows). */
static int pt_rounds(pt_job *p)
{
    mpi_job *j = p->j;
    p->t_start = p->last_checkpoint = p->last_progress = MPI_Wtime();
    p->tty = isatty(2);
    for (uint32_t base = 0; base < p->passes && !p->cancel; base += (uint32_t)j->size) {
        uint32_t in_round = p->passes - base < (uint32_t)j->size ? p->passes - base : (uint32_t)j->size;
        double t0 = MPI_Wtime(), kernel = 0.0, ksum = 0.0;
        if ((uint32_t)j->rank < in_round && p->ok)
            pt_pass(p, base + (uint32_t)j->rank, &kernel);
        double t1 = MPI_Wtime();
        p->cancel = job_cancel;
        if (!job_agree(j, p->ok, &p->cancel))
            return 0;
        double t1m = MPI_Wtime();
        MPI_Reduce(&kernel, &ksum, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
        pt_merge(p, in_round);
        double t2 = MPI_Wtime();
        pt_figures *fig = &p->fig;
        for (uint32_t k = base; k < base + in_round; ++k)
            fig->spp += pass_count(p, k);
        fig->passes += in_round;
        ++fig->rounds;
        if (j->rank != 0)
            continue;
        fig->compute_s += t1 - t0;
        fig->wait_s += t1m - t1;
        fig->merge_s += t2 - t1m;
        fig->elapsed_s += t2 - t0;
        fig->kernel_s += ksum;
        pt_after_round(p);
    }
    if (j->rank == 0 && p->tty && p->last_progress > p->t_start)
        fputc('\n', stderr);
    /* A failed checkpoint on rank 0 after the last round. */
    return job_agree(j, p->ok, NULL);
}

/** Rank 0: the summary line and the final image (with the error log renamed into place). */
static void pt_write(pt_job *p)
{
    const pt_figures *fig = &p->fig;
    mpi_job *j = p->j;
    fprintf(stderr,
            "sgrt: %d rank%s: %u passes of %u spp in %u rounds; rank 0: passes %.3f s, waiting for the "
            "rounds' last ranks %.3f s, merges %.3f s (additions %.3f s), %.0f bytes received per full round\n",
            j->size, j->size == 1 ? "" : "s", fig->passes, p->pass_spp, fig->rounds, fig->compute_s, fig->wait_s,
            fig->merge_s, fig->add_s, fig->bytes_per_merge);
    if (p->cancel)
        fprintf(stderr, "sgrt: interrupted: writing the %u of %u samples per pixel accumulated so far\n", fig->spp,
                p->jr->ro.spp);
    if (!write_sums(p->jr, p->acc, fig->spp, p->image, job_stage[2][0] ? job_stage[2] : NULL))
        p->ok = 0, job_fail(j, "writing the image", "(the message above)");
    else
        fprintf(stderr, "sgrt: wrote %s and %s (%ux%u)\n", p->jr->out, p->jr->png, p->image->width,
                p->image->height);
}

/** The passes across the ranks; rank 0 merges, logs, checkpoints and
 *  writes. Returns the exit status. */
static int job_pathtrace(mpi_job *j, job_render *jr)
{
    pt_job p = {.j = j, .jr = jr, .ok = 1};
    p.pass_spp = jr->ro.pass_spp ? jr->ro.pass_spp : 1;
    p.passes = jr->ro.spp / p.pass_spp + (jr->ro.spp % p.pass_spp != 0);
    int status = 1;
    if (job_agree(j, pt_setup(&p), NULL) && pt_rounds(&p)) {
        if (j->rank == 0)
            pt_write(&p);
        if (job_agree(j, p.ok, NULL))
            status = p.cancel ? 130 : 0;
    }
    sgrt_pathtracer_destroy(p.pt);
    sgrt_image_destroy(p.image);
    free(p.sums);
    free(p.acc);
    free(p.recv[0]);
    free(p.recv[1]);
    return status;
}

/** Interleave the bits of x and y (x in the even bits). */
static uint64_t morton(uint32_t x, uint32_t y)
{
    uint64_t m = 0;
    for (int b = 0; b < 32; ++b)
        m |= (uint64_t)((x >> b) & 1u) << (2 * b) | (uint64_t)((y >> b) & 1u) << (2 * b + 1);
    return m;
}

/** A tile with its Morton code (for the sort). */
typedef struct job_tile {
    uint64_t code;
    sgrt_tile tile;
} job_tile;

static int by_code(const void *a, const void *b)
{
    uint64_t x = ((const job_tile *)a)->code, y = ((const job_tile *)b)->code;
    return x < y ? -1 : x > y;
}

/** The tiles of the image in Morton order; *count of them. NULL when out of memory. */
static job_tile *morton_tiles(uint32_t width, uint32_t height, uint32_t *count)
{
    uint32_t tw = (width + JOB_TILE - 1) / JOB_TILE, th = (height + JOB_TILE - 1) / JOB_TILE;
    job_tile *t = malloc(((size_t)tw * th + 1) * sizeof *t);
    if (!t)
        return NULL;
    size_t n = 0;
    for (uint32_t ty = 0; ty < th; ++ty)
        for (uint32_t tx = 0; tx < tw; ++tx) {
            uint32_t x = tx * JOB_TILE, y = ty * JOB_TILE;
            t[n++] = (job_tile){morton(tx, ty),
                                {x, y, width - x < JOB_TILE ? width - x : JOB_TILE,
                                 height - y < JOB_TILE ? height - y : JOB_TILE}};
        }
    qsort(t, n, sizeof *t, by_code);
    *count = (uint32_t)n;
    return t;
}

/** Copy tile t between the image and a packed run of its pixels (to_image: unpack). */
static void tile_copy(sgrt_image *img, const sgrt_tile *t, float *packed, int to_image)
{
    for (uint32_t y = 0; y < t->height; ++y) {
        float *row = img->rgba + ((size_t)(t->y + y) * img->width + t->x) * 4;
        float *p = packed + (size_t)y * t->width * 4;
        if (to_image)
            memcpy(row, p, (size_t)t->width * 4 * sizeof(float));
        else
            memcpy(p, row, (size_t)t->width * 4 * sizeof(float));
    }
}

/** Raycast: tile i of the Morton order on rank i mod N, gathered on rank 0. */
static int job_raycast(mpi_job *j, job_render *jr)
{
    sgrt_scene_info si;
    sgrt_scene_get_info(jr->scene, &si);
    uint32_t n = 0, mine = 0;
    job_tile *all = morton_tiles(si.width, si.height, &n);
    sgrt_tile *tiles = malloc(((size_t)n / (uint32_t)j->size + 1) * sizeof *tiles);
    int *counts = malloc((size_t)j->size * sizeof *counts), *displs = malloc((size_t)j->size * sizeof *displs);
    float *packed = NULL, *gathered = NULL;
    sgrt_image *image = NULL;
    int ok = 1, status = 1;
    size_t floats = (size_t)si.width * si.height * 4;
    if (!all || !tiles || !counts || !displs) {
        job_fail(j, "listing the tiles", "out of memory");
        ok = 0;
    } else if (floats > (size_t)INT_MAX) {
        snprintf(j->why, sizeof j->why, "the %ux%u image has %zu floats, more than one MPI gather holds (%d)",
                 si.width, si.height, floats, INT_MAX);
        ok = 0;
    } else {
        size_t off = 0;
        for (int r = 0; r < j->size; ++r) {
            size_t c = 0;
            for (uint32_t i = (uint32_t)r; i < n; i += (uint32_t)j->size)
                c += (size_t)all[i].tile.width * all[i].tile.height * 4;
            counts[r] = (int)c;
            displs[r] = (int)off;
            off += c;
        }
        for (uint32_t i = (uint32_t)j->rank; i < n; i += (uint32_t)j->size)
            tiles[mine++] = all[i].tile;
        if (sgrt_render_tiles(jr->ctx, jr->scene, jr->accel, &jr->ro, tiles, mine, &image) != SGRT_OK) {
            char step[64];
            snprintf(step, sizeof step, "raycasting its %u tiles", mine);
            job_fail(j, step, sgrt_last_error());
            ok = 0;
        } else if (!(packed = malloc(((size_t)counts[j->rank] + 1) * sizeof *packed)) ||
                   (j->rank == 0 && !(gathered = malloc(floats * sizeof *gathered)))) {
            job_fail(j, "packing the tiles", "out of memory");
            ok = 0;
        } else {
            size_t at = 0;
            for (uint32_t i = 0; i < mine; ++i) {
                tile_copy(image, &tiles[i], packed + at, 0);
                at += (size_t)tiles[i].width * tiles[i].height * 4;
            }
        }
    }
    if (!job_agree(j, ok, NULL))
        goto done;
    MPI_Gatherv(packed, counts[j->rank], MPI_FLOAT, gathered, counts, displs, MPI_FLOAT, 0, MPI_COMM_WORLD);
    if (j->rank == 0) {
        for (int r = 0; r < j->size; ++r) {
            size_t at = (size_t)displs[r];
            for (uint32_t i = (uint32_t)r; i < n; i += (uint32_t)j->size) {
                tile_copy(image, &all[i].tile, gathered + at, 1);
                at += (size_t)all[i].tile.width * all[i].tile.height * 4;
            }
        }
        if (!sgrt_cli_write_images(image, jr->out, jr->png, jr->o.half, NULL, NULL))
            ok = 0, job_fail(j, "writing the image", "(the message above)");
        else
            fprintf(stderr, "sgrt: wrote %s and %s (%ux%u; %u tiles of %d pixels on %d ranks)\n", jr->out, jr->png,
                    si.width, si.height, n, JOB_TILE, j->size);
    }
    if (job_agree(j, ok, NULL))
        status = 0;
done:
    sgrt_image_destroy(image);
    free(all);
    free(tiles);
    free(counts);
    free(displs);
    free(packed);
    free(gathered);
    return status;
}

/** The steps before rendering, each agreed by every rank. Returns 0 when
 *  every rank is ready, else the exit status. */
static int job_setup(mpi_job *j, int argc, char **argv, job_render *jr)
{
    sgrt_cli_options *o = &jr->o;
    int rc = sgrt_cli_parse(argc, argv, 2, SGRT_CLI_SCENE | SGRT_CLI_ACCEL | SGRT_CLI_DEVICE | SGRT_CLI_RENDER,
                            sgrt_cli_render_usage, o);
    int ok = rc != 2;
    if (!ok)
        job_fail(j, "the command line", "an option was refused (its message above)");
    else if (o->mode && strcmp(o->mode, "pathtrace") && strcmp(o->mode, "raycast"))
        ok = 0, job_fail(j, "--mode", "expected raycast or pathtrace");
    else if ((o->reference || o->error_log) && !(o->mode && !strcmp(o->mode, "pathtrace")))
        ok = 0, job_fail(j, "--reference and --error-log", "they need --mode pathtrace");
    else if (o->error_log && !o->reference)
        ok = 0, job_fail(j, "--error-log", "it needs --reference REF.exr");
    if (!job_agree(j, ok, NULL))
        return 2;
    int help = rc == 1, all_help = 0;
    MPI_Allreduce(&help, &all_help, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (all_help)
        return -1;
    if (!(ok = same_as_rank0(options_digest(o))))
        job_fail(j, "the command line", "its render options (spp, seed, mode, size, camera, accel ...) differ from "
                                        "rank 0's");
    if (!job_agree(j, ok, NULL))
        return 2;
    sgrt_render_options *ro = &jr->ro;
    *ro = (sgrt_render_options){.mode = SGRT_MODE_RAYCAST, .spp = o->spp ? o->spp : 4,
                                .bounces = o->bounces_given ? o->bounces : 4, .seed = o->seed, .progress = 0,
                                .pass_spp = o->pass_spp};
    if (o->mode && !strcmp(o->mode, "pathtrace"))
        ro->mode = SGRT_MODE_PATHTRACE;
    jr->out = o->output ? o->output : "out.exr";
    sgrt_cli_png_name(jr->out, o->png, jr->png, sizeof jr->png);
    /* The scene (its loader prints the cause on this rank) and, on rank 0,
     * the reference and the error log. */
    if (!(jr->scene = sgrt_cli_load_scene(o)))
        ok = 0, job_fail(j, "loading the scene", sgrt_last_error());
    else if (j->rank == 0 && o->reference && sgrt_image_read_exr(o->reference, &jr->reference) != SGRT_OK)
        ok = 0, job_fail(j, "reading the reference image", sgrt_last_error());
    if (ok && jr->reference) {
        sgrt_scene_info si;
        sgrt_scene_get_info(jr->scene, &si);
        if (jr->reference->width != si.width || jr->reference->height != si.height) {
            snprintf(j->why, sizeof j->why, "reference image %s is %ux%u, the render is %ux%u", o->reference,
                     jr->reference->width, jr->reference->height, si.width, si.height);
            ok = 0;
        }
        ro->reference = jr->reference;
    }
    if (ok && j->rank == 0 && o->error_log) {
        snprintf(job_stage[2], sizeof job_stage[2], "%s.stage-%ld", o->error_log, (long)getpid());
        if (!(jr->log = fopen(job_stage[2], "w"))) {
            job_stage[2][0] = '\0';
            ok = 0, job_fail(j, "opening the error log", o->error_log);
        } else {
            fprintf(jr->log, "pass,spp,elapsed_s,kernel_s,rmse,rel_mse,ranks,wall_s\n");
        }
    }
    if (!job_agree(j, ok, NULL))
        return 1;
    uint64_t digest = 0;
    if (!scene_digest(jr->scene, &digest))
        ok = 0, job_fail(j, "comparing the scene", "out of memory");
    int same = same_as_rank0(digest);
    if (ok && !same)
        ok = 0, job_fail(j, "loading the scene", "its scene (mesh, camera or size) differs from rank 0's");
    if (!job_agree(j, ok, NULL))
        return 1;
    if (!(jr->accel = sgrt_cli_build_accel(o, jr->scene)))
        ok = 0, job_fail(j, "building the structure", sgrt_last_error());
    if (!job_agree(j, ok, NULL))
        return 1;
    char dev[16];
    const char *given = o->device;
    o->device = job_device(j, given, dev, sizeof dev);
    if (!(jr->ctx = sgrt_cli_context(o)))
        ok = 0, job_fail(j, "opening the OpenCL device", sgrt_last_error());
    else if (o->verbose)
        fprintf(stderr, "sgrt: rank %d of %d (%s, node-local %d of %d): %s\n", j->rank, j->size, j->host,
                j->local_rank, j->local_size, sgrt_context_device_description(jr->ctx));
    o->device = given;
    if (!job_agree(j, ok, NULL))
        return 1;
    return 0;
}

int sgrt_mpi_render(int argc, char **argv)
{
    int provided = 0;
    if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
        fprintf(stderr, "sgrt: MPI_Init_thread failed\n");
        return 1;
    }
    mpi_job j;
    memset(&j, 0, sizeof j);
    MPI_Comm_rank(MPI_COMM_WORLD, &j.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &j.size);
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, j.rank, MPI_INFO_NULL, &node);
    MPI_Comm_rank(node, &j.local_rank);
    MPI_Comm_size(node, &j.local_size);
    MPI_Comm_free(&node);
    int len = 0;
    MPI_Get_processor_name(j.host, &len);
    job_render jr;
    memset(&jr, 0, sizeof jr);
    int status = job_setup(&j, argc, argv, &jr);
    /* After the device is open: the OpenCL runtime may install handlers of its own. */
    job_signals();
    if (status == 0) {
        if (j.rank == 0) {
            snprintf(job_stage[0], sizeof job_stage[0], "%s.stage-%ld", jr.out, (long)getpid());
            snprintf(job_stage[1], sizeof job_stage[1], "%s.stage-%ld", jr.png, (long)getpid());
        }
        status = jr.ro.mode == SGRT_MODE_PATHTRACE ? job_pathtrace(&j, &jr) : job_raycast(&j, &jr);
    } else if (status < 0) {
        status = 0; /* --help */
    }
    if (jr.log)
        fclose(jr.log);
    if (status != 0 && status != 130 && job_stage[2][0])
        unlink(job_stage[2]);
    sgrt_image_destroy(jr.reference);
    sgrt_accel_destroy(jr.accel);
    sgrt_context_destroy(jr.ctx);
    sgrt_scene_destroy(jr.scene);
    MPI_Finalize();
    return status;
}
