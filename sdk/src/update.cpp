// update.cpp - bx_update: records the work that brings the cascades up to date (their placement, the
// voxels that changed, the work earlier updates left) into the caller's command list.
//
// Job sequence of a rebuild (every job sees the writes of the previous ones, see brixel_backend.h):
//   reset:    voxel maps := UNBUILT, free list := all bricks, per-voxel scratch := 0 (the context's first
//             update; every build leaves the scratch zero)
//   invalidate: per cascade, := UNBUILT the slabs a scroll exposed and the voxels the AABBs of changed
//             instances touch, or the whole cascade (re-anchored, or more changes than the threshold)
//   (the per-cascade jobs below run after a reset or invalidation, and while earlier work may be pending;
//    they only visit UNBUILT voxels)
//   stats:    counters := 0 (but the free count)
//   per cascade, coarsest first (build_order): build_args (the build box), transform (one dispatch per
//             instance; a split build, whose instances hold more triangles than the buffer: three
//             rounds of counts, each followed by build_args choosing the part of the box that fits, then
//             a round that stores the part's triangles), voxelize_count, allocate (over the build box),
//             voxelize_scatter, build_args, emit_light (indirect, one group per brick), emit_heavy (indirect,
//             one group per heavy brick), brick_aabb (indirect, one thread per brick),
//             tree_bottom, tree_top
//   cascades: upload the cascade infos the tracer reads
// While the previous build may have left work (see bx_update in brixel.h), the per-cascade jobs are
// recorded as indirect dispatches whose group counts the gate pass zeroes on the GPU when the previous
// update left nothing unbuilt: no readback, no stall.
#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <vector>

#include "context_internal.h"

namespace {

// How far from a voxel (voxels) a triangle can reach into its brick: the gather's grow
// (BX_GATHER_GROW_VOXELS, a brixel and a hair) plus slack for the float rounding of the transformed
// vertices. Invalidations and culling use it, so that a change can never miss a brick whose gather saw
// (or would see) the triangles it moves.
constexpr double kReachVoxels = (double)BX_GATHER_GROW_VOXELS + 1.0e-3;

// Byte offset of allocate's indirect arguments in dispatch_args (build_args writes them, context.cpp sizes
// the buffer).
constexpr uint64_t kAllocateArgsOffset = 48;

// Instances whose AABB touches the cascade's box (grown by kReachVoxels), with their triangle offsets.
void cull(const bx_context* ctx, const bx_cascade_state& cs, std::vector<bx_culled_instance>& out, uint64_t& triangles)
{
    out.clear();
    triangles = 0;
    double vs = cs.desc.voxel_size;
    double grow = vs * kReachVoxels;
    for (const auto& kv : ctx->instances) {
        const bx_instance_desc& d = kv.second;
        if (!bx_cascade_holds(cs.desc.flags, d.flags)) continue;
        bool inside = true;
        for (int i = 0; i < 3; ++i) {
            double gmin = cs.frame_min[i] + (double)cs.origin[i] * vs;
            double lo = gmin - grow, hi = gmin + BX_CASCADE_RES * vs + grow;
            if (d.aabb_max[i] < lo || d.aabb_min[i] > hi) inside = false;
        }
        if (!inside) continue;
        out.push_back({&d, (uint32_t)triangles});
        triangles += d.triangle_count;
    }
}

// Push constants of the build passes of cascade `cascade`, placed as `cs`.
bx_cascade_constants cascade_constants(const bx_context* ctx, uint32_t cascade, const bx_cascade_state& cs,
                                       uint32_t triangles)
{
    bx_cascade_constants c;
    memset(&c, 0, sizeof c);
    c.triangle_count = triangles;
    c.reference_capacity = ctx->desc.max_references_per_update;
    c.build_capacity = ctx->desc.max_bricks_per_update;
    c.atlas_bricks.x = ctx->atlas_bricks[0];
    c.atlas_bricks.y = ctx->atlas_bricks[1];
    c.atlas_bricks.z = ctx->atlas_bricks[2];
    c.brick_capacity = ctx->desc.atlas_brick_capacity;
    c.voxel_map_offset = cascade * BX_CASCADE_VOXELS;
    c.tree_offset = cascade * BX_TREE_NODES;
    c.max_group_count = ctx->caps.max_group_count;
    c.light_brick_max_triangles = ctx->desc.light_brick_max_triangles;
    c.triangle_capacity = ctx->desc.max_triangles_per_update;
    c.voxel_offset.x = cs.voxel_offset[0];
    c.voxel_offset.y = cs.voxel_offset[1];
    c.voxel_offset.z = cs.voxel_offset[2];
    c.grid_origin.x = (int32_t)cs.origin[0];
    c.grid_origin.y = (int32_t)cs.origin[1];
    c.grid_origin.z = (int32_t)cs.origin[2];
    return c;
}

// Binding of `bytes` at byte `offset` of a caller buffer: the offset is split into an aligned binding
// offset and a remainder the shader adds (returned in *remainder).
bx_binding bind_range(const bx_context* ctx, bx_resource res, uint64_t offset, uint64_t bytes, uint32_t* remainder)
{
    uint64_t align = ctx->caps.storage_buffer_offset_alignment;
    bx_binding b{};
    b.resource = res;
    b.offset = offset / align * align;
    *remainder = (uint32_t)(offset - b.offset);
    b.size = (*remainder + bytes + 3) / 4 * 4;
    return b;
}

// Records jobs into the command list. Three modes:
//  - kDirect: every job as given.
//  - kDry: records nothing, only collects the group counts of the direct dispatches (in order).
//  - kGated: direct dispatches become indirect ones reading their group counts from the gate table,
//    which the gate pass zeroed on the GPU when the previous update left nothing unbuilt. A dry run of
//    the same recording code fills the table, so the slots match by construction.
class Recorder {
public:
    enum Mode { kDirect, kDry, kGated };
    // A dry recorder collects into `table` (cleared first).
    Recorder(bx_context* ctx, void* cmd, Mode mode = kDirect, std::vector<uint32_t>* table = nullptr)
        : ctx_(ctx), cmd_(cmd), mode_(mode), table_(table)
    {
        if (table_) table_->clear();
    }

