/* This file is part of volbake; see vb.h for version/license details */
/* Packings (SPEC §5): quantization error against the SPEC §7 targets, the w and
 * empty encodings, bit layouts, half conversions, symmetry and robustness. */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "unit.h"
#include "core/vb_internal.h" /* vb__pack_texel_isa */

#define SAMPLES 200000

/* xorshift64: the same sequence everywhere */
static uint64_t rng_state;
static double rng_uniform(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

/* Uniform on the sphere by rejection from the cube. */
static void random_unit(float t[4])
{
    for (;;) {
        double x = 2 * rng_uniform() - 1, y = 2 * rng_uniform() - 1, z = 2 * rng_uniform() - 1;
        double n2 = x * x + y * y + z * z;
        if (n2 > 1e-6 && n2 <= 1.0) {
            double n = sqrt(n2);
            t[0] = (float)(x / n);
            t[1] = (float)(y / n);
            t[2] = (float)(z / n);
            t[3] = 1.0f;
            return;
        }
    }
}

static double angle_f(const float a[3], const float b[3])
{
    double da[3] = {a[0], a[1], a[2]}, db[3] = {b[0], b[1], b[2]};
    return unit_angle_deg(da, db);
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct error_stats {
    double mean, max, ns_per_texel;
} error_stats;

/* The one measurement loop of every angle statistic here: N samples, the random sequence
 * restarted at SEED, each the angle in degrees that SAMPLE returns (0 for a sample it
 * skips); the mean is over all N. */
typedef double (*sample_fn)(void* user);
static error_stats angle_stats(uint64_t seed, int n, sample_fn sample, void* user)
{
    rng_state = seed;
    error_stats s = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
        double e = sample(user);
        s.mean += e;
        s.max = e > s.max ? e : s.max;
    }
    s.mean /= n;
    return s;
}

#define QUANTIZE_SEED 0x9E3779B97F4A7C15ull

/* measure's samples: texel `next` of `packed`, decoded, against its vector in `in` */
typedef struct packed_samples {
    vb_format f;
    const float* in;
    const uint8_t* packed;
    int next;
} packed_samples;

static double packed_sample(void* user)
{
    packed_samples* p = (packed_samples*)user;
    const int i = p->next++;
    float out[4];
    vb_unpack_texel(p->f, p->packed + (size_t)vb_format_get(p->f)->bytes * i, out);
    assert_true(out[3] == 1.0f);
    return angle_f(p->in + 4 * i, out);
}

/* The baseline a packing's search must beat: a random unit vector rounded per component
 * (rgba8: t*127; rgba8u: (t*0.5+0.5)*255, decoded as UNORM). */
static double plain_rounding_sample(void* user)
{
    const vb_format f = *(const vb_format*)user;
    float t[4], r[3];
    random_unit(t);
    for (int j = 0; j < 3; ++j)
        r[j] = f == VB_FORMAT_RGBA8U ? roundf((t[j] * 0.5f + 0.5f) * 255.0f) / 255.0f * 2.0f - 1.0f
                                     : roundf(t[j] * 127.0f);
    return angle_f(t, r);
}

/* Packs SAMPLES random unit vectors, decodes them as a GPU would, measures the angle. */
static error_stats measure(vb_format f)
{
    const vb_format_info* info = vb_format_get(f);
    float* in = (float*)malloc(sizeof(float) * 4 * SAMPLES);
    uint8_t* packed = (uint8_t*)malloc((size_t)info->bytes * SAMPLES);
    assert_non_null(in);
    assert_non_null(packed);
    rng_state = QUANTIZE_SEED;
    for (int i = 0; i < SAMPLES; ++i)
        random_unit(in + 4 * i);
    double best = 1e30;
    for (int rep = 0; rep < 3; ++rep) { /* the fastest of 3: the machine may be busy */
        double t0 = now_seconds();
        for (int i = 0; i < SAMPLES; ++i)
            vb_pack_texel(f, in + 4 * i, packed + (size_t)info->bytes * i);
        double dt = now_seconds() - t0;
        best = dt < best ? dt : best;
    }
    packed_samples ps = {f, in, packed, 0};
    error_stats s = angle_stats(QUANTIZE_SEED, SAMPLES, packed_sample, &ps);
    s.ns_per_texel = best * 1e9 / SAMPLES;
    print_message("[ quantize ] %-8s mean %.4f deg  max %.4f deg  %.1f ns/texel\n", info->name, s.mean, s.max,
                  s.ns_per_texel);
    free(in);
    free(packed);
    return s;
}

/* SPEC §7: rgba8 mean <= 0.05, max <= 0.32; rgb10a2 mean <= 0.045, max <= 0.1;
 * rgba16f max <= 0.025. */
static void quantize_rgba8(void** state)
{
    (void)state;
    error_stats s = measure(VB_FORMAT_RGBA8);
    assert_true(s.mean <= 0.05);
    assert_true(s.max <= 0.32);

    /* the baseline the search must beat: plain per-component rounding */
    vb_format f = VB_FORMAT_RGBA8;
    error_stats plain = angle_stats(QUANTIZE_SEED, SAMPLES, plain_rounding_sample, &f);
    print_message("[ quantize ] rgba8 plain rounding: mean %.4f deg  max %.4f deg\n", plain.mean, plain.max);
    assert_true(s.mean < 0.5 * plain.mean);
    assert_true(s.max < plain.max);
}

static void quantize_rgb10a2(void** state)
{
    (void)state;
    error_stats s = measure(VB_FORMAT_RGB10A2);
    assert_true(s.mean <= 0.045);
    assert_true(s.max <= 0.1);
}

/* rgba8u (UNORM8, no exact 0): measured against rgba8 on the same vectors, and
 * against plain per-component rounding of t*0.5+0.5 */
static void quantize_rgba8u(void** state)
{
    (void)state;
    error_stats s = measure(VB_FORMAT_RGBA8U), s8 = measure(VB_FORMAT_RGBA8);
    print_message("[ quantize ] rgba8u - rgba8: mean %+.4f deg  max %+.4f deg\n", s.mean - s8.mean, s.max - s8.max);
    assert_true(s.mean <= 0.06);
    assert_true(s.max <= 0.33); /* atan(sqrt(2)/255) = 0.318 along an axis */

    vb_format f = VB_FORMAT_RGBA8U;
    error_stats plain = angle_stats(QUANTIZE_SEED, SAMPLES, plain_rounding_sample, &f);
    print_message("[ quantize ] rgba8u plain rounding: mean %.4f deg  max %.4f deg\n", plain.mean, plain.max);
    assert_true(s.mean < 0.5 * plain.mean);
    assert_true(s.max < plain.max);
}

static void quantize_rgba16f(void** state)
{
    (void)state;
    error_stats s = measure(VB_FORMAT_RGBA16F);
    assert_true(s.max <= 0.025);
}

static void quantize_rgba32f(void** state)
{
    (void)state;
    error_stats s = measure(VB_FORMAT_RGBA32F);
    assert_true(s.max <= 1e-4); /* exact floats: only the angle computation's rounding */
}

static void format_table(void** state)
{
    (void)state;
    static const struct {
        const char* name;
        uint32_t vk;
        uint32_t bytes;
    } expect[VB_FORMAT_COUNT] = {{"rgba8", 38, 4},
                                 {"rgb10a2", 64, 4},
                                 {"rgba16f", 97, 8},
                                 {"rgba32f", 109, 16},
                                 {"rgba8u", 37, 4}};
    for (int f = 0; f < VB_FORMAT_COUNT; ++f) {
        const vb_format_info* info = vb_format_get((vb_format)f);
        assert_non_null(info);
        assert_string_equal(info->name, expect[f].name);
        assert_int_equal(info->vk_format, expect[f].vk);
        assert_int_equal(info->bytes, expect[f].bytes);
        assert_int_equal(vb_format_parse(expect[f].name), f);
    }
    assert_string_equal(vb_format_get(VB_FORMAT_RGB10A2)->vk_name, "VK_FORMAT_A2B10G10R10_UNORM_PACK32");
    assert_int_equal(vb_format_parse("RGBA16F"), VB_FORMAT_RGBA16F);
    assert_int_equal(vb_format_parse("rgba"), VB_FORMAT_COUNT);
    assert_int_equal(vb_format_parse("rgba88"), VB_FORMAT_COUNT);
    assert_int_equal(vb_format_parse(""), VB_FORMAT_COUNT);
    assert_int_equal(vb_format_parse(NULL), VB_FORMAT_COUNT);
    assert_null(vb_format_get(VB_FORMAT_COUNT));
}

static uint32_t le32(const uint8_t* p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint16_t le16(const uint8_t* p) { return (uint16_t)(p[0] | p[1] << 8); }

/* Empty texels and the handedness sign, byte for byte (SPEC §5). */
static void empty_and_w(void** state)
{
    (void)state;
    const float empty[4] = {0, 0, 0, 0};
    uint8_t b[16], zero[16] = {0};
    float out[4];

    for (int f = 0; f < VB_FORMAT_COUNT; ++f) {
        if (f == VB_FORMAT_RGB10A2 || f == VB_FORMAT_RGBA8U)
            continue;
        memset(b, 0xee, sizeof(b));
        vb_pack_texel((vb_format)f, empty, b);
        assert_memory_equal(b, zero, vb_format_get((vb_format)f)->bytes);
        vb_unpack_texel((vb_format)f, b, out);
        assert_true(out[0] == 0 && out[1] == 0 && out[2] == 0 && out[3] == 0);
    }
    /* rgb10a2: xyz = 512 (decodes to +1/1023, the code nearest 0), A = 0 */
    vb_pack_texel(VB_FORMAT_RGB10A2, empty, b);
    assert_int_equal(le32(b), 512u | 512u << 10 | 512u << 20);
    vb_unpack_texel(VB_FORMAT_RGB10A2, b, out);
    assert_near(out[0], 1.0 / 1023.0, 1e-7);
    assert_true(out[3] == 0.0f);

    const float px_pos[4] = {1, 0, 0, 1}, nz_neg[4] = {0, 0, -1, -1};
    /* rgba8u: 128 (decodes to +1/255) in all four bytes: neither +1 (255) nor -1 (0) */
    vb_pack_texel(VB_FORMAT_RGBA8U, empty, b);
    assert_int_equal(le32(b), 0x80808080u);
    vb_unpack_texel(VB_FORMAT_RGBA8U, b, out);
    assert_near(out[0], 1.0 / 255.0, 1e-7);
    assert_true(out[3] == 0.0f);

    /* rgba8: SNORM bytes, w = +-127 */
    vb_pack_texel(VB_FORMAT_RGBA8, px_pos, b);
    assert_int_equal(b[0], 127);
    assert_int_equal(b[1], 0);
    assert_int_equal(b[2], 0);
    assert_int_equal(b[3], 127);
    vb_pack_texel(VB_FORMAT_RGBA8, nz_neg, b);
    assert_int_equal(b[2], 0x81); /* -127 */
    assert_int_equal(b[3], 0x81);
    vb_unpack_texel(VB_FORMAT_RGBA8, b, out);
    assert_true(out[2] == -1.0f && out[3] == -1.0f);
    /* SNORM -128 decodes to -1 as well (max(c/127, -1)) */
    const uint8_t m128[4] = {0x80, 0, 0, 0x80};
    vb_unpack_texel(VB_FORMAT_RGBA8, m128, out);
    assert_true(out[0] == -1.0f && out[3] == -1.0f);

    /* rgb10a2: R bits 0-9, G 10-19, B 20-29, A 30-31: 1 = w -1, 2 = w +1 */
    vb_pack_texel(VB_FORMAT_RGB10A2, px_pos, b);
    assert_int_equal(le32(b), 1023u | 512u << 10 | 512u << 20 | 2u << 30);
    vb_pack_texel(VB_FORMAT_RGB10A2, nz_neg, b);
    assert_int_equal(le32(b), 512u | 512u << 10 | 0u << 20 | 1u << 30);
    vb_unpack_texel(VB_FORMAT_RGB10A2, b, out);
    assert_true(out[2] == -1.0f && out[3] == -1.0f);
    const uint8_t a3[4] = {0, 0, 0, 0xc0};
    vb_unpack_texel(VB_FORMAT_RGB10A2, a3, out);
    assert_true(out[0] == -1.0f && out[3] == 1.0f);

    /* rgba16f: +-1 halves */
    vb_pack_texel(VB_FORMAT_RGBA16F, px_pos, b);
    assert_int_equal(le16(b), 0x3c00);
    assert_int_equal(le16(b + 2), 0);
    assert_int_equal(le16(b + 6), 0x3c00);
    vb_pack_texel(VB_FORMAT_RGBA16F, nz_neg, b);
    assert_int_equal(le16(b + 4), 0xbc00);
    assert_int_equal(le16(b + 6), 0xbc00);

    /* rgba8u: UNORM bytes, t*0.5+0.5; A = 255 for +1, 0 for -1; A reads as a shader's
     * w = A*2-1: |w| < 0.5 (A 64..191) is empty */
    vb_pack_texel(VB_FORMAT_RGBA8U, px_pos, b);
    assert_int_equal(le32(b), 255u | 128u << 8 | 128u << 16 | 255u << 24);
    vb_pack_texel(VB_FORMAT_RGBA8U, nz_neg, b);
    assert_int_equal(le32(b), 128u | 128u << 8 | 0u << 16 | 0u << 24);
    vb_unpack_texel(VB_FORMAT_RGBA8U, b, out);
    assert_true(out[2] == -1.0f && out[3] == -1.0f);
    static const struct {
        uint8_t a;
        float w;
    } alpha[] = {{0, -1}, {63, -1}, {64, 0}, {128, 0}, {191, 0}, {192, 1}, {255, 1}};
    for (size_t i = 0; i < sizeof(alpha) / sizeof(alpha[0]); ++i) {
        const uint8_t t8[4] = {255, 128, 128, alpha[i].a};
        vb_unpack_texel(VB_FORMAT_RGBA8U, t8, out);
        assert_true(out[3] == alpha[i].w);
    }

    /* rgba32f: exact floats, w normalized to its sign */
    const float t32[4] = {0.6f, -0.8f, 0.0f, -0.25f};
    vb_pack_texel(VB_FORMAT_RGBA32F, t32, b);
    vb_unpack_texel(VB_FORMAT_RGBA32F, b, out);
    assert_true(out[0] == 0.6f && out[1] == -0.8f && out[2] == 0.0f && out[3] == -1.0f);
    assert_int_equal(le32(b + 4), 0xbf4ccccdu);

    /* a zero direction keeps its w (not empty) */
    const float zw[4] = {0, 0, 0, 1};
    vb_pack_texel(VB_FORMAT_RGBA8, zw, b);
    assert_int_equal(le32(b), 127u << 24);
}

/* NaN/Inf never reach a file (SPEC §4): they pack as empty. */
static void non_finite_is_empty(void** state)
{
    (void)state;
    const float bad[3][4] = {{NAN, 0, 1, 1}, {0, INFINITY, 0, 1}, {1, 0, 0, NAN}};
    for (int f = 0; f < VB_FORMAT_COUNT; ++f)
        for (int i = 0; i < 3; ++i) {
            uint8_t b[16], e[16];
            const float empty[4] = {0, 0, 0, 0};
            vb_pack_texel((vb_format)f, bad[i], b);
            vb_pack_texel((vb_format)f, empty, e);
            assert_memory_equal(b, e, vb_format_get((vb_format)f)->bytes);
        }
    /* huge, tiny and non-unit inputs: only the direction matters */
    const float odd[3][4] = {{3e38f, 1e38f, 0, 1}, {1e-40f, 0, 2e-40f, 1}, {0.5f, 0.5f, 0, 1}};
    for (int f = 0; f < VB_FORMAT_COUNT; ++f)
        for (int i = 0; i < 3; ++i) {
            uint8_t b[16];
            float out[4];
            vb_pack_texel((vb_format)f, odd[i], b);
            vb_unpack_texel((vb_format)f, b, out);
            for (int j = 0; j < 4; ++j)
                assert_true(isfinite(out[j]));
            assert_true(angle_f(odd[i], out) < 0.5);
        }
}

/* Exact half conversions for known values (IEEE 754 binary16, round to nearest even). */
static void half_known_values(void** state)
{
    (void)state;
    static const struct {
        float f;
        uint16_t h;
    } to_half[] = {
        {0.0f, 0x0000},
        {-0.0f, 0x8000},
        {1.0f, 0x3c00},
        {-2.0f, 0xc000},
        {0.5f, 0x3800},
        {65504.0f, 0x7bff},
        {65519.99f, 0x7bff},
        {65520.0f, 0x7c00},
        {1e6f, 0x7c00},
        {-1e30f, 0xfc00},
        {0x1p-14f, 0x0400},
        {0x1p-24f, 0x0001},
        {0x1p-25f, 0x0000} /* tie -> even 0 */,
        {0x1.8p-25f, 0x0001},
        {0x3p-25f, 0x0002} /* 1.5 units: tie -> even 2 */,
        {0x1.ff8p-15f, 0x03ff},
        {0x1.ffcp-15f, 0x0400} /* rounds up into the normals */,
        {1.0f + 0x1p-11f, 0x3c00} /* tie -> even */,
        {1.0f + 0x3p-11f, 0x3c02},
        {1.0f + 0x1p-10f, 0x3c01},
        {0.1f, 0x2e66},
        {1.0f / 3.0f, 0x3555},
        {-0.7071068f, 0xb9a8},
        {INFINITY, 0x7c00},
        {-INFINITY, 0xfc00},
        {1e-30f, 0x0000},
        {-1e-30f, 0x8000},
    };
    for (size_t i = 0; i < sizeof(to_half) / sizeof(to_half[0]); ++i) {
        uint16_t h = vb_half_from_float(to_half[i].f);
        if (h != to_half[i].h)
            print_error("half(%a) = 0x%04x, expected 0x%04x\n", (double)to_half[i].f, h, to_half[i].h);
        assert_int_equal(h, to_half[i].h);
    }
    uint16_t hn = vb_half_from_float(NAN);
    assert_int_equal(hn & 0x7c00, 0x7c00);
    assert_true((hn & 0x03ff) != 0);

    static const struct {
        uint16_t h;
        float f;
    } to_float[] = {
        {0x3c00, 1.0f},         {0xc000, -2.0f},     {0x7bff, 65504.0f},    {0x0400, 0x1p-14f}, {0x0001, 0x1p-24f},
        {0x03ff, 0x1.ff8p-15f}, {0x8001, -0x1p-24f}, {0x3555, 0x1.554p-2f}, {0x7c00, INFINITY}, {0xfc00, -INFINITY},
    };
    for (size_t i = 0; i < sizeof(to_float) / sizeof(to_float[0]); ++i)
        assert_true(vb_half_to_float(to_float[i].h) == to_float[i].f);
    assert_true(isnan(vb_half_to_float(0x7e00)));
    assert_true(isnan(vb_half_to_float(0xfc01)));
    assert_true(signbit(vb_half_to_float(0x8000)) && vb_half_to_float(0x8000) == 0.0f);

    /* every non-NaN half survives the round trip bit for bit */
    for (uint32_t h = 0; h < 0x10000u; ++h) {
        if ((h & 0x7c00) == 0x7c00 && (h & 0x3ff))
            assert_true(isnan(vb_half_to_float((uint16_t)h)));
        else
            assert_int_equal(vb_half_from_float(vb_half_to_float((uint16_t)h)), h);
    }
}

/* half_from_float against an independent reference: the nearest of the sorted
 * positive halves by binary search, ties to the even bit pattern. */
static uint16_t ref_half(float f)
{
    double x = fabs((double)f);
    uint16_t sign = signbit(f) ? 0x8000 : 0;
    if (x >= 65520.0) /* the midpoint of 65504 and 2^16 and above: inf */
        return (uint16_t)(sign | 0x7c00);
    uint32_t lo = 0, hi = 0x7bff;
    while (lo < hi) { /* the largest half <= x */
        uint32_t mid = (lo + hi + 1) / 2;
        if ((double)vb_half_to_float((uint16_t)mid) <= x)
            lo = mid;
        else
            hi = mid - 1;
    }
    if (lo == 0x7bff)
        return (uint16_t)(sign | lo);
    double d0 = x - vb_half_to_float((uint16_t)lo), d1 = vb_half_to_float((uint16_t)(lo + 1)) - x;
    uint32_t r = d0 < d1 ? lo : (d1 < d0 ? lo + 1 : ((lo & 1) ? lo + 1 : lo));
    return (uint16_t)(sign | r);
}

static void half_matches_reference(void** state)
{
    (void)state;
    /* a stride through all finite float bit patterns, plus dense runs around the
     * subnormal/normal boundary, ties and the overflow threshold */
    for (uint64_t u = 0; u < 0x100000000ull; u += 4099) {
        float f;
        uint32_t b = (uint32_t)u;
        memcpy(&f, &b, 4);
        if (!isfinite(f))
            continue;
        uint16_t got = vb_half_from_float(f), want = ref_half(f);
        if (got != want)
            print_error("half(%a): 0x%04x, reference 0x%04x\n", (double)f, got, want);
        assert_int_equal(got, want);
    }
    static const uint32_t centers[] = {0x38800000u, 0x33000000u, 0x477fe000u, 0x477ff000u, 0x3f801000u};
    for (size_t c = 0; c < sizeof(centers) / sizeof(centers[0]); ++c)
        for (int64_t d = -20000; d <= 20000; ++d) {
            uint32_t b = (uint32_t)((int64_t)centers[c] + d);
            float f;
            memcpy(&f, &b, 4);
            assert_int_equal(vb_half_from_float(f), ref_half(f));
            assert_int_equal(vb_half_from_float(-f), ref_half(-f));
        }
}

/* unpack(pack(t)) keeps the direction for known directions, and the packings respect
 * the symmetries of the search (sign flips, axis permutations). */
static void round_trip_directions(void** state)
{
    (void)state;
    const double s3 = 1.0 / sqrt(3.0), s2 = 1.0 / sqrt(2.0);
    const double dirs[][3] = {
        {1, 0, 0},
        {0, 1, 0},
        {0, 0, 1},
        {-1, 0, 0},
        {0, -1, 0},
        {0, 0, -1},
        {s3, s3, s3},
        {-s3, s3, -s3},
        {s2, s2, 0},
        {0, -s2, s2},
        {0.6, 0.8, 0},
        {0.48, 0.6, 0.64},
        {0.999, 0.0447101778, 0},
    };
    const double bound[VB_FORMAT_COUNT] = {0.32, 0.1, 0.025, 1e-4, 0.33};
    for (int f = 0; f < VB_FORMAT_COUNT; ++f)
        for (size_t i = 0; i < sizeof(dirs) / sizeof(dirs[0]); ++i) {
            double n = sqrt(dirs[i][0] * dirs[i][0] + dirs[i][1] * dirs[i][1] + dirs[i][2] * dirs[i][2]);
            float t[4] = {(float)(dirs[i][0] / n), (float)(dirs[i][1] / n), (float)(dirs[i][2] / n), -1.0f};
            uint8_t b[16];
            float out[4];
            vb_pack_texel((vb_format)f, t, b);
            vb_unpack_texel((vb_format)f, b, out);
            assert_true(angle_f(t, out) <= bound[f]);
            assert_true(out[3] == -1.0f);
            for (int j = 0; j < 3; ++j) /* signs kept */
                if (fabsf(t[j]) > 0.01f)
                    assert_true((out[j] > 0) == (t[j] > 0));
            if (i < 6 && f != VB_FORMAT_RGB10A2 && f != VB_FORMAT_RGBA8U) /* UNORM has no 0: k = +-1 at best */
                assert_true(angle_f(t, out) == 0.0);
        }

    rng_state = 12345;
    for (int i = 0; i < 20000; ++i) {
        float t[4], flipped[4], perm[4];
        random_unit(t);
        flipped[0] = -t[0], flipped[1] = t[1], flipped[2] = -t[2], flipped[3] = t[3];
        perm[0] = t[2], perm[1] = t[0], perm[2] = t[1], perm[3] = t[3];
        uint8_t a[4], b[4], c[4];
        vb_pack_texel(VB_FORMAT_RGBA8, t, a);
        vb_pack_texel(VB_FORMAT_RGBA8, flipped, b);
        vb_pack_texel(VB_FORMAT_RGBA8, perm, c);
        assert_int_equal((int8_t)b[0], -(int8_t)a[0]);
        assert_int_equal(b[1], a[1]);
        assert_int_equal((int8_t)b[2], -(int8_t)a[2]);
        if (fabsf(t[0]) != fabsf(t[1]) && fabsf(t[1]) != fabsf(t[2]) && fabsf(t[0]) != fabsf(t[2])) {
            assert_int_equal(c[0], a[2]);
            assert_int_equal(c[1], a[0]);
            assert_int_equal(c[2], a[1]);
        }
        /* rgba8u flips: code c <-> 255 - c */
        vb_pack_texel(VB_FORMAT_RGBA8U, t, a);
        vb_pack_texel(VB_FORMAT_RGBA8U, flipped, b);
        assert_int_equal(b[0], 255 - a[0]);
        assert_int_equal(b[1], a[1]);
        assert_int_equal(b[2], 255 - a[2]);
        /* rgb10a2 flips: code c <-> 1023 - c */
        vb_pack_texel(VB_FORMAT_RGB10A2, t, a);
        vb_pack_texel(VB_FORMAT_RGB10A2, flipped, b);
        uint32_t pa = le32(a), pb = le32(b);
        assert_int_equal(pb & 0x3ff, 1023 - (pa & 0x3ff));
        assert_int_equal((pb >> 10) & 0x3ff, (pa >> 10) & 0x3ff);
        assert_int_equal((pb >> 20) & 0x3ff, 1023 - ((pa >> 20) & 0x3ff));
    }
}

/* blend_of_neighbours' samples: two texels DELTA apart, packed, blended 3:1 as a trilinear
 * fetch does, against the same blend of the exact vectors; the decoded lengths kept */
typedef struct blend_samples {
    vb_format f;
    double delta, len_min, len_max;
} blend_samples;

static double blend_sample(void* user)
{
    blend_samples* b = (blend_samples*)user;
    float u[4], w[4];
    random_unit(u);
    random_unit(w);
    double d = u[0] * w[0] + u[1] * w[1] + u[2] * w[2], v[3], n = 0;
    for (int j = 0; j < 3; ++j)
        v[j] = w[j] - d * u[j], n += v[j] * v[j];
    if (n < 1e-6)
        return 0.0; /* skipped */
    float t0[4] = {0, 0, 0, 1}, t1[4] = {0, 0, 0, 1};
    for (int j = 0; j < 3; ++j) {
        t0[j] = u[j];
        t1[j] = (float)(cos(b->delta) * u[j] + sin(b->delta) * v[j] / sqrt(n));
    }
    uint8_t p0[16], p1[16];
    float q0[4], q1[4], blend[3], exact[3];
    vb_pack_texel(b->f, t0, p0);
    vb_pack_texel(b->f, t1, p1);
    vb_unpack_texel(b->f, p0, q0);
    vb_unpack_texel(b->f, p1, q1);
    for (int j = 0; j < 3; ++j) {
        blend[j] = 0.75f * q0[j] + 0.25f * q1[j];
        exact[j] = 0.75f * t0[j] + 0.25f * t1[j];
    }
    double len = sqrt((double)q0[0] * q0[0] + (double)q0[1] * q0[1] + (double)q0[2] * q0[2]);
    b->len_min = len < b->len_min ? len : b->len_min;
    b->len_max = len > b->len_max ? len : b->len_max;
    return angle_f(blend, exact);
}

/* A trilinear fetch blends neighbours before the shader renormalizes: their lengths
 * must stay close, or the blend leans towards the longer one.  Neighbours 5 degrees
 * apart (a coarse grid on a curved surface), blended 3:1, against the same blend of
 * the exact vectors. */
static void blend_of_neighbours(void** state)
{
    (void)state;
    /* mean, degrees; measured 0.083 0.017 0.0023, and rgba8u (index 4) 0.083 */
    const double bound[VB_FORMAT_COUNT] = {0.1, 0.025, 0.005, 0, 0.1};
    for (int f = 0; f < VB_FORMAT_COUNT; ++f) {
        if (f == VB_FORMAT_RGBA32F) /* exact */
            continue;
        blend_samples b = {(vb_format)f, 5.0 * 3.14159265358979323846 / 180.0, 1e9, 0};
        error_stats s = angle_stats(4242, 50000, blend_sample, &b);
        print_message("[ blend    ] %-8s mean %.4f deg  max %.4f deg  lengths %.3f..%.3f\n",
                      vb_format_get((vb_format)f)->name, s.mean, s.max, b.len_min, b.len_max);
        assert_true(s.mean <= bound[f]);
        if (f == VB_FORMAT_RGBA8 ||
            f == VB_FORMAT_RGBA8U) /* largest code 104..127 (209..255): |xyz| in [0.82, sqrt(3)] */
            assert_true(b.len_min >= 0.8 && b.len_max <= 1.74);
        else if (f == VB_FORMAT_RGB10A2) /* unit length, give or take 8 odd codes of ~590 */
            assert_true(b.len_min >= 0.965 && b.len_max <= 1.035);
        else /* half: 4 units of 2^-11 */
            assert_true(b.len_min >= 0.99 && b.len_max <= 1.01);
    }
}

/* The AVX2 and AVX-512 builds of the packing (issue 13: the search in 8 and 16 lanes, not
 * 4) give the bytes of the baseline build, for every packing: random directions of every kind the search
 * meets (general, on a plane, near an axis, components near a rounding tie, tiny and huge
 * lengths), the seam side codes of w, zeros of both signs, non-finite values. */
static void isa_variants_identical(void** state)
{
    (void)state;
    uint8_t base[16], wide[16];
    const float probe[4] = {0.6f, 0.0f, -0.8f, 1.0f};
    int have[3] = {1, 0, 0};
    for (int isa = 1; isa <= 2; ++isa)
        have[isa] = vb__pack_texel_isa(VB_FORMAT_RGBA8, probe, wide, isa);
    if (!have[1] && !have[2]) {
        print_message("[ isa      ] neither avx2 nor avx-512 on this CPU: skipped\n");
        skip();
    }
    rng_state = 20261225;
    static const float specials[] = {0.0f, -0.0f, 1.0f, -1.0f, 1e-30f, 1e30f, 0.5f, 0.75f, 0.999f};
    uint64_t n = 0;
    for (int i = 0; i < 400000; ++i) {
        float t[4];
        random_unit(t);
        const int kind = i % 8;
        if (kind == 1) /* on a coordinate plane */
            t[(i / 8) % 3] = (i / 24) % 2 ? -0.0f : 0.0f;
        else if (kind == 2) /* near an axis */
            t[(i / 8) % 3] = 1.0f, t[(i / 8 + 1) % 3] *= 1e-3f;
        else if (kind == 3) { /* a component at a grid's rounding tie, +- an ulp */
            const float tie = ((float)(i % 127) + 0.5f) / 127.0f;
            t[(i / 8) % 3] = nextafterf(tie, (i / 8) % 2 ? 2.0f : -2.0f);
        } else if (kind == 4) /* a length far from 1 */
            for (int c = 0; c < 3; ++c)
                t[c] *= (i / 8) % 2 ? 1e-20f : 1e20f;
        else if (kind == 5) /* specials in any slot, w too */
            t[(i / 8) % 4] = specials[(i / 32) % (sizeof(specials) / sizeof(specials[0]))];
        else if (kind == 6) /* a seam side in |w| */
            t[3] = (float)(0.5 + 0.5 * rng_uniform()) * ((i / 8) % 2 ? -1.0f : 1.0f);
        else if (kind == 7 && (i / 8) % 16 == 0) /* non-finite */
            t[(i / 128) % 4] = (i / 128) % 2 ? INFINITY : NAN;
        for (int f = 0; f < VB_FORMAT_COUNT; ++f) {
            memset(base, 0xa5, sizeof(base));
            assert_true(vb__pack_texel_isa((vb_format)f, t, base, 0));
            for (int isa = 1; isa <= 2; ++isa) {
                if (!have[isa])
                    continue;
                memset(wide, 0x5a, sizeof(wide));
                assert_true(vb__pack_texel_isa((vb_format)f, t, wide, isa));
                assert_memory_equal(base, wide, vb_format_get((vb_format)f)->bytes);
                ++n;
            }
        }
    }
    print_message("[ isa      ] %llu packings (avx2: %s, avx-512: %s): the bytes of the baseline\n",
                  (unsigned long long)n, have[1] ? "yes" : "no", have[2] ? "yes" : "no");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(format_table),           cmocka_unit_test(empty_and_w),
        cmocka_unit_test(non_finite_is_empty),    cmocka_unit_test(half_known_values),
        cmocka_unit_test(half_matches_reference), cmocka_unit_test(round_trip_directions),
        cmocka_unit_test(quantize_rgba8),         cmocka_unit_test(quantize_rgb10a2),
        cmocka_unit_test(quantize_rgba8u),        cmocka_unit_test(quantize_rgba16f),
        cmocka_unit_test(quantize_rgba32f),       cmocka_unit_test(blend_of_neighbours),
        cmocka_unit_test(isa_variants_identical),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
