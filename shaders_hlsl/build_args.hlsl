// build_args: one thread, in two phases (the phase is a push constant).
//  phase 0, after allocate: turns the build-list count into indirect dispatch arguments for the per-brick
//    passes (one group per brick: args[0..3]) and for emit_heavy (one group per heavy brick: args[4..7]),
//    split into a 2D grid when it exceeds the device's group count limit; and for brick_aabb (one thread
//    per brick: args[8..11]).
//  phase 1, first of a cascade build: the build box, the voxels the build visits: the box of the voxels
//    this update invalidated (pc.build_min .. pc.build_max) and the box of those the cascade's last build
//    left unbuilt (its pending box, moved by the scroll since), which it then empties for allocate to
//    grow again; and allocate's arguments (one thread per voxel of the box: args[12..15]). Only voxels in
//    the box can be unbuilt, so voxelize and allocate need not visit the rest of the cascade.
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

void brick_args()
{
    uint n = min(counters[BX_COUNTER_BUILD_COUNT], pc.build_capacity);
    counters[BX_COUNTER_BUILD_COUNT] = n;
    write_args(0u, n, BX_COUNTER_BRICK_GROUPS_X);
    uint h = min(counters[BX_COUNTER_HEAVY_COUNT], n);  // the heavy list (emit_heavy)
    counters[BX_COUNTER_HEAVY_COUNT] = h;
    write_args(4u, h, BX_COUNTER_HEAVY_GROUPS_X);
    write_args(8u, (n + BX_GROUP_1D - 1u) / BX_GROUP_1D, BX_COUNTER_SLOT_GROUPS_X);  // brick_aabb
}

void build_box()
{
    const int top = (int)BX_CASCADE_RES - 1;
    uint pending = BX_COUNTER_PENDING_BOX + 6u * (pc.voxel_map_offset / BX_CASCADE_VOXELS);
    int3 p_lo = int3(counters[pending + 0u], counters[pending + 1u], counters[pending + 2u]) - pc.pending_shift;
    int3 p_hi = int3(counters[pending + 3u], counters[pending + 4u], counters[pending + 5u]) - pc.pending_shift;
    p_lo = max(p_lo, 0);  // what the scroll moved out of the grid is gone
    p_hi = min(p_hi, top);
    int3 b_lo = (int3)pc.build_min, b_hi = (int3)pc.build_max;
    bool p_any = all(p_lo <= p_hi), b_any = all(b_lo <= b_hi);
    int3 lo = p_any ? (b_any ? min(p_lo, b_lo) : p_lo) : b_lo;
    int3 hi = p_any ? (b_any ? max(p_hi, b_hi) : p_hi) : b_hi;
    uint3 n = (p_any || b_any) ? (uint3)(hi - lo + 1) : uint3(0u, 0u, 0u);
    counters[BX_COUNTER_BUILD_BOX + 0u] = bx_pack_box_word((uint3)lo);
    // allocate's groups: one per line of voxels along the box's longest axis (a thread per voxel of the
    // line, at most 64), over the other two axes (lower first).
    uint axis = n.x >= n.y && n.x >= n.z ? 0u : (n.y >= n.z ? 1u : 2u);
    counters[BX_COUNTER_BUILD_BOX + 1u] = bx_pack_box_word(n) | (axis << 24);
    // Empty (lowest above highest): allocate grows it by the voxels it leaves unbuilt.
    counters[pending + 0u] = BX_CASCADE_RES;
    counters[pending + 1u] = BX_CASCADE_RES;
    counters[pending + 2u] = BX_CASCADE_RES;
    counters[pending + 3u] = 0u;
    counters[pending + 4u] = 0u;
    counters[pending + 5u] = 0u;
    bool any = p_any || b_any;
    args[12u] = any ? (axis == 0u ? n.y : n.x) : 0u;
    args[13u] = any ? (axis == 2u ? n.y : n.z) : 0u;
    args[14u] = any ? 1u : 0u;
    args[15u] = 0u;
}

[numthreads(1, 1, 1)]
void main()
{
    if (pc.phase == 1u)
        build_box();
    else
        brick_args();
}
