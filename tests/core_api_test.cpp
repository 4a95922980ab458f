// core_api_test.cpp - the core's contract (brixel.h, brixel_backend.h) checked on the recording backend,
// without a GPU. Every test ends with the recording backend's contract check (no violation) and a leak
// check (nothing left alive once the context is destroyed); see CoreTest::TearDown.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "brixel/brixel.h"
#include "core_test_support.h"
#include "pass_constants.h"  // the passes' push constants, as the recorded jobs carry them
#include "recording_backend.h"

using bxtest::CoreTest;
using bxtest::Job;
using bxtest::Mesh;
using bxtest::RecordingBackend;
using bxtest::count_pass;
using bxtest::expect_no_violations;
using bxtest::expect_nothing_pending;
using bxtest::kBakePasses;
using bxtest::pass_list;
using bxtest::small_desc;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

// ---- bx_result_name, bx_pass_name, bx_pass_spirv --------------------------------------------------

TEST(ResultName, EveryCodeHasItsName) {
    const struct { bx_result code; const char* name; } codes[] = {
        {BX_OK, "BX_OK"},
        {BX_ERROR_NULL_POINTER, "BX_ERROR_NULL_POINTER"},
        {BX_ERROR_INVALID_ARGUMENT, "BX_ERROR_INVALID_ARGUMENT"},
        {BX_ERROR_UNKNOWN_ID, "BX_ERROR_UNKNOWN_ID"},
        {BX_ERROR_CAPACITY, "BX_ERROR_CAPACITY"},
        {BX_ERROR_OUT_OF_MEMORY, "BX_ERROR_OUT_OF_MEMORY"},
        {BX_ERROR_BACKEND, "BX_ERROR_BACKEND"},
        {BX_ERROR_UNSUPPORTED, "BX_ERROR_UNSUPPORTED"},
        {BX_ERROR_VERSION, "BX_ERROR_VERSION"},
    };
    for (const auto& entry : codes) {
        const char* name = bx_result_name(entry.code);
        ASSERT_NE(name, nullptr) << entry.name;
        EXPECT_STREQ(name, entry.name);
    }
}

TEST(ResultName, UnknownCodeIsNotNull) {
    for (int code : {-1, 9, 100, 0x7FFFFFFF}) {
        const char* name = bx_result_name(static_cast<bx_result>(code));
        ASSERT_NE(name, nullptr) << code;
        EXPECT_GT(std::strlen(name), 0u) << code;
    }
}

TEST(PassName, EveryPassIsNamedAfterItsShader) {
    const char* names[BX_PASS_COUNT] = {"init_free_list", "transform", "voxelize_count", "allocate",
                                        "voxelize_scatter", "build_args", "emit_light", "emit_sdf",
                                        "brick_aabb", "tree_bottom", "tree_top", "trace", "invalidate", "gate",
                                        "trace_args"};
    for (uint32_t pass = 0; pass < BX_PASS_COUNT; ++pass) {
        const char* name = bx_pass_name(static_cast<bx_pass>(pass));
        ASSERT_NE(name, nullptr) << pass;
        EXPECT_STREQ(name, names[pass]);
    }
    EXPECT_NE(bx_pass_name(BX_PASS_COUNT), nullptr);
    EXPECT_NE(bx_pass_name(static_cast<bx_pass>(1000)), nullptr);
}

TEST(PassSpirv, EveryPassHasValidSpirv) {
    for (uint32_t pass = 0; pass < BX_PASS_COUNT; ++pass) {
        size_t size = 0;
        const uint32_t* words = bx_pass_spirv(static_cast<bx_pass>(pass), &size);
        ASSERT_NE(words, nullptr) << bx_pass_name(static_cast<bx_pass>(pass));
        EXPECT_GE(size, 20u);
        EXPECT_EQ(size % 4, 0u);
        EXPECT_EQ(words[0], 0x07230203u) << "SPIR-V magic";
    }
}

// ---- bx_context_desc_defaults ----------------------------------------------------------------------

TEST(ContextDesc, DefaultsAreTheDocumentedValues) {
    bx_context_desc desc;
    std::memset(&desc, 0xAB, sizeof(desc));
    bx_context_desc_defaults(&desc);
    EXPECT_EQ(desc.backend, nullptr);
    for (float c : desc.center) EXPECT_EQ(c, 0.0f);
    EXPECT_EQ(desc.cascade_count, 1u);
    EXPECT_EQ(desc.cascades[0].voxel_size, 1.0f);
    EXPECT_EQ(desc.cascades[0].flags, BX_CASCADE_STATIC);
    EXPECT_EQ(desc.max_instances, 1024u);
    EXPECT_EQ(desc.max_triangles_per_update, 1u << 19);
    EXPECT_EQ(desc.max_references_per_update, 1u << 21);
    EXPECT_EQ(desc.max_bricks_per_update, 8192u);
    EXPECT_EQ(desc.atlas_brick_capacity, 32768u);
    EXPECT_EQ(desc.exact_brick_max_triangles, 32u);
}

TEST(ContextDesc, DefaultsWithABackendCreateAContext) {
    RecordingBackend backend;
    bx_context_desc desc;
    bx_context_desc_defaults(&desc);
    desc.backend = backend.table();
    bx_context* context = nullptr;
    char message[256] = "";
    ASSERT_EQ(bx_context_create(&desc, &context, message, sizeof(message)), BX_OK) << message;
    bx_context_destroy(context);
    expect_no_violations(backend);
    EXPECT_EQ(backend.live_objects(), 0u);
}

TEST(ContextDesc, GpuBytesOfInvalidDescIsZero) {
    EXPECT_EQ(bx_context_gpu_bytes(nullptr), 0u);
    RecordingBackend backend;
    bx_context_desc desc = small_desc(backend.table());
    desc.cascade_count = 0;
    EXPECT_EQ(bx_context_gpu_bytes(&desc), 0u);
    desc = small_desc(backend.table());
    desc.cascades[0].voxel_size = kNaN;
    EXPECT_EQ(bx_context_gpu_bytes(&desc), 0u);
    EXPECT_EQ(backend.create_calls(), 0u) << "bx_context_gpu_bytes must not create anything";
}

