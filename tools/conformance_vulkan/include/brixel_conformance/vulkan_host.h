// vulkan_host.h - a GpuHost (bake.h) on the Vulkan headless device (brixel/bxvk_headless.h).
// The only part of the conformance library that knows the Vulkan backend; no Vulkan header here.
#ifndef BRIXEL_CONFORMANCE_VULKAN_HOST_H
#define BRIXEL_CONFORMANCE_VULKAN_HOST_H

#include <cstdint>
#include <string>

#include "brixel_conformance/bake.h"

typedef struct bxvk_headless bxvk_headless;

namespace bxc {

class VulkanHeadless {
public:
    // Create the headless device and backend. Throws std::runtime_error when bxvk_headless_create fails.
    explicit VulkanHeadless(bool enable_validation, bool verbose = false);
    ~VulkanHeadless();
    VulkanHeadless(const VulkanHeadless&) = delete;
    VulkanHeadless& operator=(const VulkanHeadless&) = delete;

    // The host for bakes (backend table, bxvk_upload, begin/submit, validation counter, device name).
    // Valid while this object lives.
    GpuHost host();
    const bx_backend* backend() const;
    uint32_t validation_messages() const;
    std::string device_name() const;

private:
    bxvk_headless* headless_ = nullptr;
};

}  // namespace bxc

#endif
