// brixel_vulkan.cpp - implements the Vulkan backend of Brixel: the bx_backend table of
// brixel_backend.h on a caller-owned VkDevice (see brixel_vulkan.h for the contract).
//
// Layout of this file: state and handle tables; small Vulkan helpers (memory types, one-time submits,
// the staging buffer, barriers); the table entries in the order of bx_backend; the public bxvk_*
// functions.
#include "brixel_vulkan.h"

#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

namespace {

constexpr uint32_t kQueryCount = 64;                     // slots of the timestamp query pool
constexpr uint64_t kUpdateChunkBytes = 65536;            // vkCmdUpdateBuffer's dataSize limit
constexpr uint64_t kStagingChunkBytes = 32ull << 20;     // largest staging buffer kept (bytes)
constexpr uint64_t kStagingMinBytes = 1ull << 20;        // smallest staging buffer created (bytes)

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
    std::string name;
};

struct Pipeline {
    bool live = false;
    uint32_t generation = 1;
    uint32_t binding_count = 0;
    bx_binding_type bindings[BX_MAX_BINDINGS] = {};
    uint32_t push_constant_bytes = 0;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
};

// Handles: low 32 bits = slot index + 1 (never 0), high 32 bits = the slot's generation.
uint64_t make_handle(uint32_t index, uint32_t generation) {
    return (uint64_t(generation) << 32) | uint64_t(index + 1u);
}

bool split_handle(uint64_t handle, uint32_t* index, uint32_t* generation) {
    uint32_t low = uint32_t(handle & 0xffffffffu);
    if (low == 0) return false;
    *index = low - 1u;
    *generation = uint32_t(handle >> 32);
    return true;
}

bool range_ok(uint64_t offset, uint64_t size, uint64_t total) {
    return offset <= total && size <= total - offset;
}

void log_vk(const char* what, VkResult r) {
    std::fprintf(stderr, "brixel_vulkan: %s failed (VkResult %d)\n", what, int(r));
}

bx_result result_from_vk(VkResult r) {
    if (r == VK_ERROR_OUT_OF_HOST_MEMORY || r == VK_ERROR_OUT_OF_DEVICE_MEMORY) return BX_ERROR_OUT_OF_MEMORY;
    return BX_ERROR_BACKEND;
}

// One global barrier that orders a job after every earlier Brixel job (see brixel_vulkan.h).
void record_job_barrier(VkCommandBuffer cb) {
    VkMemoryBarrier barrier = {VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                            VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                             VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                         0, 1, &barrier, 0, nullptr, 0, nullptr);
}

