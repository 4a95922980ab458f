// transform: reads one instance's triangles from its vertex and index buffers and writes them, in
// cascade voxel space, to the triangle buffer (32 bytes per triangle, bx_pack_triangle; bad triangles,
// with an index out of range, a non-finite vertex or an edge the format cannot hold, are marked so and
// counted). One thread per triangle.
// A split build (the cascade's triangles exceed the triangle buffer) records it four times per instance:
// phases 1-3 count, level by level, the triangles that reach unbuilt voxels of the build box into a
// histogram (below), from which build_args chooses the part of the box whose triangles fit; phase 4
// appends the triangles that reach unbuilt voxels of that part. Phases 2 and 3 get groups only when the
// choice goes on to their level (build_args). All four decide by the candidate voxels of
// the stored triangle, as the voxelizer does, so every triangle that a voxel of the part gathers is stored;
// the voxel map does not change between them, so phase 4 stores at most what its level counted.
#include "bx_common.hlsli"
#include "bx_triangle.hlsli"
#include "pass_constants.h"

ByteAddressBuffer vertices : register(t0, space0);
ByteAddressBuffer indices : register(t1, space0);
RWStructuredBuffer<uint4> triangles : register(u0, space0);
RWStructuredBuffer<uint> counters : register(u1, space0);
StructuredBuffer<uint> voxel_map : register(t2, space0);
[[vk::push_constant]] ConstantBuffer<bx_transform_constants> pc;

// The most candidate voxels a triangle's walk visits (one per iteration, within lavapipe's 65535
// iterations per invocation; on a GPU a cost only big triangles pay, only in split builds). A slab holds
// 64 x 64 voxels, so the walks of levels 2 and 3, within one slab, are always made.
#define BX_SPLIT_WALK_VOXELS 4096u

uint load_index(uint i)
{
    if (pc.index_format == 16u) {
        uint addr = pc.index_offset + i * 2u;
        uint word = indices.Load(addr & ~3u);
        return (addr & 2u) ? (word >> 16) : (word & 0xFFFFu);
    }
    return indices.Load(pc.index_offset + i * 4u);
}

float3 load_vertex(uint i)
{
    float3 v = asfloat(vertices.Load3(pc.vertex_offset + i * pc.vertex_stride)) - pc.anchor.xyz;
    return float3(dot(pc.row0.xyz, v) + pc.row0.w, dot(pc.row1.xyz, v) + pc.row1.w, dot(pc.row2.xyz, v) + pc.row2.w);
}

// The candidate voxels lo..hi (logical, within the grid) of a triangle: whether one is unbuilt, and the
// first such in (z, y, x) order (u). Over BX_SPLIT_WALK_VOXELS candidates (a triangle about the size of
// the cascade) the walk is not made: it is taken to reach lo, unbuilt or not (counted where it may not be
// needed; a level-1 part's slabs leave the pending box, so such a count cannot hold a build in place:
// docs/cascades.md).
bool bx_first_unbuilt(int3 lo, int3 hi, out int3 u)
{
    u = lo;
    if (any(lo > hi)) return false;
    uint3 n = (uint3)(hi - lo + 1);
    uint count = n.x * n.y * n.z;
    if (count > BX_SPLIT_WALK_VOXELS) return true;
    int3 cell = lo;
    for (uint i = 0; i < count; ++i) {
        uint v = bx_voxel_index(bx_storage_voxel((uint3)cell, pc.voxel_offset));
        if (voxel_map[pc.voxel_map_offset + v] == BX_VOXEL_UNBUILT) {
            u = cell;
            return true;
        }
        bx_next_voxel(cell, lo, hi);
    }
    return false;
}

