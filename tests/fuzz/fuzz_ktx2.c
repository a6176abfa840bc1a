/* This file is part of volbake; see vb.h for version/license details */
/* libFuzzer target: the KTX2 reader on arbitrary bytes (the input is the whole file).
 * vb_ktx2_decode with and without key/value output, vb_ktx2_lookup_key, vb_ktx2_parse_header
 * and the value names `volbake info` prints; a decoded texture is re-encoded and decoded
 * again.
 * Besides the sanitizers, the reader's contract is checked: *out only on VB_OK, an
 * error code on failure, data_bytes matching dims and format. */
#include "vb.h"
#include "io/io_internal.h"

#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

/* A broken contract is a finding like a sanitizer report. */
static void require(int ok)
{
    if (!ok)
        abort();
}

/* Reads every byte (ASan sees a data_bytes that lies); the sum keeps the loop. */
static unsigned touch(const uint8_t* p, size_t n)
{
    unsigned s = 0;
    for (size_t i = 0; i < n; ++i)
        s += p[i];
    return s;
}

static void check_texture(const vb_texture* tex)
{
    const vb_format_info* info = vb_format_get(tex->format);
    require(info != NULL && tex->data != NULL);
    require(tex->dims[0] && tex->dims[1] && tex->dims[2]);
    require((uint64_t)tex->dims[0] * tex->dims[1] * tex->dims[2] * info->bytes == (uint64_t)tex->data_bytes);
    volatile unsigned sink = touch(tex->data, tex->data_bytes);
    (void)sink;
    float t[4];
    vb_unpack_texel(tex->format, tex->data, t);
    vb_unpack_texel(tex->format, tex->data + tex->data_bytes - info->bytes, t);
}

static void check_kv(const char* kv)
{
    require(kv != NULL);
    char buf[64];
    (void)strlen(kv);
    (void)vb_kv_lookup(kv, "volbake.indexMin", buf, sizeof(buf));
    (void)vb_kv_lookup(kv, "KTXwriter", buf, 1);
    (void)vb_kv_lookup(kv, "volbake.options", NULL, 0);
}

/* Small textures only: a zstd level may expand to much more than the input. */
static void round_trip(const vb_texture* tex)
{
    if (tex->data_bytes > ((size_t)1 << 16))
        return;
    uint8_t* enc = NULL;
    size_t enc_size = 0;
    vb_error err = {VB_OK, {0}};
    require(vb_ktx2_encode(tex, NULL, 0, 0, &enc, &enc_size, &err) == VB_OK);
    vb_texture* back = NULL;
    require(vb_ktx2_decode(enc, enc_size, "round trip", &back, NULL, &err) == VB_OK);
    require(back->format == tex->format && !memcmp(back->dims, tex->dims, sizeof(tex->dims)));
    require(back->data_bytes == tex->data_bytes && !memcmp(back->data, tex->data, tex->data_bytes));
    vb_texture_free(back);
    vb_free(enc);
}

int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static vb_texture sentinel; /* "writes *out only on VB_OK" */
    int decoded = 0;
    for (int with_kv = 0; with_kv < 2; ++with_kv) {
        vb_texture* tex = &sentinel;
        char* kv = (char*)"sentinel";
        vb_error err = {VB_OK, {0}};
        vb_result r = vb_ktx2_decode(data, size, with_kv ? "fuzz.ktx2" : NULL, &tex, with_kv ? &kv : NULL, &err);
        require((unsigned)r < VB_RESULT_COUNT);
        if (r != VB_OK) {
            require(tex == NULL && err.code != VB_OK && err.msg[0] != 0);
            require(!with_kv || kv == NULL);
            continue;
        }
        require(tex != NULL && tex != &sentinel && err.code == VB_OK);
        check_texture(tex);
        if (with_kv) {
            check_kv(kv);
            round_trip(tex);
        }
        decoded = 1;
        vb_texture_free(tex);
        if (with_kv)
            vb_free(kv);
    }

    /* one key without decoding the level (the up-to-date check) */
    static const char* const keys[] = {"volbake.inputs", "KTXwriter", "volbake.indexMin"};
    for (size_t i = 0; i < sizeof(keys) / sizeof(keys[0]); ++i) {
        char buf[24];
        int found = -1;
        vb_error kerr = {VB_OK, {0}};
        vb_result kr =
            vb_ktx2_lookup_key(data, size, "fuzz.ktx2", keys[i], buf, i == 2 ? 1 : sizeof(buf), &found, &kerr);
        require((unsigned)kr < VB_RESULT_COUNT && (found == 0 || found == 1));
        require(kr == VB_OK ? !found || memchr(buf, 0, i == 2 ? 1 : sizeof(buf)) != NULL : kerr.code != VB_OK);
    }

    vb_ktx2_header h;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_ktx2_parse_header(data, size, "fuzz.ktx2", &h, &err);
    require(r == VB_OK || (err.code != VB_OK && !decoded)); /* what decodes has a header */
    if (r == VB_OK) {
        char buf[32];
        (void)vb_ktx2_value_name(VB_KTX2_VK_FORMAT, h.vk_format, buf, sizeof(buf));
        (void)vb_ktx2_value_name(VB_KTX2_SCHEME, h.supercompression, buf, sizeof(buf));
        (void)vb_ktx2_value_name(VB_KTX2_COLOR_MODEL, h.color_model, buf, sizeof(buf));
        (void)vb_ktx2_value_name(VB_KTX2_PRIMARIES, h.primaries, buf, sizeof(buf));
        (void)vb_ktx2_value_name(VB_KTX2_TRANSFER, h.transfer, buf, sizeof(buf));
    }
    return 0;
}
