// conformance_lib_test.cpp - unit tests of the CPU parts of the conformance library (no GPU).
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

using namespace bxc;

namespace {

// Unit quad [0,1]^2 at z = 0, normals +z.
Scene unit_quad() {
    Scene s;
    s.name = "quad";
    s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    s.indices = {0, 1, 2, 0, 2, 3};
    return s;
}

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

std::string data_path(const char* name) {
#ifdef BRIXEL_DATA_DIR
    return std::string(BRIXEL_DATA_DIR) + "/" + name;
#else
    return std::string("data/meshes/") + name;
#endif
}

// Signed volume (world^3): > 0 when closed parts are oriented outward.
double signed_volume(const Scene& s) {
    double v = 0;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        glm::dvec3 a(s.positions[s.indices[3 * t]]), b(s.positions[s.indices[3 * t + 1]]),
            c(s.positions[s.indices[3 * t + 2]]);
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

// Every directed edge used once, and its reverse once: closed, consistently oriented.
void expect_closed_consistent(const Scene& s) {
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (size_t t = 0; t < s.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) ++edges[{s.indices[3 * t + k], s.indices[3 * t + (k + 1) % 3]}];
    size_t bad = 0;
    for (const auto& e : edges) {
        auto rev = edges.find({e.first.second, e.first.first});
        if (e.second != 1 || rev == edges.end() || rev->second != 1) ++bad;
    }
    EXPECT_EQ(bad, 0u) << s.name << ": directed edges not matched exactly once by their reverse";
}

std::string base64(const void* data, size_t size) {
    static const char* tab = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const unsigned char* p = static_cast<const unsigned char*>(data);
    std::string out;
    for (size_t i = 0; i < size; i += 3) {
        uint32_t v = uint32_t(p[i]) << 16 | (i + 1 < size ? uint32_t(p[i + 1]) << 8 : 0) | (i + 2 < size ? p[i + 2] : 0);
        out += tab[(v >> 18) & 63];
        out += tab[(v >> 12) & 63];
        out += i + 1 < size ? tab[(v >> 6) & 63] : '=';
        out += i + 2 < size ? tab[v & 63] : '=';
    }
    return out;
}

}  // namespace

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

// ---- scenes ----------------------------------------------------------------------------------------

TEST(Scenes, ClosedConsistentDetector) {
    // A closed box of 12 triangles, outward; the same with one face flipped; an open quad; a closed box
    // whose corners are separate vertices per face (joined by position).
    const glm::vec3 corner[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const uint32_t quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
    Scene box;
    box.name = "box";
    box.positions.assign(corner, corner + 8);
    for (const auto& q : quads) box.indices.insert(box.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    EXPECT_GT(signed_volume(box), 0.0);
    EXPECT_TRUE(closed_consistent(box));
    Scene inward = box;  // every face flipped: still consistent
    for (size_t t = 0; t < inward.triangle_count(); ++t) std::swap(inward.indices[3 * t + 1], inward.indices[3 * t + 2]);
    EXPECT_TRUE(closed_consistent(inward));
    Scene flipped = box;  // one face (two triangles) flipped
    std::swap(flipped.indices[1], flipped.indices[2]);
    std::swap(flipped.indices[4], flipped.indices[5]);
    EXPECT_FALSE(closed_consistent(flipped));
    Scene one_tri = box;  // one triangle flipped
    std::swap(one_tri.indices[1], one_tri.indices[2]);
    EXPECT_FALSE(closed_consistent(one_tri));
    EXPECT_FALSE(closed_consistent(unit_quad()));
    Scene open = box;  // a face missing
    open.indices.resize(open.indices.size() - 6);
    EXPECT_FALSE(closed_consistent(open));
    Scene soup;  // per-face vertices, joined by position
    soup.name = "soup";
    for (const auto& q : quads) {
        uint32_t base = uint32_t(soup.positions.size());
        for (int k = 0; k < 4; ++k) soup.positions.push_back(corner[q[k]]);
        soup.indices.insert(soup.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
    EXPECT_TRUE(closed_consistent(soup));
    Scene doubled = box;  // a face twice: edges used four times
    doubled.indices.insert(doubled.indices.end(), box.indices.begin(), box.indices.begin() + 6);
    EXPECT_FALSE(closed_consistent(doubled));
    for (const char* name : {"room", "spheres", "wall"}) EXPECT_TRUE(closed_consistent(make_procedural(name))) << name;
}


TEST(Scenes, ProceduralClosedAndOriented) {
    for (const char* name : {"room", "spheres", "wall"}) {
        Scene s = make_procedural(name);
        ASSERT_FALSE(s.indices.empty()) << name;
        expect_closed_consistent(s);
    }
    EXPECT_GT(signed_volume(make_procedural("spheres")), 0.0);  // normals outward
    EXPECT_GT(signed_volume(make_procedural("wall")), 0.0);
    EXPECT_LT(signed_volume(make_procedural("room")), 0.0);     // room walls face inward, dominate
}

TEST(Scenes, WallIsOneBrixelThick) {
    Scene s = make_procedural("wall");
    Aabb b = scene_bounds(s);
    float brixel = s.suggested_voxel_size / 7.0f;
    EXPECT_NEAR(b.max.x - b.min.x, brixel, 1e-6f);
    CascadeFit fit = fit_cascade(s, 0.0f);
    EXPECT_EQ(fit.voxel_size, s.suggested_voxel_size);
    for (int k = 0; k < 3; ++k) {  // the whole wall inside the cascade, with margin
        EXPECT_LT(fit.grid.grid_min[k], b.min[k] - fit.voxel_size);
        EXPECT_GT(fit.grid.grid_max()[k], b.max[k] + fit.voxel_size);
    }
}

TEST(Scenes, SmallTrianglesAreSmallerThanABrixel) {
    Scene s = make_procedural("smalltris");
    CascadeFit fit = fit_cascade(s, 0.0f);
    float brixel = fit.grid.brixel();
    size_t small = 0;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        glm::vec3 a = s.positions[s.indices[3 * t]], b = s.positions[s.indices[3 * t + 1]],
                  c = s.positions[s.indices[3 * t + 2]];
        float e = std::max(glm::length(b - a), std::max(glm::length(c - b), glm::length(a - c)));
        if (e < brixel) ++small;
    }
    EXPECT_GT(s.triangle_count(), 80000u);
    EXPECT_GT(double(small) / double(s.triangle_count()), 0.9);
}

TEST(Scenes, Deterministic) {
    for (const std::string& name : procedural_scene_names()) {
        Scene a = make_procedural(name), b = make_procedural(name);
        ASSERT_EQ(a.positions.size(), b.positions.size()) << name;
        EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)));
        EXPECT_EQ(a.indices, b.indices);
    }
    EXPECT_THROW(load_scene("proc:nope"), std::invalid_argument);
}

// ---- blob-N (scaling benchmarks) --------------------------------------------------------------------

TEST(Scenes, BlobClosedAndOriented) {
    for (const char* name : {"blob-2k", "blob-12", "blob-300"}) {
        Scene s = make_procedural(name);
        ASSERT_FALSE(s.indices.empty()) << name;
        EXPECT_EQ(s.name, std::string("proc:") + name);
        for (uint32_t i : s.indices) ASSERT_LT(i, s.positions.size()) << name;
        expect_closed_consistent(s);
        EXPECT_GT(signed_volume(s), 0.0) << name;  // normals outward
        // Every vertex used (no orphan), every triangle non-degenerate and facing away from the centre
        // (the blob is star-shaped about 0).
        std::vector<int> used(s.positions.size(), 0);
        size_t inward = 0;
        for (size_t t = 0; t < s.triangle_count(); ++t) {
            glm::dvec3 a(s.positions[s.indices[3 * t]]), b(s.positions[s.indices[3 * t + 1]]),
                c(s.positions[s.indices[3 * t + 2]]);
            for (int k = 0; k < 3; ++k) used[s.indices[3 * t + k]] = 1;
            if (!(glm::dot(glm::cross(b - a, c - a), a + b + c) > 0.0)) ++inward;
        }
        EXPECT_EQ(inward, 0u) << name;
        EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << name;
    }
}

TEST(Scenes, BlobTriangleCounts) {
    const std::pair<const char*, double> cases[] = {{"blob-4k", 4e3},     {"blob-16k", 16e3},
                                                    {"blob-64k", 64e3},   {"blob-256k", 256e3},
                                                    {"blob-1m", 1e6},     {"blob-1000000", 1e6},
                                                    {"blob-100000", 1e5}};
    for (const auto& c : cases) {
        Scene s = make_procedural(c.first);
        double tris = double(s.triangle_count());
        EXPECT_NEAR(tris / c.second, 1.0, 0.05) << c.first << ": " << s.triangle_count() << " triangles";
        // Cube-sphere: 12 n^2 triangles on 6 n^2 + 2 shared vertices.
        EXPECT_EQ(s.positions.size() * 2, s.triangle_count() + 4) << c.first;
        std::printf("  %-13s %8zu triangles %8zu vertices\n", c.first, s.triangle_count(), s.positions.size());
    }
    Scene a = make_procedural("blob-1m"), b = make_procedural("blob-1000000");
    EXPECT_EQ(a.indices, b.indices);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)));
}

