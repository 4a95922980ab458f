// gpu_budget_gate_test.cpp - budgets and the gate pass (in gpu_passes_test): a brick budget or an atlas too
// small defers work, later updates finish it (also without any readback, the gate deciding on the GPU),
// a freed atlas lets a bake finish, and the stats ring gives the stats of each update without a wait.
#include <cstdint>
#include <cstring>
#include <string>
#include <set>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "gpu_passes_support.h"

using bxtest::add_box;
using bxtest::Baked;
using bxtest::baked;
using bxtest::passes_context_desc;
using bxtest::brick_entries;
using bxtest::BrickRef;
using bxtest::check_tree;
using bxtest::count_entries;
using bxtest::expect_same_content;
using bxtest::f64;
using bxtest::kVoxel;
using bxtest::make_scene;
using bxtest::PassesOther;
using bxtest::TestScene;
using bxtest::world_xyz;

namespace {

// The field of `context` (cascade 0) against a fresh bake of `scenes` at `center` with ample budgets, moved
// there in one jump before its bake: the same bricks, and the context's tree right for its map.
void expect_fresh_bake_at(bxtest::TestContext& context, const float center[3],
                          const std::vector<const TestScene*>& scenes)
{
    std::vector<uint32_t> map = context.voxel_map();
    std::vector<uint8_t> atlas = context.atlas();
    bxtest::TestContext jump(passes_context_desc());
    ASSERT_EQ(bx_set_center(jump.ctx(), center), BX_OK);
    for (const TestScene* s : scenes) jump.add_instance(world_xyz(*s), s->idx);
    jump.bake(2);
    std::vector<uint32_t> jmap = jump.voxel_map();
    std::vector<uint8_t> jatlas = jump.atlas();
    expect_same_content(map, context.view(map, atlas), jmap, jump.view(jmap, jatlas), false);
    bx_cascade_info info = context.info();
    check_tree(map, context.brick_aabbs(), context.tree(),
               glm::uvec3(info.voxel_offset.x, info.voxel_offset.y, info.voxel_offset.z));
}

// The stats ring on the GPU: after each update of a two-cascade bake under a small brick budget (so work is
// deferred and resumed), bx_get_stats gives, for the update just finished and the one before, exactly the
// stats bx_read_stats gave right after it, and per-cascade counts that add up to them. Before its command
// list has run, an update's slot is not ready.
TEST_F(PassesOther, DelayedStatsAreTheSynchronousOnes) {
    TestScene s = make_scene("boxes");
    bxtest::TestContextDesc d = passes_context_desc();
    d.cascade_count = 2;
    d.max_bricks = 256;
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    std::vector<bx_update_stats> sync;
    const auto same = [](const bx_update_stats& a, const bx_update_stats& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    bool deferred = false;
    for (uint32_t u = 1; u <= 8; ++u) {
        SCOPED_TRACE("update " + std::to_string(u));
        sync.push_back(context.update());
        deferred = deferred || sync.back().references_deferred || sync.back().allocation_failures;
        for (uint32_t latency = 0; latency < 2 && latency < u; ++latency) {
            bx_delayed_stats got;
            ASSERT_EQ(bx_get_stats(context.ctx(), latency, &got), BX_OK) << bx_context_last_error(context.ctx());
            EXPECT_EQ(got.update, u - latency);
            EXPECT_TRUE(same(got.total, sync[u - 1 - latency])) << "latency " << latency;
            bx_cascade_stats sum{};
            for (uint32_t c = 0; c < 2; ++c) {
                EXPECT_EQ(got.cascades[c].updated, 1u);
                sum.triangles += got.cascades[c].triangles;
                sum.references += got.cascades[c].references;
                sum.references_deferred += got.cascades[c].references_deferred;
                sum.bricks_allocated += got.cascades[c].bricks_allocated;
                sum.bricks_freed += got.cascades[c].bricks_freed;
                sum.allocation_failures += got.cascades[c].allocation_failures;
            }
            EXPECT_EQ(sum.triangles, got.total.triangles);
            EXPECT_EQ(sum.references, got.total.references);
            EXPECT_EQ(sum.references_deferred, got.total.references_deferred);
            EXPECT_EQ(sum.bricks_allocated, got.total.bricks_allocated);
            EXPECT_EQ(sum.bricks_freed, got.total.bricks_freed);
            EXPECT_EQ(sum.allocation_failures, got.total.allocation_failures);
            if (latency == 0 && u == 1) {
                EXPECT_GT(got.cascades[0].triangles, 0u);
                EXPECT_GT(got.cascades[1].triangles, 0u);
            }
        }
    }
    EXPECT_TRUE(deferred) << "the budget deferred work";
    bx_delayed_stats last;
    ASSERT_EQ(bx_get_stats(context.ctx(), 0, &last), BX_OK);
    EXPECT_EQ(last.cascades[0].pending + last.cascades[1].pending, 0u) << "the bake finished within 8 updates";

    // Recorded, not yet submitted: its slot still holds the update of 4 before.
    const bxc::GpuHost& host = bxtest::gpu()->host();
    void* cmd = host.begin(host.user);
    ASSERT_NE(cmd, nullptr);
    ASSERT_EQ(bx_update(context.ctx(), cmd), BX_OK);
    bx_delayed_stats early;
    EXPECT_EQ(bx_get_stats(context.ctx(), 0, &early), BX_ERROR_NOT_READY);
    ASSERT_EQ(host.submit_wait(host.user, cmd), BX_OK);
    ASSERT_EQ(bx_get_stats(context.ctx(), 0, &early), BX_OK) << bx_context_last_error(context.ctx());
    EXPECT_EQ(early.update, 9u);
}

// Budgets: a brick budget below the scene's brick count defers work; later updates (stats read in between,
// see bx_update) finish the bake, with the same result per voxel as one update with an ample budget.
TEST_F(PassesOther, BrickBudgetDefersAndLaterUpdatesFinish) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    size_t total = brick_entries(ref.map).size();
    ASSERT_GT(total, 600u);
    bxtest::TestContextDesc d = passes_context_desc();
    d.max_bricks = 256;
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    bx_update_stats first = context.update();
    std::vector<uint32_t> map1 = context.voxel_map();
    EXPECT_GT(first.allocation_failures, 0u);
    EXPECT_EQ(first.references_deferred, 0u);
    EXPECT_LE(brick_entries(map1).size(), 256u);
    EXPECT_EQ(first.bricks_in_use, brick_entries(map1).size());
    // Every voxel over the budget stays UNBUILT and is counted once.
    EXPECT_EQ(count_entries(map1, BX_VOXEL_UNBUILT), first.allocation_failures);
    EXPECT_EQ(count_entries(map1, BX_VOXEL_UNBUILT) + brick_entries(map1).size(), total);
    uint32_t updates = 1;
    bx_update_stats last = first;
    const uint32_t limit = uint32_t((total + 255) / 256) + 2;
    while ((last.allocation_failures || last.references_deferred) && updates < limit) {
        last = context.update();
        ++updates;
    }
    EXPECT_EQ(last.allocation_failures, 0u) << "still deferred after " << updates << " updates";
    EXPECT_LE(updates, uint32_t((total + 255) / 256) + 1);
    std::vector<uint32_t> map = context.voxel_map();
    std::vector<uint8_t> atlas = context.atlas();
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u);
    EXPECT_EQ(last.bricks_in_use, total);
    std::set<uint32_t> ids;
    for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
    expect_same_content(map, context.view(map, atlas), ref.map, ref.view(), false);
    check_tree(map, context.brick_aabbs(), context.tree());
}

