// context_test.cpp - the names of results and passes (bx_result_name, bx_pass_name, bx_pass_spirv), the
// context description and its defaults, bx_context_create (what it rejects, what it creates, a failure at
// each of its backend calls) and bx_context_destroy.
// Runs in core_api_test on the recording backend, without a GPU; every CoreTest ends with the recording
// backend's contract check and a leak check (CoreTest::TearDown, core_test_support.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "brixel/brixel.h"
#include "core_test_support.h"
#include "recording_backend.h"

using bxtest::CoreTest;
using bxtest::Mesh;
using bxtest::RecordingBackend;
using bxtest::count_pass;
using bxtest::expect_no_violations;
using bxtest::kInf;
using bxtest::kNaN;
using bxtest::small_desc;

namespace {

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
        {BX_ERROR_NOT_READY, "BX_ERROR_NOT_READY"},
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
                                        "voxelize_scatter", "build_args", "emit_light", "emit_heavy",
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
    EXPECT_EQ(desc.light_brick_max_triangles, 32u);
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
        {"light_brick_max_triangles over the limit", BX_ERROR_INVALID_ARGUMENT,
         [](bx_context_desc& d, bx_backend&) { d.light_brick_max_triangles = BX_LIGHT_BRICK_MAX_TRIANGLES_LIMIT + 1; }},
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

}  // namespace

// bx_get_gpu_memory: bx_gpu_bytes split by what the memory holds; the parts add up to it.
TEST_F(CoreTest, GpuMemoryAddsUpToGpuBytes) {
    create();
    for (uint32_t bricks : {0u, 1000u, desc.atlas_brick_capacity}) {
        SCOPED_TRACE(bricks);
        bx_gpu_memory m;
        ASSERT_EQ(bx_get_gpu_memory(context, bricks, &m), BX_OK) << bx_context_last_error(context);
        EXPECT_EQ(m.total, bx_gpu_bytes(context));
        EXPECT_EQ(m.field + m.atlas_unused + m.triangles + m.references + m.build_lists + m.other, m.total);
        EXPECT_EQ(m.field, bx_field_bytes(context, bricks));
        EXPECT_EQ(m.triangles, uint64_t(desc.max_triangles_per_update) * 32u) << "32 bytes per triangle";
        EXPECT_GE(m.references, uint64_t(desc.max_references_per_update) * 4u);
        EXPECT_GT(m.build_lists, 0u);
        EXPECT_GT(m.other, 0u);
        if (bricks == desc.atlas_brick_capacity) {
            EXPECT_LT(m.atlas_unused, m.field) << "a full atlas has little spare";
        }
    }
    bx_gpu_memory m;
    EXPECT_EQ(bx_get_gpu_memory(nullptr, 0, &m), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_get_gpu_memory(context, 0, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_get_gpu_memory(context, desc.atlas_brick_capacity + 1, &m), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
}
