// voxelize.hlsli - the voxelizer, both phases in one SPIR-V module (the phase is a push constant): the
// count and the scatter pipelines are built from the very same code, so the exact test decides alike in
// both (two separately compiled modules could contract floating point differently on a borderline case,
// and a reference counted once but written twice would push out another triangle). One thread per triangle
// (a big triangle's candidates are shared by the group): the triangle's AABB, grown by one brixel, gives its
// candidate voxels (references); the exact triangle/box test against the voxel box grown by one brixel keeps
// the real ones. Only voxels that are not built yet are considered.
//  phase 0: count references per voxel (voxel_count low 31 bits) and flag voxels whose own box (not
//           grown) the triangle touches (bit 31): only those get a brick.
//  phase 1: write the triangle id into the voxel's reference range, reserved by the allocate pass.
#include "bx_common.hlsli"
#include "bx_triangle.hlsli"
#include "pass_constants.h"

StructuredBuffer<uint4> triangles : register(t0, space0);
StructuredBuffer<uint> voxel_map : register(t1, space0);
RWStructuredBuffer<uint> voxel_count : register(u0, space0);
StructuredBuffer<uint> voxel_ref_offset : register(t2, space0);
RWStructuredBuffer<uint> voxel_cursor : register(u1, space0);
RWStructuredBuffer<uint> refs : register(u2, space0);
RWStructuredBuffer<uint> counters : register(u3, space0);
[[vk::push_constant]] ConstantBuffer<bx_cascade_constants> pc;

#define BX_CORE_FLAG 0x80000000u

// A thread tests at most this many candidate voxels of its own triangle; the candidates of bigger triangles
// (up to the whole cascade, 64^3) are shared out over the group's 64 threads. On a GPU that keeps one lane
// from testing a quarter million voxels while the others wait; lavapipe also ends every shader invocation's
// loops after 65535 iterations in all (LP_MAX_TGSI_LOOP_ITERATIONS), which a single thread walking a
// cascade-sized triangle exceeded (docs/shaders.md).
#define BX_OWN_CANDIDATES 512u

// The group's share of the two counters of phase 0 (one global atomic per group, not one per triangle:
// every thread adding to the same counter makes its cache line bounce between cores).
groupshared uint group_triangles;
groupshared uint group_references;
// The shared candidates: per thread its triangle, its candidate box and the running total of the shared
// candidates up to and including its own.
groupshared float3 group_a[BX_GROUP_1D], group_b[BX_GROUP_1D], group_c[BX_GROUP_1D];
groupshared int4 group_box_lo[BX_GROUP_1D];  // xyz: the first candidate voxel (logical), w: the triangle id
groupshared uint4 group_box_n[BX_GROUP_1D];  // xyz: the candidate box's size in voxels
groupshared uint group_shared_end[BX_GROUP_1D];

// One candidate: logical voxel `cell` against triangle t (a, b, c). Returns 1 when the triangle is kept
// for the voxel (counted in phase 0, written in phase 1), else 0.
uint bx_voxelize_candidate(float3 a, float3 b, float3 c, uint t, int3 cell)
{
    const float grow = BX_GATHER_GROW_VOXELS;
    uint v = bx_voxel_index(bx_storage_voxel((uint3)cell, pc.voxel_offset));
    // Phase 0: voxels not built yet; phase 1: voxels this update builds (allocate decided).
    bool open = pc.phase == 0u ? voxel_map[pc.voxel_map_offset + v] == BX_VOXEL_UNBUILT
                               : voxel_ref_offset[v] != 0xFFFFFFFFu;
    float3 vmin = float3(cell + pc.grid_origin);  // exact: integers below 2^24
    if (!open || !bx_triangle_box_overlap(a, b, c, vmin - grow, vmin + 1.0f + grow)) return 0u;
    if (pc.phase == 0u) {
        InterlockedAdd(voxel_count[v], 1u);
        if (bx_triangle_box_overlap(a, b, c, vmin, vmin + 1.0f)) InterlockedOr(voxel_count[v], BX_CORE_FLAG);
    } else {
        uint offset = voxel_ref_offset[v];
        uint slot;
        InterlockedAdd(voxel_cursor[v], 1u, slot);
        if (slot < (voxel_count[v] & ~BX_CORE_FLAG)) refs[offset + slot] = t;
    }
    return 1u;
}

