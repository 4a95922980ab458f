// brixel_effects.hlsli - ambient occlusion, soft shadows and visibility from Brixel's field, for your own
// HLSL shader: the answers a renderer shades a surface point with (a G-buffer texel: its world position
// and normal), computed by tracing rays through the field.
//
// Usage (the same include path as brixel_trace.hlsli, Brixel_HLSL_DIR):
//     #include "brixel_trace.hlsli"     // first: the effects trace through its accessors
//     #include "brixel_effects.hlsli"
//     bx_effect_params ep = bx_effect_defaults(cascade_count - 1, ao_distance, light_radius);
//     float2 jitter = ...;                                    // per pixel, uniform in [0, 1)^2
//     float ao = bx_ambient_occlusion(0, position, normal, jitter, ep);            // 1: unoccluded
//     float lit = bx_soft_shadow(0, position, normal, light_centre, jitter, ep);   // 1: fully lit
//     bool seen = bx_visible(0, a, b, ep);
//
// What each returns (the quantity Embree's reference of `brixel render` estimates with 256 random samples):
//     bx_ambient_occlusion  the fraction of the cosine-weighted hemisphere around `normal` whose rays leave
//                           `position` without meeting the field within ep.ao_distance (world).
//     bx_soft_shadow        the fraction of a spherical light (centre, ep.light_radius: its disk facing the
//                           point, sampled uniformly) that `position` sees; light points below the tangent
//                           plane count as hidden (the surface shadows itself).
//     bx_visible            whether the segment a -> b misses the field (hard visibility; a and b off any
//                           surface by a brixel or more, as the effect rays start); each shadow ray is one.
// Each estimate takes ep.ao_samples / ep.shadow_samples rays on a stratified pattern (a Fibonacci
// lattice on the unit square) shifted by `jitter`: with a different jitter per pixel the error of a few
// samples becomes fine noise instead of banding, and the mean over pixels is unbiased.
// Cost: one bx_trace_ray per sample (AO rays end at ep.ao_distance, shadow rays at the light), each with at
// most ep.max_iterations steps, plus a loop over the cascades per call to find the point's brixel size.
//
// Every effect ray starts ep.bias_brixels brixels (of the finest cascade around the point) off the surface
// along the normal: the field cannot tell the surface a ray leaves from one a fraction of a brixel away
// (bx_ray.t_min), so a ray that started on it could stop on its own surface.
#ifndef BRIXEL_EFFECTS_HLSLI
#define BRIXEL_EFFECTS_HLSLI

struct bx_effect_params {
    uint cascade_last;     // effect rays walk cascades 0 .. cascade_last
    uint max_iterations;   // steps per effect ray (bx_trace_ray's limit)
    float bias_brixels;    // start offset of every effect ray along the normal (brixels), > 0
    uint ao_samples;       // AO rays per call, >= 1 (cost: that many traces)
    float ao_distance;     // world: how far an occluder counts for AO, > 0
    uint shadow_samples;   // shadow rays per call, >= 1 (cost: that many traces)
    float light_radius;    // world: radius of the spherical light, >= 0 (0: a point light, hard shadows)
};

// The defaults `brixel render` uses (docs/effects.md: the speed/error sweep they were chosen from).
bx_effect_params bx_effect_defaults(uint cascade_last, float ao_distance, float light_radius)
{
    bx_effect_params p;
    p.cascade_last = cascade_last;
    p.max_iterations = 128u;
    p.bias_brixels = 1.0f;
    p.ao_samples = 32u;
    p.ao_distance = ao_distance;
    p.shadow_samples = 16u;
    p.light_radius = light_radius;
    return p;
}

