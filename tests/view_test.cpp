// view_test.cpp - the debug views (shaders_hlsl/brixel_views.hlsli, run by tools/lab/view) give the value
// each mode promises on a scene where it is known: a flat square at a height that is not a voxel boundary,
// seen from straight above through three nested cascades. The values are checked against bx_trace's hits
// of the same rays (brick, cascade, steps, distance, normal), the voxel map (the brick at the hit's voxel),
// the cascade boxes (the finest one around a hit), the hit's place in its voxel (uvw), the plane's
// gradient (1 brixel per brixel) and the voxel corners (aabb).
//
// Links: brixel_lab (view.cpp), brixel_conformance_vulkan, brixel, brixel_vulkan, GTest::gtest.
#include <cmath>
#include <cstring>
#include <set>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/bake.h"
#include "brixel_conformance/fit.h"
#include "gpu_test_support.h"
#include "view.h"

namespace {

const uint32_t kMiss = 0xFFFFFFFFu;

// Components of a 10:10:10 value (brixel_views.hlsli's bx_view_pack10), 0..1.
glm::vec3 unpack10(uint32_t v) {
    return glm::vec3(float(v & 1023u), float((v >> 10) & 1023u), float((v >> 20) & 1023u)) / 1023.0f;
}

float as_float(uint32_t v) {
    float f;
    std::memcpy(&f, &v, sizeof f);
    return f;
}

class Views : public ::testing::Test {
protected:
    static constexpr float kHeight = 0.0123f;  // the square's z (world): not on a voxel face of any cascade

    static void SetUpTestSuite() {
        scene_ = new bxc::Scene;
        scene_->name = "square";
        scene_->positions = {{-1, -1, kHeight}, {1, -1, kHeight}, {1, 1, kHeight}, {-1, 1, kHeight}};
        scene_->indices = {0, 1, 2, 0, 2, 3};
        field_ = new bxc::GpuField(bxtest::gpu()->host(), *scene_, bxc::fit_cascades(*scene_, 0.0f, 3));
    }
    static void TearDownTestSuite() {
        delete field_;
        delete scene_;
        field_ = nullptr;
        scene_ = nullptr;
    }

    // Rays straight down onto the square, on a regular lattice of xy (world) with `step`, from `from` to `to`.
    static std::vector<bx_ray> rays_down(float from, float to, float step) {
        std::vector<bx_ray> rays;
        for (float y = from; y <= to; y += step)
            for (float x = from; x <= to; x += step) rays.push_back(ray_down(x, y));
        return rays;
    }
    static bx_ray ray_down(float x, float y) {
        bx_ray r;
        r.origin = {x, y, 0.4f};
        r.t_min = 0.0f;
        r.direction = {0.0f, 0.0f, -1.0f};
        r.t_max = 10.0f;
        return r;
    }
    static std::vector<bxlab::RayView> view(uint32_t mode, const std::vector<bx_ray>& rays) {
        bxlab::ViewOptions o;
        o.mode = mode;
        return bxlab::run_view(*field_, rays, o);
    }

    static bxc::Scene* scene_;
    static bxc::GpuField* field_;
};

bxc::Scene* Views::scene_ = nullptr;
bxc::GpuField* Views::field_ = nullptr;

// Brick, cascade and iterations are the hit's own; distance its t (|direction| is 1); normal the hit's
// normal; a miss is a miss in every mode.
TEST_F(Views, ValuesAreTheHitsOfTheTrace) {
    std::vector<bx_ray> rays = rays_down(-0.9f, 0.9f, 0.037f);
    rays.push_back(ray_down(1.5f, 0.0f));  // beside the square: a miss
    const std::vector<bx_hit> hits = field_->trace(rays, nullptr);
    const std::vector<bxlab::RayView> brick = view(BX_VIEW_BRICK, rays), cascade = view(BX_VIEW_CASCADE, rays),
                                      steps = view(BX_VIEW_ITERATIONS, rays), distance = view(BX_VIEW_DISTANCE, rays),
                                      normal = view(BX_VIEW_NORMAL, rays);
    size_t hit_count = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        SCOPED_TRACE("ray " + std::to_string(i));
        if (hits[i].t < 0.0f) {
            for (const auto* v : {&brick, &cascade, &steps, &distance, &normal}) EXPECT_EQ((*v)[i].value, kMiss);
            continue;
        }
        ++hit_count;
        EXPECT_EQ(brick[i].value, hits[i].brick);
        EXPECT_EQ(cascade[i].value, hits[i].cascade);
        EXPECT_EQ(steps[i].value, hits[i].iterations);
        EXPECT_EQ(as_float(distance[i].value), hits[i].t);
        const glm::vec3 n = unpack10(normal[i].value) * 2.0f - 1.0f;
        EXPECT_NEAR(n.x, hits[i].normal.x, 2.0f / 1023.0f);
        EXPECT_NEAR(n.y, hits[i].normal.y, 2.0f / 1023.0f);
        EXPECT_NEAR(n.z, hits[i].normal.z, 2.0f / 1023.0f);
        // The colour is the normal's too (8 bits a channel).
        EXPECT_NEAR(float(normal[i].rgba & 255u) / 255.0f, hits[i].normal.x * 0.5f + 0.5f, 1.0f / 255.0f);
    }
    EXPECT_EQ(hit_count, rays.size() - 1) << "every ray onto the square hits it";
    EXPECT_EQ(hits.back().t < 0.0f, true);
}

