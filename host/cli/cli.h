/* cli.h — options shared by the sgrt subcommands. */
#ifndef SGRT_CLI_H
#define SGRT_CLI_H

#include <stddef.h>
#include <stdint.h>

#include "sgrt/sgrt.h"

/** Everything a subcommand may take; each subcommand reads what it needs. */
typedef struct sgrt_cli_options {
    const char *scene_path;   /**< SCENE.json or MESH (positional) */
    const char *builtin;      /**< --builtin NAME */
    const char *accel_name;   /**< --accel */
    sgrt_accel_params params; /**< --res --depth --leaf --cost-t --cost-i --big --threads */
    uint32_t subdivide;       /**< --subdivide N */
    const char *device;       /**< --device */
    int verbose;              /**< --verbose */
    int no_cache;             /**< --no-cache */
    int generic;              /**< --generic: no specialisation of kernels and uploads */
    const char *output;       /**< -o OUT.exr */
    const char *png;          /**< --png OUT.png */
    int half;                 /**< --half */
    uint32_t width, height;   /**< --width --height */
    float eye[3], look[3], up[3]; /**< --eye --look --up X,Y,Z (camera override) */
    float fov;                /**< --fov DEG (0: keep the scene's) */
    int eye_set, look_set, up_set; /**< the camera option was given */
    const char *mode;         /**< --mode raycast|pathtrace */
    uint32_t spp, bounces, seed;
    const char *reference;    /**< --reference REF.exr (error against it after each pass) */
    const char *error_log;    /**< --error-log LOG.csv (one row per pass) */
    uint32_t pass_spp;        /**< --pass-spp N (samples per pixel per pass) */
    float checkpoint;         /**< --checkpoint SECONDS (MPI runs: merged image written that often; 0: off) */
    int bounces_given;        /**< --bounces was given (0 is a valid count: direct lighting) */
    const char *rays, *hits;  /**< --rays --hits */
    int occluded;             /**< --occluded */
    int devices;              /**< info --devices */
    int accels;               /**< info --accels */
    uint32_t warmup, runs;    /**< bench --warmup --runs */
    uint32_t builds;          /**< bench --builds: construction time = median of this many builds */
    uint32_t check;           /**< bench --check: rays compared with the oracle before timing */
    const char *json;         /**< bench --json OUT.json */
    int stats;                /**< bench --stats: counters from a statistics build (untimed) */
    const char *kernel;       /**< bench --kernel single|packet|both */
    int warmup_set, runs_set, builds_set, check_set; /**< the option was given */
} sgrt_cli_options;

/** Which options a subcommand accepts (bits). */
enum {
    SGRT_CLI_SCENE = 1 << 0,
    SGRT_CLI_ACCEL = 1 << 1,
    SGRT_CLI_DEVICE = 1 << 2,
    SGRT_CLI_RENDER = 1 << 3,
    SGRT_CLI_TRACE = 1 << 4,
    SGRT_CLI_INFO = 1 << 5,
    SGRT_CLI_BENCH = 1 << 6
};

/** Parse argv[first..argc) into *o for a subcommand accepting `accepted`;
 *  prints the problem and returns 2 on a usage error, 0 on success, and 1
 *  when --help was printed (then the caller exits 0). */
int sgrt_cli_parse(int argc, char **argv, int first, unsigned accepted, const char *usage, sgrt_cli_options *o);

/** Load the scene named by --builtin or the positional path, apply
 *  --subdivide, --width, --height, --eye, --look, --up, --fov; prints the error and returns NULL on failure. */
sgrt_scene *sgrt_cli_load_scene(const sgrt_cli_options *o);

/** Open the device of --device; prints the error and returns NULL on failure. */
sgrt_context *sgrt_cli_context(const sgrt_cli_options *o);

/** Build --accel over the scene (default sgrt_accel_type_default(): bvh); prints and returns NULL on failure. */
sgrt_accel *sgrt_cli_build_accel(const sgrt_cli_options *o, const sgrt_scene *scene);

/** Print "sgrt: <message>" for the last error. */
void sgrt_cli_error(const char *what);

/** The help text of sgrt render. */
extern const char *sgrt_cli_render_usage;

/** The PNG path: png_opt (--png) when given, else out with its extension
 *  replaced by .png; into png (cap bytes). */
void sgrt_cli_png_name(const char *out, const char *png_opt, char *png, size_t cap);

/** Write the EXR (half when half) and the PNG, each to OUT.stage-PID and
 *  both renamed into place only when both are complete, then log_stage
 *  (when not NULL) renamed to log; prints the problem and returns 0 on
 *  failure (no new file left), 1 on success. */
int sgrt_cli_write_images(const sgrt_image *image, const char *out, const char *png, int half, const char *log_stage,
                          const char *log);

int sgrt_cmd_render(int argc, char **argv);
int sgrt_cmd_trace(int argc, char **argv);
int sgrt_cmd_info(int argc, char **argv);
int sgrt_cmd_bench(int argc, char **argv);

#if SGRT_HAVE_MPI
/** Started by mpirun or srun (the launcher's rank variables are set). */
int sgrt_mpi_launched(void);
/** sgrt render with every rank of MPI_COMM_WORLD (mpi_render.c): returns the exit status. */
int sgrt_mpi_render(int argc, char **argv);
#endif

#endif