// Phases 1-3: a triangle whose candidate voxels within the build box are lo..hi, counted at level
// pc.phase: 1 in the bin of the first slab (z) where it reaches an unbuilt voxel, 2 of those in slab
// SPLIT_AT.z by row (y), 3 of those in row SPLIT_AT.zy by voxel (x). The triangles that reach unbuilt voxels
// of the slabs (rows, voxels) up to k are then the sum of the bins up to k.
void bx_count_triangle(int3 lo, int3 hi)
{
    int3 at = (int3)bx_unpack_box_word(counters[BX_COUNTER_SPLIT_AT]);
    if (pc.phase >= 2u) lo.z = max(lo.z, at.z), hi.z = min(hi.z, at.z);
    if (pc.phase == 3u) lo.y = max(lo.y, at.y), hi.y = min(hi.y, at.y);
    int3 u;
    if (!bx_first_unbuilt(lo, hi, u)) return;
    uint bin = pc.phase == 1u ? (uint)u.z : (pc.phase == 2u ? (uint)u.y : (uint)u.x);
    InterlockedAdd(counters[BX_COUNTER_HISTOGRAM + (pc.phase - 1u) * BX_CASCADE_RES + bin], 1u);
}

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint t = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    if (t >= pc.triangle_count) return;
    if (pc.phase >= 1u && pc.phase <= 3u && counters[BX_COUNTER_SPLIT_LEVEL] != pc.phase) return;  // chosen
    uint i0 = load_index(3u * t + 0u);
    uint i1 = load_index(3u * t + 1u);
    uint i2 = load_index(3u * t + 2u);
    float3 a = float3(0.0f, 0.0f, 0.0f), b = a, c = a;
    bool bad = i0 >= pc.vertex_count || i1 >= pc.vertex_count || i2 >= pc.vertex_count;
    if (!bad) {
        a = load_vertex(i0);
        b = load_vertex(i1);
        c = load_vertex(i2);
        bad = !(bx_vertex_finite(a) && bx_vertex_finite(b) && bx_vertex_finite(c));
    }
    if (bad) a = b = c = float3(0.0f, 0.0f, 0.0f);  // a bad triangle is stored as a point at 0, marked bad
    uint4 lo, hi;
    bx_triangle stored = bx_pack_triangle(a, b, c, bad, lo, hi);
    bad = bx_packed_triangle_bad(hi);
    uint stored_index = pc.triangle_offset + t;
    if (pc.phase != 0u) {
        if (bad) {  // counted once, by phase 4
            if (pc.phase == 4u) InterlockedAdd(counters[BX_COUNTER_BAD_TRIANGLES], 1u);
            return;
        }
        // The triangle as the voxelizer will read it, and its candidate voxels within the build box.
        bx_triangle s = bx_unpack_triangle(lo, hi);
        int3 vlo, vhi, box_lo, box_hi;
        bx_candidate_voxels(s.a, s.b, s.c, pc.grid_origin, vlo, vhi);
        bx_unpack_voxel_box(counters[BX_COUNTER_BUILD_BOX + 0u], counters[BX_COUNTER_BUILD_BOX + 1u], box_lo, box_hi);
        vlo = max(vlo, box_lo);
        vhi = min(vhi, box_hi);
        if (pc.phase <= 3u) {
            bx_count_triangle(vlo, vhi);
            return;
        }
        int3 u;
        if (!bx_first_unbuilt(vlo, vhi, u)) return;
        InterlockedAdd(counters[BX_COUNTER_TRIANGLES_STORED], 1u, stored_index);
        if (stored_index >= counters[BX_COUNTER_SPLIT_STORE_LIMIT]) return;  // never: the part's count
        if (bx_dot2(cross(stored.b - stored.a, stored.c - stored.a)) == 0.0f)
            InterlockedAdd(counters[BX_COUNTER_DEGENERATE], 1u);
        triangles[BX_TRIANGLE_UINT4S * stored_index + 0u] = lo;
        triangles[BX_TRIANGLE_UINT4S * stored_index + 1u] = hi;
        return;
    }
    uint out_index = BX_TRIANGLE_UINT4S * stored_index;
    triangles[out_index + 0u] = lo;
    triangles[out_index + 1u] = hi;
    if (bad) {
        InterlockedAdd(counters[BX_COUNTER_BAD_TRIANGLES], 1u);
    } else if (bx_dot2(cross(stored.b - stored.a, stored.c - stored.a)) == 0.0f) {
        InterlockedAdd(counters[BX_COUNTER_DEGENERATE], 1u);
    }
}
