// hard_scenes_test.cpp - the hard-case scenes and the scene modifiers (scene.h), on the CPU only: every
// case builds, is deterministic bit for bit, has its indices in range, fits its cascade, and has the
// property its class promises (thicknesses in brixels at the fitted voxel, winding, counts, topology);
// every modifier does what it says, nested too.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include "brixel_conformance/fit.h"
#include "brixel_conformance/scene.h"

#ifndef BRIXEL_DATA_DIR
#define BRIXEL_DATA_DIR "data/meshes"
#endif

namespace {

using bxc::Scene;

Scene hard(const std::string& name) { return bxc::make_procedural(name); }

glm::dvec3 pos(const Scene& s, uint32_t i) { return glm::dvec3(s.positions[i]); }

glm::dvec3 tri_cross(const Scene& s, size_t t) {
    glm::dvec3 a = pos(s, s.indices[3 * t]), b = pos(s, s.indices[3 * t + 1]), c = pos(s, s.indices[3 * t + 2]);
    return glm::cross(b - a, c - a);
}

// Longest edge over its altitude (1 for no triangle; large for slivers).
double aspect(const Scene& s, size_t t) {
    glm::dvec3 p[3] = {pos(s, s.indices[3 * t]), pos(s, s.indices[3 * t + 1]), pos(s, s.indices[3 * t + 2])};
    double longest = 0;
    for (int k = 0; k < 3; ++k) longest = std::max(longest, glm::length(p[(k + 1) % 3] - p[k]));
    return longest * longest / glm::length(tri_cross(s, t));
}

bool identical(const Scene& a, const Scene& b) {
    if (a.name != b.name || a.indices != b.indices || a.positions.size() != b.positions.size()) return false;
    if (std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)) != 0) return false;
    if (std::memcmp(&a.suggested_voxel_size, &b.suggested_voxel_size, sizeof(float)) != 0) return false;
    if (a.camera_inside != b.camera_inside || bool(a.fit_bounds) != bool(b.fit_bounds)) return false;
    if (a.fit_bounds && std::memcmp(&*a.fit_bounds, &*b.fit_bounds, sizeof(bxc::Aabb)) != 0) return false;
    return true;
}

// Uses of each directed edge (a, b), a != b, over the triangles in [first, last).
std::map<std::pair<uint32_t, uint32_t>, int> directed_edges(const Scene& s, size_t first = 0, size_t last = ~size_t(0)) {
    std::map<std::pair<uint32_t, uint32_t>, int> e;
    last = std::min(last, s.triangle_count());
    for (size_t t = first; t < last; ++t)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = s.indices[3 * t + k], b = s.indices[3 * t + (k + 1) % 3];
            if (a != b) ++e[{a, b}];
        }
    return e;
}

// Uses of each undirected edge.
std::map<std::pair<uint32_t, uint32_t>, int> undirected_edges(const Scene& s) {
    std::map<std::pair<uint32_t, uint32_t>, int> u;
    for (const auto& [e, n] : directed_edges(s)) u[{std::min(e.first, e.second), std::max(e.first, e.second)}] += n;
    return u;
}

// Closed and consistently wound: every directed edge used as often as its reverse.
bool oriented_closed(const Scene& s, size_t first = 0, size_t last = ~size_t(0)) {
    auto e = directed_edges(s, first, last);
    for (const auto& [k, n] : e) {
        auto it = e.find({k.second, k.first});
        if (it == e.end() || it->second != n) return false;
    }
    return !e.empty();
}

// Number of undirected edges used exactly once (open borders).
int border_edges(const Scene& s) {
    int n = 0;
    for (const auto& [e, uses] : undirected_edges(s)) n += uses == 1;
    return n;
}

// Signed volume of triangles [first, last) (> 0: closed and wound outward).
double signed_volume(const Scene& s, size_t first, size_t last) {
    double v = 0;
    for (size_t t = first; t < last; ++t)
        v += glm::dot(pos(s, s.indices[3 * t]), glm::cross(pos(s, s.indices[3 * t + 1]), pos(s, s.indices[3 * t + 2])));
    return v / 6.0;
}

// Connected parts (triangles sharing a vertex index), each as its triangles and its vertices.
struct Part {
    std::vector<size_t> triangles;
    std::vector<uint32_t> vertices;
};

