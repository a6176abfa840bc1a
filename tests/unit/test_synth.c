/* This file is part of volbake; see vb.h for version/license details */
/* synth: the analytic assets are the references of every accuracy test, so each of
 * their definitions is checked here against an independent computation. */
#include "unit.h"

#include <png.h>

#define PI 3.14159265358979323846

/* The shapes of vb.h / synth.c, written again from the definitions: P(s,t), outward N. */
static void ref_point(vb_synth_shape shape, double s, double t, double P[3], double N[3])
{
    double cs = cos(2 * PI * s), ss = sin(2 * PI * s);
    if (shape == VB_SHAPE_TORUS) {
        double ct = cos(2 * PI * t), st = sin(2 * PI * t);
        P[0] = (1.0 + 0.4 * ct) * cs, P[1] = (1.0 + 0.4 * ct) * ss, P[2] = 0.4 * st;
        N[0] = ct * cs, N[1] = ct * ss, N[2] = st;
    } else if (shape == VB_SHAPE_SPHERE) {
        double th = PI * t; /* from the south pole */
        N[0] = P[0] = sin(th) * cs, N[1] = P[1] = sin(th) * ss, N[2] = P[2] = -cos(th);
    } else {
        P[0] = 0.5 * cs, P[1] = 0.5 * ss, P[2] = 2.0 * t - 1.0;
        N[0] = cs, N[1] = ss, N[2] = 0.0;
    }
}

