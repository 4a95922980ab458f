// fuzz_sequence.cpp - libFuzzer target: a sequence of API calls decoded from the input (instances created
// and destroyed, updates of all or some cascades, centre moves, traces, stats, read-backs, profiling,
// queries, the context destroyed and created again) over the recording backend, with the cube mesh and
// the ray buffers in its host memory.
//
// Properties (a failure aborts), checked after every call against a model of the context (its live
// instance ids, whether an update was recorded, whether profiling is on):
//  - every call returns BX_OK or one of its documented codes, the one the model expects where it knows;
//  - a call that fails says why and changes nothing: instance count, cascade placement and GPU bytes;
//  - a call that succeeds leaves no message;
//  - the core never breaks the backend contract;
//  - at the end, bx_context_destroy leaves no buffer, image or pipeline alive on the backend.
#include <algorithm>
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

constexpr uint32_t kRays = 16;
constexpr uint64_t kDeviceMemory = 64ull << 20;

bx_context_desc sequence_desc(FuzzedDataProvider& in, const bx_backend* backend)
{
    static const float voxel_sizes[] = {0.25f, 0.5f, 1.0f, 2.0f, 1e-3f, 100.0f, 0.1f, 3.0f};
    static const uint32_t triangles[] = {6, 12, 36, 1024};  // below 1024: split builds
    bx_context_desc d;
    bx_context_desc_defaults(&d);
    d.backend = backend;
    d.cascade_count = in.ConsumeIntegralInRange<uint32_t>(1, 4);
    for (uint32_t c = 0; c < d.cascade_count; ++c) {
        d.cascades[c].voxel_size = voxel_sizes[in.ConsumeIntegralInRange<size_t>(0, 7)];
        d.cascades[c].flags = in.ConsumeIntegralInRange<uint32_t>(1, 3);
    }
    if (in.ConsumeBool())
        for (float& c : d.center) c = in.ConsumeFloatingPointInRange<float>(-1000.0f, 1000.0f);
    d.max_instances = in.ConsumeIntegralInRange<uint32_t>(1, 8);
    d.max_triangles_per_update = triangles[in.ConsumeIntegralInRange<size_t>(0, 3)];
    d.max_references_per_update = in.ConsumeBool() ? 64 : 4096;
    d.max_bricks_per_update = in.ConsumeBool() ? 16 : 512;
    d.atlas_brick_capacity = in.ConsumeBool() ? 64 : 512;
    d.light_brick_max_triangles = in.ConsumeBool() ? 32 : in.ConsumeIntegralInRange<uint32_t>(0, 128);
    return d;
}

class Sequence {
public:
    explicit Sequence(FuzzedDataProvider& in) : in_(in), rec_(caps(in)), mesh_(rec_)
    {
        rec_.limit_live_bytes(kDeviceMemory);
        rays_ = rec_.make_buffer(nullptr, kRays * sizeof(bx_ray), BX_BUFFER_USAGE_STORAGE, "fuzz rays");
        hits_ = rec_.make_buffer(nullptr, kRays * sizeof(bx_hit), BX_BUFFER_USAGE_STORAGE, "fuzz hits");
        const size_t objects = rec_.live_objects();
        create();
        if (ctx_) {
            scratch_ = rec_.make_buffer(nullptr, bx_trace_scratch_bytes(ctx_, kRays),
                                        BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT, "fuzz scratch");
            BXF_CHECK(scratch_ != 0, "the trace scratch buffer");
        }
        own_objects_ = objects + (scratch_ ? 1 : 0);
    }

    ~Sequence()
    {
        destroy();
        BXF_CHECK(rec_.live_objects() == own_objects_, "bx_context_destroy left objects alive");
        const bx_backend& b = *rec_.table();
        for (bx_resource r : {rays_, hits_, scratch_}) b.destroy_resource(b.user, r);
        contract();
    }

    void run()
    {
        while (in_.remaining_bytes() > 0) {
            step(in_.ConsumeIntegral<uint8_t>());
            contract();
            rec_.clear_jobs();
        }
    }

private:
    static bx_backend_caps caps(FuzzedDataProvider& in)
    {
        bx_backend_caps c = bxtest::RecordingBackend::default_caps();
        const uint8_t how = in.ConsumeIntegral<uint8_t>();
        if (how & 1) c.timestamps = 0;
        if (how & 2) c.storage_buffer_offset_alignment = uint64_t(1) << (how >> 5);  // 1..128
        if (how & 4) c.max_group_count = BX_MIN_GROUP_COUNT;
        return c;
    }

