// view.cpp - the view pass over a buffer of camera rays (view.h): view.hlsl's embedded SPIR-V run by
// run_field_pass.
#include "view.h"

#include <algorithm>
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

const std::vector<std::string>& overlay_names() {
    static const std::vector<std::string> names = {"cascades", "tree-root", "tree-middle", "tree-bottom", "boxes"};
    return names;
}

uint32_t overlay_bits(const std::string& list) {
    uint32_t bits = 0;
    size_t at = 0;
    while (at <= list.size()) {
        const size_t comma = std::min(list.find(',', at), list.size());
        const std::string name = list.substr(at, comma - at);
        const std::vector<std::string>& names = overlay_names();
        size_t i = 0;
        while (i < names.size() && names[i] != name) ++i;
        if (i == names.size()) throw std::invalid_argument("unknown overlay '" + name + "'");
        bits |= 1u << i;
        at = comma + 1;
    }
    return bits;
}

std::vector<RayView> run_view(bxc::GpuField& field, const std::vector<bx_ray>& rays, const ViewOptions& options) {
    static_assert(sizeof(bxlab_view_constants) == 48, "the view pass's push constants");
    static_assert(sizeof(RayView) == 16 && sizeof(bxlab_view_box) == 32, "the view pass's buffers");
    static_assert(BX_OVERLAY_CASCADES == 1u && BX_OVERLAY_TREE_ROOT == 2u && BX_OVERLAY_TREE_MIDDLE == 4u &&
                      BX_OVERLAY_TREE_BOTTOM == 8u && BX_OVERLAY_BOXES == 16u,
                  "overlay_names() is in BX_OVERLAY_* bit order");
    if (options.boxes.size() % 2 != 0) throw std::invalid_argument("view boxes come in (lo, hi) pairs");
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
    pc.overlays = options.overlays;
    pc.overlay_angle = options.overlay_angle;
    std::vector<bxlab_view_box> boxes(options.boxes.size() / 2);
    for (size_t i = 0; i < boxes.size(); ++i) {
        const glm::vec3 lo = options.boxes[2 * i], hi = options.boxes[2 * i + 1];
        boxes[i].lo = {lo.x, lo.y, lo.z};
        boxes[i].hi = {hi.x, hi.y, hi.z};
    }
    pc.box_count = uint32_t(boxes.size());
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
    pass.table_stride = sizeof(bxlab_view_box);
    pass.table = boxes.data();
    pass.table_count = boxes.size();
    const FieldPassResult r = run_field_pass(field, pass, rays.data(), rays.size());
    if (!out.empty()) std::memcpy(out.data(), r.output.data(), r.output.size());
    return out;
}

}  // namespace bxlab
