// soak.cpp - `brixel soak` (see soak.h): the timings, then the scenario's frames with a check every
// check_every frames, then the report.
#include "soak.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "brixel/brixel.h"
#include "brixel_conformance/bake.h"
#include "brixel_conformance/check.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/stats.h"
#include "soak_checker.h"
#include "soak_scenario.h"
#include "soak_world.h"

namespace bxlab {
namespace {

using bxc::check;

// GPU times (medians of 5) of the basic update kinds, on a context of the initial static scene.
struct Timings {
    double full_ms = 0, nochange_ms = 0, scroll_ms = 0, dynamic_ms = 0;
    // Per pass (bx_pass), medians over the same updates, with GPU timestamps: where each kind's time goes.
    enum Kind { kFull, kScroll, kDynamic, kKinds };
    double pass_ms[kKinds][BX_PASS_COUNT] = {};
    uint32_t full_bricks = 0;         // bricks of the full build (all cascades)
    uint32_t max_cascade_bricks = 0;  // of its largest cascade
};

Timings measure_timings(const bxc::GpuHost& host, const Pool& pool, Runner& run, const Budgets& budgets,
                        const std::vector<Placement>& statics, std::ostream& log) {
    const float home[3] = {0, 0, 0};
    const float v = budgets.voxel;
    log << "soak: timing context (" << statics.size() << " static instances)\n";
    Timings t;
    std::vector<double> full, nochange, scroll, dynamic;
    std::vector<double> passes[Timings::kKinds][BX_PASS_COUNT];
    bx_profile profile;
    bx_profile* prof = run.timestamps ? &profile : nullptr;
    auto timed = [&](bx_context* ctx, Timings::Kind kind) {
        double ms = run.update(ctx, 0, prof);
        if (prof && profile.untimed_dispatches == 0)  // only complete profiles
            for (int p = 0; p < BX_PASS_COUNT; ++p) passes[kind][p].push_back(profile.pass_ms[p]);
        return ms;
    };
    for (int rep = 0; rep < 5; ++rep) {
        bx_context* ctx = make_context(host, home, budgets);
        for (const Placement& p : statics) pool.create(ctx, p, BX_INSTANCE_STATIC);
        full.push_back(timed(ctx, Timings::kFull));
        bx_update_stats s = run.stats(ctx);
        if (Runner::deferred(s)) log << "soak: warning: the full build deferred work with an ample budget\n";
        if (rep == 0) {
            t.full_bricks = s.bricks_in_use;
            std::vector<uint32_t> map(BX_CASCADE_VOXELS);
            for (uint32_t c = 0; c < kCascades; ++c) {
                check(bx_read_voxel_map(ctx, c, map.data()), "bx_read_voxel_map", ctx);
                uint32_t n = uint32_t(std::count_if(map.begin(), map.end(), is_brick));
                t.max_cascade_bricks = std::max(t.max_cascade_bricks, n);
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
                scroll.push_back(timed(ctx, Timings::kScroll));
                run.stats(ctx);
                run.update(ctx);  // settle
                run.stats(ctx);
            }
            for (int k = 0; k < 6; ++k) {
                const float tr[3] = {float(0.3 * k - 0.8), 0.1f, 0.2f};
                pool.create(ctx, place(Scenario::kSphere, 0, 0.4f, tr), BX_INSTANCE_DYNAMIC);
                if (k == 0) {
                    run.update(ctx);
                } else {
                    dynamic.push_back(timed(ctx, Timings::kDynamic));
                }
                run.stats(ctx);
            }
        }
        bx_context_destroy(ctx);
    }
    t.full_ms = bxc::median(full);
    t.nochange_ms = bxc::median(nochange);
    t.scroll_ms = bxc::median(scroll);
    t.dynamic_ms = bxc::median(dynamic);
    for (int k = 0; k < Timings::kKinds; ++k)
        for (int p = 0; p < BX_PASS_COUNT; ++p)
            t.pass_ms[k][p] = passes[k][p].empty() ? NAN : bxc::median(passes[k][p]);
    return t;
}

// The most bricks the scenario's scene needs at once: a dry run of its frames (the same draws, on a context
// that is never updated), with a fresh bake of its instances, static and dynamic, at every teleport and
// every check_every frames. An atlas sized from it holds the scene at every frame (the scene changes little
// between two bakes: a few static instances, a few voxels of centre), so that the soak measures deferral
// by the brick budget and an atlas near full, not a scene that cannot fit.
uint32_t measure_peak_bricks(const bxc::GpuHost& host, const Pool& pool, Runner& run, const ScenarioShape& shape,
                             const SoakOptions& opt, float v, const Budgets& ample, bool fixed_center, bool no_dynamic,
                             uint32_t check_every, std::ostream& log) {
    Scenario dry(pool, shape, opt.seed, v, fixed_center, true);
    Budgets small = ample;
    small.atlas = 4096;
    small.max_bricks = 64;
    bx_context* ctx = make_context(host, dry.first_center(), small);
    dry.start(ctx);
    uint32_t peak = 0, bakes = 0;
    for (uint32_t frame = 1; frame <= opt.frames; ++frame) {
        const uint64_t teleports = dry.teleports();
        dry.frame(ctx, frame);
        if (dry.teleports() == teleports && frame % check_every != 0 && frame != 1) continue;
        bx_context* probe = make_context(host, dry.center(), ample);
        for (const Placement& p : dry.statics()) pool.create(probe, p, BX_INSTANCE_STATIC);
        if (!no_dynamic)
            for (const Placement& p : dry.dynamic_placements(frame)) pool.create(probe, p, BX_INSTANCE_DYNAMIC);
        run.update(probe);
        peak = std::max(peak, run.stats(probe).bricks_in_use);
        ++bakes;
        bx_context_destroy(probe);
    }
    bx_context_destroy(ctx);
    log << "soak: the scene needs at most " << peak << " bricks at once (" << bakes << " bakes of a dry run)\n";
    return peak;
}

// BRIXEL_SOAK_WATCH=c,x,y,z (a debugging knob): logs every frame at which cascade c's voxel map entry at
// world point (x,y,z) changes, and every static instance created, moved or destroyed.
class VoxelWatch {
public:
    VoxelWatch() {
        if (const char* e = std::getenv("BRIXEL_SOAK_WATCH"))
            on_ = std::sscanf(e, "%u,%lf,%lf,%lf", &cascade_, &world_[0], &world_[1], &world_[2]) == 4;
        if (on_) map_.resize(BX_CASCADE_VOXELS);
    }
    void before_frame(const Scenario& scenario) {
        if (on_) before_ = scenario.statics();
    }
    void after_frame(const Scenario& scenario, std::ostream& log) const {
        if (!on_) return;
        const std::vector<Placement>& now = scenario.statics();
        auto same = [](const Placement& a, const Placement& b) {
            return a.id == b.id && std::memcmp(a.transform, b.transform, sizeof a.transform) == 0;
        };
        for (const Placement& p : now)
            if (std::none_of(before_.begin(), before_.end(), [&](const Placement& q) { return same(p, q); }))
                log << "soak: watch: static id " << p.id << " now at (" << num(p.transform[3]) << ","
                    << num(p.transform[7]) << "," << num(p.transform[11]) << ")\n";
        for (const Placement& q : before_)
            if (std::none_of(now.begin(), now.end(), [&](const Placement& p) { return p.id == q.id; }))
                log << "soak: watch: static id " << q.id << " destroyed\n";
    }
    void after_update(bx_context* ctx, uint32_t frame, uint32_t mask, const Scenario& scenario, std::ostream& log) {
        if (!on_) return;
        bx_cascade_info info;
        check(bx_get_cascade_info(ctx, cascade_, &info), "bx_get_cascade_info", ctx);
        const double gmin[3] = {info.grid_min.x, info.grid_min.y, info.grid_min.z};
        int64_t v[3];
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
            v[a] = int64_t(std::floor((world_[a] - gmin[a]) / info.voxel_size));
            inside = inside && v[a] >= 0 && v[a] < int64_t(BX_CASCADE_RES);
        }
        uint32_t e = kOutside;
        if (inside) {
            check(bx_read_voxel_map(ctx, cascade_, map_.data()), "bx_read_voxel_map", ctx);
            e = map_[size_t((v[2] * BX_CASCADE_RES + v[1]) * BX_CASCADE_RES + v[0])];
        }
        if (e != last_)
            log << "soak: watch frame " << frame << ": entry " << e << " at voxel (" << v[0] << "," << v[1] << ","
                << v[2] << "), mask " << mask << ", centre (" << num(scenario.center()[0]) << ","
                << num(scenario.center()[1]) << "," << num(scenario.center()[2]) << ")\n";
        last_ = e;
    }

private:
    static const uint32_t kOutside = 0xFFFFFFFDu;  // the point is outside the cascade
    bool on_ = false;
    uint32_t cascade_ = 0, last_ = 0;
    double world_[3] = {0, 0, 0};
    std::vector<uint32_t> map_;
    std::vector<Placement> before_;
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

