// gpu_test_support.h - what every GPU suite shares (gpu_passes_test, hard_cases_test, conformance_test,
// robustness_test, bench_test): the one test environment, which gives the whole binary one backend (by
// default a Vulkan headless device with validation on), the main() that installs it, and a TestContext:
// a context built by hand (budgets, atlas size, centre chosen by the test), instances from raw vertex /
// index arrays with any transform, updates, and every read-back the tests look at (voxel map, atlas,
// brick boxes, tree, stats, trace).
//
// Units: as in brixel_shared.h (world, voxels, brixels = voxel / 7).
#ifndef BRIXEL_TESTS_GPU_TEST_SUPPORT_H
#define BRIXEL_TESTS_GPU_TEST_SUPPORT_H

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "brixel/brixel.h"
#include "brixel_conformance/bake.h"
#include "brixel_conformance/check.h"
#include "brixel_conformance/field.h"
#include "brixel_conformance/vulkan_host.h"

#ifdef BRIXEL_CONFORMANCE_EXTERNAL_HOST
// Defined by the integrator (see GpuEnvironment).
bxc::GpuHost brixel_conformance_external_host();
#endif

namespace bxtest {

// The backend under test, created once per binary (device creation and pipeline compilation are the slow
// part) and released when the tests end. Every GPU suite gets its backend from here (bxtest::gpu()->host()).
//
// Another backend: by default the suites run on the Vulkan headless device (bxvk_headless.h) with the
// validation layer on. To run them on your own backend, define it in a file of your own:
//     #include "brixel_conformance/bake.h"
//     bxc::GpuHost brixel_conformance_external_host();  // your const bx_backend* plus the hooks of bake.h
// and configure with -DBRIXEL_TEST_EXTERNAL_HOST=/path/to/that_file.cpp (plus
// -DBRIXEL_TEST_EXTERNAL_HOST_LIBRARIES=<what it links>): tests/CMakeLists.txt then compiles every suite
// that uses this environment with -DBRIXEL_CONFORMANCE_EXTERNAL_HOST and links the file; building the
// suites another way, give them the same define and the same file. The function is called once, in SetUp;
// the GpuHost it returns must stay valid until the process exits. Its validation_messages hook (optional:
// 0 when NULL) is what each test's "no validation message" check and the conformance bound read.
class GpuEnvironment : public ::testing::Environment {
public:
    void SetUp() override {
#ifdef BRIXEL_CONFORMANCE_EXTERNAL_HOST
        host_ = brixel_conformance_external_host();
#else
        vulkan_ = std::make_unique<bxc::VulkanHeadless>(/*enable_validation=*/true);
        host_ = vulkan_->host();
#endif
    }
    void TearDown() override {
        host_ = bxc::GpuHost();
        vulkan_.reset();
    }
    const bxc::GpuHost& host() const { return host_; }
    // Validation messages so far (0 before SetUp, after TearDown and without the host's hook).
    uint32_t validation_messages() const {
        return host_.validation_messages ? host_.validation_messages(host_.user) : 0;
    }

private:
    std::unique_ptr<bxc::VulkanHeadless> vulkan_;  // the default backend's device; unused with an external host
    bxc::GpuHost host_;
};

inline GpuEnvironment*& gpu() {
    static GpuEnvironment* env = nullptr;  // owned by GoogleTest (AddGlobalTestEnvironment)
    return env;
}

using bxc::check;  // a failed call as an exception (brixel_conformance/check.h)

// Packed box (brixels of the cascade grid, brixel_shared.h).
struct Box {
    bool empty = true;
    uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
};
inline Box unpack_box(uint32_t x, uint32_t y) {
    Box b;
    if (x == BX_AABB_EMPTY) return b;
    b.empty = false;
    for (int k = 0; k < 3; ++k) {
        b.lo[k] = (x >> (BX_AABB_BITS * k)) & 511u;
        b.hi[k] = (y >> (BX_AABB_BITS * k)) & 511u;
    }
    return b;
}
inline void unite(Box& a, const Box& b) {
    if (b.empty) return;
    if (a.empty) {
        a = b;
        return;
    }
    for (int k = 0; k < 3; ++k) {
        a.lo[k] = std::min(a.lo[k], b.lo[k]);
        a.hi[k] = std::max(a.hi[k], b.hi[k]);
    }
}
inline bool same_box(const Box& a, const Box& b) {
    if (a.empty || b.empty) return a.empty == b.empty;
    for (int k = 0; k < 3; ++k)
        if (a.lo[k] != b.lo[k] || a.hi[k] != b.hi[k]) return false;
    return true;
}

struct TestContextDesc {
    float center[3] = {0, 0, 0};
    float voxel_size = 1.0f;
    uint32_t max_triangles = 1u << 16;
    uint32_t max_references = 1u << 20;
    uint32_t max_bricks = 8192;
    uint32_t atlas_capacity = 8192;
    uint32_t cascade_flags = BX_CASCADE_STATIC;  // which instances the cascades hold
    uint32_t cascade_count = 1;                  // cascade i has voxel_size * 2^i (nested, same centre)
    uint32_t light_brick_max_triangles = 32;     // bx_context_desc.light_brick_max_triangles
};

// The world AABB of the finite vertices that `indices` reference, under the row-major 3x4 `transform`:
// computed in double, rounded outward to float.
inline void world_aabb(const std::vector<float>& xyz, const std::vector<uint32_t>& indices, const float transform[12],
                       float aabb_min[3], float aabb_max[3]) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (uint32_t idx : indices) {
        if (size_t(idx) * 3 + 2 >= xyz.size()) continue;
        const float* v = &xyz[size_t(idx) * 3];
        if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))) continue;
        for (int r = 0; r < 3; ++r) {
            double w = double(transform[4 * r + 3]);
            for (int c = 0; c < 3; ++c) w += double(transform[4 * r + c]) * double(v[c]);
            lo[r] = std::min(lo[r], w);
            hi[r] = std::max(hi[r], w);
        }
    }
    for (int r = 0; r < 3; ++r) {
        aabb_min[r] = std::nextafter(float(lo[r]), -INFINITY);
        aabb_max[r] = std::nextafter(float(hi[r]), INFINITY);
    }
}

