// instances.cpp - instance creation, moves and deletion: input validation and the persistent id table.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

#include "context_internal.h"

namespace {
// Where an instance is: its transform and world AABB.
bx_result validate_placement(bx_context* ctx, const float transform[12], const float aabb_min[3],
                             const float aabb_max[3])
{
    for (int i = 0; i < 12; ++i)
        if (!bx_finite(transform[i]))
            return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "transform[%d] is not finite", i);
    for (int i = 0; i < 3; ++i) {
        if (!bx_finite(aabb_min[i]) || !bx_finite(aabb_max[i]))
            return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "aabb component %d is not finite", i);
        if (aabb_min[i] > aabb_max[i])
            return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "aabb_min[%d] > aabb_max[%d]", i, i);
    }
    return BX_OK;
}

bx_result validate_instance(bx_context* ctx, const bx_instance_desc* d)
{
    if (d->flags != BX_INSTANCE_STATIC && d->flags != BX_INSTANCE_DYNAMIC)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "flags 0x%x: must be BX_INSTANCE_STATIC or BX_INSTANCE_DYNAMIC",
                       d->flags);
    if (!d->vertex_buffer) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "vertex_buffer is 0");
    if (!d->index_buffer) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "index_buffer is 0");
    // Read the enums as integers: a C caller may store any value, which is out of range for a C++ enum.
    uint32_t vertex_format, index_format;
    memcpy(&vertex_format, &d->vertex_format, sizeof vertex_format);
    memcpy(&index_format, &d->index_format, sizeof index_format);
    if (vertex_format != BX_VERTEX_FORMAT_FLOAT3)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "unknown vertex_format %u", vertex_format);
    if (index_format != BX_INDEX_FORMAT_UINT16 && index_format != BX_INDEX_FORMAT_UINT32)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "unknown index_format %u", index_format);
    if (d->vertex_stride < 12 || d->vertex_stride > 252 || d->vertex_stride % 4)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "vertex_stride %u: must be a multiple of 4 in 12..252",
                       d->vertex_stride);
    if (d->vertex_offset % 4 || d->index_offset % 4)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "vertex_offset and index_offset must be multiples of 4");
    if (d->vertex_count == 0) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "vertex_count is 0");
    if (d->triangle_count == 0) return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "triangle_count is 0");
    uint64_t vbytes = (uint64_t)d->vertex_count * d->vertex_stride;
    uint64_t ibytes = bx_index_range_bytes(*d);
    if (vbytes > ctx->caps.max_storage_buffer_bytes || ibytes > ctx->caps.max_storage_buffer_bytes)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "mesh larger than the device's storage buffer range");
    bx_result r = bx_check_buffer_range(ctx, d->vertex_buffer, d->vertex_offset, bx_vertex_range_bytes(*d),
                                        "vertex_buffer");
    if (r == BX_OK) r = bx_check_buffer_range(ctx, d->index_buffer, d->index_offset, ibytes, "index_buffer");
    if (r != BX_OK) return r;
    return validate_placement(ctx, d->transform, d->aabb_min, d->aabb_max);
}
}  // namespace

namespace {
bx_result bx_instance_create_body(bx_context* ctx, const bx_instance_desc* desc, bx_instance_id* out_id)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!desc || !out_id) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "%s is NULL", desc ? "out_id" : "desc");
    bx_result r = validate_instance(ctx, desc);
    if (r != BX_OK) return r;
    if (ctx->instances.size() >= ctx->desc.max_instances)
        return bx_fail(ctx, BX_ERROR_CAPACITY, "already %u live instances (max_instances)", ctx->desc.max_instances);
    if (ctx->next_id == 0xFFFFFFFFu) return bx_fail(ctx, BX_ERROR_CAPACITY, "instance ids exhausted");
    bx_reserve_invalidation(ctx, desc->flags);  // the allocations first: a failure changes nothing
    bx_instance_id id = ctx->next_id;
    ctx->instances.emplace(id, *desc);
    ++ctx->next_id;
    bx_invalidate_instance(ctx, *desc);
    *out_id = id;
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_instance_create(bx_context* ctx, const bx_instance_desc* desc, bx_instance_id* out_id)
{
    return bx_guard(ctx, [&] { return bx_instance_create_body(ctx, desc, out_id); });
}

