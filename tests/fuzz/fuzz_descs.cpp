// fuzz_descs.cpp - libFuzzer target: bx_context_desc, the backend's caps and table, and bx_instance_desc
// decoded from the input, over the recording backend.
//
// Properties (a failure aborts):
//  - bx_context_create returns BX_OK or one of its documented codes; on error it sets no context, writes a
//    terminated message within message_size and leaves nothing alive on the backend;
//  - bx_context_gpu_bytes is 0 exactly for descs that cannot be created, and otherwise what the backend
//    allocated;
//  - bx_instance_create returns BX_OK or a documented code; on error the instance count is unchanged and
//    the context says why; after any error a valid call still succeeds;
//  - an update and a stats read of whatever was created succeed;
//  - the core never breaks the backend contract, and bx_context_destroy leaves nothing alive.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_support.h"

using bxfuzz::one_of;
using bxfuzz::pick_float;
using bxfuzz::pick_u32;
using bxfuzz::pick_u64;

namespace {

constexpr uint64_t kDeviceMemory = 48ull << 20;  // the recording backend's memory: bigger descs fail to create

bx_backend_caps fuzz_caps(FuzzedDataProvider& in)
{
    bx_backend_caps caps = bxtest::RecordingBackend::default_caps();
    if (!in.ConsumeBool()) return caps;
    const uint32_t fields = in.ConsumeIntegral<uint32_t>();
    if (fields & 1u) caps.max_group_count = pick_u32(in, BX_MIN_GROUP_COUNT);
    if (fields & 2u) caps.max_push_constant_bytes = pick_u32(in, BX_MAX_PUSH_CONSTANT_BYTES);
    // Vulkan: a power of two, at most 256.
    if (fields & 4u) caps.storage_buffer_offset_alignment = uint64_t(1) << in.ConsumeIntegralInRange(0, 8);
    if (fields & 8u) caps.max_storage_buffer_bytes = pick_u64(in, 1u << 20);
    if (fields & 16u) caps.max_image_dimension_3d = pick_u32(in, 2048);
    if (fields & 32u) caps.subgroup_size_min = pick_u32(in, 32);
    if (fields & 64u) caps.subgroup_size_max = pick_u32(in, 64);
    if (fields & 128u) caps.timestamps = in.ConsumeBool();
    return caps;
}

bx_context_desc fuzz_context_desc(FuzzedDataProvider& in, const bx_backend* backend)
{
    bx_context_desc d;
    bx_context_desc_defaults(&d);
    d.backend = backend;
    // Small budgets by default, so that most descs fit the recording backend's memory.
    d.max_instances = 8;
    d.max_triangles_per_update = 1024;
    d.max_references_per_update = 4096;
    d.max_bricks_per_update = 256;
    d.atlas_brick_capacity = 1024;
    const uint32_t fields = in.ConsumeIntegral<uint32_t>();
    if (fields & (1u << 0))
        for (float& c : d.center) c = pick_float(in, 1e8f);
    if (fields & (1u << 1)) d.cascade_count = pick_u32(in, BX_MAX_CASCADES);
    if (fields & (1u << 2))
        for (uint32_t c = 0; c < BX_MAX_CASCADES; ++c) {
            d.cascades[c].voxel_size = in.ConsumeBool() ? pick_float(in) : float(1u << (c % 8)) * 0.25f;
            d.cascades[c].flags = in.ConsumeBool() ? pick_u32(in, 3) : BX_CASCADE_STATIC;
        }
    if (fields & (1u << 3)) d.max_instances = pick_u32(in, BX_MAX_INSTANCES);
    if (fields & (1u << 4)) d.max_triangles_per_update = pick_u32(in, 1024);
    if (fields & (1u << 5)) d.max_references_per_update = pick_u32(in, 4096);
    if (fields & (1u << 6)) d.max_bricks_per_update = pick_u32(in, 256);
    if (fields & (1u << 7)) d.atlas_brick_capacity = pick_u32(in, 1024);
    if (fields & (1u << 8)) d.light_brick_max_triangles = pick_u32(in, 128);
    if (fields & (1u << 9)) d.backend = nullptr;
    return d;
}

// The context is usable: a valid instance (if there is room) is created and destroyed again.
void expect_usable(bx_context* ctx, const bxfuzz::CubeMesh& mesh)
{
    const uint32_t count = bx_instance_count(ctx);
    bx_instance_desc good = mesh.instance();
    bx_instance_id id = BX_INVALID_INSTANCE;
    const bx_result r = bx_instance_create(ctx, &good, &id);
    if (r == BX_ERROR_CAPACITY) {
        BXF_CHECK(bx_context_last_error(ctx)[0] != '\0', "a capacity error without a message");
        return;  // full
    }
    BXF_CHECK(r == BX_OK, bx_context_last_error(ctx));
    BXF_CHECK(id != BX_INVALID_INSTANCE, "BX_OK with the invalid id");
    BXF_CHECK(bx_context_last_error(ctx)[0] == '\0', "BX_OK left a message");
    BXF_CHECK(bx_instance_count(ctx) == count + 1, "instance count after a create");
    BXF_CHECK(bx_instance_destroy(ctx, id) == BX_OK, bx_context_last_error(ctx));
    BXF_CHECK(bx_instance_count(ctx) == count, "instance count after a destroy");
}

void fuzz_one(FuzzedDataProvider& in)
{
    bxtest::RecordingBackend rec(fuzz_caps(in));
    rec.limit_live_bytes(kDeviceMemory);
    bxfuzz::CubeMesh mesh(rec);
    const size_t own_objects = rec.live_objects();

    // The table: as it is, of another version, or with one entry NULL.
    bx_backend table = rec.table_copy();
    const uint8_t table_how = in.ConsumeIntegral<uint8_t>();
    if (table_how == 1) table.version = in.ConsumeIntegral<uint32_t>();
    if (table_how == 2) {
        void** entries = reinterpret_cast<void**>(&table.get_caps);  // the function pointers, in order
        const size_t n = (sizeof table - offsetof(bx_backend, get_caps)) / sizeof(void*);
        entries[in.ConsumeIntegralInRange<size_t>(0, n - 1)] = nullptr;
    }
    const bx_context_desc desc = fuzz_context_desc(in, &table);
    const uint64_t predicted = bx_context_gpu_bytes(&desc);

    // The message buffer: NULL, or message_size bytes on the heap (ASan catches a write past it).
    const uint8_t message_how = in.ConsumeIntegral<uint8_t>();
    const size_t message_size = message_how % 4 == 0 ? 0 : in.ConsumeIntegralInRange<size_t>(1, 300);
    std::vector<char> message(message_size ? message_size : 1, 'x');
    char* const message_ptr = message_how % 4 == 1 ? nullptr : message.data();
    const bool null_out = message_how % 16 == 15;

    bx_context* const sentinel = reinterpret_cast<bx_context*>(uintptr_t(0x10));
    bx_context* ctx = sentinel;
    const bx_result r = bx_context_create(&desc, null_out ? nullptr : &ctx, message_ptr, message_size);
    BXF_CHECK(one_of(r, {BX_OK, BX_ERROR_NULL_POINTER, BX_ERROR_VERSION, BX_ERROR_INVALID_ARGUMENT,
                         BX_ERROR_UNSUPPORTED, BX_ERROR_OUT_OF_MEMORY}),
              bx_result_name(r));
    if (message_ptr && message_size > 0) {
        BXF_CHECK(std::memchr(message.data(), 0, message_size) != nullptr, "message not terminated in message_size");
        if (r != BX_OK && message_size > 1) BXF_CHECK(message[0] != '\0', "an error without a message");
        if (r == BX_OK) BXF_CHECK(message[0] == '\0', "BX_OK with a message");
    }
    BXF_CHECK(rec.violations().empty(), rec.violation_report().c_str());
    if (null_out) BXF_CHECK(r == BX_ERROR_NULL_POINTER, bx_result_name(r));
    if (r != BX_OK) {
        BXF_CHECK(ctx == sentinel, "out_context written on error");
        BXF_CHECK(rec.live_objects() == own_objects, "a failed bx_context_create left objects alive");
        if (!null_out && rec.caps().max_image_dimension_3d == 2048 && r != BX_ERROR_OUT_OF_MEMORY &&
            r != BX_ERROR_UNSUPPORTED)
            BXF_CHECK(predicted == 0, "bx_context_gpu_bytes > 0 for a desc bx_context_create rejects");
        return;
    }
    BXF_CHECK(ctx != sentinel && ctx != nullptr, "BX_OK without a context");
    BXF_CHECK(bx_context_last_error(ctx)[0] == '\0', "BX_OK left a message");
    if (rec.caps().max_image_dimension_3d == 2048)
        BXF_CHECK(predicted == bx_gpu_bytes(ctx), "bx_context_gpu_bytes differs from bx_gpu_bytes");
    BXF_CHECK(rec.live_bytes() - 3 * bxfuzz::CubeMesh::kBufferBytes == bx_gpu_bytes(ctx),
              "bx_gpu_bytes differs from what the backend holds");

    // Instances from fuzzed descs, each followed by a valid call.
    std::vector<bx_instance_id> live;
    const int instances = in.ConsumeIntegralInRange(0, 6);
    for (int i = 0; i < instances && in.remaining_bytes() > 0; ++i) {
        const uint8_t how = in.ConsumeIntegral<uint8_t>();
        bx_instance_desc d = bxfuzz::fuzz_instance_desc(in, mesh);
        const uint32_t count = bx_instance_count(ctx);
        bx_instance_id id = BX_INVALID_INSTANCE;
        const bx_result ri = bx_instance_create(ctx, how == 1 ? nullptr : &d, how == 2 ? nullptr : &id);
        BXF_CHECK(one_of(ri, {BX_OK, BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT, BX_ERROR_CAPACITY,
                              BX_ERROR_OUT_OF_MEMORY}),
                  bx_result_name(ri));
        if (ri == BX_OK) {
            BXF_CHECK(id != BX_INVALID_INSTANCE, "BX_OK with the invalid id");
            BXF_CHECK(bx_instance_count(ctx) == count + 1, "instance count after a create");
            BXF_CHECK(bx_context_last_error(ctx)[0] == '\0', "BX_OK left a message");
            live.push_back(id);
        } else {
            BXF_CHECK(id == BX_INVALID_INSTANCE, "out_id written on error");
            BXF_CHECK(bx_instance_count(ctx) == count, "a failed create changed the instance count");
            BXF_CHECK(bx_context_last_error(ctx)[0] != '\0', "an error without a message");
            expect_usable(ctx, mesh);
        }
        if (how == 3) {  // an id that may or may not be live
            const bx_instance_id any = in.ConsumeIntegral<uint32_t>();
            const bx_result rd = bx_instance_destroy(ctx, any);
            BXF_CHECK(one_of(rd, {BX_OK, BX_ERROR_UNKNOWN_ID}), bx_result_name(rd));
            for (size_t k = 0; k < live.size(); ++k)
                if (live[k] == any) {
                    BXF_CHECK(rd == BX_OK, "destroying a live id failed");
                    live.erase(live.begin() + long(k));
                    break;
                }
        }
    }

    // Whatever was created updates and reads back.
    int command_storage = 0;
    const bx_result ru = bx_update(ctx, &command_storage);
    BXF_CHECK(one_of(ru, {BX_OK, BX_ERROR_CAPACITY}), bx_context_last_error(ctx));
    if (ru == BX_OK) {
        bx_update_stats stats;
        BXF_CHECK(bx_read_stats(ctx, &stats) == BX_OK, bx_context_last_error(ctx));
    }
    BXF_CHECK(rec.violations().empty(), rec.violation_report().c_str());
    bx_context_destroy(ctx);
    BXF_CHECK(rec.live_objects() == own_objects, "bx_context_destroy left objects alive");
    BXF_CHECK(rec.violations().empty(), rec.violation_report().c_str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    FuzzedDataProvider in(data, size);
    fuzz_one(in);
    return 0;
}
