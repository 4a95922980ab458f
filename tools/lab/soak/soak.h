// soak.h - `brixel soak`: a seeded long-running scenario on one multi-cascade context.
//
// Static instances of a small mesh pool (bunny, teapot, a sphere) are created, deleted and moved
// (bx_instance_set_transform) at random frames, 1-2 dynamic instances are re-created every frame, the
// centre moves by small steps and teleports, and the budgets are small enough that work is deferred. Every 100 frames the field is compared, voxel by
// voxel and brixel by brixel, with a fresh bake of the same scene at the same centre, and the brick
// bookkeeping (leaked / double-owned bricks) is checked. GPU timings of the basic update kinds are measured
// once at the start on a separate context. --harsh: a tenth of a full bake per update, teleports onto the
// meshes, the atlas within 10% of full, instance counts near max_instances, dynamic instances on every
// cascade; the context's GPU memory is checked to stay the same over the run.
//
// The parts: soak_scenario.h (the frames), soak_checker.h (the check), soak_world.h (the mesh pool,
// contexts and updates both use); soak.cpp runs them and writes the report.
#ifndef BRIXEL_TOOLS_SOAK_H
#define BRIXEL_TOOLS_SOAK_H

#include <cstdint>
#include <ostream>
#include <string>

namespace bxc {
struct GpuHost;
}

namespace bxlab {

struct SoakOptions {
    uint32_t frames = 2000;
    uint64_t seed = 1;
    uint32_t check_every = 100;
    std::string data_dir;  // folder holding bunny.obj and teapot.obj
    bool harsh = false;    // the harsh scenario (soak_scenario.h, harsh_shape)
    // The soak context's max_triangles_per_update (0: Budgets' default, ample): below the triangles a
    // cascade's build needs, its builds are split over updates (brixel.h)
    uint32_t max_triangles = 0;
};

struct SoakResult {
    std::string json;  // the whole report
    bool correct = false;  // every check compared; mismatched, leaked, double owned and validation all 0; GPU
                           // memory constant
};

// Runs the soak on `host` (validation counter read from host.validation_messages). Progress goes to log.
// Prints the human summary to out. Throws std::runtime_error on an API failure.
SoakResult run_soak(const bxc::GpuHost& host, const SoakOptions& options, std::ostream& out, std::ostream& log);

}  // namespace bxlab

#endif