namespace {
// Puts "what[index]: " in front of the message of a failed check of one element of an array argument.
bx_result fail_at(bx_context* ctx, bx_result code, const char* what, uint32_t index)
{
    char message[bx_context::kMessageCapacity + 1];
    const std::string& m = ctx->last_error;
    const size_t colon = m.find(": ");
    snprintf(message, sizeof message, "%s", colon == std::string::npos ? m.c_str() : m.c_str() + colon + 2);
    return bx_fail(ctx, code, "%s[%u]: %s", what, index, message);
}

bx_result bx_instance_create_many_body(bx_context* ctx, uint32_t count, const bx_instance_desc* descs,
                                       bx_instance_id* out_ids)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (count == 0) return bx_ok(ctx);
    if (!descs || !out_ids) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "%s is NULL", descs ? "out_ids" : "descs");
    uint32_t static_count = 0, dynamic_count = 0;
    for (uint32_t i = 0; i < count; ++i) {
        bx_result r = validate_instance(ctx, &descs[i]);
        if (r != BX_OK) return fail_at(ctx, r, "descs", i);
        (descs[i].flags == BX_INSTANCE_STATIC ? static_count : dynamic_count) += 1;
    }
    if (count > ctx->desc.max_instances - ctx->instances.size())
        return bx_fail(ctx, BX_ERROR_CAPACITY, "%u live instances and %u more exceed max_instances %u",
                       (uint32_t)ctx->instances.size(), count, ctx->desc.max_instances);
    if (count > 0xFFFFFFFFu - ctx->next_id) return bx_fail(ctx, BX_ERROR_CAPACITY, "instance ids exhausted");
    // Every allocation first (the invalidations' room, the map's nodes): a failure changes nothing.
    bx_reserve_invalidations(ctx, static_count, dynamic_count);
    std::pmr::map<bx_instance_id, bx_instance_desc> created{&ctx->instance_pool};  // merge needs one pool
    for (uint32_t i = 0; i < count; ++i) created.emplace(ctx->next_id + i, descs[i]);
    ctx->instances.merge(created);  // moves the nodes: the new ids are all above the existing ones
    for (uint32_t i = 0; i < count; ++i) {
        bx_invalidate_instance(ctx, descs[i]);
        out_ids[i] = ctx->next_id + i;
    }
    ctx->next_id += count;
    return bx_ok(ctx);
}

bx_result bx_instance_destroy_many_body(bx_context* ctx, uint32_t count, const bx_instance_id* ids)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (count == 0) return bx_ok(ctx);
    if (!ids) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "ids is NULL");
    uint32_t static_count = 0, dynamic_count = 0;
    std::vector<bx_instance_id> sorted(ids, ids + count);
    std::sort(sorted.begin(), sorted.end());
    for (uint32_t i = 0; i < count; ++i) {
        auto it = ctx->instances.find(ids[i]);
        if (it == ctx->instances.end())
            return bx_fail(ctx, BX_ERROR_UNKNOWN_ID, "ids[%u]: instance id %u does not exist (never created or deleted)",
                           i, ids[i]);
        (it->second.flags == BX_INSTANCE_STATIC ? static_count : dynamic_count) += 1;
    }
    auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end())
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "instance id %u is given more than once", *twice);
    bx_reserve_invalidations(ctx, static_count, dynamic_count);
    for (uint32_t i = 0; i < count; ++i) {
        auto it = ctx->instances.find(ids[i]);
        bx_invalidate_instance(ctx, it->second);
        ctx->instances.erase(it);
    }
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_instance_create_many(bx_context* ctx, uint32_t count, const bx_instance_desc* descs,
                                             bx_instance_id* out_ids)
{
    return bx_guard(ctx, [&] { return bx_instance_create_many_body(ctx, count, descs, out_ids); });
}

extern "C" bx_result bx_instance_destroy_many(bx_context* ctx, uint32_t count, const bx_instance_id* ids)
{
    return bx_guard(ctx, [&] { return bx_instance_destroy_many_body(ctx, count, ids); });
}

