/* This file is part of volbake; see vb.h for version/license details */
/* The OpenImageIO adapter (issue 12), the module volbake-oiio.so: reads any image
 * OpenImageIO reads (a glTF's JPEG normal map, TIFF, TGA, ...) and writes the lossless
 * formats it writes, by extension.  Its own module because linking OpenImageIO costs about
 * 0.4 s and 131 MB before main (SPEC §7): only a command that touches such an image loads
 * it (io_module.c; PNG goes through libpng, io_image.c).
 *
 * Pixels are data, never colour: reads ask for unassociated alpha (OpenImageIO otherwise
 * premultiplies RGB by alpha, which would scale a normal by its w) and do no colour
 * conversion; writes tag the image linear and keep alpha unassociated.  Every call is
 * wrapped in a try: an exception never leaves the module. */
#include "io_internal.h"
#include "io_module.h"

#include <cstring>
#include <new>
#include <string>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#include <OpenImageIO/imageio.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace {

/* OpenImageIO's messages may span lines; ours are one line (STYLE §3). */
std::string one_line(std::string s)
{
    for (char& c : s)
        if (c == '\n' || c == '\r')
            c = ' ';
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    if (s.size() > 300)
        s.resize(300);
    return s.empty() ? std::string("unknown error") : s;
}

/* The formats written without loss of the codes handed to them (OpenImageIO's format
 * names): JPEG, WebP, HEIF, JPEG 2000 and GIF are lossy or palette-only for this data. */
const char* const kLossless[] = {"tiff", "targa", "png", "bmp", "pnm", "sgi", "openexr", "dpx", "iff", nullptr};

bool lossless(const char* format)
{
    for (int i = 0; kLossless[i]; ++i)
        if (!std::strcmp(format, kLossless[i]))
            return true;
    return false;
}

/* The temporary of an output, removed unless committed (also when an exception unwinds). */
struct Temp {
    vb_output* o = nullptr;
    ~Temp() { vb_output_abort(o); }
    vb_result commit(vb_error* err)
    {
        vb_output* c = o;
        o = nullptr;
        return vb_output_commit(c, err);
    }
};

/* An image being read, freed unless handed out. */
struct Pixels {
    vb_image* img = nullptr;
    ~Pixels() { vb_image_free(img); }
};

OIIO::TypeDesc type_of(int bits)
{
    return bits == 8 ? OIIO::TypeDesc::UINT8 : bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT;
}

vb_result write_image(const char* path, int width, int height, int channels, int bits, const void* pixels,
                      vb_error* err)
{
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || !pixels)
        return vb_error_set(err, VB_E_USAGE, "%s: bad image %d x %d x %d", path, width, height, channels);
    if (bits != 8 && bits != 16 && bits != 32)
        return vb_error_set(err, VB_E_USAGE, "%s: %d bits per channel (8, 16 or 32 float)", path, bits);
    auto out = OIIO::ImageOutput::create(path); /* by the extension */
    if (!out)
        return vb_error_set(err, VB_E_USAGE, "%s: OpenImageIO writes no image format with this extension (%s)", path,
                            one_line(OIIO::geterror()).c_str());
    const char* format = out->format_name();
    if (!lossless(format))
        return vb_error_set(err, VB_E_USAGE,
                            "%s: the %s format is not lossless (OpenImageIO writes .tif .tga .png .bmp .ppm .sgi "
                            ".exr .dpx .iff without loss)",
                            path, format);
    const OIIO::TypeDesc type = type_of(bits);
    OIIO::ImageSpec spec(width, height, channels, type);
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("oiio:UnassociatedAlpha", 1);
    spec.attribute("compression", !std::strcmp(format, "targa")     ? "rle"
                                  : !std::strcmp(format, "tiff")    ? "zip"
                                  : !std::strcmp(format, "openexr") ? "zip"
                                                                    : "");
    if (channels == 2 || channels == 4)
        spec.alpha_channel = channels - 1;

    Temp t;
    vb_result r = vb_output_open(path, &t.o, err);
    if (r != VB_OK)
        return r;
    /* OpenImageIO writes by path: into the temporary, renamed over path by the commit */
    if (!out->open(vb_output_temp_path(t.o), spec)) {
        std::string why = one_line(out->geterror());
        return vb_error_set(err, VB_E_IO, "%s: OpenImageIO (%s): %s", path, format, why.c_str());
    }
    /* a plugin that cannot hold the type or the channels silently converts: that would not
     * be lossless (e.g. 16-bit into an 8-bit-only format) */
    const OIIO::ImageSpec& got = out->spec();
    if (got.format != type || got.nchannels != channels) {
        out->close();
        return vb_error_set(err, VB_E_USAGE, "%s: the %s format cannot store %d channel%s of %d-bit%s data", path,
                            format, channels, channels > 1 ? "s" : "", bits, bits == 32 ? " float" : "");
    }
    if (!out->write_image(type, pixels) || !out->close()) {
        std::string why = one_line(out->geterror());
        return vb_error_set(err, VB_E_IO, "%s: OpenImageIO (%s): %s", path, format, why.c_str());
    }
    out.reset();
    return t.commit(err);
}

