// scene_hard.cpp - the hard cases (scene.h, hard_case_names): messy game geometry the field must hold on.
// Built in double, stored in float, seeded where random, so every case is the same bit for bit on every
// run. Sizes are set in voxels (v) and brixels (b = v / 7) of each case's suggested_voxel_size.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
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

constexpr double kPi = 3.14159265358979323846;
constexpr float kVoxel = 0.1f;                   // world: the voxel of most cases (64 v = 6.4 world)
const double kBrixel = double(kVoxel) / 7.0;     // world: one brixel at kVoxel

// v rotated by angle (radians) about the unit axis (Rodrigues).
glm::dvec3 rotate(glm::dvec3 v, glm::dvec3 axis, double angle) {
    double c = std::cos(angle), s = std::sin(angle);
    return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
}

// A unit vector perpendicular to the unit vector d.
glm::dvec3 perpendicular(glm::dvec3 d) {
    glm::dvec3 other = std::fabs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    return glm::normalize(glm::cross(d, other));
}

// Open single-sided quad p0 p1 p2 p3 (4 vertices, 2 triangles), normal (p1 - p0) x (p2 - p0).
void quad(Builder& b, glm::dvec3 p0, glm::dvec3 p1, glm::dvec3 p2, glm::dvec3 p3) {
    uint32_t a = b.vertex(p0), c = b.vertex(p1), d = b.vertex(p2), e = b.vertex(p3);
    b.triangle(a, c, d);
    b.triangle(a, d, e);
}

// Open quad centred on c spanning c +- hu u +- hv v, normal u x v.
void quad_at(Builder& b, glm::dvec3 c, glm::dvec3 u, glm::dvec3 v, double hu, double hv) {
    quad(b, c - hu * u - hv * v, c + hu * u - hv * v, c + hu * u + hv * v, c - hu * u + hv * v);
}

// Closed prism of the polygon `poly` (2D, (u, v) coordinates; star-shaped from poly[0]) extruded from
// origin along w by depth: caps fanned from poly[0], sides one quad per polygon edge, normals outward.
void prism(Builder& b, const std::vector<glm::dvec2>& poly, glm::dvec3 origin, glm::dvec3 u, glm::dvec3 v,
           glm::dvec3 w, double depth) {
    const size_t m = poly.size();
    double area2 = 0;  // twice the signed area: > 0 counter-clockwise in (u, v)
    for (size_t i = 0; i < m; ++i) {
        glm::dvec2 p = poly[i], q = poly[(i + 1) % m];
        area2 += p.x * q.y - q.x * p.y;
    }
    std::vector<uint32_t> lo(m), hi(m);
    for (size_t i = 0; i < m; ++i) {
        glm::dvec3 p = origin + poly[i].x * u + poly[i].y * v;
        lo[i] = b.vertex(p);
        hi[i] = b.vertex(p + depth * w);
    }
    for (size_t i = 1; i + 1 < m; ++i) {
        b.oriented(lo[0], lo[i], lo[i + 1], -w);
        b.oriented(hi[0], hi[i], hi[i + 1], w);
    }
    for (size_t i = 0; i < m; ++i) {
        size_t j = (i + 1) % m;
        glm::dvec2 e = poly[j] - poly[i];
        glm::dvec2 n2 = area2 > 0 ? glm::dvec2(e.y, -e.x) : glm::dvec2(-e.y, e.x);
        glm::dvec3 out = n2.x * u + n2.y * v;
        b.oriented(lo[i], lo[j], hi[j], out);
        b.oriented(lo[i], hi[j], hi[i], out);
    }
}

