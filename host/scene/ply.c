/* ply.c — PLY meshes: ascii 1.0 and binary_little_endian 1.0 (.ply, .ply.gz).
 *
 * The vertex element must have scalar x, y, z (float or double; other
 * properties of any type, lists included, are skipped). The face element
 * needs a list named vertex_indices or vertex_index (count type uchar,
 * ushort, uint or int, any integer index type); polygons are fan-
 * triangulated as (v0, vi, vi+1). Other elements are skipped. Errors name
 * the file and the line (header, ascii data) or byte offset (binary data).
 * binary_big_endian is refused as unsupported. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/parse_util.h"
#include "scene/scene.h"
#include "scene/scene_internal.h"
#include "util/error.h"

typedef enum ply_type { PLY_NONE, PLY_I8, PLY_U8, PLY_I16, PLY_U16, PLY_I32, PLY_U32, PLY_F32, PLY_F64 } ply_type;

static const struct {
    const char *name;
    ply_type type;
} ply_type_names[] = {{"char", PLY_I8},    {"int8", PLY_I8},    {"uchar", PLY_U8},  {"uint8", PLY_U8},
                      {"short", PLY_I16},  {"int16", PLY_I16},  {"ushort", PLY_U16}, {"uint16", PLY_U16},
                      {"int", PLY_I32},    {"int32", PLY_I32},  {"uint", PLY_U32},  {"uint32", PLY_U32},
                      {"float", PLY_F32},  {"float32", PLY_F32}, {"double", PLY_F64}, {"float64", PLY_F64}};

static const size_t ply_size[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};

#define PLY_MAX_ELEMENTS 32
#define PLY_MAX_PROPS 64

typedef struct ply_prop {
    char name[64];
    ply_type type;       /* scalar type, or item type of a list */
    ply_type count_type; /* PLY_NONE for scalars */
} ply_prop;

typedef struct ply_element {
    char name[64];
    uint64_t count;
    uint32_t num_props;
    ply_prop props[PLY_MAX_PROPS];
    uint32_t header_line;
} ply_element;

typedef struct ply_file {
    const char *path;
    const char *buf;
    size_t len;
    size_t data;   /* offset of the first data byte */
    uint32_t data_line;
    int ascii;
    uint32_t num_elements;
    ply_element el[PLY_MAX_ELEMENTS];
} ply_file;

static ply_type ply_parse_type(const char *w)
{
    for (size_t i = 0; i < sizeof ply_type_names / sizeof ply_type_names[0]; i++)
        if (strcmp(w, ply_type_names[i].name) == 0)
            return ply_type_names[i].type;
    return PLY_NONE;
}

/* Split a header line into at most 8 words (in place copy). */
static int split_words(const char *p, const char *e, char words[8][64])
{
    int n = 0;
    while (p < e) {
        while (p < e && (*p == ' ' || *p == '\t' || *p == '\r'))
            p++;
        if (p >= e)
            break;
        const char *w = p;
        while (p < e && *p != ' ' && *p != '\t' && *p != '\r')
            p++;
        if (n < 8) {
            size_t l = (size_t)(p - w);
            if (l > 63)
                l = 63;
            memcpy(words[n], w, l);
            words[n][l] = '\0';
        }
        n++;
    }
    return n;
}

