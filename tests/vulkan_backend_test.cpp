// vulkan_backend_test.cpp - tests the Vulkan backend (brixel_vulkan.h) and the headless helper
// (bxvk_headless.h) on the first suitable Vulkan device (lavapipe on CI), with the validation layer on.
// Synchronization validation is on too unless BRIXEL_SYNC_VALIDATION is set to something else than 1.
// The fixture's backend binds descriptors as BRIXEL_VK_DESCRIPTORS says (push by default, bxvk_headless.h);
// the DescriptorSets tests make their own backends in BXVK_DESCRIPTORS_SETS mode.
// Every test fails on any validation warning or error.
//
// Build target (tests/CMakeLists.txt): links brixel_vulkan, bxvk_test_spirv (compile definitions
// BXVK_TEST_SPV, BXVK_TEST_IMAGE_SPV and BXVK_TEST_CONSTANTS_SPV: the SPIR-V of
// tests/vulkan_test_shaders/*.hlsl, built there; without BXVK_TEST_IMAGE_SPV / _CONSTANTS_SPV the image /
// constant buffer shader test is skipped) and GTest::gtest_main.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "brixel/brixel_vulkan.h"
#include "brixel/bxvk_headless.h"

#ifndef BXVK_TEST_SPV
#error "BXVK_TEST_SPV (path of fill_index.spv) must be defined; link bxvk_test_spirv"
#endif

namespace {

std::vector<uint32_t> load_spirv(const char* path) {
    std::vector<uint32_t> words;
    FILE* f = std::fopen(path, "rb");
    if (!f) return words;
    std::fseek(f, 0, SEEK_END);
    long bytes = std::ftell(f);
    std::fseek(f, 0, SEEK_SET);
    if (bytes > 0 && bytes % 4 == 0) {
        words.resize(size_t(bytes) / 4);
        if (std::fread(words.data(), 1, size_t(bytes), f) != size_t(bytes)) words.clear();
    }
    std::fclose(f);
    return words;
}

struct FillIndexConstants {  // push constants of fill_index.hlsl
    uint32_t value;
    uint32_t count;
};

struct ImageOpsConstants {  // push constants of image_ops.hlsl
    uint32_t size[3];
    uint32_t seed;
};

uint8_t image_ops_value(uint32_t x, uint32_t y, uint32_t z, uint32_t seed) {
    return uint8_t((x + 2 * y + 3 * z + seed) % 256);
}

// One headless device with validation per test; fails the test on any validation message.
class VulkanBackend : public ::testing::Test {
protected:
    void SetUp() override {
        setenv("BRIXEL_SYNC_VALIDATION", "1", 0);  // keep the caller's choice when set
        headless_ = create_headless();
        ASSERT_NE(headless_, nullptr);
        backend_ = bxvk_headless_backend(headless_);
        table_ = bxvk_headless_table(headless_);
        ASSERT_NE(table_, nullptr);
        ASSERT_EQ(table_->get_caps(table_->user, &caps_), BX_OK);
    }

    void TearDown() override {
        if (!headless_) return;
        for (bx_resource r : resources_) table_->destroy_resource(table_->user, r);
        for (bx_pipeline p : pipelines_) table_->destroy_pipeline(table_->user, p);
        EXPECT_EQ(bxvk_headless_validation_messages(headless_), 0u) << "validation messages (see stderr)";
        bxvk_headless_destroy(headless_);
    }

    static bxvk_headless* create_headless(bool descriptor_sets = false) {
        bxvk_headless_desc desc = {};
        desc.enable_validation = 1;
        desc.verbose = 0;
        desc.descriptor_sets = descriptor_sets ? 1 : 0;
        bxvk_headless* h = nullptr;
        bx_result r = bxvk_headless_create(&desc, &h);
        EXPECT_EQ(r, BX_OK) << "bxvk_headless_create failed (reason on stderr)";
        return r == BX_OK ? h : nullptr;
    }

    bx_resource buffer(uint64_t size, uint32_t usage = BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK) {
        bx_buffer_desc desc = {size, usage, "test buffer"};
        bx_resource r = 0;
        EXPECT_EQ(table_->create_buffer(table_->user, &desc, &r), BX_OK);
        EXPECT_NE(r, 0u);
        if (r) resources_.push_back(r);
        return r;
    }

    bx_resource image(uint32_t w, uint32_t h, uint32_t d) {
        bx_image_desc desc = {w, h, d, "test image"};
        bx_resource r = 0;
        EXPECT_EQ(table_->create_image(table_->user, &desc, &r), BX_OK);
        EXPECT_NE(r, 0u);
        if (r) resources_.push_back(r);
        return r;
    }

    bx_pipeline fill_index_pipeline() {
        std::vector<uint32_t> spirv = load_spirv(BXVK_TEST_SPV);
        EXPECT_FALSE(spirv.empty()) << "cannot read " << BXVK_TEST_SPV;
        bx_pipeline_desc desc = {};
        desc.pass = BX_PASS_INIT_FREE_LIST;
        desc.spirv = spirv.data();
        desc.spirv_size = spirv.size() * 4;
        desc.binding_count = 1;
        desc.bindings[0] = {BX_BINDING_BUFFER_UAV, 0, 4};  // u0
        desc.push_constant_bytes = sizeof(FillIndexConstants);
        bx_pipeline p = 0;
        EXPECT_EQ(table_->create_pipeline(table_->user, &desc, &p), BX_OK);
        if (p) pipelines_.push_back(p);
        return p;
    }

    bx_dispatch_desc fill_index_dispatch(bx_pipeline p, bx_resource buf, const FillIndexConstants* pc,
                                         uint32_t groups) {
        bx_dispatch_desc d = {};
        d.pipeline = p;
        d.binding_count = 1;
        d.bindings[0] = {buf, 0, 0};
        d.push_constants = pc;
        d.groups[0] = groups;
        d.groups[1] = 1;
        d.groups[2] = 1;
        return d;
    }

