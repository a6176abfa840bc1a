/* This file is part of volbake; see vb.h for version/license details */
/* The float tangents of RT_L lanes of a brick (SPEC §4, issue 13): bake_row_fast's
 * operations in its order, as masks and blends, over one vector type.  Included only by
 * src/core/tangent.c, twice:
 *   RT_L 8:  one x-row (the baseline, AVX2 and AVX-512 variants);
 *   RT_L 16: the rows y and y+1 of one z (the AVX-512 variant's one-zone bricks:
 *            uniform_rows), 16 consecutive slots from s0;
 * with RT_VF / RT_VI the vector types, RT(name) the names, and
 *   RT_EDGE(f, field): the -x (f 0) or +x (f 1) neighbours' texels next to each row, in
 *                      lane 0 (lanes 0 and 8 for 16);
 *   RT_SHIFT_UP(v, e) / RT_SHIFT_DOWN(v, e): each row's lanes shifted by one, e's in;
 *   RT_LOAD_ROWS(var, p, q): var from the row at p (and for 16 the row at q);
 *   RT_LANE_BITS(m): the lanes of a mask as bits;
 *   RT_TRANSPOSE(t0, t1, t2, w, pair): the RT_L texels' (t, w), 4 floats each in slot
 *                      order, as four vectors of RT_L floats.
 * Every lane's operations are those of its texel in bake_row_fast (IEEE add, mul, div and
 * sqrt round the same in every lane and vector width), so each lane's bits are the scalar
 * reference's: tests/unit/test_tangent.c kernels_bit_identical runs each variant.
 *
 * rn: each row's -y, +y, -z, +z rows (row_neighbours), RT_L / 8 of them.  The lanes kept
 * (returned) are those of `inner` (as a vector mask, or NULL: the bits `lanes`, and the
 * brick is all active) whose float tests hold; the others are zeros, or with a NULL inner
 * any value (uniform_rows: the double path writes every lane it does not keep). */
