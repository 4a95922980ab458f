// bench_test.cpp - `brixel bench` (tools/lab/bench/bench.h) and its sweep (tools/lab/sweep/sweep.h,
// tools/lab/sweep/plot_bench.py) on a small scene: one run_bench of proc:spheres (repeat 1, 2000 rays,
// peers when the build has them) whose figures are checked for what they claim, its JSON and CSV,
// attach_peers, the sweep's plan, and the plot script on a CSV made of real rows. A few seconds on lavapipe
// (2 cores), about half of it OpenVDB.
//
// Links: brixel_lab (tools/lab: bench.cpp, sweep.cpp), brixel_conformance_vulkan, brixel, brixel_vulkan,
// brixel_peers (when built: BRIXEL_BENCH_PEERS), GTest::gtest. BRIXEL_SOURCE_DIR locates
// tools/lab/sweep/plot_bench.py.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "bench.h"
#include "brixel_conformance/scene.h"
#include "gpu_test_support.h"
#include "sweep.h"

#ifndef BRIXEL_SOURCE_DIR
#define BRIXEL_SOURCE_DIR "."
#endif

namespace {

// Fields of one CSV line (RFC 4180 quotes), without the line break.
std::vector<std::string> csv_fields(const std::string& line) {
    std::vector<std::string> f(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
        char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                f.back() += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else {
                f.back() += c;
            }
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            f.emplace_back();
        } else if (c != '\n' && c != '\r') {
            f.back() += c;
        }
    }
    return f;
}

const bxc::Scene& spheres() {
    static const bxc::Scene s = bxc::make_procedural("spheres");
    return s;
}

// The one full run of the binary (built on first use, after the GPU environment is up).
const bxlab::BenchResult& result() {
    static std::unique_ptr<bxlab::BenchResult> r;
    if (!r) {
        bxlab::BenchOptions o;
        o.repeat = 1;
        o.rays = 2000;
        o.setting = "test";
        std::ostringstream log;
        r.reset(new bxlab::BenchResult(bxlab::run_bench(spheres(), bxtest::gpu()->host(), o, &log)));
        std::printf("%s", log.str().c_str());
        bxlab::print_bench(*r, std::cout);
    }
    return *r;
}

// Per-pass GPU times (pass name -> ms) that tile a span of total_ms timed around the same recording: none
// negative, their sum within 10% of the span and not above it.
void expect_passes_tile(const std::map<std::string, double>& passes_ms, double total_ms, const char* what) {
    double sum = 0;
    for (const auto& kv : passes_ms) {
        EXPECT_GE(kv.second, 0.0) << what << " " << kv.first;
        sum += kv.second;
    }
    EXPECT_NEAR(sum, total_ms, 0.1 * total_ms) << "sum of the " << what << " passes vs " << what << " ms";
    EXPECT_LE(sum, total_ms * 1.001) << what;
}

// The tests of `brixel bench` and its sweep: every one ends without a validation message.
class BenchCommandTest : public ::testing::Test {
protected:
    void TearDown() override { EXPECT_EQ(bxtest::gpu()->validation_messages(), 0u); }
};

}  // namespace

