/* This file is part of volbake; see vb.h for version/license details */
/* The PNG writers (libpng): 8-bit RGB (synth's normal map, eval's heatmap) and 8/16-bit
 * RGBA (flipbooks, io_flipbook.c).  The image is encoded in memory, then written
 * atomically; no tIME or other run-dependent chunk, so the bytes depend only on the pixels
 * (and the zlib build). */
#include <png.h> /* before io_internal.h: its libpng callbacks */

#include "../vb.h"
#include "io_internal.h"

#include <setjmp.h>
#include <string.h>

typedef struct png_sink {
    uint8_t* data;
    size_t size, capacity;
    vb_png_status st;
} png_sink;

static void sink_write(png_structp png, png_bytep bytes, png_size_t n)
{
    png_sink* s = (png_sink*)png_get_io_ptr(png);
    if (s->size + n > s->capacity) {
        size_t cap = s->capacity ? s->capacity : 4096;
        while (cap < s->size + n)
            cap *= 2;
        uint8_t* d = (uint8_t*)vb_realloc(s->data, s->capacity, cap);
        if (!d) {
            s->st.nomem = 1;
            png_error(png, "out of memory");
        }
        s->data = d;
        s->capacity = cap;
    }
    memcpy(s->data + s->size, bytes, n);
    s->size += n;
}

static void sink_flush(png_structp png) { (void)png; }

/* libpng's default handlers print to stderr; io never prints: keep the text, unwind */
void vb__png_on_error(png_structp png, png_const_charp msg)
{
    vb_png_status* s = (vb_png_status*)png_get_error_ptr(png);
    snprintf(s->msg, sizeof(s->msg), "%s", msg);
    png_longjmp(png, 1);
}

void vb__png_on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

png_voidp vb__png_on_malloc(png_structp png, png_alloc_size_t size)
{
    png_voidp p = vb_malloc(size);
    if (!p) /* libpng reports it as a plain error: remember the cause */
        ((vb_png_status*)png_get_mem_ptr(png))->nomem = 1;
    return p;
}

void vb__png_on_free(png_structp png, png_voidp p)
{
    (void)png;
    vb_free(p);
}

/* Fixed settings per writer, so the bytes do not depend on library defaults changing. */
typedef struct png_layout {
    int color_type, bits, level, filters;
    size_t row_bytes;
} png_layout;

static vb_result png_encode(const char* path, uint32_t width, uint32_t height, const png_layout* lay,
                            const void* pixels, uint8_t** data, size_t* size, vb_error* err)
{
    *data = NULL, *size = 0;
    png_sink sink;
    memset(&sink, 0, sizeof(sink));
    png_structp png = png_create_write_struct_2(PNG_LIBPNG_VER_STRING, &sink.st, vb__png_on_error, vb__png_on_warning,
                                                &sink.st, vb__png_on_malloc, vb__png_on_free);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        png_destroy_write_struct(&png, NULL);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    if (setjmp(png_jmpbuf(png))) {
        /* only sink (reached through a pointer) changed since setjmp: no volatile needed */
        png_destroy_write_struct(&png, &info);
        vb_free(sink.data);
        if (sink.st.nomem)
            return vb_error_set(err, VB_E_NOMEM, "%s: out of memory encoding the PNG", path);
        return vb_error_set(err, VB_E_IO, "%s: libpng: %s", path, sink.st.msg);
    }
    png_set_write_fn(png, &sink, sink_write, sink_flush);
    png_set_user_limits(png, VB_PNG_MAX_SIDE, VB_PNG_MAX_SIDE); /* libpng's default stops at 10^6 */
    png_set_IHDR(png, info, width, height, lay->bits, lay->color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    /* no gAMA, sRGB or iCCP chunk: the samples are data, not colours */
    png_set_compression_level(png, lay->level);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, lay->filters);
    png_write_info(png, info);
    const uint16_t one = 1;
    uint8_t little;
    memcpy(&little, &one, 1);
    if (lay->bits == 16 && little)
        png_set_swap(png); /* the rows hold host-order (little-endian) samples */
    for (uint32_t y = 0; y < height; ++y)
        png_write_row(png, (png_const_bytep)pixels + (size_t)y * lay->row_bytes);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    *data = sink.data, *size = sink.size;
    return VB_OK;
}

vb_result vb_png_write_rgb8(const char* path, uint32_t width, uint32_t height, const uint8_t* rgb, vb_error* err)
{
    if (width == 0 || height == 0 || width > 0x7fffffffu / 3 || height > 0x7fffffffu || !rgb)
        return vb_error_set(err, VB_E_USAGE, "%s: bad image size %ux%u", path, width, height);
    png_layout lay = {PNG_COLOR_TYPE_RGB, 8, 9, PNG_ALL_FILTERS, (size_t)width * 3};
    uint8_t* data;
    size_t size;
    vb_result r = png_encode(path, width, height, &lay, rgb, &data, &size, err);
    if (r == VB_OK)
        r = vb_file_write_atomic(path, data, size, err);
    vb_free(data);
    return r;
}

/* Flipbooks: level 6 and the Up filter (rows of tiles repeat their neighbours above). */
vb_result vb_png_write_rgba(const char* path, uint32_t width, uint32_t height, int bits, const void* pixels,
                            uint8_t** data, size_t* size, vb_error* err)
{
    png_layout lay = {PNG_COLOR_TYPE_RGB_ALPHA, bits, 6, PNG_FILTER_UP, (size_t)width * (bits == 16 ? 8 : 4)};
    return png_encode(path, width, height, &lay, pixels, data, size, err);
}
