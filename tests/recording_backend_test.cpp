// recording_backend_test.cpp - the recording backend checks what it claims to check, so that "no
// violation" in core_api_test means something. Every rule is broken once on purpose.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "recording_backend.h"

using bxtest::Job;
using bxtest::RecordingBackend;

namespace {

const uint32_t kFakeSpirv[5] = {0x07230203u, 0x00010000u, 0u, 1u, 0u};  // a SPIR-V header only

class RecordingBackendTest : public ::testing::Test {
protected:
    void SetUp() override {
        table = backend.table();
        user = table->user;
        buffer = backend.make_buffer(nullptr, 1024, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, "buffer");
        ASSERT_NE(buffer, 0u);
        bx_pipeline_desc desc;
        std::memset(&desc, 0, sizeof(desc));
        desc.pass = BX_PASS_ALLOCATE;
        desc.spirv = kFakeSpirv;
        desc.spirv_size = sizeof(kFakeSpirv);
        desc.binding_count = 2;
        desc.bindings[0] = {BX_BINDING_BUFFER_UAV, 0, 4};
        desc.bindings[1] = {BX_BINDING_TEXTURE_UAV, 1, 0};
        desc.push_constant_bytes = 16;
        ASSERT_EQ(table->create_pipeline(user, &desc, &pipeline), BX_OK);
        bx_image_desc image_desc = {8, 8, 8, "image"};
        ASSERT_EQ(table->create_image(user, &image_desc, &image), BX_OK);
        ASSERT_TRUE(backend.violations().empty()) << backend.violation_report();
    }

    // A valid dispatch of `pipeline`.
    bx_dispatch_desc dispatch() const {
        bx_dispatch_desc desc;
        std::memset(&desc, 0, sizeof(desc));
        desc.pipeline = pipeline;
        desc.binding_count = 2;
        desc.bindings[0] = {buffer, 256, 512};
        desc.bindings[1] = {image, 0, 0};
        desc.push_constants = push;
        desc.groups[0] = desc.groups[1] = desc.groups[2] = 1;
        return desc;
    }

    // Expects exactly one new violation whose text contains `needle`, then forgets it.
    void expect_violation(const char* needle) {
        ASSERT_EQ(backend.violations().size(), 1u) << backend.violation_report();
        EXPECT_NE(backend.violations()[0].find(needle), std::string::npos) << backend.violations()[0];
        backend.clear_violations();
    }

