/* This file is part of volbake; see vb.h for version/license details */
/* Texel packings of SPEC §5 and their direction-optimal quantization.
 *
 * Quantization (SPEC §5, targets in §7) picks the representable vector whose
 * DIRECTION is closest to t, not the per-component rounding of t: a shader
 * renormalizes after the trilinear fetch, so the length is a free parameter of the
 * search (within limits, see below).  Undoing the decode, each packing is a grid of magnitudes: SNORM8
 * codes c in 0..127 (decode c/127), UNORM10 k = 2c - 1023 in the odd integers
 * 1..1023 (decode k/1023), UNORM8 k = 2c - 255 in the odd integers 1..255 (decode
 * k/255: the same odd-integer grid, a smaller top), and the halves in [0, 1].
 *
 * The search runs along the ray: the largest |component| takes a few values m near
 * a chosen scale and the two others are rounded to the grid at that scale; the
 * candidate with the smallest sin^2 of the angle wins (a smaller m wins when its
 * rounding residuals happen to be small).  Rounding a minor component the other way
 * never won in measurements, so it is not tried.  The scale is also a choice about
 * lengths: a trilinear fetch blends the texels before the shader renormalizes, so
 * neighbours of very different lengths pull the blend towards the longer one.  The
 * ranges below keep the lengths close (numbers next to them).  Everything is
 * symmetric under sign flips and axis permutations: the search works on |t| with the
 * largest axis first and the signs are restored after.  Float arithmetic only, in a
 * fixed order, so the result depends on nothing but the input. */
#include "vb_internal.h"

#include <math.h>
#include <string.h>

static const vb_format_info g_formats[VB_FORMAT_COUNT] = {
    {"rgba8", "VK_FORMAT_R8G8B8A8_SNORM", 38, 4},        {"rgb10a2", "VK_FORMAT_A2B10G10R10_UNORM_PACK32", 64, 4},
    {"rgba16f", "VK_FORMAT_R16G16B16A16_SFLOAT", 97, 8}, {"rgba32f", "VK_FORMAT_R32G32B32A32_SFLOAT", 109, 16},
    {"rgba8u", "VK_FORMAT_R8G8B8A8_UNORM", 37, 4},
};

const vb_format_info* vb_format_get(vb_format f) { return (unsigned)f < VB_FORMAT_COUNT ? &g_formats[f] : NULL; }

vb_format vb_format_parse(const char* name)
{
    if (!name)
        return VB_FORMAT_COUNT;
    for (int f = 0; f < VB_FORMAT_COUNT; ++f) {
        const char* a = g_formats[f].name;
        const char* b = name;
        while (*a && (*b | 0x20) == *a) /* ASCII case-insensitive: names are [a-z0-9] */
            ++a, ++b;
        if (!*a && !*b)
            return (vb_format)f;
    }
    return VB_FORMAT_COUNT;
}

/* ------------------------------------------------------------------ half */

static uint32_t f2u(float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    return u;
}

static float u2f(uint32_t u)
{
    float f;
    memcpy(&f, &u, 4);
    return f;
}

uint16_t vb_half_from_float(float f)
{
    uint32_t x = f2u(f);
    uint16_t sign = (uint16_t)((x >> 16) & 0x8000u);
    uint32_t ax = x & 0x7fffffffu;
    if (ax >= 0x7f800000u) /* inf stays inf; NaN becomes a quiet NaN */
        return (uint16_t)(sign | (ax > 0x7f800000u ? 0x7e00u : 0x7c00u));
    if (ax >= 0x47800000u) /* >= 65536: past the largest finite half, even after rounding */
        return (uint16_t)(sign | 0x7c00u);
    if (ax < 0x38800000u) {
        /* half subnormal (or zero): adding 0.5f puts the 2^-24 unit at float's last
         * mantissa bit, so the FPU's own add does the round-to-nearest-even */
        float r = u2f(ax) + 0.5f;
        return (uint16_t)(sign | (f2u(r) - 0x3f000000u));
    }
    /* normal: rebias the exponent (127 -> 15) and round 13 mantissa bits to nearest
     * even; a carry out of the mantissa correctly bumps the exponent (65520 -> inf) */
    uint32_t odd = (ax >> 13) & 1u;
    ax += 0xc8000fffu + odd; /* (15 - 127) << 23, plus the rounding bias */
    return (uint16_t)(sign | (ax >> 13));
}