// The build box: the voxels a brick budget leaves unbuilt stay in the cascade's pending box on the GPU, which
// each later build visits, moved by the scrolls since, besides the voxels that build invalidates itself (the
// slab a scroll brings in, a new instance's box). Work deferred while the grid scrolls one voxel per update
// and a small instance is added is finished, with the bricks of a fresh bake at the final centre; with the
// stats read after each update (so the SDK knows when nothing is left and transforms only the instances
// that reach the invalidated voxels) and without.
TEST_F(PassesOther, DeferredWorkIsFinishedAcrossScrollsAndChanges) {
    TestScene s = make_scene("boxes");
    const std::vector<float> xyz = world_xyz(s);
    TestScene extra;  // a small box away from the two
    add_box(extra, {f64(50, 17), f64(8, 29), f64(40, 11)}, {f64(53, 41), f64(11, 23), f64(44, 5)});
    const std::vector<float> extra_xyz = world_xyz(extra);
    for (bool read_stats : {true, false}) {
        SCOPED_TRACE(read_stats ? "stats read after each update" : "stats never read");
        bxtest::TestContextDesc d = passes_context_desc();
        d.max_bricks = 96;
        bxtest::TestContext context(d);
        context.add_instance(xyz, s.idx);
        bx_update_stats st = context.update();
        ASSERT_GT(st.allocation_failures, 0u) << "the budget defers work";
        int at = 0;  // grid position along x, voxels from the first centre
        uint32_t deferring = 0;
        for (uint32_t u = 1; u <= 24; ++u) {
            at += u % 3 == 0 ? -1 : 1;
            const float center[3] = {at * kVoxel, 0.0f, 0.0f};
            ASSERT_EQ(bx_set_center(context.ctx(), center), BX_OK);
            if (u == 3) context.add_instance(extra_xyz, extra.idx);
            if (read_stats) {
                st = context.update();
                if (st.allocation_failures) deferring = u;
            } else {
                context.update_no_stats();
            }
        }
        if (read_stats) {
            EXPECT_GE(deferring, 4u) << "work was still deferred after the instance was added";
            EXPECT_LT(deferring, 20u) << "the last updates scroll with nothing deferred";
        }
        std::vector<uint32_t> map = context.voxel_map();
        EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u) << "unbuilt voxels that no build visits";
        std::set<uint32_t> ids;
        for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
        const float center[3] = {at * kVoxel, 0.0f, 0.0f};
        expect_fresh_bake_at(context, center, {&s, &extra});
    }
}

