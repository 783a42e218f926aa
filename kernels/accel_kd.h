/* accel_kd.h — SAH kD-tree traversal (host/accel/kd.c; node layout in
 * sgrt/layout.h, "kD layout"). The contract is that of accel_brute.h.
 *
 * Stack-based near/far traversal (Wald's thesis, 2004) with (node, tnear,
 * tfar) entries, one ray per work-item, in the while-while form of Aila and
 * Laine 2009 (inner nodes in an inner loop, then a leaf, then pops).
 *
 * Robustness (docs/design.md §7):
 *  - No NaN is ever formed (comparisons with NaN are not relied on; GPU
 *    compilers differ there): a plane through the origin gives t = -inf
 *    / +inf (root slabs: entry / exit) or 0 (split) instead of 0 * inf.
 *  - The ray's interval is clipped to the root box with sign-selected slabs
 *    ((lo - o) * inv entry for a positive direction, (hi - o) * inv else);
 *    a zero component gives +-inf, i.e. inside or outside the slab.
 *  - At an inner node, t_split = (split - o) * inv. The near child is the one
 *    on the side the direction points away from (left for inv > 0): the ray
 *    is on the near side for t <= t_split and on the far side for
 *    t >= t_split, also for an origin behind the plane or +-inf t_split from
 *    a zero component. An origin on the plane with an infinite inv (the ray
 *    lies in the plane) visits both children with the full interval.
 *  - Children's intervals overlap by a relative KD_SLACK around t_split
 *    (and the root interval is widened by it), so rounding in t_split never
 *    skips a child the exact ray enters.
 *  - Hits are never checked against a leaf's segment: every hit in
 *    [tmin, tmax) shrinks tmax, and a popped entry whose tnear is beyond
 *    tmax is skipped. That is correct without mailboxes (a triangle may be
 *    tested again in another leaf; the closest hit stays the closest), and
 *    the pops stop as soon as the stack is exhausted.
 *  - Triangles lying in a split plane are referenced on one side only: a
 *    ray crossing the plane has that t in both children's closed intervals,
 *    and a ray lying in the plane takes the in-plane branch above.
 *
 * Stack bound: an entry is pushed only when both children are visited, and
 * it is the far child of the current inner node; entries are popped before
 * their node's parent subtree is left, so the live entries are far children
 * of distinct ancestors of the current node: at most (depth of the deepest
 * leaf) of them. The builder passes that depth as SGRT_STACK_SIZE. */
#ifndef SGRT_K_ACCEL_KD_H
#define SGRT_K_ACCEL_KD_H

#ifndef SGRT_STACK_SIZE
#error "SGRT_STACK_SIZE must be given by the host"
#endif

#define SGRT_ACCEL_KERNEL_PARAMS                                                                 \
    , __global const sgrt_kd_node *kd_nodes, __global const uint *kd_indices,                    \
        __global const float *kd_box
#define SGRT_ACCEL_KERNEL_ARGS , kd_nodes, kd_indices, kd_box

/** Bytes of one stack entry (node, tn, tf; packet: node and the 16 lanes'
 *  tn and tf), the statistics' stack traffic per push and per pop. */
#define SGRT_KD_ENTRY_BYTES 12
#define SGRT_KD_ENTRY16_BYTES 132

/* Relative overlap of children's intervals (2^-20, about 8 ulp). */
#define SGRT_KD_SLACK 9.5367431640625e-7f

/** Minimum / maximum (the ternary form is faster than fmin / fmax in scalar PoCL code, §4). */
SGRT_DEVICE float sgrt_kd_min(float a, float b) { return a < b ? a : b; }
SGRT_DEVICE float sgrt_kd_max(float a, float b) { return a > b ? a : b; }
/** t moved down / up by the relative slack; +-inf stay. */
SGRT_DEVICE float sgrt_kd_lower(float t)
{
    return t >= 0.0f ? t * (1.0f - SGRT_KD_SLACK) : t * (1.0f + SGRT_KD_SLACK);
}
SGRT_DEVICE float sgrt_kd_upper(float t)
{
    return t >= 0.0f ? t * (1.0f + SGRT_KD_SLACK) : t * (1.0f - SGRT_KD_SLACK);
}

