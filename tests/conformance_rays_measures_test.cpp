// conformance_rays_measures_test.cpp - the CPU parts of the conformance library (in conformance_lib_test,
// no GPU): ray generation and classification (surface and grazing rays), the distance measures on
// fields built on the CPU, JSON names and the bounds.
//
// Links: brixel_conformance_core (or brixel_conformance, which contains it), GTest::gtest_main.
// Compile definition: BRIXEL_DATA_DIR="<source>/data/meshes" (tests that need a mesh file skip without it).
// Tolerances are in brixels (voxel_size / 7) unless stated.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/fit.h"
#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/measure.h"
#include "brixel_conformance/random.h"
#include "brixel_conformance/rays.h"
#include "brixel_conformance/reference_field.h"
#include "brixel_conformance/scene.h"
#include "brixel_conformance/stats.h"
#include "brixel_conformance/triangle_bins.h"
#include "conformance_lib_support.h"

using namespace bxc;
using bxtest::unit_quad;

// ---- rays ------------------------------------------------------------------------------------------

TEST(Rays, DeterministicAndRespectTheRules) {
    Scene s = make_procedural("spheres");
    GroundTruth gt(s);
    Grid grid = fit_cascade(s, 0.0f).grid;
    std::vector<bx_ray> a = make_rays(s, gt, grid, 2000, 7), b = make_rays(s, gt, grid, 2000, 7);
    ASSERT_EQ(a.size(), 2000u);
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(bx_ray)));
    std::vector<bx_ray> c = make_rays(s, gt, grid, 2000, 8);
    EXPECT_NE(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(bx_ray)));
    Aabb box = scene_bounds(s);
    const float brixel = grid.brixel();
    for (size_t i = 0; i < a.size(); ++i) {
        glm::vec3 o(a[i].origin.x, a[i].origin.y, a[i].origin.z), d(a[i].direction.x, a[i].direction.y, a[i].direction.z);
        EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
        ASSERT_LT(a[i].t_min, a[i].t_max);
        glm::vec3 start = o + a[i].t_min * d, end = o + a[i].t_max * d;
        for (int k = 0; k < 3; ++k) {  // clipped to the cascade (float slack 1e-4 voxel)
            EXPECT_GE(start[k], grid.grid_min[k] - 1e-4f * grid.voxel_size);
            EXPECT_LE(end[k], grid.grid_max()[k] + 1e-4f * grid.voxel_size);
        }
        // No start closer than 2 brixels to the surface.
        EXPECT_GE(gt.closest_distance(start, 3.0f * brixel), 2.0f * brixel) << "ray " << i;
        if (i < a.size() / 2) {  // first half from outside the mesh bounds
            bool outside = false;
            for (int k = 0; k < 3; ++k) outside |= o[k] < box.min[k] || o[k] > box.max[k];
            EXPECT_TRUE(outside) << "ray " << i;
        }
    }
}

namespace {
// A ray from o along d (normalised), t in [0, t_max].
bx_ray unit_ray(glm::vec3 o, glm::vec3 d, float t_max) {
    bx_ray r;
    d = glm::normalize(d);
    r.origin = {o.x, o.y, o.z};
    r.direction = {d.x, d.y, d.z};
    r.t_min = 0.0f;
    r.t_max = t_max;
    return r;
}
}  // namespace