    std::vector<uint32_t> read_u32(bx_resource buf, uint64_t offset, size_t count) {
        std::vector<uint32_t> out(count, 0u);
        EXPECT_EQ(table_->read_buffer(table_->user, buf, offset, count * 4, out.data()), BX_OK);
        return out;
    }

    void submit(VkCommandBuffer cb) { ASSERT_EQ(bxvk_headless_submit_wait(headless_, cb), BX_OK); }

    // A dispatch writes first, first + 1, ... through `imported` (a handle of owned's VkBuffer), the handle
    // is destroyed (forgotten, not the VkBuffer), and `owned` holds the values (validation flags a
    // destroyed VkBuffer when it is read).
    void expect_dispatch_writes_through(bx_resource imported, bx_resource owned, uint32_t first) {
        bx_pipeline p = fill_index_pipeline();
        FillIndexConstants pc = {first, 64};
        bx_dispatch_desc d = fill_index_dispatch(p, imported, &pc, 1);
        VkCommandBuffer cb = bxvk_headless_begin(headless_);
        ASSERT_NE(cb, VK_NULL_HANDLE);
        ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_OK);
        submit(cb);
        table_->destroy_resource(table_->user, imported);
        EXPECT_EQ(bxvk_buffer(backend_, imported), VK_NULL_HANDLE);
        std::vector<uint32_t> got = read_u32(owned, 0, 64);
        for (uint32_t i = 0; i < 64; ++i) ASSERT_EQ(got[i], i + first);
    }

    bxvk_headless* headless_ = nullptr;
    bxvk_backend* backend_ = nullptr;
    const bx_backend* table_ = nullptr;
    bx_backend_caps caps_ = {};
    std::vector<bx_resource> resources_;
    std::vector<bx_pipeline> pipelines_;
};

