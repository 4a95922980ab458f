// effects.h - brixel_effects.hlsli's ambient occlusion and soft shadow at a list of surface points, on the
// GPU through the backend table (the effects pass, effects.hlsl), with the GPU time of the dispatch.
#ifndef BXLAB_EFFECTS_H
#define BXLAB_EFFECTS_H

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "brixel_conformance/bake.h"

namespace bxlab {

// bx_effect_params (brixel_effects.hlsli) and the light; the defaults are bx_effect_defaults'.
struct EffectOptions {
    uint32_t max_iterations = 128;  // steps per effect ray
    float bias_brixels = 1.0f;      // start offset of effect rays along the normal (brixels)
    uint32_t ao_samples = 32;       // AO rays per point
    float ao_distance = 1.0f;       // world: how far an occluder counts for AO
    uint32_t shadow_samples = 16;   // shadow rays per point
    glm::vec3 light_centre{0.0f};   // world
    float light_radius = 0.1f;      // world: the spherical light's radius
    bool ao = true, shadow = true;  // which effects to compute (one not computed is 0)
};

// A surface point to shade (world; unit normal on the side it is seen from) and its jitter of the sample
// patterns, in [0, 1)^2.
struct EffectPoint {
    glm::vec3 position{0.0f};
    glm::vec3 normal{0.0f, 1.0f, 0.0f};
    float jitter[2] = {0.5f, 0.5f};
};

struct EffectValues {
    std::vector<float> ao;      // per point: bx_ambient_occlusion, 1 unoccluded
    std::vector<float> shadow;  // per point: bx_soft_shadow, 1 fully lit
    double gpu_ms = -1.0;       // the dispatch's GPU time (the effects computed); -1 without timestamps
};

// Both effects at every point, tracing cascades 0 .. cascade_count - 1 of `field`'s context. Throws
// std::invalid_argument for options out of range (0 samples, non-positive distance or bias, negative
// radius), std::runtime_error on a backend failure.
EffectValues run_effects(bxc::GpuField& field, const std::vector<EffectPoint>& points, const EffectOptions& options);

}  // namespace bxlab

#endif