/** One slab of the root box: entry / exit with the slack, into [*t0, *t1].
 *  No NaN is formed: a slab plane through the origin gives -inf (entry) /
 *  +inf (exit), exact for a zero direction component, conservative else.
 *  Why the kD-tree's slab rule is not box.h's: box.h, "The three slab
 *  tests and why". */
SGRT_DEVICE void sgrt_kd_slab(float lo, float hi, float o, float inv, float *t0, float *t1)
{
    int pos = inv >= 0.0f;
    float de = (pos ? lo : hi) - o, dx = (pos ? hi : lo) - o;
    float te = de == 0.0f ? -INFINITY : de * inv, tx = dx == 0.0f ? INFINITY : dx * inv;
    *t0 = sgrt_kd_max(sgrt_kd_lower(te), *t0);
    *t1 = sgrt_kd_min(sgrt_kd_upper(tx), *t1);
}

/** Clip [*tn, *tf] to the root box (with the slack); 0 when the ray misses it. */
SGRT_DEVICE int sgrt_kd_clip_root(const sgrt_kray *ray, __global const float *box, float *tn, float *tf)
{
    float t0 = *tn, t1 = *tf;
    sgrt_kd_slab(box[0], box[SGRT_KD_BOX_HI], ray->org.x, ray->inv.x, &t0, &t1);
    sgrt_kd_slab(box[1], box[SGRT_KD_BOX_HI + 1u], ray->org.y, ray->inv.y, &t0, &t1);
    sgrt_kd_slab(box[2], box[SGRT_KD_BOX_HI + 2u], ray->org.z, ray->inv.z, &t0, &t1);
    *tn = t0;
    *tf = t1;
    return t0 <= t1;
}

/** The traversal; anyhit != 0 stops at the first hit. Returns 1 on a hit. */
SGRT_DEVICE int sgrt_kd_trace(sgrt_kray *ray, __global const sgrt_triangle *tris,
                              uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_hit *hit, int anyhit SGRT_CTR_PARAM)
{
    sgrt_hit_miss(hit);
    float tn = ray->tmin, tf = ray->tmax;
    if (!sgrt_kd_clip_root(ray, kd_box, &tn, &tf))
        return 0;
    uint st_node[SGRT_STACK_SIZE];
    float st_tn[SGRT_STACK_SIZE], st_tf[SGRT_STACK_SIZE];
    int sp = 0;
    uint node = 0;
    int found = 0;
    for (;;) {
        sgrt_kd_node n = kd_nodes[node];
        SGRT_COUNT(node_bytes, SGRT_KD_NODE_BYTES);
        while (!sgrt_kd_is_leaf(n.word1)) {
            SGRT_COUNT(tin, 1);
            uint axis = sgrt_kd_axis(n.word1);
            uint first = sgrt_kd_payload(n.word1);
            float o = axis == 0 ? ray->org.x : (axis == 1 ? ray->org.y : ray->org.z);
            float inv = axis == 0 ? ray->inv.x : (axis == 1 ? ray->inv.y : ray->inv.z);
            float diff = as_float(n.word0) - o;
            float ts = diff == 0.0f ? 0.0f : diff * inv; /* never 0 * inf */
            float th = sgrt_kd_upper(ts), tl = sgrt_kd_lower(ts);
            if (diff == 0.0f && fabs(inv) == INFINITY) { /* in the plane: both, full interval */
                th = INFINITY;
                tl = -INFINITY;
            }
            uint nearc = inv > 0.0f ? first : first + 1;
            uint farc = inv > 0.0f ? first + 1 : first;
            int vn = tn <= th, vf = tl <= tf;
            if (vn && vf) {
                st_node[sp] = farc;
                st_tn[sp] = sgrt_kd_max(tn, tl);
                st_tf[sp] = tf;
                ++sp;
                SGRT_COUNT(push, 1);
                SGRT_COUNT(stack_bytes, SGRT_KD_ENTRY_BYTES);
                node = nearc;
                tf = sgrt_kd_min(tf, th);
            } else if (vn) {
                SGRT_KEEP_BRANCH(); /* the next node's load starts on the prediction (features.h) */
                node = nearc;
                tf = sgrt_kd_min(tf, th);
            } else {
                node = farc;
                tn = sgrt_kd_max(tn, tl);
            }
            n = kd_nodes[node];
            SGRT_COUNT(node_bytes, SGRT_KD_NODE_BYTES);
        }
        /* Leaf. */
        SGRT_COUNT(tln, 1);
        uint count = sgrt_kd_payload(n.word1);
        for (uint i = 0; i < count; ++i) {
            uint prim = count == 1 ? n.word0 : kd_indices[n.word0 + i];
            SGRT_COUNT(pit, 1);
            if (sgrt_test_prim(ray, tris, prim, hit SGRT_CTR_ARG)) {
                found = 1;
                if (anyhit)
                    return 1;
            }
        }
        /* Pop the next entry that starts before the closest hit. */
        for (;;) {
            if (sp == 0)
                return found;
            --sp;
            SGRT_COUNT(pop, 1);
            SGRT_COUNT(stack_bytes, SGRT_KD_ENTRY_BYTES);
            tn = st_tn[sp];
            tf = sgrt_kd_min(st_tf[sp], ray->tmax);
            if (tn <= tf)
                break;
        }
        node = st_node[sp];
    }
}