    bx_result fill(const bx_buffer_slot& b, uint64_t offset, uint64_t size, uint32_t value)
    {
        if (mode_ == kDry) return BX_OK;
        bx_result r = ctx_->backend.cmd_fill_buffer(ctx_->backend.user, cmd_, b.handle, offset, size, value);
        return r == BX_OK ? r : bx_fail(ctx_, r, "backend failed to record a fill job");
    }
    bx_result copy(const bx_buffer_slot& src, uint64_t src_offset, const bx_buffer_slot& dst, uint64_t dst_offset,
                   uint64_t size)
    {
        if (mode_ == kDry) return BX_OK;
        bx_result r = ctx_->backend.cmd_copy_buffer(ctx_->backend.user, cmd_, src.handle, src_offset, dst.handle,
                                                    dst_offset, size);
        return r == BX_OK ? r : bx_fail(ctx_, r, "backend failed to record a copy job");
    }
    bx_result update(const bx_buffer_slot& b, uint64_t offset, uint64_t size, const void* data)
    {
        if (mode_ == kDry) return BX_OK;
        bx_result r = ctx_->backend.cmd_update_buffer(ctx_->backend.user, cmd_, b.handle, offset, size, data);
        return r == BX_OK ? r : bx_fail(ctx_, r, "backend failed to record an update job");
    }
    bx_result dispatch_1d(bx_pass pass, const bx_binding* bindings, uint32_t count, bx_cascade_constants pc,
                          uint64_t threads)
    {
        uint32_t groups[3];
        bx_groups_2d(ctx_, threads, BX_GROUP_1D, groups);
        pc.groups_x = groups[0];
        return dispatch(pass, bindings, count, &pc, groups);
    }
    bx_result dispatch(bx_pass pass, const bx_binding* bindings, uint32_t count, const void* pc,
                       const uint32_t groups[3])
    {
        if (groups[0] == 0 || groups[1] == 0 || groups[2] == 0) return BX_OK;  // nothing to do
        if (mode_ == kDry) {
            table_->insert(table_->end(), {groups[0], groups[1], groups[2], cascade_});
            return BX_OK;
        }
        if (mode_ == kGated)
            return bx_record_indirect(ctx_, cmd_, pass, bindings, count, pc, ctx_->gate_args.handle, 16ull * slot_++);
        return bx_record_dispatch(ctx_, cmd_, pass, bindings, count, pc, groups);
    }
    // An indirect dispatch reading the arguments build_args wrote at byte args_offset of dispatch_args.
    bx_result indirect(bx_pass pass, const bx_binding* bindings, uint32_t count, const void* pc, uint64_t args_offset)
    {
        if (mode_ == kDry) return BX_OK;
        return bx_record_indirect(ctx_, cmd_, pass, bindings, count, pc, ctx_->dispatch_args.handle, args_offset);
    }
    // Group counts collected by a dry run, 4 uints per dispatch: x, y, z and the cascade recorded.
    const std::vector<uint32_t>& table() const { return *table_; }
    void set_cascade(uint32_t c) { cascade_ = c; }

private:
    bx_context* ctx_;
    void* cmd_;
    Mode mode_;
    std::vector<uint32_t>* table_;
    uint64_t slot_ = 0;
    uint32_t cascade_ = 0;
};

#define BX_TRY(expr)                     \
    do {                                 \
        bx_result bx_try_r_ = (expr);    \
        if (bx_try_r_ != BX_OK) return bx_try_r_; \
    } while (0)

// The first update's reset: every voxel unbuilt, every brick free (`cs`: cascade 0's placement).
bx_result record_reset(bx_context* ctx, Recorder& rec, const bx_cascade_state& cs)
{
    BX_TRY(rec.fill(ctx->voxel_map, 0, ctx->voxel_map.bytes, BX_VOXEL_UNBUILT));
    // The per-voxel counts start at zero; every build leaves them so (allocate and brick_aabb clear the
    // voxels of its build box), so no later build needs to clear the whole scratch.
    BX_TRY(rec.fill(ctx->voxel_count, 0, ctx->voxel_count.bytes, 0));
    BX_TRY(rec.fill(ctx->voxel_cursor, 0, ctx->voxel_cursor.bytes, 0));
    bx_cascade_constants pc = cascade_constants(ctx, 0, cs, 0);
    bx_binding b[] = {bx_bind(ctx->counters), bx_bind(ctx->free_list)};
    return rec.dispatch_1d(BX_PASS_INIT_FREE_LIST, b, BX_N(b), pc, ctx->desc.atlas_brick_capacity);
}

// A box of logical voxels lo..hi (inclusive) within the grid; empty while a lo is above its hi.
struct VoxelBox {
    int64_t lo[3] = {BX_CASCADE_RES, BX_CASCADE_RES, BX_CASCADE_RES};
    int64_t hi[3] = {0, 0, 0};

