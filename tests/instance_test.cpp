// instance_test.cpp - bx_instance_create and bx_instance_destroy: what they reject and accept, the
// instance limit, instance ids.
// Runs in core_api_test on the recording backend, without a GPU; every CoreTest ends with the recording
// backend's contract check and a leak check (CoreTest::TearDown, core_test_support.h).
#include <gtest/gtest.h>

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
using bxtest::count_pass;
using bxtest::expect_nothing_pending;
using bxtest::kInf;
using bxtest::kNaN;

namespace {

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
        // The mesh's buffers hold exactly its 8 vertices and its indices: any range beyond them is refused
        // on the host (the recording backend reports buffer sizes, as the Vulkan backend does).
        {"vertex_count past the vertex buffer", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { ++d.vertex_count; }},
        {"vertex_offset 4 past the vertex buffer", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) { d.vertex_offset = 4; }},
        {"vertex_stride 16 past the vertex buffer", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) { d.vertex_stride = 16; }},
        {"vertex_offset 2^64 - 4", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.vertex_offset = ~3ull; }},
        {"triangle_count past the index buffer", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) { ++d.triangle_count; }},
        {"index_offset 4 past the index buffer", BX_ERROR_INVALID_ARGUMENT, [](bx_instance_desc& d) { d.index_offset = 4; }},
        {"index_buffer is the (smaller) vertex buffer", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) { d.index_buffer = d.vertex_buffer; }},
        {"vertex_buffer an unknown handle", BX_ERROR_INVALID_ARGUMENT,
         [](bx_instance_desc& d) { d.vertex_buffer = 0x7777777777ull; }},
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
    // Room for the cube's 8 vertices at stride 252 from offset 4, the last one ending at the buffer's end.
    const std::vector<uint8_t> zeros(4 + 7 * 252 + 12);
    const bx_resource roomy = backend.make_buffer(zeros.data(), zeros.size(), BX_BUFFER_USAGE_STORAGE, "roomy vertices");
    std::vector<std::pair<const char*, std::function<void(bx_instance_desc&)>>> cases = {
        {"vertex_stride 12", [](bx_instance_desc& d) { d.vertex_stride = 12; }},
        {"vertex_stride 252", [roomy](bx_instance_desc& d) {
             d.vertex_buffer = roomy;
             d.vertex_stride = 252;
         }},
        {"vertex_offset 4", [roomy](bx_instance_desc& d) {
             d.vertex_buffer = roomy;
             d.vertex_offset = 4;
         }},
        {"vertex_offset 4, vertex_stride 252, ending at the buffer's end", [roomy](bx_instance_desc& d) {
             d.vertex_buffer = roomy;
             d.vertex_offset = 4;
             d.vertex_stride = 252;
         }},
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
    bx_context_destroy(context);  // the instances read roomy: it must outlive them
    context = nullptr;
    backend.table()->destroy_resource(backend.table()->user, roomy);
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

}  // namespace

// ---- Moves (bx_instance_set_transform) ----------------------------------------------------------------

namespace {

// The transform and world AABB of the test cube moved by dx along x.
struct Placement {
    float transform[12], lo[3], hi[3];
    explicit Placement(float dx) : transform{1, 0, 0, dx, 0, 1, 0, 0, 0, 0, 1, 0}, lo{dx - 1, -1, -1}, hi{dx + 1, 1, 1} {}
};

}  // namespace

