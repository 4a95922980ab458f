// bench.cpp - `brixel bench` (bench.h).
#include "bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "brixel_conformance/fit.h"
#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/rays.h"
#include "brixel_conformance/stats.h"
#if BRIXEL_BENCH_PEERS
#include "brixel_bench/peers.h"
#endif

namespace bxlab {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v, const char* f = "%.3f") {
    if (!std::isfinite(v)) return "n/a";
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

double wall_ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// A CSV cell: quoted (RFC 4180) when it holds a comma, a quote or a line break.
std::string csv_text(const std::string& s) {
    if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

// GPU ms of each pass a profile timed, one run: appended to that pass's list.
using PassRuns = std::map<std::string, std::vector<double>>;
void add_pass_run(const bx_profile& profile, PassRuns& runs) {
    for (uint32_t p = 0; p < BX_PASS_COUNT; ++p)
        if (profile.dispatches[p]) runs[bx_pass_name(bx_pass(p))].push_back(profile.pass_ms[p]);
}
std::map<std::string, double> pass_medians(const PassRuns& runs) {
    std::map<std::string, double> m;
    for (const auto& kv : runs) m[kv.first] = bxc::median(kv.second);
    return m;
}

// The summary's line of GPU ms per pass.
void print_passes(const std::map<std::string, double>& passes_ms, const char* format, std::ostream& out) {
    out << "  passes   ";
    for (const auto& kv : passes_ms) out << " " << kv.first << " " << fmt(kv.second, format);
    out << " (ms)\n";
}

}  // namespace

BenchResult run_bench(const bxc::Scene& scene, const bxc::GpuHost& host, const BenchOptions& o, std::ostream* log) {
    if (o.rays == 0) throw std::invalid_argument("--rays must be > 0");
    if (o.repeat == 0) throw std::invalid_argument("--repeat must be > 0");
    if (o.bake.light_brick_max_triangles > 128)
        throw std::invalid_argument("light_brick_max_triangles must be in 0..128");
    BenchResult r;
    r.mesh = scene.name;
    r.device = host.device_name;
    r.setting = o.setting.empty() ? "default" : o.setting;
    r.triangles = scene.triangle_count();
    r.rays = o.rays;
    r.repeat = o.repeat;
    r.seed = o.seed;
    r.max_iterations = o.bake.max_iterations;
    r.wavefront = o.bake.wavefront;
    r.light_brick_max_triangles = o.bake.light_brick_max_triangles;
    bxc::CascadeFit fit = bxc::fit_cascade(scene, o.voxel_size);
    const float default_voxel = bxc::fit_cascade(scene, 0.0f).voxel_size;
    bxc::GroundTruth truth(scene);

    // Brixel bakes: one warm-up, then `repeat` timed ones, each on a fresh context.
    PassRuns pass_runs;
    std::unique_ptr<bxc::GpuField> field;
    for (uint32_t run = 0; run <= o.repeat; ++run) {
        field.reset();  // one context at a time
        field.reset(new bxc::GpuField(host, scene, fit, o.bake));
        const bxc::BakeReadback& rb = field->readback();
        if (log) *log << "brixel bake " << (run == 0 ? "warm-up" : std::to_string(run)) << ": "
                      << fmt(rb.bake_ms, "%.1f") << " ms, " << rb.last_stats.bricks_in_use << " bricks\n";
        if (run == 0) continue;
        r.bake_runs_ms.push_back(rb.bake_ms);
        r.untimed_dispatches = std::max(r.untimed_dispatches, rb.profile.untimed_dispatches);
        add_pass_run(rb.profile, pass_runs);
    }
    const bxc::BakeReadback& rb = field->readback();
    r.bake_ms = bxc::median(r.bake_runs_ms);
    r.bake_passes_ms = pass_medians(pass_runs);
    r.updates = rb.updates;
    r.bricks = rb.last_stats.bricks_in_use;
    r.field_bytes = rb.field_bytes;
    r.gpu_bytes = rb.gpu_bytes;
    r.gpu_memory = rb.gpu_memory;
    bxc::Grid grid = rb.grid();
    r.voxel_size = grid.voxel_size;
    r.brixel_size = grid.brixel();
    r.voxel_scale = std::round(double(r.voxel_size) / double(default_voxel) * 1e4) / 1e4;

    // Trace: the conformance rays, warm-up then `repeat` timed traces of all of them.
    std::vector<bx_ray> rays = bxc::make_rays(scene, truth, grid, o.rays, o.seed);
    PassRuns trace_pass_runs;
    std::vector<bx_hit> hits;
    for (uint32_t run = 0; run <= o.repeat; ++run) {
        double ms = 0;
        bx_profile profile;
        hits = field->trace(rays, &ms, &profile);
        if (run == 0) continue;
        r.trace_runs_ms.push_back(ms);
        add_pass_run(profile, trace_pass_runs);
    }
    r.trace_ms = bxc::median(r.trace_runs_ms);
    r.trace_passes_ms = pass_medians(trace_pass_runs);
    r.trace_mrays = double(rays.size()) / r.trace_ms / 1000.0;
    if (log) *log << "brixel trace: " << fmt(r.trace_ms, "%.2f") << " ms for " << rays.size() << " rays\n";

    // Accuracy of the last bake, as `brixel conform` measures it.
    std::vector<bxc::RayTruth> ray_truth = bxc::classify_rays(truth, rays, grid);
    bxc::RayMeasures rm = bxc::measure_rays(rays, ray_truth, hits, grid);
    r.agreement = rm.agreement;
    r.dt = rm.dt;
    r.iterations_p50 = rm.iterations.p50;
    r.iterations_p99 = rm.iterations.p99;
    r.iterations_max = rm.iterations.max;
    if (o.accuracy) {
        auto t0 = std::chrono::steady_clock::now();
        bxc::DistanceMeasures dm = bxc::measure_distances(rb.view(), scene, truth);
        r.distance_wall_ms = wall_ms_since(t0);
        r.accuracy = true;
        r.distance_near = dm.near;
        r.distance_local = dm.local;
        if (log) *log << "distance measures: " << fmt(r.distance_wall_ms / 1000.0, "%.1f") << " s (wall)\n";
    } else {
        r.distance_wall_ms = kNaN;
        r.distance_near.p50 = r.distance_near.p99 = r.distance_near.max = kNaN;
        r.distance_local = r.distance_near;
    }
    r.validation_errors = host.validation_messages ? host.validation_messages(host.user) : 0;

    r.bake_vs_openvdb = r.trace_vs_embree = r.bytes_vs_openvdb = kNaN;
#if BRIXEL_BENCH_PEERS
    if (o.peers) {
        bxlab::OpenVdbOptions vo;
        vo.voxel_size = r.brixel_size;
        vo.half_width = 3.0f;
        vo.repeat = o.repeat;
        bxlab::OpenVdbResult v = bxlab::run_openvdb(scene, truth, vo, r.brixel_size);
        r.has_openvdb = true;
        r.openvdb_ms = v.ms;
        r.openvdb_runs_ms = v.runs_ms;
        r.openvdb_bytes = v.bytes;
        r.openvdb_active_voxels = v.active_voxels;
        r.openvdb_error_near = v.error_near;
        r.openvdb_error_band = v.error_band;
        r.peer_threads = v.threads;
        if (log) *log << "openvdb meshToLevelSet: " << fmt(v.ms, "%.1f") << " ms, " << v.bytes << " bytes\n";

        bxlab::EmbreeOptions eo;
        eo.repeat = o.repeat;
        bxlab::EmbreeResult e = bxlab::run_embree(scene, rays, eo);
        r.has_embree = true;
        r.embree_ms = e.ms;
        r.embree_mrays = e.mrays;
        r.embree_build_ms = e.build_ms;
        if (log) *log << "embree rtcIntersect1: " << fmt(e.ms, "%.2f") << " ms for " << rays.size() << " rays\n";

        compute_ratios(r);
    }
#endif
    return r;
}

void compute_ratios(BenchResult& r) {
    r.bake_vs_openvdb = r.has_openvdb ? r.bake_ms / r.openvdb_ms : kNaN;
    r.bytes_vs_openvdb = r.has_openvdb ? double(r.field_bytes) / double(r.openvdb_bytes) : kNaN;
    r.trace_vs_embree = r.has_embree ? r.trace_mrays / r.embree_mrays : kNaN;
}

void attach_peers(BenchResult& r, const BenchResult& from) {
    if (!from.has_openvdb && !from.has_embree) throw std::invalid_argument("attach_peers: the source run has no peers");
    if (r.mesh != from.mesh || r.triangles != from.triangles || r.voxel_size != from.voxel_size ||
        r.brixel_size != from.brixel_size || r.rays != from.rays || r.seed != from.seed)
        throw std::invalid_argument("attach_peers: '" + from.mesh + "' (voxel " + fmt(from.voxel_size, "%.6g") + ", " +
                                    std::to_string(from.rays) + " rays) is not the same mesh, grid and rays as '" +
                                    r.mesh + "' (voxel " + fmt(r.voxel_size, "%.6g") + ", " + std::to_string(r.rays) +
                                    " rays)");
    r.has_openvdb = from.has_openvdb;
    r.openvdb_ms = from.openvdb_ms;
    r.openvdb_runs_ms = from.openvdb_runs_ms;
    r.openvdb_bytes = from.openvdb_bytes;
    r.openvdb_active_voxels = from.openvdb_active_voxels;
    r.openvdb_error_near = from.openvdb_error_near;
    r.openvdb_error_band = from.openvdb_error_band;
    r.peer_threads = from.peer_threads;
    r.has_embree = from.has_embree;
    r.embree_ms = from.embree_ms;
    r.embree_mrays = from.embree_mrays;
    r.embree_build_ms = from.embree_build_ms;
    r.peers_reused = true;
    compute_ratios(r);
}

std::string to_json(const BenchResult& r) {
    using bxc::json_number;
    using bxc::json_quote;
    using bxc::json_summary;
    auto list = [](const std::vector<double>& v) {
        std::string s = "[";
        for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_number(v[i]);
        return s + "]";
    };
    std::ostringstream o;
    o << "{\n";
    o << "  \"mesh\": " << json_quote(r.mesh) << ",\n";
    o << "  \"triangles\": " << r.triangles << ",\n";
    o << "  \"voxel_size\": " << json_number(r.voxel_size) << ",\n";
    o << "  \"brixel_size\": " << json_number(r.brixel_size) << ",\n";
    o << "  \"device\": " << json_quote(r.device) << ",\n";
    o << "  \"setting\": " << json_quote(r.setting) << ",\n";
    o << "  \"rays\": " << r.rays << ",\n";
    o << "  \"repeat\": " << r.repeat << ",\n";
    o << "  \"seed\": " << r.seed << ",\n";
    o << "  \"max_iterations\": " << r.max_iterations << ",\n";
    o << "  \"trace_wavefront\": " << (r.wavefront ? "true" : "false") << ",\n";
    o << "  \"light_brick_max_triangles\": " << r.light_brick_max_triangles << ",\n";
    o << "  \"voxel_scale\": " << json_number(r.voxel_scale) << ",\n";
    o << "  \"peers_reused\": " << (r.peers_reused ? "true" : "false") << ",\n";
    o << "  \"brixel\": {\n";
    o << "    \"bake_ms\": " << json_number(r.bake_ms) << ",\n";
    o << "    \"bake_runs_ms\": " << list(r.bake_runs_ms) << ",\n";
    // GPU ms per pass, as a JSON object.
    auto passes = [](const std::map<std::string, double>& ms) {
        std::ostringstream p;
        const char* sep = "";
        for (const auto& kv : ms) {
            p << sep << json_quote(kv.first) << ": " << json_number(kv.second);
            sep = ", ";
        }
        return "{" + p.str() + "}";
    };
    o << "    \"bake_passes_ms\": " << passes(r.bake_passes_ms) << ",\n";
    o << "    \"untimed_dispatches\": " << r.untimed_dispatches << ",\n";
    o << "    \"updates\": " << r.updates << ",\n";
    o << "    \"bricks\": " << r.bricks << ",\n";
    o << "    \"field_bytes\": " << r.field_bytes << ",\n";
    o << "    \"gpu_bytes\": " << r.gpu_bytes << ",\n";
    const bx_gpu_memory& m = r.gpu_memory;
    o << "    \"gpu_memory\": {\"field\": " << m.field << ", \"atlas_unused\": " << m.atlas_unused
      << ", \"triangles\": " << m.triangles << ", \"references\": " << m.references << ", \"build_lists\": "
      << m.build_lists << ", \"other\": " << m.other << "},\n";
    o << "    \"trace_ms\": " << json_number(r.trace_ms) << ",\n";
    o << "    \"trace_runs_ms\": " << list(r.trace_runs_ms) << ",\n";
    o << "    \"trace_mrays\": " << json_number(r.trace_mrays) << ",\n";
    o << "    \"trace_passes_ms\": " << passes(r.trace_passes_ms) << ",\n";
    o << "    \"iterations_p50\": " << json_number(r.iterations_p50) << ",\n";
    o << "    \"iterations_p99\": " << json_number(r.iterations_p99) << ",\n";
    o << "    \"iterations_max\": " << json_number(r.iterations_max) << ",\n";
    o << "    \"accuracy\": " << (r.accuracy ? "true" : "false") << ",\n";
    o << "    \"distance_wall_ms\": " << json_number(r.distance_wall_ms) << ",\n";
    o << "    \"distance_near_p99\": " << json_number(r.distance_near.p99) << ",\n";
    o << "    \"distance_near\": " << json_summary(r.distance_near) << ",\n";
    o << "    \"distance_local\": " << json_summary(r.distance_local) << ",\n";
    o << "    \"agreement\": " << json_number(r.agreement) << ",\n";
    o << "    \"dt_p99\": " << json_number(r.dt.p99) << ",\n";
    o << "    \"dt\": " << json_summary(r.dt) << ",\n";
    o << "    \"validation_errors\": " << r.validation_errors << "\n";
    o << "  },\n";
    if (r.has_openvdb) {
        o << "  \"openvdb\": {\"ms\": " << json_number(r.openvdb_ms) << ", \"runs_ms\": " << list(r.openvdb_runs_ms)
          << ", \"bytes\": " << r.openvdb_bytes << ", \"active_voxels\": " << r.openvdb_active_voxels
          << ", \"error_p99\": " << json_number(r.openvdb_error_near.p99)
          << ", \"error_near\": " << json_summary(r.openvdb_error_near)
          << ", \"error_band\": " << json_summary(r.openvdb_error_band) << ", \"half_width\": 3"
          << ", \"threads\": " << r.peer_threads << "},\n";
    } else {
        o << "  \"openvdb\": null,\n";
    }
    if (r.has_embree) {
        o << "  \"embree\": {\"mrays\": " << json_number(r.embree_mrays) << ", \"ms\": " << json_number(r.embree_ms)
          << ", \"build_ms\": " << json_number(r.embree_build_ms) << ", \"threads\": " << r.peer_threads << "},\n";
    } else {
        o << "  \"embree\": null,\n";
    }
    o << "  \"ratios\": {\"bake_vs_openvdb\": " << json_number(r.bake_vs_openvdb)
      << ", \"trace_vs_embree\": " << json_number(r.trace_vs_embree)
      << ", \"bytes_vs_openvdb\": " << json_number(r.bytes_vs_openvdb) << "}\n";
    o << "}\n";
    return o.str();
}

void print_bench(const BenchResult& r, std::ostream& out) {
    out << "mesh        " << r.mesh << " (" << r.triangles << " triangles)\n";
    out << "device      " << r.device << "\n";
    out << "settings    " << r.setting << ", voxel " << fmt(r.voxel_size, "%.6g") << " (" << fmt(r.voxel_scale, "%.4g")
        << "x fitted), brixel " << fmt(r.brixel_size, "%.6g") << ", light_brick_max_triangles "
        << r.light_brick_max_triangles << ", max_iterations " << r.max_iterations << ", "
        << (r.wavefront ? "wavefront" : "one-pass") << " trace, " << r.rays
        << " rays, median of " << r.repeat << " after a warm-up\n";
    out << "brixel      bake " << fmt(r.bake_ms, "%.1f") << " ms (" << r.updates << " update(s)), " << r.bricks
        << " bricks, field " << fmt(r.field_bytes / 1048576.0, "%.2f") << " MiB (GPU total "
        << fmt(r.gpu_bytes / 1048576.0, "%.1f") << " MiB)\n";
    print_passes(r.bake_passes_ms, "%.1f", out);
    out << "            trace " << fmt(r.trace_ms, "%.2f") << " ms = " << fmt(r.trace_mrays, "%.3f")
        << " Mrays/s (iterations p50 " << fmt(r.iterations_p50, "%.0f") << ", p99 "
        << fmt(r.iterations_p99, "%.0f") << ", max " << fmt(r.iterations_max, "%.0f") << ")\n";
    print_passes(r.trace_passes_ms, "%.2f", out);
    out << "            near p99 " << fmt(r.distance_near.p99, "%.4f") << " max " << fmt(r.distance_near.max, "%.4f")
        << ", local p99 " << fmt(r.distance_local.p99, "%.4f") << " max " << fmt(r.distance_local.max, "%.4f")
        << ", agreement " << fmt(r.agreement, "%.4f") << ", dt p99 " << fmt(r.dt.p99, "%.4f")
        << " (brixels), validation " << r.validation_errors << "\n";
    if (r.has_openvdb)
        out << "openvdb     meshToLevelSet " << fmt(r.openvdb_ms, "%.1f") << " ms (" << r.peer_threads << " threads), "
            << fmt(r.openvdb_bytes / 1048576.0, "%.2f") << " MiB, " << r.openvdb_active_voxels
            << " active voxels, error near p99 " << fmt(r.openvdb_error_near.p99, "%.4f") << " band p99 "
            << fmt(r.openvdb_error_band.p99, "%.4f") << " (brixels)" << (r.peers_reused ? ", reused" : "") << "\n";
    else
        out << "openvdb     not run\n";
    if (r.has_embree)
        out << "embree      rtcIntersect1 " << fmt(r.embree_ms, "%.2f") << " ms = " << fmt(r.embree_mrays, "%.3f")
            << " Mrays/s (" << r.peer_threads << " threads; BVH build " << fmt(r.embree_build_ms, "%.1f") << " ms)"
            << (r.peers_reused ? ", reused" : "") << "\n";
    else
        out << "embree      not run\n";
    out << "ratios      bake_vs_openvdb " << fmt(r.bake_vs_openvdb, "%.3f") << " (<= 0.5), trace_vs_embree "
        << fmt(r.trace_vs_embree, "%.3f") << " (>= 0.5), bytes_vs_openvdb " << fmt(r.bytes_vs_openvdb, "%.3f")
        << " (<= 0.25)\n";
}

std::string csv_header() {
    return "mesh,setting,triangles,voxel_size,voxel_scale,brixel_size,max_iterations,light_brick_max_triangles,"
           "rays,repeat,bake_ms,updates,trace_ms,trace_mrays,iterations_p50,bricks,field_bytes,gpu_bytes,near_p99,"
           "near_max,local_p99,local_max,agreement,dt_p50,dt_p99,validation_errors,distance_wall_ms,openvdb_ms,"
           "openvdb_bytes,openvdb_error_p99,openvdb_error_band_p99,embree_ms,embree_mrays,peer_threads,peers_reused,"
           "bake_vs_openvdb,trace_vs_embree,bytes_vs_openvdb\n";
}

std::string csv_row(const BenchResult& r) {
    using bxc::json_number;
    auto n = [](double v) { return std::isfinite(v) ? json_number(v) : std::string(); };
    const bool v = r.has_openvdb, e = r.has_embree;
    std::ostringstream o;
    o << csv_text(r.mesh) << "," << csv_text(r.setting) << "," << r.triangles << "," << n(r.voxel_size) << ","
      << n(r.voxel_scale) << "," << n(r.brixel_size) << "," << r.max_iterations << "," << r.light_brick_max_triangles
      << "," << r.rays << "," << r.repeat << "," << n(r.bake_ms) << "," << r.updates << "," << n(r.trace_ms) << ","
      << n(r.trace_mrays) << "," << n(r.iterations_p50) << "," << r.bricks << "," << r.field_bytes << ","
      << r.gpu_bytes << "," << n(r.distance_near.p99) << "," << n(r.distance_near.max) << ","
      << n(r.distance_local.p99) << "," << n(r.distance_local.max) << "," << n(r.agreement) << "," << n(r.dt.p50)
      << "," << n(r.dt.p99) << "," << r.validation_errors << "," << n(r.distance_wall_ms) << ","
      << (v ? n(r.openvdb_ms) : "") << "," << (v ? std::to_string(r.openvdb_bytes) : "") << ","
      << (v ? n(r.openvdb_error_near.p99) : "") << "," << (v ? n(r.openvdb_error_band.p99) : "") << ","
      << (e ? n(r.embree_ms) : "") << "," << (e ? n(r.embree_mrays) : "") << ","
      << (v || e ? std::to_string(r.peer_threads) : "") << "," << (r.peers_reused ? 1 : 0) << ","
      << n(r.bake_vs_openvdb) << "," << n(r.trace_vs_embree) << "," << n(r.bytes_vs_openvdb) << "\n";
    return o.str();
}

}  // namespace bxlab