TEST(Rays, Classification) {
    Scene s = unit_quad();
    GroundTruth gt(s);
    Grid grid;
    grid.grid_min = {-1, -1, -1};
    grid.voxel_size = 3.0f / 64.0f;  // brixel 0.0067
    const float brixel = grid.brixel();
    auto ray = [](glm::vec3 o, glm::vec3 d) { return unit_ray(o, d, 1.0f); };
    std::vector<bx_ray> rays = {
        ray({0.5f, 0.5f, 0.5f}, {0, 0, -1}),                          // square hit: clean
        ray({-0.5f, 0.5f, 0.01f}, {1.0f, 0.0f, -0.02f}),              // grazing hit (|cos| 0.02): not clean
        ray({1.0f + 1.0f * brixel, -0.4f, 0.0f}, {0, 1, 0}),          // passes 1 brixel beside: not clean
        ray({1.0f + 3.0f * brixel, -0.4f, 0.0f}, {0, 1, 0}),          // passes 3 brixels beside: clean miss
    };
    std::vector<RayTruth> t = classify_rays(gt, rays, grid);
    EXPECT_TRUE(t[0].hit.hit() && t[0].clean);
    EXPECT_NEAR(t[0].hit.t, 0.5f, 1e-6f);
    EXPECT_TRUE(t[1].hit.hit() && !t[1].clean);
    EXPECT_TRUE(!t[2].hit.hit() && !t[2].clean);
    EXPECT_NEAR(t[2].approach_brixels, 1.0f, 1e-3f);
    EXPECT_TRUE(!t[3].hit.hit() && t[3].clean);

    // Field hits: agree on ray 0 (dt 0.5 brixel) and 3 (miss); unclean rays do not count.
    std::vector<bx_hit> hits(4);
    for (auto& h : hits) {
        h.t = -1.0f;
        h.normal = {0, 0, 0};
    }
    hits[0].t = 0.5f + 0.5f * brixel;
    hits[0].normal = {0, 0, 1};
    RayMeasures m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.clean, 2u);
    EXPECT_EQ(m.agree, 2u);
    EXPECT_DOUBLE_EQ(m.agreement, 1.0);
    EXPECT_NEAR(m.dt.p50, 0.5, 1e-3);
    EXPECT_NEAR(m.normal_deg.p50, 0.0, 1e-3);
    // Perturbed: the field hits 3 brixels late with a tilted normal, and hits the clean miss.
    hits[0].t = 0.5f + 3.0f * brixel;
    hits[0].normal = {0, std::sin(0.3f), std::cos(0.3f)};
    hits[3].t = 0.2f;
    m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.agree, 0u);
    EXPECT_EQ(m.false_hits, 1u);
    EXPECT_EQ(m.far_hits, 1u);
    EXPECT_NEAR(m.dt.p50, 3.0, 1e-3);
    EXPECT_NEAR(m.normal_deg.p50, 0.3 * 180.0 / 3.14159265358979, 1e-3);
}

// With nested cascades, clean misses and hit agreement are judged in the brixels of the finest cascade
// around the point (rays.h, measure.h).
TEST(Rays, ClassificationAcrossCascades) {
    Scene s = unit_quad();
    GroundTruth gt(s);
    Grid coarse, fine;  // fine: brixel 1/4 of coarse, around the quad's corner (1, 1, 0)
    coarse.grid_min = {-1, -1, -1};
    coarse.voxel_size = 3.0f / 64.0f;
    fine.voxel_size = coarse.voxel_size / 4.0f;
    fine.grid_min = glm::vec3(1.0f, 1.0f, 0.0f) - 32.0f * fine.voxel_size;
    std::vector<Grid> grids = {fine, coarse};
    const float bc = coarse.brixel(), bf = fine.brixel();
    auto ray = [](glm::vec3 o, glm::vec3 d) { return unit_ray(o, d, 1.0f); };
    std::vector<bx_ray> rays = {
        ray({0.9f, 0.9f, 0.5f}, {0, 0, -1}),                 // hit at (0.9, 0.9, 0): in the fine cascade
        ray({0.2f, 0.2f, 0.5f}, {0, 0, -1}),                 // hit at (0.2, 0.2, 0): coarse only
        ray({1.0f + 1.0f * bc, 0.95f, 0.5f}, {0, 0, -1}),    // passes 1 coarse = 4 fine brixels beside the
                                                             // corner edge, inside the fine cascade: clean
        ray({1.0f + 1.0f * bc, -0.4f, 0.0f}, {0, 1, 0}),     // 1 coarse brixel beside the edge x = 1, ends at
                                                             // y = 0.6 before the fine cascade: not clean
    };
    std::vector<RayTruth> one = classify_rays(gt, rays, coarse), two = classify_rays(gt, rays, grids);
    for (size_t i = 0; i < 2; ++i) EXPECT_TRUE(two[i].hit.hit() && two[i].clean) << i;
    EXPECT_FALSE(one[2].clean);  // one cascade: 1 brixel away
    EXPECT_TRUE(two[2].clean);   // in the fine cascade: 4 of its brixels
    EXPECT_NEAR(two[2].approach_brixels, 4.0f, 1e-2f);
    EXPECT_FALSE(two[3].clean);
    EXPECT_NEAR(two[3].approach_brixels, 1.0f, 1e-2f);
    // One grid in a vector is the one-grid classification.
    std::vector<RayTruth> same = classify_rays(gt, rays, std::vector<Grid>{coarse});
    for (size_t i = 0; i < rays.size(); ++i) {
        EXPECT_EQ(same[i].clean, one[i].clean);
        EXPECT_EQ(same[i].approach_brixels, one[i].approach_brixels);
    }

    // Both hits 1.5 coarse brixels late (= 6 fine brixels): the fine one disagrees, the coarse one agrees.
    std::vector<bx_hit> hits(rays.size());
    for (auto& h : hits) {
        h.t = -1.0f;
        h.normal = {0, 0, 1};
        h.cascade = 0xFFFFFFFFu;
    }
    hits[0].t = 0.5f + 1.5f * bc;
    hits[0].cascade = 0;
    hits[1].t = 0.5f + 1.5f * bc;
    hits[1].cascade = 1;
    RayMeasures m = measure_rays(rays, two, hits, grids);
    EXPECT_EQ(m.clean, 3u);
    EXPECT_EQ(m.agree, 2u);  // ray 1 and the clean miss 2
    EXPECT_EQ(m.far_hits, 1u);
    ASSERT_EQ(m.cascades.size(), 2u);
    EXPECT_EQ(m.cascades[0].clean_hits, 1u);
    EXPECT_EQ(m.cascades[0].agree, 0u);
    EXPECT_NEAR(m.cascades[0].dt.p50, 1.5 * bc / bf, 1e-2);
    EXPECT_EQ(m.cascades[1].clean_hits, 1u);
    EXPECT_EQ(m.cascades[1].agree, 1u);
    EXPECT_NEAR(m.cascades[1].dt.p50, 1.5, 1e-3);
    EXPECT_EQ(m.cascades[0].field_hits, 1u);
    EXPECT_EQ(m.cascades[1].field_hits, 1u);
}

