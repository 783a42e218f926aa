/* rayfile.h — the .rays and .hits files of docs/design.md §5 (little-endian):
 * the in-memory parser beside the public readers and writers.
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
/* sgrt_rays_read, sgrt_rays_write, sgrt_hits_read and sgrt_hits_write are
 * public: include/sgrt/sgrt.h ("ray and hit files"). */

#endif
