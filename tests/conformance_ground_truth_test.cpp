// conformance_ground_truth_test.cpp - the CPU parts of the conformance library (in conformance_lib_test,
// no GPU): statistics, the Embree ground truth (double reference far from the origin, rays through
// edges and vertices) and the triangle/box overlap tests cross-checked.
//
// Links: brixel_conformance_core (or brixel_conformance, which contains it), GTest::gtest_main.
// Compile definition: BRIXEL_DATA_DIR="<source>/data/meshes" (tests that need a mesh file skip without it).
// Tolerances are in brixels (voxel_size / 7) unless stated.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/fit.h"
#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/measure.h"
#include "brixel_conformance/random.h"
#include "brixel_conformance/rays.h"
#include "brixel_conformance/reference_field.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/stats.h"
#include "brixel_conformance/triangle_bins.h"
#include "brixel_geometry/geometry.h"
#include "conformance_lib_support.h"

using namespace bxc;
using bxtest::unit_quad;

// ---- statistics ------------------------------------------------------------------------------------

TEST(Stats, KnownVector) {
    std::vector<double> v;
    for (int i = 100; i >= 1; --i) v.push_back(i);
    Summary s = summarize(v);
    EXPECT_EQ(s.count, 100u);
    EXPECT_DOUBLE_EQ(s.p50, 50.5);   // position 49.5 between 50 and 51
    EXPECT_DOUBLE_EQ(s.p99, 99.01);  // position 98.01 between 99 and 100
    EXPECT_DOUBLE_EQ(s.max, 100.0);
}

TEST(Stats, SingleAndEmpty) {
    std::vector<double> one = {3.5};
    Summary s = summarize(one);
    EXPECT_EQ(s.count, 1u);
    EXPECT_EQ(s.p50, 3.5);
    EXPECT_EQ(s.p99, 3.5);
    EXPECT_EQ(s.max, 3.5);
    std::vector<double> none;
    Summary e = summarize(none);
    EXPECT_EQ(e.count, 0u);
    EXPECT_TRUE(std::isnan(e.p50) && std::isnan(e.p99) && std::isnan(e.max));
}

// ---- ground truth ----------------------------------------------------------------------------------

TEST(GroundTruth, ClosestDistance) {
    GroundTruth gt(unit_quad());
    EXPECT_NEAR(gt.closest_distance({0.25f, 0.25f, 0.5f}, 1.0f), 0.5f, 1e-6f);    // above the face
    EXPECT_NEAR(gt.closest_distance({2.0f, 0.5f, 0.0f}, 2.0f), 1.0f, 1e-6f);      // beside an edge
    EXPECT_NEAR(gt.closest_distance({2.0f, 2.0f, 1.0f}, 3.0f), std::sqrt(3.0f), 1e-6f);  // off a corner
    EXPECT_TRUE(std::isinf(gt.closest_distance({0.5f, 0.5f, 0.5f}, 0.4f)));      // nothing within radius
}

TEST(GroundTruth, RayHitAndNormal) {
    GroundTruth gt(unit_quad());
    GroundTruthHit h = gt.intersect({0.3f, 0.4f, 2.0f}, {0, 0, -1}, 0.0f, 10.0f);
    ASSERT_TRUE(h.hit());
    EXPECT_NEAR(h.t, 2.0f, 1e-6f);
    EXPECT_NEAR(h.normal.z, 1.0f, 1e-6f);  // (b - a) x (c - a), not flipped toward the ray
    EXPECT_LT(h.prim, 2u);
    GroundTruthHit below = gt.intersect({0.3f, 0.4f, -1.0f}, {0, 0, 1}, 0.0f, 10.0f);
    ASSERT_TRUE(below.hit());
    EXPECT_NEAR(below.t, 1.0f, 1e-6f);
    EXPECT_NEAR(below.normal.z, 1.0f, 1e-6f);
    EXPECT_FALSE(gt.intersect({1.5f, 0.4f, 2.0f}, {0, 0, -1}, 0.0f, 10.0f).hit());  // beside the quad
    EXPECT_FALSE(gt.intersect({0.3f, 0.4f, 2.0f}, {0, 0, -1}, 0.0f, 1.5f).hit());   // tfar too short
}