static sgrt_status ply_header(ply_file *f)
{
    const char *p = f->buf, *end = f->buf + f->len;
    uint32_t line = 0;
    int have_format = 0;
    for (;;) {
        if (p >= end)
            return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: header ends without end_header", f->path, line);
        line++;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        for (const char *q = p; q < eol; q++) {
            unsigned char c = (unsigned char)*q;
            if ((c < 0x20 && c != '\t' && c != '\r') || c >= 0x7f)
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: invalid byte 0x%02x in the header", f->path, line, c);
        }
        char w[8][64];
        int n = split_words(p, eol, w);
        p = eol + 1;
        if (line == 1) {
            if (n != 1 || strcmp(w[0], "ply") != 0)
                return sgrt_fail(SGRT_ERR_PARSE, "%s:1: not a PLY file (first line must be 'ply')", f->path);
            continue;
        }
        if (n == 0)
            continue;
        if (strcmp(w[0], "comment") == 0 || strcmp(w[0], "obj_info") == 0)
            continue;
        if (strcmp(w[0], "end_header") == 0) {
            if (!have_format)
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: end_header before any format line", f->path, line);
            f->data = (size_t)(p - f->buf);
            if (f->data > f->len)
                f->data = f->len;
            f->data_line = line + 1;
            return SGRT_OK;
        }
        if (strcmp(w[0], "format") == 0) {
            if (n != 3)
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: format: expected 'format TYPE 1.0'", f->path, line);
            if (strcmp(w[2], "1.0") != 0)
                return sgrt_fail(SGRT_ERR_UNSUPPORTED, "%s:%u: PLY version %s unsupported (only 1.0)", f->path,
                                 line, w[2]);
            if (strcmp(w[1], "ascii") == 0)
                f->ascii = 1;
            else if (strcmp(w[1], "binary_little_endian") == 0)
                f->ascii = 0;
            else if (strcmp(w[1], "binary_big_endian") == 0)
                return sgrt_fail(SGRT_ERR_UNSUPPORTED,
                                 "%s:%u: binary_big_endian PLY is unsupported (convert to little endian or ascii)",
                                 f->path, line);
            else
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: unknown PLY format '%s'", f->path, line, w[1]);
            have_format = 1;
            continue;
        }
        if (strcmp(w[0], "element") == 0) {
            if (n != 3)
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: element: expected 'element NAME COUNT'", f->path, line);
            if (f->num_elements >= PLY_MAX_ELEMENTS)
                return sgrt_fail(SGRT_ERR_UNSUPPORTED, "%s:%u: more than %d elements", f->path, line,
                                 PLY_MAX_ELEMENTS);
            const char *c = w[2];
            int64_t cnt;
            if (!sgrt_parse_int(&c, c + strlen(c), &cnt) || *c || cnt < 0)
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: element %s: bad count '%s'", f->path, line, w[1], w[2]);
            ply_element *el = &f->el[f->num_elements++];
            memset(el, 0, sizeof *el);
            snprintf(el->name, sizeof el->name, "%s", w[1]);
            el->count = (uint64_t)cnt;
            el->header_line = line;
            continue;
        }
        if (strcmp(w[0], "property") == 0) {
            if (f->num_elements == 0)
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: property before any element", f->path, line);
            ply_element *el = &f->el[f->num_elements - 1];
            if (el->num_props >= PLY_MAX_PROPS)
                return sgrt_fail(SGRT_ERR_UNSUPPORTED, "%s:%u: more than %d properties", f->path, line,
                                 PLY_MAX_PROPS);
            ply_prop *pr = &el->props[el->num_props];
            if (n >= 2 && strcmp(w[1], "list") == 0) {
                if (n != 5)
                    return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: expected 'property list COUNT_TYPE TYPE NAME'",
                                     f->path, line);
                pr->count_type = ply_parse_type(w[2]);
                pr->type = ply_parse_type(w[3]);
                if (pr->count_type == PLY_NONE || pr->type == PLY_NONE)
                    return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: unknown property type", f->path, line);
                if (pr->count_type == PLY_F32 || pr->count_type == PLY_F64)
                    return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: list count type must be an integer type", f->path,
                                     line);
                snprintf(pr->name, sizeof pr->name, "%s", w[4]);
            } else {
                if (n != 3)
                    return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: expected 'property TYPE NAME'", f->path, line);
                pr->type = ply_parse_type(w[1]);
                pr->count_type = PLY_NONE;
                if (pr->type == PLY_NONE)
                    return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: unknown property type '%s'", f->path, line, w[1]);
                snprintf(pr->name, sizeof pr->name, "%s", w[2]);
            }
            el->num_props++;
            continue;
        }
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: unknown header line '%s'", f->path, line, w[0]);
    }
}