void record_memory_barrier(VkCommandBuffer cb, VkPipelineStageFlags src_stages, VkAccessFlags src_access,
                           VkPipelineStageFlags dst_stages, VkAccessFlags dst_access) {
    VkMemoryBarrier barrier = {VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = src_access;
    barrier.dstAccessMask = dst_access;
    vkCmdPipelineBarrier(cb, src_stages, dst_stages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

}  // namespace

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

    std::vector<Resource> resources;
    std::vector<uint32_t> free_resources;
    std::vector<Pipeline> pipelines;
    std::vector<uint32_t> free_pipelines;
};

namespace {

Resource* find_resource(bxvk_backend* b, bx_resource handle) {
    uint32_t index, generation;
    if (!split_handle(handle, &index, &generation) || index >= b->resources.size()) return nullptr;
    Resource& r = b->resources[index];
    if (r.kind == ResourceKind::free || r.generation != generation) return nullptr;
    return &r;
}

Resource* find_buffer(bxvk_backend* b, bx_resource handle) {
    Resource* r = find_resource(b, handle);
    return r && r->kind == ResourceKind::buffer ? r : nullptr;
}

Resource* find_image(bxvk_backend* b, bx_resource handle) {
    Resource* r = find_resource(b, handle);
    return r && r->kind == ResourceKind::image ? r : nullptr;
}

Pipeline* find_pipeline(bxvk_backend* b, bx_pipeline handle) {
    uint32_t index, generation;
    if (!split_handle(handle, &index, &generation) || index >= b->pipelines.size()) return nullptr;
    Pipeline& p = b->pipelines[index];
    if (!p.live || p.generation != generation) return nullptr;
    return &p;
}

// Reserve a free resource slot; returns false when host memory runs out.
bool acquire_resource_slot(bxvk_backend* b, uint32_t* out_index) {
    try {
        if (b->free_resources.empty()) {
            b->free_resources.reserve(b->resources.size() + 1);  // so release never allocates
            b->resources.emplace_back();
            *out_index = uint32_t(b->resources.size() - 1);
        } else {
            *out_index = b->free_resources.back();
            b->free_resources.pop_back();
        }
    } catch (const std::bad_alloc&) {
        return false;
    }
    return true;
}

// Destroy what a resource owns and return its slot to the free list.
void release_resource(bxvk_backend* b, uint32_t index) {
    Resource& r = b->resources[index];
    VkDevice device = b->desc.device;
    if (r.view) vkDestroyImageView(device, r.view, nullptr);
    if (r.image) vkDestroyImage(device, r.image, nullptr);
    if (r.buffer && !r.imported) vkDestroyBuffer(device, r.buffer, nullptr);
    if (r.memory) vkFreeMemory(device, r.memory, nullptr);
    uint32_t generation = r.generation + 1u;
    r = Resource();
    r.generation = generation == 0 ? 1u : generation;
    b->free_resources.push_back(index);  // capacity reserved in acquire_resource_slot
}

bool acquire_pipeline_slot(bxvk_backend* b, uint32_t* out_index) {
    try {
        if (b->free_pipelines.empty()) {
            b->free_pipelines.reserve(b->pipelines.size() + 1);
            b->pipelines.emplace_back();
            *out_index = uint32_t(b->pipelines.size() - 1);
        } else {
            *out_index = b->free_pipelines.back();
            b->free_pipelines.pop_back();
        }
    } catch (const std::bad_alloc&) {
        return false;
    }
    return true;
}

void release_pipeline(bxvk_backend* b, uint32_t index) {
    Pipeline& p = b->pipelines[index];
    VkDevice device = b->desc.device;
    if (p.pipeline) vkDestroyPipeline(device, p.pipeline, nullptr);
    if (p.layout) vkDestroyPipelineLayout(device, p.layout, nullptr);
    if (p.set_layout) vkDestroyDescriptorSetLayout(device, p.set_layout, nullptr);
    uint32_t generation = p.generation + 1u;
    p = Pipeline();
    p.generation = generation == 0 ? 1u : generation;
    b->free_pipelines.push_back(index);
}

// Index of a memory type allowed by type_bits with all `required` flags, preferring `preferred` too;
// UINT32_MAX when none.
uint32_t find_memory_type(const bxvk_backend* b, uint32_t type_bits, VkMemoryPropertyFlags required,
                          VkMemoryPropertyFlags preferred) {
    const VkPhysicalDeviceMemoryProperties& mp = b->memory_properties;
    for (int pass = 0; pass < 2; ++pass) {
        VkMemoryPropertyFlags want = pass == 0 ? (required | preferred) : required;
        for (uint32_t i = 0; i < mp.memoryTypeCount; ++i) {
            if ((type_bits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) return i;
        }
    }
    return UINT32_MAX;
}

VkResult allocate_memory(const bxvk_backend* b, const VkMemoryRequirements& req, VkMemoryPropertyFlags required,
                         VkMemoryPropertyFlags preferred, VkDeviceMemory* out_memory, uint32_t* out_type) {
    if (req.size > b->max_memory_allocation_size) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
    uint32_t type = find_memory_type(b, req.memoryTypeBits, required, preferred);
    if (type == UINT32_MAX) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
    VkMemoryAllocateInfo info = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = type;
    if (out_type) *out_type = type;
    return vkAllocateMemory(b->desc.device, &info, nullptr, out_memory);
}

// One-time submits on the backend's own command buffer. begin_immediate returns the command buffer in the
// recording state (or VK_NULL_HANDLE); submit_immediate ends, submits and waits for the fence.
VkCommandBuffer begin_immediate(bxvk_backend* b) {
    VkCommandBufferBeginInfo begin = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VkResult r = vkBeginCommandBuffer(b->command_buffer, &begin);  // the pool allows implicit reset
    if (r != VK_SUCCESS) {
        log_vk("vkBeginCommandBuffer", r);
        return VK_NULL_HANDLE;
    }
    return b->command_buffer;
}

bx_result submit_immediate(bxvk_backend* b) {
    VkResult r = vkEndCommandBuffer(b->command_buffer);
    if (r != VK_SUCCESS) {
        log_vk("vkEndCommandBuffer", r);
        return result_from_vk(r);
    }
    VkSubmitInfo submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &b->command_buffer;
    r = vkQueueSubmit(b->desc.queue, 1, &submit, b->fence);
    if (r != VK_SUCCESS) {
        log_vk("vkQueueSubmit", r);
        return result_from_vk(r);
    }
    r = vkWaitForFences(b->desc.device, 1, &b->fence, VK_TRUE, UINT64_MAX);
    VkResult reset = vkResetFences(b->desc.device, 1, &b->fence);
    if (r != VK_SUCCESS || reset != VK_SUCCESS) {
        log_vk("vkWaitForFences/vkResetFences", r != VK_SUCCESS ? r : reset);
        return BX_ERROR_BACKEND;
    }
    return BX_OK;
}

bx_result wait_queue_idle(bxvk_backend* b) {
    VkResult r = vkQueueWaitIdle(b->desc.queue);
    if (r != VK_SUCCESS) {
        log_vk("vkQueueWaitIdle", r);
        return BX_ERROR_BACKEND;
    }
    return BX_OK;
}

void destroy_staging(bxvk_backend* b) {
    if (b->staging_mapped) vkUnmapMemory(b->desc.device, b->staging_memory);
    if (b->staging_buffer) vkDestroyBuffer(b->desc.device, b->staging_buffer, nullptr);
    if (b->staging_memory) vkFreeMemory(b->desc.device, b->staging_memory, nullptr);
    b->staging_mapped = nullptr;
    b->staging_buffer = VK_NULL_HANDLE;
    b->staging_memory = VK_NULL_HANDLE;
    b->staging_capacity = 0;
}

// Make the mapped staging buffer hold at least `size` bytes (size <= kStagingChunkBytes).
bx_result ensure_staging(bxvk_backend* b, uint64_t size) {
    if (b->staging_capacity >= size) return BX_OK;
    destroy_staging(b);
    uint64_t capacity = kStagingMinBytes;
    while (capacity < size) capacity *= 2;

    VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = capacity;
    info.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkResult r = vkCreateBuffer(b->desc.device, &info, nullptr, &b->staging_buffer);
    if (r == VK_SUCCESS) {
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(b->desc.device, b->staging_buffer, &req);
        uint32_t type = 0;
        r = allocate_memory(b, req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                            VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
                            &b->staging_memory, &type);
        if (r == VK_SUCCESS) {
            b->staging_coherent =
                (b->memory_properties.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
            r = vkBindBufferMemory(b->desc.device, b->staging_buffer, b->staging_memory, 0);
        }
        if (r == VK_SUCCESS) r = vkMapMemory(b->desc.device, b->staging_memory, 0, VK_WHOLE_SIZE, 0, &b->staging_mapped);
    }
    if (r != VK_SUCCESS) {
        log_vk("staging buffer creation", r);
        destroy_staging(b);
        return result_from_vk(r);
    }
    b->staging_capacity = capacity;
    return BX_OK;
}

VkResult staging_flush(bxvk_backend* b) {
    if (b->staging_coherent) return VK_SUCCESS;
    VkMappedMemoryRange range = {VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
    range.memory = b->staging_memory;
    range.size = VK_WHOLE_SIZE;
    return vkFlushMappedMemoryRanges(b->desc.device, 1, &range);
}

VkResult staging_invalidate(bxvk_backend* b) {
    if (b->staging_coherent) return VK_SUCCESS;
    VkMappedMemoryRange range = {VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
    range.memory = b->staging_memory;
    range.size = VK_WHOLE_SIZE;
    return vkInvalidateMappedMemoryRanges(b->desc.device, 1, &range);
}

// Barriers of the synchronous copies: before a copy out of (or into) a resource, wait for every earlier
// shader or transfer write; after a copy into the staging buffer, make it visible to the host.
void record_before_transfer(VkCommandBuffer cb) {
    record_memory_barrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
}

void record_transfer_to_host(VkCommandBuffer cb) {
    record_memory_barrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
}

// Layout transition of the whole image (one mip level, one layer).
void record_image_layout(VkCommandBuffer cb, VkImage image, VkImageLayout old_layout, VkImageLayout new_layout,
                         VkPipelineStageFlags src_stages, VkAccessFlags src_access, VkPipelineStageFlags dst_stages,
                         VkAccessFlags dst_access) {
    VkImageMemoryBarrier barrier = {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barrier.srcAccessMask = src_access;
    barrier.dstAccessMask = dst_access;
    barrier.oldLayout = old_layout;
    barrier.newLayout = new_layout;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image;
    barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cb, src_stages, dst_stages, 0, 0, nullptr, 0, nullptr, 1, &barrier);
}

// ---- Table entries ---------------------------------------------------------------------------------

bx_result get_caps(void* user, bx_backend_caps* out_caps) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !out_caps) return BX_ERROR_NULL_POINTER;
    const VkPhysicalDeviceLimits& limits = b->properties.limits;
    bx_backend_caps caps;
    std::memset(&caps, 0, sizeof(caps));
    caps.max_group_count = limits.maxComputeWorkGroupCount[0];
    for (int i = 1; i < 3; ++i) {
        if (limits.maxComputeWorkGroupCount[i] < caps.max_group_count) caps.max_group_count = limits.maxComputeWorkGroupCount[i];
    }
    caps.max_push_constant_bytes = limits.maxPushConstantsSize;
    caps.storage_buffer_offset_alignment = limits.minStorageBufferOffsetAlignment;
    caps.max_storage_buffer_bytes = limits.maxStorageBufferRange;
    caps.max_image_dimension_3d = limits.maxImageDimension3D;
    caps.subgroup_size_min = b->subgroup_size_min;
    caps.subgroup_size_max = b->subgroup_size_max;
    caps.timestamps = b->query_pool != VK_NULL_HANDLE ? 1u : 0u;
    std::snprintf(caps.device_name, sizeof(caps.device_name), "%s", b->properties.deviceName);
    *out_caps = caps;
    return BX_OK;
}

bx_result create_buffer(void* user, const bx_buffer_desc* desc, bx_resource* out_buffer) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !desc || !out_buffer) return BX_ERROR_NULL_POINTER;
    const uint32_t known_usage = BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT | BX_BUFFER_USAGE_READBACK;
    if (desc->size == 0 || desc->size % 4 != 0 || (desc->usage & ~known_usage) != 0) return BX_ERROR_INVALID_ARGUMENT;
    if (desc->size > b->max_memory_allocation_size) return BX_ERROR_OUT_OF_MEMORY;

    uint32_t index;
    if (!acquire_resource_slot(b, &index)) return BX_ERROR_OUT_OF_MEMORY;
    Resource& r = b->resources[index];
    VkDevice device = b->desc.device;

    VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = desc->size;
    info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    if (desc->usage & BX_BUFFER_USAGE_INDIRECT) info.usage |= VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkResult vr = vkCreateBuffer(device, &info, nullptr, &r.buffer);
    if (vr == VK_SUCCESS) {
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(device, r.buffer, &req);
        vr = allocate_memory(b, req, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &r.memory, nullptr);
    }
    if (vr == VK_SUCCESS) vr = vkBindBufferMemory(device, r.buffer, r.memory, 0);
    if (vr != VK_SUCCESS) {
        release_resource(b, index);
        return result_from_vk(vr);
    }
    r.kind = ResourceKind::buffer;
    r.usage = desc->usage;
    r.size = desc->size;
    try {
        if (desc->name) r.name = desc->name;
    } catch (const std::bad_alloc&) {
    }
    *out_buffer = make_handle(index, r.generation);
    return BX_OK;
}

bx_result create_image(void* user, const bx_image_desc* desc, bx_resource* out_image) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !desc || !out_image) return BX_ERROR_NULL_POINTER;
    const uint32_t max_dim = b->properties.limits.maxImageDimension3D;
    if (desc->width == 0 || desc->height == 0 || desc->depth == 0 || desc->width > max_dim ||
        desc->height > max_dim || desc->depth > max_dim) {
        return BX_ERROR_INVALID_ARGUMENT;
    }
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                    VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    VkImageFormatProperties format_props;
    VkResult vr = vkGetPhysicalDeviceImageFormatProperties(b->desc.physical_device, VK_FORMAT_R8_UNORM, VK_IMAGE_TYPE_3D,
                                                           VK_IMAGE_TILING_OPTIMAL, usage, 0, &format_props);
    if (vr != VK_SUCCESS) return BX_ERROR_UNSUPPORTED;
    if (desc->width > format_props.maxExtent.width || desc->height > format_props.maxExtent.height ||
        desc->depth > format_props.maxExtent.depth) {
        return BX_ERROR_INVALID_ARGUMENT;
    }

    uint32_t index;
    if (!acquire_resource_slot(b, &index)) return BX_ERROR_OUT_OF_MEMORY;
    Resource& r = b->resources[index];
    VkDevice device = b->desc.device;

    VkImageCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_3D;
    info.format = VK_FORMAT_R8_UNORM;
    info.extent = {desc->width, desc->height, desc->depth};
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    vr = vkCreateImage(device, &info, nullptr, &r.image);
    if (vr == VK_SUCCESS) {
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(device, r.image, &req);
        vr = allocate_memory(b, req, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &r.memory, nullptr);
    }
    if (vr == VK_SUCCESS) vr = vkBindImageMemory(device, r.image, r.memory, 0);
    if (vr == VK_SUCCESS) {
        VkImageViewCreateInfo view = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        view.image = r.image;
        view.viewType = VK_IMAGE_VIEW_TYPE_3D;
        view.format = VK_FORMAT_R8_UNORM;
        view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vr = vkCreateImageView(device, &view, nullptr, &r.view);
    }
    if (vr != VK_SUCCESS) {
        release_resource(b, index);
        return result_from_vk(vr);
    }

    // UNDEFINED -> GENERAL once; the image stays GENERAL for life.
    VkCommandBuffer cb = begin_immediate(b);
    if (!cb) {
        release_resource(b, index);
        return BX_ERROR_BACKEND;
    }
    record_image_layout(cb, r.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
                        0, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                            VK_ACCESS_TRANSFER_WRITE_BIT);
    bx_result res = submit_immediate(b);
    if (res != BX_OK) {
        release_resource(b, index);
        return res;
    }

    r.kind = ResourceKind::image;
    r.extent[0] = desc->width;
    r.extent[1] = desc->height;
    r.extent[2] = desc->depth;
    r.size = uint64_t(desc->width) * desc->height * desc->depth;
    try {
        if (desc->name) r.name = desc->name;
    } catch (const std::bad_alloc&) {
    }
    *out_image = make_handle(index, r.generation);
    return BX_OK;
}

