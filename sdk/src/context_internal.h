// context_internal.h - the context's private state, shared by the core's .cpp files.
#ifndef BX_CONTEXT_INTERNAL_H
#define BX_CONTEXT_INTERNAL_H

#include <map>
#include <memory_resource>
#include <new>
#include <string>
#include <vector>

#include "brixel/brixel.h"
#include "pass_constants.h"

// One resource of the context: its backend handle and size.
struct bx_buffer_slot {
    bx_resource handle = 0;
    uint64_t bytes = 0;
};

struct bx_invalidation {
    float aabb_min[3], aabb_max[3];  // world
    uint32_t instance_flags;         // BX_INSTANCE_STATIC or BX_INSTANCE_DYNAMIC: which cascades it concerns
};

// A cascade's placement. Triangles and samples are computed in the cascade's anchored voxel frame:
// world = frame_min + a * voxel_size for frame coordinates a, frame_min = (float)(anchor * voxel_size). The grid's logical voxel 0 is frame voxel
// origin; moving the centre moves origin by whole voxels, so every brick keeps its frame coordinates and
// its content: scrolling copies nothing, and a cascade that reached the same place by scrolling holds the
// same bricks as one baked there from scratch with the same anchor.
struct bx_cascade_state {
    bx_cascade_desc desc{};
    int64_t anchor[3] = {0, 0, 0};       // world voxel index of the frame's voxel 0
    double frame_min[3] = {0, 0, 0};     // (float)(anchor * voxel_size): world position of frame voxel 0
    int64_t origin[3] = {0, 0, 0};       // logical voxel 0 in the frame (voxels)
    int64_t first_origin[3] = {0, 0, 0}; // origin when the frame was anchored: storage starts untwisted
    float grid_min[3] = {0, 0, 0};       // world position of logical voxel (0,0,0)
    uint32_t voxel_offset[3] = {0, 0, 0};// toroidal offset: (origin - first_origin) & 63
    // World AABBs of instances created or deleted (and of dynamic instances this cascade baked) since the
    // cascade's last update: their voxels are invalidated by its next update. Past
    // max(64, 2 x live instances) boxes the cascade is cleared instead.
    std::vector<bx_invalidation> invalidations;
    bool maybe_pending = false;  // its last build may have left work (cleared by bx_read_stats / bx_get_stats)
    uint64_t last_direct_build = 0;  // number of the last update that built it directly (not gated)
};

// An instance a cascade's build reads, and where its triangles start in the build's triangle order.
struct bx_culled_instance {
    const bx_instance_desc* desc;
    uint32_t triangle_offset;
};

// Host memory an update works in, kept by the context between updates: each update borrows it (cleared,
// with the capacity earlier updates grew) and gives it back, so an update makes no host allocation once
// the ones before it needed as much (update.cpp; fault_test HostAllocations).
struct bx_update_scratch {
    std::vector<int64_t> slabs[BX_MAX_CASCADES];                  // voxel ranges a scroll exposes
    std::vector<bx_culled_instance> culled[BX_MAX_CASCADES];     // the instances each build reads
    std::vector<bx_invalidation> invalidations[BX_MAX_CASCADES];  // the plan's copies of the cascades' lists
    std::vector<uint32_t> gate_table;   // a gated update's group counts, 4 uints per dispatch
    std::vector<uint32_t> split_table;  // a split build's argument table of levels 2 and 3
};

// Set origin, voxel_offset and grid_min of a cascade for a centre (world).
void bx_place_cascade(bx_cascade_state& cs, const float center[3]);
// The tracer's view of cascade `index` placed as `cs` (what updates upload and bx_get_cascade_info returns).
bx_cascade_info bx_cascade_info_of(const bx_cascade_state& cs, uint32_t index);
// Anchor a cascade's frame at the lattice point nearest `center` and place the grid.
void bx_anchor_cascade(bx_cascade_state& cs, const float center[3]);
// The frame anchor (world voxel index of frame voxel 0) that `center` calls for, per axis.
int64_t bx_anchor_for(double center, double voxel_size);

