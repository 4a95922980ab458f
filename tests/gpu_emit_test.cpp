// gpu_emit_test.cpp - emit_light and emit_heavy (in gpu_passes_test): every sample near the surface holds its
// exact distance and side, within the band for emit_heavy, independent of the order of a brick's triangles.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "gpu_passes_support.h"

using bxtest::bake_scene;
using bxtest::Baked;
using bxtest::baked;
using bxtest::passes_context_desc;
using bxtest::brick_entries;
using bxtest::BrickRef;
using bxtest::exact_distance2;
using bxtest::expect_same_content;
using bxtest::expected_side;
using bxtest::kCells;
using bxtest::make_scene;
using bxtest::Passes;
using bxtest::PassesOther;
using bxtest::voxel_coords;
const float kVoxelWorld = bxtest::kVoxel;

namespace {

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

// emit_light (the default: bricks of up to 32 references are light, exact everywhere).
TEST_P(Passes, EmitLightExactDistancesAndSides) { expect_exact_samples(baked(GetParam()), INFINITY); }

// emit_heavy is exact within its band: light_brick_max_triangles 0 sends every brick through emit_heavy, whose
// triangles each visit only the brixels their band walk (bx_band_walk) finds near both their box and their
// plane. Every sample within BX_EMIT_BAND = 2 brixels of the surface must still hold its exact distance and
// side (a walk that missed part of the band, e.g. one with too thin a slab, leaves larger distances there).
// The quad and the triangle are large tilted triangles, the boxes small axis-aligned ones.
TEST_P(Passes, EmitHeavyIsExactWithinItsBand) {
    bxtest::TestContextDesc d = passes_context_desc();
    d.light_brick_max_triangles = 0;
    std::unique_ptr<Baked> b = bake_scene(make_scene(GetParam()), d, 1);
    expect_exact_samples(*b, 2.0);
}

// emit_heavy (the heavy bricks) must not depend on the order the voxelizer wrote a brick's references in:
// the same triangles in reverse order (so the scatter's atomics hand out other positions) give the same
// bricks, brixel for brixel. light_brick_max_triangles 0 sends every brick through emit_heavy, and the
// spheres' shared edges and vertices give many equidistant triangles, the ties a careless tie-break
// would resolve by order.
TEST_F(PassesOther, HeavyBricksDoNotDependOnTheOrderOfTheirTriangles) {
    bxc::Scene scene = bxc::make_procedural("spheres");
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    bxtest::TestContextDesc d;
    for (int k = 0; k < 3; ++k) d.center[k] = fit.center[k];
    d.voxel_size = fit.voxel_size;
    d.max_triangles = uint32_t(scene.triangle_count());
    d.max_bricks = 16384;
    d.atlas_capacity = 16384;
    d.light_brick_max_triangles = 0;
    std::vector<float> xyz;
    for (const auto& p : scene.positions) xyz.insert(xyz.end(), {p.x, p.y, p.z});
    std::vector<uint32_t> reversed;
    for (size_t t = scene.triangle_count(); t-- > 0;)
        reversed.insert(reversed.end(), {scene.indices[3 * t], scene.indices[3 * t + 1], scene.indices[3 * t + 2]});
    bxtest::TestContext forward(d), backward(d);
    forward.add_instance(xyz, scene.indices);
    backward.add_instance(xyz, reversed);
    forward.bake(1);
    backward.bake(1);
    std::vector<uint32_t> map_f = forward.voxel_map(), map_b = backward.voxel_map();
    std::vector<uint8_t> atlas_f = forward.atlas(), atlas_b = backward.atlas();
    EXPECT_GT(brick_entries(map_f).size(), 5000u);
    expect_same_content(map_f, forward.view(map_f, atlas_f), map_b, backward.view(map_b, atlas_b), false);
}

// A heavy brick whose triangles reach only some of its brixels: the others keep no nearest triangle
// (BX_KEY_NONE) and must not look one up. emit_heavy once did, through a ?: that HLSL evaluates on both
// sides, reading order_tri[511] (unwritten below 512 references) and then the triangle at whatever index
// it held. lavapipe's bounds-checked reads hide that, so only GPU-assisted validation (`make
// test-validation`) sees it fail: VUID-vkCmdDispatchIndirect-None-02706 on the triangle buffer.
// order_tri[511] holds what the groupshared memory held before. So each round first bakes a brick of
// exactly 512 references (512 tiny triangles in the middle of one voxel, sorted: it writes order_tri[511]
// with an id up to 511), then 8 bricks of one tiny corner triangle each in a context whose triangle buffer
// holds 8 triangles: a stale id past 7 reads outside it. All bricks go through emit_heavy.
TEST_F(PassesOther, HeavyBrickBrixelsNoTriangleReachesLookUpNoTriangle) {
    bxtest::TestContextDesc d = passes_context_desc();
    d.light_brick_max_triangles = 0;
    const float v = kVoxelWorld, e = 0.02f * v;
    std::vector<float> full_xyz, corner_xyz;
    std::vector<uint32_t> full_idx, corner_idx;
    for (uint32_t t = 0; t < 512; ++t) {  // inside [0.3, 0.7] of voxel (32, 32, 32): no neighbour sees them
        float x = -8.0f + v * (32.3f + 0.05f * float(t % 8)), y = -8.0f + v * (32.3f + 0.05f * float(t / 8 % 8));
        float z = -8.0f + v * (32.3f + 0.05f * float(t / 64));
        uint32_t base = uint32_t(full_xyz.size() / 3);
        full_xyz.insert(full_xyz.end(), {x, y, z, x + e, y, z, x, y + e, z + e});
        full_idx.insert(full_idx.end(), {base, base + 1, base + 2});
    }
    for (uint32_t i = 0; i < 8; ++i) {  // brick i: a triangle of 0.1 voxel near the low corner of voxel 8i
        float x0 = -8.0f + v * (8.0f * float(i) + 0.05f), y0 = -8.0f + 0.05f * v, z0 = -8.0f + 0.05f * v;
        uint32_t base = uint32_t(corner_xyz.size() / 3);
        corner_xyz.insert(corner_xyz.end(), {x0, y0, z0, x0 + 0.1f * v, y0, z0, x0, y0 + 0.1f * v, z0 + 0.1f * v});
        corner_idx.insert(corner_idx.end(), {base, base + 1, base + 2});
    }
    for (int round = 0; round < 4; ++round) {
        {
            bxtest::TestContext full(d);
            full.add_instance(full_xyz, full_idx);
            bx_update_stats s{};
            ASSERT_LE(full.bake(2, &s), 2u);
            EXPECT_GT(s.bricks_in_use, 0u);
        }
        bxtest::TestContextDesc small = d;
        small.max_triangles = 8;
        bxtest::TestContext corners(small);
        corners.add_instance(corner_xyz, corner_idx);
        bx_update_stats s{};
        ASSERT_LE(corners.bake(2, &s), 2u);
        EXPECT_GT(s.bricks_in_use, 0u);
    }
}

}  // namespace
