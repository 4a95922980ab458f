// sweep.h - `brixel bench --sweep`: run_bench (bench.h) over a table of settings and scenes, one CSV and
// one JSON of every row, then tools/lab/sweep/plot_bench.py for the plots (docs in tools/lab/sweep/plot_bench.py's header).
//
// The full plan (sweep_plan(false)):
//  (a) the bunny (DATA_DIR/bunny.obj, named "bunny") at the defaults ("default": light_brick_max_triangles
//      32, max_iterations 1024, the fitted voxel size), then one axis varied at a time around them:
//      "light=0|8|128", "iters=8|16|32|64", "voxel=1.5x|2x|3x" (x fit_cascade(scene, 0).voxel_size);
//  (b) scaling with triangle count: proc:blob-4k, -16k, -64k, -256k, -1m at their default (same) voxel
//      size, "default" (the bunny's "default" row is the bunny of this series);
//  (c) the voxel rows of (a) with the bunny's "default" row are the scaling against voxel size.
// Every row measures the distance figures: on proc:blob-1m they take about 10 s of wall time (2 cores,
// next to six bakes of 3-5 s on lavapipe), so blob-256k and blob-1m keep them too (SweepRow.accuracy exists
// to turn them off per row; --no-accuracy turns them off for all, as empty CSV cells).
// The quick plan (sweep_plan(true), for tests): the bunny's "default", "light=8", "iters=16" and
// proc:blob-4k, repeat 1 and 2000 rays unless given.
//
// Peers (OpenVDB at brixel size, Embree on the same rays) run once per distinct (mesh, voxel size): the
// first row of each runs them, the others run without and get them with attach_peers (same grid, same
// rays), so every row has its ratios; the reused ones say peers_reused = 1.
#ifndef BRIXEL_TOOLS_SWEEP_H
#define BRIXEL_TOOLS_SWEEP_H

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "bench.h"
#include "brixel_conformance/bake.h"

namespace bxlab {

struct SweepRow {
    std::string mesh;           // load_scene spec: a path under the data dir ("bunny.obj") or "proc:NAME"
    std::string name;           // the mesh column: "bunny", "proc:blob-4k", ...
    std::string setting;        // "default", "light=8", "iters=16", "voxel=1.5x", ...
    float voxel_scale = 1.0f;   // x fit_cascade(scene, 0).voxel_size
    uint32_t max_iterations = 1024;
    uint32_t light_brick_max_triangles = 32;
    bool accuracy = true;       // measure the distance figures
};

struct SweepOptions {
    std::string data_dir;       // holds bunny.obj (BRIXEL_DATA_DIR)
    std::string out_dir = "build/sweep";
    std::string plot_script;    // tools/lab/sweep/plot_bench.py; empty: no plots
    bool quick = false;
    uint32_t repeat = 0;        // 0: 5 (full) or 1 (quick)
    uint32_t rays = 0;          // 0: 20000 (full) or 2000 (quick)
    uint64_t seed = 1;
    bool peers = true;
    bool accuracy = true;       // false: no distance measures on any row
};

// The Python that runs the plot script: $BRIXEL_PYTHON when set, else the first of `python3` (PATH) and
// /usr/bin/python3 that imports matplotlib (a pyenv or venv python3 on PATH often lacks Debian's
// python3-matplotlib); "" when none does.
std::string plot_python();

// The rows of the full or the quick sweep, in run order (rows of one mesh together).
std::vector<SweepRow> sweep_plan(bool quick);

struct SweepReport {
    std::vector<BenchResult> results;   // one per row of the plan, in order
    std::string csv_path, json_path;
    int plot_status = -1;               // exit status of the plot script; -1 when not run
    double wall_s = 0;                  // wall time of the whole sweep (plots included)
};

// Run the plan on `host`, write out_dir/sweep.csv and out_dir/sweep.json (creating out_dir), then
// `PYTHON plot_script out_dir/sweep.csv out_dir` when plot_script is set (PYTHON: plot_python(), or
// python3 when none has matplotlib, so that the script says what is missing). Progress goes to log (may be
// NULL). Throws as run_bench, or std::runtime_error when a file cannot be written.
SweepReport run_sweep(const bxc::GpuHost& host, const SweepOptions& options, std::ostream* log);

}  // namespace bxlab

#endif