void destroy_resource(void* user, bx_resource resource) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || resource == 0) return;
    if (!find_resource(b, resource)) {
        std::fprintf(stderr, "brixel_vulkan: destroy_resource: unknown handle 0x%llx ignored\n",
                     (unsigned long long)resource);
        return;
    }
    release_resource(b, uint32_t(resource & 0xffffffffu) - 1u);
}

bx_result create_pipeline(void* user, const bx_pipeline_desc* desc, bx_pipeline* out_pipeline) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !desc || !out_pipeline || !desc->spirv) return BX_ERROR_NULL_POINTER;
    if (desc->spirv_size == 0 || desc->spirv_size % 4 != 0 || desc->binding_count > BX_MAX_BINDINGS ||
        desc->binding_count > b->max_push_descriptors || desc->push_constant_bytes > BX_MAX_PUSH_CONSTANT_BYTES ||
        desc->push_constant_bytes > b->properties.limits.maxPushConstantsSize || desc->push_constant_bytes % 4 != 0) {
        return BX_ERROR_INVALID_ARGUMENT;
    }
    VkDescriptorSetLayoutBinding bindings[BX_MAX_BINDINGS];
    uint32_t per_type[3] = {0, 0, 0};  // storage buffers, storage images, sampled images
    for (uint32_t i = 0; i < desc->binding_count; ++i) {
        VkDescriptorType type;
        switch (desc->bindings[i]) {
        case BX_BINDING_STORAGE_BUFFER: type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER; break;
        case BX_BINDING_STORAGE_IMAGE: type = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE; break;
        case BX_BINDING_SAMPLED_IMAGE: type = VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE; break;
        default: return BX_ERROR_INVALID_ARGUMENT;
        }
        ++per_type[desc->bindings[i]];
        bindings[i] = {};
        bindings[i].binding = i;
        bindings[i].descriptorType = type;
        bindings[i].descriptorCount = 1;
        bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }

    const VkPhysicalDeviceLimits& limits = b->properties.limits;
    if (per_type[0] > limits.maxPerStageDescriptorStorageBuffers || per_type[0] > limits.maxDescriptorSetStorageBuffers ||
        per_type[1] > limits.maxPerStageDescriptorStorageImages || per_type[1] > limits.maxDescriptorSetStorageImages ||
        per_type[2] > limits.maxPerStageDescriptorSampledImages || per_type[2] > limits.maxDescriptorSetSampledImages ||
        desc->binding_count > limits.maxPerStageResources) {
        return BX_ERROR_UNSUPPORTED;
    }

    uint32_t index;
    if (!acquire_pipeline_slot(b, &index)) return BX_ERROR_OUT_OF_MEMORY;
    Pipeline& p = b->pipelines[index];
    VkDevice device = b->desc.device;

    VkDescriptorSetLayoutCreateInfo set_info = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
    set_info.bindingCount = desc->binding_count;
    set_info.pBindings = bindings;
    VkResult vr = vkCreateDescriptorSetLayout(device, &set_info, nullptr, &p.set_layout);
    if (vr == VK_SUCCESS) {
        VkPushConstantRange range = {VK_SHADER_STAGE_COMPUTE_BIT, 0, desc->push_constant_bytes};
        VkPipelineLayoutCreateInfo layout_info = {VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        layout_info.setLayoutCount = 1;
        layout_info.pSetLayouts = &p.set_layout;
        layout_info.pushConstantRangeCount = desc->push_constant_bytes ? 1u : 0u;
        layout_info.pPushConstantRanges = &range;
        vr = vkCreatePipelineLayout(device, &layout_info, nullptr, &p.layout);
    }
    VkShaderModule module = VK_NULL_HANDLE;
    if (vr == VK_SUCCESS) {
        VkShaderModuleCreateInfo module_info = {VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
        module_info.codeSize = desc->spirv_size;
        module_info.pCode = desc->spirv;
        vr = vkCreateShaderModule(device, &module_info, nullptr, &module);
    }
    if (vr == VK_SUCCESS) {
        VkComputePipelineCreateInfo info = {VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
        info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
        info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
        info.stage.module = module;
        info.stage.pName = "main";
        info.layout = p.layout;
        vr = vkCreateComputePipelines(device, b->pipeline_cache, 1, &info, nullptr, &p.pipeline);
    }
    if (module) vkDestroyShaderModule(device, module, nullptr);
    if (vr != VK_SUCCESS) {
        log_vk("create_pipeline", vr);
        release_pipeline(b, index);
        return result_from_vk(vr);
    }
    p.live = true;
    p.binding_count = desc->binding_count;
    for (uint32_t i = 0; i < desc->binding_count; ++i) p.bindings[i] = desc->bindings[i];
    p.push_constant_bytes = desc->push_constant_bytes;
    *out_pipeline = make_handle(index, p.generation);
    return BX_OK;
}

void destroy_pipeline(void* user, bx_pipeline pipeline) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || pipeline == 0) return;
    if (!find_pipeline(b, pipeline)) {
        std::fprintf(stderr, "brixel_vulkan: destroy_pipeline: unknown handle 0x%llx ignored\n",
                     (unsigned long long)pipeline);
        return;
    }
    release_pipeline(b, uint32_t(pipeline & 0xffffffffu) - 1u);
}