float vb_half_to_float(uint16_t h)
{
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16;
    uint32_t e = (h >> 10) & 0x1fu, m = h & 0x3ffu;
    if (e == 0) /* zero or subnormal: m * 2^-24, exact in float */
        return u2f(sign | f2u((float)m * 0x1p-24f));
    if (e == 31) /* inf, or NaN with its payload */
        return u2f(sign | 0x7f800000u | (m << 13));
    return u2f(sign | ((e + 112u) << 23) | (m << 13));
}

/* ------------------------------------------------------------------ search */

#if defined(__GNUC__)
/* one copy per packing, with its grid constant: the loop has no branch and vectorizes */
#define SPECIALIZE inline __attribute__((always_inline))
#else
#define SPECIALIZE inline
#endif

/* The three quantized packings as grids of representable magnitudes. */
typedef enum grid {
    GRID_SNORM8,  /* integers 0..127 (decode c/127) */
    GRID_UNORM10, /* odd integers 1..1023: k = 2c - 1023 (decode k/1023); also UNORM8's
                   * odd integers 1..255 (k = 2c - 255): the rounding is the same */
    GRID_HALF,    /* half floats in [0, 1] */
} grid;

/* Nearest grid value to x in [0, top]: the compiler specializes each caller. */
static SPECIALIZE float grid_round(grid g, float x)
{
    switch (g) {
    case GRID_SNORM8: return (float)(int)(x + 0.5f);
    case GRID_UNORM10: return 2.0f * (float)(int)(x * 0.5f) + 1.0f;
    default: {
        /* normal halves (>= 2^-14): round float's mantissa to 10 bits, nearest even;
         * subnormal halves are multiples of 2^-24, the ulp of 0.5f, so the add rounds */
        uint32_t q = f2u(x);
        uint32_t normal = (q + 0xfffu + ((q >> 13) & 1u)) & ~0x1fffu;
        uint32_t subnormal = f2u((x + 0.5f) - 0.5f);
        uint32_t is_normal = 0u - (uint32_t)(q >= 0x38800000u); /* a mask: no branch */
        return u2f((normal & is_normal) | (subnormal & ~is_normal));
    }
    }
}

/* Search along the ray (see the top of the file).  a: |t| (finite, not all zero).
 * The largest component takes `steps` values spaced dm apart (steps <= MAX_STEPS):
 * down from q (the largest code) or, with around_unit, centred on the value that gives
 * the vector unit length (never above q); the other two the nearest grid value at that
 * scale.  Writes the winner (a's axes). */
#define MAX_STEPS 64 /* a power of two: k lives in the key's low bits */
static SPECIALIZE void ray_search(grid g, const float a[3], float q, float dm, int around_unit, int steps, float c[3])
{
    int i0 = a[0] >= a[1] ? (a[0] >= a[2] ? 0 : 2) : (a[1] >= a[2] ? 1 : 2);
    int i1 = i0 == 0 ? 1 : 0, i2 = i0 == 2 ? 1 : 2;
    float r1 = a[i1] / a[i0], r2 = a[i2] / a[i0];         /* in [0, 1] */
    float inv_n = 1.0f / sqrtf(1.0f + r1 * r1 + r2 * r2); /* from the ratios: no overflow */
    float u1 = r1 * inv_n, u2 = r2 * inv_n;               /* of the unit direction */
    float top = q;
    if (around_unit) /* |c| = m / u_major: m = q u_major is unit length; the window
                      * slides down where it would pass q.  A fixed count vectorizes. */
        top = fminf(q, grid_round(g, q * inv_n) + dm * (float)(steps / 2));

    /* sin^2 of each candidate's angle: with c = m a/a_major + e (e has no major
     * component) and u = a/|a|, |c x u|^2 = |e|^2 - (e.u)^2, over |c|^2.  The score
     * (>= 0, so its bits order like the float, also as signed integers) keeps all but
     * its 6 lowest mantissa bits, which hold k: one integer minimum then finds the best
     * k, the first one on ties, without a branch, and the loop vectorizes (2^-17
     * relative on sin^2: no visible effect). */
    int32_t best_key = INT32_MAX;
    for (int k = 0; k < steps; ++k) {
        float m = top - dm * (float)k;
        float x1 = m * r1, x2 = m * r2;
        float c1 = grid_round(g, x1), c2 = grid_round(g, x2);
        float e1 = c1 - x1, e2 = c2 - x2;
        float et = e1 * u1 + e2 * u2;
        float score = (e1 * e1 + e2 * e2 - et * et) / (m * m + c1 * c1 + c2 * c2);
        int32_t key = (int32_t)((f2u(score) & ~(uint32_t)(MAX_STEPS - 1)) | (uint32_t)k);
        best_key = key < best_key ? key : best_key;
    }
    /* the same arithmetic again for the winner */
    float m = top - dm * (float)(best_key & (MAX_STEPS - 1));
    c[i0] = m;
    c[i1] = grid_round(g, m * r1);
    c[i2] = grid_round(g, m * r2);
}

