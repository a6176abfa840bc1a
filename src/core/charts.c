/* This file is part of volbake; see vb.h for version/license details */
/* UV charts of a mesh (the zones of `volbake encode`, issue 4):
 *   two triangles are in one chart when they share an edge whose two ends have the same
 *   position and the same uv on both sides (a uv seam starts a new chart) and their uv
 *   windings agree (a mirror line, where both sides share the uvs but one is flipped,
 *   starts a new chart too).
 * Positions are compared exactly (bit patterns of the floats, with -0 == +0): exporters write
 * the copies of a seam vertex from one position, and a tolerance there would join separate
 * geometry across thin gaps.  Uvs are welded within a tolerance (issue 14, `encode
 * --uv-weld`): exporters write the two copies of a vertex on a seam that is no seam with uvs
 * 1e-4..2e-3 apart (texture padding, float noise), which exact equality reads as a cut.  A
 * weld cluster takes its members' mean uv, so the encoded uv field is continuous there.
 * A chart can also meet itself across a seam (a cylinder or torus unwrapped into one
 * rectangle): the smallest uv jump across such a seam is recorded, so that encode can
 * split the chart where a zone would otherwise span the jump. */
#include "vb_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct weld_ctx {
    const float* pos;
    const float* uv; /* NULL: weld by position only */
} weld_ctx;

/* qsort has no context argument: the sort's context is per thread, since two threads (two
 * jobs of a batch, a library caller's threads) may build charts at once. */
static _Thread_local weld_ctx g_weld;

static int cmp_float(float a, float b) { return a < b ? -1 : (a > b ? 1 : 0); }

static int memcmp_pos(const vb_mesh* m, uint32_t a, uint32_t b)
{
    for (int k = 0; k < 3; ++k)
        if (m->positions[3 * (size_t)a + k] != m->positions[3 * (size_t)b + k])
            return 1;
    return 0;
}

static int cmp_vertex(const void* pa, const void* pb)
{
    const uint32_t a = *(const uint32_t*)pa, b = *(const uint32_t*)pb;
    for (int k = 0; k < 3; ++k) {
        int c = cmp_float(g_weld.pos[3 * (size_t)a + k], g_weld.pos[3 * (size_t)b + k]);
        if (c)
            return c;
    }
    if (g_weld.uv)
        for (int k = 0; k < 2; ++k) {
            int c = cmp_float(g_weld.uv[2 * (size_t)a + k], g_weld.uv[2 * (size_t)b + k]);
            if (c)
                return c;
        }
    return a < b ? -1 : (a > b ? 1 : 0);
}

/* A weld cluster is compared with at most this many open clusters at one position: the
 * copies of a seam vertex are a handful; a hostile fan of thousands of uvs at one point
 * then costs linear time (the extra copies open clusters of their own). */
#define MAX_OPEN_CLUSTERS 64

/* weld[v] = the smallest vertex index of v's cluster: the vertices at v's position whose uv
 * is within tol (L-inf) of the cluster's first uv (in u, v order); uv_out[v] = the cluster's
 * mean uv.  tol 0: the same uv exactly.  Returns 0 when out of memory. */
