// init_free_list: puts every brick id of the atlas into the free list (a stack), lowest ids on top.
#include "bx_common.hlsli"
#include "pass_constants.h"

RWStructuredBuffer<uint> counters : register(u0, space0);
RWStructuredBuffer<uint> free_list : register(u1, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint i = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    if (i == 0) counters[BX_COUNTER_FREE_COUNT] = pc.brick_capacity;
    if (i < pc.brick_capacity) free_list[i] = pc.brick_capacity - 1u - i;
}
