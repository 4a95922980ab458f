// emit_sdf: one group per brick of the heavy list (build slots of bricks with more than
// pc.light_brick_triangles references, written by allocate), one thread per 8 brixels.
//  1. Emit: the brick's triangles (references of its voxel, gathered with the voxel box grown by one
//     brixel so that neighbouring bricks see the same triangles near their shared face) are staged through
//     groupshared memory in tiles of 64; every brixel within BX_EMIT_BAND brixels of a triangle's box gets
//     the exact locally oriented distance to it. Each brixel keeps the smallest key (bx_make_key) and the
//     index of its triangle in the brick's reference list.
//  2. Jump flood (steps 4, 2, 1 and one more 1) over the brixels near no triangle: every brixel looks at
//     its 26 neighbours at the step distance and measures its exact distance to the triangles they hold,
//     keeping the closest. Every value is an exact distance to a real triangle of the brick (never below the
//     true local distance); the flood only risks picking a slightly farther triangle.
//  3. The R8 atlas (format-less storage image writes, compiled with --nsf) and the brick's surface box in
//     the box scratch (brick_aabb.hlsl), as emit_light does.
// A heavy brick whose scatter fell short of its references (over budget) is still built here, from the
// references it got.
#include "bx_common.hlsli"

[[vk::binding(0, 0)]] StructuredBuffer<bx_build_entry> build_list;
[[vk::binding(1, 0)]] StructuredBuffer<uint> refs;
[[vk::binding(2, 0)]] StructuredBuffer<float4> triangles;
[[vk::binding(3, 0)]] StructuredBuffer<uint> voxel_cursor;
[[vk::binding(4, 0)]] RWTexture3D<float> atlas;
[[vk::binding(5, 0)]] StructuredBuffer<uint> counters;
[[vk::binding(6, 0)]] StructuredBuffer<uint> heavy_list;
[[vk::binding(7, 0)]] RWStructuredBuffer<uint> brick_boxes;
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define BX_EMIT_BAND 2.0f  // brixels
#define PER_THREAD 8u      // 512 brixels / 64 threads

groupshared float3 tile_a[BX_GROUP_1D];
groupshared float3 tile_b[BX_GROUP_1D];
groupshared float3 tile_c[BX_GROUP_1D];
groupshared float3 tile_lo[BX_GROUP_1D];
groupshared float3 tile_hi[BX_GROUP_1D];
groupshared uint tile_hash[BX_GROUP_1D];
groupshared uint2 cells[2][BX_BRICK_SAMPLES];  // (key, index in the reference list) per brixel

// Triangle `local` of the brick's reference list.
void load_triangle(uint local, bx_build_entry e, out float3 a, out float3 b, out float3 c, out uint hash)
{
    uint t = refs[e.ref_offset + local];
    a = triangles[3u * t + 0u].xyz;
    float4 b4 = triangles[3u * t + 1u];
    b = b4.xyz;
    c = triangles[3u * t + 2u].xyz;
    hash = bx_stored_triangle_hash(b4);
}

