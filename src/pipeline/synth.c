/* This file is part of volbake; see vb.h for version/license details */
/* Analytic test assets (SPEC §6 `synth`): a torus, sphere or open cylinder with an
 * exact uv map, its exact tangents (SPEC §4 --tangent dpdu) and a VEUV band around it.
 * These are the references of every accuracy test, so everything is closed-form.
 *
 * Definitions (the one place that implements them):
 *   Shapes are parametrized by (s,t), oriented so that cross(dP/ds, dP/dt) points
 *   outward, all centred on the origin:
 *     torus    R = 1, r = 0.4: ((R + r cos 2pi t) cos 2pi s, (R + r cos 2pi t) sin 2pi s, r sin 2pi t)
 *     sphere   radius 1, th = pi t from the south pole: (sin th cos 2pi s, sin th sin 2pi s, -cos th)
 *     cylinder radius 0.5, height 2, no caps: (0.5 cos 2pi s, 0.5 sin 2pi s, 2t - 1)
 *   uv: u = s + skew*t (mirrored half: u = 1 - s + skew*t), v = 1 - t.  With that
 *   orientation v = 1 - t gives w = +1 in glTF's convention (B = -dP/dv), and the
 *   mirrored half has w = -1.
 *   Zones: K = opt->zones sectors along s (with mirror: ceil(K/2) on s in [0,0.5), the
 *   rest on [0.5,1)); the torus is also cut at t = 0 and t = 0.5 because v wraps.
 *   Zone id = 1 + sector + K * (torus t >= 0.5).  Count: K (sphere, cylinder), 2K (torus).
 *   Texels: within band*voxel_size of the surface and closer to it than to the medial
 *   axis (torus: z axis and core circle; sphere: centre; cylinder: axis), which keeps uv
 *   continuous inside every zone and the closest point unique.  uv of a texel is that
 *   of its closest surface point, so uv is constant along normals.  The cylinder's band
 *   extends band texels past the rims using the infinite cylinder's closest point
 *   (t < 0 or t > 1 there), so the map has no clamp kink at the rims.
 */
#include "../vb.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define TWO_PI (2.0 * PI)
#define TORUS_R 1.0
#define TORUS_r 0.4
#define CYL_RADIUS 0.5
#define CYL_HALF_HEIGHT 1.0
/* closer than this to the medial axis, the closest point (or its s) is ambiguous */
#define AMBIGUOUS_EPS 1e-12

#define MAX_RESOLUTION 16384
#define MAX_ZONES 4096
#define MAX_SEGMENTS 8192
#define MAX_BAND 64.0
#define MAX_TEXELS_ESTIMATE (1ull << 31)

typedef struct synth_cfg {
    vb_synth_shape shape;
    int resolution;
    int sectors;    /* K */
    int first_half; /* with mirror: sectors on [0,0.5) */
    int mirror;
    double skew;
    double band; /* texels */
    double h;    /* voxel size (world units) */
    int rotate;
    int segments; /* mesh segments along s */
} synth_cfg;

typedef struct closest_point {
    double s, t;   /* parametrization of the closest surface point */
    double dist;   /* distance used for the band (1-Lipschitz in p) */
    double medial; /* distance to the medial axis (0: ambiguous) */
    double rho;    /* distance to the z axis */
} closest_point;

/* ------------------------------------------------------------------ options */

static const char* const shape_names[VB_SHAPE_COUNT] = {"torus", "sphere", "cylinder", "blob"};

const char* vb_synth_shape_name(vb_synth_shape s) { return (unsigned)s < VB_SHAPE_COUNT ? shape_names[s] : "unknown"; }

vb_synth_shape vb_synth_shape_parse(const char* name)
{
    for (int i = 0; name && i < VB_SHAPE_COUNT; ++i)
        if (strcmp(name, shape_names[i]) == 0)
            return (vb_synth_shape)i;
    return VB_SHAPE_COUNT;
}

static void shape_half_extent(vb_synth_shape shape, double e[3])
{
    switch (shape) {
    case VB_SHAPE_TORUS:
        e[0] = e[1] = TORUS_R + TORUS_r;
        e[2] = TORUS_r;
        break;
    case VB_SHAPE_SPHERE: e[0] = e[1] = e[2] = 1.0; break;
    case VB_SHAPE_BLOB: e[0] = 1.2 * 1.12, e[1] = 1.12, e[2] = 0.8 * 1.12; break; /* scale x (1 + bumps) */
    default:
        e[0] = e[1] = CYL_RADIUS;
        e[2] = CYL_HALF_HEIGHT;
        break;
    }
}

