/* obj.c — Wavefront OBJ (.obj, .obj.gz) and MTL loading.
 *
 * The whole file is read into memory (gzip decompressed in big chunks) and
 * parsed line by line with a hand-written number parser. Supported: v (3 to
 * 7 numbers: x y z [w] or x y z r g b, extra ones ignored), vn and vt
 * (counted so that their indices can be checked, otherwise ignored), f in
 * every index form (v, v/vt, v//vn, v/vt/vn, negative relative indices),
 * polygons fan-triangulated as (v0, vi, vi+1) in file order, mtllib (relative
 * to the OBJ file), usemtl. o, g, s, l, p and the free-form geometry
 * statements are ignored. Every error names file:line. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/parse_util.h"
#include "scene/scene.h"
#include "scene/scene_internal.h"
#include "util/error.h"
#include "util/fault.h"

static inline int is_blank(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

static inline const char *skip_blank(const char *p, const char *e)
{
    while (p < e && is_blank(*p))
        p++;
    return p;
}

/* First byte in [p, e) that is a control character (not text), or NULL. */
static const char *find_control(const char *p, const char *e)
{
    for (; p < e; p++) {
        unsigned char c = (unsigned char)*p;
        if ((c < 0x20 && !is_blank((char)c) && c != '\r') || c == 0x7f)
            return p;
    }
    return NULL;
}

/* Trimmed rest of line copied into out; returns its length or -1 when too long. */
static int rest_of_line(const char *p, const char *e, char *out, size_t cap)
{
    p = skip_blank(p, e);
    while (e > p && (is_blank(e[-1]) || e[-1] == '\r'))
        e--;
    size_t n = (size_t)(e - p);
    if (n + 1 > cap)
        return -1;
    memcpy(out, p, n);
    out[n] = '\0';
    return (int)n;
}

static int keyword_is(const char *k, size_t n, const char *w)
{
    return strlen(w) == n && memcmp(k, w, n) == 0;
}

/* Statements of the OBJ specification that sgrt ignores. */
static int obj_ignored_keyword(const char *k, size_t n)
{
    static const char *const words[] = {"o",     "g",      "s",      "l",       "p",        "vp",
                                        "cstype", "deg",   "bmat",   "step",    "curv",     "curv2",
                                        "surf",  "parm",   "trim",   "hole",    "scrv",     "sp",
                                        "end",   "con",    "mg",     "bevel",   "c_interp", "d_interp",
                                        "lod",   "usemap", "maplib", "shadow_obj", "trace_obj", "ctech",
                                        "stech", "call",   "csh"};
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (keyword_is(k, n, words[i]))
            return 1;
    return 0;
}

/* ---- MTL ----------------------------------------------------------------- */

static sgrt_status mtl_color(const char *path, uint32_t line, const char *key, const char *p, const char *e,
                             float rgb[3])
{
    int n = 0;
    p = skip_blank(p, e);
    while (n < 3 && p < e && *p != '#') {
        float v;
        if (!sgrt_parse_float(&p, e, &v) || (p < e && !is_blank(*p) && *p != '\r' && *p != '#'))
            return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: %s: expected numbers", path, line, key);
        if (!isfinite(v))
            return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: %s: non-finite value", path, line, key);
        rgb[n++] = v;
        p = skip_blank(p, e);
    }
    if (n == 0)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: %s: expected 1 or 3 numbers", path, line, key);
    if (n == 1)
        rgb[1] = rgb[2] = rgb[0];
    else if (n == 2)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: %s: expected 1 or 3 numbers, got 2", path, line, key);
    if (p < e && *p != '#' && *p != '\r')
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: %s: unexpected text after 3 numbers", path, line, key);
    return SGRT_OK;
}

