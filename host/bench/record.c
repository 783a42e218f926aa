/* record.c — one benchmark record (sgrt_bench_record) written as a row of
 * the table or as one JSON object through cJSON (docs/design.md §6 lists
 * the keys). The JSON file is an array with one record per line, streamed
 * as the records come, to a temporary that only a complete run renames
 * over the target (util/atomic_file.h). cJSON writes the structure, the
 * strings and the integers (exact: every count is far below 2^53); a real
 * is written as printf writes it at the precision the records have always
 * had (times to the microsecond or nanosecond, SAH figures to 9 significant
 * digits, parameters to 6), so the figures do not change with the writer. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <cjson/cJSON.h>

#include "bench/bench_internal.h"
#include "util/atomic_file.h"
#include "util/error.h"

static uint64_t memory_bytes(const sgrt_accel_info *a) { return a->bytes_nodes + a->bytes_indices + a->bytes_planes; }

void sgrt_bench_table_head(void *file, const sgrt_bench_record *r)
{
    FILE *f = file;
    fprintf(f, "# scene %s: %u triangles, %ux%u, checksum %016llx\n# device %s\n", r->scene, r->triangles, r->width,
            r->height, (unsigned long long)r->scene_checksum, r->device);
    fprintf(f, "%-10s %-8s %-7s %9s %10s %11s %9s %10s %10s %10s %9s\n", "accel", "mode", "kernel", "rays", "build_s",
            "mem_bytes", "B/tri", "median_ms", "min_ms", "max_ms", "Mrays/s");
}

void sgrt_bench_table_row(void *file, const sgrt_bench_record *r)
{
    FILE *f = file;
    const char *accel = sgrt_accel_type_name(r->accel.type);
    uint64_t mem = memory_bytes(&r->accel);
    double per_tri = r->triangles ? (double)mem / r->triangles : 0.0;
    if (r->have_timing)
        fprintf(f, "%-10s %-8s %-7s %9u %10.4f %11llu %9.2f %10.3f %10.3f %10.3f %9.3f\n", accel, r->mode, r->kernel,
                r->rays, r->build_s_median, (unsigned long long)mem, per_tri, r->timing.median * 1e3,
                r->timing.min * 1e3, r->timing.max * 1e3, r->mrays_per_s);
    else
        fprintf(f, "%-10s %-8s %-7s %9u %10.4f %11llu %9.2f %10s\n", accel, r->mode, r->kernel, r->rays,
                r->build_s_median, (unsigned long long)mem, per_tri, r->verdict);
    const sgrt_bench_counters *c = &r->counters;
    if (r->have_counters)
        fprintf(f, "           counters: pit %llu tin %llu tln %llu push %llu pop %llu stack %llu B node %llu B "
                   "exact %llu\n",
                (unsigned long long)c->pit, (unsigned long long)c->tin, (unsigned long long)c->tln,
                (unsigned long long)c->push, (unsigned long long)c->pop, (unsigned long long)c->stack_bytes,
                (unsigned long long)c->node_bytes, (unsigned long long)c->exact);
}

/* ---- JSON ---------------------------------------------------------------- */

/* Each add_* returns non-zero on success; a record is complete only if all are. */
static int add_uint(cJSON *o, const char *key, uint64_t v) { return cJSON_AddNumberToObject(o, key, (double)v) != NULL; }

/** v as printf's `fmt` prints it (a JSON number: the digits a figure is
 *  reported to, a fixed-point figure stays a real); null when not finite. */
static int add_real(cJSON *o, const char *key, double v, const char *fmt)
{
    char text[64];
    if (!isfinite(v))
        return cJSON_AddNullToObject(o, key) != NULL;
    snprintf(text, sizeof text, fmt, v);
    return cJSON_AddRawToObject(o, key, text) != NULL;
}

static int add_string(cJSON *o, const char *key, const char *v) { return cJSON_AddStringToObject(o, key, v) != NULL; }

static int add_params(cJSON *o, const sgrt_accel_params *p)
{
    cJSON *q = cJSON_AddObjectToObject(o, "params");
    return q && add_uint(q, "res", p->resolution) && add_uint(q, "depth", p->max_depth) &&
           add_uint(q, "leaf", p->leaf_size) && add_real(q, "cost_t", p->cost_traversal, "%g") &&
           add_real(q, "cost_i", p->cost_intersect, "%g") && add_real(q, "big", p->big_threshold, "%g") &&
           add_real(q, "split", p->split_budget, "%g") && add_uint(q, "threads", p->threads);
}

static int add_structure(cJSON *o, const sgrt_bench_record *r)
{
    const sgrt_accel_info *a = &r->accel;
    return add_real(o, "build_s_median", r->build_s_median, "%.6f") && add_uint(o, "builds", r->builds) &&
           add_uint(o, "mem_bytes", memory_bytes(a)) && add_uint(o, "bytes_nodes", a->bytes_nodes) &&
           add_uint(o, "bytes_indices", a->bytes_indices) && add_uint(o, "bytes_planes", a->bytes_planes) &&
           add_uint(o, "bytes_triangles", a->bytes_triangles) && add_uint(o, "bytes_order_host", a->bytes_order) &&
           add_uint(o, "nodes", a->num_nodes) && add_uint(o, "inner", a->num_inner) &&
           add_uint(o, "leaves", a->num_leaves) && add_uint(o, "max_depth", a->max_depth) &&
           add_uint(o, "references", a->num_references) && add_real(o, "surface_area", a->surface_area, "%.9g") &&
           add_real(o, "sah_cost", a->sah_cost, "%.9g");
}

