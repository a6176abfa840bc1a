/* This file is part of volbake; see vb.h for version/license details */
/* glTF 2.0 reader (SPEC §3.2) on tinygltf, and vb_mesh_read, the by-extension dispatcher.
 *
 * References: glTF 2.0 specification (Khronos, 2021): §3.6.2 accessors, §3.7.2 primitives
 * and modes, §3.5 node transforms; KHR_mesh_quantization; KHR_texture_transform;
 * EXT_meshopt_compression.
 *
 * tinygltf is Debian's shared build (libtinygltf: stb_image + nlohmann json, file system
 * callbacks compiled in): the header is included as is, without TINYGLTF_IMPLEMENTATION
 * and without configuration macros, so that its class layout matches the library's.
 *
 * Two passes: a JSON pre-pass (nlohmann, which tinygltf parses with anyway) refuses what
 * must not be loaded at all (unknown required extensions, escaping buffer URIs) before
 * tinygltf reads anything; then tinygltf loads through file system callbacks that only
 * open the buffer files the pre-pass allowed, and every accessor is read by one checked
 * path (read_accessor). */
#include "io_internal.h"
#include "io_mesh_file.h"
#include "io_module.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <map>
#include <new>
#include <string>
#include <vector>

#include <sys/stat.h>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#include <nlohmann/json.hpp> /* tinygltf's dependency, for glTF only; volbake's own JSON: json_read.h */
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace {

using json = nlohmann::json;

/* tinygltf joins this to every URI it resolves; our callbacks accept only paths under it,
 * so its built-in fallback to the current directory ("./uri") never finds a file. */
const char kBaseMarker[] = "\x01volbake-asset-dir";

/* The deepest node chain a scene may have (man page LIMITS). */
const unsigned kMaxNodeDepth = 1024;

const char kDecompressFix[] = "decompress first, e.g. gltfpack -i IN -o OUT -noq";

/* ---------------------------------------------------------------- messages */

struct Reader {
    const char* name;     /* for messages */
    const char* base_dir; /* NULL: no external file is read */
    vb_mesh_read_options opt;
    vb_mesh_info* info; /* never NULL (points to a local when the caller passed NULL) */
    vb_error* err;
    tinygltf::Model model;
    uint64_t input_bytes = 0; /* the file's and its buffers' bytes (bounds what zeros may fill) */
    bool uv_missing = false;  /* want_texcoords 2: a selected primitive has none (no texcoords) */

    /* pre-pass: buffer URI as tinygltf decodes it -> the file it names (RFC 3986 decoding)
     * and the reads still allowed (each buffer reads its file once; anything else, such as
     * an image's URI, finds nothing) */
    struct Allowed {
        std::string file;
        int reads = 0;
    };
    std::map<std::string, Allowed> allowed;
    /* set by the file system callbacks when they refuse or fail, reported instead of
     * tinygltf's generic "File not found" */
    vb_error fs_err;

    vb_result fail(vb_result code, const char* fmt, ...)
#if defined(__GNUC__)
        __attribute__((format(printf, 3, 4))) /* `this` is argument 1 */
#endif
    {
        char what[400];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(what, sizeof(what), fmt, ap);
        va_end(ap);
        return vb_error_set(err, code, "%s: %s", name, what);
    }
};

/* ---------------------------------------------------------------- URIs */

/* The value of a hex digit, -1 for any other byte. */
int hex_digit(unsigned char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    return -1;
}

/* Percent-decoding as tinygltf applies it to buffer URIs before resolving them
 * (dlib::urldecode: "%XY" -> byte, '+' -> ' '): only the key under which our callbacks
 * find a buffer; the file opened is the RFC 3986 decoding (uri_decode). */
std::string tinygltf_uri_decode(const std::string& s)
{
    /* dlib::urldecode reads a non-hex digit as 0 */
    auto hex = [](unsigned char c) -> unsigned { return hex_digit(c) < 0 ? 0u : (unsigned)hex_digit(c); };
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '+') {
            out += ' ';
        } else if (s[i] == '%' && s.size() > i + 2) {
            out += (char)((hex((unsigned char)s[i + 1]) << 4) | hex((unsigned char)s[i + 2]));
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

/* RFC 3986 §2.1: "%XY" is the byte 0xXY and nothing else is decoded ('+' is a literal
 * plus, which form encoding, not URIs, turns into a space); false for a '%' not followed
 * by two hex digits. */
bool uri_decode(const std::string& s, std::string* out)
{
    auto hex = [](unsigned char c) -> int { return hex_digit(c); };
    out->clear();
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] != '%') {
            *out += s[i];
            continue;
        }
        const int hi = i + 2 < s.size() ? hex((unsigned char)s[i + 1]) : -1;
        const int lo = hi >= 0 ? hex((unsigned char)s[i + 2]) : -1;
        if (lo < 0)
            return false;
        *out += (char)(hi << 4 | lo);
        i += 2;
    }
    return true;
}

/* Why a relative reference may not be opened inside the asset's directory ("" if it may).
 * Any ".." segment is refused, not only those that climb above the directory: the kernel
 * resolves "sub/../x" through "sub" when it is a symlink, so lexical checks are not enough
 * there.  Symlinks themselves are followed (build systems such as Bazel stage inputs as
 * symlinks); the confinement is about what the file may name, as in a browser. */
std::string path_refusal(const std::string& s)
{
    if (s.empty())
        return "is empty";
    if (s.find('\0') != std::string::npos)
        return "contains a NUL byte";
    if (s[0] == '/' || s[0] == '\\')
        return "is an absolute path (external files must lie in the asset's directory)";
    if (s.compare(0, 5, "data:") == 0)
        return "is a data: URI that is not base64 of a type tinygltf decodes "
               "(application/octet-stream, application/gltf-buffer)";
    /* RFC 3986 scheme ":" before any '/'; also catches Windows drive letters ("C:") */
    if (isalpha((unsigned char)s[0])) {
        size_t i = 1;
        while (i < s.size() && (isalnum((unsigned char)s[i]) || s[i] == '+' || s[i] == '-' || s[i] == '.'))
            ++i;
        if (i < s.size() && s[i] == ':')
            return "uses the URI scheme \"" + s.substr(0, i + 1) + "\" (only data: URIs and relative paths are read)";
    }
    if (vbmesh::has_parent_segment(s))
        return "escapes the asset's directory (\"..\")";
    return "";
}

/* Checks a URI both as written and percent-decoded (SPEC §3.2: "..%2f" is an escape too),
 * in both decodings (what tinygltf asks for and what is opened). */
std::string uri_refusal(const std::string& uri)
{
    std::string file;
    if (!uri_decode(uri, &file))
        return "has a '%' not followed by two hex digits (RFC 3986)";
    std::string why = path_refusal(uri);
    if (why.empty())
        why = path_refusal(file);
    if (why.empty())
        why = path_refusal(tinygltf_uri_decode(uri));
    return why;
}

/* ---------------------------------------------------------------- file system callbacks */

