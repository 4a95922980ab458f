// soak_scenario.h - what happens to the soak context frame by frame: static instances of the pool are
// created, deleted and moved at random frames, the centre takes small steps and teleports away and back,
// 1-2 dynamic instances circle the centre, and the brick budget is small enough that work is deferred.
// The harsh shape (brixel soak --harsh) pushes each of these to its limit.
// Every random draw comes from one generator seeded by SoakOptions.seed, in a fixed order, so a seed
// gives the same frames on every run.
#ifndef BRIXEL_LAB_SOAK_SCENARIO_H
#define BRIXEL_LAB_SOAK_SCENARIO_H

#include <cstdint>
#include <random>
#include <vector>

#include "soak_world.h"

namespace bxlab {

// How hard the scenario is.
struct ScenarioShape {
    uint32_t initial_statics = 7;  // static instances at frame 0
    uint32_t max_statics = 12;     // at most
    // The brick budget per update: a full bake of the initial scene divided by this.
    uint32_t brick_budget_divisor = 3;
    // The atlas: this many times the most bricks the scene needs at once: estimated (the initial scene's
    // bricks scaled to max_statics, plus room for the dynamic instances) or, with measure_peak, measured by
    // a dry run of the frames.
    double atlas_factor = 3.0;
    bool measure_peak = false;
    bool teleport_onto_meshes = false;  // teleports land on a static instance instead of empty space
    uint32_t teleport_after = 250, teleport_spread = 100;  // frames to the next teleport: after + 0..spread-1
    bool dynamic_per_cascade = false;   // one dynamic instance in each cascade (beyond the finer ones)
                                        // every frame, instead of 1-2 around the centre
    uint32_t max_pending_bound = 8;     // the report's bound on max_pending_frames
    uint32_t min_deferred_bound = 1;    // and on deferred_updates
};
ScenarioShape normal_shape();
// A tenth of a full bake per update, teleports onto the meshes, the atlas within 10% of full, instance
// counts near max_instances, dynamic instances on every cascade.
ScenarioShape harsh_shape();

// The budgets of the timing context, ample for the shape's initial scene (nothing deferred): the bunny
// (unit extent at scale 1) spans ~20 finest voxels.
Budgets timing_budgets(const ScenarioShape& shape);

// The soak context's budgets (a brick budget of a full bake of the initial scene, full_bricks bricks,
// divided by the shape's divisor, and the shape's atlas: atlas_factor times peak_bricks, the most bricks
// the scene needs at once, measured; or, when peak_bricks is 0, estimated from full_bricks) and the
// reference bakes' (ample: nothing deferred, an atlas of at least 3x that peak).
struct SoakBudgets {
    Budgets small, ample;
};
SoakBudgets soak_budgets(const ScenarioShape& shape, const Budgets& timing, uint32_t full_bricks,
                         uint32_t peak_bricks);

class Scenario {
public:
    // Draws the initial static instances. fixed_center keeps the centre still and no_dynamic leaves the
    // dynamic instances out (debugging knobs: the random draws stay the same).
    Scenario(const Pool& pool, const ScenarioShape& shape, uint64_t seed, float finest_voxel, bool fixed_center,
             bool no_dynamic);

    // Creates the static instances in ctx, the soak context (centre first_center()), and draws the first
    // teleport frame.
    void start(bx_context* ctx);
    // Frame `frame` (1, 2, ...) on ctx: the static changes, the centre's move (bx_set_center) and this
    // frame's dynamic instances (created in ctx); returns those dynamic instances.
    std::vector<Placement> frame(bx_context* ctx, uint32_t frame);
    // The dynamic instances of frame `frame` (after frame() drew it), created or not (no_dynamic).
    std::vector<Placement> dynamic_placements(uint32_t frame) const;

    const std::vector<Placement>& statics() const { return statics_; }  // in order of creation
    const float* center() const { return center_; }
    const float* first_center() const { return first_center_; }
    uint64_t creates() const { return creates_; }
    uint64_t deletes() const { return deletes_; }
    uint64_t moves() const { return moves_; }
    uint64_t teleports() const { return teleports_; }

    static const uint32_t kSphere = 2;  // the pool's third mesh

private:
    double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
    uint32_t pick(uint32_t n) { return uint32_t(std::uniform_int_distribution<uint32_t>(0, n - 1)(rng_)); }
    Placement random_static();
    void change_statics(bx_context* ctx);
    void move_center(uint32_t frame);

    const Pool& pool_;
    const ScenarioShape shape_;
    std::mt19937_64 rng_;
    const float v_;  // finest voxel
    const bool fixed_center_, no_dynamic_;
    std::vector<Placement> statics_;
    float first_center_[3] = {0, 0, 0};
    float center_[3] = {0, 0, 0};
    float before_teleport_[3] = {0, 0, 0};
    bool away_ = false;
    uint32_t next_teleport_ = 0;
    uint32_t n_dynamic_ = 1;
    uint64_t creates_ = 0, deletes_ = 0, moves_ = 0, teleports_ = 0;
};

}  // namespace bxlab

#endif
