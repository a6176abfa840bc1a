/* This file is part of volbake; see vb.h for version/license details */
/* The image layer (issue 12): vb_image_write_oiio writes losslessly and atomically (every
 * bit depth and channel count round-trips exactly; a format that would convert or
 * compress with loss is refused and leaves nothing), vb_image_read reads PNG with libpng
 * and the rest with OpenImageIO, alpha never premultiplied, KTX refused, limits kept.
 * This binary links the OpenImageIO module's object itself (Makefile).
 * VB_IMAGE_BENCH=N: also times libpng against OpenImageIO reading a 2048^2 RGB PNG normal
 * map, median of N runs (the README's figure). */
#define _POSIX_C_SOURCE 200809L
#include "unit.h"

#include "io/io_module.h"

#include <dirent.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static const char* scratch(const char* name)
{
    static char path[700];
    snprintf(path, sizeof(path), "%s/image_%ld_%s", unit_tmpdir(), (long)getpid(), name);
    return path;
}

/* The entries of the scratch directory that start with ".volbake-" (temporaries). */
static int temporaries(void)
{
    DIR* d = opendir(unit_tmpdir());
    assert_non_null(d);
    int n = 0;
    struct dirent* e;
    while ((e = readdir(d)) != NULL)
        n += strncmp(e->d_name, ".volbake-", 9) == 0;
    closedir(d);
    return n;
}

/* A test pattern with every code's low and high bits changing, alpha 0 next to colour. */
static void* pattern(int w, int h, int ch, int bits)
{
    const size_t n = (size_t)w * h * ch;
    void* p = malloc(n * (size_t)(bits / 8));
    for (size_t i = 0; i < n; ++i) {
        uint32_t v = (uint32_t)(i * 2654435761u >> 7);
        if (bits == 8)
            ((uint8_t*)p)[i] = (uint8_t)v;
        else if (bits == 16)
            ((uint16_t*)p)[i] = (uint16_t)v;
        else
            ((float*)p)[i] = (float)((int32_t)v % 100000) / 777.0f;
    }
    if (ch == 4 || ch == 2) /* the first pixel: full colour with alpha 0 (premultiplying would zero it) */
        memset((uint8_t*)p + (size_t)(ch - 1) * (size_t)(bits / 8), 0, (size_t)(bits / 8));
    return p;
}

static void round_trip(const char* name, int w, int h, int ch, int bits, const char* reader)
{
    const char* path = scratch(name);
    void* px = pattern(w, h, ch, bits);
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_image_write_oiio(path, w, h, ch, bits, px, &err);
    if (r != VB_OK)
        print_error("%s\n", err.msg);
    assert_int_equal(r, VB_OK);
    vb_image* img = NULL;
    r = vb_image_read(path, 0, &img, &err);
    if (r != VB_OK)
        print_error("%s\n", err.msg);
    assert_int_equal(r, VB_OK);
    assert_int_equal(img->width, w);
    assert_int_equal(img->height, h);
    assert_int_equal(img->channels, ch);
    assert_int_equal(img->bits, bits);
    assert_string_equal(img->reader, reader);
    assert_memory_equal(img->pixels, px, (size_t)w * h * ch * (bits / 8));
    vb_image_free(img);
    free(px);
    remove(path);
}

static void lossless_round_trips(void** state)
{
    (void)state;
    for (int ch = 1; ch <= 4; ++ch) {
        char name[32];
        snprintf(name, sizeof(name), "t8_%d.tif", ch);
        round_trip(name, 37, 11, ch, 8, "OpenImageIO");
        snprintf(name, sizeof(name), "t16_%d.tif", ch);
        round_trip(name, 37, 11, ch, 16, "OpenImageIO");
        snprintf(name, sizeof(name), "t32_%d.tif", ch);
        round_trip(name, 37, 11, ch, 32, "OpenImageIO");
    }
    round_trip("a.tga", 33, 17, 4, 8, "OpenImageIO");
    round_trip("a3.tga", 33, 17, 3, 8, "OpenImageIO");
    round_trip("f.exr", 19, 23, 4, 32, "OpenImageIO");
    /* written by OpenImageIO, read back by libpng (the bytes start with PNG's signature) */
    round_trip("p8.png", 21, 9, 4, 8, "libpng");
    round_trip("p16.png", 21, 9, 3, 16, "libpng");
    round_trip("p16a.png", 21, 9, 2, 16, "libpng");
    assert_int_equal(temporaries(), 0);
}