TEST(Scenes, BlobDeterministicAndNotListed) {
    Scene a = make_procedural("blob-64k"), b = make_procedural("blob-64k");
    ASSERT_EQ(a.positions.size(), b.positions.size());
    EXPECT_EQ(0, std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)));
    EXPECT_EQ(a.indices, b.indices);
    // The conformance suite iterates over procedural_scene_names(): no blob there.
    for (const std::string& name : procedural_scene_names()) EXPECT_NE(name.compare(0, 4, "blob"), 0) << name;
    EXPECT_EQ(load_scene("proc:blob-4k").triangle_count(), make_procedural("blob-4k").triangle_count());
}

TEST(Scenes, BlobBadNamesThrow) {
    for (const char* name : {"blob-", "blob-k", "blob-m", "blob-4x", "blob-4K", "blob--4k", "blob-+4k",
                             "blob- 4k", "blob-4k ", "blob-4.5k", "blob-4km", "blob-11", "blob-0",
                             "blob-16000001", "blob-17m", "blob-99999999999999999999", "blob-1e6", "blob"}) {
        EXPECT_THROW(make_procedural(name), std::invalid_argument) << name;
    }
    EXPECT_NO_THROW(make_procedural("blob-12"));
    try {
        make_procedural("blob-4x");
        FAIL() << "blob-4x accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("proc:blob-N"), std::string::npos) << e.what();
    }
}

// Every blob-N gets the same fitted grid: a fixed suggested voxel size, and bounds centred on 0 (the
// vertices are mirror-symmetric), so the snapped grid_min is the same; the shape sits inside with
// at least 2 voxels of margin.
TEST(Scenes, BlobSameFittedGrid) {
    CascadeFit ref = fit_cascade(make_procedural("blob-4k"), 0.0f);
    for (const char* name : {"blob-4k", "blob-16k", "blob-64k", "blob-256k", "blob-1m", "blob-1000"}) {
        Scene s = make_procedural(name);
        CascadeFit fit = fit_cascade(s, 0.0f);
        EXPECT_EQ(fit.voxel_size, ref.voxel_size) << name;
        Aabb b = scene_bounds(s);
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(b.min[k], -b.max[k]) << name << " axis " << k;
            EXPECT_EQ(fit.center[k], ref.center[k]) << name << " axis " << k;
            EXPECT_EQ(fit.grid.grid_min[k], ref.grid.grid_min[k]) << name << " axis " << k;
            EXPECT_EQ(fit.grid.voxel_size, ref.grid.voxel_size) << name;
            EXPECT_LE(fit.grid.grid_min[k] + 2.0f * fit.voxel_size, b.min[k]) << name << " axis " << k;
            EXPECT_GE(fit.grid.grid_max()[k] - 2.0f * fit.voxel_size, b.max[k]) << name << " axis " << k;
        }
    }
    std::printf("  fitted voxel size %.9g, grid_min (%g, %g, %g)\n", ref.voxel_size, ref.grid.grid_min.x,
                ref.grid.grid_min.y, ref.grid.grid_min.z);
}