// ---- bx_context_create: rejection -------------------------------------------------------------------

struct BadDesc {
    const char* what;
    bx_result expected;
    std::function<void(bx_context_desc&, bx_backend&)> spoil;  // the bx_backend is a copy of the table
};

TEST(ContextCreate, RejectsNullPointers) {
    RecordingBackend backend;
    bx_context_desc desc = small_desc(backend.table());
    bx_context* const sentinel = reinterpret_cast<bx_context*>(0x1234);
    bx_context* context = sentinel;
    char message[256] = "";

    EXPECT_EQ(bx_context_create(nullptr, &context, message, sizeof(message)), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(context, sentinel);
    EXPECT_GT(std::strlen(message), 0u);

    EXPECT_EQ(bx_context_create(&desc, nullptr, message, sizeof(message)), BX_ERROR_NULL_POINTER);

    message[0] = 0;
    desc.backend = nullptr;
    EXPECT_EQ(bx_context_create(&desc, &context, message, sizeof(message)), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(context, sentinel);
    EXPECT_GT(std::strlen(message), 0u);
    EXPECT_EQ(backend.live_objects(), 0u);
    EXPECT_EQ(backend.create_calls(), 0u);
}

TEST(ContextCreate, RejectsInvalidDescriptions) {
    const std::vector<BadDesc> cases = {
        {"backend version + 1", BX_ERROR_VERSION, [](bx_context_desc&, bx_backend& t) { t.version = BX_BACKEND_VERSION + 1; }},
        {"backend version 0", BX_ERROR_VERSION, [](bx_context_desc&, bx_backend& t) { t.version = 0; }},
        {"cascade_count 0", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.cascade_count = 0; }},
        {"cascade_count > BX_MAX_CASCADES", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.cascade_count = BX_MAX_CASCADES + 1; }},
        {"voxel_size 0", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.cascades[0].voxel_size = 0.0f; }},
        {"voxel_size -1", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.cascades[0].voxel_size = -1.0f; }},
        {"voxel_size -0", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.cascades[0].voxel_size = -0.0f; }},
        {"voxel_size NaN", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.cascades[0].voxel_size = kNaN; }},
        {"voxel_size Inf", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.cascades[0].voxel_size = kInf; }},
        {"second cascade's voxel_size NaN", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) {
             d.cascade_count = 2;
             d.cascades[1].voxel_size = kNaN;
             d.cascades[1].flags = BX_CASCADE_STATIC;
         }},
        {"center x NaN", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.center[0] = kNaN; }},
        {"center y Inf", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.center[1] = kInf; }},
        {"center z -Inf", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.center[2] = -kInf; }},
        {"max_instances 0", BX_ERROR_INVALID_ARGUMENT, [](bx_context_desc& d, bx_backend&) { d.max_instances = 0; }},
        {"max_instances > BX_MAX_INSTANCES", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.max_instances = BX_MAX_INSTANCES + 1; }},
        {"max_triangles_per_update 0", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.max_triangles_per_update = 0; }},
        {"max_references_per_update 0", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.max_references_per_update = 0; }},
        {"max_bricks_per_update 0", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.max_bricks_per_update = 0; }},
        {"atlas_brick_capacity 0", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.atlas_brick_capacity = 0; }},
        {"exact_brick_max_triangles over the limit", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.exact_brick_max_triangles = BX_EXACT_BRICK_MAX_TRIANGLES_LIMIT + 1; }},
        {"cascade flags 0 (holds nothing)", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.cascades[0].flags = 0; }},
        {"unknown flags on the second cascade", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) {
             d.cascade_count = 2;
             d.cascades[1].voxel_size = 2.0f;
             d.cascades[1].flags = BX_CASCADE_DYNAMIC | 8u;
         }},
    };
    for (const BadDesc& bad : cases) {
        SCOPED_TRACE(bad.what);
        RecordingBackend backend;
        bx_backend table = backend.table_copy();
        bx_context_desc desc = small_desc(&table);
        bad.spoil(desc, table);
        bx_context* const sentinel = reinterpret_cast<bx_context*>(0x1234);
        bx_context* context = sentinel;
        char message[256] = "";
        const bx_result result = bx_context_create(&desc, &context, message, sizeof(message));
        EXPECT_EQ(result, bad.expected) << bx_result_name(result);
        EXPECT_EQ(context, sentinel) << "out_context must be untouched on failure";
        EXPECT_GT(std::strlen(message), 0u) << "no message";
        EXPECT_EQ(backend.live_objects(), 0u) << "backend objects left alive";
        EXPECT_EQ(bx_context_gpu_bytes(&desc), 0u) << "bx_context_gpu_bytes of an invalid desc";
        if (result == BX_OK) bx_context_destroy(context);
        expect_no_violations(backend);
    }
}

TEST(ContextCreate, RejectsTableWithMissingRequiredEntry) {
    const std::vector<std::pair<const char*, std::function<void(bx_backend&)>>> cases = {
        {"get_caps", [](bx_backend& t) { t.get_caps = nullptr; }},
        {"create_buffer", [](bx_backend& t) { t.create_buffer = nullptr; }},
        {"create_image", [](bx_backend& t) { t.create_image = nullptr; }},
        {"destroy_resource", [](bx_backend& t) { t.destroy_resource = nullptr; }},
        {"create_pipeline", [](bx_backend& t) { t.create_pipeline = nullptr; }},
        {"destroy_pipeline", [](bx_backend& t) { t.destroy_pipeline = nullptr; }},
        {"cmd_dispatch", [](bx_backend& t) { t.cmd_dispatch = nullptr; }},
        {"cmd_copy_buffer", [](bx_backend& t) { t.cmd_copy_buffer = nullptr; }},
        {"cmd_fill_buffer", [](bx_backend& t) { t.cmd_fill_buffer = nullptr; }},
        {"cmd_update_buffer", [](bx_backend& t) { t.cmd_update_buffer = nullptr; }},
        {"read_buffer", [](bx_backend& t) { t.read_buffer = nullptr; }},
        {"read_image", [](bx_backend& t) { t.read_image = nullptr; }},
    };
    for (const auto& entry : cases) {
        SCOPED_TRACE(entry.first);
        RecordingBackend backend;
        bx_backend table = backend.table_copy();
        entry.second(table);
        bx_context_desc desc = small_desc(&table);
        bx_context* context = nullptr;
        char message[256] = "";
        const bx_result result = bx_context_create(&desc, &context, message, sizeof(message));
        EXPECT_NE(result, BX_OK) << "a table without a required entry was accepted";
        EXPECT_EQ(context, nullptr);
        EXPECT_GT(std::strlen(message), 0u);
        EXPECT_EQ(backend.live_objects(), 0u);
        if (result == BX_OK) bx_context_destroy(context);
    }
}