TEST(GroundTruth, SegmentDistances) {
    // Skew segments 1 apart; parallel segments; a segment piercing a triangle.
    EXPECT_NEAR(segment_segment_distance({0, 0, 0}, {1, 0, 0}, {0.5, -1, 1}, {0.5, 1, 1}), 1.0, 1e-12);
    EXPECT_NEAR(segment_segment_distance({0, 0, 0}, {1, 0, 0}, {0.5, 2, 0}, {3, 2, 0}), 2.0, 1e-12);
    EXPECT_NEAR(segment_segment_distance({0, 0, 0}, {1, 0, 0}, {3, 0, 0}, {4, 0, 0}), 2.0, 1e-12);
    glm::dvec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    EXPECT_EQ(segment_triangle_distance({0.2, 0.2, -1}, {0.2, 0.2, 1}, a, b, c), 0.0);
    EXPECT_NEAR(segment_triangle_distance({0.2, 0.2, 0.5}, {0.2, 0.2, 1}, a, b, c), 0.5, 1e-7);
    EXPECT_NEAR(segment_triangle_distance({2, -1, 0.5}, {2, 1, 0.5}, a, b, c), std::sqrt(1.25), 1e-7);
}

// point_triangle_distance2 against the distance to a segment sampled finely (an independent expectation):
// a needle whose three vertices are collinear up to float rounding (proc:zero-area's: the region tests of
// the closest-point formula took a vertex 2.8 voxels away for a point 0.07 voxels from it), a triangle
// with a repeated vertex, a point, and a regular triangle from every side.
TEST(GroundTruth, PointTriangleDistanceOfDegenerateTriangles) {
    auto sampled_segment = [](glm::dvec3 p, glm::dvec3 a, glm::dvec3 b) {
        double best = INFINITY;
        for (int i = 0; i <= 200000; ++i) best = std::min(best, glm::length(p - (a + (b - a) * (i / 200000.0))));
        return best;
    };
    const glm::dvec3 a(15.4687502165, 12.2187503097, 30.8125000326), m(15.7812502119, 12.8437503004, 31.2812500256),
        b(16.7187501979, 14.7187502724, 32.6875000047);
    const glm::dvec3 p(16.7142857, 14.5714286, 32.5714286);
    const double needle = sampled_segment(p, a, b);
    EXPECT_LT(needle, 0.2);
    EXPECT_NEAR(std::sqrt(point_triangle_distance2(p, a, m, b)), needle, 1e-4);  // 1e-4: the sampling step
    EXPECT_NEAR(std::sqrt(point_triangle_distance2(p, m, b, a)), needle, 1e-4);
    EXPECT_NEAR(std::sqrt(point_triangle_distance2(p, a, a, b)), needle, 1e-4);
    EXPECT_NEAR(std::sqrt(point_triangle_distance2(p, b, b, b)), glm::length(p - b), 1e-12);
    const glm::dvec3 t0(0, 0, 0), t1(2, 0, 0), t2(0, 2, 0);
    EXPECT_NEAR(point_triangle_distance2({0.5, 0.5, 0.75}, t0, t1, t2), 0.5625, 1e-12);  // above the face
    EXPECT_NEAR(point_triangle_distance2({0.5, 0.5, -0.75}, t0, t2, t1), 0.5625, 1e-12);  // below, either winding
    EXPECT_NEAR(point_triangle_distance2({1, -1, 0}, t0, t1, t2), 1.0, 1e-12);           // beside an edge
    EXPECT_NEAR(point_triangle_distance2({2, 2, 0}, t0, t1, t2), 2.0, 1e-12);            // beside the long edge
    EXPECT_NEAR(point_triangle_distance2({-1, -1, 1}, t0, t1, t2), 3.0, 1e-12);          // off a corner
}

