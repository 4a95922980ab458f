// emit_sdf: one group per brick of the heavy list (build slots of bricks with more than
// BX_LIGHT_BRICK_TRIANGLES references, written by allocate), one thread per 8 brixels. The brick's triangles
// (references of its voxel, gathered with the voxel box grown by one brixel so that neighbouring bricks
// see the same triangles near their shared face) are staged through groupshared memory in tiles of 64;
// every brixel within BX_EMIT_BAND brixels of a triangle's box gets the exact locally oriented distance
// to it. Each brixel keeps the smallest key (bx_make_key) and the index of its triangle in the brick's
// reference list in the scratch buffer; brixels near no triangle keep BX_KEY_NONE for the fill pass.
// Light bricks never reach it (and a heavy one whose scatter fell short returns): fill computes them exactly.
#include "bx_common.hlsli"

[[vk::binding(0, 0)]] StructuredBuffer<bx_build_entry> build_list;
[[vk::binding(1, 0)]] StructuredBuffer<uint> refs;
[[vk::binding(2, 0)]] StructuredBuffer<float4> triangles;
[[vk::binding(3, 0)]] StructuredBuffer<uint> voxel_cursor;
[[vk::binding(4, 0)]] RWStructuredBuffer<uint2> scratch;
[[vk::binding(5, 0)]] StructuredBuffer<uint> counters;
[[vk::binding(6, 0)]] StructuredBuffer<uint> heavy_list;
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define BX_EMIT_BAND 2.0f  // brixels
#define PER_THREAD 8u      // 512 brixels / 64 threads

groupshared float3 tile_a[BX_GROUP_1D];
groupshared float3 tile_b[BX_GROUP_1D];
groupshared float3 tile_c[BX_GROUP_1D];
groupshared float3 tile_lo[BX_GROUP_1D];
groupshared float3 tile_hi[BX_GROUP_1D];
groupshared uint tile_id[BX_GROUP_1D];
groupshared uint tile_hash[BX_GROUP_1D];

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint h = bx_flat_group(gid, counters[BX_COUNTER_HEAVY_GROUPS_X]);
    if (h >= counters[BX_COUNTER_HEAVY_COUNT]) return;  // uniform per group
    uint slot = heavy_list[h];
    bx_build_entry e = build_list[slot];
    if (e.brick == BX_INVALID_BRICK) return;  // uniform per group
    uint n = min(e.ref_count, voxel_cursor[e.voxel]);
    if (n <= BX_LIGHT_BRICK_TRIANGLES) return;  // uniform per group: the fill pass computes it exactly
    // The brick's voxel in the anchored frame (where the triangles are): storage slot -> logical -> frame.
    float3 voxel = (float3)((int3)bx_logical_voxel(bx_voxel_coord(e.voxel), pc.voxel_offset) + pc.grid_origin);
    const float inv_cells = 1.0f / (float)BX_BRICK_CELLS;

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
            uint t = refs[e.ref_offset + base + tid];
            float3 a = triangles[3u * t + 0u].xyz;
            float3 b = triangles[3u * t + 1u].xyz;
            float3 c = triangles[3u * t + 2u].xyz;
            tile_a[tid] = a;
            tile_b[tid] = b;
            tile_c[tid] = c;
            tile_lo[tid] = min(a, min(b, c)) - band;
            tile_hi[tid] = max(a, max(b, c)) + band;
            tile_id[tid] = base + tid;  // index in the brick's reference list
            tile_hash[tid] = bx_triangle_hash(a, b, c);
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
                    uint t = refs[e.ref_offset + best_tri[k2]];
                    wins = bx_triangle_less(tile_a[i], tile_b[i], tile_c[i], triangles[3u * t + 0u].xyz,
                                            triangles[3u * t + 1u].xyz, triangles[3u * t + 2u].xyz);
                }
                if (wins) {
                    best_key[k2] = key;
                    best_tri[k2] = tile_id[i];
                }
            }
        }
    }
    for (uint k3 = 0; k3 < PER_THREAD; ++k3)
        scratch[slot * BX_BRICK_SAMPLES + tid + k3 * BX_GROUP_1D] = uint2(best_key[k3], best_tri[k3]);
}