// A split build (brixel.h, max_triangles_per_update): with a triangle buffer smaller than the scene (the
// two boxes hold 24 triangles), each update builds the part of the cascade whose triangles fit, whole slabs
// (13: one box at a time), rows of a slab (8) or voxels of a row (6: about one face's triangles), and later
// updates finish it: the same field as a bake that held every triangle, with every voxel built. The boxes
// as one instance and as one instance each (the counts of rows and voxels are indirect dispatches, one per
// instance, that build_args gives groups to only when it goes on to that level).
TEST_F(PassesOther, ASplitBuildBakesOverSeveralUpdatesToTheFullField) {
    TestScene s = make_scene("boxes");
    ASSERT_EQ(s.idx.size(), 72u);
    const Baked& ref = baked("boxes");
    const std::vector<uint32_t> first_box(s.idx.begin(), s.idx.begin() + 36), second_box(s.idx.begin() + 36, s.idx.end());
    for (uint32_t budget : {13u, 8u, 6u}) for (bool per_box : {false, true}) {
        SCOPED_TRACE("max_triangles_per_update " + std::to_string(budget) + (per_box ? ", one instance per box" : ""));
        bxtest::TestContextDesc d = passes_context_desc();
        d.max_triangles = budget;
        bxtest::TestContext context(d);
        if (per_box) {
            context.add_instance(world_xyz(s), first_box);
            context.add_instance(world_xyz(s), second_box);
        } else {
            context.add_instance(world_xyz(s), s.idx);
        }
        bx_update_stats first = context.update();
        EXPECT_GT(first.triangles_deferred, 0u);
        EXPECT_LE(first.triangles, budget) << "voxelized: at most the buffer";
        EXPECT_GT(count_entries(context.voxel_map(), BX_VOXEL_UNBUILT), 0u) << "the first update leaves a part";
        uint32_t updates = 1;
        bx_update_stats last = first;
        while ((last.triangles_deferred || last.allocation_failures || last.references_deferred) && updates < 400) {
            last = context.update();
            EXPECT_LE(last.triangles, budget);
            ++updates;
        }
        EXPECT_EQ(last.triangles_deferred, 0u) << "still deferred after " << updates << " updates";
        EXPECT_GE(updates, 2u);
        std::vector<uint32_t> map = context.voxel_map();
        std::vector<uint8_t> atlas = context.atlas();
        EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u);
        std::set<uint32_t> ids;
        for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
        expect_same_content(map, context.view(map, atlas), ref.map, ref.view(), false);
        check_tree(map, context.brick_aabbs(), context.tree());
        // Finished: another update builds nothing.
        bx_update_stats again = context.update();
        EXPECT_EQ(again.triangles, 0u);
        EXPECT_EQ(again.triangles_deferred, 0u);
    }
}

