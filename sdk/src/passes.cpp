// passes.cpp - the table of GPU passes: embedded SPIR-V (built from shaders_hlsl/), binding layouts
// (must match the [[vk::binding]] declarations of each .hlsl file) and push constant sizes; and the
// helpers that record dispatches within the device's limits.
#include <cstring>

#include "context_internal.h"

#define BX_DECLARE_SPIRV(name)               \
    extern "C" const uint32_t bx_spirv_##name[]; \
    extern "C" const size_t bx_spirv_##name##_size;
BX_DECLARE_SPIRV(init_free_list)
BX_DECLARE_SPIRV(transform)
BX_DECLARE_SPIRV(voxelize_count)
BX_DECLARE_SPIRV(allocate)
BX_DECLARE_SPIRV(build_args)
BX_DECLARE_SPIRV(emit_light)
BX_DECLARE_SPIRV(emit_sdf)
BX_DECLARE_SPIRV(brick_aabb)
BX_DECLARE_SPIRV(tree_bottom)
BX_DECLARE_SPIRV(tree_top)
BX_DECLARE_SPIRV(trace)
BX_DECLARE_SPIRV(invalidate)
BX_DECLARE_SPIRV(gate)
BX_DECLARE_SPIRV(trace_args)

namespace {
constexpr bx_binding_type SB = BX_BINDING_STORAGE_BUFFER;
constexpr bx_binding_type SI = BX_BINDING_STORAGE_IMAGE;
constexpr bx_binding_type TX = BX_BINDING_SAMPLED_IMAGE;
constexpr uint32_t CASCADE_PC = sizeof(bx_cascade_constants);

#define BX_PASS(name, push, ...) \
    { #name, bx_spirv_##name, 0, 0, {__VA_ARGS__}, push }

const bx_pass_info kPasses[BX_PASS_COUNT] = {
    BX_PASS(init_free_list, CASCADE_PC, SB, SB),
    BX_PASS(transform, sizeof(bx_transform_constants), SB, SB, SB, SB),
    BX_PASS(voxelize_count, CASCADE_PC, SB, SB, SB, SB, SB, SB, SB),
    BX_PASS(allocate, CASCADE_PC, SB, SB, SB, SB, SB, SB, SB, SB),
    // Same module as voxelize_count (phase 1, see voxelize.hlsli).
    {"voxelize_scatter", bx_spirv_voxelize_count, 0, 0, {SB, SB, SB, SB, SB, SB, SB}, CASCADE_PC},
    BX_PASS(build_args, CASCADE_PC, SB, SB),
    BX_PASS(emit_light, CASCADE_PC, SB, SB, SB, SB, SI, SB, SB),
    BX_PASS(emit_sdf, CASCADE_PC, SB, SB, SB, SB, SI, SB, SB, SB),
    BX_PASS(brick_aabb, CASCADE_PC, SB, SB, SB, SB, SB, SB),
    BX_PASS(tree_bottom, CASCADE_PC, SB, SB, SB),
    BX_PASS(tree_top, CASCADE_PC, SB),
    BX_PASS(trace, sizeof(bx_trace_constants), SB, SB, SB, SB, TX, SB, SB, SB, SB, SB, SB),
    BX_PASS(invalidate, sizeof(bx_invalidate_constants), SB, SB, SB),
    BX_PASS(gate, sizeof(bx_gate_constants), SB, SB),
    BX_PASS(trace_args, sizeof(bx_trace_args_constants), SB),
};

const size_t* const kSizes[BX_PASS_COUNT] = {
    &bx_spirv_init_free_list_size, &bx_spirv_transform_size, &bx_spirv_voxelize_count_size,
    &bx_spirv_allocate_size,       &bx_spirv_voxelize_count_size, &bx_spirv_build_args_size,
    &bx_spirv_emit_light_size,     &bx_spirv_emit_sdf_size,   &bx_spirv_brick_aabb_size,
    &bx_spirv_tree_bottom_size,    &bx_spirv_tree_top_size,   &bx_spirv_trace_size,
    &bx_spirv_invalidate_size,     &bx_spirv_gate_size,       &bx_spirv_trace_args_size,
};

// Bindings per pass (the lists above are zero-padded to BX_MAX_BINDINGS, so the count is kept here).
const uint32_t kBindingCounts[BX_PASS_COUNT] = {2, 4, 7, 8, 7, 2, 7, 8, 6, 3, 1, 11, 3, 2, 1};
}  // namespace

const bx_pass_info& bx_get_pass_info(bx_pass pass)
{
    static_assert(sizeof(kBindingCounts) / sizeof(kBindingCounts[0]) == BX_PASS_COUNT, "one count per pass");
    // Thread-safe: function-local statics are initialised once; the table is never written afterwards.
    static const struct Table {
        bx_pass_info passes[BX_PASS_COUNT];
        Table()
        {
            for (uint32_t i = 0; i < BX_PASS_COUNT; ++i) {
                passes[i] = kPasses[i];
                passes[i].spirv_size = *kSizes[i];
                passes[i].binding_count = kBindingCounts[i];
            }
        }
    } table;
    return table.passes[pass];
}

extern "C" const uint32_t* bx_pass_spirv(bx_pass pass, size_t* out_size_bytes)
{
    if ((unsigned)pass >= BX_PASS_COUNT) {
        if (out_size_bytes) *out_size_bytes = 0;
        return nullptr;
    }
    const bx_pass_info& p = bx_get_pass_info(pass);
    if (out_size_bytes) *out_size_bytes = p.spirv_size;
    return p.spirv;
}

extern "C" const char* bx_pass_name(bx_pass pass)
{
    if ((unsigned)pass >= BX_PASS_COUNT) return "unknown";
    return bx_get_pass_info(pass).name;
}

void bx_groups_2d(const bx_context* ctx, uint64_t threads, uint32_t group_size, uint32_t out_groups[3])
{
    uint64_t groups = (threads + group_size - 1) / group_size;
    uint64_t limit = ctx->caps.max_group_count;
    uint64_t x = groups < limit ? groups : limit;
    uint64_t y = x == 0 ? 0 : (groups + x - 1) / x;
    out_groups[0] = (uint32_t)x;
    out_groups[1] = (uint32_t)(x == 0 ? 0 : y);
    out_groups[2] = x == 0 ? 0 : 1;
}

static bx_result record(bx_context* ctx, void* cmd, bx_pass pass, const bx_binding* bindings, uint32_t count,
                        const void* push, const uint32_t* groups, bx_resource args, uint64_t args_offset)
{
    const bx_pass_info& info = bx_get_pass_info(pass);
    if (count != info.binding_count)
        return bx_fail(ctx, BX_ERROR_BACKEND, "internal: pass %s given %u bindings, expects %u", info.name, count,
                       info.binding_count);
    bx_dispatch_desc d;
    memset(&d, 0, sizeof d);
    d.pipeline = ctx->pipelines[pass];
    d.binding_count = count;
    for (uint32_t i = 0; i < count; ++i) d.bindings[i] = bindings[i];
    d.push_constants = push;
    if (groups) {
        d.groups[0] = groups[0];
        d.groups[1] = groups[1];
        d.groups[2] = groups[2];
    }
    d.indirect_buffer = args;
    d.indirect_offset = args_offset;
    bx_result r = ctx->backend.cmd_dispatch(ctx->backend.user, cmd, &d);
    if (r != BX_OK) return bx_fail(ctx, r, "backend failed to record pass %s", info.name);
    return bx_profile_dispatch_end(ctx, cmd, pass);
}

bx_result bx_record_dispatch(bx_context* ctx, void* cmd, bx_pass pass, const bx_binding* bindings,
                             uint32_t binding_count, const void* push, const uint32_t groups[3])
{
    if (groups[0] == 0 || groups[1] == 0 || groups[2] == 0) return BX_OK;  // nothing to do
    return record(ctx, cmd, pass, bindings, binding_count, push, groups, 0, 0);
}

bx_result bx_record_indirect(bx_context* ctx, void* cmd, bx_pass pass, const bx_binding* bindings,
                             uint32_t binding_count, const void* push, bx_resource args, uint64_t args_offset)
{
    return record(ctx, cmd, pass, bindings, binding_count, push, nullptr, args, args_offset);
}
