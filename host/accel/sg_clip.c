/* sg_clip.c — bounds of a triangle clipped to a box (Sutherland and Hodgman
 * 1974, one axis-aligned plane at a time, in double and rounded outward), so
 * that the Splitted Grid duplicates a reference only into the cells the
 * triangle really meets (the triangle's projection onto an axis is an
 * interval, so every cell between the clipped bounds is met). */
#include <math.h>

#include "accel/sg_internal.h"
#include "accel/bounds.h"

double sg_box_area(const sg_box *b)
{
    double d[3];
    for (int k = 0; k < 3; ++k) {
        d[k] = (double)b->hi[k] - (double)b->lo[k];
        if (!(d[k] > 0.0))
            d[k] = 0.0;
    }
    return 2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
}

/* Clip polygon in[0..n) against x[axis] >= v (side = 0) or <= v (side = 1). */
static int clip_plane(double (*in)[3], int n, double (*out)[3], int axis, double v, int side)
{
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const double *a = in[i], *b = in[(i + 1) % n];
        double da = side ? v - a[axis] : a[axis] - v, db = side ? v - b[axis] : b[axis] - v;
        if (da >= 0.0) {
            out[m][0] = a[0], out[m][1] = a[1], out[m][2] = a[2];
            ++m;
        }
        if ((da >= 0.0) != (db >= 0.0)) {
            double t = da / (da - db); /* da != db here: signs differ */
            for (int k = 0; k < 3; ++k)
                out[m][k] = a[k] + t * (b[k] - a[k]);
            out[m][axis] = v; /* exactly on the plane */
            ++m;
        }
    }
    return m;
}

void sg_clip_triangle(const sgrt_scene *scene, uint32_t prim, const sg_box *box, float lo[3], float hi[3])
{
    double poly[2][12][3];
    int n = 3, cur = 0;
    float tlo[3], thi[3];
    for (int v = 0; v < 3; ++v) {
        const float *p = &scene->vertices[3 * (size_t)scene->indices[3 * (size_t)prim + v]];
        for (int k = 0; k < 3; ++k) {
            poly[0][v][k] = p[k];
            if (v == 0 || p[k] < tlo[k])
                tlo[k] = p[k];
            if (v == 0 || p[k] > thi[k])
                thi[k] = p[k];
        }
    }
    int inside = 1;
    for (int k = 0; k < 3; ++k)
        if (tlo[k] < box->lo[k] || thi[k] > box->hi[k])
            inside = 0;
    if (inside) { /* the common case at the leaves: nothing to clip */
        for (int k = 0; k < 3; ++k)
            lo[k] = tlo[k], hi[k] = thi[k];
        return;
    }
    for (int k = 0; k < 3 && n > 0; ++k) {
        if (tlo[k] < box->lo[k]) {
            n = clip_plane(poly[cur], n, poly[cur ^ 1], k, box->lo[k], 0);
            cur ^= 1;
        }
        if (n > 0 && thi[k] > box->hi[k]) {
            n = clip_plane(poly[cur], n, poly[cur ^ 1], k, box->hi[k], 1);
            cur ^= 1;
        }
    }
    if (n > 0) {
        double dlo[3], dhi[3];
        for (int k = 0; k < 3; ++k)
            dlo[k] = dhi[k] = poly[cur][0][k];
        for (int i = 1; i < n; ++i)
            for (int k = 0; k < 3; ++k) {
                dlo[k] = poly[cur][i][k] < dlo[k] ? poly[cur][i][k] : dlo[k];
                dhi[k] = poly[cur][i][k] > dhi[k] ? poly[cur][i][k] : dhi[k];
            }
        for (int k = 0; k < 3; ++k) {
            lo[k] = sgrt_round_down(dlo[k]);
            hi[k] = sgrt_round_up(dhi[k]);
        }
    } else {
        /* The cell assignment said the triangle meets the box, clipping says
         * it does not (it touches a face within rounding): keep it with its
         * own bounds, so that no primitive is ever lost. */
        for (int k = 0; k < 3; ++k)
            lo[k] = tlo[k], hi[k] = thi[k];
    }
    for (int k = 0; k < 3; ++k) {
        lo[k] = lo[k] > box->lo[k] ? lo[k] : box->lo[k];
        hi[k] = hi[k] < box->hi[k] ? hi[k] : box->hi[k];
        if (lo[k] > hi[k]) { /* outside on this axis: a flat box on the nearest face */
            float v = lo[k] > box->hi[k] ? box->hi[k] : box->lo[k];
            lo[k] = hi[k] = v;
        }
    }
}