TEST(GroundTruth, SegmentClosestApproach) {
    GroundTruth gt(unit_quad());
    // Parallel to the quad, 0.25 above it, starting and ending far outside it.
    EXPECT_NEAR(gt.segment_closest_approach({-3, 0.5f, 0.25f}, {4, 0.5f, 0.25f}, 0.5f), 0.25f, 1e-6f);
    // Crossing it.
    EXPECT_EQ(gt.segment_closest_approach({0.5f, 0.5f, -1}, {0.5f, 0.5f, 1}, 0.5f), 0.0f);
    // Passing beside a corner: closest approach to the corner (1, 1, 0) is 0.3 / sqrt(2) * 2 = ...
    float expected = float(segment_segment_distance({1.3, 0.0, 0.1}, {2.3, 1.0, 0.1}, {1, 0, 0}, {1, 1, 0}));
    EXPECT_NEAR(gt.segment_closest_approach({1.3f, 0.0f, 0.1f}, {2.3f, 1.0f, 0.1f}, 1.0f), expected, 1e-6f);
    // Farther than the limit: only ">= limit" is promised.
    EXPECT_GE(gt.segment_closest_approach({-3, 0.5f, 5}, {4, 0.5f, 5}, 1.0f), 1.0f);
}

// Far from the origin the answers are double, relative to the query: a triangle at 1e5 (float ulp there
// 0.0078) and points 0.001 and 0.005 from its plane, which float cannot even represent.
TEST(GroundTruth, ExactFarFromOrigin) {
    const float o = 1e5f;
    for (glm::vec3 tilt : {glm::vec3(0, 0, 0), glm::vec3(0.5f, 0.25f, 0)}) {  // axis-aligned and tilted
        Scene s;
        s.name = "far";
        s.positions = {{o, o, o}, {o + 1, o, o + tilt.x}, {o, o + 1, o + tilt.y}};
        s.indices = {0, 1, 2};
        GroundTruth gt(s);
        glm::dvec3 a(s.positions[0]), b(s.positions[1]), c(s.positions[2]);
        glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
        for (double h : {0.001, 0.005}) {
            glm::dvec3 p = a + 0.25 * (b - a) + 0.25 * (c - a) + h * n;
            // Independent expectation: the plane distance, with p - a exact (Sterbenz: p and a are close).
            double expected = std::fabs(glm::dot(p - a, n));
            double got = gt.closest_distance_exact(p, 0.01);
            EXPECT_NEAR(got, expected, 1e-9 * expected) << "h " << h;  // 1e-9 relative: double rounding only
            // The radius barely above the distance still finds it (the float query point is up to half an
            // ulp, 0.0039, off: the Embree radius is padded by it).
            EXPECT_NEAR(gt.closest_distance_exact(p, 1.2 * expected), expected, 1e-9 * expected) << "h " << h;
            // The float interface alone cannot: its query point rounds onto or off the plane.
            float f = gt.closest_distance(glm::vec3(p), 0.01f);
            EXPECT_GT(std::fabs(double(f) - expected), 0.1 * expected) << "h " << h;
        }
    }
    // A segment 0.002 above it, in double.
    Scene s;
    s.name = "far";
    s.positions = {{o, o, o}, {o + 1, o, o}, {o, o + 1, o}};
    s.indices = {0, 1, 2};
    GroundTruth gt(s);
    glm::dvec3 base(o, o, o);
    glm::dvec3 p0 = base + glm::dvec3(0.1, 0.1, 0.002), p1 = base + glm::dvec3(0.3, 0.2, 0.002);
    double d = gt.segment_closest_approach_exact(p0, p1, 0.01);
    EXPECT_NEAR(d, p0.z - double(o), 1e-9 * 0.002);  // p0.z - o is exact (Sterbenz)
}

