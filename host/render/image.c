/* image.c — RGBA float images: OpenEXR (OpenEXRCore C API) in and out, PNG
 * preview out (libpng), and the error measures of docs/design.md §8.
 *
 * Both writers go through a temporary file next to the target
 * ("<path>.tmp-<pid>") that is renamed over the target only when everything,
 * including the close, succeeded: a failed or interrupted write never leaves
 * a truncated image under the target name, and an existing target is kept.
 * The temporary is opened with O_TRUNC, not O_EXCL (OpenEXR opens it itself),
 * so a stale one from a crashed process with the same pid is overwritten. */
#define _POSIX_C_SOURCE 200809L
#include "render/image_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <openexr.h>
#include <png.h>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/fault.h"

/* ---- create / destroy --------------------------------------------------- */

sgrt_status sgrt_image_create(uint32_t width, uint32_t height, sgrt_image **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_image_create: out is NULL");
    *out = NULL;
    if (width == 0 || height == 0)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT,
                         "image size %ux%u: width and height must be at least 1", width, height);
    /* EXR stores sizes as int32; the byte count must fit size_t. */
    if (width > INT32_MAX || height > INT32_MAX ||
        (uint64_t)width * height > SIZE_MAX / (4 * sizeof(float)))
        return sgrt_fail(SGRT_ERR_LIMIT, "image size %ux%u is too large", width, height);

    sgrt_image *image = sgrt_malloc(sizeof *image, "image");
    if (!image)
        return SGRT_ERR_OUT_OF_MEMORY;
    image->width = width;
    image->height = height;
    image->rgba = sgrt_calloc((size_t)width * height * 4, sizeof(float), "image pixels");
    if (!image->rgba) {
        free(image);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    *out = image;
    return SGRT_OK;
}

void sgrt_image_destroy(sgrt_image *image)
{
    if (!image)
        return;
    free(image->rgba);
    free(image);
}

/* ---- shared by the writers --------------------------------------------- */

static sgrt_status check_write_args(const sgrt_image *image, const char *path, const char *fn)
{
    if (!path || !path[0])
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: no output path", fn);
    if (!image || !image->rgba || image->width == 0 || image->height == 0)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: %s: no image or an empty image", fn,
                         path);
    return SGRT_OK;
}

/** "<path>.tmp-<pid>": same directory, so rename() is atomic; the pid keeps
 *  two processes writing the same target apart. Caller frees. */
static char *temp_name(const char *path)
{
    size_t n = strlen(path) + 32;
    char *tmp = sgrt_malloc(n, "temporary file name");
    if (tmp)
        snprintf(tmp, n, "%s.tmp-%ld", path, (long)getpid());
    return tmp;
}

/** Move the finished temporary over the target; removes it on failure. */
static sgrt_status commit_temp(const char *tmp, const char *path, const char *kind)
{
    /* Flushed to disk before it takes the name, and the directory after. */
    int fd = open(tmp, O_RDONLY);
    int synced = fd >= 0 && fsync(fd) == 0;
    int e0 = errno;
    if (fd >= 0)
        close(fd);
    if (!synced) {
        unlink(tmp);
        return sgrt_fail(SGRT_ERR_IO, "cannot write %s file %s: flushing %s: %s", kind, path, tmp, strerror(e0));
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        return sgrt_fail(SGRT_ERR_IO, "cannot write %s file %s: renaming %s: %s", kind, path,
                         tmp, strerror(e));
    }
    sgrt_sync_parent_dir(path);
    return SGRT_OK;
}

/* ---- OpenEXR ------------------------------------------------------------ */

/* OpenEXRCore reports details through a callback on the thread that hit the
 * error; keep the first message of the current call (the root cause) instead
 * of letting the default handler print it. */
static _Thread_local char exr_message[512];
static _Thread_local int exr_errno; /* errno when that message came (a failed write) */

static void exr_error_cb(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    (void)code;
    if (!exr_message[0]) {
        exr_errno = errno;
        snprintf(exr_message, sizeof exr_message, "%s", msg ? msg : "");
    }
}

static void exr_reset_message(void)
{
    exr_message[0] = '\0';
    exr_errno = 0;
}

/** "EXR_ERR_xxx: message (strerror)" for a failed OpenEXRCore call
 *  (thread-local buffer); the system error is added when the library's
 *  message does not already carry it. */