/* (u,v) -> (s,t) on the plain (mirrored = 0) or mirrored branch of the uv map. */
static void ref_inverse(double u, double v, double skew, int mirrored, double* s, double* t)
{
    *t = 1.0 - v;
    *s = mirrored ? 1.0 - (u - skew * *t) : u - skew * *t;
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static double len3(const double a[3]) { return sqrt(dot3(a, a)); }

static void build(const vb_synth_options* o, vb_mesh** m, vb_volume** v, vb_synth_report* rep)
{
    vb_error err = {0};
    vb_result r = vb_synth_build(o, m, v, rep, &err);
    if (r != VB_OK)
        print_error("vb_synth_build: %s\n", err.msg);
    assert_int_equal(r, VB_OK);
}

static void texel_world(const vb_volume* vol, const vb_brick* b, int slot, double p[3])
{
    double idx[3] = {b->origin[0] + (slot & 7), b->origin[1] + ((slot >> 3) & 7), b->origin[2] + (slot >> 6)};
    vb_affine_apply(vb_volume_transform(vol), idx, p);
}

/* Which branch of the uv map a mesh vertex is on: the one whose inverse lands on it;
 * -1 on the mirror seams (s = 0, 0.5), where both do. */
static int vertex_mirrored(const vb_mesh* m, size_t i, vb_synth_shape shape, double skew)
{
    double best = 1e30, dist[2];
    int pick = 0;
    for (int mir = 0; mir < 2; ++mir) {
        double s, t, P[3], N[3];
        ref_inverse(m->texcoords[2 * i], m->texcoords[2 * i + 1], skew, mir, &s, &t);
        ref_point(shape, s, t, P, N);
        double d[3] = {P[0] - m->positions[3 * i], P[1] - m->positions[3 * i + 1], P[2] - m->positions[3 * i + 2]};
        dist[mir] = len3(d);
        if (dist[mir] < best) {
            best = dist[mir];
            pick = mir;
        }
    }
    assert_true(best < 1e-5);
    return dist[0] < 1e-5 && dist[1] < 1e-5 ? -1 : pick;
}

/* ------------------------------------------------------------------ mesh */

static void mesh_tangent_frame(void** state)
{
    (void)state;
    for (int shape = 0; shape < VB_SHAPE_ANALYTIC_COUNT; ++shape)
        for (int variant = 0; variant < 2; ++variant) {
            vb_synth_options o = {.shape = (vb_synth_shape)shape,
                                  .mirror = variant,
                                  .skew = variant ? 0.3 : 0.0,
                                  .zones = 3};
            vb_mesh* m;
            vb_synth_report rep;
            build(&o, &m, NULL, &rep);
            assert_non_null(m->tangents);
            assert_non_null(m->texcoords);
            assert_int_equal(m->primitive_count, 1);
            assert_int_equal(m->primitives[0].flags, VB_PRIM_NORMAL_MAP | VB_PRIM_SELECTED);
            assert_int_equal(m->primitives[0].triangle_count, m->triangle_count);
            assert_int_equal(rep.vertices, m->vertex_count);
            for (size_t i = 0; i < m->vertex_count; ++i) {
                const float* T = &m->tangents[4 * i];
                const float* N = &m->normals[3 * i];
                double t[3] = {T[0], T[1], T[2]}, n[3] = {N[0], N[1], N[2]};
                assert_near(len3(t), 1.0, 1e-6);
                assert_near(len3(n), 1.0, 1e-6);
                assert_near(dot3(t, n), 0.0, 1e-6);
                assert_true(T[3] == 1.0f || T[3] == -1.0f);
            }
            for (size_t i = 0; i < 3 * m->triangle_count; ++i)
                assert_true(m->indices[i] < m->vertex_count);
            vb_mesh_free(m);
        }
}

/* TANGENT == normalize(dP/du at constant v), by central differences of the reference
 * P through the inverse uv map, to 1e-6 rad; NORMAL == the reference normal. */
static void mesh_tangent_is_dpdu(void** state)
{
    (void)state;
    for (int shape = 0; shape < VB_SHAPE_ANALYTIC_COUNT; ++shape) {
        vb_synth_options o = {.shape = (vb_synth_shape)shape, .mirror = 1, .skew = 0.35, .zones = 4};
        vb_mesh* m;
        build(&o, &m, NULL, NULL);
        int checked = 0;
        for (size_t i = 0; i < m->vertex_count; i += 97) {
            double u = m->texcoords[2 * i], v = m->texcoords[2 * i + 1];
            int mir = vertex_mirrored(m, i, o.shape, o.skew);
            if (mir < 0)
                continue;
            double s, t, P[3], N[3], Pp[3], Pm[3], dp[3];
            ref_inverse(u, v, o.skew, mir, &s, &t);
            if (shape == VB_SHAPE_SPHERE && (t < 1e-3 || t > 1 - 1e-3))
                continue; /* dP/du vanishes at the poles */
            const double du = 1e-5;
            ref_inverse(u + du, v, o.skew, mir, &s, &t);
            ref_point(o.shape, s, t, Pp, N);
            ref_inverse(u - du, v, o.skew, mir, &s, &t);
            ref_point(o.shape, s, t, Pm, N);
            ref_inverse(u, v, o.skew, mir, &s, &t);
            ref_point(o.shape, s, t, P, N);
            for (int q = 0; q < 3; ++q)
                dp[q] = Pp[q] - Pm[q];
            double T[3] = {m->tangents[4 * i], m->tangents[4 * i + 1], m->tangents[4 * i + 2]};
            double Nm[3] = {m->normals[3 * i], m->normals[3 * i + 1], m->normals[3 * i + 2]};
            assert_near(unit_angle_deg(T, dp) * PI / 180.0, 0.0, 1e-6);
            assert_near(unit_angle_deg(Nm, N) * PI / 180.0, 0.0, 1e-6);
            assert_near(m->tangents[4 * i + 3], mir ? -1.0 : 1.0, 0.0);
            ++checked;
        }
        assert_true(checked > 50);
        vb_mesh_free(m);
    }
}

/* Handedness from the triangles themselves (glTF: B = -dP/dv, w = sign(dot(cross(n,t), B))):
 * +1 everywhere on the plain torus, -1 exactly on the mirrored half. */
static void mesh_handedness(void** state)
{
    (void)state;
    for (int mirror = 0; mirror < 2; ++mirror) {
        vb_synth_options o = {.shape = VB_SHAPE_TORUS, .mirror = mirror, .skew = 0.2};
        vb_mesh* m;
        build(&o, &m, NULL, NULL);
        size_t negative = 0;
        double max_angle = 0;
        for (size_t f = 0; f < m->triangle_count; ++f) {
            const uint32_t* id = &m->indices[3 * f];
            double p[3][3], uv[3][2];
            for (int k = 0; k < 3; ++k) {
                for (int q = 0; q < 3; ++q)
                    p[k][q] = m->positions[3 * id[k] + q];
                uv[k][0] = m->texcoords[2 * id[k]];
                uv[k][1] = m->texcoords[2 * id[k] + 1];
            }
            double e1[3], e2[3], n[3], dpdu[3], dpdv[3], b[3], c[3];
            for (int q = 0; q < 3; ++q) {
                e1[q] = p[1][q] - p[0][q];
                e2[q] = p[2][q] - p[0][q];
            }
            double du1 = uv[1][0] - uv[0][0], dv1 = uv[1][1] - uv[0][1];
            double du2 = uv[2][0] - uv[0][0], dv2 = uv[2][1] - uv[0][1];
            double det = du1 * dv2 - du2 * dv1;
            for (int q = 0; q < 3; ++q) {
                dpdu[q] = (dv2 * e1[q] - dv1 * e2[q]) / det;
                dpdv[q] = (du1 * e2[q] - du2 * e1[q]) / det;
                b[q] = -dpdv[q];
            }
            cross3(e1, e2, n); /* CCW from outside: the outward normal */
            double vn[3] = {m->normals[3 * id[0]], m->normals[3 * id[0] + 1], m->normals[3 * id[0] + 2]};
            assert_true(dot3(n, vn) > 0);
            cross3(n, dpdu, c);
            int w = dot3(c, b) > 0 ? 1 : -1;
            for (int k = 0; k < 3; ++k) {
                assert_int_equal((int)m->tangents[4 * id[k] + 3], w);
                double T[3] = {m->tangents[4 * id[k]], m->tangents[4 * id[k] + 1], m->tangents[4 * id[k] + 2]};
                double a = unit_angle_deg(T, dpdu);
                max_angle = a > max_angle ? a : max_angle;
            }
            negative += w < 0;
            if (!mirror)
                assert_int_equal(w, 1);
        }
        /* the triangle's dP/du is a chord of the vertex tangents' arc */
        assert_true(max_angle < 3.0);
        if (mirror)
            assert_int_equal(negative * 2, m->triangle_count);
        vb_mesh_free(m);
    }
}

typedef struct edge_key {
    float a[3], b[3];
} edge_key;

static int cmp_edge(const void* x, const void* y) { return memcmp(x, y, sizeof(edge_key)); }

/* Each zone has its own vertices, but the seams are closed: every edge of a triangle
 * has a twin running the other way with bit-identical positions (torus, sphere), except
 * on the cylinder's rims. */
static void mesh_is_watertight(void** state)
{
    (void)state;
    for (int shape = 0; shape < VB_SHAPE_ANALYTIC_COUNT; ++shape) {
        vb_synth_options o = {.shape = (vb_synth_shape)shape, .zones = 3, .mirror = 1, .mesh_segments = 30};
        vb_mesh* m;
        build(&o, &m, NULL, NULL);
        size_t n = 3 * m->triangle_count;
        edge_key* e = (edge_key*)calloc(n, sizeof(edge_key));
        for (size_t f = 0; f < m->triangle_count; ++f)
            for (int k = 0; k < 3; ++k) {
                memcpy(e[3 * f + k].a, &m->positions[3 * m->indices[3 * f + k]], 3 * sizeof(float));
                memcpy(e[3 * f + k].b, &m->positions[3 * m->indices[3 * f + (k + 1) % 3]], 3 * sizeof(float));
            }
        qsort(e, n, sizeof(edge_key), cmp_edge);
        size_t open = 0, shared_vertices = 0;
        for (size_t i = 0; i < n; ++i) {
            edge_key twin;
            memcpy(twin.a, e[i].b, sizeof(twin.a));
            memcpy(twin.b, e[i].a, sizeof(twin.b));
            if (!bsearch(&twin, e, n, sizeof(edge_key), cmp_edge)) {
                assert_int_equal(shape, VB_SHAPE_CYLINDER);
                assert_true(fabsf(e[i].a[2]) == 1.0f && e[i].a[2] == e[i].b[2]);
                ++open;
            }
        }
        for (size_t i = 1; i < m->vertex_count; ++i)
            shared_vertices += memcmp(&m->positions[0], &m->positions[3 * i], 3 * sizeof(float)) == 0;
        assert_true(shared_vertices >= 1); /* the zone at s = 1 duplicates vertex 0 (s = 0) */
        if (shape == VB_SHAPE_CYLINDER)    /* 2 x (8 + 8 + 15) rim segments: K = 3 mirrored, 30 segments */
            assert_int_equal(open, 2 * (8 + 8 + 15));
        free(e);
        vb_mesh_free(m);
    }
}

/* ------------------------------------------------------------------ zones */

static void zone_counts(void** state)
{
    (void)state;
    /* torus: 2K (v wraps at t = 0 and is cut at t = 0.5 too); sphere, cylinder: K */
    const struct {
        vb_synth_shape shape;
        int zones, mirror;
        uint32_t expect;
    } cases[] = {
        {VB_SHAPE_TORUS, 0, 0, 4},    {VB_SHAPE_TORUS, 2, 0, 4},  {VB_SHAPE_TORUS, 3, 1, 6},
        {VB_SHAPE_SPHERE, 3, 0, 3},   {VB_SHAPE_SPHERE, 2, 1, 2}, {VB_SHAPE_CYLINDER, 5, 1, 5},
        {VB_SHAPE_CYLINDER, 4, 0, 4},
    };
    for (size_t c = 0; c < sizeof(cases) / sizeof(cases[0]); ++c) {
        vb_synth_options o = {.shape = cases[c].shape,
                              .zones = cases[c].zones,
                              .mirror = cases[c].mirror,
                              .resolution = 32};
        vb_volume* vol;
        vb_synth_report rep;
        build(&o, NULL, &vol, &rep);
        vb_volume_stats st;
        vb_volume_compute_stats(vol, &st);
        assert_int_equal(rep.zones, cases[c].expect);
        assert_int_equal(st.zones, cases[c].expect);
        assert_int_equal(st.present, rep.texels);
        /* ids are 1..count; with mirror, s = 0.5 is a zone boundary */
        int K = cases[c].zones ? cases[c].zones : 2;
        for (size_t bi = 0; bi < vb_volume_brick_count(vol); ++bi) {
            const vb_brick* b = vb_volume_brick_const(vol, bi);
            for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
                if (!b->zone[s])
                    continue;
                assert_true(b->zone[s] >= 1 && (uint32_t)b->zone[s] <= cases[c].expect);
                if (cases[c].mirror) {
                    double p[3];
                    texel_world(vol, b, s, p);
                    double sp = atan2(p[1], p[0]) / (2 * PI);
                    sp = sp < 0 ? sp + 1 : sp;
                    int sector = (b->zone[s] - 1) % K;
                    assert_int_equal(sector >= (K + 1) / 2, sp >= 0.5);
                }
            }
        }
        vb_volume_free(vol);
    }
    vb_error err = {0};
    vb_synth_options bad = {.zones = 1};
    vb_volume* vol = (vb_volume*)&err;
    assert_int_equal(vb_synth_build(&bad, NULL, &vol, NULL, &err), VB_E_USAGE);
    assert_null(vol);
    assert_true(strstr(err.msg, "zones") != NULL);
}

