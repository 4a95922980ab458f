// recording_backend.cpp - the recording (null) backend: host memory, a job log and a contract checker.
#include "recording_backend.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace bxtest {

namespace {

const uint32_t kSpirvMagic = 0x07230203u;

std::string hex(uint64_t value) {
    char text[32];
    std::snprintf(text, sizeof(text), "0x%llx", static_cast<unsigned long long>(value));
    return text;
}

std::string num(uint64_t value) { return std::to_string(value); }

// Byte `at` of a resource whose contents are its fill pattern.
uint8_t pattern_byte(const Resource& res, uint64_t at) {
    return static_cast<uint8_t>(res.pattern >> (8u * static_cast<uint32_t>(at % 4)));
}

// Writes [offset, offset + size) of a pattern-only resource to dst.
void read_pattern(const Resource& res, uint64_t offset, uint64_t size, uint8_t* dst) {
    if (res.pattern == 0) {
        std::memset(dst, 0, static_cast<size_t>(size));
        return;
    }
    // The first word, then doubling copies (the pattern repeats every 4 bytes).
    for (uint64_t i = 0; i < size && i < 4; ++i) dst[i] = pattern_byte(res, offset + i);
    for (uint64_t n = 4; n < size; n *= 2) std::memcpy(dst + n, dst, static_cast<size_t>(std::min(n, size - n)));
}

// A resource's bytes for writing: allocated (set to its fill pattern) at the first write, so that
// resources nothing writes, or that are only filled whole, cost no host memory.
uint8_t* contents(Resource& res) {
    if (res.bytes.empty()) {
        res.bytes.resize(static_cast<size_t>(res.size));
        read_pattern(res, 0, res.size, res.bytes.data());
    }
    return res.bytes.data();
}

// Copies [offset, offset + size) of res into dst (its fill pattern while nothing has written it).
void read_contents(const Resource& res, uint64_t offset, uint64_t size, void* dst) {
    if (size == 0) return;
    if (res.bytes.empty()) read_pattern(res, offset, size, static_cast<uint8_t*>(dst));
    else std::memcpy(dst, res.bytes.data() + offset, static_cast<size_t>(size));
}

// Pass names of the job log's messages (kept here so that the checker does not depend on the core).
const char* pass_label(bx_pass pass) { return bx_pass_name(pass); }  // "unknown" out of range

}  // namespace

bx_backend_caps RecordingBackend::default_caps() {
    bx_backend_caps caps;
    std::memset(&caps, 0, sizeof(caps));
    caps.max_group_count = 65535;
    caps.max_push_constant_bytes = BX_MAX_PUSH_CONSTANT_BYTES;
    caps.storage_buffer_offset_alignment = 256;
    caps.max_storage_buffer_bytes = 0xFFFFFFFFull;
    caps.max_image_dimension_3d = 2048;
    caps.subgroup_size_min = 32;
    caps.subgroup_size_max = 32;
    caps.timestamps = 1;
    std::snprintf(caps.device_name, sizeof(caps.device_name), "recording backend");
    return caps;
}

