// effects_reference.cpp - Embree's surface and effect estimates (effects_reference.h).
#include "brixel_conformance/effects_reference.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

#include "brixel_conformance/embree_scene.h"
#include "brixel_conformance/random.h"
#include "parallel.h"

namespace bxc {

struct EffectsReference::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::string error;  // first Embree error
    float offset = 0.0f;  // world: how far off the surface rays start
};

namespace {

void on_error(void* user, RTCError code, const char* message) {
    auto* impl = static_cast<EffectsReference::Impl*>(user);
    if (impl->error.empty()) impl->error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

// True when origin + t dir (dir unit) meets a triangle for t in (0, length].
bool occluded(RTCScene scene, glm::vec3 origin, glm::vec3 dir, float length) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray = embree_ray_hit(origin, dir, 0.0f, length).ray;
    rtcOccluded1(scene, &context, &ray);
    return ray.tfar < 0.0f;  // Embree sets tfar to -inf on an occlusion
}

// Two unit vectors that make a right-handed frame with unit n (as brixel_effects.hlsli's).
void frame(glm::vec3 n, glm::vec3& t, glm::vec3& b) {
    float s = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (s + n.z);
    float c = n.x * n.y * a;
    t = glm::vec3(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
    b = glm::vec3(c, s + n.y * n.y * a, -n.y);
}

// How far off the surface a reference ray starts at p: `base`, or 4 float ulps of p's largest coordinate
// when that is more (far from the origin the surface point itself is only known to an ulp or so).
float start_offset(glm::vec3 p, float base) {
    const float m = std::max(std::fabs(p.x), std::max(std::fabs(p.y), std::fabs(p.z)));
    return std::max(base, 4.0f * (std::nextafter(m, INFINITY) - m));
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

const float kTwoPi = 6.28318530718f;

}  // namespace

EffectsReference::EffectsReference(const Scene& scene) : impl_(new Impl) {
    if (scene.indices.empty()) throw std::runtime_error("EffectsReference: scene '" + scene.name + "' has no triangles");
    impl_->device = rtcNewDevice(nullptr);
    if (!impl_->device) throw std::runtime_error("EffectsReference: rtcNewDevice failed");
    rtcSetDeviceErrorFunction(impl_->device, on_error, impl_.get());
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
    const bool attached = embree_attach_triangles(impl_->device, impl_->scene, scene, RTC_BUILD_QUALITY_HIGH);
    rtcCommitScene(impl_->scene);
    if (!attached || !impl_->error.empty()) {
        const std::string error = impl_->error;
        rtcReleaseScene(impl_->scene);
        rtcReleaseDevice(impl_->device);
        throw std::runtime_error("EffectsReference: " + error);
    }
    const Aabb box = scene_fit_bounds(scene);
    impl_->offset = 1e-5f * glm::length(box.max - box.min);
}

EffectsReference::~EffectsReference() {
    rtcReleaseScene(impl_->scene);
    rtcReleaseDevice(impl_->device);
}

SurfacePixels EffectsReference::surface(const CameraRays& rays) const {
    SurfacePixels out;
    out.width = rays.width;
    out.height = rays.height;
    const size_t n = rays.rays.size();
    std::vector<float> t(n, -1.0f);
    std::vector<glm::vec3> normal(n);
    RTCScene scene = impl_->scene;
    parallel_for(n, 256, [&](size_t begin, size_t end, unsigned) {
        for (size_t i = begin; i < end; ++i) {
            const bx_ray& r = rays.rays[i];
            const glm::vec3 o(r.origin.x, r.origin.y, r.origin.z), d(r.direction.x, r.direction.y, r.direction.z);
            RTCIntersectContext context;
            rtcInitIntersectContext(&context);
            RTCRayHit rh = embree_ray_hit(o, d, r.t_min, r.t_max);
            rtcIntersect1(scene, &context, &rh);
            const glm::vec3 raw(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || !(glm::length(raw) > 0.0f)) continue;  // no normal: no pixel
            const glm::vec3 ng = glm::normalize(raw);
            normal[i] = glm::dot(ng, d) > 0.0f ? -ng : ng;
            t[i] = rh.ray.tfar;
        }
    });
    for (size_t i = 0; i < n; ++i) {
        if (t[i] < 0.0f) continue;
        const bx_ray& r = rays.rays[i];
        out.pixels.push_back(rays.pixels[i]);
        out.positions.push_back(glm::vec3(r.origin.x, r.origin.y, r.origin.z) +
                                t[i] * glm::vec3(r.direction.x, r.direction.y, r.direction.z));
        out.normals.push_back(normal[i]);
    }
    return out;
}

EffectReference EffectsReference::effects(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                          const EffectReferenceOptions& options) const {
    if (options.ao_samples == 0 || options.shadow_samples == 0 || !(options.ao_distance > 0.0f) ||
        !(options.light_radius >= 0.0f))
        throw std::invalid_argument("EffectsReference::effects: options out of range");
    if (positions.size() != normals.size())
        throw std::invalid_argument("EffectsReference::effects: one normal per position");
    EffectReference out;
    const size_t n = positions.size();
    out.ao.assign(n, 0.0f);
    out.shadow.assign(n, 0.0f);
    RTCScene scene = impl_->scene;
    const float offset = impl_->offset;

    auto t0 = std::chrono::steady_clock::now();
    parallel_for(n, 16, [&](size_t begin, size_t end, unsigned) {
        for (size_t i = begin; i < end; ++i) {
            Rng rng(options.seed * 0x9E3779B97F4A7C15ull + i);
            glm::vec3 t, b;
            frame(normals[i], t, b);
            const glm::vec3 origin = positions[i] + start_offset(positions[i], offset) * normals[i];
            uint32_t open = 0;
            for (uint32_t k = 0; k < options.ao_samples; ++k) {
                float u1 = float(rng.uniform()), u2 = float(rng.uniform());
                float r = std::sqrt(u1), phi = kTwoPi * u2;
                glm::vec3 d = glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) +
                                             normals[i] * std::sqrt(std::max(0.0f, 1.0f - u1)));
                open += occluded(scene, origin, d, options.ao_distance) ? 0u : 1u;
            }
            out.ao[i] = float(open) / float(options.ao_samples);
        }
    });
    out.ao_ms = ms_since(t0);

    t0 = std::chrono::steady_clock::now();
    parallel_for(n, 16, [&](size_t begin, size_t end, unsigned) {
        for (size_t i = begin; i < end; ++i) {
            Rng rng(options.seed * 0xC2B2AE3D27D4EB4Full + i);
            const glm::vec3 axis = glm::normalize(options.light_centre - positions[i]);
            glm::vec3 t, b;
            frame(axis, t, b);
            const glm::vec3 origin = positions[i] + start_offset(positions[i], offset) * normals[i];
            uint32_t lit = 0;
            for (uint32_t k = 0; k < options.shadow_samples; ++k) {
                float u1 = float(rng.uniform()), u2 = float(rng.uniform());
                float r = options.light_radius * std::sqrt(u1), phi = kTwoPi * u2;
                glm::vec3 q = options.light_centre + t * (r * std::cos(phi)) + b * (r * std::sin(phi));
                if (glm::dot(q - positions[i], normals[i]) <= 0.0f) continue;  // behind the surface
                glm::vec3 d = q - origin;
                float length = glm::length(d);
                if (!(length > 0.0f)) continue;
                lit += occluded(scene, origin, d / length, length) ? 0u : 1u;
            }
            out.shadow[i] = float(lit) / float(options.shadow_samples);
        }
    });
    out.shadow_ms = ms_since(t0);
    return out;
}

}  // namespace bxc
