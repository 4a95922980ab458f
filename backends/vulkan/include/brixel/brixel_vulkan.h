/* brixel_vulkan.h - the Vulkan backend of Brixel: implements the bx_backend table (brixel_backend.h)
 * on a VkDevice that the caller owns.
 *
 * C99 and C++. One bxvk_backend per (device, queue); it owns every Vulkan object it creates (buffers,
 * images, memory, pipelines, a pipeline cache, a command pool for its own synchronous submits, a
 * timestamp query pool and a staging buffer) and frees them in bxvk_destroy. No global state: any
 * number of backends may coexist, on one device or on several.
 *
 * Command lists: every cmd_* entry of the table takes `command_list` = a VkCommandBuffer in the
 * recording state, allocated from a pool of `queue_family` (see bxvk_desc), outside a render pass.
 * The caller submits it to `queue` (or another queue of the same family).
 *
 * Synchronisation inside Brixel's work: before every job (dispatch, copy, fill, update) the backend
 * records one global VkMemoryBarrier from (COMPUTE_SHADER | TRANSFER; SHADER_WRITE | TRANSFER_WRITE) to
 * (COMPUTE_SHADER | TRANSFER | DRAW_INDIRECT; SHADER_READ | SHADER_WRITE | TRANSFER_READ | TRANSFER_WRITE |
 * INDIRECT_COMMAND_READ). Because a pipeline barrier orders against everything earlier in submission
 * order on the queue, this also orders a job after Brixel jobs of earlier command lists. The caller
 * inserts its own barrier between Brixel's last job and its own shaders that read Brixel's resources
 * (from COMPUTE_SHADER | TRANSFER; SHADER_WRITE | TRANSFER_WRITE: an update can end with copies), and
 * between its own writes and Brixel jobs that read them.
 *
 * Resource states: buffers need no layout. Images are 3D VK_FORMAT_R8_UNORM, usage STORAGE | SAMPLED |
 * TRANSFER_SRC | TRANSFER_DST, and stay in VK_IMAGE_LAYOUT_GENERAL for their whole life (bind their
 * view with that layout in your own descriptors).
 *
 * Table entries, beyond brixel_backend.h:
 *  - Handles are (generation << 32 | slot + 1): a destroyed handle is never accepted again.
 *  - create_buffer: device-local, usage STORAGE_BUFFER | UNIFORM_BUFFER | TRANSFER_SRC | TRANSFER_DST, plus
 *    INDIRECT_BUFFER for BX_BUFFER_USAGE_INDIRECT. Unknown usage bits: BX_ERROR_INVALID_ARGUMENT.
 *  - create_image: submits the layout transition and waits for it.
 *  - create_pipeline: one descriptor set layout (set 0; desc.bindings[i] at binding
 *    bx_spirv_binding(type, shader_register), the register mapping of brixel_backend.h, as STORAGE_BUFFER
 *    (buffer SRV and UAV), SAMPLED_IMAGE (texture SRV), STORAGE_IMAGE (texture UAV) or UNIFORM_BUFFER
 *    (constant buffer); with the push flag in BXVK_DESCRIPTORS_PUSH mode, without it in BXVK_DESCRIPTORS_SETS
 *    mode), one push constant range of push_constant_bytes (none when 0), entry point "main", the backend's
 *    VkPipelineCache. structure_stride is not used (the SPIR-V carries the array stride).
 *    BX_ERROR_INVALID_ARGUMENT for a bad desc (SPIR-V size not a positive multiple of 4, more than
 *    BX_MAX_BINDINGS bindings, unknown binding type, a register >= BX_MAX_REGISTERS or two bindings on one
 *    register of a class, push_constant_bytes over 128 or maxPushConstantsSize
 *    or not a multiple of 4, in PUSH mode more bindings than maxPushDescriptors); BX_ERROR_UNSUPPORTED
 *    when the bindings exceed the device's per-stage / per-set descriptor limits.
 *  - cmd_dispatch binds the job's resources with vkCmdPushDescriptorSetKHR (PUSH mode), or (SETS mode)
 *    allocates a descriptor set from the backend's descriptor pools, writes it with vkUpdateDescriptorSets
 *    and binds it with vkCmdBindDescriptorSets. Such a set lives until bxvk_recycle_descriptors or
 *    bxvk_destroy; see there for when the caller may recycle. A pool holds
 *    BXVK_DESCRIPTOR_SETS_PER_POOL sets; when the pools are full the backend creates another one.
 *  - cmd_dispatch, cmd_copy_buffer, cmd_fill_buffer, cmd_update_buffer validate everything before recording
 *    and record nothing on error: BX_ERROR_NULL_POINTER (command_list, desc, or push_constants when the
 *    pipeline has constants), BX_ERROR_OUT_OF_MEMORY (SETS mode: no descriptor set or pool could be
 *    allocated), BX_ERROR_BACKEND (SETS mode: another Vulkan failure creating a pool or a set),
 *    BX_ERROR_INVALID_ARGUMENT (unknown or destroyed handle, a buffer where an
 *    image is bound or the reverse, binding count different from the pipeline's, a group count over
 *    maxComputeWorkGroupCount of its dimension, a misaligned offset (minStorageBufferOffsetAlignment, for a
 *    constant buffer minUniformBufferOffsetAlignment), a range outside the buffer, a binding range over
 *    maxStorageBufferRange (constant buffer: maxUniformBufferRange), an indirect buffer created without BX_BUFFER_USAGE_INDIRECT,
 *    overlapping copy regions). A zero group count records an empty dispatch; a zero size copy/fill/update
 *    records nothing and returns BX_OK. Group counts read by an indirect dispatch cannot be checked: they
 *    must be within maxComputeWorkGroupCount. cmd_update_buffer takes any size (split into 64 KiB updates).
 *  - cmd_timestamp resets its slot and writes it at BOTTOM_OF_PIPE. read_timestamps returns
 *    BX_ERROR_INVALID_ARGUMENT when a slot in the range holds no timestamp (never written, or the command
 *    list was not submitted). Nanoseconds are ticks * timestampPeriod, on the device's own time base.
 *  - read_buffer and read_image wait for the queue to be idle and copy through a staging buffer (at most
 *    32 MiB at a time), so they see every job submitted to `queue` before the call. read_image moves the
 *    image to TRANSFER_SRC_OPTIMAL for its copy and back to GENERAL inside its own submit.
 *  - destroy_resource / destroy_pipeline ignore 0 and print a warning for unknown handles.
 *
 * Threading: a backend is not thread-safe. Call it (and the table it returns) from one thread at a
 * time. Functions that submit work (bxvk_create, create_image, read_buffer, read_image, bxvk_upload,
 * bxvk_destroy) use `queue`; the caller must not use that queue from another thread meanwhile
 * (Vulkan requires external synchronisation of a VkQueue).
 *
 * Descriptor modes (bxvk_desc.descriptors):
 *  - BXVK_DESCRIPTORS_PUSH (0, the default): every dispatch pushes its descriptors into the command buffer
 *    (VK_KHR_push_descriptor). Nothing outlives the recording; no pools.
 *  - BXVK_DESCRIPTORS_SETS: ordinary descriptor sets from backend-owned pools, for devices or renderers
 *    without VK_KHR_push_descriptor and for tools that do not track push descriptors (the validation
 *    layer's GPU-assisted validation in version 1.3.239). The device then needs no extension at all.
 *    The caller must call bxvk_recycle_descriptors from time to time (e.g. once per frame, after the
 *    fence of the oldest frame in flight), or the pools grow without bound.
 */
