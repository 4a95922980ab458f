// recording_backend.h - a recording (null) backend: the whole bx_backend table on the CPU, for testing the
// core without a GPU.
//
// What it implements
//  - Resources live in host memory, allocated at their first write. Transfer jobs (copy, fill, update) run on the host the moment they are
//    recorded, so read_buffer/read_image return what they wrote. Dispatches are recorded, never executed:
//    what shaders would write stays as it was.
//  - Every live resource and pipeline is tracked; handles are never reused, so a stale handle is detected.
//  - Every call is checked against the contract in brixel_backend.h (alignment against the caps, group
//    counts, binding count and types, push constant sizes, known handles, sizes that are multiples of 4,
//    indirect buffers created with BX_BUFFER_USAGE_INDIRECT, readback buffers created with _READBACK,
//    timestamps read only from queries written, ...).
//    A broken rule is appended to violations() and the call still proceeds where it can; tests fail on any.
//  - Every job is appended to jobs(): type, command list, pipeline and its pass, groups or indirect source,
//    bindings, push constants, transfer ranges.
//  - Fault injection: fail the Nth create_* call (or the Nth cmd_* call) from the moment it is armed.
//  - An optional device memory limit: creations beyond it fail with BX_ERROR_OUT_OF_MEMORY.
//
// No global state: every RecordingBackend is independent, and its table's `user` points to it.
// Not thread-safe (neither is the core for one context).
#ifndef BX_RECORDING_BACKEND_H
#define BX_RECORDING_BACKEND_H

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "brixel/brixel_backend.h"

namespace bxtest {

// One recorded job.
struct Job {
    enum Type { DISPATCH, COPY, FILL, UPDATE, TIMESTAMP };
    Type type = DISPATCH;
    void* command_list = nullptr;

    // DISPATCH
    bx_pipeline pipeline = 0;
    bx_pass pass = BX_PASS_COUNT;       // pass of the pipeline, BX_PASS_COUNT when the pipeline is unknown
    uint32_t groups[3] = {0, 0, 0};     // direct group counts (as given, also for indirect dispatches)
    bool indirect = false;
    bx_resource indirect_buffer = 0;
    uint64_t indirect_offset = 0;
    std::vector<bx_binding> bindings;
    std::vector<uint8_t> push_constants;  // the pipeline's push_constant_bytes, copied at record time

    // COPY (src, src_offset -> dst, dst_offset), FILL (dst, dst_offset, value), UPDATE (dst, dst_offset, data)
    bx_resource src = 0;
    uint64_t src_offset = 0;
    bx_resource dst = 0;
    uint64_t dst_offset = 0;
    uint64_t size = 0;
    uint32_t value = 0;
    std::vector<uint8_t> data;

    // TIMESTAMP
    uint32_t query = 0;

    // Push constants read as type T (zero-filled when fewer bytes were pushed).
    template <typename T> T constants() const;
};

// A live buffer or image.
struct Resource {
    bool image = false;
    uint64_t size = 0;                  // bytes (images: width*height*depth)
    uint32_t usage = 0;                 // bx_buffer_usage bits (buffers)
    uint32_t extent[3] = {0, 0, 0};     // texels (images)
    std::string name;
    std::vector<uint8_t> bytes;         // contents, zero-initialised (the contract says undefined); empty
                                        // until the first write that is not all `pattern`
    uint32_t pattern = 0;               // while `bytes` is empty, every 4-byte word of the contents (a fill
                                        // of the whole buffer sets it without allocating)
    bool backed = true;                 // false: a virtual buffer without host memory (make_virtual_buffer)
};

// A live pipeline: a copy of its description.
struct Pipeline {
    bx_pass pass = BX_PASS_COUNT;
    uint32_t binding_count = 0;
    bx_binding_layout bindings[BX_MAX_BINDINGS] = {};
    uint32_t push_constant_bytes = 0;
    std::vector<uint32_t> spirv;
};

class RecordingBackend {
public:
    // Caps of a typical desktop GPU: 65535 groups, 128 push constant bytes, 256-byte offset alignment,
    // 4 GiB - 1 storage range, 2048 texels per 3D image axis, subgroups of 32, timestamps.
    static bx_backend_caps default_caps();

    explicit RecordingBackend(const bx_backend_caps& caps = default_caps());
    ~RecordingBackend();
    RecordingBackend(const RecordingBackend&) = delete;
    RecordingBackend& operator=(const RecordingBackend&) = delete;

    // The table to put into bx_context_desc::backend. Valid for the backend's life.
    const bx_backend* table() const { return &table_; }
    // A copy of the table that tests may corrupt (version, NULL entries) without touching table().
    bx_backend table_copy() const { return table_; }

    // Caps returned by get_caps; change them before creating a context.
    bx_backend_caps& caps() { return caps_; }

    // Fault injection. The nth (1-based) create_buffer/create_image/create_pipeline call from now fails with
    // BX_ERROR_OUT_OF_MEMORY and creates nothing; 0 disarms. create_calls() counts every create_* call made.
    void fail_create_call(uint32_t nth) { fail_create_at_ = nth ? create_calls_ + nth : 0; }
    uint32_t create_calls() const { return create_calls_; }
    // The nth cmd_* call from now fails with BX_ERROR_BACKEND and records nothing; 0 disarms.
    void fail_job_call(uint32_t nth) { fail_job_at_ = nth ? job_calls_ + nth : 0; }
    uint32_t job_calls() const { return job_calls_; }
    // Device memory: a create_buffer/create_image that would take live_bytes() above `bytes` fails with
    // BX_ERROR_OUT_OF_MEMORY and creates nothing (virtual buffers count too). 0: no limit (the default).
    void limit_live_bytes(uint64_t bytes) { live_bytes_limit_ = bytes; }

