// trace_api_test.cpp - bx_trace as recorded work (TraceTest): what it rejects, the one-pass dispatch, the
// wavefront trace's scratch and its passes, ray counts past the group limit.
// Runs in core_api_test on the recording backend, without a GPU; every CoreTest ends with the recording
// backend's contract check and a leak check (CoreTest::TearDown, core_test_support.h).
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "brixel/brixel.h"
#include "core_test_support.h"
#include "pass_constants.h"  // the passes' push constants, as the recorded jobs carry them
#include "recording_backend.h"

using bxtest::CoreTest;
using bxtest::Job;
using bxtest::pass_list;

namespace {

// ---- bx_trace ----------------------------------------------------------------------------------------

class TraceTest : public CoreTest {
protected:
    void SetUp() override {
        CoreTest::SetUp();
        desc.cascade_count = 2;
        desc.cascades[1] = {2.0f, BX_CASCADE_STATIC};
        create();
        rays = backend.make_buffer(nullptr, 1024 * sizeof(bx_ray), BX_BUFFER_USAGE_STORAGE, "rays");
        hits = backend.make_buffer(nullptr, 1024 * sizeof(bx_hit), BX_BUFFER_USAGE_STORAGE, "hits");
        update();
        backend.clear_jobs();
    }
    void TearDown() override {
        backend.table()->destroy_resource(backend.table()->user, rays);
        backend.table()->destroy_resource(backend.table()->user, hits);
        CoreTest::TearDown();
    }
    bx_trace_desc valid(uint32_t ray_count = 1024) const {
        return bx_trace_desc{command_list, rays, hits, ray_count, 0, 1, 512, 0};
    }
    bx_resource rays = 0, hits = 0;
};

TEST_F(TraceTest, RejectsInvalidInput) {
    bx_trace_desc trace = valid();
    EXPECT_EQ(bx_trace(nullptr, &trace), BX_ERROR_NULL_POINTER);
    EXPECT_EQ(bx_trace(context, nullptr), BX_ERROR_NULL_POINTER);
    EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);

    const std::vector<std::pair<const char*, std::function<void(bx_trace_desc&)>>> cases = {
        {"command_list NULL", [](bx_trace_desc& t) { t.command_list = nullptr; }},
        {"rays 0", [](bx_trace_desc& t) { t.rays = 0; }},
        {"hits 0", [](bx_trace_desc& t) { t.hits = 0; }},
        {"ray_count 0", [](bx_trace_desc& t) { t.ray_count = 0; }},
        {"cascade_first > cascade_last", [](bx_trace_desc& t) { t.cascade_first = 1; t.cascade_last = 0; }},
        {"cascade_last == cascade_count", [](bx_trace_desc& t) { t.cascade_last = 2; }},
        {"cascade_first == cascade_last == cascade_count", [](bx_trace_desc& t) { t.cascade_first = t.cascade_last = 2; }},
        {"cascade_last huge", [](bx_trace_desc& t) { t.cascade_last = 0xFFFFFFFFu; }},
        {"max_iterations 0", [](bx_trace_desc& t) { t.max_iterations = 0; }},
        // The buffers hold 1024 rays and hits (the recording backend reports buffer sizes).
        {"ray_count past the rays and hits buffers", [](bx_trace_desc& t) { t.ray_count = 1025; }},
        {"rays an unknown handle", [](bx_trace_desc& t) { t.rays = 0x7777777777ull; }},
        {"scratch too small (the hits buffer)", [this](bx_trace_desc& t) { t.scratch = hits; }},
    };
    for (const auto& entry : cases) {
        SCOPED_TRACE(entry.first);
        trace = valid();
        entry.second(trace);
        const bx_result result = bx_trace(context, &trace);
        if (trace.command_list == nullptr) {
            EXPECT_EQ(result, BX_ERROR_NULL_POINTER);
        } else if (trace.rays == 0 || trace.hits == 0) {
            EXPECT_TRUE(result == BX_ERROR_INVALID_ARGUMENT || result == BX_ERROR_NULL_POINTER) << bx_result_name(result);
        } else {
            EXPECT_EQ(result, BX_ERROR_INVALID_ARGUMENT) << bx_result_name(result);
        }
        EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u);
    }
    EXPECT_TRUE(backend.jobs().empty()) << "a rejected bx_trace recorded work";
}

TEST_F(TraceTest, RejectsAHitsBufferTooSmallForTheRays) {
    const bx_resource more_rays = backend.make_virtual_buffer(2048 * sizeof(bx_ray), BX_BUFFER_USAGE_STORAGE, "2048 rays");
    bx_trace_desc trace = valid(1025);
    trace.rays = more_rays;
    EXPECT_EQ(bx_trace(context, &trace), BX_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(bx_context_last_error(context)).find("hits"), std::string::npos) << bx_context_last_error(context);
    trace.ray_count = 1024;  // what the hits buffer holds
    EXPECT_EQ(bx_trace(context, &trace), BX_OK) << bx_context_last_error(context);
    backend.table()->destroy_resource(backend.table()->user, more_rays);
}

