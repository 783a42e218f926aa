/* trace.h — kernel sgrt_trace: one ray per work-item, rays in, hits out.
 * Closest hit, or any hit when SGRT_FEATURE_ANY_HIT is set (sgrt trace
 * --occluded, shadow-ray benchmarks). With statistics, each ray's counters
 * go to counters[gid]. */
#ifndef SGRT_K_TRACE_H
#define SGRT_K_TRACE_H

#if SGRT_HAS_STATS
#define SGRT_STATS_KERNEL_PARAM , __global sgrt_counters *counters
#else
#define SGRT_STATS_KERNEL_PARAM
#endif

__kernel void sgrt_trace(__global const sgrt_ray *rays, __global sgrt_hit *hits, uint count,
                         __global const sgrt_triangle *tris,
                         uint num_triangles SGRT_SCENE_BOX_PARAMS SGRT_ACCEL_KERNEL_PARAMS SGRT_STATS_KERNEL_PARAM)
{
    uint gid = get_global_id(0);
    if (gid >= count)
        return;
    sgrt_ray in = rays[gid];
    sgrt_hit hit;
    sgrt_hit_miss(&hit);
#if SGRT_HAS_STATS
    sgrt_counters c = {0, 0, 0, 0, 0, 0, 0, 0};
    sgrt_counters *ctr = &c;
#endif
    sgrt_kray ray;
    if (sgrt_kray_init(&ray, (float3)(in.ox, in.oy, in.oz), in.tmin, (float3)(in.dx, in.dy, in.dz), in.tmax,
                       SGRT_SCENE_BOX)) {
#if SGRT_HAS_ANY_HIT
        sgrt_accel_any(&ray, tris, num_triangles SGRT_ACCEL_KERNEL_ARGS, &hit SGRT_CTR_ARG);
#else
        sgrt_accel_closest(&ray, tris, num_triangles SGRT_ACCEL_KERNEL_ARGS, &hit SGRT_CTR_ARG);
#endif
    }
    hits[gid] = hit;
#if SGRT_HAS_STATS
    counters[gid] = c;
#endif
}

#ifdef SGRT_ACCEL_HAS_PACKET
/* kernel sgrt_trace_packet: work-item g traces rays 16g .. 16g+15 as one
 * packet (the host orders coherent rays so that a packet is a 4x4 pixel
 * tile); the same hits as sgrt_trace. With statistics, counters are per
 * packet and go to counters[g]. */
__kernel void sgrt_trace_packet(__global const sgrt_ray *rays, __global sgrt_hit *hits, uint count,
                                __global const sgrt_triangle *tris,
                                uint num_triangles SGRT_SCENE_BOX_PARAMS SGRT_ACCEL_KERNEL_PARAMS SGRT_STATS_KERNEL_PARAM)
{
    uint g = get_global_id(0);
    uint first = g * SGRT_PACKET_SIZE;
    if (first >= count)
        return;
#if SGRT_HAS_STATS
    sgrt_counters c = {0, 0, 0, 0, 0, 0, 0, 0};
    sgrt_counters *ctr = &c;
#endif
    sgrt_kpacket p;
    sgrt_kpacket_load(&p, rays, first, count, SGRT_SCENE_BOX);
    sgrt_kpacket_hit h;
#if SGRT_HAS_ANY_HIT
    sgrt_accel_any_packet(&p, tris, num_triangles SGRT_ACCEL_KERNEL_ARGS, &h SGRT_CTR_ARG);
#else
    sgrt_accel_closest_packet(&p, tris, num_triangles SGRT_ACCEL_KERNEL_ARGS, &h SGRT_CTR_ARG);
#endif
    for (int l = 0; l < SGRT_PACKET_SIZE && first + l < count; ++l) {
        sgrt_hit out;
        sgrt_hit_miss(&out); /* a lane's record is the miss record unless it hit */
        uint prim = ((uint *)&h.prim)[l];
        if (prim != SGRT_NO_HIT) {
            out.t = ((float *)&h.t)[l];
            out.prim = prim;
            out.u = ((float *)&h.u)[l];
            out.v = ((float *)&h.v)[l];
        }
        hits[first + l] = out;
    }
#if SGRT_HAS_STATS
    counters[g] = c;
#endif
}
#endif

#endif
