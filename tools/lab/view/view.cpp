// view.cpp - the view pass over a buffer of camera rays (view.h): its pipeline, made from view.hlsl's
// embedded SPIR-V through the backend table, one dispatch, and the read back.
#include "view.h"

#include <stdexcept>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/check.h"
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

namespace {

// The backend objects of one view, destroyed with it.
struct ViewJob {
    const bx_backend* b;
    bx_pipeline pipeline = 0;
    bx_resource rays = 0, views = 0;
    explicit ViewJob(const bx_backend* backend) : b(backend) {}
    ~ViewJob() {
        b->destroy_pipeline(b->user, pipeline);
        b->destroy_resource(b->user, rays);
        b->destroy_resource(b->user, views);
    }
};

}  // namespace

std::vector<RayView> run_view(bxc::GpuField& field, const std::vector<bx_ray>& rays, const ViewOptions& options) {
    static_assert(sizeof(bxlab_view_constants) == 32, "the view pass's push constants");
    if (view_mode_names().size() != BX_VIEW_COUNT) throw std::logic_error("one name per BX_VIEW_* mode");
    if (options.mode >= BX_VIEW_COUNT) throw std::invalid_argument("view mode out of range");
    std::vector<RayView> out(rays.size());
    if (rays.empty()) return out;
    const bxc::GpuHost& host = field.host();
    const bx_backend* b = host.backend;
    bx_context* ctx = field.context();
    bx_trace_resources res;
    bxc::check(bx_get_trace_resources(ctx, &res), "bx_get_trace_resources", ctx);
    bx_backend_caps caps;
    bxc::check(b->get_caps(b->user, &caps), "get_caps");

    ViewJob job(b);
    bx_pipeline_desc pd = {};
    pd.pass = BX_PASS_TRACE;  // a tracing job of the tool's own (backends that ship their own code: not supported)
    pd.spirv = bxlab_view_spirv;
    pd.spirv_size = bxlab_view_spirv_size;
    const bx_binding_type kBindings[] = {BX_BINDING_STORAGE_BUFFER, BX_BINDING_STORAGE_BUFFER, BX_BINDING_STORAGE_BUFFER,
                                         BX_BINDING_STORAGE_BUFFER, BX_BINDING_SAMPLED_IMAGE,  BX_BINDING_STORAGE_BUFFER,
                                         BX_BINDING_STORAGE_BUFFER};
    pd.binding_count = sizeof kBindings / sizeof kBindings[0];
    for (uint32_t i = 0; i < pd.binding_count; ++i) pd.bindings[i] = kBindings[i];
    pd.push_constant_bytes = sizeof(bxlab_view_constants);
    bxc::check(b->create_pipeline(b->user, &pd, &job.pipeline), "create_pipeline (view)");
    job.rays = bxc::create_host_buffer(host, rays.size() * sizeof(bx_ray), BX_BUFFER_USAGE_STORAGE, "view.rays");
    job.views = bxc::create_host_buffer(host, rays.size() * sizeof(RayView),
                                        BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, "view.views");
    bxc::upload_buffer(host, job.rays, rays.data(), rays.size() * sizeof(bx_ray));

    bxlab_view_constants pc = {};
    pc.ray_count = uint32_t(rays.size());
    pc.mode = options.mode;
    pc.cascade_last = res.cascade_count - 1;
    pc.max_iterations = options.max_iterations;
    pc.distance_min = options.distance_min;
    pc.distance_range = options.distance_range;
    pc.edge_brixels = options.edge_brixels;
    const uint64_t groups = (rays.size() + BXLAB_VIEW_GROUP - 1) / BXLAB_VIEW_GROUP;
    const uint64_t width = std::min<uint64_t>(groups, caps.max_group_count);
    pc.groups_x = uint32_t(width);
    bx_dispatch_desc d = {};
    d.pipeline = job.pipeline;
    d.binding_count = pd.binding_count;
    const bx_resource field_resources[5] = {res.cascades, res.voxel_map, res.brick_aabbs, res.tree, res.atlas};
    for (uint32_t i = 0; i < 5; ++i) d.bindings[i] = {field_resources[i], 0, 0};
    d.bindings[5] = {job.rays, 0, 0};
    d.bindings[6] = {job.views, 0, 0};
    d.push_constants = &pc;
    d.groups[0] = uint32_t(width);
    d.groups[1] = uint32_t((groups + width - 1) / width);
    d.groups[2] = 1;
    if (d.groups[1] > caps.max_group_count) throw std::invalid_argument("too many rays for one view dispatch");
    void* cmd = host.begin(host.user);
    if (!cmd) throw std::runtime_error("GpuHost.begin returned no command list");
    bxc::check(b->cmd_dispatch(b->user, cmd, &d), "cmd_dispatch (view)");
    bxc::check(host.submit_wait(host.user, cmd), "submit_wait");
    bxc::check(b->read_buffer(b->user, job.views, 0, out.size() * sizeof(RayView), out.data()), "read_buffer (view)");
    return out;
}

}  // namespace bxlab
