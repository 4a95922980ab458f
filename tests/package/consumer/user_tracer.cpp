// user_tracer.cpp - implements user_tracer.h.
#include "user_tracer.h"

#include <cstdio>
#include <vector>

namespace {

constexpr uint32_t kGroupSize = 64;  // numthreads of user_trace.hlsl

std::vector<uint32_t> read_spirv(const char* path)
{
    std::vector<uint32_t> words;
    FILE* f = std::fopen(path, "rb");
    if (!f) return words;
    std::fseek(f, 0, SEEK_END);
    const long bytes = std::ftell(f);
    std::fseek(f, 0, SEEK_SET);
    if (bytes > 0 && bytes % 4 == 0) {
        words.resize(size_t(bytes) / 4);
        if (std::fread(words.data(), 4, words.size(), f) != words.size()) words.clear();
    }
    std::fclose(f);
    return words;
}

VkDescriptorSetLayoutBinding binding(uint32_t index, VkDescriptorType type)
{
    VkDescriptorSetLayoutBinding b = {};
    b.binding = index;
    b.descriptorType = type;
    b.descriptorCount = 1;
    b.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    return b;
}

VkDescriptorSetLayout set_layout(Gpu& gpu, const std::vector<VkDescriptorSetLayoutBinding>& bindings)
{
    VkDescriptorSetLayoutCreateInfo info = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    info.bindingCount = uint32_t(bindings.size());
    info.pBindings = bindings.data();
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    if (vkCreateDescriptorSetLayout(gpu.device, &info, nullptr, &layout) != VK_SUCCESS) return VK_NULL_HANDLE;
    return layout;
}

VkWriteDescriptorSet buffer_write(VkDescriptorSet set, uint32_t index, const VkDescriptorBufferInfo* info)
{
    VkWriteDescriptorSet w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set;
    w.dstBinding = index;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w.pBufferInfo = info;
    return w;
}

}  // namespace