// Closed cylinder (axis +y from base, radius r, height h) of n side segments: side quads split into two
// triangles each, caps fanned from a centre vertex; normals outward.
void closed_cylinder(Builder& b, glm::dvec3 base, double r, double h, int n) {
    std::vector<uint32_t> lo(n), hi(n);
    for (int i = 0; i < n; ++i) {
        double a = 2.0 * kPi * i / n;
        glm::dvec3 d(std::cos(a), 0, std::sin(a));
        lo[i] = b.vertex(base + r * d);
        hi[i] = b.vertex(base + r * d + glm::dvec3(0, h, 0));
    }
    uint32_t c0 = b.vertex(base), c1 = b.vertex(base + glm::dvec3(0, h, 0));
    for (int i = 0; i < n; ++i) {
        int j = (i + 1) % n;
        double a = 2.0 * kPi * (i + 0.5) / n;
        glm::dvec3 out(std::cos(a), 0, std::sin(a));
        b.oriented(lo[i], lo[j], hi[j], out);
        b.oriented(lo[i], hi[j], hi[i], out);
        b.oriented(c0, lo[i], lo[j], glm::dvec3(0, -1, 0));
        b.oriented(c1, hi[i], hi[j], glm::dvec3(0, 1, 0));
    }
}

// Open surface of revolution about +y through centre: rings[k] = (radius, height) from the first ring
// to the last; n segments; a ring of radius 0 is one vertex (a pole). Normals away from the axis (or up
// at a pole-side ring: outward of the solid it bounds).
void revolve(Builder& b, glm::dvec3 centre, const std::vector<glm::dvec2>& rings, int n) {
    std::vector<std::vector<uint32_t>> ids(rings.size());
    for (size_t k = 0; k < rings.size(); ++k) {
        if (rings[k].x == 0.0) {
            ids[k].assign(n, b.vertex(centre + glm::dvec3(0, rings[k].y, 0)));
            continue;
        }
        for (int i = 0; i < n; ++i) {
            double a = 2.0 * kPi * i / n;
            ids[k].push_back(b.vertex(centre + glm::dvec3(rings[k].x * std::cos(a), rings[k].y,
                                                          rings[k].x * std::sin(a))));
        }
    }
    for (size_t k = 0; k + 1 < rings.size(); ++k) {
        for (int i = 0; i < n; ++i) {
            int j = (i + 1) % n;
            double a = 2.0 * kPi * (i + 0.5) / n;
            // Outward: the normal of the ring band's profile, pointing away from the axis side.
            glm::dvec2 e = rings[k + 1] - rings[k];
            glm::dvec2 n2(e.y, -e.x);
            glm::dvec3 out(n2.x * std::cos(a), n2.y, n2.x * std::sin(a));
            uint32_t p = ids[k][i], q = ids[k][j], r = ids[k + 1][j], s = ids[k + 1][i];
            if (p != q) b.oriented(p, q, r, out);
            if (r != s) b.oriented(p, r, s, out);
        }
    }
}

// Join vertices at bit-identical positions (first occurrence kept), remapping the indices.
void weld(Scene& s) {
    std::map<std::vector<uint8_t>, uint32_t> seen;
    std::vector<glm::vec3> kept;
    std::vector<uint32_t> remap(s.positions.size());
    for (size_t i = 0; i < s.positions.size(); ++i) {
        std::vector<uint8_t> key(sizeof(glm::vec3));
        std::memcpy(key.data(), &s.positions[i], sizeof(glm::vec3));
        auto it = seen.find(key);
        if (it == seen.end()) {
            it = seen.emplace(key, uint32_t(kept.size())).first;
            kept.push_back(s.positions[i]);
        }
        remap[i] = it->second;
    }
    for (uint32_t& i : s.indices) i = remap[i];
    s.positions.swap(kept);
}

Scene named(const std::string& name, float voxel) {
    Scene s;
    s.name = "proc:" + name;
    s.suggested_voxel_size = voxel;
    return s;
}

// ---- the cases ---------------------------------------------------------------------------------------

