// update_test.cpp - bx_update and bx_update_cascades as recorded work: the bake's passes and their order,
// caching and invalidation after instance changes, dynamic instances, time slicing, the triangle budget,
// backend failures, and dispatches within caps.max_group_count. A failure at any job of an update is
// update_fault_test.cpp.
// Runs in core_api_test on the recording backend, without a GPU; every CoreTest ends with the recording
// backend's contract check and a leak check (CoreTest::TearDown, core_test_support.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <set>
#include <vector>

#include "brixel/brixel.h"
#include "core_test_support.h"
#include "context_internal.h"  // BX_STATS_SLOT_WORDS
#include "pass_constants.h"  // the passes' push constants, as the recorded jobs carry them
#include "recording_backend.h"

using bxtest::CoreTest;
using bxtest::Job;
using bxtest::Mesh;
using bxtest::RecordingBackend;
using bxtest::count_pass;
using bxtest::expect_nothing_pending;
using bxtest::kBakePasses;
using bxtest::pass_list;

namespace {

// ---- bx_update ---------------------------------------------------------------------------------------

TEST_F(CoreTest, UpdateRejectsNullPointers) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    backend.clear_jobs();
    EXPECT_EQ(bx_update(nullptr, command_list), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_update(context, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    EXPECT_TRUE(backend.jobs().empty()) << "recorded work on error";
    // Nothing changed: the next update still does the first bake.
    EXPECT_GT(count_pass(update(), BX_PASS_TRANSFORM), 0u);
}

TEST_F(CoreTest, UpdateWithoutInstancesSucceeds) {
    create();
    const std::vector<bx_pass> passes = update();
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 0u);
    EXPECT_EQ(count_pass(passes, BX_PASS_TRACE), 0u);
}

TEST_F(CoreTest, UpdateRecordsTheBakeInPipelineOrder) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    add_instance(cube.instance(4.0f));
    const std::vector<bx_pass> passes = update();
    SCOPED_TRACE("dispatched: " + pass_list(passes));

    // The first update initialises the free list before anything allocates bricks.
    const auto init = std::find(passes.begin(), passes.end(), BX_PASS_INIT_FREE_LIST);
    ASSERT_NE(init, passes.end()) << "the first update initialises the free list";
    EXPECT_LT(init - passes.begin(), std::find(passes.begin(), passes.end(), BX_PASS_ALLOCATE) - passes.begin());

    // Every bake pass appears, first occurrences in pipeline order.
    ptrdiff_t previous = -1;
    for (bx_pass pass : kBakePasses) {
        const auto first = std::find(passes.begin(), passes.end(), pass);
        ASSERT_NE(first, passes.end()) << bx_pass_name(pass) << " not dispatched";
        EXPECT_GT(first - passes.begin(), previous) << bx_pass_name(pass) << " out of order";
        previous = first - passes.begin();
    }
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 2u) << "one transform dispatch per instance";
    EXPECT_EQ(count_pass(passes, BX_PASS_TRACE), 0u);

    // allocate (over the build box) and the per-brick passes take their group counts from the arguments the
    // last build_args wrote: an indirect dispatch whose arguments lie in a buffer that build_args had bound.
    EXPECT_EQ(count_pass(passes, BX_PASS_BUILD_ARGS), 2u) << "the build box, then the per-brick arguments";
    const Job* build_args = nullptr;
    for (const Job& job : backend.jobs()) {
        if (job.type != Job::DISPATCH) continue;
        if (job.pass == BX_PASS_BUILD_ARGS) build_args = &job;
        if (job.pass == BX_PASS_ALLOCATE || job.pass == BX_PASS_EMIT_LIGHT || job.pass == BX_PASS_EMIT_HEAVY ||
            job.pass == BX_PASS_BRICK_AABB) {
            EXPECT_TRUE(job.indirect) << bx_pass_name(job.pass) << " is sized on the GPU: indirect";
            ASSERT_NE(build_args, nullptr) << bx_pass_name(job.pass) << " before build_args";
            bool written_by_build_args = false;
            for (const bx_binding& binding : build_args->bindings)
                written_by_build_args |= binding.resource == job.indirect_buffer;
            EXPECT_TRUE(written_by_build_args) << bx_pass_name(job.pass) << "'s indirect buffer is not bound by build_args";
        }
    }
}