bx_result cmd_dispatch(void* user, void* command_list, const bx_dispatch_desc* desc) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !command_list || !desc) return BX_ERROR_NULL_POINTER;
    VkCommandBuffer cb = static_cast<VkCommandBuffer>(command_list);
    const VkPhysicalDeviceLimits& limits = b->properties.limits;

    // Validate everything before recording anything.
    const Pipeline* p = find_pipeline(b, desc->pipeline);
    if (!p || desc->binding_count != p->binding_count) return BX_ERROR_INVALID_ARGUMENT;
    if (p->push_constant_bytes && !desc->push_constants) return BX_ERROR_NULL_POINTER;

    VkDescriptorBufferInfo buffer_infos[BX_MAX_BINDINGS];
    VkDescriptorImageInfo image_infos[BX_MAX_BINDINGS];
    VkWriteDescriptorSet writes[BX_MAX_BINDINGS];
    for (uint32_t i = 0; i < p->binding_count; ++i) {
        const bx_binding& binding = desc->bindings[i];
        VkWriteDescriptorSet& w = writes[i];
        w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstBinding = i;
        w.descriptorCount = 1;
        if (p->bindings[i] == BX_BINDING_STORAGE_BUFFER) {
            const Resource* r = find_buffer(b, binding.resource);
            if (!r || binding.offset % limits.minStorageBufferOffsetAlignment != 0 || binding.offset >= r->size ||
                !range_ok(binding.offset, binding.size, r->size)) {
                return BX_ERROR_INVALID_ARGUMENT;
            }
            uint64_t range = binding.size ? binding.size : r->size - binding.offset;
            if (range > limits.maxStorageBufferRange) return BX_ERROR_INVALID_ARGUMENT;
            buffer_infos[i] = {r->buffer, binding.offset, binding.size ? binding.size : VK_WHOLE_SIZE};
            w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            w.pBufferInfo = &buffer_infos[i];
        } else {
            const Resource* r = find_image(b, binding.resource);
            if (!r) return BX_ERROR_INVALID_ARGUMENT;
            image_infos[i] = {VK_NULL_HANDLE, r->view, VK_IMAGE_LAYOUT_GENERAL};
            w.descriptorType = p->bindings[i] == BX_BINDING_STORAGE_IMAGE ? VK_DESCRIPTOR_TYPE_STORAGE_IMAGE
                                                                           : VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE;
            w.pImageInfo = &image_infos[i];
        }
    }

    const Resource* indirect = nullptr;
    if (desc->indirect_buffer) {
        indirect = find_buffer(b, desc->indirect_buffer);
        if (!indirect || (!indirect->imported && !(indirect->usage & BX_BUFFER_USAGE_INDIRECT)) ||
            desc->indirect_offset % 4 != 0 || !range_ok(desc->indirect_offset, 12, indirect->size)) {
            return BX_ERROR_INVALID_ARGUMENT;
        }
    } else {
        for (int i = 0; i < 3; ++i) {
            if (desc->groups[i] > limits.maxComputeWorkGroupCount[i]) return BX_ERROR_INVALID_ARGUMENT;
        }
    }

    record_job_barrier(cb);
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p->pipeline);
    if (p->binding_count) {
        b->cmd_push_descriptor_set(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p->layout, 0, p->binding_count, writes);
    }
    if (p->push_constant_bytes) {
        vkCmdPushConstants(cb, p->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, p->push_constant_bytes, desc->push_constants);
    }
    if (indirect) {
        vkCmdDispatchIndirect(cb, indirect->buffer, desc->indirect_offset);
    } else {
        vkCmdDispatch(cb, desc->groups[0], desc->groups[1], desc->groups[2]);
    }
    return BX_OK;
}

