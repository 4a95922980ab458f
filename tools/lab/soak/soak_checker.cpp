// soak_checker.cpp - the soak context against a fresh bake, and its brick bookkeeping (soak_checker.h).
#include "soak_checker.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <unordered_map>

#include "brixel_conformance/check.h"

namespace bxlab {
namespace {

using bxc::check;

// A context's field, read back: every cascade's voxel map and the shared atlas.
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

void brick_bytes(const Snapshot& s, uint32_t b, uint8_t out[BX_BRICK_SAMPLES]) {
    for (uint32_t z = 0; z < BX_BRICK_RES; ++z)
        for (uint32_t y = 0; y < BX_BRICK_RES; ++y)
            for (uint32_t x = 0; x < BX_BRICK_RES; ++x) {
                uint64_t t = bx_atlas_texel_index(s.ab, b, x, y, z);
                out[(z * BX_BRICK_RES + y) * BX_BRICK_RES + x] = t < s.atlas.size() ? s.atlas[t] : 0;
            }
}

// Brixels that differ between voxel map entry ea of a and eb of b: all of the brick's when one is a brick
// and the other not (or both are no brick, of different kinds), else the samples that differ. what (may
// be NULL) receives a description of the difference when there is one.
uint64_t voxel_diff(const Snapshot& a, uint32_t ea, const Snapshot& b, uint32_t eb, std::string* what) {
    if (is_brick(ea) != is_brick(eb) || (!is_brick(ea) && ea != eb)) {
        auto cls = [](uint32_t e) {
            return std::string(e == BX_VOXEL_EMPTY ? "EMPTY" : e == BX_VOXEL_UNBUILT ? "UNBUILT" : "brick");
        };
        if (what) *what = "soak " + cls(ea) + ", reference " + cls(eb);
        return BX_BRICK_SAMPLES;
    }
    if (!is_brick(ea)) return 0;
    uint8_t ba[BX_BRICK_SAMPLES], bb[BX_BRICK_SAMPLES];
    brick_bytes(a, ea, ba);
    brick_bytes(b, eb, bb);
    uint64_t bad = 0;
    int first = -1;
    for (uint32_t k = 0; k < BX_BRICK_SAMPLES; ++k)
        if (ba[k] != bb[k]) {
            ++bad;
            if (first < 0) first = int(k);
        }
    if (bad && what)
        *what = std::to_string(bad) + " of 512 brixels differ, first sample (" + std::to_string(first % 8) + "," +
                std::to_string(first / 8 % 8) + "," + std::to_string(first / 64) + "): soak code " +
                std::to_string(ba[first]) + ", reference code " + std::to_string(bb[first]) + " (bricks " +
                std::to_string(ea) + " / " + std::to_string(eb) + ")";
    return bad;
}

// Brixels that differ between two snapshots, over every cascade.
uint64_t snapshot_diff(const Snapshot& x, const Snapshot& y) {
    uint64_t n = 0;
    for (size_t i = 0; i < x.maps.size(); ++i) n += voxel_diff(x, x.maps[i], y, y.maps[i], nullptr);
    return n;
}

}  // namespace

CheckRecord Checker::run(const CheckInput& in, UpdateLedger& ledger, std::ostream& log) {
    const std::vector<Placement>& statics = *in.statics;
    const std::vector<Placement>& dyn = *in.dynamics;
    CheckRecord rec;
    rec.frame = in.frame;
    std::memcpy(rec.center, in.center, sizeof rec.center);
    // Drain: everything deferred is finished (counted as frames).
    uint32_t drained = 0;
    bool done = false;
    for (; drained < kDrainUpdates && !done;) {
        run_.update(in.ctx);
        ++drained;
        bx_update_stats s = run_.stats(in.ctx);
        ledger.account(in.frame, s, run_.cascade_stats(in.ctx));
        done = !Runner::deferred(s);
    }
    rec.drain_updates = drained;
    rec.drain_incomplete = !done;
    // This frame's dynamic instances again, for the check update.
    for (const Placement& p : dyn) pool_.create(in.ctx, p, BX_INSTANCE_DYNAMIC);
    run_.update(in.ctx);
    bx_update_stats s = run_.stats(in.ctx);
    ledger.account(in.frame, s, run_.cascade_stats(in.ctx));
    rec.check_update_deferred = Runner::deferred(s);
    rec.compared = !rec.drain_incomplete && !rec.check_update_deferred;
    rec.bricks_in_use = s.bricks_in_use;
    Snapshot a = snapshot(in.ctx);

    // A fresh bake of the same instances: created at the first centre, moved here in one jump.
    auto fresh = [&](bx_update_stats* stats) {
        bx_context* ref = make_context(host_, in.first_center, ample_);
        check(bx_set_center(ref, in.center), "bx_set_center", ref);
        for (const Placement& p : statics) pool_.create(ref, p, BX_INSTANCE_STATIC);
        for (const Placement& p : dyn) pool_.create(ref, p, BX_INSTANCE_DYNAMIC);
        run_.update(ref);
        if (stats) {
            *stats = run_.stats(ref);
            rec.reference_updates = 1;
            rec.reference_deferred = Runner::deferred(*stats);
            if (rec.reference_deferred) rec.reference_updates += run_.drain(ref, 15);
        }
        Snapshot sn = snapshot(ref);
        bx_context_destroy(ref);
        return sn;
    };
    bx_update_stats rs{};
    Snapshot b = rec.compared ? fresh(&rs) : Snapshot{};
    rec.reference_bricks = rs.bricks_in_use;

    std::unordered_map<uint32_t, uint32_t> owners;
    for (uint32_t c = 0; c < kCascades; ++c) {
        const uint32_t* ma = a.maps.data() + size_t(c) * BX_CASCADE_VOXELS;
        const uint32_t* mb = rec.compared ? b.maps.data() + size_t(c) * BX_CASCADE_VOXELS : nullptr;
        bx_cascade_info info;
        check(bx_get_cascade_info(in.ctx, c, &info), "bx_get_cascade_info", in.ctx);
        const double gmin[3] = {info.grid_min.x, info.grid_min.y, info.grid_min.z}, vs = info.voxel_size;
        for (uint32_t i = 0; i < BX_CASCADE_VOXELS; ++i) {
            if (is_brick(ma[i])) ++owners[ma[i]];
            std::string what;
            uint64_t bad = rec.compared ? voxel_diff(a, ma[i], b, mb[i], &what) : 0;
            if (!bad) continue;
            rec.mismatched += bad;
            rec.mismatched_per_cascade[c] += bad;
            const uint32_t R = BX_CASCADE_RES;
            const uint32_t vi[3] = {i % R, i / R % R, i / (R * R)};
            const std::string voxel = "cascade " + std::to_string(c) + " voxel (" + std::to_string(vi[0]) + "," +
                                      std::to_string(vi[1]) + "," + std::to_string(vi[2]) + ")";
            // Gap (in voxels of this cascade, per axis max) between the voxel and an instance's AABB: <= 1/7
            // means the voxel is under it (AABB grown by one brixel).
            auto gap = [&](const Placement& p) {
                double lo[3], hi[3], g = 0;
                pool_.aabb(p, lo, hi);
                for (int k = 0; k < 3; ++k) {
                    double a0 = gmin[k] + vi[k] * vs, a1 = a0 + vs;
                    g = std::max(g, std::max(lo[k] - a1, a0 - hi[k]) / vs);
                }
                return g;
            };
            log << "soak:   mismatch " << voxel << " centre (" << num(gmin[0] + (vi[0] + 0.5) * vs) << ","
                << num(gmin[1] + (vi[1] + 0.5) * vs) << "," << num(gmin[2] + (vi[2] + 0.5) * vs) << "): " << what
                << "; static instances within a voxel:";
            for (size_t k = 0; k < statics.size(); ++k) {
                const double g = gap(statics[k]);
                if (g < 1.0) log << " " << k << " (id " << statics[k].id << ", gap " << num(g) << ")";
            }
            log << "\n";
            if (!rec.first_mismatch.empty()) continue;
            rec.first_mismatch = voxel + ": " + what;
            for (const Placement& p : dyn)
                rec.first_mismatch += "; gap to dynamic " + pool_.meshes[p.mesh].name + " AABB " + num(gap(p)) + " voxels";
        }
    }
    if (rec.mismatched > 0) {
        // Diagnostics: is a fresh bake repeatable, and does the soak agree with the second one?
        Snapshot again = fresh(nullptr);
        rec.reference_repeat_diff = int64_t(snapshot_diff(b, again));
        rec.soak_vs_repeat_diff = int64_t(snapshot_diff(a, again));
        log << "soak:   diagnostics: fresh bake vs a second fresh bake: " << rec.reference_repeat_diff
            << " brixels differ; soak vs the second fresh bake: " << rec.soak_vs_repeat_diff << "\n";
        if (std::getenv("BRIXEL_SOAK_RETOUCH")) {
            // Every instance moved onto its own transform: every voxel under an instance is rebuilt from the
            // instances of now. Does the soak context then agree (a stale brick) or not (built differently)?
            for (const Placement& p : statics) pool_.move(in.ctx, p);
            run_.drain(in.ctx, 64);
            for (const Placement& p : dyn) pool_.create(in.ctx, p, BX_INSTANCE_DYNAMIC);
            run_.update(in.ctx);
            Snapshot touched = snapshot(in.ctx);
            log << "soak:   diagnostics: after touching every static: soak vs fresh bake " << snapshot_diff(touched, b)
                << " brixels differ\n";
        }
    }
    rec.owned = uint32_t(owners.size());
    for (const auto& o : owners)
        if (o.second > 1) ++rec.double_owned;
    rec.leaked = rec.bricks_in_use > rec.owned ? rec.bricks_in_use - rec.owned : 0;
    rec.statics = uint32_t(statics.size());
    rec.dynamics = uint32_t(dyn.size());
    log << "soak: check at frame " << in.frame << ": mismatched " << rec.mismatched << ", leaked " << rec.leaked
        << ", double owned " << rec.double_owned << ", bricks " << rec.bricks_in_use << " (drain "
        << rec.drain_updates << " updates" << (rec.drain_incomplete ? ", still pending" : "")
        << (rec.check_update_deferred ? ", check update deferred" : "") << (rec.compared ? "" : ", not compared")
        << (rec.reference_deferred ? ", reference deferred" : "") << ")"
        << (rec.first_mismatch.empty() ? "" : "; first: " + rec.first_mismatch) << "\n";
    return rec;
}

}  // namespace bxlab
