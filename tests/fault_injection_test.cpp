// fault_injection_test.cpp - a failure at every backend call of a whole scenario.
//
// The scenario creates a context (two cascades, one of them also for dynamic instances), static and
// dynamic instances (one at a time and two in one call), updates (the first, a gated one that resumes
// possibly deferred work, one after a scroll and instances deleted), traces (one pass and wavefront),
// reads the stats (synchronously and from the ring), the voxel map and the atlas, profiles an update,
// and destroys the context. It runs once on the recording backend without a fault, logging the jobs each
// call records; then once for
// every failable backend call k, with call k failing (FaultBackend). In every run:
//  - the call that meets the failure returns an error code and a message, and nothing else fails;
//  - no C++ exception leaves the API;
//  - the failed call is made again and succeeds, and from then on every call records exactly the jobs
//    of the run without the fault: a failed update changed nothing its retry depends on, so the GPU
//    runs the same work and ends with the same field;
//  - once the context is destroyed every resource and pipeline it created is gone.
// HostAllocations counts the core's host allocations in a frame loop of updates: none once warm.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <functional>
#include <string>
#include <vector>

#include "brixel/brixel.h"
#include "core_test_support.h"
#include "alloc_faults.h"
#include "fault_backend.h"
#include "recording_backend.h"

using bxtest::FaultBackend;
namespace alloc_faults = bxtest::alloc_faults;
using bxtest::RecordingBackend;

namespace {

// What one run saw: per API call, its name and the jobs it recorded (after a retry, the retry's).
struct RunLog {
    std::vector<std::string> calls;
    std::vector<std::vector<std::string>> jobs;
    std::vector<std::string> problems;  // broken expectations, one message each
    uint32_t failures = 0;               // calls that met the injected failure
};

class Scenario {
public:
    Scenario(RecordingBackend& recording, FaultBackend& faults) : rec_(recording), faults_(faults) {}

    // Runs the whole scenario; returns its log.
    RunLog run()
    {
        RunLog log;
        log_ = &log;
        mesh_.reset(new bxtest::Mesh(rec_, 12));
        rays_ = rec_.make_buffer(nullptr, kRays * sizeof(bx_ray), BX_BUFFER_USAGE_STORAGE, "rays");
        hits_ = rec_.make_buffer(nullptr, kRays * sizeof(bx_hit), BX_BUFFER_USAGE_STORAGE, "hits");
        const size_t own_resources = rec_.live_resources();

        bx_context_desc desc = bxtest::small_desc(faults_.table());
        desc.cascade_count = 2;
        desc.cascades[0] = {0.25f, BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC};
        desc.cascades[1] = {1.0f, BX_CASCADE_STATIC};
        bx_context* ctx = nullptr;
        call("bx_context_create", [&] {
            char message[256] = "";
            bx_result r = bx_context_create(&desc, &ctx, message, sizeof message);
            if (r != BX_OK && std::strlen(message) == 0) log.problems.push_back("bx_context_create: no message");
            return r;
        }, nullptr);
        if (!ctx) {
            log.problems.push_back("no context");
            return finish(log, own_resources);
        }
        scratch_ = rec_.make_buffer(nullptr, bx_trace_scratch_bytes(ctx, kRays),
                                    BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT, "trace scratch");

        bx_instance_id a = 0, b = 0;
        bx_instance_desc sa = mesh_->instance(0.0f), sb = mesh_->instance(3.0f), dyn = mesh_->instance(-1.5f);
        dyn.flags = BX_INSTANCE_DYNAMIC;
        call("bx_instance_create a", [&] { return bx_instance_create(ctx, &sa, &a); }, ctx);
        call("bx_instance_create b", [&] { return bx_instance_create(ctx, &sb, &b); }, ctx);
        bx_instance_id d = 0;
        call("bx_instance_create dynamic", [&] { return bx_instance_create(ctx, &dyn, &d); }, ctx);
        bx_instance_id many[2] = {0, 0};
        const bx_instance_desc pair[2] = {mesh_->instance(1.5f), mesh_->instance(-3.0f)};
        call("bx_instance_create_many", [&] { return bx_instance_create_many(ctx, 2, pair, many); }, ctx);
        call("bx_update first", [&] { return bx_update(ctx, cmd_); }, ctx);
        call("bx_update gated", [&] { return bx_update(ctx, cmd_); }, ctx);
        bx_update_stats stats;
        call("bx_read_stats", [&] { return bx_read_stats(ctx, &stats); }, ctx);
        const float center[3] = {1.3f, 0.2f, -0.6f};
        call("bx_set_center", [&] { return bx_set_center(ctx, center); }, ctx);
        call("bx_instance_destroy b", [&] { return bx_instance_destroy(ctx, b); }, ctx);
        call("bx_instance_destroy_many", [&] { return bx_instance_destroy_many(ctx, 2, many); }, ctx);
        call("bx_update scroll", [&] { return bx_update(ctx, cmd_); }, ctx);
        bx_trace_desc one{cmd_, rays_, hits_, kRays, 0, 1, 512, 0};
        call("bx_trace one pass", [&] { return bx_trace(ctx, &one); }, ctx);
        bx_trace_desc wave = one;
        wave.scratch = scratch_;
        call("bx_trace wavefront", [&] { return bx_trace(ctx, &wave); }, ctx);
        call("bx_read_stats after scroll", [&] { return bx_read_stats(ctx, &stats); }, ctx);
        bx_delayed_stats delayed;
        call("bx_get_stats", [&] { return bx_get_stats(ctx, 1, &delayed); }, ctx);
        std::vector<uint32_t> voxels(BX_CASCADE_VOXELS);
        call("bx_read_voxel_map", [&] { return bx_read_voxel_map(ctx, 0, voxels.data()); }, ctx);
        std::vector<uint8_t> atlas(bx_atlas_bytes(ctx));
        call("bx_read_atlas", [&] { return bx_read_atlas(ctx, atlas.data(), atlas.size()); }, ctx);
        call("bx_profile_begin", [&] { return bx_profile_begin(ctx, 0, 64); }, ctx);
        call("bx_update profiled", [&] { return bx_update(ctx, cmd_); }, ctx);
        bx_profile profile;
        call("bx_profile_end", [&] { return bx_profile_end(ctx, &profile); }, ctx);
        call("bx_update last", [&] { return bx_update(ctx, cmd_); }, ctx);
        bx_context_destroy(ctx);
        rec_.table()->destroy_resource(rec_.table()->user, scratch_);
        return finish(log, own_resources);
    }

private:
    static constexpr uint32_t kRays = 64;