    void contract() { BXF_CHECK(rec_.violations().empty(), rec_.violation_report().c_str()); }

    const char* message() const { return bx_context_last_error(ctx_); }

    // What a call must leave as it was when it fails.
    struct Snapshot {
        uint32_t instances = 0;
        uint64_t gpu_bytes = 0;
        std::vector<bx_cascade_info> cascades;
        bool operator==(const Snapshot& o) const
        {
            return instances == o.instances && gpu_bytes == o.gpu_bytes && cascades.size() == o.cascades.size() &&
                   (cascades.empty() ||
                    std::memcmp(cascades.data(), o.cascades.data(), cascades.size() * sizeof(bx_cascade_info)) == 0);
        }
    };
    Snapshot snapshot() const
    {
        Snapshot s;
        s.instances = bx_instance_count(ctx_);
        s.gpu_bytes = bx_gpu_bytes(ctx_);
        bx_trace_resources tr;
        if (ctx_ && bx_get_trace_resources(ctx_, &tr) == BX_OK) {
            s.cascades.resize(tr.cascade_count);
            for (uint32_t c = 0; c < tr.cascade_count; ++c)
                BXF_CHECK(bx_get_cascade_info(ctx_, c, &s.cascades[c]) == BX_OK, "bx_get_cascade_info of a cascade");
        }
        return s;
    }

    // Checks a call's result: one of `allowed`, `expected` when the model knows it (BX_OK otherwise
    // allowed too), a message on error (but for a NULL context), none on success, and on error nothing
    // changed since `before`.
    void result(const char* call, bx_result r, std::initializer_list<bx_result> allowed, const Snapshot& before,
                int expected = -1)
    {
        std::string what = std::string(call) + ": " + bx_result_name(r) + " (" + (ctx_ ? message() : "") + ")";
        if (!ctx_) {
            BXF_CHECK(r == BX_ERROR_NULL_POINTER, what.c_str());
            return;
        }
        BXF_CHECK(r == BX_OK || one_of(r, allowed), what.c_str());
        if (expected >= 0) BXF_CHECK(r == bx_result(expected), (what + ", expected " + bx_result_name(bx_result(expected))).c_str());
        if (r == BX_OK) {
            BXF_CHECK(message()[0] == '\0', what.c_str());
        } else {
            BXF_CHECK(message()[0] != '\0', (what + ": no message").c_str());
            BXF_CHECK(snapshot() == before, (what + ": a failed call changed the context").c_str());
        }
    }

    void create()
    {
        desc_ = sequence_desc(in_, rec_.table());
        char text[256];
        const bx_result r = bx_context_create(&desc_, &ctx_, text, sizeof text);
        BXF_CHECK(one_of(r, {BX_OK, BX_ERROR_OUT_OF_MEMORY, BX_ERROR_UNSUPPORTED}), text);
        if (r != BX_OK) ctx_ = nullptr;
        live_.clear();
        updated_ = profiling_ = false;
    }

    void destroy()
    {
        bx_context_destroy(ctx_);
        ctx_ = nullptr;
        live_.clear();
        if (own_objects_) BXF_CHECK(rec_.live_objects() == own_objects_, "bx_context_destroy left objects alive");
    }

    void model_update_consumed()
    {
        updated_ = true;
        live_.erase(std::remove_if(live_.begin(), live_.end(), [](const Live& l) { return l.dynamic; }), live_.end());
    }