vb_result read_image(const char* path, uint64_t max_pixels, vb_image** result, vb_error* err)
{
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1); /* the codes as stored, never premultiplied */
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in)
        return vb_error_set(err, VB_E_INPUT, "%s: not an image OpenImageIO reads: %s", path,
                            one_line(OIIO::geterror()).c_str());
    const OIIO::ImageSpec spec = in->spec(); /* subimage 0, mip level 0 */
    const char* format = in->format_name();
    if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 || spec.nchannels < 1)
        return vb_error_set(err, VB_E_INPUT, "%s: %s image of %d x %d x %d pixels, %d channels: not a 2D image", path,
                            format, spec.width, spec.height, spec.depth, spec.nchannels);
    if ((uint64_t)spec.width * (uint64_t)spec.height > max_pixels)
        return vb_error_set(err, VB_E_LIMIT, "%s: %d x %d pixels, over the limit of %llu", path, spec.width,
                            spec.height, (unsigned long long)max_pixels);
    /* more than 4 channels (e.g. an EXR with layers): the first four, RGBA by convention */
    const int channels = spec.nchannels > 4 ? 4 : spec.nchannels;
    const int bits = spec.format == OIIO::TypeDesc::UINT8 ? 8 : spec.format == OIIO::TypeDesc::UINT16 ? 16 : 32;
    const uint64_t bytes = (uint64_t)spec.width * spec.height * channels * (bits / 8);
    vb_result r = vb_budget_check(bytes, path, "the image", err);
    if (r != VB_OK)
        return r;
    Pixels p;
    vb_image* img = p.img = (vb_image*)vb_calloc(1, sizeof(vb_image));
    if (!img || !(img->pixels = vb_malloc((size_t)bytes)))
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory for a %d x %d image", path, spec.width, spec.height);
    if (!in->read_image(0, 0, 0, channels, type_of(bits), img->pixels)) {
        std::string why = one_line(in->geterror());
        return vb_error_set(err, VB_E_INPUT, "%s: invalid %s image: %s", path, format, why.c_str());
    }
    img->width = spec.width;
    img->height = spec.height;
    img->channels = channels;
    img->bits = bits;
    img->reader = "OpenImageIO";
    *result = img;
    p.img = nullptr;
    return VB_OK;
}

} // namespace

extern "C" {

vb_result vbm_oiio_write(const char* path, int width, int height, int channels, int bits, const void* pixels,
                         vb_error* err)
{
    try {
        return write_image(path, width, height, channels, bits, pixels, err);
    } catch (const std::bad_alloc&) {
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory writing the image", path);
    } catch (const std::exception& e) {
        return vb_error_set(err, VB_E_INTERNAL, "%s: OpenImageIO: %s", path, one_line(e.what()).c_str());
    }
}

vb_result vbm_oiio_read(const char* path, uint64_t max_pixels, vb_image** out, vb_error* err)
{
    *out = nullptr;
    try {
        return read_image(path, max_pixels, out, err);
    } catch (const std::bad_alloc&) {
        return vb_error_set(err, VB_E_NOMEM, "%s: out of memory reading the image", path);
    } catch (const std::exception& e) {
        return vb_error_set(err, VB_E_INPUT, "%s: OpenImageIO: %s", path, one_line(e.what()).c_str());
    }
}

/* The module's one exported symbol (io_module.h). */
const vb_oiio_module* vb_oiio_module_table(void)
{
    static const vb_oiio_module table = {
        {VB_MODULE_ABI, VB_MODULE_LAYOUT, VB_VERSION_STRING, vbm_guard_uncaught},
        vbm_oiio_read,
        vbm_oiio_write,
    };
    return &table;
}

} /* extern "C" */
