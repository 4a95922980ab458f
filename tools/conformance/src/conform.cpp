// conform.cpp - one whole measurement and its human summary (conform.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "brixel_conformance/conform.h"
#include "brixel_conformance/fit.h"
#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/image.h"
#include "brixel_conformance/rays.h"

namespace bxc {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(double v, const char* f = "%.4f") {
    if (!std::isfinite(v)) return "n/a";
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

}  // namespace

Measurement run_conformance(const Scene& scene, const GpuHost& host, const ConformOptions& options,
                            std::ostream* log) {
    return run_conformance_seeds(scene, host, options, {options.seed}, log).front();
}

std::vector<Measurement> run_conformance_seeds(const Scene& scene, const GpuHost& host, const ConformOptions& options,
                                               const std::vector<uint64_t>& seeds, std::ostream* log) {
    if (options.rays == 0) throw std::invalid_argument("--rays must be > 0");
    if (seeds.empty()) throw std::invalid_argument("no ray seed given");
    Clock::time_point t0 = Clock::now();
    std::vector<CascadeFit> fits = fit_cascades(scene, options.voxel_size, options.cascades);
    GroundTruth truth(scene);
    if (log) *log << "ground truth: Embree BVH over " << scene.triangle_count() << " triangles ("
                  << fmt(seconds_since(t0), "%.2f") << " s)\n";

    t0 = Clock::now();
    GpuField field(host, scene, fits, options.bake);
    const BakeReadback& rb = field.readback();
    Grid grid = rb.grid();                    // the coarsest; the SDK's placement is the truth
    std::vector<Grid> grids = rb.grids();     // all, finest first
    if (log) {
        *log << "bake: " << rb.last_stats.bricks_in_use << " bricks in " << rb.updates << " update(s) ("
             << fmt(seconds_since(t0), "%.2f") << " s)\n";
        for (size_t c = 0; c < grids.size(); ++c)
            for (int k = 0; k < 3; ++k)
                if (std::fabs(grids[c].grid_min[k] - fits[c].grid.grid_min[k]) > 1e-4f * grids[c].voxel_size) {
                    *log << "note: the SDK placed cascade " << c << " at a grid_min other than the fit predicted\n";
                    break;
                }
    }

    Measurement m;
    m.mesh = scene.name;
    m.triangles = scene.triangle_count();
    m.voxel_size = grid.voxel_size;
    m.brixel_size = grid.brixel();
    for (int k = 0; k < 3; ++k) m.grid_min[k] = grid.grid_min[k];
    m.bricks = rb.last_stats.bricks_in_use;
    m.gpu_bytes = rb.gpu_bytes;
    m.bake_ms = rb.bake_ms;
    m.timing_source = rb.gpu_timestamps ? "gpu_timestamps" : "wall_clock";

    m.updates = rb.updates;
    m.stat_references = rb.references;
    m.estimated_bricks = rb.estimated_bricks;
    m.estimated_references = rb.estimated_references;
    m.atlas_rebakes = rb.atlas_rebakes;
    m.stat_triangles_deferred = rb.triangles_deferred;
    m.stat_references_deferred = rb.references_deferred;
    m.stat_allocation_failures = rb.allocation_failures;
    m.stat_bad_triangles = rb.bad_triangles;
    m.stat_bricks_freed = rb.bricks_freed;
    m.device = host.device_name;
    m.cascade_count = uint32_t(grids.size());

    t0 = Clock::now();
    std::vector<FieldView> views;
    for (uint32_t c = 0; c < rb.cascade_count(); ++c) views.push_back(rb.view(c));
    if (views.size() == 1) {
        m.distance = measure_distances(views[0], scene, truth);
        m.cascades.resize(1);
        m.cascades[0].distance = m.distance;
    } else {
        CascadeDistances cd = measure_cascade_distances(views, scene, truth);
        m.distance = cd.total;
        m.cascades.resize(views.size());
        for (size_t c = 0; c < views.size(); ++c) m.cascades[c].distance = cd.cascades[c];
    }
    for (size_t c = 0; c < grids.size(); ++c) {
        CascadeMeasurement& cm = m.cascades[c];
        cm.index = uint32_t(c);
        cm.voxel_size = grids[c].voxel_size;
        cm.brixel_size = grids[c].brixel();
        for (int k = 0; k < 3; ++k) cm.grid_min[k] = grids[c].grid_min[k];
    }
    if (log) *log << "distances: " << m.distance.near.count << " near, " << m.distance.local.count << " local samples ("
                  << fmt(seconds_since(t0), "%.2f") << " s)\n";

    if (!options.image_path.empty()) {
        CameraRays cam = camera_rays(default_camera(scene), grid, options.image_size, options.image_size);
        std::vector<bx_hit> cam_hits;
        if (!cam.rays.empty()) cam_hits = field.trace(cam.rays, nullptr);
        write_png(options.image_path, cam.width, cam.height, shade_normals(cam, cam_hits));
        if (log) {
            size_t hit = 0;
            for (const bx_hit& h : cam_hits) hit += h.t >= 0.0f ? 1 : 0;
            *log << "image: " << options.image_path << " (" << hit << " of " << cam.rays.size() << " camera rays hit)\n";
        }
    }
    m.closed_consistent = closed_consistent(scene);
    m.validation_errors = host.validation_messages ? host.validation_messages(host.user) : 0;

    std::vector<Measurement> out;
    for (uint64_t seed : seeds) {
        out.push_back(m);
        Measurement& ms = out.back();
        ms.seed = uint32_t(seed);
        t0 = Clock::now();
        std::vector<bx_ray> rays = make_rays(scene, truth, grid, options.rays, seed);
        std::vector<RayTruth> ray_truth = classify_rays(truth, rays, grids);
        std::vector<bx_hit> hits = field.trace(rays, &ms.trace_ms);
        ms.rays = measure_rays(rays, ray_truth, hits, grids);
        if (log) *log << "rays: " << rays.size() << " traced and classified (" << fmt(seconds_since(t0), "%.2f") << " s)\n";

        // Surface rays: their own seed stream, their own trace (trace_ms stays the measurement rays').
        t0 = Clock::now();
        uint32_t surface_count = options.surface_rays ? options.surface_rays : std::max(1u, options.rays / 4);
        std::vector<SurfaceRay> surface = make_surface_rays(scene, grid, surface_count, seed ^ 0x5355524641434500ull);
        std::vector<bx_ray> surface_rays = surface_bx_rays(surface);
        std::vector<RayTruth> surface_truth = classify_surface_rays(truth, surface, grid);
        std::vector<bx_hit> surface_hits = field.trace(surface_rays, nullptr);
        ms.surface_rays = measure_rays(surface_rays, surface_truth, surface_hits, grids);
        if (log) *log << "surface rays: " << surface.size() << " traced and classified (" << fmt(seconds_since(t0), "%.2f")
                      << " s)\n";

        ms.validation_errors = host.validation_messages ? host.validation_messages(host.user) : 0;
    }
    return out;
}

void print_summary(const Measurement& m, std::ostream& out) {
    out << "mesh        " << m.mesh << "\n";
    out << "device      " << m.device << "\n";
    out << "triangles   " << m.triangles << "\n";
    out << "cascade     64^3, voxel " << fmt(m.voxel_size, "%.6g") << ", brixel " << fmt(m.brixel_size, "%.6g")
        << ", min (" << fmt(m.grid_min[0], "%.6g") << ", " << fmt(m.grid_min[1], "%.6g") << ", "
        << fmt(m.grid_min[2], "%.6g") << ")\n";
    if (m.cascade_count > 1) {
        out << "cascades    " << m.cascade_count << " nested (0 finest; 'cascade' above is the coarsest); near/local pool\n"
            << "            all cascades, each sample in its cascade's brixels; rays in the brixels of the finest\n"
            << "            cascade containing the Embree hit (misses: of the cascade around each segment piece)\n";
        for (const CascadeMeasurement& c : m.cascades) {
            out << "  [" << c.index << "] voxel " << fmt(c.voxel_size, "%.6g") << ", min (" << fmt(c.grid_min[0], "%.6g")
                << ", " << fmt(c.grid_min[1], "%.6g") << ", " << fmt(c.grid_min[2], "%.6g") << "), bricks "
                << c.distance.bricks << ", near p99 " << fmt(c.distance.near.p99) << " max "
                << fmt(c.distance.near.max) << ", local p99 " << fmt(c.distance.local.p99) << " max "
                << fmt(c.distance.local.max);
            if (c.index < m.rays.cascades.size()) {
                const RayMeasures::PerCascade& r = m.rays.cascades[c.index];
                out << ", clean hits " << r.clean_hits << " (agree " << r.agree << ", dt p99 " << fmt(r.dt.p99)
                    << "), field hits " << r.field_hits;
            }
            out << "\n";
        }
    }
    out << "bricks      " << m.bricks << " (" << fmt(double(m.gpu_bytes) / (1024.0 * 1024.0), "%.1f")
        << " MiB GPU), updates " << m.updates << ", deferred refs " << m.stat_references_deferred
        << ", allocation failures " << m.stat_allocation_failures << "\n";
    out << "timings     bake " << fmt(m.bake_ms, "%.1f") << " ms, trace " << fmt(m.trace_ms, "%.1f") << " ms ("
        << m.timing_source << ")\n";
    out << "near        count " << m.distance.near.count << "  p50 " << fmt(m.distance.near.p50) << "  p99 "
        << fmt(m.distance.near.p99) << "  max " << fmt(m.distance.near.max) << "  (brixels)\n";
    out << "local       count " << m.distance.local.count << "  p50 " << fmt(m.distance.local.p50) << "  p99 "
        << fmt(m.distance.local.p99) << "  max " << fmt(m.distance.local.max) << "  (brixels)\n";
    const RayMeasures& r = m.rays;
    out << "rays        " << r.count << " rays, " << r.clean << " clean (" << r.clean_hits << " hits), agreement "
        << fmt(r.agreement, "%.5f") << " (false misses " << r.false_misses << ", false hits " << r.false_hits
        << ", far hits " << r.far_hits << ")\n";
    out << "            clean fraction " << fmt(r.clean_fraction, "%.4f") << ", dt p50 " << fmt(r.dt.p50) << "  p99 "
        << fmt(r.dt.p99) << " brixels, normal p50 " << fmt(r.normal_deg.p50, "%.2f") << " deg\n";
    const GrazingMeasures& g = r.grazing;
    out << "grazing     " << g.count << " grazing hits (|cos| < 0.1), " << g.hit_both << " hit by both, agreement "
        << fmt(g.agreement, "%.5f") << " (false misses " << g.false_misses << ", far hits " << g.far_hits
        << "), |dt cos| p50 " << fmt(g.dt_perp.p50) << "  p99 " << fmt(g.dt_perp.p99) << " brixels\n";
    const RayMeasures& s = m.surface_rays;
    out << "surface     " << s.count << " rays from the surface, " << s.clean << " clean (" << s.clean_hits
        << " hits), agreement " << fmt(s.agreement, "%.5f") << " (false misses " << s.false_misses
        << ", false hits " << s.false_hits << ", far hits " << s.far_hits << "), dt p50 " << fmt(s.dt.p50)
        << "  p99 " << fmt(s.dt.p99) << " brixels\n";
    out << "closed      " << (m.closed_consistent ? "yes: closed and consistently wound (stricter dt bounds)" : "no")
        << "\n";
    out << "validation  " << m.validation_errors << " messages\n";
    int failed = 0;
    for (const BoundCheck& b : check_bounds(m)) {
        char line[160];
        std::snprintf(line, sizeof line, "  %-4s %-26s %10s %s %g\n", b.pass ? "PASS" : "FAIL", b.name.c_str(),
                      fmt(b.value).c_str(), b.at_least ? ">=" : "<=", b.limit);
        out << line;
        failed += b.pass ? 0 : 1;
    }
    out << (failed ? "RESULT: FAIL (" + std::to_string(failed) + " bound(s))" : std::string("RESULT: PASS")) << "\n";
}

}  // namespace bxc
