/* This file is part of volbake; see vb.h for version/license details */
/* Mesh readers and writer (SPEC §3.2): glTF scene space, the checked accessor path, URI
 * confinement, primitive selection, OBJ, and the .gltf writer's round trip. */
#define _POSIX_C_SOURCE 200809L
#include "unit.h"

#include <sys/stat.h>
#include <unistd.h>

/* ------------------------------------------------------------------ helpers */

typedef struct blob {
    uint8_t d[2048];
    size_t n;
} blob;

static void put_f32(blob* b, float f)
{
    memcpy(b->d + b->n, &f, 4);
    b->n += 4;
}
static void put_u16(blob* b, uint16_t v)
{
    b->d[b->n++] = (uint8_t)v;
    b->d[b->n++] = (uint8_t)(v >> 8);
}
static void put_u8(blob* b, uint8_t v) { b->d[b->n++] = v; }
static void pad4(blob* b)
{
    while (b->n % 4)
        b->d[b->n++] = 0;
}

static char* base64(const uint8_t* p, size_t n)
{
    static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char* out = malloc(4 * ((n + 2) / 3) + 1);
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)p[i] << 16 | (i + 1 < n ? (uint32_t)p[i + 1] << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
        out[o++] = tab[v >> 18];
        out[o++] = tab[(v >> 12) & 63];
        out[o++] = i + 1 < n ? tab[(v >> 6) & 63] : '=';
        out[o++] = i + 2 < n ? tab[v & 63] : '=';
    }
    out[o] = 0;
    return out;
}

/* A .gltf with one data-URI buffer holding b, followed by the JSON members in body. */
static char* make_gltf(const blob* b, const char* body)
{
    char* b64 = base64(b->d, b->n);
    size_t len = strlen(b64) + strlen(body) + 256;
    char* s = malloc(len);
    snprintf(s, len,
             "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":%zu,"
             "\"uri\":\"data:application/octet-stream;base64,%s\"}],%s}",
             b->n, b64, body);
    free(b64);
    return s;
}

static vb_result read_text(const char* text, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                           vb_error* err)
{
    return vb_gltf_read_memory(text, strlen(text), "test.gltf", NULL, opt, out, info, err);
}

/* Reads text expecting failure with code; the message must contain needle. */
static void expect_error(const char* text, const vb_mesh_read_options* opt, const char* base_dir, vb_result code,
                         const char* needle)
{
    vb_mesh* m = (vb_mesh*)1;
    vb_error err;
    memset(&err, 0, sizeof(err));
    vb_result rc = vb_gltf_read_memory(text, strlen(text), "test.gltf", base_dir, opt, &m, NULL, &err);
    if (rc != code || !strstr(err.msg, needle) || strncmp(err.msg, "test.gltf: ", 11) != 0)
        print_error("got %d \"%s\", expected %d with \"%s\"\n", rc, err.msg, code, needle);
    assert_int_equal(rc, code);
    assert_non_null(strstr(err.msg, needle));
    assert_null(m);
}