std::vector<Part> parts(const Scene& s) {
    std::vector<uint32_t> root(s.positions.size());
    std::iota(root.begin(), root.end(), 0u);
    auto find = [&](uint32_t x) {
        while (root[x] != x) x = root[x] = root[root[x]];
        return x;
    };
    for (size_t t = 0; t < s.triangle_count(); ++t)
        for (int k = 1; k < 3; ++k) root[find(s.indices[3 * t + k])] = find(s.indices[3 * t]);
    std::map<uint32_t, size_t> id;
    std::vector<Part> out;
    std::vector<std::set<uint32_t>> verts;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        uint32_t r = find(s.indices[3 * t]);
        auto it = id.find(r);
        if (it == id.end()) {
            it = id.emplace(r, out.size()).first;
            out.emplace_back();
            verts.emplace_back();
        }
        out[it->second].triangles.push_back(t);
        for (int k = 0; k < 3; ++k) verts[it->second].insert(s.indices[3 * t + k]);
    }
    for (size_t p = 0; p < out.size(); ++p) out[p].vertices.assign(verts[p].begin(), verts[p].end());
    return out;
}

// Smallest and largest distance between two distinct vertices of a part (world).
std::pair<double, double> min_max_distance(const Scene& s, const Part& p) {
    double lo = 1e300, hi = 0;
    for (size_t i = 0; i < p.vertices.size(); ++i)
        for (size_t j = i + 1; j < p.vertices.size(); ++j) {
            double d = glm::length(pos(s, p.vertices[i]) - pos(s, p.vertices[j]));
            if (d > 0) lo = std::min(lo, d);
            hi = std::max(hi, d);
        }
    return {lo, hi};
}

bool closed_outward(const Scene& s, const Part& p) {
    Scene sub;
    sub.positions = s.positions;
    for (size_t t : p.triangles)
        for (int k = 0; k < 3; ++k) sub.indices.push_back(s.indices[3 * t + k]);
    return oriented_closed(sub) && signed_volume(sub, 0, sub.triangle_count()) > 0;
}

double fitted_brixel(const Scene& s) { return double(bxc::fit_cascade(s, 0.0f).voxel_size) / 7.0; }

// ---- every case ----------------------------------------------------------------------------------------

TEST(HardScenes, NamesAreUniqueAndSeparate) {
    std::vector<std::string> names = bxc::hard_case_names();
    EXPECT_GE(names.size(), 25u);
    std::set<std::string> unique(names.begin(), names.end());
    EXPECT_EQ(unique.size(), names.size());
    for (const std::string& p : bxc::procedural_scene_names()) EXPECT_EQ(unique.count(p), 0u) << p;
    EXPECT_EQ(bxc::procedural_scene_names(), (std::vector<std::string>{"room", "spheres", "wall", "smalltris"}));
    EXPECT_THROW(bxc::make_hard_case("room"), std::invalid_argument);
    EXPECT_THROW(bxc::make_procedural("no-such-case"), std::invalid_argument);
}

TEST(HardScenes, EveryCaseBuildsDeterministicInRangeAndFits) {
    for (const std::string& name : bxc::hard_case_names()) {
        SCOPED_TRACE(name);
        Scene a = hard(name), b = bxc::load_scene("proc:" + name), c = bxc::make_hard_case(name);
        EXPECT_EQ(a.name, "proc:" + name);
        EXPECT_TRUE(identical(a, b));
        EXPECT_TRUE(identical(a, c));
        ASSERT_FALSE(a.indices.empty());
        EXPECT_EQ(a.indices.size() % 3, 0u);
        for (uint32_t i : a.indices) ASSERT_LT(i, a.positions.size());
        for (const glm::vec3& p : a.positions)
            ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
        // The fit uses the case's voxel (mixed-winding-room: proc:room's extent / 60), and the fit box lies
        // in the cascade with >= 1.5 voxels to spare (60 voxels of the 64 around the centre, snapped to the
        // voxel grid).
        bxc::CascadeFit fit = bxc::fit_cascade(a, 0.0f);
        if (name == "mixed-winding-room")
            EXPECT_EQ(fit.voxel_size, bxc::fit_cascade(bxc::make_procedural("room"), 0.0f).voxel_size);
        else
            EXPECT_EQ(fit.voxel_size, a.suggested_voxel_size);
        bxc::Aabb box = bxc::scene_fit_bounds(a);
        for (int k = 0; k < 3; ++k) {
            EXPECT_GE(box.min[k], fit.grid.grid_min[k] + 1.5f * fit.voxel_size);
            EXPECT_LE(box.max[k], fit.grid.grid_max()[k] - 1.5f * fit.voxel_size);
        }
    }
}

// ---- each case's promise -----------------------------------------------------------------------------
// Thicknesses are read from the stored float vertices; the tolerances (relative) cover float rounding of
// coordinates up to ~3 world units (ulp 2.4e-7 world) against features down to 1/10 brixel (1.4e-3 world).

