// gpu_passes_support.h - what the tests of gpu_passes_test share: small hand-built scenes in voxel
// coordinates whose signs are known exactly, each scene baked once per run (baked()), the read-backs
// compared with the CPU's exact math, and the two fixtures (Passes: one test per scene; PassesOther).
//
// Scenes are built in cascade voxel coordinates on a grid whose placement makes the world <-> voxel
// conversion exact in float: voxel_size 0.25 (a power of two), centre 0, so grid_min = -8 and
// world = voxel * 0.25 - 8; every vertex is a multiple of 1/64 voxel. So the GPU transform pass
// (4 x + 32) and the CPU (to_voxel_space) see bit-identical voxel-space triangles. Every vertex, edge and
// face avoids voxel faces and sample planes (fractional parts like 19/64, never k/7): a triangle lying on
// or touching a voxel face exactly may round to either side in float, so a voxel set compared bit for
// bit with the CPU needs scenes without such ties (the conformance suite covers the general case).
//
// All distances in brixels (voxel_size / 7). Every test asserts zero validation messages.
#ifndef BRIXEL_TESTS_GPU_PASSES_SUPPORT_H
#define BRIXEL_TESTS_GPU_PASSES_SUPPORT_H

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/triangle_bins.h"
#include "gpu_test_support.h"

// A named namespace: the fixtures must be one class in every file of the binary (GoogleTest checks that
// the tests of one suite share their fixture), and cache() one cache.
namespace bxtest {

const float kVoxel = 0.25f;         // world
const double kCells = BX_BRICK_CELLS;
const uint32_t kRes = BX_CASCADE_RES;

// A scene in voxel coordinates, and how its samples' signs are known exactly.
enum class SignRule { kPlaneZ, kTrianglePlane, kInsideBoxes };
struct TestScene {
    std::string name;
    std::vector<glm::dvec3> v;      // voxel coordinates (multiples of 1/64)
    std::vector<uint32_t> idx;
    SignRule sign = SignRule::kPlaneZ;
    std::vector<std::pair<glm::dvec3, glm::dvec3>> boxes;  // kInsideBoxes
};

inline double f64(int whole, int num) { return double(whole) + double(num) / 64.0; }

inline void add_box(TestScene& s, glm::dvec3 lo, glm::dvec3 hi) {
    uint32_t base = uint32_t(s.v.size());
    for (int i = 0; i < 8; ++i) s.v.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
    glm::dvec3 c = 0.5 * (lo + hi);
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            int b1 = 1 << ((axis + 1) % 3), b2 = 1 << ((axis + 2) % 3), o = side ? (1 << axis) : 0;
            uint32_t q[4] = {base + o, base + (o | b1), base + (o | b1 | b2), base + (o | b2)};
            glm::dvec3 out = 0.5 * (s.v[q[0]] + s.v[q[2]]) - c;
            auto tri = [&](uint32_t a, uint32_t b, uint32_t cc) {
                if (glm::dot(glm::cross(s.v[b] - s.v[a], s.v[cc] - s.v[a]), out) < 0) std::swap(b, cc);
                s.idx.insert(s.idx.end(), {a, b, cc});
            };
            tri(q[0], q[1], q[2]);
            tri(q[0], q[2], q[3]);
        }
    s.boxes.push_back({lo, hi});
}

inline TestScene make_scene(const std::string& name) {
    TestScene s;
    s.name = name;
    if (name == "quad") {
        // 20 x 19 voxels in the plane z = 32 + 24/64, normal +z.
        double x0 = f64(20, 19), x1 = f64(40, 39), y0 = f64(18, 33), y1 = f64(37, 7), z = f64(32, 24);
        s.v = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
        s.idx = {0, 1, 2, 0, 2, 3};
        s.sign = SignRule::kPlaneZ;
    } else if (name == "triangle") {
        s.v = {{f64(12, 19), f64(14, 37), f64(17, 13)}, {f64(40, 45), f64(20, 7), f64(25, 57)},
               {f64(22, 13), f64(45, 51), f64(38, 25)}};
        s.idx = {0, 1, 2};
        s.sign = SignRule::kTrianglePlane;
    } else {  // "boxes": two closed boxes apart from each other
        add_box(s, {f64(10, 19), f64(12, 13), f64(14, 27)}, {f64(18, 45), f64(20, 37), f64(22, 57)});
        add_box(s, {f64(36, 11), f64(30, 41), f64(34, 23)}, {f64(47, 53), f64(44, 9), f64(41, 31)});
        s.sign = SignRule::kInsideBoxes;
    }
    return s;
}

