// render.cpp - run_render (render.h): Embree's surface, the field's effects and Embree's estimates at it,
// the errors and the picture.
#include "render.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glm/geometric.hpp>

#include "brixel_conformance/random.h"

namespace bxlab {

namespace {

struct Score {
    double mean = 0.0, p95 = 0.0, max = 0.0;
};

Score score(const std::vector<float>& field, const std::vector<float>& reference) {
    Score s;
    if (field.empty()) return s;
    std::vector<double> e(field.size());
    for (size_t i = 0; i < field.size(); ++i) {
        e[i] = std::fabs(double(field[i]) - double(reference[i]));
        s.mean += e[i];
        s.max = std::max(s.max, e[i]);
    }
    s.mean /= double(e.size());
    const size_t k = std::min(e.size() - 1, size_t(std::ceil(0.95 * double(e.size()))) - 1);
    std::nth_element(e.begin(), e.begin() + ptrdiff_t(k), e.end());
    s.p95 = e[k];
    return s;
}

// Grey of value v in [0, 1].
void put_grey(std::vector<uint8_t>& rgb, size_t pixel, float v) {
    const uint8_t g = uint8_t(std::lround(255.0f * std::min(1.0f, std::max(0.0f, v))));
    rgb[3 * pixel] = rgb[3 * pixel + 1] = rgb[3 * pixel + 2] = g;
}

// |error| x 4 on black -> red -> yellow -> white (an error of 0.25 is red, 0.5 yellow, 0.75 white).
void put_error(std::vector<uint8_t>& rgb, size_t pixel, float e) {
    const float s = std::min(1.0f, 4.0f * std::fabs(e) / 3.0f);
    const float r = std::min(1.0f, 3.0f * s), g = std::min(1.0f, std::max(0.0f, 3.0f * s - 1.0f)),
                b = std::min(1.0f, std::max(0.0f, 3.0f * s - 2.0f));
    rgb[3 * pixel] = uint8_t(std::lround(255.0f * r));
    rgb[3 * pixel + 1] = uint8_t(std::lround(255.0f * g));
    rgb[3 * pixel + 2] = uint8_t(std::lround(255.0f * b));
}

}  // namespace

EffectOptions default_effect_options(const bxc::Scene& scene) {
    const bxc::Aabb box = bxc::scene_fit_bounds(scene);
    const glm::vec3 centre = 0.5f * (box.min + box.max), half = 0.5f * (box.max - box.min);
    const float radius = glm::length(half);
    EffectOptions o;
    o.ao_distance = 0.3f * radius;
    if (scene.camera_inside) {
        o.light_centre = centre + glm::vec3(-0.25f, 0.7f, 0.35f) * half;
        o.light_radius = 0.06f * radius;
    } else {
        o.light_centre = centre + glm::normalize(glm::vec3(-0.4f, 1.0f, 0.5f)) * (1.5f * radius);
        o.light_radius = 0.1f * radius;
    }
    return o;
}

RenderResult run_render(bxc::GpuField& field, const bxc::Scene& scene, const bxc::CameraRays& rays,
                        const RenderOptions& options) {
    RenderResult out;
    out.width = rays.width;
    out.height = rays.height;
    const bxc::EffectsReference reference(scene);
    const bxc::SurfacePixels surface = reference.surface(rays);
    out.surface_pixels = surface.pixels.size();

    std::vector<EffectPoint> points(surface.pixels.size());
    bxc::Rng rng(options.seed);
    for (size_t i = 0; i < points.size(); ++i) {
        points[i].position = surface.positions[i];
        points[i].normal = surface.normals[i];
        points[i].jitter[0] = float(rng.uniform());
        points[i].jitter[1] = float(rng.uniform());
    }
    // One dispatch per effect, so that each has its own time.
    double wall_ms[2] = {0.0, 0.0};
    EffectValues values[2];
    for (int e = 0; e < 2; ++e) {
        EffectOptions one = options.effects;
        one.ao = e == 0;
        one.shadow = e == 1;
        const auto t0 = std::chrono::steady_clock::now();
        values[e] = run_effects(field, points, one);
        wall_ms[e] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    out.timestamps = values[0].gpu_ms >= 0.0 && values[1].gpu_ms >= 0.0;

    bxc::EffectReferenceOptions ro;
    ro.ao_samples = ro.shadow_samples = options.reference_samples;
    ro.ao_distance = options.effects.ao_distance;
    ro.light_centre = options.effects.light_centre;
    ro.light_radius = options.effects.light_radius;
    ro.seed = options.seed;
    const bxc::EffectReference truth = reference.effects(surface.positions, surface.normals, ro);

    const std::vector<float>& field_ao = values[0].ao;
    const std::vector<float>& field_shadow = values[1].shadow;
    const Score ao = score(field_ao, truth.ao), shadow = score(field_shadow, truth.shadow);
    out.ao = {ao.mean, ao.p95, ao.max, out.timestamps ? values[0].gpu_ms : wall_ms[0], truth.ao_ms};
    out.shadow = {shadow.mean, shadow.p95, shadow.max, out.timestamps ? values[1].gpu_ms : wall_ms[1], truth.shadow_ms};

    const size_t w = out.width, h = out.height, row = 3 * w;
    out.rgb.assign(row * 2 * h * 3, 0);
    for (size_t p = 0; p < row * 2 * h; ++p) out.rgb[3 * p] = out.rgb[3 * p + 1] = out.rgb[3 * p + 2] = 24;
    for (size_t i = 0; i < points.size(); ++i) {
        const size_t x = surface.pixels[i] % w, y = surface.pixels[i] / w;
        const float field_value[2] = {field_ao[i], field_shadow[i]};
        const float truth_value[2] = {truth.ao[i], truth.shadow[i]};
        for (size_t e = 0; e < 2; ++e) {
            const size_t base = (e * h + y) * row + x;
            put_grey(out.rgb, base, field_value[e]);
            put_grey(out.rgb, base + w, truth_value[e]);
            put_error(out.rgb, base + 2 * w, field_value[e] - truth_value[e]);
        }
    }
    return out;
}

}  // namespace bxlab
