/* This file is part of volbake; see vb.h for version/license details */
/* The seam side of baked texels (src/core/border.c; issue 14, README "Near chart borders"). */
#ifndef VB_BORDER_H
#define VB_BORDER_H

#include "../vb.h"

/* side is clamped to [0, VB_SIDE_MAX] texels; w's magnitude is 0.5 + 0.5 * side / VB_SIDE_MAX */
#define VB_SIDE_MAX 2
/* height is clamped to [-VB_HEIGHT_MAX, VB_HEIGHT_MAX] texels */
#define VB_HEIGHT_MAX 2.0
#define VB_HEIGHT_BITS 5

/* How many texel slots vb_border_sides fills: VB_BRICK_TEXELS a brick, up to the last brick
 * with an active texel (vb__volume_sort_active_first puts those first); the slots past it
 * hold no active texel (their side would be VB_SIDE_MAX, their height 0). */
size_t vb_border_slots(vb_volume* vol);

/* Per texel slot (vb_border_slots of them, in brick order) of every active present texel:
 * its distance in texels from the border of its own chart (VB_SIDE_MAX when no other chart
 * is near, 0 when its own chart has no triangle near).  Needs the active set's mesh and
 * the baked tangents (vb_tangents_bake's layout): zones whose tangents the fetch groups
 * together are one chart here. */
vb_result vb_border_sides(vb_volume* vol, const vb_mesh* mesh, const float* tangents, int all_primitives, int threads,
                          float* side, float* height, vb_error* err);

/* The magnitude of w that carries side: in [0.5, 1], 1 = VB_SIDE_MAX or more. */
float vb_side_to_w_magnitude(float side);

/* rgba16f / rgba32f: side and height in one magnitude of w, exact in a half:
 * |w| = 0.5 + (16 * sc + hc) / 2048, sc = round(32 * side) in 0..63 (63 = far),
 * hc = round((height + VB_HEIGHT_MAX) * 15 / (2 * VB_HEIGHT_MAX)) in 0..15. */
float vb_side_height_to_w_magnitude(float side, float height);

#endif