TEST(ContextCreate, OptionalTimestampEntriesMayBeNull) {
    bx_backend_caps caps = RecordingBackend::default_caps();
    caps.timestamps = 0;  // the recording backend then leaves cmd_timestamp and read_timestamps NULL
    RecordingBackend backend(caps);
    ASSERT_EQ(backend.table()->cmd_timestamp, nullptr);
    bx_context_desc desc = small_desc(backend.table());
    bx_context* context = nullptr;
    char message[256] = "";
    ASSERT_EQ(bx_context_create(&desc, &context, message, sizeof(message)), BX_OK) << message;
    int command_storage = 0;
    EXPECT_EQ(bx_update(context, &command_storage), BX_OK) << bx_context_last_error(context);
    bx_context_destroy(context);
    expect_no_violations(backend);
    EXPECT_EQ(backend.live_objects(), 0u);
}

TEST(ContextCreate, AtlasLargerThanTheDeviceAllowsFailsCleanly) {
    bx_backend_caps caps = RecordingBackend::default_caps();
    caps.max_image_dimension_3d = 64;  // 1 x 8 x 64 bricks (64 x 8 x 1 texels each): 512 bricks at most
    RecordingBackend backend(caps);
    bx_context_desc desc = small_desc(backend.table());
    desc.atlas_brick_capacity = 4096;
    bx_context* context = nullptr;
    char message[256] = "";
    const bx_result result = bx_context_create(&desc, &context, message, sizeof(message));
    EXPECT_NE(result, BX_OK);
    EXPECT_EQ(context, nullptr);
    EXPECT_GT(std::strlen(message), 0u);
    EXPECT_EQ(backend.live_objects(), 0u);
    if (result == BX_OK) bx_context_destroy(context);
    expect_no_violations(backend);  // in particular: no image over max_image_dimension_3d was requested
}

// The atlas layout of brixel_shared.h, as the host reads it: every sample of every brick has its own
// texel inside the atlas, and each row of a brick (fixed j: 8 z slices of 8 samples) is one aligned run of
// BX_ATLAS_BRICK_WIDTH bytes, a cache line of a linear image.
TEST(AtlasLayout, EveryBrickRowIsOneAlignedRunOfTheAtlas) {
    const uint32_t ab[3] = {3, 2, 4};
    const uint64_t bytes = uint64_t(ab[0]) * BX_ATLAS_BRICK_WIDTH * ab[1] * BX_ATLAS_BRICK_HEIGHT * ab[2];
    std::set<uint64_t> seen;
    for (uint32_t b = 0; b < ab[0] * ab[1] * ab[2]; ++b)
        for (uint32_t j = 0; j < BX_BRICK_RES; ++j) {
            const uint64_t row = bx_atlas_texel_index(ab, b, 0, j, 0);
            EXPECT_EQ(row % BX_ATLAS_BRICK_WIDTH, 0u) << "brick " << b << " row " << j;
            for (uint32_t k = 0; k < BX_BRICK_RES; ++k)
                for (uint32_t i = 0; i < BX_BRICK_RES; ++i) {
                    const uint64_t t = bx_atlas_texel_index(ab, b, i, j, k);
                    EXPECT_EQ(t, row + i + BX_BRICK_RES * k);
                    EXPECT_LT(t, bytes);
                    seen.insert(t);
                }
        }
    EXPECT_EQ(seen.size(), bytes);  // no two samples share a texel, and no texel is left over
}