TEST_F(VulkanBackend, TableAndCaps) {
    EXPECT_EQ(table_->version, BX_BACKEND_VERSION);
    EXPECT_EQ(table_->user, static_cast<void*>(backend_));
    EXPECT_EQ(table_, bxvk_table(backend_));
    EXPECT_GE(caps_.max_group_count, 65535u);  // Vulkan minimum
    EXPECT_GE(caps_.max_push_constant_bytes, 128u);
    EXPECT_GE(caps_.storage_buffer_offset_alignment, 1u);
    EXPECT_GE(caps_.max_storage_buffer_bytes, uint64_t(1) << 27);
    EXPECT_GE(caps_.max_image_dimension_3d, 256u);
    EXPECT_GE(caps_.subgroup_size_min, 1u);
    EXPECT_LE(caps_.subgroup_size_min, caps_.subgroup_size_max);
    EXPECT_STREQ(caps_.device_name, bxvk_headless_device_name(headless_));
    EXPECT_GT(std::strlen(caps_.device_name), 0u);
    EXPECT_EQ(table_->cmd_timestamp != nullptr, caps_.timestamps != 0);
    EXPECT_EQ(table_->read_timestamps != nullptr, caps_.timestamps != 0);
    uint32_t count = 0;
    const char* const* ext = bxvk_required_device_extensions(&count);
    ASSERT_EQ(count, 1u);
    EXPECT_STREQ(ext[0], VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
    EXPECT_EQ(bxvk_required_device_extensions_for(BXVK_DESCRIPTORS_PUSH, &count), ext);
    EXPECT_EQ(count, 1u);
    EXPECT_NE(bxvk_required_device_extensions_for(BXVK_DESCRIPTORS_SETS, &count), nullptr);
    EXPECT_EQ(count, 0u);
    EXPECT_NE(bxvk_required_device_extensions_for(BXVK_DESCRIPTORS_SETS, nullptr), nullptr);
    EXPECT_EQ(bxvk_recycle_descriptors(nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bxvk_descriptor_pool_count(nullptr), 0u);
    EXPECT_EQ(bxvk_headless_descriptors(nullptr), BXVK_DESCRIPTORS_PUSH);
    if (bxvk_headless_descriptors(headless_) == BXVK_DESCRIPTORS_PUSH) {
        EXPECT_EQ(bxvk_recycle_descriptors(backend_), BX_OK);  // nothing to recycle
        EXPECT_EQ(bxvk_descriptor_pool_count(backend_), 0u);
    }
}

TEST_F(VulkanBackend, BufferFillUpdateCopyRead) {
    const size_t n = 50000;  // 200000 bytes: the update below needs 3 vkCmdUpdateBuffer chunks
    bx_resource a = buffer(n * 4);
    bx_resource b = buffer(n * 4);
    std::vector<uint32_t> pattern(n - 1000);
    for (size_t i = 0; i < pattern.size(); ++i) pattern[i] = uint32_t(i * 2654435761u);

    VkCommandBuffer cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    ASSERT_EQ(table_->cmd_fill_buffer(table_->user, cb, a, 0, n * 4, 0xdeadbeefu), BX_OK);
    // Overwrites elements [500, n - 500) of the fill (write after write, one barrier apart).
    ASSERT_EQ(table_->cmd_update_buffer(table_->user, cb, a, 500 * 4, pattern.size() * 4, pattern.data()), BX_OK);
    ASSERT_EQ(table_->cmd_fill_buffer(table_->user, cb, b, 0, n * 4, 0u), BX_OK);
    ASSERT_EQ(table_->cmd_copy_buffer(table_->user, cb, a, 0, b, 0, n * 4), BX_OK);
    pattern[0] ^= 1u;  // data is copied at record time: changing it now must not matter
    submit(cb);
    pattern[0] ^= 1u;

    std::vector<uint32_t> got = read_u32(b, 0, n);
    for (size_t i = 0; i < n; ++i) {
        uint32_t want = (i >= 500 && i < n - 500) ? pattern[i - 500] : 0xdeadbeefu;
        ASSERT_EQ(got[i], want) << "element " << i;
    }
    // A partial read at an unaligned offset and odd size.
    unsigned char bytes[7];
    ASSERT_EQ(table_->read_buffer(table_->user, b, 4 * 500 + 1, sizeof(bytes), bytes), BX_OK);
    EXPECT_EQ(0, std::memcmp(bytes, reinterpret_cast<const unsigned char*>(pattern.data()) + 1, sizeof(bytes)));

    // bxvk_upload round trip.
    std::vector<uint32_t> up(100);
    for (size_t i = 0; i < up.size(); ++i) up[i] = uint32_t(1000 + i);
    ASSERT_EQ(bxvk_upload(backend_, a, 64, up.data(), up.size() * 4), BX_OK);
    std::vector<uint32_t> back = read_u32(a, 64, up.size());
    EXPECT_EQ(back, up);
    EXPECT_EQ(read_u32(a, 0, 1)[0], 0xdeadbeefu);  // bytes before the upload are untouched
}

TEST_F(VulkanBackend, ImageCreateAndRead) {
    bx_resource img = image(5, 3, 7);
    EXPECT_NE(bxvk_image_view(backend_, img), VK_NULL_HANDLE);
    EXPECT_EQ(bxvk_buffer(backend_, img), VK_NULL_HANDLE);
    std::vector<uint8_t> texels(5 * 3 * 7, 0);
    EXPECT_EQ(table_->read_image(table_->user, img, texels.data()), BX_OK);  // contents undefined, call valid

    bx_image_desc bad = {0, 4, 4, nullptr};
    bx_resource r = 0;
    EXPECT_EQ(table_->create_image(table_->user, &bad, &r), BX_ERROR_INVALID_ARGUMENT);
    bad = {caps_.max_image_dimension_3d + 1, 4, 4, nullptr};
    EXPECT_EQ(table_->create_image(table_->user, &bad, &r), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(r, 0u);
}

TEST_F(VulkanBackend, StorageAndSampledImages) {
#ifndef BXVK_TEST_IMAGE_SPV
    GTEST_SKIP() << "BXVK_TEST_IMAGE_SPV (path of image_ops.spv) is not defined; link bxvk_test_spirv";
#else
    const uint32_t w = 9, h = 6, d = 5, n = w * h * d;  // not multiples of the 4^3 group
    std::vector<uint32_t> spirv = load_spirv(BXVK_TEST_IMAGE_SPV);
    ASSERT_FALSE(spirv.empty()) << "cannot read " << BXVK_TEST_IMAGE_SPV;
    bx_pipeline_desc pd = {};
    pd.pass = BX_PASS_EMIT_LIGHT;
    pd.spirv = spirv.data();
    pd.spirv_size = spirv.size() * 4;
    pd.binding_count = 3;
    pd.bindings[0] = {BX_BINDING_TEXTURE_UAV, 0, 0};  // u0
    pd.bindings[1] = {BX_BINDING_TEXTURE_SRV, 0, 0};  // t0
    pd.bindings[2] = {BX_BINDING_BUFFER_UAV, 1, 4};   // u1
    pd.push_constant_bytes = sizeof(ImageOpsConstants);
    bx_pipeline p = 0;
    ASSERT_EQ(table_->create_pipeline(table_->user, &pd, &p), BX_OK);
    pipelines_.push_back(p);

    bx_resource img_a = image(w, h, d);
    bx_resource img_b = image(w, h, d);
    bx_resource out = buffer(n * 4);
    ImageOpsConstants pc0 = {{w, h, d}, 0};
    ImageOpsConstants pc1 = {{w, h, d}, 1};
    bx_dispatch_desc job = {};
    job.pipeline = p;
    job.binding_count = 3;
    job.groups[0] = (w + 3) / 4;
    job.groups[1] = (h + 3) / 4;
    job.groups[2] = (d + 3) / 4;

    VkCommandBuffer cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    // Job 1 writes A (seed 0) and reads B (undefined, result discarded); job 2 writes B (seed 1) and reads A.
    job.bindings[0] = {img_a, 0, 0};
    job.bindings[1] = {img_b, 0, 0};
    job.bindings[2] = {out, 0, 0};
    job.push_constants = &pc0;
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &job), BX_OK);
    job.bindings[0] = {img_b, 0, 0};
    job.bindings[1] = {img_a, 0, 0};
    job.push_constants = &pc1;
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &job), BX_OK);
    submit(cb);

    std::vector<uint32_t> values = read_u32(out, 0, n);
    std::vector<uint8_t> a(n), b(n);
    ASSERT_EQ(table_->read_image(table_->user, img_a, a.data()), BX_OK);
    ASSERT_EQ(table_->read_image(table_->user, img_b, b.data()), BX_OK);
    for (uint32_t z = 0; z < d; ++z)
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                uint32_t i = x + w * (y + h * z);
                ASSERT_EQ(a[i], image_ops_value(x, y, z, 0)) << x << "," << y << "," << z;
                ASSERT_EQ(b[i], image_ops_value(x, y, z, 1)) << x << "," << y << "," << z;
                ASSERT_EQ(values[i], image_ops_value(x, y, z, 0)) << x << "," << y << "," << z;
            }
#endif
}