static double shape_area(vb_synth_shape shape)
{
    switch (shape) {
    case VB_SHAPE_TORUS: return 4.0 * PI * PI * TORUS_R * TORUS_r;
    case VB_SHAPE_SPHERE: return 4.0 * PI;
    default: return TWO_PI * CYL_RADIUS * 2.0 * CYL_HALF_HEIGHT;
    }
}

static vb_result resolve(const vb_synth_options* opt, synth_cfg* c, vb_error* err)
{
    memset(c, 0, sizeof(*c));
    if ((unsigned)opt->shape >= VB_SHAPE_COUNT)
        return vb_error_set(err, VB_E_USAGE, "synth: unknown shape %d", (int)opt->shape);
    c->shape = opt->shape;
    c->resolution = opt->resolution ? opt->resolution : 64;
    if (c->resolution < 2 || c->resolution > MAX_RESOLUTION)
        return vb_error_set(err, VB_E_USAGE, "synth: resolution %d out of range [2, %d]", c->resolution,
                            MAX_RESOLUTION);
    c->sectors = opt->zones ? opt->zones : 2;
    if (c->sectors < 2 || c->sectors > MAX_ZONES)
        return vb_error_set(err, VB_E_USAGE, "synth: zones %d out of range [2, %d] (u wraps, so at least 2)",
                            c->sectors, MAX_ZONES);
    c->mirror = opt->mirror != 0;
    c->first_half = c->mirror ? (c->sectors + 1) / 2 : c->sectors;
    if (!isfinite(opt->skew) || fabs(opt->skew) > 1e3)
        return vb_error_set(err, VB_E_USAGE, "synth: skew %g out of range [-1000, 1000]", opt->skew);
    c->skew = opt->skew;
    c->band = opt->band != 0.0 ? opt->band : 4.0;
    if (!(c->band > 0.0 && c->band <= MAX_BAND))
        return vb_error_set(err, VB_E_USAGE, "synth: band %g out of range (0, %g]", c->band, MAX_BAND);
    c->segments = opt->mesh_segments ? opt->mesh_segments : 192;
    if (c->segments < 3 || c->segments > MAX_SEGMENTS)
        return vb_error_set(err, VB_E_USAGE, "synth: mesh segments %d out of range [3, %d]", c->segments, MAX_SEGMENTS);
    double e[3];
    shape_half_extent(c->shape, e);
    double longest = 2.0 * fmax(e[0], fmax(e[1], e[2]));
    if (opt->voxel_size != 0.0) {
        if (!(opt->voxel_size > 0.0 && isfinite(opt->voxel_size)))
            return vb_error_set(err, VB_E_USAGE, "synth: voxel size %g is not positive", opt->voxel_size);
        c->h = opt->voxel_size;
    } else {
        c->h = longest / c->resolution;
    }
    c->rotate = opt->rotate != 0;
    return VB_OK;
}

/* ------------------------------------------------------------------ geometry */

static double wrap01(double x)
{
    x -= floor(x);
    return x >= 1.0 ? 0.0 : x; /* floor can round 1 - tiny up to 1 */
}

/* The band distance and the medial distance; with params, also (s,t) of the closest
 * point (the atan2s are most of the cost, so the band test comes first). */
static void shape_closest(vb_synth_shape shape, const double p[3], int params, closest_point* c)
{
    double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
    c->rho = rho;
    switch (shape) {
    case VB_SHAPE_TORUS: {
        double dr = rho - TORUS_R, q = sqrt(dr * dr + p[2] * p[2]); /* q: distance to the core circle */
        c->dist = fabs(q - TORUS_r);
        c->medial = fmin(rho, q);
        if (params)
            c->t = wrap01(atan2(p[2], dr) / TWO_PI);
        break;
    }
    case VB_SHAPE_SPHERE: {
        double len = sqrt(rho * rho + p[2] * p[2]);
        c->dist = fabs(len - 1.0);
        c->medial = len;
        if (params)
            c->t = atan2(rho, -p[2]) / PI;
        break;
    }
    default:
        /* the infinite cylinder's closest point, so the band continues past the rims */
        c->dist = fmax(fabs(rho - CYL_RADIUS), fabs(p[2]) - CYL_HALF_HEIGHT);
        c->medial = rho;
        c->t = (p[2] + CYL_HALF_HEIGHT) / (2.0 * CYL_HALF_HEIGHT);
        break;
    }
    c->s = params ? wrap01(atan2(p[1], p[0]) / TWO_PI) : 0.0;
}