// The brick a hit shows is the voxel map's entry of the voxel it lies in, and its cascade is the finest
// one around it: across three nested cascades every one of them shows up.
TEST_F(Views, BrickAtItsVoxelAndCascadesAcrossNestedOnes) {
    const std::vector<bx_ray> rays = rays_down(-0.95f, 0.95f, 0.013f);
    const std::vector<bx_hit> hits = field_->trace(rays, nullptr);
    const std::vector<bxlab::RayView> brick = view(BX_VIEW_BRICK, rays), cascade = view(BX_VIEW_CASCADE, rays);
    const bxc::BakeReadback& rb = field_->readback();
    const std::vector<bxc::Grid> grids = rb.grids();
    std::set<uint32_t> seen;
    size_t map_checks = 0, cascade_checks = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        if (hits[i].t < 0.0f) continue;
        const uint32_t c = cascade[i].value;
        ASSERT_LT(c, 3u);
        seen.insert(c);
        const glm::vec3 p(rays[i].origin.x, rays[i].origin.y, rays[i].origin.z - hits[i].t);
        // The finest cascade whose box holds p more than a voxel in from its sides.
        uint32_t expected = 2;
        for (uint32_t k = 0; k < 3; ++k) {
            const bxc::Grid& g = grids[k];
            const glm::vec3 lo = g.grid_min + g.voxel_size, hi = g.grid_max() - g.voxel_size;
            if (p.x > lo.x && p.y > lo.y && p.x < hi.x && p.y < hi.y) {
                expected = k;
                break;
            }
        }
        const bxc::Grid& g = grids[c];
        const glm::vec3 voxel = (p - g.grid_min) / g.voxel_size;
        const bool inside_one = std::fabs(voxel.x - std::round(voxel.x)) > 0.05f &&
                                std::fabs(voxel.y - std::round(voxel.y)) > 0.05f;
        if (inside_one && expected == c) {
            // The voxel map, logical order: entry x + 64 (y + 64 z) of the cascade's part.
            const uint32_t v[3] = {uint32_t(voxel.x), uint32_t(voxel.y), uint32_t(voxel.z)};
            const uint32_t entry = rb.voxel_map[size_t(c) * BX_CASCADE_VOXELS + v[0] + BX_CASCADE_RES * (v[1] + BX_CASCADE_RES * v[2])];
            EXPECT_EQ(brick[i].value, entry) << "ray " << i << " in cascade " << c;
            ++map_checks;
        }
        // Near a cascade's side the walk may hand over to the next one: only away from them is it exact.
        bool near_side = false;
        for (uint32_t k = 0; k < 3; ++k) {
            const bxc::Grid& gk = grids[k];
            for (int a = 0; a < 2; ++a)
                near_side = near_side || std::fabs(p[a] - gk.grid_min[a]) < 2.0f * gk.voxel_size ||
                            std::fabs(p[a] - gk.grid_max()[a]) < 2.0f * gk.voxel_size;
        }
        if (!near_side) {
            EXPECT_EQ(c, expected) << "ray " << i << " at (" << p.x << ", " << p.y << ")";
            ++cascade_checks;
        }
    }
    EXPECT_EQ(seen, (std::set<uint32_t>{0, 1, 2})) << "every cascade shows up";
    EXPECT_GT(map_checks, rays.size() / 2) << "most hits were checked against the voxel map";
    EXPECT_GT(cascade_checks, rays.size() / 2) << "most hits were checked against the cascade boxes";
}

