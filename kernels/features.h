/* features.h — maps the host's build options to the guards kernels test.
 *
 * The host passes (host/cl/device_scene.c, sgrt_build_options):
 *   -DSGRT_FEATURES=<mask of SGRT_FEATURE_* from sgrt/layout.h>
 *   -DSGRT_ACCEL=<SGRT_ACCEL_* id>
 *   -DSGRT_STACK_SIZE=<entries the built tree needs>   (structures with a stack)
 * plus the structure's own options (accel->defines). This is the only header
 * that interprets SGRT_FEATURES; every other kernel file tests the SGRT_HAS_*
 * guards below, so an absent feature compiles out in one place. */
#ifndef SGRT_K_FEATURES_H
#define SGRT_K_FEATURES_H

#include "sgrt/layout.h"

/* Clang (PoCL's compiler) on x86-64 without AVX-512 notes, once per call,
 * that a float16 or int16 argument of an internal function is passed in
 * memory there ("AVX vector argument ... changes the ABI", -Wpsabi): a
 * fact about the target, not a fault of the source, and both sides of
 * every such call are compiled together. PoCL accepts no -W option but
 * -w, which would hide every warning, so only this one is turned off
 * here; other compilers do not read clang's pragmas. */
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wpsabi"
#endif

#ifndef SGRT_FEATURES
#error "SGRT_FEATURES must be given by the host (-DSGRT_FEATURES=...)"
#endif
#ifndef SGRT_ACCEL
#error "SGRT_ACCEL must be given by the host (-DSGRT_ACCEL=...)"
#endif

#define SGRT_HAS_ANY_HIT ((SGRT_FEATURES & SGRT_FEATURE_ANY_HIT) != 0)
#define SGRT_HAS_MATERIALS ((SGRT_FEATURES & SGRT_FEATURE_MATERIALS) != 0)
#define SGRT_HAS_POINT_LIGHTS ((SGRT_FEATURES & SGRT_FEATURE_POINT_LIGHTS) != 0)
#define SGRT_HAS_EMITTERS ((SGRT_FEATURES & SGRT_FEATURE_EMITTERS) != 0)
#define SGRT_HAS_STATS ((SGRT_FEATURES & SGRT_FEATURE_STATS) != 0)
#define SGRT_HAS_MIRROR ((SGRT_FEATURES & SGRT_FEATURE_MIRROR) != 0)
#define SGRT_HAS_INNER_PRIMS ((SGRT_FEATURES & SGRT_FEATURE_INNER_PRIMS) != 0)
#define SGRT_HAS_TRI_ORDER ((SGRT_FEATURES & SGRT_FEATURE_TRI_ORDER) != 0)

/* Triangle id of leaf reference i: with SGRT_FEATURE_TRI_ORDER the
 * triangles are uploaded in the structure's leaf order and reference i is
 * triangle i (no index buffer, `indices` is not read); else indices[i]. */
#if SGRT_HAS_TRI_ORDER
#define SGRT_LEAF_PRIM(indices, i) (i)
#else
#define SGRT_LEAF_PRIM(indices, i) ((indices)[i])
#endif

/* Functions are defined with the device layer's qualifiers, SGRT_DEVICE,
 * SGRT_DEVICE_FORCEINLINE and SGRT_DEVICE_NOINLINE (sgrt/layout.h, "the
 * device layer": why `extern inline` and not plain or static `inline`).
 * Below: the CPU-only hints, empty on other targets. */

/* SGRT_PREFETCH(p): a hint to fetch the cache line at global address p.
 * OpenCL's own prefetch() is an empty function in PoCL, so on a CPU target
 * (clang for x86-64 or AArch64, where the builtin becomes a prefetch
 * instruction) it is clang's __builtin_prefetch; elsewhere (GPUs, other
 * compilers) it is nothing. */
#if defined(__has_builtin) && (defined(__x86_64__) || defined(__aarch64__))
#if __has_builtin(__builtin_prefetch)
#define SGRT_PREFETCH(p) __builtin_prefetch(p)
#endif
#endif
#ifndef SGRT_PREFETCH
#define SGRT_PREFETCH(p) ((void)0)
#endif

/* SGRT_KEEP_BRANCH(): a statement that keeps the branch it stands in a
 * branch. Clang turns a short if / else that only picks a value (the next
 * node: one child or the other) into a select, a conditional move; then
 * the next node's address, and so the next step's loads, wait for the
 * test that picks it. As a branch the CPU predicts the choice and starts
 * those loads at once (docs/experiments.md, "Child choice by branch"). An empty
 * volatile asm is a side effect the compiler may not speculate, so the
 * block stays a block; it emits no instruction. On clang for x86-64 and
 * AArch64 (PoCL's CPU targets) only; elsewhere (GPUs, where a select
 * avoids divergence) it is nothing. */
#if defined(__clang__) && (defined(__x86_64__) || defined(__aarch64__))
#define SGRT_KEEP_BRANCH() __asm__ volatile("")
#endif
#ifndef SGRT_KEEP_BRANCH
#define SGRT_KEEP_BRANCH() ((void)0)
#endif

/* Counters: compiled out unless statistics are asked for. Traversal code
 * takes `SGRT_CTR_PARAM` as its last parameter and counts with
 * SGRT_COUNT(field, n); both vanish in timed builds. */
#if SGRT_HAS_STATS
#define SGRT_CTR_PARAM , sgrt_counters *ctr
#define SGRT_CTR_ARG , ctr
#define SGRT_COUNT(field, n) (ctr->field += (n))
#else
#define SGRT_CTR_PARAM
#define SGRT_CTR_ARG
#define SGRT_COUNT(field, n) ((void)0)
#endif

#endif