// Surface rays: deterministic, within 0.1 brixel of their start triangle's plane on the side they leave
// to, t_min 1 brixel, t_clear as documented; the classification follows the contract of rays.h.
TEST(Rays, SurfaceRaysRespectTheRules) {
    Scene s = make_procedural("room");
    GroundTruth gt(s);
    Grid grid = fit_cascade(s, 0.0f).grid;
    const float brixel = grid.brixel();
    std::vector<SurfaceRay> a = make_surface_rays(s, grid, 3000, 5), b = make_surface_rays(s, grid, 3000, 5);
    ASSERT_EQ(a.size(), 3000u);
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(0, std::memcmp(&a[i].ray, &b[i].ray, sizeof(bx_ray)));
    uint64_t low_cos = 0, both_sides[2] = {0, 0};
    for (const SurfaceRay& r : a) {
        glm::dvec3 o(r.ray.origin.x, r.ray.origin.y, r.ray.origin.z), d(r.ray.direction.x, r.ray.direction.y, r.ray.direction.z);
        EXPECT_NEAR(glm::length(d), 1.0, 1e-6);
        EXPECT_FLOAT_EQ(r.ray.t_min, brixel);
        EXPECT_GT(r.ray.t_max, r.ray.t_min);
        glm::vec3 ta, tb, tc;
        gt.triangle(r.start_prim, ta, tb, tc);
        glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(tb) - glm::dvec3(ta), glm::dvec3(tc) - glm::dvec3(ta)));
        double height = glm::dot(o - glm::dvec3(ta), n);  // signed, world
        ++both_sides[height * glm::dot(d, n) >= 0.0 && glm::dot(d, n) > 0.0 ? 0 : 1];
        // Within 0.1 brixel of the surface, on the side it leaves to; slack: the origin's rounding to float
        // (half an ulp of its largest coordinate per axis).
        const double round = 1e-6 * std::max(std::fabs(o.x), std::max(std::fabs(o.y), std::fabs(o.z)));
        EXPECT_LE(std::fabs(height), 0.1 * brixel + round);
        EXPECT_LE(gt.closest_distance_exact(o, brixel), 0.1 * brixel + round);
        double side = glm::dot(d, n) >= 0.0 ? 1.0 : -1.0;
        EXPECT_GE(side * height, -round);
        EXPECT_NEAR(r.cos_start, std::fabs(glm::dot(d, n)), 1e-5);
        EXPECT_NEAR(r.offset, std::fabs(height), round);
        EXPECT_GE(r.t_clear, 2.0f * brixel * (1.0f - 1e-6f));
        // At t_clear the ray is 2 brixels above the start plane.
        if (r.t_clear > 2.0f * brixel * 1.0001f) {
            EXPECT_NEAR(r.offset + r.t_clear * r.cos_start, 2.0f * brixel, 1e-4f * brixel);
        }
        low_cos += r.cos_start < 0.1f ? 1 : 0;
    }
    EXPECT_GT(both_sides[0] + both_sides[1], 0u);
    EXPECT_NEAR(double(low_cos) / a.size(), 0.1, 0.03);  // cos uniform on the hemisphere

    std::vector<RayTruth> t = classify_surface_rays(gt, a, grid);
    uint64_t clean = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        const SurfaceRay& r = a[i];
        glm::vec3 o(r.ray.origin.x, r.ray.origin.y, r.ray.origin.z), d(r.ray.direction.x, r.ray.direction.y, r.ray.direction.z);
        if (t[i].hit.hit()) {
            EXPECT_NE(t[i].hit.prim, r.start_prim);
            EXPECT_GE(t[i].hit.t_exact, double(r.ray.t_min));
            bool expect = r.cos_start >= 0.1f && t[i].hit.t_exact >= r.t_clear &&
                          std::fabs(glm::dot(d, t[i].hit.normal)) >= 0.1f;
            EXPECT_EQ(t[i].clean, expect) << i;
        } else if (t[i].clean) {
            EXPECT_GE(r.cos_start, 0.1f);
            if (r.t_clear < r.ray.t_max) {
                EXPECT_GE(gt.segment_closest_approach(o + r.t_clear * d, o + r.ray.t_max * d, 3.0f * brixel),
                          2.0f * brixel * (1.0f - 1e-5f));
            }
        }
        clean += t[i].clean ? 1 : 0;
    }
    EXPECT_GT(clean, a.size() / 2);  // most rays are judged (the room's sides are far apart)

    // A field that answers exactly agrees on every clean surface ray; one that hits at t_min (self-hits)
    // fails every clean miss.
    std::vector<bx_ray> rays = surface_bx_rays(a);
    std::vector<bx_hit> exact(rays.size()), self(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
        exact[i].t = t[i].hit.hit() ? t[i].hit.t : -1.0f;
        exact[i].normal = {t[i].hit.normal.x, t[i].hit.normal.y, t[i].hit.normal.z};
        self[i] = exact[i];
        self[i].t = rays[i].t_min;
    }
    RayMeasures m = measure_rays(rays, t, exact, grid);
    EXPECT_EQ(m.count, rays.size());
    EXPECT_EQ(m.clean, clean);
    EXPECT_DOUBLE_EQ(m.agreement, 1.0);
    RayMeasures ms = measure_rays(rays, t, self, grid);
    EXPECT_EQ(ms.false_hits, m.clean - m.clean_hits);
    EXPECT_LT(ms.agreement, 0.5);
}

