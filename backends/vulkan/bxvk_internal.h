// bxvk_internal.h - what the files of the Vulkan backend share (not installed, never included by users):
// the backend's state (struct bxvk_backend), its resource and pipeline slots, the handle helpers, and the
// functions one file defines for the others (namespace bxvk_detail).
//
// Files of the backend (brixel_vulkan.h is the contract):
//   brixel_vulkan.cpp   device checks and caps, bxvk_create / bxvk_destroy, the bx_backend table
//   bxvk_resources.cpp  resource slots, device memory, buffers and images, bxvk_import_buffer and friends
//   bxvk_pipelines.cpp  pipeline slots, compute pipelines with their push-descriptor set layouts
//   bxvk_commands.cpp   barriers and the recorded jobs: dispatch, copy, fill, update, timestamp
//   bxvk_descriptors.cpp  the descriptor pools of BXVK_DESCRIPTORS_SETS mode, bxvk_recycle_descriptors
//   bxvk_transfers.cpp  one-time submits, the staging buffer, read_buffer / read_image / read_timestamps,
//                       bxvk_upload
#ifndef BXVK_INTERNAL_H
#define BXVK_INTERNAL_H

#include <string>
#include <vector>

#include "brixel/brixel_vulkan.h"

namespace bxvk_detail {

constexpr uint32_t kQueryCount = 64;                     // slots of the timestamp query pool
constexpr uint64_t kUpdateChunkBytes = 65536;            // vkCmdUpdateBuffer's dataSize limit
constexpr uint64_t kStagingChunkBytes = 32ull << 20;     // largest staging buffer kept (bytes)
constexpr uint64_t kStagingMinBytes = 1ull << 20;        // smallest staging buffer created (bytes)

// The Vulkan descriptor types a pipeline's bindings take (bx_binding_type -> descriptor_kind), counted per
// pipeline and per descriptor pool.
enum DescriptorKind : uint32_t { kStorageBuffer, kUniformBuffer, kStorageImage, kSampledImage, kDescriptorKinds };
constexpr VkDescriptorType kDescriptorTypes[kDescriptorKinds] = {
    VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
    VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE};

// Buffer SRVs and UAVs are storage buffers (a read-only one is NonWritable in the SPIR-V), texture SRVs sampled
// images, texture UAVs storage images, constant buffers uniform buffers. False for an unknown type.
inline bool descriptor_kind(bx_binding_type type, DescriptorKind* out) {
    switch (type) {
    case BX_BINDING_BUFFER_SRV:
    case BX_BINDING_BUFFER_UAV: *out = kStorageBuffer; return true;
    case BX_BINDING_CONSTANT_BUFFER: *out = kUniformBuffer; return true;
    case BX_BINDING_TEXTURE_UAV: *out = kStorageImage; return true;
    case BX_BINDING_TEXTURE_SRV: *out = kSampledImage; return true;
    default: return false;
    }
}

// Descriptors of each kind in one descriptor pool (BXVK_DESCRIPTORS_SETS): room for the pool's
// BXVK_DESCRIPTOR_SETS_PER_POOL sets at 8 storage buffers and one uniform buffer and one image of each kind per
// set on average (Brixel's passes bind 1 to 11 storage buffers, at most one image and no uniform buffer). A
// set takes its pool's descriptors; when they run out first, the next set goes to the next pool. Each count is
// at least BX_MAX_BINDINGS, so any set fits an empty pool.
constexpr uint32_t kPoolDescriptors[kDescriptorKinds] = {BXVK_DESCRIPTOR_SETS_PER_POOL * 8u,  // storage buffers
                                                         BXVK_DESCRIPTOR_SETS_PER_POOL,       // uniform buffers
                                                         BXVK_DESCRIPTOR_SETS_PER_POOL,       // storage images
                                                         BXVK_DESCRIPTOR_SETS_PER_POOL};      // sampled images
static_assert(BXVK_DESCRIPTOR_SETS_PER_POOL >= BX_MAX_BINDINGS, "a set must fit an empty pool");

enum class ResourceKind : uint8_t { free, buffer, image };

struct Resource {
    ResourceKind kind = ResourceKind::free;
    uint32_t generation = 1;       // bumped when the slot is freed, so stale handles are rejected
    bool imported = false;         // caller-owned VkBuffer: never destroyed here
    uint32_t usage = 0;            // bx_buffer_usage bits (created buffers)
    uint64_t size = 0;             // bytes (buffers) or texels (images)
    uint32_t extent[3] = {0, 0, 0};
    VkBuffer buffer = VK_NULL_HANDLE;
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;        // BX_BUFFER_USAGE_HOST_READ buffers: mapped for their whole life
    std::string name;
};

struct Pipeline {
    bool live = false;
    uint32_t generation = 1;
    uint32_t binding_count = 0;
    DescriptorKind kinds[BX_MAX_BINDINGS] = {};  // descriptor kind of each binding (its bx_binding_type's)
    uint32_t vk_bindings[BX_MAX_BINDINGS] = {};  // binding number (set 0) of each: bx_spirv_binding
    uint32_t push_constant_bytes = 0;
    uint32_t descriptor_counts[kDescriptorKinds] = {};  // bindings per DescriptorKind
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
};

// One descriptor pool of BXVK_DESCRIPTORS_SETS mode and what is left in it until the next reset.
struct DescriptorPool {
    VkDescriptorPool pool = VK_NULL_HANDLE;
    uint32_t sets_left = 0;
    uint32_t descriptors_left[kDescriptorKinds] = {};  // per DescriptorKind, as Pipeline::descriptor_counts
};

// Handles: low 32 bits = slot index + 1 (never 0), high 32 bits = the slot's generation.
inline uint64_t make_handle(uint32_t index, uint32_t generation) {
    return (uint64_t(generation) << 32) | uint64_t(index + 1u);
}

inline bool split_handle(uint64_t handle, uint32_t* index, uint32_t* generation) {
    uint32_t low = uint32_t(handle & 0xffffffffu);
    if (low == 0) return false;
    *index = low - 1u;
    *generation = uint32_t(handle >> 32);
    return true;
}

inline bool range_ok(uint64_t offset, uint64_t size, uint64_t total) {
    return offset <= total && size <= total - offset;
}

}  // namespace bxvk_detail

