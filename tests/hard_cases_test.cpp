// hard_cases_test.cpp - the hard cases of the bake and the tracer, each its own test, measured against
// Embree (tools/conformance) where it fits: degenerate and bad triangles, huge world coordinates, a wall
// one brixel thick, grazing rays, rays that clip an edge, rays just beyond an open border.
//
// All distances in brixels (brixel = voxel_size / 7); every tolerance is stated next to its assertion.
// Randomness is seeded (bxc::Rng). Every test asserts zero validation messages.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/measure.h"
#include "brixel_conformance/random.h"
#include "brixel_conformance/rays.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/triangle_bins.h"
#include "gpu_passes_support.h"

namespace {

std::string mesh_path(const std::string& name) {
#ifdef BRIXEL_DATA_DIR
    return std::string(BRIXEL_DATA_DIR) + "/" + name;
#else
    return "data/meshes/" + name;
#endif
}

bxc::Scene load_or_fail(const std::string& spec) {
    try {
        return bxc::load_scene(spec);
    } catch (const std::runtime_error& e) {
        ADD_FAILURE() << e.what() << " (run scripts/setup.sh to fetch the test meshes)";
        throw;
    }
}

std::vector<float> xyz_of(const bxc::Scene& s) {
    std::vector<float> out;
    for (const auto& p : s.positions) out.insert(out.end(), {p.x, p.y, p.z});
    return out;
}

// A TestContext sized for `scene` fitted as the conformance suite fits it; center_offset (world) is added
// to the fitted centre (for scenes moved by their instance transform).
bxtest::TestContextDesc desc_for(const bxc::Scene& scene, const bxc::CascadeFit& fit, glm::dvec3 center_offset = {}) {
    std::vector<uint32_t> touched = bxc::touched_voxels(scene, fit.grid);
    bxtest::TestContextDesc d;
    for (int k = 0; k < 3; ++k) d.center[k] = float(double(fit.center[k]) + center_offset[k]);
    d.voxel_size = fit.voxel_size;
    d.max_triangles = uint32_t(scene.triangle_count() + 1024);
    d.max_references = 1u << 20;
    d.max_bricks = uint32_t(2 * touched.size() + 1024);
    d.atlas_capacity = uint32_t(2 * touched.size() + 1024);
    return d;
}

struct Readback {
    std::vector<uint32_t> map;
    std::vector<uint8_t> atlas;
};
Readback read(bxtest::TestContext& b) { return {b.voxel_map(), b.atlas()}; }

// Area-weighted random surface points (double).
class SurfacePoints {
public:
    explicit SurfacePoints(const bxc::Scene& s) : s_(s) {
        double total = 0;
        for (size_t t = 0; t < s.triangle_count(); ++t) {
            glm::dvec3 a, b, c;
            corners(t, a, b, c);
            total += 0.5 * glm::length(glm::cross(b - a, c - a));
            cdf_.push_back(total);
        }
    }
    // Point and the triangle it lies on.
    glm::dvec3 sample(bxc::Rng& rng, size_t* tri = nullptr) const {
        double u = rng.uniform() * cdf_.back();
        size_t t = std::min(size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin()), cdf_.size() - 1);
        double su = std::sqrt(rng.uniform()), v = rng.uniform();
        glm::dvec3 a, b, c;
        corners(t, a, b, c);
        if (tri) *tri = t;
        double b0 = 1.0 - su, b1 = v * su;
        return b0 * a + b1 * b + (1.0 - b0 - b1) * c;
    }
    void corners(size_t t, glm::dvec3& a, glm::dvec3& b, glm::dvec3& c) const {
        a = glm::dvec3(s_.positions[s_.indices[3 * t]]);
        b = glm::dvec3(s_.positions[s_.indices[3 * t + 1]]);
        c = glm::dvec3(s_.positions[s_.indices[3 * t + 2]]);
    }

private:
    const bxc::Scene& s_;
    std::vector<double> cdf_;
};

class HardCases : public ::testing::Test {
protected:
    void TearDown() override {
        // The validation layer catches real bugs that lavapipe tolerates: none is allowed.
        EXPECT_EQ(bxtest::gpu()->validation_messages(), 0u);
    }
};

void print_rays(const char* what, const bxc::RayMeasures& r) {
    std::printf("[ %s ] %llu rays, %llu clean (%llu hits), agreement %.5f (false misses %llu, false hits %llu, far %llu), "
                "dt p50 %.4f p99 %.4f max %.4f, normal p50 %.2f deg\n",
                what, (unsigned long long)r.count, (unsigned long long)r.clean, (unsigned long long)r.clean_hits,
                r.agreement, (unsigned long long)r.false_misses, (unsigned long long)r.false_hits,
                (unsigned long long)r.far_hits, r.dt.p50, r.dt.p99, r.dt.max, r.normal_deg.p50);
}

// ---- Degenerate and bad triangles ----------------------------------------------------------------------