// A constant buffer (b0), a buffer SRV (t0) and a buffer UAV (u0) in one pipeline: each binding lands on the
// Vulkan binding the register mapping gives it, with its own descriptor type.
TEST_F(VulkanBackend, ConstantBufferAndReadOnlyBuffer) {
#ifndef BXVK_TEST_CONSTANTS_SPV
    GTEST_SKIP() << "BXVK_TEST_CONSTANTS_SPV (path of constants.spv) is not defined; link bxvk_test_spirv";
#else
    const uint32_t n = 200;
    std::vector<uint32_t> spirv = load_spirv(BXVK_TEST_CONSTANTS_SPV);
    ASSERT_FALSE(spirv.empty()) << "cannot read " << BXVK_TEST_CONSTANTS_SPV;
    bx_pipeline_desc pd = {};
    pd.pass = BX_PASS_GATE;
    pd.spirv = spirv.data();
    pd.spirv_size = spirv.size() * 4;
    pd.binding_count = 3;
    pd.bindings[0] = {BX_BINDING_CONSTANT_BUFFER, 0, 0};  // b0
    pd.bindings[1] = {BX_BINDING_BUFFER_SRV, 0, 4};       // t0
    pd.bindings[2] = {BX_BINDING_BUFFER_UAV, 0, 4};       // u0
    bx_pipeline p = 0;
    ASSERT_EQ(table_->create_pipeline(table_->user, &pd, &p), BX_OK);
    pipelines_.push_back(p);
    bx_pipeline_desc twice = pd;  // t0 twice would be one Vulkan binding
    twice.bindings[2] = {BX_BINDING_BUFFER_SRV, 0, 4};
    bx_pipeline q = 0;
    EXPECT_EQ(table_->create_pipeline(table_->user, &twice, &q), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(q, 0u);

    const uint32_t constants[4] = {3, 7, n, 0};
    std::vector<uint32_t> src(n);
    for (uint32_t i = 0; i < n; ++i) src[i] = i * i;
    bx_resource cbuf = buffer(sizeof constants);
    bx_resource in = buffer(n * 4);
    bx_resource out = buffer(n * 4);
    VkCommandBuffer cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    ASSERT_EQ(table_->cmd_update_buffer(table_->user, cb, cbuf, 0, sizeof constants, constants), BX_OK);
    ASSERT_EQ(table_->cmd_update_buffer(table_->user, cb, in, 0, n * 4, src.data()), BX_OK);
    bx_dispatch_desc d = {};
    d.pipeline = p;
    d.binding_count = 3;
    d.bindings[0] = {cbuf, 0, 0};
    d.bindings[1] = {in, 0, 0};
    d.bindings[2] = {out, 0, 0};
    d.groups[0] = (n + 63) / 64;
    d.groups[1] = d.groups[2] = 1;
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_OK);
    submit(cb);
    std::vector<uint32_t> values = read_u32(out, 0, n);
    for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(values[i], i * i * 3 + 7) << i;
#endif
}

TEST_F(VulkanBackend, DirectDispatch) {
    bx_pipeline p = fill_index_pipeline();
    const uint32_t count = 1000;
    const uint64_t offset = caps_.storage_buffer_offset_alignment * 4;  // an aligned, nonzero binding offset
    bx_resource buf = buffer(offset + 1024 * 4);
    FillIndexConstants pc = {7, count};
    bx_dispatch_desc d = fill_index_dispatch(p, buf, &pc, (count + 63) / 64);
    d.bindings[0] = {buf, offset, count * 4};

    VkCommandBuffer cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    ASSERT_EQ(table_->cmd_fill_buffer(table_->user, cb, buf, 0, offset + 1024 * 4, 0xffffffffu), BX_OK);
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_OK);
    pc.value = 1000000;  // push constants are copied at record time
    submit(cb);

    std::vector<uint32_t> got = read_u32(buf, offset, 1024);
    for (uint32_t i = 0; i < 1024; ++i) ASSERT_EQ(got[i], i < count ? i + 7 : 0xffffffffu) << i;
    EXPECT_EQ(read_u32(buf, 0, 1)[0], 0xffffffffu);  // before the binding offset: untouched

    // Zero groups: a valid, empty dispatch.
    cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    d.groups[0] = 0;
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_OK);
    submit(cb);
    EXPECT_EQ(read_u32(buf, offset, 1)[0], 7u);
}

TEST_F(VulkanBackend, IndirectDispatch) {
    bx_pipeline p = fill_index_pipeline();
    const uint32_t count = 300;
    bx_resource buf = buffer(count * 4);
    bx_resource args = buffer(64, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT);
    const uint32_t groups[3] = {(count + 63) / 64, 1, 1};
    FillIndexConstants pc = {11, count};
    bx_dispatch_desc d = fill_index_dispatch(p, buf, &pc, 0);
    d.indirect_buffer = args;
    d.indirect_offset = 16;

    VkCommandBuffer cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    ASSERT_EQ(table_->cmd_fill_buffer(table_->user, cb, args, 0, 64, 0u), BX_OK);
    // The arguments are written by a transfer job and read as indirect arguments by the next one.
    ASSERT_EQ(table_->cmd_update_buffer(table_->user, cb, args, 16, sizeof(groups), groups), BX_OK);
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_OK);
    submit(cb);
    std::vector<uint32_t> got = read_u32(buf, 0, count);
    for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(got[i], i + 11) << i;

    // Arguments written by a compute job: fill_index on the argument buffer itself gives {5, 6, 7} groups
    // (5 * 64 threads cover the 300 elements; the y and z groups rewrite the same values).
    bx_resource args2 = buffer(16, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT);
    FillIndexConstants pc_args = {5, 3};
    bx_dispatch_desc write_args = fill_index_dispatch(p, args2, &pc_args, 1);
    FillIndexConstants pc2 = {100, count};
    bx_dispatch_desc d2 = fill_index_dispatch(p, buf, &pc2, 0);
    d2.indirect_buffer = args2;
    d2.indirect_offset = 0;
    cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &write_args), BX_OK);
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d2), BX_OK);
    submit(cb);
    got = read_u32(buf, 0, count);
    for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(got[i], i + 100) << i;
    EXPECT_EQ(read_u32(args2, 0, 3), (std::vector<uint32_t>{5, 6, 7}));
}

