// field_pass.cpp - run_field_pass (field_pass.h): the pipeline from the pass's SPIR-V, the input and
// output buffers, one timed dispatch and the read back.
#include "field_pass.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/check.h"

namespace bxlab {

namespace {

// Query slots of the dispatch's timestamps: the bake's trace slots, free once the bake is done.
const uint32_t kQueryBegin = 2, kQueryEnd = 3;

// The backend objects of one run, destroyed with it.
struct Job {
    const bx_backend* b;
    bx_pipeline pipeline = 0;
    bx_resource input = 0, output = 0, table = 0;
    explicit Job(const bx_backend* backend) : b(backend) {}
    ~Job() {
        b->destroy_pipeline(b->user, pipeline);
        b->destroy_resource(b->user, input);
        b->destroy_resource(b->user, output);
        b->destroy_resource(b->user, table);
    }
};

}  // namespace

FieldPassResult run_field_pass(bxc::GpuField& field, const FieldPass& pass, const void* input, size_t count) {
    const std::string name = pass.name;
    if (!pass.spirv || pass.spirv_size == 0 || pass.group_size == 0 || pass.input_stride == 0 ||
        pass.output_stride == 0 || pass.push_constants.size() > BX_MAX_PUSH_CONSTANT_BYTES ||
        pass.groups_x_offset + sizeof(uint32_t) > pass.push_constants.size() ||
        (pass.table_count > 0 && (pass.table_stride == 0 || !pass.table)))
        throw std::invalid_argument("run_field_pass: bad description of pass " + name);
    FieldPassResult result;
    result.output.resize(count * pass.output_stride);
    if (count == 0) return result;
    const bxc::GpuHost& host = field.host();
    const bx_backend* b = host.backend;
    bx_trace_resources res;
    bxc::check(bx_get_trace_resources(field.context(), &res), "bx_get_trace_resources", field.context());
    bx_backend_caps caps;
    bxc::check(b->get_caps(b->user, &caps), "get_caps");
    const bool timed = caps.timestamps && b->cmd_timestamp && b->read_timestamps;

    Job job(b);
    bx_pipeline_desc pd = {};
    pd.pass = BX_PASS_TRACE;  // a tracing job of the tool's own (backends that ship their own code: not supported)
    pd.spirv = pass.spirv;
    pd.spirv_size = pass.spirv_size;
    const bx_binding_layout kBindings[] = {
        {BX_BINDING_BUFFER_SRV, 0, sizeof(bx_cascade_info)}, {BX_BINDING_BUFFER_SRV, 1, sizeof(uint32_t)},
        {BX_BINDING_BUFFER_SRV, 2, 2 * sizeof(uint32_t)},    {BX_BINDING_BUFFER_SRV, 3, 2 * sizeof(uint32_t)},
        {BX_BINDING_TEXTURE_SRV, 4, 0},                      {BX_BINDING_BUFFER_SRV, 5, pass.input_stride},
        {BX_BINDING_BUFFER_UAV, 0, pass.output_stride}, {BX_BINDING_BUFFER_SRV, 6, pass.table_stride}};
    pd.binding_count = pass.table_stride ? 8 : 7;
    for (uint32_t i = 0; i < pd.binding_count; ++i) pd.bindings[i] = kBindings[i];
    pd.push_constant_bytes = uint32_t(pass.push_constants.size());
    bxc::check(b->create_pipeline(b->user, &pd, &job.pipeline), ("create_pipeline (" + name + ")").c_str());
    job.input = bxc::create_host_buffer(host, count * pass.input_stride, BX_BUFFER_USAGE_STORAGE,
                                        (name + ".input").c_str());
    job.output = bxc::create_host_buffer(host, result.output.size(), BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK,
                                         (name + ".output").c_str());
    bxc::upload_buffer(host, job.input, input, count * pass.input_stride);
    if (pass.table_stride) {
        const size_t elements = std::max<size_t>(pass.table_count, 1);
        std::vector<uint8_t> bytes(elements * pass.table_stride, 0);
        if (pass.table_count) std::memcpy(bytes.data(), pass.table, bytes.size());
        job.table = bxc::create_host_buffer(host, bytes.size(), BX_BUFFER_USAGE_STORAGE, (name + ".table").c_str());
        bxc::upload_buffer(host, job.table, bytes.data(), bytes.size());
    }

    const uint64_t groups = (count + pass.group_size - 1) / pass.group_size;
    const uint64_t width = std::min<uint64_t>(groups, caps.max_group_count);
    const uint64_t height = (groups + width - 1) / width;
    if (height > caps.max_group_count) throw std::invalid_argument("too many elements for one " + name + " dispatch");
    std::vector<uint8_t> push = pass.push_constants;
    const uint32_t groups_x = uint32_t(width);
    std::memcpy(push.data() + pass.groups_x_offset, &groups_x, sizeof groups_x);
    bx_dispatch_desc d = {};
    d.pipeline = job.pipeline;
    d.binding_count = pd.binding_count;
    const bx_resource field_resources[5] = {res.cascades, res.voxel_map, res.brick_aabbs, res.tree, res.atlas};
    for (uint32_t i = 0; i < 5; ++i) d.bindings[i] = {field_resources[i], 0, 0};
    d.bindings[5] = {job.input, 0, 0};
    d.bindings[6] = {job.output, 0, 0};
    d.bindings[7] = {job.table, 0, 0};
    d.push_constants = push.data();
    d.groups[0] = groups_x;
    d.groups[1] = uint32_t(height);
    d.groups[2] = 1;
    void* cmd = host.begin(host.user);
    if (!cmd) throw std::runtime_error("GpuHost.begin returned no command list");
    if (timed) bxc::check(b->cmd_timestamp(b->user, cmd, kQueryBegin), "cmd_timestamp");
    bxc::check(b->cmd_dispatch(b->user, cmd, &d), ("cmd_dispatch (" + name + ")").c_str());
    if (timed) bxc::check(b->cmd_timestamp(b->user, cmd, kQueryEnd), "cmd_timestamp");
    bxc::check(host.submit_wait(host.user, cmd), "submit_wait");
    bxc::check(b->read_buffer(b->user, job.output, 0, result.output.size(), result.output.data()),
               ("read_buffer (" + name + ")").c_str());
    if (timed) {
        uint64_t ns[2] = {0, 0};
        bxc::check(b->read_timestamps(b->user, kQueryBegin, 2, ns), "read_timestamps");
        result.gpu_ms = double(ns[1] - ns[0]) * 1e-6;
    }
    return result;
}

}  // namespace bxlab