static sgrt_status parse_mtl(sgrt_scene *s, const char *path, const char *buf, size_t len)
{
    sgrt_status st = SGRT_OK;
    const char *p = buf, *end = buf + len;
    uint32_t line = 0;
    int64_t cur = -1; /* material being defined */
    while (p < end && st == SGRT_OK) {
        line++;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        const char *e = eol;
        const char *bad = find_control(p, e);
        if (bad) {
            st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u: invalid byte 0x%02x (not text)", path, line,
                           (unsigned)(unsigned char)*bad);
            break;
        }
        const char *q = skip_blank(p, e);
        p = eol + 1;
        if (q >= e || *q == '#' || *q == '\r')
            continue;
        const char *k = q;
        while (q < e && !is_blank(*q) && *q != '\r')
            q++;
        size_t kn = (size_t)(q - k);
        if (keyword_is(k, kn, "newmtl")) {
            char name[256];
            int n = rest_of_line(q, e, name, sizeof name);
            if (n <= 0) {
                st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u: newmtl: %s", path, line,
                               n == 0 ? "missing material name" : "material name too long");
                break;
            }
            if (n >= SGRT_MATERIAL_NAME_MAX) {
                st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u: newmtl: material name longer than %d bytes", path, line,
                               SGRT_MATERIAL_NAME_MAX - 1);
                break;
            }
            float kd[3] = {SGRT_DEFAULT_KD, SGRT_DEFAULT_KD, SGRT_DEFAULT_KD}, ke[3] = {0, 0, 0};
            uint32_t idx;
            st = sgrt_scene_add_material(s, name, kd, ke, 0, &idx);
            cur = idx;
            continue;
        }
        int is_kd = kn == 2 && (k[0] == 'K' || k[0] == 'k') && (k[1] == 'd' || k[1] == 'D');
        int is_ke = kn == 2 && (k[0] == 'K' || k[0] == 'k') && (k[1] == 'e' || k[1] == 'E');
        int is_ks = kn == 2 && (k[0] == 'K' || k[0] == 'k') && (k[1] == 's' || k[1] == 'S');
        int is_illum = keyword_is(k, kn, "illum");
        if (!is_kd && !is_ke && !is_ks && !is_illum)
            continue; /* Ka, Ns, Ni, d, Tr, Tf, map_*, ... are ignored */
        if (cur < 0) {
            st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u: %.*s before any newmtl", path, line, (int)kn, k);
            break;
        }
        sgrt_material *m = &s->materials[cur];
        if (is_illum) {
            const char *r = skip_blank(q, e);
            int64_t v;
            if (!sgrt_parse_int(&r, e, &v) || (skip_blank(r, e) < e && *skip_blank(r, e) != '#' &&
                                                 *skip_blank(r, e) != '\r')) {
                st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u: illum: expected an integer", path, line);
                break;
            }
            if (v == 3 || v == 5)
                m->flags.x |= SGRT_MATERIAL_MIRROR;
            else
                m->flags.x &= ~SGRT_MATERIAL_MIRROR;
            continue;
        }
        float rgb[3];
        st = mtl_color(path, line, is_kd ? "Kd" : is_ke ? "Ke" : "Ks", q, e, rgb);
        if (st != SGRT_OK)
            break;
        sgrt_float4 *dst = is_kd ? &m->kd : is_ke ? &m->ke : &m->ks;
        dst->x = rgb[0];
        dst->y = rgb[1];
        dst->z = rgb[2];
        dst->w = 0.0f;
    }
    return st;
}

sgrt_status sgrt_load_mtl(sgrt_scene *s, const char *path)
{
    return sgrt_load_with(s, path, parse_mtl);
}

/* ---- OBJ ----------------------------------------------------------------- */

typedef struct obj_state {
    sgrt_scene *s;
    const char *path;
    size_t vcap;   /* vertex capacity (vertices) */
    size_t tcap;   /* triangle capacity */
    uint64_t nvt, nvn;
    uint32_t mat;  /* current material */
    uint32_t *poly;
    size_t pcap;
} obj_state;

static sgrt_status obj_vertex(obj_state *o, uint32_t line, const char *p, const char *e)
{
    sgrt_scene *s = o->s;
    if (s->num_vertices == UINT32_MAX)
        return sgrt_fail(SGRT_ERR_LIMIT, "%s:%u: more than %u vertices", o->path, line, UINT32_MAX - 1);
    if (s->num_vertices >= o->vcap) {
        size_t cap3 = o->vcap * 3;
        if (!sgrt_grow((void **)&s->vertices, &cap3, ((size_t)s->num_vertices + 1) * 3, sizeof(float),
                       "vertices"))
            return SGRT_ERR_OUT_OF_MEMORY;
        o->vcap = cap3 / 3;
    }
    float *v = &s->vertices[3 * (size_t)s->num_vertices];
    int n = 0;
    for (;;) {
        p = skip_blank(p, e);
        if (p >= e || *p == '#' || *p == '\r')
            break;
        float x;
        const char *start = p;
        if (!sgrt_parse_float(&p, e, &x) || (p < e && !is_blank(*p) && *p != '\r' && *p != '#')) {
            const char *bad = find_control(start, e);
            if (bad)
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: invalid byte 0x%02x (not text)", o->path, line,
                                 (unsigned)(unsigned char)*bad);
            return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: v: bad number '%.*s'", o->path, line,
                             (int)(e - start > 20 ? 20 : e - start), start);
        }
        if (n < 3) {
            if (!isfinite(x))
                return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: v: coordinate %d is not finite ('%.*s')", o->path, line,
                                 n + 1, (int)(p - start), start);
            v[n] = x;
        }
        if (++n > 7)
            return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: v: more than 7 numbers", o->path, line);
    }
    if (n < 3)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: v: expected 3 coordinates, got %d", o->path, line, n);
    s->num_vertices++;
    return SGRT_OK;
}

