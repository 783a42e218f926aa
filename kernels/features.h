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

/* Every helper function of the kernels is `extern inline`, never plain
 * `inline`: OpenCL C takes C99's inline rules, under which a plain inline
 * function is only an inline definition, so wherever the compiler keeps a
 * call (clang for nvptx64 and amdgcn did for the traversals, the cosine
 * sampling and the brute-force packet loops) the program refers to a
 * function that nothing defines and cannot link on a GPU; PoCL on the CPU
 * happened to accept it. `extern inline` is C99's external definition, one
 * per program (a program is one translation unit: sgrt.cl includes every
 * header once). Not `static inline`: a static function called once gets
 * the inliner's last-call bonus, which on PoCL put the traversals into the
 * kernels (the deepest SG tree's packet kernel, 1,178 stack entries in
 * tests/kernel/test_sg.c, then ended the process without a message) and,
 * with the traversals kept apart, the triangle test and ray set-up (single
 * rays up to 15.7 % slower); an externally visible function gets no such
 * bonus, so PoCL's inliner makes the choices it made for the plain-inline
 * helpers (same times). `extern` and `static` need OpenCL C 1.2
 * (the runtime builds with -cl-std=CL1.2). tests/kernel/gpu-compile.sh
 * checks that no program declares an undefined sgrt_ function
 * (docs/experiments.md "Kernels for GPU targets").
 *
 * SGRT_FORCE_INLINE: `extern inline` that the compiler must honour where it
 * can (clang's always_inline, checked with __has_attribute; plain `extern
 * inline` elsewhere). For hot helpers that PoCL otherwise keeps as calls
 * with their outputs passed through memory (accel_sg.h; docs/experiments.md "SG-SAH against the
 * BVH" has the measurement and why it is not used everywhere). */
#if defined(__has_attribute)
#if __has_attribute(always_inline)
#define SGRT_FORCE_INLINE extern inline __attribute__((always_inline))
#endif
#endif
#ifndef SGRT_FORCE_INLINE
#define SGRT_FORCE_INLINE extern inline
#endif

/* SGRT_NOINLINE: `extern inline` kept out of line where the compiler can be
 * told (clang's noinline): for rare, large paths called from hot loops (the
 * exact re-evaluation of intersect.h), so that their code and the memory
 * they need for lane-indexed accesses stay out of the loop. */
#if defined(__has_attribute)
#if __has_attribute(noinline)
#define SGRT_NOINLINE extern inline __attribute__((noinline))
#endif
#endif
#ifndef SGRT_NOINLINE
#define SGRT_NOINLINE extern inline
#endif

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
