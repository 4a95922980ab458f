// soak_world.h - what the soak's scenario (soak_scenario.h) and checker (soak_checker.h) share: the mesh
// pool on the GPU, placements of its meshes, the contexts' budgets, one update submitted and waited for,
// and the ledger of deferred work over the updates.
#ifndef BRIXEL_LAB_SOAK_WORLD_H
#define BRIXEL_LAB_SOAK_WORLD_H

#include <cstdint>
#include <string>
#include <vector>

#include "brixel/brixel.h"
#include "brixel_conformance/bake.h"
#include "brixel_conformance/scene.h"

namespace bxlab {

const uint32_t kCascades = 3;
const uint32_t kMaxInstances = 64;  // the soak's contexts' bx_context_desc.max_instances

// A mesh of the pool: normalized to a max extent of 1 (object units), centred at the origin.
struct Mesh {
    std::string name;
    std::vector<float> xyz;
    std::vector<uint32_t> idx;
    bx_resource vb = 0, ib = 0;
};

Mesh normalized(const bxc::Scene& s, const std::string& name);
Mesh uv_sphere();  // diameter 1

// An instance as the scenario knows it (enough to re-create it elsewhere).
struct Placement {
    uint32_t mesh = 0;
    float transform[12];
    bx_instance_id id = BX_INVALID_INSTANCE;  // in the soak context (statics)
};

// Mesh `mesh` turned by yaw about +y, scaled uniformly and moved to t.
Placement place(uint32_t mesh, float yaw, float scale, const float t[3]);

// The meshes with their vertex and index buffers on the host's backend.
struct Pool {
    const bxc::GpuHost* host = nullptr;
    std::vector<Mesh> meshes;

    void upload_all();
    void release();
    // World AABB of a placement (as create computes it).
    void aabb(const Placement& p, double lo[3], double hi[3]) const;
    // A new instance of p in ctx (flags: BX_INSTANCE_STATIC or BX_INSTANCE_DYNAMIC).
    bx_instance_id create(bx_context* ctx, const Placement& p, uint32_t flags) const;
    // Instance p.id of ctx moved to p's transform (bx_instance_set_transform).
    void move(bx_context* ctx, const Placement& p) const;
    // The world AABB as the instance gets it: aabb's, one float step outwards.
    void float_aabb(const Placement& p, float lo[3], float hi[3]) const;

private:
    bx_resource buffer(const void* data, uint64_t size, const char* name);
};

struct Budgets {
    float voxel = 0.05f;  // of the finest cascade; each coarser one doubles it
    uint32_t max_triangles = 1u << 18;
    uint32_t max_references = 1u << 21;
    uint32_t max_bricks = 8192;
    uint32_t atlas = 16384;
};

// A context of kCascades static + dynamic cascades around center under the budgets b.
bx_context* make_context(const bxc::GpuHost& host, const float center[3], const Budgets& b);

// Updates submitted and waited for, timed with GPU timestamps where the backend has them.
struct Runner {
    const bxc::GpuHost& host;
    bool timestamps = false;

    bx_update_stats stats(bx_context* ctx);
    // The last update's per-cascade stats (bx_get_stats at latency 0: the update was waited for).
    bx_delayed_stats cascade_stats(bx_context* ctx);
    // One update (mask 0: bx_update), submitted and waited for; returns the GPU ms (or wall ms). With
    // `profile` (timestamps only), also its GPU time per pass (bx_profile_begin .. bx_profile_end; dispatches
    // beyond the query slots are counted in untimed_dispatches).
    double update(bx_context* ctx, uint32_t mask = 0, bx_profile* profile = nullptr);
    static bool deferred(const bx_update_stats& s)
    {
        return s.references_deferred > 0 || s.allocation_failures > 0 || s.triangles_deferred > 0;
    }
    // bx_update until nothing is deferred; returns the updates made (max_updates + 1 if still deferred).
    uint32_t drain(bx_context* ctx, uint32_t max_updates, bx_update_stats* last = nullptr);
};

// Deferred work over the soak context's updates: how many updates deferred, and for how many updates in a
// row each cascade's field was incomplete (its own pending flag, bx_cascade_stats.pending, whether or not
// the update included it).
struct UpdateLedger {
    uint64_t updates = 0, deferred_updates = 0;
    uint32_t pending[kCascades] = {0, 0, 0}, max_pending = 0;
    uint32_t run_start[kCascades] = {0, 0, 0};       // frame at which each cascade's open run began
    uint32_t max_pending_cascade = 0, max_pending_frame = 0;  // the longest run: its cascade and first frame

    // One update (made at frame `frame`) with its stats and its per-cascade stats.
    void account(uint32_t frame, const bx_update_stats& s, const bx_delayed_stats& d);
    // At the end: max_pending includes the runs still open; returns whether any cascade still has work.
    bool finish();

private:
    void close_run(uint32_t c);
};

// A voxel map entry that names a brick (not BX_VOXEL_EMPTY or BX_VOXEL_UNBUILT).
inline bool is_brick(uint32_t e) { return e != BX_VOXEL_EMPTY && e != BX_VOXEL_UNBUILT; }

// A figure as the soak's report writes it: 6 significant digits, "null" when not finite.
std::string num(double v);

}  // namespace bxlab

#endif