Scene thin_box() {
    Scene s = named("thin-box", kVoxel);
    s.camera_inside = true;
    Builder b(s);
    const double half = 2.9, t = kBrixel / 3.0;  // world: room half size; wall thickness 1/3 b
    for (int axis = 0; axis < 3; ++axis) {
        for (int side = -1; side <= 1; side += 2) {
            glm::dvec3 lo(-half - 0.5 * t), hi(half + 0.5 * t);  // overlapping at the room's edges
            lo[axis] = side * half - 0.5 * t;
            hi[axis] = side * half + 0.5 * t;
            b.box(lo, hi);
        }
    }
    b.sphere({0.3, -0.2, 0.1}, 1.0, 3);
    return s;
}

Scene thin_wall_tenth() {
    Scene s = named("thin-wall-tenth", kVoxel);
    Builder b(s);
    glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
    const double yaw = 20.0 * kPi / 180.0, pitch = 35.0 * kPi / 180.0;
    glm::dvec3 u = rotate(rotate(x, y, yaw), x, pitch), v = rotate(rotate(y, y, yaw), x, pitch),
               w = rotate(rotate(z, y, yaw), x, pitch);
    b.cuboid({0.0137, -0.0291, 0.0053}, u, v, w, {2.0, 2.0, 0.5 * kBrixel / 10.0});
    return s;
}

Scene quad_open() {
    Scene s = named("quad-open", kVoxel);
    Builder b(s);
    glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
    quad_at(b, {-1.5, 1.2, 0.537}, x, y, 0.75, 0.75);                         // xy plane, facing +z
    quad_at(b, {-1.5, -1.2, 0.2}, z, y, 0.6, 0.9);                            // yz plane, facing +x
    quad_at(b, {1.4, 1.3, -0.3}, x, rotate(y, x, 0.5236), 1.0, 0.8);          // tilted 30 degrees
    glm::dvec3 axis = glm::normalize(glm::dvec3(1, 1, 1));
    quad_at(b, {1.2, -1.0, 0.8}, rotate(x, axis, 0.87), rotate(y, axis, 0.87), 0.5, 0.7);
    quad_at(b, {0.0, 0.0, -1.6}, rotate(x, z, 0.3), rotate(z, rotate(x, z, 0.3), 1.2), 1.5, 0.15);  // strip
    quad_at(b, {0.1, 0.3, 1.9}, rotate(x, y, 1.1), y, 0.04, 0.04);             // 0.8 v across
    return s;
}

Scene foliage() {
    Scene s = named("foliage", kVoxel);
    Builder b(s);
    Rng rng(0x666f6c69);  // "foli"
    for (int n = 0; n < 200; ++n) {
        glm::dvec3 c = rng.in_box(glm::dvec3(-2.5), glm::dvec3(2.5));
        double size = rng.uniform(1.0, 4.0) * double(kVoxel);
        glm::dvec3 up = glm::normalize(glm::dvec3(0, 1, 0) + 0.3 * rng.unit_vector());
        glm::dvec3 h1 = rotate(perpendicular(up), up, rng.uniform(0.0, 2.0 * kPi));
        glm::dvec3 h2 = glm::cross(up, h1);  // the second card at 90 degrees, crossing on the up line
        quad_at(b, c, h1, up, 0.5 * size, 0.5 * size);
        quad_at(b, c, h2, up, 0.5 * size, 0.5 * size);
    }
    return s;
}

Scene pillars() {
    Scene s = named("pillars", kVoxel);
    Builder b(s);
    const double w = double(kVoxel) / 3.0;  // world: 1/3 v
    for (int i = 0; i < 10; ++i) {
        double x = -2.25 + 0.5 * i;
        double yaw = (i % 2) ? 0.2 + 0.13 * i : 0.0;  // every other one turned about y
        b.box({x - 0.5 * w, -1.5, 0.1 * i - 0.5 * w}, {x + 0.5 * w, 1.5, 0.1 * i + 0.5 * w}, false, yaw);
    }
    return s;
}

