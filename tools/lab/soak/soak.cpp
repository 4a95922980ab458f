// soak.cpp - `brixel soak` (see soak.h).
#include "soak.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "brixel/brixel.h"
#include "brixel_conformance/bake.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/stats.h"

namespace bxsoak {
namespace {

const uint32_t kCascades = 3;
const uint32_t kMaxStatic = 12;
const uint32_t kQueryBegin = 0, kQueryEnd = 1;

void check(bx_result r, const char* what, const bx_context* ctx = nullptr) {
    if (r == BX_OK) return;
    std::string msg = std::string(what) + " failed: " + bx_result_name(r);
    if (ctx && bx_context_last_error(ctx)[0]) msg += ": " + std::string(bx_context_last_error(ctx));
    throw std::runtime_error(msg);
}

// A mesh of the pool: normalized to a max extent of 1 (object units), centred at the origin.
struct Mesh {
    std::string name;
    std::vector<float> xyz;
    std::vector<uint32_t> idx;
    bx_resource vb = 0, ib = 0;
};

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

// An instance as the scenario knows it (enough to re-create it elsewhere).
struct Placement {
    uint32_t mesh = 0;
    float transform[12];
    bx_instance_id id = BX_INVALID_INSTANCE;  // in the soak context (statics)
};

Placement place(uint32_t mesh, float yaw, float scale, const float t[3]) {
    Placement p;
    p.mesh = mesh;
    float c = std::cos(yaw) * scale, s = std::sin(yaw) * scale;
    const float m[12] = {c, 0, s, t[0], 0, scale, 0, t[1], -s, 0, c, t[2]};
    std::memcpy(p.transform, m, sizeof m);
    return p;
}

struct Pool {
    const bxc::GpuHost* host = nullptr;
    std::vector<Mesh> meshes;

