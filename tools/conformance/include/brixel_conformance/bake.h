// bake.h - the GPU side of a measurement, through the backend table only: upload a scene, bake one
// static cascade with bx_update, read the field back, trace rays with bx_trace.
//
// Backend-agnostic: everything goes through a const bx_backend* plus the few host operations the table
// does not have (GpuHost). vulkan_host.h fills a GpuHost for the Vulkan headless device; an integrator
// fills one for their own backend and runs the same measurements.
#ifndef BRIXEL_CONFORMANCE_BAKE_H
#define BRIXEL_CONFORMANCE_BAKE_H

#include <cstdint>
#include <string>
#include <vector>

#include "brixel/brixel.h"
#include "brixel_conformance/field.h"
#include "brixel_conformance/fit.h"
#include "brixel_conformance/scene.h"

namespace bxc {

// What a bake needs besides the backend table. Function pointers receive `user` unchanged.
struct GpuHost {
    const bx_backend* backend = nullptr;  // required, valid for the GpuHost's life
    void* user = nullptr;
    // Optional: synchronous copy of size bytes (multiple of 4) into buffer at offset (bytes). When NULL,
    // uploads are recorded with the table's cmd_update_buffer in 64 KiB pieces and submitted.
    bx_result (*upload)(void* user, bx_resource buffer, uint64_t offset, const void* data, uint64_t size) = nullptr;
    // Required: a new command list in the recording state (NULL on failure).
    void* (*begin)(void* user) = nullptr;
    // Required: end, submit and wait for a command list from begin; it is invalid afterwards.
    bx_result (*submit_wait)(void* user, void* command_list) = nullptr;
    // Optional: validation messages so far (0 when NULL).
    uint32_t (*validation_messages)(void* user) = nullptr;
    std::string device_name;  // human-readable
};

// A buffer of at least `size` bytes (rounded up to a multiple of 4) on the host's backend.
// Throws std::runtime_error on failure.
bx_resource create_host_buffer(const GpuHost& host, uint64_t size, uint32_t usage, const char* name);
// Copy size bytes (a multiple of 4) of data to the start of buffer and wait until it is there (the
// host's upload, or cmd_update_buffer in 64 KiB pieces submitted at once). Throws on failure.
void upload_buffer(const GpuHost& host, bx_resource buffer, const void* data, uint64_t size);

struct BakeOptions {
    uint32_t max_updates = 8;        // bx_update calls until nothing is deferred
    uint32_t max_iterations = 1024;  // bx_trace_desc.max_iterations
    bool wavefront = true;           // trace with a scratch buffer (bx_trace_desc.scratch): the wavefront
    uint32_t max_bricks_per_update = 0;  // 0: sized from the scene; else forces deferral over updates
    // 0: the scene's triangles (one build holds them all); fewer split each cascade's build over several
    // updates (bx_update), with the reference budget scaled down by the same fraction: a big scene baked
    // with small scratch
    uint32_t max_triangles_per_update = 0;
    uint32_t light_brick_max_triangles = 32;  // bx_context_desc.light_brick_max_triangles
    // Index buffer format of the uploaded scene: BX_INDEX_FORMAT_UINT32, or BX_INDEX_FORMAT_UINT16 (every
    // index must be <= 65535: GpuField throws std::invalid_argument otherwise).
    bx_index_format index_format = BX_INDEX_FORMAT_UINT32;
};

// The baked cascades, read back (index 0 the finest, as in the context).
struct BakeReadback {
    std::vector<uint32_t> voxel_map;  // cascade_count() * BX_CASCADE_VOXELS entries: cascade c's map
                                      // starts at entry c * BX_CASCADE_VOXELS (one cascade: just its map)
    std::vector<uint8_t> atlas;       // bx_atlas_bytes texels (shared by all cascades)
    uint32_t atlas_bricks[3] = {0, 0, 0};
    std::vector<bx_cascade_info> infos;  // per cascade, as the tracer sees them
    bx_cascade_info info{};           // the coarsest cascade's (infos.back()): the only one with one cascade
    bx_update_stats last_stats{};     // of the last update
    uint64_t references = 0, references_deferred = 0, allocation_failures = 0, bad_triangles = 0,
             bricks_freed = 0, triangles_deferred = 0;  // summed over the updates (references_deferred and
                                                        // allocation_failures: the last update's)
    // The CPU estimate the context's budgets and atlas were sized from (summed over the cascades): the
    // voxels the stored triangles touch and their (triangle, voxel) references with the gather's growth.
    uint64_t estimated_bricks = 0, estimated_references = 0;
    uint32_t atlas_rebakes = 0;       // times the bake started again with a larger atlas: the estimate fell
                                      // short of the bricks (faces on voxel planes) and the atlas filled
    uint32_t first_atlas_bricks = 0;  // atlas_brick_capacity of the first start (the estimate and its margin)
    uint64_t gpu_bytes = 0;           // bx_gpu_bytes (field + build scratch)
    bx_gpu_memory gpu_memory{};       // gpu_bytes by what it holds (bx_get_gpu_memory at bricks_in_use)
    uint64_t field_bytes = 0;         // bx_field_bytes: what a tracer reads
    bx_profile profile{};             // GPU time per pass of the updates (bx_profile_end; zero without timestamps)
    uint32_t updates = 0;             // bx_update calls made
    double bake_ms = 0;               // GPU time of the updates when timestamps work, else wall clock
    double bake_wall_ms = 0;          // wall clock of the update submits
    bool gpu_timestamps = false;