// One context with one static cascade on the shared device.
class TestContext {
public:
    explicit TestContext(const TestContextDesc& d) : host_(gpu()->host()), be_(*host_.backend) {
        bx_context_desc desc;
        bx_context_desc_defaults(&desc);
        desc.backend = host_.backend;
        for (int k = 0; k < 3; ++k) desc.center[k] = d.center[k];
        desc.cascade_count = d.cascade_count;
        for (uint32_t c = 0; c < d.cascade_count; ++c) {
            desc.cascades[c].voxel_size = d.voxel_size * float(1u << c);
            desc.cascades[c].flags = d.cascade_flags;
        }
        cascades_ = d.cascade_count;
        desc.max_instances = 16;
        desc.max_triangles_per_update = d.max_triangles;
        desc.max_references_per_update = d.max_references;
        desc.max_bricks_per_update = d.max_bricks;
        desc.atlas_brick_capacity = d.atlas_capacity;
        desc.light_brick_max_triangles = d.light_brick_max_triangles;
        char message[512] = {0};
        bx_result r = bx_context_create(&desc, &ctx_, message, sizeof message);
        if (r != BX_OK) throw std::runtime_error(std::string("bx_context_create: ") + bx_result_name(r) + ": " + message);
        check(bx_get_trace_resources(ctx_, &res_), "bx_get_trace_resources", ctx_);
        check(bx_get_cascade_info(ctx_, 0, &info_), "bx_get_cascade_info", ctx_);
        capacity_ = d.atlas_capacity;
    }
    ~TestContext() {
        bx_context_destroy(ctx_);
        for (bx_resource b : buffers_) be_.destroy_resource(be_.user, b);
    }
    TestContext(const TestContext&) = delete;
    TestContext& operator=(const TestContext&) = delete;

    bx_context* ctx() { return ctx_; }
    uint32_t capacity() const { return capacity_; }
    uint32_t cascades_ = 1;
    const bx_trace_resources& resources() const { return res_; }
    bx_cascade_info info() {
        check(bx_get_cascade_info(ctx_, 0, &info_), "bx_get_cascade_info", ctx_);
        return info_;
    }

