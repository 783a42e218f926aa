/* fault.h — fault injection for the failure-path tests (docs/faults.md).
 *
 * Always compiled, inert unless $SGRT_FAULT is set when the library loads:
 *   SGRT_FAULT=KIND:N   the N-th call (from 1) of KIND fails, once
 *   SGRT_FAULT=count    every call is counted; at exit one line
 *                       "sgrt-fault-count: alloc=.. cl-buffer=.. ..." on stderr
 * An injected failure prints "sgrt-fault: injected KIND #N" on stderr. With
 * the variable unset each call site costs one load and a predictable branch. */
#ifndef SGRT_HOST_FAULT_H
#define SGRT_HOST_FAULT_H

#include <stdio.h>
#include <stdlib.h>

#define SGRT_FAULT_KINDS(X)                                                        \
    X(ALLOC, "alloc")         /* sgrt_malloc, sgrt_calloc, sgrt_realloc */          \
    X(CL_BUFFER, "cl-buffer") /* clCreateBuffer (sgrt_create_buffer, uploads) */    \
    X(CL_BUILD, "cl-build")   /* clCreateProgramWith*, clBuildProgram */            \
    X(CL_KERNEL, "cl-kernel") /* clCreateKernel, clSetKernelArg (SGRT_CL_TRY) */    \
    X(CL_LAUNCH, "cl-launch") /* clEnqueueNDRangeKernel and its wait */             \
    X(CL_READ, "cl-read")     /* clEnqueueReadBuffer (SGRT_CL_TRY_STEP) */          \
    X(OPEN, "open")           /* sgrt_fopen, gzopen of meshes */                    \
    X(READ, "read")           /* sgrt_fread, gzread */                              \
    X(WRITE, "write")         /* sgrt_fwrite, sgrt_fclose of written files, EXR and PNG writes */ \
    X(CACHE, "cache")         /* kernel binary cache: each read and each write of an entry */

typedef enum sgrt_fault_kind {
#define SGRT_FAULT_ENUM_(name, text) SGRT_FAULT_##name,
    SGRT_FAULT_KINDS(SGRT_FAULT_ENUM_)
#undef SGRT_FAULT_ENUM_
        SGRT_FAULT_KIND_COUNT
} sgrt_fault_kind;

/** Nonzero when $SGRT_FAULT was set at load time. */
extern int sgrt_fault_active_;

/** Count a call of `kind`; nonzero when this call is the one to fail. */
int sgrt_fault_hit_(sgrt_fault_kind kind);

#ifdef SGRT_NO_FAULT_POINTS /* compiled out (only to measure what they cost: docs/faults.md) */
#define sgrt_fault_hit(kind) ((void)(kind), 0)
#else
#define sgrt_fault_hit(kind) (sgrt_fault_active_ && sgrt_fault_hit_(kind))
#endif

/** malloc, calloc, realloc with the ALLOC fault point, for the allocations
 *  that report their own failure (builders, in parallel regions too). */
static inline void *sgrt_fault_malloc(size_t n) { return sgrt_fault_hit(SGRT_FAULT_ALLOC) ? NULL : malloc(n); }
static inline void *sgrt_fault_calloc(size_t n, size_t size)
{
    return sgrt_fault_hit(SGRT_FAULT_ALLOC) ? NULL : calloc(n, size);
}
static inline void *sgrt_fault_realloc(void *p, size_t n)
{
    return sgrt_fault_hit(SGRT_FAULT_ALLOC) ? NULL : realloc(p, n);
}

/** stdio with fault points (OPEN, READ, WRITE); errno is EIO on an injected failure. */
FILE *sgrt_fopen(const char *path, const char *mode);
size_t sgrt_fread(void *ptr, size_t size, size_t count, FILE *f);
size_t sgrt_fwrite(const void *ptr, size_t size, size_t count, FILE *f);
/** ferror(f), or an injected read failure on this thread since the last call. */
int sgrt_ferror(FILE *f);
/** fclose of a file being written: flushes, fsyncs, closes; 0 or EOF. */
int sgrt_fclose_written(FILE *f);

#endif
