// inspect.cpp - synchronous readback of the field for tests and tools.
#include <cstring>
#include <memory>

#include "context_internal.h"

namespace {
bx_result bx_read_voxel_map_body(bx_context* ctx, uint32_t index, uint32_t* out_entries)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out_entries) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out_entries is NULL");
    if (index >= ctx->desc.cascade_count)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "cascade %u does not exist", index);
    if (!ctx->gpu_initialised) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "no update has been recorded yet");
    std::unique_ptr<uint32_t[]> slots(new uint32_t[BX_CASCADE_VOXELS]);  // the backend writes every entry
    bx_result r = ctx->backend.read_buffer(ctx->backend.user, ctx->voxel_map.handle,
                                           (uint64_t)index * BX_CASCADE_VOXELS * 4, BX_CASCADE_VOXELS * 4ull,
                                           slots.get());
    if (r != BX_OK) return bx_fail(ctx, r, "backend could not read the voxel map");
    // Storage is toroidal (brixel_shared.h); hand out logical order. A logical row of x starts at storage
    // x = off[0] and wraps once, so it is two copies.
    const uint32_t* off = ctx->cascades[index].voxel_offset;
    const uint32_t m = BX_CASCADE_RES - 1;
    const uint32_t head = BX_CASCADE_RES - off[0];  // logical x [0, head) is storage x [off[0], RES)
    for (uint32_t z = 0; z < BX_CASCADE_RES; ++z)
        for (uint32_t y = 0; y < BX_CASCADE_RES; ++y) {
            const uint32_t sy = (y + off[1]) & m, sz = (z + off[2]) & m;
            const uint32_t* row = slots.get() + BX_CASCADE_RES * (sy + BX_CASCADE_RES * sz);
            uint32_t* out = out_entries + BX_CASCADE_RES * (y + BX_CASCADE_RES * z);
            std::memcpy(out, row + off[0], head * sizeof(uint32_t));
            std::memcpy(out + head, row, off[0] * sizeof(uint32_t));
        }
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_read_voxel_map(bx_context* ctx, uint32_t index, uint32_t* out_entries)
{
    return bx_guard(ctx, [&] { return bx_read_voxel_map_body(ctx, index, out_entries); });
}

extern "C" uint64_t bx_atlas_bytes(const bx_context* ctx) { return ctx ? ctx->atlas_bytes : 0; }

namespace {
bx_result bx_read_atlas_body(bx_context* ctx, void* out_texels, uint64_t size)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out_texels) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out_texels is NULL");
    if (size < ctx->atlas_bytes)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "size %llu is less than bx_atlas_bytes (%llu)",
                       (unsigned long long)size, (unsigned long long)ctx->atlas_bytes);
    bx_result r = ctx->backend.read_image(ctx->backend.user, ctx->atlas, out_texels);
    return r == BX_OK ? bx_ok(ctx) : bx_fail(ctx, r, "backend could not read the atlas");
}
}  // namespace

extern "C" bx_result bx_read_atlas(bx_context* ctx, void* out_texels, uint64_t size)
{
    return bx_guard(ctx, [&] { return bx_read_atlas_body(ctx, out_texels, size); });
}

namespace {
bx_result bx_read_brick_aabbs_body(bx_context* ctx, uint32_t* out_boxes, uint64_t size)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out_boxes) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out_boxes is NULL");
    if (size < ctx->brick_aabbs.bytes)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "size %llu is less than %llu", (unsigned long long)size,
                       (unsigned long long)ctx->brick_aabbs.bytes);
    bx_result r = ctx->backend.read_buffer(ctx->backend.user, ctx->brick_aabbs.handle, 0, ctx->brick_aabbs.bytes,
                                           out_boxes);
    return r == BX_OK ? bx_ok(ctx) : bx_fail(ctx, r, "backend could not read the brick boxes");
}
}  // namespace

extern "C" bx_result bx_read_brick_aabbs(bx_context* ctx, uint32_t* out_boxes, uint64_t size)
{
    return bx_guard(ctx, [&] { return bx_read_brick_aabbs_body(ctx, out_boxes, size); });
}
