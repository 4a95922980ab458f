// peers_embree.cpp - Embree 3 rtcIntersect1 as the benchmark's ray-tracing peer (peers.h).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>

#include "brixel_bench/peers.h"
#include "brixel_conformance/embree_scene.h"

namespace bxlab {

namespace {

void on_error(void* user, RTCError code, const char* message) {
    auto* error = static_cast<std::string*>(user);
    if (error->empty()) *error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

// The scene as a user builds it for tracing speed: medium quality, default flags, copied buffers.
RTCScene build_scene(RTCDevice device, const bxc::Scene& scene) {
    RTCScene rs = rtcNewScene(device);
    rtcSetSceneBuildQuality(rs, RTC_BUILD_QUALITY_MEDIUM);
    bxc::embree_attach_triangles(device, rs, scene, RTC_BUILD_QUALITY_MEDIUM);  // a failure reaches on_error
    rtcCommitScene(rs);
    return rs;
}

void trace_range(RTCScene rs, const bx_ray* rays, float* t, size_t begin, size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (size_t i = begin; i < end; ++i) {
        const bx_ray& r = rays[i];
        RTCRayHit rh = bxc::embree_ray_hit(glm::vec3(r.origin.x, r.origin.y, r.origin.z),
                                           glm::vec3(r.direction.x, r.direction.y, r.direction.z), r.t_min, r.t_max);
        rtcIntersect1(rs, &context, &rh);
        t[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.0f : rh.ray.tfar;
    }
}

}  // namespace

EmbreeResult run_embree(const bxc::Scene& scene, const std::vector<bx_ray>& rays, const EmbreeOptions& options) {
    if (scene.indices.empty() || scene.indices.size() % 3 != 0)
        throw std::invalid_argument("run_embree: scene '" + scene.name + "' has no triangles");
    if (options.repeat == 0) throw std::invalid_argument("run_embree: repeat must be >= 1");

    EmbreeResult result;
    result.threads = options.threads;
    if (!result.threads) result.threads = std::max(1u, std::thread::hardware_concurrency());

    std::string error;
    std::string config = "threads=" + std::to_string(result.threads);
    RTCDevice device = rtcNewDevice(config.c_str());
    if (!device) throw std::runtime_error("run_embree: rtcNewDevice failed");
    rtcSetDeviceErrorFunction(device, on_error, &error);

    RTCScene rs = nullptr;
    std::vector<double> build_runs;
    for (uint32_t run = 0; run <= options.repeat; ++run) {  // run 0 is the warm-up
        if (rs) rtcReleaseScene(rs);
        auto t0 = std::chrono::steady_clock::now();
        rs = build_scene(device, scene);
        auto t1 = std::chrono::steady_clock::now();
        if (run > 0) build_runs.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        if (!error.empty()) break;
    }
    if (!error.empty()) {
        if (rs) rtcReleaseScene(rs);
        rtcReleaseDevice(device);
        throw std::runtime_error("run_embree: " + error);
    }
    result.build_ms = bxc::median(build_runs);

    result.t.assign(rays.size(), -1.0f);
    size_t workers = std::max<size_t>(1, std::min<size_t>(result.threads, rays.size()));
    size_t chunk = (rays.size() + workers - 1) / std::max<size_t>(1, workers);
    for (uint32_t run = 0; run <= options.repeat; ++run) {  // run 0 is the warm-up
        auto t0 = std::chrono::steady_clock::now();
        std::vector<std::thread> pool;
        pool.reserve(workers);
        for (size_t w = 0; w < workers; ++w) {
            size_t begin = std::min(rays.size(), w * chunk), end = std::min(rays.size(), begin + chunk);
            pool.emplace_back(trace_range, rs, rays.data(), result.t.data(), begin, end);
        }
        for (std::thread& th : pool) th.join();
        auto t1 = std::chrono::steady_clock::now();
        if (run > 0) result.runs_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    rtcReleaseScene(rs);
    rtcReleaseDevice(device);
    if (!error.empty()) throw std::runtime_error("run_embree: " + error);

    result.ms = bxc::median(result.runs_ms);
    result.mrays = result.ms > 0 ? double(rays.size()) / result.ms / 1000.0 : 0.0;
    for (float t : result.t) result.hits += t >= 0.0f ? 1 : 0;
    return result;
}

}  // namespace bxlab