// The tessellations converge to one surface: the vertices of blob-1m lie on the smooth surface (to float
// rounding), so their distance to blob-64k is blob-64k's chordal error there, ~ h^2 kappa / 8 for cells of
// size h on a surface of curvature kappa. blob-64k's longest edge (a cell diagonal) is h = 0.036 world and
// the blob's curvature is at most ~4 /world (1 from the sphere, the rest from the displacement's bends), so
// the error is at most ~0.11 brixel (brixel = 0.04 / 7), less in practice because the longest cells and
// the sharpest bends are not in the same place: measured max 0.044 brixel (mean 0.012). Tolerance 0.1
// brixel (~2x headroom, a tenth of a brixel, far inside the field's 0.5 brixel bounds). The error must
// shrink ~4x per halving of h: blob-16k (h twice as long) measures 0.177, and must exceed twice blob-64k's.
TEST(Scenes, BlobSurfacesConverge) {
    Scene fine = make_procedural("blob-1m");
    Scene mid = make_procedural("blob-64k"), coarse = make_procedural("blob-16k");
    const float brixel = fit_cascade(fine, 0.0f).grid.brixel();
    GroundTruth gt_mid(mid), gt_coarse(coarse);
    const size_t samples = 2000, stride = fine.positions.size() / samples;
    double max_mid = 0, max_coarse = 0, sum_mid = 0;
    for (size_t k = 0; k < samples; ++k) {
        glm::vec3 p = fine.positions[k * stride + k % stride];  // spread over the faces and within the rows
        float d_mid = gt_mid.closest_distance(p, brixel), d_coarse = gt_coarse.closest_distance(p, brixel);
        ASSERT_TRUE(std::isfinite(d_mid)) << k;
        ASSERT_TRUE(std::isfinite(d_coarse)) << k;
        max_mid = std::max(max_mid, double(d_mid));
        max_coarse = std::max(max_coarse, double(d_coarse));
        sum_mid += d_mid;
    }
    std::printf("  1m vertices -> 64k: mean %.5f max %.5f brixel; -> 16k: max %.5f brixel\n",
                sum_mid / samples / brixel, max_mid / brixel, max_coarse / brixel);
    EXPECT_LT(max_mid, 0.1 * brixel);
    EXPECT_GT(max_coarse, 2.0 * max_mid);  // the error shrinks with the cell size
}

TEST(Scenes, LoadMeshErrors) { EXPECT_THROW(load_mesh("/nonexistent/mesh.obj"), std::runtime_error); }

TEST(Scenes, LoadBunny) {
    std::string path = data_path("bunny.obj");
    if (!file_exists(path)) GTEST_SKIP() << path << " missing (scripts/setup.sh fetches it)";
    Scene s = load_scene(path);
    EXPECT_EQ(s.triangle_count(), 3674u);
}

TEST(Scenes, GltfNodeTransformsAccumulate) {
    // One triangle (0,0,0) (1,0,0) (0,1,0) under a parent node translated by (10, 0, 0) and a child
    // scaled by 2: world = (10,0,0) (12,0,0) (10,2,0).
    float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::string gltf = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"translation": [10, 0, 0], "children": [1]}, {"scale": [2, 2, 2], "mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" +
                       base64(pos, sizeof pos) + R"("}]})";
    std::string path = testing::TempDir() + "brixel_nodes_test.gltf";
    write_text_file(path, gltf);
    Scene s = load_mesh(path);
    std::remove(path.c_str());
    ASSERT_EQ(s.triangle_count(), 1u);
    Aabb b = scene_bounds(s);
    EXPECT_NEAR(b.min.x, 10.0f, 1e-5f);
    EXPECT_NEAR(b.max.x, 12.0f, 1e-5f);
    EXPECT_NEAR(b.max.y, 2.0f, 1e-5f);
}

TEST(Fit, DefaultVoxelSizeAndSnapping) {
    Scene s = make_procedural("spheres");
    Aabb b = scene_bounds(s);
    glm::vec3 e = b.max - b.min;
    float max_extent = std::max(e.x, std::max(e.y, e.z));
    CascadeFit fit = fit_cascade(s, 0.0f);
    EXPECT_FLOAT_EQ(fit.voxel_size, max_extent / 60.0f);
    for (int k = 0; k < 3; ++k) {
        float snapped = (std::round(fit.center[k] / fit.voxel_size) - 32.0f) * fit.voxel_size;
        EXPECT_FLOAT_EQ(fit.grid.grid_min[k], snapped);
        EXPECT_LT(fit.grid.grid_min[k], b.min[k] + 0.01f * fit.voxel_size);  // inside, with ~1.5-2 voxels margin
        EXPECT_GT(fit.grid.grid_max()[k], b.max[k] - 0.01f * fit.voxel_size);
    }
    EXPECT_EQ(fit_cascade(s, 0.25f).voxel_size, 0.25f);
    EXPECT_THROW(fit_cascade(s, -1.0f), std::invalid_argument);
}

