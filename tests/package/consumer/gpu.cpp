// gpu.cpp - implements gpu.h: the consumer's instance, device, queue, command pool, fence and buffers.
#include "gpu.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

// Counts every message it is given (the messenger asks for warnings and errors of every type) and prints
// it; the program fails when the count is not 0 at the end.
VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                VkDebugUtilsMessageTypeFlagsEXT, const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                void* user)
{
    static_cast<std::atomic<unsigned>*>(user)->fetch_add(1);
    std::fprintf(stderr, "[vulkan %s] %s\n", (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning",
                 data && data->pMessage ? data->pMessage : "");
    return VK_FALSE;
}

bool has_layer(const char* name)
{
    uint32_t count = 0;
    if (vkEnumerateInstanceLayerProperties(&count, nullptr) != VK_SUCCESS) return false;
    std::vector<VkLayerProperties> layers(count);
    if (vkEnumerateInstanceLayerProperties(&count, layers.data()) != VK_SUCCESS) return false;
    for (const VkLayerProperties& l : layers) {
        if (std::strcmp(l.layerName, name) == 0) return true;
    }
    return false;
}

bool has_instance_extension(const char* layer, const char* name)
{
    uint32_t count = 0;
    if (vkEnumerateInstanceExtensionProperties(layer, &count, nullptr) != VK_SUCCESS) return false;
    std::vector<VkExtensionProperties> list(count);
    if (vkEnumerateInstanceExtensionProperties(layer, &count, list.data()) != VK_SUCCESS) return false;
    for (const VkExtensionProperties& e : list) {
        if (std::strcmp(e.extensionName, name) == 0) return true;
    }
    return false;
}

bool has_device_extension(VkPhysicalDevice pd, const char* name)
{
    uint32_t count = 0;
    if (vkEnumerateDeviceExtensionProperties(pd, nullptr, &count, nullptr) != VK_SUCCESS) return false;
    std::vector<VkExtensionProperties> list(count);
    if (vkEnumerateDeviceExtensionProperties(pd, nullptr, &count, list.data()) != VK_SUCCESS) return false;
    for (const VkExtensionProperties& e : list) {
        if (std::strcmp(e.extensionName, name) == 0) return true;
    }
    return false;
}

// Whether `pd` can run Brixel: Vulkan 1.1, a queue family with COMPUTE (returned in *family), the feature
// shaderStorageImageWriteWithoutFormat. Sets *mode to PUSH when every extension that mode needs is there.
bool suitable(VkPhysicalDevice pd, uint32_t* family, bxvk_descriptors* mode)
{
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(pd, &props);
    if (props.apiVersion < VK_API_VERSION_1_1) return false;
    VkPhysicalDeviceFeatures features;
    vkGetPhysicalDeviceFeatures(pd, &features);
    if (!features.shaderStorageImageWriteWithoutFormat) return false;
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &count, families.data());
    *family = UINT32_MAX;
    for (uint32_t i = 0; i < count && *family == UINT32_MAX; ++i) {
        if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) *family = i;
    }
    if (*family == UINT32_MAX) return false;
    uint32_t needed = 0;
    const char* const* names = bxvk_required_device_extensions_for(BXVK_DESCRIPTORS_PUSH, &needed);
    *mode = BXVK_DESCRIPTORS_PUSH;
    for (uint32_t i = 0; i < needed; ++i) {
        if (!has_device_extension(pd, names[i])) *mode = BXVK_DESCRIPTORS_SETS;
    }
    return true;
}

GpuStatus failed(std::string& why, const char* what, VkResult vr)
{
    why = std::string(what) + " failed (VkResult " + std::to_string(int(vr)) + ")";
    return GpuStatus::failed;
}

}  // namespace