/* The part after our marker, or false if tinygltf asks for anything else. */
bool strip_marker(const std::string& path, std::string* rel)
{
    const size_t n = sizeof(kBaseMarker) - 1;
    if (path.size() <= n + 1 || path.compare(0, n, kBaseMarker) != 0 || path[n] != '/')
        return false;
    *rel = path.substr(n + 1);
    return true;
}

std::string real_path(const Reader* r, const std::string& rel)
{
    std::string dir = r->base_dir;
    if (!dir.empty() && dir.back() != '/')
        dir += '/';
    return dir + rel;
}

/* A path our pre-pass allowed (defence in depth: the pre-pass already refused the rest);
 * *rel becomes the file it names, relative to the asset's directory. */
bool allowed_path(Reader* r, const std::string& path, std::string* rel, Reader::Allowed** entry = nullptr)
{
    if (!r->base_dir || !strip_marker(path, rel) || !path_refusal(*rel).empty())
        return false;
    auto it = r->allowed.find(*rel);
    if (it == r->allowed.end() || it->second.reads <= 0)
        return false;
    *rel = it->second.file;
    if (entry)
        *entry = &it->second;
    return true;
}

bool fs_file_exists(const std::string& path, void* user)
{
    Reader* r = static_cast<Reader*>(user);
    std::string rel;
    if (!allowed_path(r, path, &rel))
        return false;
    /* a buffer file that is not there is an I/O error naming it, not tinygltf's "not found" */
    const std::string file = real_path(r, rel);
    struct stat st;
    if (stat(file.c_str(), &st) != 0) {
        vb_error_set(&r->fs_err, VB_E_IO, "%s: cannot open: %s", file.c_str(), strerror(errno));
        return false;
    }
    if (!S_ISREG(st.st_mode)) {
        vb_error_set(&r->fs_err, VB_E_IO, "%s: not a regular file", file.c_str());
        return false;
    }
    /* SPEC §3.2 also after symlinks (unless --follow-symlinks) */
    return vb_path_confined(file.c_str(), r->base_dir, &r->fs_err) == VB_OK;
}

/* No "~" or environment expansion (tinygltf's default runs wordexp on URIs). */
std::string fs_expand(const std::string& path, void*) { return path; }

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user)
{
    Reader* r = static_cast<Reader*>(user);
    std::string rel;
    Reader::Allowed* entry = nullptr;
    if (!allowed_path(r, path, &rel, &entry)) {
        if (err)
            *err = "refused";
        return false;
    }
    entry->reads--;
    const std::string file = real_path(r, rel);
    uint8_t* data = NULL;
    size_t size = 0;
    if (vb_path_confined(file.c_str(), r->base_dir, &r->fs_err) != VB_OK ||
        vb_file_read_all(file.c_str(), 0, &data, &size, &r->fs_err) != VB_OK) {
        if (err)
            *err = r->fs_err.msg;
        return false;
    }
    try {
        out->assign(data, data + size);
    } catch (...) {
        vb_free(data);
        throw;
    }
    if (r->opt.on_file)
        r->opt.on_file(r->opt.on_file_user, file.c_str(), data, size);
    vb_free(data);
    vb_mesh_info* info = r->info;
    if (info->external_files < sizeof(info->external) / sizeof(info->external[0]))
        snprintf(info->external[info->external_files], sizeof(info->external[0]), "%s", file.c_str());
    info->external_files++;
    return true;
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*)
{
    if (err)
        *err = "volbake does not write through tinygltf";
    return false;
}

/* SPEC §3.2: images are never decoded; their bytes are not even kept. */
bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*)
{
    return true;
}

/* ---------------------------------------------------------------- JSON pre-pass */

bool harmless_extension(const std::string& e)
{
    /* Material and texture extensions change shading or where image bytes come from, not
     * the geometry or the uv a normal map is sampled with: volbake may ignore them. */
    static const char* const known[] = {"KHR_mesh_quantization", "KHR_texture_transform", "KHR_texture_basisu",
                                        "EXT_texture_webp", "EXT_texture_avif"};
    for (const char* k : known)
        if (e == k)
            return true;
    return e.compare(0, 14, "KHR_materials_") == 0;
}

bool compression_extension(const std::string& e)
{
    return e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression" || e == "KHR_meshopt_compression";
}

/* The JSON text of a .gltf, or the JSON chunk of a .glb. */
vb_result json_text(Reader* r, const uint8_t* data, size_t size, bool glb, const char** text, size_t* len)
{
    if (!glb) {
        *text = reinterpret_cast<const char*>(data);
        *len = size;
        return VB_OK;
    }
    auto u32 = [&](size_t at) {
        return (uint32_t)data[at] | (uint32_t)data[at + 1] << 8 | (uint32_t)data[at + 2] << 16 |
               (uint32_t)data[at + 3] << 24;
    };
    if (size < 20 || u32(4) != 2 || u32(8) > size || u32(16) != 0x4E4F534Au || u32(12) > size - 20)
        return r->fail(VB_E_INPUT, "not a valid glTF 2.0 binary (GLB header or JSON chunk)");
    *text = reinterpret_cast<const char*>(data + 20);
    *len = u32(12);
    /* glTF 2.0 §4.4.3: the chunk after the JSON (BIN) must lie inside the declared length
     * (tinygltf does not check it against the bytes there) */
    const uint64_t total = u32(8), bin = 20 + (uint64_t)*len;
    if (bin + 8 <= total && (uint64_t)u32((size_t)bin) > total - bin - 8)
        return r->fail(VB_E_INPUT, "GLB chunk at byte %llu declares %llu bytes, past the end of the file (%llu bytes)",
                       (unsigned long long)bin, (unsigned long long)u32((size_t)bin), (unsigned long long)total);
    return VB_OK;
}

bool json_uint(const json& o, const char* key, uint64_t* v)
{
    auto it = o.find(key);
    if (it == o.end() || !it->is_number_unsigned())
        return false;
    *v = it->get<uint64_t>();
    return true;
}

/* An integer property the readers rely on, checked in the JSON itself: tinygltf silently
 * replaces a negative value by its default and truncates a large one to its int fields
 * (issue 10: a sparse byteOffset of 2^62, a bufferView byteOffset of -4). */
vb_result check_uint(Reader* r, const json& o, const char* key, uint64_t max, const char* what, size_t index)
{
    auto it = o.find(key);
    if (it == o.end() || (it->is_number_unsigned() && it->get<uint64_t>() <= max))
        return VB_OK;
    std::string v = it->dump();
    if (v.size() > 40)
        v = v.substr(0, 40) + "...";
    return r->fail(VB_E_INPUT, "%s %zu: %s %s is not an integer from 0 to %llu", what, index, key, v.c_str(),
                   (unsigned long long)max);
}

