// rays.h - seeded measurement rays and their classification against Embree.
#ifndef BRIXEL_CONFORMANCE_RAYS_H
#define BRIXEL_CONFORMANCE_RAYS_H

#include <cstdint>
#include <vector>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/fit.h"
#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/scene.h"

namespace bxc {

// Clip origin + t dir to the box [lo, hi]: [t0, t1] within [0, +inf). False when the ray misses the box.
bool clip_to_box(glm::vec3 origin, glm::vec3 dir, glm::vec3 lo, glm::vec3 hi, float& t0, float& t1);

// `count` rays, the same for the same (scene, grid, count, seed) on every platform:
//  - the first count/2 start outside the scene's fit box (scene_fit_bounds; on the sphere around it,
//    2 brixels past its corners) and aim at area-weighted random surface points;
//  - the rest start at uniform random points of the cascade and go in uniform random directions.
// Directions are unit length; each ray is clipped to the cascade box (t_min, t_max, world). A ray whose
// clipped start is closer than 2 brixels to the surface, or that misses the cascade, is redrawn.
// Throws std::runtime_error when no valid ray is found after many draws (the scene fills the cascade).
std::vector<bx_ray> make_rays(const Scene& scene, const GroundTruth& truth, const Grid& grid, uint32_t count,
                              uint64_t seed);

// What Embree says about one ray.
struct RayTruth {
    GroundTruthHit hit;            // first hit in [t_min, t_max]
    bool clean = false;            // hit with |cos(dir, Ng)| >= 0.1, or miss passing >= 2 brixels away
    float approach_brixels = 0;    // misses: closest approach of the clipped segment (brixels, capped near 2)
};

// Classify every ray (all cores). Rays must have unit directions.
std::vector<RayTruth> classify_rays(const GroundTruth& truth, const std::vector<bx_ray>& rays, const Grid& grid);

// The same with several nested cascades (grids finest first, the last one the whole field). A miss is
// clean when every point of its clipped segment stays at least 2 brixels from the scene, each point in the
// brixels of the finest cascade that contains it (finest_containing): the segment is cut at the cascade
// boxes and each piece is checked against its own cascade's brixel. approach_brixels is the smallest
// approach of the pieces, each in its own brixels. With one grid this is classify_rays(truth, rays, grid).
std::vector<RayTruth> classify_rays(const GroundTruth& truth, const std::vector<bx_ray>& rays,
                                    const std::vector<Grid>& grids);

}  // namespace bxc

#endif