    // A static instance from xyz floats (object units) and uint32 indices. vertex_count: the vertex count
    // the instance declares (0: positions.size() / 3). transform: row-major 3x4 (nullptr: identity).
    // The world AABB is computed in double from the finite vertices the indices reference (rounded outward).
    bx_instance_id add_instance(const std::vector<float>& xyz, const std::vector<uint32_t>& indices,
                                const double* transform = nullptr, uint32_t vertex_count = 0,
                                uint32_t flags = BX_INSTANCE_STATIC) {
        bx_resource vb = upload(xyz.data(), xyz.size() * 4), ib = upload(indices.data(), indices.size() * 4);
        bx_instance_desc inst;
        std::memset(&inst, 0, sizeof inst);
        inst.flags = flags;
        inst.vertex_buffer = vb;
        inst.vertex_stride = 12;
        inst.vertex_count = vertex_count ? vertex_count : uint32_t(xyz.size() / 3);
        inst.vertex_format = BX_VERTEX_FORMAT_FLOAT3;
        inst.index_buffer = ib;
        inst.index_format = BX_INDEX_FORMAT_UINT32;
        inst.triangle_count = uint32_t(indices.size() / 3);
        const double identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
        const double* t = transform ? transform : identity;
        for (int i = 0; i < 12; ++i) inst.transform[i] = float(t[i]);
        world_aabb(xyz, indices, inst.transform, inst.aabb_min, inst.aabb_max);
        bx_instance_id id = BX_INVALID_INSTANCE;
        check(bx_instance_create(ctx_, &inst, &id), "bx_instance_create", ctx_);
        return id;
    }

    // One bx_update, submitted and waited for; returns its stats (bx_read_stats).
    bx_update_stats update() {
        void* cmd = host_.begin(host_.user);
        if (!cmd) throw std::runtime_error("begin failed");
        check(bx_update(ctx_, cmd), "bx_update", ctx_);
        check(host_.submit_wait(host_.user, cmd), "submit_wait");
        return stats();
    }
    // One bx_update without reading the stats afterwards.
    // One bx_update_cascades of the cascades in `mask`, submitted and waited for; returns its stats.
    bx_update_stats update_mask(uint32_t mask) {
        void* cmd = host_.begin(host_.user);
        check(bx_update_cascades(ctx_, cmd, mask), "bx_update_cascades", ctx_);
        check(host_.submit_wait(host_.user, cmd), "submit_wait", nullptr);
        return stats();
    }
    void update_no_stats() {
        void* cmd = host_.begin(host_.user);
        if (!cmd) throw std::runtime_error("begin failed");
        check(bx_update(ctx_, cmd), "bx_update", ctx_);
        check(host_.submit_wait(host_.user, cmd), "submit_wait");
    }
    bx_update_stats stats() {
        bx_update_stats s;
        std::memset(&s, 0, sizeof s);
        check(bx_read_stats(ctx_, &s), "bx_read_stats", ctx_);
        return s;
    }
    // Update until an update leaves nothing deferred (at most max_updates); returns the number of updates.
    uint32_t bake(uint32_t max_updates, bx_update_stats* last = nullptr) {
        bx_update_stats s{};
        for (uint32_t u = 1; u <= max_updates; ++u) {
            s = update();
            if (last) *last = s;
            if (s.references_deferred == 0 && s.allocation_failures == 0 && s.triangles_deferred == 0) return u;
        }
        return max_updates + 1;
    }

