// rays.cpp - seeded measurement rays and their Embree classification (rays.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <glm/glm.hpp>

#include "brixel_conformance/random.h"
#include "brixel_conformance/rays.h"
#include "parallel.h"

namespace bxc {
namespace {

// Area-weighted random points on the scene's triangles.
class SurfaceSampler {
public:
    explicit SurfaceSampler(const Scene& scene) : scene_(scene) {
        double total = 0.0;
        cdf_.reserve(scene.triangle_count());
        for (size_t t = 0; t < scene.triangle_count(); ++t) {
            glm::dvec3 a, b, c;
            corners(t, a, b, c);
            total += 0.5 * glm::length(glm::cross(b - a, c - a));
            cdf_.push_back(total);
        }
        if (!(total > 0.0)) throw std::runtime_error("scene '" + scene.name + "' has no area");
    }
    // A point (world) and, in *tri (when not NULL), its triangle.
    glm::dvec3 sample(Rng& rng, size_t* tri = nullptr) const {
        double u = rng.uniform() * cdf_.back();
        size_t t = size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin());
        t = std::min(t, cdf_.size() - 1);
        if (tri) *tri = t;
        double su = std::sqrt(rng.uniform());
        double v = rng.uniform();
        glm::dvec3 a, b, c;
        corners(t, a, b, c);
        double b0 = 1.0 - su, b1 = v * su;
        return b0 * a + b1 * b + (1.0 - b0 - b1) * c;
    }

    void corners(size_t t, glm::dvec3& a, glm::dvec3& b, glm::dvec3& c) const {
        a = glm::dvec3(scene_.positions[scene_.indices[3 * t]]);
        b = glm::dvec3(scene_.positions[scene_.indices[3 * t + 1]]);
        c = glm::dvec3(scene_.positions[scene_.indices[3 * t + 2]]);
    }

private:
    const Scene& scene_;
    std::vector<double> cdf_;
};

// How deep (brixels, capped at 2) a ray goes behind the surface it grazes at `hit`: the largest distance
// to the scene of 16 points on [t_hit, end], end = the next hit after this one, t_hit + 4 brixels / |cos|
// or t_max, whichever comes first. A silhouette graze stays shallow; a ray that crosses the surface at a
// grazing angle gets deeper than 2 brixels within 4 brixels / |cos| (or ends on a hit there).
float graze_depth(const GroundTruth& truth, const bx_ray& r, const GroundTruthHit& hit, float cosine, float brixel) {
    glm::dvec3 o(r.origin.x, r.origin.y, r.origin.z), d(r.direction.x, r.direction.y, r.direction.z);
    double t0 = hit.t_exact;
    double end = std::min(double(r.t_max), t0 + 4.0 * double(brixel) / std::max(double(cosine), 1e-6));
    GroundTruthHit next = truth.intersect(glm::vec3(o), glm::vec3(d), float(t0 + 1e-4 * brixel), float(end), hit.prim);
    if (next.hit()) end = std::min(end, next.t_exact);
    double deepest = 0.0, radius = 2.0 * double(brixel);
    for (int i = 1; i <= 16; ++i) {
        double dist = truth.closest_distance_exact(o + d * (t0 + (end - t0) * (i / 16.0)), radius);
        deepest = std::max(deepest, std::min(dist, radius));
    }
    return float(deepest / double(brixel));
}

}  // namespace

bool clip_to_box(glm::vec3 origin, glm::vec3 dir, glm::vec3 lo, glm::vec3 hi, float& t0, float& t1) {
    float a = 0.0f, b = std::numeric_limits<float>::infinity();
    for (int k = 0; k < 3; ++k) {
        if (dir[k] == 0.0f) {
            if (origin[k] < lo[k] || origin[k] > hi[k]) return false;
            continue;
        }
        float inv = 1.0f / dir[k];
        float ta = (lo[k] - origin[k]) * inv, tb = (hi[k] - origin[k]) * inv;
        if (ta > tb) std::swap(ta, tb);
        a = std::max(a, ta);
        b = std::min(b, tb);
    }
    if (!(a < b)) return false;
    t0 = a;
    t1 = b;
    return true;
}