TEST(HardScenes, ThinBoxWallsAreAThirdOfABrixel) {
    Scene s = hard("thin-box");
    EXPECT_TRUE(s.camera_inside);
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 7u);  // six walls and the sphere
    int walls = 0;
    for (const Part& p : ps) {
        EXPECT_TRUE(closed_outward(s, p));
        if (p.vertices.size() != 8) continue;
        ++walls;
        EXPECT_NEAR(min_max_distance(s, p).first / fitted_brixel(s), 1.0 / 3.0, 1e-3);
    }
    EXPECT_EQ(walls, 6);
}

TEST(HardScenes, ThinWallTenthIsATenthOfABrixelAndTilted) {
    Scene s = hard("thin-wall-tenth");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 1u);
    EXPECT_TRUE(closed_outward(s, ps[0]));
    EXPECT_NEAR(min_max_distance(s, ps[0]).first / fitted_brixel(s), 0.1, 0.1 * 0.02);
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        glm::dvec3 n = glm::normalize(tri_cross(s, t));
        EXPECT_LT(std::max(std::fabs(n.x), std::max(std::fabs(n.y), std::fabs(n.z))), 0.99);  // no axis normal
    }
}

TEST(HardScenes, QuadOpenAreSingleSidedQuadsOfDifferentOrientations) {
    Scene s = hard("quad-open");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 6u);
    std::vector<glm::dvec3> normals;
    for (const Part& p : ps) {
        EXPECT_EQ(p.triangles.size(), 2u);
        EXPECT_EQ(p.vertices.size(), 4u);
        glm::dvec3 n0 = glm::normalize(tri_cross(s, p.triangles[0])), n1 = glm::normalize(tri_cross(s, p.triangles[1]));
        EXPECT_GT(glm::dot(n0, n1), 1.0 - 1e-9);  // planar, one side
        normals.push_back(n0);
    }
    EXPECT_EQ(border_edges(s), 6 * 4);
    for (size_t i = 0; i < normals.size(); ++i)
        for (size_t j = i + 1; j < normals.size(); ++j) EXPECT_LT(std::fabs(glm::dot(normals[i], normals[j])), 0.999);
}

TEST(HardScenes, FoliageIs200CrossedCardsOf1To4Voxels) {
    Scene s = hard("foliage");
    ASSERT_EQ(s.triangle_count(), 200u * 4u);
    const double voxel = bxc::fit_cascade(s, 0.0f).voxel_size;
    for (size_t card = 0; card < 200; ++card) {
        glm::dvec3 na = glm::normalize(tri_cross(s, 4 * card)), nb = glm::normalize(tri_cross(s, 4 * card + 2));
        EXPECT_LT(std::fabs(glm::dot(na, nb)), 1e-5);  // crossing at 90 degrees
        double side = glm::length(pos(s, s.indices[12 * card + 1]) - pos(s, s.indices[12 * card]));
        EXPECT_GE(side / voxel, 1.0 - 1e-4);
        EXPECT_LE(side / voxel, 4.0 + 1e-4);
    }
}

TEST(HardScenes, PillarsAreAThirdOfAVoxelWideSomeTurned) {
    Scene s = hard("pillars");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 10u);
    const double voxel = bxc::fit_cascade(s, 0.0f).voxel_size;
    int turned = 0;
    for (const Part& p : ps) {
        EXPECT_TRUE(closed_outward(s, p));
        EXPECT_NEAR(min_max_distance(s, p).first / voxel, 1.0 / 3.0, 1e-4);
        bool axis = false;
        for (size_t t : p.triangles) {
            glm::dvec3 m = glm::normalize(tri_cross(s, t));
            axis = axis || std::fabs(m.x) > 1 - 1e-6 || std::fabs(m.z) > 1 - 1e-6;
        }
        turned += !axis;
    }
    EXPECT_EQ(turned, 5);
}

TEST(HardScenes, NeedlesAreATenthOfABrixelAndOpenNeedlesAre1000To1) {
    Scene s = hard("needles");
    int prisms = 0, open = 0;
    for (const Part& p : parts(s)) {
        if (p.triangles.size() == 1) {
            ++open;
            EXPECT_NEAR(aspect(s, p.triangles[0]), 1000.0, 20.0);
            continue;
        }
        ++prisms;
        EXPECT_EQ(p.triangles.size(), 8u);
        EXPECT_TRUE(closed_outward(s, p));
        EXPECT_NEAR(min_max_distance(s, p).first / fitted_brixel(s), 0.1, 0.1 * 0.02);
    }
    EXPECT_EQ(prisms, 6);
    EXPECT_EQ(open, 6);
}

