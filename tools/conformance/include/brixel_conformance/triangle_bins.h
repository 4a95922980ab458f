// triangle_bins.h - which triangles touch which voxels of a cascade: with the voxelizer's own float
// triangle/box test (bx_hlsl::bx_triangle_box_overlap, on the triangles the GPU passes read),
// and with an independent double-precision test by another method (triangle_box_overlap_exact) that the
// measures use, so that distance.local does not share its triangle selection with the voxelizer.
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

// The scene's triangles as the GPU passes read them from the triangle buffer: in cascade voxel space
// (to_voxel_space), packed and unpacked by the buffer's format (bx_triangle.hlsli: b and c come back
// within about one float step), three vertices per triangle. A triangle the transform pass marks bad (an
// index out of range, a non-finite vertex, an edge the format cannot hold) has NaN vertices.
std::vector<glm::vec3> stored_triangles(const Scene& scene, const Grid& grid);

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

// touched_voxels and bin_triangles of triangles already stored (stored_triangles' result, three vertices
// per triangle), so that a caller that needs both stores the scene once.
std::vector<uint32_t> touched_voxels(const std::vector<glm::vec3>& stored);
VoxelTriangles bin_triangles(const std::vector<glm::vec3>& stored, const std::vector<uint32_t>& voxels,
                             float grow_voxels);

// The same with triangle_box_overlap_exact on the vertices in double voxel space
// ((p - grid_min) / voxel_size in double): what distance.local selects its triangles with.
VoxelTriangles bin_triangles_exact(const Scene& scene, const Grid& grid, const std::vector<uint32_t>& voxels,
                                   double grow_voxels);

// Scene positions in cascade voxel space, in double.
std::vector<glm::dvec3> to_voxel_space_exact(const Scene& scene, const Grid& grid);

// The voxelizer's own float test (bx_hlsl::bx_triangle_box_overlap, shaders_hlsl/bx_geometry.hlsli),
// for comparing the two implementations.
bool triangle_box_overlap_voxelizer(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 bmin, glm::vec3 bmax);

// Does triangle (a, b, c) touch the box [bmin, bmax]? A second implementation, independent of the
// separating-axis test bx_hlsl::bx_triangle_box_overlap: the triangle is clipped against the box's six
// planes (Sutherland-Hodgman) in double, relative to the box centre, and overlaps when anything is left.
// Touching counts: the planes are moved out by 1e-12 of the box's half size plus the largest coordinate
// (relative to the centre), which absorbs the rounding of the clipped points. Degenerate triangles are
// clipped as the segment or point they are.
bool triangle_box_overlap_exact(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 bmin, glm::dvec3 bmax);

}  // namespace bxc

#endif