// proc:spheres plus zero-area triangles on its own edges: (a, a, b) with a repeated vertex, and (a, m, b)
// with m the float midpoint of the edge (collinear up to float rounding). They lie on the surface, so the
// exact unsigned distance (Embree, good triangles only) is unchanged, and so must the traced surface be.
TEST_F(HardCases, DegenerateTrianglesMixedWithAGoodMesh) {
    bxc::Scene good = bxc::make_procedural("spheres");
    bxc::Scene mixed = good;
    size_t added = 0;
    for (size_t t = 0; t < good.triangle_count(); t += 3) {
        uint32_t a = good.indices[3 * t], b = good.indices[3 * t + 1];
        mixed.indices.insert(mixed.indices.end(), {a, a, b});
        uint32_t m = uint32_t(mixed.positions.size());
        mixed.positions.push_back(0.5f * (good.positions[a] + good.positions[b]));
        mixed.indices.insert(mixed.indices.end(), {a, m, b});
        added += 2;
    }
    bxc::CascadeFit fit = bxc::fit_cascade(good, 0.0f);
    bxtest::TestContext context(desc_for(mixed, fit));
    context.add_instance(xyz_of(mixed), mixed.indices);
    bx_update_stats st{};
    ASSERT_EQ(context.bake(4, &st), 1u);
    EXPECT_EQ(st.bad_triangles, 0u) << "zero-area triangles are kept as segments, not bad";
    EXPECT_EQ(st.triangles, mixed.triangle_count());
    Readback rb = read(context);
    bxc::FieldView view = context.view(rb.map, rb.atlas);
    bxc::GroundTruth truth(good);
    uint64_t bad_ids = 0;
    bxc::Summary near = bxc::measure_distance_near(view, truth, &bad_ids);
    std::printf("[ degenerate ] %zu added, near count %zu p50 %.4f p99 %.4f max %.4f\n", added, near.count, near.p50,
                near.p99, near.max);
    EXPECT_EQ(bad_ids, 0u);
    ASSERT_GT(near.count, 0u);
    // The suite's near bounds (conformance_test.cpp): p99 <= 0.1 (R8 rounding 0.0275 plus float error),
    // max <= 0.5 brixel.
    EXPECT_LE(near.p99, 0.1);
    EXPECT_LE(near.max, 0.5);
    // The surface is that of the good mesh: the suite's rays agree with Embree on it (>= 0.995 on
    // clean rays, conformance_test.cpp), so the segments must not flip the sides the tracer sees.
    std::vector<bx_ray> rays = bxc::make_rays(good, truth, view.grid, 4000, 7);
    std::vector<bxc::RayTruth> rt = bxc::classify_rays(truth, rays, view.grid);
    bxc::RayMeasures rm = bxc::measure_rays(rays, rt, context.trace(rays), view.grid);
    print_rays("degenerate", rm);
    EXPECT_GE(rm.agreement, 0.995);
}

// The good bake the bad-triangle tests compare with: proc:spheres, same triangle ids.
struct GoodSpheres {
    bxc::Scene scene;
    bxc::CascadeFit fit;
};
GoodSpheres good_spheres() {
    GoodSpheres g{bxc::make_procedural("spheres"), {}};
    g.fit = bxc::fit_cascade(g.scene, 0.0f);
    return g;
}

// Per voxel the same classification and the same 512 bytes (atlas placement may differ).
void expect_same_field(const Readback& a, const bxc::FieldView& va, const Readback& b, const bxc::FieldView& vb) {
    size_t diff = 0, bricks = 0;
    uint32_t first = UINT32_MAX;
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v) {
        bool ba = bxc::is_brick(a.map[v]), bb = bxc::is_brick(b.map[v]);
        bool same = ba == bb && (ba || a.map[v] == b.map[v]);
        if (same && ba) {
            ++bricks;
            for (uint32_t k = 0; k < 8 && same; ++k)
                for (uint32_t j = 0; j < 8 && same; ++j)
                    for (uint32_t i = 0; i < 8 && same; ++i) same = va.texel(a.map[v], i, j, k) == vb.texel(b.map[v], i, j, k);
        }
        if (!same && !diff++) first = v;
    }
    EXPECT_GT(bricks, 0u);
    EXPECT_EQ(diff, 0u) << "voxels that differ from the bake without bad triangles, first " << first;
}

// Out-of-range indices: those triangles are skipped and counted exactly; the rest bakes as if they were not
// there (appended after the good triangles, so the good ones keep their ids: bit-identical content).
// proc:huge-triangles: a sphere and a box with a ground quad and two single triangles 100x the object's
// extent, each crossing the whole cascade (64^3 candidate voxels per triangle). Every voxel a triangle
// touches gathers it: the references of the bake are the (triangle, voxel) pairs of the independent double
// test (bxc::triangle_box_overlap_exact, on the voxel boxes grown by BX_GATHER_GROW_VOXELS), up to the
// voxels where a triangle passes within float rounding of a grown box's face.
TEST_F(HardCases, TrianglesAcrossTheWholeCascadeReachEveryVoxelTheyTouch) {
    const bxc::Scene s = bxc::load_scene("proc:huge-triangles");
    const bxc::CascadeFit fit = bxc::fit_cascade(s, 0);
    bxtest::TestContextDesc d = desc_for(s, fit);
    d.max_references = 1u << 21;
    bxtest::TestContext ctx(d);
    ctx.add_instance(xyz_of(s), s.indices);
    bx_update_stats st{};
    ASSERT_EQ(ctx.bake(4, &st), 1u) << "one update, so its stats count every reference";
    std::vector<uint32_t> all(BX_CASCADE_VOXELS);
    for (uint32_t v = 0; v < BX_CASCADE_VOXELS; ++v) all[v] = v;
    const bxc::VoxelTriangles bins =
        bxc::bin_triangles_exact(s, bxc::grid_from_info(ctx.info()), all, double(BX_GATHER_GROW_VOXELS));
    const double exact = double(bins.triangles.size());
    std::printf("[ huge-triangles ] references %u, exact %.0f\n", st.references, exact);
    EXPECT_GT(exact, 20000.0);
    // 0.1%: the voxels whose grown box a triangle passes within a float step of (they may go either way).
    EXPECT_NEAR(double(st.references), exact, 1e-3 * exact);
}

