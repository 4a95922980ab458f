// soak_checker.h - the soak's check: after draining the deferred work (at most kDrainUpdates updates), the
// soak context's field is compared, voxel by voxel and brixel by brixel, with a fresh bake of the same
// instances at the same centre, and its brick bookkeeping is checked (bricks in use but owned by no voxel:
// leaked; owned by two voxels: double owned). A field still pending after the drain, or whose check update
// defers work, is not compared (an incomplete check: the budgets cannot finish the scene).
#ifndef BRIXEL_LAB_SOAK_CHECKER_H
#define BRIXEL_LAB_SOAK_CHECKER_H

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "soak_world.h"

namespace bxlab {

// Updates a check may drain before it compares: enough for a split build of every cascade at the smallest
// triangle budgets the soak is run with (a drain ends as soon as nothing is deferred).
constexpr uint32_t kDrainUpdates = 1024;

struct CheckRecord {
    uint32_t frame = 0, drain_updates = 0, reference_updates = 0;
    uint64_t mismatched = 0, leaked = 0, double_owned = 0;
    uint64_t mismatched_per_cascade[kCascades] = {0, 0, 0};
    uint32_t statics = 0, dynamics = 0, bricks_in_use = 0, owned = 0;
    uint32_t reference_bricks = 0;  // bricks of the fresh bake
    bool drain_incomplete = false, check_update_deferred = false, reference_deferred = false;
    // False when the field was not complete at the check (the drain ran out of updates or the check update,
    // with this frame's dynamic instances, deferred work): its brixels were not compared.
    bool compared = false;
    float center[3] = {0, 0, 0};
    std::string first_mismatch;  // "cascade c voxel (x,y,z): ..."
    int64_t reference_repeat_diff = -1, soak_vs_repeat_diff = -1;  // diagnostics when mismatched (-1: not run)
};

// What one check looks at: the soak context now and the instances it holds.
struct CheckInput {
    bx_context* ctx = nullptr;               // the soak context
    uint32_t frame = 0;
    const float* first_center = nullptr;     // where the soak context was created
    const float* center = nullptr;           // its centre now
    const std::vector<Placement>* statics = nullptr;  // in order of creation
    const std::vector<Placement>* dynamics = nullptr; // this frame's
};

class Checker {
public:
    // References are baked on host under `ample` (a budget under which nothing is deferred).
    Checker(const bxc::GpuHost& host, const Pool& pool, Runner& run, const Budgets& ample)
        : host_(host), pool_(pool), run_(run), ample_(ample) {}

    // Drains the soak context (at most 16 updates, charged to ledger like the frames' updates), updates it
    // once more with this frame's dynamic instances, and compares it with a reference context created at
    // the first centre, moved to the centre in one jump and baked from the same instances. With a mismatch
    // also bakes a second reference (is a fresh bake repeatable?). Logs one line per check.
    CheckRecord run(const CheckInput& in, UpdateLedger& ledger, std::ostream& log);

private:
    const bxc::GpuHost& host_;
    const Pool& pool_;
    Runner& run_;
    Budgets ample_;
};

}  // namespace bxlab

#endif