/* One index of a face corner; count is the number of elements defined so
 * far. Returns 0-based index in *out, or an error. */
static sgrt_status obj_index(obj_state *o, uint32_t line, int64_t v, uint64_t count, const char *what,
                             uint32_t *out)
{
    if (v == 0)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: f: %s index 0 is invalid (OBJ indices start at 1)", o->path, line,
                         what);
    int64_t r = v > 0 ? v - 1 : (int64_t)count + v;
    if (r < 0 || (uint64_t)r >= count)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: f: %s index %lld out of range (%llu %ss defined)", o->path, line,
                         what, (long long)v, (unsigned long long)count, what);
    *out = (uint32_t)r;
    return SGRT_OK;
}

static sgrt_status obj_face(obj_state *o, uint32_t line, const char *p, const char *e)
{
    sgrt_scene *s = o->s;
    size_t n = 0;
    for (;;) {
        p = skip_blank(p, e);
        if (p >= e || *p == '#' || *p == '\r')
            break;
        const char *start = p;
        int64_t vi, ti, ni;
        uint32_t idx = 0, dummy = 0;
        if (!sgrt_parse_int(&p, e, &vi))
            goto bad;
        sgrt_status st = obj_index(o, line, vi, s->num_vertices, "vertex", &idx);
        if (st != SGRT_OK)
            return st;
        if (p < e && *p == '/') {
            p++;
            if (p < e && *p != '/') {
                if (!sgrt_parse_int(&p, e, &ti))
                    goto bad;
                if ((st = obj_index(o, line, ti, o->nvt, "texture coordinate", &dummy)) != SGRT_OK)
                    return st;
            }
            if (p < e && *p == '/') {
                p++;
                if (!sgrt_parse_int(&p, e, &ni))
                    goto bad;
                if ((st = obj_index(o, line, ni, o->nvn, "normal", &dummy)) != SGRT_OK)
                    return st;
            }
        }
        if (p < e && !is_blank(*p) && *p != '\r' && *p != '#')
            goto bad;
        if (n >= o->pcap && !sgrt_grow((void **)&o->poly, &o->pcap, n + 1, sizeof(uint32_t), "polygon"))
            return SGRT_ERR_OUT_OF_MEMORY;
        o->poly[n++] = idx;
        continue;
    bad:;
        const char *bc = find_control(start, e);
        if (bc)
            return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: invalid byte 0x%02x (not text)", o->path, line,
                             (unsigned)(unsigned char)*bc);
        const char *te = start;
        while (te < e && !is_blank(*te) && *te != '\r')
            te++;
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: f: malformed vertex reference '%.*s'", o->path, line,
                         (int)(te - start > 32 ? 32 : te - start), start);
    }
    if (n < 3)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: f: a face needs at least 3 vertices, got %zu", o->path, line, n);
    size_t add = n - 2;
    if ((uint64_t)s->num_triangles + add > UINT32_MAX)
        return sgrt_fail(SGRT_ERR_LIMIT, "%s:%u: more than %u triangles", o->path, line, UINT32_MAX);
    size_t need = (size_t)s->num_triangles + add;
    if (need > o->tcap) {
        size_t c3 = o->tcap * 3, c1 = o->tcap;
        if (!sgrt_grow((void **)&s->indices, &c3, need * 3, sizeof(uint32_t), "triangle indices"))
            return SGRT_ERR_OUT_OF_MEMORY;
        if (!sgrt_grow((void **)&s->tri_material, &c1, c3 / 3, sizeof(uint32_t), "triangle materials"))
            return SGRT_ERR_OUT_OF_MEMORY;
        o->tcap = c3 / 3;
    }
    uint32_t *ix = &s->indices[3 * (size_t)s->num_triangles];
    uint32_t *tm = &s->tri_material[s->num_triangles];
    for (size_t i = 1; i + 1 < n; i++) {
        *ix++ = o->poly[0];
        *ix++ = o->poly[i];
        *ix++ = o->poly[i + 1];
        *tm++ = o->mat;
    }
    s->num_triangles += (uint32_t)add;
    return SGRT_OK;
}

static sgrt_status obj_mtllib(obj_state *o, uint32_t line, const char *p, const char *e)
{
    char name[1024], full[2048], dir[1024];
    int n = rest_of_line(p, e, name, sizeof name);
    if (n <= 0)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: mtllib: %s", o->path, line,
                         n == 0 ? "missing file name" : "file name too long");
    if (name[0] == '/') {
        snprintf(full, sizeof full, "%s", name);
    } else {
        sgrt_path_dirname(o->path, dir, sizeof dir);
        snprintf(full, sizeof full, "%s/%s", dir, name);
    }
    sgrt_status st = sgrt_load_mtl(o->s, full);
    if (st != SGRT_OK)
        sgrt_error_prefix("%s:%u: mtllib %s", o->path, line, name);
    return st;
}

