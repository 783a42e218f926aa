/* ilsg_internal.h — figures of the Implicit Loose Splitted Grid builder
 * (host/accel/ilsg.c) for sgrt info and the tests, and what the ILSG-Q's
 * records (host/accel/ilsg_q.c) take from it. */
#ifndef SGRT_HOST_ILSG_INTERNAL_H
#define SGRT_HOST_ILSG_INTERNAL_H

#include <stdint.h>

#include "accel/accel.h"
#include "accel/geometry.h"

/** Subtrees above this many triangles are OpenMP tasks. */
#define ILSG_TASK_CUTOFF 4096u

/** One triangle during the build: its midpoints and its scene id. */
typedef struct ilsg_item {
    float c[3];
    uint32_t id;
} ilsg_item;

/** ILSG-Q: summed surface areas of the inner nodes' children's boxes:
 *  tight (the vertices below), the ILSG's loose boxes, the decoded 8-bit
 *  boxes (stored) and the 16-bit ones (computed for comparison only). */
typedef struct ilsgq_figures {
    double area_tight, area_pure, area_q8, area_q16;
} ilsgq_figures;

/** The shape of the implicit trees and the size classes. */
typedef struct ilsg_stats {
    uint32_t classes;        /**< class records in the header */
    uint64_t nodes, inner, leaves; /**< implicit nodes over all class trees */
    uint64_t leaf_depth_sum;
    uint32_t max_depth;      /**< deepest leaf (inner levels above it) */
    double reach_sum;        /**< sum of the stored reaches (3 per class) */
    double size_ref;         /**< the size bound of class 0 (s_ref) */
    double ratio;            /**< the size ratio of consecutive classes used (>= --big) */
    uint64_t records;        /**< ILSG-Q: record slots (0 for the ILSG) */
    ilsgq_figures q;         /**< ILSG-Q: box areas (zero for the ILSG) */
} ilsg_stats;

/** Figures of an ilsg or ilsg-q accel; 0 when accel is neither. */
int ilsg_get_stats(const struct sgrt_accel *accel, ilsg_stats *out);

/** ILSG-Q: record slots of the class tree of n triangles whose root has
 *  heap number h (call with 0): the largest inner heap number + 1, 0 when
 *  the root is a leaf. */
uint64_t ilsgq_slots(uint32_t n, uint32_t leaf, uint64_t h);

/** ILSG-Q: the records of the ncls class trees laid out in items (the
 *  final order; box by scene id), *count slots in *out (freed by the
 *  caller); sets each class record's lo.w to its first record. */
sgrt_status ilsgq_build(const ilsg_item *items, const geom_box *box, uint32_t leaf, sgrt_ilsg_class *cls,
                        uint32_t ncls, int threads, sgrt_uint4 **out, uint64_t *count, ilsgq_figures *fig);

#endif