/* ------------------------------------------------------------------ texels */

/* Every (sampled) texel's uv is that of its closest surface point: the texel lies on
 * the normal line through P(s(u,v), t(v)), within the band; its zone matches. */
static void texel_uv_is_closest_point(void** state)
{
    (void)state;
    const vb_synth_options cases[] = {
        {.shape = VB_SHAPE_TORUS, .skew = 0.4, .zones = 3},
        {.shape = VB_SHAPE_TORUS, .mirror = 1, .rotate = 1, .resolution = 48},
        {.shape = VB_SHAPE_SPHERE, .mirror = 1, .zones = 4, .skew = -0.2},
        {.shape = VB_SHAPE_CYLINDER, .rotate = 1, .skew = 0.1, .band = 3},
    };
    for (size_t c = 0; c < sizeof(cases) / sizeof(cases[0]); ++c) {
        const vb_synth_options* o = &cases[c];
        vb_volume* vol;
        vb_synth_report rep;
        build(o, NULL, &vol, &rep);
        double band = (o->band ? o->band : 4.0) * rep.voxel_size;
        uint64_t sampled = 0, n = 0;
        for (size_t bi = 0; bi < vb_volume_brick_count(vol); ++bi) {
            const vb_brick* b = vb_volume_brick_const(vol, bi);
            for (int s = 0; s < VB_BRICK_TEXELS; ++s) {
                if (!b->zone[s] || n++ % 7)
                    continue;
                double p[3], T[4], Nx[3];
                texel_world(vol, b, s, p);
                int32_t zone = vb_synth_exact(o, p, T, Nx);
                assert_int_equal(zone, b->zone[s]);
                int mir = T[3] < 0;
                double ps, pt, P[3], N[3], d[3], x[3];
                ref_inverse(b->u[s], b->v[s], o->skew, mir, &ps, &pt);
                ref_point(o->shape, ps, pt, P, N);
                for (int q = 0; q < 3; ++q)
                    d[q] = p[q] - P[q];
                cross3(d, N, x);
                assert_near(len3(x), 0.0, 2e-6);              /* on the normal line */
                assert_true(fabs(dot3(d, N)) <= band + 1e-9); /* within the band */
                assert_near(unit_angle_deg(N, Nx), 0.0, 1e-3);
                ++sampled;
            }
        }
        assert_true(sampled > 1000);
        vb_volume_free(vol);
    }
}

