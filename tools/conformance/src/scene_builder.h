// scene_builder.h - internal: the triangle builder the procedural scenes share (scene_procedural.cpp,
// scene_hard.cpp). Positions are given in double in a local frame, placed as offset + scale * p (world,
// computed in double) and stored in float; orientation decisions use the exact local positions, so they
// do not depend on how far from the origin the scene is placed.
#ifndef BRIXEL_CONFORMANCE_SCENE_BUILDER_H
#define BRIXEL_CONFORMANCE_SCENE_BUILDER_H

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "brixel_conformance/scene.h"

namespace bxc {

class Builder {
public:
    // Appends to scene. offset (world) and scale place the local frame: world = offset + scale * local.
    explicit Builder(Scene& scene, glm::dvec3 offset = glm::dvec3(0.0), double scale = 1.0)
        : scene_(scene), base_(uint32_t(scene.positions.size())), offset_(offset), scale_(scale),
          identity_(offset == glm::dvec3(0.0) && scale == 1.0) {}

    uint32_t vertex(glm::dvec3 p) {
        local_.push_back(p);
        // The identity stores p itself (offset + p would turn a -0.0 into +0.0).
        scene_.positions.emplace_back(glm::vec3(identity_ ? p : offset_ + scale_ * p));
        return uint32_t(scene_.positions.size() - 1);
    }
    void triangle(uint32_t a, uint32_t b, uint32_t c) {
        scene_.indices.insert(scene_.indices.end(), {a, b, c});
    }
    // Triangle whose normal (b - a) x (c - a) points along `outward` (swaps b and c when needed).
    void oriented(uint32_t a, uint32_t b, uint32_t c, glm::dvec3 outward) {
        glm::dvec3 pa = local(a), pb = local(b), pc = local(c);
        if (glm::dot(glm::cross(pb - pa, pc - pa), outward) < 0.0) std::swap(b, c);
        triangle(a, b, c);
    }
    // Local position of vertex i (a vertex made before this builder: its stored world position).
    glm::dvec3 local(uint32_t i) const {
        if (i >= base_ && i - base_ < local_.size()) return local_[i - base_];
        return glm::dvec3(scene_.positions[i]);
    }

    // Closed box with corners transformed by rotation about y (radians) around its centre.
    // inward: normals face the inside (a room seen from inside).
    void box(glm::dvec3 lo, glm::dvec3 hi, bool inward = false, double yaw = 0.0) {
        glm::dvec3 c = 0.5 * (lo + hi);
        uint32_t v[8];
        for (int i = 0; i < 8; ++i) {
            glm::dvec3 p((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
            glm::dvec3 d = p - c;
            v[i] = vertex(c + glm::dvec3(std::cos(yaw) * d.x + std::sin(yaw) * d.z, d.y,
                                         -std::sin(yaw) * d.x + std::cos(yaw) * d.z));
        }
        box_faces(v, c, inward);
    }

    // Closed box centred on c with edges along the orthonormal axes u, v, w, half extents h (local units).
    void cuboid(glm::dvec3 c, glm::dvec3 u, glm::dvec3 v, glm::dvec3 w, glm::dvec3 h, bool inward = false) {
        uint32_t id[8];
        for (int i = 0; i < 8; ++i)
            id[i] = vertex(c + ((i & 1) ? h.x : -h.x) * u + ((i & 2) ? h.y : -h.y) * v + ((i & 4) ? h.z : -h.z) * w);
        box_faces(id, c, inward);
    }

    // Icosphere: icosahedron subdivided `level` times, vertices on the sphere, normals outward
    // (inward: normals toward the centre).
    void sphere(glm::dvec3 center, double radius, int level, bool inward = false) {
        const double t = (1.0 + std::sqrt(5.0)) / 2.0;
        std::vector<glm::dvec3> dirs = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                        {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
        for (auto& d : dirs) d = glm::normalize(d);
        std::vector<uint32_t> faces = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                                       11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                                       3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
        for (size_t f = 0; f < faces.size(); f += 3) {  // make every base face point outward
            glm::dvec3 a = dirs[faces[f]], b = dirs[faces[f + 1]], c = dirs[faces[f + 2]];
            if (glm::dot(glm::cross(b - a, c - a), a + b + c) < 0.0) std::swap(faces[f + 1], faces[f + 2]);
        }
        for (int l = 0; l < level; ++l) {
            std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
            auto mid = [&](uint32_t a, uint32_t b) {
                auto key = std::make_pair(std::min(a, b), std::max(a, b));
                auto it = midpoints.find(key);
                if (it != midpoints.end()) return it->second;
                dirs.push_back(glm::normalize(dirs[a] + dirs[b]));
                uint32_t id = uint32_t(dirs.size() - 1);
                midpoints.emplace(key, id);
                return id;
            };
            std::vector<uint32_t> next;
            next.reserve(faces.size() * 4);
            for (size_t f = 0; f < faces.size(); f += 3) {
                uint32_t a = faces[f], b = faces[f + 1], c = faces[f + 2];
                uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
                next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
            }
            faces.swap(next);
        }
        uint32_t base = uint32_t(scene_.positions.size());
        for (const auto& d : dirs) vertex(center + radius * d);
        for (size_t f = 0; f < faces.size(); f += 3) {
            if (inward) triangle(base + faces[f], base + faces[f + 2], base + faces[f + 1]);
            else triangle(base + faces[f], base + faces[f + 1], base + faces[f + 2]);
        }
    }

private:
    // The 12 triangles of a box from its 8 corners (bit 0, 1, 2 of the corner index: +x, +y, +z side of
    // the box's own axes), centre c.
    void box_faces(const uint32_t v[8], glm::dvec3 c, bool inward) {
        // Faces as (axis bit, side): the 4 corners with that bit equal to side, in cyclic order.
        for (int axis = 0; axis < 3; ++axis) {
            for (int side = 0; side < 2; ++side) {
                int b1 = 1 << ((axis + 1) % 3), b2 = 1 << ((axis + 2) % 3), base = side ? (1 << axis) : 0;
                uint32_t q[4] = {v[base], v[base | b1], v[base | b1 | b2], v[base | b2]};
                glm::dvec3 outward = 0.5 * (local(q[0]) + local(q[2])) - c;  // face centre - box centre
                if (inward) outward = -outward;
                oriented(q[0], q[1], q[2], outward);
                oriented(q[0], q[2], q[3], outward);
            }
        }
    }

    Scene& scene_;
    uint32_t base_;                  // index of the first vertex this builder made
    std::vector<glm::dvec3> local_;  // local positions of the vertices this builder made
    glm::dvec3 offset_;              // world
    double scale_;
    bool identity_;                  // offset 0 and scale 1
};

// Reverse the winding (swap the last two indices) of `count` distinct triangles picked by a seeded
// partial Fisher-Yates shuffle (the same triangles on every platform). count <= triangle_count().
void reverse_random_triangles(Scene& scene, uint64_t seed, size_t count);

// Every triangle twice, then every tenth one (i % 10 == 0) a third time with its winding reversed: in the
// order copy, copy[, reversed] per triangle.
void duplicate_triangles(Scene& scene);

// The error for a modifier not in modifier_names(), listing the known ones.
std::invalid_argument unknown_modifier(const std::string& modifier);

// Every position replaced by float(offset + scale * double(p)); fit_bounds and suggested_voxel_size
// (scaled by |scale|) follow.
void transform_scene(Scene& scene, glm::dvec3 offset, double scale);

}  // namespace bxc

#endif
