// transform: reads one instance's triangles from its vertex and index buffers and writes them, in
// cascade voxel space, to the triangle buffer (32 bytes per triangle, bx_pack_triangle; bad triangles,
// with an index out of range, a non-finite vertex or an edge the format cannot hold, are marked so and
// counted). One thread per triangle.
#include "bx_common.hlsli"
#include "bx_triangle.hlsli"
#include "pass_constants.h"

ByteAddressBuffer vertices : register(t0, space0);
ByteAddressBuffer indices : register(t1, space0);
RWStructuredBuffer<uint4> triangles : register(u0, space0);
RWStructuredBuffer<uint> counters : register(u1, space0);
[[vk::push_constant]] ConstantBuffer<bx_transform_constants> pc;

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

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint t = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    if (t >= pc.triangle_count) return;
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
    uint out_index = BX_TRIANGLE_UINT4S * (pc.triangle_offset + t);
    triangles[out_index + 0u] = lo;
    triangles[out_index + 1u] = hi;
    if (bad) {
        InterlockedAdd(counters[BX_COUNTER_BAD_TRIANGLES], 1u);
    } else if (bx_dot2(cross(stored.b - stored.a, stored.c - stored.a)) == 0.0f) {
        InterlockedAdd(counters[BX_COUNTER_DEGENERATE], 1u);
    }
}
