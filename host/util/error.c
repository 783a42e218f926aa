/* error.c — status strings and the thread-local last error. */
#include "error.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/fault.h"

#define SGRT_ERROR_CAPACITY 2048

static _Thread_local char last_message[SGRT_ERROR_CAPACITY];
static _Thread_local sgrt_status last_status = SGRT_OK;

const char *sgrt_status_string(sgrt_status status)
{
    switch (status) {
#define SGRT_STATUS_TEXT_(name, text) \
    case name:                        \
        return text;
        SGRT_STATUS_LIST(SGRT_STATUS_TEXT_)
#undef SGRT_STATUS_TEXT_
    default:
        return "unknown status";
    }
}

const char *sgrt_status_name(sgrt_status status)
{
    switch (status) {
#define SGRT_STATUS_NAME_(name, text) \
    case name:                        \
        return #name;
        SGRT_STATUS_LIST(SGRT_STATUS_NAME_)
#undef SGRT_STATUS_NAME_
    default:
        return "SGRT_STATUS_UNKNOWN";
    }
}

const char *sgrt_last_error(void) { return last_message; }

sgrt_status sgrt_last_status(void) { return last_status; }

void sgrt_clear_error(void)
{
    last_message[0] = '\0';
    last_status = SGRT_OK;
}

sgrt_status sgrt_fail(sgrt_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(last_message, sizeof last_message, fmt, ap);
    va_end(ap);
    last_status = status;
    return status;
}

void sgrt_error_prefix(const char *fmt, ...)
{
    char prefix[512];
    char old[SGRT_ERROR_CAPACITY];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    memcpy(old, last_message, sizeof old);
    /* A message that no longer fits is cut: the head names what failed. */
    if (snprintf(last_message, sizeof last_message, "%s: %s", prefix, old) >= (int)sizeof last_message)
        last_message[sizeof last_message - 1] = '\0';
}

void *sgrt_malloc(size_t bytes, const char *what)
{
    void *p = sgrt_fault_hit(SGRT_FAULT_ALLOC) ? NULL : malloc(bytes ? bytes : 1);
    if (!p)
        sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "cannot allocate %zu bytes for %s", bytes, what);
    return p;
}

void *sgrt_calloc(size_t count, size_t size, const char *what)
{
    void *p = sgrt_fault_hit(SGRT_FAULT_ALLOC) ? NULL : calloc(count ? count : 1, size ? size : 1);
    if (!p)
        sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "cannot allocate %zu x %zu bytes for %s", count, size, what);
    return p;
}

void *sgrt_realloc(void *ptr, size_t bytes, const char *what)
{
    void *p = sgrt_fault_hit(SGRT_FAULT_ALLOC) ? NULL : realloc(ptr, bytes ? bytes : 1);
    if (!p)
        sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "cannot grow %s to %zu bytes", what, bytes);
    return p;
}