/* Three float VEC3 positions (36 bytes) + u16 indices 0 1 2 (pad to 44): the smallest mesh. */
static blob triangle_blob(float nan_at_x0)
{
    blob b = {{0}, 0};
    const float p[9] = {nan_at_x0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (int i = 0; i < 9; ++i)
        put_f32(&b, p[i]);
    put_u16(&b, 0);
    put_u16(&b, 1);
    put_u16(&b, 2);
    pad4(&b);
    return b;
}

static const char triangle_body[] =
    "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}],"
    "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
    "{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
    "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
    "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0";

static char* tmp_path(const char* name)
{
    static char buf[8][1024];
    static int next;
    char* p = buf[next++ & 7];
    snprintf(p, sizeof(buf[0]), "%s/%s", unit_tmpdir(), name);
    return p;
}

static void write_file(const char* path, const void* data, size_t n)
{
    FILE* f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    fclose(f);
}

static uint8_t* slurp(const char* path, size_t* n)
{
    FILE* f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    *n = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t* d = malloc(*n + 1);
    assert_int_equal(fread(d, 1, *n, f), *n);
    fclose(f);
    return d;
}

/* ------------------------------------------------------------------ glTF writer round trip */

static void test_write_read_round_trip(void** state)
{
    (void)state;
    vb_mesh* m = NULL;
    /* two primitives sharing vertices 2 and 3 */
    assert_int_equal(vb_mesh_create(6, 4, 2, 1, 1, &m, NULL), VB_OK);
    for (size_t v = 0; v < 6; ++v) {
        m->positions[3 * v] = 0.1f * (float)v;
        m->positions[3 * v + 1] = (float)(v % 2) - 1.0f / 3.0f;
        m->positions[3 * v + 2] = -7.25f + (float)v * 1e-3f;
        m->normals[3 * v + 2] = 1.0f;
        m->texcoords[2 * v] = (float)v / 7.0f;
        m->texcoords[2 * v + 1] = 1.0f - (float)v / 9.0f;
        m->tangents[4 * v] = 1.0f;
        m->tangents[4 * v + 3] = v < 3 ? 1.0f : -1.0f;
    }
    const uint32_t idx[12] = {0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5};
    memcpy(m->indices, idx, sizeof(idx));
    m->primitives[0] = (vb_primitive){0, 2, 0, 0, 0, VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED, 0};
    m->primitives[1] = (vb_primitive){2, 2, 0, 0, 0, VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED, 0};

    /* an image that exists next to the .gltf: it must not be read (SPEC §3.2) */
    write_file(tmp_path("rt_normal.png"), "not a png", 9);
    vb_gltf_write_options wo = {"rt_normal.png", "volbake test"};
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_gltf_write(tmp_path("rt mesh.gltf"), m, &wo, &err), VB_OK);
    size_t n1, n2, nb;
    uint8_t* first = slurp(tmp_path("rt mesh.gltf"), &n1);
    uint8_t* bin = slurp(tmp_path("rt mesh.bin"), &nb);
    assert_int_equal(nb, 6 * (12 + 12 + 8 + 16) + 4 * 12);
    first[n1] = 0;
    assert_non_null(strstr((char*)first, "\"uri\": \"rt%20mesh.bin\""));
    assert_non_null(strstr((char*)first, "\"generator\": \"volbake test\""));
    assert_int_equal(vb_gltf_write(tmp_path("rt mesh.gltf"), m, &wo, NULL), VB_OK);
    uint8_t* second = slurp(tmp_path("rt mesh.gltf"), &n2);
    assert_int_equal(n1, n2);
    assert_memory_equal(first, second, n1); /* deterministic bytes */

    vb_mesh_read_options ro;
    memset(&ro, 0, sizeof(ro));
    ro.want_texcoords = 1;
    ro.want_tangents = 1;
    vb_mesh* r = NULL;
    vb_mesh_info info;
    assert_int_equal(vb_mesh_read(tmp_path("rt mesh.gltf"), &ro, &r, &info, &err), VB_OK);
    assert_int_equal(r->vertex_count, 6);
    assert_int_equal(r->triangle_count, 4);
    assert_int_equal(r->primitive_count, 2);
    assert_memory_equal(r->positions, m->positions, 6 * 3 * sizeof(float));
    assert_memory_equal(r->normals, m->normals, 6 * 3 * sizeof(float));
    assert_memory_equal(r->texcoords, m->texcoords, 6 * 2 * sizeof(float));
    assert_memory_equal(r->tangents, m->tangents, 6 * 4 * sizeof(float));
    assert_memory_equal(r->indices, m->indices, sizeof(idx));
    for (int p = 0; p < 2; ++p) {
        assert_int_equal(r->primitives[p].first_triangle, m->primitives[p].first_triangle);
        assert_int_equal(r->primitives[p].triangle_count, 2);
        assert_int_equal(r->primitives[p].material, 0);
        assert_int_equal(r->primitives[p].flags, VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED);
        assert_int_equal(r->primitives[p].texcoord_set, 0);
    }
    assert_int_equal(r->normals_computed, 0);
    assert_int_equal(info.primitives, 2);
    assert_int_equal(info.primitives_selected, 2);
    assert_int_equal(info.external_files, 1); /* the .bin, not the image */
    assert_string_equal(info.external[0], tmp_path("rt mesh.bin"));
    vb_mesh_free(r);
    vb_mesh_free(m);
    free(first);
    free(second);
    free(bin);
}

/* ------------------------------------------------------------------ scene space */

