// bake.cpp - upload, bake, read back and trace through the backend table (bake.h).
#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

#include "brixel_conformance/bake.h"
#include "brixel_conformance/check.h"
#include "brixel_conformance/triangle_bins.h"

namespace bxc {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// How many times a bake whose atlas filled starts again with a larger atlas (each at least 1.25x the one
// before: 6x the first size after 8).
const uint32_t kMaxAtlasRebakes = 8;

// Query slots of the timestamps (bx_backend.cmd_timestamp).
const uint32_t kQueryBakeBegin = 0, kQueryBakeEnd = 1, kQueryTraceBegin = 2, kQueryTraceEnd = 3;
// The rest are bx_profile_begin's (per-pass times of the bake).
const uint32_t kQueryProfileFirst = 4, kQueryProfileCount = 60;

}  // namespace

FieldView BakeReadback::view(uint32_t cascade) const {
    if (cascade >= cascade_count() || voxel_map.size() < size_t(cascade + 1) * BX_CASCADE_VOXELS)
        throw std::out_of_range("BakeReadback::view: no cascade " + std::to_string(cascade));
    FieldView v;
    v.voxel_map = voxel_map.data() + size_t(cascade) * BX_CASCADE_VOXELS;
    v.atlas = atlas.data();
    for (int k = 0; k < 3; ++k) v.atlas_bricks[k] = atlas_bricks[k];
    v.grid = grid(cascade);
    return v;
}

std::vector<Grid> BakeReadback::grids() const {
    std::vector<Grid> out;
    for (const bx_cascade_info& i : infos) out.push_back(grid_from_info(i));
    return out;
}

bx_resource create_host_buffer(const GpuHost& host, uint64_t size, uint32_t usage, const char* name) {
    bx_buffer_desc desc;
    desc.size = (std::max<uint64_t>(size, 4) + 3) & ~uint64_t(3);
    desc.usage = usage;
    desc.name = name;
    bx_resource r = 0;
    check(host.backend->create_buffer(host.backend->user, &desc, &r), "create_buffer", nullptr);
    return r;
}

void upload_buffer(const GpuHost& host, bx_resource buffer, const void* data, uint64_t size) {
    if (host.upload) {
        check(host.upload(host.user, buffer, 0, data, size), "upload", nullptr);
        return;
    }
    const uint64_t piece = 65536;
    void* cmd = host.begin(host.user);
    if (!cmd) throw std::runtime_error("GpuHost.begin returned no command list");
    for (uint64_t off = 0; off < size; off += piece) {
        uint64_t n = std::min(piece, size - off);
        check(host.backend->cmd_update_buffer(host.backend->user, cmd, buffer, off, n,
                                              static_cast<const uint8_t*>(data) + off),
              "cmd_update_buffer", nullptr);
    }
    check(host.submit_wait(host.user, cmd), "submit_wait", nullptr);
}

bx_resource GpuField::create_buffer(uint64_t size, uint32_t usage, const char* name) {
    return create_host_buffer(host_, size, usage, name);
}

void GpuField::upload(bx_resource buffer, const void* data, uint64_t size) { upload_buffer(host_, buffer, data, size); }

GpuField::GpuField(const GpuHost& host, const Scene& scene, const CascadeFit& fit, const BakeOptions& options)
    : GpuField(host, scene, std::vector<CascadeFit>{fit}, options) {}

GpuField::GpuField(const GpuHost& host, const Scene& scene, const std::vector<CascadeFit>& fits,
                   const BakeOptions& options)
    : host_(host), options_(options) {
    try {
        bake(scene, fits);
    } catch (...) {
        release();
        throw;
    }
}

void GpuField::release() {
    bx_context_destroy(context_);
    context_ = nullptr;
    if (host_.backend) {
        host_.backend->destroy_resource(host_.backend->user, vertices_);
        host_.backend->destroy_resource(host_.backend->user, indices_);
    }
    vertices_ = indices_ = 0;
}