// The scene in world units, for the conformance library (its to_voxel_space gives back s.v exactly).
inline bxc::Scene world_scene(const TestScene& s) {
    bxc::Scene w;
    w.name = s.name;
    for (const auto& p : s.v) w.positions.push_back(glm::vec3(p * double(kVoxel) - 8.0));
    w.indices = s.idx;
    return w;
}

inline std::vector<float> world_xyz(const TestScene& s) {
    std::vector<float> out;
    for (const auto& p : s.v)
        for (int k = 0; k < 3; ++k) out.push_back(float(p[k] * double(kVoxel) - 8.0));
    return out;
}

// Expected side of voxel-space point p: +1 in front, -1 behind, 0 unknown (too close to call).
inline int expected_side(const TestScene& s, glm::dvec3 p) {
    const double margin = 1e-3;  // voxels; no sample comes that close to a face plane in these scenes
    if (s.sign == SignRule::kPlaneZ) {
        double d = p.z - s.v[0].z;
        return d > margin ? 1 : (d < -margin ? -1 : 0);
    }
    if (s.sign == SignRule::kTrianglePlane) {
        glm::dvec3 n = glm::normalize(glm::cross(s.v[1] - s.v[0], s.v[2] - s.v[0]));
        double d = glm::dot(p - s.v[0], n);
        return d > margin ? 1 : (d < -margin ? -1 : 0);
    }
    for (const auto& b : s.boxes) {
        bool inside = true, near = false;
        for (int k = 0; k < 3; ++k) {
            if (p[k] < b.first[k] || p[k] > b.second[k]) inside = false;
            if (std::fabs(p[k] - b.first[k]) < margin || std::fabs(p[k] - b.second[k]) < margin) near = true;
        }
        if (inside) return near ? 0 : -1;
    }
    return 1;
}

inline TestContextDesc passes_context_desc() {
    TestContextDesc d;
    d.voxel_size = kVoxel;
    d.max_triangles = 4096;
    d.max_references = 1u << 18;
    d.max_bricks = 8192;
    d.atlas_capacity = 8192;
    return d;
}

inline glm::uvec3 voxel_coords(uint32_t v) { return {v % kRes, (v / kRes) % kRes, v / (kRes * kRes)}; }

struct BrickRef {
    uint32_t voxel, brick;
};

inline std::vector<BrickRef> brick_entries(const std::vector<uint32_t>& map) {
    std::vector<BrickRef> out;
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v)
        if (bxc::is_brick(map[v])) out.push_back({v, map[v]});
    return out;
}

inline size_t count_entries(const std::vector<uint32_t>& map, uint32_t value) {
    return size_t(std::count(map.begin(), map.end(), value));
}

// One baked scene and everything read back from it.
struct Baked {
    TestScene scene;
    bxc::Scene world;
    std::unique_ptr<TestContext> context;
    std::vector<uint32_t> map, boxes, tree;
    std::vector<uint8_t> atlas;
    bx_update_stats stats{};
    uint32_t updates = 0;
    bxc::Grid grid;
    bxc::FieldView view() const {
        bxc::FieldView f;
        f.voxel_map = map.data();
        f.atlas = atlas.data();
        for (int k = 0; k < 3; ++k) f.atlas_bricks[k] = context->resources().atlas_bricks[k];
        f.grid = grid;
        return f;
    }
};

