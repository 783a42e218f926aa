/* task_error.c — the first error across OpenMP tasks (task_error.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "accel/task_error.h"

void task_error_set(task_error *e, sgrt_status status, const char *fmt, ...)
{
    char msg[sizeof e->message];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
#pragma omp critical(task_error)
    {
        if (!e->failed) {
            e->status = status;
            memcpy(e->message, msg, sizeof msg);
#pragma omp atomic write
            e->failed = 1;
        }
    }
}

int task_error_failed(task_error *e)
{
    int f;
#pragma omp atomic read
    f = e->failed;
    return f;
}

sgrt_status task_error_raise(const task_error *e)
{
    return sgrt_fail(e->status, "%s", e->message);
}