    uint32_t cascade_count() const { return uint32_t(infos.size()); }
    Grid grid() const { return grid_from_info(info); }              // the coarsest cascade's
    Grid grid(uint32_t cascade) const { return grid_from_info(infos.at(cascade)); }
    std::vector<Grid> grids() const;                                // all, finest first
    FieldView view() const { return view(cascade_count() - 1); }   // the coarsest; valid while this lives
    FieldView view(uint32_t cascade) const;                         // valid while this BakeReadback lives
};

class GpuField {
public:
    // Upload the scene (vertex and index buffers through create_buffer + upload), create a context with
    // one static cascade (fit.voxel_size, centre fit.center) sized for the scene from a CPU estimate (when
    // the atlas fills, the bake starts again with a larger one: BakeReadback.atlas_rebakes), one static
    // instance (identity transform), run bx_update until nothing is deferred (at most max_updates), read back.
    // Throws std::runtime_error with the call, bx_result name and the context's message on failure.
    GpuField(const GpuHost& host, const Scene& scene, const CascadeFit& fit, const BakeOptions& options = {});
    // The same with fits.size() (1..BX_MAX_CASCADES) static cascades in one context, cascade k from fits[k]
    // (finest first, as fit_cascades returns them; the context's centre is fits.back().center). The atlas
    // and the brick budget are sized from the sum of the per-cascade CPU estimates; the triangle and
    // reference budgets (one cascade's update) from the scene's triangles and the largest cascade's.
    GpuField(const GpuHost& host, const Scene& scene, const std::vector<CascadeFit>& fits,
             const BakeOptions& options = {});
    ~GpuField();
    GpuField(const GpuField&) = delete;
    GpuField& operator=(const GpuField&) = delete;

    const BakeReadback& readback() const { return readback_; }
    bx_context* context() { return context_; }
    const GpuHost& host() const { return host_; }

    // Trace rays (world, unit directions) through every cascade with bx_trace (cascade_first 0,
    // cascade_last cascade_count - 1: fine to coarse); one bx_hit per ray.
    // out_ms (may be NULL) receives the trace time (GPU timestamps when available, else wall clock).
    // out_profile (may be NULL) receives the GPU time per pass of the trace (bx_profile; all zero when the
    // device has no timestamps).
    std::vector<bx_hit> trace(const std::vector<bx_ray>& rays, double* out_ms, bx_profile* out_profile = nullptr);

private:
    void bake(const Scene& scene, const std::vector<CascadeFit>& fits);
    // One try of the bake: a context from desc, the scene's instance, updates until nothing is left unbuilt
    // or the atlas is full (bake_atlas_full).
    void bake_context(bx_context_desc desc, const Scene& scene, uint32_t tris, uint32_t bricks);
    bool bake_atlas_full(const bx_context_desc& desc) const;
    void read_back(uint32_t cascade_count);
    void release();
    void upload(bx_resource buffer, const void* data, uint64_t size);
    bx_resource create_buffer(uint64_t size, uint32_t usage, const char* name);

    GpuHost host_;
    BakeOptions options_;
    bx_context* context_ = nullptr;
    bx_resource vertices_ = 0, indices_ = 0;
    bool timestamps_ = false;
    BakeReadback readback_;
};

}  // namespace bxc

#endif