#ifndef BRIXEL_VULKAN_H
#define BRIXEL_VULKAN_H

#include <stdint.h>

#include <vulkan/vulkan.h>

#include "brixel/brixel_backend.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bxvk_backend bxvk_backend;

/* How cmd_dispatch binds a job's resources (see "Descriptor modes" above). */
typedef enum bxvk_descriptors {
    BXVK_DESCRIPTORS_PUSH = 0, /* vkCmdPushDescriptorSetKHR; needs VK_KHR_push_descriptor */
    BXVK_DESCRIPTORS_SETS = 1  /* descriptor sets from backend-owned pools; needs bxvk_recycle_descriptors */
} bxvk_descriptors;

/* Descriptor sets per backend descriptor pool (BXVK_DESCRIPTORS_SETS): one dispatch takes one set. */
#define BXVK_DESCRIPTOR_SETS_PER_POOL 256u

/* What the backend runs on. All handles are owned by the caller and must outlive the backend. */
typedef struct bxvk_desc {
    VkInstance instance;              /* required; created with apiVersion >= VK_API_VERSION_1_1 */
    VkPhysicalDevice physical_device; /* required; the device's physical device, Vulkan >= 1.1 */
    VkDevice device;                  /* required; created from physical_device with every extension of
                                         bxvk_required_device_extensions_for(descriptors) enabled, and
                                         the feature shaderStorageImageWriteWithoutFormat when the Brixel
                                         passes that write the atlas will run on it */
    VkQueue queue;                    /* required; a queue of queue_family from device; used by the
                                         backend's own synchronous submits (see Threading above) */
    uint32_t queue_family;            /* index of the queue family of `queue`; it must support COMPUTE */
    bxvk_descriptors descriptors;     /* how dispatches bind resources; 0 (zero-initialised desc) =
                                         BXVK_DESCRIPTORS_PUSH */
    /* Optional: where the backend reports why a call failed (a Vulkan error, a rejected handle) and, in
     * bxvk_destroy, what was not destroyed: one line per message, without a newline, passed with
     * log_user, on the thread of the call. NULL: the lines go to stderr. */
    void (*log)(void* log_user, const char* message);
    void* log_user;
} bxvk_desc;