void GpuField::bake(const Scene& scene, const std::vector<CascadeFit>& fits) {
    if (!host_.backend || !host_.begin || !host_.submit_wait)
        throw std::invalid_argument("GpuHost needs backend, begin and submit_wait");
    if (fits.empty() || fits.size() > BX_MAX_CASCADES)
        throw std::invalid_argument("GpuField needs 1.." + std::to_string(BX_MAX_CASCADES) + " cascade fits");
    const uint32_t cascade_count = uint32_t(fits.size());
    const bx_backend& be = *host_.backend;
    bx_backend_caps caps;
    std::memset(&caps, 0, sizeof caps);
    check(be.get_caps(be.user, &caps), "get_caps", nullptr);
    timestamps_ = caps.timestamps && be.cmd_timestamp && be.read_timestamps;

    // Size the context from a CPU estimate of the bricks and references (exact box test, grown box) per
    // cascade. The atlas holds every cascade's bricks (their sum). The triangle and reference budgets
    // bound one cascade's update, which reuses the scratch of the one before: the scene's triangles and
    // the largest cascade's references.
    uint32_t bricks = 0;
    uint64_t refs = 0, cascade_refs = 0;
    for (const CascadeFit& fit : fits) {
        std::vector<glm::vec3> stored = stored_triangles(scene, fit.grid);
        std::vector<uint32_t> voxels = touched_voxels(stored);
        VoxelTriangles bins = bin_triangles(stored, voxels, BX_GATHER_GROW_VOXELS);
        bricks += uint32_t(voxels.size());
        refs += bins.triangles.size();
        cascade_refs = std::max<uint64_t>(cascade_refs, bins.triangles.size());
    }
    uint32_t tris = uint32_t(scene.triangle_count());

    // Mesh buffers: float3 positions (stride 12), uint32 or uint16 indices (options_.index_format).
    const bool uint16_indices = options_.index_format == BX_INDEX_FORMAT_UINT16;
    if (!uint16_indices && options_.index_format != BX_INDEX_FORMAT_UINT32)
        throw std::invalid_argument("BakeOptions.index_format must be BX_INDEX_FORMAT_UINT16 or _UINT32");
    std::vector<uint16_t> indices16;
    if (uint16_indices) {
        indices16.reserve(scene.indices.size() + 1);
        for (uint32_t i : scene.indices) {
            if (i > 0xFFFFu)
                throw std::invalid_argument("scene '" + scene.name + "' has index " + std::to_string(i) +
                                            ", which does not fit 16-bit indices");
            indices16.push_back(uint16_t(i));
        }
        if (indices16.size() % 2) indices16.push_back(0);  // uploads are whole 4-byte words
    }
    vertices_ = create_buffer(scene.positions.size() * 12, BX_BUFFER_USAGE_STORAGE, "conformance vertices");
    indices_ = create_buffer(uint16_indices ? indices16.size() * 2 : scene.indices.size() * 4,
                             BX_BUFFER_USAGE_STORAGE, "conformance indices");
    std::vector<float> packed(scene.positions.size() * 3);
    for (size_t i = 0; i < scene.positions.size(); ++i)
        for (int k = 0; k < 3; ++k) packed[3 * i + k] = scene.positions[i][k];
    upload(vertices_, packed.data(), packed.size() * 4);
    if (uint16_indices)
        upload(indices_, indices16.data(), indices16.size() * 2);
    else
        upload(indices_, scene.indices.data(), scene.indices.size() * 4);

    bx_context_desc desc;
    bx_context_desc_defaults(&desc);
    desc.backend = host_.backend;
    for (int k = 0; k < 3; ++k) desc.center[k] = fits.back().center[k];
    desc.cascade_count = cascade_count;
    for (uint32_t c = 0; c < cascade_count; ++c) {
        desc.cascades[c].voxel_size = fits[c].voxel_size;
        desc.cascades[c].flags = BX_CASCADE_STATIC;
    }
    desc.max_instances = 1;
    desc.light_brick_max_triangles = options_.light_brick_max_triangles;
    // Budgets from the CPU estimate (not the larger defaults: scratch buffers must fit the device's
    // largest storage binding). When the device still cannot bind them, halve the per-update budgets
    // and let several updates build the cascade.
    desc.max_triangles_per_update = std::max<uint32_t>(tris, 1024);
    // References over the budget are deferred to a later update, never lost, so the budget needs only a
    // margin over the estimate: a quarter (the GPU frame may round faces on voxel planes to both sides,
    // whose voxels then gather both sides' triangles) and 65536 for small scenes.
    desc.max_references_per_update = uint32_t(std::min<uint64_t>(cascade_refs + cascade_refs / 4 + 65536, 0xFFFFFFFFull));
    const uint32_t split_triangles = options_.max_triangles_per_update;
    if (split_triangles && split_triangles < desc.max_triangles_per_update) {
        // Each update builds the part of a cascade whose triangles fit: about that fraction of its
        // references, which the same margin covers.
        const double fraction = double(split_triangles) / double(desc.max_triangles_per_update);
        desc.max_triangles_per_update = split_triangles;
        desc.max_references_per_update = uint32_t(std::min<double>(
            double(cascade_refs) * 1.25 * fraction + 65536.0, double(desc.max_references_per_update)));
    }
    // The brick budget stays the sum over the cascades: the build lists are small, and the largest
    // cascade's estimate alone took a second update on proc:room with 3 cascades (its axis-aligned walls
    // give up to 1.4x the estimate's bricks).
    uint32_t brick_room = bricks + bricks / 4 + 256;
    desc.max_bricks_per_update = options_.max_bricks_per_update ? options_.max_bricks_per_update : brick_room;
    // The atlas gets an eighth over the estimate, which is within 0.5% of the bricks on curved surfaces.
    // Surfaces that lie exactly on voxel faces can give bricks to the voxels on both sides (the CPU grid may
    // round such faces differently from the GPU's frame: up to 1.42x the estimate); when the atlas fills,
    // the bake starts again with a larger atlas (bake_atlas_full below, BakeReadback.atlas_rebakes).
    auto with_margin = [](uint64_t n) { return std::min<uint64_t>(n + n / 8 + 256, 0xFFFFFFFFull); };
    desc.atlas_brick_capacity = uint32_t(with_margin(bricks));
    const uint32_t first_atlas_bricks = desc.atlas_brick_capacity;
    uint32_t rebakes = 0;
    for (;; ++rebakes) {
        readback_ = BakeReadback();
        bake_context(desc, scene, tris, bricks);
        if (!bake_atlas_full(desc) || rebakes == kMaxAtlasRebakes) break;
        // The bricks in use and the voxels the last update could not give one are what the field needed
        // so far (voxels still waiting on other budgets are not counted): the next atlas holds them with
        // the same margin, and at least a quarter more than this one. Everything of the bake starts again.
        const bx_update_stats& last = readback_.last_stats;
        const uint64_t needed = uint64_t(last.bricks_in_use) + last.allocation_failures;
        const uint64_t grown = uint64_t(desc.atlas_brick_capacity) + desc.atlas_brick_capacity / 4;
        desc.atlas_brick_capacity = uint32_t(std::max(with_margin(needed), std::min<uint64_t>(grown, 0xFFFFFFFFull)));
        bx_context_destroy(context_);
        context_ = nullptr;
    }
    readback_.estimated_bricks = bricks;
    readback_.estimated_references = refs;
    readback_.atlas_rebakes = rebakes;
    readback_.first_atlas_bricks = first_atlas_bricks;
    read_back(cascade_count);
}

