/* error.h — the thread-local last-error message behind sgrt_last_error(). */
#ifndef SGRT_HOST_ERROR_H
#define SGRT_HOST_ERROR_H

#include "sgrt/sgrt.h"

#if defined(__GNUC__)
#define SGRT_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define SGRT_PRINTF(a, b)
#endif

/** Record status and a printf-style message for this thread; returns status
 *  so that callers can write `return sgrt_fail(SGRT_ERR_PARSE, "...")`. */
sgrt_status sgrt_fail(sgrt_status status, const char *fmt, ...) SGRT_PRINTF(2, 3);

/** Prefix the current message with "context: " (e.g. the file being built). */
void sgrt_error_prefix(const char *fmt, ...) SGRT_PRINTF(1, 2);

/** malloc/calloc/realloc that record SGRT_ERR_OUT_OF_MEMORY with what was asked. */
void *sgrt_malloc(size_t bytes, const char *what);
void *sgrt_calloc(size_t count, size_t size, const char *what);
void *sgrt_realloc(void *ptr, size_t bytes, const char *what);

#endif