GpuStatus gpu_create(Gpu& gpu, std::string& why)
{
    uint32_t loader = VK_API_VERSION_1_0;
    if (vkEnumerateInstanceVersion(&loader) != VK_SUCCESS || loader < VK_API_VERSION_1_1) {
        why = "the Vulkan loader is older than 1.1";
        return GpuStatus::no_device;
    }

    // ---- Instance, with validation when the layer is installed
    std::vector<const char*> layers, extensions;
    gpu.validation = has_layer(kValidationLayer);
    if (gpu.validation) layers.push_back(kValidationLayer);
    const bool debug_utils = has_instance_extension(nullptr, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) ||
                             (gpu.validation && has_instance_extension(kValidationLayer, VK_EXT_DEBUG_UTILS_EXTENSION_NAME));
    if (debug_utils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

    VkDebugUtilsMessengerCreateInfoEXT messenger_info = {VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = on_debug_message;
    messenger_info.pUserData = &gpu.messages;

    VkApplicationInfo app = {VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "brixel_consumer";
    app.apiVersion = VK_API_VERSION_1_1;  // what bxvk_desc.instance requires
    VkInstanceCreateInfo instance_info = {VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    instance_info.pNext = debug_utils ? &messenger_info : nullptr;  // also counts vkCreate/DestroyInstance's messages
    instance_info.pApplicationInfo = &app;
    instance_info.enabledLayerCount = uint32_t(layers.size());
    instance_info.ppEnabledLayerNames = layers.data();
    instance_info.enabledExtensionCount = uint32_t(extensions.size());
    instance_info.ppEnabledExtensionNames = extensions.data();
    VkResult vr = vkCreateInstance(&instance_info, nullptr, &gpu.instance);
    if (vr == VK_ERROR_INCOMPATIBLE_DRIVER) {
        why = "no Vulkan driver";
        return GpuStatus::no_device;
    }
    if (vr != VK_SUCCESS) return failed(why, "vkCreateInstance", vr);
    if (debug_utils) {
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(gpu.instance, "vkCreateDebugUtilsMessengerEXT"));
        vr = create ? create(gpu.instance, &messenger_info, nullptr, &gpu.messenger) : VK_ERROR_EXTENSION_NOT_PRESENT;
        if (vr != VK_SUCCESS) return failed(why, "vkCreateDebugUtilsMessengerEXT", vr);
    }

    // ---- The first physical device that can run Brixel
    uint32_t count = 0;
    vr = vkEnumeratePhysicalDevices(gpu.instance, &count, nullptr);
    if (vr != VK_SUCCESS) return failed(why, "vkEnumeratePhysicalDevices", vr);
    std::vector<VkPhysicalDevice> devices(count);
    vr = vkEnumeratePhysicalDevices(gpu.instance, &count, devices.data());
    if (vr != VK_SUCCESS && vr != VK_INCOMPLETE) return failed(why, "vkEnumeratePhysicalDevices", vr);
    for (uint32_t i = 0; i < count && !gpu.physical_device; ++i) {
        if (suitable(devices[i], &gpu.queue_family, &gpu.descriptors)) gpu.physical_device = devices[i];
    }
    if (!gpu.physical_device) {
        why = "no device with Vulkan 1.1, a compute queue and shaderStorageImageWriteWithoutFormat";
        return GpuStatus::no_device;
    }
    // BRIXEL_VK_DESCRIPTORS=sets asks for descriptor sets even where push descriptors exist, as for the
    // SDK's own tests: the GPU-assisted validation of `make test-validation` does not follow push
    // descriptors.
    const char* descriptors_env = std::getenv("BRIXEL_VK_DESCRIPTORS");
    if (descriptors_env && std::strcmp(descriptors_env, "sets") == 0) gpu.descriptors = BXVK_DESCRIPTORS_SETS;
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(gpu.physical_device, &props);
    std::snprintf(gpu.device_name, sizeof gpu.device_name, "%s", props.deviceName);
    vkGetPhysicalDeviceMemoryProperties(gpu.physical_device, &gpu.memory);

    // ---- Device: one queue, Brixel's extensions for the descriptor mode, and its one feature
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info = {VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = gpu.queue_family;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkPhysicalDeviceFeatures features = {};
    features.shaderStorageImageWriteWithoutFormat = VK_TRUE;  // Brixel's passes write the R8 atlas format-less
    uint32_t extension_count = 0;
    const char* const* device_extensions = bxvk_required_device_extensions_for(gpu.descriptors, &extension_count);
    VkDeviceCreateInfo device_info = {VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    device_info.enabledExtensionCount = extension_count;
    device_info.ppEnabledExtensionNames = device_extensions;
    device_info.pEnabledFeatures = &features;
    vr = vkCreateDevice(gpu.physical_device, &device_info, nullptr, &gpu.device);
    if (vr != VK_SUCCESS) return failed(why, "vkCreateDevice", vr);
    vkGetDeviceQueue(gpu.device, gpu.queue_family, 0, &gpu.queue);

    VkCommandPoolCreateInfo pool_info = {VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pool_info.queueFamilyIndex = gpu.queue_family;
    vr = vkCreateCommandPool(gpu.device, &pool_info, nullptr, &gpu.command_pool);
    if (vr != VK_SUCCESS) return failed(why, "vkCreateCommandPool", vr);
    VkFenceCreateInfo fence_info = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    vr = vkCreateFence(gpu.device, &fence_info, nullptr, &gpu.fence);
    if (vr != VK_SUCCESS) return failed(why, "vkCreateFence", vr);
    return GpuStatus::ok;
}

void gpu_destroy(Gpu& gpu)
{
    if (gpu.device) {
        vkDeviceWaitIdle(gpu.device);
        if (gpu.fence) vkDestroyFence(gpu.device, gpu.fence, nullptr);
        if (gpu.command_pool) vkDestroyCommandPool(gpu.device, gpu.command_pool, nullptr);
        vkDestroyDevice(gpu.device, nullptr);
    }
    if (gpu.messenger) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(gpu.instance, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(gpu.instance, gpu.messenger, nullptr);
    }
    if (gpu.instance) vkDestroyInstance(gpu.instance, nullptr);
    gpu.fence = VK_NULL_HANDLE;
    gpu.command_pool = VK_NULL_HANDLE;
    gpu.device = VK_NULL_HANDLE;
    gpu.messenger = VK_NULL_HANDLE;
    gpu.instance = VK_NULL_HANDLE;
}

bool buffer_create(Gpu& gpu, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible, Buffer& out)
{
    VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    if (vkCreateBuffer(gpu.device, &info, nullptr, &out.buffer) != VK_SUCCESS) return false;
    out.size = size;
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(gpu.device, out.buffer, &req);
    const VkMemoryPropertyFlags wanted = host_visible
                                             ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                             : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
    uint32_t type = UINT32_MAX;
    for (uint32_t i = 0; i < gpu.memory.memoryTypeCount && type == UINT32_MAX; ++i) {
        if ((req.memoryTypeBits & (1u << i)) && (gpu.memory.memoryTypes[i].propertyFlags & wanted) == wanted) type = i;
    }
    if (type == UINT32_MAX) return false;
    VkMemoryAllocateInfo alloc = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    if (vkAllocateMemory(gpu.device, &alloc, nullptr, &out.memory) != VK_SUCCESS) return false;
    if (vkBindBufferMemory(gpu.device, out.buffer, out.memory, 0) != VK_SUCCESS) return false;
    if (host_visible && vkMapMemory(gpu.device, out.memory, 0, VK_WHOLE_SIZE, 0, &out.mapped) != VK_SUCCESS) return false;
    return true;
}

void buffer_destroy(Gpu& gpu, Buffer& buffer)
{
    if (buffer.buffer) vkDestroyBuffer(gpu.device, buffer.buffer, nullptr);
    if (buffer.memory) vkFreeMemory(gpu.device, buffer.memory, nullptr);  // unmaps too
    buffer = Buffer();
}

VkCommandBuffer gpu_begin(Gpu& gpu)
{
    VkCommandBufferAllocateInfo alloc = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = gpu.command_pool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cb = VK_NULL_HANDLE;
    if (vkAllocateCommandBuffers(gpu.device, &alloc, &cb) != VK_SUCCESS) return VK_NULL_HANDLE;
    VkCommandBufferBeginInfo begin = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    if (vkBeginCommandBuffer(cb, &begin) != VK_SUCCESS) {
        vkFreeCommandBuffers(gpu.device, gpu.command_pool, 1, &cb);
        return VK_NULL_HANDLE;
    }
    return cb;
}

bool gpu_submit_wait(Gpu& gpu, VkCommandBuffer cb)
{
    VkResult vr = vkEndCommandBuffer(cb);
    if (vr == VK_SUCCESS) {
        VkSubmitInfo submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cb;
        vr = vkQueueSubmit(gpu.queue, 1, &submit, gpu.fence);
        if (vr == VK_SUCCESS) {
            vr = vkWaitForFences(gpu.device, 1, &gpu.fence, VK_TRUE, UINT64_MAX);
            const VkResult reset = vkResetFences(gpu.device, 1, &gpu.fence);
            if (vr == VK_SUCCESS) vr = reset;
        }
    }
    if (vr != VK_SUCCESS) {
        std::fprintf(stderr, "submit failed (VkResult %d)\n", int(vr));
        vkDeviceWaitIdle(gpu.device);  // never free a command buffer that may still be pending
    }
    vkFreeCommandBuffers(gpu.device, gpu.command_pool, 1, &cb);
    return vr == VK_SUCCESS;
}

void memory_barrier(VkCommandBuffer cb, VkPipelineStageFlags src_stages, VkAccessFlags src_access,
                    VkPipelineStageFlags dst_stages, VkAccessFlags dst_access)
{
    VkMemoryBarrier barrier = {VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = src_access;
    barrier.dstAccessMask = dst_access;
    vkCmdPipelineBarrier(cb, src_stages, dst_stages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}
