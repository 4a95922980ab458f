// image.h - a picture of the traced field: camera rays as bx_ray, normals as colours, PNG output.
#ifndef BRIXEL_CONFORMANCE_IMAGE_H
#define BRIXEL_CONFORMANCE_IMAGE_H

#include <cstdint>
#include <string>
#include <vector>

#include "brixel/brixel_shared.h"
#include "brixel_conformance/fit.h"
#include "brixel_conformance/scene.h"

namespace bxc {

struct Camera {
    glm::vec3 eye{0.0f};     // world
    glm::vec3 target{0.0f};  // world
    glm::vec3 up{0, 1, 0};
    float fov_deg = 40.0f;   // vertical field of view
};

// Outside the scene, looking at the centre of its fit box (scene_fit_bounds) from above-front-right with
// that box's bounding sphere in view;
// inside near a corner for scenes with camera_inside.
Camera default_camera(const Scene& scene);

// The rays of the pixels whose ray enters the cascade (clipped to it, unit directions), and which
// pixel (x + width * y, y down) each ray belongs to.
struct CameraRays {
    uint32_t width = 0, height = 0;
    std::vector<bx_ray> rays;
    std::vector<uint32_t> pixels;
};
CameraRays camera_rays(const Camera& camera, const Grid& grid, uint32_t width, uint32_t height);

// RGB8 image: normal * 0.5 + 0.5 where the ray hit, dark background elsewhere. hits[i] belongs to
// rays.pixels[i].
std::vector<uint8_t> shade_normals(const CameraRays& rays, const std::vector<bx_hit>& hits);

// Write a width x height RGB8 image as PNG. Throws std::runtime_error on failure.
void write_png(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb);

}  // namespace bxc

#endif
