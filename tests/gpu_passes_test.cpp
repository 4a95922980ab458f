// gpu_passes_test.cpp - the GPU passes one by one, through their observable outputs (voxel map, atlas,
// brick boxes, tree, stats, trace), on small hand-built scenes checked against the same exact math on the
// CPU (bx_hlsl::bx_triangle_box_overlap through the conformance library's triangle_bins, double-precision
// point/triangle distances).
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
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/random.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/triangle_bins.h"
#include "gpu_test_support.h"

namespace {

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

double f64(int whole, int num) { return double(whole) + double(num) / 64.0; }

void add_box(TestScene& s, glm::dvec3 lo, glm::dvec3 hi) {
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

TestScene make_scene(const std::string& name) {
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
bxc::Scene world_scene(const TestScene& s) {
    bxc::Scene w;
    w.name = s.name;
    for (const auto& p : s.v) w.positions.push_back(glm::vec3(p * double(kVoxel) - 8.0));
    w.indices = s.idx;
    return w;
}
std::vector<float> world_xyz(const TestScene& s) {
    std::vector<float> out;
    for (const auto& p : s.v)
        for (int k = 0; k < 3; ++k) out.push_back(float(p[k] * double(kVoxel) - 8.0));
    return out;
}

// Expected side of voxel-space point p: +1 in front, -1 behind, 0 unknown (too close to call).
int expected_side(const TestScene& s, glm::dvec3 p) {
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

bxt::BenchDesc bench_desc() {
    bxt::BenchDesc d;
    d.voxel_size = kVoxel;
    d.max_triangles = 4096;
    d.max_references = 1u << 18;
    d.max_bricks = 8192;
    d.atlas_capacity = 8192;
    return d;
}

glm::uvec3 voxel_coords(uint32_t v) { return {v % kRes, (v / kRes) % kRes, v / (kRes * kRes)}; }

struct BrickRef {
    uint32_t voxel, brick;
};
std::vector<BrickRef> brick_entries(const std::vector<uint32_t>& map) {
    std::vector<BrickRef> out;
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v)
        if (bxc::is_brick(map[v])) out.push_back({v, map[v]});
    return out;
}
size_t count_entries(const std::vector<uint32_t>& map, uint32_t value) {
    return size_t(std::count(map.begin(), map.end(), value));
}

// One baked scene and everything read back from it.
struct Baked {
    TestScene scene;
    bxc::Scene world;
    std::unique_ptr<bxt::Bench> bench;
    std::vector<uint32_t> map, boxes, tree;
    std::vector<uint8_t> atlas;
    bx_update_stats stats{};
    uint32_t updates = 0;
    bxc::Grid grid;
    bxc::FieldView view() const {
        bxc::FieldView f;
        f.voxel_map = map.data();
        f.atlas = atlas.data();
        for (int k = 0; k < 3; ++k) f.atlas_bricks[k] = bench->resources().atlas_bricks[k];
        f.grid = grid;
        return f;
    }
};

std::unique_ptr<Baked> bake_scene(const TestScene& s, const bxt::BenchDesc& desc, uint32_t max_updates) {
    auto b = std::make_unique<Baked>();
    b->scene = s;
    b->world = world_scene(s);
    b->bench = std::make_unique<bxt::Bench>(desc);
    b->bench->add_instance(world_xyz(s), s.idx);
    b->updates = b->bench->bake(max_updates, &b->stats);
    b->map = b->bench->voxel_map();
    b->atlas = b->bench->atlas();
    b->boxes = b->bench->brick_aabbs();
    b->tree = b->bench->tree();
    b->grid = bxc::grid_from_info(b->bench->info());
    return b;
}

std::map<std::string, std::unique_ptr<Baked>>& cache() {
    static std::map<std::string, std::unique_ptr<Baked>> c;
    return c;
}
// The scene baked once with ample budgets (one update), shared by the tests of one suite run.
const Baked& baked(const std::string& name) {
    auto& c = cache();
    auto it = c.find(name);
    if (it == c.end()) it = c.emplace(name, bake_scene(make_scene(name), bench_desc(), 1)).first;
    return *it->second;
}

std::vector<uint32_t> all_voxels() {
    std::vector<uint32_t> v(BX_CASCADE_VOXELS);
    for (uint32_t i = 0; i < BX_CASCADE_VOXELS; ++i) v[i] = i;
    return v;
}

class Passes : public ::testing::TestWithParam<std::string> {
protected:
    void TearDown() override {
        // The validation layer catches real bugs that lavapipe tolerates: none is allowed.
        EXPECT_EQ(bxt::gpu()->validation_messages(), 0u);
    }
};

// voxelize + allocate: exactly the voxels whose own box a triangle touches get a brick (the CPU runs the
// same exact test on bit-identical voxel-space triangles); every other voxel is EMPTY, none UNBUILT.
TEST_P(Passes, VoxelizeAllocateBricksExactlyTheTouchedVoxels) {
    const Baked& b = baked(GetParam());
    ASSERT_EQ(b.updates, 1u) << "ample budgets: one update must build everything";
    EXPECT_EQ(b.grid.grid_min.x, -8.0f);
    EXPECT_EQ(b.grid.voxel_size, kVoxel);
    std::vector<uint32_t> touched = bxc::touched_voxels(b.world, b.grid);
    ASSERT_GT(touched.size(), 0u);
    std::vector<uint32_t> with_brick;
    for (const BrickRef& r : brick_entries(b.map)) with_brick.push_back(r.voxel);
    EXPECT_EQ(with_brick.size(), touched.size());
    std::vector<uint32_t> only_gpu, only_cpu;
    std::set_difference(with_brick.begin(), with_brick.end(), touched.begin(), touched.end(),
                        std::back_inserter(only_gpu));
    std::set_difference(touched.begin(), touched.end(), with_brick.begin(), with_brick.end(),
                        std::back_inserter(only_cpu));
    EXPECT_TRUE(only_gpu.empty()) << only_gpu.size() << " voxels have a brick but no triangle touches them, first "
                                  << (only_gpu.empty() ? 0 : only_gpu[0]);
    EXPECT_TRUE(only_cpu.empty()) << only_cpu.size() << " touched voxels have no brick, first "
                                  << (only_cpu.empty() ? 0 : only_cpu[0]);
    EXPECT_EQ(count_entries(b.map, BX_VOXEL_UNBUILT), 0u);
    EXPECT_EQ(count_entries(b.map, BX_VOXEL_EMPTY), BX_CASCADE_VOXELS - touched.size());
    EXPECT_EQ(count_entries(b.map, BX_INVALID_BRICK), 0u);
}

// stats: counters consistent with the voxel map and with the CPU's exact reference count; no brick id
// owned twice, every id inside the atlas.
TEST_P(Passes, StatsMatchVoxelMapAndBrickIdsAreUnique) {
    const Baked& b = baked(GetParam());
    std::vector<BrickRef> bricks = brick_entries(b.map);
    EXPECT_EQ(b.stats.bricks_in_use, bricks.size());
    EXPECT_EQ(b.stats.bricks_allocated - b.stats.bricks_freed, bricks.size())
        << "first update from an empty atlas: allocated - freed is what is in use";
    EXPECT_EQ(b.stats.bricks_freed, 0u) << "every touched voxel has a sample within sqrt(3)/2 brixel of the surface";
    EXPECT_EQ(b.stats.triangles, b.scene.idx.size() / 3);
    EXPECT_EQ(b.stats.references_deferred, 0u);
    EXPECT_EQ(b.stats.allocation_failures, 0u);
    EXPECT_EQ(b.stats.bad_triangles, 0u);
    // references: (triangle, voxel) pairs whose voxel box grown by one brixel the triangle touches.
    bxc::VoxelTriangles all = bxc::bin_triangles(b.world, b.grid, all_voxels(), BX_GATHER_GROW_VOXELS);
    EXPECT_EQ(b.stats.references, all.triangles.size());
    std::set<uint32_t> ids;
    for (const BrickRef& r : bricks) {
        EXPECT_LT(r.brick, b.bench->capacity()) << "voxel " << r.voxel;
        EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick << " owned twice (voxel " << r.voxel << ")";
    }
}

// Squared exact distance (voxels^2) from p to the triangles binned to brick i (bins from bxc::bin_triangles).
double exact_distance2(const Baked& b, const bxc::VoxelTriangles& bins, size_t i, glm::dvec3 p) {
    double best2 = INFINITY;
    for (uint32_t t = bins.offsets[i]; t < bins.offsets[i + 1]; ++t) {
        uint32_t tri = bins.triangles[t];
        best2 = std::min(best2, bxc::point_triangle_distance2(p, b.scene.v[b.scene.idx[3 * tri]],
                                                              b.scene.v[b.scene.idx[3 * tri + 1]],
                                                              b.scene.v[b.scene.idx[3 * tri + 2]]));
    }
    return best2;
}

// Every non-saturated sample whose exact distance to the triangles touching the brick's grown box is at
// most within_brixels holds that distance, and every such sample with a decided side has that side.
void expect_exact_samples(const Baked& b, double within_brixels) {
    bxc::FieldView f = b.view();
    std::vector<BrickRef> bricks = brick_entries(b.map);
    std::vector<uint32_t> voxels;
    for (const BrickRef& r : bricks) voxels.push_back(r.voxel);
    bxc::VoxelTriangles bins = bxc::bin_triangles(b.world, b.grid, voxels, BX_GATHER_GROW_VOXELS);
    // Half an R8 step (0.5/128 voxel = 7/256 brixel) plus 0.002 brixel slack: the emit pass computes in
    // float voxel coordinates (~1e-5 voxel) and its distance keys round to 1/16384 voxel (0.0002 brixel).
    const double tol = 7.0 / 256.0 + 0.002;
    size_t checked = 0, bad = 0, wrong_side = 0, sided = 0;
    double worst = 0;
    std::string first_bad, first_side;
    for (size_t i = 0; i < bricks.size(); ++i) {
        glm::uvec3 v = voxel_coords(bricks[i].voxel);
        for (uint32_t k = 0; k < 8; ++k)
            for (uint32_t j = 0; j < 8; ++j)
                for (uint32_t s = 0; s < 8; ++s) {
                    uint8_t code = f.texel(bricks[i].brick, s, j, k);
                    glm::dvec3 p = glm::dvec3(v) + glm::dvec3(s, j, k) / kCells;
                    double best2 = exact_distance2(b, bins, i, p);
                    if (std::sqrt(best2) * kCells > within_brixels) continue;
                    int side = expected_side(b.scene, p);
                    if (side != 0) {
                        ++sided;
                        bool front = code >= 128;
                        if (front != (side > 0)) {
                            if (!wrong_side++) first_side = "brick " + std::to_string(bricks[i].brick) + " voxel " +
                                                            std::to_string(bricks[i].voxel) + " sample " +
                                                            std::to_string(s) + "," + std::to_string(j) + "," +
                                                            std::to_string(k) + " code " + std::to_string(code);
                        }
                    }
                    if (bxc::is_saturated(code)) continue;
                    double err = std::fabs(std::fabs(double(BX_ATLAS_DECODE_VOXELS(code))) - std::sqrt(best2)) * kCells;
                    ++checked;
                    worst = std::max(worst, err);
                    if (err > tol && !bad++)
                        first_bad = "voxel " + std::to_string(bricks[i].voxel) + " sample " + std::to_string(s) + "," +
                                    std::to_string(j) + "," + std::to_string(k) + " code " + std::to_string(code) +
                                    " exact " + std::to_string(std::sqrt(best2) * kCells) + " brixels";
                }
    }
    std::printf("[ %s ] %zu bricks, %zu non-saturated samples, max error %.4f brixel, %zu sided samples\n",
                b.scene.name.c_str(), bricks.size(), checked, worst, sided);
    ASSERT_GT(checked, 0u);
    EXPECT_EQ(bad, 0u) << "samples off by more than " << tol << " brixel (max " << worst << "), first: " << first_bad;
    // Sides: codes 128..255 in front of the surface, 0..127 behind (exact: no sample lies within 1e-3
    // voxel of a face plane in these scenes, and each brick sees the triangles that decide the side).
    ASSERT_GT(sided, 0u);
    EXPECT_EQ(wrong_side, 0u) << "samples on the wrong side, first: " << first_side;
}

// emit + fill (the default: bricks of up to 32 references through emit_light, exact everywhere).
TEST_P(Passes, EmitFillExactDistancesAndSides) { expect_exact_samples(baked(GetParam()), INFINITY); }

// emit_sdf is exact within its band: exact_brick_max_triangles 0 sends every brick through emit_sdf, whose
// triangles each visit only the brixels their band walk (bx_band_walk) finds near both their box and their
// plane. Every sample within BX_EMIT_BAND = 2 brixels of the surface must still hold its exact distance and
// side (a walk that missed part of the band, e.g. one with too thin a slab, leaves larger distances there).
// The quad and the triangle are large tilted triangles, the boxes small axis-aligned ones.
TEST_P(Passes, EmitSdfIsExactWithinItsBand) {
    bxt::BenchDesc d = bench_desc();
    d.exact_brick_max_triangles = 0;
    std::unique_ptr<Baked> b = bake_scene(make_scene(GetParam()), d, 1);
    expect_exact_samples(*b, 2.0);
}

// brick_aabb: the box holds every sample within sqrt(3)/2 brixel of the surface and lies inside its voxel.
TEST_P(Passes, BrickBoxHoldsNearSurfaceSamplesInsideItsVoxel) {
    const Baked& b = baked(GetParam());
    std::vector<BrickRef> bricks = brick_entries(b.map);
    std::vector<uint32_t> voxels;
    for (const BrickRef& r : bricks) voxels.push_back(r.voxel);
    bxc::VoxelTriangles bins = bxc::bin_triangles(b.world, b.grid, voxels, BX_GATHER_GROW_VOXELS);
    const double near = std::sqrt(3.0) / 2.0;  // brixels: every surface point of a cell is this close to a corner
    size_t outside = 0, escaping = 0, empty = 0, near_samples = 0;
    for (size_t i = 0; i < bricks.size(); ++i) {
        glm::uvec3 v = voxel_coords(bricks[i].voxel);
        bxt::Box box = bxt::unpack_box(b.boxes[2 * bricks[i].brick], b.boxes[2 * bricks[i].brick + 1]);
        if (box.empty) {
            ++empty;
            continue;
        }
        for (int k = 0; k < 3; ++k)
            if (box.lo[k] < v[k] * 7 || box.hi[k] > v[k] * 7 + 7 || box.lo[k] > box.hi[k]) ++escaping;
        for (uint32_t k = 0; k < 8; ++k)
            for (uint32_t j = 0; j < 8; ++j)
                for (uint32_t s = 0; s < 8; ++s) {
                    glm::dvec3 p = glm::dvec3(v) + glm::dvec3(s, j, k) / kCells;
                    double best2 = exact_distance2(b, bins, i, p);
                    if (std::sqrt(best2) * kCells > near) continue;
                    ++near_samples;
                    uint32_t c[3] = {v.x * 7 + s, v.y * 7 + j, v.z * 7 + k};
                    for (int a = 0; a < 3; ++a)
                        if (c[a] < box.lo[a] || c[a] > box.hi[a]) {
                            ++outside;
                            break;
                        }
                }
    }
    ASSERT_GT(near_samples, 0u);
    EXPECT_EQ(empty, 0u) << "bricks in the voxel map with an empty box";
    EXPECT_EQ(escaping, 0u) << "box coordinates outside the brick's voxel [7v, 7v + 7]";
    EXPECT_EQ(outside, 0u) << "samples within sqrt(3)/2 brixel of the surface outside their brick's box";
}

// tree: bottom = union of its 4^3 voxels' brick boxes, middle = union of its 4^3 bottom nodes,
// root = union of the middles; empty nodes are BX_AABB_EMPTY. Recomputed on the CPU, compared exactly.
// map is in logical order (bx_read_voxel_map); brick boxes are in brixels of the voxel's storage slot,
// (logical + voxel_offset) & 63, and the tree in logical brixels (brixel_shared.h).
void check_tree(const std::vector<uint32_t>& map, const std::vector<uint32_t>& boxes, const std::vector<uint32_t>& tree,
                glm::uvec3 voxel_offset = glm::uvec3(0)) {
    std::vector<bxt::Box> bottom(BX_TREE_BOTTOM_RES * BX_TREE_BOTTOM_RES * BX_TREE_BOTTOM_RES), middle(64);
    bxt::Box root;
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v) {
        if (!bxc::is_brick(map[v])) continue;
        glm::uvec3 logical = voxel_coords(v);
        glm::uvec3 slot = (logical + voxel_offset) & glm::uvec3(BX_CASCADE_RES - 1);
        glm::uvec3 c = logical / 4u;
        bxt::Box b = bxt::unpack_box(boxes[2 * map[v]], boxes[2 * map[v] + 1]);
        if (!b.empty)
            for (int k = 0; k < 3; ++k) {
                int shift = 7 * (int(logical[k]) - int(slot[k]));
                b.lo[k] += shift;
                b.hi[k] += shift;
            }
        bxt::unite(bottom[c.x + 16 * (c.y + 16 * c.z)], b);
    }
    for (uint32_t n = 0; n < bottom.size(); ++n) {
        glm::uvec3 c(n % 16, (n / 16) % 16, n / 256);
        c /= 4u;
        bxt::unite(middle[c.x + 4 * (c.y + 4 * c.z)], bottom[n]);
    }
    for (const auto& m : middle) bxt::unite(root, m);
    size_t bad_bottom = 0, bad_middle = 0, nonempty = 0;
    for (uint32_t n = 0; n < bottom.size(); ++n) {
        nonempty += bottom[n].empty ? 0 : 1;
        if (!bxt::same_box(bottom[n], bxt::unpack_box(tree[2 * n], tree[2 * n + 1]))) ++bad_bottom;
    }
    for (uint32_t m = 0; m < 64; ++m) {
        uint32_t n = BX_TREE_MIDDLE_BASE + m;
        if (!bxt::same_box(middle[m], bxt::unpack_box(tree[2 * n], tree[2 * n + 1]))) ++bad_middle;
    }
    EXPECT_EQ(bad_bottom, 0u) << "bottom nodes differ from the union of their bricks' boxes";
    EXPECT_EQ(bad_middle, 0u) << "middle nodes differ from the union of their bottom nodes";
    EXPECT_TRUE(bxt::same_box(root, bxt::unpack_box(tree[2 * BX_TREE_ROOT], tree[2 * BX_TREE_ROOT + 1])))
        << "root differs from the union of the middle nodes";
    EXPECT_GT(nonempty, 0u);
}

TEST_P(Passes, TreeNodesAreUnionsOfTheirChildren) {
    const Baked& b = baked(GetParam());
    check_tree(b.map, b.boxes, b.tree);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Passes, ::testing::Values("quad", "triangle", "boxes"));

class PassesOther : public ::testing::Test {
protected:
    void TearDown() override { EXPECT_EQ(bxt::gpu()->validation_messages(), 0u); }
};

// A procedural scene (triangles may touch voxel faces; only self-consistency is checked): stats agree with
// the voxel map, brick ids unique and in range, the tree is the union of the brick boxes.
TEST_F(PassesOther, SpheresStatsAndTreeConsistent) {
    bxc::Scene scene = bxc::make_procedural("spheres");
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    std::vector<uint32_t> touched = bxc::touched_voxels(scene, fit.grid);
    bxt::BenchDesc d;
    for (int k = 0; k < 3; ++k) d.center[k] = fit.center[k];
    d.voxel_size = fit.voxel_size;
    d.max_triangles = uint32_t(scene.triangle_count());
    d.max_references = 1u << 20;
    d.max_bricks = uint32_t(2 * touched.size() + 256);
    d.atlas_capacity = uint32_t(2 * touched.size() + 256);
    bxt::Bench bench(d);
    std::vector<float> xyz;
    for (const auto& p : scene.positions) xyz.insert(xyz.end(), {p.x, p.y, p.z});
    bench.add_instance(xyz, scene.indices);
    bx_update_stats s{};
    ASSERT_EQ(bench.bake(1, &s), 1u);
    std::vector<uint32_t> map = bench.voxel_map();
    std::vector<BrickRef> bricks = brick_entries(map);
    EXPECT_EQ(s.bricks_in_use, bricks.size());
    EXPECT_EQ(s.bricks_allocated - s.bricks_freed, bricks.size());
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u);
    // Within a few voxels of the CPU's count: faces exactly on voxel faces may round either way.
    EXPECT_NEAR(double(bricks.size()), double(touched.size()), 0.02 * double(touched.size()));
    std::set<uint32_t> ids;
    size_t dup = 0, out = 0;
    for (const BrickRef& r : bricks) {
        if (r.brick >= d.atlas_capacity) ++out;
        if (!ids.insert(r.brick).second) ++dup;
    }
    EXPECT_EQ(dup, 0u) << "double-owned bricks";
    EXPECT_EQ(out, 0u) << "brick ids beyond the atlas";
    check_tree(map, bench.brick_aabbs(), bench.tree());
}

// Per voxel: the same classification (brick / EMPTY / UNBUILT) and, for bricks, the same 512 stored bytes.
// Atlas placement may differ between bakes; content may not.
void expect_same_content(const std::vector<uint32_t>& map_a, const bxc::FieldView& a, const std::vector<uint32_t>& map_b,
                         const bxc::FieldView& b, bool skip_unbuilt_in_a) {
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

// emit_sdf (the heavy bricks) must not depend on the order the voxelizer wrote a brick's references in:
// the same triangles in reverse order (so the scatter's atomics hand out other positions) give the same
// bricks, brixel for brixel. exact_brick_max_triangles 0 sends every brick through emit_sdf, and the
// spheres' shared edges and vertices give many equidistant triangles, the ties a careless tie-break
// would resolve by order.
TEST_F(PassesOther, HeavyBricksDoNotDependOnTheOrderOfTheirTriangles) {
    bxc::Scene scene = bxc::make_procedural("spheres");
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    bxt::BenchDesc d;
    for (int k = 0; k < 3; ++k) d.center[k] = fit.center[k];
    d.voxel_size = fit.voxel_size;
    d.max_triangles = uint32_t(scene.triangle_count());
    d.max_bricks = 16384;
    d.atlas_capacity = 16384;
    d.exact_brick_max_triangles = 0;
    std::vector<float> xyz;
    for (const auto& p : scene.positions) xyz.insert(xyz.end(), {p.x, p.y, p.z});
    std::vector<uint32_t> reversed;
    for (size_t t = scene.triangle_count(); t-- > 0;)
        reversed.insert(reversed.end(), {scene.indices[3 * t], scene.indices[3 * t + 1], scene.indices[3 * t + 2]});
    bxt::Bench forward(d), backward(d);
    forward.add_instance(xyz, scene.indices);
    backward.add_instance(xyz, reversed);
    forward.bake(1);
    backward.bake(1);
    std::vector<uint32_t> map_f = forward.voxel_map(), map_b = backward.voxel_map();
    std::vector<uint8_t> atlas_f = forward.atlas(), atlas_b = backward.atlas();
    EXPECT_GT(brick_entries(map_f).size(), 5000u);
    expect_same_content(map_f, forward.view(map_f, atlas_f), map_b, backward.view(map_b, atlas_b), false);
}

// Budgets: a brick budget below the scene's brick count defers work; later updates (stats read in between,
// see bx_update) finish the bake, with the same result per voxel as one update with an ample budget.
TEST_F(PassesOther, BrickBudgetDefersAndLaterUpdatesFinish) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    size_t total = brick_entries(ref.map).size();
    ASSERT_GT(total, 600u);
    bxt::BenchDesc d = bench_desc();
    d.max_bricks = 256;
    bxt::Bench bench(d);
    bench.add_instance(world_xyz(s), s.idx);
    bx_update_stats first = bench.update();
    std::vector<uint32_t> map1 = bench.voxel_map();
    EXPECT_GT(first.allocation_failures, 0u);
    EXPECT_EQ(first.references_deferred, 0u);
    EXPECT_LE(brick_entries(map1).size(), 256u);
    EXPECT_EQ(first.bricks_in_use, brick_entries(map1).size());
    // Every voxel over the budget stays UNBUILT and is counted once.
    EXPECT_EQ(count_entries(map1, BX_VOXEL_UNBUILT), first.allocation_failures);
    EXPECT_EQ(count_entries(map1, BX_VOXEL_UNBUILT) + brick_entries(map1).size(), total);
    uint32_t updates = 1;
    bx_update_stats last = first;
    const uint32_t limit = uint32_t((total + 255) / 256) + 2;
    while ((last.allocation_failures || last.references_deferred) && updates < limit) {
        last = bench.update();
        ++updates;
    }
    EXPECT_EQ(last.allocation_failures, 0u) << "still deferred after " << updates << " updates";
    EXPECT_LE(updates, uint32_t((total + 255) / 256) + 1);
    std::vector<uint32_t> map = bench.voxel_map();
    std::vector<uint8_t> atlas = bench.atlas();
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u);
    EXPECT_EQ(last.bricks_in_use, total);
    std::set<uint32_t> ids;
    for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
    expect_same_content(map, bench.view(map, atlas), ref.map, ref.view(), false);
    check_tree(map, bench.brick_aabbs(), bench.tree());
}

