// json.cpp - hand-written JSON for the Measurement (json.h).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "brixel_conformance/json.h"

namespace bxc {
namespace {

std::string num(double v) { return json_number(v); }
std::string summary(const Summary& s) { return json_summary(s); }

}  // namespace

std::string json_number(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string json_summary(const Summary& s) {
    return "{\"count\": " + std::to_string(s.count) + ", \"p50\": " + json_number(s.p50) +
           ", \"p99\": " + json_number(s.p99) + ", \"max\": " + json_number(s.max) + "}";
}

std::string json_quote(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += char(c);
                }
        }
    }
    return out + "\"";
}

std::string to_json(const Measurement& m) {
    std::ostringstream o;
    o << "{\n";
    o << "  \"mesh\": " << json_quote(m.mesh) << ",\n";
    o << "  \"triangles\": " << m.triangles << ",\n";
    o << "  \"cascade\": {\"resolution\": " << m.resolution << ", \"voxel_size\": " << num(m.voxel_size)
      << ", \"brixel_size\": " << num(m.brixel_size) << ", \"min\": [" << num(m.grid_min[0]) << ", "
      << num(m.grid_min[1]) << ", " << num(m.grid_min[2]) << "]},\n";
    o << "  \"cascade_count\": " << m.cascade_count << ",\n";
    o << "  \"bricks\": " << m.bricks << ",\n";
    o << "  \"gpu_bytes\": " << m.gpu_bytes << ",\n";
    o << "  \"distance\": {\n    \"near\": " << summary(m.distance.near) << ",\n    \"local\": "
      << summary(m.distance.local) << ",\n    \"bricks_in_voxel_map\": " << m.distance.bricks
      << ", \"bad_brick_ids\": " << m.distance.bad_brick_ids << ", \"local_unmatched\": " << m.distance.local_unmatched
      << "\n  },\n";
    const RayMeasures& r = m.rays;
    o << "  \"rays\": {\"count\": " << r.count << ", \"clean\": " << r.clean << ", \"agreement\": " << num(r.agreement)
      << ", \"dt_p50\": " << num(r.dt.p50) << ", \"dt_p99\": " << num(r.dt.p99) << ", \"normal_deg_p50\": "
      << num(r.normal_deg.p50) << ",\n           \"clean_hits\": " << r.clean_hits << ", \"agree\": " << r.agree
      << ", \"false_misses\": " << r.false_misses << ", \"false_hits\": " << r.false_hits << ", \"far_hits\": "
      << r.far_hits << ", \"dt_max\": " << num(r.dt.max) << ", \"normal_deg_p99\": " << num(r.normal_deg.p99)
      << ", \"seed\": " << m.seed << ",\n           \"iterations_p99\": " << num(r.iterations.p99)
      << ", \"iterations_max\": " << num(r.iterations.max) << ", \"brixel\": \"finest cascade containing the hit\",\n"
      << "           \"clean_fraction\": " << num(r.clean_fraction) << ", \"dt_source\": \"double-precision reference\",\n"
      << "           \"grazing\": {\"count\": " << r.grazing.count << ", \"hit_both\": " << r.grazing.hit_both
      << ", \"agree\": " << r.grazing.agree << ", \"agreement\": " << num(r.grazing.agreement)
      << ", \"false_misses\": " << r.grazing.false_misses << ", \"far_hits\": " << r.grazing.far_hits
      << ", \"dt_perp\": " << summary(r.grazing.dt_perp) << "}},\n";
    const RayMeasures& sr = m.surface_rays;
    o << "  \"surface_rays\": {\"count\": " << sr.count << ", \"clean\": " << sr.clean << ", \"clean_fraction\": "
      << num(sr.clean_fraction) << ", \"clean_hits\": " << sr.clean_hits << ", \"agree\": " << sr.agree
      << ", \"agreement\": " << num(sr.agreement) << ", \"false_hits\": " << sr.false_hits << ", \"false_misses\": "
      << sr.false_misses << ", \"far_hits\": " << sr.far_hits << ", \"dt\": " << summary(sr.dt)
      << ", \"normal_deg_p50\": " << num(sr.normal_deg.p50) << "},\n";
    o << "  \"closed_consistent\": " << (m.closed_consistent ? "true" : "false") << ",\n";
    o << "  \"cascades\": [";
    for (size_t i = 0; i < m.cascades.size(); ++i) {
        const CascadeMeasurement& c = m.cascades[i];
        o << (i ? ",\n    " : "\n    ") << "{\"index\": " << c.index << ", \"voxel_size\": " << num(c.voxel_size)
          << ", \"brixel_size\": " << num(c.brixel_size) << ", \"min\": [" << num(c.grid_min[0]) << ", "
          << num(c.grid_min[1]) << ", " << num(c.grid_min[2]) << "], \"bricks\": " << c.distance.bricks
          << ",\n     \"distance\": {\"near\": " << summary(c.distance.near) << ", \"local\": "
          << summary(c.distance.local) << ", \"bad_brick_ids\": " << c.distance.bad_brick_ids
          << ", \"local_unmatched\": " << c.distance.local_unmatched << "}";
        if (c.index < r.cascades.size()) {
            const RayMeasures::PerCascade& pc = r.cascades[c.index];
            o << ",\n     \"rays\": {\"clean_hits\": " << pc.clean_hits << ", \"agree\": " << pc.agree
              << ", \"dt_p50\": " << num(pc.dt.p50) << ", \"dt_p99\": " << num(pc.dt.p99) << ", \"dt_max\": "
              << num(pc.dt.max) << ", \"field_hits\": " << pc.field_hits << "}";
        }
        o << "}";
    }
    o << "\n  ],\n";
    o << "  \"validation_errors\": " << m.validation_errors << ",\n";
    o << "  \"device\": " << json_quote(m.device) << ",\n";
    o << "  \"timings_ms\": {\"bake\": " << num(m.bake_ms) << ", \"trace\": " << num(m.trace_ms)
      << ", \"source\": " << json_quote(m.timing_source) << "},\n";
    o << "  \"update\": {\"updates\": " << m.updates << ", \"references\": " << m.stat_references
      << ", \"references_deferred\": " << m.stat_references_deferred << ", \"allocation_failures\": "
      << m.stat_allocation_failures << ", \"bad_triangles\": " << m.stat_bad_triangles << ", \"bricks_freed\": "
      << m.stat_bricks_freed << ", \"triangles_deferred\": " << m.stat_triangles_deferred
      << ", \"estimated_bricks\": " << m.estimated_bricks << ", \"estimated_references\": " << m.estimated_references
      << ", \"atlas_rebakes\": " << m.atlas_rebakes << "},\n";
    o << "  \"bounds\": {";
    std::vector<BoundCheck> bounds = check_bounds(m);
    for (size_t i = 0; i < bounds.size(); ++i)
        o << (i ? ", " : "") << json_quote(bounds[i].name) << ": " << (bounds[i].pass ? "true" : "false");
    o << "}\n}\n";
    return o.str();
}

void write_text_file(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw std::runtime_error("cannot write '" + path + "'");
}

}  // namespace bxc