bx_result cmd_copy_buffer(void* user, void* command_list, bx_resource src, uint64_t src_offset, bx_resource dst,
                          uint64_t dst_offset, uint64_t size) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !command_list) return BX_ERROR_NULL_POINTER;
    const Resource* s = find_buffer(b, src);
    const Resource* d = find_buffer(b, dst);
    if (!s || !d || src_offset % 4 || dst_offset % 4 || size % 4 || !range_ok(src_offset, size, s->size) ||
        !range_ok(dst_offset, size, d->size)) {
        return BX_ERROR_INVALID_ARGUMENT;
    }
    if (s->buffer == d->buffer && src_offset < dst_offset + size && dst_offset < src_offset + size) {
        return BX_ERROR_INVALID_ARGUMENT;  // overlapping regions of one buffer
    }
    if (size == 0) return BX_OK;
    VkCommandBuffer cb = static_cast<VkCommandBuffer>(command_list);
    record_job_barrier(cb);
    VkBufferCopy region = {src_offset, dst_offset, size};
    vkCmdCopyBuffer(cb, s->buffer, d->buffer, 1, &region);
    return BX_OK;
}

bx_result cmd_fill_buffer(void* user, void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                          uint32_t value) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !command_list) return BX_ERROR_NULL_POINTER;
    const Resource* d = find_buffer(b, dst);
    if (!d || offset % 4 || size % 4 || !range_ok(offset, size, d->size)) return BX_ERROR_INVALID_ARGUMENT;
    if (size == 0) return BX_OK;
    VkCommandBuffer cb = static_cast<VkCommandBuffer>(command_list);
    record_job_barrier(cb);
    vkCmdFillBuffer(cb, d->buffer, offset, size, value);
    return BX_OK;
}

bx_result cmd_update_buffer(void* user, void* command_list, bx_resource dst, uint64_t offset, uint64_t size,
                            const void* data) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !command_list || (size && !data)) return BX_ERROR_NULL_POINTER;
    const Resource* d = find_buffer(b, dst);
    if (!d || offset % 4 || size % 4 || !range_ok(offset, size, d->size)) return BX_ERROR_INVALID_ARGUMENT;
    if (size == 0) return BX_OK;
    VkCommandBuffer cb = static_cast<VkCommandBuffer>(command_list);
    record_job_barrier(cb);  // the chunks of one update touch disjoint bytes: one barrier suffices
    const unsigned char* bytes = static_cast<const unsigned char*>(data);
    for (uint64_t done = 0; done < size;) {
        uint64_t chunk = size - done < kUpdateChunkBytes ? size - done : kUpdateChunkBytes;
        vkCmdUpdateBuffer(cb, d->buffer, offset + done, chunk, bytes + done);
        done += chunk;
    }
    return BX_OK;
}