// A too-small atlas: allocation failures are reported, the bricks that were built are valid, unique and
// correct, the rest stays UNBUILT; another update changes nothing.
TEST_F(PassesOther, TooSmallAtlasFailsCleanly) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    size_t total = brick_entries(ref.map).size();
    bxt::BenchDesc d = bench_desc();
    d.atlas_capacity = uint32_t(total / 3);
    bxt::Bench bench(d);
    bench.add_instance(world_xyz(s), s.idx);
    bx_update_stats st = bench.update();
    std::vector<uint32_t> map = bench.voxel_map();
    std::vector<uint8_t> atlas = bench.atlas();
    std::vector<BrickRef> bricks = brick_entries(map);
    EXPECT_GT(st.allocation_failures, 0u);
    EXPECT_EQ(bricks.size(), d.atlas_capacity) << "the atlas fills up completely";
    EXPECT_EQ(st.bricks_in_use, bricks.size());
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), st.allocation_failures);
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT) + bricks.size(), total);
    std::set<uint32_t> ids;
    for (const BrickRef& r : bricks) {
        EXPECT_LT(r.brick, d.atlas_capacity);
        EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick << " owned twice";
    }
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v)
        if (map[v] == BX_VOXEL_UNBUILT) {
            EXPECT_TRUE(bxc::is_brick(ref.map[v])) << "voxel " << v << " has no surface";
        }
    expect_same_content(map, bench.view(map, atlas), ref.map, ref.view(), true);
    check_tree(map, bench.brick_aabbs(), bench.tree());
    // The atlas is still full: the next update retries, fails the same way and corrupts nothing.
    bx_update_stats again = bench.update();
    EXPECT_EQ(again.allocation_failures, st.allocation_failures);
    EXPECT_EQ(bench.voxel_map(), map);
    EXPECT_EQ(bench.atlas(), atlas);
}