// World size of a brixel of the finest cascade (0 .. cascade_last) whose box holds p; that of cascade_last
// when none does.
float bx_effect_brixel_size(uint field, float3 p, uint cascade_last)
{
    const float res = (float)BX_CASCADE_RES;
    for (uint c = 0u; c < cascade_last; ++c) {
        bx_cascade_info info = bx_field_cascade(field, c);
        float3 g = (p - info.grid_min) / info.voxel_size;
        if ((info.flags & BX_CASCADE_INFO_VALID) != 0u && all(g >= float3(0.0f, 0.0f, 0.0f)) &&
            all(g < float3(res, res, res)))
            return info.voxel_size / (float)BX_BRICK_CELLS;
    }
    return bx_field_cascade(field, cascade_last).voxel_size / (float)BX_BRICK_CELLS;
}

// Sample i of n of the stratified pattern on [0, 1)^2, shifted by jitter (Fibonacci lattice: one sample
// per row of height 1/n, columns spread by the golden ratio).
float2 bx_effect_sample(uint i, uint n, float2 jitter)
{
    return frac(float2(((float)i + 0.5f) / (float)n, (float)i * 0.6180339887f) + jitter);
}

// Two unit vectors that make a right-handed frame with unit n.
void bx_effect_frame(float3 n, out float3 t, out float3 b)
{
    float s = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (s + n.z);
    float c = n.x * n.y * a;
    t = float3(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
    b = float3(c, s + n.y * n.y * a, -n.y);
}

// True when the ray from `origin` along unit `direction` meets the field before `length` (world).
bool bx_effect_blocked(uint field, float3 origin, float3 direction, float length, bx_effect_params p)
{
    bx_trace_result r = bx_trace_ray_field(field, origin, direction, 0.0f, length, 0u, p.cascade_last,
                                           p.max_iterations);
    return r.t >= 0.0f;
}

float bx_ambient_occlusion(uint field, float3 position, float3 normal, float2 jitter, bx_effect_params p)
{
    float3 t, b;
    bx_effect_frame(normal, t, b);
    float3 origin = position + normal * (p.bias_brixels * bx_effect_brixel_size(field, position, p.cascade_last));
    uint open = 0u;
    for (uint i = 0u; i < p.ao_samples; ++i) {
        float2 u = bx_effect_sample(i, p.ao_samples, jitter);
        float r = sqrt(u.x), phi = 6.28318530718f * u.y;  // cosine-weighted: uniform on the unit disk, lifted
        float3 d = t * (r * cos(phi)) + b * (r * sin(phi)) + normal * sqrt(max(0.0f, 1.0f - u.x));
        open += bx_effect_blocked(field, origin, normalize(d), p.ao_distance, p) ? 0u : 1u;
    }
    return (float)open / (float)p.ao_samples;
}

bool bx_visible(uint field, float3 a, float3 b, bx_effect_params p)
{
    float3 d = b - a;
    float length = sqrt(dot(d, d));
    if (length <= 0.0f) return true;
    return !bx_effect_blocked(field, a, d / length, length, p);
}

float bx_soft_shadow(uint field, float3 position, float3 normal, float3 light_centre, float2 jitter,
                     bx_effect_params p)
{
    float3 to_light = light_centre - position;
    float3 axis = normalize(to_light);
    float3 t, b;
    bx_effect_frame(axis, t, b);
    float3 origin = position + normal * (p.bias_brixels * bx_effect_brixel_size(field, position, p.cascade_last));
    uint lit = 0u;
    for (uint i = 0u; i < p.shadow_samples; ++i) {
        float2 u = bx_effect_sample(i, p.shadow_samples, jitter);
        float r = p.light_radius * sqrt(u.x), phi = 6.28318530718f * u.y;  // uniform on the light's disk
        float3 q = light_centre + t * (r * cos(phi)) + b * (r * sin(phi));
        if (dot(q - position, normal) <= 0.0f) continue;  // behind the surface: hidden
        lit += bx_visible(field, origin, q, p) ? 1u : 0u;
    }
    return (float)lit / (float)p.shadow_samples;
}

#endif // BRIXEL_EFFECTS_HLSLI
