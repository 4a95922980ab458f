// measure_rays.cpp - ray agreement, dt and normal angle (measure.h), and the bounds (check_bounds).
#include <cmath>
#include <limits>
#include <stdexcept>

#include <glm/glm.hpp>

#include "brixel_conformance/measure.h"

namespace bxc {

RayMeasures measure_rays(const std::vector<bx_ray>& rays, const std::vector<RayTruth>& truth,
                         const std::vector<bx_hit>& hits, const Grid& grid) {
    return measure_rays(rays, truth, hits, std::vector<Grid>{grid});
}

RayMeasures measure_rays(const std::vector<bx_ray>& rays, const std::vector<RayTruth>& truth,
                         const std::vector<bx_hit>& hits, const std::vector<Grid>& grids) {
    if (rays.size() != truth.size() || rays.size() != hits.size())
        throw std::invalid_argument("measure_rays: rays, truth and hits differ in size");
    if (grids.empty()) throw std::invalid_argument("measure_rays: no grid");
    RayMeasures m;
    m.count = rays.size();
    m.cascades.resize(grids.size());
    std::vector<double> dts, angles;
    std::vector<std::vector<double>> cascade_dts(grids.size());
    std::vector<double> iterations(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
        iterations[i] = double(hits[i].iterations);
        if (hits[i].t >= 0.0f && std::isfinite(hits[i].t) && hits[i].cascade < grids.size())
            ++m.cascades[hits[i].cascade].field_hits;
    }
    std::vector<double> perp;
    for (size_t i = 0; i < rays.size(); ++i) {
        const RayTruth& rt = truth[i];
        if (rt.grazing && rt.hit.hit()) {
            GrazingMeasures& g = m.grazing;
            ++g.count;
            bool field_hit = hits[i].t >= 0.0f && std::isfinite(hits[i].t);
            glm::dvec3 o(rays[i].origin.x, rays[i].origin.y, rays[i].origin.z);
            glm::dvec3 d(rays[i].direction.x, rays[i].direction.y, rays[i].direction.z);
            uint32_t ci = grids.size() == 1 ? 0 : finest_containing(grids, glm::vec3(o + rt.hit.t_exact * d));
            const double brixel = grids[ci].brixel();
            if (!field_hit) {
                if (rt.graze_depth_brixels < 2.0f) ++g.agree;
                else ++g.false_misses;
                continue;
            }
            ++g.hit_both;
            double cosine = std::fabs(glm::dot(d, glm::dvec3(rt.hit.normal)));
            double dp = std::fabs(double(hits[i].t) - rt.hit.t_exact) * cosine / brixel;
            perp.push_back(dp);
            if (dp <= 2.0) ++g.agree;
            else ++g.far_hits;
            continue;
        }
        if (!rt.clean) continue;
        ++m.clean;
        bool field_hit = hits[i].t >= 0.0f && std::isfinite(hits[i].t);
        if (!rt.hit.hit()) {
            if (field_hit) ++m.false_hits;
            else ++m.agree;
            continue;
        }
        ++m.clean_hits;
        glm::vec3 o(rays[i].origin.x, rays[i].origin.y, rays[i].origin.z);
        glm::vec3 d(rays[i].direction.x, rays[i].direction.y, rays[i].direction.z);
        uint32_t ci = grids.size() == 1 ? 0 : finest_containing(grids, glm::vec3(glm::dvec3(o) + rt.hit.t_exact * glm::dvec3(d)));
        RayMeasures::PerCascade& pc = m.cascades[ci];
        ++pc.clean_hits;
        if (!field_hit) {
            ++m.false_misses;
            continue;
        }
        const double brixel = grids[ci].brixel();
        double dt = std::fabs(double(hits[i].t) - rt.hit.t_exact) / brixel;
        dts.push_back(dt);
        cascade_dts[ci].push_back(dt);
        if (dt <= 2.0) {
            ++m.agree;
            ++pc.agree;
        } else {
            ++m.far_hits;
        }
        glm::dvec3 dir(rays[i].direction.x, rays[i].direction.y, rays[i].direction.z);
        glm::dvec3 ng(rt.hit.normal);
        if (glm::dot(ng, dir) > 0.0) ng = -ng;  // face the ray
        glm::dvec3 nf(hits[i].normal.x, hits[i].normal.y, hits[i].normal.z);
        double len = glm::length(nf);
        double c = len > 0.0 ? glm::dot(nf / len, ng) : -1.0;
        angles.push_back(std::acos(glm::clamp(c, -1.0, 1.0)) * (180.0 / 3.14159265358979323846));
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    m.agreement = m.clean ? double(m.agree) / double(m.clean) : nan;
    m.clean_fraction = m.count ? double(m.clean) / double(m.count) : nan;
    m.grazing.agreement = m.grazing.count ? double(m.grazing.agree) / double(m.grazing.count) : nan;
    m.grazing.dt_perp = summarize(perp);
    m.dt = summarize(dts);
    m.normal_deg = summarize(angles);
    m.iterations = summarize(iterations);
    for (size_t c = 0; c < grids.size(); ++c) m.cascades[c].dt = summarize(cascade_dts[c]);
    return m;
}

std::vector<BoundCheck> check_bounds(const Measurement& m) {
    auto bound = [](const char* name, double value, double limit, bool at_least) {
        BoundCheck b;
        b.name = name;
        b.value = value;
        b.limit = limit;
        b.at_least = at_least;
        b.pass = at_least ? (value >= limit) : (value <= limit);  // NaN compares false: fails
        return b;
    };
    // The bounds; docs/conformance.md, "Bounds", says why each is what it is.
    const bool closed = m.closed_consistent;
    std::vector<BoundCheck> out = {bound("distance.near.p99", m.distance.near.p99, 0.05, false),
            bound("distance.near.max", m.distance.near.max, 0.5, false),
            bound("distance.local.p99", m.distance.local.p99, 0.5, false),
            bound("distance.local.max", m.distance.local.max, 1.0, false),
            bound("distance.local_unmatched", double(m.distance.local_unmatched), 0.0, false),
            bound("rays.agreement", m.rays.agreement, 0.999, true),
            bound("rays.clean_fraction", m.rays.clean_fraction, 0.9, true),
            bound("rays.dt_p50", m.rays.dt.p50, closed ? 0.05 : 0.25, false),
            bound("rays.dt_p99", m.rays.dt.p99, closed ? 0.5 : 1.0, false),
            bound("rays.normal_deg_p50", m.rays.normal_deg.p50, 3.0, false),
            bound("surface_rays.agreement", m.surface_rays.agreement, 0.999, true),
            bound("validation_errors", double(m.validation_errors), 0.0, false)};
    // Vacuous without grazing rays (a scene may have none; NaN would fail it).
    if (m.rays.grazing.count > 0)
        out.insert(out.end() - 1, bound("rays.grazing.agreement", m.rays.grazing.agreement, 0.95, true));
    return out;
}

}  // namespace bxc
