// image.cpp - camera rays, normal shading and PNG output (image.h).
#include <cmath>
#include <stdexcept>

#include <glm/glm.hpp>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include "brixel_conformance/image.h"
#include "brixel_conformance/rays.h"

namespace bxc {

Camera default_camera(const Scene& scene) {
    Aabb box = scene_fit_bounds(scene);
    glm::vec3 center = 0.5f * (box.min + box.max);
    glm::vec3 half = 0.5f * (box.max - box.min);
    Camera cam;
    cam.target = center;
    if (scene.camera_inside) {
        // Near the (+x, +y, +z) upper corner, looking at the far lower corner region.
        cam.eye = center + glm::vec3(0.8f, 0.6f, 0.8f) * half;
        cam.target = center + glm::vec3(-0.3f, -0.5f, -0.3f) * half;
        cam.fov_deg = 70.0f;
        return cam;
    }
    float radius = glm::length(half);
    float dist = radius / std::sin(glm::radians(0.5f * cam.fov_deg)) * 1.05f;
    cam.eye = center + glm::normalize(glm::vec3(0.55f, 0.45f, 1.0f)) * dist;
    return cam;
}

CameraRays camera_rays(const Camera& camera, const Grid& grid, uint32_t width, uint32_t height) {
    CameraRays out;
    out.width = width;
    out.height = height;
    glm::vec3 forward = glm::normalize(camera.target - camera.eye);
    glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
    glm::vec3 up = glm::cross(right, forward);
    float tan_half = std::tan(glm::radians(0.5f * camera.fov_deg));
    float aspect = float(width) / float(height);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            float u = (2.0f * (float(x) + 0.5f) / float(width) - 1.0f) * tan_half * aspect;
            float v = (1.0f - 2.0f * (float(y) + 0.5f) / float(height)) * tan_half;
            glm::vec3 d = glm::normalize(forward + u * right + v * up);
            float t0, t1;
            if (!clip_to_box(camera.eye, d, grid.grid_min, grid.grid_max(), t0, t1)) continue;
            bx_ray r;
            r.origin = {camera.eye.x, camera.eye.y, camera.eye.z};
            r.t_min = t0;
            r.direction = {d.x, d.y, d.z};
            r.t_max = t1;
            out.rays.push_back(r);
            out.pixels.push_back(x + width * y);
        }
    return out;
}

std::vector<uint8_t> shade_normals(const CameraRays& rays, const std::vector<bx_hit>& hits) {
    std::vector<uint8_t> rgb(size_t(rays.width) * rays.height * 3, 0);
    for (size_t p = 0; p < size_t(rays.width) * rays.height; ++p) {  // dark blue-grey background
        rgb[3 * p] = 20;
        rgb[3 * p + 1] = 22;
        rgb[3 * p + 2] = 28;
    }
    for (size_t i = 0; i < rays.rays.size() && i < hits.size(); ++i) {
        if (!(hits[i].t >= 0.0f)) continue;
        glm::vec3 n(hits[i].normal.x, hits[i].normal.y, hits[i].normal.z);
        glm::vec3 c = glm::clamp(n * 0.5f + 0.5f, 0.0f, 1.0f) * 255.0f;
        size_t p = rays.pixels[i];
        rgb[3 * p] = uint8_t(c.x + 0.5f);
        rgb[3 * p + 1] = uint8_t(c.y + 0.5f);
        rgb[3 * p + 2] = uint8_t(c.z + 0.5f);
    }
    return rgb;
}

void write_png(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb) {
    if (rgb.size() != size_t(width) * height * 3) throw std::invalid_argument("write_png: wrong pixel count");
    if (!stbi_write_png(path.c_str(), int(width), int(height), 3, rgb.data(), int(width * 3)))
        throw std::runtime_error("cannot write PNG '" + path + "'");
}

}  // namespace bxc