// Nested cascades (brixel conform --cascades N): coarsest = the one-cascade fit, cascade k has voxel size
// coarsest / 2^(N-1-k), all around the same centre and snapped as the SDK snaps them, each inside the next
// coarser one, the finest covering only part of the scene. CPU only.
TEST(Fit, NestedCascades) {
    for (const char* name : {"spheres", "room"}) {
        Scene s = make_procedural(name);
        Aabb b = scene_bounds(s);
        CascadeFit one = fit_cascade(s, 0.0f);
        for (uint32_t n = 1; n <= 8; ++n) {
            SCOPED_TRACE(std::string(name) + ", " + std::to_string(n) + " cascades");
            std::vector<CascadeFit> fits = fit_cascades(s, 0.0f, n);
            ASSERT_EQ(fits.size(), size_t(n));
            const CascadeFit& coarsest = fits.back();
            EXPECT_EQ(coarsest.voxel_size, one.voxel_size);  // today's fit, bit for bit
            for (int k = 0; k < 3; ++k) {
                EXPECT_EQ(coarsest.center[k], one.center[k]);
                EXPECT_EQ(coarsest.grid.grid_min[k], one.grid.grid_min[k]);
            }
            std::vector<Grid> grids;
            for (uint32_t c = 0; c < n; ++c) {
                const CascadeFit& f = fits[c];
                grids.push_back(f.grid);
                EXPECT_EQ(f.voxel_size, one.voxel_size / float(1u << (n - 1 - c)));
                EXPECT_EQ(f.grid.voxel_size, f.voxel_size);
                for (int k = 0; k < 3; ++k) {
                    EXPECT_EQ(f.center[k], one.center[k]);  // one shared centre (bx_context_desc.center)
                    float snapped = (std::round(f.center[k] / f.voxel_size) - 32.0f) * f.voxel_size;
                    EXPECT_FLOAT_EQ(f.grid.grid_min[k], snapped);
                    // The centre lies within a voxel of the cascade's middle.
                    EXPECT_NEAR(f.grid.grid_min[k] + 32.0f * f.voxel_size, f.center[k], 0.5f * f.voxel_size + 1e-6f);
                }
                if (c == 0) continue;
                const Grid& finer = fits[c - 1].grid;
                for (int k = 0; k < 3; ++k) {  // strictly inside the next coarser cascade
                    EXPECT_GT(finer.grid_min[k], f.grid.grid_min[k]);
                    EXPECT_LT(finer.grid_max()[k], f.grid.grid_max()[k]);
                }
            }
            // The finest: inside the coarsest, around the centre, covering only part of the scene when n > 1.
            const Grid& finest = fits[0].grid;
            for (int k = 0; k < 3; ++k) {
                EXPECT_GE(finest.grid_min[k], coarsest.grid.grid_min[k]);
                EXPECT_LE(finest.grid_max()[k], coarsest.grid.grid_max()[k]);
            }
            EXPECT_TRUE(grid_contains(finest, one.center));
            bool covers_scene = grid_contains(finest, b.min) && grid_contains(finest, b.max);
            EXPECT_EQ(covers_scene, n == 1);
            // finest_containing: the centre is in cascade 0, the scene's corners only in the coarsest, a
            // point outside everything is given to the coarsest.
            EXPECT_EQ(finest_containing(grids, one.center), 0u);
            EXPECT_EQ(finest_containing(grids, b.min), n - 1);
            EXPECT_EQ(finest_containing(grids, coarsest.grid.grid_max() + glm::vec3(1.0f)), n - 1);
            if (n > 1) {  // just outside the finest, inside the next
                glm::vec3 p = one.center;
                p.x = finest.grid_max().x + 0.25f * fits[0].voxel_size;
                EXPECT_EQ(finest_containing(grids, p), 1u);
            }
        }
    }
    Scene s = make_procedural("spheres");
    EXPECT_EQ(fit_cascades(s, 0.25f, 3).back().voxel_size, 0.25f);  // --voxel-size sets the coarsest
    EXPECT_EQ(fit_cascades(s, 0.25f, 3)[0].voxel_size, 0.0625f);
    EXPECT_THROW(fit_cascades(s, 0.0f, 0), std::invalid_argument);
    EXPECT_THROW(fit_cascades(s, 0.0f, 9), std::invalid_argument);
}

// ---- rays ------------------------------------------------------------------------------------------

TEST(Rays, DeterministicAndRespectTheRules) {
    Scene s = make_procedural("spheres");
    GroundTruth gt(s);
    Grid grid = fit_cascade(s, 0.0f).grid;
    std::vector<bx_ray> a = make_rays(s, gt, grid, 2000, 7), b = make_rays(s, gt, grid, 2000, 7);
    ASSERT_EQ(a.size(), 2000u);
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(bx_ray)));
    std::vector<bx_ray> c = make_rays(s, gt, grid, 2000, 8);
    EXPECT_NE(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(bx_ray)));
    Aabb box = scene_bounds(s);
    const float brixel = grid.brixel();
    for (size_t i = 0; i < a.size(); ++i) {
        glm::vec3 o(a[i].origin.x, a[i].origin.y, a[i].origin.z), d(a[i].direction.x, a[i].direction.y, a[i].direction.z);
        EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
        ASSERT_LT(a[i].t_min, a[i].t_max);
        glm::vec3 start = o + a[i].t_min * d, end = o + a[i].t_max * d;
        for (int k = 0; k < 3; ++k) {  // clipped to the cascade (float slack 1e-4 voxel)
            EXPECT_GE(start[k], grid.grid_min[k] - 1e-4f * grid.voxel_size);
            EXPECT_LE(end[k], grid.grid_max()[k] + 1e-4f * grid.voxel_size);
        }
        // No start closer than 2 brixels to the surface.
        EXPECT_GE(gt.closest_distance(start, 3.0f * brixel), 2.0f * brixel) << "ray " << i;
        if (i < a.size() / 2) {  // first half from outside the mesh bounds
            bool outside = false;
            for (int k = 0; k < 3; ++k) outside |= o[k] < box.min[k] || o[k] > box.max[k];
            EXPECT_TRUE(outside) << "ray " << i;
        }
    }
}

