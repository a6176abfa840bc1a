// volbake: the seam-aware ("coherent") fetch of a baked 3D tangent texture, in HLSL
// (Unity, Unreal's Custom node, D3D11+/shader model 4.0+).  This file is part of volbake;
// see src/vb.h for version/license details.
//
// The same fetch as shaders/volbake_tangent.glsl (read its header for the method:
// 8 texels with Load, groups of corners that belong together, the group with the
// largest seam-side score (sum of weight * s over its corners minus the same over the
// other corners, s = the seam side in |w|; the first corner on a tie), its weighted
// mean, renormalized orthogonal to the shading normal); `volbake eval` measures
// exactly this.  Keep the files in step.
//
// tangents: the baked texture as a Texture3D (KTX2 or .raw through your importer, or
// the flipbook); Load ignores its filtering.  worldToTexture: the KTX2 key
// volbake.worldToTexture or the .raw JSON's world_to_texture, 16 numbers column-major:
// fill the matrix column by column (Unity: Matrix4x4 m; m[i] = v[i] for i in 0..15,
// its indexer is column-major; then material.SetMatrix) so that mul(worldToTexture, p)
// is M p.  The texture must be linear (sRGB off) with no mipmaps.
// Define VOLBAKE_RGB10A2 for rgb10a2 (xyz = t * 0.5 + 0.5, A = 1/3 or 2/3, 0 empty) and
// VOLBAKE_RGBA8U for rgba8u (xyz = t * 0.5 + 0.5, A = w * 0.5 + 0.5, 0.5 empty); those
// two carry no seam side: they decode to w = +-1, s = 2 everywhere, and the group with
// the largest trilinear weight wins.  The other packings decode to t and w (sign =
// handedness, 0 = empty) as they are: rgba8 |w| = 0.5 + s / 4; define VOLBAKE_HEIGHTS for
// rgba16f and rgba32f, whose |w| also carries each texel's height over its own plane
// (the plane test of volbake_tangent.glsl).  volbake_tangent takes the geometric normal
// and the curvature kappa from ddx/ddy of the world position and of n (pixel shaders;
// volbake_curvature); volbake_tangent_ngk takes both from its caller; volbake_tangent_ng
// takes ng and assumes kappa = 1/4 (kappa unknown).
//
// Unity: #include "volbake_tangent.hlsl" in the shader's HLSLPROGRAM, then
//   float3 n = normalize(i.worldNormal);
//   float4 tw = volbake_tangent(_Tangents, _WorldToTexture, i.worldPos, n);
//   float3 b = cross(n, tw.xyz) * tw.w;
//   float3 N = normalize(mul(volbake_tbn(tw, n), UnpackNormal(tex2D(_NormalMap, i.uv))));
// Unreal (Custom node, Output Type CMOT Float 4): add a copy of this file under the
// node's Include File Paths (a virtual shader path such as /Project/volbake_tangent.ush);
// inputs Tex (a Texture Object of the volume texture), M0..M3 (the matrix's four columns,
// Vector Parameters), WorldPos (Absolute World Position), N (VertexNormalWS); Code:
//   return volbake_tangent(Tex, transpose(float4x4(M0, M1, M2, M3)), WorldPos, normalize(N));
// (float4x4(a, b, c, d) takes rows, hence the transpose.)  The result's xyz and w feed
// the tangent frame as in Unity (volbake_tbn below).
// (Unreal's own inputs are in its centimetres with Z up: bake the texture in that space
// or convert WorldPos first.)

static const float VOLBAKE_COHERENT_COS = 0.8660254; // cos(30 degrees)
static const float VOLBAKE_SIDE_MAX = 2.0;           // texels: |w| = 0.5 + 0.5 * s / VOLBAKE_SIDE_MAX

static const float VOLBAKE_HEIGHT_MAX = 2.0;                        // texels: h in [-2, 2]
static const float VOLBAKE_HEIGHT_STEP = 2.0 * VOLBAKE_HEIGHT_MAX / 31.0; // 5 bits
static const float VOLBAKE_SHEET_TOL = 0.5 * VOLBAKE_HEIGHT_STEP + 0.01;  // texels
static const float VOLBAKE_SHEET_CURV_UNKNOWN = 0.25; // kappa without derivatives: 1 / (2 R), R = 2 texels
static const float VOLBAKE_NO_HEIGHT = 1e30;
static const float VOLBAKE_TILT_TOL = 0.01; // |t.n| / |t| a corner of the fragment's surface may have, + kappa * rho

