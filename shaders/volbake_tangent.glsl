// volbake: the seam-aware ("coherent") fetch of a baked 3D tangent texture (GLSL 3.30+ /
// GLSL ES 3.00).  This file is part of volbake; see src/vb.h for version/license details.
//
// `volbake eval` measures exactly this fetch (its "coherent" rows, src/pipeline/eval.c:
// coherent_fetch).  The plain fetch is one trilinear texture() call; within about a texel
// of a chart border it blends tangents of unrelated charts (and across a mirror cut, of
// both handednesses).  This one reads the same 8 texels with texelFetch and keeps the
// group of the fragment's own chart:
//   - each corner's tangent is projected onto the plane of the shading normal n;
//   - corner k's group: the non-empty corners with the same sign of w whose projected
//     tangent is within 30 degrees of k's;
//   - each corner carries in |w| (0.5 .. 1) its seam side s, 0 .. 2 texels: how far its
//     surface point lies inside its own chart, across the chart border (volbake bake,
//     src/core/border.c); a group's score is sum(weight * s) over its corners minus the
//     same over the other non-empty corners: the trilinear blend of the signed distance
//     to the border, exact where the border is straight and the surface flat;
//   - the group with the largest score wins (the first corner on a tie); its weighted
//     mean, weights renormalized, is the tangent.
// In a chart's interior every corner is in every group and the result is the plain
// trilinear fetch.  A texture whose w is exactly +-1 (rgb10a2, older bakes, the seed's
// options) has s = 2 everywhere: the group with the largest trilinear weight wins.
// Cost: 8 texelFetch and 64 dot products a fragment.
//
// uTangents: the texture (any filtering; texelFetch ignores it); uWorldToTexture: the
// KTX2 key volbake.worldToTexture (column-major) or the .raw JSON's world_to_texture.
// Define VOLBAKE_RGB10A2 for the rgb10a2 packing (xyz = t * 0.5 + 0.5, A = 1/3 or 2/3,
// 0 empty), VOLBAKE_RGBA8U for rgba8u (xyz = t * 0.5 + 0.5, A = w * 0.5 + 0.5, 0.5
// empty); the other packings decode to t and w (sign = handedness, |w| = 0.5 + s / 4,
// 0 = empty) as they are.

const float VOLBAKE_COHERENT_COS = 0.8660254; // cos(30 degrees)
const float VOLBAKE_SIDE_MAX = 2.0;           // texels: |w| = 0.5 + 0.5 * s / VOLBAKE_SIDE_MAX

float volbake_side(float w)
{
    return (clamp(abs(w), 0.5, 1.0) - 0.5) * 2.0 * VOLBAKE_SIDE_MAX;
}

vec4 volbake_decode(vec4 s)
{
#ifdef VOLBAKE_RGB10A2
    if (s.w < 0.1666667)
        return vec4(0.0);
    return vec4(s.xyz * 2.0 - 1.0, s.w > 0.5 ? 1.0 : -1.0);
#elif defined(VOLBAKE_RGBA8U)
    float w = s.w * 2.0 - 1.0; // A = w * 0.5 + 0.5; the empty texel's 0.5 is neither sign
    if (abs(w) < 0.5)
        return vec4(0.0);
    return vec4(s.xyz * 2.0 - 1.0, w > 0.0 ? 1.0 : -1.0);
#else
    return s;
#endif
}

// Returns (t, w): t unit and orthogonal to n; w = 0 when no corner has a tangent.
vec4 volbake_tangent(sampler3D tangents, mat4 worldToTexture, vec3 worldPos, vec3 n)
{
    ivec3 dims = textureSize(tangents, 0);
    vec3 x = (worldToTexture * vec4(worldPos, 1.0)).xyz * vec3(dims) - 0.5; // texel centres
    vec3 fl = floor(x);
    vec3 f = x - fl;
    ivec3 i0 = ivec3(fl);
    vec4 c[8];
    vec3 p[8];
    float wt[8];
    float sd[8];
    bool ok[8];
    for (int k = 0; k < 8; ++k) {
        ivec3 o = ivec3(k & 1, (k >> 1) & 1, k >> 2);
        ivec3 q = clamp(i0 + o, ivec3(0), dims - 1); // clamp to edge
        c[k] = volbake_decode(texelFetch(tangents, q, 0));
        vec3 w3 = mix(1.0 - f, f, vec3(o));
        wt[k] = w3.x * w3.y * w3.z;
        vec3 t = c[k].xyz - n * dot(n, c[k].xyz);
        float len = length(t);
        ok[k] = c[k].w != 0.0 && len > 1e-6 * length(c[k].xyz);
        p[k] = ok[k] ? t / len : vec3(0.0);
        sd[k] = volbake_side(c[k].w);
    }
    int best = -1;
    float bestW = -1e30;
    for (int k = 0; k < 8; ++k) {
        if (!ok[k])
            continue;
        float s = 0.0;
        for (int j = 0; j < 8; ++j) {
            if (!ok[j])
                continue;
            bool same = (c[j].w < 0.0) == (c[k].w < 0.0) && dot(p[j], p[k]) >= VOLBAKE_COHERENT_COS;
            s += same ? wt[j] * sd[j] : -wt[j] * sd[j];
        }
        if (s > bestW) {
            bestW = s;
            best = k;
        }
    }
    if (best < 0)
        return vec4(0.0);
    vec4 acc = vec4(0.0);
    float wsum = 0.0;
    for (int j = 0; j < 8; ++j)
        if (ok[j] && (c[j].w < 0.0) == (c[best].w < 0.0) && dot(p[j], p[best]) >= VOLBAKE_COHERENT_COS) {
            acc += wt[j] * c[j];
            wsum += wt[j];
        }
    acc = wsum > 0.0 ? acc / wsum : c[best];
    vec3 t = acc.xyz - n * dot(n, acc.xyz);
    return vec4(normalize(t), acc.w < 0.0 ? -1.0 : 1.0);
}

// Use:
//   vec3 n = normalize(vNormal);
//   vec4 tw = volbake_tangent(uTangents, uWorldToTexture, vWorldPos, n);
//   vec3 b = cross(n, tw.xyz) * tw.w;
//   vec3 N = normalize(mat3(tw.xyz, b, n) * (texture(uNormalMap, vUV).xyz * 2.0 - 1.0));
