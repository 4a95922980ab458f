// context.cpp - context creation and destruction: validates the description, sizes and creates every
// GPU resource and pipeline through the backend table. Nothing is written on the GPU here.
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>

#include "context_internal.h"

namespace {

constexpr uint64_t kTriangleBytes = 16 * BX_TRIANGLE_UINT4S;  // uint4s per triangle (bx_triangle.hlsli)

struct Sizes {
    uint64_t buffer[BX_CONTEXT_BUFFER_COUNT];  // bytes of each buffer (BX_CONTEXT_BUFFERS order)
    uint64_t atlas;
    uint32_t atlas_bricks[3];
};

uint32_t next_pow2(uint32_t v)
{
    uint32_t p = 1;
    while (p < v) p <<= 1;
    return p;
}

// Atlas of `capacity` bricks (BX_ATLAS_BRICK_WIDTH x BX_ATLAS_BRICK_HEIGHT x 1 texels each, brixel_shared.h)
// as a near-cubic box of bricks, each axis within max_dim texels.
bool atlas_layout(uint32_t capacity, uint32_t max_dim, uint32_t out[3])
{
    const uint32_t max_bricks[3] = {max_dim / BX_ATLAS_BRICK_WIDTH, max_dim / BX_ATLAS_BRICK_HEIGHT, max_dim};
    if (max_bricks[0] == 0 || max_bricks[1] == 0) return false;
    uint32_t side = next_pow2((uint32_t)std::ceil(std::cbrt((double)capacity)));
    uint32_t x = std::min(side, max_bricks[0]);
    uint32_t y = std::min(side, max_bricks[1]);
    uint64_t z = ((uint64_t)capacity + (uint64_t)x * y - 1) / ((uint64_t)x * y);
    if (z > max_bricks[2]) return false;
    out[0] = x;
    out[1] = y;
    out[2] = (uint32_t)z;
    return true;
}

void compute_sizes(const bx_context_desc& d, uint32_t max_dim, Sizes& s, bool& atlas_ok)
{
    uint64_t* b = s.buffer;
    const uint64_t voxel_scratch = BX_CASCADE_VOXELS * 4ull;  // one uint per voxel of a cascade
    b[BX_BUFFER_counters] = BX_COUNTER_WORDS * 4ull;
    b[BX_BUFFER_triangles] = (uint64_t)d.max_triangles_per_update * kTriangleBytes;
    b[BX_BUFFER_voxel_count] = voxel_scratch;
    b[BX_BUFFER_voxel_ref_offset] = voxel_scratch;
    b[BX_BUFFER_voxel_cursor] = voxel_scratch;
    b[BX_BUFFER_refs] = (uint64_t)d.max_references_per_update * 4ull;
    b[BX_BUFFER_build_list] = (uint64_t)d.max_bricks_per_update * sizeof(bx_build_entry);
    // Four indirect argument sets (per brick, per heavy brick, per 64 bricks, allocate's over the build box),
    // then a split build's table of its instances' level-2 and level-3 transform arguments.
    b[BX_BUFFER_dispatch_args] = 4ull * BX_SPLIT_ARGS_AT((uint64_t)d.max_instances, 1u);
    b[BX_BUFFER_heavy_list] = (uint64_t)d.max_bricks_per_update * 4ull;
    b[BX_BUFFER_box_scratch] = (uint64_t)d.max_bricks_per_update * BX_BRICK_BOX_UINTS * 4ull;  // surface boxes
    b[BX_BUFFER_voxel_map] = (uint64_t)d.cascade_count * BX_CASCADE_VOXELS * 4ull;
    b[BX_BUFFER_free_list] = (uint64_t)d.atlas_brick_capacity * 4ull;
    b[BX_BUFFER_stats_ring] = d.backend && d.backend->map_buffer ? BX_STATS_RING_SLOTS * BX_STATS_SLOT_WORDS * 4ull : 0;
    b[BX_BUFFER_brick_aabbs] = (uint64_t)d.atlas_brick_capacity * 8ull;
    b[BX_BUFFER_tree] = (uint64_t)d.cascade_count * BX_TREE_NODES * 8ull;
    b[BX_BUFFER_cascade_infos] = (uint64_t)d.cascade_count * sizeof(bx_cascade_info);
    // Gate table: per cascade the direct transform dispatches of each instance (BX_SPLIT_DIRECT_TRANSFORMS
    // in a split build) plus the other direct dispatches of a build (build_args 5 times in a split build,
    // voxelize twice, the tree's 2) and one spare.
    b[BX_BUFFER_gate_args] =
        (uint64_t)d.cascade_count * (BX_SPLIT_DIRECT_TRANSFORMS * (uint64_t)d.max_instances + 10ull) * 16ull;
    atlas_ok = atlas_layout(d.atlas_brick_capacity, max_dim, s.atlas_bricks);
    s.atlas = atlas_ok ? (uint64_t)s.atlas_bricks[0] * s.atlas_bricks[1] * s.atlas_bricks[2] * BX_BRICK_SAMPLES : 0;
}

uint64_t total_bytes(const Sizes& s)
{
    uint64_t total = s.atlas;
    for (uint64_t bytes : s.buffer) total += bytes;
    return total;
}

// A centre every cascade can be placed at: finite, and |center / voxel_size| well inside float's integer
// range, so the grid origin is representable.
bx_result check_center(bx_context* err, const float center[3], const bx_cascade_desc* cascades, uint32_t count)
{
    for (int i = 0; i < 3; ++i)
        if (!bx_finite(center[i])) return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "center[%d] is not finite", i);
    for (uint32_t c = 0; c < count; ++c)
        for (int i = 0; i < 3; ++i)
            if (std::fabs((double)center[i] / cascades[c].voxel_size) > 1.0e7)
                return bx_fail(err, BX_ERROR_INVALID_ARGUMENT,
                               "cascades[%u]: center is more than 1e7 voxels from the origin", c);
    return BX_OK;
}