static const char *exr_reason(exr_result_t rv)
{
    static _Thread_local char text[900];
    const char *msg = exr_message[0] ? exr_message : exr_get_default_error_message(rv);
    const char *sys = exr_errno ? strerror(exr_errno) : NULL;
    if (sys && strstr(msg, sys))
        sys = NULL;
    snprintf(text, sizeof text, "%s: %s%s%s%s", exr_get_error_code_as_string(rv), msg,
             sys ? " (" : "", sys ? sys : "", sys ? ")" : "");
    return text;
}

/** Byte offset of channel "R", "G", "B" or "A" in an RGBA float pixel; -1 otherwise. */
static int rgba_offset(const char *name)
{
    static const char names[4][2] = {"R", "G", "B", "A"};
    for (int i = 0; i < 4; i++)
        if (name && strcmp(name, names[i]) == 0)
            return i * (int)sizeof(float);
    return -1;
}

/** IEEE binary32 -> binary16 with round-to-nearest-even; overflow gives
 *  Inf, NaN stays a (quiet) NaN, tiny values become subnormal halves or 0. */
static uint16_t float_to_half(float value)
{
    uint32_t x;
    memcpy(&x, &value, sizeof x);
    const uint16_t sign = (uint16_t)((x >> 16) & 0x8000u);
    const uint32_t ax = x & 0x7fffffffu;
    if (ax > 0x7f800000u) /* NaN */
        return sign | 0x7e00u;
    if (ax >= 0x477ff000u) /* >= 65520 (or Inf): rounds beyond 65504 */
        return sign | 0x7c00u;
    if (ax >= 0x38800000u) { /* normal half: drop 13 mantissa bits */
        uint32_t h = (ax >> 13) - (112u << 10), rem = ax & 0x1fffu;
        if (rem > 0x1000u || (rem == 0x1000u && (h & 1u)))
            h++; /* a carry into the exponent is the right result */
        return sign | (uint16_t)h;
    }
    if (ax <= 0x33000000u) /* <= 2^-25: ties to even give 0 */
        return sign;
    /* subnormal half: value / 2^-24 rounded */
    const uint32_t m = (ax & 0x7fffffu) | 0x800000u;
    const uint32_t shift = 126u - (ax >> 23); /* 14 .. 24 */
    uint32_t h = m >> shift, rem = m & ((1u << shift) - 1u), halfway = 1u << (shift - 1u);
    if (rem > halfway || (rem == halfway && (h & 1u)))
        h++;
    return sign | (uint16_t)h;
}

sgrt_status sgrt_image_write_exr(const sgrt_image *image, const char *path, int half)
{
    sgrt_exr_write_options options = {half, SGRT_EXR_ZIP, 0};
    return sgrt_image_write_exr_ex(image, path, &options);
}

/** The header of a scanline EXR with R, G, B (and A unless no_alpha) in
 *  half or float; *part and *lines (scanlines per chunk) for the writer;
 *  *step names what failed. */