TEST_F(CoreTest, UpdateBakesEveryCascade) {
    desc.cascade_count = 3;
    for (uint32_t i = 0; i < 3; ++i) desc.cascades[i] = {0.5f * float(1u << (2 * i)), BX_CASCADE_STATIC};
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    const std::vector<bx_pass> passes = update();
    SCOPED_TRACE("dispatched: " + pass_list(passes));
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 3u) << "one transform per instance and cascade";
    for (bx_pass pass : kBakePasses) EXPECT_GE(count_pass(passes, pass), 3u) << bx_pass_name(pass);
}

TEST_F(CoreTest, TransformDispatchReadsTheInstance) {
    desc.center[0] = 3.0f;
    desc.cascades[0].voxel_size = 0.5f;
    create();
    Mesh& cube = mesh(100);
    bx_instance_desc instance = cube.instance(2.0f);
    instance.vertex_stride = 12;
    instance.index_format = BX_INDEX_FORMAT_UINT32;
    instance.index_offset = 12;  // skip the first triangle: 99 left
    instance.triangle_count = 99;
    add_instance(instance);
    update();
    bx_cascade_info info{};
    ASSERT_EQ(bx_get_cascade_info(context, 0, &info), BX_OK);
    const Job* transform = bxtest::last_dispatch(backend, BX_PASS_TRANSFORM);
    ASSERT_NE(transform, nullptr);
    ASSERT_FALSE(transform->indirect);

    bool binds_vertices = false, binds_indices = false;
    for (const bx_binding& binding : transform->bindings) {
        binds_vertices |= binding.resource == cube.vertices;
        binds_indices |= binding.resource == cube.indices;
    }
    EXPECT_TRUE(binds_vertices) << "the instance's vertex buffer is bound";
    EXPECT_TRUE(binds_indices) << "the instance's index buffer is bound";

    ASSERT_GE(transform->push_constants.size(), sizeof(bx_transform_constants));
    const bx_transform_constants pc = transform->constants<bx_transform_constants>();
    EXPECT_EQ(pc.triangle_count, 99u);
    EXPECT_EQ(pc.vertex_stride, 12u);
    EXPECT_EQ(pc.vertex_count, cube.vertex_count);
    EXPECT_EQ(pc.index_format, 32u);
    EXPECT_EQ(pc.groups_x, transform->groups[0]);
    EXPECT_GE(uint64_t(transform->groups[0]) * transform->groups[1] * transform->groups[2] * BX_GROUP_1D, 99u);
    // Binding offsets are aligned to 256, so the 12-byte index offset travels in the constants
    // (possibly split between an aligned binding offset and the constant).
    uint64_t index_binding_offset = 0;
    for (const bx_binding& binding : transform->bindings)
        if (binding.resource == cube.indices) index_binding_offset = binding.offset;
    EXPECT_EQ(index_binding_offset + pc.index_offset, 12u);
    // object -> cascade voxel space: (transform(p) - grid_min) / voxel_size.
    const float rows[3][4] = {{pc.row0.x, pc.row0.y, pc.row0.z, pc.row0.w},
                              {pc.row1.x, pc.row1.y, pc.row1.z, pc.row1.w},
                              {pc.row2.x, pc.row2.y, pc.row2.z, pc.row2.w}};
    // The transform maps into the cascade's anchored frame: frame_min (bx_cascade_info).
    const float grid_min[3] = {info.frame_min.x, info.frame_min.y, info.frame_min.z};
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(rows[r][c], instance.transform[4 * r + c] / 0.5f) << r << c;
        EXPECT_NEAR(rows[r][3], (instance.transform[4 * r + 3] - grid_min[r]) / 0.5f, 1e-4f) << "row " << r;
    }
}