static int weld_uv_tolerant(const vb_mesh* m, double tol, uint32_t* weld, float* uv_out, uint64_t* moved)
{
    size_t n = m->vertex_count;
    uint32_t* order = vb_malloc((n ? n : 1) * sizeof(uint32_t));
    uint32_t* cl_first = vb_malloc((n ? n : 1) * sizeof(uint32_t)); /* per cluster: first member (sorted) */
    uint32_t* cl_min = vb_malloc((n ? n : 1) * sizeof(uint32_t));   /* per cluster: smallest index */
    uint32_t* member = vb_malloc((n ? n : 1) * sizeof(uint32_t));   /* per vertex: its cluster */
    double* sum = vb_calloc(n ? 3 * n : 3, sizeof(double));         /* per cluster: u, v, count */
    int ok = order && cl_first && cl_min && member && sum;
    if (ok) {
        for (size_t i = 0; i < n; ++i)
            order[i] = (uint32_t)i;
        g_weld.pos = m->positions;
        g_weld.uv = m->texcoords;
        qsort(order, n, sizeof(uint32_t), cmp_vertex);
        const float* uv = m->texcoords;
        size_t clusters = 0;
        for (size_t i = 0; i < n;) {
            size_t j = i + 1; /* [i, j): one position, sorted by u then v */
            while (j < n && !memcmp_pos(m, order[i], order[j]))
                ++j;
            size_t open = clusters; /* the clusters of this position start here */
            for (size_t k = i; k < j; ++k) {
                uint32_t v = order[k];
                /* clusters are opened in u order: one whose first u is below u - tol is closed */
                while (open < clusters && uv[2 * (size_t)cl_first[open]] < uv[2 * (size_t)v] - tol)
                    ++open;
                size_t found = SIZE_MAX;
                for (size_t c = open; c < clusters && c < open + MAX_OPEN_CLUSTERS; ++c) {
                    uint32_t f = cl_first[c];
                    if (fabs((double)uv[2 * (size_t)f] - uv[2 * (size_t)v]) <= tol &&
                        fabs((double)uv[2 * (size_t)f + 1] - uv[2 * (size_t)v + 1]) <= tol) {
                        found = c;
                        break;
                    }
                }
                if (found == SIZE_MAX) {
                    found = clusters++;
                    cl_first[found] = v;
                    cl_min[found] = v;
                }
                member[v] = (uint32_t)found;
                if (v < cl_min[found])
                    cl_min[found] = v;
                sum[3 * found] += uv[2 * (size_t)v];
                sum[3 * found + 1] += uv[2 * (size_t)v + 1];
                sum[3 * found + 2] += 1.0;
            }
            i = j;
        }
        *moved = 0;
        for (size_t v = 0; v < n; ++v) {
            size_t c = member[v];
            weld[v] = cl_min[c];
            float mu = (float)(sum[3 * c] / sum[3 * c + 2]), mv = (float)(sum[3 * c + 1] / sum[3 * c + 2]);
            if (sum[3 * c + 2] == 1.0)
                mu = uv[2 * v], mv = uv[2 * v + 1]; /* alone: exactly its own uv */
            *moved += mu != uv[2 * v] || mv != uv[2 * v + 1];
            uv_out[2 * v] = mu;
            uv_out[2 * v + 1] = mv;
        }
    }
    vb_free(order);
    vb_free(cl_first);
    vb_free(cl_min);
    vb_free(member);
    vb_free(sum);
    return ok;
}

/* weld[v] = the smallest vertex index with the same key (position, and uv if given). */
static int weld_vertices(const vb_mesh* m, const float* uv, uint32_t* weld)
{
    size_t n = m->vertex_count;
    uint32_t* order = vb_malloc((n ? n : 1) * sizeof(uint32_t));
    if (!order)
        return 0;
    for (size_t i = 0; i < n; ++i)
        order[i] = (uint32_t)i;
    g_weld.pos = m->positions;
    g_weld.uv = uv;
    qsort(order, n, sizeof(uint32_t), cmp_vertex);
    for (size_t i = 0; i < n; ++i) {
        if (i > 0) {
            uint32_t a = order[i - 1], b = order[i];
            int same = 1;
            for (int k = 0; k < 3 && same; ++k)
                same = m->positions[3 * (size_t)a + k] == m->positions[3 * (size_t)b + k];
            for (int k = 0; uv && k < 2 && same; ++k)
                same = uv[2 * (size_t)a + k] == uv[2 * (size_t)b + k];
            if (same) {
                weld[b] = weld[a]; /* a sorts first among equals: the smallest index */
                continue;
            }
        }
        weld[order[i]] = order[i];
    }
    vb_free(order);
    return 1;
}

typedef struct edge {
    uint32_t a, b; /* welded vertex ids, a < b */
    uint32_t tri;
    uint8_t corner; /* the edge runs from corner to corner+1 (mod 3) */
} edge;

static int cmp_edge(const void* pa, const void* pb)
{
    const edge *x = pa, *y = pb;
    if (x->a != y->a)
        return x->a < y->a ? -1 : 1;
    if (x->b != y->b)
        return x->b < y->b ? -1 : 1;
    return x->tri < y->tri ? -1 : (x->tri > y->tri ? 1 : 0);
}