/* ---- value reading ------------------------------------------------------ */

typedef struct ply_cursor {
    const ply_file *f;
    size_t off;    /* binary: byte offset; ascii: offset too */
    uint32_t line; /* ascii */
    const char *el_name;
    uint64_t record;
    uint64_t count;
} ply_cursor;

static sgrt_status ply_truncated(ply_cursor *c)
{
    if (c->f->ascii)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: file ends in element '%s' record %llu (header declares %llu)",
                         c->f->path, c->line, c->el_name, (unsigned long long)c->record,
                         (unsigned long long)c->count);
    return sgrt_fail(SGRT_ERR_PARSE,
                     "%s: byte offset %zu: file truncated in element '%s' record %llu (header declares %llu)",
                     c->f->path, c->off, c->el_name, (unsigned long long)c->record, (unsigned long long)c->count);
}

/* One binary value of type T (n little-endian bytes, read as the host
 * stores T: x86 and ARM hosts are little endian) as a double. */
#define PLY_BIN(T, n)                                                                                                  \
    {                                                                                                                  \
        T v;                                                                                                           \
        memcpy(&v, b, n);                                                                                              \
        return (double)v;                                                                                              \
    }

static double ply_get_bin(const unsigned char *b, ply_type t)
{
    switch (t) {
    case PLY_I8: return (double)(int8_t)b[0];
    case PLY_U8: return (double)b[0];
    case PLY_I16: PLY_BIN(int16_t, 2)
    case PLY_U16: PLY_BIN(uint16_t, 2)
    case PLY_I32: PLY_BIN(int32_t, 4)
    case PLY_U32: PLY_BIN(uint32_t, 4)
    case PLY_F32: PLY_BIN(float, 4)
    case PLY_F64: PLY_BIN(double, 8)
    default: return 0.0;
    }
}
#undef PLY_BIN

/* Read one value of type t at the cursor (binary or ascii). Values come as
 * doubles: exact for every integer type and for both float types. */
static sgrt_status ply_read(ply_cursor *c, ply_type t, double *out)
{
    const ply_file *f = c->f;
    if (!f->ascii) {
        size_t sz = ply_size[t];
        if (f->len - c->off < sz)
            return ply_truncated(c);
        *out = ply_get_bin((const unsigned char *)f->buf + c->off, t);
        c->off += sz;
        return SGRT_OK;
    }
    const char *p = f->buf + c->off, *end = f->buf + f->len;
    for (;;) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r'))
            p++;
        if (p < end && *p == '\n') {
            c->line++;
            p++;
            continue;
        }
        break;
    }
    c->off = (size_t)(p - f->buf);
    if (p >= end)
        return ply_truncated(c);
    const char *start = p;
    if (t == PLY_F32 || t == PLY_F64) {
        float v;
        if (!sgrt_parse_float(&p, end, &v))
            goto bad;
        if (t == PLY_F64) {
            /* Doubles are narrowed to float anyway; float precision suffices. */
        }
        *out = v;
    } else {
        int64_t v;
        if (!sgrt_parse_int(&p, end, &v))
            goto bad;
        *out = (double)v;
    }
    if (p < end && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n')
        goto bad;
    c->off = (size_t)(p - f->buf);
    return SGRT_OK;
bad:;
    const char *e = start;
    while (e < end && *e != ' ' && *e != '\t' && *e != '\r' && *e != '\n' && e - start < 24)
        e++;
    unsigned char b0 = (unsigned char)*start;
    if (b0 < 0x20 || b0 >= 0x7f)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: invalid byte 0x%02x in element '%s'", f->path, c->line, b0,
                         c->el_name);
    return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: element '%s' record %llu: bad %s value '%.*s'", f->path, c->line,
                     c->el_name, (unsigned long long)c->record,
                     (t == PLY_F32 || t == PLY_F64) ? "float" : "integer", (int)(e - start), start);
}