TEST(ContextCreate, MessageIsTruncatedAndTerminated) {
    RecordingBackend backend;
    bx_context_desc desc = small_desc(backend.table());
    desc.cascade_count = 0;
    bx_context* context = nullptr;
    char message[16];
    std::memset(message, 'x', sizeof(message));
    EXPECT_EQ(bx_context_create(&desc, &context, message, 5), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_LE(std::strlen(message), 4u);
    for (size_t i = 5; i < sizeof(message); ++i) EXPECT_EQ(message[i], 'x') << "wrote past message_size at " << i;

    std::memset(message, 'x', sizeof(message));
    EXPECT_EQ(bx_context_create(&desc, &context, message, 0), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(message[0], 'x') << "message_size 0 must write nothing";

    EXPECT_EQ(bx_context_create(&desc, &context, nullptr, 0), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(bx_context_create(&desc, &context, nullptr, 256), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(context, nullptr);
}

// ---- bx_context_create: resources, fault injection ---------------------------------------------------

TEST_F(CoreTest, CreatesOnePipelinePerPassWithTheEmbeddedSpirv) {
    create();
    EXPECT_EQ(backend.live_pipelines(), static_cast<size_t>(BX_PASS_COUNT));
    std::set<bx_pass> passes;
    for (const auto& entry : backend.pipelines()) {
        const bxtest::Pipeline& pipe = entry.second;
        EXPECT_TRUE(passes.insert(pipe.pass).second) << "two pipelines of " << bx_pass_name(pipe.pass);
        size_t size = 0;
        const uint32_t* words = bx_pass_spirv(pipe.pass, &size);
        ASSERT_NE(words, nullptr);
        EXPECT_EQ(pipe.spirv.size() * 4, size) << bx_pass_name(pipe.pass);
        EXPECT_TRUE(std::equal(pipe.spirv.begin(), pipe.spirv.end(), words)) << bx_pass_name(pipe.pass);
    }
    EXPECT_EQ(passes.size(), static_cast<size_t>(BX_PASS_COUNT));
    EXPECT_EQ(backend.live_images(), 1u) << "one atlas";
    EXPECT_TRUE(backend.jobs().empty()) << "bx_context_create initialises nothing on the GPU";
    EXPECT_STREQ(bx_context_last_error(context), "");
}

TEST_F(CoreTest, GpuBytesMatchWhatTheBackendAllocated) {
    const uint64_t predicted = bx_context_gpu_bytes(&desc);
    create();
    EXPECT_GT(predicted, 0u);
    EXPECT_EQ(bx_gpu_bytes(context), predicted);
    EXPECT_EQ(backend.live_bytes(), bx_gpu_bytes(context)) << "bytes of the buffers and images on the backend";
    EXPECT_GE(bx_gpu_bytes(context), uint64_t(desc.atlas_brick_capacity) * BX_BRICK_SAMPLES);
}

TEST(ContextFaults, FailingEachCreateCallFailsCleanly) {
    // Count the create_* calls of one successful creation.
    uint32_t calls = 0;
    {
        RecordingBackend probe;
        bx_context_desc desc = small_desc(probe.table());
        bx_context* context = nullptr;
        ASSERT_EQ(bx_context_create(&desc, &context, nullptr, 0), BX_OK);
        calls = probe.create_calls();
        bx_context_destroy(context);
        ASSERT_EQ(probe.live_objects(), 0u);
    }
    ASSERT_GE(calls, static_cast<uint32_t>(BX_PASS_COUNT) + 1u) << "a pipeline per pass and an atlas at least";
    for (uint32_t nth = 1; nth <= calls; ++nth) {
        SCOPED_TRACE("failing create call " + std::to_string(nth) + " of " + std::to_string(calls));
        RecordingBackend backend;
        backend.fail_create_call(nth);
        bx_context_desc desc = small_desc(backend.table());
        bx_context* const sentinel = reinterpret_cast<bx_context*>(0x1234);
        bx_context* context = sentinel;
        char message[256] = "";
        const bx_result result = bx_context_create(&desc, &context, message, sizeof(message));
        EXPECT_TRUE(result == BX_ERROR_OUT_OF_MEMORY || result == BX_ERROR_BACKEND) << bx_result_name(result);
        EXPECT_EQ(context, sentinel);
        EXPECT_GT(std::strlen(message), 0u);
        EXPECT_EQ(backend.live_objects(), 0u) << backend.live_resources() << " resources, "
                                              << backend.live_pipelines() << " pipelines left alive";
        EXPECT_EQ(backend.create_calls(), nth) << "creation must stop at the first failure";
        expect_no_violations(backend);
        if (result == BX_OK) bx_context_destroy(context);
    }
}

// ---- bx_context_destroy -----------------------------------------------------------------------------

TEST(ContextDestroy, NullIsIgnored) { bx_context_destroy(nullptr); }

TEST_F(CoreTest, DestroyReleasesEverything) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());
    update();
    const size_t test_buffers = 2;
    EXPECT_GT(backend.live_objects(), test_buffers);
    bx_context_destroy(context);
    context = nullptr;
    EXPECT_EQ(backend.live_resources(), test_buffers) << "only the test's vertex and index buffers remain";
    EXPECT_EQ(backend.live_pipelines(), 0u);
    EXPECT_NE(backend.resource(cube.vertices), nullptr) << "the core destroyed a buffer it does not own";
    EXPECT_NE(backend.resource(cube.indices), nullptr) << "the core destroyed a buffer it does not own";
}

TEST(ContextDestroy, TwoContextsOnTwoBackendsCoexist) {
    RecordingBackend backend_a, backend_b;
    bx_context_desc desc_a = small_desc(backend_a.table());
    bx_context_desc desc_b = small_desc(backend_b.table());
    desc_b.cascades[0].voxel_size = 0.25f;
    bx_context *a = nullptr, *b = nullptr;
    ASSERT_EQ(bx_context_create(&desc_a, &a, nullptr, 0), BX_OK);
    ASSERT_EQ(bx_context_create(&desc_b, &b, nullptr, 0), BX_OK);
    const size_t objects_b = backend_b.live_objects();
    {
        Mesh cube_a(backend_a, 12), cube_b(backend_b, 12);
        bx_instance_desc instance_a = cube_a.instance();
        bx_instance_id id = 0;
        ASSERT_EQ(bx_instance_create(a, &instance_a, &id), BX_OK);
        EXPECT_EQ(bx_instance_count(a), 1u);
        EXPECT_EQ(bx_instance_count(b), 0u);

        int list_a = 0, list_b = 0;
        ASSERT_EQ(bx_update(a, &list_a), BX_OK);
        ASSERT_EQ(bx_update(b, &list_b), BX_OK);
        EXPECT_GT(count_pass(backend_a.dispatched_passes(), BX_PASS_TRANSFORM), 0u);
        EXPECT_EQ(count_pass(backend_b.dispatched_passes(), BX_PASS_TRANSFORM), 0u) << "b has no instance";

        bx_cascade_info info_a{}, info_b{};
        ASSERT_EQ(bx_get_cascade_info(a, 0, &info_a), BX_OK);
        ASSERT_EQ(bx_get_cascade_info(b, 0, &info_b), BX_OK);
        EXPECT_EQ(info_a.voxel_size, 1.0f);
        EXPECT_EQ(info_b.voxel_size, 0.25f);

        bx_context_destroy(a);
        EXPECT_EQ(backend_a.live_objects(), 2u) << "a's backend holds only the test mesh";
        EXPECT_EQ(backend_b.live_objects(), objects_b + 2u) << "destroying a touched b's backend";

        backend_b.clear_jobs();
        bx_instance_desc instance_b = cube_b.instance();
        ASSERT_EQ(bx_instance_create(b, &instance_b, &id), BX_OK);
        ASSERT_EQ(bx_update(b, &list_b), BX_OK);
        EXPECT_GT(count_pass(backend_b.dispatched_passes(), BX_PASS_TRANSFORM), 0u);
        bx_context_destroy(b);
    }
    for (RecordingBackend* backend : {&backend_a, &backend_b}) {
        expect_no_violations(*backend);
        EXPECT_EQ(backend->live_objects(), 0u);
    }
}

TEST(ContextDestroy, TwoContextsOnOneBackendAreIndependent) {
    RecordingBackend backend;
    bx_context_desc desc = small_desc(backend.table());
    bx_context *a = nullptr, *b = nullptr;
    ASSERT_EQ(bx_context_create(&desc, &a, nullptr, 0), BX_OK);
    const size_t objects_one = backend.live_objects();
    ASSERT_EQ(bx_context_create(&desc, &b, nullptr, 0), BX_OK);
    EXPECT_EQ(backend.live_objects(), 2 * objects_one);
    bx_context_destroy(a);
    EXPECT_EQ(backend.live_objects(), objects_one);
    int list = 0;
    EXPECT_EQ(bx_update(b, &list), BX_OK) << "b used something a destroyed";
    bx_context_destroy(b);
    EXPECT_EQ(backend.live_objects(), 0u);
    expect_no_violations(backend);
}

// ---- Instances --------------------------------------------------------------------------------------

struct BadInstance {
    std::string what;
    bx_result expected;
    std::function<void(bx_instance_desc&)> spoil;
};

std::vector<BadInstance> bad_instances() {
    std::vector<BadInstance> cases = {
        {"vertex_buffer 0", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_buffer = 0; }},
        {"index_buffer 0", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.index_buffer = 0; }},
        {"aabb_min.x > aabb_max.x", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.aabb_min[0] = 2.0f; }},
        {"aabb_min.z > aabb_max.z", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.aabb_max[2] = -2.0f; }},
        {"triangle_count 0", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.triangle_count = 0; }},
        {"vertex_count 0", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_count = 0; }},
        {"vertex_stride 0", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_stride = 0; }},
        {"vertex_stride 8", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_stride = 8; }},
        {"vertex_stride 14", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_stride = 14; }},
        {"vertex_stride 256", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_stride = 256; }},
        {"vertex_stride 254", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_stride = 254; }},
        {"vertex_offset 2", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_offset = 2; }},
        {"index_offset 2", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.index_offset = 2; }},
        {"index_offset 6 (UINT16)", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) {
             d.index_format = BX_INDEX_FORMAT_UINT16;
             d.index_offset = 6;
         }},
        {"vertex_format 0", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) { d.vertex_format = static_cast<bx_vertex_format>(0); }},
        {"vertex_format 2", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) {
             // 2 is outside the C++ range of bx_vertex_format (0..1); a C caller may store it, so store
             // the int as C would instead of a UB static_cast.
             const int two = 2;
             static_assert(sizeof(d.vertex_format) == sizeof(two), "C enum is an int");
             std::memcpy(&d.vertex_format, &two, sizeof(two));
         }},
        {"index_format 8", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) { d.index_format = static_cast<bx_index_format>(8); }},
        {"index_format 0", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) { d.index_format = static_cast<bx_index_format>(0); }},
    };
    for (int i = 0; i < 12; ++i) {
        cases.push_back({"transform[" + std::to_string(i) + "] NaN", BX_ERROR_INVALID_ARGUMENT,
                         [i](bx_instance_desc& d) { d.transform[i] = kNaN; }});
        cases.push_back({"transform[" + std::to_string(i) + "] -Inf", BX_ERROR_INVALID_ARGUMENT,
                         [i](bx_instance_desc& d) { d.transform[i] = -kInf; }});
    }
    for (int axis = 0; axis < 3; ++axis) {
        cases.push_back({"aabb_min[" + std::to_string(axis) + "] NaN", BX_ERROR_INVALID_ARGUMENT,
                         [axis](bx_instance_desc& d) { d.aabb_min[axis] = kNaN; }});
        cases.push_back({"aabb_max[" + std::to_string(axis) + "] NaN", BX_ERROR_INVALID_ARGUMENT,
                         [axis](bx_instance_desc& d) { d.aabb_max[axis] = kNaN; }});
        cases.push_back({"aabb_min[" + std::to_string(axis) + "] -Inf", BX_ERROR_INVALID_ARGUMENT,
                         [axis](bx_instance_desc& d) { d.aabb_min[axis] = -kInf; }});
        cases.push_back({"aabb_max[" + std::to_string(axis) + "] Inf", BX_ERROR_INVALID_ARGUMENT,
                         [axis](bx_instance_desc& d) { d.aabb_max[axis] = kInf; }});
    }
    return cases;
}

