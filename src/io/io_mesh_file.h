/* This file is part of volbake; see vb.h for version/license details */
/* Private to the two mesh adapters (io_gltf.cpp, io_obj.cpp): what their readers of a file
 * by path share. */
#ifndef VB_IO_MESH_FILE_H
#define VB_IO_MESH_FILE_H

#include "io_internal.h"

#include <cstring>
#include <exception>
#include <new>
#include <string>

namespace vbmesh {

/* The directory a path's relative references (buffer URIs, mtllib) resolve in. */
inline std::string dir_of(const char* path)
{
    const char* slash = strrchr(path, '/');
    if (!slash)
        return ".";
    if (slash == path)
        return "/";
    return std::string(path, (size_t)(slash - path));
}

/* Whether a relative reference has a ".." segment (a slash or a backslash separates): the glTF
 * URIs' and mtllib's confinement to the asset's directory refuses any, lexically. */
inline bool has_parent_segment(const std::string& s)
{
    size_t start = 0;
    while (start <= s.size()) {
        size_t end = s.find_first_of("/\\", start);
        if (end == std::string::npos)
            end = s.size();
        if (s.compare(start, end - start, "..") == 0)
            return true;
        start = end + 1;
    }
    return false;
}

/* The first line of a parser library's error text; if_empty when it has none. */
inline std::string first_line(const std::string& s, const char* if_empty)
{
    std::string l = s.substr(0, s.find('\n'));
    return l.empty() ? std::string(if_empty) : l;
}

/* Runs fn, turning every exception into a vb_result at the extern "C" boundary (STYLE). */
template <class F> vb_result guarded(const char* name, vb_error* err, F fn)
{
    try {
        return fn();
    } catch (const std::bad_alloc&) {
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", name);
    } catch (const std::exception& e) {
        return vb_error_set(err, VB_E_INTERNAL, "%s: unexpected exception: %s", name, e.what());
    } catch (...) {
        return vb_error_set(err, VB_E_INTERNAL, "%s: unexpected exception", name);
    }
}

/* A mesh file by path: its bytes (vb__mesh_file_read: opt's size limit and on_file hook),
 * then parse(data, size, dir), dir the path's directory, an adapter's reader from memory,
 * which turns its own exceptions into results (guarded). */
template <class F>
vb_result read_file(const char* path, const vb_mesh_read_options* opt, vb_mesh** out, vb_error* err, F parse)
{
    *out = NULL;
    uint8_t* data = NULL;
    size_t size = 0;
    vb_result rc = vb__mesh_file_read(path, opt, &data, &size, err);
    if (rc != VB_OK)
        return rc;
    rc = guarded(path, err, [&]() {
        const std::string dir = dir_of(path);
        return parse(data, size, dir.c_str());
    });
    vb_free(data);
    return rc;
}

} /* namespace vbmesh */

#endif