TEST(HardScenes, FlippedHasExactlyHalfReversed) {
    Scene s = hard("flipped");
    size_t inward = 0;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        glm::dvec3 c = pos(s, s.indices[3 * t]) + pos(s, s.indices[3 * t + 1]) + pos(s, s.indices[3 * t + 2]);
        inward += glm::dot(tri_cross(s, t), c) < 0;  // the sphere is centred on 0
    }
    EXPECT_EQ(s.triangle_count(), 5120u);
    EXPECT_EQ(inward, s.triangle_count() / 2);
    EXPECT_EQ(undirected_edges(s).size(), 5120u * 3 / 2);  // still closed by index: each edge twice
    for (const auto& [e, n] : undirected_edges(s)) ASSERT_EQ(n, 2);
}

// Every triangle twice, and base triangles 0, 10, 20, ... a third time reversed.
void expect_duplicated(const Scene& out, const Scene& base) {
    const size_t n = base.triangle_count();
    ASSERT_EQ(out.triangle_count(), 2 * n + (n + 9) / 10);
    size_t t = 0;
    auto tri = [](const Scene& s, size_t i) {
        return std::vector<uint32_t>(s.indices.begin() + 3 * i, s.indices.begin() + 3 * i + 3);
    };
    for (size_t i = 0; i < n; ++i) {
        std::vector<uint32_t> b = tri(base, i);
        ASSERT_EQ(tri(out, t++), b);
        ASSERT_EQ(tri(out, t++), b);
        if (i % 10 == 0) {
            ASSERT_EQ(tri(out, t++), (std::vector<uint32_t>{b[0], b[2], b[1]}));
        }
    }
}

TEST(HardScenes, DuplicatedHasThePromisedCounts) {
    Scene s = hard("duplicated");
    // Recover the base: the first copy of each group.
    Scene base;
    base.positions = s.positions;
    size_t t = 0, i = 0;
    while (t < s.triangle_count()) {
        for (int k = 0; k < 3; ++k) base.indices.push_back(s.indices[3 * t + k]);
        t += (i % 10 == 0) ? 3 : 2;
        ++i;
    }
    expect_duplicated(s, base);
    EXPECT_TRUE(oriented_closed(base));
    EXPECT_EQ(parts(base).size(), 3u);
    for (const Part& p : parts(base)) EXPECT_TRUE(closed_outward(base, p));
}

TEST(HardScenes, FinsShareOneEdgeFourWaysAndThreeQuadsOneVertex) {
    Scene s = hard("fins");
    int four = 0;
    for (const auto& [e, n] : undirected_edges(s)) four += n == 4;
    EXPECT_EQ(four, 1);
    EXPECT_EQ(s.triangle_count(), 4u * 2 + 3u * 2);
    bool vertex_only = false;
    for (uint32_t v = 0; v < s.positions.size(); ++v) {
        std::set<std::pair<uint32_t, uint32_t>> edges;
        int tris = 0;
        for (size_t t = 0; t < s.triangle_count(); ++t) {
            bool has = false;
            for (int k = 0; k < 3; ++k) has = has || s.indices[3 * t + k] == v;
            if (!has) continue;
            ++tris;
            for (int k = 0; k < 3; ++k)
                if (s.indices[3 * t + k] != v) edges.insert({v, s.indices[3 * t + k]});
        }
        vertex_only = vertex_only || (tris == 6 && edges.size() == 9);
    }
    EXPECT_TRUE(vertex_only);
}

TEST(HardScenes, BoxesTouchingMeetAtAnEdgeAVertexAndAFace) {
    Scene s = hard("boxes-touching");
    EXPECT_TRUE(oriented_closed(s));  // every edge even, winding consistent, with the boxes welded
    EXPECT_EQ(s.positions.size(), 4u * 8 - 2 - 1 - 4);
    int four = 0;
    for (const auto& [e, n] : undirected_edges(s)) four += n == 4;
    EXPECT_GE(four, 1);  // the shared edge (and the shared face's border edges)
    EXPECT_EQ(parts(s).size(), 1u);
    EXPECT_NEAR(signed_volume(s, 0, s.triangle_count()), 4.0, 1e-5);
}

