// invalidate: one thread per voxel of a box of logical voxels (the voxels an instance's AABB touches, grown
// by a brick's reach, or a slab that scrolled into the cascade).
// Every voxel of the box becomes BX_VOXEL_UNBUILT, so the next build redoes it with all current instances;
// its brick, if any, goes back to the free list. Runs before allocate, never concurrently with pops.
#include "bx_common.hlsli"
#include "pass_constants.h"

RWStructuredBuffer<uint> voxel_map : register(u0, space0);
RWStructuredBuffer<uint> free_list : register(u1, space0);
RWStructuredBuffer<uint> counters : register(u2, space0);
[[vk::push_constant]] ConstantBuffer<bx_invalidate_constants> pc;

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint i = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    uint3 n = pc.voxel_count;
    if (i >= n.x * n.y * n.z) return;
    uint3 v = pc.voxel_min + uint3(i % n.x, (i / n.x) % n.y, i / (n.x * n.y));
    uint index = pc.voxel_map_offset + bx_voxel_index(bx_storage_voxel(v, pc.voxel_offset));
    uint entry = voxel_map[index];
    if (entry == BX_VOXEL_UNBUILT) return;
    voxel_map[index] = BX_VOXEL_UNBUILT;
    if (entry < BX_INVALID_BRICK) {
        uint slot;
        InterlockedAdd(counters[BX_COUNTER_FREE_COUNT], 1u, slot);
        free_list[slot] = entry;
        InterlockedAdd(counters[BX_COUNTER_BRICKS_INVALIDATED], 1u);
    }
}