// A ray exactly through the diagonal shared by the quad's two triangles, through a boundary edge and
// through a vertex is found; its t is double; `skip` excludes one triangle.
TEST(GroundTruth, RayThroughEdgesAndVertices) {
    for (float shift : {0.0f, 1e5f}) {
        Scene s = unit_quad();
        for (glm::vec3& p : s.positions) p += glm::vec3(shift);
        GroundTruth gt(s);
        glm::vec3 base(shift);
        struct Case { glm::vec3 at; const char* what; };
        for (Case c : {Case{{0.5f, 0.5f, 0}, "shared diagonal"}, Case{{1.0f, 0.5f, 0}, "boundary edge"},
                       Case{{0.0f, 0.0f, 0}, "corner vertex"}, Case{{1.0f, 1.0f, 0}, "shared vertex"},
                       Case{{0.25f, 0.25f, 0}, "shared diagonal, quarter"}}) {
            glm::vec3 origin = base + c.at + glm::vec3(0, 0, 2);
            GroundTruthHit h = gt.intersect(origin, {0, 0, -1}, 0.0f, 10.0f);
            ASSERT_TRUE(h.hit()) << c.what << " at " << shift;
            EXPECT_EQ(h.t_exact, 2.0) << c.what;  // every quantity is exact here
            EXPECT_EQ(h.t, 2.0f);
            // Oblique through the same point: only where the point is inside the quad (a shared edge), since
            // the float origin moves the crossing by ~1e-7 and off a boundary edge that is a true miss.
            if (std::string(c.what).find("shared diagonal") == std::string::npos) continue;
            glm::vec3 d = glm::normalize(glm::vec3(0.3f, -0.2f, -1.0f));
            glm::vec3 o2 = base + c.at - 3.0f * d;
            GroundTruthHit h2 = gt.intersect(o2, d, 0.0f, 10.0f);
            ASSERT_TRUE(h2.hit()) << c.what << " oblique at " << shift;
            EXPECT_NEAR(h2.t_exact, 3.0, 1e-5 * (1.0 + shift)) << c.what;  // float rounding of o2 only
        }
        // Skipping the triangle that is hit at the diagonal still finds the other one.
        GroundTruthHit h = gt.intersect(base + glm::vec3(0.5f, 0.5f, 2), {0, 0, -1}, 0.0f, 10.0f);
        GroundTruthHit other = gt.intersect(base + glm::vec3(0.5f, 0.5f, 2), {0, 0, -1}, 0.0f, 10.0f, h.prim);
        ASSERT_TRUE(other.hit());
        EXPECT_NE(other.prim, h.prim);
        // Inside one triangle only: skipping it gives a miss.
        GroundTruthHit one = gt.intersect(base + glm::vec3(0.8f, 0.2f, 2), {0, 0, -1}, 0.0f, 10.0f);
        ASSERT_TRUE(one.hit());
        EXPECT_FALSE(gt.intersect(base + glm::vec3(0.8f, 0.2f, 2), {0, 0, -1}, 0.0f, 10.0f, one.prim).hit());
    }
    // Just beside the boundary edge (1e-4 of the quad): a miss.
    GroundTruth gt(unit_quad());
    EXPECT_FALSE(gt.intersect({1.0001f, 0.5f, 2}, {0, 0, -1}, 0.0f, 10.0f).hit());
    EXPECT_EQ(ray_triangle_t({0.5, 0.5, 1}, {0, 0, -1}, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}), 1.0);
    EXPECT_LT(ray_triangle_t({0.5, 0.5, 1}, {0, 0, -1}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}), 0.0);  // degenerate
}

