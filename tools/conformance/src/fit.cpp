// fit.cpp - cascades around a scene (fit.h).
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/glm.hpp>

#include "brixel/brixel.h"
#include "brixel_conformance/fit.h"

namespace bxc {

Grid grid_from_info(const bx_cascade_info& info) {
    Grid g;
    g.grid_min = glm::vec3(info.grid_min.x, info.grid_min.y, info.grid_min.z);
    g.voxel_size = info.voxel_size;
    g.has_exact_min = true;
    for (int k = 0; k < 3; ++k)
        g.grid_min_exact[k] = double((&info.frame_min.x)[k]) + double((&info.grid_origin.x)[k]) * double(info.voxel_size);
    return g;
}

CascadeFit fit_cascade(const Scene& scene, float voxel_size) {
    if (!(voxel_size >= 0.0f) || !std::isfinite(voxel_size))
        throw std::invalid_argument("voxel size must be finite and >= 0");
    Aabb box = scene_fit_bounds(scene);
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

std::vector<CascadeFit> fit_cascades(const Scene& scene, float voxel_size, uint32_t count) {
    if (count < 1 || count > BX_MAX_CASCADES)
        throw std::invalid_argument("cascade count " + std::to_string(count) + " is not in 1.." +
                                    std::to_string(BX_MAX_CASCADES));
    CascadeFit coarsest = fit_cascade(scene, voxel_size);
    std::vector<CascadeFit> fits(count);
    fits[count - 1] = coarsest;
    for (uint32_t k = 0; k + 1 < count; ++k) {
        CascadeFit& f = fits[k];
        f.center = coarsest.center;
        f.voxel_size = std::ldexp(coarsest.voxel_size, -int(count - 1 - k));  // exact: a power-of-two ratio
        f.grid.voxel_size = f.voxel_size;
        for (int a = 0; a < 3; ++a)
            f.grid.grid_min[a] = (std::round(f.center[a] / f.voxel_size) - float(BX_CASCADE_RES / 2)) * f.voxel_size;
    }
    return fits;
}

bool grid_contains(const Grid& grid, glm::vec3 p) {
    glm::vec3 hi = grid.grid_max();
    for (int a = 0; a < 3; ++a)
        if (!(p[a] >= grid.grid_min[a] && p[a] <= hi[a])) return false;
    return true;
}

uint32_t finest_containing(const std::vector<Grid>& grids, glm::vec3 p) {
    for (uint32_t k = 0; k + 1 < grids.size(); ++k)
        if (grid_contains(grids[k], p)) return k;
    return uint32_t(grids.size() - 1);
}

}  // namespace bxc
