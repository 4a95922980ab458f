// brixel_vulkan.cpp - implements the Vulkan backend of Brixel: the bx_backend table of
// brixel_backend.h on a caller-owned VkDevice (see brixel_vulkan.h for the contract).
//
// This file: the device checks and caps, bxvk_create (the backend's own objects and the table) and
// bxvk_destroy. The table's entries live in the files listed in bxvk_internal.h.
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <new>
#include <vector>

#include "bxvk_internal.h"

namespace bxvk_detail {

void bxvk_log(const bxvk_desc& desc, const char* fmt, ...) {
    char line[512];
    std::va_list args;
    va_start(args, fmt);
    std::vsnprintf(line, sizeof line, fmt, args);
    va_end(args);
    if (desc.log) {
        desc.log(desc.log_user, line);
    } else {
        std::fprintf(stderr, "%s\n", line);
    }
}

void log_vk(const bxvk_desc& desc, const char* what, VkResult r) {
    bxvk_log(desc, "brixel_vulkan: %s failed (VkResult %d)", what, int(r));
}

bx_result result_from_vk(VkResult r) {
    if (r == VK_ERROR_OUT_OF_HOST_MEMORY || r == VK_ERROR_OUT_OF_DEVICE_MEMORY) return BX_ERROR_OUT_OF_MEMORY;
    return BX_ERROR_BACKEND;
}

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

}  // namespace bxvk_detail

using namespace bxvk_detail;

namespace {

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
    destroy_descriptor_pools(b);
    if (b->query_pool) vkDestroyQueryPool(device, b->query_pool, nullptr);
    if (b->fence) vkDestroyFence(device, b->fence, nullptr);
    if (b->command_pool) vkDestroyCommandPool(device, b->command_pool, nullptr);
    if (b->pipeline_cache) vkDestroyPipelineCache(device, b->pipeline_cache, nullptr);
}

}  // namespace

// ---- Public functions ------------------------------------------------------------------------------

const char* const* bxvk_required_device_extensions(uint32_t* count) {
    return bxvk_required_device_extensions_for(BXVK_DESCRIPTORS_PUSH, count);
}

const char* const* bxvk_required_device_extensions_for(bxvk_descriptors mode, uint32_t* count) {
    static const char* const extensions[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    if (count) *count = mode == BXVK_DESCRIPTORS_PUSH ? uint32_t(sizeof(extensions) / sizeof(extensions[0])) : 0u;
    return extensions;
}

bx_result bxvk_create(const bxvk_desc* desc, bxvk_backend** out) {
    if (!desc || !out || !desc->instance || !desc->physical_device || !desc->device || !desc->queue) {
        return BX_ERROR_NULL_POINTER;
    }
    if (desc->descriptors != BXVK_DESCRIPTORS_PUSH && desc->descriptors != BXVK_DESCRIPTORS_SETS) {
        bxvk_log(*desc, "brixel_vulkan: unknown descriptor mode %d", int(desc->descriptors));
        return BX_ERROR_INVALID_ARGUMENT;
    }
    const bool push = desc->descriptors == BXVK_DESCRIPTORS_PUSH;
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(desc->physical_device, &props);
    if (props.apiVersion < VK_API_VERSION_1_1) {
        bxvk_log(*desc, "brixel_vulkan: %s supports Vulkan %u.%u; Vulkan 1.1 is required", props.deviceName,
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
        bxvk_log(*desc, "brixel_vulkan: queue family %u does not exist or lacks VK_QUEUE_COMPUTE_BIT",
                     desc->queue_family);
        return BX_ERROR_UNSUPPORTED;
    }
    // SETS mode needs no extension (the device may lack VK_KHR_push_descriptor or not have it enabled).
    PFN_vkCmdPushDescriptorSetKHR push_descriptor_set = nullptr;
    if (push && device_has_extension(desc->physical_device, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME)) {
        push_descriptor_set = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(
            vkGetDeviceProcAddr(desc->device, "vkCmdPushDescriptorSetKHR"));
    }
    if (push && !push_descriptor_set) {
        bxvk_log(*desc, "brixel_vulkan: the device was not created with %s", VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
        return BX_ERROR_UNSUPPORTED;
    }
    VkFormatProperties format_props;
    vkGetPhysicalDeviceFormatProperties(desc->physical_device, VK_FORMAT_R8_UNORM, &format_props);
    const VkFormatFeatureFlags needed = VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
    if ((format_props.optimalTilingFeatures & needed) != needed) {
        bxvk_log(*desc, "brixel_vulkan: R8_UNORM images lack STORAGE_IMAGE or SAMPLED_IMAGE support");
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
    subgroup.pNext = &maintenance3;
    if (push) {  // the structure may only be chained when the device supports the extension
        subgroup.pNext = &push_props;
        push_props.pNext = &maintenance3;
    }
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
        log_vk(b->desc, "bxvk_create", vr);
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
    t.get_buffer_size = get_buffer_size;
    t.import_buffer = import_buffer;
    t.map_buffer = map_buffer;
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
        bxvk_log(b->desc, "brixel_vulkan: bxvk_destroy: %u resource(s) and %u pipeline(s) were not destroyed; "
                     "freed now", leaked_resources, leaked_pipelines);
    }
    destroy_device_objects(b);
    delete b;
}

const bx_backend* bxvk_table(bxvk_backend* backend) {
    return backend ? &backend->table : nullptr;
}
