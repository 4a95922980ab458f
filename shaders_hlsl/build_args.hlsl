// build_args: one thread. Turns the build-list count into indirect dispatch arguments for the per-brick
// passes (one group per brick), split into a 2D grid when it exceeds the device's group count limit.
#include "bx_common.hlsli"

[[vk::binding(0, 0)]] RWStructuredBuffer<uint> counters;
[[vk::binding(1, 0)]] RWStructuredBuffer<uint> args;
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

[numthreads(1, 1, 1)]
void main()
{
    uint n = min(counters[BX_COUNTER_BUILD_COUNT], pc.build_capacity);
    counters[BX_COUNTER_BUILD_COUNT] = n;
    uint x = min(n, pc.max_group_count);
    uint y = x == 0u ? 1u : (n + x - 1u) / x;
    args[0] = x;
    args[1] = y;
    args[2] = 1u;
    args[3] = 0u;
    counters[BX_COUNTER_BRICK_GROUPS_X] = max(x, 1u);
}