TEST_F(CoreTest, InstanceCreateRejectsInvalidDescriptions) {
    create();
    Mesh& cube = mesh();
    add_instance(cube.instance());  // one live instance, to see that nothing changes
    for (const BadInstance& bad : bad_instances()) {
        SCOPED_TRACE(bad.what);
        bx_instance_desc instance = cube.instance();
        bad.spoil(instance);
        bx_instance_id id = 0xDEADu;
        const bx_result result = bx_instance_create(context, &instance, &id);
        EXPECT_EQ(result, bad.expected) << bx_result_name(result);
        EXPECT_EQ(id, 0xDEADu) << "out_id written on error";
        EXPECT_EQ(bx_instance_count(context), 1u);
        EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u) << "no message";
    }
    // Nothing changed: the next update has nothing to rebuild (the one instance was baked before).
    update();
    expect_nothing_pending(context);
    EXPECT_EQ(count_pass(update(), BX_PASS_TRANSFORM), 0u) << "a rejected instance_create changed the scene";
}

TEST_F(CoreTest, InstanceCreateRejectsNullPointers) {
    create();
    Mesh& cube = mesh();
    bx_instance_desc instance = cube.instance();
    bx_instance_id id = 0xDEADu;
    EXPECT_EQ(bx_instance_create(nullptr, &instance, &id), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_instance_create(context, nullptr, &id), BX_ERROR_NULL_POINTER);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    EXPECT_EQ(bx_instance_create(context, &instance, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    EXPECT_EQ(id, 0xDEADu);
    EXPECT_EQ(bx_instance_count(context), 0u);
}

TEST_F(CoreTest, InstanceCreateAcceptsTheBoundaries) {
    create();
    Mesh& cube = mesh();
    std::vector<std::pair<const char*, std::function<void(bx_instance_desc&)>>> cases = {
        {"vertex_stride 12", [](bx_instance_desc& d) { d.vertex_stride = 12; }},
        {"vertex_stride 252", [](bx_instance_desc& d) { d.vertex_stride = 252; }},
        {"vertex_offset 4", [](bx_instance_desc& d) { d.vertex_offset = 4; }},
        {"index_offset 4, UINT16", [](bx_instance_desc& d) {
             d.index_format = BX_INDEX_FORMAT_UINT16;
             d.index_offset = 4;
         }},
        {"flat AABB (min == max on z)", [](bx_instance_desc& d) { d.aabb_min[2] = d.aabb_max[2] = 0.0f; }},
        {"one triangle, one vertex", [](bx_instance_desc& d) { d.triangle_count = d.vertex_count = 1; }},
    };
    uint32_t count = 0;
    for (const auto& entry : cases) {
        SCOPED_TRACE(entry.first);
        bx_instance_desc instance = cube.instance();
        entry.second(instance);
        bx_instance_id id = 0;
        EXPECT_EQ(bx_instance_create(context, &instance, &id), BX_OK) << bx_context_last_error(context);
        EXPECT_EQ(bx_instance_count(context), ++count);
    }
}

TEST_F(CoreTest, InstanceCreateStopsAtMaxInstances) {
    desc.max_instances = 3;
    create();
    Mesh& cube = mesh();
    std::vector<bx_instance_id> ids;
    for (int i = 0; i < 3; ++i) ids.push_back(add_instance(cube.instance()));
    bx_instance_desc instance = cube.instance();
    bx_instance_id id = 0xDEADu;
    EXPECT_EQ(bx_instance_create(context, &instance, &id), BX_ERROR_CAPACITY);
    EXPECT_EQ(id, 0xDEADu);
    EXPECT_EQ(bx_instance_count(context), 3u);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    // Destroying one frees its slot.
    EXPECT_EQ(bx_instance_destroy(context, ids[1]), BX_OK);
    EXPECT_EQ(bx_instance_count(context), 2u);
    EXPECT_EQ(bx_instance_create(context, &instance, &id), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(bx_instance_count(context), 3u);
}

TEST_F(CoreTest, InstanceDestroyRejectsUnknownIds) {
    create();
    Mesh& cube = mesh();
    const bx_instance_id id = add_instance(cube.instance());
    EXPECT_EQ(bx_instance_destroy(context, BX_INVALID_INSTANCE), BX_ERROR_UNKNOWN_ID);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    EXPECT_EQ(bx_instance_destroy(context, id + 12345u), BX_ERROR_UNKNOWN_ID);
    EXPECT_EQ(bx_instance_destroy(context, 0xFFFFFFFFu), BX_ERROR_UNKNOWN_ID);
    EXPECT_EQ(bx_instance_count(context), 1u);
    EXPECT_EQ(bx_instance_destroy(context, id), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(bx_instance_count(context), 0u);
    EXPECT_EQ(bx_instance_destroy(context, id), BX_ERROR_UNKNOWN_ID) << "destroyed twice";
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    EXPECT_EQ(bx_instance_count(context), 0u);
    EXPECT_EQ(bx_instance_destroy(nullptr, id), BX_ERROR_NULL_POINTER);
}

TEST_F(CoreTest, InstanceIdsAreNeverReused) {
    desc.max_instances = 2;
    create();
    Mesh& cube = mesh();
    std::set<bx_instance_id> seen;
    for (int round = 0; round < 50; ++round) {
        const bx_instance_id id = add_instance(cube.instance());
        EXPECT_NE(id, BX_INVALID_INSTANCE);
        EXPECT_TRUE(seen.insert(id).second) << "id " << id << " reused in round " << round;
        EXPECT_EQ(bx_instance_destroy(context, id), BX_OK);
    }
    EXPECT_EQ(bx_instance_count(context), 0u);
    // A destroyed id stays unknown even after its slot was reused.
    EXPECT_EQ(bx_instance_destroy(context, *seen.begin()), BX_ERROR_UNKNOWN_ID);
}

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

    // The per-brick passes take their group counts from the arguments the last build_args wrote: an
    // indirect dispatch whose arguments lie in a buffer that build_args had bound.
    const Job* build_args = nullptr;
    for (const Job& job : backend.jobs()) {
        if (job.type != Job::DISPATCH) continue;
        if (job.pass == BX_PASS_BUILD_ARGS) build_args = &job;
        if (job.pass == BX_PASS_EMIT_LIGHT || job.pass == BX_PASS_EMIT_SDF ||
            job.pass == BX_PASS_BRICK_AABB) {
            EXPECT_TRUE(job.indirect) << bx_pass_name(job.pass) << " is a per-brick pass: indirect";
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
    const Job* transform = nullptr;
    for (const Job& job : backend.jobs())
        if (job.type == Job::DISPATCH && job.pass == BX_PASS_TRANSFORM) transform = &job;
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

TEST_F(CoreTest, TooManyTrianglesIsACapacityErrorAndRecordsNothing) {
    desc.max_triangles_per_update = 30;
    create();
    Mesh& cube = mesh();  // 12 triangles
    const bx_instance_id a = add_instance(cube.instance());
    add_instance(cube.instance(3.0f));
    EXPECT_TRUE(update().size() > 0) << "24 triangles fit into 30";
    const bx_instance_id c = add_instance(cube.instance(6.0f));  // 36 > 30
    backend.clear_jobs();
    EXPECT_EQ(bx_update(context, command_list), BX_ERROR_CAPACITY);
    EXPECT_TRUE(backend.jobs().empty()) << backend.jobs().size() << " jobs recorded by a failing update";
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    // Back within budget, the next update rebuilds.
    ASSERT_EQ(bx_instance_destroy(context, c), BX_OK);
    ASSERT_EQ(bx_instance_destroy(context, a), BX_OK);
    add_instance(cube.instance(9.0f));
    EXPECT_EQ(count_pass(update(), BX_PASS_TRANSFORM), 2u);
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

// ---- bx_trace ----------------------------------------------------------------------------------------

class TraceTest : public CoreTest {
protected:
    void SetUp() override {
        CoreTest::SetUp();
        desc.cascade_count = 2;
        desc.cascades[1] = {2.0f, BX_CASCADE_STATIC};
        create();
        rays = backend.make_buffer(nullptr, 1024 * sizeof(bx_ray), BX_BUFFER_USAGE_STORAGE, "rays");
        hits = backend.make_buffer(nullptr, 1024 * sizeof(bx_hit), BX_BUFFER_USAGE_STORAGE, "hits");
        update();
        backend.clear_jobs();
    }
    void TearDown() override {
        backend.table()->destroy_resource(backend.table()->user, rays);
        backend.table()->destroy_resource(backend.table()->user, hits);
        CoreTest::TearDown();
    }
    bx_trace_desc valid(uint32_t ray_count = 1024) const {
        return bx_trace_desc{command_list, rays, hits, ray_count, 0, 1, 512, 0};
    }
    bx_resource rays = 0, hits = 0;
};

TEST_F(TraceTest, RejectsInvalidInput) {
    bx_trace_desc trace = valid();
    EXPECT_EQ(bx_trace(nullptr, &trace), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_trace(context, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);

    const std::vector<std::pair<const char*, std::function<void(bx_trace_desc&)>>> cases = {
        {"command_list NULL", [](bx_trace_desc& t) { t.command_list = nullptr; }},
        {"rays 0", [](bx_trace_desc& t) { t.rays = 0; }},
        {"hits 0", [](bx_trace_desc& t) { t.hits = 0; }},
        {"ray_count 0", [](bx_trace_desc& t) { t.ray_count = 0; }},
        {"cascade_first > cascade_last", [](bx_trace_desc& t) { t.cascade_first = 1; t.cascade_last = 0; }},
        {"cascade_last == cascade_count", [](bx_trace_desc& t) { t.cascade_last = 2; }},
        {"cascade_first == cascade_last == cascade_count", [](bx_trace_desc& t) { t.cascade_first = t.cascade_last = 2; }},
        {"cascade_last huge", [](bx_trace_desc& t) { t.cascade_last = 0xFFFFFFFFu; }},
        {"max_iterations 0", [](bx_trace_desc& t) { t.max_iterations = 0; }},
    };
    for (const auto& entry : cases) {
        SCOPED_TRACE(entry.first);
        trace = valid();
        entry.second(trace);
        const bx_result result = bx_trace(context, &trace);
        if (trace.command_list == nullptr) {
            EXPECT_EQ(result, BX_ERROR_NULL_POINTER);
        } else if (trace.rays == 0 || trace.hits == 0) {
            EXPECT_TRUE(result == BX_ERROR_INVALID_ARGUMENT || result == BX_ERROR_NULL_POINTER) << bx_result_name(result);
        } else {
            EXPECT_EQ(result, BX_ERROR_INVALID_ARGUMENT) << bx_result_name(result);
        }
        EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    }
    EXPECT_TRUE(backend.jobs().empty()) << "a rejected bx_trace recorded work";
}

TEST_F(TraceTest, RecordsOneTraceDispatch) {
    bx_trace_desc trace = valid();
    trace.cascade_first = 1;
    trace.max_iterations = 77;
    ASSERT_EQ(bx_trace(context, &trace), BX_OK) << bx_context_last_error(context);
    const std::vector<bx_pass> passes = backend.dispatched_passes();
    ASSERT_EQ(passes.size(), 1u) << pass_list(passes);
    EXPECT_EQ(passes[0], BX_PASS_TRACE);
    const Job& job = backend.jobs().back();
    EXPECT_EQ(job.command_list, command_list);
    bool binds_rays = false, binds_hits = false;
    for (const bx_binding& binding : job.bindings) {
        binds_rays |= binding.resource == rays;
        binds_hits |= binding.resource == hits;
    }
    EXPECT_TRUE(binds_rays);
    EXPECT_TRUE(binds_hits);
    ASSERT_GE(job.push_constants.size(), sizeof(bx_trace_constants));
    const bx_trace_constants pc = job.constants<bx_trace_constants>();
    EXPECT_EQ(pc.ray_count, 1024u);
    EXPECT_EQ(pc.cascade_first, 1u);
    EXPECT_EQ(pc.cascade_last, 1u);
    EXPECT_EQ(pc.max_iterations, 77u);
}

// The wavefront's scratch: a header, the states and two queues, each at the offset alignment (256 here).
TEST_F(TraceTest, ScratchBytesHoldTheHeaderStatesAndTwoQueues) {
    EXPECT_EQ(bx_trace_scratch_bytes(nullptr, 100), 0u);
    EXPECT_EQ(bx_trace_scratch_bytes(context, 0), 0u);
    const uint64_t align = backend.caps().storage_buffer_offset_alignment;
    for (uint32_t n : {1u, 1000u, 1024u, 1000000u}) {
        SCOPED_TRACE(n);
        const uint64_t bytes = bx_trace_scratch_bytes(context, n);
        EXPECT_GE(bytes, BX_TRACE_HEADER_WORDS * 4ull + n * uint64_t(sizeof(bx_trace_state)) + 2ull * 4 * n);
        EXPECT_LE(bytes, BX_TRACE_HEADER_WORDS * 4ull + n * uint64_t(sizeof(bx_trace_state)) + 2ull * 4 * n + 3 * align);
    }
    EXPECT_EQ(sizeof(bx_trace_state), 48u) << "the HLSL layout of bx_trace_state (std430) is 48 bytes";
}

// With a scratch buffer: a clear of the header, then trace, (trace_args, trace) x 2: the first pass takes
// every ray directly, the later ones resume queue 0, then queue 1, through indirect arguments in the
// scratch; only the last pass has no step limit. The recording backend checks that every binding lies
// inside its buffer at an aligned offset and that the indirect buffer has INDIRECT usage.
TEST_F(TraceTest, WavefrontRecordsItsPassesInsideTheScratch) {
    const uint64_t bytes = bx_trace_scratch_bytes(context, 1024);
    const bx_resource scratch =
        backend.make_buffer(nullptr, bytes, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT, "scratch");
    bx_trace_desc trace = valid();
    trace.scratch = scratch;
    ASSERT_EQ(bx_trace(context, &trace), BX_OK) << bx_context_last_error(context);
    const std::vector<bx_pass> passes = backend.dispatched_passes();
    const std::vector<bx_pass> expected = {BX_PASS_TRACE, BX_PASS_TRACE_ARGS, BX_PASS_TRACE, BX_PASS_TRACE_ARGS,
                                           BX_PASS_TRACE};
    ASSERT_EQ(passes, expected) << pass_list(passes);
    ASSERT_EQ(BX_TRACE_WAVEFRONT_PASSES, 3u);
    const Job* fill = nullptr;
    std::vector<const Job*> traces, args;
    for (const Job& job : backend.jobs()) {
        if (job.type == Job::FILL && !fill && traces.empty()) fill = &job;
        if (job.type != Job::DISPATCH) continue;
        (job.pass == BX_PASS_TRACE ? traces : args).push_back(&job);
    }
    ASSERT_NE(fill, nullptr) << "the queue counts are cleared before the first pass";
    EXPECT_EQ(fill->dst, scratch);
    EXPECT_EQ(fill->dst_offset, 0u);
    EXPECT_EQ(fill->value, 0u);
    EXPECT_GE(fill->size, 8u);
    const uint32_t queue_in[3] = {BX_TRACE_FIRST_PASS, 0u, 1u};
    const uint32_t trips[3] = {BX_TRACE_WAVEFRONT_TRIPS, BX_TRACE_WAVEFRONT_TRIPS, 0u};
    for (size_t p = 0; p < traces.size(); ++p) {
        SCOPED_TRACE(p);
        const bx_trace_constants pc = traces[p]->constants<bx_trace_constants>();
        EXPECT_EQ(pc.queue_in, queue_in[p]);
        EXPECT_EQ(pc.pass_trips, trips[p]);
        EXPECT_EQ(pc.ray_count, 1024u);
        EXPECT_EQ(traces[p]->indirect, p > 0);
        if (p > 0) {
            EXPECT_EQ(traces[p]->indirect_buffer, scratch);
            EXPECT_EQ(traces[p]->indirect_offset, (BX_TRACE_QUEUE_ARGS + 4ull * queue_in[p]) * 4);
            const bx_trace_args_constants ac = args[p - 1]->constants<bx_trace_args_constants>();
            EXPECT_EQ(ac.queue, queue_in[p]) << "trace_args writes the arguments of the queue the next pass reads";
            EXPECT_EQ(ac.max_group_count, backend.caps().max_group_count);
        }
        // Bindings 7..10 (header, states, queue in, queue out) are in the scratch, the queues apart.
        ASSERT_EQ(traces[p]->bindings.size(), 11u);
        for (int b = 7; b <= 10; ++b) EXPECT_EQ(traces[p]->bindings[b].resource, scratch) << "binding " << b;
        EXPECT_NE(traces[p]->bindings[9].offset, traces[p]->bindings[10].offset);
        EXPECT_GE(traces[p]->bindings[8].size, 1024u * sizeof(bx_trace_state));
    }
    backend.table()->destroy_resource(backend.table()->user, scratch);
}

TEST_F(TraceTest, TenMillionRaysStayWithinTheGroupLimit) {
    ASSERT_EQ(backend.caps().max_group_count, 65535u);
    // Buffers of 10M rays and hits without host memory: the dispatch is only recorded.
    const bx_resource many_rays = backend.make_virtual_buffer(10000000ull * sizeof(bx_ray), BX_BUFFER_USAGE_STORAGE, "10M rays");
    const bx_resource many_hits = backend.make_virtual_buffer(10000000ull * sizeof(bx_hit), BX_BUFFER_USAGE_STORAGE, "10M hits");
    bx_trace_desc trace = valid(10000000u);
    trace.rays = many_rays;
    trace.hits = many_hits;
    ASSERT_EQ(bx_trace(context, &trace), BX_OK) << bx_context_last_error(context);
    const std::vector<bx_pass> passes = backend.dispatched_passes();
    ASSERT_EQ(passes.size(), 1u) << pass_list(passes);
    ASSERT_EQ(passes[0], BX_PASS_TRACE);
    const Job& job = backend.jobs().back();
    ASSERT_FALSE(job.indirect);
    for (uint32_t axis = 0; axis < 3; ++axis) {
        EXPECT_GE(job.groups[axis], 1u);
        EXPECT_LE(job.groups[axis], 65535u);
    }
    EXPECT_GE(uint64_t(job.groups[0]) * job.groups[1] * job.groups[2] * BX_GROUP_1D, 10000000u)
        << "every ray gets a thread";
    const bx_trace_constants pc = job.constants<bx_trace_constants>();
    EXPECT_EQ(pc.ray_count, 10000000u);
    EXPECT_EQ(pc.groups_x, job.groups[0]);
    backend.table()->destroy_resource(backend.table()->user, many_rays);
    backend.table()->destroy_resource(backend.table()->user, many_hits);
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