// Deferred work is resumed without any readback: updates that never read the stats finish a bake over
// budget (the gate pass keeps the build's indirect arguments while the previous update left work), and
// once nothing is left the gate closes: the build voxelizes no triangle and changes nothing.
TEST_F(PassesOther, PendingWorkIsDecidedOnTheGpuWithoutReadback) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    size_t total = brick_entries(ref.map).size();
    bxt::BenchDesc d = bench_desc();
    d.max_bricks = 256;
    bxt::Bench bench(d);
    bench.add_instance(world_xyz(s), s.idx);
    const uint32_t updates = uint32_t((total + 255) / 256) + 1;
    for (uint32_t u = 0; u < updates; ++u) bench.update_no_stats();
    std::vector<uint32_t> map = bench.voxel_map();
    std::vector<uint8_t> atlas = bench.atlas();
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u) << "unfinished after " << updates << " updates";
    expect_same_content(map, bench.view(map, atlas), ref.map, ref.view(), false);
    bench.update_no_stats();  // the previous update left nothing: the gate closes
    bx_update_stats st = bench.stats();
    EXPECT_EQ(st.triangles, 0u) << "a closed gate voxelizes nothing";
    EXPECT_EQ(st.bricks_allocated, 0u);
    EXPECT_EQ(st.bricks_in_use, total);
    EXPECT_EQ(bench.voxel_map(), map);
    EXPECT_EQ(bench.atlas(), atlas);
}

