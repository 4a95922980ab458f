// allocate: one thread per voxel of the build box (build_args phase 1). Every voxel that is not built yet
// becomes either EMPTY (no triangle touches its own box) or gets, in this order, a range in the reference
// buffer, a build-list entry and a brick from the free list. When any of the three is over budget the
// voxel stays UNBUILT (it is retried by a later update), the shortfall is counted and the cascade's pending
// box grows by the voxel. Bricks with more than pc.light_brick_max_triangles references also go on the
// heavy list, the only bricks emit_heavy visits.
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

// floor(a / b) for a < 2^24 and 1 <= b <= 2^12, from the float quotient corrected by one step: a SIMD CPU has
// no vector integer division (lavapipe would divide lane by lane), a GPU's is a long sequence too.
uint div_small(uint a, uint b)
{
    uint q = (uint)((float)a / (float)b);
    q = q * b > a ? q - 1u : q;
    return (q + 1u) * b <= a ? q + 1u : q;
}

// Groups: x over the voxels of one z plane of the build box, y over its planes (build_args).
[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint3 n = bx_unpack_box_word(counters[BX_COUNTER_BUILD_BOX + 1u]);
    uint i = gid.x * BX_GROUP_1D + tid;  // in the plane
    if (i >= n.x * n.y) return;
    uint y = div_small(i, n.x);
    uint3 logical = bx_unpack_box_word(counters[BX_COUNTER_BUILD_BOX + 0u]) + uint3(i - y * n.x, y, gid.y);
    uint v = bx_voxel_index(bx_storage_voxel(logical, pc.voxel_offset));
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
    uint cascade = pc.voxel_map_offset / BX_CASCADE_VOXELS;
    uint pending = BX_COUNTER_CASCADE_PENDING + cascade;
    uint box = BX_COUNTER_PENDING_BOX + 6u * cascade;
    if (offset + count > pc.reference_capacity || offset + count < offset) {
        InterlockedAdd(counters[BX_COUNTER_REFS_DEFERRED], count);
        leave_unbuilt(pending, box, logical);
        return;
    }
    uint slot;
    InterlockedAdd(counters[BX_COUNTER_BUILD_COUNT], 1u, slot);
    if (slot >= pc.build_capacity) {
        InterlockedAdd(counters[BX_COUNTER_ALLOC_FAILED], 1u);
        leave_unbuilt(pending, box, logical);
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
        leave_unbuilt(pending, box, logical);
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
