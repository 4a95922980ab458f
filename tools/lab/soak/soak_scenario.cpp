// soak_scenario.cpp - the soak's frames (soak_scenario.h).
#include "soak_scenario.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "brixel_conformance/check.h"

namespace bxlab {

using bxc::check;

ScenarioShape normal_shape() { return ScenarioShape(); }

ScenarioShape harsh_shape() {
    ScenarioShape s;
    s.initial_statics = 56;
    s.max_statics = kMaxInstances - kCascades - 1;  // with the dynamic instances, one below max_instances
    s.brick_budget_divisor = 10;
    s.atlas_factor = 1.1;
    s.measure_peak = true;
    s.teleport_onto_meshes = true;
    s.teleport_after = 60;
    s.teleport_spread = 60;
    s.dynamic_per_cascade = true;
    s.max_pending_bound = 16;
    s.min_deferred_bound = 200;
    return s;
}

Budgets timing_budgets(const ScenarioShape& shape) {
    Budgets b;
    b.voxel = 1.0f / 20.0f;
    // The defaults hold the normal shape's 7 initial instances; scaled for more.
    const uint32_t scale = (shape.initial_statics + 6) / 7;
    b.max_triangles *= scale;
    b.max_references *= scale;
    b.max_bricks *= scale;
    b.atlas *= scale;
    return b;
}

SoakBudgets soak_budgets(const ScenarioShape& shape, const Budgets& timing, uint32_t full_bricks,
                         uint32_t peak_bricks) {
    SoakBudgets b{timing, timing};
    b.small.max_bricks = std::max<uint32_t>(64, full_bricks / shape.brick_budget_divisor);
    // 2000 bricks: the dynamic instances' (a sphere of 0.4 and a teapot of 0.35 world units take about 600).
    const double largest =
        peak_bricks ? double(peak_bricks) : double(full_bricks) * shape.max_statics / shape.initial_statics + 2000.0;
    b.small.atlas = std::max<uint32_t>(4096, uint32_t(std::ceil(shape.atlas_factor * largest)));
    // The reference bakes hold the scene even where the soak context's atlas would not.
    b.ample.atlas = std::max<uint32_t>(b.small.atlas, uint32_t(std::ceil(3.0 * largest)));
    b.ample.max_bricks = b.ample.atlas;
    return b;
}

Scenario::Scenario(const Pool& pool, const ScenarioShape& shape, uint64_t seed, float finest_voxel, bool fixed_center,
                   bool no_dynamic)
    : pool_(pool), shape_(shape), rng_(seed), v_(finest_voxel), fixed_center_(fixed_center), no_dynamic_(no_dynamic) {
    for (uint32_t i = 0; i < shape_.initial_statics; ++i) statics_.push_back(random_static());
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
    next_teleport_ = shape_.teleport_after * 3 / 5 + pick(3 * shape_.teleport_spread);  // 150-449
    for (Placement& p : statics_) p.id = pool_.create(ctx, p, BX_INSTANCE_STATIC);
}

void Scenario::change_statics(bx_context* ctx) {
    double r = uni(0, 1);
    if (r < 0.03 && statics_.size() < shape_.max_statics) {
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
        Placement& p = statics_[pick(uint32_t(statics_.size()))];
        for (int a = 0; a < 3; ++a) p.transform[4 * a + 3] += float(uni(-0.4, 0.4));
        pool_.move(ctx, p);  // the same instance, its creation order kept
        ++moves_;
    }
}

// A small step (0..1 finest voxel), flattened vertically; every teleport_after + 0..teleport_spread - 1
// frames (250-349) a teleport of 70-100 finest voxels away (harsh: onto a static instance), or (60% of the
// times it is away) back to where it left.
void Scenario::move_center(uint32_t frame) {
    if (frame == next_teleport_) {
        ++teleports_;
        if (away_ && uni(0, 1) < 0.6) {
            std::memcpy(center_, before_teleport_, sizeof center_);
            away_ = false;
        } else if (shape_.teleport_onto_meshes && !statics_.empty()) {
            if (!away_) std::memcpy(before_teleport_, center_, sizeof center_);
            const Placement& onto = statics_[pick(uint32_t(statics_.size()))];
            for (int a = 0; a < 3; ++a) center_[a] = onto.transform[4 * a + 3];
            away_ = true;
        } else {
            if (!away_) std::memcpy(before_teleport_, center_, sizeof center_);
            double ang = uni(0, 2 * M_PI), dist = v_ * uni(70, 100);
            center_[0] += float(dist * std::cos(ang));
            center_[2] += float(dist * std::sin(ang));
            away_ = true;
        }
        next_teleport_ = frame + shape_.teleport_after + pick(shape_.teleport_spread);
    } else {
        double len = v_ * uni(0, 1), th = uni(0, M_PI), ph = uni(0, 2 * M_PI);
        center_[0] += float(len * std::sin(th) * std::cos(ph));
        center_[1] += float(len * std::cos(th) * 0.3);
        center_[2] += float(len * std::sin(th) * std::sin(ph));
    }
    if (fixed_center_) std::memcpy(center_, first_center_, sizeof center_);
}

// A sphere circling the centre and, while n_dynamic_ is 2 (drawn again every 97 frames), a teapot on a
// circle twice as wide. With dynamic_per_cascade, kCascades of them, the k-th on a circle of radius
// 1.2 x 2^k world units: inside cascade k (half-extent 32 x 2^k finest voxels, 1.6 x 2^k units) and, for
// k > 0, mostly outside cascade k - 1.
std::vector<Placement> Scenario::dynamic_placements(uint32_t frame) const {
    std::vector<Placement> dyn;
    const uint32_t n = shape_.dynamic_per_cascade ? kCascades : n_dynamic_;
    for (uint32_t k = 0; k < n; ++k) {
        double ph = 0.013 * frame + 2.1 * k;
        double radius = shape_.dynamic_per_cascade ? 1.2 * double(1u << k) : 1.2 * (1 + k);
        float t[3] = {center_[0] + float(radius * std::cos(ph)), center_[1] + float(0.4 * std::sin(3 * ph)),
                      center_[2] + float(radius * std::sin(ph))};
        dyn.push_back(place(k % 2 == 0 ? kSphere : 1u, float(ph), k % 2 == 0 ? 0.4f : 0.35f, t));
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