/* Search ranges, measured over 200k random unit vectors (tests/unit/test_pack.c; SPEC
 * §7 targets in brackets), and on pairs of neighbours 1.4 and 5 degrees apart blended
 * 3:1, as a trilinear fetch does: the vector lengths must not vary much between
 * neighbours, or the blend leans towards the longer one.
 *
 * SNORM8 has few codes: only the largest component near 127 reaches the target, so
 * the search runs down from 127.  24 steps (m in [104, 127], lengths within 18%):
 * 0.040 deg mean, 0.27 max [0.05, 0.32]; blended 0.038 / 0.083 mean.  64 steps
 * would reach 0.031 for single texels but blend to 0.061 / 0.19 (max 0.84): lengths
 * then vary up to 2x between neighbours. */
#define SNORM8_STEPS 24
/* UNORM10 and half have precision to spare: unit-length vectors (xyz = t, SPEC §5)
 * give up little and blend best.  UNORM10: 16 odd values around the unit length:
 * 0.013 mean, 0.068 max [0.045, 0.1]. */
#define UNORM10_STEPS 16
/* UNORM8 (rgba8u) has SNORM8's resolution (steps of 2/255 against 1/127), so it runs
 * down from the largest code like rgba8: 24 odd values, m in [209, 255] (lengths
 * within 18%): 0.040 deg mean, 0.27 max over random directions (rgba8: 0.040, 0.27);
 * blended 0.083 mean, as rgba8.  It has no exact 0: a minor component is at least
 * 1/255, so a direction along an axis is off by atan(sqrt(2)/255) = 0.32 deg. */
#define RGBA8U_STEPS 24
/* half: 8 values around the unit length, 2^-11 apart: 0.002 mean, 0.015 max [max 0.025] */
#define HALF_STEPS 8

/* ------------------------------------------------------------------ pack */