    Pool pool;
    pool.host = &host;
    pool.meshes.push_back(normalized(bxc::load_scene(opt.data_dir + "/bunny.obj"), "bunny"));
    pool.meshes.push_back(normalized(bxc::load_scene(opt.data_dir + "/teapot.obj"), "teapot"));
    pool.meshes.push_back(uv_sphere());
    pool.upload_all();

    // Debugging knobs (environment): BRIXEL_SOAK_CHECK_EVERY=N checks every N frames; BRIXEL_SOAK_NO_DYNAMIC=1
    // leaves the dynamic instances out, BRIXEL_SOAK_FIXED_CENTER=1 keeps the centre still (the random draws stay
    // the same); BRIXEL_SOAK_WATCH follows one voxel (VoxelWatch); BRIXEL_SOAK_RETOUCH=1 rebuilds the soak context
    // after a mismatch (soak_checker.cpp).
    uint32_t check_every = opt.check_every;
    if (const char* e = std::getenv("BRIXEL_SOAK_CHECK_EVERY")) check_every = std::max(1, std::atoi(e));
    const bool no_dynamic = std::getenv("BRIXEL_SOAK_NO_DYNAMIC") != nullptr;
    const bool fixed_center = std::getenv("BRIXEL_SOAK_FIXED_CENTER") != nullptr;

