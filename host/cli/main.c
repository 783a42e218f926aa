/* main.c — the sgrt command: subcommand dispatch and the top-level help. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *usage =
    "usage: sgrt <command> [options]\n"
    "\n"
    "commands:\n"
    "  render   render a scene to OpenEXR (and a PNG preview)\n"
    "  trace    trace a ray file, write a hit file (docs/design.md §5 formats)\n"
    "  info     scene and structure figures; --devices lists OpenCL devices\n"
    "  bench    kernel micro-benchmarks: build time, memory, Mrays/s, counters\n"
    "\n"
    "`sgrt <command> --help` describes each command's options.\n";

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage, stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        fputs(usage, stdout);
        return 0;
    }
    if (!strcmp(cmd, "--version")) {
        printf("sgrt %d.%d.%d\n", SGRT_VERSION_MAJOR, SGRT_VERSION_MINOR, SGRT_VERSION_PATCH);
        return 0;
    }
    if (!strcmp(cmd, "render")) {
#if SGRT_HAVE_MPI
        if (sgrt_mpi_launched())
            return sgrt_mpi_render(argc, argv);
#else
        const char *ranks = getenv("OMPI_COMM_WORLD_SIZE") ? getenv("OMPI_COMM_WORLD_SIZE") : getenv("PMI_SIZE");
        if (ranks && strcmp(ranks, "1"))
            fprintf(stderr, "sgrt: warning: started by an MPI launcher (%s processes) but built without MPI "
                            "(SGRT_MPI): every process renders the whole image\n",
                    ranks);
#endif
        return sgrt_cmd_render(argc, argv);
    }
    if (!strcmp(cmd, "trace"))
        return sgrt_cmd_trace(argc, argv);
    if (!strcmp(cmd, "info"))
        return sgrt_cmd_info(argc, argv);
    if (!strcmp(cmd, "bench"))
        return sgrt_cmd_bench(argc, argv);
    fprintf(stderr, "sgrt: unknown command '%s'\n\n%s", cmd, usage);
    return 2;
}