vb_result check_integers(Reader* r, const json& doc)
{
    const uint64_t kSize = UINT32_MAX, kInt = INT32_MAX; /* files are < 4 GiB; tinygltf's int fields */
    vb_result rc = VB_OK;
    auto views = doc.find("bufferViews");
    if (views != doc.end() && views->is_array())
        for (size_t v = 0; v < views->size() && rc == VB_OK; ++v) {
            const json& view = (*views)[v];
            if (!view.is_object())
                continue;
            for (const char* k : {"buffer", "byteStride", "target"})
                if (rc == VB_OK)
                    rc = check_uint(r, view, k, kInt, "bufferView", v);
            for (const char* k : {"byteOffset", "byteLength"})
                if (rc == VB_OK)
                    rc = check_uint(r, view, k, kSize, "bufferView", v);
        }
    auto accessors = doc.find("accessors");
    if (accessors != doc.end() && accessors->is_array())
        for (size_t a = 0; a < accessors->size() && rc == VB_OK; ++a) {
            const json& acc = (*accessors)[a];
            if (!acc.is_object())
                continue;
            for (const char* k : {"bufferView", "componentType"})
                if (rc == VB_OK)
                    rc = check_uint(r, acc, k, kInt, "accessor", a);
            if (rc == VB_OK)
                rc = check_uint(r, acc, "byteOffset", kSize, "accessor", a);
            auto sp = acc.find("sparse");
            if (rc != VB_OK || sp == acc.end() || !sp->is_object())
                continue;
            rc = check_uint(r, *sp, "count", kInt, "accessor (sparse)", a);
            for (const char* part : {"indices", "values"}) {
                auto p = sp->find(part);
                if (rc != VB_OK || p == sp->end() || !p->is_object())
                    continue;
                const std::string what = std::string("accessor (sparse ") + part + ")";
                for (const char* k : {"bufferView", "byteOffset", "componentType"})
                    if (rc == VB_OK)
                        rc = check_uint(r, *p, k, kInt, what.c_str(), a);
            }
        }
    return rc;
}

vb_result prepass(Reader* r, const json& doc)
{
    if (!doc.is_object())
        return VB_OK; /* tinygltf reports it */
    vb_result irc = check_integers(r, doc);
    if (irc != VB_OK)
        return irc;

    /* SPEC §3.2: unsupported content is an error that names it and the fix */
    auto req = doc.find("extensionsRequired");
    if (req != doc.end() && req->is_array()) {
        for (const json& e : *req) {
            if (!e.is_string())
                continue;
            const std::string ext = e.get<std::string>();
            if (compression_extension(ext))
                return r->fail(VB_E_UNSUPPORTED, "requires %s (compressed geometry), which volbake does not read; %s",
                               ext.c_str(), kDecompressFix);
            if (!harmless_extension(ext))
                return r->fail(VB_E_UNSUPPORTED, "requires the unsupported extension %s", ext.c_str());
        }
    }

    /* SPEC §3.2: external URIs resolve only inside the asset's directory */
    auto buffers = doc.find("buffers");
    std::vector<uint64_t> buffer_bytes;
    if (buffers != doc.end() && buffers->is_array()) {
        for (size_t b = 0; b < buffers->size(); ++b) {
            const json& buf = (*buffers)[b];
            uint64_t n = UINT64_MAX;
            if (buf.is_object())
                json_uint(buf, "byteLength", &n);
            buffer_bytes.push_back(n);
            if (!buf.is_object() || !buf.contains("uri") || !buf["uri"].is_string())
                continue;
            const std::string uri = buf["uri"].get<std::string>();
            if (tinygltf::IsDataURI(uri))
                continue;
            const std::string why = uri_refusal(uri);
            if (!why.empty())
                return r->fail(VB_E_INPUT, "buffer %zu uri \"%s\" %s", b, uri.c_str(), why.c_str());
            if (!r->base_dir)
                return r->fail(VB_E_INPUT,
                               "buffer %zu uri \"%s\" names an external file, which is not read from memory", b,
                               uri.c_str());
            std::string file;
            uri_decode(uri, &file); /* valid: uri_refusal checked it */
            Reader::Allowed& a = r->allowed[tinygltf_uri_decode(uri)];
            if (a.reads > 0 && a.file != file) /* "a+b" and "a%20b": tinygltf asks for both as "a b" */
                return r->fail(VB_E_INPUT,
                               "buffer %zu uri \"%s\" cannot be told apart from another buffer's uri by tinygltf", b,
                               uri.c_str());
            a.file = file;
            a.reads++;
        }
    }

    /* Images are never read (SPEC §3.2), but outputs must not overwrite them: a heatmap or a
     * depfile named like the normal map would replace the artist's image. */
    auto images = doc.find("images");
    if (r->opt.on_reference && r->base_dir && images != doc.end() && images->is_array()) {
        for (const json& img : *images) {
            std::string file;
            if (img.is_object() && img.contains("uri") && img["uri"].is_string() &&
                !tinygltf::IsDataURI(img["uri"].get<std::string>()) && uri_decode(img["uri"].get<std::string>(), &file))
                r->opt.on_reference(r->opt.on_file_user, real_path(r, file).c_str());
        }
    }

    /* tinygltf hands image bufferViews to the image callback without a bounds check */
    auto views = doc.find("bufferViews");
    if (views != doc.end() && views->is_array()) {
        for (size_t v = 0; v < views->size(); ++v) {
            const json& view = (*views)[v];
            uint64_t buffer = 0, offset = 0, length = 0;
            if (!view.is_object() || !json_uint(view, "buffer", &buffer) || !json_uint(view, "byteLength", &length))
                continue;
            json_uint(view, "byteOffset", &offset);
            if (buffer >= buffer_bytes.size())
                return r->fail(VB_E_INPUT, "bufferView %zu: buffer %llu does not exist", v, (unsigned long long)buffer);
            const uint64_t have = buffer_bytes[buffer];
            if (have != UINT64_MAX && (offset > have || length > have - offset))
                return r->fail(VB_E_INPUT,
                               "bufferView %zu (bytes %llu..%llu) is past the end of buffer %llu (%llu bytes)", v,
                               (unsigned long long)offset, (unsigned long long)(offset + length),
                               (unsigned long long)buffer, (unsigned long long)have);
        }
    }
    return VB_OK;
}

/* ---------------------------------------------------------------- accessors */

enum Semantic { SEM_POSITION, SEM_NORMAL, SEM_TANGENT, SEM_TEXCOORD, SEM_INDICES };

int component_bytes(int ct)
{
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0; /* INT and DOUBLE are not glTF 2.0 component types */
    }
}

/* The component types glTF 2.0 §3.7.2.1 and KHR_mesh_quantization allow per attribute.
 * Quantized types are accepted even when the file forgot to declare the extension. */
