// brixel_views.hlsli - debug views of Brixel's field for your own HLSL shader: what a traced ray hit,
// shown as a colour (and as the value the colour stands for, for tests and tools).
//
// Usage (the same include path as brixel_trace.hlsli, Brixel_HLSL_DIR):
//     #include "brixel_trace.hlsli"   // first: the views read the field through its accessors
//     #include "brixel_views.hlsli"
//     bx_trace_result r = bx_trace_ray(origin, direction, t_min, t_max, 0, cascade_count - 1, 512);
//     bx_view_params vp = bx_view_defaults(512);
//     bx_view v = bx_view_of(0, BX_VIEW_NORMAL, r, origin, direction, vp);   // v.colour: linear RGB 0..1
// The modes (BX_VIEW_*, brixel_shared.h) and what each shows; a miss is dark grey (value 0xFFFFFFFF):
//     NORMAL      the field's normal at the hit, normal * 0.5 + 0.5          value: the normal packed 10:10:10
//     DISTANCE    t x |direction| (world) on a ramp from vp.distance_min over vp.distance_range
//                                                                             value: asuint(distance)
//     UVW         where the hit lies in its voxel (the brick's local 0..1)  value: uvw packed 10:10:10
//     ITERATIONS  traversal steps, black -> red -> yellow -> white over vp.max_iterations   value: steps
//     GRADIENT    |gradient| of the field at the hit (brixels per brixel): blue 0, green 1 (a true
//                 distance), red 2 and above                                  value: asuint(|gradient|)
//     BRICK       a colour per brick id                                       value: the brick id
//     CASCADE     a colour per cascade (0 red, 1 green, 2 blue, 3 yellow, ...) value: the cascade
//     AABB        the normal view, with the edges of the hit brick's surface box (white) and of its
//                 voxel (black) drawn where the hit lies within vp.edge_brixels of them
//                                                                             value: 1 box edge, 2 voxel edge, 0 none
// Cost: NORMAL, DISTANCE, UVW, ITERATIONS, BRICK and CASCADE read nothing more than the trace; GRADIENT
// reads the hit cell's 8 samples, AABB the hit brick's box.
//
// Overlays (BX_OVERLAY_* bits, brixel_shared.h) draw box wireframes over any view, in front of the hit:
//     bx_view_overlays(field, BX_OVERLAY_CASCADES | BX_OVERLAY_TREE_MIDDLE, v, r, origin, direction,
//                      t_max, cascade_count - 1, vp);
//     bx_view_overlay_box(v, origin, direction, t_end, lo, hi, colour, BX_OVERLAY_BOXES, vp);  // yours
// An edge is drawn where the ray passes within vp.overlay_angle * t of it (a width that stays about the
// same in pixels: set overlay_angle to a pixel's angle or two); v.overlay collects the bits drawn.
// Cascade boxes yellow, tree roots white, middle nodes cyan, bottom nodes magenta. Cost: 12 ray-segment
// tests per box: a cascade or root each, 64 middle nodes per cascade, 64 bottom nodes per middle node
// the ray crosses.
#ifndef BRIXEL_VIEWS_HLSLI
#define BRIXEL_VIEWS_HLSLI

struct bx_view_params {
    float distance_min;    // world distance at the start of the DISTANCE ramp
    float distance_range;  // world units the DISTANCE ramp spans (distance_min .. + distance_range), > 0
    uint max_iterations;   // steps at the top of the ITERATIONS heat map (the trace's max_iterations)
    float edge_brixels;    // AABB: how close to an edge (brixels) a hit is drawn as that edge
    float overlay_angle;   // overlays: edge half-width per unit distance along the ray (radians), > 0
};

bx_view_params bx_view_defaults(uint max_iterations)
{
    bx_view_params p;
    p.distance_min = 0.0f;
    p.distance_range = 1.0f;
    p.max_iterations = max_iterations;
    p.edge_brixels = 0.15f;
    p.overlay_angle = 0.002f;
    return p;
}

struct bx_view {
    float3 colour;  // linear RGB, 0..1 per channel
    uint value;     // the quantity the colour shows (see the table above); 0xFFFFFFFF on a miss
    uint overlay;   // the BX_OVERLAY_* bits drawn over it (0 from bx_view_of)
};

// Ten bits per component of x in 0..1 (x in the low bits).
uint bx_view_pack10(float3 x)
{
    uint3 q = (uint3)round(saturate(x) * 1023.0f);
    return q.x | q.y << 10 | q.z << 20;
}