static inline __attribute__((always_inline)) RT_ATTR unsigned
RT(row_tangents)(const bake_ctx* ctx, const vb_brick* b, const vb_brick* const nb[6], int s0, const row_nb rn[RT_L / 8],
                 const RT_VI* inner, unsigned lanes, RT_VF pair[4], row_counts* n)
{
    const float* G = ctx->grad_f;
    const int gradu = ctx->opt->tangent == VB_TANGENT_GRADU;
    const int ortho = ctx->opt->orthogonalize != VB_ORTHO_OFF;
    const int top_left = ctx->opt->uv_origin == VB_UV_TOP_LEFT;
    /* gradu: the dP/du combination with (1, 0), as bake_row_fast does */
    const float ka = 1.0f, kb = 0.0f;
    const RT_VI zero_i = {0};
    const RT_VF zf = {0};
    /* central differences (SPEC §4), then g = A^-T d; x +- 1: the row shifted by a lane,
     * the neighbour's texel shifted in (in registers: a store and a wider load from it
     * would stall the load) */
    RT_VF du0, du1, du2, dv0, dv1, dv2, fp, fm, fc, fe;
    LOADV(fc, &b->u[s0]);
    fe = RT_EDGE(0, u);
    fm = RT_SHIFT_UP(fc, fe);
    fe = RT_EDGE(1, u);
    fp = RT_SHIFT_DOWN(fc, fe);
    du0 = (fp - fm) * 0.5f;
    LOADV(fc, &b->v[s0]);
    fe = RT_EDGE(0, v);
    fm = RT_SHIFT_UP(fc, fe);
    fe = RT_EDGE(1, v);
    fp = RT_SHIFT_DOWN(fc, fe);
    dv0 = (fp - fm) * 0.5f;
    /* the -y, +y, -z, +z rows (k 0..3) of each row */
#define RT_LOAD_NB(var, k, field)                                                                                      \
    RT_LOAD_ROWS(var, &rn[0].src[k]->field[rn[0].slot[k]], &rn[RT_L / 16].src[k]->field[rn[RT_L / 16].slot[k]])
    RT_LOAD_NB(fp, 1, u);
    RT_LOAD_NB(fm, 0, u);
    du1 = (fp - fm) * 0.5f;
    RT_LOAD_NB(fp, 3, u);
    RT_LOAD_NB(fm, 2, u);
    du2 = (fp - fm) * 0.5f;
    RT_LOAD_NB(fp, 1, v);
    RT_LOAD_NB(fm, 0, v);
    dv1 = (fp - fm) * 0.5f;
    RT_LOAD_NB(fp, 3, v);
    RT_LOAD_NB(fm, 2, v);
    dv2 = (fp - fm) * 0.5f;
#undef RT_LOAD_NB
    RT_VF gu0 = G[0] * du0 + G[1] * du1 + G[2] * du2;
    RT_VF gu1 = G[3] * du0 + G[4] * du1 + G[5] * du2;
    RT_VF gu2 = G[6] * du0 + G[7] * du1 + G[8] * du2;
    RT_VF gv0 = G[0] * dv0 + G[1] * dv1 + G[2] * dv2;
    RT_VF gv1 = G[3] * dv0 + G[4] * dv1 + G[5] * dv2;
    RT_VF gv2 = G[6] * dv0 + G[7] * dv1 + G[8] * dv2;

    RT_VF guu = gu0 * gu0 + gu1 * gu1 + gu2 * gu2;
    RT_VF gvv = gv0 * gv0 + gv1 * gv1 + gv2 * gv2;
    RT_VF guv = gu0 * gv0 + gu1 * gv1 + gu2 * gv2;
    RT_VF t0, t1, t2;
    RT_VI ok = (guu > 1e-30f) & (guu < 1e30f) & (gvv < 1e30f);
    if (gradu) {
        t0 = ka * gu0 - kb * gv0;
        t1 = ka * gu1 - kb * gv1;
        t2 = ka * gu2 - kb * gv2;
    } else {
        RT_VF det = guu * gvv - guv * guv;
        t0 = gvv * gu0 - guv * gv0;
        t1 = gvv * gu1 - guv * gv1;
        t2 = gvv * gu2 - guv * gv2;
        /* vb__tm_dpdu_defined_f with the margin */
        ok &= (gvv > 1e-30f) & (det > VB_TM_FAST_MARGIN * (float)VB_TM_DPDU_PARALLEL_SIN2 * guu * gvv);
    }
    RT_VF tt = t0 * t0 + t1 * t1 + t2 * t2;
    RT_VF w = zf + 1.0f;
    RT_VI has = zero_i;
    float nrow[3 * RT_L];
    /* (0,0,0) off the active set; an all-active brick's normals are in slot order */
    const float* nr = !b->normal ? NULL : inner ? vb_brick_row_normals(b, s0, nrow) : b->normal + 3 * s0;
    if (nr) {
        RT_VF n0, n1, n2;
        for (int i = 0; i < RT_L; ++i)
            n0[i] = nr[3 * i], n1[i] = nr[3 * i + 1], n2[i] = nr[3 * i + 2];
        RT_VI nz = (n0 == 0.0f) & (n1 == 0.0f) & (n2 == 0.0f);
        has = ~nz;
        if (ortho) {
            /* vb__tm_unit_or_none_f: other lanes go to the double path */
            RT_VF nn = n0 * n0 + n1 * n1 + n2 * n2;
            RT_VF dn = (RT_VF)((RT_VI)(nn - 1.0f) & 0x7fffffff);
            ok &= (dn <= (float)VB_TM_UNIT_TOL) | nz;
            /* vb__tm_orthogonalize_f, vb__tm_ortho_defined_f */
            RT_VF tn = t0 * n0 + t1 * n1 + t2 * n2;
            RT_VF o0 = t0 - tn * n0, o1 = t1 - tn * n1, o2 = t2 - tn * n2;
            RT_VF to = o0 * o0 + o1 * o1 + o2 * o2;
            ok &= nz | (to > VB_TM_FAST_MARGIN * (float)VB_TM_ORTHO_PARALLEL_SIN2 * tt);
            t0 = RT_BLEND(has, o0, t0), t1 = RT_BLEND(has, o1, t1), t2 = RT_BLEND(has, o2, t2);
            tt = RT_BLEND(has, to, tt);
        }
        /* vb__tm_handedness_f: sign(dot(cross(n, t), g_v)), turned for top-left */
        RT_VF c0 = n1 * t2 - n2 * t1, c1 = n2 * t0 - n0 * t2, c2 = n0 * t1 - n1 * t0;
        RT_VF sd = c0 * gv0 + c1 * gv1 + c2 * gv2;
        if (top_left)
            sd = -sd;
        RT_VI neg = has & (sd < 0.0f);
        w = RT_BLEND(neg, -w, w);
    }
    ok &= (tt > 1e-30f) & (tt < 1e30f);
    RT_VF len;
    for (int i = 0; i < RT_L; ++i)
        len[i] = sqrtf(tt[i]); /* -fno-math-errno: the correctly rounded instruction */
    RT_VF inv = 1.0f / len;
    /* no inner: the lanes' test is a bit mask, no vector of it (uniform_rows) */
    RT_VI km = inner ? ok & *inner : ok;
    unsigned keep = RT_LANE_BITS(km) & lanes;
    t0 = RT_BLEND(km, t0 * inv, zf);
    t1 = RT_BLEND(km, t1 * inv, zf);
    t2 = RT_BLEND(km, t2 * inv, zf);
    w = RT_BLEND(km, w, zf);
    RT_TRANSPOSE(t0, t1, t2, w, pair);
    n->baked += (uint64_t)__builtin_popcount(keep);
    if (b->normal) { /* without one w is +1 */
        RT_VI wneg = w < 0.0f;
        n->negative += (uint64_t)__builtin_popcount(keep & RT_LANE_BITS(wneg));
        if (ortho)
            n->orthogonalized += (uint64_t)__builtin_popcount(keep & RT_LANE_BITS(has));
    }
    return keep;
}

/* The parameters are the includer's, one set per include: undone here, in one place. */
#undef RT_L
#undef RT_ATTR
#undef RT_VF
#undef RT_VI
#undef RT
#undef RT_EDGE
#undef RT_LOAD_ROWS
#undef RT_SHIFT_UP
#undef RT_SHIFT_DOWN
#undef RT_LANE_BITS
#undef RT_BLEND
#undef RT_TRANSPOSE
