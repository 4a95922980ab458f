// core_test_support.h - what the tests of the core on the recording backend (core_api_test) share: a cube
// mesh in backend buffers, small context budgets, the contract and leak checks, and the CoreTest fixture
// that runs them.
#ifndef BX_CORE_TEST_SUPPORT_H
#define BX_CORE_TEST_SUPPORT_H

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "brixel/brixel.h"
#include "recording_backend.h"

namespace bxtest {

// Values a caller may pass where a finite float is expected.
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// The bake of one static cascade, in pipeline order (brixel_backend.h, bx_pass).
// build_args runs twice per cascade: first for the build box, then after the voxelizer for the per-brick
// passes.
const bx_pass kBakePasses[] = {BX_PASS_BUILD_ARGS,       BX_PASS_TRANSFORM,  BX_PASS_VOXELIZE_COUNT,
                               BX_PASS_ALLOCATE,         BX_PASS_VOXELIZE_SCATTER, BX_PASS_EMIT_LIGHT,
                               BX_PASS_EMIT_HEAVY,       BX_PASS_BRICK_AABB, BX_PASS_TREE_BOTTOM,
                               BX_PASS_TREE_TOP};

inline size_t count_pass(const std::vector<bx_pass>& passes, bx_pass pass) {
    return static_cast<size_t>(std::count(passes.begin(), passes.end(), pass));
}

// The last recorded dispatch of `pass`, or NULL.
inline const Job* last_dispatch(const RecordingBackend& backend, bx_pass pass) {
    const Job* found = nullptr;
    for (const Job& job : backend.jobs())
        if (job.type == Job::DISPATCH && job.pass == pass) found = &job;
    return found;
}

inline std::string pass_list(const std::vector<bx_pass>& passes) {
    std::string text;
    for (bx_pass pass : passes) text += std::string(text.empty() ? "" : " ") + bx_pass_name(pass);
    return text;
}

// A mesh on the recording backend: `triangles` triangles that cycle through the 12 of a cube of
// half-size 1 around the origin (object units), UINT32 indices, stride 12.
struct Mesh {
    RecordingBackend* backend = nullptr;
    bx_resource vertices = 0;
    bx_resource indices = 0;
    uint32_t vertex_count = 8;
    uint32_t triangle_count = 0;

    Mesh(RecordingBackend& owner, uint32_t triangles) : backend(&owner), triangle_count(triangles) {
        static const float corners[8][3] = {{-1, -1, -1}, {1, -1, -1}, {-1, 1, -1}, {1, 1, -1},
                                            {-1, -1, 1},  {1, -1, 1},  {-1, 1, 1},  {1, 1, 1}};
        static const uint32_t cube[36] = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                          2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
        std::vector<uint32_t> index_data(3u * triangles);
        for (size_t i = 0; i < index_data.size(); ++i) index_data[i] = cube[i % 36];
        vertices = owner.make_buffer(corners, sizeof(corners), BX_BUFFER_USAGE_STORAGE, "test vertices");
        indices = owner.make_buffer(index_data.data(), index_data.size() * 4, BX_BUFFER_USAGE_STORAGE, "test indices");
    }
    ~Mesh() {
        backend->table()->destroy_resource(backend->table()->user, vertices);
        backend->table()->destroy_resource(backend->table()->user, indices);
    }
    Mesh(const Mesh&) = delete;
    Mesh& operator=(const Mesh&) = delete;

    // A valid instance of this mesh: identity transform plus `offset`, world AABB to match.
    bx_instance_desc instance(float offset_x = 0.0f) const {
        bx_instance_desc desc;
        std::memset(&desc, 0, sizeof(desc));
        desc.flags = BX_INSTANCE_STATIC;
        desc.vertex_buffer = vertices;
        desc.vertex_offset = 0;
        desc.vertex_stride = 12;
        desc.vertex_count = vertex_count;
        desc.vertex_format = BX_VERTEX_FORMAT_FLOAT3;
        desc.index_buffer = indices;
        desc.index_offset = 0;
        desc.index_format = BX_INDEX_FORMAT_UINT32;
        desc.triangle_count = triangle_count;
        const float transform[12] = {1, 0, 0, offset_x, 0, 1, 0, 0, 0, 0, 1, 0};
        std::memcpy(desc.transform, transform, sizeof(transform));
        for (int axis = 0; axis < 3; ++axis) {
            desc.aabb_min[axis] = -1.0f + (axis == 0 ? offset_x : 0.0f);
            desc.aabb_max[axis] = 1.0f + (axis == 0 ? offset_x : 0.0f);
        }
        return desc;
    }
};

// Small budgets, so that the recording backend's host copies of the GPU buffers stay small.
inline bx_context_desc small_desc(const bx_backend* backend) {
    bx_context_desc desc;
    bx_context_desc_defaults(&desc);
    desc.backend = backend;
    desc.max_instances = 16;
    desc.max_triangles_per_update = 1u << 16;
    desc.max_references_per_update = 1u << 18;
    desc.max_bricks_per_update = 4096;
    desc.atlas_brick_capacity = 8192;
    return desc;
}

// Expects the test's own backend to be clean: no contract violation.
inline void expect_no_violations(const RecordingBackend& backend) {
    EXPECT_TRUE(backend.violations().empty()) << backend.violations().size() << " contract violation(s):\n"
                                              << backend.violation_report();
}

// Reads the stats of the last update; the recording backend runs no dispatch, so its counters show
// nothing deferred and the core learns that nothing is pending.
inline void expect_nothing_pending(bx_context* context) {
    bx_update_stats stats;
    ASSERT_EQ(bx_read_stats(context, &stats), BX_OK) << bx_context_last_error(context);
    EXPECT_EQ(stats.references_deferred, 0u);
    EXPECT_EQ(stats.allocation_failures, 0u);
}

class CoreTest : public ::testing::Test {
protected:
    void SetUp() override { desc = small_desc(backend.table()); }

