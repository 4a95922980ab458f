// conformance_test.cpp - the conformance suite of issue 2: bakes each scene on a backend, through the
// bx_backend table only, and checks every bound against Embree (tools/conformance measures).
//
// Links: brixel_conformance, brixel, brixel_vulkan, GTest::gtest_main.
// Compile definition: BRIXEL_DATA_DIR="<source>/data/meshes" (bunny.obj, teapot.obj from scripts/setup.sh).
//
// Another backend: by default the suite runs on the Vulkan headless device with validation on. To run it
// against your own backend, compile this file with -DBRIXEL_CONFORMANCE_EXTERNAL_HOST and link a file
// that defines
//     bxc::GpuHost brixel_conformance_external_host();   // your const bx_backend* + hooks (bake.h)
// The GpuHost must stay valid until the process exits; its validation_messages hook (optional) feeds the
// validation bound.
//
// All distances are in brixels (voxel_size / 7). The bounds are issue 2's "Done when" list, stated next to
// each assertion with its reason.
#include <iostream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "brixel_conformance/conform.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/vulkan_host.h"

#ifdef BRIXEL_CONFORMANCE_EXTERNAL_HOST
bxc::GpuHost brixel_conformance_external_host();
#endif

namespace {

// The backend under test, created once for the whole suite (device creation and pipeline compilation
// are the slow part), released when the suite ends.
class BackendEnvironment : public ::testing::Environment {
public:
    void SetUp() override {
#ifdef BRIXEL_CONFORMANCE_EXTERNAL_HOST
        host_ = brixel_conformance_external_host();
#else
        vulkan_ = std::make_unique<bxc::VulkanHeadless>(/*enable_validation=*/true);
        host_ = vulkan_->host();
#endif
    }
    void TearDown() override { vulkan_.reset(); }
    const bxc::GpuHost& host() const { return host_; }

private:
    std::unique_ptr<bxc::VulkanHeadless> vulkan_;
    bxc::GpuHost host_;
};

BackendEnvironment* g_backend = nullptr;  // owned by GoogleTest (AddGlobalTestEnvironment)

std::string scene_spec(const std::string& name) {
    if (name.compare(0, 5, "proc:") == 0) return name;
#ifdef BRIXEL_DATA_DIR
    return std::string(BRIXEL_DATA_DIR) + "/" + name;
#else
    return "data/meshes/" + name;
#endif
}

class Conformance : public ::testing::TestWithParam<std::string> {};

TEST_P(Conformance, MeetsIssue2Bounds) {
    std::string spec = scene_spec(GetParam());
    bxc::Scene scene;
    try {
        scene = bxc::load_scene(spec);
    } catch (const std::runtime_error& e) {
        // A missing mesh is a failure, not a skip: `make test` fetches the meshes first (scripts/setup.sh).
        FAIL() << e.what() << " (run scripts/setup.sh to fetch the test meshes)";
    }
    bxc::ConformOptions options;  // default fit, 20000 rays, seed 1: the issue's measurement
    bxc::Measurement m;
    ASSERT_NO_THROW(m = bxc::run_conformance(scene, g_backend->host(), options, nullptr));
    bxc::print_summary(m, std::cout);
    std::cout << bxc::to_json(m);

    // Nothing may be left unbuilt: every bound below assumes the whole cascade was baked.
    EXPECT_EQ(m.stat_references_deferred, 0u);
    EXPECT_EQ(m.stat_allocation_failures, 0u);
    EXPECT_EQ(m.stat_bad_triangles, 0u);
    EXPECT_EQ(m.distance.bad_brick_ids, 0u) << "voxel map holds brick ids beyond the atlas";
    EXPECT_GT(m.bricks, 0u);
    ASSERT_GT(m.distance.near.count, 0u);
    ASSERT_GT(m.distance.local.count, 0u);

    // distance.near p99 <= 0.1: near the surface a sample holds the exact distance, rounded to R8
    // (half a step = 0.0275 brixel); 0.1 leaves room for float error in the emit pass, not for a wrong
    // triangle set.
    EXPECT_LE(m.distance.near.p99, 0.1);
    // distance.near max <= 0.5: no sample within a brixel of the surface may be off by half a brixel,
    // which would move the zero crossing visibly.
    EXPECT_LE(m.distance.near.max, 0.5);
    // distance.local p99 <= 0.5: farther samples come from the fill (jump flood), which is approximate;
    // half a brixel keeps the tracer's step estimate safe.
    EXPECT_LE(m.distance.local.p99, 0.5);
    // distance.local max <= 1.5: the fill may be wrong by a little more than a brixel at worst (flood
    // seeds chosen a cell off), never by a voxel.
    EXPECT_LE(m.distance.local.max, 1.5);
    // agreement >= 0.995: on clean rays (no grazing hits, no near misses within 2 brixels) the field
    // must hit what Embree hits, within 2 brixels, and miss what it misses; 0.5% slack covers thin
    // features smaller than the sampling can represent.
    EXPECT_GE(m.rays.agreement, 0.995);
    // dt p50 <= 0.25, p99 <= 1.0: the zero crossing of the trilinear field lies within a quarter brixel
    // of the triangle typically, within one brixel almost always (quantisation + interpolation).
    EXPECT_LE(m.rays.dt.p50, 0.25);
    EXPECT_LE(m.rays.dt.p99, 1.0);
    // normal p50 <= 10 degrees: the gradient of the field matches the facet normal away from edges.
    EXPECT_LE(m.rays.normal_deg.p50, 10.0);
    // validation messages == 0: the validation layer catches real bugs that lavapipe tolerates.
    EXPECT_EQ(m.validation_errors, 0u);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Conformance,
                         ::testing::Values("bunny.obj", "teapot.obj", "proc:room", "proc:spheres", "proc:wall",
                                           "proc:smalltris"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                             std::string n = info.param;
                             for (char& c : n)
                                 if (!isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

}  // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    g_backend = new BackendEnvironment;
    ::testing::AddGlobalTestEnvironment(g_backend);
    return RUN_ALL_TESTS();
}
