// fit.h - one 64^3-voxel cascade placed around a scene, and the cascade grid the measures use.
#ifndef BRIXEL_CONFORMANCE_FIT_H
#define BRIXEL_CONFORMANCE_FIT_H

#include <glm/vec3.hpp>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/scene.h"

namespace bxc {

// The placement of one cascade: BX_CASCADE_RES voxels per axis starting at grid_min.
struct Grid {
    glm::vec3 grid_min{0.0f};  // world position of voxel (0,0,0)'s minimum corner
    float voxel_size = 1.0f;   // world, > 0

    float brixel() const { return voxel_size / float(BX_BRICK_CELLS); }             // world
    glm::vec3 grid_max() const { return grid_min + voxel_size * float(BX_CASCADE_RES); }  // world
};

// The grid the tracer sees (from bx_get_cascade_info).
Grid grid_from_info(const bx_cascade_info& info);

struct CascadeFit {
    float voxel_size = 0;   // world, > 0
    glm::vec3 center{0.0f}; // world: the scene's AABB centre, passed to bx_context_desc.center
    Grid grid;              // the grid the SDK will snap to: grid_min = (round(center/vs) - 32) * vs per axis
};

// Fit one cascade around the scene. voxel_size > 0 is used as given; 0 picks the scene's
// suggested_voxel_size, or else max_extent / (64 - 4) (2 voxels of margin per side).
// Throws std::invalid_argument on an empty scene or a negative / non-finite voxel_size.
CascadeFit fit_cascade(const Scene& scene, float voxel_size);

}  // namespace bxc

#endif