inline std::unique_ptr<Baked> bake_scene(const TestScene& s, const TestContextDesc& desc, uint32_t max_updates) {
    auto b = std::make_unique<Baked>();
    b->scene = s;
    b->world = world_scene(s);
    b->context = std::make_unique<TestContext>(desc);
    b->context->add_instance(world_xyz(s), s.idx);
    b->updates = b->context->bake(max_updates, &b->stats);
    b->map = b->context->voxel_map();
    b->atlas = b->context->atlas();
    b->boxes = b->context->brick_aabbs();
    b->tree = b->context->tree();
    b->grid = bxc::grid_from_info(b->context->info());
    return b;
}

inline std::map<std::string, std::unique_ptr<Baked>>& cache() {
    static std::map<std::string, std::unique_ptr<Baked>> c;
    return c;
}

// The scene baked once with ample budgets (one update), shared by the tests of one suite run.
inline const Baked& baked(const std::string& name) {
    auto& c = cache();
    auto it = c.find(name);
    if (it == c.end()) it = c.emplace(name, bake_scene(make_scene(name), passes_context_desc(), 1)).first;
    return *it->second;
}

inline std::vector<uint32_t> all_voxels() {
    std::vector<uint32_t> v(BX_CASCADE_VOXELS);
    for (uint32_t i = 0; i < BX_CASCADE_VOXELS; ++i) v[i] = i;
    return v;
}

class Passes : public ::testing::TestWithParam<std::string> {
protected:
    void TearDown() override {
        // The validation layer catches real bugs that lavapipe tolerates: none is allowed.
        EXPECT_EQ(gpu()->validation_messages(), 0u);
    }
};

// Squared exact distance (voxels^2) from p to the triangles binned to brick i (bins from bxc::bin_triangles).
inline double exact_distance2(const Baked& b, const bxc::VoxelTriangles& bins, size_t i, glm::dvec3 p) {
    double best2 = INFINITY;
    for (uint32_t t = bins.offsets[i]; t < bins.offsets[i + 1]; ++t) {
        uint32_t tri = bins.triangles[t];
        best2 = std::min(best2, bxc::point_triangle_distance2(p, b.scene.v[b.scene.idx[3 * tri]],
                                                              b.scene.v[b.scene.idx[3 * tri + 1]],
                                                              b.scene.v[b.scene.idx[3 * tri + 2]]));
    }
    return best2;
}