RecordingBackend::RecordingBackend(const bx_backend_caps& caps) : caps_(caps) {
    next_handle_ = ((static_cast<uint64_t>(reinterpret_cast<uintptr_t>(this)) >> 4) & 0xFFFFFFFFu) << 32 | 0x1000u;
    std::memset(&table_, 0, sizeof(table_));
    table_.version = BX_BACKEND_VERSION;
    table_.user = this;
    table_.get_caps = [](void* user, bx_backend_caps* out_caps) { return self(user)->get_caps(out_caps); };
    table_.create_buffer = [](void* user, const bx_buffer_desc* desc, bx_resource* out_buffer) {
        return self(user)->create_buffer(desc, out_buffer);
    };
    table_.create_image = [](void* user, const bx_image_desc* desc, bx_resource* out_image) {
        return self(user)->create_image(desc, out_image);
    };
    table_.destroy_resource = [](void* user, bx_resource resource) { self(user)->destroy_resource(resource); };
    table_.create_pipeline = [](void* user, const bx_pipeline_desc* desc, bx_pipeline* out_pipeline) {
        return self(user)->create_pipeline(desc, out_pipeline);
    };
    table_.destroy_pipeline = [](void* user, bx_pipeline pipeline) { self(user)->destroy_pipeline(pipeline); };
    table_.cmd_dispatch = [](void* user, void* command_list, const bx_dispatch_desc* desc) {
        return self(user)->cmd_dispatch(command_list, desc);
    };
    table_.cmd_copy_buffer = [](void* user, void* command_list, bx_resource src, uint64_t src_offset,
                                bx_resource dst, uint64_t dst_offset, uint64_t size) {
        return self(user)->cmd_copy_buffer(command_list, src, src_offset, dst, dst_offset, size);
    };
    table_.cmd_fill_buffer = [](void* user, void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                                uint32_t value) {
        return self(user)->cmd_fill_buffer(command_list, dst, offset, size, value);
    };
    table_.cmd_update_buffer = [](void* user, void* command_list, bx_resource dst, uint64_t offset,
                                  uint64_t size, const void* data) {
        return self(user)->cmd_update_buffer(command_list, dst, offset, size, data);
    };
    table_.cmd_timestamp = [](void* user, void* command_list, uint32_t query) {
        return self(user)->cmd_timestamp(command_list, query);
    };
    table_.read_buffer = [](void* user, bx_resource buffer, uint64_t offset, uint64_t size, void* dst) {
        return self(user)->read_buffer(buffer, offset, size, dst);
    };
    table_.read_image = [](void* user, bx_resource image, void* dst) { return self(user)->read_image(image, dst); };
    table_.read_timestamps = [](void* user, uint32_t first, uint32_t count, uint64_t* out_ns) {
        return self(user)->read_timestamps(first, count, out_ns);
    };
    table_.get_buffer_size = [](void* user, bx_resource buffer, uint64_t* out_bytes) {
        return self(user)->get_buffer_size(buffer, out_bytes);
    };
    table_.map_buffer = [](void* user, bx_resource buffer, const void** out_data) {
        return self(user)->map_buffer(buffer, out_data);
    };
    if (!caps_.timestamps) {
        table_.cmd_timestamp = nullptr;
        table_.read_timestamps = nullptr;
    }
}

RecordingBackend::~RecordingBackend() = default;

RecordingBackend* RecordingBackend::self(void* user) { return static_cast<RecordingBackend*>(user); }

void RecordingBackend::violate(const char* call, const std::string& what) {
    violations_.push_back(std::string(call) + ": " + what);
}

bool RecordingBackend::next_create_fails() {
    ++create_calls_;
    if (fail_create_at_ != 0 && create_calls_ == fail_create_at_) {
        fail_create_at_ = 0;
        return true;
    }
    return false;
}

bool RecordingBackend::next_job_fails() {
    ++job_calls_;
    if (fail_job_at_ != 0 && job_calls_ == fail_job_at_) {
        fail_job_at_ = 0;
        return true;
    }
    return false;
}

bool RecordingBackend::fits_limit(uint64_t size) const {
    if (live_bytes_limit_ == 0) return true;
    const uint64_t live = live_bytes();
    return live <= live_bytes_limit_ && size <= live_bytes_limit_ - live;
}

// ---- Queries ---------------------------------------------------------------------------------------

size_t RecordingBackend::live_buffers() const {
    size_t count = 0;
    for (const auto& entry : resources_) count += entry.second.image ? 0 : 1;
    return count;
}

size_t RecordingBackend::live_images() const { return resources_.size() - live_buffers(); }

uint64_t RecordingBackend::live_bytes() const {
    uint64_t bytes = 0;
    for (const auto& entry : resources_) bytes += entry.second.size;
    return bytes;
}

const Resource* RecordingBackend::resource(bx_resource handle) const {
    auto it = resources_.find(handle);
    return it == resources_.end() ? nullptr : &it->second;
}

