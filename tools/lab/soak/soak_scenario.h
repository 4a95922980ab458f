// soak_scenario.h - what happens to the soak context frame by frame: static instances of the pool are
// created, deleted and moved at random frames, the centre takes small steps and teleports away and back,
// 1-2 dynamic instances circle the centre, and the brick budget is small enough that work is deferred.
// Every random draw comes from one generator seeded by SoakOptions.seed, in a fixed order, so a seed
// gives the same frames on every run.
#ifndef BRIXEL_LAB_SOAK_SCENARIO_H
#define BRIXEL_LAB_SOAK_SCENARIO_H

#include <cstdint>
#include <random>
#include <vector>

#include "soak_world.h"

namespace bxlab {

const uint32_t kMaxStatic = 12;     // static instances at most
const uint32_t kInitialStatic = 7;  // static instances at frame 0

// The budgets of the timing context: the bunny (unit extent at scale 1) spans ~20 finest voxels.
Budgets timing_budgets();

// The soak context's budgets (a brick budget of a third of a full bake of the initial scene, full_bricks
// bricks) and the reference bakes' (ample: nothing deferred), both with an atlas for the largest scene.
struct SoakBudgets {
    Budgets small, ample;
};
SoakBudgets soak_budgets(const Budgets& timing, uint32_t full_bricks);

class Scenario {
public:
    // Draws the initial static instances. fixed_center keeps the centre still and no_dynamic leaves the
    // dynamic instances out (debugging knobs: the random draws stay the same).
    Scenario(const Pool& pool, uint64_t seed, float finest_voxel, bool fixed_center, bool no_dynamic);

    // Creates the static instances in ctx, the soak context (centre first_center()), and draws the first
    // teleport frame.
    void start(bx_context* ctx);
    // Frame `frame` (1, 2, ...) on ctx: the static changes, the centre's move (bx_set_center) and this
    // frame's dynamic instances (created in ctx); returns those dynamic instances.
    std::vector<Placement> frame(bx_context* ctx, uint32_t frame);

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
    std::vector<Placement> dynamic_placements(uint32_t frame) const;

    const Pool& pool_;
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
