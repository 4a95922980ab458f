// tree_bottom: one thread per bottom node (4^3 voxels). Its box is the union of its bricks' surface boxes;
// BX_TREE_UNBUILT_BIT marks a node with unbuilt voxels. Phase 1 (a build whose grid did not move since the
// cascade's last build) recomputes only the nodes that meet the build box: a build changes no voxel outside
// it, and the nodes are in logical voxels, which stay where they were.
#include "bx_common.hlsli"
#include "pass_constants.h"

StructuredBuffer<uint> voxel_map : register(t0, space0);
StructuredBuffer<uint2> brick_aabbs : register(t1, space0);
RWStructuredBuffer<uint2> tree : register(u0, space0);
StructuredBuffer<uint> counters : register(t2, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint node = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    const uint n = BX_TREE_BOTTOM_RES;
    if (node >= n * n * n) return;
    uint3 base = uint3(node % n, (node / n) % n, node / (n * n)) * 4u;
    if (pc.phase == 1u) {
        int3 box_lo, box_hi;
        bx_unpack_voxel_box(counters[BX_COUNTER_BUILD_BOX + 0u], counters[BX_COUNTER_BUILD_BOX + 1u], box_lo, box_hi);
        if (any(box_lo > box_hi) || any((int3)base > box_hi) || any((int3)base + 3 < box_lo)) return;
    }
    uint2 box = uint2(BX_AABB_EMPTY, 0u);
    uint unbuilt = 0u;
    for (uint i = 0; i < 64u; ++i) {
        uint3 v = base + uint3(i & 3u, (i >> 2) & 3u, i >> 4);
        uint3 slot = bx_storage_voxel(v, pc.voxel_offset);
        uint entry = voxel_map[pc.voxel_map_offset + bx_voxel_index(slot)];
        if (entry < BX_INVALID_BRICK) {
            // Brick boxes are in brixels of the storage slot; the tree is in logical brixels.
            uint2 b = brick_aabbs[entry];
            uint3 shift = (v - slot) * BX_BRICK_CELLS;  // wraps, and the sums below wrap back
            box = bx_union_aabb(box, bx_pack_aabb(bx_unpack_lo(b) + shift, bx_unpack_hi(b) + shift));
        }
        if (entry == BX_VOXEL_UNBUILT) unbuilt = BX_TREE_UNBUILT_BIT;
    }
    box.y |= unbuilt;
    tree[pc.tree_offset + node] = box;
}