// Grazing hits are their own class: agreement within 2 brixels measured perpendicular to the surface,
// a field miss forgiven only for a shallow graze.
TEST(Rays, GrazingClass) {
    Scene s = unit_quad();
    GroundTruth gt(s);
    Grid grid;
    grid.grid_min = {-1, -1, -1};
    grid.voxel_size = 3.0f / 64.0f;
    const float brixel = grid.brixel();
    auto ray = [](glm::vec3 o, glm::vec3 d) { return unit_ray(o, d, 2.0f); };
    // |cos| 0.05 crossing the quad (deep: it goes on below it), a square hit.
    std::vector<bx_ray> rays = {ray({-0.5f, 0.5f, 0.05f}, {1.0f, 0.0f, -0.05f}), ray({0.5f, 0.5f, 0.5f}, {0, 0, -1})};
    std::vector<RayTruth> t = classify_rays(gt, rays, grid);
    ASSERT_TRUE(t[0].hit.hit());
    EXPECT_TRUE(t[0].grazing && !t[0].clean);
    EXPECT_FLOAT_EQ(t[0].graze_depth_brixels, 2.0f);  // crosses the surface: deep
    EXPECT_FALSE(t[1].grazing);
    const double cosine = std::fabs(glm::dot(glm::dvec3(rays[0].direction.x, rays[0].direction.y, rays[0].direction.z),
                                             glm::dvec3(t[0].hit.normal)));
    std::vector<bx_hit> hits(2);
    hits[1].t = t[1].hit.t;
    hits[1].normal = {0, 0, 1};
    // 10 brixels late along the ray = 0.5 brixel perpendicular: agrees.
    hits[0].t = float(t[0].hit.t_exact + 10.0 * brixel);
    hits[0].normal = {0, 0, 1};
    RayMeasures m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.grazing.count, 1u);
    EXPECT_EQ(m.grazing.hit_both, 1u);
    EXPECT_EQ(m.grazing.agree, 1u);
    EXPECT_NEAR(m.grazing.dt_perp.p50, 10.0 * cosine, 1e-3);
    EXPECT_EQ(m.clean, 1u);  // the grazing ray is not among the clean ones
    EXPECT_EQ(m.agree, 1u);
    // 60 brixels late = 3 brixels perpendicular: a far hit. A miss of this deep graze: a false miss.
    hits[0].t = float(t[0].hit.t_exact + 60.0 * brixel);
    m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.grazing.far_hits, 1u);
    EXPECT_EQ(m.grazing.agree, 0u);
    hits[0].t = -1.0f;
    m = measure_rays(rays, t, hits, grid);
    EXPECT_EQ(m.grazing.false_misses, 1u);
    EXPECT_DOUBLE_EQ(m.grazing.agreement, 0.0);
    // A shallow graze: a ray skimming a unit sphere's top at depth 0.01 world (< 2 brixels here).
    Scene sph = make_procedural("spheres");
    GroundTruth gs(sph);
    Grid g2 = fit_cascade(sph, 0.0f).grid;
    // Probe: find a downward-tilted ray that grazes some sphere's top (any hit with |cos| < 0.1 and a
    // shallow depth is enough to exercise the forgiven miss).
    std::vector<bx_ray> probe = make_rays(sph, gs, g2, 4000, 3);
    std::vector<RayTruth> pt = classify_rays(gs, probe, g2);
    uint64_t shallow = 0, grazing = 0;
    for (const RayTruth& r : pt) {
        if (!r.grazing) continue;
        ++grazing;
        EXPECT_GE(r.graze_depth_brixels, 0.0f);
        EXPECT_LE(r.graze_depth_brixels, 2.0f);
        shallow += r.graze_depth_brixels < 2.0f ? 1 : 0;
    }
    EXPECT_GT(grazing, 0u);
    // Every field miss of those: forgiven exactly for the shallow ones.
    std::vector<bx_hit> none(probe.size());
    for (auto& h : none) h.t = -1.0f;
    RayMeasures mp = measure_rays(probe, pt, none, g2);
    EXPECT_EQ(mp.grazing.agree, shallow);
    EXPECT_EQ(mp.grazing.false_misses, grazing - shallow);
}

