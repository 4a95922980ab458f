// bxvk_headless.cpp - implements bxvk_headless.h: a headless Vulkan 1.1 instance and compute device, with
// optional validation (and synchronization validation), carrying a Brixel Vulkan backend.
#include "brixel/bxvk_headless.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

struct bxvk_headless {
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t queue_family = 0;
    VkCommandPool command_pool = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    bxvk_backend* backend = nullptr;
    bxvk_descriptors descriptors = BXVK_DESCRIPTORS_PUSH;
    uint32_t recording = 0;  // command buffers from bxvk_headless_begin not yet given to submit_wait
    std::atomic<uint32_t> validation_messages{0};
    char device_name[VK_MAX_PHYSICAL_DEVICE_NAME_SIZE] = {};
};

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    if (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) {
        static_cast<std::atomic<uint32_t>*>(user)->fetch_add(1, std::memory_order_relaxed);
        std::fprintf(stderr, "[vulkan %s] %s\n",
                     (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning",
                     data && data->pMessage ? data->pMessage : "(no message)");
    }
    return VK_FALSE;
}

bool has_extension(const std::vector<VkExtensionProperties>& list, const char* name) {
    for (const VkExtensionProperties& e : list) {
        if (std::strcmp(e.extensionName, name) == 0) return true;
    }
    return false;
}

std::vector<VkExtensionProperties> instance_extensions(const char* layer) {
    uint32_t count = 0;
    std::vector<VkExtensionProperties> list;
    if (vkEnumerateInstanceExtensionProperties(layer, &count, nullptr) != VK_SUCCESS) return list;
    list.resize(count);
    if (vkEnumerateInstanceExtensionProperties(layer, &count, list.data()) != VK_SUCCESS) list.clear();
    list.resize(count);
    return list;
}

bool has_instance_layer(const char* name) {
    uint32_t count = 0;
    if (vkEnumerateInstanceLayerProperties(&count, nullptr) != VK_SUCCESS) return false;
    std::vector<VkLayerProperties> layers(count);
    if (vkEnumerateInstanceLayerProperties(&count, layers.data()) != VK_SUCCESS) return false;
    for (uint32_t i = 0; i < count; ++i) {
        if (std::strcmp(layers[i].layerName, name) == 0) return true;
    }
    return false;
}