    // Add the voxels lo..hi (inclusive), clamped to the grid.
    void add(const int64_t lo_in[3], const int64_t hi_in[3])
    {
        int64_t l[3], h[3];
        for (int i = 0; i < 3; ++i) {
            l[i] = std::max<int64_t>(lo_in[i], 0);
            h[i] = std::min<int64_t>(hi_in[i], BX_CASCADE_RES - 1);
            if (l[i] > h[i]) return;  // outside the grid
        }
        for (int i = 0; i < 3; ++i) {
            lo[i] = std::min(lo[i], l[i]);
            hi[i] = std::max(hi[i], h[i]);
        }
    }
    bool empty() const { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
    void add_grid()
    {
        const int64_t l[3] = {0, 0, 0};
        const int64_t h[3] = {BX_CASCADE_RES - 1, BX_CASCADE_RES - 1, BX_CASCADE_RES - 1};
        add(l, h);
    }
};

// Mark unbuilt the logical voxels lo..hi (inclusive, clamped to the grid) of cascade `index`, placed as `cs`.
bx_result record_invalidate_range(bx_context* ctx, Recorder& rec, uint32_t index, const bx_cascade_state& cs,
                                  const int64_t lo_in[3], const int64_t hi_in[3])
{
    int64_t lo[3], hi[3];
    for (int i = 0; i < 3; ++i) {
        if (hi_in[i] < 0 || lo_in[i] >= (int64_t)BX_CASCADE_RES || hi_in[i] < lo_in[i]) return BX_OK;
        lo[i] = lo_in[i] < 0 ? 0 : lo_in[i];
        hi[i] = hi_in[i] >= (int64_t)BX_CASCADE_RES ? BX_CASCADE_RES - 1 : hi_in[i];
    }
    bx_invalidate_constants pc;
    memset(&pc, 0, sizeof pc);
    pc.voxel_min.x = (uint32_t)lo[0];
    pc.voxel_min.y = (uint32_t)lo[1];
    pc.voxel_min.z = (uint32_t)lo[2];
    pc.voxel_count.x = (uint32_t)(hi[0] - lo[0] + 1);
    pc.voxel_count.y = (uint32_t)(hi[1] - lo[1] + 1);
    pc.voxel_count.z = (uint32_t)(hi[2] - lo[2] + 1);
    pc.voxel_map_offset = index * BX_CASCADE_VOXELS;
    pc.voxel_offset.x = cs.voxel_offset[0];
    pc.voxel_offset.y = cs.voxel_offset[1];
    pc.voxel_offset.z = cs.voxel_offset[2];
    uint32_t groups[3];
    bx_groups_2d(ctx, (uint64_t)pc.voxel_count.x * pc.voxel_count.y * pc.voxel_count.z, BX_GROUP_1D, groups);
    pc.groups_x = groups[0];
    bx_binding b[] = {bx_bind(ctx->voxel_map), bx_bind(ctx->free_list), bx_bind(ctx->counters)};
    return rec.dispatch(BX_PASS_INVALIDATE, b, BX_N(b), &pc, groups);
}

// The logical voxels lo..hi (inclusive, not clamped to the grid) of a cascade placed as `cs` whose box grown
// by kReachVoxels an instance's world box touches; false when the cascade does not hold the instance.
bool invalidation_range(const bx_cascade_state& cs, const bx_invalidation& inv, int64_t lo[3], int64_t hi[3])
{
    if (!bx_cascade_holds(cs.desc.flags, inv.instance_flags)) return false;
    double vs = cs.desc.voxel_size, grow = kReachVoxels;
    // A box far outside the grid (a world box of 1e38 at a voxel of 1e-3) is beyond int64's range in
    // voxels: clamp before converting, to a bound that still lies outside the grid.
    auto voxel = [](double v) { return (int64_t)std::floor(std::min(std::max(v, -1.0e15), 1.0e15)); };
    for (int i = 0; i < 3; ++i) {
        // Logical voxel coordinates: frame coordinates minus the grid's origin.
        lo[i] = voxel(((double)inv.aabb_min[i] - cs.frame_min[i]) / vs - (double)cs.origin[i] - grow);
        hi[i] = voxel(((double)inv.aabb_max[i] - cs.frame_min[i]) / vs - (double)cs.origin[i] + grow);
    }
    return true;
}

// Keep of `culled` (triangle offsets and count recomputed) the instances whose box, grown as an invalidation's,
// meets `box` (logical voxels of the cascade placed as `cs`): no triangle of the others has a voxel there.
void keep_reaching(const VoxelBox& box, const bx_cascade_state& cs, std::vector<bx_culled_instance>& culled,
                   uint64_t& triangles)
{
    size_t kept = 0;
    triangles = 0;
    for (const bx_culled_instance& ci : culled) {
        int64_t lo[3], hi[3];
        bool meets = !box.empty() && invalidation_range(cs, bx_invalidation_of(*ci.desc), lo, hi);
        for (int i = 0; i < 3 && meets; ++i) meets = lo[i] <= box.hi[i] && hi[i] >= box.lo[i];
        if (!meets) continue;
        culled[kept++] = {ci.desc, (uint32_t)triangles};
        triangles += ci.desc->triangle_count;
    }
    culled.resize(kept);
}

// Mark unbuilt the voxels of cascade `index` (placed as `cs`) whose box grown by kReachVoxels an
// instance's world box touches.
bx_result record_invalidate(bx_context* ctx, Recorder& rec, uint32_t index, const bx_cascade_state& cs,
                            const bx_invalidation& inv)
{
    int64_t lo[3], hi[3];
    if (!invalidation_range(cs, inv, lo, hi)) return BX_OK;
    return record_invalidate_range(ctx, rec, index, cs, lo, hi);
}

// Logical voxel ranges of a cascade that a move of its grid by `delta` voxels exposes (the slabs that
// entered the grid); the whole grid when the move is a teleport (64 voxels or more on an axis).
void scroll_slabs(const int64_t delta[3], std::vector<int64_t>& out)
{
    const int64_t n = BX_CASCADE_RES;
    bool teleport = false;
    for (int i = 0; i < 3; ++i) teleport = teleport || delta[i] >= n || delta[i] <= -n;
    if (teleport) {
        out.insert(out.end(), {0, 0, 0, n - 1, n - 1, n - 1});
        return;
    }
    for (int i = 0; i < 3; ++i) {
        if (delta[i] == 0) continue;
        int64_t lo[3] = {0, 0, 0}, hi[3] = {n - 1, n - 1, n - 1};
        if (delta[i] > 0) lo[i] = n - delta[i];
        else hi[i] = -delta[i] - 1;
        out.insert(out.end(), {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]});
    }
}

// x rounded to the nearest float (round to nearest even, as a conversion to float rounds), as a double
// computed without converting to float and back: GCC 12.2 at -O2 folds (double)(float)x to x when its
// SLP vectoriser turns two such round trips into one vector pair of conversions (wrong code: the rounding
// is lost; update_test FarInstanceTransformMatchesItsAnchorInDouble). 0 below FLT_MIN and for NaN.
double round_to_float(double x)
{
    if (!(std::fabs(x) >= (double)FLT_MIN)) return 0.0;
    int e;
    std::frexp(x, &e);                          // |x| in [2^(e-1), 2^e)
    const double ulp = std::ldexp(1.0, e - 24);  // float's spacing there: 24 significant bits
    return std::nearbyint(x / ulp) * ulp;        // both scalings by a power of two are exact
}

// The object-space point that the instance's world AABB centre comes from (the inverse of the transform's
// 3x3 part, in double), rounded to float values (round_to_float): the shader subtracts it in float and
// record_transform composes the translation with the same values in double. The origin when that part is
// singular.
void object_anchor(const bx_instance_desc& d, double out[3])
{
    const float* m = d.transform;
    double c[3];
    for (int r = 0; r < 3; ++r) c[r] = 0.5 * ((double)d.aabb_min[r] + (double)d.aabb_max[r]) - (double)m[r * 4 + 3];
    double a00 = m[0], a01 = m[1], a02 = m[2], a10 = m[4], a11 = m[5], a12 = m[6], a20 = m[8], a21 = m[9], a22 = m[10];
    double c00 = a11 * a22 - a12 * a21, c01 = a02 * a21 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    double c10 = a12 * a20 - a10 * a22, c11 = a00 * a22 - a02 * a20, c12 = a02 * a10 - a00 * a12;
    double c20 = a10 * a21 - a11 * a20, c21 = a01 * a20 - a00 * a21, c22 = a00 * a11 - a01 * a10;
    double det = a00 * c00 + a01 * c10 + a02 * c20;
    double scale = std::fabs(a00) + std::fabs(a11) + std::fabs(a22) + std::fabs(a01) + std::fabs(a10) + 1e-300;
    if (!(std::fabs(det) > 1e-12 * scale * scale * scale) || !std::isfinite(det)) {
        out[0] = out[1] = out[2] = 0.0;
        return;
    }
    out[0] = (c00 * c[0] + c01 * c[1] + c02 * c[2]) / det;
    out[1] = (c10 * c[0] + c11 * c[1] + c12 * c[2]) / det;
    out[2] = (c20 * c[0] + c21 * c[1] + c22 * c[2]) / det;
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(out[k]) || std::fabs(out[k]) > 3.0e38) out[0] = out[1] = out[2] = 0.0;
    for (int k = 0; k < 3; ++k) out[k] = round_to_float(out[k]);
}

// The groups of an instance's transform dispatch (one thread per triangle), x and y (2D within the device's
// limit) in groups[0..1], 1 in groups[2].
void transform_groups(const bx_context* ctx, const bx_instance_desc& d, uint32_t groups[3])
{
    bx_groups_2d(ctx, d.triangle_count, BX_GROUP_1D, groups);
}

