// trace.cpp - bx_trace (records the trace pass) and the accessors a user's own tracing shader needs.
#include <cstring>

#include "context_internal.h"

extern "C" bx_result bx_get_trace_resources(const bx_context* ctx, bx_trace_resources* out)
{
    if (!ctx || !out) return BX_ERROR_NULL_POINTER;
    memset(out, 0, sizeof *out);
    out->cascades = ctx->cascade_infos.handle;
    out->voxel_map = ctx->voxel_map.handle;
    out->brick_aabbs = ctx->brick_aabbs.handle;
    out->tree = ctx->tree.handle;
    out->atlas = ctx->atlas;
    memcpy(out->atlas_bricks, ctx->atlas_bricks, sizeof out->atlas_bricks);
    out->cascade_count = ctx->desc.cascade_count;
    return BX_OK;
}

extern "C" bx_result bx_get_cascade_info(const bx_context* ctx, uint32_t index, bx_cascade_info* out)
{
    if (!ctx || !out) return BX_ERROR_NULL_POINTER;
    if (index >= ctx->desc.cascade_count) return BX_ERROR_INVALID_ARGUMENT;
    const bx_cascade_state& cs = ctx->cascades[index];
    memset(out, 0, sizeof *out);
    out->grid_min.x = cs.grid_min[0];
    out->grid_min.y = cs.grid_min[1];
    out->grid_min.z = cs.grid_min[2];
    out->voxel_size = cs.desc.voxel_size;
    out->voxel_map_offset = index * BX_CASCADE_VOXELS;
    out->tree_offset = index * BX_TREE_NODES;
    out->flags = BX_CASCADE_INFO_VALID;
    out->voxel_offset.x = cs.voxel_offset[0];
    out->voxel_offset.y = cs.voxel_offset[1];
    out->voxel_offset.z = cs.voxel_offset[2];
    out->frame_min.x = (float)cs.frame_min[0];
    out->frame_min.y = (float)cs.frame_min[1];
    out->frame_min.z = (float)cs.frame_min[2];
    out->grid_origin.x = (int32_t)cs.origin[0];
    out->grid_origin.y = (int32_t)cs.origin[1];
    out->grid_origin.z = (int32_t)cs.origin[2];
    return BX_OK;
}

extern "C" bx_result bx_trace(bx_context* ctx, const bx_trace_desc* d)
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
    if ((uint64_t)d->ray_count * sizeof(bx_hit) > ctx->caps.max_storage_buffer_bytes)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "ray_count %u exceeds the device's storage buffer range",
                       d->ray_count);
    if (!ctx->gpu_initialised)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "bx_update must be recorded before the first bx_trace");
    bx_trace_constants pc;
    memset(&pc, 0, sizeof pc);
    pc.ray_count = d->ray_count;
    pc.cascade_first = d->cascade_first;
    pc.cascade_last = d->cascade_last;
    pc.atlas_bricks.x = ctx->atlas_bricks[0];
    pc.atlas_bricks.y = ctx->atlas_bricks[1];
    pc.atlas_bricks.z = ctx->atlas_bricks[2];
    pc.max_iterations = d->max_iterations;
    uint32_t groups[3];
    bx_groups_2d(ctx, d->ray_count, BX_GROUP_1D, groups);
    pc.groups_x = groups[0];
    bx_binding b[] = {bx_bind(ctx->cascade_infos), bx_bind(ctx->voxel_map), bx_bind(ctx->brick_aabbs),
                      bx_bind(ctx->tree),          bx_bind_resource(ctx->atlas), bx_bind_resource(d->rays),
                      bx_bind_resource(d->hits)};
    b[5].size = (uint64_t)d->ray_count * sizeof(bx_ray);
    b[6].size = (uint64_t)d->ray_count * sizeof(bx_hit);
    bx_result r = bx_profile_recording_start(ctx, d->command_list);
    if (r != BX_OK) return r;
    r = bx_record_dispatch(ctx, d->command_list, BX_PASS_TRACE, b, 7, &pc, groups);
    return r == BX_OK ? bx_ok(ctx) : r;
}
