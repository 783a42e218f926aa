/* layout_probe.h — kernel sgrt_layout_probe: the device's view of the
 * shared layouts (sizes and a few offsets), compared with the host's in
 * tests/kernel/test_layout.c. The order of entries is SGRT_LAYOUT_PROBE_LIST. */
#ifndef SGRT_K_LAYOUT_PROBE_H
#define SGRT_K_LAYOUT_PROBE_H

#define SGRT_OFFSETOF(type, member) ((uint)(size_t) & (((type *)0)->member))

__kernel void sgrt_layout_probe(__global uint *out)
{
    if (get_global_id(0) != 0)
        return;
    uint i = 0;
#define SGRT_PROBE_SIZE_(type) out[i++] = (uint)sizeof(type);
#define SGRT_PROBE_OFFSET_(type, member) out[i++] = SGRT_OFFSETOF(type, member);
    SGRT_LAYOUT_PROBE_LIST(SGRT_PROBE_SIZE_, SGRT_PROBE_OFFSET_)
#undef SGRT_PROBE_SIZE_
#undef SGRT_PROBE_OFFSET_
    out[SGRT_LAYOUT_PROBE_WORDS - 1] = i;
}

#endif
