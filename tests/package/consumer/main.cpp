// main.cpp - the consumer: a renderer's program that adds Brixel to Vulkan objects of its own, as
// docs/integration.md describes step by step.
//  1. Checks that the library linked is the headers' version.
//  2. Creates its own instance (validation on when installed), device, queue, command pool and fence
//     (gpu.cpp). When no Vulkan device can run Brixel it stops there with a note and exits 0: the package,
//     not the machine, is under test.
//  3. Generates a sphere (mesh.h), uploads it into its own vertex and index buffers through a staging
//     buffer, and creates Brixel's backend on its device, a context of two cascades and a static instance
//     of the sphere that reads those buffers (bxvk_import_buffer).
//  4. Runs two frames. Each records, into one command buffer of its own: bx_update; bx_trace over the
//     consumer's rays; a barrier; the consumer's own trace shader (user_trace.hlsl, its own pipeline and
//     bindings, user_tracer.cpp) over the same rays. It submits, waits for its fence, and compares the two
//     hit buffers byte for byte, then checks the hits against the analytic sphere.
//  5. Destroys everything. Exit 1 on any failure, on a mismatch, on a line of Brixel's log or on a
//     validation message.
#include <brixel/brixel.h>
#include <brixel/brixel_vulkan.h>

#include "gpu.h"
#include "mesh.h"
#include "user_tracer.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

// The scene: a sphere of 528 triangles around kCenter, in two cascades of 64^3 voxels around the origin.
constexpr float kRadius = 0.5f;
constexpr float kCenter[3] = {0.15f, -0.1f, 0.05f};
constexpr uint32_t kStacks = 12, kSlices = 24;
constexpr float kVoxelSize = 0.05f;  // cascade 0; cascade 1 doubles it
constexpr uint32_t kRayCount = 1024;
constexpr uint32_t kMaxIterations = 512;  // as bx_trace_desc.max_iterations
constexpr uint32_t kFrames = 2;

// Everything the program creates on top of Gpu; teardown() destroys what was created, in reverse order.
struct Consumer {
    Buffer vertices, indices, staging;  // the mesh, device-local, and its upload
    Buffer rays, brixel_hits, user_hits;  // host-visible: written and read through their mappings
    unsigned log_lines = 0;               // lines Brixel's backend logged (each one is a failure)
    bxvk_backend* vk = nullptr;
    const bx_backend* backend = nullptr;
    bx_resource vertex_resource = 0, index_resource = 0, ray_resource = 0, hit_resource = 0;
    bx_context* ctx = nullptr;
    UserTracer tracer;
};

void on_brixel_log(void* user, const char* message)
{
    ++*static_cast<unsigned*>(user);
    std::fprintf(stderr, "[brixel] %s\n", message);
}

bool check(bx_result r, const char* what, const Consumer& c)
{
    if (r == BX_OK) return true;
    std::fprintf(stderr, "%s: %s: %s\n", what, bx_result_name(r), c.ctx ? bx_context_last_error(c.ctx) : "");
    return false;
}