// ---- distance measures on fields built on the CPU ----------------------------------------------------

TEST(DistanceMeasures, ExactFieldHasOnlyQuantisationError) {
    Scene s = make_procedural("spheres");
    GroundTruth gt(s);
    Grid grid = fit_cascade(s, 0.0f).grid;
    ReferenceField f = make_reference_field(s, grid);
    DistanceMeasures m = measure_distances(f.view(), s, gt);
    EXPECT_EQ(m.bricks, touched_voxels(s, grid).size());
    EXPECT_EQ(m.bad_brick_ids, 0u);
    EXPECT_EQ(m.local_unmatched, 0u);
    EXPECT_GT(m.near.count, 100000u);
    EXPECT_GT(m.local.count, m.near.count);
    // Rounding to R8 costs at most half a step: 1/256 voxel = 0.0273 brixel (+ float slack).
    const double q = 7.0 / 256.0 + 1e-3;
    EXPECT_LE(m.near.max, q);
    EXPECT_LE(m.local.max, q);
}

TEST(DistanceMeasures, PerturbedFieldIsDetected) {
    Scene s = make_procedural("wall");
    GroundTruth gt(s);
    Grid grid = fit_cascade(s, 0.0f).grid;
    ReferenceField f = make_reference_field(s, grid);
    DistanceMeasures clean = measure_distances(f.view(), s, gt);
    EXPECT_LE(clean.near.max, 7.0 / 256.0 + 1e-3);
    // Shift every non-saturated texel of one brick by 20 steps = 20/128 voxel = 1.1 brixel.
    FieldView v = f.view();
    uint32_t brick = BX_VOXEL_EMPTY;
    for (uint32_t e : f.voxel_map)
        if (is_brick(e)) { brick = e; break; }
    ASSERT_NE(brick, BX_VOXEL_EMPTY);
    for (uint32_t k = 0; k < 8; ++k)
        for (uint32_t j = 0; j < 8; ++j)
            for (uint32_t i = 0; i < 8; ++i) {
                uint8_t& t = f.atlas[bx_atlas_texel_index(v.atlas_bricks, brick, i, j, k)];
                if (!is_saturated(t)) t = uint8_t(t > 127 ? t - 20 : t + 20);
            }
    DistanceMeasures bad = measure_distances(f.view(), s, gt);
    EXPECT_GT(bad.near.max, 0.5);
    EXPECT_GT(bad.local.max, 0.5);
    Measurement meas;
    meas.distance = bad;
    std::vector<BoundCheck> b = check_bounds(meas);
    EXPECT_EQ(b[1].name, "distance.near.max");
    EXPECT_FALSE(b[1].pass) << b[1].name;  // distance.near.max <= 0.5 fails
}