bool GpuField::bake_atlas_full(const bx_context_desc& desc) const {
    return readback_.last_stats.allocation_failures > 0 &&
           readback_.last_stats.bricks_in_use >= desc.atlas_brick_capacity;
}

void GpuField::bake_context(bx_context_desc desc, const Scene& scene, uint32_t tris, uint32_t bricks) {
    const bx_backend& be = *host_.backend;
    const uint32_t cascade_count = desc.cascade_count;
    char message[512] = {0};
    bx_result r = BX_OK;
    for (int attempt = 0; attempt < 6; ++attempt) {
        message[0] = 0;
        r = bx_context_create(&desc, &context_, message, sizeof message);
        if (r != BX_ERROR_UNSUPPORTED && r != BX_ERROR_OUT_OF_MEMORY) break;
        desc.max_bricks_per_update = std::max(256u, desc.max_bricks_per_update / 2);
        desc.max_references_per_update = std::max(65536u, desc.max_references_per_update / 2);
    }
    if (r != BX_OK)
        throw std::runtime_error(std::string("bx_context_create failed: ") + bx_result_name(r) + ": " + message);
    options_.max_updates = std::max(options_.max_updates,
                                    2 * ((bricks + desc.max_bricks_per_update - 1) / desc.max_bricks_per_update));
    // A split build: triangles that reach several parts are counted in each, and a part may end early.
    options_.max_updates = std::max<uint32_t>(
        options_.max_updates, cascade_count * (4 * ((tris + desc.max_triangles_per_update - 1) / desc.max_triangles_per_update) + 8));

    bx_instance_desc inst;
    std::memset(&inst, 0, sizeof inst);
    inst.flags = BX_INSTANCE_STATIC;
    inst.vertex_buffer = vertices_;
    inst.vertex_offset = 0;
    inst.vertex_stride = 12;
    inst.vertex_count = uint32_t(scene.positions.size());
    inst.vertex_format = BX_VERTEX_FORMAT_FLOAT3;
    inst.index_buffer = indices_;
    inst.index_offset = 0;
    inst.index_format = options_.index_format;
    inst.triangle_count = tris;
    const float identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    std::memcpy(inst.transform, identity, sizeof identity);
    Aabb box = scene_bounds(scene);
    for (int k = 0; k < 3; ++k) {
        inst.aabb_min[k] = box.min[k];
        inst.aabb_max[k] = box.max[k];
    }
    bx_instance_id id = BX_INVALID_INSTANCE;
    check(bx_instance_create(context_, &inst, &id), "bx_instance_create", context_);

    // Update until nothing is left unbuilt.
    BakeReadback& rb = readback_;
    rb.gpu_timestamps = timestamps_;
    if (timestamps_) check(bx_profile_begin(context_, kQueryProfileFirst, kQueryProfileCount), "bx_profile_begin", context_);
    for (uint32_t u = 0; u < options_.max_updates; ++u) {
        void* cmd = host_.begin(host_.user);
        if (!cmd) throw std::runtime_error("GpuHost.begin returned no command list");
        if (timestamps_) check(be.cmd_timestamp(be.user, cmd, kQueryBakeBegin), "cmd_timestamp", nullptr);
        check(bx_update(context_, cmd), "bx_update", context_);
        if (timestamps_) check(be.cmd_timestamp(be.user, cmd, kQueryBakeEnd), "cmd_timestamp", nullptr);
        Clock::time_point t0 = Clock::now();
        check(host_.submit_wait(host_.user, cmd), "submit_wait (bx_update)", nullptr);
        rb.bake_wall_ms += ms_since(t0);
        if (timestamps_) {
            uint64_t ns[2] = {0, 0};
            check(be.read_timestamps(be.user, kQueryBakeBegin, 2, ns), "read_timestamps", nullptr);
            rb.bake_ms += double(ns[1] - ns[0]) * 1e-6;
        }
        check(bx_read_stats(context_, &rb.last_stats), "bx_read_stats", context_);
        ++rb.updates;
        rb.references += rb.last_stats.references;
        rb.references_deferred = rb.last_stats.references_deferred;
        rb.allocation_failures = rb.last_stats.allocation_failures;
        rb.bad_triangles += rb.last_stats.bad_triangles;
        rb.bricks_freed += rb.last_stats.bricks_freed;
        rb.triangles_deferred += rb.last_stats.triangles_deferred;
        if (rb.last_stats.references_deferred == 0 && rb.last_stats.allocation_failures == 0 &&
            rb.last_stats.triangles_deferred == 0)
            break;
        if (bake_atlas_full(desc)) break;  // bake() starts again with a larger atlas
    }
    if (timestamps_) check(bx_profile_end(context_, &rb.profile), "bx_profile_end", context_);
    if (!timestamps_) rb.bake_ms = rb.bake_wall_ms;
}