/* ---- packets: 16 rays per work-item (packet.h) ---------------------------
 * The same near/far rules lane by lane. A lane takes part in a node when its
 * tn <= tf (lanes outside get an empty interval, which stays empty below);
 * the packet goes down the child that the first active lane sees as near,
 * and pushes the other with every lane's interval. One shared stack of
 * (node, tn[16], tf[16]) entries: the same bound as above, one entry per
 * ancestor of the current node. */
#define SGRT_ACCEL_HAS_PACKET 1

SGRT_DEVICE float16 sgrt_kd_lower16(float16 t)
{
    return select(t * (float16)(1.0f + SGRT_KD_SLACK), t * (float16)(1.0f - SGRT_KD_SLACK), t >= (float16)0.0f);
}
SGRT_DEVICE float16 sgrt_kd_upper16(float16 t)
{
    return select(t * (float16)(1.0f - SGRT_KD_SLACK), t * (float16)(1.0f + SGRT_KD_SLACK), t >= (float16)0.0f);
}

/** sgrt_kd_slab lane by lane. */
SGRT_DEVICE void sgrt_kd_slab16(float lo, float hi, float16 o, float16 inv, float16 *t0, float16 *t1)
{
    int16 pos = inv >= (float16)0.0f;
    float16 de = select((float16)hi, (float16)lo, pos) - o, dx = select((float16)lo, (float16)hi, pos) - o;
    float16 te = sgrt_kd_lower16(select(de * inv, (float16)(-INFINITY), de == (float16)0.0f));
    float16 tx = sgrt_kd_upper16(select(dx * inv, (float16)INFINITY, dx == (float16)0.0f));
    *t0 = select(*t0, te, te > *t0);
    *t1 = select(*t1, tx, tx < *t1);
}