Resource* RecordingBackend::resource(bx_resource handle) {
    auto it = resources_.find(handle);
    return it == resources_.end() ? nullptr : &it->second;
}

const Pipeline* RecordingBackend::pipeline(bx_pipeline handle) const {
    auto it = pipelines_.find(handle);
    return it == pipelines_.end() ? nullptr : &it->second;
}

bx_pipeline RecordingBackend::pipeline_of(bx_pass pass) const {
    for (const auto& entry : pipelines_)
        if (entry.second.pass == pass) return entry.first;
    return 0;
}

std::vector<bx_pass> RecordingBackend::dispatched_passes() const {
    std::vector<bx_pass> passes;
    for (const Job& job : jobs_)
        if (job.type == Job::DISPATCH) passes.push_back(job.pass);
    return passes;
}

std::string RecordingBackend::violation_report() const {
    std::string report;
    for (const std::string& violation : violations_) report += violation + "\n";
    return report;
}

bx_resource RecordingBackend::make_buffer(const void* data, uint64_t size, uint32_t usage, const char* name) {
    bx_buffer_desc desc = {(size + 3) & ~uint64_t(3), usage, name};
    bx_resource buffer = 0;
    if (table_.create_buffer(this, &desc, &buffer) != BX_OK) return 0;
    if (data && size) std::memcpy(contents(resources_[buffer]), data, size);
    return buffer;
}

bx_resource RecordingBackend::make_virtual_buffer(uint64_t size, uint32_t usage, const char* name) {
    bx_buffer_desc desc = {(size + 3) & ~uint64_t(3), usage, name};
    bx_resource buffer = 0;
    next_buffer_virtual_ = true;
    const bx_result result = table_.create_buffer(this, &desc, &buffer);
    next_buffer_virtual_ = false;
    return result == BX_OK ? buffer : 0;
}

// ---- Checks ----------------------------------------------------------------------------------------

// The live buffer `handle`, or NULL after recording a violation (unknown handle, or an image).
Resource* RecordingBackend::buffer_for(const char* call, bx_resource handle, const char* role) {
    Resource* res = resource(handle);
    if (!res) {
        violate(call, std::string(role) + " " + hex(handle) + " is not a live resource");
        return nullptr;
    }
    if (res->image) {
        violate(call, std::string(role) + " " + hex(handle) + " is an image, not a buffer");
        return nullptr;
    }
    return res;
}

// Checks a transfer range: offset and size multiples of 4, size > 0, inside the buffer.
bool RecordingBackend::check_range(const char* call, const Resource& buffer, uint64_t offset, uint64_t size,
                                   const char* role) {
    bool ok = true;
    if (offset % 4 != 0) {
        violate(call, std::string(role) + " offset " + num(offset) + " not a multiple of 4");
        ok = false;
    }
    if (size % 4 != 0 || size == 0) {
        violate(call, std::string(role) + " size " + num(size) + " not a positive multiple of 4");
        ok = false;
    }
    if (offset > buffer.size || size > buffer.size - offset) {
        violate(call, std::string(role) + " range [" + num(offset) + ", +" + num(size) + ") outside buffer '" +
                          buffer.name + "' of " + num(buffer.size) + " bytes");
        ok = false;
    }
    return ok;
}

// ---- Table entries ---------------------------------------------------------------------------------

bx_result RecordingBackend::get_caps(bx_backend_caps* out_caps) {
    if (!out_caps) {
        violate("get_caps", "out_caps is NULL");
        return BX_ERROR_NULL_POINTER;
    }
    *out_caps = caps_;
    return BX_OK;
}