bx_result validate_desc(bx_context* err, const bx_context_desc* d)
{
    if (!d->backend) return bx_fail(err, BX_ERROR_NULL_POINTER, "desc->backend is NULL");
    const bx_backend* b = d->backend;
    if (b->version != BX_BACKEND_VERSION)
        return bx_fail(err, BX_ERROR_VERSION, "backend version %u, this library needs %u", b->version,
                       BX_BACKEND_VERSION);
    if (!b->get_caps || !b->create_buffer || !b->create_image || !b->destroy_resource || !b->create_pipeline ||
        !b->destroy_pipeline || !b->cmd_dispatch || !b->cmd_copy_buffer || !b->cmd_fill_buffer ||
        !b->cmd_update_buffer || !b->read_buffer || !b->read_image)
        return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "backend table has a NULL required function");
    if (d->cascade_count == 0 || d->cascade_count > BX_MAX_CASCADES)
        return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "cascade_count %u is not in 1..%u", d->cascade_count,
                       BX_MAX_CASCADES);
    for (uint32_t c = 0; c < d->cascade_count; ++c) {
        const bx_cascade_desc& cd = d->cascades[c];
        if (!bx_finite(cd.voxel_size) || !(cd.voxel_size > 0.0f))
            return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "cascades[%u].voxel_size must be finite and > 0", c);
        if (cd.flags & ~(BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC))
            return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "cascades[%u].flags has unknown bits 0x%x", c, cd.flags);
        if (!(cd.flags & (BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC)))
            return bx_fail(err, BX_ERROR_INVALID_ARGUMENT,
                           "cascades[%u].flags must include BX_CASCADE_STATIC and/or BX_CASCADE_DYNAMIC", c);
    }
    if (bx_result r = check_center(err, d->center, d->cascades, d->cascade_count)) return r;
    if (d->max_instances == 0 || d->max_instances > BX_MAX_INSTANCES)
        return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "max_instances %u is not in 1..%u", d->max_instances,
                       BX_MAX_INSTANCES);
    if (d->max_triangles_per_update == 0 || d->max_references_per_update == 0 || d->max_bricks_per_update == 0 ||
        d->atlas_brick_capacity == 0)
        return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "budgets and atlas_brick_capacity must be > 0");
    if (d->atlas_brick_capacity >= BX_INVALID_BRICK)
        return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "atlas_brick_capacity too large");
    if (d->light_brick_max_triangles > BX_LIGHT_BRICK_MAX_TRIANGLES_LIMIT)
        return bx_fail(err, BX_ERROR_INVALID_ARGUMENT, "light_brick_max_triangles %u is not in 0..128",
                       d->light_brick_max_triangles);
    return BX_OK;
}