// A smooth colour ramp over s in 0..1: black, red, yellow, white.
float3 bx_view_heat(float s)
{
    s = saturate(s);
    return float3(saturate(3.0f * s), saturate(3.0f * s - 1.0f), saturate(3.0f * s - 2.0f));
}

// A stable, well spread colour for an integer id.
float3 bx_view_id_colour(uint id)
{
    uint h = id * 2654435761u;
    h ^= h >> 15;
    h *= 2246822519u;
    h ^= h >> 13;
    return float3(0.25f, 0.25f, 0.25f) + 0.75f * float3((h & 255u) / 255.0f, ((h >> 8) & 255u) / 255.0f, ((h >> 16) & 255u) / 255.0f);
}

// The hit point in the logical voxel coordinates of its cascade (0..64 per axis).
float3 bx_view_voxel_position(uint field, bx_trace_result r, float3 origin, float3 direction)
{
    bx_cascade_info info = bx_field_cascade(field, r.cascade);
    return (origin + r.t * direction - info.frame_min) / info.voxel_size - (float3)info.grid_origin;
}

// The gradient (brixels per brixel) of the trilinear field of the brick cell that holds logical voxel
// position g of cascade `cascade`; (0, 0, 0) where the voxel has no brick.
float3 bx_view_field_gradient(uint field, uint cascade, float3 g)
{
    bx_cascade_info info = bx_field_cascade(field, cascade);
    const float res = (float)BX_CASCADE_RES;
    if (any(g < float3(0.0f, 0.0f, 0.0f)) || any(g >= float3(res, res, res))) return float3(0.0f, 0.0f, 0.0f);
    uint3 v = min((uint3)g, BX_CASCADE_RES - 1u);
    uint brick = bx_field_voxel(field, info.voxel_map_offset + bx_voxel_index(bx_storage_voxel(v, info.voxel_offset)));
    if (brick >= BX_INVALID_BRICK) return float3(0.0f, 0.0f, 0.0f);
    float3 b = (g - (float3)v) * (float)BX_BRICK_CELLS;
    uint3 c = min((uint3)b, BX_BRICK_CELLS - 1u);
    uint3 dims = bx_field_atlas_size(field);
    int3 o = (int3)bx_brick_origin(brick, uint3(dims.x / BX_ATLAS_BRICK_WIDTH, dims.y / BX_ATLAS_BRICK_HEIGHT, dims.z));
    float s[8];
    for (uint k = 0u; k < 8u; ++k)
        s[k] = bx_atlas_brixels(field, o + bx_atlas_offset((int3)c + int3(k & 1u, (k >> 1) & 1u, k >> 2)));
    bx_cell_poly cell = bx_cell_poly_of(float4(s[0], s[1], s[2], s[3]), float4(s[4], s[5], s[6], s[7]));
    return bx_cell_gradient(cell, saturate(b - (float3)c));
}

// Distance (brixels) from brixel position q to the nearest edge of the box [lo, hi] (brixels), for q on
// or near the box's surface: the second smallest of its distances to the six faces.
float bx_view_edge_distance(float3 q, float3 lo, float3 hi)
{
    float3 to_face = min(abs(q - lo), abs(q - hi));
    float smallest = min(to_face.x, min(to_face.y, to_face.z));
    float largest = max(to_face.x, max(to_face.y, to_face.z));
    return to_face.x + to_face.y + to_face.z - smallest - largest;
}