bool component_allowed(Semantic sem, int ct, bool normalized)
{
    const bool flt = ct == TINYGLTF_COMPONENT_TYPE_FLOAT;
    const bool i8 = ct == TINYGLTF_COMPONENT_TYPE_BYTE || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    const bool i16 = ct == TINYGLTF_COMPONENT_TYPE_SHORT || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    const bool snorm = normalized && (ct == TINYGLTF_COMPONENT_TYPE_BYTE || ct == TINYGLTF_COMPONENT_TYPE_SHORT);
    if (flt && normalized)
        return false;
    switch (sem) {
    case SEM_POSITION:
    case SEM_TEXCOORD: return flt || i8 || i16;
    case SEM_NORMAL:
    case SEM_TANGENT: return flt || snorm;
    case SEM_INDICES:
        return !normalized &&
               (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    }
    return false;
}

/* One component, little-endian; normalized integers per glTF 2.0 §3.11 (signed: max(c/MAX, -1)),
 * other integers as their value (KHR_mesh_quantization: the node transform dequantizes). */
double decode_component(const uint8_t* p, int ct, bool normalized)
{
    /* a 1-byte component may be the last byte of its buffer: read p[1] only for wider ones */
    const uint32_t u16 = component_bytes(ct) >= 2 ? ((uint32_t)p[0] | (uint32_t)p[1] << 8) : p[0];
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double c = (int8_t)p[0];
        return normalized ? std::max(c / 127.0, -1.0) : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const double c = (int16_t)u16;
        return normalized ? std::max(c / 32767.0, -1.0) : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return normalized ? u16 / 65535.0 : u16;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return (double)(u16 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        const uint32_t bits = u16 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
        float f;
        memcpy(&f, &bits, 4);
        return f;
    }
    }
    return 0.0;
}

/* The bytes of `count` elements of `elem_bytes` every `stride` bytes from `offset` in a
 * bufferView, after checking that they lie inside the view and the view inside its buffer,
 * and that the view is not meshopt-compressed data. */
vb_result checked_view(Reader* r, int view_index, uint64_t offset, uint64_t stride, uint64_t count, uint64_t elem_bytes,
                       const char* what, const uint8_t** out)
{
    const tinygltf::Model& m = r->model;
    if (view_index < 0 || (size_t)view_index >= m.bufferViews.size())
        return r->fail(VB_E_INPUT, "%s: bufferView %d does not exist", what, view_index);
    const tinygltf::BufferView& view = m.bufferViews[view_index];
    if (view.buffer < 0 || (size_t)view.buffer >= m.buffers.size())
        return r->fail(VB_E_INPUT, "%s: bufferView %d: buffer %d does not exist", what, view_index, view.buffer);
    const tinygltf::Buffer& buf = m.buffers[view.buffer];
    /* EXT_meshopt_compression: the view's plain range is a fallback that may hold garbage */
    for (const char* ext : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
        if (view.extensions.count(ext))
            return r->fail(VB_E_UNSUPPORTED, "%s: bufferView %d is %s-compressed; %s", what, view_index, ext,
                           kDecompressFix);
    auto mo = buf.extensions.find("EXT_meshopt_compression");
    if (mo != buf.extensions.end() && mo->second.IsObject() && mo->second.Get("fallback").IsBool() &&
        mo->second.Get("fallback").Get<bool>())
        return r->fail(VB_E_UNSUPPORTED, "%s: buffer %d is an EXT_meshopt_compression fallback without real data; %s",
                       what, view.buffer, kDecompressFix);
    const uint64_t buf_bytes = buf.data.size();
    if (view.byteOffset > buf_bytes || view.byteLength > buf_bytes - view.byteOffset)
        return r->fail(VB_E_INPUT, "%s: bufferView %d is past the end of buffer %d", what, view_index, view.buffer);
    /* count < 2^32 and stride <= 2^16 were checked by the caller: no overflow */
    const uint64_t span = count ? stride * (count - 1) + elem_bytes : 0;
    if (offset > view.byteLength || span > view.byteLength - offset)
        return r->fail(VB_E_INPUT, "%s: %llu bytes from offset %llu are past the end of bufferView %d (%llu bytes)",
                       what, (unsigned long long)span, (unsigned long long)offset, view_index,
                       (unsigned long long)view.byteLength);
    *out = buf.data.data() + view.byteOffset + offset;
    return VB_OK;
}

/* SPEC §3.2: the one checked path every attribute and index list is read through:
 * type and component checks, interleaving (byteStride), spans, normalized/quantized
 * decoding, sparse substitution, NaN/Inf.  min/max are not trusted (nor used). */
template <class T>
vb_result read_accessor(Reader* r, int index, Semantic sem, int want_type, const std::string& where,
                        std::vector<T>* out)
{
    const tinygltf::Model& m = r->model;
    char what[160];
    snprintf(what, sizeof(what), "accessor %d (%s)", index, where.c_str());
    if (index < 0 || (size_t)index >= m.accessors.size())
        return r->fail(VB_E_INPUT, "%s does not exist", what);
    const tinygltf::Accessor& acc = m.accessors[index];
    if (acc.type != want_type)
        return r->fail(VB_E_INPUT, "%s: type %s expected", what,
                       want_type == TINYGLTF_TYPE_SCALAR ? "SCALAR"
                       : want_type == TINYGLTF_TYPE_VEC2 ? "VEC2"
                       : want_type == TINYGLTF_TYPE_VEC3 ? "VEC3"
                                                         : "VEC4");
    const int ncomp = tinygltf::GetNumComponentsInType((uint32_t)acc.type);
    const int csize = component_bytes(acc.componentType);
    if (csize == 0 || !component_allowed(sem, acc.componentType, acc.normalized))
        return r->fail(VB_E_INPUT, "%s: componentType %d%s is not allowed here", what, acc.componentType,
                       acc.normalized ? " (normalized)" : "");
    if (acc.count > UINT32_MAX)
        return r->fail(VB_E_LIMIT, "%s: %zu elements is too many", what, acc.count);
    const uint64_t count = acc.count, elem = (uint64_t)csize * ncomp;
    /* without a bufferView no byte of the file backs the elements (zeros): at most as many
     * as the file has bytes, so that a 100-byte file cannot ask for gigabytes */
    if (acc.bufferView < 0 && count > r->input_bytes)
        return r->fail(VB_E_LIMIT, "%s: %llu elements without a bufferView in %llu bytes of glTF", what,
                       (unsigned long long)count, (unsigned long long)r->input_bytes);

    auto decode_into = [&](const uint8_t* src, uint64_t stride, uint64_t n, T* dst) {
        for (uint64_t e = 0; e < n; ++e)
            for (int c = 0; c < ncomp; ++c)
                dst[e * ncomp + c] = static_cast<T>(
                    decode_component(src + e * stride + (uint64_t)c * csize, acc.componentType, acc.normalized));
    };

    /* glTF 2.0 §3.6.2.1: without a bufferView the accessor is zeros (sparse may override) */
    if (acc.bufferView >= 0) {
        uint64_t stride = elem;
        if ((size_t)acc.bufferView < m.bufferViews.size() && m.bufferViews[acc.bufferView].byteStride)
            stride = m.bufferViews[acc.bufferView].byteStride;
        if (stride < elem)
            return r->fail(VB_E_INPUT, "%s: byteStride %llu is smaller than an element (%llu bytes)", what,
                           (unsigned long long)stride, (unsigned long long)elem);
        const uint8_t* src = nullptr;
        vb_result rc = checked_view(r, acc.bufferView, acc.byteOffset, stride, count, elem, what, &src);
        if (rc != VB_OK)
            return rc;
        out->assign((size_t)count * ncomp, T(0)); /* after the span check: count is backed by bytes */
        decode_into(src, stride, count, out->data());
    } else {
        out->assign((size_t)count * ncomp, T(0));
    }

    /* glTF 2.0 §3.6.2.3: sparse indices and values are tightly packed, indices strictly increasing */
    if (acc.sparse.isSparse) {
        const auto& sp = acc.sparse;
        const int ict = sp.indices.componentType;
        if (sp.count < 1 || (uint64_t)sp.count > count)
            return r->fail(VB_E_INPUT, "%s: sparse count %d is not in [1, %llu]", what, sp.count,
                           (unsigned long long)count);
        if (!component_allowed(SEM_INDICES, ict, false))
            return r->fail(VB_E_INPUT, "%s: sparse indices componentType %d is not allowed", what, ict);
        if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0)
            return r->fail(VB_E_INPUT, "%s: negative sparse byteOffset", what);
        const uint64_t isize = (uint64_t)component_bytes(ict), n = (uint64_t)sp.count;
        const uint8_t* isrc = nullptr;
        const uint8_t* vsrc = nullptr;
        vb_result rc =
            checked_view(r, sp.indices.bufferView, (uint64_t)sp.indices.byteOffset, isize, n, isize, what, &isrc);
        if (rc == VB_OK)
            rc = checked_view(r, sp.values.bufferView, (uint64_t)sp.values.byteOffset, elem, n, elem, what, &vsrc);
        if (rc != VB_OK)
            return rc;
        std::vector<T> values((size_t)n * ncomp);
        decode_into(vsrc, elem, n, values.data());
        uint64_t prev = 0;
        for (uint64_t s = 0; s < n; ++s) {
            const uint64_t at = (uint64_t)decode_component(isrc + s * isize, ict, false);
            if (at >= count || (s > 0 && at <= prev))
                return r->fail(VB_E_INPUT, "%s: sparse index %llu is out of range or not increasing", what,
                               (unsigned long long)at);
            std::copy(values.begin() + s * ncomp, values.begin() + (s + 1) * ncomp, out->begin() + at * ncomp);
            prev = at;
        }
    }

    if (acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
        for (size_t i = 0; i < out->size(); ++i)
            if (!std::isfinite((double)(*out)[i]))
                return r->fail(VB_E_INPUT, "%s: element %zu is not finite", what, i / ncomp);
    return VB_OK;
}

/* ---------------------------------------------------------------- transforms */

/* column-major 4x4: element (row, col) at [4 * col + row] */
struct Mat4 {
    double m[16];
};

Mat4 mat_identity()
{
    Mat4 r{};
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1.0;
    return r;
}

Mat4 mat_mul(const Mat4& a, const Mat4& b)
{
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) {
            double s = 0.0;
            for (int k = 0; k < 4; ++k)
                s += a.m[4 * k + row] * b.m[4 * c + k];
            r.m[4 * c + row] = s;
        }
    return r;
}