    // Makes one API call (again, once, if it met the injected failure) and logs the jobs it recorded.
    void call(const std::string& name, const std::function<bx_result()>& f, const bx_context* ctx)
    {
        RunLog& log = *log_;
        // One attempt of the call; false (and a problem logged) when an exception left the API.
        auto attempt = [&](bx_result& r, const char* which) {
            try {
                r = counted(f);
                return true;
            } catch (...) {
                log.problems.push_back(name + ": a C++ exception left the API" + which);
                return false;
            }
        };
        rec_.clear_jobs();
        const bool fired_before = fired();
        bx_result r = BX_OK;
        if (!attempt(r, "")) return;
        if (r != BX_OK) {
            if (fired_before || !fired()) {
                log.problems.push_back(name + ": failed (" + bx_result_name(r) + ") without the injected failure");
                return;
            }
            ++log.failures;
            if (ctx && std::strlen(bx_context_last_error(ctx)) == 0)
                log.problems.push_back(name + ": failed without a message (" + faults_.fired_entry() + ")");
            if (alloc_faults::fired() && r != BX_ERROR_OUT_OF_MEMORY)
                log.problems.push_back(name + ": a host allocation failure returned " + bx_result_name(r));
            rec_.clear_jobs();  // the caller discards the command list of a failed call
            if (!attempt(r, " on the retry")) return;
            if (r != BX_OK) {
                log.problems.push_back(name + ": the retry failed too: " + (ctx ? bx_context_last_error(ctx) : ""));
                return;
            }
        } else if (ctx && bx_context_last_error(ctx)[0] != '\0') {
            log.problems.push_back(name + ": succeeded but left a message: " + bx_context_last_error(ctx));
        }
        log.calls.push_back(name);
        log.jobs.push_back(bxtest::describe_jobs(rec_));
    }

    // Either injected failure (only one is armed at a time).
    bool fired() const { return faults_.fired() || alloc_faults::fired(); }

    // The call with the host allocations it makes counted (and failed when armed).
    static bx_result counted(const std::function<bx_result()>& f)
    {
        struct Counting {
            Counting() { alloc_faults::set_counting(true); }
            ~Counting() { alloc_faults::set_counting(false); }
        } counting;
        return f();
    }

