// update_fault_test.cpp - bx_update changes nothing when the backend fails while it records.
//
// An update plans everything first, records the jobs, and stores the new state (cascade placement, what
// is left to invalidate, which cascades may hold unbuilt work, the dynamic instances it consumed) only
// after the last job was recorded. The test makes the recording backend fail at every job of an update
// in turn and checks that the failed update changed nothing a later update depends on: the jobs of the
// next successful update are exactly those of the same update in a context where nothing failed, so the
// GPU runs the same work and ends with the same field. (The recording backend runs no dispatch; the jobs
// are what the core controls, and equal jobs on equal GPU state give an equal field.)
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "brixel/brixel.h"
#include "core_test_support.h"
#include "recording_backend.h"

using bxtest::Job;
using bxtest::RecordingBackend;
using bxtest::describe_jobs;

namespace {

// What a context shows of its state without recording anything.
struct Observed {
    std::vector<bx_cascade_info> cascades;
    uint32_t instances = 0;
    bool operator==(const Observed& o) const
    {
        if (instances != o.instances || cascades.size() != o.cascades.size()) return false;
        for (size_t c = 0; c < cascades.size(); ++c)
            if (std::memcmp(&cascades[c], &o.cascades[c], sizeof(bx_cascade_info)) != 0) return false;
        return true;
    }
};

Observed observe(const bx_context* context, uint32_t cascade_count)
{
    Observed o;
    o.cascades.resize(cascade_count);
    for (uint32_t c = 0; c < cascade_count; ++c) EXPECT_EQ(bx_get_cascade_info(context, c, &o.cascades[c]), BX_OK);
    o.instances = bx_instance_count(context);
    return o;
}

// The scenarios: what happened before the update under test, which then fails at one of its jobs.
enum class Scenario {
    // The centre moved (a scroll on the fine cascade, a re-anchor on none), a static instance was created
    // and one deleted, a dynamic instance was created: the update invalidates slabs and boxes and builds.
    kScrollInvalidateBuild,
    // The previous update built, and nothing changed since: the update only resumes work the previous
    // build may have left, as indirect dispatches gated on the GPU (a dry run, the gate, the builds).
    kGatedResume,
    // As kScrollInvalidateBuild with a triangle buffer (30) smaller than the instances (12 triangles each):
    // the builds are split (the counts, the choice of the part, the store).
    kSplitBuild,
};

const char* scenario_name(Scenario s)
{
    return s == Scenario::kScrollInvalidateBuild ? "ScrollInvalidateBuild"
                                                 : (s == Scenario::kGatedResume ? "GatedResume" : "SplitBuild");
}

class UpdateFaultTest : public ::testing::TestWithParam<Scenario> {
protected:
    static constexpr uint32_t kCascades = 2;

    void TearDown() override
    {
        bxtest::expect_no_violations(backend);
        EXPECT_EQ(backend.live_resources(), meshes_alive()) << "resources leaked";
        EXPECT_EQ(backend.live_pipelines(), 0u) << "pipelines leaked";
    }
    size_t meshes_alive() const { return 2u * meshes.size(); }

    bx_context* create(Scenario scenario)
    {
        bx_context_desc desc = bxtest::small_desc(backend.table());
        if (scenario == Scenario::kSplitBuild) desc.max_triangles_per_update = 30;
        desc.cascade_count = kCascades;
        desc.cascades[0] = {0.25f, BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC};
        desc.cascades[1] = {1.0f, BX_CASCADE_STATIC | BX_CASCADE_DYNAMIC};
        bx_context* context = nullptr;
        char message[256] = "";
        EXPECT_EQ(bx_context_create(&desc, &context, message, sizeof message), BX_OK) << message;
        return context;
    }

    bx_instance_id add(bx_context* context, float offset_x, uint32_t flags = BX_INSTANCE_STATIC)
    {
        if (meshes.empty()) meshes.emplace_back(new bxtest::Mesh(backend, 12));
        bx_instance_desc d = meshes[0]->instance(offset_x);
        d.flags = flags;
        bx_instance_id id = BX_INVALID_INSTANCE;
        EXPECT_EQ(bx_instance_create(context, &d, &id), BX_OK) << bx_context_last_error(context);
        return id;
    }