    const ScenarioShape shape = opt.harsh ? harsh_shape() : normal_shape();
    const Budgets timing = timing_budgets(shape);
    const float v = timing.voxel;
    Scenario scenario(pool, shape, opt.seed, v, fixed_center, no_dynamic);
    const Timings t = measure_timings(host, pool, run, timing, scenario.statics(), log);
    // Teleports onto the meshes put the finest cascades where the scene is densest: the full bake that
    // sizes the brick budget (and, unless the shape measures the scene's peak, the atlas) is the largest of
    // those centred on the first centre and on up to 15 of the initial static instances.
    uint32_t full_bricks = t.full_bricks;
    if (shape.teleport_onto_meshes) {
        const std::vector<Placement>& statics = scenario.statics();
        for (size_t k = 1; k < statics.size() && k <= 15; ++k) {
            const float at[3] = {statics[k].transform[3], statics[k].transform[7], statics[k].transform[11]};
            bx_context* probe = make_context(host, at, timing);
            for (const Placement& p : statics) pool.create(probe, p, BX_INSTANCE_STATIC);
            run.update(probe);
            full_bricks = std::max(full_bricks, run.stats(probe).bricks_in_use);
            bx_context_destroy(probe);
        }
    }
    const uint32_t scene_peak = shape.measure_peak ? measure_peak_bricks(host, pool, run, shape, opt, v, timing,
                                                                         fixed_center, no_dynamic, check_every, log)
                                                   : 0u;
    SoakBudgets budgets = soak_budgets(shape, timing, full_bricks, scene_peak);
    if (opt.max_triangles) budgets.small.max_triangles = opt.max_triangles;
    log << "soak: full bake " << t.full_bricks << " bricks (the largest over the centres " << full_bricks
        << ", largest cascade " << t.max_cascade_bricks
        << "); max_bricks_per_update " << budgets.small.max_bricks << ", atlas " << budgets.small.atlas
        << " bricks, max_triangles_per_update " << budgets.small.max_triangles << "\n";

