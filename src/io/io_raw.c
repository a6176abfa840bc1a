/* This file is part of volbake; see vb.h for version/license details */
/* The .raw container (SPEC §5): OUT.raw holds the packed texels (x fastest, then y,
 * then z, little-endian) and OUT.json describes them.  Each is written atomically
 * (temporary + rename), the .raw first, then the .json.  Two renames are not one: an
 * interruption between them (a signal, SIGKILL, a full disk, a crash) leaves a new .raw
 * next to the old .json.  So the .json records the .raw's size and CRC-32 ("raw_size",
 * "raw_crc32"), and every reader checks them: a pair that does not match is invalid input
 * (exit 3, naming both files), never silently mixed texels, and the up-to-date check bakes
 * such an output again.  A .json without the two fields (hand-written, or older volbake)
 * is read without the check.  The reader
 * walks the .json's top-level object with the one JSON reader (json_read.h), skipping what it does
 * not need (the "report" object has keys of the same names, e.g. grid.dims). */
#include "../vb.h"
#include "io_internal.h"
#include "../core/settings.h"
#include "json_read.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

void vb_raw_json_path(const char* raw_path, char* buf, size_t buf_size)
{
    size_t n = strlen(raw_path);
    const char* base = strrchr(raw_path, '/');
    base = base ? base + 1 : raw_path;
    /* OUT.raw -> OUT.json; any other name gets .json appended */
    size_t stem = n;
    if (n >= 4 && raw_path + n - 4 > base) {
        const char* e = raw_path + n - 4;
        if (e[0] == '.' && (e[1] | 0x20) == 'r' && (e[2] | 0x20) == 'a' && (e[3] | 0x20) == 'w')
            stem = n - 4;
    }
    snprintf(buf, buf_size, "%.*s.json", (int)stem, raw_path);
}

/* ------------------------------------------------------------------ CRC-32
 * The CRC-32 of zlib, gzip and PNG (reflected polynomial 0xEDB88320; Python's
 * zlib.crc32), slice-by-8: about 2 GB/s, so a pair check costs little beside the read. */

static uint32_t g_crc[8][256];
static pthread_once_t g_crc_once = PTHREAD_ONCE_INIT;

static void crc_tables(void)
{
    for (uint32_t i = 0; i < 256; ++i) {
        uint32_t c = i;
        for (int k = 0; k < 8; ++k)
            c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        g_crc[0][i] = c;
    }
    for (int t = 1; t < 8; ++t)
        for (int i = 0; i < 256; ++i)
            g_crc[t][i] = (g_crc[t - 1][i] >> 8) ^ g_crc[0][g_crc[t - 1][i] & 0xff];
}