TEST_F(HardCases, OutOfRangeIndicesAreSkippedAndCounted) {
    GoodSpheres g = good_spheres();
    uint32_t n = uint32_t(g.scene.positions.size());
    std::vector<uint32_t> idx = g.scene.indices;
    const uint32_t bad[][3] = {{n, 0, 1}, {0, n + 5, 1}, {0, 1, 0xFFFFFFFFu}, {n, n, n}, {2, 3, 2 * n}};
    for (const auto& t : bad) idx.insert(idx.end(), {t[0], t[1], t[2]});
    bxtest::TestContext ref(desc_for(g.scene, g.fit)), context(desc_for(g.scene, g.fit));
    ref.add_instance(xyz_of(g.scene), g.scene.indices);
    context.add_instance(xyz_of(g.scene), idx);
    bx_update_stats sr{}, sb{};
    ASSERT_EQ(ref.bake(4, &sr), 1u);
    ASSERT_EQ(context.bake(4, &sb), 1u);
    EXPECT_EQ(sb.bad_triangles, 5u);
    EXPECT_EQ(sr.bad_triangles, 0u);
    EXPECT_EQ(sb.references, sr.references);
    EXPECT_EQ(sb.bricks_in_use, sr.bricks_in_use);
    Readback a = read(context), b = read(ref);
    expect_same_field(a, context.view(a.map, a.atlas), b, ref.view(b.map, b.atlas));
}

// A NaN (and an Inf) vertex: the triangles using it are skipped and counted; the rest bakes unchanged.
TEST_F(HardCases, NonFiniteVerticesAreSkippedAndCounted) {
    GoodSpheres g = good_spheres();
    std::vector<float> xyz = xyz_of(g.scene);
    uint32_t nan_v = uint32_t(xyz.size() / 3), inf_v = nan_v + 1;
    xyz.insert(xyz.end(), {std::nanf(""), 0.0f, 0.0f, 0.0f, INFINITY, 0.0f});
    std::vector<uint32_t> idx = g.scene.indices;
    idx.insert(idx.end(), {nan_v, 0, 1, 2, nan_v, 3, 4, 5, inf_v});
    bxtest::TestContext ref(desc_for(g.scene, g.fit)), context(desc_for(g.scene, g.fit));
    ref.add_instance(xyz_of(g.scene), g.scene.indices);
    context.add_instance(xyz, idx);
    bx_update_stats sr{}, sb{};
    ASSERT_EQ(ref.bake(4, &sr), 1u);
    ASSERT_EQ(context.bake(4, &sb), 1u);
    EXPECT_EQ(sb.bad_triangles, 3u);
    EXPECT_EQ(sb.bricks_in_use, sr.bricks_in_use);
    Readback a = read(context), b = read(ref);
    expect_same_field(a, context.view(a.map, a.atlas), b, ref.view(b.map, b.atlas));
}

// A triangle with an edge of 2^64 voxels or more (here 2e19), which the triangle buffer's format cannot
// hold (bx_triangle.hlsli) and no field sample could resolve: skipped and counted as bad, in an instance
// of its own (its box spans every cascade); the spheres beside it bake unchanged.
TEST_F(HardCases, TrianglesTooLongForTheFormatAreSkippedAndCounted) {
    GoodSpheres g = good_spheres();
    const float far = 1.0e19f * g.fit.voxel_size;
    const std::vector<float> huge = {-far, 0.0f, 0.0f, far, 0.0f, 0.0f, 0.0f, far, 1.0f};
    bxtest::TestContext ref(desc_for(g.scene, g.fit)), context(desc_for(g.scene, g.fit));
    ref.add_instance(xyz_of(g.scene), g.scene.indices);
    context.add_instance(xyz_of(g.scene), g.scene.indices);
    context.add_instance(huge, {0, 1, 2});
    bx_update_stats sr{}, sb{};
    ASSERT_EQ(ref.bake(4, &sr), 1u);
    ASSERT_EQ(context.bake(4, &sb), 1u);
    EXPECT_EQ(sb.bad_triangles, 1u);
    EXPECT_EQ(sb.references, sr.references);
    EXPECT_EQ(sb.bricks_in_use, sr.bricks_in_use);
    Readback a = read(context), b = read(ref);
    expect_same_field(a, context.view(a.map, a.atlas), b, ref.view(b.map, b.atlas));
}

// ---- Huge coordinates ----------------------------------------------------------------------------------

// Rays for a scene moved by `offset` (world): origins on a sphere around the scene, rounded to world floats
// (at 3e5 floats are 1/32 apart, more than a brixel), aimed at area-weighted surface points (half) or at
// uniform points of the cascade (half), clipped to the cascade, starting >= 2 brixels from the surface.
// local[i] is world[i] minus the offset, exact in float (a world float near the offset minus an integer
// offset has few significant bits), so Embree answers in the untranslated frame about the same ray.
void offset_rays(const bxc::Scene& scene, const bxc::GroundTruth& truth, const bxc::Grid& local_grid,
                 glm::dvec3 offset, uint32_t count, uint64_t seed, std::vector<bx_ray>& world,
                 std::vector<bx_ray>& local) {
    bxc::Aabb box = bxc::scene_bounds(scene);
    glm::dvec3 center = 0.5 * (glm::dvec3(box.min) + glm::dvec3(box.max));
    double radius = glm::length(glm::dvec3(box.max) - glm::dvec3(box.min));
    SurfacePoints surface(scene);
    bxc::Rng rng(seed);
    glm::vec3 lo = local_grid.grid_min, hi = local_grid.grid_max();
    const float clearance = 2.0f * local_grid.brixel();
    for (uint32_t i = 0; i < count; ++i) {
        for (int attempt = 0; attempt < 10000; ++attempt) {
            glm::vec3 ow(offset + center + radius * rng.unit_vector());
            glm::vec3 ol(glm::dvec3(ow) - offset);
            ASSERT_EQ(double(ol.x), double(ow.x) - offset.x) << "local origin not exact";
            glm::dvec3 target = (i % 2 == 0) ? surface.sample(rng) : rng.in_box(glm::dvec3(lo), glm::dvec3(hi));
            glm::dvec3 dd = target - glm::dvec3(ol);
            if (!(glm::length(dd) > 0)) continue;
            glm::vec3 d(dd / glm::length(dd));
            float t0, t1;
            if (!bxc::clip_to_box(ol, d, lo, hi, t0, t1)) continue;
            if (truth.closest_distance(ol + t0 * d, clearance) < clearance) continue;
            bx_ray r;
            r.origin = {ol.x, ol.y, ol.z};
            r.t_min = t0;
            r.direction = {d.x, d.y, d.z};
            r.t_max = t1;
            local.push_back(r);
            r.origin = {ow.x, ow.y, ow.z};
            world.push_back(r);
            break;
        }
    }
}