bx_result RecordingBackend::create_buffer(const bx_buffer_desc* desc, bx_resource* out_buffer) {
    const char* call = "create_buffer";
    if (!desc || !out_buffer) {
        violate(call, "NULL desc or out_buffer");
        return BX_ERROR_NULL_POINTER;
    }
    const std::string what = std::string("buffer '") + (desc->name ? desc->name : "") + "'";
    if (desc->size == 0 || desc->size % 4 != 0) violate(call, what + " size " + num(desc->size) + " not a positive multiple of 4");
    const uint32_t known = BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT | BX_BUFFER_USAGE_READBACK;
    if (desc->usage != BX_BUFFER_USAGE_HOST_READ && (desc->usage == 0 || (desc->usage & ~known) != 0))
        violate(call, what + " usage " + hex(desc->usage) + " invalid (HOST_READ goes alone)");
    if (next_create_fails()) return BX_ERROR_OUT_OF_MEMORY;
    if (desc->size == 0) return BX_ERROR_INVALID_ARGUMENT;
    if (!next_buffer_virtual_ && desc->size > (uint64_t(1) << 36)) return BX_ERROR_OUT_OF_MEMORY;  // host memory guard
    if (!fits_limit(desc->size)) return BX_ERROR_OUT_OF_MEMORY;
    Resource res;
    res.size = desc->size;
    res.usage = desc->usage;
    res.name = desc->name ? desc->name : "";
    res.backed = !next_buffer_virtual_;
    const bx_resource handle = next_handle_++;
    resources_.emplace(handle, std::move(res));
    *out_buffer = handle;
    return BX_OK;
}

bx_result RecordingBackend::create_image(const bx_image_desc* desc, bx_resource* out_image) {
    const char* call = "create_image";
    if (!desc || !out_image) {
        violate(call, "NULL desc or out_image");
        return BX_ERROR_NULL_POINTER;
    }
    const uint32_t extent[3] = {desc->width, desc->height, desc->depth};
    for (uint32_t axis = 0; axis < 3; ++axis)
        if (extent[axis] == 0 || extent[axis] > caps_.max_image_dimension_3d)
            violate(call, std::string("image '") + (desc->name ? desc->name : "") + "' axis " + num(axis) +
                              " extent " + num(extent[axis]) + " not in 1..max_image_dimension_3d (" +
                              num(caps_.max_image_dimension_3d) + ")");
    if (next_create_fails()) return BX_ERROR_OUT_OF_MEMORY;
    const uint64_t size = uint64_t(desc->width) * desc->height * desc->depth;
    if (size == 0 || size > (uint64_t(1) << 36)) return BX_ERROR_OUT_OF_MEMORY;
    if (!fits_limit(size)) return BX_ERROR_OUT_OF_MEMORY;
    Resource res;
    res.image = true;
    res.size = size;
    std::memcpy(res.extent, extent, sizeof(extent));
    res.name = desc->name ? desc->name : "";
    const bx_resource handle = next_handle_++;
    resources_.emplace(handle, std::move(res));
    *out_image = handle;
    return BX_OK;
}

void RecordingBackend::destroy_resource(bx_resource resource) {
    if (resource == 0) return;
    if (resources_.erase(resource) == 0) violate("destroy_resource", hex(resource) + " is not a live resource");
}