/* refused before anything is written, or after the plugin said what it would store:
 * the old file stays, no temporary remains */
static void refusals_leave_nothing(void** state)
{
    (void)state;
    const char* keep = scratch("keep.tga");
    FILE* f = fopen(keep, "wb");
    fputs("old", f);
    fclose(f);
    uint16_t px16[4 * 4 * 4] = {0};
    uint8_t px8[4 * 4 * 4] = {0};
    vb_error err = {VB_OK, {0}};
    assert_int_equal(vb_image_write_oiio(keep, 4, 4, 4, 16, px16, &err), VB_E_USAGE); /* TGA: 8-bit only */
    assert_non_null(strstr(err.msg, "keep.tga: the targa format cannot store 4 channels of 16-bit data"));
    struct stat st;
    assert_int_equal(stat(keep, &st), 0);
    assert_int_equal(st.st_size, 3);
    err.code = VB_OK;
    assert_int_equal(vb_image_write_oiio(scratch("x.jpg"), 4, 4, 4, 8, px8, &err), VB_E_USAGE);
    assert_non_null(strstr(err.msg, "x.jpg: the jpeg format is not lossless"));
    err.code = VB_OK;
    assert_int_equal(vb_image_write_oiio(scratch("x.nothing"), 4, 4, 4, 8, px8, &err), VB_E_USAGE);
    assert_non_null(strstr(err.msg, "x.nothing: OpenImageIO writes no image format with this extension"));
    err.code = VB_OK;
    assert_int_equal(vb_image_write_oiio(scratch("x.tif"), 4, 4, 5, 8, px8, &err), VB_E_USAGE);
    err.code = VB_OK;
    assert_int_equal(vb_image_write_oiio(scratch("x.tif"), 4, 4, 4, 12, px8, &err), VB_E_USAGE);
    err.code = VB_OK; /* a folder that does not exist: I/O */
    assert_int_equal(vb_image_write_oiio("/nonexistent-volbake/x.tif", 4, 4, 4, 8, px8, &err), VB_E_IO);
    assert_int_equal(access(scratch("x.jpg"), F_OK), -1);
    assert_int_equal(access(scratch("x.tif"), F_OK), -1);
    assert_int_equal(temporaries(), 0);
    remove(keep);
}

static void read_refusals(void** state)
{
    (void)state;
    vb_error err = {VB_OK, {0}};
    vb_image* img = NULL;
    /* a KTX2 (KHR_texture_basisu) image, whatever its name */
    const char* ktx = scratch("normal.png");
    FILE* f = fopen(ktx, "wb");
    fwrite("\xabKTX 20\xbb\r\n\x1a\n\0\0\0\0", 1, 16, f);
    fclose(f);
    assert_int_equal(vb_image_read(ktx, 0, &img, &err), VB_E_UNSUPPORTED);
    assert_non_null(strstr(err.msg, "normal.png: KTX/Basis Universal images"));
    assert_null(img);
    remove(ktx);
    err.code = VB_OK;
    assert_int_equal(vb_image_read(scratch("missing.jpg"), 0, &img, &err), VB_E_IO);
    /* limits before decoding, both readers */
    uint8_t px[8 * 8 * 3] = {0};
    const char* png = scratch("big.png");
    const char* tif = scratch("big.tif");
    assert_int_equal(vb_image_write_oiio(png, 8, 8, 3, 8, px, &err), VB_OK);
    assert_int_equal(vb_image_write_oiio(tif, 8, 8, 3, 8, px, &err), VB_OK);
    err.code = VB_OK;
    assert_int_equal(vb_image_read(png, 63, &img, &err), VB_E_LIMIT);
    assert_non_null(strstr(err.msg, "8 x 8 pixels, over the limit of 63"));
    err.code = VB_OK;
    assert_int_equal(vb_image_read(tif, 63, &img, &err), VB_E_LIMIT);
    err.code = VB_OK;
    assert_int_equal(vb_image_read(tif, 64, &img, &err), VB_OK);
    vb_image_free(img);
    /* a truncated PNG: invalid input, nothing returned */
    FILE* g = fopen(png, "r+b");
    assert_int_equal(ftruncate(fileno(g), 60), 0);
    fclose(g);
    img = NULL;
    err.code = VB_OK;
    assert_int_equal(vb_image_read(png, 0, &img, &err), VB_E_INPUT);
    assert_null(img);
    remove(png);
    remove(tif);
}