// The transform of one culled instance into cascade `cs`'s frame, in `phase` (bx_transform_constants).
// Phases 2 and 3 of a split build are indirect dispatches whose groups build_args gives only when its choice
// goes on to that level; `slot` is the instance's place in the build's argument table.
bx_result record_transform(bx_context* ctx, Recorder& rec, uint32_t cascade, const bx_cascade_state& cs,
                           const bx_culled_instance& ci, uint32_t phase, uint32_t slot = 0)
{
    const bx_instance_desc& d = *ci.desc;
    bx_transform_constants pc;
    memset(&pc, 0, sizeof pc);
    // object -> world -> the cascade's anchored voxel frame, composed in double so huge world coordinates
    // keep their precision. Vertices are taken relative to an object-space anchor (the instance AABB's
    // centre mapped back through the transform) before the float multiply, so vertex data far from its
    // own origin keeps its precision too.
    double inv = 1.0 / cs.desc.voxel_size;
    double anchor[3];
    object_anchor(d, anchor);  // float values: these conversions are exact, the shader subtracts `anchor`
    pc.anchor.x = (float)anchor[0];
    pc.anchor.y = (float)anchor[1];
    pc.anchor.z = (float)anchor[2];
    // Each row's components by name (a float* walked across a struct's members is undefined behaviour).
    bx_float4* rows[3] = {&pc.row0, &pc.row1, &pc.row2};
    for (int r = 0; r < 3; ++r) {
        double at = (double)d.transform[r * 4 + 3];
        float m[3];
        for (int c = 0; c < 3; ++c) {
            m[c] = (float)(d.transform[r * 4 + c] * inv);
            at += (double)d.transform[r * 4 + c] * anchor[c];
        }
        rows[r]->x = m[0];
        rows[r]->y = m[1];
        rows[r]->z = m[2];
        rows[r]->w = (float)((at - cs.frame_min[r]) * inv);  // anchored frame
    }
    // A split build appends (phase 4) and may hold more triangles than a uint32 offset counts.
    pc.triangle_offset = phase == 0 ? ci.triangle_offset : 0;
    pc.triangle_count = d.triangle_count;
    pc.phase = phase;
    pc.grid_origin.x = (int32_t)cs.origin[0];
    pc.grid_origin.y = (int32_t)cs.origin[1];
    pc.grid_origin.z = (int32_t)cs.origin[2];
    pc.voxel_offset.x = cs.voxel_offset[0];
    pc.voxel_offset.y = cs.voxel_offset[1];
    pc.voxel_offset.z = cs.voxel_offset[2];
    pc.voxel_map_offset = cascade * BX_CASCADE_VOXELS;
    pc.vertex_stride = d.vertex_stride;
    pc.index_format = (uint32_t)d.index_format;
    pc.vertex_count = d.vertex_count;
    bx_binding b[] = {bind_range(ctx, d.vertex_buffer, d.vertex_offset, bx_vertex_range_bytes(d), &pc.vertex_offset),
                      bind_range(ctx, d.index_buffer, d.index_offset, bx_index_range_bytes(d), &pc.index_offset),
                      bx_bind(ctx->triangles), bx_bind(ctx->counters), bx_bind(ctx->voxel_map)};
    uint32_t groups[3];
    transform_groups(ctx, d, groups);
    pc.groups_x = groups[0];
    if (phase == 2 || phase == 3)
        return rec.indirect(BX_PASS_TRANSFORM, b, BX_N(b), &pc, 4ull * BX_SPLIT_ARGS_AT(slot, phase));
    return rec.dispatch(BX_PASS_TRANSFORM, b, BX_N(b), &pc, groups);
}

// The 3-level tree of cascade `index` (placed as `cs`), bottom up, from its voxel map. `in_build_box`: the
// tree of the cascade's last build is in place and its grid has not moved since, so only the bottom nodes
// that meet this build's box (build_args) can change.
bx_result record_tree(bx_context* ctx, Recorder& rec, uint32_t index, const bx_cascade_state& cs, bool in_build_box)
{
    rec.set_cascade(index);
    bx_cascade_constants pc = cascade_constants(ctx, index, cs, 0);
    pc.phase = in_build_box ? 1u : 0u;
    bx_binding bottom[] = {bx_bind(ctx->voxel_map), bx_bind(ctx->brick_aabbs), bx_bind(ctx->tree),
                           bx_bind(ctx->counters)};
    const uint32_t bottom_nodes = BX_TREE_BOTTOM_RES * BX_TREE_BOTTOM_RES * BX_TREE_BOTTOM_RES;
    BX_TRY(rec.dispatch_1d(BX_PASS_TREE_BOTTOM, bottom, BX_N(bottom), pc, bottom_nodes));
    bx_binding top[] = {bx_bind(ctx->tree)};
    uint32_t one[3] = {1, 1, 1};
    return rec.dispatch(BX_PASS_TREE_TOP, top, BX_N(top), &pc, one);
}

