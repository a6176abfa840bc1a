/* This file is part of volbake; see vb.h for version/license details */
/* A volbake-written .vdb read without OpenVDB: the stamp check and one file metadata
 * string, for the up-to-date check (SPEC §5), which must not parse a grid (a corrupt
 * existing output would crash the library before every bake).
 *
 * volbake's writer replaces the random header UUID by a hash of the file's other bytes
 * (io_vdb.cpp, uuid_clear and uuid_stamp: the UUID's 36 bytes set to '0', vb_hash64 with two seeds,
 * formatted 8-4-4-4-12 with the version 8 and variant bits).  A file whose UUID matches
 * is byte for byte what volbake wrote, so its metadata can be trusted; any other file
 * (another writer, one flipped bit, truncation) is "not stamped" and simply rebuilt.
 * Header (format >= 222): magic (8), format, library major, minor (4 each), has-offsets
 * (1), UUID (36), file metadata count (4), then (name, type, byte count, value) entries,
 * strings as a 4-byte length and bytes. */
#define _POSIX_C_SOURCE 200809L
#include "../vb.h"
#include "io_internal.h"

#include <stdio.h>
#include <string.h>

#define UUID_OFFSET 21
#define UUID_SIZE 36

/* The UUID volbake's writer puts in `bytes` (whose UUID field is all '0'). */
static void stamp_for(const uint8_t* bytes, size_t size, char uuid[UUID_SIZE + 1])
{
    const uint64_t h0 = vb_hash64(bytes, size, 0x76647575696431ull), h1 = vb_hash64(bytes, size, 0x76647575696432ull);
    char hex[33];
    snprintf(hex, sizeof(hex), "%016llx%016llx", (unsigned long long)h0, (unsigned long long)h1);
    hex[12] = '8';
    hex[16] = "89ab"[(hex[16] >= 'a' ? hex[16] - 'a' + 10 : hex[16] - '0') & 3];
    snprintf(uuid, UUID_SIZE + 1, "%.8s-%.4s-%.4s-%.4s-%.12s", hex, hex + 8, hex + 12, hex + 16, hex + 20);
}

static uint32_t le32(const uint8_t* p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The stamp check and up to n keys in one read of the file (the up-to-date check wants
 * volbake.inputs and VB_MESH_FILES_KEY: the stamp hashes every byte, once). */
vb_result vb_vdb_stamped_keys(const char* path, size_t n, const char* const* keys, char** bufs, const size_t* buf_sizes,
                              int* found, vb_error* err)
{
    for (size_t k = 0; k < n; ++k)
        found[k] = 0;
    uint8_t* data = NULL;
    size_t size = 0;
    vb_result r = vb_file_read_all(path, 0, &data, &size, err);
    if (r != VB_OK)
        return r;
    static const uint8_t magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0}; /* OPENVDB_MAGIC as an int64 */
    if (size < UUID_OFFSET + UUID_SIZE + 4 || memcmp(data, magic, 8) != 0 || le32(data + 8) < 222) {
        vb_free(data);
        return vb_error_set(err, VB_E_INPUT, "%s: not an OpenVDB file written by volbake", path);
    }
    char stored[UUID_SIZE + 1], want[UUID_SIZE + 1];
    memcpy(stored, data + UUID_OFFSET, UUID_SIZE);
    stored[UUID_SIZE] = 0;
    memset(data + UUID_OFFSET, '0', UUID_SIZE);
    stamp_for(data, size, want);
    if (strcmp(stored, want) != 0) {
        vb_free(data);
        return vb_error_set(err, VB_E_INPUT, "%s: not stamped by volbake (another writer, or a corrupt file)", path);
    }
    /* the file metadata, every length checked against what is left */
    size_t pos = UUID_OFFSET + UUID_SIZE;
    const uint32_t count = le32(data + pos);
    pos += 4;
    int ok = 1;
    size_t left = n; /* the walk stops when every key is found */
    for (uint32_t i = 0; ok && left && i < count; ++i) {
        size_t field[3][2]; /* name, type, value: (offset, length) */
        for (int k = 0; k < 3 && ok; ++k) {
            ok = size - pos >= 4;
            const size_t len = ok ? le32(data + pos) : 0;
            ok = ok && len <= size - pos - 4;
            field[k][0] = pos + 4;
            field[k][1] = len;
            pos += ok ? 4 + len : 0;
        }
        for (size_t k = 0; ok && k < n; ++k)
            if (!found[k] && field[0][1] == strlen(keys[k]) && !memcmp(data + field[0][0], keys[k], field[0][1]) &&
                field[1][1] == 6 && !memcmp(data + field[1][0], "string", 6)) {
                const size_t len = field[2][1] < buf_sizes[k] ? field[2][1] : (buf_sizes[k] ? buf_sizes[k] - 1 : 0);
                if (buf_sizes[k]) {
                    memcpy(bufs[k], data + field[2][0], len);
                    bufs[k][len] = 0;
                }
                found[k] = 1;
                left--;
            }
    }
    vb_free(data);
    if (!ok)
        return vb_error_set(err, VB_E_INPUT, "%s: corrupt file metadata", path);
    return VB_OK;
}

vb_result vb_vdb_stamped_key(const char* path, const char* key, char* buf, size_t buf_size, int* found, vb_error* err)
{
    return vb_vdb_stamped_keys(path, 1, &key, &buf, &buf_size, found, err);
}
