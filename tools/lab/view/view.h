// view.h - brixel view: a debug view of a baked field (brixel_views.hlsli) for every camera ray, on the
// GPU through the backend table, and its picture.
#ifndef BXLAB_VIEW_H
#define BXLAB_VIEW_H

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "brixel_conformance/bake.h"

namespace bxlab {

// The view modes by name (normal distance uvw iterations gradient brick cascade aabb), index = BX_VIEW_*.
const std::vector<std::string>& view_mode_names();
// BX_VIEW_* of a name; throws std::invalid_argument for an unknown one.
uint32_t view_mode(const std::string& name);

struct ViewOptions {
    uint32_t mode = BX_VIEW_NORMAL;
    uint32_t max_iterations = 1024;  // the trace's step limit
    float distance_min = 0.0f;       // world distance where the DISTANCE ramp starts
    float distance_range = 1.0f;     // world units the DISTANCE ramp spans
    float edge_brixels = 0.15f;      // AABB: edge width (brixels)
    uint32_t overlays = 0;           // BX_OVERLAY_* bits drawn over the view
    float overlay_angle = 0.002f;    // overlays: edge half-width per unit distance (radians)
    std::vector<glm::vec3> boxes;    // BX_OVERLAY_BOXES: (lo, hi) pairs, world (e.g. instance AABBs)
};

// One traced ray's view: its colour (RGBA8, R in the low byte), the value the colour shows (BX_VIEW_*:
// brixel_views.hlsli; 0xFFFFFFFF on a miss) and the overlays drawn over it (BX_OVERLAY_* bits).
struct RayView {
    uint32_t rgba = 0;
    uint32_t value = 0;
    uint32_t overlay = 0;
    uint32_t pad = 0;
};

// The overlays by name (cascades tree-root tree-middle tree-bottom boxes), bit i = 1 << i.
const std::vector<std::string>& overlay_names();
// BX_OVERLAY_* bits of a comma-separated list of names; throws std::invalid_argument for an unknown one.
uint32_t overlay_bits(const std::string& list);

// Trace `rays` through every cascade of `field`'s context (0 .. cascade_count - 1) with the view pass and
// return each ray's view. Throws std::runtime_error on a backend failure.
std::vector<RayView> run_view(bxc::GpuField& field, const std::vector<bx_ray>& rays, const ViewOptions& options);

}  // namespace bxlab

#endif