// The build of cascade `index` (placed as `cs`) from the instances culled for it, which hold `triangles`.
// `invalidated`: the voxels this update invalidated in it; `shift`: how far (logical voxels) its grid moved
// since its last build. When the triangles exceed max_triangles_per_update the build is split: it builds
// the part of its box whose triangles fit (build_args phases 2-4) and leaves the rest pending.
bx_result record_cascade(bx_context* ctx, Recorder& rec, uint32_t index, const bx_cascade_state& cs,
                         const std::vector<bx_culled_instance>& culled, uint64_t triangles,
                         const VoxelBox& invalidated, const int64_t shift[3])
{
    const uint32_t capacity = ctx->desc.max_triangles_per_update;
    const bool split = triangles > capacity;
    const uint32_t stored = split ? capacity : (uint32_t)triangles;
    rec.set_cascade(index);
    BX_TRY(rec.fill(ctx->counters, (BX_COUNTER_CASCADE_PENDING + index) * 4, 4, 0));  // this build's shortfall
    BX_TRY(rec.fill(ctx->counters, BX_COUNTER_BUILD_COUNT * 4, 4, 0));
    BX_TRY(rec.fill(ctx->counters, BX_COUNTER_HEAVY_COUNT * 4, 4, 0));
    BX_TRY(rec.fill(ctx->counters, BX_COUNTER_REF_CURSOR * 4, 4, 0));
    bx_cascade_constants pc = cascade_constants(ctx, index, cs, stored);
    pc.split = split ? 1u : 0u;
    // The build box: no groups for allocate unless build_args runs (a gated build may skip it).
    BX_TRY(rec.fill(ctx->dispatch_args, kAllocateArgsOffset, 16, 0));
    bx_cascade_constants build_box = pc;
    build_box.phase = 1;
    build_box.build_min.x = (uint32_t)invalidated.lo[0];
    build_box.build_min.y = (uint32_t)invalidated.lo[1];
    build_box.build_min.z = (uint32_t)invalidated.lo[2];
    build_box.build_max.x = (uint32_t)invalidated.hi[0];
    build_box.build_max.y = (uint32_t)invalidated.hi[1];
    build_box.build_max.z = (uint32_t)invalidated.hi[2];
    // A move of a whole grid or more leaves nothing of the pending box (and fits an int).
    auto clamp_shift = [](int64_t v) {
        return (int32_t)std::min<int64_t>(std::max<int64_t>(v, -(int64_t)BX_CASCADE_RES), BX_CASCADE_RES);
    };
    build_box.pending_shift.x = clamp_shift(shift[0]);
    build_box.pending_shift.y = clamp_shift(shift[1]);
    build_box.pending_shift.z = clamp_shift(shift[2]);
    bx_binding args[] = {bx_bind(ctx->counters), bx_bind(ctx->dispatch_args)};
    uint32_t one[3] = {1, 1, 1};
    BX_TRY(rec.dispatch(BX_PASS_BUILD_ARGS, args, BX_N(args), &build_box, one));
    if (split) {
        // Count the triangles level by level (slabs, rows, voxels; the GPU stops at the level that
        // chooses), choose the part, then store its triangles.
        BX_TRY(rec.fill(ctx->counters, BX_COUNTER_HISTOGRAM * 4, 3 * BX_CASCADE_RES * 4, 0));
        // The argument table of levels 2 and 3: each instance's groups, and no groups for either level
        // until build_args goes on to it (it rarely does: only when one slab's triangles exceed the buffer).
        std::vector<uint32_t>& table = ctx->update_scratch.split_table;
        table.assign(BX_SPLIT_ARGS_AT(culled.size(), 1u) - BX_SPLIT_ARGS_FIRST, 0u);
        for (size_t i = 0; i < culled.size(); ++i) {
            uint32_t groups[3];
            transform_groups(ctx, *culled[i].desc, groups);
            for (int k = 0; k < 3; ++k) table[BX_SPLIT_ARGS_AT(i, 1u) - BX_SPLIT_ARGS_FIRST + k] = groups[k];
        }
        BX_TRY(rec.update(ctx->dispatch_args, 4ull * BX_SPLIT_ARGS_FIRST, table.size() * 4ull, table.data()));
        static_assert(BX_SPLIT_DIRECT_TRANSFORMS == 2, "the gate table holds the level-1 count and the store");
        for (uint32_t level = 1; level <= 3; ++level) {
            for (size_t i = 0; i < culled.size(); ++i)
                BX_TRY(record_transform(ctx, rec, index, cs, culled[i], level, (uint32_t)i));
            bx_cascade_constants choose = pc;
            choose.phase = 1 + level;
            choose.split_instances = (uint32_t)culled.size();
            BX_TRY(rec.dispatch(BX_PASS_BUILD_ARGS, args, BX_N(args), &choose, one));
        }
        for (const bx_culled_instance& ci : culled) BX_TRY(record_transform(ctx, rec, index, cs, ci, 4));
    } else {
        for (const bx_culled_instance& ci : culled) BX_TRY(record_transform(ctx, rec, index, cs, ci, 0));
    }

    bx_binding vox[] = {bx_bind(ctx->triangles),    bx_bind(ctx->voxel_map),  bx_bind(ctx->voxel_count),
                        bx_bind(ctx->voxel_ref_offset), bx_bind(ctx->voxel_cursor), bx_bind(ctx->refs),
                        bx_bind(ctx->counters)};
    BX_TRY(rec.dispatch_1d(BX_PASS_VOXELIZE_COUNT, vox, BX_N(vox), pc, stored));
    bx_binding alloc[] = {bx_bind(ctx->voxel_count), bx_bind(ctx->voxel_map),  bx_bind(ctx->voxel_ref_offset),
                          bx_bind(ctx->free_list),   bx_bind(ctx->build_list), bx_bind(ctx->counters),
                          bx_bind(ctx->heavy_list),  bx_bind(ctx->box_scratch)};
    BX_TRY(rec.indirect(BX_PASS_ALLOCATE, alloc, BX_N(alloc), &pc, kAllocateArgsOffset));
    bx_cascade_constants scatter = pc;
    scatter.phase = 1;
    BX_TRY(rec.dispatch_1d(BX_PASS_VOXELIZE_SCATTER, vox, BX_N(vox), scatter, stored));
    BX_TRY(rec.dispatch(BX_PASS_BUILD_ARGS, args, BX_N(args), &pc, one));
    // Per brick: light bricks (one group each, args[0..3]), heavy bricks (args[4..7]), boxes (args[8..11]);
    // allocate's are args[12..15].
    bx_binding light[] = {bx_bind(ctx->build_list),   bx_bind(ctx->refs),        bx_bind(ctx->triangles),
                          bx_bind(ctx->voxel_cursor), bx_bind_resource(ctx->atlas), bx_bind(ctx->counters),
                          bx_bind(ctx->box_scratch)};
    BX_TRY(rec.indirect(BX_PASS_EMIT_LIGHT, light, BX_N(light), &pc, 0));
    bx_binding heavy[] = {bx_bind(ctx->build_list),   bx_bind(ctx->refs),        bx_bind(ctx->triangles),
                          bx_bind(ctx->voxel_cursor), bx_bind_resource(ctx->atlas), bx_bind(ctx->counters),
                          bx_bind(ctx->heavy_list),   bx_bind(ctx->box_scratch)};
    BX_TRY(rec.indirect(BX_PASS_EMIT_HEAVY, heavy, BX_N(heavy), &pc, 16));
    bx_binding box[] = {bx_bind(ctx->build_list), bx_bind(ctx->box_scratch), bx_bind(ctx->brick_aabbs),
                        bx_bind(ctx->voxel_map),  bx_bind(ctx->free_list),   bx_bind(ctx->counters),
                        bx_bind(ctx->voxel_count), bx_bind(ctx->voxel_cursor)};
    BX_TRY(rec.indirect(BX_PASS_BRICK_AABB, box, BX_N(box), &pc, 32));
    // The first update has no tree to keep (its builds, and record_plan for the cascades it leaves out,
    // write every node). A re-anchored cascade (shift 0, a new frame) is cleared: its build box is the grid.
    // A split build's box is only the part it built, not every voxel the update invalidated.
    const bool moved = shift[0] != 0 || shift[1] != 0 || shift[2] != 0;
    return record_tree(ctx, rec, index, cs, ctx->gpu_initialised && !moved && !split);
}

// The cascade infos the tracer reads, of the cascades placed as `cascades`.
bx_result record_cascade_infos(bx_context* ctx, Recorder& rec, const bx_cascade_state* cascades)
{
    bx_cascade_info infos[BX_MAX_CASCADES];
    memset(infos, 0, sizeof infos);
    for (uint32_t c = 0; c < ctx->desc.cascade_count; ++c) infos[c] = bx_cascade_info_of(cascades[c], c);
    return rec.update(ctx->cascade_infos, 0, ctx->cascade_infos.bytes, infos);
}

// One update in three steps: plan_update computes everything it will do without touching the context,
// record_update records the jobs, commit_update stores the new state. A failure in the first two changes
// nothing, so the next update does the whole work again.
struct UpdatePlan {
    uint32_t mask = 0;                                // the cascades included
    bx_cascade_state cascades[BX_MAX_CASCADES];       // every cascade as it will be placed (copies)
    std::vector<int64_t> slabs[BX_MAX_CASCADES];      // voxel ranges a scroll exposes, 6 per range
    int64_t shift[BX_MAX_CASCADES][3] = {};           // logical voxels each grid moves by (0 when re-anchored)
    VoxelBox invalidated[BX_MAX_CASCADES];            // the voxels invalidated (what the build must visit)
    std::vector<bx_culled_instance> culled[BX_MAX_CASCADES];
    uint64_t triangles[BX_MAX_CASCADES] = {};
    bool first = false;                               // the context's first update: reset everything
    bool clear[BX_MAX_CASCADES] = {};                 // invalidate the whole cascade
    bool invalidate[BX_MAX_CASCADES] = {};            // invalidate the slabs and the instance boxes
    bool build[BX_MAX_CASCADES] = {};
    bool gated = false;                               // the builds are indirect, gated on the GPU
    uint64_t number = 0;                              // the update's number (bx_delayed_stats.update)
    uint32_t snapshots = 0;                           // bit s: stats snapshot s is taken (BX_STATS_SNAPSHOTS)
    bool included(uint32_t c) const { return ((mask >> c) & 1u) != 0; }
};

// Lends the context's update scratch to a plan for the plan's lifetime: its vectors are swapped in
// (cleared, keeping their capacity) and swapped back out when the plan is done, whether the update
// succeeds or fails. After commit_update the plan's cascades hold the context's previous ones, whose
// invalidation lists go back to the scratch.
class ScratchLoan {
public:
    ScratchLoan(bx_update_scratch& scratch, UpdatePlan& plan) : scratch_(scratch), plan_(plan) { swap(); }
    ~ScratchLoan() { swap(); }
    ScratchLoan(const ScratchLoan&) = delete;
    ScratchLoan& operator=(const ScratchLoan&) = delete;

private:
    void swap()
    {
        for (uint32_t c = 0; c < BX_MAX_CASCADES; ++c) {
            scratch_.slabs[c].swap(plan_.slabs[c]);
            scratch_.culled[c].swap(plan_.culled[c]);
            scratch_.invalidations[c].swap(plan_.cascades[c].invalidations);
            plan_.slabs[c].clear();
            plan_.culled[c].clear();
            plan_.cascades[c].invalidations.clear();
        }
    }
    bx_update_scratch& scratch_;
    UpdatePlan& plan_;
};