/* P(s,t) and the outward unit normal. */
static void shape_point(vb_synth_shape shape, double s, double t, double P[3], double N[3])
{
    /* periodic parameters are wrapped first, so that s = 1 lands on the very same bits
     * as s = 0 (the duplicated seam vertices coincide exactly) */
    double cs = cos(TWO_PI * wrap01(s)), ss = sin(TWO_PI * wrap01(s));
    switch (shape) {
    case VB_SHAPE_TORUS: {
        double ct = cos(TWO_PI * wrap01(t)), st = sin(TWO_PI * wrap01(t)), ring = TORUS_R + TORUS_r * ct;
        P[0] = ring * cs;
        P[1] = ring * ss;
        P[2] = TORUS_r * st;
        N[0] = ct * cs + 0.0;
        N[1] = ct * ss + 0.0;
        N[2] = st; /* + 0.0: no -0 (ct < 0, ss = 0) */
        break;
    }
    case VB_SHAPE_SPHERE: {
        double st = (t <= 0.0 || t >= 1.0) ? 0.0 : sin(PI * t), ct = cos(PI * t); /* exact poles */
        N[0] = st * cs + 0.0;
        N[1] = st * ss + 0.0;
        N[2] = -ct; /* + 0.0: no -0 at the poles */
        memcpy(P, N, 3 * sizeof(double));
        break;
    }
    default:
        P[0] = CYL_RADIUS * cs;
        P[1] = CYL_RADIUS * ss;
        P[2] = 2.0 * CYL_HALF_HEIGHT * t - CYL_HALF_HEIGHT;
        N[0] = cs;
        N[1] = ss;
        N[2] = 0.0;
        break;
    }
}

/* ------------------------------------------------------------------ charts */

static void sector_bounds(const synth_cfg* c, int k, double* s0, double* s1)
{
    if (!c->mirror) {
        *s0 = (double)k / c->sectors;
        *s1 = (double)(k + 1) / c->sectors;
    } else if (k < c->first_half) {
        *s0 = 0.5 * k / c->first_half;
        *s1 = 0.5 * (k + 1) / c->first_half;
    } else {
        int n = c->sectors - c->first_half, j = k - c->first_half;
        *s0 = 0.5 + 0.5 * j / n;
        *s1 = 0.5 + 0.5 * (j + 1) / n;
    }
}

static int sector_of(const synth_cfg* c, double s)
{
    int k;
    if (!c->mirror)
        k = (int)floor(s * c->sectors);
    else if (s < 0.5)
        k = (int)floor(s * 2.0 * c->first_half);
    else
        k = c->first_half + (int)floor((s - 0.5) * 2.0 * (c->sectors - c->first_half));
    return k < 0 ? 0 : (k >= c->sectors ? c->sectors - 1 : k);
}

static int t_halves(const synth_cfg* c) { return c->shape == VB_SHAPE_TORUS ? 2 : 1; }

static int32_t zone_id(const synth_cfg* c, int sector, int half) { return 1 + sector + c->sectors * half; }

/* +1 on plain sectors, -1 on mirrored ones: the sign of du/ds and the handedness w. */
static double sector_sign(const synth_cfg* c, int sector) { return c->mirror && sector >= c->first_half ? -1.0 : 1.0; }

static void uv_of(const synth_cfg* c, int sector, double s, double t, double* u, double* v)
{
    *u = (sector_sign(c, sector) > 0 ? s : 1.0 - s) + c->skew * t;
    *v = 1.0 - t;
}