/* glTF 2.0 §3.5.2: matrix, or T * R * S */
vb_result node_matrix(Reader* r, int node_index, Mat4* out)
{
    const tinygltf::Node& n = r->model.nodes[node_index];
    Mat4 local = mat_identity();
    if (!n.matrix.empty()) {
        if (n.matrix.size() != 16)
            return r->fail(VB_E_INPUT, "node %d: matrix has %zu numbers, not 16", node_index, n.matrix.size());
        std::copy(n.matrix.begin(), n.matrix.end(), local.m);
    } else {
        if ((!n.translation.empty() && n.translation.size() != 3) || (!n.rotation.empty() && n.rotation.size() != 4) ||
            (!n.scale.empty() && n.scale.size() != 3))
            return r->fail(VB_E_INPUT, "node %d: translation/rotation/scale has the wrong length", node_index);
        double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
        std::copy(n.translation.begin(), n.translation.end(), t);
        std::copy(n.rotation.begin(), n.rotation.end(), q);
        std::copy(n.scale.begin(), n.scale.end(), s);
        /* unit quaternions are required; normalizing forgives rounding in the file */
        const double ql = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(ql > 0.0) || !std::isfinite(ql))
            return r->fail(VB_E_INPUT, "node %d: rotation is not a quaternion", node_index);
        const double x = q[0] / ql, y = q[1] / ql, z = q[2] / ql, w = q[3] / ql;
        const double rot[9] = {/* column-major rotation matrix of (x, y, z, w) */
                               1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                               2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                               2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
        for (int c = 0; c < 3; ++c)
            for (int row = 0; row < 3; ++row)
                local.m[4 * c + row] = rot[3 * c + row] * s[c];
        local.m[12] = t[0];
        local.m[13] = t[1];
        local.m[14] = t[2];
    }
    for (double v : local.m)
        if (!std::isfinite(v))
            return r->fail(VB_E_INPUT, "node %d: transform is not finite", node_index);
    *out = local;
    return VB_OK;
}

/* What a node's world matrix does to each kind of vertex data. */
struct Frame {
    Mat4 world;
    double cof[9]; /* cofactor matrix of the linear part, column-major: det * A^-T */
    double det;
};

Frame make_frame(const Mat4& w)
{
    Frame f;
    f.world = w;
    const double* c0 = &w.m[0];
    const double* c1 = &w.m[4];
    const double* c2 = &w.m[8];
    auto cross = [](const double* a, const double* b, double* o) {
        o[0] = a[1] * b[2] - a[2] * b[1];
        o[1] = a[2] * b[0] - a[0] * b[2];
        o[2] = a[0] * b[1] - a[1] * b[0];
    };
    /* columns of det * A^-T are c1 x c2, c2 x c0, c0 x c1 */
    cross(c1, c2, &f.cof[0]);
    cross(c2, c0, &f.cof[3]);
    cross(c0, c1, &f.cof[6]);
    f.det = c0[0] * f.cof[0] + c0[1] * f.cof[1] + c0[2] * f.cof[2];
    return f;
}

void normalize3(float* v)
{
    const double l = std::sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    if (l > 0.0 && std::isfinite(l)) {
        v[0] = (float)(v[0] / l);
        v[1] = (float)(v[1] / l);
        v[2] = (float)(v[2] / l);
    } else {
        v[0] = v[1] = v[2] = 0.0f;
    }
}

/* ---------------------------------------------------------------- building the mesh */

/* The vertices one node instance's primitives read with the same attribute accessors are
 * stored once (many exporters share one vertex set between primitives). */
struct VertexRange {
    uint32_t base = 0, count = 0;
    bool computed_normals = false;
    std::vector<uint32_t> prims; /* indices into Builder::prims using it */
};

struct Builder {
    std::vector<float> positions, normals, texcoords, tangents;
    std::vector<uint32_t> indices;
    std::vector<vb_primitive> prims;
    std::vector<VertexRange> ranges;
};

/* SPEC §2: a material using a tangent-space normal map: normalTexture, or any extension's
 * "...NormalTexture" (KHR_materials_clearcoat's clearcoatNormalTexture, ...). */