TEST(HardScenes, CoplanarOverlapPairsAreCoplanarAndOpposite) {
    Scene s = hard("coplanar-overlap");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 8u);  // three quad pairs, the box and its quad
    for (size_t pair = 0; pair < 3; ++pair) {
        const Part& a = ps[2 * pair];
        const Part& b = ps[2 * pair + 1];
        glm::dvec3 na = glm::normalize(tri_cross(s, a.triangles[0])), nb = glm::normalize(tri_cross(s, b.triangles[0]));
        EXPECT_LT(glm::dot(na, nb), -1.0 + 1e-6);
        double plane = glm::dot(na, pos(s, a.vertices[0]));
        for (uint32_t v : b.vertices) EXPECT_NEAR(glm::dot(na, pos(s, v)), plane, 1e-6);
    }
    // The first pair is identical in space.
    std::set<std::vector<float>> pa, pb;
    for (uint32_t v : ps[0].vertices) pa.insert({s.positions[v].x, s.positions[v].y, s.positions[v].z});
    for (uint32_t v : ps[1].vertices) pb.insert({s.positions[v].x, s.positions[v].y, s.positions[v].z});
    EXPECT_EQ(pa, pb);
}

TEST(HardScenes, InterpenetratingSolidsAreClosedAndOverlap) {
    Scene s = hard("interpenetrating");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 5u);
    for (const Part& p : ps) EXPECT_TRUE(closed_outward(s, p));
    int inside = 0;  // vertices of the first sphere inside the second (centre (0.6, 0, 0), radius 1)
    for (uint32_t v : ps[0].vertices) inside += glm::length(pos(s, v) - glm::dvec3(0.6, 0, 0)) < 1.0;
    EXPECT_GT(inside, 10);
}

TEST(HardScenes, HugeTrianglesDoNotStretchTheFit) {
    Scene s = hard("huge-triangles");
    ASSERT_TRUE(s.fit_bounds.has_value());
    bxc::Aabb all = bxc::scene_bounds(s), fit_box = *s.fit_bounds;
    glm::vec3 e = fit_box.max - fit_box.min, E = all.max - all.min;
    float fe = std::max(e.x, std::max(e.y, e.z)), fE = std::max(E.x, std::max(E.y, E.z));
    EXPECT_GE(fE, 150.0f * fe);  // vertices 100x the object's extent away on both sides
    bxc::CascadeFit fit = bxc::fit_cascade(s, 0.0f);
    EXPECT_EQ(fit.voxel_size, 0.1f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(fit.center[k], 0.5f * (fit_box.min[k] + fit_box.max[k]), 1e-6f);
    // Every huge triangle has every vertex outside the cascade; the ground crosses it.
    size_t huge = 0;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        bool out = true;
        for (int k = 0; k < 3; ++k) out = out && !bxc::grid_contains(fit.grid, s.positions[s.indices[3 * t + k]]);
        huge += out;
    }
    EXPECT_EQ(huge, 4u);
    EXPECT_GT(-1.25f, fit.grid.grid_min.y);
    // The fit box is the object's bounds.
    Scene object = s;
    object.indices.resize(object.indices.size() - 4 * 3);
    object.fit_bounds.reset();
    bxc::Aabb ob = bxc::scene_bounds(object);
    for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(ob.min[k], fit_box.min[k]);
        EXPECT_EQ(ob.max[k], fit_box.max[k]);
    }
}

TEST(HardScenes, SliversAre100And1000To1AndClosed) {
    Scene s = hard("slivers");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 2u);
    const double expected[2] = {100.0, 1000.0};
    for (int i = 0; i < 2; ++i) {
        EXPECT_TRUE(closed_outward(s, ps[i]));
        double worst = 0;
        for (size_t t : ps[i].triangles) worst = std::max(worst, aspect(s, t));
        EXPECT_NEAR(worst / expected[i], 1.0, 0.02);
    }
}

TEST(HardScenes, TJunctionsAreClosedInSpaceNotByIndex) {
    Scene s = hard("t-junctions");
    EXPECT_GT(border_edges(s), 0);  // not closed by index
    EXPECT_NEAR(signed_volume(s, 0, s.triangle_count()), 64.0, 1e-4);  // closed in space, outward
    glm::dvec3 sum(0.0);
    for (size_t t = 0; t < s.triangle_count(); ++t) sum += tri_cross(s, t);
    EXPECT_LT(glm::length(sum), 1e-4);
    // Vertices lying strictly inside some triangle edge: the T-junctions.
    int tees = 0;
    for (uint32_t v = 0; v < s.positions.size(); ++v) {
        glm::dvec3 p = pos(s, v);
        bool tee = false;
        for (size_t t = 0; t < s.triangle_count() && !tee; ++t)
            for (int k = 0; k < 3 && !tee; ++k) {
                glm::dvec3 a = pos(s, s.indices[3 * t + k]), b = pos(s, s.indices[3 * t + (k + 1) % 3]);
                double len = glm::length(b - a), along = glm::dot(p - a, b - a) / len;
                tee = along > 1e-6 && along < len - 1e-6 && glm::length(glm::cross(p - a, b - a)) / len < 1e-6;
            }
        tees += tee;
    }
    EXPECT_GT(tees, 50);
}

