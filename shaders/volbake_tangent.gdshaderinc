// volbake: the seam-aware ("coherent") fetch of a baked 3D tangent texture, in Godot 4's
// shading language (a shader include).  This file is part of volbake; see src/vb.h for
// version/license details.
//
// The same fetch as shaders/volbake_tangent.glsl (read its header for the method: 8
// texels with texelFetch, groups of corners that belong together, the group with the
// largest seam-side score (sum of weight * s over its corners minus the same over the
// other corners, s = the seam side in |w|; the first corner on a tie), its weighted
// mean, renormalized orthogonal to the shading normal); keep the files in step.  The
// texture and matrix are uniforms of the including shader, named here (Godot functions
// take no sampler arguments portably):
//   volbake_tangents: the Texture3D (ImageTexture3D from the flipbook, or built from the
//     .raw); linear: no source_color hint; texelFetch ignores its filter; no mipmaps.
//   volbake_world_to_texture: volbake.worldToTexture / world_to_texture, 16 numbers
//     column-major, which is how Godot's mat4 (and Projection) hold them.
// #define VOLBAKE_RGB10A2 or VOLBAKE_RGBA8U before the include for those packings
// (rgb10a2: xyz = t * 0.5 + 0.5, A = 1/3 or 2/3, 0 empty; rgba8u: xyz = t * 0.5 + 0.5,
// A = w * 0.5 + 0.5, 0.5 empty); those two carry no seam side: they decode to w = +-1,
// s = 2 everywhere, and the group with the largest trilinear weight wins.  The other
// packings decode to t and w (sign = handedness, 0 = empty) as they are: rgba8 |w| =
// 0.5 + s / 4; #define VOLBAKE_HEIGHTS for rgba16f and rgba32f, whose |w| also carries
// each texel's height over its own plane (the plane test of shaders/volbake_tangent.glsl).
// volbake_tangent takes the geometric normal and the curvature kappa from dFdx/dFdy of
// the world position and of n (fragment()); volbake_tangent_ngk takes both from its
// caller; volbake_tangent_ng takes ng and assumes kappa = 1/4 (kappa unknown).
//
// Use (spatial shader; Godot's NORMAL/TANGENT/BINORMAL in fragment() are view space):
//   shader_type spatial;
//   #define VOLBAKE_RGBA8U
//   #include "res://volbake_tangent.gdshaderinc"
//   uniform sampler2D normal_map : hint_normal;
//   varying vec3 world_pos;
//   varying vec3 world_normal;
//   void vertex() {
//       world_pos = (MODEL_MATRIX * vec4(VERTEX, 1.0)).xyz;
//       world_normal = normalize((MODEL_MATRIX * vec4(NORMAL, 0.0)).xyz);
//   }
//   void fragment() {
//       vec3 n = normalize(world_normal);
//       vec4 tw = volbake_tangent(world_pos, n);
//       vec3 b = cross(n, tw.xyz) * tw.w;
//       TANGENT = normalize((VIEW_MATRIX * vec4(tw.xyz, 0.0)).xyz);
//       BINORMAL = normalize((VIEW_MATRIX * vec4(b, 0.0)).xyz);
//       NORMAL_MAP = texture(normal_map, UV).xyz;
//   }

uniform sampler3D volbake_tangents : filter_nearest, repeat_disable;
uniform mat4 volbake_world_to_texture;

const float VOLBAKE_COHERENT_COS = 0.8660254; // cos(30 degrees)
const float VOLBAKE_SIDE_MAX = 2.0;           // texels: |w| = 0.5 + 0.5 * s / VOLBAKE_SIDE_MAX

const float VOLBAKE_HEIGHT_MAX = 2.0;                        // texels: h in [-2, 2]
const float VOLBAKE_HEIGHT_STEP = 2.0 * VOLBAKE_HEIGHT_MAX / 31.0; // 5 bits
const float VOLBAKE_SHEET_TOL = 0.5 * VOLBAKE_HEIGHT_STEP + 0.01;  // texels
const float VOLBAKE_SHEET_CURV_UNKNOWN = 0.25; // kappa without derivatives: 1 / (2 R), R = 2 texels
const float VOLBAKE_NO_HEIGHT = 1e30;
const float VOLBAKE_TILT_TOL = 0.01; // |t.n| / |t| a corner of the fragment's surface may have, + kappa * rho