// uvw is where the hit lies in its voxel; the plane's gradient is 1 brixel per brixel; aabb marks the
// voxel corners (the square crosses the vertical voxel edges there) and nothing in a voxel's middle.
TEST_F(Views, UvwGradientAndVoxelEdges) {
    const std::vector<bx_ray> rays = rays_down(-0.9f, 0.9f, 0.041f);
    const std::vector<bx_hit> hits = field_->trace(rays, nullptr);
    const std::vector<bxlab::RayView> uvw = view(BX_VIEW_UVW, rays), gradient = view(BX_VIEW_GRADIENT, rays);
    const std::vector<bxc::Grid> grids = field_->readback().grids();
    for (size_t i = 0; i < rays.size(); ++i) {
        ASSERT_GE(hits[i].t, 0.0f);
        const bxc::Grid& g = grids[hits[i].cascade];
        const glm::vec3 p(rays[i].origin.x, rays[i].origin.y, rays[i].origin.z - hits[i].t);
        const glm::vec3 voxel = (p - g.grid_min) / g.voxel_size;
        const glm::vec3 expected = voxel - glm::floor(voxel), got = unpack10(uvw[i].value);
        for (int a = 0; a < 3; ++a) {
            // Where the fraction wraps (a voxel face), either side is right.
            const float e = std::fabs(got[a] - expected[a]);
            EXPECT_LT(std::min(e, 1.0f - e), 3.0f / 1023.0f) << "ray " << i << " axis " << a;
        }
        // The R8 code is 1/128 voxel: a cell's gradient is good to a few hundredths; 0.15 is ample.
        EXPECT_NEAR(as_float(gradient[i].value), 1.0f, 0.15f) << "ray " << i;
    }

    // Rays at voxel corners and at voxel middles of the finest cascade, well inside it.
    const bxc::Grid& g = grids[0];
    std::vector<bx_ray> corners, middles;
    for (int y = 24; y <= 40; y += 4)
        for (int x = 24; x <= 40; x += 4) {
            corners.push_back(ray_down(g.grid_min.x + g.voxel_size * float(x), g.grid_min.y + g.voxel_size * float(y)));
            middles.push_back(ray_down(g.grid_min.x + g.voxel_size * (float(x) + 0.5f),
                                       g.grid_min.y + g.voxel_size * (float(y) + 0.5f)));
        }
    for (const bxlab::RayView& v : view(BX_VIEW_AABB, corners)) EXPECT_EQ(v.value, 2u) << "a voxel corner";
    for (const bxlab::RayView& v : view(BX_VIEW_AABB, middles)) EXPECT_EQ(v.value, 0u) << "a voxel's middle";
}

// A ray that crosses `target` at t = 1 coming from target + from (world), and stops at t = 1.
bx_ray ray_at(glm::vec3 target, glm::vec3 from) {
    bx_ray r;
    const glm::vec3 o = target + from;
    r.origin = {o.x, o.y, o.z};
    r.t_min = 0.0f;
    r.direction = {-from.x, -from.y, -from.z};
    r.t_max = 1.0f;
    return r;
}

