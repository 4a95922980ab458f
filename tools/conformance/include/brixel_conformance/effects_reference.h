// effects_reference.h - Embree's exact answers for the effects of brixel_effects.hlsli: the surface a
// camera sees (the G-buffer a rasterizer would give), and at each such point ambient occlusion and the
// visibility of a spherical light, estimated with many random rays against the triangles themselves.
//
// Built once (RTC_SCENE_FLAG_ROBUST, high build quality); every query is const and runs on all hardware
// threads.
#ifndef BRIXEL_CONFORMANCE_EFFECTS_REFERENCE_H
#define BRIXEL_CONFORMANCE_EFFECTS_REFERENCE_H

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "brixel_conformance/image.h"
#include "brixel_conformance/scene.h"

namespace bxc {

// The pixels of a camera that see the scene: their index (x + width * y, y down), the nearest hit on the
// triangles and its unit geometric normal turned toward the eye.
struct SurfacePixels {
    uint32_t width = 0, height = 0;
    std::vector<uint32_t> pixels;
    std::vector<glm::vec3> positions;  // world
    std::vector<glm::vec3> normals;
};

struct EffectReferenceOptions {
    uint32_t ao_samples = 256;      // cosine-weighted rays per point
    float ao_distance = 1.0f;       // world: rays end there (an occluder farther away does not count)
    uint32_t shadow_samples = 256;  // points per light, uniform on its disk facing the point
    glm::vec3 light_centre{0.0f};   // world
    float light_radius = 0.1f;      // world
    uint64_t seed = 1;              // the samples' random numbers (per point: seed and its index)
};

struct EffectReference {
    std::vector<float> ao;      // per point: fraction of the cosine-weighted hemisphere open to ao_distance
    std::vector<float> shadow;  // per point: fraction of the light's samples seen (those below the tangent
                                // plane count as hidden), as brixel_effects.hlsli defines them
    double ao_ms = 0.0;         // wall time of each estimate on all hardware threads
    double shadow_ms = 0.0;
};

class EffectsReference {
public:
    // Copies the scene's triangles into Embree and builds the BVH. Throws std::runtime_error when Embree
    // fails or the scene is empty.
    explicit EffectsReference(const Scene& scene);
    ~EffectsReference();
    EffectsReference(const EffectsReference&) = delete;
    EffectsReference& operator=(const EffectsReference&) = delete;

    // The surface a camera's rays (camera_rays: clipped to the field's box) see first.
    SurfacePixels surface(const CameraRays& rays) const;

    // Both effects at each point (positions[i] on the surface, normals[i] unit, on the side it is seen
    // from). Rays start a hair off the surface along the normal: 1e-5 of the scene's size, or 4 float ulps
    // of the point's largest coordinate when that is more. Throws
    // std::invalid_argument for 0 samples or a non-positive distance.
    EffectReference effects(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                            const EffectReferenceOptions& options) const;

    struct Impl;  // opaque (the Embree objects)

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace bxc

#endif