void destroy_resources(bx_context* ctx)
{
    const bx_backend& b = ctx->backend;
    for (bx_pipeline& p : ctx->pipelines) {
        if (p) b.destroy_pipeline(b.user, p);
        p = 0;
    }
    bx_buffer_slot* slots[BX_CONTEXT_BUFFER_COUNT];
    bx_context_buffers(ctx, slots);
    for (bx_buffer_slot* s : slots) {
        if (s->handle) b.destroy_resource(b.user, s->handle);
        *s = bx_buffer_slot{};
    }
    if (ctx->atlas) b.destroy_resource(b.user, ctx->atlas);
    ctx->atlas = 0;
}

bx_result create_buffer(bx_context* ctx, bx_buffer_slot& slot, uint64_t bytes, uint32_t usage, const char* name)
{
    if (bytes > ctx->caps.max_storage_buffer_bytes)
        return bx_fail(ctx, BX_ERROR_UNSUPPORTED,
                       "buffer %s needs %llu bytes, the device binds at most %llu (lower the budgets)", name,
                       (unsigned long long)bytes, (unsigned long long)ctx->caps.max_storage_buffer_bytes);
    bx_buffer_desc d{bytes, usage, name};
    bx_result r = ctx->backend.create_buffer(ctx->backend.user, &d, &slot.handle);
    if (r != BX_OK) {
        slot.handle = 0;
        return bx_fail(ctx, r, "backend could not create buffer %s (%llu bytes)", name, (unsigned long long)bytes);
    }
    slot.bytes = bytes;
    return BX_OK;
}

void copy_message(const bx_context* ctx, char* message, size_t message_size)
{
    if (!message || message_size == 0) return;
    size_t n = ctx->last_error.size();
    if (n >= message_size) n = message_size - 1;
    memcpy(message, ctx->last_error.data(), n);
    message[n] = 0;
}

}  // namespace

extern "C" void bx_context_desc_defaults(bx_context_desc* desc)
{
    if (!desc) return;
    memset(desc, 0, sizeof *desc);
    desc->cascade_count = 1;
    desc->cascades[0].voxel_size = 1.0f;
    desc->cascades[0].flags = BX_CASCADE_STATIC;
    desc->max_instances = 1024;
    desc->max_triangles_per_update = 1u << 19;
    desc->max_references_per_update = 1u << 21;
    desc->max_bricks_per_update = 8192;
    desc->atlas_brick_capacity = 32768;
    desc->light_brick_max_triangles = 32;
}

extern "C" uint64_t bx_context_gpu_bytes(const bx_context_desc* desc)
{
    if (!desc) return 0;
    try {
        bx_context scratch;  // only holds validate_desc's message
        if (validate_desc(&scratch, desc) != BX_OK) return 0;
    } catch (const std::bad_alloc&) {
        return 0;
    }
    Sizes s;
    bool atlas_ok;
    compute_sizes(*desc, 2048, s, atlas_ok);  // 2048: the Vulkan minimum of maxImageDimension3D
    return atlas_ok ? total_bytes(s) : 0;
}

