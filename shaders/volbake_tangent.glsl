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
//   - with VOLBAKE_HEIGHTS (rgba16f, rgba32f), |w| also carries each corner's height h
//     over the plane of its own surface (src/core/border.h); a corner whose plane misses
//     the fragment, |dot(d, nu) - h| > half a height step + 0.01 + kappa * rho^2 texels
//     (d = corner - fragment, nu: the fragment's geometric normal, in texel units; rho:
//     d's part along the fragment's plane; kappa: how fast the shading normal turns, in
//     radians a texel, not capped (1/4, a sphere of radius 2 texels, when unknown): a surface falls about
//     kappa * rho^2 / 2 below its tangent plane), lies on another plane (another sheet,
//     or across a crease) and is left out, unless every corner is: exact where the
//     surfaces are flat, whatever the borders;
//   - with any packing, a corner whose tangent leaves the fragment's plane,
//     |dot(t, n)| > (0.01 + kappa * rho) |t| (a tangent lies in its own surface's plane;
//     the normal turns by about kappa * rho to a corner of the fragment's surface), is of
//     another surface (across a crease, a bevel) and is left out likewise (this needs the
//     bake's default, tangents orthogonal to the shading normal: not --no-orthogonalize;
//     the seam fit's texels near chart borders may leave that plane on purpose, fitted
//     through this test: one value projected onto each fragment's plane can serve both
//     faces of a bevel narrower than a texel, so always project and renormalize);
//   - the group with the largest score wins (the first corner on a tie); its weighted
//     mean, weights renormalized, is the tangent.
// In a chart's interior every corner is in every group and the result is the plain
// trilinear fetch.  A texture whose w is exactly +-1 (rgb10a2, older bakes, the seed's
// options) has s = 2 everywhere: the group with the largest trilinear weight wins.
// Cost: 8 texelFetch and 64 dot products a fragment.  volbake_tangent takes the geometric
// normal and kappa from dFdx/dFdy of the world position and of n (fragment shaders only;
// volbake_curvature); volbake_tangent_ngk takes both from the caller (any stage, ng of
// any sign); volbake_tangent_ng takes ng and assumes kappa = 1/4 (as this fetch did
// before kappa: looser on flat surfaces, tighter on a bevel narrower than a texel).
//
// uTangents: the texture (any filtering; texelFetch ignores it); uWorldToTexture: the
// KTX2 key volbake.worldToTexture (column-major) or the .raw JSON's world_to_texture.
// Define VOLBAKE_RGB10A2 for the rgb10a2 packing (xyz = t * 0.5 + 0.5, A = 1/3 or 2/3,
// 0 empty), VOLBAKE_RGBA8U for rgba8u (xyz = t * 0.5 + 0.5, A = w * 0.5 + 0.5, 0.5
// empty); the other packings decode to t and w (sign = handedness, 0 = empty) as they
// are: rgba8 |w| = 0.5 + s / 4; with VOLBAKE_HEIGHTS (define it for rgba16f and rgba32f)
// |w| = 0.5 + (32 sc + hc) / 2048, s = sc * 2 / 31, h = hc * 4 / 31 - 2 texels.  Without
// the define an rgba16f/rgba32f texture reads as s = sc / 16 + hc / 512 (about the side
// alone, no plane test).

const float VOLBAKE_COHERENT_COS = 0.8660254; // cos(30 degrees)
const float VOLBAKE_SIDE_MAX = 2.0;           // texels: |w| = 0.5 + 0.5 * s / VOLBAKE_SIDE_MAX

const float VOLBAKE_HEIGHT_MAX = 2.0;                        // texels: h in [-2, 2]
const float VOLBAKE_HEIGHT_STEP = 2.0 * VOLBAKE_HEIGHT_MAX / 31.0; // 5 bits
const float VOLBAKE_SHEET_TOL = 0.5 * VOLBAKE_HEIGHT_STEP + 0.01;  // texels
const float VOLBAKE_SHEET_CURV_UNKNOWN = 0.25; // kappa without derivatives: 1 / (2 R), R = 2 texels
const float VOLBAKE_NO_HEIGHT = 1e30;
const float VOLBAKE_TILT_TOL = 0.01; // |t.n| / |t| a corner of the fragment's surface may have, + kappa * rho