// Overlays: a ray through the middle of an edge of a box is drawn with that box's overlay bit, a ray
// through the middle of its top face (far from every edge) is not; each ray stops at its target, above
// the square, so nothing hides the edge.
TEST_F(Views, OverlaysDrawTheEdgesOfCascadesTreeNodesAndBoxes) {
    const bxc::BakeReadback& rb = field_->readback();
    ASSERT_EQ(rb.cascade_count(), 3u);
    bx_trace_resources res;
    ASSERT_EQ(bx_get_trace_resources(field_->context(), &res), BX_OK);
    const bx_backend* b = field_->host().backend;

    struct Box {
        glm::vec3 lo, hi;
        uint32_t bit;
    };
    std::vector<Box> boxes;
    for (uint32_t c = 0; c < 3; ++c) {
        const bx_cascade_info& info = rb.infos[c];
        const glm::vec3 lo(info.grid_min.x, info.grid_min.y, info.grid_min.z);
        boxes.push_back({lo, lo + info.voxel_size * float(BX_CASCADE_RES), BX_OVERLAY_CASCADES});
        // The cascade's tree, read back: its root, its first non-empty middle node and bottom node.
        std::vector<uint32_t> tree(2 * BX_TREE_NODES);
        ASSERT_EQ(b->read_buffer(b->user, res.tree, uint64_t(info.tree_offset) * 8u, tree.size() * 4u, tree.data()),
                  BX_OK);
        const float brixel = info.voxel_size / float(BX_BRICK_CELLS);
        auto node_box = [&](uint32_t node, uint32_t bit) {
            const bxtest::Box n = bxtest::unpack_box(tree[2 * node], tree[2 * node + 1] & ~BX_TREE_UNBUILT_BIT);
            const glm::vec3 nlo(float(n.lo[0]), float(n.lo[1]), float(n.lo[2]));
            const glm::vec3 nhi(float(n.hi[0]), float(n.hi[1]), float(n.hi[2]));
            boxes.push_back({lo + nlo * brixel, lo + nhi * brixel, bit});
        };
        ASSERT_NE(tree[2 * BX_TREE_ROOT], BX_AABB_EMPTY) << "cascade " << c << " holds the square";
        node_box(BX_TREE_ROOT, BX_OVERLAY_TREE_ROOT);
        uint32_t middle = 0, bottom = 0;
        while (middle < 64 && tree[2 * (BX_TREE_MIDDLE_BASE + middle)] == BX_AABB_EMPTY) ++middle;
        while (bottom < BX_TREE_MIDDLE_BASE && tree[2 * bottom] == BX_AABB_EMPTY) ++bottom;
        ASSERT_LT(middle, 64u);
        ASSERT_LT(bottom, BX_TREE_MIDDLE_BASE);
        node_box(BX_TREE_MIDDLE_BASE + middle, BX_OVERLAY_TREE_MIDDLE);
        node_box(bottom, BX_OVERLAY_TREE_BOTTOM);
    }
    boxes.push_back({{-0.3f, -0.2f, 0.05f}, {0.4f, 0.5f, 0.3f}, BX_OVERLAY_BOXES});

    bxlab::ViewOptions o;
    o.mode = BX_VIEW_NORMAL;
    o.overlays = BX_OVERLAY_CASCADES | BX_OVERLAY_TREE_ROOT | BX_OVERLAY_TREE_MIDDLE | BX_OVERLAY_TREE_BOTTOM |
                 BX_OVERLAY_BOXES;
    o.overlay_angle = 1e-4f;  // edges 1e-4 x t wide: the targets below are exact, the face middles far
    o.boxes = {boxes.back().lo, boxes.back().hi};
    for (const Box& box : boxes) {
        ASSERT_GT(box.hi.z, kHeight) << "every box reaches above the square";
        const glm::vec3 size = box.hi - box.lo;
        // The middle of the top face's edge along x at y = lo.y, approached from outside (-y, +z), and
        // the middle of the top face, approached from above.
        const glm::vec3 edge(box.lo.x + 0.5f * size.x, box.lo.y, box.hi.z);
        const glm::vec3 face(box.lo.x + 0.5f * size.x, box.lo.y + 0.5f * size.y, box.hi.z);
        const float reach = 0.5f * glm::length(size) + 0.1f;
        const std::vector<bxlab::RayView> v =
            bxlab::run_view(*field_, {ray_at(edge, glm::vec3(0.1f, -0.6f, 0.8f) * reach),
                                      ray_at(face, glm::vec3(0.05f, 0.03f, 1.0f) * reach)},
                            o);
        EXPECT_NE(v[0].overlay & box.bit, 0u) << "an edge of the box with bit " << box.bit;
        if (box.bit == BX_OVERLAY_CASCADES || box.bit == BX_OVERLAY_BOXES) {
            // The only boxes of their kind around these face middles: no edge of theirs is near.
            EXPECT_EQ(v[1].overlay & box.bit, 0u) << "the middle of a face of the box with bit " << box.bit;
        }
    }
    o.overlays = 0;
    for (const Box& box : boxes) {
        const glm::vec3 edge(box.lo.x + 0.5f * (box.hi.x - box.lo.x), box.lo.y, box.hi.z);
        EXPECT_EQ(bxlab::run_view(*field_, {ray_at(edge, glm::vec3(0.1f, -0.6f, 0.8f))}, o)[0].overlay, 0u)
            << "no overlay asked for";
    }
}

}  // namespace

int main(int argc, char** argv) { return bxtest::run_gpu_tests(argc, argv); }