static exr_result_t exr_write_define_header(exr_context_t ctx, const sgrt_exr_write_options *opt, int32_t w,
                                            int32_t h, int *part, int32_t *lines, const char **step)
{
    *step = "defining the header";
    exr_result_t rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(
            ctx, *part, w, h, opt->compression == SGRT_EXR_PIZ ? EXR_COMPRESSION_PIZ : EXR_COMPRESSION_ZIP);
    /* Channel lists are sorted by name in the file (A, B, G, R); the pipeline
     * below matches channels by name, so the order here does not matter. */
    static const char *const channel_names[4] = {"R", "G", "B", "A"};
    const int channels = opt->no_alpha ? 3 : 4;
    for (int c = 0; c < channels && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(ctx, *part, channel_names[c], opt->half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT,
                             EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS) {
        *step = "writing the header";
        rv = exr_write_header(ctx);
    }
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(ctx, *part, lines);
    return rv;
}

/** Every chunk of `image`, `lines` scanlines each, through the encoding
 *  pipeline *enc (*have_enc: it is initialised and must be destroyed);
 *  with `halves` (room for one chunk) the pixels are converted to half
 *  there first. */
static exr_result_t exr_write_chunks(exr_context_t ctx, int part, const sgrt_image *image, int32_t lines,
                                     uint16_t *halves, exr_encode_pipeline_t *enc, int *have_enc)
{
    const int32_t w = (int32_t)image->width, h = (int32_t)image->height;
    exr_result_t rv = EXR_ERR_SUCCESS;
    for (int32_t y = 0; y < h; y += lines) {
        exr_chunk_info_t cinfo;
        rv = exr_write_scanline_chunk_info(ctx, part, y, &cinfo);
        if (rv != EXR_ERR_SUCCESS)
            return rv;
        rv = *have_enc ? exr_encoding_update(ctx, part, &cinfo, enc)
                       : exr_encoding_initialize(ctx, part, &cinfo, enc);
        if (rv != EXR_ERR_SUCCESS)
            return rv;
        *have_enc = 1;
        const float *src = image->rgba + (size_t)cinfo.start_y * (size_t)w * 4;
        const size_t count = (size_t)cinfo.height * (size_t)w * 4;
        if (halves)
            for (size_t i = 0; i < count; i++)
                halves[i] = float_to_half(src[i]);
        const int32_t elem = halves ? (int32_t)sizeof(uint16_t) : (int32_t)sizeof(float);
        const uint8_t *row = halves ? (const uint8_t *)halves : (const uint8_t *)src;
        for (int c = 0; c < enc->channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc->channels[c];
            int off = rgba_offset(ch->channel_name);
            ch->encode_from_ptr = off >= 0 ? row + off / (int)sizeof(float) * elem : NULL;
            ch->user_pixel_stride = 4 * elem;
            ch->user_line_stride = w * 4 * elem;
            ch->user_data_type = (uint16_t)(halves ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT);
            ch->user_bytes_per_element = (int16_t)elem;
        }
        if (y == 0) {
            rv = exr_encoding_choose_default_routines(ctx, part, enc);
            if (rv != EXR_ERR_SUCCESS)
                return rv;
        }
        rv = exr_encoding_run(ctx, part, enc);
        if (rv != EXR_ERR_SUCCESS)
            return rv;
    }
    return rv;
}

sgrt_status sgrt_image_write_exr_ex(const sgrt_image *image, const char *path,
                                    const sgrt_exr_write_options *options)
{
    static const sgrt_exr_write_options defaults = {0, SGRT_EXR_ZIP, 0};
    const sgrt_exr_write_options *opt = options ? options : &defaults;
    const sgrt_exr_compression compression = opt->compression;
    sgrt_status st = check_write_args(image, path, "sgrt_image_write_exr");
    if (st != SGRT_OK)
        return st;
    if (compression != SGRT_EXR_ZIP && compression != SGRT_EXR_PIZ)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "cannot write EXR file %s: compression %d",
                         path, (int)compression);
    const int32_t w = (int32_t)image->width, h = (int32_t)image->height;
    if (image->width > INT32_MAX / 16 || image->height > INT32_MAX)
        return sgrt_fail(SGRT_ERR_LIMIT, "cannot write EXR file %s: image %ux%u too wide", path,
                         image->width, image->height);

    char *tmp = temp_name(path);
    if (!tmp)
        return SGRT_ERR_OUT_OF_MEMORY;
    uint16_t *halves = NULL; /* one chunk of converted pixels when writing half */

    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = exr_error_cb;
    exr_context_t ctx = NULL;
    exr_encode_pipeline_t enc;
    memset(&enc, 0, sizeof enc);
    int have_enc = 0;
    const char *step = "creating the temporary file";
    exr_result_t rv;
    exr_reset_message();

    rv = sgrt_fault_hit(SGRT_FAULT_OPEN) ? EXR_ERR_FILE_ACCESS
                                         : exr_start_write(&ctx, tmp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS)
        goto fail;

    int part = 0;
    int32_t lines = 1;
    rv = exr_write_define_header(ctx, opt, w, h, &part, &lines, &step);
    if (rv != EXR_ERR_SUCCESS)
        goto fail;
    if (opt->half) {
        /* Converted here rather than by the encoder, so the rounding is
         * known (nearest even) whatever the OpenEXR version. */
        halves = sgrt_malloc((size_t)lines * (size_t)w * 4 * sizeof(uint16_t), "EXR half chunk");
        if (!halves) {
            st = SGRT_ERR_OUT_OF_MEMORY;
            goto fail_quiet;
        }
    }

    step = "writing pixels";
    rv = exr_write_chunks(ctx, part, image, lines, halves, &enc, &have_enc);
    if (rv != EXR_ERR_SUCCESS)
        goto fail;
    exr_encoding_destroy(ctx, &enc);
    have_enc = 0;
    step = "finishing the file";
    rv = exr_finish(&ctx); /* writes the chunk offsets and closes the file */
    ctx = NULL;
    if (rv == EXR_ERR_SUCCESS && sgrt_fault_hit(SGRT_FAULT_WRITE))
        rv = EXR_ERR_WRITE_IO;
    if (rv != EXR_ERR_SUCCESS)
        goto fail;
    st = commit_temp(tmp, path, "EXR");
    free(halves);
    free(tmp);
    return st;

fail:
    st = sgrt_fail(rv == EXR_ERR_OUT_OF_MEMORY ? SGRT_ERR_OUT_OF_MEMORY : SGRT_ERR_IO,
                   "cannot write EXR file %s: %s (temporary %s): %s", path, step, tmp,
                   exr_reason(rv));
fail_quiet:
    if (have_enc)
        exr_encoding_destroy(ctx, &enc);
    if (ctx)
        exr_finish(&ctx);
    unlink(tmp); /* may already be gone: OpenEXR removes a failed direct write */
    free(halves);
    free(tmp);
    return st;
}

