// The consumer's program: includes the headers by their package paths, checks that the library linked
// is the headers' version, then creates a context on a headless Vulkan device, records one update and
// destroys everything. Exit 0 on success; when no Vulkan device is usable it stops after the version
// check with a note (exit 0: the package, not the machine, is under test).
#include <brixel/brixel.h>
#include <brixel/brixel_vulkan.h>
#include <brixel/bxvk_headless.h>

#include <cstdio>

int main()
{
    if (bx_version() != BX_VERSION) {
        std::fprintf(stderr, "library version 0x%x, headers 0x%x\n", bx_version(), BX_VERSION);
        return 1;
    }
    std::printf("brixel %u.%u.%u\n", BX_VERSION_MAJOR, BX_VERSION_MINOR, BX_VERSION_PATCH);
    bxvk_headless_desc hd = {1, 0};
    bxvk_headless* headless = nullptr;
    if (bxvk_headless_create(&hd, &headless) != BX_OK) {
        std::printf("no usable Vulkan device: version check only\n");
        return 0;
    }
    bx_context_desc desc;
    bx_context_desc_defaults(&desc);
    desc.backend = bxvk_headless_table(headless);
    bx_context* ctx = nullptr;
    char message[256] = {0};
    bx_result r = bx_context_create(&desc, &ctx, message, sizeof message);
    if (r == BX_OK) {
        VkCommandBuffer cb = bxvk_headless_begin(headless);
        r = bx_update(ctx, cb);
        if (r == BX_OK) r = bxvk_headless_submit_wait(headless, cb);
        if (r != BX_OK) std::fprintf(stderr, "update: %s: %s\n", bx_result_name(r), bx_context_last_error(ctx));
        bx_context_destroy(ctx);
    } else {
        std::fprintf(stderr, "bx_context_create: %s: %s\n", bx_result_name(r), message);
    }
    const unsigned messages = bxvk_headless_validation_messages(headless);
    bxvk_headless_destroy(headless);
    if (messages) std::fprintf(stderr, "%u validation messages\n", messages);
    return r == BX_OK && messages == 0 ? 0 : 1;
}