/** Packet traversal; anyhit != 0: a lane stops at its first hit. */
SGRT_DEVICE void sgrt_kd_trace_packet(sgrt_kpacket *p, __global const sgrt_triangle *tris,
                                      uint num_triangles SGRT_ACCEL_KERNEL_PARAMS, sgrt_kpacket_hit *h,
                                      int anyhit SGRT_CTR_PARAM)
{
    sgrt_kpacket_hit_miss(h);
    int16 valid = p->active;
    /* Root box, as sgrt_kd_clip_root lane by lane. */
    float16 tn = p->tmin, tf = p->tmax;
    sgrt_kd_slab16(kd_box[0], kd_box[SGRT_KD_BOX_HI], p->ox, p->ix, &tn, &tf);
    sgrt_kd_slab16(kd_box[1], kd_box[SGRT_KD_BOX_HI + 1u], p->oy, p->iy, &tn, &tf);
    sgrt_kd_slab16(kd_box[2], kd_box[SGRT_KD_BOX_HI + 2u], p->oz, p->iz, &tn, &tf);
    /* Lanes out of the box or invalid: empty interval. */
    int16 act = valid & (tn <= tf);
    tn = select((float16)INFINITY, tn, act);
    tf = select((float16)(-INFINITY), tf, act);
    if (!sgrt_any16(act))
        return;
    uint st_node[SGRT_STACK_SIZE];
    float16 st_tn[SGRT_STACK_SIZE], st_tf[SGRT_STACK_SIZE];
    int sp = 0;
    uint node = 0;
    for (;;) {
        sgrt_kd_node n = kd_nodes[node];
        SGRT_COUNT(node_bytes, SGRT_KD_NODE_BYTES);
        while (!sgrt_kd_is_leaf(n.word1)) {
            SGRT_COUNT(tin, 1);
            uint axis = sgrt_kd_axis(n.word1);
            uint first = sgrt_kd_payload(n.word1);
            float16 o = sgrt_lanes16(p->ox, p->oy, p->oz, axis);
            float16 inv = sgrt_lanes16(p->ix, p->iy, p->iz, axis);
            float16 diff = (float16)as_float(n.word0) - o;
            int16 zero = diff == (float16)0.0f;
            float16 ts = select(diff * inv, (float16)0.0f, zero);
            int16 inplane = zero & (fabs(inv) == (float16)INFINITY);
            float16 th = select(sgrt_kd_upper16(ts), (float16)INFINITY, inplane);
            float16 tl = select(sgrt_kd_lower16(ts), (float16)(-INFINITY), inplane);
            int16 dpos = inv > (float16)0.0f;
            float16 tn_cut = select(tn, tl, tl > tn); /* max(tn, tl) */
            float16 tf_cut = select(tf, th, th < tf); /* min(tf, th) */
            /* Left child: near for positive directions. */
            float16 ltn = select(tn_cut, tn, dpos), ltf = select(tf, tf_cut, dpos);
            float16 rtn = select(tn, tn_cut, dpos), rtf = select(tf_cut, tf, dpos);
            int16 la = ltn <= ltf, ra = rtn <= rtf;
            int anyl = sgrt_any16(la), anyr = sgrt_any16(ra);
            if (anyl && anyr) {
                /* Left first when some lane visiting both sees it as near
                 * (coherent packets agree; any order is correct). */
                int16 both = la & ra;
                int left_first = sgrt_any16(both) ? sgrt_any16(both & dpos) : anyl;
                if (left_first) {
                    st_node[sp] = first + 1;
                    st_tn[sp] = rtn;
                    st_tf[sp] = rtf;
                    node = first;
                    tn = ltn;
                    tf = ltf;
                } else {
                    st_node[sp] = first;
                    st_tn[sp] = ltn;
                    st_tf[sp] = ltf;
                    node = first + 1;
                    tn = rtn;
                    tf = rtf;
                }
                ++sp;
                SGRT_COUNT(push, 1);
                SGRT_COUNT(stack_bytes, SGRT_KD_ENTRY16_BYTES);
            } else if (anyl) {
                SGRT_KEEP_BRANCH(); /* as in the single-ray traversal */
                node = first;
                tn = ltn;
                tf = ltf;
            } else {
                node = first + 1;
                tn = rtn;
                tf = rtf;
            }
            n = kd_nodes[node];
            SGRT_COUNT(node_bytes, SGRT_KD_NODE_BYTES);
        }
        /* Leaf: the lanes whose interval is not empty. */
        SGRT_COUNT(tln, 1);
        uint count = sgrt_kd_payload(n.word1);
        p->active = valid & (tn <= tf);
        for (uint i = 0; i < count; ++i) {
            uint prim = count == 1 ? n.word0 : kd_indices[n.word0 + i];
            SGRT_COUNT(pit, 1);
            int16 hit = sgrt_intersect16(p, tris + prim, &h->t, &h->u, &h->v SGRT_CTR_ARG);
            h->prim = select(h->prim, (uint16)prim, as_uint16(hit));
            if (anyhit) {
                valid &= ~hit;
                p->active &= ~hit;
            } else {
                p->tmax = select(p->tmax, h->t, hit);
            }
        }
        if (anyhit && !sgrt_any16(valid)) {
            p->active = valid;
            return;
        }
        /* Pop the next entry with a lane that starts before its closest hit. */
        for (;;) {
            if (sp == 0) {
                p->active = valid;
                return;
            }
            --sp;
            SGRT_COUNT(pop, 1);
            SGRT_COUNT(stack_bytes, SGRT_KD_ENTRY16_BYTES);
            tn = st_tn[sp];
            tf = st_tf[sp];
            tf = select(tf, p->tmax, p->tmax < tf);
            if (sgrt_any16(valid & (tn <= tf)))
                break;
        }
        node = st_node[sp];
    }
}

#define SGRT_KD_TRACE_ARGS , num_triangles SGRT_ACCEL_KERNEL_ARGS
SGRT_ACCEL_ENTRY_POINTS(sgrt_kd_trace, sgrt_kd_trace_packet, SGRT_KD_TRACE_ARGS)

#endif
