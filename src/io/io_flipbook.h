/* This file is part of volbake; see vb.h for version/license details */
/* Flipbook outputs (issue 12, SPEC §5): the z slices of the dense tangent texture tiled
 * into one 2D image, row-major from the top-left (slice z at column z % cols, row
 * z / cols), the import path of Unity, Unreal and Godot; plus a sidecar OUT.json
 * (`out.png` -> `out.png.json`).  PNG through libpng, EXR through OpenEXR's C API
 * (libOpenEXRCore: no C++ and no OpenImageIO start-up), any other extension through the
 * OpenImageIO module (vb_image_write_oiio, when linked).  src/io/io_flipbook.c. */
#ifndef VB_IO_FLIPBOOK_H
#define VB_IO_FLIPBOOK_H

#include "../vb.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vb_flipbook_kind {
    VB_FLIPBOOK_NONE = 0, /* not an image extension */
    VB_FLIPBOOK_PNG,
    VB_FLIPBOOK_EXR,
    VB_FLIPBOOK_OIIO, /* .tif, .tiff, .tga: through OpenImageIO */
} vb_flipbook_kind;

/* The kind of an output path by its extension. */
vb_flipbook_kind vb_flipbook_kind_of(const char* path);

/* ".png, .exr" and, with the OpenImageIO module, ".tif, .tiff, .tga" (for messages). */
const char* vb_flipbook_extensions(void);

/* The layout of one flipbook, decided before the bake (vb_flipbook_plan). */
typedef struct vb_flipbook_plan_t {
    vb_flipbook_kind kind;
    vb_format packing;    /* what the bake packs the texture as: rgba8u (8 bits), rgba16f (half), else rgba32f */
    const char* encoding; /* what the image holds: rgba8u, rgba16u (16-bit t*0.5+0.5), rgba16f, rgba32f */
    int bits;             /* 8, 16 (unsigned for PNG/OIIO, half for EXR) or 32 (float) */
    int is_signed;        /* 1: the image stores t and w (EXR, 32-bit float); 0: t*0.5+0.5 */
    uint32_t dims[3];     /* the texture's */
    uint32_t cols, rows;
    uint32_t depth; /* cols * rows: the slices every engine imports (past dims[2]: empty) */
    uint64_t width, height;
} vb_flipbook_plan_t;

/* Plans the image: the packing (VB_E_USAGE when the container cannot store -f FORMAT), the
 * tile grid (tiles = COLS << 32 | ROWS, 0: near-square; VB_E_USAGE when it holds fewer
 * than dims[2] slices) and the image size (VB_E_LIMIT past the format's maximum side). */
vb_result vb_flipbook_plan(const char* path, const uint32_t dims[3], vb_format format, uint64_t tiles,
                           vb_flipbook_plan_t* out, vb_error* err);

/* One line per engine that cannot import this flipbook as it is (Unity 2048 texels a side,
 * Unreal 512 slices, Godot 256 tiles a side, a 16384-pixel image for all three), into buf;
 * returns the count.  The same notes go into the sidecar. */
int vb_flipbook_engine_warnings(const vb_flipbook_plan_t* plan, char* buf, size_t buf_size);

/* VB_OK when OUT does not exist or is a flipbook volbake wrote (its sidecar records its size
 * and CRC-32); else VB_E_USAGE: an existing image is likely one of the mesh's textures. */
vb_result vb_flipbook_check_replace(const char* path, vb_error* err);

/* "OUT.json" (the sidecar of OUT). */
void vb_flipbook_sidecar_path(const char* path, char* buf, size_t buf_size);

/* Writes the image (atomically), then the sidecar (atomically, last: it records the
 * image's size and CRC-32, so a reader refuses a mismatched pair).  tex is packed as
 * plan->packing; kv: the bake's metadata (volbake.options, ...), stored in the sidecar. */
vb_result vb_flipbook_write(const char* path, const vb_flipbook_plan_t* plan, const vb_texture* tex, const vb_kv* kv,
                            size_t kv_count, vb_error* err);

/* The image writers (io_png.c's vb_png_write_rgba, io_flipbook_exr.c): RGBA, rows top to
 * bottom.  8/16 bits: unsigned samples (16: host order); EXR half: 16-bit half bits; 32: floats. */
vb_result vb_exr_write_rgba(const char* path, uint32_t width, uint32_t height, int bits, const void* pixels,
                            uint8_t** data, size_t* size, vb_error* err);

/* Reads a .png or .exr flipbook back through its sidecar (info, diff, eval): the pair must
 * match (size, CRC-32), the image must be the sidecar's (size, RGBA, bits); the texture is
 * rgba8u (8 bits), rgba16f (half) or rgba32f (16-bit unsigned decoded, float), its keys the
 * sidecar's "metadata".  VB_E_INPUT naming the file otherwise. */
vb_result vb_flipbook_read(const char* path, vb_texture** out, char** kv_out, vb_error* err);
vb_result vb_exr_read_rgba(const char* path, const uint8_t* data, size_t size, uint32_t width, uint32_t height,
                           int bits, void* pixels, vb_error* err);

/* The OpenImageIO module's writer (H2, issue 12): writes an image of `channels` channels,
 * bits 8 or 16 (unsigned) or 32 (float), rows top to bottom.  A weak reference: without the
 * module those extensions are a usage error. */
vb_result vb_image_write_oiio(const char* path, int width, int height, int channels, int bits, const void* pixels,
                              vb_error* err);

#ifdef __cplusplus
}
#endif
#endif
