// bxvk_commands.cpp - what the Vulkan backend records (bxvk_internal.h): the barriers (the job barrier
// before every job, those of the synchronous copies, image layout transitions) and the table's cmd_*
// entries: dispatch, copy, fill, update and timestamp. A transfer into a host-read buffer is followed by
// a barrier to the host, so the host sees it through map_buffer once the command buffer has finished.
#include "bxvk_internal.h"

namespace bxvk_detail {

namespace {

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

}  // namespace

void record_memory_barrier(VkCommandBuffer cb, VkPipelineStageFlags src_stages, VkAccessFlags src_access,
                           VkPipelineStageFlags dst_stages, VkAccessFlags dst_access) {
    VkMemoryBarrier barrier = {VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = src_access;
    barrier.dstAccessMask = dst_access;
    vkCmdPipelineBarrier(cb, src_stages, dst_stages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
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
        w.dstBinding = p->vk_bindings[i];
        w.descriptorCount = 1;
        w.descriptorType = kDescriptorTypes[p->kinds[i]];
        if (p->kinds[i] == kStorageBuffer || p->kinds[i] == kUniformBuffer) {
            const bool uniform = p->kinds[i] == kUniformBuffer;
            const uint64_t alignment =
                uniform ? limits.minUniformBufferOffsetAlignment : limits.minStorageBufferOffsetAlignment;
            const Resource* r = find_buffer(b, binding.resource);
            if (!r || r->mapped || binding.offset % alignment != 0 || binding.offset >= r->size ||
                !range_ok(binding.offset, binding.size, r->size)) {
                return BX_ERROR_INVALID_ARGUMENT;
            }
            uint64_t range = binding.size ? binding.size : r->size - binding.offset;
            if (range > (uniform ? limits.maxUniformBufferRange : limits.maxStorageBufferRange))
                return BX_ERROR_INVALID_ARGUMENT;
            buffer_infos[i] = {r->buffer, binding.offset, binding.size ? binding.size : VK_WHOLE_SIZE};
            w.pBufferInfo = &buffer_infos[i];
        } else {
            const Resource* r = find_image(b, binding.resource);
            if (!r) return BX_ERROR_INVALID_ARGUMENT;
            image_infos[i] = {VK_NULL_HANDLE, r->view, VK_IMAGE_LAYOUT_GENERAL};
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

    // SETS mode: the set is allocated and written before anything is recorded, so that a failed allocation
    // leaves the command buffer untouched; nothing after the allocation can fail.
    VkDescriptorSet set = VK_NULL_HANDLE;
    const bool push = b->desc.descriptors == BXVK_DESCRIPTORS_PUSH;
    if (!push && p->binding_count) {
        bx_result r = allocate_descriptor_set(b, *p, &set);
        if (r != BX_OK) return r;
        for (uint32_t i = 0; i < p->binding_count; ++i) writes[i].dstSet = set;
        vkUpdateDescriptorSets(b->desc.device, p->binding_count, writes, 0, nullptr);
    }

    record_job_barrier(cb);
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p->pipeline);
    if (p->binding_count) {
        if (push) {
            b->cmd_push_descriptor_set(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p->layout, 0, p->binding_count, writes);
        } else {
            vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p->layout, 0, 1, &set, 0, nullptr);
        }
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
    if (d->mapped) record_transfer_to_host(cb);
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
    if (d->mapped) record_transfer_to_host(cb);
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
    if (d->mapped) record_transfer_to_host(cb);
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

}  // namespace bxvk_detail
