// bxvk_resources.cpp - the Vulkan backend's resources (bxvk_internal.h): resource slots and their
// handles, device memory, the table's create_buffer / create_image / destroy_resource / get_buffer_size /
// import_buffer / map_buffer, and the public bxvk_import_buffer, bxvk_buffer and bxvk_image_view.
#include <cstdio>
#include <new>

#include "bxvk_internal.h"

namespace bxvk_detail {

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
    if (r.mapped) vkUnmapMemory(device, r.memory);
    if (r.memory) vkFreeMemory(device, r.memory, nullptr);
    uint32_t generation = r.generation + 1u;
    r = Resource();
    r.generation = generation == 0 ? 1u : generation;
    b->free_resources.push_back(index);  // capacity reserved in acquire_resource_slot
}

namespace {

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

}  // namespace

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

bx_result create_buffer(void* user, const bx_buffer_desc* desc, bx_resource* out_buffer) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !desc || !out_buffer) return BX_ERROR_NULL_POINTER;
    const uint32_t known_usage = BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT | BX_BUFFER_USAGE_READBACK;
    const bool host_read = desc->usage == BX_BUFFER_USAGE_HOST_READ;
    if (desc->size == 0 || desc->size % 4 != 0 || (!host_read && (desc->usage & ~known_usage) != 0))
        return BX_ERROR_INVALID_ARGUMENT;
    if (desc->size > b->max_memory_allocation_size) return BX_ERROR_OUT_OF_MEMORY;

    uint32_t index;
    if (!acquire_resource_slot(b, &index)) return BX_ERROR_OUT_OF_MEMORY;
    Resource& r = b->resources[index];
    VkDevice device = b->desc.device;

    VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = desc->size;
    info.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    // UNIFORM_BUFFER too, so that any bindable buffer can be bound as a constant buffer
    // (BX_BINDING_CONSTANT_BUFFER); a host-read buffer is never bound.
    if (!host_read) info.usage |= VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT;
    if (desc->usage & BX_BUFFER_USAGE_INDIRECT) info.usage |= VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkResult vr = vkCreateBuffer(device, &info, nullptr, &r.buffer);
    if (vr == VK_SUCCESS) {
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(device, r.buffer, &req);
        // Host-read buffers: coherent host memory (cached when there is such), so the host reads what a
        // finished command list copied there without a flush or an invalidate.
        if (host_read)
            vr = allocate_memory(b, req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                 VK_MEMORY_PROPERTY_HOST_CACHED_BIT, &r.memory, nullptr);
        else
            vr = allocate_memory(b, req, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &r.memory, nullptr);
    }
    if (vr == VK_SUCCESS) vr = vkBindBufferMemory(device, r.buffer, r.memory, 0);
    if (vr == VK_SUCCESS && host_read) vr = vkMapMemory(device, r.memory, 0, VK_WHOLE_SIZE, 0, &r.mapped);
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
        bxvk_log(b->desc, "brixel_vulkan: destroy_resource: unknown handle 0x%llx ignored",
                     (unsigned long long)resource);
        return;
    }
    release_resource(b, uint32_t(resource & 0xffffffffu) - 1u);
}

bx_result get_buffer_size(void* user, bx_resource buffer, uint64_t* out_bytes) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !out_bytes) return BX_ERROR_NULL_POINTER;
    const Resource* r = find_buffer(b, buffer);
    if (!r) return BX_ERROR_INVALID_ARGUMENT;
    *out_bytes = r->size;
    return BX_OK;
}

bx_result import_buffer(void* user, const bx_buffer_import_desc* desc, bx_resource* out_buffer) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !desc || !out_buffer) return BX_ERROR_NULL_POINTER;
    if (desc->native == 0 || desc->size == 0 ||
        (desc->usage & ~(uint32_t)(BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT)) != 0)
        return BX_ERROR_INVALID_ARGUMENT;
    uint32_t index;
    if (!acquire_resource_slot(b, &index)) return BX_ERROR_OUT_OF_MEMORY;
    Resource& r = b->resources[index];
    r.kind = ResourceKind::buffer;
    r.imported = true;
    r.buffer = reinterpret_cast<VkBuffer>(desc->native);
    r.size = desc->size;
    r.usage = desc->usage;
    try {
        if (desc->name) r.name = desc->name;
    } catch (const std::bad_alloc&) {
    }
    *out_buffer = make_handle(index, r.generation);
    return BX_OK;
}

bx_result map_buffer(void* user, bx_resource buffer, const void** out_data) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !out_data) return BX_ERROR_NULL_POINTER;
    const Resource* r = find_buffer(b, buffer);
    if (!r || !r->mapped) return BX_ERROR_INVALID_ARGUMENT;
    *out_data = r->mapped;
    return BX_OK;
}

}  // namespace bxvk_detail

using namespace bxvk_detail;

bx_resource bxvk_import_buffer(bxvk_backend* backend, VkBuffer buffer, VkDeviceSize size) {
    bx_buffer_import_desc desc = {reinterpret_cast<uint64_t>(buffer), size,
                                  BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_INDIRECT, nullptr};
    bx_resource handle = 0;
    return import_buffer(backend, &desc, &handle) == BX_OK ? handle : 0;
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