Scene needles() {
    Scene s = named("needles", kVoxel);
    Builder b(s);
    const double side = kBrixel / 10.0, length = 2.5;  // world: prism cross-section side, prism length
    Rng rng(0x6e656564);                                // "need"
    for (int i = 0; i < 6; ++i) {
        glm::dvec3 d = rng.unit_vector(), e1 = perpendicular(d), e2 = glm::cross(d, e1);
        glm::dvec3 c(-1.8 + 0.7 * i, 0.8, 0.0);
        glm::dvec3 start = c - 0.5 * length * d;
        std::vector<glm::dvec2> tri;
        for (int k = 0; k < 3; ++k) {
            double a = 2.0 * kPi * k / 3.0;
            tri.emplace_back(side / std::sqrt(3.0) * std::cos(a), side / std::sqrt(3.0) * std::sin(a));
        }
        prism(b, tri, start, e1, e2, d, length);
    }
    const double needle = 2.0, width = needle / 1000.0;  // world: open needles of aspect 1000:1
    for (int i = 0; i < 6; ++i) {
        glm::dvec3 d = rng.unit_vector(), e = perpendicular(d);
        glm::dvec3 tip(-1.8 + 0.7 * i, -1.2, 0.3 * (i % 3) - 0.3);
        tip -= 0.5 * needle * d;
        uint32_t a = b.vertex(tip), p = b.vertex(tip + needle * d + 0.5 * width * e),
                 q = b.vertex(tip + needle * d - 0.5 * width * e);
        b.triangle(a, p, q);
    }
    return s;
}

Scene flipped() {
    Scene s = named("flipped", kVoxel);
    Builder b(s);
    b.sphere({0, 0, 0}, 2.0, 4);
    reverse_random_triangles(s, 0x666c6970, s.triangle_count() / 2);
    return s;
}

Scene duplicated() {
    Scene s = named("duplicated", kVoxel);
    Builder b(s);
    b.sphere({-1.0, 0.0, 0.0}, 1.2, 3);
    b.sphere({1.4, 1.0, 0.5}, 0.5, 2);
    b.box({0.6, -1.4, -0.8}, {2.2, -0.2, 0.6}, false, 0.4);
    duplicate_triangles(s);
    return s;
}

Scene fins() {
    Scene s = named("fins", kVoxel);
    Builder b(s);
    // Four fins on the edge A-B (x = -1.5), 1.5 world long, at 0, 70, 160 and 250 degrees about y.
    uint32_t a = b.vertex({-1.5, -1.0, 0.0}), bb = b.vertex({-1.5, 1.0, 0.0});
    for (double deg : {0.0, 70.0, 160.0, 250.0}) {
        double r = deg * kPi / 180.0;
        glm::dvec3 d(1.5 * std::cos(r), 0.0, 1.5 * std::sin(r));
        uint32_t p = b.vertex(b.local(a) + d), q = b.vertex(b.local(bb) + d);
        b.triangle(a, p, q);
        b.triangle(a, q, bb);
    }
    // Three unit quads in three octants around P, sharing only P.
    uint32_t p = b.vertex({1.2, 0.0, 0.0});
    const glm::dvec3 edges[3][2] = {{{1, 0, 0}, {0, 1, 0}}, {{0, 0, -1}, {-1, 0, 0}}, {{0, 0, 1}, {0, -1, 0}}};
    for (const auto& e : edges) {
        glm::dvec3 o = b.local(p);
        uint32_t q1 = b.vertex(o + e[0]), q2 = b.vertex(o + e[0] + e[1]), q3 = b.vertex(o + e[1]);
        b.triangle(p, q1, q2);
        b.triangle(p, q2, q3);
    }
    return s;
}

Scene boxes_touching() {
    Scene s = named("boxes-touching", kVoxel);
    Builder b(s);
    b.box({-1.5, -0.5, -0.5}, {-0.5, 0.5, 0.5});  // A
    b.box({-0.5, 0.5, -0.5}, {0.5, 1.5, 0.5});    // B: meets A along the edge x = -0.5, y = 0.5
    b.box({0.5, 1.5, 0.5}, {1.5, 2.5, 1.5});      // C: meets B at the vertex (0.5, 1.5, 0.5)
    b.box({-1.5, -1.5, -0.5}, {-0.5, -0.5, 0.5}); // D: shares A's whole face y = -0.5
    weld(s);  // the meeting edge, vertex and face become shared indices
    return s;
}