// (s, h): the seam side and the height (VOLBAKE_NO_HEIGHT: none) |w| carries
vec2 volbake_side(float w)
{
    float m = clamp(abs(w), 0.5, 1.0);
#ifdef VOLBAKE_HEIGHTS
    if (m < 1.0) {
        float code = floor((m - 0.5) * 2048.0 + 0.5);
        float sc = floor(code / 32.0);
        return vec2(sc * VOLBAKE_SIDE_MAX / 31.0, (code - 32.0 * sc) * VOLBAKE_HEIGHT_STEP - VOLBAKE_HEIGHT_MAX);
    }
#endif
    return vec2((m - 0.5) * 2.0 * VOLBAKE_SIDE_MAX, VOLBAKE_NO_HEIGHT);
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

// kappa: the Frobenius norm of the unit normal's derivative along the surface, radians a
// texel, from two independent directions dpx, dpy (world units) and n's change along them
// (dnx, dny: dFdx(n), dFdy(n)), not capped (a strip narrower than a texel keeps
// the faces it joins), VOLBAKE_SHEET_CURV_UNKNOWN when undefined:
// kappa^2 = tr(Jn G^-1 Jn^T), Jn = the changes made orthogonal to n, G the Gram matrix of
// the directions in texel units (src/pipeline/eval_fetch.c: coherent_curvature).
float volbake_curvature(mat4 worldToTexture, ivec3 dims, vec3 n, vec3 dpx, vec3 dpy, vec3 dnx, vec3 dny)
{
    mat3 a = mat3(worldToTexture[0].xyz * vec3(dims), worldToTexture[1].xyz * vec3(dims),
                  worldToTexture[2].xyz * vec3(dims));
    vec3 px = a * dpx, py = a * dpy;
    vec3 gx = dnx - n * dot(n, dnx), gy = dny - n * dot(n, dny);
    float g11 = dot(px, px), g12 = dot(px, py), g22 = dot(py, py), det = g11 * g22 - g12 * g12;
    float k2 = (g22 * dot(gx, gx) - 2.0 * g12 * dot(gx, gy) + g11 * dot(gy, gy)) / det;
    return det > 0.0 && k2 >= 0.0 ? sqrt(k2) : VOLBAKE_SHEET_CURV_UNKNOWN;
}

// Returns (t, w): t unit and orthogonal to n; w = 0 when no corner has a tangent.
// ng: the geometric normal (any length and sign; 0 = no plane test); kappa: the plane
// test's curvature allowance (volbake_curvature).
vec4 volbake_tangent_ngk(sampler3D tangents, mat4 worldToTexture, vec3 worldPos, vec3 n, vec3 ng, float kappa)
{
    ivec3 dims = textureSize(tangents, 0);
    vec3 x = (worldToTexture * vec4(worldPos, 1.0)).xyz * vec3(dims) - 0.5; // texel centres
    // ng in texel units: A^-T ng, A = the texel map's linear part, by cofactors (det's sign kept)
    vec3 a0 = worldToTexture[0].xyz * vec3(dims), a1 = worldToTexture[1].xyz * vec3(dims);
    vec3 a2 = worldToTexture[2].xyz * vec3(dims);
    vec3 c0 = cross(a1, a2);
    ng = dot(ng, n) < 0.0 ? -ng : ng;
    vec3 nu = (ng.x * c0 + ng.y * cross(a2, a0) + ng.z * cross(a0, a1)) * (dot(a0, c0) < 0.0 ? -1.0 : 1.0);
    float nl = length(nu);
    bool plane = nl > 0.0;
    nu = plane ? nu / nl : vec3(0.0);
    vec3 fl = floor(x);
    vec3 f = x - fl;
    ivec3 i0 = ivec3(fl);
    vec4 c[8];
    vec3 p[8];
    float wt[8];
    float sd[8];
    bool ok[8];
    bool off[8];
    bool onPlane = false;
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
        vec2 sh = volbake_side(c[k].w);
        sd[k] = sh.x;
        vec3 d = vec3(q) - x;
        float dn = dot(d, nu);
        float rho2 = max(dot(d, d) - dn * dn, 0.0);
        off[k] = plane && sh.y != VOLBAKE_NO_HEIGHT && abs(dn - sh.y) > VOLBAKE_SHEET_TOL + kappa * rho2;
        // another surface: the corner's tangent leaves the fragment's plane
        off[k] = off[k] || abs(dot(c[k].xyz, n)) > (VOLBAKE_TILT_TOL + kappa * sqrt(rho2)) * length(c[k].xyz);
        onPlane = onPlane || (ok[k] && !off[k]);
    }
    for (int k = 0; k < 8; ++k) // every corner on another plane: the test says nothing
        ok[k] = ok[k] && (!off[k] || !onPlane);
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

// ng from the caller, kappa unknown: 1/4.
vec4 volbake_tangent_ng(sampler3D tangents, mat4 worldToTexture, vec3 worldPos, vec3 n, vec3 ng)
{
    return volbake_tangent_ngk(tangents, worldToTexture, worldPos, n, ng, VOLBAKE_SHEET_CURV_UNKNOWN);
}

// The geometric normal and kappa from the screen-space derivatives of the world position
// and of n.
vec4 volbake_tangent(sampler3D tangents, mat4 worldToTexture, vec3 worldPos, vec3 n)
{
    vec3 dpx = dFdx(worldPos), dpy = dFdy(worldPos);
    float kappa = volbake_curvature(worldToTexture, textureSize(tangents, 0), n, dpx, dpy, dFdx(n), dFdy(n));
    return volbake_tangent_ngk(tangents, worldToTexture, worldPos, n, cross(dpx, dpy), kappa);
}

// Use (#define VOLBAKE_HEIGHTS first for rgba16f / rgba32f):
//   vec3 n = normalize(vNormal);
//   vec4 tw = volbake_tangent(uTangents, uWorldToTexture, vWorldPos, n);
//   vec3 b = cross(n, tw.xyz) * tw.w;
//   vec3 N = normalize(mat3(tw.xyz, b, n) * (texture(uNormalMap, vUV).xyz * 2.0 - 1.0));