// Rays from a sphere of radius 1.5 around the mesh's centre, each aimed at a point of the disk of radius
// 0.75 through the centre at right angles to it: those that pass within kRadius of the centre hit the
// sphere, the others miss. `expected_t` gets the analytic sphere's hit (negative for a miss) and
// `impact` the ray's distance from the centre.
std::vector<bx_ray> make_rays(std::vector<double>& expected_t, std::vector<double>& impact)
{
    std::vector<bx_ray> rays(kRayCount);
    expected_t.resize(kRayCount);
    impact.resize(kRayCount);
    for (uint32_t i = 0; i < kRayCount; ++i) {
        // Spread over the sphere by the golden angle; the target point by two other low-discrepancy steps.
        const double z = 1.0 - 2.0 * (i + 0.5) / kRayCount, r = std::sqrt(1.0 - z * z), phi = 2.399963229728653 * i;
        const double u[3] = {r * std::cos(phi), r * std::sin(phi), z};
        const double a[3] = {std::fabs(u[0]) < 0.9 ? 1.0 : 0.0, std::fabs(u[0]) < 0.9 ? 0.0 : 1.0, 0.0};
        double e1[3] = {u[1] * a[2] - u[2] * a[1], u[2] * a[0] - u[0] * a[2], u[0] * a[1] - u[1] * a[0]};
        const double l1 = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
        for (double& e : e1) e /= l1;
        const double e2[3] = {u[1] * e1[2] - u[2] * e1[1], u[2] * e1[0] - u[0] * e1[2], u[0] * e1[1] - u[1] * e1[0]};
        const double rho = 0.75 * std::sqrt(std::fmod(0.7548776662 * i, 1.0)), alpha = 6.283185307 * std::fmod(0.5698402910 * i, 1.0);
        double o[3], d[3], dl = 0.0;
        for (int k = 0; k < 3; ++k) {
            o[k] = kCenter[k] + 1.5 * u[k];
            d[k] = kCenter[k] + rho * (std::cos(alpha) * e1[k] + std::sin(alpha) * e2[k]) - o[k];
            dl += d[k] * d[k];
        }
        bx_ray& ray = rays[i];
        ray.origin = {float(o[0]), float(o[1]), float(o[2])};
        dl = std::sqrt(dl);
        ray.direction = {float(d[0] / dl), float(d[1] / dl), float(d[2] / dl)};
        ray.t_min = 0.0f;
        ray.t_max = 3.0f;
        // The analytic hit, from the float ray the GPU traces.
        const double oc[3] = {kCenter[0] - ray.origin.x, kCenter[1] - ray.origin.y, kCenter[2] - ray.origin.z};
        const double dir[3] = {ray.direction.x, ray.direction.y, ray.direction.z};
        const double along = oc[0] * dir[0] + oc[1] * dir[1] + oc[2] * dir[2];
        const double b2 = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - along * along;
        impact[i] = std::sqrt(b2 > 0.0 ? b2 : 0.0);
        expected_t[i] = impact[i] < kRadius ? along - std::sqrt(double(kRadius) * kRadius - b2) : -1.0;
    }
    return rays;
}

