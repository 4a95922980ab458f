// peers_openvdb.cpp - OpenVDB meshToLevelSet as the benchmark's level-set peer (peers.h). The only file
// that includes OpenVDB.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <glm/vec3.hpp>
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "brixel_bench/peers.h"

namespace bxlab {

namespace {

// At most this many active voxels are checked against the ground truth (peers.h).
constexpr uint64_t kMaxCheckedVoxels = 4194304;

uint32_t resolve_threads(uint32_t threads) {
    if (threads) return threads;
    unsigned n = std::thread::hardware_concurrency();
    return n ? n : 1;
}

std::vector<double> compact(const std::vector<double>& v) {
    std::vector<double> out;
    out.reserve(v.size());
    for (double x : v)
        if (!std::isnan(x)) out.push_back(x);
    return out;
}

}  // namespace

OpenVdbResult run_openvdb(const bxc::Scene& scene, const bxc::GroundTruth& truth, const OpenVdbOptions& options,
                          float error_unit) {
    if (scene.indices.empty() || scene.indices.size() % 3 != 0)
        throw std::invalid_argument("run_openvdb: scene '" + scene.name + "' has no triangles");
    if (!(options.voxel_size > 0.0f) || !std::isfinite(options.voxel_size))
        throw std::invalid_argument("run_openvdb: voxel_size must be finite and > 0");
    if (!(options.half_width > 0.0f) || !std::isfinite(options.half_width))
        throw std::invalid_argument("run_openvdb: half_width must be finite and > 0");
    if (!(error_unit > 0.0f) || !std::isfinite(error_unit))
        throw std::invalid_argument("run_openvdb: error_unit must be finite and > 0");
    if (options.repeat == 0) throw std::invalid_argument("run_openvdb: repeat must be >= 1");

    static std::once_flag init_once;
    std::call_once(init_once, [] { openvdb::initialize(); });

    // The input as an OpenVDB user holds it: world-space points and triangle indices (untimed).
    std::vector<openvdb::Vec3s> points;
    points.reserve(scene.positions.size());
    for (const glm::vec3& p : scene.positions) points.emplace_back(p.x, p.y, p.z);
    std::vector<openvdb::Vec3I> triangles;
    triangles.reserve(scene.triangle_count());
    for (size_t t = 0; t < scene.triangle_count(); ++t)
        triangles.emplace_back(scene.indices[3 * t], scene.indices[3 * t + 1], scene.indices[3 * t + 2]);
    openvdb::math::Transform::Ptr transform = openvdb::math::Transform::createLinearTransform(options.voxel_size);

    OpenVdbResult result;
    result.threads = resolve_threads(options.threads);
    openvdb::FloatGrid::Ptr grid;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, result.threads);
        for (uint32_t run = 0; run <= options.repeat; ++run) {  // run 0 is the warm-up
            grid.reset();  // free the previous grid outside the timer
            auto t0 = std::chrono::steady_clock::now();
            grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*transform, points, triangles,
                                                                        options.half_width);
            auto t1 = std::chrono::steady_clock::now();
            if (run > 0) result.runs_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        }
    }
    result.ms = bxc::median(result.runs_ms);
    result.bytes = uint64_t(grid->memUsage());
    result.active_voxels = uint64_t(grid->activeVoxelCount());

    // The error at active voxels of leaf nodes (a level set from meshToLevelSet has no active tiles), every
    // stride-th in leaf order, on all cores (the global_control above is gone).
    using LeafT = openvdb::FloatTree::LeafNodeType;
    std::vector<const LeafT*> leaves;
    std::vector<uint64_t> first;  // index of each leaf's first active voxel in leaf order
    uint64_t total = 0;
    for (auto it = grid->constTree().cbeginLeaf(); it; ++it) {
        leaves.push_back(it.getLeaf());
        first.push_back(total);
        total += it->onVoxelCount();
    }
    uint64_t stride = std::max<uint64_t>(1, (total + kMaxCheckedVoxels - 1) / kMaxCheckedVoxels);
    uint64_t checked = (total + stride - 1) / stride;
    result.stride = uint32_t(stride);
    result.checked_voxels = checked;

    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> near(checked, nan), band(checked, nan);
    const float radius = 2.0f * options.half_width * options.voxel_size;
    const float band_limit = options.half_width * options.voxel_size;
    const openvdb::math::Transform& xform = grid->transform();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size()), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t l = r.begin(); l != r.end(); ++l) {
            uint64_t index = first[l];
            for (auto v = leaves[l]->cbeginValueOn(); v; ++v, ++index) {
                if (index % stride) continue;
                openvdb::Vec3d w = xform.indexToWorld(v.getCoord());
                float phi = std::fabs(*v);
                float exact = truth.closest_distance(glm::vec3(float(w.x()), float(w.y()), float(w.z())), radius);
                double err = std::isfinite(exact) ? std::fabs(double(phi) - double(exact))
                                                  : double(radius) - double(phi);  // lower bound
                err /= double(error_unit);
                if (exact <= error_unit) near[index / stride] = err;
                if (phi < band_limit) band[index / stride] = err;
            }
        }
    });
    std::vector<double> near_samples = compact(near), band_samples = compact(band);
    result.error_near = bxc::summarize(near_samples);
    result.error_band = bxc::summarize(band_samples);
    return result;
}

}  // namespace bxlab