// (s, h): the seam side and the height (VOLBAKE_NO_HEIGHT: none) |w| carries
float2 volbake_side(float w)
{
    float m = clamp(abs(w), 0.5, 1.0);
#if defined(VOLBAKE_HEIGHTS)
    if (m < 1.0) {
        float code = floor((m - 0.5) * 2048.0 + 0.5);
        float sc = floor(code / 32.0);
        return float2(sc * VOLBAKE_SIDE_MAX / 31.0, (code - 32.0 * sc) * VOLBAKE_HEIGHT_STEP - VOLBAKE_HEIGHT_MAX);
    }
#endif
    return float2((m - 0.5) * 2.0 * VOLBAKE_SIDE_MAX, VOLBAKE_NO_HEIGHT);
}

float4 volbake_decode(float4 s)
{
#if defined(VOLBAKE_RGB10A2)
    if (s.w < 0.1666667)
        return float4(0.0, 0.0, 0.0, 0.0);
    return float4(s.xyz * 2.0 - 1.0, s.w > 0.5 ? 1.0 : -1.0);
#elif defined(VOLBAKE_RGBA8U)
    float w = s.w * 2.0 - 1.0; // A = w * 0.5 + 0.5; the empty texel's 0.5 is neither sign
    if (abs(w) < 0.5)
        return float4(0.0, 0.0, 0.0, 0.0);
    return float4(s.xyz * 2.0 - 1.0, w > 0.0 ? 1.0 : -1.0);
#else
    return s;
#endif
}

// kappa: the Frobenius norm of the unit normal's derivative along the surface, radians a
// texel (volbake_tangent.glsl: volbake_curvature), from two directions dpx, dpy (world
// units) and n's change along them, not capped (a strip narrower than a texel keeps
// the faces it joins), VOLBAKE_SHEET_CURV_UNKNOWN when undefined.
float volbake_curvature(float4x4 worldToTexture, int3 dims, float3 n, float3 dpx, float3 dpy, float3 dnx, float3 dny)
{
    float3 a0 = float3(worldToTexture[0][0], worldToTexture[1][0], worldToTexture[2][0]) * float3(dims);
    float3 a1 = float3(worldToTexture[0][1], worldToTexture[1][1], worldToTexture[2][1]) * float3(dims);
    float3 a2 = float3(worldToTexture[0][2], worldToTexture[1][2], worldToTexture[2][2]) * float3(dims);
    float3 px = a0 * dpx.x + a1 * dpx.y + a2 * dpx.z, py = a0 * dpy.x + a1 * dpy.y + a2 * dpy.z;
    float3 gx = dnx - n * dot(n, dnx), gy = dny - n * dot(n, dny);
    float g11 = dot(px, px), g12 = dot(px, py), g22 = dot(py, py), det = g11 * g22 - g12 * g12;
    float k2 = (g22 * dot(gx, gx) - 2.0 * g12 * dot(gx, gy) + g11 * dot(gy, gy)) / det;
    return det > 0.0 && k2 >= 0.0 ? sqrt(k2) : VOLBAKE_SHEET_CURV_UNKNOWN;
}