static sgrt_status ply_skip_prop(ply_cursor *c, const ply_prop *pr)
{
    double v;
    sgrt_status st;
    if (pr->count_type == PLY_NONE) {
        if (!c->f->ascii) {
            if (c->f->len - c->off < ply_size[pr->type])
                return ply_truncated(c);
            c->off += ply_size[pr->type];
            return SGRT_OK;
        }
        return ply_read(c, pr->type, &v);
    }
    if ((st = ply_read(c, pr->count_type, &v)) != SGRT_OK)
        return st;
    if (v < 0)
        return sgrt_fail(SGRT_ERR_PARSE, "%s: element '%s' record %llu: negative list count", c->f->path,
                         c->el_name, (unsigned long long)c->record);
    uint64_t n = (uint64_t)v;
    if (!c->f->ascii) {
        if ((c->f->len - c->off) / ply_size[pr->type] < n)
            return ply_truncated(c);
        c->off += (size_t)n * ply_size[pr->type];
        return SGRT_OK;
    }
    for (uint64_t i = 0; i < n; i++)
        if ((st = ply_read(c, pr->type, &v)) != SGRT_OK)
            return st;
    return SGRT_OK;
}

/* Where a value was (offset and line saved before reading it), for messages. */
typedef struct ply_mark {
    size_t off;
    uint32_t line;
} ply_mark;

static ply_mark ply_mark_at(const ply_cursor *c)
{
    ply_mark m = {c->off, c->line};
    if (c->f->ascii) {
        /* Skip blanks so that the line is the value's own line. */
        const char *p = c->f->buf + m.off, *end = c->f->buf + c->f->len;
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) {
            if (*p == '\n')
                m.line++;
            p++;
        }
        m.off = (size_t)(p - c->f->buf);
    }
    return m;
}

static void ply_where(const ply_cursor *c, ply_mark m, char *out, size_t cap)
{
    if (c->f->ascii)
        snprintf(out, cap, "%s:%u", c->f->path, m.line);
    else
        snprintf(out, cap, "%s: byte offset %zu", c->f->path, m.off);
}

static sgrt_status ply_vertices(sgrt_scene *s, ply_cursor *c, const ply_element *el)
{
    int ix[3] = {-1, -1, -1};
    for (uint32_t i = 0; i < el->num_props; i++) {
        const ply_prop *pr = &el->props[i];
        for (int a = 0; a < 3; a++)
            if (pr->count_type == PLY_NONE && pr->name[0] == "xyz"[a] && pr->name[1] == '\0')
                ix[a] = (int)i;
    }
    for (int a = 0; a < 3; a++) {
        if (ix[a] < 0)
            return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: element vertex has no scalar property '%c'", c->f->path,
                             el->header_line, "xyz"[a]);
        ply_type t = el->props[ix[a]].type;
        if (t != PLY_F32 && t != PLY_F64)
            return sgrt_fail(SGRT_ERR_UNSUPPORTED, "%s:%u: vertex property '%c' must be float or double",
                             c->f->path, el->header_line, "xyz"[a]);
    }
    if (el->count >= UINT32_MAX)
        return sgrt_fail(SGRT_ERR_LIMIT, "%s:%u: %llu vertices exceed the limit", c->f->path, el->header_line,
                         (unsigned long long)el->count);
    /* Cheap sanity bound before allocating: every record takes bytes. */
    size_t remaining = c->f->len - c->off;
    if (el->count > remaining) {
        c->record = 0;
        return ply_truncated(c);
    }
    s->vertices = sgrt_malloc((size_t)el->count * 3 * sizeof(float) + 1, "vertices");
    if (!s->vertices)
        return SGRT_ERR_OUT_OF_MEMORY;
    s->num_vertices = (uint32_t)el->count;
    for (uint64_t r = 0; r < el->count; r++) {
        c->record = r;
        for (uint32_t i = 0; i < el->num_props; i++) {
            const ply_prop *pr = &el->props[i];
            int axis = (int)i == ix[0] ? 0 : (int)i == ix[1] ? 1 : (int)i == ix[2] ? 2 : -1;
            sgrt_status st;
            if (axis < 0) {
                if ((st = ply_skip_prop(c, pr)) != SGRT_OK)
                    return st;
                continue;
            }
            size_t off0 = c->off;
            uint32_t line0 = c->line;
            double v;
            if ((st = ply_read(c, pr->type, &v)) != SGRT_OK)
                return st;
            float fv = (float)v;
            if (!isfinite(fv)) {
                char where[600];
                c->off = off0;
                c->line = line0;
                ply_where(c, ply_mark_at(c), where, sizeof where);
                return sgrt_fail(SGRT_ERR_PARSE, "%s: vertex %llu: coordinate %c is not finite (%g)", where,
                                 (unsigned long long)r, "xyz"[axis], v);
            }
            s->vertices[3 * (size_t)r + (size_t)axis] = fv;
        }
    }
    return SGRT_OK;
}