// (s, h): the seam side and the height (VOLBAKE_NO_HEIGHT: none) |w| carries
vec2 volbake_side(float w) {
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

vec4 volbake_decode(vec4 s) {
#ifdef VOLBAKE_RGB10A2
	if (s.w < 0.1666667) {
		return vec4(0.0);
	}
	return vec4(s.xyz * 2.0 - 1.0, s.w > 0.5 ? 1.0 : -1.0);
#else
#ifdef VOLBAKE_RGBA8U
	float w = s.w * 2.0 - 1.0; // A = w * 0.5 + 0.5; the empty texel's 0.5 is neither sign
	if (abs(w) < 0.5) {
		return vec4(0.0);
	}
	return vec4(s.xyz * 2.0 - 1.0, w > 0.0 ? 1.0 : -1.0);
#else
	return s;
#endif
#endif
}

// kappa: the Frobenius norm of the unit normal's derivative along the surface, radians a
// texel (volbake_tangent.glsl: volbake_curvature), from two directions dpx, dpy (world
// units) and n's change along them, not capped (a strip narrower than a texel keeps
// the faces it joins), VOLBAKE_SHEET_CURV_UNKNOWN when undefined.
float volbake_curvature(vec3 n, vec3 dpx, vec3 dpy, vec3 dnx, vec3 dny) {
	vec3 dims = vec3(textureSize(volbake_tangents, 0));
	mat3 a = mat3(volbake_world_to_texture[0].xyz * dims, volbake_world_to_texture[1].xyz * dims,
			volbake_world_to_texture[2].xyz * dims);
	vec3 px = a * dpx;
	vec3 py = a * dpy;
	vec3 gx = dnx - n * dot(n, dnx);
	vec3 gy = dny - n * dot(n, dny);
	float g11 = dot(px, px);
	float g12 = dot(px, py);
	float g22 = dot(py, py);
	float det = g11 * g22 - g12 * g12;
	float k2 = (g22 * dot(gx, gx) - 2.0 * g12 * dot(gx, gy) + g11 * dot(gy, gy)) / det;
	return det > 0.0 && k2 >= 0.0 ? sqrt(k2) : VOLBAKE_SHEET_CURV_UNKNOWN;
}

// Returns (t, w): t unit and orthogonal to n; w = 0 when no corner has a tangent.
// ng: the geometric normal (any length and sign; 0 = no plane test); kappa: the plane
// test's curvature allowance (volbake_curvature).
vec4 volbake_tangent_ngk(vec3 world_pos, vec3 n, vec3 ng, float kappa) {
	ivec3 dims = textureSize(volbake_tangents, 0);
	vec3 x = (volbake_world_to_texture * vec4(world_pos, 1.0)).xyz * vec3(dims) - 0.5; // texel centres
	// ng in texel units: A^-T ng, A = the texel map's linear part, by cofactors (det's sign kept)
	vec3 a0 = volbake_world_to_texture[0].xyz * vec3(dims);
	vec3 a1 = volbake_world_to_texture[1].xyz * vec3(dims);
	vec3 a2 = volbake_world_to_texture[2].xyz * vec3(dims);
	vec3 c0 = cross(a1, a2);
	vec3 g = dot(ng, n) < 0.0 ? -ng : ng;
	vec3 nu = (g.x * c0 + g.y * cross(a2, a0) + g.z * cross(a0, a1)) * (dot(a0, c0) < 0.0 ? -1.0 : 1.0);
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
	bool on_plane = false;
	for (int k = 0; k < 8; k++) {
		ivec3 o = ivec3(k & 1, (k >> 1) & 1, k >> 2);
		ivec3 q = clamp(i0 + o, ivec3(0), dims - 1); // clamp to edge
		c[k] = volbake_decode(texelFetch(volbake_tangents, q, 0));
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
		on_plane = on_plane || (ok[k] && !off[k]);
	}
	for (int k = 0; k < 8; k++) { // every corner on another plane: the test says nothing
		ok[k] = ok[k] && (!off[k] || !on_plane);
	}
	int best = -1;
	float best_w = -1e30;
	for (int k = 0; k < 8; k++) {
		if (!ok[k]) {
			continue;
		}
		float s = 0.0;
		for (int j = 0; j < 8; j++) {
			if (!ok[j]) {
				continue;
			}
			bool same = (c[j].w < 0.0) == (c[k].w < 0.0) && dot(p[j], p[k]) >= VOLBAKE_COHERENT_COS;
			s += same ? wt[j] * sd[j] : -wt[j] * sd[j];
		}
		if (s > best_w) {
			best_w = s;
			best = k;
		}
	}
	if (best < 0) {
		return vec4(0.0);
	}
	vec4 acc = vec4(0.0);
	float wsum = 0.0;
	for (int j = 0; j < 8; j++) {
		if (ok[j] && (c[j].w < 0.0) == (c[best].w < 0.0) && dot(p[j], p[best]) >= VOLBAKE_COHERENT_COS) {
			acc += wt[j] * c[j];
			wsum += wt[j];
		}
	}
	acc = wsum > 0.0 ? acc / wsum : c[best];
	vec3 t = acc.xyz - n * dot(n, acc.xyz);
	return vec4(normalize(t), acc.w < 0.0 ? -1.0 : 1.0);
}

// ng from the caller, kappa unknown: 1/4.
vec4 volbake_tangent_ng(vec3 world_pos, vec3 n, vec3 ng) {
	return volbake_tangent_ngk(world_pos, n, ng, VOLBAKE_SHEET_CURV_UNKNOWN);
}

// The geometric normal and kappa from the screen-space derivatives of the world position
// and of n (call it from fragment()).
vec4 volbake_tangent(vec3 world_pos, vec3 n) {
	vec3 dpx = dFdx(world_pos);
	vec3 dpy = dFdy(world_pos);
	float kappa = volbake_curvature(n, dpx, dpy, dFdx(n), dFdy(n));
	return volbake_tangent_ngk(world_pos, n, cross(dpx, dpy), kappa);
}