// Dynamic instances last one update and are merged with the static ones: a cascade holding both shows,
// after each update, exactly the field of a fresh bake of the static instance plus the dynamic instance
// where it is now; when the dynamic instance is not re-created, the next update shows the static one only.
TEST_F(PassesOther, DynamicInstanceMovesAndExpires) {
    TestScene s = make_scene("boxes");
    TestScene t = make_scene("triangle");
    const Baked& ref_static = baked("boxes");
    bxt::BenchDesc d = bench_desc();
    d.cascade_flags = BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC;
    bxt::Bench bench(d);
    bench.add_instance(world_xyz(s), s.idx);
    bench.bake(4);
    for (int frame = 0; frame < 3; ++frame) {
        const double step = 2.5 * frame * kVoxel;  // the dynamic triangle moves 2.5 voxels per frame
        const double move[12] = {1, 0, 0, step, 0, 1, 0, 0.5 * step, 0, 0, 1, 0};
        bx_instance_id dyn = bench.add_instance(world_xyz(t), t.idx, move, 0, BX_INSTANCE_DYNAMIC);
        bench.update();
        EXPECT_EQ(bx_instance_destroy(bench.ctx(), dyn), BX_ERROR_UNKNOWN_ID) << "a dynamic instance lasts one update";
        std::vector<uint32_t> map = bench.voxel_map();
        std::vector<uint8_t> atlas = bench.atlas();
        bxt::Bench ref(bench_desc());
        ref.add_instance(world_xyz(s), s.idx);
        ref.add_instance(world_xyz(t), t.idx, move);
        ref.bake(4);
        std::vector<uint32_t> ref_map = ref.voxel_map();
        std::vector<uint8_t> ref_atlas = ref.atlas();
        SCOPED_TRACE("frame " + std::to_string(frame));
        expect_same_content(map, bench.view(map, atlas), ref_map, ref.view(ref_map, ref_atlas), false);
        bx_update_stats st = bench.stats();
        EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
    }
    bench.update();  // no dynamic instance this time
    std::vector<uint32_t> map = bench.voxel_map();
    std::vector<uint8_t> atlas = bench.atlas();
    expect_same_content(map, bench.view(map, atlas), ref_static.map, ref_static.view(), false);
    check_tree(map, bench.brick_aabbs(), bench.tree());
}