TEST_F(TraceTest, RecordsOneTraceDispatch) {
    bx_trace_desc trace = valid();
    trace.cascade_first = 1;
    trace.max_iterations = 77;
    ASSERT_EQ(bx_trace(context, &trace), BX_OK) << bx_context_last_error(context);
    const std::vector<bx_pass> passes = backend.dispatched_passes();
    ASSERT_EQ(passes.size(), 1u) << pass_list(passes);
    EXPECT_EQ(passes[0], BX_PASS_TRACE);
    const Job& job = backend.jobs().back();
    EXPECT_EQ(job.command_list, command_list);
    bool binds_rays = false, binds_hits = false;
    for (const bx_binding& binding : job.bindings) {
        binds_rays |= binding.resource == rays;
        binds_hits |= binding.resource == hits;
    }
    EXPECT_TRUE(binds_rays);
    EXPECT_TRUE(binds_hits);
    ASSERT_GE(job.push_constants.size(), sizeof(bx_trace_constants));
    const bx_trace_constants pc = job.constants<bx_trace_constants>();
    EXPECT_EQ(pc.ray_count, 1024u);
    EXPECT_EQ(pc.cascade_first, 1u);
    EXPECT_EQ(pc.cascade_last, 1u);
    EXPECT_EQ(pc.max_iterations, 77u);
}

// The wavefront's scratch: a header, the states and two queues, each at the offset alignment (256 here).
TEST_F(TraceTest, ScratchBytesHoldTheHeaderStatesAndTwoQueues) {
    EXPECT_EQ(bx_trace_scratch_bytes(nullptr, 100), 0u);
    EXPECT_EQ(bx_trace_scratch_bytes(context, 0), 0u);
    const uint64_t align = backend.caps().storage_buffer_offset_alignment;
    for (uint32_t n : {1u, 1000u, 1024u, 1000000u}) {
        SCOPED_TRACE(n);
        const uint64_t bytes = bx_trace_scratch_bytes(context, n);
        EXPECT_GE(bytes, BX_TRACE_HEADER_WORDS * 4ull + n * uint64_t(sizeof(bx_trace_state)) + 2ull * 4 * n);
        EXPECT_LE(bytes, BX_TRACE_HEADER_WORDS * 4ull + n * uint64_t(sizeof(bx_trace_state)) + 2ull * 4 * n + 3 * align);
    }
    EXPECT_EQ(sizeof(bx_trace_state), 48u) << "the HLSL layout of bx_trace_state (std430) is 48 bytes";
}

// With a scratch buffer: a clear of the header, then trace, (trace_args, trace) x 2: the first pass takes
// every ray directly, the later ones resume queue 0, then queue 1, through indirect arguments in the
// scratch; only the last pass has no step limit. The recording backend checks that every binding lies
// inside its buffer at an aligned offset and that the indirect buffer has INDIRECT usage.
TEST_F(TraceTest, WavefrontRecordsItsPassesInsideTheScratch) {
    const uint64_t bytes = bx_trace_scratch_bytes(context, 1024);
    const bx_resource scratch =
        backend.make_buffer(nullptr, bytes, BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT, "scratch");
    bx_trace_desc trace = valid();
    trace.scratch = scratch;
    ASSERT_EQ(bx_trace(context, &trace), BX_OK) << bx_context_last_error(context);
    const std::vector<bx_pass> passes = backend.dispatched_passes();
    const std::vector<bx_pass> expected = {BX_PASS_TRACE, BX_PASS_TRACE_ARGS, BX_PASS_TRACE, BX_PASS_TRACE_ARGS,
                                           BX_PASS_TRACE};
    ASSERT_EQ(passes, expected) << pass_list(passes);
    ASSERT_EQ(BX_TRACE_WAVEFRONT_PASSES, 3u);
    const Job* fill = nullptr;
    std::vector<const Job*> traces, args;
    for (const Job& job : backend.jobs()) {
        if (job.type == Job::FILL && !fill && traces.empty()) fill = &job;
        if (job.type != Job::DISPATCH) continue;
        (job.pass == BX_PASS_TRACE ? traces : args).push_back(&job);
    }
    ASSERT_NE(fill, nullptr) << "the queue counts are cleared before the first pass";
    EXPECT_EQ(fill->dst, scratch);
    EXPECT_EQ(fill->dst_offset, 0u);
    EXPECT_EQ(fill->value, 0u);
    EXPECT_GE(fill->size, 8u);
    const uint32_t queue_in[3] = {BX_TRACE_FIRST_PASS, 0u, 1u};
    const uint32_t trips[3] = {BX_TRACE_WAVEFRONT_TRIPS, BX_TRACE_WAVEFRONT_TRIPS, 0u};
    for (size_t p = 0; p < traces.size(); ++p) {
        SCOPED_TRACE(p);
        const bx_trace_constants pc = traces[p]->constants<bx_trace_constants>();
        EXPECT_EQ(pc.queue_in, queue_in[p]);
        EXPECT_EQ(pc.pass_trips, trips[p]);
        EXPECT_EQ(pc.ray_count, 1024u);
        EXPECT_EQ(traces[p]->indirect, p > 0);
        if (p > 0) {
            EXPECT_EQ(traces[p]->indirect_buffer, scratch);
            EXPECT_EQ(traces[p]->indirect_offset, (BX_TRACE_QUEUE_ARGS + 4ull * queue_in[p]) * 4);
            const bx_trace_args_constants ac = args[p - 1]->constants<bx_trace_args_constants>();
            EXPECT_EQ(ac.queue, queue_in[p]) << "trace_args writes the arguments of the queue the next pass reads";
            EXPECT_EQ(ac.max_group_count, backend.caps().max_group_count);
        }
        // Bindings 7..10 (header, states, queue in, queue out) are in the scratch, the queues apart.
        ASSERT_EQ(traces[p]->bindings.size(), 11u);
        for (int b = 7; b <= 10; ++b) EXPECT_EQ(traces[p]->bindings[b].resource, scratch) << "binding " << b;
        EXPECT_NE(traces[p]->bindings[9].offset, traces[p]->bindings[10].offset);
        EXPECT_GE(traces[p]->bindings[8].size, 1024u * sizeof(bx_trace_state));
    }
    backend.table()->destroy_resource(backend.table()->user, scratch);
}