// The Brixel side: times, sizes and accuracy are real measurements, not placeholders.
TEST_F(BenchCommandTest, BrixelFiguresAreMeasured) {
    const bxlab::BenchResult& r = result();
    EXPECT_EQ(r.mesh, "proc:spheres");
    EXPECT_EQ(r.setting, "test");
    EXPECT_EQ(r.triangles, spheres().triangle_count());
    EXPECT_EQ(r.rays, 2000u);
    EXPECT_EQ(r.repeat, 1u);
    EXPECT_EQ(r.max_iterations, 1024u);
    EXPECT_EQ(r.light_brick_max_triangles, 32u);  // bxc::BakeOptions' default
    EXPECT_DOUBLE_EQ(r.voxel_scale, 1.0);          // voxel_size 0: the fitted grid
    EXPECT_FLOAT_EQ(r.brixel_size, r.voxel_size / 7.0f);

    ASSERT_GT(r.bake_ms, 0.0);
    ASSERT_EQ(r.bake_runs_ms.size(), 1u);
    EXPECT_DOUBLE_EQ(r.bake_ms, r.bake_runs_ms[0]);  // the median of one run
    ASSERT_EQ(r.trace_runs_ms.size(), 1u);
    EXPECT_DOUBLE_EQ(r.trace_ms, r.trace_runs_ms[0]);
    EXPECT_GE(r.updates, 1u);
    EXPECT_EQ(r.untimed_dispatches, 0u);
    // The passes' GPU times (bx_profile: each from the previous timestamp of its recording to the end of its
    // dispatch) tile the recording between its first and last dispatch; bake_ms is the span between two
    // timestamps around the whole bx_update. So their sum is bake_ms less what the update records before its
    // first dispatch and after its last: within 10% (measured on lavapipe: 330.8 of 330.9 ms).
    ASSERT_FALSE(r.bake_passes_ms.empty());
    expect_passes_tile(r.bake_passes_ms, r.bake_ms, "bake");
    // The trace's passes the same way (the wavefront's trace and trace_args passes) inside trace_ms's two
    // timestamps around bx_trace (one run: repeat 1).
    ASSERT_EQ(r.trace_passes_ms.count("trace"), 1u);
    ASSERT_EQ(r.trace_passes_ms.count("trace_args"), 1u);
    expect_passes_tile(r.trace_passes_ms, r.trace_ms, "trace");

    EXPECT_GT(r.bricks, 0u);
    EXPECT_GT(r.field_bytes, 0u);
    EXPECT_LT(r.field_bytes, r.gpu_bytes);  // the field is part of what the context holds on the GPU
    EXPECT_EQ(r.gpu_memory.total, r.gpu_bytes);
    EXPECT_EQ(r.gpu_memory.field, r.field_bytes);
    EXPECT_GE(r.field_bytes, r.bricks * 512u);  // 8^3 R8 samples per brick at least

    ASSERT_GT(r.trace_ms, 0.0);
    EXPECT_GT(r.trace_mrays, 0.0);
    EXPECT_NEAR(r.trace_mrays, 2000.0 / r.trace_ms / 1000.0, 1e-9 * r.trace_mrays);
    EXPECT_GT(r.iterations_p50, 0.0);

    // The conformance bounds (docs/conformance.md) hold for the benchmarked field.
    EXPECT_TRUE(r.accuracy);
    EXPECT_GT(r.distance_near.count, 1000u);
    EXPECT_LE(r.distance_near.p99, 0.1);
    EXPECT_LE(r.distance_near.max, 0.5);
    EXPECT_LE(r.distance_local.p99, 0.5);
    EXPECT_GE(r.agreement, 0.995);
    EXPECT_LE(r.agreement, 1.0);
    EXPECT_LE(r.dt.p99, 1.0);
    EXPECT_GE(r.distance_wall_ms, 0.0);
    EXPECT_EQ(r.validation_errors, 0u);
}