void bx_place_cascade(bx_cascade_state& cs, const float center[3])
{
    double vs = cs.desc.voxel_size;
    for (int i = 0; i < 3; ++i) {
        cs.origin[i] = (int64_t)std::llround((double)center[i] / vs) - BX_CASCADE_RES / 2 - cs.anchor[i];
        cs.voxel_offset[i] = (uint32_t)((cs.origin[i] - cs.first_origin[i]) & (BX_CASCADE_RES - 1));
        cs.grid_min[i] = (float)(cs.frame_min[i] + (double)cs.origin[i] * vs);
    }
}

bx_cascade_info bx_cascade_info_of(const bx_cascade_state& cs, uint32_t index)
{
    bx_cascade_info info;
    memset(&info, 0, sizeof info);
    info.grid_min.x = cs.grid_min[0];
    info.grid_min.y = cs.grid_min[1];
    info.grid_min.z = cs.grid_min[2];
    info.voxel_size = cs.desc.voxel_size;
    info.voxel_map_offset = index * BX_CASCADE_VOXELS;
    info.tree_offset = index * BX_TREE_NODES;
    info.flags = BX_CASCADE_INFO_VALID;
    info.voxel_offset.x = cs.voxel_offset[0];
    info.voxel_offset.y = cs.voxel_offset[1];
    info.voxel_offset.z = cs.voxel_offset[2];
    info.frame_min.x = (float)cs.frame_min[0];
    info.frame_min.y = (float)cs.frame_min[1];
    info.frame_min.z = (float)cs.frame_min[2];
    info.grid_origin.x = (int32_t)cs.origin[0];
    info.grid_origin.y = (int32_t)cs.origin[1];
    info.grid_origin.z = (int32_t)cs.origin[2];
    return info;
}

int64_t bx_anchor_for(double center, double voxel_size)
{
    int64_t c = (int64_t)std::llround(center / voxel_size);
    const int64_t L = BX_ANCHOR_LATTICE_VOXELS;
    int64_t lattice = (int64_t)std::llround((double)c / (double)L) * L;
    return lattice - BX_CASCADE_RES / 2;
}

void bx_anchor_cascade(bx_cascade_state& cs, const float center[3])
{
    double vs = cs.desc.voxel_size;
    for (int i = 0; i < 3; ++i) {
        cs.anchor[i] = bx_anchor_for(center[i], vs);
        cs.frame_min[i] = (double)(float)((double)cs.anchor[i] * vs);
        cs.first_origin[i] = (int64_t)std::llround((double)center[i] / vs) - BX_CASCADE_RES / 2 - cs.anchor[i];
    }
    bx_place_cascade(cs, center);
}

// Anchor every cascade's frame at `center` (at context creation).
static void anchor_cascades(bx_context* ctx, const float center[3])
{
    for (uint32_t c = 0; c < ctx->desc.cascade_count; ++c) {
        ctx->cascades[c].desc = ctx->desc.cascades[c];
        bx_anchor_cascade(ctx->cascades[c], center);
    }
    memcpy(ctx->center, center, sizeof ctx->center);
}