static edge* collect_edges(const vb_mesh* m, const uint8_t* use, const uint32_t* weld, size_t* count)
{
    edge* e = vb_malloc((3 * m->triangle_count + 1) * sizeof(edge));
    if (!e)
        return NULL;
    size_t n = 0;
    for (size_t t = 0; t < m->triangle_count; ++t) {
        if (use && !use[t])
            continue;
        for (int c = 0; c < 3; ++c) {
            uint32_t p = weld[m->indices[3 * t + c]], q = weld[m->indices[3 * t + (c + 1) % 3]];
            if (p == q)
                continue; /* a collapsed edge joins nothing */
            e[n].a = p < q ? p : q;
            e[n].b = p < q ? q : p;
            e[n].tri = (uint32_t)t;
            e[n].corner = (uint8_t)c;
            ++n;
        }
    }
    qsort(e, n, sizeof(edge), cmp_edge);
    *count = n;
    return e;
}

static uint32_t find_root(uint32_t* parent, uint32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static void unite(uint32_t* parent, uint32_t a, uint32_t b)
{
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a != b) /* the smaller index becomes the root: deterministic */
        parent[a < b ? b : a] = a < b ? a : b;
}

double vb_triangle_uv_area2(const vb_mesh* m, size_t t)
{
    const float* uv = m->texcoords;
    const uint32_t* ix = &m->indices[3 * t];
    double e1u = (double)uv[2 * ix[1]] - uv[2 * ix[0]], e1v = (double)uv[2 * ix[1] + 1] - uv[2 * ix[0] + 1];
    double e2u = (double)uv[2 * ix[2]] - uv[2 * ix[0]], e2v = (double)uv[2 * ix[2] + 1] - uv[2 * ix[0] + 1];
    return e1u * e2v - e1v * e2u;
}

static double uv_area2(const float* uv, const vb_mesh* m, size_t t)
{
    const uint32_t* ix = &m->indices[3 * t];
    double e1u = (double)uv[2 * ix[1]] - uv[2 * ix[0]], e1v = (double)uv[2 * ix[1] + 1] - uv[2 * ix[0] + 1];
    double e2u = (double)uv[2 * ix[2]] - uv[2 * ix[0]], e2v = (double)uv[2 * ix[2] + 1] - uv[2 * ix[0] + 1];
    return e1u * e2v - e1v * e2u;
}

static double world_area(const vb_mesh* m, size_t t)
{
    const uint32_t* ix = &m->indices[3 * t];
    double e0[3], e1[3];
    for (int k = 0; k < 3; ++k) {
        e0[k] = (double)m->positions[3 * (size_t)ix[1] + k] - m->positions[3 * (size_t)ix[0] + k];
        e1[k] = (double)m->positions[3 * (size_t)ix[2] + k] - m->positions[3 * (size_t)ix[0] + k];
    }
    double n0 = e0[1] * e1[2] - e0[2] * e1[1], n1 = e0[2] * e1[0] - e0[0] * e1[2], n2 = e0[0] * e1[1] - e0[1] * e1[0];
    return 0.5 * sqrt(n0 * n0 + n1 * n1 + n2 * n2);
}

static int sign_of(double x) { return x > 0.0 ? 1 : (x < 0.0 ? -1 : 0); }

/* The uv difference between two triangles at the end of the edge they share by position
 * where it is smallest (L-inf), as (|du|, |dv|). */
static void seam_jump(const vb_mesh* m, const float* uvw, const edge* x, const edge* y, double jump[2],
                      struct vb_chart_seam* seam)
{
    jump[0] = jump[1] = INFINITY;
    double a[2][2], b[2][2]; /* per end: x's uv, y's uv */
    int ends = 0;
    for (int end = 0; end < 2; ++end) {
        uint32_t vx = m->indices[3 * x->tri + (x->corner + end) % 3];
        const float* px = &m->positions[3 * (size_t)vx];
        /* the vertex of y at the same position */
        for (int c = 0; c < 3; ++c) {
            uint32_t vy = m->indices[3 * y->tri + c];
            const float* py = &m->positions[3 * (size_t)vy];
            if (px[0] == py[0] && px[1] == py[1] && px[2] == py[2]) {
                double du = fabs((double)uvw[2 * vx] - uvw[2 * vy]);
                double dv = fabs((double)uvw[2 * vx + 1] - uvw[2 * vy + 1]);
                if (fmax(du, dv) < fmax(jump[0], jump[1]))
                    jump[0] = du, jump[1] = dv;
                for (int k = 0; k < 2; ++k)
                    a[ends][k] = uvw[2 * vx + k], b[ends][k] = uvw[2 * vy + k];
                ++ends;
                break;
            }
        }
    }
    /* the interval a cut must fall in: between the two sides along the axis, at the end
     * with the smaller jump; where the same side is the lower one at both ends, at both
     * (the intersection), unless that is empty (a twisted seam) */
    int axis = jump[1] > jump[0];
    seam->axis = (uint8_t)axis;
    seam->jump = fmax(jump[0], jump[1]);
    seam->lo = seam->hi = 0.0;
    if (ends == 0)
        return;
    int small = ends == 2 && fmax(fabs(a[1][0] - b[1][0]), fabs(a[1][1] - b[1][1])) <
                                 fmax(fabs(a[0][0] - b[0][0]), fabs(a[0][1] - b[0][1]));
    seam->lo = fmin(a[small][axis], b[small][axis]);
    seam->hi = fmax(a[small][axis], b[small][axis]);
    if (ends == 2 && (a[0][axis] < b[0][axis]) == (a[1][axis] < b[1][axis])) {
        double lo = fmax(fmin(a[0][axis], b[0][axis]), fmin(a[1][axis], b[1][axis]));
        double hi = fmin(fmax(a[0][axis], b[0][axis]), fmax(a[1][axis], b[1][axis]));
        if (lo < hi)
            seam->lo = lo, seam->hi = hi;
    }
}