TEST(Json, NamesAndNull) {
    Measurement m;
    m.mesh = "a \"quoted\" name";
    m.rays.agreement = std::numeric_limits<double>::quiet_NaN();
    std::string j = to_json(m);
    for (const char* key : {"\"mesh\"", "\"triangles\"", "\"cascade\"", "\"resolution\"", "\"voxel_size\"",
                            "\"brixel_size\"", "\"min\"", "\"bricks\"", "\"gpu_bytes\"", "\"distance\"", "\"near\"",
                            "\"local\"", "\"count\"", "\"p50\"", "\"p99\"", "\"max\"", "\"rays\"", "\"clean\"",
                            "\"agreement\": null", "\"dt_p50\"", "\"dt_p99\"", "\"normal_deg_p50\"",
                            "\"validation_errors\"", "\"device\"", "\"timings_ms\"", "\"bake\"", "\"trace\"",
                            "\"clean_fraction\"", "\"grazing\"", "\"surface_rays\"", "\"closed_consistent\": false",
                            "\"distance.local_unmatched\"", "\"rays.clean_fraction\""})
        EXPECT_NE(j.find(key), std::string::npos) << key;
    EXPECT_NE(j.find("a \\\"quoted\\\" name"), std::string::npos);
}

// The bounds of check_bounds, and the stricter dt bounds on closed, consistently wound scenes.
TEST(Bounds, NewBoundsAndClosedScenes) {
    Measurement m;
    m.distance.near = {10, 0.01, 0.04, 0.2};
    m.distance.local = {10, 0.01, 0.2, 0.9};
    m.rays.count = 1000;
    m.rays.clean = 950;
    m.rays.clean_fraction = 0.95;
    m.rays.agreement = 0.9995;
    m.rays.dt = {10, 0.1, 0.8, 1.5};
    m.rays.normal_deg = {10, 2.0, 5.0, 9.0};
    m.surface_rays.agreement = 1.0;
    auto find = [](const std::vector<BoundCheck>& b, const std::string& name) {
        for (const BoundCheck& c : b)
            if (c.name == name) return c;
        ADD_FAILURE() << "no bound " << name;
        return BoundCheck{};
    };
    std::vector<BoundCheck> b = check_bounds(m);
    for (const BoundCheck& c : b) EXPECT_TRUE(c.pass) << c.name << " " << c.value;
    EXPECT_EQ(b[0].name, "distance.near.p99");
    for (auto [name, limit] : std::vector<std::pair<std::string, double>>{
             {"distance.near.p99", 0.05}, {"distance.near.max", 0.5}, {"distance.local.max", 1.0},
             {"distance.local_unmatched", 0.0}, {"rays.agreement", 0.999}, {"rays.clean_fraction", 0.9},
             {"rays.dt_p99", 1.0}, {"rays.normal_deg_p50", 3.0}, {"validation_errors", 0.0}})
        EXPECT_EQ(find(b, name).limit, limit) << name;
    EXPECT_EQ(std::count_if(b.begin(), b.end(), [](const BoundCheck& c) { return c.name == "rays.grazing.agreement"; }), 0);
    m.closed_consistent = true;  // dt p50 0.1 > 0.05 and p99 0.8 > 0.5 now fail
    b = check_bounds(m);
    EXPECT_FALSE(find(b, "rays.dt_p50").pass);
    EXPECT_FALSE(find(b, "rays.dt_p99").pass);
    m.closed_consistent = false;
    m.distance.local_unmatched = 1;
    m.rays.clean_fraction = 0.89;
    m.rays.grazing.count = 10;
    m.rays.grazing.agreement = 0.9;
    b = check_bounds(m);
    EXPECT_FALSE(find(b, "distance.local_unmatched").pass);
    EXPECT_FALSE(find(b, "rays.clean_fraction").pass);
    EXPECT_FALSE(find(b, "rays.grazing.agreement").pass);
}
