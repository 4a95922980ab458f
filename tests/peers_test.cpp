// peers_test.cpp - the benchmark peers (tools/lab/peers, brixel_bench/peers.h) on a small procedural scene:
// OpenVDB's level set is timed, sized and close to the exact distance; Embree's rays hit what the ground
// truth hits. CPU only (no GPU), a few seconds.
//
// Links: brixel_peers (brings brixel_conformance_core), GTest::gtest_main.
// Tolerances are in brixels (voxel_size / 7 of the cascade fitted around the scene) unless stated.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_bench/peers.h"
#include "brixel_conformance/fit.h"
#include "brixel_conformance/ground_truth.h"
#include "brixel_conformance/rays.h"
#include "brixel_conformance/scene.h"

namespace {

struct Fixture {
    bxc::Scene scene = bxc::make_procedural("spheres");
    bxc::CascadeFit fit = bxc::fit_cascade(scene, 0.0f);
    bxc::GroundTruth truth{scene};
};

const Fixture& fixture() {
    static const Fixture f;
    return f;
}

}  // namespace

TEST(PeersOpenVdb, LevelSetIsTimedSizedAndExactNearTheSurface) {
    const Fixture& f = fixture();
    const float brixel = f.fit.grid.brixel();
    bxlab::OpenVdbOptions options;
    options.voxel_size = f.fit.voxel_size / 2.0f;  // 3.5 brixels: a band of ~10^5 voxels, well under a second
    options.repeat = 2;
    options.threads = 2;
    bxlab::OpenVdbResult r = bxlab::run_openvdb(f.scene, f.truth, options, brixel);
    std::printf("openvdb proc:spheres voxel %g: %.2f ms, %llu bytes, %llu active, near p50 %.3g p99 %.3g max %.3g "
                "(%zu), band p50 %.3g p99 %.3g max %.3g (%zu) brixels\n",
                options.voxel_size, r.ms, (unsigned long long)r.bytes, (unsigned long long)r.active_voxels,
                r.error_near.p50, r.error_near.p99, r.error_near.max, r.error_near.count, r.error_band.p50,
                r.error_band.p99, r.error_band.max, r.error_band.count);

    EXPECT_GT(r.ms, 0.0);
    ASSERT_EQ(r.runs_ms.size(), 2u);
    EXPECT_GT(r.bytes, 0u);
    EXPECT_GT(r.active_voxels, 0u);
    EXPECT_EQ(r.threads, 2u);
    EXPECT_EQ(r.stride, 1u);  // this band is far under the 4 Mi check cap: every active voxel is checked
    EXPECT_EQ(r.checked_voxels, r.active_voxels);
    ASSERT_GT(r.error_near.count, 100u);
    ASSERT_GT(r.error_band.count, r.error_near.count);
    // 1e-3 brixel: near the surface OpenVDB stores the exact closest-triangle distance, computed in float
    // in its index space (coordinates of ~100 voxels, so ~1e-5 voxel of rounding), and its renormalization
    // pass leaves it there on a closed smooth surface (gradient 1). Measured p99 1.4e-5, max 2.0e-5
    // brixel: the bound has ~50x margin and still fails on any real error (sampling at voxel corners
    // instead of centres would be off by up to half a voxel diagonal, ~3 brixels).
    EXPECT_LT(r.error_near.p99, 1e-3);
    EXPECT_LT(r.error_near.max, 1e-3);
}

TEST(PeersOpenVdb, RejectsBadInput) {
    const Fixture& f = fixture();
    bxlab::OpenVdbOptions options;  // voxel_size 0
    EXPECT_THROW(bxlab::run_openvdb(f.scene, f.truth, options, 1.0f), std::invalid_argument);
    options.voxel_size = 0.1f;
    EXPECT_THROW(bxlab::run_openvdb(f.scene, f.truth, options, 0.0f), std::invalid_argument);
    options.repeat = 0;
    EXPECT_THROW(bxlab::run_openvdb(f.scene, f.truth, options, 1.0f), std::invalid_argument);
    EXPECT_THROW(bxlab::run_openvdb(bxc::Scene{}, f.truth, bxlab::OpenVdbOptions{0.1f}, 1.0f), std::invalid_argument);
}

TEST(PeersEmbree, HitsWhatTheGroundTruthHits) {
    const Fixture& f = fixture();
    const float brixel = f.fit.grid.brixel();
    std::vector<bx_ray> rays = bxc::make_rays(f.scene, f.truth, f.fit.grid, 400, 1);
    bxlab::EmbreeOptions options;
    options.repeat = 2;
    options.threads = 2;
    bxlab::EmbreeResult r = bxlab::run_embree(f.scene, rays, options);
    std::printf("embree proc:spheres: build %.3f ms, trace %.3f ms, %.3f Mrays/s, %llu hits of %zu\n", r.build_ms,
                r.ms, r.mrays, (unsigned long long)r.hits, rays.size());

    EXPECT_GT(r.build_ms, 0.0);
    EXPECT_GT(r.ms, 0.0);
    EXPECT_GT(r.mrays, 0.0);
    EXPECT_EQ(r.threads, 2u);
    ASSERT_EQ(r.runs_ms.size(), 2u);
    ASSERT_EQ(r.t.size(), rays.size());
    uint64_t hits = 0, truth_hits = 0, disagree = 0;
    double worst_dt = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        const bx_ray& ray = rays[i];
        glm::vec3 o(ray.origin.x, ray.origin.y, ray.origin.z), d(ray.direction.x, ray.direction.y, ray.direction.z);
        bxc::GroundTruthHit g = f.truth.intersect(o, d, ray.t_min, ray.t_max);
        bool hit = r.t[i] >= 0.0f;
        hits += hit;
        truth_hits += g.hit();
        if (hit != g.hit()) {
            ++disagree;
        } else if (hit) {
            worst_dt = std::max(worst_dt, std::fabs(double(r.t[i]) - double(g.t)) / brixel);
        }
    }
    EXPECT_EQ(hits, r.hits);
    EXPECT_GT(truth_hits, rays.size() / 4);  // half the rays aim at the surface
    // Hit or miss must agree on every ray: the rays of make_rays aim at random surface points, so none
    // grazes an edge or a vertex, where the ground truth's RTC_SCENE_FLAG_ROBUST (watertight) test and the
    // default (fast) test could differ.
    EXPECT_EQ(disagree, 0u);
    // 0.01 brixel: where both hit, they hit the same triangle; the robust (watertight) test of the ground
    // truth and the default test round t differently, more at grazing angles (t ~ 100 brixels, float).
    // Measured worst 3.7e-4 brixel; a wrong t_min / t_max or direction convention is whole brixels off.
    std::printf("embree proc:spheres: worst |dt| %.3g brixels\n", worst_dt);
    EXPECT_LT(worst_dt, 0.01);
}

TEST(PeersEmbree, RejectsBadInput) {
    const Fixture& f = fixture();
    bxlab::EmbreeOptions options;
    options.repeat = 0;
    EXPECT_THROW(bxlab::run_embree(f.scene, {}, options), std::invalid_argument);
    EXPECT_THROW(bxlab::run_embree(bxc::Scene{}, {}, bxlab::EmbreeOptions{}), std::invalid_argument);
}