bx_result cmd_timestamp(void* user, void* command_list, uint32_t query) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !command_list) return BX_ERROR_NULL_POINTER;
    if (!b->query_pool) return BX_ERROR_UNSUPPORTED;
    if (query >= kQueryCount) return BX_ERROR_INVALID_ARGUMENT;
    VkCommandBuffer cb = static_cast<VkCommandBuffer>(command_list);
    // Reset the one slot right before writing it: query commands on one query execute in submission order,
    // so any slot may be written any number of times, in any order, in any command list.
    vkCmdResetQueryPool(cb, b->query_pool, query, 1);
    vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, b->query_pool, query);
    return BX_OK;
}

bx_result read_buffer(void* user, bx_resource buffer, uint64_t offset, uint64_t size, void* dst) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || (size && !dst)) return BX_ERROR_NULL_POINTER;
    const Resource* r = find_buffer(b, buffer);
    if (!r || !range_ok(offset, size, r->size)) return BX_ERROR_INVALID_ARGUMENT;
    if (size == 0) return BX_OK;
    bx_result res = wait_queue_idle(b);
    if (res != BX_OK) return res;
    unsigned char* out = static_cast<unsigned char*>(dst);
    for (uint64_t done = 0; done < size;) {
        uint64_t chunk = size - done < kStagingChunkBytes ? size - done : kStagingChunkBytes;
        if ((res = ensure_staging(b, chunk)) != BX_OK) return res;
        VkCommandBuffer cb = begin_immediate(b);
        if (!cb) return BX_ERROR_BACKEND;
        record_before_transfer(cb);
        VkBufferCopy region = {offset + done, 0, chunk};
        vkCmdCopyBuffer(cb, r->buffer, b->staging_buffer, 1, &region);
        record_transfer_to_host(cb);
        if ((res = submit_immediate(b)) != BX_OK) return res;
        if (staging_invalidate(b) != VK_SUCCESS) return BX_ERROR_BACKEND;
        std::memcpy(out + done, b->staging_mapped, size_t(chunk));
        done += chunk;
    }
    return BX_OK;
}

bx_result read_image(void* user, bx_resource image, void* dst) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !dst) return BX_ERROR_NULL_POINTER;
    const Resource* r = find_image(b, image);
    if (!r) return BX_ERROR_INVALID_ARGUMENT;
    bx_result res = wait_queue_idle(b);
    if (res != BX_OK) return res;
    const uint64_t slice_bytes = uint64_t(r->extent[0]) * r->extent[1];
    uint32_t slices_per_chunk = uint32_t(kStagingChunkBytes / slice_bytes);
    if (slices_per_chunk == 0) slices_per_chunk = 1;  // one slice is at most maxImageDimension3D^2 bytes
    unsigned char* out = static_cast<unsigned char*>(dst);
    for (uint32_t z = 0; z < r->extent[2];) {
        uint32_t slices = r->extent[2] - z < slices_per_chunk ? r->extent[2] - z : slices_per_chunk;
        uint64_t chunk = slice_bytes * slices;
        if ((res = ensure_staging(b, chunk)) != BX_OK) return res;
        VkCommandBuffer cb = begin_immediate(b);
        if (!cb) return BX_ERROR_BACKEND;
        // GENERAL -> TRANSFER_SRC_OPTIMAL for the copy and back: between calls the image is always GENERAL.
        record_image_layout(cb, r->image, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                            VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                            VK_ACCESS_TRANSFER_READ_BIT);
        VkBufferImageCopy region = {};
        region.bufferOffset = 0;
        region.bufferRowLength = 0;   // tightly packed: x fastest, then y, then z
        region.bufferImageHeight = 0;
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageOffset = {0, 0, int32_t(z)};
        region.imageExtent = {r->extent[0], r->extent[1], slices};
        vkCmdCopyImageToBuffer(cb, r->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, b->staging_buffer, 1, &region);
        record_image_layout(cb, r->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL,
                            VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                            VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                                VK_ACCESS_TRANSFER_WRITE_BIT);
        record_transfer_to_host(cb);
        if ((res = submit_immediate(b)) != BX_OK) return res;
        if (staging_invalidate(b) != VK_SUCCESS) return BX_ERROR_BACKEND;
        std::memcpy(out + slice_bytes * z, b->staging_mapped, size_t(chunk));
        z += slices;
    }
    return BX_OK;
}

bx_result read_timestamps(void* user, uint32_t first, uint32_t count, uint64_t* out_ns) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || (count && !out_ns)) return BX_ERROR_NULL_POINTER;
    if (!b->query_pool) return BX_ERROR_UNSUPPORTED;
    if (first >= kQueryCount || count > kQueryCount - first) return BX_ERROR_INVALID_ARGUMENT;
    if (count == 0) return BX_OK;
    bx_result res = wait_queue_idle(b);
    if (res != BX_OK) return res;
    uint64_t ticks[kQueryCount];
    VkResult vr = vkGetQueryPoolResults(b->desc.device, b->query_pool, first, count, sizeof(uint64_t) * count, ticks,
                                        sizeof(uint64_t), VK_QUERY_RESULT_64_BIT);
    if (vr == VK_NOT_READY) return BX_ERROR_INVALID_ARGUMENT;  // a slot was never written (or not submitted)
    if (vr != VK_SUCCESS) {
        log_vk("vkGetQueryPoolResults", vr);
        return BX_ERROR_BACKEND;
    }
    const uint64_t mask = b->timestamp_valid_bits >= 64 ? ~0ull : (1ull << b->timestamp_valid_bits) - 1ull;
    const double period = double(b->properties.limits.timestampPeriod);
    for (uint32_t i = 0; i < count; ++i) out_ns[i] = uint64_t(double(ticks[i] & mask) * period);
    return BX_OK;
}