/** The layout of an EXR being read: scanline storage, *dw its data
 *  window, *present the bits (1 << channel) of R, G, B, A found, each a
 *  full-resolution half or float channel; R, G and B are required. */
static sgrt_status exr_read_layout(exr_context_t ctx, const char *path, exr_attr_box2i_t *dw, int *present)
{
    exr_result_t rv;
    *present = 0;
    exr_storage_t storage = EXR_STORAGE_LAST_TYPE;
    const exr_attr_chlist_t *chlist = NULL;
    rv = exr_get_storage(ctx, 0, &storage);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_data_window(ctx, 0, dw);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_channels(ctx, 0, &chlist);
    if (rv != EXR_ERR_SUCCESS)
        return sgrt_fail(SGRT_ERR_PARSE, "cannot read EXR file %s: header: %s", path,
                         exr_reason(rv));
    if (storage != EXR_STORAGE_SCANLINE)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED,
                         "cannot read EXR file %s: only scanline images are supported "
                         "(this one is tiled or deep)",
                         path);

    /* Which of R, G, B, A are present, and are they plain full-resolution
     * half/float channels? */
    for (int i = 0; chlist && i < chlist->num_channels; i++) {
        const exr_attr_chlist_entry_t *e = &chlist->entries[i];
        int off = rgba_offset(e->name.str);
        if (off < 0)
            continue; /* other channels (Z, ...) are skipped */
        if (e->x_sampling != 1 || e->y_sampling != 1 ||
            (e->pixel_type != EXR_PIXEL_HALF && e->pixel_type != EXR_PIXEL_FLOAT))
            return sgrt_fail(SGRT_ERR_UNSUPPORTED,
                             "cannot read EXR file %s: channel %s must be half or float "
                             "without subsampling",
                             path, e->name.str);
        *present |= 1 << (off / (int)sizeof(float));
    }
    if ((*present & 7) != 7)
        return sgrt_fail(SGRT_ERR_UNSUPPORTED,
                         "cannot read EXR file %s: it needs channels R, G and B (A optional)",
                         path);
    return SGRT_OK;
}

/** Every chunk of the data window `dw` (`lines` scanlines each) decoded
 *  through *dec (*have_dec: initialised, to destroy) into `planes` (room
 *  for one chunk, one plane per channel) and interleaved into `image`. */