// Frames are anchored on a lattice of this many voxels: the anchor is the lattice point nearest the centre,
// a pure function of the centre, so two contexts at the same centre share the frame (and the bricks);
// frame coordinates stay within ~300 voxels (float ulp <= 3e-5 voxel). Crossing to another lattice cell
// re-anchors and rebuilds the cascade.
#define BX_ANCHOR_LATTICE_VOXELS 512

// Every GPU buffer of a context, once: X(member, usage bits, what it holds as bx_gpu_memory counts it:
// bx_buffer_kind below without its BX_KIND_ prefix). The buffer's
// debug name is "brixel." followed by the member's name (the cascade infos: "brixel.cascade_infos"); its
// size comes from compute_sizes (context.cpp).
#define BX_CONTEXT_BUFFERS(X)                                                               \
    X(counters, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, OTHER)                  \
    X(triangles, BX_BUFFER_USAGE_STORAGE, TRIANGLES)                                        \
    X(voxel_count, BX_BUFFER_USAGE_STORAGE, REFERENCES)                                     \
    X(voxel_ref_offset, BX_BUFFER_USAGE_STORAGE, REFERENCES)                                \
    X(voxel_cursor, BX_BUFFER_USAGE_STORAGE, REFERENCES)                                    \
    X(refs, BX_BUFFER_USAGE_STORAGE, REFERENCES)                                            \
    X(build_list, BX_BUFFER_USAGE_STORAGE, BUILD)                                           \
    X(dispatch_args, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT, BUILD)             \
    X(heavy_list, BX_BUFFER_USAGE_STORAGE, BUILD)                                           \
    X(box_scratch, BX_BUFFER_USAGE_STORAGE, BUILD)                                          \
    X(voxel_map, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, FIELD)                 \
    X(free_list, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, OTHER)                 \
    X(brick_aabbs, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, ATLAS)               \
    X(tree, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, FIELD)                      \
    X(cascade_infos, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, FIELD)             \
    X(gate_args, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT, BUILD)                 \
    X(stats_ring, BX_BUFFER_USAGE_HOST_READ, OTHER)

// Direct transform dispatches per instance of a split build, which the gate table holds (update.cpp: the
// level-1 count and the store; the counts of levels 2 and 3 are indirect, from build_args' arguments).
#define BX_SPLIT_DIRECT_TRANSFORMS 2u

// The stats ring (bx_get_stats), one slot per update in turn (update u in slot u % BX_STATS_RING_SLOTS):
// BX_STATS_SNAPSHOTS copies of the counters, then the number of the update that wrote it (low 32 bits).
// Snapshot 0 is taken at the end of the update, 1 + 2c after cascade c's invalidations, 2 + 2c after
// its build. Only made when the backend has map_buffer (0 bytes otherwise).
#define BX_STATS_SNAPSHOTS (1u + 2u * BX_MAX_CASCADES)
#define BX_STATS_SLOT_WORDS (BX_STATS_SNAPSHOTS * BX_COUNTER_COUNT + 4u)

// What the host knows of a ring slot: which update recorded it and which snapshots that update took.
struct bx_stats_slot_info {
    uint64_t update = 0;     // 0: none yet
    uint32_t mask = 0;       // the cascades the update included
    uint32_t snapshots = 0;  // bit s: snapshot s was taken
};

// What a context buffer holds (BX_CONTEXT_BUFFERS' third column), in bx_gpu_memory's terms. ATLAS: sized
// by the atlas capacity, one entry per brick slot; the entries of the bricks in use are field.
enum bx_buffer_kind { BX_KIND_FIELD, BX_KIND_ATLAS, BX_KIND_TRIANGLES, BX_KIND_REFERENCES, BX_KIND_BUILD, BX_KIND_OTHER };

// Index of each buffer in BX_CONTEXT_BUFFERS.
enum bx_context_buffer {
#define BX_BUFFER_INDEX(member, usage, kind) BX_BUFFER_##member,
    BX_CONTEXT_BUFFERS(BX_BUFFER_INDEX)
#undef BX_BUFFER_INDEX
    BX_CONTEXT_BUFFER_COUNT
};

struct bx_context {
    bx_backend backend{};
    bx_backend_caps caps{};
    bx_context_desc desc{};
    // bx_context_last_error; also set by the calls that take a const context. Its capacity is reserved
    // (bx_context()) so that storing a message never allocates: a failure is reported even without memory.
    mutable std::string last_error;
    bx_context() { last_error.reserve(kMessageCapacity); }
    static constexpr size_t kMessageCapacity = 640;

