// tree_top: one group of 64 threads. Thread m builds middle node m (4^3 bottom nodes); thread 0 then
// builds the root from the 64 middle nodes. BX_TREE_UNBUILT_BIT is propagated up.
#include "bx_common.hlsli"
#include "pass_constants.h"

RWStructuredBuffer<uint2> tree : register(u0, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

groupshared uint2 middle[64];

[numthreads(64, 1, 1)]
void main(uint tid : SV_GroupIndex)
{
    const uint nb = BX_TREE_BOTTOM_RES;
    uint3 m = uint3(tid & 3u, (tid >> 2) & 3u, tid >> 4);
    uint2 box = uint2(BX_AABB_EMPTY, 0u);
    uint unbuilt = 0u;
    for (uint i = 0; i < 64u; ++i) {
        uint3 b = m * 4u + uint3(i & 3u, (i >> 2) & 3u, i >> 4);
        uint2 child = tree[pc.tree_offset + b.x + nb * (b.y + nb * b.z)];
        unbuilt |= child.y & BX_TREE_UNBUILT_BIT;
        box = bx_union_aabb(box, uint2(child.x, child.y & ~BX_TREE_UNBUILT_BIT));
    }
    box.y |= unbuilt;
    tree[pc.tree_offset + BX_TREE_MIDDLE_BASE + tid] = box;
    middle[tid] = box;
    GroupMemoryBarrierWithGroupSync();
    if (tid == 0u) {
        uint2 root = uint2(BX_AABB_EMPTY, 0u);
        uint root_unbuilt = 0u;
        for (uint j = 0; j < 64u; ++j) {
            root_unbuilt |= middle[j].y & BX_TREE_UNBUILT_BIT;
            root = bx_union_aabb(root, uint2(middle[j].x, middle[j].y & ~BX_TREE_UNBUILT_BIT));
        }
        root.y |= root_unbuilt;
        tree[pc.tree_offset + BX_TREE_ROOT] = root;
    }
}