static void put16(uint8_t* p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t* p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static uint16_t get16(const uint8_t* p) { return (uint16_t)(p[0] | p[1] << 8); }

static uint32_t get32(const uint8_t* p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The packing of one texel, compiled twice (below): the search's loops vectorize 4 lanes
 * wide for the baseline ISA and 8 for AVX2, with the same float operations in every lane
 * (IEEE, no FMA: -ffp-contract=off) and an order-free integer minimum, so the same bytes. */
static SPECIALIZE void pack_texel(vb_format f, const float t[4], uint8_t* out)
{
    /* Non-finite input never reaches a file (SPEC §4): such a texel packs as empty.
     * xyz = 0 with w != 0 keeps its w (a zero direction, not an empty texel). */
    float xyz[3] = {t[0], t[1], t[2]};
    int w = t[3] > 0.0f ? 1 : (t[3] < 0.0f ? -1 : 0);
    if (!(isfinite(t[0]) && isfinite(t[1]) && isfinite(t[2]) && isfinite(t[3]))) {
        xyz[0] = xyz[1] = xyz[2] = 0.0f;
        w = 0;
    }
    float a[3] = {fabsf(xyz[0]), fabsf(xyz[1]), fabsf(xyz[2])};
    int zero = a[0] == 0.0f && a[1] == 0.0f && a[2] == 0.0f;
    /* |w| in [0.5, 1) carries the seam side (src/core/border.c); anything else packs as 1 */
    float wm = w ? fabsf(t[3]) : 0.0f;
    if (!(wm >= 0.5f && wm < 1.0f))
        wm = 1.0f;

    switch (f) {
    case VB_FORMAT_RGBA8: { /* R8G8B8A8_SNORM: xyz = t, w = +-127 (0 = empty) */
        float c[3] = {0.0f, 0.0f, 0.0f};
        if (!zero)
            ray_search(GRID_SNORM8, a, 127.0f, 1.0f, 0, SNORM8_STEPS, c);
        for (int j = 0; j < 3; ++j)
            out[j] = (uint8_t)(int8_t)(xyz[j] < 0.0f ? -(int)c[j] : (int)c[j]);
        out[3] = (uint8_t)(int8_t)(w * (int)lrintf(127.0f * wm));
        break;
    }
    case VB_FORMAT_RGB10A2: { /* A2B10G10R10_UNORM_PACK32: R bits 0-9, G 10-19, B 20-29, A 30-31 */
        uint32_t code[3];
        if (zero) {
            /* Empty: UNORM 0 decodes to -1, and (-1,-1,-1) would pull every trilinear
             * blend next to the surface off direction.  512 decodes to +1/1023, the
             * code nearest to 0 (1023 is odd: 0 itself is not representable), so an
             * empty neighbour weighs (almost) nothing; A = 0 still marks it empty. */
            code[0] = code[1] = code[2] = 512u;
        } else {
            float k[3];
            ray_search(GRID_UNORM10, a, 1023.0f, 2.0f, 1, UNORM10_STEPS, k);
            for (int j = 0; j < 3; ++j) { /* k = 2c - 1023 (odd), sign restored */
                int kj = xyz[j] < 0.0f ? -(int)k[j] : (int)k[j];
                code[j] = (uint32_t)((kj + 1023) / 2);
            }
        }
        uint32_t alpha = w == 0 ? 0u : (w < 0 ? 1u : 2u); /* SPEC §5: 0 empty, 1 = -1, 2 = +1 */
        put32(out, code[0] | code[1] << 10 | code[2] << 20 | alpha << 30);
        break;
    }
    case VB_FORMAT_RGBA16F: {
        float c[3] = {0.0f, 0.0f, 0.0f};
        if (!zero) /* the search uses ratios only: |t| does not matter */
            ray_search(GRID_HALF, a, 1.0f, 0x1p-11f, 1, HALF_STEPS, c);
        for (int j = 0; j < 3; ++j) /* c is a half value already: the conversion is exact */
            put16(out + 2 * j, (uint16_t)(vb_half_from_float(c[j]) | (xyz[j] < 0.0f ? 0x8000u : 0u)));
        put16(out + 6, w == 0 ? 0 : (uint16_t)(vb_half_from_float(wm) | (w < 0 ? 0x8000u : 0u)));
        break;
    }
    case VB_FORMAT_RGBA8U: { /* R8G8B8A8_UNORM: xyz = t*0.5+0.5, A = w*0.5+0.5 */
        /* Empty: 128 (decodes to +1/255, the code nearest 0) in all four bytes, as
         * rgb10a2 does for xyz (SPEC §5): a trilinear blend with an empty neighbour
         * gains (almost) nothing in xyz, and in A it stays between the +1 (255) and
         * -1 (0) codes, so it never flips the blended sign; a shader reads
         * w = A*2-1 as empty when |w| < 0.5. */
        int code[3] = {128, 128, 128};
        if (!zero) {
            float k[3];
            ray_search(GRID_UNORM10, a, 255.0f, 2.0f, 0, RGBA8U_STEPS, k);
            for (int j = 0; j < 3; ++j) /* k = 2c - 255 (odd), sign restored */
                code[j] = ((xyz[j] < 0.0f ? -(int)k[j] : (int)k[j]) + 255) / 2;
        }
        for (int j = 0; j < 3; ++j)
            out[j] = (uint8_t)code[j];
        out[3] = (uint8_t)(w == 0 ? 128 : (w < 0 ? 0 : 255));
        break;
    }
    case VB_FORMAT_RGBA32F: /* exact; w normalized to its sign */
        for (int j = 0; j < 3; ++j)
            put32(out + 4 * j, f2u(xyz[j] == 0.0f ? 0.0f : xyz[j]));
        put32(out + 12, f2u((float)w * wm));
        break;
    default: break;
    }
}

static void pack_texel_base(vb_format f, const float t[4], uint8_t* out) { pack_texel(f, t, out); }

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define VB_PACK_X86 1
/* issue 13: the rgba8 search's 24 candidates (a division each) in 3 vectors, not 6 */
__attribute__((target("avx2"))) static void pack_texel_avx2(vb_format f, const float t[4], uint8_t* out)
{
    pack_texel(f, t, out);
}
/* and in 2 of 16 lanes (24 = 16 + 8) */
__attribute__((target("avx512f,avx512vl,avx512bw,avx512dq"))) static void
pack_texel_avx512(vb_format f, const float t[4], uint8_t* out)
{
    pack_texel(f, t, out);
}
#else
#define VB_PACK_X86 0
#endif

/* the variant of an ISA (vb__pack_texel_isa's numbering), NULL where not built in or not
 * on this CPU */
static vb__pack_fn pack_variant(int isa)
{
    switch (isa) {
    case 0: return pack_texel_base;
#if VB_PACK_X86
    case 1: return __builtin_cpu_supports("avx2") ? pack_texel_avx2 : NULL;
    case 2:
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                       __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq")
                   ? pack_texel_avx512
                   : NULL;
#endif
    default: return NULL;
    }
}

int vb__pack_texel_isa(vb_format f, const float t[4], uint8_t* out, int isa)
{
    vb__pack_fn fn = pack_variant(isa);
    if (!fn)
        return 0;
    fn(f, t, out);
    return 1;
}

vb__pack_fn vb__pack_texel_best(void)
{
    for (int isa = 2; isa > 0; --isa)
        if (pack_variant(isa))
            return pack_variant(isa);
    return pack_texel_base;
}

void vb_pack_texel(vb_format f, const float t[4], uint8_t* out) { vb__pack_texel_best()(f, t, out); }

void vb_unpack_texel(vb_format f, const uint8_t* in, float t[4])
{
    switch (f) {
    case VB_FORMAT_RGBA8: /* SNORM: max(c / 127, -1) (Vulkan §"Conversion from Normalized Fixed-Point") */
        for (int j = 0; j < 4; ++j) {
            float v = (float)(int8_t)in[j] / 127.0f;
            t[j] = v < -1.0f ? -1.0f : v;
        }
        break;
    case VB_FORMAT_RGB10A2: {
        uint32_t p = get32(in);
        for (int j = 0; j < 3; ++j) /* UNORM c / 1023, then the *2-1 a shader applies */
            t[j] = (float)((p >> (10 * j)) & 0x3ffu) / 1023.0f * 2.0f - 1.0f;
        /* A: a GPU returns a/3; a shader maps it back with a > 0.5 ? +1 : -1 (and 0 =
         * empty), so 3, never written, reads as +1 like 2 */
        uint32_t a = p >> 30;
        t[3] = a == 0 ? 0.0f : (a == 1 ? -1.0f : 1.0f);
        break;
    }
    case VB_FORMAT_RGBA16F:
        for (int j = 0; j < 4; ++j)
            t[j] = vb_half_to_float(get16(in + 2 * j));
        break;
    case VB_FORMAT_RGBA32F:
        for (int j = 0; j < 4; ++j)
            t[j] = u2f(get32(in + 4 * j));
        break;
    case VB_FORMAT_RGBA8U: { /* UNORM c / 255, then the *2-1 a shader applies */
        for (int j = 0; j < 3; ++j)
            t[j] = (float)in[j] / 255.0f * 2.0f - 1.0f;
        /* A: |A*2-1| < 0.5 is empty (128 is written), else its sign, as a shader reads it */
        t[3] = in[3] < 64 ? -1.0f : (in[3] > 191 ? 1.0f : 0.0f);
        break;
    }
    default: t[0] = t[1] = t[2] = t[3] = 0.0f; break;
    }
}