static void test_node_transforms(void** state)
{
    (void)state;
    blob b = {{0}, 0};
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (int i = 0; i < 9; ++i)
        put_f32(&b, pos[i]); /* 0: positions */
    for (int i = 0; i < 3; ++i) {
        put_f32(&b, 0); /* 36: normals (0,0,1) */
        put_f32(&b, 0);
        put_f32(&b, 1);
    }
    for (int i = 0; i < 3; ++i) {
        put_f32(&b, 1); /* 72: tangents (1,0,0,+1) */
        put_f32(&b, 0);
        put_f32(&b, 0);
        put_f32(&b, 1);
    }
    put_u16(&b, 0); /* 120: indices */
    put_u16(&b, 1);
    put_u16(&b, 2);
    pad4(&b);
    /* parent: matrix = translate(10,0,0) * scale 2; child: T(0,0,1) R(90 deg about z) S(-1,1,1) */
    char* text = make_gltf(
        &b,
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36},"
        "{\"buffer\":0,\"byteOffset\":72,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":120,\"byteLength\":6}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
        "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
        "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC4\"},"
        "{\"bufferView\":3,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TANGENT\":2},\"indices\":3,"
        "\"material\":0},{\"attributes\":{\"POSITION\":0},\"indices\":3}]}],"
        "\"materials\":[{\"normalTexture\":{\"index\":0}}],\"textures\":[{\"source\":0}],"
        "\"images\":[{\"uri\":\"normal.png\"}],"
        "\"nodes\":[{\"matrix\":[2,0,0,0,0,2,0,0,0,0,2,0,10,0,0,1],\"children\":[1]},"
        "{\"mesh\":0,\"translation\":[0,0,1],\"rotation\":[0,0,0.7071067811865476,0.7071067811865476],"
        "\"scale\":[-1,1,1]}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0");
    vb_mesh_read_options ro;
    memset(&ro, 0, sizeof(ro));
    ro.want_tangents = 1;
    vb_mesh* m = NULL;
    vb_mesh_info info;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(read_text(text, &ro, &m, &info, &err), VB_OK);
    assert_int_equal(m->vertex_count, 6); /* different attribute sets: not shared */
    assert_int_equal(m->primitive_count, 2);
    const float want[9] = {10, 0, 2, 10, -2, 2, 8, 0, 2};
    for (int v = 0; v < 6; ++v)
        for (int c = 0; c < 3; ++c)
            assert_near(m->positions[3 * v + c], want[3 * (v % 3) + c], 1e-5);
    /* det < 0: winding swapped so that scene-space triangles stay counter-clockwise */
    const uint32_t idx[6] = {0, 2, 1, 3, 5, 4};
    assert_memory_equal(m->indices, idx, sizeof(idx));
    for (int v = 0; v < 6; ++v) {
        /* given normals by the inverse transpose; computed ones (primitive 1) agree */
        assert_near(m->normals[3 * v], 0, 1e-6);
        assert_near(m->normals[3 * v + 1], 0, 1e-6);
        assert_near(m->normals[3 * v + 2], 1, 1e-6);
    }
    for (int v = 0; v < 3; ++v) {
        assert_near(m->tangents[4 * v], 0, 1e-6);
        assert_near(m->tangents[4 * v + 1], -1, 1e-6);
        assert_near(m->tangents[4 * v + 2], 0, 1e-6);
        assert_true(m->tangents[4 * v + 3] == -1.0f); /* mirrored: w flips */
    }
    for (int v = 3; v < 6; ++v)
        assert_true(m->tangents[4 * v + 3] == 0.0f); /* unselected, no TANGENT: zeros */
    assert_int_equal(m->normals_computed, 1);
    assert_int_equal(m->primitives[0].node, 1);
    assert_int_equal(m->primitives[0].mesh, 0);
    assert_int_equal(m->primitives[0].flags, VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED);
    assert_int_equal(m->primitives[1].flags, 0);
    assert_int_equal(m->primitives[1].material, -1);
    assert_int_equal(info.primitives_selected, 1);
    assert_int_equal(info.external_files, 0); /* normal.png is not even looked for */
    vb_mesh_free(m);
    free(text);
}

/* ------------------------------------------------------------------ accessors */

static void test_quantized(void** state)
{
    (void)state;
    blob b = {{0}, 0};
    const int8_t pos[9] = {0, 0, 0, 100, 0, 0, 0, -100, 0};
    for (int v = 0; v < 3; ++v) { /* 0: BYTE positions, stride 4 */
        for (int c = 0; c < 3; ++c)
            put_u8(&b, (uint8_t)pos[3 * v + c]);
        put_u8(&b, 0);
    }
    const int8_t nrm[9] = {0, 0, 127, 0, 0, -128, 64, 0, 0};
    for (int v = 0; v < 3; ++v) { /* 12: normalized BYTE normals, stride 4 */
        for (int c = 0; c < 3; ++c)
            put_u8(&b, (uint8_t)nrm[3 * v + c]);
        put_u8(&b, 0);
    }
    const uint16_t uv[6] = {0, 65535, 32768, 0, 65535, 65535};
    for (int i = 0; i < 6; ++i) /* 24: normalized UNSIGNED_SHORT texcoords */
        put_u16(&b, uv[i]);
    char* text =
        make_gltf(&b,
                  "\"extensionsUsed\":[\"KHR_mesh_quantization\"],\"extensionsRequired\":[\"KHR_mesh_quantization\"],"
                  "\"bufferViews\":[{\"buffer\":0,\"byteLength\":12,\"byteStride\":4},"
                  "{\"buffer\":0,\"byteOffset\":12,\"byteLength\":12,\"byteStride\":4},"
                  "{\"buffer\":0,\"byteOffset\":24,\"byteLength\":12}],"
                  "\"accessors\":[{\"bufferView\":0,\"componentType\":5120,\"count\":3,\"type\":\"VEC3\"},"
                  "{\"bufferView\":1,\"componentType\":5120,\"normalized\":true,\"count\":3,\"type\":\"VEC3\"},"
                  "{\"bufferView\":2,\"componentType\":5123,\"normalized\":true,\"count\":3,\"type\":\"VEC2\"}],"
                  "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2}}]}],"
                  "\"nodes\":[{\"mesh\":0,\"scale\":[0.01,0.01,0.01]}]");
    vb_mesh_read_options ro;
    memset(&ro, 0, sizeof(ro));
    ro.want_texcoords = 1;
    ro.all_primitives = 1;
    vb_mesh* m = NULL;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(read_text(text, &ro, &m, NULL, &err), VB_OK);
    assert_int_equal(m->vertex_count, 3);
    const float want_p[9] = {0, 0, 0, 1, 0, 0, 0, -1, 0};
    const float want_n[9] = {0, 0, 1, 0, 0, -1, 1, 0, 0};
    for (int i = 0; i < 9; ++i) {
        assert_near(m->positions[i], want_p[i], 1e-7); /* integers, dequantized by the node */
        assert_near(m->normals[i], want_n[i], 1e-7);
    }
    assert_true(m->texcoords[0] == 0.0f && m->texcoords[1] == 1.0f);
    assert_true(m->texcoords[2] == (float)(32768.0 / 65535.0) && m->texcoords[3] == 0.0f);
    assert_true(m->texcoords[4] == 1.0f && m->texcoords[5] == 1.0f);
    assert_int_equal(m->primitives[0].flags, VB_PRIM_SELECTED); /* --all-primitives, no normal map */
    vb_mesh_free(m);
    free(text);
}