namespace {
// A ray from o along d (normalised), t in [0, t_max].
bx_ray unit_ray(glm::vec3 o, glm::vec3 d, float t_max) {
    bx_ray r;
    d = glm::normalize(d);
    r.origin = {o.x, o.y, o.z};
    r.direction = {d.x, d.y, d.z};
    r.t_min = 0.0f;
    r.t_max = t_max;
    return r;
}
}  // namespace

TEST(Rays, Classification) {
    Scene s = unit_quad();
    GroundTruth gt(s);
    Grid grid;
    grid.grid_min = {-1, -1, -1};
    grid.voxel_size = 3.0f / 64.0f;  // brixel 0.0067
    const float brixel = grid.brixel();
    auto ray = [](glm::vec3 o, glm::vec3 d) { return unit_ray(o, d, 1.0f); };
    std::vector<bx_ray> rays = {
        ray({0.5f, 0.5f, 0.5f}, {0, 0, -1}),                          // square hit: clean
        ray({-0.5f, 0.5f, 0.01f}, {1.0f, 0.0f, -0.02f}),              // grazing hit (|cos| 0.02): not clean
        ray({1.0f + 1.0f * brixel, -0.4f, 0.0f}, {0, 1, 0}),          // passes 1 brixel beside: not clean
        ray({1.0f + 3.0f * brixel, -0.4f, 0.0f}, {0, 1, 0}),          // passes 3 brixels beside: clean miss
    };
    std::vector<RayTruth> t = classify_rays(gt, rays, grid);
    EXPECT_TRUE(t[0].hit.hit() && t[0].clean);
    EXPECT_NEAR(t[0].hit.t, 0.5f, 1e-6f);
    EXPECT_TRUE(t[1].hit.hit() && !t[1].clean);
    EXPECT_TRUE(!t[2].hit.hit() && !t[2].clean);
    EXPECT_NEAR(t[2].approach_brixels, 1.0f, 1e-3f);
    EXPECT_TRUE(!t[3].hit.hit() && t[3].clean);

    // Field hits: agree on ray 0 (dt 0.5 brixel) and 3 (miss); unclean rays do not count.
    std::vector<bx_hit> hits(4);
    for (auto& h : hits) {
        h.t = -1.0f;
        h.normal = {0, 0, 0};
    }
    hits[0].t = 0.5f + 0.5f * brixel;
    hits[0].normal = {0, 0, 1};
    RayMeasures m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.clean, 2u);
    EXPECT_EQ(m.agree, 2u);
    EXPECT_DOUBLE_EQ(m.agreement, 1.0);
    EXPECT_NEAR(m.dt.p50, 0.5, 1e-3);
    EXPECT_NEAR(m.normal_deg.p50, 0.0, 1e-3);
    // Perturbed: the field hits 3 brixels late with a tilted normal, and hits the clean miss.
    hits[0].t = 0.5f + 3.0f * brixel;
    hits[0].normal = {0, std::sin(0.3f), std::cos(0.3f)};
    hits[3].t = 0.2f;
    m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.agree, 0u);
    EXPECT_EQ(m.false_hits, 1u);
    EXPECT_EQ(m.far_hits, 1u);
    EXPECT_NEAR(m.dt.p50, 3.0, 1e-3);
    EXPECT_NEAR(m.normal_deg.p50, 0.3 * 180.0 / 3.14159265358979, 1e-3);
}

// With nested cascades, clean misses and hit agreement are judged in the brixels of the finest cascade
// around the point (rays.h, measure.h).
TEST(Rays, ClassificationAcrossCascades) {
    Scene s = unit_quad();
    GroundTruth gt(s);
    Grid coarse, fine;  // fine: brixel 1/4 of coarse, around the quad's corner (1, 1, 0)
    coarse.grid_min = {-1, -1, -1};
    coarse.voxel_size = 3.0f / 64.0f;
    fine.voxel_size = coarse.voxel_size / 4.0f;
    fine.grid_min = glm::vec3(1.0f, 1.0f, 0.0f) - 32.0f * fine.voxel_size;
    std::vector<Grid> grids = {fine, coarse};
    const float bc = coarse.brixel(), bf = fine.brixel();
    auto ray = [](glm::vec3 o, glm::vec3 d) { return unit_ray(o, d, 1.0f); };
    std::vector<bx_ray> rays = {
        ray({0.9f, 0.9f, 0.5f}, {0, 0, -1}),                 // hit at (0.9, 0.9, 0): in the fine cascade
        ray({0.2f, 0.2f, 0.5f}, {0, 0, -1}),                 // hit at (0.2, 0.2, 0): coarse only
        ray({1.0f + 1.0f * bc, 0.95f, 0.5f}, {0, 0, -1}),    // passes 1 coarse = 4 fine brixels beside the
                                                             // corner edge, inside the fine cascade: clean
        ray({1.0f + 1.0f * bc, -0.4f, 0.0f}, {0, 1, 0}),     // 1 coarse brixel beside the edge x = 1, ends at
                                                             // y = 0.6 before the fine cascade: not clean
    };
    std::vector<RayTruth> one = classify_rays(gt, rays, coarse), two = classify_rays(gt, rays, grids);
    for (size_t i = 0; i < 2; ++i) EXPECT_TRUE(two[i].hit.hit() && two[i].clean) << i;
    EXPECT_FALSE(one[2].clean);  // one cascade: 1 brixel away
    EXPECT_TRUE(two[2].clean);   // in the fine cascade: 4 of its brixels
    EXPECT_NEAR(two[2].approach_brixels, 4.0f, 1e-2f);
    EXPECT_FALSE(two[3].clean);
    EXPECT_NEAR(two[3].approach_brixels, 1.0f, 1e-2f);
    // One grid in a vector is the one-grid classification.
    std::vector<RayTruth> same = classify_rays(gt, rays, std::vector<Grid>{coarse});
    for (size_t i = 0; i < rays.size(); ++i) {
        EXPECT_EQ(same[i].clean, one[i].clean);
        EXPECT_EQ(same[i].approach_brixels, one[i].approach_brixels);
    }

    // Both hits 1.5 coarse brixels late (= 6 fine brixels): the fine one disagrees, the coarse one agrees.
    std::vector<bx_hit> hits(rays.size());
    for (auto& h : hits) {
        h.t = -1.0f;
        h.normal = {0, 0, 1};
        h.cascade = 0xFFFFFFFFu;
    }
    hits[0].t = 0.5f + 1.5f * bc;
    hits[0].cascade = 0;
    hits[1].t = 0.5f + 1.5f * bc;
    hits[1].cascade = 1;
    RayMeasures m = measure_rays(rays, two, hits, grids);
    EXPECT_EQ(m.clean, 3u);
    EXPECT_EQ(m.agree, 2u);  // ray 1 and the clean miss 2
    EXPECT_EQ(m.far_hits, 1u);
    ASSERT_EQ(m.cascades.size(), 2u);
    EXPECT_EQ(m.cascades[0].clean_hits, 1u);
    EXPECT_EQ(m.cascades[0].agree, 0u);
    EXPECT_NEAR(m.cascades[0].dt.p50, 1.5 * bc / bf, 1e-2);
    EXPECT_EQ(m.cascades[1].clean_hits, 1u);
    EXPECT_EQ(m.cascades[1].agree, 1u);
    EXPECT_NEAR(m.cascades[1].dt.p50, 1.5, 1e-3);
    EXPECT_EQ(m.cascades[0].field_hits, 1u);
    EXPECT_EQ(m.cascades[1].field_hits, 1u);
}