/* Analytic gradient of u = s + skew*t (plain branch) on the torus's closest-point map. */
static void torus_grad_u(const double p[3], double skew, double g[3])
{
    double rho = hypot(p[0], p[1]), phi = atan2(p[1], p[0]);
    double dr = rho - 1.0, q = hypot(dr, p[2]), th = atan2(p[2], dr);
    double ephi[3] = {-sin(phi), cos(phi), 0}, eth[3] = {-sin(th) * cos(phi), -sin(th) * sin(phi), cos(th)};
    for (int k = 0; k < 3; ++k)
        g[k] = ephi[k] / (2 * PI * rho) + skew * eth[k] / (2 * PI * q);
}

/* World gradient of a texel field by central differences (SPEC §4: g = A^-T d);
 * returns 0 unless all six neighbours are present in the same zone. */
static int fd_gradient(const vb_volume* vol, int32_t i, int32_t j, int32_t k, int which, double g[3])
{
    int32_t z = vb_volume_get(vol, i, j, k, NULL, NULL);
    double d[3];
    for (int a = 0; a < 3; ++a) {
        int32_t e[3] = {a == 0, a == 1, a == 2};
        float up, vp, um, vm;
        if (vb_volume_get(vol, i + e[0], j + e[1], k + e[2], &up, &vp) != z ||
            vb_volume_get(vol, i - e[0], j - e[1], k - e[2], &um, &vm) != z)
            return 0;
        d[a] = which == 0 ? 0.5 * ((double)up - um) : 0.5 * ((double)vp - vm);
    }
    vb_affine inv;
    assert_true(vb_affine_invert(vb_volume_transform(vol), &inv));
    for (int r = 0; r < 3; ++r) /* A^-T d = (A^-1)^T d */
        g[r] = inv.a[r] * d[0] + inv.a[3 + r] * d[1] + inv.a[6 + r] * d[2];
    return 1;
}

/* Central differences of u across texels of one zone match the analytic grad u
 * (second order: relative error ~ (h / radius)^2), on plain and rotated grids. */
static void texel_gradients(void** state)
{
    (void)state;
    for (int rotate = 0; rotate < 2; ++rotate) {
        vb_synth_options o = {.shape = VB_SHAPE_TORUS, .skew = 0.25, .rotate = rotate};
        vb_volume* vol;
        build(&o, NULL, &vol, NULL);
        double worst = 0;
        uint64_t n = 0;
        for (size_t bi = 0; bi < vb_volume_brick_count(vol); ++bi) {
            const vb_brick* b = vb_volume_brick_const(vol, bi);
            for (int s = 0; s < VB_BRICK_TEXELS; s += 5) {
                if (!b->zone[s])
                    continue;
                double g[3], ge[3], p[3], diff[3];
                if (!fd_gradient(vol, b->origin[0] + (s & 7), b->origin[1] + ((s >> 3) & 7), b->origin[2] + (s >> 6), 0,
                                 g))
                    continue;
                texel_world(vol, b, s, p);
                torus_grad_u(p, o.skew, ge);
                for (int q = 0; q < 3; ++q)
                    diff[q] = g[q] - ge[q];
                double rel = len3(diff) / len3(ge);
                worst = rel > worst ? rel : worst;
                ++n;
            }
        }
        assert_true(n > 1000);
        if (worst >= 0.02)
            print_error("rotate=%d: worst relative gradient error %g\n", rotate, worst);
        assert_true(worst < 0.02);
        vb_volume_free(vol);
    }
}

/* dP/du of SPEC §4 from two gradients. */
static void dpdu_from(const double gu[3], const double gv[3], double t[3])
{
    double vv = dot3(gv, gv), uv = dot3(gu, gv);
    for (int q = 0; q < 3; ++q)
        t[q] = vv * gu[q] - uv * gv[q];
}

/* Skew changes grad u (a non-orthogonal map) but neither the mesh TANGENT nor dP/du:
 * dP/du from the texels' own differences matches vb_synth_exact in both cases. */