    bx_context* ctx = make_context(host, scenario.first_center(), budgets.small);
    scenario.start(ctx);
    Checker checker(host, pool, run, budgets.ample);
    UpdateLedger ledger;
    std::vector<CheckRecord> checks;

    // The context's GPU memory (bx_gpu_bytes) after every update, the atlas's fullest, the most live
    // instances and the voxels left unbuilt for want of a brick.
    const uint64_t gpu_bytes0 = bx_gpu_bytes(ctx);
    uint64_t gpu_bytes_min = gpu_bytes0, gpu_bytes_max = gpu_bytes0, allocation_failures = 0;
    uint32_t peak_bricks = 0, max_live = 0;

    VoxelWatch watch;
    log << "soak: " << opt.frames << " frames, seed " << opt.seed << (opt.harsh ? ", harsh" : "") << "\n";
    for (uint32_t frame = 1; frame <= opt.frames; ++frame) {
        watch.before_frame(scenario);
        std::vector<Placement> dyn = scenario.frame(ctx, frame);
        watch.after_frame(scenario, log);
        max_live = std::max(max_live, bx_instance_count(ctx));
        uint32_t mask = bx_time_slice_dynamic(ctx, frame);
        run.update(ctx, mask);
        const bx_update_stats s = run.stats(ctx);
        ledger.account(frame, s, run.cascade_stats(ctx));
        peak_bricks = std::max(peak_bricks, s.bricks_in_use);
        allocation_failures += s.allocation_failures;
        const uint64_t bytes = bx_gpu_bytes(ctx);
        gpu_bytes_min = std::min(gpu_bytes_min, bytes);
        gpu_bytes_max = std::max(gpu_bytes_max, bytes);

        watch.after_update(ctx, frame, mask, scenario, log);
        if (frame % check_every == 0 || frame == opt.frames) {
            CheckInput in;
            in.ctx = ctx;
            in.frame = frame;
            in.first_center = scenario.first_center();
            in.center = scenario.center();
            in.statics = &scenario.statics();
            in.dynamics = &dyn;
            checks.push_back(checker.run(in, ledger, log));
        }
        if (frame % 250 == 0)
            log << "soak: frame " << frame << ", " << scenario.statics().size() << " statics, deferred updates "
                << ledger.deferred_updates << ", "
                << std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() << " s\n";
    }
    const bool still_pending = ledger.finish();
    bx_context_destroy(ctx);
    pool.release();
    const uint32_t validation_errors = validation() - validation0;
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    uint64_t mismatched = 0, leaked = 0, double_owned = 0;
    uint32_t reference_bricks_max = 0;  // the most bricks a fresh bake of the scene took at a check
    uint32_t compared = 0, drain_max = 0;  // checks whose field was complete and compared; the longest drain
    for (const CheckRecord& c : checks) {
        compared += c.compared ? 1u : 0u;
        drain_max = std::max(drain_max, c.drain_updates);
        reference_bricks_max = std::max(reference_bricks_max, c.reference_bricks);
        mismatched += c.mismatched;
        leaked += c.leaked;
        double_owned += c.double_owned;
    }
    const uint64_t deferred_updates = ledger.deferred_updates, total_updates = ledger.updates;
    const uint32_t max_pending = ledger.max_pending;
    const double atlas_fill = double(peak_bricks) / double(budgets.small.atlas);