struct OffsetResult {
    bxc::DistanceMeasures dist;
    bxc::RayMeasures rays;
    bx_update_stats stats{};
};

// Bake `scene` moved by `offset` through the instance transform (vertex buffer unchanged), the cascade
// centred on the moved scene; measure in the untranslated frame (grid_min - offset, exact in float).
OffsetResult bake_offset(const bxc::Scene& scene, const bxc::GroundTruth& truth, glm::dvec3 offset) {
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    bxtest::TestContext context(desc_for(scene, fit, offset));
    const double transform[12] = {1, 0, 0, offset.x, 0, 1, 0, offset.y, 0, 0, 1, offset.z};
    context.add_instance(xyz_of(scene), scene.indices, transform);
    OffsetResult out;
    EXPECT_EQ(context.bake(4, &out.stats), 1u);
    Readback rb = read(context);
    bxc::FieldView view = context.view(rb.map, rb.atlas);
    bxc::Grid local = view.grid;
    // The exact placement is frame_min + grid_origin * voxel_size (bx_cascade_info); grid_min is its float
    // rounding, which at 3e5 world units is coarser than a brixel.
    bx_cascade_info info = context.info();
    const glm::dvec3 world_min = bxc::grid_from_info(info).exact_min();
    for (int k = 0; k < 3; ++k) {
        double exact = world_min[k] - offset[k];
        local.grid_min[k] = float(exact);
        local.grid_min_exact[k] = exact;
        // float rounding of a small number: far below a brixel (voxel_size / 7)
        EXPECT_LT(std::fabs(double(local.grid_min[k]) - exact), 1e-5 * double(info.voxel_size)) << "grid_min - offset";
    }
    local.has_exact_min = true;
    view.grid = local;
    out.dist = bxc::measure_distances(view, scene, truth);
    std::vector<bx_ray> world, local_rays;
    offset_rays(scene, truth, local, offset, 4000, 11, world, local_rays);
    std::vector<bxc::RayTruth> rt = bxc::classify_rays(truth, local_rays, local);
    out.rays = bxc::measure_rays(local_rays, rt, context.trace(world), local);
    return out;
}

// The bunny at world offset (1e5, -2e5, 3e5): the transform pass composes object -> world -> voxel in double,
// so the field must be as good as at the origin. Measured in the untranslated frame (Embree on the
// untranslated bunny; the grid and the ray origins shifted back by the offset in double, exactly).
TEST_F(HardCases, HugeCoordinatesBunnyMatchesUntranslated) {
    bxc::Scene scene = load_or_fail(mesh_path("bunny.obj"));
    bxc::GroundTruth truth(scene);
    OffsetResult base = bake_offset(scene, truth, glm::dvec3(0.0));
    OffsetResult huge = bake_offset(scene, truth, glm::dvec3(1e5, -2e5, 3e5));
    for (const auto* r : {&base, &huge}) {
        const char* name = r == &base ? "bunny at origin" : "bunny at (1e5,-2e5,3e5)";
        std::printf("[ %s ] bricks %u, near p99 %.4f max %.4f, local p99 %.4f max %.4f\n", name, r->stats.bricks_in_use,
                    r->dist.near.p99, r->dist.near.max, r->dist.local.p99, r->dist.local.max);
        print_rays(name, r->rays);
    }
    ASSERT_GT(huge.dist.near.count, 0u);
    EXPECT_EQ(huge.dist.bad_brick_ids, 0u);
    // The suite's bounds (see conformance_test.cpp for the reasons): near p99 <= 0.1, max <= 0.5 brixel;
    // agreement >= 0.995; dt p50 <= 0.25, p99 <= 1.0 brixel; normal p50 <= 10 degrees.
    EXPECT_LE(huge.dist.near.p99, 0.1);
    EXPECT_LE(huge.dist.near.max, 0.5);
    EXPECT_GE(huge.rays.agreement, 0.995);
    EXPECT_LE(huge.rays.dt.p50, 0.25);
    EXPECT_LE(huge.rays.dt.p99, 1.0);
    EXPECT_LE(huge.rays.normal_deg.p50, 10.0);
    // distance.local (the emit passes) is held to the suite's bounds by conformance_test; here: the offset must not
    // make it worse than at the origin by more than 0.05 brixel (a different sub-voxel placement of the grid
    // changes the samples a little, float error at 3e5 would change them by brixels).
    EXPECT_LE(huge.dist.local.p99, base.dist.local.p99 + 0.05);
    EXPECT_LE(huge.dist.local.max, std::max(1.5, base.dist.local.max + 0.05));
    // The bake at the origin, for comparison (the same bounds).
    EXPECT_LE(base.dist.near.p99, 0.1);
    EXPECT_GE(base.rays.agreement, 0.995);
}

// ---- Split builds --------------------------------------------------------------------------------------

