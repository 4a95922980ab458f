// fault_backend.cpp - see fault_backend.h.
#include "fault_backend.h"

#include "alloc_faults.h"

namespace bxtest {

bool FaultBackend::fail_now(const char* entry)
{
    ++calls_;
    if (fail_at_ == 0 || calls_ != fail_at_) return false;
    fired_ = true;
    fired_entry_ = entry;
    fail_at_ = 0;
    return true;
}

FaultBackend::FaultBackend(const bx_backend* inner) : inner_(inner)
{
    table_.version = inner->version;
    table_.user = this;
    table_.get_caps = [](void* u, bx_backend_caps* out) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;  // only the core's own allocations fail
        if (f->fail_now("get_caps")) return BX_ERROR_BACKEND;
        return f->inner_->get_caps(f->inner_->user, out);
    };
    table_.create_buffer = [](void* u, const bx_buffer_desc* d, bx_resource* out) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("create_buffer")) return BX_ERROR_OUT_OF_MEMORY;
        return f->inner_->create_buffer(f->inner_->user, d, out);
    };
    table_.create_image = [](void* u, const bx_image_desc* d, bx_resource* out) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("create_image")) return BX_ERROR_OUT_OF_MEMORY;
        return f->inner_->create_image(f->inner_->user, d, out);
    };
    table_.destroy_resource = [](void* u, bx_resource r) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        f->inner_->destroy_resource(f->inner_->user, r);
    };
    table_.create_pipeline = [](void* u, const bx_pipeline_desc* d, bx_pipeline* out) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("create_pipeline")) return BX_ERROR_OUT_OF_MEMORY;
        return f->inner_->create_pipeline(f->inner_->user, d, out);
    };
    table_.destroy_pipeline = [](void* u, bx_pipeline p) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        f->inner_->destroy_pipeline(f->inner_->user, p);
    };
    table_.cmd_dispatch = [](void* u, void* cmd, const bx_dispatch_desc* d) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("cmd_dispatch")) return BX_ERROR_BACKEND;
        return f->inner_->cmd_dispatch(f->inner_->user, cmd, d);
    };
    table_.cmd_copy_buffer = [](void* u, void* cmd, bx_resource src, uint64_t so, bx_resource dst, uint64_t dof,
                                uint64_t size) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("cmd_copy_buffer")) return BX_ERROR_BACKEND;
        return f->inner_->cmd_copy_buffer(f->inner_->user, cmd, src, so, dst, dof, size);
    };
    table_.cmd_fill_buffer = [](void* u, void* cmd, bx_resource dst, uint64_t offset, uint64_t size, uint32_t v) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("cmd_fill_buffer")) return BX_ERROR_BACKEND;
        return f->inner_->cmd_fill_buffer(f->inner_->user, cmd, dst, offset, size, v);
    };
    table_.cmd_update_buffer = [](void* u, void* cmd, bx_resource dst, uint64_t offset, uint64_t size,
                                  const void* data) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("cmd_update_buffer")) return BX_ERROR_BACKEND;
        return f->inner_->cmd_update_buffer(f->inner_->user, cmd, dst, offset, size, data);
    };
    if (inner->cmd_timestamp)
        table_.cmd_timestamp = [](void* u, void* cmd, uint32_t query) {
            FaultBackend* f = self(u);
            alloc_faults::Suspend backend_allocations;
            if (f->fail_now("cmd_timestamp")) return BX_ERROR_BACKEND;
            return f->inner_->cmd_timestamp(f->inner_->user, cmd, query);
        };
    table_.read_buffer = [](void* u, bx_resource b, uint64_t offset, uint64_t size, void* dst) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("read_buffer")) return BX_ERROR_BACKEND;
        return f->inner_->read_buffer(f->inner_->user, b, offset, size, dst);
    };
    table_.read_image = [](void* u, bx_resource image, void* dst) {
        FaultBackend* f = self(u);
        alloc_faults::Suspend backend_allocations;
        if (f->fail_now("read_image")) return BX_ERROR_BACKEND;
        return f->inner_->read_image(f->inner_->user, image, dst);
    };
    if (inner->get_buffer_size)
        table_.get_buffer_size = [](void* u, bx_resource buffer, uint64_t* out_bytes) {
            FaultBackend* f = self(u);
            alloc_faults::Suspend backend_allocations;
            if (f->fail_now("get_buffer_size")) return BX_ERROR_BACKEND;
            return f->inner_->get_buffer_size(f->inner_->user, buffer, out_bytes);
        };
    if (inner->map_buffer)
        table_.map_buffer = [](void* u, bx_resource buffer, const void** out_data) {
            FaultBackend* f = self(u);
            alloc_faults::Suspend backend_allocations;
            if (f->fail_now("map_buffer")) return BX_ERROR_BACKEND;
            return f->inner_->map_buffer(f->inner_->user, buffer, out_data);
        };
    if (inner->read_timestamps)
        table_.read_timestamps = [](void* u, uint32_t first, uint32_t count, uint64_t* out) {
            FaultBackend* f = self(u);
            alloc_faults::Suspend backend_allocations;
            if (f->fail_now("read_timestamps")) return BX_ERROR_BACKEND;
            return f->inner_->read_timestamps(f->inner_->user, first, count, out);
        };
}

}  // namespace bxtest