bx_result RecordingBackend::create_pipeline(const bx_pipeline_desc* desc, bx_pipeline* out_pipeline) {
    const char* call = "create_pipeline";
    if (!desc || !out_pipeline) {
        violate(call, "NULL desc or out_pipeline");
        return BX_ERROR_NULL_POINTER;
    }
    const std::string what = "pipeline of pass " + num(static_cast<uint32_t>(desc->pass));
    if (static_cast<uint32_t>(desc->pass) >= BX_PASS_COUNT) violate(call, what + ": unknown pass");
    if (!desc->spirv || desc->spirv_size < 20 || desc->spirv_size % 4 != 0)
        violate(call, what + ": SPIR-V missing or size " + num(desc->spirv_size) + " not a multiple of 4 >= 20");
    else if (desc->spirv[0] != kSpirvMagic)
        violate(call, what + ": SPIR-V magic " + hex(desc->spirv[0]));
    if (desc->binding_count > BX_MAX_BINDINGS) violate(call, what + ": binding_count " + num(desc->binding_count) + " > 12");
    for (uint32_t i = 0; i < desc->binding_count && i < BX_MAX_BINDINGS; ++i) {
        const bx_binding_layout& l = desc->bindings[i];
        const std::string slot = what + ": binding " + num(i);
        if (static_cast<uint32_t>(l.type) >= BX_BINDING_TYPE_COUNT) {
            violate(call, slot + " has unknown type");
            continue;
        }
        if (l.shader_register >= BX_MAX_REGISTERS)
            violate(call, slot + " register " + num(l.shader_register) + " >= BX_MAX_REGISTERS");
        for (uint32_t j = 0; j < i; ++j)
            if (bx_binding_register_class(desc->bindings[j].type) == bx_binding_register_class(l.type) &&
                desc->bindings[j].shader_register == l.shader_register)
                violate(call, slot + " has the register of binding " + num(j));
        const bool structured = l.type == BX_BINDING_BUFFER_SRV || l.type == BX_BINDING_BUFFER_UAV;
        if (structured ? l.structure_stride % 4 != 0 : l.structure_stride != 0)
            violate(call, slot + " structure_stride " + num(l.structure_stride) +
                              (structured ? " not a multiple of 4" : " on a binding that is no buffer SRV/UAV"));
    }
    if (desc->push_constant_bytes > BX_MAX_PUSH_CONSTANT_BYTES || desc->push_constant_bytes > caps_.max_push_constant_bytes ||
        desc->push_constant_bytes % 4 != 0)
        violate(call, what + ": push_constant_bytes " + num(desc->push_constant_bytes) +
                          " not a multiple of 4 <= min(128, caps.max_push_constant_bytes)");
    if (next_create_fails()) return BX_ERROR_OUT_OF_MEMORY;
    Pipeline pipe;
    pipe.pass = desc->pass;
    pipe.binding_count = desc->binding_count < BX_MAX_BINDINGS ? desc->binding_count : BX_MAX_BINDINGS;
    for (uint32_t i = 0; i < pipe.binding_count; ++i) pipe.bindings[i] = desc->bindings[i];
    pipe.push_constant_bytes = desc->push_constant_bytes;
    if (desc->spirv && desc->spirv_size % 4 == 0) pipe.spirv.assign(desc->spirv, desc->spirv + desc->spirv_size / 4);
    const bx_pipeline handle = next_handle_++;
    pipelines_.emplace(handle, std::move(pipe));
    *out_pipeline = handle;
    return BX_OK;
}

void RecordingBackend::destroy_pipeline(bx_pipeline pipeline) {
    if (pipeline == 0) return;
    if (pipelines_.erase(pipeline) == 0) violate("destroy_pipeline", hex(pipeline) + " is not a live pipeline");
}

