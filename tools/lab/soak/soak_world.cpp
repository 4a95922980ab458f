// soak_world.cpp - the soak's mesh pool, contexts and updates (soak_world.h).
#include "soak_world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "brixel_conformance/check.h"

namespace bxlab {
namespace {

using bxc::check;

const uint32_t kQueryBegin = 0, kQueryEnd = 1;
const uint32_t kProfileFirstQuery = 2, kProfileQueries = 62;  // the rest of the backend's 64 query slots

}  // namespace

Mesh normalized(const bxc::Scene& s, const std::string& name) {
    Mesh m;
    m.name = name;
    bxc::Aabb b = bxc::scene_bounds(s);
    glm::vec3 c = 0.5f * (b.min + b.max), e = b.max - b.min;
    float ext = std::max(e.x, std::max(e.y, e.z));
    for (const glm::vec3& p : s.positions) {
        glm::vec3 q = (p - c) / ext;
        m.xyz.push_back(q.x);
        m.xyz.push_back(q.y);
        m.xyz.push_back(q.z);
    }
    m.idx = s.indices;
    return m;
}

Mesh uv_sphere() {
    Mesh m;
    m.name = "sphere";
    const int rings = 10, segs = 16;
    m.xyz.insert(m.xyz.end(), {0, 0.5f, 0});
    for (int r = 1; r < rings; ++r) {
        double th = M_PI * r / rings;
        for (int s = 0; s < segs; ++s) {
            double ph = 2 * M_PI * s / segs;
            m.xyz.push_back(float(0.5 * std::sin(th) * std::cos(ph)));
            m.xyz.push_back(float(0.5 * std::cos(th)));
            m.xyz.push_back(float(0.5 * std::sin(th) * std::sin(ph)));
        }
    }
    m.xyz.insert(m.xyz.end(), {0, -0.5f, 0});
    const uint32_t south = 1 + (rings - 1) * segs;
    auto v = [&](int r, int s) { return uint32_t(1 + (r - 1) * segs + (s % segs)); };
    for (int s = 0; s < segs; ++s) m.idx.insert(m.idx.end(), {0, v(1, s + 1), v(1, s)});
    for (int r = 1; r < rings - 1; ++r)
        for (int s = 0; s < segs; ++s) {
            m.idx.insert(m.idx.end(), {v(r, s), v(r, s + 1), v(r + 1, s + 1)});
            m.idx.insert(m.idx.end(), {v(r, s), v(r + 1, s + 1), v(r + 1, s)});
        }
    for (int s = 0; s < segs; ++s) m.idx.insert(m.idx.end(), {south, v(rings - 1, s), v(rings - 1, s + 1)});
    return m;
}

Placement place(uint32_t mesh, float yaw, float scale, const float t[3]) {
    Placement p;
    p.mesh = mesh;
    float c = std::cos(yaw) * scale, s = std::sin(yaw) * scale;
    const float m[12] = {c, 0, s, t[0], 0, scale, 0, t[1], -s, 0, c, t[2]};
    std::memcpy(p.transform, m, sizeof m);
    return p;
}

void Pool::upload_all() {
    for (Mesh& m : meshes) {
        m.vb = buffer(m.xyz.data(), m.xyz.size() * 4, "soak vertices");
        m.ib = buffer(m.idx.data(), m.idx.size() * 4, "soak indices");
    }
}

bx_resource Pool::buffer(const void* data, uint64_t size, const char* name) {
    const bx_backend& be = *host->backend;
    bx_buffer_desc d;
    d.size = (std::max<uint64_t>(size, 4) + 3) & ~uint64_t(3);
    d.usage = BX_BUFFER_USAGE_STORAGE;
    d.name = name;
    bx_resource r = 0;
    check(be.create_buffer(be.user, &d, &r), "create_buffer");
    std::vector<uint8_t> padded(size_t(d.size), 0);
    std::memcpy(padded.data(), data, size_t(size));
    if (host->upload) {
        check(host->upload(host->user, r, 0, padded.data(), padded.size()), "upload");
    } else {
        void* cmd = host->begin(host->user);
        if (!cmd) throw std::runtime_error("begin failed");
        for (uint64_t off = 0; off < d.size; off += 65536)
            check(be.cmd_update_buffer(be.user, cmd, r, off, std::min<uint64_t>(65536, d.size - off),
                                       padded.data() + off),
                  "cmd_update_buffer");
        check(host->submit_wait(host->user, cmd), "submit_wait");
    }
    return r;
}

void Pool::release() {
    const bx_backend& be = *host->backend;
    for (Mesh& m : meshes) {
        be.destroy_resource(be.user, m.vb);
        be.destroy_resource(be.user, m.ib);
        m.vb = m.ib = 0;
    }
}

void Pool::aabb(const Placement& p, double lo[3], double hi[3]) const {
    const Mesh& m = meshes[p.mesh];
    for (int r = 0; r < 3; ++r) lo[r] = 1e300, hi[r] = -1e300;
    for (size_t v = 0; v + 2 < m.xyz.size(); v += 3)
        for (int r = 0; r < 3; ++r) {
            double w = double(p.transform[4 * r + 3]);
            for (int c = 0; c < 3; ++c) w += double(p.transform[4 * r + c]) * double(m.xyz[v + c]);
            lo[r] = std::min(lo[r], w);
            hi[r] = std::max(hi[r], w);
        }
}

bx_instance_id Pool::create(bx_context* ctx, const Placement& p, uint32_t flags) const {
    const Mesh& m = meshes[p.mesh];
    bx_instance_desc d;
    std::memset(&d, 0, sizeof d);
    d.flags = flags;
    d.vertex_buffer = m.vb;
    d.vertex_stride = 12;
    d.vertex_count = uint32_t(m.xyz.size() / 3);
    d.vertex_format = BX_VERTEX_FORMAT_FLOAT3;
    d.index_buffer = m.ib;
    d.index_format = BX_INDEX_FORMAT_UINT32;
    d.triangle_count = uint32_t(m.idx.size() / 3);
    std::memcpy(d.transform, p.transform, sizeof d.transform);
    float_aabb(p, d.aabb_min, d.aabb_max);
    bx_instance_id id = BX_INVALID_INSTANCE;
    check(bx_instance_create(ctx, &d, &id), "bx_instance_create", ctx);
    return id;
}

void Pool::float_aabb(const Placement& p, float lo[3], float hi[3]) const {
    double dlo[3], dhi[3];
    aabb(p, dlo, dhi);
    // One float step outwards, so that the float AABB holds every vertex.
    for (int r = 0; r < 3; ++r) {
        lo[r] = std::nextafter(float(dlo[r]), -INFINITY);
        hi[r] = std::nextafter(float(dhi[r]), INFINITY);
    }
}

void Pool::move(bx_context* ctx, const Placement& p) const {
    float lo[3], hi[3];
    float_aabb(p, lo, hi);
    check(bx_instance_set_transform(ctx, p.id, p.transform, lo, hi), "bx_instance_set_transform", ctx);
}

bx_context* make_context(const bxc::GpuHost& host, const float center[3], const Budgets& b) {
    bx_context_desc desc;
    bx_context_desc_defaults(&desc);
    desc.backend = host.backend;
    for (int k = 0; k < 3; ++k) desc.center[k] = center[k];
    desc.cascade_count = kCascades;
    for (uint32_t c = 0; c < kCascades; ++c) {
        desc.cascades[c].voxel_size = b.voxel * float(1u << c);
        desc.cascades[c].flags = BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC;
    }
    desc.max_instances = kMaxInstances;
    desc.max_triangles_per_update = b.max_triangles;
    desc.max_references_per_update = b.max_references;
    desc.max_bricks_per_update = b.max_bricks;
    desc.atlas_brick_capacity = b.atlas;
    bx_context* ctx = nullptr;
    char message[512] = {0};
    bx_result r = bx_context_create(&desc, &ctx, message, sizeof message);
    if (r != BX_OK) throw std::runtime_error(std::string("bx_context_create: ") + bx_result_name(r) + ": " + message);
    return ctx;
}

bx_update_stats Runner::stats(bx_context* ctx) {
    bx_update_stats s;
    std::memset(&s, 0, sizeof s);
    check(bx_read_stats(ctx, &s), "bx_read_stats", ctx);
    return s;
}

bx_delayed_stats Runner::cascade_stats(bx_context* ctx) {
    bx_delayed_stats d;
    check(bx_get_stats(ctx, 0, &d), "bx_get_stats", ctx);
    return d;
}

double Runner::update(bx_context* ctx, uint32_t mask, bx_profile* profile) {
    const bx_backend& be = *host.backend;
    if (profile && !timestamps) throw std::runtime_error("a per-pass profile needs GPU timestamps");
    if (profile) check(bx_profile_begin(ctx, kProfileFirstQuery, kProfileQueries), "bx_profile_begin", ctx);
    void* cmd = host.begin(host.user);
    if (!cmd) throw std::runtime_error("begin failed");
    if (timestamps) check(be.cmd_timestamp(be.user, cmd, kQueryBegin), "cmd_timestamp");
    if (mask)
        check(bx_update_cascades(ctx, cmd, mask), "bx_update_cascades", ctx);
    else
        check(bx_update(ctx, cmd), "bx_update", ctx);
    if (timestamps) check(be.cmd_timestamp(be.user, cmd, kQueryEnd), "cmd_timestamp");
    auto t0 = std::chrono::steady_clock::now();
    check(host.submit_wait(host.user, cmd), "submit_wait");
    double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!timestamps) return wall;
    uint64_t ns[2] = {0, 0};
    check(be.read_timestamps(be.user, kQueryBegin, 2, ns), "read_timestamps");
    if (profile) check(bx_profile_end(ctx, profile), "bx_profile_end", ctx);
    return double(ns[1] - ns[0]) * 1e-6;
}