Scene coplanar_overlap() {
    Scene s = named("coplanar-overlap", kVoxel);
    Builder b(s);
    glm::dvec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
    quad_at(b, {-1.25, 1.0, 0.0}, x, y, 0.75, 0.75);   // identical pair, opposite winding
    quad_at(b, {-1.25, 1.0, 0.0}, y, x, 0.75, 0.75);
    quad_at(b, {0.75, 1.0, 0.0}, x, y, 0.75, 0.75);    // overlapping by half, opposite winding
    quad_at(b, {1.5, 1.375, 0.0}, y, x, 0.75, 0.75);
    glm::dvec3 u = rotate(x, glm::normalize(glm::dvec3(1, 2, 0.5)), 0.7), v = rotate(z, glm::normalize(glm::dvec3(1, 2, 0.5)), 0.7);
    glm::dvec3 c(0.0, -0.6, 0.4);
    quad_at(b, c, u, v, 0.8, 0.6);                      // tilted pair overlapping by half
    quad_at(b, c + 0.8 * u + 0.3 * v, v, u, 0.8, 0.6);
    b.box({-0.5, -2.5, -0.5}, {0.5, -1.5, 0.5});        // a solid's face and a reversed quad half on it
    quad_at(b, {0.25, -1.5, 0.0}, x, z, 0.5, 0.5);
    return s;
}

Scene interpenetrating() {
    Scene s = named("interpenetrating", kVoxel);
    Builder b(s);
    b.sphere({-0.6, 0.0, 0.0}, 1.0, 3);
    b.sphere({0.6, 0.0, 0.0}, 1.0, 3);
    b.box({-0.4, -1.5, -0.4}, {0.4, 1.5, 0.4}, false, 0.4);
    glm::dvec3 axis = glm::normalize(glm::dvec3(1, 1, 0));
    b.cuboid({0.8, -1.4, 0.6}, rotate({1, 0, 0}, axis, 0.6), rotate({0, 1, 0}, axis, 0.6),
             rotate({0, 0, 1}, axis, 0.6), {0.9, 0.3, 0.3});
    b.box({0.3, -1.8, 0.3}, {1.3, -1.0, 1.3});
    return s;
}

Scene huge_triangles() {
    Scene s = named("huge-triangles", kVoxel);
    Builder b(s);
    b.sphere({0, 0, 0}, 1.0, 3);
    b.box({0.8, -1.0, -0.4}, {1.6, -0.2, 0.4});
    s.fit_bounds = scene_bounds(s);
    glm::vec3 e = s.fit_bounds->max - s.fit_bounds->min;
    const double far = 100.0 * std::max(e.x, std::max(e.y, e.z));  // world: 100x the object's extent
    // A ground plane below the object, facing up.
    quad(b, {-far, -1.25, far}, {far, -1.25, far}, {far, -1.25, -far}, {-far, -1.25, -far});
    // The plane x + 0.3 y = 2.2 beside the object, and z = -2.2 behind it: one triangle each.
    glm::dvec3 n = glm::normalize(glm::dvec3(1, 0.3, 0)), t1 = perpendicular(n), t2 = glm::cross(n, t1);
    glm::dvec3 o = n * (2.2 / glm::length(glm::dvec3(1, 0.3, 0)));
    b.oriented(b.vertex(o + far * t1), b.vertex(o - far * t1 + far * t2), b.vertex(o - far * t1 - far * t2), -n);
    b.oriented(b.vertex({-far, -far, -2.2}), b.vertex({far, -far, -2.2}), b.vertex({0.0, far, -2.2}),
               glm::dvec3(0, 0, 1));
    return s;
}