// Three slots: the first one-pass trace takes two (its start and its dispatch), the second finds room for
// its start but none after it, so it goes untimed: no slot is written or read for it.
TEST_F(TraceTest, ProfilingLeavesARecordingWithoutRoomForItsStartUntimed) {
    ASSERT_EQ(bx_profile_begin(context, 0, 3), BX_OK);
    bx_trace_desc trace = valid();
    ASSERT_EQ(bx_trace(context, &trace), BX_OK);
    ASSERT_EQ(bx_trace(context, &trace), BX_OK);
    uint32_t timestamps = 0;
    for (const Job& job : backend.jobs()) timestamps += job.type == Job::TIMESTAMP ? 1u : 0u;
    EXPECT_EQ(timestamps, 2u);
    bx_profile profile;
    ASSERT_EQ(bx_profile_end(context, &profile), BX_OK);  // the backend checks that it reads written slots only
    EXPECT_EQ(profile.recordings, 1u);
    EXPECT_EQ(profile.dispatches[BX_PASS_TRACE], 1u);
    EXPECT_EQ(profile.untimed_dispatches, 1u);
}

TEST_F(TraceTest, TenMillionRaysStayWithinTheGroupLimit) {
    ASSERT_EQ(backend.caps().max_group_count, 65535u);
    // Buffers of 10M rays and hits without host memory: the dispatch is only recorded.
    const bx_resource many_rays = backend.make_virtual_buffer(10000000ull * sizeof(bx_ray), BX_BUFFER_USAGE_STORAGE, "10M rays");
    const bx_resource many_hits = backend.make_virtual_buffer(10000000ull * sizeof(bx_hit), BX_BUFFER_USAGE_STORAGE, "10M hits");
    bx_trace_desc trace = valid(10000000u);
    trace.rays = many_rays;
    trace.hits = many_hits;
    ASSERT_EQ(bx_trace(context, &trace), BX_OK) << bx_context_last_error(context);
    const std::vector<bx_pass> passes = backend.dispatched_passes();
    ASSERT_EQ(passes.size(), 1u) << pass_list(passes);
    ASSERT_EQ(passes[0], BX_PASS_TRACE);
    const Job& job = backend.jobs().back();
    ASSERT_FALSE(job.indirect);
    for (uint32_t axis = 0; axis < 3; ++axis) {
        EXPECT_GE(job.groups[axis], 1u);
        EXPECT_LE(job.groups[axis], 65535u);
    }
    EXPECT_GE(uint64_t(job.groups[0]) * job.groups[1] * job.groups[2] * BX_GROUP_1D, 10000000u)
        << "every ray gets a thread";
    const bx_trace_constants pc = job.constants<bx_trace_constants>();
    EXPECT_EQ(pc.ray_count, 10000000u);
    EXPECT_EQ(pc.groups_x, job.groups[0]);
    backend.table()->destroy_resource(backend.table()->user, many_rays);
    backend.table()->destroy_resource(backend.table()->user, many_hits);
}

}  // namespace