struct bxvk_backend {
    bxvk_desc desc = {};
    bx_backend table = {};
    VkPhysicalDeviceProperties properties = {};
    VkPhysicalDeviceMemoryProperties memory_properties = {};
    uint32_t subgroup_size_min = 0;
    uint32_t subgroup_size_max = 0;
    uint32_t max_push_descriptors = 0;
    uint64_t max_memory_allocation_size = 0;
    uint32_t timestamp_valid_bits = 0;
    PFN_vkCmdPushDescriptorSetKHR cmd_push_descriptor_set = nullptr;

    VkPipelineCache pipeline_cache = VK_NULL_HANDLE;
    VkCommandPool command_pool = VK_NULL_HANDLE;   // for the backend's own one-time submits
    VkCommandBuffer command_buffer = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    VkQueryPool query_pool = VK_NULL_HANDLE;       // kQueryCount timestamps, or none

    VkBuffer staging_buffer = VK_NULL_HANDLE;      // host-visible, TRANSFER_SRC | TRANSFER_DST
    VkDeviceMemory staging_memory = VK_NULL_HANDLE;
    void* staging_mapped = nullptr;
    uint64_t staging_capacity = 0;
    bool staging_coherent = true;

    std::vector<bxvk_detail::Resource> resources;
    std::vector<uint32_t> free_resources;
    std::vector<bxvk_detail::Pipeline> pipelines;
    std::vector<uint32_t> free_pipelines;

    // BXVK_DESCRIPTORS_SETS: every pool created so far (reset, never freed, by bxvk_recycle_descriptors);
    // sets come from descriptor_pools[current_pool] and the pools after it.
    std::vector<bxvk_detail::DescriptorPool> descriptor_pools;
    size_t current_pool = 0;
};