Scene slivers() {
    Scene s = named("slivers", kVoxel);
    Builder b(s);
    // Side triangles h x chord w: aspect (longest edge / its altitude) ~ h / w; h 4, r 0.5.
    closed_cylinder(b, {-1.0, -2.0, 0.0}, 0.5, 4.0, 79);   // w = 0.0398: ~100:1
    closed_cylinder(b, {1.0, -2.0, 0.0}, 0.5, 4.0, 785);   // w = 0.0040: ~1000:1
    return s;
}

Scene t_junctions() {
    Scene s = named("t-junctions", kVoxel);
    Builder b(s);
    const double h = 2.0;  // world: half size of the box
    int f = 0;
    for (int axis = 0; axis < 3; ++axis) {
        for (int side = -1; side <= 1; side += 2, ++f) {
            glm::dvec3 n(0.0), u(0.0), v(0.0);
            n[axis] = side;
            u[(axis + 1) % 3] = 1;
            v[(axis + 2) % 3] = 1;
            // Each half of the face (u < 0, u > 0) its own grid of cells, none shared: T-junctions on
            // the middle line and on every box edge.
            for (int half = 0; half < 2; ++half) {
                int cells = 2 + f + half;
                double u0 = half ? 0.0 : -h;
                std::vector<uint32_t> grid((cells + 1) * (cells + 1));
                for (int i = 0; i <= cells; ++i)
                    for (int j = 0; j <= cells; ++j)
                        grid[i * (cells + 1) + j] =
                            b.vertex(h * n + (u0 + h * i / cells) * u + (-h + 2.0 * h * j / cells) * v);
                for (int i = 0; i < cells; ++i) {
                    for (int j = 0; j < cells; ++j) {
                        uint32_t q0 = grid[i * (cells + 1) + j], q1 = grid[(i + 1) * (cells + 1) + j],
                                 q2 = grid[(i + 1) * (cells + 1) + j + 1], q3 = grid[i * (cells + 1) + j + 1];
                        b.oriented(q0, q1, q2, n);
                        b.oriented(q0, q2, q3, n);
                    }
                }
            }
        }
    }
    return s;
}

Scene zero_area() {
    Scene s = named("zero-area", kVoxel);
    Builder b(s);
    b.sphere({0, 0, 0}, 1.5, 3);
    Rng rng(0x7a65726f);  // "zero"
    // Points on a 1/64 world lattice in the shell 2 < |p| < 2.7, so sums of lattice steps stay exact in
    // float and the collinear triples are exactly collinear.
    auto lattice_point = [&]() {
        for (;;) {
            glm::dvec3 p = glm::round(rng.in_box(glm::dvec3(-2.7), glm::dvec3(2.7)) * 64.0) / 64.0;
            double r = glm::length(p);
            if (r > 2.0 && r < 2.7) return p;
        }
    };
    for (int i = 0; i < 10; ++i) {  // one vertex three times
        uint32_t a = b.vertex(lattice_point());
        b.triangle(a, a, a);
    }
    for (int i = 0; i < 10; ++i) {  // three vertices at one position
        glm::dvec3 p = lattice_point();
        b.triangle(b.vertex(p), b.vertex(p), b.vertex(p));
    }
    for (int i = 0; i < 10; ++i) {  // three distinct collinear vertices
        glm::dvec3 p = lattice_point();
        glm::dvec3 d = glm::dvec3(rng.next() % 5, rng.next() % 5, 1.0 + double(rng.next() % 4)) / 32.0;
        if (glm::length(p + 2.0 * d) > 2.75 || glm::length(p + 2.0 * d) < 2.0) d = -d;
        b.triangle(b.vertex(p), b.vertex(p + 0.5 * d), b.vertex(p + 2.0 * d));
    }
    for (int i = 0; i < 5; ++i) {  // a repeated index: an edge and its own end
        glm::dvec3 p = lattice_point();
        uint32_t a = b.vertex(p), c = b.vertex(p + glm::dvec3(0.0, 0.0, p.z > 0 ? -0.125 : 0.125));
        b.triangle(a, c, a);
    }
    return s;
}