static void test_interleaved(void** state)
{
    (void)state;
    blob b = {{0}, 0};
    for (int v = 0; v < 3; ++v) { /* stride 32: position, normal, texcoord */
        put_f32(&b, (float)v);
        put_f32(&b, (float)(v * v));
        put_f32(&b, -1.5f);
        put_f32(&b, 0);
        put_f32(&b, v == 1 ? -1.0f : 1.0f);
        put_f32(&b, 0);
        put_f32(&b, 0.25f * (float)v);
        put_f32(&b, 0.5f);
    }
    char* text =
        make_gltf(&b,
                  "\"bufferViews\":[{\"buffer\":0,\"byteLength\":96,\"byteStride\":32}],"
                  "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
                  "{\"bufferView\":0,\"byteOffset\":12,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
                  "{\"bufferView\":0,\"byteOffset\":24,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"}],"
                  "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2}}]}],"
                  "\"nodes\":[{\"mesh\":0}]");
    vb_mesh_read_options ro;
    memset(&ro, 0, sizeof(ro));
    ro.want_texcoords = 1;
    vb_mesh* m = NULL;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(read_text(text, &ro, &m, NULL, &err), VB_OK);
    for (int v = 0; v < 3; ++v) {
        assert_true(m->positions[3 * v] == (float)v && m->positions[3 * v + 1] == (float)(v * v) &&
                    m->positions[3 * v + 2] == -1.5f);
        assert_true(m->normals[3 * v] == 0.0f && m->normals[3 * v + 1] == (v == 1 ? -1.0f : 1.0f));
        assert_true(m->texcoords[2 * v] == 0.25f * (float)v && m->texcoords[2 * v + 1] == 0.5f);
    }
    assert_int_equal(m->triangle_count, 1); /* non-indexed: 0 1 2 */
    vb_mesh_free(m);
    free(text);
}

static void test_sparse(void** state)
{
    (void)state;
    blob b = {{0}, 0};
    for (int i = 0; i < 12; ++i) /* 0: four base positions, all (1,1,1) */
        put_f32(&b, 1.0f);
    put_u16(&b, 1); /* 48: sparse indices 1, 3 */
    put_u16(&b, 3);
    const float sub[6] = {5, 6, 7, -8, -9, -10};
    for (int i = 0; i < 6; ++i) /* 52: sparse values */
        put_f32(&b, sub[i]);
    const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; ++i) /* 76: indices */
        put_u16(&b, idx[i]);
    char* text = make_gltf(
        &b,
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":48,\"byteLength\":4},"
        "{\"buffer\":0,\"byteOffset\":52,\"byteLength\":24},{\"buffer\":0,\"byteOffset\":76,\"byteLength\":12}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\","
        "\"sparse\":{\"count\":2,\"indices\":{\"bufferView\":1,\"componentType\":5123},"
        "\"values\":{\"bufferView\":2}}},"
        "{\"bufferView\":3,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
        "\"nodes\":[{\"mesh\":0}]");
    vb_mesh* m = NULL;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(read_text(text, NULL, &m, NULL, &err), VB_OK);
    const float want[12] = {1, 1, 1, 5, 6, 7, 1, 1, 1, -8, -9, -10};
    assert_memory_equal(m->positions, want, sizeof(want));
    assert_int_equal(m->triangle_count, 2);
    vb_mesh_free(m);
    free(text);
}