    // Everything before the update under test. Returns the context, ready for it.
    bx_context* prepare(Scenario scenario)
    {
        bx_context* context = create(scenario);
        if (!context) return nullptr;
        add(context, 0.0f);
        bx_instance_id doomed = add(context, 3.0f);
        EXPECT_EQ(bx_update(context, command_list), BX_OK) << bx_context_last_error(context);
        if (scenario != Scenario::kGatedResume) {
            bx_update_stats stats;
            EXPECT_EQ(bx_read_stats(context, &stats), BX_OK);  // nothing pending: only the changes build
            const float center[3] = {1.6f, -0.3f, 0.8f};         // 6, 1 and 3 fine voxels; 1 or 2 coarse
            EXPECT_EQ(bx_set_center(context, center), BX_OK);
            add(context, -4.0f);
            EXPECT_EQ(bx_instance_destroy(context, doomed), BX_OK);
            add(context, 1.5f, BX_INSTANCE_DYNAMIC);
        }
        return context;
    }

    RecordingBackend backend;
    std::vector<std::unique_ptr<bxtest::Mesh>> meshes;
    int command_storage = 0;
    void* command_list = &command_storage;
};

TEST_P(UpdateFaultTest, AFailureAtAnyJobChangesNothing)
{
    const Scenario scenario = GetParam();
    // The reference: the update under test and the one after it, where nothing fails.
    bx_context* reference = prepare(scenario);
    ASSERT_NE(reference, nullptr);
    const uint32_t calls_before = backend.job_calls();
    backend.clear_jobs();
    ASSERT_EQ(bx_update(reference, command_list), BX_OK) << bx_context_last_error(reference);
    const uint32_t job_count = backend.job_calls() - calls_before;
    const std::vector<std::string> expected = describe_jobs(backend);
    backend.clear_jobs();
    ASSERT_EQ(bx_update(reference, command_list), BX_OK) << bx_context_last_error(reference);
    const std::vector<std::string> expected_next = describe_jobs(backend);
    bx_context_destroy(reference);
    ASSERT_GT(job_count, 10u) << "the update under test records too little to test";
    if (scenario != Scenario::kGatedResume) {
        size_t invalidations = 0, build_args = 0;
        for (const std::string& job : expected) {
            invalidations += job.rfind("dispatch invalidate", 0) == 0;
            build_args += job.rfind("dispatch build_args", 0) == 0;
        }
        EXPECT_GE(invalidations, 3u) << "the scenario should invalidate slabs and instance boxes";
        if (scenario == Scenario::kSplitBuild) {
            EXPECT_GE(build_args, 5u) << "the scenario should split a build";
        }
    } else {
        size_t gates = 0;
        for (const std::string& job : expected) gates += job.rfind("dispatch gate", 0) == 0;
        EXPECT_EQ(gates, 1u) << "the scenario should be a gated build";
    }

    for (uint32_t k = 1; k <= job_count; ++k) {
        SCOPED_TRACE("the update fails at its job " + std::to_string(k) + " of " + std::to_string(job_count));
        bx_context* context = prepare(scenario);
        ASSERT_NE(context, nullptr);
        const Observed before = observe(context, kCascades);
        backend.fail_job_call(k);
        EXPECT_EQ(bx_update(context, command_list), BX_ERROR_BACKEND);
        backend.fail_job_call(0);
        EXPECT_GT(std::strlen(bx_context_last_error(context)), 0u) << "no message for the failure";
        EXPECT_TRUE(observe(context, kCascades) == before) << "the failed update changed the context";
        // The failed recording is discarded; the next update does the whole work, as if nothing had failed.
        backend.clear_jobs();
        ASSERT_EQ(bx_update(context, command_list), BX_OK) << bx_context_last_error(context);
        const std::vector<std::string> recovered = describe_jobs(backend);
        EXPECT_EQ(recovered.size(), expected.size());
        for (size_t j = 0; j < recovered.size() && j < expected.size(); ++j)
            if (recovered[j] != expected[j]) {
                ADD_FAILURE() << "job " << j << " differs:\n  got      " << recovered[j] << "\n  expected "
                              << expected[j];
                break;
            }
        // And the update after it too (what the recovered update committed: consumed dynamic instances,
        // pending work).
        backend.clear_jobs();
        ASSERT_EQ(bx_update(context, command_list), BX_OK) << bx_context_last_error(context);
        EXPECT_TRUE(describe_jobs(backend) == expected_next) << "the update after the recovery differs";
        bx_context_destroy(context);
        if (HasFailure()) break;  // one failing k says it all
    }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, UpdateFaultTest,
                         ::testing::Values(Scenario::kScrollInvalidateBuild, Scenario::kGatedResume,
                                           Scenario::kSplitBuild),
                         [](const ::testing::TestParamInfo<Scenario>& info) { return scenario_name(info.param); });

}  // namespace