static void skew_changes_gradient_not_tangent(void** state)
{
    (void)state;
    vb_synth_options o0 = {.shape = VB_SHAPE_TORUS}, o1 = {.shape = VB_SHAPE_TORUS, .skew = 0.5};
    vb_mesh *m0, *m1;
    vb_volume *v0, *v1;
    build(&o0, &m0, &v0, NULL);
    build(&o1, &m1, &v1, NULL);
    assert_int_equal(m0->vertex_count, m1->vertex_count);
    assert_memory_equal(m0->tangents, m1->tangents, 4 * m0->vertex_count * sizeof(float));
    assert_memory_equal(m0->positions, m1->positions, 3 * m0->vertex_count * sizeof(float));
    assert_memory_not_equal(m0->texcoords, m1->texcoords, 2 * m0->vertex_count * sizeof(float));
    double min_gu_change = 180, max_dpdu_err = 0;
    uint64_t n = 0;
    for (size_t bi = 0; bi < vb_volume_brick_count(v0); ++bi) {
        const vb_brick* b = vb_volume_brick_const(v0, bi);
        for (int s = 0; s < VB_BRICK_TEXELS; s += 3) {
            int32_t i = b->origin[0] + (s & 7), j = b->origin[1] + ((s >> 3) & 7), k = b->origin[2] + (s >> 6);
            double gu0[3], gv0[3], gu1[3], gv1[3], t0[3], t1[3], p[3], T[4], N[3];
            if (!b->zone[s] || !fd_gradient(v0, i, j, k, 0, gu0) || !fd_gradient(v0, i, j, k, 1, gv0) ||
                !fd_gradient(v1, i, j, k, 0, gu1) || !fd_gradient(v1, i, j, k, 1, gv1))
                continue;
            texel_world(v0, b, s, p);
            vb_synth_exact(&o1, p, T, N);
            dpdu_from(gu0, gv0, t0);
            dpdu_from(gu1, gv1, t1);
            double a = unit_angle_deg(gu0, gu1);
            min_gu_change = a < min_gu_change ? a : min_gu_change;
            double e0 = unit_angle_deg(t0, T), e1 = unit_angle_deg(t1, T);
            max_dpdu_err = fmax(max_dpdu_err, fmax(e0, e1));
            ++n;
        }
    }
    assert_true(n > 1000);
    assert_true(min_gu_change > 5.0);
    if (max_dpdu_err >= 0.5)
        print_error("max dP/du error %g deg\n", max_dpdu_err);
    assert_true(max_dpdu_err < 0.5);
    vb_mesh_free(m0);
    vb_mesh_free(m1);
    vb_volume_free(v0);
    vb_volume_free(v1);
}

static void rotated_transform(void** state)
{
    (void)state;
    vb_synth_options o = {.shape = VB_SHAPE_SPHERE, .resolution = 40};
    vb_volume *plain, *rot;
    vb_synth_report rep;
    build(&o, NULL, &plain, &rep);
    o.rotate = 1;
    build(&o, NULL, &rot, NULL);
    const double* a = vb_volume_transform(plain)->a;
    const double* r = vb_volume_transform(rot)->a;
    double h = rep.voxel_size;
    assert_near(h, 2.0 / 40, 1e-15);
    for (int q = 0; q < 9; ++q)
        assert_near(a[q], q % 4 == 0 ? h : 0.0, 0.0);
    /* orthogonal columns of lengths h, 1.25h, 0.8h, and no zero off-diagonal entry */
    const double scale[3] = {1.0, 1.25, 0.8};
    for (int c0 = 0; c0 < 3; ++c0) {
        for (int c1 = 0; c1 < 3; ++c1) {
            double d = r[c0] * r[c1] + r[3 + c0] * r[3 + c1] + r[6 + c0] * r[6 + c1];
            assert_near(d, c0 == c1 ? scale[c0] * scale[c0] * h * h : 0.0, 1e-15);
            if (c0 != c1)
                assert_true(fabs(r[3 * c0 + c1]) > 0.01 * h);
        }
    }
    /* the shape is centred: the origin maps to a half-integer index in both */
    vb_affine inv;
    double zero[3] = {0, 0, 0}, idx[3];
    assert_true(vb_affine_invert(vb_volume_transform(plain), &inv));
    vb_affine_apply(&inv, zero, idx);
    for (int q = 0; q < 3; ++q)
        assert_near(idx[q] - floor(idx[q]), 0.5, 1e-9);
    vb_volume_free(plain);
    vb_volume_free(rot);
}

/* Same options, same volume and mesh, byte for byte. */
static void deterministic(void** state)
{
    (void)state;
    vb_synth_options o = {.shape = VB_SHAPE_TORUS, .zones = 3, .mirror = 1, .skew = 0.1, .rotate = 1};
    vb_mesh *m0, *m1;
    vb_volume *v0, *v1;
    build(&o, &m0, &v0, NULL);
    build(&o, &m1, &v1, NULL);
    assert_int_equal(vb_volume_brick_count(v0), vb_volume_brick_count(v1));
    assert_memory_equal(vb_volume_transform(v0), vb_volume_transform(v1), sizeof(vb_affine));
    for (size_t bi = 0; bi < vb_volume_brick_count(v0); ++bi) {
        const vb_brick *a = vb_volume_brick_const(v0, bi), *b = vb_volume_brick_const(v1, bi);
        assert_memory_equal(a->origin, b->origin, sizeof(a->origin));
        assert_memory_equal(a->u, b->u, sizeof(a->u));
        assert_memory_equal(a->v, b->v, sizeof(a->v));
        assert_memory_equal(a->zone, b->zone, sizeof(a->zone));
        if (bi > 0) { /* sorted by (z, y, x) */
            const vb_brick* p = vb_volume_brick_const(v0, bi - 1);
            int64_t kp = ((int64_t)p->origin[2] << 40) + ((int64_t)p->origin[1] << 20) + p->origin[0];
            int64_t ka = ((int64_t)a->origin[2] << 40) + ((int64_t)a->origin[1] << 20) + a->origin[0];
            assert_true(kp < ka);
        }
    }
    assert_int_equal(m0->vertex_count, m1->vertex_count);
    assert_memory_equal(m0->positions, m1->positions, 3 * m0->vertex_count * sizeof(float));
    assert_memory_equal(m0->texcoords, m1->texcoords, 2 * m0->vertex_count * sizeof(float));
    assert_memory_equal(m0->indices, m1->indices, 3 * m0->triangle_count * sizeof(uint32_t));
    vb_mesh_free(m0);
    vb_mesh_free(m1);
    vb_volume_free(v0);
    vb_volume_free(v1);
}