static uint32_t crc32_update(uint32_t crc, const uint8_t* p, size_t n)
{
    pthread_once(&g_crc_once, crc_tables);
    uint32_t c = ~crc;
    for (; n >= 8; p += 8, n -= 8) {
        uint32_t a = c ^ ((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
        c = g_crc[7][a & 0xff] ^ g_crc[6][(a >> 8) & 0xff] ^ g_crc[5][(a >> 16) & 0xff] ^ g_crc[4][a >> 24] ^
            g_crc[3][p[4]] ^ g_crc[2][p[5]] ^ g_crc[1][p[6]] ^ g_crc[0][p[7]];
    }
    while (n--)
        c = g_crc[0][(c ^ *p++) & 0xff] ^ (c >> 8);
    return ~c;
}

/* ------------------------------------------------------------------ write */

static void put_numbers(vb_sb* t, const double* v, int count)
{
    vb_sb_bytes(t, "[", 1);
    for (int i = 0; i < count; ++i) {
        char b[40];
        if (isfinite(v[i]))
            snprintf(b, sizeof(b), "%s%.17g", i ? ", " : "", v[i]);
        else /* JSON has no inf/nan; a texture transform is always finite anyway */
            snprintf(b, sizeof(b), "%snull", i ? ", " : "");
        vb_sb_printf(t, "%s", b);
    }
    vb_sb_bytes(t, "]", 1);
}

/* The .json text for tex with its .raw's CRC-32 (NULL out of memory). */
static char* raw_json_text(const char* path, const vb_texture* tex, uint32_t crc, const char* report_json, size_t* len)
{
    const vb_format_info* info = vb_format_get(tex->format);
    const char* base = strrchr(path, '/');
    base = base ? base + 1 : path;
    double i2w[16];
    vb_affine_to_mat4(&tex->index_to_world, i2w);
    vb_sb t = {0};
    vb_sb_printf(&t, "{\n  \"raw\": ");
    vb_sb_json_string(&t, base);
    vb_sb_printf(
        &t,
        ",\n  \"raw_size\": %llu,\n  \"raw_crc32\": \"%08x\",\n  \"dims\": [%u, %u, %u],\n  \"format\": \"%s\",\n  \"vk_format\": %u,\n"
        "  \"vk_format_name\": \"%s\",\n  \"bytes\": %u,\n  \"layout\": \"x fastest, then y, then z; little-endian\",\n"
        "  \"index_min\": [%d, %d, %d],\n  \"world_to_texture\": ",
        (unsigned long long)tex->data_bytes, (unsigned)crc, tex->dims[0], tex->dims[1], tex->dims[2], info->name,
        info->vk_format, info->vk_name, info->bytes, (int)tex->index_min[0], (int)tex->index_min[1],
        (int)tex->index_min[2]);
    put_numbers(&t, tex->world_to_texture, 16);
    vb_sb_printf(&t, "%s", ",\n  \"index_to_world\": ");
    put_numbers(&t, i2w, 16);
    vb_sb_printf(&t, "%s", ",\n  \"report\": ");
    vb_sb_printf(&t, "%s", report_json && *report_json ? report_json : "{}");
    vb_sb_printf(&t, "%s", "\n}\n");
    if (t.failed) {
        vb_free(t.data);
        return NULL;
    }
    *len = t.len;
    return t.data;
}

/* the texels on their way out: through the CRC-32, into the .raw */
typedef struct raw_sink {
    vb_file_sink file;
    uint32_t crc;
} raw_sink;

static int write_raw_slab(void* user, const uint8_t* p, size_t n, vb_error* err)
{
    raw_sink* rs = (raw_sink*)user;
    rs->crc = crc32_update(rs->crc, p, n);
    return vb__file_sink_write(&rs->file, p, n, err);
}

static vb_result raw_write(const char* path, const vb_texture* tex, vb_texture_slabs* slabs, const char* report_json,
                           vb_error* err)
{
    const vb_format_info* info = tex ? vb_format_get(tex->format) : NULL;
    if (!info || (!tex->data && !slabs))
        return vb_error_set(err, VB_E_USAGE, "%s: no texture to write", path);
    size_t json_size = strlen(path) + 6;
    char* json_path = (char*)vb_malloc(json_size);
    vb_slab_reader s;
    if (!json_path || !vb__slab_reader_init(&s, tex, slabs)) {
        vb_free(json_path);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    vb_raw_json_path(path, json_path, json_size);

    /* Both temporaries are written before either is renamed, and the .json goes last:
     * a failure before the renames leaves the old pair; an interruption between them
     * leaves a new .raw with the old .json, which the recorded CRC-32 tells apart (see
     * the top of this file).  The texels stream through the CRC on their way out. */
    vb_output *raw_out = NULL, *json_out = NULL;
    vb_result r = vb_output_open(path, &raw_out, err);
    if (r == VB_OK)
        r = vb_output_open(json_path, &json_out, err);
    raw_sink rs = {{NULL, path, 0}, 0};
    if (r == VB_OK) {
        rs.file.f = vb_output_file(raw_out);
        r = vb__slab_reader_drain(&s, write_raw_slab, &rs, err);
    }
    const uint32_t crc = rs.crc;
    vb_free(s.buf);
    size_t len = 0;
    char* text = r == VB_OK ? raw_json_text(path, tex, crc, report_json, &len) : NULL;
    if (r == VB_OK && !text)
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    if (r == VB_OK && fwrite(text, 1, len, vb_output_file(json_out)) != len)
        r = vb_error_set(err, VB_E_IO, "%s: cannot write: %s", json_path, strerror(errno));
    vb_free(text);
    if (r != VB_OK) {
        vb_output_abort(raw_out);
        vb_output_abort(json_out);
    } else {
        r = vb_output_commit(raw_out, err);
        if (r != VB_OK)
            vb_output_abort(json_out);
        else if ((r = vb_output_commit(json_out, err)) != VB_OK)
            remove(path); /* a .raw without its .json is partial output */
    }
    vb_free(json_path);
    return r;
}

vb_result vb_raw_write(const char* path, const vb_texture* tex, const char* report_json, vb_error* err)
{
    return raw_write(path, tex, NULL, report_json, err);
}

vb_result vb_raw_write_slabs(const char* path, const vb_texture* plan, vb_texture_slabs* slabs, const char* report_json,
                             vb_error* err)
{
    return raw_write(path, plan, slabs, report_json, err);
}

/* ------------------------------------------------------------------ read */

/* The pair check's two fields from a .json's top level: *have is 0 when the .json records
 * no checksum (then there is nothing to check), -1 when the fields are malformed. */
typedef struct pair_record {
    int have;
    uint64_t size;
    uint32_t crc;
} pair_record;

static int parse_crc(const char* hex, uint32_t* crc)
{
    if (strlen(hex) != 8 || strspn(hex, "0123456789abcdefABCDEF") != 8)
        return 0;
    *crc = (uint32_t)strtoul(hex, NULL, 16);
    return 1;
}

static vb_result mismatch(vb_error* err, const char* raw_path, const char* json_path)
{
    return vb_error_set(err, VB_E_INPUT,
                        "%s: does not belong with %s (its size or CRC-32 is not the one the .json records: an "
                        "interrupted or mixed write; bake it again)",
                        raw_path, json_path);
}

/* Streams the .raw through the CRC (no copy in memory) and compares with the record. */
static vb_result verify_pair_file(const char* raw_path, const char* json_path, const pair_record* rec, vb_error* err)
{
    if (!rec->have)
        return VB_OK;
    if (rec->have < 0)
        return vb_error_set(err, VB_E_INPUT, "%s: \"raw_size\" or \"raw_crc32\" is malformed", json_path);
    FILE* f = NULL;
    vb_result opened = vb_file_open_regular(raw_path, &f, err); /* a FIFO must not block the check */
    if (opened != VB_OK)
        return opened;
    uint8_t* buf = (uint8_t*)vb_malloc((size_t)1 << 20);
    if (!buf) {
        fclose(f);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", raw_path);
    }
    uint32_t crc = 0;
    uint64_t total = 0;
    size_t got;
    while ((got = fread(buf, 1, (size_t)1 << 20, f)) > 0 && total <= rec->size) {
        crc = crc32_update(crc, buf, got);
        total += got;
    }
    int bad_read = ferror(f);
    fclose(f);
    vb_free(buf);
    if (bad_read)
        return vb_error_set(err, VB_E_IO, "%s: read error", raw_path);
    return total != rec->size || crc != rec->crc ? mismatch(err, raw_path, json_path) : VB_OK;
}

/* The "raw_size"/"raw_crc32" of a .json's text (top level only; "report" is skipped). */
static void find_pair_record(const uint8_t* json, size_t size, pair_record* rec)
{
    memset(rec, 0, sizeof(*rec));
    vb_json_reader sc;
    vb__json_init(&sc, json, size);
    int have_size = 0, have_crc = 0, ok = vb__json_eat(&sc, '{');
    while (ok && !vb__json_eat(&sc, '}')) {
        char key[64], hex[16];
        double v;
        ok = vb__json_string(&sc, key, sizeof(key), NULL) && vb__json_eat(&sc, ':');
        if (ok && !strcmp(key, "raw_size")) {
            have_size = vb__json_number(&sc, &v) && v >= 0 && v == floor(v) && v < 18446744073709551616.0 ? 1 : -1;
            rec->size = have_size > 0 ? (uint64_t)v : 0;
            ok = have_size > 0;
        } else if (ok && !strcmp(key, "raw_crc32")) {
            have_crc = vb__json_string(&sc, hex, sizeof(hex), NULL) && parse_crc(hex, &rec->crc) ? 1 : -1;
            ok = have_crc > 0;
        } else if (ok) {
            ok = vb__json_skip(&sc);
        }
        if (ok && !vb__json_eat(&sc, ',') && vb__json_peek(&sc) != '}')
            ok = 0;
    }
    rec->have = have_size < 0 || have_crc < 0 ? -1 : have_size && have_crc ? 1 : have_size || have_crc ? -1 : 0;
}

/* The sidecar OUT.json of OUT.raw, read whole (at most 64 MiB); *json_path_out (may be NULL)
 * gets its path, owned by the caller. */
static vb_result read_sidecar(const char* raw_path, char** json_path_out, uint8_t** json, size_t* size, vb_error* err)
{
    size_t n = strlen(raw_path) + 6;
    char* json_path = (char*)vb_malloc(n);
    if (!json_path)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", raw_path);
    vb_raw_json_path(raw_path, json_path, n);
    vb_result r = vb_file_read_all(json_path, (size_t)64 << 20, json, size, err);
    if (json_path_out && r == VB_OK)
        *json_path_out = json_path;
    else
        vb_free(json_path);
    return r;
}

vb_result vb_raw_verify_pair(const char* raw_path, vb_error* err)
{
    char* json_path = NULL;
    uint8_t* json = NULL;
    size_t size = 0;
    vb_result r = read_sidecar(raw_path, &json_path, &json, &size, err);
    if (r == VB_OK) {
        pair_record rec;
        find_pair_record(json, size, &rec);
        r = verify_pair_file(raw_path, json_path, &rec, err);
    }
    vb_free(json);
    vb_free(json_path);
    return r;
}

/* The report's "settings" object (its opening brace eaten): each setting table key as
 * its metadata key ("uv_origin" -> volbake.uvOrigin), as a .ktx2/.vdb holds it; one
 * already given (tangent, at the report's top level) is not given twice. */
static int read_settings(vb_json_reader* sc, vb_sb* lines)
{
    int ok = 1;
    while (ok && !vb__json_eat(sc, '}')) {
        char k[64], value[256];
        ok = vb__json_string(sc, k, sizeof(k), NULL) && vb__json_eat(sc, ':');
        const vb_setting* s = ok ? vb_setting_by_json_key(k) : NULL;
        if (ok && s && s->meta_key && vb__json_peek(sc) == '"') {
            ok = vb__json_string(sc, value, sizeof(value), NULL);
            for (char* c = value; ok && *c; ++c) /* one key=value a line */
                if ((unsigned char)*c < 0x20)
                    *c = '?';
            if (ok && !vb_kv_lookup(lines->data, s->meta_key, NULL, 0))
                vb_sb_printf(lines, "%s=%s\n", s->meta_key, value);
        } else if (ok) {
            ok = vb__json_skip(sc);
        }
        if (ok && !vb__json_eat(sc, ',') && vb__json_peek(sc) != '}')
            ok = 0;
    }
    return ok;
}

static vb_result read_report(const char* raw_path, char** kv_out, vb_error* err)
{
    *kv_out = NULL;
    uint8_t* json = NULL;
    size_t size = 0;
    vb_result r = read_sidecar(raw_path, NULL, &json, &size, err);
    if (r != VB_OK)
        return r;
    /* only the top-level "report" object's string fields are wanted; the rest is skipped */
    static const char* const fields[5] = {"generator", "options", "tangent", "inputs", "w_code"};
    static const char* const field_keys[5] = {"volbake.generator", "volbake.options", "volbake.tangent",
                                              "volbake.inputs", VB_W_CODE_KEY};
    vb_sb lines;
    memset(&lines, 0, sizeof(lines));
    vb_sb_printf(&lines, "%s", "");
    vb_json_reader sc;
    vb__json_init(&sc, json, size);
    int ok = vb__json_eat(&sc, '{');
    while (ok && !vb__json_eat(&sc, '}')) {
        char key[64];
        ok = vb__json_string(&sc, key, sizeof(key), NULL) && vb__json_eat(&sc, ':');
        if (ok && !strcmp(key, "report") && vb__json_eat(&sc, '{')) {
            while (ok && !vb__json_eat(&sc, '}')) {
                char k[64], value[1024];
                ok = vb__json_string(&sc, k, sizeof(k), NULL) && vb__json_eat(&sc, ':');
                int f = -1;
                for (int i = 0; i < 5 && ok; ++i)
                    if (!strcmp(k, fields[i]))
                        f = i;
                if (ok && f < 0 && !strcmp(k, "settings") && vb__json_eat(&sc, '{')) {
                    ok = read_settings(&sc, &lines);
                } else if (ok && f < 0 && !strcmp(k, "mesh_files") && vb__json_peek(&sc) == '"') {
                    char* list = vb__json_string_new(&sc); /* the bake's own list (issue 13) */
                    ok = list != NULL;
                    if (ok && strlen(list) < VB_MESH_FILES_MAX_VALUE && !strpbrk(list, "\n\r"))
                        vb_sb_printf(&lines, VB_MESH_FILES_KEY "=%s\n", list);
                    free(list);
                } else if (ok && f >= 0 && vb__json_peek(&sc) == '"') {
                    ok = vb__json_string(&sc, value, sizeof(value), NULL);
                    for (char* c = value; ok && *c; ++c) /* one key=value a line: \n, \t, ... as '?' */
                        if ((unsigned char)*c < 0x20)
                            *c = '?';
                    if (ok)
                        vb_sb_printf(&lines, "%s=%s\n", field_keys[f], value);
                } else if (ok) {
                    ok = vb__json_skip(&sc);
                }
                if (ok && !vb__json_eat(&sc, ',') && vb__json_peek(&sc) != '}')
                    ok = 0;
            }
            break;
        } else if (ok) {
            ok = vb__json_skip(&sc);
        }
        if (ok && !vb__json_eat(&sc, ',') && vb__json_peek(&sc) != '}')
            ok = 0;
    }
    vb_free(json);
    if (lines.failed)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", raw_path);
    *kv_out = lines.data; /* a report we cannot walk just gives fewer lines */
    return VB_OK;
}

vb_result vb_raw_read_report(const char* raw_path, char** kv_out, vb_error* err)
{
    *kv_out = NULL;
    vb_result r = vb_raw_verify_pair(raw_path, err); /* the keys of a mixed pair describe other texels */
    return r == VB_OK ? read_report(raw_path, kv_out, err) : r;
}

vb_result vb_raw_read_keys(const char* raw_path, char** kv_out, vb_error* err)
{
    return read_report(raw_path, kv_out, err);
}

static int is_integer_in(double v, double lo, double hi) { return v == floor(v) && v >= lo && v <= hi; }

vb_result vb_raw_read(const char* path, vb_texture** out, vb_error* err)
{
    *out = NULL;
    size_t json_size = strlen(path) + 6;
    char* json_path = (char*)vb_malloc(json_size);
    if (!json_path)
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    vb_raw_json_path(path, json_path, json_size);
    uint8_t* json = NULL;
    size_t json_bytes = 0;
    vb_result r = vb_file_read_all(json_path, (size_t)64 << 20, &json, &json_bytes, err);
    if (r == VB_OK) /* the limit every JSON read has (skip_value is bounded too) */
        r = vb_json_check_depth((const char*)json, json_bytes, json_path, err);
    if (r != VB_OK) {
        vb_free(json);
        vb_free(json_path);
        return r;
    }

    /* the top-level object: the fields we need, everything else skipped */
    vb_json_reader s;
    vb__json_init(&s, json, json_bytes);
    double dims[3], imin[3], w2t[16], i2w[16], bytes = 0, vk = -1;
    char format[32] = "";
    int have_dims = 0, have_imin = 0, have_w2t = 0, have_i2w = 0, have_bytes = 0, ok = vb__json_eat(&s, '{');
    if (ok && !vb__json_eat(&s, '}')) {
        do {
            char key[64];
            if (!vb__json_string(&s, key, sizeof(key), NULL) || !vb__json_eat(&s, ':')) {
                ok = 0;
                break;
            }
            if (!strcmp(key, "dims"))
                ok = have_dims = vb__json_numbers(&s, dims, 3);
            else if (!strcmp(key, "index_min"))
                ok = have_imin = vb__json_numbers(&s, imin, 3);
            else if (!strcmp(key, "world_to_texture"))
                ok = have_w2t = vb__json_numbers(&s, w2t, 16);
            else if (!strcmp(key, "index_to_world"))
                ok = have_i2w = vb__json_numbers(&s, i2w, 16);
            else if (!strcmp(key, "bytes"))
                ok = have_bytes = vb__json_number(&s, &bytes);
            else if (!strcmp(key, "vk_format"))
                ok = vb__json_number(&s, &vk);
            else if (!strcmp(key, "format"))
                ok = vb__json_string(&s, format, sizeof(format), NULL);
            else
                ok = vb__json_skip(&s);
        } while (ok && vb__json_eat(&s, ','));
        ok = ok && vb__json_eat(&s, '}');
    }
    pair_record rec;
    find_pair_record(json, json_bytes, &rec);
    vb_free(json);

    vb_format f = vb_format_parse(format);
    const vb_format_info* info = vb_format_get(f);
    const char* bad = NULL;
    if (!ok)
        bad = "not a JSON object with volbake's fields";
    else if (!have_dims || !is_integer_in(dims[0], 1, UINT32_MAX) || !is_integer_in(dims[1], 1, UINT32_MAX) ||
             !is_integer_in(dims[2], 1, UINT32_MAX))
        bad = "\"dims\" is not 3 positive integers";
    else if (!info)
        bad = "\"format\" is not rgba8, rgb10a2, rgba16f, rgba32f or rgba8u";
    else if (!have_bytes || bytes != info->bytes || (vk != -1 && vk != info->vk_format))
        bad = "\"bytes\" or \"vk_format\" does not match \"format\"";
    else if (have_imin &&
             !(is_integer_in(imin[0], INT32_MIN, INT32_MAX) && is_integer_in(imin[1], INT32_MIN, INT32_MAX) &&
               is_integer_in(imin[2], INT32_MIN, INT32_MAX)))
        bad = "\"index_min\" is not 3 integers";
    if (bad) {
        vb_error_set(err, VB_E_INPUT, "%s: %s", json_path, bad);
        vb_free(json_path);
        return VB_E_INPUT;
    }

    vb_texture* tex = (vb_texture*)vb_calloc(1, sizeof(vb_texture));
    if (!tex) {
        vb_free(json_path);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    tex->format = f;
    for (int a = 0; a < 3; ++a) {
        tex->dims[a] = (uint32_t)dims[a];
        tex->index_min[a] = have_imin ? (int32_t)imin[a] : 0;
    }
    /* index_to_world: column-major 4x4 -> affine; absent: the identity */
    tex->index_to_world.a[0] = tex->index_to_world.a[4] = tex->index_to_world.a[8] = 1.0;
    if (have_i2w)
        for (int row = 0; row < 3; ++row) {
            for (int c = 0; c < 3; ++c)
                tex->index_to_world.a[3 * row + c] = i2w[4 * c + row];
            tex->index_to_world.b[row] = i2w[12 + row];
        }
    const char* bad_w2t = have_w2t ? vb_world_to_texture_problem(w2t) : NULL;
    if (bad_w2t) {
        vb_texture_free(tex);
        vb_error_set(err, VB_E_INPUT, "%s: \"world_to_texture\" %s", json_path, bad_w2t);
        vb_free(json_path);
        return VB_E_INPUT;
    }
    if (have_w2t)
        memcpy(tex->world_to_texture, w2t, sizeof(w2t));
    else if (!vb_world_to_texture(&tex->index_to_world, tex->index_min, tex->dims, tex->world_to_texture)) {
        vb_texture_free(tex);
        vb_error_set(err, VB_E_INPUT, "%s: \"index_to_world\" is not invertible", json_path);
        vb_free(json_path);
        return VB_E_INPUT;
    }

    uint64_t want = (uint64_t)tex->dims[0] * tex->dims[1];
    int too_big = tex->dims[2] > UINT64_MAX / info->bytes / want;
    want = too_big ? UINT64_MAX : want * tex->dims[2] * info->bytes;
    uint8_t* data = NULL;
    size_t size = 0;
    vb_error local = {VB_OK, {0}};
    /* the declared size against the memory budget before reading (SPEC §6 exit 5) */
    if (!too_big && want < SIZE_MAX && (r = vb_budget_check(want, path, "texture memory", err)) != VB_OK) {
        vb_free(json_path);
        vb_texture_free(tex);
        return r;
    }
    /* never read more than the .json promises (plus one byte, to see a longer file) */
    r = too_big || want >= SIZE_MAX ? VB_E_LIMIT : vb_file_read_all(path, (size_t)want + 1, &data, &size, &local);
    if (r == VB_E_LIMIT || (r == VB_OK && size != want)) {
        vb_error_set(err, VB_E_INPUT, "%s: size does not match %s: %u x %u x %u texels of %u bytes", path, json_path,
                     tex->dims[0], tex->dims[1], tex->dims[2], info->bytes);
        r = VB_E_INPUT;
    } else if (r != VB_OK) {
        vb_error_set(err, r, "%s", local.msg);
    } else if (rec.have < 0) {
        r = vb_error_set(err, VB_E_INPUT, "%s: \"raw_size\" or \"raw_crc32\" is malformed", json_path);
    } else if (rec.have && (size != rec.size || crc32_update(0, data, size) != rec.crc)) {
        r = mismatch(err, path, json_path);
    }
    vb_free(json_path);
    if (r != VB_OK) {
        vb_free(data);
        vb_texture_free(tex);
        return r;
    }
    tex->data = data;
    tex->data_bytes = size;
    *out = tex;
    return VB_OK;
}