// Split builds while the grid scrolls on all three axes (moving the pending box and its first voxel) and an
// instance is added: the work is finished, with the bricks of a fresh bake at the final centre.
TEST_F(PassesOther, SplitBuildsFinishAcrossScrollsAndChanges) {
    TestScene s = make_scene("boxes");
    TestScene extra;  // a small box away from the two
    add_box(extra, {f64(50, 17), f64(8, 29), f64(40, 11)}, {f64(53, 41), f64(11, 23), f64(44, 5)});
    bxtest::TestContextDesc d = passes_context_desc();
    d.max_triangles = 7;
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    int at[3] = {0, 0, 0};  // grid position, voxels from the first centre
    uint32_t deferring = 0;
    for (uint32_t u = 1; u <= 150; ++u) {
        if (u <= 12) at[u % 3] += u % 2 ? 1 : -2;
        const float center[3] = {at[0] * kVoxel, at[1] * kVoxel, at[2] * kVoxel};
        ASSERT_EQ(bx_set_center(context.ctx(), center), BX_OK);
        if (u == 4) context.add_instance(world_xyz(extra), extra.idx);
        bx_update_stats st = context.update();
        if (st.triangles_deferred) deferring = u;
    }
    EXPECT_GE(deferring, 12u) << "work was still deferred when the grid stopped";
    EXPECT_LT(deferring, 150u) << "the last updates have nothing deferred";
    EXPECT_EQ(count_entries(context.voxel_map(), BX_VOXEL_UNBUILT), 0u) << "unbuilt voxels that no build visits";
    const float center[3] = {at[0] * kVoxel, at[1] * kVoxel, at[2] * kVoxel};
    expect_fresh_bake_at(context, center, {&s, &extra});
}

// A triangle buffer smaller than what one voxel needs (the first voxel that triangles reach, a box's
// corner, reaches three faces): the split build stops there and stays pending, every update reporting the
// triangles it defers; what it built (voxels no triangle reaches, EMPTY) is right, nothing else changes,
// and the tracer's fallback covers the rest (its voxels stay UNBUILT).
TEST_F(PassesOther, ABufferBelowOneVoxelsTrianglesStaysPending) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    bxtest::TestContextDesc d = passes_context_desc();
    d.max_triangles = 1;
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    bx_update_stats st{};
    for (int u = 0; u < 4; ++u) st = context.update();
    std::vector<uint32_t> map = context.voxel_map();
    bx_update_stats again = context.update();
    EXPECT_EQ(again.triangles_deferred, 24u);
    EXPECT_EQ(again.triangles, 0u) << "nothing fits";
    EXPECT_EQ(again.bricks_in_use, 0u);
    EXPECT_EQ(map, context.voxel_map());
    size_t unbuilt = 0, empty = 0;
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v) {
        if (map[v] == BX_VOXEL_UNBUILT) {
            ++unbuilt;
            continue;
        }
        EXPECT_EQ(map[v], BX_VOXEL_EMPTY) << "voxel " << v;
        EXPECT_EQ(ref.map[v], BX_VOXEL_EMPTY) << "voxel " << v << " is EMPTY but has a brick in a full bake";
        ++empty;
    }
    EXPECT_GT(unbuilt, 0u);
    EXPECT_GT(empty, 0u) << "the slabs before the first triangle are built";
}

