/* bake_and_trace.c - the smallest complete use of Brixel, in C99: create a context on the Vulkan
 * backend, add one instance (a unit quad), record the bake, trace one ray, read the hit.
 * Built by the project (docs/examples/CMakeLists.txt) and run by ctest, so this sample cannot drift.
 * Returns 0 when the ray hits the quad where it should. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <brixel/brixel.h>
#include "brixel/brixel_vulkan.h"
#include "brixel/bxvk_headless.h"

#define CHECK(call)                                                          \
    do {                                                                     \
        bx_result r_ = (call);                                               \
        if (r_ != BX_OK) {                                                   \
            fprintf(stderr, "%s failed: %s\n", #call, bx_result_name(r_));   \
            return 1;                                                        \
        }                                                                    \
    } while (0)

static int run(bxvk_headless* gpu)
{
    const bx_backend* backend = bxvk_headless_table(gpu);
    bxvk_backend* vk = bxvk_headless_backend(gpu);

    /* A quad in the plane z = 0, 2 x 2 world units, as two triangles. */
    const float vertices[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    const uint32_t indices[] = {0, 1, 2, 0, 2, 3};
    bx_buffer_desc vb_desc = {sizeof vertices, BX_BUFFER_USAGE_STORAGE, "quad vertices"};
    bx_buffer_desc ib_desc = {sizeof indices, BX_BUFFER_USAGE_STORAGE, "quad indices"};
    bx_resource vb, ib;
    CHECK(backend->create_buffer(backend->user, &vb_desc, &vb));
    CHECK(backend->create_buffer(backend->user, &ib_desc, &ib));
    CHECK(bxvk_upload(vk, vb, 0, vertices, sizeof vertices));
    CHECK(bxvk_upload(vk, ib, 0, indices, sizeof indices));

    /* One static cascade of 64^3 voxels of 0.05 world units around the origin. */
    bx_context_desc desc;
    bx_context_desc_defaults(&desc);
    desc.backend = backend;
    desc.cascades[0].voxel_size = 0.05f;
    desc.max_bricks_per_update = 4096;
    desc.atlas_brick_capacity = 4096;
    bx_context* ctx = NULL;
    char message[256];
    CHECK(bx_context_create(&desc, &ctx, message, sizeof message));

    bx_instance_desc inst;
    memset(&inst, 0, sizeof inst);
    inst.flags = BX_INSTANCE_STATIC;
    inst.vertex_buffer = vb;
    inst.vertex_stride = 12;
    inst.vertex_count = 4;
    inst.vertex_format = BX_VERTEX_FORMAT_FLOAT3;
    inst.index_buffer = ib;
    inst.index_format = BX_INDEX_FORMAT_UINT32;
    inst.triangle_count = 2;
    const float identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    memcpy(inst.transform, identity, sizeof identity);
    const float lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 0};
    memcpy(inst.aabb_min, lo, sizeof lo);
    memcpy(inst.aabb_max, hi, sizeof hi);
    bx_instance_id id;
    CHECK(bx_instance_create(ctx, &inst, &id));

    /* Record the bake into a command buffer and submit it. */
    VkCommandBuffer cmd = bxvk_headless_begin(gpu);
    CHECK(bx_update(ctx, cmd));
    CHECK(bxvk_headless_submit_wait(gpu, cmd));

    /* Trace one ray straight down onto the quad from z = 1 (along voxel edges: x and y are on the grid). */
    bx_ray ray;
    memset(&ray, 0, sizeof ray);
    ray.origin.x = 0.3f;
    ray.origin.y = -0.2f;
    ray.origin.z = 1.0f;
    ray.direction.z = -1.0f;
    ray.t_max = 2.0f;
    bx_buffer_desc rays_desc = {sizeof ray, BX_BUFFER_USAGE_STORAGE, "rays"};
    bx_buffer_desc hits_desc = {sizeof(bx_hit), BX_BUFFER_USAGE_STORAGE | BX_BUFFER_USAGE_READBACK, "hits"};
    bx_resource rays, hits;
    CHECK(backend->create_buffer(backend->user, &rays_desc, &rays));
    CHECK(backend->create_buffer(backend->user, &hits_desc, &hits));
    CHECK(bxvk_upload(vk, rays, 0, &ray, sizeof ray));
    bx_trace_desc trace = {NULL, rays, hits, 1, 0, 0, 512};
    cmd = bxvk_headless_begin(gpu);
    trace.command_list = cmd;
    CHECK(bx_trace(ctx, &trace));
    CHECK(bxvk_headless_submit_wait(gpu, cmd));
    bx_hit hit;
    CHECK(backend->read_buffer(backend->user, hits, 0, sizeof hit, &hit));

    bx_update_stats stats;
    CHECK(bx_read_stats(ctx, &stats));
    printf("bricks %u, hit t = %.4f (expected 1), normal (%.3f %.3f %.3f)\n", stats.bricks_in_use, hit.t,
           hit.normal.x, hit.normal.y, hit.normal.z);

    bx_context_destroy(ctx);
    backend->destroy_resource(backend->user, vb);
    backend->destroy_resource(backend->user, ib);
    backend->destroy_resource(backend->user, rays);
    backend->destroy_resource(backend->user, hits);
    /* The quad is 1 world unit below the origin; 0.05/7 is one brixel. */
    return (fabsf(hit.t - 1.0f) <= 0.05f / 7.0f && hit.normal.z > 0.99f) ? 0 : 1;
}

int main(void)
{
    bxvk_headless_desc hd = {1, 0}; /* validation on */
    bxvk_headless* gpu = NULL;
    if (bxvk_headless_create(&hd, &gpu) != BX_OK) {
        fprintf(stderr, "no Vulkan device\n");
        return 1;
    }
    int status = run(gpu);
    uint32_t messages = bxvk_headless_validation_messages(gpu);
    bxvk_headless_destroy(gpu);
    if (messages) fprintf(stderr, "%u validation messages\n", messages);
    return status == 0 && messages == 0 ? 0 : 1;
}
