// bxvk_pipelines.cpp - the Vulkan backend's pipelines (bxvk_internal.h): pipeline slots and the table's
// create_pipeline (set layout for push descriptors or for pool sets, push constant range, compute pipeline in the backend's
// cache) and destroy_pipeline.
#include <cstdio>
#include <new>

#include "bxvk_internal.h"

namespace bxvk_detail {

Pipeline* find_pipeline(bxvk_backend* b, bx_pipeline handle) {
    uint32_t index, generation;
    if (!split_handle(handle, &index, &generation) || index >= b->pipelines.size()) return nullptr;
    Pipeline& p = b->pipelines[index];
    if (!p.live || p.generation != generation) return nullptr;
    return &p;
}

namespace {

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

}  // namespace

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

bx_result create_pipeline(void* user, const bx_pipeline_desc* desc, bx_pipeline* out_pipeline) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || !desc || !out_pipeline || !desc->spirv) return BX_ERROR_NULL_POINTER;
    const bool push = b->desc.descriptors == BXVK_DESCRIPTORS_PUSH;
    if (desc->spirv_size == 0 || desc->spirv_size % 4 != 0 || desc->binding_count > BX_MAX_BINDINGS ||
        (push && desc->binding_count > b->max_push_descriptors) ||
        desc->push_constant_bytes > BX_MAX_PUSH_CONSTANT_BYTES ||
        desc->push_constant_bytes > b->properties.limits.maxPushConstantsSize || desc->push_constant_bytes % 4 != 0) {
        return BX_ERROR_INVALID_ARGUMENT;
    }
    // Binding i of the desc is Vulkan binding bx_spirv_binding(type, register) of set 0, where the embedded
    // SPIR-V (compiled with the register mapping of brixel_backend.h) declares it.
    VkDescriptorSetLayoutBinding bindings[BX_MAX_BINDINGS];
    DescriptorKind kinds[BX_MAX_BINDINGS];
    uint32_t per_kind[kDescriptorKinds] = {};
    for (uint32_t i = 0; i < desc->binding_count; ++i) {
        const bx_binding_layout& l = desc->bindings[i];
        if (!descriptor_kind(l.type, &kinds[i]) || l.shader_register >= BX_MAX_REGISTERS)
            return BX_ERROR_INVALID_ARGUMENT;
        for (uint32_t j = 0; j < i; ++j) {  // two bindings on one register would be one Vulkan binding
            if (bx_binding_register_class(desc->bindings[j].type) == bx_binding_register_class(l.type) &&
                desc->bindings[j].shader_register == l.shader_register) {
                return BX_ERROR_INVALID_ARGUMENT;
            }
        }
        ++per_kind[kinds[i]];
        bindings[i] = {};
        bindings[i].binding = bx_spirv_binding(l.type, l.shader_register);
        bindings[i].descriptorType = kDescriptorTypes[kinds[i]];
        bindings[i].descriptorCount = 1;
        bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }

    // One set (set 0) per pipeline layout: maxBoundDescriptorSets is at least 4 on every device, so only
    // the per-set and per-stage counts can be exceeded.
    const VkPhysicalDeviceLimits& limits = b->properties.limits;
    if (limits.maxBoundDescriptorSets < 1 ||
        per_kind[kStorageBuffer] > limits.maxPerStageDescriptorStorageBuffers ||
        per_kind[kStorageBuffer] > limits.maxDescriptorSetStorageBuffers ||
        per_kind[kUniformBuffer] > limits.maxPerStageDescriptorUniformBuffers ||
        per_kind[kUniformBuffer] > limits.maxDescriptorSetUniformBuffers ||
        per_kind[kStorageImage] > limits.maxPerStageDescriptorStorageImages ||
        per_kind[kStorageImage] > limits.maxDescriptorSetStorageImages ||
        per_kind[kSampledImage] > limits.maxPerStageDescriptorSampledImages ||
        per_kind[kSampledImage] > limits.maxDescriptorSetSampledImages ||
        desc->binding_count > limits.maxPerStageResources) {
        return BX_ERROR_UNSUPPORTED;
    }

    uint32_t index;
    if (!acquire_pipeline_slot(b, &index)) return BX_ERROR_OUT_OF_MEMORY;
    Pipeline& p = b->pipelines[index];
    VkDevice device = b->desc.device;

    VkDescriptorSetLayoutCreateInfo set_info = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.flags = push ? VkDescriptorSetLayoutCreateFlags(VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR) : 0u;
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
        log_vk(b->desc, "create_pipeline", vr);
        release_pipeline(b, index);
        return result_from_vk(vr);
    }
    p.live = true;
    p.binding_count = desc->binding_count;
    for (uint32_t i = 0; i < desc->binding_count; ++i) {
        p.kinds[i] = kinds[i];
        p.vk_bindings[i] = bindings[i].binding;
    }
    p.push_constant_bytes = desc->push_constant_bytes;
    for (uint32_t t = 0; t < kDescriptorKinds; ++t) p.descriptor_counts[t] = per_kind[t];
    *out_pipeline = make_handle(index, p.generation);
    return BX_OK;
}

void destroy_pipeline(void* user, bx_pipeline pipeline) {
    bxvk_backend* b = static_cast<bxvk_backend*>(user);
    if (!b || pipeline == 0) return;
    if (!find_pipeline(b, pipeline)) {
        bxvk_log(b->desc, "brixel_vulkan: destroy_pipeline: unknown handle 0x%llx ignored",
                     (unsigned long long)pipeline);
        return;
    }
    release_pipeline(b, uint32_t(pipeline & 0xffffffffu) - 1u);
}

}  // namespace bxvk_detail
