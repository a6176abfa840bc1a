/* This file is part of volbake; see vb.h for version/license details */
/* Plumbing of the io layer shared with the layers above it (pipeline, cli, tests), kept
 * out of the public API (src/vb.h): the JSON text builder, the KTX2 header layout, the
 * terminate hook and the OpenVDB bench baseline. */
#ifndef VB_IO_INTERNAL_H
#define VB_IO_INTERNAL_H

#include "../vb.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- mesh files (src/io/io_file.c): the whole file, handed to opt->on_file (every file a
 * reader reads is compared with the outputs: issue 10) before it is parsed */
vb_result vb__mesh_file_read(const char* path, const vb_mesh_read_options* opt, uint8_t** data, size_t* size,
                             vb_error* err);

/* ---- the files a bake's mesh read, stored in its output for the up-to-date check
 * (src/pipeline/bake.c, issue 13): a .ktx2 key, a .vdb file metadata string, "mesh_files" in
 * a .raw's .json.  A longer value is neither written nor read. */
#define VB_MESH_FILES_KEY "volbake.meshFiles"
#define VB_MESH_FILES_MAX_VALUE ((size_t)64 << 10)
/* ---- what the magnitude of w holds (README "Near chart borders"; src/core/border.c):
 * written by every bake output (a .ktx2 key, .vdb file metadata, a flipbook sidecar's
 * metadata, "w_code" in a .raw's .json) so that a loader knows how to decode |w|.  A file
 * without the key was baked before it: its |w| may hold any of the three. */
#define VB_W_CODE_KEY "volbake.wCode"
#define VB_W_CODE_SIGN "sign"               /* |w| = 1 (0 = empty): w is the handedness alone */
#define VB_W_CODE_SIDE "side"               /* |w| = 0.5 + s / 4: the seam side s in [0, 2] */
#define VB_W_CODE_SIDE_HEIGHT "side+height" /* |w| = 0.5 + (32 sc + hc) / 2048: side and height */
/* src/io/io_vdb_stamp.c: vb_vdb_stamped_key for n keys in one read (found[k], bufs[k]) */
vb_result vb_vdb_stamped_keys(const char* path, size_t n, const char* const* keys, char** bufs, const size_t* buf_sizes,
                              int* found, vb_error* err);

