// brick_aabb: one thread per brick of the build list. Turns the box scratch that emit_light and emit_heavy
// merged (BX_MERGE_BRICK_BOX: the box of the brick's samples within BX_SURFACE_SAMPLE_BRIXELS of the
// surface) into the brick AABB, grown by one brixel: every surface point inside the voxel lies in a brixel
// cell with such a corner, so the box holds all of the voxel's surface. A brick with no such sample turned
// out empty: it goes back to the free list and its voxel becomes EMPTY. The brick's voxel's counts go back
// to zero.
#include "bx_common.hlsli"
#include "pass_constants.h"

StructuredBuffer<bx_build_entry> build_list : register(t0, space0);
StructuredBuffer<uint> brick_boxes : register(t1, space0);
RWStructuredBuffer<uint2> brick_aabbs : register(u0, space0);
RWStructuredBuffer<uint> voxel_map : register(u1, space0);
RWStructuredBuffer<uint> free_list : register(u2, space0);
RWStructuredBuffer<uint> counters : register(u3, space0);
RWStructuredBuffer<uint> voxel_count : register(u4, space0);
RWStructuredBuffer<uint> voxel_cursor : register(u5, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint slot = bx_flat_group(gid, counters[BX_COUNTER_SLOT_GROUPS_X]) * BX_GROUP_1D + tid;
    if (slot >= counters[BX_COUNTER_BUILD_COUNT]) return;
    bx_build_entry e = build_list[slot];
    if (e.brick == BX_INVALID_BRICK) return;
    // The last pass of the build that reads the voxel's counts (allocate cleared the other voxels' ones).
    voxel_count[e.voxel] = 0u;
    voxel_cursor[e.voxel] = 0u;
    uint b = slot * BX_BRICK_BOX_UINTS;
    if (brick_boxes[b + 0u] == 0u) {
        uint index;
        InterlockedAdd(counters[BX_COUNTER_FREE_COUNT], 1u, index);
        free_list[index] = e.brick;
        voxel_map[pc.voxel_map_offset + e.voxel] = BX_VOXEL_EMPTY;
        brick_aabbs[e.brick] = uint2(BX_AABB_EMPTY, 0u);
        InterlockedAdd(counters[BX_COUNTER_BRICKS_FREED], 1u);
        return;
    }
    uint3 lo = BX_BRICK_RES - uint3(brick_boxes[b + 0u], brick_boxes[b + 1u], brick_boxes[b + 2u]);
    uint3 hi = uint3(brick_boxes[b + 3u], brick_boxes[b + 4u], brick_boxes[b + 5u]) - 1u;
    lo = uint3(max((int3)lo - 1, 0));
    hi = min(hi + 1u, uint3(BX_BRICK_CELLS, BX_BRICK_CELLS, BX_BRICK_CELLS));
    uint3 base = bx_voxel_coord(e.voxel) * BX_BRICK_CELLS;
    brick_aabbs[e.brick] = bx_pack_aabb(base + lo, base + hi);
}
