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

// What the reference (ground_truth.h: Embree candidates, double answers) says about one ray.
struct RayTruth {
    GroundTruthHit hit;            // first hit in [t_min, t_max]
    bool clean = false;            // hit with |cos(dir, Ng)| >= 0.1, or miss passing >= 2 brixels away
    float approach_brixels = 0;    // misses: closest approach of the clipped segment (brixels, capped near 2)
    bool grazing = false;          // hit with |cos(dir, Ng)| < 0.1 (not clean; measured as its own class)
    float graze_depth_brixels = 0; // grazing hits: how deep the ray goes behind the surface it grazes: the
                                   // largest distance to the scene of 16 points on [t_hit, min(next hit,
                                   // t_hit + 4 brixels / |cos|, t_max)] (brixels of the coarsest grid,
                                   // capped at 2)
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

// A ray that starts on the surface or within 0.1 brixel of it, as effects (ambient occlusion, shadows)
// cast them. The contract the tracer is held to (docs/conformance.md, "Surface rays"):
//  - it is traced from the origin with t_min = 1 brixel, the self-intersection offset a user gives such a
//    ray on a field that resolves the surface to about a brixel, and t_max = the cascade exit;
//  - the truth is the first exact hit on [t_min, t_max], the start triangle excluded;
//  - the ray is clean when it leaves its surface at cos_start >= 0.1 and either the truth is a hit at
//    t >= t_clear with |cos(dir, Ng)| >= 0.1, or a miss whose segment [t_clear, t_max] stays 2 brixels from
//    every triangle. t_clear is where the ray is 2 brixels above the start plane: before it the ray is
//    within 2 brixels of the surface it leaves, so a hit there is a contact the field cannot resolve (not
//    clean) and a miss is judged only after it. A clean ray is then judged as any clean ray: a hit within 2
//    brixels of t, a miss for a miss; a field hit before t_clear on a clean miss (a self-hit) is a false hit.
struct SurfaceRay {
    bx_ray ray;                    // unit direction; t_min = 1 brixel, t_max = cascade exit (world)
    uint32_t start_prim = 0;       // the triangle the origin was drawn on
    float cos_start = 0;           // dot(dir, n), n the start triangle's unit normal on the side the ray
                                   // leaves to: (0, 1] (uniform: directions uniform on the hemisphere)
    float offset = 0;              // world: height of the origin above the start plane, [0, 0.1 brixel]
    float t_clear = 0;             // world: max(2 brixels, (2 brixels - offset) / cos_start)
};

// `count` surface rays, the same for the same (scene, grid, count, seed) on every platform: origin = an
// area-weighted random surface point + n * u * 0.1 brixel (u uniform in [0, 1], the side of the triangle
// uniform), direction uniform on the hemisphere of n; clipped to the cascade. brixel: grid's. A draw whose
// origin leaves the cascade or whose clipped ray is shorter than t_min is redrawn.
// Throws std::runtime_error when no valid ray is found after many draws.
std::vector<SurfaceRay> make_surface_rays(const Scene& scene, const Grid& grid, uint32_t count, uint64_t seed);

// The bx_ray of each surface ray (what the tracer is given).
std::vector<bx_ray> surface_bx_rays(const std::vector<SurfaceRay>& rays);

// The truth and the clean flag of every surface ray as defined above (all cores). approach_brixels is
// that of [t_clear, t_max] for misses (0 when t_clear >= t_max).
std::vector<RayTruth> classify_surface_rays(const GroundTruth& truth, const std::vector<SurfaceRay>& rays,
                                            const Grid& grid);

}  // namespace bxc

#endif
