// bxvk_transfers.cpp - the Vulkan backend's synchronous transfers (bxvk_internal.h): one-time submits on
// its own command buffer, the staging buffer, the table's read_buffer / read_image / read_timestamps and
// the public bxvk_upload.
#include <cstring>

#include "bxvk_internal.h"

namespace bxvk_detail {

// One-time submits on the backend's own command buffer. begin_immediate returns the command buffer in the
// recording state (or VK_NULL_HANDLE); submit_immediate ends, submits and waits for the fence.
VkCommandBuffer begin_immediate(bxvk_backend* b) {
    VkCommandBufferBeginInfo begin = {VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VkResult r = vkBeginCommandBuffer(b->command_buffer, &begin);  // the pool allows implicit reset
    if (r != VK_SUCCESS) {
        log_vk(b->desc, "vkBeginCommandBuffer", r);
        return VK_NULL_HANDLE;
    }
    return b->command_buffer;
}

bx_result submit_immediate(bxvk_backend* b) {
    VkResult r = vkEndCommandBuffer(b->command_buffer);
    if (r != VK_SUCCESS) {
        log_vk(b->desc, "vkEndCommandBuffer", r);
        return result_from_vk(r);
    }
    VkSubmitInfo submit = {VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &b->command_buffer;
    r = vkQueueSubmit(b->desc.queue, 1, &submit, b->fence);
    if (r != VK_SUCCESS) {
        log_vk(b->desc, "vkQueueSubmit", r);
        return result_from_vk(r);
    }
    r = vkWaitForFences(b->desc.device, 1, &b->fence, VK_TRUE, UINT64_MAX);
    VkResult reset = vkResetFences(b->desc.device, 1, &b->fence);
    if (r != VK_SUCCESS || reset != VK_SUCCESS) {
        log_vk(b->desc, "vkWaitForFences/vkResetFences", r != VK_SUCCESS ? r : reset);
        return BX_ERROR_BACKEND;
    }
    return BX_OK;
}

namespace {

bx_result wait_queue_idle(bxvk_backend* b) {
    VkResult r = vkQueueWaitIdle(b->desc.queue);
    if (r != VK_SUCCESS) {
        log_vk(b->desc, "vkQueueWaitIdle", r);
        return BX_ERROR_BACKEND;
    }
    return BX_OK;
}

}  // namespace

void destroy_staging(bxvk_backend* b) {
    if (b->staging_mapped) vkUnmapMemory(b->desc.device, b->staging_memory);
    if (b->staging_buffer) vkDestroyBuffer(b->desc.device, b->staging_buffer, nullptr);
    if (b->staging_memory) vkFreeMemory(b->desc.device, b->staging_memory, nullptr);
    b->staging_mapped = nullptr;
    b->staging_buffer = VK_NULL_HANDLE;
    b->staging_memory = VK_NULL_HANDLE;
    b->staging_capacity = 0;
}

namespace {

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
        log_vk(b->desc, "staging buffer creation", r);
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

}  // namespace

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
        log_vk(b->desc, "vkGetQueryPoolResults", vr);
        return BX_ERROR_BACKEND;
    }
    const uint64_t mask = b->timestamp_valid_bits >= 64 ? ~0ull : (1ull << b->timestamp_valid_bits) - 1ull;
    const double period = double(b->properties.limits.timestampPeriod);
    for (uint32_t i = 0; i < count; ++i) out_ns[i] = uint64_t(double(ticks[i] & mask) * period);
    return BX_OK;
}

}  // namespace bxvk_detail

using namespace bxvk_detail;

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
