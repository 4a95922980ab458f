// A user shader that traces the field through the default declaration block of brixel_trace.hlsli,
// moved to set 2, bindings 3..7, by its two macros (compiled and validated only; user_trace.hlsl is the
// one the consumer runs).
#define BX_TRACE_SET 2
#define BX_TRACE_BINDING_BASE 3
#include "brixel_trace.hlsli"

[[vk::binding(0, 0)]] RWStructuredBuffer<float> out_t;

[numthreads(64, 1, 1)]
void main(uint3 id : SV_DispatchThreadID)
{
    bx_trace_result r = bx_trace_ray(float3(0.0f, 0.0f, -2.0f), float3(0.0f, 0.0f, 1.0f), 0.0f, 10.0f, 0, 0, 512);
    out_t[id.x] = r.t;
}
