/* image_internal.h — image comparison and the writers' knobs, for the renderer,
 * the benchmark's error curves (docs/design.md §8) and the tests. Not public API.
 *
 * Comparison functions work on the RGB channels only (alpha is ignored: the
 * renderer writes 1) and accumulate in double. They need two images of the
 * same size: given NULL or different sizes they return a negative value
 * (-1) and record SGRT_ERR_INVALID_ARGUMENT with both sizes in
 * sgrt_last_error(). A NaN or Inf in either image makes the result NaN or
 * Inf, never silently ignored. */
#ifndef SGRT_HOST_RENDER_IMAGE_INTERNAL_H
#define SGRT_HOST_RENDER_IMAGE_INTERNAL_H

#include <stdint.h>

#include "sgrt/sgrt.h"

/** EXR compression of sgrt_exr_write_options (both lossless). */
typedef enum sgrt_exr_compression {
    SGRT_EXR_ZIP = 0, /**< zlib over 16 scanlines; the default */
    SGRT_EXR_PIZ = 1  /**< wavelet + Huffman over 32 scanlines; smaller on noisy images */
} sgrt_exr_compression;

/** How sgrt_image_write_exr_ex writes; NULL means float, ZIP, RGBA. */
typedef struct sgrt_exr_write_options {
    int half;                         /**< non-zero: half channels (float -> half rounds to nearest even) */
    sgrt_exr_compression compression; /**< SGRT_EXR_ZIP or SGRT_EXR_PIZ */
    int no_alpha;                     /**< non-zero: write R, G, B only */
} sgrt_exr_write_options;

/** sgrt_image_write_exr with every choice; same temporary-then-rename rule. */
sgrt_status sgrt_image_write_exr_ex(const sgrt_image *image, const char *path,
                                    const sgrt_exr_write_options *options);

/** sgrt_image_write_png that also reports how many pixels had a NaN or Inf
 *  in R, G or B (NaN is written as 0, +Inf as 1, -Inf as 0); nonfinite may be NULL. */
sgrt_status sgrt_image_write_png_ex(const sgrt_image *image, const char *path,
                                    uint64_t *nonfinite);

/* sgrt_image_rmse and sgrt_image_rel_mse: public (sgrt.h). */

/** Largest |a - b| over pixels and RGB; NaN if any difference is NaN; -1 on a size mismatch. */
float sgrt_image_max_abs_diff(const sgrt_image *a, const sgrt_image *b);

/** Pixels with a NaN or Inf in any of R, G, B, A; 0 for NULL. */
uint64_t sgrt_image_count_nonfinite(const sgrt_image *image);

/** sRGB encoding of a linear value: clamp to [0, 1] (NaN -> 0), exact piecewise
 *  sRGB transfer function, rounded to 8 bits. */
uint8_t sgrt_image_srgb8(float linear);

#endif
