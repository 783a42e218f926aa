/* cl_error.h — OpenCL error names and the check macros for both CL styles
 * (return code, and errcode out-parameter). The first failure is recorded
 * with the CL error name, the failing call and file:line (sgrt_fail). */
#ifndef SGRT_HOST_CL_ERROR_H
#define SGRT_HOST_CL_ERROR_H

#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/cl.h>

#include "util/error.h"
#include "util/fault.h"

/** `call`, or CL_OUT_OF_RESOURCES without calling it when fault injection
 *  (util/fault.h) picks this call of `kind`. */
#define SGRT_CL_FAULT(kind, call) (sgrt_fault_hit(kind) ? CL_OUT_OF_RESOURCES : (call))

/** "CL_OUT_OF_RESOURCES" for -5; "CL_UNKNOWN_ERROR(-1234)" style for others (static buffer per thread). */
const char *sgrt_cl_error_name(cl_int code);

/** Record a CL failure; returns SGRT_ERR_OPENCL. */
sgrt_status sgrt_cl_fail(cl_int code, const char *call, const char *file, int line);

/** Evaluate a call returning cl_int; on failure record it and `goto label`.
 *  (A fault point of kind SGRT_FAULT_CL_KERNEL.) */
#define SGRT_CL_TRY(call, st, label)                                       \
    do {                                                                   \
        cl_int rc_ = SGRT_CL_FAULT(SGRT_FAULT_CL_KERNEL, call);            \
        if (rc_ != CL_SUCCESS) {                                           \
            (st) = sgrt_cl_fail(rc_, #call, __FILE__, __LINE__);            \
            goto label;                                                    \
        }                                                                  \
    } while (0)

/** SGRT_CL_TRY that also names the step in user terms (printf-style, e.g.
 *  "reading %u hits back"): the message reads "step: call failed with ...".
 *  Used for the read-backs: a fault point of kind SGRT_FAULT_CL_READ. */
#define SGRT_CL_TRY_STEP(call, st, label, ...)                             \
    do {                                                                   \
        cl_int rc_ = SGRT_CL_FAULT(SGRT_FAULT_CL_READ, call);              \
        if (rc_ != CL_SUCCESS) {                                           \
            (st) = sgrt_cl_fail(rc_, #call, __FILE__, __LINE__);            \
            sgrt_error_prefix(__VA_ARGS__);                                \
            goto label;                                                    \
        }                                                                  \
    } while (0)

/** Check an errcode out-parameter after a call like clCreateBuffer. */
#define SGRT_CL_TRY_ERR(err, what, st, label)                              \
    do {                                                                   \
        if ((err) != CL_SUCCESS) {                                         \
            (st) = sgrt_cl_fail((err), (what), __FILE__, __LINE__);         \
            goto label;                                                    \
        }                                                                  \
    } while (0)

#endif
