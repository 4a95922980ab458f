// soak_scenario.cpp - the soak's frames (soak_scenario.h).
#include "soak_scenario.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "brixel_conformance/check.h"

namespace bxlab {

using bxc::check;

Budgets timing_budgets() {
    Budgets b;
    b.voxel = 1.0f / 20.0f;
    return b;
}

SoakBudgets soak_budgets(const Budgets& timing, uint32_t full_bricks) {
    SoakBudgets b{timing, timing};
    b.small.max_bricks = std::max<uint32_t>(64, full_bricks / 3);
    // 3x what the largest static scene needs (kMaxStatic instances, scaled from the initial ones) plus dynamics.
    b.small.atlas = std::max<uint32_t>(4096, 3 * (full_bricks * kMaxStatic / kInitialStatic + 2000));
    b.ample.atlas = b.small.atlas;
    b.ample.max_bricks = b.small.atlas;
    return b;
}

Scenario::Scenario(const Pool& pool, uint64_t seed, float finest_voxel, bool fixed_center, bool no_dynamic)
    : pool_(pool), rng_(seed), v_(finest_voxel), fixed_center_(fixed_center), no_dynamic_(no_dynamic) {
    for (uint32_t i = 0; i < kInitialStatic; ++i) statics_.push_back(random_static());
    // The first one sits at the centre, so the finest cascade holds a bunny from the start.
    const float t[3] = {0, 0, 0};
    statics_[0] = place(0, 0.3f, 1.0f, t);
    std::memcpy(center_, first_center_, sizeof center_);
}

// Static instances live in a box of +-4.5 world units (90 finest voxels) around the first centre.
Placement Scenario::random_static() {
    uint32_t mesh = pick(3);
    float t[3] = {float(uni(-4.5, 4.5)), float(uni(-1.5, 1.5)), float(uni(-4.5, 4.5))};
    return place(mesh, float(uni(0, 2 * M_PI)), float(uni(0.6, 1.3)), t);
}

void Scenario::start(bx_context* ctx) {
    next_teleport_ = 150 + pick(300);
    for (Placement& p : statics_) p.id = pool_.create(ctx, p, BX_INSTANCE_STATIC);
}

void Scenario::change_statics(bx_context* ctx) {
    double r = uni(0, 1);
    if (r < 0.03 && statics_.size() < kMaxStatic) {
        Placement p = random_static();
        p.id = pool_.create(ctx, p, BX_INSTANCE_STATIC);
        statics_.push_back(p);
        ++creates_;
    } else if (r < 0.05 && !statics_.empty()) {
        uint32_t k = pick(uint32_t(statics_.size()));
        check(bx_instance_destroy(ctx, statics_[k].id), "bx_instance_destroy", ctx);
        statics_.erase(statics_.begin() + k);
        ++deletes_;
    } else if (r < 0.08 && !statics_.empty()) {
        uint32_t k = pick(uint32_t(statics_.size()));
        check(bx_instance_destroy(ctx, statics_[k].id), "bx_instance_destroy", ctx);
        Placement p = statics_[k];
        for (int a = 0; a < 3; ++a) p.transform[4 * a + 3] += float(uni(-0.4, 0.4));
        p.id = pool_.create(ctx, p, BX_INSTANCE_STATIC);
        statics_.erase(statics_.begin() + k);
        statics_.push_back(p);  // order of creation, as the reference gets them
        ++moves_;
    }
}

// A small step (0..1 finest voxel), flattened vertically; every 250-350 frames a teleport of 70-100
// finest voxels away, or (60% of the times it is away) back to where it left.
void Scenario::move_center(uint32_t frame) {
    if (frame == next_teleport_) {
        ++teleports_;
        if (away_ && uni(0, 1) < 0.6) {
            std::memcpy(center_, before_teleport_, sizeof center_);
            away_ = false;
        } else {
            if (!away_) std::memcpy(before_teleport_, center_, sizeof center_);
            double ang = uni(0, 2 * M_PI), dist = v_ * uni(70, 100);
            center_[0] += float(dist * std::cos(ang));
            center_[2] += float(dist * std::sin(ang));
            away_ = true;
        }
        next_teleport_ = frame + 250 + pick(100);
    } else {
        double len = v_ * uni(0, 1), th = uni(0, M_PI), ph = uni(0, 2 * M_PI);
        center_[0] += float(len * std::sin(th) * std::cos(ph));
        center_[1] += float(len * std::cos(th) * 0.3);
        center_[2] += float(len * std::sin(th) * std::sin(ph));
    }
    if (fixed_center_) std::memcpy(center_, first_center_, sizeof center_);
}

// A sphere circling the centre and, while n_dynamic_ is 2 (drawn again every 97 frames), a teapot on a
// circle twice as wide.
std::vector<Placement> Scenario::dynamic_placements(uint32_t frame) const {
    std::vector<Placement> dyn;
    for (uint32_t k = 0; k < n_dynamic_; ++k) {
        double ph = 0.013 * frame + 2.1 * k;
        float t[3] = {center_[0] + float(1.2 * std::cos(ph) * (1 + k)), center_[1] + float(0.4 * std::sin(3 * ph)),
                      center_[2] + float(1.2 * std::sin(ph) * (1 + k))};
        dyn.push_back(place(k == 0 ? kSphere : 1u, float(ph), k == 0 ? 0.4f : 0.35f, t));
    }
    return dyn;
}

std::vector<Placement> Scenario::frame(bx_context* ctx, uint32_t frame) {
    change_statics(ctx);
    move_center(frame);
    check(bx_set_center(ctx, center_), "bx_set_center", ctx);
    if (frame % 97 == 0) n_dynamic_ = 1 + pick(2);
    std::vector<Placement> dyn = dynamic_placements(frame);
    if (no_dynamic_) dyn.clear();
    for (const Placement& p : dyn) pool_.create(ctx, p, BX_INSTANCE_DYNAMIC);
    return dyn;
}

}  // namespace bxlab
