/* sgrt.cl — the one program entry: picks the structure's traversal by
 * SGRT_ACCEL and adds the kernels of trace.h (rays in, hits out) and
 * raycast.h (Whitted-style raycasting). Only the selected traversal and the
 * features in SGRT_FEATURES survive preprocessing (features.h). */
#include "features.h"
#include "intersect.h"
#include "packet.h"

#if SGRT_ACCEL == SGRT_ACCEL_BRUTE
#include "accel_brute.h"
#elif SGRT_ACCEL == SGRT_ACCEL_SG || SGRT_ACCEL == SGRT_ACCEL_SG_SAH
#include "accel_sg.h"
#elif SGRT_ACCEL == SGRT_ACCEL_LSG || SGRT_ACCEL == SGRT_ACCEL_LSG_SAH
#include "accel_lsg.h"
#elif SGRT_ACCEL == SGRT_ACCEL_BVH
#include "accel_bvh.h"
#elif SGRT_ACCEL == SGRT_ACCEL_KD
#include "accel_kd.h"
#elif SGRT_ACCEL == SGRT_ACCEL_SG_SAH_B
#include "accel_sgb.h"
#elif SGRT_ACCEL == SGRT_ACCEL_ILSG || SGRT_ACCEL == SGRT_ACCEL_ILSG_Q
#include "accel_ilsg.h"
#else
#error "unknown SGRT_ACCEL"
#endif

#include "trace.h"
#include "raycast.h"
#include "pathtrace.h"
#include "layout_probe.h"