TEST(HardScenes, ZeroAreaTrianglesHaveExactlyZeroArea) {
    Scene s = hard("zero-area");
    size_t zero = 0;
    for (size_t t = 0; t < s.triangle_count(); ++t) zero += glm::length(tri_cross(s, t)) == 0.0;
    EXPECT_EQ(zero, 35u);
    EXPECT_EQ(s.triangle_count(), 1280u + 35u);
    EXPECT_TRUE(oriented_closed(s, 0, 1280));  // the sphere
    EXPECT_GT(signed_volume(s, 0, 1280), 0.0);
}

TEST(HardScenes, OpenBordersHaveTheirBorders) {
    Scene s = hard("open-borders");
    EXPECT_EQ(border_edges(s), 48 + 2 * 48);  // the hemisphere's equator, the tube's two ends
    for (const auto& [e, n] : undirected_edges(s)) EXPECT_LE(n, 2);
    auto d = directed_edges(s);
    for (const auto& [k, n] : d) EXPECT_EQ(n, 1);  // consistently wound
}

TEST(HardScenes, ThinShellIsAThirdOfABrixelHollow) {
    Scene s = hard("thin-shell");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 2u);
    double r[2];
    for (int i = 0; i < 2; ++i) {
        r[i] = glm::length(pos(s, ps[i].vertices[0]));
        for (uint32_t v : ps[i].vertices) EXPECT_NEAR(glm::length(pos(s, v)), r[i], 1e-6);
    }
    EXPECT_NEAR((r[0] - r[1]) / fitted_brixel(s), 1.0 / 3.0, 1e-3);
    EXPECT_GT(signed_volume(s, ps[0].triangles.front(), ps[0].triangles.back() + 1), 0.0);  // outer: out
    EXPECT_LT(signed_volume(s, ps[1].triangles.front(), ps[1].triangles.back() + 1), 0.0);  // inner: in
    EXPECT_TRUE(oriented_closed(s));
}

TEST(HardScenes, SubvoxelSolidsAreSmallerThanAVoxel) {
    Scene s = hard("subvoxel");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 32u);
    const double voxel = bxc::fit_cascade(s, 0.0f).voxel_size;
    for (const Part& p : ps) {
        EXPECT_TRUE(closed_outward(s, p));
        double across = min_max_distance(s, p).second / voxel;  // sphere diameter, box diagonal
        EXPECT_GE(across, 0.2 * 0.95);
        EXPECT_LE(across, 0.8 * std::sqrt(3.0) + 1e-4);
    }
}

TEST(HardScenes, FarAndScaledAreTheSameBase) {
    Scene f4 = hard("far-1e4"), f5 = hard("far-1e5"), sm = hard("scale-1e-4"), sl = hard("scale-1e4");
    ASSERT_EQ(f4.indices, f5.indices);
    ASSERT_EQ(f4.indices, sm.indices);
    ASSERT_EQ(f4.indices, sl.indices);
    const glm::dvec3 dir(1, -2, 3);
    for (const auto& [s, off] : {std::make_pair(&f4, 1e4), std::make_pair(&f5, 1e5)}) {
        bxc::Aabb b = bxc::scene_bounds(*s);
        glm::dvec3 c = 0.5 * (glm::dvec3(b.min) + glm::dvec3(b.max));
        EXPECT_LT(glm::length(c - off * dir), 3.0);
        EXPECT_EQ(s->suggested_voxel_size, 0.1f);
        EXPECT_TRUE(oriented_closed(*s));
    }
    EXPECT_FLOAT_EQ(sm.suggested_voxel_size, 1e-5f);
    EXPECT_FLOAT_EQ(sl.suggested_voxel_size, 1e3f);
    for (size_t i = 0; i < f4.positions.size(); ++i) {
        glm::dvec3 base = glm::dvec3(sl.positions[i]) * 1e-4;
        ASSERT_NEAR(glm::length(glm::dvec3(sm.positions[i]) * 1e4 - base), 0.0, 1e-6);
        // far-1e4 is stored at ulp(3e4) = 2^-9 world; far-1e5 at 2^-6.
        ASSERT_LE(glm::length(glm::dvec3(f4.positions[i]) - 1e4 * dir - base), 0.002);
        ASSERT_LE(glm::length(glm::dvec3(f5.positions[i]) - 1e5 * dir - base), 0.02);
    }
    for (const Part& p : parts(sm)) EXPECT_GT(signed_volume(sm, p.triangles.front(), p.triangles.back() + 1), 0.0);
}