// The peers: present exactly when the build has them, timed, sized, and the ratios are the quotients.
TEST_F(BenchCommandTest, PeersAndRatios) {
    const bxlab::BenchResult& r = result();
    EXPECT_FALSE(r.peers_reused);
#if BRIXEL_BENCH_PEERS
    ASSERT_TRUE(r.has_openvdb);
    ASSERT_TRUE(r.has_embree);
    EXPECT_GT(r.openvdb_ms, 0.0);
    EXPECT_EQ(r.openvdb_runs_ms.size(), 1u);
    EXPECT_GT(r.openvdb_bytes, 0u);
    EXPECT_GT(r.openvdb_active_voxels, 0u);
    EXPECT_GT(r.openvdb_error_near.count, 0u);
    EXPECT_LT(r.openvdb_error_near.p99, 0.1);  // OpenVDB is exact near a smooth closed surface (peers_test)
    EXPECT_GT(r.embree_ms, 0.0);
    EXPECT_GT(r.embree_mrays, 0.0);
    EXPECT_NEAR(r.embree_mrays, 2000.0 / r.embree_ms / 1000.0, 1e-9 * r.embree_mrays);
    EXPECT_GT(r.peer_threads, 0u);
    ASSERT_TRUE(std::isfinite(r.bake_vs_openvdb));
    ASSERT_TRUE(std::isfinite(r.trace_vs_embree));
    ASSERT_TRUE(std::isfinite(r.bytes_vs_openvdb));
    EXPECT_DOUBLE_EQ(r.bake_vs_openvdb, r.bake_ms / r.openvdb_ms);
    EXPECT_DOUBLE_EQ(r.trace_vs_embree, r.trace_mrays / r.embree_mrays);
    EXPECT_DOUBLE_EQ(r.bytes_vs_openvdb, double(r.field_bytes) / double(r.openvdb_bytes));
#else
    EXPECT_FALSE(r.has_openvdb);
    EXPECT_FALSE(r.has_embree);
    EXPECT_TRUE(std::isnan(r.bake_vs_openvdb));
    EXPECT_TRUE(std::isnan(r.trace_vs_embree));
    EXPECT_TRUE(std::isnan(r.bytes_vs_openvdb));
    GTEST_SKIP() << "built without OpenVDB/Embree peers (BRIXEL_BENCH_PEERS): only their absence checked";
#endif
}

// attach_peers copies the peers of a run on the same grid and rays and recomputes the ratios from the
// receiving run's own figures; it refuses another grid, other rays, or a run without peers.
TEST_F(BenchCommandTest, AttachPeers) {
    const bxlab::BenchResult& with = result();
    bxlab::BenchResult r = with;
    r.has_openvdb = r.has_embree = false;
    r.bake_ms *= 2;  // another setting: twice the bake, half the trace throughput
    r.trace_mrays /= 2;
    bxlab::compute_ratios(r);
    EXPECT_TRUE(std::isnan(r.bake_vs_openvdb));
    EXPECT_TRUE(std::isnan(r.trace_vs_embree));
    EXPECT_TRUE(std::isnan(r.bytes_vs_openvdb));
    if (!with.has_openvdb) {
        EXPECT_THROW(bxlab::attach_peers(r, with), std::invalid_argument);
        GTEST_SKIP() << "no peers in this build";
    }
    bxlab::attach_peers(r, with);
    EXPECT_TRUE(r.peers_reused);
    EXPECT_TRUE(r.has_openvdb && r.has_embree);
    EXPECT_EQ(r.openvdb_ms, with.openvdb_ms);
    EXPECT_EQ(r.openvdb_bytes, with.openvdb_bytes);
    EXPECT_EQ(r.embree_mrays, with.embree_mrays);
    EXPECT_DOUBLE_EQ(r.bake_vs_openvdb, 2 * with.bake_vs_openvdb);
    EXPECT_DOUBLE_EQ(r.trace_vs_embree, 0.5 * with.trace_vs_embree);
    EXPECT_DOUBLE_EQ(r.bytes_vs_openvdb, with.bytes_vs_openvdb);

    bxlab::BenchResult other_grid = with;
    other_grid.has_openvdb = other_grid.has_embree = false;
    other_grid.voxel_size *= 2;
    EXPECT_THROW(bxlab::attach_peers(other_grid, with), std::invalid_argument);
    bxlab::BenchResult other_rays = with;
    other_rays.rays = 1000;
    EXPECT_THROW(bxlab::attach_peers(other_rays, with), std::invalid_argument);
    bxlab::BenchResult other_seed = with;
    other_seed.seed = 2;
    EXPECT_THROW(bxlab::attach_peers(other_seed, with), std::invalid_argument);
    bxlab::BenchResult no_peers = with;
    no_peers.has_openvdb = no_peers.has_embree = false;
    EXPECT_THROW(bxlab::attach_peers(r, no_peers), std::invalid_argument);
}

