/* fuzz_rays.c — the .rays reader (host/util/rayfile.c, sgrt_rays_parse on
 * the memory buffer itself: no file). An accepted file must hold exactly
 * count records of finite values (tmax may be +inf). */
#include <math.h>
#include <stdlib.h>

#include "fuzz_common.h"
#include "util/rayfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sgrt_ray *rays = NULL;
    uint32_t n = 0;
    if (sgrt_rays_parse(data, size, "fuzz.rays", &rays, &n) == SGRT_OK) {
        if ((size_t)n * 32u + 16u != size)
            abort(); /* accepted a file of the wrong length */
        for (uint32_t i = 0; i < n; ++i)
            if (!isfinite(rays[i].ox) || !isfinite(rays[i].dz) || isnan(rays[i].tmax))
                abort(); /* accepted a non-finite value */
        free(rays);
    }
    sgrt_clear_error();
    return 0;
}
