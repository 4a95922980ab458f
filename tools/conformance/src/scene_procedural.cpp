// scene_procedural.cpp - the procedural scenes (scene.h). Built in double, stored in float; every
// closed part is a manifold with consistently oriented triangles (each edge used once in each direction).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "brixel_conformance/random.h"
#include "brixel_conformance/scene.h"
#include "scene_builder.h"

namespace bxc {
namespace {

Scene room() {
    Scene s;
    s.name = "proc:room";
    s.camera_inside = true;
    Builder b(s);
    b.box({-4, -4, -4}, {4, 4, 4}, /*inward=*/true);
    b.box({-3.0, -3.8, -3.0}, {-1.0, -1.5, -1.0});
    b.box({1.0, -3.8, 0.5}, {3.0, -3.0, 3.0});
    b.box({-0.75, 1.25, -1.75}, {0.75, 2.75, -0.25}, false, 0.5236);  // turned 30 degrees
    b.sphere({1.5, -0.5, -2.0}, 1.2, 3);
    b.sphere({-2.0, 1.5, 2.0}, 0.8, 3);
    return s;
}

Scene spheres() {
    Scene s;
    s.name = "proc:spheres";
    Builder b(s);
    b.sphere({0.0, 0.0, 0.0}, 1.5, 4);
    b.sphere({2.6, 0.0, 0.0}, 0.8, 3);
    b.sphere({0.0, 2.2, 0.5}, 0.4, 3);
    b.sphere({-2.0, -1.0, 1.0}, 0.6, 3);
    b.sphere({1.2, -1.8, 1.2}, 0.2, 2);
    b.sphere({-1.0, 1.8, -1.2}, 0.1, 2);
    return s;
}

Scene wall() {
    Scene s;
    s.name = "proc:wall";
    s.suggested_voxel_size = 0.1f;  // 64 voxels = 6.4 world units around a 4 x 4 wall
    const double thickness = 0.1 / 7.0;  // one brixel
    Builder b(s);
    b.box({-0.5 * thickness, -2.0, -2.0}, {0.5 * thickness, 2.0, 2.0});
    return s;
}

Scene smalltris() {
    Scene s;
    s.name = "proc:smalltris";
    const double extent = 4.0;  // the soup fills [-2, 2]^3
    s.suggested_voxel_size = float(extent / 60.0);
    const double brixel = extent / 60.0 / 7.0;
    Builder b(s);
    b.sphere({0, 0, 0}, 0.45, 6);  // 81920 triangles, edges <= ~0.0085 world < 1 brixel (0.0095)
    Rng rng(20240601);
    for (int n = 0; n < 2000;) {
        glm::dvec3 c = rng.in_box(glm::dvec3(-2.0 + brixel), glm::dvec3(2.0 - brixel));
        if (glm::length(c) < 0.8) continue;
        double size = rng.uniform(0.3, 1.0) * brixel;
        glm::dvec3 e1 = rng.unit_vector() * size, e2 = rng.unit_vector() * size;
        if (glm::length(glm::cross(e1, e2)) < 0.2 * size * size) continue;  // no slivers
        uint32_t a = b.vertex(c), v1 = b.vertex(c + e1), v2 = b.vertex(c + e2);
        b.triangle(a, v1, v2);
        ++n;
    }
    return s;
}

// ---- blob-N: one smooth closed shape at any triangle count -------------------------------------------

constexpr double kBlobRadius = 1.0;      // world: radius of the undisplaced sphere
constexpr double kBlobAmplitude = 0.28;  // world per unit of blob_shape: the displacement is within +-0.192
constexpr double kBlobShapeMid = 0.13;   // mid-range of blob_shape over the sphere ([-0.554, 0.814])
constexpr float kBlobVoxelSize = 0.04f;  // world: 64 voxels = 2.56 around a shape within |p| <= 1.193

// Smooth low-frequency function of the unit direction d. Every term is even in each of d.x, d.y, d.z, so
// the shape, and the vertices (see blob_axis), are mirror-symmetric about the three coordinate planes and
// the bounds are centred exactly on 0. Wavelengths >= 2 world units: features tens of voxels wide.
double blob_shape(glm::dvec3 d) {
    return 0.6 * std::cos(3.0 * d.x) + 0.2 * std::cos(1.5 * d.y) * std::cos(1.5 * d.z) +
           0.2 * std::cos(3.0 * d.z) * std::cos(2.5 * d.x);
}

// Radius along the unit direction d: the sphere displaced radially, in [0.808, 1.193].
double blob_radius(glm::dvec3 d) { return kBlobRadius + kBlobAmplitude * (blob_shape(d) - kBlobShapeMid); }

// Cube coordinate of lattice line i of n (equiangular: uniform angles, so the cells are near-uniform on
// the sphere): exactly -1 and +1 at the cube edges, and exactly odd (blob_axis(n - i) == -blob_axis(i)).
double blob_axis(uint32_t i, uint32_t n) {
    if (i == 0) return -1.0;
    if (i == n) return 1.0;
    double a = double(int64_t(2) * i - n) / double(n);  // in (-1, 1), exactly antisymmetric
    double t = std::tan(std::fabs(a) * (3.14159265358979323846 / 4.0));
    return a < 0.0 ? -t : t;
}

// Index of lattice point (x, y, z) of the (n+1)^3 cube lattice, which must lie on the cube's surface:
// z = 0 slab, then n - 1 rings of 4n points, then z = n slab; 6 n^2 + 2 indices in all, each used once.
uint32_t blob_vertex_index(uint32_t x, uint32_t y, uint32_t z, uint32_t n) {
    const uint32_t slab = (n + 1) * (n + 1);
    if (z == 0) return x * (n + 1) + y;
    if (z == n) return slab + (n - 1) * 4 * n + x * (n + 1) + y;
    uint32_t ring;  // position along the boundary of the square [0, n]^2, counter-clockwise from (0, 0)
    if (y == 0 && x < n) ring = x;
    else if (x == n && y < n) ring = n + y;
    else if (y == n && x > 0) ring = 2 * n + (n - x);
    else ring = 3 * n + (n - y);  // x == 0, y > 0
    return slab + (z - 1) * 4 * n + ring;
}

// Target triangle count of "blob-N" (N digits with an optional k (x1000) or m (x1000000) suffix).
uint64_t parse_blob_count(const std::string& name) {
    const std::string prefix = "blob-";
    std::string spec = name.substr(prefix.size());
    auto bad = [&](const std::string& why) {
        return std::invalid_argument("bad procedural scene 'proc:" + name + "': " + why +
                                     " (expected proc:blob-N, N a triangle count from 12 to 16m written as "
                                     "digits with an optional k or m suffix, e.g. proc:blob-64k)");
    };
    uint64_t scale = 1;
    if (!spec.empty() && (spec.back() == 'k' || spec.back() == 'm')) {
        scale = spec.back() == 'k' ? 1000 : 1000000;
        spec.pop_back();
    }
    if (spec.empty()) throw bad("no count");
    if (spec.size() > 9) throw bad("count too large");
    uint64_t count = 0;
    for (char c : spec) {
        if (c < '0' || c > '9') throw bad("count is not a number");
        count = count * 10 + uint64_t(c - '0');
    }
    count *= scale;
    if (count < 12) throw bad("count below 12");
    if (count > 16000000) throw bad("count above 16m");
    return count;
}

Scene blob(const std::string& name) {
    const uint64_t target = parse_blob_count(name);
    const uint32_t n = std::max<uint32_t>(1, uint32_t(std::lround(std::sqrt(double(target) / 12.0))));
    Scene s;
    s.name = "proc:" + name;
    s.suggested_voxel_size = kBlobVoxelSize;  // the same grid for every N (the bounds are centred on 0)
    s.positions.resize(size_t(6) * n * n + 2);
    s.indices.reserve(size_t(36) * n * n);
    std::vector<double> axis(n + 1);
    for (uint32_t i = 0; i <= n; ++i) axis[i] = blob_axis(i, n);

    uint32_t lattice[3];
    auto index_of = [&](int a, uint32_t side, uint32_t i, uint32_t j) {
        lattice[a] = side;
        lattice[(a + 1) % 3] = i;
        lattice[(a + 2) % 3] = j;
        return blob_vertex_index(lattice[0], lattice[1], lattice[2], n);
    };
    std::vector<uint32_t> row0(n + 1), row1(n + 1);
    for (int a = 0; a < 3; ++a) {
        for (uint32_t side : {0u, n}) {
            const bool positive = side == n;  // face normal +e_a; e_u x e_v = e_a for u = a+1, v = a+2
            for (uint32_t i = 0; i <= n; ++i) {
                for (uint32_t j = 0; j <= n; ++j) {
                    uint32_t id = index_of(a, side, i, j);
                    // A function of the lattice point alone, so vertices shared by faces are written
                    // identically by each.
                    glm::dvec3 p(axis[lattice[0]], axis[lattice[1]], axis[lattice[2]]);
                    glm::dvec3 d = p / std::sqrt(glm::dot(p, p));
                    s.positions[id] = glm::vec3(blob_radius(d) * d);
                    row1[j] = id;
                }
                if (i > 0) {
                    for (uint32_t j = 0; j < n; ++j) {
                        // Quad (i-1, j) (i, j) (i, j+1) (i-1, j+1), counter-clockwise seen from +e_a.
                        uint32_t q0 = row0[j], q1 = row1[j], q2 = row1[j + 1], q3 = row0[j + 1];
                        if (positive)
                            s.indices.insert(s.indices.end(), {q0, q1, q2, q0, q2, q3});
                        else
                            s.indices.insert(s.indices.end(), {q0, q2, q1, q0, q3, q2});
                    }
                }
                row0.swap(row1);
            }
        }
    }
    return s;
}

}  // namespace

std::vector<std::string> procedural_scene_names() { return {"room", "spheres", "wall", "smalltris"}; }

Scene make_procedural(const std::string& name) {
    if (name == "room") return room();
    if (name == "spheres") return spheres();
    if (name == "wall") return wall();
    if (name == "smalltris") return smalltris();
    if (name.compare(0, 5, "blob-") == 0) return blob(name);
    std::vector<std::string> hard = hard_case_names();
    if (std::find(hard.begin(), hard.end(), name) != hard.end()) return make_hard_case(name);
    std::string known = "proc:room, proc:spheres, proc:wall, proc:smalltris, proc:blob-N";
    for (const std::string& h : hard) known += ", proc:" + h;
    throw std::invalid_argument("unknown procedural scene 'proc:" + name + "' (known: " + known + ")");
}

}  // namespace bxc
