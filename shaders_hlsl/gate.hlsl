// gate: one thread per entry of the gate table (the indirect arguments of a build recorded while the
// cascade's previous build may have left work; the 4th uint of an entry is the cascade). When that
// build left nothing unbuilt (its pending counter, read before the build resets it), the entry becomes
// (0, 0, 0) and the build costs only empty dispatches.
#include "bx_common.hlsli"
#include "pass_constants.h"

StructuredBuffer<uint> counters : register(t0, space0);
RWStructuredBuffer<uint> gate_args : register(u0, space0);
[[vk::push_constant]] ConstantBuffer<bx_gate_constants> pc;

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint i = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    if (i >= pc.entry_count) return;
    if (counters[BX_COUNTER_CASCADE_PENDING + gate_args[4u * i + 3u]] != 0u) return;
    gate_args[4u * i + 0u] = 0u;
    gate_args[4u * i + 1u] = 0u;
    gate_args[4u * i + 2u] = 0u;
}
