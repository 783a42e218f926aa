/* task_error.h — the first error of a build whose work runs in OpenMP
 * tasks (the SG, LSG, BVH and kD builders). sgrt_fail's message is
 * thread-local, so a task cannot report to the caller directly: it records
 * status and message here (the first failure wins, later ones are
 * dropped), every task polls task_error_failed to stop early, and the
 * calling thread turns the record into the sgrt_fail of the build once
 * the parallel region has ended. */
#ifndef SGRT_HOST_TASK_ERROR_H
#define SGRT_HOST_TASK_ERROR_H

#include "util/error.h"

/** The first failure of a build (zero-initialised: none). */
typedef struct task_error {
    int failed;         /**< 1 once a failure is recorded (read with task_error_failed) */
    sgrt_status status; /**< the first failure's status */
    char message[512];  /**< and its message */
} task_error;

/** Record a failure from any thread; only the first one is kept. */
void task_error_set(task_error *e, sgrt_status status, const char *fmt, ...) SGRT_PRINTF(3, 4);

/** 1 when some thread has recorded a failure (an atomic read). */
int task_error_failed(task_error *e);

/** After the parallel region: sgrt_fail with the recorded status and
 *  message on the calling thread; returns the status. */
sgrt_status task_error_raise(const task_error *e);

#endif