    void upload_all() {
        const bx_backend& be = *host->backend;
        for (Mesh& m : meshes) {
            m.vb = buffer(m.xyz.data(), m.xyz.size() * 4, "soak vertices");
            m.ib = buffer(m.idx.data(), m.idx.size() * 4, "soak indices");
        }
        (void)be;
    }
    bx_resource buffer(const void* data, uint64_t size, const char* name) {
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
    void release() {
        const bx_backend& be = *host->backend;
        for (Mesh& m : meshes) {
            be.destroy_resource(be.user, m.vb);
            be.destroy_resource(be.user, m.ib);
            m.vb = m.ib = 0;
        }
    }

    // World AABB of a placement (as create computes it).
    void aabb(const Placement& p, double lo[3], double hi[3]) const {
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
    bx_instance_id create(bx_context* ctx, const Placement& p, uint32_t flags) const {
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
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (size_t v = 0; v + 2 < m.xyz.size(); v += 3)
            for (int r = 0; r < 3; ++r) {
                double w = double(p.transform[4 * r + 3]);
                for (int c = 0; c < 3; ++c) w += double(p.transform[4 * r + c]) * double(m.xyz[v + c]);
                lo[r] = std::min(lo[r], w);
                hi[r] = std::max(hi[r], w);
            }
        for (int r = 0; r < 3; ++r) {
            d.aabb_min[r] = std::nextafter(float(lo[r]), -INFINITY);
            d.aabb_max[r] = std::nextafter(float(hi[r]), INFINITY);
        }
        bx_instance_id id = BX_INVALID_INSTANCE;
        check(bx_instance_create(ctx, &d, &id), "bx_instance_create", ctx);
        return id;
    }
};

struct Budgets {
    float voxel = 0.05f;
    uint32_t max_triangles = 1u << 18;
    uint32_t max_references = 1u << 21;
    uint32_t max_bricks = 8192;
    uint32_t atlas = 16384;
};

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
    desc.max_instances = 64;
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

struct Runner {
    const bxc::GpuHost& host;
    bool timestamps = false;

    bx_update_stats stats(bx_context* ctx) {
        bx_update_stats s;
        std::memset(&s, 0, sizeof s);
        check(bx_read_stats(ctx, &s), "bx_read_stats", ctx);
        return s;
    }
    // One update (mask 0: bx_update), submitted and waited for; returns the GPU ms (or wall ms).
    double update(bx_context* ctx, uint32_t mask = 0) {
        const bx_backend& be = *host.backend;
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
        return double(ns[1] - ns[0]) * 1e-6;
    }
    static bool deferred(const bx_update_stats& s) { return s.references_deferred > 0 || s.allocation_failures > 0; }
    // bx_update until nothing is deferred; returns the updates made (max_updates + 1 if still deferred).
    uint32_t drain(bx_context* ctx, uint32_t max_updates, bx_update_stats* last = nullptr) {
        for (uint32_t u = 1; u <= max_updates; ++u) {
            update(ctx);
            bx_update_stats s = stats(ctx);
            if (last) *last = s;
            if (!deferred(s)) return u;
        }
        return max_updates + 1;
    }
};

struct Snapshot {
    std::vector<uint32_t> maps;  // kCascades * BX_CASCADE_VOXELS
    std::vector<uint8_t> atlas;
    uint32_t ab[3] = {0, 0, 0};
};

Snapshot snapshot(bx_context* ctx) {
    Snapshot s;
    s.maps.resize(size_t(kCascades) * BX_CASCADE_VOXELS);
    for (uint32_t c = 0; c < kCascades; ++c)
        check(bx_read_voxel_map(ctx, c, s.maps.data() + size_t(c) * BX_CASCADE_VOXELS), "bx_read_voxel_map", ctx);
    s.atlas.resize(size_t(bx_atlas_bytes(ctx)));
    check(bx_read_atlas(ctx, s.atlas.data(), s.atlas.size()), "bx_read_atlas", ctx);
    bx_trace_resources res;
    check(bx_get_trace_resources(ctx, &res), "bx_get_trace_resources", ctx);
    for (int k = 0; k < 3; ++k) s.ab[k] = res.atlas_bricks[k];
    return s;
}

bool is_brick(uint32_t e) { return e != BX_VOXEL_EMPTY && e != BX_VOXEL_UNBUILT; }

void brick_bytes(const Snapshot& s, uint32_t b, uint8_t out[BX_BRICK_SAMPLES]) {
    for (uint32_t z = 0; z < BX_BRICK_RES; ++z)
        for (uint32_t y = 0; y < BX_BRICK_RES; ++y)
            for (uint32_t x = 0; x < BX_BRICK_RES; ++x) {
                uint64_t t = bx_atlas_texel_index(s.ab, b, x, y, z);
                out[(z * BX_BRICK_RES + y) * BX_BRICK_RES + x] = t < s.atlas.size() ? s.atlas[t] : 0;
            }
}

std::string num(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream o;
    o.precision(6);
    o << v;
    return o.str();
}

struct CheckRecord {
    uint32_t frame = 0, drain_updates = 0, reference_updates = 0;
    uint64_t mismatched = 0, leaked = 0, double_owned = 0;
    uint64_t mismatched_per_cascade[kCascades] = {0, 0, 0};
    uint32_t statics = 0, dynamics = 0, bricks_in_use = 0, owned = 0;
    bool drain_incomplete = false, check_update_deferred = false, reference_deferred = false;
    float center[3] = {0, 0, 0};
    std::string first_mismatch;  // "cascade c voxel (x,y,z): ..."
    int64_t reference_repeat_diff = -1, soak_vs_repeat_diff = -1;  // diagnostics when mismatched (-1: not run)
};

}  // namespace

SoakResult run_soak(const bxc::GpuHost& host, const SoakOptions& opt, std::ostream& out, std::ostream& log) {
    auto wall0 = std::chrono::steady_clock::now();
    const bx_backend& be = *host.backend;
    bx_backend_caps caps;
    std::memset(&caps, 0, sizeof caps);
    check(be.get_caps(be.user, &caps), "get_caps");
    Runner run{host, caps.timestamps && be.cmd_timestamp && be.read_timestamps};
    auto validation = [&]() { return host.validation_messages ? host.validation_messages(host.user) : 0u; };
    const uint32_t validation0 = validation();

    // ---- Mesh pool -----------------------------------------------------------------------------
    Pool pool;
    pool.host = &host;
    pool.meshes.push_back(normalized(bxc::load_scene(opt.data_dir + "/bunny.obj"), "bunny"));
    pool.meshes.push_back(normalized(bxc::load_scene(opt.data_dir + "/teapot.obj"), "teapot"));
    pool.meshes.push_back(uv_sphere());
    pool.upload_all();
    const uint32_t kSphere = 2;

    // The bunny (unit extent at scale 1) spans ~20 finest voxels.
    Budgets ample;
    ample.voxel = 1.0f / 20.0f;
    const float v = ample.voxel;

    std::mt19937_64 rng(opt.seed);
    auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
    auto pick = [&](uint32_t n) { return uint32_t(std::uniform_int_distribution<uint32_t>(0, n - 1)(rng)); };

    const float home[3] = {0, 0, 0};
    // Static instances live in a box of +-4.5 world units (90 finest voxels) around home.
    auto random_static = [&]() {
        uint32_t mesh = pick(3);
        float t[3] = {float(uni(-4.5, 4.5)), float(uni(-1.5, 1.5)), float(uni(-4.5, 4.5))};
        return place(mesh, float(uni(0, 2 * M_PI)), float(uni(0.6, 1.3)), t);
    };
    std::vector<Placement> statics;
    const uint32_t initial = 7;
    for (uint32_t i = 0; i < initial; ++i) statics.push_back(random_static());
    // The first one sits at the centre, so the finest cascade holds a bunny from the start.
    {
        const float t[3] = {0, 0, 0};
        statics[0] = place(0, 0.3f, 1.0f, t);
    }

    // ---- Timings on a separate context of the initial static scene (ample budget) ------------------
    log << "soak: timing context (" << statics.size() << " static instances)\n";
    std::vector<double> full, nochange, scroll, dynamic;
    uint32_t full_bricks = 0, max_cascade_bricks = 0;
    for (int rep = 0; rep < 5; ++rep) {
        bx_context* ctx = make_context(host, home, ample);
        for (const Placement& p : statics) pool.create(ctx, p, BX_INSTANCE_STATIC);
        full.push_back(run.update(ctx));
        bx_update_stats s = run.stats(ctx);
        if (Runner::deferred(s)) log << "soak: warning: the full build deferred work with an ample budget\n";
        if (rep == 0) {
            full_bricks = s.bricks_in_use;
            std::vector<uint32_t> map(BX_CASCADE_VOXELS);
            for (uint32_t c = 0; c < kCascades; ++c) {
                check(bx_read_voxel_map(ctx, c, map.data()), "bx_read_voxel_map", ctx);
                uint32_t n = uint32_t(std::count_if(map.begin(), map.end(), is_brick));
                max_cascade_bricks = std::max(max_cascade_bricks, n);
            }
        }
        if (rep == 4) {
            for (int k = 0; k < 6; ++k) {  // the first no-change update after the stats may still clean up
                double ms = run.update(ctx);
                run.stats(ctx);
                if (k >= 1) nochange.push_back(ms);
            }
            float c[3] = {home[0], home[1], home[2]};
            for (int k = 0; k < 5; ++k) {
                c[0] += (k % 2 ? -v : v);
                check(bx_set_center(ctx, c), "bx_set_center", ctx);
                scroll.push_back(run.update(ctx));
                run.stats(ctx);
                run.update(ctx);  // settle
                run.stats(ctx);
            }
            for (int k = 0; k < 6; ++k) {
                const float t[3] = {float(0.3 * k - 0.8), 0.1f, 0.2f};
                pool.create(ctx, place(kSphere, 0, 0.4f, t), BX_INSTANCE_DYNAMIC);
                double ms = run.update(ctx);
                run.stats(ctx);
                if (k >= 1) dynamic.push_back(ms);
            }
        }
        bx_context_destroy(ctx);
    }
    const double full_ms = bxc::median(full), nochange_ms = bxc::median(nochange), scroll_ms = bxc::median(scroll),
                 dynamic_ms = bxc::median(dynamic);

    // ---- The soak context: small brick budget, atlas for everything ---------------------------------
    Budgets small = ample;
    small.max_bricks = std::max<uint32_t>(64, full_bricks / 3);  // a third of a full bake (all cascades)
    // 3x what the largest static scene needs (kMaxStatic instances, scaled from the initial ones) plus dynamics.
    small.atlas = std::max<uint32_t>(4096, 3 * (full_bricks * kMaxStatic / initial + 2000));
    ample.atlas = small.atlas;
    ample.max_bricks = small.atlas;
    log << "soak: full bake " << full_bricks << " bricks (largest cascade " << max_cascade_bricks
        << "); max_bricks_per_update " << small.max_bricks << ", atlas " << small.atlas << " bricks\n";

    const float first_center[3] = {home[0], home[1], home[2]};
    bx_context* ctx = make_context(host, first_center, small);
    for (Placement& p : statics) p.id = pool.create(ctx, p, BX_INSTANCE_STATIC);

    float center[3] = {first_center[0], first_center[1], first_center[2]};
    float before_teleport[3] = {0, 0, 0};
    bool away = false;
    uint32_t next_teleport = 150 + pick(300);
    uint64_t deferred_updates = 0, total_updates = 0, creates = 0, deletes = 0, moves = 0, teleports = 0;
    uint32_t pending[kCascades] = {0, 0, 0}, max_pending = 0;
    std::vector<CheckRecord> checks;
    uint64_t mismatched = 0, leaked = 0, double_owned = 0;
    uint32_t n_dynamic = 1;

    auto account = [&](uint32_t mask, const bx_update_stats& s) {
        ++total_updates;
        bool d = Runner::deferred(s);
        if (d) ++deferred_updates;
        // Stats are per update (all cascades in it): a deferral is charged to every cascade the update held.
        for (uint32_t c = 0; c < kCascades; ++c) {
            if (!(mask & (1u << c))) continue;
            if (d) {
                ++pending[c];
            } else {
                max_pending = std::max(max_pending, pending[c]);
                pending[c] = 0;
            }
        }
    };

    auto dynamic_placements = [&](uint32_t frame) {
        std::vector<Placement> dyn;
        for (uint32_t k = 0; k < n_dynamic; ++k) {
            double ph = 0.013 * frame + 2.1 * k;
            float t[3] = {center[0] + float(1.2 * std::cos(ph) * (1 + k)), center[1] + float(0.4 * std::sin(3 * ph)),
                          center[2] + float(1.2 * std::sin(ph) * (1 + k))};
            dyn.push_back(place(k == 0 ? kSphere : 1u, float(ph), k == 0 ? 0.4f : 0.35f, t));
        }
        return dyn;
    };

    auto run_check = [&](uint32_t frame, const std::vector<Placement>& dyn) {
        CheckRecord rec;
        rec.frame = frame;
        std::memcpy(rec.center, center, sizeof center);
        // Drain: everything deferred is finished (counted as frames).
        uint32_t drained = 0;
        bool done = false;
        for (; drained < 16 && !done;) {
            run.update(ctx);
            ++drained;
            bx_update_stats s = run.stats(ctx);
            account((1u << kCascades) - 1, s);
            done = !Runner::deferred(s);
        }
        rec.drain_updates = drained;
        rec.drain_incomplete = !done;
        // This frame's dynamic instances again, for the check update.
        for (const Placement& p : dyn) pool.create(ctx, p, BX_INSTANCE_DYNAMIC);
        run.update(ctx);
        bx_update_stats s = run.stats(ctx);
        account((1u << kCascades) - 1, s);
        rec.check_update_deferred = Runner::deferred(s);
        rec.bricks_in_use = s.bricks_in_use;
        Snapshot a = snapshot(ctx);

        // Reference: created at the first centre, moved here in one jump, the same instances, ample budget.
        bx_context* ref = make_context(host, first_center, ample);
        check(bx_set_center(ref, center), "bx_set_center", ref);
        for (const Placement& p : statics) pool.create(ref, p, BX_INSTANCE_STATIC);
        for (const Placement& p : dyn) pool.create(ref, p, BX_INSTANCE_DYNAMIC);
        run.update(ref);
        bx_update_stats rs = run.stats(ref);
        rec.reference_updates = 1;
        rec.reference_deferred = Runner::deferred(rs);
        if (rec.reference_deferred) rec.reference_updates += run.drain(ref, 15);
        Snapshot b = snapshot(ref);
        bx_context_destroy(ref);

        uint8_t ba[BX_BRICK_SAMPLES], bb[BX_BRICK_SAMPLES];
        std::unordered_map<uint32_t, uint32_t> owners;
        for (uint32_t c = 0; c < kCascades; ++c) {
            const uint32_t* ma = a.maps.data() + size_t(c) * BX_CASCADE_VOXELS;
            const uint32_t* mb = b.maps.data() + size_t(c) * BX_CASCADE_VOXELS;
            for (uint32_t i = 0; i < BX_CASCADE_VOXELS; ++i) {
                if (is_brick(ma[i])) ++owners[ma[i]];
                uint64_t bad = 0;
                std::string what;
                if (is_brick(ma[i]) != is_brick(mb[i]) || (!is_brick(ma[i]) && ma[i] != mb[i])) {
                    bad = BX_BRICK_SAMPLES;
                    auto cls = [](uint32_t e) {
                        return std::string(e == BX_VOXEL_EMPTY ? "EMPTY" : e == BX_VOXEL_UNBUILT ? "UNBUILT" : "brick");
                    };
                    what = "soak " + cls(ma[i]) + ", reference " + cls(mb[i]);
                } else if (is_brick(ma[i])) {
                    brick_bytes(a, ma[i], ba);
                    brick_bytes(b, mb[i], bb);
                    int first = -1;
                    for (uint32_t k = 0; k < BX_BRICK_SAMPLES; ++k)
                        if (ba[k] != bb[k]) {
                            ++bad;
                            if (first < 0) first = int(k);
                        }
                    if (bad)
                        what = std::to_string(bad) + " of 512 brixels differ, first sample (" +
                               std::to_string(first % 8) + "," + std::to_string(first / 8 % 8) + "," +
                               std::to_string(first / 64) + "): soak code " + std::to_string(ba[first]) +
                               ", reference code " + std::to_string(bb[first]) + " (bricks " +
                               std::to_string(ma[i]) + " / " + std::to_string(mb[i]) + ")";
                }
                if (bad) {
                    rec.mismatched += bad;
                    rec.mismatched_per_cascade[c] += bad;
                    if (rec.first_mismatch.empty()) {
                        const uint32_t R = BX_CASCADE_RES;
                        rec.first_mismatch = "cascade " + std::to_string(c) + " voxel (" + std::to_string(i % R) +
                                             "," + std::to_string(i / R % R) + "," + std::to_string(i / (R * R)) +
                                             "): " + what;
                        // Gap (in voxels of this cascade, per axis max) between the voxel and each dynamic
                        // instance's AABB: <= 1/7 means the voxel is under it (AABB grown by one brixel).
                        bx_cascade_info info;
                        check(bx_get_cascade_info(ctx, c, &info), "bx_get_cascade_info", ctx);
                        const float gmin[3] = {info.grid_min.x, info.grid_min.y, info.grid_min.z};
                        const uint32_t vi[3] = {i % R, i / R % R, i / (R * R)};
                        for (const Placement& p : dyn) {
                            double lo[3], hi[3], gap = 0;
                            pool.aabb(p, lo, hi);
                            for (int k = 0; k < 3; ++k) {
                                double a0 = gmin[k] + vi[k] * info.voxel_size, a1 = a0 + info.voxel_size;
                                gap = std::max(gap, std::max(lo[k] - a1, a0 - hi[k]) / info.voxel_size);
                            }
                            rec.first_mismatch += "; gap to dynamic " + pool.meshes[p.mesh].name + " AABB " +
                                                  num(gap) + " voxels";
                        }
                    }
                }
            }
        }
        if (rec.mismatched > 0) {
            // Diagnostics: is a fresh bake repeatable, and does a fresh bake under the soak's budget agree?
            auto fresh = [&](const Budgets& bud) {
                bx_context* r2 = make_context(host, first_center, bud);
                check(bx_set_center(r2, center), "bx_set_center", r2);
                for (const Placement& p : statics) pool.create(r2, p, BX_INSTANCE_STATIC);
                for (const Placement& p : dyn) pool.create(r2, p, BX_INSTANCE_DYNAMIC);
                run.update(r2);
                Snapshot sn = snapshot(r2);
                bx_context_destroy(r2);
                return sn;
            };
            auto diff = [&](const Snapshot& x, const Snapshot& y) {
                uint64_t n = 0;
                uint8_t bx_[BX_BRICK_SAMPLES], by_[BX_BRICK_SAMPLES];
                for (size_t i = 0; i < x.maps.size(); ++i) {
                    uint32_t ex = x.maps[i], ey = y.maps[i];
                    if (is_brick(ex) != is_brick(ey) || (!is_brick(ex) && ex != ey)) {
                        n += BX_BRICK_SAMPLES;
                    } else if (is_brick(ex)) {
                        brick_bytes(x, ex, bx_);
                        brick_bytes(y, ey, by_);
                        for (uint32_t k = 0; k < BX_BRICK_SAMPLES; ++k) n += bx_[k] != by_[k];
                    }
                }
                return n;
            };
            Snapshot again = fresh(ample);
            rec.reference_repeat_diff = int64_t(diff(b, again));
            rec.soak_vs_repeat_diff = int64_t(diff(a, again));
            log << "soak:   diagnostics: fresh bake vs a second fresh bake: " << rec.reference_repeat_diff
                << " brixels differ; soak vs the second fresh bake: " << rec.soak_vs_repeat_diff << "\n";
        }
        rec.owned = uint32_t(owners.size());
        for (const auto& o : owners)
            if (o.second > 1) ++rec.double_owned;
        rec.leaked = rec.bricks_in_use > rec.owned ? rec.bricks_in_use - rec.owned : 0;
        rec.statics = uint32_t(statics.size());
        rec.dynamics = uint32_t(dyn.size());
        mismatched += rec.mismatched;
        leaked += rec.leaked;
        double_owned += rec.double_owned;
        log << "soak: check at frame " << frame << ": mismatched " << rec.mismatched << ", leaked " << rec.leaked
            << ", double owned " << rec.double_owned << ", bricks " << rec.bricks_in_use << " (drain "
            << rec.drain_updates << " updates" << (rec.check_update_deferred ? ", check update deferred" : "")
            << (rec.reference_deferred ? ", reference deferred" : "") << ")"
            << (rec.first_mismatch.empty() ? "" : "; first: " + rec.first_mismatch) << "\n";
        checks.push_back(rec);
    };

    // Debugging knobs (environment): BRIXEL_SOAK_CHECK_EVERY=N checks every N frames; BRIXEL_SOAK_NO_DYNAMIC=1
    // leaves the dynamic instances out, BRIXEL_SOAK_FIXED_CENTER=1 keeps the centre still (the random draws stay
    // the same).
    uint32_t check_every = opt.check_every;
    if (const char* e = std::getenv("BRIXEL_SOAK_CHECK_EVERY")) check_every = std::max(1, std::atoi(e));
    const bool no_dynamic = std::getenv("BRIXEL_SOAK_NO_DYNAMIC") != nullptr;
    const bool fixed_center = std::getenv("BRIXEL_SOAK_FIXED_CENTER") != nullptr;  // the centre never moves
    log << "soak: " << opt.frames << " frames, seed " << opt.seed << "\n";
    for (uint32_t frame = 1; frame <= opt.frames; ++frame) {
        // Static changes.
        double r = uni(0, 1);
        if (r < 0.03 && statics.size() < kMaxStatic) {
            Placement p = random_static();
            p.id = pool.create(ctx, p, BX_INSTANCE_STATIC);
            statics.push_back(p);
            ++creates;
        } else if (r < 0.05 && !statics.empty()) {
            uint32_t k = pick(uint32_t(statics.size()));
            check(bx_instance_destroy(ctx, statics[k].id), "bx_instance_destroy", ctx);
            statics.erase(statics.begin() + k);
            ++deletes;
        } else if (r < 0.08 && !statics.empty()) {
            uint32_t k = pick(uint32_t(statics.size()));
            check(bx_instance_destroy(ctx, statics[k].id), "bx_instance_destroy", ctx);
            Placement p = statics[k];
            for (int a = 0; a < 3; ++a) p.transform[4 * a + 3] += float(uni(-0.4, 0.4));
            p.id = pool.create(ctx, p, BX_INSTANCE_STATIC);
            statics.erase(statics.begin() + k);
            statics.push_back(p);  // order of creation, as the reference gets them
            ++moves;
        }
        // Centre: a small step (0..1 finest voxel), pulled back towards where it wanders around; teleports.
        if (frame == next_teleport) {
            ++teleports;
            if (away && uni(0, 1) < 0.6) {
                std::memcpy(center, before_teleport, sizeof center);
                away = false;
            } else {
                if (!away) std::memcpy(before_teleport, center, sizeof center);
                double ang = uni(0, 2 * M_PI), dist = v * uni(70, 100);
                center[0] += float(dist * std::cos(ang));
                center[2] += float(dist * std::sin(ang));
                away = true;
            }
            next_teleport = frame + 250 + pick(100);
        } else {
            double len = v * uni(0, 1), th = uni(0, M_PI), ph = uni(0, 2 * M_PI);
            center[0] += float(len * std::sin(th) * std::cos(ph));
            center[1] += float(len * std::cos(th) * 0.3);
            center[2] += float(len * std::sin(th) * std::sin(ph));
        }
        if (fixed_center) std::memcpy(center, first_center, sizeof center);
        check(bx_set_center(ctx, center), "bx_set_center", ctx);
        // Dynamic instances: 1-2, moving.
        if (frame % 97 == 0) n_dynamic = 1 + pick(2);
        std::vector<Placement> dyn = dynamic_placements(frame);
        if (no_dynamic) dyn.clear();
        for (const Placement& p : dyn) pool.create(ctx, p, BX_INSTANCE_DYNAMIC);
        uint32_t mask = bx_time_slice_dynamic(ctx, frame);
        run.update(ctx, mask);
        account(mask, run.stats(ctx));

        if (frame % check_every == 0 || frame == opt.frames) run_check(frame, dyn);
        if (frame % 250 == 0)
            log << "soak: frame " << frame << ", " << statics.size() << " statics, deferred updates "
                << deferred_updates << ", "
                << std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() << " s\n";
    }
    for (uint32_t c = 0; c < kCascades; ++c) max_pending = std::max(max_pending, pending[c]);
    bool still_pending = false;
    for (uint32_t c = 0; c < kCascades; ++c) still_pending |= pending[c] > 0;
    bx_context_destroy(ctx);
    pool.release();
    const uint32_t validation_errors = validation() - validation0;
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    // ---- Report ------------------------------------------------------------------------------------
    const double r_nochange = full_ms > 0 ? nochange_ms / full_ms : NAN, r_scroll = full_ms > 0 ? scroll_ms / full_ms : NAN;
    std::ostringstream j;
    j << "{\n  \"frames\": " << opt.frames << ",\n  \"checks\": " << checks.size()
      << ",\n  \"mismatched_brixels\": " << mismatched << ",\n  \"leaked_bricks\": " << leaked
      << ",\n  \"double_owned_bricks\": " << double_owned << ",\n  \"validation_errors\": " << validation_errors
      << ",\n  \"deferred_updates\": " << deferred_updates << ",\n  \"max_pending_frames\": " << max_pending
      << ",\n  \"timings_ms\": {\"full_build\": " << num(full_ms) << ", \"nochange_update\": " << num(nochange_ms)
      << ", \"scroll_1_voxel\": " << num(scroll_ms) << ", \"dynamic_update\": " << num(dynamic_ms) << "},\n"
      << "  \"seed\": " << opt.seed << ",\n  \"device\": " << bxc::json_quote(host.device_name.empty() ? caps.device_name : host.device_name)
      << ",\n  \"gpu_timestamps\": " << (run.timestamps ? "true" : "false")
      << ",\n  \"ratio_nochange_full\": " << num(r_nochange) << ",\n  \"ratio_scroll_full\": " << num(r_scroll)
      << ",\n  \"updates\": " << total_updates << ",\n  \"pending_at_end\": " << (still_pending ? "true" : "false")
      << ",\n  \"static_creates\": " << creates << ",\n  \"static_deletes\": " << deletes
      << ",\n  \"static_moves\": " << moves << ",\n  \"teleports\": " << teleports
      << ",\n  \"config\": {\"cascades\": " << kCascades << ", \"voxel_sizes\": [" << num(v) << ", " << num(2 * v)
      << ", " << num(4 * v) << "], \"max_bricks_per_update\": " << small.max_bricks
      << ", \"atlas_brick_capacity\": " << small.atlas << ", \"full_build_bricks\": " << full_bricks
      << ", \"largest_cascade_bricks\": " << max_cascade_bricks << "},\n  \"wall_s\": " << num(wall_s)
      << ",\n  \"check_details\": [";
    for (size_t i = 0; i < checks.size(); ++i) {
        const CheckRecord& c = checks[i];
        j << (i ? "," : "") << "\n    {\"frame\": " << c.frame << ", \"mismatched_brixels\": " << c.mismatched
          << ", \"mismatched_per_cascade\": [" << c.mismatched_per_cascade[0] << ", " << c.mismatched_per_cascade[1]
          << ", " << c.mismatched_per_cascade[2] << "], \"leaked_bricks\": " << c.leaked
          << ", \"double_owned_bricks\": " << c.double_owned << ", \"bricks_in_use\": " << c.bricks_in_use
          << ", \"owned_bricks\": " << c.owned << ", \"static_instances\": " << c.statics
          << ", \"dynamic_instances\": " << c.dynamics << ", \"drain_updates\": " << c.drain_updates
          << ", \"drain_incomplete\": " << (c.drain_incomplete ? "true" : "false")
          << ", \"check_update_deferred\": " << (c.check_update_deferred ? "true" : "false")
          << ", \"reference_updates\": " << c.reference_updates << ", \"center\": [" << num(c.center[0]) << ", "
          << num(c.center[1]) << ", " << num(c.center[2]) << "], \"first_mismatch\": " << bxc::json_quote(c.first_mismatch)
          << ", \"reference_repeat_diff\": " << c.reference_repeat_diff << ", \"soak_vs_repeat_diff\": " << c.soak_vs_repeat_diff
          << "}";
    }
    j << "\n  ]\n}\n";

    auto pf = [](bool ok) { return ok ? "PASS" : "FAIL"; };
    out << "brixel soak: " << opt.frames << " frames, seed " << opt.seed << ", " << checks.size() << " checks, "
        << num(wall_s) << " s on " << (host.device_name.empty() ? caps.device_name : host.device_name) << "\n";
    out << "  " << pf(mismatched == 0) << " mismatched_brixels   " << mismatched << " (bound 0)\n";
    out << "  " << pf(leaked == 0) << " leaked_bricks        " << leaked << " (bound 0)\n";
    out << "  " << pf(double_owned == 0) << " double_owned_bricks  " << double_owned << " (bound 0)\n";
    out << "  " << pf(validation_errors == 0) << " validation_errors    " << validation_errors << " (bound 0)\n";
    out << "  " << pf(deferred_updates > 0) << " deferred_updates     " << deferred_updates << " of " << total_updates
        << " updates (bound > 0)\n";
    out << "  " << pf(max_pending <= 8) << " max_pending_frames   " << max_pending << " (bound <= 8)\n";
    out << "  timings_ms (GPU" << (run.timestamps ? " timestamps" : ", wall clock") << ", medians of 5): full_build "
        << num(full_ms) << ", nochange_update " << num(nochange_ms) << ", scroll_1_voxel " << num(scroll_ms)
        << ", dynamic_update " << num(dynamic_ms) << "\n";
    out << "  " << pf(r_nochange <= 0.05) << " nochange / full      " << num(r_nochange) << " (bound <= 0.05)\n";
    out << "  " << pf(r_scroll <= 0.15) << " scroll / full        " << num(r_scroll) << " (bound <= 0.15)\n";

    SoakResult res;
    res.json = j.str();
    res.correct = mismatched == 0 && leaked == 0 && double_owned == 0 && validation_errors == 0;
    return res;
}

}  // namespace bxsoak
