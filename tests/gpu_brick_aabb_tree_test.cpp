// gpu_brick_aabb_tree_test.cpp - brick_aabb, tree_bottom and tree_top (in gpu_passes_test): a brick's box holds
// its near-surface samples and lies inside its voxel; the tree's nodes are the unions of their children.
#include <cmath>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "gpu_passes_support.h"

using bxtest::Baked;
using bxtest::baked;
using bxtest::brick_entries;
using bxtest::BrickRef;
using bxtest::check_tree;
using bxtest::exact_distance2;
using bxtest::kCells;
using bxtest::Passes;
using bxtest::voxel_coords;

namespace {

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
        bxtest::Box box = bxtest::unpack_box(b.boxes[2 * bricks[i].brick], b.boxes[2 * bricks[i].brick + 1]);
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

TEST_P(Passes, TreeNodesAreUnionsOfTheirChildren) {
    const Baked& b = baked(GetParam());
    check_tree(b.map, b.boxes, b.tree);
}

}  // namespace