bool material_normal_map(const tinygltf::Material& mat, int* texcoord)
{
    /* KHR_texture_transform may override the texCoord set of a texture reference */
    auto set_of = [](int base, const tinygltf::Value* ext_transform) {
        if (ext_transform && ext_transform->IsObject() && ext_transform->Get("texCoord").IsNumber())
            return ext_transform->Get("texCoord").GetNumberAsInt();
        return base;
    };
    if (mat.normalTexture.index >= 0) {
        auto t = mat.normalTexture.extensions.find("KHR_texture_transform");
        *texcoord = set_of(mat.normalTexture.texCoord, t != mat.normalTexture.extensions.end() ? &t->second : nullptr);
        return true;
    }
    for (const auto& ext : mat.extensions) { /* std::map: sorted, deterministic */
        if (!ext.second.IsObject())
            continue;
        for (const std::string& key : ext.second.Keys()) {
            const size_t n = sizeof("NormalTexture") - 1;
            if (key.size() < n || key.compare(key.size() - n, n, "NormalTexture") != 0)
                continue;
            const tinygltf::Value& tex = ext.second.Get(key);
            if (!tex.IsObject() || !tex.Get("index").IsNumber() || tex.Get("index").GetNumberAsInt() < 0)
                continue;
            const int base = tex.Get("texCoord").IsNumber() ? tex.Get("texCoord").GetNumberAsInt() : 0;
            const tinygltf::Value* tt = nullptr;
            if (tex.Get("extensions").IsObject() && tex.Get("extensions").Has("KHR_texture_transform"))
                tt = &tex.Get("extensions").Get("KHR_texture_transform");
            *texcoord = set_of(base, tt);
            return true;
        }
    }
    return false;
}

int attribute(const tinygltf::Primitive& p, const std::string& name)
{
    auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
}

const char* mode_name(int mode)
{
    static const char* const names[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
    return mode >= 0 && mode < 4 ? names[mode] : "?";
}

/* Reads the vertices of one attribute set, transformed to scene space. */
vb_result read_vertices(Reader* r, Builder* b, const Frame& f, const std::string& where, int pos_acc, int nrm_acc,
                        int uv_acc, int tan_acc, VertexRange* range)
{
    std::vector<float> pos, nrm, uv, tan;
    vb_result rc = read_accessor(r, pos_acc, SEM_POSITION, TINYGLTF_TYPE_VEC3, where + " POSITION", &pos);
    const size_t n = pos.size() / 3;
    if (rc == VB_OK && nrm_acc >= 0)
        rc = read_accessor(r, nrm_acc, SEM_NORMAL, TINYGLTF_TYPE_VEC3, where + " NORMAL", &nrm);
    if (rc == VB_OK && uv_acc >= 0)
        rc = read_accessor(r, uv_acc, SEM_TEXCOORD, TINYGLTF_TYPE_VEC2, where + " TEXCOORD", &uv);
    if (rc == VB_OK && tan_acc >= 0)
        rc = read_accessor(r, tan_acc, SEM_TANGENT, TINYGLTF_TYPE_VEC4, where + " TANGENT", &tan);
    if (rc != VB_OK)
        return rc;
    if ((nrm_acc >= 0 && nrm.size() != 3 * n) || (uv_acc >= 0 && uv.size() != 2 * n) ||
        (tan_acc >= 0 && tan.size() != 4 * n))
        return r->fail(VB_E_INPUT, "%s: attributes have different counts", where.c_str());
    if (b->positions.size() / 3 + n > UINT32_MAX)
        return r->fail(VB_E_LIMIT, "more than 2^32 vertices");

    range->base = (uint32_t)(b->positions.size() / 3);
    range->count = (uint32_t)n;
    range->computed_normals = nrm_acc < 0;
    const double* M = f.world.m;
    const double sgn = f.det < 0 ? -1.0 : 1.0;
    for (size_t v = 0; v < n; ++v) {
        const double p[3] = {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]};
        for (int row = 0; row < 3; ++row)
            b->positions.push_back((float)(M[row] * p[0] + M[4 + row] * p[1] + M[8 + row] * p[2] + M[12 + row]));
        /* normals by the inverse transpose (sgn * cofactor: same direction), renormalized */
        float nv[3] = {0, 0, 0};
        if (nrm_acc >= 0) {
            for (int row = 0; row < 3; ++row)
                nv[row] = (float)(sgn * (f.cof[row] * nrm[3 * v] + f.cof[3 + row] * nrm[3 * v + 1] +
                                         f.cof[6 + row] * nrm[3 * v + 2]));
            normalize3(nv);
        }
        b->normals.insert(b->normals.end(), nv, nv + 3);
        if (r->opt.want_texcoords) {
            b->texcoords.push_back(uv_acc >= 0 ? uv[2 * v] : 0.0f);
            b->texcoords.push_back(uv_acc >= 0 ? uv[2 * v + 1] : 0.0f);
        }
        if (r->opt.want_tangents) {
            /* tangents are directions: the linear part, renormalized; a mirroring transform
             * flips the bitangent cross(n, t) * w, so w takes the determinant's sign */
            float tv[4] = {0, 0, 0, 0};
            if (tan_acc >= 0) {
                for (int row = 0; row < 3; ++row)
                    tv[row] = (float)(M[row] * tan[4 * v] + M[4 + row] * tan[4 * v + 1] + M[8 + row] * tan[4 * v + 2]);
                normalize3(tv);
                tv[3] = (float)((tan[4 * v + 3] < 0 ? -1.0 : 1.0) * sgn); /* glTF: w is +-1 */
            }
            b->tangents.insert(b->tangents.end(), tv, tv + 4);
        }
    }
    return VB_OK;
}

/* Appends the triangles of one primitive (glTF 2.0 §3.7.2.1 topology), in global indices. */
vb_result append_triangles(Reader* r, Builder* b, const tinygltf::Primitive& p, const std::string& where,
                           const VertexRange& range, bool flip)
{
    std::vector<uint32_t> idx;
    if (p.indices >= 0) {
        vb_result rc = read_accessor(r, p.indices, SEM_INDICES, TINYGLTF_TYPE_SCALAR, where + " indices", &idx);
        if (rc != VB_OK)
            return rc;
        for (size_t i = 0; i < idx.size(); ++i)
            if (idx[i] >= range.count)
                return r->fail(VB_E_INPUT, "%s: index %u at %zu is out of range (%u vertices)", where.c_str(), idx[i],
                               i, range.count);
    } else {
        idx.resize(range.count);
        for (uint32_t i = 0; i < range.count; ++i)
            idx[i] = i;
    }
    const size_t n = idx.size();
    auto emit = [&](uint32_t a, uint32_t c1, uint32_t c2, bool skip_degenerate) {
        if (skip_degenerate && (a == c1 || a == c2 || c1 == c2))
            return; /* strip/fan stitching */
        /* glTF 2.0 §3.7.2.1: a negative determinant makes front faces clockwise; swapping
         * keeps every scene-space triangle counter-clockwise (computed normals point out) */
        if (flip)
            std::swap(c1, c2);
        b->indices.push_back(range.base + a);
        b->indices.push_back(range.base + c1);
        b->indices.push_back(range.base + c2);
    };
    switch (p.mode) {
    case TINYGLTF_MODE_TRIANGLES:
        if (n % 3)
            return r->fail(VB_E_INPUT, "%s: %zu indices is not a multiple of 3", where.c_str(), n);
        for (size_t i = 0; i + 2 < n; i += 3)
            emit(idx[i], idx[i + 1], idx[i + 2], false);
        break;
    case TINYGLTF_MODE_TRIANGLE_STRIP:
        for (size_t i = 0; i + 2 < n; ++i) /* p_i = {v_i, v_(i+1+i%2), v_(i+2-i%2)} */
            emit(idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2], true);
        break;
    case TINYGLTF_MODE_TRIANGLE_FAN:
        for (size_t i = 0; i + 2 < n; ++i) /* p_i = {v_(i+1), v_(i+2), v_0} */
            emit(idx[i + 1], idx[i + 2], idx[0], true);
        break;
    }
    if (b->indices.size() / 3 > UINT32_MAX)
        return r->fail(VB_E_LIMIT, "more than 2^32 triangles");
    return VB_OK;
}

