// measure.h - the conformance measures (docs/conformance.md; all distances in brixels, brixel = voxel_size / 7) and the
// Measurement that the CLI prints and writes as JSON.
#ifndef BRIXEL_CONFORMANCE_MEASURE_H
#define BRIXEL_CONFORMANCE_MEASURE_H

#include <cstdint>
#include <string>
#include <vector>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/field.h"
#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/rays.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/stats.h"

namespace bxc {

struct DistanceMeasures {
    Summary near;                      // brixels: ||d| - exact| where exact <= 1 brixel
    Summary local;                     // brixels: ||d| - exact local| over non-saturated samples
    uint64_t bricks = 0;               // allocated bricks in the voxel map
    uint64_t bad_brick_ids = 0;        // voxel map entries that are brick ids >= the atlas capacity (skipped)
    uint64_t local_unmatched = 0;      // non-saturated samples of bricks no triangle touches on the CPU
};

// distance.near: every sample of every allocated brick whose exact unsigned distance (Embree) is at
// most 1 brixel. All cores.
Summary measure_distance_near(const FieldView& field, const GroundTruth& truth, uint64_t* bad_brick_ids);

// distance.local: every non-saturated sample, against the exact distance to the triangles that touch
// its brick's voxel box grown by 1 brixel: selected with triangle_box_overlap_exact (triangle_bins.h), the
// double test that does not share code with the voxelizer, on the vertices in double voxel space. All cores.
Summary measure_distance_local(const FieldView& field, const Scene& scene, uint64_t* unmatched);

// Both, plus the brick count. samples_near / samples_local (may be NULL) receive the raw error samples
// (brixels, in no particular order) that the summaries were made of: several cascades pool them.
DistanceMeasures measure_distances(const FieldView& field, const Scene& scene, const GroundTruth& truth,
                                   std::vector<double>* samples_near = nullptr,
                                   std::vector<double>* samples_local = nullptr);

// Several cascades: per cascade as measure_distances with that cascade's grid and brixel, and the aggregate
// (`total`): every sample of every cascade pooled, each error in its own cascade's brixels; counts summed.
struct CascadeDistances {
    std::vector<DistanceMeasures> cascades;  // one per field, same order
    DistanceMeasures total;
};
CascadeDistances measure_cascade_distances(const std::vector<FieldView>& fields, const Scene& scene,
                                           const GroundTruth& truth);

// Rays whose reference hit is grazing (|cos(dir, Ng)| < 0.1): not clean, so not in the agreement, but
// asserted with a looser tolerance (docs/conformance.md, "Grazing rays"). Brixels: the grid's (the finest
// cascade containing the reference hit).
struct GrazingMeasures {
    uint64_t count = 0;          // grazing reference hits
    uint64_t hit_both = 0;       // of those, hit by the field too
    uint64_t agree = 0;          // field hit with |dt * cos| <= 2 brixels (the hit point within 2 brixels of
                                 // the grazed plane, measured perpendicular to it), or field miss of a shallow
                                 // graze (graze_depth_brixels < 2: the ray is never 2 brixels behind it)
    uint64_t false_misses = 0;   // field misses of grazes that go 2 brixels deep
    uint64_t far_hits = 0;       // field hits with |dt * cos| > 2 brixels
    double agreement = 0;        // agree / count, [0, 1]; NaN when there is none
    Summary dt_perp;             // brixels: |dt * cos| over hit_both
};

struct RayMeasures {
    uint64_t count = 0;          // rays traced
    uint64_t clean = 0;          // clean rays (rays.h)
    double clean_fraction = 0;   // clean / count, [0, 1]; NaN when count is 0
    uint64_t clean_hits = 0;     // clean rays that Embree hits
    uint64_t agree = 0;          // clean rays on which the field agrees
    uint64_t false_misses = 0;   // clean Embree hits the field missed
    uint64_t false_hits = 0;     // clean Embree misses the field hit
    uint64_t far_hits = 0;       // clean hits hit by both, more than 2 brixels apart
    double agreement = 0;        // agree / clean, [0, 1]; NaN when no ray is clean
    Summary dt;                  // brixels: |t_field - t_embree| over clean Embree hits the field hit too
    Summary normal_deg;          // degrees: field normal vs Ng facing the ray, over the same rays
    Summary iterations;          // bx_hit.iterations over all rays (traversal steps)
    GrazingMeasures grazing;     // the rays whose truth is a grazing hit (RayTruth::grazing)
    struct PerCascade {
        uint64_t clean_hits = 0;   // clean Embree hits whose hit point's finest containing cascade is this
        uint64_t agree = 0;        // of those, hit by the field within 2 of this cascade's brixels
        uint64_t field_hits = 0;   // field hits (any ray) that bx_hit.cascade reports in this cascade
        Summary dt;                // brixels of this cascade, over its clean hits hit by both
    };
    std::vector<PerCascade> cascades;  // one per grid given to measure_rays
};

// Compare the field's hits (bx_hit per ray: t < 0 is a miss; t world since directions are unit) with
// the reference's (dt against t_exact). rays, truth and hits have the same size.
RayMeasures measure_rays(const std::vector<bx_ray>& rays, const std::vector<RayTruth>& truth,
                         const std::vector<bx_hit>& hits, const Grid& grid);

// The same with several nested cascades (grids finest first): a clean hit is judged (2-brixel agreement,
// dt) in the brixels of the finest cascade that contains Embree's hit point (finest_containing). With one
// grid this is measure_rays(rays, truth, hits, grid).
RayMeasures measure_rays(const std::vector<bx_ray>& rays, const std::vector<RayTruth>& truth,
                         const std::vector<bx_hit>& hits, const std::vector<Grid>& grids);

// One cascade of a multi-cascade measurement (index 0 the finest).
struct CascadeMeasurement {
    uint32_t index = 0;
    float voxel_size = 0;          // world
    float brixel_size = 0;         // world
    float grid_min[3] = {0, 0, 0}; // world
    DistanceMeasures distance;     // this cascade's samples, in its brixels
};

struct Measurement {
    std::string mesh;              // scene name (path or proc:NAME)
    uint64_t triangles = 0;
    uint32_t resolution = BX_CASCADE_RES;
    float voxel_size = 0;          // world, of the coarsest cascade ("cascade": the only one with one cascade)
    float brixel_size = 0;         // world, of the coarsest cascade
    float grid_min[3] = {0, 0, 0}; // world ("cascade.min"), of the coarsest cascade
    uint64_t bricks = 0;           // bricks in use after the bake (all cascades)
    uint64_t gpu_bytes = 0;        // bx_gpu_bytes
    uint32_t cascade_count = 1;
    std::vector<CascadeMeasurement> cascades;  // cascade_count entries, finest first
    DistanceMeasures distance;     // all cascades' samples pooled, each in its own cascade's brixels
    RayMeasures rays;
    RayMeasures surface_rays;      // the surface rays (rays.h, SurfaceRay), measured as their own class
    bool closed_consistent = false;  // closed_consistent(scene): the stricter dt bounds apply
    uint64_t validation_errors = 0;
    std::string device;
    double bake_ms = 0;            // bx_update submits (GPU timestamps when available)
    double trace_ms = 0;           // bx_trace of the measurement rays
    std::string timing_source;     // "gpu_timestamps" or "wall_clock"
    uint32_t seed = 0;
    uint64_t estimated_bricks = 0, estimated_references = 0;  // BakeReadback's: what the bake was sized from
    uint32_t atlas_rebakes = 0;    // BakeReadback's: bakes started again with a larger atlas
    // bx_update_stats of the bake, summed over updates
    uint64_t stat_references = 0, stat_references_deferred = 0, stat_allocation_failures = 0,
             stat_bad_triangles = 0, stat_bricks_freed = 0, stat_triangles_deferred = 0;
    uint32_t updates = 0;          // bx_update calls the bake took
};

// One bound of check_bounds (docs/conformance.md, "Bounds").
struct BoundCheck {
    std::string name;   // e.g. "distance.near.p99"
    double value = 0;
    double limit = 0;
    bool at_least = false;  // true: value >= limit passes; false: value <= limit passes
    bool pass = false;      // NaN values fail
};

// distance.near p99 <= 0.05, max <= 0.5; distance.local p99 <= 0.5, max <= 1.0, local_unmatched == 0;
// rays.agreement >= 0.999, clean_fraction >= 0.9, dt_p50 <= 0.25, dt_p99 <= 1.0, normal_deg_p50 <= 3;
// rays.grazing.agreement >= 0.95; surface_rays.agreement >= 0.999; validation_errors == 0. On closed,
// consistently wound scenes (m.closed_consistent) dt_p50 <= 0.05 and dt_p99 <= 0.5 instead. In this order
// (distance.near.p99 first, distance.near.max second); docs/conformance.md argues each.
std::vector<BoundCheck> check_bounds(const Measurement& m);

}  // namespace bxc

#endif