// Returns (t, w): t unit and orthogonal to n; w = 0 when no corner has a tangent.
// ng: the geometric normal (any length and sign; 0 = no plane test); kappa: the plane
// test's curvature allowance (volbake_curvature).
float4 volbake_tangent_ngk(Texture3D<float4> tangents, float4x4 worldToTexture, float3 worldPos, float3 n, float3 ng,
                           float kappa)
{
    uint dw, dh, dd;
    tangents.GetDimensions(dw, dh, dd);
    int3 dims = int3(dw, dh, dd);
    float3 x = mul(worldToTexture, float4(worldPos, 1.0)).xyz * float3(dims) - 0.5; // texel centres
    // ng in texel units: A^-T ng, A = the texel map's linear part (its columns a0..a2), by
    // cofactors (det's sign kept)
    float3 a0 = float3(worldToTexture[0][0], worldToTexture[1][0], worldToTexture[2][0]) * float3(dims);
    float3 a1 = float3(worldToTexture[0][1], worldToTexture[1][1], worldToTexture[2][1]) * float3(dims);
    float3 a2 = float3(worldToTexture[0][2], worldToTexture[1][2], worldToTexture[2][2]) * float3(dims);
    float3 c0 = cross(a1, a2);
    ng = dot(ng, n) < 0.0 ? -ng : ng;
    float3 nu = (ng.x * c0 + ng.y * cross(a2, a0) + ng.z * cross(a0, a1)) * (dot(a0, c0) < 0.0 ? -1.0 : 1.0);
    float nl = length(nu);
    bool plane = nl > 0.0;
    nu = plane ? nu / nl : float3(0.0, 0.0, 0.0);
    float3 fl = floor(x);
    float3 f = x - fl;
    int3 i0 = int3(fl);
    float4 c[8];
    float3 p[8];
    float wt[8];
    float sd[8];
    bool ok[8];
    bool off[8];
    bool onPlane = false;
    [unroll] for (int k = 0; k < 8; ++k) {
        int3 o = int3(k & 1, (k >> 1) & 1, k >> 2);
        int3 q = clamp(i0 + o, int3(0, 0, 0), dims - 1); // clamp to edge
        c[k] = volbake_decode(tangents.Load(int4(q, 0)));
        float3 w3 = lerp(1.0 - f, f, float3(o));
        wt[k] = w3.x * w3.y * w3.z;
        float3 t = c[k].xyz - n * dot(n, c[k].xyz);
        float len = length(t);
        ok[k] = c[k].w != 0.0 && len > 1e-6 * length(c[k].xyz);
        p[k] = ok[k] ? t / len : float3(0.0, 0.0, 0.0);
        float2 sh = volbake_side(c[k].w);
        sd[k] = sh.x;
        float3 d = float3(q) - x;
        float dn = dot(d, nu);
        float rho2 = max(dot(d, d) - dn * dn, 0.0);
        off[k] = plane && sh.y != VOLBAKE_NO_HEIGHT && abs(dn - sh.y) > VOLBAKE_SHEET_TOL + kappa * rho2;
        // another surface: the corner's tangent leaves the fragment's plane
        off[k] = off[k] || abs(dot(c[k].xyz, n)) > (VOLBAKE_TILT_TOL + kappa * sqrt(rho2)) * length(c[k].xyz);
        onPlane = onPlane || (ok[k] && !off[k]);
    }
    [unroll] for (int k3 = 0; k3 < 8; ++k3) // every corner on another plane: the test says nothing
        ok[k3] = ok[k3] && (!off[k3] || !onPlane);
    int best = -1;
    float bestW = -1e30;
    [unroll] for (int k2 = 0; k2 < 8; ++k2) {
        if (!ok[k2])
            continue;
        float s = 0.0;
        for (int j = 0; j < 8; ++j) {
            if (!ok[j])
                continue;
            bool same = (c[j].w < 0.0) == (c[k2].w < 0.0) && dot(p[j], p[k2]) >= VOLBAKE_COHERENT_COS;
            s += same ? wt[j] * sd[j] : -wt[j] * sd[j];
        }
        if (s > bestW) {
            bestW = s;
            best = k2;
        }
    }
    if (best < 0)
        return float4(0.0, 0.0, 0.0, 0.0);
    float4 acc = float4(0.0, 0.0, 0.0, 0.0);
    float wsum = 0.0;
    for (int j2 = 0; j2 < 8; ++j2)
        if (ok[j2] && (c[j2].w < 0.0) == (c[best].w < 0.0) && dot(p[j2], p[best]) >= VOLBAKE_COHERENT_COS) {
            acc += wt[j2] * c[j2];
            wsum += wt[j2];
        }
    acc = wsum > 0.0 ? acc / wsum : c[best];
    float3 tt = acc.xyz - n * dot(n, acc.xyz);
    return float4(normalize(tt), acc.w < 0.0 ? -1.0 : 1.0);
}

// ng from the caller, kappa unknown: 1/4.
float4 volbake_tangent_ng(Texture3D<float4> tangents, float4x4 worldToTexture, float3 worldPos, float3 n, float3 ng)
{
    return volbake_tangent_ngk(tangents, worldToTexture, worldPos, n, ng, VOLBAKE_SHEET_CURV_UNKNOWN);
}

// The geometric normal and kappa from the screen-space derivatives of the world position
// and of n (pixel shaders only).
float4 volbake_tangent(Texture3D<float4> tangents, float4x4 worldToTexture, float3 worldPos, float3 n)
{
    uint dw, dh, dd;
    tangents.GetDimensions(dw, dh, dd);
    float3 dpx = ddx(worldPos), dpy = ddy(worldPos);
    float kappa = volbake_curvature(worldToTexture, int3(dw, dh, dd), n, dpx, dpy, ddx(n), ddy(n));
    return volbake_tangent_ngk(tangents, worldToTexture, worldPos, n, cross(dpx, dpy), kappa);
}

// The tangent frame: bitangent = cross(n, t) * w; mul(volbake_tbn(tw, n), tangentSpaceNormal)
// is the world normal (the rows are t, b, n, so mul(v, ...) would be the inverse).
float3x3 volbake_tbn(float4 tw, float3 n)
{
    float3 b = cross(n, tw.xyz) * tw.w;
    return transpose(float3x3(tw.xyz, b, n));
}