static void test_strip_and_fan(void** state)
{
    (void)state;
    blob b = {{0}, 0};
    const float p[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0};
    for (int i = 0; i < 15; ++i)
        put_f32(&b, p[i]);
    char* text = make_gltf(&b,
                           "\"bufferViews\":[{\"buffer\":0,\"byteLength\":60}],"
                           "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":5,\"type\":\"VEC3\"}],"
                           "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"mode\":5},"
                           "{\"attributes\":{\"POSITION\":0},\"mode\":6}]}],\"nodes\":[{\"mesh\":0}]");
    vb_mesh* m = NULL;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(read_text(text, NULL, &m, NULL, &err), VB_OK);
    assert_int_equal(m->vertex_count, 5); /* both primitives read the same accessors: shared */
    assert_int_equal(m->triangle_count, 6);
    /* glTF 2.0 §3.7.2.1: strip {v_i, v_(i+1+i%2), v_(i+2-i%2)}, fan {v_(i+1), v_(i+2), v_0} */
    const uint32_t want[18] = {0, 1, 2, 1, 3, 2, 2, 3, 4, 1, 2, 0, 2, 3, 0, 3, 4, 0};
    assert_memory_equal(m->indices, want, sizeof(want));
    assert_int_equal(m->primitives[1].first_triangle, 3);
    assert_int_equal(m->primitives[1].triangle_count, 3);
    vb_mesh_free(m);
    free(text);
}

static void test_points_skipped(void** state)
{
    (void)state;
    blob b = triangle_blob(0.0f);
    const char* fmt =
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
        "\"materials\":[{\"normalTexture\":{\"index\":0}}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}},"
        "{\"attributes\":{\"POSITION\":0},\"mode\":0%s}]}],\"nodes\":[{\"mesh\":0}]";
    char body[1024];
    snprintf(body, sizeof(body), fmt, "");
    char* text = make_gltf(&b, body);
    vb_mesh_read_options ro;
    memset(&ro, 0, sizeof(ro));
    ro.for_bake = 1;
    vb_mesh* m = NULL;
    vb_mesh_info info;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(read_text(text, &ro, &m, &info, &err), VB_OK);
    assert_int_equal(m->primitive_count, 1);
    assert_int_equal(info.primitives, 1);
    assert_int_equal(info.primitives_skipped, 1);
    vb_mesh_free(m);
    free(text);

    /* a normal-mapped points primitive was meant to be baked: refuse it when baking */
    snprintf(body, sizeof(body), fmt, ",\"material\":0");
    text = make_gltf(&b, body);
    expect_error(text, &ro, NULL, VB_E_UNSUPPORTED, "mesh 0 primitive 1 uses mode POINTS (0)");
    ro.for_bake = 0;
    assert_int_equal(read_text(text, &ro, &m, &info, NULL), VB_OK);
    assert_int_equal(info.primitives_skipped, 1);
    vb_mesh_free(m);
    free(text);
}

/* ------------------------------------------------------------------ errors */

static void test_accessor_errors(void** state)
{
    (void)state;
    /* POSITION claims 4 elements in a 36-byte view */
    blob b = triangle_blob(0.0f);
    char body[sizeof(triangle_body) + 16];
    snprintf(body, sizeof(body), "%s", triangle_body);
    memcpy(strstr(body, "\"count\":3"), "\"count\":4", 9);
    char* text = make_gltf(&b, body);
    expect_error(text, NULL, NULL, VB_E_INPUT, "accessor 0 (mesh 0 primitive 0 POSITION): 48 bytes from offset 0");
    free(text);

    /* NaN position */
    b = triangle_blob(NAN);
    text = make_gltf(&b, triangle_body);
    expect_error(text, NULL, NULL, VB_E_INPUT, "accessor 0 (mesh 0 primitive 0 POSITION): element 0 is not finite");
    free(text);

    /* index out of range */
    b = triangle_blob(0.0f);
    b.d[40] = 5;
    text = make_gltf(&b, triangle_body);
    expect_error(text, NULL, NULL, VB_E_INPUT, "mesh 0 primitive 0: index 5 at 2 is out of range (3 vertices)");
    free(text);

    /* missing POSITION */
    b = triangle_blob(0.0f);
    snprintf(body, sizeof(body), "%s", triangle_body);
    memcpy(strstr(body, "POSITION"), "POSITIOX", 8);
    text = make_gltf(&b, body);
    expect_error(text, NULL, NULL, VB_E_INPUT, "mesh 0 primitive 0 has no POSITION");
    free(text);
}

static void test_extension_errors(void** state)
{
    (void)state;
    blob b = triangle_blob(0.0f);
    char body[2048];
    snprintf(body, sizeof(body),
             "\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],"
             "\"extensionsRequired\":[\"KHR_draco_mesh_compression\"],%s",
             triangle_body);
    char* text = make_gltf(&b, body);
    expect_error(text, NULL, NULL, VB_E_UNSUPPORTED, "gltfpack");
    expect_error(text, NULL, NULL, VB_E_UNSUPPORTED, "KHR_draco_mesh_compression");
    free(text);

    snprintf(body, sizeof(body), "\"extensionsRequired\":[\"KHR_materials_clearcoat\",\"EXT_frobnicate\"],%s",
             triangle_body);
    text = make_gltf(&b, body);
    expect_error(text, NULL, NULL, VB_E_UNSUPPORTED, "requires the unsupported extension EXT_frobnicate");
    free(text);

    /* meshopt data behind an optional extension: the plain range would be garbage */
    snprintf(body, sizeof(body), "%s", triangle_body);
    char* view0 = strstr(body, "\"byteLength\":36}");
    const char tail[] =
        "\"byteLength\":36,\"extensions\":{\"EXT_meshopt_compression\":{\"buffer\":0,"
        "\"byteLength\":36,\"byteStride\":12,\"count\":3,\"mode\":\"ATTRIBUTES\"}}}";
    char rest[2048];
    snprintf(rest, sizeof(rest), "%s", view0 + strlen("\"byteLength\":36}"));
    snprintf(view0, sizeof(body) - (size_t)(view0 - body), "%s%s", tail, rest);
    char body2[4096];
    snprintf(body2, sizeof(body2), "\"extensionsUsed\":[\"EXT_meshopt_compression\"],%s", body);
    text = make_gltf(&b, body2);
    expect_error(text, NULL, NULL, VB_E_UNSUPPORTED,
                 "bufferView 0 is EXT_meshopt_compression-compressed; "
                 "decompress first, e.g. gltfpack -i IN -o OUT -noq");
    free(text);
}