// Surface rays: deterministic, within 0.1 brixel of their start triangle's plane on the side they leave
// to, t_min 1 brixel, t_clear as documented; the classification follows the contract of rays.h.
TEST(Rays, SurfaceRaysRespectTheRules) {
    Scene s = make_procedural("room");
    GroundTruth gt(s);
    Grid grid = fit_cascade(s, 0.0f).grid;
    const float brixel = grid.brixel();
    std::vector<SurfaceRay> a = make_surface_rays(s, grid, 3000, 5), b = make_surface_rays(s, grid, 3000, 5);
    ASSERT_EQ(a.size(), 3000u);
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(0, std::memcmp(&a[i].ray, &b[i].ray, sizeof(bx_ray)));
    uint64_t low_cos = 0, both_sides[2] = {0, 0};
    for (const SurfaceRay& r : a) {
        glm::dvec3 o(r.ray.origin.x, r.ray.origin.y, r.ray.origin.z), d(r.ray.direction.x, r.ray.direction.y, r.ray.direction.z);
        EXPECT_NEAR(glm::length(d), 1.0, 1e-6);
        EXPECT_FLOAT_EQ(r.ray.t_min, brixel);
        EXPECT_GT(r.ray.t_max, r.ray.t_min);
        glm::vec3 ta, tb, tc;
        gt.triangle(r.start_prim, ta, tb, tc);
        glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(tb) - glm::dvec3(ta), glm::dvec3(tc) - glm::dvec3(ta)));
        double height = glm::dot(o - glm::dvec3(ta), n);  // signed, world
        ++both_sides[height * glm::dot(d, n) >= 0.0 && glm::dot(d, n) > 0.0 ? 0 : 1];
        // Within 0.1 brixel of the surface, on the side it leaves to; slack: the origin's rounding to float
        // (half an ulp of its largest coordinate per axis).
        const double round = 1e-6 * std::max(std::fabs(o.x), std::max(std::fabs(o.y), std::fabs(o.z)));
        EXPECT_LE(std::fabs(height), 0.1 * brixel + round);
        EXPECT_LE(gt.closest_distance_exact(o, brixel), 0.1 * brixel + round);
        double side = glm::dot(d, n) >= 0.0 ? 1.0 : -1.0;
        EXPECT_GE(side * height, -round);
        EXPECT_NEAR(r.cos_start, std::fabs(glm::dot(d, n)), 1e-5);
        EXPECT_NEAR(r.offset, std::fabs(height), round);
        EXPECT_GE(r.t_clear, 2.0f * brixel * (1.0f - 1e-6f));
        // At t_clear the ray is 2 brixels above the start plane.
        if (r.t_clear > 2.0f * brixel * 1.0001f) {
            EXPECT_NEAR(r.offset + r.t_clear * r.cos_start, 2.0f * brixel, 1e-4f * brixel);
        }
        low_cos += r.cos_start < 0.1f ? 1 : 0;
    }
    EXPECT_GT(both_sides[0] + both_sides[1], 0u);
    EXPECT_NEAR(double(low_cos) / a.size(), 0.1, 0.03);  // cos uniform on the hemisphere

    std::vector<RayTruth> t = classify_surface_rays(gt, a, grid);
    uint64_t clean = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        const SurfaceRay& r = a[i];
        glm::vec3 o(r.ray.origin.x, r.ray.origin.y, r.ray.origin.z), d(r.ray.direction.x, r.ray.direction.y, r.ray.direction.z);
        if (t[i].hit.hit()) {
            EXPECT_NE(t[i].hit.prim, r.start_prim);
            EXPECT_GE(t[i].hit.t_exact, double(r.ray.t_min));
            bool expect = r.cos_start >= 0.1f && t[i].hit.t_exact >= r.t_clear &&
                          std::fabs(glm::dot(d, t[i].hit.normal)) >= 0.1f;
            EXPECT_EQ(t[i].clean, expect) << i;
        } else if (t[i].clean) {
            EXPECT_GE(r.cos_start, 0.1f);
            if (r.t_clear < r.ray.t_max) {
                EXPECT_GE(gt.segment_closest_approach(o + r.t_clear * d, o + r.ray.t_max * d, 3.0f * brixel),
                          2.0f * brixel * (1.0f - 1e-5f));
            }
        }
        clean += t[i].clean ? 1 : 0;
    }
    EXPECT_GT(clean, a.size() / 2);  // most rays are judged (the room's sides are far apart)

    // A field that answers exactly agrees on every clean surface ray; one that hits at t_min (self-hits)
    // fails every clean miss.
    std::vector<bx_ray> rays = surface_bx_rays(a);
    std::vector<bx_hit> exact(rays.size()), self(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
        exact[i].t = t[i].hit.hit() ? t[i].hit.t : -1.0f;
        exact[i].normal = {t[i].hit.normal.x, t[i].hit.normal.y, t[i].hit.normal.z};
        self[i] = exact[i];
        self[i].t = rays[i].t_min;
    }
    RayMeasures m = measure_rays(rays, t, exact, grid);
    EXPECT_EQ(m.count, rays.size());
    EXPECT_EQ(m.clean, clean);
    EXPECT_DOUBLE_EQ(m.agreement, 1.0);
    RayMeasures ms = measure_rays(rays, t, self, grid);
    EXPECT_EQ(ms.false_hits, m.clean - m.clean_hits);
    EXPECT_LT(ms.agreement, 0.5);
}

