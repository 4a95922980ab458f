/* bxvk_headless.h - a headless Vulkan device with a Brixel Vulkan backend on it, for tools and tests.
 *
 * C99 and C++. bxvk_headless_create makes a VkInstance (Vulkan 1.1), optionally with the Khronos
 * validation layer and a VK_EXT_debug_utils messenger, picks a physical device, creates a VkDevice with
 * one compute queue, the extensions of bxvk_required_device_extensions_for(mode) and the feature
 * shaderStorageImageWriteWithoutFormat (the passes write the R8 atlas without a format), a command pool,
 * and a bxvk_backend (brixel_vulkan.h) on that device, in descriptor mode `mode` (see below).
 *
 * Environment variables (read by bxvk_headless_create only):
 *  - BRIXEL_DEVICE_INDEX=N: use physical device N (as vkEnumeratePhysicalDevices orders them) instead of
 *    the first suitable one; creation fails when device N is unsuitable.
 *  - BRIXEL_SYNC_VALIDATION=1: with enable_validation, also enable synchronization validation
 *    (VkValidationFeaturesEXT); ignored without enable_validation.
 *  - BRIXEL_VK_DESCRIPTORS=push|sets: the backend's descriptor mode (bxvk_desc.descriptors) when
 *    desc.descriptor_sets is 0: BXVK_DESCRIPTORS_PUSH (also when unset or empty) or BXVK_DESCRIPTORS_SETS.
 *    Any other value fails creation. With `sets`, GPU-assisted validation
 *    (VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_GPU_ASSISTED_EXT) sees every descriptor.
 *
 * Descriptor sets (BXVK_DESCRIPTORS_SETS): bxvk_headless_submit_wait calls bxvk_recycle_descriptors once
 * the submitted command buffer has completed and no other command buffer from bxvk_headless_begin is still
 * being recorded; command buffers recorded with the headless backend by other means must be completed by
 * then too (or the caller recycles itself; see bxvk_recycle_descriptors).
 *
 * No global state: each bxvk_headless owns its instance, device and backend; several may coexist.
 * Threading: a bxvk_headless is not thread-safe; use it from one thread at a time. The validation
 * message counter alone is updated atomically (the layer may call back from any thread).
 */
#ifndef BXVK_HEADLESS_H
#define BXVK_HEADLESS_H

#include <stdint.h>

#include <vulkan/vulkan.h>

#include "brixel/brixel_backend.h"
#include "brixel_vulkan.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bxvk_headless bxvk_headless;

typedef struct bxvk_headless_desc {
    int enable_validation;  /* nonzero: enable VK_LAYER_KHRONOS_validation and count its messages */
    int verbose;            /* nonzero: print the chosen device and the reasons devices were skipped */
    int descriptor_sets;    /* nonzero: BXVK_DESCRIPTORS_SETS whatever BRIXEL_VK_DESCRIPTORS says; zero:
                               BRIXEL_VK_DESCRIPTORS decides (PUSH when unset) */
    void (*log)(void* log_user, const char* message);  /* the backend's bxvk_desc.log (NULL: stderr); the
                                                          headless helper's own lines go to stderr */
    void* log_user;
} bxvk_headless_desc;

/* Create the instance, device and backend. desc and out must not be NULL; *out is set only on success.
 * Every failure prints a one-line reason to stderr.
 * Errors: BX_ERROR_NULL_POINTER; BX_ERROR_INVALID_ARGUMENT (BRIXEL_VK_DESCRIPTORS is neither push nor
 * sets); BX_ERROR_UNSUPPORTED (no Vulkan 1.1 loader, validation requested but
 * VK_LAYER_KHRONOS_validation or VK_EXT_debug_utils missing, no suitable physical device: one with a
 * compute queue, Vulkan 1.1, VK_KHR_push_descriptor (PUSH mode only) and
 * shaderStorageImageWriteWithoutFormat, or BRIXEL_DEVICE_INDEX out of range or naming an unsuitable
 * device); BX_ERROR_OUT_OF_MEMORY;
 * BX_ERROR_BACKEND (another Vulkan failure). Validation messages emitted during creation are counted. */
bx_result bxvk_headless_create(const bxvk_headless_desc* desc, bxvk_headless** out);

/* Destroy the backend (which reports leaked resources), the device and the instance. Waits for the device
 * to be idle first. Command buffers from bxvk_headless_begin that were not submitted are freed. NULL is
 * ignored. */
void bxvk_headless_destroy(bxvk_headless* headless);

/* The backend on the headless device, owned by headless. NULL when headless is NULL. */
bxvk_backend* bxvk_headless_backend(bxvk_headless* headless);

/* Its function table (bxvk_table of the backend). NULL when headless is NULL. */
const bx_backend* bxvk_headless_table(bxvk_headless* headless);

/* Allocate a primary command buffer from the headless device's compute queue family and begin it
 * (ONE_TIME_SUBMIT): pass it as `command_list` to the table's cmd_* entries, then to
 * bxvk_headless_submit_wait. Returns VK_NULL_HANDLE when headless is NULL or Vulkan fails. */
VkCommandBuffer bxvk_headless_begin(bxvk_headless* headless);

/* End command_buffer (from bxvk_headless_begin, still recording), submit it to the queue, wait for it to
 * finish and free it. command_buffer is invalid afterwards, also on error. In BXVK_DESCRIPTORS_SETS mode
 * it then recycles the backend's descriptor sets when no other command buffer from bxvk_headless_begin
 * is outstanding (see the top of this file).
 * Errors: BX_ERROR_NULL_POINTER (headless or command_buffer NULL), BX_ERROR_BACKEND (Vulkan failed,
 * e.g. device lost). */
bx_result bxvk_headless_submit_wait(bxvk_headless* headless, VkCommandBuffer command_buffer);

/* The backend's descriptor mode (BXVK_DESCRIPTORS_PUSH when headless is NULL). */
bxvk_descriptors bxvk_headless_descriptors(const bxvk_headless* headless);

/* Number of WARNING or ERROR messages the validation layer (or loader) reported so far; 0 when
 * validation is off or headless is NULL. Each message was also printed to stderr. */
uint32_t bxvk_headless_validation_messages(const bxvk_headless* headless);

/* Name of the physical device in use, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)". Valid for the life of
 * headless; "" when headless is NULL. Never NULL. */
const char* bxvk_headless_device_name(const bxvk_headless* headless);

#ifdef __cplusplus
}
#endif

#endif /* BXVK_HEADLESS_H */