    RunLog finish(RunLog& log, size_t own_resources)
    {
        if (rec_.live_resources() != own_resources)
            log.problems.push_back("resources leaked: " + std::to_string(rec_.live_resources()) + " live, " +
                                   std::to_string(own_resources) + " expected");
        if (rec_.live_pipelines() != 0)
            log.problems.push_back("pipelines leaked: " + std::to_string(rec_.live_pipelines()));
        rec_.table()->destroy_resource(rec_.table()->user, rays_);
        rec_.table()->destroy_resource(rec_.table()->user, hits_);
        mesh_.reset();
        if (!rec_.violations().empty()) log.problems.push_back("contract violations:\n" + rec_.violation_report());
        rec_.clear_violations();
        log_ = nullptr;
        return log;
    }

    RecordingBackend& rec_;
    FaultBackend& faults_;
    RunLog* log_ = nullptr;
    std::unique_ptr<bxtest::Mesh> mesh_;
    bx_resource rays_ = 0, hits_ = 0, scratch_ = 0;
    int command_storage_ = 0;
    void* cmd_ = &command_storage_;
};

// What every run with one injected failure must show, against the run without a fault.
void expect_like_reference(const RunLog& run, const RunLog& reference, bool fired)
{
    EXPECT_TRUE(fired) << "the failure never happened";
    EXPECT_EQ(run.failures, 1u) << "one call should have met the failure";
    for (const std::string& p : run.problems) ADD_FAILURE() << p;
    EXPECT_EQ(run.calls, reference.calls);
    for (size_t c = 0; c < run.jobs.size() && c < reference.jobs.size(); ++c)
        if (run.jobs[c] != reference.jobs[c]) {
            ADD_FAILURE() << run.calls[c] << " recorded other jobs than without the fault";
            break;
        }
}

TEST(FaultInjection, EveryBackendCallOfAScenarioFailsOnceAndNothingBreaks)
{
    RecordingBackend recording;
    FaultBackend faults(recording.table());
    Scenario scenario(recording, faults);
    const uint64_t calls_before = faults.calls();
    const RunLog reference = scenario.run();
    const uint64_t calls = faults.calls() - calls_before;
    for (const std::string& p : reference.problems) ADD_FAILURE() << "without a fault: " << p;
    ASSERT_GT(calls, 100u) << "the scenario makes too few backend calls to test";
    ASSERT_EQ(reference.failures, 0u);

    uint64_t failed_runs = 0;
    for (uint64_t k = 1; k <= calls; ++k) {
        faults.fail_call(k);
        const RunLog run = scenario.run();
        const bool fired = faults.fired();
        SCOPED_TRACE("failure at backend call " + std::to_string(k) + " of " + std::to_string(calls) + " (" +
                     faults.fired_entry() + ")");
        faults.fail_call(0);
        expect_like_reference(run, reference, fired);
        if (HasFailure() && ++failed_runs >= 3) break;  // a few failing k say it all
    }
    std::printf("fault injection: %llu backend calls, each failed once\n", (unsigned long long)calls);
}

// The same scenario with each host allocation the core makes failing in turn: the call returns
// BX_ERROR_OUT_OF_MEMORY with a message, changes nothing its retry depends on, and nothing throws or leaks.
TEST(FaultInjection, EveryHostAllocationOfAScenarioFailsOnceAndNothingBreaks)
{
    RecordingBackend recording;
    FaultBackend faults(recording.table());
    Scenario scenario(recording, faults);
    const uint64_t before = alloc_faults::counted();
    const RunLog reference = scenario.run();
    const uint64_t allocations = alloc_faults::counted() - before;
    for (const std::string& p : reference.problems) ADD_FAILURE() << "without a fault: " << p;
    ASSERT_GT(allocations, 10u) << "the scenario makes too few host allocations to test";

    uint64_t failed_runs = 0;
    for (uint64_t k = 1; k <= allocations; ++k) {
        alloc_faults::arm(k);
        const RunLog run = scenario.run();
        const bool fired = alloc_faults::fired();
        alloc_faults::arm(0);
        SCOPED_TRACE("failure at host allocation " + std::to_string(k) + " of " + std::to_string(allocations));
        expect_like_reference(run, reference, fired);
        if (HasFailure() && ++failed_runs >= 3) break;
    }
    std::printf("fault injection: %llu host allocations, each failed once\n", (unsigned long long)allocations);
}

}  // namespace

