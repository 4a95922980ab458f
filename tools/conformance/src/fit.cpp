// fit.cpp - one cascade around a scene (fit.h).
#include <cmath>
#include <stdexcept>

#include <glm/glm.hpp>

#include "brixel_conformance/fit.h"

namespace bxc {

Grid grid_from_info(const bx_cascade_info& info) {
    Grid g;
    g.grid_min = glm::vec3(info.grid_min.x, info.grid_min.y, info.grid_min.z);
    g.voxel_size = info.voxel_size;
    return g;
}

CascadeFit fit_cascade(const Scene& scene, float voxel_size) {
    if (!(voxel_size >= 0.0f) || !std::isfinite(voxel_size))
        throw std::invalid_argument("voxel size must be finite and >= 0");
    Aabb box = scene_bounds(scene);
    glm::vec3 extent = box.max - box.min;
    float max_extent = std::max(extent.x, std::max(extent.y, extent.z));
    CascadeFit fit;
    fit.center = 0.5f * (box.min + box.max);
    if (voxel_size > 0.0f) {
        fit.voxel_size = voxel_size;
    } else if (scene.suggested_voxel_size > 0.0f) {
        fit.voxel_size = scene.suggested_voxel_size;
    } else {
        fit.voxel_size = max_extent / float(BX_CASCADE_RES - 4);
    }
    if (!(fit.voxel_size > 0.0f))
        throw std::invalid_argument("scene '" + scene.name + "' has zero extent: give a voxel size");
    fit.grid.voxel_size = fit.voxel_size;
    for (int a = 0; a < 3; ++a)
        fit.grid.grid_min[a] =
            (std::round(fit.center[a] / fit.voxel_size) - float(BX_CASCADE_RES / 2)) * fit.voxel_size;
    return fit;
}

}  // namespace bxc
