// gpu_trace_test.cpp - trace and trace_args (in gpu_passes_test): cascades left out of an update fall back to
// coarser ones, and the wavefront trace gives the one-pass hits bit for bit.
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/random.h"
#include "gpu_passes_support.h"

using bxtest::passes_context_desc;
using bxtest::count_entries;
using bxtest::kVoxel;
using bxtest::make_scene;
using bxtest::PassesOther;
using bxtest::TestScene;
using bxtest::world_xyz;

namespace {

// A 20 x 20 grid of rays from -x across the middle 80% of each box's face of the "boxes" scene (voxel ->
// world), nearly parallel to x.
std::vector<bx_ray> box_face_rays(const TestScene& s) {
    std::vector<bx_ray> rays;
    for (const auto& box : s.boxes) {
        glm::dvec3 lo = box.first * double(kVoxel) - 8.0, hi = box.second * double(kVoxel) - 8.0;
        for (int k = 0; k < 400; ++k) {
            bx_ray r{};
            r.origin = {-7.9f, float(lo.y + (hi.y - lo.y) * (0.1 + 0.8 * (0.5 + k % 20) / 20)),
                        float(lo.z + (hi.z - lo.z) * (0.1 + 0.8 * (0.5 + k / 20) / 20))};
            r.direction = {1.0f, 0.002f * ((k % 7) - 3), 0.002f * ((k % 5) - 2)};
            r.t_max = 16.0f;
            rays.push_back(r);
        }
    }
    return rays;
}

// Scene s in two nested cascades (voxels of 0.25 and 0.5 world units), nothing updated yet.
std::unique_ptr<bxtest::TestContext> two_cascade_context(const TestScene& s) {
    bxtest::TestContextDesc d = passes_context_desc();
    d.cascade_count = 2;
    auto context = std::make_unique<bxtest::TestContext>(d);
    context->add_instance(world_xyz(s), s.idx);
    return context;
}

// Time slicing: a cascade left out of an update keeps its voxels unbuilt, and tracing falls back to the
// next coarser cascade over them (nested cascades of 0.25 and 0.5 world units). Rays then hit where the
// coarse cascade says (within 2 coarse brixels of the fine result, the conformance tolerance); once the
// fine cascade is updated, the hits come from it.
TEST_F(PassesOther, LeftOutCascadesFallBackToCoarserOnes) {
    TestScene s = make_scene("boxes");
    std::unique_ptr<bxtest::TestContext> two = two_cascade_context(s);
    bxtest::TestContext& context = *two;
    // No ray passes within 2 coarse brixels of an edge (where the coarse field cannot promise a hit).
    std::vector<bx_ray> rays = box_face_rays(s);
    context.update_mask(2u);  // the coarse cascade only
    std::vector<uint32_t> fine = context.voxel_map();
    EXPECT_EQ(count_entries(fine, BX_VOXEL_UNBUILT), BX_CASCADE_VOXELS) << "the fine cascade was left out";
    std::vector<bx_hit> coarse_hits = context.trace(rays);
    context.update_mask(1u);  // now the fine one
    std::vector<bx_hit> fine_hits = context.trace(rays);
    size_t hits = 0, from_fine = 0;
    for (size_t k = 0; k < rays.size(); ++k) {
        EXPECT_EQ(coarse_hits[k].t >= 0, fine_hits[k].t >= 0) << "ray " << k;
        if (coarse_hits[k].t < 0 || fine_hits[k].t < 0) continue;
        ++hits;
        EXPECT_EQ(coarse_hits[k].cascade, 1u) << "ray " << k << ": only the coarse cascade was built";
        from_fine += fine_hits[k].cascade == 0u;
        EXPECT_NEAR(coarse_hits[k].t, fine_hits[k].t, 2.0 * 2 * kVoxel / 7) << "ray " << k;  // 2 coarse brixels
    }
    EXPECT_GT(hits, 100u);
    EXPECT_EQ(from_fine, hits) << "inside the fine cascade the fine field answers";
}

// The wavefront trace (bx_trace with a scratch buffer) stops rays between two bricks and resumes them in
// later passes; it must give the one-pass trace's hits bit for bit (t, normal, brick, cascade and step
// count). Cases: two nested cascades with the fine one unbuilt (walks that hand spans to the coarse one)
// and built; step limits that end rays inside a pass (17, 40) and none (1024); rays across the boxes and
// random rays through the grid.
TEST_F(PassesOther, WavefrontTraceGivesTheOnePassHitsBitForBit) {
    TestScene s = make_scene("boxes");
    std::unique_ptr<bxtest::TestContext> two = two_cascade_context(s);
    bxtest::TestContext& context = *two;
    std::vector<bx_ray> rays = box_face_rays(s);
    bxc::Rng rng(7);
    for (int k = 0; k < 3000; ++k) {
        glm::dvec3 dir(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        if (glm::length(dir) < 0.1) continue;
        dir = glm::normalize(dir);
        bx_ray r{};
        r.origin = {float(rng.uniform(-7.5, 7.5)), float(rng.uniform(-7.5, 7.5)), float(rng.uniform(-7.5, 7.5))};
        r.direction = {float(dir.x), float(dir.y), float(dir.z)};
        r.t_min = float(rng.uniform(0.0, 0.5));
        r.t_max = 30.0f;
        rays.push_back(r);
    }
    auto same = [](const bx_hit& a, const bx_hit& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    for (int phase = 0; phase < 2; ++phase) {
        context.update_mask(phase == 0 ? 2u : 1u);  // the coarse cascade only, then the fine one too
        for (uint32_t max_iterations : {1024u, 40u, 17u}) {
            SCOPED_TRACE("phase " + std::to_string(phase) + ", max_iterations " + std::to_string(max_iterations));
            std::vector<bx_hit> one = context.trace(rays, max_iterations, false);
            std::vector<bx_hit> wave = context.trace(rays, max_iterations, true);
            size_t differ = 0, hits = 0, third_pass = 0;
            for (size_t k = 0; k < rays.size(); ++k) {
                if (!same(one[k], wave[k]) && ++differ <= 5)
                    ADD_FAILURE() << "ray " << k << ": one pass t " << one[k].t << " brick " << one[k].brick << " cascade "
                                  << one[k].cascade << " steps " << one[k].iterations << ", wavefront t " << wave[k].t
                                  << " brick " << wave[k].brick << " cascade " << wave[k].cascade << " steps "
                                  << wave[k].iterations;
                hits += one[k].t >= 0.0f;
                third_pass += one[k].iterations > 2 * BX_TRACE_WAVEFRONT_TRIPS;
            }
            EXPECT_EQ(differ, 0u);
            if (max_iterations == 1024u) {
                EXPECT_GT(hits, 900u);  // 928 in phase 0, 930 in phase 1
            }
            // The walks over the unbuilt fine cascade are long (up to 174 steps): 2042 rays take more
            // than 48 steps, so they are stopped twice and finish in the third pass.
            if (phase == 0 && max_iterations >= 40u) {
                EXPECT_GT(third_pass, 100u) << "rays that reach the third pass";
            }
        }
    }
}

// Rays that describe no segment: a NaN or infinite origin or direction, a zero direction, t_min above t_max,
// a NaN t_min or t_max. Each misses (t < 0, no brick, no cascade), within max_iterations steps, one pass and
// wavefront alike, and the good rays traced in the same dispatch hit exactly as when traced alone.
TEST_F(PassesOther, DegenerateRaysMissAndLeaveTheOthersAlone) {
    TestScene s = make_scene("boxes");
    std::unique_ptr<bxtest::TestContext> two = two_cascade_context(s);
    bxtest::TestContext& context = *two;
    context.update_mask(3u);
    std::vector<bx_ray> good = box_face_rays(s);
    good.resize(200);
    const float nan = std::nanf(""), inf = INFINITY;
    std::vector<bx_ray> bad;
    auto add = [&](bx_ray r) { bad.push_back(r); };
    const bx_ray g = good[0];
    bx_ray r = g;
    r.origin.x = nan; add(r);
    r = g; r.origin.y = inf; add(r);
    r = g; r.direction.x = nan; add(r);
    r = g; r.direction.z = -inf; add(r);
    r = g; r.direction = {0.0f, 0.0f, 0.0f}; add(r);
    r = g; r.t_min = 5.0f; r.t_max = 1.0f; add(r);
    r = g; r.t_min = nan; add(r);
    r = g; r.t_max = nan; add(r);
    r = g; r.t_max = -1.0f; add(r);
    // Interleaved: bad rays share SIMD groups with good ones.
    std::vector<bx_ray> mixed;
    for (size_t k = 0; k < good.size(); ++k) {
        mixed.push_back(good[k]);
        mixed.push_back(bad[k % bad.size()]);
    }
    const uint32_t max_iterations = 512;
    std::vector<bx_hit> alone = context.trace(good, max_iterations, false);
    size_t good_hits = 0;
    for (const bx_hit& h : alone) good_hits += h.t >= 0.0f;
    EXPECT_GT(good_hits, 150u) << "the good rays cross the boxes";
    for (bool wavefront : {false, true}) {
        SCOPED_TRACE(wavefront ? "wavefront" : "one pass");
        std::vector<bx_hit> hits = context.trace(mixed, max_iterations, wavefront);
        for (size_t k = 0; k < good.size(); ++k) {
            const bx_hit& h = hits[2 * k];
            EXPECT_EQ(std::memcmp(&h, &alone[k], sizeof h), 0) << "good ray " << k << " changed";
            const bx_hit& b = hits[2 * k + 1];
            EXPECT_TRUE(b.t < 0.0f) << "degenerate ray " << k % bad.size() << " hit at t " << b.t;
            EXPECT_EQ(b.brick, BX_INVALID_BRICK) << "degenerate ray " << k % bad.size();
            EXPECT_EQ(b.cascade, 0xFFFFFFFFu) << "degenerate ray " << k % bad.size();
            EXPECT_LE(b.iterations, max_iterations) << "degenerate ray " << k % bad.size();
        }
    }
}

}  // namespace