// A bake split over updates (max_triangles_per_update below the scene's triangles; brixel.h) gives the
// field of one build that held every triangle: every cascade's voxels classified alike and every brick's
// 512 samples bit for bit, on a scanned mesh, on the room (walls on voxel faces, each wall a few big
// triangles) and on triangles across the whole cascade (the walk's limit: counted wherever they reach),
// with three nested cascades.
TEST_F(HardCases, ASplitBakeGivesTheFieldOfOneBuild) {
    for (const char* spec : {"bunny", "proc:room", "proc:huge-triangles"}) {
        SCOPED_TRACE(spec);
        bxc::Scene scene = std::string(spec) == "bunny" ? load_or_fail(mesh_path("bunny.obj")) : bxc::load_scene(spec);
        std::vector<bxc::CascadeFit> fits = bxc::fit_cascades(scene, 0.0f, 3);
        bxc::GpuField whole(bxtest::gpu()->host(), scene, fits);
        bxc::BakeOptions options;
        options.max_triangles_per_update = std::max<uint32_t>(uint32_t(scene.triangle_count() / 5), 64);
        bxc::GpuField split(bxtest::gpu()->host(), scene, fits, options);
        const bxc::BakeReadback& a = whole.readback();
        const bxc::BakeReadback& b = split.readback();
        EXPECT_EQ(a.updates, 1u);
        EXPECT_GT(b.updates, 2u) << "a fifth of the triangles per build";
        EXPECT_EQ(b.last_stats.triangles_deferred, 0u);
        EXPECT_EQ(b.last_stats.bricks_in_use, a.last_stats.bricks_in_use);
        EXPECT_LT(b.gpu_memory.triangles, a.gpu_memory.triangles);
        ASSERT_EQ(a.cascade_count(), 3u);
        for (uint32_t c = 0; c < 3; ++c) {
            SCOPED_TRACE("cascade " + std::to_string(c));
            auto map_of = [c](const bxc::BakeReadback& r) {
                auto first = r.voxel_map.begin() + std::ptrdiff_t(c) * BX_CASCADE_VOXELS;
                return std::vector<uint32_t>(first, first + BX_CASCADE_VOXELS);
            };
            bxtest::expect_same_content(map_of(a), a.view(c), map_of(b), b.view(c), false);
        }
    }
}

// The conformance bake sizes the atlas from the CPU estimate; proc:room's walls lie on voxel faces and get
// bricks on both sides in the GPU's frame (about 1.4x the estimate), so the first atlas fills. The bake
// must start again with a larger one and finish: every voxel built, no allocation failure, every brick of
// the voxel map in use.
TEST_F(HardCases, ABakeWhoseAtlasFillsStartsAgainAndFinishes) {
    bxc::Scene scene = bxc::make_procedural("room");
    bxc::GpuField field(bxtest::gpu()->host(), scene, bxc::fit_cascade(scene, 0.0f));
    const bxc::BakeReadback& r = field.readback();
    // One new start: the full update counted every voxel it could not give a brick, and the next atlas
    // holds them.
    EXPECT_EQ(r.atlas_rebakes, 1u);
    EXPECT_GE(r.first_atlas_bricks, r.estimated_bricks) << "the first atlas holds the estimate";
    EXPECT_GT(r.last_stats.bricks_in_use, r.first_atlas_bricks) << "more bricks than the first atlas held";
    EXPECT_EQ(r.last_stats.allocation_failures, 0u);
    uint32_t bricks = 0, unbuilt = 0;
    for (uint32_t entry : r.voxel_map) {
        unbuilt += entry == BX_VOXEL_UNBUILT ? 1u : 0u;
        bricks += entry < BX_INVALID_BRICK ? 1u : 0u;
    }
    EXPECT_EQ(unbuilt, 0u);
    EXPECT_EQ(bricks, r.last_stats.bricks_in_use);
}

// ---- Thin features -------------------------------------------------------------------------------------

// proc:wall, a closed slab exactly one brixel thick: rays from either side must find it.
TEST_F(HardCases, ThinWallHitFromBothSides) {
    bxc::Scene scene = bxc::make_procedural("wall");
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    bxc::GroundTruth truth(scene);
    bxc::GpuField field(bxtest::gpu()->host(), scene, fit);
    bxc::Grid grid = field.readback().grid();
    const float half = 0.5f * 0.1f / 7.0f;  // the wall's half thickness (world)
    for (int side : {+1, -1}) {
        bxc::Rng rng(side > 0 ? 21 : 22);
        std::vector<bx_ray> rays;
        while (rays.size() < 3000) {
            glm::dvec3 o(side * rng.uniform(0.5, 2.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5));
            glm::dvec3 target(side * half, rng.uniform(-1.8, 1.8), rng.uniform(-1.8, 1.8));
            glm::vec3 d(glm::normalize(target - o)), of(o);
            float t0, t1;
            if (!bxc::clip_to_box(of, d, grid.grid_min, grid.grid_max(), t0, t1)) continue;
            if (truth.closest_distance(of + t0 * d, 2.0f * grid.brixel()) < 2.0f * grid.brixel()) continue;
            rays.push_back({{of.x, of.y, of.z}, t0, {d.x, d.y, d.z}, t1});
        }
        std::vector<bxc::RayTruth> rt = bxc::classify_rays(truth, rays, grid);
        bxc::RayMeasures m = bxc::measure_rays(rays, rt, field.trace(rays, nullptr), grid);
        print_rays(side > 0 ? "wall from +x" : "wall from -x", m);
        ASSERT_GT(m.clean_hits, 2000u);
        // The suite's agreement bound on clean rays (a hit within 2 brixels of Embree's, or both miss): the
        // wall is one brixel thick, so every sample row across it sees both faces' signs.
        EXPECT_GE(m.agreement, 0.995);
    }
}

// ---- Grazing rays --------------------------------------------------------------------------------------

struct GrazingReport {
    size_t rays = 0, embree_hits = 0, field_hits = 0, both = 0, agree = 0, false_far = 0;
    double worst_surface = 0;  // brixels: largest distance of a field hit point to the surface
    std::vector<double> dt;    // brixels, rays both hit
};