// A too-small atlas: allocation failures are reported, the bricks that were built are valid, unique and
// correct, the rest stays UNBUILT; another update changes nothing.
// Cascades share the atlas and are built coarsest first: with an atlas too small for a three-cascade bake,
// the coarsest cascade is complete and the finest is the one left with unbuilt voxels (over which the
// tracer falls back to coarser cascades). The per-cascade stats count each cascade's own shortfall: its
// unbuilt voxels, and pending only where there are some.
TEST_F(PassesOther, ATooSmallAtlasLeavesTheFinestCascadesUnbuiltNotTheCoarsest) {
    TestScene s = make_scene("boxes");
    bxtest::TestContextDesc d = passes_context_desc();
    d.cascade_count = 3;
    auto bricks_per_cascade = [](bxtest::TestContext& c, uint32_t cascade, size_t* unbuilt) {
        std::vector<uint32_t> m(BX_CASCADE_VOXELS);
        EXPECT_EQ(bx_read_voxel_map(c.ctx(), cascade, m.data()), BX_OK);
        if (unbuilt) *unbuilt = count_entries(m, BX_VOXEL_UNBUILT);
        return brick_entries(m).size();
    };
    size_t full[3];
    {
        bxtest::TestContext ample(d);
        ample.add_instance(world_xyz(s), s.idx);
        ample.update();
        for (uint32_t c = 0; c < 3; ++c) full[c] = bricks_per_cascade(ample, c, nullptr);
    }
    ASSERT_GT(full[0], 0u);
    // Room for the two coarser cascades and half of the finest.
    d.atlas_capacity = uint32_t(full[2] + full[1] + full[0] / 2);
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    bx_update_stats st = context.update();
    EXPECT_EQ(st.bricks_in_use, d.atlas_capacity) << "the atlas fills up";
    bx_delayed_stats got;
    ASSERT_EQ(bx_get_stats(context.ctx(), 0, &got), BX_OK) << bx_context_last_error(context.ctx());
    size_t unbuilt[3];
    for (uint32_t c = 0; c < 3; ++c) {
        SCOPED_TRACE("cascade " + std::to_string(c));
        size_t bricks = bricks_per_cascade(context, c, &unbuilt[c]);
        EXPECT_EQ(unbuilt[c], got.cascades[c].allocation_failures);
        EXPECT_EQ(got.cascades[c].pending != 0, unbuilt[c] != 0);
        if (c > 0) {
            EXPECT_EQ(bricks, full[c]) << "a coarser cascade is complete";
        }
    }
    EXPECT_EQ(unbuilt[2] + unbuilt[1], 0u);
    EXPECT_GT(unbuilt[0], 0u) << "the finest cascade waits for bricks";
    EXPECT_EQ(unbuilt[0], st.allocation_failures);
}

