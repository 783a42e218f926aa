/* rayfile.h — the .rays and .hits files of docs/design.md §5 (little-endian).
 *   .rays: "SGRAYS1\0", uint32 count, uint32 flags (0), count x 8 float32
 *          (ox, oy, oz, tmin, dx, dy, dz, tmax)
 *   .hits: "SGHITS1\0", uint32 count, uint32 flags (0), count x
 *          (float32 t, uint32 prim, float32 u, float32 v); a miss is
 *          prim 0xFFFFFFFF with t = +inf. */
#ifndef SGRT_HOST_RAYFILE_H
#define SGRT_HOST_RAYFILE_H

#include <stddef.h>
#include <stdint.h>

#include "sgrt/sgrt.h"

/** Parse a .rays image in memory; `name` is used in messages (byte offsets). */
sgrt_status sgrt_rays_parse(const unsigned char *data, size_t bytes, const char *name, sgrt_ray **rays,
                            uint32_t *count);
/** Read a .rays file. Caller frees *rays. */
sgrt_status sgrt_rays_read(const char *path, sgrt_ray **rays, uint32_t *count);
/** Write a .rays file (temporary name, then rename). */
sgrt_status sgrt_rays_write(const char *path, const sgrt_ray *rays, uint32_t count);
/** Read a .hits file. Caller frees *hits. */
sgrt_status sgrt_hits_read(const char *path, sgrt_hit **hits, uint32_t *count);
/** Write a .hits file (temporary name, then rename). */
sgrt_status sgrt_hits_write(const char *path, const sgrt_hit *hits, uint32_t count);

#endif