TEST(HardScenes, MixedWindingRoomHasAThirdReversed) {
    Scene room = bxc::make_procedural("room"), s = hard("mixed-winding-room");
    EXPECT_TRUE(s.camera_inside);
    ASSERT_EQ(s.positions, room.positions);
    ASSERT_EQ(s.indices.size(), room.indices.size());
    size_t reversed = 0;
    for (size_t t = 0; t < room.triangle_count(); ++t) {
        const uint32_t* a = &room.indices[3 * t];
        const uint32_t* b = &s.indices[3 * t];
        if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) continue;
        ASSERT_TRUE(a[0] == b[0] && a[1] == b[2] && a[2] == b[1]);
        ++reversed;
    }
    EXPECT_EQ(reversed, room.triangle_count() / 3);
}

TEST(HardScenes, StairsStepsAreABrixelHigh) {
    Scene s = hard("stairs");
    EXPECT_TRUE(oriented_closed(s));
    EXPECT_GT(signed_volume(s, 0, s.triangle_count()), 0.0);
    std::set<float> ys;
    for (const glm::vec3& p : s.positions) ys.insert(p.y);
    ASSERT_EQ(ys.size(), 21u);  // the floor and 20 treads
    std::vector<float> y(ys.begin(), ys.end());
    for (size_t i = 2; i < y.size(); ++i) EXPECT_NEAR((y[i] - y[i - 1]) / fitted_brixel(s), 1.0, 1e-4);
}

TEST(HardScenes, FenceBarsAreHalfABrixel) {
    Scene s = hard("fence");
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 20u);
    for (const Part& p : ps) {
        EXPECT_TRUE(closed_outward(s, p));
        EXPECT_NEAR(min_max_distance(s, p).first / fitted_brixel(s), 0.5, 0.5 * 1e-3);
    }
}

TEST(HardScenes, VoxelAlignedFacesLieOnTheFittedGrid) {
    Scene s = hard("voxel-aligned");
    bxc::CascadeFit fit = bxc::fit_cascade(s, 0.0f);
    EXPECT_EQ(fit.voxel_size, 0.125f);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(fit.grid.grid_min[k], -4.0f);
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 3u);
    for (uint32_t v : ps[0].vertices)  // the first box: on voxel planes, exactly
        for (int k = 0; k < 3; ++k) EXPECT_EQ(std::fmod(s.positions[v][k], 0.125f), 0.0f);
    for (uint32_t v : ps[2].vertices) EXPECT_EQ(s.positions[v].x, 0.0f);  // the quad on x = 0
    const double bx = 0.125 / 7.0;                                         // the second box: brixel planes
    for (uint32_t v : ps[1].vertices)
        for (int k = 0; k < 3; ++k) {
            double cells = (double(s.positions[v][k]) + 4.0) / bx;
            EXPECT_NEAR(cells, std::round(cells), 1e-4);
        }
}

TEST(HardScenes, OpenRoomMissesOneWall) {
    Scene s = hard("open-room");
    EXPECT_EQ(border_edges(s), 4);
    std::vector<Part> ps = parts(s);
    ASSERT_EQ(ps.size(), 2u);
    EXPECT_EQ(ps[0].triangles.size(), 10u);
    EXPECT_TRUE(closed_outward(s, ps[1]));
}

// ---- modifiers -----------------------------------------------------------------------------------------

TEST(SceneModifiers, FlipHalfReversesExactlyHalf) {
    Scene base = bxc::load_scene("proc:spheres"), s = bxc::load_scene("mod:flip-half:proc:spheres");
    EXPECT_EQ(s.name, "mod:flip-half:proc:spheres");
    ASSERT_EQ(s.positions, base.positions);
    size_t reversed = 0;
    for (size_t t = 0; t < base.triangle_count(); ++t) {
        const uint32_t* a = &base.indices[3 * t];
        const uint32_t* b = &s.indices[3 * t];
        if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) continue;
        ASSERT_TRUE(a[0] == b[0] && a[1] == b[2] && a[2] == b[1]);
        ++reversed;
    }
    EXPECT_EQ(reversed, base.triangle_count() / 2);
    EXPECT_TRUE(identical(s, bxc::load_scene("mod:flip-half:proc:spheres")));
}

