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
#ifndef BRIXEL_VIEWS_HLSLI
#define BRIXEL_VIEWS_HLSLI

struct bx_view_params {
    float distance_min;    // world distance at the start of the DISTANCE ramp
    float distance_range;  // world units the DISTANCE ramp spans (distance_min .. + distance_range), > 0
    uint max_iterations;   // steps at the top of the ITERATIONS heat map (the trace's max_iterations)
    float edge_brixels;    // AABB: how close to an edge (brixels) a hit is drawn as that edge
};

bx_view_params bx_view_defaults(uint max_iterations)
{
    bx_view_params p;
    p.distance_min = 0.0f;
    p.distance_range = 1.0f;
    p.max_iterations = max_iterations;
    p.edge_brixels = 0.15f;
    return p;
}

struct bx_view {
    float3 colour;  // linear RGB, 0..1 per channel
    uint value;     // the quantity the colour shows (see the table above); 0xFFFFFFFF on a miss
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

#endif  // BRIXEL_VIEWS_HLSLI
