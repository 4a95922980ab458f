// bxvk_descriptors.cpp - the descriptor pools of BXVK_DESCRIPTORS_SETS mode (bxvk_internal.h): one set per
// dispatch from a growing list of pools, bxvk_recycle_descriptors (reset every pool), the pools' teardown.
#include <new>

#include "bxvk_internal.h"

namespace bxvk_detail {

namespace {

bool fits(const DescriptorPool& pool, const Pipeline& p) {
    if (pool.sets_left == 0) return false;
    for (uint32_t t = 0; t < kDescriptorKinds; ++t) {
        if (p.descriptor_counts[t] > pool.descriptors_left[t]) return false;
    }
    return true;
}

void take(DescriptorPool& pool, const Pipeline& p) {
    --pool.sets_left;
    for (uint32_t t = 0; t < kDescriptorKinds; ++t) pool.descriptors_left[t] -= p.descriptor_counts[t];
}

void refill(DescriptorPool& pool) {
    pool.sets_left = BXVK_DESCRIPTOR_SETS_PER_POOL;
    for (uint32_t t = 0; t < kDescriptorKinds; ++t) pool.descriptors_left[t] = kPoolDescriptors[t];
}

// Appends a new, empty pool to b->descriptor_pools.
bx_result add_pool(bxvk_backend* b) {
    try {
        b->descriptor_pools.reserve(b->descriptor_pools.size() + 1);
    } catch (const std::bad_alloc&) {
        return BX_ERROR_OUT_OF_MEMORY;
    }
    VkDescriptorPoolSize sizes[kDescriptorKinds];
    for (uint32_t t = 0; t < kDescriptorKinds; ++t) sizes[t] = {kDescriptorTypes[t], kPoolDescriptors[t]};
    VkDescriptorPoolCreateInfo info = {VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = BXVK_DESCRIPTOR_SETS_PER_POOL;  // no FREE_DESCRIPTOR_SET_BIT: sets are only reset together
    info.poolSizeCount = kDescriptorKinds;
    info.pPoolSizes = sizes;
    DescriptorPool pool;
    VkResult vr = vkCreateDescriptorPool(b->desc.device, &info, nullptr, &pool.pool);
    if (vr != VK_SUCCESS) {
        log_vk(b->desc, "vkCreateDescriptorPool", vr);
        return result_from_vk(vr);
    }
    refill(pool);
    b->descriptor_pools.push_back(pool);  // capacity reserved above: cannot throw
    return BX_OK;
}

}  // namespace

// A set of p's layout from the first pool, at or after current_pool, with room for it (a new pool when
// none has). The pools' own accounting normally keeps vkAllocateDescriptorSets from failing for lack of
// room; when it fails so anyway (VK_ERROR_OUT_OF_POOL_MEMORY, VK_ERROR_FRAGMENTED_POOL), the pool counts as
// full and the next one is tried.
bx_result allocate_descriptor_set(bxvk_backend* b, const Pipeline& p, VkDescriptorSet* out_set) {
    VkDescriptorSetAllocateInfo alloc = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &p.set_layout;
    for (;;) {
        while (b->current_pool < b->descriptor_pools.size() && !fits(b->descriptor_pools[b->current_pool], p)) {
            ++b->current_pool;
        }
        const bool fresh = b->current_pool == b->descriptor_pools.size();
        if (fresh) {
            bx_result r = add_pool(b);
            if (r != BX_OK) return r;
        }
        DescriptorPool& pool = b->descriptor_pools[b->current_pool];
        alloc.descriptorPool = pool.pool;
        VkResult vr = vkAllocateDescriptorSets(b->desc.device, &alloc, out_set);
        if (vr == VK_SUCCESS) {
            take(pool, p);
            return BX_OK;
        }
        if ((vr != VK_ERROR_OUT_OF_POOL_MEMORY && vr != VK_ERROR_FRAGMENTED_POOL) || fresh) {
            log_vk(b->desc, "vkAllocateDescriptorSets", vr);
            return vr == VK_ERROR_OUT_OF_POOL_MEMORY || vr == VK_ERROR_FRAGMENTED_POOL ? BX_ERROR_OUT_OF_MEMORY
                                                                                        : result_from_vk(vr);
        }
        pool.sets_left = 0;  // full after all; try the next pool
    }
}

void destroy_descriptor_pools(bxvk_backend* b) {
    for (const DescriptorPool& pool : b->descriptor_pools) {
        vkDestroyDescriptorPool(b->desc.device, pool.pool, nullptr);
    }
    b->descriptor_pools.clear();
    b->current_pool = 0;
}

}  // namespace bxvk_detail

using namespace bxvk_detail;

bx_result bxvk_recycle_descriptors(bxvk_backend* backend) {
    if (!backend) return BX_ERROR_NULL_POINTER;
    for (DescriptorPool& pool : backend->descriptor_pools) {
        vkResetDescriptorPool(backend->desc.device, pool.pool, 0);  // always VK_SUCCESS
        refill(pool);
    }
    backend->current_pool = 0;
    return BX_OK;
}

uint32_t bxvk_descriptor_pool_count(const bxvk_backend* backend) {
    return backend ? uint32_t(backend->descriptor_pools.size()) : 0u;
}
