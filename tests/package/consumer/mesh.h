// mesh.h - the consumer's mesh, generated in code: a UV sphere of radius `radius` around the origin,
// `stacks` rings from pole to pole and `slices` segments around, wound counter-clockwise seen from
// outside, as a renderer would draw it: a position and a normal per vertex (24-byte stride; Brixel
// reads the positions), 16-bit indices.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

struct Vertex {
    float position[3];
    float normal[3];
};

struct Mesh {
    std::vector<Vertex> vertices;
    std::vector<uint16_t> indices;
    uint32_t triangle_count() const { return uint32_t(indices.size() / 3); }
};

inline Mesh make_sphere(float radius, uint32_t stacks, uint32_t slices)
{
    const float pi = 3.14159265358979f;
    Mesh mesh;
    for (uint32_t s = 0; s <= stacks; ++s) {
        const float theta = pi * float(s) / float(stacks);  // 0 at +z
        for (uint32_t k = 0; k <= slices; ++k) {
            const float phi = 2.0f * pi * float(k) / float(slices);
            const float n[3] = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
            mesh.vertices.push_back({{radius * n[0], radius * n[1], radius * n[2]}, {n[0], n[1], n[2]}});
        }
    }
    // Each quad between rings s and s + 1 as two triangles; at the poles one of them is degenerate and
    // left out.
    auto at = [slices](uint32_t s, uint32_t k) { return uint16_t(s * (slices + 1) + k); };
    for (uint32_t s = 0; s < stacks; ++s) {
        for (uint32_t k = 0; k < slices; ++k) {
            if (s + 1 < stacks) mesh.indices.insert(mesh.indices.end(), {at(s, k), at(s + 1, k), at(s + 1, k + 1)});
            if (s > 0) mesh.indices.insert(mesh.indices.end(), {at(s, k), at(s + 1, k + 1), at(s, k + 1)});
        }
    }
    return mesh;
}