/* Device extensions the VkDevice must have been created with in BXVK_DESCRIPTORS_PUSH mode (the
 * default): VK_KHR_push_descriptor. Same as bxvk_required_device_extensions_for(BXVK_DESCRIPTORS_PUSH).
 * Returns a static array of `*count` extension names, never NULL; count may be NULL.
 * Thread-safe (pure). */
const char* const* bxvk_required_device_extensions(uint32_t* count);

/* Device extensions the VkDevice must have been created with for descriptor mode `mode`:
 * VK_KHR_push_descriptor for BXVK_DESCRIPTORS_PUSH, none (*count = 0) for BXVK_DESCRIPTORS_SETS and for
 * unknown modes (bxvk_create rejects those). Returns a static array of `*count` extension names, never
 * NULL; count may be NULL. Thread-safe (pure). */
const char* const* bxvk_required_device_extensions_for(bxvk_descriptors mode, uint32_t* count);

/* Create a backend on the caller's device. desc and out must not be NULL; *out is set only on success.
 * Errors: BX_ERROR_NULL_POINTER (desc, out or a required handle is NULL), BX_ERROR_INVALID_ARGUMENT
 * (desc->descriptors is not a bxvk_descriptors value), BX_ERROR_UNSUPPORTED (Vulkan < 1.1, in PUSH mode
 * the push descriptor extension is not enabled, queue_family lacks COMPUTE or is out of range,
 * R8_UNORM 3D images lack STORAGE or SAMPLED support), BX_ERROR_OUT_OF_MEMORY, BX_ERROR_BACKEND (another
 * Vulkan failure). No descriptor pool is created here: SETS mode creates the first at the first
 * dispatch. On error a reason goes to desc->log (stderr without one). Submits one command buffer to the
 * queue and waits for it (to reset the timestamp query pool). */
bx_result bxvk_create(const bxvk_desc* desc, bxvk_backend** out);

/* Destroy a backend and every Vulkan object it created (descriptor pools included). Resources and
 * pipelines that were not destroyed through the table are destroyed too, and their count is reported
 * through desc->log (stderr without one). Imported buffers are forgotten, never destroyed. Waits for the queue to be idle first; the caller must not have command
 * buffers that reference the backend's objects pending on another queue. NULL is ignored.
 * The bx_backend table of this backend is invalid afterwards. */
void bxvk_destroy(bxvk_backend* backend);

/* The backend's function table (version BX_BACKEND_VERSION, user = backend), valid until bxvk_destroy.
 * cmd_timestamp and read_timestamps are NULL when the queue family has no timestamp support
 * (caps.timestamps == 0). Returns NULL when backend is NULL. */
const bx_backend* bxvk_table(bxvk_backend* backend);