bx_view bx_view_of(uint field, uint mode, bx_trace_result r, float3 origin, float3 direction, bx_view_params p)
{
    bx_view v;
    v.colour = float3(0.08f, 0.08f, 0.1f);
    v.value = 0xFFFFFFFFu;
    v.overlay = 0u;
    if (r.t < 0.0f) return v;
    float3 n = r.normal * 0.5f + 0.5f;
    v.colour = n;
    v.value = bx_view_pack10(n);
    if (mode == BX_VIEW_DISTANCE) {
        float d = r.t * length(direction);
        v.colour = bx_view_heat((d - p.distance_min) / p.distance_range);
        v.value = asuint(d);
    } else if (mode == BX_VIEW_UVW) {
        float3 g = bx_view_voxel_position(field, r, origin, direction);
        float3 uvw = saturate(g - floor(g));
        v.colour = uvw;
        v.value = bx_view_pack10(uvw);
    } else if (mode == BX_VIEW_ITERATIONS) {
        v.colour = bx_view_heat((float)r.iterations / (float)max(p.max_iterations, 1u));
        v.value = r.iterations;
    } else if (mode == BX_VIEW_GRADIENT) {
        float len = length(bx_view_field_gradient(field, r.cascade, bx_view_voxel_position(field, r, origin, direction)));
        float s = saturate(0.5f * len);
        v.colour = s < 0.5f ? lerp(float3(0.1f, 0.2f, 1.0f), float3(0.1f, 0.9f, 0.2f), 2.0f * s)
                            : lerp(float3(0.1f, 0.9f, 0.2f), float3(1.0f, 0.1f, 0.1f), 2.0f * s - 1.0f);
        v.value = asuint(len);
    } else if (mode == BX_VIEW_BRICK) {
        v.colour = bx_view_id_colour(r.brick);
        v.value = r.brick;
    } else if (mode == BX_VIEW_CASCADE) {
        const float3 palette[8] = {float3(0.9f, 0.2f, 0.2f), float3(0.2f, 0.8f, 0.2f), float3(0.2f, 0.4f, 1.0f),
                                   float3(0.9f, 0.9f, 0.2f), float3(0.9f, 0.3f, 0.9f), float3(0.2f, 0.9f, 0.9f),
                                   float3(1.0f, 0.6f, 0.2f), float3(0.7f, 0.7f, 0.7f)};
        v.colour = palette[r.cascade & 7u];
        v.value = r.cascade;
    } else if (mode == BX_VIEW_AABB) {
        bx_cascade_info info = bx_field_cascade(field, r.cascade);
        float3 g = bx_view_voxel_position(field, r, origin, direction);
        float3 q = g * (float)BX_BRICK_CELLS;  // logical brixels
        float3 voxel_lo = floor(g) * (float)BX_BRICK_CELLS;
        // The brick's surface box is stored in brixels of its storage slot: move it to logical brixels.
        uint3 v_logical = min((uint3)g, BX_CASCADE_RES - 1u);
        uint3 slot = bx_storage_voxel(v_logical, info.voxel_offset);
        uint2 box = bx_field_brick_aabb(field, r.brick);
        float3 shift = ((float3)v_logical - (float3)slot) * (float)BX_BRICK_CELLS;
        bool on_box = box.x != BX_AABB_EMPTY &&
                      bx_view_edge_distance(q, (float3)bx_unpack_lo(box) + shift, (float3)bx_unpack_hi(box) + shift) <= p.edge_brixels;
        bool on_voxel = bx_view_edge_distance(q, voxel_lo, voxel_lo + (float)BX_BRICK_CELLS) <= p.edge_brixels;
        v.value = on_voxel ? 2u : (on_box ? 1u : 0u);
        v.colour = on_voxel ? float3(0.0f, 0.0f, 0.0f) : (on_box ? float3(1.0f, 1.0f, 1.0f) : 0.8f * n);
    }
    return v;
}

// ---- Overlays ----------------------------------------------------------------------------------

// Distance between the ray o + t d (d unit, t in [0, t_end]) and the segment a..b at their closest
// approach; t: where along the ray.
float bx_view_ray_segment(float3 o, float3 d, float t_end, float3 a, float3 b, out float t)
{
    float3 e = b - a;
    float3 w = o - a;
    float ee = max(dot(e, e), 1e-20f);
    float de = dot(d, e);
    float denom = ee - de * de;  // |d| = 1
    float s = denom > 1e-6f * ee ? saturate((dot(e, w) - de * dot(d, w)) / denom) : 0.0f;
    t = clamp(dot(a + s * e - o, d), 0.0f, t_end);
    s = saturate(dot(o + t * d - a, e) / ee);
    t = clamp(dot(a + s * e - o, d), 0.0f, t_end);
    return length(o + t * d - (a + s * e));
}

// Draw the edges of the box [lo, hi] (world) over v where the ray passes within p.overlay_angle * t of
// one before t_end (d need not be unit; t_end in units of |d|), in `colour`, adding `bit` to v.overlay.
void bx_view_overlay_box(inout bx_view v, float3 o, float3 d, float t_end, float3 lo, float3 hi, float3 colour,
                         uint bit, bx_view_params p)
{
    float len = length(d);
    if (!(len > 0.0f) || any(hi < lo)) return;
    float3 u = d / len;
    float end = t_end * len;
    for (uint i = 0u; i < 8u; ++i) {
        float3 a = float3((i & 1u) != 0u ? hi.x : lo.x, (i & 2u) != 0u ? hi.y : lo.y, (i & 4u) != 0u ? hi.z : lo.z);
        for (uint k = 0u; k < 3u; ++k) {
            uint axis = 1u << k;
            if ((i & axis) != 0u) continue;  // each edge once, from its lower corner
            float3 b = float3(k == 0u ? hi.x : a.x, k == 1u ? hi.y : a.y, k == 2u ? hi.z : a.z);
            float t;
            float dist = bx_view_ray_segment(o, u, end, a, b, t);
            if (dist <= p.overlay_angle * max(t, 1e-6f)) {
                v.colour = colour;
                v.overlay |= bit;
                return;
            }
        }
    }
}

