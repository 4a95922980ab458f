// build_args: one thread, in five phases (the phase is a push constant).
//  phase 0, after allocate: turns the build-list count into indirect dispatch arguments for the per-brick
//    passes (one group per brick: args[0..3]) and for emit_heavy (one group per heavy brick: args[4..7]),
//    split into a 2D grid when it exceeds the device's group count limit; and for brick_aabb (one thread
//    per brick: args[8..11]).
//  phase 1, first of a cascade build: the build box, the voxels the build visits: the box of the voxels
//    this update invalidated (pc.build_min .. pc.build_max) and the box of those the cascade's last build
//    left unbuilt (its pending box, moved by the scroll since), which it then empties for allocate to
//    grow again; and allocate's arguments (one thread per voxel of the box: args[12..15]). Only voxels in
//    the box can be unbuilt, so voxelize and allocate need not visit the rest of the cascade.
//  phases 2-4, a split build only (the cascade's triangles exceed the triangle buffer), each after
//    transform counted the triangles that reach unbuilt voxels at its level (histogram 1-3): the part of
//    the build box to build, whose triangles fit. Phase 2 takes the longest run of whole slabs (z) from
//    the box's first; when that run holds no triangle (its unbuilt voxels need none) and stops before the
//    box's end, because the next slab alone does not fit, phase 3 looks at that slab's rows (y), and phase
//    4 likewise at the voxels (x) of its first row that does not fit alone; going on to a level gives
//    its transform dispatches their groups (BX_SPLIT_ARGS_FIRST), which have none otherwise. The rest of
//    the box goes to the pending box, for later updates. A split build so builds at least one voxel that
//    triangles reach, unless the triangles of that one voxel exceed the buffer: then it builds only voxels
//    that no triangle reaches, and the cascade stays pending (brixel.h states the bound).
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

// The build box lo..hi (n voxels per axis; all 0: none) and allocate's arguments.
void set_build_box(int3 lo, uint3 n)
{
    bool any = all(n > 0u);
    n = any ? n : uint3(0u, 0u, 0u);
    counters[BX_COUNTER_BUILD_BOX + 0u] = bx_pack_box_word((uint3)lo);
    // allocate's groups: one per line of voxels along the box's longest axis (a thread per voxel of the
    // line, at most 64), over the other two axes (lower first).
    uint axis = n.x >= n.y && n.x >= n.z ? 0u : (n.y >= n.z ? 1u : 2u);
    counters[BX_COUNTER_BUILD_BOX + 1u] = bx_pack_box_word(n) | (axis << 24);
    args[12u] = any ? (axis == 0u ? n.y : n.x) : 0u;
    args[13u] = any ? (axis == 2u ? n.y : n.z) : 0u;
    args[14u] = any ? 1u : 0u;
    args[15u] = 0u;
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
    bool any = p_any || b_any;
    set_build_box(lo, any ? (uint3)(hi - lo + 1) : uint3(0u, 0u, 0u));
    counters[BX_COUNTER_SPLIT_LEVEL] = 1u;
    // Empty (lowest above highest): allocate grows it by the voxels it leaves unbuilt.
    counters[pending + 0u] = BX_CASCADE_RES;
    counters[pending + 1u] = BX_CASCADE_RES;
    counters[pending + 2u] = BX_CASCADE_RES;
    counters[pending + 3u] = 0u;
    counters[pending + 4u] = 0u;
    counters[pending + 5u] = 0u;
}

// The last bin k of histogram `level` from bin `from` to `to` (inclusive) whose running sum from `from`
// stays within the triangle buffer (from - 1: not even bin `from`). sum: that running sum; total: all
// the bins' sum.
int last_fitting(uint level, int from, int to, out uint sum, out uint total)
{
    sum = 0u;
    total = 0u;
    int k = from - 1;
    for (int i = from; i <= to; ++i) {
        total += counters[BX_COUNTER_HISTOGRAM + (level - 1u) * BX_CASCADE_RES + (uint)i];
        if (total <= pc.triangle_capacity && k == i - 1) {
            k = i;
            sum = total;
        }
    }
    return k;
}