// Vertex data far from its origin: the shader computes row.xyz . (v - anchor) + row.w in float, with the
// anchor a float, so row.w must be the translation of exactly that float anchor, composed in double:
// ((t + M anchor) - frame_min) / voxel_size. The AABB centre below is a tie between two floats on x and y,
// so the anchor differs from the centre in double by half a float ulp (0.004 and 0.008 world units,
// 0.04 and 0.08 voxels of 0.1); a row.w computed from the centre rather than from the float anchor is off
// by that much, while row.w itself is within one float ulp (7.6e-6 at 64..128 voxels) of the double value.
// It checks the rounding of the anchor that round_to_float (update.cpp) does without a float round trip,
// which GCC 12.2 -O2 miscompiles when it vectorises two of them.
TEST_F(CoreTest, FarInstanceTransformMatchesItsAnchorInDouble) {
    const float aabb_min[3] = {99998.0f, -200001.25f, 299998.8125f};
    const float aabb_max[3] = {100001.9921875f, -199998.703125f, 300001.0f};
    for (int i = 0; i < 3; ++i) desc.center[i] = 0.5f * (aabb_min[i] + aabb_max[i]);
    desc.cascades[0].voxel_size = 0.1f;
    create();
    Mesh& cube = mesh();
    bx_instance_desc instance = cube.instance();
    std::memcpy(instance.aabb_min, aabb_min, sizeof aabb_min);
    std::memcpy(instance.aabb_max, aabb_max, sizeof aabb_max);
    add_instance(instance);
    update();
    bx_cascade_info info{};
    ASSERT_EQ(bx_get_cascade_info(context, 0, &info), BX_OK);
    const Job* transform = bxtest::last_dispatch(backend, BX_PASS_TRANSFORM);
    ASSERT_NE(transform, nullptr);
    const bx_transform_constants pc = transform->constants<bx_transform_constants>();
    // The AABB centre (identity transform) rounded to float, ties to even: 99999.99609375 -> 100000,
    // -199999.9765625 -> -199999.96875; 299999.90625 is a float.
    EXPECT_EQ(pc.anchor.x, 100000.0f);
    EXPECT_EQ(pc.anchor.y, -199999.96875f);
    EXPECT_EQ(pc.anchor.z, 299999.90625f);
    const double anchor[3] = {pc.anchor.x, pc.anchor.y, pc.anchor.z};
    const double frame_min[3] = {info.frame_min.x, info.frame_min.y, info.frame_min.z};
    const float rows[3][4] = {{pc.row0.x, pc.row0.y, pc.row0.z, pc.row0.w},
                              {pc.row1.x, pc.row1.y, pc.row1.z, pc.row1.w},
                              {pc.row2.x, pc.row2.y, pc.row2.z, pc.row2.w}};
    const double inv = 1.0 / (double)info.voxel_size;
    for (int r = 0; r < 3; ++r) {
        double at = instance.transform[4 * r + 3];
        for (int c = 0; c < 3; ++c) at += (double)instance.transform[4 * r + c] * anchor[c];
        const double w = (at - frame_min[r]) * inv;
        EXPECT_NEAR(rows[r][3], w, 1e-5) << "row " << r << ": the translation of the float anchor";
    }
}

TEST_F(CoreTest, UpdateAfterABuildRevisitsUnbuiltVoxelsUntilStatsShowNoneLeft) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    // Without reading the stats the core cannot know whether the build left work over budget, so the
    // next update visits the unbuilt voxels again (incrementally: no reset of the free list).
    std::vector<bx_pass> passes = update();
    EXPECT_EQ(count_pass(passes, BX_PASS_VOXELIZE_COUNT), 1u);
    EXPECT_EQ(count_pass(passes, BX_PASS_INIT_FREE_LIST), 0u);
    expect_nothing_pending(context);
    passes = update();
    EXPECT_EQ(count_pass(passes, BX_PASS_VOXELIZE_COUNT), 0u);
}

TEST_F(CoreTest, SecondUpdateWithoutChangesReusesTheStaticCascade) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    expect_nothing_pending(context);
    for (int round = 0; round < 3; ++round) {
        const std::vector<bx_pass> passes = update();
        SCOPED_TRACE("dispatched: " + pass_list(passes));
        EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 0u);
        EXPECT_EQ(count_pass(passes, BX_PASS_VOXELIZE_COUNT), 0u);
        EXPECT_EQ(count_pass(passes, BX_PASS_VOXELIZE_SCATTER), 0u);
        EXPECT_EQ(count_pass(passes, BX_PASS_INIT_FREE_LIST), 0u) << "the free list is initialised once";
    }
}

TEST_F(CoreTest, CreatingAnInstanceRebuilds) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    expect_nothing_pending(context);
    update();
    add_instance(cube.instance(3.0f));
    const std::vector<bx_pass> passes = update();
    SCOPED_TRACE("dispatched: " + pass_list(passes));
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 2u) << "rebuilt from scratch: both instances";
    for (bx_pass pass : kBakePasses) EXPECT_GT(count_pass(passes, pass), 0u) << bx_pass_name(pass);
    expect_nothing_pending(context);
    EXPECT_EQ(count_pass(update(), BX_PASS_TRANSFORM), 0u) << "and cached again afterwards";
}

