// robustness_test.cpp - every suite scene and every hard case (scene.h: hard_case_names(), plus the
// bunny through the scene modifiers) measured against the exact reference with the full set of bounds
// (check_bounds, docs/conformance.md), at ray seeds 1, 2 and 3 on one bake, at the fitted voxel and at a
// voxel 3x coarser. 20000 rays per seed, as `brixel conform` measures.
//
// A bound of check_bounds that a case does not meet yet is listed in kOpen below with the level the case
// holds today (the measured figure with a small margin). Such an entry is not a pass: the test prints it as
// OPEN with the bound's target limit, so the shortfall is in the log of every run, and it fails if the case
// gets worse than the level, or if it meets the target limit (then the entry must go). docs/conformance.md
// has the table of every case's figures.
//
// Links: brixel_conformance, brixel, brixel_vulkan, GTest::gtest.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "brixel_conformance/conform.h"
#include "brixel_conformance/fit.h"
#include "gpu_test_support.h"

namespace {

std::string spec_of(const std::string& name) {
    if (name.compare(0, 5, "proc:") == 0 || name.compare(0, 4, "mod:") == 0) return name;
#ifdef BRIXEL_DATA_DIR
    return std::string(BRIXEL_DATA_DIR) + "/" + name;
#else
    return "data/meshes/" + name;
#endif
}

// The cases: the suite's scenes, every hard case, and the bunny made messy by the modifiers (half its
// triangles reversed, every triangle duplicated, 1e5 units from the origin).
std::vector<std::string> case_names() {
    std::vector<std::string> names = {"bunny.obj", "teapot.obj"};
    for (const std::string& p : bxc::procedural_scene_names()) names.push_back("proc:" + p);
    for (const std::string& h : bxc::hard_case_names()) names.push_back("proc:" + h);
    for (const char* m : {"flip-half", "duplicate", "far-1e5"})
        names.push_back(std::string("mod:") + m + ":" + spec_of("bunny.obj"));
    return names;
}

// A bound a case does not meet yet: the level it holds today (same direction as the bound).
struct Open {
    const char* scene;   // as in case_names(), a file by its name alone (bunny.obj)
    int voxel_scale;     // 1: the fit, 3: 3x coarser
    const char* bound;   // check_bounds name
    double level;
};
// clang-format off
const std::vector<Open> kOpen = {
#include "robustness_open.inc"
};
// clang-format on

const Open* find_open(const std::string& scene, int scale, const std::string& bound) {
    for (const Open& o : kOpen)
        if (scene == o.scene && scale == o.voxel_scale && bound == o.bound) return &o;
    return nullptr;
}

std::string short_name(const std::string& name) {
    const std::string data = spec_of("");
    std::string s = name;
    for (size_t at; (at = s.find(data)) != std::string::npos;) s.erase(at, data.size());
    return s;
}

struct Case {
    std::string name;
    int voxel_scale;
};

class Robustness : public ::testing::TestWithParam<Case> {};

TEST_P(Robustness, EveryBoundAtSeeds1To3) {
    const Case& c = GetParam();
    bxc::Scene scene;
    try {
        scene = bxc::load_scene(spec_of(c.name));
    } catch (const std::runtime_error& e) {
        FAIL() << e.what() << " (run scripts/setup.sh to fetch the test meshes)";
    }
    bxc::ConformOptions options;
    options.rays = 20000;
    options.voxel_size = bxc::fit_cascade(scene, 0.0f).voxel_size * float(c.voxel_scale);
    std::vector<bxc::Measurement> ms =
        bxc::run_conformance_seeds(scene, bxtest::gpu()->host(), options, {1, 2, 3}, nullptr);
    const std::string name = short_name(c.name);
    for (const bxc::Measurement& m : ms) {
        // Nothing may be left unbuilt: every bound assumes the whole cascade was baked.
        EXPECT_EQ(m.stat_references_deferred, 0u) << name;
        EXPECT_EQ(m.stat_allocation_failures, 0u) << name;
        std::printf("[ %s x%d seed %u ] agreement %.5f, near p99 %.4f max %.4f, local max %.4f, dt p50 %.4f p99 %.4f, "
                    "normal p50 %.2f, surface %.5f, clean %.3f, validation %llu\n",
                    name.c_str(), c.voxel_scale, m.seed, m.rays.agreement, m.distance.near.p99, m.distance.near.max,
                    m.distance.local.max, m.rays.dt.p50, m.rays.dt.p99, m.rays.normal_deg.p50,
                    m.surface_rays.agreement, m.rays.clean_fraction, (unsigned long long)m.validation_errors);
        for (const bxc::BoundCheck& b : bxc::check_bounds(m)) {
            const Open* open = find_open(name, c.voxel_scale, b.name);
            if (!open) {
                EXPECT_TRUE(b.pass) << name << " x" << c.voxel_scale << " seed " << m.seed << ": " << b.name << " = "
                                    << b.value << (b.at_least ? " < " : " > ") << b.limit;
                continue;
            }
            std::printf("  OPEN %s: %.4f (target: %s %g; held today: %s %g)\n", b.name.c_str(), b.value,
                        b.at_least ? ">=" : "<=", b.limit, b.at_least ? ">=" : "<=", open->level);
            bool holds = b.at_least ? b.value >= open->level : b.value <= open->level;
            EXPECT_TRUE(holds) << name << " x" << c.voxel_scale << " seed " << m.seed << ": " << b.name << " = "
                               << b.value << ", worse than the level it held (" << open->level << ")";
        }
    }
    // BRIXEL_ROBUSTNESS_RECORD=1 prints the kOpen lines this case needs today (robustness_open.inc): for
    // each bound it misses at some seed, its worst value over the seeds with a small margin.
    if (std::getenv("BRIXEL_ROBUSTNESS_RECORD")) {
        std::vector<bxc::BoundCheck> worst = bxc::check_bounds(ms[0]);
        for (size_t i = 1; i < ms.size(); ++i) {
            std::vector<bxc::BoundCheck> bs = bxc::check_bounds(ms[i]);
            for (bxc::BoundCheck& w : worst)
                for (const bxc::BoundCheck& b : bs) {
                    if (b.name != w.name) continue;
                    bool worse = w.at_least ? b.value < w.value : b.value > w.value;
                    if (!b.pass) w.pass = false;
                    if (worse || std::isnan(b.value)) w.value = b.value;
                }
        }
        for (const bxc::BoundCheck& w : worst) {
            if (w.pass) continue;
            double level = w.at_least ? std::floor((w.value - 0.0005) * 1e4) / 1e4
                                      : std::ceil((w.value * 1.1 + 0.005) * 1e3) / 1e3;
            std::printf("RECORD     {\"%s\", %d, \"%s\", %g},\n", name.c_str(), c.voxel_scale, w.name.c_str(), level);
        }
    }
    // An entry of kOpen whose bound now holds at every seed must leave the list.
    for (const Open& o : kOpen) {
        if (name != o.scene || c.voxel_scale != o.voxel_scale) continue;
        bool all_pass = true;
        for (const bxc::Measurement& m : ms)
            for (const bxc::BoundCheck& b : bxc::check_bounds(m))
                if (b.name == o.bound && !b.pass) all_pass = false;
        EXPECT_FALSE(all_pass) << name << " x" << c.voxel_scale << ": " << o.bound
                               << " now meets the target limit at seeds 1-3; remove it from robustness_open.inc";
    }
    EXPECT_EQ(bxtest::gpu()->validation_messages(), 0u);
}

std::vector<Case> all_cases() {
    std::vector<Case> out;
    for (const std::string& n : case_names())
        for (int s : {1, 3}) out.push_back({n, s});
    return out;
}

std::string param_name(const ::testing::TestParamInfo<Case>& info) {
    std::string n = short_name(info.param.name);
    for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return n + "_x" + std::to_string(info.param.voxel_scale);
}

INSTANTIATE_TEST_SUITE_P(Cases, Robustness, ::testing::ValuesIn(all_cases()), param_name);

}  // namespace

int main(int argc, char** argv) { return bxtest::run_gpu_tests(argc, argv); }