// Phase 2 + level - 1: the choice at `level` (1 slabs, 2 rows of slab SPLIT_AT.z, 3 voxels of row
// SPLIT_AT.zy), or the next level.
void split_build_box(uint level)
{
    if (counters[BX_COUNTER_SPLIT_LEVEL] != level) return;  // chosen at a lower level
    int3 lo, hi;
    bx_unpack_voxel_box(counters[BX_COUNTER_BUILD_BOX + 0u], counters[BX_COUNTER_BUILD_BOX + 1u], lo, hi);
    counters[BX_COUNTER_SPLIT_LEVEL] = 0u;
    counters[BX_COUNTER_TRIANGLES_STORED] = 0u;
    counters[BX_COUNTER_SPLIT_STORE_LIMIT] = 0u;
    if (any(lo > hi)) return;
    int3 at = (int3)bx_unpack_box_word(counters[BX_COUNTER_SPLIT_AT]);
    uint axis = 3u - level;  // z, y, x
    int from = lo[axis], to = hi[axis];
    uint sum, total;
    int k = last_fitting(level, from, to, sum, total);
    if (level == 1u) counters[BX_COUNTER_SPLIT_TOTAL] = total;
    if (sum == 0u && k < to && level < 3u) {  // the next slab (row) alone does not fit: look inside it
        at[axis] = k + 1;
        counters[BX_COUNTER_SPLIT_AT] = bx_pack_box_word((uint3)at);
        counters[BX_COUNTER_SPLIT_LEVEL] = level + 1u;
        // The next level's transform dispatches get their groups (they have none unless it is reached).
        for (uint i = 0u; i < pc.split_instances; ++i)
            for (uint c = 0u; c < 3u; ++c) args[BX_SPLIT_ARGS_AT(i, level + 1u) + c] = args[BX_SPLIT_ARGS_AT(i, 1u) + c];
        return;
    }
    // The part: bins from..k of this level's axis, within the slab (and row) of the levels before.
    int3 part_lo = lo, part_hi = hi;
    if (level >= 2u) part_lo.z = part_hi.z = at.z;
    if (level == 3u) part_lo.y = part_hi.y = at.y;
    part_hi[axis] = k;
    set_build_box(part_lo, all(part_hi >= part_lo) ? (uint3)(part_hi - part_lo + 1) : uint3(0u, 0u, 0u));
    counters[BX_COUNTER_SPLIT_STORE_LIMIT] = sum;
    uint all_triangles = counters[BX_COUNTER_SPLIT_TOTAL];
    if (all_triangles > sum) InterlockedAdd(counters[BX_COUNTER_TRIANGLES_DEFERRED], all_triangles - sum);
    if (level == 1u && k == to) return;  // the part is the box
    // The rest: the slabs after the part, or (a part inside a slab) the whole box, which bounds it.
    uint cascade = pc.voxel_map_offset / BX_CASCADE_VOXELS;
    uint pending = BX_COUNTER_PENDING_BOX + 6u * cascade;
    int rest_z = level == 1u ? k + 1 : lo.z;
    counters[pending + 0u] = (uint)lo.x;
    counters[pending + 1u] = (uint)lo.y;
    counters[pending + 2u] = (uint)rest_z;
    counters[pending + 3u] = (uint)hi.x;
    counters[pending + 4u] = (uint)hi.y;
    counters[pending + 5u] = (uint)hi.z;
    counters[BX_COUNTER_CASCADE_PENDING + cascade] += 1u;
}

[numthreads(1, 1, 1)]
void main()
{
    if (pc.phase == 1u)
        build_box();
    else if (pc.phase >= 2u)
        split_build_box(pc.phase - 1u);
    else
        brick_args();
}
