// ground_truth.cpp - Embree 3 wrapper (ground_truth.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

#include "brixel_conformance/embree_scene.h"
#include "brixel_conformance/ground_truth.h"

namespace bxc {

struct GroundTruth::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;
    std::string error;  // first Embree error, filled by the device's error function

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
    void tri(uint32_t i, glm::vec3& a, glm::vec3& b, glm::vec3& c) const {
        a = positions[indices[3 * i]];
        b = positions[indices[3 * i + 1]];
        c = positions[indices[3 * i + 2]];
    }
};

namespace {

void on_embree_error(void* user, RTCError code, const char* message) {
    auto* impl = static_cast<GroundTruth::Impl*>(user);
    if (impl->error.empty()) impl->error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

double distance2_to_triangle(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    return point_triangle_distance2(p, a, b, c);
}

// Closest point on segment [a, b] to p.
glm::dvec3 closest_on_segment(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b) {
    glm::dvec3 ab = b - a;
    double l2 = glm::dot(ab, ab);
    double t = l2 > 0.0 ? glm::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    return a + t * ab;
}

// Largest |coordinate| of p (world): the scale of p's float rounding.
double max_abs(glm::dvec3 p) { return std::max(std::fabs(p.x), std::max(std::fabs(p.y), std::fabs(p.z))); }

// What a float query at p (world, double) can be off by: p's own rounding to float plus a few float ulps
// of Embree's sphere/box and distance arithmetic at coordinates up to |p| + r (world).
double float_pad(glm::dvec3 p, double r) {
    glm::dvec3 pf = glm::dvec3(glm::vec3(p));
    return glm::length(pf - p) + 16.0 * double(std::numeric_limits<float>::epsilon()) * (max_abs(p) + r) + 1e-30;
}

// float(v) rounded up (a radius that must not shrink).
float float_up(double v) {
    float f = float(v);
    return double(f) < v ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

struct ClosestQuery {
    const GroundTruth::Impl* impl;
    glm::dvec3 p;   // world, double: every distance is computed relative to it
    double best2;   // world^2: the best so far (starts at radius^2; only strictly smaller counts)
    double pad;     // world: added to the Embree radius when it shrinks
    bool found;
};

bool closest_callback(RTCPointQueryFunctionArguments* args) {
    auto* q = static_cast<ClosestQuery*>(args->userPtr);
    glm::vec3 a, b, c;
    q->impl->tri(args->primID, a, b, c);
    double d2 = distance2_to_triangle(q->p, a, b, c);
    if (d2 < q->best2) {
        q->best2 = d2;
        q->found = true;
        // Shrink the search, but keep the padding: Embree culls in float.
        args->query->radius = float_up(std::sqrt(d2) + q->pad);
        return true;
    }
    return false;
}

struct CollectQuery {
    std::vector<uint32_t>* prims;
};

bool collect_callback(RTCPointQueryFunctionArguments* args) {
    static_cast<CollectQuery*>(args->userPtr)->prims->push_back(args->primID);
    return false;
}

// An intersect context whose filter records every triangle Embree's test hits and rejects it, so that
// traversal goes on and the ray reports all triangles on [tnear, tfar], not only the first.
struct CollectContext {
    RTCIntersectContext context;  // first member: Embree hands &context back to the filter
    std::vector<uint32_t>* prims;
};

void collect_filter(const RTCFilterFunctionNArguments* args) {
    const auto* c = reinterpret_cast<const CollectContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        c->prims->push_back(RTCHitN_primID(args->hit, args->N, i));
        args->valid[i] = 0;
    }
}

}  // namespace

GroundTruth::GroundTruth(const Scene& scene) : impl_(new Impl) {
    if (scene.indices.empty() || scene.indices.size() % 3 != 0)
        throw std::runtime_error("GroundTruth: scene '" + scene.name + "' has no triangles");
    impl_->positions = scene.positions;
    impl_->indices = scene.indices;
    for (uint32_t i : impl_->indices)
        if (i >= impl_->positions.size()) throw std::runtime_error("GroundTruth: index out of range");
    impl_->device = rtcNewDevice(nullptr);
    if (!impl_->device) throw std::runtime_error("GroundTruth: rtcNewDevice failed");
    rtcSetDeviceErrorFunction(impl_->device, on_embree_error, impl_.get());
    impl_->scene = rtcNewScene(impl_->device);
    rtcSetSceneFlags(impl_->scene, RTCSceneFlags(RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION));
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
    bool attached = embree_attach_triangles(impl_->device, impl_->scene, scene, RTC_BUILD_QUALITY_HIGH);
    rtcCommitScene(impl_->scene);
    if (!impl_->error.empty() || !attached) throw std::runtime_error("GroundTruth: " + impl_->error);
}

GroundTruth::~GroundTruth() = default;

uint32_t GroundTruth::triangle_count() const { return uint32_t(impl_->indices.size() / 3); }

void GroundTruth::triangle(uint32_t i, glm::vec3& a, glm::vec3& b, glm::vec3& c) const { impl_->tri(i, a, b, c); }

float GroundTruth::closest_distance(glm::vec3 p, float radius) const {
    return float(closest_distance_exact(glm::dvec3(p), double(radius)));
}

double GroundTruth::closest_distance_exact(glm::dvec3 p, double radius) const {
    double pad = float_pad(p, radius);
    RTCPointQuery query;
    query.x = float(p.x);
    query.y = float(p.y);
    query.z = float(p.z);
    query.time = 0.0f;
    query.radius = float_up(radius + pad);
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    ClosestQuery q{impl_.get(), p, radius * radius, pad, false};
    rtcPointQuery(impl_->scene, &query, &context, closest_callback, &q);
    return q.found ? std::sqrt(q.best2) : std::numeric_limits<double>::infinity();
}

GroundTruthHit GroundTruth::intersect(glm::vec3 origin, glm::vec3 dir, float tnear, float tfar, uint32_t skip) const {
    const glm::dvec3 o(origin), d(dir);
    const double eps = double(std::numeric_limits<float>::epsilon());
    // Embree's t and its robust triangle test are float: a candidate may be off by some ulps of the
    // coordinates along the ray, so it collects over a slightly wider interval than asked.
    double t_end = std::isfinite(tfar) ? double(tfar) : 0.0;
    double margin = 64.0 * eps * (max_abs(o) + t_end) + 1e-30;
    std::vector<uint32_t> prims;
    auto collect = [&](glm::dvec3 ro, double t0, double t1) {
        CollectContext cc;
        rtcInitIntersectContext(&cc.context);
        cc.context.filter = collect_filter;
        cc.prims = &prims;
        float f0 = float(std::max(0.0, t0)), f1 = std::isfinite(t1) ? float_up(t1) : std::numeric_limits<float>::infinity();
        RTCRayHit rh = embree_ray_hit(glm::vec3(ro), dir, f0, f1);
        rtcIntersect1(impl_->scene, &cc.context, &rh);
    };
    GroundTruthHit hit;
    uint32_t best_prim = UINT32_MAX;
    double best_t = std::numeric_limits<double>::infinity();
    auto judge = [&]() {
        for (uint32_t prim : prims) {
            if (prim == skip) continue;
            glm::vec3 a, b, c;
            impl_->tri(prim, a, b, c);
            double t = ray_triangle_t(o, d, a, b, c);
            if (t < double(tnear) || t > double(tfar)) continue;
            if (t < best_t || (t == best_t && prim < best_prim)) {
                best_t = t;
                best_prim = prim;
            }
        }
        prims.clear();
    };
    // The ray itself over [tnear, tfar] (every triangle on it, not only Embree's first).
    collect(o, double(tnear) - margin, double(tfar) + margin);
    judge();
    // Four rays a few float ulps beside it, up to the best hit so far: a hit exactly on an edge or vertex
    // that Embree's float test missed lies inside a neighbouring triangle, or inside the same one, for
    // at least one of them.
    double t_stop = std::isfinite(best_t) ? best_t : double(tfar);
    double end_scale = max_abs(o) + (std::isfinite(t_stop) ? t_stop : 0.0);
    double offset = 8.0 * eps * end_scale + 1e-30;
    glm::dvec3 u = std::fabs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    u = glm::normalize(glm::cross(d, u));
    glm::dvec3 v = glm::cross(d, u);
    for (glm::dvec3 side : {u, -u, v, -v}) collect(o + offset * side, double(tnear) - margin, t_stop + margin);
    judge();
    if (best_prim == UINT32_MAX) return hit;
    hit.t_exact = best_t;
    hit.t = float(best_t);
    hit.prim = best_prim;
    glm::vec3 a, b, c;
    impl_->tri(hit.prim, a, b, c);
    glm::dvec3 n = glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
    double len = glm::length(n);
    hit.normal = len > 0.0 ? glm::vec3(n / len) : -dir;
    return hit;
}

float GroundTruth::segment_closest_approach(glm::vec3 a, glm::vec3 b, float limit) const {
    return float(segment_closest_approach_exact(glm::dvec3(a), glm::dvec3(b), double(limit)));
}

double GroundTruth::segment_closest_approach_exact(glm::dvec3 a, glm::dvec3 b, double limit) const {
    std::vector<uint32_t> prims;
    CollectQuery collect{&prims};
    double len = glm::length(b - a);
    int samples = std::max(1, int(std::ceil(len / limit)));
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    for (int i = 0; i <= samples; ++i) {
        glm::dvec3 p = a + (b - a) * (double(i) / samples);
        RTCPointQuery query;
        query.x = float(p.x);
        query.y = float(p.y);
        query.z = float(p.z);
        query.time = 0.0f;
        // 1.5 limit covers every point within `limit` of the segment (samples at most `limit` apart).
        query.radius = float_up(1.5 * limit + float_pad(p, 1.5 * limit));
        rtcPointQuery(impl_->scene, &query, &context, collect_callback, &collect);
    }
    std::sort(prims.begin(), prims.end());
    prims.erase(std::unique(prims.begin(), prims.end()), prims.end());
    double best = std::numeric_limits<double>::infinity();
    for (uint32_t prim : prims) {
        glm::vec3 ta, tb, tc;
        impl_->tri(prim, ta, tb, tc);
        best = std::min(best, segment_triangle_distance(a, b, ta, tb, tc));
        if (best == 0.0) break;
    }
    return best;
}

double ray_triangle_t(glm::dvec3 o, glm::dvec3 d, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    // Relative to the ray origin: the arithmetic scales with the distances, not the coordinates.
    a -= o;
    b -= o;
    c -= o;
    glm::dvec3 e1 = b - a, e2 = c - a;
    glm::dvec3 h = glm::cross(d, e2);
    double det = glm::dot(e1, h);
    if (!(std::fabs(det) > 0.0)) return -1.0;
    glm::dvec3 s = -a;
    double u = glm::dot(s, h) / det;
    glm::dvec3 q = glm::cross(s, e1);
    double v = glm::dot(d, q) / det;
    const double slack = 1e-12;
    if (!(u >= -slack && v >= -slack && u + v <= 1.0 + slack)) return -1.0;
    return glm::dot(e2, q) / det;
}

double point_triangle_distance2(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    // Relative to a, so that the arithmetic scales with the triangle, not with the coordinates.
    p -= a;
    b -= a;
    c -= a;
    const glm::dvec3 o(0.0);
    const glm::dvec3 n = glm::cross(b, c);
    // A triangle is degenerate (a segment or a point) when its normal is at the rounding level of the
    // cross product (sin of its angle below 1e-12): the normal's direction is then noise, and the nearest
    // of its edges is the exact answer. Otherwise p's projection is inside when p lies on the inner side of
    // all three edge planes (each spanned by the normal and an edge): the plane distance; else the nearest
    // edge. No region test compares products of two long edges (a collinear triangle's rounding made
    // Ericson's region tests pick a vertex 2.8 voxels away from a needle that passes 0.07 voxels from p).
    const double n2 = glm::dot(n, n);
    if (n2 > 1e-24 * glm::dot(b, b) * glm::dot(c, c)) {
        const bool inside = glm::dot(glm::cross(n, b), p) >= 0.0 && glm::dot(glm::cross(n, c - b), p - b) >= 0.0 &&
                            glm::dot(glm::cross(n, -c), p - c) >= 0.0;
        if (inside) {
            const double s = glm::dot(n, p);
            return s * s / n2;
        }
    }
    const glm::dvec3 q1 = closest_on_segment(p, o, b), q2 = closest_on_segment(p, b, c), q3 = closest_on_segment(p, c, o);
    const double e1 = glm::dot(p - q1, p - q1), e2 = glm::dot(p - q2, p - q2), e3 = glm::dot(p - q3, p - q3);
    return std::min(e1, std::min(e2, e3));
}

double segment_segment_distance(glm::dvec3 p0, glm::dvec3 p1, glm::dvec3 q0, glm::dvec3 q1) {
    glm::dvec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
    double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
    double s = 0.0, t = 0.0;
    const double eps = 1e-30;
    if (a <= eps && e <= eps) return glm::length(r);
    if (a <= eps) {
        t = glm::clamp(f / e, 0.0, 1.0);
    } else {
        double c = glm::dot(d1, r);
        if (e <= eps) {
            s = glm::clamp(-c / a, 0.0, 1.0);
        } else {
            double b = glm::dot(d1, d2);
            double denom = a * e - b * b;
            s = denom > 0.0 ? glm::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
            t = (b * s + f) / e;
            if (t < 0.0) {
                t = 0.0;
                s = glm::clamp(-c / a, 0.0, 1.0);
            } else if (t > 1.0) {
                t = 1.0;
                s = glm::clamp((b - c) / a, 0.0, 1.0);
            }
        }
    }
    return glm::length((p0 + d1 * s) - (q0 + d2 * t));
}

double segment_triangle_distance(glm::dvec3 p, glm::dvec3 q, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    // Does the segment cross the triangle? (Moeller-Trumbore with the segment parameter in [0, 1].)
    glm::dvec3 d = q - p, e1 = b - a, e2 = c - a;
    glm::dvec3 h = glm::cross(d, e2);
    double det = glm::dot(e1, h);
    if (std::fabs(det) > 0.0) {
        glm::dvec3 s = p - a;
        double u = glm::dot(s, h) / det;
        glm::dvec3 k = glm::cross(s, e1);
        double v = glm::dot(d, k) / det;
        double t = glm::dot(e2, k) / det;
        if (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t >= 0.0 && t <= 1.0) return 0.0;
    }
    double best = std::min(segment_segment_distance(p, q, a, b),
                           std::min(segment_segment_distance(p, q, b, c), segment_segment_distance(p, q, c, a)));
    best = std::min(best, std::sqrt(distance2_to_triangle(p, a, b, c)));
    best = std::min(best, std::sqrt(distance2_to_triangle(q, a, b, c)));
    return best;
}

}  // namespace bxc