// brixel.h: a created or deleted instance invalidates the voxels it touches (one invalidate dispatch per
// change and cascade, no reset of the free list); more than 64 changes between updates clear the cascade
// instead (one invalidation of all its voxels).
TEST_F(CoreTest, InstanceChangesInvalidateUntilTheThresholdThenClear) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    expect_nothing_pending(context);
    add_instance(cube.instance(3.0f));
    std::vector<bx_pass> passes = update();
    EXPECT_EQ(count_pass(passes, BX_PASS_INVALIDATE), 1u);
    EXPECT_EQ(count_pass(passes, BX_PASS_INIT_FREE_LIST), 0u) << "cached voxels are kept";
    expect_nothing_pending(context);
    for (int i = 0; i < 33; ++i) {  // 66 changes (create + delete), never more than 3 live instances
        bx_instance_id id = add_instance(cube.instance(0.01f * float(i)));
        ASSERT_EQ(bx_instance_destroy(context, id), BX_OK);
    }
    passes = update();
    EXPECT_EQ(count_pass(passes, BX_PASS_INVALIDATE), 1u) << "past the threshold: one invalidation of the cascade";
    EXPECT_EQ(count_pass(passes, BX_PASS_INIT_FREE_LIST), 0u) << "other cascades keep their bricks";
    for (const Job& job : backend.jobs()) {
        if (job.type != Job::DISPATCH || job.pass != BX_PASS_INVALIDATE) continue;
        const bx_invalidate_constants pc = job.constants<bx_invalidate_constants>();
        EXPECT_EQ(uint64_t(pc.voxel_count.x) * pc.voxel_count.y * pc.voxel_count.z, uint64_t(BX_CASCADE_VOXELS))
            << "the whole cascade is cleared";
    }
}

// An instance whose world box lies further from a fine cascade than int64 counts voxels (1e38 at a voxel
// of 1e-3: 1e41 voxels) invalidates nothing there, and the update records the rest as usual. The voxel
// range is clamped before its conversion to an integer (out of range, the conversion is undefined: the
// fuzzer's UBSan build reported it).
TEST_F(CoreTest, InstanceFarBeyondTheGridInvalidatesNothing) {
    desc.cascades[0].voxel_size = 1e-3f;
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    expect_nothing_pending(context);
    for (float far : {3e38f, -3e38f}) {
        bx_instance_desc d = cube.instance();
        const float t[12] = {1e-30f, 0, 0, far, 0, 1e-30f, 0, far, 0, 0, 1e-30f, far};
        std::memcpy(d.transform, t, sizeof t);
        for (int k = 0; k < 3; ++k) d.aabb_min[k] = d.aabb_max[k] = far;
        const bx_instance_id id = add_instance(d);
        std::vector<bx_pass> passes = update();
        EXPECT_EQ(count_pass(passes, BX_PASS_INVALIDATE), 0u) << "nothing of the grid to invalidate";
        expect_nothing_pending(context);
        ASSERT_EQ(bx_instance_destroy(context, id), BX_OK);
        passes = update();
        EXPECT_EQ(count_pass(passes, BX_PASS_INVALIDATE), 0u);
        expect_nothing_pending(context);
    }
}

// brixel.h: a dynamic instance lasts one update; the update after it rebuilds the voxels it touched.
TEST_F(CoreTest, DynamicInstancesLastOneUpdate) {
    desc.cascades[0].flags = BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC;
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    expect_nothing_pending(context);
    bx_instance_desc dyn = cube.instance(2.0f);
    dyn.flags = BX_INSTANCE_DYNAMIC;
    bx_instance_id id = add_instance(dyn);
    EXPECT_EQ(bx_instance_count(context), 2u);
    std::vector<bx_pass> passes = update();
    EXPECT_EQ(count_pass(passes, BX_PASS_INVALIDATE), 1u) << "its voxels are rebuilt with it";
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 2u) << "static and dynamic instance";
    EXPECT_EQ(bx_instance_count(context), 1u) << "gone after the update";
    EXPECT_EQ(bx_instance_destroy(context, id), BX_ERROR_UNKNOWN_ID);
    expect_nothing_pending(context);
    passes = update();
    EXPECT_EQ(count_pass(passes, BX_PASS_INVALIDATE), 1u) << "and rebuilt without it by the next update";
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 1u);
    expect_nothing_pending(context);
    EXPECT_EQ(count_pass(update(), BX_PASS_TRANSFORM), 0u) << "then cached again";
}

