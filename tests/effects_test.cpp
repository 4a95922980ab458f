// effects_test.cpp - the effects of shaders_hlsl/brixel_effects.hlsli (run by tools/lab/render) against
// answers known in closed form: ambient occlusion on an open plane is 1; on the floor of a 90-degree
// corner it is 1 - (acos(a) - a sqrt(1 - a^2)) / pi at a = (distance to the wall) / (AO distance) (the
// projection of a cosine-weighted direction onto the floor is uniform on the unit disk, and a ray meets the
// wall within the AO distance exactly when that projection reaches past -a); the soft shadow of a sphere
// over a plane follows the penumbra profile integrated from the exact ray-sphere test over the light's
// disk; with a point light, each point's hard visibility of the light (bx_visible) is the ray-sphere test's.
//
// Links: brixel_lab (effects.cpp), brixel_conformance_vulkan, brixel, brixel_vulkan, GTest::gtest.
#include <cmath>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "brixel_conformance/bake.h"
#include "brixel_conformance/fit.h"
#include "effects.h"
#include "gpu_test_support.h"

namespace {

const double kPi = 3.14159265358979323846;

// Two triangles of the quad a, b, c, d (in order around it).
void add_quad(bxc::Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
    const uint32_t base = uint32_t(s.positions.size());
    s.positions.insert(s.positions.end(), {a, b, c, d});
    s.indices.insert(s.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

// A UV sphere of `rings` x 2 `rings` quads, facing outward.
void add_sphere(bxc::Scene& s, glm::vec3 centre, float radius, uint32_t rings) {
    const uint32_t base = uint32_t(s.positions.size()), segments = 2 * rings;
    for (uint32_t i = 0; i <= rings; ++i)
        for (uint32_t j = 0; j <= segments; ++j) {
            const double theta = kPi * double(i) / rings, phi = 2.0 * kPi * double(j) / segments;
            s.positions.push_back(centre + radius * glm::vec3(float(std::sin(theta) * std::cos(phi)),
                                                              float(std::cos(theta)),
                                                              float(std::sin(theta) * std::sin(phi))));
        }
    for (uint32_t i = 0; i < rings; ++i)
        for (uint32_t j = 0; j < segments; ++j) {
            const uint32_t a = base + i * (segments + 1) + j, b = a + segments + 1;
            s.indices.insert(s.indices.end(), {a, a + 1, b + 1, a, b + 1, b});
        }
}

bxc::GpuField bake(const bxc::Scene& scene) {
    return bxc::GpuField(bxtest::gpu()->host(), scene, bxc::fit_cascades(scene, 0.0f, 1));
}

bxlab::EffectPoint point_on_floor(float x, float z, float jitter_x = 0.5f, float jitter_y = 0.5f) {
    bxlab::EffectPoint p;
    p.position = glm::vec3(x, 0.0f, z);
    p.normal = glm::vec3(0.0f, 1.0f, 0.0f);
    p.jitter[0] = jitter_x;
    p.jitter[1] = jitter_y;
    return p;
}

TEST(Effects, OpenPlaneIsUnoccludedAndLit) {
    bxc::Scene scene;
    scene.name = "floor";
    add_quad(scene, {-4, 0, -4}, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4});
    bxc::GpuField field = bake(scene);
    std::vector<bxlab::EffectPoint> points;
    for (float x = -2.0f; x <= 2.0f; x += 0.37f)
        for (float z = -2.0f; z <= 2.0f; z += 0.41f) points.push_back(point_on_floor(x, z, 0.13f * x + 0.5f, 0.7f));
    bxlab::EffectOptions o;
    o.ao_distance = 1.5f;  // well inside the floor from every point: nothing to occlude
    o.light_centre = glm::vec3(0.3f, 3.0f, -0.2f);
    o.light_radius = 0.5f;
    const bxlab::EffectValues v = bxlab::run_effects(field, points, o);
    for (size_t i = 0; i < points.size(); ++i) {
        // Exact: a single ray stopping on the open floor would be a false hit.
        EXPECT_EQ(v.ao[i], 1.0f) << "point " << i;
        EXPECT_EQ(v.shadow[i], 1.0f) << "point " << i;
    }
    EXPECT_EQ(bxtest::gpu()->validation_messages(), 0u);
}

// AO on the floor y = 0 at distance x from the wall x = 0 (both quads 8 x 4 world, far larger than the
// AO distance D = 1), for cosine-weighted rays of length D.
double corner_ao(double x, double distance) {
    const double a = std::min(1.0, x / distance);
    return 1.0 - (std::acos(a) - a * std::sqrt(1.0 - a * a)) / kPi;
}

TEST(Effects, CornerOcclusionMatchesTheAnalyticValue) {
    bxc::Scene scene;
    scene.name = "corner";
    add_quad(scene, {0, 0, -4}, {0, 0, 4}, {4, 0, 4}, {4, 0, -4});  // floor, x >= 0
    add_quad(scene, {0, 0, -4}, {0, 4, -4}, {0, 4, 4}, {0, 0, 4});  // wall, y >= 0
    bxc::GpuField field = bake(scene);
    const float voxel = field.readback().grid().voxel_size;
    const float brixel = voxel / float(BX_BRICK_CELLS);
    bxlab::EffectOptions o;
    o.ao_distance = 1.0f;
    o.ao_samples = 256;  // enough that the stratified estimate's own error is below 0.01
    o.light_centre = glm::vec3(2.0f, 3.0f, 0.0f);
    std::vector<bxlab::EffectPoint> points;
    std::vector<double> expected;
    for (double x : {0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.9, 1.2})
        for (double z : {-0.5, 0.0, 0.6}) {
            points.push_back(point_on_floor(float(x), float(z), float(0.1 + 0.3 * z * z), float(0.2 + x / 3)));
            expected.push_back(corner_ao(x, o.ao_distance));
        }
    const bxlab::EffectValues v = bxlab::run_effects(field, points, o);
    // The field's wall lies within about half a brixel of the quad (its sample accuracy and the trace's),
    // which moves a by half a brixel over D: dAO/da = 2 sqrt(1 - a^2) / pi <= 0.64, so 0.64 * brixel / D, plus
    // 0.01 for the 256-sample estimate.
    const double tolerance = 0.64 * 0.5 * brixel / o.ao_distance + 0.01;
    for (size_t i = 0; i < points.size(); ++i)
        EXPECT_NEAR(v.ao[i], expected[i], tolerance)
            << "x " << points[i].position.x << " z " << points[i].position.z << " (brixel " << brixel << ")";
    EXPECT_EQ(bxtest::gpu()->validation_messages(), 0u);
}

// Fraction of the light's disk (centre l, radius r_light, facing p) whose points p sees past the sphere
// (centre c, radius r): the exact ray-sphere test at the points of a fine polar grid over the disk,
// weighted by area (the quadrature's error is below 1e-3 for the profile below).
double sphere_penumbra(glm::dvec3 p, glm::dvec3 l, double r_light, glm::dvec3 c, double r) {
    const glm::dvec3 axis = glm::normalize(l - p);
    const glm::dvec3 t = glm::normalize(glm::cross(axis, std::fabs(axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
    const glm::dvec3 b = glm::cross(axis, t);
    const int rings = 200, sectors = 400;
    double seen = 0.0, total = 0.0;
    for (int i = 0; i < rings; ++i) {
        const double rho = r_light * (i + 0.5) / rings;
        for (int j = 0; j < sectors; ++j) {
            const double phi = 2.0 * kPi * (j + 0.5) / sectors;
            const glm::dvec3 q = l + rho * (std::cos(phi) * t + std::sin(phi) * b);
            const glm::dvec3 d = glm::normalize(q - p);
            // The ray p + s d meets the sphere for some 0 < s < |q - p| when its closest approach is below r.
            const double s = glm::dot(c - p, d);
            const bool blocked = s > 0.0 && s < glm::length(q - p) && glm::length(p + s * d - c) < r;
            total += rho;
            seen += blocked ? 0.0 : rho;
        }
    }
    return seen / total;
}

// A sphere of radius 0.5 centred 1 above the floor y = 0 (8 x 8), and a light 4 above the floor.
class SphereOverPlane : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        scene_ = new bxc::Scene;
        scene_->name = "sphere over a plane";
        add_quad(*scene_, {-4, 0, -4}, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4});
        add_sphere(*scene_, centre(), radius(), 48);
        field_ = new bxc::GpuField(bake(*scene_));
    }
    static void TearDownTestSuite() {
        delete field_;
        delete scene_;
        field_ = nullptr;
        scene_ = nullptr;
    }
    static glm::vec3 centre() { return {0.0f, 1.0f, 0.0f}; }
    static glm::vec3 light() { return {0.0f, 4.0f, 0.0f}; }
    static float radius() { return 0.5f; }
    static float brixel() { return field_->readback().grid().voxel_size / float(BX_BRICK_CELLS); }
    static bxlab::EffectOptions options(uint32_t shadow_samples, float light_radius) {
        bxlab::EffectOptions o;
        o.ao_distance = 0.5f;
        o.shadow_samples = shadow_samples;
        o.light_centre = light();
        o.light_radius = light_radius;
        return o;
    }

    static bxc::Scene* scene_;
    static bxc::GpuField* field_;
};

bxc::Scene* SphereOverPlane::scene_ = nullptr;
bxc::GpuField* SphereOverPlane::field_ = nullptr;

TEST_F(SphereOverPlane, SoftShadowFollowsTheAnalyticPenumbra) {
    const glm::vec3 centre = SphereOverPlane::centre(), light = SphereOverPlane::light();
    const float radius = SphereOverPlane::radius(), light_radius = 0.6f, brixel = SphereOverPlane::brixel();
    bxc::GpuField& field = *field_;
    const bxlab::EffectOptions o = options(256, light_radius);
    // Along x: the umbra (x < ~0.33), the penumbra (to ~1.13) and full light; two rows of jitter.
    std::vector<bxlab::EffectPoint> points;
    std::vector<double> expected;
    for (double x = 0.0; x <= 1.5; x += 0.05)
        for (float jitter : {0.25f, 0.75f}) {
            points.push_back(point_on_floor(float(x), 0.0f, jitter, 1.0f - jitter));
            expected.push_back(sphere_penumbra(glm::dvec3(x, 0, 0), glm::dvec3(light), light_radius, glm::dvec3(centre),
                                               radius));
        }
    const bxlab::EffectValues v = bxlab::run_effects(field, points, o);
    // The field's sphere is within about half a brixel of the mesh's, which is within 0.1% of its radius of
    // the analytic one (48 rings); a sphere half a brixel larger moves the penumbra's edge by about
    // 0.5 brixel * (4 / 3) (the light is 4 above the floor, the sphere 3 below the light), and the profile's
    // steepest slope is about 1 / (penumbra width 0.8): 0.5 * brixel * 4/3 / 0.8, plus 0.02 for the
    // 256-sample stratified estimate over a disk whose blocked part has a curved edge.
    const double tolerance = 0.5 * brixel * (4.0 / 3.0) / 0.8 + 0.02;
    double worst = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
        EXPECT_NEAR(v.shadow[i], expected[i], tolerance) << "x " << points[i].position.x << " (brixel " << brixel << ")";
        worst = std::max(worst, std::fabs(v.shadow[i] - expected[i]));
    }
    EXPECT_LT(expected.front(), 0.01) << "the profile starts in the umbra";
    EXPECT_GT(expected.back(), 0.99) << "and ends in full light";
    RecordProperty("worst_shadow_error", std::to_string(worst));
    EXPECT_EQ(bxtest::gpu()->validation_messages(), 0u);
}

TEST_F(SphereOverPlane, PointLightShadowIsTheExactVisibility) {
    const float radius = SphereOverPlane::radius(), brixel = SphereOverPlane::brixel();
    bxc::GpuField& field = *field_;
    const bxlab::EffectOptions o = options(4, 0.0f);
    // The hard shadow's edge on the floor: the ray to the light grazes the sphere at x_edge, where the ray's
    // angle from the vertical is asin(r / 3) (the sphere is 3 below the light): x_edge = 4 tan(asin(r / 3)).
    const double edge = 4.0 * std::tan(std::asin(radius / 3.0));
    std::vector<bxlab::EffectPoint> points;
    std::vector<float> expected;
    for (double x = 0.0; x <= 1.2; x += 0.02) {
        // Points within 3 brixels (x 4/3, projected) of the edge could go either way.
        if (std::fabs(x - edge) < 3.0 * brixel * 4.0 / 3.0) continue;
        for (double z : {0.0, 0.3}) {
            const double rho = std::sqrt(x * x + z * z);
            points.push_back(point_on_floor(float(x), float(z)));
            expected.push_back(rho < edge ? 0.0f : 1.0f);
        }
    }
    const bxlab::EffectValues v = bxlab::run_effects(field, points, o);
    size_t shadowed = 0;
    for (size_t i = 0; i < points.size(); ++i) {
        EXPECT_EQ(v.shadow[i], expected[i]) << "x " << points[i].position.x << " z " << points[i].position.z;
        shadowed += expected[i] == 0.0f ? 1 : 0;
    }
    EXPECT_GT(shadowed, 10u);
    EXPECT_LT(shadowed, points.size() - 10u);
    EXPECT_EQ(bxtest::gpu()->validation_messages(), 0u);
}

}  // namespace

int main(int argc, char** argv) { return bxtest::run_gpu_tests(argc, argv); }