/* A buffer marked as a meshopt fallback holds no real data: refused, not read as garbage. */
static void test_meshopt_fallback(void** state)
{
    (void)state;
    blob b = triangle_blob(0.0f);
    char* text = make_gltf(&b, triangle_body);
    const char marker[] = "\"uri\":\"data:";
    const char ext[] = "\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}},";
    char* at = strstr(text, marker);
    size_t len = strlen(text) + sizeof(ext);
    char* marked = malloc(len);
    snprintf(marked, len, "%.*s%s%s", (int)(at - text), text, ext, at);
    expect_error(marked, NULL, NULL, VB_E_UNSUPPORTED, "buffer 0 is an EXT_meshopt_compression fallback");
    free(marked);
    free(text);
}

/* .glb: the JSON chunk, then the BIN chunk that the buffer without uri refers to. */
static void test_glb(void** state)
{
    (void)state;
    blob b = triangle_blob(0.0f);
    char json[2048];
    int jn = snprintf(json, sizeof(json), "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":%zu}],%s}",
                      b.n, triangle_body);
    while (jn % 4)
        json[jn++] = ' ';
    uint8_t glb[4096];
    size_t n = 0;
    const uint32_t head[5] = {0x46546C67u, 2, (uint32_t)(12 + 8 + jn + 8 + b.n), (uint32_t)jn, 0x4E4F534Au};
    memcpy(glb, head, sizeof(head));
    n = sizeof(head);
    memcpy(glb + n, json, (size_t)jn);
    n += (size_t)jn;
    const uint32_t bin_head[2] = {(uint32_t)b.n, 0x004E4942u};
    memcpy(glb + n, bin_head, 8);
    n += 8;
    memcpy(glb + n, b.d, b.n);
    n += b.n;
    vb_mesh* m = NULL;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_gltf_read_memory(glb, n, "t.glb", NULL, NULL, &m, NULL, &err), VB_OK);
    assert_int_equal(m->vertex_count, 3);
    assert_int_equal(m->triangle_count, 1);
    assert_true(m->positions[3] == 1.0f && m->positions[7] == 1.0f);
    vb_mesh_free(m);
    /* truncated: the JSON chunk claims more than there is */
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_gltf_read_memory(glb, 40, "t.glb", NULL, NULL, &m, NULL, &err), VB_E_INPUT);
    assert_non_null(strstr(err.msg, "t.glb: "));
}

static void test_uri_confinement(void** state)
{
    (void)state;
    const char* bad[] = {"../x.bin",           "/etc/passwd",  "http://h/x.bin", "..%2fx.bin",     "sub/../../x.bin",
                         "file:///etc/passwd", "%2e%2e/x.bin", "C:x.bin",        "data:text/x,abc"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); ++i) {
        char text[1024];
        snprintf(text, sizeof(text),
                 "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":36,\"uri\":\"%s\"}],%s}", bad[i],
                 triangle_body);
        char needle[64];
        snprintf(needle, sizeof(needle), "buffer 0 uri \"%s\"", bad[i]);
        expect_error(text, NULL, unit_tmpdir(), VB_E_INPUT, needle);
    }
    /* from memory without a directory, no external file at all */
    char text[1024];
    snprintf(text, sizeof(text),
             "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":44,\"uri\":\"x.bin\"}],%s}", triangle_body);
    expect_error(text, NULL, NULL, VB_E_INPUT, "buffer 0 uri \"x.bin\" names an external file");

    /* tinygltf's fallback to the current directory is closed: fb.bin sits in the cwd, not
     * next to sub/a.gltf */
    char cwd[1024];
    assert_non_null(getcwd(cwd, sizeof(cwd)));
    mkdir(tmp_path("fb"), 0755);
    mkdir(tmp_path("fb/sub"), 0755);
    remove(tmp_path("fb/sub/fb.bin")); /* from an earlier run in the same directory */
    blob b = triangle_blob(0.0f);
    write_file(tmp_path("fb/fb.bin"), b.d, b.n);
    snprintf(text, sizeof(text),
             "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":44,\"uri\":\"fb.bin\"}],%s}",
             triangle_body);
    write_file(tmp_path("fb/sub/a.gltf"), text, strlen(text));
    assert_int_equal(chdir(tmp_path("fb")), 0);
    vb_mesh* m = (vb_mesh*)1;
    vb_error err;
    memset(&err, 0, sizeof(err));
    vb_result rc = vb_mesh_read("sub/a.gltf", NULL, &m, NULL, &err);
    assert_int_equal(chdir(cwd), 0);
    assert_int_equal(rc, VB_E_IO);
    assert_non_null(strstr(err.msg, "sub/fb.bin: cannot open"));
    assert_null(m);
    /* next to it, it is read */
    write_file(tmp_path("fb/sub/fb.bin"), b.d, b.n);
    vb_mesh_info info;
    assert_int_equal(vb_mesh_read(tmp_path("fb/sub/a.gltf"), NULL, &m, &info, NULL), VB_OK);
    assert_int_equal(m->triangle_count, 1);
    assert_int_equal(info.external_files, 1);
    vb_mesh_free(m);
    /* a size mismatch names the real path */
    write_file(tmp_path("fb/sub/fb.bin"), b.d, 40);
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_mesh_read(tmp_path("fb/sub/a.gltf"), NULL, &m, NULL, &err), VB_E_INPUT);
    assert_non_null(strstr(err.msg, "File size mismatch"));
    assert_non_null(strstr(err.msg, tmp_path("fb/sub/fb.bin")));
}