Scene open_borders() {
    Scene s = named("open-borders", kVoxel);
    Builder b(s);
    std::vector<glm::dvec2> hemi;  // equator to pole, radius 1.5
    for (int k = 0; k <= 12; ++k) {
        double a = 0.5 * kPi * k / 12.0;
        hemi.emplace_back(k == 12 ? 0.0 : 1.5 * std::cos(a), 1.5 * std::sin(a));
    }
    revolve(b, {-1.2, -0.7, 0.0}, hemi, 48);
    std::vector<glm::dvec2> tube;  // r 0.7, 2.5 tall, no caps
    for (int k = 0; k <= 5; ++k) tube.emplace_back(0.7, -1.25 + 0.5 * k);
    revolve(b, {1.6, 0.0, 0.0}, tube, 48);
    return s;
}

Scene thin_shell() {
    Scene s = named("thin-shell", kVoxel);
    Builder b(s);
    b.sphere({0, 0, 0}, 2.0, 4);
    b.sphere({0, 0, 0}, 2.0 - kBrixel / 3.0, 4, /*inward=*/true);
    return s;
}

Scene subvoxel() {
    Scene s = named("subvoxel", kVoxel);
    Builder b(s);
    Rng rng(0x73756276);  // "subv"
    int n = 0;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i, ++n) {
                glm::dvec3 c(-1.5 + i, -1.5 + j, -0.5 + k);
                double size = rng.uniform(0.2, 0.8) * double(kVoxel);  // sphere diameter, box edge
                if (n % 2 == 0)
                    b.sphere(c, 0.5 * size, 2);
                else
                    b.box(c - 0.5 * size, c + 0.5 * size, false, rng.uniform(0.0, kPi));
            }
    return s;
}

// Spheres and a turned box within |p| < 2.2 (the base of far-* and scale-*).
void base_solids(Builder& b) {
    b.sphere({-1.0, 0.0, 0.0}, 1.0, 3);
    b.sphere({1.2, 0.8, 0.0}, 0.5, 3);
    b.sphere({0.9, -1.0, 0.6}, 0.25, 2);
    b.box({0.3, -0.6, -0.9}, {1.9, 0.2, -0.1}, false, 0.4);
}

Scene placed(const std::string& name, glm::dvec3 offset, double scale) {
    Scene s = named(name, float(double(kVoxel) * scale));
    Builder b(s, offset, scale);
    base_solids(b);
    return s;
}

Scene mixed_winding_room() {
    Scene s = make_procedural("room");
    s.name = "proc:mixed-winding-room";
    reverse_random_triangles(s, 0x726f6f6d, s.triangle_count() / 3);  // "room"
    return s;
}