bool device_has_extension(VkPhysicalDevice physical_device, const char* name) {
    uint32_t count = 0;
    if (vkEnumerateDeviceExtensionProperties(physical_device, nullptr, &count, nullptr) != VK_SUCCESS) return false;
    std::vector<VkExtensionProperties> extensions(count);
    if (vkEnumerateDeviceExtensionProperties(physical_device, nullptr, &count, extensions.data()) != VK_SUCCESS) {
        return false;
    }
    for (const VkExtensionProperties& e : extensions) {
        if (std::strcmp(e.extensionName, name) == 0) return true;
    }
    return false;
}

// Destroy the backend-level objects (not resources or pipelines).
void destroy_device_objects(bxvk_backend* b) {
    VkDevice device = b->desc.device;
    destroy_staging(b);
    if (b->query_pool) vkDestroyQueryPool(device, b->query_pool, nullptr);
    if (b->fence) vkDestroyFence(device, b->fence, nullptr);
    if (b->command_pool) vkDestroyCommandPool(device, b->command_pool, nullptr);
    if (b->pipeline_cache) vkDestroyPipelineCache(device, b->pipeline_cache, nullptr);
}

}  // namespace

// ---- Public functions ------------------------------------------------------------------------------

const char* const* bxvk_required_device_extensions(uint32_t* count) {
    static const char* const extensions[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    if (count) *count = uint32_t(sizeof(extensions) / sizeof(extensions[0]));
    return extensions;
}

bx_result bxvk_create(const bxvk_desc* desc, bxvk_backend** out) {
    if (!desc || !out || !desc->instance || !desc->physical_device || !desc->device || !desc->queue) {
        return BX_ERROR_NULL_POINTER;
    }
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(desc->physical_device, &props);
    if (props.apiVersion < VK_API_VERSION_1_1) {
        std::fprintf(stderr, "brixel_vulkan: %s supports Vulkan %u.%u; Vulkan 1.1 is required\n", props.deviceName,
                     VK_API_VERSION_MAJOR(props.apiVersion), VK_API_VERSION_MINOR(props.apiVersion));
        return BX_ERROR_UNSUPPORTED;
    }
    uint32_t family_count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(desc->physical_device, &family_count, nullptr);
    std::vector<VkQueueFamilyProperties> families;
    try {
        families.resize(family_count);
    } catch (const std::bad_alloc&) {
        return BX_ERROR_OUT_OF_MEMORY;
    }
    vkGetPhysicalDeviceQueueFamilyProperties(desc->physical_device, &family_count, families.data());
    if (desc->queue_family >= family_count || !(families[desc->queue_family].queueFlags & VK_QUEUE_COMPUTE_BIT)) {
        std::fprintf(stderr, "brixel_vulkan: queue family %u does not exist or lacks VK_QUEUE_COMPUTE_BIT\n",
                     desc->queue_family);
        return BX_ERROR_UNSUPPORTED;
    }
    PFN_vkCmdPushDescriptorSetKHR push_descriptor_set = nullptr;
    if (device_has_extension(desc->physical_device, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME)) {
        push_descriptor_set = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(
            vkGetDeviceProcAddr(desc->device, "vkCmdPushDescriptorSetKHR"));
    }
    if (!push_descriptor_set) {
        std::fprintf(stderr, "brixel_vulkan: the device was not created with %s\n", VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
        return BX_ERROR_UNSUPPORTED;
    }
    VkFormatProperties format_props;
    vkGetPhysicalDeviceFormatProperties(desc->physical_device, VK_FORMAT_R8_UNORM, &format_props);
    const VkFormatFeatureFlags needed = VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
    if ((format_props.optimalTilingFeatures & needed) != needed) {
        std::fprintf(stderr, "brixel_vulkan: R8_UNORM images lack STORAGE_IMAGE or SAMPLED_IMAGE support\n");
        return BX_ERROR_UNSUPPORTED;
    }

    bxvk_backend* b = new (std::nothrow) bxvk_backend();
    if (!b) return BX_ERROR_OUT_OF_MEMORY;
    b->desc = *desc;
    b->cmd_push_descriptor_set = push_descriptor_set;
    b->timestamp_valid_bits = families[desc->queue_family].timestampValidBits;
    vkGetPhysicalDeviceMemoryProperties(desc->physical_device, &b->memory_properties);

    VkPhysicalDeviceSubgroupSizeControlPropertiesEXT size_control = {
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_PROPERTIES_EXT};
    VkPhysicalDeviceMaintenance3Properties maintenance3 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDevicePushDescriptorPropertiesKHR push_props = {
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PUSH_DESCRIPTOR_PROPERTIES_KHR};
    VkPhysicalDeviceSubgroupProperties subgroup = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
    VkPhysicalDeviceProperties2 props2 = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    props2.pNext = &subgroup;
    subgroup.pNext = &push_props;
    push_props.pNext = &maintenance3;
    const bool has_size_control = device_has_extension(desc->physical_device, VK_EXT_SUBGROUP_SIZE_CONTROL_EXTENSION_NAME);
    if (has_size_control) maintenance3.pNext = &size_control;
    vkGetPhysicalDeviceProperties2(desc->physical_device, &props2);
    b->properties = props2.properties;
    b->max_push_descriptors = push_props.maxPushDescriptors;
    b->max_memory_allocation_size = maintenance3.maxMemoryAllocationSize;
    b->subgroup_size_min = has_size_control ? size_control.minSubgroupSize : subgroup.subgroupSize;
    b->subgroup_size_max = has_size_control ? size_control.maxSubgroupSize : subgroup.subgroupSize;

    VkDevice device = desc->device;
    VkPipelineCacheCreateInfo cache_info = {VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    VkResult vr = vkCreatePipelineCache(device, &cache_info, nullptr, &b->pipeline_cache);
    if (vr == VK_SUCCESS) {
        VkCommandPoolCreateInfo pool_info = {VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pool_info.queueFamilyIndex = desc->queue_family;
        vr = vkCreateCommandPool(device, &pool_info, nullptr, &b->command_pool);
    }
    if (vr == VK_SUCCESS) {
        VkCommandBufferAllocateInfo alloc = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        alloc.commandPool = b->command_pool;
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = 1;
        vr = vkAllocateCommandBuffers(device, &alloc, &b->command_buffer);
    }
    if (vr == VK_SUCCESS) {
        VkFenceCreateInfo fence_info = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        vr = vkCreateFence(device, &fence_info, nullptr, &b->fence);
    }
    if (vr == VK_SUCCESS && b->timestamp_valid_bits != 0) {
        VkQueryPoolCreateInfo query_info = {VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        query_info.queryType = VK_QUERY_TYPE_TIMESTAMP;
        query_info.queryCount = kQueryCount;
        vr = vkCreateQueryPool(device, &query_info, nullptr, &b->query_pool);
        if (vr == VK_SUCCESS) {
            // Reset every slot once so that reading a slot that was never written is well defined (VK_NOT_READY).
            VkCommandBuffer cb = begin_immediate(b);
            if (!cb) {
                vr = VK_ERROR_UNKNOWN;
            } else {
                vkCmdResetQueryPool(cb, b->query_pool, 0, kQueryCount);
                if (submit_immediate(b) != BX_OK) vr = VK_ERROR_UNKNOWN;
            }
        }
    }
    if (vr != VK_SUCCESS) {
        log_vk("bxvk_create", vr);
        destroy_device_objects(b);
        delete b;
        return result_from_vk(vr);
    }

    bx_backend& t = b->table;
    t.version = BX_BACKEND_VERSION;
    t.user = b;
    t.get_caps = get_caps;
    t.create_buffer = create_buffer;
    t.create_image = create_image;
    t.destroy_resource = destroy_resource;
    t.create_pipeline = create_pipeline;
    t.destroy_pipeline = destroy_pipeline;
    t.cmd_dispatch = cmd_dispatch;
    t.cmd_copy_buffer = cmd_copy_buffer;
    t.cmd_fill_buffer = cmd_fill_buffer;
    t.cmd_update_buffer = cmd_update_buffer;
    t.cmd_timestamp = b->query_pool ? cmd_timestamp : nullptr;
    t.read_buffer = read_buffer;
    t.read_image = read_image;
    t.read_timestamps = b->query_pool ? read_timestamps : nullptr;
    *out = b;
    return BX_OK;
}

void bxvk_destroy(bxvk_backend* backend) {
    if (!backend) return;
    bxvk_backend* b = backend;
    vkQueueWaitIdle(b->desc.queue);
    uint32_t leaked_resources = 0, leaked_pipelines = 0;
    for (uint32_t i = 0; i < b->resources.size(); ++i) {
        if (b->resources[i].kind == ResourceKind::free) continue;
        ++leaked_resources;
        release_resource(b, i);
    }
    for (uint32_t i = 0; i < b->pipelines.size(); ++i) {
        if (!b->pipelines[i].live) continue;
        ++leaked_pipelines;
        release_pipeline(b, i);
    }
    if (leaked_resources || leaked_pipelines) {
        std::fprintf(stderr, "brixel_vulkan: bxvk_destroy: %u resource(s) and %u pipeline(s) were not destroyed; "
                     "freed now\n", leaked_resources, leaked_pipelines);
    }
    destroy_device_objects(b);
    delete b;
}

const bx_backend* bxvk_table(bxvk_backend* backend) {
    return backend ? &backend->table : nullptr;
}

bx_resource bxvk_import_buffer(bxvk_backend* backend, VkBuffer buffer, VkDeviceSize size) {
    if (!backend || buffer == VK_NULL_HANDLE || size == 0) return 0;
    uint32_t index;
    if (!acquire_resource_slot(backend, &index)) return 0;
    Resource& r = backend->resources[index];
    r.kind = ResourceKind::buffer;
    r.imported = true;
    r.buffer = buffer;
    r.size = size;
    r.usage = BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT | BX_BUFFER_USAGE_READBACK;  // not checkable
    return make_handle(index, r.generation);
}

VkBuffer bxvk_buffer(bxvk_backend* backend, bx_resource buffer) {
    if (!backend) return VK_NULL_HANDLE;
    const Resource* r = find_buffer(backend, buffer);
    return r ? r->buffer : VK_NULL_HANDLE;
}

VkImageView bxvk_image_view(bxvk_backend* backend, bx_resource image) {
    if (!backend) return VK_NULL_HANDLE;
    const Resource* r = find_image(backend, image);
    return r ? r->view : VK_NULL_HANDLE;
}

bx_result bxvk_upload(bxvk_backend* backend, bx_resource buffer, uint64_t offset, const void* data, uint64_t size) {
    bxvk_backend* b = backend;
    if (!b || !data) return BX_ERROR_NULL_POINTER;
    const Resource* r = find_buffer(b, buffer);
    if (!r || size == 0 || offset % 4 || size % 4 || !range_ok(offset, size, r->size)) return BX_ERROR_INVALID_ARGUMENT;
    bx_result res = wait_queue_idle(b);
    if (res != BX_OK) return res;
    const unsigned char* in = static_cast<const unsigned char*>(data);
    for (uint64_t done = 0; done < size;) {
        uint64_t chunk = size - done < kStagingChunkBytes ? size - done : kStagingChunkBytes;
        if ((res = ensure_staging(b, chunk)) != BX_OK) return res;
        std::memcpy(b->staging_mapped, in + done, size_t(chunk));
        if (staging_flush(b) != VK_SUCCESS) return BX_ERROR_BACKEND;  // vkQueueSubmit makes host writes visible
        VkCommandBuffer cb = begin_immediate(b);
        if (!cb) return BX_ERROR_BACKEND;
        record_before_transfer(cb);
        VkBufferCopy region = {0, offset + done, chunk};
        vkCmdCopyBuffer(cb, b->staging_buffer, r->buffer, 1, &region);
        // The caller may read the buffer anywhere next (its own shaders, Brixel jobs, indirect arguments).
        record_memory_barrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                              VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT);
        if ((res = submit_immediate(b)) != BX_OK) return res;
        done += chunk;
    }
    return BX_OK;
}
