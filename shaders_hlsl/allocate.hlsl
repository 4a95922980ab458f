// allocate: one thread per voxel. Every voxel that is not built yet becomes either EMPTY (no triangle
// touches its own box) or gets, in this order, a range in the reference buffer, a build-list entry and a
// brick from the free list. When any of the three is over budget the voxel stays UNBUILT (it is retried
// by a later update) and the shortfall is counted. Bricks with more than pc.light_brick_max_triangles references
// also go on the heavy list, the only bricks emit_heavy visits.
#include "bx_common.hlsli"
#include "pass_constants.h"

StructuredBuffer<uint> voxel_count : register(t0, space0);
RWStructuredBuffer<uint> voxel_map : register(u0, space0);
RWStructuredBuffer<uint> voxel_ref_offset : register(u1, space0);
StructuredBuffer<uint> free_list : register(t1, space0);
RWStructuredBuffer<bx_build_entry> build_list : register(u2, space0);
RWStructuredBuffer<uint> counters : register(u3, space0);
RWStructuredBuffer<uint> heavy_list : register(u4, space0);
RWStructuredBuffer<uint> brick_boxes : register(u5, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define BX_CORE_FLAG 0x80000000u

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint v = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    if (v >= BX_CASCADE_VOXELS) return;
    voxel_ref_offset[v] = 0xFFFFFFFFu;
    if (voxel_map[pc.voxel_map_offset + v] != BX_VOXEL_UNBUILT) return;
    uint raw = voxel_count[v];
    uint count = raw & ~BX_CORE_FLAG;
    if ((raw & BX_CORE_FLAG) == 0u || count == 0u) {
        voxel_map[pc.voxel_map_offset + v] = BX_VOXEL_EMPTY;
        return;
    }
    uint offset;
    InterlockedAdd(counters[BX_COUNTER_REF_CURSOR], count, offset);
    uint pending = BX_COUNTER_CASCADE_PENDING + pc.voxel_map_offset / BX_CASCADE_VOXELS;
    if (offset + count > pc.reference_capacity || offset + count < offset) {
        InterlockedAdd(counters[BX_COUNTER_REFS_DEFERRED], count);
        InterlockedAdd(counters[pending], 1u);
        return;
    }
    uint slot;
    InterlockedAdd(counters[BX_COUNTER_BUILD_COUNT], 1u, slot);
    if (slot >= pc.build_capacity) {
        InterlockedAdd(counters[BX_COUNTER_ALLOC_FAILED], 1u);
        InterlockedAdd(counters[pending], 1u);
        return;
    }
    // Pop a brick. Pops never run concurrently with pushes (invalidate and brick_aabb push, in other
    // dispatches), so a failed pop can simply give its decrement back.
    int old;
    InterlockedAdd(counters[BX_COUNTER_FREE_COUNT], 0xFFFFFFFFu, old);
    bx_build_entry e;
    e.voxel = v;
    e.ref_offset = offset;
    e.ref_count = count;
    if (old <= 0) {
        InterlockedAdd(counters[BX_COUNTER_FREE_COUNT], 1u);
        InterlockedAdd(counters[BX_COUNTER_ALLOC_FAILED], 1u);
        InterlockedAdd(counters[pending], 1u);
        e.brick = BX_INVALID_BRICK;
        build_list[slot] = e;
        return;
    }
    e.brick = free_list[old - 1];
    build_list[slot] = e;
    voxel_ref_offset[v] = offset;
    voxel_map[pc.voxel_map_offset + v] = e.brick;
    InterlockedAdd(counters[BX_COUNTER_BRICKS_ALLOCATED], 1u);
    for (uint k = 0; k < BX_BRICK_BOX_UINTS; ++k) brick_boxes[slot * BX_BRICK_BOX_UINTS + k] = 0u;  // no surface yet
    if (count > pc.light_brick_max_triangles) {
        uint h;
        InterlockedAdd(counters[BX_COUNTER_HEAVY_COUNT], 1u, h);
        heavy_list[h] = slot;  // h <= slot < build_capacity
    }
}
