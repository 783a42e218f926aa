/* layout_check.c — static checks of the shared layouts on the host: the
 * sizes the kernels assume (16-byte vectors, record sizes of the .rays and
 * .hits files) and 16-byte alignment of every struct with a vector member. */
#include <stddef.h>

#include "sgrt/layout.h"

_Static_assert(sizeof(sgrt_float4) == 16 && _Alignof(sgrt_float4) == 16, "float4 mirror");
_Static_assert(sizeof(sgrt_uint4) == 16 && _Alignof(sgrt_uint4) == 16, "uint4 mirror");
_Static_assert(sizeof(sgrt_ray) == 32, "ray record of the .rays file");
_Static_assert(offsetof(sgrt_ray, dx) == 16 && offsetof(sgrt_ray, tmax) == 28, "ray fields");
_Static_assert(sizeof(sgrt_hit) == 16 && offsetof(sgrt_hit, prim) == 4, "hit record of the .hits file");
_Static_assert(sizeof(sgrt_triangle) == 48 && offsetof(sgrt_triangle, v2) == 32, "triangle");
_Static_assert(sizeof(sgrt_material) == 64 && offsetof(sgrt_material, flags) == 48, "material");
_Static_assert(sizeof(sgrt_point_light) == 32, "point light");
_Static_assert(sizeof(sgrt_camera) == 80 && offsetof(sgrt_camera, size) == 64, "camera");
_Static_assert(sizeof(sgrt_frame) == 64 && offsetof(sgrt_frame, ambient) == 32, "frame");
_Static_assert(sizeof(sgrt_counters) == 32, "counters");
_Static_assert(sizeof(sgrt_ilsg_class) == 64 && offsetof(sgrt_ilsg_class, range) == 48, "ilsg class record");

/** Keeps the translation unit non-empty for strict compilers. */
int sgrt_layout_check_anchor(void) { return 0; }
