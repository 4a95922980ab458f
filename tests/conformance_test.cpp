// conformance_test.cpp - the conformance suite: bakes each scene on a backend, through the
// bx_backend table only, and checks every bound against Embree (tools/conformance measures).
//
// Links: brixel_conformance, brixel, brixel_vulkan, GTest::gtest_main.
// Compile definition: BRIXEL_DATA_DIR="<source>/data/meshes" (bunny.obj, teapot.obj from scripts/setup.sh).
//
// Another backend: the suite runs on the backend of the GPU test environment (bxtest::GpuEnvironment in
// gpu_test_support.h: the Vulkan headless device with validation on, or your own backend through
// brixel_conformance_external_host(), described there). Its validation_messages hook feeds the validation
// bound.
//
// All distances are in brixels (voxel_size / 7). The bounds are the suite's own list (docs/conformance.md,
// "Bounds"; check_bounds holds the stricter ones), stated next to each assertion with its reason.
#include <iostream>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "brixel_conformance/conform.h"
#include "brixel_conformance/json.h"
#include "gpu_test_support.h"

namespace {

std::string scene_spec(const std::string& name) {
    if (name.compare(0, 5, "proc:") == 0) return name;
#ifdef BRIXEL_DATA_DIR
    return std::string(BRIXEL_DATA_DIR) + "/" + name;
#else
    return "data/meshes/" + name;
#endif
}

// Load a scene; a missing mesh is a failure, not a skip: `make test` fetches the meshes first
// (scripts/setup.sh).
::testing::AssertionResult load(const std::string& name, bxc::Scene& scene) {
    try {
        scene = bxc::load_scene(scene_spec(name));
    } catch (const std::runtime_error& e) {
        return ::testing::AssertionFailure() << e.what() << " (run scripts/setup.sh to fetch the test meshes)";
    }
    return ::testing::AssertionSuccess();
}

// Every bound of the suite on one measurement (with several cascades: the pooled distances and the rays
// judged in the brixels of the finest cascade containing each hit, docs/conformance.md).
void expect_suite_bounds(const bxc::Measurement& m) {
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
    // distance.local p99 <= 0.5: heavy bricks' farther samples come from emit_heavy's seed passes, which
    // are approximate; half a brixel keeps the tracer's step estimate safe.
    EXPECT_LE(m.distance.local.p99, 0.5);
    // distance.local max <= 1.5: emit_heavy may be wrong by a little more than a brixel at worst (seeds
    // chosen a cell off), never by a voxel.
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

class Conformance : public ::testing::TestWithParam<std::string> {};

TEST_P(Conformance, MeetsTheSuiteBounds) {
    bxc::Scene scene;
    ASSERT_TRUE(load(GetParam(), scene));
    bxc::ConformOptions options;  // default fit, 20000 rays, seed 1: what `brixel conform` measures
    bxc::Measurement m;
    ASSERT_NO_THROW(m = bxc::run_conformance(scene, bxtest::gpu()->host(), options, nullptr));
    bxc::print_summary(m, std::cout);
    std::cout << bxc::to_json(m);
    expect_suite_bounds(m);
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

// Several static cascades nested around the scene's centre (`brixel conform --cascades 4` on the bunny
// meets the suite's bounds). The bunny's centre lies inside its body: with 4
// cascades the finest (1/8 of the coarsest per axis) holds no surface, so it is traced through but has
// nothing to measure; with 3 the finest holds surface and every cascade is measured.
class ConformanceCascades : public ::testing::TestWithParam<std::pair<std::string, uint32_t>> {};

TEST_P(ConformanceCascades, MeetsTheSuiteBounds) {
    bxc::Scene scene;
    ASSERT_TRUE(load(GetParam().first, scene));
    bxc::ConformOptions options;  // what `brixel conform` measures, with N cascades
    options.cascades = GetParam().second;
    bxc::Measurement m;
    ASSERT_NO_THROW(m = bxc::run_conformance(scene, bxtest::gpu()->host(), options, nullptr));
    bxc::print_summary(m, std::cout);
    std::cout << bxc::to_json(m);

    ASSERT_EQ(m.cascade_count, options.cascades);
    ASSERT_EQ(m.cascades.size(), size_t(options.cascades));
    // "cascade" stays the coarsest cascade, which is the one-cascade fit.
    EXPECT_FLOAT_EQ(m.voxel_size, m.cascades.back().voxel_size);
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(m.grid_min[k], m.cascades.back().grid_min[k]);
    expect_suite_bounds(m);

    // The pooled distances hold every cascade's samples; each cascade with bricks meets the bounds on its own
    // too (same limits and reasons as above, in that cascade's brixels).
    uint64_t near = 0, local = 0, bricks = 0;
    for (const bxc::CascadeMeasurement& c : m.cascades) {
        SCOPED_TRACE("cascade " + std::to_string(c.index));
        EXPECT_FLOAT_EQ(c.voxel_size, m.cascades.back().voxel_size / float(1u << (m.cascade_count - 1 - c.index)));
        near += c.distance.near.count;
        local += c.distance.local.count;
        bricks += c.distance.bricks;
        EXPECT_EQ(c.distance.bad_brick_ids, 0u);
        if (c.distance.bricks == 0) continue;
        EXPECT_LE(c.distance.near.p99, 0.1);
        EXPECT_LE(c.distance.near.max, 0.5);
        EXPECT_LE(c.distance.local.p99, 0.5);
        EXPECT_LE(c.distance.local.max, 1.5);
    }
    EXPECT_EQ(m.distance.near.count, near);
    EXPECT_EQ(m.distance.local.count, local);
    EXPECT_EQ(m.distance.bricks, bricks);
    EXPECT_EQ(m.bricks, bricks) << "bricks in use should be the bricks of all voxel maps";
    // The per-update budgets, sized for the largest cascade (a cascade's update reuses the scratch of the
    // one before), let one update build every cascade.
    EXPECT_EQ(m.updates, 1u);
    EXPECT_EQ(m.stat_references_deferred, 0u);
    EXPECT_EQ(m.stat_allocation_failures, 0u);
    // Every cascade but the finest holds surface on the bunny; with 3 cascades the finest does too.
    for (uint32_t c = options.cascades == 4 ? 1 : 0; c < m.cascade_count; ++c) {
        EXPECT_GT(m.cascades[c].distance.bricks, 0u) << "cascade " << c;
        ASSERT_LT(c, m.rays.cascades.size());
        EXPECT_GT(m.rays.cascades[c].clean_hits, 0u) << "cascade " << c << ": no clean hit judged in it";
    }
}

INSTANTIATE_TEST_SUITE_P(Bunny, ConformanceCascades,
                         ::testing::Values(std::make_pair(std::string("bunny.obj"), 4u),
                                           std::make_pair(std::string("bunny.obj"), 3u)),
                         [](const ::testing::TestParamInfo<std::pair<std::string, uint32_t>>& info) {
                             return "bunny_cascades" + std::to_string(info.param.second);
                         });

}  // namespace

int main(int argc, char** argv) { return bxtest::run_gpu_tests(argc, argv); }