namespace {

// Host allocations the core makes in f (FaultBackend keeps the recording backend's own out of the count).
uint64_t core_allocations(const std::function<bx_result()>& f, bx_result* result)
{
    alloc_faults::set_counting(true);
    const uint64_t before = alloc_faults::counted();
    *result = f();
    const uint64_t n = alloc_faults::counted() - before;
    alloc_faults::set_counting(false);
    return n;
}

// An engine creates a dynamic instance and calls bx_update every frame: once earlier frames have grown the
// context's scratch and its instance pool, neither makes a host allocation, whether the update scrolls
// and bakes the dynamic instance, rebuilds where the previous frame's dynamic instance was, or is gated
// on the work a previous build may have left; with the default triangle budget and with every build
// split. The same round of frames runs twice to warm up, then three times counted.
TEST(HostAllocations, FrameLoopMakesNoneOnceWarm)
{
    for (uint32_t triangle_budget : {0u, 8u}) {  // 0: the desc's default; 8: every build split
        SCOPED_TRACE("max_triangles_per_update " + std::to_string(triangle_budget));
        RecordingBackend rec;
        FaultBackend faults(rec.table());
        bxtest::Mesh mesh(rec, 12);
        bx_context_desc desc = bxtest::small_desc(faults.table());
        desc.cascade_count = 2;
        desc.cascades[0] = {0.25f, BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC};
        desc.cascades[1] = {1.0f, BX_CASCADE_STATIC};
        if (triangle_budget) desc.max_triangles_per_update = triangle_budget;
        bx_context* ctx = nullptr;
        ASSERT_EQ(bx_context_create(&desc, &ctx, nullptr, 0), BX_OK);
        const bx_instance_desc statics[2] = {mesh.instance(0.0f), mesh.instance(2.0f)};
        bx_instance_id ids[2] = {0, 0};
        ASSERT_EQ(bx_instance_create_many(ctx, 2, statics, ids), BX_OK);
        bx_instance_desc dyn = mesh.instance(-1.5f);
        dyn.flags = BX_INSTANCE_DYNAMIC;
        int storage = 0;
        void* cmd = &storage;
        ASSERT_EQ(bx_update(ctx, cmd), BX_OK);
        uint64_t counted = 0;
        for (int round = 0; round < 5; ++round) {
            for (int frame = 0; frame < 4; ++frame) {
                bx_instance_id d = 0;
                bx_result created = BX_OK;
                const uint64_t creates = core_allocations([&] { return bx_instance_create(ctx, &dyn, &d); }, &created);
                ASSERT_EQ(created, BX_OK) << bx_context_last_error(ctx);
                if (round >= 2) {
                    EXPECT_EQ(creates, 0u) << "round " << round << " frame " << frame << ": the dynamic instance's create";
                    counted += creates;
                }
                // One voxel of cascade 0 on every axis, out and back (frames 0-1 out, 2-3 back).
                const float step = frame < 2 ? 0.25f * float(frame + 1) : 0.25f * float(3 - frame);
                const float center[3] = {step, step, -step};
                ASSERT_EQ(bx_set_center(ctx, center), BX_OK);
                const char* kinds[3] = {"the update that scrolls", "the one after it", "the gated one"};
                for (int k = 0; k < 3; ++k) {
                    rec.clear_jobs();
                    bx_result r = BX_OK;
                    const uint64_t n = core_allocations([&] { return bx_update(ctx, cmd); }, &r);
                    ASSERT_EQ(r, BX_OK) << bx_context_last_error(ctx);
                    bool gate = false;
                    for (const bxtest::Job& job : rec.jobs())
                        gate = gate || (job.type == bxtest::Job::DISPATCH && job.pass == BX_PASS_GATE);
                    EXPECT_EQ(gate, k == 2) << kinds[k];
                    if (round < 2) continue;
                    EXPECT_EQ(n, 0u) << "round " << round << " frame " << frame << ": " << kinds[k];
                    counted += n;
                }
                bx_update_stats stats;
                ASSERT_EQ(bx_read_stats(ctx, &stats), BX_OK);  // (zeros here: nothing runs the GPU work)
            }
        }
        std::printf("max_triangles_per_update %u: %llu host allocations in the 12 counted frames (12 creates, 36 updates)\n",
                    triangle_budget, (unsigned long long)counted);
        bx_context_destroy(ctx);
        EXPECT_TRUE(rec.violations().empty()) << rec.violation_report();
    }
}

}  // namespace