bx_result RecordingBackend::cmd_dispatch(void* command_list, const bx_dispatch_desc* desc) {
    const char* call = "cmd_dispatch";
    if (!desc) {
        violate(call, "desc is NULL");
        return BX_ERROR_NULL_POINTER;
    }
    if (!command_list) violate(call, "command_list is NULL");
    if (next_job_fails()) return BX_ERROR_BACKEND;
    Job job;
    job.type = Job::DISPATCH;
    job.command_list = command_list;
    job.pipeline = desc->pipeline;
    const Pipeline* pipe = pipeline(desc->pipeline);
    std::string what = "dispatch";
    if (!pipe) {
        violate(call, "pipeline " + hex(desc->pipeline) + " is not a live pipeline");
    } else {
        job.pass = pipe->pass;
        what = std::string("dispatch of ") + pass_label(pipe->pass);
        if (desc->binding_count != pipe->binding_count)
            violate(call, what + ": binding_count " + num(desc->binding_count) + " != pipeline's " +
                              num(pipe->binding_count));
        if (pipe->push_constant_bytes > 0) {
            if (!desc->push_constants) violate(call, what + ": push_constants is NULL");
            else {
                const uint8_t* bytes = static_cast<const uint8_t*>(desc->push_constants);
                job.push_constants.assign(bytes, bytes + pipe->push_constant_bytes);
            }
        }
    }
    const uint32_t count = desc->binding_count < BX_MAX_BINDINGS ? desc->binding_count : BX_MAX_BINDINGS;
    if (desc->binding_count > BX_MAX_BINDINGS) violate(call, what + ": binding_count > 12");
    for (uint32_t i = 0; i < count; ++i) {
        const bx_binding& binding = desc->bindings[i];
        job.bindings.push_back(binding);
        const std::string slot = what + ": binding " + num(i);
        const Resource* res = resource(binding.resource);
        if (!res) {
            violate(call, slot + " resource " + hex(binding.resource) + " is not a live resource");
            continue;
        }
        if (!pipe || i >= pipe->binding_count) continue;  // types unknown: only the handle is checked
        const bx_binding_type type = pipe->bindings[i].type;
        if (type == BX_BINDING_BUFFER_SRV || type == BX_BINDING_BUFFER_UAV || type == BX_BINDING_CONSTANT_BUFFER) {
            if (res->image) {
                violate(call, slot + " expects a buffer, got image '" + res->name + "'");
                continue;
            }
            if (!(res->usage & BX_BUFFER_USAGE_STORAGE))
                violate(call, slot + " buffer '" + res->name + "' lacks BX_BUFFER_USAGE_STORAGE");
            if (binding.offset % caps_.storage_buffer_offset_alignment != 0)
                violate(call, slot + " offset " + num(binding.offset) + " not a multiple of " +
                                  num(caps_.storage_buffer_offset_alignment));
            if (binding.offset >= res->size) {
                violate(call, slot + " offset " + num(binding.offset) + " >= size of '" + res->name + "' (" +
                                  num(res->size) + ")");
                continue;
            }
            if (binding.size > res->size - binding.offset)
                violate(call, slot + " range [" + num(binding.offset) + ", +" + num(binding.size) +
                                  ") outside '" + res->name + "' (" + num(res->size) + " bytes)");
            const uint64_t range = binding.size ? binding.size : res->size - binding.offset;
            if (range > caps_.max_storage_buffer_bytes)
                violate(call, slot + " range " + num(range) + " > caps.max_storage_buffer_bytes");
        } else {
            if (!res->image) violate(call, slot + " expects an image, got buffer '" + res->name + "'");
            if (binding.offset != 0 || binding.size != 0) violate(call, slot + " image binding with offset/size");
        }
    }
    if (desc->indirect_buffer) {
        job.indirect = true;
        job.indirect_buffer = desc->indirect_buffer;
        job.indirect_offset = desc->indirect_offset;
        const Resource* res = buffer_for(call, desc->indirect_buffer, (what + ": indirect buffer").c_str());
        if (res) {
            if (!(res->usage & BX_BUFFER_USAGE_INDIRECT))
                violate(call, what + ": indirect buffer '" + res->name + "' lacks BX_BUFFER_USAGE_INDIRECT");
            if (desc->indirect_offset % 4 != 0) violate(call, what + ": indirect_offset not a multiple of 4");
            if (desc->indirect_offset > res->size || res->size - desc->indirect_offset < 12)
                violate(call, what + ": indirect arguments at " + num(desc->indirect_offset) + " outside '" +
                                  res->name + "'");
        }
    } else {
        for (uint32_t axis = 0; axis < 3; ++axis)
            if (desc->groups[axis] > caps_.max_group_count)
                violate(call, what + ": groups[" + num(axis) + "] = " + num(desc->groups[axis]) +
                                  " > caps.max_group_count (" + num(caps_.max_group_count) + ")");
    }
    std::memcpy(job.groups, desc->groups, sizeof(job.groups));
    jobs_.push_back(std::move(job));
    return BX_OK;
}