// tree: bottom = union of its 4^3 voxels' brick boxes, middle = union of its 4^3 bottom nodes,
// root = union of the middles; empty nodes are BX_AABB_EMPTY. Recomputed on the CPU, compared exactly.
// map is in logical order (bx_read_voxel_map); brick boxes are in brixels of the voxel's storage slot,
// (logical + voxel_offset) & 63, and the tree in logical brixels (brixel_shared.h).
inline void check_tree(const std::vector<uint32_t>& map, const std::vector<uint32_t>& boxes,
                       const std::vector<uint32_t>& tree, glm::uvec3 voxel_offset = glm::uvec3(0)) {
    std::vector<Box> bottom(BX_TREE_BOTTOM_RES * BX_TREE_BOTTOM_RES * BX_TREE_BOTTOM_RES), middle(64);
    Box root;
    // BX_TREE_UNBUILT_BIT: a node holds an unbuilt voxel (the tracer falls back to a coarser cascade there).
    std::vector<bool> bottom_unbuilt(bottom.size(), false), middle_unbuilt(64, false);
    bool root_unbuilt = false;
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v) {
        glm::uvec3 logical = voxel_coords(v);
        glm::uvec3 c = logical / 4u;
        if (map[v] == BX_VOXEL_UNBUILT) bottom_unbuilt[c.x + 16 * (c.y + 16 * c.z)] = true;
        if (!bxc::is_brick(map[v])) continue;
        glm::uvec3 slot = (logical + voxel_offset) & glm::uvec3(BX_CASCADE_RES - 1);
        Box b = unpack_box(boxes[2 * map[v]], boxes[2 * map[v] + 1]);
        if (!b.empty)
            for (int k = 0; k < 3; ++k) {
                int shift = 7 * (int(logical[k]) - int(slot[k]));
                b.lo[k] += shift;
                b.hi[k] += shift;
            }
        unite(bottom[c.x + 16 * (c.y + 16 * c.z)], b);
    }
    for (uint32_t n = 0; n < bottom.size(); ++n) {
        glm::uvec3 c(n % 16, (n / 16) % 16, n / 256);
        c /= 4u;
        unite(middle[c.x + 4 * (c.y + 4 * c.z)], bottom[n]);
        if (bottom_unbuilt[n]) middle_unbuilt[c.x + 4 * (c.y + 4 * c.z)] = true;
    }
    for (const auto& m : middle) unite(root, m);
    for (bool u : middle_unbuilt) root_unbuilt = root_unbuilt || u;
    auto unbuilt_bit = [&](uint32_t n) { return (tree[2 * n + 1] & BX_TREE_UNBUILT_BIT) != 0; };
    size_t bad_bottom = 0, bad_middle = 0, nonempty = 0;
    for (uint32_t n = 0; n < bottom.size(); ++n) {
        nonempty += bottom[n].empty ? 0 : 1;
        if (!same_box(bottom[n], unpack_box(tree[2 * n], tree[2 * n + 1]))) ++bad_bottom;
        if (unbuilt_bit(n) != bottom_unbuilt[n]) ++bad_bottom;
    }
    for (uint32_t m = 0; m < 64; ++m) {
        uint32_t n = BX_TREE_MIDDLE_BASE + m;
        if (!same_box(middle[m], unpack_box(tree[2 * n], tree[2 * n + 1]))) ++bad_middle;
        if (unbuilt_bit(n) != middle_unbuilt[m]) ++bad_middle;
    }
    EXPECT_EQ(unbuilt_bit(BX_TREE_ROOT), root_unbuilt) << "the root's unbuilt bit";
    EXPECT_EQ(bad_bottom, 0u) << "bottom nodes differ from the union of their bricks' boxes or their voxels' unbuilt state";
    EXPECT_EQ(bad_middle, 0u) << "middle nodes differ from the union of their bottom nodes";
    EXPECT_TRUE(same_box(root, unpack_box(tree[2 * BX_TREE_ROOT], tree[2 * BX_TREE_ROOT + 1])))
        << "root differs from the union of the middle nodes";
    EXPECT_GT(nonempty, 0u);
}

class PassesOther : public ::testing::Test {
protected:
    void TearDown() override { EXPECT_EQ(gpu()->validation_messages(), 0u); }
};

// Per voxel: the same classification (brick / EMPTY / UNBUILT) and, for bricks, the same 512 stored bytes.
// Atlas placement may differ between bakes; content may not.
inline void expect_same_content(const std::vector<uint32_t>& map_a, const bxc::FieldView& a,
                                const std::vector<uint32_t>& map_b, const bxc::FieldView& b, bool skip_unbuilt_in_a) {
    size_t class_diff = 0, content_diff = 0, compared = 0;
    uint32_t first = UINT32_MAX;
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v) {
        if (skip_unbuilt_in_a && map_a[v] == BX_VOXEL_UNBUILT) continue;
        bool ba = bxc::is_brick(map_a[v]), bb = bxc::is_brick(map_b[v]);
        if (ba != bb || (!ba && map_a[v] != map_b[v])) {
            if (!class_diff++) first = v;
            continue;
        }
        if (!ba) continue;
        ++compared;
        bool same = true;
        for (uint32_t k = 0; k < 8 && same; ++k)
            for (uint32_t j = 0; j < 8 && same; ++j)
                for (uint32_t i = 0; i < 8 && same; ++i)
                    same = a.texel(map_a[v], i, j, k) == b.texel(map_b[v], i, j, k);
        if (!same && !content_diff++) first = v;
    }
    EXPECT_GT(compared, 0u);
    EXPECT_EQ(class_diff, 0u) << "voxels classified differently, first " << first << " ("
                              << (first < map_a.size() ? map_a[first] : 0) << " vs "
                              << (first < map_b.size() ? map_b[first] : 0) << ")";
    EXPECT_EQ(content_diff, 0u) << "bricks with different content, first voxel " << first;
}

}  // namespace bxtest

#endif