void bx_voxelize(uint3 gid, uint tid)
{
    if (tid == 0u) {
        group_triangles = 0u;
        group_references = 0u;
    }
    uint t = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    // No early returns (the barriers below need every thread): a thread without a triangle in the
    // cascade has no candidates.
    // A split build's triangle buffer holds what transform stored (at most triangle_count).
    uint triangle_count = pc.split != 0u ? min(counters[BX_COUNTER_TRIANGLES_STORED], pc.triangle_count)
                                         : pc.triangle_count;
    bool active = t < triangle_count;
    uint read_t = active ? t : 0u;  // a thread without a triangle reads triangle 0 and stays inactive
    uint4 packed_hi = BX_TRIANGLE_HI(triangles, read_t);
    active = active && !bx_packed_triangle_bad(packed_hi);  // bad triangles are counted by the transform pass
    bx_triangle tri = bx_unpack_triangle(triangles[BX_TRIANGLE_UINT4S * read_t], packed_hi);
    float3 a = tri.a, b = tri.b, c = tri.c;
    // Triangles are in the context's anchored voxel frame; logical voxel v of this cascade spans
    // [grid_origin + v, grid_origin + v + 1] there, and is stored at slot (v + voxel_offset) & 63.
    // The exact test alone decides, so which triangles a voxel gathers depends only on the voxel.
    int3 vlo, vhi;
    bx_candidate_voxels(a, b, c, pc.grid_origin, vlo, vhi);
    // Only the build box (build_args) can hold voxels that are not built yet: candidates outside it are not
    // visited.
    int3 box_lo, box_hi;
    bx_unpack_voxel_box(counters[BX_COUNTER_BUILD_BOX + 0u], counters[BX_COUNTER_BUILD_BOX + 1u], box_lo, box_hi);
    active = active && all(box_lo <= box_hi) && !(any(vhi < box_lo) || any(vlo > box_hi));
    vlo = clamp(vlo, box_lo, box_hi);
    vhi = clamp(vhi, box_lo, box_hi);
    uint3 n = (uint3)(vhi - vlo + 1);
    uint candidates = active ? n.x * n.y * n.z : 0u;
    uint own = candidates <= BX_OWN_CANDIDATES ? candidates : 0u;
    group_a[tid] = a;
    group_b[tid] = b;
    group_c[tid] = c;
    group_box_lo[tid] = int4(vlo, (int)t);
    group_box_n[tid] = uint4(n, 0u);
    group_shared_end[tid] = candidates - own;
    GroupMemoryBarrierWithGroupSync();
    if (tid == 0u) {  // running totals of the shared candidates
        uint sum = 0u;
        for (uint j = 0; j < BX_GROUP_1D; ++j) {
            sum += group_shared_end[j];
            group_shared_end[j] = sum;
        }
    }
    GroupMemoryBarrierWithGroupSync();

    uint kept = 0;
    // The thread's own candidates, in one flat walk of the box (bx_next_voxel).
    int3 cell = vlo;
    for (uint i = 0; i < own; ++i) {
        kept += bx_voxelize_candidate(a, b, c, t, cell);
        bx_next_voxel(cell, vlo, vhi);
    }
    // The shared candidates: thread tid takes every 64th, k = tid, tid + 64, ...; its owner is the first
    // thread whose running total exceeds k (a binary search in six halving steps: BX_GROUP_1D is 64).
    uint total = group_shared_end[BX_GROUP_1D - 1u];
    for (uint k = tid; k < total; k += BX_GROUP_1D) {
        uint owner = 0u;
#define BX_OWNER_STEP(step) owner += group_shared_end[owner + (step) - 1u] <= k ? (step) : 0u;
        BX_OWNER_STEP(32u) BX_OWNER_STEP(16u) BX_OWNER_STEP(8u) BX_OWNER_STEP(4u) BX_OWNER_STEP(2u) BX_OWNER_STEP(1u)
#undef BX_OWNER_STEP
        uint local = k - (owner == 0u ? 0u : group_shared_end[owner - 1u]);
        uint3 box = group_box_n[owner].xyz;
        int4 box_lo = group_box_lo[owner];
        int3 at = box_lo.xyz + int3((int)(local % box.x), (int)(local / box.x % box.y), (int)(local / (box.x * box.y)));
        kept += bx_voxelize_candidate(group_a[owner], group_b[owner], group_c[owner], (uint)box_lo.w, at);
    }
    if (pc.phase == 0u) {
        if (active) InterlockedAdd(group_triangles, 1u);
        if (kept != 0u) InterlockedAdd(group_references, kept);
        GroupMemoryBarrierWithGroupSync();
        if (tid == 0u) {
            if (group_triangles != 0u) InterlockedAdd(counters[BX_COUNTER_TRIANGLES], group_triangles);
            if (group_references != 0u) InterlockedAdd(counters[BX_COUNTER_REFERENCES], group_references);
        }
    }
}