bx_result RecordingBackend::cmd_copy_buffer(void* command_list, bx_resource src, uint64_t src_offset,
                                            bx_resource dst, uint64_t dst_offset, uint64_t size) {
    const char* call = "cmd_copy_buffer";
    if (!command_list) violate(call, "command_list is NULL");
    if (next_job_fails()) return BX_ERROR_BACKEND;
    Resource* from = buffer_for(call, src, "src");
    Resource* to = buffer_for(call, dst, "dst");
    bool ok = from && to;
    if (from) ok = check_range(call, *from, src_offset, size, "src") && ok;
    if (to) ok = check_range(call, *to, dst_offset, size, "dst") && ok;
    if (ok && src == dst && src_offset < dst_offset + size && dst_offset < src_offset + size) {
        violate(call, "overlapping ranges in one buffer");
        ok = false;
    }
    if (ok && !from->backed) violate(call, "src '" + from->name + "' is a virtual buffer (test bug)");
    const bool same_pattern = ok && from->bytes.empty() && to->bytes.empty() && from->pattern == to->pattern &&
                              src_offset % 4 == dst_offset % 4;
    if (ok && from->backed && to->backed && !same_pattern) {
        if (from->bytes.empty()) read_pattern(*from, src_offset, size, contents(*to) + dst_offset);
        else std::memmove(contents(*to) + dst_offset, from->bytes.data() + src_offset, static_cast<size_t>(size));
    }
    Job job;
    job.type = Job::COPY;
    job.command_list = command_list;
    job.src = src;
    job.src_offset = src_offset;
    job.dst = dst;
    job.dst_offset = dst_offset;
    job.size = size;
    jobs_.push_back(std::move(job));
    return BX_OK;
}

bx_result RecordingBackend::cmd_fill_buffer(void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                                            uint32_t value) {
    const char* call = "cmd_fill_buffer";
    if (!command_list) violate(call, "command_list is NULL");
    if (next_job_fails()) return BX_ERROR_BACKEND;
    Resource* to = buffer_for(call, dst, "dst");
    if (to && check_range(call, *to, offset, size, "dst") && to->backed) {
        if (to->bytes.empty() && offset == 0 && size == to->size) {
            to->pattern = value;  // the whole of a buffer nothing else has written: no host memory yet
        } else if (!(to->bytes.empty() && value == to->pattern)) {
            uint8_t* bytes = contents(*to);
            for (uint64_t at = offset; at < offset + size; at += 4) std::memcpy(bytes + at, &value, 4);
        }
    }
    Job job;
    job.type = Job::FILL;
    job.command_list = command_list;
    job.dst = dst;
    job.dst_offset = offset;
    job.size = size;
    job.value = value;
    jobs_.push_back(std::move(job));
    return BX_OK;
}

bx_result RecordingBackend::cmd_update_buffer(void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                                              const void* data) {
    const char* call = "cmd_update_buffer";
    if (!command_list) violate(call, "command_list is NULL");
    if (!data) violate(call, "data is NULL");
    if (next_job_fails()) return BX_ERROR_BACKEND;
    Resource* to = buffer_for(call, dst, "dst");
    Job job;
    job.type = Job::UPDATE;
    job.command_list = command_list;
    job.dst = dst;
    job.dst_offset = offset;
    job.size = size;
    if (data) {
        const uint8_t* bytes = static_cast<const uint8_t*>(data);
        job.data.assign(bytes, bytes + size);  // copied at record time, as the contract says
    }
    if (to && check_range(call, *to, offset, size, "dst") && data && to->backed)
        std::memcpy(contents(*to) + offset, data, static_cast<size_t>(size));
    jobs_.push_back(std::move(job));
    return BX_OK;
}

bx_result RecordingBackend::cmd_timestamp(void* command_list, uint32_t query) {
    const char* call = "cmd_timestamp";
    if (!command_list) violate(call, "command_list is NULL");
    if (!caps_.timestamps) violate(call, "called although caps.timestamps is 0");
    if (query >= 64) violate(call, "query " + num(query) + " >= 64");
    if (next_job_fails()) return BX_ERROR_BACKEND;
    if (query < 64) written_queries_ |= uint64_t(1) << query;
    Job job;
    job.type = Job::TIMESTAMP;
    job.command_list = command_list;
    job.query = query;
    jobs_.push_back(std::move(job));
    return BX_OK;
}

