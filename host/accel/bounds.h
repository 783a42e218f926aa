/* bounds.h — float bounds that contain a value computed in double, for the
 * builders that clip triangles or pad boxes (kd.c perfect splits, sg_clip.c,
 * lsg_split.c loose bounds, the BVH's spatial splits in bvh_sah.c): a box
 * rounded outwards still holds every point it must, so no ray misses it. */
#ifndef SGRT_HOST_BOUNDS_H
#define SGRT_HOST_BOUNDS_H

#include <math.h>

/** The largest float at or below x. */
static inline float sgrt_round_down(double x)
{
    float f = (float)x;
    return (double)f > x ? nextafterf(f, -INFINITY) : f;
}

/** The smallest float at or above x. */
static inline float sgrt_round_up(double x)
{
    float f = (float)x;
    return (double)f < x ? nextafterf(f, INFINITY) : f;
}

#endif
