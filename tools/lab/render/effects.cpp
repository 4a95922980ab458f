// effects.cpp - the effects pass over a buffer of surface points (effects.h): effects.hlsl's embedded
// SPIR-V run by run_field_pass.
#include "effects.h"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/check.h"
#include "effects_constants.h"
#include "field_pass.h"

extern "C" const uint32_t bxlab_effects_spirv[];
extern "C" const size_t bxlab_effects_spirv_size;

namespace bxlab {

EffectValues run_effects(bxc::GpuField& field, const std::vector<EffectPoint>& points, const EffectOptions& options) {
    static_assert(sizeof(bxlab_effects_constants) == 64, "the effects pass's push constants");
    static_assert(sizeof(bxlab_effect_point) == 32, "the effects pass's points");
    if (options.ao_samples == 0 || options.shadow_samples == 0 || options.max_iterations == 0 ||
        !(options.ao_distance > 0.0f) || !(options.bias_brixels > 0.0f) || !(options.light_radius >= 0.0f) ||
        !std::isfinite(options.ao_distance) || !std::isfinite(options.light_radius))
        throw std::invalid_argument("run_effects: options out of range");
    EffectValues values;
    values.ao.resize(points.size());
    values.shadow.resize(points.size());
    if (points.empty()) return values;
    bx_trace_resources res;
    bxc::check(bx_get_trace_resources(field.context(), &res), "bx_get_trace_resources", field.context());
    bxlab_effects_constants pc = {};
    pc.point_count = uint32_t(points.size());
    pc.cascade_last = res.cascade_count - 1;
    pc.max_iterations = options.max_iterations;
    pc.light_centre = {options.light_centre.x, options.light_centre.y, options.light_centre.z};
    pc.light_radius = options.light_radius;
    pc.ao_samples = options.ao_samples;
    pc.ao_distance = options.ao_distance;
    pc.shadow_samples = options.shadow_samples;
    pc.bias_brixels = options.bias_brixels;
    pc.effects = (options.ao ? BXLAB_EFFECT_AO : 0u) | (options.shadow ? BXLAB_EFFECT_SHADOW : 0u);
    std::vector<bxlab_effect_point> gpu(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
        const EffectPoint& p = points[i];
        gpu[i].position = {p.position.x, p.position.y, p.position.z};
        gpu[i].normal = {p.normal.x, p.normal.y, p.normal.z};
        gpu[i].jitter_x = p.jitter[0];
        gpu[i].jitter_y = p.jitter[1];
    }
    FieldPass pass;
    pass.name = "effects";
    pass.spirv = bxlab_effects_spirv;
    pass.spirv_size = bxlab_effects_spirv_size;
    pass.group_size = BXLAB_EFFECTS_GROUP;
    pass.input_stride = sizeof(bxlab_effect_point);
    pass.output_stride = 2 * sizeof(float);
    pass.push_constants.resize(sizeof pc);
    std::memcpy(pass.push_constants.data(), &pc, sizeof pc);
    pass.groups_x_offset = offsetof(bxlab_effects_constants, groups_x);
    const FieldPassResult r = run_field_pass(field, pass, gpu.data(), gpu.size());
    for (size_t i = 0; i < points.size(); ++i) {
        std::memcpy(&values.ao[i], r.output.data() + i * 8, 4);
        std::memcpy(&values.shadow[i], r.output.data() + i * 8 + 4, 4);
    }
    values.gpu_ms = r.gpu_ms;
    return values;
}

}  // namespace bxlab