static sgrt_status ply_faces(sgrt_scene *s, ply_cursor *c, const ply_element *el, uint64_t num_vertices)
{
    int li = -1;
    for (uint32_t i = 0; i < el->num_props; i++) {
        const ply_prop *pr = &el->props[i];
        if (pr->count_type != PLY_NONE &&
            (strcmp(pr->name, "vertex_indices") == 0 || strcmp(pr->name, "vertex_index") == 0))
            li = (int)i;
    }
    if (li < 0)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: element face has no list property vertex_indices", c->f->path,
                         el->header_line);
    if (el->props[li].type == PLY_F32 || el->props[li].type == PLY_F64)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: vertex_indices must have an integer type", c->f->path,
                         el->header_line);
    if (el->count > c->f->len - c->off) {
        c->record = 0;
        return ply_truncated(c);
    }
    size_t tcap = (size_t)el->count + 16;
    size_t c3 = 0, c1 = 0;
    if (!sgrt_grow((void **)&s->indices, &c3, tcap * 3, sizeof(uint32_t), "triangle indices") ||
        !sgrt_grow((void **)&s->tri_material, &c1, c3 / 3, sizeof(uint32_t), "triangle materials"))
        return SGRT_ERR_OUT_OF_MEMORY;
    tcap = c3 / 3;
    uint32_t poly_small[64];
    uint32_t *poly = poly_small;
    size_t pcap = 64;
    sgrt_status st = SGRT_OK;
    for (uint64_t r = 0; r < el->count && st == SGRT_OK; r++) {
        c->record = r;
        for (uint32_t i = 0; i < el->num_props && st == SGRT_OK; i++) {
            const ply_prop *pr = &el->props[i];
            if ((int)i != li) {
                st = ply_skip_prop(c, pr);
                continue;
            }
            char where[600];
            ply_mark m0 = {c->off, c->line};
            double cv;
            if ((st = ply_read(c, pr->count_type, &cv)) != SGRT_OK)
                break;
            if (cv < 3) {
                c->off = m0.off;
                c->line = m0.line;
                ply_where(c, ply_mark_at(c), where, sizeof where);
                st = sgrt_fail(SGRT_ERR_PARSE, "%s: face %llu has %g vertices (at least 3 needed)", where,
                               (unsigned long long)r, cv);
                break;
            }
            /* Every index takes at least one byte (binary: its size), so a
             * count beyond the rest of the file is a truncated file, not an
             * allocation of up to 16 GiB (found by tests/fuzz/fuzz_ply). */
            if (cv > (double)((c->f->len - c->off) / (c->f->ascii ? 1u : ply_size[pr->type]))) {
                st = ply_truncated(c);
                break;
            }
            size_t n = (size_t)cv;
            if (n > pcap) {
                uint32_t *np = sgrt_malloc(n * sizeof *np, "polygon");
                if (!np) {
                    st = SGRT_ERR_OUT_OF_MEMORY;
                    break;
                }
                if (poly != poly_small)
                    free(poly);
                poly = np;
                pcap = n;
            }
            for (size_t k = 0; k < n; k++) {
                ply_mark mk = {c->off, c->line};
                double v;
                if ((st = ply_read(c, pr->type, &v)) != SGRT_OK)
                    break;
                if (v < 0 || v >= (double)num_vertices) {
                    c->off = mk.off;
                    c->line = mk.line;
                    ply_where(c, ply_mark_at(c), where, sizeof where);
                    st = sgrt_fail(SGRT_ERR_PARSE, "%s: face %llu: vertex index %.0f out of range (%llu vertices)",
                                   where, (unsigned long long)r, v, (unsigned long long)num_vertices);
                    break;
                }
                poly[k] = (uint32_t)v;
            }
            if (st != SGRT_OK)
                break;
            size_t add = n - 2;
            if ((uint64_t)s->num_triangles + add > UINT32_MAX) {
                st = sgrt_fail(SGRT_ERR_LIMIT, "%s: face %llu: more than %u triangles", c->f->path,
                               (unsigned long long)r, UINT32_MAX);
                break;
            }
            size_t need = (size_t)s->num_triangles + add;
            if (need > tcap) {
                c3 = tcap * 3;
                c1 = tcap;
                if (!sgrt_grow((void **)&s->indices, &c3, need * 3, sizeof(uint32_t), "triangle indices") ||
                    !sgrt_grow((void **)&s->tri_material, &c1, c3 / 3, sizeof(uint32_t), "triangle materials")) {
                    st = SGRT_ERR_OUT_OF_MEMORY;
                    break;
                }
                tcap = c3 / 3;
            }
            uint32_t *ix = &s->indices[3 * (size_t)s->num_triangles];
            for (size_t k = 1; k + 1 < n; k++) {
                *ix++ = poly[0];
                *ix++ = poly[k];
                *ix++ = poly[k + 1];
                s->tri_material[s->num_triangles++] = 0;
            }
        }
    }
    if (poly != poly_small)
        free(poly);
    return st;
}

