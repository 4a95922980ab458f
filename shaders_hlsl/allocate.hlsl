// allocate: one thread per voxel of the build box (build_args phase 1). Every voxel that is not built yet
// becomes either EMPTY (no triangle touches its own box) or gets, in this order, a range in the reference
// buffer, a build-list entry and a brick from the free list. When any of the three is over budget the
// voxel stays UNBUILT (it is retried by a later update), the shortfall is counted and the cascade's pending
// box grows by the voxel. Bricks with more than pc.light_brick_max_triangles references also go on the
// heavy list, the only bricks emit_heavy visits.
#include "bx_common.hlsli"
#include "pass_constants.h"

RWStructuredBuffer<uint> voxel_count : register(u0, space0);
RWStructuredBuffer<uint> voxel_map : register(u1, space0);
RWStructuredBuffer<uint> voxel_ref_offset : register(u2, space0);
StructuredBuffer<uint> free_list : register(t0, space0);
RWStructuredBuffer<bx_build_entry> build_list : register(u3, space0);
RWStructuredBuffer<uint> counters : register(u4, space0);
RWStructuredBuffer<uint> heavy_list : register(u5, space0);
RWStructuredBuffer<uint> brick_boxes : register(u6, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define BX_CORE_FLAG 0x80000000u

// The voxel stays unbuilt: counted in the cascade's shortfall, and inside its pending box (the next build
// of the cascade visits that box again).
void leave_unbuilt(uint pending, uint box, uint3 logical)
{
    InterlockedAdd(counters[pending], 1u);
    InterlockedMin(counters[box + 0u], logical.x);
    InterlockedMin(counters[box + 1u], logical.y);
    InterlockedMin(counters[box + 2u], logical.z);
    InterlockedMax(counters[box + 3u], logical.x);
    InterlockedMax(counters[box + 4u], logical.y);
    InterlockedMax(counters[box + 5u], logical.z);
}

// One group per line of voxels of the build box along its longest axis (a thread per voxel of the line);
// the groups' x and y run over the other two axes (build_args). No division: a SIMD CPU has no vector
// integer division.
[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint word = counters[BX_COUNTER_BUILD_BOX + 1u];
    uint3 n = bx_unpack_box_word(word);
    uint axis = word >> 24;
    if (tid >= (axis == 0u ? n.x : (axis == 1u ? n.y : n.z))) return;
    uint3 at = axis == 0u ? uint3(tid, gid.x, gid.y)
                          : (axis == 1u ? uint3(gid.x, tid, gid.y) : uint3(gid.x, gid.y, tid));
    uint3 logical = bx_unpack_box_word(counters[BX_COUNTER_BUILD_BOX + 0u]) + at;
    uint v = bx_voxel_index(bx_storage_voxel(logical, pc.voxel_offset));
    voxel_ref_offset[v] = 0xFFFFFFFFu;
    if (voxel_map[pc.voxel_map_offset + v] != BX_VOXEL_UNBUILT) return;
    // The count goes back to zero here, unless the voxel gets its brick (voxelize_scatter still needs it;
    // brick_aabb clears it): the per-voxel scratch is zero between builds.
    uint raw = voxel_count[v];
    if (raw != 0u) voxel_count[v] = 0u;
    uint count = raw & ~BX_CORE_FLAG;
    if ((raw & BX_CORE_FLAG) == 0u || count == 0u) {
        voxel_map[pc.voxel_map_offset + v] = BX_VOXEL_EMPTY;
        return;
    }
    // Each step may leave the voxel unbuilt; those are counted once, at the end (one copy of the code:
    // a SIMD CPU runs every branch of a shader, taken or not).
    uint offset;
    InterlockedAdd(counters[BX_COUNTER_REF_CURSOR], count, offset);
    bool unbuilt = offset + count > pc.reference_capacity || offset + count < offset;
    if (unbuilt) InterlockedAdd(counters[BX_COUNTER_REFS_DEFERRED], count);
    uint slot = 0u;
    if (!unbuilt) {
        InterlockedAdd(counters[BX_COUNTER_BUILD_COUNT], 1u, slot);
        unbuilt = slot >= pc.build_capacity;
        if (unbuilt) InterlockedAdd(counters[BX_COUNTER_ALLOC_FAILED], 1u);
    }
    // Pop a brick. Pops never run concurrently with pushes (invalidate and brick_aabb push, in other
    // dispatches), so a failed pop can simply give its decrement back.
    uint brick = BX_INVALID_BRICK;
    if (!unbuilt) {
        int old;
        InterlockedAdd(counters[BX_COUNTER_FREE_COUNT], 0xFFFFFFFFu, old);
        bx_build_entry e;
        e.voxel = v;
        e.ref_offset = offset;
        e.ref_count = count;
        brick = old > 0 ? free_list[(uint)max(old, 1) - 1u] : BX_INVALID_BRICK;  // no read below 0
        e.brick = brick;
        build_list[slot] = e;
        unbuilt = old <= 0;
        if (unbuilt) {
            InterlockedAdd(counters[BX_COUNTER_FREE_COUNT], 1u);
            InterlockedAdd(counters[BX_COUNTER_ALLOC_FAILED], 1u);
        }
    }
    if (unbuilt) {
        uint cascade = pc.voxel_map_offset / BX_CASCADE_VOXELS;
        leave_unbuilt(BX_COUNTER_CASCADE_PENDING + cascade, BX_COUNTER_PENDING_BOX + 6u * cascade, logical);
        return;
    }
    voxel_count[v] = raw;
    voxel_ref_offset[v] = offset;
    voxel_map[pc.voxel_map_offset + v] = brick;
    InterlockedAdd(counters[BX_COUNTER_BRICKS_ALLOCATED], 1u);
    for (uint k = 0; k < BX_BRICK_BOX_UINTS; ++k) brick_boxes[slot * BX_BRICK_BOX_UINTS + k] = 0u;  // no surface yet
    if (count > pc.light_brick_max_triangles) {
        uint h;
        InterlockedAdd(counters[BX_COUNTER_HEAVY_COUNT], 1u, h);
        heavy_list[h] = slot;  // h <= slot < build_capacity
    }
}
