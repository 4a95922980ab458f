// vulkan_host.cpp - GpuHost on the Vulkan headless device (vulkan_host.h).
#include <stdexcept>
#include <string>

#include "brixel_conformance/vulkan_host.h"
#include "brixel/bxvk_headless.h"

namespace bxc {
namespace {

bx_result host_upload(void* user, bx_resource buffer, uint64_t offset, const void* data, uint64_t size) {
    return bxvk_upload(bxvk_headless_backend(static_cast<bxvk_headless*>(user)), buffer, offset, data, size);
}
void* host_begin(void* user) { return bxvk_headless_begin(static_cast<bxvk_headless*>(user)); }
bx_result host_submit_wait(void* user, void* command_list) {
    return bxvk_headless_submit_wait(static_cast<bxvk_headless*>(user), static_cast<VkCommandBuffer>(command_list));
}
uint32_t host_validation_messages(void* user) {
    return bxvk_headless_validation_messages(static_cast<const bxvk_headless*>(user));
}

}  // namespace

VulkanHeadless::VulkanHeadless(bool enable_validation, bool verbose) {
    bxvk_headless_desc desc = {};  // descriptor_sets 0: BRIXEL_VK_DESCRIPTORS decides
    desc.enable_validation = enable_validation ? 1 : 0;
    desc.verbose = verbose ? 1 : 0;
    bx_result r = bxvk_headless_create(&desc, &headless_);
    if (r != BX_OK)
        throw std::runtime_error(std::string("bxvk_headless_create failed: ") + bx_result_name(r) +
                                 " (see the reason printed above)");
}

VulkanHeadless::~VulkanHeadless() { bxvk_headless_destroy(headless_); }

GpuHost VulkanHeadless::host() {
    GpuHost h;
    h.backend = bxvk_headless_table(headless_);
    h.user = headless_;
    h.upload = host_upload;
    h.begin = host_begin;
    h.submit_wait = host_submit_wait;
    h.validation_messages = host_validation_messages;
    h.device_name = bxvk_headless_device_name(headless_);
    return h;
}

const bx_backend* VulkanHeadless::backend() const { return bxvk_headless_table(headless_); }

uint32_t VulkanHeadless::validation_messages() const { return bxvk_headless_validation_messages(headless_); }

std::string VulkanHeadless::device_name() const { return bxvk_headless_device_name(headless_); }

}  // namespace bxc
