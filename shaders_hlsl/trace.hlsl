// trace: traces a buffer of rays (one thread each) with brixel_trace.hlsli; used by tests and the CLI.
#define BX_TRACE_SET 0
#define BX_TRACE_BINDING_BASE 0
#include "brixel_trace.hlsli"

[[vk::binding(5, 0)]] StructuredBuffer<bx_ray> rays;
[[vk::binding(6, 0)]] RWStructuredBuffer<bx_hit> hits;
[[vk::push_constant]] ConstantBuffer<bx_trace_constants> pc;

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint i = bx_flat_group(gid, pc.groups_x) * BX_GROUP_1D + tid;
    if (i >= pc.ray_count) return;
    bx_ray ray = rays[i];
    bx_trace_result r = bx_trace_ray(ray.origin, ray.direction, ray.t_min, ray.t_max, pc.cascade_first,
                                     pc.cascade_last, pc.max_iterations);
    bx_hit h;
    h.normal = r.normal;
    h.t = r.t;
    h.brick = r.brick;
    h.iterations = r.iterations;
    h.cascade = r.cascade;
    h.pad0 = 0u;
    hits[i] = h;
}