// A cascade that holds static instances only ignores dynamic ones (and the other way round).
TEST_F(PassesOther, CascadesHoldOnlyTheirKindOfInstance) {
    TestScene s = make_scene("boxes");
    const Baked& ref_static = baked("boxes");
    bxt::BenchDesc d = bench_desc();
    bxt::Bench static_only(d);
    static_only.add_instance(world_xyz(s), s.idx);
    static_only.add_instance(world_xyz(s), s.idx, nullptr, 0, BX_INSTANCE_DYNAMIC);
    static_only.bake(4);
    std::vector<uint32_t> map = static_only.voxel_map();
    std::vector<uint8_t> atlas = static_only.atlas();
    expect_same_content(map, static_only.view(map, atlas), ref_static.map, ref_static.view(), false);
    d.cascade_flags = BX_CASCADE_DYNAMIC;
    bxt::Bench dynamic_only(d);
    dynamic_only.add_instance(world_xyz(s), s.idx);
    dynamic_only.bake(4);
    EXPECT_TRUE(brick_entries(dynamic_only.voxel_map()).empty()) << "a dynamic-only cascade ignores static instances";
}

// Large triangles: a triangle far larger than the grid (a tilted plane through it) keeps every reference
// the CPU's exact test finds. The voxelizer's loop over the candidate box once skipped iterations on
// lavapipe for such triangles (see voxelize.hlsli); this counts them exactly.
TEST_F(PassesOther, LargeTrianglesKeepEveryReference) {
    const std::vector<float> xyz = {0.9f, -30, -30, 2.1f, 30, -30, 1.7f, 30, 30, 1.1f, -30, 30,
                                    -30, -30, 2.0f, 30, -30, 3.5f, 30, 30, 2.9f, -30, 30, 1.4f};
    const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
    bxt::BenchDesc d = bench_desc();
    d.max_bricks = 16384;
    d.atlas_capacity = 16384;
    bxt::Bench bench(d);
    bench.add_instance(xyz, idx);
    bx_update_stats st;
    bench.bake(4, &st);
    bxc::Scene world;
    for (size_t i = 0; i < xyz.size(); i += 3) world.positions.push_back(glm::vec3(xyz[i], xyz[i + 1], xyz[i + 2]));
    world.indices = idx;
    bx_cascade_info info = bench.info();
    bxc::Grid grid;
    grid.grid_min = glm::vec3(info.grid_min.x, info.grid_min.y, info.grid_min.z);
    grid.voxel_size = info.voxel_size;
    bxc::VoxelTriangles all = bxc::bin_triangles(world, grid, all_voxels(), BX_GATHER_GROW_VOXELS);
    EXPECT_GT(all.triangles.size(), 10000u);
    EXPECT_EQ(st.references, all.triangles.size()) << "(triangle, voxel) references lost or invented";
    EXPECT_EQ(brick_entries(bench.voxel_map()).size(), bxc::touched_voxels(world, grid).size());
}