// The cascade built i-th (of count) by an update: the coarsest first. The cascades share the atlas, and
// where it is too small for the scene the ones built last wait for bricks; the tracer falls back from an
// unbuilt voxel to the next coarser cascade, but nothing covers the coarsest one's, so it goes first.
uint32_t build_order(uint32_t count, uint32_t i) { return count - 1u - i; }

// Bytes from the start of the stats ring to update `number`'s slot.
uint64_t stats_slot_offset(uint64_t number) { return (number % BX_STATS_RING_SLOTS) * BX_STATS_SLOT_WORDS * 4ull; }

// Copy the counters into snapshot `s` of the update's stats ring slot, if the plan takes it.
bx_result record_snapshot(bx_context* ctx, Recorder& rec, const UpdatePlan& plan, uint32_t s)
{
    if (!ctx->stats_ring.handle || !((plan.snapshots >> s) & 1u)) return BX_OK;
    return rec.copy(ctx->counters, 0, ctx->stats_ring, stats_slot_offset(plan.number) + s * BX_COUNTER_COUNT * 4ull,
                    BX_COUNTER_COUNT * 4ull);
}

bx_result plan_update(bx_context* ctx, uint32_t cascade_mask, UpdatePlan& plan)
{
    const uint32_t count = ctx->desc.cascade_count;
    plan.mask = cascade_mask;
    // Move the included cascades to the centre (bx_set_center): the slabs that enter a grid are rebuilt.
    bool reanchor[BX_MAX_CASCADES] = {};
    for (uint32_t c = 0; c < count; ++c) {
        plan.cascades[c] = ctx->cascades[c];
        if (!plan.included(c)) continue;
        bx_cascade_state& cs = plan.cascades[c];
        bx_place_cascade(cs, ctx->center);
        int64_t delta[3];
        for (int i = 0; i < 3; ++i) {
            delta[i] = cs.origin[i] - ctx->cascades[c].origin[i];
            reanchor[c] = reanchor[c] || bx_anchor_for(ctx->center[i], cs.desc.voxel_size) != cs.anchor[i];
        }
        if (reanchor[c]) {
            bx_anchor_cascade(cs, ctx->center);  // another lattice cell: a new frame
        } else {
            scroll_slabs(delta, plan.slabs[c]);
            for (int i = 0; i < 3; ++i) plan.shift[c][i] = delta[i];
        }
    }
    for (uint32_t c = 0; c < count; ++c)
        if (plan.included(c)) cull(ctx, plan.cascades[c], plan.culled[c], plan.triangles[c]);
    plan.first = !ctx->gpu_initialised;
    size_t threshold = BX_INVALIDATION_CLEAR_THRESHOLD;
    if (2 * ctx->instances.size() > threshold) threshold = 2 * ctx->instances.size();
    bool any_direct = plan.first, any_pending = false;
    for (uint32_t c = 0; c < count; ++c) {
        if (!plan.included(c)) continue;
        const bx_cascade_state& cs = plan.cascades[c];
        // Past the threshold, clearing the cascade is cheaper than invalidating box by box.
        plan.clear[c] = !plan.first && (reanchor[c] || cs.invalidations.size() > threshold);
        plan.invalidate[c] = !plan.first && !plan.clear[c] && (!cs.invalidations.empty() || !plan.slabs[c].empty());
        plan.build[c] = plan.first || plan.clear[c] || plan.invalidate[c] || cs.maybe_pending;
        any_direct = any_direct || plan.clear[c] || plan.invalidate[c];
        any_pending = any_pending || cs.maybe_pending;
        VoxelBox& box = plan.invalidated[c];
        if (plan.first || plan.clear[c]) box.add_grid();
        if (plan.invalidate[c]) {
            for (size_t i = 0; i < plan.slabs[c].size(); i += 6) box.add(&plan.slabs[c][i], &plan.slabs[c][i + 3]);
            int64_t lo[3], hi[3];
            for (const bx_invalidation& inv : cs.invalidations)
                if (invalidation_range(cs, inv, lo, hi)) box.add(lo, hi);
            // When the cascade's last build is known to have left nothing, only the invalidated voxels are
            // unbuilt: the build needs only the instances that reach them.
            if (!cs.maybe_pending) keep_reaching(box, cs, plan.culled[c], plan.triangles[c]);
        }
    }
    // A build with nothing invalidated only resumes work a previous build may have left: it is gated on
    // the GPU (no readback). When some cascade needs a direct build, every build of the update is direct.
    plan.gated = !any_direct && any_pending;
    plan.number = ctx->updates + 1;
    plan.snapshots = 1u;  // the whole update's
    for (uint32_t c = 0; c < count; ++c) {
        if (plan.clear[c] || plan.invalidate[c]) plan.snapshots |= 1u << (1 + 2 * c);
        if (plan.build[c]) plan.snapshots |= 1u << (2 + 2 * c);
    }
    // Room for what commit_update stores (the boxes of the dynamic instances it consumes), so the commit
    // cannot fail.
    size_t dynamic = 0;
    for (const auto& kv : ctx->instances) dynamic += (kv.second.flags & BX_INSTANCE_DYNAMIC) ? 1 : 0;
    for (uint32_t c = 0; c < count; ++c)
        if (plan.included(c) && bx_cascade_holds(plan.cascades[c].desc.flags, BX_INSTANCE_DYNAMIC))
            plan.cascades[c].invalidations.reserve(dynamic);
    return BX_OK;
}