/* One node instance: each of its mesh's primitives becomes a vb_primitive. */
vb_result add_instance(Reader* r, Builder* b, int node_index, const Frame& f)
{
    const tinygltf::Model& m = r->model;
    const int mesh_index = m.nodes[node_index].mesh;
    if ((size_t)mesh_index >= m.meshes.size())
        return r->fail(VB_E_INPUT, "node %d: mesh %d does not exist", node_index, mesh_index);
    const tinygltf::Mesh& mesh = m.meshes[mesh_index];
    std::map<std::vector<int>, size_t> shared; /* attribute accessors -> index into b->ranges */

    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
        const tinygltf::Primitive& p = mesh.primitives[pi];
        char where_buf[64];
        snprintf(where_buf, sizeof(where_buf), "mesh %d primitive %zu", mesh_index, pi);
        const std::string where = where_buf;

        if (p.material < -1 || p.material >= (int)m.materials.size())
            return r->fail(VB_E_INPUT, "%s: material %d does not exist", where.c_str(), p.material);
        int nm_set = 0;
        const bool normal_map = p.material >= 0 && material_normal_map(m.materials[p.material], &nm_set);

        if (p.mode >= TINYGLTF_MODE_POINTS && p.mode <= TINYGLTF_MODE_LINE_STRIP) {
            /* SPEC §2 selects triangle primitives; --all-primitives widens that to all
             * triangle primitives, so only a normal-mapped point/line primitive is one the
             * user expected to be baked */
            if (r->opt.for_bake && normal_map)
                return r->fail(VB_E_UNSUPPORTED, "%s uses mode %s (%d): only triangles can be baked", where.c_str(),
                               mode_name(p.mode), p.mode);
            r->info->primitives_skipped++;
            continue;
        }
        if (p.mode < TINYGLTF_MODE_TRIANGLES || p.mode > TINYGLTF_MODE_TRIANGLE_FAN)
            return r->fail(VB_E_INPUT, "%s: unknown mode %d", where.c_str(), p.mode);

        vb_primitive prim{};
        prim.material = p.material;
        prim.mesh = mesh_index;
        prim.node = node_index;
        const bool selected = normal_map || r->opt.all_primitives;
        prim.flags = (normal_map ? (uint32_t)VB_PRIM_NORMAL_MAP : 0u) | (selected ? (uint32_t)VB_PRIM_SELECTED : 0u);
        prim.texcoord_set = r->opt.uv_set_given ? r->opt.uv_set : nm_set;

        const int pos_acc = attribute(p, "POSITION");
        if (pos_acc < 0)
            return r->fail(VB_E_INPUT, "%s has no POSITION", where.c_str());
        int uv_acc = -1, tan_acc = -1;
        if (r->opt.want_texcoords) {
            uv_acc = attribute(p, "TEXCOORD_" + std::to_string(prim.texcoord_set));
            if (uv_acc < 0 && selected && r->opt.want_texcoords == 2)
                r->uv_missing = true;
            else if (uv_acc < 0 && selected)
                return r->fail(VB_E_INPUT, "%s has no TEXCOORD_%d", where.c_str(), prim.texcoord_set);
        }
        if (r->opt.want_tangents) {
            tan_acc = attribute(p, "TANGENT");
            if (tan_acc < 0 && selected)
                return r->fail(VB_E_INPUT, "%s has no TANGENT", where.c_str());
        }
        const std::vector<int> key = {pos_acc, attribute(p, "NORMAL"), uv_acc, tan_acc};
        auto it = shared.find(key);
        if (it == shared.end()) {
            VertexRange range;
            vb_result rc = read_vertices(r, b, f, where, key[0], key[1], key[2], key[3], &range);
            if (rc != VB_OK)
                return rc;
            b->ranges.push_back(range);
            it = shared.emplace(key, b->ranges.size() - 1).first;
        }
        VertexRange& range = b->ranges[it->second];
        prim.first_triangle = (uint32_t)(b->indices.size() / 3);
        vb_result rc = append_triangles(r, b, p, where, range, f.det < 0);
        if (rc != VB_OK)
            return rc;
        prim.triangle_count = (uint32_t)(b->indices.size() / 3 - prim.first_triangle);
        range.prims.push_back((uint32_t)b->prims.size());
        b->prims.push_back(prim);
        r->info->primitives++;
        if (selected)
            r->info->primitives_selected++;
    }
    return VB_OK;
}

/* SPEC §3.2: the default scene (`scene`, else scene 0, else every root node), depth first. */
vb_result walk_scene(Reader* r, Builder* b)
{
    const tinygltf::Model& m = r->model;
    std::vector<int> roots;
    if (m.defaultScene >= 0 || !m.scenes.empty()) {
        const int s = m.defaultScene >= 0 ? m.defaultScene : 0;
        if ((size_t)s >= m.scenes.size())
            return r->fail(VB_E_INPUT, "scene %d does not exist", s);
        roots = m.scenes[s].nodes;
    } else {
        std::vector<char> is_child(m.nodes.size(), 0);
        for (const tinygltf::Node& n : m.nodes)
            for (int c : n.children)
                if (c >= 0 && (size_t)c < m.nodes.size())
                    is_child[c] = 1;
        for (size_t i = 0; i < m.nodes.size(); ++i)
            if (!is_child[i])
                roots.push_back((int)i);
    }

    /* an explicit stack: node chains in files can be deeper than the C stack; the depth is
     * bounded too (man page LIMITS), as a product of that many matrices means nothing */
    struct Item {
        int node;
        unsigned depth;
        Mat4 parent;
    };
    std::vector<Item> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it)
        stack.push_back({*it, 1, mat_identity()});
    std::vector<char> visited(m.nodes.size(), 0);
    while (!stack.empty()) {
        const int n = stack.back().node;
        const unsigned depth = stack.back().depth;
        const Mat4 parent = stack.back().parent;
        stack.pop_back();
        if (n < 0 || (size_t)n >= m.nodes.size())
            return r->fail(VB_E_INPUT, "node %d does not exist", n);
        if (depth > kMaxNodeDepth)
            return r->fail(VB_E_INPUT, "node %d: the scene graph is deeper than %u levels", n, kMaxNodeDepth);
        /* glTF 2.0 §3.5.1: nodes form disjoint trees; this also stops cycles */
        if (visited[n])
            return r->fail(VB_E_INPUT, "node %d is reached twice (a node has one parent at most)", n);
        visited[n] = 1;
        Mat4 local = mat_identity();
        vb_result rc = node_matrix(r, n, &local);
        if (rc != VB_OK)
            return rc;
        const Mat4 world = mat_mul(parent, local);
        if (m.nodes[n].mesh >= 0) {
            rc = add_instance(r, b, n, make_frame(world));
            if (rc != VB_OK)
                return rc;
        }
        const std::vector<int>& ch = m.nodes[n].children;
        for (auto it = ch.rbegin(); it != ch.rend(); ++it)
            stack.push_back({*it, depth + 1, world});
    }
    return VB_OK;
}