namespace {
bx_result bx_instance_destroy_body(bx_context* ctx, bx_instance_id id)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    auto it = ctx->instances.find(id);
    if (it == ctx->instances.end())
        return bx_fail(ctx, BX_ERROR_UNKNOWN_ID, "instance id %u does not exist (never created or deleted)", id);
    bx_reserve_invalidation(ctx, it->second.flags);
    bx_invalidate_instance(ctx, it->second);
    ctx->instances.erase(it);
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_instance_destroy(bx_context* ctx, bx_instance_id id)
{
    return bx_guard(ctx, [&] { return bx_instance_destroy_body(ctx, id); });
}

namespace {
bx_result bx_instance_set_transform_body(bx_context* ctx, bx_instance_id id, const float transform[12],
                                         const float aabb_min[3], const float aabb_max[3])
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!transform || !aabb_min || !aabb_max)
        return bx_fail(ctx, BX_ERROR_NULL_POINTER, "%s is NULL", !transform ? "transform" : !aabb_min ? "aabb_min" : "aabb_max");
    auto it = ctx->instances.find(id);
    if (it == ctx->instances.end())
        return bx_fail(ctx, BX_ERROR_UNKNOWN_ID, "instance id %u does not exist (never created or deleted)", id);
    bx_result r = validate_placement(ctx, transform, aabb_min, aabb_max);
    if (r != BX_OK) return r;
    bx_instance_desc& d = it->second;
    bx_reserve_invalidation(ctx, d.flags, 2);  // the allocations first: a failure changes nothing
    bx_invalidate_instance(ctx, d);            // where it was
    memcpy(d.transform, transform, sizeof d.transform);
    memcpy(d.aabb_min, aabb_min, sizeof d.aabb_min);
    memcpy(d.aabb_max, aabb_max, sizeof d.aabb_max);
    bx_invalidate_instance(ctx, d);            // where it is
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_instance_set_transform(bx_context* ctx, bx_instance_id id, const float transform[12],
                                               const float aabb_min[3], const float aabb_max[3])
{
    return bx_guard(ctx, [&] { return bx_instance_set_transform_body(ctx, id, transform, aabb_min, aabb_max); });
}

void bx_reserve_invalidations(bx_context* ctx, uint32_t static_count, uint32_t dynamic_count)
{
    if (!ctx->gpu_initialised) return;  // nothing is built yet: creations and deletions record no box
    for (uint32_t c = 0; c < ctx->desc.cascade_count; ++c) {
        bx_cascade_state& cs = ctx->cascades[c];
        const size_t count = (bx_cascade_holds(cs.desc.flags, BX_INSTANCE_STATIC) ? static_count : 0u) +
                             (bx_cascade_holds(cs.desc.flags, BX_INSTANCE_DYNAMIC) ? dynamic_count : 0u);
        cs.invalidations.reserve(cs.invalidations.size() + count);
    }
}

void bx_reserve_invalidation(bx_context* ctx, uint32_t instance_flags, uint32_t count)
{
    bx_reserve_invalidations(ctx, instance_flags == BX_INSTANCE_STATIC ? count : 0u,
                             instance_flags == BX_INSTANCE_STATIC ? 0u : count);
}

bx_invalidation bx_invalidation_of(const bx_instance_desc& d)
{
    bx_invalidation inv;
    memcpy(inv.aabb_min, d.aabb_min, sizeof inv.aabb_min);
    memcpy(inv.aabb_max, d.aabb_max, sizeof inv.aabb_max);
    inv.instance_flags = d.flags;
    return inv;
}

void bx_invalidate_instance(bx_context* ctx, const bx_instance_desc& d)
{
    const bx_invalidation inv = bx_invalidation_of(d);
    for (uint32_t c = 0; c < ctx->desc.cascade_count; ++c) {
        bx_cascade_state& cs = ctx->cascades[c];
        if (!ctx->gpu_initialised || !bx_cascade_holds(cs.desc.flags, d.flags)) continue;
        cs.invalidations.push_back(inv);
    }
}

extern "C" uint32_t bx_instance_count(const bx_context* ctx) { return ctx ? (uint32_t)ctx->instances.size() : 0; }