namespace bxvk_detail {

// ---- brixel_vulkan.cpp
// A line for the caller's log (bxvk_desc.log; stderr without one), printf-style.
void bxvk_log(const bxvk_desc& desc, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
// "<what> failed (VkResult r)" as a log line.
void log_vk(const bxvk_desc& desc, const char* what, VkResult r);
bx_result result_from_vk(VkResult r);
bx_result get_caps(void* user, bx_backend_caps* out_caps);

// ---- bxvk_resources.cpp
Resource* find_resource(bxvk_backend* b, bx_resource handle);
Resource* find_buffer(bxvk_backend* b, bx_resource handle);
Resource* find_image(bxvk_backend* b, bx_resource handle);
bool acquire_resource_slot(bxvk_backend* b, uint32_t* out_index);
void release_resource(bxvk_backend* b, uint32_t index);
VkResult allocate_memory(const bxvk_backend* b, const VkMemoryRequirements& req, VkMemoryPropertyFlags required,
                         VkMemoryPropertyFlags preferred, VkDeviceMemory* out_memory, uint32_t* out_type);
bx_result create_buffer(void* user, const bx_buffer_desc* desc, bx_resource* out_buffer);
bx_result create_image(void* user, const bx_image_desc* desc, bx_resource* out_image);
void destroy_resource(void* user, bx_resource resource);

// ---- bxvk_pipelines.cpp
Pipeline* find_pipeline(bxvk_backend* b, bx_pipeline handle);
void release_pipeline(bxvk_backend* b, uint32_t index);
bx_result create_pipeline(void* user, const bx_pipeline_desc* desc, bx_pipeline* out_pipeline);
void destroy_pipeline(void* user, bx_pipeline pipeline);

// ---- bxvk_commands.cpp
void record_memory_barrier(VkCommandBuffer cb, VkPipelineStageFlags src_stages, VkAccessFlags src_access,
                           VkPipelineStageFlags dst_stages, VkAccessFlags dst_access);
void record_before_transfer(VkCommandBuffer cb);
void record_transfer_to_host(VkCommandBuffer cb);
void record_image_layout(VkCommandBuffer cb, VkImage image, VkImageLayout old_layout, VkImageLayout new_layout,
                         VkPipelineStageFlags src_stages, VkAccessFlags src_access, VkPipelineStageFlags dst_stages,
                         VkAccessFlags dst_access);
bx_result cmd_dispatch(void* user, void* command_list, const bx_dispatch_desc* desc);
bx_result cmd_copy_buffer(void* user, void* command_list, bx_resource src, uint64_t src_offset, bx_resource dst,
                          uint64_t dst_offset, uint64_t size);
bx_result cmd_fill_buffer(void* user, void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                          uint32_t value);
bx_result cmd_update_buffer(void* user, void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                            const void* data);
bx_result cmd_timestamp(void* user, void* command_list, uint32_t query);

// ---- bxvk_descriptors.cpp
bx_result allocate_descriptor_set(bxvk_backend* b, const Pipeline& p, VkDescriptorSet* out_set);
void destroy_descriptor_pools(bxvk_backend* b);

// ---- bxvk_transfers.cpp
VkCommandBuffer begin_immediate(bxvk_backend* b);
bx_result submit_immediate(bxvk_backend* b);
void destroy_staging(bxvk_backend* b);
bx_result read_buffer(void* user, bx_resource buffer, uint64_t offset, uint64_t size, void* dst);
bx_result get_buffer_size(void* user, bx_resource buffer, uint64_t* out_bytes);
bx_result import_buffer(void* user, const bx_buffer_import_desc* desc, bx_resource* out_buffer);
bx_result map_buffer(void* user, bx_resource buffer, const void** out_data);
bx_result read_image(void* user, bx_resource image, void* dst);
bx_result read_timestamps(void* user, uint32_t first, uint32_t count, uint64_t* out_ns);

}  // namespace bxvk_detail

#endif  // BXVK_INTERNAL_H