/* Area-weighted normals (vb_mesh_compute_normals) for each vertex range without NORMAL,
 * from the scene-space triangles of every primitive using it. */
void compute_missing_normals(Builder* b, int* any)
{
    for (const VertexRange& range : b->ranges) {
        if (!range.computed_normals || range.count == 0)
            continue;
        *any = 1;
        std::vector<uint32_t> local;
        for (uint32_t pi : range.prims) {
            const vb_primitive& p = b->prims[pi];
            for (size_t i = 3 * (size_t)p.first_triangle; i < 3 * ((size_t)p.first_triangle + p.triangle_count); ++i)
                local.push_back(b->indices[i] - range.base);
        }
        vb_mesh view{};
        view.vertex_count = range.count;
        view.positions = &b->positions[3 * (size_t)range.base];
        view.normals = &b->normals[3 * (size_t)range.base];
        view.triangle_count = local.size() / 3;
        view.indices = local.data();
        vb_mesh_compute_normals(&view);
    }
}

vb_result build_mesh(Reader* r, vb_mesh** out)
{
    Builder b;
    vb_result rc = walk_scene(r, &b);
    if (rc != VB_OK)
        return rc;
    int computed = 0;
    compute_missing_normals(&b, &computed);

    vb_mesh* mesh = nullptr;
    const size_t nv = b.positions.size() / 3;
    rc = vb_mesh_create(nv, b.indices.size() / 3, b.prims.size(), r->opt.want_texcoords && !r->uv_missing,
                        r->opt.want_tangents, &mesh, r->err);
    if (rc != VB_OK)
        return rc;
    std::copy(b.positions.begin(), b.positions.end(), mesh->positions);
    std::copy(b.normals.begin(), b.normals.end(), mesh->normals);
    if (mesh->texcoords)
        std::copy(b.texcoords.begin(), b.texcoords.end(), mesh->texcoords);
    std::copy(b.tangents.begin(), b.tangents.end(), mesh->tangents);
    std::copy(b.indices.begin(), b.indices.end(), mesh->indices);
    std::copy(b.prims.begin(), b.prims.end(), mesh->primitives);
    mesh->normals_computed = computed;
    *out = mesh;
    return VB_OK;
}

vb_result read_gltf(Reader* r, const uint8_t* data, size_t size, vb_mesh** out)
{
    if (size > UINT32_MAX)
        return r->fail(VB_E_LIMIT, "larger than 4 GiB");
    const bool glb = size >= 4 && memcmp(data, "glTF", 4) == 0;
    const char* text = nullptr;
    size_t len = 0;
    vb_result rc = json_text(r, data, size, glb, &text, &len);
    if (rc != VB_OK)
        return rc;
    /* before nlohmann and tinygltf: tinygltf converts JSON to its Value recursively */
    rc = vb_json_check_depth(text, len, r->name, r->err);
    if (rc != VB_OK)
        return rc;
    json doc;
    try {
        doc = json::parse(text, text + len);
    } catch (const json::exception& e) {
        return r->fail(VB_E_INPUT, "invalid JSON: %s", e.what());
    }
    rc = prepass(r, doc);
    if (rc != VB_OK)
        return rc;
    doc = json(); /* tinygltf parses its own copy */

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(ignore_image, nullptr);
    tinygltf::FsCallbacks fs = {fs_file_exists, fs_expand, fs_read, fs_write, r};
    loader.SetFsCallbacks(fs);
    std::string terr, twarn;
    const bool ok = glb ? loader.LoadBinaryFromMemory(&r->model, &terr, &twarn, data, (unsigned)size, kBaseMarker)
                        : loader.LoadASCIIFromString(&r->model, &terr, &twarn, text, (unsigned)len, kBaseMarker);
    if (r->fs_err.code != VB_OK)
        return vb_error_set(r->err, r->fs_err.code, "%s", r->fs_err.msg);
    if (!ok) {
        /* tinygltf names files by the path it resolved: show the real directory */
        std::string msg = vbmesh::first_line(terr, "tinygltf could not load it");
        const std::string dir = r->base_dir ? r->base_dir : "";
        for (size_t at; (at = msg.find(kBaseMarker)) != std::string::npos;)
            msg.replace(at, sizeof(kBaseMarker) - 1, dir);
        return r->fail(VB_E_INPUT, "%s", msg.c_str());
    }
    r->input_bytes = size;
    for (const tinygltf::Buffer& b : r->model.buffers)
        r->input_bytes += b.data.size();
    return build_mesh(r, out);
}

/* vbmesh::guarded, with nlohmann's exceptions (the pre-pass reads the JSON) input errors. */
template <class F> vb_result guarded(const char* name, vb_error* err, F fn)
{
    return vbmesh::guarded(name, err, [&]() {
        try {
            return fn();
        } catch (const nlohmann::json::exception& e) {
            return vb_error_set(err, VB_E_INPUT, "%s: %s", name, e.what());
        }
    });
}

} /* namespace */

extern "C" {

vb_result vbm_gltf_read_memory(const void* data, size_t size, const char* name, const char* base_dir,
                               const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info, vb_error* err)
{
    *out = NULL;
    if (!name)
        name = "<memory>";
    vb_mesh_info local_info;
    memset(&local_info, 0, sizeof(local_info));
    if (!info)
        info = &local_info;
    memset(info, 0, sizeof(*info));
    return guarded(name, err, [&]() {
        Reader r;
        r.name = name;
        r.base_dir = base_dir;
        if (opt)
            r.opt = *opt;
        else
            memset(&r.opt, 0, sizeof(r.opt));
        r.info = info;
        r.err = err;
        memset(&r.fs_err, 0, sizeof(r.fs_err));
        return read_gltf(&r, static_cast<const uint8_t*>(data), size, out);
    });
}

vb_result vbm_gltf_read(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_mesh_info* info,
                        vb_error* err)
{
    return vbmesh::read_file(path, opt, out, err, [&](const uint8_t* data, size_t size, const char* dir) {
        return vbm_gltf_read_memory(data, size, path, dir, opt, out, info, err);
    });
}

/* The module's one exported symbol (io_module.h). */
const vb_mesh_module* vb_mesh_module_table(void)
{
    static const vb_mesh_module table = {
        {VB_MODULE_ABI, VB_MODULE_LAYOUT, VB_VERSION_STRING, vbm_guard_uncaught},
        vbm_gltf_read,
        vbm_gltf_read_memory,
        vbm_obj_read,
        vbm_obj_read_memory,
    };
    return &table;
}

} /* extern "C" */