// A 20 x 20 grid of rays from -x across the middle 80% of each box's face of the "boxes" scene (voxel ->
// world), nearly parallel to x.
std::vector<bx_ray> box_face_rays(const TestScene& s) {
    std::vector<bx_ray> rays;
    for (const auto& box : s.boxes) {
        glm::dvec3 lo = box.first * double(kVoxel) - 8.0, hi = box.second * double(kVoxel) - 8.0;
        for (int k = 0; k < 400; ++k) {
            bx_ray r{};
            r.origin = {-7.9f, float(lo.y + (hi.y - lo.y) * (0.1 + 0.8 * (0.5 + k % 20) / 20)),
                        float(lo.z + (hi.z - lo.z) * (0.1 + 0.8 * (0.5 + k / 20) / 20))};
            r.direction = {1.0f, 0.002f * ((k % 7) - 3), 0.002f * ((k % 5) - 2)};
            r.t_max = 16.0f;
            rays.push_back(r);
        }
    }
    return rays;
}

// Scene s in two nested cascades (voxels of 0.25 and 0.5 world units), nothing updated yet.
std::unique_ptr<bxt::Bench> two_cascade_bench(const TestScene& s) {
    bxt::BenchDesc d = bench_desc();
    d.cascade_count = 2;
    auto bench = std::make_unique<bxt::Bench>(d);
    bench->add_instance(world_xyz(s), s.idx);
    return bench;
}

// Time slicing: a cascade left out of an update keeps its voxels unbuilt, and tracing falls back to the
// next coarser cascade over them (nested cascades of 0.25 and 0.5 world units). Rays then hit where the
// coarse cascade says (within 2 coarse brixels of the fine result, the conformance tolerance); once the
// fine cascade is updated, the hits come from it.
TEST_F(PassesOther, LeftOutCascadesFallBackToCoarserOnes) {
    TestScene s = make_scene("boxes");
    std::unique_ptr<bxt::Bench> two = two_cascade_bench(s);
    bxt::Bench& bench = *two;
    // No ray passes within 2 coarse brixels of an edge (where the coarse field cannot promise a hit).
    std::vector<bx_ray> rays = box_face_rays(s);
    bench.update_mask(2u);  // the coarse cascade only
    std::vector<uint32_t> fine = bench.voxel_map();
    EXPECT_EQ(count_entries(fine, BX_VOXEL_UNBUILT), BX_CASCADE_VOXELS) << "the fine cascade was left out";
    std::vector<bx_hit> coarse_hits = bench.trace(rays);
    bench.update_mask(1u);  // now the fine one
    std::vector<bx_hit> fine_hits = bench.trace(rays);
    size_t hits = 0, from_fine = 0;
    for (size_t k = 0; k < rays.size(); ++k) {
        EXPECT_EQ(coarse_hits[k].t >= 0, fine_hits[k].t >= 0) << "ray " << k;
        if (coarse_hits[k].t < 0 || fine_hits[k].t < 0) continue;
        ++hits;
        EXPECT_EQ(coarse_hits[k].cascade, 1u) << "ray " << k << ": only the coarse cascade was built";
        from_fine += fine_hits[k].cascade == 0u;
        EXPECT_NEAR(coarse_hits[k].t, fine_hits[k].t, 2.0 * 2 * kVoxel / 7) << "ray " << k;  // 2 coarse brixels
    }
    EXPECT_GT(hits, 100u);
    EXPECT_EQ(from_fine, hits) << "inside the fine cascade the fine field answers";
}