// Grazing hits are their own class: agreement within 2 brixels measured perpendicular to the surface,
// a field miss forgiven only for a shallow graze.
TEST(Rays, GrazingClass) {
    Scene s = unit_quad();
    GroundTruth gt(s);
    Grid grid;
    grid.grid_min = {-1, -1, -1};
    grid.voxel_size = 3.0f / 64.0f;
    const float brixel = grid.brixel();
    auto ray = [](glm::vec3 o, glm::vec3 d) { return unit_ray(o, d, 2.0f); };
    // |cos| 0.05 crossing the quad (deep: it goes on below it), a square hit.
    std::vector<bx_ray> rays = {ray({-0.5f, 0.5f, 0.05f}, {1.0f, 0.0f, -0.05f}), ray({0.5f, 0.5f, 0.5f}, {0, 0, -1})};
    std::vector<RayTruth> t = classify_rays(gt, rays, grid);
    ASSERT_TRUE(t[0].hit.hit());
    EXPECT_TRUE(t[0].grazing && !t[0].clean);
    EXPECT_FLOAT_EQ(t[0].graze_depth_brixels, 2.0f);  // crosses the surface: deep
    EXPECT_FALSE(t[1].grazing);
    const double cosine = std::fabs(glm::dot(glm::dvec3(rays[0].direction.x, rays[0].direction.y, rays[0].direction.z),
                                             glm::dvec3(t[0].hit.normal)));
    std::vector<bx_hit> hits(2);
    hits[1].t = t[1].hit.t;
    hits[1].normal = {0, 0, 1};
    // 10 brixels late along the ray = 0.5 brixel perpendicular: agrees.
    hits[0].t = float(t[0].hit.t_exact + 10.0 * brixel);
    hits[0].normal = {0, 0, 1};
    RayMeasures m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.grazing.count, 1u);
    EXPECT_EQ(m.grazing.hit_both, 1u);
    EXPECT_EQ(m.grazing.agree, 1u);
    EXPECT_NEAR(m.grazing.dt_perp.p50, 10.0 * cosine, 1e-3);
    EXPECT_EQ(m.clean, 1u);  // the grazing ray is not among the clean ones
    EXPECT_EQ(m.agree, 1u);
    // 60 brixels late = 3 brixels perpendicular: a far hit. A miss of this deep graze: a false miss.
    hits[0].t = float(t[0].hit.t_exact + 60.0 * brixel);
    m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.grazing.far_hits, 1u);
    EXPECT_EQ(m.grazing.agree, 0u);
    hits[0].t = -1.0f;
    m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.grazing.false_misses, 1u);
    EXPECT_DOUBLE_EQ(m.grazing.agreement, 0.0);
    // A shallow graze: a ray skimming a unit sphere's top at depth 0.01 world (< 2 brixels here).
    Scene sph = make_procedural("spheres");
    GroundTruth gs(sph);
    Grid g2 = fit_cascade(sph, 0.0f).grid;
    // Probe: find a downward-tilted ray that grazes some sphere's top (any hit with |cos| < 0.1 and a
    // shallow depth is enough to exercise the forgiven miss).
    std::vector<bx_ray> probe = make_rays(sph, gs, g2, 4000, 3);
    std::vector<RayTruth> pt = classify_rays(gs, probe, g2);
    uint64_t shallow = 0, grazing = 0;
    for (const RayTruth& r : pt) {
        if (!r.grazing) continue;
        ++grazing;
        EXPECT_GE(r.graze_depth_brixels, 0.0f);
        EXPECT_LE(r.graze_depth_brixels, 2.0f);
        shallow += r.graze_depth_brixels < 2.0f ? 1 : 0;
    }
    EXPECT_GT(grazing, 0u);
    // Every field miss of those: forgiven exactly for the shallow ones.
    std::vector<bx_hit> none(probe.size());
    for (auto& h : none) h.t = -1.0f;
    RayMeasures mp = measure_rays(probe, pt, none, g2);
    EXPECT_EQ(mp.grazing.agree, shallow);
    EXPECT_EQ(mp.grazing.false_misses, grazing - shallow);
}

// ---- distance measures on fields built on the CPU ----------------------------------------------------

TEST(DistanceMeasures, ExactFieldHasOnlyQuantisationError) {
    Scene s = make_procedural("spheres");
    GroundTruth gt(s);
    Grid grid = fit_cascade(s, 0.0f).grid;
    ReferenceField f = make_reference_field(s, grid);
    DistanceMeasures m = measure_distances(f.view(), s, gt);
    EXPECT_EQ(m.bricks, touched_voxels(s, grid).size());
    EXPECT_EQ(m.bad_brick_ids, 0u);
    EXPECT_EQ(m.local_unmatched, 0u);
    EXPECT_GT(m.near.count, 100000u);
    EXPECT_GT(m.local.count, m.near.count);
    // Rounding to R8 costs at most half a step: 1/256 voxel = 0.0273 brixel (+ float slack).
    const double q = 7.0 / 256.0 + 1e-3;
    EXPECT_LE(m.near.max, q);
    EXPECT_LE(m.local.max, q);
}