Scene stairs() {
    Scene s = named("stairs", kVoxel);
    Builder b(s);
    const int steps = 20;
    const double rise = kBrixel, run = 2.0 * double(kVoxel), base = 0.3;  // world
    // Profile in (x, y), star-shaped from its first vertex (the bottom of the top end).
    std::vector<glm::dvec2> poly = {{steps * run, 0.0}, {0.0, 0.0}};
    for (int k = 0; k < steps; ++k) {
        double top = base + (k + 1) * rise;
        poly.emplace_back(k * run, top);
        poly.emplace_back((k + 1) * run, top);
    }
    prism(b, poly, {-0.5 * steps * run, -0.3, -1.0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 2.0);
    return s;
}

Scene fence() {
    Scene s = named("fence", kVoxel);
    Builder b(s);
    const double t = 0.5 * kBrixel, gap = 3.0 * double(kVoxel);  // world: bar thickness, bar spacing
    for (int i = -5; i <= 5; ++i)
        b.box({i * gap - 0.5 * t, -1.3, -0.5 * t}, {i * gap + 0.5 * t, 1.3, 0.5 * t});
    for (int j = -4; j <= 4; ++j)
        b.box({-1.6, j * gap - 0.5 * t, -0.5 * t}, {1.6, j * gap + 0.5 * t, 0.5 * t});
    return s;
}

Scene voxel_aligned() {
    const float voxel = 0.125f;
    Scene s = named("voxel-aligned", voxel);
    Builder b(s);
    // Bounds symmetric about 0, so the fit's grid_min is exactly -32 v = -4 and voxel planes are multiples
    // of 0.125; brixel planes are grid_min + k v / 7 (to float rounding).
    const double bx = double(voxel) / 7.0;
    b.box({-3.0, -1.0, -1.0}, {-1.0, 1.0, 1.0});  // every face on a voxel plane
    b.box({-4.0 + (40 * 7 + 3) * bx, -4.0 + (24 * 7 + 2) * bx, -4.0 + (24 * 7 + 5) * bx},
          {3.0, -4.0 + (40 * 7 + 1) * bx, -4.0 + (39 * 7 + 6) * bx});  // faces on brixel planes
    quad_at(b, {0.0, 0.0, 0.0}, {0, 1, 0}, {0, 0, 1}, 2.0, 2.0);      // open quad on the voxel plane x = 0
    return s;
}

Scene open_room() {
    Scene s = named("open-room", kVoxel);
    Builder b(s);
    b.box({-2.5, -2.5, -2.5}, {2.5, 2.5, 2.5}, /*inward=*/true);
    // Drop the +z wall (its two triangles): an open box seen from inside and through the opening.
    std::vector<uint32_t> kept;
    for (size_t t = 0; t < s.indices.size(); t += 3) {
        bool wall = true;
        for (int k = 0; k < 3; ++k) wall = wall && s.positions[s.indices[t + k]].z == 2.5f;
        if (!wall) kept.insert(kept.end(), s.indices.begin() + t, s.indices.begin() + t + 3);
    }
    s.indices.swap(kept);
    b.box({-1.0, -2.5, -1.0}, {0.5, -1.0, 0.5}, false, 0.3);
    return s;
}

struct Case {
    const char* name;
    Scene (*make)();
};

const Case kCases[] = {
    {"thin-box", thin_box},
    {"thin-wall-tenth", thin_wall_tenth},
    {"quad-open", quad_open},
    {"foliage", foliage},
    {"pillars", pillars},
    {"needles", needles},
    {"flipped", flipped},
    {"duplicated", duplicated},
    {"fins", fins},
    {"boxes-touching", boxes_touching},
    {"coplanar-overlap", coplanar_overlap},
    {"interpenetrating", interpenetrating},
    {"huge-triangles", huge_triangles},
    {"slivers", slivers},
    {"t-junctions", t_junctions},
    {"zero-area", zero_area},
    {"open-borders", open_borders},
    {"thin-shell", thin_shell},
    {"subvoxel", subvoxel},
    {"far-1e4", [] { return placed("far-1e4", glm::dvec3(1.0, -2.0, 3.0) * 1e4, 1.0); }},
    {"far-1e5", [] { return placed("far-1e5", glm::dvec3(1.0, -2.0, 3.0) * 1e5, 1.0); }},
    {"scale-1e-4", [] { return placed("scale-1e-4", glm::dvec3(0.0), 1e-4); }},
    {"scale-1e4", [] { return placed("scale-1e4", glm::dvec3(0.0), 1e4); }},
    {"mixed-winding-room", mixed_winding_room},
    {"stairs", stairs},
    {"fence", fence},
    {"voxel-aligned", voxel_aligned},
    {"open-room", open_room},
};

}  // namespace

std::vector<std::string> hard_case_names() {
    std::vector<std::string> out;
    for (const Case& c : kCases) out.push_back(c.name);
    return out;
}

Scene make_hard_case(const std::string& name) {
    for (const Case& c : kCases)
        if (name == c.name) return c.make();
    throw std::invalid_argument("unknown hard case '" + name + "'");
}

}  // namespace bxc