// Why physical device `pd` cannot run Brixel ("" when it can); sets *out_family to its compute queue family
// (one with timestamps preferred).
std::string device_problem(VkPhysicalDevice pd, bxvk_descriptors mode, uint32_t* out_family) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(pd, &props);
    if (props.apiVersion < VK_API_VERSION_1_1) return "supports only Vulkan 1.0";

    uint32_t family_count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &family_count, nullptr);
    std::vector<VkQueueFamilyProperties> families(family_count);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &family_count, families.data());
    uint32_t family = UINT32_MAX;
    for (uint32_t i = 0; i < family_count; ++i) {
        if (!(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
        if (family == UINT32_MAX || (families[family].timestampValidBits == 0 && families[i].timestampValidBits != 0)) {
            family = i;
        }
    }
    if (family == UINT32_MAX) return "has no compute queue";

    uint32_t ext_count = 0;
    std::vector<VkExtensionProperties> extensions;
    if (vkEnumerateDeviceExtensionProperties(pd, nullptr, &ext_count, nullptr) == VK_SUCCESS) {
        extensions.resize(ext_count);
        if (vkEnumerateDeviceExtensionProperties(pd, nullptr, &ext_count, extensions.data()) != VK_SUCCESS) {
            extensions.clear();
        }
        extensions.resize(ext_count);
    }
    uint32_t required_count = 0;
    const char* const* required = bxvk_required_device_extensions_for(mode, &required_count);
    for (uint32_t i = 0; i < required_count; ++i) {
        if (!has_extension(extensions, required[i])) return std::string("lacks the extension ") + required[i];
    }

    VkPhysicalDeviceFeatures features;
    vkGetPhysicalDeviceFeatures(pd, &features);
    if (!features.shaderStorageImageWriteWithoutFormat) {
        return "lacks the feature shaderStorageImageWriteWithoutFormat (the atlas writes are format-less)";
    }
    *out_family = family;
    return std::string();
}

void destroy_vulkan(bxvk_headless* h) {
    if (h->device) {
        vkDeviceWaitIdle(h->device);
        if (h->backend) bxvk_destroy(h->backend);
        if (h->fence) vkDestroyFence(h->device, h->fence, nullptr);
        if (h->command_pool) vkDestroyCommandPool(h->device, h->command_pool, nullptr);
        vkDestroyDevice(h->device, nullptr);
    }
    if (h->messenger) {
        auto destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(h->instance, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy_messenger) destroy_messenger(h->instance, h->messenger, nullptr);
    }
    if (h->instance) vkDestroyInstance(h->instance, nullptr);
    h->backend = nullptr;
    h->device = VK_NULL_HANDLE;
    h->messenger = VK_NULL_HANDLE;
    h->instance = VK_NULL_HANDLE;
}

bx_result fail(bxvk_headless* h, bx_result result, const char* message, VkResult vr = VK_SUCCESS) {
    if (vr != VK_SUCCESS) {
        std::fprintf(stderr, "bxvk_headless: %s (VkResult %d)\n", message, int(vr));
    } else {
        std::fprintf(stderr, "bxvk_headless: %s\n", message);
    }
    destroy_vulkan(h);
    delete h;
    return result;
}

bx_result create_impl(const bxvk_headless_desc* desc, bxvk_headless* h) {
    const bool validation = desc->enable_validation != 0;
    const bool verbose = desc->verbose != 0;
    const char* sync_env = std::getenv("BRIXEL_SYNC_VALIDATION");
    const bool sync_validation = sync_env && std::strcmp(sync_env, "1") == 0;
    if (sync_validation && !validation && verbose) {
        std::fprintf(stderr, "bxvk_headless: BRIXEL_SYNC_VALIDATION=1 ignored: validation is off\n");
    }
    const char* descriptors_env = std::getenv("BRIXEL_VK_DESCRIPTORS");
    if (desc->descriptor_sets) {
        h->descriptors = BXVK_DESCRIPTORS_SETS;
    } else if (descriptors_env && std::strcmp(descriptors_env, "sets") == 0) {
        h->descriptors = BXVK_DESCRIPTORS_SETS;
    } else if (descriptors_env && *descriptors_env && std::strcmp(descriptors_env, "push") != 0) {
        std::fprintf(stderr, "bxvk_headless: BRIXEL_VK_DESCRIPTORS=%s: expected push or sets\n", descriptors_env);
        return fail(h, BX_ERROR_INVALID_ARGUMENT, "bad BRIXEL_VK_DESCRIPTORS");
    }

    uint32_t loader_version = VK_API_VERSION_1_0;
    if (vkEnumerateInstanceVersion(&loader_version) != VK_SUCCESS || loader_version < VK_API_VERSION_1_1) {
        return fail(h, BX_ERROR_UNSUPPORTED, "the Vulkan loader does not support Vulkan 1.1");
    }

    // ---- Instance
    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    bool use_validation_features = false;
    if (validation) {
        if (!has_instance_layer(kValidationLayer)) {
            return fail(h, BX_ERROR_UNSUPPORTED,
                        "validation requested but VK_LAYER_KHRONOS_validation is not installed "
                        "(Debian: apt-get install vulkan-validationlayers)");
        }
        layers.push_back(kValidationLayer);
        std::vector<VkExtensionProperties> global = instance_extensions(nullptr);
        std::vector<VkExtensionProperties> layer = instance_extensions(kValidationLayer);
        if (!has_extension(global, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) &&
            !has_extension(layer, VK_EXT_DEBUG_UTILS_EXTENSION_NAME)) {
            return fail(h, BX_ERROR_UNSUPPORTED, "validation requested but VK_EXT_debug_utils is not available");
        }
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
        if (sync_validation) {
            if (!has_extension(layer, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME)) {
                return fail(h, BX_ERROR_UNSUPPORTED,
                            "BRIXEL_SYNC_VALIDATION=1 but the validation layer lacks VK_EXT_validation_features");
            }
            extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
            use_validation_features = true;
        }
    }

    VkApplicationInfo app = {VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "brixel";
    app.pEngineName = "brixel";
    app.apiVersion = VK_API_VERSION_1_1;

    VkDebugUtilsMessengerCreateInfoEXT messenger_info = {VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = on_debug_message;
    messenger_info.pUserData = &h->validation_messages;

    const VkValidationFeatureEnableEXT sync_feature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT validation_features = {VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    validation_features.enabledValidationFeatureCount = 1;
    validation_features.pEnabledValidationFeatures = &sync_feature;
    validation_features.pNext = &messenger_info;

    VkInstanceCreateInfo instance_info = {VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    instance_info.pApplicationInfo = &app;
    instance_info.enabledLayerCount = uint32_t(layers.size());
    instance_info.ppEnabledLayerNames = layers.data();
    instance_info.enabledExtensionCount = uint32_t(extensions.size());
    instance_info.ppEnabledExtensionNames = extensions.data();
    if (validation) {
        // Chained here too, so messages of vkCreateInstance/vkDestroyInstance are counted.
        instance_info.pNext = use_validation_features ? static_cast<const void*>(&validation_features)
                                                      : static_cast<const void*>(&messenger_info);
    }
    VkResult vr = vkCreateInstance(&instance_info, nullptr, &h->instance);
    if (vr != VK_SUCCESS) return fail(h, BX_ERROR_BACKEND, "vkCreateInstance failed", vr);

    if (validation) {
        auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(h->instance, "vkCreateDebugUtilsMessengerEXT"));
        if (!create_messenger) return fail(h, BX_ERROR_UNSUPPORTED, "vkCreateDebugUtilsMessengerEXT is missing");
        vr = create_messenger(h->instance, &messenger_info, nullptr, &h->messenger);
        if (vr != VK_SUCCESS) return fail(h, BX_ERROR_BACKEND, "vkCreateDebugUtilsMessengerEXT failed", vr);
    }

    // ---- Physical device
    uint32_t device_count = 0;
    vr = vkEnumeratePhysicalDevices(h->instance, &device_count, nullptr);
    if (vr != VK_SUCCESS) return fail(h, BX_ERROR_BACKEND, "vkEnumeratePhysicalDevices failed", vr);
    std::vector<VkPhysicalDevice> devices(device_count);
    vr = vkEnumeratePhysicalDevices(h->instance, &device_count, devices.data());
    if (vr != VK_SUCCESS && vr != VK_INCOMPLETE) return fail(h, BX_ERROR_BACKEND, "vkEnumeratePhysicalDevices failed", vr);
    devices.resize(device_count);
    if (devices.empty()) return fail(h, BX_ERROR_UNSUPPORTED, "no Vulkan physical device found");

    const char* index_env = std::getenv("BRIXEL_DEVICE_INDEX");
    long wanted = -1;
    if (index_env && *index_env) {
        char* end = nullptr;
        wanted = std::strtol(index_env, &end, 10);
        if (*end != '\0' || wanted < 0 || wanted >= long(devices.size())) {
            std::fprintf(stderr, "bxvk_headless: BRIXEL_DEVICE_INDEX=%s: expected 0..%zu\n", index_env,
                         devices.size() - 1);
            return fail(h, BX_ERROR_UNSUPPORTED, "BRIXEL_DEVICE_INDEX out of range");
        }
    }
    std::string problems;
    for (size_t i = 0; i < devices.size(); ++i) {
        if (wanted >= 0 && long(i) != wanted) continue;
        VkPhysicalDeviceProperties props;
        vkGetPhysicalDeviceProperties(devices[i], &props);
        uint32_t family = 0;
        std::string problem = device_problem(devices[i], h->descriptors, &family);
        if (problem.empty()) {
            h->physical_device = devices[i];
            h->queue_family = family;
            std::snprintf(h->device_name, sizeof(h->device_name), "%s", props.deviceName);
            break;
        }
        problems += "  device " + std::to_string(i) + " (" + props.deviceName + ") " + problem + "\n";
        if (verbose) std::fprintf(stderr, "bxvk_headless: skipping device %zu (%s): %s\n", i, props.deviceName, problem.c_str());
    }
    if (!h->physical_device) {
        std::fprintf(stderr, "bxvk_headless: no suitable Vulkan device:\n%s", problems.c_str());
        return fail(h, BX_ERROR_UNSUPPORTED, "no suitable Vulkan device");
    }
    if (verbose) {
        std::fprintf(stderr, "bxvk_headless: using %s, queue family %u, %s descriptors%s%s\n", h->device_name,
                     h->queue_family, h->descriptors == BXVK_DESCRIPTORS_SETS ? "set" : "push",
                     validation ? ", validation on" : "", use_validation_features ? " (with synchronization)" : "");
    }

    // ---- Device
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info = {VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = h->queue_family;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkPhysicalDeviceFeatures features = {};
    features.shaderStorageImageWriteWithoutFormat = VK_TRUE;
    uint32_t required_count = 0;
    const char* const* required = bxvk_required_device_extensions_for(h->descriptors, &required_count);
    VkDeviceCreateInfo device_info = {VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    device_info.enabledExtensionCount = required_count;
    device_info.ppEnabledExtensionNames = required;
    device_info.pEnabledFeatures = &features;
    vr = vkCreateDevice(h->physical_device, &device_info, nullptr, &h->device);
    if (vr != VK_SUCCESS) return fail(h, BX_ERROR_BACKEND, "vkCreateDevice failed", vr);
    vkGetDeviceQueue(h->device, h->queue_family, 0, &h->queue);

    VkCommandPoolCreateInfo pool_info = {VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pool_info.queueFamilyIndex = h->queue_family;
    vr = vkCreateCommandPool(h->device, &pool_info, nullptr, &h->command_pool);
    if (vr != VK_SUCCESS) return fail(h, BX_ERROR_BACKEND, "vkCreateCommandPool failed", vr);
    VkFenceCreateInfo fence_info = {VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    vr = vkCreateFence(h->device, &fence_info, nullptr, &h->fence);
    if (vr != VK_SUCCESS) return fail(h, BX_ERROR_BACKEND, "vkCreateFence failed", vr);

    // ---- Backend
    bxvk_desc backend_desc = {h->instance, h->physical_device, h->device, h->queue, h->queue_family, h->descriptors,
                              desc->log, desc->log_user};
    bx_result res = bxvk_create(&backend_desc, &h->backend);
    if (res != BX_OK) return fail(h, res, "bxvk_create failed");
    return BX_OK;
}

}  // namespace

extern "C" {

bx_result bxvk_headless_create(const bxvk_headless_desc* desc, bxvk_headless** out) {
    if (!desc || !out) return BX_ERROR_NULL_POINTER;
    bxvk_headless* h = new (std::nothrow) bxvk_headless();
    if (!h) return BX_ERROR_OUT_OF_MEMORY;
    bx_result res;
    try {
        res = create_impl(desc, h);  // frees h on failure
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "bxvk_headless: out of host memory\n");
        destroy_vulkan(h);
        delete h;
        return BX_ERROR_OUT_OF_MEMORY;
    }
    if (res == BX_OK) *out = h;
    return res;
}

void bxvk_headless_destroy(bxvk_headless* headless) {
    if (!headless) return;
    destroy_vulkan(headless);
    delete headless;
}

bxvk_backend* bxvk_headless_backend(bxvk_headless* headless) {
    return headless ? headless->backend : nullptr;
}

const bx_backend* bxvk_headless_table(bxvk_headless* headless) {
    return headless ? bxvk_table(headless->backend) : nullptr;
}

VkCommandBuffer bxvk_headless_begin(bxvk_headless* headless) {
    if (!headless) return VK_NULL_HANDLE;
    VkCommandBufferAllocateInfo alloc = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = headless->command_pool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cb = VK_NULL_HANDLE;
    VkResult vr = vkAllocateCommandBuffers(headless->device, &alloc, &cb);
    if (vr != VK_SUCCESS) {
        std::fprintf(stderr, "bxvk_headless: vkAllocateCommandBuffers failed (VkResult %d)\n", int(vr));
        return VK_NULL_HANDLE;
    }
    VkCommandBufferBeginInfo begin = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vr = vkBeginCommandBuffer(cb, &begin);
    if (vr != VK_SUCCESS) {
        std::fprintf(stderr, "bxvk_headless: vkBeginCommandBuffer failed (VkResult %d)\n", int(vr));
        vkFreeCommandBuffers(headless->device, headless->command_pool, 1, &cb);
        return VK_NULL_HANDLE;
    }
    ++headless->recording;
    return cb;
}

bx_result bxvk_headless_submit_wait(bxvk_headless* headless, VkCommandBuffer command_buffer) {
    if (!headless || !command_buffer) return BX_ERROR_NULL_POINTER;
    VkResult vr = vkEndCommandBuffer(command_buffer);
    if (vr == VK_SUCCESS) {
        VkSubmitInfo submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &command_buffer;
        vr = vkQueueSubmit(headless->queue, 1, &submit, headless->fence);
        if (vr == VK_SUCCESS) {
            vr = vkWaitForFences(headless->device, 1, &headless->fence, VK_TRUE, UINT64_MAX);
            VkResult reset = vkResetFences(headless->device, 1, &headless->fence);
            if (vr == VK_SUCCESS) vr = reset;
        }
    }
    if (vr != VK_SUCCESS) {
        std::fprintf(stderr, "bxvk_headless: submit failed (VkResult %d)\n", int(vr));
        vkDeviceWaitIdle(headless->device);  // never free a command buffer that may still be pending
    }
    vkFreeCommandBuffers(headless->device, headless->command_pool, 1, &command_buffer);
    if (headless->recording) --headless->recording;
    // The command buffer has completed (or the device is idle after a failure) and no other one of ours
    // is being recorded: no descriptor set of the backend is in use any more.
    if (headless->descriptors == BXVK_DESCRIPTORS_SETS && headless->recording == 0) {
        bxvk_recycle_descriptors(headless->backend);
    }
    return vr == VK_SUCCESS ? BX_OK : BX_ERROR_BACKEND;
}

bxvk_descriptors bxvk_headless_descriptors(const bxvk_headless* headless) {
    return headless ? headless->descriptors : BXVK_DESCRIPTORS_PUSH;
}

uint32_t bxvk_headless_validation_messages(const bxvk_headless* headless) {
    return headless ? headless->validation_messages.load(std::memory_order_relaxed) : 0u;
}

const char* bxvk_headless_device_name(const bxvk_headless* headless) {
    return headless ? headless->device_name : "";
}

}  // extern "C"
