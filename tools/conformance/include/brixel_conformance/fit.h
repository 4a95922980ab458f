// fit.h - 64^3-voxel cascades placed around a scene (one, or several nested around the scene's centre),
// and the cascade grid the measures use.
#ifndef BRIXEL_CONFORMANCE_FIT_H
#define BRIXEL_CONFORMANCE_FIT_H

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/scene.h"

namespace bxc {

// The placement of one cascade: BX_CASCADE_RES voxels per axis starting at grid_min.
struct Grid {
    glm::vec3 grid_min{0.0f};  // world position of voxel (0,0,0)'s minimum corner
    float voxel_size = 1.0f;   // world, > 0
    // The same corner in double where it is known exactly (grid_from_info: the SDK's frame_min +
    // grid_origin voxel_size); far from the origin grid_min is that rounded to float (an ulp of 1e5 is a
    // third of the bunny's brixel), so the measures place samples from this one.
    bool has_exact_min = false;
    glm::dvec3 grid_min_exact{0.0};
    glm::dvec3 exact_min() const { return has_exact_min ? grid_min_exact : glm::dvec3(grid_min); }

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

// Fit one cascade around the scene's fit box (scene_fit_bounds: fit_bounds when set, else the vertex
// bounds). voxel_size > 0 is used as given; 0 picks the scene's suggested_voxel_size, or else
// max_extent / (64 - 4) of the fit box (2 voxels of margin per side).
// Throws std::invalid_argument on an empty scene or a negative / non-finite voxel_size.
CascadeFit fit_cascade(const Scene& scene, float voxel_size);

// `count` (1..BX_MAX_CASCADES) cascades nested around the scene's centre, index 0 the finest: the coarsest
// (index count-1) is fit_cascade(scene, voxel_size); cascade k has voxel size coarsest / 2^(count-1-k) and
// the same centre, so each finer cascade covers the middle half (per axis) of the next coarser one and the
// finest covers only part of the scene. Each grid is snapped as the SDK snaps it (grid_min = (round(center /
// vs) - 32) vs). count == 1 gives {fit_cascade(scene, voxel_size)}.
// Throws std::invalid_argument as fit_cascade, or when count is out of range.
std::vector<CascadeFit> fit_cascades(const Scene& scene, float voxel_size, uint32_t count);

// Is p inside the grid's box [grid_min, grid_max] (closed)?
bool grid_contains(const Grid& grid, glm::vec3 p);

// Index of the finest cascade (grids ordered finest first, as fit_cascades returns them) whose box
// contains p; the last (coarsest) index when none does. grids must not be empty.
uint32_t finest_containing(const std::vector<Grid>& grids, glm::vec3 p);

}  // namespace bxc

#endif
