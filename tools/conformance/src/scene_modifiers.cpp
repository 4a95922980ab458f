// scene_modifiers.cpp - the scene modifiers of "mod:MODIFIER:SPEC" (scene.h) and the edits they share
// with the hard cases (scene_builder.h).
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "brixel_conformance/random.h"
#include "brixel_conformance/scene.h"
#include "scene_builder.h"

namespace bxc {

void reverse_random_triangles(Scene& scene, uint64_t seed, size_t count) {
    const size_t n = scene.triangle_count();
    if (count > n) throw std::invalid_argument("reverse_random_triangles: count above the triangle count");
    std::vector<uint32_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
    Rng rng(seed);
    for (size_t i = 0; i < count; ++i) {
        size_t j = i + size_t(rng.next() % uint64_t(n - i));  // modulo bias < 2^-40 for any real scene
        std::swap(order[i], order[j]);
        std::swap(scene.indices[3 * size_t(order[i]) + 1], scene.indices[3 * size_t(order[i]) + 2]);
    }
}

void duplicate_triangles(Scene& scene) {
    std::vector<uint32_t> out;
    const size_t n = scene.triangle_count();
    out.reserve(6 * n + 3 * (n / 10 + 1));
    for (size_t t = 0; t < n; ++t) {
        uint32_t a = scene.indices[3 * t], b = scene.indices[3 * t + 1], c = scene.indices[3 * t + 2];
        out.insert(out.end(), {a, b, c, a, b, c});
        if (t % 10 == 0) out.insert(out.end(), {a, c, b});
    }
    scene.indices.swap(out);
}

void transform_scene(Scene& scene, glm::dvec3 offset, double scale) {
    auto place = [&](glm::vec3 p) { return glm::vec3(offset + scale * glm::dvec3(p)); };
    for (glm::vec3& p : scene.positions) p = place(p);
    if (scene.fit_bounds) {
        glm::vec3 a = place(scene.fit_bounds->min), b = place(scene.fit_bounds->max);
        scene.fit_bounds = Aabb{glm::min(a, b), glm::max(a, b)};
    }
    scene.suggested_voxel_size = float(double(scene.suggested_voxel_size) * std::fabs(scale));
}

namespace {

// Fixed seeds: a modifier gives the same scene on every run.
const uint64_t kFlipHalfSeed = 0x666c6970;  // "flip"
const glm::dvec3 kFarDirection(1.0, -2.0, 3.0);

}  // namespace

std::invalid_argument unknown_modifier(const std::string& modifier) {
    std::string known;
    for (const std::string& m : modifier_names()) known += (known.empty() ? "" : ", ") + m;
    return std::invalid_argument("unknown scene modifier '" + modifier + "' (known: " + known + ")");
}

std::vector<std::string> modifier_names() {
    return {"flip-half", "duplicate", "far-1e4", "far-1e5", "scale-1e-4", "scale-1e4"};
}

Scene apply_modifier(const std::string& modifier, Scene scene) {
    if (modifier == "flip-half") {
        reverse_random_triangles(scene, kFlipHalfSeed, scene.triangle_count() / 2);
    } else if (modifier == "duplicate") {
        duplicate_triangles(scene);
    } else if (modifier == "far-1e4") {
        transform_scene(scene, kFarDirection * 1e4, 1.0);
    } else if (modifier == "far-1e5") {
        transform_scene(scene, kFarDirection * 1e5, 1.0);
    } else if (modifier == "scale-1e-4") {
        transform_scene(scene, glm::dvec3(0.0), 1e-4);
    } else if (modifier == "scale-1e4") {
        transform_scene(scene, glm::dvec3(0.0), 1e4);
    } else {
        throw unknown_modifier(modifier);
    }
    return scene;
}

}  // namespace bxc