    bx_cascade_state cascades[BX_MAX_CASCADES];
    bx_update_scratch update_scratch;
    // The live instances, ordered by id (a deterministic triangle order). Their entries come from a pool
    // the context keeps (upstream: operator new, not the process's default resource), so a create after
    // a destroy, a dynamic instance every frame, reuses a freed entry instead of allocating; the pool
    // returns its memory when the context is destroyed.
    std::pmr::unsynchronized_pool_resource instance_pool{std::pmr::new_delete_resource()};
    std::pmr::map<bx_instance_id, bx_instance_desc> instances{&instance_pool};
    bx_instance_id next_id = 1;

    // GPU resources, all created at context creation (sizes from the desc's budgets).
#define BX_DECLARE_SLOT(member, usage, kind) bx_buffer_slot member;
    BX_CONTEXT_BUFFERS(BX_DECLARE_SLOT)
#undef BX_DECLARE_SLOT
    bx_resource atlas = 0;
    uint32_t atlas_bricks[3] = {0, 0, 0};
    uint64_t atlas_bytes = 0;
    bx_pipeline pipelines[BX_PASS_COUNT] = {};

    // bx_profile_begin .. bx_profile_end: the query slots used so far and the pass each one closes.
    struct Profile {
        bool active = false;
        uint32_t first_query = 0, query_count = 0, used = 0, untimed = 0;
        bool full = false;               // a recording found no room for its start: no slot is written again
        std::vector<int32_t> slot_pass;  // per used slot: the pass whose dispatch it ends, -1: a recording's start
    } profile;

    const void* stats_host = nullptr;  // the stats ring, mapped (NULL without map_buffer)
    uint64_t updates = 0;              // updates recorded: the number of the last one
    bx_stats_slot_info stats_slots[BX_STATS_RING_SLOTS];

    bool gpu_initialised = false;  // free list and voxel maps written by an update
    uint32_t last_mask = 0;        // cascades the last update included
    float center[3] = {0, 0, 0};   // centre the next update moves the cascades to (bx_set_center)
};

#define BX_INVALIDATION_CLEAR_THRESHOLD 64u

// The invalidation of an instance's world box (its AABB and flags).
bx_invalidation bx_invalidation_of(const bx_instance_desc& d);
// Record that the voxels touched by an instance's world AABB must be rebuilt by the next update.
void bx_invalidate_instance(bx_context* ctx, const bx_instance_desc& d);

// Does cascade `flags` hold instances of `instance_flags`?
inline bool bx_cascade_holds(uint32_t cascade_flags, uint32_t instance_flags)
{
    return ((cascade_flags & BX_CASCADE_STATIC) && (instance_flags & BX_INSTANCE_STATIC)) ||
           ((cascade_flags & BX_CASCADE_DYNAMIC) && (instance_flags & BX_INSTANCE_DYNAMIC));
}

// Every buffer of the context, in BX_CONTEXT_BUFFERS order, for loops that treat them alike (create,
// destroy, memory accounting).
inline void bx_context_buffers(bx_context* c, bx_buffer_slot* out[BX_CONTEXT_BUFFER_COUNT])
{
    bx_buffer_slot* all[BX_CONTEXT_BUFFER_COUNT] = {
#define BX_SLOT_ADDRESS(member, usage, kind) &c->member,
        BX_CONTEXT_BUFFERS(BX_SLOT_ADDRESS)
#undef BX_SLOT_ADDRESS
    };
    for (int i = 0; i < BX_CONTEXT_BUFFER_COUNT; ++i) out[i] = all[i];
}

// Profiling (profile.cpp): a timestamp at the start of a recording (bx_update, bx_trace) and one after
// each dispatch, while bx_profile_begin is in effect and query slots remain.
// A recording that fails gives its query slots back: the profiling state is restored unless kept.
struct bx_profile_rollback {
    explicit bx_profile_rollback(bx_context* c) : ctx(c), saved(c->profile) {}
    ~bx_profile_rollback()
    {
        if (!keep) ctx->profile = saved;
    }
    bx_profile_rollback(const bx_profile_rollback&) = delete;
    bx_profile_rollback& operator=(const bx_profile_rollback&) = delete;
    bx_context* ctx;
    bx_context::Profile saved;
    bool keep = false;  // set once the recording succeeded
};
bx_result bx_profile_recording_start(bx_context* ctx, void* cmd);
bx_result bx_profile_dispatch_end(bx_context* ctx, void* cmd, bx_pass pass);