/* A narrow band: texels grow ~x4 per x2 resolution (the box would grow x8); the
 * cylinder's band past its rims is a fixed number of texels, so it grows a bit less. */
static void texels_follow_surface(void** state)
{
    (void)state;
    for (int shape = 0; shape < VB_SHAPE_ANALYTIC_COUNT; ++shape) {
        uint64_t count[3];
        for (int r = 0; r < 3; ++r) {
            vb_synth_options o = {.shape = (vb_synth_shape)shape, .resolution = 64 << r};
            vb_volume* vol;
            vb_synth_report rep;
            build(&o, NULL, &vol, &rep);
            count[r] = rep.texels;
            vb_volume_stats st;
            vb_volume_compute_stats(vol, &st);
            assert_int_equal(st.present, rep.texels);
            /* bricks hold the band, not the box */
            double box = (double)(st.index_max[0] - st.index_min[0] + 1) * (st.index_max[1] - st.index_min[1] + 1) *
                         (st.index_max[2] - st.index_min[2] + 1);
            /* memory follows the texels (bricks ~45% full), not the box */
            assert_true((double)vb_volume_brick_count(vol) * VB_BRICK_TEXELS < 3.0 * (double)rep.texels);
            assert_true((double)rep.texels < (r == 2 ? 0.3 : 0.8) * box);
            vb_volume_free(vol);
        }
        print_message("%s: texels at 64/128/256: %llu %llu %llu\n", vb_synth_shape_name((vb_synth_shape)shape),
                      (unsigned long long)count[0], (unsigned long long)count[1], (unsigned long long)count[2]);
        for (int r = 1; r < 3; ++r) {
            double ratio = (double)count[r] / count[r - 1];
            assert_true(ratio > 3.6 && ratio < 4.2);
        }
    }
}

/* ------------------------------------------------------------------ exact */

static void exact_at_vertices(void** state)
{
    (void)state;
    vb_synth_options o = {.shape = VB_SHAPE_TORUS, .zones = 3, .mirror = 1, .skew = 0.3};
    vb_mesh* m;
    build(&o, &m, NULL, NULL);
    for (size_t i = 0; i < m->vertex_count; i += 13) {
        double p[3] = {m->positions[3 * i], m->positions[3 * i + 1], m->positions[3 * i + 2]}, T[4], N[3];
        /* a point off the surface along the normal has the same closest point */
        for (int q = 0; q < 3; ++q)
            p[q] += 0.05 * m->normals[3 * i + q];
        int32_t zone = vb_synth_exact(&o, p, T, N);
        assert_true(zone >= 1 && zone <= 6);
        double Tm[3] = {m->tangents[4 * i], m->tangents[4 * i + 1], m->tangents[4 * i + 2]};
        double Nm[3] = {m->normals[3 * i], m->normals[3 * i + 1], m->normals[3 * i + 2]};
        if (fabs(T[3] - m->tangents[4 * i + 3]) > 0) {
            /* only on a mirror seam (s = 0 or 0.5), where both sides meet */
            double sp = atan2(p[1], p[0]) / (2 * PI);
            sp = sp < 0 ? sp + 1 : sp;
            assert_true(fabs(sp - 0.5) < 1e-6 || sp < 1e-6 || sp > 1 - 1e-6);
            continue;
        }
        assert_near(unit_angle_deg(T, Tm), 0.0, 1e-4);
        assert_near(unit_angle_deg(N, Nm), 0.0, 1e-4);
        assert_near(len3(T), 1.0, 1e-12);
    }
    vb_mesh_free(m);
    /* ambiguous closest points: zone 0 and zero vectors */
    const double origin[3] = {0, 0, 0}, axis[3] = {0, 0, 0.7}, core[3] = {1, 0, 0};
    double T[4], N[3];
    vb_synth_options torus = {.shape = VB_SHAPE_TORUS}, sphere = {.shape = VB_SHAPE_SPHERE},
                     cyl = {.shape = VB_SHAPE_CYLINDER};
    assert_int_equal(vb_synth_exact(&torus, origin, T, N), 0);
    assert_int_equal(vb_synth_exact(&torus, core, T, N), 0);
    assert_int_equal(vb_synth_exact(&sphere, origin, T, N), 0);
    assert_int_equal(vb_synth_exact(&cyl, axis, T, N), 0);
    assert_true(T[0] == 0 && T[1] == 0 && T[2] == 0 && T[3] == 0);
    const double near_pole[3] = {1e-3, 0, 1.01};
    assert_int_equal(vb_synth_exact(&sphere, near_pole, T, N), 1);
    assert_near(T[1], 1.0, 1e-12); /* e_phi at s = 0 */
    assert_near(N[2], 1.0, 1e-5);
}

static void shape_names(void** state)
{
    (void)state;
    for (int s = 0; s < VB_SHAPE_COUNT; ++s)
        assert_int_equal(vb_synth_shape_parse(vb_synth_shape_name((vb_synth_shape)s)), s);
    assert_string_equal(vb_synth_shape_name(VB_SHAPE_CYLINDER), "cylinder");
    assert_int_equal(vb_synth_shape_parse("cube"), VB_SHAPE_COUNT);
    assert_int_equal(vb_synth_shape_parse(NULL), VB_SHAPE_COUNT);
}

