/* This file is part of volbake; see vb.h for version/license details */
/* Triangles binned to bricks (the active set's normal candidates and the seam sides'
 * nearest-triangle search): one growable list of triangle indices a brick, in mesh order. */
#include "vb_internal.h"

int vb__tri_bins_init(vb_tri_bins* bn, size_t bricks)
{
    bn->bricks = bricks;
    bn->tri = (uint32_t**)vb_calloc(bricks + 1, sizeof(uint32_t*));
    bn->count = (uint32_t*)vb_calloc(bricks + 1, sizeof(uint32_t));
    bn->cap = (uint32_t*)vb_calloc(bricks + 1, sizeof(uint32_t));
    return bn->tri && bn->count && bn->cap;
}

int vb__tri_bins_add(vb_tri_bins* bn, size_t bi, uint32_t tri)
{
    if (bn->count[bi] && bn->tri[bi][bn->count[bi] - 1] == tri)
        return 1; /* triangles arrive in mesh order: a repeat is the last one */
    if (bn->count[bi] == bn->cap[bi]) {
        uint32_t cap = bn->cap[bi] ? 2 * bn->cap[bi] : 16;
        uint32_t* t = (uint32_t*)vb_realloc(bn->tri[bi], bn->cap[bi] * sizeof(uint32_t), cap * sizeof(uint32_t));
        if (!t)
            return 0;
        bn->tri[bi] = t;
        bn->cap[bi] = cap;
    }
    bn->tri[bi][bn->count[bi]++] = tri;
    return 1;
}

void vb__tri_bins_free(vb_tri_bins* bn)
{
    if (bn->tri)
        for (size_t i = 0; i < bn->bricks; ++i)
            vb_free(bn->tri[i]);
    vb_free(bn->tri);
    vb_free(bn->count);
    vb_free(bn->cap);
    bn->tri = NULL;
    bn->count = bn->cap = NULL;
}