// Store a message and return code (printf-style). Never allocates (the message is cut to the reserved
// capacity), so it also reports an allocation failure.
bx_result bx_fail(const bx_context* ctx, bx_result code, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
inline bx_result bx_ok(const bx_context* ctx)
{
    ctx->last_error.clear();
    return BX_OK;
}

bool bx_finite(float v);

// The bytes an instance's mesh reads: from vertex_offset up to the end of the last vertex's 3 floats,
// and from index_offset its 3 indices per triangle.
inline uint64_t bx_vertex_range_bytes(const bx_instance_desc& d)
{
    return (uint64_t)(d.vertex_count - 1) * d.vertex_stride + 12u;
}
inline uint64_t bx_index_range_bytes(const bx_instance_desc& d)
{
    return (uint64_t)d.triangle_count * 3u * ((uint32_t)d.index_format / 8u);
}

// BX_OK when the caller's buffer holds `bytes` bytes from `offset`, or when the backend cannot tell
// (no get_buffer_size); otherwise a failure naming `what`.
bx_result bx_check_buffer_range(const bx_context* ctx, bx_resource buffer, uint64_t offset, uint64_t bytes,
                                const char* what);

// Runs the body of an API entry point: a host allocation failure inside it returns
// BX_ERROR_OUT_OF_MEMORY with a message instead of throwing through the C API. Bodies make their
// allocations before they change the context, so such a failure changes nothing.
template <typename Body> bx_result bx_guard(const bx_context* ctx, Body&& body) noexcept
{
    try {
        return body();
    } catch (const std::bad_alloc&) {
        return bx_fail(ctx, BX_ERROR_OUT_OF_MEMORY, "out of host memory");
    } catch (...) {
        return bx_fail(ctx, BX_ERROR_OUT_OF_MEMORY, "internal: an unexpected exception (treated as out of memory)");
    }
}

// Reserve room for `count` more invalidations in every cascade that an instance of `flags` would invalidate,
// so that bx_invalidate_instance cannot fail afterwards (may throw std::bad_alloc itself).
void bx_reserve_invalidation(bx_context* ctx, uint32_t instance_flags, uint32_t count = 1);
// The same for `static_count` static and `dynamic_count` dynamic instances at once.
void bx_reserve_invalidations(bx_context* ctx, uint32_t static_count, uint32_t dynamic_count);

// Pass table (passes.cpp).
struct bx_pass_info {
    const char* name;
    const uint32_t* spirv;
    size_t spirv_size;
    uint32_t binding_count;
    bx_binding_layout bindings[BX_MAX_BINDINGS];  // registers numbered per class in binding order
    uint32_t push_constant_bytes;
};
const bx_pass_info& bx_get_pass_info(bx_pass pass);

// Group counts for `threads` threads in groups of `group_size`, as a 2D grid within the device limit.
void bx_groups_2d(const bx_context* ctx, uint64_t threads, uint32_t group_size, uint32_t out_groups[3]);

// Elements of a fixed-size array (binding lists).
#define BX_N(arr) (uint32_t)(sizeof(arr) / sizeof((arr)[0]))

// Record a direct dispatch of `pass` with the given bindings and push constants.
bx_result bx_record_dispatch(bx_context* ctx, void* cmd, bx_pass pass, const bx_binding* bindings,
                             uint32_t binding_count, const void* push, const uint32_t groups[3]);
bx_result bx_record_indirect(bx_context* ctx, void* cmd, bx_pass pass, const bx_binding* bindings,
                             uint32_t binding_count, const void* push, bx_resource args, uint64_t args_offset);

inline bx_binding bx_bind(const bx_buffer_slot& b)
{
    bx_binding r{};
    r.resource = b.handle;
    return r;
}
inline bx_binding bx_bind_resource(bx_resource res)
{
    bx_binding r{};
    r.resource = res;
    return r;
}

#endif
