/* parse_util.h — shared helpers of the scene loaders: whole-file reading
 * (plain or gzip), a fast decimal float parser, growable arrays. Internal. */
#ifndef SGRT_HOST_SCENE_PARSE_UTIL_H
#define SGRT_HOST_SCENE_PARSE_UTIL_H

#include <stddef.h>
#include <stdint.h>

#include "sgrt/sgrt.h"

/** Read a whole file (gzip-compressed or plain, detected by zlib) into a
 *  buffer with a terminating NUL that is not counted in *len. The caller
 *  frees *data. Errors name the path and the reason (strerror or zlib's). */
sgrt_status sgrt_read_file(const char *path, char **data, size_t *len);

/** A loader's parser of a whole file: buf holds its len bytes and a NUL. */
typedef sgrt_status (*sgrt_file_parser)(sgrt_scene *s, const char *path, const char *buf, size_t len);

/** Read the file at path whole (sgrt_read_file), parse it into s and free
 *  the bytes: the frame of the OBJ, MTL and PLY loaders. */
sgrt_status sgrt_load_with(sgrt_scene *s, const char *path, sgrt_file_parser parse);

/** Parse a decimal floating-point number starting at *p (no leading blanks
 *  skipped) and not going beyond end. On success advances *p and stores the
 *  value; returns 0 when no number starts at *p. The result is correctly
 *  rounded for up to 19 significant digits and |exponent| <= 22 (the fast
 *  path); other inputs go through strtod. Non-finite results are returned
 *  as they are (the caller rejects them with its own file:line message). */
int sgrt_parse_float(const char **p, const char *end, float *out);

/** Parse an optionally signed decimal integer into *out; returns 0 when no
 *  digits, or the value does not fit in int64. */
int sgrt_parse_int(const char **p, const char *end, int64_t *out);

/** Grow a buffer of *cap elements of size elem so that it holds at least
 *  need elements (doubling). Returns 0 and records SGRT_ERR_OUT_OF_MEMORY
 *  on failure (the old buffer stays valid). */
int sgrt_grow(void **buf, size_t *cap, size_t need, size_t elem, const char *what);

/** Directory part of path (without the trailing slash; "." when none). */
void sgrt_path_dirname(const char *path, char *out, size_t cap);

/** Non-zero when name ends with suffix (ASCII case-insensitive). */
int sgrt_path_has_suffix(const char *name, const char *suffix);

/** 1-based line and column of offset off in text. */
void sgrt_text_position(const char *text, size_t off, uint32_t *line, uint32_t *col);

#endif
