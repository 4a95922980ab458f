// view.cpp - the view pass over a buffer of camera rays (view.h): view.hlsl's embedded SPIR-V run by
// run_field_pass.
#include "view.h"

#include <cstddef>
#include <cstring>
#include <stdexcept>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/check.h"
#include "field_pass.h"
#include "view_constants.h"

extern "C" const uint32_t bxlab_view_spirv[];
extern "C" const size_t bxlab_view_spirv_size;

namespace bxlab {

const std::vector<std::string>& view_mode_names() {
    static const std::vector<std::string> names = {"normal", "distance", "uvw",   "iterations",
                                                   "gradient", "brick",  "cascade", "aabb"};
    return names;
}

uint32_t view_mode(const std::string& name) {
    const std::vector<std::string>& names = view_mode_names();
    for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return uint32_t(i);
    throw std::invalid_argument("unknown view mode '" + name + "'");
}

std::vector<RayView> run_view(bxc::GpuField& field, const std::vector<bx_ray>& rays, const ViewOptions& options) {
    static_assert(sizeof(bxlab_view_constants) == 32, "the view pass's push constants");
    if (view_mode_names().size() != BX_VIEW_COUNT) throw std::logic_error("one name per BX_VIEW_* mode");
    if (options.mode >= BX_VIEW_COUNT) throw std::invalid_argument("view mode out of range");
    std::vector<RayView> out(rays.size());
    bx_trace_resources res;
    bxc::check(bx_get_trace_resources(field.context(), &res), "bx_get_trace_resources", field.context());
    bxlab_view_constants pc = {};
    pc.ray_count = uint32_t(rays.size());
    pc.mode = options.mode;
    pc.cascade_last = res.cascade_count - 1;
    pc.max_iterations = options.max_iterations;
    pc.distance_min = options.distance_min;
    pc.distance_range = options.distance_range;
    pc.edge_brixels = options.edge_brixels;
    FieldPass pass;
    pass.name = "view";
    pass.spirv = bxlab_view_spirv;
    pass.spirv_size = bxlab_view_spirv_size;
    pass.group_size = BXLAB_VIEW_GROUP;
    pass.input_stride = sizeof(bx_ray);
    pass.output_stride = sizeof(RayView);
    pass.push_constants.resize(sizeof pc);
    std::memcpy(pass.push_constants.data(), &pc, sizeof pc);
    pass.groups_x_offset = offsetof(bxlab_view_constants, groups_x);
    const FieldPassResult r = run_field_pass(field, pass, rays.data(), rays.size());
    if (!out.empty()) std::memcpy(out.data(), r.output.data(), r.output.size());
    return out;
}

}  // namespace bxlab