static void bad_options(void** state)
{
    (void)state;
    const vb_synth_options bad[] = {
        {.shape = VB_SHAPE_COUNT}, {.resolution = -4},   {.band = -1},  {.skew = NAN},
        {.voxel_size = -0.1},      {.mesh_segments = 2}, {.zones = -3},
    };
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); ++i) {
        vb_error err = {0};
        vb_mesh* m = (vb_mesh*)&err;
        vb_volume* v = (vb_volume*)&err;
        assert_int_equal(vb_synth_build(&bad[i], &m, &v, NULL, &err), VB_E_USAGE);
        assert_null(m);
        assert_null(v);
        assert_true(strncmp(err.msg, "synth: ", 7) == 0);
    }
    /* voxel_size overrides resolution */
    vb_synth_options o = {.shape = VB_SHAPE_CYLINDER, .voxel_size = 0.05, .resolution = 999};
    vb_synth_report rep;
    vb_volume* v;
    build(&o, NULL, &v, &rep);
    assert_near(rep.voxel_size, 0.05, 0);
    assert_near(vb_volume_transform(v)->a[0], 0.05, 0);
    vb_volume_free(v);
}

/* An allocator that fails from the n-th call on. */
static int g_alloc_left;
static void* failing_alloc(size_t size, void* user)
{
    (void)user;
    return g_alloc_left-- > 0 ? malloc(size) : NULL;
}
static void failing_free(void* p, void* user)
{
    (void)user;
    free(p);
}

/* Every allocation failure is VB_E_NOMEM with nothing returned (and nothing leaked
 * under the asan config); eventually the build succeeds. */
static void out_of_memory(void** state)
{
    (void)state;
    vb_synth_options o = {.shape = VB_SHAPE_TORUS, .resolution = 12, .mesh_segments = 8};
    vb_allocator a = {failing_alloc, failing_free, NULL};
    int ok = 0;
    for (int n = 0; n < 10000 && !ok; ++n) {
        vb_mesh* m = (vb_mesh*)&a;
        vb_volume* v = (vb_volume*)&a;
        vb_error err = {0};
        g_alloc_left = n;
        vb_set_allocator(&a);
        vb_result r = vb_synth_build(&o, &m, &v, NULL, &err);
        vb_set_allocator(NULL);
        if (r == VB_OK) {
            ok = 1;
            vb_mesh_free(m);
            vb_volume_free(v);
        } else {
            assert_int_equal(r, VB_E_NOMEM);
            assert_null(m);
            assert_null(v);
        }
    }
    assert_true(ok);
    /* the PNG encoder's allocations go through the same allocator */
    char path[600];
    snprintf(path, sizeof(path), "%s/synth_oom.png", unit_tmpdir());
    uint8_t rgb[4 * 4 * 3] = {0};
    ok = 0;
    for (int n = 0; n < 1000 && !ok; ++n) {
        g_alloc_left = n;
        vb_set_allocator(&a);
        vb_result r = vb_png_write_rgb8(path, 4, 4, rgb, NULL);
        vb_set_allocator(NULL);
        assert_true(r == VB_OK || r == VB_E_NOMEM);
        ok = r == VB_OK;
    }
    assert_true(ok);
    remove(path);
}

/* ------------------------------------------------------------------ png, run */

static uint8_t* read_file(const char* path, size_t* size)
{
    uint8_t* data;
    assert_int_equal(vb_file_read_all(path, 0, &data, size, NULL), VB_OK);
    return data;
}

static void png_round_trip(void** state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof(path), "%s/synth_test.png", unit_tmpdir());
    uint8_t rgb[5 * 3 * 3];
    for (size_t i = 0; i < sizeof(rgb); ++i)
        rgb[i] = (uint8_t)(i * 37 + 11);
    assert_int_equal(vb_png_write_rgb8(path, 5, 3, rgb, NULL), VB_OK);
    size_t n0, n1;
    uint8_t* a = read_file(path, &n0);
    assert_int_equal(vb_png_write_rgb8(path, 5, 3, rgb, NULL), VB_OK);
    uint8_t* b = read_file(path, &n1);
    assert_int_equal(n0, n1);
    assert_memory_equal(a, b, n0); /* deterministic */
    assert_memory_equal(a, "\x89PNG\r\n\x1a\n", 8);
    for (size_t i = 0; i + 4 <= n0; ++i)
        assert_false(memcmp(a + i, "tIME", 4) == 0);
    vb_free(a);
    vb_free(b);
    png_image img;
    memset(&img, 0, sizeof(img));
    img.version = PNG_IMAGE_VERSION;
    assert_true(png_image_begin_read_from_file(&img, path));
    assert_int_equal(img.width, 5);
    assert_int_equal(img.height, 3);
    img.format = PNG_FORMAT_RGB;
    uint8_t back[sizeof(rgb)];
    assert_true(png_image_finish_read(&img, NULL, back, 0, NULL));
    assert_memory_equal(back, rgb, sizeof(rgb));
    remove(path);
    /* errors: a missing folder is an I/O error, a zero size a usage error */
    vb_error err = {0};
    snprintf(path, sizeof(path), "%s/no/such/dir/x.png", unit_tmpdir());
    assert_int_equal(vb_png_write_rgb8(path, 5, 3, rgb, &err), VB_E_IO);
    assert_true(strstr(err.msg, "x.png") != NULL);
    assert_int_equal(vb_png_write_rgb8(path, 0, 3, rgb, NULL), VB_E_USAGE);
}

static int file_exists(const char* path)
{
    FILE* f = fopen(path, "rb");
    if (f)
        fclose(f);
    return f != NULL;
}

