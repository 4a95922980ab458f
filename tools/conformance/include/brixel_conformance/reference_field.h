// reference_field.h - a field baked on the CPU the way the SDK is specified to bake it: every voxel a
// triangle touches gets a brick whose 512 samples hold the exact locally oriented distance to the
// triangles touching the box grown by one brixel, quantised to R8 like the atlas. For testing the
// measures (error ~ quantisation) and as a reference to compare a GPU bake with.
#ifndef BRIXEL_CONFORMANCE_REFERENCE_FIELD_H
#define BRIXEL_CONFORMANCE_REFERENCE_FIELD_H

#include <cstdint>
#include <vector>

#include "brixel_conformance/field.h"
#include "brixel_conformance/scene.h"

namespace bxc {

struct ReferenceField {
    std::vector<uint32_t> voxel_map;  // BX_CASCADE_VOXELS entries
    std::vector<uint8_t> atlas;       // texels
    uint32_t atlas_bricks[3] = {0, 0, 0};
    Grid grid;

    FieldView view() const;
};

// Bake the reference field of the scene on the grid. Slow-ish (exact distances, all cores).
ReferenceField make_reference_field(const Scene& scene, const Grid& grid);

}  // namespace bxc

#endif