static void test_unknown_format(void** state)
{
    (void)state;
    vb_mesh* m = (vb_mesh*)1;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_mesh_read("x.ply", NULL, &m, NULL, &err), VB_E_UNSUPPORTED);
    assert_non_null(strstr(err.msg, "x.ply: unknown mesh format"));
    assert_null(m);
}

/* ------------------------------------------------------------------ selection */

static void test_clearcoat_selects(void** state)
{
    (void)state;
    blob b = triangle_blob(0.0f);
    char* text = make_gltf(&b,
                           "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
                           "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
                           "\"extensionsUsed\":[\"KHR_materials_clearcoat\"],"
                           "\"materials\":[{\"extensions\":{\"KHR_materials_clearcoat\":{\"clearcoatFactor\":1,"
                           "\"clearcoatNormalTexture\":{\"index\":0,\"texCoord\":1}}}},{}],"
                           "\"textures\":[{\"source\":0}],\"images\":[{\"uri\":\"n.png\"}],"
                           "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"material\":0},"
                           "{\"attributes\":{\"POSITION\":0},\"material\":1}]}],\"nodes\":[{\"mesh\":0}]");
    vb_mesh* m = NULL;
    vb_mesh_info info;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(read_text(text, NULL, &m, &info, &err), VB_OK);
    assert_int_equal(m->primitive_count, 2);
    assert_int_equal(m->primitives[0].flags, VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED);
    assert_int_equal(m->primitives[0].texcoord_set, 1);
    assert_int_equal(m->primitives[1].flags, 0);
    assert_int_equal(info.primitives_selected, 1);
    vb_mesh_free(m);

    /* the selected primitive must have the set its normal texture uses */
    vb_mesh_read_options ro;
    memset(&ro, 0, sizeof(ro));
    ro.want_texcoords = 1;
    memset(&err, 0, sizeof(err));
    assert_int_equal(read_text(text, &ro, &m, NULL, &err), VB_E_INPUT);
    assert_string_equal(err.msg, "test.gltf: mesh 0 primitive 0 has no TEXCOORD_1");
    free(text);
}

/* ------------------------------------------------------------------ OBJ */

static void test_obj_quad(void** state)
{
    (void)state;
    const char obj[] =
        "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.25 0.75\nf 1/1 2/2 3/3 4/4\n";
    vb_mesh_read_options ro;
    memset(&ro, 0, sizeof(ro));
    ro.want_texcoords = 1;
    vb_mesh* m = NULL;
    vb_mesh_info info;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_obj_read_memory(obj, strlen(obj), "quad.obj", &ro, &m, &info, &err), VB_OK);
    assert_int_equal(m->vertex_count, 4);
    assert_int_equal(m->triangle_count, 2);
    /* tinyobjloader splits a quad along its shorter diagonal, 1-3 on a tie: (1,2,4) (2,3,4);
     * vertices are numbered in first-seen order: v1 v2 v4 v3 */
    const uint32_t idx[6] = {0, 1, 2, 1, 3, 2};
    assert_memory_equal(m->indices, idx, sizeof(idx));
    const float uv[8] = {0, 1, 1, 1, 0.25f, 0.25f, 1, 0}; /* v_gltf = 1 - vt.v */
    assert_memory_equal(m->texcoords, uv, sizeof(uv));
    for (int v = 0; v < 4; ++v)
        assert_near(m->normals[3 * v + 2], 1.0, 1e-7); /* no vn: computed */
    assert_int_equal(m->normals_computed, 1);
    assert_int_equal(m->primitive_count, 1);
    assert_int_equal(m->primitives[0].flags, VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED);
    assert_int_equal(m->primitives[0].material, -1);
    assert_int_equal(m->primitives[0].mesh, -1);
    assert_int_equal(info.primitives_selected, 1);
    vb_mesh_free(m);

    /* errors name the file and the line */
    const char bad[] = "v 0 0 0\nv 1 0 0\nf 1 2 0\n";
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_obj_read_memory(bad, strlen(bad), "bad.obj", NULL, &m, NULL, &err), VB_E_INPUT);
    assert_non_null(strstr(err.msg, "bad.obj: "));
    assert_non_null(strstr(err.msg, "line 3"));
    const char past[] = "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_obj_read_memory(past, strlen(past), "past.obj", NULL, &m, NULL, &err), VB_E_INPUT);
    assert_non_null(strstr(err.msg, "past.obj: shape 0 face 0"));
}