// The JSON carries the keys of to_json (bench.h) and the bake settings, no NaN or inf literal.
TEST_F(BenchCommandTest, JsonNames) {
    const bxlab::BenchResult& r = result();
    std::string j = bxlab::to_json(r);
    for (const char* name : {"\"bake_ms\"", "\"bake_passes_ms\"", "\"bricks\"", "\"gpu_bytes\"", "\"gpu_memory\"", "\"trace_mrays\"",
                             "\"trace_passes_ms\"",
                             "\"distance_near_p99\"", "\"agreement\"", "\"dt_p99\"", "\"openvdb\"", "\"embree\"",
                             "\"ratios\"", "\"bake_vs_openvdb\"", "\"trace_vs_embree\"", "\"bytes_vs_openvdb\"",
                             "\"light_brick_max_triangles\": 32", "\"max_iterations\": 1024", "\"voxel_scale\": 1",
                             "\"peers_reused\": false"})
        EXPECT_NE(j.find(name), std::string::npos) << name;
    if (r.has_openvdb) {
        EXPECT_NE(j.find("\"error_p99\""), std::string::npos);
        EXPECT_NE(j.find("\"mrays\""), std::string::npos);
    } else {
        EXPECT_NE(j.find("\"openvdb\": null"), std::string::npos);
    }
    for (const char* bad : {"nan", "inf", "NaN"}) EXPECT_EQ(j.find(bad), std::string::npos) << bad;
    // Balanced braces and brackets (a cheap well-formedness check; the strings hold none).
    long braces = 0, brackets = 0;
    for (char c : j) {
        braces += c == '{' ? 1 : c == '}' ? -1 : 0;
        brackets += c == '[' ? 1 : c == ']' ? -1 : 0;
        ASSERT_GE(braces, 0);
        ASSERT_GE(brackets, 0);
    }
    EXPECT_EQ(braces, 0);
    EXPECT_EQ(brackets, 0);
}

// csv_row has the header's fields, in the header's order; missing figures are empty cells; names that
// hold a comma or a quote are quoted.
TEST_F(BenchCommandTest, CsvRowMatchesHeader) {
    const bxlab::BenchResult& r = result();
    std::string header = bxlab::csv_header(), row = bxlab::csv_row(r);
    ASSERT_EQ(header.back(), '\n');
    ASSERT_EQ(row.back(), '\n');
    std::vector<std::string> h = csv_fields(header), f = csv_fields(row);
    ASSERT_EQ(f.size(), h.size());
    std::set<std::string> names(h.begin(), h.end());
    EXPECT_EQ(names.size(), h.size()) << "duplicate column";
    auto cell = [&](const std::string& name) {
        for (size_t i = 0; i < h.size(); ++i)
            if (h[i] == name) return f[i];
        ADD_FAILURE() << "no column " << name;
        return std::string();
    };
    EXPECT_EQ(cell("mesh"), "proc:spheres");
    EXPECT_EQ(cell("setting"), "test");
    EXPECT_EQ(cell("light_brick_max_triangles"), "32");
    EXPECT_EQ(cell("max_iterations"), "1024");
    EXPECT_EQ(cell("voxel_scale"), "1");
    EXPECT_EQ(cell("bricks"), std::to_string(r.bricks));
    EXPECT_NEAR(std::stod(cell("bake_ms")), r.bake_ms, 1e-6 * r.bake_ms);
    EXPECT_NEAR(std::stod(cell("near_p99")), r.distance_near.p99, 1e-6);
    EXPECT_EQ(cell("peers_reused"), "0");
    EXPECT_EQ(cell("openvdb_ms").empty(), !r.has_openvdb);
    EXPECT_EQ(cell("bake_vs_openvdb").empty(), !r.has_openvdb);

    bxlab::BenchResult odd = r;
    odd.mesh = "a,b \"c\".obj";
    odd.setting = "x,y";
    odd.has_openvdb = odd.has_embree = false;
    odd.accuracy = false;
    odd.distance_near.p99 = odd.distance_near.max = std::nan("");
    bxlab::compute_ratios(odd);
    std::vector<std::string> g = csv_fields(bxlab::csv_row(odd));
    ASSERT_EQ(g.size(), h.size());
    EXPECT_EQ(g[0], odd.mesh);
    EXPECT_EQ(g[1], odd.setting);
    for (size_t i = 0; i < h.size(); ++i) {
        if (h[i] == "near_p99" || h[i] == "openvdb_ms" || h[i] == "embree_mrays" || h[i] == "bake_vs_openvdb") {
            EXPECT_EQ(g[i], "") << h[i];
        }
    }
}

