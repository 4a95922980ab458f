// view: brixel_views.hlsli's debug view of every ray of a buffer (brixel view, view.cpp). It includes the
// trace and views as a user's shader does (one include path, the default declarations at t0..t4) and
// writes per ray the colour (RGBA8) and the value it shows. It runs through the backend table, so it
// declares registers only, as Brixel's passes do (BX_TRACE_NO_VK_BINDING; the compile line maps them).
#define BX_TRACE_NO_VK_BINDING
#include "brixel_trace.hlsli"
#include "brixel_views.hlsli"
#include "view_constants.h"

StructuredBuffer<bx_ray> rays : register(t5, space0);
RWStructuredBuffer<uint4> views : register(u0, space0);  // x: RGBA8 colour (R in the low byte), y: the value,
                                                         // z: the overlay bits drawn
StructuredBuffer<bxlab_view_box> boxes : register(t6, space0);  // BX_OVERLAY_BOXES
[[vk::push_constant]] ConstantBuffer<bxlab_view_constants> pc;

[numthreads(BXLAB_VIEW_GROUP, 1, 1)]
void main(uint3 gid : SV_GroupID, uint tid : SV_GroupIndex)
{
    uint i = (gid.y * pc.groups_x + gid.x) * BXLAB_VIEW_GROUP + tid;
    if (i >= pc.ray_count) return;
    bx_ray ray = rays[i];
    bx_trace_result r = bx_trace_ray(ray.origin, ray.direction, ray.t_min, ray.t_max, 0u, pc.cascade_last,
                                     pc.max_iterations);
    bx_view_params p = bx_view_defaults(pc.max_iterations);
    p.distance_min = pc.distance_min;
    p.distance_range = pc.distance_range;
    p.edge_brixels = pc.edge_brixels;
    p.overlay_angle = pc.overlay_angle;
    bx_view v = bx_view_of(0u, pc.mode, r, ray.origin, ray.direction, p);
    bx_view_overlays(0u, pc.overlays, v, r, ray.origin, ray.direction, ray.t_max, pc.cascade_last, p);
    if ((pc.overlays & BX_OVERLAY_BOXES) != 0u) {
        float t_end = r.t >= 0.0f ? r.t : ray.t_max;
        for (uint b = 0u; b < pc.box_count; ++b)
            bx_view_overlay_box(v, ray.origin, ray.direction, t_end, boxes[b].lo, boxes[b].hi, float3(1.0f, 0.5f, 0.1f),
                                BX_OVERLAY_BOXES, p);
    }
    uint3 c = (uint3)round(saturate(v.colour) * 255.0f);
    views[i] = uint4(c.x | c.y << 8 | c.z << 16 | 255u << 24, v.value, v.overlay, 0u);
}