namespace {
bx_result create_context(bx_context* ctx, const bx_context_desc* desc, bx_context** out_context, char* message,
                         size_t message_size)
{
    bx_result r = BX_OK;
    if (!desc || !out_context) {
        r = bx_fail(ctx, BX_ERROR_NULL_POINTER, "%s is NULL", desc ? "out_context" : "desc");
    } else {
        r = validate_desc(ctx, desc);
    }
    if (r == BX_OK) {
        ctx->desc = *desc;
        ctx->backend = *desc->backend;
        r = ctx->backend.get_caps(ctx->backend.user, &ctx->caps);
        if (r != BX_OK) r = bx_fail(ctx, r, "backend get_caps failed");
    }
    if (r == BX_OK) {
        // Vulkan and D3D12 guarantee 65535 groups per dimension; the core splits dispatches into 2D grids
        // and needs 4096 (one cascade's 64^3 voxels are 4096 groups, and 4096^2 groups cover 2^30 threads).
        if (ctx->caps.max_group_count < BX_MIN_GROUP_COUNT ||
            ctx->caps.max_push_constant_bytes < BX_MAX_PUSH_CONSTANT_BYTES ||
            ctx->caps.storage_buffer_offset_alignment == 0)
            r = bx_fail(ctx, BX_ERROR_UNSUPPORTED,
                        "device limits too small (max_group_count %u < %u or push constants %u < %u)",
                        ctx->caps.max_group_count, BX_MIN_GROUP_COUNT, ctx->caps.max_push_constant_bytes,
                        BX_MAX_PUSH_CONSTANT_BYTES);
        if (ctx->backend.cmd_timestamp == nullptr || ctx->backend.read_timestamps == nullptr) ctx->caps.timestamps = 0;
    }
    Sizes s{};
    if (r == BX_OK) {
        bool atlas_ok;
        compute_sizes(ctx->desc, ctx->caps.max_image_dimension_3d, s, atlas_ok);
        if (!atlas_ok)
            r = bx_fail(ctx, BX_ERROR_UNSUPPORTED, "an atlas of %u bricks does not fit in 3D images of %u texels",
                        ctx->desc.atlas_brick_capacity, ctx->caps.max_image_dimension_3d);
    }
    static const struct {
        uint32_t usage;
        const char* name;
    } kBuffers[BX_CONTEXT_BUFFER_COUNT] = {
#define BX_BUFFER_ENTRY(member, usage, kind) {usage, "brixel." #member},
        BX_CONTEXT_BUFFERS(BX_BUFFER_ENTRY)
#undef BX_BUFFER_ENTRY
    };
    bx_buffer_slot* slots[BX_CONTEXT_BUFFER_COUNT];
    bx_context_buffers(ctx, slots);
    for (uint32_t i = 0; i < BX_CONTEXT_BUFFER_COUNT && r == BX_OK; ++i)
        if (s.buffer[i]) r = create_buffer(ctx, *slots[i], s.buffer[i], kBuffers[i].usage, kBuffers[i].name);
    if (r == BX_OK && ctx->stats_ring.handle) {
        r = ctx->backend.map_buffer(ctx->backend.user, ctx->stats_ring.handle, &ctx->stats_host);
        if (r != BX_OK) r = bx_fail(ctx, r, "backend could not map the stats ring");
    }
    if (r == BX_OK) {
        bx_image_desc id{s.atlas_bricks[0] * BX_ATLAS_BRICK_WIDTH, s.atlas_bricks[1] * BX_ATLAS_BRICK_HEIGHT,
                         s.atlas_bricks[2], "brixel.atlas"};
        r = ctx->backend.create_image(ctx->backend.user, &id, &ctx->atlas);
        if (r != BX_OK) {
            ctx->atlas = 0;
            r = bx_fail(ctx, r, "backend could not create the %ux%ux%u atlas", id.width, id.height, id.depth);
        } else {
            memcpy(ctx->atlas_bricks, s.atlas_bricks, sizeof ctx->atlas_bricks);
            ctx->atlas_bytes = s.atlas;
        }
    }
    for (uint32_t p = 0; p < BX_PASS_COUNT && r == BX_OK; ++p) {
        const bx_pass_info& info = bx_get_pass_info((bx_pass)p);
        bx_pipeline_desc pd;
        memset(&pd, 0, sizeof pd);
        pd.pass = (bx_pass)p;
        pd.spirv = info.spirv;
        pd.spirv_size = info.spirv_size;
        pd.binding_count = info.binding_count;
        for (uint32_t i = 0; i < info.binding_count; ++i) pd.bindings[i] = info.bindings[i];
        pd.push_constant_bytes = info.push_constant_bytes;
        r = ctx->backend.create_pipeline(ctx->backend.user, &pd, &ctx->pipelines[p]);
        if (r != BX_OK) {
            ctx->pipelines[p] = 0;
            r = bx_fail(ctx, r, "backend could not create the pipeline of pass %s", info.name);
        }
    }
    if (r != BX_OK) return r;
    anchor_cascades(ctx, ctx->desc.center);
    ctx->last_error.clear();
    copy_message(ctx, message, message_size);
    *out_context = ctx;
    return BX_OK;
}
}  // namespace