// brixel.h: the alternating policy updates cascade k every 2^(k+1) frames, one cascade per frame; the
// dynamic policy adds every cascade that holds dynamic instances.
TEST(TimeSlicing, AlternatingAndDynamicPolicies) {
    const uint32_t expected[16] = {0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0, 3};
    for (uint64_t f = 0; f < 16; ++f) EXPECT_EQ(bx_time_slice_alternating(f, 4), 1u << expected[f]) << "frame " << f;
    for (uint64_t f = 0; f < 64; ++f) EXPECT_EQ(bx_time_slice_alternating(f, 1), 1u);
    EXPECT_EQ(bx_time_slice_alternating(7, 2), 2u) << "the coarsest takes the remaining frames";
    EXPECT_EQ(bx_time_slice_alternating(3, 0), 0u);
    RecordingBackend backend;
    bx_context_desc desc;
    bx_context_desc_defaults(&desc);
    desc.backend = backend.table();
    desc.cascade_count = 3;
    desc.cascades[1] = {2.0f, BX_CASCADE_STATIC};
    desc.cascades[2] = {4.0f, BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC};
    bx_context* context = nullptr;
    ASSERT_EQ(bx_context_create(&desc, &context, nullptr, 0), BX_OK);
    for (uint64_t f = 0; f < 8; ++f)
        EXPECT_EQ(bx_time_slice_dynamic(context, f), bx_time_slice_alternating(f, 3) | 4u) << "frame " << f;
    EXPECT_EQ(bx_time_slice_dynamic(nullptr, 0), 0u);
    bx_context_destroy(context);
}