bool run(Gpu& gpu, Consumer& c)
{
    // ---- The mesh, in the consumer's own buffers. STORAGE_BUFFER so that Brixel's passes can read them
    //      (bxvk_import_buffer); VERTEX / INDEX_BUFFER for the renderer's own draws.
    const Mesh mesh = make_sphere(kRadius, kStacks, kSlices);
    const VkDeviceSize vertex_bytes = mesh.vertices.size() * sizeof(Vertex);
    const VkDeviceSize index_bytes = mesh.indices.size() * sizeof(uint16_t);  // a multiple of 4 here
    if (!buffer_create(gpu, vertex_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
                                              VK_BUFFER_USAGE_TRANSFER_DST_BIT, false, c.vertices) ||
        !buffer_create(gpu, index_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT |
                                             VK_BUFFER_USAGE_TRANSFER_DST_BIT, false, c.indices) ||
        !buffer_create(gpu, vertex_bytes + index_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true, c.staging)) {
        std::fprintf(stderr, "cannot create the mesh buffers\n");
        return false;
    }
    std::memcpy(c.staging.mapped, mesh.vertices.data(), vertex_bytes);
    std::memcpy(static_cast<char*>(c.staging.mapped) + vertex_bytes, mesh.indices.data(), index_bytes);

    // ---- The consumer's rays and the two hit buffers: bx_trace writes brixel_hits, user_trace.hlsl
    //      user_hits. Host-visible and coherent: the host writes the rays before the submit and reads
    //      the hits after the fence (and a barrier to HOST).
    std::vector<double> expected_t, impact;
    const std::vector<bx_ray> rays = make_rays(expected_t, impact);
    const VkDeviceSize ray_bytes = kRayCount * sizeof(bx_ray), hit_bytes = kRayCount * sizeof(bx_hit);
    if (!buffer_create(gpu, ray_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true, c.rays) ||
        !buffer_create(gpu, hit_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true, c.brixel_hits) ||
        !buffer_create(gpu, hit_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true, c.user_hits)) {
        std::fprintf(stderr, "cannot create the ray and hit buffers\n");
        return false;
    }
    std::memcpy(c.rays.mapped, rays.data(), ray_bytes);

    // ---- Brixel's backend on the consumer's device and queue
    bxvk_desc vd = {};
    vd.instance = gpu.instance;
    vd.physical_device = gpu.physical_device;
    vd.device = gpu.device;
    vd.queue = gpu.queue;
    vd.queue_family = gpu.queue_family;
    vd.descriptors = gpu.descriptors;
    vd.log = on_brixel_log;
    vd.log_user = &c.log_lines;
    if (!check(bxvk_create(&vd, &c.vk), "bxvk_create", c)) return false;
    c.backend = bxvk_table(c.vk);
    c.vertex_resource = bxvk_import_buffer(c.vk, c.vertices.buffer, vertex_bytes);
    c.index_resource = bxvk_import_buffer(c.vk, c.indices.buffer, index_bytes);
    c.ray_resource = bxvk_import_buffer(c.vk, c.rays.buffer, ray_bytes);
    c.hit_resource = bxvk_import_buffer(c.vk, c.brixel_hits.buffer, hit_bytes);
    if (!c.vertex_resource || !c.index_resource || !c.ray_resource || !c.hit_resource) {
        std::fprintf(stderr, "bxvk_import_buffer failed\n");
        return false;
    }

    // ---- The context: two static cascades around the origin, budgets sized for this scene
    bx_context_desc desc;
    bx_context_desc_defaults(&desc);
    desc.backend = c.backend;
    desc.cascade_count = 2;
    for (uint32_t i = 0; i < 2; ++i) desc.cascades[i] = {kVoxelSize * float(1u << i), BX_CASCADE_STATIC};
    desc.max_instances = 16;
    desc.max_triangles_per_update = 4096;
    desc.max_references_per_update = 1u << 16;
    desc.max_bricks_per_update = 8192;
    desc.atlas_brick_capacity = 8192;
    char why[256] = {0};
    bx_result r = bx_context_create(&desc, &c.ctx, why, sizeof why);
    if (r != BX_OK) {
        std::fprintf(stderr, "bx_context_create: %s: %s\n", bx_result_name(r), why);
        return false;
    }

    // ---- A static instance of the sphere, moved to kCenter
    bx_instance_desc inst = {};
    inst.flags = BX_INSTANCE_STATIC;
    inst.vertex_buffer = c.vertex_resource;
    inst.vertex_stride = sizeof(Vertex);  // positions first; Brixel skips the normals
    inst.vertex_count = uint32_t(mesh.vertices.size());
    inst.vertex_format = BX_VERTEX_FORMAT_FLOAT3;
    inst.index_buffer = c.index_resource;
    inst.index_format = BX_INDEX_FORMAT_UINT16;
    inst.triangle_count = mesh.triangle_count();
    const float transform[12] = {1, 0, 0, kCenter[0], 0, 1, 0, kCenter[1], 0, 0, 1, kCenter[2]};
    std::memcpy(inst.transform, transform, sizeof transform);
    for (int k = 0; k < 3; ++k) {
        inst.aabb_min[k] = kCenter[k] - kRadius;
        inst.aabb_max[k] = kCenter[k] + kRadius;
    }
    bx_instance_id id = BX_INVALID_INSTANCE;
    if (!check(bx_instance_create(c.ctx, &inst, &id), "bx_instance_create", c)) return false;

    // ---- The consumer's trace pipeline, bound to its rays and hits and to the context's field. The
    //      field's resources live as long as the context, so the descriptors are written once.
    if (!user_tracer_create(gpu, USER_TRACE_SPV, c.tracer)) return false;
    user_tracer_bind_rays(gpu, c.tracer, c.rays.buffer, c.user_hits.buffer);
    bx_trace_resources field;
    if (!check(bx_get_trace_resources(c.ctx, &field), "bx_get_trace_resources", c)) return false;
    if (!user_tracer_bind_field(gpu, c.tracer, c.vk, field)) {
        std::fprintf(stderr, "bxvk_buffer / bxvk_image_view gave no handle for a trace resource\n");
        return false;
    }
    // The same parameters for both traces.
    const UserTraceConstants constants = {kRayCount, 0, field.cascade_count - 1, kMaxIterations};
    bx_trace_desc trace = {};
    trace.rays = c.ray_resource;
    trace.hits = c.hit_resource;
    trace.ray_count = constants.ray_count;
    trace.cascade_first = constants.cascade_first;
    trace.cascade_last = constants.cascade_last;
    trace.max_iterations = constants.max_iterations;

    for (uint32_t frame = 0; frame < kFrames; ++frame) {
        // Stale hits must not pass for this frame's.
        std::memset(c.brixel_hits.mapped, 0xAB, hit_bytes);
        std::memset(c.user_hits.mapped, 0xCD, hit_bytes);
        VkCommandBuffer cb = gpu_begin(gpu);
        if (!cb) return false;
        if (frame == 0) {
            const VkBufferCopy vertex_copy = {0, 0, vertex_bytes}, index_copy = {vertex_bytes, 0, index_bytes};
            vkCmdCopyBuffer(cb, c.staging.buffer, c.vertices.buffer, 1, &vertex_copy);
            vkCmdCopyBuffer(cb, c.staging.buffer, c.indices.buffer, 1, &index_copy);
            // The consumer's writes to the mesh, visible to Brixel's compute passes that read it.
            memory_barrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                           VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
        }
        // Brixel orders its own jobs (the trace after the update) with its own barriers.
        bool ok = check(bx_update(c.ctx, cb), "bx_update", c);
        trace.command_list = cb;
        ok = ok && check(bx_trace(c.ctx, &trace), "bx_trace", c);
        if (!ok) {
            // A command buffer with part of Brixel's work in it is not submitted.
            vkEndCommandBuffer(cb);
            vkFreeCommandBuffers(gpu.device, gpu.command_pool, 1, &cb);
            return false;
        }
        // Brixel's shader writes (the field) visible to the consumer's shader that reads them.
        memory_barrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
        user_tracer_record(c.tracer, cb, constants);
        // Both traces' hits visible to the host once the fence has signalled.
        memory_barrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                       VK_ACCESS_HOST_READ_BIT);
        if (!gpu_submit_wait(gpu, cb)) return false;
        // In SETS mode Brixel's descriptor sets of the frames whose fences have signalled are reused.
        if (gpu.descriptors == BXVK_DESCRIPTORS_SETS && !check(bxvk_recycle_descriptors(c.vk), "bxvk_recycle_descriptors", c)) {
            return false;
        }

        if (frame == 0) {
            // The frame's fence has signalled, so its update's stats are on the host: latency 0, no wait.
            bx_delayed_stats delayed;
            if (!check(bx_get_stats(c.ctx, 0, &delayed), "bx_get_stats", c)) return false;
            const bx_update_stats& stats = delayed.total;
            std::printf("update %llu: %u triangles, %u bricks in use\n", (unsigned long long)delayed.update,
                        stats.triangles, stats.bricks_in_use);
            if (stats.bad_triangles || stats.references_deferred || stats.allocation_failures || !stats.bricks_in_use) {
                std::fprintf(stderr, "the update left work undone: %u bad triangles, %u references deferred, "
                                     "%u allocation failures\n", stats.bad_triangles, stats.references_deferred,
                             stats.allocation_failures);
                return false;
            }
        }

        // Bit for bit: t, normal, brick, iterations, cascade (and the zero pad) of every ray.
        const bx_hit* ours = static_cast<const bx_hit*>(c.user_hits.mapped);
        const bx_hit* sdk = static_cast<const bx_hit*>(c.brixel_hits.mapped);
        if (std::memcmp(ours, sdk, hit_bytes) != 0) {
            for (uint32_t i = 0; i < kRayCount; ++i) {
                if (std::memcmp(&ours[i], &sdk[i], sizeof(bx_hit)) == 0) continue;
                std::fprintf(stderr, "frame %u ray %u: user shader t %.9g normal (%.9g %.9g %.9g) brick %u iterations %u "
                                     "cascade %u; bx_trace t %.9g normal (%.9g %.9g %.9g) brick %u iterations %u cascade %u\n",
                             frame, i, ours[i].t, ours[i].normal.x, ours[i].normal.y, ours[i].normal.z, ours[i].brick,
                             ours[i].iterations, ours[i].cascade, sdk[i].t, sdk[i].normal.x, sdk[i].normal.y,
                             sdk[i].normal.z, sdk[i].brick, sdk[i].iterations, sdk[i].cascade);
                break;
            }
            return false;
        }
        // And the hits are the sphere's: rays through its inner 80% hit within a few brixels of the
        // analytic sphere (the mesh's flat faces lie up to 0.009 inside it), rays that pass 10% outside
        // it miss.
        uint32_t hits = 0, misses = 0, wrong = 0;
        for (uint32_t i = 0; i < kRayCount; ++i) {
            const bool hit = sdk[i].t >= 0.0f;
            hit ? ++hits : ++misses;
            const bool bad = (impact[i] < 0.8 * kRadius && (!hit || std::fabs(sdk[i].t - expected_t[i]) > 0.025)) ||
                             (impact[i] > 1.1 * kRadius && hit);
            if (bad && wrong++ < 5) {
                std::fprintf(stderr, "ray %u (passes %.4f from the centre): t %.5f, the sphere's %.5f\n", i, impact[i],
                             sdk[i].t, expected_t[i]);
            }
        }
        std::printf("frame %u: %u rays, %u hits, %u misses; the consumer's shader and bx_trace agree bit for bit\n",
                    frame, kRayCount, hits, misses);
        if (!hits || !misses || wrong) {
            std::fprintf(stderr, "frame %u: %u hits, %u misses, %u rays off the analytic sphere\n", frame, hits, misses, wrong);
            return false;
        }
    }
    return true;
}

