/* This file is part of volbake; see vb.h for version/license details */
/* Reading any image (issue 12): the dispatch by content, and the PNG reader on libpng.
 *
 * By the file's first bytes, not its name: a PNG goes through libpng (linked into the
 * binary, a few ms of start-up, and faster than OpenImageIO on the same file: README,
 * "Images"); a KTX2 or Basis Universal image (glTF's KHR_texture_basisu) is refused, since
 * decoding a supercompressed GPU format is a transcoder's job; anything else goes to
 * OpenImageIO, whose module (volbake-oiio.so, ~0.4 s and 131 MB of start-up: SPEC §7) is
 * loaded only then.  Pixels are returned as stored: no gamma or colour conversion (a
 * normal map is data), no premultiplied alpha. */
#include <png.h> /* before io_internal.h: its libpng callbacks */

#include "../vb.h"
#include "io_internal.h"
#include "io_module.h"

#include <setjmp.h>
#include <stdio.h>
#include <string.h>

#define DEFAULT_MAX_PIXELS (1ull << 28)

void vb_image_free(vb_image* img)
{
    if (!img)
        return;
    vb_free(img->pixels);
    vb_free(img);
}

/* ------------------------------------------------------------------ PNG (libpng) */

/* f is at offset 0.  Everything setjmp must see after a longjmp lives in *st (through a
 * pointer), so no local needs to be volatile. */
typedef struct png_state {
    png_structp png;
    png_infop info;
    vb_image* img;
    png_bytep* rows;
    size_t rows_bytes;
} png_state;

static vb_result png_read_file(const char* path, FILE* f, uint64_t max_pixels, vb_image** out, vb_error* err)
{
    vb_png_status rd;
    memset(&rd, 0, sizeof(rd));
    png_state st;
    memset(&st, 0, sizeof(st));
    png_state* s = &st;
    s->png = png_create_read_struct_2(PNG_LIBPNG_VER_STRING, &rd, vb__png_on_error, vb__png_on_warning, &rd,
                                      vb__png_on_malloc, vb__png_on_free);
    s->info = s->png ? png_create_info_struct(s->png) : NULL;
    if (!s->png || !s->info) {
        png_destroy_read_struct(&s->png, NULL, NULL);
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory", path);
    }
    if (setjmp(png_jmpbuf(s->png))) {
        png_destroy_read_struct(&s->png, &s->info, NULL);
        vb_free(s->rows);
        vb_image_free(s->img);
        if (rd.nomem)
            return vb_error_set(err, VB_E_NOMEM, "%s: out of memory decoding the PNG", path);
        return vb_error_set(err, VB_E_INPUT, "%s: invalid PNG: %s", path, rd.msg);
    }
    png_init_io(s->png, f);
    png_read_info(s->png, s->info);
    png_uint_32 w = png_get_image_width(s->png, s->info), h = png_get_image_height(s->png, s->info);
    if ((uint64_t)w * h > max_pixels) {
        png_destroy_read_struct(&s->png, &s->info, NULL);
        return vb_error_set(err, VB_E_LIMIT, "%s: %u x %u pixels, over the limit of %llu", path, (unsigned)w,
                            (unsigned)h, (unsigned long long)max_pixels);
    }
    /* as stored: palette -> RGB, gray < 8 bits -> 8, tRNS -> alpha; 16-bit in host order;
     * no gamma (gAMA/sRGB/iCCP are ignored: the codes are the data) */
    png_set_expand(s->png);
    if (png_get_bit_depth(s->png, s->info) == 16) {
        const uint16_t one = 1;
        if (*(const uint8_t*)&one == 1)
            png_set_swap(s->png);
    }
    png_set_interlace_handling(s->png);
    png_read_update_info(s->png, s->info);
    const int channels = png_get_channels(s->png, s->info), bits = png_get_bit_depth(s->png, s->info);
    const size_t row_bytes = png_get_rowbytes(s->png, s->info);
    if (channels < 1 || channels > 4 || (bits != 8 && bits != 16) || row_bytes != (size_t)w * channels * (bits / 8))
        png_error(s->png, "unexpected layout after expansion");
    const uint64_t bytes = (uint64_t)row_bytes * h;
    vb_result r = vb_budget_check(bytes, path, "the image", err);
    if (r != VB_OK) {
        png_destroy_read_struct(&s->png, &s->info, NULL);
        return r;
    }
    s->img = (vb_image*)vb_calloc(1, sizeof(vb_image));
    s->rows_bytes = (size_t)h * sizeof(png_bytep);
    s->rows = (png_bytep*)vb_malloc(s->rows_bytes);
    if (s->img)
        s->img->pixels = vb_malloc((size_t)bytes);
    if (!s->img || !s->rows || !s->img->pixels) {
        rd.nomem = 1;
        png_error(s->png, "out of memory");
    }
    for (png_uint_32 y = 0; y < h; ++y)
        s->rows[y] = (png_bytep)s->img->pixels + (size_t)y * row_bytes;
    png_read_image(s->png, s->rows);
    png_read_end(s->png, NULL);
    png_destroy_read_struct(&s->png, &s->info, NULL);
    vb_free(s->rows);
    s->img->width = (int)w;
    s->img->height = (int)h;
    s->img->channels = channels;
    s->img->bits = bits;
    s->img->reader = "libpng";
    *out = s->img;
    return VB_OK;
}

/* ------------------------------------------------------------------ dispatch */

vb_result vb_image_read(const char* path, uint64_t max_pixels, vb_image** out, vb_error* err)
{
    *out = NULL;
    if (!max_pixels)
        max_pixels = DEFAULT_MAX_PIXELS;
    FILE* f = NULL;
    vb_result r = vb_file_open_regular(path, &f, err);
    if (r != VB_OK)
        return r;
    uint8_t head[12] = {0};
    size_t n = fread(head, 1, sizeof(head), f);
    static const uint8_t png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    static const uint8_t ktx2_sig[12] = {0xab, 'K', 'T', 'X', ' ', '2', '0', 0xbb, '\r', '\n', 0x1a, '\n'};
    static const uint8_t ktx1_sig[12] = {0xab, 'K', 'T', 'X', ' ', '1', '1', 0xbb, '\r', '\n', 0x1a, '\n'};
    if (n >= 8 && !memcmp(head, png_sig, 8)) {
        rewind(f);
        r = png_read_file(path, f, max_pixels, out, err);
        fclose(f);
        return r;
    }
    fclose(f);
    if (n == sizeof(head) && (!memcmp(head, ktx2_sig, 12) || !memcmp(head, ktx1_sig, 12)))
        return vb_error_set(err, VB_E_UNSUPPORTED,
                            "%s: KTX/Basis Universal images (KHR_texture_basisu) are not read; decode it to PNG "
                            "first (e.g. KTX-Software's ktx extract)",
                            path);
    if (n >= 2 && head[0] == 's' && head[1] == 'B') /* the .basis file signature 0x4273 */
        return vb_error_set(err, VB_E_UNSUPPORTED,
                            "%s: Basis Universal images are not read; transcode it to PNG first (basisu -unpack)",
                            path);
    return vb__oiio_image_read(path, max_pixels, out, err);
}