// bx_update_cascades records the build of the selected cascades only and rejects empty or foreign masks.
TEST_F(CoreTest, UpdateCascadesBuildsOnlyTheSelectedCascades) {
    desc.cascade_count = 2;
    desc.cascades[1] = {4.0f, BX_CASCADE_STATIC};
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    EXPECT_EQ(bx_update_cascades(context, command_list, 0u), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(bx_update_cascades(context, command_list, 4u), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    backend.clear_jobs();
    ASSERT_EQ(bx_update_cascades(context, command_list, 2u), BX_OK) << bx_context_last_error(context);
    size_t voxelized = 0;
    for (const Job& job : backend.jobs()) {
        if (job.type != Job::DISPATCH || job.pass != BX_PASS_VOXELIZE_COUNT) continue;
        ++voxelized;
        EXPECT_EQ(job.constants<bx_cascade_constants>().voxel_map_offset, BX_CASCADE_VOXELS) << "cascade 1 only";
    }
    EXPECT_EQ(voxelized, 1u);
}

TEST_F(CoreTest, DestroyingAnInstanceRebuilds) {
    create();
    Mesh& cube = mesh();
    const bx_instance_id first = add_instance(cube.instance());
    add_instance(cube.instance(3.0f));
    update();
    update();
    ASSERT_EQ(bx_instance_destroy(context, first), BX_OK);
    const std::vector<bx_pass> passes = update();
    SCOPED_TRACE("dispatched: " + pass_list(passes));
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 1u) << "rebuilt from scratch: the remaining instance";
    for (bx_pass pass : kBakePasses) EXPECT_GT(count_pass(passes, pass), 0u) << bx_pass_name(pass);
    expect_nothing_pending(context);
    EXPECT_EQ(count_pass(update(), BX_PASS_TRANSFORM), 0u);
}

// More triangles than max_triangles_per_update split the build (brixel.h, bx_update): transform is recorded
// four times per instance (a count per level, then the part's triangles; the counts of levels 2 and 3 are
// indirect, from the arguments build_args writes), with three more build_args (a choice per level); within
// the budget it runs once. An instance bigger than the budget is accepted.
TEST_F(CoreTest, MoreTrianglesThanTheBudgetSplitTheBuild) {
    desc.max_triangles_per_update = 30;
    create();
    Mesh& cube = mesh();  // 12 triangles
    add_instance(cube.instance());
    add_instance(cube.instance(3.0f));
    std::vector<bx_pass> passes = update();
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 2u) << "24 triangles fit into 30";
    EXPECT_EQ(count_pass(passes, BX_PASS_BUILD_ARGS), 2u);
    add_instance(cube.instance(6.0f));  // 36 > 30
    passes = update();
    SCOPED_TRACE("dispatched: " + pass_list(passes));
    EXPECT_EQ(count_pass(passes, BX_PASS_TRANSFORM), 12u) << "three counts and a store, per instance";
    EXPECT_EQ(count_pass(passes, BX_PASS_BUILD_ARGS), 5u) << "the build box, three choices, the brick arguments";
    // The counts of levels 2 and 3 are indirect, each from its own arguments in a table that the update
    // wrote before them: no groups for either level (build_args gives them when it goes on to a level),
    // and beside them each instance's groups.
    std::set<uint64_t> offsets;
    const Job* last_update = nullptr;
    const Job* table = nullptr;  // the update before the first indirect transform
    for (const Job& job : backend.jobs()) {
        if (job.type == Job::UPDATE) last_update = &job;
        if (job.type != Job::DISPATCH || job.pass != BX_PASS_TRANSFORM || !job.indirect) continue;
        if (!table) table = last_update;
        ASSERT_NE(table, nullptr) << "no table before the indirect transforms";
        EXPECT_EQ(job.indirect_buffer, table->dst) << "arguments the update wrote";
        ASSERT_GE(job.indirect_offset, table->dst_offset);
        ASSERT_LE(job.indirect_offset + 12, table->dst_offset + table->data.size());
        uint32_t args[3];
        std::memcpy(args, table->data.data() + (job.indirect_offset - table->dst_offset), sizeof args);
        EXPECT_EQ(args[0] | args[1] | args[2], 0u) << "groups before build_args goes on to the level";
        offsets.insert(job.indirect_offset);
    }
    EXPECT_EQ(offsets.size(), 6u) << "two levels, three instances, one table entry each";
    ASSERT_NE(table, nullptr);
    size_t with_groups = 0;
    for (size_t at = 0; at + 12 <= table->data.size(); at += 16) {
        uint32_t g[3];
        std::memcpy(g, table->data.data() + at, sizeof g);
        with_groups += g[0] >= 1 && g[1] >= 1 && g[2] == 1 ? 1 : 0;
    }
    EXPECT_EQ(with_groups, 3u) << "each instance's groups, for build_args to copy";
    bx_context_desc small = desc;
    small.max_triangles_per_update = 4;
    bx_context* c2 = nullptr;
    ASSERT_EQ(bx_context_create(&small, &c2, nullptr, 0), BX_OK);
    bx_instance_id id = 0;
    bx_instance_desc big = cube.instance();
    EXPECT_EQ(bx_instance_create(c2, &big, &id), BX_OK) << bx_context_last_error(c2);
    bx_context_destroy(c2);
}

TEST_F(CoreTest, ExactlyTheTriangleBudgetFits) {
    desc.max_triangles_per_update = 24;
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    add_instance(cube.instance(3.0f));
    EXPECT_EQ(count_pass(update(), BX_PASS_TRANSFORM), 2u);
}

TEST_F(CoreTest, FailingBackendJobFailsTheUpdateAndKeepsItPending) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    backend.fail_job_call(5);
    backend.clear_jobs();
    EXPECT_NE(bx_update(context, command_list), BX_OK) << "a backend error was swallowed";
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    // The failed update did not mark the cascade as built: the next one bakes it.
    const std::vector<bx_pass> passes = update();
    EXPECT_GT(count_pass(passes, BX_PASS_TRANSFORM), 0u) << "dispatched: " << pass_list(passes);
}

class GroupLimitTest : public CoreTest, public ::testing::WithParamInterface<uint32_t> {};

