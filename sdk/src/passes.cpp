// passes.cpp - the table of GPU passes: embedded SPIR-V (built from shaders_hlsl/), binding layouts (type,
// D3D12 register, structure stride; checked against each module's reflected bindings by
// tests/pass_bindings_test.cpp) and push constant sizes; and the helpers that record dispatches within the
// device's limits.
#include <cassert>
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
BX_DECLARE_SPIRV(emit_heavy)
BX_DECLARE_SPIRV(brick_aabb)
BX_DECLARE_SPIRV(tree_bottom)
BX_DECLARE_SPIRV(tree_top)
BX_DECLARE_SPIRV(trace)
BX_DECLARE_SPIRV(invalidate)
BX_DECLARE_SPIRV(gate)
BX_DECLARE_SPIRV(trace_args)

namespace {
constexpr uint32_t CASCADE_PC = sizeof(bx_cascade_constants);

// One binding as the .hlsl file declares it: its type and, for a structured buffer, the bytes of its element
// type (the C twin of the HLSL struct, or 4 per 32-bit scalar of a vector). The register is not written here:
// each class (t, u, b) is numbered 0, 1, ... in binding order, as the .hlsl files declare them.
struct BindingDecl {
    bx_binding_type type;
    uint32_t stride;
};
constexpr BindingDecl srv(uint32_t stride) { return {BX_BINDING_BUFFER_SRV, stride}; }  // StructuredBuffer<T>
constexpr BindingDecl uav(uint32_t stride) { return {BX_BINDING_BUFFER_UAV, stride}; }  // RWStructuredBuffer<T>
constexpr BindingDecl RAW_SRV = {BX_BINDING_BUFFER_SRV, 0};   // ByteAddressBuffer
constexpr BindingDecl TEX_SRV = {BX_BINDING_TEXTURE_SRV, 0};  // Texture3D<float>
constexpr BindingDecl TEX_UAV = {BX_BINDING_TEXTURE_UAV, 0};  // RWTexture3D<float>
constexpr uint32_t U1 = 4, U2 = 8, F4 = 16;                   // uint, uint2, float4
constexpr uint32_t ENTRY = sizeof(bx_build_entry);

template <typename... T> constexpr uint32_t bx_count(T...) { return (uint32_t)sizeof...(T); }

// One entry per pass, in bx_pass order: its name, the SPIR-V module it runs, its push constant bytes and its
// bindings 0, 1, ... (the order of the core's bx_dispatch_desc.bindings), each with its register declared as
// register(tN / uN / bN, space0) in the .hlsl file. tests/pass_bindings_test.cpp checks every entry against
// the module's own reflected bindings.
#define BX_PASS(name, module, push, ...) \
    { #name, bx_spirv_##module, &bx_spirv_##module##_size, push, bx_count(__VA_ARGS__), {__VA_ARGS__} }

struct PassDecl {
    const char* name;
    const uint32_t* spirv;
    const size_t* spirv_size;
    uint32_t push_constant_bytes;
    uint32_t binding_count;
    BindingDecl bindings[BX_MAX_BINDINGS];
};

const PassDecl kPasses[] = {
    BX_PASS(init_free_list, init_free_list, CASCADE_PC, uav(U1), uav(U1)),
    BX_PASS(transform, transform, sizeof(bx_transform_constants), RAW_SRV, RAW_SRV, uav(F4), uav(U1), srv(U1)),
    BX_PASS(voxelize_count, voxelize_count, CASCADE_PC, srv(F4), srv(U1), uav(U1), srv(U1), uav(U1), uav(U1), uav(U1)),
    BX_PASS(allocate, allocate, CASCADE_PC, uav(U1), uav(U1), uav(U1), srv(U1), uav(ENTRY), uav(U1), uav(U1), uav(U1)),
    // The same module as voxelize_count, run as its phase 1 (voxelize.hlsli).
    BX_PASS(voxelize_scatter, voxelize_count, CASCADE_PC, srv(F4), srv(U1), uav(U1), srv(U1), uav(U1), uav(U1),
            uav(U1)),
    BX_PASS(build_args, build_args, CASCADE_PC, uav(U1), uav(U1)),
    BX_PASS(emit_light, emit_light, CASCADE_PC, srv(ENTRY), srv(U1), srv(F4), srv(U1), TEX_UAV, srv(U1), uav(U1)),
    BX_PASS(emit_heavy, emit_heavy, CASCADE_PC, srv(ENTRY), srv(U1), srv(F4), srv(U1), TEX_UAV, srv(U1), srv(U1),
            uav(U1)),
    BX_PASS(brick_aabb, brick_aabb, CASCADE_PC, srv(ENTRY), srv(U1), uav(U2), uav(U1), uav(U1), uav(U1), uav(U1),
            uav(U1)),
    BX_PASS(tree_bottom, tree_bottom, CASCADE_PC, srv(U1), srv(U2), uav(U2), srv(U1)),
    BX_PASS(tree_top, tree_top, CASCADE_PC, uav(U2)),
    // Bindings 0..4 are brixel_trace.hlsli's field resources (t0..t4), then the trace pass's own.
    BX_PASS(trace, trace, sizeof(bx_trace_constants), srv(sizeof(bx_cascade_info)), srv(U1), srv(U2), srv(U2),
            TEX_SRV, srv(sizeof(bx_ray)), uav(sizeof(bx_hit)), uav(U1), uav(sizeof(bx_trace_state)), srv(U1),
            uav(U1)),
    BX_PASS(invalidate, invalidate, sizeof(bx_invalidate_constants), uav(U1), uav(U1), uav(U1)),
    BX_PASS(gate, gate, sizeof(bx_gate_constants), srv(U1), uav(U1)),
    BX_PASS(trace_args, trace_args, sizeof(bx_trace_args_constants), uav(U1)),
};
static_assert(sizeof(kPasses) / sizeof(kPasses[0]) == BX_PASS_COUNT, "one entry per bx_pass");
// Every pass's constants fit the push constant range every backend guarantees.
static_assert(sizeof(bx_transform_constants) <= BX_MAX_PUSH_CONSTANT_BYTES && CASCADE_PC <= BX_MAX_PUSH_CONSTANT_BYTES &&
                  sizeof(bx_trace_constants) <= BX_MAX_PUSH_CONSTANT_BYTES &&
                  sizeof(bx_invalidate_constants) <= BX_MAX_PUSH_CONSTANT_BYTES &&
                  sizeof(bx_gate_constants) <= BX_MAX_PUSH_CONSTANT_BYTES &&
                  sizeof(bx_trace_args_constants) <= BX_MAX_PUSH_CONSTANT_BYTES,
              "push constants over BX_MAX_PUSH_CONSTANT_BYTES");
static_assert(BX_COUNTER_SPLIT_LEVEL == BX_COUNTER_PENDING_BOX + 6u * BX_MAX_CASCADES, "a pending box per cascade");
static_assert(BX_COUNTER_COUNT == BX_COUNTER_TRIANGLES_DEFERRED + 1u, "the snapshots copy every counter");
static_assert(sizeof(bx_build_entry) == 16, "bx_build_entry is four uints on the GPU");
// Registers are numbered per class from 0, so each stays below BX_MAX_BINDINGS, and the classes' Vulkan ranges
// of the register mapping do not overlap.
static_assert(BX_MAX_BINDINGS <= BX_MAX_REGISTERS &&
                  BX_SPIRV_BINDING_SHIFT_U - BX_SPIRV_BINDING_SHIFT_T >= BX_MAX_REGISTERS &&
                  BX_SPIRV_BINDING_SHIFT_B - BX_SPIRV_BINDING_SHIFT_U >= BX_MAX_REGISTERS,
              "register mapping ranges overlap");
}  // namespace

const bx_pass_info& bx_get_pass_info(bx_pass pass)
{
    // Thread-safe: function-local statics are initialised once; the table is never written afterwards.
    static const struct Table {
        bx_pass_info passes[BX_PASS_COUNT];
        Table()
        {
            for (uint32_t i = 0; i < BX_PASS_COUNT; ++i) {
                const PassDecl& d = kPasses[i];
                bx_pass_info& p = passes[i];
                p.name = d.name;
                p.spirv = d.spirv;
                p.spirv_size = *d.spirv_size;
                p.binding_count = d.binding_count;
                uint32_t next[3] = {0, 0, 0};  // the next register of class t, u, b
                for (uint32_t b = 0; b < d.binding_count; ++b) {
                    const char c = bx_binding_register_class(d.bindings[b].type);
                    uint32_t& reg = next[c == 't' ? 0 : c == 'u' ? 1 : 2];
                    p.bindings[b] = {d.bindings[b].type, reg++, d.bindings[b].stride};
                }
                p.push_constant_bytes = d.push_constant_bytes;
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
    // An internal bug, not a user error: asserted in debug builds, still refused in release ones.
    assert(count == info.binding_count);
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
