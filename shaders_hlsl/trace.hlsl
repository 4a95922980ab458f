// trace: traces a buffer of rays (one thread each) with brixel_trace.hlsli; used by bx_trace, the tests
// and the CLI.
// One pass (pass_trips 0): every ray is traced to its end. A wavefront (bx_trace with a scratch buffer,
// sdk/src/trace.cpp): the first pass takes every ray, later ones the rays the pass before queued; a ray
// that has taken pass_trips steps stops between two bricks, and its state and index go to the other
// queue. SIMD hardware runs a group of lanes until its longest ray ends, so short rays would wait for the
// long ones; each later pass packs the long rays together.
// The field's resources at t0..t4 (brixel_trace.hlsli's default registers), then the pass's own.
#define BX_TRACE_NO_VK_BINDING
#include "brixel_trace.hlsli"
#include "pass_constants.h"

StructuredBuffer<bx_ray> rays : register(t5, space0);
RWStructuredBuffer<bx_hit> hits : register(u0, space0);
// Wavefront scratch (bound to the hits buffer, and never touched, when pass_trips is 0).
RWStructuredBuffer<uint> header : register(u1, space0);            // BX_TRACE_QUEUE_COUNT / _ARGS words
RWStructuredBuffer<bx_trace_state> states : register(u2, space0);  // per ray index
StructuredBuffer<uint> queue_in : register(t6, space0);            // ray indices this pass resumes
RWStructuredBuffer<uint> queue_out : register(u3, space0);         // ray indices stopped in this pass
[[vk::push_constant]] ConstantBuffer<bx_trace_constants> pc;

[numthreads(BX_GROUP_1D, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    // (Branches, not selects: the first pass must not read the scratch, which may be the hits buffer.)
    bool first = pc.queue_in == BX_TRACE_FIRST_PASS;
    uint width = pc.groups_x, count = pc.ray_count;
    if (!first) {
        width = header[BX_TRACE_QUEUE_ARGS + 4u * pc.queue_in + 3u];
        count = header[BX_TRACE_QUEUE_COUNT + pc.queue_in];
    }
    uint i = bx_flat_group(gid, width) * BX_GROUP_1D + tid;
    if (i >= count) return;
    uint ray_index = i;
    if (!first) ray_index = queue_in[i];
    bx_ray ray = rays[ray_index];
    bx_trace_state s;
    if (first) s = bx_trace_begin(pc.cascade_first);
    else s = states[ray_index];
    if (bx_trace_continue(ray.origin, ray.direction, ray.t_min, ray.t_max, pc.cascade_last, pc.max_iterations,
                          pc.pass_trips, s)) {
        bx_hit h;
        h.normal = s.normal;
        h.t = s.t_hit;
        h.brick = s.brick;
        h.iterations = s.iterations;
        h.cascade = s.hit_cascade;
        h.pad0 = 0u;
        hits[ray_index] = h;
    } else {
        states[ray_index] = s;
        uint out_queue = first ? 0u : 1u - pc.queue_in;
        uint at;
        InterlockedAdd(header[BX_TRACE_QUEUE_COUNT + out_queue], 1u, at);
        queue_out[at] = ray_index;
    }
}
