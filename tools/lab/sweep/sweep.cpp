// sweep.cpp - `brixel bench --sweep` (sweep.h).
#include "sweep.h"

#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include "brixel_conformance/fit.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/scene.h"

namespace bxlab {
namespace {

SweepRow row(const std::string& mesh, const std::string& name, const std::string& setting) {
    SweepRow r;
    r.mesh = mesh;
    r.name = name;
    r.setting = setting;
    return r;
}

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string scale_label(float s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "voxel=%gx", double(s));
    return buf;
}

}  // namespace

std::string plot_python() {
    if (const char* p = std::getenv("BRIXEL_PYTHON"))
        if (*p) return p;
    for (const char* p : {"python3", "/usr/bin/python3"}) {
        std::string probe = shell_quote(p) + " -c 'import matplotlib' >/dev/null 2>&1";
        if (std::system(probe.c_str()) == 0) return p;
    }
    return "";
}

std::vector<SweepRow> sweep_plan(bool quick) {
    std::vector<SweepRow> rows;
    const std::string bunny = "bunny.obj";
    rows.push_back(row(bunny, "bunny", "default"));
    if (quick) {
        SweepRow e = row(bunny, "bunny", "light=8");
        e.light_brick_max_triangles = 8;
        rows.push_back(e);
        SweepRow i = row(bunny, "bunny", "iters=16");
        i.max_iterations = 16;
        rows.push_back(i);
        rows.push_back(row("proc:blob-4k", "proc:blob-4k", "default"));
        return rows;
    }
    for (uint32_t n : {0u, 8u, 128u}) {  // 32 is the default row
        SweepRow e = row(bunny, "bunny", "light=" + std::to_string(n));
        e.light_brick_max_triangles = n;
        rows.push_back(e);
    }
    for (uint32_t n : {8u, 16u, 32u, 64u}) {  // 1024 is the default row
        SweepRow i = row(bunny, "bunny", "iters=" + std::to_string(n));
        i.max_iterations = n;
        rows.push_back(i);
    }
    for (float s : {1.5f, 2.0f, 3.0f}) {  // 1x is the default row
        SweepRow v = row(bunny, "bunny", scale_label(s));
        v.voxel_scale = s;
        rows.push_back(v);
    }
    for (const char* n : {"4k", "16k", "64k", "256k", "1m"}) {
        std::string spec = std::string("proc:blob-") + n;
        rows.push_back(row(spec, spec, "default"));
    }
    return rows;
}

SweepReport run_sweep(const bxc::GpuHost& host, const SweepOptions& so, std::ostream* log) {
    const auto t0 = std::chrono::steady_clock::now();
    SweepReport report;
    const std::vector<SweepRow> plan = sweep_plan(so.quick);
    std::filesystem::create_directories(so.out_dir);
    report.csv_path = so.out_dir + "/sweep.csv";
    report.json_path = so.out_dir + "/sweep.json";

    // Written after every row, so that a long sweep leaves its finished rows behind if it stops.
    auto write = [&]() {
        std::string csv = csv_header(), json = "[\n";
        for (size_t i = 0; i < report.results.size(); ++i) {
            csv += csv_row(report.results[i]);
            json += (i ? ",\n" : "") + to_json(report.results[i]);
        }
        bxc::write_text_file(report.csv_path, csv);
        bxc::write_text_file(report.json_path, json + "]\n");
    };

    std::unique_ptr<bxc::Scene> scene;
    std::string scene_spec;
    float default_voxel = 0;
    std::map<std::pair<std::string, float>, size_t> peers_of;  // (mesh, requested voxel) -> result index
    for (size_t i = 0; i < plan.size(); ++i) {
        const SweepRow& p = plan[i];
        if (!scene || scene_spec != p.mesh) {
            scene.reset();
            const bool file = p.mesh.rfind("proc:", 0) != 0;
            scene.reset(new bxc::Scene(bxc::load_scene(file ? so.data_dir + "/" + p.mesh : p.mesh)));
            scene->name = p.name;
            scene_spec = p.mesh;
            default_voxel = bxc::fit_cascade(*scene, 0.0f).voxel_size;
        }
        BenchOptions o;
        o.voxel_size = p.voxel_scale == 1.0f ? 0.0f : float(double(default_voxel) * double(p.voxel_scale));
        o.repeat = so.repeat ? so.repeat : (so.quick ? 1 : 5);
        o.rays = so.rays ? so.rays : (so.quick ? 2000 : 20000);
        o.seed = so.seed;
        o.accuracy = so.accuracy && p.accuracy;
        o.bake.max_iterations = p.max_iterations;
        o.bake.light_brick_max_triangles = p.light_brick_max_triangles;
        o.setting = p.setting;
        const std::pair<std::string, float> key(p.name, o.voxel_size);
        auto cached = peers_of.find(key);
        o.peers = so.peers && cached == peers_of.end();
        if (log)
            *log << "sweep " << (i + 1) << "/" << plan.size() << ": " << p.name << " " << p.setting << " ("
                 << scene->triangle_count() << " triangles"
                 << (cached != peers_of.end() ? ", peers reused" : o.peers ? ", with peers" : "") << ")\n";
        BenchResult r = run_bench(*scene, host, o, log);
        if (cached != peers_of.end()) attach_peers(r, report.results[cached->second]);
        else if (r.has_openvdb || r.has_embree) peers_of[key] = report.results.size();
        report.results.push_back(std::move(r));
        write();
    }
    scene.reset();

    if (!so.plot_script.empty()) {
        std::string python = plot_python();
        if (python.empty()) {
            python = "python3";
            if (log) *log << "plots: no python3 with matplotlib found (set BRIXEL_PYTHON)\n";
        }
        std::string cmd = shell_quote(python) + " " + shell_quote(so.plot_script) + " " + shell_quote(report.csv_path) + " " +
                          shell_quote(so.out_dir);
        if (log) *log << "plots: " << cmd << "\n";
        int s = std::system(cmd.c_str());
        report.plot_status = s == -1 ? 127 : WIFEXITED(s) ? WEXITSTATUS(s) : 128;
    }
    report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
}

}  // namespace bxlab