static void run_writes_the_asset(void** state)
{
    (void)state;
    char prefix[600], path[700];
    snprintf(prefix, sizeof(prefix), "%s/synth_torus", unit_tmpdir());
    vb_synth_options o = {.shape = VB_SHAPE_TORUS,
                          .resolution = 24,
                          .mesh_segments = 24,
                          .mirror = 1,
                          .skew = 0.2,
                          .rotate = 1,
                          .generator = "volbake test"};
    vb_synth_report rep;
    vb_error err = {0};
    vb_result r = vb_synth_run(&o, prefix, &rep, &err);
    if (r != VB_OK)
        print_error("vb_synth_run: %s\n", err.msg);
    assert_int_equal(r, VB_OK);
    assert_int_equal(rep.zones, 4);
    const char* suffixes[] = {".vdb", ".gltf", ".bin", "_normal.png"};
    for (int i = 0; i < 4; ++i) {
        snprintf(path, sizeof(path), "%s%s", prefix, suffixes[i]);
        assert_true(file_exists(path));
    }
    size_t n;
    snprintf(path, sizeof(path), "%s.gltf", prefix);
    uint8_t* g = read_file(path, &n);
    char* text = (char*)vb_malloc(n + 1);
    memcpy(text, g, n);
    text[n] = 0;
    assert_non_null(strstr(text, "\"synth_torus_normal.png\""));
    vb_free(text);
    vb_free(g);
    png_image img;
    memset(&img, 0, sizeof(img));
    img.version = PNG_IMAGE_VERSION;
    snprintf(path, sizeof(path), "%s_normal.png", prefix);
    assert_true(png_image_begin_read_from_file(&img, path));
    assert_int_equal(img.width, 64);
    assert_int_equal(img.height, 64);
    png_image_free(&img);
    /* a second run writes the same bytes */
    {
        uint8_t* first[4];
        size_t first_size[4];
        for (int i = 0; i < 4; ++i) {
            snprintf(path, sizeof(path), "%s%s", prefix, suffixes[i]);
            first[i] = read_file(path, &first_size[i]);
        }
        assert_int_equal(vb_synth_run(&o, prefix, NULL, &err), VB_OK);
        for (int i = 0; i < 4; ++i) {
            snprintf(path, sizeof(path), "%s%s", prefix, suffixes[i]);
            uint8_t* again = read_file(path, &n);
            assert_int_equal(n, first_size[i]);
            assert_memory_equal(again, first[i], n);
            vb_free(again);
            vb_free(first[i]);
        }
    }
    /* the files hold exactly what vb_synth_build makes */
    vb_mesh *m0, *m1;
    vb_volume *v0, *v1;
    build(&o, &m0, &v0, NULL);
    snprintf(path, sizeof(path), "%s.vdb", prefix);
    assert_int_equal(vb_vdb_read_veuv(path, &v1, NULL, &err), VB_OK);
    assert_memory_equal(vb_volume_transform(v0), vb_volume_transform(v1), sizeof(vb_affine));
    vb_volume_stats s0, s1;
    vb_volume_compute_stats(v0, &s0);
    vb_volume_compute_stats(v1, &s1);
    assert_int_equal(s0.present, s1.present);
    assert_int_equal(s1.zones, 4);
    for (size_t bi = 0; bi < vb_volume_brick_count(v0); ++bi) {
        const vb_brick* b = vb_volume_brick_const(v0, bi);
        for (int sl = 0; sl < VB_BRICK_TEXELS; ++sl) {
            float u, v;
            int32_t z = vb_volume_get(v1, b->origin[0] + (sl & 7), b->origin[1] + ((sl >> 3) & 7),
                                      b->origin[2] + (sl >> 6), &u, &v);
            assert_int_equal(z, b->zone[sl]);
            if (z)
                assert_true(u == b->u[sl] && v == b->v[sl]);
        }
    }
    vb_mesh_read_options mo = {.want_texcoords = 1, .want_tangents = 1};
    vb_mesh_info mi;
    snprintf(path, sizeof(path), "%s.gltf", prefix);
    assert_int_equal(vb_mesh_read(path, &mo, &m1, &mi, &err), VB_OK);
    assert_int_equal(mi.primitives_selected, 1);
    assert_int_equal(m1->vertex_count, m0->vertex_count);
    assert_int_equal(m1->triangle_count, m0->triangle_count);
    assert_memory_equal(m1->positions, m0->positions, 3 * m0->vertex_count * sizeof(float));
    assert_memory_equal(m1->normals, m0->normals, 3 * m0->vertex_count * sizeof(float));
    assert_memory_equal(m1->texcoords, m0->texcoords, 2 * m0->vertex_count * sizeof(float));
    assert_memory_equal(m1->tangents, m0->tangents, 4 * m0->vertex_count * sizeof(float));
    assert_memory_equal(m1->indices, m0->indices, 3 * m0->triangle_count * sizeof(uint32_t));
    vb_mesh_free(m0);
    vb_mesh_free(m1);
    vb_volume_free(v0);
    vb_volume_free(v1);
    for (int i = 0; i < 4; ++i) {
        snprintf(path, sizeof(path), "%s%s", prefix, suffixes[i]);
        remove(path);
    }
    /* a failed run leaves nothing behind */
    snprintf(prefix, sizeof(prefix), "%s/no/such/dir/t", unit_tmpdir());
    vb_error err2 = {0};
    assert_int_equal(vb_synth_run(&o, prefix, NULL, &err2), VB_E_IO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(mesh_tangent_frame),    cmocka_unit_test(mesh_tangent_is_dpdu),
        cmocka_unit_test(mesh_handedness),       cmocka_unit_test(mesh_is_watertight),
        cmocka_unit_test(zone_counts),           cmocka_unit_test(texel_uv_is_closest_point),
        cmocka_unit_test(texel_gradients),       cmocka_unit_test(skew_changes_gradient_not_tangent),
        cmocka_unit_test(rotated_transform),     cmocka_unit_test(deterministic),
        cmocka_unit_test(texels_follow_surface), cmocka_unit_test(exact_at_vertices),
        cmocka_unit_test(shape_names),           cmocka_unit_test(bad_options),
        cmocka_unit_test(out_of_memory),         cmocka_unit_test(png_round_trip),
        cmocka_unit_test(run_writes_the_asset),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