// A packed tree box of cascade `info` (logical brixels) in world units; false when empty.
bool bx_view_tree_box(bx_cascade_info info, uint2 box, out float3 lo, out float3 hi)
{
    float brixel = info.voxel_size / (float)BX_BRICK_CELLS;
    lo = info.grid_min + (float3)bx_unpack_lo(box) * brixel;
    hi = info.grid_min + (float3)bx_unpack_hi(box & uint2(0xFFFFFFFFu, ~BX_TREE_UNBUILT_BIT)) * brixel;
    return box.x != BX_AABB_EMPTY;
}

// The overlays of `flags` (BX_OVERLAY_CASCADES and BX_OVERLAY_TREE_*) of cascades 0 .. cascade_last over
// v, for the ray that gave r (traced over [0, t_max]): edges behind the hit are not drawn.
void bx_view_overlays(uint field, uint flags, inout bx_view v, bx_trace_result r, float3 origin, float3 direction,
                      float t_max, uint cascade_last, bx_view_params p)
{
    float t_end = r.t >= 0.0f ? r.t : t_max;
    float3 inv_d = bx_safe_inverse(direction);
    for (uint c = 0u; c <= cascade_last; ++c) {
        bx_cascade_info info = bx_field_cascade(field, c);
        if ((info.flags & BX_CASCADE_INFO_VALID) == 0u) continue;
        float3 lo, hi;
        if ((flags & BX_OVERLAY_CASCADES) != 0u)
            bx_view_overlay_box(v, origin, direction, t_end, info.grid_min,
                                info.grid_min + info.voxel_size * (float)BX_CASCADE_RES, float3(1.0f, 0.85f, 0.1f),
                                BX_OVERLAY_CASCADES, p);
        uint tree = info.tree_offset;
        if ((flags & BX_OVERLAY_TREE_ROOT) != 0u && bx_view_tree_box(info, bx_field_tree(field, tree + BX_TREE_ROOT), lo, hi))
            bx_view_overlay_box(v, origin, direction, t_end, lo, hi, float3(1.0f, 1.0f, 1.0f), BX_OVERLAY_TREE_ROOT, p);
        if ((flags & (BX_OVERLAY_TREE_MIDDLE | BX_OVERLAY_TREE_BOTTOM)) == 0u) continue;
        for (uint m = 0u; m < 64u; ++m) {
            if (!bx_view_tree_box(info, bx_field_tree(field, tree + BX_TREE_MIDDLE_BASE + m), lo, hi)) continue;
            if ((flags & BX_OVERLAY_TREE_MIDDLE) != 0u)
                bx_view_overlay_box(v, origin, direction, t_end, lo, hi, float3(0.2f, 0.9f, 1.0f), BX_OVERLAY_TREE_MIDDLE, p);
            if ((flags & BX_OVERLAY_TREE_BOTTOM) == 0u) continue;
            float2 span = bx_ray_box(origin, inv_d, lo, hi);  // the ray must cross the middle node
            if (span.x > span.y || span.y < 0.0f || span.x > t_end) continue;
            uint3 mc = uint3(m & 3u, (m >> 2) & 3u, m >> 4);
            for (uint i = 0u; i < 64u; ++i) {
                uint3 b = mc * 4u + uint3(i & 3u, (i >> 2) & 3u, i >> 4);
                uint node = b.x + BX_TREE_BOTTOM_RES * (b.y + BX_TREE_BOTTOM_RES * b.z);
                float3 blo, bhi;
                if (bx_view_tree_box(info, bx_field_tree(field, tree + node), blo, bhi))
                    bx_view_overlay_box(v, origin, direction, t_end, blo, bhi, float3(1.0f, 0.3f, 0.9f),
                                        BX_OVERLAY_TREE_BOTTOM, p);
            }
        }
    }
}

#endif  // BRIXEL_VIEWS_HLSLI
