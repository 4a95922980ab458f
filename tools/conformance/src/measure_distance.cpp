// measure_distance.cpp - distance.near and distance.local (measure.h).
#include <cmath>

#include <glm/glm.hpp>

#include "brixel_conformance/measure.h"
#include "brixel_conformance/triangle_bins.h"
#include "parallel.h"

namespace bxc {
namespace {

const uint32_t kRes = BX_CASCADE_RES;

struct BrickRef {
    uint32_t voxel;  // linear voxel index
    uint32_t brick;  // brick id
};

std::vector<BrickRef> allocated_bricks(const FieldView& field, uint64_t* bad_brick_ids) {
    std::vector<BrickRef> out;
    uint64_t bad = 0;
    uint32_t capacity = field.brick_capacity();
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v) {
        uint32_t e = field.voxel_map[v];
        if (!is_brick(e)) continue;
        if (e >= capacity) {
            ++bad;
            continue;
        }
        out.push_back({v, e});
    }
    if (bad_brick_ids) *bad_brick_ids = bad;
    return out;
}

glm::uvec3 voxel_coords(uint32_t v) { return {v % kRes, (v / kRes) % kRes, v / (kRes * kRes)}; }

// Run fn(brick, worker, errors) over all bricks on all cores; concatenate the per-worker error samples.
template <typename Fn>
std::vector<double> gather(const std::vector<BrickRef>& bricks, Fn&& fn) {
    std::vector<std::vector<double>> per_worker(worker_count());
    parallel_for(bricks.size(), 16, [&](size_t begin, size_t end, unsigned worker) {
        for (size_t i = begin; i < end; ++i) fn(i, per_worker[worker]);
    });
    std::vector<double> all;
    for (auto& w : per_worker) all.insert(all.end(), w.begin(), w.end());
    return all;
}

// summarize(errors), then errors appended to *samples (when not NULL).
Summary summarize_into(std::vector<double>& errors, std::vector<double>* samples) {
    Summary s = summarize(errors);
    if (samples) samples->insert(samples->end(), errors.begin(), errors.end());
    return s;
}

}  // namespace

uint8_t encode_distance(float d, float voxel_size) {
    float c = std::floor(128.0f + 128.0f * d / (BX_ATLAS_RANGE_VOXELS * voxel_size));
    bool negative = std::signbit(d);
    c = negative ? std::min(std::max(c, 0.0f), 127.0f) : std::min(std::max(c, 128.0f), 255.0f);
    return uint8_t(c);
}