vb_result vb_mesh_charts(const vb_mesh* m, const uint8_t* use, vb_charts* out, vb_error* err)
{
    return vb_mesh_charts_welded(m, use, 0.0, out, err);
}

/* Self-seam edge pairs looked at per shared edge: the copies of one edge are two or a few;
 * a hostile edge shared by thousands of triangles with other uvs is then linear. */
#define MAX_SEAM_ENTRIES 16

vb_result vb_mesh_charts_welded(const vb_mesh* m, const uint8_t* use, double uv_weld, vb_charts* out, vb_error* err)
{
    memset(out, 0, sizeof(*out));
    if (!m->texcoords)
        return vb_error_set(err, VB_E_INPUT, "mesh has no texture coordinates");
    if (m->triangle_count >= UINT32_MAX || m->vertex_count >= UINT32_MAX)
        return vb_error_set(err, VB_E_LIMIT, "mesh: more than 2^32 triangles or vertices");
    const size_t nt = m->triangle_count, nv = m->vertex_count;
    uint32_t* weld = vb_malloc((nv ? nv : 1) * sizeof(uint32_t));
    uint32_t* parent = vb_malloc((nt ? nt : 1) * sizeof(uint32_t));
    int8_t* winding = vb_malloc(nt ? nt : 1);
    out->triangle_chart = vb_malloc((nt ? nt : 1) * sizeof(uint32_t));
    edge* e = NULL;
    size_t ne = 0;
    vb_result rc = VB_OK;
    out->uv = vb_malloc((nv ? 2 * nv : 2) * sizeof(float));
    if (!weld || !parent || !winding || !out->triangle_chart || !out->uv ||
        !weld_uv_tolerant(m, uv_weld > 0.0 ? uv_weld : 0.0, weld, out->uv, &out->uv_welded) ||
        !(e = collect_edges(m, use, weld, &ne))) {
        rc = vb_error_set(err, VB_E_NOMEM, "charts: out of memory");
        goto done;
    }
    for (size_t t = 0; t < nt; ++t) {
        parent[t] = (uint32_t)t;
        winding[t] = (int8_t)sign_of(uv_area2(out->uv, m, t));
    }
    /* union across edges shared by position and uv, unless the windings disagree */
    for (size_t i = 0; i < ne;) {
        size_t j = i + 1;
        while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b)
            ++j;
        /* the pairwise rule (unite unless the windings are opposite) in one pass per edge: a
         * representative per winding; a winding-0 triangle joins both (issue 10 item 13: an
         * edge that many coincident or fin triangles share made the pairwise loop quadratic) */
        uint32_t rep[3] = {UINT32_MAX, UINT32_MAX, UINT32_MAX}; /* winding -1, 0, +1 */
        for (size_t x = i; x < j; ++x) {
            int w = winding[e[x].tri] + 1;
            if (rep[w] == UINT32_MAX)
                rep[w] = e[x].tri;
            else
                unite(parent, rep[w], e[x].tri);
        }
        if (rep[1] != UINT32_MAX) {
            if (rep[0] != UINT32_MAX)
                unite(parent, rep[1], rep[0]);
            if (rep[2] != UINT32_MAX)
                unite(parent, rep[1], rep[2]);
        }
        i = j;
    }
    /* number the charts by their first triangle */
    uint32_t count = 0;
    for (size_t t = 0; t < nt; ++t) {
        if (use && !use[t]) {
            out->triangle_chart[t] = VB_CHART_NONE;
            continue;
        }
        uint32_t r = find_root(parent, (uint32_t)t);
        if (r == t)
            parent[t] = (uint32_t)t, out->triangle_chart[t] = count++;
        else
            out->triangle_chart[t] = out->triangle_chart[r];
    }
    out->count = count;
    out->triangles = vb_calloc(count ? count : 1, sizeof(uint32_t));
    out->mirrored = vb_calloc(count ? count : 1, 1);
    out->self_seam_jump = vb_malloc((count ? 2 * (size_t)count : 2) * sizeof(double));
    double* uv_area = vb_calloc(count ? count : 1, sizeof(double));
    out->area = vb_calloc(count ? 2 * (size_t)count : 2, sizeof(double));
    if (!out->triangles || !out->mirrored || !out->self_seam_jump || !uv_area || !out->area) {
        vb_free(uv_area);
        rc = vb_error_set(err, VB_E_NOMEM, "charts: out of memory");
        goto done;
    }
    for (uint32_t c = 0; c < 2 * count; ++c)
        out->self_seam_jump[c] = INFINITY;
    for (size_t t = 0; t < nt; ++t) {
        uint32_t c = out->triangle_chart[t];
        if (c == VB_CHART_NONE)
            continue;
        out->triangles[c]++;
        double a2 = uv_area2(out->uv, m, t);
        uv_area[c] += a2;
        out->area[2 * c] += world_area(m, t);
        out->area[2 * c + 1] += 0.5 * fabs(a2);
    }
    /* glTF's uv origin is top-left (v down): a chart whose uv winding agrees with its
     * geometric winding is mirrored, w = -1 (SPEC §4) */
    for (uint32_t c = 0; c < count; ++c)
        out->mirrored[c] = uv_area[c] > 0.0;
    vb_free(uv_area);

    /* seams where a chart meets itself: edges shared by position only */
    vb_free(e);
    e = NULL;
    if (!weld_vertices(m, NULL, weld) || !(e = collect_edges(m, use, weld, &ne))) {
        rc = vb_error_set(err, VB_E_NOMEM, "charts: out of memory");
        goto done;
    }
    size_t seam_cap = 0;
    for (size_t i = 0; i < ne;) {
        size_t j = i + 1;
        while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b)
            ++j;
        size_t last = j - i > MAX_SEAM_ENTRIES ? i + MAX_SEAM_ENTRIES : j;
        for (size_t x = i; x < last; ++x)
            for (size_t y = x + 1; y < last; ++y) {
                uint32_t c = out->triangle_chart[e[x].tri];
                if (c != out->triangle_chart[e[y].tri])
                    continue;
                double jump[2];
                struct vb_chart_seam seam;
                seam_jump(m, out->uv, &e[x], &e[y], jump, &seam);
                int axis = seam.axis;    /* cutting along the larger difference separates the sides */
                if (!(jump[axis] > 0.0)) /* 0: the same uvs (an interior edge or a fold), no jump */
                    continue;
                out->self_seam_jump[2 * c + axis] = fmin(out->self_seam_jump[2 * c + axis], jump[axis]);
                if (out->seam_count == seam_cap) {
                    size_t cap = seam_cap ? 2 * seam_cap : 64;
                    struct vb_chart_seam* grown =
                        vb_realloc(out->seams, seam_cap * sizeof(*grown), cap * sizeof(*grown));
                    if (!grown) {
                        rc = vb_error_set(err, VB_E_NOMEM, "charts: out of memory");
                        goto done;
                    }
                    out->seams = grown;
                    seam_cap = cap;
                }
                seam.chart = c;
                out->seams[out->seam_count++] = seam;
            }
        i = j;
    }
done:
    vb_free(e);
    vb_free(weld);
    vb_free(parent);
    vb_free(winding);
    if (rc != VB_OK)
        vb_charts_free(out);
    return rc;
}

void vb_charts_free(vb_charts* c)
{
    if (!c)
        return;
    vb_free(c->triangle_chart);
    vb_free(c->triangles);
    vb_free(c->mirrored);
    vb_free(c->self_seam_jump);
    vb_free(c->uv);
    vb_free(c->area);
    vb_free(c->seams);
    memset(c, 0, sizeof(*c));
}