bx_result RecordingBackend::read_buffer(bx_resource buffer, uint64_t offset, uint64_t size, void* dst) {
    const char* call = "read_buffer";
    ++waits_;
    if (!dst) {
        violate(call, "dst is NULL");
        return BX_ERROR_NULL_POINTER;
    }
    const Resource* res = buffer_for(call, buffer, "buffer");
    if (!res) return BX_ERROR_INVALID_ARGUMENT;
    if (!(res->usage & BX_BUFFER_USAGE_READBACK))
        violate(call, "buffer '" + res->name + "' lacks BX_BUFFER_USAGE_READBACK");
    if (offset > res->size || size > res->size - offset) {
        violate(call, "range [" + num(offset) + ", +" + num(size) + ") outside '" + res->name + "' (" +
                          num(res->size) + " bytes)");
        return BX_ERROR_INVALID_ARGUMENT;
    }
    if (!res->backed) {
        violate(call, "'" + res->name + "' is a virtual buffer (test bug)");
        return BX_ERROR_INVALID_ARGUMENT;
    }
    read_contents(*res, offset, size, dst);
    return BX_OK;
}

bx_result RecordingBackend::map_buffer(bx_resource buffer, const void** out_data) {
    const char* call = "map_buffer";
    if (!out_data) {
        violate(call, "out_data is NULL");
        return BX_ERROR_NULL_POINTER;
    }
    Resource* res = buffer_for(call, buffer, "buffer");
    if (!res) return BX_ERROR_INVALID_ARGUMENT;
    if (res->usage != BX_BUFFER_USAGE_HOST_READ) {
        violate(call, "buffer '" + res->name + "' was not created with BX_BUFFER_USAGE_HOST_READ alone");
        return BX_ERROR_INVALID_ARGUMENT;
    }
    *out_data = contents(*res);  // allocated now, never moved: jobs write into the same bytes
    ++maps_;
    return BX_OK;
}

bx_result RecordingBackend::get_buffer_size(bx_resource buffer, uint64_t* out_bytes) {
    const char* call = "get_buffer_size";
    if (!out_bytes) {
        violate(call, "out_bytes is NULL");
        return BX_ERROR_NULL_POINTER;
    }
    const Resource* res = resource(buffer);
    if (!res || res->image) return BX_ERROR_INVALID_ARGUMENT;  // the core asks about the caller's handles
    *out_bytes = res->size;
    return BX_OK;
}

bx_result RecordingBackend::read_image(bx_resource image, void* dst) {
    const char* call = "read_image";
    ++waits_;
    if (!dst) {
        violate(call, "dst is NULL");
        return BX_ERROR_NULL_POINTER;
    }
    const Resource* res = resource(image);
    if (!res || !res->image) {
        violate(call, hex(image) + " is not a live image");
        return BX_ERROR_INVALID_ARGUMENT;
    }
    read_contents(*res, 0, res->size, dst);
    return BX_OK;
}

bx_result RecordingBackend::read_timestamps(uint32_t first, uint32_t count, uint64_t* out_ns) {
    const char* call = "read_timestamps";
    ++waits_;
    if (!out_ns) {
        violate(call, "out_ns is NULL");
        return BX_ERROR_NULL_POINTER;
    }
    if (first >= 64 || count > 64 - first) {
        violate(call, "slots [" + num(first) + ", +" + num(count) + ") outside 0..63");
        return BX_ERROR_INVALID_ARGUMENT;
    }
    for (uint32_t i = 0; i < count; ++i)
        if (!(written_queries_ >> (first + i) & 1u)) violate(call, "query " + num(first + i) + " was never written");
    for (uint32_t i = 0; i < count; ++i) out_ns[i] = uint64_t(first + i) * 1000u;  // monotonic, 1 us apart
    return BX_OK;
}

}  // namespace bxtest