/* Wrap a caller-owned buffer as a bx_resource, e.g. a mesh's vertex or index buffer for
 * bx_instance_desc. The buffer must have been created on the backend's device with usage
 * STORAGE_BUFFER (to be bound to passes; UNIFORM_BUFFER to be bound as a constant buffer), plus
 * TRANSFER_SRC / TRANSFER_DST / INDIRECT_BUFFER for the jobs that need them (a bx_trace scratch buffer:
 * STORAGE_BUFFER | INDIRECT_BUFFER | TRANSFER_DST; the backend cannot check imported usage, validation
 * layers will); `size` (bytes,
 * > 0) must not exceed the buffer's size. destroy_resource on the handle forgets it and leaves the
 * VkBuffer alive; the caller destroys the VkBuffer after that (or after bxvk_destroy).
 * Returns 0 when backend is NULL, buffer is VK_NULL_HANDLE, size is 0, or host memory runs out. */
bx_resource bxvk_import_buffer(bxvk_backend* backend, VkBuffer buffer, VkDeviceSize size);

/* The VkBuffer of a buffer resource (created or imported), for binding it in the caller's own
 * descriptors. VK_NULL_HANDLE when backend is NULL or the handle is not a live buffer of this backend. */
VkBuffer bxvk_buffer(bxvk_backend* backend, bx_resource buffer);

/* The VkImageView (3D, R8_UNORM, whole image, layout VK_IMAGE_LAYOUT_GENERAL) of an image resource.
 * VK_NULL_HANDLE when backend is NULL or the handle is not a live image of this backend. */
VkImageView bxvk_image_view(bxvk_backend* backend, bx_resource image);

/* Copy `size` bytes from host memory `data` into `buffer` at byte `offset`, through a staging buffer,
 * and wait until the copy finished (for tools and tests; slow). offset and size must be multiples of 4,
 * size > 0 and offset + size <= the buffer's size; the buffer must allow TRANSFER_DST (created buffers
 * always do). Waits for the queue to be idle first, so it sees and does not race any earlier work.
 * Errors: BX_ERROR_NULL_POINTER (backend or data NULL), BX_ERROR_INVALID_ARGUMENT (unknown handle,
 * range or alignment; nothing is copied), BX_ERROR_OUT_OF_MEMORY (staging buffer), BX_ERROR_BACKEND.
 * Uploads over 32 MiB go in several submits; after a Vulkan failure part of the range may be written. */
bx_result bxvk_upload(bxvk_backend* backend, bx_resource buffer, uint64_t offset, const void* data,
                      uint64_t size);

/* BXVK_DESCRIPTORS_SETS: make every descriptor set that cmd_dispatch allocated so far free for reuse
 * (vkResetDescriptorPool on each of the backend's pools; the pools are kept, so a steady workload stops
 * creating pools). Contract: call it only when no command buffer that recorded a cmd_dispatch of this
 * backend since the previous recycle (or since bxvk_create) is pending execution: each has completed
 * (its fence signalled, or vkQueueWaitIdle / vkDeviceWaitIdle returned after its submission), or was
 * never submitted and will not be (freed or reset). Such command buffers must not be submitted after
 * the call: the sets they bind are reset. The backend cannot tell when this holds, so it never recycles
 * by itself, not even in its own waiting calls (read_buffer, read_image, bxvk_upload wait for `queue`,
 * but a command buffer recorded and not yet submitted may still use its sets); bxvk_destroy frees the
 * pools after waiting for the queue to be idle.
 * Returns BX_OK (also in BXVK_DESCRIPTORS_PUSH mode, where there is nothing to recycle and it does
 * nothing); BX_ERROR_NULL_POINTER when backend is NULL. Not thread-safe: like the table's entries, call
 * it from the thread that uses the backend, never while another thread records a dispatch of it. */
bx_result bxvk_recycle_descriptors(bxvk_backend* backend);

/* Number of descriptor pools the backend holds (each of BXVK_DESCRIPTOR_SETS_PER_POOL sets), for tests
 * and memory accounting: 0 in BXVK_DESCRIPTORS_PUSH mode and before the first dispatch, and 0 when
 * backend is NULL. Recycling keeps the pools; only bxvk_destroy frees them. */
uint32_t bxvk_descriptor_pool_count(const bxvk_backend* backend);

#ifdef __cplusplus
}
#endif

#endif /* BRIXEL_VULKAN_H */