static void test_obj_matches_gltf(void** state)
{
    (void)state;
    const char obj[] = "v 0 0 0\nv 2 0 0\nv 0 3 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
    blob b = {{0}, 0};
    const float p[9] = {0, 0, 0, 2, 0, 0, 0, 3, 0};
    const float uv[6] = {0, 1, 1, 1, 0, 0}; /* glTF convention */
    for (int i = 0; i < 9; ++i)
        put_f32(&b, p[i]);
    for (int i = 0; i < 6; ++i)
        put_f32(&b, uv[i]);
    char* text = make_gltf(
        &b,
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":24}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
        "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1}}]}],"
        "\"nodes\":[{\"mesh\":0}]");
    vb_mesh_read_options ro;
    memset(&ro, 0, sizeof(ro));
    ro.want_texcoords = 1;
    ro.all_primitives = 1;
    vb_mesh *a = NULL, *g = NULL;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_obj_read_memory(obj, strlen(obj), "t.obj", &ro, &a, NULL, &err), VB_OK);
    assert_int_equal(read_text(text, &ro, &g, NULL, &err), VB_OK);
    assert_int_equal(a->vertex_count, g->vertex_count);
    assert_memory_equal(a->positions, g->positions, 9 * sizeof(float));
    assert_memory_equal(a->texcoords, g->texcoords, 6 * sizeof(float));
    assert_memory_equal(a->normals, g->normals, 9 * sizeof(float));
    assert_memory_equal(a->indices, g->indices, 3 * sizeof(uint32_t));
    vb_mesh_free(a);
    vb_mesh_free(g);
    free(text);
}

static void test_obj_mtllib_confined(void** state)
{
    (void)state;
    const char obj[] =
        "mtllib ../escape.mtl\nmtllib /etc/passwd\nmtllib o1.mtl\nusemtl red\n"
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\no second\nf 1//1 3//1 2//1\n";
    const char mtl[] = "newmtl red\nKd 1 0 0\n";
    write_file(tmp_path("o1.obj"), obj, strlen(obj));
    write_file(tmp_path("o1.mtl"), mtl, strlen(mtl));
    vb_mesh* m = NULL;
    vb_mesh_info info;
    vb_error err;
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_mesh_read(tmp_path("o1.obj"), NULL, &m, &info, &err), VB_OK);
    assert_int_equal(info.external_files, 1);
    assert_string_equal(info.external[0], tmp_path("o1.mtl"));
    assert_int_equal(m->primitive_count, 2);
    assert_int_equal(m->primitives[0].material, 0);
    assert_int_equal(m->vertex_count, 6); /* deduplicated per shape */
    assert_int_equal(m->normals_computed, 0);
    assert_true(m->normals[2] == 1.0f); /* vn normalized */
    vb_mesh_free(m);

    /* a missing .mtl is only a missing material */
    const char lone[] = "mtllib nowhere.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    write_file(tmp_path("o2.obj"), lone, strlen(lone));
    assert_int_equal(vb_mesh_read(tmp_path("o2.obj"), NULL, &m, &info, &err), VB_OK);
    assert_int_equal(m->primitives[0].material, -1);
    assert_int_equal(info.external_files, 0);
    vb_mesh_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_write_read_round_trip),
        cmocka_unit_test(test_node_transforms),
        cmocka_unit_test(test_quantized),
        cmocka_unit_test(test_interleaved),
        cmocka_unit_test(test_sparse),
        cmocka_unit_test(test_strip_and_fan),
        cmocka_unit_test(test_points_skipped),
        cmocka_unit_test(test_accessor_errors),
        cmocka_unit_test(test_extension_errors),
        cmocka_unit_test(test_meshopt_fallback),
        cmocka_unit_test(test_glb),
        cmocka_unit_test(test_uri_confinement),
        cmocka_unit_test(test_unknown_format),
        cmocka_unit_test(test_clearcoat_selects),
        cmocka_unit_test(test_obj_quad),
        cmocka_unit_test(test_obj_matches_gltf),
        cmocka_unit_test(test_obj_mtllib_confined),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