// brixel_backend.h: "the core never dispatches more than caps.max_group_count groups per dimension".
// The core splits dispatches into 2D grids and documents BX_MIN_GROUP_COUNT (4096; Vulkan and D3D12
// guarantee 65535). Below it the core must refuse the device with BX_ERROR_UNSUPPORTED; at or above it,
// no recorded dispatch may exceed the limit. Recording an oversized dispatch is the one wrong answer.
TEST_P(GroupLimitTest, UpdateAndTraceStayWithinMaxGroupCount) {
    backend.caps().max_group_count = GetParam();
    desc.cascade_count = 2;
    desc.cascades[1] = {4.0f, BX_CASCADE_STATIC};
    if (GetParam() < BX_MIN_GROUP_COUNT) {
        char message[256] = "";
        const bx_result result = bx_context_create(&desc, &context, message, sizeof(message));
        if (result == BX_ERROR_UNSUPPORTED) {
            context = nullptr;
            std::printf("note: max_group_count %u refused with BX_ERROR_UNSUPPORTED: %s\n", GetParam(), message);
            return;
        }
        ASSERT_EQ(result, BX_OK) << message;
    } else {
        create();
    }
    Mesh& big = mesh(3000);  // 47 groups of 64 triangles: more than 8 in one dimension
    add_instance(big.instance());
    add_instance(big.instance(5.0f));
    const std::vector<bx_pass> passes = update();
    for (bx_pass pass : kBakePasses) EXPECT_GT(count_pass(passes, pass), 0u) << bx_pass_name(pass);
    for (const Job& job : backend.jobs()) {
        if (job.type != Job::DISPATCH || job.pass != BX_PASS_TRANSFORM) continue;
        const bx_transform_constants pc = job.constants<bx_transform_constants>();
        EXPECT_EQ(pc.groups_x, job.groups[0]);
        EXPECT_GE(uint64_t(job.groups[0]) * job.groups[1] * job.groups[2] * BX_GROUP_1D, uint64_t(pc.triangle_count))
            << "the transform dispatch covers every triangle";
    }
    update();

    // 4000 rays: 63 groups, which fit 8 x 8.
    bx_resource rays = backend.make_buffer(nullptr, 4000 * sizeof(bx_ray));
    bx_resource hits = backend.make_buffer(nullptr, 4000 * sizeof(bx_hit));
    bx_trace_desc trace = {command_list, rays, hits, 4000, 0, 1, 512, 0};
    backend.clear_jobs();
    EXPECT_EQ(bx_trace(context, &trace), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(count_pass(backend.dispatched_passes(), BX_PASS_TRACE), 1u);
    backend.table()->destroy_resource(backend.table()->user, rays);
    backend.table()->destroy_resource(backend.table()->user, hits);
    // TearDown checks that no dispatch exceeded caps.max_group_count.
}

INSTANTIATE_TEST_SUITE_P(Limits, GroupLimitTest, ::testing::Values(8u, 64u, BX_MIN_GROUP_COUNT, 65535u));

}  // namespace

// A brick gathers the triangles within BX_GATHER_GROW_VOXELS (a brixel and a hair) of its voxel, so a
// change must invalidate every voxel that close to the instance's box: here a box whose face lies past
// one brixel from voxel 9 but within the gather's reach; deleting the instance must rebuild voxel 9.
TEST_F(CoreTest, InvalidationReachesAsFarAsABrickGathers) {
    desc.cascades[0].voxel_size = 1.0f;
    create();
    Mesh& cube = mesh();
    update();
    bx_cascade_info info{};
    ASSERT_EQ(bx_get_cascade_info(context, 0, &info), BX_OK);
    const double brixel = 1.0 / BX_BRICK_CELLS, reach = (double)BX_GATHER_GROW_VOXELS;
    ASSERT_GT(reach - brixel, 1e-5) << "the gather reaches past a brixel";
    // The box's lower x face, in world units: logical voxel 10's lower face plus halfway between a brixel
    // and the gather's reach (voxels are world units here).
    const double face = (double)info.frame_min.x + (double)info.grid_origin.x + 10.0 + 0.5 * (brixel + reach);
    bx_instance_desc d = cube.instance();
    const float t[12] = {0.25f, 0, 0, float(face) + 0.25f, 0, 0.25f, 0, 0, 0, 0, 0.25f, 0};
    std::memcpy(d.transform, t, sizeof t);
    d.aabb_min[0] = float(face);
    d.aabb_max[0] = float(face) + 0.5f;
    for (int k = 1; k < 3; ++k) {
        d.aabb_min[k] = -0.25f;
        d.aabb_max[k] = 0.25f;
    }
    ASSERT_GT((double)d.aabb_min[0] - ((double)info.frame_min.x + info.grid_origin.x + 10.0), brixel);
    const bx_instance_id id = add_instance(d);
    update();
    expect_nothing_pending(context);
    ASSERT_EQ(bx_instance_destroy(context, id), BX_OK);
    update();
    const Job* invalidate = bxtest::last_dispatch(backend, BX_PASS_INVALIDATE);
    ASSERT_NE(invalidate, nullptr);
    const bx_invalidate_constants pc = invalidate->constants<bx_invalidate_constants>();
    EXPECT_LE(pc.voxel_min.x, 9u) << "voxel 9 gathers the box's triangles and must be rebuilt";
    EXPECT_GE(pc.voxel_min.x + pc.voxel_count.x, 11u);
}