// Does (key, local) beat best? Equal keys (hash collisions) fall back to the triangles' order.
bool better(uint key, uint local, uint2 best, bx_build_entry e)
{
    if (key != best.x) return key < best.x;
    if (best.x == BX_KEY_NONE || local == best.y) return false;
    float3 a0, b0, c0, a1, b1, c1;
    uint h0, h1;
    load_triangle(local, e, a0, b0, c0, h0);
    load_triangle(best.y, e, a1, b1, c1, h1);
    return bx_triangle_less(a0, b0, c0, a1, b1, c1);
}

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint h = bx_flat_group(gid, counters[BX_COUNTER_HEAVY_GROUPS_X]);
    if (h >= counters[BX_COUNTER_HEAVY_COUNT]) return;  // uniform per group
    uint slot = heavy_list[h];
    bx_build_entry e = build_list[slot];
    uint n = min(e.ref_count, voxel_cursor[e.voxel]);
    // The brick's voxel in the anchored frame (where the triangles are): storage slot -> logical -> frame.
    float3 voxel = (float3)((int3)bx_logical_voxel(bx_voxel_coord(e.voxel), pc.voxel_offset) + pc.grid_origin);
    const float inv_cells = 1.0f / (float)BX_BRICK_CELLS;

    // 1. Emit.
    float3 p[PER_THREAD];
    uint best_key[PER_THREAD];
    uint best_tri[PER_THREAD];
    for (uint k = 0; k < PER_THREAD; ++k) {
        p[k] = voxel + (float3)bx_sample_coord(tid + k * BX_GROUP_1D) * inv_cells;
        best_key[k] = BX_KEY_NONE;
        best_tri[k] = 0u;
    }
    const float band = BX_EMIT_BAND * inv_cells;
    for (uint base = 0; base < n; base += BX_GROUP_1D) {
        GroupMemoryBarrierWithGroupSync();
        if (base + tid < n) {
            float3 a, b, c;
            uint hash;
            load_triangle(base + tid, e, a, b, c, hash);
            tile_a[tid] = a;
            tile_b[tid] = b;
            tile_c[tid] = c;
            tile_lo[tid] = min(a, min(b, c)) - band;
            tile_hi[tid] = max(a, max(b, c)) + band;
            tile_hash[tid] = hash;
        }
        GroupMemoryBarrierWithGroupSync();
        uint count = min(n - base, BX_GROUP_1D);
        for (uint i = 0; i < count; ++i) {
            float3 lo = tile_lo[i];
            float3 hi = tile_hi[i];
            for (uint k2 = 0; k2 < PER_THREAD; ++k2) {
                if (any(p[k2] < lo) || any(p[k2] > hi)) continue;
                float facing;
                float d = bx_oriented_distance(p[k2], tile_a[i], tile_b[i], tile_c[i], facing);
                uint key = bx_make_key(d, facing, tile_hash[i]);
                bool wins = key < best_key[k2];
                if (key == best_key[k2] && key != BX_KEY_NONE) {  // hash collision: the triangles' order decides
                    float3 a1, b1, c1;
                    uint h1;
                    load_triangle(best_tri[k2], e, a1, b1, c1, h1);
                    wins = bx_triangle_less(tile_a[i], tile_b[i], tile_c[i], a1, b1, c1);
                }
                if (wins) {
                    best_key[k2] = key;
                    best_tri[k2] = base + i;
                }
            }
        }
    }
    for (uint k3 = 0; k3 < PER_THREAD; ++k3) cells[0][tid + k3 * BX_GROUP_1D] = uint2(best_key[k3], best_tri[k3]);

    // 2. Jump flood.
    uint src = 0;
    const int steps[4] = { 4, 2, 1, 1 };
    for (uint r = 0; r < 4u; ++r) {
        GroupMemoryBarrierWithGroupSync();
        int step = steps[r];
        for (uint k4 = 0; k4 < PER_THREAD; ++k4) {
            uint s = tid + k4 * BX_GROUP_1D;
            int3 c = (int3)bx_sample_coord(s);
            uint2 best = cells[src][s];
            for (int nb = 0; nb < 27; ++nb) {  // one flat loop (see voxelize.hlsli)
                int3 q = c + (int3(nb % 3, (nb / 3) % 3, nb / 9) - 1) * step;
                if (any(q < 0) || any(q > 7)) continue;
                uint2 other = cells[src][bx_sample_index((uint3)q)];
                if (other.x == BX_KEY_NONE || (best.x != BX_KEY_NONE && other.y == best.y)) continue;
                float3 a, b, cc;
                uint hash;
                load_triangle(other.y, e, a, b, cc, hash);
                float facing;
                float d = bx_oriented_distance(p[k4], a, b, cc, facing);
                uint key = bx_make_key(d, facing, hash);
                if (better(key, other.y, best, e)) best = uint2(key, other.y);
            }
            cells[1u - src][s] = best;
        }
        src = 1u - src;
    }
    GroupMemoryBarrierWithGroupSync();

    // 3. Atlas and surface box.
    uint3 origin = bx_brick_origin(e.brick, pc.atlas_bricks);
    uint3 lo = uint3(BX_BRICK_RES, BX_BRICK_RES, BX_BRICK_RES);
    uint3 hi = uint3(0u, 0u, 0u);
    bool any_surface = false;
    for (uint k5 = 0; k5 < PER_THREAD; ++k5) {
        uint s = tid + k5 * BX_GROUP_1D;
        uint3 c = bx_sample_coord(s);
        float v = bx_encode_key(cells[src][s].x);
        atlas[origin + c] = v;
        if (bx_is_surface_sample(v)) {
            lo = min(lo, c);
            hi = max(hi, c);
            any_surface = true;
        }
    }
    if (any_surface) BX_MERGE_BRICK_BOX(brick_boxes, slot, lo, hi);
}