    // ---- Report ------------------------------------------------------------------------------------
    const std::string device = host.device_name.empty() ? caps.device_name : host.device_name;
    const double r_nochange = t.full_ms > 0 ? t.nochange_ms / t.full_ms : NAN;
    const double r_scroll = t.full_ms > 0 ? t.scroll_ms / t.full_ms : NAN;
    const char* kind_names[Timings::kKinds] = {"full_build", "scroll_1_voxel", "dynamic_update"};
    // "name": ms for each pass that ran in that kind of update (medians), as JSON members or as text.
    auto pass_list = [&](int kind, bool json) {
        std::ostringstream o;
        bool first = true;
        for (int p = 0; p < BX_PASS_COUNT; ++p) {
            const double ms = t.pass_ms[kind][p];
            if (!(ms > 0)) continue;
            const char* name = bx_pass_name(bx_pass(p));
            o << (first ? "" : json ? ", " : " ");
            if (json)
                o << bxc::json_quote(name) << ": " << num(ms);
            else
                o << name << " " << num(ms);
            first = false;
        }
        return o.str();
    };
    std::ostringstream j;
    j << "{\n  \"frames\": " << opt.frames << ",\n  \"checks\": " << checks.size()
      << ",\n  \"compared_checks\": " << compared << ",\n  \"longest_drain_updates\": " << drain_max
      << ",\n  \"mismatched_brixels\": " << mismatched << ",\n  \"leaked_bricks\": " << leaked
      << ",\n  \"double_owned_bricks\": " << double_owned << ",\n  \"validation_errors\": " << validation_errors
      << ",\n  \"deferred_updates\": " << deferred_updates << ",\n  \"max_pending_frames\": " << max_pending
      << ",\n  \"max_pending_run\": {\"cascade\": " << ledger.max_pending_cascade << ", \"first_frame\": "
      << ledger.max_pending_frame << "}"
      << ",\n  \"harsh\": " << (opt.harsh ? "true" : "false") << ",\n  \"gpu_bytes_min\": " << gpu_bytes_min
      << ",\n  \"gpu_bytes_max\": " << gpu_bytes_max << ",\n  \"atlas_peak_fill\": " << num(atlas_fill)
      << ",\n  \"allocation_failures\": " << allocation_failures << ",\n  \"max_live_instances\": " << max_live
      << ",\n  \"timings_ms\": {\"full_build\": " << num(t.full_ms) << ", \"nochange_update\": " << num(t.nochange_ms)
      << ", \"scroll_1_voxel\": " << num(t.scroll_ms) << ", \"dynamic_update\": " << num(t.dynamic_ms) << "},\n"
      << "  \"passes_ms\": {";
    for (int k = 0; k < Timings::kKinds; ++k)
        j << (k ? ", " : "") << "\"" << kind_names[k] << "\": {" << pass_list(k, true) << "}";
    j << "},\n"
      << "  \"seed\": " << opt.seed << ",\n  \"device\": " << bxc::json_quote(device)
      << ",\n  \"gpu_timestamps\": " << (run.timestamps ? "true" : "false")
      << ",\n  \"ratio_nochange_full\": " << num(r_nochange) << ",\n  \"ratio_scroll_full\": " << num(r_scroll)
      << ",\n  \"updates\": " << total_updates << ",\n  \"pending_at_end\": " << (still_pending ? "true" : "false")
      << ",\n  \"static_creates\": " << scenario.creates() << ",\n  \"static_deletes\": " << scenario.deletes()
      << ",\n  \"static_moves\": " << scenario.moves() << ",\n  \"teleports\": " << scenario.teleports()
      << ",\n  \"config\": {\"cascades\": " << kCascades << ", \"voxel_sizes\": [" << num(v) << ", " << num(2 * v)
      << ", " << num(4 * v) << "], \"max_bricks_per_update\": " << budgets.small.max_bricks
      << ", \"max_triangles_per_update\": " << budgets.small.max_triangles
      << ", \"atlas_brick_capacity\": " << budgets.small.atlas << ", \"full_build_bricks\": " << t.full_bricks
      << ", \"sizing_full_build_bricks\": " << full_bricks << ", \"sizing_peak_scene_bricks\": " << scene_peak
      << ", \"reference_bricks_max\": " << reference_bricks_max
      << ", \"largest_cascade_bricks\": " << t.max_cascade_bricks << ", \"max_instances\": " << kMaxInstances
      << ", \"initial_statics\": " << shape.initial_statics << ", \"max_statics\": " << shape.max_statics
      << "},\n  \"wall_s\": " << num(wall_s)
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
          << ", \"compared\": " << (c.compared ? "true" : "false")
          << ", \"reference_updates\": " << c.reference_updates << ", \"center\": [" << num(c.center[0]) << ", "
          << num(c.center[1]) << ", " << num(c.center[2]) << "], \"first_mismatch\": " << bxc::json_quote(c.first_mismatch)
          << ", \"reference_repeat_diff\": " << c.reference_repeat_diff << ", \"soak_vs_repeat_diff\": " << c.soak_vs_repeat_diff
          << "}";
    }
    j << "\n  ]\n}\n";

