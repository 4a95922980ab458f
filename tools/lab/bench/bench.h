// bench.h - `brixel bench`: Brixel's bake and trace side by side with OpenVDB and Embree (docs/performance.md).
//
// One run on one mesh and one set of settings measures, on the same machine and in the same process:
//  - Brixel: a warm-up bake, then `repeat` full bakes of one 64^3 cascade, each on a fresh context (GPU
//    timestamps per pass, bx_profile); the median total and the median of each pass; bricks and bytes;
//    trace throughput of the conformance ray set (warm-up, then the median of `repeat` traces); and the
//    conformance accuracy figures of the last bake (near and local distance, ray agreement, dt);
//  - OpenVDB meshToLevelSet at a voxel size equal to Brixel's brixel size (half width 3, all cores): time,
//    memory and its error against Embree's exact distance, measured as Brixel's near distance is;
//  - Embree rtcIntersect1 on the same rays with all cores: rays/s;
//  - the ratios (Brixel / peer time for the bake, Brixel / peer rays/s for the trace, bytes).
// The peers are present when the build found OpenVDB (BRIXEL_BENCH_PEERS); otherwise they are null.
// A run without peers (options.peers = false) can take them from an earlier run on the same mesh, voxel
// size and rays (attach_peers): the sweep (sweep.h) runs the peers once per (mesh, voxel size).
#ifndef BRIXEL_TOOLS_BENCH_H
#define BRIXEL_TOOLS_BENCH_H

#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "brixel_conformance/bake.h"
#include "brixel_conformance/measure.h"

namespace bxlab {

struct BenchOptions {
    float voxel_size = 0;       // world, of the cascade; 0: fit_cascade's default (the scene in 64^3 voxels)
    uint32_t rays = 20000;      // conformance rays (half from outside at the surface, half random inside)
    uint32_t repeat = 5;        // timed runs of each side after one warm-up; the medians are reported
    uint64_t seed = 1;          // ray seed
    bool peers = true;          // run OpenVDB and Embree (when built with them)
    bool accuracy = true;       // measure the distance figures (the slowest CPU part on large meshes)
    bxc::BakeOptions bake;      // Brixel settings (max_iterations of the trace, light_brick_max_triangles, ...)
    std::string setting;        // label of the settings in the sweep's CSV ("default" when empty)
};

struct BenchResult {
    std::string mesh, device, setting;
    uint64_t triangles = 0;
    float voxel_size = 0, brixel_size = 0;  // world
    uint32_t rays = 0, repeat = 0;
    uint64_t seed = 0;
    uint32_t max_iterations = 0;                     // bx_trace_desc.max_iterations used
    bool wavefront = true;                           // traced with a scratch buffer (the wavefront)
    uint32_t light_brick_max_triangles = 0;          // bx_context_desc.light_brick_max_triangles used
    double voxel_scale = 0;                          // voxel_size / fit_cascade's default (1: the fitted grid),
                                                     // rounded to 1e-4
    // Brixel
    double bake_ms = 0;                              // median GPU time of a full bake (all its updates)
    std::vector<double> bake_runs_ms;               // ms: each timed bake, in order (repeat entries)
    std::map<std::string, double> bake_passes_ms;    // pass name -> median GPU ms over the runs
    uint32_t untimed_dispatches = 0;                 // dispatches over the profile's query slots (0 normally)
    uint32_t updates = 0;                            // bx_update calls one bake took
    uint64_t bricks = 0, field_bytes = 0, gpu_bytes = 0;
    bx_gpu_memory gpu_memory{};                      // gpu_bytes by what it holds (bx_get_gpu_memory)
    double trace_ms = 0, trace_mrays = 0;            // median GPU time of tracing all rays; rays / ms / 1000
    std::vector<double> trace_runs_ms;              // ms: each timed trace, in order (repeat entries)
    std::map<std::string, double> trace_passes_ms;   // pass name -> median GPU ms of the trace over the runs
    double iterations_p50 = 0;                       // traversal steps per ray
    double iterations_p99 = 0;                       // traversal steps per ray, 99th percentile
    double iterations_max = 0;                       // traversal steps of the longest ray
    bool accuracy = false;                           // the distance figures were measured (else NaN)
    bxc::Summary distance_near, distance_local;      // brixels
    double distance_wall_ms = 0;                     // wall time of the distance measures (CPU, all cores)
    double agreement = 0;
    bxc::Summary dt;                                 // brixels
    uint64_t validation_errors = 0;
    // OpenVDB (has_openvdb) and Embree (has_embree)
    bool has_openvdb = false, has_embree = false;
    double openvdb_ms = 0;
    std::vector<double> openvdb_runs_ms;
    uint64_t openvdb_bytes = 0, openvdb_active_voxels = 0;
    bxc::Summary openvdb_error_near, openvdb_error_band;  // brixels
    uint32_t peer_threads = 0;
    double embree_ms = 0, embree_mrays = 0, embree_build_ms = 0;
    bool peers_reused = false;                       // the peer figures were attached from another run
    // Ratios (NaN without the peer)
    double bake_vs_openvdb = 0, trace_vs_embree = 0, bytes_vs_openvdb = 0;
};

// Run the benchmark of `scene` on `host`. Progress goes to log (may be NULL).
// Throws std::runtime_error / std::invalid_argument on errors.
BenchResult run_bench(const bxc::Scene& scene, const bxc::GpuHost& host, const BenchOptions& options,
                      std::ostream* log);

// Copy the peer figures (OpenVDB, Embree) of `from` into r and recompute r's ratios. `from` must be a
// run on the same mesh, voxel size, brixel size, ray count and seed (so the same rays) with peers; sets r.peers_reused. Throws std::invalid_argument when they differ or `from` has no peers.
void attach_peers(BenchResult& r, const BenchResult& from);

// r's ratios from its own figures: bake_ms / openvdb_ms, trace_mrays / embree_mrays,
// field_bytes / openvdb_bytes; NaN where the peer is missing.
void compute_ratios(BenchResult& r);

// JSON of one result (keys: mesh, triangles, brixel_size, device, brixel{...}, openvdb{...},
// embree{...}, ratios{...}, plus more).
std::string to_json(const BenchResult& r);

// Human summary.
void print_bench(const BenchResult& r, std::ostream& out);

// One CSV header and one row per result (the sweep's table; tools/lab/sweep/plot_bench.py reads it). Missing
// figures (no peer, accuracy not measured) are empty cells; mesh and setting are quoted when needed.
std::string csv_header();
std::string csv_row(const BenchResult& r);

}  // namespace bxlab

#endif