/* Exact tangent: s = +-(u - skew*(1 - v)) (+ const), so dP/du at constant v = +-dP/ds,
 * and dP/ds is parallel to e_phi = (-sin 2pi s, cos 2pi s, 0) on all three shapes
 * (also as the limit at the sphere's poles along a meridian).  w: dP/ds and dP/dt are
 * orthogonal, so sign(dot(cross(n, t), -dP/dv)) = sign(dot(cross(n, +-e_phi), dP/dt)) = +-1. */
static void exact_tangent(const synth_cfg* c, int sector, double s, double T[4])
{
    double sg = sector_sign(c, sector);
    T[0] = -sg * sin(TWO_PI * wrap01(s)) + 0.0; /* + 0.0: no -0 in the outputs */
    T[1] = sg * cos(TWO_PI * wrap01(s)) + 0.0;
    T[2] = 0.0;
    T[3] = sg;
}

static int ambiguous(const closest_point* cp)
{
    /* also the sphere's axis: the pole is unique there, but its s (hence u) is not */
    return !(cp->medial > AMBIGUOUS_EPS) || !(cp->rho > AMBIGUOUS_EPS);
}

static int32_t classify(const synth_cfg* c, const closest_point* cp, int* sector)
{
    *sector = sector_of(c, cp->s);
    int half = (c->shape == VB_SHAPE_TORUS && cp->t >= 0.5) ? 1 : 0;
    return zone_id(c, *sector, half);
}

int32_t vb_synth_exact(const vb_synth_options* opt, const double p[3], double tangent[4], double normal[3])
{
    synth_cfg c;
    closest_point cp;
    memset(tangent, 0, 4 * sizeof(double));
    memset(normal, 0, 3 * sizeof(double));
    if (resolve(opt, &c, NULL) != VB_OK || c.shape >= VB_SHAPE_ANALYTIC_COUNT ||
        !(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2])))
        return 0;
    shape_closest(c.shape, p, 1, &cp);
    if (ambiguous(&cp))
        return 0;
    int sector;
    int32_t zone = classify(&c, &cp, &sector);
    double P[3];
    shape_point(c.shape, cp.s, cp.t, P, normal);
    exact_tangent(&c, sector, cp.s, tangent);
    return zone;
}

/* ------------------------------------------------------------------ grid */

/* index -> world: axis-aligned h*I, or R(30 deg about (1,2,3)) * diag(1, 1.25, 0.8) * h;
 * translated so that the shape's centre sits at a voxel centre (half-integer index),
 * which keeps texels off the symmetry planes and axes of the axis-aligned grid. */
static void grid_transform(const synth_cfg* c, vb_affine* xf, int32_t box_max[3])
{
    double L[9] = {c->h, 0, 0, 0, c->h, 0, 0, 0, c->h};
    if (c->rotate) {
        double n[3] = {1.0 / sqrt(14.0), 2.0 / sqrt(14.0), 3.0 / sqrt(14.0)};
        double a = 30.0 * PI / 180.0, co = cos(a), si = sin(a);
        double scale[3] = {1.0, 1.25, 0.8};
        /* Rodrigues: R = cos I + sin [n]x + (1 - cos) n n^T */
        double K[9] = {0, -n[2], n[1], n[2], 0, -n[0], -n[1], n[0], 0};
        for (int r = 0; r < 3; ++r)
            for (int q = 0; q < 3; ++q)
                L[3 * r + q] = ((r == q ? co : 0.0) + si * K[3 * r + q] + (1.0 - co) * n[r] * n[q]) * scale[q] * c->h;
    }
    memcpy(xf->a, L, sizeof(L));
    memset(xf->b, 0, sizeof(xf->b));
    vb_affine inv;
    vb_affine_invert(xf, &inv); /* L is a rotation times a positive diagonal: invertible */
    /* index extent of the shape's box grown by the band and a texel */
    double e[3], m[3] = {0, 0, 0};
    shape_half_extent(c->shape, e);
    for (int k = 0; k < 8; ++k) {
        double q[3], idx[3];
        for (int a = 0; a < 3; ++a)
            q[a] = ((k >> a) & 1 ? 1.0 : -1.0) * (e[a] + (c->band + 1.0) * c->h);
        vb_affine_apply(&inv, q, idx);
        for (int a = 0; a < 3; ++a)
            m[a] = fmax(m[a], fabs(idx[a]));
    }
    double centre[3];
    for (int a = 0; a < 3; ++a) {
        double half = ceil(m[a]);
        centre[a] = half + 0.5;
        box_max[a] = (int32_t)(2.0 * half + 1.0);
    }
    for (int r = 0; r < 3; ++r)
        xf->b[r] = -(L[3 * r] * centre[0] + L[3 * r + 1] * centre[1] + L[3 * r + 2] * centre[2]);
}

