// render.h - brixel render: ambient occlusion and soft shadows from the field (effects.h) at the surface
// a camera sees, against Embree's estimates from the triangles (brixel_conformance/effects_reference.h),
// with both times and one picture (field | Embree | error, a row per effect).
#ifndef BXLAB_RENDER_H
#define BXLAB_RENDER_H

#include <cstdint>
#include <string>
#include <vector>

#include "brixel_conformance/effects_reference.h"
#include "effects.h"

namespace bxlab {

// The effect settings `brixel render` starts from for a scene: AO distance 0.3 of the half diagonal of
// its fit box; a light of radius 0.1 half diagonals, 1.5 half diagonals from the centre above-left-front
// (inside, for scenes seen from inside: 0.7 of the box's half height above the centre, radius 0.03
// diagonals). The sample counts and trace settings are EffectOptions' defaults.
EffectOptions default_effect_options(const bxc::Scene& scene);

struct RenderOptions {
    EffectOptions effects;           // the field's settings (and the light both use)
    uint32_t reference_samples = 256;  // Embree's rays per point for each effect
    uint64_t seed = 1;               // the jitter of the field's patterns and Embree's random samples
};

// The error of one effect over the pixels that see the mesh, and what each side took.
struct EffectScore {
    double mean_abs_error = 0.0, p95_abs_error = 0.0, max_abs_error = 0.0;
    double ms = 0.0;         // the field's effects pass for this effect alone, GPU timestamps
    double embree_ms = 0.0;  // Embree's estimate of this effect, wall time on all hardware threads
};

struct RenderResult {
    uint32_t width = 0, height = 0;
    size_t surface_pixels = 0;  // pixels that see the mesh (the errors' population)
    EffectScore ao, shadow;
    bool timestamps = false;    // false: ms is the wall time of the dispatch, the backend had no timestamps
    std::vector<uint8_t> rgb;   // (3 * width) x (2 * height) RGB8: field | Embree | |error| x 4, AO row first
};

// Render both effects of `field` (baked from `scene`) for the camera's rays. Throws what run_effects and
// EffectsReference throw.
RenderResult run_render(bxc::GpuField& field, const bxc::Scene& scene, const bxc::CameraRays& rays,
                        const RenderOptions& options);

}  // namespace bxlab

#endif