void GpuField::read_back(uint32_t cascade_count) {
    BakeReadback& rb = readback_;

    bx_trace_resources res;
    check(bx_get_trace_resources(context_, &res), "bx_get_trace_resources", context_);
    for (int k = 0; k < 3; ++k) rb.atlas_bricks[k] = res.atlas_bricks[k];
    rb.infos.resize(cascade_count);
    rb.voxel_map.resize(size_t(cascade_count) * BX_CASCADE_VOXELS);
    for (uint32_t c = 0; c < cascade_count; ++c) {
        check(bx_get_cascade_info(context_, c, &rb.infos[c]), "bx_get_cascade_info", context_);
        check(bx_read_voxel_map(context_, c, rb.voxel_map.data() + size_t(c) * BX_CASCADE_VOXELS),
              "bx_read_voxel_map", context_);
    }
    rb.info = rb.infos.back();
    rb.atlas.resize(size_t(bx_atlas_bytes(context_)));
    check(bx_read_atlas(context_, rb.atlas.data(), rb.atlas.size()), "bx_read_atlas", context_);
    uint64_t expected = 512ull * rb.atlas_bricks[0] * rb.atlas_bricks[1] * rb.atlas_bricks[2];
    if (rb.atlas.size() != expected)
        throw std::runtime_error("bx_atlas_bytes (" + std::to_string(rb.atlas.size()) +
                                 ") != 512 * atlas bricks (" + std::to_string(expected) + ")");
    rb.gpu_bytes = bx_gpu_bytes(context_);
    rb.field_bytes = bx_field_bytes(context_, rb.last_stats.bricks_in_use);
    check(bx_get_gpu_memory(context_, rb.last_stats.bricks_in_use, &rb.gpu_memory), "bx_get_gpu_memory", context_);
}