std::vector<bx_ray> make_rays(const Scene& scene, const GroundTruth& truth, const Grid& grid, uint32_t count,
                              uint64_t seed) {
    Aabb box = scene_fit_bounds(scene);
    glm::dvec3 center = 0.5 * (glm::dvec3(box.min) + glm::dvec3(box.max));
    double brixel = grid.brixel();
    double radius = 0.5 * glm::length(glm::dvec3(box.max) - glm::dvec3(box.min)) + 2.0 * brixel;
    SurfaceSampler surface(scene);
    Rng rng(seed);
    glm::vec3 lo = grid.grid_min, hi = grid.grid_max();
    const float clearance = float(2.0 * brixel);
    std::vector<bx_ray> rays;
    rays.reserve(count);
    for (uint32_t i = 0; i < count; ++i) {
        bool outside = i < count / 2;
        for (int attempt = 0;; ++attempt) {
            if (attempt == 100000)
                throw std::runtime_error("make_rays: no ray start 2 brixels from the surface in the cascade");
            glm::dvec3 origin, dir;
            if (outside) {
                origin = center + radius * rng.unit_vector();
                dir = surface.sample(rng) - origin;
                double len = glm::length(dir);
                if (!(len > 0.0)) continue;
                dir /= len;
            } else {
                origin = rng.in_box(glm::dvec3(lo), glm::dvec3(hi));
                dir = rng.unit_vector();
            }
            glm::vec3 o(origin), d(dir);
            float t0, t1;
            if (!clip_to_box(o, d, lo, hi, t0, t1)) continue;
            if (truth.closest_distance(o + t0 * d, clearance) < clearance) continue;
            bx_ray ray;
            ray.origin = {o.x, o.y, o.z};
            ray.t_min = t0;
            ray.direction = {d.x, d.y, d.z};
            ray.t_max = t1;
            rays.push_back(ray);
            break;
        }
    }
    return rays;
}

std::vector<RayTruth> classify_rays(const GroundTruth& truth, const std::vector<bx_ray>& rays, const Grid& grid) {
    return classify_rays(truth, rays, std::vector<Grid>{grid});
}

std::vector<RayTruth> classify_rays(const GroundTruth& truth, const std::vector<bx_ray>& rays,
                                    const std::vector<Grid>& grids) {
    if (grids.empty()) throw std::invalid_argument("classify_rays: no grid");
    std::vector<RayTruth> out(rays.size());
    const float brixel = grids.back().brixel();  // the coarsest: the largest brixel
    parallel_for(rays.size(), 64, [&](size_t begin, size_t end, unsigned) {
        for (size_t i = begin; i < end; ++i) {
            const bx_ray& r = rays[i];
            glm::vec3 o(r.origin.x, r.origin.y, r.origin.z), d(r.direction.x, r.direction.y, r.direction.z);
            RayTruth& rt = out[i];
            rt.hit = truth.intersect(o, d, r.t_min, r.t_max);
            if (rt.hit.hit()) {
                float cosine = std::fabs(glm::dot(d, rt.hit.normal));
                rt.clean = cosine >= 0.1f;
                rt.grazing = !rt.clean;
                if (rt.grazing) rt.graze_depth_brixels = graze_depth(truth, r, rt.hit, cosine, brixel);
                continue;
            }
            float approach = truth.segment_closest_approach(o + r.t_min * d, o + r.t_max * d, 2.0f * brixel);
            rt.approach_brixels = approach / brixel;
            rt.clean = approach >= 2.0f * brixel;
            if (rt.clean || grids.size() == 1) continue;
            // Within 2 coarsest brixels somewhere: judge each piece of the segment in the brixels of the
            // finest cascade containing it. Piece of cascade k: inside box k, outside box k-1 (nested boxes),
            // i.e. [a_k, b_k] minus [a_{k-1}, b_{k-1}]: at most two intervals.
            float worst = INFINITY;
            float prev0 = 0, prev1 = -1;  // interval of the next finer cascade (empty at first)
            for (size_t k = 0; k < grids.size(); ++k) {
                float t0, t1;
                bool inside = clip_to_box(o, d, grids[k].grid_min, grids[k].grid_max(), t0, t1);
                if (k + 1 == grids.size()) inside = true;  // the coarsest takes everything left over
                if (!inside) continue;
                t0 = std::max(t0, r.t_min);
                t1 = std::min(t1, r.t_max);
                if (k + 1 == grids.size()) {
                    t0 = r.t_min;
                    t1 = r.t_max;
                }
                if (!(t0 < t1)) continue;
                const float b = grids[k].brixel();
                float pieces[2][2] = {{t0, t1}, {1, 0}};
                if (prev0 < prev1) {  // cut out the finer cascade's interval
                    pieces[0][0] = t0;
                    pieces[0][1] = std::min(t1, prev0);
                    pieces[1][0] = std::max(t0, prev1);
                    pieces[1][1] = t1;
                }
                for (auto& p : pieces) {
                    if (!(p[0] < p[1])) continue;
                    float a = truth.segment_closest_approach(o + p[0] * d, o + p[1] * d, 2.0f * b);
                    worst = std::min(worst, a / b);
                }
                if (prev0 < prev1) {
                    prev0 = std::min(prev0, t0);
                    prev1 = std::max(prev1, t1);
                } else {
                    prev0 = t0;
                    prev1 = t1;
                }
            }
            rt.approach_brixels = worst;
            rt.clean = worst >= 2.0f;
        }
    });
    return out;
}