TEST_F(CoreTest, SetTransformRejectsBadInputAndChangesNothing) {
    create();
    Mesh& cube = mesh();
    const bx_instance_id id = add_instance(cube.instance());
    update();
    expect_nothing_pending(context);
    const Placement p(0.5f);
    EXPECT_EQ(bx_instance_set_transform(nullptr, id, p.transform, p.lo, p.hi), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_instance_set_transform(context, id, nullptr, p.lo, p.hi), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_instance_set_transform(context, id, p.transform, nullptr, p.hi), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_instance_set_transform(context, id, p.transform, p.lo, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_instance_set_transform(context, id + 1, p.transform, p.lo, p.hi), BX_ERROR_UNKNOWN_ID);
    for (int i = 0; i < 12; ++i) {
        Placement bad(0.5f);
        bad.transform[i] = kNaN;
        EXPECT_EQ(bx_instance_set_transform(context, id, bad.transform, bad.lo, bad.hi), BX_ERROR_INVALID_ARGUMENT) << i;
    }
    for (int axis = 0; axis < 3; ++axis) {
        Placement bad(0.5f);
        bad.lo[axis] = bad.hi[axis] + 1.0f;
        EXPECT_EQ(bx_instance_set_transform(context, id, bad.transform, bad.lo, bad.hi), BX_ERROR_INVALID_ARGUMENT) << axis;
        Placement inf(0.5f);
        inf.hi[axis] = kInf;
        EXPECT_EQ(bx_instance_set_transform(context, id, inf.transform, inf.lo, inf.hi), BX_ERROR_INVALID_ARGUMENT) << axis;
    }
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    EXPECT_EQ(bx_instance_count(context), 1u);
    EXPECT_EQ(count_pass(update(), BX_PASS_TRANSFORM), 0u) << "a rejected move changed the scene";
}

// A move records, in the next update, exactly the work of deleting the instance and creating it at the
// new place (in a second context on the same backend), and keeps its id.
TEST_F(CoreTest, SetTransformDoesWhatADeleteAndACreateDo) {
    create();
    Mesh& cube = mesh();
    const bx_instance_id moved = add_instance(cube.instance());
    update();
    expect_nothing_pending(context);
    const Placement p(0.75f);
    ASSERT_EQ(bx_instance_set_transform(context, moved, p.transform, p.lo, p.hi), BX_OK) << bx_context_last_error(context);
    EXPECT_STREQ(bx_context_last_error(context), "");
    EXPECT_GT(count_pass(update(), BX_PASS_TRANSFORM), 0u);
    const std::vector<std::string> by_move = bxtest::describe_jobs(backend);

    bx_context* other = nullptr;
    char message[256] = "";
    ASSERT_EQ(bx_context_create(&desc, &other, message, sizeof message), BX_OK) << message;
    bx_instance_desc at_origin = cube.instance(), at_new = cube.instance(0.75f);
    bx_instance_id first = 0, second = 0;
    ASSERT_EQ(bx_instance_create(other, &at_origin, &first), BX_OK);
    backend.clear_jobs();
    ASSERT_EQ(bx_update(other, command_list), BX_OK);
    expect_nothing_pending(other);
    ASSERT_EQ(bx_instance_destroy(other, first), BX_OK);
    ASSERT_EQ(bx_instance_create(other, &at_new, &second), BX_OK);
    backend.clear_jobs();
    ASSERT_EQ(bx_update(other, command_list), BX_OK);
    const std::vector<std::string> by_delete_create = bxtest::describe_jobs(backend);
    bx_context_destroy(other);

    EXPECT_EQ(by_move, by_delete_create);
    // The moved instance is still there under its id: deleting it works once.
    EXPECT_EQ(bx_instance_destroy(context, moved), BX_OK);
    EXPECT_EQ(bx_instance_destroy(context, moved), BX_ERROR_UNKNOWN_ID);
}

// ---- Many in one call (bx_instance_create_many, bx_instance_destroy_many) ------------------------------

// Creating three instances in one call records, in the next update, the work of creating them one by one
// (in a second context on the same backend); destroying them in one call, that of destroying them one by one.
TEST_F(CoreTest, ManyInOneCallDoWhatOneByOneDoes) {
    create();
    Mesh& cube = mesh();
    update();
    const bx_instance_desc descs[3] = {cube.instance(-2.0f), cube.instance(0.5f), cube.instance(3.0f)};
    bx_instance_id ids[3] = {0, 0, 0};
    ASSERT_EQ(bx_instance_create_many(context, 3, descs, ids), BX_OK) << bx_context_last_error(context);
    EXPECT_STREQ(bx_context_last_error(context), "");
    EXPECT_EQ(bx_instance_count(context), 3u);
    EXPECT_LT(ids[0], ids[1]);
    EXPECT_LT(ids[1], ids[2]);
    update();
    const std::vector<std::string> created_many = bxtest::describe_jobs(backend);
    ASSERT_EQ(bx_instance_destroy_many(context, 3, ids), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(bx_instance_count(context), 0u);
    update();
    const std::vector<std::string> destroyed_many = bxtest::describe_jobs(backend);
    for (bx_instance_id id : ids) EXPECT_EQ(bx_instance_destroy(context, id), BX_ERROR_UNKNOWN_ID) << id;

    bx_context* other = nullptr;
    char message[256] = "";
    ASSERT_EQ(bx_context_create(&desc, &other, message, sizeof message), BX_OK) << message;
    backend.clear_jobs();
    ASSERT_EQ(bx_update(other, command_list), BX_OK);
    bx_instance_id one[3] = {0, 0, 0};
    for (int i = 0; i < 3; ++i) ASSERT_EQ(bx_instance_create(other, &descs[i], &one[i]), BX_OK);
    backend.clear_jobs();
    ASSERT_EQ(bx_update(other, command_list), BX_OK);
    const std::vector<std::string> created_one_by_one = bxtest::describe_jobs(backend);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(bx_instance_destroy(other, one[i]), BX_OK);
    backend.clear_jobs();
    ASSERT_EQ(bx_update(other, command_list), BX_OK);
    const std::vector<std::string> destroyed_one_by_one = bxtest::describe_jobs(backend);
    bx_context_destroy(other);

    EXPECT_EQ(created_many, created_one_by_one);
    EXPECT_EQ(destroyed_many, destroyed_one_by_one);
}

// Any bad element fails the whole call, names the element, and changes nothing.
TEST_F(CoreTest, ManyInOneCallIsAllOrNothing) {
    desc.max_instances = 4;
    create();
    Mesh& cube = mesh();
    const bx_instance_id kept = add_instance(cube.instance());
    update();
    expect_nothing_pending(context);
    const auto nothing_changed = [&](const char* what) {
        SCOPED_TRACE(what);
        EXPECT_EQ(bx_instance_count(context), 1u);
        EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u) << "no message";
        EXPECT_EQ(count_pass(update(), BX_PASS_TRANSFORM), 0u) << "a rejected call changed the scene";
    };
    for (const BadInstance& bad : bad_instances()) {
        SCOPED_TRACE(bad.what);
        // The spoilers are made for the cube at the origin: the bad one is that, the last of three.
        bx_instance_desc descs[3] = {cube.instance(1.0f), cube.instance(2.0f), cube.instance()};
        bad.spoil(descs[2]);
        bx_instance_id ids[3] = {0xDEADu, 0xDEADu, 0xDEADu};
        EXPECT_EQ(bx_instance_create_many(context, 3, descs, ids), bad.expected);
        EXPECT_NE(std::string(bx_context_last_error(context)).find("descs[2]: "), std::string::npos)
            << bx_context_last_error(context);
        for (bx_instance_id id : ids) EXPECT_EQ(id, 0xDEADu) << "out_ids written on error";
        EXPECT_EQ(bx_instance_count(context), 1u);
    }
    nothing_changed("bad descriptions");

    // Four would be over max_instances (4) with the one live instance.
    const bx_instance_desc four[4] = {cube.instance(1.0f), cube.instance(2.0f), cube.instance(3.0f), cube.instance(4.0f)};
    bx_instance_id ids[4] = {0, 0, 0, 0};
    EXPECT_EQ(bx_instance_create_many(context, 4, four, ids), BX_ERROR_CAPACITY);
    nothing_changed("over max_instances");
    EXPECT_EQ(bx_instance_create_many(context, 2, nullptr, ids), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_instance_create_many(context, 2, four, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_instance_create_many(nullptr, 2, four, ids), BX_ERROR_NULL_POINTER);
    nothing_changed("NULL pointers");

    EXPECT_EQ(bx_instance_create_many(context, 0, nullptr, nullptr), BX_OK);
    EXPECT_EQ(bx_instance_destroy_many(context, 0, nullptr), BX_OK);
    EXPECT_EQ(bx_instance_count(context), 1u);

    const bx_instance_id unknown[2] = {kept, kept + 1000u};
    EXPECT_EQ(bx_instance_destroy_many(context, 2, unknown), BX_ERROR_UNKNOWN_ID);
    EXPECT_NE(std::string(bx_context_last_error(context)).find("ids[1]"), std::string::npos)
        << bx_context_last_error(context);
    nothing_changed("an unknown id");
    const bx_instance_id twice[2] = {kept, kept};
    EXPECT_EQ(bx_instance_destroy_many(context, 2, twice), BX_ERROR_INVALID_ARGUMENT);
    nothing_changed("an id given twice");
    EXPECT_EQ(bx_instance_destroy_many(context, 1, nullptr), BX_ERROR_NULL_POINTER);
    nothing_changed("ids NULL");

    // Exactly up to max_instances is accepted.
    ASSERT_EQ(bx_instance_create_many(context, 3, four, ids), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(bx_instance_count(context), 4u);
}