// Compare field hits of grazing rays with Embree; every field hit point is measured against the exact
// distance to the surface (Embree closest point).
GrazingReport grazing(const bxc::GroundTruth& truth, const std::vector<bx_ray>& rays, const std::vector<bx_hit>& hits,
                      const bxc::Grid& grid, double far_brixels) {
    GrazingReport r;
    const float b = grid.brixel();
    for (size_t i = 0; i < rays.size(); ++i) {
        glm::vec3 o(rays[i].origin.x, rays[i].origin.y, rays[i].origin.z);
        glm::vec3 d(rays[i].direction.x, rays[i].direction.y, rays[i].direction.z);
        bxc::GroundTruthHit e = truth.intersect(o, d, rays[i].t_min, rays[i].t_max);
        bool fh = hits[i].t >= 0.0f && std::isfinite(hits[i].t);
        ++r.rays;
        r.embree_hits += e.hit() ? 1 : 0;
        r.field_hits += fh ? 1 : 0;
        if (fh) {
            float dist = truth.closest_distance(o + hits[i].t * d, 10.0f * b);
            double s = std::isfinite(dist) ? dist / b : 10.0;
            r.worst_surface = std::max(r.worst_surface, s);
            if (s > far_brixels) ++r.false_far;
        }
        if (fh && e.hit()) {
            ++r.both;
            double dt = std::fabs(double(hits[i].t) - double(e.t)) / b;
            r.dt.push_back(dt);
            if (dt <= 2.0) ++r.agree;
        } else if (!fh && !e.hit()) {
            ++r.agree;
        }
    }
    return r;
}

void print_grazing(const char* what, GrazingReport& r) {
    bxc::Summary s = bxc::summarize(r.dt);
    std::printf("[ %s ] %zu rays: Embree hits %zu, field hits %zu, both %zu, agreement %.4f, dt p50 %.3f p99 %.3f "
                "max %.3f brixels, worst hit-to-surface %.3f brixels\n",
                what, r.rays, r.embree_hits, r.field_hits, r.both, double(r.agree) / double(r.rays), s.p50, s.p99,
                s.max, r.worst_surface);
}

// Grazing rays, |cos(dir, normal)| in [0.02, 0.1] (not clean in the sense of rays.h): the field may miss them
// or hit a little along the ray from Embree's point (a normal error e moves the hit by e / cos along the
// ray), but it must never report a hit where there is no surface. Bound: every field hit point lies
// within 2 brixels of the surface. Reason: a hit is a zero crossing inside a brixel cell (diagonal
// sqrt(3) = 1.73 brixel) whose corners bracket the surface (mixed signs, gradient <= 1.6), and the
// samples are exact distances to within 0.03 brixel; 2 brixels is that diagonal plus margin.
TEST_F(HardCases, GrazingRaysOnALargeQuad) {
    bxc::Scene scene;
    scene.name = "grazing quad";
    const float z = 0.0123f;  // inside a voxel (voxel 0.1)
    scene.positions = {{-2, -2, z}, {2, -2, z}, {2, 2, z}, {-2, 2, z}};
    scene.indices = {0, 1, 2, 0, 2, 3};
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.1f);
    bxc::GroundTruth truth(scene);
    bxc::GpuField field(bxtest::gpu()->host(), scene, fit);
    bxc::Grid grid = field.readback().grid();
    bxc::Rng rng(31);
    std::vector<bx_ray> rays;
    while (rays.size() < 4000) {
        double c = rng.uniform(0.02, 0.1), phi = rng.uniform(0, 2 * 3.14159265358979);
        double up = rays.size() % 2 ? 1.0 : -1.0;  // from above and from below
        glm::dvec3 target(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), z);
        glm::dvec3 d = glm::dvec3(std::sqrt(1 - c * c) * std::cos(phi), std::sqrt(1 - c * c) * std::sin(phi), -up * c);
        glm::dvec3 o = target - 4.0 * d;
        glm::vec3 of(o), df(d);
        float t0, t1;
        if (!bxc::clip_to_box(of, df, grid.grid_min, grid.grid_max(), t0, t1)) continue;
        if (truth.closest_distance(of + t0 * df, 2.0f * grid.brixel()) < 2.0f * grid.brixel()) continue;
        rays.push_back({{of.x, of.y, of.z}, t0, {df.x, df.y, df.z}, t1});
    }
    GrazingReport r = grazing(truth, rays, field.trace(rays, nullptr), grid, 2.0);
    print_grazing("grazing quad", r);
    ASSERT_GT(r.field_hits, 0u);
    EXPECT_EQ(r.false_far, 0u) << "field hits more than 2 brixels from any surface (worst " << r.worst_surface << ")";
}

