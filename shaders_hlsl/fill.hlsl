// fill: one group per brick of the build list. Brixels that emit_sdf left without a distance are filled
// by a jump flood over the brick (steps 4, 2, 1 and one more 1): every brixel looks at its 26 neighbours
// at the step distance and measures its exact distance to the triangles they hold, keeping the closest.
// So every filled value is an exact distance to a real triangle of the brick (never below the true
// local distance); the flood only risks picking a slightly farther triangle. Finally the signed distances
// are written to the R8 atlas (format-less storage image writes, compiled with --nsf).
#include "bx_common.hlsli"

[[vk::binding(0, 0)]] StructuredBuffer<bx_build_entry> build_list;
[[vk::binding(1, 0)]] StructuredBuffer<float4> triangles;
[[vk::binding(2, 0)]] StructuredBuffer<uint2> scratch;
[[vk::binding(3, 0)]] RWTexture3D<float> atlas;
[[vk::binding(4, 0)]] StructuredBuffer<uint> counters;
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define PER_THREAD 8u

groupshared uint2 cells[2][BX_BRICK_SAMPLES];

uint key_to(float3 p, uint t)
{
    float facing;
    float d = bx_oriented_distance(p, triangles[3u * t + 0u].xyz, triangles[3u * t + 1u].xyz,
                                   triangles[3u * t + 2u].xyz, facing);
    return bx_make_key(d, facing);
}

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint slot = bx_flat_group(gid, counters[BX_COUNTER_BRICK_GROUPS_X]);
    if (slot >= counters[BX_COUNTER_BUILD_COUNT]) return;  // uniform per group
    bx_build_entry e = build_list[slot];
    if (e.brick == BX_INVALID_BRICK) return;  // uniform per group
    float3 voxel = (float3)bx_voxel_coord(e.voxel);
    const float inv_cells = 1.0f / (float)BX_BRICK_CELLS;

    for (uint k = 0; k < PER_THREAD; ++k) {
        uint s = tid + k * BX_GROUP_1D;
        cells[0][s] = scratch[slot * BX_BRICK_SAMPLES + s];
    }
    uint src = 0;
    const int steps[4] = { 4, 2, 1, 1 };
    for (uint r = 0; r < 4u; ++r) {
        GroupMemoryBarrierWithGroupSync();
        int step = steps[r];
        for (uint k2 = 0; k2 < PER_THREAD; ++k2) {
            uint s = tid + k2 * BX_GROUP_1D;
            int3 c = (int3)bx_sample_coord(s);
            float3 p = voxel + (float3)c * inv_cells;
            uint2 best = cells[src][s];
            for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int3 q = c + int3(dx, dy, dz) * step;
                if (any(q < 0) || any(q > 7)) continue;
                uint2 other = cells[src][bx_sample_index((uint3)q)];
                if (other.x == BX_KEY_NONE || (best.x != BX_KEY_NONE && other.y == best.y)) continue;
                uint key = key_to(p, other.y);
                if (key < best.x) best = uint2(key, other.y);
            }
            cells[1u - src][s] = best;
        }
        src = 1u - src;
    }
    GroupMemoryBarrierWithGroupSync();
    uint3 origin = bx_brick_origin(e.brick, pc.atlas_bricks);
    for (uint k3 = 0; k3 < PER_THREAD; ++k3) {
        uint s = tid + k3 * BX_GROUP_1D;
        uint key = cells[src][s].x;
        float d = key == BX_KEY_NONE ? BX_ATLAS_RANGE_VOXELS : bx_key_distance(key);
        atlas[origin + bx_sample_coord(s)] = bx_encode_distance(d, key != BX_KEY_NONE && (key & 1u) != 0u);
    }
}
