/* kernel_sources.h — the OpenCL sources embedded at build time. */
#ifndef SGRT_HOST_KERNEL_SOURCES_H
#define SGRT_HOST_KERNEL_SOURCES_H
#include <stddef.h>

/** One embedded file of kernels/ (or "sgrt/layout.h"). */
typedef struct sgrt_kernel_source {
    const char *name;  /**< file name as written in #include "..." */
    const char *text;  /**< NUL-terminated contents */
    size_t size;       /**< bytes, without the NUL */
} sgrt_kernel_source;

/** Table ending with a NULL name (generated: build/generated/kernels_embedded.c). */
extern const sgrt_kernel_source sgrt_kernel_sources[];

#endif
