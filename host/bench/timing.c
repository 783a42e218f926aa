/* timing.c — medians and the timing of renders for `sgrt bench` (the
 * traversal kernels are timed in target.c): every time figure is the median
 * of the timed runs after a warm-up, with min and max. */
#include <math.h>
#include <stdlib.h>

#include "bench/bench_internal.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double sgrt_bench_median(double *v, uint32_t n)
{
    if (n == 0)
        return NAN;
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

sgrt_bench_timing sgrt_bench_summary(double *t, uint32_t n)
{
    sgrt_bench_timing out = {n, 0.0, t[0], t[0]};
    for (uint32_t i = 1; i < n; ++i) {
        out.min = t[i] < out.min ? t[i] : out.min;
        out.max = t[i] > out.max ? t[i] : out.max;
    }
    out.median = sgrt_bench_median(t, n);
    return out;
}

#define SGRT_BENCH_MAX_RUNS 64 /* of construction and render timing */

sgrt_status sgrt_bench_build(const sgrt_scene *scene, sgrt_accel_type type, const sgrt_accel_params *params,
                             uint32_t builds, sgrt_accel **out, double *median_seconds)
{
    double t[SGRT_BENCH_MAX_RUNS];
    uint32_t nb = builds > SGRT_BENCH_MAX_RUNS ? SGRT_BENCH_MAX_RUNS : (builds ? builds : 1);
    *out = NULL;
    for (uint32_t b = 0; b < nb; ++b) {
        sgrt_accel_destroy(*out);
        *out = NULL;
        sgrt_status st = sgrt_accel_build(scene, type, params, out);
        if (st != SGRT_OK)
            return st;
        sgrt_accel_info info;
        sgrt_accel_get_info(*out, &info);
        t[b] = info.build_seconds;
    }
    *median_seconds = sgrt_bench_median(t, nb);
    return SGRT_OK;
}

sgrt_status sgrt_bench_render_time(sgrt_context *ctx, const sgrt_scene *scene, const sgrt_accel *accel,
                                   const sgrt_render_options *options, uint32_t warmup, uint32_t runs,
                                   sgrt_bench_timing *out)
{
    double times[SGRT_BENCH_MAX_RUNS];
    uint32_t nr = runs > SGRT_BENCH_MAX_RUNS ? SGRT_BENCH_MAX_RUNS : (runs ? runs : 1);
    for (uint32_t i = 0; i < warmup + nr; ++i) {
        sgrt_image *img = NULL;
        double ks = 0.0;
        sgrt_render_options ro = *options;
        ro.kernel_seconds = &ks;
        sgrt_status st = sgrt_render(ctx, scene, accel, &ro, &img);
        if (st != SGRT_OK)
            return st;
        sgrt_image_destroy(img);
        if (i >= warmup)
            times[i - warmup] = ks;
    }
    *out = sgrt_bench_summary(times, nr);
    return SGRT_OK;
}