/* this thread's CPU time: both decoders run on the calling thread, and on a shared build
 * machine wall time measures the neighbours */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int cmp_double(const void* a, const void* b)
{
    double x = *(const double*)a, y = *(const double*)b;
    return x < y ? -1 : x > y;
}

/* libpng against OpenImageIO on the same 2048^2 RGB 8-bit PNG (a smooth normal-map-like
 * pattern with 4 bits of grain per channel, about as compressible as a real normal map;
 * written by OpenImageIO's PNG writer, zlib) */
static void bench_png(void** state)
{
    (void)state;
    const char* s = getenv("VB_IMAGE_BENCH");
    const int runs = s ? atoi(s) : 0;
    if (runs <= 0)
        skip();
    const int n = 2048;
    uint8_t* px = (uint8_t*)malloc((size_t)n * n * 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            double a = sin(x * 0.01) * 0.4, b = cos(y * 0.013) * 0.4;
            double c = sqrt(1 - a * a - b * b);
            uint32_t noise = ((uint32_t)x * 73856093u ^ (uint32_t)y * 19349663u) * 2654435761u;
            uint8_t* p = px + 3 * ((size_t)y * n + x);
            p[0] = (uint8_t)((a * 0.5 + 0.5) * 240 + (noise >> 28)); /* a detail map's grain */
            p[1] = (uint8_t)((b * 0.5 + 0.5) * 240 + (noise >> 24 & 15));
            p[2] = (uint8_t)((c * 0.5 + 0.5) * 240 + (noise >> 20 & 15));
        }
    const char* path = scratch("bench.png");
    vb_error err = {VB_OK, {0}};
    assert_int_equal(vb_image_write_oiio(path, n, n, 3, 8, px, &err), VB_OK);
    struct stat st;
    stat(path, &st);
    double t_png[64], t_oiio[64];
    const int k = runs > 64 ? 64 : runs;
    for (int i = 0; i < k; ++i) {
        vb_image* a = NULL;
        vb_image* b = NULL;
        double t0 = now();
        assert_int_equal(vb_image_read(path, 0, &a, &err), VB_OK);
        double t1 = now();
        assert_int_equal(vbm_oiio_read(path, 1ull << 28, &b, &err), VB_OK);
        double t2 = now();
        assert_string_equal(a->reader, "libpng");
        assert_memory_equal(a->pixels, b->pixels, (size_t)n * n * 3);
        t_png[i] = t1 - t0;
        t_oiio[i] = t2 - t1;
        vb_image_free(a);
        vb_image_free(b);
    }
    qsort(t_png, (size_t)k, sizeof(double), cmp_double);
    qsort(t_oiio, (size_t)k, sizeof(double), cmp_double);
    printf("2048^2 RGB8 PNG (%lld bytes), median of %d (thread CPU): libpng %.1f ms, OpenImageIO %.1f ms\n",
           (long long)st.st_size, k, t_png[k / 2] * 1e3, t_oiio[k / 2] * 1e3);
    free(px);
    remove(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lossless_round_trips),
        cmocka_unit_test(refusals_leave_nothing),
        cmocka_unit_test(read_refusals),
        cmocka_unit_test(bench_png),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