TEST(SceneModifiers, DuplicateGivesThePromisedCounts) {
    Scene base = bxc::load_scene("proc:wall"), s = bxc::load_scene("mod:duplicate:proc:wall");
    EXPECT_EQ(s.positions, base.positions);
    EXPECT_EQ(s.suggested_voxel_size, base.suggested_voxel_size);
    expect_duplicated(s, base);
    EXPECT_EQ(s.triangle_count(), 12u * 2 + 2);
}

TEST(SceneModifiers, FarAndScaleTransformInDouble) {
    Scene base = bxc::load_scene("proc:wall");
    const glm::dvec3 dir(1, -2, 3);
    for (const auto& [mod, off] : {std::make_pair(std::string("far-1e4"), 1e4), std::make_pair(std::string("far-1e5"), 1e5)}) {
        Scene s = bxc::load_scene("mod:" + mod + ":proc:wall");
        EXPECT_EQ(s.name, "mod:" + mod + ":proc:wall");
        EXPECT_EQ(s.indices, base.indices);
        EXPECT_EQ(s.suggested_voxel_size, base.suggested_voxel_size);
        for (size_t i = 0; i < s.positions.size(); ++i)
            ASSERT_EQ(s.positions[i], glm::vec3(glm::dvec3(base.positions[i]) + off * dir));
    }
    for (const auto& [mod, k] : {std::make_pair(std::string("scale-1e-4"), 1e-4), std::make_pair(std::string("scale-1e4"), 1e4)}) {
        Scene s = bxc::load_scene("mod:" + mod + ":proc:wall");
        EXPECT_EQ(s.suggested_voxel_size, float(double(base.suggested_voxel_size) * k));
        for (size_t i = 0; i < s.positions.size(); ++i)
            ASSERT_EQ(s.positions[i], glm::vec3(glm::dvec3(base.positions[i]) * k));
        // The same grid relative to the scene: the fit scales with it.
        bxc::CascadeFit a = bxc::fit_cascade(base, 0.0f), b = bxc::fit_cascade(s, 0.0f);
        EXPECT_NEAR(b.voxel_size / a.voxel_size, k, k * 1e-6);
    }
    // A file, and a scene without a suggested voxel: the fit scales with the extent.
    Scene bunny = bxc::load_scene(std::string(BRIXEL_DATA_DIR) + "/bunny.obj");
    Scene big = bxc::load_scene("mod:scale-1e4:" + std::string(BRIXEL_DATA_DIR) + "/bunny.obj");
    EXPECT_EQ(big.name, "mod:scale-1e4:" + std::string(BRIXEL_DATA_DIR) + "/bunny.obj");
    EXPECT_NEAR(bxc::fit_cascade(big, 0.0f).voxel_size / bxc::fit_cascade(bunny, 0.0f).voxel_size, 1e4, 1.0);
}

TEST(SceneModifiers, NestAndMoveFitBounds) {
    Scene nested = bxc::load_scene("mod:flip-half:mod:far-1e5:proc:wall");
    EXPECT_EQ(nested.name, "mod:flip-half:mod:far-1e5:proc:wall");
    Scene by_hand = bxc::apply_modifier("flip-half", bxc::apply_modifier("far-1e5", bxc::load_scene("proc:wall")));
    by_hand.name = nested.name;
    EXPECT_TRUE(identical(nested, by_hand));

    Scene huge = bxc::load_scene("proc:huge-triangles"), far = bxc::load_scene("mod:far-1e4:proc:huge-triangles");
    ASSERT_TRUE(far.fit_bounds.has_value());
    for (int k = 0; k < 3; ++k)
        EXPECT_EQ(far.fit_bounds->min[k], float(double(huge.fit_bounds->min[k]) + 1e4 * glm::dvec3(1, -2, 3)[k]));
    EXPECT_EQ(bxc::fit_cascade(far, 0.0f).voxel_size, 0.1f);
}

TEST(SceneModifiers, UnknownAndMalformedAreErrors) {
    try {
        bxc::load_scene("mod:coarse-3:proc:wall");
        FAIL() << "no error for an unknown modifier";
    } catch (const std::invalid_argument& e) {
        std::string what = e.what();
        EXPECT_NE(what.find("coarse-3"), std::string::npos);
        for (const std::string& m : bxc::modifier_names()) EXPECT_NE(what.find(m), std::string::npos) << m;
    }
    EXPECT_THROW(bxc::apply_modifier("nope", bxc::load_scene("proc:wall")), std::invalid_argument);
    EXPECT_THROW(bxc::load_scene("mod:far-1e4"), std::invalid_argument);
    EXPECT_THROW(bxc::load_scene("mod::proc:wall"), std::invalid_argument);
    EXPECT_THROW(bxc::load_scene("mod:far-1e4:"), std::invalid_argument);
}

}  // namespace