extern "C" bx_result bx_context_create(const bx_context_desc* desc, bx_context** out_context, char* message,
                                       size_t message_size)
{
    bx_context* ctx = nullptr;
    try {
        ctx = new bx_context();
    } catch (...) {
        if (message && message_size) snprintf(message, message_size, "BX_ERROR_OUT_OF_MEMORY: out of host memory");
        return BX_ERROR_OUT_OF_MEMORY;
    }
    bx_result r = bx_guard(ctx, [&] { return create_context(ctx, desc, out_context, message, message_size); });
    if (r != BX_OK) {
        // Whatever was created so far goes; the context itself too.
        copy_message(ctx, message, message_size);
        if (desc && desc->backend && ctx->backend.destroy_resource) destroy_resources(ctx);
        delete ctx;
    }
    return r;
}

namespace {
bx_result bx_set_center_body(bx_context* ctx, const float center[3])
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!center) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "center is NULL");
    if (bx_result r = check_center(ctx, center, ctx->desc.cascades, ctx->desc.cascade_count)) return r;
    memcpy(ctx->center, center, sizeof ctx->center);
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_set_center(bx_context* ctx, const float center[3])
{
    return bx_guard(ctx, [&] { return bx_set_center_body(ctx, center); });
}

extern "C" void bx_context_destroy(bx_context* context)
{
    if (!context) return;
    destroy_resources(context);
    delete context;
}

extern "C" uint64_t bx_gpu_bytes(const bx_context* ctx)
{
    if (!ctx) return 0;
    uint64_t total = ctx->atlas_bytes;
    bx_buffer_slot* slots[BX_CONTEXT_BUFFER_COUNT];
    bx_context_buffers(const_cast<bx_context*>(ctx), slots);
    for (const bx_buffer_slot* s : slots) total += s->bytes;
    return total;
}

extern "C" uint64_t bx_field_bytes(const bx_context* ctx, uint32_t bricks_in_use)
{
    if (!ctx) return 0;
    uint64_t per_brick = BX_BRICK_SAMPLES + 8ull;  // one byte per sample + the brick AABB (uint2)
    return bricks_in_use * per_brick + ctx->voxel_map.bytes + ctx->tree.bytes + ctx->cascade_infos.bytes;
}

extern "C" bx_result bx_get_gpu_memory(const bx_context* ctx, uint32_t bricks_in_use, bx_gpu_memory* out)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out is NULL");
    if (bricks_in_use > ctx->desc.atlas_brick_capacity)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "bricks_in_use %u exceeds atlas_brick_capacity %u", bricks_in_use,
                       ctx->desc.atlas_brick_capacity);
    bx_gpu_memory m;
    memset(&m, 0, sizeof m);
    m.total = bx_gpu_bytes(ctx);
    // Each buffer by its kind; the atlas image and the ATLAS buffers (the brick AABBs, one uint2 per brick
    // slot) hold bricks_in_use bricks of the field (a byte per sample, a box each) and capacity beyond.
    const uint64_t bricks = bricks_in_use;
    uint64_t* part[] = {&m.field, &m.atlas_unused, &m.triangles, &m.references, &m.build_lists, &m.other};
    static_assert(sizeof part / sizeof part[0] == BX_KIND_OTHER + 1, "one part per bx_buffer_kind, in its order");
#define BX_COUNT_BUFFER(member, usage, kind) *part[BX_KIND_##kind] += ctx->member.bytes;
    BX_CONTEXT_BUFFERS(BX_COUNT_BUFFER)
#undef BX_COUNT_BUFFER
    m.atlas_unused += ctx->atlas_bytes;
    const uint64_t in_use = bricks * (BX_BRICK_SAMPLES + 8ull);
    m.atlas_unused -= in_use;
    m.field += in_use;
    assert(m.field + m.atlas_unused + m.triangles + m.references + m.build_lists + m.other == m.total);
    *out = m;
    return bx_ok(ctx);
}