// ---- Stats without a stall (bx_get_stats) ----------------------------------------------------------------

// 100 updates, each with a change and each followed by bx_get_stats: no call waits for the device (the
// backend counts read_buffer, read_image and read_timestamps) and each returns the update `latency` back.
TEST_F(CoreTest, DelayedStatsNeverWait) {
    desc.cascade_count = 2;
    desc.cascades[1] = {2.0f, BX_CASCADE_STATIC};
    create();
    Mesh& cube = mesh();
    EXPECT_EQ(backend.maps(), 1u) << "the stats ring is mapped once, at creation";
    const uint32_t waits = backend.waits();
    bx_instance_id id = add_instance(cube.instance());
    for (uint32_t u = 1; u <= 100; ++u) {
        if (u % 2) {
            ASSERT_EQ(bx_instance_destroy(context, id), BX_OK);
        } else {
            id = add_instance(cube.instance(0.1f * float(u)));
        }
        update();
        for (uint32_t latency = 0; latency < BX_STATS_RING_SLOTS; ++latency) {
            bx_delayed_stats d;
            ASSERT_EQ(bx_get_stats(context, latency, &d), BX_OK) << bx_context_last_error(context);
            EXPECT_EQ(d.update, u > latency ? u - latency : 0u) << "update " << u << ", latency " << latency;
            EXPECT_EQ(d.cascades[0].updated, d.update ? 1u : 0u);
        }
    }
    EXPECT_EQ(backend.waits(), waits) << "an update or bx_get_stats waited for the device";
    EXPECT_EQ(backend.maps(), 1u);

    bx_delayed_stats d;
    EXPECT_EQ(bx_get_stats(context, BX_STATS_RING_SLOTS, &d), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    EXPECT_EQ(bx_get_stats(context, 0, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_get_stats(nullptr, 0, &d), BX_ERROR_NULL_POINTER);
}

// Without map_buffer in the table there is no ring (and no memory for it): bx_get_stats is unsupported.
TEST_F(CoreTest, DelayedStatsNeedMapBuffer) {
    const uint64_t with_ring = bx_context_gpu_bytes(&desc);
    bx_backend table = backend.table_copy();
    table.map_buffer = nullptr;
    desc.backend = &table;
    EXPECT_EQ(bx_context_gpu_bytes(&desc), with_ring - BX_STATS_RING_SLOTS * BX_STATS_SLOT_WORDS * 4ull);
    create();
    update();
    bx_delayed_stats d;
    EXPECT_EQ(bx_get_stats(context, 0, &d), BX_ERROR_UNSUPPORTED);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    EXPECT_EQ(backend.maps(), 0u);
}

// The delayed stats make the decision the synchronous ones make: once the stats of an update show a cascade
// with nothing left, and no later update built it directly, updates without changes dispatch nothing.
TEST_F(CoreTest, DelayedStatsLetIdleUpdatesSkipTheGatedBuild) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    EXPECT_GT(update().size(), 0u);  // update 1: a direct build
    EXPECT_GT(count_pass(update(), BX_PASS_GATE), 0u) << "update 2: gated, nothing known yet";
    bx_delayed_stats d;
    ASSERT_EQ(bx_get_stats(context, 1, &d), BX_OK);  // update 1: all built (the recording backend defers nothing)
    EXPECT_EQ(d.update, 1u);
    EXPECT_EQ(d.cascades[0].pending, 0u);
    EXPECT_TRUE(update().empty()) << "update 3: nothing to resume";

    add_instance(cube.instance(0.5f));
    EXPECT_GT(count_pass(update(), BX_PASS_TRANSFORM), 0u);  // update 4: a direct build after the change
    ASSERT_EQ(bx_get_stats(context, 1, &d), BX_OK);          // update 3's stats say nothing of update 4's build
    EXPECT_EQ(d.update, 3u);
    EXPECT_GT(count_pass(update(), BX_PASS_GATE), 0u) << "update 5: still gated";
    ASSERT_EQ(bx_get_stats(context, 1, &d), BX_OK);  // update 4's
    EXPECT_EQ(d.update, 4u);
    EXPECT_TRUE(update().empty()) << "update 6: nothing to resume";
}
