/* This file is part of volbake; see vb.h for version/license details */
/* EXR flipbooks through OpenEXR's C API (libOpenEXRCore, OpenEXR 3.1: openexr.h), issue 12:
 * no C++ runtime and no OpenImageIO start-up for an .exr bake.  One scanline part, channels
 * R, G, B, A (stored in the file's alphabetical order A, B, G, R), HALF or FLOAT, ZIP
 * compression (lossless, 16 lines a chunk; read by Unity, Unreal, Godot and three.js's
 * EXRLoader), no other attribute than the required ones: the bytes depend only on the
 * pixels (and zlib).  Encoded in memory, written atomically by the caller. */
#include "io_flipbook.h"

#include <OpenEXR/openexr.h> /* its own headers include each other by name: no -I needed */
#include <stdio.h>
#include <string.h>

typedef struct exr_sink {
    uint8_t* data;
    size_t size, capacity;
    int nomem;
    char msg[200];
} exr_sink;

static int64_t sink_write(exr_const_context_t ctxt, void* user, const void* buffer, uint64_t sz, uint64_t offset,
                          exr_stream_error_func_ptr_t error_cb)
{
    (void)ctxt;
    (void)error_cb;
    exr_sink* s = (exr_sink*)user;
    if (offset + sz > s->capacity) {
        size_t cap = s->capacity ? s->capacity : 65536;
        while (cap < offset + sz)
            cap *= 2;
        uint8_t* d = (uint8_t*)vb_realloc(s->data, s->capacity, cap);
        if (!d) {
            s->nomem = 1;
            return -1;
        }
        s->data = d;
        s->capacity = cap;
    }
    if (offset > s->size) /* the chunk table is written after the chunks: keep the gap zero */
        memset(s->data + s->size, 0, (size_t)(offset - s->size));
    memcpy(s->data + offset, buffer, (size_t)sz);
    if (offset + sz > s->size)
        s->size = (size_t)(offset + sz);
    return (int64_t)sz;
}

static void on_error(exr_const_context_t ctxt, exr_result_t code, const char* msg)
{
    exr_sink* s = NULL;
    if (exr_get_user_data(ctxt, (void**)&s) == EXR_ERR_SUCCESS && s && !s->msg[0])
        snprintf(s->msg, sizeof(s->msg), "%s (%s)", msg ? msg : "error", exr_get_error_code_as_string(code));
}