static vb_result build_volume(const synth_cfg* c, vb_volume** out, uint64_t* texel_count, vb_error* err)
{
    *out = NULL;
    *texel_count = 0;
    double estimate = shape_area(c->shape) * 2.0 * c->band / (c->h * c->h);
    if (estimate > (double)MAX_TEXELS_ESTIMATE)
        return vb_error_set(err, VB_E_LIMIT, "synth: about %.3g texels at voxel size %g: too many", estimate, c->h);
    vb_affine xf;
    int32_t box_max[3];
    grid_transform(c, &xf, box_max);
    vb_volume* vol;
    vb_result r = vb_volume_create(&xf, &vol, err);
    if (r != VB_OK)
        return r;
    const double* A = xf.a;
    double band_world = c->band * c->h;
    /* a brick is skipped when even its farthest texel cannot reach the band (dist is
     * 1-Lipschitz): the work follows the surface, not the box */
    double brick_radius = 0.0;
    for (int k = 0; k < 8; ++k) {
        double d[3] = {(k & 1) ? 3.5 : -3.5, (k & 2) ? 3.5 : -3.5, (k & 4) ? 3.5 : -3.5}, w[3];
        for (int q = 0; q < 3; ++q)
            w[q] = A[3 * q] * d[0] + A[3 * q + 1] * d[1] + A[3 * q + 2] * d[2];
        brick_radius = fmax(brick_radius, sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
    }
    uint64_t n = 0;
    for (int32_t bz = 0; bz <= box_max[2]; bz += VB_BRICK_DIM)
        for (int32_t by = 0; by <= box_max[1]; by += VB_BRICK_DIM)
            for (int32_t bx = 0; bx <= box_max[0]; bx += VB_BRICK_DIM) {
                double ci[3] = {bx + 3.5, by + 3.5, bz + 3.5}, cw[3];
                closest_point cp;
                vb_affine_apply(&xf, ci, cw);
                shape_closest(c->shape, cw, 0, &cp);
                if (cp.dist > band_world + brick_radius * (1.0 + 1e-9))
                    continue;
                vb_brick* b = NULL; /* created with its first texel: memory follows texels */
                for (int z = 0; z < VB_BRICK_DIM; ++z)
                    for (int y = 0; y < VB_BRICK_DIM; ++y)
                        for (int x = 0; x < VB_BRICK_DIM; ++x) {
                            double pi[3] = {bx + x, by + y, bz + z}, pw[3];
                            vb_affine_apply(&xf, pi, pw);
                            shape_closest(c->shape, pw, 0, &cp);
                            /* closer to the surface than to the medial axis: continuous uv */
                            if (cp.dist > band_world || !(cp.dist < cp.medial) || ambiguous(&cp))
                                continue;
                            shape_closest(c->shape, pw, 1, &cp);
                            int sector;
                            int32_t zone = classify(c, &cp, &sector);
                            double u, v;
                            uv_of(c, sector, cp.s, cp.t, &u, &v);
                            if (!b && !(b = vb_volume_brick_at(vol, bx, by, bz, 1))) {
                                vb_volume_free(vol);
                                return vb_error_set(err, VB_E_NOMEM, "synth: out of memory at %llu texels",
                                                    (unsigned long long)n);
                            }
                            int slot = x + VB_BRICK_DIM * (y + VB_BRICK_DIM * z);
                            b->u[slot] = (float)u;
                            b->v[slot] = (float)v;
                            b->zone[slot] = zone;
                            ++n;
                        }
            }
    vb_volume_sort_bricks(vol);
    *out = vol;
    *texel_count = n;
    return VB_OK;
}

/* ------------------------------------------------------------------ mesh */

typedef struct zone_patch {
    int sector, half;
    double s0, s1, t0, t1;
    int ns, nt;
    int pole_lo, pole_hi; /* sphere: the t0 / t1 row collapses to a pole */
} zone_patch;

static int t_segments(const synth_cfg* c)
{
    /* proportional to the lengths of the two parameter directions */
    double ratio = c->shape == VB_SHAPE_TORUS    ? TORUS_r / TORUS_R
                   : c->shape == VB_SHAPE_SPHERE ? 0.5
                                                 : 2.0 * CYL_HALF_HEIGHT / (TWO_PI * CYL_RADIUS);
    return (int)lround(c->segments * ratio);
}

static void patch_of(const synth_cfg* c, int sector, int half, zone_patch* z)
{
    int halves = t_halves(c);
    z->sector = sector;
    z->half = half;
    sector_bounds(c, sector, &z->s0, &z->s1);
    z->t0 = (double)half / halves;
    z->t1 = (double)(half + 1) / halves;
    long ns = lround(c->segments * (z->s1 - z->s0)), nt = lround(t_segments(c) * (z->t1 - z->t0));
    z->ns = ns < 1 ? 1 : (int)ns;
    z->nt = nt < 2 ? 2 : (int)nt;
    z->pole_lo = c->shape == VB_SHAPE_SPHERE;
    z->pole_hi = c->shape == VB_SHAPE_SPHERE;
}

static size_t patch_triangles(const zone_patch* z)
{
    return 2 * (size_t)z->ns * z->nt - (size_t)z->ns * (z->pole_lo + z->pole_hi);
}

/* lerp whose endpoints are exact, so the duplicated vertices of neighbouring zones coincide */
static double lerp_exact(double a, double b, int i, int n)
{
    return i == 0 ? a : i == n ? b : (a * (n - i) + b * i) / n;
}

static vb_result build_mesh(const synth_cfg* c, vb_mesh** out, vb_error* err)
{
    *out = NULL;
    int halves = t_halves(c);
    size_t vertices = 0, triangles = 0;
    for (int half = 0; half < halves; ++half)
        for (int k = 0; k < c->sectors; ++k) {
            zone_patch z;
            patch_of(c, k, half, &z);
            vertices += (size_t)(z.ns + 1) * (z.nt + 1);
            triangles += patch_triangles(&z);
        }
    if (vertices > UINT32_MAX)
        return vb_error_set(err, VB_E_LIMIT, "synth: %zu mesh vertices: too many", vertices);
    vb_mesh* m;
    vb_result r = vb_mesh_create(vertices, triangles, 1, 1, 1, &m, err);
    if (r != VB_OK)
        return r;
    size_t vi = 0, ti = 0;
    /* zones in id order: id = 1 + sector + K * half */
    for (int half = 0; half < halves; ++half)
        for (int k = 0; k < c->sectors; ++k) {
            zone_patch z;
            patch_of(c, k, half, &z);
            uint32_t base = (uint32_t)vi;
            for (int j = 0; j <= z.nt; ++j)
                for (int i = 0; i <= z.ns; ++i, ++vi) {
                    double s = lerp_exact(z.s0, z.s1, i, z.ns), t = lerp_exact(z.t0, z.t1, j, z.nt);
                    double P[3], N[3], T[4], u, v;
                    shape_point(c->shape, s, t, P, N);
                    exact_tangent(c, k, s, T);
                    uv_of(c, k, s, t, &u, &v);
                    for (int q = 0; q < 3; ++q) {
                        m->positions[3 * vi + q] = (float)P[q];
                        m->normals[3 * vi + q] = (float)N[q];
                    }
                    m->texcoords[2 * vi] = (float)u;
                    m->texcoords[2 * vi + 1] = (float)v;
                    for (int q = 0; q < 4; ++q)
                        m->tangents[4 * vi + q] = (float)T[q];
                }
            uint32_t row = (uint32_t)z.ns + 1;
            for (int j = 0; j < z.nt; ++j)
                for (int i = 0; i < z.ns; ++i) {
                    /* counter-clockwise seen from outside: (s, t, outward) is right-handed */
                    uint32_t a = base + (uint32_t)j * row + (uint32_t)i, b = a + 1, cc = a + row + 1, d = a + row;
                    if (!(z.pole_lo && j == 0)) { /* a, b coincide at the south pole */
                        uint32_t* idx = &m->indices[3 * ti++];
                        idx[0] = a;
                        idx[1] = b;
                        idx[2] = cc;
                    }
                    if (!(z.pole_hi && j == z.nt - 1)) { /* cc, d coincide at the north pole */
                        uint32_t* idx = &m->indices[3 * ti++];
                        idx[0] = a;
                        idx[1] = cc;
                        idx[2] = d;
                    }
                }
        }
    vb_primitive* p = &m->primitives[0];
    p->first_triangle = 0;
    p->triangle_count = (uint32_t)triangles;
    p->material = 0;
    p->mesh = 0;
    p->node = 0;
    p->flags = VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED;
    p->texcoord_set = 0;
    *out = m;
    return VB_OK;
}

/* ------------------------------------------------------------------ jobs */

vb_result vb_synth_build(const vb_synth_options* opt, vb_mesh** mesh, vb_volume** vol, vb_synth_report* report,
                         vb_error* err)
{
    synth_cfg c;
    if (mesh)
        *mesh = NULL;
    if (vol)
        *vol = NULL;
    vb_result r = resolve(opt, &c, err);
    if (r != VB_OK)
        return r;
    vb_synth_report rep;
    memset(&rep, 0, sizeof(rep));
    rep.zones = (uint32_t)(c.sectors * t_halves(&c));
    rep.voxel_size = c.h;
    vb_mesh* m = NULL;
    vb_volume* v = NULL;
    if (c.shape == VB_SHAPE_BLOB) {
        rep.zones = 6;
        if (mesh && (r = vb_synth_blob_build(c.segments / 8, &m, err)) != VB_OK)
            return r;
    } else if (mesh && (r = build_mesh(&c, &m, err)) != VB_OK) {
        return r;
    }
    if (vol && c.shape != VB_SHAPE_BLOB && (r = build_volume(&c, &v, &rep.texels, err)) != VB_OK) {
        vb_mesh_free(m);
        return r;
    }
    if (m) {
        rep.vertices = m->vertex_count;
        rep.triangles = m->triangle_count;
    }
    if (mesh)
        *mesh = m;
    if (vol)
        *vol = v;
    if (report)
        *report = rep;
    return VB_OK;
}

/* A tileable tangent-space bump map (glTF: +X right, +Y up = towards decreasing v),
 * 8 by 8 domes over 64 x 64 texels: h = a * sin(2 pi f x) * sin(2 pi f y). */
#define NORMAL_MAP_SIZE 64
static void normal_map(uint8_t* rgb)
{
    const double f = 8.0, a = 0.02;
    for (int row = 0; row < NORMAL_MAP_SIZE; ++row)
        for (int col = 0; col < NORMAL_MAP_SIZE; ++col) {
            double x = (col + 0.5) / NORMAL_MAP_SIZE, y = (row + 0.5) / NORMAL_MAP_SIZE;
            double dhdx = a * TWO_PI * f * cos(TWO_PI * f * x) * sin(TWO_PI * f * y);
            double dhdy = a * TWO_PI * f * sin(TWO_PI * f * x) * cos(TWO_PI * f * y);
            /* image rows grow down while tangent-space +Y points up: dh/dY = -dh/drow */
            double n[3] = {-dhdx, dhdy, 1.0};
            double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int q = 0; q < 3; ++q) {
                long b = lround((n[q] / len * 0.5 + 0.5) * 255.0);
                rgb[3 * (row * NORMAL_MAP_SIZE + col) + q] = (uint8_t)(b < 0 ? 0 : b > 255 ? 255 : b);
            }
        }
}