    auto pf = [](bool ok) { return ok ? "PASS" : "FAIL"; };
    out << "brixel soak: " << opt.frames << " frames, seed " << opt.seed << ", " << checks.size() << " checks, "
        << num(wall_s) << " s on " << device << "\n";
    out << "  " << pf(compared == checks.size()) << " compared_checks      " << compared << " of " << checks.size()
        << " (longest drain " << drain_max << " updates"
        << (compared == checks.size() ? std::string()
                                      : "; the others still pending after " + std::to_string(kDrainUpdates) +
                                            " updates or their check update deferred")
        << ")\n";
    out << "  " << pf(mismatched == 0) << " mismatched_brixels   " << mismatched << " (bound 0)\n";
    out << "  " << pf(leaked == 0) << " leaked_bricks        " << leaked << " (bound 0)\n";
    out << "  " << pf(double_owned == 0) << " double_owned_bricks  " << double_owned << " (bound 0)\n";
    out << "  " << pf(validation_errors == 0) << " validation_errors    " << validation_errors << " (bound 0)\n";
    out << "  " << pf(deferred_updates >= shape.min_deferred_bound) << " deferred_updates     " << deferred_updates
        << " of " << total_updates << " updates (bound >= " << shape.min_deferred_bound << ")\n";
    out << "  " << pf(max_pending <= shape.max_pending_bound) << " max_pending_frames   " << max_pending
        << " (bound <= " << shape.max_pending_bound << ")\n";
    out << "  " << pf(gpu_bytes_min == gpu_bytes_max) << " gpu_bytes            " << gpu_bytes_min << " .. "
        << gpu_bytes_max << " (bound: constant)\n";
    out << "  atlas                " << peak_bricks << " of " << budgets.small.atlas << " bricks at its fullest ("
        << num(atlas_fill) << "), " << allocation_failures << " allocation failures; " << max_live << " of "
        << kMaxInstances << " instances at most\n";
    out << "  timings_ms (GPU" << (run.timestamps ? " timestamps" : ", wall clock") << ", medians of 5): full_build "
        << num(t.full_ms) << ", nochange_update " << num(t.nochange_ms) << ", scroll_1_voxel " << num(t.scroll_ms)
        << ", dynamic_update " << num(t.dynamic_ms) << "\n";
    if (run.timestamps)
        for (int k = 0; k < Timings::kKinds; ++k)
            out << "  passes of " << kind_names[k] << " (ms, medians): "
                << (std::isnan(t.pass_ms[k][0]) ? std::string("not timed (more dispatches than the query slots)")
                                                : pass_list(k, false))
                << "\n";
    out << "  " << pf(r_nochange <= 0.05) << " nochange / full      " << num(r_nochange) << " (bound <= 0.05)\n";
    out << "  " << pf(r_scroll <= 0.15) << " scroll / full        " << num(r_scroll) << " (bound <= 0.15)\n";

    SoakResult res;
    res.json = j.str();
    res.correct = compared == checks.size() && mismatched == 0 && leaked == 0 && double_owned == 0 &&
                  validation_errors == 0 && gpu_bytes_min == gpu_bytes_max;
    return res;
}

}  // namespace bxlab