TEST_F(HardCases, GrazingRaysOnTheBunny) {
    bxc::Scene scene = load_or_fail(mesh_path("bunny.obj"));
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    bxc::GroundTruth truth(scene);
    bxc::GpuField field(bxtest::gpu()->host(), scene, fit);
    bxc::Grid grid = field.readback().grid();
    SurfacePoints surface(scene);
    bxc::Aabb box = bxc::scene_bounds(scene);
    double reach = glm::length(glm::dvec3(box.max) - glm::dvec3(box.min));
    bxc::Rng rng(41);
    std::vector<bx_ray> rays;
    while (rays.size() < 4000) {
        size_t tri = 0;
        glm::dvec3 p = surface.sample(rng, &tri), a, b, c;
        surface.corners(tri, a, b, c);
        glm::dvec3 n = glm::cross(b - a, c - a);
        if (!(glm::length(n) > 0)) continue;
        n = glm::normalize(n);
        glm::dvec3 t = glm::normalize(glm::cross(n, std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
        glm::dvec3 bt = glm::cross(n, t);
        double cs = rng.uniform(0.02, 0.1), phi = rng.uniform(0, 2 * 3.14159265358979);
        glm::dvec3 d = -cs * n + std::sqrt(1 - cs * cs) * (std::cos(phi) * t + std::sin(phi) * bt);
        glm::dvec3 o = p - reach * d;
        glm::vec3 of(o), df(d);
        float t0, t1;
        if (!bxc::clip_to_box(of, df, grid.grid_min, grid.grid_max(), t0, t1)) continue;
        if (truth.closest_distance(of + t0 * df, 2.0f * grid.brixel()) < 2.0f * grid.brixel()) continue;
        rays.push_back({{of.x, of.y, of.z}, t0, {df.x, df.y, df.z}, t1});
    }
    GrazingReport r = grazing(truth, rays, field.trace(rays, nullptr), grid, 2.0);
    print_grazing("grazing bunny", r);
    ASSERT_GT(r.field_hits, 0u);
    EXPECT_EQ(r.false_far, 0u) << "field hits more than 2 brixels from any surface (worst " << r.worst_surface << ")";
}

// ---- Rays that clip an edge -----------------------------------------------------------------------------

// A ray across the edge where faces of outward normals n1 and n2 meet (edge point p, direction e = the
// edge's), at right angles to it up to a tilt along it, passing `offset` (world) from it along the outward
// bisector; negative: through the solid, in and out within |offset| / (tan(half the angle between the
// normals) |cos|) of the bisector plane, cos between the ray and n1 - n2 normalised. t_entry (world) is
// where it enters the solid.
struct EdgeRay {
    bx_ray ray;
    double t_entry;
};
EdgeRay edge_ray(glm::dvec3 p, glm::dvec3 e, glm::dvec3 n1, glm::dvec3 n2, double offset, double tilt, bool forward,
                 double lead) {
    glm::dvec3 b = glm::normalize(n1 + n2), across = glm::normalize(n1 - n2);
    glm::dvec3 d = glm::normalize((forward ? 1.0 : -1.0) * across + tilt * e);
    glm::dvec3 q = p + offset * b, o = q - lead * d;
    double half_angle = 0.5 * std::acos(glm::clamp(glm::dot(n1, n2), -1.0, 1.0));
    glm::vec3 of(o), df(d);
    return {{{of.x, of.y, of.z}, 0.0f, {df.x, df.y, df.z}, float(2.0 * lead)},
            lead + offset / (std::tan(half_angle) * std::fabs(glm::dot(d, across)))};
}

// A closed prism of 12 sides (faces 30 degrees apart, so a ray crossing one of its side edges sees the
// gradient of |d| turn by 30 degrees only, too little for the unsigned hit), turned off the grid, and rays
// that clip its side edges: in and out of the solid within a brixel and a half. The trilinear field rounds
// such an edge off, so many of these rays cross no zero of it (docs/tracing.md, "Rays that clip an
// edge").
TEST_F(HardCases, RaysThatClipAnEdgeHitIt) {
    glm::dvec3 axis = glm::normalize(glm::dvec3(0.21, 1.0, 0.13));
    glm::dvec3 u = glm::normalize(glm::cross(axis, glm::dvec3(0.37, 0.0, 1.0))), v = glm::cross(axis, u);
    const int sides = 12;
    const double apothem = 1.0, half_length = 1.2, pi = 3.14159265358979323846;
    auto normal = [&](int k) {
        double a = 2.0 * pi * (k % sides) / sides;
        return std::cos(a) * u + std::sin(a) * v;
    };
    auto corner = [&](int k, double h) {  // between side faces k and k + 1, at height h along the axis
        double a = 2.0 * pi * (k + 0.5) / sides;
        return apothem / std::cos(pi / sides) * (std::cos(a) * u + std::sin(a) * v) + h * axis;
    };
    bxc::Scene scene;
    scene.name = "turned 12-sided prism";
    for (int k = 0; k < sides; ++k)
        for (double h : {-half_length, half_length}) scene.positions.push_back(glm::vec3(corner(k, h)));
    scene.positions.push_back(glm::vec3(-half_length * axis));
    scene.positions.push_back(glm::vec3(half_length * axis));
    const uint32_t bottom = 2 * sides, top = 2 * sides + 1;
    for (uint32_t k = 0; k < uint32_t(sides); ++k) {
        uint32_t k1 = (k + 1) % sides;
        // Corner k - 1 | k bounds face k; (u, v, axis) is right-handed, so this order faces outward.
        uint32_t a0 = 2 * ((k + sides - 1) % sides), a1 = a0 + 1, b0 = 2 * k, b1 = b0 + 1;
        scene.indices.insert(scene.indices.end(), {a0, b0, b1, a0, b1, a1});
        scene.indices.insert(scene.indices.end(), {bottom, 2 * k1, 2 * k, top, 2 * k + 1, 2 * k1 + 1});
    }
    ASSERT_TRUE(bxc::closed_consistent(scene));
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    bxc::GroundTruth truth(scene);
    bxc::GpuField field(bxtest::gpu()->host(), scene, fit);
    const double brixel = field.readback().grid().brixel();
    bxc::Rng rng(51);
    // Rays through the solid (inside: lo..hi brixels of the ray inside it on each side of the bisector
    // plane) or passing outside the edge (lo..hi brixels from it), tilted by up to 30 degrees along it.
    auto rays_at = [&](double lo, double hi, bool inside, std::vector<double>* t_entry) {
        std::vector<bx_ray> rays;
        for (int k = 0; k < sides; ++k)
            for (int i = 0; i < 50; ++i) {
                glm::dvec3 p = corner(k, rng.uniform(-0.8, 0.8) * half_length);
                double tilt = rng.uniform(-0.58, 0.58), value = rng.uniform(lo, hi) * brixel;
                double offset = inside ? -value * std::tan(pi / sides) / std::sqrt(1.0 + tilt * tilt) : value;
                EdgeRay r = edge_ray(p, axis, normal(k), normal(k + 1), offset, tilt, i % 2 == 0, 20.0 * brixel);
                rays.push_back(r.ray);
                if (t_entry) t_entry->push_back(r.t_entry);
            }
        return rays;
    };

    // In and out of the solid over 0.5-1.5 brixels of the ray (at most 0.1 brixel below the faces), at 15
    // degrees or more to each face.
    std::vector<double> t_entry;
    std::vector<bx_ray> in = rays_at(0.25, 0.75, true, &t_entry);
    std::vector<bx_hit> hits = field.trace(in, nullptr);
    size_t missed = 0, far = 0;
    double worst = 0;
    for (size_t i = 0; i < in.size(); ++i) {
        const bx_ray& r = in[i];
        bxc::GroundTruthHit e = truth.intersect({r.origin.x, r.origin.y, r.origin.z},
                                                {r.direction.x, r.direction.y, r.direction.z}, r.t_min, r.t_max);
        ASSERT_TRUE(e.hit() && std::fabs(e.t_exact - t_entry[i]) < 1e-3 * brixel) << "ray " << i << " misbuilt";
        if (!(hits[i].t >= 0.0f)) {
            ++missed;
            continue;
        }
        double dt = std::fabs(double(hits[i].t) - e.t_exact) / brixel;
        worst = std::max(worst, dt);
        far += dt > 2.0 ? 1 : 0;
    }
    std::printf("[ clip ] %zu rays through the solid beside an edge: %zu missed, %zu hit more than 2 brixels off "
                "(worst dt %.3f)\n", in.size(), missed, far, worst);
    // A hit within 2 brixels of Embree's (the suite's agreement) on all but one in 20. The field rounds a
    // 30-degree edge off by up to about 0.13 brixel, more than the band and the depth of the shallowest
    // of these rays, so some still pass: 11 of the 600 (seed 51), and 110 before contacts. Shorter chords
    // are missed more often (docs/tracing.md, "Known limits").
    EXPECT_LE(missed + far, in.size() / 20);

    // 1-1.5 brixels outside the edge: no contact (the band is 0.04 brixel) and no unsigned hit.
    std::vector<bx_ray> out = rays_at(1.0, 1.5, false, nullptr);
    hits = field.trace(out, nullptr);
    size_t false_hits = 0;
    for (const bx_hit& h : hits) false_hits += h.t >= 0.0f ? 1 : 0;
    std::printf("[ clip ] %zu rays 1-1.5 brixels outside an edge: %zu hit\n", out.size(), false_hits);
    EXPECT_EQ(false_hits, 0u);
}

// ---- Open mesh -----------------------------------------------------------------------------------------

// The teapot's open borders (edges used by one triangle): short rays crossing the plane of a border
// triangle 2..3 brixels beyond the border, with no other surface within 1.9 brixels of the ray, must not
// hit: beyond an open border the nearest triangle is the border edge, whose side flips across the plane
// with a gradient far above 1 (the tracer rejects cells steeper than 1.6; docs/tracing.md allows the
// surface to extend ~0.8 brixel past the border, not 2).
TEST_F(HardCases, NoHitsBeyondTheTeapotsOpenBorder) {
    bxc::Scene scene = load_or_fail(mesh_path("teapot.obj"));
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    bxc::GroundTruth truth(scene);
    bxc::GpuField field(bxtest::gpu()->host(), scene, fit);
    bxc::Grid grid = field.readback().grid();
    const double b = grid.brixel();
    std::map<std::pair<uint32_t, uint32_t>, std::vector<size_t>> edges;
    for (size_t t = 0; t < scene.triangle_count(); ++t)
        for (int e = 0; e < 3; ++e) {
            uint32_t i = scene.indices[3 * t + e], j = scene.indices[3 * t + (e + 1) % 3];
            edges[{std::min(i, j), std::max(i, j)}].push_back(t);
        }
    bxc::Rng rng(51);
    std::vector<bx_ray> rays;
    size_t border_edges = 0;
    for (const auto& kv : edges) {
        if (kv.second.size() != 1) continue;
        ++border_edges;
        size_t t = kv.second[0];
        glm::dvec3 a(scene.positions[kv.first.first]), bb(scene.positions[kv.first.second]), c(0.0);
        for (int k = 0; k < 3; ++k) {
            uint32_t v = scene.indices[3 * t + k];
            if (v != kv.first.first && v != kv.first.second) c = glm::dvec3(scene.positions[v]);
        }
        glm::dvec3 n = glm::cross(bb - a, c - a);
        if (!(glm::length(n) > 0)) continue;
        n = glm::normalize(n);
        glm::dvec3 e = glm::normalize(bb - a);
        glm::dvec3 out = glm::cross(e, n);
        if (glm::dot(out, c - a) > 0) out = -out;  // away from the triangle
        for (double u : {0.2, 0.5, 0.8}) {
            double s = rng.uniform(2.0, 3.0) * b;
            glm::dvec3 q = a + u * (bb - a) + s * out;
            double tilt = rng.uniform(-0.5, 0.5);  // radians, along the edge: the distance to the border stays s
            glm::dvec3 d = glm::normalize(-std::cos(tilt) * n + std::sin(tilt) * e);
            if (rng.uniform() < 0.5) d = -d;       // both sides of the plane
            glm::dvec3 o = q - 1.5 * b * d;
            glm::vec3 of(o), df(d);
            float limit = float(1.9 * b);
            if (truth.segment_closest_approach(of, of + float(3.0 * b) * df, limit) < limit) continue;
            rays.push_back({{of.x, of.y, of.z}, 0.0f, {df.x, df.y, df.z}, float(3.0 * b)});
        }
    }
    std::vector<bx_hit> hits = field.trace(rays, nullptr);
    size_t false_hits = 0;
    std::string first;
    for (size_t i = 0; i < rays.size(); ++i)
        if (hits[i].t >= 0.0f && !false_hits++)
            first = "ray " + std::to_string(i) + " hit at t " + std::to_string(hits[i].t / b) + " brixels";
    std::printf("[ teapot border ] %zu border edges, %zu rays 2..3 brixels beyond, %zu hits\n", border_edges,
                rays.size(), false_hits);
    ASSERT_GT(border_edges, 0u);
    ASSERT_GT(rays.size(), 50u);
    EXPECT_EQ(false_hits, 0u) << "hits beyond the open border, first: " << first;
}

}  // namespace

int main(int argc, char** argv) { return bxtest::run_gpu_tests(argc, argv); }