std::vector<SurfaceRay> make_surface_rays(const Scene& scene, const Grid& grid, uint32_t count, uint64_t seed) {
    const double brixel = grid.brixel();
    SurfaceSampler surface(scene);
    Rng rng(seed);
    const glm::vec3 lo = grid.grid_min, hi = grid.grid_max();
    const float t_min = float(brixel);
    std::vector<SurfaceRay> rays;
    rays.reserve(count);
    for (uint32_t i = 0; i < count; ++i) {
        for (int attempt = 0;; ++attempt) {
            if (attempt == 100000) throw std::runtime_error("make_surface_rays: no surface ray in the cascade");
            size_t tri = 0;
            glm::dvec3 p = surface.sample(rng, &tri);
            glm::dvec3 a, b, c;
            surface.corners(tri, a, b, c);
            glm::dvec3 n = glm::cross(b - a, c - a);
            double len = glm::length(n);
            double side = rng.uniform() < 0.5 ? 1.0 : -1.0;
            double u = rng.uniform();
            // Uniform on the hemisphere of n: cos uniform in (0, 1], azimuth uniform.
            double cos_theta = 1.0 - rng.uniform();
            double phi = 2.0 * 3.14159265358979323846 * rng.uniform();
            if (!(len > 0.0)) continue;
            n *= side / len;
            glm::dvec3 e = std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
            glm::dvec3 t1 = glm::normalize(glm::cross(n, e)), t2 = glm::cross(n, t1);
            double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
            glm::dvec3 dir = glm::normalize(n * cos_theta + t1 * (sin_theta * std::cos(phi)) +
                                            t2 * (sin_theta * std::sin(phi)));
            double offset = u * 0.1 * brixel;
            glm::vec3 o(p + n * offset), d(dir);
            float c0, c1;
            if (!clip_to_box(o, d, lo, hi, c0, c1) || c0 > 0.0f || !(c1 > t_min)) continue;
            SurfaceRay sr;
            sr.ray.origin = {o.x, o.y, o.z};
            sr.ray.t_min = t_min;
            sr.ray.direction = {d.x, d.y, d.z};
            sr.ray.t_max = c1;
            sr.start_prim = uint32_t(tri);
            sr.cos_start = float(glm::dot(glm::dvec3(d), n));
            sr.offset = float(offset);
            double clear = std::max(2.0 * brixel, (2.0 * brixel - offset) / std::max(double(sr.cos_start), 1e-6));
            sr.t_clear = float(std::min(clear, 1e30));
            rays.push_back(sr);
            break;
        }
    }
    return rays;
}

std::vector<bx_ray> surface_bx_rays(const std::vector<SurfaceRay>& rays) {
    std::vector<bx_ray> out;
    out.reserve(rays.size());
    for (const SurfaceRay& r : rays) out.push_back(r.ray);
    return out;
}

std::vector<RayTruth> classify_surface_rays(const GroundTruth& truth, const std::vector<SurfaceRay>& rays,
                                            const Grid& grid) {
    std::vector<RayTruth> out(rays.size());
    const float brixel = grid.brixel();
    parallel_for(rays.size(), 64, [&](size_t begin, size_t end, unsigned) {
        for (size_t i = begin; i < end; ++i) {
            const SurfaceRay& sr = rays[i];
            const bx_ray& r = sr.ray;
            glm::vec3 o(r.origin.x, r.origin.y, r.origin.z), d(r.direction.x, r.direction.y, r.direction.z);
            RayTruth& rt = out[i];
            rt.hit = truth.intersect(o, d, r.t_min, r.t_max, sr.start_prim);
            bool leaves = sr.cos_start >= 0.1f;
            if (rt.hit.hit()) {
                float cosine = std::fabs(glm::dot(d, rt.hit.normal));
                rt.clean = leaves && rt.hit.t_exact >= double(sr.t_clear) && cosine >= 0.1f;
                continue;
            }
            if (!(sr.t_clear < r.t_max)) {
                rt.clean = leaves;
                continue;
            }
            float approach = truth.segment_closest_approach(o + sr.t_clear * d, o + r.t_max * d, 2.0f * brixel);
            rt.approach_brixels = approach / brixel;
            rt.clean = leaves && approach >= 2.0f * brixel;
        }
    });
    return out;
}

}  // namespace bxc
