// build_args: one thread. Turns the build-list count into indirect dispatch arguments for the per-brick
// passes (one group per brick: args[0..3]) and for emit_sdf (one group per heavy brick: args[4..7]), split
// into a 2D grid when it exceeds the device's group count limit; and for brick_aabb (one thread per brick:
// args[8..11]).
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
    // The heavy list (emit_sdf): arguments at args[4..7].
    uint h = min(counters[BX_COUNTER_HEAVY_COUNT], n);
    counters[BX_COUNTER_HEAVY_COUNT] = h;
    uint hx = min(h, pc.max_group_count);
    args[4] = hx;
    args[5] = hx == 0u ? 1u : (h + hx - 1u) / hx;
    args[6] = 1u;
    args[7] = 0u;
    counters[BX_COUNTER_HEAVY_GROUPS_X] = max(hx, 1u);
    // brick_aabb, one thread per build slot: args[8..11].
    uint g = (n + BX_GROUP_1D - 1u) / BX_GROUP_1D;
    uint gx = min(g, pc.max_group_count);
    args[8] = gx;
    args[9] = gx == 0u ? 1u : (g + gx - 1u) / gx;
    args[10] = 1u;
    args[11] = 0u;
    counters[BX_COUNTER_SLOT_GROUPS_X] = max(gx, 1u);
}