    void TearDown() override {
        bx_context_destroy(context);
        context = nullptr;
        meshes.clear();
        expect_no_violations(backend);
        EXPECT_EQ(backend.live_resources(), 0u) << "resources leaked";
        EXPECT_EQ(backend.live_pipelines(), 0u) << "pipelines leaked";
    }

    // Creates `context` from `desc`; fails the test on error.
    void create() {
        char message[256] = "";
        ASSERT_EQ(bx_context_create(&desc, &context, message, sizeof(message)), BX_OK) << message;
        ASSERT_NE(context, nullptr);
    }

    Mesh& mesh(uint32_t triangles = 12) {
        meshes.emplace_back(new Mesh(backend, triangles));
        return *meshes.back();
    }

    bx_instance_id add_instance(const bx_instance_desc& instance) {
        bx_instance_id id = BX_INVALID_INSTANCE;
        EXPECT_EQ(bx_instance_create(context, &instance, &id), BX_OK) << bx_context_last_error(context);
        EXPECT_NE(id, BX_INVALID_INSTANCE);
        return id;
    }

    // Runs bx_update into a fresh command list and returns the passes it dispatched.
    std::vector<bx_pass> update(bx_result expected = BX_OK) {
        backend.clear_jobs();
        EXPECT_EQ(bx_update(context, command_list), expected) << bx_context_last_error(context);
        for (const Job& job : backend.jobs()) EXPECT_EQ(job.command_list, command_list);
        return backend.dispatched_passes();
    }

    RecordingBackend backend;
    bx_context_desc desc{};
    bx_context* context = nullptr;
    std::vector<std::unique_ptr<Mesh>> meshes;
    int command_storage = 0;
    void* command_list = &command_storage;  // opaque to the core; the recording backend only logs it
};

// A job as text, with every handle replaced by its resource's name or its pipeline's pass, so the jobs
// of two contexts compare equal when they do the same work.
inline std::string describe(const RecordingBackend& backend, const Job& job)
{
    auto name = [&](bx_resource handle) -> std::string {
        if (handle == 0) return "-";
        const Resource* r = backend.resource(handle);
        return r ? r->name : "<dead " + std::to_string(handle) + ">";
    };
    auto bytes = [](const std::vector<uint8_t>& data) {
        std::string text;
        char hex[4];
        for (uint8_t b : data) {
            std::snprintf(hex, sizeof hex, "%02x", b);
            text += hex;
        }
        return text;
    };
    std::string text;
    switch (job.type) {
    case Job::DISPATCH:
        text = std::string("dispatch ") + bx_pass_name(job.pass) + " groups " + std::to_string(job.groups[0]) +
               "," + std::to_string(job.groups[1]) + "," + std::to_string(job.groups[2]);
        if (job.indirect) text += " indirect " + name(job.indirect_buffer) + "+" + std::to_string(job.indirect_offset);
        for (const bx_binding& b : job.bindings)
            text += " [" + name(b.resource) + "+" + std::to_string(b.offset) + ":" + std::to_string(b.size) + "]";
        text += " pc " + bytes(job.push_constants);
        break;
    case Job::COPY:
        text = "copy " + name(job.src) + "+" + std::to_string(job.src_offset) + " -> " + name(job.dst) + "+" +
               std::to_string(job.dst_offset) + ":" + std::to_string(job.size);
        break;
    case Job::FILL:
        text = "fill " + name(job.dst) + "+" + std::to_string(job.dst_offset) + ":" + std::to_string(job.size) +
               " = " + std::to_string(job.value);
        break;
    case Job::UPDATE:
        text = "update " + name(job.dst) + "+" + std::to_string(job.dst_offset) + ":" + std::to_string(job.size) +
               " " + bytes(job.data);
        break;
    case Job::TIMESTAMP:
        text = "timestamp " + std::to_string(job.query);
        break;
    }
    return text;
}

inline std::vector<std::string> describe_jobs(const RecordingBackend& backend)
{
    std::vector<std::string> out;
    for (const Job& job : backend.jobs()) out.push_back(describe(backend, job));
    return out;
}

}  // namespace bxtest

#endif  // BX_CORE_TEST_SUPPORT_H