// The wavefront trace (bx_trace with a scratch buffer) stops rays between two bricks and resumes them in
// later passes; it must give the one-pass trace's hits bit for bit (t, normal, brick, cascade and step
// count). Cases: two nested cascades with the fine one unbuilt (walks that hand spans to the coarse one)
// and built; step limits that end rays inside a pass (17, 40) and none (1024); rays across the boxes and
// random rays through the grid.
TEST_F(PassesOther, WavefrontTraceGivesTheOnePassHitsBitForBit) {
    TestScene s = make_scene("boxes");
    std::unique_ptr<bxt::Bench> two = two_cascade_bench(s);
    bxt::Bench& bench = *two;
    std::vector<bx_ray> rays = box_face_rays(s);
    bxc::Rng rng(7);
    for (int k = 0; k < 3000; ++k) {
        glm::dvec3 dir(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        if (glm::length(dir) < 0.1) continue;
        dir = glm::normalize(dir);
        bx_ray r{};
        r.origin = {float(rng.uniform(-7.5, 7.5)), float(rng.uniform(-7.5, 7.5)), float(rng.uniform(-7.5, 7.5))};
        r.direction = {float(dir.x), float(dir.y), float(dir.z)};
        r.t_min = float(rng.uniform(0.0, 0.5));
        r.t_max = 30.0f;
        rays.push_back(r);
    }
    auto same = [](const bx_hit& a, const bx_hit& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    for (int phase = 0; phase < 2; ++phase) {
        bench.update_mask(phase == 0 ? 2u : 1u);  // the coarse cascade only, then the fine one too
        for (uint32_t max_iterations : {1024u, 40u, 17u}) {
            SCOPED_TRACE("phase " + std::to_string(phase) + ", max_iterations " + std::to_string(max_iterations));
            std::vector<bx_hit> one = bench.trace(rays, max_iterations, false);
            std::vector<bx_hit> wave = bench.trace(rays, max_iterations, true);
            size_t differ = 0, hits = 0, third_pass = 0;
            for (size_t k = 0; k < rays.size(); ++k) {
                if (!same(one[k], wave[k]) && ++differ <= 5)
                    ADD_FAILURE() << "ray " << k << ": one pass t " << one[k].t << " brick " << one[k].brick << " cascade "
                                  << one[k].cascade << " steps " << one[k].iterations << ", wavefront t " << wave[k].t
                                  << " brick " << wave[k].brick << " cascade " << wave[k].cascade << " steps "
                                  << wave[k].iterations;
                hits += one[k].t >= 0.0f;
                third_pass += one[k].iterations > 2 * BX_TRACE_WAVEFRONT_TRIPS;
            }
            EXPECT_EQ(differ, 0u);
            if (max_iterations == 1024u) {
                EXPECT_GT(hits, 900u);  // 928 in phase 0, 930 in phase 1
            }
            // The walks over the unbuilt fine cascade are long (up to 174 steps): 2042 rays take more
            // than 48 steps, so they are stopped twice and finish in the third pass.
            if (phase == 0 && max_iterations >= 40u) {
                EXPECT_GT(third_pass, 100u) << "rays that reach the third pass";
            }
        }
    }
}

// Scrolling: moving the centre moves the grid by whole voxels; storage scrolls toroidally and only the
// slabs that enter the grid are rebuilt. After every move the cascade holds, per logical voxel, the same
// bricks as a fresh context created at the first centre and moved there in one jump (same frame), and
// traces like a context created at the new centre directly (other frame: within 0.1 brixel, float
// rounding of the frame). Moves: one voxel along each axis both ways, a diagonal move, a teleport away
// (the scene leaves the grid) and one back.
TEST_F(PassesOther, ScrollingMatchesAFreshBakeAtTheNewCentre) {
    TestScene s = make_scene("boxes");
    const std::vector<float> xyz = world_xyz(s);
    // Two large tilted planes (world units; the grid spans 16 x 16 x 16 around the centre) reach past every
    // face of the grid, so every slab that scrolls in or out holds surface; tilted, so no two voxels hold
    // the same brick (a brick left over from the slab that scrolled out cannot pass for the new one).
    auto zp = [](float x, float y) { return 2.3f + 0.05f * x + 0.03f * y; };
    auto xp = [](float y, float z) { return 1.3f + 0.04f * y + 0.02f * z; };
    const std::vector<float> planes = {-30, -30, zp(-30, -30), 30, -30, zp(30, -30), 30, 30, zp(30, 30),
                                       -30, 30, zp(-30, 30), xp(-30, -30), -30, -30, xp(30, -30), 30, -30,
                                       xp(30, 30), 30, 30, xp(-30, 30), -30, 30};
    const std::vector<uint32_t> plane_idx = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
    bxt::BenchDesc big = bench_desc();  // the planes need ~8300 bricks
    big.max_bricks = 16384;
    big.atlas_capacity = 16384;
    bxt::Bench bench(big);
    bench.add_instance(xyz, s.idx);
    bench.add_instance(planes, plane_idx);
    bench.bake(4);
    const int moves[][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                            {5, -3, 2}, {100, 0, 0}, {-100, 0, 0}};
    int at[3] = {0, 0, 0};  // grid position in voxels from the first centre
    for (const auto& m : moves) {
        for (int i = 0; i < 3; ++i) at[i] += m[i];
        SCOPED_TRACE("grid moved to (" + std::to_string(at[0]) + ", " + std::to_string(at[1]) + ", " +
                     std::to_string(at[2]) + ") voxels");
        const float center[3] = {at[0] * kVoxel, at[1] * kVoxel, at[2] * kVoxel};
        ASSERT_EQ(bx_set_center(bench.ctx(), center), BX_OK);
        bx_update_stats st = bench.update();
        EXPECT_EQ(st.allocation_failures, 0u);
        std::vector<uint32_t> map = bench.voxel_map();
        std::vector<uint8_t> atlas = bench.atlas();
        EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
        std::set<uint32_t> ids;
        for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
        bxt::Bench jump(big);  // created at the first centre, moved in one jump before its bake
        ASSERT_EQ(bx_set_center(jump.ctx(), center), BX_OK);
        jump.add_instance(xyz, s.idx);
        jump.add_instance(planes, plane_idx);
        jump.bake(4);
        std::vector<uint32_t> jmap = jump.voxel_map();
        std::vector<uint8_t> jatlas = jump.atlas();
        expect_same_content(map, bench.view(map, atlas), jmap, jump.view(jmap, jatlas), false);
        bx_cascade_info info = bench.info();
        if (!brick_entries(map).empty())
            check_tree(map, bench.brick_aabbs(), bench.tree(),
                       glm::uvec3(info.voxel_offset.x, info.voxel_offset.y, info.voxel_offset.z));
        // Trace against a context baked at the new centre in its own frame.
        bxt::BenchDesc d = big;
        for (int i = 0; i < 3; ++i) d.center[i] = center[i];
        bxt::Bench direct(d);
        direct.add_instance(xyz, s.idx);
        direct.add_instance(planes, plane_idx);
        direct.bake(4);
        std::vector<bx_ray> rays;
        for (int k = 0; k < 400; ++k) {  // rays across the grid, seeded by k
            bx_ray r{};
            r.origin = {center[0] - 7.5f, center[1] + 0.037f * (k % 20) - 0.4f, center[2] + 0.041f * (k / 20) - 0.4f};
            r.direction = {1.0f, 0.05f * ((k % 7) - 3), 0.04f * ((k % 5) - 2)};
            r.t_min = 0;
            r.t_max = 15.0f;
            rays.push_back(r);
        }
        std::vector<bx_hit> a = bench.trace(rays), b = direct.trace(rays);
        size_t both = 0, differ = 0;
        for (size_t k = 0; k < rays.size(); ++k) {
            if ((a[k].t >= 0) != (b[k].t >= 0)) ++differ;
            if (a[k].t >= 0 && b[k].t >= 0) {
                ++both;
                EXPECT_NEAR(a[k].t, b[k].t, 0.1 * kVoxel / 7) << "ray " << k;  // 0.1 brixel
            }
        }
        EXPECT_EQ(differ, 0u) << "rays that hit in one context and miss in the other";
        if (at[0] < 50) {  // not after the teleport away
            EXPECT_GT(both, 50u) << "rays that hit the boxes in both";
        }
    }
}

// Static caching with invalidation ("a cat without a head"): creating an instance on a built cascade
// rebuilds only the voxels its AABB touches, from all instances; deleting it rebuilds them again. Either
// way the result equals a fresh bake of the same instances, voxel by voxel (placement may differ), and
// no brick leaks or is owned twice. The second instance is the first one moved by (3.5, 2.25, 1.75)
// voxels, so the two overlap partly (their grown boxes share voxels) and far voxels stay cached.
TEST_F(PassesOther, CreateAndDeleteInvalidateOnlyWhatTheyTouch) {
    TestScene s = make_scene("boxes");
    const Baked& ref_a = baked("boxes");
    const double shift[12] = {1, 0, 0, 3.5 * kVoxel, 0, 1, 0, 2.25 * kVoxel, 0, 0, 1, 1.75 * kVoxel};
    // Reference: a fresh context that sees both instances before its first update.
    bxt::Bench ref_ab(bench_desc());
    ref_ab.add_instance(world_xyz(s), s.idx);
    ref_ab.add_instance(world_xyz(s), s.idx, shift);
    ref_ab.bake(4);
    std::vector<uint32_t> map_ab = ref_ab.voxel_map();
    std::vector<uint8_t> atlas_ab = ref_ab.atlas();

    bxt::Bench bench(bench_desc());
    bench.add_instance(world_xyz(s), s.idx);
    bench.bake(4);
    size_t bricks_a = brick_entries(bench.voxel_map()).size();
    bx_instance_id b = bench.add_instance(world_xyz(s), s.idx, shift);
    bx_update_stats st = bench.update();
    std::vector<uint32_t> map = bench.voxel_map();
    std::vector<uint8_t> atlas = bench.atlas();
    EXPECT_GT(st.bricks_invalidated, 0u) << "voxels under the new instance were rebuilt";
    EXPECT_LT(st.bricks_invalidated, bricks_a) << "voxels far from it stayed cached";
    EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
    std::set<uint32_t> ids;
    for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
    expect_same_content(map, bench.view(map, atlas), map_ab, ref_ab.view(map_ab, atlas_ab), false);
    check_tree(map, bench.brick_aabbs(), bench.tree());

    ASSERT_EQ(bx_instance_destroy(bench.ctx(), b), BX_OK);
    EXPECT_EQ(bx_instance_destroy(bench.ctx(), b), BX_ERROR_UNKNOWN_ID) << "deleted twice";
    st = bench.update();
    map = bench.voxel_map();
    atlas = bench.atlas();
    EXPECT_GT(st.bricks_invalidated, 0u);
    EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
    expect_same_content(map, bench.view(map, atlas), ref_a.map, ref_a.view(), false);
    check_tree(map, bench.brick_aabbs(), bench.tree());
}

// Atlas exhausted, then freed: with two instances and an atlas too small for both, the update reports
// allocation failures and leaves voxels unbuilt; deleting one instance frees its bricks, and the next
// updates finish the other, ending with exactly a fresh bake of it, no leaked or double-owned brick.
TEST_F(PassesOther, AtlasExhaustedThenFreedFinishesTheBake) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    size_t total = brick_entries(ref.map).size();
    const double shift[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 5.0 * kVoxel};  // a copy 5 voxels up
    bxt::BenchDesc d = bench_desc();
    d.atlas_capacity = uint32_t(total + total / 2);  // room for one copy and a half
    bxt::Bench bench(d);
    bench.add_instance(world_xyz(s), s.idx);
    bx_instance_id copy = bench.add_instance(world_xyz(s), s.idx, shift);
    bx_update_stats st = bench.update();
    EXPECT_GT(st.allocation_failures, 0u) << "the atlas is exhausted";
    EXPECT_EQ(st.bricks_in_use, d.atlas_capacity);
    ASSERT_EQ(bx_instance_destroy(bench.ctx(), copy), BX_OK);
    bench.bake(4, &st);
    std::vector<uint32_t> map = bench.voxel_map();
    std::vector<uint8_t> atlas = bench.atlas();
    EXPECT_EQ(st.allocation_failures, 0u);
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u);
    EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
    std::set<uint32_t> ids;
    for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
    expect_same_content(map, bench.view(map, atlas), ref.map, ref.view(), false);
}

