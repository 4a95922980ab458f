// trace_args: one thread, between two passes of a wavefront trace (trace.hlsl). Turns the count of the
// queue just filled into the indirect arguments of the pass that resumes it, as a 2D grid within the
// device's group count limit (the width goes to the 4th word: trace.hlsl divides by it), and zeroes the
// other queue's count for that pass to fill.
#include "bx_common.hlsli"
#include "pass_constants.h"

RWStructuredBuffer<uint> header : register(u0, space0);
[[vk::push_constant]] ConstantBuffer<bx_trace_args_constants> pc;

[numthreads(1, 1, 1)]
void main()
{
    uint groups = (header[BX_TRACE_QUEUE_COUNT + pc.queue] + BX_GROUP_1D - 1u) / BX_GROUP_1D;
    uint x = min(groups, pc.max_group_count);
    uint at = BX_TRACE_QUEUE_ARGS + 4u * pc.queue;
    header[at + 0u] = x;
    header[at + 1u] = x == 0u ? 0u : (groups + x - 1u) / x;
    header[at + 2u] = 1u;
    header[at + 3u] = max(x, 1u);
    header[BX_TRACE_QUEUE_COUNT + 1u - pc.queue] = 0u;
}