    // Live objects.
    size_t live_buffers() const;
    size_t live_images() const;
    size_t live_resources() const { return resources_.size(); }
    size_t live_pipelines() const { return pipelines_.size(); }
    size_t live_objects() const { return resources_.size() + pipelines_.size(); }
    uint64_t live_bytes() const;  // sum of the sizes of live buffers and images
    const std::map<bx_resource, Resource>& resources() const { return resources_; }
    const std::map<bx_pipeline, Pipeline>& pipelines() const { return pipelines_; }
    const Resource* resource(bx_resource handle) const;  // NULL when not live
    Resource* resource(bx_resource handle);
    const Pipeline* pipeline(bx_pipeline handle) const;  // NULL when not live
    bx_pipeline pipeline_of(bx_pass pass) const;         // a live pipeline of that pass, or 0

    // Calls that wait for the device (read_buffer, read_image, read_timestamps), and map_buffer calls, so far.
    uint32_t waits() const { return waits_; }
    uint32_t maps() const { return maps_; }

    // Recorded jobs, in recording order (all command lists).
    const std::vector<Job>& jobs() const { return jobs_; }
    void clear_jobs() { jobs_.clear(); }
    std::vector<bx_pass> dispatched_passes() const;  // pass of every DISPATCH job, in order

    // Contract violations, one message each, in order.
    const std::vector<std::string>& violations() const { return violations_; }
    void clear_violations() { violations_.clear(); }
    std::string violation_report() const;  // all violations, one per line ("" when none)

    // Test helper: a STORAGE buffer holding `data` (size rounded up to 4), created through the table.
    // Returns 0 on failure.
    bx_resource make_buffer(const void* data, uint64_t size, uint32_t usage = BX_BUFFER_USAGE_STORAGE,
                            const char* name = nullptr);

    // Test helper: a buffer of any size without host memory, for jobs that are recorded but never run
    // (e.g. a trace over 10M rays). Transfers into it are checked but not executed; reading it is a
    // violation. Returns 0 on failure.
    bx_resource make_virtual_buffer(uint64_t size, uint32_t usage = BX_BUFFER_USAGE_STORAGE,
                                    const char* name = nullptr);

private:
    static RecordingBackend* self(void* user);
    void violate(const char* call, const std::string& what);
    bool next_create_fails();
    bool next_job_fails();
    bool fits_limit(uint64_t size) const;  // a new resource of `size` bytes stays within limit_live_bytes
    Resource* buffer_for(const char* call, bx_resource handle, const char* role);
    bool check_range(const char* call, const Resource& buffer, uint64_t offset, uint64_t size,
                     const char* role);

    bx_result get_caps(bx_backend_caps* out_caps);
    bx_result create_buffer(const bx_buffer_desc* desc, bx_resource* out_buffer);
    bx_result create_image(const bx_image_desc* desc, bx_resource* out_image);
    void destroy_resource(bx_resource resource);
    bx_result create_pipeline(const bx_pipeline_desc* desc, bx_pipeline* out_pipeline);
    void destroy_pipeline(bx_pipeline pipeline);
    bx_result cmd_dispatch(void* command_list, const bx_dispatch_desc* desc);
    bx_result cmd_copy_buffer(void* command_list, bx_resource src, uint64_t src_offset, bx_resource dst,
                              uint64_t dst_offset, uint64_t size);
    bx_result cmd_fill_buffer(void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                              uint32_t value);
    bx_result cmd_update_buffer(void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                                const void* data);
    bx_result cmd_timestamp(void* command_list, uint32_t query);
    bx_result read_buffer(bx_resource buffer, uint64_t offset, uint64_t size, void* dst);
    bx_result read_image(bx_resource image, void* dst);
    bx_result read_timestamps(uint32_t first, uint32_t count, uint64_t* out_ns);
    bx_result get_buffer_size(bx_resource buffer, uint64_t* out_bytes);
    bx_result map_buffer(bx_resource buffer, const void** out_data);

    bx_backend table_;
    bx_backend_caps caps_;
    // Resources and pipelines share one sequence, so a mixed-up handle is unknown. The upper 32 bits come
    // from the backend's address, so handles of two live backends differ too.
    uint64_t next_handle_ = 0;
    std::map<bx_resource, Resource> resources_;
    std::map<bx_pipeline, Pipeline> pipelines_;
    std::vector<Job> jobs_;
    std::vector<std::string> violations_;
    uint32_t create_calls_ = 0;
    uint32_t fail_create_at_ = 0;
    uint64_t written_queries_ = 0;  // bit q: cmd_timestamp has written query q
    uint32_t job_calls_ = 0;
    uint32_t waits_ = 0;
    uint32_t maps_ = 0;
    uint32_t fail_job_at_ = 0;
    bool next_buffer_virtual_ = false;
    uint64_t live_bytes_limit_ = 0;
};

template <typename T> T Job::constants() const {
    T value_out{};
    uint8_t* out = reinterpret_cast<uint8_t*>(&value_out);
    for (size_t i = 0; i < sizeof(T) && i < push_constants.size(); ++i) out[i] = push_constants[i];
    return value_out;
}

}  // namespace bxtest

#endif  // BX_RECORDING_BACKEND_H