    RecordingBackend backend;
    const bx_backend* table = nullptr;
    void* user = nullptr;
    bx_resource buffer = 0, image = 0;
    bx_pipeline pipeline = 0;
    uint32_t push[4] = {1, 2, 3, 4};
    int command_storage = 0;
    void* list = &command_storage;
};

TEST_F(RecordingBackendTest, ValidDispatchIsLoggedWithoutViolation) {
    bx_dispatch_desc desc = dispatch();
    desc.groups[0] = 65535;
    ASSERT_EQ(table->cmd_dispatch(user, list, &desc), BX_OK);
    EXPECT_TRUE(backend.violations().empty()) << backend.violation_report();
    ASSERT_EQ(backend.jobs().size(), 1u);
    const Job& job = backend.jobs()[0];
    EXPECT_EQ(job.type, Job::DISPATCH);
    EXPECT_EQ(job.pass, BX_PASS_ALLOCATE);
    EXPECT_EQ(job.command_list, list);
    EXPECT_EQ(job.groups[0], 65535u);
    EXPECT_FALSE(job.indirect);
    ASSERT_EQ(job.bindings.size(), 2u);
    EXPECT_EQ(job.bindings[0].offset, 256u);
    ASSERT_EQ(job.push_constants.size(), 16u);
    push[0] = 99;  // copied at record time
    EXPECT_EQ(job.constants<uint32_t>(), 1u);
}

TEST_F(RecordingBackendTest, DispatchRulesAreChecked) {
    bx_dispatch_desc desc = dispatch();
    desc.groups[1] = 65536;
    table->cmd_dispatch(user, list, &desc);
    expect_violation("max_group_count");

    desc = dispatch();
    desc.bindings[0].offset = 4;
    table->cmd_dispatch(user, list, &desc);
    expect_violation("not a multiple of 256");

    desc = dispatch();
    desc.binding_count = 1;
    table->cmd_dispatch(user, list, &desc);
    expect_violation("binding_count");

    desc = dispatch();
    desc.push_constants = nullptr;
    table->cmd_dispatch(user, list, &desc);
    expect_violation("push_constants");

    desc = dispatch();
    desc.bindings[0].resource = image;
    table->cmd_dispatch(user, list, &desc);
    expect_violation("expects a buffer");

    desc = dispatch();
    desc.bindings[1].resource = buffer;
    table->cmd_dispatch(user, list, &desc);
    expect_violation("expects an image");

    desc = dispatch();
    desc.bindings[0].size = 1024;  // 256 + 1024 > 1024
    table->cmd_dispatch(user, list, &desc);
    expect_violation("outside");

    desc = dispatch();
    desc.bindings[0].resource = pipeline;  // a pipeline handle is not a resource
    table->cmd_dispatch(user, list, &desc);
    expect_violation("not a live resource");

    desc = dispatch();
    desc.pipeline = buffer;
    table->cmd_dispatch(user, list, &desc);
    expect_violation("not a live pipeline");

    desc = dispatch();
    table->cmd_dispatch(user, nullptr, &desc);
    expect_violation("command_list is NULL");
}

TEST_F(RecordingBackendTest, IndirectBufferNeedsIndirectUsage) {
    bx_dispatch_desc desc = dispatch();
    desc.indirect_buffer = buffer;
    table->cmd_dispatch(user, list, &desc);
    expect_violation("BX_BUFFER_USAGE_INDIRECT");

    const bx_resource args = backend.make_buffer(nullptr, 16, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT);
    desc.indirect_buffer = args;
    desc.indirect_offset = 8;  // 8 + 12 > 16
    table->cmd_dispatch(user, list, &desc);
    expect_violation("outside");

    desc.indirect_offset = 4;
    desc.groups[0] = 1u << 30;  // ignored for indirect dispatches
    ASSERT_EQ(table->cmd_dispatch(user, list, &desc), BX_OK);
    EXPECT_TRUE(backend.violations().empty()) << backend.violation_report();
    EXPECT_TRUE(backend.jobs().back().indirect);
    table->destroy_resource(user, args);
}

TEST_F(RecordingBackendTest, TransfersRunOnTheHost) {
    const uint32_t words[4] = {10, 20, 30, 40};
    ASSERT_EQ(table->cmd_fill_buffer(user, list, buffer, 0, 64, 0xABCDu), BX_OK);
    ASSERT_EQ(table->cmd_update_buffer(user, list, buffer, 16, sizeof(words), words), BX_OK);
    ASSERT_EQ(table->cmd_copy_buffer(user, list, buffer, 16, buffer, 512, 16), BX_OK);
    EXPECT_TRUE(backend.violations().empty()) << backend.violation_report();
    uint32_t out[4] = {};
    ASSERT_EQ(table->read_buffer(user, buffer, 512, sizeof(out), out), BX_OK);
    EXPECT_EQ(std::memcmp(out, words, sizeof(words)), 0);
    ASSERT_EQ(table->read_buffer(user, buffer, 0, sizeof(out), out), BX_OK);
    for (uint32_t value : out) EXPECT_EQ(value, 0xABCDu);
    ASSERT_EQ(backend.jobs().size(), 3u);
    EXPECT_EQ(backend.jobs()[0].type, Job::FILL);
    EXPECT_EQ(backend.jobs()[1].type, Job::UPDATE);
    EXPECT_EQ(backend.jobs()[2].type, Job::COPY);
    std::vector<uint8_t> texels(512, 1);
    ASSERT_EQ(table->read_image(user, image, texels.data()), BX_OK);
    EXPECT_EQ(texels[511], 0u);
}

// A fill of a whole buffer nothing has written is kept as its 4-byte pattern (no host memory); every
// read, copy and later partial write must still see those bytes, at any byte offset.
TEST_F(RecordingBackendTest, AWholeBufferFillReadsAsItsPatternEverywhere) {
    const uint32_t usage = BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK;
    bx_resource a = backend.make_buffer(nullptr, 64, usage, "a"), b = backend.make_buffer(nullptr, 64, usage, "b");
    ASSERT_EQ(table->cmd_fill_buffer(user, list, a, 0, 64, 0x04030201u), BX_OK);
    uint8_t bytes[7] = {};
    ASSERT_EQ(table->read_buffer(user, a, 5, sizeof(bytes), bytes), BX_OK);  // starts at byte 1 of a word
    const uint8_t expected[7] = {2, 3, 4, 1, 2, 3, 4};
    EXPECT_EQ(std::memcmp(bytes, expected, sizeof(bytes)), 0);
    // A copy into a zero buffer, then a partial fill of the source: each keeps its own bytes.
    ASSERT_EQ(table->cmd_copy_buffer(user, list, a, 8, b, 16, 16), BX_OK);
    ASSERT_EQ(table->cmd_fill_buffer(user, list, a, 4, 4, 0xFFFFFFFFu), BX_OK);
    uint32_t words_a[16] = {}, words_b[16] = {};
    ASSERT_EQ(table->read_buffer(user, a, 0, 64, words_a), BX_OK);
    ASSERT_EQ(table->read_buffer(user, b, 0, 64, words_b), BX_OK);
    for (uint32_t i = 0; i < 16; ++i) {
        EXPECT_EQ(words_a[i], i == 1 ? 0xFFFFFFFFu : 0x04030201u) << i;
        EXPECT_EQ(words_b[i], (i >= 4 && i < 8) ? 0x04030201u : 0u) << i;
    }
    // A whole fill of a buffer already written overwrites it in place.
    ASSERT_EQ(table->cmd_fill_buffer(user, list, b, 0, 64, 7u), BX_OK);
    ASSERT_EQ(table->read_buffer(user, b, 0, 64, words_b), BX_OK);
    for (uint32_t value : words_b) EXPECT_EQ(value, 7u);
    EXPECT_TRUE(backend.violations().empty()) << backend.violation_report();
}

TEST_F(RecordingBackendTest, TransferRulesAreChecked) {
    table->cmd_fill_buffer(user, list, buffer, 2, 4, 0);
    expect_violation("offset 2");
    table->cmd_fill_buffer(user, list, buffer, 0, 6, 0);
    expect_violation("size 6");
    table->cmd_fill_buffer(user, list, buffer, 1020, 8, 0);
    expect_violation("outside");
    table->cmd_update_buffer(user, list, buffer, 0, 4, nullptr);
    expect_violation("data is NULL");
    table->cmd_copy_buffer(user, list, buffer, 0, buffer, 8, 16);
    expect_violation("overlapping");
    table->cmd_copy_buffer(user, list, image, 0, buffer, 0, 16);
    expect_violation("is an image");

    const bx_resource storage_only = backend.make_buffer(nullptr, 64);
    uint32_t out = 0;
    table->read_buffer(user, storage_only, 0, 4, &out);
    expect_violation("BX_BUFFER_USAGE_READBACK");
    table->destroy_resource(user, storage_only);
    table->destroy_resource(user, storage_only);
    expect_violation("not a live resource");
}

TEST_F(RecordingBackendTest, CreateRulesAreChecked) {
    bx_buffer_desc buffer_desc = {6, BX_BUFFER_USAGE_STORAGE, "odd"};
    bx_resource odd = 0;
    table->create_buffer(user, &buffer_desc, &odd);
    expect_violation("multiple of 4");
    table->destroy_resource(user, odd);

    bx_image_desc image_desc = {4096, 8, 8, "wide"};
    bx_resource wide = 0;
    table->create_image(user, &image_desc, &wide);
    expect_violation("max_image_dimension_3d");
    table->destroy_resource(user, wide);

    bx_pipeline_desc desc;
    std::memset(&desc, 0, sizeof(desc));
    desc.pass = BX_PASS_TRACE;
    desc.spirv = kFakeSpirv;
    desc.spirv_size = sizeof(kFakeSpirv);
    desc.push_constant_bytes = 132;
    bx_pipeline pipe = 0;
    table->create_pipeline(user, &desc, &pipe);
    expect_violation("push_constant_bytes");
    table->destroy_pipeline(user, pipe);
    table->destroy_pipeline(user, pipe);
    expect_violation("not a live pipeline");

    // Bindings: registers are per class (t0 and u0 may coexist), unique within one, below BX_MAX_REGISTERS;
    // only buffer SRVs and UAVs have a structure stride.
    desc.push_constant_bytes = 0;
    desc.binding_count = 3;
    desc.bindings[0] = {BX_BINDING_BUFFER_SRV, 0, 16};
    desc.bindings[1] = {BX_BINDING_BUFFER_UAV, 0, 0};
    desc.bindings[2] = {BX_BINDING_TEXTURE_SRV, 1, 0};
    table->create_pipeline(user, &desc, &pipe);
    EXPECT_TRUE(backend.violations().empty()) << backend.violation_report();
    table->destroy_pipeline(user, pipe);
    desc.bindings[2] = {BX_BINDING_TEXTURE_SRV, 0, 0};
    table->create_pipeline(user, &desc, &pipe);
    expect_violation("has the register of binding 0");
    table->destroy_pipeline(user, pipe);
    desc.bindings[2] = {BX_BINDING_TEXTURE_SRV, BX_MAX_REGISTERS, 0};
    table->create_pipeline(user, &desc, &pipe);
    expect_violation("BX_MAX_REGISTERS");
    table->destroy_pipeline(user, pipe);
    desc.bindings[2] = {BX_BINDING_TEXTURE_SRV, 1, 4};
    table->create_pipeline(user, &desc, &pipe);
    expect_violation("structure_stride 4 on a binding");
    table->destroy_pipeline(user, pipe);
    desc.bindings[2] = {BX_BINDING_TYPE_COUNT, 1, 0};
    table->create_pipeline(user, &desc, &pipe);
    expect_violation("unknown type");
    table->destroy_pipeline(user, pipe);
}

TEST_F(RecordingBackendTest, FaultInjectionFailsTheNthCreateCall) {
    const size_t before = backend.live_objects();
    backend.fail_create_call(2);
    bx_buffer_desc desc = {64, BX_BUFFER_USAGE_STORAGE, nullptr};
    bx_resource a = 0, b = 0, c = 0;
    EXPECT_EQ(table->create_buffer(user, &desc, &a), BX_OK);
    EXPECT_EQ(table->create_buffer(user, &desc, &b), BX_ERROR_OUT_OF_MEMORY);
    EXPECT_EQ(b, 0u);
    EXPECT_EQ(table->create_buffer(user, &desc, &c), BX_OK) << "only the nth call fails";
    EXPECT_EQ(backend.live_objects(), before + 2);
    table->destroy_resource(user, a);
    table->destroy_resource(user, c);

    backend.fail_job_call(1);
    EXPECT_EQ(table->cmd_fill_buffer(user, list, buffer, 0, 4, 0), BX_ERROR_BACKEND);
    EXPECT_TRUE(backend.jobs().empty());
    EXPECT_EQ(table->cmd_fill_buffer(user, list, buffer, 0, 4, 0), BX_OK);
    EXPECT_TRUE(backend.violations().empty()) << backend.violation_report();
}

TEST_F(RecordingBackendTest, TwoBackendsShareNothing) {
    RecordingBackend other;
    EXPECT_NE(other.table()->user, user);
    bx_resource mine = other.make_buffer(nullptr, 64);
    EXPECT_EQ(backend.resource(mine), nullptr) << "handles of one backend are unknown to the other";
    bx_dispatch_desc desc = dispatch();
    desc.bindings[0] = {mine, 0, 0};
    table->cmd_dispatch(user, list, &desc);
    expect_violation("not a live resource");
    other.table()->destroy_resource(other.table()->user, mine);
    EXPECT_EQ(other.live_objects(), 0u);
}

}  // namespace