/* Shortest "%g" text that reads back as the same double. */
static void fmt_double(char* buf, size_t size, double x)
{
    for (int prec = 6; prec <= 17; ++prec) {
        snprintf(buf, size, "%.*g", prec, x);
        if (strtod(buf, NULL) == x)
            return;
    }
}

static char* path_join(const char* prefix, const char* suffix)
{
    size_t a = strlen(prefix), b = strlen(suffix);
    char* p = (char*)vb_malloc(a + b + 1);
    if (p) {
        memcpy(p, prefix, a);
        memcpy(p + a, suffix, b + 1);
    }
    return p;
}

vb_result vb_synth_run(const vb_synth_options* opt, const char* prefix, vb_synth_report* report, vb_error* err)
{
    synth_cfg c;
    vb_result r = resolve(opt, &c, err);
    if (r != VB_OK)
        return r;
    if (!prefix || !*prefix)
        return vb_error_set(err, VB_E_USAGE, "synth: empty output prefix");
    const size_t prefix_len = strlen(prefix);
    if (prefix[prefix_len - 1] == '/') /* "d/" would write the hidden files d/.gltf, d/.vdb, ... */
        return vb_error_set(err, VB_E_USAGE, "%s: the output prefix names a folder: add a file name (%sNAME)", prefix,
                            prefix);
    vb_mesh* mesh = NULL;
    vb_volume* vol = NULL;
    vb_synth_report rep;
    uint8_t* rgb = NULL;
    char *vdb_path = path_join(prefix, ".vdb"), *gltf_path = path_join(prefix, ".gltf"),
         *bin_path = path_join(prefix, ".bin"), *png_path = path_join(prefix, "_normal.png"),
         *obj_path = path_join(prefix, ".obj");
    const char* base = strrchr(prefix, '/');
    char* uri = path_join(base ? base + 1 : prefix, "_normal.png");
    int written = 0; /* outputs of this run committed so far: removed again on failure */
    if (!vdb_path || !gltf_path || !bin_path || !png_path || !obj_path || !uri) {
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", prefix);
        goto done;
    }
    if ((r = vb_synth_build(opt, &mesh, &vol, &rep, err)) != VB_OK)
        goto done;

    const char* generator = opt->generator ? opt->generator : "volbake " VB_VERSION_STRING;
    char res[32], zones[32], zone_count[32], skew[40], band[40], voxel[40];
    snprintf(res, sizeof(res), "%d", c.resolution);
    snprintf(zones, sizeof(zones), "%d", c.sectors);
    snprintf(zone_count, sizeof(zone_count), "%u", rep.zones);
    fmt_double(skew, sizeof(skew), c.skew);
    fmt_double(band, sizeof(band), c.band);
    fmt_double(voxel, sizeof(voxel), c.h);
    const vb_kv meta[] = {
        {"volbake.generator", generator},
        {"volbake.synth.band", band},
        {"volbake.synth.mirror", c.mirror ? "1" : "0"},
        {"volbake.synth.resolution", res},
        {"volbake.synth.rotate", c.rotate ? "1" : "0"},
        {"volbake.synth.shape", vb_synth_shape_name(c.shape)},
        {"volbake.synth.skew", skew},
        {"volbake.synth.uv",
         c.mirror ? "u = s + skew*t (s < 0.5), 1 - s + skew*t (s >= 0.5); v = 1 - t" : "u = s + skew*t; v = 1 - t"},
        {"volbake.synth.voxel_size", voxel},
        {"volbake.synth.zone_count", zone_count},
        {"volbake.synth.zones", zones},
    };
    if (vol && (r = vb_vdb_write_veuv(vdb_path, vol, meta, sizeof(meta) / sizeof(meta[0]), err)) != VB_OK)
        goto done;
    written = 1;
    vb_gltf_write_options gopt = {uri, generator};
    if ((r = vb_gltf_write(gltf_path, mesh, &gopt, err)) != VB_OK)
        goto done;
    written = 2;
    if (!(rgb = (uint8_t*)vb_malloc(3 * NORMAL_MAP_SIZE * NORMAL_MAP_SIZE))) {
        r = vb_error_set(err, VB_E_NOMEM, "%s: out of memory", png_path);
        goto done;
    }
    normal_map(rgb);
    if ((r = vb_png_write_rgb8(png_path, NORMAL_MAP_SIZE, NORMAL_MAP_SIZE, rgb, err)) != VB_OK)
        goto done;
    written = 3;
    if (opt->obj && (r = vb_obj_write(obj_path, mesh, generator, err)) != VB_OK)
        goto done;
    if (report)
        *report = rep;
done:
    if (r != VB_OK) {
        /* the asset is a set: do not leave half of it behind */
        if (written >= 1 && vol)
            remove(vdb_path);
        if (written >= 2) {
            remove(gltf_path);
            remove(bin_path);
        }
        if (written >= 3)
            remove(png_path);
    }
    vb_free(rgb);
    vb_mesh_free(mesh);
    vb_volume_free(vol);
    vb_free(vdb_path);
    vb_free(gltf_path);
    vb_free(bin_path);
    vb_free(png_path);
    vb_free(obj_path);
    vb_free(uri);
    return r;
}