static exr_result_t exr_read_chunks(exr_context_t ctx, exr_attr_box2i_t dw, int present, int32_t lines, float *planes,
                                    sgrt_image *image, exr_decode_pipeline_t *dec, int *have_dec)
{
    const int32_t w = (int32_t)image->width;
    const int64_t h64 = (int64_t)image->height;
    exr_result_t rv = EXR_ERR_SUCCESS;
    for (int64_t y = dw.min.y; rv == EXR_ERR_SUCCESS && y <= dw.max.y; y += lines) {
        exr_chunk_info_t cinfo;
        rv = exr_read_scanline_chunk_info(ctx, 0, (int)y, &cinfo);
        if (rv != EXR_ERR_SUCCESS)
            break;
        rv = *have_dec ? exr_decoding_update(ctx, 0, &cinfo, dec)
                       : exr_decoding_initialize(ctx, 0, &cinfo, dec);
        if (rv != EXR_ERR_SUCCESS)
            break;
        *have_dec = 1;
        int64_t row = (int64_t)cinfo.start_y - dw.min.y;
        if (row < 0 || cinfo.height < 1 || cinfo.height > lines || row + cinfo.height > h64 ||
            cinfo.width != w) {
            rv = EXR_ERR_BAD_CHUNK_LEADER;
            break;
        }
        /* Decode to one plane per channel, then interleave: OpenEXR 3.1's
         * fast path for four interleaved half channels stores them in file
         * order (A, B, G, R) whatever the pointers say. */
        const size_t plane = (size_t)cinfo.height * (size_t)w;
        for (int c = 0; c < dec->channel_count; c++) {
            exr_coding_channel_info_t *ch = &dec->channels[c];
            int off = rgba_offset(ch->channel_name);
            ch->decode_to_ptr = off >= 0 ? (uint8_t *)(planes + (size_t)(off / 4) * plane)
                                         : NULL; /* NULL: skip */
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = w * (int32_t)sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT; /* the decoder converts half */
            ch->user_bytes_per_element = (int16_t)sizeof(float);
        }
        rv = exr_decoding_choose_default_routines(ctx, 0, dec);
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_decoding_run(ctx, 0, dec);
        if (rv != EXR_ERR_SUCCESS)
            break;
        float *dst = image->rgba + (size_t)row * (size_t)w * 4;
        const int nc = (present & 8) ? 4 : 3;
        for (size_t i = 0; i < plane; i++)
            for (int c = 0; c < nc; c++)
                dst[4 * i + (size_t)c] = planes[(size_t)c * plane + i];
    }
    return rv;
}

sgrt_status sgrt_image_read_exr(const char *path, sgrt_image **out)
{
    if (!out)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_image_read_exr: out is NULL");
    *out = NULL;
    if (!path || !path[0])
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_image_read_exr: no path");

    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = exr_error_cb;
    /* A reference image with missing chunks is an error, not something to patch up. */
    init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
    exr_context_t ctx = NULL;
    exr_decode_pipeline_t dec;
    memset(&dec, 0, sizeof dec);
    int have_dec = 0;
    sgrt_image *image = NULL;
    float *planes = NULL; /* one decoded chunk, channel by channel */
    sgrt_status st = SGRT_OK;
    exr_result_t rv;
    exr_reset_message();

    rv = sgrt_fault_hit(SGRT_FAULT_OPEN) ? EXR_ERR_FILE_ACCESS : exr_start_read(&ctx, path, &init);
    if (rv != EXR_ERR_SUCCESS) {
        st = sgrt_fail(rv == EXR_ERR_FILE_ACCESS ? SGRT_ERR_IO : SGRT_ERR_PARSE,
                       "cannot read EXR file %s: %s", path, exr_reason(rv));
        goto done;
    }

    exr_attr_box2i_t dw;
    int present = 0;
    if ((st = exr_read_layout(ctx, path, &dw, &present)) != SGRT_OK)
        goto done;

    int64_t w64 = (int64_t)dw.max.x - dw.min.x + 1, h64 = (int64_t)dw.max.y - dw.min.y + 1;
    if (w64 < 1 || h64 < 1 || w64 > INT32_MAX / 16 || h64 > INT32_MAX) {
        st = sgrt_fail(SGRT_ERR_PARSE, "cannot read EXR file %s: bad data window", path);
        goto done;
    }
    st = sgrt_image_create((uint32_t)w64, (uint32_t)h64, &image);
    if (st != SGRT_OK) {
        sgrt_error_prefix("cannot read EXR file %s", path);
        goto done;
    }
    const int32_t w = (int32_t)w64;
    if (!(present & 8))
        for (size_t i = 0; i < (size_t)w64 * (size_t)h64; i++)
            image->rgba[4 * i + 3] = 1.0f;

    int32_t lines = 1;
    rv = exr_get_scanlines_per_chunk(ctx, 0, &lines);
    if (rv == EXR_ERR_SUCCESS && (lines < 1 || lines > 4096))
        rv = EXR_ERR_INVALID_ATTR;
    if (rv == EXR_ERR_SUCCESS) {
        planes = sgrt_malloc((size_t)lines * (size_t)w * 4 * sizeof(float), "EXR chunk");
        if (!planes) {
            st = SGRT_ERR_OUT_OF_MEMORY;
            goto done;
        }
    }
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_read_chunks(ctx, dw, present, lines, planes, image, &dec, &have_dec);
    if (rv != EXR_ERR_SUCCESS)
        st = sgrt_fail(rv == EXR_ERR_READ_IO ? SGRT_ERR_IO : SGRT_ERR_PARSE,
                       "cannot read EXR file %s: pixels: %s", path, exr_reason(rv));

done:
    free(planes);
    if (have_dec)
        exr_decoding_destroy(ctx, &dec);
    if (ctx)
        exr_finish(&ctx);
    if (st != SGRT_OK) {
        sgrt_image_destroy(image);
        return st;
    }
    *out = image;
    return SGRT_OK;
}