bool user_tracer_create(Gpu& gpu, const char* spirv_path, UserTracer& t)
{
    const std::vector<uint32_t> code = read_spirv(spirv_path);
    if (code.empty()) {
        std::fprintf(stderr, "cannot read %s\n", spirv_path);
        return false;
    }
    VkShaderModuleCreateInfo module_info = {VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    module_info.codeSize = code.size() * 4;
    module_info.pCode = code.data();
    if (vkCreateShaderModule(gpu.device, &module_info, nullptr, &t.module) != VK_SUCCESS) return false;

    // Texture3D<float> is a sampled image read with Load (no sampler); StructuredBuffer and
    // RWStructuredBuffer are storage buffers.
    t.ray_layout = set_layout(gpu, {binding(0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER), binding(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER)});
    t.field_layout = set_layout(gpu, {binding(0, VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE), binding(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER),
                                      binding(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER), binding(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER),
                                      binding(4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER)});
    if (!t.ray_layout || !t.field_layout) return false;
    const VkDescriptorSetLayout sets[2] = {t.ray_layout, t.field_layout};
    VkPushConstantRange push = {VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(UserTraceConstants)};
    VkPipelineLayoutCreateInfo layout_info = {VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 2;
    layout_info.pSetLayouts = sets;
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push;
    if (vkCreatePipelineLayout(gpu.device, &layout_info, nullptr, &t.layout) != VK_SUCCESS) return false;

    VkComputePipelineCreateInfo pipeline_info = {VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    pipeline_info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    pipeline_info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pipeline_info.stage.module = t.module;
    pipeline_info.stage.pName = "main";
    pipeline_info.layout = t.layout;
    if (vkCreateComputePipelines(gpu.device, VK_NULL_HANDLE, 1, &pipeline_info, nullptr, &t.pipeline) != VK_SUCCESS) {
        return false;
    }

    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 6}, {VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, 1}};
    VkDescriptorPoolCreateInfo pool_info = {VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = 2;
    pool_info.poolSizeCount = 2;
    pool_info.pPoolSizes = sizes;
    if (vkCreateDescriptorPool(gpu.device, &pool_info, nullptr, &t.pool) != VK_SUCCESS) return false;
    VkDescriptorSetAllocateInfo alloc = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = t.pool;
    alloc.descriptorSetCount = 2;
    alloc.pSetLayouts = sets;
    VkDescriptorSet allocated[2];
    if (vkAllocateDescriptorSets(gpu.device, &alloc, allocated) != VK_SUCCESS) return false;
    t.ray_set = allocated[0];
    t.field_set = allocated[1];
    return true;
}

void user_tracer_destroy(Gpu& gpu, UserTracer& t)
{
    if (t.pool) vkDestroyDescriptorPool(gpu.device, t.pool, nullptr);  // frees the sets
    if (t.pipeline) vkDestroyPipeline(gpu.device, t.pipeline, nullptr);
    if (t.layout) vkDestroyPipelineLayout(gpu.device, t.layout, nullptr);
    if (t.field_layout) vkDestroyDescriptorSetLayout(gpu.device, t.field_layout, nullptr);
    if (t.ray_layout) vkDestroyDescriptorSetLayout(gpu.device, t.ray_layout, nullptr);
    if (t.module) vkDestroyShaderModule(gpu.device, t.module, nullptr);
    t = UserTracer();
}

void user_tracer_bind_rays(Gpu& gpu, UserTracer& t, VkBuffer rays, VkBuffer hits)
{
    const VkDescriptorBufferInfo infos[2] = {{rays, 0, VK_WHOLE_SIZE}, {hits, 0, VK_WHOLE_SIZE}};
    const VkWriteDescriptorSet writes[2] = {buffer_write(t.ray_set, 0, &infos[0]), buffer_write(t.ray_set, 1, &infos[1])};
    vkUpdateDescriptorSets(gpu.device, 2, writes, 0, nullptr);
}

bool user_tracer_bind_field(Gpu& gpu, UserTracer& t, bxvk_backend* backend, const bx_trace_resources& field)
{
    // The atlas stays in VK_IMAGE_LAYOUT_GENERAL for its whole life (brixel_vulkan.h).
    VkDescriptorImageInfo atlas = {VK_NULL_HANDLE, bxvk_image_view(backend, field.atlas), VK_IMAGE_LAYOUT_GENERAL};
    const VkDescriptorBufferInfo buffers[4] = {{bxvk_buffer(backend, field.cascades), 0, VK_WHOLE_SIZE},
                                               {bxvk_buffer(backend, field.voxel_map), 0, VK_WHOLE_SIZE},
                                               {bxvk_buffer(backend, field.brick_aabbs), 0, VK_WHOLE_SIZE},
                                               {bxvk_buffer(backend, field.tree), 0, VK_WHOLE_SIZE}};
    if (!atlas.imageView) return false;
    for (const VkDescriptorBufferInfo& b : buffers) {
        if (!b.buffer) return false;
    }
    VkWriteDescriptorSet writes[5];
    writes[0] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[0].dstSet = t.field_set;
    writes[0].dstBinding = 0;
    writes[0].descriptorCount = 1;
    writes[0].descriptorType = VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE;
    writes[0].pImageInfo = &atlas;
    for (uint32_t i = 0; i < 4; ++i) writes[1 + i] = buffer_write(t.field_set, 1 + i, &buffers[i]);
    vkUpdateDescriptorSets(gpu.device, 5, writes, 0, nullptr);
    return true;
}

void user_tracer_record(UserTracer& t, VkCommandBuffer cb, const UserTraceConstants& constants)
{
    const VkDescriptorSet sets[2] = {t.ray_set, t.field_set};
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, t.pipeline);
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, t.layout, 0, 2, sets, 0, nullptr);
    vkCmdPushConstants(cb, t.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof constants, &constants);
    vkCmdDispatch(cb, (constants.ray_count + kGroupSize - 1) / kGroupSize, 1, 1);
}