TEST_F(VulkanBackend, Timestamps) {
    if (!caps_.timestamps) GTEST_SKIP() << "the queue family has no timestamps (timestampValidBits == 0)";
    bx_pipeline p = fill_index_pipeline();
    bx_resource buf = buffer(65536 * 4);
    FillIndexConstants pc = {0, 65536};
    bx_dispatch_desc d = fill_index_dispatch(p, buf, &pc, 1024);
    uint64_t ns[3] = {0, 0, 0};
    EXPECT_EQ(table_->read_timestamps(table_->user, 5, 1, ns), BX_ERROR_INVALID_ARGUMENT);  // never written

    for (int round = 0; round < 2; ++round) {  // slots are rewritten freely
        VkCommandBuffer cb = bxvk_headless_begin(headless_);
        ASSERT_NE(cb, VK_NULL_HANDLE);
        ASSERT_EQ(table_->cmd_timestamp(table_->user, cb, 3), BX_OK);
        ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_OK);
        ASSERT_EQ(table_->cmd_timestamp(table_->user, cb, 4), BX_OK);
        ASSERT_EQ(table_->cmd_timestamp(table_->user, cb, 63), BX_OK);
        EXPECT_EQ(table_->cmd_timestamp(table_->user, cb, 64), BX_ERROR_INVALID_ARGUMENT);
        submit(cb);
        ASSERT_EQ(table_->read_timestamps(table_->user, 3, 2, ns), BX_OK);
        EXPECT_GT(ns[0], 0u);
        EXPECT_GE(ns[1], ns[0]);
        EXPECT_LT(ns[1] - ns[0], 60ull * 1000 * 1000 * 1000) << "a tiny dispatch took over a minute";
    }
    EXPECT_EQ(table_->read_timestamps(table_->user, 60, 5, ns), BX_ERROR_INVALID_ARGUMENT);  // past slot 63
    EXPECT_EQ(table_->read_timestamps(table_->user, 3, 3, ns), BX_ERROR_INVALID_ARGUMENT);   // slot 5 unwritten
}

