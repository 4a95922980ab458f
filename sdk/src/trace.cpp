// trace.cpp - bx_trace (records the trace pass) and the accessors a user's own tracing shader needs.
#include <cstring>

#include "context_internal.h"

namespace {
bx_result bx_get_trace_resources_body(const bx_context* ctx, bx_trace_resources* out)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out_resources is NULL");
    memset(out, 0, sizeof *out);
    out->cascades = ctx->cascade_infos.handle;
    out->voxel_map = ctx->voxel_map.handle;
    out->brick_aabbs = ctx->brick_aabbs.handle;
    out->tree = ctx->tree.handle;
    out->atlas = ctx->atlas;
    memcpy(out->atlas_bricks, ctx->atlas_bricks, sizeof out->atlas_bricks);
    out->cascade_count = ctx->desc.cascade_count;
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_get_trace_resources(const bx_context* ctx, bx_trace_resources* out)
{
    return bx_guard(ctx, [&] { return bx_get_trace_resources_body(ctx, out); });
}

namespace {
bx_result bx_get_cascade_info_body(const bx_context* ctx, uint32_t index, bx_cascade_info* out)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out_info is NULL");
    if (index >= ctx->desc.cascade_count)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "cascade %u does not exist (cascade_count %u)", index,
                       ctx->desc.cascade_count);
    *out = bx_cascade_info_of(ctx->cascades[index], index);
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_get_cascade_info(const bx_context* ctx, uint32_t index, bx_cascade_info* out)
{
    return bx_guard(ctx, [&] { return bx_get_cascade_info_body(ctx, index, out); });
}

namespace {
// Where the parts of a wavefront trace's scratch buffer start (bytes), each at the storage buffer offset
// alignment: the header (BX_TRACE_HEADER_WORDS uints), ray_count bx_trace_state, then the two queues of
// ray_count ray indices.
struct ScratchLayout {
    uint64_t states = 0, queues[2] = {0, 0}, total = 0;
    ScratchLayout(const bx_context* ctx, uint32_t ray_count)
    {
        uint64_t align = ctx->caps.storage_buffer_offset_alignment;
        auto up = [align](uint64_t x) { return (x + align - 1) / align * align; };
        states = up(BX_TRACE_HEADER_WORDS * 4ull);
        queues[0] = up(states + (uint64_t)ray_count * sizeof(bx_trace_state));
        queues[1] = up(queues[0] + (uint64_t)ray_count * 4ull);
        total = queues[1] + (uint64_t)ray_count * 4ull;
    }
};
}  // namespace

extern "C" uint64_t bx_trace_scratch_bytes(const bx_context* ctx, uint32_t ray_count)
{
    if (!ctx || ray_count == 0) return 0;
    return ScratchLayout(ctx, ray_count).total;
}

namespace {
bx_result bx_trace_body(bx_context* ctx, const bx_trace_desc* d)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!d) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "desc is NULL");
    if (!d->command_list) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "desc->command_list is NULL");
    if (!d->rays || !d->hits) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "rays and hits buffers are required");
    if (d->ray_count == 0) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "ray_count is 0");
    if (d->max_iterations == 0) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "max_iterations is 0");
    if (d->cascade_first > d->cascade_last || d->cascade_last >= ctx->desc.cascade_count)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "cascade range %u..%u is not within 0..%u", d->cascade_first,
                       d->cascade_last, ctx->desc.cascade_count - 1);
    if ((uint64_t)d->ray_count * sizeof(bx_hit) > ctx->caps.max_storage_buffer_bytes ||
        (d->scratch && (uint64_t)d->ray_count * sizeof(bx_trace_state) > ctx->caps.max_storage_buffer_bytes))
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "ray_count %u exceeds the device's storage buffer range",
                       d->ray_count);
    if (!ctx->gpu_initialised)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "bx_update must be recorded before the first bx_trace");
    bx_result checked = bx_check_buffer_range(ctx, d->rays, 0, (uint64_t)d->ray_count * sizeof(bx_ray), "rays");
    if (checked == BX_OK)
        checked = bx_check_buffer_range(ctx, d->hits, 0, (uint64_t)d->ray_count * sizeof(bx_hit), "hits");
    if (checked == BX_OK && d->scratch)
        checked = bx_check_buffer_range(ctx, d->scratch, 0, bx_trace_scratch_bytes(ctx, d->ray_count), "scratch");
    if (checked != BX_OK) return checked;
    bx_trace_constants pc;
    memset(&pc, 0, sizeof pc);
    pc.ray_count = d->ray_count;
    pc.cascade_first = d->cascade_first;
    pc.cascade_last = d->cascade_last;
    pc.atlas_bricks.x = ctx->atlas_bricks[0];
    pc.atlas_bricks.y = ctx->atlas_bricks[1];
    pc.atlas_bricks.z = ctx->atlas_bricks[2];
    pc.max_iterations = d->max_iterations;
    pc.queue_in = BX_TRACE_FIRST_PASS;
    uint32_t groups[3];
    bx_groups_2d(ctx, d->ray_count, BX_GROUP_1D, groups);
    pc.groups_x = groups[0];
    bx_binding b[] = {bx_bind(ctx->cascade_infos), bx_bind(ctx->voxel_map), bx_bind(ctx->brick_aabbs),
                      bx_bind(ctx->tree),          bx_bind_resource(ctx->atlas), bx_bind_resource(d->rays),
                      bx_bind_resource(d->hits),   bx_bind_resource(d->hits),  bx_bind_resource(d->hits),
                      bx_bind_resource(d->hits),   bx_bind_resource(d->hits)};
    b[5].size = (uint64_t)d->ray_count * sizeof(bx_ray);
    b[6].size = (uint64_t)d->ray_count * sizeof(bx_hit);
    // One pass: the scratch bindings (7..10) are the hits buffer, which the pass never reads through them.
    for (int i = 7; i <= 10; ++i) b[i].size = b[6].size;
    bx_profile_rollback rollback(ctx);
    bx_result r = bx_profile_recording_start(ctx, d->command_list);
    if (r != BX_OK) return r;
    if (!d->scratch) {
        r = bx_record_dispatch(ctx, d->command_list, BX_PASS_TRACE, b, BX_N(b), &pc, groups);
        if (r != BX_OK) return r;
        rollback.keep = true;
        return bx_ok(ctx);
    }
    // Wavefront: pass p resumes the rays queue (p - 1) % 2 holds and queues those it stops in the other.
    const ScratchLayout lay(ctx, d->ray_count);
    const uint64_t queue_bytes = (uint64_t)d->ray_count * 4ull;
    b[7] = bx_bind_resource(d->scratch);
    b[7].size = BX_TRACE_HEADER_WORDS * 4ull;
    b[8] = bx_bind_resource(d->scratch);
    b[8].offset = lay.states;
    b[8].size = (uint64_t)d->ray_count * sizeof(bx_trace_state);
    r = ctx->backend.cmd_fill_buffer(ctx->backend.user, d->command_list, d->scratch, 0, BX_TRACE_HEADER_WORDS * 4ull, 0u);
    if (r != BX_OK) return bx_fail(ctx, r, "backend failed to record the trace scratch clear");
    for (uint32_t p = 0; p < BX_TRACE_WAVEFRONT_PASSES; ++p) {
        bool last = p + 1 == BX_TRACE_WAVEFRONT_PASSES;
        uint32_t in = (p + 1) % 2, out = p % 2;  // pass 0 reads no queue (its binding is only a placeholder)
        pc.queue_in = p == 0 ? BX_TRACE_FIRST_PASS : in;
        pc.pass_trips = last ? 0u : BX_TRACE_WAVEFRONT_TRIPS;
        b[9] = bx_bind_resource(d->scratch);
        b[9].offset = lay.queues[in];
        b[9].size = queue_bytes;
        b[10] = bx_bind_resource(d->scratch);
        b[10].offset = lay.queues[out];
        b[10].size = queue_bytes;
        if (p == 0) {
            r = bx_record_dispatch(ctx, d->command_list, BX_PASS_TRACE, b, BX_N(b), &pc, groups);
        } else {
            bx_trace_args_constants ac;
            memset(&ac, 0, sizeof ac);
            ac.queue = in;
            ac.max_group_count = ctx->caps.max_group_count;
            uint32_t one[3] = {1, 1, 1};
            r = bx_record_dispatch(ctx, d->command_list, BX_PASS_TRACE_ARGS, &b[7], 1, &ac, one);
            if (r == BX_OK)
                r = bx_record_indirect(ctx, d->command_list, BX_PASS_TRACE, b, BX_N(b), &pc, d->scratch,
                                       (BX_TRACE_QUEUE_ARGS + 4ull * in) * 4ull);
        }
        if (r != BX_OK) return r;
    }
    rollback.keep = true;
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_trace(bx_context* ctx, const bx_trace_desc* d)
{
    return bx_guard(ctx, [&] { return bx_trace_body(ctx, d); });
}