namespace {

// The error samples of distance.near; appended to *samples (when not NULL) after summarising.
Summary near_errors(const FieldView& field, const GroundTruth& truth, uint64_t* bad_brick_ids,
                    std::vector<double>* samples) {
    std::vector<BrickRef> bricks = allocated_bricks(field, bad_brick_ids);
    const Grid& g = field.grid;
    const float brixel = g.brixel();
    const float radius = brixel * (1.0f + 1e-3f);
    std::vector<double> errors = gather(bricks, [&](size_t i, std::vector<double>& out) {
        glm::uvec3 v = voxel_coords(bricks[i].voxel);
        for (uint32_t k = 0; k < BX_BRICK_RES; ++k)
            for (uint32_t j = 0; j < BX_BRICK_RES; ++j)
                for (uint32_t s = 0; s < BX_BRICK_RES; ++s) {
                    glm::dvec3 cell = glm::dvec3(v) + glm::dvec3(s, j, k) / double(BX_BRICK_CELLS);
                    glm::dvec3 p = g.exact_min() + cell * double(g.voxel_size);
                    double exact = truth.closest_distance_exact(p, radius);
                    if (!(exact <= brixel)) continue;
                    float stored = std::fabs(decode_distance(field.texel(bricks[i].brick, s, j, k), g.voxel_size));
                    out.push_back(std::fabs(double(stored) - exact) / double(brixel));
                }
    });
    return summarize_into(errors, samples);
}

// The error samples of distance.local; appended to *samples (when not NULL) after summarising.
Summary local_errors(const FieldView& field, const Scene& scene, uint64_t* unmatched, std::vector<double>* samples) {
    std::vector<BrickRef> bricks = allocated_bricks(field, nullptr);
    std::vector<uint32_t> voxels;
    voxels.reserve(bricks.size());
    for (const auto& b : bricks) voxels.push_back(b.voxel);
    // The independent double test, not the voxelizer's float one: the measure must not share the
    // selection it judges.
    const double grow = double(BX_GATHER_GROW_VOXELS);  // the triangles a brick gathers (brixel_shared.h)
    VoxelTriangles bins = bin_triangles_exact(scene, field.grid, voxels, grow);
    std::vector<glm::dvec3> vs = to_voxel_space_exact(scene, field.grid);
    std::vector<uint64_t> unmatched_per_worker(worker_count(), 0);
    std::vector<std::vector<double>> per_worker(worker_count());
    parallel_for(bricks.size(), 16, [&](size_t begin, size_t end, unsigned worker) {
        std::vector<double>& out = per_worker[worker];
        for (size_t i = begin; i < end; ++i) {
            glm::uvec3 v = voxel_coords(bricks[i].voxel);
            uint32_t t0 = bins.offsets[i], t1 = bins.offsets[i + 1];
            for (uint32_t k = 0; k < BX_BRICK_RES; ++k)
                for (uint32_t j = 0; j < BX_BRICK_RES; ++j)
                    for (uint32_t s = 0; s < BX_BRICK_RES; ++s) {
                        uint8_t byte = field.texel(bricks[i].brick, s, j, k);
                        if (is_saturated(byte)) continue;
                        if (t0 == t1) {
                            ++unmatched_per_worker[worker];
                            continue;
                        }
                        glm::dvec3 p = glm::dvec3(v) + glm::dvec3(s, j, k) / double(BX_BRICK_CELLS);
                        double best2 = INFINITY;
                        for (uint32_t t = t0; t < t1; ++t) {
                            uint32_t tri = bins.triangles[t];
                            best2 = std::min(best2, point_triangle_distance2(p, vs[scene.indices[3 * tri]],
                                                                             vs[scene.indices[3 * tri + 1]],
                                                                             vs[scene.indices[3 * tri + 2]]));
                        }
                        float stored_voxels = std::fabs(decode_distance(byte, 1.0f));
                        out.push_back(std::fabs(double(stored_voxels) - std::sqrt(double(best2))) *
                                      double(BX_BRICK_CELLS));
                    }
        }
    });
    std::vector<double> errors;
    uint64_t missing = 0;
    for (unsigned w = 0; w < per_worker.size(); ++w) {
        errors.insert(errors.end(), per_worker[w].begin(), per_worker[w].end());
        missing += unmatched_per_worker[w];
    }
    if (unmatched) *unmatched = missing;
    return summarize_into(errors, samples);
}

}  // namespace

Summary measure_distance_near(const FieldView& field, const GroundTruth& truth, uint64_t* bad_brick_ids) {
    return near_errors(field, truth, bad_brick_ids, nullptr);
}

Summary measure_distance_local(const FieldView& field, const Scene& scene, uint64_t* unmatched) {
    return local_errors(field, scene, unmatched, nullptr);
}

DistanceMeasures measure_distances(const FieldView& field, const Scene& scene, const GroundTruth& truth,
                                   std::vector<double>* samples_near, std::vector<double>* samples_local) {
    DistanceMeasures m;
    m.bricks = allocated_bricks(field, nullptr).size();
    m.near = near_errors(field, truth, &m.bad_brick_ids, samples_near);
    m.local = local_errors(field, scene, &m.local_unmatched, samples_local);
    return m;
}

CascadeDistances measure_cascade_distances(const std::vector<FieldView>& fields, const Scene& scene,
                                           const GroundTruth& truth) {
    CascadeDistances out;
    std::vector<double> near_all, local_all;
    for (const FieldView& f : fields) {
        out.cascades.push_back(measure_distances(f, scene, truth, &near_all, &local_all));
        const DistanceMeasures& c = out.cascades.back();
        out.total.bricks += c.bricks;
        out.total.bad_brick_ids += c.bad_brick_ids;
        out.total.local_unmatched += c.local_unmatched;
    }
    out.total.near = summarize(near_all);
    out.total.local = summarize(local_all);
    return out;
}

}  // namespace bxc
