/* fuzz_common.h — shared by the harnesses of tests/fuzz.
 *
 * The scene loaders take paths (they read plain or gzip files through
 * sgrt_read_file), so each execution writes the input to one file in a
 * private directory (under /dev/shm when it exists: no disk traffic) and
 * loads it from there. The directory also holds small valid side files
 * (m.mtl, m.obj, m.ply) so that mtllib and a scene file's "mesh" can name
 * something real; no search path outside it is consulted (the fuzz library
 * is built without the compiled-in scene directories, SGRT_SCENE_PATH is
 * cleared). */
#ifndef SGRT_FUZZ_COMMON_H
#define SGRT_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>

/** Fuzzer entry point (libFuzzer's name; replay_main.c calls it too). */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/** Write the input to <private dir>/<name> and return the full path
 *  (static buffer). Aborts on an I/O failure of the harness itself. */
const char *sgrt_fuzz_write(const char *name, const uint8_t *data, size_t size);

#endif