// Every job of the plan, in order, into one recorder.
bx_result record_plan(bx_context* ctx, Recorder& rec, const UpdatePlan& plan)
{
    const uint32_t count = ctx->desc.cascade_count;
    // Stats of this update: clear every counter but the free count and the per-cascade shortfalls.
    BX_TRY(rec.fill(ctx->counters, 0, BX_COUNTER_FREE_COUNT * 4, 0));
    BX_TRY(rec.fill(ctx->counters, (BX_COUNTER_FREE_COUNT + 1) * 4,
                    (BX_COUNTER_CASCADE_PENDING - BX_COUNTER_FREE_COUNT - 1) * 4, 0));
    BX_TRY(rec.fill(ctx->counters, BX_COUNTER_TRIANGLES_DEFERRED * 4, 4, 0));
    if (plan.first) {
        // Every cascade starts unbuilt: pending until its first build says otherwise.
        BX_TRY(rec.fill(ctx->counters, BX_COUNTER_CASCADE_PENDING * 4, BX_MAX_CASCADES * 4, 1));
        uint32_t whole[6 * BX_MAX_CASCADES];  // ... in every voxel: the pending boxes are the whole grid
        for (uint32_t i = 0; i < 6 * BX_MAX_CASCADES; ++i) whole[i] = (i % 6) < 3 ? 0u : BX_CASCADE_RES - 1u;
        BX_TRY(rec.update(ctx->counters, BX_COUNTER_PENDING_BOX * 4, sizeof whole, whole));
        BX_TRY(record_reset(ctx, rec, plan.cascades[0]));
    }
    const int64_t all_lo[3] = {0, 0, 0};
    const int64_t all_hi[3] = {BX_CASCADE_RES - 1, BX_CASCADE_RES - 1, BX_CASCADE_RES - 1};
    for (uint32_t c = 0; c < count; ++c) {
        const bx_cascade_state& cs = plan.cascades[c];
        if (plan.clear[c]) BX_TRY(record_invalidate_range(ctx, rec, c, cs, all_lo, all_hi));
        if (plan.invalidate[c]) {
            for (size_t i = 0; i < plan.slabs[c].size(); i += 6)
                BX_TRY(record_invalidate_range(ctx, rec, c, cs, &plan.slabs[c][i], &plan.slabs[c][i + 3]));
            for (const bx_invalidation& inv : cs.invalidations) BX_TRY(record_invalidate(ctx, rec, c, cs, inv));
        }
        BX_TRY(record_snapshot(ctx, rec, plan, 1 + 2 * c));
    }
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t c = build_order(count, i);
        const bx_cascade_state& cs = plan.cascades[c];
        if (plan.build[c])
            BX_TRY(record_cascade(ctx, rec, c, cs, plan.culled[c], plan.triangles[c], plan.invalidated[c],
                                  plan.shift[c]));
        // A cascade the first update leaves out still needs a tree: all unbuilt, so tracing falls back.
        else if (plan.first) BX_TRY(record_tree(ctx, rec, c, cs, false));
        BX_TRY(record_snapshot(ctx, rec, plan, 2 + 2 * c));
    }
    BX_TRY(record_cascade_infos(ctx, rec, plan.cascades));
    BX_TRY(record_snapshot(ctx, rec, plan, 0));
    if (!ctx->stats_ring.handle) return BX_OK;
    // Last, the update's number: the slot holds this update's stats once the host sees it.
    const uint32_t number = (uint32_t)plan.number;
    return rec.update(ctx->stats_ring, stats_slot_offset(plan.number) + BX_STATS_SNAPSHOTS * BX_COUNTER_COUNT * 4ull, 4,
                      &number);
}

bx_result record_update(bx_context* ctx, void* command_list, const UpdatePlan& plan)
{
    BX_TRY(bx_profile_recording_start(ctx, command_list));
    if (!plan.gated) {
        Recorder rec(ctx, command_list);
        return record_plan(ctx, rec, plan);
    }
    Recorder dry(ctx, command_list, Recorder::kDry, &ctx->update_scratch.gate_table);
    BX_TRY(record_plan(ctx, dry, plan));
    const std::vector<uint32_t>& table = dry.table();
    uint64_t bytes = table.size() * 4ull;
    // The table is sized for every dispatch an update can gate: more is an internal bug (asserted in debug
    // builds, still refused in release ones).
    assert(bytes <= ctx->gate_args.bytes);
    if (bytes > ctx->gate_args.bytes)
        return bx_fail(ctx, BX_ERROR_CAPACITY, "internal: %llu gated dispatches exceed the gate table",
                       (unsigned long long)(table.size() / 4));
    // Before the builds reset them: the gate reads what each cascade's previous build left unbuilt.
    Recorder direct(ctx, command_list);
    if (bytes) {
        BX_TRY(direct.update(ctx->gate_args, 0, bytes, table.data()));
        bx_gate_constants gc;
        memset(&gc, 0, sizeof gc);
        gc.entry_count = (uint32_t)(table.size() / 4);
        uint32_t groups[3];
        bx_groups_2d(ctx, gc.entry_count, BX_GROUP_1D, groups);
        gc.groups_x = groups[0];
        bx_binding b[] = {bx_bind(ctx->counters), bx_bind(ctx->gate_args)};
        BX_TRY(direct.dispatch(BX_PASS_GATE, b, BX_N(b), &gc, groups));
    }
    Recorder rec(ctx, command_list, Recorder::kGated);
    return record_plan(ctx, rec, plan);
}

// The context after a recorded update: the new placement, nothing left to invalidate, dynamic instances
// consumed. Allocates nothing (plan_update reserved the room), so it cannot fail.
void commit_update(bx_context* ctx, UpdatePlan& plan)
{
    const uint32_t count = ctx->desc.cascade_count;
    for (uint32_t c = 0; c < count; ++c) {
        if (plan.first && !plan.included(c)) ctx->cascades[c].maybe_pending = true;  // all unbuilt
        if (!plan.included(c)) continue;
        bx_cascade_state& cs = ctx->cascades[c];
        std::swap(cs, plan.cascades[c]);  // the plan takes the old state (and its list's memory) back
        cs.invalidations.clear();
        cs.maybe_pending = plan.build[c];
        if (plan.build[c] && !plan.gated) cs.last_direct_build = plan.number;
    }
    ctx->gpu_initialised = true;
    ctx->updates = plan.number;
    ctx->stats_slots[plan.number % BX_STATS_RING_SLOTS] = {plan.number, plan.mask, plan.snapshots};
    // Dynamic instances last one update: the next update of each cascade that baked one rebuilds the
    // voxels it touched without it.
    for (auto it = ctx->instances.begin(); it != ctx->instances.end();) {
        if (!(it->second.flags & BX_INSTANCE_DYNAMIC)) {
            ++it;
            continue;
        }
        const bx_invalidation inv = bx_invalidation_of(it->second);  // flags: BX_INSTANCE_DYNAMIC
        for (uint32_t c = 0; c < count; ++c)
            if (plan.included(c) && bx_cascade_holds(ctx->cascades[c].desc.flags, BX_INSTANCE_DYNAMIC))
                ctx->cascades[c].invalidations.push_back(inv);
        it = ctx->instances.erase(it);
    }
    ctx->last_mask = plan.mask;
}

}  // namespace

extern "C" bx_result bx_update(bx_context* ctx, void* command_list)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    return bx_update_cascades(ctx, command_list, (1u << ctx->desc.cascade_count) - 1u);
}

namespace {
bx_result bx_update_cascades_body(bx_context* ctx, void* command_list, uint32_t cascade_mask)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!command_list) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "command_list is NULL");
    const uint32_t count = ctx->desc.cascade_count;
    if (cascade_mask == 0 || (cascade_mask >> count) != 0)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "cascade_mask 0x%x: must select cascades below %u",
                       cascade_mask, count);
    UpdatePlan plan;
    ScratchLoan loan(ctx->update_scratch, plan);
    BX_TRY(plan_update(ctx, cascade_mask, plan));
    bx_profile_rollback rollback(ctx);
    BX_TRY(record_update(ctx, command_list, plan));
    rollback.keep = true;
    commit_update(ctx, plan);
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_update_cascades(bx_context* ctx, void* command_list, uint32_t cascade_mask)
{
    return bx_guard(ctx, [&] { return bx_update_cascades_body(ctx, command_list, cascade_mask); });
}

