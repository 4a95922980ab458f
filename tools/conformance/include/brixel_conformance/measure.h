// measure.h - the measures of issue 2 (all distances in brixels, brixel = voxel_size / 7) and the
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
// its brick's voxel box grown by 1 brixel (exact box test on the CPU). All cores.
Summary measure_distance_local(const FieldView& field, const Scene& scene, uint64_t* unmatched);

// Both, plus the brick count.
DistanceMeasures measure_distances(const FieldView& field, const Scene& scene, const GroundTruth& truth);

struct RayMeasures {
    uint64_t count = 0;          // rays traced
    uint64_t clean = 0;          // clean rays (rays.h)
    uint64_t clean_hits = 0;     // clean rays that Embree hits
    uint64_t agree = 0;          // clean rays on which the field agrees
    uint64_t false_misses = 0;   // clean Embree hits the field missed
    uint64_t false_hits = 0;     // clean Embree misses the field hit
    uint64_t far_hits = 0;       // clean hits hit by both, more than 2 brixels apart
    double agreement = 0;        // agree / clean, [0, 1]; NaN when no ray is clean
    Summary dt;                  // brixels: |t_field - t_embree| over clean Embree hits the field hit too
    Summary normal_deg;          // degrees: field normal vs Ng facing the ray, over the same rays
};

// Compare the field's hits (bx_hit per ray: t < 0 is a miss; t world since directions are unit) with
// Embree's. rays, truth and hits have the same size.
RayMeasures measure_rays(const std::vector<bx_ray>& rays, const std::vector<RayTruth>& truth,
                         const std::vector<bx_hit>& hits, const Grid& grid);

struct Measurement {
    std::string mesh;              // scene name (path or proc:NAME)
    uint64_t triangles = 0;
    uint32_t resolution = BX_CASCADE_RES;
    float voxel_size = 0;          // world
    float brixel_size = 0;         // world
    float grid_min[3] = {0, 0, 0}; // world ("cascade.min")
    uint64_t bricks = 0;           // bricks in use after the bake
    uint64_t gpu_bytes = 0;        // bx_gpu_bytes
    DistanceMeasures distance;
    RayMeasures rays;
    uint64_t validation_errors = 0;
    std::string device;
    double bake_ms = 0;            // bx_update submits (GPU timestamps when available)
    double trace_ms = 0;           // bx_trace of the measurement rays
    std::string timing_source;     // "gpu_timestamps" or "wall_clock"
    uint32_t seed = 0;
    // bx_update_stats of the bake, summed over updates
    uint64_t stat_references = 0, stat_references_deferred = 0, stat_allocation_failures = 0,
             stat_bad_triangles = 0, stat_bricks_freed = 0;
    uint32_t updates = 0;          // bx_update calls the bake took
};

// One bound of issue 2 ("Done when").
struct BoundCheck {
    std::string name;   // e.g. "distance.near.p99"
    double value = 0;
    double limit = 0;
    bool at_least = false;  // true: value >= limit passes; false: value <= limit passes
    bool pass = false;      // NaN values fail
};

// near p99 <= 0.1, max <= 0.5; local p99 <= 0.5, max <= 1.5; agreement >= 0.995; dt_p50 <= 0.25,
// dt_p99 <= 1.0; normal_deg_p50 <= 10; validation_errors == 0.
std::vector<BoundCheck> check_bounds(const Measurement& m);

}  // namespace bxc

#endif