static sgrt_status parse_ply(sgrt_scene *s, const char *path, const char *buf, size_t len)
{
    sgrt_status st = SGRT_OK;
    ply_file *f = sgrt_calloc(1, sizeof *f, "PLY header");
    if (!f)
        return SGRT_ERR_OUT_OF_MEMORY;
    f->path = path;
    f->buf = buf;
    f->len = len;
    if (len < 3 || memcmp(buf, "ply", 3) != 0) {
        st = sgrt_fail(SGRT_ERR_PARSE, "%s: byte offset 0: not a PLY file (wrong magic, expected 'ply')", path);
        goto done;
    }
    if ((st = ply_header(f)) != SGRT_OK)
        goto done;
    const ply_element *vel = NULL, *fel = NULL;
    for (uint32_t i = 0; i < f->num_elements; i++) {
        if (strcmp(f->el[i].name, "vertex") == 0 && !vel)
            vel = &f->el[i];
        else if (strcmp(f->el[i].name, "face") == 0 && !fel)
            fel = &f->el[i];
    }
    if (!vel) {
        st = sgrt_fail(SGRT_ERR_PARSE, "%s: no vertex element in the header", path);
        goto done;
    }
    ply_cursor c = {f, f->data, f->data_line, "", 0, 0};
    for (uint32_t i = 0; i < f->num_elements && st == SGRT_OK; i++) {
        const ply_element *el = &f->el[i];
        c.el_name = el->name;
        c.count = el->count;
        c.record = 0;
        if (el == vel) {
            st = ply_vertices(s, &c, el);
        } else if (el == fel) {
            st = ply_faces(s, &c, el, vel->count);
        } else {
            for (uint64_t r = 0; r < el->count && st == SGRT_OK; r++) {
                c.record = r;
                for (uint32_t k = 0; k < el->num_props && st == SGRT_OK; k++)
                    st = ply_skip_prop(&c, &el->props[k]);
            }
        }
    }
done:
    free(f);
    return st;
}

sgrt_status sgrt_load_ply(sgrt_scene *s, const char *path)
{
    return sgrt_load_with(s, path, parse_ply);
}