/* ---- text building for JSON reports (src/io/json_out.c) */
typedef struct vb_sb {
    char* data; /* NUL-terminated, vb_malloc'ed; NULL after an allocation failure */
    size_t len, cap;
    int failed;
    int depth;           /* nesting, for commas */
    uint32_t need_comma; /* bit d: the next item at depth d needs a comma */
} vb_sb;
void vb_sb_printf(vb_sb* sb, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void vb_sb_bytes(vb_sb* sb, const void* bytes, size_t n); /* any bytes (a NUL kept after them) */
void vb_sb_json_string(vb_sb* sb, const char* s);         /* s as a JSON string, escaped */
void vb_sb_free(vb_sb* sb);
/* JSON helpers: key may be NULL inside arrays; strings are escaped. */
void vb_json_begin(vb_sb* sb, const char* key, char open); /* '{' or '[' */
void vb_json_end(vb_sb* sb, char close);
void vb_json_str(vb_sb* sb, const char* key, const char* value);
void vb_json_u64(vb_sb* sb, const char* key, uint64_t value);
void vb_json_i64(vb_sb* sb, const char* key, int64_t value);
void vb_json_num(vb_sb* sb, const char* key, double value); /* non-finite -> null */
void vb_json_bool(vb_sb* sb, const char* key, int value);
/* Inserts pre-built JSON text as a value. */
void vb_json_raw(vb_sb* sb, const char* key, const char* json);

/* The KTX 2.0 header, level 0 entry and basic DFD, as stored (no validation of the
 * values beyond what is needed to read them). */
typedef struct vb_ktx2_sample {
    uint32_t bit_offset, bit_length; /* bit_length as a count (the file stores it - 1) */
    uint32_t channel;                /* 0 R, 1 G, 2 B, 15 A (RGBSDA) */
    uint32_t qualifiers;             /* 0x40 SIGNED, 0x80 FLOAT, 0x20 EXPONENT, 0x10 LINEAR */
    uint32_t position;               /* samplePosition0..3, one byte each */
    uint32_t lower, upper;
} vb_ktx2_sample;

#define VB_KTX2_MAX_SAMPLES 16
typedef struct vb_ktx2_header {
    uint32_t vk_format, type_size;
    uint32_t pixel_width, pixel_height, pixel_depth, layer_count, face_count, level_count;
    uint32_t supercompression; /* 0 none, 1 BasisLZ, 2 zstd, 3 zlib */
    uint32_t dfd_offset, dfd_length, kvd_offset, kvd_length;
    uint64_t sgd_offset, sgd_length;
    uint64_t level_offset, level_length, level_uncompressed; /* level 0 */
    int has_dfd;                                             /* 1: a DFD with a basic block was read from dfd_offset */
    uint32_t dfd_total;                                      /* dfdTotalSize */
    uint32_t dfd_vendor, dfd_type, dfd_version, dfd_block_size;
    uint32_t color_model, primaries, transfer, flags;
    uint32_t texel_block[4]; /* texelBlockDimension0..3 as counts (stored - 1) */
    uint32_t bytes_plane[8];
    uint32_t sample_count; /* from the block size; samples[] holds the first 16 */
    vb_ktx2_sample samples[VB_KTX2_MAX_SAMPLES];
} vb_ktx2_header;

/* The value of one key of a KTX2 file, reading only the header and key/value data (at most
 * 1 MiB; past it VB_E_LIMIT); *found = 0 when the key is absent. */
vb_result vb_ktx2_read_key(const char* path, const char* key, char* buf, size_t buf_size, int* found, vb_error* err);
/* Parses a KTX2 file's header and DFD; VB_E_INPUT if it is not KTX 2.0 or truncated. */
vb_result vb_ktx2_parse_header(const void* data, size_t size, const char* name, vb_ktx2_header* out, vb_error* err);
typedef enum vb_ktx2_field {
    VB_KTX2_VK_FORMAT = 0, /* "VK_FORMAT_R8G8B8A8_SNORM" (volbake's four and some common others) */
    VB_KTX2_SCHEME,        /* "none", "BasisLZ", "zstd", "zlib" */
    VB_KTX2_COLOR_MODEL,   /* "RGBSDA", ... */
    VB_KTX2_PRIMARIES,     /* "BT709", ... */
    VB_KTX2_TRANSFER,      /* "linear", "sRGB", ... */
} vb_ktx2_field;
/* A name for a header or DFD value; one without a name is printed as its number into
 * buf (>= 32 bytes), which is returned. */
const char* vb_ktx2_value_name(vb_ktx2_field field, uint32_t value, char* buf, size_t buf_size);

/* ---- a dense texture's bytes a slab of z slices at a time (src/io/io_ktx2.c, used by the
 * .raw writer): its own (tex->data) or packed from slabs into one slab-sized buffer, so
 * that a dense output is never whole in memory (issue 13).  init returns 0 out of memory;
 * next returns NULL at the end; free s->buf after. */
typedef struct vb_slab_reader {
    const vb_texture* tex;
    vb_texture_slabs* slabs;
    size_t slice_bytes;
    uint32_t step, z; /* slices a slab, the next slice */
    uint8_t* buf;
} vb_slab_reader;
int vb__slab_reader_init(vb_slab_reader* s, const vb_texture* tex, vb_texture_slabs* slabs);
const uint8_t* vb__slab_reader_next(vb_slab_reader* s, size_t* size);
/* Every slab to sink in order, each written on a thread while the next is packed (sink
 * returns 0 with err set to stop; the result is that error). */
typedef int (*vb_slab_sink)(void* user, const uint8_t* p, size_t n, vb_error* err);
vb_result vb__slab_reader_drain(vb_slab_reader* s, vb_slab_sink sink, void* user, vb_error* err);
/* The sink into a file (user: a vb_file_sink; path names it in the error), counting bytes */
typedef struct vb_file_sink {
    FILE* f;
    const char* path;
    uint64_t written;
} vb_file_sink;
int vb__file_sink_write(void* user, const uint8_t* p, size_t n, vb_error* err);

/* ---- start-up (src/io/io_terminate.cpp) */
/* Makes an exception that escapes every adapter (e.g. bad_alloc on a library's thread)
 * remove the temporaries and exit 5 (memory) or 3 with one line, instead of aborting
 * (src/io/io_terminate.cpp).  Call once at start-up. */
void vb_guard_uncaught(void);

/* ---- bench baseline (src/io/io_vdb_bench.cpp, used by src/pipeline/bench.c) */
/* Median seconds of openvdb::tools::gradient on a dense n^3 FloatGrid holding u
 * (x fastest), over `repeats` runs, at OpenVDB's default threading. */
vb_result vb_vdb_bench_gradient(const float* u, int n, int repeats, double* median_seconds, vb_error* err);
/* The read and write floors of bench table 8: OpenVDB's own read of `path` into its trees
 * (seconds) and the write of those grids to `out_path` (ZIP + active mask, as volbake writes) */
vb_result vb_vdb_bench_read_write(const char* path, const char* out_path, double* read_s, double* write_s,
                                  vb_error* err);

/* PNG (io_png.c): the spec's 31-bit sides; an 8 or 16-bit RGBA image (rows top to bottom,
 * 16-bit samples in host order) encoded into *data (vb_free it): the flipbook writer. */
#define VB_PNG_MAX_SIDE 0x7fffffffu
vb_result vb_png_write_rgba(const char* path, uint32_t width, uint32_t height, int bits, const void* pixels,
                            uint8_t** data, size_t* size, vb_error* err);

/* libpng's error, warning and memory callbacks, one set for the reader (io_image.c) and the
 * writers (io_png.c): io never prints, so libpng's text is kept in the status and the call
 * unwinds (png_longjmp); an allocation failure is remembered as the cause.  Pass the status
 * as both error_ptr and mem_ptr of png_create_{read,write}_struct_2.  Declared when png.h
 * was included first. */
typedef struct vb_png_status {
    char msg[200]; /* libpng's error text */
    int nomem;
} vb_png_status;
#ifdef PNG_LIBPNG_VER_STRING
void vb__png_on_error(png_structp png, png_const_charp msg);
void vb__png_on_warning(png_structp png, png_const_charp msg);
png_voidp vb__png_on_malloc(png_structp png, png_alloc_size_t size);
void vb__png_on_free(png_structp png, png_voidp p);
#endif

#ifdef __cplusplus
}
#endif
#endif /* VB_IO_INTERNAL_H */