GpuField::~GpuField() { release(); }

std::vector<bx_hit> GpuField::trace(const std::vector<bx_ray>& rays, double* out_ms, bx_profile* out_profile) {
    if (rays.empty()) throw std::invalid_argument("trace: no rays");
    const bx_backend& be = *host_.backend;
    uint64_t ray_bytes = rays.size() * sizeof(bx_ray), hit_bytes = rays.size() * sizeof(bx_hit);
    bx_resource ray_buf = create_buffer(ray_bytes, BX_BUFFER_USAGE_STORAGE, "conformance rays");
    bx_resource hit_buf = 0, scratch_buf = 0;
    std::vector<bx_hit> hits(rays.size());
    auto release_buffers = [&]() {
        be.destroy_resource(be.user, ray_buf);
        be.destroy_resource(be.user, hit_buf);
        be.destroy_resource(be.user, scratch_buf);
    };
    try {
        hit_buf = create_buffer(hit_bytes, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, "conformance hits");
        if (options_.wavefront)
            scratch_buf = create_buffer(bx_trace_scratch_bytes(context_, uint32_t(rays.size())),
                                        BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT, "conformance trace scratch");
        upload(ray_buf, rays.data(), ray_bytes);
        void* cmd = host_.begin(host_.user);
        if (!cmd) throw std::runtime_error("GpuHost.begin returned no command list");
        if (timestamps_) check(be.cmd_timestamp(be.user, cmd, kQueryTraceBegin), "cmd_timestamp", nullptr);
        bx_trace_desc td;
        memset(&td, 0, sizeof td);
        td.command_list = cmd;
        td.rays = ray_buf;
        td.hits = hit_buf;
        td.ray_count = uint32_t(rays.size());
        td.cascade_first = 0;
        td.cascade_last = readback_.cascade_count() - 1;
        td.max_iterations = options_.max_iterations;
        td.scratch = scratch_buf;
        const bool profile = timestamps_ && out_profile;
        if (out_profile) memset(out_profile, 0, sizeof *out_profile);
        if (profile) check(bx_profile_begin(context_, kQueryProfileFirst, kQueryProfileCount), "bx_profile_begin", context_);
        check(bx_trace(context_, &td), "bx_trace", context_);
        if (timestamps_) check(be.cmd_timestamp(be.user, cmd, kQueryTraceEnd), "cmd_timestamp", nullptr);
        Clock::time_point t0 = Clock::now();
        check(host_.submit_wait(host_.user, cmd), "submit_wait (bx_trace)", nullptr);
        double ms = ms_since(t0);
        if (timestamps_) {
            uint64_t ns[2] = {0, 0};
            check(be.read_timestamps(be.user, kQueryTraceBegin, 2, ns), "read_timestamps", nullptr);
            ms = double(ns[1] - ns[0]) * 1e-6;
        }
        if (out_ms) *out_ms = ms;
        if (profile) check(bx_profile_end(context_, out_profile), "bx_profile_end", context_);
        check(be.read_buffer(be.user, hit_buf, 0, hit_bytes, hits.data()), "read_buffer (hits)", nullptr);
    } catch (...) {
        release_buffers();
        throw;
    }
    release_buffers();
    return hits;
}

}  // namespace bxc
