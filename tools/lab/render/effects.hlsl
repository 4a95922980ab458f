// effects: brixel_effects.hlsli's ambient occlusion and soft shadow at every point of a buffer (brixel
// render, effects.cpp). Like the view pass it is written as a user's shader (one include path, the
// default declarations at t0..t4) and declares registers only (BX_TRACE_NO_VK_BINDING).
#define BX_TRACE_NO_VK_BINDING
#include "brixel_trace.hlsli"
#include "brixel_effects.hlsli"
#include "effects_constants.h"

StructuredBuffer<bxlab_effect_point> points : register(t5, space0);
RWStructuredBuffer<float2> shading : register(u0, space0);  // x: ambient occlusion, y: soft shadow
[[vk::push_constant]] ConstantBuffer<bxlab_effects_constants> pc;

[numthreads(BXLAB_EFFECTS_GROUP, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint i = (gid.y * pc.groups_x + gid.x) * BXLAB_EFFECTS_GROUP + tid;
    if (i >= pc.point_count) return;
    bxlab_effect_point q = points[i];
    bx_effect_params p = bx_effect_defaults(pc.cascade_last, pc.ao_distance, pc.light_radius);
    p.max_iterations = pc.max_iterations;
    p.bias_brixels = pc.bias_brixels;
    p.ao_samples = pc.ao_samples;
    p.shadow_samples = pc.shadow_samples;
    float2 jitter = float2(q.jitter_x, q.jitter_y);
    float2 s = float2(0.0f, 0.0f);
    if ((pc.effects & BXLAB_EFFECT_AO) != 0u) s.x = bx_ambient_occlusion(0u, q.position, q.normal, jitter, p);
    if ((pc.effects & BXLAB_EFFECT_SHADOW) != 0u)
        s.y = bx_soft_shadow(0u, q.position, q.normal, pc.light_centre, jitter, p);
    shading[i] = s;
}