/* ---- PNG ---------------------------------------------------------------- */

uint8_t sgrt_image_srgb8(float linear)
{
    double v = linear;
    if (!(v > 0.0)) /* NaN, -Inf, negative, zero */
        return 0;
    if (v >= 1.0) /* +Inf too */
        return 255;
    /* IEC 61966-2-1 piecewise transfer function. */
    double s = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    return (uint8_t)(s * 255.0 + 0.5);
}

/** What the libpng error callback leaves for the caller. */
typedef struct png_failure {
    char message[256];
    int saved_errno; /**< errno when libpng gave up (a failed fwrite) */
} png_failure;

static void png_error_cb(png_structp png, png_const_charp msg)
{
    png_failure *f = png_get_error_ptr(png);
    f->saved_errno = errno;
    snprintf(f->message, sizeof f->message, "%s", msg ? msg : "unknown libpng error");
    png_longjmp(png, 1);
}

static void png_warning_cb(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg; /* libpng warnings are not the user's concern */
}

static void png_write_pixels(png_structp png, const sgrt_image *image, uint8_t *row,
                             uint64_t *nonfinite)
{
    uint64_t bad = 0;
    for (uint32_t y = 0; y < image->height; y++) {
        const float *src = image->rgba + (size_t)y * image->width * 4;
        for (uint32_t x = 0; x < image->width; x++, src += 4) {
            if (!isfinite(src[0]) || !isfinite(src[1]) || !isfinite(src[2]))
                bad++;
            row[3 * x + 0] = sgrt_image_srgb8(src[0]);
            row[3 * x + 1] = sgrt_image_srgb8(src[1]);
            row[3 * x + 2] = sgrt_image_srgb8(src[2]);
        }
        png_write_row(png, row);
    }
    *nonfinite = bad;
}

/** All libpng calls that may longjmp live here, with no local state that
 *  changes after setjmp (so nothing can be clobbered). Returns 1 on success. */