vb_result vb_exr_write_rgba(const char* path, uint32_t width, uint32_t height, int bits, const void* pixels,
                            uint8_t** data, size_t* size, vb_error* err)
{
    *data = NULL, *size = 0;
    exr_sink sink;
    memset(&sink, 0, sizeof(sink));
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_error;
    init.user_data = &sink;
    init.write_fn = sink_write;
    const exr_pixel_type_t type = bits == 16 ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
    const int bytes = bits == 16 ? 2 : 4;
    exr_context_t f = NULL;
    exr_encode_pipeline_t enc;
    int have_enc = 0, part = 0;
    exr_result_t rv = exr_start_write(&f, path, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_add_part(f, "flipbook", EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(f, part, (int32_t)width, (int32_t)height, EXR_COMPRESSION_ZIP);
    static const char* const names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4 && rv == EXR_ERR_SUCCESS; ++c) /* pLinear off, as OpenEXR's own RGBA files (B44 only) */
        rv = exr_add_channel(f, part, names[c], type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_write_header(f);
    int32_t lines = 1;
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(f, part, &lines);
    const size_t row = (size_t)width * 4 * (size_t)bytes;
    for (uint32_t y = 0; y < height && rv == EXR_ERR_SUCCESS; y += (uint32_t)lines) {
        exr_chunk_info_t chunk;
        rv = exr_write_scanline_chunk_info(f, part, (int)y, &chunk);
        if (rv != EXR_ERR_SUCCESS)
            break;
        rv = have_enc ? exr_encoding_update(f, part, &chunk, &enc) : exr_encoding_initialize(f, part, &chunk, &enc);
        if (rv != EXR_ERR_SUCCESS)
            break;
        for (int c = 0; c < enc.channel_count; ++c) {
            exr_coding_channel_info_t* ch = &enc.channels[c];
            int k = ch->channel_name[0] == 'R'   ? 0
                    : ch->channel_name[0] == 'G' ? 1
                    : ch->channel_name[0] == 'B' ? 2
                                                 : 3;
            ch->user_bytes_per_element = (int16_t)bytes;
            ch->user_data_type = (uint16_t)type;
            ch->user_pixel_stride = 4 * bytes;
            ch->user_line_stride = (int32_t)row;
            ch->encode_from_ptr = (const uint8_t*)pixels + (size_t)y * row + (size_t)k * (size_t)bytes;
        }
        if (!have_enc)
            rv = exr_encoding_choose_default_routines(f, part, &enc);
        have_enc = 1;
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_encoding_run(f, part, &enc);
    }
    if (have_enc)
        exr_encoding_destroy(f, &enc);
    exr_result_t fin = f ? exr_finish(&f) : EXR_ERR_SUCCESS;
    if (rv == EXR_ERR_SUCCESS)
        rv = fin;
    if (rv != EXR_ERR_SUCCESS) {
        vb_free(sink.data);
        if (sink.nomem || rv == EXR_ERR_OUT_OF_MEMORY)
            return vb_error_set(err, VB_E_NOMEM, "%s: out of memory encoding the EXR", path);
        return vb_error_set(err, VB_E_IO, "%s: OpenEXR: %s", path,
                            sink.msg[0] ? sink.msg : exr_get_error_code_as_string(rv));
    }
    *data = sink.data, *size = sink.size;
    return VB_OK;
}

/* ------------------------------------------------------------------ reading (info, diff, eval) */

typedef struct exr_source {
    const uint8_t* data;
    size_t size;
    char msg[200];
} exr_source;

static int64_t source_read(exr_const_context_t ctxt, void* user, void* buffer, uint64_t sz, uint64_t offset,
                           exr_stream_error_func_ptr_t error_cb)
{
    (void)ctxt;
    (void)error_cb;
    const exr_source* s = (const exr_source*)user;
    if (offset >= s->size)
        return 0;
    uint64_t n = s->size - offset < sz ? s->size - offset : sz;
    memcpy(buffer, s->data + offset, (size_t)n);
    return (int64_t)n;
}

static int64_t source_size(exr_const_context_t ctxt, void* user)
{
    (void)ctxt;
    return (int64_t)((const exr_source*)user)->size;
}

static void on_read_error(exr_const_context_t ctxt, exr_result_t code, const char* msg)
{
    exr_source* s = NULL;
    if (exr_get_user_data(ctxt, (void**)&s) == EXR_ERR_SUCCESS && s && !s->msg[0])
        snprintf(s->msg, sizeof(s->msg), "%s (%s)", msg ? msg : "error", exr_get_error_code_as_string(code));
}

vb_result vb_exr_read_rgba(const char* path, const uint8_t* data, size_t size, uint32_t width, uint32_t height,
                           int bits, void* pixels, vb_error* err)
{
    exr_source src = {data, size, {0}};
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = on_read_error;
    init.user_data = &src;
    init.read_fn = source_read;
    init.size_fn = source_size;
    init.max_image_width = (int)width; /* what the sidecar promises, no more */
    init.max_image_height = (int)height;
    const exr_pixel_type_t type = bits == 16 ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
    const int bytes = bits == 16 ? 2 : 4;
    exr_context_t f = NULL;
    exr_decode_pipeline_t dec;
    int have_dec = 0, parts = 0;
    const char* what = NULL;
    exr_result_t rv = exr_start_read(&f, path, &init);
    exr_storage_t storage = EXR_STORAGE_LAST_TYPE;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t* chl = NULL;
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_count(f, &parts);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_storage(f, 0, &storage);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_data_window(f, 0, &dw);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_channels(f, 0, &chl);
    if (rv == EXR_ERR_SUCCESS) { /* exactly what volbake writes: one scanline part, R G B A of the sidecar's type */
        int ok = parts == 1 && storage == EXR_STORAGE_SCANLINE && dw.min.x == 0 && dw.min.y == 0 &&
                 (int64_t)dw.max.x + 1 == (int64_t)width && (int64_t)dw.max.y + 1 == (int64_t)height && chl &&
                 chl->num_channels == 4;
        for (int c = 0; ok && c < 4; ++c)
            ok = chl->entries[c].pixel_type == type && chl->entries[c].x_sampling == 1 &&
                 chl->entries[c].y_sampling == 1 && chl->entries[c].name.length == 1 &&
                 strchr("RGBA", chl->entries[c].name.str[0]);
        if (!ok)
            what = "is not the sidecar's image (one scanline part, R, G, B, A of its sample type and size)";
    }
    int32_t lines = 1;
    if (rv == EXR_ERR_SUCCESS && !what)
        rv = exr_get_scanlines_per_chunk(f, 0, &lines);
    const size_t row = (size_t)width * 4 * (size_t)bytes;
    for (uint32_t y = 0; rv == EXR_ERR_SUCCESS && !what && y < height; y += (uint32_t)(lines > 0 ? lines : 1)) {
        exr_chunk_info_t chunk;
        rv = exr_read_scanline_chunk_info(f, 0, (int)y, &chunk);
        if (rv != EXR_ERR_SUCCESS)
            break;
        rv = have_dec ? exr_decoding_update(f, 0, &chunk, &dec) : exr_decoding_initialize(f, 0, &chunk, &dec);
        if (rv != EXR_ERR_SUCCESS)
            break;
        have_dec = 1;
        for (int c = 0; c < dec.channel_count; ++c) {
            exr_coding_channel_info_t* ch = &dec.channels[c];
            const char* k = strchr("RGBA", ch->channel_name[0]);
            ch->user_bytes_per_element = (int16_t)bytes;
            ch->user_data_type = (uint16_t)type;
            ch->user_pixel_stride = 4 * bytes;
            ch->user_line_stride = (int32_t)row;
            ch->decode_to_ptr = (uint8_t*)pixels + (size_t)(chunk.start_y) * row + (size_t)(k - "RGBA") * (size_t)bytes;
        }
        if ((uint32_t)chunk.start_y != y || chunk.start_y + chunk.height > (int)height) {
            what = "has a chunk outside its data window";
            break;
        }
        rv = exr_decoding_choose_default_routines(f, 0, &dec);
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_decoding_run(f, 0, &dec);
    }
    if (have_dec)
        exr_decoding_destroy(f, &dec);
    if (f)
        exr_finish(&f);
    if (what)
        return vb_error_set(err, VB_E_INPUT, "%s: %s", path, what);
    if (rv != EXR_ERR_SUCCESS)
        return vb_error_set(err, rv == EXR_ERR_OUT_OF_MEMORY ? VB_E_NOMEM : VB_E_INPUT, "%s: not a readable EXR: %s",
                            path, src.msg[0] ? src.msg : exr_get_error_code_as_string(rv));
    return VB_OK;
}