TEST_F(PassesOther, TooSmallAtlasFailsCleanly) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    size_t total = brick_entries(ref.map).size();
    bxtest::TestContextDesc d = passes_context_desc();
    d.atlas_capacity = uint32_t(total / 3);
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    bx_update_stats st = context.update();
    std::vector<uint32_t> map = context.voxel_map();
    std::vector<uint8_t> atlas = context.atlas();
    std::vector<BrickRef> bricks = brick_entries(map);
    EXPECT_GT(st.allocation_failures, 0u);
    EXPECT_EQ(bricks.size(), d.atlas_capacity) << "the atlas fills up completely";
    EXPECT_EQ(st.bricks_in_use, bricks.size());
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), st.allocation_failures);
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT) + bricks.size(), total);
    std::set<uint32_t> ids;
    for (const BrickRef& r : bricks) {
        EXPECT_LT(r.brick, d.atlas_capacity);
        EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick << " owned twice";
    }
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v)
        if (map[v] == BX_VOXEL_UNBUILT) {
            EXPECT_TRUE(bxc::is_brick(ref.map[v])) << "voxel " << v << " has no surface";
        }
    expect_same_content(map, context.view(map, atlas), ref.map, ref.view(), true);
    check_tree(map, context.brick_aabbs(), context.tree());
    // The atlas is still full: the next update retries, fails the same way and corrupts nothing.
    bx_update_stats again = context.update();
    EXPECT_EQ(again.allocation_failures, st.allocation_failures);
    EXPECT_EQ(context.voxel_map(), map);
    EXPECT_EQ(context.atlas(), atlas);
}

// Deferred work is resumed without any readback: updates that never read the stats finish a bake over
// budget (the gate pass keeps the build's indirect arguments while the previous update left work), and
// once nothing is left the gate closes: the build voxelizes no triangle and changes nothing.
TEST_F(PassesOther, PendingWorkIsDecidedOnTheGpuWithoutReadback) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    size_t total = brick_entries(ref.map).size();
    bxtest::TestContextDesc d = passes_context_desc();
    d.max_bricks = 256;
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    const uint32_t updates = uint32_t((total + 255) / 256) + 1;
    for (uint32_t u = 0; u < updates; ++u) context.update_no_stats();
    std::vector<uint32_t> map = context.voxel_map();
    std::vector<uint8_t> atlas = context.atlas();
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u) << "unfinished after " << updates << " updates";
    expect_same_content(map, context.view(map, atlas), ref.map, ref.view(), false);
    context.update_no_stats();  // the previous update left nothing: the gate closes
    bx_update_stats st = context.stats();
    EXPECT_EQ(st.triangles, 0u) << "a closed gate voxelizes nothing";
    EXPECT_EQ(st.bricks_allocated, 0u);
    EXPECT_EQ(st.bricks_in_use, total);
    EXPECT_EQ(context.voxel_map(), map);
    EXPECT_EQ(context.atlas(), atlas);
}

// Atlas exhausted, then freed: with two instances and an atlas too small for both, the update reports
// allocation failures and leaves voxels unbuilt; deleting one instance frees its bricks, and the next
// updates finish the other, ending with exactly a fresh bake of it, no leaked or double-owned brick.
TEST_F(PassesOther, AtlasExhaustedThenFreedFinishesTheBake) {
    TestScene s = make_scene("boxes");
    const Baked& ref = baked("boxes");
    size_t total = brick_entries(ref.map).size();
    const double shift[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 5.0 * kVoxel};  // a copy 5 voxels up
    bxtest::TestContextDesc d = passes_context_desc();
    d.atlas_capacity = uint32_t(total + total / 2);  // room for one copy and a half
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    bx_instance_id copy = context.add_instance(world_xyz(s), s.idx, shift);
    bx_update_stats st = context.update();
    EXPECT_GT(st.allocation_failures, 0u) << "the atlas is exhausted";
    EXPECT_EQ(st.bricks_in_use, d.atlas_capacity);
    ASSERT_EQ(bx_instance_destroy(context.ctx(), copy), BX_OK);
    context.bake(4, &st);
    std::vector<uint32_t> map = context.voxel_map();
    std::vector<uint8_t> atlas = context.atlas();
    EXPECT_EQ(st.allocation_failures, 0u);
    EXPECT_EQ(count_entries(map, BX_VOXEL_UNBUILT), 0u);
    EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
    std::set<uint32_t> ids;
    for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
    expect_same_content(map, context.view(map, atlas), ref.map, ref.view(), false);
}

}  // namespace
