/* rng.h — counter-based random numbers for path tracing: Philox4x32-10
 * (Salmon, Moraes, Dror and Shaw, "Parallel Random Numbers: As Easy as
 * 1, 2, 3", SC 2011; the Random123 constants).
 *
 * Counter-based: a draw is a pure function of (counter, key), so every
 * random number of a path is fixed by where it is used, not by the order
 * in which work-items run or how many rays an accel traced before:
 *   counter = (pixel index y * width + x, sample index, path vertex, stream)
 *   key     = (seed, SGRT_RNG_KEY1)
 * Each call gives four 32-bit words. Streams of one path vertex:
 *   stream 0: x, y = cosine direction, z = emitter choice, w = unused
 *   stream 1: x, y = point on the emitter, z, w = pixel jitter (vertex 0)
 * The same header compiles as C11 on the host (tests check the published
 * known-answer vectors there) and as OpenCL C 1.2 in the kernels. */
#ifndef SGRT_K_RNG_H
#define SGRT_K_RNG_H

#include "sgrt/layout.h"

/* Functions: SGRT_DEVICE (sgrt/layout.h, "the device layer"). */
#ifdef __OPENCL_C_VERSION__
#define SGRT_RNG_MULHI(a, b) mul_hi((a), (b))
#else
#define SGRT_RNG_MULHI(a, b) ((sgrt_u32)(((uint64_t)(a) * (uint64_t)(b)) >> 32))
#endif

#define SGRT_PHILOX_M0 0xD2511F53u /**< round multiplier of words 0, 1 */
#define SGRT_PHILOX_M1 0xCD9E8D57u /**< round multiplier of words 2, 3 */
#define SGRT_PHILOX_W0 0x9E3779B9u /**< key schedule increment of key word 0 (golden ratio) */
#define SGRT_PHILOX_W1 0xBB67AE85u /**< key schedule increment of key word 1 (sqrt(3) - 1) */
#define SGRT_PHILOX_ROUNDS 10
#define SGRT_RNG_KEY1 0x53475254u  /**< second key word ("SGRT"); the first is the user's seed */

/** Philox4x32-10 in place: c (4 words) is the counter on entry and the
 *  random output on return; k0, k1 the key. */
SGRT_DEVICE void sgrt_philox4x32_10(sgrt_u32 c[4], sgrt_u32 k0, sgrt_u32 k1)
{
    for (int r = 0; r < SGRT_PHILOX_ROUNDS; ++r) {
        if (r > 0) {
            k0 += SGRT_PHILOX_W0;
            k1 += SGRT_PHILOX_W1;
        }
        sgrt_u32 hi0 = SGRT_RNG_MULHI(SGRT_PHILOX_M0, c[0]), lo0 = SGRT_PHILOX_M0 * c[0];
        sgrt_u32 hi1 = SGRT_RNG_MULHI(SGRT_PHILOX_M1, c[2]), lo1 = SGRT_PHILOX_M1 * c[2];
        sgrt_u32 n0 = hi1 ^ c[1] ^ k0, n2 = hi0 ^ c[3] ^ k1;
        c[0] = n0;
        c[1] = lo1;
        c[2] = n2;
        c[3] = lo0;
    }
}

/** A 32-bit word to a float in [0, 1): its top 24 bits times 2^-24. */
SGRT_DEVICE float sgrt_rng_float(sgrt_u32 x) { return (float)(x >> 8) * (1.0f / 16777216.0f); }

/** Four uniforms in [0, 1) for (pixel, sample, vertex, stream) under seed. */
SGRT_DEVICE void sgrt_rng_uniform4(sgrt_u32 pixel, sgrt_u32 sample, sgrt_u32 vertex, sgrt_u32 stream,
                                   sgrt_u32 seed, float out[4])
{
    sgrt_u32 c[4];
    c[0] = pixel;
    c[1] = sample;
    c[2] = vertex;
    c[3] = stream;
    sgrt_philox4x32_10(c, seed, SGRT_RNG_KEY1);
    for (int i = 0; i < 4; ++i)
        out[i] = sgrt_rng_float(c[i]);
}

#endif
