// gpu_voxelize_test.cpp - transform, voxelize and allocate (in gpu_passes_test): which voxels get a brick,
// the stats and the (triangle, voxel) references against the CPU's exact triangle/box test, brick ids.
#include <algorithm>
#include <iterator>
#include <set>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "gpu_passes_support.h"

using bxtest::all_voxels;
using bxtest::Baked;
using bxtest::baked;
using bxtest::passes_context_desc;
using bxtest::brick_entries;
using bxtest::BrickRef;
using bxtest::check_tree;
using bxtest::count_entries;
using bxtest::kVoxel;
using bxtest::Passes;
using bxtest::PassesOther;

namespace {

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
        EXPECT_LT(r.brick, b.context->capacity()) << "voxel " << r.voxel;
        EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick << " owned twice (voxel " << r.voxel << ")";
    }
}

// A procedural scene (triangles may touch voxel faces; only self-consistency is checked): stats agree with
// the voxel map, brick ids unique and in range, the tree is the union of the brick boxes.
TEST_F(PassesOther, SpheresStatsAndTreeConsistent) {
    bxc::Scene scene = bxc::make_procedural("spheres");
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    std::vector<uint32_t> touched = bxc::touched_voxels(scene, fit.grid);
    bxtest::TestContextDesc d;
    for (int k = 0; k < 3; ++k) d.center[k] = fit.center[k];
    d.voxel_size = fit.voxel_size;
    d.max_triangles = uint32_t(scene.triangle_count());
    d.max_references = 1u << 20;
    d.max_bricks = uint32_t(2 * touched.size() + 256);
    d.atlas_capacity = uint32_t(2 * touched.size() + 256);
    bxtest::TestContext context(d);
    std::vector<float> xyz;
    for (const auto& p : scene.positions) xyz.insert(xyz.end(), {p.x, p.y, p.z});
    context.add_instance(xyz, scene.indices);
    bx_update_stats s{};
    ASSERT_EQ(context.bake(1, &s), 1u);
    std::vector<uint32_t> map = context.voxel_map();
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
    check_tree(map, context.brick_aabbs(), context.tree());
}

// Large triangles: a triangle far larger than the grid (a tilted plane through it) keeps every reference
// the CPU's exact test finds. The voxelizer's loop over the candidate box once skipped iterations on
// lavapipe for such triangles (see voxelize.hlsli); this counts them exactly.
TEST_F(PassesOther, LargeTrianglesKeepEveryReference) {
    const std::vector<float> xyz = {0.9f, -30, -30, 2.1f, 30, -30, 1.7f, 30, 30, 1.1f, -30, 30,
                                    -30, -30, 2.0f, 30, -30, 3.5f, 30, 30, 2.9f, -30, 30, 1.4f};
    const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
    bxtest::TestContextDesc d = passes_context_desc();
    d.max_bricks = 16384;
    d.atlas_capacity = 16384;
    bxtest::TestContext context(d);
    context.add_instance(xyz, idx);
    bx_update_stats st;
    context.bake(4, &st);
    bxc::Scene world;
    for (size_t i = 0; i < xyz.size(); i += 3) world.positions.push_back(glm::vec3(xyz[i], xyz[i + 1], xyz[i + 2]));
    world.indices = idx;
    bx_cascade_info info = context.info();
    bxc::Grid grid;
    grid.grid_min = glm::vec3(info.grid_min.x, info.grid_min.y, info.grid_min.z);
    grid.voxel_size = info.voxel_size;
    bxc::VoxelTriangles all = bxc::bin_triangles(world, grid, all_voxels(), BX_GATHER_GROW_VOXELS);
    EXPECT_GT(all.triangles.size(), 10000u);
    EXPECT_EQ(st.references, all.triangles.size()) << "(triangle, voxel) references lost or invented";
    EXPECT_EQ(brick_entries(context.voxel_map()).size(), bxc::touched_voxels(world, grid).size());
}

}  // namespace
