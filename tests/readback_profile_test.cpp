// readback_profile_test.cpp - what a caller reads back or inspects: bx_read_stats, bx_get_cascade_info,
// bx_get_trace_resources, the read-backs of atlas, voxel map and brick boxes, profiling
// (bx_profile_begin / bx_profile_end) and bx_field_bytes.
// Runs in core_api_test on the recording backend, without a GPU; every CoreTest ends with the recording
// backend's contract check and a leak check (CoreTest::TearDown, core_test_support.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "brixel/brixel.h"
#include "core_test_support.h"
#include "recording_backend.h"

using bxtest::CoreTest;
using bxtest::Job;
using bxtest::Mesh;
using bxtest::RecordingBackend;
using bxtest::expect_no_violations;
using bxtest::small_desc;

namespace {

// ---- bx_read_stats ---------------------------------------------------------------------------------

TEST_F(CoreTest, ReadStatsAfterAnUpdate) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    bx_update_stats stats;
    EXPECT_EQ(bx_read_stats(context, &stats), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(bx_read_stats(nullptr, &stats), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_read_stats(context, nullptr), BX_ERROR_NULL_POINTER);
}

// ---- Inspection --------------------------------------------------------------------------------------

TEST_F(CoreTest, CascadeInfoMatchesTheDesc) {
    desc.cascade_count = 2;
    desc.cascades[0] = {0.5f, BX_CASCADE_STATIC};
    desc.cascades[1] = {2.0f, BX_CASCADE_STATIC};
    create();
    for (uint32_t i = 0; i < 2; ++i) {
        bx_cascade_info info{};
        ASSERT_EQ(bx_get_cascade_info(context, i, &info), BX_OK);
        EXPECT_EQ(info.voxel_size, desc.cascades[i].voxel_size);
        // 64 voxels around the centre (the origin): grid_min = -32 voxels on each axis.
        EXPECT_FLOAT_EQ(info.grid_min.x, -32.0f * info.voxel_size);
        EXPECT_FLOAT_EQ(info.grid_min.y, -32.0f * info.voxel_size);
        EXPECT_FLOAT_EQ(info.grid_min.z, -32.0f * info.voxel_size);
    }
    bx_cascade_info info{};
    EXPECT_EQ(bx_get_cascade_info(context, 2, &info), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(bx_get_cascade_info(context, 0, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_get_cascade_info(nullptr, 0, &info), BX_ERROR_NULL_POINTER);
}

TEST_F(CoreTest, TraceResourcesAreLiveBackendObjects) {
    desc.cascade_count = 2;
    desc.cascades[1] = {2.0f, BX_CASCADE_STATIC};
    create();
    bx_trace_resources res{};
    ASSERT_EQ(bx_get_trace_resources(context, &res), BX_OK);
    EXPECT_EQ(res.cascade_count, 2u);
    for (bx_resource buffer : {res.cascades, res.voxel_map, res.brick_aabbs, res.tree}) {
        const bxtest::Resource* r = backend.resource(buffer);
        ASSERT_NE(r, nullptr) << "not a live resource";
        EXPECT_FALSE(r->image);
        EXPECT_TRUE(r->usage & BX_BUFFER_USAGE_STORAGE);
    }
    const bxtest::Resource* atlas = backend.resource(res.atlas);
    ASSERT_NE(atlas, nullptr);
    EXPECT_TRUE(atlas->image);
    EXPECT_EQ(atlas->extent[0], res.atlas_bricks[0] * BX_ATLAS_BRICK_WIDTH);
    EXPECT_EQ(atlas->extent[1], res.atlas_bricks[1] * BX_ATLAS_BRICK_HEIGHT);
    EXPECT_EQ(atlas->extent[2], res.atlas_bricks[2]);
    EXPECT_GE(uint64_t(res.atlas_bricks[0]) * res.atlas_bricks[1] * res.atlas_bricks[2], desc.atlas_brick_capacity);
    EXPECT_GE(backend.resource(res.cascades)->size, 2 * sizeof(bx_cascade_info));
    EXPECT_GE(backend.resource(res.voxel_map)->size, uint64_t(2) * BX_CASCADE_VOXELS * 4);
    EXPECT_GE(backend.resource(res.tree)->size, uint64_t(2) * BX_TREE_NODES * 8);
    EXPECT_GE(backend.resource(res.brick_aabbs)->size, uint64_t(desc.atlas_brick_capacity) * 8);
    EXPECT_EQ(bx_get_trace_resources(context, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_get_trace_resources(nullptr, &res), BX_ERROR_NULL_POINTER);
}

TEST_F(CoreTest, ReadbackValidatesSizes) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    const uint64_t atlas_bytes = bx_atlas_bytes(context);
    bx_trace_resources res{};
    ASSERT_EQ(bx_get_trace_resources(context, &res), BX_OK);
    ASSERT_NE(backend.resource(res.atlas), nullptr);
    EXPECT_EQ(atlas_bytes, backend.resource(res.atlas)->size);

    std::vector<uint8_t> texels(static_cast<size_t>(atlas_bytes) + 4);
    EXPECT_EQ(bx_read_atlas(context, texels.data(), atlas_bytes), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(bx_read_atlas(context, texels.data(), atlas_bytes - 1), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(bx_read_atlas(context, nullptr, atlas_bytes), BX_ERROR_NULL_POINTER);

    std::vector<uint32_t> voxels(BX_CASCADE_VOXELS);
    EXPECT_EQ(bx_read_voxel_map(context, 0, voxels.data()), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(bx_read_voxel_map(context, 1, voxels.data()), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(bx_read_voxel_map(context, 0, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_read_voxel_map(nullptr, 0, voxels.data()), BX_ERROR_NULL_POINTER);

    const uint64_t box_bytes = uint64_t(desc.atlas_brick_capacity) * 8;
    std::vector<uint32_t> boxes(static_cast<size_t>(box_bytes / 4));
    EXPECT_EQ(bx_read_brick_aabbs(context, boxes.data(), box_bytes), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(bx_read_brick_aabbs(context, boxes.data(), box_bytes - 8), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(bx_read_brick_aabbs(context, nullptr, box_bytes), BX_ERROR_NULL_POINTER);
}

}  // namespace

// ---- bx_profile_begin / bx_profile_end, bx_field_bytes -------------------------------------------

TEST(Profile, NeedsTimestamps) {
    bx_backend_caps caps = RecordingBackend::default_caps();
    caps.timestamps = 0;
    RecordingBackend backend(caps);
    bx_context_desc desc = small_desc(backend.table());
    bx_context* context = nullptr;
    ASSERT_EQ(bx_context_create(&desc, &context, nullptr, 0), BX_OK);
    EXPECT_EQ(bx_profile_begin(context, 0, 64), BX_ERROR_UNSUPPORTED);
    bx_profile profile;
    EXPECT_EQ(bx_profile_end(context, &profile), BX_ERROR_INVALID_ARGUMENT) << "profiling never started";
    bx_context_destroy(context);
    expect_no_violations(backend);
}

TEST_F(CoreTest, ProfileRejectsBadSlotsAndNesting) {
    create();
    EXPECT_EQ(bx_profile_begin(nullptr, 0, 64), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_profile_begin(context, 0, 1), BX_ERROR_INVALID_ARGUMENT) << "one slot times nothing";
    EXPECT_EQ(bx_profile_begin(context, 60, 5), BX_ERROR_INVALID_ARGUMENT) << "past slot 63";
    EXPECT_EQ(bx_profile_begin(context, 65, 2), BX_ERROR_INVALID_ARGUMENT);
    ASSERT_EQ(bx_profile_begin(context, 10, 20), BX_OK);
    EXPECT_EQ(bx_profile_begin(context, 10, 20), BX_ERROR_INVALID_ARGUMENT) << "already on";
    EXPECT_EQ(bx_profile_end(context, nullptr), BX_ERROR_NULL_POINTER);
    bx_profile profile;
    EXPECT_EQ(bx_profile_end(context, &profile), BX_OK);
    EXPECT_EQ(profile.recordings, 0u);
    EXPECT_EQ(profile.total_ms, 0.0);
    EXPECT_EQ(bx_profile_end(context, &profile), BX_ERROR_INVALID_ARGUMENT) << "already off";
}

TEST_F(CoreTest, ProfileTimesEveryDispatchOfAnUpdate) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    ASSERT_EQ(bx_profile_begin(context, 4, 60), BX_OK);
    const std::vector<bx_pass> passes = update();
    // One timestamp at the start, then one right after every dispatch, in consecutive slots from 4.
    uint32_t expected_query = 4, dispatches = 0;
    bool previous_was_dispatch = false;
    for (const Job& job : backend.jobs()) {
        if (job.type == Job::TIMESTAMP) {
            EXPECT_EQ(job.query, expected_query++);
            EXPECT_TRUE(expected_query == 5 || previous_was_dispatch) << "a timestamp that ends no dispatch";
        }
        if (job.type == Job::DISPATCH) ++dispatches;
        previous_was_dispatch = job.type == Job::DISPATCH;
    }
    EXPECT_EQ(expected_query - 4, dispatches + 1);
    // The recording backend's slot i reads i microseconds: every interval is 1 us.
    bx_profile profile;
    ASSERT_EQ(bx_profile_end(context, &profile), BX_OK);
    EXPECT_EQ(profile.recordings, 1u);
    EXPECT_EQ(profile.untimed_dispatches, 0u);
    uint32_t counted = 0;
    for (uint32_t p = 0; p < BX_PASS_COUNT; ++p) {
        size_t expected = static_cast<size_t>(std::count(passes.begin(), passes.end(), bx_pass(p)));
        EXPECT_EQ(profile.dispatches[p], expected) << bx_pass_name(bx_pass(p));
        EXPECT_NEAR(profile.pass_ms[p], 0.001 * double(expected), 1e-9) << bx_pass_name(bx_pass(p));
        counted += profile.dispatches[p];
    }
    EXPECT_EQ(counted, dispatches);
    EXPECT_NEAR(profile.total_ms, 0.001 * double(dispatches), 1e-9);
    // Off again: the next update writes no timestamps.
    update();
    for (const Job& job : backend.jobs()) EXPECT_NE(job.type, Job::TIMESTAMP);
}

TEST_F(CoreTest, ProfileCountsWhatDidNotFitItsSlots) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    ASSERT_EQ(bx_profile_begin(context, 0, 3), BX_OK);  // the start and two dispatches
    const std::vector<bx_pass> passes = update();
    bx_profile profile;
    ASSERT_EQ(bx_profile_end(context, &profile), BX_OK);
    uint32_t timed = 0;
    for (uint32_t p = 0; p < BX_PASS_COUNT; ++p) timed += profile.dispatches[p];
    EXPECT_EQ(timed, 2u);
    EXPECT_EQ(profile.untimed_dispatches, passes.size() - 2);
}

TEST_F(CoreTest, FieldBytesCountWhatATracerReads) {
    create();
    EXPECT_EQ(bx_field_bytes(nullptr, 10), 0u);
    const uint64_t none = bx_field_bytes(context, 0);
    // The voxel map (4 bytes per voxel), the tree (8 bytes per node) and the cascade infos, per cascade.
    EXPECT_EQ(none, uint64_t(BX_CASCADE_VOXELS) * 4 + uint64_t(BX_TREE_NODES) * 8 + sizeof(bx_cascade_info));
    // Each brick in use: 512 one-byte samples and its 8-byte AABB.
    EXPECT_EQ(bx_field_bytes(context, 100) - none, 100u * (BX_BRICK_SAMPLES + 8u));
    EXPECT_LT(bx_field_bytes(context, desc.atlas_brick_capacity), bx_gpu_bytes(context));
}
