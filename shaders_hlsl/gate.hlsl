// gate: one thread per entry of the gate table (the indirect arguments of a build recorded while the
// previous build may have left work). When the previous update left nothing unbuilt (no deferred
// reference, no failed allocation: its counters, read before they are cleared), every entry becomes
// (0, 0, 0) and the build costs only empty dispatches.
#include "bx_common.hlsli"

[[vk::binding(0, 0)]] StructuredBuffer<uint> counters;
[[vk::binding(1, 0)]] RWStructuredBuffer<uint> gate_args;
[[vk::push_constant]] ConstantBuffer<bx_gate_constants> pc;

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint i = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    if (i >= pc.entry_count) return;
    bool pending = counters[BX_COUNTER_REFS_DEFERRED] != 0u || counters[BX_COUNTER_ALLOC_FAILED] != 0u;
    if (pending) return;
    gate_args[4u * i + 0u] = 0u;
    gate_args[4u * i + 1u] = 0u;
    gate_args[4u * i + 2u] = 0u;
}