// Caching: an update without changes leaves everything bit-identical; destroying the instance and updating
// empties the cascade.
TEST_F(PassesOther, UnchangedUpdateKeepsEverythingAndDestroyEmpties) {
    TestScene s = make_scene("triangle");
    bxt::Bench bench(bench_desc());
    bx_instance_id id = bench.add_instance(world_xyz(s), s.idx);
    bx_update_stats st = bench.update();
    ASSERT_EQ(st.allocation_failures, 0u);
    std::vector<uint32_t> map = bench.voxel_map(), boxes = bench.brick_aabbs(), tree = bench.tree();
    std::vector<uint8_t> atlas = bench.atlas();
    ASSERT_GT(brick_entries(map).size(), 0u);
    bx_update_stats st2 = bench.update();
    EXPECT_EQ(bench.voxel_map(), map);
    EXPECT_EQ(bench.atlas(), atlas);
    EXPECT_EQ(bench.brick_aabbs(), boxes);
    EXPECT_EQ(bench.tree(), tree);
    EXPECT_EQ(st2.bricks_in_use, st.bricks_in_use);
    EXPECT_EQ(st2.bricks_allocated, 0u) << "nothing was left to build";
    ASSERT_EQ(bx_instance_destroy(bench.ctx(), id), BX_OK);
    bx_update_stats st3 = bench.update();
    std::vector<uint32_t> empty_map = bench.voxel_map();
    EXPECT_EQ(count_entries(empty_map, BX_VOXEL_EMPTY), size_t(BX_CASCADE_VOXELS));
    EXPECT_EQ(st3.bricks_in_use, 0u);
    std::vector<uint32_t> t = bench.tree();
    EXPECT_EQ(t[2 * BX_TREE_ROOT], BX_AABB_EMPTY);
}

}  // namespace

int main(int argc, char** argv) {
    return bxt::run_gpu_tests(argc, argv, [] { cache().clear(); });
}
