/* trace_internal.h — tracing on an already uploaded scene (bench, tests). */
#ifndef SGRT_HOST_TRACE_INTERNAL_H
#define SGRT_HOST_TRACE_INTERNAL_H

#include "cl/device_scene.h"

/** Trace `count` rays with the program of ds (closest or any hit per its
 *  features). packet: use sgrt_trace_packet (16 consecutive rays per
 *  work-item; SGRT_ERR_UNSUPPORTED when the structure has no packet kernel).
 *  counters: per-ray (per-packet with packet) counters when ds has
 *  SGRT_FEATURE_STATS, may be NULL; kernel_seconds: device time of the
 *  traversal kernel, may be NULL. */
sgrt_status sgrt_trace_device(sgrt_device_scene *ds, const sgrt_ray *rays, uint32_t count, int packet,
                              sgrt_hit *hits, sgrt_counters *counters, double *kernel_seconds);

#endif
