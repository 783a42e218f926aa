/* ilsg_internal.h — figures of the Implicit Loose Splitted Grid builder
 * (host/accel/ilsg.c) for sgrt info and the tests. */
#ifndef SGRT_HOST_ILSG_INTERNAL_H
#define SGRT_HOST_ILSG_INTERNAL_H

#include <stdint.h>

#include "accel/accel.h"

/** The shape of the implicit trees and the size classes. */
typedef struct ilsg_stats {
    uint32_t classes;        /**< class records in the header */
    uint64_t nodes, inner, leaves; /**< implicit nodes over all class trees */
    uint64_t leaf_depth_sum;
    uint32_t max_depth;      /**< deepest leaf (inner levels above it) */
    double reach_sum;        /**< sum of the stored reaches (3 per class) */
    double size_ref;         /**< the size bound of class 0 (s_ref) */
    double ratio;            /**< the size ratio of consecutive classes used (>= --big) */
} ilsg_stats;

/** Figures of an ilsg accel; 0 when accel is not one. */
int ilsg_get_stats(const struct sgrt_accel *accel, ilsg_stats *out);

#endif