    std::vector<uint32_t> voxel_map() {
        std::vector<uint32_t> m(BX_CASCADE_VOXELS);
        check(bx_read_voxel_map(ctx_, 0, m.data()), "bx_read_voxel_map", ctx_);
        return m;
    }
    std::vector<uint8_t> atlas() {
        std::vector<uint8_t> a(size_t(bx_atlas_bytes(ctx_)));
        check(bx_read_atlas(ctx_, a.data(), a.size()), "bx_read_atlas", ctx_);
        return a;
    }
    std::vector<uint32_t> brick_aabbs() {
        std::vector<uint32_t> b(2ull * capacity_);
        check(bx_read_brick_aabbs(ctx_, b.data(), b.size() * 4), "bx_read_brick_aabbs", ctx_);
        return b;
    }
    std::vector<uint32_t> tree() {
        std::vector<uint32_t> t(2ull * BX_TREE_NODES);
        check(be_.read_buffer(be_.user, res_.tree, 0, t.size() * 4, t.data()), "read_buffer (tree)");
        return t;
    }
    bxc::FieldView view(const std::vector<uint32_t>& map, const std::vector<uint8_t>& atlas) {
        bxc::FieldView v;
        v.voxel_map = map.data();
        v.atlas = atlas.data();
        for (int k = 0; k < 3; ++k) v.atlas_bricks[k] = res_.atlas_bricks[k];
        v.grid = bxc::grid_from_info(info());
        return v;
    }

    // wavefront: trace with a scratch buffer (bx_trace_desc.scratch) instead of in one pass.
    std::vector<bx_hit> trace(const std::vector<bx_ray>& rays, uint32_t max_iterations = 1024, bool wavefront = false) {
        std::vector<bx_hit> hits(rays.size());
        if (rays.empty()) return hits;
        bx_resource rb = upload(rays.data(), rays.size() * sizeof(bx_ray));
        bx_resource hb = create(hits.size() * sizeof(bx_hit), BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK);
        void* cmd = host_.begin(host_.user);
        if (!cmd) throw std::runtime_error("begin failed");
        bx_trace_desc td;
        std::memset(&td, 0, sizeof td);
        if (wavefront)
            td.scratch = create(bx_trace_scratch_bytes(ctx_, uint32_t(rays.size())),
                                BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT);
        td.command_list = cmd;
        td.rays = rb;
        td.hits = hb;
        td.ray_count = uint32_t(rays.size());
        td.cascade_first = 0;
        td.cascade_last = cascades_ - 1;
        td.max_iterations = max_iterations;
        check(bx_trace(ctx_, &td), "bx_trace", ctx_);
        check(host_.submit_wait(host_.user, cmd), "submit_wait (trace)");
        check(be_.read_buffer(be_.user, hb, 0, hits.size() * sizeof(bx_hit), hits.data()), "read_buffer (hits)");
        return hits;
    }

private:
    bx_resource create(uint64_t size, uint32_t usage) {
        bx_buffer_desc d;
        d.size = (std::max<uint64_t>(size, 4) + 3) & ~uint64_t(3);
        d.usage = usage;
        d.name = "test buffer";
        bx_resource r = 0;
        check(be_.create_buffer(be_.user, &d, &r), "create_buffer");
        buffers_.push_back(r);
        return r;
    }
    bx_resource upload(const void* data, uint64_t size) {
        bx_resource r = create(size, BX_BUFFER_USAGE_STORAGE);
        std::vector<uint8_t> padded((size + 3) & ~uint64_t(3), 0);
        std::memcpy(padded.data(), data, size_t(size));
        check(host_.upload(host_.user, r, 0, padded.data(), padded.size()), "upload");
        return r;
    }

    bxc::GpuHost host_;
    const bx_backend& be_;
    bx_context* ctx_ = nullptr;
    bx_trace_resources res_{};
    bx_cascade_info info_{};
    uint32_t capacity_ = 0;
    std::vector<bx_resource> buffers_;
};

// Runs `cleanup` when the tests end, before the device goes away (environments tear down in reverse order).
class CleanupEnvironment : public ::testing::Environment {
public:
    explicit CleanupEnvironment(void (*fn)()) : fn_(fn) {}
    void TearDown() override {
        if (fn_) fn_();
    }

private:
    void (*fn_)();
};

// main() of every GPU suite: the one backend (GpuEnvironment) plus GoogleTest. cleanup (may be NULL)
// releases cached contexts before the backend is destroyed.
inline int run_gpu_tests(int argc, char** argv, void (*cleanup)() = nullptr) {
    ::testing::InitGoogleTest(&argc, argv);
    gpu() = new GpuEnvironment;
    ::testing::AddGlobalTestEnvironment(gpu());
    ::testing::AddGlobalTestEnvironment(new CleanupEnvironment(cleanup));
    return RUN_ALL_TESTS();
}

}  // namespace bxtest

#endif