namespace {
// The update-wide stats of a copy of the counters.
bx_update_stats stats_of(const bx_context* ctx, const uint32_t c[BX_COUNTER_COUNT])
{
    bx_update_stats s;
    s.triangles = c[BX_COUNTER_TRIANGLES];
    s.references = c[BX_COUNTER_REFERENCES];
    s.references_deferred = c[BX_COUNTER_REFS_DEFERRED];
    s.bricks_allocated = c[BX_COUNTER_BRICKS_ALLOCATED];
    s.bricks_freed = c[BX_COUNTER_BRICKS_FREED];
    s.bricks_invalidated = c[BX_COUNTER_BRICKS_INVALIDATED];
    s.allocation_failures = c[BX_COUNTER_ALLOC_FAILED];
    s.bad_triangles = c[BX_COUNTER_BAD_TRIANGLES];
    s.triangles_deferred = c[BX_COUNTER_TRIANGLES_DEFERRED];
    int32_t free_count = (int32_t)c[BX_COUNTER_FREE_COUNT];
    s.bricks_in_use = ctx->desc.atlas_brick_capacity - (uint32_t)(free_count < 0 ? 0 : free_count);
    return s;
}

// The counters of a finished update `number`: a cascade whose work was all built by then, and that no
// later update built directly (which may have left new work), has nothing for a gated build to resume.
void note_finished_update(bx_context* ctx, uint64_t number, const uint32_t c[BX_COUNTER_COUNT])
{
    for (uint32_t k = 0; k < ctx->desc.cascade_count; ++k)
        if (c[BX_COUNTER_CASCADE_PENDING + k] == 0 && ctx->cascades[k].last_direct_build <= number)
            ctx->cascades[k].maybe_pending = false;
}

bx_result bx_read_stats_body(bx_context* ctx, bx_update_stats* out)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out_stats is NULL");
    bx_update_stats s;
    memset(&s, 0, sizeof s);
    if (ctx->gpu_initialised) {  // an update has run: the counters hold its stats
        uint32_t c[BX_COUNTER_COUNT];
        bx_result r = ctx->backend.read_buffer(ctx->backend.user, ctx->counters.handle, 0, sizeof c, c);
        if (r != BX_OK) return bx_fail(ctx, r, "backend could not read the counters");
        s = stats_of(ctx, c);
        note_finished_update(ctx, ctx->updates, c);
    }
    *out = s;
    return bx_ok(ctx);
}

// The per-cascade counts between two snapshots of the counters, added to *out.
void add_cascade_counts(const uint32_t from[BX_COUNTER_COUNT], const uint32_t to[BX_COUNTER_COUNT], bx_cascade_stats* out)
{
    out->triangles += to[BX_COUNTER_TRIANGLES] - from[BX_COUNTER_TRIANGLES];
    out->references += to[BX_COUNTER_REFERENCES] - from[BX_COUNTER_REFERENCES];
    out->references_deferred += to[BX_COUNTER_REFS_DEFERRED] - from[BX_COUNTER_REFS_DEFERRED];
    out->bricks_allocated += to[BX_COUNTER_BRICKS_ALLOCATED] - from[BX_COUNTER_BRICKS_ALLOCATED];
    out->bricks_freed += to[BX_COUNTER_BRICKS_FREED] - from[BX_COUNTER_BRICKS_FREED];
    out->bricks_invalidated += to[BX_COUNTER_BRICKS_INVALIDATED] - from[BX_COUNTER_BRICKS_INVALIDATED];
    out->allocation_failures += to[BX_COUNTER_ALLOC_FAILED] - from[BX_COUNTER_ALLOC_FAILED];
    out->bad_triangles += to[BX_COUNTER_BAD_TRIANGLES] - from[BX_COUNTER_BAD_TRIANGLES];
    out->triangles_deferred += to[BX_COUNTER_TRIANGLES_DEFERRED] - from[BX_COUNTER_TRIANGLES_DEFERRED];
}

bx_result bx_get_stats_body(bx_context* ctx, uint32_t latency, bx_delayed_stats* out)
{
    if (!ctx) return BX_ERROR_NULL_POINTER;
    if (!out) return bx_fail(ctx, BX_ERROR_NULL_POINTER, "out is NULL");
    if (latency >= BX_STATS_RING_SLOTS)
        return bx_fail(ctx, BX_ERROR_INVALID_ARGUMENT, "latency %u: must be below BX_STATS_RING_SLOTS (%u)", latency,
                       BX_STATS_RING_SLOTS);
    if (!ctx->stats_host) return bx_fail(ctx, BX_ERROR_UNSUPPORTED, "the backend has no map_buffer: use bx_read_stats");
    bx_delayed_stats d;
    memset(&d, 0, sizeof d);
    if (ctx->updates > latency) {
        const uint64_t number = ctx->updates - latency;
        const bx_stats_slot_info& info = ctx->stats_slots[number % BX_STATS_RING_SLOTS];
        uint32_t words[BX_STATS_SLOT_WORDS];
        memcpy(words, static_cast<const uint8_t*>(ctx->stats_host) + stats_slot_offset(number), sizeof words);
        if (info.update != number || words[BX_STATS_SNAPSHOTS * BX_COUNTER_COUNT] != (uint32_t)number)
            return bx_fail(ctx, BX_ERROR_NOT_READY,
                           "the stats of update %llu are not on the host yet: its command list has not finished",
                           (unsigned long long)number);
        const uint32_t* snapshot = words;  // snapshot s at words + s * BX_COUNTER_COUNT
        d.update = number;
        d.total = stats_of(ctx, snapshot);
        // Walk the snapshots in the order they were taken; what changed between two is the cascade's.
        uint32_t zero[BX_COUNTER_COUNT] = {};
        const uint32_t* previous = zero;  // the counters at the update's start: reset
        for (uint32_t phase = 1; phase <= 2; ++phase)
            for (uint32_t i = 0; i < ctx->desc.cascade_count; ++i) {
                // The order record_plan took them in: invalidations finest first, builds build_order.
                const uint32_t c = phase == 1 ? i : build_order(ctx->desc.cascade_count, i);
                const uint32_t s = phase + 2 * c;
                if (!((info.snapshots >> s) & 1u)) continue;
                add_cascade_counts(previous, snapshot + s * BX_COUNTER_COUNT, &d.cascades[c]);
                previous = snapshot + s * BX_COUNTER_COUNT;
            }
        for (uint32_t c = 0; c < ctx->desc.cascade_count; ++c) {
            d.cascades[c].updated = (info.mask >> c) & 1u;
            d.cascades[c].pending = snapshot[BX_COUNTER_CASCADE_PENDING + c];
        }
        note_finished_update(ctx, number, snapshot);
    }
    *out = d;
    return bx_ok(ctx);
}
}  // namespace

extern "C" bx_result bx_get_stats(bx_context* ctx, uint32_t latency, bx_delayed_stats* out)
{
    return bx_guard(ctx, [&] { return bx_get_stats_body(ctx, latency, out); });
}

extern "C" bx_result bx_read_stats(bx_context* ctx, bx_update_stats* out)
{
    return bx_guard(ctx, [&] { return bx_read_stats_body(ctx, out); });
}

extern "C" uint32_t bx_time_slice_alternating(uint64_t frame, uint32_t cascade_count)
{
    if (cascade_count == 0) return 0;
    if (cascade_count > BX_MAX_CASCADES) cascade_count = BX_MAX_CASCADES;
    uint32_t k = 0;
    uint64_t f = frame + 1;
    while ((f & 1u) == 0 && k + 1 < cascade_count) {  // trailing zeros of frame + 1
        f >>= 1;
        ++k;
    }
    return 1u << k;
}

extern "C" uint32_t bx_time_slice_dynamic(const bx_context* ctx, uint64_t frame)
{
    if (!ctx) return 0;
    uint32_t mask = bx_time_slice_alternating(frame, ctx->desc.cascade_count);
    for (uint32_t c = 0; c < ctx->desc.cascade_count; ++c)
        if (ctx->desc.cascades[c].flags & BX_CASCADE_DYNAMIC) mask |= 1u << c;
    return mask;
}