static int png_encode(png_structp png, png_infop info, FILE *file, const sgrt_image *image,
                      uint8_t *row, uint64_t *nonfinite)
{
    if (setjmp(png_jmpbuf(png)))
        return 0;
    png_init_io(png, file);
    png_set_IHDR(png, info, image->width, image->height, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    png_write_pixels(png, image, row, nonfinite);
    png_write_end(png, info);
    return 1;
}

sgrt_status sgrt_image_write_png(const sgrt_image *image, const char *path)
{
    return sgrt_image_write_png_ex(image, path, NULL);
}

sgrt_status sgrt_image_write_png_ex(const sgrt_image *image, const char *path,
                                    uint64_t *nonfinite)
{
    uint64_t bad = 0;
    if (nonfinite)
        *nonfinite = 0;
    sgrt_status st = check_write_args(image, path, "sgrt_image_write_png");
    if (st != SGRT_OK)
        return st;
    if (image->width > PNG_UINT_31_MAX / 3 || image->height > PNG_UINT_31_MAX)
        return sgrt_fail(SGRT_ERR_LIMIT, "cannot write PNG file %s: image %ux%u too large", path,
                         image->width, image->height);

    char *tmp = temp_name(path);
    uint8_t *row = tmp ? sgrt_malloc((size_t)image->width * 3, "PNG row") : NULL;
    if (!row) {
        free(tmp);
        return SGRT_ERR_OUT_OF_MEMORY;
    }
    FILE *file = sgrt_fopen(tmp, "wb");
    if (!file) {
        st = sgrt_fail(SGRT_ERR_IO, "cannot write PNG file %s: cannot create temporary %s: %s",
                       path, tmp, strerror(errno));
        free(row);
        free(tmp);
        return st;
    }

    png_failure failure = {"", 0};
    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, &failure, png_error_cb, png_warning_cb);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        st = sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "cannot write PNG file %s: libpng setup failed",
                       path);
    } else {
        errno = 0;
        if (!png_encode(png, info, file, image, row, &bad)) {
            if (failure.saved_errno)
                st = sgrt_fail(SGRT_ERR_IO, "cannot write PNG file %s: libpng: %s (%s)", path,
                               failure.message, strerror(failure.saved_errno));
            else
                st = sgrt_fail(SGRT_ERR_IO, "cannot write PNG file %s: libpng: %s", path,
                               failure.message);
        }
    }
    png_destroy_write_struct(png ? &png : NULL, info ? &info : NULL);
    free(row);

    /* A full disk often shows only at the final flush. */
    int flush_failed = fflush(file) != 0 || ferror(file);
    int flush_errno = errno;
    if (sgrt_fclose_written(file) != 0 && !flush_failed) {
        flush_failed = 1;
        flush_errno = errno;
    }
    if (st == SGRT_OK && flush_failed)
        st = sgrt_fail(SGRT_ERR_IO, "cannot write PNG file %s: writing %s: %s", path, tmp,
                       strerror(flush_errno));
    if (st == SGRT_OK)
        st = commit_temp(tmp, path, "PNG");
    else
        unlink(tmp);
    free(tmp);
    if (st == SGRT_OK && nonfinite)
        *nonfinite = bad;
    return st;
}

/* ---- comparison ---------------------------------------------------------- */

static int same_size(const sgrt_image *a, const sgrt_image *b, const char *fn)
{
    if (!a || !b || !a->rgba || !b->rgba) {
        sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: NULL image", fn);
        return 0;
    }
    if (a->width != b->width || a->height != b->height) {
        sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "%s: image sizes differ (%ux%u and %ux%u)", fn,
                  a->width, a->height, b->width, b->height);
        return 0;
    }
    return 1;
}

double sgrt_image_rmse(const sgrt_image *a, const sgrt_image *b)
{
    if (!same_size(a, b, "sgrt_image_rmse"))
        return -1.0;
    size_t n = (size_t)a->width * a->height;
    if (n == 0)
        return 0.0;
    double sum = 0.0;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double d = (double)a->rgba[4 * i + c] - (double)b->rgba[4 * i + c];
            sum += d * d;
        }
    return sqrt(sum / (3.0 * (double)n));
}

double sgrt_image_rel_mse(const sgrt_image *a, const sgrt_image *ref)
{
    if (!same_size(a, ref, "sgrt_image_rel_mse"))
        return -1.0;
    size_t n = (size_t)a->width * a->height;
    if (n == 0)
        return 0.0;
    double sum = 0.0;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double r = ref->rgba[4 * i + c];
            double d = (double)a->rgba[4 * i + c] - r;
            sum += d * d / (r * r + 0.01);
        }
    return sum / (3.0 * (double)n);
}

float sgrt_image_max_abs_diff(const sgrt_image *a, const sgrt_image *b)
{
    if (!same_size(a, b, "sgrt_image_max_abs_diff"))
        return -1.0f;
    size_t n = (size_t)a->width * a->height;
    float max = 0.0f;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            float d = fabsf(a->rgba[4 * i + c] - b->rgba[4 * i + c]);
            if (isnan(d))
                return NAN;
            if (d > max)
                max = d;
        }
    return max;
}

uint64_t sgrt_image_count_nonfinite(const sgrt_image *image)
{
    if (!image || !image->rgba)
        return 0;
    size_t n = (size_t)image->width * image->height;
    uint64_t count = 0;
    for (size_t i = 0; i < n; i++) {
        const float *p = image->rgba + 4 * i;
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]) || !isfinite(p[3]))
            count++;
    }
    return count;
}