    void step(uint8_t op)
    {
        const Snapshot before = snapshot();
        int command_storage = 0;
        void* cmd = in_.ConsumeIntegral<uint8_t>() == 0 ? nullptr : &command_storage;
        switch (op % 18) {
        case 0:
        case 1: {  // instance create: a valid one (static or dynamic, anywhere near) or a fuzzed one
            bx_instance_desc d = op % 18 == 0 ? mesh_.instance(pick_float(in_, 50.0f)) : bxfuzz::fuzz_instance_desc(in_, mesh_);
            if (op % 18 == 0) {
                if (in_.ConsumeBool()) d.flags = BX_INSTANCE_DYNAMIC;
                if (!std::isfinite(d.transform[3])) d = mesh_.instance();
            }
            bx_instance_id id = BX_INVALID_INSTANCE;
            const bx_result r = bx_instance_create(ctx_, &d, &id);
            result("bx_instance_create", r, {BX_ERROR_INVALID_ARGUMENT, BX_ERROR_CAPACITY, BX_ERROR_OUT_OF_MEMORY}, before);
            if (r == BX_OK) {
                BXF_CHECK(id != BX_INVALID_INSTANCE, "BX_OK with the invalid id");
                for (const Live& l : live_) BXF_CHECK(l.id != id, "an id returned twice");
                live_.push_back({id, d.flags == BX_INSTANCE_DYNAMIC});
            }
            break;
        }
        case 2: {  // instance destroy: a live id, a dead one or any
            bx_instance_id id = in_.ConsumeIntegral<uint32_t>();
            if (!live_.empty() && in_.ConsumeBool()) id = live_[in_.ConsumeIntegralInRange<size_t>(0, live_.size() - 1)].id;
            auto it = std::find_if(live_.begin(), live_.end(), [&](const Live& l) { return l.id == id; });
            const bx_result r = bx_instance_destroy(ctx_, id);
            result("bx_instance_destroy", r, {BX_ERROR_UNKNOWN_ID}, before,
                   ctx_ ? (it != live_.end() ? BX_OK : BX_ERROR_UNKNOWN_ID) : BX_ERROR_NULL_POINTER);
            if (r == BX_OK) live_.erase(it);
            break;
        }
        case 3:
        case 4: {
            const bx_result r = bx_update(ctx_, cmd);
            result("bx_update", r, {BX_ERROR_NULL_POINTER}, before,
                   !ctx_ || !cmd ? BX_ERROR_NULL_POINTER : -1);
            if (r == BX_OK) model_update_consumed();
            break;
        }
        case 5: {
            const uint32_t mask = in_.ConsumeBool() ? pick_u32(in_, 1u << desc_.cascade_count)
                                                    : bx_time_slice_dynamic(ctx_, in_.ConsumeIntegral<uint64_t>());
            const bx_result r = bx_update_cascades(ctx_, cmd, mask);
            const bool bad_mask = mask == 0 || mask >= (1u << desc_.cascade_count);
            result("bx_update_cascades", r, {BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT},
                   before, !ctx_ || !cmd ? BX_ERROR_NULL_POINTER : bad_mask ? BX_ERROR_INVALID_ARGUMENT : -1);
            if (r == BX_OK) model_update_consumed();
            break;
        }
        case 6: {
            float center[3];
            for (float& c : center) c = in_.ConsumeBool() ? pick_float(in_, 1e4f) : in_.ConsumeFloatingPointInRange(-200.0f, 200.0f);
            const bool null = in_.ConsumeIntegral<uint8_t>() == 0;
            const bx_result r = bx_set_center(ctx_, null ? nullptr : center);
            result("bx_set_center", r, {BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT}, before,
                   !ctx_ || null ? BX_ERROR_NULL_POINTER : -1);
            break;
        }
        case 7: {
            bx_trace_desc d;
            std::memset(&d, 0, sizeof d);
            d.command_list = cmd;
            const uint8_t how = in_.ConsumeIntegral<uint8_t>();
            d.rays = how & 1 ? 0 : rays_;
            d.hits = how & 2 ? 0 : hits_;
            d.scratch = how & 4 ? scratch_ : 0;
            d.ray_count = how & 8 ? (in_.ConsumeBool() ? 0u : 0xFFFFFFFFu) : in_.ConsumeIntegralInRange<uint32_t>(1, kRays);
            d.cascade_first = pick_u32(in_, desc_.cascade_count - 1);
            d.cascade_last = in_.ConsumeBool() ? desc_.cascade_count - 1 : pick_u32(in_, desc_.cascade_count - 1);
            d.max_iterations = how & 16 ? pick_u32(in_, 512) : 512;
            const bool null = how == 0xFF;
            const bx_result r = bx_trace(ctx_, null ? nullptr : &d);
            const bool bad = !d.rays || !d.hits || d.ray_count == 0 || d.ray_count > kRays || d.max_iterations == 0 ||
                             d.cascade_first > d.cascade_last || d.cascade_last >= desc_.cascade_count || !updated_;
            result("bx_trace", r, {BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT}, before,
                   !ctx_ || null || !cmd ? BX_ERROR_NULL_POINTER : bad ? BX_ERROR_INVALID_ARGUMENT : BX_OK);
            break;
        }
        case 8: {
            bx_update_stats stats;
            const bool null = in_.ConsumeIntegral<uint8_t>() == 0;
            const bx_result r = bx_read_stats(ctx_, null ? nullptr : &stats);
            result("bx_read_stats", r, {BX_ERROR_NULL_POINTER}, before, !ctx_ || null ? BX_ERROR_NULL_POINTER : BX_OK);
            break;
        }
        case 9: {
            static std::vector<uint32_t> voxels(BX_CASCADE_VOXELS);
            const uint32_t index = pick_u32(in_, desc_.cascade_count);
            const bool null = in_.ConsumeIntegral<uint8_t>() == 0;
            const bx_result r = bx_read_voxel_map(ctx_, index, null ? nullptr : voxels.data());
            result("bx_read_voxel_map", r, {BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT}, before,
                   !ctx_ || null ? BX_ERROR_NULL_POINTER
                                 : index >= desc_.cascade_count || !updated_ ? BX_ERROR_INVALID_ARGUMENT : BX_OK);
            break;
        }
        case 10: {
            const uint64_t need = bx_atlas_bytes(ctx_);
            const uint64_t size = in_.ConsumeBool() ? need : pick_u64(in_, need);
            std::vector<uint8_t> texels(size_t(std::min<uint64_t>(size, need)) + 1);
            const bool null = in_.ConsumeIntegral<uint8_t>() == 0;
            const bx_result r = bx_read_atlas(ctx_, null ? nullptr : texels.data(), size);
            result("bx_read_atlas", r, {BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT}, before,
                   !ctx_ || null ? BX_ERROR_NULL_POINTER : size < need ? BX_ERROR_INVALID_ARGUMENT : BX_OK);
            break;
        }
        case 11: {
            const uint64_t need = uint64_t(desc_.atlas_brick_capacity) * 8;
            const uint64_t size = in_.ConsumeBool() ? need : pick_u64(in_, need);
            std::vector<uint32_t> boxes(size_t(std::min<uint64_t>(size, need) / 4) + 1);
            const bool null = in_.ConsumeIntegral<uint8_t>() == 0;
            const bx_result r = bx_read_brick_aabbs(ctx_, null ? nullptr : boxes.data(), size);
            result("bx_read_brick_aabbs", r, {BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT}, before,
                   !ctx_ || null ? BX_ERROR_NULL_POINTER : size < need ? BX_ERROR_INVALID_ARGUMENT : BX_OK);
            break;
        }
        case 12: {
            const uint32_t first = pick_u32(in_, 62), count = pick_u32(in_, 64);
            const bx_result r = bx_profile_begin(ctx_, first, count);
            const bool bad = profiling_ || count < 2 || first > 64 || count > 64 - first;
            const bool timestamps = rec_.caps().timestamps != 0;
            result("bx_profile_begin", r, {BX_ERROR_UNSUPPORTED, BX_ERROR_INVALID_ARGUMENT}, before,
                   !ctx_ ? BX_ERROR_NULL_POINTER
                         : !timestamps ? BX_ERROR_UNSUPPORTED : bad ? BX_ERROR_INVALID_ARGUMENT : BX_OK);
            if (r == BX_OK) profiling_ = true;
            break;
        }
        case 13: {
            bx_profile profile;
            const bool null = in_.ConsumeIntegral<uint8_t>() == 0;
            const bx_result r = bx_profile_end(ctx_, null ? nullptr : &profile);
            result("bx_profile_end", r, {BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT}, before,
                   !ctx_ || null ? BX_ERROR_NULL_POINTER : !profiling_ ? BX_ERROR_INVALID_ARGUMENT : BX_OK);
            if (r == BX_OK) {
                profiling_ = false;
                for (double ms : profile.pass_ms) BXF_CHECK(std::isfinite(ms) && ms >= 0.0, "a pass time");
                BXF_CHECK(std::isfinite(profile.total_ms) && profile.total_ms >= 0.0, "the total time");
            }
            break;
        }
        case 14: {  // queries
            bx_trace_resources tr;
            bx_result r = bx_get_trace_resources(ctx_, in_.ConsumeBool() ? &tr : nullptr);
            BXF_CHECK(one_of(r, {BX_OK, BX_ERROR_NULL_POINTER}), bx_result_name(r));
            bx_cascade_info info;
            const uint32_t index = pick_u32(in_, desc_.cascade_count);
            r = bx_get_cascade_info(ctx_, index, in_.ConsumeBool() ? &info : nullptr);
            BXF_CHECK(one_of(r, {BX_OK, BX_ERROR_NULL_POINTER, BX_ERROR_INVALID_ARGUMENT}), bx_result_name(r));
            if (r == BX_OK) BXF_CHECK(index < desc_.cascade_count, "the info of a cascade that does not exist");
            (void)bx_field_bytes(ctx_, in_.ConsumeIntegral<uint32_t>());
            (void)bx_trace_scratch_bytes(ctx_, in_.ConsumeIntegral<uint32_t>());
            const uint64_t frame = in_.ConsumeIntegral<uint64_t>();
            const uint32_t slice = bx_time_slice_alternating(frame, pick_u32(in_, BX_MAX_CASCADES));
            (void)slice;
            const uint32_t dyn = bx_time_slice_dynamic(ctx_, frame);
            if (ctx_) BXF_CHECK(dyn != 0 && dyn < (1u << desc_.cascade_count), "bx_time_slice_dynamic's mask");
            BXF_CHECK(snapshot() == before, "a query changed the context");
            break;
        }
        case 15: {  // the context destroyed, and (mostly) created again
            destroy();
            if (in_.ConsumeIntegral<uint8_t>() != 0) create();
            break;
        }
        case 16: {  // several instances created in one call, valid or fuzzed: all or none
            const uint32_t count = in_.ConsumeIntegralInRange<uint32_t>(0, 4);
            std::vector<bx_instance_desc> descs;
            for (uint32_t i = 0; i < count; ++i)
                descs.push_back(in_.ConsumeBool() ? mesh_.instance(pick_float(in_, 50.0f)) : bxfuzz::fuzz_instance_desc(in_, mesh_));
            for (bx_instance_desc& d : descs)
                if (!std::isfinite(d.transform[3])) d = mesh_.instance();
            std::vector<bx_instance_id> ids(count, BX_INVALID_INSTANCE);
            const bx_result r = bx_instance_create_many(ctx_, count, count ? descs.data() : nullptr, count ? ids.data() : nullptr);
            result("bx_instance_create_many", r, {BX_ERROR_INVALID_ARGUMENT, BX_ERROR_CAPACITY, BX_ERROR_OUT_OF_MEMORY},
                   before);
            if (r == BX_OK)
                for (uint32_t i = 0; i < count; ++i) {
                    BXF_CHECK(ids[i] != BX_INVALID_INSTANCE && (i == 0 || ids[i] > ids[i - 1]), "ids of create_many");
                    for (const Live& l : live_) BXF_CHECK(l.id != ids[i], "an id returned twice");
                    live_.push_back({ids[i], descs[i].flags == BX_INSTANCE_DYNAMIC});
                }
            break;
        }
        case 17: {  // several instances destroyed in one call: live ids, dead ones, repeats
            const uint32_t count = in_.ConsumeIntegralInRange<uint32_t>(0, 4);
            std::vector<bx_instance_id> ids;
            for (uint32_t i = 0; i < count; ++i)
                ids.push_back(!live_.empty() && in_.ConsumeBool()
                                  ? live_[in_.ConsumeIntegralInRange<size_t>(0, live_.size() - 1)].id
                                  : in_.ConsumeIntegral<uint32_t>());
            const bx_result r = bx_instance_destroy_many(ctx_, count, count ? ids.data() : nullptr);
            result("bx_instance_destroy_many", r, {BX_ERROR_UNKNOWN_ID, BX_ERROR_INVALID_ARGUMENT}, before);
            if (r == BX_OK)
                for (bx_instance_id id : ids) {
                    auto it = std::find_if(live_.begin(), live_.end(), [&](const Live& l) { return l.id == id; });
                    BXF_CHECK(it != live_.end(), "bx_instance_destroy_many destroyed an id that was not live");
                    if (it != live_.end()) live_.erase(it);
                }
            break;
        }
        }
    }

    struct Live {
        bx_instance_id id;
        bool dynamic;
    };

    FuzzedDataProvider& in_;
    bxtest::RecordingBackend rec_;
    bxfuzz::CubeMesh mesh_;
    bx_resource rays_ = 0, hits_ = 0, scratch_ = 0;
    size_t own_objects_ = 0;
    bx_context_desc desc_{};
    bx_context* ctx_ = nullptr;
    std::vector<Live> live_;
    bool updated_ = false, profiling_ = false;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    FuzzedDataProvider in(data, size);
    Sequence sequence(in);
    sequence.run();
    return 0;
}