static sgrt_status obj_usemtl(obj_state *o, uint32_t line, const char *p, const char *e)
{
    char name[256];
    int n = rest_of_line(p, e, name, sizeof name);
    if (n <= 0)
        return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: usemtl: %s", o->path, line,
                         n == 0 ? "missing material name" : "material name too long");
    sgrt_scene *s = o->s;
    /* Search backwards: a later newmtl of the same name wins. */
    for (uint32_t m = s->num_materials; m-- > 1;) {
        if (strcmp(s->material_names[m], name) == 0) {
            o->mat = m;
            return SGRT_OK;
        }
    }
    return sgrt_fail(SGRT_ERR_PARSE, "%s:%u: usemtl: unknown material '%s' (%u defined by mtllib)", o->path, line,
                     name, s->num_materials - 1);
}

static sgrt_status parse_obj(sgrt_scene *s, const char *path, const char *buf, size_t len)
{
    sgrt_status st = SGRT_OK;
    obj_state o;
    memset(&o, 0, sizeof o);
    o.s = s;
    o.path = path;
    o.vcap = 0;
    /* Start with an estimate from the size: ~30 bytes per v line, about two
     * faces per vertex in closed meshes. Doubling handles the rest. */
    size_t est_v = len / 64 + 16;
    size_t c3 = 0;
    if (!sgrt_grow((void **)&s->vertices, &c3, est_v * 3, sizeof(float), "vertices"))
        return SGRT_ERR_OUT_OF_MEMORY;
    o.vcap = c3 / 3;
    const char *p = buf, *end = buf + len;
    uint32_t line = 0;
    while (p < end) {
        line++;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        const char *e = eol;
        const char *q = skip_blank(p, e);
        p = eol + 1;
        if (q >= e || *q == '\r')
            continue;
        char c0 = q[0];
        char c1 = q + 1 < e ? q[1] : '\0';
        if (c0 == 'v' && is_blank(c1)) {
            st = obj_vertex(&o, line, q + 2, e);
        } else if (c0 == 'f' && is_blank(c1)) {
            st = obj_face(&o, line, q + 2, e);
        } else if (c0 == '#') {
            continue;
        } else {
            const char *k = q;
            while (q < e && !is_blank(*q) && *q != '\r')
                q++;
            size_t kn = (size_t)(q - k);
            const char *bad = find_control(k, e);
            if (bad) {
                st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u: invalid byte 0x%02x (not text)", path, line,
                               (unsigned)(unsigned char)*bad);
            } else if (keyword_is(k, kn, "vn")) {
                o.nvn++;
            } else if (keyword_is(k, kn, "vt")) {
                o.nvt++;
            } else if (keyword_is(k, kn, "usemtl")) {
                st = obj_usemtl(&o, line, q, e);
            } else if (keyword_is(k, kn, "mtllib")) {
                st = obj_mtllib(&o, line, q, e);
            } else if (keyword_is(k, kn, "v")) {
                st = obj_vertex(&o, line, q, e);
            } else if (keyword_is(k, kn, "f") || keyword_is(k, kn, "fo")) {
                st = obj_face(&o, line, q, e);
            } else if (!obj_ignored_keyword(k, kn)) {
                int printable = 1;
                for (size_t i = 0; i < kn; i++)
                    if ((unsigned char)k[i] >= 0x80)
                        printable = 0;
                if (printable)
                    st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u: unknown statement '%.*s'", path, line,
                                   (int)(kn > 32 ? 32 : kn), k);
                else
                    st = sgrt_fail(SGRT_ERR_PARSE, "%s:%u: invalid bytes (not an OBJ statement)", path, line);
            }
        }
        if (st != SGRT_OK)
            break;
    }
    free(o.poly);
    if (st != SGRT_OK)
        return st;
    /* Trim to size. */
    if (s->num_vertices) {
        float *v = sgrt_fault_realloc(s->vertices, (size_t)s->num_vertices * 3 * sizeof(float));
        if (v)
            s->vertices = v;
    }
    if (s->num_triangles) {
        uint32_t *i = sgrt_fault_realloc(s->indices, (size_t)s->num_triangles * 3 * sizeof(uint32_t));
        if (i)
            s->indices = i;
        uint32_t *m = sgrt_fault_realloc(s->tri_material, (size_t)s->num_triangles * sizeof(uint32_t));
        if (m)
            s->tri_material = m;
    }
    return SGRT_OK;
}

sgrt_status sgrt_load_obj(sgrt_scene *s, const char *path)
{
    return sgrt_load_with(s, path, parse_obj);
}