// The voxelizer's float separating-axis test against the independent double clipping test, on seeded
// random and adversarial pairs (near the origin, at 1e3 and at 1e5). Allowed disagreement, tol = 1e-6 voxel
// * (1 + largest |coordinate|), about 8 float ulps of the coordinates: the float test works on coordinates
// rounded to float (1.2e-7 relative) and its edge axes carry a 1e-6 relative slack toward "overlap", so
//  - it must report every overlap that survives shrinking the box by tol (the voxelizer must never miss a
//    real overlap: a missed one is a brick without the triangle), and
//  - an overlap it reports must survive growing the box by tol (extra overlaps only within tol).
// Exact touching at integer coordinates (faces, edges, vertices) must be an overlap for both, and a gap of
// 1e-3 voxel a miss for both.
TEST(TriangleBoxOverlap, IndependentTestsAgree) {
    Rng rng(12345);
    uint64_t pairs = 0, overlaps = 0, disagreements = 0, sliver_misses = 0;
    double sliver_miss_depth = 0;  // voxels: the deepest overlap the float test missed on a near-collinear triangle
    auto check = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 lo, glm::dvec3 hi, const char* what) {
        glm::vec3 fa(a), fb(b), fc(c), flo(lo), fhi(hi);
        glm::dvec3 da(fa), db(fb), dc(fc), dlo(flo), dhi(fhi);  // both tests see the same float inputs
        double scale = 1.0;
        for (glm::dvec3 p : {da, db, dc, dlo, dhi})
            scale = std::max(scale, std::max(std::fabs(p.x), std::max(std::fabs(p.y), std::fabs(p.z))));
        const double tol = 1e-6 * (1.0 + scale);
        bool f = triangle_box_overlap_voxelizer(fa, fb, fc, flo, fhi);
        bool shrunk = triangle_box_overlap_exact(da, db, dc, dlo + tol, dhi - tol);
        bool grown = triangle_box_overlap_exact(da, db, dc, dlo - tol, dhi + tol);
        bool exact = triangle_box_overlap_exact(da, db, dc, dlo, dhi);
        ++pairs;
        overlaps += exact ? 1 : 0;
        disagreements += exact != f ? 1 : 0;
        // Near-collinear triangles (sine of the largest angle's supplement below 1e-3): the float normal
        // (a cross product of nearly parallel edges) loses its direction; the voxelizer's plane test keeps a
        // margin for that rounding (bx_triangle_box_overlap), so it must miss none of their overlaps either.
        // Counted and measured (how deep a missed overlap is), asserted zero below.
        glm::dvec3 e0 = db - da, e1 = dc - da, e2 = dc - db;
        double longest = std::max(glm::length(e0), std::max(glm::length(e1), glm::length(e2)));
        bool sliver = glm::length(glm::cross(e0, e1)) < 1e-3 * longest * longest;
        if (sliver && shrunk && !f) {
            ++sliver_misses;
            double in = tol, out = 0.5;  // bisect the depth: overlap survives shrinking by `in`, not by `out`
            if (triangle_box_overlap_exact(da, db, dc, dlo + out, dhi - out)) in = out;
            for (int k = 0; k < 30 && in < out; ++k) {
                double mid = 0.5 * (in + out);
                (triangle_box_overlap_exact(da, db, dc, dlo + mid, dhi - mid) ? in : out) = mid;
            }
            sliver_miss_depth = std::max(sliver_miss_depth, in);
            return;
        }
        EXPECT_TRUE(!shrunk || f) << what << ": the float test misses an overlap deeper than tol: (" << a.x << ", "
                                  << a.y << ", " << a.z << ") (" << b.x << ", " << b.y << ", " << b.z << ") (" << c.x
                                  << ", " << c.y << ", " << c.z << ") box " << lo.x << " " << lo.y << " " << lo.z
                                  << " .. " << hi.x << " " << hi.y << " " << hi.z;
        EXPECT_TRUE(!f || grown) << what << ": the float test reports an overlap farther than tol";
    };
    // Random triangles around random voxels (grown by 0 or 1 brixel), near the origin and far from it.
    for (double far : {0.0, 1e3, 1e5}) {
        for (int i = 0; i < 20000; ++i) {
            glm::dvec3 lo(std::floor(rng.uniform(0, 64)), std::floor(rng.uniform(0, 64)), std::floor(rng.uniform(0, 64)));
            lo += far;
            double grow = rng.uniform() < 0.5 ? 0.0 : 1.0 / 7.0;
            glm::dvec3 center = lo + 0.5;
            double spread = rng.uniform() < 0.3 ? 0.3 : 1.5;
            glm::dvec3 a = center + spread * (2.0 * rng.in_box(glm::dvec3(0), glm::dvec3(1)) - 1.0);
            glm::dvec3 b = center + spread * (2.0 * rng.in_box(glm::dvec3(0), glm::dvec3(1)) - 1.0);
            glm::dvec3 c = center + spread * (2.0 * rng.in_box(glm::dvec3(0), glm::dvec3(1)) - 1.0);
            int kind = int(rng.uniform() * 4);
            if (kind == 1) c = a + (b - a) * rng.uniform();                  // degenerate: collinear
            if (kind == 2) b = c = a;                                        // degenerate: a point
            if (kind == 3) c = a + (b - a) * 0.5 + 1e-4 * rng.unit_vector(); // sliver
            check(a, b, c, lo - grow, lo + 1.0 + grow, "random");
        }
    }
    // Exact touching at integer coordinates: a face, an edge and a vertex of the box [2, 3]^3.
    glm::dvec3 lo(2, 2, 2), hi(3, 3, 3);
    struct Touch { glm::dvec3 a, b, c; const char* what; double away; };  // away: voxels, along (1, 1, 1)
    for (Touch t : {Touch{{3, 2.2, 2.2}, {4, 2.5, 2.8}, {3, 2.8, 2.4}, "vertex on a face", 1e-3},
                    Touch{{3, 2.2, 2.2}, {3, 2.8, 2.4}, {3, 2.5, 2.9}, "lying in a face", 1e-3},
                    Touch{{3, 3, 2.5}, {4, 4, 2.2}, {4, 4, 2.8}, "vertex on an edge", 1e-3},
                    Touch{{3, 3, 2}, {4, 3, 1}, {4, 4, 1}, "corner vertex", 1e-3},
                    Touch{{3, 3, 1}, {3, 3, 4}, {5, 5, 2}, "edge along a box edge", 1e-3},
                    Touch{{2, 2, 2}, {2, 2, 2}, {2, 2, 2}, "point at a corner", -1e-3},
                    Touch{{1, 3, 2}, {3, 1, 2}, {1, 1, 1}, "edge through a corner", -1e-3},
                    Touch{{1, 4, 3}, {4, 1, 3}, {4, 4, 3}, "plane through a face, covering it", 1e-3}}) {
        EXPECT_TRUE(triangle_box_overlap_exact(t.a, t.b, t.c, lo, hi)) << t.what;
        EXPECT_TRUE(triangle_box_overlap_voxelizer(glm::vec3(t.a), glm::vec3(t.b), glm::vec3(t.c), glm::vec3(lo),
                                                   glm::vec3(hi)))
            << t.what;
        check(t.a, t.b, t.c, lo, hi, t.what);
        // 1e-3 voxel away along the outward diagonal: both miss.
        glm::dvec3 away(t.away);
        EXPECT_FALSE(triangle_box_overlap_exact(t.a + away, t.b + away, t.c + away, lo, hi)) << t.what;
        EXPECT_FALSE(triangle_box_overlap_voxelizer(glm::vec3(t.a + away), glm::vec3(t.b + away), glm::vec3(t.c + away),
                                                    glm::vec3(lo), glm::vec3(hi)))
            << t.what;
    }
    // A triangle touching the box only at its corner (3, 3, 3), the triangle's centroid, no vertex near it;
    // the same 0.01 farther out misses.
    EXPECT_TRUE(triangle_box_overlap_exact({5, 2, 2}, {2, 5, 2}, {2, 2, 5}, lo, hi));
    EXPECT_TRUE(triangle_box_overlap_voxelizer({5, 2, 2}, {2, 5, 2}, {2, 2, 5}, glm::vec3(lo), glm::vec3(hi)));
    EXPECT_FALSE(triangle_box_overlap_exact({5.03, 2, 2}, {2, 5.03, 2}, {2, 2, 5.03}, lo, hi));
    EXPECT_FALSE(triangle_box_overlap_voxelizer({5.03f, 2, 2}, {2, 5.03f, 2}, {2, 2, 5.03f}, glm::vec3(lo), glm::vec3(hi)));
    EXPECT_GT(overlaps, pairs / 10);  // the random pairs are not all trivial misses
    EXPECT_EQ(sliver_misses, 0u) << "the float test missed overlaps of near-collinear triangles, up to "
                                 << sliver_miss_depth << " voxel deep";
    std::printf("triangle/box: %llu pairs, %llu overlaps, %llu where the two tests differ; the float test missed %llu\n"
                "  overlaps of near-collinear triangles, up to %.4f voxel deep\n",
                (unsigned long long)pairs, (unsigned long long)overlaps, (unsigned long long)disagreements,
                (unsigned long long)sliver_misses, sliver_miss_depth);
}

