// The consumer's trace shader: one thread per ray of its own ray buffer, traced through Brixel's field
// with bx_trace_ray, one bx_hit written per ray. The consumer's bindings are its own, reached through
// BX_TRACE_USER_ACCESSORS:
//   set 0: binding 0 the rays (bx_ray), binding 1 the hits (bx_hit), written;
//   set 1: the five resources of bx_get_trace_resources, in the consumer's order: binding 0 the atlas,
//          1 the cascades, 2 the voxel map, 3 the brick boxes, 4 the tree;
//   push constants: the ray count and the trace parameters, the same that bx_trace_desc takes.
// The hit is filled field by field as Brixel's own trace pass (trace.hlsl) fills it, so the consumer can
// compare the two buffers byte for byte.
#define BX_HLSL
#include "brixel_shared.h"

[[vk::binding(0, 1)]] Texture3D<float> field_atlas;
[[vk::binding(1, 1)]] StructuredBuffer<bx_cascade_info> field_cascades;
[[vk::binding(2, 1)]] StructuredBuffer<uint> field_voxels;
[[vk::binding(3, 1)]] StructuredBuffer<uint2> field_brick_boxes;
[[vk::binding(4, 1)]] StructuredBuffer<uint2> field_tree;

bx_cascade_info bx_field_cascade(uint field, uint index) { return field_cascades[index]; }
uint bx_field_voxel(uint field, uint index) { return field_voxels[index]; }
uint2 bx_field_brick_aabb(uint field, uint index) { return field_brick_boxes[index]; }
uint2 bx_field_tree(uint field, uint index) { return field_tree[index]; }
float bx_field_atlas(uint field, int3 texel) { return field_atlas.Load(int4(texel, 0)); }
uint3 bx_field_atlas_size(uint field)
{
    uint3 size;
    field_atlas.GetDimensions(size.x, size.y, size.z);
    return size;
}
#define BX_TRACE_USER_ACCESSORS
#include "brixel_trace.hlsli"

[[vk::binding(0, 0)]] StructuredBuffer<bx_ray> rays;
[[vk::binding(1, 0)]] RWStructuredBuffer<bx_hit> hits;

struct trace_constants {
    uint ray_count;
    uint cascade_first;
    uint cascade_last;
    uint max_iterations;
};
[[vk::push_constant]] ConstantBuffer<trace_constants> pc;

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    if (id.x >= pc.ray_count) return;
    bx_ray ray = rays[id.x];
    bx_trace_result r = bx_trace_ray(ray.origin, ray.direction, ray.t_min, ray.t_max, pc.cascade_first,
                                     pc.cascade_last, pc.max_iterations);
    bx_hit h;
    h.normal = r.normal;
    h.t = r.t;
    h.brick = r.brick;
    h.iterations = r.iterations;
    h.cascade = r.cascade;
    h.pad0 = 0u;
    hits[id.x] = h;
}
