// ground_truth.h - exact answers about a scene: closest distances, ray hits and the closest approach
// of a segment.
//
// Embree 3 only finds candidate triangles; every final answer is computed in double from the float
// vertices, relative to a local origin (the query point, the ray origin, the segment), so a scene far
// from the world origin measures Brixel, not the reference's float rounding. What "exact" means for
// each query is stated next to it (docs/conformance.md, "What the reference computes").
//
// Built once (RTC_SCENE_FLAG_ROBUST, high build quality); every query is const and thread-safe, so
// one GroundTruth serves all worker threads of a measurement.
#ifndef BRIXEL_CONFORMANCE_GROUND_TRUTH_H
#define BRIXEL_CONFORMANCE_GROUND_TRUTH_H

#include <cstdint>
#include <memory>

#include <glm/vec3.hpp>

#include "brixel_conformance/scene.h"

namespace bxc {

struct GroundTruthHit {
    float t = -1.0f;             // world distance along the unit direction; < 0 on a miss (float(t_exact))
    double t_exact = -1.0;       // world, the double-precision hit parameter; < 0 on a miss
    glm::vec3 normal{0.0f};      // unit geometric normal (b - a) x (c - a) of the hit triangle (not flipped)
    uint32_t prim = UINT32_MAX;  // triangle index, UINT32_MAX on a miss

    bool hit() const { return t >= 0.0f; }
};

class GroundTruth {
public:
    // Copies the scene's triangles into Embree and builds the BVH. The scene need not outlive this.
    // Throws std::runtime_error when Embree fails or the scene is empty.
    explicit GroundTruth(const Scene& scene);
    ~GroundTruth();
    GroundTruth(const GroundTruth&) = delete;
    GroundTruth& operator=(const GroundTruth&) = delete;

    // Exact unsigned distance (world) from p to the nearest triangle, or +inf when no triangle is
    // within `radius` (world, > 0, finite: always bound it, unbounded queries are 10-60x slower).
    // float(closest_distance_exact(p, radius)).
    float closest_distance(glm::vec3 p, float radius) const;

    // The same for a double query point, in double: Embree's point query (its radius padded by the
    // float rounding of the query point and of Embree's own sphere/box tests) finds every triangle that
    // can lie within `radius`; each candidate's distance is computed in double relative to p
    // (point_triangle_distance2) and the minimum <= radius is returned. Exact up to double rounding
    // (~1e-16 relative to the distance, not to the coordinates).
    double closest_distance_exact(glm::dvec3 p, double radius) const;

    // First hit of origin + t dir for t in [tnear, tfar] (dir unit length; t world), skipping triangle
    // `skip` (UINT32_MAX: none). Embree finds the candidates: every triangle its robust test hits on the
    // ray and on 4 rays offset sideways by a few float ulps (which catch the edge and vertex hits a float
    // test can miss), within [tnear, first Embree hit + a margin]; each candidate is re-intersected in
    // double relative to the ray origin (Moeller-Trumbore, closed triangles: barycentric slack 1e-12) and
    // the nearest double hit in [tnear, tfar] is returned (t_exact; t = float(t_exact)).
    GroundTruthHit intersect(glm::vec3 origin, glm::vec3 dir, float tnear, float tfar,
                             uint32_t skip = UINT32_MAX) const;

    // Exact minimum distance (world) between segment [a, b] and the scene, needed only up to `limit`
    // (world, > 0): returns the exact distance when it is < limit, otherwise some value >= limit.
    // float(segment_closest_approach_exact(a, b, limit)).
    float segment_closest_approach(glm::vec3 a, glm::vec3 b, float limit) const;

    // The same in double: candidates from Embree point queries along the segment (radii padded by the
    // float rounding of the sample points), each candidate's distance in double
    // (segment_triangle_distance, relative to the triangle).
    double segment_closest_approach_exact(glm::dvec3 a, glm::dvec3 b, double limit) const;

    // Triangle i's vertices (world).
    void triangle(uint32_t i, glm::vec3& a, glm::vec3& b, glm::vec3& c) const;
    uint32_t triangle_count() const;

    struct Impl;  // opaque (Embree objects and a copy of the triangles)

private:
    std::unique_ptr<Impl> impl_;
};

// Exact distance between segment [p, q] and triangle (a, b, c), in double: 0 if the segment crosses
// the triangle, else the minimum over the 3 edge-segment distances and the 2 endpoint-triangle
// distances.
double segment_triangle_distance(glm::dvec3 p, glm::dvec3 q, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c);

// Squared distance (world^2) from p to triangle (a, b, c), in double: the plane distance where p projects
// inside the triangle (tested against its three edge planes), else the nearest edge; degenerate
// triangles (sin of their angle below 1e-12) as the segment or point they are. The float version shared
// with the GPU (bx_hlsl::bx_closest_point_triangle) loses ~1e-3 brixel and more on long slivers; the
// ground truth must not.
double point_triangle_distance2(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c);

// Exact distance between segments [p0, p1] and [q0, q1], in double (degenerate segments allowed).
double segment_segment_distance(glm::dvec3 p0, glm::dvec3 p1, glm::dvec3 q0, glm::dvec3 q1);

// Ray (origin o, direction d, any length) against triangle (a, b, c) in double, relative to o
// (Moeller-Trumbore): the parameter t (units of |d|) of the crossing, or -1 when the ray's line misses
// the closed triangle (barycentric slack 1e-12, so a ray exactly through an edge shared by two triangles
// hits both) or lies in its plane. Degenerate triangles are never hit.
double ray_triangle_t(glm::dvec3 o, glm::dvec3 d, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c);

}  // namespace bxc

#endif
