// user_tracer.h - the consumer's own compute pipeline around user_trace.hlsl: its descriptor set layouts
// (set 0: rays and hits; set 1: Brixel's field), pipeline layout, pipeline, descriptor pool and sets. The
// field's descriptors point at the VkBuffers and VkImageView behind bx_get_trace_resources, found with
// bxvk_buffer and bxvk_image_view.
#pragma once

#include "gpu.h"

#include <brixel/brixel.h>

// The shader's push constants (trace_constants in user_trace.hlsl).
struct UserTraceConstants {
    uint32_t ray_count;
    uint32_t cascade_first;
    uint32_t cascade_last;
    uint32_t max_iterations;
};

struct UserTracer {
    VkShaderModule module = VK_NULL_HANDLE;
    VkDescriptorSetLayout ray_layout = VK_NULL_HANDLE;    // set 0
    VkDescriptorSetLayout field_layout = VK_NULL_HANDLE;  // set 1
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet ray_set = VK_NULL_HANDLE;
    VkDescriptorSet field_set = VK_NULL_HANDLE;
};

// Load the SPIR-V at spirv_path and create everything above. False (with a message) on failure.
bool user_tracer_create(Gpu& gpu, const char* spirv_path, UserTracer& tracer);
void user_tracer_destroy(Gpu& gpu, UserTracer& tracer);

// Point set 0 at the consumer's ray and hit buffers.
void user_tracer_bind_rays(Gpu& gpu, UserTracer& tracer, VkBuffer rays, VkBuffer hits);
// Point set 1 at the field of a context on `backend`. False when a resource is not the backend's.
bool user_tracer_bind_field(Gpu& gpu, UserTracer& tracer, bxvk_backend* backend, const bx_trace_resources& field);

// Record the dispatch (one thread per ray). Binds the pipeline, both sets and the constants every time:
// Brixel's own dispatches rebind the compute pipeline, set 0 and push constants.
void user_tracer_record(UserTracer& tracer, VkCommandBuffer cb, const UserTraceConstants& constants);
