// peers.h - the peers the benchmark times on the same input as Brixel (benchmark only, not the SDK):
// OpenVDB's meshToLevelSet (a CPU sparse narrow-band level set) and Embree 3's rtcIntersect1 (a CPU BVH
// ray tracer), each timed as a user would call it and each checked against the exact answers of
// bxc::GroundTruth.
//
// OpenVDB lives only in peers_openvdb.cpp (its headers take ~16 s to compile); this header names no
// OpenVDB, TBB or Embree type.
#ifndef BRIXEL_BENCH_PEERS_H
#define BRIXEL_BENCH_PEERS_H

#include <cstdint>
#include <vector>

#include "brixel/brixel_shared.h"             // bx_ray
#include "brixel_conformance/ground_truth.h"  // bxc::GroundTruth
#include "brixel_conformance/scene.h"         // bxc::Scene
#include "brixel_conformance/stats.h"         // bxc::Summary

namespace bxlab {

// ---- OpenVDB -----------------------------------------------------------------------------------------

struct OpenVdbOptions {
    float voxel_size = 0;   // world, > 0: edge of an OpenVDB voxel
    float half_width = 3;   // voxels, > 0: half width of the narrow band (OpenVDB's default is 3)
    uint32_t repeat = 5;    // timed runs after one untimed warm-up run, >= 1
    uint32_t threads = 0;   // TBB threads for meshToLevelSet; 0: all cores (std::thread::hardware_concurrency)
};

struct OpenVdbResult {
    double ms = 0;                 // ms: median wall time of one meshToLevelSet<FloatGrid> call over the timed
                                   // runs; the whole call (its world-to-index transform of the points, the
                                   // voxelization, the sign flood, the band expansion, the renormalization),
                                   // not the copy of the scene into OpenVDB's vectors (done once, untimed)
    std::vector<double> runs_ms;   // ms: each timed run, in order (repeat entries)
    uint64_t bytes = 0;            // bytes: grid->memUsage() of the result (tree, nodes and values)
    uint64_t active_voxels = 0;    // voxels: grid->activeVoxelCount() of the result (the narrow band)
    bxc::Summary error_near;       // error_unit: ||phi| - exact| over the checked active voxels whose exact
                                   // distance is <= 1 error_unit
    bxc::Summary error_band;       // error_unit: ||phi| - exact| over the checked active voxels with
                                   // |phi| < half_width * voxel_size (the band, not the saturated voxels)
    uint64_t checked_voxels = 0;   // voxels: active voxels the error was measured at (every `stride`-th one)
    uint32_t stride = 1;           // 1 when every active voxel is checked, else ceil(active / 4194304)
    uint32_t threads = 0;          // TBB threads meshToLevelSet was allowed (max_allowed_parallelism)
};

// Build the signed level set of `scene` (triangles, world) with OpenVDB's linear transform of voxel_size
// (voxel ijk centred at world ijk * voxel_size, OpenVDB's convention): one untimed warm-up call, then
// `repeat` timed calls of openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(transform, world points,
// triangles, half_width), each under a tbb::global_control of `threads`; the median is `ms`.
// The last grid is then measured against truth's exact unsigned distance (closest_distance with radius
// 2 * half_width * voxel_size) at each checked active voxel's centre, in units of error_unit (world, > 0;
// pass Brixel's brixel size). At most 4194304 (4 Mi) voxels are checked: when the band has more, every
// stride-th active voxel (in OpenVDB's leaf order) is, a deterministic subset. The check uses all cores.
// A voxel with no triangle within the query radius (not expected inside the band) counts the error's
// lower bound radius - |phi|. meshToLevelSet's exact distances are then renormalized (one Godunov step
// around the 0.8-voxel offset surface): near creases and thin parts that moves |phi| (bunny at voxel =
// brixel: near p99 0.04, max 0.55 voxel; exact to 3e-5 voxel without that pass), part of what is measured. The scene's orientation does not matter (OpenVDB's sign is by flood fill);
// an open scene gives a wrong sign in places, not a wrong |phi|.
// Calls openvdb::initialize() once per process. Throws std::invalid_argument on an empty scene or a
// voxel_size, half_width, error_unit or repeat out of range.
OpenVdbResult run_openvdb(const bxc::Scene& scene, const bxc::GroundTruth& truth, const OpenVdbOptions& options,
                          float error_unit);

// ---- Embree ------------------------------------------------------------------------------------------

struct EmbreeOptions {
    uint32_t repeat = 5;   // timed passes (and timed builds) after one untimed warm-up, >= 1
    uint32_t threads = 0;  // worker threads for the build (device "threads=N") and the trace; 0: all cores
};

struct EmbreeResult {
    double build_ms = 0;          // ms: median wall time of building the scene (rtcNewScene, copy of the
                                  // triangles into Embree's buffers, rtcCommitScene) over `repeat` builds
                                  // after one warm-up build
    double ms = 0;                // ms: median wall time to trace every ray once (threads started and joined
                                  // inside the timer, tens of microseconds)
    double mrays = 0;             // million rays per second: rays.size() / ms / 1000
    std::vector<double> runs_ms;  // ms: each timed pass, in order (repeat entries)
    uint64_t hits = 0;            // rays that hit a triangle in [t_min, t_max]
    std::vector<float> t;         // per ray (same order as rays): hit t, in units of |direction|; -1 on a miss
    uint32_t threads = 0;         // worker threads used
};

// Build an Embree 3 scene of the triangles as a user would for tracing speed (one triangle geometry,
// RTC_BUILD_QUALITY_MEDIUM, default scene flags, copied buffers), then trace every ray with rtcIntersect1
// (org = origin, dir = direction as given, tnear = t_min, tfar = t_max), the rays split into `threads`
// contiguous chunks, one std::thread each: one untimed warm-up pass, then `repeat` timed passes; `ms` is
// their median. Throws std::invalid_argument on an empty scene or repeat == 0, std::runtime_error when
// Embree fails.
EmbreeResult run_embree(const bxc::Scene& scene, const std::vector<bx_ray>& rays, const EmbreeOptions& options);

}  // namespace bxlab

#endif
