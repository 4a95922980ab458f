// gpu_invalidate_test.cpp - invalidate and caching (in gpu_passes_test): dynamic instances, which instances
// a cascade holds, created and deleted instances rebuilding only what they touch, an unchanged update,
// and scrolling (only the slabs that enter the grid are rebuilt), each against a fresh bake.
#include <random>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "gpu_passes_support.h"

using bxtest::Baked;
using bxtest::baked;
using bxtest::passes_context_desc;
using bxtest::brick_entries;
using bxtest::BrickRef;
using bxtest::check_tree;
using bxtest::count_entries;
using bxtest::expect_same_content;
using bxtest::add_box;
using bxtest::f64;
using bxtest::kRes;
using bxtest::kVoxel;
using bxtest::make_scene;
using bxtest::PassesOther;
using bxtest::TestScene;
using bxtest::world_xyz;

namespace {

// Dynamic instances last one update and are merged with the static ones: a cascade holding both shows,
// after each update, exactly the field of a fresh bake of the static instance plus the dynamic instance
// where it is now; when the dynamic instance is not re-created, the next update shows the static one only.
TEST_F(PassesOther, DynamicInstanceMovesAndExpires) {
    TestScene s = make_scene("boxes");
    TestScene t = make_scene("triangle");
    const Baked& ref_static = baked("boxes");
    bxtest::TestContextDesc d = passes_context_desc();
    d.cascade_flags = BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC;
    bxtest::TestContext context(d);
    context.add_instance(world_xyz(s), s.idx);
    context.bake(4);
    for (int frame = 0; frame < 3; ++frame) {
        const double step = 2.5 * frame * kVoxel;  // the dynamic triangle moves 2.5 voxels per frame
        const double move[12] = {1, 0, 0, step, 0, 1, 0, 0.5 * step, 0, 0, 1, 0};
        bx_instance_id dyn = context.add_instance(world_xyz(t), t.idx, move, 0, BX_INSTANCE_DYNAMIC);
        context.update();
        EXPECT_EQ(bx_instance_destroy(context.ctx(), dyn), BX_ERROR_UNKNOWN_ID)
            << "a dynamic instance lasts one update";
        std::vector<uint32_t> map = context.voxel_map();
        std::vector<uint8_t> atlas = context.atlas();
        bxtest::TestContext ref(passes_context_desc());
        ref.add_instance(world_xyz(s), s.idx);
        ref.add_instance(world_xyz(t), t.idx, move);
        ref.bake(4);
        std::vector<uint32_t> ref_map = ref.voxel_map();
        std::vector<uint8_t> ref_atlas = ref.atlas();
        SCOPED_TRACE("frame " + std::to_string(frame));
        expect_same_content(map, context.view(map, atlas), ref_map, ref.view(ref_map, ref_atlas), false);
        bx_update_stats st = context.stats();
        EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
    }
    context.update();  // no dynamic instance this time
    std::vector<uint32_t> map = context.voxel_map();
    std::vector<uint8_t> atlas = context.atlas();
    expect_same_content(map, context.view(map, atlas), ref_static.map, ref_static.view(), false);
    check_tree(map, context.brick_aabbs(), context.tree());
}

// A cascade that holds static instances only ignores dynamic ones (and the other way round).
TEST_F(PassesOther, CascadesHoldOnlyTheirKindOfInstance) {
    TestScene s = make_scene("boxes");
    const Baked& ref_static = baked("boxes");
    bxtest::TestContextDesc d = passes_context_desc();
    bxtest::TestContext static_only(d);
    static_only.add_instance(world_xyz(s), s.idx);
    static_only.add_instance(world_xyz(s), s.idx, nullptr, 0, BX_INSTANCE_DYNAMIC);
    static_only.bake(4);
    std::vector<uint32_t> map = static_only.voxel_map();
    std::vector<uint8_t> atlas = static_only.atlas();
    expect_same_content(map, static_only.view(map, atlas), ref_static.map, ref_static.view(), false);
    d.cascade_flags = BX_CASCADE_DYNAMIC;
    bxtest::TestContext dynamic_only(d);
    dynamic_only.add_instance(world_xyz(s), s.idx);
    dynamic_only.bake(4);
    EXPECT_TRUE(brick_entries(dynamic_only.voxel_map()).empty()) << "a dynamic-only cascade ignores static instances";
}

// Scrolling: moving the centre moves the grid by whole voxels; storage scrolls toroidally and only the
// slabs that enter the grid are rebuilt. After every move the cascade holds, per logical voxel, the same
// bricks as a fresh context created at the first centre and moved there in one jump (same frame), and
// traces like a context created at the new centre directly (other frame: within 0.1 brixel, float
// rounding of the frame). Moves: one voxel along each axis both ways, a diagonal move, a teleport away
// (the scene leaves the grid) and one back.
TEST_F(PassesOther, ScrollingMatchesAFreshBakeAtTheNewCentre) {
    TestScene s = make_scene("boxes");
    const std::vector<float> xyz = world_xyz(s);
    // Two large tilted planes (world units; the grid spans 16 x 16 x 16 around the centre) reach past every
    // face of the grid, so every slab that scrolls in or out holds surface; tilted, so no two voxels hold
    // the same brick (a brick left over from the slab that scrolled out cannot pass for the new one).
    auto zp = [](float x, float y) { return 2.3f + 0.05f * x + 0.03f * y; };
    auto xp = [](float y, float z) { return 1.3f + 0.04f * y + 0.02f * z; };
    const std::vector<float> planes = {-30, -30, zp(-30, -30), 30, -30, zp(30, -30), 30, 30, zp(30, 30),
                                       -30, 30, zp(-30, 30), xp(-30, -30), -30, -30, xp(30, -30), 30, -30,
                                       xp(30, 30), 30, 30, xp(-30, 30), -30, 30};
    const std::vector<uint32_t> plane_idx = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
    bxtest::TestContextDesc big = passes_context_desc();  // the planes need ~8300 bricks
    big.max_bricks = 16384;
    big.atlas_capacity = 16384;
    bxtest::TestContext context(big);
    context.add_instance(xyz, s.idx);
    context.add_instance(planes, plane_idx);
    context.bake(4);
    const int moves[][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                            {5, -3, 2}, {100, 0, 0}, {-100, 0, 0}};
    int at[3] = {0, 0, 0};  // grid position in voxels from the first centre
    for (const auto& m : moves) {
        for (int i = 0; i < 3; ++i) at[i] += m[i];
        SCOPED_TRACE("grid moved to (" + std::to_string(at[0]) + ", " + std::to_string(at[1]) + ", " +
                     std::to_string(at[2]) + ") voxels");
        const float center[3] = {at[0] * kVoxel, at[1] * kVoxel, at[2] * kVoxel};
        ASSERT_EQ(bx_set_center(context.ctx(), center), BX_OK);
        bx_update_stats st = context.update();
        EXPECT_EQ(st.allocation_failures, 0u);
        std::vector<uint32_t> map = context.voxel_map();
        std::vector<uint8_t> atlas = context.atlas();
        EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
        std::set<uint32_t> ids;
        for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
        bxtest::TestContext jump(big);  // created at the first centre, moved in one jump before its bake
        ASSERT_EQ(bx_set_center(jump.ctx(), center), BX_OK);
        jump.add_instance(xyz, s.idx);
        jump.add_instance(planes, plane_idx);
        jump.bake(4);
        std::vector<uint32_t> jmap = jump.voxel_map();
        std::vector<uint8_t> jatlas = jump.atlas();
        expect_same_content(map, context.view(map, atlas), jmap, jump.view(jmap, jatlas), false);
        bx_cascade_info info = context.info();
        if (!brick_entries(map).empty())
            check_tree(map, context.brick_aabbs(), context.tree(),
                       glm::uvec3(info.voxel_offset.x, info.voxel_offset.y, info.voxel_offset.z));
        // Trace against a context baked at the new centre in its own frame.
        bxtest::TestContextDesc d = big;
        for (int i = 0; i < 3; ++i) d.center[i] = center[i];
        bxtest::TestContext direct(d);
        direct.add_instance(xyz, s.idx);
        direct.add_instance(planes, plane_idx);
        direct.bake(4);
        std::vector<bx_ray> rays;
        for (int k = 0; k < 400; ++k) {  // rays across the grid, seeded by k
            bx_ray r{};
            r.origin = {center[0] - 7.5f, center[1] + 0.037f * (k % 20) - 0.4f, center[2] + 0.041f * (k / 20) - 0.4f};
            r.direction = {1.0f, 0.05f * ((k % 7) - 3), 0.04f * ((k % 5) - 2)};
            r.t_min = 0;
            r.t_max = 15.0f;
            rays.push_back(r);
        }
        std::vector<bx_hit> a = context.trace(rays), b = direct.trace(rays);
        size_t both = 0, differ = 0;
        for (size_t k = 0; k < rays.size(); ++k) {
            if ((a[k].t >= 0) != (b[k].t >= 0)) ++differ;
            if (a[k].t >= 0 && b[k].t >= 0) {
                ++both;
                EXPECT_NEAR(a[k].t, b[k].t, 0.1 * kVoxel / 7) << "ray " << k;  // 0.1 brixel
            }
        }
        EXPECT_EQ(differ, 0u) << "rays that hit in one context and miss in the other";
        if (at[0] < 50) {  // not after the teleport away
            EXPECT_GT(both, 50u) << "rays that hit the boxes in both";
        }
    }
}

// A brick depends only on where it is: two contexts whose grids sit at different places in the same
// frame hold the same bricks where they overlap. The triangles are small and each has its largest (or its
// smallest) coordinate on every axis within a few float steps of a voxel's face grown by the gather's reach,
// where the choice of the candidate voxels is decided by rounding; the second grid is 20 voxels lower on
// every axis, so a frame coordinate minus its origin is rounded differently (one float binade up).
TEST_F(PassesOther, BricksDependOnlyOnWhereTheyAreNotOnTheGridsPlace) {
    const double grow = double(BX_GATHER_GROW_VOXELS);
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> cell(2, 40);
    std::uniform_real_distribution<double> hair(-8e-6, 8e-6), size(0.05, 0.4);
    // Frame voxel coordinates of both contexts (anchored at the same lattice point: centre 0 and -5 world).
    auto world = [](double frame) { return float(frame * double(kVoxel) - 8.0); };
    std::vector<float> xyz;
    std::vector<uint32_t> idx;
    for (int t = 0; t < 1500; ++t) {
        const bool upper = t % 2 == 0;  // the corner is the triangle's largest coordinate, else its smallest
        const double sgn = upper ? -1.0 : 1.0;
        double corner[3];
        for (int k = 0; k < 3; ++k) corner[k] = (upper ? cell(rng) - grow : cell(rng) + 1 + grow) + hair(rng);
        const double d1[3] = {size(rng), 0.3 * size(rng), 0.2 * size(rng)};
        const double d2[3] = {0.2 * size(rng), size(rng), 0.3 * size(rng)};
        for (int k = 0; k < 3; ++k) xyz.push_back(world(corner[k]));
        for (int k = 0; k < 3; ++k) xyz.push_back(world(corner[k] + sgn * d1[k]));
        for (int k = 0; k < 3; ++k) xyz.push_back(world(corner[k] + sgn * d2[k]));
        for (uint32_t k = 0; k < 3; ++k) idx.push_back(uint32_t(3 * t) + k);
    }
    bxtest::TestContextDesc d = passes_context_desc();
    d.max_bricks = 16384;
    d.atlas_capacity = 16384;
    bxtest::TestContext a(d);
    const int shift = 20;
    for (int k = 0; k < 3; ++k) d.center[k] = -float(shift) * kVoxel;
    bxtest::TestContext b(d);
    a.add_instance(xyz, idx);
    b.add_instance(xyz, idx);
    a.bake(4);
    b.bake(4);
    const std::vector<uint32_t> map_a = a.voxel_map(), map_b = b.voxel_map();
    const std::vector<uint8_t> atlas_a = a.atlas(), atlas_b = b.atlas();
    const bxc::FieldView va = a.view(map_a, atlas_a), vb = b.view(map_b, atlas_b);
    const bx_cascade_info ia = a.info(), ib = b.info();
    ASSERT_FLOAT_EQ(ia.grid_min.x - ib.grid_min.x, float(shift) * kVoxel) << "the grids are 20 voxels apart";
    size_t compared = 0, class_diff = 0, content_diff = 0;
    std::string first;
    for (uint32_t z = 0; z + shift < kRes; ++z)
        for (uint32_t y = 0; y + shift < kRes; ++y)
            for (uint32_t x = 0; x + shift < kRes; ++x) {
                const uint32_t ea = map_a[(z * kRes + y) * kRes + x];
                const uint32_t eb = map_b[((z + shift) * kRes + y + shift) * kRes + x + shift];
                const bool ba = bxc::is_brick(ea), bb = bxc::is_brick(eb);
                bool same = ba == bb && (ba || ea == eb);
                if (!same) ++class_diff;
                if (same && ba) {
                    ++compared;
                    for (uint32_t s = 0; s < BX_BRICK_SAMPLES && same; ++s)
                        same = va.texel(ea, s % 8, s / 8 % 8, s / 64) == vb.texel(eb, s % 8, s / 8 % 8, s / 64);
                    if (!same) ++content_diff;
                }
                if (!same && first.empty())
                    first = std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(z);
            }
    EXPECT_GT(compared, 1000u);
    EXPECT_EQ(class_diff, 0u) << "voxels built differently, first (" << first << ") of the first grid";
    EXPECT_EQ(content_diff, 0u) << "bricks with different content, first (" << first << ") of the first grid";
}

// Static caching with invalidation ("a cat without a head"): creating an instance on a built cascade
// rebuilds only the voxels its AABB touches, from all instances; deleting it rebuilds them again. Either
// way the result equals a fresh bake of the same instances, voxel by voxel (placement may differ), and
// no brick leaks or is owned twice. The second instance is the first one moved by (3.5, 2.25, 1.75)
// voxels, so the two overlap partly (their grown boxes share voxels) and far voxels stay cached.
TEST_F(PassesOther, CreateAndDeleteInvalidateOnlyWhatTheyTouch) {
    TestScene s = make_scene("boxes");
    const Baked& ref_a = baked("boxes");
    const double shift[12] = {1, 0, 0, 3.5 * kVoxel, 0, 1, 0, 2.25 * kVoxel, 0, 0, 1, 1.75 * kVoxel};
    // Reference: a fresh context that sees both instances before its first update.
    bxtest::TestContext ref_ab(passes_context_desc());
    ref_ab.add_instance(world_xyz(s), s.idx);
    ref_ab.add_instance(world_xyz(s), s.idx, shift);
    ref_ab.bake(4);
    std::vector<uint32_t> map_ab = ref_ab.voxel_map();
    std::vector<uint8_t> atlas_ab = ref_ab.atlas();

    bxtest::TestContext context(passes_context_desc());
    context.add_instance(world_xyz(s), s.idx);
    context.bake(4);
    size_t bricks_a = brick_entries(context.voxel_map()).size();
    bx_instance_id b = context.add_instance(world_xyz(s), s.idx, shift);
    bx_update_stats st = context.update();
    std::vector<uint32_t> map = context.voxel_map();
    std::vector<uint8_t> atlas = context.atlas();
    EXPECT_GT(st.bricks_invalidated, 0u) << "voxels under the new instance were rebuilt";
    EXPECT_LT(st.bricks_invalidated, bricks_a) << "voxels far from it stayed cached";
    EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
    std::set<uint32_t> ids;
    for (const BrickRef& r : brick_entries(map)) EXPECT_TRUE(ids.insert(r.brick).second) << "brick " << r.brick;
    expect_same_content(map, context.view(map, atlas), map_ab, ref_ab.view(map_ab, atlas_ab), false);
    check_tree(map, context.brick_aabbs(), context.tree());

    ASSERT_EQ(bx_instance_destroy(context.ctx(), b), BX_OK);
    EXPECT_EQ(bx_instance_destroy(context.ctx(), b), BX_ERROR_UNKNOWN_ID) << "deleted twice";
    st = context.update();
    map = context.voxel_map();
    atlas = context.atlas();
    EXPECT_GT(st.bricks_invalidated, 0u);
    EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";
    expect_same_content(map, context.view(map, atlas), ref_a.map, ref_a.view(), false);
    check_tree(map, context.brick_aabbs(), context.tree());
}

// A move (bx_instance_set_transform) of a small box between the two boxes of "boxes" rebuilds only the
// voxels near its old and new AABB: every voxel map entry farther than a voxel from both boxes keeps its
// brick (cached, not rebuilt), and the field equals a fresh bake with the box at its new place.
TEST_F(PassesOther, MoveRebuildsOnlyItsTwoBoxesAndMatchesAFreshBake) {
    TestScene s = make_scene("boxes");
    TestScene m;
    add_box(m, {f64(24, 19), f64(24, 13), f64(24, 7)}, {f64(27, 37), f64(27, 33), f64(27, 29)});
    const std::vector<float> box = world_xyz(m);
    const double before[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    const double after[12] = {1, 0, 0, 2.5 * kVoxel, 0, 1, 0, 1.25 * kVoxel, 0, 0, 1, 0.75 * kVoxel};

    bxtest::TestContext context(passes_context_desc());
    context.add_instance(world_xyz(s), s.idx);
    const bx_instance_id moved = context.add_instance(box, m.idx, before);
    context.bake(4);
    const std::vector<uint32_t> map_before = context.voxel_map();
    float transform[12], lo[2][3], hi[2][3];
    for (int i = 0; i < 12; ++i) transform[i] = float(before[i]);
    bxtest::world_aabb(box, m.idx, transform, lo[0], hi[0]);
    for (int i = 0; i < 12; ++i) transform[i] = float(after[i]);
    bxtest::world_aabb(box, m.idx, transform, lo[1], hi[1]);
    ASSERT_EQ(bx_instance_set_transform(context.ctx(), moved, transform, lo[1], hi[1]), BX_OK)
        << bx_context_last_error(context.ctx());
    const bx_update_stats st = context.update();
    const std::vector<uint32_t> map = context.voxel_map();
    const std::vector<uint8_t> atlas = context.atlas();
    EXPECT_GT(st.bricks_invalidated, 0u);
    EXPECT_EQ(st.bricks_in_use, brick_entries(map).size()) << "no leaked brick";

    // Voxels more than one voxel from both boxes were not touched.
    const bx_cascade_info info = context.info();
    const double grid_min[3] = {info.grid_min.x, info.grid_min.y, info.grid_min.z};
    const auto near_a_box = [&](uint32_t x, uint32_t y, uint32_t z) {
        const uint32_t v[3] = {x, y, z};
        for (int b = 0; b < 2; ++b) {
            bool inside = true;
            for (int k = 0; k < 3; ++k) {
                const double v_lo = grid_min[k] + double(v[k]) * info.voxel_size;
                inside = inside && v_lo <= hi[b][k] + info.voxel_size && v_lo + info.voxel_size >= lo[b][k] - info.voxel_size;
            }
            if (inside) return true;
        }
        return false;
    };
    size_t kept = 0, far_bricks = 0;
    for (uint32_t z = 0; z < kRes; ++z)
        for (uint32_t y = 0; y < kRes; ++y)
            for (uint32_t x = 0; x < kRes; ++x) {
                const size_t i = x + size_t(kRes) * (y + size_t(kRes) * z);
                if (near_a_box(x, y, z)) continue;
                if (map_before[i] < BX_INVALID_BRICK) ++far_bricks;
                if (map[i] == map_before[i]) ++kept;
                else ADD_FAILURE() << "voxel (" << x << ", " << y << ", " << z << ") far from both boxes changed";
            }
    EXPECT_GT(far_bricks, 0u) << "the scene has bricks far from the moved box";
    EXPECT_LT(st.bricks_invalidated, brick_entries(map_before).size() - far_bricks + 1);

    bxtest::TestContext ref(passes_context_desc());
    ref.add_instance(world_xyz(s), s.idx);
    ref.add_instance(box, m.idx, after);
    ref.bake(4);
    const std::vector<uint32_t> ref_map = ref.voxel_map();
    const std::vector<uint8_t> ref_atlas = ref.atlas();
    expect_same_content(map, context.view(map, atlas), ref_map, ref.view(ref_map, ref_atlas), false);
    check_tree(map, context.brick_aabbs(), context.tree());
}

// Caching: an update without changes leaves everything bit-identical; destroying the instance and updating
// empties the cascade.
TEST_F(PassesOther, UnchangedUpdateKeepsEverythingAndDestroyEmpties) {
    TestScene s = make_scene("triangle");
    bxtest::TestContext context(passes_context_desc());
    bx_instance_id id = context.add_instance(world_xyz(s), s.idx);
    bx_update_stats st = context.update();
    ASSERT_EQ(st.allocation_failures, 0u);
    std::vector<uint32_t> map = context.voxel_map(), boxes = context.brick_aabbs(), tree = context.tree();
    std::vector<uint8_t> atlas = context.atlas();
    ASSERT_GT(brick_entries(map).size(), 0u);
    bx_update_stats st2 = context.update();
    EXPECT_EQ(context.voxel_map(), map);
    EXPECT_EQ(context.atlas(), atlas);
    EXPECT_EQ(context.brick_aabbs(), boxes);
    EXPECT_EQ(context.tree(), tree);
    EXPECT_EQ(st2.bricks_in_use, st.bricks_in_use);
    EXPECT_EQ(st2.bricks_allocated, 0u) << "nothing was left to build";
    ASSERT_EQ(bx_instance_destroy(context.ctx(), id), BX_OK);
    bx_update_stats st3 = context.update();
    std::vector<uint32_t> empty_map = context.voxel_map();
    EXPECT_EQ(count_entries(empty_map, BX_VOXEL_EMPTY), size_t(BX_CASCADE_VOXELS));
    EXPECT_EQ(st3.bricks_in_use, 0u);
    std::vector<uint32_t> t = context.tree();
    EXPECT_EQ(t[2 * BX_TREE_ROOT], BX_AABB_EMPTY);
}

}  // namespace