// The triangle buffer's format (shaders_hlsl/bx_triangle.hlsli), compiled as C++ like the CPU reference
// sees it. Vertex a is kept exactly; b and c come back within 2^-22 of their edge's largest component
// (the mantissas' rounding, at most half a unit of 2^(e - 22) with that component >= 2^(e - 1)), plus one
// float step for forming the edge (b - a) and one for adding it back, so the bound below is
// 2^-22 L + ulp(b) + ulp(L) with ulp(x) <= 2^-23 |x|. Triangles on a 1/64 voxel grid within 64 voxels
// (what the GPU pass tests use) come back bit for bit; so do points and zero-length edges.
TEST(TriangleFormat, RoundTripAndBadTriangles) {
    using bx_hlsl::bx_pack_triangle;
    using bx_hlsl::bx_packed_triangle_bad;
    using bx_hlsl::bx_packed_triangle_hash;
    using bx_hlsl::bx_triangle;
    using bx_hlsl::bx_unpack_triangle;
    Rng rng(2026);
    auto component_max = [](glm::dvec3 v) { return std::max(std::fabs(v.x), std::max(std::fabs(v.y), std::fabs(v.z))); };
    double worst = 0.0;  // the largest error as a fraction of the bound
    for (double size : {1e-6, 1e-4, 0.01, 1.0, 64.0, 1e3, 1e5, 1e8}) {
        for (double far : {0.0, 64.0, 1e4, 1e6}) {
            for (int i = 0; i < 2000; ++i) {
                glm::vec3 v[3];
                for (glm::vec3& p : v)
                    p = glm::vec3(glm::dvec3(far) + size * (2.0 * rng.in_box(glm::dvec3(0), glm::dvec3(1)) - 1.0));
                glm::uvec4 lo, hi;
                bx_triangle t = bx_pack_triangle(v[0], v[1], v[2], false, lo, hi);
                ASSERT_FALSE(bx_packed_triangle_bad(hi));
                bx_triangle u = bx_unpack_triangle(lo, hi);
                EXPECT_EQ(std::memcmp(&t, &u, sizeof t), 0) << "unpack must give what pack returned";
                EXPECT_EQ(bx_packed_triangle_hash(hi), bx_hlsl::bx_triangle_hash(t.a, t.b, t.c));
                EXPECT_EQ(t.a, v[0]);
                for (int k = 1; k < 3; ++k) {
                    glm::vec3 got = k == 1 ? t.b : t.c;
                    double edge = component_max(glm::dvec3(v[k]) - glm::dvec3(v[0]));
                    double bound = std::ldexp(edge, -22) + std::ldexp(component_max(glm::dvec3(v[k])), -23) +
                                   std::ldexp(edge, -23);
                    double err = component_max(glm::dvec3(got) - glm::dvec3(v[k]));
                    EXPECT_LE(err, bound) << "size " << size << " far " << far;
                    worst = std::max(worst, err / bound);
                }
            }
        }
    }
    // Exact on a 1/64 grid and for degenerate triangles.
    for (int i = 0; i < 2000; ++i) {
        glm::vec3 v[3];
        for (glm::vec3& p : v)
            p = glm::vec3(std::floor(rng.uniform(-4096, 4096)), std::floor(rng.uniform(-4096, 4096)),
                          std::floor(rng.uniform(-4096, 4096))) / 64.0f;
        if (i % 3 == 1) v[2] = v[0];
        if (i % 3 == 2) v[1] = v[2] = v[0];
        glm::uvec4 lo, hi;
        bx_triangle t = bx_pack_triangle(v[0], v[1], v[2], false, lo, hi);
        EXPECT_FALSE(bx_packed_triangle_bad(hi));
        EXPECT_TRUE(t.a == v[0] && t.b == v[1] && t.c == v[2]) << "not exact on the 1/64 grid, triangle " << i;
    }
    // Bad: marked by the caller, an edge of 2^64 voxels, an edge that overflows to infinity. Not bad: an
    // edge just under 2^64 voxels, and edges below 2^-62 voxel (kept in steps of 2^-84 voxel).
    glm::uvec4 lo, hi;
    bx_pack_triangle(glm::vec3(0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), true, lo, hi);
    EXPECT_TRUE(bx_packed_triangle_bad(hi));
    bx_triangle bad = bx_pack_triangle(glm::vec3(0), glm::vec3(std::ldexp(1.0f, 64), 0, 0), glm::vec3(0, 1, 0), false, lo, hi);
    EXPECT_TRUE(bx_packed_triangle_bad(hi));
    EXPECT_EQ(bad.c, glm::vec3(0, 1, 0)) << "the second edge of a triangle whose first is too long is still packed";
    bx_pack_triangle(glm::vec3(-3e38f, 0, 0), glm::vec3(3e38f, 0, 0), glm::vec3(0, 1, 0), false, lo, hi);
    EXPECT_TRUE(bx_packed_triangle_bad(hi));
    bx_triangle t = bx_pack_triangle(glm::vec3(0), glm::vec3(0, 0, std::ldexp(0.99f, 64)), glm::vec3(0, 1, 0), false, lo, hi);
    EXPECT_FALSE(bx_packed_triangle_bad(hi));
    EXPECT_LE(std::fabs(double(t.b.z) / std::ldexp(0.99, 64) - 1.0), std::ldexp(1.0, -21));
    t = bx_pack_triangle(glm::vec3(1), glm::vec3(1.0f + std::ldexp(1.0f, -20), 1, 1), glm::vec3(1), false, lo, hi);
    EXPECT_FALSE(bx_packed_triangle_bad(hi));
    EXPECT_EQ(t.b.x, 1.0f + std::ldexp(1.0f, -20));
    t = bx_pack_triangle(glm::vec3(0), glm::vec3(std::ldexp(1.0f, -70), 0, 0), glm::vec3(0, 0, 1), false, lo, hi);
    EXPECT_EQ(t.b.x, std::ldexp(1.0f, -70)) << "below 2^-62 voxel an edge is kept in steps of 2^-84 voxel";
    t = bx_pack_triangle(glm::vec3(0), glm::vec3(std::ldexp(1.0f, -90), 0, 0), glm::vec3(0, 0, 1), false, lo, hi);
    EXPECT_FALSE(bx_packed_triangle_bad(hi));
    EXPECT_EQ(t.b, glm::vec3(0));
    std::printf("triangle format: largest vertex error %.3f of its bound\n", worst);
}