uint32_t Runner::drain(bx_context* ctx, uint32_t max_updates, bx_update_stats* last) {
    for (uint32_t u = 1; u <= max_updates; ++u) {
        update(ctx);
        bx_update_stats s = stats(ctx);
        if (last) *last = s;
        if (!deferred(s)) return u;
    }
    return max_updates + 1;
}

void UpdateLedger::account(uint32_t frame, const bx_update_stats& s, const bx_delayed_stats& d) {
    ++updates;
    if (Runner::deferred(s)) ++deferred_updates;
    for (uint32_t c = 0; c < kCascades; ++c) {
        if (d.cascades[c].pending) {
            if (pending[c]++ == 0) run_start[c] = frame;
        } else {
            close_run(c);
        }
    }
}

void UpdateLedger::close_run(uint32_t c) {
    if (pending[c] > max_pending) {
        max_pending = pending[c];
        max_pending_cascade = c;
        max_pending_frame = run_start[c];
    }
    pending[c] = 0;
}

bool UpdateLedger::finish() {
    bool still_pending = false;
    for (uint32_t c = 0; c < kCascades; ++c) {
        still_pending |= pending[c] > 0;
        close_run(c);
    }
    return still_pending;
}

std::string num(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream o;
    o.precision(6);
    o << v;
    return o.str();
}

}  // namespace bxlab
