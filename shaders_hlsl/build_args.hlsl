// build_args: one thread. Turns the build-list count into indirect dispatch arguments for the per-brick
// passes (one group per brick: args[0..3]) and for emit_heavy (one group per heavy brick: args[4..7]), split
// into a 2D grid when it exceeds the device's group count limit; and for brick_aabb (one thread per brick:
// args[8..11]).
#include "bx_common.hlsli"
#include "pass_constants.h"

RWStructuredBuffer<uint> counters : register(u0, space0);
RWStructuredBuffer<uint> args : register(u1, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

// Arguments of `groups` groups at args[at..at+3], as a 2D grid within the limit; the grid width goes to
// counter `width_counter` (at least 1, the passes divide by it).
void write_args(uint at, uint groups, uint width_counter)
{
    uint x = min(groups, pc.max_group_count);
    args[at + 0u] = x;
    args[at + 1u] = x == 0u ? 1u : (groups + x - 1u) / x;
    args[at + 2u] = 1u;
    args[at + 3u] = 0u;
    counters[width_counter] = max(x, 1u);
}

[numthreads(1, 1, 1)]
void main()
{
    uint n = min(counters[BX_COUNTER_BUILD_COUNT], pc.build_capacity);
    counters[BX_COUNTER_BUILD_COUNT] = n;
    write_args(0u, n, BX_COUNTER_BRICK_GROUPS_X);
    uint h = min(counters[BX_COUNTER_HEAVY_COUNT], n);  // the heavy list (emit_heavy)
    counters[BX_COUNTER_HEAVY_COUNT] = h;
    write_args(4u, h, BX_COUNTER_HEAVY_GROUPS_X);
    write_args(8u, (n + BX_GROUP_1D - 1u) / BX_GROUP_1D, BX_COUNTER_SLOT_GROUPS_X);  // brick_aabb
}