// --light-brick-max-triangles reaches the bake and the result; out of range is refused. proc:wall (12
// triangles, 3528 bricks): with 0 every brick is heavy (emit_heavy), still exact near the triangles (~1 s).
TEST_F(BenchCommandTest, LightBrickMaxTrianglesIsRecorded) {
    const bxc::Scene wall = bxc::make_procedural("wall");
    bxlab::BenchOptions o;
    o.repeat = 1;
    o.rays = 200;
    o.peers = false;
    o.bake.light_brick_max_triangles = 0;
    bxlab::BenchResult flood = bxlab::run_bench(wall, bxtest::gpu()->host(), o, nullptr);
    o.bake.light_brick_max_triangles = 128;
    o.accuracy = false;
    bxlab::BenchResult exact = bxlab::run_bench(wall, bxtest::gpu()->host(), o, nullptr);
    EXPECT_EQ(flood.light_brick_max_triangles, 0u);
    EXPECT_EQ(exact.light_brick_max_triangles, 128u);
    EXPECT_GT(flood.bricks, 0u);
    EXPECT_EQ(flood.bricks, exact.bricks);  // the same bricks, heavy instead of light
    EXPECT_GT(flood.bake_ms, 0.0);
    EXPECT_TRUE(flood.accuracy);
    EXPECT_LE(flood.distance_near.p99, 0.1);
    EXPECT_FALSE(exact.accuracy);
    EXPECT_TRUE(std::isnan(exact.distance_near.p99));
    EXPECT_NE(bxlab::to_json(flood).find("\"light_brick_max_triangles\": 0"), std::string::npos);
    EXPECT_NE(bxlab::to_json(exact).find("\"light_brick_max_triangles\": 128"), std::string::npos);
    EXPECT_NE(bxlab::to_json(exact).find("\"distance_near_p99\": null"), std::string::npos);
    o.bake.light_brick_max_triangles = 129;
    EXPECT_THROW(bxlab::run_bench(wall, bxtest::gpu()->host(), o, nullptr), std::invalid_argument);
}