static int add_timing(cJSON *o, const sgrt_bench_record *r)
{
    const sgrt_bench_timing *t = &r->timing;
    return add_uint(o, "runs", t->runs) && add_uint(o, "warmup", r->warmup) &&
           add_real(o, "kernel_s_median", t->median, "%.9f") && add_real(o, "kernel_s_min", t->min, "%.9f") &&
           add_real(o, "kernel_s_max", t->max, "%.9f") && add_real(o, "mrays_per_s", r->mrays_per_s, "%.6f");
}

static int add_counters(cJSON *o, const sgrt_bench_counters *c)
{
    return add_uint(o, "pit", c->pit) && add_uint(o, "tin", c->tin) && add_uint(o, "tln", c->tln) &&
           add_uint(o, "push", c->push) && add_uint(o, "pop", c->pop) && add_uint(o, "stack_bytes", c->stack_bytes) &&
           add_uint(o, "node_bytes", c->node_bytes) && add_uint(o, "exact", c->exact);
}

static const char *cache_name(sgrt_bench_cache c)
{
    return c == SGRT_BENCH_PROCESS_CACHE ? "process" : (c == SGRT_BENCH_DISK_CACHE ? "disk" : "none");
}

/** The record as a cJSON object, keys in their customary order; NULL when out of memory. */
static cJSON *record_json(const sgrt_bench_record *r)
{
    char checksum[17];
    snprintf(checksum, sizeof checksum, "%016llx", (unsigned long long)r->scene_checksum);
    cJSON *o = cJSON_CreateObject();
    int ok = o && add_string(o, "scene", r->scene) && add_string(o, "scene_checksum", checksum) &&
             add_uint(o, "triangles", r->triangles) && add_uint(o, "width", r->width) &&
             add_uint(o, "height", r->height) && add_string(o, "accel", sgrt_accel_type_name(r->accel.type)) &&
             add_string(o, "mode", r->mode) && add_string(o, "kernel", r->kernel) && add_uint(o, "rays", r->rays) &&
             add_string(o, "verdict", r->verdict) && add_uint(o, "checked_rays", r->checked_rays) &&
             add_params(o, &r->accel.params) && add_structure(o, r) && (!r->have_timing || add_timing(o, r)) &&
             (!r->have_counters || add_counters(o, &r->counters)) &&
             add_real(o, "kernel_build_s", r->kernel_build_s, "%.6f") &&
             add_string(o, "kernel_from_cache", cache_name(r->kernel_from_cache)) &&
             add_uint(o, "uploaded_bytes", r->uploaded_bytes) && cJSON_AddBoolToObject(o, "generic", r->generic) &&
             add_string(o, "build_options", r->build_options ? r->build_options : "") &&
             add_string(o, "device", r->device) && add_string(o, "date", r->date);
    if (!ok) {
        cJSON_Delete(o);
        return NULL;
    }
    return o;
}

struct sgrt_bench_json {
    sgrt_atomic_file file;
    uint32_t records; /**< written so far */
    sgrt_status failed; /**< a failed write: the file is not kept */
};

#define JSON_WHAT "the JSON records"

sgrt_status sgrt_bench_json_open(const char *path, sgrt_bench_json **out)
{
    if (!out || !path)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_bench_json_open: NULL path or out");
    *out = NULL;
    sgrt_bench_json *j = sgrt_calloc(1, sizeof *j, JSON_WHAT);
    if (!j)
        return SGRT_ERR_OUT_OF_MEMORY;
    sgrt_status st = sgrt_atomic_open(&j->file, path, JSON_WHAT);
    if (st != SGRT_OK) {
        free(j);
        return st;
    }
    fputs("[\n", j->file.f);
    *out = j;
    return SGRT_OK;
}

sgrt_status sgrt_bench_json_write(sgrt_bench_json *j, const sgrt_bench_record *r)
{
    if (!j || !r)
        return sgrt_fail(SGRT_ERR_INVALID_ARGUMENT, "sgrt_bench_json_write: NULL writer or record");
    cJSON *o = record_json(r);
    char *text = o ? cJSON_PrintUnformatted(o) : NULL;
    cJSON_Delete(o);
    if (!text) {
        j->failed = SGRT_ERR_OUT_OF_MEMORY;
        return sgrt_fail(SGRT_ERR_OUT_OF_MEMORY, "writing " JSON_WHAT ": out of memory for record %u", j->records + 1);
    }
    fprintf(j->file.f, "%s  %s", j->records ? ",\n" : "", text);
    cJSON_free(text);
    ++j->records;
    return SGRT_OK;
}

sgrt_status sgrt_bench_json_close(sgrt_bench_json *j, int keep)
{
    if (!j)
        return SGRT_OK;
    sgrt_status st = SGRT_OK;
    if (keep && j->failed)
        st = sgrt_fail(j->failed, "writing " JSON_WHAT ": a record was not written; the previous file is kept");
    if (keep && !j->failed)
        fputs("\n]\n", j->file.f);
    sgrt_status cst = sgrt_atomic_close(&j->file, keep && !j->failed, JSON_WHAT);
    free(j);
    return st != SGRT_OK ? st : cst;
}
