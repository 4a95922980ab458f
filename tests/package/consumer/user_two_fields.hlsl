// A user's compute shader that reaches two fields through its own accessors (BX_TRACE_USER_ACCESSORS):
// field 0 in set 1, field 1 in set 2, each at bindings 0..4 (any scheme would do; D3D12 registers here
// only annotate), and keeps the nearer hit of the two.
#define BX_HLSL
#include "brixel_shared.h"

[[vk::binding(0, 1)]] StructuredBuffer<bx_cascade_info> near_cascades : register(t0, space1);
[[vk::binding(1, 1)]] StructuredBuffer<uint> near_voxels : register(t1, space1);
[[vk::binding(2, 1)]] StructuredBuffer<uint2> near_boxes : register(t2, space1);
[[vk::binding(3, 1)]] StructuredBuffer<uint2> near_tree : register(t3, space1);
[[vk::binding(4, 1)]] Texture3D<float> near_atlas : register(t4, space1);
[[vk::binding(0, 2)]] StructuredBuffer<bx_cascade_info> far_cascades : register(t0, space2);
[[vk::binding(1, 2)]] StructuredBuffer<uint> far_voxels : register(t1, space2);
[[vk::binding(2, 2)]] StructuredBuffer<uint2> far_boxes : register(t2, space2);
[[vk::binding(3, 2)]] StructuredBuffer<uint2> far_tree : register(t3, space2);
[[vk::binding(4, 2)]] Texture3D<float> far_atlas : register(t4, space2);

bx_cascade_info bx_field_cascade(uint field, uint index) { return field == 0u ? near_cascades[index] : far_cascades[index]; }
uint bx_field_voxel(uint field, uint index) { return field == 0u ? near_voxels[index] : far_voxels[index]; }
uint2 bx_field_brick_aabb(uint field, uint index) { return field == 0u ? near_boxes[index] : far_boxes[index]; }
uint2 bx_field_tree(uint field, uint index) { return field == 0u ? near_tree[index] : far_tree[index]; }
float bx_field_atlas(uint field, int3 texel)
{
    return field == 0u ? near_atlas.Load(int4(texel, 0)) : far_atlas.Load(int4(texel, 0));
}
uint3 bx_field_atlas_size(uint field)
{
    uint3 size;
    if (field == 0u) near_atlas.GetDimensions(size.x, size.y, size.z);
    else far_atlas.GetDimensions(size.x, size.y, size.z);
    return size;
}
#define BX_TRACE_USER_ACCESSORS
#include "brixel_trace.hlsli"

[[vk::binding(0, 0)]] RWStructuredBuffer<float> out_t : register(u0, space0);

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    float3 o = float3(0.0f, 0.0f, -2.0f), d = float3(0.0f, 0.0f, 1.0f);
    bx_trace_result a = bx_trace_ray_field(0u, o, d, 0.0f, 10.0f, 0, 0, 512);
    bx_trace_result b = bx_trace_ray_field(1u, o, d, 0.0f, 10.0f, 0, 0, 512);
    out_t[id.x] = a.t < 0.0f ? b.t : (b.t < 0.0f ? a.t : min(a.t, b.t));
}