void teardown(Gpu& gpu, Consumer& c)
{
    if (gpu.device) vkDeviceWaitIdle(gpu.device);
    bx_context_destroy(c.ctx);
    // Imported buffers: destroy_resource forgets them; the consumer destroys the VkBuffers below.
    for (bx_resource r : {c.vertex_resource, c.index_resource, c.ray_resource, c.hit_resource}) {
        if (r) c.backend->destroy_resource(c.backend->user, r);
    }
    if (gpu.device) user_tracer_destroy(gpu, c.tracer);
    bxvk_destroy(c.vk);
    for (Buffer* b : {&c.vertices, &c.indices, &c.staging, &c.rays, &c.brixel_hits, &c.user_hits}) buffer_destroy(gpu, *b);
}

}  // namespace

int main()
{
    if (bx_version() != BX_VERSION) {
        std::fprintf(stderr, "library version 0x%x, headers 0x%x\n", bx_version(), BX_VERSION);
        return 1;
    }
    std::printf("brixel %u.%u.%u\n", BX_VERSION_MAJOR, BX_VERSION_MINOR, BX_VERSION_PATCH);

    Gpu gpu;
    std::string why;
    const GpuStatus status = gpu_create(gpu, why);
    if (status != GpuStatus::ok) {
        gpu_destroy(gpu);
        if (status == GpuStatus::no_device) {
            std::printf("no usable Vulkan device (%s): version check only\n", why.c_str());
            return 0;
        }
        std::fprintf(stderr, "%s\n", why.c_str());
        return 1;
    }
    std::printf("device %s, validation %s, %s descriptors for Brixel\n", gpu.device_name, gpu.validation ? "on" : "off",
                gpu.descriptors == BXVK_DESCRIPTORS_PUSH ? "push" : "set");

    Consumer consumer;
    const bool ok = run(gpu, consumer);
    teardown(gpu, consumer);
    gpu_destroy(gpu);
    const unsigned messages = gpu.messages.load();
    if (messages) std::fprintf(stderr, "%u validation messages\n", messages);
    if (consumer.log_lines) std::fprintf(stderr, "%u lines in Brixel's log\n", consumer.log_lines);
    return ok && messages == 0 && consumer.log_lines == 0 ? 0 : 1;
}