TEST(DistanceMeasures, PerturbedFieldIsDetected) {
    Scene s = make_procedural("wall");
    GroundTruth gt(s);
    Grid grid = fit_cascade(s, 0.0f).grid;
    ReferenceField f = make_reference_field(s, grid);
    DistanceMeasures clean = measure_distances(f.view(), s, gt);
    EXPECT_LE(clean.near.max, 7.0 / 256.0 + 1e-3);
    // Shift every non-saturated texel of one brick by 20 steps = 20/128 voxel = 1.1 brixel.
    FieldView v = f.view();
    uint32_t brick = BX_VOXEL_EMPTY;
    for (uint32_t e : f.voxel_map)
        if (is_brick(e)) { brick = e; break; }
    ASSERT_NE(brick, BX_VOXEL_EMPTY);
    for (uint32_t k = 0; k < 8; ++k)
        for (uint32_t j = 0; j < 8; ++j)
            for (uint32_t i = 0; i < 8; ++i) {
                uint8_t& t = f.atlas[bx_atlas_texel_index(v.atlas_bricks, brick, i, j, k)];
                if (!is_saturated(t)) t = uint8_t(t > 127 ? t - 20 : t + 20);
            }
    DistanceMeasures bad = measure_distances(f.view(), s, gt);
    EXPECT_GT(bad.near.max, 0.5);
    EXPECT_GT(bad.local.max, 0.5);
    Measurement meas;
    meas.distance = bad;
    std::vector<BoundCheck> b = check_bounds(meas);
    EXPECT_EQ(b[1].name, "distance.near.max");
    EXPECT_FALSE(b[1].pass) << b[1].name;  // distance.near.max <= 0.5 fails
}

TEST(Json, NamesAndNull) {
    Measurement m;
    m.mesh = "a \"quoted\" name";
    m.rays.agreement = std::numeric_limits<double>::quiet_NaN();
    std::string j = to_json(m);
    for (const char* key : {"\"mesh\"", "\"triangles\"", "\"cascade\"", "\"resolution\"", "\"voxel_size\"",
                            "\"brixel_size\"", "\"min\"", "\"bricks\"", "\"gpu_bytes\"", "\"distance\"", "\"near\"",
                            "\"local\"", "\"count\"", "\"p50\"", "\"p99\"", "\"max\"", "\"rays\"", "\"clean\"",
                            "\"agreement\": null", "\"dt_p50\"", "\"dt_p99\"", "\"normal_deg_p50\"",
                            "\"validation_errors\"", "\"device\"", "\"timings_ms\"", "\"bake\"", "\"trace\"",
                            "\"clean_fraction\"", "\"grazing\"", "\"surface_rays\"", "\"closed_consistent\": false",
                            "\"distance.local_unmatched\"", "\"rays.clean_fraction\""})
        EXPECT_NE(j.find(key), std::string::npos) << key;
    EXPECT_NE(j.find("a \\\"quoted\\\" name"), std::string::npos);
}

// The bounds of the issue, and the stricter dt bounds on closed, consistently wound scenes.
TEST(Bounds, NewBoundsAndClosedScenes) {
    Measurement m;
    m.distance.near = {10, 0.01, 0.04, 0.2};
    m.distance.local = {10, 0.01, 0.2, 0.9};
    m.rays.count = 1000;
    m.rays.clean = 950;
    m.rays.clean_fraction = 0.95;
    m.rays.agreement = 0.9995;
    m.rays.dt = {10, 0.1, 0.8, 1.5};
    m.rays.normal_deg = {10, 2.0, 5.0, 9.0};
    m.surface_rays.agreement = 1.0;
    auto find = [](const std::vector<BoundCheck>& b, const std::string& name) {
        for (const BoundCheck& c : b)
            if (c.name == name) return c;
        ADD_FAILURE() << "no bound " << name;
        return BoundCheck{};
    };
    std::vector<BoundCheck> b = check_bounds(m);
    for (const BoundCheck& c : b) EXPECT_TRUE(c.pass) << c.name << " " << c.value;
    EXPECT_EQ(b[0].name, "distance.near.p99");
    for (auto [name, limit] : std::vector<std::pair<std::string, double>>{
             {"distance.near.p99", 0.05}, {"distance.near.max", 0.5}, {"distance.local.max", 1.0},
             {"distance.local_unmatched", 0.0}, {"rays.agreement", 0.999}, {"rays.clean_fraction", 0.9},
             {"rays.dt_p99", 1.0}, {"rays.normal_deg_p50", 3.0}, {"validation_errors", 0.0}})
        EXPECT_EQ(find(b, name).limit, limit) << name;
    EXPECT_EQ(std::count_if(b.begin(), b.end(), [](const BoundCheck& c) { return c.name == "rays.grazing.agreement"; }), 0);
    m.closed_consistent = true;  // dt p50 0.1 > 0.05 and p99 0.8 > 0.5 now fail
    b = check_bounds(m);
    EXPECT_FALSE(find(b, "rays.dt_p50").pass);
    EXPECT_FALSE(find(b, "rays.dt_p99").pass);
    m.closed_consistent = false;
    m.distance.local_unmatched = 1;
    m.rays.clean_fraction = 0.89;
    m.rays.grazing.count = 10;
    m.rays.grazing.agreement = 0.9;
    b = check_bounds(m);
    EXPECT_FALSE(find(b, "distance.local_unmatched").pass);
    EXPECT_FALSE(find(b, "rays.clean_fraction").pass);
    EXPECT_FALSE(find(b, "rays.grazing.agreement").pass);
}
