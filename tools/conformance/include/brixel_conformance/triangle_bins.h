// triangle_bins.h - which triangles touch which voxels of a cascade (exact triangle/box test on the CPU,
// bx_hlsl::bx_triangle_box_overlap, in cascade voxel space like the GPU passes).
#ifndef BRIXEL_CONFORMANCE_TRIANGLE_BINS_H
#define BRIXEL_CONFORMANCE_TRIANGLE_BINS_H

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "brixel_conformance/fit.h"
#include "brixel_conformance/scene.h"

namespace bxc {

// Scene positions in cascade voxel space: (p - grid_min) / voxel_size.
std::vector<glm::vec3> to_voxel_space(const Scene& scene, const Grid& grid);

// Linear indices (x + 64 (y + 64 z)), ascending, of the voxels whose box overlaps at least one triangle.
std::vector<uint32_t> touched_voxels(const Scene& scene, const Grid& grid);

// Triangles per voxel, compressed: voxel voxels[s]'s triangles are triangles[offsets[s] .. offsets[s+1]).
struct VoxelTriangles {
    std::vector<uint32_t> voxels;     // linear voxel indices, as given
    std::vector<uint32_t> offsets;    // voxels.size() + 1 entries
    std::vector<uint32_t> triangles;  // triangle indices, ascending per voxel
};

// For each voxel of `voxels` (linear indices, each < BX_CASCADE_VOXELS, no duplicates), the triangles
// that overlap its box grown by `grow_voxels` (voxels, >= 0) on every side.
VoxelTriangles bin_triangles(const Scene& scene, const Grid& grid, const std::vector<uint32_t>& voxels,
                             float grow_voxels);

}  // namespace bxc

#endif