// The sweep's plan (sweep.h): the default row, then one axis varied at a time around the bunny's defaults.
TEST(SweepPlan, FullAndQuick) {
    std::vector<bxlab::SweepRow> quick = bxlab::sweep_plan(true);
    ASSERT_EQ(quick.size(), 4u);
    EXPECT_EQ(quick[0].setting, "default");
    EXPECT_EQ(quick[1].setting, "light=8");
    EXPECT_EQ(quick[1].light_brick_max_triangles, 8u);
    EXPECT_EQ(quick[2].setting, "iters=16");
    EXPECT_EQ(quick[2].max_iterations, 16u);
    EXPECT_EQ(quick[3].name, "proc:blob-4k");

    std::vector<bxlab::SweepRow> full = bxlab::sweep_plan(false);
    std::vector<std::string> want = {"default", "light=0", "light=8", "light=128", "iters=8", "iters=16", "iters=32",
                                     "iters=64", "voxel=1.5x", "voxel=2x", "voxel=3x"};
    ASSERT_EQ(full.size(), want.size() + 5);
    for (size_t i = 0; i < want.size(); ++i) {
        const bxlab::SweepRow& p = full[i];
        EXPECT_EQ(p.name, "bunny");
        EXPECT_EQ(p.mesh, "bunny.obj");
        EXPECT_EQ(p.setting, want[i]);
        // one axis away from the defaults (32, 1024, 1x)
        int changed = (p.light_brick_max_triangles != 32) + (p.max_iterations != 1024) + (p.voxel_scale != 1.0f);
        EXPECT_EQ(changed, i == 0 ? 0 : 1) << p.setting;
        EXPECT_TRUE(p.accuracy);
    }
    EXPECT_EQ(full[3].light_brick_max_triangles, 128u);
    EXPECT_EQ(full[10].voxel_scale, 3.0f);
    const char* blobs[] = {"proc:blob-4k", "proc:blob-16k", "proc:blob-64k", "proc:blob-256k", "proc:blob-1m"};
    for (size_t k = 0; k < 5; ++k) {
        const bxlab::SweepRow& p = full[want.size() + k];
        EXPECT_EQ(p.mesh, blobs[k]);
        EXPECT_EQ(p.setting, "default");
        EXPECT_EQ(p.voxel_scale, 1.0f);
    }
}

// tools/lab/sweep/plot_bench.py turns a CSV of real rows (this run, and copies standing in for the other settings,
// blobs and voxel sizes) into the four PNGs.
TEST_F(BenchCommandTest, PlotScriptWritesThePngs) {
    const std::string python = bxlab::plot_python();
    if (python.empty()) GTEST_SKIP() << "no python3 with matplotlib (python3, /usr/bin/python3, $BRIXEL_PYTHON)";
    const bxlab::BenchResult& base = result();
    namespace fs = std::filesystem;
    fs::path dir = fs::temp_directory_path() / ("brixel_bench_test_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string csv = bxlab::csv_header();
    auto add = [&](const std::string& mesh, const std::string& setting, double scale, uint64_t triangles, bool acc) {
        bxlab::BenchResult r = base;
        r.mesh = mesh;
        r.setting = setting;
        r.voxel_scale = scale;
        r.triangles = triangles;
        r.bake_ms *= scale;
        if (!acc) r.distance_near.p99 = std::nan("");
        csv += bxlab::csv_row(r);
    };
    add("bunny", "default", 1, 3674, true);
    add("bunny", "light=8", 1, 3674, true);
    add("bunny", "voxel=2x", 2, 3674, true);
    add("proc:blob-4k", "default", 1, 3888, true);
    add("proc:blob-16k", "default", 1, 16428, false);
    std::ofstream(dir / "sweep.csv") << csv;
    std::string cmd = "'" + python + "' '" + std::string(BRIXEL_SOURCE_DIR) + "/tools/lab/sweep/plot_bench.py' '" +
                      (dir / "sweep.csv").string() + "' '" + dir.string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    for (const char* png : {"bake_vs_error.png", "trace_vs_error.png", "scaling_triangles.png", "scaling_voxel_size.png"}) {
        fs::path p = dir / png;
        ASSERT_TRUE(fs::exists(p)) << p;
        EXPECT_GT(fs::file_size(p), 10000u) << p;  // a drawn figure, not an empty file
        std::ifstream in(p, std::ios::binary);
        char magic[8] = {};
        in.read(magic, 8);
        EXPECT_EQ(std::string(magic + 1, 3), "PNG") << p;
    }
    // A CSV without the columns is refused (exit 1), bad arguments exit 2.
    std::ofstream(dir / "bad.csv") << "a,b\n1,2\n";
    EXPECT_NE(std::system(("'" + python + "' '" + std::string(BRIXEL_SOURCE_DIR) + "/tools/lab/sweep/plot_bench.py' '" +
                           (dir / "bad.csv").string() + "' '" + dir.string() + "' 2>/dev/null").c_str()),
              0);
    fs::remove_all(dir);
}

int main(int argc, char** argv) { return bxtest::run_gpu_tests(argc, argv); }
