// gpu.h - the consumer's own Vulkan objects: what a renderer already has before it adds Brixel. An
// instance (with VK_LAYER_KHRONOS_validation when it is installed, and a debug messenger that counts
// its messages), a physical device and a VkDevice created with what Brixel's backend needs, one queue, a
// command pool, a fence, and buffers. Brixel appears here only as the list of requirements the device is
// created with (bxvk_required_device_extensions_for, the feature shaderStorageImageWriteWithoutFormat).
#pragma once

#include <brixel/brixel_vulkan.h>

#include <atomic>
#include <string>

struct Gpu {
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    bool validation = false;               // VK_LAYER_KHRONOS_validation is on
    std::atomic<unsigned> messages{0};     // warnings and errors the debug messenger received
    VkPhysicalDevice physical_device = VK_NULL_HANDLE;
    VkPhysicalDeviceMemoryProperties memory = {};
    char device_name[VK_MAX_PHYSICAL_DEVICE_NAME_SIZE] = {};
    VkDevice device = VK_NULL_HANDLE;
    uint32_t queue_family = 0;
    VkQueue queue = VK_NULL_HANDLE;
    // How Brixel's dispatches bind their descriptors: PUSH when the device has VK_KHR_push_descriptor
    // (enabled then), SETS otherwise or with BRIXEL_VK_DESCRIPTORS=sets in the environment (no extension
    // needed; the frame loop recycles Brixel's sets).
    bxvk_descriptors descriptors = BXVK_DESCRIPTORS_PUSH;
    VkCommandPool command_pool = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
};

enum class GpuStatus {
    ok,
    no_device,  // no Vulkan 1.1 loader, driver or device that can run Brixel: not an error of the program
    failed      // a Vulkan call failed on a device that should work
};

// Create everything in Gpu. On anything but ok, `why` says what was missing or failed; call gpu_destroy
// either way.
GpuStatus gpu_create(Gpu& gpu, std::string& why);
void gpu_destroy(Gpu& gpu);

// A buffer with its own memory: device-local, or host-visible and coherent (then mapped for its life).
struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    void* mapped = nullptr;
};
bool buffer_create(Gpu& gpu, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible, Buffer& out);
void buffer_destroy(Gpu& gpu, Buffer& buffer);

// A primary command buffer of the pool, in the recording state (VK_NULL_HANDLE on failure).
VkCommandBuffer gpu_begin(Gpu& gpu);
// End `cb`, submit it to the queue with the fence, wait for the fence, reset it and free `cb`.
bool gpu_submit_wait(Gpu& gpu, VkCommandBuffer cb);

// One global memory barrier (the only kind the consumer needs: it has no image layouts to change).
void memory_barrier(VkCommandBuffer cb, VkPipelineStageFlags src_stages, VkAccessFlags src_access,
                    VkPipelineStageFlags dst_stages, VkAccessFlags dst_access);