TEST_F(VulkanBackend, InvalidArgumentsRecordNothing) {
    bx_pipeline p = fill_index_pipeline();
    const uint32_t n = 256;
    bx_resource buf = buffer(n * 4);
    bx_resource args = buffer(16, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT);
    bx_resource gone = buffer(16);
    bx_resource img = image(4, 4, 4);
    std::vector<uint32_t> init(n, 0x12345678u);
    ASSERT_EQ(bxvk_upload(backend_, buf, 0, init.data(), n * 4), BX_OK);
    table_->destroy_resource(table_->user, gone);
    resources_.erase(std::find(resources_.begin(), resources_.end(), gone));
    EXPECT_EQ(bxvk_buffer(backend_, gone), VK_NULL_HANDLE);
    table_->destroy_resource(table_->user, 0);  // ignored

    FillIndexConstants pc = {1, n};
    void* user = table_->user;
    VkCommandBuffer cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    bx_dispatch_desc d;

    d = fill_index_dispatch(p, buf, &pc, caps_.max_group_count + 1);  // group count over the limit
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p, buf, &pc, 1);
    d.groups[1] = 0xffffffffu;
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p, buf, &pc, 1);  // misaligned binding offset (or, with alignment 1, out of range)
    d.bindings[0].offset = caps_.storage_buffer_offset_alignment > 1 ? caps_.storage_buffer_offset_alignment / 2 : n * 4;
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p, buf, &pc, 1);  // binding range past the end
    d.bindings[0].size = n * 4 + 4;
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p, gone, &pc, 1);  // destroyed handle
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p, 0x0000beef00000042ull, &pc, 1);  // handle never created
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p, img, &pc, 1);  // an image bound as a buffer
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p + 1, buf, &pc, 1);  // unknown pipeline
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p, buf, &pc, 1);  // binding count mismatch
    d.binding_count = 2;
    d.bindings[1] = {buf, 0, 0};
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d = fill_index_dispatch(p, buf, nullptr, 1);  // missing push constants
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_NULL_POINTER);
    d = fill_index_dispatch(p, buf, &pc, 0);  // misaligned indirect offset
    d.indirect_buffer = args;
    d.indirect_offset = 2;
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d.indirect_offset = 8;  // 3 uints past the end of a 16-byte buffer
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    d.indirect_buffer = buf;  // created without BX_BUFFER_USAGE_INDIRECT
    d.indirect_offset = 0;
    EXPECT_EQ(table_->cmd_dispatch(user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->cmd_dispatch(user, nullptr, &d), BX_ERROR_NULL_POINTER);

    const uint32_t word = 7;
    EXPECT_EQ(table_->cmd_fill_buffer(user, cb, buf, 2, 4, 0u), BX_ERROR_INVALID_ARGUMENT);       // misaligned
    EXPECT_EQ(table_->cmd_fill_buffer(user, cb, buf, 0, n * 4 + 4, 0u), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->cmd_fill_buffer(user, cb, gone, 0, 4, 0u), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->cmd_update_buffer(user, cb, buf, 1, 4, &word), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->cmd_update_buffer(user, cb, buf, n * 4, 4, &word), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->cmd_update_buffer(user, cb, buf, 0, 4, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(table_->cmd_copy_buffer(user, cb, buf, 0, buf, 8, 16), BX_ERROR_INVALID_ARGUMENT);  // overlap
    EXPECT_EQ(table_->cmd_copy_buffer(user, cb, buf, 2, args, 0, 4), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->cmd_copy_buffer(user, cb, buf, 0, args, 0, 20), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->cmd_copy_buffer(user, cb, img, 0, args, 0, 4), BX_ERROR_INVALID_ARGUMENT);
    if (table_->cmd_timestamp) {
        EXPECT_EQ(table_->cmd_timestamp(user, cb, 64), BX_ERROR_INVALID_ARGUMENT);
    }
    submit(cb);  // had anything been recorded, validation would flag it or the buffer would change
    EXPECT_EQ(read_u32(buf, 0, n), init);

    // Creation errors.
    bx_buffer_desc bd = {6, BX_BUFFER_USAGE_STORAGE, nullptr};
    bx_resource r = 0;
    EXPECT_EQ(table_->create_buffer(user, &bd, &r), BX_ERROR_INVALID_ARGUMENT);
    bd = {0, BX_BUFFER_USAGE_STORAGE, nullptr};
    EXPECT_EQ(table_->create_buffer(user, &bd, &r), BX_ERROR_INVALID_ARGUMENT);
    bd = {16, 0x80u, nullptr};
    EXPECT_EQ(table_->create_buffer(user, &bd, &r), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(r, 0u);
    bx_pipeline_desc pd = {};
    const uint32_t junk[4] = {0, 0, 0, 0};
    pd.spirv = junk;
    pd.spirv_size = 6;
    bx_pipeline pp = 0;
    EXPECT_EQ(table_->create_pipeline(user, &pd, &pp), BX_ERROR_INVALID_ARGUMENT);
    pd.spirv_size = 16;
    pd.push_constant_bytes = 132;
    EXPECT_EQ(table_->create_pipeline(user, &pd, &pp), BX_ERROR_INVALID_ARGUMENT);
    pd.push_constant_bytes = 0;
    pd.binding_count = BX_MAX_BINDINGS + 1;
    EXPECT_EQ(table_->create_pipeline(user, &pd, &pp), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(pp, 0u);
    uint8_t dst[4];
    EXPECT_EQ(table_->read_buffer(user, buf, n * 4 - 2, 4, dst), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->read_image(user, buf, dst), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(bxvk_upload(backend_, buf, 2, &word, 4), BX_ERROR_INVALID_ARGUMENT);
}

TEST_F(VulkanBackend, ImportedBufferIsNotDestroyed) {
    bx_resource owned = buffer(64 * 4);
    VkBuffer vk_buffer = bxvk_buffer(backend_, owned);
    ASSERT_NE(vk_buffer, VK_NULL_HANDLE);
    bx_resource imported = bxvk_import_buffer(backend_, vk_buffer, 64 * 4);
    ASSERT_NE(imported, 0u);
    EXPECT_NE(imported, owned);
    EXPECT_EQ(bxvk_buffer(backend_, imported), vk_buffer);
    EXPECT_EQ(bxvk_image_view(backend_, imported), VK_NULL_HANDLE);
    EXPECT_EQ(bxvk_import_buffer(backend_, VK_NULL_HANDLE, 16), 0u);
    EXPECT_EQ(bxvk_import_buffer(backend_, vk_buffer, 0), 0u);
    expect_dispatch_writes_through(imported, owned, 5);
}

// The table's import_buffer does what bxvk_import_buffer does, from a bx_buffer_import_desc, and refuses
// what it cannot import.
TEST_F(VulkanBackend, TableImportsACallerBuffer) {
    ASSERT_NE(table_->import_buffer, nullptr);
    bx_resource owned = buffer(64 * 4);
    VkBuffer vk_buffer = bxvk_buffer(backend_, owned);
    bx_buffer_import_desc desc = {reinterpret_cast<uint64_t>(vk_buffer), 64 * 4, BX_BUFFER_USAGE_STORAGE, "caller's"};
    bx_resource imported = 0;
    ASSERT_EQ(table_->import_buffer(table_->user, &desc, &imported), BX_OK);
    EXPECT_EQ(bxvk_buffer(backend_, imported), vk_buffer);
    uint64_t size = 0;
    ASSERT_EQ(table_->get_buffer_size(table_->user, imported, &size), BX_OK);
    EXPECT_EQ(size, 64u * 4u);
    bx_resource none = 0;
    bx_buffer_import_desc bad = desc;
    bad.native = 0;
    EXPECT_EQ(table_->import_buffer(table_->user, &bad, &none), BX_ERROR_INVALID_ARGUMENT);
    bad = desc;
    bad.size = 0;
    EXPECT_EQ(table_->import_buffer(table_->user, &bad, &none), BX_ERROR_INVALID_ARGUMENT);
    bad = desc;
    bad.usage = BX_BUFFER_USAGE_HOST_READ;
    EXPECT_EQ(table_->import_buffer(table_->user, &bad, &none), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(table_->import_buffer(table_->user, nullptr, &none), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(none, 0u);
    expect_dispatch_writes_through(imported, owned, 7);
}

// A HOST_READ buffer is mapped for its whole life; what copy, fill and update jobs write into it is there,
// without read_buffer, once the command buffer has finished. It cannot be bound to a dispatch.
TEST_F(VulkanBackend, HostReadBufferIsSeenThroughItsMapping) {
    ASSERT_NE(table_->map_buffer, nullptr);
    bx_buffer_desc desc = {64, BX_BUFFER_USAGE_HOST_READ, "host read"};
    bx_resource ring = 0;
    ASSERT_EQ(table_->create_buffer(table_->user, &desc, &ring), BX_OK);
    const void* mapped = nullptr;
    ASSERT_EQ(table_->map_buffer(table_->user, ring, &mapped), BX_OK);
    ASSERT_NE(mapped, nullptr);
    bx_resource source = buffer(16);
    const void* not_mapped = nullptr;
    EXPECT_EQ(table_->map_buffer(table_->user, source, &not_mapped), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(not_mapped, nullptr);
    bx_buffer_desc mixed = {64, BX_BUFFER_USAGE_HOST_READ | BX_BUFFER_USAGE_STORAGE, "mixed"};
    bx_resource rejected = 0;
    EXPECT_EQ(table_->create_buffer(table_->user, &mixed, &rejected), BX_ERROR_INVALID_ARGUMENT);

    const uint32_t words[4] = {11, 22, 33, 44};
    VkCommandBuffer cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    ASSERT_EQ(table_->cmd_update_buffer(table_->user, cb, source, 0, 16, words), BX_OK);
    ASSERT_EQ(table_->cmd_copy_buffer(table_->user, cb, source, 0, ring, 16, 16), BX_OK);
    ASSERT_EQ(table_->cmd_fill_buffer(table_->user, cb, ring, 0, 16, 0x5A5A5A5Au), BX_OK);
    ASSERT_EQ(table_->cmd_update_buffer(table_->user, cb, ring, 32, 16, words), BX_OK);
    bx_pipeline p = fill_index_pipeline();
    FillIndexConstants pc = {0, 4};
    bx_dispatch_desc d = fill_index_dispatch(p, ring, &pc, 1);
    EXPECT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_ERROR_INVALID_ARGUMENT) << "bound a HOST_READ buffer";
    submit(cb);
    uint32_t got[12];
    std::memcpy(got, mapped, sizeof got);
    for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(got[i], 0x5A5A5A5Au) << i;
        EXPECT_EQ(got[4 + i], words[i]) << i;
        EXPECT_EQ(got[8 + i], words[i]) << i;
    }
    table_->destroy_resource(table_->user, ring);
}

// BXVK_DESCRIPTORS_SETS: the fixture's device is remade in SETS mode whatever BRIXEL_VK_DESCRIPTORS says.
class DescriptorSets : public VulkanBackend {
protected:
    void SetUp() override {
        setenv("BRIXEL_SYNC_VALIDATION", "1", 0);
        headless_ = create_headless(/*descriptor_sets=*/true);
        ASSERT_NE(headless_, nullptr);
        ASSERT_EQ(bxvk_headless_descriptors(headless_), BXVK_DESCRIPTORS_SETS);
        backend_ = bxvk_headless_backend(headless_);
        table_ = bxvk_headless_table(headless_);
        ASSERT_NE(table_, nullptr);
        ASSERT_EQ(table_->get_caps(table_->user, &caps_), BX_OK);
    }

    // Bytes between the regions of `region_words` uints that record_regions binds, one per dispatch.
    uint64_t region_stride(uint32_t region_words) const {
        uint64_t a = caps_.storage_buffer_offset_alignment;
        return (uint64_t(region_words) * 4 + a - 1) / a * a;
    }

    // Records `count` fill_index dispatches into cb, dispatch k writing region `first + k` of buf with
    // value first + k: a dispatch that read another dispatch's descriptors would write the wrong region.
    void record_regions(VkCommandBuffer cb, bx_pipeline p, bx_resource buf, uint32_t first, uint32_t count,
                        uint32_t region_words) {
        for (uint32_t k = first; k < first + count; ++k) {
            FillIndexConstants pc = {k, region_words};
            bx_dispatch_desc d = fill_index_dispatch(p, buf, &pc, (region_words + 63) / 64);
            d.bindings[0] = {buf, k * region_stride(region_words), region_words * 4};
            ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_OK) << "dispatch " << k;
        }
    }

    void expect_regions(bx_resource buf, uint32_t first, uint32_t count, uint32_t region_words) {
        for (uint32_t k = first; k < first + count; ++k) {
            std::vector<uint32_t> got = read_u32(buf, k * region_stride(region_words), region_words);
            for (uint32_t i = 0; i < region_words; ++i) ASSERT_EQ(got[i], i + k) << "region " << k << ", element " << i;
        }
    }
};

TEST_F(DescriptorSets, DispatchWritesItsBinding) {
    EXPECT_EQ(bxvk_descriptor_pool_count(backend_), 0u);  // the first pool comes with the first dispatch
    bx_pipeline p = fill_index_pipeline();
    const uint32_t count = 1000;
    const uint64_t offset = caps_.storage_buffer_offset_alignment * 4;
    bx_resource buf = buffer(offset + 1024 * 4);
    FillIndexConstants pc = {7, count};
    bx_dispatch_desc d = fill_index_dispatch(p, buf, &pc, (count + 63) / 64);
    d.bindings[0] = {buf, offset, count * 4};

    VkCommandBuffer cb = bxvk_headless_begin(headless_);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    ASSERT_EQ(table_->cmd_fill_buffer(table_->user, cb, buf, 0, offset + 1024 * 4, 0xffffffffu), BX_OK);
    ASSERT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_OK);
    EXPECT_EQ(bxvk_descriptor_pool_count(backend_), 1u);
    d.bindings[0].size = offset + 1024 * 4 + 4;  // past the end: rejected, allocates no set, records nothing
    d.bindings[0].offset = 0;
    EXPECT_EQ(table_->cmd_dispatch(table_->user, cb, &d), BX_ERROR_INVALID_ARGUMENT);
    submit(cb);

    std::vector<uint32_t> got = read_u32(buf, offset, 1024);
    for (uint32_t i = 0; i < 1024; ++i) ASSERT_EQ(got[i], i < count ? i + 7 : 0xffffffffu) << i;
    EXPECT_EQ(read_u32(buf, 0, 1)[0], 0xffffffffu);
    EXPECT_EQ(bxvk_descriptor_pool_count(backend_), 1u);
}

// More dispatches than three pools hold, in one command buffer, twice: the pools grow, every set keeps its
// own descriptors, and after the recycle (bxvk_headless_submit_wait calls it) the second round reuses the
// same pools instead of creating more.
TEST_F(DescriptorSets, PoolsGrowAndRecycle) {
    bx_pipeline p = fill_index_pipeline();
    const uint32_t words = 16, dispatches = 3 * BXVK_DESCRIPTOR_SETS_PER_POOL + 10;
    bx_resource buf = buffer(dispatches * region_stride(words));
    for (uint32_t round = 0; round < 2; ++round) {
        VkCommandBuffer cb = bxvk_headless_begin(headless_);
        ASSERT_NE(cb, VK_NULL_HANDLE);
        ASSERT_EQ(table_->cmd_fill_buffer(table_->user, cb, buf, 0, dispatches * region_stride(words), 0u), BX_OK);
        record_regions(cb, p, buf, 0, dispatches, words);
        EXPECT_EQ(bxvk_descriptor_pool_count(backend_), 4u) << "round " << round;
        submit(cb);
        expect_regions(buf, 0, dispatches, words);
    }
    // An explicit recycle with nothing pending is fine too, and keeps the pools.
    EXPECT_EQ(bxvk_recycle_descriptors(backend_), BX_OK);
    EXPECT_EQ(bxvk_descriptor_pool_count(backend_), 4u);
}

// The headless helper recycles only when none of its command buffers is still being recorded: here A's sets
// must survive B's submit.
TEST_F(DescriptorSets, NoRecycleWhileAnotherCommandBufferRecords) {
    bx_pipeline p = fill_index_pipeline();
    const uint32_t words = 16, n = BXVK_DESCRIPTOR_SETS_PER_POOL + 4;  // A's sets span two pools
    bx_resource buf_a = buffer(n * region_stride(words));
    bx_resource buf_b = buffer(8 * region_stride(words));
    VkCommandBuffer a = bxvk_headless_begin(headless_);
    ASSERT_NE(a, VK_NULL_HANDLE);
    record_regions(a, p, buf_a, 0, n / 2, words);
    VkCommandBuffer b = bxvk_headless_begin(headless_);
    ASSERT_NE(b, VK_NULL_HANDLE);
    record_regions(b, p, buf_b, 0, 8, words);
    submit(b);
    expect_regions(buf_b, 0, 8, words);
    record_regions(a, p, buf_a, n / 2, n - n / 2, words);
    submit(a);
    expect_regions(buf_a, 0, n, words);
    EXPECT_EQ(bxvk_descriptor_pool_count(backend_), 2u);
}

TEST_F(VulkanBackend, TwoBackendsCoexistAndLeaksAreFreed) {
    bxvk_headless* other = create_headless();
    ASSERT_NE(other, nullptr);
    const bx_backend* t2 = bxvk_headless_table(other);
    ASSERT_NE(t2, table_);
    bx_buffer_desc bd = {256, BX_BUFFER_USAGE_STORAGE, "leaked"};
    bx_resource leaked = 0;
    ASSERT_EQ(t2->create_buffer(t2->user, &bd, &leaked), BX_OK);
    bx_resource mine = buffer(256);
    // Handles are per backend (equal values may name different buffers); the objects are distinct.
    EXPECT_NE(bxvk_buffer(bxvk_headless_backend(other), leaked), bxvk_buffer(backend_, mine));

    VkCommandBuffer cb = bxvk_headless_begin(other);
    ASSERT_NE(cb, VK_NULL_HANDLE);
    ASSERT_EQ(t2->cmd_fill_buffer(t2->user, cb, leaked, 0, 256, 42u), BX_OK);
    ASSERT_EQ(bxvk_headless_submit_wait(other, cb), BX_OK);
    uint32_t v = 0;
    ASSERT_EQ(t2->read_buffer(t2->user, leaked, 252, 4, &v), BX_OK);
    EXPECT_EQ(v, 42u);
    EXPECT_EQ(bxvk_headless_validation_messages(other), 0u);

    testing::internal::CaptureStderr();
    bxvk_headless_destroy(other);  // the leaked buffer is destroyed and reported
    std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("1 resource(s) and 0 pipeline(s)"), std::string::npos) << err;
    EXPECT_EQ(err.find("[vulkan"), std::string::npos) << err;  // no validation message on destroy
}

// With bxvk_desc.log the backend's lines go to the caller's callback, not to stderr.
TEST_F(VulkanBackend, ReportsThroughTheLogCallback) {
    std::vector<std::string> lines;
    bxvk_headless_desc desc = {};
    desc.enable_validation = 1;
    desc.log = [](void* user, const char* message) { static_cast<std::vector<std::string>*>(user)->push_back(message); };
    desc.log_user = &lines;
    bxvk_headless* logged = nullptr;
    ASSERT_EQ(bxvk_headless_create(&desc, &logged), BX_OK);
    const bx_backend* t = bxvk_headless_table(logged);
    bx_buffer_desc bd = {256, BX_BUFFER_USAGE_STORAGE, "leaked"};
    bx_resource leaked = 0;
    ASSERT_EQ(t->create_buffer(t->user, &bd, &leaked), BX_OK);
    testing::internal::CaptureStderr();
    t->destroy_resource(t->user, leaked + 0x100000000ull);  // a stale generation: an unknown handle
    bxvk_headless_destroy(logged);                           // the leaked buffer is reported
    const std::string err = testing::internal::GetCapturedStderr();
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_NE(lines[0].find("destroy_resource: unknown handle"), std::string::npos) << lines[0];
    EXPECT_NE(lines[1].find("1 resource(s) and 0 pipeline(s)"), std::string::npos) << lines[1];
    EXPECT_EQ(lines[1].find('\n'), std::string::npos) << "one line, no newline";
    EXPECT_EQ(err.find("brixel_vulkan"), std::string::npos) << "the backend wrote to stderr: " << err;
}

}  // namespace
